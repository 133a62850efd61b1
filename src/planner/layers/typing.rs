//! Typing of contour vertices: surface directions, then convex, concave, pillar or wall.
//! Only convex corners and pillar vertices are places a shortest path bends around.

use crate::planner::geom::{angle_between, normalized_or_zero, P2, V2};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum VertexKind {
    /// A corner whose obstacle wedge is narrower than a half-plane.
    Convex,
    /// A corner of a free pocket: a path never bends there.
    Concave,
    /// A vertex of a polygon small enough to fly around as a whole.
    Pillar,
    /// A vertex on a (nearly) straight stretch of contour.
    Wall,
    /// Not from a contour: a point of free space drawn by the sampler (paper Alg. 1).
    Sample,
}

impl VertexKind {
    pub fn is_graph_vertex(self) -> bool {
        matches!(
            self,
            VertexKind::Convex | VertexKind::Pillar | VertexKind::Sample
        )
    }
}

/// The directions along the contour away from `ring[i]`, forwards then backwards, each taken
/// where the contour leaves the circle of radius `around` (or at the far end of a short ring).
pub fn surface_directions(ring: &[P2], i: usize, around: f64) -> [V2; 2] {
    let walk = |step: isize| -> V2 {
        let n = ring.len() as isize;
        let origin = ring[i];
        let mut prev = origin;
        for k in 1..n {
            let p = ring[((i as isize + step * k).rem_euclid(n)) as usize];
            if (p - origin).norm() >= around {
                return normalized_or_zero(circle_exit(origin, prev, p, around) - origin);
            }
            prev = p;
        }
        normalized_or_zero(prev - origin)
    };
    [walk(1), walk(-1)]
}

/// Where the segment inside→outside crosses the circle of `radius` about `origin`.
fn circle_exit(origin: P2, inside: P2, outside: P2, radius: f64) -> P2 {
    let d = outside - inside;
    let f = inside - origin;
    let a = d.dot(&d);
    let b = 2.0 * f.dot(&d);
    let c = f.dot(&f) - radius * radius;
    let disc = (b * b - 4.0 * a * c).max(0.0);
    let t = if a > 0.0 {
        ((-b + disc.sqrt()) / (2.0 * a)).clamp(0.0, 1.0)
    } else {
        1.0
    };
    inside + d * t
}

/// The direction halfway between the two surface directions, or zero where they cancel.
pub fn bisector(dirs: [V2; 2]) -> V2 {
    normalized_or_zero(dirs[0] + dirs[1])
}

/// The kind of a vertex with surface directions `dirs`, given whether a probe a little way
/// along their `bisector` lies in the obstacle (the caller tests a whole polygon's probes at
/// once).
pub fn classify(dirs: [V2; 2], wall_angle_deg: f64, probe_in_obstacle: bool) -> VertexKind {
    let opening = angle_between(dirs[0], dirs[1]);
    if bisector(dirs) == V2::zeros()
        || opening >= std::f64::consts::PI - wall_angle_deg.to_radians()
    {
        return VertexKind::Wall;
    }
    if probe_in_obstacle {
        VertexKind::Convex
    } else {
        VertexKind::Concave
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn directions_of_a_square_corner_point_along_its_sides() {
        let sq = [
            P2::new(0., 0.),
            P2::new(4., 0.),
            P2::new(4., 4.),
            P2::new(0., 4.),
        ];
        let [a, b] = surface_directions(&sq, 0, 0.75);
        assert!((a - V2::new(1., 0.)).norm() < 1e-9);
        assert!((b - V2::new(0., 1.)).norm() < 1e-9);
        let probe = bisector([a, b]);
        let kind = classify([a, b], 15.0, probe.x > 0.0 && probe.y > 0.0);
        assert_eq!(kind, VertexKind::Convex);
        assert_eq!(classify([a, b], 15.0, false), VertexKind::Concave);
        let straight = [V2::new(1., 0.), V2::new(-1., 0.01)];
        assert_eq!(classify(straight, 15.0, true), VertexKind::Wall);
    }
}
