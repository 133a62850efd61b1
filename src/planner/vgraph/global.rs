//! The global visibility graph and the two-layer update (paper §IV-C): each frame's local graph
//! matched into it, every change reported as an event with its reason.
//!
//! Sample vertices stay in the local graph: they are drawn anew every frame and would pile up.

use super::visibility::Visibility;
use super::{LocalGraph, LocalVertex};
use crate::planner::config::Config;
use crate::planner::fingerprint::millimetres;
use crate::planner::geom::{normalized_or_zero, P2, V2};
use crate::planner::layers::{LayerStack, VertexKind};
use nalgebra::Point3;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};

/// A vertex of the global graph; ids are never reused.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GlobalVertex {
    pub id: u64,
    pub layer: i32,
    /// The mean of the recent observations.
    pub position: Point3<f64>,
    pub kind: VertexKind,
    pub surface_dirs: [V2; 2],
    /// The last `position_filter` observations, oldest first.
    pub observations: Vec<Observation>,
    /// Frames in a row the window should have seen it and did not.
    pub misses: u32,
    pub created_frame: u64,
}

/// One frame's sighting of a global vertex: where its local corner was, and how the outline
/// ran from there.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Observation {
    pub position: Point3<f64>,
    pub surface_dirs: [V2; 2],
}

impl Observation {
    pub fn of(lv: &LocalVertex) -> Observation {
        Observation {
            position: lv.position,
            surface_dirs: lv.surface_dirs,
        }
    }
}

impl GlobalVertex {
    pub fn xy(&self) -> P2 {
        P2::new(self.position.x, self.position.y)
    }
}

/// Why the graph changed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Reason {
    /// A corner seen where the graph had none.
    NewCorner,
    /// The filtered position followed a new observation.
    Refiltered,
    /// The window should have seen it for `remove_after_misses` frames and did not.
    Unseen,
    /// Its two ends saw each other in this frame's local graph.
    Visible,
    /// Both ends were in the window and the local graph did not connect them for
    /// `edge_remove_after_misses` frames in a row.
    NotVisible,
    /// Both ends were in the window and a known obstacle now lies between them.
    Blocked,
    /// One of its ends was removed.
    EndRemoved,
}

/// One change to the global graph.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum GraphEvent {
    VertexCreated {
        id: u64,
        layer: i32,
        position: [f64; 3],
        kind: VertexKind,
        reason: Reason,
    },
    VertexMoved {
        id: u64,
        from: [f64; 3],
        to: [f64; 3],
        reason: Reason,
    },
    VertexRemoved {
        id: u64,
        misses: u32,
        reason: Reason,
    },
    EdgeAdded {
        a: u64,
        b: u64,
        reason: Reason,
    },
    EdgeRemoved {
        a: u64,
        b: u64,
        reason: Reason,
    },
}

#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct GlobalGraph {
    pub next_id: u64,
    pub vertices: BTreeMap<u64, GlobalVertex>,
    /// `(lo, hi)` id pairs.
    pub edges: BTreeSet<(u64, u64)>,
    /// Frames in a row an edge in view was not in the local graph, for edges that have missed.
    #[serde(default)]
    pub edge_misses: BTreeMap<(u64, u64), u32>,
}

/// A global vertex this far inside the window should have been seen, m: nearer the edge the
/// crop may have cut its corner away.
const SEEN_MARGIN: f64 = 1.0;

/// Buckets of vertex ids by (layer, cell) with cells of the match radius, for neighbour lookups.
struct Buckets {
    cell: f64,
    map: BTreeMap<(i32, i64, i64), Vec<u64>>,
}

impl Buckets {
    fn new(cell: f64) -> Buckets {
        Buckets {
            cell,
            map: BTreeMap::new(),
        }
    }

    fn key(&self, layer: i32, p: P2) -> (i32, i64, i64) {
        (
            layer,
            (p.x / self.cell).floor() as i64,
            (p.y / self.cell).floor() as i64,
        )
    }

    fn insert(&mut self, layer: i32, p: P2, id: u64) {
        let key = self.key(layer, p);
        self.map.entry(key).or_default().push(id);
    }

    /// Ids in the 3 × 3 cells around `p`: every vertex within one cell of it.
    fn near(&self, layer: i32, p: P2) -> impl Iterator<Item = u64> + '_ {
        let (l, cx, cy) = self.key(layer, p);
        (-1..=1)
            .flat_map(move |dy| (-1..=1).map(move |dx| (l, cx + dx, cy + dy)))
            .filter_map(|k| self.map.get(&k))
            .flatten()
            .copied()
    }
}

fn mm(p: &Point3<f64>) -> [i64; 3] {
    [millimetres(p.x), millimetres(p.y), millimetres(p.z)]
}

fn xyz(p: &Point3<f64>) -> [f64; 3] {
    [p.x, p.y, p.z]
}

/// Two observed surface directions agree when each pair is within this, deg: the original's
/// inlier margin.
const DIRECTIONS_AGREE_DEG: f64 = 10.0;

/// The surface directions a vertex keeps from its recent observations (oldest first): the
/// latest of the largest set that agree with each other, later sets winning ties. Two
/// corners within the match radius of each other (the ends of a notch between two
/// obstacles) can each match the vertex in turn; taking the latest alone would flip its
/// free cone between theirs from one frame to the next.
fn consensus_directions(seen: &[Observation]) -> [V2; 2] {
    let Some(latest) = seen.last() else {
        return [V2::zeros(); 2];
    };
    let cos_agree = DIRECTIONS_AGREE_DEG.to_radians().cos();
    let agree = |a: &Observation, b: &Observation| {
        let (a, b) = (a.surface_dirs, b.surface_dirs);
        a[0].dot(&b[0]) >= cos_agree && a[1].dot(&b[1]) >= cos_agree
    };
    let mut best = (0, 0);
    for (i, o) in seen.iter().enumerate() {
        let inliers = seen.iter().filter(|other| agree(o, other)).count();
        if inliers >= best.0 {
            best = (inliers, i);
        }
    }
    // The latest member of the chosen observation's set.
    let chosen = &seen[best.1];
    seen.iter()
        .rev()
        .find(|o| agree(chosen, o))
        .unwrap_or(latest)
        .surface_dirs
}

/// Whether a local and a global vertex may be the same corner: same kind or a pillar, and
/// facing not opposite ways.
fn compatible(local: &LocalVertex, global: &GlobalVertex) -> bool {
    let pillar = local.kind == VertexKind::Pillar || global.kind == VertexKind::Pillar;
    if !(pillar || local.kind == global.kind) {
        return false;
    }
    let facing = |d: &[V2; 2]| normalized_or_zero(d[0] + d[1]);
    pillar || facing(&local.surface_dirs).dot(&facing(&global.surface_dirs)) >= 0.0
}

impl GlobalGraph {
    pub fn new() -> GlobalGraph {
        GlobalGraph {
            next_id: 1,
            ..Default::default()
        }
    }

    /// `f` of every vertex, in id order, in a table indexed by id (`empty` where no vertex
    /// has the id): ids are dense, and a table lookup is far cheaper than a map's when every
    /// edge end needs one.
    pub fn by_id<T: Clone>(&self, empty: T, mut f: impl FnMut(&GlobalVertex) -> T) -> Vec<T> {
        let ids = self
            .vertices
            .keys()
            .next_back()
            .map_or(0, |&id| id as usize + 1);
        let mut table = vec![empty; ids];
        for v in self.vertices.values() {
            table[v.id as usize] = f(v);
        }
        table
    }

    /// Matches this frame's local graph into the global one and returns what changed, in the
    /// order it was applied.
    pub fn merge(
        &mut self,
        local: &LocalGraph,
        stack: &LayerStack,
        vis: &Visibility<'_>,
        frame: u64,
        config: &Config,
    ) -> Vec<GraphEvent> {
        let mut events = Vec::new();
        let radius = config.match_radius;
        let mut buckets = Buckets::new(radius);
        for v in self.vertices.values() {
            buckets.insert(v.layer, v.xy(), v.id);
        }
        let local_to_global =
            self.match_and_create(local, &mut buckets, frame, config, &mut events);
        let matched: BTreeSet<u64> = local_to_global.iter().flatten().copied().collect();
        self.count_misses(&matched, stack, config, &mut events);
        self.redecide_edges(local, &local_to_global, stack, vis, config, &mut events);
        events
    }

    fn match_and_create(
        &mut self,
        local: &LocalGraph,
        buckets: &mut Buckets,
        frame: u64,
        config: &Config,
        events: &mut Vec<GraphEvent>,
    ) -> Vec<Option<u64>> {
        let radius = config.match_radius;
        let merged = |v: &&LocalVertex| v.kind != VertexKind::Sample;
        // Every (distance, local, global) pair in reach, closest first: a greedy one-to-one
        // assignment in that order gives each global vertex its nearest local corner.
        let mut pairs: Vec<(f64, u32, u64)> = Vec::new();
        for lv in local.vertices.iter().filter(merged) {
            for gid in buckets.near(lv.layer, lv.xy()) {
                let gv = &self.vertices[&gid];
                let d = (gv.xy() - lv.xy()).norm();
                if d < radius && compatible(lv, gv) {
                    pairs.push((d, lv.id, gid));
                }
            }
        }
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
        let mut local_to_global: Vec<Option<u64>> = vec![None; local.vertices.len()];
        let mut taken = BTreeSet::new();
        for (_, lid, gid) in pairs {
            if local_to_global[lid as usize].is_none() && taken.insert(gid) {
                local_to_global[lid as usize] = Some(gid);
            }
        }
        for lv in local.vertices.iter().filter(merged) {
            match local_to_global[lv.id as usize] {
                Some(gid) => self.observe(gid, lv, config, events),
                None => {
                    // A corner within reach of a vertex already there is that vertex's, even
                    // when it matched another: keeps a layer's vertices a radius apart.
                    let crowded = buckets
                        .near(lv.layer, lv.xy())
                        .any(|gid| (self.vertices[&gid].xy() - lv.xy()).norm() < radius);
                    if !crowded {
                        let gid = self.create(lv, frame, events);
                        buckets.insert(lv.layer, lv.xy(), gid);
                        local_to_global[lv.id as usize] = Some(gid);
                    }
                }
            }
        }
        local_to_global
    }

    fn observe(
        &mut self,
        gid: u64,
        lv: &LocalVertex,
        config: &Config,
        events: &mut Vec<GraphEvent>,
    ) {
        let Some(gv) = self.vertices.get_mut(&gid) else {
            return;
        };
        gv.observations.push(Observation::of(lv));
        if gv.observations.len() > config.position_filter {
            gv.observations.remove(0);
        }
        let n = gv.observations.len() as f64;
        let sum = gv
            .observations
            .iter()
            .fold(nalgebra::Vector3::zeros(), |acc, o| acc + o.position.coords);
        let mean = Point3::from(sum / n);
        gv.misses = 0;
        gv.surface_dirs = consensus_directions(&gv.observations);
        // Reported whenever its millimetres change, so the events alone rebuild every
        // snapshot exactly (`airfar diff` relies on it).
        if mm(&mean) != mm(&gv.position) {
            events.push(GraphEvent::VertexMoved {
                id: gid,
                from: xyz(&gv.position),
                to: xyz(&mean),
                reason: Reason::Refiltered,
            });
        }
        gv.position = mean;
    }

    fn create(&mut self, lv: &LocalVertex, frame: u64, events: &mut Vec<GraphEvent>) -> u64 {
        let id = self.next_id.max(1);
        self.next_id = id + 1;
        self.vertices.insert(
            id,
            GlobalVertex {
                id,
                layer: lv.layer,
                position: lv.position,
                kind: lv.kind,
                surface_dirs: lv.surface_dirs,
                observations: vec![Observation::of(lv)],
                misses: 0,
                created_frame: frame,
            },
        );
        events.push(GraphEvent::VertexCreated {
            id,
            layer: lv.layer,
            position: xyz(&lv.position),
            kind: lv.kind,
            reason: Reason::NewCorner,
        });
        id
    }

    /// Whether the frame's layers covered the vertex well inside the window.
    fn in_view(v: &GlobalVertex, stack: &LayerStack) -> bool {
        let o = stack.window_origin;
        let (x, y) = (v.position.x - o.x, v.position.y - o.y);
        let hi = stack.window_size - SEEN_MARGIN;
        stack.slot(v.layer).is_some() && x > SEEN_MARGIN && y > SEEN_MARGIN && x < hi && y < hi
    }

    fn count_misses(
        &mut self,
        matched: &BTreeSet<u64>,
        stack: &LayerStack,
        config: &Config,
        events: &mut Vec<GraphEvent>,
    ) {
        let mut doomed = Vec::new();
        for v in self.vertices.values_mut() {
            if matched.contains(&v.id) || !Self::in_view(v, stack) {
                continue;
            }
            v.misses += 1;
            if v.misses >= config.remove_after_misses {
                doomed.push((v.id, v.misses));
            }
        }
        if doomed.is_empty() {
            return;
        }
        // One pass over the edges: each goes with its lower doomed end, as if the doomed were
        // removed one by one in id order.
        let mut edges_of: BTreeMap<u64, Vec<(u64, u64)>> = BTreeMap::new();
        let is_doomed = |id: &u64| doomed.binary_search_by_key(id, |d| d.0).is_ok();
        for &(a, b) in &self.edges {
            if is_doomed(&a) {
                edges_of.entry(a).or_default().push((a, b));
            } else if is_doomed(&b) {
                edges_of.entry(b).or_default().push((a, b));
            }
        }
        for (id, misses) in doomed {
            for (a, b) in edges_of.remove(&id).unwrap_or_default() {
                self.edges.remove(&(a, b));
                self.edge_misses.remove(&(a, b));
                events.push(GraphEvent::EdgeRemoved {
                    a,
                    b,
                    reason: Reason::EndRemoved,
                });
            }
            self.vertices.remove(&id);
            events.push(GraphEvent::VertexRemoved {
                id,
                misses,
                reason: Reason::Unseen,
            });
        }
    }

    /// Edges with both ends in view take this frame's verdict; edges reaching outside are kept.
    /// An edge the local graph did not make this time goes at once if an obstacle now blocks
    /// it, and after a few frames in a row otherwise: the local graph's budgets and the noise
    /// of the contours would make it flicker.
    fn redecide_edges(
        &mut self,
        local: &LocalGraph,
        local_to_global: &[Option<u64>],
        stack: &LayerStack,
        vis: &Visibility<'_>,
        config: &Config,
        events: &mut Vec<GraphEvent>,
    ) {
        let alive = |id: &u64| self.vertices.contains_key(id);
        let mut seen: Vec<(u64, u64)> = local
            .edges
            .iter()
            .filter_map(|&(i, j)| {
                let (a, b) = (local_to_global[i as usize]?, local_to_global[j as usize]?);
                (a != b && alive(&a) && alive(&b)).then_some((a.min(b), a.max(b)))
            })
            .collect();
        seen.sort_unstable();
        seen.dedup();
        let in_view = self.by_id(false, |v| Self::in_view(v, stack));
        let viewed = |id: u64| in_view.get(id as usize).copied().unwrap_or(false);
        // Both lists are sorted: one walk splits the known edges into seen and unseen and
        // leaves the seen edges that are new.
        let mut unseen = Vec::new();
        let mut fresh = Vec::new();
        let mut next_seen = seen.iter().copied().peekable();
        for &e in &self.edges {
            while let Some(s) = next_seen.next_if(|s| *s < e) {
                fresh.push(s);
            }
            if next_seen.next_if_eq(&e).is_none() && viewed(e.0) && viewed(e.1) {
                unseen.push(e);
            }
        }
        fresh.extend(next_seen);
        // Global id → this frame's corner, so a re-test uses the very corners the local graph
        // tested (filtered positions sit a little off the contour).
        let mut corner_of: BTreeMap<u64, &LocalVertex> = BTreeMap::new();
        for (lv, gid) in local.vertices.iter().zip(local_to_global) {
            if let Some(gid) = gid {
                corner_of.insert(*gid, lv);
            }
        }
        for (a, b) in unseen {
            let blocked = match (corner_of.get(&a), corner_of.get(&b)) {
                (Some(ca), Some(cb)) => !vis.visible(ca, cb),
                // An end not seen this frame: its vertex is on its way out; let misses decide.
                _ => false,
            };
            let misses = self.edge_misses.entry((a, b)).or_insert(0);
            *misses += 1;
            let reason = if blocked {
                Reason::Blocked
            } else if *misses >= config.edge_remove_after_misses {
                Reason::NotVisible
            } else {
                continue;
            };
            self.edge_misses.remove(&(a, b));
            self.edges.remove(&(a, b));
            events.push(GraphEvent::EdgeRemoved { a, b, reason });
        }
        if !self.edge_misses.is_empty() {
            for e in &seen {
                self.edge_misses.remove(e);
            }
        }
        for e in fresh {
            self.edges.insert(e);
            events.push(GraphEvent::EdgeAdded {
                a: e.0,
                b: e.1,
                reason: Reason::Visible,
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{consensus_directions, Observation};
    use crate::planner::geom::V2;
    use nalgebra::Point3;

    /// Observations at the origin with these surface directions, oldest first.
    fn seen(dirs: &[[V2; 2]]) -> Vec<Observation> {
        dirs.iter()
            .map(|&surface_dirs| Observation {
                position: Point3::origin(),
                surface_dirs,
            })
            .collect()
    }

    #[test]
    fn a_vertex_keeps_the_directions_most_of_its_observations_agree_on() {
        let west_south = [V2::new(-1.0, 0.0), V2::new(0.0, -1.0)];
        let east_south = [V2::new(1.0, 0.0), V2::new(0.0, -1.0)];
        let tilted = [V2::new(-0.999, 0.0447), V2::new(0.0, -1.0)];
        // All agree: the latest, as it tracks slow drift.
        assert_eq!(consensus_directions(&seen(&[west_south, tilted])), tilted);
        // The neighbouring corner matched last, once: the majority's latest stays.
        let mostly_west = seen(&[west_south, tilted, west_south, east_south]);
        assert_eq!(consensus_directions(&mostly_west), west_south);
        // It took over: now it is the majority.
        let mostly_east = seen(&[west_south, east_south, east_south, east_south]);
        assert_eq!(consensus_directions(&mostly_east), east_south);
        // A tie goes to the later set.
        let tie = seen(&[west_south, east_south]);
        assert_eq!(consensus_directions(&tie), east_south);
        assert_eq!(consensus_directions(&[]), [V2::zeros(); 2]);
    }
}
