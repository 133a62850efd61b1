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
    let mut candidates: Vec<(f64, u32)> = Vec::new();
    for pair in by_slot.windows(2) {
        let (below, above) = (&pair[0], &pair[1]);
        // The layer above by x: only the stretch within the radius in x can hold a neighbour.
        let mut above_by_x: Vec<(f64, usize)> =
            above.iter().map(|&j| (vertices[j].position.x, j)).collect();
        above_by_x.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        for &i in below {
            let v = &vertices[i];
            if v.kind == VertexKind::Sample {
                continue;
            }
            // A little wider than the radius, so rounding never drops one the test would keep.
            let reach = config.vertical_radius + 1e-9;
            let x = v.position.x;
            let from = above_by_x.partition_point(|&(ax, _)| ax < x - reach);
            candidates.clear();
            candidates.extend(
                above_by_x[from..]
                    .iter()
                    .take_while(|&&(ax, _)| ax <= x + reach)
                    .map(|&(_, j)| (j, (vertices[j].xy() - v.xy()).norm_squared()))
                    .filter(|&(j, d2)| {
                        d2 <= r2
                            && vertices[j].kind != VertexKind::Sample
                            && facing[i].dot(&facing[j]) >= min_cos - 1e-12
                    })
                    .map(|(j, d2)| (d2, vertices[j].id)),
            );
            // Whatever order the stretch came in, the nearest come first, ties by id.
            candidates.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            out.extend(
                candidates
                    .iter()
                    .take(config.vertical_k)
                    .map(|&(_, u)| (v.id, u)),
            );
        }
    }
    out.sort_unstable();
    out
}
