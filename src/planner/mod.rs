//! The Air-FAR algorithm as a pure function of its inputs: layered polygon map, local 3-D
//! visibility graph. No I/O, no clock, no environment, no unseeded randomness.

pub mod config;
pub mod geom;
pub mod layers;
pub mod vgraph;

pub use config::Config;
pub use layers::{build_layers, LayerStack};
pub use vgraph::{build_local_graph, LocalGraph};
