//! The path follower of a closed-loop flight: a carrot chased along the latest path, with the
//! speed capped where the path turns and where it ends, and the change of velocity per second
//! capped by the acceleration limit. Kinematics only; what the drone senses is not its business.

use super::flight::{turn_towards, BodyState};
use nalgebra::{Point3, Vector3};

/// How hard the drone may fly.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// m/s.
    pub speed: f64,
    /// m/s².
    pub accel: f64,
    /// rad/s.
    pub yaw_rate: f64,
}

/// The carrot leads the drone by this many seconds at its present speed, but never by less
/// than `MIN_LOOKAHEAD_M`: far enough to fly smoothly, near enough to cut corners by
/// centimetres.
const LOOKAHEAD_S: f64 = 0.3;
const MIN_LOOKAHEAD_M: f64 = 0.3;
/// The speed a drone takes a right-angle turn at, as a share of its top speed.
const CORNER_SHARE: f64 = 0.1;

#[derive(Debug, Clone)]
pub struct Follower {
    state: BodyState,
    limits: Limits,
    /// The path being followed; empty means brake and hover.
    path: Vec<Point3<f64>>,
    /// The segment the drone was last closest to: progress never goes back along a path.
    segment: usize,
}

impl Follower {
    /// At rest at `start`, facing `yaw`, with no path.
    pub fn new(start: Point3<f64>, yaw: f64, limits: Limits) -> Follower {
        Follower {
            state: BodyState {
                position: start,
                velocity: Vector3::zeros(),
                yaw,
                yaw_rate: 0.0,
            },
            limits,
            path: Vec::new(),
            segment: 0,
        }
    }

    /// Follows `path` from now on (its first point is usually where the drone is).
    pub fn set_path(&mut self, path: Vec<Point3<f64>>) {
        self.path = path;
        self.segment = 0;
    }

    /// Brakes to a hover where it is.
    pub fn hover(&mut self) {
        self.set_path(Vec::new());
    }

    pub fn state(&self) -> &BodyState {
        &self.state
    }

    /// Advances `dt` seconds.
    pub fn step(&mut self, dt: f64) {
        if dt <= 0.0 {
            return;
        }
        let wanted = self.wanted_velocity();
        let change = wanted - self.state.velocity;
        let most = self.limits.accel * dt;
        let change = if change.norm() > most {
            change * (most / change.norm())
        } else {
            change
        };
        let mut velocity = self.state.velocity + change;
        if velocity.norm() > self.limits.speed {
            velocity *= self.limits.speed / velocity.norm();
        }
        self.state.position += velocity * dt;
        self.state.velocity = velocity;
        let yaw = turn_towards(self.state.yaw, &velocity, self.limits.yaw_rate, dt);
        self.state.yaw_rate = super::flight::wrap_angle(yaw - self.state.yaw) / dt;
        self.state.yaw = yaw;
    }

    /// Towards the carrot, as fast as the turns and the end of the path allow.
    fn wanted_velocity(&mut self) -> Vector3<f64> {
        if self.path.is_empty() {
            return Vector3::zeros();
        }
        let here = self.state.position;
        let (segment, along) = self.closest_ahead(&here);
        self.segment = segment;
        let lookahead = (self.state.velocity.norm() * LOOKAHEAD_S).max(MIN_LOOKAHEAD_M);
        let carrot = self.point_along(segment, along + lookahead);
        let to_carrot = carrot - here;
        let distance = to_carrot.norm();
        if distance < 1e-9 {
            return Vector3::zeros();
        }
        let speed = self.speed_cap(segment, along, distance);
        to_carrot * (speed.min(self.limits.speed) / distance)
    }

    /// The segment at or after the current one nearest to `p`, and how far along it the
    /// nearest point lies.
    fn closest_ahead(&self, p: &Point3<f64>) -> (usize, f64) {
        if self.path.len() == 1 {
            return (0, 0.0);
        }
        let mut best = (self.segment, 0.0, f64::INFINITY);
        for (k, w) in self.path.windows(2).enumerate().skip(self.segment) {
            let d = w[1] - w[0];
            let length = d.norm();
            let along = if length > 0.0 {
                ((p - w[0]).dot(&d) / length).clamp(0.0, length)
            } else {
                0.0
            };
            let gap = (w[0] + d * (along / length.max(1e-12)) - p).norm();
            if gap < best.2 {
                best = (k, along, gap);
            }
        }
        (best.0, best.1)
    }

    /// The point `distance` metres along the path from the start of `segment` (its end past
    /// the last point).
    fn point_along(&self, segment: usize, mut distance: f64) -> Point3<f64> {
        for w in self.path.windows(2).skip(segment) {
            let length = (w[1] - w[0]).norm();
            if distance <= length && length > 0.0 {
                return w[0] + (w[1] - w[0]) * (distance / length);
            }
            distance -= length;
        }
        *self.path.last().expect("a path")
    }

    /// The fastest the drone may go now and still stop at the path's end, and slow down to
    /// take each of the next turns.
    fn speed_cap(&self, segment: usize, along: f64, to_carrot: f64) -> f64 {
        let (top, accel) = (self.limits.speed, self.limits.accel);
        let reach = |v_then: f64, distance: f64| (v_then * v_then + 2.0 * accel * distance).sqrt();
        if self.path.len() == 1 {
            return reach(0.0, to_carrot);
        }
        let mut cap = f64::INFINITY;
        let mut ahead = -along;
        for k in segment..self.path.len() - 1 {
            let (a, b) = (self.path[k], self.path[k + 1]);
            ahead += (b - a).norm();
            let v_then = match self.path.get(k + 2) {
                None => 0.0,
                Some(c) => {
                    let (u, w) = (b - a, c - b);
                    let cos = if u.norm() > 0.0 && w.norm() > 0.0 {
                        u.dot(&w) / (u.norm() * w.norm())
                    } else {
                        1.0
                    };
                    // Straight on keeps the top speed; a right angle takes CORNER_SHARE of it.
                    top * (CORNER_SHARE + (1.0 - CORNER_SHARE) * cos.max(0.0))
                }
            };
            cap = cap.min(reach(v_then, ahead.max(0.0)));
            if ahead > top * top / accel {
                break;
            }
        }
        cap
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const LIMITS: Limits = Limits {
        speed: 2.0,
        accel: 1.0,
        yaw_rate: 1.5,
    };

    fn fly(follower: &mut Follower, seconds: f64) -> (f64, f64) {
        let (mut top_speed, mut top_accel) = (0.0f64, 0.0f64);
        let dt = 0.02;
        for _ in 0..(seconds / dt).round() as usize {
            let before = follower.state().velocity;
            follower.step(dt);
            let v = follower.state().velocity;
            top_speed = top_speed.max(v.norm());
            top_accel = top_accel.max((v - before).norm() / dt);
        }
        (top_speed, top_accel)
    }

    #[test]
    fn keeps_to_its_limits_and_stops_at_the_end_of_the_path() {
        let mut f = Follower::new(Point3::new(0.0, 0.0, 1.0), 0.0, LIMITS);
        f.set_path(vec![
            Point3::new(0.0, 0.0, 1.0),
            Point3::new(10.0, 0.0, 1.0),
            Point3::new(10.0, 10.0, 2.0),
        ]);
        let (top_speed, top_accel) = fly(&mut f, 40.0);
        assert!(top_speed <= LIMITS.speed + 1e-9, "{top_speed}");
        assert!(top_accel <= LIMITS.accel + 1e-6, "{top_accel}");
        let s = f.state();
        assert!(
            (s.position - Point3::new(10.0, 10.0, 2.0)).norm() < 0.05,
            "{:?}",
            s.position
        );
        assert!(s.velocity.norm() < 0.05);
        assert!(
            (s.yaw - std::f64::consts::FRAC_PI_2).abs() < 0.2,
            "{}",
            s.yaw
        );
    }

    #[test]
    fn cuts_a_corner_by_centimetres_only() {
        let mut f = Follower::new(Point3::new(0.0, 0.0, 1.0), 0.0, LIMITS);
        f.set_path(vec![
            Point3::new(0.0, 0.0, 1.0),
            Point3::new(6.0, 0.0, 1.0),
            Point3::new(6.0, 6.0, 1.0),
        ]);
        let off_path = |p: Point3<f64>| {
            let leg = |a: Point3<f64>, b: Point3<f64>| {
                let d = b - a;
                let t = ((p - a).dot(&d) / d.norm_squared()).clamp(0.0, 1.0);
                (a + d * t - p).norm()
            };
            let corner = Point3::new(6.0, 0.0, 1.0);
            leg(Point3::new(0.0, 0.0, 1.0), corner).min(leg(corner, Point3::new(6.0, 6.0, 1.0)))
        };
        let mut widest: f64 = 0.0;
        for _ in 0..1000 {
            f.step(0.02);
            widest = widest.max(off_path(f.state().position));
        }
        assert!(widest < 0.25, "strays {widest} m from the path");
    }

    #[test]
    fn brakes_to_a_hover_without_a_path() {
        let mut f = Follower::new(Point3::origin(), 0.0, LIMITS);
        f.set_path(vec![Point3::origin(), Point3::new(50.0, 0.0, 0.0)]);
        fly(&mut f, 5.0);
        assert!(f.state().velocity.norm() > 1.9);
        f.hover();
        let x = f.state().position.x;
        fly(&mut f, 3.0);
        assert!(f.state().velocity.norm() < 1e-9);
        // From 2 m/s at 1 m/s²: two seconds and two metres to stop.
        assert!((f.state().position.x - x - 2.0).abs() < 0.1);
    }
}
