//! The error type of the MCAP recorder.
//!
//! Kept inside `record/` so the recorder does not depend on the simulator's
//! own error enum; the simulator's error type can wrap it with `#[from]`.

use std::path::PathBuf;

/// Everything that can go wrong while writing an MCAP recording.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RecordError {
    /// The output file could not be created or written.
    #[error("{}: {message}", path.display())]
    Io {
        /// The file being written (`<writer>` for a caller-supplied writer).
        path: PathBuf,
        /// What the operating system reported.
        message: String,
    },
    /// The MCAP writer rejected a record (the message carries its report).
    #[error("mcap writer: {0}")]
    Mcap(String),
    /// A message carried a non-finite number (NaN or infinity), which JSON cannot encode.
    #[error("topic {topic}: non-finite value in {what}")]
    NonFinite {
        /// Topic the message was written to.
        topic: String,
        /// Which field held the value.
        what: &'static str,
    },
    /// A timestamp was negative, non-finite or beyond the 64-bit nanosecond range.
    #[error("topic {topic}: invalid timestamp {t} s (must be finite, >= 0 and < 5.8e11)")]
    InvalidTime {
        /// Topic the message was written to.
        topic: String,
        /// The offending time in seconds.
        t: f64,
    },
    /// A topic was first used with one schema and later with another.
    #[error("topic {topic}: already carries {existing}, cannot also carry {requested}")]
    TopicSchemaMismatch {
        /// The topic.
        topic: String,
        /// Schema the topic was created with.
        existing: &'static str,
        /// Schema of the rejected message.
        requested: &'static str,
    },
    /// Other malformed input (mismatched lengths, empty names); the message says what.
    #[error("topic {topic}: {message}")]
    InvalidInput {
        /// Topic the message was written to.
        topic: String,
        /// What is wrong.
        message: String,
    },
}

/// Result alias of the recorder.
pub type Result<T> = std::result::Result<T, RecordError>;
