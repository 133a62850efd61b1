//! Per vertex, the directions in which an edge already found crossing one of its sight lines
//! hides everything beyond it, so those vertices need no visibility test: any segment from the
//! vertex farther than the edge, strictly within the angle the edge spans, crosses it.

use super::LocalVertex;
use crate::planner::geom::{cross, P2, V2};

/// Direction bins around a vertex.
const BINS: usize = 256;

/// Bins per unit of pseudo-angle (which runs over [0, 4) for a full turn).
const BINS_PER_UNIT: f64 = BINS as f64 / 4.0;

/// How far inside an edge's angular span a bin must lie, in pseudo-angle: far above rounding,
/// so a direction in the bin is strictly between the edge's ends.
const ANGLE_MARGIN: f64 = 1e-9;

/// How much farther than the edge a vertex must be to count as hidden, m.
const DISTANCE_MARGIN: f64 = 1e-9;

/// Shadow distances are kept in steps of 1 / `STEPS_PER_M` m, rounded up (which only ever
/// hides less), so a vertex's row of bins is 512 bytes and a frame's shadows stay in cache.
const STEPS_PER_M: f64 = 256.0;

/// The step count that stands for "nothing hidden", and for every reach too far to count.
const NOTHING: u16 = u16::MAX;

pub struct Shadows {
    /// Per vertex and bin, the distance beyond which the bin is hidden, in steps.
    beyond: Vec<u16>,
}

impl Shadows {
    pub fn new(vertices: usize) -> Shadows {
        Shadows {
            beyond: vec![NOTHING; vertices * BINS],
        }
    }

    /// Records that the edge from–to blocks sight lines of vertex `v` at `at`.
    pub fn cast(&mut self, v: usize, at: P2, from: P2, to: P2) {
        let (da, db) = (from - at, to - at);
        let turn = cross(da, db);
        if turn == 0.0 {
            return;
        }
        // Counter-clockwise from lo to hi; the span is under half a turn, as `at` is off the
        // edge's line.
        let (lo, hi) = if turn > 0.0 {
            (pseudo_angle(da), pseudo_angle(db))
        } else {
            (pseudo_angle(db), pseudo_angle(da))
        };
        // The square root is monotone, so this is the larger of the two distances.
        let steps = (da.norm_squared().max(db.norm_squared()).sqrt() * STEPS_PER_M).ceil();
        // Too far (or not a number): recorded as nothing hidden, which is always safe.
        let reach = match steps {
            s if s < f64::from(NOTHING) => s as u16,
            _ => return,
        };
        let row = &mut self.beyond[v * BINS..(v + 1) * BINS];
        let mut hide = |from_angle: f64, to_angle: f64| {
            // A bin is hidden when it lies strictly inside the span. Both of its bounds grow
            // with its number, so the hidden bins run from the first whose low bound is past
            // the span's start to the last whose high bound is short of its end.
            let starts_inside = |k: usize| k as f64 / BINS_PER_UNIT > from_angle + ANGLE_MARGIN;
            let ends_inside = |k: usize| (k + 1) as f64 / BINS_PER_UNIT < to_angle - ANGLE_MARGIN;
            // The cast floors what is not negative and gives 0 for what is. Scaling by a power
            // of two is exact, so the first bin is at most two past the floor and the end at
            // most two short of the bin after it: the margin is far under a bin.
            let mut first = ((from_angle * BINS_PER_UNIT) as usize).min(BINS);
            for _ in 0..2 {
                if first < BINS && !starts_inside(first) {
                    first += 1;
                }
            }
            let mut end = ((to_angle * BINS_PER_UNIT) as usize + 1).min(BINS);
            for _ in 0..2 {
                if end > first && !ends_inside(end - 1) {
                    end -= 1;
                }
            }
            // Never a reversed range, even for a direction that is not a number.
            for beyond in &mut row[first..end.max(first)] {
                *beyond = (*beyond).min(reach);
            }
        };
        if lo <= hi {
            hide(lo, hi);
        } else {
            // Across the seam at angle 0.
            hide(lo, 4.0 + 2.0 * ANGLE_MARGIN);
            hide(-2.0 * ANGLE_MARGIN, hi);
        }
    }

    /// Whether the target at offset `d` (of length `dist`) from vertex `v` is certainly hidden.
    pub fn hides(&self, v: usize, d: V2, dist: f64) -> bool {
        let k = ((pseudo_angle(d) * BINS_PER_UNIT) as usize).min(BINS - 1);
        let beyond = self.beyond[v * BINS + k];
        beyond != NOTHING && dist > f64::from(beyond) / STEPS_PER_M + DISTANCE_MARGIN
    }

    /// Whether the flight from `from` (vertex `v`, whose segments start where it stands) to
    /// `to` (in the plane) at height `to_z`, on any layer, is certainly blocked. `slice` is
    /// the band of heights of `from`'s layer, half a spacing above and below it: the part of
    /// the flight in that band runs towards `to` until it leaves the band, or all the way when
    /// `to` lies in it too. When that much reaches past an edge that blocked `v`'s sight in
    /// that direction, it crosses the edge in that layer, and the visibility test would find
    /// the pair blocked. A vertex may stand anywhere in its band: a refinement candidate at
    /// the edge of its slice leaves it within centimetres when it climbs or drops.
    pub fn hides_flight(
        &self,
        v: usize,
        from: &LocalVertex,
        (to, to_z): (P2, f64),
        slice: [f64; 2],
    ) -> bool {
        let d = to - from.xy();
        let share = share_in_slice(from.position.z, to_z, slice);
        self.hides(v, d, d.norm() * share)
    }

    /// Room for one more vertex, nothing hidden from it yet; returns its number.
    pub fn add_vertex(&mut self) -> usize {
        self.beyond.resize(self.beyond.len() + BINS, NOTHING);
        self.beyond.len() / BINS - 1
    }
}

/// The share of a flight from height `from_z` to `to_z` spent in the band `[lo, hi]` it starts
/// in: all of it when it stays in the band, else until it leaves it. Never more than the
/// truth: a start outside the band gives a share below zero, which hides nothing.
pub fn share_in_slice(from_z: f64, to_z: f64, [lo, hi]: [f64; 2]) -> f64 {
    let room = if to_z > from_z {
        (hi - from_z) / (to_z - from_z)
    } else if to_z < from_z {
        (from_z - lo) / (from_z - to_z)
    } else {
        1.0
    };
    room.min(1.0)
}

/// The share of a flight that rises by `rise` spent in the layer it starts in, for a vertex at
/// its layer's height: all of it on one layer, else until it is `half_spacing` above or below.
pub fn share_in_own_layer(rise: f64, half_spacing: f64) -> f64 {
    if rise == 0.0 {
        1.0
    } else {
        (half_spacing / rise).min(1.0)
    }
}

/// A number in [0, 4) that grows with the direction's angle counter-clockwise from +x: cheaper
/// than `atan2` and as good for ordering.
fn pseudo_angle(d: V2) -> f64 {
    let sum = d.x.abs() + d.y.abs();
    if sum == 0.0 {
        return 0.0;
    }
    let p = d.y / sum;
    if d.x < 0.0 {
        2.0 - p
    } else if d.y < 0.0 {
        4.0 + p
    } else {
        p
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::geom::segments_touch;

    #[test]
    fn a_flight_is_hidden_only_when_its_part_in_the_layer_crosses_an_edge() {
        use crate::planner::layers::VertexKind;
        let vertex = |x: f64, y: f64, z: f64| LocalVertex {
            id: 0,
            slot: 0,
            layer: 0,
            position: nalgebra::Point3::new(x, y, z),
            kind: VertexKind::Sample,
            surface_dirs: [V2::zeros(); 2],
            contour_vertex: None,
        };
        let edges = [
            (P2::new(2.0, -3.0), P2::new(2.5, 3.0)),
            (P2::new(-4.0, 1.0), P2::new(-1.0, 5.0)),
        ];
        // Layer 0 at 0.75 m, its slice 0.375 m to 1.125 m.
        let slice = [0.375, 1.125];
        // How many targets are hidden, per start height, per rise of the target.
        let mut hidden_from = Vec::new();
        // At the layer's height, and a centimetre inside the top and the bottom of the slice,
        // where the refinement places candidates.
        for start_z in [0.75, 1.115, 0.385] {
            let from = vertex(0.0, 0.0, start_z);
            let mut shadows = Shadows::new(0);
            let v = shadows.add_vertex();
            for (p, q) in edges {
                shadows.cast(v, from.xy(), p, q);
            }
            let mut hidden_at_rise = Vec::new();
            for rise in [0.0, 0.3, 0.75, 1.5, -0.75] {
                let mut hidden = 0;
                for i in 0..60 {
                    for j in 0..60 {
                        let to_z = start_z + rise;
                        let to = P2::new(i as f64 * 0.4 - 12.0, j as f64 * 0.4 - 12.0);
                        if !shadows.hides_flight(v, &from, (to, to_z), slice) {
                            continue;
                        }
                        hidden += 1;
                        // Where the flight leaves the slice, if it does.
                        let boundary = if rise > 0.0 { slice[1] } else { slice[0] };
                        let inside = rise == 0.0 || (to_z - slice[0]) * (to_z - slice[1]) <= 0.0;
                        let share = if inside {
                            1.0
                        } else {
                            (boundary - start_z) / rise
                        };
                        let end = from.xy() + (to - from.xy()) * share;
                        assert!(
                            edges
                                .iter()
                                .any(|&(p, q)| segments_touch(from.xy(), end, p, q)),
                            "the flight from height {start_z} to {to} at {to_z} is hidden but \
                             crosses no edge in its slice"
                        );
                    }
                }
                hidden_at_rise.push(hidden);
            }
            hidden_from.push(hidden_at_rise);
        }
        // From the layer's height: targets higher up leave the slice sooner, so fewer are
        // hidden, but some are; a target 0.3 m up stays in the slice and is hidden as on
        // the layer.
        let at_layer = &hidden_from[0];
        assert!(at_layer[1] == at_layer[0], "{hidden_from:?}");
        assert!(at_layer[0] > at_layer[2] && at_layer[2] > at_layer[3] && at_layer[3] > 0);
        // From the top of the slice a climb leaves it at once: nothing is hidden, while a
        // drop stays in the slice for longer than from the layer's height.
        let at_top = &hidden_from[1];
        assert_eq!(at_top[1..4], [0, 0, 0], "{hidden_from:?}");
        assert!(at_top[4] > at_layer[4], "{hidden_from:?}");
        // And the same the other way up from the bottom.
        let at_bottom = &hidden_from[2];
        assert_eq!(at_bottom[4], 0, "{hidden_from:?}");
        assert!(at_bottom[2] > at_layer[2], "{hidden_from:?}");
    }

    #[test]
    fn pseudo_angles_grow_counter_clockwise() {
        let angles: Vec<f64> = (0..360)
            .map(|deg| {
                let r = f64::from(deg).to_radians();
                pseudo_angle(V2::new(r.cos(), r.sin()))
            })
            .collect();
        assert!(angles.windows(2).all(|w| w[0] < w[1]), "{angles:?}");
        assert!(angles[0] == 0.0 && angles[359] < 4.0);
    }

    #[test]
    fn only_vertices_behind_the_edge_are_hidden_and_they_really_are() {
        let at = P2::new(0.0, 0.0);
        let edges = [
            (P2::new(3.0, -2.0), P2::new(3.0, 2.0)),
            (P2::new(-1.0, 4.0), P2::new(-3.0, -0.5)),
            // Across the seam at angle 0, drawn clockwise.
            (P2::new(5.0, 1.0), P2::new(5.0, -1.0)),
        ];
        let mut shadows = Shadows::new(1);
        for (from, to) in edges {
            shadows.cast(0, at, from, to);
        }
        let mut hidden = 0;
        for i in 0..80 {
            for j in 0..80 {
                let target = P2::new(i as f64 * 0.25 - 10.0, j as f64 * 0.25 - 10.0);
                if shadows.hides(0, target - at, (target - at).norm()) {
                    hidden += 1;
                    let crossed = edges.iter().any(|&(p, q)| segments_touch(at, target, p, q));
                    assert!(
                        crossed,
                        "{target} is hidden but its sight line crosses nothing"
                    );
                }
            }
        }
        assert!(hidden > 500, "{hidden}");
        let hides = |target: P2| shadows.hides(0, target - at, (target - at).norm());
        assert!(!hides(P2::new(2.0, 0.0)), "in front of the edge");
        assert!(!hides(P2::new(0.0, -9.0)), "beside every edge");
        assert!(hides(P2::new(9.0, 0.0)), "behind the seam edge");
    }
}
