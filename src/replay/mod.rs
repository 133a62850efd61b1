//! The shell that drives the pure planner over a bag: frames assembled from messages, the
//! replay loop that times and records them, canonical snapshots and checkpoints.

pub mod canonical;
pub mod files;
pub mod frames;
pub mod outputs;
pub mod recorder;
pub mod run;
pub mod session;
pub mod tf;
pub mod timing;
pub mod trace;

pub use frames::{CloudFrame, FrameOptions, Frames, PoseAt};
pub use run::{replay, ReplayError, ReplayOptions, RunFile, RunFrame, RunSummary};
pub use session::{RunSource, Session};
pub use tf::{TfBuffer, TfInputError, TfLimits, TfLookupError};
