//! A bag opened for reading: a rosbag2 directory or a bare `.mcap` file, its topics, and its
//! messages in one documented total order.
//!
//! Replay order is `(log_time, file order, channel id, sequence)`, then the message's place
//! in its file, so equal log times never swap between runs and a file whose messages are out
//! of time order still comes out in time order. The files are read whole into memory (one
//! arena per file); memory is bounded by the bag's decompressed size.

use super::error::{BagError, DecodeError, MessageAt};
use super::mcap_file::{self, McapContents, MessageEntry};
use super::metadata::Metadata;
use super::msgs::{normalize_type_name, Decoded, MessageType};
use std::path::{Path, PathBuf};

/// One topic of the bag, with its message count as the files hold it.
#[derive(Debug, Clone, PartialEq)]
pub struct Topic {
    pub name: String,
    pub type_name: String,
    pub serialization_format: String,
    pub offered_qos_profiles: String,
    pub message_count: u64,
}

/// A message in replay order, borrowing its payload from the bag.
#[derive(Debug, Clone, Copy)]
pub struct MessageRef<'a> {
    /// Position in replay order, from 0.
    pub index: u64,
    pub topic: &'a str,
    /// The type as the channel's schema names it, in `pkg/msg/Type` form.
    pub type_name: &'a str,
    pub message_encoding: &'a str,
    pub log_time_ns: u64,
    pub publish_time_ns: u64,
    pub sequence: u32,
    pub channel_id: u16,
    pub file: &'a Path,
    pub data: &'a [u8],
}

impl MessageRef<'_> {
    pub fn at(&self) -> MessageAt {
        MessageAt {
            file: self.file.to_path_buf(),
            topic: self.topic.to_string(),
            index: self.index,
            log_time_ns: self.log_time_ns,
        }
    }

    /// Decodes the message as `ty`, refusing a topic whose schema says it is something else.
    pub fn decode_as(&self, ty: MessageType) -> Result<Decoded<'_>, BagError> {
        if MessageType::from_ros_name(self.type_name) != Some(ty) {
            return Err(BagError::Message {
                at: self.at(),
                reason: format!(
                    "schema says {}, but the topic is read as {}",
                    self.type_name,
                    ty.ros_name()
                ),
            });
        }
        self.decode_known(ty)
    }

    /// Decodes the message by its own schema name; `Ok(None)` for a type we have no decoder for.
    pub fn decode(&self) -> Result<Option<Decoded<'_>>, BagError> {
        match MessageType::from_ros_name(self.type_name) {
            Some(ty) => self.decode_known(ty).map(Some),
            None => Ok(None),
        }
    }

    fn decode_known(&self, ty: MessageType) -> Result<Decoded<'_>, BagError> {
        let fail = |e: DecodeError| BagError::Message {
            at: self.at(),
            reason: e.to_string(),
        };
        if self.message_encoding != "cdr" {
            return Err(fail(DecodeError::Encoding(
                self.message_encoding.to_string(),
            )));
        }
        Decoded::decode(ty, self.data).map_err(fail)
    }
}

/// An open bag.
#[derive(Debug)]
pub struct Bag {
    pub path: PathBuf,
    pub metadata: Option<Metadata>,
    pub files: Vec<McapContents>,
    pub topics: Vec<Topic>,
    /// Counts in metadata.yaml that disagree with the files, as sentences.
    pub warnings: Vec<String>,
    order: Vec<(u32, u32)>,
    /// Per file, per channel id: normalized type names, resolved once.
    type_names: Vec<std::collections::BTreeMap<u16, String>>,
}

impl Bag {
    /// Opens a rosbag2 directory, its metadata.yaml, or a bare `.mcap` file.
    pub fn open(path: impl AsRef<Path>) -> Result<Bag, BagError> {
        let path = path.as_ref();
        let meta = std::fs::metadata(path).map_err(|e| BagError::io(path, e))?;
        if meta.is_dir() {
            return Bag::open_dir(path);
        }
        if path.file_name().is_some_and(|n| n == "metadata.yaml") {
            let dir = path.parent().unwrap_or(Path::new("."));
            return Bag::open_dir(if dir.as_os_str().is_empty() {
                Path::new(".")
            } else {
                dir
            });
        }
        let contents = mcap_file::read_file(path)?;
        Bag::assemble(path, None, vec![contents])
    }

    fn open_dir(dir: &Path) -> Result<Bag, BagError> {
        let metadata_path = dir.join("metadata.yaml");
        if !metadata_path.is_file() {
            return Err(BagError::NoMetadata {
                path: dir.to_path_buf(),
            });
        }
        let text =
            std::fs::read_to_string(&metadata_path).map_err(|e| BagError::io(&metadata_path, e))?;
        let metadata = Metadata::parse(&metadata_path, &text)?;
        let files = metadata
            .storage_files(dir, &metadata_path)?
            .iter()
            .map(|f| mcap_file::read_file(f))
            .collect::<Result<Vec<_>, _>>()?;
        Bag::assemble(dir, Some(metadata), files)
    }

    fn assemble(
        path: &Path,
        metadata: Option<Metadata>,
        files: Vec<McapContents>,
    ) -> Result<Bag, BagError> {
        let type_names = files
            .iter()
            .map(|f| {
                f.channels
                    .keys()
                    .map(|&id| (id, normalize_type_name(f.schema_name(id).unwrap_or(""))))
                    .collect()
            })
            .collect();
        let mut bag = Bag {
            path: path.to_path_buf(),
            metadata,
            files,
            topics: Vec::new(),
            warnings: Vec::new(),
            order: Vec::new(),
            type_names,
        };
        bag.order = bag.total_order()?;
        bag.topics = bag.collect_topics();
        bag.check_time_range();
        Ok(bag)
    }

    fn total_order(&self) -> Result<Vec<(u32, u32)>, BagError> {
        let total: usize = self.files.iter().map(|f| f.messages.len()).sum();
        if total > u32::MAX as usize || self.files.len() > u32::MAX as usize {
            return Err(BagError::mcap(
                &self.path,
                "more than 2^32 messages in one bag",
            ));
        }
        let mut order = Vec::with_capacity(total);
        for (fi, f) in self.files.iter().enumerate() {
            order.extend((0..f.messages.len()).map(|mi| (fi as u32, mi as u32)));
        }
        order.sort_by_key(|&(fi, mi)| {
            let m = &self.files[fi as usize].messages[mi as usize];
            (m.log_time, fi, m.channel_id, m.sequence, mi)
        });
        Ok(order)
    }

    /// Topics in metadata.yaml's order (zero-count ones included), then any only the files know.
    fn collect_topics(&mut self) -> Vec<Topic> {
        let mut topics: Vec<Topic> = Vec::new();
        if let Some(meta) = &self.metadata {
            for t in &meta.topics {
                topics.push(Topic {
                    name: t.name.clone(),
                    type_name: t.type_name.clone(),
                    serialization_format: t.serialization_format.clone(),
                    offered_qos_profiles: t.offered_qos_profiles.clone(),
                    message_count: 0,
                });
            }
        }
        for (fi, f) in self.files.iter().enumerate() {
            for (id, c) in &f.channels {
                let type_name = &self.type_names[fi][id];
                let known = topics
                    .iter()
                    .any(|t| t.name == c.topic && normalize_type_name(&t.type_name) == *type_name);
                if !known {
                    topics.push(Topic {
                        name: c.topic.clone(),
                        type_name: type_name.clone(),
                        serialization_format: c.message_encoding.clone(),
                        offered_qos_profiles: c
                            .metadata
                            .get("offered_qos_profiles")
                            .cloned()
                            .unwrap_or_default(),
                        message_count: 0,
                    });
                }
            }
        }
        for m in self.messages() {
            let slot = topics
                .iter_mut()
                .find(|t| t.name == m.topic && normalize_type_name(&t.type_name) == m.type_name);
            if let Some(t) = slot {
                t.message_count += 1;
            }
        }
        if let Some(meta) = &self.metadata {
            for (t, listed) in topics.iter().zip(&meta.topics) {
                if t.message_count != listed.message_count {
                    self.warnings.push(format!(
                        "metadata.yaml lists {} messages on {}, the files hold {}",
                        listed.message_count, t.name, t.message_count
                    ));
                }
            }
        }
        topics
    }

    /// Some recorders wrote a split bag's times wrong; the files' own times are what we report.
    fn check_time_range(&mut self) {
        let (Some(meta), Some((start, end))) = (&self.metadata, self.time_range()) else {
            return;
        };
        if meta.starting_time_ns != start as i64 || meta.duration_ns != end - start {
            self.warnings.push(format!(
                "metadata.yaml says start {} ns and duration {} ns, the files span {start} to {end} ns",
                meta.starting_time_ns, meta.duration_ns
            ));
        }
    }

    /// Every message in replay order.
    pub fn messages(&self) -> impl Iterator<Item = MessageRef<'_>> + '_ {
        self.order
            .iter()
            .enumerate()
            .map(move |(index, &(fi, mi))| {
                let file = &self.files[fi as usize];
                let m: &MessageEntry = &file.messages[mi as usize];
                let channel = &file.channels[&m.channel_id];
                MessageRef {
                    index: index as u64,
                    topic: &channel.topic,
                    type_name: &self.type_names[fi as usize][&m.channel_id],
                    message_encoding: &channel.message_encoding,
                    log_time_ns: m.log_time,
                    publish_time_ns: m.publish_time,
                    sequence: m.sequence,
                    channel_id: m.channel_id,
                    file: &file.path,
                    data: file.payload(m),
                }
            })
    }

    pub fn message_count(&self) -> u64 {
        self.order.len() as u64
    }

    /// Log time of the first and last message, or None for a bag with no messages.
    pub fn time_range(&self) -> Option<(u64, u64)> {
        let time = |&(fi, mi): &(u32, u32)| self.files[fi as usize].messages[mi as usize].log_time;
        Some((time(self.order.first()?), time(self.order.last()?)))
    }

    pub fn topic(&self, name: &str) -> Option<&Topic> {
        self.topics.iter().find(|t| t.name == name)
    }

    /// The topic, or an error that lists the topics the bag does have.
    pub fn require_topic(&self, name: &str) -> Result<&Topic, BagError> {
        self.topic(name).ok_or_else(|| {
            let known: Vec<&str> = self.topics.iter().map(|t| t.name.as_str()).collect();
            BagError::Topic {
                path: self.path.clone(),
                topic: name.to_string(),
                reason: format!("not in the bag (it has: {})", known.join(", ")),
            }
        })
    }
}
