//! Tightening of an any-angle path by local moves: waypoints slide off voxel centres to shorter
//! positions and drop out once their neighbours see each other, every segment keeping line of sight.

use super::grid::Occupancy;
use nalgebra::{Point3, Vector3};

/// A round that shortens the path by less than this (metres) ends the tightening.
const MIN_GAIN: f64 = 1e-3;
/// The smallest slide tried (metres): well below the gain that counts.
const MIN_STEP: f64 = 1e-4;
/// A bound on rounds, so a path that keeps creeping by just over `MIN_GAIN` still ends.
const MAX_ROUNDS: usize = 500;

pub fn length(path: &[Point3<f64>]) -> f64 {
    path.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
}

/// Shortens `path` (whose segments all have line of sight) until a round gains under a
/// millimetre; the result's segments keep line of sight and it is never longer.
pub fn tighten(grid: &Occupancy, path: Vec<Point3<f64>>) -> Vec<Point3<f64>> {
    let mut path = pull(grid, &path);
    // Once sliding stalls, a midpoint on every segment lets a new bend form where a segment
    // pressed against an edge it had no waypoint at; the round after that decides whether to stop.
    let mut subdivided = false;
    for _ in 0..MAX_ROUNDS {
        let before = length(&path);
        for i in 1..path.len().saturating_sub(1) {
            path[i] = slide(grid, &path[i - 1], path[i], &path[i + 1]);
        }
        path = pull(grid, &path);
        if before - length(&path) >= MIN_GAIN {
            subdivided = false;
        } else if subdivided {
            break;
        } else {
            path = subdivide(&path);
            subdivided = true;
        }
    }
    pull(grid, &path)
}

/// From each kept point, jump to the farthest later point still in line of sight.
pub fn pull(grid: &Occupancy, raw: &[Point3<f64>]) -> Vec<Point3<f64>> {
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

fn subdivide(path: &[Point3<f64>]) -> Vec<Point3<f64>> {
    let mut out = Vec::with_capacity(path.len() * 2);
    for w in path.windows(2) {
        out.push(w[0]);
        out.push(nalgebra::center(&w[0], &w[1]));
    }
    out.extend(path.last());
    out
}

/// Moves the waypoint `p` between `a` and `b` to where the two legs are shorter and still in
/// sight, trying the steepest descent first, then its projections on the axis planes and axes:
/// blocked voxels have axis-aligned faces and edges, so those are the ways a waypoint pressed
/// against them can still slide.
fn slide(grid: &Occupancy, a: &Point3<f64>, mut p: Point3<f64>, b: &Point3<f64>) -> Point3<f64> {
    let legs = |q: &Point3<f64>| (a - q).norm() + (b - q).norm();
    let unit = |v: Vector3<f64>| v.try_normalize(1e-12).unwrap_or_else(Vector3::zeros);
    let masks: [[f64; 3]; 7] = [
        [1.0, 1.0, 1.0],
        [0.0, 1.0, 1.0],
        [1.0, 0.0, 1.0],
        [1.0, 1.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
    ];
    for mask in masks {
        let descent = unit(a - p) + unit(b - p);
        let dir = unit(descent.component_mul(&Vector3::from(mask)));
        if dir == Vector3::zeros() {
            continue;
        }
        // The distance to the chord sets the scale of a useful step.
        let chord = b - a;
        let along = chord.dot(&(p - a)) / chord.norm_squared().max(1e-24);
        let reach = (p - (a + chord * along.clamp(0.0, 1.0)))
            .norm()
            .max(MIN_STEP);
        let ok = |q: &Point3<f64>, current: f64| {
            legs(q) < current - 1e-9 && grid.line_of_sight(a, q) && grid.line_of_sight(q, b)
        };
        let mut step = reach;
        while step >= MIN_STEP && !ok(&(p + dir * step), legs(&p)) {
            step /= 2.0;
        }
        if step < MIN_STEP {
            continue;
        }
        // The legs are convex along the line: keep doubling while that still pays.
        let mut q = p + dir * step;
        while ok(&(q + dir * step), legs(&q)) {
            q += dir * step;
            step *= 2.0;
        }
        p = q;
    }
    p
}
