//! Fingerprints of the planner's state: a 64-bit hash of the canonical encoding of the global
//! graph and the path (integer millimetres, sorted ids), chained frame to frame.

use super::vgraph::global::GlobalGraph;
use nalgebra::Point3;

/// A word-at-a-time multiply–fold hash: one multiply per 64-bit word, where byte-wise FNV-1a
/// took eight, and a graph of 30 000 edges is hashed every frame.
struct Hash(u64);

impl Hash {
    fn new(seed: u64) -> Hash {
        let mut h = Hash(0xcbf2_9ce4_8422_2325);
        h.u64(seed);
        h
    }

    fn u64(&mut self, v: u64) {
        // The fold brings the product's well-mixed high bits down, so a change in any input bit
        // reaches every bit of the state by the next word.
        self.0 = (self.0 ^ v).wrapping_mul(0x9e37_79b9_7f4a_7c15);
        self.0 ^= self.0 >> 29;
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
    let mut h = Hash::new(previous);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::geom::V2;
    use crate::planner::layers::VertexKind;
    use crate::planner::vgraph::global::{GlobalVertex, Observation};

    fn graph() -> GlobalGraph {
        let mut g = GlobalGraph::new();
        for id in 1..=3u64 {
            let position = Point3::new(id as f64, 2.0 * id as f64, 1.5);
            g.vertices.insert(
                id,
                GlobalVertex {
                    id,
                    layer: 2,
                    position,
                    kind: VertexKind::Convex,
                    surface_dirs: [V2::x(), V2::y()],
                    observations: vec![Observation {
                        position,
                        surface_dirs: [V2::x(), V2::y()],
                    }],
                    misses: 0,
                    created_frame: 0,
                },
            );
        }
        g.edges.insert((1, 2));
        g.edges.insert((2, 3));
        g
    }

    #[test]
    fn any_millimetre_any_edge_and_the_chain_change_the_fingerprint() {
        let path = [Point3::new(0.0, 0.0, 1.5), Point3::new(3.0, 6.0, 1.5)];
        let base = chain(0, &graph(), &path);
        assert_eq!(
            base,
            chain(0, &graph(), &path),
            "the same state, the same print"
        );
        assert_ne!(base, chain(1, &graph(), &path), "the previous link counts");
        let mut moved = graph();
        moved.vertices.get_mut(&2).unwrap().position.y += 0.001;
        assert_ne!(base, chain(0, &moved, &path));
        let mut rewired = graph();
        rewired.edges.remove(&(2, 3));
        rewired.edges.insert((1, 3));
        assert_ne!(base, chain(0, &rewired, &path));
        assert_ne!(base, chain(0, &graph(), &path[..1]));
        // Below a millimetre nothing changes: snapshots compare in millimetres too.
        let mut nudged = graph();
        nudged.vertices.get_mut(&2).unwrap().position.y += 0.0001;
        assert_eq!(base, chain(0, &nudged, &path));
    }
}
