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

/// The planner config in the YAML file named by `AIRFAR_BENCH_CONFIG` (any key of the
/// defaults, as `airfar replay --config` takes), or the defaults when it is unset.
#[allow(dead_code)]
pub fn config() -> airfar::planner::Config {
    let Ok(path) = std::env::var("AIRFAR_BENCH_CONFIG") else {
        return airfar::planner::Config::default();
    };
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("AIRFAR_BENCH_CONFIG {path}: {e}"));
    let config: airfar::planner::Config = serde_yaml::from_str(&text)
        .unwrap_or_else(|e| panic!("AIRFAR_BENCH_CONFIG {path}: not a planner config: {e}"));
    config
        .validate()
        .unwrap_or_else(|e| panic!("AIRFAR_BENCH_CONFIG {path}: {e}"));
    config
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
