//! Exact line of sight on the occupancy grid: a segment is clear only when it touches no
//! blocked voxel, not even at an edge or a corner, and never leaves the grid.

use super::grid::{Occupancy, BLOCK};
use nalgebra::{Point3, Vector3};

/// How near (in cells) a segment may pass a cell before it counts as touching it: far above
/// rounding error, far below anything that changes a path.
const TOUCH: f64 = 1e-9;

/// An Amanatides–Woo walk of the segment from `from` along `d` (both in cell units), cut into
/// pieces at every cell boundary it crosses. `blocked(t0, t1, ranges)` is asked about each
/// piece with the inclusive cell range per axis that the piece meets; true when one said so.
fn any_piece(
    from: Vector3<f64>,
    d: Vector3<f64>,
    mut blocked: impl FnMut(f64, f64, [[i64; 2]; 3]) -> bool,
) -> bool {
    let mut cell = [0i64; 3];
    // The next boundary each axis crosses, and when; recomputed from the boundary rather than
    // accumulated, so long segments do not drift past the touching tolerance.
    let mut t_next = [f64::INFINITY; 3];
    for k in 0..3 {
        let c = from[k].floor();
        cell[k] = c as i64;
        if d[k] != 0.0 {
            t_next[k] = (c + if d[k] > 0.0 { 1.0 } else { 0.0 } - from[k]) / d[k];
        }
    }
    let (mut t, mut p) = (0.0, from);
    // The axis whose boundary the current piece starts on: the cell behind it was the last one.
    let mut entered: Option<usize> = None;
    loop {
        let k = (0..3).fold(0, |m, j| if t_next[j] < t_next[m] { j } else { m });
        let t_end = t_next[k].min(1.0);
        let q = from + d * t_end;
        let leaves = (t_end < 1.0).then_some(k);
        // A piece also meets the cells beside any face it runs along, except across the faces
        // it enters and leaves by: those cells are the previous and the next piece's own.
        let range = |j: usize| {
            let c = cell[j];
            let (lo, hi) = (p[j].min(q[j]), p[j].max(q[j]));
            let (back, ahead) = match (d[j] > 0.0, entered == Some(j), leaves == Some(j)) {
                (true, e, l) => (!e, !l),
                (false, e, l) => (!l, !e),
            };
            let below = back && lo - (c as f64) < TOUCH;
            let above = ahead && (c + 1) as f64 - hi < TOUCH;
            [c - below as i64, c + above as i64]
        };
        if blocked(t, t_end, [range(0), range(1), range(2)]) {
            return true;
        }
        if t_end >= 1.0 {
            return false;
        }
        // Ties between axes come out as a zero-length piece at the shared edge or corner.
        let step = d[k].signum();
        cell[k] += step as i64;
        let boundary = cell[k] as f64 + if step > 0.0 { 1.0 } else { 0.0 };
        t_next[k] = (boundary - from[k]) / d[k];
        (t, p, entered) = (t_end, q, Some(k));
    }
}

fn any_cell(r: [[i64; 2]; 3], mut hit: impl FnMut([i64; 3]) -> bool) -> bool {
    (r[2][0]..=r[2][1])
        .any(|z| (r[1][0]..=r[1][1]).any(|y| (r[0][0]..=r[0][1]).any(|x| hit([x, y, z]))))
}

impl Occupancy {
    /// Whether the closed segment between two points touches no occupied voxel. Blocks with
    /// nothing to touch are crossed whole; the voxel walk runs only through the others.
    pub fn line_of_sight(&self, a: &Point3<f64>, b: &Point3<f64>) -> bool {
        let from = (a - self.origin) / self.voxel;
        let d = (b - a) / self.voxel;
        let size = BLOCK as f64;
        !any_piece(from / size, d / size, |t0, t1, r| {
            any_cell(r, |c| self.block_busy(c)) && self.voxels_blocked(from + d * t0, d * (t1 - t0))
        })
    }

    fn voxels_blocked(&self, from: Vector3<f64>, d: Vector3<f64>) -> bool {
        let free = |c: [i64; 3]| {
            c.iter()
                .zip(self.dims)
                .all(|(&v, n)| v >= 0 && (v as usize) < n)
                && !self.occupied(c.map(|v| v as usize))
        };
        any_piece(from, d, |_, _, r| any_cell(r, |c| !free(c)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::baseline::Occupancy;
    use rand::{Rng, SeedableRng};

    /// A grid of 1 m voxels from the origin with the given voxels blocked.
    fn blocks(dims: [usize; 3], blocked: &[[usize; 3]]) -> Occupancy {
        let points: Vec<Point3<f64>> = blocked
            .iter()
            .map(|c| Point3::new(c[0] as f64 + 0.5, c[1] as f64 + 0.5, c[2] as f64 + 0.5))
            .collect();
        let max = Point3::new(dims[0] as f64, dims[1] as f64, dims[2] as f64);
        Occupancy::from_points(&points, Point3::origin(), max, 1.0, 0.0, 0.0).unwrap()
    }

    #[test]
    fn touching_an_edge_or_a_corner_is_blocked() {
        let g = blocks([3, 3, 3], &[[1, 0, 0]]);
        let p = Point3::new;
        // Through the edge x = 1, y = 1 of the blocked voxel.
        assert!(!g.line_of_sight(&p(0.5, 0.5, 0.5), &p(1.5, 1.5, 0.5)));
        // Through its corner (1, 1, 1).
        assert!(!g.line_of_sight(&p(0.5, 0.5, 0.5), &p(1.5, 1.5, 1.5)));
        // Along its top face, and along one of its edges.
        assert!(!g.line_of_sight(&p(0.2, 0.5, 1.0), &p(2.8, 0.5, 1.0)));
        assert!(!g.line_of_sight(&p(1.0, 1.0, 2.5), &p(1.0, 1.0, 0.2)));
        // A hair above the face is free; so is a point in the next row, and a point on its own.
        assert!(g.line_of_sight(&p(0.2, 0.5, 1.001), &p(2.8, 0.5, 1.001)));
        assert!(g.line_of_sight(&p(0.5, 1.5, 0.5), &p(2.5, 1.5, 0.5)));
        assert!(g.line_of_sight(&p(0.5, 2.5, 0.5), &p(0.5, 2.5, 0.5)));
        // Leaving the grid, or touching its outer face, is blocked.
        assert!(!g.line_of_sight(&p(0.5, 2.5, 0.5), &p(0.5, 3.5, 0.5)));
        assert!(!g.line_of_sight(&p(0.5, 2.5, 0.5), &p(0.5, 3.0, 0.5)));
    }

    /// `count` voxels drawn inside a grid of `dims`.
    fn random_voxels(rng: &mut impl Rng, count: usize, dims: [usize; 3]) -> Vec<[usize; 3]> {
        (0..count)
            .map(|_| dims.map(|d| rng.random_range(0..d)))
            .collect()
    }

    #[test]
    fn a_clear_segment_has_no_blocked_voxel_on_it() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let blocked = random_voxels(&mut rng, 60, [8, 8, 4]);
        let g = blocks([8, 8, 4], &blocked);
        let mut clear = 0;
        for _ in 0..2000 {
            let mut point = || {
                Point3::new(
                    rng.random_range(0.0..8.0),
                    rng.random_range(0.0..8.0),
                    rng.random_range(0.0..4.0),
                )
            };
            let (a, b) = (point(), point());
            if !g.line_of_sight(&a, &b) {
                continue;
            }
            clear += 1;
            for k in 0..=4000 {
                let q = a + (b - a) * (k as f64 / 4000.0);
                assert!(
                    g.cell_of(&q).is_some_and(|c| !g.occupied(c)),
                    "{a} {b} at {q}"
                );
            }
        }
        assert!(clear > 100, "only {clear} clear segments");
    }

    #[test]
    fn striding_over_clear_blocks_changes_no_answer() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let blocked = random_voxels(&mut rng, 40, [30, 30, 13]);
        let g = blocks([30, 30, 13], &blocked);
        let (mut clear, mut hit) = (0, 0);
        for _ in 0..3000 {
            let mut point = || {
                Point3::new(
                    rng.random_range(-0.5..30.5),
                    rng.random_range(-0.5..30.5),
                    rng.random_range(-0.5..13.5),
                )
            };
            let (a, b) = (point(), point());
            let walked = !g.voxels_blocked(a.coords, b - a);
            assert_eq!(g.line_of_sight(&a, &b), walked, "{a} {b}");
            if walked {
                clear += 1;
            } else {
                hit += 1;
            }
        }
        assert!(clear > 100 && hit > 100, "{clear} clear, {hit} blocked");
    }
}
