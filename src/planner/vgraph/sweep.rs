//! The two visibility passes of Alg. 1 over a frame's vertices: same-layer pairs slot by slot,
//! then each vertex's breadth-first walk along vertical connections. Each pass is cut into
//! fixed jobs shared out over threads and gathered in job order, so any thread count gives
//! the same graph and the same count of checks.

use super::join::JoinTable;
use super::shadows::{share_in_own_layer, Shadows};
use super::twins::Twins;
use super::visibility::{Sight, Visibility};
use super::wedge::Corner;
use super::LocalVertex;
use crate::planner::parallel::on_threads;
use std::collections::VecDeque;

/// Vertices a job of the inter-layer pass walks from.
const INTER_LAYER_JOB: usize = 64;

/// Edges a pass found, each `(lo, hi)`, and the visibility tests it made.
#[derive(Default)]
pub(super) struct Found {
    pub edges: Vec<(u32, u32)>,
    pub checks: u64,
}

impl Found {
    fn gather(parts: Vec<Found>) -> Found {
        let mut all = Found::default();
        for part in parts {
            all.edges.extend(part.edges);
            all.checks += part.checks;
        }
        all
    }
}

/// Same-layer visibility, every pair once, between corners a shortest path could join; the
/// edges that block a vertex's sight lines hide what lies behind them from its later tests.
/// Shadows stay within a slot, so slots are independent jobs. Each slot's shadows come back
/// too, in slot order, for the inter-layer pass.
pub(super) fn same_layer(
    corners: &[Corner<'_>],
    by_slot: &[Vec<usize>],
    vis: &Visibility<'_>,
    threads: usize,
) -> (Found, Vec<Shadows>) {
    // Largest slots first, so the last job to finish is a small one; the order of the parts
    // does not matter, the edges are sorted afterwards.
    let mut order: Vec<usize> = (0..by_slot.len()).collect();
    order.sort_by_key(|&slot| (std::cmp::Reverse(by_slot[slot].len()), slot));
    let parts = on_threads(order.len(), threads, |k| {
        same_layer_of_slot(corners, &by_slot[order[k]], vis)
    });
    let mut by_slot_order: Vec<_> = order.into_iter().zip(parts).collect();
    by_slot_order.sort_unstable_by_key(|&(slot, _)| slot);
    let (found, shadows) = by_slot_order.into_iter().map(|(_, part)| part).unzip();
    (Found::gather(found), shadows)
}

fn same_layer_of_slot(
    corners: &[Corner<'_>],
    slot: &[usize],
    vis: &Visibility<'_>,
) -> (Found, Shadows) {
    let mut found = Found::default();
    let mut shadows = Shadows::new(slot.len());
    let mut ts = Vec::new();
    let table = JoinTable::new(slot.iter().map(|&i| &corners[i]));
    let mut dist_from_k = vec![0.0; slot.len()];
    let mut joins = vec![false; slot.len()];
    let mut joined = vec![0u32; slot.len()];
    for (k, &i) in slot.iter().enumerate() {
        let pi = table.xy(k);
        // Pairs no shortest path uses are dropped first. The rest go in the slot's order,
        // which follows each ring around: near vertices come early enough for the edges
        // they meet to hide what lies behind (ordering by distance saved 0.3 % of the tests
        // on the benchmark frame and cost more than it saved).
        table.from_vertex(k, &mut dist_from_k, &mut joins);
        // The pairs kept, gathered without a branch a pair: whether one is kept is hard to
        // guess, and the loop below then takes each without guessing.
        let mut kept = 0;
        for (m, &joins) in joins.iter().enumerate().skip(k + 1) {
            joined[kept] = m as u32;
            kept += usize::from(joins);
        }
        for &m in &joined[..kept] {
            let m = m as usize;
            let j = slot[m];
            let pj = table.xy(m);
            let (d, dist) = (pj - pi, dist_from_k[m]);
            if shadows.hides(k, d, dist) || shadows.hides(m, -d, dist) {
                continue;
            }
            found.checks += 1;
            match vis.sight_with(&corners[i], &corners[j], &mut ts) {
                Sight::Visible => found.edges.push(ordered(i, j)),
                Sight::Crosses { from, to, .. } => {
                    shadows.cast(k, pi, from, to);
                    shadows.cast(m, pj, from, to);
                }
                Sight::Hidden => {}
            }
        }
    }
    (found, shadows)
}

/// What the inter-layer pass knows of the same-layer one: each slot's shadows, where each
/// vertex sits in its slot's list, and which pairs it found visible.
pub(super) struct SameLayerFindings<'s> {
    pub shadows: &'s [Shadows],
    pub place_in_slot: &'s [usize],
    /// Half the layer spacing, m: how far above and below its layer a segment flies in it.
    pub half_spacing: f64,
    /// The pairs it found visible, looked up through the twins of a flight's ends.
    pub twins: &'s Twins,
}

impl SameLayerFindings<'_> {
    /// Whether a shadow of either end hides the other: contour corners, whose segments start
    /// where they stand. Both ends' flights share one length and one rise, worked out once.
    fn hide(&self, a: &Corner<'_>, b: &Corner<'_>) -> bool {
        let (va, vb) = (a.vertex, b.vertex);
        let d = vb.xy() - va.xy();
        let rise = (vb.position.z - va.position.z).abs();
        let reach = d.norm() * share_in_own_layer(rise, self.half_spacing);
        let hides = |from: &LocalVertex, towards| {
            self.shadows[from.slot].hides(self.place_in_slot[from.id as usize], towards, reach)
        };
        hides(va, d) || hides(vb, -d)
    }
}

/// Inter-layer visibility: from each vertex, the vertical connections of what it sees on its
/// own layer (`seen`, in the order its walk takes them), breadth first, within `budget`
/// vertices a walk. The walks do not depend on what the tests find, so they run first and a
/// pair that both of its ends reach is tested once, unless the same-layer shadows already
/// hide it.
pub(super) fn inter_layer(
    corners: &[Corner<'_>],
    seen: &[Vec<usize>],
    neighbours: &[Vec<usize>],
    budget: usize,
    shadows: &SameLayerFindings<'_>,
    vis: &Visibility<'_>,
    threads: usize,
) -> Found {
    let n = corners.len();
    let walked = on_threads(n.div_ceil(INTER_LAYER_JOB), threads, |job| {
        let first = job * INTER_LAYER_JOB;
        let slot_of = |v: usize| corners[v].vertex.slot;
        walk_pairs(
            first..(first + INTER_LAYER_JOB).min(n),
            seen,
            neighbours,
            budget,
            slot_of,
        )
    });
    let pairs = sorted_unique(&walked, n);
    let parts = on_threads(pairs.len().div_ceil(INTER_LAYER_PAIRS), threads, |job| {
        let mut found = Found::default();
        let mut ts = Vec::new();
        let end = ((job + 1) * INTER_LAYER_PAIRS).min(pairs.len());
        for &(lo, hi) in &pairs[job * INTER_LAYER_PAIRS..end] {
            let (a, b) = (&corners[lo as usize], &corners[hi as usize]);
            if shadows.hide(a, b) {
                continue;
            }
            found.checks += 1;
            let free_slots = shadows.twins.free_slots(a.vertex, b.vertex);
            if vis.sight_knowing(a, b, &mut ts, free_slots) == Sight::Visible {
                found.edges.push((lo, hi));
            }
        }
        found
    });
    Found::gather(parts)
}

/// The pairs of all parts sorted and without repeats, each `lo` below `n`: bucketed by `lo` first, so only
/// the short list of each vertex's partners is sorted.
pub(super) fn sorted_unique(parts: &[Vec<(u32, u32)>], n: usize) -> Vec<(u32, u32)> {
    let pairs = || parts.iter().flatten().copied();
    let mut starts = vec![0usize; n + 1];
    for (lo, _) in pairs() {
        starts[lo as usize + 1] += 1;
    }
    for k in 1..=n {
        starts[k] += starts[k - 1];
    }
    let mut fill = starts.clone();
    let mut partners = vec![0u32; starts[n]];
    for (lo, hi) in pairs() {
        partners[fill[lo as usize]] = hi;
        fill[lo as usize] += 1;
    }
    let mut out = Vec::with_capacity(partners.len());
    for lo in 0..n {
        let list = &mut partners[starts[lo]..starts[lo + 1]];
        list.sort_unstable();
        let mut last = None;
        for &hi in list.iter() {
            if last != Some(hi) {
                out.push((lo as u32, hi));
                last = Some(hi);
            }
        }
    }
    out
}

/// Pairs an inter-layer pass tests in one job.
const INTER_LAYER_PAIRS: usize = 1024;

/// The pairs `(lo, hi)` on different layers that the walks from `starts` reach.
fn walk_pairs(
    starts: std::ops::Range<usize>,
    seen: &[Vec<usize>],
    neighbours: &[Vec<usize>],
    budget: usize,
    slot_of: impl Fn(usize) -> usize,
) -> Vec<(u32, u32)> {
    let mut pairs = Vec::new();
    // `visited[v] == i + 1` marks v as visited from vertex i: no clearing in between.
    let mut visited = vec![0usize; seen.len()];
    let mut queue = VecDeque::new();
    for i in starts {
        let mark = i + 1;
        visited[i] = mark;
        for &s in &seen[i] {
            visited[s] = mark;
        }
        queue.clear();
        queue.extend(seen[i].iter().copied());
        let mut left = budget;
        while let Some(x) = queue.pop_front() {
            for &y in &neighbours[x] {
                if left == 0 {
                    break;
                }
                if visited[y] == mark {
                    continue;
                }
                visited[y] = mark;
                left -= 1;
                if slot_of(y) != slot_of(i) {
                    pairs.push(ordered(i, y));
                }
                queue.push_back(y);
            }
        }
    }
    pairs
}

pub(super) fn ordered(i: usize, j: usize) -> (u32, u32) {
    (i.min(j) as u32, i.max(j) as u32)
}

#[cfg(test)]
mod tests {
    #[test]
    fn pairs_come_out_sorted_once_each_whatever_part_holds_them() {
        let parts = vec![
            vec![(3, 9), (0, 4), (3, 5), (0, 4)],
            vec![],
            vec![(3, 5), (1, 2), (0, 1), (3, 9), (0, 7)],
        ];
        let mut expected: Vec<(u32, u32)> = parts.iter().flatten().copied().collect();
        expected.sort_unstable();
        expected.dedup();
        assert_eq!(super::sorted_unique(&parts, 10), expected);
        assert!(super::sorted_unique(&[], 0).is_empty());
    }
}
