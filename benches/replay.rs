//! Replay throughput and peak memory (issue: ≥ 40 frames/s on the garage bags with the default
//! config): `airfar replay`'s whole loop, outputs included, over the bundled `garage_mini` and
//! the built `garage` and `factory` datasets. Each dataset runs in a child process of its own,
//! so the peak resident memory it reports is that dataset's alone.
//!
//! `cargo bench --bench replay`; `AIRFAR_BENCH_RUNS=N` sets the runs per dataset (3), and
//! `AIRFAR_BENCH_SCENES=garage,...` the datasets.

mod common;

use airfar::planner::Config;
use airfar::replay::{replay, ReplayOptions};
use std::process::Command;
use std::time::Instant;

const ONE: &str = "AIRFAR_BENCH_REPLAY_ONE";

fn main() {
    if let Ok(name) = std::env::var(ONE) {
        return run_one(&name);
    }
    let exe = std::env::current_exe().expect("the bench knows its own path");
    for name in common::scenes("garage_mini,garage,factory") {
        let status = Command::new(&exe)
            .env(ONE, &name)
            .status()
            .expect("the bench runs itself");
        assert!(status.success(), "{name}: the replay failed");
    }
}

/// Peak resident memory of this process so far, MB (Linux; None elsewhere).
fn peak_rss_mb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

fn run_one(name: &str) {
    let Some(bag) = common::built_dataset(name) else {
        return;
    };
    let runs = common::env_number("AIRFAR_BENCH_RUNS", 3);
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get().min(8));
    let options = ReplayOptions {
        threads,
        ..ReplayOptions::default()
    };
    let out = tempfile::tempdir().expect("a scratch directory");
    let mut rates = Vec::new();
    let mut frames = 0;
    for run in 0..runs {
        let dir = out.path().join(format!("run{run}"));
        let clock = Instant::now();
        let summary = replay(&bag, &dir, Config::default(), &options, |_| {})
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let seconds = clock.elapsed().as_secs_f64();
        frames = summary.frames;
        rates.push(frames as f64 / seconds);
    }
    rates.sort_by(f64::total_cmp);
    let median = rates[rates.len() / 2];
    println!(
        "{name}: {frames} frames on {threads} threads, {runs} runs: {:.1} frames/s median \
         (slowest {:.1}, fastest {:.1}); peak RSS {}",
        median,
        rates[0],
        rates[rates.len() - 1],
        peak_rss_mb().map_or("unknown".into(), |mb| format!("{mb:.0} MB")),
    );
}
