//! The layered map and local graph of a real outdoor LiDAR scan (`../shared/data/real/scan_a.ply`,
//! see its README): plausible layers and counts, the same twice, and a snapshot of the summary.

mod common;

use airfar::planner::layers::{LayerStack, VertexKind};
use airfar::planner::{build_layers, build_local_graph, Config, LocalGraph};
use airfar::sim::read_ply_points;
use nalgebra::Point3;
use serde::Serialize;

/// Points of the scan as the README counts them.
const SCAN_POINTS: usize = 69_792;

/// The scan's valid returns. The file also holds 5 107 returns at exactly (0, 0, 0), the
/// sensor's own position: "no return" placeholders, not obstacles (kept, they would put an
/// obstacle where the robot is).
fn scan_a() -> Option<Vec<Point3<f64>>> {
    let path = common::shared_data()?.join("real/scan_a.ply");
    let points = read_ply_points(&path).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(points.len(), SCAN_POINTS, "{}", path.display());
    Some(
        points
            .into_iter()
            .map(Point3::from)
            .filter(|p| *p != Point3::origin())
            .collect(),
    )
}

/// The scan is in the sensor frame: near the sensor the ground lies 1.8 to 3 m below z = 0,
/// and it rises to about +1.3 m some 30 m away (a slope, or a tilted mount). The planner knows
/// one level ground height; take the 1st percentile of z (-2.56 m), the lowest ground seen,
/// past the few stray returns below it. So no layer is built under the ground, and terrain
/// that rises into a layer is an obstacle on it, as it is for a drone flying at that height.
/// The robot is the sensor, at the origin.
fn scan_config(points: &[Point3<f64>]) -> Config {
    let mut z: Vec<f64> = points.iter().map(|p| p.z).collect();
    z.sort_by(f64::total_cmp);
    Config {
        ground_z: z[z.len() / 100],
        ..Config::default()
    }
}

#[derive(Debug, Serialize)]
struct LayerSummary {
    index: i32,
    height: f64,
    polygons: usize,
    holes: usize,
    convex: usize,
    concave: usize,
    pillar: usize,
    wall: usize,
    graph_vertices: usize,
}

#[derive(Debug, Serialize)]
struct Summary {
    points: usize,
    ground_z_mm: i64,
    layers: Vec<LayerSummary>,
    graph_vertices: usize,
    sample_vertices: usize,
    vertical_connections: usize,
    edges: usize,
    inter_layer_edges: usize,
    visibility_checks: u64,
}

fn summary(points: usize, config: &Config, stack: &LayerStack, graph: &LocalGraph) -> Summary {
    let layers = stack
        .layers
        .iter()
        .enumerate()
        .map(|(slot, l)| {
            let kind = |k: VertexKind| l.vertices.iter().filter(|v| v.kind == k).count();
            LayerSummary {
                index: l.index,
                height: l.height,
                polygons: l.polygons.len(),
                holes: l.polygons.iter().map(|p| p.holes.len()).sum(),
                convex: kind(VertexKind::Convex),
                concave: kind(VertexKind::Concave),
                pillar: kind(VertexKind::Pillar),
                wall: kind(VertexKind::Wall),
                graph_vertices: graph.vertices.iter().filter(|v| v.slot == slot).count(),
            }
        })
        .collect();
    let slot_of = |id: u32| graph.vertices[id as usize].slot;
    Summary {
        points,
        ground_z_mm: (config.ground_z * 1000.0).round() as i64,
        layers,
        graph_vertices: graph.vertices.len(),
        sample_vertices: graph
            .vertices
            .iter()
            .filter(|v| v.kind == VertexKind::Sample)
            .count(),
        vertical_connections: graph.vertical.len(),
        edges: graph.edges.len(),
        inter_layer_edges: graph
            .edges
            .iter()
            .filter(|(a, b)| slot_of(*a) != slot_of(*b))
            .count(),
        visibility_checks: graph.visibility_checks,
    }
}

/// Obstacle points (above the ground clearance) in the window and in the slab of each layer.
fn points_per_layer(points: &[Point3<f64>], config: &Config, stack: &LayerStack) -> Vec<usize> {
    let floor = config.ground_z + config.ground_clearance;
    let (lo, side) = (stack.window_origin, stack.window_size);
    let in_window = |p: &&Point3<f64>| {
        p.z >= floor && p.x >= lo.x && p.y >= lo.y && p.x < lo.x + side && p.y < lo.y + side
    };
    let inside: Vec<&Point3<f64>> = points.iter().filter(in_window).collect();
    stack
        .layers
        .iter()
        .map(|l| {
            inside
                .iter()
                .filter(|p| p.z >= l.band[0] && p.z <= l.band[1])
                .count()
        })
        .collect()
}

#[test]
fn a_real_outdoor_scan_gives_plausible_layers_and_a_graph() {
    let Some(points) = scan_a() else { return };
    let config = scan_config(&points);
    let robot = Point3::origin();
    let stack = build_layers(&points, &robot, &config);
    let graph = build_local_graph(&stack, &config, 0);

    // Every layer that has obstacle points in its slab outlines them, and only those layers.
    let counts = points_per_layer(&points, &config, &stack);
    for (layer, &n) in stack.layers.iter().zip(&counts) {
        assert_eq!(
            layer.polygons.is_empty(),
            n == 0,
            "layer {} at {} m: {n} points, {} polygons",
            layer.index,
            layer.height,
            layer.polygons.len()
        );
    }
    let with_polygons = stack
        .layers
        .iter()
        .filter(|l| !l.polygons.is_empty())
        .count();
    assert!(with_polygons >= 5, "{with_polygons} layers with polygons");
    assert!(stack.layers.len() >= 6, "{} layers", stack.layers.len());

    // Trees, walls and terrain: hundreds of corners, far fewer than the points, each seeing
    // a handful of others, joined vertically where obstacles span layers.
    let s = summary(points.len(), &config, &stack, &graph);
    assert!(
        (100..=5_000).contains(&s.graph_vertices),
        "{} graph vertices",
        s.graph_vertices
    );
    assert!(
        s.edges >= s.graph_vertices && s.edges <= 100 * s.graph_vertices,
        "{} edges over {} vertices",
        s.edges,
        s.graph_vertices
    );
    assert!(
        s.vertical_connections > 0 && s.inter_layer_edges > 0,
        "{s:?}"
    );
    assert_eq!(s.sample_vertices, config.sample_vertices);
    for v in &graph.vertices {
        let layer = &stack.layers[v.slot];
        assert_eq!(v.position.z, layer.height);
        let (lo, side) = (stack.window_origin, stack.window_size);
        assert!(v.position.x > lo.x && v.position.x < lo.x + side, "{v:?}");
        assert!(v.position.y > lo.y && v.position.y < lo.y + side, "{v:?}");
    }

    // The same scan again gives the same map and graph.
    let again = build_layers(&points, &robot, &config);
    assert_eq!(again, stack);
    assert_eq!(build_local_graph(&again, &config, 0), graph);

    insta::assert_yaml_snapshot!("scan_a_summary", s);
}
