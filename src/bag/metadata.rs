//! rosbag2's `metadata.yaml`: parsing every version `ros2 bag record` (4 to 9) and rosbags
//! (8, 9) write, checking the file list, and writing version 9 ourselves.

use super::error::BagError;
use serde::Deserialize;
use std::fmt::Write as _;
use std::path::{Component, Path, PathBuf};

/// The newest metadata version we read, and the one we write.
pub const VERSION: u32 = 9;

/// What a bag's metadata.yaml says, reduced to what airfar uses.
#[derive(Debug, Clone, PartialEq)]
pub struct Metadata {
    pub version: u32,
    pub storage_identifier: String,
    pub relative_file_paths: Vec<String>,
    pub duration_ns: u64,
    pub starting_time_ns: i64,
    pub message_count: u64,
    pub topics: Vec<TopicInfo>,
    pub compression_format: String,
    pub compression_mode: String,
}

/// One entry of `topics_with_message_count`.
#[derive(Debug, Clone, PartialEq)]
pub struct TopicInfo {
    pub name: String,
    pub type_name: String,
    pub serialization_format: String,
    /// The QoS profiles as the YAML text rosbag2 stores in MCAP channel metadata.
    pub offered_qos_profiles: String,
    pub message_count: u64,
}

#[derive(Deserialize)]
struct File {
    rosbag2_bagfile_information: Info,
}

#[derive(Deserialize)]
struct Info {
    version: u32,
    storage_identifier: String,
    #[serde(default)]
    relative_file_paths: Vec<String>,
    duration: Nanos,
    starting_time: SinceEpoch,
    message_count: u64,
    #[serde(default)]
    topics_with_message_count: Vec<TopicEntry>,
    #[serde(default)]
    compression_format: Option<String>,
    #[serde(default)]
    compression_mode: Option<String>,
}

#[derive(Deserialize)]
struct Nanos {
    nanoseconds: u64,
}

#[derive(Deserialize)]
struct SinceEpoch {
    nanoseconds_since_epoch: i64,
}

#[derive(Deserialize)]
struct TopicEntry {
    topic_metadata: TopicMetadata,
    message_count: u64,
}

#[derive(Deserialize)]
struct TopicMetadata {
    name: String,
    #[serde(rename = "type")]
    type_name: String,
    serialization_format: String,
    /// Humble writes a YAML string, newer versions a list; keep whichever it is.
    #[serde(default)]
    offered_qos_profiles: Option<serde_yaml::Value>,
}

impl Metadata {
    /// Parses the text of a metadata.yaml found at `path`.
    pub fn parse(path: &Path, text: &str) -> Result<Metadata, BagError> {
        let bad = |reason: String| BagError::Metadata {
            path: path.to_path_buf(),
            reason,
        };
        let file: File = serde_yaml::from_str(text)
            .map_err(|e| bad(format!("not a rosbag2 metadata file: {e}")))?;
        let info = file.rosbag2_bagfile_information;
        if !(1..=VERSION).contains(&info.version) {
            return Err(bad(format!(
                "metadata version {} is not supported (expected 4 to {VERSION})",
                info.version
            )));
        }
        let topics = info
            .topics_with_message_count
            .into_iter()
            .map(|t| TopicInfo {
                name: t.topic_metadata.name,
                type_name: t.topic_metadata.type_name,
                serialization_format: t.topic_metadata.serialization_format,
                offered_qos_profiles: qos_text(t.topic_metadata.offered_qos_profiles),
                message_count: t.message_count,
            })
            .collect();
        Ok(Metadata {
            version: info.version,
            storage_identifier: info.storage_identifier,
            relative_file_paths: info.relative_file_paths,
            duration_ns: info.duration.nanoseconds,
            starting_time_ns: info.starting_time.nanoseconds_since_epoch,
            message_count: info.message_count,
            topics,
            compression_format: info.compression_format.unwrap_or_default(),
            compression_mode: info.compression_mode.unwrap_or_default(),
        })
    }

    /// The storage files, checked: inside `dir`, present, and MCAP without file compression.
    pub fn storage_files(
        &self,
        dir: &Path,
        metadata_path: &Path,
    ) -> Result<Vec<PathBuf>, BagError> {
        let bad = |reason: String| BagError::Metadata {
            path: metadata_path.to_path_buf(),
            reason,
        };
        if self.storage_identifier != "mcap" {
            return Err(BagError::Storage {
                path: metadata_path.to_path_buf(),
                storage: self.storage_identifier.clone(),
            });
        }
        let mode = self.compression_mode.to_ascii_lowercase();
        if !(mode.is_empty() || mode == "none") || !self.compression_format.is_empty() {
            return Err(bad(format!(
                "compression `{}` in mode `{}` is not supported (expected uncompressed files; \
                 MCAP chunk compression is fine)",
                self.compression_format, self.compression_mode
            )));
        }
        if self.relative_file_paths.is_empty() {
            return Err(bad(
                "relative_file_paths is empty (expected the .mcap files)".into(),
            ));
        }
        self.relative_file_paths
            .iter()
            .map(|name| {
                let relative = Path::new(name);
                let inside = relative
                    .components()
                    .all(|c| matches!(c, Component::Normal(_) | Component::CurDir));
                if !inside || name.is_empty() {
                    return Err(bad(format!(
                        "relative_file_paths entry `{name}` leaves the bag directory (refused)"
                    )));
                }
                let file = dir.join(relative);
                if !file.is_file() {
                    return Err(bad(format!(
                        "relative_file_paths names `{name}`, which is not in {}",
                        dir.display()
                    )));
                }
                Ok(file)
            })
            .collect()
    }

    /// The version 9 metadata.yaml text, laid out the same way every time.
    pub fn to_yaml(&self, files: &[FileInfo]) -> String {
        let mut y = String::new();
        let q = quote;
        // Writing to a String cannot fail.
        let _ = writeln!(y, "rosbag2_bagfile_information:");
        let _ = writeln!(y, "  version: {}", self.version);
        let _ = writeln!(y, "  storage_identifier: {}", q(&self.storage_identifier));
        let _ = writeln!(y, "  duration:\n    nanoseconds: {}", self.duration_ns);
        let _ = writeln!(
            y,
            "  starting_time:\n    nanoseconds_since_epoch: {}",
            self.starting_time_ns
        );
        let _ = writeln!(y, "  message_count: {}", self.message_count);
        if self.topics.is_empty() {
            let _ = writeln!(y, "  topics_with_message_count: []");
        } else {
            let _ = writeln!(y, "  topics_with_message_count:");
        }
        for t in &self.topics {
            let _ = writeln!(y, "    - topic_metadata:");
            let _ = writeln!(y, "        name: {}", q(&t.name));
            let _ = writeln!(y, "        type: {}", q(&t.type_name));
            let _ = writeln!(
                y,
                "        serialization_format: {}",
                q(&t.serialization_format)
            );
            write_qos(&mut y, &t.offered_qos_profiles);
            let _ = writeln!(y, "        type_description_hash: \"\"");
            let _ = writeln!(y, "      message_count: {}", t.message_count);
        }
        let _ = writeln!(y, "  compression_format: \"\"");
        let _ = writeln!(y, "  compression_mode: \"\"");
        let _ = writeln!(y, "  relative_file_paths:");
        for f in files {
            let _ = writeln!(y, "    - {}", q(&f.path));
        }
        let _ = writeln!(y, "  files:");
        for f in files {
            let _ = writeln!(y, "    - path: {}", q(&f.path));
            let _ = writeln!(
                y,
                "      starting_time:\n        nanoseconds_since_epoch: {}",
                f.starting_time_ns
            );
            let _ = writeln!(y, "      duration:\n        nanoseconds: {}", f.duration_ns);
            let _ = writeln!(y, "      message_count: {}", f.message_count);
        }
        let _ = writeln!(y, "  custom_data: ~");
        let _ = writeln!(y, "  ros_distro: \"\"");
        y
    }
}

/// Version 9 stores QoS as a YAML list; our QoS text is one, so it is indented in place.
fn write_qos(y: &mut String, qos: &str) {
    if qos.trim().is_empty() {
        y.push_str("        offered_qos_profiles: []\n");
        return;
    }
    y.push_str("        offered_qos_profiles:\n");
    for line in qos.lines() {
        y.push_str("          ");
        y.push_str(line);
        y.push('\n');
    }
}

/// One entry of the `files` list we write.
#[derive(Debug, Clone, PartialEq)]
pub struct FileInfo {
    pub path: String,
    pub starting_time_ns: i64,
    pub duration_ns: u64,
    pub message_count: u64,
}

/// A YAML double-quoted scalar (JSON string syntax is valid YAML).
fn quote(s: &str) -> String {
    serde_json::to_string(s).unwrap_or_else(|_| "\"\"".into())
}

/// QoS as YAML text, whichever way the file stored it.
fn qos_text(value: Option<serde_yaml::Value>) -> String {
    match value {
        None | Some(serde_yaml::Value::Null) => String::new(),
        Some(serde_yaml::Value::String(s)) => s,
        Some(serde_yaml::Value::Sequence(s)) if s.is_empty() => String::new(),
        Some(other) => serde_yaml::to_string(&other).unwrap_or_default(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Metadata, BagError> {
        Metadata::parse(Path::new("bag/metadata.yaml"), text)
    }

    const V9: &str = r#"
rosbag2_bagfile_information:
  version: 9
  storage_identifier: mcap
  duration: {nanoseconds: 5}
  starting_time: {nanoseconds_since_epoch: 100}
  message_count: 3
  topics_with_message_count:
    - topic_metadata:
        name: /state_estimation
        type: nav_msgs/msg/Odometry
        serialization_format: cdr
        offered_qos_profiles:
          - history: keep_last
            depth: 10
        type_description_hash: RIHS01_00
      message_count: 3
  compression_format: ""
  compression_mode: ""
  relative_file_paths: [a_0.mcap]
  custom_data: ~
  ros_distro: rolling
"#;

    #[test]
    fn reads_version_9_with_qos_as_a_list() {
        let m = parse(V9).unwrap();
        assert_eq!(m.version, 9);
        assert_eq!(m.topics[0].name, "/state_estimation");
        assert!(m.topics[0].offered_qos_profiles.contains("keep_last"));
        assert_eq!(m.relative_file_paths, vec!["a_0.mcap"]);
    }

    #[test]
    fn our_own_yaml_parses_back() {
        let m = parse(V9).unwrap();
        let files = [FileInfo {
            path: "a_0.mcap".into(),
            starting_time_ns: 100,
            duration_ns: 5,
            message_count: 3,
        }];
        let back = parse(&m.to_yaml(&files)).unwrap();
        assert_eq!(back.topics[0].type_name, "nav_msgs/msg/Odometry");
        assert_eq!(back.message_count, 3);
        assert_eq!(back.relative_file_paths, m.relative_file_paths);
    }

    #[test]
    fn files_that_escape_the_bag_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        for bad in ["../x.mcap", "/etc/passwd", "a/../../x.mcap"] {
            let mut m = parse(V9).unwrap();
            m.relative_file_paths = vec![bad.into()];
            let err = m
                .storage_files(dir.path(), Path::new("m.yaml"))
                .unwrap_err();
            assert!(
                err.to_string().contains("leaves the bag directory"),
                "{err}"
            );
        }
        let m = parse(V9).unwrap();
        let err = m
            .storage_files(dir.path(), Path::new("m.yaml"))
            .unwrap_err();
        assert!(err.to_string().contains("names `a_0.mcap`"), "{err}");
    }

    #[test]
    fn broken_metadata_names_the_problem() {
        let err = parse("rosbag2_bagfile_information: {version: 9}").unwrap_err();
        assert!(err
            .to_string()
            .starts_with("bag/metadata.yaml: not a rosbag2 metadata file"));
        let err = parse(&V9.replace("version: 9", "version: 12")).unwrap_err();
        assert!(err.to_string().contains("version 12 is not supported"));
    }
}
