//! Visibility between two graph vertices: each end's free cone, the slope limit, and the
//! straight segment against the polygons of every layer whose height slice it crosses.

use super::cells::{CellLists, Cells};
use super::depth::DepthGrid;
use super::edge_index::{Crossing, EdgeIndex};
use super::wedge::{Cone, Corner, Wedge, NO_EDGE};
use super::LocalVertex;
use crate::planner::config::Config;
use crate::planner::geom::{normalized_or_zero, P2};
use crate::planner::layers::{LayerStack, VertexKind};
use std::borrow::Cow;

/// What a visibility test found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Sight {
    Visible,
    /// Blocked by a free cone, the slope limit, or a stretch through an obstacle.
    Hidden,
    /// Blocked by crossing the polygon edge from–to of the layer at `slot` through both
    /// interiors.
    Crosses {
        from: P2,
        to: P2,
        slot: usize,
    },
}

/// The indexes of one frame's layers that every test uses, built once per frame and kept
/// with the layers they were built from.
#[derive(Clone)]
pub struct SightIndex {
    indexes: Vec<EdgeIndex>,
    depths: Vec<DepthGrid>,
    /// Per layer, per polygon: the bounding box of its outer ring.
    boxes: Vec<Vec<(P2, P2)>>,
    /// Per layer, the polygons whose box overlaps each cell of `polygon_grid`: a point is
    /// tested against those alone.
    polygon_cells: Vec<CellLists>,
    polygon_grid: Cells,
    cos_margin: f64,
    sin_margin: f64,
    max_slope_tan: f64,
    /// How far a corner that cannot name its own ring edges is pushed off them, m.
    push_off: f64,
}

/// The visibility tests over one frame's layers.
pub struct Visibility<'a> {
    stack: &'a LayerStack,
    index: Cow<'a, SightIndex>,
}

/// The cell side of the edge grid, m: one or two polygon edges a cell at garage densities, the
/// fastest of 1, 1.5, 2, 3 and 4 m on the benchmark frame.
const INDEX_CELL: f64 = 2.0;

/// A piece of a stretch whose middle lies deeper than this inside a polygon is blocked, m:
/// only rounding error keeps a piece that runs along a boundary from lying exactly on it.
const INSIDE_TOLERANCE: f64 = 1e-6;

impl SightIndex {
    pub fn new(stack: &LayerStack, config: &Config) -> SightIndex {
        let indexes = stack
            .layers
            .iter()
            .map(|l| EdgeIndex::new(l, stack.window_origin, stack.window_size, INDEX_CELL))
            .collect();
        let depths = stack
            .layers
            .iter()
            .map(|l| DepthGrid::new(l, stack.window_origin, stack.window_size))
            .collect();
        let boxes: Vec<Vec<(P2, P2)>> = stack
            .layers
            .iter()
            .map(|l| l.polygons.iter().map(|p| p.bounds()).collect())
            .collect();
        let polygon_grid = Cells::new(stack.window_origin, stack.window_size, INDEX_CELL);
        let polygon_cells = boxes
            .iter()
            .map(|b| CellLists::new(&polygon_grid, b))
            .collect();
        let margin = config.free_cone_margin.to_radians();
        SightIndex {
            indexes,
            depths,
            boxes,
            polygon_cells,
            polygon_grid,
            cos_margin: margin.cos(),
            sin_margin: margin.sin(),
            max_slope_tan: config.max_edge_slope.to_radians().tan(),
            push_off: config.resolution,
        }
    }
}

impl<'a> Visibility<'a> {
    pub fn new(stack: &'a LayerStack, config: &Config) -> Visibility<'a> {
        Visibility {
            stack,
            index: Cow::Owned(SightIndex::new(stack, config)),
        }
    }

    /// The tests over `stack` with an index built from it earlier.
    pub fn with_index(stack: &'a LayerStack, index: &'a SightIndex) -> Visibility<'a> {
        Visibility {
            stack,
            index: Cow::Borrowed(index),
        }
    }

    /// `v` with its wedge worked out, for many tests from it.
    pub fn corner<'v>(&self, v: &'v LocalVertex) -> Corner<'v> {
        let vertices = &self
            .stack
            .layers
            .get(v.slot)
            .map_or(&[][..], |l| &l.vertices[..]);
        let contour = v.contour_vertex.and_then(|i| vertices.get(i));
        Corner {
            vertex: v,
            wedge: Wedge::of(v, self.index.cos_margin, self.index.sin_margin),
            polygon: contour.map(|c| c.polygon),
            own_edges: contour
                .and_then(|c| {
                    self.index.indexes[v.slot].edges_at_corner(c.polygon, c.ring, c.index_in_ring)
                })
                .unwrap_or([NO_EDGE; 2]),
        }
    }

    /// Whether a straight flight between the two vertices stays out of every known obstacle.
    pub fn visible(&self, a: &LocalVertex, b: &LocalVertex) -> bool {
        self.visible_between(&self.corner(a), &self.corner(b))
    }

    /// `visible` for vertices whose wedges are already known.
    pub fn visible_between(&self, ca: &Corner<'_>, cb: &Corner<'_>) -> bool {
        self.sight(ca, cb) == Sight::Visible
    }

    /// The visibility test, saying which edge blocks when one is crossed outright.
    pub fn sight(&self, ca: &Corner<'_>, cb: &Corner<'_>) -> Sight {
        self.sight_with(ca, cb, &mut Vec::new())
    }

    /// `sight` with the caller's buffer for the contact parameters, for many tests in a row.
    pub fn sight_with(&self, ca: &Corner<'_>, cb: &Corner<'_>, ts: &mut Vec<f64>) -> Sight {
        self.sight_knowing(ca, cb, ts, 0)
    }

    /// `sight_with` for a flight whose stretches in the slots of the set bits of `free_slots`
    /// are already known to meet no obstacle: those go untested.
    pub fn sight_knowing(
        &self,
        ca: &Corner<'_>,
        cb: &Corner<'_>,
        ts: &mut Vec<f64>,
        free_slots: u64,
    ) -> Sight {
        let (a, b) = (ca.vertex, cb.vertex);
        let (pa, pb) = (a.xy(), b.xy());
        let flat = pb - pa;
        let run = flat.norm();
        let rise = (b.position.z - a.position.z).abs();
        if rise > 0.0 && rise > run * self.index.max_slope_tan {
            return Sight::Hidden;
        }
        if run < 1e-9 {
            return if a.slot == b.slot {
                Sight::Visible
            } else {
                Sight::Hidden
            };
        }
        let dir = flat / run;
        if ca.wedge.cone(dir) == Cone::Into || cb.wedge.cone(-dir) == Cone::Into {
            return Sight::Hidden;
        }
        let (qa, qb) = (self.end(a, pa), self.end(b, pb));
        let (lo, hi) = (a.slot.min(b.slot), a.slot.max(b.slot));
        for slot in lo..=hi {
            if (slot as u32) < u64::BITS && free_slots & (1 << slot) != 0 {
                continue;
            }
            let Some((t0, t1)) = self.span_in_layer(a, b, slot) else {
                continue;
            };
            let (s0, s1) = (qa + (qb - qa) * t0, qa + (qb - qa) * t1);
            // Only on its own layer does a stretch start or end on a corner.
            let own = |c: &Corner<'_>| {
                if c.vertex.slot == slot {
                    c.own_edges
                } else {
                    [NO_EDGE; 2]
                }
            };
            let ([a0, a1], [b0, b1]) = (own(ca), own(cb));
            let own = [a0, a1, b0, b1];
            let sight = self.stretch_sight(slot, s0, s1, &own, between_two_polygons(ca, cb), ts);
            if sight != Sight::Visible {
                return sight;
            }
        }
        Sight::Visible
    }

    /// Whether the stretch s0–s1 stays out of the polygons of the layer at `slot`. Between two
    /// consecutive places where it meets their edges it is wholly in or wholly out, so the
    /// middle of each piece decides: running along a boundary or grazing a corner is free,
    /// passing through an obstacle (even corner to corner) is not.
    fn stretch_sight(
        &self,
        slot: usize,
        s0: P2,
        s1: P2,
        own: &[u32; 4],
        between_two_polygons: bool,
        ts: &mut Vec<f64>,
    ) -> Sight {
        if let Crossing::Proper { from, to } = self.index.indexes[slot].contacts(s0, s1, own, ts) {
            return Sight::Crosses { from, to, slot };
        }
        let meets_on_the_way = ts.iter().any(|&t| t > 1e-9 && t < 1.0 - 1e-9);
        if between_two_polygons && !meets_on_the_way {
            return Sight::Visible;
        }
        if ts.first() != Some(&0.0) {
            ts.insert(0, 0.0);
        }
        if ts.last() != Some(&1.0) {
            ts.push(1.0);
        }
        let free = ts.windows(2).all(|w| {
            let t = (w[0] + w[1]) / 2.0;
            w[1] - w[0] < 1e-12 || !self.deep_inside(slot, s0 + (s1 - s0) * t)
        });
        if free {
            Sight::Visible
        } else {
            Sight::Hidden
        }
    }

    /// Where in the plane a segment from `v` starts.
    pub fn start_of(&self, v: &LocalVertex) -> P2 {
        self.end(v, v.xy())
    }

    /// Where a segment from `v` starts. A contour corner starts on itself; a corner that no
    /// longer is one of this frame's ring vertices (a global vertex, filtered over frames) is
    /// pushed off the obstacle along its bisector, as it may sit a little inside.
    fn end(&self, v: &LocalVertex, p: P2) -> P2 {
        if v.kind == VertexKind::Sample || v.contour_vertex.is_some() {
            return p;
        }
        let bisector = normalized_or_zero(v.surface_dirs[0] + v.surface_dirs[1]);
        p - bisector * self.index.push_off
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

    /// Whether `p` lies deeper than the tolerance inside any polygon of the layer at `slot`.
    fn deep_inside(&self, slot: usize, p: P2) -> bool {
        let exact = |p: P2| {
            self.polygons_around(slot, p).any(|k| {
                let polygon = &self.stack.layers[slot].polygons[k];
                self.index.indexes[slot].polygon_contains(k, p, polygon)
                    && polygon.clear_of_boundary(p, INSIDE_TOLERANCE)
            })
        };
        self.index.depths[slot].deep_inside(p, exact)
    }

    /// The polygons of the layer at `slot` whose bounding box holds `p`, by number.
    fn polygons_around(&self, slot: usize, p: P2) -> impl Iterator<Item = usize> + '_ {
        let boxes = &self.index.boxes[slot];
        let cell = self.index.polygon_grid.index_of(p);
        self.index.polygon_cells[slot]
            .of(cell)
            .iter()
            .map(|&k| k as usize)
            .filter(move |&k| {
                let (lo, hi) = boxes[k];
                p.x >= lo.x && p.y >= lo.y && p.x <= hi.x && p.y <= hi.y
            })
    }

    /// Every polygon edge of the layer at `slot` the segment a–b could meet, each once, in ring
    /// order.
    pub fn edges_near(&self, slot: usize, a: P2, b: P2, f: impl FnMut(P2, P2)) {
        self.index.indexes[slot].edges_near(a, b, f);
    }

    /// Whether `p` at layer `slot` is inside a known obstacle.
    pub fn blocked_at(&self, slot: usize, p: P2) -> bool {
        let polygons = &self.stack.layers[slot].polygons;
        self.polygons_around(slot, p)
            .any(|k| self.index.indexes[slot].polygon_contains(k, p, &polygons[k]))
    }
}

/// Whether a and b are corners of two different polygons of one layer. A segment between them
/// that meets no edge on the way lies outside every polygon: it starts and ends on two
/// boundaries, and entering any obstacle would mean crossing one.
fn between_two_polygons(a: &Corner<'_>, b: &Corner<'_>) -> bool {
    a.vertex.slot == b.vertex.slot
        && matches!((a.polygon, b.polygon), (Some(pa), Some(pb)) if pa != pb)
}
