//! Every dataset's replay is pinned: the committed ones as insta snapshots in the canonical form
//! (summary of every frame, then the last frame's graph and path), and all of them against
//! their golden folders through `airfar golden check`.

use airfar::planner::Config;
use airfar::snapshot::golden::{replay_golden, CheckOptions};
use std::path::PathBuf;
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The summary (without the version line, which a release bump changes) and the canonical
/// snapshot of the last frame.
fn canonical_replay(name: &str) -> String {
    let scratch = tempfile::tempdir().unwrap();
    let options = CheckOptions {
        config: Config::default(),
        tolerance_mm: 1.0,
        threads: 2,
        new_snapshot_frames: Vec::new(),
        scratch: scratch.path().to_path_buf(),
    };
    let bag = root().join("datasets").join(name);
    let run = scratch.path().join("run");
    let golden = replay_golden(name, &bag, &[], &options, &run).unwrap();
    let summary: String = golden
        .summary
        .to_text()
        .lines()
        .filter(|l| !l.starts_with("airfar_version"))
        .map(|l| format!("{l}\n"))
        .collect();
    let (_, last) = golden.snapshots.last_key_value().expect("a last frame");
    format!("{summary}\n{last}")
}

macro_rules! pinned {
    ($($name:ident),*) => {
        $(
            #[test]
            fn $name() {
                insta::assert_snapshot!(stringify!($name), canonical_replay(stringify!($name)));
            }
        )*
        const PINNED: &[&str] = &[$(stringify!($name)),*];
    };
}

pinned!(garage_mini, lab_mini, boxes);

#[test]
fn every_committed_dataset_is_pinned() {
    let manifest =
        airfar::sim::dataset::read_manifest(&root().join("datasets/manifest.toml")).unwrap();
    let committed: Vec<&str> = manifest
        .datasets
        .iter()
        .filter(|d| d.commit)
        .map(|d| d.name.as_str())
        .collect();
    assert_eq!(
        committed, PINNED,
        "add a pinned!() entry for each committed dataset"
    );
}

/// The on-demand bags are built from their recipes into a scratch folder first, so this also
/// checks that the recipes still make the bags the goldens were made from.
#[test]
fn every_dataset_matches_its_golden() {
    let bags = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_airfar"))
        .current_dir(root())
        .args(["golden", "check", "--out"])
        .arg(bags.path())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "golden check failed (look with `airfar golden review`):\n{stdout}\n{stderr}"
    );
    let manifest =
        airfar::sim::dataset::read_manifest(&root().join("datasets/manifest.toml")).unwrap();
    let n = manifest.datasets.len();
    assert!(
        stdout.contains(&format!(
            "golden check: {n} ok, 0 differ, 0 new, of {n} datasets"
        )),
        "{stdout}"
    );
    assert!(!stdout.contains("note:"), "{stdout}");
}
