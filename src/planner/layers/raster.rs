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
        let col = ((x - self.origin.x) / self.resolution).floor();
        let row = ((y - self.origin.y) / self.resolution).floor();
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
    let cells = window.cells;
    let mut counts: Vec<Vec<u16>> = vec![vec![0; cells * cells]; layers.len()];
    let Some(&first) = layers.first() else {
        return Vec::new();
    };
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
        let lo = ((p.z - half) / spacing).ceil() as i64 - i64::from(first);
        let hi = ((p.z + half) / spacing).floor() as i64 - i64::from(first);
        let lo = lo.max(0);
        let hi = hi.min(layers.len() as i64 - 1);
        for slot in lo..=hi {
            let c = &mut counts[slot as usize][row * cells + col];
            *c = c.saturating_add(1);
        }
    }
    let threshold = config.min_points_per_cell.max(1).min(u32::from(u16::MAX)) as u16;
    counts
        .into_iter()
        .map(|layer| Grid {
            cells,
            data: layer
                .into_iter()
                .map(|c| u8::from(c >= threshold))
                .collect(),
        })
        .collect()
}

/// Grows every occupied region by `radius` metres in x and y (a square, as the original's
/// box filter does): the configuration space of a drone of that half-width, with corners
/// that stay sharp so each obstacle corner gives one vertex. Two separable max filters.
pub fn inflate(grid: &Grid, radius: f64, resolution: f64) -> Grid {
    let r = (radius / resolution).round() as usize;
    if r == 0 {
        return grid.clone();
    }
    let n = grid.cells;
    let mut rows = vec![0u8; n * n];
    for y in 0..n {
        dilate_line(
            &grid.data[y * n..(y + 1) * n],
            r,
            &mut rows[y * n..(y + 1) * n],
        );
    }
    let mut out = vec![0u8; n * n];
    let (mut column, mut dilated) = (vec![0u8; n], vec![0u8; n]);
    for x in 0..n {
        for y in 0..n {
            column[y] = rows[y * n + x];
        }
        dilate_line(&column, r, &mut dilated);
        for y in 0..n {
            out[y * n + x] = dilated[y];
        }
    }
    Grid {
        cells: n,
        data: out,
    }
}

/// `out[i]` = 1 when any of `line[i - r ..= i + r]` is set; one pass with a running count.
fn dilate_line(line: &[u8], r: usize, out: &mut [u8]) {
    let n = line.len();
    let mut count: usize = line[..r.min(n)].iter().map(|&v| usize::from(v)).sum();
    for i in 0..n {
        if i + r < n {
            count += usize::from(line[i + r]);
        }
        if i > r {
            count -= usize::from(line[i - r - 1]);
        }
        out[i] = u8::from(count > 0);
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
}
