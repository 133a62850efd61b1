//! `airfar sim` from the outside: a bag or a world mesh on success, and for bad input —
//! malformed world or flight files, a flight starting inside an obstacle, an unknown scene
//! — one clear line on stderr and exit status 2.

mod sim_support;

use airfar::sim::ply::read_ply_mesh;
use airfar::sim::scenes;
use sim_support::{airfar, assert_refused};
use std::path::Path;

const FLIGHT: &str =
    "speed: 2\nwaypoints: [[2, 2, 1], [6, 2, 1]]\nframes: 3\nlidar: {azimuth_step: 2.0}\n";
const WORLD: &str =
    "boxes:\n  - {min: [0, 0, -0.2], max: [10, 10, 0]}\n  - {min: [4, 4, 0], max: [5, 5, 2]}\n";

fn write(dir: &Path, name: &str, text: &str) {
    std::fs::write(dir.join(name), text).unwrap();
}

/// `airfar sim WORLD --flight FLIGHT -o out` in a folder holding world.yaml and flight.yaml.
fn sim_with(world: &str, flight: &str) -> sim_support::Run {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "world.yaml", world);
    write(dir.path(), "flight.yaml", flight);
    airfar(
        dir.path(),
        &["sim", "world.yaml", "--flight", "flight.yaml", "-o", "out"],
    )
}

#[test]
fn a_world_file_and_a_flight_make_a_bag() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "world.yaml", WORLD);
    write(dir.path(), "flight.yaml", FLIGHT);
    let run = airfar(
        dir.path(),
        &[
            "sim",
            "world.yaml",
            "--flight",
            "flight.yaml",
            "-o",
            "bag",
            "--seed",
            "4",
        ],
    );
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    assert!(run.stdout.contains("3 lidar frames"), "{}", run.stdout);
    assert!(dir.path().join("bag/metadata.yaml").is_file());
    // The bag is never overwritten.
    let again = airfar(
        dir.path(),
        &["sim", "world.yaml", "--flight", "flight.yaml", "-o", "bag"],
    );
    assert_refused(&again, "already exists");
}

#[test]
fn world_only_writes_the_scene_mesh_as_ply() {
    let dir = tempfile::tempdir().unwrap();
    let run = airfar(
        dir.path(),
        &["sim", "mini", "--world-only", "-o", "world.ply"],
    );
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let mesh = read_ply_mesh(&dir.path().join("world.ply")).unwrap();
    let expected = scenes::generate("mini", scenes::DEFAULT_SEED)
        .unwrap()
        .mesh();
    assert_eq!(mesh.triangles, expected.triangles);
    assert_eq!(mesh.vertices.len(), expected.vertices.len());
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, ["world.ply"], "no temporary file is left behind");
}

#[test]
fn malformed_world_files_are_refused() {
    for (world, words) in [
        (
            "boxes: [{min: [0, 0, 0], max: [1, 1]}]\n",
            "world.yaml: not a valid world file: boxes[0].max",
        ),
        (
            "boxes: [{min: [0, 0, 0], max: [1, -1, 1]}]\n",
            "world.yaml: boxes[0]: min [0.0, 0.0, 0.0] is not below max",
        ),
        (
            "boxes: [{min: [0, 0, .nan], max: [1, 1, 1]}]\n",
            "expected finite metres",
        ),
        (
            "boxes:\n  - {min: [0, 0, 0], max: [1, 1, 1]\n",
            "not a valid world file",
        ),
        (
            "cylinders: [{centre: [0, 0], radius: 0, z: [0, 1]}]\n",
            "cylinders[0]: radius is 0",
        ),
        (
            "meshes: [{path: missing.obj}]\n",
            "missing.obj: no such file",
        ),
        ("\u{0}\u{1}garbage", "world.yaml"),
        ("", "empty file"),
    ] {
        assert_refused(&sim_with(world, FLIGHT), words);
    }
}

#[test]
fn malformed_flight_files_are_refused() {
    for (flight, words) in [
        (
            "speed: -1\nwaypoints: [[1, 1, 1]]\n",
            "flight.yaml: speed is -1",
        ),
        (
            "speed: 1\n",
            "flight.yaml: not a valid flight file: missing field `waypoints`",
        ),
        ("speed: 1\nwaypoints: [[1, 1]]\n", "not a valid flight file"),
        (
            "speed: 1\nwaypoints: [[1, 1, 1]]\nlidar: {beams: 9999}\n",
            "lidar.beams is 9999",
        ),
        (
            "speed: 1\nwaypoints: [[1, 1, 1]]\ngoal: [1, 1, 1]\ngoal_time: 60\n",
            "goal_time 60 s is after the flight ends",
        ),
        ("[1, 2, 3]\n", "expected a flight"),
    ] {
        assert_refused(&sim_with(WORLD, flight), words);
    }
}

#[test]
fn a_flight_inside_an_obstacle_is_refused() {
    let inside = "speed: 2\nwaypoints: [[4.5, 4.5, 1], [8, 8, 1]]\n";
    assert_refused(
        &sim_with(WORLD, inside),
        "flight.yaml: the flight starts at [4.5, 4.5, 1], inside box #1 of the world (expected free space)",
    );
    let through = "speed: 2\nwaypoints: [[2, 4.5, 1], [8, 4.5, 1]]\n";
    assert_refused(
        &sim_with(WORLD, through),
        "the leg from waypoints[0] to waypoints[1] hits a surface at [4, 4.5, 1]",
    );
}

#[test]
fn unknown_scenes_and_missing_files_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "flight.yaml", FLIGHT);
    let scenes = "garage, factory, lab, deadend, mini";
    for (world, flight, words) in [
        (
            "hangar",
            "flight.yaml",
            format!(
                "unknown scene `hangar` (expected a world file or one of the scenes: {scenes})"
            ),
        ),
        (
            "worlds/nowhere.yaml",
            "flight.yaml",
            "worlds/nowhere.yaml: no such file or directory".into(),
        ),
        (
            "mini",
            "nowhere.yaml",
            "nowhere.yaml: no such file or directory".into(),
        ),
    ] {
        let run = airfar(dir.path(), &["sim", world, "--flight", flight, "-o", "out"]);
        assert_refused(&run, &words);
    }
    let args = [
        "sim",
        "mini",
        "--flight",
        "flight.yaml",
        "-o",
        "out",
        "--sensor",
        "sonar",
    ];
    let run = airfar(dir.path(), &args);
    assert_eq!(run.code, Some(2), "clap refuses it: {}", run.stderr);
}
