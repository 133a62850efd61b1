//! Helpers for the bad-input tests: run the binary and check its one-line refusal, write good
//! bags to break, and find records in MCAP bytes by walking their opcodes.
#![allow(dead_code)]

use airfar::bag::msgs::{Decoded, Header, MessageType, Point, PointCloud2, PointStamped, Time};
use airfar::bag::Writer;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::process::Command;

// ---------------------------------------------------------------------------------------------
// Running the binary

/// `airfar bag <sub> <bag> <extra>...`.
pub fn airfar(sub: &str, bag: &Path, extra: &[&str]) -> Command {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_airfar"));
    cmd.arg("bag").arg(sub).arg(bag).args(extra);
    cmd
}

/// Runs `cmd` and asserts it refused bad input: status 2 and exactly one stderr line that
/// starts with `airfar: `, names `file` and says `phrase`, with no panic. Returns the line.
pub fn assert_refused(mut cmd: Command, file: &Path, phrase: &str) -> String {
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
pub fn info_refuses(bag: &Path, file: &Path, phrase: &str) -> String {
    assert_refused(airfar("info", bag, &[]), file, phrase)
}

/// `airfar bag cat --json <bag>` and plain `airfar bag cat <bag>` both refuse it, naming
/// `file`, with the same line.
pub fn cat_refuses(bag: &Path, file: &Path, phrase: &str) -> String {
    let json = assert_refused(airfar("cat", bag, &["--json"]), file, phrase);
    let text = assert_refused(airfar("cat", bag, &[]), file, phrase);
    assert_eq!(json, text, "cat and cat --json should fail alike");
    json
}

// ---------------------------------------------------------------------------------------------
// Good bags to start from

pub const GOALS: &str = "/goal_point";
pub const SCAN: &str = "/registered_scan";

pub fn header() -> Header {
    Header {
        stamp: Time { sec: 1, nanosec: 2 },
        frame_id: "map".into(),
    }
}

pub fn goal() -> Decoded<'static> {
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
pub fn cloud() -> PointCloud2<'static> {
    PointCloud2::from_xyzi(header(), &[[1.0, 2.0, 3.0, 4.0]; 3])
}

/// Writes a rosbag2 directory `parent/name` with airfar's `Writer` (zstd chunks) holding one
/// topic of `ty` whose payloads are `payloads` at log times 100, 200, ...
pub fn write_bag(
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
pub fn goal_bag(parent: &Path) -> PathBuf {
    write_bag(
        parent,
        "bag",
        GOALS,
        MessageType::PointStamped,
        &[goal().encode().unwrap(), goal().encode().unwrap()],
    )
}

/// The one storage file of a bag written by `Writer`.
pub fn storage_file(bag: &Path) -> PathBuf {
    let name = bag.file_name().unwrap().to_str().unwrap();
    bag.join(format!("{name}_0.mcap"))
}

/// Rewrites a bag's storage file through `corrupt` and returns the file's path.
pub fn corrupt_storage(bag: &Path, corrupt: impl FnOnce(&mut Vec<u8>)) -> PathBuf {
    let file = storage_file(bag);
    let mut bytes = std::fs::read(&file).unwrap();
    corrupt(&mut bytes);
    std::fs::write(&file, bytes).unwrap();
    file
}

/// Makes metadata.yaml's one `relative_file_paths` entry `entry`; returns metadata.yaml's path.
pub fn set_relative_file_path(bag: &Path, entry: &str) -> PathBuf {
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
pub fn mcap_bytes(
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
pub fn write_file(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    path
}

// ---------------------------------------------------------------------------------------------
// Finding records in MCAP bytes

pub const MAGIC: &[u8; 8] = b"\x89MCAP0\r\n";
pub const OP_HEADER: u8 = 0x01;
pub const OP_FOOTER: u8 = 0x02;
pub const OP_CHANNEL: u8 = 0x04;
pub const OP_CHUNK: u8 = 0x06;

/// A top-level record: its opcode, where its u64 length field sits, and its body.
pub struct RecordAt {
    pub opcode: u8,
    pub len_at: usize,
    pub body: Range<usize>,
}

/// The fields of a chunk record that the cases corrupt, as byte positions in the file.
pub struct ChunkAt {
    pub record: RecordAt,
    pub uncompressed_size_at: usize,
    pub compression: Range<usize>,
    pub records: Range<usize>,
}

pub fn u32_at(bytes: &[u8], at: usize) -> u32 {
    u32::from_le_bytes(bytes[at..at + 4].try_into().unwrap())
}

pub fn u64_at(bytes: &[u8], at: usize) -> u64 {
    u64::from_le_bytes(bytes[at..at + 8].try_into().unwrap())
}

pub fn put_u64(bytes: &mut [u8], at: usize, value: u64) {
    bytes[at..at + 8].copy_from_slice(&value.to_le_bytes());
}

/// Walks the records between the start magic and the footer.
pub fn records(bytes: &[u8]) -> Vec<RecordAt> {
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
pub fn first_record(bytes: &[u8], opcode: u8) -> RecordAt {
    records(bytes)
        .into_iter()
        .find(|r| r.opcode == opcode)
        .unwrap_or_else(|| panic!("no record with opcode {opcode:#04x}"))
}

/// The first chunk: message_start_time u64, message_end_time u64, uncompressed_size u64,
/// uncompressed_crc u32, compression (u32 length + bytes), records (u64 length + bytes).
pub fn first_chunk(bytes: &[u8]) -> ChunkAt {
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
