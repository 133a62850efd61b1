//! Bad input from the command line or the files it names: the errors that exit with status 2.

use std::path::Path;

/// A problem with what the user gave us, already worded as one line.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct BadInput(pub String);

/// Whether the error is the user's input (status 2) rather than a failure of ours (status 1).
pub fn is_bad_input(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.is::<airfar::bag::BagError>()
            || c.is::<BadInput>()
            || c.is::<airfar::sim::SimError>()
            || c.is::<airfar::planner::config::ConfigError>()
            || c.downcast_ref::<airfar::bench::BenchError>()
                .is_some_and(|e| e.is_bad_input())
            || c.downcast_ref::<airfar::export::ExportError>()
                .is_some_and(|e| e.is_bad_input())
            || c.downcast_ref::<airfar::snapshot::SnapshotError>()
                .is_some_and(|s| s.is_bad_input())
            || c.downcast_ref::<airfar::replay::ReplayError>()
                .is_some_and(|r| {
                    matches!(
                        r,
                        airfar::replay::ReplayError::Input(_) | airfar::replay::ReplayError::Bag(_)
                    )
                })
    })
}

/// `x,y,z` as three finite numbers.
pub fn parse_point(text: &str) -> Result<[f64; 3], String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let values: Vec<f64> = parts.iter().filter_map(|p| p.parse().ok()).collect();
    match values.as_slice() {
        [x, y, z] if parts.len() == 3 && values.iter().all(|v| v.is_finite()) => Ok([*x, *y, *z]),
        _ => Err(format!(
            "`{text}` is not a point (expected x,y,z in metres, e.g. 10,-2.5,1.5)"
        )),
    }
}

/// A planner config from a YAML file: every key optional, unknown keys refused.
pub fn load_config(path: Option<&Path>) -> anyhow::Result<airfar::planner::Config> {
    let Some(path) = path else {
        return Ok(airfar::planner::Config::default());
    };
    let text =
        std::fs::read_to_string(path).map_err(|e| BadInput(format!("{}: {e}", path.display())))?;
    let config: airfar::planner::Config = serde_yaml::from_str(&text)
        .map_err(|e| BadInput(format!("{}: not a planner config: {e}", path.display())))?;
    config
        .validate()
        .map_err(|e| BadInput(format!("{}: {e}", path.display())))?;
    Ok(config)
}

/// The progress line of a long command on stderr: a spinner with the frame count, hidden when
/// asked to be quiet or when stderr is not a terminal.
pub fn frame_spinner(quiet: bool) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if quiet || !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new_spinner();
    bar.set_style(
        indicatif::ProgressStyle::with_template("{spinner} frame {pos} {msg} [{elapsed}]")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_spinner()),
    );
    bar
}
