//! A golden summary: a header naming what was replayed (bag, config, version, chosen frames),
//! then one line per frame with its fingerprint, counts and path lengths in millimetres.

use crate::planner::fingerprint::millimetres;
use crate::planner::Config;
use crate::replay::{RunFile, RunFrame};
use serde::Serialize;
use sha2::{Digest, Sha256};
use std::fmt::Write as _;

pub const FORMAT: &str = "airfar-golden 1";
const COLUMNS: &str = "# frame stamp_ns fingerprint vertices edges path_initial_mm path_mm outcome";

/// What the planner did at one frame, as a golden records it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct FrameLine {
    pub frame: u64,
    pub stamp_ns: u64,
    pub fingerprint: String,
    pub vertices: u64,
    pub edges: u64,
    pub path_initial_mm: i64,
    pub path_mm: i64,
    /// The search's outcome (`found`, `disconnected`, ...), `-` without a goal.
    pub outcome: String,
}

impl FrameLine {
    pub fn of(frame: &RunFrame) -> FrameLine {
        let outcome = frame
            .outcome
            .and_then(|o| serde_json::to_value(o).ok())
            .and_then(|v| v.as_str().map(str::to_string))
            .unwrap_or_else(|| "-".into());
        FrameLine {
            frame: frame.index,
            stamp_ns: frame.stamp_ns,
            fingerprint: frame.fingerprint.clone(),
            vertices: frame.vertices as u64,
            edges: frame.edges as u64,
            path_initial_mm: millimetres(frame.path_len_initial_m),
            path_mm: millimetres(frame.path_len_m),
            outcome,
        }
    }

    /// Whether the planner decided the same at both: everything but the stamp, which says when
    /// the frame was, not what became of it.
    pub fn same_result(&self, other: &FrameLine) -> bool {
        FrameLine {
            stamp_ns: other.stamp_ns,
            ..self.clone()
        } == *other
    }
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Header {
    pub dataset: String,
    /// The sha256 of each of the bag's files, comma-separated.
    pub bag_sha256: String,
    pub config_hash: String,
    pub airfar_version: String,
    /// The frames whose canonical snapshots sit beside the summary.
    pub snapshots: Vec<u64>,
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Summary {
    pub header: Header,
    pub frames: Vec<FrameLine>,
}

/// A short, stable hash of every planner parameter: the first 16 hex digits of the sha256 of
/// the config as JSON, fields in declaration order.
pub fn config_hash(config: &Config) -> String {
    let json = serde_json::to_string(config).unwrap_or_default();
    let digest = format!("{:x}", Sha256::digest(json.as_bytes()));
    digest[..16].to_string()
}

impl Summary {
    pub fn of_run(dataset: &str, run: &RunFile, snapshots: Vec<u64>) -> Summary {
        let bag_sha256 = run
            .bag_files
            .iter()
            .map(|f| f.sha256.as_str())
            .collect::<Vec<_>>()
            .join(",");
        Summary {
            header: Header {
                dataset: dataset.to_string(),
                bag_sha256,
                config_hash: config_hash(&run.config),
                airfar_version: run.airfar_version.clone(),
                snapshots,
            },
            frames: run.frames.iter().map(FrameLine::of).collect(),
        }
    }

    pub fn to_text(&self) -> String {
        let h = &self.header;
        let mut s = String::new();
        let _ = writeln!(s, "{FORMAT}");
        let _ = writeln!(s, "dataset {}", h.dataset);
        let _ = writeln!(s, "bag_sha256 {}", h.bag_sha256);
        let _ = writeln!(s, "config_hash {}", h.config_hash);
        let _ = writeln!(s, "airfar_version {}", h.airfar_version);
        let frames: Vec<String> = h.snapshots.iter().map(u64::to_string).collect();
        let _ = writeln!(s, "snapshots {}", frames.join(" "));
        let _ = writeln!(s, "{COLUMNS}");
        for f in &self.frames {
            let _ = writeln!(
                s,
                "{} {} {} {} {} {} {} {}",
                f.frame,
                f.stamp_ns,
                f.fingerprint,
                f.vertices,
                f.edges,
                f.path_initial_mm,
                f.path_mm,
                f.outcome
            );
        }
        s
    }

    /// Parses `to_text`'s output; the error names the line and what it expected.
    pub fn parse(text: &str) -> Result<Summary, String> {
        let mut lines = text.lines().enumerate();
        match lines.next() {
            Some((_, l)) if l.trim() == FORMAT => {}
            _ => return Err(format!("line 1: expected `{FORMAT}`")),
        }
        let mut header = Header {
            dataset: String::new(),
            bag_sha256: String::new(),
            config_hash: String::new(),
            airfar_version: String::new(),
            snapshots: Vec::new(),
        };
        let mut frames = Vec::new();
        for (i, line) in lines {
            let bad = |what: &str| format!("line {}: expected {what}, got `{line}`", i + 1);
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let (key, rest) = line.split_once(' ').unwrap_or((line, ""));
            let rest = rest.trim().to_string();
            match key {
                "dataset" => header.dataset = rest,
                "bag_sha256" => header.bag_sha256 = rest,
                "config_hash" => header.config_hash = rest,
                "airfar_version" => header.airfar_version = rest,
                "snapshots" => {
                    header.snapshots = rest
                        .split_whitespace()
                        .map(|f| f.parse::<u64>().map_err(|_| bad("snapshots FRAME ...")))
                        .collect::<Result<_, _>>()?;
                }
                _ => frames.push(parse_frame(line).ok_or_else(|| bad(&COLUMNS[2..]))?),
            }
        }
        Ok(Summary { header, frames })
    }
}

fn parse_frame(line: &str) -> Option<FrameLine> {
    let f: Vec<&str> = line.split_whitespace().collect();
    if f.len() != 8 || f[2].len() != 16 || !f[2].bytes().all(|b| b.is_ascii_hexdigit()) {
        return None;
    }
    Some(FrameLine {
        frame: f[0].parse().ok()?,
        stamp_ns: f[1].parse().ok()?,
        fingerprint: f[2].to_string(),
        vertices: f[3].parse().ok()?,
        edges: f[4].parse().ok()?,
        path_initial_mm: f[5].parse().ok()?,
        path_mm: f[6].parse().ok()?,
        outcome: f[7].to_string(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(frame: u64, fingerprint: &str) -> FrameLine {
        FrameLine {
            frame,
            stamp_ns: 1_000 + frame,
            fingerprint: fingerprint.into(),
            vertices: 12,
            edges: 40,
            path_initial_mm: 31_410,
            path_mm: 31_360,
            outcome: "found".into(),
        }
    }

    #[test]
    fn text_round_trips_and_errors_name_the_line() {
        let s = Summary {
            header: Header {
                dataset: "garage_mini".into(),
                bag_sha256: "ab12".into(),
                config_hash: "0123456789abcdef".into(),
                airfar_version: "0.1.0".into(),
                snapshots: vec![19, 39],
            },
            frames: vec![line(0, "7c43005265b3f3f5"), line(1, "0000000000000001")],
        };
        assert_eq!(Summary::parse(&s.to_text()).unwrap(), s);
        let broken = s.to_text().replace("0000000000000001", "xyz");
        let err = Summary::parse(&broken).unwrap_err();
        assert!(err.starts_with("line 9: expected frame stamp_ns"), "{err}");
    }

    #[test]
    fn the_stamp_is_not_part_of_the_result() {
        let a = line(3, "7c43005265b3f3f5");
        let later = FrameLine {
            stamp_ns: 5,
            ..a.clone()
        };
        assert!(a.same_result(&later));
        let longer = FrameLine {
            path_mm: a.path_mm + 1,
            ..a.clone()
        };
        assert!(!a.same_result(&longer));
    }

    #[test]
    fn config_hash_follows_every_parameter() {
        let base = Config::default();
        let wider = Config {
            match_radius: base.match_radius * 1.05,
            ..base.clone()
        };
        assert_eq!(config_hash(&base), config_hash(&Config::default()));
        assert_ne!(config_hash(&base), config_hash(&wider));
        assert_eq!(config_hash(&base).len(), 16);
    }
}
