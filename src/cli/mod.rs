//! Command-line definitions (clap derive) and the dispatch from a subcommand to its handler.

mod bag;
mod bench;
mod dataset;
mod diff;
mod export;
mod fly;
mod golden;
mod input;
mod plan;
mod replay;
mod sim;
mod step;
mod trace;

pub use input::is_bad_input;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Replay, snapshot-test and visually diff the Air-FAR aerial planner on ROS 2 bags.
#[derive(Debug, Parser)]
#[command(name = "airfar", version, about)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Read ROS 2 bags (rosbag2 directories or .mcap files) without a ROS install.
    #[command(subcommand)]
    Bag(bag::BagCommand),
    /// Replay a bag up to a frame, then plan to a goal and compare with the voxel ground truth (Lazy Theta*, tightened).
    Plan(plan::PlanArgs),
    /// The paper's tables on this machine: update time, search time and path quality on the simulated scenes, beside the voxel A*, RRT* and BIT*.
    Bench(bench::BenchArgs),
    /// Fly closed loop in a simulated world: the drone starts with no map and follows the path Air-FAR (or the voxel A*) plans on each frame, until the goal.
    Fly(fly::FlyArgs),
    /// Replay a bag through the planner, frame by frame, into a run directory.
    Replay(replay::ReplayArgs),
    /// Walk a bag frame by frame at a prompt (commands from stdin: n, goto, show, events, save).
    Step(step::StepArgs),
    /// The life of one vertex or edge in a run: made, moved, connected, removed, and why.
    Trace(trace::TraceArgs),
    /// Simulate a flight through a world (file or scene) and write its bag, or the world mesh.
    Sim(sim::SimArgs),
    /// Build and check the datasets listed in datasets/manifest.toml.
    #[command(subcommand)]
    Dataset(dataset::DatasetCommand),
    /// Golden files of whole replays: check every dataset against golden/, accept or review the candidates.
    #[command(subcommand)]
    Golden(golden::GoldenCommand),
    /// Compare two run directories from their files: identical, or the first divergent frame and what differs.
    Diff(diff::DiffArgs),
    /// Pictures of runs: a frame from above, alone or against a second run.
    #[command(subcommand)]
    Export(export::ExportCommand),
}

/// Runs the command; the exit code is 1 when a check or a comparison finds a difference.
pub fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    let done = match cli.command {
        Command::Bag(cmd) => bag::run(cmd),
        Command::Bench(args) => bench::run(args),
        Command::Plan(args) => plan::run(args),
        Command::Fly(args) => fly::run(args),
        Command::Replay(args) => replay::run(args),
        Command::Step(args) => step::run(args),
        Command::Trace(args) => trace::run(args),
        Command::Sim(args) => sim::run(args),
        Command::Dataset(cmd) => dataset::run(cmd),
        Command::Export(cmd) => export::run(cmd),
        Command::Golden(cmd) => return golden::run(cmd),
        Command::Diff(args) => return diff::run(args),
    };
    done.map(|()| ExitCode::SUCCESS)
}

/// True when the error is stdout closing under us (`airfar bag cat ... | head`).
pub fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

/// The error and its causes on one line, each said once: the library's errors name the file
/// and then give their cause's text themselves (`path: reason`), so a cause whose text the
/// line already ends with is not repeated.
pub fn one_line(e: &anyhow::Error) -> String {
    let mut line = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if line.ends_with(&text) {
            continue;
        }
        if !line.is_empty() {
            line.push_str(": ");
        }
        line.push_str(&text);
    }
    line
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_error_that_gives_its_cause_says_it_once() {
        let io = std::io::Error::from(std::io::ErrorKind::NotADirectory);
        let replay = airfar::replay::ReplayError::Io {
            path: "runs/x".into(),
            source: io,
        };
        let e = anyhow::Error::from(replay).context("writing the run");
        assert_eq!(one_line(&e), "writing the run: runs/x: not a directory");
    }
}
