//! An outdoor plant of 300 × 300 m cut by a road grid into nine blocks. Each block has a
//! main use — halls of varied height with roof units, a tank farm inside a bund wall, or a
//! container yard — and is filled up with sheds, silos, cooling towers and small tanks;
//! pipe racks on portal frames line the blocks, chimneys rise among them, and enclosed
//! bridges on towers cross the roads.
//!
//! Racks clear 4.5 m and bridges 8 m or more, so a drone can pass under them or over them.

use super::{Builder, Rect};

const SIZE: f64 = 300.0;
const ROAD: f64 = 14.0;
/// Road centre lines, both ways.
const ROADS: [f64; 2] = [100.0, 200.0];
/// Space left between neighbouring structures of a block.
const GAP: f64 = 4.0;

pub(super) fn generate(b: &mut Builder) {
    b.slab(Rect::new([0.0, 0.0], [SIZE, SIZE]), &[], -0.5, 0.0);
    let edges = [0.0, ROADS[0], ROADS[1], SIZE];
    let margin = |e: f64| {
        if e == 0.0 || e == SIZE {
            6.0
        } else {
            ROAD / 2.0 + 3.0
        }
    };
    for i in 0..3 {
        for j in 0..3 {
            let block = Rect::new(
                [edges[i] + margin(edges[i]), edges[j] + margin(edges[j])],
                [
                    edges[i + 1] - margin(edges[i + 1]),
                    edges[j + 1] - margin(edges[j + 1]),
                ],
            );
            let mut site = Site {
                block,
                taken: Vec::new(),
            };
            let along_x = b.rng.chance(0.5);
            pipe_rack(b, &mut site, along_x);
            match b.rng.below(4) {
                0 | 1 => halls(b, &mut site),
                2 => tank_farm(b, &mut site),
                _ => container_yard(b, &mut site),
            }
            fill(b, &mut site);
        }
    }
    bridges(b);
    street_lights(b);
}

/// A block and the footprints already used in it.
struct Site {
    block: Rect,
    taken: Vec<Rect>,
}

impl Site {
    /// A free spot for a footprint of `size`, tried at a few seeded places.
    fn find(&mut self, b: &mut Builder, size: [f64; 2]) -> Option<Rect> {
        for _ in 0..20 {
            let lo = [
                b.rng.between(self.block.lo[0], self.block.hi[0] - size[0]),
                b.rng.between(self.block.lo[1], self.block.hi[1] - size[1]),
            ];
            let spot = Rect::new(lo, [lo[0] + size[0], lo[1] + size[1]]);
            if !self.taken.iter().any(|t| t.overlaps(&spot.grown(GAP))) {
                self.taken.push(spot);
                return Some(spot);
            }
        }
        None
    }
}

fn centre(r: &Rect) -> [f64; 2] {
    [(r.lo[0] + r.hi[0]) / 2.0, (r.lo[1] + r.hi[1]) / 2.0]
}

/// Two or three halls with roof units, some with a lower annex.
fn halls(b: &mut Builder, site: &mut Site) {
    for _ in 0..2 + b.rng.below(2) {
        let size = [b.rng.between(18.0, 45.0), b.rng.between(20.0, 50.0)];
        let Some(spot) = site.find(b, size) else {
            continue;
        };
        let height = b.rng.between(6.0, 30.0);
        b.cuboid(
            [spot.lo[0], spot.lo[1], 0.0],
            [spot.hi[0], spot.hi[1], height],
        );
        for _ in 0..b.rng.below(5) {
            let unit = [
                b.rng.between(2.0, 5.0),
                b.rng.between(2.0, 5.0),
                b.rng.between(1.5, 3.0),
            ];
            let at = [
                b.rng.between(spot.lo[0] + 3.0, spot.hi[0] - 3.0),
                b.rng.between(spot.lo[1] + 3.0, spot.hi[1] - 3.0),
            ];
            b.standing(at, height, unit, 0.0);
        }
        if b.rng.chance(0.5) {
            let annex = [size[0] * 0.5, 8.0];
            if let Some(spot) = site.find(b, annex) {
                let z = (height * 0.4).max(4.0);
                b.cuboid([spot.lo[0], spot.lo[1], 0.0], [spot.hi[0], spot.hi[1], z]);
            }
        }
    }
}

/// A grid of tanks inside a low bund wall, in one corner of the block.
fn tank_farm(b: &mut Builder, site: &mut Site) {
    let (nx, ny) = (2 + b.rng.below(2), 2 + b.rng.below(2));
    let cell = b.rng.between(14.0, 20.0);
    let Some(bund) = site.find(b, [nx as f64 * cell, ny as f64 * cell]) else {
        return;
    };
    for i in 0..nx {
        for j in 0..ny {
            let at = [
                bund.lo[0] + (i as f64 + 0.5) * cell,
                bund.lo[1] + (j as f64 + 0.5) * cell,
            ];
            let radius = b.rng.between(3.5, cell / 2.0 - 1.5);
            let height = b.rng.between(8.0, 20.0);
            b.upright(at, radius, 0.0, height);
        }
    }
    let z = [0.0, 1.2];
    for (along_x, at, lo, hi) in [
        (true, bund.lo[1], bund.lo[0], bund.hi[0]),
        (true, bund.hi[1], bund.lo[0], bund.hi[0]),
        (false, bund.lo[0], bund.lo[1], bund.hi[1]),
        (false, bund.hi[0], bund.lo[1], bund.hi[1]),
    ] {
        b.wall(along_x, at, 0.3, Rect::new([lo, z[0]], [hi, z[1]]), &[]);
    }
}

/// Rows of shipping containers stacked up to three high, in pairs with lanes between.
fn container_yard(b: &mut Builder, site: &mut Site) {
    const LENGTH: f64 = 12.2;
    const WIDTH: f64 = 2.44;
    const HEIGHT: f64 = 2.6;
    let columns = 2 + b.rng.below(3);
    let pairs = 3 + b.rng.below(4);
    let pitch = 2.0 * WIDTH + 0.4 + 9.0;
    let size = [columns as f64 * (LENGTH + 0.6), pairs as f64 * pitch];
    let Some(yard) = site.find(b, size) else {
        return;
    };
    for pair in 0..pairs {
        for row in 0..2 {
            let y = yard.lo[1] + pair as f64 * pitch + row as f64 * (WIDTH + 0.4);
            for column in 0..columns {
                let x = yard.lo[0] + column as f64 * (LENGTH + 0.6);
                for level in 0..b.rng.below(4) {
                    let z = level as f64 * HEIGHT;
                    b.cuboid([x, y, z], [x + LENGTH, y + WIDTH, z + HEIGHT]);
                }
            }
        }
    }
}

/// Fills the rest of the block: sheds, silos, cooling towers, small tanks, a chimney.
fn fill(b: &mut Builder, site: &mut Site) {
    for _ in 0..14 + b.rng.below(10) {
        match b.rng.below(10) {
            0..=3 => {
                let size = [b.rng.between(5.0, 14.0), b.rng.between(5.0, 12.0)];
                if let Some(spot) = site.find(b, size) {
                    let height = b.rng.between(3.0, 9.0);
                    b.cuboid(
                        [spot.lo[0], spot.lo[1], 0.0],
                        [spot.hi[0], spot.hi[1], height],
                    );
                }
            }
            4..=6 => {
                let radius = b.rng.between(1.5, 3.5);
                if let Some(spot) = site.find(b, [2.0 * radius; 2]) {
                    let height = b.rng.between(6.0, 25.0);
                    b.upright(centre(&spot), radius, 0.0, height);
                }
            }
            7 | 8 => {
                let radius = b.rng.between(4.0, 7.0);
                if let Some(spot) = site.find(b, [2.0 * radius; 2]) {
                    let height = b.rng.between(10.0, 16.0);
                    b.upright(centre(&spot), radius, 0.0, height);
                }
            }
            _ => {
                if let Some(spot) = site.find(b, [3.2, 3.2]) {
                    let height = b.rng.between(30.0, 45.0);
                    b.upright(centre(&spot), 1.6, 0.0, height);
                }
            }
        }
    }
}

/// Portal frames every 6 m carrying pipes from 4.8 m up, along the block's north edge
/// (`along_x`) or its west edge.
fn pipe_rack(b: &mut Builder, site: &mut Site, along_x: bool) {
    let block = site.block;
    let (start, end, side) = if along_x {
        (block.lo[0], block.hi[0], block.hi[1] - 2.5)
    } else {
        (block.lo[1], block.hi[1], block.lo[0] + 2.5)
    };
    let at = |along: f64, across: f64| {
        if along_x {
            [along, side + across]
        } else {
            [side + across, along]
        }
    };
    let (a, c) = (at(start, -2.5), at(end, 2.5));
    site.taken.push(Rect::new(
        [a[0].min(c[0]), a[1].min(c[1])],
        [a[0].max(c[0]), a[1].max(c[1])],
    ));
    let mut s = start;
    while s <= end {
        for across in [-2.0, 2.0] {
            b.standing(at(s, across), 0.0, [0.4, 0.4, 6.5], 0.0);
        }
        for z in [4.5, 6.1] {
            let (a, c) = (at(s, -2.2), at(s, 2.2));
            b.cuboid(
                [a[0].min(c[0]) - 0.15, a[1].min(c[1]) - 0.15, z],
                [a[0].max(c[0]) + 0.15, a[1].max(c[1]) + 0.15, z + 0.3],
            );
        }
        s += 6.0;
    }
    let pipes = 2 + b.rng.below(3);
    for p in 0..pipes {
        let across = -1.5 + p as f64 * 3.0 / pipes as f64;
        let radius = b.rng.between(0.12, 0.4);
        let z = 4.8 + radius;
        // Pipes in 12 m lengths: one 90 m triangle would sit in every BVH node it crosses.
        let mut s = start;
        while s < end {
            let next = (s + super::TILE).min(end);
            let (a, c) = (at(s, across), at(next, across));
            b.pipe([a[0], a[1], z], [c[0], c[1], z], radius);
            s = next;
        }
    }
}

/// Enclosed bridges across the roads, on towers, at 8 to 16 m.
fn bridges(b: &mut Builder) {
    for &road in &ROADS {
        for along in [50.0, 150.0, 250.0] {
            if !b.rng.chance(0.6) {
                continue;
            }
            let z = b.rng.between(8.0, 16.0);
            let half = ROAD / 2.0 + 5.0;
            let deck_along_x = b.rng.chance(0.5);
            let (lo, hi) = if deck_along_x {
                (
                    [road - half, along - 1.5, z],
                    [road + half, along + 1.5, z + 3.0],
                )
            } else {
                (
                    [along - 1.5, road - half, z],
                    [along + 1.5, road + half, z + 3.0],
                )
            };
            b.cuboid(lo, hi);
            for end in [-1.0, 1.0] {
                let xy = if deck_along_x {
                    [road + end * half, along]
                } else {
                    [along, road + end * half]
                };
                b.standing(xy, 0.0, [2.5, 2.5, z], 0.0);
            }
        }
    }
}

/// Lamp posts along one side of every road.
fn street_lights(b: &mut Builder) {
    for &road in &ROADS {
        let mut s = 10.0;
        while s < SIZE - 10.0 {
            let near_crossing = ROADS.iter().any(|r| (s - r).abs() < ROAD);
            if !near_crossing {
                b.upright([road + ROAD / 2.0 - 1.0, s], 0.12, 0.0, 9.0);
                b.upright([s, road - ROAD / 2.0 + 1.0], 0.12, 0.0, 9.0);
            }
            s += 30.0;
        }
    }
}
