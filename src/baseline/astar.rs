//! Lazy Theta* on the occupancy grid (Nash, Koenig and Tovey 2010), then local tightening: the
//! near-optimal any-angle ground truth.

use super::grid::Occupancy;
use super::smooth::{length, tighten};
use nalgebra::Point3;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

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
    /// From start to goal; every segment passes `Occupancy::line_of_sight`.
    pub path: Vec<Point3<f64>>,
    pub length: f64,
    /// Length of the Lazy Theta* path before tightening.
    pub search_length: f64,
    pub expanded: u64,
}

const NO_PARENT: u32 = u32::MAX;

/// One of the 26 moves to a neighbouring voxel, with the voxels of the 3 × 3 × 3 block around
/// the current one that its segment touches (it passes through shared edges and corners).
struct Move {
    offset: [i64; 3],
    touched: Vec<usize>,
}

fn moves() -> Vec<Move> {
    let block = |o: [i64; 3]| ((o[2] + 1) * 9 + (o[1] + 1) * 3 + (o[0] + 1)) as usize;
    let mut out = Vec::with_capacity(26);
    for dz in -1i64..=1 {
        for dy in -1i64..=1 {
            for dx in -1i64..=1 {
                let d = [dx, dy, dz];
                if d == [0, 0, 0] {
                    continue;
                }
                // Every corner of the box spanned by the two voxels: each axis either stays or moves.
                let touched = (0..8)
                    .map(|bits: usize| {
                        let pick = |k: usize| if bits >> k & 1 == 1 { d[k] } else { 0 };
                        block([pick(0), pick(1), pick(2)])
                    })
                    .collect::<std::collections::BTreeSet<_>>()
                    .into_iter()
                    .collect();
                out.push(Move { offset: d, touched });
            }
        }
    }
    out
}

/// A near-shortest any-angle path from `start` to `goal` that touches no occupied voxel.
/// None when either end is outside the grid or occupied, or no path exists.
pub fn plan(grid: &Occupancy, start: &Point3<f64>, goal: &Point3<f64>) -> Option<GroundTruth> {
    let (s, t) = (grid.cell_of(start)?, grid.cell_of(goal)?);
    if grid.occupied(s) || grid.occupied(t) {
        return None;
    }
    let (si, ti) = (grid.index(s), grid.index(t));
    let (cells, expanded) = if si == ti {
        (vec![si], 0)
    } else {
        lazy_theta(grid, si, ti, start, goal)?
    };
    let mut raw: Vec<Point3<f64>> = cells
        .iter()
        .map(|&i| grid.centre(grid.cell_at(i)))
        .collect();
    raw[0] = *start;
    if si == ti {
        raw.push(*goal);
    } else {
        *raw.last_mut()? = *goal;
    }
    let search_length = length(&raw);
    let path = tighten(grid, raw);
    Some(GroundTruth {
        length: length(&path),
        path,
        search_length,
        expanded,
    })
}

/// Lazy Theta*: a node takes its parent's parent when it is generated, and line of sight is
/// checked once, when it is expanded. Returns the voxel indices from start to goal.
fn lazy_theta(
    grid: &Occupancy,
    si: usize,
    ti: usize,
    start: &Point3<f64>,
    goal: &Point3<f64>,
) -> Option<(Vec<usize>, u64)> {
    let dims = grid.dims;
    let total = dims[0] * dims[1] * dims[2];
    // The ends sit where they were asked, not at their voxel centres.
    let pos = |i: usize| match i {
        _ if i == si => *start,
        _ if i == ti => *goal,
        _ => grid.centre(grid.cell_at(i)),
    };
    let h = |p: &Point3<f64>| (p - goal).norm();
    let moves = moves();
    let mut g = vec![f64::INFINITY; total];
    let mut parent = vec![NO_PARENT; total];
    let mut closed = vec![false; total];
    let mut heap = BinaryHeap::new();
    g[si] = 0.0;
    parent[si] = si as u32;
    heap.push(Entry {
        f: h(start),
        index: si,
    });
    let mut expanded = 0u64;
    // Free flags of the 3 × 3 × 3 block around the voxel being expanded; off-grid is blocked.
    let mut free = [false; 27];
    let neighbour = |c: [usize; 3], o: [i64; 3]| {
        let n = [c[0] as i64 + o[0], c[1] as i64 + o[1], c[2] as i64 + o[2]];
        let inside = n.iter().zip(dims).all(|(&v, d)| v >= 0 && v < d as i64);
        inside.then(|| [n[0] as usize, n[1] as usize, n[2] as usize])
    };
    while let Some(Entry { index, .. }) = heap.pop() {
        if closed[index] {
            continue;
        }
        closed[index] = true;
        let c = grid.cell_at(index);
        let here = pos(index);
        let p = parent[index] as usize;
        if !grid.line_of_sight(&pos(p), &here) {
            // The assumed shortcut is blocked: fall back to the best expanded neighbour in sight.
            let mut best: Option<(f64, usize)> = None;
            for m in &moves {
                let Some(n) = neighbour(c, m.offset) else {
                    continue;
                };
                let ni = grid.index(n);
                if !closed[ni] {
                    continue;
                }
                let cand = g[ni] + (pos(ni) - here).norm();
                if best.is_none_or(|(b, _)| cand < b) && grid.line_of_sight(&pos(ni), &here) {
                    best = Some((cand, ni));
                }
            }
            let Some((gb, nb)) = best else {
                g[index] = f64::INFINITY;
                continue;
            };
            g[index] = gb;
            parent[index] = nb as u32;
        }
        expanded += 1;
        if index == ti {
            break;
        }
        for (k, slot) in free.iter_mut().enumerate() {
            let o = [k as i64 % 3 - 1, (k as i64 / 3) % 3 - 1, k as i64 / 9 - 1];
            *slot = neighbour(c, o).is_some_and(|n| !grid.occupied(n));
        }
        let p = parent[index] as usize;
        let (gp, from) = (g[p], pos(p));
        for m in &moves {
            if !m.touched.iter().all(|&k| free[k]) {
                continue;
            }
            let Some(n) = neighbour(c, m.offset) else {
                continue;
            };
            let ni = grid.index(n);
            if closed[ni] {
                continue;
            }
            let to = pos(ni);
            let cand = gp + (to - from).norm();
            if cand < g[ni] {
                g[ni] = cand;
                parent[ni] = p as u32;
                heap.push(Entry {
                    f: cand + h(&to),
                    index: ni,
                });
            }
        }
    }
    if !closed[ti] || !g[ti].is_finite() {
        return None;
    }
    let mut cells = vec![ti];
    while let Some(&last) = cells.last() {
        if last == si {
            break;
        }
        cells.push(parent[last] as usize);
    }
    cells.reverse();
    Some((cells, expanded))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A grid over [0, max] whose obstacle points sit on voxel centres, so inflated obstacles
    /// end exactly on voxel faces and the analytic answers below are exact.
    fn grid_with(points: &[Point3<f64>], max: Point3<f64>, voxel: f64, r_xy: f64) -> Occupancy {
        Occupancy::from_points(points, Point3::origin(), max, voxel, r_xy, 0.0).unwrap()
    }

    fn check(grid: &Occupancy, gt: &GroundTruth) {
        assert!(gt.path.windows(2).all(|w| grid.line_of_sight(&w[0], &w[1])));
        assert!((length(&gt.path) - gt.length).abs() < 1e-9);
        assert!(gt.length <= gt.search_length + 1e-9);
    }

    #[test]
    fn in_empty_space_the_path_is_the_straight_line() {
        let grid = grid_with(&[], Point3::new(10.0, 8.0, 4.0), 0.2, 0.0);
        let (s, t) = (Point3::new(0.33, 0.71, 0.5), Point3::new(9.1, 7.3, 3.7));
        let gt = plan(&grid, &s, &t).unwrap();
        check(&grid, &gt);
        assert!(gt.length - (t - s).norm() < 0.2, "{}", gt.length);
    }

    #[test]
    fn goes_around_a_wall_past_its_free_end() {
        // A wall of voxels x in [5, 5.25], y in [0, 8] over the full 2 m height.
        let wall: Vec<Point3<f64>> = (0..32)
            .flat_map(|j| {
                (0..8).map(move |k| {
                    Point3::new(5.125, j as f64 * 0.25 + 0.125, k as f64 * 0.25 + 0.125)
                })
            })
            .collect();
        let grid = grid_with(&wall, Point3::new(10.0, 10.0, 2.0), 0.25, 0.0);
        let (s, t) = (Point3::new(1.0, 1.0, 1.0), Point3::new(9.0, 1.0, 1.0));
        let gt = plan(&grid, &s, &t).unwrap();
        check(&grid, &gt);
        let (c0, c1) = (Point3::new(5.0, 8.0, 1.0), Point3::new(5.25, 8.0, 1.0));
        let ideal = (c0 - s).norm() + (c1 - c0).norm() + (t - c1).norm();
        assert!(
            gt.length >= ideal - 1e-6 && gt.length < 1.01 * ideal,
            "{} vs {ideal}",
            gt.length
        );
    }

    #[test]
    fn climbs_around_an_inflated_box_along_its_two_edges() {
        // Box voxels x in [5, 7], y in [0, 8], full height; inflated by 0.4 m to x in [4.6, 7.4],
        // y up to 8.4. Start and goal differ in height, so the legs slope along the edges.
        let voxel = 0.2;
        let at = |i: usize| i as f64 * voxel + voxel / 2.0;
        let mut points = Vec::new();
        for i in 25..35 {
            for j in 0..40 {
                for k in 0..20 {
                    points.push(Point3::new(at(i), at(j), at(k)));
                }
            }
        }
        let grid = grid_with(&points, Point3::new(12.0, 12.0, 4.0), voxel, 0.4);
        let (s, t) = (Point3::new(2.0, 3.0, 1.0), Point3::new(10.0, 3.0, 3.0));
        let gt = plan(&grid, &s, &t).unwrap();
        check(&grid, &gt);
        // Unrolled around the two vertical edges, the shortest path is one straight line.
        let (e0, e1) = (
            nalgebra::Point2::new(4.6, 8.4),
            nalgebra::Point2::new(7.4, 8.4),
        );
        let across = (e0 - s.xy()).norm() + (e1 - e0).norm() + (t.xy() - e1).norm();
        let ideal = across.hypot(t.z - s.z);
        assert!(
            gt.length >= ideal - 1e-6 && gt.length < 1.01 * ideal,
            "{} vs {ideal}",
            gt.length
        );
        assert!(gt.length < gt.search_length - 0.01, "{gt:?}");
        assert_eq!(plan(&grid, &s, &t), Some(gt));
    }

    #[test]
    fn refuses_ends_that_are_blocked_or_off_the_grid() {
        let grid = grid_with(
            &[Point3::new(1.1, 1.1, 1.1)],
            Point3::new(4.0, 4.0, 2.0),
            0.2,
            0.0,
        );
        let free = Point3::new(3.0, 3.0, 1.0);
        assert_eq!(plan(&grid, &Point3::new(1.1, 1.1, 1.1), &free), None);
        assert_eq!(plan(&grid, &free, &Point3::new(5.0, 1.0, 1.0)), None);
    }
}
