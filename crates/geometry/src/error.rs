//! The one error type of `dexplan-geometry`.

use std::fmt;

/// Where a problem was found: a file (or `<memory>`), optionally a line or element.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Origin {
    /// File path as the user gave it, or `<memory>` for in-memory data.
    pub file: String,
    /// 1-based line number for text formats, when known.
    pub line: Option<usize>,
}

impl Origin {
    /// An origin naming a file, without a line.
    pub fn file(file: impl Into<String>) -> Self {
        Self { file: file.into(), line: None }
    }

    /// The same origin at a given 1-based line.
    pub fn at_line(&self, line: usize) -> Self {
        Self { file: self.file.clone(), line: Some(line) }
    }
}

impl fmt::Display for Origin {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(line) => write!(f, "{}: line {}", self.file, line),
            None => write!(f, "{}", self.file),
        }
    }
}

/// Errors of `dexplan-geometry`. Every variant names what was wrong and where.
#[non_exhaustive]
#[derive(Debug, thiserror::Error)]
pub enum GeometryError {
    /// The file could not be opened, read or written.
    #[error("{file}: {message}")]
    Io {
        /// File path as given.
        file: String,
        /// What the operating system said.
        message: String,
    },
    /// The file content does not follow its format.
    #[error("{origin}: {message}")]
    Parse {
        /// Where the problem was found.
        origin: Origin,
        /// What is wrong.
        message: String,
    },
    /// The file's format is not one dexplan reads or writes (or a variant of it that is not supported).
    #[error("{file}: {message}")]
    UnsupportedFormat {
        /// File path as given.
        file: String,
        /// What is unsupported and what is.
        message: String,
    },
    /// An argument or data value is not usable (NaN, empty, out of range, mismatched lengths).
    #[error("{0}")]
    InvalidInput(String),
    /// A robot or hand description is inconsistent (unknown link or joint, bad limits, missing mesh).
    #[error("{origin}: {message}")]
    Model {
        /// Where the problem was found (file and, in the message, the element).
        origin: Origin,
        /// What is wrong.
        message: String,
    },
}

impl GeometryError {
    /// Shorthand for [`GeometryError::InvalidInput`].
    pub fn invalid(message: impl Into<String>) -> Self {
        Self::InvalidInput(message.into())
    }

    /// Shorthand for [`GeometryError::Parse`].
    pub fn parse(origin: &Origin, message: impl Into<String>) -> Self {
        Self::Parse { origin: origin.clone(), message: message.into() }
    }

    /// An I/O error on a file, keeping only the operating system's message.
    pub fn io(file: impl Into<String>, err: &std::io::Error) -> Self {
        Self::Io { file: file.into(), message: err.to_string() }
    }

    /// Whether this error was caused by the user's input (files, arguments),
    /// as opposed to an internal failure. All current variants are input errors.
    pub fn is_input_error(&self) -> bool {
        true
    }
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, GeometryError>;
