//! What the dataset benches share: their settings from the environment, and the built
//! datasets they run on.

use std::path::PathBuf;

/// The number in environment variable `name`, or `default` when it is unset or not a number.
pub fn env_number(name: &str, default: usize) -> usize {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// The scenes named in `AIRFAR_BENCH_SCENES` (comma-separated), or `default`.
pub fn scenes(default: &str) -> Vec<String> {
    std::env::var("AIRFAR_BENCH_SCENES")
        .unwrap_or_else(|_| default.into())
        .split(',')
        .map(str::to_string)
        .collect()
}

/// The bag directory of dataset `name` once `airfar dataset build` has made it; otherwise
/// None, after saying so.
pub fn built_dataset(name: &str) -> Option<PathBuf> {
    let bag = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("datasets")
        .join(name);
    if bag.join("metadata.yaml").exists() {
        Some(bag)
    } else {
        println!("{name}: not built (run `airfar dataset build {name}`); skipped");
        None
    }
}
