//! 26-connected A* on the occupancy grid, then string pulling: the any-angle ground truth.

use super::grid::Occupancy;
use nalgebra::Point3;
use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap};

#[derive(Debug, Clone, Copy, PartialEq)]
struct Entry {
    f: f64,
    index: usize,
}

impl Eq for Entry {}

impl Ord for Entry {
    fn cmp(&self, other: &Self) -> Ordering {
        other
            .f
            .total_cmp(&self.f)
            .then(other.index.cmp(&self.index))
    }
}

impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// A ground-truth path and the work it took.
#[derive(Debug, Clone, PartialEq)]
pub struct GroundTruth {
    /// Voxel centres from start to goal, smoothed.
    pub path: Vec<Point3<f64>>,
    pub length: f64,
    /// Length of the unsmoothed 26-connected path.
    pub grid_length: f64,
    pub expanded: u64,
}

/// The shortest 26-connected path between the voxels of `start` and `goal`, string-pulled.
/// None when either end is outside the grid or occupied, or no path exists.
pub fn plan(grid: &Occupancy, start: &Point3<f64>, goal: &Point3<f64>) -> Option<GroundTruth> {
    let (s, t) = (grid.cell_of(start)?, grid.cell_of(goal)?);
    if grid.occupied(s) || grid.occupied(t) {
        return None;
    }
    let (si, ti) = (grid.index(s), grid.index(t));
    let dims = grid.dims;
    let decode = |i: usize| {
        [
            i % dims[0],
            (i / dims[0]) % dims[1],
            i / (dims[0] * dims[1]),
        ]
    };
    let h = |c: [usize; 3]| (grid.centre(c) - grid.centre(t)).norm();
    // Lookups only; nothing is iterated from the map, so its order never matters.
    let mut best: HashMap<usize, (f64, usize)> = HashMap::new();
    let mut closed: HashMap<usize, ()> = HashMap::new();
    let mut heap = BinaryHeap::new();
    best.insert(si, (0.0, usize::MAX));
    heap.push(Entry { f: h(s), index: si });
    let mut expanded = 0u64;
    while let Some(Entry { index, .. }) = heap.pop() {
        if closed.insert(index, ()).is_some() {
            continue;
        }
        expanded += 1;
        if index == ti {
            break;
        }
        let c = decode(index);
        let g = best[&index].0;
        for dz in -1i64..=1 {
            for dy in -1i64..=1 {
                for dx in -1i64..=1 {
                    if dx == 0 && dy == 0 && dz == 0 {
                        continue;
                    }
                    let n = [c[0] as i64 + dx, c[1] as i64 + dy, c[2] as i64 + dz];
                    if n.iter().zip(dims).any(|(&v, d)| v < 0 || v >= d as i64) {
                        continue;
                    }
                    let n = [n[0] as usize, n[1] as usize, n[2] as usize];
                    if grid.occupied(n) {
                        continue;
                    }
                    let ni = grid.index(n);
                    let step = ((dx * dx + dy * dy + dz * dz) as f64).sqrt() * grid.voxel;
                    let candidate = g + step;
                    if best.get(&ni).is_none_or(|&(old, _)| candidate < old) {
                        best.insert(ni, (candidate, index));
                        heap.push(Entry {
                            f: candidate + h(n),
                            index: ni,
                        });
                    }
                }
            }
        }
    }
    let &(grid_length, _) = best.get(&ti)?;
    closed.get(&ti)?;
    let mut cells = vec![ti];
    while let Some(&(_, parent)) = best.get(cells.last()?) {
        if parent == usize::MAX {
            break;
        }
        cells.push(parent);
    }
    cells.reverse();
    let mut raw: Vec<Point3<f64>> = cells.iter().map(|&i| grid.centre(decode(i))).collect();
    raw[0] = *start;
    if let Some(last) = raw.last_mut() {
        *last = *goal;
    }
    let path = string_pull(grid, &raw);
    let length = path.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
    Some(GroundTruth {
        path,
        length,
        grid_length,
        expanded,
    })
}

/// From each kept point, jump to the farthest later point still in line of sight.
fn string_pull(grid: &Occupancy, raw: &[Point3<f64>]) -> Vec<Point3<f64>> {
    let mut out = vec![raw[0]];
    let mut i = 0;
    while i + 1 < raw.len() {
        let mut j = raw.len() - 1;
        while j > i + 1 && !grid.line_of_sight(&raw[i], &raw[j]) {
            j -= 1;
        }
        out.push(raw[j]);
        i = j;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn goes_around_a_wall_and_pulls_the_string_tight() {
        // A wall across x = 5 from y = 0 to 8 in a 10 × 10 × 2 m box.
        let wall: Vec<Point3<f64>> = (0..80)
            .flat_map(|j| (0..20).map(move |k| Point3::new(5.0, j as f64 * 0.1, k as f64 * 0.1)))
            .collect();
        let grid = Occupancy::from_points(
            &wall,
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(10.0, 10.0, 2.0),
            0.25,
            0.0,
            0.0,
        )
        .unwrap();
        let (s, t) = (Point3::new(1.0, 1.0, 1.0), Point3::new(9.0, 1.0, 1.0));
        let gt = plan(&grid, &s, &t).unwrap();
        // Around the wall's free end at y = 8: two straight legs past the corner.
        let corner = Point3::new(5.0, 8.25, 1.0);
        let ideal = (corner - s).norm() + (t - corner).norm();
        assert!(
            gt.length >= ideal - 0.3 && gt.length < ideal + 0.5,
            "{} vs {ideal}",
            gt.length
        );
        assert!(gt.length < gt.grid_length);
        assert!(gt.path.windows(2).all(|w| grid.line_of_sight(&w[0], &w[1])));
    }
}
