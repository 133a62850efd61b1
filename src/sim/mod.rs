//! The deterministic world and sensor simulator: worlds (files or seeded scenes), a BVH ray
//! caster, LiDAR and depth-camera models, scripted flights, and the bags and datasets made
//! from them. Same inputs give the same bag bytes, run after run.
//!
//! Flow: `world` (+ `scenes`) → `raycast` → `sensor` (`lidar`, `depth`) driven by `flight`
//! → `record` writes a bag → `dataset` builds and checks the committed ones. A closed-loop
//! flight (`closed_loop`, `follow`) asks a pilot from outside for the path at every frame.

pub mod closed_loop;
pub mod dataset;
pub mod depth;
pub mod error;
pub mod files;
pub mod flight;
pub mod follow;
pub mod lidar;
pub mod mesh;
pub mod noise;
pub mod obj;
pub mod ply;
pub mod raycast;
pub mod record;
pub mod scenes;
pub mod sensor;
pub mod world;

pub use closed_loop::{fly, Ending, Flown, FlyError, Mission, Steer};
pub use error::SimError;
pub use flight::{read_flight_file, BodyState, FlightPlan, Flyer};
pub use follow::Limits;
pub use mesh::Mesh;
pub use ply::{read_ply_points, write_ply};
pub use raycast::{Hit, Raycaster};
pub use record::{record, Recorded};
pub use sensor::{Sensor, SensorKind};
pub use world::{load_world, read_world_file, World};
