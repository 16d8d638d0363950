//! The library's errors: each names the file, and the line and field where known.

use std::fmt;
use std::path::{Path, PathBuf};

/// A location in a user's file: the path, and a line (1-based) when known.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Location {
    /// The file.
    pub path: PathBuf,
    /// 1-based line number, when known.
    pub line: Option<usize>,
    /// 1-based column number, when known.
    pub column: Option<usize>,
}

impl Location {
    /// A location that names only the file.
    pub fn file(path: impl Into<PathBuf>) -> Self {
        Self {
            path: path.into(),
            line: None,
            column: None,
        }
    }

    /// A location at a line of a file.
    pub fn line(path: impl Into<PathBuf>, line: usize) -> Self {
        Self {
            path: path.into(),
            line: Some(line),
            column: None,
        }
    }
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.path.display())?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
            if let Some(column) = self.column {
                write!(f, ":{column}")?;
            }
        }
        Ok(())
    }
}

/// Everything that can go wrong in strahl, with where it went wrong.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be read.
    #[error("{}: cannot read: {error}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The cause.
        error: std::io::Error,
    },
    /// A file could not be written.
    #[error("{}: cannot write: {message}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// A file is not well-formed (syntax, types, unknown keys).
    #[error("{location}: {message}")]
    Parse {
        /// Where.
        location: Location,
        /// What.
        message: String,
    },
    /// A value is well-formed but not acceptable.
    #[error("{location}: {field}: {message}")]
    Invalid {
        /// Where.
        location: Location,
        /// The key path of the offending value, e.g. `objects[2].radius`.
        field: String,
        /// What is wrong with it.
        message: String,
    },
    /// A command-line value is not acceptable.
    #[error("{flag}: {message}")]
    Argument {
        /// The flag, e.g. `--width`.
        flag: String,
        /// What is wrong with it.
        message: String,
    },
    /// No GPU adapter or device could be used, or the GPU failed.
    #[error("GPU: {0}")]
    Gpu(String),
    /// The render was cancelled ([`crate::Cancel`]).
    #[error("cancelled")]
    Cancelled,
}

impl Error {
    /// A read error for `path`.
    pub fn read(path: &Path, error: std::io::Error) -> Self {
        Self::Read {
            path: path.to_path_buf(),
            error,
        }
    }

    /// An invalid-value error at `location` for `field`.
    pub fn invalid(
        location: Location,
        field: impl Into<String>,
        message: impl Into<String>,
    ) -> Self {
        Self::Invalid {
            location,
            field: field.into(),
            message: message.into(),
        }
    }
}

/// The library's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;
