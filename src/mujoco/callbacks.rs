//! MuJoCo's error and warning handlers, routed into Rust.
//!
//! `mju_error` in MuJoCo 2.2 calls the user handler and, if it returns, carries on as if the
//! error had not happened (with the default handler it exits the process). Our handler therefore
//! never returns: it unwinds (ABI "C-unwind") through MuJoCo's frames back to [`guarded`], which
//! turns it into [`MjError::Engine`]. MuJoCo's C frames hold no resources that need cleaning up;
//! the `mjData` involved is marked poisoned by the caller until it is reset.
//! Warnings are recorded per thread and read back after each call.
use super::error::MjError;
use super::ffi;
use std::cell::RefCell;
use std::ffi::{c_char, CStr};
use std::panic::{self, AssertUnwindSafe};
use std::sync::Once;

/// Payload of the unwind raised by the error handler.
struct EngineFatal(String);

thread_local! {
    static LAST_WARNING: RefCell<Option<String>> = const { RefCell::new(None) };
}

fn message_from(msg: *const c_char) -> String {
    if msg.is_null() {
        return String::from("(no message)");
    }
    // SAFETY: MuJoCo passes a NUL-terminated string that lives for the duration of the call.
    unsafe { CStr::from_ptr(msg) }.to_string_lossy().into_owned()
}

unsafe extern "C-unwind" fn on_error(msg: *const c_char) {
    // resume_unwind does not run the panic hook, so nothing is printed here: the message is
    // carried to `guarded`, which reports it with context.
    panic::resume_unwind(Box::new(EngineFatal(message_from(msg))));
}

unsafe extern "C" fn on_warning(msg: *const c_char) {
    let text = message_from(msg);
    LAST_WARNING.with(|w| *w.borrow_mut() = Some(text));
}

/// Installs the handlers once per process.
pub(crate) fn install() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // SAFETY: the two globals are plain function-pointer variables in libmujoco; they are
        // written once here, before any other MuJoCo call of this process (every entry point of
        // the wrapper calls `install` first), and `Once` excludes concurrent writers.
        unsafe {
            ffi::mju_user_error = Some(on_error);
            ffi::mju_user_warning = Some(on_warning);
        }
    });
}

/// Takes the last warning text MuJoCo printed on this thread, if any.
pub(crate) fn take_warning() -> Option<String> {
    LAST_WARNING.with(|w| w.borrow_mut().take())
}

/// Runs `f` (a MuJoCo call), turning an engine error raised inside it into [`MjError::Engine`].
pub(crate) fn guarded<R>(context: impl FnOnce() -> String, f: impl FnOnce() -> R) -> Result<R, MjError> {
    install();
    match panic::catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => Ok(r),
        Err(payload) => match payload.downcast::<EngineFatal>() {
            Ok(fatal) => Err(MjError::Engine { context: context(), message: fatal.0 }),
            Err(other) => panic::resume_unwind(other),
        },
    }
}
