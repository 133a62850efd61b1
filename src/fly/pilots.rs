//! The two pilots of a closed-loop flight: Air-FAR, stepped through a replay session so the
//! flight leaves a run directory like a replay's, and the voxel A* on the map accumulated so
//! far (unknown space free), replanned when new obstacles block its path.

use crate::baseline::{self, Occupancy};
use crate::planner::search::Outcome;
use crate::planner::{Config, Frame};
use crate::replay::{ReplayError, Session};
use crate::sim::Steer;
use nalgebra::Point3;
use std::time::Instant;

/// Why the planner's search gave no path, in the words a flight report uses.
fn why_not(outcome: Option<Outcome>) -> &'static str {
    match outcome {
        None => "the frame has no goal",
        Some(Outcome::Found) => "the path is empty",
        Some(Outcome::GoalBelowGround) => "the goal is below the ground",
        Some(Outcome::GoalInObstacle) => "the goal is inside a known obstacle",
        Some(Outcome::StartInObstacle) => "the drone is inside a known obstacle",
        Some(Outcome::NoGraph) => "no graph yet and the goal out of sight",
        Some(Outcome::Disconnected) => "the graph holds no path to the goal",
    }
}

/// Air-FAR: each frame updates the graph and searches, as in a replay.
pub struct AirfarPilot {
    pub session: Session,
    /// Update plus search, per frame, ms.
    pub plan_ms: Vec<f64>,
}

impl AirfarPilot {
    pub fn steer(&mut self, frame: &Frame) -> Result<Steer, ReplayError> {
        let record = self.session.feed(frame)?;
        self.plan_ms.push(record.update_ms + record.search_ms);
        Ok(match record.outcome {
            Some(Outcome::Found) if record.path.len() >= 2 => {
                Steer::Follow(record.path.iter().map(|&p| Point3::from(p)).collect())
            }
            // Path corners lie on the inflation's edge, and a drone that follows them grazes it:
            // the path it has still leads out.
            Some(Outcome::StartInObstacle) => Steer::Keep(why_not(record.outcome).into()),
            outcome => Steer::Hover(why_not(outcome).into()),
        })
    }
}

/// Frames between two A* replans when nothing blocks the path: new free space may open a
/// shorter way.
const REPLAN_EVERY: u64 = 10;
/// A new A* path replaces a clear one only when it is at least this much shorter, m.
const SWITCH_GAIN_M: f64 = 1.0;

/// Unseen space nearer the drone than this, above or below what its sensor can see, is taken
/// as blocked, m: a LiDAR's narrow vertical view leaves the space right above the drone unseen,
/// and an optimistic A* would climb straight into a ceiling it never saw.
const UNSEEN_NEAR_M: f64 = 3.0;

/// The voxel A* system: every frame's points blocked into a grid that only grows, a Lazy
/// Theta* path from the drone to the goal through whatever is not blocked; unknown space counts
/// as free except near the drone.
pub struct AstarPilot {
    grid: Occupancy,
    /// Voxels a ray has crossed or ended in, by flat index.
    seen: Vec<bool>,
    /// The sensor's elevation range, radians (`Sensor::elevation_range`).
    view: (f64, f64),
    radius_xy: f64,
    radius_z: f64,
    path: Vec<Point3<f64>>,
    frames_since_plan: u64,
    /// Time per frame (stamping the points, checking the path, any replan), ms.
    pub plan_ms: Vec<f64>,
    pub replans: u64,
    /// Voxels expanded over all replans.
    pub expanded: u64,
}

impl AstarPilot {
    /// A grid over [min, max] of `voxel` metres, grown by the planner's robot radius across and
    /// half its slab up and down, as the ground truth is; None when it would be too large.
    pub fn new(
        min: Point3<f64>,
        max: Point3<f64>,
        voxel: f64,
        config: &Config,
        view: (f64, f64),
    ) -> Option<AstarPilot> {
        let grid = Occupancy::blank(min, max, voxel)?;
        Some(AstarPilot {
            seen: vec![false; grid.dims.iter().product()],
            view,
            grid,
            radius_xy: config.robot_radius,
            radius_z: config.slab_thickness / 2.0,
            path: Vec::new(),
            frames_since_plan: 0,
            plan_ms: Vec::new(),
            replans: 0,
            expanded: 0,
        })
    }

    pub fn steer(&mut self, frame: &Frame) -> Steer {
        let clock = Instant::now();
        self.grid.stamp(&frame.cloud, self.radius_xy, self.radius_z);
        self.see(&frame.robot, &frame.cloud);
        let grid = self.with_unseen_near(&frame.robot);
        self.frames_since_plan += 1;
        let goal = frame.goal;
        let clear = clear_ahead(&grid, &self.path, &frame.robot);
        if !clear {
            self.path.clear();
        }
        if self.path.is_empty() || self.frames_since_plan >= REPLAN_EVERY {
            if let Some(goal) = goal {
                self.replan(&grid, &frame.robot, &goal);
            }
        }
        self.plan_ms.push(clock.elapsed().as_secs_f64() * 1e3);
        match goal {
            None => Steer::Hover("the frame has no goal".into()),
            Some(_) if self.path.is_empty() => {
                Steer::Hover("the voxel map holds no path to the goal".into())
            }
            Some(_) => Steer::Follow(self.path.clone()),
        }
    }

    /// Marks the voxels along each ray from the drone to its point as seen, and the drone's
    /// own neighbourhood.
    fn see(&mut self, robot: &Point3<f64>, cloud: &[Point3<f64>]) {
        let step = self.grid.voxel / 2.0;
        let mut mark = |p: &Point3<f64>| {
            if let Some(c) = self.grid.cell_of(p) {
                let i = self.grid.index(c);
                self.seen[i] = true;
            }
        };
        for point in cloud {
            let ray = point - robot;
            let steps = (ray.norm() / step).ceil() as usize;
            for k in 0..=steps {
                mark(&(robot + ray * (k as f64 / steps.max(1) as f64)));
            }
        }
        // The drone's own voxel and its 26 neighbours, by index: offsets in metres would land
        // in the wrong voxel when the drone sits on a voxel's face.
        let Some(c) = self.grid.cell_of(robot) else {
            return;
        };
        let grid = &self.grid;
        for n in grid.cells_around(c, [1; 3]) {
            self.seen[grid.index(n)] = true;
        }
    }

    /// The grid with the unseen voxels near the drone and out of its sensor's view blocked too.
    fn with_unseen_near(&self, robot: &Point3<f64>) -> Occupancy {
        let mut grid = self.grid.clone();
        let Some(c) = grid.cell_of(robot) else {
            return grid;
        };
        let r = (UNSEEN_NEAR_M / grid.voxel).ceil() as usize;
        let unseen: Vec<Point3<f64>> = grid
            .cells_around(c, [r; 3])
            .filter(|&n| !self.seen[grid.index(n)])
            .map(|n| grid.centre(n))
            .filter(|centre| {
                let d = centre - robot;
                let elevation = d.z.atan2(d.xy().norm());
                let out_of_view = elevation < self.view.0 || elevation > self.view.1;
                out_of_view && d.norm() <= UNSEEN_NEAR_M
            })
            .collect();
        grid.stamp(&unseen, 0.0, 0.0);
        grid
    }

    /// Searches again; a clear path is kept unless the new one is `SWITCH_GAIN_M` shorter, so
    /// that two routes of about the same length do not take turns and leave the drone rocking
    /// between them.
    fn replan(&mut self, grid: &Occupancy, robot: &Point3<f64>, goal: &Point3<f64>) {
        self.replans += 1;
        self.frames_since_plan = 0;
        let start = free_near(grid, robot);
        let Some(truth) = start.and_then(|s| baseline::plan(grid, &s, goal)) else {
            self.path.clear();
            return;
        };
        self.expanded += truth.expanded;
        let mut path = truth.path;
        path[0] = *robot;
        let kept = remaining_length(&self.path, robot);
        if kept.is_none_or(|kept| baseline::smooth::length(&path) < kept - SWITCH_GAIN_M) {
            self.path = path;
        }
    }
}

/// The drone's own voxel, or the nearest free one within two voxels when the inflation
/// has swallowed it (it flies closer to walls than the grown grid allows).
fn free_near(grid: &Occupancy, p: &Point3<f64>) -> Option<Point3<f64>> {
    let c = grid.cell_of(p)?;
    if !grid.occupied(c) {
        return Some(*p);
    }
    let mut best: Option<(f64, Point3<f64>)> = None;
    for n in grid.cells_around(c, [2; 3]) {
        if grid.occupied(n) {
            continue;
        }
        let centre = grid.centre(n);
        let d = (centre - p).norm();
        if best.is_none_or(|(b, _)| d < b) {
            best = Some((d, centre));
        }
    }
    best.map(|(_, c)| c)
}

/// Whether the rest of the path, from the drone on, is still clear.
fn clear_ahead(grid: &Occupancy, path: &[Point3<f64>], robot: &Point3<f64>) -> bool {
    let Some(next) = nearest_segment(path, robot) else {
        return false;
    };
    // The path's own segments, not the leg from the drone: near a wall the drone sits in
    // grown voxels that no line leaves.
    path[next..]
        .windows(2)
        .all(|w| grid.line_of_sight(&w[0], &w[1]))
}

/// How far the drone still has to fly along `path`, None for no path.
fn remaining_length(path: &[Point3<f64>], robot: &Point3<f64>) -> Option<f64> {
    let next = nearest_segment(path, robot)?;
    let rest = &path[next + 1..];
    Some((rest[0] - robot).norm() + baseline::smooth::length(rest))
}

/// The index of the path's segment nearest to `p` (None for a path of fewer than two points).
fn nearest_segment(path: &[Point3<f64>], p: &Point3<f64>) -> Option<usize> {
    path.windows(2)
        .map(|w| {
            let d = w[1] - w[0];
            let t = if d.norm_squared() > 0.0 {
                ((p - w[0]).dot(&d) / d.norm_squared()).clamp(0.0, 1.0)
            } else {
                0.0
            };
            (w[0] + d * t - p).norm()
        })
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(i, _)| i)
}

#[cfg(test)]
mod tests {
    use super::*;

    const LIDAR_VIEW: (f64, f64) = (-0.2618, 0.2618);

    /// The factory's grid corner and voxel, where the bug showed.
    fn pilot() -> AstarPilot {
        let (lo, hi) = (Point3::new(-2.0, -2.0, 0.0), Point3::new(120.0, 14.0, 8.0));
        AstarPilot::new(lo, hi, 0.4, &Config::default(), LIDAR_VIEW).unwrap()
    }

    fn frame(robot: Point3<f64>, goal: Point3<f64>) -> Frame {
        Frame {
            index: 0,
            stamp_ns: 0,
            cloud: vec![Point3::new(119.0, 13.5, 0.1)],
            robot,
            goal: Some(goal),
        }
    }

    /// The bug: the drone's own neighbourhood was marked seen by offsets in metres, which from a
    /// voxel's corner land one voxel short, so the unseen rule walled the drone in.
    #[test]
    fn regress_a_drone_on_a_voxel_corner_still_finds_the_open_way() {
        // (100 - 0.4 + 2) / 0.4 comes out a hair under 254: one voxel short.
        let (robot, goal) = (Point3::new(100.0, 10.0, 6.0), Point3::new(110.0, 12.0, 6.0));
        match pilot().steer(&frame(robot, goal)) {
            Steer::Follow(path) => {
                assert_eq!(path.first(), Some(&robot));
                assert_eq!(path.last(), Some(&goal));
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn unseen_space_right_above_the_drone_is_not_a_way_but_seen_space_is() {
        let robot = Point3::new(4.1, 4.1, 1.3);
        let above = Point3::new(4.1, 4.1, 3.3);
        let far_up = Point3::new(4.1, 4.1, 7.5);
        let mut p = pilot();
        assert!(matches!(p.steer(&frame(robot, above)), Steer::Hover(_)));
        // A ray that passed through the column shows it free.
        let mut seen = frame(robot, above);
        seen.cloud = vec![far_up];
        assert!(matches!(p.steer(&seen), Steer::Follow(_)));
    }
}
