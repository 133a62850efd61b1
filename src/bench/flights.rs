//! The paper's system-level table on this machine: each scene flown closed loop from its
//! route's start to its end, once by Air-FAR and once by the voxel A* system (`airfar fly`'s
//! defaults), travel distance and time side by side.

use super::BenchError;
use crate::fly::{fly, FlightReport, PilotKind, Request, Setup};
use crate::planner::Config;
use crate::sim::dataset::Dataset;
use crate::sim::raycast::Raycaster;
use crate::sim::{Mission, SimError};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// One closed-loop flight, as the report keeps it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FlightRow {
    pub pilot: String,
    /// `reached`, `gave_up`, `collided`, `stuck` or `timed_out`, and why when not reached.
    pub ending: String,
    pub reason: Option<String>,
    pub travel_m: f64,
    pub time_s: f64,
    pub straight_m: f64,
    pub frames: u64,
    /// The pilot's wall time per frame, ms.
    pub plan_p50_ms: f64,
    pub plan_max_ms: f64,
    /// Where the flight's directory is, relative to the report.
    pub dir: String,
}

impl FlightRow {
    fn of(report: &FlightReport, dir: String) -> FlightRow {
        let ending = serde_json::to_value(&report.flown.ending).unwrap_or_default();
        FlightRow {
            pilot: report.pilot.to_string(),
            ending: ending["ending"].as_str().unwrap_or("").to_string(),
            reason: ending["reason"].as_str().map(str::to_string),
            travel_m: report.flown.travel_m,
            time_s: report.flown.time_s,
            straight_m: report.straight_m,
            frames: report.flown.frames,
            plan_p50_ms: report.plan_ms.p50,
            plan_max_ms: report.plan_ms.max,
            dir,
        }
    }

    pub fn reached(&self) -> bool {
        self.ending == "reached"
    }
}

/// Flies `dataset` with both pilots into `out/flights/<scene>_<pilot>`, keeping each flight's
/// flight.json and flight.png: its bag and run directory, hundreds of megabytes on a big
/// scene, are `airfar fly`'s to make again.
pub fn fly_scene(
    base: &Path,
    dataset: &Dataset,
    config: &Config,
    out: &Path,
    progress: &mut dyn FnMut(String),
) -> Result<Vec<FlightRow>, BenchError> {
    let setup = Setup::of_dataset(base, dataset)?;
    let caster = Raycaster::new(&setup.world).ok_or_else(|| {
        SimError::world(Path::new(&setup.world_source), "has no triangles to see")
    })?;
    let mut rows = Vec::new();
    for pilot in [PilotKind::Airfar, PilotKind::Astar] {
        let name = format!("{}_{pilot}", dataset.name);
        let request = Request {
            world: &setup.world,
            world_name: dataset.name.clone(),
            sensor: &setup.sensor,
            sensor_name: setup.sensor_kind.to_string(),
            mission: Mission::new(setup.start(), setup.end()),
            config: config.clone(),
            pilot,
            astar_voxel_m: crate::fly::DEFAULT_ASTAR_VOXEL_M,
            astar_ceiling_m: None,
            threads: 1,
            out: out.join("flights").join(&name),
        };
        progress(format!("{}: flying closed loop with {pilot}", dataset.name));
        let report = fly(&request, &caster, |_, _| {}).map_err(BenchError::from)?;
        for bulky in ["bag", "run"] {
            let path = request.out.join(bulky);
            if path.exists() {
                std::fs::remove_dir_all(&path).map_err(super::io(&path))?;
            }
        }
        let row = FlightRow::of(&report, format!("flights/{name}"));
        progress(format!(
            "{}: {pilot} {} after {:.1} m and {:.1} s",
            dataset.name, report.flown.ending, row.travel_m, row.time_s
        ));
        rows.push(row);
    }
    Ok(rows)
}
