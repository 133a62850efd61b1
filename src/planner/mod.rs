//! The Air-FAR algorithm as a pure state machine: layered polygon map, local and global 3-D
//! visibility graphs, path search and refinement. No I/O, no clock, no environment, no
//! unseeded randomness; `Planner::step` is the whole interface.

pub mod config;
pub mod fingerprint;
pub mod geom;
pub mod layers;
pub mod map;
pub mod parallel;
pub mod search;
pub mod step;
#[cfg(test)]
pub(crate) mod test_clouds;
pub mod vgraph;

pub use config::Config;
pub use layers::{build_layers, LayerStack};
pub use step::{Frame, Planner, StepReport};
pub use vgraph::{build_local_graph, LocalGraph};
