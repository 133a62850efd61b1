//! Bad message payloads given to `airfar bag cat`: exit status 2 and one line naming the file,
//! topic, message index and log time, and what was wrong; never a panic.

mod common;

use airfar::bag::msgs::{Decoded, MessageType, PointCloud2};
use common::refuse::*;
use std::path::Path;
// ---------------------------------------------------------------------------------------------
// Message payloads: a good message #0 at 100 ns, then the bad one, #1 at 200 ns

/// `bag cat` refuses message #1 (log time 200 ns), on `topic`, of `bag` for `reason`.
fn cat_refuses_second_message(bag: &Path, topic: &str, reason: &str) {
    let phrase = format!("topic {topic}, message #1 (log time 200 ns): {reason}");
    cat_refuses(bag, &storage_file(bag), &phrase);
}

/// A bag whose second /registered_scan cloud is `bad`; `bag cat` must refuse it for `reason`.
fn cloud_refused(bad: PointCloud2<'_>, reason: &str) {
    let tmp = tempfile::tempdir().unwrap();
    let payloads = [
        Decoded::PointCloud2(cloud()).encode().unwrap(),
        Decoded::PointCloud2(bad).encode().unwrap(),
    ];
    let bag = write_bag(tmp.path(), "bag", SCAN, MessageType::PointCloud2, &payloads);
    cat_refuses_second_message(&bag, SCAN, &format!("PointCloud2: {reason}"));
}

#[test]
fn cloud_data_shorter_than_width_height_point_step() {
    let mut bad = cloud();
    bad.data.to_mut().truncate(40);
    cloud_refused(
        bad,
        "width 3 × height 1 × point_step 16 needs 48 bytes, data holds 40",
    );
}

#[test]
fn cloud_field_running_past_point_step() {
    let mut bad = cloud();
    bad.fields[3].offset = 14;
    cloud_refused(bad, "field `intensity` ends at byte 18, past point_step 16");
}

#[test]
fn cloud_point_step_zero() {
    let mut bad = cloud();
    bad.point_step = 0;
    cloud_refused(bad, "point_step is 0");
}

#[test]
fn cloud_unknown_point_field_datatype() {
    let mut bad = cloud();
    bad.fields[0].datatype = 9;
    cloud_refused(bad, "field `x` has unknown datatype 9 (expected 1..=8)");
}

#[test]
fn cloud_width_times_height_overflowing() {
    let mut bad = cloud();
    bad.width = u32::MAX;
    bad.height = u32::MAX;
    bad.row_step = u32::MAX;
    cloud_refused(
        bad,
        "width 4294967295 × height 4294967295 × point_step 16 needs \
         295147905041913872400 bytes, data holds 48",
    );
}

#[test]
fn cdr_string_length_running_past_the_buffer() {
    let tmp = tempfile::tempdir().unwrap();
    let mut lying = goal().encode().unwrap();
    // Encapsulation (4 bytes), stamp (8 bytes), then frame_id's u32 length.
    assert_eq!(u32_at(&lying, 12), 4, "frame_id \"map\" with its NUL");
    lying[12..16].copy_from_slice(&0xFFFF_FFF0u32.to_le_bytes());
    let payloads = [goal().encode().unwrap(), lying];
    let bag = write_bag(
        tmp.path(),
        "bag",
        GOALS,
        MessageType::PointStamped,
        &payloads,
    );
    cat_refuses_second_message(&bag, GOALS, "CDR: unexpected end of input");
}

#[test]
fn point_cloud_channel_in_json_encoding() {
    let tmp = tempfile::tempdir().unwrap();
    let payloads = [Decoded::PointCloud2(cloud()).encode().unwrap()];
    let bytes = mcap_bytes(
        mcap::WriteOptions::new().compression(Some(mcap::Compression::Zstd)),
        SCAN,
        MessageType::PointCloud2,
        "json",
        &payloads,
    );
    let file = write_file(tmp.path(), "json.mcap", &bytes);
    cat_refuses(
        &file,
        &file,
        "topic /registered_scan, message #0 (log time 100 ns): \
         message encoding `json` is not supported (expected cdr)",
    );
}

#[test]
fn cat_topic_not_in_the_bag() {
    let tmp = tempfile::tempdir().unwrap();
    let bag = goal_bag(tmp.path());
    assert_refused(
        airfar("cat", &bag, &["--topic", "/nope"]),
        &bag,
        "topic /nope: not in the bag (it has: /goal_point)",
    );
}
