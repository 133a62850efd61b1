//! Suzuki–Abe border following on an occupancy grid, the grid framed by free cells as the
//! method assumes, so a region touching the grid's edge has its outer border like any other.

use super::raster::Grid;

/// A border of an 8-connected occupied region, in cell coordinates.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Border {
    pub points: Vec<[i32; 2]>,
    /// Between a region and a free pocket inside it, rather than the free space around it.
    pub hole: bool,
    /// Index in the returned list of the border that encloses this one.
    pub parent: Option<usize>,
}

/// Neighbour steps clockwise (y grows downwards) from west, in imageproc's order: a search
/// "from direction s" visits `(s + k) % 8` for k = 0..8, and the order decides which
/// neighbour is taken.
const STEPS: [[i32; 2]; 8] = [
    [-1, 0],
    [-1, -1],
    [0, -1],
    [1, -1],
    [1, 0],
    [1, 1],
    [0, 1],
    [-1, 1],
];
const WEST: usize = 0;
const EAST: usize = 4;

/// The borders of every occupied region of `grid`, outer and hole, in raster order of their
/// first cells.
pub fn find_borders(grid: &Grid) -> Vec<Border> {
    let Some(mut labels) = Labels::new(grid) else {
        return Vec::new();
    };
    let mut borders: Vec<Border> = Vec::new();
    let mut border_num: i32 = 1;
    for y in labels.y0..=labels.y1 {
        let mut parent_num: i32 = 1;
        for word in 0..labels.words {
            let mut todo = labels.busy(y, word);
            while todo != 0 {
                let bit = todo.trailing_zeros() as usize;
                todo &= todo - 1;
                let x = (word * 64 + bit) as i32;
                let at = labels.index(x, y);
                let v = labels.cells[at];
                let start = if v == 1 && labels.cells[at - 1] == 0 {
                    Some(WEST)
                } else if v > 0 && labels.cells[at + 1] == 0 {
                    if v > 1 {
                        parent_num = v;
                    }
                    Some(EAST)
                } else {
                    None
                };
                if let Some(from) = start {
                    border_num += 1;
                    let hole = from == EAST;
                    // Border n is at index n - 2; 1 stands for the frame around the grid.
                    let parent = if parent_num > 1 {
                        let p = (parent_num - 2) as usize;
                        if hole != borders[p].hole {
                            Some(p)
                        } else {
                            borders[p].parent
                        }
                    } else {
                        None
                    };
                    let points = labels.follow([x, y], from, border_num);
                    borders.push(Border {
                        points,
                        hole,
                        parent,
                    });
                    // Following marked cells, maybe later ones of this word.
                    todo = labels.busy(y, word) & !(u64::MAX >> (63 - bit));
                }
                let v = labels.cells[at];
                if v != 1 {
                    parent_num = v.abs();
                }
            }
        }
    }
    borders
}

/// The grid's bounding box of occupied cells as labels (0 free, 1 occupied, ±n on border n),
/// with a free frame one cell wide so neighbour lookups need no bounds checks: outside the
/// box every cell is free anyway. Beside them, a bit a cell, which cells are occupied and
/// which marked, so the raster scan can jump to the few cells where it has work.
struct Labels {
    cells: Vec<i32>,
    /// Row length of `cells`.
    stride: usize,
    /// The bounding box, in grid cells.
    x0: i32,
    y0: i32,
    y1: i32,
    offsets: [isize; 8],
    /// 64-cell words per grid row in `occupied` and `marked`, whose bit i of word w is
    /// column 64w + i.
    words: usize,
    occupied: Vec<u64>,
    marked: Vec<u64>,
}

impl Labels {
    fn new(grid: &Grid) -> Option<Labels> {
        let n = grid.cells;
        let words = n.div_ceil(64);
        let mut occupied = vec![0u64; words * n];
        for (row, bits) in grid
            .data
            .chunks_exact(n)
            .zip(occupied.chunks_exact_mut(words))
        {
            pack_bits(row, bits);
        }
        let row_set = |y: usize| occupied[y * words..(y + 1) * words].iter().any(|&w| w != 0);
        let y0 = (0..n).find(|&y| row_set(y))?;
        let y1 = (0..n).rfind(|&y| row_set(y))?;
        let (mut x0, mut x1) = (n, 0);
        for row in occupied[y0 * words..(y1 + 1) * words].chunks_exact(words) {
            if let Some(w) = row.iter().position(|&w| w != 0) {
                x0 = x0.min(w * 64 + row[w].trailing_zeros() as usize);
            }
            if let Some(w) = row.iter().rposition(|&w| w != 0) {
                x1 = x1.max(w * 64 + 63 - row[w].leading_zeros() as usize);
            }
        }
        let stride = x1 - x0 + 3;
        // Written once, row by row with the frame, rather than zeroed and then filled.
        let size = stride * (y1 - y0 + 3);
        let mut cells = Vec::with_capacity(size);
        cells.resize(stride, 0);
        for y in y0..=y1 {
            cells.push(0);
            let src = &grid.data[y * n + x0..=y * n + x1];
            cells.extend(src.iter().map(|&s| i32::from(s != 0)));
            cells.push(0);
        }
        cells.resize(size, 0);
        let s = stride as isize;
        Some(Labels {
            cells,
            stride,
            x0: x0 as i32,
            y0: y0 as i32,
            y1: y1 as i32,
            offsets: STEPS.map(|[dx, dy]| dy as isize * s + dx as isize),
            words,
            marked: vec![0; occupied.len()],
            occupied,
        })
    }

    /// Bits of the cells of word `word` of row `y` where the raster scan may act: occupied
    /// ones with a free left or right neighbour, or marked as on a border. Every other cell
    /// (free, or unmarked between two occupied ones) leaves the scan as it was.
    fn busy(&self, y: i32, word: usize) -> u64 {
        let i = y as usize * self.words + word;
        let occ = self.occupied[i];
        if occ == 0 {
            return 0;
        }
        let before = if word > 0 { self.occupied[i - 1] } else { 0 };
        let after = if word + 1 < self.words {
            self.occupied[i + 1]
        } else {
            0
        };
        let left = occ << 1 | before >> 63;
        let right = occ >> 1 | after << 63;
        occ & (self.marked[i] | !left | !right)
    }

    fn mark(&mut self, [x, y]: [i32; 2], at: usize, label: i32) {
        self.cells[at] = label;
        let (x, y) = (x as usize, y as usize);
        self.marked[y * self.words + x / 64] |= 1 << (x % 64);
    }

    fn index(&self, x: i32, y: i32) -> usize {
        (y - self.y0 + 1) as usize * self.stride + (x - self.x0 + 1) as usize
    }

    fn neighbour(&self, at: usize, dir: usize) -> usize {
        at.wrapping_add_signed(self.offsets[dir])
    }

    /// Follows border `num` from its first cell `start`, whose free neighbour lies in
    /// direction `from`, marking the cells it passes; returns the cells in order.
    fn follow(&mut self, start: [i32; 2], from: usize, num: i32) -> Vec<[i32; 2]> {
        let start_at = self.index(start[0], start[1]);
        // The first occupied neighbour clockwise from the free one.
        let Some(first_dir) = (0..8)
            .map(|k| (from + k) % 8)
            .find(|&d| self.cells[self.neighbour(start_at, d)] != 0)
        else {
            self.mark(start, start_at, -num);
            return vec![start];
        };
        let first_at = self.neighbour(start_at, first_dir);
        let mut points = Vec::new();
        let (mut pos, mut at) = (start, start_at);
        // Direction from the current cell back to the previous one.
        let mut back = first_dir;
        loop {
            points.push(pos);
            // Counter-clockwise from just before `back`; `back` itself is occupied, so the
            // search always ends.
            let k = (0..8)
                .rev()
                .find(|&k| self.cells[self.neighbour(at, (back + k) % 8)] != 0)
                .unwrap_or(0);
            let next_dir = (back + k) % 8;
            // Whether the east neighbour was examined (so is free) before the next cell.
            let east_examined = (EAST + 8 - back) % 8 > k;
            if east_examined {
                self.mark(pos, at, -num);
            } else if self.cells[at] == 1 {
                self.mark(pos, at, num);
            }
            let next_at = self.neighbour(at, next_dir);
            if next_at == start_at && at == first_at {
                break;
            }
            let [dx, dy] = STEPS[next_dir];
            pos = [pos[0] + dx, pos[1] + dy];
            at = next_at;
            back = (next_dir + 4) % 8;
        }
        points
    }
}

/// Packs a row of cells into `bits` (zeroed), bit i of word w for cell 64w + i, a word of 64
/// cells at a time and without a branch inside one: most words of a row are part empty.
fn pack_bits(cells: &[u8], bits: &mut [u64]) {
    const LOW7: u64 = 0x7f7f_7f7f_7f7f_7f7f;
    // Eight cells to eight bits: the top bit of each byte says whether it is non-zero, then
    // one multiply gathers byte j's bit into bit j of the top byte.
    let gather = |x: u64| {
        let nonzero = ((((x & LOW7) + LOW7) | x) >> 7) & 0x0101_0101_0101_0101;
        nonzero.wrapping_mul(0x0102_0408_1020_4080) >> 56
    };
    let word_of = |sixty_four: &[u8; 64]| {
        let mut word = 0u64;
        for (j, eight) in sixty_four.chunks_exact(8).enumerate() {
            let x = u64::from_le_bytes(eight.try_into().expect("eight bytes"));
            word |= gather(x) << (8 * j);
        }
        word
    };
    let mut words = cells.chunks_exact(64);
    for (bits, sixty_four) in bits.iter_mut().zip(&mut words) {
        *bits |= word_of(sixty_four.try_into().expect("64 bytes"));
    }
    let rest = words.remainder();
    if !rest.is_empty() {
        let mut padded = [0u8; 64];
        padded[..rest.len()].copy_from_slice(rest);
        bits[cells.len() / 64] |= word_of(&padded);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::test_clouds::xorshift;
    use imageproc::contours::{find_contours, BorderType};
    use imageproc::image::{GrayImage, Luma};
    use proptest::prelude::*;

    /// imageproc's borders of the grid framed by one free cell on every side (its own edge
    /// rules then never apply), in the grid's coordinates.
    fn imageproc_borders(grid: &Grid) -> Vec<Border> {
        let side = grid.cells as u32 + 2;
        let image = GrayImage::from_fn(side, side, |x, y| {
            let inside = (1..side - 1).contains(&x) && (1..side - 1).contains(&y);
            Luma([if inside && grid.get(x as usize - 1, y as usize - 1) {
                255
            } else {
                0
            }])
        });
        find_contours::<i32>(&image)
            .into_iter()
            .map(|c| Border {
                points: c.points.iter().map(|p| [p.x - 1, p.y - 1]).collect(),
                hole: c.border_type == BorderType::Hole,
                parent: c.parent,
            })
            .collect()
    }

    /// Random grids: noise of some density plus filled and hollow rectangles, so regions
    /// touch the edges, nest, and have one-cell spurs and holes.
    fn grid_strategy() -> impl Strategy<Value = Grid> {
        (1usize..40, 0u8..4, any::<u64>()).prop_map(|(cells, density, seed)| {
            let mut next = xorshift(seed);
            let mut data = vec![0u8; cells * cells];
            for c in data.iter_mut() {
                *c = u8::from(next() % 16 < u64::from(density) * 3);
            }
            for _ in 0..next() % 6 {
                let (x0, y0) = ((next() as usize) % cells, (next() as usize) % cells);
                let (x1, y1) = (
                    (x0 + (next() as usize) % cells).min(cells - 1),
                    (y0 + (next() as usize) % cells).min(cells - 1),
                );
                let hollow = next() % 2 == 0;
                for y in y0..=y1 {
                    for x in x0..=x1 {
                        let rim = x == x0 || x == x1 || y == y0 || y == y1;
                        data[y * cells + x] = u8::from(rim || !hollow);
                    }
                }
            }
            Grid { cells, data }
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]
        #[test]
        fn borders_are_imageprocs(grid in grid_strategy()) {
            prop_assert_eq!(find_borders(&grid), imageproc_borders(&grid));
        }
    }

    #[test]
    fn rows_pack_one_bit_a_cell_whatever_their_length() {
        let mut next = xorshift(0x9e37_79b9_7f4a_7c15);
        for len in (0..200usize).chain([255, 256, 257, 400]) {
            let cells: Vec<u8> = (0..len)
                .map(|_| {
                    let state = next();
                    // Zero half the time; any other byte value counts as occupied.
                    if state & 1 == 0 {
                        0
                    } else {
                        (state >> 8) as u8 | 1
                    }
                })
                .collect();
            let mut bits = vec![0u64; len.div_ceil(64)];
            pack_bits(&cells, &mut bits);
            for (i, &c) in cells.iter().enumerate() {
                assert_eq!(
                    bits[i / 64] >> (i % 64) & 1 == 1,
                    c != 0,
                    "cell {i} of {len}"
                );
            }
            let set: u32 = bits.iter().map(|w| w.count_ones()).sum();
            assert_eq!(
                set as usize,
                cells.iter().filter(|&&c| c != 0).count(),
                "{len}"
            );
        }
    }

    #[test]
    fn a_grid_full_to_its_edges_is_one_region_with_its_outer_border() {
        let grid = Grid {
            cells: 5,
            data: vec![1; 25],
        };
        let borders = find_borders(&grid);
        assert_eq!(borders.len(), 1);
        assert!(!borders[0].hole);
        assert_eq!(borders[0].points.len(), 16, "the ring of edge cells");
    }

    #[test]
    fn a_region_touching_the_left_edge_has_an_outer_border() {
        let mut data = vec![0u8; 36];
        for y in 1..4 {
            for x in 0..3 {
                data[y * 6 + x] = 1;
            }
        }
        let borders = find_borders(&Grid { cells: 6, data });
        assert_eq!(borders.len(), 1);
        assert!(!borders[0].hole);
        assert!(borders[0].points.contains(&[0, 1]));
    }
}
