//! The replay loop: frames from a bag through the planner, timed from outside the core, and
//! everything recorded into a run directory (run.json, events.jsonl, snapshots, checkpoints,
//! outputs.mcap).

use super::files::write_atomic;
use super::frames::{FrameOptions, Frames};
use super::session::{RunSource, Session};
use crate::bag::{Bag, BagError};
use crate::planner::search::Outcome;
use crate::planner::{Config, Planner};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

pub const RUN_FORMAT: &str = "airfar-run 1";
/// 2: a global vertex's observations carry its surface directions too.
const CHECKPOINT_FORMAT: &str = "airfar-checkpoint 2";

#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    #[error(transparent)]
    Bag(#[from] BagError),
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// Input the user gave that cannot be used (exit status 2).
    #[error("{0}")]
    Input(String),
}

pub(super) fn io(path: &Path) -> impl FnOnce(std::io::Error) -> ReplayError + '_ {
    move |source| ReplayError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Which frames to feed, and how.
#[derive(Debug, Clone, Default)]
pub struct ReplayOptions {
    pub frames: FrameOptions,
    /// Skip clouds stamped earlier than this after the bag's first message, s.
    pub start_offset_s: Option<f64>,
    /// Stop at clouds stamped later than this after the bag's first message, s.
    pub until_s: Option<f64>,
    /// Frame indices to feed, [first, end).
    pub frame_range: Option<(u64, u64)>,
    /// A snapshot and a checkpoint every this many frames (and always at the last).
    pub snapshot_every: Option<u64>,
    /// Frame indices that get a snapshot and a checkpoint too (a golden's chosen frames).
    pub snapshot_frames: std::collections::BTreeSet<u64>,
    pub threads: usize,
    /// A checkpoint directory of an earlier run to continue from.
    pub resume_from: Option<PathBuf>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BagFile {
    pub name: String,
    pub bytes: u64,
    pub sha256: String,
}

/// One frame of a run, as run.json lists it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunFrame {
    pub index: u64,
    pub stamp_ns: u64,
    pub robot: [f64; 3],
    /// The goal the frame planned to, when it had one.
    #[serde(default)]
    pub goal: Option<[f64; 3]>,
    pub fingerprint: String,
    pub vertices: usize,
    pub edges: usize,
    pub events: usize,
    pub outcome: Option<Outcome>,
    pub path_initial: Vec<[f64; 3]>,
    pub path: Vec<[f64; 3]>,
    pub path_len_initial_m: f64,
    pub path_len_m: f64,
    pub update_ms: f64,
    pub search_ms: f64,
}

/// run.json.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunFile {
    pub format: String,
    pub airfar_version: String,
    pub bag: String,
    pub bag_files: Vec<BagFile>,
    pub config: Config,
    pub cloud_topic: String,
    pub odom_topic: String,
    pub goal_topic: String,
    pub resumed_from: Option<u64>,
    pub skipped: BTreeMap<String, u64>,
    pub frames: Vec<RunFrame>,
}

impl RunFile {
    pub fn read(run_dir: &Path) -> Result<RunFile, ReplayError> {
        let path = run_dir.join("run.json");
        let text = std::fs::read_to_string(&path).map_err(|e| match e.kind() {
            std::io::ErrorKind::NotFound => ReplayError::Input(format!(
                "{}: not found (expected the run directory of an `airfar replay`)",
                path.display()
            )),
            _ => io(&path)(e),
        })?;
        let run: RunFile = serde_json::from_str(&text).map_err(|e| {
            ReplayError::Input(format!("{}: not an airfar run file: {e}", path.display()))
        })?;
        if run.format != RUN_FORMAT {
            return Err(ReplayError::Input(format!(
                "{}: format `{}` (expected `{RUN_FORMAT}`)",
                path.display(),
                run.format
            )));
        }
        Ok(run)
    }
}

#[derive(Serialize, Deserialize)]
struct Checkpoint {
    format: String,
    frame: u64,
    planner: Planner,
}

/// The part of a checkpoint every version shares.
#[derive(Deserialize)]
struct CheckpointHeader {
    format: String,
}

/// Loads a checkpoint written by an earlier replay.
pub fn load_checkpoint(dir: &Path) -> Result<(u64, Planner), ReplayError> {
    let path = dir.join("planner.json");
    let text = std::fs::read_to_string(&path).map_err(|e| match e.kind() {
        std::io::ErrorKind::NotFound => ReplayError::Input(format!(
            "{}: no checkpoint here (expected RUN_DIR/checkpoints/FRAME)",
            dir.display()
        )),
        _ => ReplayError::Io {
            path: path.clone(),
            source: e,
        },
    })?;
    let not_one = |e: serde_json::Error| {
        ReplayError::Input(format!("{}: not a checkpoint: {e}", path.display()))
    };
    // The format first: a checkpoint of another version fails on its planner's fields, and
    // should say which version it is instead.
    let header: CheckpointHeader = serde_json::from_str(&text).map_err(not_one)?;
    if header.format != CHECKPOINT_FORMAT {
        return Err(ReplayError::Input(format!(
            "{}: format `{}` (expected `{CHECKPOINT_FORMAT}`)",
            path.display(),
            header.format
        )));
    }
    let c: Checkpoint = serde_json::from_str(&text).map_err(not_one)?;
    Ok((c.frame, c.planner))
}

/// What the CLI prints at the end.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSummary {
    pub frames: usize,
    pub skipped: BTreeMap<String, u64>,
    pub last: Option<RunFrame>,
    pub run_dir: PathBuf,
}

/// The name, size and SHA-256 of each of a bag's files, for run.json.
pub fn bag_files(files: &[PathBuf]) -> Result<Vec<BagFile>, ReplayError> {
    files
        .iter()
        .map(|path| {
            let bytes = std::fs::read(path).map_err(io(path))?;
            let name = path
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            Ok(BagFile {
                name,
                bytes: bytes.len() as u64,
                sha256: format!("{:x}", Sha256::digest(&bytes)),
            })
        })
        .collect()
}

/// Replays `bag_path` into `run_dir`; `on_frame` hears of every frame as it is done.
pub fn replay(
    bag_path: &Path,
    run_dir: &Path,
    config: Config,
    options: &ReplayOptions,
    mut on_frame: impl FnMut(&RunFrame),
) -> Result<RunSummary, ReplayError> {
    let bag = Bag::open(bag_path)?;
    let (resumed_from, mut planner) = match &options.resume_from {
        Some(dir) => {
            let (frame, planner) = load_checkpoint(dir)?;
            (Some(frame), planner)
        }
        None => (None, Planner::new(config)),
    };
    planner.threads = options.threads.max(1);
    let start_ns = bag.time_range().map_or(0, |(s, _)| s);
    let offset_ns = |s: f64| start_ns.saturating_add((s * 1e9) as u64);
    let mut frames = Frames::new(&bag, options.frames.clone())?;
    // The bag's checksums take a while on a big bag, and nothing else needs them until the end.
    let hashed = {
        let files: Vec<PathBuf> = bag.files.iter().map(|f| f.path.clone()).collect();
        std::thread::spawn(move || bag_files(&files))
    };
    let mut session = Session::start(run_dir, planner, options)?;
    for frame in frames.by_ref() {
        let frame = frame?;
        if resumed_from.is_some_and(|f| frame.index <= f)
            || options.frame_range.is_some_and(|(a, _)| frame.index < a)
            || options
                .start_offset_s
                .is_some_and(|s| frame.stamp_ns < offset_ns(s))
        {
            continue;
        }
        if options.frame_range.is_some_and(|(_, b)| frame.index >= b)
            || options
                .until_s
                .is_some_and(|s| frame.stamp_ns > offset_ns(s))
        {
            break;
        }
        on_frame(session.feed(&frame)?);
    }
    let bag_files = match hashed.join() {
        Ok(result) => result?,
        Err(panic) => std::panic::resume_unwind(panic),
    };
    session.finish(RunSource {
        bag: bag_path.display().to_string(),
        bag_files,
        frames: &options.frames,
        resumed_from,
        skipped: frames.skipped.clone(),
    })
}

/// Writes the planner's whole state after `frame` into `dir`, for `--resume-from`.
pub fn write_checkpoint(dir: &Path, frame: u64, planner: &Planner) -> Result<(), ReplayError> {
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let checkpoint = Checkpoint {
        format: CHECKPOINT_FORMAT.into(),
        frame,
        planner: planner.clone(),
    };
    let path = dir.join("planner.json");
    let text = serde_json::to_string(&checkpoint).unwrap_or_default();
    write_atomic(&path, text.as_bytes()).map_err(io(&path))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_checkpoint_of_another_version_says_so_before_its_fields_fail() {
        let dir = tempfile::tempdir().unwrap();
        let older = r#"{"format": "airfar-checkpoint 1", "frame": 3, "planner": {"graph": {}}}"#;
        std::fs::write(dir.path().join("planner.json"), older).unwrap();
        let error = load_checkpoint(dir.path())
            .expect_err("refused")
            .to_string();
        assert!(
            error.contains("format `airfar-checkpoint 1` (expected `airfar-checkpoint 2`)"),
            "{error}"
        );
        std::fs::write(dir.path().join("planner.json"), "[1, 2]").unwrap();
        let error = load_checkpoint(dir.path())
            .expect_err("refused")
            .to_string();
        assert!(error.contains("not a checkpoint"), "{error}");
    }
}
