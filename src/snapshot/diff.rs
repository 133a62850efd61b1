//! `airfar diff`: two run directories compared from their files alone (run.json, the
//! snapshots, events.jsonl), with no replay: the first divergent frame, the frames that
//! differ, the graph delta there, and what differs in their configs and bags.

use super::compare::{Comparison, GraphAt};
use super::graph::{delta, graphs_from_events, Graph};
use super::summary::FrameLine;
use super::SnapshotError;
use crate::planner::fingerprint::millimetres;
use crate::replay::canonical::Snapshot;
use crate::replay::RunFile;
use serde::Serialize;
use std::collections::BTreeSet;
use std::path::Path;

/// One planner parameter that differs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ConfigChange {
    pub key: String,
    pub a: serde_json::Value,
    pub b: serde_json::Value,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunDiff {
    #[serde(flatten)]
    pub comparison: Comparison,
    pub config_changes: Vec<ConfigChange>,
    /// The bags' sha256s when they differ: (a, b).
    pub bags: Option<(String, String)>,
    pub airfar_versions: Option<(String, String)>,
}

fn config_changes(a: &RunFile, b: &RunFile) -> Vec<ConfigChange> {
    let (Ok(serde_json::Value::Object(a)), Ok(serde_json::Value::Object(b))) = (
        serde_json::to_value(&a.config),
        serde_json::to_value(&b.config),
    ) else {
        return Vec::new();
    };
    a.iter()
        .filter(|(k, v)| b.get(*k) != Some(*v))
        .map(|(k, v)| ConfigChange {
            key: k.clone(),
            a: v.clone(),
            b: b.get(k).cloned().unwrap_or(serde_json::Value::Null),
        })
        .collect()
}

fn bag_sha(run: &RunFile) -> String {
    let shas: Vec<&str> = run.bag_files.iter().map(|f| f.sha256.as_str()).collect();
    shas.join(",")
}

/// The graph of `run` (in `dir`) after `frame`: its snapshot when it has one, else rebuilt from
/// its events, which a resumed run cannot do (its events start at the checkpoint).
pub fn graph_at(dir: &Path, run: &RunFile, frame: u64) -> Result<Option<Graph>, SnapshotError> {
    if !run.frames.iter().any(|f| f.index == frame) {
        return Ok(None);
    }
    let snap = dir.join("snapshots").join(format!("{frame:06}.snap"));
    if snap.is_file() {
        let text = std::fs::read_to_string(&snap).map_err(SnapshotError::io(&snap))?;
        let snapshot = Snapshot::parse(&text)
            .map_err(|e| SnapshotError::Input(format!("{}: {e}", snap.display())))?;
        return Ok(Some(Graph::of_snapshot(&snapshot)));
    }
    if run.resumed_from.is_some() {
        return Ok(None);
    }
    let wanted = BTreeSet::from([frame]);
    Ok(graphs_from_events(&dir.join("events.jsonl"), &wanted)?.remove(&frame))
}

/// The refined path of `frame` in `run`, in millimetres (empty when the run lacks the frame).
pub(crate) fn path_mm(run: &RunFile, frame: u64) -> Vec<[i64; 3]> {
    run.frames
        .iter()
        .find(|f| f.index == frame)
        .map(|f| f.path.iter().map(|p| p.map(millimetres)).collect())
        .unwrap_or_default()
}

/// The frames from `first` on where both runs can give their graph: `first` itself unless a
/// side lacks it (a resumed run without a snapshot there, or a frame only one run has).
fn graph_frames(a: &RunFile, b: &RunFile, dir_a: &Path, dir_b: &Path, first: u64) -> Vec<u64> {
    let snapshot_frames = |run: &RunFile, dir: &Path| -> BTreeSet<u64> {
        run.frames
            .iter()
            .map(|f| f.index)
            .filter(|&f| {
                f >= first
                    && (run.resumed_from.is_none()
                        || dir.join("snapshots").join(format!("{f:06}.snap")).is_file())
            })
            .collect()
    };
    snapshot_frames(a, dir_a)
        .intersection(&snapshot_frames(b, dir_b))
        .copied()
        .collect()
}

pub fn diff_runs(dir_a: &Path, dir_b: &Path, tolerance_mm: f64) -> Result<RunDiff, SnapshotError> {
    let a = RunFile::read(dir_a)?;
    let b = RunFile::read(dir_b)?;
    let lines = |run: &RunFile| run.frames.iter().map(FrameLine::of).collect::<Vec<_>>();
    let mut comparison = Comparison::of_frames(&lines(&a), &lines(&b));
    if let Some(first) = comparison.first_divergent_frame {
        if let Some(&frame) = graph_frames(&a, &b, dir_a, dir_b, first).first() {
            let ga = graph_at(dir_a, &a, frame)?;
            let gb = graph_at(dir_b, &b, frame)?;
            if let (Some(ga), Some(gb)) = (ga, gb) {
                comparison.graph = Some(GraphAt {
                    frame,
                    at_divergence: frame == first,
                    tolerance_mm,
                    delta: delta(&ga, &gb, tolerance_mm),
                    path_mm_a: path_mm(&a, frame),
                    path_mm_b: path_mm(&b, frame),
                });
            }
        }
    }
    let (sha_a, sha_b) = (bag_sha(&a), bag_sha(&b));
    Ok(RunDiff {
        comparison,
        config_changes: config_changes(&a, &b),
        bags: (sha_a != sha_b).then_some((sha_a, sha_b)),
        airfar_versions: (a.airfar_version != b.airfar_version)
            .then(|| (a.airfar_version.clone(), b.airfar_version.clone())),
    })
}
