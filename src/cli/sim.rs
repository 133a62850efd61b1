//! `airfar sim`: fly a flight through a world and write the bag, or write the world mesh.

use airfar::sim::raycast::Raycaster;
use airfar::sim::record::{record, sensor_for};
use airfar::sim::{load_world, read_flight_file, write_ply, SensorKind, SimError};
use clap::Args;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct SimArgs {
    /// A world file (YAML) or a scene: garage, factory, lab, deadend, mini.
    world: String,
    /// The flight file (YAML: speed, waypoints, goal, sensor sections).
    #[arg(long, required_unless_present = "world_only")]
    flight: Option<PathBuf>,
    /// The bag directory to create (it must not exist), or the .ply file with --world-only.
    #[arg(short, long)]
    output: PathBuf,
    /// Which sensor of the flight file to record.
    #[arg(long, default_value = "lidar")]
    sensor: SensorKind,
    /// Seed of the sensor noise.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Write the world as a triangle mesh (binary PLY) instead of flying.
    #[arg(long)]
    world_only: bool,
}

pub fn run(args: SimArgs) -> anyhow::Result<()> {
    let world = load_world(&args.world)?;
    if args.world_only {
        let mesh = world.mesh();
        write_ply(&args.output, &mesh)?;
        println!(
            "wrote {}: {} solids, {} triangles",
            args.output.display(),
            world.solids.len(),
            mesh.triangle_count()
        );
        return Ok(());
    }
    let Some(flight) = args.flight else {
        anyhow::bail!("--flight is required unless --world-only is given");
    };
    let plan = read_flight_file(&flight)?;
    let caster = Raycaster::new(&world).ok_or_else(|| SimError::World {
        path: args.world.clone().into(),
        reason: "has no triangles to see".into(),
    })?;
    let sensor = sensor_for(&plan, args.sensor);
    let done = record(&plan, &world, &caster, &sensor, args.seed, &args.output)?;
    println!(
        "wrote {}: {} {} frames ({} points), {} odometry, {} goal, {:.2} s",
        done.bag.display(),
        done.frames,
        args.sensor,
        done.points,
        done.odometry,
        if done.goal { "a" } else { "no" },
        done.duration_ns as f64 * 1e-9
    );
    Ok(())
}
