//! `airfar bag info` and `airfar bag cat`: print what a bag holds and its decoded messages.

use airfar::bag::msgs::json::line_json;
use airfar::bag::msgs::Decoded;
use airfar::bag::{Bag, BagError, BagInfo, MessageRef};
use clap::Subcommand;
use std::io::Write;
use std::path::PathBuf;

#[derive(Debug, Subcommand)]
pub enum BagCommand {
    /// Files, duration, start and end, message counts and topics, like `ros2 bag info`.
    Info {
        /// A rosbag2 directory (metadata.yaml + .mcap files) or a bare .mcap file.
        bag: PathBuf,
        /// One JSON object instead of text.
        #[arg(long)]
        json: bool,
    },
    /// The decoded messages in replay order, one per line.
    Cat {
        /// A rosbag2 directory (metadata.yaml + .mcap files) or a bare .mcap file.
        bag: PathBuf,
        /// Only these topics (repeat the flag for several).
        #[arg(long = "topic", value_name = "TOPIC")]
        topics: Vec<String>,
        /// Stop after this many messages.
        #[arg(long, value_name = "N")]
        limit: Option<u64>,
        /// One JSON object per line: {"topic", "log_time_ns", "type", "msg"}.
        #[arg(long)]
        json: bool,
    },
}

pub fn run(cmd: BagCommand) -> anyhow::Result<()> {
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    match cmd {
        BagCommand::Info { bag, json } => {
            let info = BagInfo::of(&Bag::open(&bag)?);
            if json {
                writeln!(out, "{}", serde_json::to_string(&info)?)?;
            } else {
                write!(out, "{}", info.to_text())?;
            }
        }
        BagCommand::Cat {
            bag,
            topics,
            limit,
            json,
        } => {
            let bag = Bag::open(&bag)?;
            for topic in &topics {
                bag.require_topic(topic)?;
            }
            let selected = bag
                .messages()
                .filter(|m| topics.is_empty() || topics.iter().any(|t| t == m.topic))
                .take(limit.map_or(usize::MAX, |n| n.try_into().unwrap_or(usize::MAX)));
            for m in selected {
                let line = if json {
                    line_json(&m)?.to_string()
                } else {
                    text_line(&m)?
                };
                writeln!(out, "{line}")?;
            }
        }
    }
    out.flush()?;
    Ok(())
}

fn text_line(m: &MessageRef<'_>) -> Result<String, BagError> {
    let head = format!("{} {} {}", m.log_time_ns, m.topic, m.type_name);
    let body = match m.decode()? {
        None => format!(
            "({} bytes; airfar has no decoder for this type)",
            m.data.len()
        ),
        Some(Decoded::PointCloud2(c)) => {
            let p = c.xyz().map_err(|e| BagError::Message {
                at: m.at(),
                reason: e.to_string(),
            })?;
            format!(
                "frame {} stamp {} ns: {} × {} cloud, {} finite points, {} dropped",
                c.header.frame_id,
                c.header.stamp.as_ns(),
                c.width,
                c.height,
                p.points.len(),
                p.dropped
            )
        }
        Some(Decoded::Odometry(o)) => {
            let p = o.pose.pose.position;
            let q = o.pose.pose.orientation;
            format!(
                "frame {} → {} stamp {} ns: position ({}, {}, {}) orientation ({}, {}, {}, {})",
                o.header.frame_id,
                o.child_frame_id,
                o.header.stamp.as_ns(),
                p.x,
                p.y,
                p.z,
                q.x,
                q.y,
                q.z,
                q.w
            )
        }
        Some(Decoded::PointStamped(g)) => format!(
            "frame {} stamp {} ns: point ({}, {}, {})",
            g.header.frame_id,
            g.header.stamp.as_ns(),
            g.point.x,
            g.point.y,
            g.point.z
        ),
        Some(Decoded::PoseStamped(p)) => {
            let (t, q) = (p.pose.position, p.pose.orientation);
            format!(
                "frame {} stamp {} ns: position ({}, {}, {}) orientation ({}, {}, {}, {})",
                p.header.frame_id,
                p.header.stamp.as_ns(),
                t.x,
                t.y,
                t.z,
                q.x,
                q.y,
                q.z,
                q.w
            )
        }
        Some(Decoded::Path(p)) => format!(
            "frame {} stamp {} ns: {} poses",
            p.header.frame_id,
            p.header.stamp.as_ns(),
            p.poses.len()
        ),
        Some(Decoded::MarkerArray(a)) => format!("{} markers", a.markers.len()),
        Some(Decoded::TfMessage(tf)) => {
            let pairs: Vec<String> = tf
                .transforms
                .iter()
                .map(|t| format!("{} → {}", t.header.frame_id, t.child_frame_id))
                .collect();
            format!("{} transforms: {}", tf.transforms.len(), pairs.join(", "))
        }
    };
    Ok(format!("{head} {body}"))
}
