//! Cooperative interruption of long computations (stability maps, workspace maps): the
//! caller keeps a clone of an [`Interrupt`] and sets it (the Python bindings do on Ctrl-C);
//! the computation checks it between grid rows and stops with [`crate::Error::Interrupted`].

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// A flag shared between a computation and whoever may stop it.
#[derive(Clone, Debug, Default)]
pub struct Interrupt(Arc<AtomicBool>);

impl Interrupt {
    pub fn new() -> Self {
        Interrupt::default()
    }

    /// Asks the computation to stop at its next check.
    pub fn interrupt(&self) {
        self.0.store(true, Ordering::Relaxed);
    }

    pub fn is_set(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}

/// Two interrupts are equal when they are the same flag.
impl PartialEq for Interrupt {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}

/// Whether `interrupt` is given and set.
pub(crate) fn requested(interrupt: &Option<Interrupt>) -> bool {
    interrupt.as_ref().is_some_and(Interrupt::is_set)
}
