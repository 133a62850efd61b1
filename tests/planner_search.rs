//! Known answers of the merge, the search and the refinement (paper §IV-C, §V).

mod common;

use airfar::planner::config::MapMemory;
use airfar::planner::geom::P2;
use airfar::planner::search::{path_length, Outcome, SearchResult};
use airfar::planner::vgraph::global::{GraphEvent, Reason};
use airfar::planner::{Config, Frame, Planner, StepReport};
use common::clouds::box_surface;
use nalgebra::Point3;

fn config() -> Config {
    Config {
        map_memory: MapMemory::Frame,
        sample_vertices: 0,
        ..Config::default()
    }
}

fn frame(
    index: u64,
    cloud: &[Point3<f64>],
    robot: Point3<f64>,
    goal: Option<Point3<f64>>,
) -> Frame {
    Frame {
        index,
        stamp_ns: index * 100_000_000,
        cloud: cloud.to_vec(),
        robot,
        goal,
    }
}

/// The invariants every frame must keep: vertices of a layer a match radius apart, edges
/// between live vertices only.
fn assert_invariants(planner: &Planner) {
    let g = &planner.graph;
    let vs: Vec<_> = g.vertices.values().collect();
    for (i, a) in vs.iter().enumerate() {
        for b in &vs[i + 1..] {
            if a.layer == b.layer {
                let d = (a.xy() - b.xy()).norm();
                assert!(
                    d >= planner.config.match_radius,
                    "{} and {} are {d} m apart",
                    a.id,
                    b.id
                );
            }
        }
    }
    for (a, b) in &g.edges {
        assert!(a < b && g.vertices.contains_key(a) && g.vertices.contains_key(b));
    }
}

fn run(planner: &mut Planner, f: &Frame) -> StepReport {
    let report = planner.step(f);
    assert_invariants(planner);
    assert_added_edges_are_free(planner, &report);
    report
}

/// No edge added this frame passes through a polygon the frame knew: checked by sampling
/// every 2 cm, independent of the planner's own edge index.
fn assert_added_edges_are_free(planner: &Planner, report: &StepReport) {
    let stack = planner.last_stack.as_ref().unwrap();
    let half = stack.layer_spacing / 2.0;
    for e in &report.events {
        let GraphEvent::EdgeAdded { a, b, .. } = e else {
            continue;
        };
        let (pa, pb) = (
            planner.graph.vertices[a].position,
            planner.graph.vertices[b].position,
        );
        let len = (pb - pa).norm();
        let steps = (len / 0.02).ceil() as usize;
        let skip = stack.resolution / len;
        for k in 0..=steps {
            let t = k as f64 / steps as f64;
            if t < skip || t > 1.0 - skip {
                continue;
            }
            let p = pa + (pb - pa) * t;
            for layer in stack
                .layers
                .iter()
                .filter(|l| (p.z - l.height).abs() <= half)
            {
                let inside = layer
                    .polygons
                    .iter()
                    .any(|poly| poly.contains_deeper_than(P2::new(p.x, p.y), 0.01));
                assert!(!inside, "edge {a}-{b} enters an obstacle at {p}");
            }
        }
    }
}

#[test]
fn a_wall_with_a_gap_is_passed_through_the_gap() {
    // A wall across y = 10 from x = -20 to 20, with a 3 m gap at x in [4, 7].
    let mut cloud = box_surface([-20.0, 10.0, 0.0], [4.0, 10.3, 4.0], 0.1);
    cloud.extend(box_surface([7.0, 10.0, 0.0], [20.0, 10.3, 4.0], 0.1));
    let (robot, goal) = (Point3::new(0.0, 0.0, 1.5), Point3::new(0.0, 20.0, 1.5));
    let mut p = Planner::new(config());
    let report = run(&mut p, &frame(0, &cloud, robot, Some(goal)));
    let search = report.search.unwrap();
    assert_eq!(search.outcome, Outcome::Found);
    let crossing = search
        .refined
        .windows(2)
        .find(|w| (w[0].y - 10.15) * (w[1].y - 10.15) <= 0.0)
        .expect("the path crosses the wall's line");
    let t = (10.15 - crossing[0].y) / (crossing[1].y - crossing[0].y);
    let x = crossing[0].x + t * (crossing[1].x - crossing[0].x);
    assert!(
        x > 4.0 + 0.4 && x < 7.0 - 0.4,
        "crossed the wall at x = {x}"
    );
    assert!(search.refined_len < 25.0, "{}", search.refined_len);
}

/// One frame's search from (0, 0) to (0, 10) at 1.5 m over `cloud`, which must find a path.
fn found_across(cloud: &[Point3<f64>]) -> SearchResult {
    let (robot, goal) = (Point3::new(0.0, 0.0, 1.5), Point3::new(0.0, 10.0, 1.5));
    let mut p = Planner::new(config());
    let search = run(&mut p, &frame(0, cloud, robot, Some(goal)))
        .search
        .unwrap();
    assert_eq!(search.outcome, Outcome::Found);
    search
}

/// The vertex-domain path goes around an end of the obstacles (past |x| = `half_width`), at
/// the robot's height; the refined one goes through, within that width, and some waypoint
/// of it passes `flies`.
fn assert_around_then_through(
    search: &SearchResult,
    half_width: f64,
    flies: impl Fn(&Point3<f64>) -> bool,
) {
    assert!(
        search.initial.iter().any(|q| q.x.abs() > half_width),
        "initial path {:?}",
        search.initial
    );
    assert!(
        search.refined.iter().all(|q| q.x.abs() < half_width) && search.refined.iter().any(flies),
        "{:?}",
        search.refined
    );
}

#[test]
fn a_low_box_across_the_way_is_flown_over_after_refinement() {
    // A box 1 m high and 16 m wide between robot and goal. The refined path rises over it,
    // into the slice of the layer above (from 1.875 m), whose slab does not hold it, and is
    // much shorter.
    let cloud = box_surface([-8.0, 4.0, 0.0], [8.0, 6.0, 1.0], 0.1);
    let search = found_across(&cloud);
    assert_around_then_through(&search, 8.0, |q| q.z > 1.875);
    assert!(search.refined_len < 0.8 * search.initial_len);
    assert!(search.refined_len < 10.5, "{}", search.refined_len);
    assert!((path_length(&search.refined) - search.refined_len).abs() < 1e-9);
}

#[test]
fn a_beam_across_the_way_is_flown_under_after_refinement() {
    // A beam 40 m long hanging from 2 m to 4 m, between robot and goal at 1.5 m: the robot's
    // layer sees it, the layer below does not, and the path passes in that one's slice
    // (below 1.125 m).
    let cloud = box_surface([-20.0, 4.0, 2.0], [20.0, 6.0, 4.0], 0.1);
    let search = found_across(&cloud);
    assert_around_then_through(&search, 20.0, |q| q.z < 1.125);
    assert!(search.refined_len < 11.0, "{}", search.refined_len);
}

#[test]
fn a_car_and_a_beam_just_past_it_are_flown_over_then_under() {
    // A car 1.3 m high, then a beam from 2.4 m up, both 16 m wide and 0.4 m apart once
    // inflated: the robot's layer (1.5 m) sees the car, the one above (2.25 m) the beam, and
    // only the slices' shared edge at 1.875 m is free over the car and under the beam.
    let mut cloud = box_surface([-8.0, 2.5, 0.0], [8.0, 4.5, 1.3], 0.1);
    cloud.extend(box_surface([-8.0, 5.7, 2.4], [8.0, 7.5, 4.0], 0.1));
    let search = found_across(&cloud);
    // Straight on, climbing just into the slice above over the car and back down under the
    // beam: 10 m and a little. Changing layer only at the layers' heights, a 0.75 m climb or
    // drop between them, it took 15.9 m.
    assert_around_then_through(&search, 8.0, |q| q.z > 1.875);
    assert!(search.refined_len < 10.5, "{}", search.refined_len);
}

#[test]
fn a_waypoint_the_path_can_skip_is_dropped_by_refinement() {
    // A box between robot and goal, and a pillar just past the goal. Joined to its nearest
    // vertices only, the goal hangs off the pillar, so the vertex path runs past the goal
    // and back; the refinement's shortcut from the box's corner to the goal is free. No
    // candidates may be inserted, so only that shortcut can shorten the path.
    let mut cloud = box_surface([-2.0, -2.0, 0.0], [2.0, 2.0, 4.0], 0.1);
    cloud.extend(box_surface([7.5, -0.5, 0.0], [8.5, 0.5, 4.0], 0.1));
    let (robot, goal) = (Point3::new(-6.0, 0.0, 1.5), Point3::new(6.0, 0.0, 1.5));
    let mut p = Planner::new(Config {
        join_candidates: 4,
        refine_max_inserts: 0,
        ..config()
    });
    let search = run(&mut p, &frame(0, &cloud, robot, Some(goal)))
        .search
        .unwrap();
    assert_eq!(search.outcome, Outcome::Found);
    let past_goal = |path: &[Point3<f64>]| path.iter().any(|q| q.x > goal.x + 0.5);
    assert!(past_goal(&search.initial), "initial {:?}", search.initial);
    assert!(!past_goal(&search.refined), "refined {:?}", search.refined);
    assert!(
        search.refined_len < search.initial_len - 1.0,
        "{} then {}",
        search.initial_len,
        search.refined_len
    );
}

#[test]
fn a_goal_inside_an_obstacle_or_before_any_graph_has_a_typed_reason() {
    let cloud = box_surface([4.0, -2.0, 0.0], [8.0, 2.0, 5.0], 0.1);
    let robot = Point3::new(0.0, 0.0, 1.5);
    let mut p = Planner::new(config());
    // On the box's wall: inside the inflated obstacle (the scanned box is hollow inside).
    let inside = run(
        &mut p,
        &frame(0, &cloud, robot, Some(Point3::new(4.1, 0.0, 1.5))),
    );
    assert_eq!(inside.search.unwrap().outcome, Outcome::GoalInObstacle);
    // Under the ground, past the box: a reason of its own. It was `Disconnected` here, and
    // where the slope limit let an edge down, a straight line through the floor, which no
    // layer holds.
    let under = p.plan(robot, Point3::new(12.0, 0.0, -2.0)).unwrap();
    assert_eq!(under.outcome, Outcome::GoalBelowGround);
    assert!(under.refined.is_empty());
    let on = p.plan(robot, Point3::new(12.0, 0.0, 0.0)).unwrap();
    assert_eq!(on.outcome, Outcome::Found, "on the ground is not below it");
    // No graph yet and the goal hidden behind a wall the robot stands against on all sides.
    let fresh = Planner::new(config());
    assert!(fresh.plan(robot, Point3::new(10.0, 0.0, 1.5)).is_none());
    let mut empty = Planner::new(config());
    let r = run(
        &mut empty,
        &frame(0, &[], robot, Some(Point3::new(50.0, 0.0, 1.5))),
    );
    let s = r.search.unwrap();
    assert_eq!(
        s.outcome,
        Outcome::Found,
        "open space: straight to the goal"
    );
    assert_eq!(s.refined.len(), 2);
    let mut boxed = Planner::new(config());
    let ring = walls_around(robot, 3.0);
    let r = run(
        &mut boxed,
        &frame(0, &ring, robot, Some(Point3::new(20.0, 0.0, 1.5))),
    );
    let outcome = r.search.unwrap().outcome;
    assert!(
        matches!(outcome, Outcome::Disconnected | Outcome::NoGraph),
        "{outcome:?}"
    );
}

/// Four tall walls enclosing `centre` at `half` metres: no way out in the plane or above.
fn walls_around(centre: Point3<f64>, half: f64) -> Vec<Point3<f64>> {
    let (x, y) = (centre.x, centre.y);
    let mut c = box_surface(
        [x - half - 0.3, y - half - 0.3, 0.0],
        [x + half + 0.3, y - half, 9.0],
        0.1,
    );
    c.extend(box_surface(
        [x - half - 0.3, y + half, 0.0],
        [x + half + 0.3, y + half + 0.3, 9.0],
        0.1,
    ));
    c.extend(box_surface(
        [x - half - 0.3, y - half, 0.0],
        [x - half, y + half, 9.0],
        0.1,
    ));
    c.extend(box_surface(
        [x + half, y - half, 0.0],
        [x + half + 0.3, y + half, 9.0],
        0.1,
    ));
    c.extend(box_surface(
        [x - half - 0.3, y - half - 0.3, 9.0],
        [x + half + 0.3, y + half + 0.3, 9.3],
        0.1,
    ));
    c
}

#[test]
fn the_same_cloud_twice_makes_no_new_vertices() {
    let mut cloud = box_surface([4.0, 2.0, 0.0], [8.0, 5.0, 2.0], 0.1);
    cloud.extend(box_surface([-6.0, -5.0, 0.0], [-3.0, -1.0, 3.0], 0.1));
    let robot = Point3::new(0.0, 0.0, 1.5);
    let mut p = Planner::new(config());
    let first = run(&mut p, &frame(0, &cloud, robot, None));
    let created = |r: &StepReport| {
        r.events
            .iter()
            .filter(|e| matches!(e, GraphEvent::VertexCreated { .. }))
            .count()
    };
    assert!(created(&first) > 0);
    assert!(first.edges > 0);
    let second = run(&mut p, &frame(1, &cloud, robot, None));
    assert_eq!(created(&second), 0, "{:?}", second.events);
    assert_eq!(second.vertices, first.vertices);
    assert_eq!(second.edges, first.edges);
    assert!(second.events.is_empty(), "{:?}", second.events);
}

#[test]
fn an_obstacle_taken_away_loses_its_vertices_after_the_configured_misses() {
    let keep = box_surface([4.0, 2.0, 0.0], [8.0, 5.0, 2.0], 0.1);
    let gone = box_surface([-6.0, -5.0, 0.0], [-3.0, -1.0, 3.0], 0.1);
    let both: Vec<_> = keep.iter().chain(&gone).copied().collect();
    let robot = Point3::new(0.0, 0.0, 1.5);
    let mut p = Planner::new(config());
    run(&mut p, &frame(0, &both, robot, None));
    let doomed: Vec<u64> = p
        .graph
        .vertices
        .values()
        .filter(|v| v.position.x < 0.0)
        .map(|v| v.id)
        .collect();
    assert!(!doomed.is_empty());
    let misses = p.config.remove_after_misses as u64;
    let touches = |a: &u64, b: &u64| doomed.contains(a) || doomed.contains(b);
    for f in 1..misses {
        let r = run(&mut p, &frame(f, &keep, robot, None));
        assert!(
            !r.events
                .iter()
                .any(|e| matches!(e, GraphEvent::VertexRemoved { .. })),
            "frame {f}"
        );
        assert!(doomed.iter().all(|id| p.graph.vertices.contains_key(id)));
        // Their edges stay while the local graph misses them, then go, before the vertices.
        let edge_after = u64::from(p.config.edge_remove_after_misses);
        let left = p.graph.edges.iter().any(|(a, b)| touches(a, b));
        assert_eq!(left, f < edge_after, "frame {f}");
        if f == edge_after {
            let why = |e: &GraphEvent| matches!(e, GraphEvent::EdgeRemoved { a, b, reason: Reason::NotVisible } if touches(a, b));
            assert!(r.events.iter().any(why));
        }
    }
    let r = run(&mut p, &frame(misses, &keep, robot, None));
    let removed: Vec<u64> = r
        .events
        .iter()
        .filter_map(|e| match e {
            GraphEvent::VertexRemoved {
                id,
                misses: m,
                reason,
            } => {
                assert_eq!(*reason, Reason::Unseen);
                assert_eq!(u64::from(*m), misses);
                Some(*id)
            }
            _ => None,
        })
        .collect();
    assert_eq!(removed, doomed);
    assert!(p.graph.vertices.values().all(|v| v.position.x > 0.0));
}

#[test]
fn a_dead_end_learned_over_frames_is_left() {
    // A U open towards the robot (south), the goal beyond its closed end (north).
    let mut u = box_surface([-4.0, 8.0, 0.0], [4.0, 8.3, 6.0], 0.1);
    u.extend(box_surface([-4.3, 0.0, 0.0], [-4.0, 8.3, 6.0], 0.1));
    u.extend(box_surface([4.0, 0.0, 0.0], [4.3, 8.3, 6.0], 0.1));
    let goal = Point3::new(0.0, 20.0, 1.5);
    let mut p = Planner::new(Config {
        window_size: 24.0,
        ..config()
    });
    // From far south the U's back wall is outside the window: the way looks open.
    let far = run(
        &mut p,
        &frame(0, &u, Point3::new(0.0, -14.0, 1.5), Some(goal)),
    );
    let first = far.search.unwrap();
    assert_eq!(first.outcome, Outcome::Found);
    // Inside the U, the back wall is known: the path turns back out around a side wall.
    let inside = run(
        &mut p,
        &frame(1, &u, Point3::new(0.0, 4.0, 1.5), Some(goal)),
    );
    let s = inside.search.unwrap();
    assert_eq!(s.outcome, Outcome::Found);
    assert_ne!(s.refined, first.refined);
    let leaves = s.refined.iter().any(|q| q.x.abs() > 4.3 || q.z > 6.0);
    assert!(leaves, "the path must leave the U: {:?}", s.refined);
    assert!(
        s.refined.windows(2).all(|w| !crosses_back_wall(w[0], w[1])),
        "{:?}",
        s.refined
    );
}

fn crosses_back_wall(a: Point3<f64>, b: Point3<f64>) -> bool {
    let y = 8.15;
    if (a.y - y) * (b.y - y) > 0.0 {
        return false;
    }
    let t = (y - a.y) / (b.y - a.y);
    let p = P2::new(a.x + t * (b.x - a.x), 0.0);
    let z = a.z + t * (b.z - a.z);
    p.x.abs() < 4.3 && z < 6.0
}

#[test]
fn an_edge_an_obstacle_now_blocks_goes_at_once() {
    let mut two = box_surface([2.0, 2.0, 0.0], [4.0, 4.0, 3.0], 0.1);
    two.extend(box_surface([12.0, 2.0, 0.0], [14.0, 4.0, 3.0], 0.1));
    let robot = Point3::new(8.0, -3.0, 1.5);
    let mut p = Planner::new(config());
    run(&mut p, &frame(0, &two, robot, None));
    let edges_before = p.graph.edges.clone();
    // A wall appears between the boxes, across their sight lines.
    let mut three = two.clone();
    three.extend(box_surface([7.5, 0.0, 0.0], [8.5, 6.0, 3.0], 0.1));
    let r = run(&mut p, &frame(1, &three, robot, None));
    let blocked: Vec<(u64, u64)> = r
        .events
        .iter()
        .filter_map(|e| match e {
            GraphEvent::EdgeRemoved {
                a,
                b,
                reason: Reason::Blocked,
            } => Some((*a, *b)),
            _ => None,
        })
        .collect();
    assert!(!blocked.is_empty(), "{:?}", r.events);
    for e in &blocked {
        assert!(edges_before.contains(e) && !p.graph.edges.contains(e));
        let (a, b) = (&p.graph.vertices[&e.0], &p.graph.vertices[&e.1]);
        assert!(
            (a.position.x - 8.0) * (b.position.x - 8.0) < 0.0,
            "the wall stands between them"
        );
    }
}
