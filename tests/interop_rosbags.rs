//! Interop with the Python `rosbags` library, both ways: its bags decode here to the values it
//! decodes, and our bags decode there (schemas, QoS, MCAP summary and all) to ours.

mod common;

use common::{airfar_lines, parse_lines, python, repo, write_sample_bag};
use std::process::Command;

#[test]
fn bags_written_by_rosbags_decode_to_the_same_values() {
    let fixtures = repo().join("tests/fixtures/rosbags");
    let mut seen = 0;
    for name in ["v9_all_types", "v8_basic", "big_endian_cdr"] {
        let dir = fixtures.join(name);
        let expected = std::fs::read_to_string(dir.join("expected.jsonl")).unwrap();
        let expected = parse_lines(&expected);
        let ours = airfar_lines(&dir);
        assert_eq!(ours.len(), expected.len(), "{name}: message count");
        for (i, (a, b)) in ours.iter().zip(&expected).enumerate() {
            assert_eq!(a, b, "{name}: message {i} differs");
        }
        seen += ours.len();
    }
    assert_eq!(seen, 25);
}

#[test]
fn bags_written_by_airfar_read_back_in_rosbags() {
    let Some(python) = python() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let bag = tmp.path().join("sample");
    write_sample_bag(&bag);
    let out = Command::new(&python)
        .arg(repo().join("tools/rosbags_dump.py"))
        .arg(&bag)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "rosbags_dump failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let theirs = parse_lines(&String::from_utf8(out.stdout).unwrap());
    let ours = airfar_lines(&bag);
    assert_eq!(ours.len(), 13);
    assert_eq!(theirs.len(), ours.len());
    for (i, (a, b)) in ours.iter().zip(&theirs).enumerate() {
        assert_eq!(a, b, "message {i}: airfar vs rosbags");
    }
}

#[test]
fn committed_fixtures_are_what_the_generator_writes() {
    let Some(python) = python() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let out = Command::new(&python)
        .arg(repo().join("tools/make_rosbags_fixtures.py"))
        .arg(tmp.path())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let committed = repo().join("tests/fixtures/rosbags");
    for name in ["v9_all_types", "v8_basic", "big_endian_cdr"] {
        for file in ["metadata.yaml", "expected.jsonl", &format!("{name}.mcap")] {
            let a = std::fs::read(committed.join(name).join(file)).unwrap();
            let b = std::fs::read(tmp.path().join(name).join(file)).unwrap();
            assert!(
                a == b,
                "{name}/{file}: regenerated fixture differs from the committed one"
            );
        }
    }
}
