//! `airfar fly`: a closed-loop flight through a simulated world, steered by Air-FAR or by the
//! voxel A* baseline, into a directory the replay tools read.

use super::input::{frame_spinner, load_config, parse_point, BadInput};
use airfar::fly::{fly, FlightReport, PilotKind, Request, Setup};
use airfar::sim::closed_loop;
use airfar::sim::dataset::read_manifest;
use airfar::sim::raycast::Raycaster;
use airfar::sim::record::sensor_for;
use airfar::sim::{load_world, read_flight_file, Limits, Mission, SensorKind, SimError, Steer};
use clap::Args;
use std::path::{Path, PathBuf};

#[derive(Debug, Args)]
pub struct FlyArgs {
    /// A dataset of the manifest (garage, factory, deadend, ...: its world, sensor, start and
    /// goal), a world file (YAML) or a scene (garage, factory, lab, deadend, mini).
    world: String,
    /// Where the drone starts, x,y,z in the map frame (default: where the dataset's flight
    /// starts).
    #[arg(long, value_parser = parse_point, allow_hyphen_values = true)]
    start: Option<[f64; 3]>,
    /// Where it is sent, x,y,z (default: where the dataset's flight ends, a place known to be
    /// reachable; its goal may not be).
    #[arg(long, value_parser = parse_point, allow_hyphen_values = true)]
    goal: Option<[f64; 3]>,
    /// The flight directory: bag/ (the rosbag2 bag), run/ (Air-FAR's run directory),
    /// flight.json and flight.png. It must be new, empty or an earlier flight's.
    #[arg(short, long)]
    out: PathBuf,
    /// Who steers: airfar, or astar (the voxel A* on the map seen so far).
    #[arg(long, default_value = "airfar")]
    pilot: PilotKind,
    /// Which sensor (default: the dataset's, else lidar).
    #[arg(long)]
    sensor: Option<SensorKind>,
    /// A flight file whose sensor sections configure the sensor (default: the dataset's).
    #[arg(long)]
    flight: Option<PathBuf>,
    /// Top speed, m/s.
    #[arg(long, default_value_t = closed_loop::DEFAULT_SPEED)]
    speed: f64,
    /// Largest change of velocity, m/s².
    #[arg(long, default_value_t = closed_loop::DEFAULT_ACCEL)]
    accel: f64,
    /// Largest yaw rate, degrees per second.
    #[arg(long, default_value_t = closed_loop::DEFAULT_YAW_RATE_DEG)]
    yaw_rate: f64,
    /// Arrived within this distance of the goal, m.
    #[arg(long, default_value_t = closed_loop::DEFAULT_GOAL_TOLERANCE_M)]
    goal_tolerance: f64,
    /// Simulated seconds before the flight is called off.
    #[arg(long, default_value_t = closed_loop::DEFAULT_MAX_TIME_S)]
    max_time: f64,
    /// Give up after this many simulated seconds without a path.
    #[arg(long, default_value_t = closed_loop::DEFAULT_GIVE_UP_S)]
    give_up: f64,
    /// Stuck when it moved less than 1 m in this many simulated seconds.
    #[arg(long, default_value_t = closed_loop::DEFAULT_STUCK_S)]
    stuck: f64,
    /// Seed of the sensor noise.
    #[arg(long, default_value_t = closed_loop::DEFAULT_SEED)]
    seed: u64,
    /// Planner config (YAML; any key of the defaults).
    #[arg(long)]
    config: Option<PathBuf>,
    /// The A* pilot's voxel, m.
    #[arg(long, default_value_t = airfar::fly::DEFAULT_ASTAR_VOXEL_M)]
    astar_voxel: f64,
    /// The A* pilot's virtual ceiling, m, as grid planners set one (default: the planner's
    /// slab thickness above the higher of start and goal).
    #[arg(long)]
    astar_ceiling: Option<f64>,
    /// Threads for Air-FAR's layers and local graph (any count gives the same flight).
    #[arg(long, default_value_t = 1)]
    threads: usize,
    /// The manifest that names the datasets; recipes are relative to its folder.
    #[arg(long, default_value = "datasets/manifest.toml")]
    manifest: PathBuf,
    /// No progress line.
    #[arg(long, short)]
    quiet: bool,
}

/// The dataset `name` of the manifest, when there is one by that name.
fn dataset(manifest: &Path, name: &str) -> anyhow::Result<Option<Setup>> {
    if !manifest.is_file() {
        return Ok(None);
    }
    let m = read_manifest(manifest)?;
    let base = manifest.parent().unwrap_or(Path::new(""));
    Ok(match m.datasets.iter().find(|d| d.name == name) {
        Some(d) => Some(Setup::of_dataset(base, d)?),
        None => None,
    })
}

pub fn run(args: FlyArgs) -> anyhow::Result<()> {
    let known = dataset(&args.manifest, &args.world)?;
    let route = known.as_ref().map(|s| (s.start(), s.end()));
    let plan = match &args.flight {
        Some(file) => Some(read_flight_file(file)?),
        None => known.as_ref().map(|s| s.plan.clone()),
    };
    let sensor_kind = args
        .sensor
        .or(known.as_ref().map(|s| s.sensor_kind))
        .unwrap_or(SensorKind::Lidar);
    let sensor = match &plan {
        Some(p) => sensor_for(p, sensor_kind),
        None => default_sensor(sensor_kind),
    };
    let (world, world_name) = match known {
        Some(s) => (s.world, s.world_source),
        None => match load_world(&args.world) {
            Ok(world) => (world, args.world.clone()),
            Err(e @ SimError::UnknownScene { .. }) => {
                return Err(
                    BadInput(format!("{e}, or a dataset of {}", args.manifest.display())).into(),
                )
            }
            Err(e) => return Err(e.into()),
        },
    };
    let need = |what: &str| {
        BadInput(format!(
            "--{what} is needed: `{}` is not a dataset of {} (expected --{what} x,y,z)",
            args.world,
            args.manifest.display()
        ))
    };
    let start = match (args.start, route) {
        (Some(s), _) => s.into(),
        (None, Some((start, _))) => start,
        _ => return Err(need("start").into()),
    };
    let goal = match (args.goal, route) {
        (Some(g), _) => g.into(),
        (None, Some((_, end))) => end,
        _ => return Err(need("goal").into()),
    };
    let caster = Raycaster::new(&world).ok_or_else(|| SimError::World {
        path: world_name.clone().into(),
        reason: "has no triangles to see".into(),
    })?;
    let mission = Mission {
        limits: Limits {
            speed: args.speed,
            accel: args.accel,
            yaw_rate: args.yaw_rate.to_radians(),
        },
        goal_tolerance_m: args.goal_tolerance,
        max_time_s: args.max_time,
        give_up_s: args.give_up,
        stuck_s: args.stuck,
        seed: args.seed,
        ..Mission::new(start, goal)
    };
    airfar::sim::closed_loop::check_mission(&mission, &world, Path::new(&world_name))?;
    if let Some(c) = args
        .astar_ceiling
        .filter(|c| !(c.is_finite() && *c > start.z.max(goal.z)))
    {
        return Err(BadInput(format!(
            "--astar-ceiling is {c} (expected a height above both start and goal)"
        ))
        .into());
    }
    if !(args.astar_voxel.is_finite() && args.astar_voxel >= 0.05) {
        return Err(BadInput(format!(
            "--astar-voxel is {} (expected at least 0.05 m)",
            args.astar_voxel
        ))
        .into());
    }
    let request = Request {
        world: &world,
        world_name: args.world.clone(),
        sensor: &sensor,
        sensor_name: sensor_kind.to_string(),
        mission,
        config: load_config(args.config.as_deref())?,
        pilot: args.pilot,
        astar_voxel_m: args.astar_voxel,
        astar_ceiling_m: args.astar_ceiling,
        threads: args.threads,
        out: args.out.clone(),
    };
    let bar = frame_spinner(args.quiet);
    let report = fly(&request, &caster, |frame, steer| {
        bar.set_position(frame.index);
        let to_goal = (goal - frame.robot).norm();
        bar.set_message(match steer {
            Steer::Follow(_) => format!("{to_goal:.1} m to go"),
            Steer::Keep(why) => format!("{to_goal:.1} m to go, keeping the path: {why}"),
            Steer::Hover(why) => format!("{to_goal:.1} m to go, hovering: {why}"),
        });
    })
    .map_err(|e| {
        if e.is_bad_input() {
            anyhow::Error::new(BadInput(e.to_string()))
        } else {
            anyhow::Error::new(e)
        }
    })?;
    bar.finish_and_clear();
    println!("{}", summary(&report, &args.out));
    Ok(())
}

/// A sensor with the defaults of its section.
fn default_sensor(kind: SensorKind) -> airfar::sim::Sensor {
    match kind {
        SensorKind::Lidar => airfar::sim::Sensor::new(&airfar::sim::lidar::LidarConfig::default()),
        SensorKind::Depth => airfar::sim::Sensor::new(&airfar::sim::depth::DepthConfig::default()),
    }
}

fn summary(report: &FlightReport, out: &Path) -> String {
    let f = &report.flown;
    let mut text = format!(
        "{} flight in {}: {} after {:.1} s and {:.1} m ({:.1} m straight), {} frames, {:.1} m from the goal at the end, closest to a surface {:.2} m; planning p50 {:.1} ms, max {:.1} ms per frame",
        report.pilot,
        report.world,
        f.ending,
        f.time_s,
        f.travel_m,
        report.straight_m,
        f.frames,
        f.goal_distance_m,
        f.min_clearance_m,
        report.plan_ms.p50,
        report.plan_ms.max
    );
    if let Some(r) = report.replans {
        text.push_str(&format!(", {r} replans"));
    }
    let d = out.display();
    text.push_str(&format!(
        ".\nWrote {d}/flight.json (the numbers and the track), {d}/flight.png, and the bag {d}/bag"
    ));
    if report.pilot == PilotKind::Airfar {
        text.push_str(&format!(
            " with Air-FAR's run directory {d}/run (`airfar replay {d}/bag -o again` gives the same fingerprints; `airfar diff {d}/run again` says so)"
        ));
    }
    text.push('.');
    text
}
