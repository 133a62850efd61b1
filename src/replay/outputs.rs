//! The planner's outputs recorded as a bag beside the run, on the clouds' stamps: the paths as
//! nav_msgs/msg/Path and the graph and polygons as visualization_msgs/msg/MarkerArray.

use crate::bag::msgs::{
    ColorRgba, Decoded, Header, Marker, MarkerArray, MessageType, Path, Point, PoseStamped, Time,
};
use crate::bag::{BagError, TopicId, Writer};
use crate::planner::layers::LayerStack;
use crate::planner::Planner;
use nalgebra::Point3;

pub struct Outputs {
    writer: Writer,
    path: TopicId,
    path_initial: TopicId,
    graph: TopicId,
    polygons: TopicId,
}

fn color(r: f32, g: f32, b: f32) -> ColorRgba {
    ColorRgba { r, g, b, a: 1.0 }
}

fn point(p: &Point3<f64>) -> Point {
    Point {
        x: p.x,
        y: p.y,
        z: p.z,
    }
}

impl Outputs {
    pub fn create(file: &std::path::Path) -> Result<Outputs, BagError> {
        let mut writer = Writer::create_mcap(file)?;
        Ok(Outputs {
            path: writer.add_topic("/airfar/path", MessageType::Path)?,
            path_initial: writer.add_topic("/airfar/path_initial", MessageType::Path)?,
            graph: writer.add_topic("/airfar/graph", MessageType::MarkerArray)?,
            polygons: writer.add_topic("/airfar/polygons", MessageType::MarkerArray)?,
            writer,
        })
    }

    /// Writes one frame's messages at their stamp.
    pub fn write(&mut self, messages: FrameMessages) -> Result<(), BagError> {
        let stamp_ns = messages.stamp_ns;
        self.writer
            .write(self.path, stamp_ns, &Decoded::Path(messages.path))?;
        self.writer.write(
            self.path_initial,
            stamp_ns,
            &Decoded::Path(messages.path_initial),
        )?;
        self.writer
            .write(self.graph, stamp_ns, &Decoded::MarkerArray(messages.graph))?;
        if let Some(polys) = messages.polygons {
            self.writer
                .write(self.polygons, stamp_ns, &Decoded::MarkerArray(polys))?;
        }
        Ok(())
    }

    pub fn finish(self) -> Result<std::path::PathBuf, BagError> {
        self.writer.finish()
    }
}

/// One frame's output messages, built from the planner's state and written later.
pub struct FrameMessages {
    stamp_ns: u64,
    path: Path,
    path_initial: Path,
    graph: MarkerArray,
    polygons: Option<MarkerArray>,
}

impl FrameMessages {
    /// The planner's state after the frame stamped `stamp_ns`, and its two paths.
    pub fn of(
        stamp_ns: u64,
        planner: &Planner,
        initial: &[Point3<f64>],
        refined: &[Point3<f64>],
    ) -> FrameMessages {
        let header = Header {
            stamp: Time::from_ns(stamp_ns as i64),
            frame_id: "map".into(),
        };
        let path_msg = |path: &[Point3<f64>]| Path {
            header: header.clone(),
            poses: path
                .iter()
                .map(|p| PoseStamped {
                    header: header.clone(),
                    pose: crate::bag::msgs::Pose {
                        position: point(p),
                        ..Default::default()
                    },
                })
                .collect(),
        };
        FrameMessages {
            stamp_ns,
            path: path_msg(refined),
            path_initial: path_msg(initial),
            graph: graph_markers(&header, planner),
            polygons: planner
                .last_stack
                .as_ref()
                .map(|stack| polygon_markers(&header, stack)),
        }
    }
}

fn marker(header: &Header, ns: &str, id: i32, kind: i32, scale: f64, c: ColorRgba) -> Marker {
    Marker {
        header: header.clone(),
        ns: ns.into(),
        id,
        kind,
        scale: crate::bag::msgs::Vector3 {
            x: scale,
            y: scale,
            z: scale,
        },
        color: c,
        pose: crate::bag::msgs::Pose::default(),
        ..Default::default()
    }
}

/// Vertices as spheres and edges as lines, one marker each, replaced every frame.
fn graph_markers(header: &Header, planner: &Planner) -> MarkerArray {
    let g = &planner.graph;
    let mut vertices = marker(
        header,
        "vertices",
        0,
        Marker::SPHERE_LIST,
        0.3,
        color(1.0, 0.6, 0.1),
    );
    vertices.points = g.vertices.values().map(|v| point(&v.position)).collect();
    let mut edges = marker(
        header,
        "edges",
        1,
        Marker::LINE_LIST,
        0.05,
        color(0.2, 0.7, 1.0),
    );
    let at = g.by_id(Point::default(), |v| point(&v.position));
    edges.points = g
        .edges
        .iter()
        .flat_map(|&(a, b)| [a, b].map(|id| at.get(id as usize).cloned().unwrap_or_default()))
        .collect();
    MarkerArray {
        markers: vec![vertices, edges],
    }
}

/// Every polygon ring of the frame's layers as line segments at the layer's height, coloured
/// from blue (low) to red (high).
fn polygon_markers(header: &Header, stack: &LayerStack) -> MarkerArray {
    let n = stack.layers.len().max(2) as f32 - 1.0;
    let markers = stack
        .layers
        .iter()
        .enumerate()
        .map(|(slot, layer)| {
            let t = slot as f32 / n;
            let mut m = marker(
                header,
                "polygons",
                slot as i32,
                Marker::LINE_LIST,
                0.04,
                color(t, 0.2, 1.0 - t),
            );
            for (a, b) in layer.ring_edges() {
                for p in [a, b] {
                    m.points.push(Point {
                        x: p.x,
                        y: p.y,
                        z: layer.height,
                    });
                }
            }
            m
        })
        .collect();
    MarkerArray { markers }
}
