//! Logger callbacks: FMU messages go to stderr, prefixed with the instance name.
//!
//! FMI 2's `fmi2CallbackLogger` is variadic (`const char* message, ...`, printf style).
//! Stable Rust cannot define a variadic function, so the callback is defined with the
//! five fixed arguments only and stored in the callback struct as the variadic pointer
//! type. On x86_64 System V (the only platform this harness loads binaries for:
//! `binaries/linux64`, `binaries/x86_64-linux`) a variadic call passes the fixed
//! arguments exactly as a non-variadic call does (the extra `%al` vector-register count
//! is ignored by a non-variadic callee), so the callee reads them correctly. The
//! variadic arguments cannot be read, so the message is printed as the format string
//! itself; `%%` is shown as `%`. Most FMUs (the Reference FMUs, the HillMuscle FMU)
//! format the message themselves and pass it without further arguments.
//!
//! FMI 3's `fmi3LogMessageCallback` is not variadic and has no instance name argument;
//! the instance environment pointer carries it.

use std::ffi::{c_char, c_int, c_void, CStr};
use std::io::Write;

use crate::error::Status;

/// What the environment pointer of either FMI version points at.
pub struct LogContext {
    /// The instance name shown in front of each message.
    pub instance: String,
    /// Whether messages with status OK are shown (debug logging); warnings and errors
    /// are always shown.
    pub verbose: bool,
}

fn text(p: *const c_char) -> String {
    if p.is_null() {
        String::new()
    } else {
        // SAFETY: the FMU passes NUL-terminated strings valid for the call.
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

fn emit(
    ctx: *mut c_void,
    name: Option<String>,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    let status = Status::from_raw(status);
    // SAFETY: ctx is the LogContext box we passed at instantiation (or null).
    let ctx = unsafe { (ctx as *const LogContext).as_ref() };
    let verbose = ctx.map(|c| c.verbose).unwrap_or(true);
    if status == Status::Ok && !verbose {
        return;
    }
    let instance = name
        .filter(|n| !n.is_empty())
        .or_else(|| ctx.map(|c| c.instance.clone()))
        .unwrap_or_default();
    let message = text(message).replace("%%", "%");
    // Never panic inside a callback called from C (a closed stderr is ignored).
    let _ = writeln!(
        std::io::stderr(),
        "[{instance}] {status} {}: {message}",
        text(category)
    );
}

/// The FMI 2 logger (see the module documentation for why it is declared non-variadic).
pub extern "C" fn fmi2_logger(
    env: *mut c_void,
    instance_name: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    emit(env, Some(text(instance_name)), status, category, message);
}

/// The FMI 3 logger.
pub extern "C" fn fmi3_logger(
    env: *mut c_void,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    emit(env, None, status, category, message);
}
