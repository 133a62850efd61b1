//! The layered polygon map (paper §IV-A): the cloud around the robot sliced into height bands,
//! each band's obstacles outlined as polygons with holes and their vertices typed.

pub mod border;
pub mod contours;
pub mod raster;
pub mod typing;

use super::config::Config;
use super::geom::{
    crosses_ray, point_segment_distance, ring_contains, ring_perimeter, ring_sides, P2, V2,
};
use super::parallel::on_threads;
use nalgebra::Point3;
use raster::Window;
use serde::{Deserialize, Serialize};
pub use typing::VertexKind;

/// An obstacle region of one layer, in metres: the outer ring and its holes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Polygon {
    pub outer: Vec<P2>,
    pub holes: Vec<Vec<P2>>,
    pub is_pillar: bool,
}

impl Polygon {
    /// Rings in order: the outer one, then the holes.
    pub fn rings(&self) -> impl Iterator<Item = &Vec<P2>> {
        std::iter::once(&self.outer).chain(&self.holes)
    }

    /// Whether `p` lies in the obstacle itself (inside the outer ring, outside every hole).
    pub fn contains(&self, p: P2) -> bool {
        ring_contains(&self.outer, p) && !self.holes.iter().any(|h| ring_contains(h, p))
    }

    /// `contains` for each of `points`, by the same crossing test on the same sides, but
    /// each side tried only against the points at the heights it spans (found by bisection in
    /// the points sorted by height): a side by side walk for each point costs the square of a
    /// long ring's length.
    pub fn contains_each(&self, points: &[P2]) -> Vec<bool> {
        // Points whose height is not a number meet no side: `crosses_ray` finds so too.
        let mut order: Vec<usize> = (0..points.len())
            .filter(|&i| !points[i].y.is_nan())
            .collect();
        order.sort_unstable_by(|&i, &j| points[i].y.total_cmp(&points[j].y).then(i.cmp(&j)));
        let heights: Vec<f64> = order.iter().map(|&i| points[i].y).collect();
        let mut inside = vec![false; points.len()];
        let mut in_ring = vec![false; points.len()];
        for (r, ring) in self.rings().enumerate() {
            in_ring.fill(false);
            for (a, b) in ring_sides(ring) {
                // `crosses_ray` needs exactly one end above the point: lo <= y < hi.
                let (lo, hi) = (a.y.min(b.y), a.y.max(b.y));
                let first = heights.partition_point(|&y| y < lo);
                let end = heights.partition_point(|&y| y < hi);
                for &i in &order[first..end.max(first)] {
                    in_ring[i] ^= crosses_ray(a, b, points[i]);
                }
            }
            for (inside, &odd) in inside.iter_mut().zip(&in_ring) {
                // In the outer ring and in no hole.
                *inside = if r == 0 { odd } else { *inside && !odd };
            }
        }
        inside
    }

    /// The corners of the outer ring's bounding box.
    pub fn bounds(&self) -> (P2, P2) {
        let mut lo = P2::new(f64::INFINITY, f64::INFINITY);
        let mut hi = P2::new(f64::NEG_INFINITY, f64::NEG_INFINITY);
        for p in &self.outer {
            lo = P2::new(lo.x.min(p.x), lo.y.min(p.y));
            hi = P2::new(hi.x.max(p.x), hi.y.max(p.y));
        }
        (lo, hi)
    }

    /// Whether `p` lies in the obstacle and more than `margin` from its boundary: a point on
    /// the boundary itself (where graph edges may run) does not count.
    pub fn contains_deeper_than(&self, p: P2, margin: f64) -> bool {
        self.contains(p) && self.clear_of_boundary(p, margin)
    }

    /// Whether `p` lies more than `margin` from every ring side.
    pub fn clear_of_boundary(&self, p: P2, margin: f64) -> bool {
        // A side whose bounding box, grown by twice the margin, misses `p` is farther than
        // the margin whatever the rounding: only the others need the distance worked out.
        let reach = 2.0 * margin;
        let clear_of = |a: P2, b: P2| {
            let out_x = (p.x < a.x.min(b.x) - reach) | (p.x > a.x.max(b.x) + reach);
            let out_y = (p.y < a.y.min(b.y) - reach) | (p.y > a.y.max(b.y) + reach);
            out_x | out_y || point_segment_distance(p, a, b) > margin
        };
        self.rings()
            .all(|ring| ring_sides(ring).all(|(a, b)| clear_of(a, b)))
    }
}

/// A vertex of a polygon ring, with what the graph needs to know about it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ContourVertex {
    pub position: P2,
    pub polygon: usize,
    /// 0 for the outer ring, 1.. for the holes.
    pub ring: usize,
    pub index_in_ring: usize,
    pub kind: VertexKind,
    /// Unit directions along the contour, forwards and backwards.
    pub surface_dirs: [V2; 2],
    /// Where the window's edge cut an obstacle: not a real corner.
    pub on_window_edge: bool,
    /// Inside another polygon of the layer (simplification can make neighbours overlap a
    /// little): not a place to fly to.
    pub buried: bool,
}

impl ContourVertex {
    pub fn is_graph_vertex(&self) -> bool {
        self.kind.is_graph_vertex() && !self.on_window_edge && !self.buried
    }
}

/// One height band of the map.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Layer {
    /// Global layer index k; the layer's height is k × layer_spacing.
    pub index: i32,
    pub height: f64,
    /// The slab of points the layer was built from, [low, high] in metres.
    pub band: [f64; 2],
    pub polygons: Vec<Polygon>,
    pub vertices: Vec<ContourVertex>,
}

impl Layer {
    /// Whether `p` is inside any obstacle of this layer.
    pub fn blocked(&self, p: P2) -> bool {
        self.polygons.iter().any(|poly| poly.contains(p))
    }

    /// Every edge of every ring, polygon by polygon, as (from, to).
    pub fn ring_edges(&self) -> impl Iterator<Item = (P2, P2)> + '_ {
        self.polygons
            .iter()
            .flat_map(|poly| poly.rings().flat_map(|ring| ring_sides(ring)))
    }
}

/// Every layer of one frame, bottom to top, and the window they cover.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LayerStack {
    pub window_origin: P2,
    pub window_size: f64,
    pub resolution: f64,
    pub layer_spacing: f64,
    pub layers: Vec<Layer>,
}

impl LayerStack {
    /// The slot in `layers` of global layer index `k`.
    pub fn slot(&self, k: i32) -> Option<usize> {
        let first = self.layers.first()?.index;
        let slot = usize::try_from(k - first).ok()?;
        (slot < self.layers.len()).then_some(slot)
    }
}

/// Builds the layered polygon map of `points` (map frame) around `robot`.
pub fn build_layers(points: &[Point3<f64>], robot: &Point3<f64>, config: &Config) -> LayerStack {
    build_layers_on(points, robot, config, 1)
}

/// `build_layers` with the layers shared out over `threads` threads. Each layer is built by
/// one thread alone and the results are gathered in layer order, so the output is the same
/// for any thread count.
pub fn build_layers_on(
    points: &[Point3<f64>],
    robot: &Point3<f64>,
    config: &Config,
    threads: usize,
) -> LayerStack {
    let window = Window::around(robot, config);
    let indices = raster::layer_indices(robot.z, config);
    let grids = raster::rasterize(points, &window, &indices, config);
    let jobs: Vec<(i32, &raster::Grid)> = indices.iter().copied().zip(&grids).collect();
    let layers = on_threads(jobs.len(), threads, |i| {
        let (k, grid) = jobs[i];
        build_layer(k, grid, &window, config)
    });
    LayerStack {
        window_origin: window.origin,
        window_size: window.side(),
        resolution: config.resolution,
        layer_spacing: config.layer_spacing,
        layers,
    }
}

/// One layer from its raster: inflate, outline, type.
fn build_layer(k: i32, grid: &raster::Grid, window: &Window, config: &Config) -> Layer {
    let height = f64::from(k) * config.layer_spacing;
    let half = config.slab_thickness / 2.0;
    let inflated = raster::inflate(grid, config.robot_radius, config.resolution);
    let outlines = contours::outlines(
        &inflated,
        window,
        config.simplify_epsilon,
        config.min_polygon_area,
    );
    let polygons: Vec<Polygon> = outlines
        .into_iter()
        .map(|o| Polygon {
            // Square inflation by r adds 8r to a small obstacle's perimeter: compare what the
            // obstacle itself measures.
            is_pillar: ring_perimeter(&o.outer) - 8.0 * config.robot_radius
                <= config.pillar_perimeter,
            outer: o.outer,
            holes: o.holes,
        })
        .collect();
    let vertices = type_vertices(&polygons, window, config);
    Layer {
        index: k,
        height,
        band: [height - half, height + half],
        polygons,
        vertices,
    }
}

/// Surface directions and kind of every ring vertex of every polygon, in ring order.
fn type_vertices(polygons: &[Polygon], window: &Window, config: &Config) -> Vec<ContourVertex> {
    let edge_margin = 1.5 * config.resolution;
    let probe = config.resolution;
    let bounds: Vec<(P2, P2)> = polygons.iter().map(Polygon::bounds).collect();
    let buried = |own: usize, p: P2| {
        polygons
            .iter()
            .zip(&bounds)
            .enumerate()
            .any(|(j, (q, (lo, hi)))| {
                j != own
                    && p.x >= lo.x
                    && p.y >= lo.y
                    && p.x <= hi.x
                    && p.y <= hi.y
                    && q.contains_deeper_than(p, 1e-6)
            })
    };
    let mut out = Vec::new();
    for (pi, poly) in polygons.iter().enumerate() {
        // Every vertex's surface directions and the probe along their bisector, the probes
        // of the whole polygon tested at once.
        let mut dirs = Vec::new();
        let mut probes = Vec::new();
        for ring in poly.rings() {
            for (vi, &position) in ring.iter().enumerate() {
                let d = typing::surface_directions(ring, vi, config.around_distance);
                probes.push(position + typing::bisector(d) * probe);
                dirs.push(d);
            }
        }
        let probe_inside = poly.contains_each(&probes);
        let mut k = 0;
        for (ri, ring) in poly.rings().enumerate() {
            for (vi, &position) in ring.iter().enumerate() {
                let (dirs, inside) = (dirs[k], probe_inside[k]);
                k += 1;
                let mut kind = typing::classify(dirs, config.wall_angle, inside);
                if poly.is_pillar && kind == VertexKind::Convex {
                    kind = VertexKind::Pillar;
                }
                out.push(ContourVertex {
                    position,
                    polygon: pi,
                    ring: ri,
                    index_in_ring: vi,
                    kind,
                    surface_dirs: dirs,
                    on_window_edge: window.near_edge(position, edge_margin),
                    buried: buried(pi, position),
                });
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::test_clouds::box_cloud;

    #[test]
    fn contains_each_answers_as_contains_point_by_point() {
        let polygon = Polygon {
            outer: vec![
                P2::new(0.0, 0.0),
                P2::new(6.0, 0.5),
                P2::new(5.0, 5.0),
                P2::new(3.0, 2.5),
                P2::new(0.5, 6.0),
            ],
            holes: vec![
                vec![P2::new(1.0, 1.0), P2::new(2.0, 2.5), P2::new(2.5, 1.0)],
                vec![P2::new(4.0, 1.0), P2::new(5.0, 1.0), P2::new(4.5, 2.0)],
            ],
            is_pillar: false,
        };
        // A 0.25 m lattice meets ring vertices and runs along level sides, where ties are;
        // the points go in out of height order, with repeats and one not a number.
        let mut points: Vec<P2> = (0..30 * 30)
            .map(|k| {
                P2::new(
                    (k * 7 % 30) as f64 * 0.25 - 0.5,
                    (k / 30) as f64 * 0.25 - 0.5,
                )
            })
            .collect();
        points.extend_from_slice(&points.clone()[..40]);
        points.push(P2::new(1.0, f64::NAN));
        let each = polygon.contains_each(&points);
        let mut inside = 0;
        for (p, &found) in points.iter().zip(&each) {
            assert_eq!(found, polygon.contains(*p), "{p}");
            inside += usize::from(found);
        }
        assert!(inside > 100 && inside < points.len() - 100, "{inside}");
    }

    #[test]
    fn one_box_gives_its_inflated_corners_on_every_layer_it_spans() {
        let config = Config::default();
        let cloud = box_cloud([4.0, 2.0, 0.0], [8.0, 5.0, 2.0], 0.05);
        let stack = build_layers(&cloud, &Point3::new(0.0, 0.0, 1.5), &config);
        let r = config.robot_radius;
        for layer in &stack.layers {
            let spans = layer.band[0] <= 2.0;
            let corners: Vec<&ContourVertex> = layer
                .vertices
                .iter()
                .filter(|v| v.is_graph_vertex())
                .collect();
            if !spans {
                assert!(
                    layer.polygons.is_empty(),
                    "layer {} above the box",
                    layer.index
                );
                continue;
            }
            assert_eq!(layer.polygons.len(), 1, "layer {}", layer.index);
            assert!(corners.len() >= 4, "layer {}: {corners:?}", layer.index);
            // Every corner of the box, pushed out by the inflation, has a convex vertex within
            // a cell or two (the inflated corner is rounded, so allow the arc).
            for (cx, cy) in [(4.0, 2.0), (8.0, 2.0), (8.0, 5.0), (4.0, 5.0)] {
                let near = corners.iter().any(|v| {
                    let d = (v.position - P2::new(cx, cy)).norm();
                    (d - r).abs() < 0.35
                });
                assert!(
                    near,
                    "layer {}: no vertex near corner ({cx}, {cy})",
                    layer.index
                );
            }
        }
    }
}
