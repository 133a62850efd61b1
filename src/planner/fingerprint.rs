//! Fingerprints of the planner's state: a 64-bit FNV-1a hash of the canonical encoding of the
//! global graph and the path (integer millimetres, sorted ids), chained frame to frame.

use super::vgraph::global::GlobalGraph;
use nalgebra::Point3;

struct Fnv(u64);

impl Fnv {
    fn new(seed: u64) -> Fnv {
        let mut h = Fnv(0xcbf2_9ce4_8422_2325);
        h.u64(seed);
        h
    }

    fn u64(&mut self, v: u64) {
        for b in v.to_le_bytes() {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }

    fn i64(&mut self, v: i64) {
        self.u64(v as u64);
    }

    fn point(&mut self, p: &Point3<f64>) {
        for c in [p.x, p.y, p.z] {
            self.i64(millimetres(c));
        }
    }
}

/// A coordinate as integer millimetres, the unit snapshots compare in.
pub fn millimetres(metres: f64) -> i64 {
    (metres * 1000.0).round() as i64
}

/// The next link of the chain: `previous` folded with this frame's graph and path.
pub fn chain(previous: u64, graph: &GlobalGraph, path: &[Point3<f64>]) -> u64 {
    let mut h = Fnv::new(previous);
    h.u64(graph.vertices.len() as u64);
    for v in graph.vertices.values() {
        h.u64(v.id);
        h.i64(i64::from(v.layer));
        h.point(&v.position);
        h.u64(v.kind as u64);
    }
    h.u64(graph.edges.len() as u64);
    for &(a, b) in &graph.edges {
        h.u64(a);
        h.u64(b);
    }
    h.u64(path.len() as u64);
    for p in path {
        h.point(p);
    }
    h.0
}
