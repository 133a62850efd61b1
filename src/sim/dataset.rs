//! Datasets: `manifest.toml` names each one with its recipe (world, flight, sensor, seed),
//! its frame count and the sha256 of its bag; `build` regenerates a bag from its recipe and
//! `status` compares a bag on disk with the manifest.
//!
//! The sha256 is that of the bag's `NAME_0.mcap`, so `sha256sum` checks it too; the
//! metadata.yaml beside it is derived from the same messages.

use super::error::{one_line, SimError};
use super::files::{read_text, sha256_file, write_atomically};
use super::flight::read_flight_file;
use super::raycast::Raycaster;
use super::record::{record, sensor_for};
use super::sensor::SensorKind;
use super::world::load_world_in;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The manifest file: every dataset, in the order listed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    #[serde(rename = "dataset", default)]
    pub datasets: Vec<Dataset>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Dataset {
    pub name: String,
    /// What the dataset exercises, one line.
    pub about: String,
    /// Sensor frames (`/registered_scan` messages) in the bag.
    pub frames: u64,
    /// Whether the bag is committed to the repository (small ones only).
    pub commit: bool,
    /// Hex sha256 of the bag's .mcap file; empty until first recorded with `--update`.
    #[serde(default)]
    pub sha256: String,
    pub recipe: Recipe,
}

/// How a dataset is made; paths are relative to the manifest's folder.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Recipe {
    /// A world file or a scene name.
    pub world: String,
    pub flight: String,
    pub sensor: SensorKind,
    pub seed: u64,
}

const HEADER: &str =
    "# Datasets of `airfar dataset build`: recipe paths are relative to this file,\n\
# sha256 is that of the bag's .mcap file. Rewritten by `airfar dataset build --update`.\n\n";

pub fn read_manifest(path: &Path) -> Result<Manifest, SimError> {
    let text = read_text(path)?;
    let manifest: Manifest = toml::from_str(&text).map_err(|e| {
        SimError::manifest(
            path,
            format!("not a valid manifest: {}", toml_message(&text, &e)),
        )
    })?;
    for (i, d) in manifest.datasets.iter().enumerate() {
        let valid = !d.name.is_empty()
            && d.name
                .bytes()
                .all(|b| b.is_ascii_lowercase() || b.is_ascii_digit() || b == b'_' || b == b'-');
        if !valid {
            return Err(SimError::manifest(
                path,
                format!(
                    "dataset #{i} is named `{}` (expected lowercase letters, digits, _ and -)",
                    d.name
                ),
            ));
        }
        if manifest.datasets[..i].iter().any(|o| o.name == d.name) {
            return Err(SimError::manifest(
                path,
                format!("dataset `{}` is listed twice", d.name),
            ));
        }
    }
    Ok(manifest)
}

/// A TOML error as one line with its line number, without the caret diagram.
fn toml_message(text: &str, e: &toml::de::Error) -> String {
    match e.span() {
        Some(span) => {
            let line = text[..span.start.min(text.len())].matches('\n').count() + 1;
            format!("line {line}: {}", one_line(e.message()))
        }
        None => one_line(e.message()),
    }
}

pub fn write_manifest(path: &Path, manifest: &Manifest) -> Result<(), SimError> {
    let body = toml::to_string(manifest)
        .map_err(|e| SimError::manifest(path, format!("cannot write: {e}")))?;
    write_atomically(path, format!("{HEADER}{body}").as_bytes())
}

impl Manifest {
    /// The named datasets in the order asked, or all of them for no names.
    pub fn select(&self, path: &Path, names: &[String]) -> Result<Vec<&Dataset>, SimError> {
        if names.is_empty() {
            return Ok(self.datasets.iter().collect());
        }
        names
            .iter()
            .map(|n| {
                self.datasets.iter().find(|d| &d.name == n).ok_or_else(|| {
                    let known: Vec<&str> = self.datasets.iter().map(|d| d.name.as_str()).collect();
                    SimError::manifest(
                        path,
                        format!("no dataset `{n}` (expected one of: {})", known.join(", ")),
                    )
                })
            })
            .collect()
    }
}

/// A freshly built bag.
#[derive(Debug, Clone, PartialEq)]
pub struct Built {
    pub dir: PathBuf,
    pub frames: u64,
    pub sha256: String,
    pub bytes: u64,
}

/// The bag file of dataset `name` inside its directory.
pub fn bag_file(dir: &Path, name: &str) -> PathBuf {
    dir.join(format!("{name}_0.mcap"))
}

/// Regenerates `dataset` from its recipe (paths under `base`) into `out/NAME`, replacing an
/// older bag there. The bag is made under `out/.airfar-build/` and moved in when complete.
pub fn build(base: &Path, dataset: &Dataset, out: &Path) -> Result<Built, SimError> {
    let recipe = &dataset.recipe;
    let world = load_world_in(base, &recipe.world)?;
    let flight_path = base.join(&recipe.flight);
    let plan = read_flight_file(&flight_path)?;
    let caster = Raycaster::new(&world)
        .ok_or_else(|| SimError::world(&base.join(&recipe.world), "has no triangles to see"))?;
    let sensor = sensor_for(&plan, recipe.sensor);
    let staging = out.join(".airfar-build");
    let fresh = staging.join(&dataset.name);
    if fresh.exists() {
        std::fs::remove_dir_all(&fresh).map_err(|e| SimError::io(&fresh, e))?;
    }
    std::fs::create_dir_all(&staging).map_err(|e| SimError::io(&staging, e))?;
    let recorded = record(&plan, &world, &caster, &sensor, recipe.seed, &fresh)?;
    let sha256 = sha256_file(&bag_file(&fresh, &dataset.name))?;
    let bytes = directory_bytes(&fresh)?;
    let dir = out.join(&dataset.name);
    if dir.exists() {
        if !dir.join("metadata.yaml").is_file() {
            return Err(SimError::io(
                &dir,
                std::io::Error::other(
                    "exists and is not a bag (expected metadata.yaml); not replacing it",
                ),
            ));
        }
        std::fs::remove_dir_all(&dir).map_err(|e| SimError::io(&dir, e))?;
    }
    std::fs::rename(&fresh, &dir).map_err(|e| SimError::io(&dir, e))?;
    // Only succeeds when nothing else is being built there.
    let _ = std::fs::remove_dir(&staging);
    Ok(Built {
        dir,
        frames: recorded.frames,
        sha256,
        bytes,
    })
}

/// How a bag on disk compares with its manifest entry.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Status {
    Matches,
    Missing,
    Differs {
        sha256: String,
    },
    /// The manifest has no sha256 for it yet.
    Unrecorded,
}

impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Status::Matches => f.write_str("ok"),
            Status::Missing => f.write_str("not built"),
            Status::Differs { .. } => f.write_str("DIFFERS"),
            Status::Unrecorded => f.write_str("no sha256 recorded"),
        }
    }
}

pub fn status(dataset: &Dataset, out: &Path) -> Result<Status, SimError> {
    let bag = bag_file(&out.join(&dataset.name), &dataset.name);
    if !bag.is_file() {
        return Ok(Status::Missing);
    }
    if dataset.sha256.is_empty() {
        return Ok(Status::Unrecorded);
    }
    let sha256 = sha256_file(&bag)?;
    Ok(if sha256 == dataset.sha256 {
        Status::Matches
    } else {
        Status::Differs { sha256 }
    })
}

/// Total size of the files directly in `dir`.
pub fn directory_bytes(dir: &Path) -> Result<u64, SimError> {
    let entries = std::fs::read_dir(dir).map_err(|e| SimError::io(dir, e))?;
    let mut total = 0;
    for entry in entries {
        let entry = entry.map_err(|e| SimError::io(dir, e))?;
        total += entry
            .metadata()
            .map_err(|e| SimError::io(&entry.path(), e))?
            .len();
    }
    Ok(total)
}

#[cfg(test)]
mod tests {
    use super::*;

    const ONE: &str = "[[dataset]]\nname = \"tiny\"\nabout = \"a box\"\nframes = 2\ncommit = true\n\
                       [dataset.recipe]\nworld = \"w.yaml\"\nflight = \"f.yaml\"\nsensor = \"lidar\"\nseed = 1\n";

    fn parse(text: &str) -> Result<Manifest, String> {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("manifest.toml");
        std::fs::write(&path, text).unwrap();
        read_manifest(&path).map_err(|e| e.to_string())
    }

    #[test]
    fn manifest_round_trips() {
        let m = parse(ONE).unwrap();
        assert_eq!(m.datasets[0].recipe.sensor, SensorKind::Lidar);
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("manifest.toml");
        write_manifest(&path, &m).unwrap();
        assert_eq!(read_manifest(&path).unwrap(), m);
    }

    #[test]
    fn bad_manifests_are_one_line_errors() {
        for (text, words) in [
            ("[[dataset]]\nname = 3\n", "line 2"),
            (&ONE.replace("lidar", "sonar"), "sonar"),
            (&ONE.replace("tiny", "../up"), "named `../up`"),
            (&format!("{ONE}{ONE}"), "listed twice"),
            (
                &ONE.replace("seed = 1", "seed = 1\ncolour = 2"),
                "unknown field",
            ),
        ] {
            let err = parse(text).unwrap_err();
            assert!(err.contains(words), "{err:?} should say {words:?}");
            assert!(!err.contains('\n'), "{err:?} is one line");
        }
    }
}
