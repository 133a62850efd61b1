//! The ground truth the planner is measured against: Lazy Theta* over a dense voxel grid of the
//! same obstacles, tightened by local moves into a near-shortest any-angle path.

pub mod astar;
pub mod grid;
pub mod sight;
pub mod smooth;

pub use astar::{plan, GroundTruth};
pub use grid::Occupancy;
