//! Cooperative interruption and progress of long computations (stability and workspace
//! maps, simulations, rest poses, equilibria, linearisations): the caller keeps a clone of
//! an [`Interrupt`], may set it (the Python bindings do on Ctrl-C) and reads the progress;
//! the computation counts its units of work, checks the flag between them and stops with
//! [`crate::Error::Interrupted`].

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;
use std::time::Instant;

#[derive(Debug, Default)]
struct Shared {
    stop: AtomicBool,
    /// Set by itself at this instant (a time budget).
    deadline: Option<Instant>,
    done: AtomicU64,
    total: AtomicU64,
}

/// A flag and a progress counter shared between a computation and its caller.
#[derive(Clone, Debug, Default)]
pub struct Interrupt(Arc<Shared>);

impl Interrupt {
    /// A flag not set, with no progress.
    pub fn new() -> Self {
        Interrupt::default()
    }

    /// An interrupt that also sets itself at `deadline`: a time budget (the Python
    /// bindings run a short call inline under one, and in a thread of its own past it).
    pub fn with_deadline(deadline: Instant) -> Self {
        Interrupt(Arc::new(Shared { deadline: Some(deadline), ..Shared::default() }))
    }

    /// Asks the computation to stop at its next check.
    pub fn interrupt(&self) {
        self.0.stop.store(true, Ordering::Relaxed);
    }

    /// True once [`Interrupt::interrupt`] was called or the deadline, if any, has passed.
    pub fn is_set(&self) -> bool {
        self.0.stop.load(Ordering::Relaxed) || self.0.deadline.is_some_and(|d| Instant::now() >= d)
    }

    /// (units done, units in all) so far; (0, 0) before the computation starts. For
    /// iterative solvers the total is their iteration cap, which they usually stop short of.
    pub fn progress(&self) -> (u64, u64) {
        (self.0.done.load(Ordering::Relaxed), self.0.total.load(Ordering::Relaxed))
    }

    /// The computation begins `total` units of work.
    pub(crate) fn begin(&self, total: u64) {
        self.0.done.store(0, Ordering::Relaxed);
        self.0.total.store(total, Ordering::Relaxed);
    }

    pub(crate) fn advance(&self, units: u64) {
        self.0.done.fetch_add(units, Ordering::Relaxed);
    }

    /// Every unit done (an iterative solver that converged before its cap).
    pub(crate) fn finish(&self) {
        self.0.done.store(self.0.total.load(Ordering::Relaxed), Ordering::Relaxed);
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

/// `Error::Interrupted` naming `what` when `interrupt` is given and set.
pub(crate) fn check(interrupt: Option<&Interrupt>, what: &str) -> crate::Result<()> {
    match interrupt {
        Some(i) if i.is_set() => Err(crate::Error::Interrupted { what: what.into() }),
        _ => Ok(()),
    }
}
