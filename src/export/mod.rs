//! Pictures of runs: a frame seen from above (one run, or two with what differs coloured), as
//! SVG or PNG. Everything here reads run directories and writes files; nothing replays.

pub mod draw;
pub mod font;
pub mod outputs;
pub mod plot;
pub mod png;
#[cfg(feature = "rerun")]
pub mod rerun;
pub mod scene;
pub mod svg;

use crate::bag::BagError;
use crate::snapshot::SnapshotError;
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    #[error(transparent)]
    Snapshot(#[from] SnapshotError),
    #[error(transparent)]
    Bag(#[from] BagError),
    #[error(transparent)]
    Replay(#[from] crate::replay::ReplayError),
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// An argument or a file that cannot be used (exit status 2).
    #[error("{0}")]
    Input(String),
}

impl ExportError {
    pub(crate) fn io(path: &Path) -> impl FnOnce(std::io::Error) -> ExportError + '_ {
        move |source| ExportError::Io {
            path: path.to_path_buf(),
            source,
        }
    }

    pub fn is_bad_input(&self) -> bool {
        match self {
            ExportError::Input(_) | ExportError::Bag(_) => true,
            ExportError::Snapshot(s) => s.is_bad_input(),
            ExportError::Replay(r) => matches!(
                r,
                crate::replay::ReplayError::Input(_) | crate::replay::ReplayError::Bag(_)
            ),
            ExportError::Io { .. } => false,
        }
    }
}

/// Writes the picture of `scene` to `path`, SVG or PNG by its extension, through a temporary
/// file and a rename.
pub fn write_picture(scene: &scene::Scene, width_px: u32, path: &Path) -> Result<(), ExportError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let bytes = match ext.as_deref() {
        Some("svg") => svg::render(scene, width_px).into_bytes(),
        Some("png") => png::render(scene, width_px)?,
        _ => {
            return Err(ExportError::Input(format!(
                "{}: expected a .svg or .png file name",
                path.display()
            )))
        }
    };
    crate::replay::files::write_atomic(path, &bytes).map_err(ExportError::io(path))
}
