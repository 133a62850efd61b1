//! What a bench run measured, as data: per scene the update times and the queries, the machine
//! it ran on, and the targets met or missed; written as `report.json` and `report.md`.

use super::mapping::Mapped;
use super::queries::{Measured, QueryResult};
use super::targets::{self, TargetCheck};
use super::{io, tables, BenchError, Options, Spread};
use crate::replay::files::write_atomic;
use crate::sim::dataset::Dataset;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The machine the numbers come from, as far as Linux tells.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Machine {
    pub cpu: String,
    pub cores: usize,
    pub memory_gib: f64,
    pub os: String,
}

impl Machine {
    pub fn this() -> Machine {
        let read = |path: &str| std::fs::read_to_string(path).unwrap_or_default();
        let cpuinfo = read("/proc/cpuinfo");
        let field = |text: &str, key: &str| {
            text.lines()
                .find(|l| l.split(':').next().is_some_and(|k| k.trim() == key))
                .and_then(|l| l.split_once(':'))
                .map(|(_, v)| v.trim().trim_matches('"').to_string())
        };
        let memory_kib: f64 = field(&read("/proc/meminfo"), "MemTotal")
            .and_then(|v| v.trim_end_matches("kB").trim().parse().ok())
            .unwrap_or(f64::NAN);
        let os_release = read("/etc/os-release").replace('=', ":");
        Machine {
            cpu: field(&cpuinfo, "model name").unwrap_or_else(|| std::env::consts::ARCH.into()),
            cores: std::thread::available_parallelism().map_or(1, |n| n.get()),
            memory_gib: memory_kib / (1024.0 * 1024.0),
            os: field(&os_release, "PRETTY_NAME").unwrap_or_else(|| std::env::consts::OS.into()),
        }
    }
}

/// One scene: its mapping flight's update times and its queries.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SceneReport {
    pub scene: String,
    pub about: String,
    pub sensor: String,
    pub frames: usize,
    /// The global graph after the mapping flight.
    pub vertices: usize,
    pub edges: usize,
    pub update: Spread,
    /// Each frame's update, ms, in frame order.
    pub update_ms: Vec<f64>,
    pub gt_voxel_m: f64,
    pub queries: Vec<QueryResult>,
    /// OMPL's version, when the peers ran.
    pub ompl_version: Option<String>,
    /// The closed-loop flights from the route's start to its end, when flown.
    #[serde(default)]
    pub flights: Vec<super::flights::FlightRow>,
}

impl SceneReport {
    pub fn new(
        dataset: &Dataset,
        mapped: &Mapped,
        measured: Measured,
        ompl_version: Option<String>,
    ) -> SceneReport {
        SceneReport {
            scene: dataset.name.clone(),
            about: dataset.about.clone(),
            sensor: dataset.recipe.sensor.to_string(),
            frames: mapped.update_ms.len(),
            vertices: mapped.planner.graph.vertices.len(),
            edges: mapped.planner.graph.edges.len(),
            update: Spread::of(&mapped.update_ms),
            update_ms: mapped.update_ms.clone(),
            gt_voxel_m: measured.gt_voxel_m,
            queries: measured.queries,
            ompl_version,
            flights: Vec::new(),
        }
    }

    /// The long flight of the paper's search tables, when the route allowed one.
    pub fn longest(&self) -> Option<&QueryResult> {
        self.queries.iter().find(|q| q.longest)
    }
}

/// How the run was asked for.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    pub queries: usize,
    pub seed: u64,
    pub repeat: usize,
    /// The planner's threads: one, as the paper's targets are for one.
    pub threads: usize,
    /// OMPL planners and each run's budget, s; empty when left out.
    pub peers: Vec<String>,
    pub peer_budget_s: Option<f64>,
}

impl Settings {
    pub fn of(options: &Options) -> Settings {
        Settings {
            queries: options.queries,
            seed: options.seed,
            repeat: options.repeat,
            threads: 1,
            peers: options
                .peers
                .as_ref()
                .map_or_else(Vec::new, |p| p.planners.clone()),
            peer_budget_s: options.peers.as_ref().map(|p| p.budget_s),
        }
    }
}

/// A whole bench run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Report {
    pub airfar_version: String,
    /// UTC, YYYY-MM-DD.
    pub date: String,
    pub machine: Machine,
    pub settings: Settings,
    pub scenes: Vec<SceneReport>,
    pub targets: Vec<TargetCheck>,
}

impl Report {
    pub fn new(
        date: String,
        machine: Machine,
        settings: Settings,
        scenes: Vec<SceneReport>,
    ) -> Report {
        let targets = scenes.iter().flat_map(targets::check).collect();
        Report {
            airfar_version: env!("CARGO_PKG_VERSION").to_string(),
            date,
            machine,
            settings,
            scenes,
            targets,
        }
    }

    /// Writes `report.json` and `report.md` into `dir`; returns them.
    pub fn write(&self, dir: &Path) -> Result<Vec<PathBuf>, BenchError> {
        let json_path = dir.join("report.json");
        let json = serde_json::to_string_pretty(self).expect("a report is plain data");
        write_atomic(&json_path, format!("{json}\n").as_bytes()).map_err(io(&json_path))?;
        let md_path = dir.join("report.md");
        write_atomic(&md_path, tables::markdown(self).as_bytes()).map_err(io(&md_path))?;
        Ok(vec![md_path, json_path])
    }
}

/// Today's date, UTC, from the system clock: the shell may read it, the planner never does.
pub fn today_utc() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    civil_date(secs / 86_400)
}

/// Days since 1970-01-01 as a proleptic Gregorian YYYY-MM-DD.
fn civil_date(days: u64) -> String {
    // Count from 0000-03-01 so that leap days fall at the end of each 400-year era's years.
    let z = days + 719_468;
    let era = z / 146_097;
    let day_of_era = z % 146_097;
    let year_of_era =
        (day_of_era - day_of_era / 1_460 + day_of_era / 36_524 - day_of_era / 146_096) / 365;
    let day_of_year = day_of_era - (365 * year_of_era + year_of_era / 4 - year_of_era / 100);
    let month_from_march = (5 * day_of_year + 2) / 153;
    let day = day_of_year - (153 * month_from_march + 2) / 5 + 1;
    let month = if month_from_march < 10 {
        month_from_march + 3
    } else {
        month_from_march - 9
    };
    let year = year_of_era + era * 400 + u64::from(month <= 2);
    format!("{year:04}-{month:02}-{day:02}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dates_from_days() {
        assert_eq!(civil_date(0), "1970-01-01");
        assert_eq!(civil_date(59), "1970-03-01");
        assert_eq!(civil_date(11_016), "2000-02-29");
        assert_eq!(civil_date(20_809), "2026-12-22");
    }

    #[test]
    fn spread_of_times() {
        let s = Spread::of(&[4.0, 1.0, 3.0, 2.0, f64::NAN, 10.0]);
        assert_eq!((s.count, s.p50, s.max, s.mean), (5, 3.0, 10.0, 4.0));
        assert_eq!(s.p90, 10.0);
        assert!(Spread::of(&[]).p50.is_nan());
    }
}
