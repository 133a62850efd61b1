//! A uniform grid over one layer's polygon edges, so a segment is tested only against the
//! edges of the cells it passes through instead of every edge of the layer.

use super::cells::{CellLists, Cells};
#[cfg(test)]
use crate::planner::geom::segments_touch;
use crate::planner::geom::{cross, crosses_ray, ring_sides, P2, V2};
use crate::planner::layers::{Layer, Polygon};

/// One ring edge, with what every test of it needs worked out once.
#[derive(Debug, Clone, Copy)]
struct IndexedEdge {
    from: P2,
    to: P2,
    along: V2,
    length: f64,
}

/// An entry of a cell's list: which edge, its bounding box, and the first column of cells
/// the box reaches.
#[derive(Debug, Clone, Copy)]
struct Listed {
    id: u32,
    first_column: u32,
    lo: P2,
    hi: P2,
}

/// How many 64-bit words of ring parities `polygon_contains` keeps: it can count 64 times as
/// many rings.
const ODD_WORDS: usize = 16;

#[derive(Clone)]
pub struct EdgeIndex {
    grid: Cells,
    edges: Vec<IndexedEdge>,
    /// Per cell, the edges whose bounding box overlaps it.
    cells: CellLists,
    /// Beside each entry of `cells`, its edge's id and bounding box: most edges a walk meets
    /// are rejected by the box alone, read in order with the cell's other entries.
    listed: Vec<Listed>,
    /// Per polygon, per ring: the id of its first edge and its number of edges.
    rings: Vec<Vec<(u32, u32)>>,
    /// Per polygon, the last column of cells its edges reach.
    last_column: Vec<usize>,
}

impl EdgeIndex {
    /// Indexes every ring edge of `layer` over the square at `origin` of side `size`. Edges are
    /// numbered polygon by polygon, ring by ring, in ring order.
    pub fn new(layer: &Layer, origin: P2, size: f64, cell: f64) -> EdgeIndex {
        let grid = Cells::new(origin, size, cell);
        let mut edges = Vec::new();
        let mut rings = Vec::with_capacity(layer.polygons.len());
        for polygon in &layer.polygons {
            let mut of_polygon = Vec::new();
            for ring in polygon.rings() {
                of_polygon.push((edges.len() as u32, ring.len() as u32));
                edges.extend(ring_sides(ring).map(|(a, b)| IndexedEdge {
                    from: a,
                    to: b,
                    along: b - a,
                    length: (b - a).norm(),
                }));
            }
            rings.push(of_polygon);
        }
        let boxes: Vec<(P2, P2)> = edges
            .iter()
            .map(|e| {
                let (a, b) = (e.from, e.to);
                (
                    P2::new(a.x.min(b.x), a.y.min(b.y)),
                    P2::new(a.x.max(b.x), a.y.max(b.y)),
                )
            })
            .collect();
        let cells = CellLists::new(&grid, &boxes);
        let listed = cells.laid_out(|id| {
            let (lo, hi) = boxes[id as usize];
            Listed {
                id,
                first_column: grid.clamped(lo).0 as u32,
                lo,
                hi,
            }
        });
        let last_column = rings
            .iter()
            .map(|of_polygon| {
                let ids = of_polygon
                    .iter()
                    .flat_map(|&(start, len)| start..start + len);
                ids.map(|id| grid.clamped(boxes[id as usize].1).0)
                    .max()
                    .unwrap_or(0)
            })
            .collect();
        EdgeIndex {
            grid,
            edges,
            cells,
            listed,
            rings,
            last_column,
        }
    }

    /// The ids of the two edges of ring `ring` of polygon `polygon` that end at its vertex
    /// `index`: the one leaving it and the one arriving at it.
    pub fn edges_at_corner(&self, polygon: usize, ring: usize, index: usize) -> Option<[u32; 2]> {
        let &(start, len) = self.rings.get(polygon)?.get(ring)?;
        let index = u32::try_from(index).ok().filter(|&i| i < len)?;
        Some([start + index, start + (index + len - 1) % len])
    }

    /// Whether `p` lies in polygon `polygon` of the indexed layer, as `Polygon::contains` finds
    /// it: the same crossing test on the same sides, but only on those listed in `p`'s row of
    /// cells from its cell on, the only ones that can cross the ray from `p` towards +x. Each
    /// side counts once, in the first of those cells that lists it. Points off the square, and
    /// polygons of over a thousand rings, go to the polygon's own test.
    pub fn polygon_contains(&self, polygon: usize, p: P2, shape: &Polygon) -> bool {
        let rings = &self.rings[polygon];
        let side = self.grid.cell * self.grid.cols as f64;
        let q = p - self.grid.origin;
        // False for a coordinate that is not a number, too.
        let on_square = q.x > 0.0 && q.y > 0.0 && q.x < side && q.y < side;
        if rings.len() > 64 * ODD_WORDS || !on_square {
            return shape.contains(p);
        }
        let (first, end) = match (rings.first(), rings.last()) {
            (Some(f), Some(&(start, len))) => (f.0, start + len),
            _ => return false,
        };
        let (c0, row) = self.grid.clamped(p);
        // Bit j: whether ring j has crossed the ray an odd number of times. One word holds
        // a local frame's polygons; a slab with many openings, over a whole map, needs more.
        let mut odd = [0u64; ODD_WORDS];
        for c in c0..=self.last_column[polygon].max(c0) {
            for entry in &self.listed[self.cells.range(row * self.grid.cols + c)] {
                // One branch for the three tests: the polygon's, first listed here, and
                // reaching the ray's height.
                let counts_here = (entry.id >= first)
                    & (entry.id < end)
                    & ((entry.first_column as usize).max(c0) == c)
                    & (entry.lo.y <= p.y)
                    & (entry.hi.y > p.y);
                if !counts_here {
                    continue;
                }
                let edge = &self.edges[entry.id as usize];
                if crosses_ray(edge.from, edge.to, p) {
                    let ring = rings.partition_point(|&(start, _)| start <= entry.id) - 1;
                    odd[ring / 64] ^= 1 << (ring % 64);
                }
            }
        }
        // Inside the outer ring and outside every hole.
        odd[0] == 1 && odd[1..].iter().all(|&word| word == 0)
    }

    /// The edges listed in `cell`, in ring order.
    fn in_cell(&self, cell: usize) -> &[u32] {
        self.cells.of(cell)
    }

    /// Where the segment a–b meets polygon edges, as parameters in [0, 1] along it, sorted and
    /// without repeats, into `ts`: between two consecutive ones (and the ends) the segment is
    /// wholly inside or wholly outside every polygon. Returns `Crossing::Proper` as soon as the
    /// segment crosses an edge through both their interiors (it enters an obstacle there), and
    /// then `ts` is incomplete. Only the part over the indexed square is walked.
    ///
    /// The edges in `own` are left out: the ring edges that end at a corner the segment starts
    /// or ends on. They meet it only there, where the ends already split it, and a segment
    /// that runs along one leaves it at the next ring vertex, where the next edge meets it.
    pub fn contacts(&self, a: P2, b: P2, own: &[u32; 4], ts: &mut Vec<f64>) -> Crossing {
        ts.clear();
        let side = self.grid.cell * self.grid.cols as f64;
        let d = b - a;
        let len = d.norm();
        let Some((ca, cb)) = clip_to_square(a, b, self.grid.origin, side) else {
            return Crossing::None;
        };
        if len == 0.0 {
            return Crossing::None;
        }
        let (lo, hi) = (
            P2::new(ca.x.min(cb.x), ca.y.min(cb.y)),
            P2::new(ca.x.max(cb.x), ca.y.max(cb.y)),
        );
        let mut proper = None;
        self.walk_cells(ca, cb, |cell| {
            for entry in &self.listed[self.cells.range(cell)] {
                // Bounding boxes first: most edges in a cell are nowhere near the segment. One
                // branch, not four: which way it goes is hard to predict.
                let apart = (entry.hi.x < lo.x)
                    | (entry.lo.x > hi.x)
                    | (entry.hi.y < lo.y)
                    | (entry.lo.y > hi.y);
                if apart {
                    continue;
                }
                let e = entry.id;
                if own.contains(&e) {
                    continue;
                }
                let edge = &self.edges[e as usize];
                if meet(a, d, len, edge, ts) {
                    proper = Some((edge.from, edge.to));
                    return true;
                }
            }
            false
        });
        if let Some((from, to)) = proper {
            return Crossing::Proper { from, to };
        }
        ts.sort_by(f64::total_cmp);
        ts.dedup_by(|b, a| *b - *a < 1e-12);
        if ts.is_empty() {
            Crossing::None
        } else {
            Crossing::Touching
        }
    }

    /// Calls `f` with every edge listed in a cell the segment a–b passes through, each once, in
    /// the order the layer's rings list them: every edge the segment can meet, and few others.
    pub fn edges_near(&self, a: P2, b: P2, mut f: impl FnMut(P2, P2)) {
        let Some((ca, cb)) = clip_to_square(
            a,
            b,
            self.grid.origin,
            self.grid.cell * self.grid.cols as f64,
        ) else {
            return;
        };
        let mut ids = Vec::new();
        self.walk_cells(ca, cb, |cell| {
            ids.extend_from_slice(self.in_cell(cell));
            false
        });
        ids.sort_unstable();
        ids.dedup();
        for id in ids {
            let edge = &self.edges[id as usize];
            f(edge.from, edge.to);
        }
    }

    /// Visits the cells the segment passes through in order (Amanatides–Woo), until `visit`
    /// returns true.
    fn walk_cells(&self, a: P2, b: P2, mut visit: impl FnMut(usize) -> bool) {
        let (mut c, mut r) = self.grid.clamped(a);
        let (c_end, r_end) = self.grid.clamped(b);
        let d = b - a;
        let step_c: i64 = if d.x > 0.0 { 1 } else { -1 };
        let step_r: i64 = if d.y > 0.0 { 1 } else { -1 };
        let next_boundary = |pos: f64, origin: f64, idx: usize, step: i64| {
            let edge = if step > 0 { idx + 1 } else { idx };
            origin + edge as f64 * self.grid.cell - pos
        };
        let mut t_max_c = if d.x != 0.0 {
            next_boundary(a.x, self.grid.origin.x, c, step_c) / d.x
        } else {
            f64::INFINITY
        };
        let mut t_max_r = if d.y != 0.0 {
            next_boundary(a.y, self.grid.origin.y, r, step_r) / d.y
        } else {
            f64::INFINITY
        };
        let t_delta_c = if d.x != 0.0 {
            self.grid.cell / d.x.abs()
        } else {
            f64::INFINITY
        };
        let t_delta_r = if d.y != 0.0 {
            self.grid.cell / d.y.abs()
        } else {
            f64::INFINITY
        };
        // A segment crosses at most cols + rows cells; the bound also guards float drift.
        for _ in 0..=(self.grid.cols + self.grid.rows + 2) {
            if visit(r * self.grid.cols + c) || (c == c_end && r == r_end) {
                return;
            }
            if t_max_c < t_max_r {
                let next = c as i64 + step_c;
                if next < 0 || next >= self.grid.cols as i64 {
                    return;
                }
                c = next as usize;
                t_max_c += t_delta_c;
            } else {
                let next = r as i64 + step_r;
                if next < 0 || next >= self.grid.rows as i64 {
                    return;
                }
                r = next as usize;
                t_max_r += t_delta_r;
            }
        }
    }
}

/// How a segment meets a layer's edges.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Crossing {
    None,
    /// Only at edge ends, at its own ends, or along collinear overlaps.
    Touching,
    /// Through the interior of the edge from–to and of the segment.
    Proper {
        from: P2,
        to: P2,
    },
}

/// Adds to `ts` the parameters along a + t·d (|d| = `len`) where it meets `edge`: one for a
/// touch, the two ends of the overlap for a collinear edge. True for a proper crossing.
fn meet(a: P2, d: V2, len: f64, edge: &IndexedEdge, ts: &mut Vec<f64>) -> bool {
    const EPS: f64 = 1e-9;
    let e = edge.along;
    let denom = cross(d, e);
    let ap = edge.from - a;
    if denom.abs() > EPS * len * edge.length {
        let (t_num, u_num) = (cross(ap, e), cross(ap, d));
        // Most edges near a segment miss it: a numerator clearly outside [0, denom] puts t
        // or u clearly outside [-EPS, 1 + EPS], which the divisions below would also find.
        let clearly_out = |num: f64| {
            let (num, m) = (num * denom.signum(), denom.abs());
            num < -2.0 * EPS * m || num > (1.0 + 2.0 * EPS) * m
        };
        if clearly_out(t_num) || clearly_out(u_num) {
            return false;
        }
        let t = t_num / denom;
        let u = u_num / denom;
        let inside = |v: f64| v > EPS && v < 1.0 - EPS;
        if inside(t) && inside(u) {
            return true;
        }
        if (-EPS..=1.0 + EPS).contains(&t) && (-EPS..=1.0 + EPS).contains(&u) {
            ts.push(t.clamp(0.0, 1.0));
        }
        return false;
    }
    // Parallel: only a collinear edge meets the segment, along an overlap.
    if cross(ap, d).abs() > EPS * len * ap.norm().max(1.0) {
        return false;
    }
    let len2 = len * len;
    let (tp, tq) = (ap.dot(&d) / len2, (edge.to - a).dot(&d) / len2);
    let (t0, t1) = (tp.min(tq).max(0.0), tp.max(tq).min(1.0));
    if t0 <= t1 {
        ts.push(t0);
        ts.push(t1);
    }
    false
}

/// The part of segment a–b inside the square at `origin` of side `side` (Liang–Barsky).
fn clip_to_square(a: P2, b: P2, origin: P2, side: f64) -> Option<(P2, P2)> {
    let d = b - a;
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    let bounds = [
        (-d.x, a.x - origin.x),
        (d.x, origin.x + side - a.x),
        (-d.y, a.y - origin.y),
        (d.y, origin.y + side - a.y),
    ];
    for (p, q) in bounds {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    (t0 <= t1).then(|| (a + d * t0, a + d * t1))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::layers::Polygon;

    const NONE: [u32; 4] = [u32::MAX; 4];

    fn square_layer(min: (f64, f64), max: (f64, f64)) -> Layer {
        Layer {
            index: 0,
            height: 0.0,
            band: [-0.5, 0.5],
            polygons: vec![Polygon {
                outer: vec![
                    P2::new(min.0, min.1),
                    P2::new(max.0, min.1),
                    P2::new(max.0, max.1),
                    P2::new(min.0, max.1),
                ],
                holes: vec![],
                is_pillar: false,
            }],
            vertices: vec![],
        }
    }

    #[test]
    fn polygon_contains_agrees_with_the_polygons_own_test() {
        // An outer ring spanning many cells, with two holes, and a small square beside it.
        let mut layer = square_layer((20.0, 20.0), (22.0, 21.0));
        layer.polygons.insert(
            0,
            Polygon {
                outer: vec![
                    P2::new(2.0, 2.0),
                    P2::new(17.0, 3.5),
                    P2::new(16.0, 14.0),
                    P2::new(9.0, 9.0),
                    P2::new(3.0, 15.0),
                ],
                holes: vec![
                    vec![P2::new(5.0, 4.0), P2::new(7.0, 7.5), P2::new(8.0, 4.5)],
                    vec![P2::new(12.0, 5.0), P2::new(14.5, 5.0), P2::new(14.5, 8.0)],
                ],
                is_pillar: false,
            },
        );
        let index = EdgeIndex::new(&layer, P2::new(0.0, 0.0), 30.0, 1.5);
        let mut inside = 0;
        // A 0.25 m lattice meets ring vertices and cell borders exactly, where ties are.
        for i in 0..=100 {
            for j in 0..=100 {
                let p = P2::new(i as f64 * 0.25, j as f64 * 0.25);
                for (k, polygon) in layer.polygons.iter().enumerate() {
                    let found = index.polygon_contains(k, p, polygon);
                    assert_eq!(found, polygon.contains(p), "polygon {k} at {p}");
                    inside += usize::from(found);
                }
            }
        }
        assert!(inside > 1000, "{inside}");
    }

    #[test]
    fn polygon_contains_agrees_with_the_polygons_own_test_past_64_rings() {
        // A slab of 12 × 12 square openings, so most rings are past the 64th, and a ray
        // crosses a dozen of them.
        let hole = |i: usize, j: usize| {
            let (x, y) = (3.0 + i as f64 * 2.0, 3.0 + j as f64 * 2.0);
            vec![
                P2::new(x, y),
                P2::new(x, y + 1.25),
                P2::new(x + 1.25, y + 1.25),
                P2::new(x + 1.25, y),
            ]
        };
        let mut layer = square_layer((2.0, 2.0), (27.0, 27.0));
        layer.polygons[0].holes = (0..144).map(|k| hole(k % 12, k / 12)).collect();
        let index = EdgeIndex::new(&layer, P2::new(0.0, 0.0), 30.0, 1.5);
        let polygon = &layer.polygons[0];
        let mut inside = 0;
        for i in 0..=120 {
            for j in 0..=120 {
                let p = P2::new(i as f64 * 0.25 - 0.1, j as f64 * 0.25 + 0.05);
                let found = index.polygon_contains(0, p, polygon);
                assert_eq!(found, polygon.contains(p), "{p}");
                inside += usize::from(found);
            }
        }
        assert!(inside > 3000 && inside < 12000, "{inside}");
    }

    #[test]
    fn contacts_agree_with_testing_every_edge() {
        let layer = square_layer((10.0, 10.0), (12.0, 11.0));
        let index = EdgeIndex::new(&layer, P2::new(0.0, 0.0), 30.0, 1.5);
        let ring = &layer.polygons[0].outer;
        let brute = |a: P2, b: P2| (0..4).any(|i| segments_touch(a, b, ring[i], ring[(i + 1) % 4]));
        let mut k = 0u64;
        for i in 0..40 {
            for j in 0..40 {
                // A fixed scatter of segments across the window.
                k = k
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let a = P2::new(i as f64 * 0.7 + 1.0, (k >> 40) as f64 % 29.0);
                let b = P2::new(j as f64 * 0.6 + 3.0, (k >> 20) as f64 % 27.0);
                let mut ts = Vec::new();
                let met = index.contacts(a, b, &NONE, &mut ts) != Crossing::None;
                assert_eq!(met, brute(a, b), "{a} → {b}");
            }
        }
        // Along a side: the overlap's two ends.
        let mut along = Vec::new();
        let how = index.contacts(P2::new(8.0, 10.0), P2::new(14.0, 10.0), &NONE, &mut along);
        assert_eq!(how, Crossing::Touching);
        assert_eq!(along.len(), 2, "{along:?}");
        assert!((along[0] - 1.0 / 3.0).abs() < 1e-12 && (along[1] - 2.0 / 3.0).abs() < 1e-12);
        // Segments reaching far outside the indexed square are clipped, not clamped.
        let far = |a: P2, b: P2| index.contacts(a, b, &NONE, &mut Vec::new());
        assert!(matches!(
            far(P2::new(-50.0, 10.5), P2::new(80.0, 10.5)),
            Crossing::Proper { .. }
        ));
        assert_eq!(
            far(P2::new(-50.0, 12.5), P2::new(80.0, 12.5)),
            Crossing::None
        );
        assert_eq!(
            far(P2::new(-50.0, -5.0), P2::new(-40.0, 40.0)),
            Crossing::None
        );
    }
}
