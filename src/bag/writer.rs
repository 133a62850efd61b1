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

/// Where the bag goes when it is finished.
enum Target {
    /// A rosbag2 directory: built under `tmp_dir`, renamed to `final_dir`.
    Dir {
        final_dir: PathBuf,
        tmp_dir: PathBuf,
        file_name: String,
    },
    /// A bare MCAP file: written to `tmp_path`, renamed to `final_path`.
    File {
        final_path: PathBuf,
        tmp_path: PathBuf,
    },
}

pub struct Writer {
    target: Target,
    mcap: mcap::Writer<BufWriter<File>>,
    topics: Vec<TopicState>,
    time_range: Option<(u64, u64)>,
    count: u64,
}

impl Writer {
    /// Starts a rosbag2 bag that `finish` will place at `dir`, which must not exist yet.
    pub fn create(dir: impl AsRef<Path>) -> Result<Writer, BagError> {
        let final_dir = dir.as_ref().to_path_buf();
        let name = new_name(&final_dir)?;
        let tmp_dir = final_dir.with_file_name(format!(".{name}.airfar-tmp"));
        if tmp_dir.exists() {
            std::fs::remove_dir_all(&tmp_dir).map_err(|e| BagError::io(&tmp_dir, e))?;
        }
        std::fs::create_dir_all(&tmp_dir).map_err(|e| BagError::io(&tmp_dir, e))?;
        let file_name = format!("{name}_0.mcap");
        let mcap = open_mcap(&tmp_dir.join(&file_name))?;
        Ok(Writer::new(
            Target::Dir {
                final_dir,
                tmp_dir,
                file_name,
            },
            mcap,
        ))
    }

    /// Starts a bare `.mcap` file (no metadata.yaml) that `finish` will place at `path`.
    pub fn create_mcap(path: impl AsRef<Path>) -> Result<Writer, BagError> {
        let final_path = path.as_ref().to_path_buf();
        let name = new_name(&final_path)?;
        let tmp_path = final_path.with_file_name(format!(".{name}.airfar-tmp"));
        let mcap = open_mcap(&tmp_path)?;
        Ok(Writer::new(
            Target::File {
                final_path,
                tmp_path,
            },
            mcap,
        ))
    }

    fn new(target: Target, mcap: mcap::Writer<BufWriter<File>>) -> Writer {
        Writer {
            target,
            mcap,
            topics: Vec::new(),
            time_range: None,
            count: 0,
        }
    }

    /// The file being written, for error messages.
    fn mcap_path(&self) -> PathBuf {
        match &self.target {
            Target::Dir {
                tmp_dir, file_name, ..
            } => tmp_dir.join(file_name),
            Target::File { tmp_path, .. } => tmp_path.clone(),
        }
    }

    fn final_path(&self) -> &Path {
        match &self.target {
            Target::Dir { final_dir, .. } => final_dir,
            Target::File { final_path, .. } => final_path,
        }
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
        let path = self.mcap_path();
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
        let payload = msg.encode().map_err(|e| self.fail(e.to_string()))?;
        self.write_raw(topic, log_time_ns, &payload)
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
        let path = self.mcap_path();
        self.mcap
            .write_to_known_channel(&header, cdr)
            .map_err(|e| BagError::mcap(&path, e))
    }

    /// Closes the MCAP file, writes metadata.yaml for a bag directory, and moves the result
    /// to its final name.
    pub fn finish(mut self) -> Result<PathBuf, BagError> {
        let path = self.mcap_path();
        self.mcap.finish().map_err(|e| BagError::mcap(&path, e))?;
        let metadata_yaml = self.metadata_yaml();
        let Writer { target, mcap, .. } = self;
        // Close the file before it (or its directory) is renamed.
        drop(mcap);
        let (from, to) = match target {
            Target::Dir {
                final_dir, tmp_dir, ..
            } => {
                let yaml_path = tmp_dir.join("metadata.yaml");
                std::fs::write(&yaml_path, metadata_yaml)
                    .map_err(|e| BagError::io(&yaml_path, e))?;
                (tmp_dir, final_dir)
            }
            Target::File {
                final_path,
                tmp_path,
            } => (tmp_path, final_path),
        };
        std::fs::rename(&from, &to).map_err(|e| BagError::io(&to, e))?;
        Ok(to)
    }

    fn metadata_yaml(&self) -> String {
        let (start, end) = self.time_range.unwrap_or((0, 0));
        let file_name = match &self.target {
            Target::Dir { file_name, .. } => file_name.clone(),
            Target::File { final_path, .. } => final_path.display().to_string(),
        };
        let metadata = Metadata {
            version: VERSION,
            storage_identifier: "mcap".into(),
            relative_file_paths: vec![file_name.clone()],
            duration_ns: end - start,
            starting_time_ns: start as i64,
            message_count: self.count,
            topics: self.topics.iter().map(|t| t.info.clone()).collect(),
            compression_format: String::new(),
            compression_mode: String::new(),
        };
        let files = [FileInfo {
            path: file_name,
            starting_time_ns: start as i64,
            duration_ns: end - start,
            message_count: self.count,
        }];
        metadata.to_yaml(&files)
    }

    fn topic(&self, topic: TopicId) -> Result<&TopicState, BagError> {
        self.topics
            .get(topic.0)
            .ok_or_else(|| self.fail(format!("unknown topic id {}", topic.0)))
    }

    fn fail(&self, reason: String) -> BagError {
        BagError::Write {
            path: self.final_path().to_path_buf(),
            reason,
        }
    }
}

/// The last component of a path that must not exist yet.
fn new_name(path: &Path) -> Result<String, BagError> {
    let fail = |reason: &str| BagError::Write {
        path: path.to_path_buf(),
        reason: reason.into(),
    };
    if path.exists() {
        return Err(fail("already exists; not overwriting it"));
    }
    path.file_name()
        .and_then(|n| n.to_str())
        .filter(|n| !n.is_empty())
        .map(str::to_string)
        .ok_or_else(|| fail("expected a file or directory name"))
}

fn open_mcap(path: &Path) -> Result<mcap::Writer<BufWriter<File>>, BagError> {
    let file = File::create(path).map_err(|e| BagError::io(path, e))?;
    mcap::WriteOptions::new()
        .profile("ros2")
        .library(concat!("airfar ", env!("CARGO_PKG_VERSION")))
        .compression(Some(mcap::Compression::Zstd))
        // Multi-threaded zstd would make the bytes depend on the machine's core count.
        .compression_threads(0)
        .chunk_size(Some(mcap::WriteOptions::DEFAULT_CHUNK_SIZE))
        .create(BufWriter::new(file))
        .map_err(|e| BagError::mcap(path, e))
}
