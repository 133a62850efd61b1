//! The planner as a state machine: `step` takes one frame (cloud, pose, goal) and returns what
//! it decided; the whole state is plain data that serializes and restores exactly.

use super::config::{Config, MapMemory};
use super::fingerprint;
use super::layers::raster::height_reach;
use super::layers::{build_layers_on, LayerStack};
use super::map::ObstacleMap;
use super::search::{self, SearchResult};
use super::vgraph::build_local_graph_with;
use super::vgraph::global::{GlobalGraph, GraphEvent};
use super::vgraph::visibility::{SightIndex, Visibility};
use nalgebra::Point3;
use serde::{Deserialize, Serialize};

/// One frame of input, in the map frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    pub index: u64,
    pub stamp_ns: u64,
    pub cloud: Vec<Point3<f64>>,
    pub robot: Point3<f64>,
    pub goal: Option<Point3<f64>>,
}

/// Counts of a frame's layered map.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LayerSummary {
    pub layers: usize,
    pub polygons: usize,
    pub contour_vertices: usize,
}

/// Counts of a frame's local graph.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LocalSummary {
    pub vertices: usize,
    pub vertical: usize,
    pub edges: usize,
    pub visibility_checks: u64,
}

/// What one step decided.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StepReport {
    pub frame: u64,
    pub layers: LayerSummary,
    pub local: LocalSummary,
    pub events: Vec<GraphEvent>,
    pub search: Option<SearchResult>,
    pub vertices: usize,
    pub edges: usize,
    pub fingerprint: u64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Planner {
    pub config: Config,
    pub map: ObstacleMap,
    pub graph: GlobalGraph,
    pub fingerprint: u64,
    pub frames: u64,
    /// The last frame's layers: the known obstacles for queries between frames.
    #[serde(skip)]
    pub last_stack: Option<LayerStack>,
    /// The visibility index of `last_stack`, reused by the search; built with the config of
    /// the update, so a change to the free-cone margin, the slope limit or the resolution
    /// takes effect from the next update.
    #[serde(skip)]
    last_index: DerivedIndex,
    /// Threads the layers and the local graph are built on; any count gives the same result.
    #[serde(skip, default = "one")]
    pub threads: usize,
}

fn one() -> usize {
    1
}

/// An index worked out from the last stack: it holds nothing the stack does not, so it takes
/// no part in comparing planners.
#[derive(Clone, Default)]
struct DerivedIndex(Option<SightIndex>);

impl PartialEq for DerivedIndex {
    fn eq(&self, _: &DerivedIndex) -> bool {
        true
    }
}

impl std::fmt::Debug for DerivedIndex {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(if self.0.is_some() {
            "SightIndex"
        } else {
            "None"
        })
    }
}

impl Planner {
    pub fn new(config: Config) -> Planner {
        Planner {
            map: ObstacleMap::new(config.resolution),
            config,
            graph: GlobalGraph::new(),
            fingerprint: 0,
            frames: 0,
            last_stack: None,
            last_index: DerivedIndex::default(),
            threads: 1,
        }
    }

    /// One whole step: update the graph with the frame, then search towards its goal.
    pub fn step(&mut self, frame: &Frame) -> StepReport {
        let mut report = self.update(frame);
        self.search(frame, &mut report);
        report
    }

    /// The first half of a step: layers, local graph and merge. The replay loop times the two
    /// halves apart.
    pub fn update(&mut self, frame: &Frame) -> StepReport {
        let config = &self.config;
        let points = match config.map_memory {
            MapMemory::Accumulate => {
                self.map
                    .insert(&frame.cloud, config.ground_z + config.ground_clearance);
                let half = config.window_size / 2.0 + config.resolution;
                let r = frame.robot;
                let [low, high] = height_reach(r.z, config);
                self.map.points_in(
                    [r.x - half, r.y - half, low],
                    [r.x + half, r.y + half, high],
                )
            }
            MapMemory::Frame => frame.cloud.clone(),
        };
        let stack = build_layers_on(&points, &frame.robot, config, self.threads);
        let index = SightIndex::new(&stack, config);
        let vis = Visibility::with_index(&stack, &index);
        let local = build_local_graph_with(&stack, &vis, config, frame.index, self.threads);
        let events = self.graph.merge(&local, &stack, &vis, frame.index, config);
        drop(vis);
        let report = StepReport {
            frame: frame.index,
            layers: LayerSummary {
                layers: stack.layers.len(),
                polygons: stack.layers.iter().map(|l| l.polygons.len()).sum(),
                contour_vertices: stack.layers.iter().map(|l| l.vertices.len()).sum(),
            },
            local: LocalSummary {
                vertices: local.vertices.len(),
                vertical: local.vertical.len(),
                edges: local.edges.len(),
                visibility_checks: local.visibility_checks,
            },
            events,
            search: None,
            vertices: self.graph.vertices.len(),
            edges: self.graph.edges.len(),
            fingerprint: self.fingerprint,
        };
        self.last_stack = Some(stack);
        self.last_index = DerivedIndex(Some(index));
        report
    }

    /// The second half of a step: the search towards the frame's goal, and the fingerprint
    /// that closes the step.
    pub fn search(&mut self, frame: &Frame, report: &mut StepReport) {
        report.search = frame.goal.and_then(|goal| self.plan(frame.robot, goal));
        let path = report.search.as_ref().map_or(&[][..], |s| &s.refined[..]);
        self.fingerprint = fingerprint::chain(self.fingerprint, &self.graph, path);
        self.frames += 1;
        report.fingerprint = self.fingerprint;
    }

    /// Plans on the graph and layers of the last step, without changing any state.
    pub fn plan(&self, robot: Point3<f64>, goal: Point3<f64>) -> Option<SearchResult> {
        let stack = self.last_stack.as_ref()?;
        let vis = match &self.last_index.0 {
            Some(index) => Visibility::with_index(stack, index),
            None => Visibility::new(stack, &self.config),
        };
        let base = search::SearchBase::new(&self.graph, stack);
        Some(search::plan_on(
            &base,
            stack,
            &vis,
            robot,
            goal,
            &self.config,
        ))
    }
}
