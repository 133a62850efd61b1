//! The obstacle wedge at a graph vertex: which directions leave it into free space, worked out
//! once per vertex (with the polygon it belongs to) because one frame's tests meet each vertex
//! hundreds of times.

use super::LocalVertex;
use crate::planner::geom::{normalized_or_zero, V2};
use crate::planner::layers::VertexKind;

/// Where a direction leaves a corner.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cone {
    /// Outside the obstacle's wedge.
    Clear,
    /// Inside the wedge, but by no more than the noise margin.
    Margin,
    /// Into the obstacle.
    Into,
}

/// The wedge between a corner's two surface directions, with the noise margin applied.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Wedge {
    /// A point of free space: no obstacle to leave.
    Open,
    /// Surface directions that cancel out, or a wedge narrower than twice the margin: every
    /// direction is within the margin of leaving it.
    Thin { bisector: V2, cos_half: f64 },
    Corner {
        bisector: V2,
        /// cos of half the wedge's opening.
        cos_half: f64,
        /// cos of (half the opening − the margin): directions closer to the bisector go in.
        cos_limit: f64,
    },
}

impl Wedge {
    /// The wedge of `v`, with the margin given by its cosine and sine.
    pub fn of(v: &LocalVertex, cos_margin: f64, sin_margin: f64) -> Wedge {
        if v.kind == VertexKind::Sample {
            return Wedge::Open;
        }
        let [s0, s1] = v.surface_dirs;
        let bisector = normalized_or_zero(s0 + s1);
        if bisector == V2::zeros() {
            return Wedge::Thin {
                bisector,
                cos_half: f64::NEG_INFINITY,
            };
        }
        let opening = s0.dot(&s1).clamp(-1.0, 1.0);
        let cos_half = ((1.0 + opening) / 2.0).sqrt();
        let sin_half = ((1.0 - opening) / 2.0).sqrt();
        if cos_half >= cos_margin {
            return Wedge::Thin { bisector, cos_half };
        }
        Wedge::Corner {
            bisector,
            cos_half,
            cos_limit: cos_half * cos_margin + sin_half * sin_margin,
        }
    }

    /// The bisector, zero for a free point.
    pub fn bisector(&self) -> V2 {
        match *self {
            Wedge::Open => V2::zeros(),
            Wedge::Thin { bisector, .. } | Wedge::Corner { bisector, .. } => bisector,
        }
    }

    /// The value of `dir · bisector` above which `cone(dir)` is `Into`; infinite for wedges
    /// no direction goes into.
    pub fn into_above(&self) -> f64 {
        match *self {
            Wedge::Corner { cos_limit, .. } => cos_limit + 1e-12,
            Wedge::Open | Wedge::Thin { .. } => f64::INFINITY,
        }
    }

    /// How the unit direction `dir` leaves the wedge's apex. In cosines, without `acos`:
    /// into the obstacle when angle(dir, bisector) < half-opening − margin, clear of the wedge
    /// when angle(dir, bisector) > half-opening.
    pub fn cone(&self, dir: V2) -> Cone {
        match *self {
            Wedge::Open => Cone::Clear,
            Wedge::Thin { bisector, cos_half } => {
                if dir.dot(&bisector) < cos_half - 1e-9 {
                    Cone::Clear
                } else {
                    Cone::Margin
                }
            }
            Wedge::Corner {
                bisector,
                cos_half,
                cos_limit,
            } => {
                let along = dir.dot(&bisector);
                if along < cos_half - 1e-9 {
                    Cone::Clear
                } else if along <= cos_limit + 1e-12 {
                    Cone::Margin
                } else {
                    Cone::Into
                }
            }
        }
    }
}

/// A graph vertex with its wedge.
#[derive(Debug, Clone, Copy)]
pub struct Corner<'v> {
    pub vertex: &'v LocalVertex,
    pub wedge: Wedge,
    /// The polygon of its layer it is a contour corner of, if it is one.
    pub polygon: Option<usize>,
    /// The two ring edges of its layer that end at it, as edge ids of the layer's index
    /// (`NO_EDGE` for a vertex that is no ring corner of this frame).
    pub own_edges: [u32; 2],
}

/// No edge: the `own_edges` of a vertex that is no ring corner.
pub const NO_EDGE: u32 = u32::MAX;

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Point3;

    fn corner(dirs: [V2; 2]) -> LocalVertex {
        LocalVertex {
            id: 0,
            slot: 0,
            layer: 0,
            position: Point3::origin(),
            kind: VertexKind::Convex,
            surface_dirs: dirs,
            contour_vertex: None,
        }
    }

    #[test]
    fn a_right_angle_corner_sends_edges_out_of_its_wedge_only() {
        let margin = 12f64.to_radians();
        let v = corner([V2::new(1.0, 0.0), V2::new(0.0, 1.0)]);
        let wedge = Wedge::of(&v, margin.cos(), margin.sin());
        let at = |deg: f64| wedge.cone(V2::new(deg.to_radians().cos(), deg.to_radians().sin()));
        assert_eq!(at(45.0), Cone::Into);
        assert_eq!(at(-5.0), Cone::Clear);
        assert_eq!(at(180.0), Cone::Clear);
        assert_eq!(at(-90.0), Cone::Clear);
        // Inside the wedge by less than the margin: allowed, but not clear.
        assert_eq!(at(5.0), Cone::Margin);
        assert_eq!(at(85.0), Cone::Margin);
        assert_eq!(at(20.0), Cone::Into);
    }

    #[test]
    fn into_above_is_where_cone_says_into() {
        let margin = 10f64.to_radians();
        for k in 0..36 {
            let a = f64::from(k) * 10f64.to_radians();
            let v = corner([V2::new(1.0, 0.0), V2::new(a.cos(), a.sin())]);
            let wedge = Wedge::of(&v, margin.cos(), margin.sin());
            for j in 0..720 {
                let t = f64::from(j) * 0.5f64.to_radians();
                let dir = V2::new(t.cos(), t.sin());
                let into = dir.dot(&wedge.bisector()) > wedge.into_above();
                assert_eq!(
                    into,
                    wedge.cone(dir) == Cone::Into,
                    "opening {k}0°, dir {j}"
                );
            }
        }
    }

    #[test]
    fn free_points_and_cancelling_directions_block_nothing() {
        let mut sample = corner([V2::zeros(); 2]);
        sample.kind = VertexKind::Sample;
        assert_eq!(Wedge::of(&sample, 1.0, 0.0).cone(V2::x()), Cone::Clear);
        let flat = corner([V2::new(1.0, 0.0), V2::new(-1.0, 0.0)]);
        let wedge = Wedge::of(&flat, 0.9, 0.43);
        assert_ne!(wedge.cone(V2::y()), Cone::Into);
        assert_ne!(wedge.cone(-V2::y()), Cone::Into);
    }
}
