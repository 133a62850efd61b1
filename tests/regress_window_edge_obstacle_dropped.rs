//! Regression: an obstacle cut by the window's left edge used to get no polygon (its border
//! was taken for a hole and dropped), so sight lines ran through it. Every edge of the
//! window must keep what lies on it.

mod common;

use airfar::planner::geom::P2;
use airfar::planner::{build_layers, build_local_graph, Config};
use common::clouds::box_surface;
use nalgebra::Point3;

#[test]
fn obstacles_cut_by_each_window_edge_keep_their_polygons_and_block_sight() {
    let config = Config {
        sample_vertices: 0,
        ..Config::default()
    };
    let robot = Point3::new(0.0, 0.0, 1.5);
    let half = config.window_size / 2.0;
    // A 6 m long, 0.3 m thin wall reaching 2 m out of the window on each side in turn.
    let blocks = [
        ([-half - 2.0, -0.15], [-half + 4.0, 0.15]),
        ([half - 4.0, -0.15], [half + 2.0, 0.15]),
        ([-0.15, -half - 2.0], [0.15, -half + 4.0]),
        ([-0.15, half - 4.0], [0.15, half + 2.0]),
    ];
    for (lo, hi) in blocks {
        let cloud = box_surface([lo[0], lo[1], 0.0], [hi[0], hi[1], 3.0], 0.1);
        let stack = build_layers(&cloud, &robot, &config);
        let layer = stack
            .layers
            .iter()
            .find(|l| l.index == 2)
            .expect("the flying layer");
        let inside = P2::new(
            (lo[0].max(-half) + hi[0].min(half)) / 2.0,
            (lo[1].max(-half) + hi[1].min(half)) / 2.0,
        );
        assert!(
            layer.polygons.iter().any(|p| p.contains(inside)),
            "block {lo:?}–{hi:?}: no polygon holds {inside}"
        );
        // No edge of the graph may pass over the block's visible part.
        let graph = build_local_graph(&stack, &config, 0);
        for &(a, b) in &graph.edges {
            let (va, vb) = (&graph.vertices[a as usize], &graph.vertices[b as usize]);
            for k in 1..100 {
                let t = k as f64 / 100.0;
                let p = va.position + (vb.position - va.position) * t;
                let inner = p.x > lo[0].max(-half)
                    && p.x < hi[0].min(half)
                    && p.y > lo[1].max(-half)
                    && p.y < hi[1].min(half);
                assert!(
                    !inner || p.z > 3.5,
                    "edge {a}–{b} runs through the block at {p}"
                );
            }
        }
    }
}
