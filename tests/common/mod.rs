//! Helpers shared by the integration tests: sample messages, bag writing, canonical lines,
//! and finding the Python interpreter and the shared data that some tests need.
#![allow(dead_code)]

pub mod clouds;
pub mod flight;
pub mod refuse;
pub mod runs;

use airfar::bag::msgs::json::line_json;
use airfar::bag::msgs::{
    Decoded, Header, MessageType, Odometry, PointCloud2, PointStamped, PoseStamped, Quaternion,
    TfMessage, Time, Transform, TransformStamped, Vector3,
};
use airfar::bag::{Bag, TopicId, Writer};
use std::path::{Path, PathBuf};

pub fn header(ns: i64) -> Header {
    Header {
        stamp: Time::from_ns(ns),
        frame_id: "map".into(),
    }
}

/// The planner's input topics as the CMU stack names them: clouds (on `cloud_topic`),
/// `/state_estimation` and `/goal_point`.
pub fn planner_topics(w: &mut Writer, cloud_topic: &str) -> [TopicId; 3] {
    [
        (cloud_topic, MessageType::PointCloud2),
        ("/state_estimation", MessageType::Odometry),
        ("/goal_point", MessageType::PointStamped),
    ]
    .map(|(name, ty)| w.add_topic(name, ty).unwrap())
}

/// A bag of every type we write, with NaN points, ties on log time and an out-of-order write.
pub fn write_sample_bag(dir: &Path) {
    let mut w = Writer::create(dir).unwrap();
    let [scan, odom, goal] = planner_topics(&mut w, "/registered_scan");
    let pose = w.add_topic("/pose", MessageType::PoseStamped).unwrap();
    let tf = w.add_topic("/tf", MessageType::TfMessage).unwrap();
    let base = 1_700_000_000_000_000_000i64;
    for k in 0..5i64 {
        let t = base + k * 100_000_000;
        let points: Vec<[f32; 4]> = (0..40)
            .map(|i| {
                let i = i as f32;
                let x = if i == 7.0 && k == 2 {
                    f32::NAN
                } else {
                    i * 0.25
                };
                [x, k as f32 - i * 0.5, 1.0 + i * 0.01, i]
            })
            .collect();
        let cloud = PointCloud2::from_xyzi(header(t), &points);
        w.write(scan, t as u64, &Decoded::PointCloud2(cloud))
            .unwrap();
        let mut o = Odometry {
            header: header(t),
            child_frame_id: "sensor".into(),
            ..Default::default()
        };
        o.pose.pose.position = Vector3 {
            x: k as f64 * 1.5,
            y: -0.25 * k as f64,
            z: 0.75,
        };
        o.twist.twist.linear.x = 1.5;
        // Same log time as the cloud: ties are ordered by channel id.
        w.write(odom, t as u64, &Decoded::Odometry(o)).unwrap();
    }
    // Written after later messages: the reader must still deliver it in time order.
    let early = base + 50_000_000;
    let g = PointStamped {
        header: header(early),
        point: Vector3 {
            x: 30.0,
            y: -4.0,
            z: 2.5,
        },
    };
    w.write(goal, early as u64, &Decoded::PointStamped(g))
        .unwrap();
    let p = PoseStamped {
        header: header(base),
        pose: Default::default(),
    };
    w.write(pose, base as u64 + 1, &Decoded::PoseStamped(p))
        .unwrap();
    let transform = TransformStamped {
        header: header(base),
        child_frame_id: "sensor".into(),
        transform: Transform {
            translation: Vector3 {
                x: 1.0,
                y: 2.0,
                z: 3.0,
            },
            rotation: Quaternion {
                x: 0.0,
                y: 0.0,
                z: 0.6,
                w: 0.8,
            },
        },
    };
    let msg = TfMessage {
        transforms: vec![transform.clone(), transform],
    };
    w.write(tf, base as u64 + 2, &Decoded::TfMessage(msg))
        .unwrap();
    w.finish().unwrap();
}

/// The canonical JSON lines of a bag as airfar decodes it, re-parsed so numbers compare alike.
pub fn airfar_lines(bag: &Path) -> Vec<serde_json::Value> {
    let bag = Bag::open(bag).unwrap();
    bag.messages()
        .map(|m| line_json(&m).unwrap())
        .filter(|v| !v["msg"].is_null())
        .map(|v| serde_json::from_str(&v.to_string()).unwrap())
        .collect()
}

/// A run directory's run.json, parsed.
pub fn run_record(run: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(run.join("run.json")).unwrap()).unwrap()
}

/// A run directory's fingerprint chain from its run.json, as `index fingerprint` lines.
pub fn fingerprint_chain(run: &Path) -> Vec<String> {
    run_record(run)["frames"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| format!("{} {}", f["index"], f["fingerprint"].as_str().unwrap()))
        .collect()
}

pub fn parse_lines(text: &str) -> Vec<serde_json::Value> {
    text.lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// `path` if it exists. In CI its absence fails the test; elsewhere the test says it did not
/// run and returns early.
fn required(path: PathBuf, what: &str) -> Option<PathBuf> {
    if path.exists() {
        return Some(path);
    }
    let in_ci = std::env::var("CI").is_ok_and(|v| v == "true");
    assert!(
        !in_ci,
        "CI=true but {what} is missing at {}",
        path.display()
    );
    eprintln!("did not run: no {what} at {}", path.display());
    None
}

/// The Python that has rosbags: `AIRFAR_PYTHON`, else the repo's `.venv` (.ci/run makes it).
pub fn python() -> Option<PathBuf> {
    let candidate = std::env::var_os("AIRFAR_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| repo().join(".venv/bin/python"));
    required(candidate, "a Python with rosbags (set AIRFAR_PYTHON)")
}

/// `../shared/data`, or `AIRFAR_SHARED_DATA`.
pub fn shared_data() -> Option<PathBuf> {
    let dir = std::env::var_os("AIRFAR_SHARED_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| repo().join("../shared/data"));
    required(dir, "shared data")
}
