//! A replay is reproducible: twice, on 1 and 2 threads, resumed from a checkpoint, and with
//! equal-time messages stored in another order, the fingerprint chain is the same; so are the
//! output files.

mod common;

use common::fingerprint_chain;
use common::flight::{write_flight, TieOrder, FRAMES};
use std::path::Path;
use std::process::Command;

fn replay(bag: &Path, out: &Path, extra: &[&str]) -> Vec<String> {
    let status = Command::new(env!("CARGO_BIN_EXE_airfar"))
        .arg("replay")
        .arg(bag)
        .arg("-o")
        .arg(out)
        .args(extra)
        .output()
        .unwrap();
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    fingerprint_chain(out)
}

#[test]
fn replays_agree_across_runs_threads_resumes_and_storage_order() {
    let tmp = tempfile::tempdir().unwrap();
    let bag = tmp.path().join("flight");
    write_flight(&bag, TieOrder::CloudFirst);
    let run = |name: &str, extra: &[&str]| replay(&bag, &tmp.path().join(name), extra);
    let first = run("a", &["--snapshot-every", "4"]);
    assert_eq!(first.len(), FRAMES as usize);
    // The default is one thread a core: name both counts, whatever this machine has.
    assert_eq!(
        run("b", &["--threads", "1"]),
        first,
        "a second replay, one thread"
    );
    assert_eq!(run("c", &["--threads", "2"]), first, "two threads");
    // The files written on the recorder thread come out byte for byte the same too.
    for file in ["outputs.mcap", "events.jsonl"] {
        let bytes = |run: &str| std::fs::read(tmp.path().join(run).join(file)).unwrap();
        assert_eq!(bytes("b"), bytes("c"), "{file}, 1 and 2 threads");
    }
    // From the checkpoint after frame 3, the rest of the chain is the same.
    let checkpoint = tmp.path().join("a/checkpoints/3");
    assert!(checkpoint.join("planner.json").exists());
    let resumed = run("d", &["--resume-from", checkpoint.to_str().unwrap()]);
    assert_eq!(resumed, first[4..].to_vec(), "resumed after frame 3");
    // Equal log times written the other way round.
    let other = tmp.path().join("flight_odom_first");
    write_flight(&other, TieOrder::OdometryFirst);
    assert_eq!(
        replay(&other, &tmp.path().join("e"), &[]),
        first,
        "storage order"
    );
    // The chain is not trivially constant: the graph changes as the drone flies.
    let distinct: std::collections::BTreeSet<&str> =
        first.iter().map(|l| l.split(' ').nth(1).unwrap()).collect();
    assert_eq!(distinct.len(), first.len());
}

#[test]
fn a_run_directory_holds_what_a_user_looks_for() {
    let tmp = tempfile::tempdir().unwrap();
    let bag = tmp.path().join("flight");
    write_flight(&bag, TieOrder::CloudFirst);
    let out = tmp.path().join("run");
    let output = Command::new(env!("CARGO_BIN_EXE_airfar"))
        .args([
            "replay",
            bag.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--snapshot-every",
            "5",
        ])
        .output()
        .unwrap();
    let stdout = String::from_utf8(output.stdout).unwrap();
    assert!(
        stdout.starts_with(&format!("replayed {FRAMES} frames")),
        "{stdout}"
    );
    assert!(stdout.contains("outputs.mcap"), "{stdout}");
    let run = common::run_record(&out);
    let last = &run["frames"][FRAMES as usize - 1];
    assert_eq!(last["outcome"], "found");
    assert!(last["path_len_m"].as_f64().unwrap() > 10.0);
    assert!(last["vertices"].as_u64().unwrap() > 8);
    assert_eq!(run["bag_files"][0]["name"], "flight_0.mcap");
    assert_eq!(run["bag_files"][0]["sha256"].as_str().unwrap().len(), 64);
    assert_eq!(run["config"]["resolution"], 0.15);
    let events = std::fs::read_to_string(out.join("events.jsonl")).unwrap();
    let first: serde_json::Value = serde_json::from_str(events.lines().next().unwrap()).unwrap();
    assert_eq!(first["frame"], 0);
    assert_eq!(first["event"], "vertex_created");
    assert_eq!(first["reason"], "new_corner");
    let snaps: Vec<_> = std::fs::read_dir(out.join("snapshots"))
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(snaps.len(), 2, "frames 4 and 9: {snaps:?}");
    let bag = airfar::bag::Bag::open(out.join("outputs.mcap")).unwrap();
    let topics: Vec<&str> = bag.topics.iter().map(|t| t.name.as_str()).collect();
    assert_eq!(
        topics,
        [
            "/airfar/path",
            "/airfar/path_initial",
            "/airfar/graph",
            "/airfar/polygons"
        ]
    );
    assert_eq!(bag.message_count(), 4 * FRAMES as u64);
    for m in bag.messages() {
        assert!(m.decode().unwrap().is_some());
    }
}

#[test]
fn step_walks_a_flight_from_a_script_and_trace_tells_a_vertex_life() {
    let tmp = tempfile::tempdir().unwrap();
    let bag = tmp.path().join("flight");
    write_flight(&bag, TieOrder::CloudFirst);
    let save = tmp.path().join("saved");
    let script = format!(
        "n\nn 2\nshow\nshow vertex 1\nevents\ngoto 6\ngoto 2\nfoo\nsave {}\nquit\n",
        save.display()
    );
    let mut child = Command::new(env!("CARGO_BIN_EXE_airfar"))
        .args(["step", bag.to_str().unwrap()])
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    use std::io::Write;
    child
        .stdin
        .take()
        .unwrap()
        .write_all(script.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert!(lines[0].starts_with("frame 0 stamp"), "{text}");
    assert!(lines[1].starts_with("frame 2 stamp"), "{text}");
    assert_eq!(lines[1], lines[2], "show repeats the summary");
    assert!(lines[3].starts_with("vertex 1: layer"), "{text}");
    assert!(text.contains("frame 6 stamp"), "{text}");
    assert!(
        text.contains("already at frame 6 (frames only go forward"),
        "{text}"
    );
    assert!(text.contains("unknown command `foo`"), "{text}");
    assert!(text.contains("saved the state after frame 6"), "{text}");
    // The saved state resumes a replay exactly where the prompt left it.
    let full = replay(&bag, &tmp.path().join("full"), &[]);
    let resumed = replay(
        &bag,
        &tmp.path().join("resumed"),
        &["--resume-from", save.to_str().unwrap()],
    );
    assert_eq!(resumed, full[7..].to_vec());
    // Vertex 1's life, from the run's events.
    let trace = Command::new(env!("CARGO_BIN_EXE_airfar"))
        .args([
            "trace",
            tmp.path().join("full").to_str().unwrap(),
            "vertex",
            "1",
        ])
        .output()
        .unwrap();
    let t = String::from_utf8(trace.stdout).unwrap();
    assert!(t.starts_with("vertex 1 in "), "{t}");
    assert!(t.contains("frame 0: vertex 1 created on layer"), "{t}");
    assert!(t.contains("edge 1–"), "{t}");
    let none = Command::new(env!("CARGO_BIN_EXE_airfar"))
        .args([
            "trace",
            tmp.path().join("full").to_str().unwrap(),
            "vertex",
            "999999",
        ])
        .output()
        .unwrap();
    assert_eq!(none.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&none.stderr).contains("no events for vertex 999999"));
}
