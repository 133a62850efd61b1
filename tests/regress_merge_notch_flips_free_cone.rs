//! Regression: a global vertex took the surface directions of whichever local corner matched
//! it last. Where two corners lie within the match radius of each other (the two sides of a
//! notch between parked cars) a frame that saw only the other one turned the vertex's free
//! cone by 90°, and a goal in the notch could no longer be joined to it.

mod common;

use airfar::planner::config::MapMemory;
use airfar::planner::geom::{P2, V2};
use airfar::planner::{Config, Frame, Planner};
use common::clouds::box_surface;
use nalgebra::Point3;

fn frame(index: u64, cloud: &[Point3<f64>]) -> Frame {
    Frame {
        index,
        stamp_ns: index * 100_000_000,
        cloud: cloud.to_vec(),
        robot: Point3::new(0.0, 6.0, 1.5),
        goal: None,
    }
}

#[test]
fn one_frame_of_the_neighbouring_corner_does_not_turn_a_vertex() {
    let config = Config {
        map_memory: MapMemory::Frame,
        sample_vertices: 0,
        ..Config::default()
    };
    // The box whose north-east corner is watched, and in one frame instead a box whose
    // north-west corner sits 0.3 m east of it.
    let west_box = box_surface([-4.0, -2.0, 0.0], [0.0, 2.0, 3.0], 0.1);
    let east_box = box_surface([0.3, -2.0, 0.0], [4.3, 2.0, 3.0], 0.1);
    let mut planner = Planner::new(config);
    for (index, cloud) in [&west_box, &west_box, &west_box, &east_box]
        .into_iter()
        .enumerate()
    {
        planner.step(&frame(index as u64, cloud));
    }
    // The vertex at the inflated corner on the flying layer.
    let at = P2::new(0.4, 2.4);
    let corner = planner
        .graph
        .vertices
        .values()
        .filter(|v| v.layer == 2)
        .min_by(|a, b| {
            let (da, db) = ((a.xy() - at).norm(), (b.xy() - at).norm());
            da.total_cmp(&db).then(a.id.cmp(&b.id))
        })
        .expect("a vertex on the flying layer");
    assert!((corner.xy() - at).norm() < 0.75, "{corner:?}");
    // The west box's corner: its outline runs west and south from there, and the free
    // cone opens to the north-east.
    let facing = corner.surface_dirs[0] + corner.surface_dirs[1];
    assert!(
        facing.dot(&V2::new(-1.0, -1.0)) > 1.0,
        "surface directions {:?} are not the west box's",
        corner.surface_dirs
    );
}
