//! The canonical graph of one frame (ids, layers, millimetres, kinds), read from a snapshot or
//! rebuilt from a run's events, and what changed between two of them.

use super::SnapshotError;
use crate::planner::fingerprint::millimetres;
use crate::planner::vgraph::global::GraphEvent;
use crate::replay::canonical::{kind_name, Snapshot};
use crate::replay::trace::EventLine;
use serde::Serialize;
use std::collections::{BTreeMap, BTreeSet};
use std::io::BufRead;
use std::path::Path;

#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Vertex {
    pub layer: i32,
    pub mm: [i64; 3],
    pub kind: String,
}

#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Graph {
    pub vertices: BTreeMap<u64, Vertex>,
    pub edges: BTreeSet<(u64, u64)>,
}

fn mm(p: &[f64; 3]) -> [i64; 3] {
    p.map(millimetres)
}

impl Graph {
    pub fn of_snapshot(snapshot: &Snapshot) -> Graph {
        Graph {
            vertices: snapshot
                .vertices
                .iter()
                .map(|v| {
                    let vertex = Vertex {
                        layer: v.layer,
                        mm: v.mm,
                        kind: v.kind.clone(),
                    };
                    (v.id, vertex)
                })
                .collect(),
            edges: snapshot.edges.iter().copied().collect(),
        }
    }

    /// One change of the global graph, as the planner reported it.
    pub fn apply(&mut self, event: &GraphEvent) {
        match event {
            GraphEvent::VertexCreated {
                id,
                layer,
                position,
                kind,
                ..
            } => {
                let vertex = Vertex {
                    layer: *layer,
                    mm: mm(position),
                    kind: kind_name(*kind),
                };
                self.vertices.insert(*id, vertex);
            }
            GraphEvent::VertexMoved { id, to, .. } => {
                if let Some(v) = self.vertices.get_mut(id) {
                    v.mm = mm(to);
                }
            }
            GraphEvent::VertexRemoved { id, .. } => {
                self.vertices.remove(id);
            }
            GraphEvent::EdgeAdded { a, b, .. } => {
                self.edges.insert((*a.min(b), *a.max(b)));
            }
            GraphEvent::EdgeRemoved { a, b, .. } => {
                self.edges.remove(&(*a.min(b), *a.max(b)));
            }
        }
    }
}

/// A run's events.jsonl read forward: the graph as it stands after any frame, for frames asked
/// for in increasing order, holding one graph and one line at a time.
pub struct EventCursor {
    path: std::path::PathBuf,
    lines: std::iter::Enumerate<std::io::Lines<std::io::BufReader<std::fs::File>>>,
    /// The first event not applied yet, of a later frame than the last one asked for.
    ahead: Option<EventLine>,
    graph: Graph,
}

impl EventCursor {
    pub fn open(path: &Path) -> Result<EventCursor, SnapshotError> {
        let file = std::fs::File::open(path).map_err(SnapshotError::io(path))?;
        Ok(EventCursor {
            path: path.to_path_buf(),
            lines: std::io::BufReader::new(file).lines().enumerate(),
            ahead: None,
            graph: Graph::default(),
        })
    }

    fn next_event(&mut self) -> Result<Option<EventLine>, SnapshotError> {
        if let Some(e) = self.ahead.take() {
            return Ok(Some(e));
        }
        for (i, line) in self.lines.by_ref() {
            let line = line.map_err(SnapshotError::io(&self.path))?;
            if line.trim().is_empty() {
                continue;
            }
            return serde_json::from_str(&line).map(Some).map_err(|e| {
                SnapshotError::Input(format!(
                    "{}: line {}: not an event ({e})",
                    self.path.display(),
                    i + 1
                ))
            });
        }
        Ok(None)
    }

    /// The graph after `frame`: every event up to and including it applied.
    pub fn after(&mut self, frame: u64) -> Result<&Graph, SnapshotError> {
        while let Some(event) = self.next_event()? {
            if event.frame > frame {
                self.ahead = Some(event);
                break;
            }
            self.graph.apply(&event.event);
        }
        Ok(&self.graph)
    }
}

/// The graph after each of `frames`, rebuilt by applying a run's events.jsonl from its first
/// frame on. A frame after the last event gets the graph as the events leave it.
pub fn graphs_from_events(
    path: &Path,
    frames: &BTreeSet<u64>,
) -> Result<BTreeMap<u64, Graph>, SnapshotError> {
    let mut cursor = EventCursor::open(path)?;
    let mut graphs = BTreeMap::new();
    for &frame in frames {
        graphs.insert(frame, cursor.after(frame)?.clone());
    }
    Ok(graphs)
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Moved {
    pub id: u64,
    pub from_mm: [i64; 3],
    pub to_mm: [i64; 3],
    pub distance_mm: f64,
}

#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Retyped {
    pub id: u64,
    pub from: Vertex,
    pub to: Vertex,
}

/// What changed from graph `a` to graph `b`. Ids are only an identity up to the divergence:
/// after it the same corner may get another id. So a vertex that sits on the same layer, has the
/// same kind and lies within the tolerance of one on the other side is the same vertex, whatever
/// its id (`vertices_renumbered` when the ids differ); only vertices left over are compared by
/// id (moved, retyped) or counted as added and removed. Edges are compared through that matching.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct GraphDelta {
    pub vertices_added: Vec<(u64, Vertex)>,
    pub vertices_removed: Vec<(u64, Vertex)>,
    pub vertices_moved: Vec<Moved>,
    pub vertices_retyped: Vec<Retyped>,
    /// (id in a, id in b).
    pub vertices_renumbered: Vec<(u64, u64)>,
    /// In b's ids.
    pub edges_added: Vec<(u64, u64)>,
    /// In a's ids.
    pub edges_removed: Vec<(u64, u64)>,
}

impl GraphDelta {
    /// Ids of a's vertices that b lacks where a has them: removed, or moved away.
    pub fn only_in_a(&self) -> BTreeSet<u64> {
        let removed = self.vertices_removed.iter().map(|v| v.0);
        removed
            .chain(self.vertices_moved.iter().map(|m| m.id))
            .collect()
    }

    /// Ids of b's vertices that a lacks where b has them: added, or moved there.
    pub fn only_in_b(&self) -> BTreeSet<u64> {
        let added = self.vertices_added.iter().map(|v| v.0);
        added
            .chain(self.vertices_moved.iter().map(|m| m.id))
            .collect()
    }

    pub fn is_empty(&self) -> bool {
        self.vertices_added.is_empty()
            && self.vertices_removed.is_empty()
            && self.vertices_moved.is_empty()
            && self.vertices_retyped.is_empty()
            && self.edges_added.is_empty()
            && self.edges_removed.is_empty()
    }
}

fn distance_mm(a: &[i64; 3], b: &[i64; 3]) -> f64 {
    let d = |k: usize| (a[k] - b[k]) as f64;
    (d(0).powi(2) + d(1).powi(2) + d(2).powi(2)).sqrt()
}

/// Pairs each vertex of `a` with the nearest unpaired vertex of `b` on the same layer, of the
/// same kind and within `tolerance_mm`, the same id first; returns a-id → b-id.
fn match_by_position(a: &Graph, b: &Graph, tolerance_mm: f64) -> BTreeMap<u64, u64> {
    let mut pairs = BTreeMap::new();
    let mut taken: BTreeSet<u64> = BTreeSet::new();
    for (id, va) in &a.vertices {
        if let Some(vb) = b.vertices.get(id) {
            if vb.layer == va.layer
                && vb.kind == va.kind
                && distance_mm(&va.mm, &vb.mm) <= tolerance_mm
            {
                pairs.insert(*id, *id);
                taken.insert(*id);
            }
        }
    }
    // The rest of b by (layer, kind), sorted by x for a window search.
    let mut by_class: BTreeMap<(i32, &str), Vec<(i64, u64)>> = BTreeMap::new();
    for (id, v) in &b.vertices {
        if !taken.contains(id) {
            by_class
                .entry((v.layer, v.kind.as_str()))
                .or_default()
                .push((v.mm[0], *id));
        }
    }
    for list in by_class.values_mut() {
        list.sort_unstable();
    }
    let reach = tolerance_mm.floor() as i64;
    let unpaired: Vec<(&u64, &Vertex)> = a
        .vertices
        .iter()
        .filter(|(id, _)| !pairs.contains_key(id))
        .collect();
    for (id, va) in unpaired {
        let Some(list) = by_class.get(&(va.layer, va.kind.as_str())) else {
            continue;
        };
        let from = list.partition_point(|&(x, _)| x < va.mm[0] - reach);
        let nearest = list[from..]
            .iter()
            .take_while(|&&(x, _)| x <= va.mm[0] + reach)
            .filter(|(_, bid)| !taken.contains(bid))
            .map(|&(_, bid)| (distance_mm(&va.mm, &b.vertices[&bid].mm), bid))
            .filter(|&(d, _)| d <= tolerance_mm)
            .min_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
        if let Some((_, bid)) = nearest {
            pairs.insert(*id, bid);
            taken.insert(bid);
        }
    }
    pairs
}

pub fn delta(a: &Graph, b: &Graph, tolerance_mm: f64) -> GraphDelta {
    let mut out = GraphDelta::default();
    let mut a_to_b = match_by_position(a, b, tolerance_mm);
    out.vertices_renumbered = a_to_b
        .iter()
        .filter(|(x, y)| x != y)
        .map(|(x, y)| (*x, *y))
        .collect();
    let paired_b: BTreeSet<u64> = a_to_b.values().copied().collect();
    // Left over on both sides under one id: the same vertex, moved or retyped.
    for (id, va) in &a.vertices {
        if a_to_b.contains_key(id) {
            continue;
        }
        let Some(vb) = b.vertices.get(id).filter(|_| !paired_b.contains(id)) else {
            out.vertices_removed.push((*id, va.clone()));
            continue;
        };
        a_to_b.insert(*id, *id);
        if va.layer != vb.layer || va.kind != vb.kind {
            out.vertices_retyped.push(Retyped {
                id: *id,
                from: va.clone(),
                to: vb.clone(),
            });
        }
        let d = distance_mm(&va.mm, &vb.mm);
        if d > tolerance_mm {
            out.vertices_moved.push(Moved {
                id: *id,
                from_mm: va.mm,
                to_mm: vb.mm,
                distance_mm: d,
            });
        }
    }
    let b_to_a: BTreeMap<u64, u64> = a_to_b.iter().map(|(x, y)| (*y, *x)).collect();
    out.vertices_added = b
        .vertices
        .iter()
        .filter(|(id, _)| !b_to_a.contains_key(id))
        .map(|(id, v)| (*id, v.clone()))
        .collect();
    // b's edges in a's ids; a vertex only b has keeps its id, offset past every id of a so it
    // cannot stand for one of a's.
    let offset = a.vertices.keys().next_back().map_or(0, |m| m + 1);
    let in_a_ids = |&(x, y): &(u64, u64)| {
        let map = |v: u64| b_to_a.get(&v).copied().unwrap_or(v.saturating_add(offset));
        let (x, y) = (map(x), map(y));
        (x.min(y), x.max(y))
    };
    let b_edges: BTreeSet<(u64, u64)> = b.edges.iter().map(in_a_ids).collect();
    out.edges_removed = a.edges.difference(&b_edges).copied().collect();
    out.edges_added = b
        .edges
        .iter()
        .filter(|e| !a.edges.contains(&in_a_ids(e)))
        .copied()
        .collect();
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vertex(layer: i32, mm: [i64; 3]) -> Vertex {
        Vertex {
            layer,
            mm,
            kind: "convex".into(),
        }
    }

    fn graph(vertices: &[(u64, Vertex)], edges: &[(u64, u64)]) -> Graph {
        Graph {
            vertices: vertices.iter().cloned().collect(),
            edges: edges.iter().copied().collect(),
        }
    }

    #[test]
    fn delta_names_added_removed_moved_and_renumbered() {
        let a = graph(
            &[
                (1, vertex(1, [0, 0, 750])),
                (2, vertex(1, [1000, 0, 750])),
                (3, vertex(2, [0, 2000, 1500])),
                (4, vertex(2, [5000, 0, 1500])),
            ],
            &[(1, 2), (2, 3), (3, 4)],
        );
        // 1 stays within the tolerance, 2 moves 3 mm, 3 comes back as 7, 4 goes, 8 is new.
        let b = graph(
            &[
                (1, vertex(1, [1, 0, 750])),
                (2, vertex(1, [1003, 0, 750])),
                (7, vertex(2, [0, 2000, 1500])),
                (8, vertex(2, [9000, 0, 1500])),
            ],
            &[(1, 2), (2, 7), (7, 8)],
        );
        let d = delta(&a, &b, 1.0);
        assert_eq!(d.vertices_moved.len(), 1);
        assert_eq!(d.vertices_moved[0].id, 2);
        assert_eq!(d.vertices_moved[0].distance_mm, 3.0);
        assert_eq!(d.vertices_renumbered, vec![(3, 7)]);
        assert_eq!(
            d.vertices_removed.iter().map(|v| v.0).collect::<Vec<_>>(),
            [4]
        );
        assert_eq!(
            d.vertices_added.iter().map(|v| v.0).collect::<Vec<_>>(),
            [8]
        );
        // 2–3 survives as 2–7; 3–4 went, 7–8 came.
        assert_eq!(d.edges_removed, vec![(3, 4)]);
        assert_eq!(d.edges_added, vec![(7, 8)]);
        assert!(delta(&a, &a, 1.0).is_empty());
    }

    #[test]
    fn ids_shifted_by_one_missing_corner_are_renumbered_not_moved() {
        let (p, q, r) = ([0, 0, 750], [4000, 0, 750], [8000, 0, 750]);
        let a = graph(&[(5, vertex(1, p)), (6, vertex(1, q))], &[(5, 6)]);
        // P is gone, so Q got id 5 and the new corner R id 6.
        let b = graph(&[(5, vertex(1, q)), (6, vertex(1, r))], &[(5, 6)]);
        let d = delta(&a, &b, 1.0);
        assert_eq!(d.vertices_renumbered, vec![(6, 5)]);
        assert!(d.vertices_moved.is_empty(), "{:?}", d.vertices_moved);
        assert_eq!(
            d.vertices_removed.iter().map(|v| v.0).collect::<Vec<_>>(),
            [5]
        );
        assert_eq!(
            d.vertices_added.iter().map(|v| v.0).collect::<Vec<_>>(),
            [6]
        );
        // Q–R is not P–Q.
        assert_eq!(
            (d.edges_added, d.edges_removed),
            (vec![(5, 6)], vec![(5, 6)])
        );
    }
}
