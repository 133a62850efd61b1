//! A 45 × 20 m outdoor space whose middle holds a U-shaped dead-end opening towards the
//! start, with the goal side behind its closed end; hedges narrow the ways round it, low
//! mounds (terrain a planner should fly over), a shed and trees fill the two ends.
//!
//! The start is at the west end (x ≈ 3, y = 10) and the natural goal at x ≈ 40, y = 10:
//! the straight line between them runs into the U.

use super::{Builder, Rect};

pub const LENGTH: f64 = 45.0;
pub const WIDTH: f64 = 20.0;
const WALL_HEIGHT: f64 = 6.0;

pub(super) fn generate(b: &mut Builder) {
    b.slab(Rect::new([0.0, 0.0], [LENGTH, WIDTH]), &[], -0.3, 0.0);
    // The U: arms along x at y = 5 and y = 15, closed at x = 30.
    let arm = Rect::new([14.0, 0.0], [30.0, WALL_HEIGHT]);
    b.wall(true, 5.0, 0.4, arm, &[]);
    b.wall(true, 15.0, 0.4, arm, &[]);
    b.wall(
        false,
        30.0,
        0.4,
        Rect::new([4.8, 0.0], [15.2, WALL_HEIGHT]),
        &[],
    );
    // Hedges that make the way round the U narrow.
    b.cuboid([20.0, 0.0, 0.0], [21.0, 2.0, 1.4]);
    b.cuboid([24.0, 18.2, 0.0], [25.0, 20.0, 1.4]);
    // A shed beyond the U, near the goal side.
    b.standing([38.0, 3.0], 0.0, [4.0, 3.0, 2.6], 0.1);
    // Mounds on the approach and the far side.
    b.ramp([6.0, 10.0, 0.0], [10.0, 10.0, 1.2], 4.0, 1.2);
    b.cuboid([10.0, 8.0, 0.0], [12.0, 12.0, 1.2]);
    b.ramp([34.0, 15.0, 0.0], [37.0, 15.0, 0.8], 4.0, 0.8);
    let mut placed: Vec<[f64; 2]> = Vec::new();
    for _ in 0..1000 {
        if placed.len() == 18 {
            break;
        }
        let at = [
            b.rng.between(1.0, LENGTH - 1.0),
            b.rng.between(0.8, WIDTH - 0.8),
        ];
        let blocked = |p: &[f64; 2]| (p[0] - at[0]).hypot(p[1] - at[1]) < 3.0;
        // No trees beside the U either: the ways round it are narrowed by hedges alone.
        let in_u = (12.0..32.0).contains(&at[0]);
        // Keep the approach to the U's mouth and the goal side clear.
        let near_line = (6.5..13.5).contains(&at[1]);
        let on_path = near_line && (at[0] < 14.0 || at[0] > 34.0);
        if in_u || on_path || placed.iter().any(blocked) {
            continue;
        }
        tree(b, at);
        placed.push(at);
    }
}

/// A trunk and a crown.
fn tree(b: &mut Builder, at: [f64; 2]) {
    let height = b.rng.between(3.0, 7.0);
    let crown = b.rng.between(0.8, 1.6);
    b.upright(at, 0.15, 0.0, height - crown);
    b.upright(at, crown, height - 2.0 * crown, height);
}
