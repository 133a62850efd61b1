//! The one error type of bag reading and writing.
//! Every variant names the file it concerns, and where there is one the topic and the
//! message (its index in replay order and its log time), so `main` can print it as one line.

use std::path::PathBuf;

/// Where in a bag a message problem was found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MessageAt {
    pub file: PathBuf,
    pub topic: String,
    pub index: u64,
    pub log_time_ns: u64,
}

impl std::fmt::Display for MessageAt {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}: topic {}, message #{} (log time {} ns)",
            self.file.display(),
            self.topic,
            self.index,
            self.log_time_ns
        )
    }
}

#[derive(Debug, thiserror::Error)]
pub enum BagError {
    #[error("{}: no such file or directory", path.display())]
    Missing { path: PathBuf },

    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },

    #[error("{}: a directory with no metadata.yaml is not a rosbag2 bag (expected metadata.yaml beside the .mcap files)", path.display())]
    NoMetadata { path: PathBuf },

    #[error("{}: not a bag: expected a rosbag2 directory or a .mcap file", path.display())]
    NotABag { path: PathBuf },

    #[error("{}: {reason}", path.display())]
    Metadata { path: PathBuf, reason: String },

    #[error("{}: storage `{storage}` is not supported (expected mcap)", path.display())]
    Storage { path: PathBuf, storage: String },

    #[error("{}: {reason}", path.display())]
    Mcap { path: PathBuf, reason: String },

    #[error("{at}: {reason}")]
    Message { at: MessageAt, reason: String },

    #[error("{}: topic {topic}: {reason}", path.display())]
    Topic {
        path: PathBuf,
        topic: String,
        reason: String,
    },

    #[error("{}: writing: {reason}", path.display())]
    Write { path: PathBuf, reason: String },
}

impl BagError {
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        let path = path.into();
        if source.kind() == std::io::ErrorKind::NotFound {
            BagError::Missing { path }
        } else {
            BagError::Io { path, source }
        }
    }

    pub(crate) fn mcap(path: impl Into<PathBuf>, reason: impl std::fmt::Display) -> Self {
        BagError::Mcap {
            path: path.into(),
            reason: reason.to_string(),
        }
    }
}

/// Why a message could not be serialized as CDR.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("CDR encoding failed: {0}")]
pub struct EncodeError(pub String);

/// Why a message payload could not be decoded; the reader wraps it into
/// [`BagError::Message`] with the message's place.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum DecodeError {
    #[error("CDR payload of {0} bytes is shorter than its 4-byte encapsulation header")]
    NoHeader(usize),
    #[error("CDR encapsulation {0:02x} {1:02x} is not plain CDR (expected 00 01 little-endian or 00 00 big-endian)")]
    Encapsulation(u8, u8),
    #[error("CDR: {0}")]
    Cdr(String),
    #[error("PointCloud2: {0}")]
    Cloud(String),
    #[error("message encoding `{0}` is not supported (expected cdr)")]
    Encoding(String),
}
