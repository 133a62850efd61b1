//! The life of one vertex or edge, read back from a run's events.jsonl: the frame that made
//! it, how it moved, the edges it gained and lost, and when and why it went.

use super::run::ReplayError;
use crate::planner::vgraph::global::GraphEvent;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// One line of events.jsonl.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EventLine {
    pub frame: u64,
    #[serde(flatten)]
    pub event: GraphEvent,
}

pub fn read_events(run_dir: &Path) -> Result<Vec<EventLine>, ReplayError> {
    let path = run_dir.join("events.jsonl");
    let text = std::fs::read_to_string(&path).map_err(|source| ReplayError::Io {
        path: path.clone(),
        source,
    })?;
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(i, l)| {
            serde_json::from_str(l).map_err(|e| {
                ReplayError::Input(format!(
                    "{}: line {}: not an event: {e}",
                    path.display(),
                    i + 1
                ))
            })
        })
        .collect()
}

/// Whether the event concerns vertex `id` (itself, or an edge at it).
pub fn touches_vertex(e: &GraphEvent, id: u64) -> bool {
    match *e {
        GraphEvent::VertexCreated { id: v, .. }
        | GraphEvent::VertexMoved { id: v, .. }
        | GraphEvent::VertexRemoved { id: v, .. } => v == id,
        GraphEvent::EdgeAdded { a, b, .. } | GraphEvent::EdgeRemoved { a, b, .. } => {
            a == id || b == id
        }
    }
}

/// Whether the event concerns edge a–b (in either order), or the end of one of its vertices.
pub fn touches_edge(e: &GraphEvent, a: u64, b: u64) -> bool {
    let (lo, hi) = (a.min(b), a.max(b));
    match *e {
        GraphEvent::EdgeAdded { a, b, .. } | GraphEvent::EdgeRemoved { a, b, .. } => {
            (a, b) == (lo, hi)
        }
        GraphEvent::VertexCreated { id, .. } | GraphEvent::VertexRemoved { id, .. } => {
            id == lo || id == hi
        }
        GraphEvent::VertexMoved { .. } => false,
    }
}

fn reason_words(reason: &impl Serialize) -> String {
    serde_json::to_value(reason)
        .ok()
        .and_then(|v| v.as_str().map(|s| s.replace('_', " ")))
        .unwrap_or_default()
}

fn at(p: &[f64; 3]) -> String {
    format!("({:.3}, {:.3}, {:.3})", p[0], p[1], p[2])
}

/// One event as a line a person reads.
pub fn describe(line: &EventLine) -> String {
    let f = line.frame;
    match &line.event {
        GraphEvent::VertexCreated {
            id,
            layer,
            position,
            kind,
            reason,
        } => format!(
            "frame {f}: vertex {id} created on layer {layer} at {} as {} ({})",
            at(position),
            reason_words(kind),
            reason_words(reason)
        ),
        GraphEvent::VertexMoved {
            id,
            from,
            to,
            reason,
        } => {
            let d =
                ((to[0] - from[0]).powi(2) + (to[1] - from[1]).powi(2) + (to[2] - from[2]).powi(2))
                    .sqrt();
            format!(
                "frame {f}: vertex {id} moved {:.3} m, {} → {} ({})",
                d,
                at(from),
                at(to),
                reason_words(reason)
            )
        }
        GraphEvent::VertexRemoved { id, misses, reason } => format!(
            "frame {f}: vertex {id} removed after {misses} frames in view without being seen ({})",
            reason_words(reason)
        ),
        GraphEvent::EdgeAdded { a, b, reason } => {
            format!("frame {f}: edge {a}–{b} added ({})", reason_words(reason))
        }
        GraphEvent::EdgeRemoved { a, b, reason } => {
            format!("frame {f}: edge {a}–{b} removed ({})", reason_words(reason))
        }
    }
}
