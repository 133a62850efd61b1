//! `airfar export image`: pictures of a run's frames, alone or against a second run.

use super::input::BadInput;
use airfar::export::plot::write_plots;
use airfar::export::scene::{LayerChoice, Scene};
use airfar::export::write_picture;
use airfar::replay::RunFile;
use clap::{Args, Subcommand};
use std::path::PathBuf;

#[derive(Debug, Subcommand)]
pub enum ExportCommand {
    /// A top-down picture of one frame: polygons, graph, paths, robot, goal, legend and scale.
    Image(ImageArgs),
    /// PNG plots over the run: update and search time, graph size, path length per frame.
    Plots(PlotArgs),
    /// A Rerun recording (.rrd) of the run on a `frame` timeline, alone or against a second run.
    Rerun(RerunArgs),
}

#[derive(Debug, Args)]
pub struct RerunArgs {
    /// The run directory (of `airfar replay`).
    run: PathBuf,
    /// A second run: what only the first has is red, only this one green, both grey.
    #[arg(long, value_name = "RUN_B")]
    vs: Option<PathBuf>,
    /// The bag the run replayed, to show its clouds.
    #[arg(long)]
    bag: Option<PathBuf>,
    /// Log every K-th frame (and always the last and the first divergent one).
    #[arg(long, default_value_t = 1, value_name = "K")]
    every: u64,
    /// At most this many points of each cloud.
    #[arg(long, default_value_t = 5000, value_name = "N")]
    cloud_points: usize,
    #[arg(long, default_value_t = 1.0, value_name = "MM")]
    tolerance_mm: f64,
    /// The recording to write, NAME.rrd.
    #[arg(short = 'o', long = "out")]
    out: PathBuf,
}

#[derive(Debug, Args)]
pub struct PlotArgs {
    /// The run directory (of `airfar replay`).
    run: PathBuf,
    /// A second run drawn on the same axes.
    #[arg(long, value_name = "RUN_B")]
    vs: Option<PathBuf>,
    /// The folder to write times.png, vertices.png, edges.png and path_length.png into.
    #[arg(short = 'o', long = "out")]
    out: PathBuf,
}

#[derive(Debug, Args)]
pub struct ImageArgs {
    /// The run directory (of `airfar replay`).
    run: PathBuf,
    /// The frame to draw (default: the run's last).
    #[arg(long)]
    frame: Option<u64>,
    /// A second run: what only the first has is red, only this one green, both grey.
    #[arg(long, value_name = "RUN_B")]
    vs: Option<PathBuf>,
    /// One layer's index, or `all`.
    #[arg(long, default_value = "all", value_parser = parse_layer)]
    layer: LayerChoice,
    /// Picture width, px.
    #[arg(long, default_value_t = 1200)]
    width: u32,
    /// Vertices within this of each other count as the same in a comparison, mm.
    #[arg(long, default_value_t = 1.0, value_name = "MM")]
    tolerance_mm: f64,
    /// The picture to write: NAME.svg or NAME.png.
    #[arg(short = 'o', long = "out")]
    out: PathBuf,
}

fn parse_layer(text: &str) -> Result<LayerChoice, String> {
    if text == "all" {
        return Ok(LayerChoice::All);
    }
    text.parse()
        .map(LayerChoice::Only)
        .map_err(|_| format!("`{text}` is not a layer (expected a layer index such as 2, or all)"))
}

pub fn run(cmd: ExportCommand) -> anyhow::Result<()> {
    match cmd {
        ExportCommand::Image(args) => image(args),
        ExportCommand::Plots(args) => plots(args),
        ExportCommand::Rerun(args) => rerun(args),
    }
}

#[cfg(feature = "rerun")]
fn rerun(args: RerunArgs) -> anyhow::Result<()> {
    use airfar::export::rerun::{export, RerunOptions};
    if args.every == 0 {
        return Err(BadInput("--every 0: expected 1 or more frames".into()).into());
    }
    let options = RerunOptions {
        vs: args.vs.clone(),
        bag: args.bag.clone(),
        every: args.every,
        cloud_points: args.cloud_points,
        tolerance_mm: args.tolerance_mm,
    };
    let recorded = export(&args.run, &options, &args.out)?;
    let divergence = match recorded.first_divergent_frame {
        Some(f) => format!(", first divergent frame {f} marked in the log"),
        None if args.vs.is_some() => ", the runs are identical".into(),
        None => String::new(),
    };
    println!(
        "{}: {} frames, {} entities{divergence}; open it with `rerun {}`",
        args.out.display(),
        recorded.frames,
        recorded.entities.len(),
        args.out.display()
    );
    Ok(())
}

#[cfg(not(feature = "rerun"))]
fn rerun(_: RerunArgs) -> anyhow::Result<()> {
    Err(BadInput(
        "this airfar was built without Rerun support; build it with \
         `cargo build --release --features rerun` (or run `cargo run --release --features rerun -- export rerun ...`)"
            .into(),
    )
    .into())
}

fn plots(args: PlotArgs) -> anyhow::Result<()> {
    let mut runs = vec![("A".to_string(), RunFile::read(&args.run)?)];
    if let Some(b) = &args.vs {
        runs.push(("B".to_string(), RunFile::read(b)?));
    }
    if runs.len() == 1 {
        runs[0].0 = args.run.display().to_string();
    }
    for path in write_plots(&runs, &args.out)? {
        println!("{}", path.display());
    }
    Ok(())
}

fn image(args: ImageArgs) -> anyhow::Result<()> {
    let min = airfar::export::draw::MIN_WIDTH_PX;
    if !(min..=16_384).contains(&args.width) {
        return Err(BadInput(format!(
            "--width {}: expected {min} to 16384 px",
            args.width
        ))
        .into());
    }
    let frame = match args.frame {
        Some(f) => f,
        None => RunFile::read(&args.run)?
            .frames
            .last()
            .map(|f| f.index)
            .ok_or_else(|| BadInput(format!("{}: the run has no frames", args.run.display())))?,
    };
    let scene = match &args.vs {
        None => Scene::of_run(&args.run, frame, args.layer)?,
        Some(b) => Scene::of_runs(&args.run, b, frame, args.layer, args.tolerance_mm)?,
    };
    write_picture(&scene, args.width, &args.out)?;
    println!(
        "{}: frame {frame}, {} vertices, {} edges, {} polygon segments",
        args.out.display(),
        scene.vertices.len(),
        scene.edges.len(),
        scene.polygons.len()
    );
    Ok(())
}
