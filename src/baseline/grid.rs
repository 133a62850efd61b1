//! A dense 3-D occupancy grid built from obstacle points and inflated like the planner's
//! layers are: by the drone's radius across, and by half a layer slab up and down.

use nalgebra::Point3;

#[derive(Debug, Clone, PartialEq)]
pub struct Occupancy {
    pub origin: Point3<f64>,
    pub voxel: f64,
    pub dims: [usize; 3],
    cells: Vec<bool>,
}

/// Voxels a grid may hold at most; larger requests are refused rather than allocated.
pub const MAX_VOXELS: usize = 400_000_000;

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
        let mut grid = Occupancy {
            origin: min,
            voxel,
            dims,
            cells: vec![false; total],
        };
        for p in points {
            if let Some(c) = grid.cell_of(p) {
                let i = grid.index(c);
                grid.cells[i] = true;
            }
        }
        let rxy = (radius_xy / voxel).round() as usize;
        let rz = (radius_z / voxel).round() as usize;
        for (axis, r) in [(0, rxy), (1, rxy), (2, rz)] {
            grid.dilate(axis, r);
        }
        Some(grid)
    }

    pub fn index(&self, c: [usize; 3]) -> usize {
        (c[2] * self.dims[1] + c[1]) * self.dims[0] + c[0]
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

    /// Whether the straight segment between two points crosses no occupied voxel (sampled at a
    /// quarter voxel, conservative at corners).
    pub fn line_of_sight(&self, a: &Point3<f64>, b: &Point3<f64>) -> bool {
        let len = (b - a).norm();
        let steps = ((len / (self.voxel * 0.25)).ceil() as usize).max(1);
        (0..=steps).all(|k| {
            let p = a + (b - a) * (k as f64 / steps as f64);
            self.cell_of(&p).is_some_and(|c| !self.occupied(c))
        })
    }
}
