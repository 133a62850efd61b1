//! The one error type of the simulator: every variant names the file (or scene) it concerns
//! and what was expected, so `main` can print it as one line with exit status 2.

use crate::bag::BagError;
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum SimError {
    #[error("{}: {reason}", path.display())]
    World { path: PathBuf, reason: String },

    #[error("{}: {reason}", path.display())]
    Flight { path: PathBuf, reason: String },

    #[error("{}: {reason}", path.display())]
    Mesh { path: PathBuf, reason: String },

    #[error("{}: {reason}", path.display())]
    Manifest { path: PathBuf, reason: String },

    #[error("unknown scene `{name}` (expected a world file or one of the scenes: {known})")]
    UnknownScene { name: String, known: String },

    #[error("{}: {reason}", path.display())]
    Io { path: PathBuf, reason: String },

    #[error(transparent)]
    Bag(#[from] BagError),
}

impl SimError {
    pub(crate) fn world(path: &Path, reason: impl Into<String>) -> Self {
        SimError::World {
            path: path.to_path_buf(),
            reason: reason.into(),
        }
    }

    pub(crate) fn flight(path: &Path, reason: impl Into<String>) -> Self {
        SimError::Flight {
            path: path.to_path_buf(),
            reason: reason.into(),
        }
    }

    pub(crate) fn mesh(path: &Path, reason: impl Into<String>) -> Self {
        SimError::Mesh {
            path: path.to_path_buf(),
            reason: reason.into(),
        }
    }

    pub(crate) fn manifest(path: &Path, reason: impl Into<String>) -> Self {
        SimError::Manifest {
            path: path.to_path_buf(),
            reason: reason.into(),
        }
    }

    pub(crate) fn io(path: &Path, e: std::io::Error) -> Self {
        let reason = match e.kind() {
            std::io::ErrorKind::NotFound => "no such file or directory".to_string(),
            _ => e.to_string(),
        };
        SimError::Io {
            path: path.to_path_buf(),
            reason,
        }
    }
}

/// Keeps a serde message on one line: YAML and TOML parsers like to add a caret diagram.
pub(crate) fn one_line(message: impl std::fmt::Display) -> String {
    message
        .to_string()
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join(" ")
}
