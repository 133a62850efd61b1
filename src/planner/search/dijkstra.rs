//! Shortest paths on a small weighted graph: A* with the straight-line heuristic and a
//! correct priority queue (lazy deletion, ties broken by node index), and edges tested only
//! when the search could take them.

use nalgebra::Point3;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// The nodes and undirected edges of a map, weighted by 3-D distance, in one flat list per
/// node: built once and shared by every query on that map.
#[derive(Debug, Clone, Default)]
pub struct BaseGraph {
    points: Vec<Point3<f64>>,
    /// Node i's links are `links[starts[i]..starts[i + 1]]`.
    starts: Vec<usize>,
    links: Vec<(usize, f64)>,
}

impl BaseGraph {
    /// The graph of `points` and `edges` (pairs of indices into `points`, each once).
    pub fn new(points: Vec<Point3<f64>>, edges: &[(usize, usize)]) -> BaseGraph {
        let mut degree = vec![0usize; points.len() + 1];
        for &(a, b) in edges {
            degree[a] += 1;
            degree[b] += 1;
        }
        let mut starts = Vec::with_capacity(points.len() + 1);
        let mut total = 0;
        for d in &degree[..points.len()] {
            starts.push(total);
            total += d;
        }
        starts.push(total);
        let mut fill = starts.clone();
        let mut links = vec![(0, 0.0); total];
        for &(a, b) in edges {
            let w = (points[a] - points[b]).norm();
            links[fill[a]] = (b, w);
            fill[a] += 1;
            links[fill[b]] = (a, w);
            fill[b] += 1;
        }
        BaseGraph {
            points,
            starts,
            links,
        }
    }

    pub fn len(&self) -> usize {
        self.points.len()
    }

    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    pub fn point(&self, i: usize) -> Point3<f64> {
        self.points[i]
    }
}

/// One query's graph: the shared base plus the nodes and edges the query adds (robot, goal,
/// refinement candidates), so a query never copies the map's graph.
#[derive(Debug, Clone)]
pub struct SearchGraph<'b> {
    base: &'b BaseGraph,
    extra: Vec<Point3<f64>>,
    /// Per node, base and extra alike, the edges this query added.
    added: Vec<Vec<(usize, f64)>>,
}

impl<'b> SearchGraph<'b> {
    pub fn new(base: &'b BaseGraph) -> SearchGraph<'b> {
        SearchGraph {
            base,
            extra: Vec::new(),
            added: vec![Vec::new(); base.len()],
        }
    }

    pub fn len(&self) -> usize {
        self.base.len() + self.extra.len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    pub fn point(&self, i: usize) -> Point3<f64> {
        match i.checked_sub(self.base.len()) {
            Some(k) => self.extra[k],
            None => self.base.points[i],
        }
    }

    pub fn add_node(&mut self, p: Point3<f64>) -> usize {
        self.extra.push(p);
        self.added.push(Vec::new());
        self.len() - 1
    }

    fn base_links(&self, i: usize) -> &[(usize, f64)] {
        if i < self.base.len() {
            &self.base.links[self.base.starts[i]..self.base.starts[i + 1]]
        } else {
            &[]
        }
    }

    /// Node i's neighbours with the edge weights.
    pub fn neighbours(&self, i: usize) -> impl Iterator<Item = &(usize, f64)> {
        self.base_links(i).iter().chain(&self.added[i])
    }

    pub fn connect(&mut self, a: usize, b: usize) {
        if a == b || self.neighbours(a).any(|&(n, _)| n == b) {
            return;
        }
        let w = (self.point(a) - self.point(b)).norm();
        self.added[a].push((b, w));
        self.added[b].push((a, w));
    }
}

/// Edges a search may take once a test finds them free. Each is tested only when the search
/// could take it, and its verdict kept: most of a refinement's candidate pairs never come
/// near a shortest path, so most are never tested.
#[derive(Debug, Clone, Default)]
pub struct UntestedEdges {
    ends: Vec<(usize, usize, f64)>,
    verdicts: Vec<Option<bool>>,
    /// Per node, the numbers of its untested edges.
    at: Vec<Vec<u32>>,
}

impl UntestedEdges {
    /// Adds an edge from `node` to each of `others`, of 3-D length `weight(other)`, to be
    /// tested when the search needs it.
    pub fn add_from(&mut self, node: usize, others: &[usize], weight: impl Fn(usize) -> f64) {
        let needed = others.iter().fold(node, |m, &o| m.max(o)) + 1;
        if self.at.len() < needed {
            self.at.resize_with(needed, Vec::new);
        }
        self.ends.reserve(others.len());
        self.verdicts.reserve(others.len());
        self.at[node].reserve(others.len());
        for &other in others {
            let e = self.ends.len() as u32;
            self.ends.push((node, other, weight(other)));
            self.verdicts.push(None);
            self.at[node].push(e);
            self.at[other].push(e);
        }
    }

    /// How many edges have been tested so far.
    #[cfg(test)]
    fn tested(&self) -> usize {
        self.verdicts.iter().filter(|v| v.is_some()).count()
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

/// The search tree: per node, the length of the best way in found so far and where it comes
/// from.
struct Tree {
    g: Vec<f64>,
    parent: Vec<usize>,
}

impl Tree {
    /// Strictly better, or as good through a lower-indexed parent: ties resolve the same way
    /// whatever order the edges were added in.
    fn better(&self, next: usize, node: usize, candidate: f64) -> bool {
        candidate < self.g[next] || (candidate == self.g[next] && node < self.parent[next])
    }
}

/// The shortest path from `start` to `goal` as node indices, its length and the number of
/// nodes expanded; None when the goal cannot be reached.
pub fn shortest_path(
    graph: &SearchGraph<'_>,
    start: usize,
    goal: usize,
) -> Option<(Vec<usize>, f64, u64)> {
    let mut none = UntestedEdges::default();
    shortest_path_testing(graph, (&mut none, f64::INFINITY), start, goal, |_, _| false)
}

/// `shortest_path` over the graph's edges and those of `untested` that `free` passes, given
/// that a path no longer than `bound` is in the graph. An untested edge is tested when the
/// search settles one of its ends, unless the other is settled already, or is reached as
/// well some other way, or going over the edge to the goal costs more than `bound` even in
/// straight lines: then no shortest path takes it. So the path found is the one a search
/// over every free edge finds, with fewer tests.
pub fn shortest_path_testing(
    graph: &SearchGraph<'_>,
    (untested, bound): (&mut UntestedEdges, f64),
    start: usize,
    goal: usize,
    mut free: impl FnMut(usize, usize) -> bool,
) -> Option<(Vec<usize>, f64, u64)> {
    let n = graph.len();
    let target = graph.point(goal);
    let h = |i: usize| (graph.point(i) - target).norm();
    let mut tree = Tree {
        g: vec![f64::INFINITY; n],
        parent: vec![usize::MAX; n],
    };
    let mut closed = vec![false; n];
    let mut heap = BinaryHeap::new();
    tree.g[start] = 0.0;
    heap.push(Entry {
        f: h(start),
        node: start,
    });
    let mut expanded = 0u64;
    let reach = |heap: &mut BinaryHeap<Entry>, tree: &mut Tree, next, node, candidate| {
        tree.g[next] = candidate;
        tree.parent[next] = node;
        heap.push(Entry {
            f: candidate + h(next),
            node: next,
        });
    };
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
                path.push(tree.parent[last]);
            }
            path.reverse();
            return Some((path, tree.g[goal], expanded));
        }
        for &(next, w) in graph.neighbours(node) {
            let candidate = tree.g[node] + w;
            if !closed[next] && tree.better(next, node, candidate) {
                reach(&mut heap, &mut tree, next, node, candidate);
            }
        }
        let UntestedEdges { ends, verdicts, at } = &mut *untested;
        for &e in at.get(node).map_or(&[][..], Vec::as_slice) {
            let (a, b, w) = ends[e as usize];
            let next = if a == node { b } else { a };
            let candidate = tree.g[node] + w;
            let verdict = &mut verdicts[e as usize];
            let useless = closed[next]
                || *verdict == Some(false)
                || !tree.better(next, node, candidate)
                || candidate + h(next) > bound;
            if !useless && *verdict.get_or_insert_with(|| free(a, b)) {
                reach(&mut heap, &mut tree, next, node, candidate);
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn added_nodes_and_edges_extend_the_shared_base() {
        let p = |x: f64, y: f64| Point3::new(x, y, 0.0);
        let base = BaseGraph::new(
            vec![p(0.0, 0.0), p(4.0, 0.0), p(4.0, 3.0)],
            &[(0, 1), (1, 2)],
        );
        let mut g = SearchGraph::new(&base);
        let t = g.add_node(p(8.0, 3.0));
        g.connect(2, t);
        g.connect(t, 2);
        let (path, len, _) = shortest_path(&g, 0, t).unwrap();
        assert_eq!(path, vec![0, 1, 2, t]);
        assert!((len - 11.0).abs() < 1e-12);
        assert_eq!(
            g.neighbours(2).count(),
            2,
            "a repeated connect adds nothing"
        );
        // The base is untouched: a second query starts from it alone.
        let again = SearchGraph::new(&base);
        assert_eq!(again.len(), 3);
        assert!(shortest_path(&again, 0, 2).is_some());
    }

    #[test]
    fn finds_the_shorter_of_two_routes_and_improves_queued_nodes() {
        let base = BaseGraph::default();
        let mut g = SearchGraph::new(&base);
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

    /// Points in a 40 m square, a base graph joining near pairs, and every other pair within
    /// 25 m an untested edge whose test passes it or not, both drawn from `seed`.
    fn random_case(seed: u64) -> (BaseGraph, Vec<(usize, usize, bool)>) {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let points: Vec<Point3<f64>> = (0..60)
            .map(|_| {
                Point3::new(
                    rng.random::<f64>() * 40.0,
                    rng.random::<f64>() * 40.0,
                    rng.random::<f64>() * 3.0,
                )
            })
            .collect();
        let (mut base, mut pairs) = (Vec::new(), Vec::new());
        for a in 0..points.len() {
            for b in a + 1..points.len() {
                let d = (points[a] - points[b]).norm();
                if d < 6.0 && rng.random::<f64>() < 0.5 {
                    base.push((a, b));
                } else if d < 25.0 {
                    pairs.push((a, b, rng.random::<f64>() < 0.3));
                }
            }
        }
        (BaseGraph::new(points, &base), pairs)
    }

    #[test]
    fn testing_edges_on_demand_finds_the_path_testing_them_all_finds() {
        let mut fewer = 0;
        for seed in 0..40 {
            let (base, pairs) = random_case(seed);
            let mut every = SearchGraph::new(&base);
            let mut untested = UntestedEdges::default();
            for &(a, b, free) in &pairs {
                if free {
                    every.connect(a, b);
                }
                untested.add_from(a, &[b], |b| (base.point(a) - base.point(b)).norm());
            }
            let free_of = |a: usize, b: usize| {
                pairs
                    .iter()
                    .any(|&(p, q, free)| free && (p, q) == (a.min(b), a.max(b)))
            };
            let lazy = SearchGraph::new(&base);
            for goal in [7, 23, 59] {
                let eager = shortest_path(&every, 0, goal);
                // Unbounded, and bounded by the length of a path the graph holds.
                let known = eager
                    .as_ref()
                    .map_or(f64::INFINITY, |(_, len, _)| len * 1.001);
                for bound in [f64::INFINITY, known] {
                    let mut tests = 0;
                    let mut fresh = untested.clone();
                    let found =
                        shortest_path_testing(&lazy, (&mut fresh, bound), 0, goal, |a, b| {
                            tests += 1;
                            free_of(a, b)
                        });
                    assert_eq!(
                        eager.as_ref().map(|(p, len, _)| (p, len)),
                        found.as_ref().map(|(p, len, _)| (p, len)),
                        "seed {seed}, goal {goal}, bound {bound}"
                    );
                    assert_eq!(tests, fresh.tested(), "each edge is tested once at most");
                    fewer += usize::from(tests < pairs.len() / 2);
                }
            }
        }
        assert!(
            fewer > 200,
            "most searches test under half the edges: {fewer} of 240"
        );
    }
}
