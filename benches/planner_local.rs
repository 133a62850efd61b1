//! Local planning speed on one thread: the layered map and the local visibility graph of one
//! simulated garage frame (VLP-16, ~28 600 points) at 0.15 m in the 60 m window, whole and by
//! step, and on two threads. The target is p50 ≤ 15 ms on one thread for layers and
//! graph together.

use airfar::planner::layers::{build_layers_on, contours, raster};
use airfar::planner::vgraph::build_local_graph_with;
use airfar::planner::vgraph::visibility::Visibility;
use airfar::planner::{build_layers, build_local_graph, Config};
use airfar::sim::lidar::LidarConfig;
use airfar::sim::noise::{stream, Purpose};
use airfar::sim::scenes::{generate, DEFAULT_SEED};
use airfar::sim::{Raycaster, Sensor};
use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::{Isometry3, Point3};
use std::hint::black_box;

/// Where the cross aisle meets a main aisle on the garage's ground level, at flying height:
/// pillars, parked cars, beams and the ceiling all in view.
const ROBOT: [f64; 3] = [70.0, 65.0, 1.5];

/// One LiDAR turn in the garage from `ROBOT`, in the map frame.
fn garage_frame() -> Vec<Point3<f64>> {
    let world = generate("garage", DEFAULT_SEED).expect("the garage scene exists");
    let caster = Raycaster::new(&world).expect("the garage has triangles");
    let sensor = Sensor::new(&LidarConfig::default());
    let pose = Isometry3::translation(ROBOT[0], ROBOT[1], ROBOT[2]);
    let mut noise = stream(DEFAULT_SEED, Purpose::SensorNoise, 0);
    sensor
        .scan(&caster, &pose, &mut noise)
        .into_iter()
        .map(|[x, y, z, _]| Point3::new(f64::from(x), f64::from(y), f64::from(z)))
        .collect()
}

fn planner_local(c: &mut Criterion) {
    let cloud = garage_frame();
    let robot = Point3::from(ROBOT);
    let config = Config::default();
    let stack = build_layers(&cloud, &robot, &config);
    let graph = build_local_graph(&stack, &config, 0);
    let polygons: usize = stack.layers.iter().map(|l| l.polygons.len()).sum();
    let contour_vertices: usize = stack.layers.iter().map(|l| l.vertices.len()).sum();
    eprintln!(
        "garage frame: {} points, {} layers, {polygons} polygons, {contour_vertices} contour \
         vertices; graph: {} vertices, {} vertical connections, {} edges, {} visibility checks",
        cloud.len(),
        stack.layers.len(),
        graph.vertices.len(),
        graph.vertical.len(),
        graph.edges.len(),
        graph.visibility_checks,
    );

    let mut kinds = std::collections::BTreeMap::new();
    for v in &graph.vertices {
        *kinds.entry(format!("{:?}", v.kind)).or_insert(0usize) += 1;
    }
    let same_layer = graph
        .edges
        .iter()
        .filter(|(a, b)| graph.vertices[*a as usize].slot == graph.vertices[*b as usize].slot)
        .count();
    eprintln!(
        "graph vertices by kind: {kinds:?}; same-layer edges {same_layer}, inter-layer {}",
        graph.edges.len() - same_layer
    );

    let mut group = c.benchmark_group("planner_local");
    group.bench_function("layers_and_graph", |b| {
        b.iter(|| {
            let stack = build_layers(black_box(&cloud), &robot, &config);
            build_local_graph(&stack, &config, 0)
        })
    });
    // The same on both of this machine's cores: what `airfar replay` does by default.
    group.bench_function("layers_and_graph_2_threads", |b| {
        b.iter(|| {
            let stack = build_layers_on(black_box(&cloud), &robot, &config, 2);
            let vis = Visibility::new(&stack, &config);
            build_local_graph_with(&stack, &vis, &config, 0, 2)
        })
    });
    group.bench_function("build_layers", |b| {
        b.iter(|| build_layers(black_box(&cloud), &robot, &config))
    });
    group.bench_function("build_local_graph", |b| {
        b.iter(|| build_local_graph(black_box(&stack), &config, 0))
    });

    // The steps of build_layers, each over every layer; what they leave out of its time is
    // the vertex typing.
    let window = raster::Window::around(&robot, &config);
    let layers = raster::layer_indices(robot.z, &config);
    let grids = raster::rasterize(&cloud, &window, &layers, &config);
    let inflated: Vec<raster::Grid> = grids
        .iter()
        .map(|g| raster::inflate(g, config.robot_radius, config.resolution))
        .collect();
    group.bench_function("step_rasterize", |b| {
        b.iter(|| raster::rasterize(black_box(&cloud), &window, &layers, &config))
    });
    group.bench_function("step_inflate", |b| {
        b.iter(|| {
            black_box(&grids)
                .iter()
                .map(|g| raster::inflate(g, config.robot_radius, config.resolution))
                .collect::<Vec<_>>()
        })
    });
    group.bench_function("step_contours", |b| {
        b.iter(|| {
            black_box(&inflated)
                .iter()
                .map(|g| {
                    contours::outlines(g, &window, config.simplify_epsilon, config.min_polygon_area)
                })
                .collect::<Vec<_>>()
        })
    });
    // The part of build_local_graph that indexes every layer's polygon edges.
    group.bench_function("step_edge_index", |b| {
        b.iter(|| Visibility::new(black_box(&stack), &config).blocked_at(0, robot.xy()))
    });
    group.finish();
}

criterion_group!(benches, planner_local);
criterion_main!(benches);
