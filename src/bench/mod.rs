//! `airfar bench`: the paper's tables measured on this machine in one run. Each scene's mapping
//! flight is replayed with its update times taken; then seeded start/goal queries are planned on
//! the mapped graph beside the voxel ground truth and OMPL's RRT* and BIT* (`tools/ompl_peers.py`).
//! Time is measured here, outside the pure core; `report` lays the numbers beside the paper's.

pub mod flights;
pub mod mapping;
pub mod paper;
pub mod peers;
pub mod plots;
pub mod queries;
pub mod report;
pub mod tables;
pub mod targets;

use crate::bag::{Bag, BagError};
use crate::planner::Config;
use crate::sim::dataset::Dataset;
use crate::sim::world::load_world_in;
use crate::sim::SimError;
use std::path::{Path, PathBuf};

pub use crate::replay::timing::Spread;
pub use peers::PeerOptions;
pub use report::{Report, SceneReport};

#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    #[error(transparent)]
    Bag(#[from] BagError),
    #[error(transparent)]
    Sim(#[from] SimError),
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A scene or an option the user gave that cannot be used (exit status 2).
    #[error("{0}")]
    Input(String),
    /// The peers' script failed or answered something else than it should.
    #[error("{0}")]
    Peers(String),
    #[error(transparent)]
    Flight(#[from] crate::fly::FlightError),
}

impl BenchError {
    /// Whether the user's input is at fault (exit status 2) rather than the run.
    pub fn is_bad_input(&self) -> bool {
        match self {
            BenchError::Bag(_) | BenchError::Sim(_) | BenchError::Input(_) => true,
            BenchError::Flight(e) => e.is_bad_input(),
            BenchError::Io { .. } | BenchError::Peers(_) => false,
        }
    }
}

pub(crate) fn io(path: &Path) -> impl FnOnce(std::io::Error) -> BenchError + '_ {
    move |source| BenchError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// What to measure and how.
#[derive(Debug, Clone)]
pub struct Options {
    pub config: Config,
    /// Seeded start/goal queries per scene, besides the longest flight the route allows.
    pub queries: usize,
    pub seed: u64,
    /// How many times each of our searches is timed; the median is kept.
    pub repeat: usize,
    /// OMPL's planners, or None to leave them out.
    pub peers: Option<PeerOptions>,
    /// Where the closed-loop flights go (`DIR/flights/`), or None to fly none.
    pub flights: Option<PathBuf>,
}

/// Benchmarks one dataset of the manifest whose recipes live under `base`, its bag in `bag_dir`;
/// `progress` hears what is being done, one line at a time.
pub fn bench_scene(
    base: &Path,
    dataset: &Dataset,
    bag_dir: &Path,
    options: &Options,
    scratch: &Path,
    progress: &mut dyn FnMut(String),
) -> Result<SceneReport, BenchError> {
    let bag = Bag::open(bag_dir)?;
    let world = load_world_in(base, &dataset.recipe.world)?.mesh();
    progress(format!("{}: replaying the mapping flight", dataset.name));
    let mapped = mapping::map_flight(&bag, bag_dir, &options.config)?;
    let update = Spread::of(&mapped.update_ms);
    progress(format!(
        "{}: {} frames, update p50 {:.1} ms, p90 {:.1} ms, max {:.1} ms; {} vertices, {} edges",
        dataset.name,
        mapped.route.len(),
        update.p50,
        update.p90,
        update.max,
        mapped.planner.graph.vertices.len(),
        mapped.planner.graph.edges.len()
    ));
    let whole = mapping::WholeMap::of(&mapped);
    let queries = queries::seeded(&mapped, &whole, options.queries, options.seed);
    let grid_dir = scratch.join(&dataset.name);
    let peer_dir = options.peers.as_ref().map(|_| grid_dir.as_path());
    let mut results = queries::measure(
        &mapped, &whole, &world, &queries, options, peer_dir, progress,
    )?;
    let mut peer_version = None;
    if let Some(peer_options) = &options.peers {
        progress(format!(
            "{}: OMPL {} on {} queries, {} s each at most",
            dataset.name,
            peer_options.planners.join(" and "),
            results.queries.len(),
            peer_options.budget_s
        ));
        peer_version = Some(peers::run(peer_options, &grid_dir, &mut results, progress)?);
    }
    let mut scene = SceneReport::new(dataset, &mapped, results, peer_version);
    if let Some(out) = &options.flights {
        scene.flights = flights::fly_scene(base, dataset, &options.config, out, progress)?;
    }
    Ok(scene)
}

/// Milliseconds since `clock` started.
pub(crate) fn ms_since(clock: std::time::Instant) -> f64 {
    clock.elapsed().as_secs_f64() * 1e3
}

pub use crate::replay::timing::percentile;
