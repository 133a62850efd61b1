//! `airfar golden check|update|review`: every dataset of the manifest replayed and compared
//! with its golden folder; candidates accepted at once or walked one by one.

use super::dataset::Place;
use super::input::{load_config, BadInput};
use airfar::export::scene::{FrameView, LayerChoice, Scene};
use airfar::export::write_picture;
use airfar::replay::canonical::Snapshot;
use airfar::sim::dataset::{build, read_manifest, status, Dataset, Status};
use airfar::snapshot::golden::{
    accept, check, compare_goldens, default_snapshot_frames, pending, reject, CheckOptions, Golden,
    Verdict, PICTURE,
};
use airfar::snapshot::report::render;
use clap::{Args, Subcommand};
use std::io::BufRead;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Debug, Subcommand)]
pub enum GoldenCommand {
    /// Replay datasets (all by default) and compare each with golden/<dataset>; what differs
    /// is reported and the candidate written beside the golden as *.new (exit status 1).
    Check {
        /// Dataset names; all of the manifest's when none are given.
        names: Vec<String>,
        #[command(flatten)]
        place: GoldenPlace,
        /// Planner config (YAML) to replay with instead of the defaults.
        #[arg(long)]
        config: Option<PathBuf>,
        /// Vertices that moved less than this are not listed as moved, mm.
        #[arg(long, default_value_t = 1.0, value_name = "MM")]
        tolerance_mm: f64,
        /// Threads the planner works on (default: one a core, at most 8).
        #[arg(long)]
        threads: Option<usize>,
    },
    /// Accept the pending candidates (*.new) of these datasets (all by default).
    Update {
        names: Vec<String>,
        #[command(flatten)]
        place: GoldenPlace,
    },
    /// Walk the pending candidates one by one: accept, reject or skip (answers from stdin).
    Review {
        #[command(flatten)]
        place: GoldenPlace,
        #[arg(long, default_value_t = 1.0, value_name = "MM")]
        tolerance_mm: f64,
    },
}

#[derive(Debug, Args)]
pub struct GoldenPlace {
    #[command(flatten)]
    datasets: Place,
    /// The folder of golden folders, one per dataset.
    #[arg(long, default_value = "golden")]
    golden: PathBuf,
}

pub fn run(cmd: GoldenCommand) -> anyhow::Result<ExitCode> {
    match cmd {
        GoldenCommand::Check {
            names,
            place,
            config,
            tolerance_mm,
            threads,
        } => {
            if !(tolerance_mm.is_finite() && tolerance_mm >= 0.0) {
                return Err(BadInput(format!(
                    "--tolerance-mm {tolerance_mm}: expected a distance of 0 mm or more"
                ))
                .into());
            }
            let options = CheckOptions {
                config: load_config(config.as_deref())?,
                tolerance_mm,
                threads: threads
                    .unwrap_or_else(|| {
                        std::thread::available_parallelism().map_or(1, |n| n.get().min(8))
                    })
                    .max(1),
                new_snapshot_frames: Vec::new(),
                scratch: std::env::temp_dir(),
            };
            check_all(&place, &names, &options)
        }
        GoldenCommand::Update { names, place } => update(&place, &names),
        GoldenCommand::Review {
            place,
            tolerance_mm,
        } => review(&place, tolerance_mm, &mut std::io::stdin().lock()),
    }
}

fn selected(place: &GoldenPlace, names: &[String]) -> anyhow::Result<Vec<Dataset>> {
    let manifest_path = &place.datasets.manifest;
    let manifest = read_manifest(manifest_path)?;
    Ok(manifest
        .select(manifest_path, names)?
        .into_iter()
        .cloned()
        .collect())
}

/// The dataset's bag, built from its recipe first when it is not there.
pub(super) fn bag_of(
    place: &Place,
    dataset: &Dataset,
) -> anyhow::Result<(PathBuf, Option<String>)> {
    let dir = place.out().join(&dataset.name);
    let note = match status(dataset, place.out())? {
        Status::Matches | Status::Unrecorded => None,
        Status::Differs { sha256 } => Some(format!(
            "{}: the bag's sha256 {sha256} is not the manifest's {} (rebuild it with `airfar dataset build {}`)",
            dir.display(),
            dataset.sha256,
            dataset.name
        )),
        Status::Missing => {
            eprintln!(
                "{}: not built yet; building it from its recipe ({} frames)",
                dir.display(),
                dataset.frames
            );
            let built = build(place.base(), dataset, place.out())?;
            (built.sha256 != dataset.sha256).then(|| {
                format!(
                    "{}: built with sha256 {}, not the manifest's {}",
                    dir.display(),
                    built.sha256,
                    dataset.sha256
                )
            })
        }
    };
    Ok((dir, note))
}

fn list(paths: &[PathBuf]) -> String {
    let names: Vec<String> = paths.iter().map(|p| p.display().to_string()).collect();
    names.join(", ")
}

fn indent(text: &str) -> String {
    text.lines().map(|l| format!("  {l}\n")).collect()
}

fn check_all(
    place: &GoldenPlace,
    names: &[String],
    options: &CheckOptions,
) -> anyhow::Result<ExitCode> {
    let datasets = selected(place, names)?;
    let (mut same, mut differ, mut new) = (0, 0, 0);
    for dataset in &datasets {
        let (bag, bag_note) = bag_of(&place.datasets, dataset)?;
        let dir = place.golden.join(&dataset.name);
        let options = CheckOptions {
            new_snapshot_frames: default_snapshot_frames(dataset.frames),
            ..options.clone()
        };
        let checked = check(&dataset.name, &bag, &dir, &options)?;
        let head = match &checked.verdict {
            Verdict::Same => {
                same += 1;
                format!(
                    "{}: ok, {} frames as in {}",
                    dataset.name,
                    checked.frames,
                    dir.display()
                )
            }
            Verdict::New => {
                new += 1;
                format!(
                    "{}: NEW, {} has no golden yet ({} frames replayed)",
                    dataset.name,
                    dir.display(),
                    checked.frames
                )
            }
            Verdict::Differs(_) => {
                differ += 1;
                format!("{}: DIFFERS from {}", dataset.name, dir.display())
            }
        };
        println!("{head}");
        for note in bag_note.iter().chain(&checked.notes) {
            println!("  note: {note}");
        }
        if let Verdict::Differs(comparison) = &checked.verdict {
            print!("{}", indent(&render(comparison, "golden", "this replay")));
            if let Some(frame) = comparison.graph.as_ref().map(|g| g.frame) {
                let picture = review_picture(&dir, frame, options.tolerance_mm)?;
                println!("  picture of frame {frame}: {}", picture.display());
            }
        }
        if !checked.written.is_empty() {
            println!("  candidate: {}", list(&checked.written));
            println!(
                "  accept it with `airfar golden update {}`, or look first with `airfar golden review`",
                dataset.name
            );
        }
    }
    println!(
        "golden check: {same} ok, {differ} differ, {new} new, of {} datasets",
        datasets.len()
    );
    Ok(if differ + new == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

/// golden → candidate at `frame`, drawn from their snapshots into the golden folder.
fn review_picture(dir: &Path, frame: u64, tolerance_mm: f64) -> anyhow::Result<PathBuf> {
    let view = |golden: Option<Golden>| -> anyhow::Result<FrameView> {
        let text = golden
            .and_then(|g| g.snapshots.get(&frame).cloned())
            .unwrap_or_default();
        let snapshot =
            Snapshot::parse(&text).map_err(|e| BadInput(format!("frame {frame}: {e}")))?;
        Ok(FrameView::of_snapshot(&snapshot))
    };
    let (golden, candidate) = (view(Golden::read(dir)?)?, view(Golden::read_pending(dir)?)?);
    let title = format!(
        "{}: golden (A) vs this replay (B) - frame {frame}",
        dir.display()
    );
    let scene = Scene::compare(
        title,
        frame,
        &golden,
        &candidate,
        LayerChoice::All,
        tolerance_mm,
    );
    let path = dir.join(PICTURE);
    write_picture(&scene, 1200, &path)?;
    Ok(path)
}

fn update(place: &GoldenPlace, names: &[String]) -> anyhow::Result<ExitCode> {
    let chosen: Vec<String> = if names.is_empty() {
        pending(&place.golden)?
    } else {
        selected(place, names)?
            .into_iter()
            .map(|d| d.name)
            .collect()
    };
    if chosen.is_empty() {
        println!(
            "nothing to accept: no candidates (*.new) under {}; `airfar golden check` writes them",
            place.golden.display()
        );
    }
    for name in &chosen {
        let dir = place.golden.join(name);
        let replaced = accept(&dir)?;
        if replaced.is_empty() {
            println!(
                "{name}: nothing to accept in {} (run `airfar golden check {name}` first)",
                dir.display()
            );
        } else {
            println!("{name}: accepted {}", list(&replaced));
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// What `review` shows of one dataset's candidate.
fn describe_candidate(dir: &Path, tolerance_mm: f64) -> anyhow::Result<String> {
    let Some(candidate) = Golden::read_pending(dir)? else {
        return Ok(String::new());
    };
    Ok(match Golden::read(dir)? {
        None => format!(
            "a new golden: {} frames, snapshots of frames {:?}\n",
            candidate.summary.frames.len(),
            candidate.summary.header.snapshots
        ),
        Some(golden) => render(
            &compare_goldens(&golden, &candidate, tolerance_mm)?,
            "golden",
            "candidate",
        ),
    })
}

fn review(
    place: &GoldenPlace,
    tolerance_mm: f64,
    answers: &mut dyn BufRead,
) -> anyhow::Result<ExitCode> {
    let names = pending(&place.golden)?;
    if names.is_empty() {
        println!("no candidates to review under {}", place.golden.display());
        return Ok(ExitCode::SUCCESS);
    }
    let (mut accepted, mut rejected, mut skipped) = (0, 0, 0);
    for (k, name) in names.iter().enumerate() {
        let dir = place.golden.join(name);
        println!("[{}/{}] {}", k + 1, names.len(), dir.display());
        print!("{}", indent(&describe_candidate(&dir, tolerance_mm)?));
        let answer = loop {
            println!("accept (a), reject (r) or skip (s)?");
            let mut line = String::new();
            if answers.read_line(&mut line)? == 0 {
                break None;
            }
            match line.trim() {
                "a" | "accept" => break Some('a'),
                "r" | "reject" => break Some('r'),
                "s" | "skip" => break Some('s'),
                other => println!("`{other}`: expected a, r or s"),
            }
        };
        match answer {
            Some('a') => {
                println!("  accepted {}", list(&accept(&dir)?));
                accepted += 1;
            }
            Some('r') => {
                println!("  rejected {}", list(&reject(&dir)?));
                rejected += 1;
            }
            Some(_) => skipped += 1,
            None => {
                skipped += names.len() - k;
                break;
            }
        }
    }
    println!("review: {accepted} accepted, {rejected} rejected, {skipped} skipped");
    Ok(ExitCode::SUCCESS)
}
