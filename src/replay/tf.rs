//! A TF buffer: it keeps the transforms of `/tf` and `/tf_static` fed to it, a bounded history
//! per link, and brings a frame into the world frame at a stamp by chaining links as tf2 does.

use super::frames::PoseAt;
use crate::bag::msgs::{TfMessage, TransformStamped};
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use std::collections::{BTreeMap, VecDeque};

/// A rigid transform (parent_from_child) and the stamp it holds at.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StampedPose {
    pub stamp_ns: i64,
    pub pose: Isometry3<f64>,
}

/// `a` moved the fraction `t` of the way to `b`: translation linear, rotation spherical.
pub fn interpolate(a: &Isometry3<f64>, b: &Isometry3<f64>, t: f64) -> Isometry3<f64> {
    // a + (b − a)·t, so a pose between two equal samples is exactly that sample.
    let translation = a.translation.vector + (b.translation.vector - a.translation.vector) * t;
    Isometry3::from_parts(
        Translation3::from(translation),
        a.rotation.slerp(&b.rotation, t),
    )
}

/// The pose at `stamp` from the last sample at or before it and the first one after it;
/// `None` when interpolating needs a later sample that is not there.
pub fn pose_between(
    before: &StampedPose,
    after: Option<&StampedPose>,
    stamp: i64,
    pose_at: PoseAt,
) -> Option<Isometry3<f64>> {
    if before.stamp_ns == stamp || pose_at == PoseAt::LastBefore {
        return Some(before.pose);
    }
    let after = after?;
    let t = (stamp - before.stamp_ns) as f64 / (after.stamp_ns - before.stamp_ns) as f64;
    Some(interpolate(&before.pose, &after.pose, t))
}

/// How much the buffer keeps, and how far outside its samples a lookup may reach.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TfLimits {
    /// A link's samples older than its newest by more than this are dropped (tf2 keeps 10 s).
    pub history_ns: i64,
    /// At most this many samples per link, however close their stamps are.
    pub max_samples: usize,
    /// A stamp this close outside a link's samples takes the nearest sample instead of failing.
    pub tolerance_ns: i64,
}

impl Default for TfLimits {
    fn default() -> Self {
        TfLimits {
            history_ns: 10_000_000_000,
            max_samples: 10_000,
            tolerance_ns: 1_000_000,
        }
    }
}

/// Which side of a link's samples a stamp fell on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Extrapolation {
    Past,
    Future,
}

impl std::fmt::Display for Extrapolation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Extrapolation::Past => "past (the stamp is before the oldest transform kept)",
            Extrapolation::Future => {
                "future (the stamp is after the newest transform logged so far)"
            }
        })
    }
}

/// Why a frame could not be brought into the world frame. The messages carry frames but no
/// stamps, so equal failures are counted together.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TfLookupError {
    #[error("frame `{frame}` is in no transform logged so far")]
    UnknownFrame { frame: String },
    #[error("no chain of transforms from `{frame}` to `{world}` (it ends at `{root}`)")]
    NoChainToWorld {
        frame: String,
        root: String,
        world: String,
    },
    #[error("the transforms from `{frame}` towards the world frame go round in a loop")]
    Loop { frame: String },
    #[error("`{parent}` → `{child}`: extrapolation into the {direction}")]
    Extrapolation {
        parent: String,
        child: String,
        direction: Extrapolation,
        stamp_ns: i64,
        oldest_ns: i64,
        newest_ns: i64,
    },
}

/// What is wrong with one transform of a TFMessage.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TfProblem {
    #[error("child_frame_id is empty")]
    NoChildFrame,
    #[error("header.frame_id is empty")]
    NoParentFrame,
    #[error("a frame cannot be its own parent")]
    SelfTransform,
    #[error("translation ({0}, {1}, {2}) is not finite")]
    Translation(f64, f64, f64),
    #[error("rotation (x {0}, y {1}, z {2}, w {3}) is not a unit quaternion")]
    Rotation(f64, f64, f64, f64),
}

/// A transform the buffer refuses, as tf2 does; the whole message is refused with it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("TFMessage transform #{index} (`{parent}` → `{child}`): {problem}")]
pub struct TfInputError {
    pub index: usize,
    pub parent: String,
    pub child: String,
    pub problem: TfProblem,
}

/// One child frame's link to its parent.
#[derive(Debug, Clone)]
enum Link {
    /// From a static topic: holds at every stamp.
    Static {
        parent: String,
        pose: Isometry3<f64>,
    },
    /// Sorted by stamp, never empty, one sample per stamp.
    Dynamic {
        parent: String,
        samples: VecDeque<StampedPose>,
    },
}

impl Link {
    fn parent(&self) -> &str {
        match self {
            Link::Static { parent, .. } | Link::Dynamic { parent, .. } => parent,
        }
    }
}

/// The transforms seen so far, by child frame.
#[derive(Debug, Clone)]
pub struct TfBuffer {
    world_frame: String,
    pose_at: PoseAt,
    limits: TfLimits,
    links: BTreeMap<String, Link>,
}

impl TfBuffer {
    pub fn new(world_frame: impl Into<String>, pose_at: PoseAt, limits: TfLimits) -> TfBuffer {
        TfBuffer {
            world_frame: world_frame.into(),
            pose_at,
            limits,
            links: BTreeMap::new(),
        }
    }

    /// Adds a message's transforms, timeless ones when it comes from a static topic. A child
    /// frame has one parent: a transform that names another parent, or that turns a static
    /// link dynamic or back, starts the link afresh.
    pub fn insert(&mut self, message: &TfMessage, is_static: bool) -> Result<(), TfInputError> {
        let checked = message
            .transforms
            .iter()
            .enumerate()
            .map(|(index, t)| parent_from_child(t).map_err(|problem| refusal(index, t, problem)))
            .collect::<Result<Vec<_>, _>>()?;
        for (t, pose) in message.transforms.iter().zip(checked) {
            let parent = &t.header.frame_id;
            let sample = StampedPose {
                stamp_ns: t.header.stamp.as_ns(),
                pose,
            };
            let link = self.links.get_mut(&t.child_frame_id);
            match link {
                Some(Link::Dynamic { parent: p, samples }) if !is_static && p == parent => {
                    add_sample(samples, sample, &self.limits)
                }
                _ => {
                    let fresh = if is_static {
                        Link::Static {
                            parent: parent.clone(),
                            pose,
                        }
                    } else {
                        Link::Dynamic {
                            parent: parent.clone(),
                            samples: VecDeque::from([sample]),
                        }
                    };
                    self.links.insert(t.child_frame_id.clone(), fresh);
                }
            }
        }
        Ok(())
    }

    /// world_from_frame at `stamp_ns`: the links from `frame` up to the world frame, each at
    /// that stamp, composed.
    pub fn world_from(&self, frame: &str, stamp_ns: i64) -> Result<Isometry3<f64>, TfLookupError> {
        let mut ancestor = frame;
        let mut ancestor_from_frame = Isometry3::identity();
        // A chain without repeats uses each link at most once.
        for _ in 0..=self.links.len() {
            if ancestor == self.world_frame {
                return Ok(ancestor_from_frame);
            }
            let Some(link) = self.links.get(ancestor) else {
                let known = ancestor != frame || self.links.values().any(|l| l.parent() == frame);
                return Err(if known {
                    TfLookupError::NoChainToWorld {
                        frame: frame.into(),
                        root: ancestor.into(),
                        world: self.world_frame.clone(),
                    }
                } else {
                    TfLookupError::UnknownFrame {
                        frame: frame.into(),
                    }
                });
            };
            let parent_from_ancestor = self.link_at(ancestor, link, stamp_ns)?;
            ancestor_from_frame = parent_from_ancestor * ancestor_from_frame;
            ancestor = link.parent();
        }
        Err(TfLookupError::Loop {
            frame: frame.into(),
        })
    }

    /// parent_from_child of one link at `stamp`: interpolated between the samples either side
    /// (or the last one before, per `pose_at`), never extrapolated past the tolerance.
    fn link_at(
        &self,
        child: &str,
        link: &Link,
        stamp: i64,
    ) -> Result<Isometry3<f64>, TfLookupError> {
        let (parent, samples) = match link {
            Link::Static { pose, .. } => return Ok(*pose),
            Link::Dynamic { parent, samples } => (parent, samples),
        };
        let (Some(oldest), Some(newest)) = (samples.front(), samples.back()) else {
            return Err(TfLookupError::UnknownFrame {
                frame: child.into(),
            });
        };
        let fail = |direction| TfLookupError::Extrapolation {
            parent: parent.clone(),
            child: child.into(),
            direction,
            stamp_ns: stamp,
            oldest_ns: oldest.stamp_ns,
            newest_ns: newest.stamp_ns,
        };
        let tolerance = self.limits.tolerance_ns;
        if stamp < oldest.stamp_ns {
            return if oldest.stamp_ns.saturating_sub(stamp) <= tolerance {
                Ok(oldest.pose)
            } else {
                Err(fail(Extrapolation::Past))
            };
        }
        let after = samples.partition_point(|s| s.stamp_ns <= stamp);
        let before = &samples[after - 1];
        match pose_between(before, samples.get(after), stamp, self.pose_at) {
            Some(pose) => Ok(pose),
            None if stamp.saturating_sub(newest.stamp_ns) <= tolerance => Ok(newest.pose),
            None => Err(fail(Extrapolation::Future)),
        }
    }
}

fn refusal(index: usize, t: &TransformStamped, problem: TfProblem) -> TfInputError {
    TfInputError {
        index,
        parent: t.header.frame_id.clone(),
        child: t.child_frame_id.clone(),
        problem,
    }
}

/// The transform as an isometry, or what tf2 would refuse it for.
fn parent_from_child(t: &TransformStamped) -> Result<Isometry3<f64>, TfProblem> {
    if t.child_frame_id.is_empty() {
        return Err(TfProblem::NoChildFrame);
    }
    if t.header.frame_id.is_empty() {
        return Err(TfProblem::NoParentFrame);
    }
    if t.header.frame_id == t.child_frame_id {
        return Err(TfProblem::SelfTransform);
    }
    let v = t.transform.translation;
    let translation = Vector3::new(v.x, v.y, v.z);
    if !translation.iter().all(|c| c.is_finite()) {
        return Err(TfProblem::Translation(v.x, v.y, v.z));
    }
    let r = t.transform.rotation;
    let q = Quaternion::new(r.w, r.x, r.y, r.z);
    // tf2's tolerance on the squared norm (within it the quaternion is normalized); `le`
    // rather than `>` so that a NaN is refused too.
    if !(q.norm_squared() - 1.0).abs().le(&0.01) {
        return Err(TfProblem::Rotation(r.x, r.y, r.z, r.w));
    }
    Ok(Isometry3::from_parts(
        Translation3::from(translation),
        UnitQuaternion::from_quaternion(q),
    ))
}

/// Inserts in stamp order and trims the link to its limits. Like tf2, a sample older than the
/// history kept, or with a stamp already held, is ignored.
fn add_sample(samples: &mut VecDeque<StampedPose>, sample: StampedPose, limits: &TfLimits) {
    let newest = samples.back().map_or(sample.stamp_ns, |s| s.stamp_ns);
    if sample.stamp_ns < newest.saturating_sub(limits.history_ns) {
        return;
    }
    let at = samples.partition_point(|s| s.stamp_ns < sample.stamp_ns);
    if samples
        .get(at)
        .is_some_and(|s| s.stamp_ns == sample.stamp_ns)
    {
        return;
    }
    samples.insert(at, sample);
    let newest = samples.back().map_or(sample.stamp_ns, |s| s.stamp_ns);
    let oldest_kept = newest.saturating_sub(limits.history_ns);
    while samples.len() > limits.max_samples.max(1)
        || samples.front().is_some_and(|s| s.stamp_ns < oldest_kept)
    {
        samples.pop_front();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bag::msgs::{Header, Time, Transform};
    use std::f64::consts::FRAC_PI_2;

    const S: i64 = 1_000_000_000;

    fn link(parent: &str, child: &str, stamp_ns: i64, xyz: [f64; 3], yaw: f64) -> TransformStamped {
        let q = UnitQuaternion::from_euler_angles(0.0, 0.0, yaw);
        let mut t = TransformStamped {
            header: Header {
                stamp: Time::from_ns(stamp_ns),
                frame_id: parent.into(),
            },
            child_frame_id: child.into(),
            transform: Transform::default(),
        };
        t.transform.translation.x = xyz[0];
        t.transform.translation.y = xyz[1];
        t.transform.translation.z = xyz[2];
        t.transform.rotation.x = q.i;
        t.transform.rotation.y = q.j;
        t.transform.rotation.z = q.k;
        t.transform.rotation.w = q.w;
        t
    }

    fn message(transforms: Vec<TransformStamped>) -> TfMessage {
        TfMessage { transforms }
    }

    /// map → odom moving from the origin to (2, 4, −2) and turning 90° over 2 s; a static
    /// base_link → velodyne 1 m ahead; odom → base_link fixed on /tf at 0 and 2 s.
    fn buffer(pose_at: PoseAt) -> TfBuffer {
        let mut tf = TfBuffer::new("map", pose_at, TfLimits::default());
        let fixed = |t| link("odom", "base_link", t, [0.0; 3], 0.0);
        tf.insert(
            &message(vec![link("base_link", "velodyne", 0, [1.0, 0.0, 0.0], 0.0)]),
            true,
        )
        .unwrap();
        tf.insert(
            &message(vec![link("map", "odom", 0, [0.0; 3], 0.0), fixed(0)]),
            false,
        )
        .unwrap();
        tf.insert(
            &message(vec![
                link("map", "odom", 2 * S, [2.0, 4.0, -2.0], FRAC_PI_2),
                fixed(2 * S),
            ]),
            false,
        )
        .unwrap();
        tf
    }

    fn assert_near(a: &Isometry3<f64>, b: &Isometry3<f64>) {
        assert!(
            (a.translation.vector - b.translation.vector).norm() < 1e-12
                && a.rotation.angle_to(&b.rotation) < 1e-12,
            "{a} vs {b}"
        );
    }

    fn pose(xyz: [f64; 3], yaw: f64) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::new(xyz[0], xyz[1], xyz[2]),
            UnitQuaternion::from_euler_angles(0.0, 0.0, yaw),
        )
    }

    #[test]
    fn half_way_is_half_the_translation_and_half_the_turn() {
        let tf = buffer(PoseAt::Interpolate);
        let odom = tf.world_from("odom", S).unwrap();
        assert_near(&odom, &pose([1.0, 2.0, -1.0], FRAC_PI_2 / 2.0));
        // The static link is chained on: 1 m ahead along the half-turned x axis.
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let velodyne = tf.world_from("velodyne", S).unwrap();
        assert_near(&velodyne, &pose([1.0 + h, 2.0 + h, -1.0], FRAC_PI_2 / 2.0));
        assert_near(&tf.world_from("map", 123).unwrap(), &Isometry3::identity());
    }

    #[test]
    fn last_before_takes_the_earlier_sample() {
        let tf = buffer(PoseAt::LastBefore);
        assert_near(&tf.world_from("odom", S).unwrap(), &Isometry3::identity());
        assert_near(
            &tf.world_from("odom", 5 * S).unwrap(),
            &pose([2.0, 4.0, -2.0], FRAC_PI_2),
        );
    }

    #[test]
    fn a_stamp_past_the_samples_is_extrapolation_beyond_the_tolerance() {
        let tf = buffer(PoseAt::Interpolate);
        let tolerance = TfLimits::default().tolerance_ns;
        assert!(tf.world_from("odom", 2 * S + tolerance).is_ok());
        assert!(tf.world_from("odom", -tolerance).is_ok());
        let future = tf
            .world_from("velodyne", 2 * S + tolerance + 1)
            .unwrap_err();
        assert!(
            matches!(
                &future,
                TfLookupError::Extrapolation { direction: Extrapolation::Future, newest_ns, .. }
                    if *newest_ns == 2 * S
            ),
            "{future:?}"
        );
        assert!(future
            .to_string()
            .starts_with("`odom` → `base_link`: extrapolation into the future"));
        let past = tf.world_from("odom", -tolerance - 1).unwrap_err();
        assert!(
            matches!(
                past,
                TfLookupError::Extrapolation {
                    direction: Extrapolation::Past,
                    ..
                }
            ),
            "{past:?}"
        );
    }

    #[test]
    fn unknown_frames_broken_chains_and_loops_are_told_apart() {
        let mut tf = buffer(PoseAt::Interpolate);
        assert_eq!(
            tf.world_from("camera", S),
            Err(TfLookupError::UnknownFrame {
                frame: "camera".into()
            })
        );
        tf.insert(
            &message(vec![link("rig", "camera", S, [0.0; 3], 0.0)]),
            false,
        )
        .unwrap();
        let no_chain = TfLookupError::NoChainToWorld {
            frame: "camera".into(),
            root: "rig".into(),
            world: "map".into(),
        };
        assert_eq!(tf.world_from("camera", S), Err(no_chain));
        // A frame known only as a parent has no chain either.
        assert!(matches!(
            tf.world_from("rig", S),
            Err(TfLookupError::NoChainToWorld { .. })
        ));
        tf.insert(
            &message(vec![link("camera", "rig", S, [0.0; 3], 0.0)]),
            false,
        )
        .unwrap();
        assert_eq!(
            tf.world_from("camera", S),
            Err(TfLookupError::Loop {
                frame: "camera".into()
            })
        );
    }

    #[test]
    fn static_links_are_timeless_and_history_is_bounded() {
        let limits = TfLimits {
            history_ns: 10 * S,
            max_samples: 50,
            tolerance_ns: 0,
        };
        let mut tf = TfBuffer::new("map", PoseAt::Interpolate, limits);
        tf.insert(
            &message(vec![link("map", "base", 0, [1.0, 0.0, 0.0], 0.0)]),
            true,
        )
        .unwrap();
        assert!(tf.world_from("base", -1000 * S).is_ok());
        for k in 0..100 {
            let t = link("base", "arm", k * S, [k as f64, 0.0, 0.0], 0.0);
            tf.insert(&message(vec![t]), false).unwrap();
        }
        let Some(Link::Dynamic { samples, .. }) = tf.links.get("arm") else {
            panic!("a dynamic link")
        };
        assert_eq!(samples.len(), 11, "the last 10 s");
        assert!(tf.world_from("arm", 89 * S - 1).is_err());
        let at = tf.world_from("arm", 95 * S).unwrap();
        assert_eq!(at.translation.vector.x, 96.0);
        // A sample older than the history kept, or at a stamp already held, is ignored.
        tf.insert(&message(vec![link("base", "arm", 0, [0.0; 3], 0.0)]), false)
            .unwrap();
        tf.insert(
            &message(vec![link("base", "arm", 95 * S, [0.0; 3], 0.0)]),
            false,
        )
        .unwrap();
        assert_eq!(tf.world_from("arm", 95 * S).unwrap(), at);
        assert!(tf.world_from("arm", 80 * S).is_err());
    }

    #[test]
    fn transforms_tf2_refuses_are_refused_with_the_whole_message() {
        let mut tf = TfBuffer::new("map", PoseAt::Interpolate, TfLimits::default());
        let good = link("map", "odom", 0, [0.0; 3], 0.0);
        let mut zero = link("odom", "base_link", 0, [0.0; 3], 0.0);
        zero.transform.rotation.w = 0.0;
        let mut nan = good.clone();
        nan.transform.translation.y = f64::NAN;
        let cases = [
            (link("map", "", 0, [0.0; 3], 0.0), TfProblem::NoChildFrame),
            (link("", "odom", 0, [0.0; 3], 0.0), TfProblem::NoParentFrame),
            (
                link("odom", "odom", 0, [0.0; 3], 0.0),
                TfProblem::SelfTransform,
            ),
            (nan, TfProblem::Translation(0.0, f64::NAN, 0.0)),
            (zero, TfProblem::Rotation(0.0, 0.0, 0.0, 0.0)),
        ];
        for (bad, problem) in cases {
            let err = tf
                .insert(&message(vec![good.clone(), bad]), false)
                .unwrap_err();
            assert_eq!(err.index, 1);
            assert_eq!(
                std::mem::discriminant(&err.problem),
                std::mem::discriminant(&problem)
            );
        }
        let mut zero = link("odom", "base_link", 0, [0.0; 3], 0.0);
        zero.transform.rotation.w = 0.0;
        assert_eq!(
            tf.insert(&message(vec![zero]), false)
                .unwrap_err()
                .to_string(),
            "TFMessage transform #0 (`odom` → `base_link`): rotation (x 0, y 0, z 0, w 0) is \
             not a unit quaternion"
        );
        assert!(tf.links.is_empty(), "nothing of a refused message is kept");
    }
}
