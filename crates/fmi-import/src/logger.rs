//! The logger callbacks handed to FMUs, for FMI 2 and FMI 3, and where their messages go.
//!
//! FMI 2's `fmi2CallbackLogger` is C-variadic (printf style). Stable Rust cannot define a
//! variadic function, so [`fmi2_logger`] returns a small C function (csrc/fmi2_logger.c,
//! compiled by build.rs) that has exactly that type, formats the message with vsnprintf
//! and calls [`fmi_import_fmi2_log_message`] with the finished text. FMI 3's
//! `fmi3LogMessageCallback` is not variadic and is defined here; it has no instance name
//! argument, so the [`LogContext`] carries it.
//!
//! The environment pointer (`componentEnvironment` / `instanceEnvironment`) must be null
//! or point at a [`LogContext`] that outlives the FMU instance.

use std::ffi::{c_char, c_int, c_void, CStr};
use std::io::Write;
use std::sync::{Arc, Mutex};

use crate::error::Status;
use crate::types::{Fmi2CallbackLogger, Fmi3LogMessageCallback};

/// One message an FMU logged.
#[derive(Debug, Clone, PartialEq)]
pub struct LogMessage {
    /// The instance name (FMI 2: as the FMU passed it; FMI 3: from the context).
    pub instance: String,
    /// The raw status (0 OK ... 4 Fatal).
    pub status: i32,
    /// The category.
    pub category: String,
    /// The formatted message.
    pub message: String,
}

/// A store of captured messages (for tests and tools that inspect what an FMU said).
#[derive(Debug, Default)]
pub struct LogSink {
    msgs: Mutex<Vec<LogMessage>>,
}

impl LogSink {
    /// An empty sink.
    pub const fn new() -> LogSink {
        LogSink {
            msgs: Mutex::new(Vec::new()),
        }
    }

    /// Appends a message.
    pub fn push(&self, m: LogMessage) {
        self.msgs.lock().unwrap_or_else(|e| e.into_inner()).push(m);
    }

    /// Removes and returns every message captured so far.
    pub fn take(&self) -> Vec<LogMessage> {
        std::mem::take(&mut *self.msgs.lock().unwrap_or_else(|e| e.into_inner()))
    }
}

/// What the environment pointer of either FMI version points at: where messages go.
pub enum LogContext {
    /// Printed to stderr as `[instance] Status category: message`; messages with status
    /// OK only when `verbose` (debug logging), warnings and errors always.
    Stderr {
        /// The instance name shown in front of each message (FMI 3, or an FMI 2 FMU
        /// that passes an empty name).
        instance: String,
        /// Show messages with status OK too.
        verbose: bool,
    },
    /// Stored in the sink.
    Capture {
        /// The instance name recorded with FMI 3 messages.
        instance: String,
        /// Where the messages go.
        sink: Arc<LogSink>,
    },
    /// Passed to a function (usable in a `static`: `LogContext::Function(f)`).
    Function(fn(&LogMessage)),
}

impl LogContext {
    /// The environment pointer to give the FMU for this context.
    pub fn as_env(&self) -> *mut c_void {
        (self as *const LogContext).cast_mut().cast()
    }

    fn instance(&self) -> &str {
        match self {
            LogContext::Stderr { instance, .. } | LogContext::Capture { instance, .. } => instance,
            LogContext::Function(_) => "",
        }
    }

    fn deliver(&self, m: LogMessage) {
        match self {
            LogContext::Stderr { verbose, .. } => {
                let status = Status::from_raw(m.status);
                if status == Status::Ok && !verbose {
                    return;
                }
                // Never panic inside a callback called from C (a closed stderr is ignored).
                let _ = writeln!(
                    std::io::stderr(),
                    "[{}] {status} {}: {}",
                    m.instance,
                    m.category,
                    m.message
                );
            }
            LogContext::Capture { sink, .. } => sink.push(m),
            LogContext::Function(f) => f(&m),
        }
    }
}

fn text(p: *const c_char) -> String {
    if p.is_null() {
        String::new()
    } else {
        // SAFETY: the FMU (or the C shim) passes NUL-terminated strings valid for the call.
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

fn emit(env: *mut c_void, name: Option<String>, status: c_int, category: &str, message: String) {
    // SAFETY: env is null or the LogContext the importer passed at instantiation, which
    // outlives the instance (module documentation).
    let ctx = unsafe { (env as *const LogContext).as_ref() };
    let instance = name
        .filter(|n| !n.is_empty())
        .unwrap_or_else(|| ctx.map(|c| c.instance().to_string()).unwrap_or_default());
    let m = LogMessage {
        instance,
        status,
        category: category.to_string(),
        message,
    };
    match ctx {
        Some(c) => c.deliver(m),
        None => LogContext::Stderr {
            instance: String::new(),
            verbose: true,
        }
        .deliver(m),
    }
}

/// Called by the C shim with the formatted message. Not for direct use.
#[doc(hidden)]
#[no_mangle]
pub extern "C" fn fmi_import_fmi2_log_message(
    env: *mut c_void,
    instance_name: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    // A panic must not unwind into C: it is caught and the message dropped.
    let _ = std::panic::catch_unwind(|| {
        emit(
            env,
            Some(text(instance_name)),
            status,
            &text(category),
            text(message),
        )
    });
}

extern "C" {
    // csrc/fmi2_logger.c: the variadic fmi2CallbackLogger.
    fn fmi_import_fmi2_logger(
        env: *mut c_void,
        instance_name: *const c_char,
        status: c_int,
        category: *const c_char,
        message: *const c_char,
        ...
    );
}

/// The FMI 2 logger: its `componentEnvironment` must be null or a [`LogContext`].
pub fn fmi2_logger() -> Fmi2CallbackLogger {
    fmi_import_fmi2_logger
}

unsafe extern "C" fn fmi3_log_message(
    env: *mut c_void,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    let _ = std::panic::catch_unwind(|| emit(env, None, status, &text(category), text(message)));
}

/// The FMI 3 logger: its `instanceEnvironment` must be null or a [`LogContext`].
pub fn fmi3_logger() -> Fmi3LogMessageCallback {
    fmi3_log_message
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ctx() -> (LogContext, Arc<LogSink>) {
        let sink = Arc::new(LogSink::new());
        (
            LogContext::Capture {
                instance: "ctx".into(),
                sink: sink.clone(),
            },
            sink,
        )
    }

    #[test]
    fn fmi2_shim_formats_printf_arguments() {
        let (c, sink) = ctx();
        let log = fmi2_logger();
        // SAFETY: valid strings and printf arguments matching the format.
        unsafe {
            log(
                c.as_env(),
                c"inst".as_ptr(),
                1,
                c"cat".as_ptr(),
                c"%s = %d (%.1f%%)".as_ptr(),
                c"x".as_ptr(),
                42 as c_int,
                2.5f64,
            );
            log(
                c.as_env(),
                c"".as_ptr(),
                0,
                c"plain".as_ptr(),
                c"%s".as_ptr(),
                c"no conversions left: %d".as_ptr(),
            );
        }
        let m = sink.take();
        assert_eq!(m.len(), 2);
        assert_eq!(m[0].instance, "inst");
        assert_eq!(m[0].status, 1);
        assert_eq!(m[0].category, "cat");
        assert_eq!(m[0].message, "x = 42 (2.5%)");
        // An empty FMI 2 instance name: the context's name.
        assert_eq!(m[1].instance, "ctx");
        assert_eq!(m[1].message, "no conversions left: %d");
    }

    #[test]
    fn fmi2_shim_long_message_uses_the_heap() {
        let (c, sink) = ctx();
        let long = std::ffi::CString::new("y".repeat(10_000)).unwrap();
        // SAFETY: valid strings, one %s argument.
        unsafe {
            fmi2_logger()(
                c.as_env(),
                c"inst".as_ptr(),
                3,
                c"cat".as_ptr(),
                c"<%s>".as_ptr(),
                long.as_ptr(),
            );
        }
        let m = sink.take();
        assert_eq!(m[0].message.len(), 10_002);
        assert!(m[0].message.starts_with("<y") && m[0].message.ends_with("y>"));
    }

    #[test]
    fn fmi3_logger_and_function_context() {
        static GOT: Mutex<Vec<String>> = Mutex::new(Vec::new());
        fn record(m: &LogMessage) {
            GOT.lock()
                .unwrap()
                .push(format!("{} {}", m.status, m.message));
        }
        static CTX: LogContext = LogContext::Function(record);
        // SAFETY: valid strings; CTX is static.
        unsafe { fmi3_logger()(CTX.as_env(), 3, c"c".as_ptr(), c"bad".as_ptr()) };
        assert_eq!(*GOT.lock().unwrap(), ["3 bad"]);
    }
}
