//! OMPL's RRT* and BIT* on the queries' world grids, through `tools/ompl_peers.py` run by a
//! Python that has the `ompl` package: the job goes out as a JSON file beside the grids, the
//! times come back as one.

use super::queries::{Measured, QueryResult};
use super::{io, BenchError};
use crate::baseline::Occupancy;
use crate::replay::files::write_atomic;
use serde::{Deserialize, Serialize};
use serde_json::json;
use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// How to run the peers.
#[derive(Debug, Clone)]
pub struct PeerOptions {
    /// The interpreter (one with `ompl` installed).
    pub python: PathBuf,
    /// `tools/ompl_peers.py`.
    pub script: PathBuf,
    /// OMPL planner class names, run in this order.
    pub planners: Vec<String>,
    /// Each run's time limit, s.
    pub budget_s: f64,
    pub seed: u64,
}

/// A query's world grid on disk, one bit a voxel, as the script reads it.
#[derive(Debug, Clone, PartialEq)]
pub struct GridFile {
    pub name: String,
    pub origin: [f64; 3],
    pub voxel: f64,
    pub dims: [usize; 3],
}

impl GridFile {
    pub fn write(dir: &Path, index: usize, grid: &Occupancy) -> Result<GridFile, BenchError> {
        let name = format!("q{index}.bits");
        let path = dir.join(&name);
        write_atomic(&path, &grid.packed_bits()).map_err(io(&path))?;
        Ok(GridFile {
            name,
            origin: grid.origin.into(),
            voxel: grid.voxel,
            dims: grid.dims,
        })
    }
}

/// One planner on one query: time to its first solution and to 1.05 × the ground truth.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PeerResult {
    pub index: usize,
    pub planner: String,
    pub budget_s: f64,
    /// None when it found nothing within the budget.
    pub first_ms: Option<f64>,
    pub first_m: Option<f64>,
    pub first_checks: u64,
    /// None when it did not reach 1.05 × the ground truth within the budget.
    pub near_ms: Option<f64>,
    /// The shortest path of the second run, reached or not.
    pub best_m: Option<f64>,
    pub near_checks: u64,
}

#[derive(Deserialize)]
struct Answer {
    ompl_version: String,
    results: Vec<PeerResult>,
}

/// OMPL's version, from the script run with `--check`: before any scene is measured, so that a
/// Python without the bindings is found at once.
pub fn check(options: &PeerOptions) -> Result<String, BenchError> {
    // A Python without the bindings is the user's choice to mend, as a missing one is.
    let stdout =
        script(options, &[std::ffi::OsStr::new("--check")], &mut |_| {}).map_err(|e| match e {
            BenchError::Peers(why) => BenchError::Input(format!(
                "{why} (install ompl there, or --peers none leaves the peers out)"
            )),
            other => other,
        })?;
    Ok(stdout.trim().to_string())
}

/// The script run with `args` to a successful end; returns what it printed on stdout. Its
/// `ompl_peers:` lines on stderr go to `progress` as they come, a query at a time.
fn script(
    options: &PeerOptions,
    args: &[&std::ffi::OsStr],
    progress: &mut dyn FnMut(String),
) -> Result<String, BenchError> {
    let cannot = |e: std::io::Error| {
        BenchError::Input(format!(
            "{}: cannot run the peers' Python: {e} (`bash .ci/run` makes .venv with ompl; \
             or --python one that has it; --peers none leaves the peers out)",
            options.python.display()
        ))
    };
    let mut child = Command::new(&options.python)
        .arg(&options.script)
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(cannot)?;
    // The script's own complaint, or Python's last line (an import error, say): nanobind's
    // notes on leaked objects at exit are not it.
    let mut last = String::new();
    if let Some(stderr) = child.stderr.take() {
        for line in BufReader::new(stderr).lines() {
            let line = line.map_err(cannot)?;
            if line.starts_with("ompl_peers:") {
                progress(format!("  {line}"));
            }
            if !line.starts_with("nanobind") && !line.trim().is_empty() {
                last = line;
            }
        }
    }
    // The script prints a line or two on stdout at most, so stderr cannot wait on it.
    let mut stdout = String::new();
    if let Some(mut out) = child.stdout.take() {
        out.read_to_string(&mut stdout).map_err(cannot)?;
    }
    let status = child.wait().map_err(cannot)?;
    if status.success() {
        return Ok(stdout);
    }
    if last.is_empty() {
        last = "no message".into();
    }
    Err(BenchError::Peers(format!(
        "{}: {} failed ({status}): {last}",
        options.script.display(),
        options.python.display(),
    )))
}

/// Runs the peers on every query of `measured` that has a world grid and a ground truth, and
/// files their results under the queries. Returns OMPL's version.
pub fn run(
    options: &PeerOptions,
    dir: &Path,
    measured: &mut Measured,
    progress: &mut dyn FnMut(String),
) -> Result<String, BenchError> {
    let jobs: Vec<serde_json::Value> = measured
        .queries
        .iter()
        .filter_map(|q| Some((q, q.grid.as_ref()?, q.gt.as_ref()?)))
        .map(|(q, grid, gt)| {
            json!({
                "index": q.index,
                "grid": grid.name,
                "origin": grid.origin,
                "voxel": grid.voxel,
                "dims": grid.dims,
                "start": q.start,
                "goal": q.goal,
                "gt_len_m": gt.len_m,
            })
        })
        .collect();
    let job = json!({
        "seed": options.seed,
        "budget_s": options.budget_s,
        "planners": options.planners,
        "queries": jobs,
    });
    let job_path = dir.join("job.json");
    let answer_path = dir.join("result.json");
    write_atomic(&job_path, job.to_string().as_bytes()).map_err(io(&job_path))?;
    script(
        options,
        &[job_path.as_os_str(), answer_path.as_os_str()],
        progress,
    )?;
    let text = std::fs::read_to_string(&answer_path).map_err(io(&answer_path))?;
    let answer: Answer = serde_json::from_str(&text).map_err(|e| {
        BenchError::Peers(format!(
            "{}: not the peers' answer: {e}",
            answer_path.display()
        ))
    })?;
    for result in answer.results {
        let query: Option<&mut QueryResult> = measured
            .queries
            .iter_mut()
            .find(|q| q.index == result.index);
        match query {
            Some(q) => q.peers.push(result),
            None => {
                return Err(BenchError::Peers(format!(
                    "{}: a result for query {}, which was not asked",
                    answer_path.display(),
                    result.index
                )))
            }
        }
    }
    Ok(answer.ompl_version)
}
