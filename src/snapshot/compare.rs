//! Two replays side by side, frame by frame: the frames where they part, the first of them,
//! and the graph delta where both sides keep a graph.

use super::graph::GraphDelta;
use super::summary::FrameLine;
use serde::Serialize;
use std::collections::BTreeMap;

/// A frame where the two sides disagree, or that only one of them has; deltas are b − a.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrameDelta {
    pub frame: u64,
    pub a: Option<FrameLine>,
    pub b: Option<FrameLine>,
    pub vertices_delta: i64,
    pub edges_delta: i64,
    pub path_mm_delta: i64,
}

/// The graphs of both sides at one frame.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GraphAt {
    pub frame: u64,
    /// False when the first divergent frame has no graph on both sides and this is the next
    /// frame that does.
    pub at_divergence: bool,
    pub tolerance_mm: f64,
    pub path_mm_a: Vec<[i64; 3]>,
    pub path_mm_b: Vec<[i64; 3]>,
    pub delta: GraphDelta,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    pub identical: bool,
    pub first_divergent_frame: Option<u64>,
    pub frames_a: usize,
    pub frames_b: usize,
    /// Every frame that differs, in frame order.
    pub frames: Vec<FrameDelta>,
    /// The last frame both agree on before the divergence.
    pub last_shared: Option<FrameLine>,
    pub graph: Option<GraphAt>,
    /// What side b alone did at the first divergent frame, from the graph both sides had after
    /// the frame before: set by `golden check`, whose golden keeps no graph there.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub step: Option<GraphAt>,
}

impl Comparison {
    /// The frame-by-frame comparison, aligned on frame index; `graph` is left for the caller,
    /// who knows where each side keeps its graphs.
    pub fn of_frames(a: &[FrameLine], b: &[FrameLine]) -> Comparison {
        let frames = frame_deltas(a, b);
        let first = frames.first().map(|d| d.frame);
        let last_shared = a
            .iter()
            .take_while(|f| first.is_none_or(|k| f.frame < k))
            .last()
            .filter(|_| first.is_some())
            .cloned();
        Comparison {
            identical: frames.is_empty(),
            first_divergent_frame: frames.first().map(|d| d.frame),
            frames_a: a.len(),
            frames_b: b.len(),
            frames,
            last_shared,
            graph: None,
            step: None,
        }
    }
}

pub fn frame_deltas(a: &[FrameLine], b: &[FrameLine]) -> Vec<FrameDelta> {
    let mut both: BTreeMap<u64, (Option<&FrameLine>, Option<&FrameLine>)> = BTreeMap::new();
    for f in a {
        both.entry(f.frame).or_default().0 = Some(f);
    }
    for f in b {
        both.entry(f.frame).or_default().1 = Some(f);
    }
    both.into_iter()
        .filter(|(_, (x, y))| match (x, y) {
            (Some(x), Some(y)) => !x.same_result(y),
            _ => true,
        })
        .map(|(frame, (x, y))| {
            let d = |get: fn(&FrameLine) -> i64| match (x, y) {
                (Some(x), Some(y)) => get(y) - get(x),
                _ => 0,
            };
            FrameDelta {
                frame,
                vertices_delta: d(|f| f.vertices as i64),
                edges_delta: d(|f| f.edges as i64),
                path_mm_delta: d(|f| f.path_mm),
                a: x.cloned(),
                b: y.cloned(),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(frame: u64, fingerprint: &str, vertices: u64) -> FrameLine {
        FrameLine {
            frame,
            stamp_ns: frame * 100,
            fingerprint: fingerprint.into(),
            vertices,
            edges: 2 * vertices,
            path_initial_mm: 5_000,
            path_mm: 4_000 + vertices as i64,
            outcome: "found".into(),
        }
    }

    #[test]
    fn the_first_frame_that_differs_is_named_and_later_ones_listed() {
        let a = [line(0, "a0", 10), line(1, "a1", 12), line(2, "a2", 12)];
        let b = [line(0, "a0", 10), line(1, "b1", 13), line(2, "b2", 12)];
        let c = Comparison::of_frames(&a, &b);
        assert!(!c.identical);
        assert_eq!(c.first_divergent_frame, Some(1));
        assert_eq!(c.frames.len(), 2);
        assert_eq!(
            (
                c.frames[0].vertices_delta,
                c.frames[0].edges_delta,
                c.frames[0].path_mm_delta
            ),
            (1, 2, 1)
        );
        assert!(Comparison::of_frames(&a, &a).identical);
    }

    #[test]
    fn a_frame_only_one_side_has_is_a_difference() {
        let a = [line(0, "a0", 10), line(1, "a1", 12)];
        let c = Comparison::of_frames(&a, &a[..1]);
        assert_eq!(c.first_divergent_frame, Some(1));
        assert!(c.frames[0].b.is_none());
    }
}
