//! `airfar plan` as a user runs it: a bag in, the initial and refined paths and the voxel A*
//! ground truth out.

mod common;

use airfar::bag::msgs::{Decoded, MessageType, Odometry, PointCloud2, Vector3};
use airfar::bag::Writer;
use common::clouds::box_surface;
use common::header;
use std::path::Path;
use std::process::Command;

/// Five scans of a low box across the way, the robot hovering in front of it.
fn write_low_box_bag(dir: &Path) {
    let mut w = Writer::create(dir).unwrap();
    let scan = w
        .add_topic("/registered_scan", MessageType::PointCloud2)
        .unwrap();
    let odom = w
        .add_topic("/state_estimation", MessageType::Odometry)
        .unwrap();
    let cloud: Vec<[f32; 4]> = box_surface([-8.0, 4.0, 0.0], [8.0, 6.0, 1.0], 0.1)
        .iter()
        .map(|p| [p.x as f32, p.y as f32, p.z as f32, 1.0])
        .collect();
    for k in 0..5i64 {
        let t = 1_000_000_000 + k * 100_000_000;
        let mut o = Odometry {
            header: header(t),
            child_frame_id: "sensor".into(),
            ..Default::default()
        };
        o.pose.pose.position = Vector3 {
            x: 0.0,
            y: 0.0,
            z: 1.5,
        };
        w.write(odom, t as u64, &Decoded::Odometry(o.clone()))
            .unwrap();
        o.header = header(t + 50_000_000);
        w.write(odom, (t + 50_000_000) as u64, &Decoded::Odometry(o))
            .unwrap();
        let scan_msg = PointCloud2::from_xyzi(header(t + 10_000_000), &cloud);
        w.write(
            scan,
            (t + 10_000_000) as u64,
            &Decoded::PointCloud2(scan_msg),
        )
        .unwrap();
    }
    w.finish().unwrap();
}

fn plan(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_airfar"))
        .arg("plan")
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    )
}

#[test]
fn plan_flies_over_the_low_box_and_reports_the_ground_truth() {
    let tmp = tempfile::tempdir().unwrap();
    let bag = tmp.path().join("low_box");
    write_low_box_bag(&bag);
    let (code, out, err) = plan(&[bag.to_str().unwrap(), "--goal", "0,10,1.5", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["outcome"], "found");
    assert_eq!(v["frame"], 4);
    assert_eq!(v["start"], serde_json::json!([0.0, 0.0, 1.5]));
    let (initial, refined, gt) = (
        v["len_initial_m"].as_f64().unwrap(),
        v["len_m"].as_f64().unwrap(),
        v["gt_len_m"].as_f64().unwrap(),
    );
    assert!(
        refined < 0.8 * initial,
        "refined {refined} vs initial {initial}"
    );
    // The ground truth flies over too; the refined path is within a few percent of it.
    assert!(
        gt <= refined + 1e-6 && refined <= 1.1 * gt,
        "refined {refined} vs ground truth {gt}"
    );
    assert_eq!(v["inflation_m"], 0.4);
    for key in [
        "path_initial",
        "path",
        "search_initial_ms",
        "search_refined_ms",
    ] {
        assert!(!v[key].is_null(), "{key}");
    }
    let (code, text, _) = plan(&[bag.to_str().unwrap(), "--goal", "0,10,1.5", "--frame", "2"]);
    assert_eq!(code, 0);
    assert!(text.starts_with("after frame 2:"), "{text}");
    assert!(
        text.contains("refined path:") && text.contains("ground truth (voxel Lazy Theta*):"),
        "{text}"
    );
}

#[test]
fn plan_refuses_bad_goals_and_frames_with_status_2() {
    let tmp = tempfile::tempdir().unwrap();
    let bag = tmp.path().join("low_box");
    write_low_box_bag(&bag);
    let b = bag.to_str().unwrap();
    let (code, _, err) = plan(&[b, "--goal", "0,10"]);
    assert_eq!(code, 2);
    assert!(err.contains("is not a point (expected x,y,z"), "{err}");
    let (code, _, err) = plan(&[b, "--goal", "0,10,1.5", "--frame", "99"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("--frame 99: the bag has frames 0 to 4"),
        "{err}"
    );
    let (code, _, err) = plan(&[b, "--goal", "0,10,1.5", "--cloud-topic", "/nope"]);
    assert_eq!(code, 2);
    assert!(err.contains("topic /nope: not in the bag"), "{err}");
    let (code, out, _) = plan(&[b, "--goal", "0,5,0.5", "--json"]);
    assert_eq!(code, 0);
    assert!(out.contains("\"outcome\":\"goal_in_obstacle\""), "{out}");
    // Under the floor: nothing there is mapped, and a straight line would go through it.
    let (code, out, _) = plan(&[b, "--goal", "0,10,-3"]);
    assert_eq!(code, 0);
    assert!(out.contains("no path: goal_below_ground"), "{out}");
}
