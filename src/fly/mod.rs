//! Closed-loop flights end to end: the simulator's drone steered by Air-FAR or by the voxel A*
//! baseline, into a directory holding the bag, Air-FAR's run directory, flight.json (travel
//! distance and time, how it ended) and flight.png (the track from above).

pub mod pilots;
pub mod setup;

use crate::export::png;
use crate::export::scene::{LayerChoice, Scene};
use crate::planner::{Config, Frame, Planner};
use crate::replay::files::{reuse_output_dir, write_atomic};
use crate::replay::run::bag_files;
use crate::replay::timing::Spread;
use crate::replay::{FrameOptions, ReplayError, ReplayOptions, RunSource, Session};
use crate::sim::raycast::Raycaster;
use crate::sim::{fly as fly_sim, Flown, FlyError, Mission, Sensor, SimError, Steer, World};
use pilots::{AirfarPilot, AstarPilot};
use serde::Serialize;
pub use setup::Setup;
use std::path::{Path, PathBuf};

pub const FLIGHT_FORMAT: &str = "airfar-flight 1";
/// The A* pilot's voxel unless asked otherwise, m: coarse enough for a factory-sized grid.
pub const DEFAULT_ASTAR_VOXEL_M: f64 = 0.4;

/// Who steers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum PilotKind {
    Airfar,
    Astar,
}

impl std::fmt::Display for PilotKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            PilotKind::Airfar => "airfar",
            PilotKind::Astar => "astar",
        })
    }
}

impl std::str::FromStr for PilotKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "airfar" => Ok(PilotKind::Airfar),
            "astar" => Ok(PilotKind::Astar),
            _ => Err(format!("unknown pilot `{s}` (expected airfar or astar)")),
        }
    }
}

/// Everything a flight needs.
pub struct Request<'a> {
    pub world: &'a World,
    /// How the user named the world, for the report and messages.
    pub world_name: String,
    pub sensor: &'a Sensor,
    pub sensor_name: String,
    pub mission: Mission,
    pub config: Config,
    pub pilot: PilotKind,
    /// The A* pilot's voxel, m.
    pub astar_voxel_m: f64,
    /// The A* pilot's virtual ceiling, m (None: a slab above the higher of start and goal).
    pub astar_ceiling_m: Option<f64>,
    pub threads: usize,
    pub out: PathBuf,
}

#[derive(Debug, thiserror::Error)]
pub enum FlightError {
    #[error(transparent)]
    Sim(#[from] SimError),
    #[error(transparent)]
    Replay(#[from] ReplayError),
    #[error(transparent)]
    Export(#[from] crate::export::ExportError),
    /// Input the user gave that cannot be used (exit status 2).
    #[error("{0}")]
    Input(String),
}

impl FlightError {
    /// Whether the user's input is at fault (exit status 2).
    pub fn is_bad_input(&self) -> bool {
        match self {
            FlightError::Sim(_) | FlightError::Input(_) => true,
            FlightError::Replay(r) => matches!(r, ReplayError::Input(_) | ReplayError::Bag(_)),
            FlightError::Export(e) => e.is_bad_input(),
        }
    }
}

impl From<FlyError<ReplayError>> for FlightError {
    fn from(e: FlyError<ReplayError>) -> Self {
        match e {
            FlyError::Sim(e) => FlightError::Sim(e),
            FlyError::Pilot(e) => FlightError::Replay(e),
        }
    }
}

/// flight.json.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FlightReport {
    pub format: String,
    pub pilot: PilotKind,
    pub world: String,
    pub sensor: String,
    pub start: [f64; 3],
    pub goal: [f64; 3],
    /// The straight line from start to goal, m: a lower bound of any travel.
    pub straight_m: f64,
    #[serde(flatten)]
    pub flown: Flown,
    /// The pilot's wall time per frame (Air-FAR: update and search; A*: map, check, replan).
    /// The simulated clock does not wait for it.
    pub plan_ms: Spread,
    /// A* only: how often it searched again, and the voxels it expanded in all.
    pub replans: Option<u64>,
    pub expanded: Option<u64>,
}

/// The box the A* pilot's grid covers: the world's, a little wider, but no lower than the
/// planner's ground (unknown space under a floor is not a way) and no higher than a virtual
/// ceiling, as grid planners set one: by default a slab above the higher of start and goal.
/// Without it the A* threads its paths through the gaps of a ceiling seen from afar.
fn astar_box(
    caster: &Raycaster,
    mission: &Mission,
    config: &Config,
    ceiling: Option<f64>,
) -> (nalgebra::Point3<f64>, nalgebra::Point3<f64>) {
    let b = caster.bounds();
    let pad = 2.0;
    let top = ceiling.unwrap_or(mission.start.z.max(mission.goal.z) + config.slab_thickness);
    let bottom = (b.mins.z - pad).max(config.ground_z);
    let lo = nalgebra::Point3::new(b.mins.x - pad, b.mins.y - pad, bottom);
    let hi = nalgebra::Point3::new(b.maxs.x + pad, b.maxs.y + pad, top.min(b.maxs.z + pad));
    (lo, hi)
}

/// Flies the request; `on_frame` hears of every sensor frame and the pilot's answer to it.
pub fn fly(
    request: &Request<'_>,
    caster: &Raycaster,
    mut on_frame: impl FnMut(&Frame, &Steer),
) -> Result<FlightReport, FlightError> {
    let out = &request.out;
    reuse_output_dir(
        out,
        "flight.json",
        "an airfar flight directory",
        &["bag", "run"],
    )?;
    let bag_dir = out.join("bag");
    let run_dir = out.join("run");
    let (flown, plan_ms, replans, expanded) = match request.pilot {
        PilotKind::Airfar => {
            let mut planner = Planner::new(request.config.clone());
            planner.threads = request.threads.max(1);
            let mut pilot = AirfarPilot {
                session: Session::start(&run_dir, planner, &ReplayOptions::default())?,
                plan_ms: Vec::new(),
            };
            let flown = fly_piloted(request, caster, &bag_dir, &mut on_frame, |frame| {
                pilot.steer(frame)
            })?;
            let files: Vec<PathBuf> = crate::bag::Bag::open(&bag_dir)
                .map_err(ReplayError::from)?
                .files
                .iter()
                .map(|f| f.path.clone())
                .collect();
            pilot.session.finish(RunSource {
                bag: bag_dir.display().to_string(),
                bag_files: bag_files(&files)?,
                frames: &FrameOptions::default(),
                resumed_from: None,
                skipped: Default::default(),
            })?;
            (flown, Spread::of(&pilot.plan_ms), None, None)
        }
        PilotKind::Astar => {
            let (lo, hi) = astar_box(
                caster,
                &request.mission,
                &request.config,
                request.astar_ceiling_m,
            );
            let mut pilot = AstarPilot::new(
                lo,
                hi,
                request.astar_voxel_m,
                &request.config,
                request.sensor.elevation_range(),
            )
                .ok_or_else(|| {
                    FlightError::Input(format!(
                        "{}: a {} m voxel grid over the world is too large (expected a coarser --astar-voxel)",
                        request.world_name, request.astar_voxel_m
                    ))
                })?;
            let flown = fly_piloted(request, caster, &bag_dir, &mut on_frame, |frame| {
                Ok(pilot.steer(frame))
            })?;
            (
                flown,
                Spread::of(&pilot.plan_ms),
                Some(pilot.replans),
                Some(pilot.expanded),
            )
        }
    };
    let m = &request.mission;
    let report = FlightReport {
        format: FLIGHT_FORMAT.into(),
        pilot: request.pilot,
        world: request.world_name.clone(),
        sensor: request.sensor_name.clone(),
        start: m.start.into(),
        goal: m.goal.into(),
        straight_m: (m.goal - m.start).norm(),
        flown,
        plan_ms,
        replans,
        expanded,
    };
    let path = out.join("flight.json");
    let text = serde_json::to_string_pretty(&report).unwrap_or_default();
    write_atomic(&path, text.as_bytes()).map_err(|source| ReplayError::Io {
        path: path.clone(),
        source,
    })?;
    write_picture(&report, out)?;
    Ok(report)
}

/// The simulator's closed loop with `steer` answering each frame, and `on_frame` told of it.
fn fly_piloted(
    request: &Request<'_>,
    caster: &Raycaster,
    bag_dir: &Path,
    on_frame: &mut dyn FnMut(&Frame, &Steer),
    mut steer: impl FnMut(&Frame) -> Result<Steer, ReplayError>,
) -> Result<Flown, FlightError> {
    let flown = fly_sim(
        request.world,
        caster,
        request.sensor,
        &request.mission,
        bag_dir,
        |frame| {
            let answer = steer(frame)?;
            on_frame(frame, &answer);
            Ok(answer)
        },
    )?;
    Ok(flown)
}

/// flight.png: Air-FAR's last frame (graph, layers, path) under the track, or for A* the track
/// and its last path alone.
fn write_picture(report: &FlightReport, out: &Path) -> Result<(), FlightError> {
    let run_dir = out.join("run");
    let track: Vec<[f64; 2]> = report
        .flown
        .track
        .iter()
        .map(|t| [t.position[0], t.position[1]])
        .collect();
    let mut scene = match report.pilot {
        PilotKind::Airfar if report.flown.frames > 0 => {
            Scene::of_run(&run_dir, report.flown.frames - 1, LayerChoice::All)?
        }
        _ => Scene::default(),
    };
    scene.title = format!(
        "{} flight, {}: {:.1} m in {:.1} s, {}",
        report.pilot, report.world, report.flown.travel_m, report.flown.time_s, report.flown.ending
    );
    scene.track = track;
    scene.goal = Some([report.goal[0], report.goal[1]]);
    scene.robot = report
        .flown
        .track
        .last()
        .map(|t| [t.position[0], t.position[1]]);
    let bytes = png::render(&scene, 1200)?;
    let path = out.join("flight.png");
    write_atomic(&path, &bytes).map_err(|source| ReplayError::Io {
        path: path.clone(),
        source,
    })?;
    Ok(())
}
