//! One frame of a run, or of two runs at once, as things to draw in the map plane: polygon
//! segments per layer, graph vertices and edges, paths, the robot's track and the goal, each
//! marked as shared, A's only or B's only.

use super::ExportError;
use crate::planner::fingerprint::millimetres;
use crate::replay::RunFile;
use crate::snapshot::diff::graph_at;
use crate::snapshot::graph::{delta, Graph};
use std::collections::BTreeSet;
use std::path::Path;

/// Which of the two runs has a thing; a single run's scene is all `Shared`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Side {
    Shared,
    OnlyA,
    OnlyB,
}

pub type Xy = [f64; 2];

#[derive(Debug, Clone, PartialEq)]
pub struct PolygonSegment {
    pub layer: i32,
    pub a: Xy,
    pub b: Xy,
    pub side: Side,
}

#[derive(Debug, Clone, PartialEq)]
pub struct SceneVertex {
    pub id: u64,
    pub layer: i32,
    pub xy: Xy,
    pub kind: String,
    pub side: Side,
}

#[derive(Debug, Clone, PartialEq)]
pub struct SceneEdge {
    pub a: Xy,
    pub b: Xy,
    /// Between two layers.
    pub vertical: bool,
    pub side: Side,
}

#[derive(Debug, Clone, PartialEq)]
pub struct ScenePath {
    pub points: Vec<Xy>,
    /// The vertex-domain path before refinement.
    pub initial: bool,
    pub side: Side,
}

#[derive(Debug, Clone, PartialEq, Default)]
pub struct Scene {
    pub title: String,
    pub frame: u64,
    /// Two runs: colours say who has what.
    pub compared: bool,
    pub layers: Vec<i32>,
    pub polygons: Vec<PolygonSegment>,
    pub vertices: Vec<SceneVertex>,
    pub edges: Vec<SceneEdge>,
    pub paths: Vec<ScenePath>,
    pub robot: Option<Xy>,
    /// The robot's positions up to this frame.
    pub track: Vec<Xy>,
    pub goal: Option<Xy>,
}

/// Which layers to draw.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LayerChoice {
    All,
    Only(i32),
}

impl LayerChoice {
    fn keeps(self, layer: i32) -> bool {
        match self {
            LayerChoice::All => true,
            LayerChoice::Only(l) => l == layer,
        }
    }
}

/// What one run shows at one frame.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FrameView {
    pub graph: Graph,
    /// (layer, a, b) segments of the layers' polygons.
    pub polygons: Vec<(i32, Xy, Xy)>,
    pub path: Vec<Xy>,
    pub path_initial: Vec<Xy>,
    pub robot: Option<Xy>,
    pub track: Vec<Xy>,
    pub goal: Option<Xy>,
}

impl FrameView {
    /// A frame as a golden keeps it: graph, robot and paths, no polygons.
    pub fn of_snapshot(snapshot: &crate::replay::canonical::Snapshot) -> FrameView {
        FrameView {
            graph: Graph::of_snapshot(snapshot),
            path: snapshot.path_mm.iter().map(mm_xy).collect(),
            path_initial: snapshot.path_initial_mm.iter().map(mm_xy).collect(),
            robot: Some(mm_xy(&snapshot.robot_mm)),
            ..FrameView::default()
        }
    }
}

fn xy(p: &[f64; 3]) -> Xy {
    [p[0], p[1]]
}

fn mm_xy(p: &[i64; 3]) -> Xy {
    [p[0] as f64 / 1000.0, p[1] as f64 / 1000.0]
}

/// The layers' polygon segments at `stamp_ns`, from the run's outputs.mcap; a layer's index
/// is its height over the layer spacing.
fn polygons_at(dir: &Path, stamp_ns: u64, spacing: f64) -> Result<Vec<(i32, Xy, Xy)>, ExportError> {
    let mut found = super::outputs::polygons_at(dir, &BTreeSet::from([stamp_ns]))?;
    Ok(found
        .remove(&stamp_ns)
        .unwrap_or_default()
        .into_iter()
        .map(|(a, b)| ((a[2] / spacing).round() as i32, [a[0], a[1]], [b[0], b[1]]))
        .collect())
}

fn load(dir: &Path, run: &RunFile, frame: u64) -> Result<FrameView, ExportError> {
    let Some(record) = run.frames.iter().find(|f| f.index == frame) else {
        let (first, last) = (
            run.frames.first().map_or(0, |f| f.index),
            run.frames.last().map_or(0, |f| f.index),
        );
        return Err(ExportError::Input(format!(
            "{}: no frame {frame} in this run (it has frames {first} to {last})",
            dir.join("run.json").display()
        )));
    };
    let graph = graph_at(dir, run, frame)?.ok_or_else(|| {
        ExportError::Input(format!(
            "{}: no graph for frame {frame} (a resumed run has one only at its snapshots)",
            dir.display()
        ))
    })?;
    Ok(FrameView {
        graph,
        polygons: polygons_at(dir, record.stamp_ns, run.config.layer_spacing)?,
        path: record.path.iter().map(xy).collect(),
        path_initial: record.path_initial.iter().map(xy).collect(),
        robot: Some(xy(&record.robot)),
        track: run
            .frames
            .iter()
            .take_while(|f| f.index <= frame)
            .map(|f| xy(&f.robot))
            .collect(),
        goal: record.goal.as_ref().map(xy),
    })
}

/// A single run's two paths.
fn paths(view: &FrameView, side: Side) -> Vec<ScenePath> {
    vec![
        ScenePath {
            points: view.path_initial.clone(),
            initial: true,
            side,
        },
        ScenePath {
            points: view.path.clone(),
            initial: false,
            side,
        },
    ]
}

fn vertices_of(graph: &Graph, ids: impl Fn(u64) -> Side) -> Vec<SceneVertex> {
    graph
        .vertices
        .iter()
        .map(|(id, v)| SceneVertex {
            id: *id,
            layer: v.layer,
            xy: mm_xy(&v.mm),
            kind: v.kind.clone(),
            side: ids(*id),
        })
        .collect()
}

fn edges_of(graph: &Graph, edges: impl Iterator<Item = ((u64, u64), Side)>) -> Vec<SceneEdge> {
    edges
        .filter_map(|((a, b), side)| {
            let (va, vb) = (graph.vertices.get(&a)?, graph.vertices.get(&b)?);
            Some(SceneEdge {
                a: mm_xy(&va.mm),
                b: mm_xy(&vb.mm),
                vertical: va.layer != vb.layer,
                side,
            })
        })
        .collect()
}

impl Scene {
    /// Frame `frame` of the run in `dir`.
    pub fn of_run(dir: &Path, frame: u64, layers: LayerChoice) -> Result<Scene, ExportError> {
        let run = RunFile::read(dir)?;
        let view = load(dir, &run, frame)?;
        let g = &view.graph;
        let edges = g.edges.iter().map(|e| (*e, Side::Shared));
        let mut scene = Scene {
            title: format!("{} - frame {frame}", dir.display()),
            frame,
            compared: false,
            polygons: view
                .polygons
                .iter()
                .map(|&(layer, a, b)| PolygonSegment {
                    layer,
                    a,
                    b,
                    side: Side::Shared,
                })
                .collect(),
            vertices: vertices_of(g, |_| Side::Shared),
            edges: edges_of(g, edges),
            paths: paths(&view, Side::Shared),
            robot: view.robot,
            track: view.track.clone(),
            goal: view.goal,
            layers: Vec::new(),
        };
        scene.keep_layers(layers);
        Ok(scene)
    }

    /// Frame `frame` of runs A and B at once: what only A has in red, only B in green, both
    /// in grey. Vertices are matched as `airfar diff` matches them (same layer, kind and
    /// place within `tolerance_mm`, whatever the id).
    pub fn of_runs(
        dir_a: &Path,
        dir_b: &Path,
        frame: u64,
        layers: LayerChoice,
        tolerance_mm: f64,
    ) -> Result<Scene, ExportError> {
        let (run_a, run_b) = (RunFile::read(dir_a)?, RunFile::read(dir_b)?);
        let (a, b) = (load(dir_a, &run_a, frame)?, load(dir_b, &run_b, frame)?);
        let title = format!(
            "A {} vs B {} - frame {frame}",
            dir_a.display(),
            dir_b.display()
        );
        Ok(Scene::compare(title, frame, &a, &b, layers, tolerance_mm))
    }

    /// Two views of one frame in one scene, coloured by who has what.
    pub fn compare(
        title: String,
        frame: u64,
        a: &FrameView,
        b: &FrameView,
        layers: LayerChoice,
        tolerance_mm: f64,
    ) -> Scene {
        let d = delta(&a.graph, &b.graph, tolerance_mm);
        let (only_a, only_b) = (d.only_in_a(), d.only_in_b());
        let edges_removed: BTreeSet<(u64, u64)> = d.edges_removed.iter().copied().collect();
        let edges_added: BTreeSet<(u64, u64)> = d.edges_added.iter().copied().collect();
        // A moved vertex is A's old place and B's new one.
        let mut vertices = vertices_of(&a.graph, |id| {
            if only_a.contains(&id) {
                Side::OnlyA
            } else {
                Side::Shared
            }
        });
        vertices.extend(
            vertices_of(&b.graph, |id| {
                if only_b.contains(&id) {
                    Side::OnlyB
                } else {
                    Side::Shared
                }
            })
            .into_iter()
            .filter(|v| v.side == Side::OnlyB),
        );
        let mut edges = edges_of(
            &a.graph,
            a.graph.edges.iter().map(|e| {
                let side = if edges_removed.contains(e) {
                    Side::OnlyA
                } else {
                    Side::Shared
                };
                (*e, side)
            }),
        );
        edges.extend(edges_of(
            &b.graph,
            b.graph
                .edges
                .iter()
                .filter(|e| edges_added.contains(e))
                .map(|e| (*e, Side::OnlyB)),
        ));
        let polygons = compare_segments(&a.polygons, &b.polygons);
        let same_path = |x: &[Xy], y: &[Xy]| {
            let mm = |p: &Xy| (millimetres(p[0]), millimetres(p[1]));
            x.iter().map(mm).eq(y.iter().map(mm))
        };
        let mut paths = Vec::new();
        for (initial, pa, pb) in [
            (true, &a.path_initial, &b.path_initial),
            (false, &a.path, &b.path),
        ] {
            if same_path(pa, pb) {
                paths.push(ScenePath {
                    points: pa.clone(),
                    initial,
                    side: Side::Shared,
                });
            } else {
                paths.push(ScenePath {
                    points: pa.clone(),
                    initial,
                    side: Side::OnlyA,
                });
                paths.push(ScenePath {
                    points: pb.clone(),
                    initial,
                    side: Side::OnlyB,
                });
            }
        }
        let mut scene = Scene {
            title,
            frame,
            compared: true,
            polygons,
            vertices,
            edges,
            paths,
            robot: b.robot.or(a.robot),
            track: b.track.clone(),
            goal: b.goal.or(a.goal),
            layers: Vec::new(),
        };
        scene.keep_layers(layers);
        scene
    }

    /// Drops what is not on the chosen layers (an edge stays when one of its ends is) and
    /// lists the layers that are left.
    fn keep_layers(&mut self, choice: LayerChoice) {
        self.polygons.retain(|s| choice.keeps(s.layer));
        self.vertices.retain(|v| choice.keeps(v.layer));
        if let LayerChoice::Only(_) = choice {
            let kept: BTreeSet<[i64; 2]> = self
                .vertices
                .iter()
                .map(|v| [millimetres(v.xy[0]), millimetres(v.xy[1])])
                .collect();
            let key = |p: &Xy| [millimetres(p[0]), millimetres(p[1])];
            self.edges
                .retain(|e| kept.contains(&key(&e.a)) || kept.contains(&key(&e.b)));
        }
        let mut layers: BTreeSet<i32> = self.polygons.iter().map(|s| s.layer).collect();
        layers.extend(self.vertices.iter().map(|v| v.layer));
        self.layers = layers.into_iter().collect();
    }
}

/// Segments of A and B matched by their endpoints in millimetres.
fn compare_segments(a: &[(i32, Xy, Xy)], b: &[(i32, Xy, Xy)]) -> Vec<PolygonSegment> {
    let key = |&(layer, p, q): &(i32, Xy, Xy)| {
        let m = |v: Xy| (millimetres(v[0]), millimetres(v[1]));
        let (p, q) = (m(p), m(q));
        (layer, p.min(q), p.max(q))
    };
    let in_a: BTreeSet<_> = a.iter().map(key).collect();
    let in_b: BTreeSet<_> = b.iter().map(key).collect();
    let segment = |&(layer, a, b): &(i32, Xy, Xy), side| PolygonSegment { layer, a, b, side };
    let mut out: Vec<PolygonSegment> = a
        .iter()
        .map(|s| {
            let side = if in_b.contains(&key(s)) {
                Side::Shared
            } else {
                Side::OnlyA
            };
            segment(s, side)
        })
        .collect();
    out.extend(
        b.iter()
            .filter(|s| !in_a.contains(&key(s)))
            .map(|s| segment(s, Side::OnlyB)),
    );
    out
}
