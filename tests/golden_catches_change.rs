//! The goldens catch an algorithm change: a slightly perturbed parameter fails `golden check`
//! at a named first divergent frame, `airfar diff` of the two runs names the same frame, an
//! unchanged replay passes, and candidates can be reviewed, rejected and accepted.

mod common;

use airfar::planner::Config;
use common::runs::{airfar_with_input as airfar, replay_garage_mini, root};
use std::path::{Path, PathBuf};
use std::process::Output;

fn text(out: &Output) -> String {
    format!(
        "status {:?}\n{}\n{}",
        out.status.code(),
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

/// garage_mini's golden copied into a scratch golden folder of its own.
fn scratch_golden(tmp: &Path) -> PathBuf {
    let golden = tmp.join("golden");
    let dir = golden.join("garage_mini");
    std::fs::create_dir_all(&dir).unwrap();
    for entry in std::fs::read_dir(root().join("golden/garage_mini")).unwrap() {
        let path = entry.unwrap().path();
        std::fs::copy(&path, dir.join(path.file_name().unwrap())).unwrap();
    }
    golden
}

fn write_config(tmp: &Path, name: &str, yaml: &str) -> PathBuf {
    let path = tmp.join(name);
    std::fs::write(&path, yaml).unwrap();
    path
}

fn check(golden: &Path, config: Option<&Path>) -> Output {
    let mut args = vec![
        "golden",
        "check",
        "garage_mini",
        "--golden",
        golden.to_str().unwrap(),
    ];
    if let Some(c) = config {
        args.extend(["--config", c.to_str().unwrap()]);
    }
    airfar(&args, "")
}

fn first_divergent_frame(report: &str) -> u64 {
    let at = report
        .find("first divergent frame: ")
        .unwrap_or_else(|| panic!("no first divergent frame in:\n{report}"));
    report[at + 23..]
        .split(|c: char| !c.is_ascii_digit())
        .next()
        .and_then(|n| n.parse().ok())
        .unwrap()
}

fn replay(out: &Path, config: Option<&Path>) {
    match config {
        Some(c) => replay_garage_mini(out, &["--config", c.to_str().unwrap()]),
        None => replay_garage_mini(out, &[]),
    }
}

fn diff_json(a: &Path, b: &Path) -> (Option<i32>, serde_json::Value) {
    let out = airfar(
        &["diff", a.to_str().unwrap(), b.to_str().unwrap(), "--json"],
        "",
    );
    let json =
        serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("{e}: {}", text(&out)));
    (out.status.code(), json)
}

fn golden_bytes(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut files: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| !p.to_string_lossy().ends_with(".new") && !p.ends_with("review.png"))
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read(&p).unwrap(),
            )
        })
        .collect();
    files.sort();
    files
}

/// Checks `yaml` against the golden, then diffs the two replays; returns the frame both name.
fn caught(tmp: &Path, yaml: &str) -> u64 {
    let golden = scratch_golden(tmp);
    let before = golden_bytes(&golden.join("garage_mini"));
    let config = write_config(tmp, "perturbed.yaml", yaml);
    let out = check(&golden, Some(&config));
    let report = text(&out);
    assert_eq!(out.status.code(), Some(1), "{report}");
    assert!(report.contains("garage_mini: DIFFERS"), "{report}");
    assert!(
        report.contains("config hash"),
        "the report notes the config: {report}"
    );
    let frame = first_divergent_frame(&report);
    assert!(report.contains("graph at frame"), "{report}");
    // The golden keeps no graph at that frame; what this replay did there is shown instead.
    assert!(
        report.contains(&format!("this replay alone at frame {frame}, from ")),
        "{report}"
    );
    let dir = golden.join("garage_mini");
    assert!(dir.join("summary.txt.new").is_file(), "{report}");
    // A picture of golden against this replay comes with the candidate, and goes with it.
    let picture = tiny_skia::Pixmap::load_png(dir.join("review.png")).expect("review.png");
    assert!(picture.width() >= 480);
    assert!(report.contains("picture of frame"), "{report}");
    assert_eq!(
        golden_bytes(&dir),
        before,
        "a check never touches the golden itself"
    );

    let (a, b) = (tmp.join("a"), tmp.join("b"));
    replay(&a, None);
    replay(&b, Some(&config));
    let (status, json) = diff_json(&a, &b);
    assert_eq!(status, Some(1));
    assert_eq!(json["identical"], false);
    assert_eq!(
        json["first_divergent_frame"], frame,
        "diff and golden check agree"
    );
    assert_eq!(json["frames"][0]["frame"], frame);
    assert_eq!(
        json["graph"]["frame"], frame,
        "runs give the graph at the divergence itself"
    );
    assert_eq!(json["graph"]["at_divergence"], true);

    // Unchanged, the same golden passes, and the stale candidate goes.
    let out = check(&golden, None);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    assert!(
        text(&out).contains("garage_mini: ok, 40 frames"),
        "{}",
        text(&out)
    );
    assert!(!dir.join("summary.txt.new").exists());
    assert!(!dir.join("review.png").exists());
    let (status, json) = diff_json(&a, &a);
    assert_eq!((status, json["identical"].clone()), (Some(0), true.into()));
    assert_eq!(json["first_divergent_frame"], serde_json::Value::Null);
    frame
}

#[test]
fn a_merge_radius_five_percent_wider_is_caught_at_a_named_frame() {
    let tmp = tempfile::tempdir().unwrap();
    let radius = Config::default().match_radius * 1.05;
    let frame = caught(tmp.path(), &format!("match_radius: {radius}\n"));
    // The merge radius decides the very first merge.
    assert_eq!(frame, 0);
}

#[test]
fn one_more_miss_before_removal_is_caught_where_the_first_removal_was() {
    let tmp = tempfile::tempdir().unwrap();
    let misses = Config::default().remove_after_misses + 1;
    let frame = caught(tmp.path(), &format!("remove_after_misses: {misses}\n"));
    // Nothing can be removed before it has been missed that often: the divergence is later.
    assert!(frame >= u64::from(misses) - 1, "frame {frame}");
}

#[test]
fn candidates_are_reviewed_rejected_and_accepted() {
    let tmp = tempfile::tempdir().unwrap();
    let golden = scratch_golden(tmp.path());
    let dir = golden.join("garage_mini");
    let original = golden_bytes(&dir);
    let misses = Config::default().remove_after_misses + 1;
    let config = write_config(
        tmp.path(),
        "p.yaml",
        &format!("remove_after_misses: {misses}\n"),
    );
    let g = golden.to_str().unwrap();

    assert_eq!(check(&golden, Some(&config)).status.code(), Some(1));
    // Skip leaves the candidate, reject removes it and keeps the golden.
    let out = airfar(&["golden", "review", "--golden", g], "s\n");
    assert!(
        text(&out).contains("0 accepted, 0 rejected, 1 skipped"),
        "{}",
        text(&out)
    );
    assert!(
        text(&out).contains("first divergent frame"),
        "{}",
        text(&out)
    );
    assert!(dir.join("summary.txt.new").is_file());
    let out = airfar(&["golden", "review", "--golden", g], "r\n");
    assert!(
        text(&out).contains("0 accepted, 1 rejected"),
        "{}",
        text(&out)
    );
    assert!(!dir.join("summary.txt.new").exists());
    assert_eq!(golden_bytes(&dir), original);

    // Accepted, the perturbed replay is the golden and the default one differs.
    assert_eq!(check(&golden, Some(&config)).status.code(), Some(1));
    let out = airfar(&["golden", "update", "garage_mini", "--golden", g], "");
    assert!(out.status.success(), "{}", text(&out));
    assert_ne!(golden_bytes(&dir), original);
    assert_eq!(check(&golden, Some(&config)).status.code(), Some(0));
    assert_eq!(check(&golden, None).status.code(), Some(1));
    let out = airfar(&["golden", "review", "--golden", g], "a\n");
    assert!(text(&out).contains("1 accepted"), "{}", text(&out));
    assert_eq!(
        golden_bytes(&dir),
        original,
        "accepting the default brings the original back"
    );
}
