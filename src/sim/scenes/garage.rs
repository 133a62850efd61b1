//! Parking garages: two levels of stall rows and aisles on a pillar grid, cars in most
//! stalls, beams and pipes under low ceilings, a ramp between the levels, an open light
//! well (big garages), stair cores, and a dead-end bay closed on three sides.
//!
//! Level 0 is walled, with an entrance; level 1 has a parapet and open sides, as many
//! garage decks do, so up there the LiDAR also sees out of the building.

use super::{rect_minus_holes, Builder, Rect};

/// Floor to floor, metres; with the slab and beams this leaves 2.7 m under the beams.
const STOREY: f64 = 3.5;
const SLAB: f64 = 0.3;
const BEAM_DEPTH: f64 = 0.5;
const WALL: f64 = 0.3;
/// Pillar spacing along x: three 2.7 m stalls.
const BAY: f64 = 8.1;
const STALL_WIDTH: f64 = 2.7;
const STALL_DEPTH: f64 = 5.0;
const AISLE: f64 = 6.0;
/// Two back-to-back stall rows' worth along y: a row, an aisle, a row.
const MODULE: f64 = STALL_DEPTH + AISLE + STALL_DEPTH;
const LEVELS: usize = 2;

pub(super) fn full(b: &mut Builder) {
    Garage::new(140.0, 130.0).build(b);
}

pub(super) fn mini(b: &mut Builder) {
    Garage::new(40.0, 32.0).build(b);
}

/// Where everything goes, derived from the footprint alone.
struct Garage {
    width: f64,
    depth: f64,
    /// Pillar columns along x and pillar rows along y.
    columns: Vec<f64>,
    rows: Vec<f64>,
    /// The bay column left free of stalls as a cross aisle.
    cross_bay: usize,
    ramp: Rect,
    light_well: Option<Rect>,
    dead_end_bay: Rect,
    cores: Vec<Rect>,
}

impl Garage {
    fn new(width: f64, depth: f64) -> Garage {
        let bays = ((width - 14.0) / BAY).floor().max(1.0) as usize;
        let x0 = (width - bays as f64 * BAY) / 2.0;
        let modules = ((depth - 12.0) / MODULE).floor().max(1.0) as usize;
        let y0 = (depth - modules as f64 * MODULE) / 2.0;
        let columns: Vec<f64> = (0..=bays).map(|i| x0 + i as f64 * BAY).collect();
        let rows: Vec<f64> = (0..=modules).map(|k| y0 + k as f64 * MODULE).collect();
        let middle = rows[modules / 2];
        let ramp_length = (0.4 * width).min(20.0);
        let east = columns[bays];
        let ramp = Rect::new(
            [east - ramp_length, middle + STALL_DEPTH],
            [east, middle + STALL_DEPTH + AISLE],
        );
        let light_well = (width >= 80.0 && modules >= 3 && bays >= 5).then(|| {
            Rect::new(
                [columns[2] + 0.5, rows[1] + 0.5],
                [columns[4] - 0.5, rows[2] - 0.5],
            )
        });
        let bay_width = (x0 - 1.3).min(8.0);
        let bay_length = (0.45 * depth).min(26.0);
        let dead_end_bay = Rect::new(
            [width - WALL - bay_width, depth - WALL - bay_length],
            [width - WALL, depth - WALL],
        );
        let cores = vec![
            Rect::new([WALL, WALL], [WALL + 5.0, WALL + 5.0]),
            Rect::new([WALL, depth - WALL - 5.0], [WALL + 5.0, depth - WALL]),
        ];
        Garage {
            width,
            depth,
            columns,
            rows,
            cross_bay: bays / 2,
            ramp,
            light_well,
            dead_end_bay,
            cores,
        }
    }

    fn floor(level: usize) -> f64 {
        level as f64 * STOREY
    }

    fn ceiling(level: usize) -> f64 {
        Garage::floor(level + 1) - SLAB
    }

    /// Openings in the slab above `level`.
    fn holes_above(&self, level: usize) -> Vec<Rect> {
        let mut holes: Vec<Rect> = self.light_well.into_iter().collect();
        if level == 0 {
            holes.push(self.ramp);
        }
        holes
    }

    fn build(&self, b: &mut Builder) {
        let outline = Rect::new([0.0, 0.0], [self.width, self.depth]);
        b.slab(outline, &[], -SLAB, 0.0);
        for level in 0..LEVELS {
            let holes = self.holes_above(level);
            b.slab(
                outline,
                &holes,
                Garage::ceiling(level),
                Garage::floor(level + 1),
            );
            self.structure(b, level, &holes);
            self.cars(b, level);
        }
        self.walls(b);
        let r = self.ramp;
        let centre_y = (r.lo[1] + r.hi[1]) / 2.0;
        b.ramp(
            [r.lo[0], centre_y, 0.0],
            [r.hi[0], centre_y, STOREY],
            AISLE - 0.4,
            SLAB,
        );
        for core in &self.cores {
            b.cuboid(
                [core.lo[0], core.lo[1], 0.0],
                [core.hi[0], core.hi[1], Garage::floor(LEVELS) + 1.0],
            );
        }
    }

    /// Pillars, beams under the slab, sprinkler mains and signs of one level.
    fn structure(&self, b: &mut Builder, level: usize, holes: &[Rect]) {
        let (floor, ceiling) = (Garage::floor(level), Garage::ceiling(level));
        let free = |r: &Rect| !holes.iter().chain(&self.cores).any(|h| h.overlaps(r));
        for &x in &self.columns {
            for &y in &self.rows {
                if free(&Rect::new([x - 0.3, y - 0.3], [x + 0.3, y + 0.3])) {
                    b.cuboid([x - 0.3, y - 0.3, floor], [x + 0.3, y + 0.3, ceiling]);
                }
            }
        }
        let (x_first, x_last) = (self.columns[0], self.columns[self.columns.len() - 1]);
        let (y_first, y_last) = (self.rows[0], self.rows[self.rows.len() - 1]);
        let beam_z = [ceiling - BEAM_DEPTH, ceiling];
        let mut beams: Vec<Rect> = self
            .rows
            .iter()
            .map(|&y| Rect::new([x_first, y - 0.25], [x_last, y + 0.25]))
            .collect();
        beams.extend(
            self.columns
                .iter()
                .map(|&x| Rect::new([x - 0.2, y_first], [x + 0.2, y_last])),
        );
        for beam in beams {
            for piece in rect_minus_holes(beam, holes, super::TILE) {
                b.cuboid(
                    [piece.lo[0], piece.lo[1], beam_z[0]],
                    [piece.hi[0], piece.hi[1], beam_z[1]],
                );
            }
        }
        // Sprinkler mains along the aisles, below the beams; none over the ramp, which
        // rises through that height.
        let main_z = ceiling - BEAM_DEPTH - 0.15;
        for &y in &self.rows[..self.rows.len() - 1] {
            let aisle_y = y + STALL_DEPTH + AISLE / 2.0;
            let line = Rect::new([x_first, aisle_y - 1.1], [x_last, aisle_y - 0.9]);
            for piece in rect_minus_holes(line, &[holes, &[self.ramp]].concat(), super::TILE) {
                b.pipe(
                    [piece.lo[0], aisle_y - 1.0, main_z],
                    [piece.hi[0], aisle_y - 1.0, main_z],
                    0.08,
                );
            }
            // A direction sign where the aisle meets the cross aisle.
            let x = self.columns[self.cross_bay] + BAY / 2.0;
            b.standing(
                [x, aisle_y + 1.5],
                ceiling - BEAM_DEPTH - 0.55,
                [1.6, 0.08, 0.4],
                0.0,
            );
        }
    }

    fn cars(&self, b: &mut Builder, level: usize) {
        let floor = Garage::floor(level);
        let mut keep_out = self.cores.clone();
        if level == 0 {
            keep_out.push(self.dead_end_bay);
        } else {
            keep_out.extend(self.holes_above(0));
        }
        for (k, &y) in self.rows[..self.rows.len() - 1].iter().enumerate() {
            let stall_rows = [(y, 1.0), (y + STALL_DEPTH + AISLE, -1.0)];
            for (bay, &x) in self.columns[..self.columns.len() - 1].iter().enumerate() {
                if bay == self.cross_bay {
                    continue;
                }
                for (row_y, facing) in stall_rows {
                    for s in 0..3 {
                        let x_lo = x + s as f64 * STALL_WIDTH;
                        let stall =
                            Rect::new([x_lo, row_y], [x_lo + STALL_WIDTH, row_y + STALL_DEPTH]);
                        let taken = keep_out.iter().any(|r| r.overlaps(&stall.grown(-0.1)));
                        // The first stall of the first row stays empty: room to start a flight.
                        let start_gap = level == 0 && k == 0 && bay == 0 && s == 0;
                        if taken || start_gap || !b.rng.chance(0.7) {
                            continue;
                        }
                        let centre = [x_lo + STALL_WIDTH / 2.0, row_y + STALL_DEPTH / 2.0];
                        car(b, centre, floor, facing);
                    }
                }
            }
        }
    }

    fn walls(&self, b: &mut Builder) {
        let (w, d) = (self.width, self.depth);
        let top = Garage::floor(LEVELS) + 1.0;
        let entrance_y = self.rows[0] + STALL_DEPTH;
        let entrance = Rect::new([entrance_y, 0.0], [entrance_y + AISLE, 2.6]);
        // Level 0 is closed but for the entrance; level 1 has a parapet and open sides.
        let parapet = |along: f64| {
            let deck = Garage::floor(1);
            Rect::new([0.0, deck + 1.1], [along, Garage::ceiling(1) - BEAM_DEPTH])
        };
        for (along_x, at, length) in [
            (true, WALL / 2.0, w),
            (true, d - WALL / 2.0, w),
            (false, w - WALL / 2.0, d),
            (false, WALL / 2.0, d),
        ] {
            let mut openings = vec![parapet(length)];
            if !along_x && at < w / 2.0 {
                openings.push(entrance);
            }
            b.wall(
                along_x,
                at,
                WALL,
                Rect::new([0.0, 0.0], [length, top]),
                &openings,
            );
        }
        let bay = self.dead_end_bay;
        b.wall(
            false,
            bay.lo[0],
            0.25,
            Rect::new([bay.lo[1], 0.0], [bay.hi[1], Garage::ceiling(0)]),
            &[],
        );
        if let Some(well) = self.light_well {
            // A railing round the light well on level 1.
            let (z0, z1) = (Garage::floor(1), Garage::floor(1) + 1.1);
            for (along_x, at, lo, hi) in [
                (true, well.lo[1], well.lo[0], well.hi[0]),
                (true, well.hi[1], well.lo[0], well.hi[0]),
                (false, well.lo[0], well.lo[1], well.hi[1]),
                (false, well.hi[0], well.lo[1], well.hi[1]),
            ] {
                b.wall(along_x, at, 0.1, Rect::new([lo, z0], [hi, z1]), &[]);
            }
        }
    }
}

/// A parked car centred in its stall: a sedan, an SUV or a van, nose along `facing` y.
fn car(b: &mut Builder, centre: [f64; 2], floor: f64, facing: f64) {
    let yaw = facing * std::f64::consts::FRAC_PI_2 + b.rng.between(-0.05, 0.05);
    let centre = [
        centre[0] + b.rng.between(-0.15, 0.15),
        centre[1] + b.rng.between(-0.1, 0.1),
    ];
    let kind = b.rng.below(10);
    let (length, width, body_top, cabin) = match kind {
        0..=5 => (4.6, 1.85, 1.0, Some((2.6, 1.7, 0.45))),
        6..=8 => (4.8, 1.95, 1.15, Some((3.0, 1.85, 0.6))),
        _ => (5.2, 2.0, 2.1, None),
    };
    let clearance = 0.18;
    b.standing(
        centre,
        floor + clearance,
        [length, width, body_top - clearance],
        yaw,
    );
    if let Some((cabin_length, cabin_width, cabin_height)) = cabin {
        // The cabin sits a little towards the back of the car.
        let back = 0.25 * if b.rng.chance(0.5) { 1.0 } else { -1.0 };
        let at = [centre[0] + back * yaw.cos(), centre[1] + back * yaw.sin()];
        b.standing(
            at,
            floor + body_top,
            [cabin_length, cabin_width, cabin_height],
            yaw,
        );
    }
}
