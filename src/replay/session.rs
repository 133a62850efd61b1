//! A run directory in the making: each frame goes through the planner, timed from outside the
//! core, and is recorded (run.json's frame list, events, outputs, snapshots, checkpoints).
//! `replay` feeds it a bag's frames; a closed-loop flight feeds it frames as they are sensed.

use super::canonical::Snapshot;
use super::files::{reuse_output_dir, write_atomic};
use super::frames::FrameOptions;
use super::outputs::FrameMessages;
use super::recorder::{FrameRecord, Recorder};
use super::run::{
    io, write_checkpoint, BagFile, ReplayError, ReplayOptions, RunFile, RunFrame, RunSummary,
    RUN_FORMAT,
};
use crate::planner::{Frame, Planner};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Where a run's frames came from, for run.json.
pub struct RunSource<'a> {
    /// The bag, as the user named it.
    pub bag: String,
    pub bag_files: Vec<BagFile>,
    /// The topics the frames were read from.
    pub frames: &'a FrameOptions,
    pub resumed_from: Option<u64>,
    /// Clouds that made no frame, by reason.
    pub skipped: BTreeMap<String, u64>,
}

pub struct Session {
    run_dir: PathBuf,
    planner: Planner,
    recorder: Recorder,
    records: Vec<RunFrame>,
    snapshot_every: Option<u64>,
    snapshot_frames: BTreeSet<u64>,
    /// Whether the last frame fed has its snapshot already.
    last_saved: bool,
}

impl Session {
    /// Makes `run_dir` ready (new, empty, or an earlier run's) and starts its streamed files.
    pub fn start(
        run_dir: &Path,
        planner: Planner,
        options: &ReplayOptions,
    ) -> Result<Session, ReplayError> {
        prepare_run_dir(run_dir)?;
        Ok(Session {
            run_dir: run_dir.to_path_buf(),
            planner,
            recorder: Recorder::create(run_dir)?,
            records: Vec::new(),
            snapshot_every: options.snapshot_every,
            snapshot_frames: options.snapshot_frames.clone(),
            last_saved: false,
        })
    }

    /// Steps the planner with `frame`, records what it decided, and returns the record.
    pub fn feed(&mut self, frame: &Frame) -> Result<&RunFrame, ReplayError> {
        let planner = &mut self.planner;
        let clock = Instant::now();
        let mut report = planner.update(frame);
        let update_ms = clock.elapsed().as_secs_f64() * 1e3;
        let clock = Instant::now();
        planner.search(frame, &mut report);
        let search_ms = clock.elapsed().as_secs_f64() * 1e3;
        let (initial, refined) = report
            .search
            .as_ref()
            .map_or((&[][..], &[][..]), |s| (&s.initial[..], &s.refined[..]));
        let messages = FrameMessages::of(frame.stamp_ns, planner, initial, refined);
        let record = RunFrame {
            index: frame.index,
            stamp_ns: frame.stamp_ns,
            robot: xyz(&frame.robot),
            goal: frame.goal.as_ref().map(xyz),
            fingerprint: format!("{:016x}", report.fingerprint),
            vertices: report.vertices,
            edges: report.edges,
            events: report.events.len(),
            outcome: report.search.as_ref().map(|s| s.outcome),
            path_initial: initial.iter().map(xyz).collect(),
            path: refined.iter().map(xyz).collect(),
            path_len_initial_m: report.search.as_ref().map_or(0.0, |s| s.initial_len),
            path_len_m: report.search.as_ref().map_or(0.0, |s| s.refined_len),
            update_ms,
            search_ms,
        };
        self.last_saved = self
            .snapshot_every
            .is_some_and(|k| k > 0 && (self.records.len() as u64 + 1) % k == 0)
            || self.snapshot_frames.contains(&frame.index);
        if self.last_saved {
            save_frame(&self.run_dir, &snapshot_of(planner, &record), planner)?;
        }
        self.recorder.record(FrameRecord {
            index: frame.index,
            events: std::mem::take(&mut report.events),
            messages,
        })?;
        self.records.push(record);
        Ok(self.records.last().expect("just pushed"))
    }

    pub fn planner(&self) -> &Planner {
        &self.planner
    }

    /// Saves the last frame's snapshot and checkpoint (if not saved yet), closes the streamed
    /// files and writes run.json.
    pub fn finish(mut self, source: RunSource<'_>) -> Result<RunSummary, ReplayError> {
        // The planner is still as the last frame left it.
        if let Some(last) = self.records.last().filter(|_| !self.last_saved) {
            save_frame(
                &self.run_dir,
                &snapshot_of(&self.planner, last),
                &self.planner,
            )?;
        }
        self.recorder.finish()?;
        let run = RunFile {
            format: RUN_FORMAT.into(),
            airfar_version: env!("CARGO_PKG_VERSION").into(),
            bag: source.bag,
            bag_files: source.bag_files,
            config: self.planner.config.clone(),
            cloud_topic: source.frames.cloud_topic.clone(),
            odom_topic: source.frames.odom_topic.clone(),
            goal_topic: source.frames.goal_topic.clone(),
            resumed_from: source.resumed_from,
            skipped: source.skipped,
            frames: std::mem::take(&mut self.records),
        };
        let run_path = self.run_dir.join("run.json");
        let text = serde_json::to_string_pretty(&run).unwrap_or_default();
        write_atomic(&run_path, text.as_bytes()).map_err(io(&run_path))?;
        Ok(RunSummary {
            frames: run.frames.len(),
            skipped: run.skipped,
            last: run.frames.last().cloned(),
            run_dir: self.run_dir,
        })
    }
}

fn xyz(p: &nalgebra::Point3<f64>) -> [f64; 3] {
    [p.x, p.y, p.z]
}

/// Makes `dir` ready for a run: new, empty, or an earlier run's (whose files are replaced).
fn prepare_run_dir(dir: &Path) -> Result<(), ReplayError> {
    reuse_output_dir(
        dir,
        "run.json",
        "an airfar run directory",
        &["snapshots", "checkpoints", "outputs.mcap"],
    )?;
    for sub in ["snapshots", "checkpoints"] {
        let p = dir.join(sub);
        std::fs::create_dir_all(&p).map_err(io(&p))?;
    }
    Ok(())
}

/// The canonical snapshot of the planner right after the frame `record` lists.
fn snapshot_of(planner: &Planner, record: &RunFrame) -> Snapshot {
    let point = |p: &[f64; 3]| nalgebra::Point3::from(*p);
    let path = |ps: &[[f64; 3]]| ps.iter().map(point).collect::<Vec<_>>();
    Snapshot::of(
        planner,
        record.index,
        record.stamp_ns,
        &point(&record.robot),
        &path(&record.path_initial),
        &path(&record.path),
    )
}

/// The canonical snapshot and a checkpoint of the planner after one frame.
fn save_frame(run_dir: &Path, snapshot: &Snapshot, planner: &Planner) -> Result<(), ReplayError> {
    let snap = run_dir
        .join("snapshots")
        .join(format!("{:06}.snap", snapshot.frame));
    write_atomic(&snap, snapshot.to_text().as_bytes()).map_err(io(&snap))?;
    let dir = run_dir.join("checkpoints").join(snapshot.frame.to_string());
    write_checkpoint(&dir, snapshot.frame, planner)
}
