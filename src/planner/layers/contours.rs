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
        let ring: Vec<P2> = b
            .points
            .iter()
            .map(|&[x, y]| window.point_of(f64::from(x), f64::from(y)))
            .collect();
        simplify_ring(&dedup(ring), epsilon)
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
fn dedup(mut ring: Vec<P2>) -> Vec<P2> {
    ring.dedup();
    while ring.len() > 1 && ring.first() == ring.last() {
        ring.pop();
    }
    ring
}
