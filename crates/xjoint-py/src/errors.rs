//! The error mapping at the binding boundary: the core's errors as `XjointError` with their
//! `field` and `reason`, panics as `InternalError`, and the runners that release the GIL for
//! long calls while Ctrl-C and `progress` callbacks are still served.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

pyo3::create_exception!(_native, XjointError, PyValueError, "An error reported by the xjoint core.");
pyo3::create_exception!(
    _native,
    InternalError,
    XjointError,
    "A bug of xjoint (a panic of the core caught at the binding boundary): please report it."
);

/// The core's error as `xjoint.XjointError` (a `ValueError`) with its message and the
/// attributes `field` (the field or quantity at fault) and `reason`.
pub(crate) fn to_py(e: xjoint::Error) -> PyErr {
    let err = XjointError::new_err(e.to_string());
    Python::attach(|py| {
        let value = err.value(py);
        // setting an attribute on a fresh exception instance cannot fail but for memory
        let _ = value.setattr("field", e.field());
        let _ = value.setattr("reason", e.reason());
    });
    err
}

/// Last-resort conversion at the binding boundary: a panic of the core (a bug, never bad
/// input) as `InternalError` rather than pyo3's `PanicException`. Every entry point's
/// body runs in it.
pub(crate) fn guard<T>(body: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(body)).unwrap_or_else(|payload| Err(internal_error(payload)))
}

/// The `InternalError` of a caught panic, with the panic's message.
pub(crate) fn internal_error(payload: Box<dyn std::any::Any + Send>) -> PyErr {
    let what = match (payload.downcast_ref::<&str>(), payload.downcast_ref::<String>()) {
        (Some(s), _) => s.to_string(),
        (_, Some(s)) => s.clone(),
        _ => "a panic without a message".to_string(),
    };
    let err = InternalError::new_err(format!("internal error, please report: {what}"));
    Python::attach(|py| {
        let value = err.value(py);
        let _ = value.setattr("field", "internal");
        let _ = value.setattr("reason", what);
    });
    err
}

/// Runs a long computation of the core in a thread of its own, without the GIL, while this
/// thread waits for it with the GIL released and, every 20 ms, takes the GIL to check for
/// signals and to call `progress(done, total)` (a Python callable, or None) when the
/// computation's count moved. On Ctrl-C (or an exception of `progress`) it sets
/// `interrupt`, the computation stops at its next check, and the exception is raised.
pub(crate) fn interruptible<T: Send>(
    py: Python<'_>,
    interrupt: &xjoint::Interrupt,
    progress: Option<&Bound<'_, PyAny>>,
    work: impl FnOnce() -> xjoint::Result<T> + Send,
) -> PyResult<T> {
    let ended = (std::sync::Mutex::new(false), std::sync::Condvar::new());
    let mut shown = (0, 0);
    let mut report = |now: (u64, u64)| -> PyResult<()> {
        match progress {
            Some(callback) if now != shown && now.1 > 0 => {
                shown = now;
                callback.call1(now).map(|_| ())
            }
            _ => Ok(()),
        }
    };
    std::thread::scope(|scope| {
        let ended = &ended;
        let handle = scope.spawn(move || {
            let result = work();
            *ended.0.lock().unwrap_or_else(|e| e.into_inner()) = true;
            ended.1.notify_all();
            result
        });
        let waited = loop {
            // wakes at once when the work ends (a panicked one is seen at the timeout)
            let finished = py.detach(|| {
                let flag = ended.0.lock().unwrap_or_else(|e| e.into_inner());
                let timeout = std::time::Duration::from_millis(20);
                *ended.1.wait_timeout_while(flag, timeout, |done| !*done).unwrap_or_else(|e| e.into_inner()).0
            });
            if finished || handle.is_finished() {
                break Ok(());
            }
            if let Err(e) = py.check_signals().and_then(|_| report(interrupt.progress())) {
                break Err(e);
            }
        };
        if waited.is_err() {
            interrupt.interrupt();
        }
        let joined = py.detach(|| handle.join());
        waited?;
        match joined {
            Ok(result) => {
                let value = result.map_err(to_py)?;
                report(interrupt.progress())?;
                Ok(value)
            }
            Err(payload) => Err(internal_error(payload)),
        }
    })
}

/// [`interruptible`] for a repeatable call that is usually short (an equilibrium, a rest
/// pose, a linearisation): run inline, without the GIL, under a 20 ms budget, which spares
/// short calls the thread; past the budget it starts again in [`interruptible`].
pub(crate) fn interruptible_short<T: Send>(
    py: Python<'_>,
    progress: Option<&Bound<'_, PyAny>>,
    mut work: impl FnMut(&xjoint::Interrupt) -> xjoint::Result<T> + Send,
) -> PyResult<T> {
    let budget = xjoint::Interrupt::with_deadline(std::time::Instant::now() + std::time::Duration::from_millis(20));
    match py.detach(|| work(&budget)) {
        Err(xjoint::Error::Interrupted { .. }) => {
            let interrupt = xjoint::Interrupt::new();
            interruptible(py, &interrupt, progress, || work(&interrupt))
        }
        done => done.map_err(to_py),
    }
}

/// A bad-input error naming the quantity.
pub(crate) fn input(quantity: &str, reason: String) -> xjoint::Error {
    xjoint::Error::Input { quantity: quantity.into(), reason }
}

/// A test hook: panics (in the calling thread, or in the worker thread of a long call when
/// `in_worker`), to show that a panic reaches Python as `InternalError`.
#[pyfunction]
#[pyo3(signature = (in_worker = false))]
pub(crate) fn _debug_panic(py: Python<'_>, in_worker: bool) -> PyResult<()> {
    guard(|| {
        if in_worker {
            interruptible(py, &xjoint::Interrupt::new(), None, || -> xjoint::Result<()> { panic!("the test hook _debug_panic (worker)") })
        } else {
            panic!("the test hook _debug_panic")
        }
    })
}
