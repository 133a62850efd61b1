//! Vertical contour connections (paper Alg. 1, first part): each vertex joined to its K
//! nearest like-facing corners on the layer above, by exact search with ties broken by id.

use super::LocalVertex;
use crate::planner::config::Config;
use crate::planner::geom::normalized_or_zero;
use crate::planner::layers::VertexKind;

/// `(lower id, upper id)` pairs, sorted. `by_slot[s]` lists the vertex indices of slot s.
pub fn connect(
    vertices: &[LocalVertex],
    by_slot: &[Vec<usize>],
    config: &Config,
) -> Vec<(u32, u32)> {
    let r2 = config.vertical_radius * config.vertical_radius;
    let min_cos = config.vertical_max_turn.to_radians().cos();
    let facing: Vec<_> = vertices
        .iter()
        .map(|v| normalized_or_zero(v.surface_dirs[0] + v.surface_dirs[1]))
        .collect();
    let mut out = Vec::new();
    for pair in by_slot.windows(2) {
        let (below, above) = (&pair[0], &pair[1]);
        for &i in below {
            let v = &vertices[i];
            if v.kind == VertexKind::Sample {
                continue;
            }
            // Distance first: it turns most of the layer away for the price of a subtraction.
            let mut candidates: Vec<(f64, u32)> = above
                .iter()
                .map(|&j| (j, (vertices[j].xy() - v.xy()).norm_squared()))
                .filter(|&(j, d2)| {
                    d2 <= r2
                        && vertices[j].kind != VertexKind::Sample
                        && facing[i].dot(&facing[j]) >= min_cos - 1e-12
                })
                .map(|(j, d2)| (d2, vertices[j].id))
                .collect();
            candidates.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            out.extend(
                candidates
                    .into_iter()
                    .take(config.vertical_k)
                    .map(|(_, u)| (v.id, u)),
            );
        }
    }
    out.sort_unstable();
    out
}
