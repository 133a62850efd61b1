//! Bad input to `airfar bag info` and `airfar bag cat`: every case must exit with status 2
//! and print exactly one `airfar: ` line on stderr that names the offending file (and the
//! topic and message where there is one) and says what was expected; never a panic.
//!
//! Each case starts from a good bag, written by airfar's `Writer` or by the `mcap` crate, and
//! breaks it. MCAP records are found by walking the file's opcodes, not by fixed offsets.

use airfar::bag::msgs::{Decoded, Header, MessageType, Point, PointCloud2, PointStamped, Time};
use airfar::bag::Writer;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::process::Command;

// ---------------------------------------------------------------------------------------------
// Running the binary

/// `airfar bag <sub> <bag> <extra>...`.
fn airfar(sub: &str, bag: &Path, extra: &[&str]) -> Command {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_airfar"));
    cmd.arg("bag").arg(sub).arg(bag).args(extra);
    cmd
}

/// Runs `cmd` and asserts it refused bad input: status 2 and exactly one stderr line that
/// starts with `airfar: `, names `file` and says `phrase`, with no panic. Returns the line.
fn assert_refused(mut cmd: Command, file: &Path, phrase: &str) -> String {
    let out = cmd.output().expect("run airfar");
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    let context = format!("{cmd:?}\nstderr: {stderr:?}");
    assert!(!stderr.contains("panicked"), "panicked: {context}");
    assert_eq!(out.status.code(), Some(2), "exit status: {context}");
    let line = stderr
        .strip_suffix('\n')
        .filter(|line| !line.contains('\n'))
        .unwrap_or_else(|| panic!("expected exactly one stderr line: {context}"));
    assert!(line.starts_with("airfar: "), "prefix: {context}");
    let file = file.display().to_string();
    assert!(line.contains(&file), "should name {file}: {context}");
    assert!(line.contains(phrase), "should say {phrase:?}: {context}");
    line.to_string()
}

/// `airfar bag info <bag>` refuses it, naming `file`.
fn info_refuses(bag: &Path, file: &Path, phrase: &str) -> String {
    assert_refused(airfar("info", bag, &[]), file, phrase)
}

/// `airfar bag cat --json <bag>` and plain `airfar bag cat <bag>` both refuse it, naming
/// `file`, with the same line.
fn cat_refuses(bag: &Path, file: &Path, phrase: &str) -> String {
    let json = assert_refused(airfar("cat", bag, &["--json"]), file, phrase);
    let text = assert_refused(airfar("cat", bag, &[]), file, phrase);
    assert_eq!(json, text, "cat and cat --json should fail alike");
    json
}

// ---------------------------------------------------------------------------------------------
// Good bags to start from

const GOALS: &str = "/goal_point";
const SCAN: &str = "/registered_scan";

fn header() -> Header {
    Header {
        stamp: Time { sec: 1, nanosec: 2 },
        frame_id: "map".into(),
    }
}

fn goal() -> Decoded<'static> {
    Decoded::PointStamped(PointStamped {
        header: header(),
        point: Point {
            x: 1.0,
            y: 2.0,
            z: 3.0,
        },
    })
}

/// A good three-point `x y z intensity` cloud.
fn cloud() -> PointCloud2<'static> {
    PointCloud2::from_xyzi(header(), &[[1.0, 2.0, 3.0, 4.0]; 3])
}

/// Writes a rosbag2 directory `parent/name` with airfar's `Writer` (zstd chunks) holding one
/// topic of `ty` whose payloads are `payloads` at log times 100, 200, ...
fn write_bag(
    parent: &Path,
    name: &str,
    topic: &str,
    ty: MessageType,
    payloads: &[Vec<u8>],
) -> PathBuf {
    let mut w = Writer::create(parent.join(name)).unwrap();
    let id = w.add_topic(topic, ty).unwrap();
    for (i, cdr) in payloads.iter().enumerate() {
        w.write_raw(id, 100 * (i as u64 + 1), cdr).unwrap();
    }
    w.finish().unwrap()
}

/// A good bag `parent/bag` with two goals.
fn goal_bag(parent: &Path) -> PathBuf {
    write_bag(
        parent,
        "bag",
        GOALS,
        MessageType::PointStamped,
        &[goal().encode(), goal().encode()],
    )
}

/// The one storage file of a bag written by `Writer`.
fn storage_file(bag: &Path) -> PathBuf {
    let name = bag.file_name().unwrap().to_str().unwrap();
    bag.join(format!("{name}_0.mcap"))
}

/// Rewrites a bag's storage file through `corrupt` and returns the file's path.
fn corrupt_storage(bag: &Path, corrupt: impl FnOnce(&mut Vec<u8>)) -> PathBuf {
    let file = storage_file(bag);
    let mut bytes = std::fs::read(&file).unwrap();
    corrupt(&mut bytes);
    std::fs::write(&file, bytes).unwrap();
    file
}

/// Makes metadata.yaml's one `relative_file_paths` entry `entry`; returns metadata.yaml's path.
fn set_relative_file_path(bag: &Path, entry: &str) -> PathBuf {
    let metadata = bag.join("metadata.yaml");
    let text = std::fs::read_to_string(&metadata).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let at = 1 + lines
        .iter()
        .position(|l| l == "  relative_file_paths:")
        .unwrap_or_else(|| panic!("no relative_file_paths in:\n{text}"));
    assert!(
        lines[at].starts_with("    - "),
        "one entry expected:\n{text}"
    );
    lines[at] = format!("    - {}", serde_json::to_string(entry).unwrap());
    std::fs::write(&metadata, lines.join("\n") + "\n").unwrap();
    metadata
}

/// A bare MCAP file written with the `mcap` crate directly, as `options` say: one channel
/// `topic` of `ty` in `message_encoding`, its payloads at log times 100, 200, ...
fn mcap_bytes(
    options: mcap::WriteOptions,
    topic: &str,
    ty: MessageType,
    message_encoding: &str,
    payloads: &[Vec<u8>],
) -> Vec<u8> {
    let mut w = options
        .profile("ros2")
        .create(std::io::Cursor::new(Vec::new()))
        .unwrap();
    let schema = w
        .add_schema(ty.ros_name(), "ros2msg", ty.schema_text().as_bytes())
        .unwrap();
    let channel = w
        .add_channel(schema, topic, message_encoding, &Default::default())
        .unwrap();
    for (i, data) in payloads.iter().enumerate() {
        let time = 100 * (i as u64 + 1);
        let header = mcap::records::MessageHeader {
            channel_id: channel,
            sequence: i as u32,
            log_time: time,
            publish_time: time,
        };
        w.write_to_known_channel(&header, data).unwrap();
    }
    w.finish().unwrap();
    w.into_inner().into_inner()
}

/// Writes `bytes` to `dir/name` and returns its path.
fn write_file(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    path
}

// ---------------------------------------------------------------------------------------------
// Finding records in MCAP bytes

const MAGIC: &[u8; 8] = b"\x89MCAP0\r\n";
const OP_HEADER: u8 = 0x01;
const OP_FOOTER: u8 = 0x02;
const OP_CHANNEL: u8 = 0x04;
const OP_CHUNK: u8 = 0x06;

/// A top-level record: its opcode, where its u64 length field sits, and its body.
struct RecordAt {
    opcode: u8,
    len_at: usize,
    body: Range<usize>,
}

/// The fields of a chunk record that the cases corrupt, as byte positions in the file.
struct ChunkAt {
    record: RecordAt,
    uncompressed_size_at: usize,
    compression: Range<usize>,
    records: Range<usize>,
}

fn u32_at(bytes: &[u8], at: usize) -> u32 {
    u32::from_le_bytes(bytes[at..at + 4].try_into().unwrap())
}

fn u64_at(bytes: &[u8], at: usize) -> u64 {
    u64::from_le_bytes(bytes[at..at + 8].try_into().unwrap())
}

fn put_u64(bytes: &mut [u8], at: usize, value: u64) {
    bytes[at..at + 8].copy_from_slice(&value.to_le_bytes());
}

/// Walks the records between the start magic and the footer.
fn records(bytes: &[u8]) -> Vec<RecordAt> {
    assert_eq!(&bytes[..8], MAGIC, "not an MCAP file");
    let mut out = Vec::new();
    let mut at = MAGIC.len();
    while at + 9 <= bytes.len() {
        let len = usize::try_from(u64_at(bytes, at + 1)).unwrap();
        let record = RecordAt {
            opcode: bytes[at],
            len_at: at + 1,
            body: at + 9..at + 9 + len,
        };
        assert!(
            record.body.end <= bytes.len(),
            "record at {at} runs past the file"
        );
        at = record.body.end;
        let last = record.opcode == OP_FOOTER;
        out.push(record);
        if last {
            break;
        }
    }
    out
}

/// The first top-level record with `opcode`.
fn first_record(bytes: &[u8], opcode: u8) -> RecordAt {
    records(bytes)
        .into_iter()
        .find(|r| r.opcode == opcode)
        .unwrap_or_else(|| panic!("no record with opcode {opcode:#04x}"))
}

/// The first chunk: message_start_time u64, message_end_time u64, uncompressed_size u64,
/// uncompressed_crc u32, compression (u32 length + bytes), records (u64 length + bytes).
fn first_chunk(bytes: &[u8]) -> ChunkAt {
    let record = first_record(bytes, OP_CHUNK);
    let start = record.body.start;
    let name_len = u32_at(bytes, start + 28) as usize;
    let compression = start + 32..start + 32 + name_len;
    let records_len = usize::try_from(u64_at(bytes, compression.end)).unwrap();
    let records = compression.end + 8..compression.end + 8 + records_len;
    assert_eq!(records.end, record.body.end, "chunk layout");
    ChunkAt {
        uncompressed_size_at: start + 16,
        record,
        compression,
        records,
    }
}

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
        &[goal().encode()],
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
        &[goal().encode()],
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
        &[goal().encode()],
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
        &[goal().encode()],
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
        Decoded::PointCloud2(cloud()).encode(),
        Decoded::PointCloud2(bad).encode(),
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
    let mut lying = goal().encode();
    // Encapsulation (4 bytes), stamp (8 bytes), then frame_id's u32 length.
    assert_eq!(u32_at(&lying, 12), 4, "frame_id \"map\" with its NUL");
    lying[12..16].copy_from_slice(&0xFFFF_FFF0u32.to_le_bytes());
    let payloads = [goal().encode(), lying];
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
    let payloads = [Decoded::PointCloud2(cloud()).encode()];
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
