//! The iterative divide-and-conquer refinement (paper Alg. 2): the path's waypoints split
//! into odd and even subsets recursively, each subset's shortcuts cut against the contours
//! that block them, the cut points lifted over the obstacle (or lowered under one that hangs
//! from above), to the next layer's height or just over the edge of its slice, and the path
//! searched again.

use super::dijkstra::{shortest_path_testing, UntestedEdges};
use super::{connect_if_visible, path_length, slot_at, Joined, SearchResult};
use crate::planner::config::Config;
use crate::planner::geom::{cross, P2};
use crate::planner::layers::LayerStack;
use crate::planner::vgraph::shadows::Shadows;
use crate::planner::vgraph::visibility::{Sight, Visibility};
use crate::planner::vgraph::LocalVertex;
use nalgebra::Point3;
use std::collections::VecDeque;

/// Candidates at one height closer than this in the plane to one already inserted are the
/// same candidate, m. At other heights they are not: a candidate at a layer's height and one
/// at the edge of its slice, at the same place, lead to different flights.
const SAME_CANDIDATE: f64 = 0.5;

/// Heights closer than this are one, m.
const SAME_HEIGHT: f64 = 1e-3;

/// Refines `result` in place for `config.refine_iterations` iterations; `path` is the initial
/// path as nodes of `joined.graph`.
pub(crate) fn refine(
    joined: &mut Joined<'_>,
    mut path: Vec<usize>,
    stack: &LayerStack,
    vis: &Visibility<'_>,
    config: &Config,
    result: &mut SearchResult,
) {
    let mut inserted: Vec<usize> = Vec::new();
    // Per candidate, in the order of `inserted`, the edges found blocking its sight lines.
    let mut shadows = Shadows::new(0);
    // The contact parameters of every test, in one buffer rather than one allocation each.
    let mut ts = Vec::new();
    // The pairs of candidates, and of a candidate and a waypoint, the search may link.
    let mut untested = UntestedEdges::default();
    // Per node, its number among the candidates, if it is one.
    let mut number: Vec<Option<usize>> = Vec::new();
    for _ in 0..config.refine_iterations {
        let points: Vec<Point3<f64>> = path.iter().map(|&i| joined.graph.point(i)).collect();
        let cuts = shortcuts(path.len());
        // A shortcut that nothing blocks is an edge of its own: the search may take it. Subsets
        // of several levels share pairs, and each is tested once.
        let mut links: Vec<(usize, usize)> =
            cuts.iter().copied().filter(|&(i, j)| j > i + 1).collect();
        links.sort_unstable();
        links.dedup();
        let mut linked = false;
        for (i, j) in links {
            linked |= connect_if_visible(joined, vis, path[i], path[j]);
        }
        let mut fresh = Vec::new();
        for p in candidates(&points, &cuts, stack, vis, config.refine_max_inserts) {
            let known = inserted.iter().chain(&fresh).any(|&n| {
                let q = joined.graph.point(n);
                (q.xy() - p.xy()).norm() < SAME_CANDIDATE && (q.z - p.z).abs() < SAME_HEIGHT
            });
            if known || inserted.len() + fresh.len() >= config.refine_max_inserts {
                continue;
            }
            let node = joined.add_free_node(stack, p);
            fresh.push(node);
            shadows.add_vertex();
        }
        if fresh.is_empty() && !linked {
            break;
        }
        // A new candidate may link to the path's waypoints and to every earlier candidate:
        // each such pair is an edge the search tests only if it needs it.
        let first_fresh = inserted.len();
        inserted.extend(fresh);
        number.resize(joined.graph.len(), None);
        for (c, &node) in inserted.iter().enumerate().skip(first_fresh) {
            number[node] = Some(c);
        }
        let distance = |a: usize, b: usize| (joined.graph.point(a) - joined.graph.point(b)).norm();
        // A waypoint that is an earlier candidate is linked to as one.
        let waypoints: Vec<usize> = path
            .iter()
            .copied()
            .filter(|&w| number[w].is_none())
            .collect();
        for (c, &node) in inserted.iter().enumerate().skip(first_fresh) {
            untested.add_from(node, &waypoints, |w| distance(node, w));
            untested.add_from(node, &inserted[..c], |o| distance(node, o));
        }
        let mut checks = 0;
        // The present path is still in the graph: the one found is no longer.
        let bound = path_length(&points) * (1.0 + 1e-9);
        let found = {
            let joined = &*joined;
            let mut sees = |a: usize, b: usize| {
                // At least one end is a candidate; it goes first.
                let (c, o) = if number[a].is_some() { (a, b) } else { (b, a) };
                let Some(nc) = number[c] else {
                    return false;
                };
                candidate_sees(
                    joined,
                    (vis, &mut ts),
                    &mut shadows,
                    stack,
                    (nc, c),
                    (number[o], o),
                    &mut checks,
                )
            };
            shortest_path_testing(
                &joined.graph,
                (&mut untested, bound),
                joined.robot,
                joined.goal,
                &mut sees,
            )
        };
        joined.checks += checks;
        let Some((nodes, len, expanded)) = found else {
            break;
        };
        result.expansions += expanded;
        if len + 1e-9 < result.refined_len {
            result.refined = nodes.iter().map(|&i| joined.graph.point(i)).collect();
            result.refined_len = path_length(&result.refined);
        }
        path = nodes;
    }
    result.inserted = inserted.len();
}

/// Whether candidate number `c` (the node `node`) and the node `other` see each other; `o` is
/// the other's number when it is a candidate too. Candidates are free points, and an edge
/// that blocks one's sight in its own layer hides what lies behind it from its later tests,
/// as in the local graph's sweep.
fn candidate_sees(
    joined: &Joined<'_>,
    (vis, ts): (&Visibility<'_>, &mut Vec<f64>),
    shadows: &mut Shadows,
    stack: &LayerStack,
    (c, node): (usize, usize),
    (o, other): (Option<usize>, usize),
    checks: &mut u64,
) -> bool {
    let (Some(ec), Some(eo)) = (joined.endpoint(node), joined.endpoint(other)) else {
        return false;
    };
    let slice = |v: &LocalVertex| {
        let (height, half) = (stack.layers[v.slot].height, stack.layer_spacing / 2.0);
        [height - half, height + half]
    };
    let to_o = (vis.start_of(eo), eo.position.z);
    let hidden_from_c = shadows.hides_flight(c, ec, to_o, slice(ec));
    let hidden_from_o =
        o.is_some_and(|o| shadows.hides_flight(o, eo, (ec.xy(), ec.position.z), slice(eo)));
    if hidden_from_c || hidden_from_o {
        return false;
    }
    *checks += 1;
    let sight = vis.sight_with(&vis.corner(ec), &vis.corner(eo), ts);
    let (slot_c, slot_o, at_c, at_o) = (ec.slot, eo.slot, ec.xy(), eo.xy());
    match sight {
        Sight::Visible => true,
        Sight::Crosses { from, to, slot } => {
            if slot == slot_c {
                shadows.cast(c, at_c, from, to);
            }
            if let Some(o) = o.filter(|_| slot == slot_o) {
                shadows.cast(o, at_o, from, to);
            }
            false
        }
        Sight::Hidden => false,
    }
}

/// Divide: the waypoints of a path of `n` split into the odd and the even subset (each keeping
/// both ends), recursively, until a subset has one interior waypoint left; every subset's
/// consecutive pairs are shortcuts to try, as positions along the path.
fn shortcuts(n: usize) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut queue = VecDeque::from([(0..n).collect::<Vec<usize>>()]);
    while let Some(p) = queue.pop_front() {
        if p.len() < 3 {
            continue;
        }
        let last = p.len() - 1;
        for parity in [0, 1] {
            let mut subset = vec![p[0]];
            subset.extend((1..last).filter(|i| i % 2 == parity).map(|i| p[i]));
            subset.push(p[last]);
            out.extend(subset.windows(2).map(|w| (w[0], w[1])));
            if subset.len() - 2 > 1 {
                queue.push_back(subset);
            }
        }
    }
    out
}

/// Conquer's raw material: where each shortcut runs into a contour of the layer it flies in,
/// lifted to the first layer above that is free there, and lowered to the first one below.
/// After them, while there is room, the places where a flight may change layer at little
/// cost (`switches`).
fn candidates(
    path: &[Point3<f64>],
    cuts: &[(usize, usize)],
    stack: &LayerStack,
    vis: &Visibility<'_>,
    cap: usize,
) -> Vec<Point3<f64>> {
    let mut out = Vec::new();
    let mut switches = Vec::new();
    for (a, b) in cuts.iter().map(|&(i, j)| (path[i], path[j])) {
        let (Some(sa), Some(sb)) = (slot_at(stack, a.z), slot_at(stack, b.z)) else {
            continue;
        };
        let (lo, hi) = (sa.min(sb), sa.max(sb));
        for slot in lo..=hi {
            for t in crossings(stack, vis, slot, slot, a, b) {
                let xy = plane_point_along(a, b, t);
                // Over the obstacle, or under it where it hangs from above (a beam).
                let above = (slot + 1..stack.layers.len()).find(|&s| !vis.blocked_at(s, xy));
                let below = (0..slot).rev().find(|&s| !vis.blocked_at(s, xy));
                for s in above.into_iter().chain(below) {
                    out.push(Point3::new(xy.x, xy.y, stack.layers[s].height));
                }
                // And at the edge of the next slice, where a flight crosses into it in a few
                // centimetres of climb or drop, not the whole spacing between two layers.
                if above == Some(slot + 1) {
                    switches.push(at_edge_of_slice(stack, slot + 1, slot, xy));
                }
                if slot > 0 && below == Some(slot - 1) {
                    switches.push(at_edge_of_slice(stack, slot - 1, slot, xy));
                }
                if out.len() >= cap {
                    return out;
                }
            }
        }
        // Under the edges of the layer above the highest slot flown, and over those of the
        // layer below the lowest (none below slot 0: the wrapped index is past the stack).
        let (up, down) = ((hi, hi + 1), (lo, lo.wrapping_sub(1)));
        switches.extend(switches_past_edges(stack, vis, up, a, b));
        switches.extend(switches_past_edges(stack, vis, down, a, b));
    }
    let room = cap.saturating_sub(out.len());
    out.extend(switches.into_iter().take(room));
    out
}

/// Where a flight in slot `flown` from a to b passes the edge of an obstacle of the next slot
/// up (or down), and the flown slot is free: a candidate there at the edge of the flown slice.
/// A path that flies over the cars in the slice above comes down there to pass under a beam,
/// and climbs back beyond it, at the cost of a few centimetres, not of a whole layer.
fn switches_past_edges(
    stack: &LayerStack,
    vis: &Visibility<'_>,
    (flown, next): (usize, usize),
    a: Point3<f64>,
    b: Point3<f64>,
) -> Vec<Point3<f64>> {
    if next >= stack.layers.len() {
        return Vec::new();
    }
    crossings(stack, vis, next, flown, a, b)
        .into_iter()
        .map(|t| plane_point_along(a, b, t))
        .filter(|&xy| !vis.blocked_at(flown, xy))
        .map(|xy| at_edge_of_slice(stack, flown, next, xy))
        .collect()
}

/// `xy` in slot `slot`, just inside the edge of its slice that faces slot `towards`: where a
/// segment to a point of the other slice spends almost all of its length in that one.
fn at_edge_of_slice(stack: &LayerStack, slot: usize, towards: usize, xy: P2) -> Point3<f64> {
    let reach = stack.layer_spacing / 2.0 - EDGE_OF_SLICE;
    let height = stack.layers[slot].height;
    let z = if towards > slot {
        height + reach
    } else {
        height - reach
    };
    Point3::new(xy.x, xy.y, z)
}

/// The point at `t` along a→b, in the plane: where `crossings` found it meets an edge.
fn plane_point_along(a: Point3<f64>, b: Point3<f64>, t: f64) -> P2 {
    P2::new(a.x + (b.x - a.x) * t, a.y + (b.y - a.y) * t)
}

/// How far inside a slice a candidate placed at its edge sits, m.
const EDGE_OF_SLICE: f64 = 0.01;

/// Parameters along a→b (in the plane) where it crosses an edge of a polygon of `slot`, within
/// the part of a→b that flies in the slice of slot `flown`: the same slot, for where the
/// flight runs into that layer's obstacles, or the next one, for where it passes their edges.
fn crossings(
    stack: &LayerStack,
    vis: &Visibility<'_>,
    slot: usize,
    flown: usize,
    a: Point3<f64>,
    b: Point3<f64>,
) -> Vec<f64> {
    let layer = &stack.layers[flown];
    let half = stack.layer_spacing / 2.0;
    let (t_lo, t_hi) = if (b.z - a.z).abs() < 1e-9 {
        (0.0, 1.0)
    } else {
        let at = |z: f64| (z - a.z) / (b.z - a.z);
        let (t0, t1) = (at(layer.height - half), at(layer.height + half));
        (t0.min(t1).max(0.0), t0.max(t1).min(1.0))
    };
    let (pa, pb) = (P2::new(a.x, a.y), P2::new(b.x, b.y));
    let d = pb - pa;
    let mut ts = Vec::new();
    vis.edges_near(slot, pa, pb, |p, q| {
        let e = q - p;
        let denom = cross(d, e);
        if denom.abs() < 1e-12 {
            return;
        }
        let t = cross(p - pa, e) / denom;
        let u = cross(p - pa, d) / denom;
        if (0.0..=1.0).contains(&u) && t >= t_lo && t <= t_hi {
            ts.push(t);
        }
    });
    ts.sort_by(f64::total_cmp);
    ts
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shortcuts_follow_the_odd_even_split() {
        let xs = shortcuts(6);
        // Odd interior {2, 4} and even interior {1, 3}, then their halves.
        assert!(xs.contains(&(0, 2)) && xs.contains(&(2, 4)) && xs.contains(&(4, 5)));
        assert!(xs.contains(&(0, 1)) && xs.contains(&(1, 3)) && xs.contains(&(3, 5)));
        assert!(xs.contains(&(0, 4)) && xs.contains(&(0, 3)));
    }
}
