//! A run's outputs.mcap opens in Foxglove: every message decodes with the Python
//! `mcap-ros2-support` decoder (from the ros2msg schemas we embed) to what we wrote: the same
//! topics, types, message counts, frame ids, path poses and marker points.

mod common;

use airfar::bag::msgs::Decoded;
use airfar::bag::Bag;
use common::python;
use common::runs::{replay_garage_mini, root};
use std::collections::BTreeMap;
use std::process::Command;

#[test]
fn every_output_message_decodes_in_mcap_ros2_support_as_written() {
    let Some(python) = python() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let run = tmp.path().join("run");
    replay_garage_mini(&run, &[]);
    let outputs = run.join("outputs.mcap");
    let out = Command::new(&python)
        .arg(root().join("tools/decode_outputs.py"))
        .arg(&outputs)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "decode_outputs.py: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let theirs: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();

    // The same counts, from our own reader.
    let bag = Bag::open(&outputs).unwrap();
    let mut ours: BTreeMap<String, [u64; 4]> = BTreeMap::new();
    for m in bag.messages() {
        let entry = ours.entry(m.topic.to_string()).or_default();
        entry[0] += 1;
        match m.decode().unwrap().unwrap() {
            Decoded::Path(p) => entry[1] += p.poses.len() as u64,
            Decoded::MarkerArray(a) => {
                entry[2] += a.markers.len() as u64;
                entry[3] += a.markers.iter().map(|k| k.points.len() as u64).sum::<u64>();
            }
            other => panic!("{}: unexpected {other:?}", m.topic),
        }
    }
    let topics: Vec<&String> = ours.keys().collect();
    assert_eq!(
        topics,
        [
            "/airfar/graph",
            "/airfar/path",
            "/airfar/path_initial",
            "/airfar/polygons"
        ]
    );
    for (topic, [messages, poses, markers, points]) in &ours {
        let t = &theirs[topic.as_str()];
        assert_eq!(t["encoding"], "ros2msg", "{topic}");
        assert_eq!(t["messages"], *messages, "{topic}: messages");
        assert_eq!(t["poses"], *poses, "{topic}: poses");
        assert_eq!(t["markers"], *markers, "{topic}: markers");
        assert_eq!(t["points"], *points, "{topic}: points");
        assert_eq!(t["frame_ids"], serde_json::json!(["map"]), "{topic}");
    }
    assert_eq!(theirs["/airfar/path"]["schema"], "nav_msgs/msg/Path");
    assert_eq!(
        theirs["/airfar/graph"]["schema"],
        "visualization_msgs/msg/MarkerArray"
    );
    assert_eq!(ours["/airfar/path"][0], 40, "one path a frame");
    assert!(ours["/airfar/graph"][3] > 100_000, "the graph is in it");
}
