//! Flies a flight through a world and writes what the robot would have logged as a rosbag2
//! bag: `/state_estimation` odometry at 50 Hz, `/registered_scan` clouds in `map` at the
//! sensor's rate, and `/goal_point` once when the flight names a goal.
//!
//! One simulated clock in integer nanoseconds stamps everything; messages at the same
//! instant are written odometry first, so a replay always knows the pose of a cloud.

use super::error::SimError;
use super::flight::{BodyState, FlightPlan, Flyer, MAX_DURATION_S};
use super::noise::{stream, Purpose};
use super::raycast::Raycaster;
use super::sensor::{Sensor, SensorConfig, SensorKind};
use super::world::World;
use crate::bag::msgs::{
    Decoded, Header, MessageType, Odometry, PointCloud2, PointStamped, Quaternion, Time,
    Vector3 as MsgVector,
};
use crate::bag::Writer;
use nalgebra::{Point3, Vector3};
use std::path::{Path, PathBuf};

pub const SCAN_TOPIC: &str = "/registered_scan";
pub const ODOMETRY_TOPIC: &str = "/state_estimation";
pub const GOAL_TOPIC: &str = "/goal_point";
pub const MAP_FRAME: &str = "map";
/// The odometry's child frame, as in the CMU autonomy stack.
pub const BODY_FRAME: &str = "sensor";
pub const ODOMETRY_PERIOD_NS: u64 = 20_000_000;

/// What `record` wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct Recorded {
    pub bag: PathBuf,
    pub frames: u64,
    pub odometry: u64,
    pub goal: bool,
    pub points: u64,
    pub duration_ns: u64,
}

/// The sensor a plan's section configures.
pub fn sensor_for(plan: &FlightPlan, kind: SensorKind) -> Sensor {
    let config: &dyn SensorConfig = match kind {
        SensorKind::Lidar => &plan.lidar,
        SensorKind::Depth => &plan.depth,
    };
    Sensor::new(config)
}

/// Refuses a flight that starts inside an obstacle, has a waypoint inside one, or whose
/// legs pass through a surface: the clouds of such a flight would be nonsense.
pub fn check_route(plan: &FlightPlan, world: &World, caster: &Raycaster) -> Result<(), SimError> {
    let fail = |reason: String| SimError::flight(&plan.source, reason);
    let xyz = |p: &Point3<f64>| format!("[{}, {}, {}]", p.x, p.y, p.z);
    for (i, w) in plan.waypoints.iter().enumerate() {
        if let Some(solid) = world.solid_containing(w) {
            let what = if i == 0 {
                "the flight starts".to_string()
            } else {
                format!("waypoints[{i}]")
            };
            return Err(fail(format!(
                "{what} at {}, inside {solid} of the world (expected free space)",
                xyz(w)
            )));
        }
    }
    for (i, leg) in plan.waypoints.windows(2).enumerate() {
        let along = leg[1] - leg[0];
        let length = along.norm();
        if length == 0.0 {
            continue;
        }
        if let Some(hit) = caster.cast(&leg[0], &(along / length), length) {
            let at = leg[0] + along * (hit.distance / length);
            return Err(fail(format!(
                "the leg from waypoints[{i}] to waypoints[{}] hits a surface at {} (expected a free path)",
                i + 1,
                xyz(&at.map(|c| (c * 1000.0).round() / 1000.0))
            )));
        }
    }
    Ok(())
}

/// Flies `plan` through the world with `sensor` and writes the bag at `out` (which must not
/// exist). The scan stream of frame k is seeded by (`seed`, k) alone.
pub fn record(
    plan: &FlightPlan,
    world: &World,
    caster: &Raycaster,
    sensor: &Sensor,
    seed: u64,
    out: &Path,
) -> Result<Recorded, SimError> {
    check_route(plan, world, caster)?;
    let schedule = Schedule::new(plan, sensor.rate_hz)?;
    let mut writer = Writer::create(out)?;
    let odometry_topic = writer.add_topic(ODOMETRY_TOPIC, MessageType::Odometry)?;
    let scan_topic = writer.add_topic(SCAN_TOPIC, MessageType::PointCloud2)?;
    let goal_topic = match plan.goal {
        Some(_) => Some(writer.add_topic(GOAL_TOPIC, MessageType::PointStamped)?),
        None => None,
    };
    let mut flyer = Flyer::for_plan(plan);
    let mut done = Recorded {
        bag: out.to_path_buf(),
        frames: 0,
        odometry: 0,
        goal: false,
        points: 0,
        duration_ns: schedule.end_ns,
    };
    let mut now_ns = 0;
    while let Some(t_ns) = schedule.next_due(&done) {
        flyer.step((t_ns - now_ns) as f64 * 1e-9);
        now_ns = t_ns;
        let stamp_ns = plan.start_time_ns + t_ns as i64;
        let header = Header {
            stamp: Time::from_ns(stamp_ns),
            frame_id: MAP_FRAME.into(),
        };
        if t_ns == done.odometry * ODOMETRY_PERIOD_NS {
            let msg = Decoded::Odometry(odometry(&header, flyer.state()));
            writer.write(odometry_topic, stamp_ns as u64, &msg)?;
            done.odometry += 1;
        }
        if t_ns == schedule.scan_ns(done.frames) {
            let mut rng = stream(seed, Purpose::SensorNoise, done.frames);
            let points = sensor.scan(caster, &flyer.state().world_from_body(), &mut rng);
            done.points += points.len() as u64;
            let msg = Decoded::PointCloud2(PointCloud2::from_xyzi(header.clone(), &points));
            writer.write(scan_topic, stamp_ns as u64, &msg)?;
            done.frames += 1;
        }
        if let (Some(topic), Some(goal), false) = (goal_topic, plan.goal, done.goal) {
            if Some(t_ns) == schedule.goal_ns {
                writer.write(topic, stamp_ns as u64, &goal_message(header, &goal))?;
                done.goal = true;
            }
        }
    }
    writer.finish()?;
    Ok(done)
}

/// When each stream publishes, in nanoseconds from the start.
struct Schedule {
    scan_period_ns: u64,
    goal_ns: Option<u64>,
    end_ns: u64,
}

impl Schedule {
    fn new(plan: &FlightPlan, rate_hz: f64) -> Result<Schedule, SimError> {
        let fail = |reason: String| SimError::flight(&plan.source, reason);
        let scan_period_ns = (1e9 / rate_hz).round() as u64;
        let end_s = match plan.frames {
            Some(n) => f64::from(n - 1) / rate_hz,
            None => plan.route_length() / plan.speed + plan.hold,
        };
        if end_s > MAX_DURATION_S {
            return Err(fail(format!(
                "the flight lasts {end_s:.0} s (expected at most {MAX_DURATION_S} s)"
            )));
        }
        let end_ns = match plan.frames {
            Some(n) => u64::from(n - 1) * scan_period_ns,
            None => (end_s * 1e9).ceil() as u64,
        };
        let goal_ns = plan.goal.map(|_| (plan.goal_time * 1e9).round() as u64);
        if goal_ns.is_some_and(|g| g > end_ns) {
            return Err(fail(format!(
                "goal_time {} s is after the flight ends at {} s (expected an earlier goal_time)",
                plan.goal_time,
                end_ns as f64 * 1e-9
            )));
        }
        Ok(Schedule {
            scan_period_ns,
            goal_ns,
            end_ns,
        })
    }

    fn scan_ns(&self, frame: u64) -> u64 {
        frame * self.scan_period_ns
    }

    /// The next instant when something is due, or None past the end.
    fn next_due(&self, done: &Recorded) -> Option<u64> {
        let odometry = done.odometry * ODOMETRY_PERIOD_NS;
        let scan = self.scan_ns(done.frames);
        let goal = self.goal_ns.filter(|_| !done.goal).unwrap_or(u64::MAX);
        let next = odometry.min(scan).min(goal);
        (next <= self.end_ns).then_some(next)
    }
}

/// The `/goal_point` message of `goal`.
pub(super) fn goal_message(header: Header, goal: &Point3<f64>) -> Decoded<'static> {
    let point = MsgVector {
        x: goal.x,
        y: goal.y,
        z: goal.z,
    };
    Decoded::PointStamped(PointStamped { header, point })
}

/// The odometry message of the body's state, as the CMU stack's state estimation sends it.
pub(super) fn odometry(header: &Header, state: &BodyState) -> Odometry {
    let body_from_world = state.world_from_body().rotation.inverse();
    let velocity_in_body: Vector3<f64> = body_from_world * state.velocity;
    let q = state.world_from_body().rotation.into_inner();
    let mut odom = Odometry {
        header: header.clone(),
        child_frame_id: BODY_FRAME.into(),
        ..Default::default()
    };
    odom.pose.pose.position = MsgVector {
        x: state.position.x,
        y: state.position.y,
        z: state.position.z,
    };
    odom.pose.pose.orientation = Quaternion {
        x: q.i,
        y: q.j,
        z: q.k,
        w: q.w,
    };
    // nav_msgs/Odometry gives the twist in the child frame.
    odom.twist.twist.linear = MsgVector {
        x: velocity_in_body.x,
        y: velocity_in_body.y,
        z: velocity_in_body.z,
    };
    odom.twist.twist.angular.z = state.yaw_rate;
    odom
}
