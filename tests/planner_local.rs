//! Known answers of the layered map and the local graph (paper §IV-A, IV-B): box corners where
//! inflation puts them, holes, concave corners, blocked and free sight lines, vertical links.

mod common;

use airfar::planner::geom::P2;
use airfar::planner::layers::{Layer, LayerStack, Polygon, VertexKind};
use airfar::planner::vgraph::visibility::Visibility;
use airfar::planner::vgraph::LocalVertex;
use airfar::planner::{build_layers, build_local_graph, Config, LocalGraph};
use common::clouds::{box_surface, courtyard_block};
use nalgebra::{Point3, Vector2};

fn config() -> Config {
    Config {
        sample_vertices: 0,
        ..Config::default()
    }
}

/// Graph vertices of one layer (by global index) as xy points.
fn corners(stack: &LayerStack, k: i32) -> Vec<P2> {
    let layer = stack.layers.iter().find(|l| l.index == k).unwrap();
    layer
        .vertices
        .iter()
        .filter(|v| v.is_graph_vertex())
        .map(|v| v.position)
        .collect()
}

fn near(points: &[P2], x: f64, y: f64, tol: f64) -> bool {
    points.iter().any(|p| (p - P2::new(x, y)).norm() <= tol)
}

#[test]
fn one_box_has_its_four_inflated_corners_on_every_layer_it_spans() {
    let c = config();
    let cloud = box_surface([4.0, 2.0, 0.0], [8.0, 5.0, 2.0], 0.05);
    let stack = build_layers(&cloud, &Point3::new(0.0, 0.0, 1.5), &c);
    // The box reaches layers whose slab starts below its top: 0.75, 1.5 and 2.25 m.
    let spanned: Vec<i32> = stack
        .layers
        .iter()
        .filter(|l| !l.polygons.is_empty())
        .map(|l| l.index)
        .collect();
    assert_eq!(spanned, vec![1, 2, 3]);
    let r = c.robot_radius;
    for k in spanned {
        let found = corners(&stack, k);
        assert_eq!(found.len(), 4, "layer {k}: {found:?}");
        for (x, y) in [
            (4.0 - r, 2.0 - r),
            (8.0 + r, 2.0 - r),
            (8.0 + r, 5.0 + r),
            (4.0 - r, 5.0 + r),
        ] {
            assert!(
                near(&found, x, y, c.resolution),
                "layer {k}: no corner at ({x}, {y}) in {found:?}"
            );
        }
        let layer = stack.layers.iter().find(|l| l.index == k).unwrap();
        assert!(layer
            .vertices
            .iter()
            .filter(|v| v.ring == 0)
            .all(|v| v.kind == VertexKind::Convex));
    }
}

#[test]
fn a_courtyard_gives_a_polygon_with_its_hole() {
    let c = config();
    let cloud = courtyard_block(
        [0.0, 0.0, 0.0],
        [12.0, 12.0, 3.0],
        [4.0, 4.0],
        [8.0, 8.0],
        0.1,
    );
    let stack = build_layers(&cloud, &Point3::new(-6.0, -6.0, 1.5), &c);
    let layer = stack.layers.iter().find(|l| l.index == 2).unwrap();
    assert_eq!(layer.polygons.len(), 1);
    let poly = &layer.polygons[0];
    assert_eq!(poly.holes.len(), 1, "{poly:?}");
    let r = c.robot_radius;
    // The courtyard shrinks by the inflation on every side. Border following is 8-connected,
    // so on a hole it steps diagonally past each corner cell: allow a cell and a half.
    let hole = &poly.holes[0];
    assert_eq!(hole.len(), 4, "{hole:?}");
    for (x, y) in [
        (4.0 + r, 4.0 + r),
        (8.0 - r, 4.0 + r),
        (8.0 - r, 8.0 - r),
        (4.0 + r, 8.0 - r),
    ] {
        let tol = 1.5 * c.resolution;
        assert!(
            near(hole, x, y, tol),
            "hole corner ({x}, {y}) missing: {hole:?}"
        );
    }
    assert!(!poly.contains(P2::new(6.0, 6.0)), "the courtyard is free");
    assert!(poly.contains(P2::new(2.0, 2.0)), "the block is not");
    // The courtyard's corners are concave: seen from inside, nothing to bend around.
    let hole_kinds: Vec<VertexKind> = layer
        .vertices
        .iter()
        .filter(|v| v.ring == 1)
        .map(|v| v.kind)
        .collect();
    assert_eq!(hole_kinds.len(), 4);
    assert!(
        hole_kinds.iter().all(|k| *k == VertexKind::Concave),
        "{hole_kinds:?}"
    );
}

#[test]
fn an_l_shaped_wall_has_one_concave_corner_that_is_not_a_graph_vertex() {
    let c = config();
    let mut cloud = box_surface([0.0, 0.0, 0.0], [6.0, 0.2, 2.5], 0.05);
    cloud.extend(box_surface([0.0, 0.0, 0.0], [0.2, 6.0, 2.5], 0.05));
    let stack = build_layers(&cloud, &Point3::new(-5.0, 5.0, 1.5), &c);
    let layer = stack.layers.iter().find(|l| l.index == 2).unwrap();
    assert_eq!(layer.polygons.len(), 1);
    let concave: Vec<_> = layer
        .vertices
        .iter()
        .filter(|v| v.kind == VertexKind::Concave)
        .collect();
    assert_eq!(concave.len(), 1, "{:?}", layer.vertices);
    let inner = 0.2 + c.robot_radius;
    assert!((concave[0].position - P2::new(inner, inner)).norm() <= 2.0 * c.resolution);
    assert!(!concave[0].is_graph_vertex());
    // The outer corner and the two ends (two corners each) are what a path bends around.
    assert_eq!(corners(&stack, 2).len(), 5);
}

fn graph_of(cloud: &[Point3<f64>], robot: Point3<f64>) -> (LayerStack, LocalGraph) {
    let c = config();
    let stack = build_layers(cloud, &robot, &c);
    let graph = build_local_graph(&stack, &c, 0);
    (stack, graph)
}

/// Whether the graph has an edge between vertices near the two xy points on layer k.
fn has_edge(graph: &LocalGraph, k: i32, a: (f64, f64), b: (f64, f64)) -> bool {
    let find = |(x, y): (f64, f64)| {
        graph
            .vertices
            .iter()
            .find(|v| v.layer == k && (v.xy() - P2::new(x, y)).norm() < 0.2)
            .unwrap_or_else(|| panic!("no vertex near ({x}, {y}) on layer {k}"))
            .id
    };
    let (i, j) = (find(a), find(b));
    graph.edges.contains(&(i.min(j), i.max(j)))
}

#[test]
fn two_boxes_side_by_side_see_across_the_gap_but_not_through_each_other() {
    let mut cloud = box_surface([2.0, 2.0, 0.0], [4.0, 4.0, 2.0], 0.05);
    cloud.extend(box_surface([6.0, 2.0, 0.0], [8.0, 4.0, 2.0], 0.05));
    let (_, graph) = graph_of(&cloud, Point3::new(5.0, -3.0, 1.5));
    let r = 0.4;
    let (a_lo, a_hi, b_lo, b_hi) = (2.0 - r, 4.0 + r, 6.0 - r, 8.0 + r);
    let (y_lo, y_hi) = (2.0 - r, 4.0 + r);
    // Along the tops and across the gap.
    assert!(has_edge(&graph, 2, (a_hi, y_hi), (b_lo, y_hi)));
    assert!(has_edge(&graph, 2, (a_lo, y_hi), (b_lo, y_hi)));
    assert!(has_edge(&graph, 2, (a_hi, y_lo), (b_lo, y_hi)));
    assert!(has_edge(&graph, 2, (a_lo, y_lo), (a_hi, y_lo)));
    // Through box A, and through both boxes.
    assert!(!has_edge(&graph, 2, (a_lo, y_lo), (a_hi, y_hi)));
    assert!(!has_edge(&graph, 2, (a_lo, y_hi), (b_hi, y_lo)));
    assert!(!has_edge(&graph, 2, (a_lo, y_lo), (b_hi, y_hi)));
}

#[test]
fn vertical_connections_exist_only_where_an_obstacle_spans_both_layers() {
    let mut cloud = box_surface([2.0, 2.0, 0.0], [4.0, 4.0, 6.0], 0.05);
    cloud.extend(box_surface([8.0, 2.0, 0.0], [10.0, 4.0, 1.0], 0.05));
    let (_, graph) = graph_of(&cloud, Point3::new(6.0, -4.0, 2.0));
    let tall = |v: &LocalVertex| v.position.x < 6.0;
    assert!(!graph.vertical.is_empty());
    for &(lo, hi) in &graph.vertical {
        let (a, b) = (&graph.vertices[lo as usize], &graph.vertices[hi as usize]);
        assert_eq!(b.layer, a.layer + 1);
        assert_eq!(tall(a), tall(b), "a connection between different obstacles");
        assert!((a.xy() - b.xy()).norm() <= 2.0);
    }
    // The short box reaches layers 1 and 2 only: its layer-2 corners connect to nothing above.
    let short_up = graph.vertical.iter().any(|&(lo, _)| {
        let v = &graph.vertices[lo as usize];
        !tall(v) && v.layer == 2
    });
    assert!(!short_up);
    let tall_up = graph.vertical.iter().filter(|&&(lo, _)| {
        let v = &graph.vertices[lo as usize];
        tall(v) && v.layer == 2
    });
    assert_eq!(
        tall_up.count(),
        4,
        "each tall corner joins the same corner above"
    );
}

/// A hand-made three-layer stack; `middle` is an obstacle on layer 1 only.
fn three_layers(middle: Option<Polygon>) -> LayerStack {
    let layer = |k: i32, polygons: Vec<Polygon>| Layer {
        index: k,
        height: k as f64 * 0.75,
        band: [k as f64 * 0.75 - 0.75, k as f64 * 0.75 + 0.75],
        polygons,
        vertices: vec![],
    };
    LayerStack {
        window_origin: P2::new(-30.0, -30.0),
        window_size: 60.0,
        resolution: 0.15,
        layer_spacing: 0.75,
        layers: vec![
            layer(1, vec![]),
            layer(2, middle.into_iter().collect()),
            layer(3, vec![]),
        ],
    }
}

fn sample_at(slot: usize, x: f64, y: f64) -> LocalVertex {
    LocalVertex {
        id: slot as u32,
        slot,
        layer: slot as i32 + 1,
        position: Point3::new(x, y, (slot + 1) as f64 * 0.75),
        kind: VertexKind::Sample,
        surface_dirs: [Vector2::zeros(); 2],
        contour_vertex: None,
    }
}

#[test]
fn an_inter_layer_edge_through_a_middle_layer_obstacle_is_rejected() {
    let c = config();
    let slab = Polygon {
        outer: vec![
            P2::new(2.0, -1.0),
            P2::new(4.0, -1.0),
            P2::new(4.0, 1.0),
            P2::new(2.0, 1.0),
        ],
        holes: vec![],
        is_pillar: false,
    };
    let (low, high) = (sample_at(0, 0.0, 0.0), sample_at(2, 6.0, 0.0));
    let blocked = three_layers(Some(slab.clone()));
    assert!(!Visibility::new(&blocked, &c).visible(&low, &high));
    let clear = three_layers(None);
    assert!(Visibility::new(&clear, &c).visible(&low, &high));
    // The same obstacle off to the side blocks nothing.
    let mut aside = slab;
    for p in &mut aside.outer {
        p.y += 5.0;
    }
    assert!(Visibility::new(&three_layers(Some(aside)), &c).visible(&low, &high));
}
