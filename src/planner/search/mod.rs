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
use dijkstra::{shortest_path, BaseGraph, SearchGraph};
use nalgebra::Point3;
use serde::{Deserialize, Serialize};

/// How a search ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    Found,
    /// The goal lies below the ground (`Config::ground_z`), where no flight goes: the layers
    /// stop above it, so nothing there could block a path to it.
    GoalBelowGround,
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

/// The global graph ready to search, with each vertex's visibility endpoint (None where its
/// layer is outside the frame's stack): built once per map and shared by its queries.
pub struct SearchBase {
    graph: BaseGraph,
    endpoints: Vec<Option<LocalVertex>>,
}

impl SearchBase {
    pub fn new(graph: &GlobalGraph, stack: &LayerStack) -> SearchBase {
        // Vertex ids in increasing order: node i is the i-th id.
        let mut next_node = 0;
        let nodes = graph.by_id(usize::MAX, |_| {
            next_node += 1;
            next_node - 1
        });
        let node_of = |id: u64| nodes.get(id as usize).copied().filter(|&n| n != usize::MAX);
        let points = graph.vertices.values().map(|v| v.position).collect();
        let endpoints = graph
            .vertices
            .values()
            .map(|v| {
                stack.slot(v.layer).map(|slot| LocalVertex {
                    id: v.id as u32,
                    slot,
                    layer: v.layer,
                    position: v.position,
                    kind: v.kind,
                    surface_dirs: v.surface_dirs,
                    contour_vertex: None,
                })
            })
            .collect();
        let edges: Vec<(usize, usize)> = graph
            .edges
            .iter()
            .filter_map(|&(a, b)| Some((node_of(a)?, node_of(b)?)))
            .collect();
        SearchBase {
            graph: BaseGraph::new(points, &edges),
            endpoints,
        }
    }
}

/// One query's search graph over the base, with robot and goal and the visibility endpoints
/// of the nodes the query added.
pub(crate) struct Joined<'b> {
    pub graph: SearchGraph<'b>,
    base_endpoints: &'b [Option<LocalVertex>],
    extra_endpoints: Vec<Option<LocalVertex>>,
    pub robot: usize,
    pub goal: usize,
    pub checks: u64,
}

impl Joined<'_> {
    fn endpoint(&self, i: usize) -> Option<&LocalVertex> {
        match i.checked_sub(self.base_endpoints.len()) {
            Some(k) => self.extra_endpoints[k].as_ref(),
            None => self.base_endpoints[i].as_ref(),
        }
    }

    /// Adds a free point as a node.
    pub fn add_free_node(&mut self, stack: &LayerStack, p: Point3<f64>) -> usize {
        self.extra_endpoints.push(free_endpoint(stack, p));
        self.graph.add_node(p)
    }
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
    let vis = Visibility::new(stack, config);
    plan_on(
        &SearchBase::new(graph, stack),
        stack,
        &vis,
        robot,
        goal,
        config,
    )
}

/// `plan` on a search base and visibility index built once by the caller, for many queries on
/// one map.
pub fn plan_on(
    base: &SearchBase,
    stack: &LayerStack,
    vis: &Visibility<'_>,
    robot: Point3<f64>,
    goal: Point3<f64>,
    config: &Config,
) -> SearchResult {
    if goal.z < config.ground_z {
        return SearchResult::failed(Outcome::GoalBelowGround);
    }
    let blocked = |p: Point3<f64>| {
        slot_at(stack, p.z).is_some_and(|slot| vis.blocked_at(slot, P2::new(p.x, p.y)))
    };
    if blocked(goal) {
        return SearchResult::failed(Outcome::GoalInObstacle);
    }
    if blocked(robot) {
        return SearchResult::failed(Outcome::StartInObstacle);
    }
    let mut joined = join(base, stack, vis, robot, goal, config);
    let Some((nodes, len, expanded)) = shortest_path(&joined.graph, joined.robot, joined.goal)
    else {
        let outcome = if base.graph.is_empty() {
            Outcome::NoGraph
        } else {
            Outcome::Disconnected
        };
        let mut r = SearchResult::failed(outcome);
        r.visibility_checks = joined.checks;
        return r;
    };
    let initial: Vec<Point3<f64>> = nodes.iter().map(|&i| joined.graph.point(i)).collect();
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

/// The query's graph: the base, then robot and goal connected to each other and to their
/// nearest visible vertices.
fn join<'b>(
    base: &'b SearchBase,
    stack: &LayerStack,
    vis: &Visibility<'_>,
    robot: Point3<f64>,
    goal: Point3<f64>,
    config: &Config,
) -> Joined<'b> {
    let mut joined = Joined {
        graph: SearchGraph::new(&base.graph),
        base_endpoints: &base.endpoints,
        extra_endpoints: Vec::new(),
        robot: 0,
        goal: 0,
        checks: 0,
    };
    joined.robot = joined.add_free_node(stack, robot);
    joined.goal = joined.add_free_node(stack, goal);
    let (robot_node, goal_node) = (joined.robot, joined.goal);
    connect_if_visible(&mut joined, vis, robot_node, goal_node);
    for node in [robot_node, goal_node] {
        let here = joined.graph.point(node);
        let mut nearest: Vec<(f64, usize)> = (0..base.graph.len())
            .filter(|&i| base.endpoints[i].is_some())
            .map(|i| ((base.graph.point(i) - here).norm(), i))
            .collect();
        // (distance, node) is a total order: the same candidates whatever the selection does.
        let by_distance =
            |a: &(f64, usize), b: &(f64, usize)| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1));
        if nearest.len() > config.join_candidates {
            nearest.select_nth_unstable_by(config.join_candidates, by_distance);
            nearest.truncate(config.join_candidates);
        }
        nearest.sort_by(by_distance);
        for (_, i) in nearest {
            connect_if_visible(&mut joined, vis, node, i);
        }
    }
    joined
}

/// Adds the edge a–b when the two see each other; an end outside the stack sees nothing.
pub(crate) fn connect_if_visible(
    joined: &mut Joined<'_>,
    vis: &Visibility<'_>,
    a: usize,
    b: usize,
) -> bool {
    let (Some(ea), Some(eb)) = (joined.endpoint(a), joined.endpoint(b)) else {
        return false;
    };
    let seen = vis.visible(ea, eb);
    joined.checks += 1;
    if seen {
        joined.graph.connect(a, b);
    }
    seen
}
