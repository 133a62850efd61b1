//! A small synthetic flight written as a bag: the drone flies along x past boxes, scans
//! registered in `map`, odometry at twice the scan rate, one goal at the start.

use super::clouds::box_surface;
use super::{header, planner_topics};
use airfar::bag::msgs::{Decoded, Odometry, PointCloud2, PointStamped, Vector3};
use airfar::bag::Writer;
use std::path::Path;

pub const FRAMES: i64 = 10;

/// How the messages that share a log time are written to the file.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum TieOrder {
    CloudFirst,
    OdometryFirst,
}

pub fn scene() -> Vec<[f32; 4]> {
    let mut pts = box_surface([4.0, 3.0, 0.0], [8.0, 6.0, 2.5], 0.2);
    pts.extend(box_surface([10.0, -6.0, 0.0], [13.0, -2.0, 4.0], 0.2));
    pts.extend(box_surface([16.0, 1.0, 0.0], [17.0, 2.0, 6.0], 0.2));
    pts.extend(box_surface([-4.0, -5.0, 0.0], [-2.0, 5.0, 1.2], 0.2));
    pts.iter()
        .map(|p| [p.x as f32, p.y as f32, p.z as f32, 1.0])
        .collect()
}

pub fn write_flight(dir: &Path, order: TieOrder) {
    let mut w = Writer::create(dir).unwrap();
    let [scan, odom, goal] = planner_topics(&mut w, "/registered_scan");
    let cloud = scene();
    let t0 = 1_000_000_000i64;
    let g = PointStamped {
        header: header(t0),
        point: Vector3 {
            x: 22.0,
            y: 4.0,
            z: 1.5,
        },
    };
    w.write(goal, t0 as u64, &Decoded::PointStamped(g)).unwrap();
    let pose_at = |t: i64| {
        let mut o = Odometry {
            header: header(t),
            child_frame_id: "sensor".into(),
            ..Default::default()
        };
        let s = (t - t0) as f64 / 1e9;
        o.pose.pose.position = Vector3 {
            x: s * 10.0,
            y: 0.0,
            z: 1.5,
        };
        o.twist.twist.linear.x = 10.0;
        Decoded::Odometry(o)
    };
    for k in 0..=FRAMES * 2 {
        let t = t0 + k * 50_000_000;
        let odom_msg = pose_at(t);
        // Scans on every other odometry stamp: equal log times to order.
        let scan_msg =
            (k % 2 == 1).then(|| Decoded::PointCloud2(PointCloud2::from_xyzi(header(t), &cloud)));
        match (order, scan_msg) {
            (TieOrder::CloudFirst, Some(s)) => {
                w.write(scan, t as u64, &s).unwrap();
                w.write(odom, t as u64, &odom_msg).unwrap();
            }
            (TieOrder::OdometryFirst, Some(s)) => {
                w.write(odom, t as u64, &odom_msg).unwrap();
                w.write(scan, t as u64, &s).unwrap();
            }
            (_, None) => w.write(odom, t as u64, &odom_msg).unwrap(),
        }
    }
    w.finish().unwrap();
}
