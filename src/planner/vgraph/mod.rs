//! The local 3-D visibility graph of one frame (paper §IV-B, Alg. 1): graph vertices from the
//! layered map, vertical contour connections, visibility edges and seeded sample vertices.

pub mod depth;
pub mod edge_index;
pub mod global;
pub mod shadows;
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
use std::collections::VecDeque;
use visibility::{Sight, Visibility};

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
    build_local_graph_with(stack, &Visibility::new(stack, config), config, frame_index)
}

/// `build_local_graph` with the frame's visibility index built by the caller, who needs it
/// again for the merge.
pub fn build_local_graph_with(
    stack: &LayerStack,
    vis: &Visibility<'_>,
    config: &Config,
    frame_index: u64,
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
    let mut edges = Vec::new();
    let mut checks = 0u64;
    // Same-layer visibility, every pair once, between corners a shortest path could join;
    // nearest first from each vertex, so the edges that block near sight lines hide what lies
    // behind them without a test.
    let mut same_layer: Vec<Vec<usize>> = vec![Vec::new(); vertices.len()];
    let mut shadows = Shadows::new(vertices.len());
    for slot_vertices in &by_slot {
        for (k, &i) in slot_vertices.iter().enumerate() {
            let pi = vertices[i].xy();
            // Nearest first in rings of a metre: close enough to sorted for the shadows,
            // and a stable bucket order keeps it deterministic.
            let mut later: Vec<(u32, usize)> = slot_vertices[k + 1..]
                .iter()
                .map(|&j| ((vertices[j].xy() - pi).norm().min(1e6) as u32, j))
                .collect();
            later.sort_by_key(|&(ring, _)| ring);
            for (_, j) in later {
                let pj = vertices[j].xy();
                if !vis.tangent_at_both_ends(&corners[i], &corners[j])
                    || shadows.hides(i, pi, pj)
                    || shadows.hides(j, pj, pi)
                {
                    continue;
                }
                checks += 1;
                match vis.sight(&corners[i], &corners[j]) {
                    Sight::Visible => {
                        same_layer[i].push(j);
                        same_layer[j].push(i);
                        edges.push(ordered(i, j));
                    }
                    Sight::Crosses { from, to } => {
                        shadows.cast(i, pi, from, to);
                        shadows.cast(j, pj, from, to);
                    }
                    Sight::Hidden => {}
                }
            }
        }
    }
    // The breadth-first search below starts from what each vertex sees, in vertex order.
    for seen in &mut same_layer {
        seen.sort_unstable();
    }
    // Inter-layer: from each vertex, the vertical connections of what it sees, breadth first.
    // `visited[v] == i + 1` marks v as visited from vertex i: no clearing between vertices.
    let mut visited = vec![0usize; vertices.len()];
    for (i, seen) in same_layer.iter().enumerate() {
        let mark = i + 1;
        visited[i] = mark;
        for &s in seen {
            visited[s] = mark;
        }
        let mut queue: VecDeque<usize> = seen.iter().copied().collect();
        let mut budget = config.vertical_bfs_budget;
        while let Some(x) = queue.pop_front() {
            for &y in &neighbours[x] {
                if budget == 0 {
                    break;
                }
                if visited[y] == mark {
                    continue;
                }
                visited[y] = mark;
                budget -= 1;
                if vertices[y].slot != vertices[i].slot {
                    checks += 1;
                    if vis.visible_between(&corners[i], &corners[y]) {
                        edges.push(ordered(i, y));
                    }
                }
                queue.push_back(y);
            }
        }
    }
    drop(corners);
    // An inter-layer pair can be reached from both of its ends.
    edges.sort_unstable();
    edges.dedup();
    LocalGraph {
        vertices,
        vertical,
        edges,
        visibility_checks: checks,
    }
}

fn ordered(i: usize, j: usize) -> (u32, u32) {
    (i.min(j) as u32, i.max(j) as u32)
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
