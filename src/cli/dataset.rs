//! `airfar dataset list|build`: the datasets of a manifest, and their regeneration with a
//! check of every bag's sha256 against the manifest.

use airfar::sim::dataset::{build, read_manifest, status, write_manifest};
use clap::{Args, Subcommand};
use std::path::{Path, PathBuf};

#[derive(Debug, Subcommand)]
pub enum DatasetCommand {
    /// Each dataset: sensor, frames, committed or built on demand, and the state of its bag.
    List(Place),
    /// Regenerate datasets (all by default) from their recipes and check their sha256.
    Build {
        /// Dataset names; all of the manifest's when none are given.
        names: Vec<String>,
        #[command(flatten)]
        place: Place,
        /// Only the datasets whose bags are committed.
        #[arg(long)]
        committed: bool,
        /// Record the new sha256 and frame counts in the manifest instead of failing.
        #[arg(long)]
        update: bool,
    },
}

#[derive(Debug, Args)]
pub struct Place {
    /// The manifest; recipes are relative to its folder.
    #[arg(long, default_value = "datasets/manifest.toml")]
    pub manifest: PathBuf,
    /// Where the bags are (default: the manifest's folder).
    #[arg(long)]
    out: Option<PathBuf>,
}

impl Place {
    pub fn new(manifest: PathBuf, out: Option<PathBuf>) -> Place {
        Place { manifest, out }
    }

    pub fn base(&self) -> &Path {
        self.manifest.parent().unwrap_or(Path::new(""))
    }

    pub fn out(&self) -> &Path {
        self.out.as_deref().unwrap_or_else(|| self.base())
    }
}

pub fn run(cmd: DatasetCommand) -> anyhow::Result<()> {
    match cmd {
        DatasetCommand::List(place) => list(&place),
        DatasetCommand::Build {
            names,
            place,
            committed,
            update,
        } => build_all(&place, &names, committed, update),
    }
}

fn list(place: &Place) -> anyhow::Result<()> {
    let manifest = read_manifest(&place.manifest)?;
    for d in &manifest.datasets {
        let state = status(d, place.out())?;
        let kept = if d.commit { "committed" } else { "on demand" };
        println!(
            "{:<16} {:<5} {:>5} frames  {:<9}  {:<18}  {}",
            d.name, d.recipe.sensor, d.frames, kept, state, d.about
        );
    }
    Ok(())
}

fn build_all(place: &Place, names: &[String], committed: bool, update: bool) -> anyhow::Result<()> {
    let mut manifest = read_manifest(&place.manifest)?;
    let chosen: Vec<String> = manifest
        .select(&place.manifest, names)?
        .into_iter()
        .filter(|d| d.commit || !committed)
        .map(|d| d.name.clone())
        .collect();
    let mut mismatches = Vec::new();
    let mut failure = None;
    for name in &chosen {
        let entry = manifest
            .datasets
            .iter_mut()
            .find(|d| &d.name == name)
            .expect("selected from the manifest");
        let built = match build(place.base(), entry, place.out()) {
            Ok(built) => built,
            Err(e) => {
                failure = Some(e);
                break;
            }
        };
        let same = built.sha256 == entry.sha256 && built.frames == entry.frames;
        let verdict = match (same, update) {
            (true, _) => "ok".to_string(),
            (false, true) => "updated in the manifest".to_string(),
            (false, false) => format!(
                "DIFFERS from the manifest ({} frames, sha256 {})",
                entry.frames,
                display_sha(&entry.sha256)
            ),
        };
        println!(
            "{}: {} frames, {:.2} MB, sha256 {} {verdict}",
            built.dir.display(),
            built.frames,
            built.bytes as f64 / 1e6,
            built.sha256
        );
        if same {
            continue;
        }
        if update {
            entry.sha256 = built.sha256;
            entry.frames = built.frames;
        } else {
            mismatches.push(name.clone());
        }
    }
    // What was built before a failure is still recorded.
    if update {
        write_manifest(&place.manifest, &manifest)?;
    }
    if let Some(e) = failure {
        return Err(e.into());
    }
    if !mismatches.is_empty() {
        anyhow::bail!(
            "{}: {} differ from their recorded sha256 (run with --update if the change is intended)",
            place.manifest.display(),
            mismatches.join(", ")
        );
    }
    Ok(())
}

fn display_sha(sha: &str) -> &str {
    if sha.is_empty() {
        "not recorded"
    } else {
        sha
    }
}
