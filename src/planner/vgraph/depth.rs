//! Whether a point lies deep inside one of a layer's obstacles, remembered per grid cell
//! wherever no polygon edge comes near the cell: there the answer is the same at every point.

use super::cells::Cells;
use crate::planner::geom::P2;
use crate::planner::layers::Layer;
use std::sync::atomic::{AtomicU8, Ordering};

/// The cell side, m: a map cell, so most of the space beside a contour is a cell it misses.
const CELL: f64 = 0.15;

/// Cells along a side at most: a very wide window gets coarser cells, not unbounded memory.
const MAX_SIDE_CELLS: f64 = 2048.0;

/// How far beyond a cell an edge still marks it, m: well above the 1e-6 m depth tolerance and
/// any rounding, so a cell no edge marks is farther than that from every edge.
const REACH: f64 = 1e-4;

/// Unknown, outside, inside.
const UNKNOWN: u8 = 0;
const OUTSIDE: u8 = 1;
const INSIDE: u8 = 2;

pub struct DepthGrid {
    grid: Cells,
    /// Per cell, whether an edge comes within `REACH` of it.
    near_edge: Vec<bool>,
    /// Per cell far from every edge, its answer once some test has asked. Every thread that
    /// fills a cell fills it with the same answer, so relaxed order is enough.
    memo: Vec<AtomicU8>,
}

impl DepthGrid {
    /// The grid over the square at `origin` of side `size` for `layer`'s ring edges.
    pub fn new(layer: &Layer, origin: P2, size: f64) -> DepthGrid {
        let cells = Cells::new(origin, size, CELL.max(size / MAX_SIDE_CELLS));
        let mut grid = DepthGrid {
            grid: cells,
            near_edge: vec![false; cells.count()],
            memo: std::iter::repeat_with(|| AtomicU8::new(UNKNOWN))
                .take(cells.count())
                .collect(),
        };
        for (a, b) in layer.ring_edges() {
            grid.mark(a, b);
        }
        grid
    }

    /// Marks every cell that comes within `REACH` of the edge a–b: row by row, the cells over
    /// the part of the edge whose height falls within reach of the row. A long slanted edge
    /// marks a thin band, not its whole bounding box.
    fn mark(&mut self, a: P2, b: P2) {
        let (lo_y, hi_y) = (a.y.min(b.y), a.y.max(b.y));
        let (_, r0) = self.grid.clamped(P2::new(a.x, lo_y - REACH));
        let (_, r1) = self.grid.clamped(P2::new(a.x, hi_y + REACH));
        let x_at = |y: f64| {
            if b.y == a.y {
                a.x
            } else {
                a.x + (b.x - a.x) * ((y - a.y) / (b.y - a.y))
            }
        };
        for r in r0..=r1 {
            let row_lo = self.grid.origin.y + r as f64 * self.grid.cell - REACH;
            let row_hi = self.grid.origin.y + (r + 1) as f64 * self.grid.cell + REACH;
            let (y0, y1) = (row_lo.max(lo_y), row_hi.min(hi_y));
            let (x0, x1) = if b.y == a.y {
                (a.x.min(b.x), a.x.max(b.x))
            } else if y0 <= y1 {
                let (xa, xb) = (x_at(y0), x_at(y1));
                (xa.min(xb), xa.max(xb))
            } else {
                // Rounding left the row just out of the edge's span: take the nearer end.
                let end = if (row_lo - hi_y).abs() < (row_hi - lo_y).abs() {
                    hi_y
                } else {
                    lo_y
                };
                (x_at(end), x_at(end))
            };
            let (c0, _) = self.grid.clamped(P2::new(x0 - REACH, row_lo));
            let (c1, _) = self.grid.clamped(P2::new(x1 + REACH, row_lo));
            for c in c0..=c1 {
                self.near_edge[r * self.grid.cols + c] = true;
            }
        }
    }

    /// The answer for `p`: `exact(p)` near an edge or off the grid, else the cell's remembered
    /// answer, which is `exact` of its centre.
    pub fn deep_inside(&self, p: P2, exact: impl Fn(P2) -> bool) -> bool {
        let (u, v) = (
            (p.x - self.grid.origin.x) / self.grid.cell,
            (p.y - self.grid.origin.y) / self.grid.cell,
        );
        // Points on the grid's border or beyond it, and NaN, are answered exactly.
        if !(u > 0.0 && v > 0.0 && u < self.grid.cols as f64 && v < self.grid.rows as f64) {
            return exact(p);
        }
        let (c, r) = (u as usize, v as usize);
        let cell = r * self.grid.cols + c;
        if self.near_edge[cell] {
            return exact(p);
        }
        match self.memo[cell].load(Ordering::Relaxed) {
            INSIDE => true,
            OUTSIDE => false,
            _ => {
                let centre = P2::new(
                    self.grid.origin.x + (c as f64 + 0.5) * self.grid.cell,
                    self.grid.origin.y + (r as f64 + 0.5) * self.grid.cell,
                );
                let inside = exact(centre);
                self.memo[cell].store(if inside { INSIDE } else { OUTSIDE }, Ordering::Relaxed);
                inside
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::layers::Polygon;

    #[test]
    fn remembered_answers_match_the_exact_test_everywhere() {
        let ring = vec![
            P2::new(3.0, 3.0),
            P2::new(9.0, 3.2),
            P2::new(8.1, 8.7),
            P2::new(5.0, 6.0),
            P2::new(2.9, 8.0),
        ];
        let hole = vec![P2::new(5.0, 4.0), P2::new(6.0, 4.5), P2::new(5.5, 5.2)];
        let layer = Layer {
            index: 0,
            height: 0.0,
            band: [-0.5, 0.5],
            polygons: vec![Polygon {
                outer: ring,
                holes: vec![hole],
                is_pillar: false,
            }],
            vertices: vec![],
        };
        let grid = DepthGrid::new(&layer, P2::new(0.0, 0.0), 12.0);
        let exact = |p: P2| layer.polygons[0].contains_deeper_than(p, 1e-6);
        let calls = std::cell::Cell::new(0usize);
        let counted = |p: P2| {
            calls.set(calls.get() + 1);
            exact(p)
        };
        let (n, step) = (240, 0.05);
        for i in 0..n {
            for j in 0..n {
                let p = P2::new(i as f64 * step + 0.013, j as f64 * step + 0.007);
                assert_eq!(grid.deep_inside(p, counted), exact(p), "{p}");
            }
        }
        assert!(calls.get() < n * n / 4, "{} exact tests", calls.get());
    }
}
