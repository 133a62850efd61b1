//! The canonical snapshot of one frame: the global graph and the paths in integer millimetres,
//! vertices by id, edges as (lo, hi), one record a line, so two snapshots diff as text.

use crate::planner::fingerprint::millimetres;
use crate::planner::layers::VertexKind;
use crate::planner::Planner;
use nalgebra::Point3;
use std::fmt::Write as _;

pub const FORMAT: &str = "airfar-snapshot 1";

#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SnapshotVertex {
    pub id: u64,
    pub layer: i32,
    pub mm: [i64; 3],
    pub kind: String,
}

#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Snapshot {
    pub frame: u64,
    pub stamp_ns: u64,
    pub robot_mm: [i64; 3],
    pub vertices: Vec<SnapshotVertex>,
    pub edges: Vec<(u64, u64)>,
    pub path_initial_mm: Vec<[i64; 3]>,
    pub path_mm: Vec<[i64; 3]>,
}

pub fn mm(p: &Point3<f64>) -> [i64; 3] {
    [millimetres(p.x), millimetres(p.y), millimetres(p.z)]
}

/// A vertex kind as snapshots and events spell it (`convex`, `pillar`, ...).
pub fn kind_name(kind: VertexKind) -> String {
    serde_json::to_value(kind)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default()
}

impl Snapshot {
    /// The planner's state after a frame, with that frame's paths.
    pub fn of(
        planner: &Planner,
        frame: u64,
        stamp_ns: u64,
        robot: &Point3<f64>,
        path_initial: &[Point3<f64>],
        path: &[Point3<f64>],
    ) -> Snapshot {
        Snapshot {
            frame,
            stamp_ns,
            robot_mm: mm(robot),
            vertices: planner
                .graph
                .vertices
                .values()
                .map(|v| SnapshotVertex {
                    id: v.id,
                    layer: v.layer,
                    mm: mm(&v.position),
                    kind: kind_name(v.kind),
                })
                .collect(),
            edges: planner.graph.edges.iter().copied().collect(),
            path_initial_mm: path_initial.iter().map(mm).collect(),
            path_mm: path.iter().map(mm).collect(),
        }
    }

    pub fn to_text(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "{FORMAT}");
        let _ = writeln!(s, "frame {} stamp_ns {}", self.frame, self.stamp_ns);
        let [x, y, z] = self.robot_mm;
        let _ = writeln!(s, "robot {x} {y} {z}");
        for v in &self.vertices {
            let [x, y, z] = v.mm;
            let _ = writeln!(s, "v {} {} {x} {y} {z} {}", v.id, v.layer, v.kind);
        }
        for (a, b) in &self.edges {
            let _ = writeln!(s, "e {a} {b}");
        }
        for (tag, path) in [("pi", &self.path_initial_mm), ("p", &self.path_mm)] {
            for [x, y, z] in path {
                let _ = writeln!(s, "{tag} {x} {y} {z}");
            }
        }
        s
    }

    /// Parses `to_text`'s output; the error names the line and what it expected.
    pub fn parse(text: &str) -> Result<Snapshot, String> {
        let mut lines = text.lines().enumerate();
        match lines.next() {
            Some((_, l)) if l.trim() == FORMAT => {}
            _ => return Err(format!("line 1: expected `{FORMAT}`")),
        }
        let mut s = Snapshot::default();
        for (i, line) in lines {
            let bad = |what: &str| format!("line {}: expected {what}, got `{line}`", i + 1);
            let f: Vec<&str> = line.split_whitespace().collect();
            let int = |k: usize| f.get(k).and_then(|v| v.parse::<i64>().ok());
            let uint = |k: usize| f.get(k).and_then(|v| v.parse::<u64>().ok());
            let point = |from: usize| Some([int(from)?, int(from + 1)?, int(from + 2)?]);
            match f.first().copied() {
                Some("frame") => {
                    s.frame = uint(1).ok_or_else(|| bad("frame N stamp_ns T"))?;
                    s.stamp_ns = uint(3).ok_or_else(|| bad("frame N stamp_ns T"))?;
                }
                Some("robot") => s.robot_mm = point(1).ok_or_else(|| bad("robot x y z"))?,
                Some("v") => {
                    let v = (|| {
                        Some(SnapshotVertex {
                            id: uint(1)?,
                            layer: i32::try_from(int(2)?).ok()?,
                            mm: point(3)?,
                            kind: f.get(6)?.to_string(),
                        })
                    })();
                    s.vertices
                        .push(v.ok_or_else(|| bad("v id layer x y z kind"))?);
                }
                Some("e") => {
                    let e = uint(1).zip(uint(2));
                    s.edges.push(e.ok_or_else(|| bad("e lo hi"))?);
                }
                Some("pi") => s
                    .path_initial_mm
                    .push(point(1).ok_or_else(|| bad("pi x y z"))?),
                Some("p") => s.path_mm.push(point(1).ok_or_else(|| bad("p x y z"))?),
                None => {}
                Some(_) => return Err(bad("a snapshot record")),
            }
        }
        Ok(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_round_trips_and_errors_name_the_line() {
        let s = Snapshot {
            frame: 3,
            stamp_ns: 99,
            robot_mm: [1, -2, 1500],
            vertices: vec![SnapshotVertex {
                id: 7,
                layer: 2,
                mm: [100, 200, 1500],
                kind: "convex".into(),
            }],
            edges: vec![(7, 9)],
            path_initial_mm: vec![[0, 0, 0], [1, 1, 1]],
            path_mm: vec![[0, 0, 0]],
        };
        assert_eq!(Snapshot::parse(&s.to_text()).unwrap(), s);
        let err = Snapshot::parse(&s.to_text().replace("e 7 9", "e 7 x")).unwrap_err();
        assert!(err.starts_with("line 5: expected e lo hi"), "{err}");
    }
}
