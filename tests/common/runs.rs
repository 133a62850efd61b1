//! Helpers for the tests that replay the committed garage_mini flight and look at the run:
//! the checkout's root, the binary, and a replay into a scratch directory.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// `airfar <args>` from the checkout's root, with `stdin` as its input.
pub fn airfar_with_input(args: &[&str], stdin: &str) -> Output {
    use std::io::Write;
    let mut child = Command::new(env!("CARGO_BIN_EXE_airfar"))
        .current_dir(root())
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(stdin.as_bytes())
        .unwrap();
    child.wait_with_output().unwrap()
}

pub fn airfar(args: &[&str]) -> Output {
    airfar_with_input(args, "")
}

/// `airfar <args>`, which must succeed; panics with its stderr if it does not.
pub fn airfar_ok(args: &[&str]) -> Output {
    let done = airfar(args);
    assert!(
        done.status.success(),
        "airfar {}: {}",
        args.join(" "),
        String::from_utf8_lossy(&done.stderr)
    );
    done
}

/// Replays datasets/garage_mini into `out` with `extra` options; panics with stderr if it fails.
pub fn replay_garage_mini(out: &Path, extra: &[&str]) {
    let bag = root().join("datasets/garage_mini");
    let mut args = vec![
        "replay",
        bag.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--quiet",
    ];
    args.extend(extra);
    airfar_ok(&args);
}
