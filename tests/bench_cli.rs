//! `airfar bench` as a user runs it, on the mini garage with two queries: the report's tables,
//! JSON and charts, the peers' results beside ours, and the errors a user can cause.

mod common;

use std::path::Path;
use std::process::{Command, Output};

fn bench(args: &[&str], out: &Path, python: Option<&Path>) -> Output {
    let manifest = common::repo().join("datasets/manifest.toml");
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_airfar"));
    cmd.arg("bench")
        .args(args)
        .arg("--manifest")
        .arg(&manifest)
        .arg("-o")
        .arg(out);
    if let Some(python) = python {
        cmd.arg("--python").arg(python);
    }
    cmd.output().unwrap()
}

#[test]
fn bench_measures_the_mini_garage_beside_the_peers() {
    let Some(python) = common::python() else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("bench");
    let run = bench(
        &[
            "--scene",
            "garage_mini",
            "--queries",
            "2",
            "--repeat",
            "2",
            "--peer-budget-s",
            "1",
        ],
        &out,
        Some(&python),
    );
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "bench failed: {stderr}");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    let scene = &report["scenes"][0];
    assert_eq!(scene["scene"], "garage_mini");
    assert_eq!(scene["frames"], 40);
    assert_eq!(scene["update_ms"].as_array().unwrap().len(), 40);
    assert!(scene["update"]["p50"].as_f64().unwrap() > 0.0);
    assert!(scene["vertices"].as_u64().unwrap() > 100);
    let queries = scene["queries"].as_array().unwrap();
    assert_eq!(queries.len(), 3, "two seeded queries and the longest");
    assert_eq!(queries.iter().filter(|q| q["longest"] == true).count(), 1);
    for q in queries {
        let gt = q["gt"]["len_m"]
            .as_f64()
            .expect("every query has a ground truth");
        let ours = q["refined_m"].as_f64().expect("and a path of ours");
        assert_eq!(q["outcome"], "found");
        // Ours may be a little shorter than the voxel path, never much longer.
        assert!(
            ours <= 1.02 * gt && ours >= 0.9 * gt,
            "ours {ours} m, gt {gt} m"
        );
        let straight = q["straight_m"].as_f64().unwrap();
        assert!(ours >= straight - 1e-6);
        let planners: Vec<&str> = q["peers"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p["planner"].as_str().unwrap())
            .collect();
        assert_eq!(planners, ["RRTstar", "BITstar"]);
        for p in q["peers"].as_array().unwrap() {
            // A query a few metres across is solved well inside a second.
            let first = p["first_m"].as_f64().expect("a first solution");
            assert!(first >= straight - 0.2, "{p}");
        }
    }
    assert!(!report["scenes"][0]["ompl_version"].is_null());
    let whats: Vec<&str> = report["targets"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t["what"].as_str().unwrap())
        .collect();
    assert_eq!(
        whats,
        [
            "graph update p50",
            "refined search, every query",
            "path quality, every query",
            "faster than BIT* to 1.05 × ground truth",
            "faster than voxel A*"
        ]
    );

    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    for needle in [
        "## Targets",
        "## 3D V-graph update time",
        "| garage_mini | lidar | 40 |",
        "| 81.6 | 406.4 |",
        "## garage_mini: search time, ms",
        "| BIT* (OMPL) |",
        "| 40.2 | 275.2 |",
        "## garage_mini: path quality",
        "| ours | ",
        "## garage_mini: every query",
        "i7-12700H",
    ] {
        assert!(md.contains(needle), "report.md lacks {needle:?}:\n{md}");
    }
    for png in ["update_garage_mini.png", "quality_garage_mini.png"] {
        let bytes = std::fs::read(out.join(png)).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{png}");
    }
    assert!(!out.join("grids").exists(), "the peers' grids are scratch");
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(stdout.contains("graph update p50"), "{stdout}");
    assert!(stdout.contains("report.md"), "{stdout}");
}

#[test]
fn an_unknown_scene_is_named_with_exit_status_2() {
    let dir = tempfile::tempdir().unwrap();
    let run = bench(&["--scene", "hangar", "--peers", "none"], dir.path(), None);
    assert_eq!(run.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains("manifest.toml") && stderr.contains("no dataset `hangar`"),
        "{stderr}"
    );
}

#[test]
fn a_report_directory_that_is_a_file_or_holds_other_things_is_refused_before_measuring() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("report.txt");
    std::fs::write(&file, "mine").unwrap();
    // A directory of the user's own, with a `grids/` the run would otherwise remove.
    let theirs = dir.path().join("theirs");
    std::fs::create_dir_all(theirs.join("grids")).unwrap();
    for (out, phrase) in [
        (
            &file,
            "report.txt: is a file, not an airfar bench report directory",
        ),
        (
            &theirs,
            "theirs: exists and is not an airfar bench report directory (no report.json)",
        ),
    ] {
        let args = [
            "--scene",
            "garage_mini",
            "--queries",
            "1",
            "--peers",
            "none",
        ];
        let run = bench(&args, out, None);
        assert_eq!(run.status.code(), Some(2));
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
        assert!(stderr.contains(phrase), "{stderr}");
    }
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "mine");
    assert!(theirs.join("grids").is_dir());
}

#[test]
fn a_python_that_is_not_there_is_named_with_exit_status_2() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("no-such-python");
    let run = bench(
        &[
            "--scene",
            "garage_mini",
            "--queries",
            "1",
            "--repeat",
            "1",
            "--no-flights",
        ],
        &dir.path().join("bench"),
        Some(&missing),
    );
    assert_eq!(run.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(
        stderr.contains("no-such-python") && stderr.contains("--peers none"),
        "{stderr}"
    );
    assert!(!dir.path().join("bench/report.md").exists());
}

#[test]
fn a_report_is_laid_out_again_from_its_json() {
    let dir = tempfile::tempdir().unwrap();
    let first = dir.path().join("first");
    let run = bench(
        &[
            "--scene",
            "garage_mini",
            "--queries",
            "1",
            "--repeat",
            "1",
            "--peers",
            "none",
        ],
        &first,
        None,
    );
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    // The closed-loop flights of the system-level table, each in its own directory.
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(first.join("report.json")).unwrap()).unwrap();
    let flights = report["scenes"][0]["flights"].as_array().unwrap();
    let pilots: Vec<&str> = flights
        .iter()
        .map(|f| f["pilot"].as_str().unwrap())
        .collect();
    assert_eq!(pilots, ["airfar", "astar"]);
    for f in flights {
        assert_eq!(f["ending"], "reached", "{f}");
        assert!(f["travel_m"].as_f64().unwrap() >= f["straight_m"].as_f64().unwrap() - 1.0);
        let dir = first.join(f["dir"].as_str().unwrap());
        assert!(dir.join("flight.json").is_file() && dir.join("flight.png").is_file());
        assert!(
            !dir.join("bag").exists(),
            "the flight's bag is airfar fly's to make again"
        );
    }
    let md = std::fs::read_to_string(first.join("report.md")).unwrap();
    for needle in [
        "## System level: travel distance and time",
        "| garage_mini | [Air-FAR](flights/garage_mini_airfar/flight.png) | reached |",
        "| garage_mini | [voxel A*](flights/garage_mini_astar/flight.png) | reached |",
        "| 529.6 m / 195.7 s |",
        "- garage_mini: the voxel A* flew ",
    ] {
        assert!(md.contains(needle), "report.md lacks {needle:?}:\n{md}");
    }
    let again = dir.path().join("again");
    let json = first.join("report.json");
    let run = bench(&["--from-json", json.to_str().unwrap()], &again, None);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    for file in ["report.md", "report.json", "update_garage_mini.png"] {
        assert_eq!(
            std::fs::read(first.join(file)).unwrap(),
            std::fs::read(again.join(file)).unwrap(),
            "{file}"
        );
    }
    let not_json = dir.path().join("report.json");
    std::fs::write(&not_json, "{\"scenes\": 3}").unwrap();
    let run = bench(&["--from-json", not_json.to_str().unwrap()], &again, None);
    assert_eq!(run.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(
        stderr.contains("not a report.json of airfar bench"),
        "{stderr}"
    );
}

#[test]
fn a_python_without_ompl_is_named_with_exit_status_2() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    // Stands for a Python whose import of the bindings fails, as a bare interpreter's does.
    let python = dir.path().join("python");
    std::fs::write(
        &python,
        "#!/bin/sh\necho 'Traceback (most recent call last):' >&2\n\
         echo \"ModuleNotFoundError: No module named 'ompl'\" >&2\nexit 1\n",
    )
    .unwrap();
    std::fs::set_permissions(&python, std::fs::Permissions::from_mode(0o755)).unwrap();
    let run = bench(
        &["--scene", "garage_mini", "--queries", "1", "--no-flights"],
        &dir.path().join("bench"),
        Some(&python),
    );
    assert_eq!(run.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains("No module named 'ompl'") && stderr.contains("--peers none"),
        "{stderr}"
    );
}
