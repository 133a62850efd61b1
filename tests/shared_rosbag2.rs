//! The bags `ros2 bag record` wrote for rosbag2's own test suite (metadata versions 4 to 8,
//! split files, old-style type names): every one opens, and its counts are what its
//! metadata.yaml says.

mod common;

use airfar::bag::msgs::json::line_json;
use airfar::bag::{Bag, BagInfo};
use common::shared_data;

const BAGS: [(&str, u32, u64); 6] = [
    ("talker", 4, 20),
    ("wbag", 4, 6074),
    ("convert_b", 5, 75),
    ("test_bag_for_seek", 6, 5),
    ("cdr_test", 7, 7),
    ("bag_with_topics_and_service_events", 8, 10),
];

#[test]
fn every_shared_bag_matches_its_metadata() {
    let Some(data) = shared_data() else { return };
    for (name, version, messages) in BAGS {
        let bag = Bag::open(data.join("rosbag2").join(name)).unwrap();
        let meta = bag.metadata.clone().unwrap();
        assert_eq!(meta.version, version, "{name}");
        assert_eq!(bag.message_count(), messages, "{name}");
        assert_eq!(meta.message_count, messages, "{name}");
        let counts_agree = bag.warnings.iter().all(|w| !w.contains("messages on"));
        assert!(counts_agree, "{name}: {:?}", bag.warnings);
        assert_eq!(bag.topics.len(), meta.topics.len(), "{name}: topics");
        for (t, listed) in bag.topics.iter().zip(&meta.topics) {
            assert_eq!(t.name, listed.name);
            assert_eq!(t.message_count, listed.message_count, "{name} {}", t.name);
        }
        // wbag's recorder wrote the last split's times into metadata.yaml; we report the
        // files' own span and say so.
        let info = BagInfo::of(&bag);
        if name == "wbag" {
            assert_eq!((info.start_ns, info.end_ns), (1000, 2998));
            assert_eq!(info.warnings.len(), 1, "{:?}", info.warnings);
            assert!(info.warnings[0].contains("the files span 1000 to 2998 ns"));
        } else {
            assert_eq!(info.duration_ns, meta.duration_ns, "{name}: duration");
            assert_eq!(info.start_ns as i64, meta.starting_time_ns, "{name}: start");
            assert!(info.warnings.is_empty(), "{name}: {:?}", info.warnings);
        }
    }
}

#[test]
fn split_bag_is_one_stream_in_time_order() {
    let Some(data) = shared_data() else { return };
    let bag = Bag::open(data.join("rosbag2/wbag")).unwrap();
    assert_eq!(bag.files.len(), 5);
    let times: Vec<u64> = bag.messages().map(|m| m.log_time_ns).collect();
    assert!(times.windows(2).all(|w| w[0] <= w[1]));
    let files: Vec<_> = bag
        .files
        .iter()
        .map(|f| f.path.file_name().unwrap())
        .collect();
    assert_eq!(
        files,
        [
            "wbag_0.mcap",
            "wbag_1.mcap",
            "wbag_2.mcap",
            "wbag_3.mcap",
            "wbag_4.mcap"
        ]
    );
}

#[test]
fn types_we_do_not_decode_are_listed_not_refused() {
    let Some(data) = shared_data() else { return };
    let bag = Bag::open(data.join("rosbag2/test_bag_for_seek")).unwrap();
    assert_eq!(bag.topics[0].type_name, "test_msgs/BasicTypes");
    let first = bag.messages().next().unwrap();
    assert_eq!(first.type_name, "test_msgs/msg/BasicTypes");
    let line = line_json(&first).unwrap();
    assert!(line["msg"].is_null());
    assert!(line["undecoded_bytes"].as_u64().unwrap() > 0);
}
