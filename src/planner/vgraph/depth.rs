//! Whether a point lies deep inside one of a layer's obstacles, remembered per grid cell
//! wherever no polygon edge comes near the cell: there the answer is the same at every point.

use crate::planner::geom::P2;
use crate::planner::layers::Layer;
use std::cell::Cell;

/// The cell side, m: about two map cells, so most cells away from contours hold no edge.
const CELL: f64 = 0.3;

/// Cells along a side at most: a very wide window gets coarser cells, not unbounded memory.
const MAX_SIDE_CELLS: f64 = 1024.0;

/// How far beyond a cell an edge still marks it, m: well above the 1e-6 m depth tolerance and
/// any rounding, so a cell no edge marks is farther than that from every edge.
const REACH: f64 = 1e-4;

/// Unknown, outside, inside.
const UNKNOWN: u8 = 0;
const OUTSIDE: u8 = 1;
const INSIDE: u8 = 2;

pub struct DepthGrid {
    origin: P2,
    cell: f64,
    cols: usize,
    rows: usize,
    /// Per cell, whether an edge comes within `REACH` of it.
    near_edge: Vec<bool>,
    /// Per cell far from every edge, its answer once some test has asked.
    memo: Vec<Cell<u8>>,
}

impl DepthGrid {
    /// The grid over the square at `origin` of side `size` for `layer`'s ring edges.
    pub fn new(layer: &Layer, origin: P2, size: f64) -> DepthGrid {
        let cell = CELL.max(size / MAX_SIDE_CELLS);
        let cols = ((size / cell).ceil() as usize).max(1);
        let rows = cols;
        let mut grid = DepthGrid {
            origin,
            cell,
            cols,
            rows,
            near_edge: vec![false; cols * rows],
            memo: vec![Cell::new(UNKNOWN); cols * rows],
        };
        for poly in &layer.polygons {
            for ring in poly.rings() {
                for (i, &a) in ring.iter().enumerate() {
                    grid.mark(a, ring[(i + 1) % ring.len()]);
                }
            }
        }
        grid
    }

    /// Marks every cell the edge's bounding box, widened by `REACH`, overlaps.
    fn mark(&mut self, a: P2, b: P2) {
        let lo = P2::new(a.x.min(b.x) - REACH, a.y.min(b.y) - REACH);
        let hi = P2::new(a.x.max(b.x) + REACH, a.y.max(b.y) + REACH);
        let (c0, r0) = self.clamped_cell(lo);
        let (c1, r1) = self.clamped_cell(hi);
        for r in r0..=r1 {
            for c in c0..=c1 {
                self.near_edge[r * self.cols + c] = true;
            }
        }
    }

    fn clamped_cell(&self, p: P2) -> (usize, usize) {
        let clamp = |v: f64, n: usize| (v.floor().max(0.0) as usize).min(n - 1);
        (
            clamp((p.x - self.origin.x) / self.cell, self.cols),
            clamp((p.y - self.origin.y) / self.cell, self.rows),
        )
    }

    /// The answer for `p`: `exact(p)` near an edge or off the grid, else the cell's remembered
    /// answer, which is `exact` of its centre.
    pub fn deep_inside(&self, p: P2, exact: impl Fn(P2) -> bool) -> bool {
        let (u, v) = (
            (p.x - self.origin.x) / self.cell,
            (p.y - self.origin.y) / self.cell,
        );
        // Points on the grid's border or beyond it, and NaN, are answered exactly.
        if !(u > 0.0 && v > 0.0 && u < self.cols as f64 && v < self.rows as f64) {
            return exact(p);
        }
        let (c, r) = (u as usize, v as usize);
        let cell = r * self.cols + c;
        if self.near_edge[cell] {
            return exact(p);
        }
        match self.memo[cell].get() {
            INSIDE => true,
            OUTSIDE => false,
            _ => {
                let centre = P2::new(
                    self.origin.x + (c as f64 + 0.5) * self.cell,
                    self.origin.y + (r as f64 + 0.5) * self.cell,
                );
                let inside = exact(centre);
                self.memo[cell].set(if inside { INSIDE } else { OUTSIDE });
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
        let calls = Cell::new(0usize);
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
