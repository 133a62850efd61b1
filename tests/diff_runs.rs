//! `airfar diff` works from run files alone: events.jsonl rebuilds the graph of every frame
//! exactly as the snapshots have it, so the graph delta is the same whichever a run keeps; bad
//! input is one line and status 2.

mod common;

use airfar::replay::canonical::Snapshot;
use airfar::snapshot::graph::{graphs_from_events, Graph};
use common::refuse::assert_refused;
use common::runs::{airfar, replay_garage_mini as replay, root};
use std::collections::BTreeSet;
use std::path::Path;
use std::process::Command;

#[test]
fn events_rebuild_every_frames_snapshot() {
    let tmp = tempfile::tempdir().unwrap();
    let run = tmp.path().join("run");
    replay(&run, &["--snapshot-every", "1"]);
    let frames: BTreeSet<u64> = (0..40).collect();
    let rebuilt = graphs_from_events(&run.join("events.jsonl"), &frames).unwrap();
    assert_eq!(rebuilt.len(), 40);
    for (frame, graph) in &rebuilt {
        let path = run.join("snapshots").join(format!("{frame:06}.snap"));
        let snapshot = Snapshot::parse(&std::fs::read_to_string(&path).unwrap()).unwrap();
        assert_eq!(graph, &Graph::of_snapshot(&snapshot), "frame {frame}");
    }
}

#[test]
fn the_delta_is_the_same_from_events_or_from_snapshots() {
    let tmp = tempfile::tempdir().unwrap();
    let config = tmp.path().join("p.yaml");
    std::fs::write(&config, "remove_after_misses: 5\n").unwrap();
    let c = config.to_str().unwrap();
    let (a, b, b_snap) = (
        tmp.path().join("a"),
        tmp.path().join("b"),
        tmp.path().join("bs"),
    );
    replay(&a, &[]);
    replay(&b, &["--config", c]);
    replay(&b_snap, &["--config", c, "--snapshot-every", "1"]);
    let json = |x: &Path, y: &Path| -> serde_json::Value {
        let out = airfar(&["diff", x.to_str().unwrap(), y.to_str().unwrap(), "--json"]);
        assert_eq!(out.status.code(), Some(1));
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let (from_events, from_snapshots) = (json(&a, &b), json(&a, &b_snap));
    assert_eq!(from_events["graph"], from_snapshots["graph"]);
    let delta = &from_events["graph"]["delta"];
    let changed = [
        "vertices_added",
        "vertices_removed",
        "edges_added",
        "edges_removed",
    ]
    .iter()
    .map(|k| delta[k].as_array().unwrap().len())
    .sum::<usize>();
    assert!(
        changed > 0,
        "the divergent frame changed something: {delta}"
    );
    assert_eq!(
        from_events["config_changes"][0]["key"],
        "remove_after_misses"
    );
    // The human report names the frame, the counts and the path.
    let out = airfar(&["diff", a.to_str().unwrap(), b.to_str().unwrap()]);
    let report = String::from_utf8_lossy(&out.stdout);
    let frame = from_events["first_divergent_frame"].as_u64().unwrap();
    assert!(
        report.contains(&format!("first divergent frame: {frame}")),
        "{report}"
    );
    assert!(
        report.contains(&format!("graph at frame {frame}, A → B")),
        "{report}"
    );
    assert!(
        report.contains("config: remove_after_misses is 4 in A, 5 in B"),
        "{report}"
    );
}

#[test]
fn bad_runs_and_goldens_are_refused_in_one_line() {
    let tmp = tempfile::tempdir().unwrap();
    let missing = tmp.path().join("nowhere");
    let cmd = |args: &[&str]| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_airfar"));
        c.current_dir(root()).args(args);
        c
    };
    let m = missing.to_str().unwrap();
    assert_refused(cmd(&["diff", m, m]), &missing.join("run.json"), "not found");
    // A run.json that is not one.
    let broken = tmp.path().join("broken");
    std::fs::create_dir_all(&broken).unwrap();
    std::fs::write(broken.join("run.json"), "{\"format\": 3}").unwrap();
    let b = broken.to_str().unwrap();
    assert_refused(
        cmd(&["diff", b, b]),
        &broken.join("run.json"),
        "not an airfar run file",
    );
    // A golden summary with a broken line.
    let golden = tmp.path().join("golden");
    let dir = golden.join("garage_mini");
    std::fs::create_dir_all(&dir).unwrap();
    let good = std::fs::read_to_string(root().join("golden/garage_mini/summary.txt")).unwrap();
    std::fs::write(
        dir.join("summary.txt"),
        good.replacen("found", "found extra", 1),
    )
    .unwrap();
    let g = golden.to_str().unwrap();
    let line = assert_refused(
        cmd(&["golden", "check", "garage_mini", "--golden", g]),
        &dir.join("summary.txt"),
        "expected frame stamp_ns fingerprint",
    );
    assert!(line.contains("line "), "{line}");
    // A golden snapshot with a broken line.
    std::fs::write(dir.join("summary.txt"), &good).unwrap();
    let snap =
        std::fs::read_to_string(root().join("golden/garage_mini/frame_000039.snap")).unwrap();
    std::fs::copy(
        root().join("golden/garage_mini/frame_000020.snap"),
        dir.join("frame_000020.snap"),
    )
    .unwrap();
    std::fs::write(
        dir.join("frame_000039.snap"),
        snap.replacen("\ne ", "\ne x ", 1),
    )
    .unwrap();
    assert_refused(
        cmd(&["golden", "check", "garage_mini", "--golden", g]),
        &dir.join("frame_000039.snap"),
        "expected e lo hi",
    );
    assert_refused(
        cmd(&["golden", "check", "nosuch", "--golden", g]),
        Path::new("datasets/manifest.toml"),
        "no dataset `nosuch`",
    );
}
