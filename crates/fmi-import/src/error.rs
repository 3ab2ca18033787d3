//! The one error type of the harness. Every failure names what failed: the FMU (file or
//! instance), the function and, for FMI calls, the status the FMU returned.

use std::fmt;
use std::path::PathBuf;

/// Result alias used throughout the crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// An FMI status as returned by an FMU (FMI 2 and FMI 3 share the first five values).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    /// fmi2OK / fmi3OK
    Ok,
    /// fmi2Warning / fmi3Warning
    Warning,
    /// fmi2Discard / fmi3Discard
    Discard,
    /// fmi2Error / fmi3Error
    Error,
    /// fmi2Fatal / fmi3Fatal
    Fatal,
    /// fmi2Pending (asynchronous doStep, FMI 2 only)
    Pending,
    /// A value outside the standard's range.
    Unknown(i32),
}

impl Status {
    /// Maps the C integer to a status.
    pub fn from_raw(raw: i32) -> Status {
        match raw {
            0 => Status::Ok,
            1 => Status::Warning,
            2 => Status::Discard,
            3 => Status::Error,
            4 => Status::Fatal,
            5 => Status::Pending,
            other => Status::Unknown(other),
        }
    }

    /// OK and Warning are successes.
    pub fn is_success(self) -> bool {
        matches!(self, Status::Ok | Status::Warning)
    }
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Status::Ok => write!(f, "OK"),
            Status::Warning => write!(f, "Warning"),
            Status::Discard => write!(f, "Discard"),
            Status::Error => write!(f, "Error"),
            Status::Fatal => write!(f, "Fatal"),
            Status::Pending => write!(f, "Pending"),
            Status::Unknown(v) => write!(f, "unknown status {v}"),
        }
    }
}

/// Everything that can go wrong in the harness.
#[derive(Debug)]
pub enum Error {
    /// A file could not be read or written.
    Io {
        /// The file concerned.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The .fmu is not a readable zip archive.
    Zip {
        /// The .fmu file.
        fmu: PathBuf,
        /// What the zip reader said.
        message: String,
    },
    /// modelDescription.xml is missing, malformed or lacks required content.
    ModelDescription {
        /// The .fmu file.
        fmu: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The shared library is missing or cannot be loaded.
    Binary {
        /// The model identifier.
        fmu: String,
        /// The library path inside the unpacked FMU.
        path: PathBuf,
        /// What the loader said.
        message: String,
    },
    /// A function the harness needs is not exported by the shared library.
    MissingSymbol {
        /// The model identifier.
        fmu: String,
        /// The C function name.
        function: String,
    },
    /// An FMI call returned a non-success status (or a null instance).
    Call {
        /// The instance name.
        instance: String,
        /// The C function name.
        function: &'static str,
        /// The returned status.
        status: Status,
    },
    /// A variable name that the FMU does not declare, or one used in a way its type or
    /// causality does not allow.
    Variable {
        /// The instance (or FMU) name.
        instance: String,
        /// The variable name.
        variable: String,
        /// What is wrong.
        message: String,
    },
    /// A bad configuration: command line, system file, CSV input.
    Config(String),
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Io { path, source } => write!(f, "{}: {source}", path.display()),
            Error::Zip { fmu, message } => {
                write!(
                    f,
                    "{}: not a readable FMU archive: {message}",
                    fmu.display()
                )
            }
            Error::ModelDescription { fmu, message } => {
                write!(f, "{}: modelDescription.xml: {message}", fmu.display())
            }
            Error::Binary { fmu, path, message } => write!(
                f,
                "FMU {fmu}: cannot load shared library {}: {message}",
                path.display()
            ),
            Error::MissingSymbol { fmu, function } => {
                write!(
                    f,
                    "FMU {fmu}: the shared library does not export {function}"
                )
            }
            Error::Call {
                instance,
                function,
                status,
            } => write!(f, "instance '{instance}': {function} returned {status}"),
            Error::Variable {
                instance,
                variable,
                message,
            } => write!(f, "'{instance}.{variable}': {message}"),
            Error::Config(m) => write!(f, "{m}"),
        }
    }
}

impl std::error::Error for Error {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Error::Io { source, .. } => Some(source),
            _ => None,
        }
    }
}

impl Error {
    /// Shorthand for an I/O error on `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Error {
        Error::Io {
            path: path.into(),
            source,
        }
    }
}
