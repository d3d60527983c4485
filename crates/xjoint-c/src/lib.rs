//! The C ABI of xjoint: robots, controllers, the sensor chain and the plant, the analyses
//! (tension distribution, linearisation, stability map: `analysis.rs`), the closed-loop run
//! (`sim.rs`), and spatial robots with their task controller and plant step (`spatial.rs`),
//! behind opaque handles, for control loops written in C or C++ (a TwinCAT
//! module, a ros2_control hardware interface, a microcontroller's main loop).
//! The header `include/xjoint.h` is generated from this crate by cbindgen
//! (`tests/integration/header.rs` fails when it is stale).
//!
//! Rules of every function:
//! - it returns an `int` status: `XJ_OK` (0) or a negative `XjStatus`;
//! - on an error the message is kept in the handle (`xj_*_last_error`) and in
//!   the calling thread (`xj_last_error`, also for constructors that made no handle);
//! - buffers are the caller's, each with its length in values; a length that
//!   is not the one expected is `XJ_ERR_SIZE`, a required pointer that is NULL
//!   `XJ_ERR_NULL`, a NaN or infinite input `XJ_ERR_NON_FINITE`; an optional
//!   input is passed as (NULL, 0); outputs must not overlap inputs;
//! - no Rust panic crosses the boundary: it is caught, returned as
//!   `XJ_ERR_PANIC`, and the handle refuses any further call but its free;
//! - a handle is used by one thread at a time (no locks are taken).
//!
//! Matrices are row-major. Units are SI and radians, as in the core: joint
//! angles alpha [rad] (positive bends to the left, -x), end-effector pose
//! [x, y, gamma] [m, m, rad] in the base frame (x right, y up), tensions [N],
//! forces on the robot at the end effector [f_x, f_y] (or with m_z) [N].
//!
//! Each function's comment says whether it may allocate and whether it may be
//! called from a real-time thread ("Real-time: yes": no allocation, no lock,
//! no system call, on success and on the errors this layer detects; an error
//! raised by the core formats its message, which allocates).

// Every `pub unsafe extern "C" fn` has the same safety contract, stated once above
// (valid handles from this library, buffers of the lengths given); a "# Safety"
// heading on each would repeat it in every function of the header.
#![allow(clippy::missing_safety_doc)]
// The enums' variants are C constants (XJ_OK, XJ_PCTC, ...), named as C names them.
#![allow(non_camel_case_types)]

use std::cell::RefCell;
use std::ffi::{c_char, c_int};
use std::fmt::Write as _;
use std::panic::{catch_unwind, AssertUnwindSafe};

mod analysis;
mod controller;
mod plan;
mod plant;
mod robot;
mod sensors;
mod sim;
mod spatial;
mod spatial_run;
mod trajectory;

pub use analysis::*;
pub use controller::*;
pub use plan::*;
pub use plant::*;
pub use robot::*;
pub use sensors::*;
pub use sim::*;
pub use spatial::*;
pub use spatial_run::*;
pub use trajectory::*;

/// The status every function returns: `XJ_OK` or one of the negative codes.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum XjStatus {
    /// Success.
    XJ_OK = 0,
    /// A required pointer is NULL (or an optional one is NULL with a non-zero length).
    XJ_ERR_NULL = -1,
    /// A buffer's length is not the one expected (too small for an output of variable size).
    XJ_ERR_SIZE = -2,
    /// An input is NaN or infinite.
    XJ_ERR_NON_FINITE = -3,
    /// An input is out of its range, or a description or configuration is wrong
    /// (the message names the field and the reason).
    XJ_ERR_INVALID = -4,
    /// A computation failed: a singular matrix, a non-finite result, no
    /// convergence, a diverging plant.
    XJ_ERR_NUMERICAL = -5,
    /// No tensions within the bounds satisfy the equations.
    XJ_ERR_INFEASIBLE = -6,
    /// A text is not valid UTF-8.
    XJ_ERR_UTF8 = -7,
    /// A call before the one it depends on (e.g. a getter before the evaluation).
    XJ_ERR_STATE = -8,
    /// A Rust panic was caught (a bug: please report it); the handle is unusable but can be freed.
    XJ_ERR_PANIC = -9,
    /// A handle that is not live: freed already (a use after free, a double free), never made by
    /// this library, or a handle of another kind (a robot passed as a plant).
    XJ_ERR_HANDLE = -10,
}

pub(crate) const OK: c_int = XjStatus::XJ_OK as c_int;

/// The size of the error message buffers (bytes, NUL included).
const MESSAGE_BYTES: usize = 512;

/// A fixed-size message buffer: writing into it does not allocate (it truncates).
pub(crate) struct Message {
    bytes: [u8; MESSAGE_BYTES],
    len: usize,
}

impl Message {
    pub(crate) const fn new() -> Self {
        Message { bytes: [0; MESSAGE_BYTES], len: 0 }
    }

    fn set(&mut self, fault: &Fault) {
        self.len = 0;
        let _ = write!(self, "{fault}");
    }

    /// Copies the message with a terminating NUL into `buf` of `cap` bytes (truncated).
    unsafe fn copy_to(&self, buf: *mut c_char, cap: usize) -> c_int {
        if buf.is_null() {
            return XjStatus::XJ_ERR_NULL as c_int;
        }
        if cap == 0 {
            return XjStatus::XJ_ERR_SIZE as c_int;
        }
        let n = self.len.min(cap - 1);
        unsafe {
            std::ptr::copy_nonoverlapping(self.bytes.as_ptr(), buf.cast::<u8>(), n);
            *buf.add(n) = 0;
        }
        OK
    }
}

impl std::fmt::Write for Message {
    fn write_str(&mut self, s: &str) -> std::fmt::Result {
        let room = MESSAGE_BYTES - 1 - self.len;
        let mut take = s.len().min(room);
        while !s.is_char_boundary(take) {
            take -= 1;
        }
        self.bytes[self.len..self.len + take].copy_from_slice(&s.as_bytes()[..take]);
        self.len += take;
        Ok(())
    }
}

thread_local! {
    /// The last error of the calling thread (const-initialised: no allocation).
    static THREAD_ERROR: RefCell<Message> = const { RefCell::new(Message::new()) };
}

/// What went wrong in a call; formatted into a [`Message`] without allocating
/// (except the core's own errors, which carry their message).
#[derive(Debug)]
pub(crate) enum Fault {
    Null(&'static str),
    Size {
        what: &'static str,
        expected: usize,
        got: usize,
    },
    TooSmall {
        what: &'static str,
        needed: usize,
        got: usize,
    },
    NonFinite {
        what: &'static str,
        index: usize,
    },
    Invalid(&'static str, &'static str),
    Utf8(&'static str),
    State(&'static str),
    Poisoned,
    Panic,
    /// Not a live handle of the kind the argument names.
    NotLive(&'static str),
    /// A live handle of another kind.
    WrongKind(&'static str),
    Core(xjoint::Error),
}

impl Fault {
    fn status(&self) -> XjStatus {
        use xjoint::Error as E;
        match self {
            Fault::Null(_) => XjStatus::XJ_ERR_NULL,
            Fault::Size { .. } | Fault::TooSmall { .. } => XjStatus::XJ_ERR_SIZE,
            Fault::NonFinite { .. } => XjStatus::XJ_ERR_NON_FINITE,
            Fault::Invalid(..) => XjStatus::XJ_ERR_INVALID,
            Fault::Utf8(_) => XjStatus::XJ_ERR_UTF8,
            Fault::State(_) => XjStatus::XJ_ERR_STATE,
            Fault::Poisoned | Fault::Panic => XjStatus::XJ_ERR_PANIC,
            Fault::NotLive(_) | Fault::WrongKind(_) => XjStatus::XJ_ERR_HANDLE,
            Fault::Core(e) => match e {
                E::Parse { .. } | E::Invalid { .. } | E::Input { .. } | E::UnknownPreset { .. } | E::Interrupted { .. } => {
                    XjStatus::XJ_ERR_INVALID
                }
                E::Numerical { .. } => XjStatus::XJ_ERR_NUMERICAL,
                E::Infeasible { .. } => XjStatus::XJ_ERR_INFEASIBLE,
            },
        }
    }
}

impl std::fmt::Display for Fault {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Fault::Null(what) => write!(f, "{what}: NULL pointer"),
            Fault::Size { what, expected, got } => write!(f, "{what}: expected {expected} values, got {got}"),
            Fault::TooSmall { what, needed, got } => write!(f, "{what}: room for {got} values, {needed} needed"),
            Fault::NonFinite { what, index } => write!(f, "{what}[{index}]: must be finite"),
            Fault::Invalid(what, reason) => write!(f, "{what}: {reason}"),
            Fault::Utf8(what) => write!(f, "{what}: not valid UTF-8"),
            Fault::State(reason) => f.write_str(reason),
            Fault::Poisoned => f.write_str("this handle caught a panic earlier and is unusable: free it"),
            Fault::Panic => f.write_str("internal error: a Rust panic was caught at the C boundary (please report it)"),
            Fault::NotLive(what) => {
                write!(f, "{what}: not a live handle (freed already, or not made by this library)")
            }
            Fault::WrongKind(what) => write!(f, "{what}: a handle of another kind"),
            Fault::Core(e) => write!(f, "{e}"),
        }
    }
}

impl From<xjoint::Error> for Fault {
    fn from(e: xjoint::Error) -> Self {
        Fault::Core(e)
    }
}

pub(crate) type Res<T> = Result<T, Fault>;

fn set_thread_error(fault: &Fault) {
    let _ = THREAD_ERROR.try_with(|m| {
        if let Ok(mut m) = m.try_borrow_mut() {
            m.set(fault);
        }
    });
}

/// Every handle keeps its last error and whether it caught a panic.
pub(crate) trait Handle {
    fn slot(&mut self) -> &mut ErrorSlot;
}

/// A handle's last error and its poisoned flag.
pub(crate) struct ErrorSlot {
    message: Message,
    poisoned: bool,
}

impl ErrorSlot {
    pub(crate) const fn new() -> Self {
        ErrorSlot { message: Message::new(), poisoned: false }
    }

    /// The handle caught a panic earlier.
    pub(crate) fn poisoned_flag(&self) -> bool {
        self.poisoned
    }
}

/// Runs a function that has no handle (a constructor, a default): the panic
/// guard and the thread's error.
pub(crate) fn guard(f: impl FnOnce() -> Res<()>) -> c_int {
    let fault = match catch_unwind(AssertUnwindSafe(f)) {
        Ok(Ok(())) => return OK,
        Ok(Err(fault)) => fault,
        Err(_) => Fault::Panic,
    };
    set_thread_error(&fault);
    fault.status() as c_int
}

/// The live handles: address -> kind. Every call checks its handles here before it reads
/// them, so that a freed handle, a double free or a handle of another kind (a cast pointer)
/// ends in `XJ_ERR_HANDLE` instead of undefined behaviour. A check takes the lock and looks
/// up without allocating (the real-time calls stay allocation-free); only making a handle
/// inserts. As with malloc, a later handle of the same kind may reuse a freed address.
static LIVE: std::sync::LazyLock<std::sync::Mutex<std::collections::HashMap<usize, std::any::TypeId>>> =
    std::sync::LazyLock::new(Default::default);

fn live() -> std::sync::MutexGuard<'static, std::collections::HashMap<usize, std::any::TypeId>> {
    // a panic while the lock was held cannot leave the map half-written (insert and remove are whole)
    LIVE.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// `h` (non-NULL) is a live handle of kind `H`, else the fault naming the argument `name`.
pub(crate) fn check_live<H: 'static>(h: *const H, name: &'static str) -> Res<()> {
    match live().get(&(h as usize)) {
        Some(kind) if *kind == std::any::TypeId::of::<H>() => Ok(()),
        Some(_) => Err(Fault::WrongKind(name)),
        None => Err(Fault::NotLive(name)),
    }
}

/// Runs `f` on the handle behind `h`: NULL and liveness checks, panic guard, the error
/// into the handle and the thread. A panic poisons the handle.
pub(crate) fn with_handle<H: Handle + 'static>(h: *mut H, name: &'static str, f: impl FnOnce(&mut H) -> Res<()>) -> c_int {
    let checked = if h.is_null() { Err(Fault::Null(name)) } else { check_live(h, name) };
    if let Err(fault) = checked {
        set_thread_error(&fault);
        return fault.status() as c_int;
    }
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: a non-NULL handle made by this library (the crate's contract)
        let handle = unsafe { &mut *h };
        if handle.slot().poisoned {
            return Err(Fault::Poisoned);
        }
        f(handle)
    }));
    let (fault, panicked) = match result {
        Ok(Ok(())) => return OK,
        Ok(Err(fault)) => (fault, false),
        Err(_) => (Fault::Panic, true),
    };
    // SAFETY: as above; the borrow inside the closure has ended
    let slot = unsafe { &mut *h }.slot();
    slot.poisoned |= panicked;
    slot.message.set(&fault);
    set_thread_error(&fault);
    fault.status() as c_int
}

/// Copies a handle's last error message (NUL-terminated, truncated to `cap` bytes).
pub(crate) unsafe fn copy_last_error<H: Handle + 'static>(h: *mut H, buf: *mut c_char, cap: usize) -> c_int {
    if h.is_null() {
        return XjStatus::XJ_ERR_NULL as c_int;
    }
    if let Err(fault) = check_live(h, "handle") {
        return fault.status() as c_int;
    }
    match catch_unwind(AssertUnwindSafe(|| unsafe { (*h).slot().message.copy_to(buf, cap) })) {
        Ok(s) => s,
        Err(_) => XjStatus::XJ_ERR_PANIC as c_int,
    }
}

/// A required input of exactly `expected` finite values.
pub(crate) unsafe fn input<'a>(p: *const f64, len: usize, expected: usize, what: &'static str) -> Res<&'a [f64]> {
    if p.is_null() {
        return Err(Fault::Null(what));
    }
    if len != expected {
        return Err(Fault::Size { what, expected, got: len });
    }
    // SAFETY: the caller gives `len` readable values at `p`
    let s = unsafe { std::slice::from_raw_parts(p, len) };
    finite(s, what)?;
    Ok(s)
}

/// An optional input: None for (NULL, 0), else one of the `allowed` lengths, finite.
pub(crate) unsafe fn optional_input<'a>(p: *const f64, len: usize, allowed: &[usize], what: &'static str) -> Res<Option<&'a [f64]>> {
    if p.is_null() {
        return if len == 0 { Ok(None) } else { Err(Fault::Null(what)) };
    }
    if !allowed.contains(&len) {
        return Err(Fault::Size { what, expected: allowed.first().copied().unwrap_or(0), got: len });
    }
    // SAFETY: as in `input`
    let s = unsafe { std::slice::from_raw_parts(p, len) };
    finite(s, what)?;
    Ok(Some(s))
}

pub(crate) fn finite(s: &[f64], what: &'static str) -> Res<()> {
    match s.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(Fault::NonFinite { what, index }),
        None => Ok(()),
    }
}

pub(crate) fn finite_scalar(v: f64, what: &'static str) -> Res<()> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(Fault::NonFinite { what, index: 0 })
    }
}

/// Checks an output buffer of exactly `expected` values.
pub(crate) fn check_output<T>(p: *mut T, len: usize, expected: usize, what: &'static str) -> Res<()> {
    if p.is_null() {
        return Err(Fault::Null(what));
    }
    if len != expected {
        return Err(Fault::Size { what, expected, got: len });
    }
    Ok(())
}

/// Writes `src` into an output checked by [`check_output`].
pub(crate) unsafe fn write_output<T: Copy>(p: *mut T, src: &[T]) {
    // SAFETY: checked for NULL and length; `copy` tolerates an overlap
    unsafe { std::ptr::copy(src.as_ptr(), p, src.len()) }
}

/// Writes one value through a required pointer.
pub(crate) unsafe fn write_scalar<T>(p: *mut T, v: T, what: &'static str) -> Res<()> {
    if p.is_null() {
        return Err(Fault::Null(what));
    }
    // SAFETY: non-NULL, the caller's contract
    unsafe { p.write(v) };
    Ok(())
}

/// A NUL-terminated UTF-8 text.
pub(crate) unsafe fn text<'a>(p: *const c_char, what: &'static str) -> Res<&'a str> {
    if p.is_null() {
        return Err(Fault::Null(what));
    }
    // SAFETY: the caller gives a NUL-terminated string
    unsafe { std::ffi::CStr::from_ptr(p) }.to_str().map_err(|_| Fault::Utf8(what))
}

/// Puts a new handle in `*out` (set to NULL first, so it is NULL on any error).
pub(crate) unsafe fn make_handle<H: 'static>(out: *mut *mut H, f: impl FnOnce() -> Res<H>) -> c_int {
    if out.is_null() {
        let fault = Fault::Null("out");
        set_thread_error(&fault);
        return fault.status() as c_int;
    }
    // SAFETY: non-NULL, the caller's contract
    unsafe { out.write(std::ptr::null_mut()) };
    guard(|| {
        let h = new_handle(f()?);
        // SAFETY: as above
        unsafe { out.write(h) };
        Ok(())
    })
}

/// A new handle on the heap, registered live (the one way handles are made).
pub(crate) fn new_handle<H: 'static>(value: H) -> *mut H {
    let h = Box::into_raw(Box::new(value));
    live().insert(h as usize, std::any::TypeId::of::<H>());
    h
}

/// Frees a handle made by [`make_handle`]; NULL is accepted and does nothing, as free(NULL).
/// A handle that is not live (a double free) or of another kind is not touched: `XJ_ERR_HANDLE`.
pub(crate) unsafe fn free_handle<H: 'static>(h: *mut H) -> c_int {
    if h.is_null() {
        return OK;
    }
    {
        let mut handles = live();
        let kind = handles.get(&(h as usize)).copied();
        let fault = match kind {
            Some(k) if k == std::any::TypeId::of::<H>() => None,
            Some(_) => Some(Fault::WrongKind("handle")),
            None => Some(Fault::NotLive("handle")),
        };
        if let Some(fault) = fault {
            set_thread_error(&fault);
            return fault.status() as c_int;
        }
        handles.remove(&(h as usize));
    }
    // SAFETY: a live handle made by Box::into_raw in this library, now out of the live set
    match catch_unwind(AssertUnwindSafe(|| drop(unsafe { Box::from_raw(h) }))) {
        Ok(()) => OK,
        Err(_) => XjStatus::XJ_ERR_PANIC as c_int,
    }
}

/// Copies the calling thread's last error message (NUL-terminated, truncated
/// to `cap` bytes): the error of a constructor, which made no handle, or of
/// any call made from this thread.
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_last_error(buf: *mut c_char, cap: usize) -> c_int {
    match catch_unwind(AssertUnwindSafe(|| {
        THREAD_ERROR.with(|m| match m.try_borrow() {
            Ok(m) => unsafe { m.copy_to(buf, cap) },
            Err(_) => XjStatus::XJ_ERR_STATE as c_int,
        })
    })) {
        Ok(s) => s,
        Err(_) => XjStatus::XJ_ERR_PANIC as c_int,
    }
}

/// The ABI version: `XJ_ABI_VERSION` of the header the library was built with,
/// to compare with the header a program was compiled against.
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_abi_version(out: *mut u32) -> c_int {
    guard(|| unsafe { write_scalar(out, XJ_ABI_VERSION, "out") })
}

/// Version of this ABI (incremented on any incompatible change).
pub const XJ_ABI_VERSION: u32 = 1;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_becomes_a_status_and_poisons_the_handle() {
        struct H(ErrorSlot);
        impl Handle for H {
            fn slot(&mut self) -> &mut ErrorSlot {
                &mut self.0
            }
        }
        let mut on_stack = H(ErrorSlot::new());
        assert_eq!(with_handle(&mut on_stack, "h", |_| Ok(())), XjStatus::XJ_ERR_HANDLE as c_int, "not made by the library");
        let h = new_handle(H(ErrorSlot::new()));
        let prev = std::panic::take_hook();
        std::panic::set_hook(Box::new(|_| {}));
        let s = with_handle(h, "h", |_| panic!("boom"));
        std::panic::set_hook(prev);
        assert_eq!(s, XjStatus::XJ_ERR_PANIC as c_int);
        assert!(unsafe { &*h }.0.poisoned);
        let s = with_handle(h, "h", |_| Ok(()));
        assert_eq!(s, XjStatus::XJ_ERR_PANIC as c_int, "a poisoned handle refuses calls");
        assert_eq!(guard(|| panic!("boom")), XjStatus::XJ_ERR_PANIC as c_int);
        assert_eq!(unsafe { free_handle(h) }, OK, "a poisoned handle can be freed");
        assert_eq!(unsafe { free_handle(h) }, XjStatus::XJ_ERR_HANDLE as c_int, "once");
        assert_eq!(with_handle(h, "h", |_| Ok(())), XjStatus::XJ_ERR_HANDLE as c_int, "and not used after");
    }

    #[test]
    fn messages_truncate_at_a_character_boundary() {
        let mut m = Message::new();
        let long = "é".repeat(600);
        let _ = m.write_str(&long);
        assert!(m.len < MESSAGE_BYTES && std::str::from_utf8(&m.bytes[..m.len]).is_ok());
        let mut buf = [0 as c_char; 5];
        assert_eq!(unsafe { m.copy_to(buf.as_mut_ptr(), 5) }, OK);
        assert_eq!(buf[4], 0);
    }
}
