//! Closed-loop flights: the drone starts at rest with no map, senses, hands each frame to a
//! pilot (a planner that lives outside the simulator) and follows the path it answers, until it
//! reaches the goal, gives up, collides, stops making progress or runs out of time.
//!
//! What the drone logged goes into a bag laid out like a scripted flight's, with odometry at
//! every sensor instant too, so a replay of the bag hands the planner the very same frames.

use super::error::SimError;
use super::flight::MAX_DURATION_S;
use super::follow::{Follower, Limits};
use super::noise::{stream, Purpose};
use super::raycast::Raycaster;
use super::record::{
    goal_message, odometry, GOAL_TOPIC, MAP_FRAME, ODOMETRY_PERIOD_NS, ODOMETRY_TOPIC, SCAN_TOPIC,
};
use super::sensor::Sensor;
use super::world::World;
use crate::bag::msgs::{Decoded, Header, MessageType, PointCloud2, Time};
use crate::bag::Writer;
use crate::planner::Frame;
use nalgebra::Point3;
use serde::Serialize;
use std::collections::VecDeque;
use std::path::{Path, PathBuf};

/// A flight that moved less than this over `Mission::stuck_s` is stuck, m.
pub const STUCK_M: f64 = 1.0;

/// Where to fly and how.
#[derive(Debug, Clone, PartialEq)]
pub struct Mission {
    pub start: Point3<f64>,
    pub goal: Point3<f64>,
    pub limits: Limits,
    /// Within this distance of the goal the drone has arrived, m.
    pub goal_tolerance_m: f64,
    /// Simulated seconds before the flight is called off.
    pub max_time_s: f64,
    /// The pilot gives up after having no path for this long, s.
    pub give_up_s: f64,
    /// Less than `STUCK_M` of progress in this long ends the flight, s.
    pub stuck_s: f64,
    /// The clock at the start, ns since the Unix epoch.
    pub start_time_ns: i64,
    /// Seeds the sensor noise, frame by frame.
    pub seed: u64,
}

/// The defaults of a mission (`airfar fly`'s): a drone of the paper's class, flown gently.
pub const DEFAULT_SPEED: f64 = 2.0;
pub const DEFAULT_ACCEL: f64 = 2.0;
pub const DEFAULT_YAW_RATE_DEG: f64 = 90.0;
pub const DEFAULT_GOAL_TOLERANCE_M: f64 = 1.0;
pub const DEFAULT_MAX_TIME_S: f64 = 600.0;
pub const DEFAULT_GIVE_UP_S: f64 = 10.0;
pub const DEFAULT_STUCK_S: f64 = 30.0;
pub const DEFAULT_SEED: u64 = 1;

impl Mission {
    /// From `start` to `goal` with the default limits, clock and seed.
    pub fn new(start: Point3<f64>, goal: Point3<f64>) -> Mission {
        Mission {
            start,
            goal,
            limits: Limits {
                speed: DEFAULT_SPEED,
                accel: DEFAULT_ACCEL,
                yaw_rate: DEFAULT_YAW_RATE_DEG.to_radians(),
            },
            goal_tolerance_m: DEFAULT_GOAL_TOLERANCE_M,
            max_time_s: DEFAULT_MAX_TIME_S,
            give_up_s: DEFAULT_GIVE_UP_S,
            stuck_s: DEFAULT_STUCK_S,
            start_time_ns: (super::flight::DEFAULT_START_TIME_S * 1e9) as i64,
            seed: DEFAULT_SEED,
        }
    }
}

/// What the pilot answers to a frame.
#[derive(Debug, Clone, PartialEq)]
pub enum Steer {
    /// Follow this path (from about where the drone is to the goal).
    Follow(Vec<Point3<f64>>),
    /// No new path this frame, and why: the drone keeps to the path it has (a pilot says so
    /// when its answer is a glitch of the moment, such as the drone grazing an obstacle's
    /// inflation).
    Keep(String),
    /// No path this frame, and why: the drone brakes and hovers.
    Hover(String),
}

/// How a flight ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "ending", content = "reason", rename_all = "snake_case")]
pub enum Ending {
    Reached,
    GaveUp(String),
    Collided(String),
    Stuck(String),
    TimedOut(String),
}

impl Ending {
    pub fn reached(&self) -> bool {
        *self == Ending::Reached
    }
}

impl std::fmt::Display for Ending {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Ending::Reached => f.write_str("reached the goal"),
            Ending::GaveUp(why) => write!(f, "gave up: {why}"),
            Ending::Collided(why) => write!(f, "collided: {why}"),
            Ending::Stuck(why) => write!(f, "stuck: {why}"),
            Ending::TimedOut(why) => write!(f, "timed out: {why}"),
        }
    }
}

/// Where the drone was at one sensor frame.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrackPoint {
    pub frame: u64,
    pub t_s: f64,
    pub position: [f64; 3],
    pub speed: f64,
    /// Whether the pilot answered this frame with a new path.
    pub had_path: bool,
}

/// What a closed-loop flight did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Flown {
    #[serde(skip)]
    pub bag: PathBuf,
    #[serde(flatten)]
    pub ending: Ending,
    pub frames: u64,
    /// Simulated seconds from the start to the end.
    pub time_s: f64,
    /// The length of the flown trajectory, m.
    pub travel_m: f64,
    /// The nearest the drone came to any surface, m.
    pub min_clearance_m: f64,
    /// Distance left to the goal at the end, m.
    pub goal_distance_m: f64,
    /// Where the drone was at each frame.
    pub track: Vec<TrackPoint>,
}

#[derive(Debug, thiserror::Error)]
pub enum FlyError<E: std::error::Error + 'static> {
    #[error(transparent)]
    Sim(#[from] SimError),
    #[error(transparent)]
    Pilot(E),
}

impl<E: std::error::Error + 'static> From<crate::bag::BagError> for FlyError<E> {
    fn from(e: crate::bag::BagError) -> Self {
        FlyError::Sim(SimError::Bag(e))
    }
}

fn xyz(p: &Point3<f64>) -> String {
    format!("[{:.2}, {:.2}, {:.2}]", p.x, p.y, p.z)
}

/// Refuses a mission that starts or ends inside an obstacle, or asks for impossible motion;
/// `source` names the world in messages.
pub fn check_mission(mission: &Mission, world: &World, source: &Path) -> Result<(), SimError> {
    let fail = |reason: String| SimError::flight(source, reason);
    for (what, p) in [("start", &mission.start), ("goal", &mission.goal)] {
        if !p.iter().all(|c| c.is_finite()) {
            return Err(fail(format!(
                "the {what} is {} (expected finite x,y,z)",
                xyz(p)
            )));
        }
        if let Some(solid) = world.solid_containing(p) {
            return Err(fail(format!(
                "the {what} at {} is inside {solid} of the world (expected free space)",
                xyz(p)
            )));
        }
    }
    let l = &mission.limits;
    for (name, value, hi) in [
        ("speed", l.speed, 50.0),
        ("accel", l.accel, 50.0),
        ("max-time", mission.max_time_s, MAX_DURATION_S),
        ("give-up", mission.give_up_s, MAX_DURATION_S),
        ("stuck", mission.stuck_s, MAX_DURATION_S),
        ("goal-tolerance", mission.goal_tolerance_m, 100.0),
    ] {
        if !(value.is_finite() && value > 0.0 && value <= hi) {
            return Err(fail(format!(
                "{name} is {value} (expected 0 < {name} ≤ {hi})"
            )));
        }
    }
    Ok(())
}

/// Flies `mission` through the world with `sensor`, asking `pilot` for a path at every sensor
/// frame, and writes the bag at `out` (which must not exist).
pub fn fly<E: std::error::Error + 'static>(
    world: &World,
    caster: &Raycaster,
    sensor: &Sensor,
    mission: &Mission,
    out: &Path,
    mut pilot: impl FnMut(&Frame) -> Result<Steer, E>,
) -> Result<Flown, FlyError<E>> {
    let mut writer = Writer::create(out)?;
    // Topics in this order: at the first instant the goal is logged before the first cloud.
    let odometry_topic = writer.add_topic(ODOMETRY_TOPIC, MessageType::Odometry)?;
    let goal_topic = writer.add_topic(GOAL_TOPIC, MessageType::PointStamped)?;
    let scan_topic = writer.add_topic(SCAN_TOPIC, MessageType::PointCloud2)?;
    let scan_period_ns = (1e9 / sensor.rate_hz).round().max(1.0) as u64;
    let end_ns = (mission.max_time_s * 1e9).round() as u64;
    let to_goal = mission.goal - mission.start;
    let mut follower = Follower::new(mission.start, to_goal.y.atan2(to_goal.x), mission.limits);
    let (mut next_odometry_ns, mut next_scan_ns, mut now_ns) = (0u64, 0u64, 0u64);
    let mut flown = Flown {
        bag: out.to_path_buf(),
        ending: Ending::Reached,
        frames: 0,
        time_s: 0.0,
        travel_m: 0.0,
        min_clearance_m: caster.distance_to_surface(&mission.start),
        goal_distance_m: to_goal.norm(),
        track: Vec::new(),
    };
    let mut pathless_since_ns: Option<u64> = None;
    // One position a second, as far back as `stuck_s`.
    let mut progress: VecDeque<(u64, Point3<f64>)> = VecDeque::new();
    let stuck_ns = (mission.stuck_s * 1e9).round() as u64;
    let ending = loop {
        let t_ns = next_odometry_ns.min(next_scan_ns);
        let before = follower.state().position;
        follower.step((t_ns - now_ns) as f64 * 1e-9);
        now_ns = t_ns;
        let state = *follower.state();
        let moved = state.position - before;
        flown.travel_m += moved.norm();
        flown.time_s = t_ns as f64 * 1e-9;
        flown.goal_distance_m = (mission.goal - state.position).norm();
        if moved.norm() > 0.0 {
            if let Some(hit) = caster.cast(&before, &(moved / moved.norm()), moved.norm()) {
                let at = before + moved * (hit.distance / moved.norm());
                let into = world
                    .solid_containing(&state.position)
                    .unwrap_or_else(|| "a surface".into());
                break Ending::Collided(format!(
                    "into {into} at {} after {:.1} s",
                    xyz(&at),
                    flown.time_s
                ));
            }
        }
        flown.min_clearance_m = flown
            .min_clearance_m
            .min(caster.distance_to_surface(&state.position));
        let stamp_ns = mission.start_time_ns + t_ns as i64;
        let header = Header {
            stamp: Time::from_ns(stamp_ns),
            frame_id: MAP_FRAME.into(),
        };
        let scan_due = t_ns == next_scan_ns;
        if t_ns == next_odometry_ns || scan_due {
            let msg = Decoded::Odometry(odometry(&header, &state));
            writer.write(odometry_topic, stamp_ns as u64, &msg)?;
        }
        if t_ns == next_odometry_ns {
            next_odometry_ns += ODOMETRY_PERIOD_NS;
        }
        if t_ns == 0 {
            let msg = goal_message(header.clone(), &mission.goal);
            writer.write(goal_topic, stamp_ns as u64, &msg)?;
        }
        if scan_due {
            next_scan_ns += scan_period_ns;
            let mut rng = stream(mission.seed, Purpose::SensorNoise, flown.frames);
            let points = sensor.scan(caster, &state.world_from_body(), &mut rng);
            let frame = Frame {
                index: flown.frames,
                stamp_ns: stamp_ns as u64,
                // What a replay reads back from the message: the f32 coordinates, widened.
                cloud: points
                    .iter()
                    .map(|p| Point3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2])))
                    .collect(),
                robot: state.position,
                goal: Some(mission.goal),
            };
            let msg = Decoded::PointCloud2(PointCloud2::from_xyzi(header, &points));
            writer.write(scan_topic, stamp_ns as u64, &msg)?;
            let steer = pilot(&frame).map_err(FlyError::Pilot)?;
            flown.track.push(TrackPoint {
                frame: flown.frames,
                t_s: flown.time_s,
                position: state.position.into(),
                speed: state.velocity.norm(),
                had_path: matches!(steer, Steer::Follow(_)),
            });
            flown.frames += 1;
            match steer {
                Steer::Follow(path) => {
                    follower.set_path(path);
                    pathless_since_ns = None;
                }
                Steer::Keep(_) => {}
                Steer::Hover(why) => {
                    follower.hover();
                    let since = *pathless_since_ns.get_or_insert(t_ns);
                    if (t_ns - since) as f64 * 1e-9 >= mission.give_up_s {
                        break Ending::GaveUp(format!(
                            "no path for {:.1} s ({why}), {:.1} m from the goal",
                            mission.give_up_s, flown.goal_distance_m
                        ));
                    }
                }
            }
        }
        if flown.goal_distance_m <= mission.goal_tolerance_m {
            break Ending::Reached;
        }
        if t_ns % 1_000_000_000 == 0 {
            progress.push_back((t_ns, state.position));
            while progress.front().is_some_and(|&(t, _)| t + stuck_ns < t_ns) {
                progress.pop_front();
            }
            if let Some(&(t0, p0)) = progress.front().filter(|&&(t, _)| t + stuck_ns == t_ns) {
                let made = (state.position - p0).norm();
                if made < STUCK_M {
                    break Ending::Stuck(format!(
                        "moved {made:.2} m between {:.0} s and {:.0} s, {:.1} m from the goal",
                        t0 as f64 * 1e-9,
                        flown.time_s,
                        flown.goal_distance_m
                    ));
                }
            }
        }
        if t_ns >= end_ns {
            break Ending::TimedOut(format!(
                "not at the goal after {:.0} s, {:.1} m from it",
                flown.time_s, flown.goal_distance_m
            ));
        }
    };
    flown.ending = ending;
    writer.finish()?;
    Ok(flown)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::lidar::LidarConfig;
    use crate::sim::world::Block;

    /// A floor and a wall across x = 10..11, y -5..5, 4 m high.
    fn world() -> World {
        let mut w = World::default();
        w.push(Block::from_min_max([-5.0, -20.0, -0.2], [40.0, 20.0, 0.0]));
        w.push(Block::from_min_max([10.0, -5.0, 0.0], [11.0, 5.0, 4.0]));
        w
    }

    fn mission(goal: [f64; 3]) -> Mission {
        Mission {
            start: Point3::new(0.0, 0.0, 1.5),
            goal: Point3::from(goal),
            limits: Limits {
                speed: 2.0,
                accel: 2.0,
                yaw_rate: 1.5,
            },
            goal_tolerance_m: 0.5,
            max_time_s: 60.0,
            give_up_s: 3.0,
            stuck_s: 10.0,
            start_time_ns: 1_000_000_000,
            seed: 1,
        }
    }

    fn sensor() -> Sensor {
        Sensor::new(&LidarConfig {
            azimuth_step: 10.0,
            ..LidarConfig::default()
        })
    }

    fn fly_with(m: &Mission, pilot: impl FnMut(&Frame) -> Steer) -> (Flown, tempfile::TempDir) {
        let w = world();
        let caster = Raycaster::new(&w).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let mut pilot = pilot;
        let flown = fly(&w, &caster, &sensor(), m, &dir.path().join("bag"), |f| {
            Ok::<_, std::io::Error>(pilot(f))
        })
        .unwrap();
        (flown, dir)
    }

    #[test]
    fn a_pilot_with_a_free_path_reaches_the_goal_and_every_frame_has_pose_and_goal() {
        let m = mission([8.0, -8.0, 1.5]);
        let mut frames = Vec::new();
        let (flown, dir) = fly_with(&m, |f| {
            frames.push((f.index, f.stamp_ns, f.robot, f.goal, f.cloud.len()));
            Steer::Follow(vec![f.robot, Point3::new(8.0, -8.0, 1.5)])
        });
        assert!(flown.ending.reached(), "{}", flown.ending);
        let straight = (m.goal - m.start).norm();
        assert!(flown.travel_m >= straight - m.goal_tolerance_m - 1e-9);
        assert!(flown.travel_m < straight + 0.1, "{}", flown.travel_m);
        // 11.3 m at 2 m/s, with a second each to speed up and to brake.
        assert!(flown.time_s > 5.0 && flown.time_s < 8.0, "{}", flown.time_s);
        assert_eq!(frames.len() as u64, flown.frames);
        for (k, (index, stamp, _, goal, points)) in frames.iter().enumerate() {
            assert_eq!(*index, k as u64);
            assert_eq!(*stamp, 1_000_000_000 + k as u64 * 100_000_000);
            assert_eq!(*goal, Some(m.goal));
            assert!(*points > 0, "the floor is always in sight");
        }
        // The bag has the goal first, then one cloud and one odometry per frame at least.
        let bag = crate::bag::Bag::open(dir.path().join("bag")).unwrap();
        let topics: Vec<&str> = bag.messages().map(|m| m.topic).collect();
        assert_eq!(topics[..3], [ODOMETRY_TOPIC, GOAL_TOPIC, SCAN_TOPIC]);
        let scans = topics.iter().filter(|t| **t == SCAN_TOPIC).count();
        assert_eq!(scans as u64, flown.frames);
    }

    #[test]
    fn a_flight_into_a_wall_ends_in_a_collision_that_says_where() {
        let (flown, _dir) = fly_with(&mission([20.0, 0.0, 1.5]), |f| {
            Steer::Follow(vec![f.robot, Point3::new(20.0, 0.0, 1.5)])
        });
        let Ending::Collided(why) = &flown.ending else {
            panic!("{}", flown.ending)
        };
        assert!(why.contains("at [10.00, 0.00, 1.50]"), "{why}");
        assert!(flown.min_clearance_m < 0.05);
    }

    #[test]
    fn no_path_for_long_gives_up_and_no_progress_is_stuck() {
        let (flown, _dir) = fly_with(&mission([20.0, 0.0, 1.5]), |_| {
            Steer::Hover("nothing known".into())
        });
        let Ending::GaveUp(why) = &flown.ending else {
            panic!("{}", flown.ending)
        };
        assert!(why.contains("no path for 3.0 s (nothing known)"), "{why}");
        assert!((flown.time_s - 3.0).abs() < 1e-9, "{}", flown.time_s);
        assert_eq!(flown.travel_m, 0.0);
        // A pilot that always answers a path back and forth on the spot.
        let (flown, _dir) = fly_with(&mission([20.0, 0.0, 1.5]), |f| {
            let x = if f.index % 20 < 10 { 0.3 } else { -0.3 };
            Steer::Follow(vec![f.robot, Point3::new(x, 0.0, 1.5)])
        });
        assert!(matches!(flown.ending, Ending::Stuck(_)), "{}", flown.ending);
        assert!((flown.time_s - 10.0).abs() < 1e-9, "{}", flown.time_s);
    }

    #[test]
    fn a_flight_out_of_time_says_how_far_it_got() {
        let mut m = mission([8.0, -8.0, 1.5]);
        m.max_time_s = 2.0;
        let (flown, _dir) = fly_with(&m, |f| {
            Steer::Follow(vec![f.robot, Point3::new(8.0, -8.0, 1.5)])
        });
        let Ending::TimedOut(why) = &flown.ending else {
            panic!("{}", flown.ending)
        };
        assert!(why.contains("after 2 s"), "{why}");
        assert_eq!(flown.frames, 21, "frames at 0, 0.1, ..., 2.0 s");
    }

    #[test]
    fn a_mission_inside_an_obstacle_or_with_no_speed_is_refused() {
        let w = world();
        let mut m = mission([10.5, 0.0, 1.0]);
        let err = check_mission(&m, &w, Path::new("w.yaml"))
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("the goal at [10.50, 0.00, 1.00] is inside"),
            "{err}"
        );
        m.goal = Point3::new(20.0, 0.0, 1.0);
        m.limits.speed = 0.0;
        let err = check_mission(&m, &w, Path::new("w.yaml"))
            .unwrap_err()
            .to_string();
        assert!(err.contains("speed is 0 (expected 0 < speed"), "{err}");
        m.limits.speed = 2.0;
        assert!(check_mission(&m, &w, Path::new("w.yaml")).is_ok());
    }
}
