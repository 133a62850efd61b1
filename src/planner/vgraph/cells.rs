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
        // The cast truncates and saturates: below 1 (negatives and NaN too) it gives 0, which
        // is what flooring and clamping at 0 give, without a call to `floor`.
        let clamp = |v: f64, n: usize| (v as usize).min(n - 1);
        (
            clamp((p.x - self.origin.x) / self.cell, self.cols),
            clamp((p.y - self.origin.y) / self.cell, self.rows),
        )
    }

    /// The index of the cell of `p`, clamped into the square.
    pub fn index_of(&self, p: P2) -> usize {
        let (c, r) = self.clamped(p);
        r * self.cols + c
    }

    /// Calls `visit` with the index of every cell the box from `lo` to `hi` overlaps.
    fn covered(&self, lo: P2, hi: P2, mut visit: impl FnMut(usize)) {
        let (c0, r0) = self.clamped(lo);
        let (c1, r1) = self.clamped(hi);
        for r in r0..=r1 {
            for c in c0..=c1 {
                visit(r * self.cols + c);
            }
        }
    }
}

/// Per cell of a grid, the items whose bounding box overlaps it, in item order, all in one
/// flat array.
#[derive(Debug, Clone)]
pub struct CellLists {
    /// Cell k's items are `listed[starts[k]..starts[k + 1]]`.
    starts: Vec<u32>,
    listed: Vec<u32>,
}

impl CellLists {
    /// The lists of `grid` for items with the bounding boxes `boxes`, as (lo, hi).
    pub fn new(grid: &Cells, boxes: &[(P2, P2)]) -> CellLists {
        // Two passes over the cells each box covers: count, then place.
        let mut starts = vec![0u32; grid.count() + 1];
        for &(lo, hi) in boxes {
            grid.covered(lo, hi, |cell| starts[cell + 1] += 1);
        }
        for k in 1..starts.len() {
            starts[k] += starts[k - 1];
        }
        let mut fill = starts.clone();
        let mut listed = vec![0u32; *starts.last().unwrap_or(&0) as usize];
        for (item, &(lo, hi)) in boxes.iter().enumerate() {
            grid.covered(lo, hi, |cell| {
                listed[fill[cell] as usize] = item as u32;
                fill[cell] += 1;
            });
        }
        CellLists { starts, listed }
    }

    /// The items listed in `cell`.
    pub fn of(&self, cell: usize) -> &[u32] {
        &self.listed[self.range(cell)]
    }

    /// Where `cell`'s items sit in the flat array, for arrays laid out alongside it.
    pub fn range(&self, cell: usize) -> std::ops::Range<usize> {
        self.starts[cell] as usize..self.starts[cell + 1] as usize
    }

    /// `item` of every entry of the flat array, in its order: what each cell's walk reads
    /// next to the ids, without a jump to the item's own record.
    pub fn laid_out<T>(&self, item: impl Fn(u32) -> T) -> Vec<T> {
        self.listed.iter().map(|&k| item(k)).collect()
    }
}
