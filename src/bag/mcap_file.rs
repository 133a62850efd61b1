//! One MCAP file read front to back with the `mcap` crate's sans-I/O linear reader: its
//! schemas, channels and messages, with chunk CRCs checked and record sizes capped.

use super::error::BagError;
use mcap::records::Record;
use mcap::sans_io::linear_reader::{LinearReadEvent, LinearReader, LinearReaderOptions};
use std::collections::BTreeMap;
use std::io::Read;
use std::path::{Path, PathBuf};

/// No record (and no chunk, compressed or not) may claim more than this, so a lying length
/// field is refused before anything is allocated for it.
pub const RECORD_LIMIT: usize = 512 << 20;

/// The most bytes fed to the reader at once. Its read request comes from a length field the
/// file may lie about, so the buffer grows only as bytes actually arrive, never by the claim.
const READ_SIZE: usize = 1 << 20;

#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Schema {
    pub name: String,
    pub encoding: String,
    pub data: Vec<u8>,
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Channel {
    pub topic: String,
    pub message_encoding: String,
    pub schema_id: u16,
    pub metadata: BTreeMap<String, String>,
}

/// A message's header; its payload lives in the file's arena.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MessageEntry {
    pub channel_id: u16,
    pub sequence: u32,
    pub log_time: u64,
    pub publish_time: u64,
    start: usize,
    len: usize,
}

/// Everything a file holds that the bag reader needs.
#[derive(Debug, Default)]
pub struct McapContents {
    pub path: PathBuf,
    pub profile: String,
    pub library: String,
    pub schemas: BTreeMap<u16, Schema>,
    pub channels: BTreeMap<u16, Channel>,
    /// In the order the file stores them.
    pub messages: Vec<MessageEntry>,
    arena: Vec<u8>,
}

impl McapContents {
    pub fn payload(&self, m: &MessageEntry) -> &[u8] {
        &self.arena[m.start..m.start + m.len]
    }

    pub fn schema_name(&self, channel_id: u16) -> Option<&str> {
        let channel = self.channels.get(&channel_id)?;
        self.schemas
            .get(&channel.schema_id)
            .map(|s| s.name.as_str())
    }
}

/// Reads the whole file at `path`.
pub fn read_file(path: &Path) -> Result<McapContents, BagError> {
    let mut file = std::fs::File::open(path).map_err(|e| BagError::io(path, e))?;
    let size = file.metadata().map_err(|e| BagError::io(path, e))?.len();
    if size == 0 {
        return Err(BagError::mcap(path, "empty file (expected an MCAP file)"));
    }
    read_from(path, &mut file)
}

/// Reads MCAP bytes from `source`; `path` only names the source in errors.
pub fn read_from(path: &Path, source: &mut impl Read) -> Result<McapContents, BagError> {
    let options = LinearReaderOptions::default()
        .with_prevalidate_chunk_crcs(true)
        .with_validate_data_section_crc(true)
        .with_record_length_limit(RECORD_LIMIT);
    let mut reader = LinearReader::new_with_options(options);
    let mut out = McapContents {
        path: path.to_path_buf(),
        ..Default::default()
    };
    let mut fed: u64 = 0;
    while let Some(event) = reader.next_event() {
        let event = event.map_err(|e| explain(path, fed, e))?;
        match event {
            LinearReadEvent::ReadRequest(need) => {
                let n = source
                    .read(reader.insert(need.min(READ_SIZE)))
                    .map_err(|e| BagError::io(path, e))?;
                fed += n as u64;
                reader.notify_read(n);
            }
            LinearReadEvent::Record { opcode, data } => {
                let record = mcap::parse_record(opcode, data)
                    .map_err(|e| unparsable(path, opcode, data.len(), e))?;
                out.take(record)
                    .map_err(|reason| BagError::mcap(path, reason))?;
            }
        }
    }
    Ok(out)
}

impl McapContents {
    fn take(&mut self, record: Record<'_>) -> Result<(), String> {
        match record {
            Record::Header(h) => {
                self.profile = h.profile;
                self.library = h.library;
            }
            Record::Schema { header, data } => {
                let schema = Schema {
                    name: header.name,
                    encoding: header.encoding,
                    data: data.into_owned(),
                };
                match self.schemas.get(&header.id) {
                    Some(old) if *old != schema => {
                        return Err(format!(
                            "schema id {} is defined twice, differently",
                            header.id
                        ))
                    }
                    _ => {
                        self.schemas.insert(header.id, schema);
                    }
                }
            }
            Record::Channel(c) => {
                let channel = Channel {
                    topic: c.topic,
                    message_encoding: c.message_encoding,
                    schema_id: c.schema_id,
                    metadata: c.metadata,
                };
                match self.channels.get(&c.id) {
                    Some(old) if *old != channel => {
                        return Err(format!("channel id {} is defined twice, differently", c.id))
                    }
                    _ => {
                        self.channels.insert(c.id, channel);
                    }
                }
            }
            Record::Message { header, data } => {
                if !self.channels.contains_key(&header.channel_id) {
                    return Err(format!(
                        "message at log time {} ns names channel {}, which is not defined before it",
                        header.log_time, header.channel_id
                    ));
                }
                let start = self.arena.len();
                self.arena.extend_from_slice(&data);
                self.messages.push(MessageEntry {
                    channel_id: header.channel_id,
                    sequence: header.sequence,
                    log_time: header.log_time,
                    publish_time: header.publish_time,
                    start,
                    len: data.len(),
                });
            }
            _ => {}
        }
        Ok(())
    }
}

/// Turns the mcap crate's error into words a user can act on.
fn explain(path: &Path, fed: u64, e: mcap::McapError) -> BagError {
    use mcap::McapError as E;
    let reason = match e {
        E::BadMagic => "bad magic (expected an MCAP file starting with \\x89MCAP0)".to_string(),
        E::UnexpectedEof => format!(
            "the file ends in the middle of a record after {fed} bytes (truncated? \
             `mcap recover` can salvage what is complete)"
        ),
        E::UnexpectedEoc => "a chunk ends in the middle of a record (corrupt chunk)".to_string(),
        E::BadChunkCrc { saved, calculated } => format!(
            "chunk CRC mismatch (stored {saved:08x}, computed {calculated:08x}): corrupt chunk"
        ),
        E::BadDataCrc { saved, calculated } => {
            format!("data section CRC mismatch (stored {saved:08x}, computed {calculated:08x})")
        }
        E::RecordTooLarge { opcode, len } => format!(
            "record (opcode {opcode:#04x}) claims {len} bytes, over the {RECORD_LIMIT}-byte limit \
             (corrupt length field)"
        ),
        E::ChunkTooLarge(len) => format!(
            "chunk claims {len} bytes, over the {RECORD_LIMIT}-byte limit (corrupt length field)"
        ),
        E::UnsupportedCompression(name) => {
            format!("chunk compression `{name}` is not supported (expected zstd, lz4 or none)")
        }
        E::DecompressionError(why) => {
            format!("chunk does not decompress to its uncompressed_size ({why}): corrupt chunk")
        }
        // The reader parses chunk headers, data end and footer records itself.
        parse @ E::Parse(_) => format!(
            "a chunk, data end or footer record does not parse: {}",
            parse_failure(parse)
        ),
        other => other.to_string(),
    };
    BagError::mcap(path, reason)
}

/// A record whose body does not parse: which record, and why.
fn unparsable(path: &Path, opcode: u8, len: usize, e: mcap::McapError) -> BagError {
    let name = record_name(opcode);
    let why = parse_failure(e);
    BagError::mcap(
        path,
        format!("{name} record (opcode {opcode:#04x}, {len} bytes) does not parse: {why}"),
    )
}

/// Why a record did not parse, on one line: binrw's own Display is a multi-line, coloured
/// backtrace, so only its root cause is kept.
fn parse_failure(e: mcap::McapError) -> String {
    let why = match e {
        mcap::McapError::Parse(inner) if inner.is_eof() => {
            "its fields run past the end of the record".to_string()
        }
        mcap::McapError::Parse(inner) => inner.root_cause().to_string(),
        other => other.to_string(),
    };
    let why = why.split_whitespace().collect::<Vec<_>>().join(" ");
    format!("{why} (corrupt record)")
}

/// The MCAP record type an opcode stands for.
fn record_name(opcode: u8) -> &'static str {
    use mcap::records::op;
    match opcode {
        op::HEADER => "header",
        op::FOOTER => "footer",
        op::SCHEMA => "schema",
        op::CHANNEL => "channel",
        op::MESSAGE => "message",
        op::CHUNK => "chunk",
        op::MESSAGE_INDEX => "message index",
        op::CHUNK_INDEX => "chunk index",
        op::ATTACHMENT => "attachment",
        op::ATTACHMENT_INDEX => "attachment index",
        op::STATISTICS => "statistics",
        op::METADATA => "metadata",
        op::METADATA_INDEX => "metadata index",
        op::SUMMARY_OFFSET => "summary offset",
        op::DATA_END => "data end",
        _ => "unknown",
    }
}
