//! Errors reading and writing files: each names the file and, where it can,
//! the line.

use std::path::PathBuf;

use crate::optics::LensError;

/// `path:line` (the path alone for a line 0, which no caller should give:
/// errors at no line are [`FileError::Invalid`]).
fn at(path: &std::path::Path, line: usize) -> String {
    if line == 0 {
        path.display().to_string()
    } else {
        format!("{}:{line}", path.display())
    }
}

/// A problem with a file.
#[derive(Debug, thiserror::Error)]
pub enum FileError {
    /// The file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// A line of the text is not in the expected format.
    #[error("{}: {message}", at(path, *line))]
    Parse {
        /// The file (or a name for embedded text).
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// The content is wrong as a whole, at no one line (not text, no stop
    /// surface, no glass in a catalog, an image that does not decode).
    #[error("{path}: {message}")]
    Invalid {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// What was to be written cannot be put in the file's format (nothing
    /// was written).
    #[error("{path}: could not be encoded: {message}")]
    Encode {
        /// The file.
        path: PathBuf,
        /// Why.
        message: String,
    },
    /// The file parsed but describes an invalid lens.
    #[error("{path}: {source}")]
    InvalidLens {
        /// The file.
        path: PathBuf,
        /// What is wrong with the lens.
        source: LensError,
    },
    /// The format is not known from the file name.
    #[error("{path}: unknown lens file type (expected .ron, .dat or .zmx)")]
    UnknownFormat {
        /// The file.
        path: PathBuf,
    },
    /// The file breaks a rule on what is read (a path outside the scene's
    /// folder, a device instead of a file, an image too large).
    #[error("{path}: {reason}")]
    Refused {
        /// The file (as named where it was referred to).
        path: PathBuf,
        /// The rule it breaks.
        reason: String,
    },
    /// A glass named in a lens file is in no catalog.
    #[error("{path}: surface {surface}: glass {glass:?} is not in {where_}")]
    UnknownGlass {
        /// The file.
        path: PathBuf,
        /// Surface number, 1-based.
        surface: usize,
        /// The name given.
        glass: String,
        /// Which catalogs were searched.
        where_: String,
    },
}

impl FileError {
    /// `path` refused for `reason`.
    pub fn refused(path: impl Into<PathBuf>, reason: impl Into<String>) -> Self {
        Self::Refused {
            path: path.into(),
            reason: reason.into(),
        }
    }

    /// What is wrong with `path` as a whole.
    pub fn invalid(path: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        Self::Invalid {
            path: path.into(),
            message: message.into(),
        }
    }

    /// `path` not written: its content cannot be encoded, for `message`.
    pub fn encode(path: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        Self::Encode {
            path: path.into(),
            message: message.into(),
        }
    }

    /// A parse error at `line` (1-based) of `path`.
    pub fn parse(path: impl Into<PathBuf>, line: usize, message: impl Into<String>) -> Self {
        Self::Parse {
            path: path.into(),
            line,
            message: message.into(),
        }
    }
}
