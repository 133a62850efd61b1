//! The shell that drives the pure planner over a bag: frames assembled from messages, and
//! (as it grows) the replay loop, recorder and fingerprints of a run.

pub mod frames;

pub use frames::{CloudFrame, FrameOptions, Frames, PoseAt};
