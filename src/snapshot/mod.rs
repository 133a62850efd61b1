//! Whole replays as reviewable text: golden folders checked against fresh replays and updated
//! from their candidates, and two runs compared down to the first frame where they part.

pub mod compare;
pub mod diff;
pub mod golden;
pub mod graph;
pub mod report;
pub mod summary;

use crate::replay::ReplayError;
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum SnapshotError {
    #[error(transparent)]
    Replay(#[from] ReplayError),
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A file that is not what it should be, or an argument that cannot be used (status 2).
    #[error("{0}")]
    Input(String),
}

impl SnapshotError {
    pub(crate) fn io(path: &Path) -> impl FnOnce(std::io::Error) -> SnapshotError + '_ {
        move |source| SnapshotError::Io {
            path: path.to_path_buf(),
            source,
        }
    }

    /// Whether the input is to blame (exit status 2) rather than the machine.
    pub fn is_bad_input(&self) -> bool {
        match self {
            SnapshotError::Input(_) => true,
            SnapshotError::Replay(r) => matches!(r, ReplayError::Input(_) | ReplayError::Bag(_)),
            SnapshotError::Io { .. } => false,
        }
    }
}
