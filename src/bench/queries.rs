//! A scene's seeded start/goal queries and what each costs: our initial and refined search on
//! the mapped graph, and the voxel ground truth (Lazy Theta*, tightened) over the world's
//! surfaces, which the peers search too, and over the mapped clouds, as `airfar plan` does.

use super::mapping::{Mapped, WholeMap, MARGIN_M};
use super::peers::{GridFile, PeerResult};
use super::{io, ms_since, BenchError, Options};
use crate::baseline::{self, Occupancy};
use crate::planner::geom::P2;
use crate::planner::search::{self, Outcome, SearchResult};
use crate::planner::vgraph::visibility::Visibility;
use crate::planner::Config;
use crate::sim::mesh::Mesh;
use nalgebra::Point3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::time::Instant;

/// The shortest straight line between a seeded query's start and goal, m; half the route's
/// reach on a map too small for it.
pub const MIN_STRAIGHT_M: f64 = 30.0;

/// How far from a route point a seeded start or goal may lie, across, m.
const SPREAD_M: f64 = 4.0;

/// Ground-truth voxels for maps wider than this are coarser, to keep the grid in memory.
const WIDE_MAP_M: f64 = 200.0;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Query {
    pub start: Point3<f64>,
    pub goal: Point3<f64>,
    /// The longest flight the route allows, rather than a seeded pair.
    pub longest: bool,
}

/// `count` queries with start and goal near the flown route (as far as `SPREAD_M` across), in
/// free space, at least `MIN_STRAIGHT_M` apart (or half what the route reaches), drawn from
/// `seed`; then the two route points
/// farthest apart (every 5th point), both free: the long flight of the paper's search tables.
pub fn seeded(mapped: &Mapped, whole: &WholeMap, count: usize, seed: u64) -> Vec<Query> {
    let vis = Visibility::new(&whole.stack, &whole.config);
    let free = |p: &Point3<f64>| {
        search::slot_at(&whole.stack, p.z).is_some_and(|s| !vis.blocked_at(s, P2::new(p.x, p.y)))
    };
    let route = &mapped.route;
    let n = route.len();
    let reach = (mapped.route_max - mapped.route_min).xy().norm() + 2.0 * SPREAD_M;
    let min_straight = MIN_STRAIGHT_M.min(reach / 2.0);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let near_route = |rng: &mut ChaCha8Rng| {
        let base = route[rng.random_range(0..n)];
        Point3::new(
            base.x + rng.random_range(-SPREAD_M..SPREAD_M),
            base.y + rng.random_range(-SPREAD_M..SPREAD_M),
            base.z,
        )
    };
    let mut queries = Vec::new();
    // A bounded number of draws: a small map may have few pairs that far apart.
    for _ in 0..count * 50 {
        if queries.len() == count {
            break;
        }
        let (start, goal) = (near_route(&mut rng), near_route(&mut rng));
        if (start - goal).norm() >= min_straight && free(&start) && free(&goal) {
            queries.push(Query {
                start,
                goal,
                longest: false,
            });
        }
    }
    let longest = (0..n)
        .step_by(5)
        .flat_map(|i| (i + 5..n).step_by(5).map(move |j| (i, j)))
        .filter(|&(i, j)| free(&route[i]) && free(&route[j]))
        .max_by(|&(a, b), &(c, d)| {
            (route[b] - route[a])
                .norm()
                .total_cmp(&(route[d] - route[c]).norm())
                .then((c, d).cmp(&(a, b)))
        });
    if let Some((i, j)) = longest {
        queries.push(Query {
            start: route[i],
            goal: route[j],
            longest: true,
        });
    }
    queries
}

/// One voxel ground truth and what it took.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Truth {
    pub len_m: f64,
    /// Building the occupancy grid, ms.
    pub grid_ms: f64,
    /// The search and its tightening, ms.
    pub search_ms: f64,
    pub expanded: u64,
}

/// One query measured.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct QueryResult {
    pub index: usize,
    pub longest: bool,
    pub start: [f64; 3],
    pub goal: [f64; 3],
    pub straight_m: f64,
    pub outcome: Outcome,
    pub initial_m: Option<f64>,
    pub refined_m: Option<f64>,
    pub initial_ms: f64,
    pub refined_ms: f64,
    pub expansions: u64,
    pub refined_checks: u64,
    /// Over the world's surfaces: the reference for quality, and what the peers search.
    pub gt: Option<Truth>,
    /// Why there is no `gt`.
    pub gt_missing: Option<String>,
    /// Over the mapping flight's clouds (what `airfar plan` reports).
    pub cloud_gt: Option<Truth>,
    pub peers: Vec<PeerResult>,
    /// Where the world's grid was written for the peers.
    #[serde(skip)]
    pub grid: Option<GridFile>,
}

impl QueryResult {
    /// Ground truth / ours, %, where both exist.
    pub fn quality(&self, ours: Option<f64>) -> Option<f64> {
        Some(100.0 * self.gt.as_ref()?.len_m / ours?)
    }
}

/// The queries of one scene, measured.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Measured {
    pub gt_voxel_m: f64,
    pub queries: Vec<QueryResult>,
}

/// The ground truth's voxel: the planner's resolution, twice that on a map too wide to hold so
/// fine a grid.
pub fn gt_voxel_m(mapped: &Mapped, config: &Config) -> f64 {
    let (lo, hi) = (mapped.route_min, mapped.route_max);
    let side = (hi.x - lo.x).max(hi.y - lo.y) + 2.0 * MARGIN_M;
    if side > WIDE_MAP_M {
        2.0 * config.resolution
    } else {
        config.resolution
    }
}

/// Plans every query with our search (initial only, then refined, each the median of
/// `options.repeat` timings) and both ground truths. With `grid_dir`, each query's world grid is
/// written there for the peers.
pub fn measure(
    mapped: &Mapped,
    whole: &WholeMap,
    world: &Mesh,
    queries: &[Query],
    options: &Options,
    grid_dir: Option<&Path>,
    progress: &mut dyn FnMut(String),
) -> Result<Measured, BenchError> {
    let vis = Visibility::new(&whole.stack, &whole.config);
    let gt_voxel_m = gt_voxel_m(mapped, &whole.config);
    if let Some(dir) = grid_dir {
        std::fs::create_dir_all(dir).map_err(io(dir))?;
    }
    let mut results = Vec::with_capacity(queries.len());
    for (index, q) in queries.iter().enumerate() {
        let ((initial, initial_ms), (refined, refined_ms)) =
            plan_timed(whole, &vis, q, options.repeat);
        let (lo, hi) = truth_box(mapped, q);
        let c = &mapped.planner.config;
        let (radius, half_slab) = (c.robot_radius, c.slab_thickness / 2.0);
        let clock = Instant::now();
        let world_grid = Occupancy::from_marks(lo, hi, gt_voxel_m, radius, half_slab, |mark| {
            world.surface_points(gt_voxel_m / 2.0, &lo, &hi, mark)
        });
        let world_grid_ms = ms_since(clock);
        let world_truth = match &world_grid {
            Some(grid) => truth(grid, q, world_grid_ms),
            None => Err("no grid: the box is empty".into()),
        };
        let (gt, gt_missing) = match world_truth {
            Ok(t) => (Some(t), None),
            Err(why) => (None, Some(why)),
        };
        let grid = match (grid_dir, &world_grid) {
            (Some(dir), Some(g)) => Some(GridFile::write(dir, index, g)?),
            _ => None,
        };
        drop(world_grid);
        let clock = Instant::now();
        let points = mapped
            .planner
            .map
            .points_in([lo.x, lo.y, f64::NEG_INFINITY], [hi.x, hi.y, f64::INFINITY]);
        let cloud_grid = Occupancy::from_points(&points, lo, hi, gt_voxel_m, radius, half_slab);
        let cloud_grid_ms = ms_since(clock);
        let cloud_gt = cloud_grid
            .as_ref()
            .and_then(|grid| truth(grid, q, cloud_grid_ms).ok());
        let found = |r: &SearchResult, len: f64| (r.outcome == Outcome::Found).then_some(len);
        let result = QueryResult {
            index,
            longest: q.longest,
            start: q.start.into(),
            goal: q.goal.into(),
            straight_m: (q.goal - q.start).norm(),
            outcome: refined.outcome,
            initial_m: found(&initial, initial.initial_len),
            refined_m: found(&refined, refined.refined_len),
            initial_ms,
            refined_ms,
            expansions: initial.expansions,
            refined_checks: refined.visibility_checks,
            gt,
            gt_missing,
            cloud_gt,
            peers: Vec::new(),
            grid,
        };
        progress(describe(&result));
        results.push(result);
    }
    Ok(Measured {
        gt_voxel_m,
        queries: results,
    })
}

/// Our search for `q`, initial path only and then refined: each result with its median time
/// over `repeat` runs, ms.
pub fn plan_timed(
    whole: &WholeMap,
    vis: &Visibility,
    q: &Query,
    repeat: usize,
) -> ((SearchResult, f64), (SearchResult, f64)) {
    let plan =
        |config: &Config| search::plan_on(&whole.base, &whole.stack, vis, q.start, q.goal, config);
    let initial_config = Config {
        refine_iterations: 0,
        ..whole.config.clone()
    };
    (
        timed(repeat, || plan(&initial_config)),
        timed(repeat, || plan(&whole.config)),
    )
}

/// The box a query's ground truth searches: the query's box and `MARGIN_M` around it across,
/// from the ground clearance up to as high as the planner's layers ever reach.
pub fn truth_box(mapped: &Mapped, q: &Query) -> (Point3<f64>, Point3<f64>) {
    let c = &mapped.planner.config;
    let lo = Point3::new(
        q.start.x.min(q.goal.x) - MARGIN_M,
        q.start.y.min(q.goal.y) - MARGIN_M,
        c.ground_z + c.ground_clearance,
    );
    let hi = Point3::new(
        q.start.x.max(q.goal.x) + MARGIN_M,
        q.start.y.max(q.goal.y) + MARGIN_M,
        mapped.route_max.z + c.window_above,
    );
    (lo, hi)
}

fn truth(grid: &Occupancy, q: &Query, grid_ms: f64) -> Result<Truth, String> {
    let clock = Instant::now();
    let Some(found) = baseline::plan(grid, &q.start, &q.goal) else {
        return Err(why_no_truth(grid, q));
    };
    Ok(Truth {
        len_m: found.length,
        grid_ms,
        search_ms: ms_since(clock),
        expanded: found.expanded,
    })
}

/// Why the voxel search found nothing: an end outside the grid or in a voxel the drone's
/// radius grows an obstacle over (the world holds what the flight never saw), or no way through.
fn why_no_truth(grid: &Occupancy, q: &Query) -> String {
    for (end, p) in [("start", &q.start), ("goal", &q.goal)] {
        match grid.cell_of(p) {
            None => return format!("the {end} is outside the grid"),
            Some(c) if grid.occupied(c) => {
                return format!(
                    "the {end} is in an occupied voxel (within the drone's radius of an obstacle)"
                )
            }
            Some(_) => {}
        }
    }
    "no voxel path".into()
}

fn describe(r: &QueryResult) -> String {
    let m = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.1} m"));
    format!(
        "  query {:2}{}: {:.0} m apart; ours {} → {} in {:.2} / {:.2} ms; ground truth {}",
        r.index,
        if r.longest { " (longest)" } else { "" },
        r.straight_m,
        m(r.initial_m),
        m(r.refined_m),
        r.initial_ms,
        r.refined_ms,
        match (&r.gt, &r.gt_missing) {
            (Some(t), _) => format!("{:.1} m ({:.0} ms)", t.len_m, t.grid_ms + t.search_ms),
            (None, why) => format!("none: {}", why.as_deref().unwrap_or("not searched")),
        },
    )
}

/// What `search` gives, and the median of its times over `runs` runs, ms. Every run gives the
/// same result, as the planner is deterministic; a run that does not is a bug worth stopping for.
fn timed(runs: usize, search: impl Fn() -> SearchResult) -> (SearchResult, f64) {
    let mut times = Vec::with_capacity(runs.max(1));
    let clock = Instant::now();
    let first = search();
    times.push(ms_since(clock));
    for _ in 1..runs {
        let clock = Instant::now();
        let again = search();
        times.push(ms_since(clock));
        assert_eq!(first, again, "a search gave another result when run again");
    }
    (first, super::percentile(&times, 0.5))
}
