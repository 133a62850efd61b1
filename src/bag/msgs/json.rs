//! The canonical JSON form of a decoded message, as `airfar bag cat --json` prints it and as
//! `tools/rosbags_dump.py` prints what rosbags decodes, so the two can be compared value by value.

use super::{Decoded, Header, Pose, Quaternion, Vector3};
use crate::bag::error::{BagError, DecodeError};
use crate::bag::reader::MessageRef;
use serde_json::{json, Value};

/// One `bag cat --json` line: `{"topic", "log_time_ns", "type", "msg"}`. A message of a type
/// airfar cannot decode has `"msg": null` and its size as `"undecoded_bytes"`.
pub fn line_json(m: &MessageRef<'_>) -> Result<Value, BagError> {
    let msg = match m.decode()? {
        Some(decoded) => message_json(&decoded).map_err(|e| BagError::Message {
            at: m.at(),
            reason: e.to_string(),
        })?,
        None => Value::Null,
    };
    let mut line = json!({
        "topic": m.topic,
        "log_time_ns": m.log_time_ns,
        "type": m.type_name,
        "msg": msg,
    });
    if line["msg"].is_null() {
        line["undecoded_bytes"] = json!(m.data.len());
    }
    Ok(line)
}

/// The `msg` object of one decoded message.
pub fn message_json(msg: &Decoded<'_>) -> Result<Value, DecodeError> {
    Ok(match msg {
        Decoded::PointCloud2(c) => {
            let points = c.xyz()?;
            json!({
                "header": header(&c.header),
                "height": c.height,
                "width": c.width,
                "fields": c.fields.iter().map(|f| json!({
                    "name": f.name, "offset": f.offset, "datatype": f.datatype, "count": f.count,
                })).collect::<Vec<_>>(),
                "is_bigendian": c.is_bigendian,
                "point_step": c.point_step,
                "row_step": c.row_step,
                "is_dense": c.is_dense,
                "points": points.points,
                "dropped": points.dropped,
            })
        }
        Decoded::Odometry(o) => json!({
            "header": header(&o.header),
            "child_frame_id": o.child_frame_id,
            "pose": pose(&o.pose.pose),
            "twist": {
                "linear": vector(&o.twist.twist.linear),
                "angular": vector(&o.twist.twist.angular),
            },
        }),
        Decoded::PointStamped(p) => json!({
            "header": header(&p.header),
            "point": vector(&p.point),
        }),
        Decoded::PoseStamped(p) => json!({
            "header": header(&p.header),
            "pose": pose(&p.pose),
        }),
        Decoded::TfMessage(tf) => json!({
            "transforms": tf.transforms.iter().map(|t| json!({
                "header": header(&t.header),
                "child_frame_id": t.child_frame_id,
                "translation": vector(&t.transform.translation),
                "rotation": quaternion(&t.transform.rotation),
            })).collect::<Vec<_>>(),
        }),
        Decoded::Path(p) => json!({
            "header": header(&p.header),
            "poses": p.poses.iter().map(|s| pose(&s.pose)).collect::<Vec<_>>(),
        }),
        Decoded::MarkerArray(a) => json!({
            "markers": a.markers.iter().map(|m| json!({
                "header": header(&m.header),
                "ns": m.ns,
                "id": m.id,
                "type": m.kind,
                "action": m.action,
                "points": m.points.iter().map(vector).collect::<Vec<_>>(),
            })).collect::<Vec<_>>(),
        }),
    })
}

fn header(h: &Header) -> Value {
    json!({ "stamp_ns": h.stamp.as_ns(), "frame_id": h.frame_id })
}

fn vector(v: &Vector3) -> Value {
    json!({ "x": v.x, "y": v.y, "z": v.z })
}

fn quaternion(q: &Quaternion) -> Value {
    json!({ "x": q.x, "y": q.y, "z": q.z, "w": q.w })
}

fn pose(p: &Pose) -> Value {
    json!({ "position": vector(&p.position), "orientation": quaternion(&p.orientation) })
}
