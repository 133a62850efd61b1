//! A square of square cells laid over a layer's window, and which cell a point falls in.

use crate::planner::geom::P2;

#[derive(Debug, Clone, Copy)]
pub struct Cells {
    pub origin: P2,
    pub cell: f64,
    pub cols: usize,
    pub rows: usize,
}

impl Cells {
    /// Cells of side `cell` over the square at `origin` of side `size`.
    pub fn new(origin: P2, size: f64, cell: f64) -> Cells {
        let cols = ((size / cell).ceil() as usize).max(1);
        Cells {
            origin,
            cell,
            cols,
            rows: cols,
        }
    }

    pub fn count(&self) -> usize {
        self.cols * self.rows
    }

    /// The cell of `p` as (column, row), clamped into the square.
    pub fn clamped(&self, p: P2) -> (usize, usize) {
        let clamp = |v: f64, n: usize| (v.floor().max(0.0) as usize).min(n - 1);
        (
            clamp((p.x - self.origin.x) / self.cell, self.cols),
            clamp((p.y - self.origin.y) / self.cell, self.rows),
        )
    }
}
