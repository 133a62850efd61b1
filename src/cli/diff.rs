//! `airfar diff RUN_A RUN_B`: two runs compared from their files, as a report or as JSON.

use super::input::BadInput;
use airfar::snapshot::diff::diff_runs;
use airfar::snapshot::report::render;
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, Args)]
pub struct DiffArgs {
    /// The first run directory (of `airfar replay`).
    run_a: PathBuf,
    /// The second run directory.
    run_b: PathBuf,
    /// One JSON object: identical, first_divergent_frame, frames, graph, config_changes.
    #[arg(long)]
    json: bool,
    /// Vertices that moved less than this are not listed as moved, mm.
    #[arg(long, default_value_t = 1.0, value_name = "MM")]
    tolerance_mm: f64,
}

pub fn run(args: DiffArgs) -> anyhow::Result<ExitCode> {
    if !(args.tolerance_mm.is_finite() && args.tolerance_mm >= 0.0) {
        return Err(BadInput(format!(
            "--tolerance-mm {}: expected a distance of 0 mm or more",
            args.tolerance_mm
        ))
        .into());
    }
    let diff = diff_runs(&args.run_a, &args.run_b, args.tolerance_mm)?;
    if args.json {
        println!("{}", serde_json::to_string(&diff)?);
    } else {
        let (a, b) = (args.run_a.display(), args.run_b.display());
        println!("A = {a}, B = {b}");
        for c in &diff.config_changes {
            println!("config: {} is {} in A, {} in B", c.key, c.a, c.b);
        }
        if let Some((sa, sb)) = &diff.bags {
            println!("bags: sha256 {sa} in A, {sb} in B");
        }
        if let Some((va, vb)) = &diff.airfar_versions {
            println!("airfar {va} made A, {vb} made B");
        }
        print!("{}", render(&diff.comparison, "A", "B"));
    }
    Ok(if diff.comparison.identical {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}
