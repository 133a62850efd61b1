//! Bad bag files and paths given to `airfar bag info` and `cat`: exit status 2 and exactly one
//! `airfar: ` line naming the offending file and what was expected; never a panic.

mod common;

use airfar::bag::msgs::MessageType;
use common::refuse::*;
use std::process::Command;
// ---------------------------------------------------------------------------------------------
// Paths and metadata.yaml

#[test]
fn missing_path() {
    let tmp = tempfile::tempdir().unwrap();
    let missing = tmp.path().join("no_such_bag");
    info_refuses(&missing, &missing, "no such file or directory");
}

#[test]
fn directory_without_metadata_yaml() {
    let tmp = tempfile::tempdir().unwrap();
    let bag = goal_bag(tmp.path());
    std::fs::remove_file(bag.join("metadata.yaml")).unwrap();
    info_refuses(&bag, &bag, "no metadata.yaml");
}

#[test]
fn metadata_yaml_that_is_not_yaml_or_not_rosbag2() {
    let tmp = tempfile::tempdir().unwrap();
    let bag = goal_bag(tmp.path());
    let metadata = bag.join("metadata.yaml");
    // Two YAML syntax errors, then YAML that is not rosbag2's, then nothing at all.
    for text in [
        "rosbag2_bagfile_information: \"unterminated\n",
        "\tversion: 9\n",
        "hello: world\n",
        "- [1, 2]\n",
        "",
    ] {
        std::fs::write(&metadata, text).unwrap();
        info_refuses(&bag, &metadata, "not a rosbag2 metadata file");
    }
}

#[test]
fn metadata_yaml_naming_a_missing_file() {
    let tmp = tempfile::tempdir().unwrap();
    let bag = goal_bag(tmp.path());
    let metadata = set_relative_file_path(&bag, "gone_0.mcap");
    info_refuses(&bag, &metadata, "names `gone_0.mcap`, which is not in");
}

#[test]
fn relative_file_paths_escaping_the_bag_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let bag = goal_bag(tmp.path());
    // The targets exist and are good MCAP, so only the escape itself can be refused.
    let outside = tmp.path().join("x.mcap");
    std::fs::copy(storage_file(&bag), &outside).unwrap();
    for entry in ["../x.mcap", outside.to_str().unwrap()] {
        let metadata = set_relative_file_path(&bag, entry);
        let line = info_refuses(&bag, &metadata, "leaves the bag directory (refused)");
        assert!(line.contains(&format!("`{entry}`")), "{line}");
    }
}

// ---------------------------------------------------------------------------------------------
// MCAP framing

#[test]
fn empty_mcap() {
    let tmp = tempfile::tempdir().unwrap();
    let bare = write_file(tmp.path(), "empty.mcap", &[]);
    info_refuses(&bare, &bare, "empty file (expected an MCAP file)");
    let bag = goal_bag(tmp.path());
    let file = corrupt_storage(&bag, |bytes| bytes.clear());
    info_refuses(&bag, &file, "empty file (expected an MCAP file)");
}

#[test]
fn truncated_mcap() {
    let tmp = tempfile::tempdir().unwrap();
    let bag = goal_bag(tmp.path());
    let file = corrupt_storage(&bag, |bytes| bytes.truncate(bytes.len() / 2));
    info_refuses(&bag, &file, "the file ends in the middle of a record");
}

#[test]
fn bad_magic() {
    let tmp = tempfile::tempdir().unwrap();
    let bag = goal_bag(tmp.path());
    let file = corrupt_storage(&bag, |bytes| bytes[1..5].copy_from_slice(b"MCAQ"));
    info_refuses(&bag, &file, "bad magic (expected an MCAP file");
    let text = write_file(tmp.path(), "notes.mcap", b"just some text, not MCAP\n");
    info_refuses(&text, &text, "bad magic");
}

#[test]
fn chunk_crc_mismatch() {
    let tmp = tempfile::tempdir().unwrap();
    let mut bytes = mcap_bytes(
        mcap::WriteOptions::new().compression(None),
        GOALS,
        MessageType::PointStamped,
        "cdr",
        &[goal().encode().unwrap()],
    );
    let chunk = first_chunk(&bytes);
    assert!(
        chunk.compression.is_empty(),
        "expected an uncompressed chunk"
    );
    // The last byte of the chunk's records is the last byte of the goal's payload.
    bytes[chunk.records.end - 1] ^= 0xFF;
    let file = write_file(tmp.path(), "crc.mcap", &bytes);
    info_refuses(&file, &file, "chunk CRC mismatch");
}

#[test]
fn record_length_that_lies() {
    let tmp = tempfile::tempdir().unwrap();
    let bag = goal_bag(tmp.path());
    let file = corrupt_storage(&bag, |bytes| {
        let header = first_record(bytes, OP_HEADER);
        put_u64(bytes, header.len_at, 1 << 40);
    });
    info_refuses(
        &bag,
        &file,
        "record (opcode 0x01) claims 1099511627776 bytes, over the",
    );

    let bag = write_bag(
        tmp.path(),
        "chunk",
        GOALS,
        MessageType::PointStamped,
        &[goal().encode().unwrap()],
    );
    let file = corrupt_storage(&bag, |bytes| {
        let chunk = first_chunk(bytes);
        put_u64(bytes, chunk.record.len_at, 1 << 40);
    });
    info_refuses(&bag, &file, "chunk claims 1099511627776 bytes, over the");
}

/// A length under the record limit but far past the end of a tiny file must not be allocated:
/// under a 256 MiB address-space limit, a 500 MiB claim still gives the one-line error.
#[cfg(target_os = "linux")]
#[test]
fn record_length_that_lies_under_the_limit_is_not_allocated() {
    let tmp = tempfile::tempdir().unwrap();
    let bag = goal_bag(tmp.path());
    let file = corrupt_storage(&bag, |bytes| {
        let header = first_record(bytes, OP_HEADER);
        put_u64(bytes, header.len_at, 500 << 20);
    });
    let mut cmd = Command::new("sh");
    cmd.arg("-c")
        .arg("ulimit -v 262144 && exec \"$0\" bag info \"$1\"")
        .arg(env!("CARGO_BIN_EXE_airfar"))
        .arg(&bag);
    assert_refused(cmd, &file, "the file ends in the middle of a record");
}

#[test]
fn compressed_chunk_claiming_a_huge_uncompressed_size() {
    let tmp = tempfile::tempdir().unwrap();
    let bag = goal_bag(tmp.path());
    let file = corrupt_storage(&bag, |bytes| {
        let chunk = first_chunk(bytes);
        assert_eq!(&bytes[chunk.compression.clone()], b"zstd");
        put_u64(bytes, chunk.uncompressed_size_at, 1 << 62);
    });
    info_refuses(
        &bag,
        &file,
        "chunk claims 4611686018427387904 bytes, over the 536870912-byte limit",
    );
}

#[test]
fn unknown_chunk_compression() {
    let tmp = tempfile::tempdir().unwrap();
    let bag = goal_bag(tmp.path());
    let file = corrupt_storage(&bag, |bytes| {
        let chunk = first_chunk(bytes);
        assert_eq!(&bytes[chunk.compression.clone()], b"zstd");
        bytes[chunk.compression].copy_from_slice(b"brot");
    });
    info_refuses(
        &bag,
        &file,
        "chunk compression `brot` is not supported (expected zstd, lz4 or none)",
    );
}

#[test]
fn compressed_chunk_that_does_not_decompress_to_its_uncompressed_size() {
    let tmp = tempfile::tempdir().unwrap();
    let garbled = write_bag(
        tmp.path(),
        "garbled",
        GOALS,
        MessageType::PointStamped,
        &[goal().encode().unwrap()],
    );
    let garbled_file = corrupt_storage(&garbled, |bytes| {
        // Keep the zstd frame header (magic and descriptor), scramble what follows.
        let chunk = first_chunk(bytes);
        for b in &mut bytes[chunk.records.start + 8..chunk.records.end] {
            *b ^= 0x5A;
        }
    });
    let overclaimed = goal_bag(tmp.path());
    let overclaimed_file = corrupt_storage(&overclaimed, |bytes| {
        let chunk = first_chunk(bytes);
        let size = u64_at(bytes, chunk.uncompressed_size_at);
        put_u64(bytes, chunk.uncompressed_size_at, size + 10);
    });
    for (bag, file) in [(garbled, garbled_file), (overclaimed, overclaimed_file)] {
        info_refuses(
            &bag,
            &file,
            "chunk does not decompress to its uncompressed_size (",
        );
    }
}

#[test]
fn record_whose_string_length_runs_past_the_record() {
    let tmp = tempfile::tempdir().unwrap();
    let mut bytes = mcap_bytes(
        mcap::WriteOptions::new().use_chunks(false),
        GOALS,
        MessageType::PointStamped,
        "cdr",
        &[goal().encode().unwrap()],
    );
    // Channel body: id u16, schema_id u16, then the topic's u32 length.
    let channel = first_record(&bytes, OP_CHANNEL);
    let len = channel.body.len();
    let topic_len = channel.body.start + 4;
    bytes[topic_len..topic_len + 4].copy_from_slice(&0xFFFF_0000u32.to_le_bytes());
    let file = write_file(tmp.path(), "channel.mcap", &bytes);
    info_refuses(
        &file,
        &file,
        &format!(
            "channel record (opcode 0x04, {len} bytes) does not parse: \
             its fields run past the end of the record (corrupt record)"
        ),
    );
}
