//! An update interrupted half way (a write that fails) leaves the old golden byte for byte as
//! it was, leaves no temporary file, and keeps the candidate for the next try.

use airfar::planner::Config;
use airfar::snapshot::golden::{accept, accept_with, check, CheckOptions, Verdict};
use std::io::Write;
use std::path::{Path, PathBuf};

fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut all: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read(&p).unwrap(),
            )
        })
        .collect();
    all.sort();
    all
}

#[test]
fn a_failing_write_leaves_the_old_golden_byte_identical() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("garage_mini");
    std::fs::create_dir_all(&dir).unwrap();
    for entry in std::fs::read_dir(root.join("golden/garage_mini")).unwrap() {
        let path = entry.unwrap().path();
        std::fs::copy(&path, dir.join(path.file_name().unwrap())).unwrap();
    }
    let options = CheckOptions {
        config: Config {
            remove_after_misses: Config::default().remove_after_misses + 1,
            ..Config::default()
        },
        tolerance_mm: 1.0,
        threads: 2,
        new_snapshot_frames: Vec::new(),
        scratch: tmp.path().to_path_buf(),
    };
    let bag = root.join("datasets/garage_mini");
    let checked = check("garage_mini", &bag, &dir, &options).unwrap();
    assert!(matches!(checked.verdict, Verdict::Differs(_)));
    assert!(!checked.written.is_empty());
    let before = files(&dir);

    let half_then_fail = |file: &mut std::fs::File, bytes: &[u8]| {
        file.write_all(&bytes[..bytes.len() / 2])?;
        Err(std::io::Error::other("disk full (simulated)"))
    };
    let err = accept_with(&dir, &half_then_fail).unwrap_err();
    assert!(err.to_string().contains("disk full"), "{err}");
    assert_eq!(
        files(&dir),
        before,
        "golden, candidates and nothing else, as they were"
    );

    // The next update completes it.
    let replaced = accept(&dir).unwrap();
    assert_eq!(replaced.len(), checked.written.len());
    for (path, (name, bytes)) in checked.written.iter().zip(
        before
            .iter()
            .filter(|(n, _)| n.ends_with(".new"))
            .map(|(n, b)| (n.trim_end_matches(".new"), b)),
    ) {
        assert!(path.ends_with(format!("{name}.new")));
        assert_eq!(&std::fs::read(dir.join(name)).unwrap(), bytes);
    }
    assert!(files(&dir).iter().all(|(n, _)| !n.ends_with(".new")));
}
