//! A uniform grid over one layer's polygon edges, so a segment is tested only against the
//! edges of the cells it passes through instead of every edge of the layer.

use crate::planner::geom::{segments_touch, P2};
use crate::planner::layers::Layer;

pub struct EdgeIndex {
    origin: P2,
    cell: f64,
    cols: usize,
    rows: usize,
    /// Edge endpoints and the polygon each edge belongs to.
    edges: Vec<(P2, P2, usize)>,
    /// Per cell, the edges whose bounding box overlaps it.
    cells: Vec<Vec<u32>>,
}

impl EdgeIndex {
    /// Indexes every ring edge of `layer` over the square at `origin` of side `size`.
    pub fn new(layer: &Layer, origin: P2, size: f64, cell: f64) -> EdgeIndex {
        let cols = ((size / cell).ceil() as usize).max(1);
        let rows = cols;
        let mut index = EdgeIndex {
            origin,
            cell,
            cols,
            rows,
            edges: Vec::new(),
            cells: vec![Vec::new(); cols * rows],
        };
        for (pi, poly) in layer.polygons.iter().enumerate() {
            for ring in poly.rings() {
                for i in 0..ring.len() {
                    let (a, b) = (ring[i], ring[(i + 1) % ring.len()]);
                    index.insert(a, b, pi);
                }
            }
        }
        index
    }

    fn insert(&mut self, a: P2, b: P2, polygon: usize) {
        let id = self.edges.len() as u32;
        self.edges.push((a, b, polygon));
        let (c0, r0) = self.cell_of(P2::new(a.x.min(b.x), a.y.min(b.y)));
        let (c1, r1) = self.cell_of(P2::new(a.x.max(b.x), a.y.max(b.y)));
        for r in r0..=r1 {
            for c in c0..=c1 {
                self.cells[r * self.cols + c].push(id);
            }
        }
    }

    /// The cell of `p`, clamped into the grid.
    fn cell_of(&self, p: P2) -> (usize, usize) {
        let clamp = |v: f64, n: usize| (v.floor().max(0.0) as usize).min(n - 1);
        (
            clamp((p.x - self.origin.x) / self.cell, self.cols),
            clamp((p.y - self.origin.y) / self.cell, self.rows),
        )
    }

    /// Whether the segment a–b touches any edge, except edges of `skip_polygon`. Only the part
    /// of the segment over the indexed square is walked: there are no edges elsewhere.
    pub fn blocked(&self, a: P2, b: P2, skip_polygon: Option<usize>) -> bool {
        let side = self.cell * self.cols as f64;
        let Some((a, b)) = clip_to_square(a, b, self.origin, side) else {
            return false;
        };
        let mut hit = false;
        self.walk_cells(a, b, |cell| {
            hit = self.cells[cell].iter().any(|&e| {
                let (p, q, poly) = self.edges[e as usize];
                Some(poly) != skip_polygon && segments_touch(a, b, p, q)
            });
            hit
        });
        hit
    }

    /// Visits the cells the segment passes through in order (Amanatides–Woo), until `visit`
    /// returns true.
    fn walk_cells(&self, a: P2, b: P2, mut visit: impl FnMut(usize) -> bool) {
        let (mut c, mut r) = self.cell_of(a);
        let (c_end, r_end) = self.cell_of(b);
        let d = b - a;
        let step_c: i64 = if d.x > 0.0 { 1 } else { -1 };
        let step_r: i64 = if d.y > 0.0 { 1 } else { -1 };
        let next_boundary = |pos: f64, origin: f64, idx: usize, step: i64| {
            let edge = if step > 0 { idx + 1 } else { idx };
            origin + edge as f64 * self.cell - pos
        };
        let mut t_max_c = if d.x != 0.0 {
            next_boundary(a.x, self.origin.x, c, step_c) / d.x
        } else {
            f64::INFINITY
        };
        let mut t_max_r = if d.y != 0.0 {
            next_boundary(a.y, self.origin.y, r, step_r) / d.y
        } else {
            f64::INFINITY
        };
        let t_delta_c = if d.x != 0.0 {
            self.cell / d.x.abs()
        } else {
            f64::INFINITY
        };
        let t_delta_r = if d.y != 0.0 {
            self.cell / d.y.abs()
        } else {
            f64::INFINITY
        };
        // A segment crosses at most cols + rows cells; the bound also guards float drift.
        for _ in 0..=(self.cols + self.rows + 2) {
            if visit(r * self.cols + c) || (c == c_end && r == r_end) {
                return;
            }
            if t_max_c < t_max_r {
                let next = c as i64 + step_c;
                if next < 0 || next >= self.cols as i64 {
                    return;
                }
                c = next as usize;
                t_max_c += t_delta_c;
            } else {
                let next = r as i64 + step_r;
                if next < 0 || next >= self.rows as i64 {
                    return;
                }
                r = next as usize;
                t_max_r += t_delta_r;
            }
        }
    }
}

/// The part of segment a–b inside the square at `origin` of side `side` (Liang–Barsky).
fn clip_to_square(a: P2, b: P2, origin: P2, side: f64) -> Option<(P2, P2)> {
    let d = b - a;
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    let bounds = [
        (-d.x, a.x - origin.x),
        (d.x, origin.x + side - a.x),
        (-d.y, a.y - origin.y),
        (d.y, origin.y + side - a.y),
    ];
    for (p, q) in bounds {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    (t0 <= t1).then(|| (a + d * t0, a + d * t1))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::layers::Polygon;

    fn square_layer(min: (f64, f64), max: (f64, f64)) -> Layer {
        Layer {
            index: 0,
            height: 0.0,
            band: [-0.5, 0.5],
            polygons: vec![Polygon {
                outer: vec![
                    P2::new(min.0, min.1),
                    P2::new(max.0, min.1),
                    P2::new(max.0, max.1),
                    P2::new(min.0, max.1),
                ],
                holes: vec![],
                is_pillar: false,
            }],
            vertices: vec![],
        }
    }

    #[test]
    fn index_agrees_with_testing_every_edge() {
        let layer = square_layer((10.0, 10.0), (12.0, 11.0));
        let index = EdgeIndex::new(&layer, P2::new(0.0, 0.0), 30.0, 1.5);
        let ring = &layer.polygons[0].outer;
        let brute = |a: P2, b: P2| (0..4).any(|i| segments_touch(a, b, ring[i], ring[(i + 1) % 4]));
        let mut k = 0u64;
        for i in 0..40 {
            for j in 0..40 {
                // A fixed scatter of segments across the window.
                k = k
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let a = P2::new(i as f64 * 0.7 + 1.0, (k >> 40) as f64 % 29.0);
                let b = P2::new(j as f64 * 0.6 + 3.0, (k >> 20) as f64 % 27.0);
                assert_eq!(index.blocked(a, b, None), brute(a, b), "{a} → {b}");
            }
        }
        assert!(!index.blocked(P2::new(9.0, 9.0), P2::new(13.0, 12.0), Some(0)));
        // Segments reaching far outside the indexed square are clipped, not clamped.
        assert!(index.blocked(P2::new(-50.0, 10.5), P2::new(80.0, 10.5), None));
        assert!(!index.blocked(P2::new(-50.0, 12.5), P2::new(80.0, 12.5), None));
        assert!(!index.blocked(P2::new(-50.0, -5.0), P2::new(-40.0, 40.0), None));
    }
}
