//! Clouds in a sensor frame are brought into `map` with the bag's TF: a flight whose scans are
//! in `velodyne` (static base_link → velodyne, moving map → odom → base_link) replays exactly
//! like the same scans registered in `map`; what cannot be transformed is skipped and counted,
//! and a bad TF message is refused in one line.

mod common;

use airfar::bag::msgs::{
    Decoded, Header, MessageType, Odometry, PointCloud2, PointStamped, Quaternion, TfMessage, Time,
    Transform, TransformStamped, Vector3,
};
use airfar::bag::{Bag, Writer};
use airfar::replay::{CloudFrame, FrameOptions, Frames};
use common::flight::scene;
use common::refuse::{assert_refused, storage_file};
use common::{fingerprint_chain, planner_topics};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion};
use std::path::Path;
use std::process::Command;

const T0: i64 = 1_000_000_000;
/// /tf and odometry every 50 ms.
const STEP: i64 = 50_000_000;
const FRAMES: i64 = 8;
const CLOUDS: &str = "/velodyne_points";

fn stamped(ns: i64, frame: &str) -> Header {
    Header {
        stamp: Time::from_ns(ns),
        frame_id: frame.into(),
    }
}

fn seconds(ns: i64) -> f64 {
    (ns - T0) as f64 / 1e9
}

fn isometry(xyz: [f64; 3], roll_pitch_yaw: [f64; 3]) -> Isometry3<f64> {
    let [r, p, y] = roll_pitch_yaw;
    Isometry3::from_parts(
        Translation3::new(xyz[0], xyz[1], xyz[2]),
        UnitQuaternion::from_euler_angles(r, p, y),
    )
}

// Each moving link has a linear translation and a constant-rate turn about a fixed axis, so
// interpolating between its samples gives the true pose at any stamp.
fn map_from_odom(ns: i64) -> Isometry3<f64> {
    let s = seconds(ns);
    isometry([0.2 * s, 0.1 * s, 0.0], [0.0, 0.0, 0.05 * s])
}

fn odom_from_base(ns: i64) -> Isometry3<f64> {
    let s = seconds(ns);
    isometry([10.0 * s, 0.5 * s, 1.5], [0.0, 0.0, 0.3 * s])
}

fn base_from_velodyne() -> Isometry3<f64> {
    isometry([0.3, 0.0, 0.2], [0.1, -0.05, std::f64::consts::FRAC_PI_2])
}

fn transform(parent: &str, child: &str, ns: i64, pose: &Isometry3<f64>) -> TransformStamped {
    let (t, q) = (pose.translation.vector, pose.rotation);
    TransformStamped {
        header: stamped(ns, parent),
        child_frame_id: child.into(),
        transform: Transform {
            translation: Vector3 {
                x: t.x,
                y: t.y,
                z: t.z,
            },
            rotation: Quaternion {
                x: q.i,
                y: q.j,
                z: q.k,
                w: q.w,
            },
        },
    }
}

/// A cloud beyond the flight's: its frame, stamp and log time.
#[derive(Clone, Copy)]
struct ExtraCloud {
    frame: &'static str,
    stamp_ns: i64,
    log_ns: i64,
}

/// The /tf payload of sample `j`, so a test can spoil one.
type TfPayload<'a> = &'a dyn Fn(i64, TfMessage) -> Vec<u8>;

fn plain(_: i64, m: TfMessage) -> Vec<u8> {
    Decoded::TfMessage(m).encode().unwrap()
}

/// The flight: odometry and /tf every 50 ms, a cloud every 100 ms stamped half-way between two
/// /tf samples and logged with the later one. Scans are in `velodyne` (`in_velodyne`) or the
/// same points already in `map`.
fn write_tf_flight(dir: &Path, in_velodyne: bool, extra: &[ExtraCloud], tf_payload: TfPayload) {
    let mut w = Writer::create(dir).unwrap();
    let [scan, odom, goal] = planner_topics(&mut w, CLOUDS);
    let tf = w.add_topic("/tf", MessageType::TfMessage).unwrap();
    let tf_static = w.add_topic("/tf_static", MessageType::TfMessage).unwrap();
    let statics = TfMessage {
        transforms: vec![transform(
            "base_link",
            "velodyne",
            T0,
            &base_from_velodyne(),
        )],
    };
    w.write(tf_static, T0 as u64, &Decoded::TfMessage(statics))
        .unwrap();
    let g = PointStamped {
        header: stamped(T0, "map"),
        point: Vector3 {
            x: 22.0,
            y: 4.0,
            z: 1.5,
        },
    };
    w.write(goal, T0 as u64, &Decoded::PointStamped(g)).unwrap();
    for j in 0..=2 * FRAMES + 1 {
        let t = T0 + j * STEP;
        let links = TfMessage {
            transforms: vec![
                transform("map", "odom", t, &map_from_odom(t)),
                transform("odom", "base_link", t, &odom_from_base(t)),
            ],
        };
        w.write_raw(tf, t as u64, &tf_payload(j, links)).unwrap();
        let world_from_base = map_from_odom(t) * odom_from_base(t);
        let mut o = Odometry {
            header: stamped(t, "map"),
            child_frame_id: "base_link".into(),
            ..Default::default()
        };
        let (p, q) = (world_from_base.translation.vector, world_from_base.rotation);
        o.pose.pose.position = Vector3 {
            x: p.x,
            y: p.y,
            z: p.z,
        };
        o.pose.pose.orientation = Quaternion {
            x: q.i,
            y: q.j,
            z: q.k,
            w: q.w,
        };
        w.write(odom, t as u64, &Decoded::Odometry(o)).unwrap();
    }
    let flight = (0..FRAMES).map(|k| ExtraCloud {
        frame: if in_velodyne { "velodyne" } else { "map" },
        stamp_ns: T0 + (2 * k + 1) * STEP + STEP / 2,
        log_ns: T0 + (2 * k + 2) * STEP,
    });
    // Off the 0.15 m raster grid the boxes sit on, so that float32 rounding in the sensor
    // frame cannot move a point across a cell border.
    let points_in_map: Vec<[f32; 4]> = scene()
        .iter()
        .map(|&[x, y, z, i]| [x + 0.037, y + 0.053, z + 0.041, i])
        .collect();
    for c in flight.chain(extra.iter().copied()) {
        let world_from_velodyne =
            map_from_odom(c.stamp_ns) * odom_from_base(c.stamp_ns) * base_from_velodyne();
        let points: Vec<[f32; 4]> = points_in_map
            .iter()
            .map(|&[x, y, z, i]| {
                let p = Point3::new(f64::from(x), f64::from(y), f64::from(z));
                let q = match c.frame {
                    "map" => p,
                    _ => world_from_velodyne.inverse_transform_point(&p),
                };
                [q.x as f32, q.y as f32, q.z as f32, i]
            })
            .collect();
        let cloud = PointCloud2::from_xyzi(stamped(c.stamp_ns, c.frame), &points);
        w.write(scan, c.log_ns as u64, &Decoded::PointCloud2(cloud))
            .unwrap();
    }
    w.finish().unwrap();
}

fn airfar_replay(bag: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_airfar"))
        .arg("replay")
        .arg(bag)
        .arg("-o")
        .arg(out)
        .args(["--cloud-topic", CLOUDS])
        .args(extra)
        .output()
        .unwrap()
}

fn replayed(bag: &Path, out: &Path, extra: &[&str]) -> (Vec<String>, String) {
    let output = airfar_replay(bag, out, extra);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{stderr}");
    (
        fingerprint_chain(out),
        String::from_utf8(output.stdout).unwrap(),
    )
}

fn options(cloud_frame: CloudFrame) -> FrameOptions {
    FrameOptions {
        cloud_topic: CLOUDS.into(),
        cloud_frame,
        ..FrameOptions::default()
    }
}

#[test]
fn clouds_in_velodyne_replay_like_the_same_clouds_in_map() {
    let tmp = tempfile::tempdir().unwrap();
    let (velodyne, map) = (tmp.path().join("velodyne"), tmp.path().join("map"));
    write_tf_flight(&velodyne, true, &[], &plain);
    write_tf_flight(&map, false, &[], &plain);

    // The same points, to the float32 rounding of the stored sensor-frame cloud.
    let (velodyne_bag, map_bag) = (Bag::open(&velodyne).unwrap(), Bag::open(&map).unwrap());
    let from_tf: Vec<_> = Frames::new(&velodyne_bag, options(CloudFrame::Tf))
        .unwrap()
        .map(Result::unwrap)
        .collect();
    let registered: Vec<_> = Frames::new(&map_bag, options(CloudFrame::Map))
        .unwrap()
        .map(Result::unwrap)
        .collect();
    assert_eq!(from_tf.len(), FRAMES as usize);
    assert_eq!(from_tf.len(), registered.len());
    for (a, b) in from_tf.iter().zip(&registered) {
        assert_eq!(
            (a.index, a.stamp_ns, a.robot),
            (b.index, b.stamp_ns, b.robot)
        );
        let worst = a
            .cloud
            .iter()
            .zip(&b.cloud)
            .map(|(p, q)| (p - q).norm())
            .fold(0.0, f64::max);
        assert!(worst < 1e-5, "frame {}: a point {worst} m off", a.index);
    }

    let (chain, stdout) = replayed(
        &velodyne,
        &tmp.path().join("a"),
        &["--cloud-frame", "tf", "--snapshot-every", "4"],
    );
    assert!(stdout.contains(" (0 skipped)"), "{stdout}");
    let (expected, _) = replayed(&map, &tmp.path().join("b"), &[]);
    assert_eq!(
        chain, expected,
        "the fingerprints of the clouds registered in map"
    );
    // A resumed replay uses only TF logged up to each cloud, so it continues the same chain.
    let checkpoint = tmp.path().join("a/checkpoints/3");
    let (resumed, _) = replayed(
        &velodyne,
        &tmp.path().join("c"),
        &[
            "--cloud-frame",
            "tf",
            "--resume-from",
            checkpoint.to_str().unwrap(),
        ],
    );
    assert_eq!(resumed, expected[4..].to_vec());

    // Without --cloud-frame tf every cloud is skipped, and the reason says what to use.
    let mut frames = Frames::new(&velodyne_bag, options(CloudFrame::Map)).unwrap();
    assert_eq!(frames.by_ref().count(), 0);
    let hint = "cloud in frame `velodyne`, not `map` (use --cloud-frame tf)".to_string();
    assert_eq!(frames.skipped, [(hint, FRAMES as u64)].into());
}

#[test]
fn a_cloud_without_a_transform_is_skipped_and_counted() {
    let tmp = tempfile::tempdir().unwrap();
    let bag = tmp.path().join("bag");
    let extra = [
        // A sensor no transform names.
        ExtraCloud {
            frame: "camera",
            stamp_ns: T0 + 5 * STEP,
            log_ns: T0 + 6 * STEP,
        },
        // The file has /tf after its stamp, but logged after the cloud: not to be used.
        ExtraCloud {
            frame: "velodyne",
            stamp_ns: T0 + 9 * STEP + STEP / 2,
            log_ns: T0 + 9 * STEP + STEP / 4,
        },
    ];
    write_tf_flight(&bag, true, &extra, &plain);
    let (chain, stdout) = replayed(&bag, &tmp.path().join("run"), &["--cloud-frame", "tf"]);
    assert_eq!(chain.len(), FRAMES as usize);
    let unknown = "cloud in frame `camera` has no TF to `map`: frame `camera` is in no \
                   transform logged so far";
    let future = "cloud in frame `velodyne` has no TF to `map`: `odom` → `base_link`: \
                  extrapolation into the future (the stamp is after the newest transform \
                  logged so far)";
    let run = common::run_record(&tmp.path().join("run"));
    assert_eq!(
        run["skipped"],
        serde_json::json!({ unknown: 1, future: 1 }),
        "{stdout}"
    );
    assert!(
        stdout.contains(&format!("(2 skipped; 1 {unknown}; 1 {future})")),
        "{stdout}"
    );
    // The skipped clouds take no frame index: the chain is the flight's.
    let plain_bag = tmp.path().join("plain");
    write_tf_flight(&plain_bag, true, &[], &plain);
    let (expected, _) = replayed(
        &plain_bag,
        &tmp.path().join("plain_run"),
        &["--cloud-frame", "tf"],
    );
    assert_eq!(chain, expected);
}

/// The bag's storage file and the phrase `replay --cloud-frame tf` refuses /tf sample `j` with.
fn refuses_tf_sample(tf_payload: TfPayload, j: i64, reason: &str) {
    let tmp = tempfile::tempdir().unwrap();
    let bag = tmp.path().join("bag");
    write_tf_flight(&bag, true, &[], tf_payload);
    let log_time = (T0 + j * STEP) as u64;
    let index = Bag::open(&bag)
        .unwrap()
        .messages()
        .find(|m| m.topic == "/tf" && m.log_time_ns == log_time)
        .unwrap()
        .index;
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_airfar"));
    cmd.arg("replay")
        .arg(&bag)
        .arg("-o")
        .arg(tmp.path().join("run"))
        .args(["--cloud-topic", CLOUDS, "--cloud-frame", "tf"]);
    let phrase = format!("topic /tf, message #{index} (log time {log_time} ns): {reason}");
    assert_refused(cmd, &storage_file(&bag), &phrase);
}

#[test]
fn a_truncated_tf_message_is_refused_in_one_line() {
    let truncated = |j, m| {
        let mut bytes = plain(j, m);
        if j == 5 {
            bytes.truncate(bytes.len() - 9);
        }
        bytes
    };
    refuses_tf_sample(&truncated, 5, "CDR: unexpected end of input");
}

#[test]
fn a_tf_message_with_a_zero_quaternion_is_refused_in_one_line() {
    let zero = |j, mut m: TfMessage| {
        if j == 5 {
            m.transforms[1].transform.rotation.w = 0.0;
            m.transforms[1].transform.rotation.z = 0.0;
        }
        plain(j, m)
    };
    refuses_tf_sample(
        &zero,
        5,
        "TFMessage transform #1 (`odom` → `base_link`): rotation (x 0, y 0, z 0, w 0) is not \
         a unit quaternion",
    );
}

#[test]
fn tf_topics_the_bag_lacks_are_named() {
    let tmp = tempfile::tempdir().unwrap();
    let bag = tmp.path().join("bag");
    write_tf_flight(&bag, true, &[], &plain);
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_airfar"));
    cmd.arg("replay")
        .arg(&bag)
        .arg("-o")
        .arg(tmp.path().join("run"))
        .args(["--cloud-topic", CLOUDS, "--cloud-frame", "tf"])
        .args(["--tf-topic", "/robot/tf", "--tf-topic", "/robot/tf_static"]);
    assert_refused(cmd, &bag, "topic /robot/tf: not in the bag (it has: ");
}
