//! `airfar fly` as a user runs it on the mini garage: Air-FAR flies closed loop into the
//! dead-end bay the dataset names, the bag it leaves replays to the very same fingerprints (with one
//! thread or two), the voxel A* flies the same mission, and bad missions are refused.

mod common;

use common::refuse::assert_refused;
use serde_json::Value;
use std::path::Path;
use std::process::{Command, Output};

/// The goal of the dataset: in the dead-end bay, round two corners from the start.
const BAY: &str = "36,28,1.5";

fn airfar() -> Command {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_airfar"));
    cmd.current_dir(common::repo());
    cmd
}

fn fly(out: &Path, extra: &[&str]) -> Output {
    let out = airfar()
        .args(["fly", "garage_mini", "-o"])
        .arg(out)
        .args(extra)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "fly failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn fingerprints(run_dir: &Path) -> Vec<String> {
    json(&run_dir.join("run.json"))["frames"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["fingerprint"].as_str().unwrap().to_string())
        .collect()
}

fn bag_bytes(flight: &Path) -> Vec<u8> {
    std::fs::read(flight.join("bag/bag_0.mcap")).unwrap()
}

#[test]
fn airfar_flies_the_mini_garage_and_the_bag_replays_to_the_same_fingerprints() {
    let dir = tempfile::tempdir().unwrap();
    let flight = dir.path().join("flight");
    let run = fly(&flight, &["--goal", BAY]);
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        stdout.contains("airfar flight in garage_mini: reached the goal"),
        "{stdout}"
    );
    let report = json(&flight.join("flight.json"));
    assert_eq!(report["format"], "airfar-flight 1");
    assert_eq!(report["ending"], "reached");
    assert_eq!(report["start"], serde_json::json!([7.0, 4.0, 1.5]));
    assert_eq!(report["goal"], serde_json::json!([36.0, 28.0, 1.5]));
    let (travel, straight) = (
        report["travel_m"].as_f64().unwrap(),
        report["straight_m"].as_f64().unwrap(),
    );
    assert!(
        travel >= straight - 1.0 && travel < 2.0 * straight,
        "{travel} m"
    );
    let time = report["time_s"].as_f64().unwrap();
    assert!(
        time >= travel / 2.0,
        "no faster than the 2 m/s top speed: {time} s"
    );
    assert!(report["goal_distance_m"].as_f64().unwrap() <= 1.0);
    assert!(report["min_clearance_m"].as_f64().unwrap() > 0.1);
    let frames = report["frames"].as_u64().unwrap();
    assert_eq!(report["track"].as_array().unwrap().len() as u64, frames);
    let png = std::fs::read(flight.join("flight.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");

    let flown = fingerprints(&flight.join("run"));
    assert_eq!(flown.len() as u64, frames);
    let again = dir.path().join("again");
    let replay = airfar()
        .arg("replay")
        .arg(flight.join("bag"))
        .arg("-o")
        .arg(&again)
        .output()
        .unwrap();
    assert!(
        replay.status.success(),
        "{}",
        String::from_utf8_lossy(&replay.stderr)
    );
    assert_eq!(
        fingerprints(&again),
        flown,
        "the replay plans what the flight planned"
    );
    let diff = airfar()
        .arg("diff")
        .arg(flight.join("run"))
        .arg(&again)
        .output()
        .unwrap();
    assert!(
        diff.status.success(),
        "{}",
        String::from_utf8_lossy(&diff.stdout)
    );
}

#[test]
fn a_flight_with_two_threads_is_the_flight_with_one_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    let (one, two) = (dir.path().join("one"), dir.path().join("two"));
    fly(&one, &["--max-time", "4"]);
    fly(&two, &["--max-time", "4", "--threads", "2"]);
    // The default goal is where the dataset's flight ends.
    assert_eq!(
        json(&one.join("flight.json"))["goal"],
        serde_json::json!([20.0, 12.0, 1.6])
    );
    assert_eq!(
        fingerprints(&one.join("run")),
        fingerprints(&two.join("run"))
    );
    assert_eq!(bag_bytes(&one), bag_bytes(&two));
    let report = json(&one.join("flight.json"));
    assert_eq!(report["ending"], "timed_out");
    assert!(report["reason"]
        .as_str()
        .unwrap()
        .contains("not at the goal after 4 s"));
    // A second flight into the same directory replaces the first.
    fly(&one, &["--max-time", "4"]);
    assert_eq!(bag_bytes(&one), bag_bytes(&two));
}

#[test]
fn the_voxel_astar_flies_the_same_mission() {
    let dir = tempfile::tempdir().unwrap();
    let flight = dir.path().join("astar");
    let run = fly(&flight, &["--pilot", "astar", "--goal", BAY]);
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        stdout.contains("astar flight in garage_mini: reached the goal"),
        "{stdout}"
    );
    let report = json(&flight.join("flight.json"));
    assert_eq!(report["pilot"], "astar");
    assert!(report["replans"].as_u64().unwrap() >= 1);
    assert!(report["travel_m"].as_f64().unwrap() >= report["straight_m"].as_f64().unwrap() - 1.0);
    assert!(flight.join("bag/metadata.yaml").is_file());
    assert!(
        !flight.join("run").exists(),
        "only Air-FAR leaves a run directory"
    );
}

#[test]
fn bad_missions_are_refused_in_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("f");
    let world = common::repo().join("datasets/worlds/mini.yaml");
    let mut cmd = airfar();
    cmd.arg("fly").arg(&world).arg("-o").arg(&out);
    assert_refused(cmd, &world, "--start is needed");
    let mut cmd = airfar();
    cmd.arg("fly")
        .arg(&world)
        .args(["--start", "7,4,1.5", "--goal", "7,4,-0.05", "-o"])
        .arg(&out);
    assert_refused(cmd, &world, "the goal at [7.00, 4.00, -0.05] is inside");
    let mut cmd = airfar();
    cmd.args(["fly", "garage_mini", "--speed", "0", "-o"])
        .arg(&out);
    assert_refused(cmd, Path::new("mini.yaml"), "speed is 0");
    let mut cmd = airfar();
    cmd.args(["fly", "hangar", "-o"]).arg(&out);
    assert_refused(
        cmd,
        Path::new("datasets/manifest.toml"),
        "unknown scene `hangar`",
    );
    std::fs::create_dir_all(dir.path().join("taken")).unwrap();
    std::fs::write(dir.path().join("taken/notes.txt"), "mine").unwrap();
    let taken = dir.path().join("taken");
    let mut cmd = airfar();
    cmd.args(["fly", "garage_mini", "-o"]).arg(&taken);
    assert_refused(cmd, &taken, "is not an airfar flight directory");
    assert_eq!(
        std::fs::read_to_string(taken.join("notes.txt")).unwrap(),
        "mine"
    );
}
