//! Helpers of the simulator's integration tests: the repository, the `airfar` binary, and
//! the shared data folder.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub fn datasets() -> PathBuf {
    repo().join("datasets")
}

/// What a run of the binary did.
pub struct Run {
    pub code: Option<i32>,
    pub stdout: String,
    pub stderr: String,
}

/// Runs `airfar` with `args` in `dir`.
pub fn airfar(dir: &Path, args: &[&str]) -> Run {
    let out = Command::new(env!("CARGO_BIN_EXE_airfar"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("runs airfar");
    Run {
        code: out.status.code(),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// Asserts the run failed as bad input: status 2 and one line on stderr holding `words`.
pub fn assert_refused(run: &Run, words: &str) {
    assert_eq!(run.code, Some(2), "stderr: {}", run.stderr);
    let lines: Vec<&str> = run.stderr.lines().collect();
    assert_eq!(lines.len(), 1, "one line expected, got {:?}", run.stderr);
    assert!(
        lines[0].contains(words),
        "{:?} should say {words:?}",
        lines[0]
    );
}

/// `../shared/data` or `AIRFAR_SHARED_DATA`; None (after saying so) when it is missing,
/// except under CI=true where a missing folder fails the test.
pub fn shared_data() -> Option<PathBuf> {
    let dir = std::env::var_os("AIRFAR_SHARED_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| repo().join("../shared/data"));
    if dir.exists() {
        return Some(dir);
    }
    assert!(
        std::env::var("CI").map_or(true, |v| v != "true"),
        "CI=true but the shared data is missing at {}",
        dir.display()
    );
    eprintln!("did not run: no shared data at {}", dir.display());
    None
}
