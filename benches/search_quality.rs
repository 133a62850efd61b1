//! Path quality and search time on the simulated garage and factory (paper Tables: search
//! time, path quality): the dataset's mapping flight is replayed, then seeded start/goal pairs
//! near the flown route are planned on the mapped graph and scored against four voxel ground
//! truths. Two take their obstacles from the mapped clouds, as `airfar plan` does, and two from
//! the scene's world, the obstacles as they are (the mapping flight's LiDAR never sees the
//! ceiling right above it, so the clouds leave gaps in the slabs a voxel search flies through).
//! Of each pair, one grows the voxels up and down by half a slab; the other blocks a height
//! wherever the slab of a layer that carries it holds an obstacle, as the planner's layers do.
//! They set apart what the layered map cannot hold from what the search and refinement lose.
//!
//! Run `airfar dataset build garage factory` first; then `cargo bench --bench search_quality`.
//! `AIRFAR_BENCH_SCENES=garage` limits the scenes, `AIRFAR_BENCH_QUERIES=N` sets the count,
//! `AIRFAR_BENCH_QUERY=K` runs query K alone and prints its paths,
//! `AIRFAR_BENCH_CONFIG=FILE.yaml` plans with that config instead of the defaults, and
//! `AIRFAR_BENCH_REPEAT=N` sets how many times each search is timed (5: the median is
//! reported, as a shared machine's slow moments would make one run's time say little).

mod common;

use airfar::bag::Bag;
use airfar::baseline::{self, Occupancy};
use airfar::planner::layers::build_layers;
use airfar::planner::search::{self, Outcome};
use airfar::planner::{Config, Planner};
use airfar::replay::{FrameOptions, Frames};
use airfar::sim::dataset::read_manifest;
use airfar::sim::mesh::Mesh;
use airfar::sim::world::load_world_in;
use nalgebra::Point3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::Path;
use std::time::Instant;

struct Query {
    start: Point3<f64>,
    goal: Point3<f64>,
}

fn percentile(v: &mut [f64], p: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        return f64::NAN;
    }
    v[((v.len() - 1) as f64 * p).round() as usize]
}

fn main() {
    let queries = common::env_number("AIRFAR_BENCH_QUERIES", 20);
    for scene in common::scenes("garage,factory") {
        if let Some(bag_dir) = common::built_dataset(&scene) {
            run_scene(&scene, &bag_dir, queries);
        }
    }
}

/// The world a dataset was recorded in, from its recipe in the manifest, as one mesh.
fn world_mesh(scene: &str) -> Mesh {
    let datasets = Path::new(env!("CARGO_MANIFEST_DIR")).join("datasets");
    let manifest = read_manifest(&datasets.join("manifest.toml")).expect("the manifest reads");
    let dataset = manifest
        .datasets
        .iter()
        .find(|d| d.name == scene)
        .expect("the scene is in the manifest");
    load_world_in(&datasets, &dataset.recipe.world)
        .expect("the dataset's world loads")
        .mesh()
}

fn run_scene(scene: &str, bag_dir: &Path, count: usize) {
    let bag = Bag::open(bag_dir).expect("the dataset opens");
    let world = world_mesh(scene);
    let mut planner = Planner::new(common::config());
    let mut route = Vec::new();
    let clock = Instant::now();
    let mut update_ms = Vec::new();
    for frame in Frames::new(&bag, FrameOptions::default()).expect("frames") {
        let frame = frame.expect("a frame");
        let t = Instant::now();
        let mut report = planner.update(&frame);
        update_ms.push(t.elapsed().as_secs_f64() * 1e3);
        let no_goal = airfar::planner::Frame {
            goal: None,
            ..frame.clone()
        };
        planner.search(&no_goal, &mut report);
        route.push(frame.robot);
    }
    let replay_s = clock.elapsed().as_secs_f64();
    let n = route.len();
    println!(
        "{scene}: {n} frames mapped in {replay_s:.1} s ({:.1} frames/s); graph {} vertices, {} edges; update p50 {:.1} ms, p90 {:.1} ms, max {:.1} ms",
        n as f64 / replay_s,
        planner.graph.vertices.len(),
        planner.graph.edges.len(),
        percentile(&mut update_ms.clone(), 0.5),
        percentile(&mut update_ms.clone(), 0.9),
        percentile(&mut update_ms, 1.0),
    );
    // One layer stack over the whole mapped area: the known obstacles for every query.
    let (lo, hi) = route.iter().fold(
        (
            Point3::new(f64::MAX, f64::MAX, f64::MAX),
            Point3::new(f64::MIN, f64::MIN, f64::MIN),
        ),
        |(lo, hi), p| (lo.inf(p), hi.sup(p)),
    );
    let margin = 30.0;
    let centre = Point3::new(
        (lo.x + hi.x) / 2.0,
        (lo.y + hi.y) / 2.0,
        (lo.z + hi.z) / 2.0,
    );
    let side = (hi.x - lo.x).max(hi.y - lo.y) + 2.0 * margin;
    let config = Config {
        window_size: side,
        window_below: centre.z + 1.0,
        window_above: (hi.z - centre.z) + 6.0,
        ..planner.config.clone()
    };
    let points = planner.map.points_in(
        [
            centre.x - side / 2.0,
            centre.y - side / 2.0,
            f64::NEG_INFINITY,
        ],
        [centre.x + side / 2.0, centre.y + side / 2.0, f64::INFINITY],
    );
    let stack = build_layers(&points, &centre, &config);
    let vis = airfar::planner::vgraph::visibility::Visibility::new(&stack, &config);
    let t = Instant::now();
    let base = search::SearchBase::new(&planner.graph, &stack);
    println!(
        "{scene}: search graph built once for every query in {:.2} ms",
        t.elapsed().as_secs_f64() * 1e3
    );
    let free = |p: &Point3<f64>| {
        search::slot_at(&stack, p.z)
            .is_some_and(|s| !vis.blocked_at(s, airfar::planner::geom::P2::new(p.x, p.y)))
    };
    // Seeded queries: start and goal near the flown route, in free space, at least 30 m apart.
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut qs = Vec::new();
    let near_route = |rng: &mut ChaCha8Rng| {
        let base = route[rng.random_range(0..n)];
        Point3::new(
            base.x + rng.random_range(-4.0..4.0),
            base.y + rng.random_range(-4.0..4.0),
            base.z,
        )
    };
    for _ in 0..count * 50 {
        if qs.len() == count {
            break;
        }
        let (s, g) = (near_route(&mut rng), near_route(&mut rng));
        if (s - g).norm() >= 30.0 && free(&s) && free(&g) {
            qs.push(Query { start: s, goal: g });
        }
    }
    // And the longest flight the route allows, for the long-path search times: the
    // two route points farthest apart (every 5th point), both in free space.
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
        qs.push(Query {
            start: route[i],
            goal: route[j],
        });
    }
    let gt_voxel = if side > 200.0 { 0.3 } else { config.resolution };
    println!(
        "{scene}: {} queries (the last is the longest pair on the route), ground truth voxel {gt_voxel} m",
        qs.len()
    );
    let mut header = String::from("  query  straight_m   initial_m  refined_m");
    for reference in REFERENCES {
        header += &format!("  {0:>13}_m  {0:>13}_%", reference.label);
    }
    println!("{header}  initial_ms  refined_ms  astar_ms  expanded  checks  refined_checks");
    let mut scores: Vec<Scores> = REFERENCES.iter().map(|_| Scores::default()).collect();
    let (mut t_init, mut t_ref, mut t_gt) = (Vec::new(), Vec::new(), Vec::new());
    // One query alone, with both paths printed, to see where a poor one goes wrong.
    let repeat = common::env_number("AIRFAR_BENCH_REPEAT", 5).max(1);
    let only_query: Option<usize> = std::env::var("AIRFAR_BENCH_QUERY")
        .ok()
        .and_then(|v| v.parse().ok());
    for (i, q) in qs.iter().enumerate() {
        if only_query.is_some_and(|only| only != i) {
            continue;
        }
        let initial_cfg = Config {
            refine_iterations: 0,
            ..config.clone()
        };
        let plan = |config: &Config| search::plan_on(&base, &stack, &vis, q.start, q.goal, config);
        let (initial, initial_ms) = timed(repeat, || plan(&initial_cfg));
        let (refined, refined_ms) = timed(repeat, || plan(&config));
        let glo = Point3::new(
            q.start.x.min(q.goal.x) - margin,
            q.start.y.min(q.goal.y) - margin,
            config.ground_z + config.ground_clearance,
        );
        let ghi = Point3::new(
            q.start.x.max(q.goal.x) + margin,
            q.start.y.max(q.goal.y) + margin,
            // The planner's own flight envelope: no higher than its layers ever reach.
            hi.z + planner.config.window_above,
        );
        let pts = planner.map.points_in(
            [glo.x, glo.y, f64::NEG_INFINITY],
            [ghi.x, ghi.y, f64::INFINITY],
        );
        let band_of = |z: f64| search::slot_at(&stack, z).map_or([z, z], |s| stack.layers[s].band);
        let (radius, half_slab) = (config.robot_radius, config.slab_thickness / 2.0);
        // The world's surfaces, sampled finer than the voxels.
        let surfaces = |mark: &mut dyn FnMut(&Point3<f64>)| {
            world.surface_points(gt_voxel / 2.0, &glo, &ghi, mark)
        };
        let clouds = |mark: &mut dyn FnMut(&Point3<f64>)| pts.iter().for_each(mark);
        let mut gt_ms = f64::NAN;
        let truths: Vec<Option<baseline::GroundTruth>> = REFERENCES
            .iter()
            .map(|reference| {
                let t = Instant::now();
                let emit = |mark: &mut dyn FnMut(&Point3<f64>)| match reference.source {
                    Source::Clouds => clouds(mark),
                    Source::World => surfaces(mark),
                };
                let grid = if reference.slabs {
                    Occupancy::from_marks_in_bands(glo, ghi, gt_voxel, radius, band_of, emit)
                } else {
                    Occupancy::from_marks(glo, ghi, gt_voxel, radius, half_slab, emit)
                };
                let truth = grid.and_then(|grid| baseline::plan(&grid, &q.start, &q.goal));
                if gt_ms.is_nan() {
                    // The first reference is what `airfar plan` searches: its time is the
                    // voxel A*'s.
                    gt_ms = t.elapsed().as_secs_f64() * 1e3;
                }
                truth
            })
            .collect();
        let found = refined.outcome == Outcome::Found;
        let mut row = format!(
            "  {i:5}  {:10.1}  {:10.1}  {:9.1}",
            (q.goal - q.start).norm(),
            initial.initial_len,
            refined.refined_len,
        );
        for (truth, score) in truths.iter().zip(&mut scores) {
            let (len, quality) = match truth {
                Some(g) if found => (g.length, 100.0 * g.length / refined.refined_len),
                Some(g) => (g.length, 0.0),
                None => (f64::NAN, f64::NAN),
            };
            score.add(truth.is_some(), found, quality);
            row += &format!("  {len:15.1}  {quality:15.1}");
        }
        if only_query == Some(i) {
            let fmt = |p: &[Point3<f64>]| {
                p.iter()
                    .map(|q| format!("({:.2},{:.2},{:.2})", q.x, q.y, q.z))
                    .collect::<Vec<_>>()
                    .join(" ")
            };
            println!(
                "  ours ({} candidates inserted): {}",
                refined.inserted,
                fmt(&refined.refined)
            );
            for (truth, reference) in truths.iter().zip(REFERENCES) {
                if let Some(g) = truth {
                    println!("  ground truth {}: {}", reference.label, fmt(&g.path));
                }
            }
        }
        t_init.push(initial_ms);
        t_ref.push(refined_ms);
        t_gt.push(gt_ms);
        println!(
            "{row}  {initial_ms:10.2}  {refined_ms:10.2}  {gt_ms:8.0}  {:8}  {:6}  {:14}",
            initial.expansions, initial.visibility_checks, refined.visibility_checks,
        );
    }
    println!(
        "{scene}: search p50 initial {:.2} ms, refined {:.2} ms; voxel A* p50 {:.0} ms",
        percentile(&mut t_init, 0.5),
        percentile(&mut t_ref, 0.5),
        percentile(&mut t_gt, 0.5),
    );
    for (score, reference) in scores.iter_mut().zip(REFERENCES) {
        println!("{scene}: against {}, {}", reference.what, score.spread());
    }
}

/// Where a ground truth's obstacles come from.
#[derive(Clone, Copy)]
enum Source {
    /// The mapping flight's clouds, as the planner's map holds them.
    Clouds,
    /// The scene's surfaces as they are.
    World,
}

/// One ground truth the planner's paths are scored against.
struct Reference {
    /// Its column in the table.
    label: &'static str,
    /// What it is, for the summary lines.
    what: &'static str,
    source: Source,
    /// Whether each height is blocked as the slab of the layer carrying it sees it, rather
    /// than by voxels grown up and down by half a slab.
    slabs: bool,
}

/// The first is what `airfar plan` reports; the others set apart what the map loses from what
/// the search and refinement lose.
const REFERENCES: [Reference; 4] = [
    Reference {
        label: "gt",
        what: "the clouds' ground truth",
        source: Source::Clouds,
        slabs: false,
    },
    Reference {
        label: "world_gt",
        what: "the world's ground truth",
        source: Source::World,
        slabs: false,
    },
    Reference {
        label: "layers_gt",
        what: "the world's ground truth as the layers see it",
        source: Source::World,
        slabs: true,
    },
    Reference {
        label: "cloud_layers_gt",
        what: "the clouds' ground truth as the layers see them",
        source: Source::Clouds,
        slabs: true,
    },
];

/// Path quality over the queries with a ground truth, in %, and the queries we found no
/// path for though it did.
#[derive(Default)]
struct Scores {
    quality: Vec<f64>,
    failures: usize,
}

impl Scores {
    fn add(&mut self, has_truth: bool, found: bool, quality: f64) {
        match (has_truth, found) {
            (true, true) => self.quality.push(quality),
            (true, false) => self.failures += 1,
            (false, _) => {}
        }
    }

    fn spread(&mut self) -> String {
        let failures = self.failures;
        let quality = &mut self.quality;
        format!(
            "quality over {} queries: min {:.1} %, median {:.1} %, max {:.1} %; {failures} without a path",
            quality.len(),
            percentile(quality, 0.0),
            percentile(quality, 0.5),
            percentile(quality, 1.0),
        )
    }
}

/// What `search` gives, and the median of its times over `runs` runs, ms. Every run must give
/// the same result: the planner is deterministic.
fn timed(runs: usize, search: impl Fn() -> search::SearchResult) -> (search::SearchResult, f64) {
    let mut times = Vec::with_capacity(runs);
    let mut first = None;
    for _ in 0..runs {
        let t = Instant::now();
        let result = search();
        times.push(t.elapsed().as_secs_f64() * 1e3);
        match &first {
            None => first = Some(result),
            Some(f) => assert_eq!(*f, result, "a search gave another result when run again"),
        }
    }
    (
        first.expect("at least one run"),
        percentile(&mut times, 0.5),
    )
}
