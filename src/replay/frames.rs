//! The synchronizer: one planner frame per cloud message, in the reader's total order, with
//! the robot pose from odometry at the cloud's stamp and the last goal logged before it.
//! Frames that cannot be assembled are skipped and counted by reason, never silently.

use crate::bag::msgs::{Decoded, MessageType, Odometry};
use crate::bag::{Bag, BagError, MessageRef};
use crate::planner::Frame;
use nalgebra::{Point3, UnitQuaternion, Vector3};
use std::collections::BTreeMap;

/// Where the cloud's points are expressed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CloudFrame {
    /// Already in the world frame (a registered scan); a cloud in another frame is skipped.
    Map,
    /// In the body frame: brought into the map with the odometry pose at its stamp.
    Body,
}

/// How the pose at a cloud's stamp is found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PoseAt {
    /// Linear in position and spherical in rotation between the odometry either side.
    Interpolate,
    /// The last odometry at or before the stamp.
    LastBefore,
}

#[derive(Debug, Clone, PartialEq)]
pub struct FrameOptions {
    pub cloud_topic: String,
    pub odom_topic: String,
    pub goal_topic: String,
    /// Replaces every goal in the bag.
    pub goal: Option<Point3<f64>>,
    pub cloud_frame: CloudFrame,
    pub pose_at: PoseAt,
    /// The name of the world frame.
    pub world_frame: String,
}

impl Default for FrameOptions {
    fn default() -> Self {
        FrameOptions {
            cloud_topic: "/registered_scan".into(),
            odom_topic: "/state_estimation".into(),
            goal_topic: "/goal_point".into(),
            goal: None,
            cloud_frame: CloudFrame::Map,
            pose_at: PoseAt::Interpolate,
            world_frame: "map".into(),
        }
    }
}

/// One odometry sample: stamp and world_from_body.
#[derive(Debug, Clone, Copy, PartialEq)]
struct PoseSample {
    stamp_ns: i64,
    position: Vector3<f64>,
    rotation: UnitQuaternion<f64>,
}

/// Frames of a bag, assembled lazily so only one cloud is decoded at a time.
pub struct Frames<'a> {
    messages: Box<dyn Iterator<Item = MessageRef<'a>> + 'a>,
    options: FrameOptions,
    poses: Vec<PoseSample>,
    goal: Option<Point3<f64>>,
    next_index: u64,
    /// Skipped clouds by reason.
    pub skipped: BTreeMap<String, u64>,
}

impl<'a> Frames<'a> {
    /// Reads the odometry first (a pose is interpolated from samples on both sides), then is
    /// ready to hand out frames.
    pub fn new(bag: &'a Bag, options: FrameOptions) -> Result<Frames<'a>, BagError> {
        bag.require_topic(&options.cloud_topic)?;
        bag.require_topic(&options.odom_topic)?;
        let mut poses = Vec::new();
        for m in bag.messages().filter(|m| m.topic == options.odom_topic) {
            let Decoded::Odometry(o) = m.decode_as(MessageType::Odometry)? else {
                continue;
            };
            poses.push(pose_sample(&o));
        }
        // Stamps, not log times, place a pose; a stable sort keeps equal stamps in log order.
        poses.sort_by_key(|p| p.stamp_ns);
        let options_goal = options.goal;
        let topics = [options.cloud_topic.clone(), options.goal_topic.clone()];
        Ok(Frames {
            messages: Box::new(
                bag.messages()
                    .filter(move |m| topics.iter().any(|t| t == m.topic)),
            ),
            options,
            poses,
            goal: options_goal,
            next_index: 0,
            skipped: BTreeMap::new(),
        })
    }

    fn skip(&mut self, reason: impl Into<String>) {
        *self.skipped.entry(reason.into()).or_default() += 1;
    }

    /// The pose at `stamp`, or why there is none.
    fn pose_at(&self, stamp: i64) -> Result<PoseSample, &'static str> {
        let after = self.poses.partition_point(|p| p.stamp_ns <= stamp);
        if after == 0 {
            return Err("before the first odometry");
        }
        let before = self.poses[after - 1];
        if before.stamp_ns == stamp || self.options.pose_at == PoseAt::LastBefore {
            return Ok(before);
        }
        let Some(next) = self.poses.get(after) else {
            return Err("after the last odometry");
        };
        let t = (stamp - before.stamp_ns) as f64 / (next.stamp_ns - before.stamp_ns) as f64;
        Ok(PoseSample {
            stamp_ns: stamp,
            // a + (b − a)·t, so a pose between two equal samples is exactly that sample.
            position: before.position + (next.position - before.position) * t,
            rotation: before.rotation.slerp(&next.rotation, t),
        })
    }

    fn assemble(&mut self, m: &MessageRef<'_>) -> Result<Option<Frame>, BagError> {
        let Decoded::PointCloud2(cloud) = m.decode_as(MessageType::PointCloud2)? else {
            return Ok(None);
        };
        let stamp = cloud.header.stamp.as_ns();
        let pose = match self.pose_at(stamp) {
            Ok(p) => p,
            Err(reason) => {
                self.skip(format!("cloud stamp {reason}"));
                return Ok(None);
            }
        };
        let in_map = cloud.header.frame_id == self.options.world_frame;
        if self.options.cloud_frame == CloudFrame::Map && !in_map {
            self.skip(format!(
                "cloud in frame `{}`, not `{}` (use --cloud-frame body)",
                cloud.header.frame_id, self.options.world_frame
            ));
            return Ok(None);
        }
        let points = cloud.xyz().map_err(|e| BagError::Message {
            at: m.at(),
            reason: e.to_string(),
        })?;
        let to_world = |p: &[f64; 3]| {
            let v = Vector3::new(p[0], p[1], p[2]);
            match self.options.cloud_frame {
                CloudFrame::Map => Point3::from(v),
                CloudFrame::Body => Point3::from(pose.rotation * v + pose.position),
            }
        };
        let frame = Frame {
            index: self.next_index,
            stamp_ns: u64::try_from(stamp).unwrap_or(0),
            cloud: points.points.iter().map(to_world).collect(),
            robot: Point3::from(pose.position),
            goal: self.goal,
        };
        self.next_index += 1;
        Ok(Some(frame))
    }
}

impl Iterator for Frames<'_> {
    type Item = Result<Frame, BagError>;

    fn next(&mut self) -> Option<Self::Item> {
        while let Some(m) = self.messages.next() {
            if m.topic == self.options.goal_topic && m.topic != self.options.cloud_topic {
                if self.options.goal.is_none() {
                    match m.decode_as(MessageType::PointStamped) {
                        Ok(Decoded::PointStamped(g)) => {
                            self.goal = Some(Point3::new(g.point.x, g.point.y, g.point.z))
                        }
                        Ok(_) => {}
                        Err(e) => return Some(Err(e)),
                    }
                }
                continue;
            }
            match self.assemble(&m) {
                Ok(Some(frame)) => return Some(Ok(frame)),
                Ok(None) => continue,
                Err(e) => return Some(Err(e)),
            }
        }
        None
    }
}

fn pose_sample(o: &Odometry) -> PoseSample {
    let p = o.pose.pose.position;
    let q = o.pose.pose.orientation;
    PoseSample {
        stamp_ns: o.header.stamp.as_ns(),
        position: Vector3::new(p.x, p.y, p.z),
        // An all-zero quaternion (an unset field) is read as no rotation, not as NaN.
        rotation: if q.w == 0.0 && q.x == 0.0 && q.y == 0.0 && q.z == 0.0 {
            UnitQuaternion::identity()
        } else {
            UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q.w, q.x, q.y, q.z))
        },
    }
}
