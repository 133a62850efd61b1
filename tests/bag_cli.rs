//! `airfar bag info` and `airfar bag cat` as a user runs them, on a bundled rosbags fixture.

mod common;

use common::repo;
use std::process::Command;

fn airfar(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_airfar"))
        .args(args)
        .current_dir(repo())
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    )
}

const BAG: &str = "tests/fixtures/rosbags/v9_all_types";

#[test]
fn info_json_has_the_keys_scripts_rely_on() {
    let (code, out, err) = airfar(&["bag", "info", BAG, "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["messages"], 18);
    assert_eq!(v["start_ns"], 1_700_000_000_000_000_000u64);
    assert_eq!(v["end_ns"], 1_700_000_000_600_000_000u64);
    assert_eq!(v["duration_ns"], 600_000_000);
    let topics = v["topics"].as_array().unwrap();
    let scan = topics
        .iter()
        .find(|t| t["name"] == "/registered_scan")
        .unwrap();
    assert_eq!(scan["type"], "sensor_msgs/msg/PointCloud2");
    assert_eq!(scan["count"], 7);
}

#[test]
fn info_text_reads_like_ros2_bag_info() {
    let (code, out, _) = airfar(&["bag", "info", BAG]);
    assert_eq!(code, 0);
    assert!(
        out.contains("Files:             v9_all_types.mcap\n"),
        "{out}"
    );
    assert!(out.contains("Storage id:        mcap\n"));
    assert!(out.contains("Duration:          0.600000000s\n"));
    assert!(out.contains("Start:             Nov 14 2023 22:13:20.000 (1700000000.000)\n"));
    assert!(out.contains("Messages:          18\n"));
    assert!(out.contains(
        "Topic: /registered_scan  | Type: sensor_msgs/msg/PointCloud2    | Count: 7 | Serialization Format: cdr"
    ), "{out}");
}

#[test]
fn cat_filters_by_topic_and_limit_in_replay_order() {
    let (code, out, err) = airfar(&[
        "bag",
        "cat",
        BAG,
        "--topic",
        "/registered_scan",
        "--topic",
        "/goal_point",
        "--limit",
        "4",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let lines: Vec<serde_json::Value> = out
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let topics: Vec<&str> = lines.iter().map(|l| l["topic"].as_str().unwrap()).collect();
    assert_eq!(
        topics,
        [
            "/registered_scan",
            "/registered_scan",
            "/goal_point",
            "/registered_scan"
        ]
    );
    let dirty = &lines[1]["msg"];
    assert_eq!(dirty["points"].as_array().unwrap().len(), 6);
    assert_eq!(dirty["dropped"], 4);
    assert_eq!(dirty["header"]["frame_id"], "map");
    assert_eq!(lines[2]["msg"]["point"]["x"], 10.0);
}

#[test]
fn cat_text_summarizes_each_message_on_one_line() {
    let (code, out, _) = airfar(&["bag", "cat", BAG, "--limit", "3"]);
    assert_eq!(code, 0);
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 3);
    assert!(lines[1].contains("/tf tf2_msgs/msg/TFMessage 2 transforms: map → odom"));
    assert!(
        lines[2].contains("50 × 1 cloud, 50 finite points, 0 dropped"),
        "{}",
        lines[2]
    );
}
