//! Seeded scene generators in the spirit of the paper's test environments (§VI), and the
//! few building helpers they share: slabs with holes, walls with openings, ramps, pipes.
//!
//! Scenes draw only through `Rng::between`/`below`/`chance`, so the same name and seed give
//! the same world whatever version of `rand` the lock file holds.

mod deadend;
mod factory;
mod garage;
mod lab;

use super::error::SimError;
use super::noise::{stream, Purpose, Rng};
use super::world::{Block, Cylinder, World};
use nalgebra::UnitQuaternion;

/// Longest side of the pieces big floors, walls and beams are cut into: a triangle's box
/// spans its whole solid, and a few 140 m boxes would put every ray through their nodes.
pub(crate) const TILE: f64 = 8.0;

/// The seed a scene name alone stands for.
pub const DEFAULT_SEED: u64 = 1;

pub struct Scene {
    pub name: &'static str,
    pub about: &'static str,
    generate: fn(&mut Builder),
}

pub const SCENES: &[Scene] = &[
    Scene {
        name: "garage",
        about: "140 × 130 m two-level parking garage: pillar grid, parked cars, beams under low ceilings, ramp, light well, dead-end bay",
        generate: garage::full,
    },
    Scene {
        name: "factory",
        about: "300 × 300 m outdoor plant: buildings of varied height, tank farms, pipe racks and overhead bridges to fly under or over",
        generate: factory::generate,
    },
    Scene {
        name: "lab",
        about: "20 × 15 m cluttered lab room: benches, shelving, chairs, crates, a pillar, hanging lamps",
        generate: lab::generate,
    },
    Scene {
        name: "deadend",
        about: "45 × 20 m outdoor space with a U-shaped dead-end between the start and the goal, trees and mounds",
        generate: deadend::generate,
    },
    Scene {
        name: "mini",
        about: "40 × 32 m two-level garage: the garage's features at a size whose bags can be committed",
        generate: garage::mini,
    },
];

/// The scene called `name`, laid out from `seed`.
pub fn generate(name: &str, seed: u64) -> Result<World, SimError> {
    let scene = SCENES
        .iter()
        .find(|s| s.name == name)
        .ok_or_else(|| SimError::UnknownScene {
            name: name.to_string(),
            known: SCENES.iter().map(|s| s.name).collect::<Vec<_>>().join(", "),
        })?;
    let mut builder = Builder {
        world: World::default(),
        rng: stream(seed, Purpose::SceneLayout, 0),
    };
    (scene.generate)(&mut builder);
    Ok(builder.world)
}

/// An axis-aligned rectangle in a plane: xy for slabs, (along, z) for walls.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Rect {
    pub lo: [f64; 2],
    pub hi: [f64; 2],
}

impl Rect {
    pub fn new(lo: [f64; 2], hi: [f64; 2]) -> Rect {
        Rect { lo, hi }
    }

    pub fn overlaps(&self, other: &Rect) -> bool {
        (0..2).all(|i| self.lo[i] < other.hi[i] && other.lo[i] < self.hi[i])
    }

    /// The rectangle grown by `margin` on every side.
    pub fn grown(&self, margin: f64) -> Rect {
        Rect::new(self.lo.map(|v| v - margin), self.hi.map(|v| v + margin))
    }
}

/// `outer` minus the `holes`, as rectangles no larger than `tile` a side (small pieces
/// keep the BVH tight around big floors). Cells of a grid through every hole edge that
/// lie in no hole are merged along the first axis.
pub(crate) fn rect_minus_holes(outer: Rect, holes: &[Rect], tile: f64) -> Vec<Rect> {
    let cuts = |axis: usize| {
        let mut c = vec![outer.lo[axis], outer.hi[axis]];
        for h in holes {
            c.extend(
                [h.lo[axis], h.hi[axis]]
                    .iter()
                    .filter(|v| **v > outer.lo[axis] && **v < outer.hi[axis]),
            );
        }
        let n = ((outer.hi[axis] - outer.lo[axis]) / tile).ceil() as usize;
        c.extend(
            (1..n)
                .map(|i| outer.lo[axis] + (outer.hi[axis] - outer.lo[axis]) * i as f64 / n as f64),
        );
        c.sort_by(f64::total_cmp);
        c.dedup();
        c
    };
    let (xs, ys) = (cuts(0), cuts(1));
    let mut pieces = Vec::new();
    for y in ys.windows(2) {
        let mut run: Option<Rect> = None;
        for x in xs.windows(2) {
            let cell = Rect::new([x[0], y[0]], [x[1], y[1]]);
            let free = !holes.iter().any(|h| h.overlaps(&cell));
            let joins = run.is_some_and(|r| r.hi[0] - r.lo[0] + (x[1] - x[0]) <= tile + 1e-9);
            match (free, run.as_mut()) {
                (true, Some(r)) if joins => r.hi[0] = x[1],
                (true, _) => pieces.extend(run.replace(cell)),
                (false, _) => pieces.extend(run.take()),
            }
        }
        pieces.extend(run);
    }
    pieces
}

/// Collects solids, with the scene's seeded generator at hand.
pub(crate) struct Builder {
    pub world: World,
    pub rng: Rng,
}

impl Builder {
    /// An axis-aligned box between two corners.
    pub fn cuboid(&mut self, min: [f64; 3], max: [f64; 3]) {
        self.world.push(Block::from_min_max(min, max));
    }

    /// A box of `size` standing on `z`, centred over `xy`, turned by `yaw` radians.
    pub fn standing(&mut self, xy: [f64; 2], z: f64, size: [f64; 3], yaw: f64) {
        self.world
            .push(Block::yawed([xy[0], xy[1], z + size[2] / 2.0], size, yaw));
    }

    /// A horizontal slab from z0 to z1 over `outer` with `holes` cut out.
    pub fn slab(&mut self, outer: Rect, holes: &[Rect], z0: f64, z1: f64) {
        for r in rect_minus_holes(outer, holes, TILE) {
            self.cuboid([r.lo[0], r.lo[1], z0], [r.hi[0], r.hi[1], z1]);
        }
    }

    /// A wall of `thickness` along x (`along_x`) or y at `at`, spanning the `extent` rect
    /// of (along, z), with rectangular `openings` (doors, gates) in the same coordinates.
    pub fn wall(
        &mut self,
        along_x: bool,
        at: f64,
        thickness: f64,
        extent: Rect,
        openings: &[Rect],
    ) {
        let (lo, hi) = (at - thickness / 2.0, at + thickness / 2.0);
        for r in rect_minus_holes(extent, openings, TILE) {
            let ([a0, z0], [a1, z1]) = (r.lo, r.hi);
            if along_x {
                self.cuboid([a0, lo, z0], [a1, hi, z1]);
            } else {
                self.cuboid([lo, a0, z0], [hi, a1, z1]);
            }
        }
    }

    /// An upright cylinder over `xy` from z0 to z1.
    pub fn upright(&mut self, xy: [f64; 2], radius: f64, z0: f64, z1: f64) {
        self.world.push(Cylinder::upright(xy, radius, z0, z1));
    }

    /// A cylinder from `a` to `b`.
    pub fn pipe(&mut self, a: [f64; 3], b: [f64; 3], radius: f64) {
        self.world.push(Cylinder::between(a, b, radius));
    }

    /// A straight ramp whose driving surface runs from `low` to `high` (centre line points),
    /// `width` wide and `thickness` deep below the surface.
    pub fn ramp(&mut self, low: [f64; 3], high: [f64; 3], width: f64, thickness: f64) {
        let d = [high[0] - low[0], high[1] - low[1], high[2] - low[2]];
        let run = d[0].hypot(d[1]);
        let length = run.hypot(d[2]);
        let yaw = d[1].atan2(d[0]);
        let pitch = -d[2].atan2(run);
        let rotation = UnitQuaternion::from_euler_angles(0.0, 0.0, yaw)
            * UnitQuaternion::from_euler_angles(0.0, pitch, 0.0);
        let down = rotation * nalgebra::Vector3::new(0.0, 0.0, -thickness / 2.0);
        let centre = [
            (low[0] + high[0]) / 2.0 + down.x,
            (low[1] + high[1]) / 2.0 + down.y,
            (low[2] + high[2]) / 2.0 + down.z,
        ];
        self.world
            .push(Block::posed(centre, [length, width, thickness], rotation));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn area(rects: &[Rect]) -> f64 {
        rects
            .iter()
            .map(|r| (r.hi[0] - r.lo[0]) * (r.hi[1] - r.lo[1]))
            .sum()
    }

    #[test]
    fn slab_pieces_cover_all_but_the_holes() {
        let outer = Rect::new([0.0, 0.0], [100.0, 50.0]);
        let holes = [
            Rect::new([10.0, 10.0], [20.0, 30.0]),
            Rect::new([90.0, 40.0], [110.0, 60.0]),
        ];
        let pieces = rect_minus_holes(outer, &holes, 24.0);
        assert!((area(&pieces) - (5000.0 - 200.0 - 100.0)).abs() < 1e-9);
        assert!(pieces.iter().all(|p| holes.iter().all(|h| !h.overlaps(p))));
        assert!(pieces.iter().all(|p| p.hi[0] - p.lo[0] <= 24.0 + 1e-9));
    }

    #[test]
    fn every_scene_generates_and_repeats() {
        for scene in SCENES {
            let a = generate(scene.name, 7).unwrap();
            assert!(!a.solids.is_empty(), "{}", scene.name);
            assert!(
                a == generate(scene.name, 7).unwrap(),
                "{} repeats",
                scene.name
            );
        }
        assert!(generate("mini", 1).unwrap() != generate("mini", 2).unwrap());
    }

    #[test]
    fn unknown_scene_lists_the_known_ones() {
        let err = generate("moon", 1).unwrap_err().to_string();
        assert!(err.contains("garage, factory, lab, deadend, mini"), "{err}");
    }

    #[test]
    fn ramp_surface_runs_between_its_ends() {
        let mut b = Builder {
            world: World::default(),
            rng: stream(0, Purpose::SceneLayout, 0),
        };
        b.ramp([0.0, 0.0, 0.0], [20.0, 0.0, 3.5], 6.0, 0.3);
        let crate::sim::world::Solid::Block(ramp) = &b.world.solids[0] else {
            panic!()
        };
        let above = |x: f64, z: f64| ramp.contains(&nalgebra::Point3::new(x, 0.0, z));
        assert!(above(10.0, 1.70) && !above(10.0, 1.80));
        assert!(above(1.0, 0.1) && !above(1.0, 0.3));
    }
}
