//! `airfar export rerun` writes recordings that Rerun's own verifier (the Python
//! `rerun-sdk==0.36.3` CLI) loads, with the run's entities in them; two runs are compared with
//! the first divergent frame `airfar diff` names. Without the `rerun` feature the command says
//! how to get it.

mod common;

use common::runs::airfar;
#[cfg(feature = "rerun")]
use common::runs::{airfar_ok, replay_garage_mini};
#[cfg(feature = "rerun")]
use std::path::Path;

fn stdout(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[cfg(feature = "rerun")]
fn verified(rrd: &Path) {
    let Some(python) = common::python() else {
        return;
    };
    let rerun = python.with_file_name("rerun");
    let out = std::process::Command::new(&rerun)
        .args(["rrd", "verify"])
        .arg(rrd)
        .output()
        .unwrap();
    let words = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    // It exits 0 even for a file that is not a recording: the words say which.
    assert!(
        out.status.success() && words.contains("1 file verified"),
        "{words}"
    );
}

#[cfg(feature = "rerun")]
#[test]
fn a_run_with_its_clouds_makes_a_recording_rerun_verifies() {
    let tmp = tempfile::tempdir().unwrap();
    let run = tmp.path().join("run");
    replay_garage_mini(&run, &[]);
    let rrd = tmp.path().join("run.rrd");
    let bag = common::runs::root().join("datasets/garage_mini");
    let out = airfar_ok(&[
        "export",
        "rerun",
        run.to_str().unwrap(),
        "--bag",
        bag.to_str().unwrap(),
        "-o",
        rrd.to_str().unwrap(),
    ]);
    // The cloud, polygons, five vertex kinds, two edge kinds, two paths, robot, track, goal.
    assert!(
        stdout(&out).contains("40 frames, 14 entities"),
        "{}",
        stdout(&out)
    );
    assert!(std::fs::metadata(&rrd).unwrap().len() > 1_000_000);
    verified(&rrd);
}

#[cfg(feature = "rerun")]
#[test]
fn two_runs_in_one_recording_mark_the_frame_diff_names() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    replay_garage_mini(&a, &[]);
    let config = tmp.path().join("p.yaml");
    std::fs::write(&config, "remove_after_misses: 5\n").unwrap();
    replay_garage_mini(&b, &["--config", config.to_str().unwrap()]);
    let diff = airfar(&["diff", a.to_str().unwrap(), b.to_str().unwrap(), "--json"]);
    let json: serde_json::Value = serde_json::from_slice(&diff.stdout).unwrap();
    let frame = json["first_divergent_frame"].as_u64().unwrap();
    let rrd = tmp.path().join("ab.rrd");
    let export = |vs: &Path| {
        airfar_ok(&[
            "export",
            "rerun",
            a.to_str().unwrap(),
            "--vs",
            vs.to_str().unwrap(),
            "--every",
            "3",
            "-o",
            rrd.to_str().unwrap(),
        ])
    };
    let out = export(&b);
    let said = stdout(&out);
    assert!(
        said.contains(&format!("first divergent frame {frame} marked")),
        "{said}"
    );
    verified(&rrd);
    let same = export(&a);
    assert!(
        stdout(&same).contains("the runs are identical"),
        "{}",
        stdout(&same)
    );
}

#[cfg(not(feature = "rerun"))]
#[test]
fn without_the_feature_the_command_says_how_to_get_it() {
    let tmp = tempfile::tempdir().unwrap();
    let rrd = tmp.path().join("x.rrd");
    let out = airfar(&["export", "rerun", "runs/x", "-o", rrd.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("--features rerun"), "{stderr}");
    assert!(stdout(&out).is_empty() && !rrd.exists());
}
