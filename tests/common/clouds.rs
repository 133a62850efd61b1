//! Synthetic point clouds with known answers: the surfaces a LiDAR would see of boxes and
//! walls, sampled on a regular grid.

use nalgebra::Point3;

/// The four side faces and the top of an axis-aligned box, every `step` metres.
pub fn box_surface(min: [f64; 3], max: [f64; 3], step: f64) -> Vec<Point3<f64>> {
    let steps = |a: f64, b: f64| ((b - a) / step).round().max(1.0) as usize;
    let along = |a: f64, b: f64| {
        let n = steps(a, b);
        (0..=n).map(move |i| a + (b - a) * i as f64 / n as f64)
    };
    let mut pts = Vec::new();
    for z in along(min[2], max[2]) {
        for x in along(min[0], max[0]) {
            pts.push(Point3::new(x, min[1], z));
            pts.push(Point3::new(x, max[1], z));
        }
        for y in along(min[1], max[1]) {
            pts.push(Point3::new(min[0], y, z));
            pts.push(Point3::new(max[0], y, z));
        }
    }
    for x in along(min[0], max[0]) {
        for y in along(min[1], max[1]) {
            pts.push(Point3::new(x, y, max[2]));
        }
    }
    pts
}

/// A solid block with a square courtyard through it, filled every `step` metres (as a map
/// accumulated from many views would be).
pub fn courtyard_block(
    min: [f64; 3],
    max: [f64; 3],
    hole_min: [f64; 2],
    hole_max: [f64; 2],
    step: f64,
) -> Vec<Point3<f64>> {
    let n = |a: f64, b: f64| ((b - a) / step).round() as usize;
    let mut pts = Vec::new();
    for iz in 0..=n(min[2], max[2]) {
        for iy in 0..=n(min[1], max[1]) {
            for ix in 0..=n(min[0], max[0]) {
                let p = Point3::new(
                    min[0] + ix as f64 * step,
                    min[1] + iy as f64 * step,
                    min[2] + iz as f64 * step,
                );
                let in_hole = p.x > hole_min[0]
                    && p.x < hole_max[0]
                    && p.y > hole_min[1]
                    && p.y < hole_max[1];
                if !in_hole {
                    pts.push(p);
                }
            }
        }
    }
    pts
}
