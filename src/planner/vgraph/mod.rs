//! The local 3-D visibility graph of one frame (paper §IV-B, Alg. 1): graph vertices from the
//! layered map, vertical contour connections, visibility edges and seeded sample vertices.

mod cells;
pub mod depth;
pub mod edge_index;
pub mod global;
pub mod join;
pub mod shadows;
mod sweep;
mod twins;
pub mod vertical;
pub mod visibility;
pub mod wedge;

use crate::planner::config::Config;
use crate::planner::geom::{P2, V2};
use crate::planner::layers::{LayerStack, VertexKind};
use nalgebra::Point3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use shadows::Shadows;
use visibility::Visibility;

/// A vertex of the local graph.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LocalVertex {
    /// Index in `LocalGraph::vertices`.
    pub id: u32,
    /// Slot of its layer in the frame's `LayerStack`.
    pub slot: usize,
    /// Global layer index.
    pub layer: i32,
    pub position: Point3<f64>,
    pub kind: VertexKind,
    pub surface_dirs: [V2; 2],
    /// The contour vertex it came from (index into its layer's `vertices`), None for samples.
    pub contour_vertex: Option<usize>,
}

impl LocalVertex {
    pub fn xy(&self) -> P2 {
        P2::new(self.position.x, self.position.y)
    }
}

/// One frame's graph: vertices, vertical contour connections and visibility edges, each edge
/// `(lo, hi)` and the lists sorted.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct LocalGraph {
    pub vertices: Vec<LocalVertex>,
    pub vertical: Vec<(u32, u32)>,
    pub edges: Vec<(u32, u32)>,
    /// Visibility tests made: the work this frame's graph cost.
    pub visibility_checks: u64,
}

/// Builds the local graph of a frame; `frame_index` seeds the sample vertices with the config.
pub fn build_local_graph(stack: &LayerStack, config: &Config, frame_index: u64) -> LocalGraph {
    build_local_graph_with(
        stack,
        &Visibility::new(stack, config),
        config,
        frame_index,
        1,
    )
}

/// `build_local_graph` with the frame's visibility index built by the caller, who needs it
/// again for the merge, and the tests shared out over `threads` threads: any count gives the
/// same graph.
pub fn build_local_graph_with(
    stack: &LayerStack,
    vis: &Visibility<'_>,
    config: &Config,
    frame_index: u64,
    threads: usize,
) -> LocalGraph {
    build(
        stack,
        vis,
        config,
        frame_index,
        threads,
        Between::ShadowsHide,
    )
}

/// Whether the same-layer shadows spare inter-layer tests: always, but for the test that
/// checks they spare only pairs that are blocked.
#[derive(Clone, Copy, PartialEq)]
enum Between {
    ShadowsHide,
    #[cfg(test)]
    TestEveryPair,
}

fn build(
    stack: &LayerStack,
    vis: &Visibility<'_>,
    config: &Config,
    frame_index: u64,
    threads: usize,
    between: Between,
) -> LocalGraph {
    let mut vertices = contour_vertices(stack);
    add_samples(&mut vertices, stack, vis, config, frame_index);
    let mut by_slot = vec![Vec::new(); stack.layers.len()];
    for (i, v) in vertices.iter().enumerate() {
        by_slot[v.slot].push(i);
    }
    let vertical = vertical::connect(&vertices, &by_slot, config);
    let mut neighbours = vec![Vec::new(); vertices.len()];
    for &(lo, hi) in &vertical {
        neighbours[lo as usize].push(hi as usize);
        neighbours[hi as usize].push(lo as usize);
    }
    let corners: Vec<_> = vertices.iter().map(|v| vis.corner(v)).collect();
    let (same, mut shadows) = sweep::same_layer(&corners, &by_slot, vis, threads);
    if between != Between::ShadowsHide {
        shadows = by_slot
            .iter()
            .map(|list| Shadows::new(list.len()))
            .collect();
    }
    let seen = farthest_first(&vertices, &same.edges);
    let mut place_in_slot = vec![0; vertices.len()];
    for list in &by_slot {
        for (k, &i) in list.iter().enumerate() {
            place_in_slot[i] = k;
        }
    }
    let twins = twins::Twins::new(&vertices, stack.layers.len(), &seen);
    let inter = sweep::inter_layer(
        &corners,
        &seen,
        &neighbours,
        config.vertical_bfs_budget,
        &sweep::SameLayerFindings {
            shadows: &shadows,
            place_in_slot: &place_in_slot,
            half_spacing: stack.layer_spacing / 2.0,
            twins: &twins,
        },
        vis,
        threads,
    );
    drop(corners);
    let checks = same.checks + inter.checks;
    let edges = sweep::sorted_unique(&[same.edges, inter.edges], vertices.len());
    LocalGraph {
        vertices,
        vertical,
        edges,
        visibility_checks: checks,
    }
}

/// What each vertex sees on its layer, farthest first, ties in vertex order: the walks start
/// there, so a small budget goes to the long inter-layer edges a shortest path takes (at a
/// budget of 16, vertex order made a factory query of the quality bench 1.5 % longer, and
/// farthest first 1 %; at 12, farthest first loses nothing).
fn farthest_first(vertices: &[LocalVertex], edges: &[(u32, u32)]) -> Vec<Vec<usize>> {
    let mut seen: Vec<Vec<usize>> = vec![Vec::new(); vertices.len()];
    for &(a, b) in edges {
        seen[a as usize].push(b as usize);
        seen[b as usize].push(a as usize);
    }
    // Each list sorted by a key worked out once for each entry: a distance's bits order as
    // the distance does, and their complement puts the farthest first.
    let mut keyed = Vec::new();
    for (i, list) in seen.iter_mut().enumerate() {
        let far = |j: usize| (vertices[j].xy() - vertices[i].xy()).norm_squared();
        keyed.clear();
        keyed.extend(list.iter().map(|&j| (!far(j).to_bits(), j)));
        keyed.sort_unstable();
        list.clear();
        list.extend(keyed.iter().map(|&(_, j)| j));
    }
    seen
}

/// The contour vertices a path can bend around, bottom layer first, in ring order.
fn contour_vertices(stack: &LayerStack) -> Vec<LocalVertex> {
    let mut out = Vec::new();
    for (slot, layer) in stack.layers.iter().enumerate() {
        for (ci, v) in layer.vertices.iter().enumerate() {
            if !v.is_graph_vertex() {
                continue;
            }
            out.push(LocalVertex {
                id: out.len() as u32,
                slot,
                layer: layer.index,
                position: Point3::new(v.position.x, v.position.y, layer.height),
                kind: v.kind,
                surface_dirs: v.surface_dirs,
                contour_vertex: Some(ci),
            });
        }
    }
    out
}

/// Free points drawn from a generator seeded by (seed, frame index): the same frame always
/// draws the same samples, whatever ran before it.
fn add_samples(
    vertices: &mut Vec<LocalVertex>,
    stack: &LayerStack,
    vis: &Visibility<'_>,
    config: &Config,
    frame_index: u64,
) {
    if stack.layers.is_empty() || config.sample_vertices == 0 {
        return;
    }
    let seed = config.seed ^ frame_index.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (origin, side) = (stack.window_origin, stack.window_size);
    let mut added = 0;
    for _ in 0..config.sample_attempts {
        if added == config.sample_vertices {
            break;
        }
        let slot = rng.random_range(0..stack.layers.len());
        let p = P2::new(
            origin.x + rng.random::<f64>() * side,
            origin.y + rng.random::<f64>() * side,
        );
        if vis.blocked_at(slot, p) {
            continue;
        }
        let layer = &stack.layers[slot];
        vertices.push(LocalVertex {
            id: vertices.len() as u32,
            slot,
            layer: layer.index,
            position: Point3::new(p.x, p.y, layer.height),
            kind: VertexKind::Sample,
            surface_dirs: [V2::zeros(); 2],
            contour_vertex: None,
        });
        added += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vertex(id: u32, x: f64, y: f64) -> LocalVertex {
        LocalVertex {
            id,
            slot: 0,
            layer: 1,
            position: Point3::new(x, y, 0.75),
            kind: VertexKind::Convex,
            surface_dirs: [V2::x(), V2::y()],
            contour_vertex: None,
        }
    }

    #[test]
    fn shadows_spare_only_inter_layer_pairs_that_are_blocked() {
        let cloud = crate::planner::test_clouds::boxes_in_rows();
        let config = Config::default();
        let stack = crate::planner::build_layers(&cloud, &Point3::new(0.0, 0.0, 1.5), &config);
        let vis = Visibility::new(&stack, &config);
        let spared = build(&stack, &vis, &config, 0, 1, Between::ShadowsHide);
        let tested = build(&stack, &vis, &config, 0, 1, Between::TestEveryPair);
        assert_eq!(spared.edges, tested.edges);
        assert!(
            spared.visibility_checks + 40 < tested.visibility_checks,
            "{} checks with shadows, {} without",
            spared.visibility_checks,
            tested.visibility_checks
        );
    }

    #[test]
    fn walks_start_from_the_farthest_vertex_seen_and_ties_keep_vertex_order() {
        let vertices = [
            vertex(0, 0.0, 0.0),
            vertex(1, 2.0, 0.0),
            vertex(2, 9.0, 0.0),
            vertex(3, 0.0, 2.0),
            vertex(4, 0.0, 5.0),
        ];
        let edges = [(0, 1), (0, 2), (0, 3), (0, 4), (1, 2)];
        let seen = farthest_first(&vertices, &edges);
        assert_eq!(seen[0], vec![2, 4, 1, 3]);
        assert_eq!(seen[1], vec![2, 0]);
        assert_eq!(seen[3], vec![0]);
    }
}
