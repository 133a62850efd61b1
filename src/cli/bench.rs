//! `airfar bench`: the paper's update-time, search-time and path-quality tables measured on
//! this machine for the simulated scenes, peers included, into a report directory.

use super::dataset::Place;
use super::golden::bag_of;
use super::input::{load_config, BadInput};
use airfar::bench::report::{today_utc, Machine, Report, Settings};
use airfar::bench::{bench_scene, plots, Options, PeerOptions};
use airfar::replay::files::reuse_output_dir;
use airfar::sim::dataset::read_manifest;
use clap::{Args, ValueEnum};
use std::path::{Path, PathBuf};

/// The scenes of the paper's tables; `all` is every one of them.
const SCENES: [&str; 4] = ["garage", "factory", "lab", "deadend"];

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Peers {
    /// RRT* and BIT* through OMPL's Python bindings (`tools/ompl_peers.py`).
    Ompl,
    /// Ours and the voxel A* only.
    None,
}

#[derive(Debug, Args)]
pub struct BenchArgs {
    /// A scene (garage, factory, lab, deadend), `all`, or any dataset of the manifest
    /// (garage_mini for a quick run); repeat for several.
    #[arg(long = "scene", default_value = "all")]
    scenes: Vec<String>,
    /// Seeded start/goal queries a scene, besides the longest flight along the route.
    #[arg(long, default_value_t = 20)]
    queries: usize,
    /// Seeds the queries' draw and the peers' sampling.
    #[arg(long, default_value_t = 7)]
    seed: u64,
    /// Runs of each of our searches; the median time is kept.
    #[arg(long, default_value_t = 5)]
    repeat: usize,
    #[arg(long, value_enum, default_value_t = Peers::Ompl)]
    peers: Peers,
    /// A Python with the `ompl` package (default: $AIRFAR_PYTHON, else .venv/bin/python).
    #[arg(long)]
    python: Option<PathBuf>,
    /// Each peer run's time limit, s.
    #[arg(long, default_value_t = 5.0)]
    peer_budget_s: f64,
    /// Leave out the closed-loop flights (the system-level table): each scene is otherwise
    /// flown by Air-FAR and by the voxel A* from its route's start to its end, into DIR/flights.
    #[arg(long)]
    no_flights: bool,
    /// Planner config (YAML; any key of the defaults).
    #[arg(long)]
    config: Option<PathBuf>,
    /// The manifest; recipes are relative to its folder.
    #[arg(long, default_value = "datasets/manifest.toml")]
    manifest: PathBuf,
    /// Where the bags are (default: the manifest's folder); missing ones are built there.
    #[arg(long)]
    bags: Option<PathBuf>,
    /// Lay out the tables and charts again from a report.json (of this or an earlier run)
    /// instead of measuring.
    #[arg(long, value_name = "REPORT_JSON")]
    from_json: Option<PathBuf>,
    /// The report directory: report.md, report.json and the PNG charts.
    #[arg(short, long)]
    out: PathBuf,
}

pub fn run(args: BenchArgs) -> anyhow::Result<()> {
    if let Some(json) = &args.from_json {
        let text = std::fs::read_to_string(json)
            .map_err(|e| BadInput(format!("{}: {e}", json.display())))?;
        let old: Report = serde_json::from_str(&text).map_err(|e| {
            BadInput(format!(
                "{}: not a report.json of airfar bench: {e}",
                json.display()
            ))
        })?;
        // The targets are checked again, by this version's rules.
        let report = Report::new(old.date, old.machine, old.settings, old.scenes);
        report_dir(&args.out)?;
        return write_report(&report, &args.out);
    }
    if args.repeat == 0 || !(args.peer_budget_s > 0.0 && args.peer_budget_s.is_finite()) {
        return Err(BadInput(format!(
            "--repeat {} --peer-budget-s {}: expected at least one run and a positive budget",
            args.repeat, args.peer_budget_s
        ))
        .into());
    }
    let place = Place::new(args.manifest.clone(), args.bags.clone());
    let manifest = read_manifest(&place.manifest)?;
    let names: Vec<String> = args
        .scenes
        .iter()
        .flat_map(|s| match s.as_str() {
            "all" => SCENES.iter().map(|s| s.to_string()).collect(),
            _ => vec![s.clone()],
        })
        .collect();
    let datasets = manifest.select(&place.manifest, &names)?;
    let options = Options {
        flights: (!args.no_flights).then(|| args.out.clone()),
        config: load_config(args.config.as_deref())?,
        queries: args.queries,
        seed: args.seed,
        repeat: args.repeat,
        peers: match args.peers {
            Peers::None => None,
            Peers::Ompl => Some(PeerOptions {
                python: args.python.clone().unwrap_or_else(default_python),
                script: tools_dir(&place).join("ompl_peers.py"),
                planners: vec!["RRTstar".into(), "BITstar".into()],
                budget_s: args.peer_budget_s,
                seed: args.seed,
            }),
        },
    };
    if let Some(peers) = &options.peers {
        if !peers.script.is_file() {
            return Err(BadInput(format!(
                "{}: the peers' script is not there (run from the repository, or --peers none)",
                peers.script.display()
            ))
            .into());
        }
        let version = airfar::bench::peers::check(peers)?;
        eprintln!("peers: OMPL {version} through {}", peers.python.display());
    }
    // Refused before measuring, not after twenty minutes of it.
    report_dir(&args.out)?;
    let scratch = args.out.join("grids");
    let mut scenes = Vec::new();
    for dataset in datasets {
        let (bag_dir, note) = bag_of(&place, dataset)?;
        if let Some(note) = note {
            eprintln!("warning: {note}");
        }
        let scene = bench_scene(
            place.base(),
            dataset,
            &bag_dir,
            &options,
            &scratch,
            &mut |line| eprintln!("{line}"),
        )?;
        scenes.push(scene);
    }
    // The grids are the peers' input, large and made again by every run.
    if scratch.exists() {
        std::fs::remove_dir_all(&scratch)
            .map_err(|e| anyhow::anyhow!("{}: {e}", scratch.display()))?;
    }
    let report = Report::new(today_utc(), Machine::this(), Settings::of(&options), scenes);
    write_report(&report, &args.out)
}

/// Makes `out` ready for a report: new, empty, or an earlier report (the run removes its
/// `grids/` scratch there, so a directory of anything else is refused).
fn report_dir(out: &Path) -> anyhow::Result<()> {
    reuse_output_dir(out, "report.json", "an airfar bench report directory", &[])?;
    Ok(())
}

/// Writes the report into `out`, which `report_dir` made ready.
fn write_report(report: &Report, out: &Path) -> anyhow::Result<()> {
    let mut written = report.write(out)?;
    written.extend(plots::write_plots(report, out)?);
    print_targets(report);
    println!(
        "wrote {}",
        written
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", ")
    );
    Ok(())
}

fn print_targets(report: &Report) {
    for t in &report.targets {
        println!(
            "{:<12} {:<42} {:>8}  {}  {}",
            t.scene,
            t.what,
            t.target,
            if t.met { "met  " } else { "SHORT" },
            t.measured
        );
    }
}

fn default_python() -> PathBuf {
    std::env::var_os("AIRFAR_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(".venv/bin/python"))
}

/// `tools/` beside the manifest's `datasets/`.
fn tools_dir(place: &Place) -> PathBuf {
    place.base().parent().unwrap_or(Path::new("")).join("tools")
}
