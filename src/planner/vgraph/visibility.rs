//! Visibility between two graph vertices: each end's free cone, the slope limit, and the
//! segment against the polygons of every layer whose band it crosses.

use super::edge_index::EdgeIndex;
use super::LocalVertex;
use crate::planner::config::Config;
use crate::planner::geom::{angle_between, normalized_or_zero, P2, V2};
use crate::planner::layers::{LayerStack, VertexKind};

/// Everything the tests need, built once per frame.
pub struct Visibility<'a> {
    stack: &'a LayerStack,
    indexes: Vec<EdgeIndex>,
    margin: f64,
    max_slope: f64,
    /// How far an end is pushed off its own corner before the segment is tested, m.
    push_off: f64,
}

/// The cell side of the edge grid, m: a few polygon edges a cell at typical densities.
const INDEX_CELL: f64 = 1.5;

impl<'a> Visibility<'a> {
    pub fn new(stack: &'a LayerStack, config: &Config) -> Visibility<'a> {
        let indexes = stack
            .layers
            .iter()
            .map(|l| EdgeIndex::new(l, stack.window_origin, stack.window_size, INDEX_CELL))
            .collect();
        Visibility {
            stack,
            indexes,
            margin: config.free_cone_margin.to_radians(),
            max_slope: config.max_edge_slope.to_radians(),
            push_off: config.resolution,
        }
    }

    /// Whether a straight flight between the two vertices stays out of every known obstacle.
    pub fn visible(&self, a: &LocalVertex, b: &LocalVertex) -> bool {
        let (pa, pb) = (a.xy(), b.xy());
        let flat = pb - pa;
        let run = flat.norm();
        let rise = (b.position.z - a.position.z).abs();
        if rise > 0.0 && rise > run * self.max_slope.tan() {
            return false;
        }
        if run < 1e-9 {
            return a.slot == b.slot;
        }
        let dir = flat / run;
        if !self.in_free_cone(a, dir) || !self.in_free_cone(b, -dir) {
            return false;
        }
        let (qa, qb) = (self.pushed_off(a, pa), self.pushed_off(b, pb));
        let (lo, hi) = (a.slot.min(b.slot), a.slot.max(b.slot));
        (lo..=hi).all(|slot| {
            let Some((t0, t1)) = self.span_in_layer(a, b, slot) else {
                return true;
            };
            let (s0, s1) = (qa + (qb - qa) * t0, qa + (qb - qa) * t1);
            !self.indexes[slot].blocked(s0, s1, None)
        })
    }

    /// The part of the segment, as parameters in [0, 1], whose height falls in the slice of
    /// the layer at `slot`: half a spacing above and below it, so every height belongs to one
    /// layer. A same-layer segment lies wholly in its layer.
    fn span_in_layer(&self, a: &LocalVertex, b: &LocalVertex, slot: usize) -> Option<(f64, f64)> {
        if a.slot == b.slot {
            return Some((0.0, 1.0));
        }
        let h = self.stack.layers[slot].height;
        let half = self.stack.layer_spacing / 2.0;
        let (za, zb) = (a.position.z, b.position.z);
        let at = |z: f64| (z - za) / (zb - za);
        let (mut t0, mut t1) = (at(h - half), at(h + half));
        if t0 > t1 {
            std::mem::swap(&mut t0, &mut t1);
        }
        let (t0, t1) = (t0.max(0.0), t1.min(1.0));
        (t0 < t1).then_some((t0, t1))
    }

    /// An edge may leave a corner only into free space: not into the obstacle's wedge
    /// between the corner's surface directions, beyond the noise margin.
    fn in_free_cone(&self, v: &LocalVertex, dir: V2) -> bool {
        if v.kind == VertexKind::Sample {
            return true;
        }
        let [s0, s1] = v.surface_dirs;
        let bisector = normalized_or_zero(s0 + s1);
        if bisector == V2::zeros() {
            return true;
        }
        let half_wedge = angle_between(s0, s1) / 2.0;
        angle_between(dir, bisector) >= half_wedge - self.margin
    }

    /// A corner's end of a segment, moved off the obstacle along the bisector, so that the
    /// corner's own edges do not block it.
    fn pushed_off(&self, v: &LocalVertex, p: P2) -> P2 {
        if v.kind == VertexKind::Sample {
            return p;
        }
        let bisector = normalized_or_zero(v.surface_dirs[0] + v.surface_dirs[1]);
        p - bisector * self.push_off
    }

    /// Whether `p` at layer `slot` is inside a known obstacle.
    pub fn blocked_at(&self, slot: usize, p: P2) -> bool {
        self.stack.layers[slot].blocked(p)
    }
}
