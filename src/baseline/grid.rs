//! A dense 3-D occupancy grid built from obstacle points and inflated like the planner's
//! layers are: by the drone's radius across, and by half a layer slab up and down.

use nalgebra::Point3;

#[derive(Debug, Clone, PartialEq)]
pub struct Occupancy {
    pub origin: Point3<f64>,
    pub voxel: f64,
    pub dims: [usize; 3],
    cells: Vec<bool>,
    /// Per block of `BLOCK`³ voxels: whether a segment inside its closed box could touch a
    /// blocked voxel (or leave the grid), so that line of sight can skip clear blocks whole.
    blocks: Vec<bool>,
    block_dims: [usize; 3],
}

/// The side, in voxels, of the blocks line of sight strides over.
pub const BLOCK: usize = 4;

/// Voxels a grid may hold at most; larger requests are refused rather than allocated. The
/// search keeps about 14 bytes a voxel, so this caps a ground truth near 1.4 GB.
pub const MAX_VOXELS: usize = 100_000_000;

impl Occupancy {
    /// Marks the voxels of `points` inside the box [min, max], then grows them by `radius_xy`
    /// (a square, as the planner's inflation) and `radius_z`. None when the box would need more
    /// than `MAX_VOXELS` voxels.
    pub fn from_points(
        points: &[Point3<f64>],
        min: Point3<f64>,
        max: Point3<f64>,
        voxel: f64,
        radius_xy: f64,
        radius_z: f64,
    ) -> Option<Occupancy> {
        Occupancy::from_marks(min, max, voxel, radius_xy, radius_z, |mark| {
            points.iter().for_each(mark)
        })
    }

    /// `from_points` for points made on the fly, too many to hold: `emit` hands each to
    /// `mark`.
    pub fn from_marks(
        min: Point3<f64>,
        max: Point3<f64>,
        voxel: f64,
        radius_xy: f64,
        radius_z: f64,
        emit: impl FnOnce(&mut dyn FnMut(&Point3<f64>)),
    ) -> Option<Occupancy> {
        let mut grid = Occupancy::empty(min, max, voxel)?;
        emit(&mut |p: &Point3<f64>| {
            if let Some(c) = grid.cell_of(p) {
                let i = grid.index(c);
                grid.cells[i] = true;
            }
        });
        Some(grid.grown(radius_xy, radius_z))
    }

    /// The grid a layered map sees: a voxel is blocked where a point within `radius_xy` across
    /// lies in the height band of a layer that carries one of the voxel's heights, as
    /// `band_of` gives it for a height, [low, high]. The bands must rise with the height. A
    /// voxel that straddles two layers' heights is blocked by either, so no path through it
    /// flies where the layers would not. Nothing is grown up or down: the bands already reach
    /// as far as the layers do.
    pub fn from_marks_in_bands(
        min: Point3<f64>,
        max: Point3<f64>,
        voxel: f64,
        radius_xy: f64,
        band_of: impl Fn(f64) -> [f64; 2],
        emit: impl FnOnce(&mut dyn FnMut(&Point3<f64>)),
    ) -> Option<Occupancy> {
        let mut grid = Occupancy::empty(min, max, voxel)?;
        let bands: Vec<[f64; 2]> = (0..grid.dims[2])
            .map(|k| {
                let bottom = grid.origin.z + k as f64 * voxel;
                // Just under the top, which is the next voxel's.
                let top = bottom + voxel * (1.0 - 1e-9);
                [band_of(bottom)[0], band_of(top)[1]]
            })
            .collect();
        emit(&mut |p: &Point3<f64>| {
            let Some([x, y, _]) = grid.cell_of(&Point3::new(p.x, p.y, min.z)) else {
                return;
            };
            // The rows whose band holds the point: from the first whose band reaches up to it,
            // while their bands start below it.
            let first = bands.partition_point(|b| b[1] < p.z);
            for z in (first..bands.len()).take_while(|&z| bands[z][0] <= p.z) {
                let i = grid.index([x, y, z]);
                grid.cells[i] = true;
            }
        });
        Some(grid.grown(radius_xy, 0.0))
    }

    /// A grid over the box [min, max] with nothing blocked; None when it would need more than
    /// `MAX_VOXELS` voxels.
    fn empty(min: Point3<f64>, max: Point3<f64>, voxel: f64) -> Option<Occupancy> {
        let extent = max - min;
        let dims = [
            (extent.x / voxel).ceil().max(1.0) as usize,
            (extent.y / voxel).ceil().max(1.0) as usize,
            (extent.z / voxel).ceil().max(1.0) as usize,
        ];
        let total = dims[0].checked_mul(dims[1])?.checked_mul(dims[2])?;
        if total > MAX_VOXELS {
            return None;
        }
        Some(Occupancy {
            origin: min,
            voxel,
            dims,
            cells: vec![false; total],
            blocks: Vec::new(),
            block_dims: dims.map(|n| n.div_ceil(BLOCK)),
        })
    }

    /// The marked voxels grown by `radius_xy` across and `radius_z` up and down, with the
    /// blocks worked out for line of sight.
    fn grown(mut self, radius_xy: f64, radius_z: f64) -> Occupancy {
        let rxy = (radius_xy / self.voxel).round() as usize;
        let rz = (radius_z / self.voxel).round() as usize;
        for (axis, r) in [(0, rxy), (1, rxy), (2, rz)] {
            self.dilate(axis, r);
        }
        self.blocks = self.block_flags();
        self
    }

    /// A grid over [min, max] with nothing blocked yet, for `stamp` to fill as a map grows.
    pub fn blank(min: Point3<f64>, max: Point3<f64>, voxel: f64) -> Option<Occupancy> {
        let mut grid = Occupancy::empty(min, max, voxel)?;
        grid.blocks = grid.block_flags();
        Some(grid)
    }

    /// Blocks the voxels within `radius_xy` across and `radius_z` up and down of each point,
    /// as `from_points` grows them, keeping line of sight's blocks up to date; returns how many
    /// voxels were newly blocked. A grid built at once and one stamped frame by frame with the
    /// same points are the same.
    pub fn stamp(&mut self, points: &[Point3<f64>], radius_xy: f64, radius_z: f64) -> u64 {
        let rxy = (radius_xy / self.voxel).round() as usize;
        let rz = (radius_z / self.voxel).round() as usize;
        let mut newly = 0;
        for p in points {
            let Some(c) = self.cell_of(p) else { continue };
            for n in self.cells_around(c, [rxy, rxy, rz]) {
                let i = self.index(n);
                if !self.cells[i] {
                    self.cells[i] = true;
                    self.flag_blocks(n);
                    newly += 1;
                }
            }
        }
        newly
    }

    /// The cells within `r[k]` cells of `c` along each axis k, inside the grid, z slowest and x
    /// fastest.
    pub fn cells_around(&self, c: [usize; 3], r: [usize; 3]) -> impl Iterator<Item = [usize; 3]> {
        let dims = self.dims;
        let span = move |k: usize| c[k].saturating_sub(r[k])..=(c[k] + r[k]).min(dims[k] - 1);
        span(2).flat_map(move |z| span(1).flat_map(move |y| span(0).map(move |x| [x, y, z])))
    }

    fn flag_blocks(&mut self, c: [usize; 3]) {
        for b in touched_blocks(c, self.block_dims) {
            self.blocks[b] = true;
        }
    }

    pub fn index(&self, c: [usize; 3]) -> usize {
        (c[2] * self.dims[1] + c[1]) * self.dims[0] + c[0]
    }

    /// The cell of a flat index, the inverse of `index`.
    pub fn cell_at(&self, i: usize) -> [usize; 3] {
        let d = self.dims;
        [i % d[0], (i / d[0]) % d[1], i / (d[0] * d[1])]
    }

    pub fn cell_of(&self, p: &Point3<f64>) -> Option<[usize; 3]> {
        let rel = (p - self.origin) / self.voxel;
        let c = [rel.x.floor(), rel.y.floor(), rel.z.floor()];
        let inside = c
            .iter()
            .zip(self.dims)
            .all(|(&v, n)| v >= 0.0 && v < n as f64);
        inside.then(|| [c[0] as usize, c[1] as usize, c[2] as usize])
    }

    pub fn centre(&self, c: [usize; 3]) -> Point3<f64> {
        self.origin
            + nalgebra::Vector3::new(c[0] as f64 + 0.5, c[1] as f64 + 0.5, c[2] as f64 + 0.5)
                * self.voxel
    }

    pub fn occupied(&self, c: [usize; 3]) -> bool {
        self.cells[self.index(c)]
    }

    /// The cells one bit each in index order, least significant bit first, a set bit blocked:
    /// the grid as other programs read it (`tools/ompl_peers.py`).
    pub fn packed_bits(&self) -> Vec<u8> {
        self.cells
            .chunks(8)
            .map(|byte| {
                byte.iter()
                    .enumerate()
                    .fold(0u8, |acc, (bit, &blocked)| acc | (u8::from(blocked) << bit))
            })
            .collect()
    }

    /// Grows occupancy by `r` cells along one axis, one line at a time.
    fn dilate(&mut self, axis: usize, r: usize) {
        if r == 0 {
            return;
        }
        let n = self.dims[axis];
        let others: Vec<usize> = (0..3).filter(|&a| a != axis).collect();
        let (na, nb) = (self.dims[others[0]], self.dims[others[1]]);
        let mut line = vec![false; n];
        for b in 0..nb {
            for a in 0..na {
                let at = |k: usize| {
                    let mut c = [0; 3];
                    c[axis] = k;
                    c[others[0]] = a;
                    c[others[1]] = b;
                    c
                };
                for (k, slot) in line.iter_mut().enumerate() {
                    *slot = self.cells[self.index(at(k))];
                }
                let mut count: usize = line[..r.min(n)].iter().filter(|&&v| v).count();
                for k in 0..n {
                    if k + r < n && line[k + r] {
                        count += 1;
                    }
                    if k > r && line[k - r - 1] {
                        count -= 1;
                    }
                    let i = self.index(at(k));
                    self.cells[i] = count > 0;
                }
            }
        }
    }

    /// Whether the block at `b` may hold anything a segment through it touches; outside the
    /// block grid it may.
    pub fn block_busy(&self, b: [i64; 3]) -> bool {
        let inside = b
            .iter()
            .zip(self.block_dims)
            .all(|(&v, n)| v >= 0 && (v as usize) < n);
        !inside || {
            let d = self.block_dims;
            self.blocks[((b[2] as usize * d[1]) + b[1] as usize) * d[0] + b[0] as usize]
        }
    }

    /// Marks every block that a blocked voxel, or the grid's outside, touches: a voxel touches
    /// the blocks of all 26 of its neighbours.
    fn block_flags(&self) -> Vec<bool> {
        let bd = self.block_dims;
        let mut flags = vec![false; bd[0] * bd[1] * bd[2]];
        for z in 0..self.dims[2] {
            for y in 0..self.dims[1] {
                for x in 0..self.dims[0] {
                    let c = [x, y, z];
                    let border = (0..3).any(|k| c[k] == 0 || c[k] + 1 == self.dims[k]);
                    if !border && !self.cells[self.index(c)] {
                        continue;
                    }
                    for b in touched_blocks(c, bd) {
                        flags[b] = true;
                    }
                }
            }
        }
        flags
    }
}

/// The blocks (flat indices) a blocked voxel at `c` touches: those of all 26 of its
/// neighbours, in a grid of `bd` blocks.
fn touched_blocks(c: [usize; 3], bd: [usize; 3]) -> impl Iterator<Item = usize> {
    let span =
        move |k: usize| (c[k].saturating_sub(1) / BLOCK)..=((c[k] + 1) / BLOCK).min(bd[k] - 1);
    span(2).flat_map(move |bz| {
        span(1).flat_map(move |by| span(0).map(move |bx| (bz * bd[1] + by) * bd[0] + bx))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_grid_stamped_frame_by_frame_is_the_grid_built_at_once() {
        let points: Vec<Point3<f64>> = (0..60)
            .map(|k| {
                Point3::new(
                    0.5 + 0.09 * k as f64,
                    1.0 + 0.03 * k as f64,
                    0.2 + 0.04 * k as f64,
                )
            })
            .collect();
        let (lo, hi) = (Point3::new(0.0, 0.0, 0.0), Point3::new(7.0, 5.0, 3.0));
        let at_once = Occupancy::from_points(&points, lo, hi, 0.1, 0.3, 0.2).unwrap();
        let mut stamped = Occupancy::blank(lo, hi, 0.1).unwrap();
        let mut newly = 0;
        for chunk in points.chunks(7) {
            newly += stamped.stamp(chunk, 0.3, 0.2);
        }
        assert_eq!(stamped, at_once);
        assert_eq!(newly as usize, at_once.cells.iter().filter(|&&b| b).count());
        assert_eq!(
            stamped.stamp(&points, 0.3, 0.2),
            0,
            "stamping again blocks nothing new"
        );
    }

    #[test]
    fn marks_made_on_the_fly_give_the_grid_of_the_same_points() {
        let points: Vec<Point3<f64>> = (0..50)
            .map(|k| Point3::new(1.0 + 0.07 * k as f64, 2.0, 1.0 + 0.01 * k as f64))
            .collect();
        let (lo, hi) = (Point3::new(0.0, 0.0, 0.0), Point3::new(6.0, 4.0, 3.0));
        let held = Occupancy::from_points(&points, lo, hi, 0.1, 0.3, 0.2).unwrap();
        let streamed = Occupancy::from_marks(lo, hi, 0.1, 0.3, 0.2, |mark| {
            for p in &points {
                mark(p);
            }
        })
        .unwrap();
        assert_eq!(held, streamed);
        // Grown by three voxels across and two up: the point's neighbours are blocked, a
        // voxel four across is not.
        let c = held.cell_of(&points[0]).unwrap();
        assert!(held.occupied([c[0], c[1] + 3, c[2] + 2]));
        assert!(!held.occupied([c[0], c[1] + 4, c[2]]));
    }

    #[test]
    fn a_point_blocks_the_heights_whose_layer_band_holds_it() {
        // Layers every metre, each built from the points within 0.75 m of it, each carrying
        // the heights within half a metre.
        let band_of = |z: f64| {
            let h = z.round();
            [h - 0.75, h + 0.75]
        };
        let (lo, hi) = (Point3::new(0.0, 0.0, 0.0), Point3::new(4.0, 4.0, 4.0));
        let point = Point3::new(2.05, 2.05, 1.6);
        let grid =
            Occupancy::from_marks_in_bands(lo, hi, 0.1, 0.0, band_of, |mark| mark(&point)).unwrap();
        let blocked: Vec<usize> = (0..40).filter(|&z| grid.occupied([20, 20, z])).collect();
        // 1.6 is in the bands of the layers at 1 m and 2 m, which carry 0.5 to 2.5 m.
        assert_eq!(blocked, (5..25).collect::<Vec<_>>());
        assert!(
            !grid.occupied([21, 20, 15]),
            "nothing is grown across at radius 0"
        );
        let wide =
            Occupancy::from_marks_in_bands(lo, hi, 0.1, 0.2, band_of, |mark| mark(&point)).unwrap();
        assert!(wide.occupied([22, 20, 15]) && !wide.occupied([23, 20, 15]));
        assert!(!wide.occupied([20, 20, 26]), "nor up and down");
        // Voxels from 0.02 m: the one from 1.42 to 1.52 m has its centre in the heights the
        // layer at 1 m carries, but its top in those of the layer at 2 m, whose band holds a
        // point at 2.6 m. It is blocked; the one below it is not.
        let offset = Point3::new(0.0, 0.0, 0.02);
        let high = Point3::new(2.05, 2.05, 2.6);
        let straddling =
            Occupancy::from_marks_in_bands(offset, hi, 0.1, 0.0, band_of, |mark| mark(&high))
                .unwrap();
        let blocked: Vec<usize> = (0..39)
            .filter(|&z| straddling.occupied([20, 20, z]))
            .collect();
        assert_eq!(blocked, (14..35).collect::<Vec<_>>());
    }
}
