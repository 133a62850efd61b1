//! Path search on the global graph (paper §V): robot and goal join as temporary nodes, a
//! shortest path in the vertex domain, then the iterative divide-and-conquer refinement.

pub mod dijkstra;
pub mod refine;

use crate::planner::config::Config;
use crate::planner::geom::{P2, V2};
use crate::planner::layers::{LayerStack, VertexKind};
use crate::planner::vgraph::global::GlobalGraph;
use crate::planner::vgraph::visibility::Visibility;
use crate::planner::vgraph::LocalVertex;
use dijkstra::{shortest_path, SearchGraph};
use nalgebra::Point3;
use serde::{Deserialize, Serialize};

/// How a search ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    Found,
    /// The goal lies inside a known obstacle.
    GoalInObstacle,
    /// The robot lies inside a known obstacle.
    StartInObstacle,
    /// No graph to search, and the goal is not in sight.
    NoGraph,
    /// The graph holds no path from the robot to the goal.
    Disconnected,
}

/// A search's result: the vertex-domain path and the refined one, with the work they took.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SearchResult {
    pub outcome: Outcome,
    pub initial: Vec<Point3<f64>>,
    pub refined: Vec<Point3<f64>>,
    pub initial_len: f64,
    pub refined_len: f64,
    /// Nodes expanded over every search run.
    pub expansions: u64,
    pub visibility_checks: u64,
    /// Candidate waypoints the refinement inserted.
    pub inserted: usize,
}

impl SearchResult {
    fn failed(outcome: Outcome) -> SearchResult {
        SearchResult {
            outcome,
            initial: Vec::new(),
            refined: Vec::new(),
            initial_len: 0.0,
            refined_len: 0.0,
            expansions: 0,
            visibility_checks: 0,
            inserted: 0,
        }
    }
}

pub fn path_length(path: &[Point3<f64>]) -> f64 {
    path.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
}

/// The layer slot a free point at height `z` belongs to: the nearest layer, clamped.
pub fn slot_at(stack: &LayerStack, z: f64) -> Option<usize> {
    let first = stack.layers.first()?.index;
    let k = (z / stack.layer_spacing).round() as i64 - i64::from(first);
    Some(k.clamp(0, stack.layers.len() as i64 - 1) as usize)
}

/// A free point as a visibility endpoint: no corner, so no free cone and no push-off.
pub(crate) fn free_endpoint(stack: &LayerStack, p: Point3<f64>) -> Option<LocalVertex> {
    let slot = slot_at(stack, p.z)?;
    Some(LocalVertex {
        id: u32::MAX,
        slot,
        layer: stack.layers[slot].index,
        position: p,
        kind: VertexKind::Sample,
        surface_dirs: [V2::zeros(); 2],
        contour_vertex: None,
    })
}

/// The search graph of the global vertices and edges plus robot and goal, with the nodes'
/// visibility endpoints (None where the layer is outside the frame's stack).
pub(crate) struct Joined {
    pub graph: SearchGraph,
    pub endpoints: Vec<Option<LocalVertex>>,
    pub robot: usize,
    pub goal: usize,
    pub checks: u64,
}

/// Plans from `robot` to `goal` on `graph`, with the frame's layers as the known obstacles:
/// space they do not cover is unknown and does not block, so the robot explores towards a goal
/// beyond the map.
pub fn plan(
    graph: &GlobalGraph,
    stack: &LayerStack,
    robot: Point3<f64>,
    goal: Point3<f64>,
    config: &Config,
) -> SearchResult {
    plan_with(
        graph,
        stack,
        &Visibility::new(stack, config),
        robot,
        goal,
        config,
    )
}

/// `plan` with the stack's visibility index built once by the caller, for many queries on
/// one map.
pub fn plan_with(
    graph: &GlobalGraph,
    stack: &LayerStack,
    vis: &Visibility<'_>,
    robot: Point3<f64>,
    goal: Point3<f64>,
    config: &Config,
) -> SearchResult {
    let blocked = |p: Point3<f64>| {
        slot_at(stack, p.z).is_some_and(|slot| vis.blocked_at(slot, P2::new(p.x, p.y)))
    };
    if blocked(goal) {
        return SearchResult::failed(Outcome::GoalInObstacle);
    }
    if blocked(robot) {
        return SearchResult::failed(Outcome::StartInObstacle);
    }
    let mut joined = join(graph, stack, vis, robot, goal, config);
    let Some((nodes, len, expanded)) = shortest_path(&joined.graph, joined.robot, joined.goal)
    else {
        let outcome = if graph.vertices.is_empty() {
            Outcome::NoGraph
        } else {
            Outcome::Disconnected
        };
        let mut r = SearchResult::failed(outcome);
        r.visibility_checks = joined.checks;
        return r;
    };
    let initial: Vec<Point3<f64>> = nodes.iter().map(|&i| joined.graph.points[i]).collect();
    let mut result = SearchResult {
        outcome: Outcome::Found,
        refined: initial.clone(),
        initial,
        initial_len: len,
        refined_len: len,
        expansions: expanded,
        visibility_checks: 0,
        inserted: 0,
    };
    refine::refine(&mut joined, nodes, stack, vis, config, &mut result);
    result.visibility_checks += joined.checks;
    result
}

/// Builds the search graph: every global vertex and edge, then robot and goal connected to
/// each other and to their nearest visible vertices.
fn join(
    graph: &GlobalGraph,
    stack: &LayerStack,
    vis: &Visibility<'_>,
    robot: Point3<f64>,
    goal: Point3<f64>,
    config: &Config,
) -> Joined {
    let mut search = SearchGraph::default();
    let mut endpoints = Vec::with_capacity(graph.vertices.len() + 2);
    let mut index_of = std::collections::BTreeMap::new();
    for v in graph.vertices.values() {
        index_of.insert(v.id, search.add_node(v.position));
        endpoints.push(stack.slot(v.layer).map(|slot| LocalVertex {
            id: v.id as u32,
            slot,
            layer: v.layer,
            position: v.position,
            kind: v.kind,
            surface_dirs: v.surface_dirs,
            contour_vertex: None,
        }));
    }
    for &(a, b) in &graph.edges {
        if let (Some(&i), Some(&j)) = (index_of.get(&a), index_of.get(&b)) {
            search.connect(i, j);
        }
    }
    let robot_node = search.add_node(robot);
    endpoints.push(free_endpoint(stack, robot));
    let goal_node = search.add_node(goal);
    endpoints.push(free_endpoint(stack, goal));
    let mut joined = Joined {
        graph: search,
        endpoints,
        robot: robot_node,
        goal: goal_node,
        checks: 0,
    };
    connect_if_visible(&mut joined, vis, robot_node, goal_node);
    for node in [robot_node, goal_node] {
        let here = joined.graph.points[node];
        let mut nearest: Vec<(f64, usize)> = (0..robot_node)
            .filter(|&i| joined.endpoints[i].is_some())
            .map(|i| ((joined.graph.points[i] - here).norm(), i))
            .collect();
        nearest.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        for (_, i) in nearest.into_iter().take(config.join_candidates) {
            connect_if_visible(&mut joined, vis, node, i);
        }
    }
    joined
}

/// Adds the edge a–b when the two see each other; an end outside the stack sees nothing.
pub(crate) fn connect_if_visible(
    joined: &mut Joined,
    vis: &Visibility<'_>,
    a: usize,
    b: usize,
) -> bool {
    let (Some(ea), Some(eb)) = (&joined.endpoints[a], &joined.endpoints[b]) else {
        return false;
    };
    joined.checks += 1;
    let seen = vis.visible(ea, eb);
    if seen {
        joined.graph.connect(a, b);
    }
    seen
}
