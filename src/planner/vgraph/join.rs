//! The cheap part of a same-layer visibility test: whether a shortest path could use the pair
//! at all, from the two ends' wedges alone, worked out for one vertex against all the later
//! ones of its layer in one branch-free pass.

use super::wedge::Corner;
use crate::planner::geom::{P2, V2};
use crate::planner::layers::VertexKind;

/// What the join test needs of one end.
#[derive(Debug, Clone, Copy)]
pub struct JoinEnd {
    bisector: V2,
    into_above: f64,
    convex: bool,
}

impl JoinEnd {
    pub fn of(c: &Corner<'_>) -> JoinEnd {
        JoinEnd {
            bisector: c.wedge.bisector(),
            into_above: c.wedge.into_above(),
            convex: c.vertex.kind == VertexKind::Convex,
        }
    }
}

/// One layer's vertices, a column per quantity, for the join test from one vertex to many.
#[derive(Debug, Clone, Default)]
pub struct JoinTable {
    x: Vec<f64>,
    y: Vec<f64>,
    ends: Vec<JoinEnd>,
}

impl JoinTable {
    pub fn new<'a, 'v: 'a>(corners: impl Iterator<Item = &'a Corner<'v>>) -> JoinTable {
        let mut table = JoinTable::default();
        for c in corners {
            let p: P2 = c.vertex.xy();
            table.x.push(p.x);
            table.y.push(p.y);
            table.ends.push(JoinEnd::of(c));
        }
        table
    }

    fn len(&self) -> usize {
        self.x.len()
    }

    pub fn xy(&self, k: usize) -> P2 {
        P2::new(self.x[k], self.y[k])
    }

    /// For every vertex m after `k`: its distance from k into `dist[m]`, and into `joins[m]`
    /// whether a shortest path could use the pair. That is: the segment leaves neither end
    /// into its obstacle, and the line through them only touches the obstacle at each convex
    /// end. A shortest path bends around a convex corner; a line that cuts into the corner's
    /// wedge behind it is never part of one, so such a pair need not be tested at all. False
    /// means `sight` would not find them visible (coincident vertices are answered before the
    /// cones, as there). Without branches, so the slow square roots and divisions of many
    /// pairs overlap.
    pub fn from_vertex(&self, k: usize, dist: &mut [f64], joins: &mut [bool]) {
        let n = self.len();
        let (px, py, a) = (self.x[k], self.y[k], self.ends[k]);
        let (xs, ys, ends) = (&self.x[k + 1..n], &self.y[k + 1..n], &self.ends[k + 1..n]);
        let (dist, joins) = (&mut dist[k + 1..n], &mut joins[k + 1..n]);
        for m in 0..xs.len() {
            let (dx, dy) = (xs[m] - px, ys[m] - py);
            let d = (dx * dx + dy * dy).sqrt();
            let near = d < 1e-12;
            let (ux, uy) = if near { (0.0, 0.0) } else { (dx / d, dy / d) };
            let b = &ends[m];
            let along_a = ux * a.bisector.x + uy * a.bisector.y;
            let along_b = -ux * b.bisector.x + -uy * b.bisector.y;
            let cuts_a = a.convex & (-along_a > a.into_above);
            let cuts_b = b.convex & (-along_b > b.into_above);
            let cones = (along_a <= a.into_above) & (along_b <= b.into_above);
            dist[m] = d;
            joins[m] = !cuts_a & !cuts_b & ((d < 1e-9) | cones);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The join test for one pair at offset `d` (of length `dist`) from a to b, written plainly:
    /// the oracle the branch-free pass must agree with bit for bit.
    fn may_join(a: &JoinEnd, b: &JoinEnd, d: V2, dist: f64) -> bool {
        let dir = if dist < 1e-12 { V2::zeros() } else { d / dist };
        // `cone` as one dot product per end: `dir · bisector` above `into_above` is Into.
        let (along_a, along_b) = (dir.dot(&a.bisector), (-dir).dot(&b.bisector));
        let cuts_behind = |end: &JoinEnd, along: f64| end.convex && -along > end.into_above;
        let tangent = !cuts_behind(a, along_a) && !cuts_behind(b, along_b);
        tangent && (dist < 1e-9 || (along_a <= a.into_above && along_b <= b.into_above))
    }

    #[test]
    fn the_table_answers_as_may_join_does_pair_by_pair() {
        let mut k = 3u64;
        let mut next = |scale: f64| {
            k = k
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((k >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * scale
        };
        let mut table = JoinTable::default();
        for i in 0..300 {
            let angle = next(7.0);
            // Some repeated positions, to reach the coincident-vertex branch.
            let (x, y) = if i % 50 == 7 {
                (table.x[0], table.y[0])
            } else {
                (next(40.0), next(40.0))
            };
            table.x.push(x);
            table.y.push(y);
            table.ends.push(JoinEnd {
                bisector: V2::new(angle.cos(), angle.sin()),
                into_above: next(2.0),
                convex: i % 3 != 0,
            });
        }
        let n = table.len();
        let (mut dist, mut joins) = (vec![0.0; n], vec![false; n]);
        let mut agreed = [0usize; 2];
        for k in 0..n {
            table.from_vertex(k, &mut dist, &mut joins);
            for m in k + 1..n {
                let d = table.xy(m) - table.xy(k);
                let expected = may_join(&table.ends[k], &table.ends[m], d, d.norm());
                assert_eq!(dist[m].to_bits(), d.norm().to_bits(), "{k} {m}");
                assert_eq!(joins[m], expected, "{k} {m}");
                agreed[usize::from(expected)] += 1;
            }
        }
        assert!(agreed[0] > 1000 && agreed[1] > 1000, "{agreed:?}");
    }
}
