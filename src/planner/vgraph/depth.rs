//! Whether a point lies deep inside one of a layer's obstacles, worked out per grid cell
//! wherever no polygon edge comes near the cell: there the answer is the same at every point.

use super::cells::Cells;
use crate::planner::geom::{ring_sides, P2};
use crate::planner::layers::{Layer, Polygon};

/// The cell side, m: two map cells, so most of the space beside a contour is a cell it misses
/// while a frame's grids stay small (at 0.15 m they cost more to fill than they saved).
const CELL: f64 = 0.3;

/// Cells along a side at most: a very wide window gets coarser cells, not unbounded memory.
const MAX_SIDE_CELLS: f64 = 2048.0;

/// How far beyond a cell an edge still marks it, m: well above the 1e-6 m depth tolerance and
/// any rounding, so a cell no edge marks is farther than that from every edge.
const REACH: f64 = 1e-4;

#[derive(Clone)]
pub struct DepthGrid {
    grid: Cells,
    /// Per cell, `NEAR_EDGE` if an edge comes within `REACH` of it, and `INSIDE` if its centre
    /// lies inside a polygon: the answer for the whole cell where no edge comes near. One
    /// byte for both, so a frame's grids take half the memory to clear and to read.
    flags: Vec<u8>,
}

const NEAR_EDGE: u8 = 1;
const INSIDE: u8 = 2;

impl DepthGrid {
    /// The grid over the square at `origin` of side `size` for `layer`'s ring edges.
    pub fn new(layer: &Layer, origin: P2, size: f64) -> DepthGrid {
        let cells = Cells::new(origin, size, CELL.max(size / MAX_SIDE_CELLS));
        let mut grid = DepthGrid {
            grid: cells,
            flags: vec![0; cells.count()],
        };
        for (a, b) in layer.ring_edges() {
            grid.mark(a, b);
        }
        let mut crossings = Vec::new();
        for polygon in &layer.polygons {
            grid.fill(polygon, &mut crossings);
        }
        grid
    }

    /// Sets `inside` for the cells whose centre lies inside `polygon`: along each row of cell
    /// centres, the places its rings cross the row pair up into spans (even–odd, so holes come
    /// out), and the cells between are filled.
    fn fill(&mut self, polygon: &Polygon, crossings: &mut Vec<(usize, f64)>) {
        let g = self.grid;
        let centre_row = |y: f64| (y - g.origin.y) / g.cell - 0.5;
        crossings.clear();
        for ring in polygon.rings() {
            for (a, b) in ring_sides(ring) {
                let (lo, hi) = (centre_row(a.y.min(b.y)), centre_row(a.y.max(b.y)));
                // Rows whose centre y is in [lo, hi): each crossing is counted once where
                // two edges meet.
                let first = lo.ceil().max(0.0);
                let last = (hi.ceil() - 1.0).min(g.rows as f64 - 1.0);
                let mut r = first;
                while r <= last {
                    let y = g.origin.y + (r + 0.5) * g.cell;
                    let x = a.x + (b.x - a.x) * ((y - a.y) / (b.y - a.y));
                    crossings.push((r as usize, x));
                    r += 1.0;
                }
            }
        }
        crossings.sort_unstable_by(|p, q| p.0.cmp(&q.0).then(p.1.total_cmp(&q.1)));
        for row in crossings.chunk_by(|p, q| p.0 == q.0) {
            for span in row.chunks_exact(2) {
                let (r, x0, x1) = (span[0].0, span[0].1, span[1].1);
                let column = |x: f64| (x - g.origin.x) / g.cell - 0.5;
                let c0 = column(x0).ceil().max(0.0) as usize;
                let c1 = column(x1).floor().min(g.cols as f64 - 1.0);
                if c1 < 0.0 {
                    continue;
                }
                for c in c0..=c1 as usize {
                    self.flags[r * g.cols + c] |= INSIDE;
                }
            }
        }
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
                self.flags[r * self.grid.cols + c] |= NEAR_EDGE;
            }
        }
    }

    /// The answer for `p`: `exact(p)` near an edge or off the grid, else the cell's answer,
    /// which is that of its centre.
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
        let flags = self.flags[cell];
        if flags & NEAR_EDGE != 0 {
            return exact(p);
        }
        flags & INSIDE != 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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

    #[test]
    fn islands_in_holes_and_overlapping_neighbours_are_inside() {
        let square = |x0: f64, y0: f64, side: f64| {
            vec![
                P2::new(x0, y0),
                P2::new(x0 + side, y0),
                P2::new(x0 + side, y0 + side),
                P2::new(x0, y0 + side),
            ]
        };
        let polygon = |outer: Vec<P2>, holes: Vec<Vec<P2>>| Polygon {
            outer,
            holes,
            is_pillar: false,
        };
        let layer = Layer {
            index: 0,
            height: 0.0,
            band: [-0.5, 0.5],
            polygons: vec![
                polygon(square(1.0, 1.0, 8.0), vec![square(3.0, 3.0, 4.0)]),
                // An island in the hole, and a neighbour overlapping the first polygon.
                polygon(square(4.0, 4.0, 2.0), vec![]),
                polygon(square(8.0, 2.0, 3.0), vec![]),
            ],
            vertices: vec![],
        };
        let grid = DepthGrid::new(&layer, P2::new(0.0, 0.0), 12.0);
        let exact = |p: P2| {
            layer
                .polygons
                .iter()
                .any(|q| q.contains_deeper_than(p, 1e-6))
        };
        for i in 0..240 {
            for j in 0..240 {
                let p = P2::new(i as f64 * 0.05 + 0.011, j as f64 * 0.05 + 0.017);
                assert_eq!(grid.deep_inside(p, exact), exact(p), "{p}");
            }
        }
    }
}
