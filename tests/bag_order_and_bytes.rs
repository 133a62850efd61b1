//! The reader's total order and the writer's byte-for-byte determinism.

mod common;

use airfar::bag::msgs::MessageType;
use airfar::bag::Bag;
use common::write_sample_bag;

fn file_bytes(dir: &std::path::Path) -> Vec<(String, Vec<u8>)> {
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    files
        .into_iter()
        .map(|p| {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            (name, std::fs::read(&p).unwrap())
        })
        .collect()
}

#[test]
fn same_messages_give_identical_bytes() {
    let tmp = tempfile::tempdir().unwrap();
    write_sample_bag(&tmp.path().join("a"));
    write_sample_bag(&tmp.path().join("b"));
    let a = file_bytes(&tmp.path().join("a"));
    let b = file_bytes(&tmp.path().join("b"));
    let names: Vec<&str> = a.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["a_0.mcap", "metadata.yaml"]);
    assert_eq!(a[0].1, b[0].1, "the .mcap files differ");
    // metadata.yaml names the file after the directory, so compare it with the name swapped.
    let yaml_b = String::from_utf8(b[1].1.clone())
        .unwrap()
        .replace("b_0.mcap", "a_0.mcap");
    assert_eq!(String::from_utf8(a[1].1.clone()).unwrap(), yaml_b);
    // No temporary directory is left behind.
    let left: Vec<_> = std::fs::read_dir(tmp.path()).unwrap().collect();
    assert_eq!(left.len(), 2);
}

#[test]
fn messages_come_out_in_log_time_then_channel_order() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("bag");
    write_sample_bag(&dir);
    let bag = Bag::open(&dir).unwrap();
    let keys: Vec<(u64, u16)> = bag
        .messages()
        .map(|m| (m.log_time_ns, m.channel_id))
        .collect();
    let mut sorted = keys.clone();
    sorted.sort();
    assert_eq!(keys, sorted);
    let topics: Vec<&str> = bag.messages().take(5).map(|m| m.topic).collect();
    assert_eq!(
        topics,
        [
            "/registered_scan",
            "/state_estimation",
            "/pose",
            "/tf",
            "/goal_point"
        ]
    );
    // Reading twice gives the same order.
    let again: Vec<(u64, u16)> = Bag::open(&dir)
        .unwrap()
        .messages()
        .map(|m| (m.log_time_ns, m.channel_id))
        .collect();
    assert_eq!(keys, again);
}

#[test]
fn summary_has_chunk_indexes_statistics_and_qos() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("bag");
    write_sample_bag(&dir);
    let bytes = std::fs::read(dir.join("bag_0.mcap")).unwrap();
    let summary = mcap::Summary::read(&bytes)
        .unwrap()
        .expect("a summary section");
    assert!(!summary.chunk_indexes.is_empty());
    assert!(summary
        .chunk_indexes
        .iter()
        .all(|c| c.compression == "zstd"));
    let stats = summary.stats.expect("statistics");
    assert_eq!(stats.message_count, 13);
    assert_eq!(stats.channel_count, 5);
    for channel in summary.channels.values() {
        assert!(channel.metadata["offered_qos_profiles"].contains("reliability: reliable"));
        let schema = channel.schema.as_ref().expect("a schema");
        assert_eq!(schema.encoding, "ros2msg");
        let ty = MessageType::from_ros_name(&schema.name).expect("one of our types");
        assert_eq!(
            String::from_utf8(schema.data.to_vec()).unwrap(),
            ty.schema_text()
        );
    }
    let bag = Bag::open(&dir).unwrap();
    let meta = bag.metadata.as_ref().unwrap();
    assert_eq!(meta.version, 9);
    assert_eq!(meta.message_count, 13);
    assert!(bag.warnings.is_empty(), "{:?}", bag.warnings);
}

#[test]
fn a_bare_mcap_file_reads_from_its_own_channels() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("bag");
    write_sample_bag(&dir);
    let bare = Bag::open(dir.join("bag_0.mcap")).unwrap();
    assert!(bare.metadata.is_none());
    assert_eq!(bare.message_count(), 13);
    let scan = bare.topic("/registered_scan").unwrap();
    assert_eq!(scan.type_name, "sensor_msgs/msg/PointCloud2");
    assert_eq!(scan.message_count, 5);
}

#[test]
fn reading_a_topic_as_the_wrong_type_names_both() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("bag");
    write_sample_bag(&dir);
    let bag = Bag::open(&dir).unwrap();
    let odom = bag
        .messages()
        .find(|m| m.topic == "/state_estimation")
        .unwrap();
    let err = odom
        .decode_as(MessageType::PointCloud2)
        .unwrap_err()
        .to_string();
    assert!(err.contains("schema says nav_msgs/msg/Odometry"), "{err}");
    assert!(err.contains("read as sensor_msgs/msg/PointCloud2"), "{err}");
    assert!(err.contains("topic /state_estimation, message #1"), "{err}");
}
