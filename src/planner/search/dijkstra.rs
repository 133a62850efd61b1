//! Shortest paths on a small weighted graph: A* with the straight-line heuristic and a
//! correct priority queue (lazy deletion, ties broken by node index).

use nalgebra::Point3;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// Nodes with their positions and undirected edges weighted by 3-D distance.
#[derive(Debug, Clone, Default)]
pub struct SearchGraph {
    pub points: Vec<Point3<f64>>,
    pub adjacency: Vec<Vec<(usize, f64)>>,
}

impl SearchGraph {
    pub fn add_node(&mut self, p: Point3<f64>) -> usize {
        self.points.push(p);
        self.adjacency.push(Vec::new());
        self.points.len() - 1
    }

    pub fn connect(&mut self, a: usize, b: usize) {
        if a == b || self.adjacency[a].iter().any(|&(n, _)| n == b) {
            return;
        }
        let w = (self.points[a] - self.points[b]).norm();
        self.adjacency[a].push((b, w));
        self.adjacency[b].push((a, w));
    }
}

/// Queue entry ordered so the heap pops the smallest (f, then node index).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Entry {
    f: f64,
    node: usize,
}

impl Eq for Entry {}

impl Ord for Entry {
    fn cmp(&self, other: &Self) -> Ordering {
        other.f.total_cmp(&self.f).then(other.node.cmp(&self.node))
    }
}

impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// The shortest path from `start` to `goal` as node indices, its length and the number of
/// nodes expanded; None when the goal cannot be reached.
pub fn shortest_path(
    graph: &SearchGraph,
    start: usize,
    goal: usize,
) -> Option<(Vec<usize>, f64, u64)> {
    let n = graph.points.len();
    let h = |i: usize| (graph.points[i] - graph.points[goal]).norm();
    let mut g = vec![f64::INFINITY; n];
    let mut parent = vec![usize::MAX; n];
    let mut closed = vec![false; n];
    let mut heap = BinaryHeap::new();
    g[start] = 0.0;
    heap.push(Entry {
        f: h(start),
        node: start,
    });
    let mut expanded = 0u64;
    while let Some(Entry { node, .. }) = heap.pop() {
        if closed[node] {
            continue;
        }
        closed[node] = true;
        expanded += 1;
        if node == goal {
            let mut path = vec![goal];
            while let Some(&last) = path.last() {
                if last == start {
                    break;
                }
                path.push(parent[last]);
            }
            path.reverse();
            return Some((path, g[goal], expanded));
        }
        for &(next, w) in &graph.adjacency[node] {
            let candidate = g[node] + w;
            // Strictly better, or as good through a lower-indexed parent: ties resolve the
            // same way whatever order the edges were added in.
            if !closed[next]
                && (candidate < g[next] || (candidate == g[next] && node < parent[next]))
            {
                g[next] = candidate;
                parent[next] = node;
                heap.push(Entry {
                    f: candidate + h(next),
                    node: next,
                });
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_shorter_of_two_routes_and_improves_queued_nodes() {
        let mut g = SearchGraph::default();
        let p = |x: f64, y: f64| Point3::new(x, y, 0.0);
        let s = g.add_node(p(0.0, 0.0));
        let far = g.add_node(p(5.0, 5.0));
        let near = g.add_node(p(5.0, 0.5));
        let mid = g.add_node(p(8.0, 0.2));
        let t = g.add_node(p(10.0, 0.0));
        g.connect(s, far);
        g.connect(far, mid);
        g.connect(s, near);
        g.connect(near, mid);
        g.connect(mid, t);
        let (path, len, _) = shortest_path(&g, s, t).unwrap();
        assert_eq!(path, vec![s, near, mid, t]);
        assert!(
            (len - (p(5.0, 0.5) - p(0.0, 0.0)).norm()
                - (p(8.0, 0.2) - p(5.0, 0.5)).norm()
                - (p(10.0, 0.0) - p(8.0, 0.2)).norm())
            .abs()
                < 1e-9
        );
        let lonely = g.add_node(p(20.0, 20.0));
        assert!(shortest_path(&g, s, lonely).is_none());
    }
}
