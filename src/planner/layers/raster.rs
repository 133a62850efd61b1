//! The local window and its rasters: points cropped around the robot, sliced into height
//! bands, counted into cells and inflated by the drone's radius.

use super::super::config::Config;
use crate::planner::geom::P2;
use nalgebra::Point3;

/// The square of the plane that one frame's layers cover, aligned to the resolution grid so
/// that successive frames rasterize the same world cells the same way.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Window {
    /// World position of the corner of cell (0, 0).
    pub origin: P2,
    /// Cells per side.
    pub cells: usize,
    pub resolution: f64,
}

impl Window {
    pub fn around(robot: &Point3<f64>, config: &Config) -> Window {
        let res = config.resolution;
        let cells = (config.window_size / res).round().max(1.0) as usize;
        let half = cells as f64 * res / 2.0;
        let origin = P2::new(
            ((robot.x - half) / res).round() * res,
            ((robot.y - half) / res).round() * res,
        );
        Window {
            origin,
            cells,
            resolution: res,
        }
    }

    /// The cell holding a point, if the window does.
    pub fn cell_of(&self, x: f64, y: f64) -> Option<(usize, usize)> {
        // No floor: against 0 and a whole n, t and ⌊t⌋ compare alike, and for t ≥ 0 the
        // cast truncates to ⌊t⌋.
        let col = (x - self.origin.x) / self.resolution;
        let row = (y - self.origin.y) / self.resolution;
        let n = self.cells as f64;
        (col >= 0.0 && row >= 0.0 && col < n && row < n).then_some((col as usize, row as usize))
    }

    /// World position of a cell centre, from (possibly fractional) cell coordinates.
    pub fn point_of(&self, col: f64, row: f64) -> P2 {
        P2::new(
            self.origin.x + (col + 0.5) * self.resolution,
            self.origin.y + (row + 0.5) * self.resolution,
        )
    }

    pub fn side(&self) -> f64 {
        self.cells as f64 * self.resolution
    }

    /// Whether a point is within `margin` of the window's edge: contours there are where the
    /// crop cut an obstacle, not corners of it.
    pub fn near_edge(&self, p: P2, margin: f64) -> bool {
        let (x, y) = (p.x - self.origin.x, p.y - self.origin.y);
        let side = self.side();
        x < margin || y < margin || x > side - margin || y > side - margin
    }
}

/// The layers a frame builds: global index k and height k × spacing, from the window's bottom
/// (never below the ground clearance) to its top.
pub fn layer_indices(robot_z: f64, config: &Config) -> Vec<i32> {
    let spacing = config.layer_spacing;
    let floor = config.ground_z + config.ground_clearance;
    let low = (robot_z - config.window_below).max(floor);
    let high = robot_z + config.window_above;
    let first = (low / spacing).ceil() as i64;
    let last = (high / spacing).floor() as i64;
    (first..=last)
        .filter(|k| (*k as f64) * spacing >= floor)
        .map(|k| k as i32)
        .collect()
}

/// The heights whose points can fall in a layer built around `robot_z`, m, with a voxel to
/// spare: points outside them need not be handed to `rasterize`, which drops them anyway.
pub fn height_reach(robot_z: f64, config: &Config) -> [f64; 2] {
    let layers = layer_indices(robot_z, config);
    let height = |k: Option<&i32>| k.map_or(robot_z, |&k| f64::from(k) * config.layer_spacing);
    let reach = config.slab_thickness / 2.0 + config.resolution;
    [
        height(layers.first()) - reach,
        height(layers.last()) + reach,
    ]
}

/// An occupancy raster, row-major, one byte a cell (0 free, 1 occupied).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Grid {
    pub cells: usize,
    pub data: Vec<u8>,
}

impl Grid {
    #[cfg(test)]
    fn new(cells: usize) -> Grid {
        Grid {
            cells,
            data: vec![0; cells * cells],
        }
    }

    pub fn get(&self, col: usize, row: usize) -> bool {
        self.data[row * self.cells + col] != 0
    }

    pub fn occupied_count(&self) -> usize {
        self.data.iter().filter(|&&c| c != 0).count()
    }
}

/// Counts the obstacle points of every layer's slab into its raster and thresholds them.
/// Counting is order-free, so shuffling the input cloud changes nothing.
pub fn rasterize(
    points: &[Point3<f64>],
    window: &Window,
    layers: &[i32],
    config: &Config,
) -> Vec<Grid> {
    let threshold = config.min_points_per_cell.max(1).min(u32::from(u16::MAX)) as u16;
    // A count that saturates at or past the threshold thresholds the same: bytes when they
    // do, half the memory to clear and scan.
    if threshold <= u16::from(u8::MAX) {
        count_points::<u8>(points, window, layers, config, threshold)
    } else {
        count_points::<u16>(points, window, layers, config, threshold)
    }
}

/// A saturating point count of one cell.
trait Count: Copy + Default {
    fn bump(&mut self);
    fn reaches(self, threshold: u16) -> bool;
}

impl Count for u8 {
    fn bump(&mut self) {
        *self = self.saturating_add(1);
    }
    fn reaches(self, threshold: u16) -> bool {
        u16::from(self) >= threshold
    }
}

impl Count for u16 {
    fn bump(&mut self) {
        *self = self.saturating_add(1);
    }
    fn reaches(self, threshold: u16) -> bool {
        self >= threshold
    }
}

fn count_points<C: Count>(
    points: &[Point3<f64>],
    window: &Window,
    layers: &[i32],
    config: &Config,
    threshold: u16,
) -> Vec<Grid> {
    let cells = window.cells;
    let Some(&first) = layers.first() else {
        return Vec::new();
    };
    let mut counts: Vec<Vec<C>> = vec![vec![C::default(); cells * cells]; layers.len()];
    let spacing = config.layer_spacing;
    let half = config.slab_thickness / 2.0;
    let floor = config.ground_z + config.ground_clearance;
    for p in points {
        if !(p.x.is_finite() && p.y.is_finite() && p.z.is_finite()) || p.z < floor {
            continue;
        }
        let Some((col, row)) = window.cell_of(p.x, p.y) else {
            continue;
        };
        // Layers k whose band [k·s − half, k·s + half] holds z.
        let lo = ceil_i64((p.z - half) / spacing) - i64::from(first);
        let hi = floor_i64((p.z + half) / spacing) - i64::from(first);
        let lo = lo.max(0);
        let hi = hi.min(layers.len() as i64 - 1);
        for slot in lo..=hi {
            counts[slot as usize][row * cells + col].bump();
        }
    }
    counts
        .into_iter()
        .map(|layer| Grid {
            cells,
            // Collected in place when the counts are bytes.
            data: layer
                .into_iter()
                .map(|c| u8::from(c.reaches(threshold)))
                .collect(),
        })
        .collect()
}

/// `t.floor() as i64`, saturating and NaN to 0 alike, without the libm call baseline x86-64
/// makes of `floor`.
fn floor_i64(t: f64) -> i64 {
    let i = t as i64;
    if (i as f64) > t {
        i.saturating_sub(1)
    } else {
        i
    }
}

/// `t.ceil() as i64`, as `floor_i64`.
fn ceil_i64(t: f64) -> i64 {
    let i = t as i64;
    if (i as f64) < t {
        i.saturating_add(1)
    } else {
        i
    }
}

/// Grows every occupied region by `radius` metres in x and y (a square, as the original's
/// box filter does): the configuration space of a drone of that half-width, with corners
/// that stay sharp so each obstacle corner gives one vertex. Two separable max filters.
pub fn inflate(grid: &Grid, radius: f64, resolution: f64) -> Grid {
    let n = grid.cells;
    // Past n - 1 cells every cell of a line reaches every other: a larger radius adds nothing.
    let r = ((radius / resolution).round() as usize).min(n);
    if r == 0 {
        return grid.clone();
    }
    let span = 2 * r + 1;
    // Vertical: r free rows above and below, then row y takes rows y..y + 2r of that, which
    // are the grid's rows y - r ..= y + r.
    let mut tall = Vec::with_capacity((n + 2 * r) * n);
    tall.resize(r * n, 0);
    tall.extend(grid.data.iter().map(|&c| u8::from(c != 0)));
    tall.resize((n + 2 * r) * n, 0);
    let mut scratch = Vec::with_capacity(tall.len());
    window_or(&mut tall, &mut scratch, n, span);
    // Horizontal likewise, over all rows at once: each padded by r free cells either side,
    // so no window reaches into the next row, and the passes run over one long buffer.
    let stride = n + 2 * r;
    let mut wide = Vec::with_capacity(n * stride + r);
    wide.resize(r, 0);
    for row in tall.chunks_exact(n).take(n) {
        wide.extend_from_slice(row);
        wide.resize(wide.len() + 2 * r, 0);
    }
    window_or(&mut wide, &mut scratch, 1, span);
    let mut data = Vec::with_capacity(n * n);
    for row in wide.chunks_exact(stride) {
        data.extend_from_slice(&row[..n]);
    }
    Grid { cells: n, data }
}

/// `buf[i]` becomes the OR of `buf[i + k·unit]` for k in 0..span (free past the end), by
/// doubling: log₂(span) passes over the buffer rather than span per cell. `scratch` is
/// the other buffer of each pass.
fn window_or(buf: &mut Vec<u8>, scratch: &mut Vec<u8>, unit: usize, span: usize) {
    let mut width = 1;
    while width < span {
        // Windows of `width` become windows of `width + step`, never past `span`.
        let step = width.min(span - width);
        let keep = buf.len().saturating_sub(step * unit);
        scratch.clear();
        scratch.extend(
            buf[..keep]
                .iter()
                .zip(&buf[step * unit..])
                .map(|(a, b)| a | b),
        );
        scratch.extend_from_slice(&buf[keep..]);
        std::mem::swap(buf, scratch);
        width += step;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn window_is_grid_aligned_and_centred() {
        let c = Config::default();
        let w = Window::around(&Point3::new(10.07, -3.02, 1.0), &c);
        assert_eq!(w.cells, 400);
        assert!(((w.origin.x / 0.15) - (w.origin.x / 0.15).round()).abs() < 1e-9);
        assert!((w.origin.x + 30.0 - 10.07).abs() < 0.15);
        assert_eq!(
            w.cell_of(w.origin.x + 0.01, w.origin.y + 0.16),
            Some((0, 1))
        );
        assert_eq!(w.cell_of(w.origin.x - 0.01, w.origin.y), None);
    }

    #[test]
    fn layers_start_above_the_ground() {
        let c = Config::default();
        assert_eq!(layer_indices(1.0, &c), vec![1, 2, 3, 4, 5]);
        assert_eq!(layer_indices(6.0, &c), (4..=12).collect::<Vec<_>>());
    }

    #[test]
    fn a_point_lands_in_every_layer_whose_slab_holds_it() {
        let c = Config::default();
        let w = Window::around(&Point3::new(0.0, 0.0, 2.0), &c);
        let layers = layer_indices(2.0, &c);
        let grids = rasterize(&[Point3::new(1.0, 1.0, 1.5)], &w, &layers, &c);
        // z = 1.5 with a 1.5 m slab: layers at 0.75, 1.5 and 2.25.
        let hit: Vec<i32> = layers
            .iter()
            .zip(&grids)
            .filter(|(_, g)| g.occupied_count() == 1)
            .map(|(k, _)| *k)
            .collect();
        assert_eq!(hit, vec![1, 2, 3]);
    }

    #[test]
    fn inflation_is_a_square() {
        let mut g = Grid::new(21);
        g.data[10 * 21 + 10] = 1;
        g.data[0] = 1;
        let out = inflate(&g, 0.45, 0.15);
        assert_eq!(out.occupied_count(), 49 + 16);
        assert!(out.get(13, 13) && !out.get(14, 10) && out.get(3, 3) && !out.get(4, 0));
    }

    #[test]
    fn floor_and_ceil_without_libm_agree_with_std() {
        let special = [
            0.0, -0.0, 0.5, -0.5, 1.0, -1.0, 2.5, -2.5, 1e17, -1e17, 9.3e18, -9.3e18,
        ];
        let more = [
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            f64::MAX,
            f64::MIN,
            1e-300,
        ];
        for t in special.into_iter().chain(more) {
            assert_eq!(floor_i64(t), t.floor() as i64, "{t}");
            assert_eq!(ceil_i64(t), t.ceil() as i64, "{t}");
        }
    }

    proptest::proptest! {
        #[test]
        fn floor_and_ceil_agree_on_any_float(t in proptest::num::f64::ANY) {
            proptest::prop_assert_eq!(floor_i64(t), t.floor() as i64);
            proptest::prop_assert_eq!(ceil_i64(t), t.ceil() as i64);
        }

        #[test]
        fn inflation_sets_exactly_the_cells_within_r_of_an_occupied_one(
            cells in 1usize..30,
            r in 0usize..35,
            seed in proptest::prelude::any::<u64>(),
        ) {
            let mut g = Grid::new(cells);
            for (i, c) in g.data.iter_mut().enumerate() {
                // A few cells set, some to values other than 1.
                let h = (i as u64 ^ seed).wrapping_mul(0x9e37_79b9_7f4a_7c15) >> 58;
                *c = [0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 2, 255][h as usize % 12];
            }
            let out = inflate(&g, r as f64 * 0.15, 0.15);
            for y in 0..cells {
                for x in 0..cells {
                    let near = (0..cells).any(|j| {
                        (0..cells).any(|i| g.get(i, j) && i.abs_diff(x) <= r && j.abs_diff(y) <= r)
                    });
                    let want = if r == 0 { g.data[y * cells + x] } else { u8::from(near) };
                    proptest::prop_assert_eq!(out.data[y * cells + x], want, "({}, {})", x, y);
                }
            }
        }
    }
}
