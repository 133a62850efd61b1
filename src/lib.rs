//! airfar: replay, snapshot-test and visually diff the Air-FAR aerial planner on logged
//! ROS 2 bags; this crate is the library under the `airfar` command.

pub mod bag;
pub mod baseline;
pub mod bench;
pub mod export;
pub mod fly;
pub mod planner;
pub mod replay;
pub mod sim;
pub mod snapshot;
