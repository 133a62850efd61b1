//! Rerun recordings of runs: on a `frame` timeline and the bag's time, the input cloud (with
//! the bag), the layers' polygons by height, the graph by vertex type, both paths, the robot's
//! track and the goal; or two runs at once, coloured by who has what, with the first divergent
//! frame marked in the log.

use super::draw::{kind_colour, layer_colour, Rgba, ONLY_A, ONLY_B, SHARED};
use super::ExportError;
use crate::bag::Bag;
use crate::replay::{FrameOptions, Frames, RunFile, RunFrame};
use crate::snapshot::compare::Comparison;
use crate::snapshot::graph::{delta, EventCursor, Graph};
use crate::snapshot::summary::FrameLine;
use rerun::{Color, LineStrips3D, Points3D, RecordingStream, TextLog};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

#[derive(Debug, Clone)]
pub struct RerunOptions {
    /// A second run to compare with.
    pub vs: Option<PathBuf>,
    /// The bag the run replayed, for its clouds.
    pub bag: Option<PathBuf>,
    /// Log every this many frames (and always the first divergent one and the last).
    pub every: u64,
    /// At most this many points of each cloud, taken at an even stride.
    pub cloud_points: usize,
    pub tolerance_mm: f64,
}

/// What went into a recording.
#[derive(Debug, Clone, PartialEq)]
pub struct Recorded {
    pub frames: usize,
    pub entities: BTreeSet<String>,
    pub first_divergent_frame: Option<u64>,
}

type P3 = [f32; 3];
/// Polygon segments (height, a, b) by the stamp of their frame.
type PolygonsByStamp = BTreeMap<u64, Vec<(f64, P3, P3)>>;

fn colour(c: Rgba) -> Color {
    Color::from_unmultiplied_rgba(c[0], c[1], c[2], c[3])
}

fn mm3(p: &[i64; 3]) -> P3 {
    p.map(|v| v as f32 / 1000.0)
}

fn f3(p: &[f64; 3]) -> P3 {
    p.map(|v| v as f32)
}

struct Log {
    rec: RecordingStream,
    entities: BTreeSet<String>,
}

impl Log {
    fn points(
        &mut self,
        path: &str,
        points: Vec<P3>,
        c: Rgba,
        radius: f32,
    ) -> Result<(), ExportError> {
        let n = points.len();
        let archetype = Points3D::new(points)
            .with_colors(std::iter::repeat_n(colour(c), n))
            .with_radii(std::iter::repeat_n(radius, n));
        self.entities.insert(path.to_string());
        self.rec.log(path, &archetype).map_err(rerun_error)
    }

    fn strips(
        &mut self,
        path: &str,
        strips: Vec<Vec<P3>>,
        colours: Vec<Rgba>,
        radius: f32,
    ) -> Result<(), ExportError> {
        let n = strips.len();
        let archetype = LineStrips3D::new(strips)
            .with_colors(colours.into_iter().map(colour))
            .with_radii(std::iter::repeat_n(radius, n));
        self.entities.insert(path.to_string());
        self.rec.log(path, &archetype).map_err(rerun_error)
    }

    fn path(
        &mut self,
        path: &str,
        points: &[[f64; 3]],
        c: Rgba,
        radius: f32,
    ) -> Result<(), ExportError> {
        let strips = if points.len() >= 2 {
            vec![points.iter().map(f3).collect()]
        } else {
            Vec::new()
        };
        let colours = vec![c; strips.len()];
        self.strips(path, strips, colours, radius)
    }
}

fn rerun_error(e: impl std::fmt::Display) -> ExportError {
    ExportError::Input(format!("rerun: {e}"))
}

/// Every vertex kind, so a kind that has no vertex at a frame is logged empty (cleared).
const KINDS: [&str; 5] = ["convex", "concave", "pillar", "wall", "sample"];

fn edge_strips(
    graph: &Graph,
    edges: impl Iterator<Item = (u64, u64)>,
    vertical: bool,
) -> Vec<Vec<P3>> {
    edges
        .filter_map(|(a, b)| {
            let (va, vb) = (graph.vertices.get(&a)?, graph.vertices.get(&b)?);
            ((va.layer != vb.layer) == vertical).then(|| vec![mm3(&va.mm), mm3(&vb.mm)])
        })
        .collect()
}

/// The layers' polygons at each of `stamps`, from a run's outputs.mcap: (height, a, b).
fn polygons(dir: &Path, stamps: &BTreeSet<u64>) -> Result<PolygonsByStamp, ExportError> {
    let found = super::outputs::polygons_at(dir, stamps)?;
    Ok(found
        .into_iter()
        .map(|(stamp, segments)| {
            let segments = segments
                .into_iter()
                .map(|(a, b)| (a[2], a.map(|v| v as f32), b.map(|v| v as f32)))
                .collect();
            (stamp, segments)
        })
        .collect())
}

fn log_polygons(
    log: &mut Log,
    segments: &[(f64, P3, P3)],
    spacing: f64,
) -> Result<(), ExportError> {
    let layer = |z: f64| (z / spacing).round() as i32;
    let mut layers: Vec<i32> = segments.iter().map(|s| layer(s.0)).collect();
    layers.sort_unstable();
    layers.dedup();
    let strips = segments.iter().map(|s| vec![s.1, s.2]).collect();
    let colours = segments
        .iter()
        .map(|s| layer_colour(layer(s.0), &layers))
        .collect();
    log.strips("world/polygons", strips, colours, 0.02)
}

fn log_single(log: &mut Log, graph: &Graph) -> Result<(), ExportError> {
    for kind in KINDS {
        let points = graph
            .vertices
            .values()
            .filter(|v| v.kind == kind)
            .map(|v| mm3(&v.mm))
            .collect();
        log.points(
            &format!("world/graph/vertices/{kind}"),
            points,
            kind_colour(kind),
            0.08,
        )?;
    }
    for (name, vertical, c) in [
        ("visibility", false, [110, 160, 225, 120]),
        ("vertical", true, [170, 120, 210, 90]),
    ] {
        let strips = edge_strips(graph, graph.edges.iter().copied(), vertical);
        let colours = vec![c; strips.len()];
        log.strips(&format!("world/graph/edges/{name}"), strips, colours, 0.01)?;
    }
    Ok(())
}

/// A's and B's graphs as `only_a` (red), `only_b` (green) and `shared` (grey) entities.
fn log_compared(log: &mut Log, a: &Graph, b: &Graph, tolerance_mm: f64) -> Result<(), ExportError> {
    let d = delta(a, b, tolerance_mm);
    let (in_a, in_b) = (d.only_in_a(), d.only_in_b());
    let positions = |g: &Graph, keep: &dyn Fn(&u64) -> bool| -> Vec<P3> {
        g.vertices
            .iter()
            .filter(|(id, _)| keep(id))
            .map(|(_, v)| mm3(&v.mm))
            .collect()
    };
    let only_a = positions(a, &|id| in_a.contains(id));
    let only_b = positions(b, &|id| in_b.contains(id));
    let shared = positions(a, &|id| !in_a.contains(id));
    log.points("world/diff/vertices/only_a", only_a, ONLY_A, 0.12)?;
    log.points("world/diff/vertices/only_b", only_b, ONLY_B, 0.12)?;
    log.points("world/diff/vertices/shared", shared, SHARED, 0.06)?;
    let edges_removed: BTreeSet<(u64, u64)> = d.edges_removed.iter().copied().collect();
    let strips = |g: &Graph, edges: Vec<(u64, u64)>| {
        let mut s = edge_strips(g, edges.iter().copied(), false);
        s.extend(edge_strips(g, edges.into_iter(), true));
        s
    };
    let shared_edges: Vec<(u64, u64)> = a
        .edges
        .iter()
        .filter(|e| !edges_removed.contains(e))
        .copied()
        .collect();
    for (name, graph, edges, c, radius) in [
        ("only_a", a, d.edges_removed.clone(), ONLY_A, 0.02),
        ("only_b", b, d.edges_added.clone(), ONLY_B, 0.02),
        ("shared", a, shared_edges, [150, 150, 150, 80], 0.008),
    ] {
        let s = strips(graph, edges);
        let colours = vec![c; s.len()];
        log.strips(&format!("world/diff/edges/{name}"), s, colours, radius)?;
    }
    Ok(())
}

/// Takes every `stride`th point so a cloud has at most `max` points.
fn thin(points: &[nalgebra::Point3<f64>], max: usize) -> Vec<P3> {
    let stride = points.len().div_ceil(max.max(1)).max(1);
    points
        .iter()
        .step_by(stride)
        .map(|p| [p.x as f32, p.y as f32, p.z as f32])
        .collect()
}

fn frames_to_log(run: &RunFile, every: u64, also: Option<u64>) -> BTreeSet<u64> {
    let mut frames: BTreeSet<u64> = run
        .frames
        .iter()
        .enumerate()
        .filter(|(k, _)| *k as u64 % every.max(1) == 0)
        .map(|(_, f)| f.index)
        .collect();
    frames.extend(run.frames.last().map(|f| f.index));
    frames.extend(also.filter(|f| run.frames.iter().any(|r| r.index == *f)));
    frames
}

fn events_of(dir: &Path, run: &RunFile) -> Result<EventCursor, ExportError> {
    if let Some(frame) = run.resumed_from {
        return Err(ExportError::Input(format!(
            "{}: resumed after frame {frame}; its events do not hold the graph from the start",
            dir.join("run.json").display()
        )));
    }
    Ok(EventCursor::open(&dir.join("events.jsonl"))?)
}

/// Writes the recording of the run in `dir` to `out` (through a temporary file).
pub fn export(dir: &Path, options: &RerunOptions, out: &Path) -> Result<Recorded, ExportError> {
    let run = RunFile::read(dir)?;
    let other = match &options.vs {
        Some(b) => Some((b.clone(), RunFile::read(b)?)),
        None => None,
    };
    let first_divergent_frame = other.as_ref().and_then(|(_, b)| {
        let lines = |r: &RunFile| r.frames.iter().map(FrameLine::of).collect::<Vec<_>>();
        Comparison::of_frames(&lines(&run), &lines(b)).first_divergent_frame
    });
    let logged = frames_to_log(&run, options.every, first_divergent_frame);
    let stamps: BTreeSet<u64> = run
        .frames
        .iter()
        .filter(|f| logged.contains(&f.index))
        .map(|f| f.stamp_ns)
        .collect();
    let polygons = polygons(dir, &stamps)?;
    let mut events = events_of(dir, &run)?;
    let mut other_events = match &other {
        Some((b_dir, b)) => Some((events_of(b_dir, b)?, b)),
        None => None,
    };
    let bag = options.bag.as_ref().map(Bag::open).transpose()?;
    let mut clouds = match &bag {
        Some(bag) => {
            let frame_options = FrameOptions {
                cloud_topic: run.cloud_topic.clone(),
                odom_topic: run.odom_topic.clone(),
                goal_topic: run.goal_topic.clone(),
                ..FrameOptions::default()
            };
            Some(Frames::new(bag, frame_options)?)
        }
        None => None,
    };

    let tmp = crate::replay::files::temporary_name(out);
    let rec = rerun::RecordingStreamBuilder::new("airfar")
        .save(&tmp)
        .map_err(rerun_error)?;
    let mut log = Log {
        rec,
        entities: BTreeSet::new(),
    };
    log.rec
        .log_static("world", &rerun::ViewCoordinates::RIGHT_HAND_Z_UP())
        .map_err(rerun_error)?;
    let mut track: Vec<P3> = Vec::new();
    let mut count = 0;
    for record in &run.frames {
        track.push(f3(&record.robot));
        if !logged.contains(&record.index) {
            continue;
        }
        count += 1;
        log.rec.set_time_sequence("frame", record.index as i64);
        log.rec
            .set_timestamp_nanos_since_epoch("bag_time", record.stamp_ns as i64);
        let graph = events.after(record.index)?.clone();
        log_frame(
            &mut log,
            record,
            &track,
            &polygons,
            run.config.layer_spacing,
        )?;
        match other_events.as_mut() {
            None => {
                log_single(&mut log, &graph)?;
                log.path("world/path/refined", &record.path, [20, 20, 20, 255], 0.06)?;
                log.path(
                    "world/path/initial",
                    &record.path_initial,
                    [120, 120, 120, 255],
                    0.03,
                )?;
            }
            Some((cursor, b)) => {
                let b_graph = cursor.after(record.index)?;
                log_compared(&mut log, &graph, b_graph, options.tolerance_mm)?;
                if let Some(rb) = b.frames.iter().find(|f| f.index == record.index) {
                    log.path("world/path/b", &rb.path, ONLY_B, 0.05)?;
                }
                log.path("world/path/a", &record.path, ONLY_A, 0.05)?;
                if first_divergent_frame == Some(record.index) {
                    let text = format!(
                        "first divergent frame {}: A has {} vertices and {} edges, B {} and {}",
                        record.index,
                        graph.vertices.len(),
                        graph.edges.len(),
                        b_graph.vertices.len(),
                        b_graph.edges.len()
                    );
                    log.entities.insert("log".into());
                    log.rec
                        .log(
                            "log",
                            &TextLog::new(text).with_level(rerun::TextLogLevel::WARN),
                        )
                        .map_err(rerun_error)?;
                }
            }
        }
        if let Some(frames) = clouds.as_mut() {
            for frame in frames.by_ref() {
                let frame = frame?;
                if frame.index < record.index {
                    continue;
                }
                if frame.index == record.index {
                    let points = thin(&frame.cloud, options.cloud_points);
                    log.points("world/cloud", points, [120, 120, 120, 160], 0.03)?;
                }
                break;
            }
        }
    }
    log.rec.flush_blocking().map_err(rerun_error)?;
    let entities = std::mem::take(&mut log.entities);
    drop(log);
    std::fs::rename(&tmp, out).map_err(ExportError::io(out))?;
    Ok(Recorded {
        frames: count,
        entities,
        first_divergent_frame,
    })
}

/// What every frame shows, one run or two: polygons, robot, track and goal.
fn log_frame(
    log: &mut Log,
    record: &RunFrame,
    track: &[P3],
    polygons: &PolygonsByStamp,
    spacing: f64,
) -> Result<(), ExportError> {
    let empty = Vec::new();
    log_polygons(
        log,
        polygons.get(&record.stamp_ns).unwrap_or(&empty),
        spacing,
    )?;
    log.points(
        "world/robot",
        vec![f3(&record.robot)],
        [31, 119, 180, 255],
        0.3,
    )?;
    let strips = if track.len() >= 2 {
        vec![track.to_vec()]
    } else {
        Vec::new()
    };
    let colours = vec![[31, 119, 180, 200]; strips.len()];
    log.strips("world/track", strips, colours, 0.04)?;
    let goal: Vec<P3> = record.goal.iter().map(f3).collect();
    log.points("world/goal", goal, [255, 190, 0, 255], 0.4)
}
