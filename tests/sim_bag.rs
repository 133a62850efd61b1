//! The bags the simulator writes, read back with `airfar::bag::Bag`: topics and types,
//! rates (odometry 50 Hz, LiDAR 10 Hz, depth 15 Hz), frame ids, stamps from one clock, a
//! pose that follows the flight, and the same bytes for the same inputs.

mod sim_support;

use airfar::bag::msgs::{Decoded, Odometry};
use airfar::bag::Bag;
use airfar::sim::files::sha256_file;
use sim_support::airfar;
use std::path::Path;

const FLIGHT: &str =
    "speed: 2\nwaypoints: [[2, 5, 1.5], [8, 5, 1.5], [8, 9, 1.5]]\ngoal: [9, 9, 1.5]\n\
                      lidar: {azimuth_step: 2.0}\ndepth: {width: 32, height: 20}\n";
const WORLD: &str =
    "boxes:\n  - {min: [0, 0, -0.2], max: [10, 10, 0]}\n  - {min: [0, 0, 3], max: [10, 10, 3.2]}\n\
                     \x20 - {min: [4, 6, 0], max: [5, 7, 2]}\n";

/// Simulates the flight with `extra` arguments and returns the folder and the bag path.
fn simulate(extra: &[&str]) -> (tempfile::TempDir, std::path::PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("world.yaml"), WORLD).unwrap();
    std::fs::write(dir.path().join("flight.yaml"), FLIGHT).unwrap();
    let mut args = vec!["sim", "world.yaml", "--flight", "flight.yaml", "-o", "bag"];
    args.extend_from_slice(extra);
    let run = airfar(dir.path(), &args);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let bag = dir.path().join("bag");
    (dir, bag)
}

struct Streams {
    odometry: Vec<(u64, Odometry)>,
    scans: Vec<(u64, i64, String)>,
    goals: Vec<(u64, i64, [f64; 3])>,
}

fn streams(bag: &Path) -> Streams {
    let bag = Bag::open(bag).unwrap();
    let topics: Vec<(&str, &str)> = bag
        .topics
        .iter()
        .map(|t| (t.name.as_str(), t.type_name.as_str()))
        .collect();
    assert_eq!(
        &topics[..2],
        &[
            ("/state_estimation", "nav_msgs/msg/Odometry"),
            ("/registered_scan", "sensor_msgs/msg/PointCloud2")
        ]
    );
    let mut s = Streams {
        odometry: vec![],
        scans: vec![],
        goals: vec![],
    };
    for m in bag.messages() {
        match m.decode().unwrap().unwrap() {
            Decoded::Odometry(o) => s.odometry.push((m.log_time_ns, o)),
            Decoded::PointCloud2(c) => {
                let names: Vec<&str> = c.fields.iter().map(|f| f.name.as_str()).collect();
                assert_eq!(names, ["x", "y", "z", "intensity"]);
                assert!(
                    c.fields.iter().all(|f| f.datatype == 7 && f.count == 1),
                    "float32 fields"
                );
                s.scans.push((
                    m.log_time_ns,
                    c.header.stamp.as_ns(),
                    c.header.frame_id.clone(),
                ));
            }
            Decoded::PointStamped(g) => {
                assert_eq!(g.header.frame_id, "map");
                s.goals.push((
                    m.log_time_ns,
                    g.header.stamp.as_ns(),
                    [g.point.x, g.point.y, g.point.z],
                ));
            }
            other => panic!("unexpected {other:?}"),
        }
    }
    s
}

/// Asserts that consecutive log times are `period_ns` apart.
fn assert_period(log_times: impl Iterator<Item = u64>, period_ns: u64) {
    let times: Vec<u64> = log_times.collect();
    assert!(times.len() > 1);
    for w in times.windows(2) {
        assert_eq!(w[1] - w[0], period_ns, "between {} and {}", w[0], w[1]);
    }
}

impl Streams {
    fn odometry_times(&self) -> impl Iterator<Item = u64> + '_ {
        self.odometry.iter().map(|o| o.0)
    }

    fn scan_times(&self) -> impl Iterator<Item = u64> + '_ {
        self.scans.iter().map(|c| c.0)
    }
}

#[test]
fn lidar_bag_has_the_topics_rates_frames_and_one_clock() {
    let (_dir, bag) = simulate(&[]);
    let s = streams(&bag);
    // 10 m at 2 m/s take 5 s: 251 odometry messages and 51 scans, both counting t = 0.
    assert_eq!(s.odometry.len(), 251);
    assert_eq!(s.scans.len(), 51);
    assert_period(s.odometry_times(), 20_000_000);
    assert_period(s.scan_times(), 100_000_000);
    for (log, o) in &s.odometry {
        assert_eq!(
            (o.header.frame_id.as_str(), o.child_frame_id.as_str()),
            ("map", "sensor")
        );
        assert_eq!(o.header.stamp.as_ns() as u64, *log, "stamp is the log time");
    }
    let odometry_times: Vec<u64> = s.odometry.iter().map(|o| o.0).collect();
    for (log, stamp, frame) in &s.scans {
        assert_eq!(frame, "map");
        assert_eq!(*stamp as u64, *log);
        assert!(
            odometry_times.contains(log),
            "every scan has odometry at its instant"
        );
    }
    assert_eq!(s.goals.len(), 1);
    assert_eq!(s.goals[0].2, [9.0, 9.0, 1.5]);
    assert_eq!(
        s.goals[0].0 - s.odometry[0].0,
        500_000_000,
        "published 0.5 s after the start"
    );
}

#[test]
fn odometry_follows_the_flight_with_yaw_along_the_velocity() {
    let (_dir, bag) = simulate(&[]);
    let s = streams(&bag);
    let pose = |i: usize| s.odometry[i].1.pose.pose;
    assert_eq!((pose(0).position.x, pose(0).position.y), (2.0, 5.0));
    // After 1 s at 2 m/s along +x, facing +x, moving 2 m/s forward in the body frame.
    let (p, twist) = (pose(50), s.odometry[50].1.twist.twist);
    assert!((p.position.x - 4.0).abs() < 1e-9 && (p.position.y - 5.0).abs() < 1e-12);
    assert!((twist.linear.x - 2.0).abs() < 1e-9 && twist.linear.y.abs() < 1e-9);
    let last = pose(s.odometry.len() - 1);
    assert!((last.position.x - 8.0).abs() < 1e-9 && (last.position.y - 9.0).abs() < 1e-9);
    // Facing +y on the last leg: yaw π/2, the quaternion (0, 0, sin π/4, cos π/4).
    let q = last.orientation;
    assert!((q.z - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-9 && (q.w - q.z).abs() < 1e-9);
}

#[test]
fn depth_bag_publishes_at_15_hz() {
    let (_dir, bag) = simulate(&["--sensor", "depth"]);
    let s = streams(&bag);
    assert_period(s.scan_times(), 66_666_667);
    assert_eq!(s.scans.len(), 75, "5 s at 15 Hz and the frame at t = 0");
}

#[test]
fn same_inputs_give_the_same_bytes_and_the_seed_changes_them() {
    let sha = |extra: &[&str]| {
        let (_dir, bag) = simulate(extra);
        sha256_file(&bag.join("bag_0.mcap")).unwrap()
    };
    let first = sha(&["--seed", "7"]);
    assert_eq!(first, sha(&["--seed", "7"]));
    assert_ne!(first, sha(&["--seed", "8"]));
}

#[test]
fn committed_garage_mini_has_40_scans_at_10_hz_and_a_goal() {
    let s = streams(&sim_support::datasets().join("garage_mini"));
    assert_eq!(s.scans.len(), 40);
    assert_period(s.scan_times(), 100_000_000);
    assert_period(s.odometry_times(), 20_000_000);
    assert_eq!(s.goals.len(), 1);
}
