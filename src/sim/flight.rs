//! Flights: the flight file (YAML: speed, waypoints, an optional goal, sensor sections) and
//! `Flyer`, the small kinematic state machine that flies a route at constant speed with yaw
//! following the velocity. A planner can drive it later by replacing the route.

use super::depth::DepthConfig;
use super::error::{one_line, SimError};
use super::files::read_text;
use super::lidar::LidarConfig;
use super::world::COORDINATE_LIMIT;
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use serde::Deserialize;
use std::collections::VecDeque;
use std::path::{Path, PathBuf};

/// A flight may not last longer than this (seconds): two hours is far beyond any test log.
pub const MAX_DURATION_S: f64 = 7200.0;

/// Default clock start, seconds since the Unix epoch (2023-11-14T22:13:20Z): any fixed
/// value works, one that looks like a real stamp keeps viewers happy.
pub const DEFAULT_START_TIME_S: f64 = 1_700_000_000.0;

/// A validated flight file.
#[derive(Debug, Clone, PartialEq)]
pub struct FlightPlan {
    /// The file it came from, for messages.
    pub source: PathBuf,
    /// Metres per second along the route.
    pub speed: f64,
    /// The first is the start.
    pub waypoints: Vec<Point3<f64>>,
    pub goal: Option<Point3<f64>>,
    /// When the goal is published, seconds after the start.
    pub goal_time: f64,
    /// Stop after this many sensor frames (hovering at the end if the route is shorter);
    /// without it the flight ends `hold` seconds after the last waypoint.
    pub frames: Option<u32>,
    pub hold: f64,
    /// Radians per second.
    pub max_yaw_rate: f64,
    pub start_time_ns: i64,
    pub lidar: LidarConfig,
    pub depth: DepthConfig,
}

#[derive(Debug, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a flight: a mapping with speed and waypoints"
)]
struct FlightFile {
    speed: f64,
    waypoints: Vec<[f64; 3]>,
    goal: Option<[f64; 3]>,
    #[serde(default = "default_goal_time")]
    goal_time: f64,
    frames: Option<u32>,
    #[serde(default)]
    hold: f64,
    /// Degrees per second.
    #[serde(default = "default_yaw_rate")]
    yaw_rate: f64,
    #[serde(default = "default_start_time")]
    start_time: f64,
    #[serde(default)]
    lidar: LidarConfig,
    #[serde(default)]
    depth: DepthConfig,
}

fn default_goal_time() -> f64 {
    0.5
}

fn default_yaw_rate() -> f64 {
    90.0
}

fn default_start_time() -> f64 {
    DEFAULT_START_TIME_S
}

pub fn read_flight_file(path: &Path) -> Result<FlightPlan, SimError> {
    let text = read_text(path)?;
    parse_flight(path, &text)
}

/// Parses and validates a flight file's text; `path` is for messages.
pub fn parse_flight(path: &Path, text: &str) -> Result<FlightPlan, SimError> {
    let fail = |reason: String| SimError::flight(path, reason);
    if text.trim().is_empty() {
        return Err(fail("empty file (expected speed and waypoints)".into()));
    }
    let file: FlightFile = serde_yaml::from_str(text)
        .map_err(|e| fail(format!("not a valid flight file: {}", one_line(e))))?;
    let plan = FlightPlan {
        source: path.to_path_buf(),
        speed: file.speed,
        waypoints: file.waypoints.iter().map(|w| Point3::from(*w)).collect(),
        goal: file.goal.map(Point3::from),
        goal_time: file.goal_time,
        frames: file.frames,
        hold: file.hold,
        max_yaw_rate: file.yaw_rate.to_radians(),
        start_time_ns: (file.start_time * 1e9).round() as i64,
        lidar: file.lidar,
        depth: file.depth,
    };
    check(&plan, file.start_time, file.yaw_rate).map_err(fail)?;
    Ok(plan)
}

fn check(plan: &FlightPlan, start_time: f64, yaw_rate: f64) -> Result<(), String> {
    if !(plan.speed.is_finite() && plan.speed > 0.0 && plan.speed <= 100.0) {
        return Err(format!(
            "speed is {} (expected 0 < speed ≤ 100 m/s)",
            plan.speed
        ));
    }
    if plan.waypoints.is_empty() {
        return Err(
            "no waypoints (expected a list of [x, y, z], the first being the start)".into(),
        );
    }
    let named = plan
        .waypoints
        .iter()
        .enumerate()
        .map(|(i, w)| (format!("waypoints[{i}]"), w))
        .chain(plan.goal.iter().map(|g| ("goal".to_string(), g)));
    for (name, p) in named {
        if p.iter()
            .any(|v| !v.is_finite() || v.abs() > COORDINATE_LIMIT)
        {
            return Err(format!(
                "{name} is {:?} (expected finite metres within ±{COORDINATE_LIMIT})",
                [p.x, p.y, p.z]
            ));
        }
    }
    let seconds = |name: &str, v: f64| {
        if v.is_finite() && (0.0..=MAX_DURATION_S).contains(&v) {
            Ok(())
        } else {
            Err(format!(
                "{name} is {v} (expected 0 to {MAX_DURATION_S} seconds)"
            ))
        }
    };
    seconds("goal_time", plan.goal_time)?;
    seconds("hold", plan.hold)?;
    if !(start_time.is_finite() && (0.0..=2.0e9).contains(&start_time)) {
        return Err(format!(
            "start_time is {start_time} (expected seconds since 1970, before 2033)"
        ));
    }
    if !(plan.max_yaw_rate.is_finite() && plan.max_yaw_rate > 0.0) {
        return Err(format!(
            "yaw_rate is {yaw_rate} (expected degrees per second > 0)"
        ));
    }
    if plan.frames == Some(0) {
        return Err("frames is 0 (expected at least 1)".into());
    }
    let route = plan.route_length() / plan.speed + plan.hold;
    if plan.frames.is_none() && route > MAX_DURATION_S {
        return Err(format!(
            "the route takes {route:.0} s (expected at most {MAX_DURATION_S} s; fly faster or shorten it)"
        ));
    }
    plan.lidar.check()?;
    plan.depth.check()
}

impl FlightPlan {
    /// Metres from the first waypoint through all the others.
    pub fn route_length(&self) -> f64 {
        self.waypoints
            .windows(2)
            .map(|w| (w[1] - w[0]).norm())
            .sum()
    }
}

/// Where the body is and how it moves, in the `map` frame; roll and pitch stay zero.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyState {
    pub position: Point3<f64>,
    pub velocity: Vector3<f64>,
    /// Radians about z, from x.
    pub yaw: f64,
    pub yaw_rate: f64,
}

impl BodyState {
    pub fn world_from_body(&self) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::from(self.position.coords),
            UnitQuaternion::from_euler_angles(0.0, 0.0, self.yaw),
        )
    }
}

/// Flies towards the front of its route at a constant speed; `step` advances the clock.
#[derive(Debug, Clone)]
pub struct Flyer {
    state: BodyState,
    route: VecDeque<Point3<f64>>,
    speed: f64,
    max_yaw_rate: f64,
}

/// Horizontal speeds below this leave the yaw where it is (climbing, hovering).
const YAW_HOLD_SPEED: f64 = 1e-6;

impl Flyer {
    /// At rest at `start` facing `yaw`, with an empty route.
    pub fn new(start: Point3<f64>, yaw: f64, speed: f64, max_yaw_rate: f64) -> Flyer {
        Flyer {
            state: BodyState {
                position: start,
                velocity: Vector3::zeros(),
                yaw,
                yaw_rate: 0.0,
            },
            route: VecDeque::new(),
            speed,
            max_yaw_rate,
        }
    }

    /// At the plan's first waypoint, facing along its first horizontal leg.
    pub fn for_plan(plan: &FlightPlan) -> Flyer {
        let heading = plan
            .waypoints
            .windows(2)
            .map(|w| w[1] - w[0])
            .find(|d| d.xy().norm() > YAW_HOLD_SPEED)
            .map_or(0.0, |d| d.y.atan2(d.x));
        let mut flyer = Flyer::new(plan.waypoints[0], heading, plan.speed, plan.max_yaw_rate);
        flyer.set_route(plan.waypoints[1..].iter().copied());
        flyer
    }

    /// Replaces what is left of the route (how a planner steers).
    pub fn set_route(&mut self, targets: impl IntoIterator<Item = Point3<f64>>) {
        self.route = targets.into_iter().collect();
    }

    pub fn set_speed(&mut self, speed: f64) {
        self.speed = speed;
    }

    pub fn state(&self) -> &BodyState {
        &self.state
    }

    /// True once the last target is reached.
    pub fn arrived(&self) -> bool {
        self.route.is_empty()
    }

    /// Advances `dt` seconds: moves `speed·dt` along the route, then turns towards the
    /// direction of travel at no more than the maximum yaw rate.
    pub fn step(&mut self, dt: f64) {
        if dt <= 0.0 {
            return;
        }
        let before = self.state.position;
        let mut budget = self.speed * dt;
        while let Some(&target) = self.route.front() {
            let to_target = target - self.state.position;
            let distance = to_target.norm();
            if distance <= budget {
                self.state.position = target;
                budget -= distance;
                self.route.pop_front();
            } else {
                self.state.position += to_target * (budget / distance);
                break;
            }
        }
        self.state.velocity = (self.state.position - before) / dt;
        let yaw_before = self.state.yaw;
        self.state.yaw = turn_towards(yaw_before, &self.state.velocity, self.max_yaw_rate, dt);
        self.state.yaw_rate = wrap_angle(self.state.yaw - yaw_before) / dt;
    }
}

/// The yaw after `dt` seconds of turning from `yaw` towards the direction of `velocity` at no
/// more than `max_yaw_rate`; climbing straight up or hovering keeps the yaw.
pub(super) fn turn_towards(yaw: f64, velocity: &Vector3<f64>, max_yaw_rate: f64, dt: f64) -> f64 {
    if velocity.xy().norm() <= YAW_HOLD_SPEED {
        return yaw;
    }
    let heading = velocity.y.atan2(velocity.x);
    let turn = wrap_angle(heading - yaw);
    let limit = max_yaw_rate * dt;
    wrap_angle(yaw + turn.clamp(-limit, limit))
}

/// The same angle in (-π, π].
pub(super) fn wrap_angle(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let wrapped = (a + PI).rem_euclid(TAU) - PI;
    if wrapped == -PI {
        PI
    } else {
        wrapped
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan(text: &str) -> Result<FlightPlan, String> {
        parse_flight(Path::new("f.yaml"), text).map_err(|e| e.to_string())
    }

    #[test]
    fn flies_the_route_at_speed_and_turns_with_the_velocity() {
        let p = plan("speed: 2\nwaypoints: [[0, 0, 1], [4, 0, 1], [4, 4, 1]]\n").unwrap();
        assert_eq!(p.route_length(), 8.0);
        let mut flyer = Flyer::for_plan(&p);
        assert_eq!(flyer.state().yaw, 0.0);
        flyer.step(1.0);
        assert_eq!(flyer.state().position, Point3::new(2.0, 0.0, 1.0));
        assert_eq!(flyer.state().velocity, Vector3::new(2.0, 0.0, 0.0));
        // Past the corner: 2 m along x, then 1 m along y, all in one step.
        flyer.step(1.5);
        assert_eq!(flyer.state().position, Point3::new(4.0, 1.0, 1.0));
        assert!(flyer.state().yaw > 0.0 && flyer.state().yaw < std::f64::consts::FRAC_PI_2);
        for _ in 0..100 {
            flyer.step(0.02);
        }
        assert!(flyer.arrived());
        assert_eq!(flyer.state().position, Point3::new(4.0, 4.0, 1.0));
        assert!((flyer.state().yaw - std::f64::consts::FRAC_PI_2).abs() < 1e-9);
        assert_eq!(flyer.state().velocity, Vector3::zeros());
    }

    #[test]
    fn yaw_rate_is_limited_and_wraps_the_short_way() {
        let mut flyer = Flyer::new(Point3::origin(), 3.0, 1.0, 1.0);
        flyer.set_route([Point3::new(-10.0, -0.5, 0.0)]);
        flyer.step(0.1);
        // Heading is about -3.09 rad: the short way from 3.0 is up through π.
        assert!(
            (flyer.state().yaw_rate - 1.0).abs() < 1e-9,
            "{}",
            flyer.state().yaw_rate
        );
        assert_eq!(wrap_angle(-std::f64::consts::PI), std::f64::consts::PI);
    }

    #[test]
    fn malformed_flights_say_what_was_expected() {
        for (text, words) in [
            ("", "empty file"),
            (
                "speed: fast\nwaypoints: [[0,0,0]]\n",
                "not a valid flight file",
            ),
            ("waypoints: [[0,0,0]]\n", "missing field `speed`"),
            ("speed: 0\nwaypoints: [[0,0,0]]\n", "speed is 0"),
            ("speed: 1\nwaypoints: []\n", "no waypoints"),
            (
                "speed: 1\nwaypoints: [[0,0,.inf]]\n",
                "waypoints[0] is [0.0, 0.0, inf]",
            ),
            ("speed: 1\nwaypoints: [[0,0,0]]\ngoal: [1, 2]\n", "goal"),
            ("speed: 1\nwaypoints: [[0,0,0]]\nframes: 0\n", "frames is 0"),
            (
                "speed: 1\nwaypoints: [[0,0,0]]\nlidar: {beams: 0}\n",
                "lidar.beams is 0",
            ),
            (
                "speed: 1\nwaypoints: [[0,0,0]]\ndepth: {hfov: 200}\n",
                "depth.hfov is 200",
            ),
            (
                "speed: 1\nwaypoints: [[0,0,0]]\nlidar: {lasers: 3}\n",
                "unknown field `lasers`",
            ),
            (
                "speed: 0.001\nwaypoints: [[0,0,0], [100,0,0]]\n",
                "the route takes 100000 s",
            ),
        ] {
            let err = plan(text).unwrap_err();
            assert!(err.contains(words), "{err:?} should say {words:?}");
            assert!(!err.contains('\n'), "{err:?} is one line");
        }
    }
}
