//! Logging through the importer's callback (FMI 2 variadic logger or FMI 3
//! `logMessage`), filtered by the categories the importer enabled.

use std::ffi::{c_int, c_void, CString};

use crate::Status;

/// FMI 2 `fmi2CallbackLogger` (variadic) and FMI 3 `fmi3LogMessageCallback`, from the
/// one set of FMI C types (fmi-import's).
pub use fmi_import::types::{
    Fmi2CallbackLogger as Fmi2Logger, Fmi3LogMessageCallback as Fmi3Logger,
};

#[derive(Clone, Copy)]
pub(crate) enum Callback {
    None,
    Fmi2 {
        logger: Fmi2Logger,
        env: *mut c_void,
    },
    Fmi3 {
        logger: Fmi3Logger,
        env: *mut c_void,
    },
}

/// A declared log category: its position in the table's `[[log_category]]` list and
/// its name. Generated per model (`category::LOG_SOLVER`), never typed as a string.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Category {
    pub index: u8,
    pub name: &'static str,
}

impl Category {
    pub const fn new(index: u8, name: &'static str) -> Self {
        Self { index, name }
    }
}

/// A view of an instance's logger handed to the model.
pub struct Log {
    pub(crate) callback: Callback,
    pub(crate) instance_name: CString,
    pub(crate) logging_on: bool,
    /// Bit i set: category i of `ModelInfo::log_categories` enabled.
    pub(crate) enabled: u64,
    pub(crate) categories: &'static [&'static str],
}

// SAFETY-relevant: the environment pointers are opaque tokens owned by the importer,
// which the FMI standard lets us pass back from any thread the importer calls us on.
unsafe impl Send for Log {}

impl Log {
    /// A logger that drops every message: for driving a [`crate::Model`] directly
    /// (benchmarks, unit tests) without an importer.
    pub fn silent() -> Self {
        Log {
            callback: Callback::None,
            instance_name: CString::default(),
            logging_on: false,
            enabled: 0,
            categories: &[],
        }
    }

    pub(crate) fn category_index(&self, name: &str) -> Option<usize> {
        self.categories.iter().position(|c| *c == name)
    }

    fn index_enabled(&self, index: Option<usize>) -> bool {
        self.on() && self.category_bit(index)
    }

    /// The category's bit, whatever the switch.
    fn category_bit(&self, index: Option<usize>) -> bool {
        matches!(index, Some(i) if i < 64 && self.enabled & (1 << i) != 0)
    }

    /// Whether messages of `category` reach the importer (check before formatting
    /// anything expensive).
    pub fn enabled(&self, category: Category) -> bool {
        self.index_enabled(Some(usize::from(category.index)))
    }

    /// Sends `message` in `category` if that category is enabled.
    pub fn log(&self, status: Status, category: Category, message: &str) {
        if self.enabled(category) {
            self.emit(status, category.name, message);
        }
    }

    /// The export layer's own categories (`logStatusWarning`, `logCalls`), by name:
    /// a model that does not declare one simply never enables it.
    pub(crate) fn enabled_name(&self, name: &str) -> bool {
        // the switch first: the name is searched for (on every call, for `logCalls`)
        // only when logging is on
        self.on() && self.category_bit(self.category_index(name))
    }

    fn on(&self) -> bool {
        self.logging_on && !matches!(self.callback, Callback::None)
    }

    pub(crate) fn log_name(&self, status: Status, name: &str, message: &str) {
        if self.enabled_name(name) {
            self.emit(status, name, message);
        }
    }

    /// Whether warnings (`logStatusWarning`) reach the importer.
    pub fn warnings_enabled(&self) -> bool {
        self.enabled_name("logStatusWarning")
    }

    pub fn warning(&self, message: &str) {
        self.log_name(Status::Warning, "logStatusWarning", message);
    }

    /// Errors are always reported when a logger exists: the FMI standards ask for the
    /// reason of an Error status even when debug logging is off.
    pub(crate) fn error(&self, status: Status, message: &str) {
        self.emit(status, "logStatusError", message);
    }

    fn emit(&self, status: Status, category: &str, message: &str) {
        // Interior NUL bytes cannot cross the C boundary; replace them.
        let msg = CString::new(message.replace('\0', "?")).unwrap_or_default();
        let cat = CString::new(category.replace('\0', "?")).unwrap_or_default();
        match self.callback {
            Callback::None => {}
            Callback::Fmi2 { logger, env } => {
                // The FMI 2 logger is printf-like. Importers that format (fmpy's proxy,
                // the Reference FMUs' loggers) and importers that print the format string
                // as-is (plain ctypes callbacks) must both show the message, so it goes
                // as the format itself with every '%' doubled, and no varargs.
                let fmt =
                    CString::new(message.replace('\0', "?").replace('%', "%%")).unwrap_or_default();
                // SAFETY: the importer gave us this callback in fmi2Instantiate; all strings
                // are NUL-terminated and outlive the call; the format has no conversions.
                unsafe {
                    logger(
                        env,
                        self.instance_name.as_ptr(),
                        status as c_int,
                        cat.as_ptr(),
                        fmt.as_ptr(),
                    )
                };
            }
            Callback::Fmi3 { logger, env } => {
                // SAFETY: callback from fmi3Instantiate*; strings valid for the call.
                unsafe { logger(env, status as c_int, cat.as_ptr(), msg.as_ptr()) };
            }
        }
    }
}
