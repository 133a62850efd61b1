//! Obstacle outlines of one layer: Suzuki–Abe border following on the inflated raster, then
//! Douglas–Peucker, then pixels back to metres. Each polygon is an outer ring with its holes.

use super::border::{find_borders, Border};
use super::raster::{Grid, Window};
use crate::planner::geom::{ring_signed_area, simplify_ring, P2};

/// An obstacle region in the plane: its outline and the free pockets inside it, in metres.
#[derive(Debug, Clone, PartialEq)]
pub struct Outline {
    pub outer: Vec<P2>,
    pub holes: Vec<Vec<P2>>,
}

/// Traces and simplifies the outlines of every occupied region of `grid`.
pub fn outlines(grid: &Grid, window: &Window, epsilon: f64, min_area: f64) -> Vec<Outline> {
    let borders = find_borders(grid);
    let to_metres = |b: &Border| -> Vec<P2> {
        let ring: Vec<P2> = without_straight_runs(dedup(b.points.clone()))
            .iter()
            .map(|&[x, y]| window.point_of(f64::from(x), f64::from(y)))
            .collect();
        simplify_ring(&ring, epsilon)
    };
    // Each outer border's holes, in border order.
    let mut holes_of: Vec<Vec<&Border>> = vec![Vec::new(); borders.len()];
    for b in &borders {
        if let (true, Some(p)) = (b.hole, b.parent) {
            holes_of[p].push(b);
        }
    }
    let mut out = Vec::new();
    for (b, holes) in borders.iter().zip(&holes_of) {
        if b.hole {
            continue;
        }
        let outer = to_metres(b);
        if outer.len() < 3 || ring_signed_area(&outer).abs() < min_area {
            continue;
        }
        let holes = holes
            .iter()
            .map(|h| to_metres(h))
            .filter(|h| h.len() >= 3 && ring_signed_area(h).abs() >= min_area)
            .collect();
        out.push(Outline { outer, holes });
    }
    out
}

/// Drops consecutive repeats that border following produces on one-cell-wide features.
fn dedup<T: PartialEq>(mut ring: Vec<T>) -> Vec<T> {
    ring.dedup();
    while ring.len() > 1 && ring.first() == ring.last() {
        ring.pop();
    }
    ring
}

/// The ring without the pixels inside its straight rows and columns, but for its first:
/// Douglas–Peucker keeps the same points without them, and has far fewer to look at. Along a
/// straight run a point's distance to a segment (or to a point) is convex, so it is largest
/// at an end of the run, and where it ties there, the run's first point comes first. Only
/// rows and columns are dropped: there a tie is computed exactly, while along a diagonal
/// rounding can make an inner pixel look the farthest. The first pixel stays, as the
/// simplification starts from it, and a ring that would be left with three points or fewer
/// is kept whole, for Douglas–Peucker to judge as before.
fn without_straight_runs(ring: Vec<[i32; 2]>) -> Vec<[i32; 2]> {
    let n = ring.len();
    if n <= 3 {
        return ring;
    }
    let straight = |before: [i32; 2], here: [i32; 2], after: [i32; 2]| {
        let step = [here[0] - before[0], here[1] - before[1]];
        step == [after[0] - here[0], after[1] - here[1]] && (step[0] == 0 || step[1] == 0)
    };
    let mut corners = Vec::with_capacity(n);
    corners.push(ring[0]);
    corners.extend(
        ring.windows(3)
            .filter(|w| !straight(w[0], w[1], w[2]))
            .map(|w| w[1]),
    );
    if !straight(ring[n - 2], ring[n - 1], ring[0]) {
        corners.push(ring[n - 1]);
    }
    if corners.len() > 3 {
        corners
    } else {
        ring
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::test_clouds::xorshift;
    use proptest::prelude::*;

    /// Grids of disks (the inflation rounds every obstacle), boxes turned by any angle, and
    /// noise, over a window anywhere in the map.
    fn scene_strategy() -> impl Strategy<Value = (Grid, Window)> {
        (8usize..64, any::<u64>()).prop_map(|(cells, seed)| {
            let mut next = xorshift(seed);
            let mut unit = move || (next() % 10_000) as f64 / 10_000.0;
            let n = cells as f64;
            let mut data = vec![0u8; cells * cells];
            for _ in 0..1 + (unit() * 6.0) as usize {
                let (cx, cy, r) = (unit() * n, unit() * n, 1.0 + unit() * n / 3.0);
                let (angle, long) = (unit() * std::f64::consts::PI, unit() < 0.5);
                let (c, s) = (angle.cos(), angle.sin());
                for y in 0..cells {
                    for x in 0..cells {
                        let (dx, dy) = (x as f64 - cx, y as f64 - cy);
                        let inside = if long {
                            (dx * c + dy * s).abs() < r && (dy * c - dx * s).abs() < r / 3.0
                        } else {
                            dx * dx + dy * dy < r * r
                        };
                        data[y * cells + x] |= u8::from(inside);
                    }
                }
            }
            for cell in data.iter_mut() {
                *cell |= u8::from(unit() < 0.02);
            }
            let res = 0.15;
            let origin = P2::new(
                ((unit() - 0.3) * 400.0 / res).round() * res,
                ((unit() - 0.3) * 400.0 / res).round() * res,
            );
            let window = Window {
                origin,
                cells,
                resolution: res,
            };
            (Grid { cells, data }, window)
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(500))]
        #[test]
        fn straight_runs_leave_the_simplified_rings_as_they_were(
            (grid, window) in scene_strategy(),
            epsilon in prop::sample::select(vec![0.1, 0.2, 0.45]),
        ) {
            let in_metres = |ring: &[[i32; 2]]| -> Vec<P2> {
                ring.iter()
                    .map(|&[x, y]| window.point_of(f64::from(x), f64::from(y)))
                    .collect()
            };
            for border in find_borders(&grid) {
                let whole = dedup(border.points.clone());
                let corners = without_straight_runs(whole.clone());
                prop_assert!(corners.len() <= whole.len());
                prop_assert_eq!(
                    simplify_ring(&in_metres(&corners), epsilon),
                    simplify_ring(&in_metres(&whole), epsilon)
                );
            }
        }
    }

    #[test]
    fn a_box_keeps_its_first_pixel_and_its_corners() {
        let ring: Vec<[i32; 2]> = [
            [1, 0],
            [2, 0],
            [3, 0],
            [3, 1],
            [3, 2],
            [2, 2],
            [1, 2],
            [0, 2],
            [0, 1],
            [0, 0],
        ]
        .to_vec();
        assert_eq!(
            without_straight_runs(ring),
            vec![[1, 0], [3, 0], [3, 2], [0, 2], [0, 0]]
        );
    }
}
