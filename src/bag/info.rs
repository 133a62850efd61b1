//! `bag info`: what a bag holds, as `ros2 bag info` lays it out, and as JSON for scripts.

use super::reader::Bag;
use serde::Serialize;
use std::fmt::Write as _;

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BagInfo {
    pub path: String,
    pub files: Vec<FileSummary>,
    pub storage: String,
    pub metadata_version: Option<u32>,
    pub duration_ns: u64,
    pub start_ns: u64,
    pub end_ns: u64,
    pub messages: u64,
    pub topics: Vec<TopicSummary>,
    pub warnings: Vec<String>,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FileSummary {
    pub path: String,
    pub bytes: u64,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TopicSummary {
    pub name: String,
    #[serde(rename = "type")]
    pub type_name: String,
    pub count: u64,
    pub serialization_format: String,
}

impl BagInfo {
    pub fn of(bag: &Bag) -> BagInfo {
        let (start_ns, end_ns) = bag.time_range().unwrap_or((0, 0));
        let files = bag
            .files
            .iter()
            .map(|f| FileSummary {
                // Named relative to the bag directory, or by file name for a bare .mcap.
                path: match f.path.strip_prefix(&bag.path) {
                    Ok(rel) if !rel.as_os_str().is_empty() => rel.display().to_string(),
                    _ => f
                        .path
                        .file_name()
                        .unwrap_or_default()
                        .to_string_lossy()
                        .into_owned(),
                },
                bytes: std::fs::metadata(&f.path).map(|m| m.len()).unwrap_or(0),
            })
            .collect();
        BagInfo {
            path: bag.path.display().to_string(),
            files,
            storage: "mcap".into(),
            metadata_version: bag.metadata.as_ref().map(|m| m.version),
            duration_ns: end_ns - start_ns,
            start_ns,
            end_ns,
            messages: bag.message_count(),
            topics: bag
                .topics
                .iter()
                .map(|t| TopicSummary {
                    name: t.name.clone(),
                    type_name: t.type_name.clone(),
                    count: t.message_count,
                    serialization_format: t.serialization_format.clone(),
                })
                .collect(),
            warnings: bag.warnings.clone(),
        }
    }

    /// The human layout of `ros2 bag info`; times are UTC.
    pub fn to_text(&self) -> String {
        let mut s = String::new();
        let bytes: u64 = self.files.iter().map(|f| f.bytes).sum();
        let names: Vec<&str> = self.files.iter().map(|f| f.path.as_str()).collect();
        let _ = writeln!(
            s,
            "\nFiles:             {}",
            names.join("\n                   ")
        );
        let _ = writeln!(s, "Bag size:          {}", human_bytes(bytes));
        let _ = writeln!(s, "Storage id:        {}", self.storage);
        if let Some(v) = self.metadata_version {
            let _ = writeln!(s, "Metadata version:  {v}");
        }
        let _ = writeln!(s, "Duration:          {}s", seconds(self.duration_ns));
        let _ = writeln!(s, "Start:             {}", stamp(self.start_ns));
        let _ = writeln!(s, "End:               {}", stamp(self.end_ns));
        let _ = writeln!(s, "Messages:          {}", self.messages);
        let mut lead = "Topic information: ";
        if self.topics.is_empty() {
            let _ = writeln!(s, "{lead}");
        }
        let name_width = self.topics.iter().map(|t| t.name.len()).max().unwrap_or(0);
        let type_width = self
            .topics
            .iter()
            .map(|t| t.type_name.len())
            .max()
            .unwrap_or(0);
        let count_width = self
            .topics
            .iter()
            .map(|t| t.count.to_string().len())
            .max()
            .unwrap_or(0);
        for t in &self.topics {
            let _ = writeln!(
                s,
                "{lead}Topic: {:<name_width$} | Type: {:<type_width$} | Count: {:<count_width$} | Serialization Format: {}",
                t.name, t.type_name, t.count, t.serialization_format
            );
            lead = "                   ";
        }
        for w in &self.warnings {
            let _ = writeln!(s, "warning: {w}");
        }
        s
    }
}

fn seconds(ns: u64) -> String {
    format!("{}.{:09}", ns / 1_000_000_000, ns % 1_000_000_000)
}

fn human_bytes(n: u64) -> String {
    const UNITS: [&str; 5] = ["B", "KiB", "MiB", "GiB", "TiB"];
    let mut value = n as f64;
    let mut unit = 0;
    while value >= 1024.0 && unit + 1 < UNITS.len() {
        value /= 1024.0;
        unit += 1;
    }
    if unit == 0 {
        format!("{n} B")
    } else {
        format!("{value:.1} {}", UNITS[unit])
    }
}

/// `Apr  2 2020 22:23:55.112 (1585866235.112)`, as ros2 bag info prints a time, in UTC.
fn stamp(ns: u64) -> String {
    const MONTHS: [&str; 12] = [
        "Jan", "Feb", "Mar", "Apr", "May", "Jun", "Jul", "Aug", "Sep", "Oct", "Nov", "Dec",
    ];
    let secs = ns / 1_000_000_000;
    let millis = (ns % 1_000_000_000) / 1_000_000;
    let (year, month, day) = civil_from_days((secs / 86_400) as i64);
    let tod = secs % 86_400;
    format!(
        "{} {:>2} {year} {:02}:{:02}:{:02}.{millis:03} ({secs}.{millis:03})",
        MONTHS[(month - 1) as usize],
        day,
        tod / 3600,
        (tod / 60) % 60,
        tod % 60
    )
}

/// Days since 1970-01-01 to (year, month 1..=12, day 1..=31) in the proleptic Gregorian calendar.
fn civil_from_days(days: i64) -> (i64, u32, u32) {
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let month = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    let year = yoe + era * 400 + i64::from(month <= 2);
    (year, month, day)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stamps_read_like_ros2_bag_info() {
        assert_eq!(
            stamp(1_585_866_235_112_411_371),
            "Apr  2 2020 22:23:55.112 (1585866235.112)"
        );
        assert_eq!(stamp(0), "Jan  1 1970 00:00:00.000 (0.000)");
        assert_eq!(civil_from_days(19_723), (2024, 1, 1));
        assert_eq!(civil_from_days(11_016), (2000, 2, 29));
    }

    #[test]
    fn sizes_are_human() {
        assert_eq!(human_bytes(900), "900 B");
        assert_eq!(human_bytes(12_880), "12.6 KiB");
    }
}
