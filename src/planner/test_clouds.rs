//! Point clouds of simple shapes for the planner's unit tests.

use nalgebra::Point3;

/// Points on the four walls of a box from z0 to z1, spaced `step`.
pub fn box_cloud(min: [f64; 3], max: [f64; 3], step: f64) -> Vec<Point3<f64>> {
    let mut pts = Vec::new();
    let count = |a: f64, b: f64| ((b - a) / step).round() as usize;
    for iz in 0..=count(min[2], max[2]) {
        let z = min[2] + iz as f64 * step;
        for ix in 0..=count(min[0], max[0]) {
            let x = min[0] + ix as f64 * step;
            pts.push(Point3::new(x, min[1], z));
            pts.push(Point3::new(x, max[1], z));
        }
        for iy in 0..=count(min[1], max[1]) {
            let y = min[1] + iy as f64 * step;
            pts.push(Point3::new(min[0], y, z));
            pts.push(Point3::new(max[0], y, z));
        }
    }
    pts
}

/// Boxes of four heights in rows, so that flights climb between layers and tall boxes hide
/// one another, and two long walls of two heights across the rows.
pub fn boxes_in_rows() -> Vec<Point3<f64>> {
    let mut cloud = Vec::new();
    for i in 0..4 {
        for j in 0..3 {
            let (x, y) = (3.0 + 5.0 * f64::from(i), -6.0 + 5.0 * f64::from(j));
            let top = 0.8 + 0.9 * f64::from((i + 2 * j) % 4);
            cloud.extend(box_cloud([x, y, 0.0], [x + 2.0, y + 1.5, top], 0.1));
        }
    }
    cloud.extend(box_cloud([2.0, -1.2, 0.0], [12.0, -0.9, 3.2], 0.1));
    cloud.extend(box_cloud([9.0, 3.8, 0.0], [22.0, 4.1, 1.9], 0.1));
    cloud
}

/// A xorshift generator for test inputs: the same numbers from the same seed, no crate.
pub fn xorshift(seed: u64) -> impl FnMut() -> u64 {
    let mut state = seed | 1;
    move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    }
}
