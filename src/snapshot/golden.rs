//! Golden folders, `golden/<dataset>/summary.txt` and `frame_NNNNNN.snap`: checked against a
//! fresh replay, with candidates written beside them as `*.new` to accept or reject.

use super::compare::{Comparison, GraphAt};
use super::diff::path_mm;
use super::graph::{delta, graphs_from_events, Graph};
use super::summary::Summary;
use super::SnapshotError;
use crate::planner::Config;
use crate::replay::canonical::Snapshot;
use crate::replay::files::{write_atomic, write_atomic_with};
use crate::replay::{replay, ReplayOptions, RunFile};
use std::collections::{BTreeMap, BTreeSet};
use std::io::Write;
use std::path::{Path, PathBuf};

pub const SUMMARY: &str = "summary.txt";
/// What a candidate's file name ends with.
pub const CANDIDATE: &str = ".new";
/// The picture `airfar golden check` leaves beside a failing candidate; it goes with them.
pub const PICTURE: &str = "review.png";

pub fn snapshot_name(frame: u64) -> String {
    format!("frame_{frame:06}.snap")
}

/// The frames a new golden keeps snapshots of: the middle one and the last.
pub fn default_snapshot_frames(frame_count: u64) -> Vec<u64> {
    let mut frames = vec![frame_count / 2, frame_count.saturating_sub(1)];
    frames.dedup();
    frames.retain(|&f| f < frame_count);
    frames
}

/// A golden's contents, or a candidate's: the summary and the snapshots it lists.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Golden {
    pub summary: Summary,
    pub snapshots: BTreeMap<u64, String>,
}

fn read_text(path: &Path) -> Result<String, SnapshotError> {
    std::fs::read_to_string(path).map_err(SnapshotError::io(path))
}

impl Golden {
    /// The files and their texts, snapshots first: an update that stops half way has not
    /// moved the summary yet.
    fn files(&self) -> Vec<(String, String)> {
        let mut files: Vec<(String, String)> = self
            .snapshots
            .iter()
            .map(|(f, text)| (snapshot_name(*f), text.clone()))
            .collect();
        files.push((SUMMARY.to_string(), self.summary.to_text()));
        files
    }

    /// The golden in `dir`, or `None` when it has no summary yet.
    pub fn read(dir: &Path) -> Result<Option<Golden>, SnapshotError> {
        Golden::read_as(dir, false)
    }

    /// The golden as it would be with its candidates accepted, or `None` without any.
    pub fn read_pending(dir: &Path) -> Result<Option<Golden>, SnapshotError> {
        if candidates(dir)?.is_empty() {
            return Ok(None);
        }
        Golden::read_as(dir, true)
    }

    fn read_as(dir: &Path, pending: bool) -> Result<Option<Golden>, SnapshotError> {
        let pick = |name: &str| {
            let new = dir.join(format!("{name}{CANDIDATE}"));
            if pending && new.is_file() {
                new
            } else {
                dir.join(name)
            }
        };
        let summary_path = pick(SUMMARY);
        if !summary_path.is_file() {
            return Ok(None);
        }
        let summary = Summary::parse(&read_text(&summary_path)?)
            .map_err(|e| SnapshotError::Input(format!("{}: {e}", summary_path.display())))?;
        let mut snapshots = BTreeMap::new();
        for &frame in &summary.header.snapshots {
            let path = pick(&snapshot_name(frame));
            if !path.is_file() {
                return Err(SnapshotError::Input(format!(
                    "{}: missing ({} lists a snapshot of frame {frame})",
                    path.display(),
                    summary_path.display()
                )));
            }
            let text = read_text(&path)?;
            // Checked here, where the file's name is known, not when a report needs it.
            Snapshot::parse(&text)
                .map_err(|e| SnapshotError::Input(format!("{}: {e}", path.display())))?;
            snapshots.insert(frame, text);
        }
        Ok(Some(Golden { summary, snapshots }))
    }
}

fn parse_snapshot(frame: u64, text: &str, side: &str) -> Result<Snapshot, SnapshotError> {
    Snapshot::parse(text)
        .map_err(|e| SnapshotError::Input(format!("{side} {}: {e}", snapshot_name(frame))))
}

/// `old` and `new` side by side; the graph delta is taken at the first frame from the
/// divergence on that both keep a snapshot of.
pub fn compare_goldens(
    old: &Golden,
    new: &Golden,
    tolerance_mm: f64,
) -> Result<Comparison, SnapshotError> {
    let mut c = Comparison::of_frames(&old.summary.frames, &new.summary.frames);
    // Equal frame lines with unequal snapshots: the snapshot's own form changed.
    let unequal_snapshot = old
        .snapshots
        .iter()
        .find(|(f, text)| new.snapshots.get(f).is_some_and(|t| t != *text))
        .map(|(f, _)| *f);
    let from = match (c.first_divergent_frame, unequal_snapshot) {
        (Some(first), _) => first,
        (None, Some(frame)) => {
            c.identical = false;
            c.first_divergent_frame = Some(frame);
            frame
        }
        (None, None) => return Ok(c),
    };
    let shared = old
        .snapshots
        .iter()
        .filter(|(f, _)| **f >= from)
        .find_map(|(f, text)| new.snapshots.get(f).map(|t| (*f, text, t)));
    if let Some((frame, a, b)) = shared {
        let a = parse_snapshot(frame, a, "golden")?;
        let b = parse_snapshot(frame, b, "candidate")?;
        c.graph = Some(GraphAt {
            frame,
            at_divergence: frame == from,
            tolerance_mm,
            delta: delta(
                &Graph::of_snapshot(&a),
                &Graph::of_snapshot(&b),
                tolerance_mm,
            ),
            path_mm_a: a.path_mm,
            path_mm_b: b.path_mm,
        });
    }
    Ok(c)
}

/// How a dataset's replay compares with its golden.
#[derive(Debug, Clone, PartialEq)]
pub enum Verdict {
    Same,
    /// No golden yet.
    New,
    Differs(Box<Comparison>),
}

/// What `check` found and did.
#[derive(Debug, Clone, PartialEq)]
pub struct Checked {
    pub dataset: String,
    pub frames: usize,
    pub verdict: Verdict,
    /// Differences of the header: bag, config, version.
    pub notes: Vec<String>,
    /// The candidate files written beside the golden.
    pub written: Vec<PathBuf>,
}

#[derive(Debug, Clone)]
pub struct CheckOptions {
    pub config: Config,
    pub tolerance_mm: f64,
    pub threads: usize,
    /// Snapshot frames for a dataset that has no golden yet.
    pub new_snapshot_frames: Vec<u64>,
    /// Where the replay's run directory goes while it is compared (removed after).
    pub scratch: PathBuf,
}

/// Removes a scratch run directory however the check ends.
struct Scratch(PathBuf);

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Replays `bag` into `run_dir` and makes the golden it would have, with snapshots at `frames`
/// (those it reaches) and at the last frame.
pub fn replay_golden(
    dataset: &str,
    bag: &Path,
    frames: &[u64],
    options: &CheckOptions,
    run_dir: &Path,
) -> Result<Golden, SnapshotError> {
    let replay_options = ReplayOptions {
        snapshot_frames: frames.iter().copied().collect(),
        threads: options.threads,
        ..ReplayOptions::default()
    };
    replay(
        bag,
        run_dir,
        options.config.clone(),
        &replay_options,
        |_| {},
    )?;
    let run = RunFile::read(run_dir)?;
    let mut chosen: Vec<u64> = frames
        .iter()
        .copied()
        .filter(|f| run.frames.iter().any(|r| r.index == *f))
        .collect();
    chosen.extend(run.frames.last().map(|r| r.index));
    chosen.sort_unstable();
    chosen.dedup();
    let mut snapshots = BTreeMap::new();
    for &frame in &chosen {
        let path = run_dir.join("snapshots").join(format!("{frame:06}.snap"));
        snapshots.insert(frame, read_text(&path)?);
    }
    Ok(Golden {
        summary: Summary::of_run(dataset, &run, chosen),
        snapshots,
    })
}

/// What the run in `run_dir` did at `frame`, from its graph after the frame before (the empty
/// graph before frame 0), rebuilt from its events.
fn own_step(
    run_dir: &Path,
    frame: u64,
    tolerance_mm: f64,
) -> Result<Option<GraphAt>, SnapshotError> {
    let run = RunFile::read(run_dir)?;
    if !run.frames.iter().any(|r| r.index == frame) {
        return Ok(None);
    }
    let previous = frame.checked_sub(1);
    let wanted: BTreeSet<u64> = previous.into_iter().chain([frame]).collect();
    let mut graphs = graphs_from_events(&run_dir.join("events.jsonl"), &wanted)?;
    let before = previous.and_then(|f| graphs.remove(&f)).unwrap_or_default();
    let Some(after) = graphs.remove(&frame) else {
        return Ok(None);
    };
    Ok(Some(GraphAt {
        frame,
        at_divergence: true,
        tolerance_mm,
        delta: delta(&before, &after, tolerance_mm),
        path_mm_a: previous.map_or_else(Vec::new, |f| path_mm(&run, f)),
        path_mm_b: path_mm(&run, frame),
    }))
}

/// Replays `dataset` and compares it with the golden in `dir`. On a difference (or with no
/// golden) the candidate's files that differ are written beside the golden as `*.new`; when
/// the replay matches, stale candidates are removed.
pub fn check(
    dataset: &str,
    bag: &Path,
    dir: &Path,
    options: &CheckOptions,
) -> Result<Checked, SnapshotError> {
    let golden = Golden::read(dir)?;
    let frames = golden.as_ref().map_or_else(
        || options.new_snapshot_frames.clone(),
        |g| g.summary.header.snapshots.clone(),
    );
    let run_dir = Scratch(
        options
            .scratch
            .join(format!("airfar-golden-{dataset}-{}", std::process::id())),
    );
    let candidate = replay_golden(dataset, bag, &frames, options, &run_dir.0)?;
    let mut notes = Vec::new();
    let verdict = match &golden {
        None => Verdict::New,
        Some(old) => {
            let (h, n) = (&old.summary.header, &candidate.summary.header);
            let mut header_differs = false;
            if h.bag_sha256 != n.bag_sha256 {
                header_differs = true;
                notes.push(format!(
                    "the bag is not the golden's: sha256 {} here, {} in the golden",
                    n.bag_sha256, h.bag_sha256
                ));
            }
            if h.snapshots != n.snapshots {
                header_differs = true;
                notes.push(format!(
                    "snapshot frames {:?} here, {:?} in the golden",
                    n.snapshots, h.snapshots
                ));
            }
            if h.config_hash != n.config_hash {
                notes.push(format!(
                    "config hash {} here, {} in the golden",
                    n.config_hash, h.config_hash
                ));
            }
            if h.airfar_version != n.airfar_version {
                notes.push(format!(
                    "airfar {} here, {} made the golden",
                    n.airfar_version, h.airfar_version
                ));
            }
            let mut c = compare_goldens(old, &candidate, options.tolerance_mm)?;
            // The golden has no graph at the divergence: show what this replay did there.
            if let Some(first) = c.first_divergent_frame {
                if !c.graph.as_ref().is_some_and(|g| g.at_divergence) {
                    c.step = own_step(&run_dir.0, first, options.tolerance_mm)?;
                }
            }
            if c.identical && !header_differs {
                Verdict::Same
            } else {
                Verdict::Differs(Box::new(c))
            }
        }
    };
    remove_candidates(dir)?;
    let written = match verdict {
        Verdict::Same => Vec::new(),
        _ => write_candidates(dir, golden.as_ref(), &candidate)?,
    };
    Ok(Checked {
        dataset: dataset.to_string(),
        frames: candidate.summary.frames.len(),
        verdict,
        notes,
        written,
    })
}

/// Writes each of `candidate`'s files that `golden` lacks or has otherwise as `NAME.new`.
fn write_candidates(
    dir: &Path,
    golden: Option<&Golden>,
    candidate: &Golden,
) -> Result<Vec<PathBuf>, SnapshotError> {
    std::fs::create_dir_all(dir).map_err(SnapshotError::io(dir))?;
    let mut written = Vec::new();
    for (name, text) in candidate.files() {
        let on_disk = dir.join(&name);
        if golden.is_some() && on_disk.is_file() && read_text(&on_disk)? == text {
            continue;
        }
        let path = dir.join(format!("{name}{CANDIDATE}"));
        write_atomic(&path, text.as_bytes()).map_err(SnapshotError::io(&path))?;
        written.push(path);
    }
    Ok(written)
}

/// The candidate files in `dir`, snapshots first and the summary last.
pub fn candidates(dir: &Path) -> Result<Vec<PathBuf>, SnapshotError> {
    if !dir.is_dir() {
        return Ok(Vec::new());
    }
    let mut found: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(SnapshotError::io(dir))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.is_file()
                && p.file_name()
                    .and_then(|n| n.to_str())
                    .is_some_and(|n| n.ends_with(CANDIDATE) && !n.starts_with('.'))
        })
        .collect();
    found.sort_by_key(|p| (p.ends_with(format!("{SUMMARY}{CANDIDATE}")), p.clone()));
    Ok(found)
}

/// The datasets under `root` with candidates waiting, by name.
pub fn pending(root: &Path) -> Result<Vec<String>, SnapshotError> {
    if !root.is_dir() {
        return Ok(Vec::new());
    }
    let mut names = Vec::new();
    for entry in std::fs::read_dir(root).map_err(SnapshotError::io(root))? {
        let path = entry.map_err(SnapshotError::io(root))?.path();
        if path.is_dir() && !candidates(&path)?.is_empty() {
            names.extend(path.file_name().map(|n| n.to_string_lossy().into_owned()));
        }
    }
    names.sort();
    Ok(names)
}

fn remove_candidates(dir: &Path) -> Result<(), SnapshotError> {
    for path in candidates(dir)? {
        std::fs::remove_file(&path).map_err(SnapshotError::io(&path))?;
    }
    remove_picture(dir)
}

fn remove_picture(dir: &Path) -> Result<(), SnapshotError> {
    let picture = dir.join(PICTURE);
    if picture.is_file() {
        std::fs::remove_file(&picture).map_err(SnapshotError::io(&picture))?;
    }
    Ok(())
}

/// Throws the candidates in `dir` away.
pub fn reject(dir: &Path) -> Result<Vec<PathBuf>, SnapshotError> {
    let found = candidates(dir)?;
    remove_candidates(dir)?;
    Ok(found)
}

/// Accepts the candidates in `dir`: each `NAME.new` replaces `NAME` through a temporary file
/// and a rename, then snapshots the new summary no longer lists are removed.
pub fn accept(dir: &Path) -> Result<Vec<PathBuf>, SnapshotError> {
    accept_with(dir, &|file, bytes| file.write_all(bytes))
}

/// `accept`, with `fill` writing each file's bytes (tests make it fail half way).
pub fn accept_with(
    dir: &Path,
    fill: &dyn Fn(&mut std::fs::File, &[u8]) -> std::io::Result<()>,
) -> Result<Vec<PathBuf>, SnapshotError> {
    // The candidate must be whole before anything is replaced.
    let Some(accepted) = Golden::read_pending(dir)? else {
        return Ok(Vec::new());
    };
    let found = candidates(dir)?;
    let mut replaced = Vec::new();
    for new in &found {
        let name = new.file_name().map(|n| n.to_string_lossy().into_owned());
        let target = dir.join(name.unwrap_or_default().trim_end_matches(CANDIDATE));
        let bytes = std::fs::read(new).map_err(SnapshotError::io(new))?;
        write_atomic_with(&target, |file| fill(file, &bytes))
            .map_err(SnapshotError::io(&target))?;
        std::fs::remove_file(new).map_err(SnapshotError::io(new))?;
        replaced.push(target);
    }
    remove_picture(dir)?;
    let listed: Vec<String> = accepted
        .summary
        .header
        .snapshots
        .iter()
        .map(|f| snapshot_name(*f))
        .collect();
    for entry in std::fs::read_dir(dir).map_err(SnapshotError::io(dir))? {
        let path = entry.map_err(SnapshotError::io(dir))?.path();
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned());
        if let Some(name) = name.filter(|n| n.starts_with("frame_") && n.ends_with(".snap")) {
            if !listed.contains(&name) {
                std::fs::remove_file(&path).map_err(SnapshotError::io(&path))?;
            }
        }
    }
    Ok(replaced)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_new_golden_keeps_the_middle_and_the_last_frame() {
        assert_eq!(default_snapshot_frames(40), vec![20, 39]);
        assert_eq!(default_snapshot_frames(1), vec![0]);
        assert_eq!(default_snapshot_frames(0), Vec::<u64>::new());
    }
}
