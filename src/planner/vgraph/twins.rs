//! Which height slices of an inter-layer flight the same-layer pass already found free: where
//! both ends have a twin on a layer (a vertex at exactly the same place in the plane) and the
//! two twins see each other, the flight's stretch in that layer lies on their segment.

use super::LocalVertex;

/// Per vertex its twin on every layer, and per vertex what it sees on its own layer. The local
/// graph's vertices are contour corners and samples, whose segments start where they stand, so
/// twins' segments are the same in the plane.
pub(super) struct Twins {
    slots: usize,
    /// `twin[v * slots + k]`: the vertex of slot k at v's place, or `NONE`.
    twin: Vec<u32>,
    /// Vertex v's same-layer partners are `partners[starts[v]..starts[v + 1]]`, sorted.
    starts: Vec<usize>,
    partners: Vec<u32>,
}

const NONE: u32 = u32::MAX;

/// A slot past the last one a mask of `u64` can name is never known free.
const MASK_SLOTS: usize = u64::BITS as usize;

impl Twins {
    /// The twins of `vertices` over `slots` layers; `seen[v]` lists what v sees on its layer.
    pub fn new(vertices: &[LocalVertex], slots: usize, seen: &[Vec<usize>]) -> Twins {
        let place = |v: &LocalVertex| (v.position.x.to_bits(), v.position.y.to_bits(), v.slot);
        let mut by_place: Vec<_> = vertices.iter().map(|v| (place(v), v.id)).collect();
        by_place.sort_unstable();
        let mut twin = vec![NONE; vertices.len() * slots];
        // Runs of one place, each vertex of a run the twin of the others on its slot (the
        // first one there, if a slot has two at one place).
        for run in by_place.chunk_by(|p, q| (p.0 .0, p.0 .1) == (q.0 .0, q.0 .1)) {
            for &(_, v) in run {
                for &((_, _, slot), w) in run.iter().rev() {
                    twin[v as usize * slots + slot] = w;
                }
            }
        }
        let mut starts = Vec::with_capacity(seen.len() + 1);
        let mut partners = Vec::with_capacity(seen.iter().map(Vec::len).sum());
        starts.push(0);
        for list in seen {
            let first = partners.len();
            partners.extend(list.iter().map(|&w| w as u32));
            partners[first..].sort_unstable();
            starts.push(partners.len());
        }
        Twins {
            slots,
            twin,
            starts,
            partners,
        }
    }

    /// Bit k set: the stretch of the flight a–b in slot k is known to meet no obstacle.
    pub fn free_slots(&self, a: &LocalVertex, b: &LocalVertex) -> u64 {
        let (lo, hi) = (a.slot.min(b.slot), a.slot.max(b.slot).min(MASK_SLOTS - 1));
        let (ra, rb) = (self.row(a), self.row(b));
        let mut mask = 0;
        for slot in lo..=hi {
            let (ta, tb) = (ra[slot], rb[slot]);
            if ta != NONE && tb != NONE && self.sees(ta, tb) {
                mask |= 1 << slot;
            }
        }
        mask
    }

    fn row(&self, v: &LocalVertex) -> &[u32] {
        let at = v.id as usize * self.slots;
        &self.twin[at..at + self.slots]
    }

    fn sees(&self, a: u32, b: u32) -> bool {
        let list = &self.partners[self.starts[a as usize]..self.starts[a as usize + 1]];
        list.binary_search(&b).is_ok()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::vgraph::build_local_graph;
    use crate::planner::vgraph::visibility::Visibility;
    use crate::planner::Config;
    use nalgebra::Point3;

    #[test]
    fn slices_known_free_change_no_test_and_many_flights_have_some() {
        let cloud = crate::planner::test_clouds::boxes_in_rows();
        let config = Config::default();
        let stack = crate::planner::build_layers(&cloud, &Point3::new(0.0, 0.0, 1.5), &config);
        let vis = Visibility::new(&stack, &config);
        let graph = build_local_graph(&stack, &config, 0);
        let v = &graph.vertices;
        let same_layer: Vec<(u32, u32)> = graph
            .edges
            .iter()
            .copied()
            .filter(|&(a, b)| v[a as usize].slot == v[b as usize].slot)
            .collect();
        let seen = crate::planner::vgraph::farthest_first(v, &same_layer);
        let twins = Twins::new(v, stack.layers.len(), &seen);
        let corners: Vec<_> = v.iter().map(|x| vis.corner(x)).collect();
        let (mut ts, mut known) = (Vec::new(), 0);
        for i in 0..v.len() {
            for j in i + 1..v.len() {
                if v[i].slot == v[j].slot {
                    continue;
                }
                let free = twins.free_slots(&v[i], &v[j]);
                known += usize::from(free != 0);
                // Leaving out a slice that blocks the flight would change the answer.
                assert_eq!(
                    vis.sight_knowing(&corners[i], &corners[j], &mut ts, free),
                    vis.sight_with(&corners[i], &corners[j], &mut ts),
                    "{i} {j}, free slots {free:b}"
                );
            }
        }
        assert!(known > 1000, "{known} flights with a slice known free");
    }
}
