//! Properties of the layered map and the local graph over random scenes of boxes: no edge
//! crosses an obstacle, no vertex sits inside one, and the output depends on nothing but the
//! input (not on point order, repetition or threads).

mod common;

use airfar::planner::geom::{point_segment_distance, P2};
use airfar::planner::layers::build_layers_on;
use airfar::planner::layers::{Layer, LayerStack, Polygon, VertexKind};
use airfar::planner::vgraph::build_local_graph_with;
use airfar::planner::vgraph::visibility::Visibility;
use airfar::planner::vgraph::LocalVertex;
use airfar::planner::{build_layers, build_local_graph, Config, LocalGraph};
use common::clouds::box_surface;
use nalgebra::{Point3, Vector2};
use proptest::prelude::*;
use proptest::test_runner::{Config as ProptestConfig, RngSeed};
use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Cases per property: few, so the file runs in seconds in a debug build. `PROPTEST_CASES`
/// asks for more, `PROPTEST_RNG_SEED` for other scenes; by default every run draws the same.
fn proptest_config() -> ProptestConfig {
    let env = |name: &str| std::env::var(name).ok().and_then(|v| v.parse::<u64>().ok());
    ProptestConfig {
        cases: env("PROPTEST_CASES").map_or(24, |n| n as u32),
        rng_seed: RngSeed::Fixed(env("PROPTEST_RNG_SEED").unwrap_or(0xA1F_A12)),
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

fn config() -> Config {
    Config {
        sample_vertices: 3,
        ..Config::default()
    }
}

/// Spacing of the surface points of the boxes, m: coarse enough to run fast, fine enough that
/// every cell a face crosses gets a point.
const STEP: f64 = 0.1;

/// A point is inside an obstacle only when a disc of this radius around it is, m: points on a
/// boundary (an edge along a polygon's side) are not inside.
const INSIDE_MARGIN: f64 = 0.01;

/// Spacing of the probes along an edge, m.
const PROBE_STEP: f64 = 0.02;

#[derive(Debug, Clone)]
struct Scene {
    /// Axis-aligned boxes, (min, max) corners.
    boxes: Vec<([f64; 3], [f64; 3])>,
    robot: Point3<f64>,
    frame_index: u64,
}

impl Scene {
    fn cloud(&self) -> Vec<Point3<f64>> {
        self.boxes
            .iter()
            .flat_map(|(min, max)| box_surface(*min, *max, STEP))
            .collect()
    }

    /// Whether the robot stands clear of every box's inflated footprint.
    fn robot_is_free(&self) -> bool {
        let clear = config().robot_radius + 2.0 * config().resolution;
        self.boxes.iter().all(|(min, max)| {
            self.robot.x < min[0] - clear
                || self.robot.x > max[0] + clear
                || self.robot.y < min[1] - clear
                || self.robot.y > max[1] + clear
        })
    }
}

/// A box within 15 m of the robot's origin, on the ground or floating up to 2 m above it.
fn a_box() -> impl Strategy<Value = ([f64; 3], [f64; 3])> {
    (
        (-15.0..15.0f64, -15.0..15.0f64),
        (0.5..6.0f64, 0.5..6.0f64),
        prop_oneof![Just(0.0), 0.0..2.0f64],
        0.5..5.0f64,
    )
        .prop_map(|((x, y), (w, d), z0, h)| ([x, y, z0], [x + w, y + d, z0 + h]))
}

fn a_scene() -> impl Strategy<Value = Scene> {
    (
        prop::collection::vec(a_box(), 1..=6),
        1.0..3.0f64,
        0..1000u64,
    )
        .prop_map(|(boxes, z, frame_index)| Scene {
            boxes,
            robot: Point3::new(0.0, 0.0, z),
            frame_index,
        })
        .prop_filter("the robot must stand in free space", Scene::robot_is_free)
}

fn build(cloud: &[Point3<f64>], scene: &Scene) -> (LayerStack, LocalGraph) {
    let c = config();
    let stack = build_layers(cloud, &scene.robot, &c);
    let graph = build_local_graph(&stack, &c, scene.frame_index);
    (stack, graph)
}

/// Whether `p` is deeper than `INSIDE_MARGIN` inside the obstacle of `poly`.
fn strictly_inside(poly: &Polygon, p: P2) -> bool {
    let (lo, hi) = bounds(&poly.outer);
    let in_box = p.x > lo.x && p.x < hi.x && p.y > lo.y && p.y < hi.y;
    in_box
        && poly.contains(p)
        && poly
            .rings()
            .all(|ring| distance_to_ring(ring, p) > INSIDE_MARGIN)
}

fn bounds(ring: &[P2]) -> (P2, P2) {
    ring.iter().fold(
        (P2::new(f64::MAX, f64::MAX), P2::new(f64::MIN, f64::MIN)),
        |(lo, hi), p| (lo.inf(p), hi.sup(p)),
    )
}

fn distance_to_ring(ring: &[P2], p: P2) -> f64 {
    (0..ring.len())
        .map(|i| point_segment_distance(p, ring[i], ring[(i + 1) % ring.len()]))
        .fold(f64::INFINITY, f64::min)
}

/// The layers whose slice (height ± half a spacing) holds height `z`.
fn slices_at(stack: &LayerStack, z: f64) -> impl Iterator<Item = &Layer> {
    let half = stack.layer_spacing / 2.0 + 1e-9;
    stack
        .layers
        .iter()
        .filter(move |l| (z - l.height).abs() <= half)
}

/// The first point of the segment a–b, more than a cell from either end, that is inside an
/// obstacle of a layer whose slice holds it: `(point, layer index, polygon)`.
fn first_blocked_probe(
    stack: &LayerStack,
    a: &LocalVertex,
    b: &LocalVertex,
) -> Option<(Point3<f64>, i32, usize)> {
    let run = (b.xy() - a.xy()).norm();
    let end_margin = stack.resolution;
    let probes = ((run - 2.0 * end_margin) / PROBE_STEP).floor();
    (0..=probes.max(-1.0) as i64).find_map(|k| {
        let t = (end_margin + k as f64 * PROBE_STEP) / run;
        let p = a.position + (b.position - a.position) * t;
        slices_at(stack, p.z).find_map(|layer| {
            let q = P2::new(p.x, p.y);
            let hit = layer
                .polygons
                .iter()
                .position(|poly| strictly_inside(poly, q));
            hit.map(|pi| (p, layer.index, pi))
        })
    })
}

/// Why graph vertex `v` is inside an obstacle of its layer, if it is.
fn misplaced(stack: &LayerStack, v: &LocalVertex) -> Option<String> {
    let layer = &stack.layers[v.slot];
    let own = match v.contour_vertex {
        Some(ci) => {
            let cv = &layer.vertices[ci];
            let Some(ring) = layer.polygons[cv.polygon].rings().nth(cv.ring) else {
                return Some(format!("its contour vertex has no ring: {cv:?}"));
            };
            let off = distance_to_ring(ring, v.xy());
            if cv.position != v.xy() || off > 1e-6 {
                return Some(format!("{off} m off its own ring: {cv:?}"));
            }
            Some(cv.polygon)
        }
        None => None,
    };
    layer
        .polygons
        .iter()
        .enumerate()
        .find(|(pi, poly)| Some(*pi) != own && strictly_inside(poly, v.xy()))
        .map(|(pi, poly)| format!("inside polygon {pi} of layer {}: {poly:?}", layer.index))
}

/// The first edge of the graph that passes through an obstacle, described.
fn first_crossing_edge(stack: &LayerStack, graph: &LocalGraph) -> Option<String> {
    graph.edges.iter().find_map(|&(i, j)| {
        let (a, b) = (&graph.vertices[i as usize], &graph.vertices[j as usize]);
        let (p, layer, polygon) = first_blocked_probe(stack, a, b)?;
        Some(format!(
            "edge {i}–{j} {a:?} → {b:?} passes through polygon {polygon} of layer {layer} at {p}"
        ))
    })
}

proptest! {
    #![proptest_config(proptest_config())]

    #[test]

    fn no_visibility_edge_crosses_a_polygon(scene in a_scene()) {
        let (stack, graph) = build(&scene.cloud(), &scene);
        let crossing = first_crossing_edge(&stack, &graph);
        prop_assert!(crossing.is_none(), "{}", crossing.unwrap_or_default());
    }

    #[test]
    fn no_graph_vertex_lies_inside_an_obstacle(scene in a_scene()) {
        let (stack, graph) = build(&scene.cloud(), &scene);
        for v in &graph.vertices {
            let why = misplaced(&stack, v);
            prop_assert!(why.is_none(), "vertex {v:?}: {}", why.unwrap_or_default());
        }
    }

    #[test]
    fn shuffling_the_points_changes_nothing(scene in a_scene(), seed in any::<u64>()) {
        let cloud = scene.cloud();
        let mut shuffled = cloud.clone();
        shuffled.shuffle(&mut ChaCha8Rng::seed_from_u64(seed));
        let (stack, graph) = build(&cloud, &scene);
        let (stack2, graph2) = build(&shuffled, &scene);
        prop_assert_eq!(&stack, &stack2);
        prop_assert_eq!(&graph, &graph2);
        prop_assert_eq!(json(&stack, &graph), json(&stack2, &graph2));
    }

    #[test]
    fn the_output_is_the_same_every_time_and_on_every_thread(scene in a_scene()) {
        let cloud = scene.cloud();
        let once = build(&cloud, &scene);
        prop_assert_eq!(&build(&cloud, &scene), &once);
        let [left, right] = std::thread::scope(|s| {
            let workers = [0, 1].map(|_| s.spawn(|| build(&cloud, &scene)));
            workers.map(|w| w.join().expect("a build thread panicked"))
        });
        prop_assert_eq!(&left, &once);
        prop_assert_eq!(&right, &once);
        prop_assert_eq!(json(&left.0, &left.1), json(&once.0, &once.1));
        // Layers and graph shared out over 1, 2 and 3 threads: the same output, checks and all.
        for threads in [1, 2, 3] {
            let stack = build_layers_on(&cloud, &scene.robot, &config(), threads);
            let vis = Visibility::new(&stack, &config());
            let graph =
                build_local_graph_with(&stack, &vis, &config(), scene.frame_index, threads);
            prop_assert_eq!(&stack, &once.0, "{} threads", threads);
            prop_assert_eq!(&graph, &once.1, "{} threads", threads);
        }
    }
}

fn json(stack: &LayerStack, graph: &LocalGraph) -> String {
    serde_json::to_string(&(stack, graph)).expect("the planner's output serializes")
}

// Minimal cases of what `no_visibility_edge_crosses_a_polygon` found.

/// Two boxes 12 m apart, the far one's left side 0.35 m right of the near one's: the edge
/// between their lower-left corners leaves the near corner 2° inside the box's wedge (within
/// the free cone's 12° margin) and runs along the inside of the inflated box's left side, up
/// to 7 cm deep, for 1.8 m. The visibility test only sees the segment pushed a cell off each
/// corner, which passes outside the box.
#[test]

fn an_edge_does_not_run_inside_its_own_corners_obstacle() {
    let scene = Scene {
        boxes: vec![
            ([0.0, 0.0, 0.0], [1.0, 1.0, 0.5]),
            ([0.35, 12.05, 0.0], [0.85, 12.55, 0.5]),
        ],
        robot: Point3::new(-5.0, 5.0, 1.0),
        frame_index: 0,
    };
    let (stack, graph) = build(&scene.cloud(), &scene);
    let crossing = first_crossing_edge(&stack, &graph);
    assert!(crossing.is_none(), "{}", crossing.unwrap_or_default());
}

/// A sample on layer 1 and one on layer 3, 6 m apart, with an obstacle on layer 2 that holds
/// the whole stretch of the segment in layer 2's slice (x from 1.5 to 4.5 m): the stretch
/// crosses no polygon edge, so the edge test alone lets it through.
#[test]

fn an_inter_layer_edge_whose_middle_stretch_lies_inside_an_obstacle_is_rejected() {
    let square = |x0: f64, y0: f64, x1: f64, y1: f64| Polygon {
        outer: [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
            .map(|(x, y)| P2::new(x, y))
            .to_vec(),
        holes: vec![],
        is_pillar: false,
    };
    let c = config();
    let stack = LayerStack {
        window_origin: P2::new(-30.0, -30.0),
        window_size: 60.0,
        resolution: c.resolution,
        layer_spacing: c.layer_spacing,
        layers: (1..=3)
            .map(|k: i32| {
                let height = f64::from(k) * c.layer_spacing;
                Layer {
                    index: k,
                    height,
                    band: [
                        height - c.slab_thickness / 2.0,
                        height + c.slab_thickness / 2.0,
                    ],
                    polygons: (k == 2)
                        .then(|| square(1.0, -1.0, 5.0, 1.0))
                        .into_iter()
                        .collect(),
                    vertices: vec![],
                }
            })
            .collect(),
    };
    let sample = |slot: usize, x: f64| LocalVertex {
        id: slot as u32,
        slot,
        layer: stack.layers[slot].index,
        position: Point3::new(x, 0.0, stack.layers[slot].height),
        kind: VertexKind::Sample,
        surface_dirs: [Vector2::zeros(); 2],
        contour_vertex: None,
    };
    let (low, high) = (sample(0, 0.0), sample(2, 6.0));
    let blocked = first_blocked_probe(&stack, &low, &high);
    assert!(
        blocked.is_some(),
        "the layer-2 stretch is inside the square"
    );
    assert!(
        !Visibility::new(&stack, &c).visible(&low, &high),
        "visible through {blocked:?}"
    );
}
