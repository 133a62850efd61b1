//! Obstacle outlines of one layer: Suzuki–Abe border following on the inflated raster, then
//! Douglas–Peucker, then pixels back to metres. Each polygon is an outer ring with its holes.

use super::raster::{Grid, Window};
use crate::planner::geom::{ring_signed_area, simplify_ring, P2};
use imageproc::contours::{find_contours, BorderType};
use imageproc::image::GrayImage;

/// An obstacle region in the plane: its outline and the free pockets inside it, in metres.
#[derive(Debug, Clone, PartialEq)]
pub struct Outline {
    pub outer: Vec<P2>,
    pub holes: Vec<Vec<P2>>,
}

/// Traces and simplifies the outlines of every occupied region of `grid`.
pub fn outlines(grid: &Grid, window: &Window, epsilon: f64, min_area: f64) -> Vec<Outline> {
    let side = grid.cells as u32;
    let image = GrayImage::from_fn(side, side, |x, y| {
        imageproc::image::Luma([if grid.get(x as usize, y as usize) {
            255
        } else {
            0
        }])
    });
    let contours = find_contours::<i32>(&image);
    let to_metres = |c: &imageproc::contours::Contour<i32>| -> Vec<P2> {
        let ring: Vec<P2> = c
            .points
            .iter()
            .map(|p| window.point_of(f64::from(p.x), f64::from(p.y)))
            .collect();
        simplify_ring(&dedup(ring), epsilon)
    };
    let mut out = Vec::new();
    for (i, c) in contours.iter().enumerate() {
        if c.border_type != BorderType::Outer {
            continue;
        }
        let outer = to_metres(c);
        if outer.len() < 3 || ring_signed_area(&outer).abs() < min_area {
            continue;
        }
        let holes = contours
            .iter()
            .filter(|h| h.border_type == BorderType::Hole && h.parent == Some(i))
            .map(to_metres)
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
