//! A 20 × 15 m lab room under a 3 m ceiling, cluttered the way the paper's depth-camera
//! lab is: benches in rows, shelving along the walls, chairs, crates on the floor, a
//! pillar, a cable tray and hanging lamps; two doors in the walls.

use super::{Builder, Rect};

const LENGTH: f64 = 20.0;
const WIDTH: f64 = 15.0;
const HEIGHT: f64 = 3.0;
const WALL: f64 = 0.2;

pub(super) fn generate(b: &mut Builder) {
    let room = Rect::new([0.0, 0.0], [LENGTH, WIDTH]);
    b.slab(room, &[], -0.2, 0.0);
    b.slab(room, &[], HEIGHT, HEIGHT + 0.2);
    let door = |at: f64| Rect::new([at, 0.0], [at + 1.0, 2.1]);
    for (along_x, at, length, doors) in [
        (true, WALL / 2.0, LENGTH, vec![door(3.0)]),
        (true, WIDTH - WALL / 2.0, LENGTH, vec![]),
        (false, WALL / 2.0, WIDTH, vec![]),
        (false, LENGTH - WALL / 2.0, WIDTH, vec![door(10.0)]),
    ] {
        b.wall(
            along_x,
            at,
            WALL,
            Rect::new([0.0, 0.0], [length, HEIGHT]),
            &doors,
        );
    }
    // Benches in three rows, leaving a central aisle along x at y 6..9.
    for &y in &[3.2, 10.5, 12.6] {
        let mut x = 2.5;
        while x < LENGTH - 3.0 {
            if b.rng.chance(0.85) {
                bench(b, [x, y]);
            }
            x += b.rng.between(2.4, 3.2);
        }
    }
    for n in 0..7 {
        shelf(b, [1.5 + n as f64 * 2.6, WIDTH - WALL - 0.25]);
    }
    for n in 0..3 {
        shelf_along_y(b, [LENGTH - WALL - 0.25, 3.0 + n as f64 * 2.2]);
    }
    for _ in 0..14 {
        let at = [
            b.rng.between(1.0, LENGTH - 1.0),
            b.rng.between(1.0, WIDTH - 1.5),
        ];
        if (6.0..9.0).contains(&at[1]) && b.rng.chance(0.7) {
            continue; // mostly keep the aisle open
        }
        chair(b, at);
    }
    for _ in 0..10 {
        let size = [
            b.rng.between(0.4, 1.2),
            b.rng.between(0.4, 1.0),
            b.rng.between(0.3, 1.1),
        ];
        let at = [b.rng.between(1.0, LENGTH - 1.0), b.rng.between(0.8, 5.5)];
        let yaw = b.rng.between(-0.4, 0.4);
        b.standing(at, 0.0, size, yaw);
    }
    b.cuboid([9.7, 7.2, 0.0], [10.3, 7.8, HEIGHT]);
    // Cable tray along the room and lamps hanging over the benches.
    b.cuboid([0.5, 5.0, 2.6], [LENGTH - 0.5, 5.4, 2.7]);
    for n in 0..6 {
        let x = 2.5 + n as f64 * 3.0;
        for y in [3.6, 11.5] {
            b.upright([x, y], 0.01, 2.2, HEIGHT);
            b.cuboid([x - 0.6, y - 0.1, 2.1], [x + 0.6, y + 0.1, 2.2]);
        }
    }
}

/// A 1.8 × 0.8 m bench: top at 0.9 m on four legs, a shelf near the floor.
fn bench(b: &mut Builder, [x, y]: [f64; 2]) {
    b.cuboid([x, y, 0.86], [x + 1.8, y + 0.8, 0.9]);
    b.cuboid([x + 0.05, y + 0.05, 0.15], [x + 1.75, y + 0.75, 0.18]);
    for (dx, dy) in [(0.0, 0.0), (1.75, 0.0), (0.0, 0.75), (1.75, 0.75)] {
        b.cuboid([x + dx, y + dy, 0.0], [x + dx + 0.05, y + dy + 0.05, 0.86]);
    }
    if b.rng.chance(0.6) {
        // Something on it: a monitor or an instrument.
        let at = [x + b.rng.between(0.4, 1.4), y + 0.4];
        let size = [b.rng.between(0.3, 0.6), 0.3, b.rng.between(0.2, 0.5)];
        b.standing(at, 0.9, size, 0.0);
    }
}

/// An open shelving unit 1 m wide against a wall along x: sides, back and five boards.
fn shelf(b: &mut Builder, [x, y]: [f64; 2]) {
    b.cuboid([x - 0.5, y - 0.2, 0.0], [x - 0.47, y + 0.2, 2.0]);
    b.cuboid([x + 0.47, y - 0.2, 0.0], [x + 0.5, y + 0.2, 2.0]);
    b.cuboid([x - 0.5, y + 0.18, 0.0], [x + 0.5, y + 0.2, 2.0]);
    for n in 0..5 {
        let z = 0.1 + n as f64 * 0.45;
        b.cuboid([x - 0.47, y - 0.2, z], [x + 0.47, y + 0.18, z + 0.02]);
    }
}

/// The same unit against a wall along y, as a single block with its shelves filled.
fn shelf_along_y(b: &mut Builder, [x, y]: [f64; 2]) {
    b.cuboid([x - 0.2, y - 0.5, 0.0], [x + 0.2, y + 0.5, 2.0]);
}

/// A seat and a back rest, turned any way.
fn chair(b: &mut Builder, at: [f64; 2]) {
    let yaw = b.rng.between(-3.1, 3.1);
    b.standing(at, 0.0, [0.45, 0.45, 0.47], yaw);
    let back = [at[0] - 0.2 * yaw.cos(), at[1] - 0.2 * yaw.sin()];
    b.standing(back, 0.47, [0.05, 0.45, 0.45], yaw);
}
