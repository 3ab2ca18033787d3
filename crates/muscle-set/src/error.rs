//! The one error type of the readers: where (file, line, muscle) and what.

use std::fmt;

use hill_physics::params::ParamError;

/// A refused input, with where it was found. Displayed as
/// `FILE:LINE: CLASS "MUSCLE": WHAT`, e.g.
/// `tiny.osim:6: Millard2012EquilibriumMuscle "soleus_r": missing required property <optimal_fiber_length>`.
#[derive(Debug, Clone, PartialEq)]
pub struct Error {
    /// The file (path or label given to the parser); empty when not from a file.
    pub source: Box<str>,
    /// 1-based line in the file, when known.
    pub line: Option<usize>,
    /// The muscle concerned, when known.
    pub muscle: Option<Box<str>>,
    /// The muscle's class (OpenSim element name, or `table`), when known.
    pub class: Option<Box<str>>,
    /// What is wrong.
    pub kind: ErrorKind,
}

/// What is wrong with an input.
#[derive(Debug, Clone, PartialEq)]
pub enum ErrorKind {
    /// The file could not be read.
    Io(Box<str>),
    /// Not well-formed XML (quick-xml's message).
    Xml(Box<str>),
    /// Not valid TOML, or of the wrong shape (the TOML parser's message).
    Toml(Box<str>),
    /// A key of the TOML table that is not a known one.
    UnknownKey(Box<str>),
    /// No `<Model>` / `<ForceSet>` / `<objects>` where the OpenSim format has them.
    MissingElement(Box<str>),
    /// A muscle of an OpenSim class this reader does not support.
    UnsupportedClass(Box<str>),
    /// Muscles of unsupported classes, all of them: `name (class, line N)`, comma separated.
    UnsupportedClasses(Box<str>),
    /// A required property is absent.
    Missing(Box<str>),
    /// A property that is not a number.
    NotANumber { property: Box<str>, text: Box<str> },
    /// A property that must be finite and > 0 and is not.
    NotPositive { property: Box<str>, value: f64 },
    /// A value HillMuscle refuses (outside its supported ranges).
    Param(ParamError),
    /// No muscle in the file.
    NoMuscles,
    /// A second muscle of the same name.
    DuplicateName,
    /// Anything else, in words.
    Invalid(Box<str>),
}

impl Error {
    pub(crate) fn new(source: &str, kind: ErrorKind) -> Self {
        Error {
            source: source.into(),
            line: None,
            muscle: None,
            class: None,
            kind,
        }
    }

    pub(crate) fn at_line(mut self, line: usize) -> Self {
        self.line = Some(line);
        self
    }

    pub(crate) fn with_muscle(mut self, name: &str, class: &str) -> Self {
        self.muscle = Some(name.into());
        self.class = Some(class.into());
        self
    }
}

impl fmt::Display for ErrorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ErrorKind::Io(e) => write!(f, "cannot read the file: {e}"),
            ErrorKind::Xml(e) => write!(f, "malformed XML: {e}"),
            ErrorKind::Toml(e) => write!(f, "invalid muscle table: {e}"),
            ErrorKind::UnknownKey(k) => write!(f, "unknown key `{k}`"),
            ErrorKind::MissingElement(e) => write!(f, "no <{e}> element"),
            ErrorKind::UnsupportedClass(c) => write!(
                f,
                "unsupported muscle class <{c}> (supported: Thelen2003Muscle, \
                 Millard2012EquilibriumMuscle, DeGrooteFregly2016Muscle; leave it out of the \
                 set with the package tool's --skip-unsupported)"
            ),
            ErrorKind::UnsupportedClasses(list) => write!(
                f,
                "muscles of unsupported classes: {list} (supported: Thelen2003Muscle, \
                 Millard2012EquilibriumMuscle, DeGrooteFregly2016Muscle; leave them out of \
                 the set with the package tool's --skip-unsupported)"
            ),
            ErrorKind::Missing(p) => write!(f, "missing required property <{p}>"),
            ErrorKind::NotANumber { property, text } => {
                write!(f, "<{property}> = {text:?} is not a number")
            }
            ErrorKind::NotPositive { property, value } => {
                write!(f, "{property} = {value} must be finite and > 0")
            }
            ErrorKind::Param(e) => write!(f, "{e}"),
            ErrorKind::NoMuscles => write!(f, "no muscles"),
            ErrorKind::DuplicateName => write!(f, "a second muscle of this name"),
            ErrorKind::Invalid(e) => write!(f, "{e}"),
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if !self.source.is_empty() {
            write!(f, "{}", self.source)?;
            if let Some(line) = self.line {
                write!(f, ":{line}")?;
            }
            write!(f, ": ")?;
        } else if let Some(line) = self.line {
            write!(f, "line {line}: ")?;
        }
        match (&self.class, &self.muscle) {
            (Some(c), Some(m)) => write!(f, "{c} \"{m}\": ")?,
            (None, Some(m)) => write!(f, "muscle \"{m}\": ")?,
            (Some(c), None) => write!(f, "{c}: ")?,
            (None, None) => {}
        }
        write!(f, "{}", self.kind)
    }
}

impl std::error::Error for Error {}

/// 1-based line of byte offset `pos` in `text`.
pub(crate) fn line_of(text: &str, pos: usize) -> usize {
    let pos = pos.min(text.len());
    text.as_bytes()[..pos]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}
