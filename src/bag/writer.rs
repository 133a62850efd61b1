//! Writes a rosbag2 directory with MCAP storage (chunked, zstd, summary with chunk indexes and
//! statistics) and its metadata.yaml; the same messages in give the same bytes out.
//!
//! The bag is built in a temporary directory beside the target and renamed into place by
//! `finish`, so a crash never leaves a half-written bag under the final name.

use super::error::BagError;
use super::metadata::{FileInfo, Metadata, TopicInfo, VERSION};
use super::msgs::{Decoded, MessageType};
use mcap::records::MessageHeader;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// The QoS a `ros2 bag record` of a reliable, volatile sensor topic stores, in version 9's
/// spelling; rosbags and rosbag2 parse it from channel metadata and from metadata.yaml.
pub const DEFAULT_QOS: &str = "- history: keep_last
  depth: 10
  reliability: reliable
  durability: volatile
  deadline:
    sec: 9223372036
    nsec: 854775807
  lifespan:
    sec: 9223372036
    nsec: 854775807
  liveliness: automatic
  liveliness_lease_duration:
    sec: 9223372036
    nsec: 854775807
  avoid_ros_namespace_conventions: false";

/// A topic added to a [`Writer`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TopicId(usize);

struct TopicState {
    info: TopicInfo,
    channel_id: u16,
    next_sequence: u32,
}

pub struct Writer {
    final_dir: PathBuf,
    tmp_dir: PathBuf,
    file_name: String,
    mcap: mcap::Writer<BufWriter<File>>,
    topics: Vec<TopicState>,
    time_range: Option<(u64, u64)>,
    count: u64,
}

impl Writer {
    /// Starts a bag that `finish` will place at `dir`, which must not exist yet.
    pub fn create(dir: impl AsRef<Path>) -> Result<Writer, BagError> {
        let final_dir = dir.as_ref().to_path_buf();
        let fail = |reason: String| BagError::Write {
            path: final_dir.clone(),
            reason,
        };
        if final_dir.exists() {
            return Err(fail("already exists; not overwriting a bag".into()));
        }
        let name = final_dir
            .file_name()
            .and_then(|n| n.to_str())
            .filter(|n| !n.is_empty())
            .ok_or_else(|| fail("expected a directory name".into()))?
            .to_string();
        let tmp_dir = final_dir.with_file_name(format!(".{name}.airfar-tmp"));
        if tmp_dir.exists() {
            std::fs::remove_dir_all(&tmp_dir).map_err(|e| BagError::io(&tmp_dir, e))?;
        }
        std::fs::create_dir_all(&tmp_dir).map_err(|e| BagError::io(&tmp_dir, e))?;
        let file_name = format!("{name}_0.mcap");
        let mcap_path = tmp_dir.join(&file_name);
        let file = File::create(&mcap_path).map_err(|e| BagError::io(&mcap_path, e))?;
        let options = mcap::WriteOptions::new()
            .profile("ros2")
            .library(concat!("airfar ", env!("CARGO_PKG_VERSION")))
            .compression(Some(mcap::Compression::Zstd))
            // Multi-threaded zstd would make the bytes depend on the machine's core count.
            .compression_threads(0)
            .chunk_size(Some(mcap::WriteOptions::DEFAULT_CHUNK_SIZE));
        let mcap = options
            .create(BufWriter::new(file))
            .map_err(|e| BagError::mcap(&mcap_path, e))?;
        Ok(Writer {
            final_dir,
            tmp_dir,
            file_name,
            mcap,
            topics: Vec::new(),
            time_range: None,
            count: 0,
        })
    }

    /// Adds a topic of one of our message types with the default QoS.
    pub fn add_topic(&mut self, name: &str, ty: MessageType) -> Result<TopicId, BagError> {
        self.add_topic_with_schema(name, ty.ros_name(), &ty.schema_text(), DEFAULT_QOS)
    }

    /// Adds a topic of any type, given its ros2msg schema text and QoS YAML.
    pub fn add_topic_with_schema(
        &mut self,
        name: &str,
        type_name: &str,
        schema_text: &str,
        qos: &str,
    ) -> Result<TopicId, BagError> {
        if self.topics.iter().any(|t| t.info.name == name) {
            return Err(self.fail(format!("topic {name} added twice")));
        }
        let path = self.tmp_dir.join(&self.file_name);
        let schema_id = self
            .mcap
            .add_schema(type_name, "ros2msg", schema_text.as_bytes())
            .map_err(|e| BagError::mcap(&path, e))?;
        let metadata = BTreeMap::from([("offered_qos_profiles".to_string(), qos.to_string())]);
        let channel_id = self
            .mcap
            .add_channel(schema_id, name, "cdr", &metadata)
            .map_err(|e| BagError::mcap(&path, e))?;
        self.topics.push(TopicState {
            info: TopicInfo {
                name: name.to_string(),
                type_name: type_name.to_string(),
                serialization_format: "cdr".into(),
                offered_qos_profiles: qos.to_string(),
                message_count: 0,
            },
            channel_id,
            next_sequence: 1,
        });
        Ok(TopicId(self.topics.len() - 1))
    }

    /// Writes a decoded message; its type must be the topic's.
    pub fn write(
        &mut self,
        topic: TopicId,
        log_time_ns: u64,
        msg: &Decoded<'_>,
    ) -> Result<(), BagError> {
        let ty = msg.message_type();
        let expected = self.topic(topic)?.info.type_name.clone();
        if expected != ty.ros_name() {
            return Err(self.fail(format!(
                "a {} message written to a topic of type {expected}",
                ty.ros_name()
            )));
        }
        self.write_raw(topic, log_time_ns, &msg.encode())
    }

    /// Writes an already-serialized CDR payload.
    pub fn write_raw(
        &mut self,
        topic: TopicId,
        log_time_ns: u64,
        cdr: &[u8],
    ) -> Result<(), BagError> {
        self.topic(topic)?;
        let state = &mut self.topics[topic.0];
        let header = MessageHeader {
            channel_id: state.channel_id,
            sequence: state.next_sequence,
            log_time: log_time_ns,
            publish_time: log_time_ns,
        };
        state.next_sequence = state.next_sequence.wrapping_add(1);
        state.info.message_count += 1;
        self.count += 1;
        self.time_range = Some(match self.time_range {
            None => (log_time_ns, log_time_ns),
            Some((lo, hi)) => (lo.min(log_time_ns), hi.max(log_time_ns)),
        });
        let path = self.tmp_dir.join(&self.file_name);
        self.mcap
            .write_to_known_channel(&header, cdr)
            .map_err(|e| BagError::mcap(&path, e))
    }

    /// Closes the MCAP file, writes metadata.yaml and moves the bag to its final name.
    pub fn finish(mut self) -> Result<PathBuf, BagError> {
        let path = self.tmp_dir.join(&self.file_name);
        self.mcap.finish().map_err(|e| BagError::mcap(&path, e))?;
        let (start, end) = self.time_range.unwrap_or((0, 0));
        let metadata = Metadata {
            version: VERSION,
            storage_identifier: "mcap".into(),
            relative_file_paths: vec![self.file_name.clone()],
            duration_ns: end - start,
            starting_time_ns: start as i64,
            message_count: self.count,
            topics: self.topics.iter().map(|t| t.info.clone()).collect(),
            compression_format: String::new(),
            compression_mode: String::new(),
        };
        let files = [FileInfo {
            path: self.file_name.clone(),
            starting_time_ns: start as i64,
            duration_ns: end - start,
            message_count: self.count,
        }];
        let yaml_path = self.tmp_dir.join("metadata.yaml");
        std::fs::write(&yaml_path, metadata.to_yaml(&files))
            .map_err(|e| BagError::io(&yaml_path, e))?;
        let Writer {
            final_dir,
            tmp_dir,
            mcap,
            ..
        } = self;
        // Close the file before the directory is renamed.
        drop(mcap);
        std::fs::rename(&tmp_dir, &final_dir).map_err(|e| BagError::io(&final_dir, e))?;
        Ok(final_dir)
    }

    fn topic(&self, topic: TopicId) -> Result<&TopicState, BagError> {
        self.topics
            .get(topic.0)
            .ok_or_else(|| self.fail(format!("unknown topic id {}", topic.0)))
    }

    fn fail(&self, reason: String) -> BagError {
        BagError::Write {
            path: self.final_dir.clone(),
            reason,
        }
    }
}
