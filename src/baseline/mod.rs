//! The ground truth the planner is measured against: dense voxel A* over the same obstacles,
//! made any-angle by string pulling (the paper's A* baseline).

pub mod astar;
pub mod grid;

pub use astar::{plan, GroundTruth};
pub use grid::Occupancy;
