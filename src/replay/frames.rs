//! The synchronizer: one planner frame per cloud message, in the reader's total order, with
//! the robot pose from odometry at the cloud's stamp and the last goal logged before it.
//! Frames that cannot be assembled are skipped and counted by reason, never silently.

use super::tf::{pose_between, StampedPose, TfBuffer, TfLimits};
use crate::bag::msgs::{Decoded, MessageType, Odometry};
use crate::bag::{Bag, BagError, MessageRef};
use crate::planner::Frame;
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use std::collections::BTreeMap;
use std::iter::Peekable;

/// Where the cloud's points are expressed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CloudFrame {
    /// Already in the world frame (a registered scan); a cloud in another frame is skipped.
    Map,
    /// In the body frame: brought into the map with the odometry pose at its stamp.
    Body,
    /// In the frame its header names: brought into the map with the bag's TF at its stamp.
    Tf,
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
    /// Where `CloudFrame::Tf` reads transforms; a topic named `…_static` holds timeless ones.
    pub tf_topics: Vec<String>,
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
            tf_topics: vec!["/tf".into(), "/tf_static".into()],
        }
    }
}

/// The bag's TF messages, fed to the buffer only as far as the cloud being assembled.
struct TfFeed<'a> {
    messages: Peekable<Box<dyn Iterator<Item = MessageRef<'a>> + 'a>>,
    buffer: TfBuffer,
}

impl TfFeed<'_> {
    /// Feeds every TF message logged at or before `log_time_ns` and no further, so a frame
    /// never depends on what the file holds after it.
    fn advance_to(&mut self, log_time_ns: u64) -> Result<(), BagError> {
        while let Some(m) = self.messages.next_if(|m| m.log_time_ns <= log_time_ns) {
            let Decoded::TfMessage(tf) = m.decode_as(MessageType::TfMessage)? else {
                continue;
            };
            // tf2's convention: the static topic is the one named `…_static`.
            let is_static = m.topic.ends_with("_static");
            self.buffer
                .insert(&tf, is_static)
                .map_err(|e| BagError::Message {
                    at: m.at(),
                    reason: e.to_string(),
                })?;
        }
        Ok(())
    }
}

/// Frames of a bag, assembled lazily so only one cloud is decoded at a time.
pub struct Frames<'a> {
    messages: Box<dyn Iterator<Item = MessageRef<'a>> + 'a>,
    options: FrameOptions,
    poses: Vec<StampedPose>,
    tf: Option<TfFeed<'a>>,
    /// Whether the bag has one of the TF topics: what a skipped cloud's hint suggests.
    bag_has_tf: bool,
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
        let bag_has_tf = options.tf_topics.iter().any(|t| bag.topic(t).is_some());
        if options.cloud_frame == CloudFrame::Tf && !bag_has_tf {
            // Names the first TF topic asked for and lists the topics the bag has.
            bag.require_topic(options.tf_topics.first().map_or("/tf", String::as_str))?;
        }
        let mut poses = Vec::new();
        for m in bag.messages().filter(|m| m.topic == options.odom_topic) {
            let Decoded::Odometry(o) = m.decode_as(MessageType::Odometry)? else {
                continue;
            };
            poses.push(pose_sample(&o));
        }
        // Stamps, not log times, place a pose; a stable sort keeps equal stamps in log order.
        poses.sort_by_key(|p| p.stamp_ns);
        let tf = (options.cloud_frame == CloudFrame::Tf).then(|| {
            let topics = options.tf_topics.clone();
            let messages: Box<dyn Iterator<Item = MessageRef<'a>> + 'a> = Box::new(
                bag.messages()
                    .filter(move |m| topics.iter().any(|t| t == m.topic)),
            );
            TfFeed {
                messages: messages.peekable(),
                buffer: TfBuffer::new(
                    options.world_frame.clone(),
                    options.pose_at,
                    TfLimits::default(),
                ),
            }
        });
        let options_goal = options.goal;
        let topics = [options.cloud_topic.clone(), options.goal_topic.clone()];
        Ok(Frames {
            messages: Box::new(
                bag.messages()
                    .filter(move |m| topics.iter().any(|t| t == m.topic)),
            ),
            options,
            poses,
            tf,
            bag_has_tf,
            goal: options_goal,
            next_index: 0,
            skipped: BTreeMap::new(),
        })
    }

    fn skip(&mut self, reason: impl Into<String>) {
        *self.skipped.entry(reason.into()).or_default() += 1;
    }

    /// world_from_body at `stamp` from odometry, or why there is none.
    fn pose_at(&self, stamp: i64) -> Result<Isometry3<f64>, &'static str> {
        let after = self.poses.partition_point(|p| p.stamp_ns <= stamp);
        let Some(before) = after.checked_sub(1).and_then(|i| self.poses.get(i)) else {
            return Err("before the first odometry");
        };
        pose_between(before, self.poses.get(after), stamp, self.options.pose_at)
            .ok_or("after the last odometry")
    }

    /// world_from_cloud, `None` when the points are already in the world frame; `Err` is the
    /// reason the cloud is skipped.
    fn world_from_cloud(
        &mut self,
        m: &MessageRef<'_>,
        frame_id: &str,
        stamp: i64,
        world_from_body: &Isometry3<f64>,
    ) -> Result<Result<Option<Isometry3<f64>>, String>, BagError> {
        let world = &self.options.world_frame;
        if self.options.cloud_frame == CloudFrame::Body {
            return Ok(Ok(Some(*world_from_body)));
        }
        if frame_id == world {
            return Ok(Ok(None));
        }
        let Some(tf) = self.tf.as_mut() else {
            return Ok(Err(format!(
                "cloud in frame `{frame_id}`, not `{world}` (use --cloud-frame {})",
                if self.bag_has_tf { "tf" } else { "body" }
            )));
        };
        tf.advance_to(m.log_time_ns)?;
        Ok(tf
            .buffer
            .world_from(frame_id, stamp)
            .map(Some)
            .map_err(|e| format!("cloud in frame `{frame_id}` has no TF to `{world}`: {e}")))
    }

    fn assemble(&mut self, m: &MessageRef<'_>) -> Result<Option<Frame>, BagError> {
        let Decoded::PointCloud2(cloud) = m.decode_as(MessageType::PointCloud2)? else {
            return Ok(None);
        };
        let stamp = cloud.header.stamp.as_ns();
        let world_from_body = match self.pose_at(stamp) {
            Ok(p) => p,
            Err(reason) => {
                self.skip(format!("cloud stamp {reason}"));
                return Ok(None);
            }
        };
        let world_from_cloud =
            match self.world_from_cloud(m, &cloud.header.frame_id, stamp, &world_from_body)? {
                Ok(t) => t,
                Err(reason) => {
                    self.skip(reason);
                    return Ok(None);
                }
            };
        let points = cloud.xyz().map_err(|e| BagError::Message {
            at: m.at(),
            reason: e.to_string(),
        })?;
        let point_in_world = |p: &[f64; 3]| {
            let v = Vector3::new(p[0], p[1], p[2]);
            match &world_from_cloud {
                None => Point3::from(v),
                Some(t) => Point3::from(t.rotation * v + t.translation.vector),
            }
        };
        let frame = Frame {
            index: self.next_index,
            stamp_ns: u64::try_from(stamp).unwrap_or(0),
            cloud: points.points.iter().map(point_in_world).collect(),
            robot: Point3::from(world_from_body.translation.vector),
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

fn pose_sample(o: &Odometry) -> StampedPose {
    let p = o.pose.pose.position;
    let q = o.pose.pose.orientation;
    // An all-zero quaternion (an unset field) is read as no rotation, not as NaN.
    let rotation = if q.w == 0.0 && q.x == 0.0 && q.y == 0.0 && q.z == 0.0 {
        UnitQuaternion::identity()
    } else {
        UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q.w, q.x, q.y, q.z))
    };
    StampedPose {
        stamp_ns: o.header.stamp.as_ns(),
        pose: Isometry3::from_parts(Translation3::new(p.x, p.y, p.z), rotation),
    }
}
