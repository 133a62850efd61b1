//! `airfar trace`: the life of one vertex or edge in a run, from its events.jsonl.

use super::input::BadInput;
use airfar::replay::trace::{describe, read_events, touches_edge, touches_vertex};
use airfar::replay::ReplayError;
use clap::{Args, Subcommand};
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct TraceArgs {
    /// A run directory written by `airfar replay`.
    run: PathBuf,
    #[command(subcommand)]
    what: TraceWhat,
}

#[derive(Debug, Subcommand)]
enum TraceWhat {
    /// Every event of one vertex: created, moved, its edges, removed.
    Vertex { id: u64 },
    /// Every event of one edge, and of its two vertices' creation and removal.
    Edge { a: u64, b: u64 },
}

pub fn run(args: TraceArgs) -> anyhow::Result<()> {
    let events = read_events(&args.run).map_err(|e| match e {
        ReplayError::Io { path, source } if source.kind() == std::io::ErrorKind::NotFound => {
            anyhow::Error::new(BadInput(format!(
                "{}: not found (expected a run directory written by `airfar replay`)",
                path.display()
            )))
        }
        ReplayError::Input(m) => anyhow::Error::new(BadInput(m)),
        other => anyhow::Error::new(other),
    })?;
    let (title, lines): (String, Vec<String>) = match args.what {
        TraceWhat::Vertex { id } => (
            format!("vertex {id}"),
            events
                .iter()
                .filter(|l| touches_vertex(&l.event, id))
                .map(describe)
                .collect(),
        ),
        TraceWhat::Edge { a, b } => (
            format!("edge {}–{}", a.min(b), a.max(b)),
            events
                .iter()
                .filter(|l| touches_edge(&l.event, a, b))
                .map(describe)
                .collect(),
        ),
    };
    if lines.is_empty() {
        return Err(BadInput(format!("{}: no events for {title}", args.run.display())).into());
    }
    println!("{title} in {}: {} events", args.run.display(), lines.len());
    for l in lines {
        println!("  {l}");
    }
    Ok(())
}
