//! What a dataset of the manifest gives a closed-loop flight: its world, its sensor as the
//! flight file configures it, and its route's two ends, known to be joined by a free way.

use crate::sim::dataset::Dataset;
use crate::sim::flight::FlightPlan;
use crate::sim::record::sensor_for;
use crate::sim::world::load_world_in;
use crate::sim::{read_flight_file, Sensor, SensorKind, SimError, World};
use nalgebra::Point3;
use std::path::Path;

pub struct Setup {
    pub world: World,
    /// The world's file (or scene), as messages name it.
    pub world_source: String,
    pub plan: FlightPlan,
    pub sensor_kind: SensorKind,
    pub sensor: Sensor,
}

impl Setup {
    /// The dataset's world, flight and sensor, with recipe paths relative to `base`.
    pub fn of_dataset(base: &Path, dataset: &Dataset) -> Result<Setup, SimError> {
        let world_source = base.join(&dataset.recipe.world).display().to_string();
        let world = load_world_in(Path::new(""), &world_source)?;
        let plan = read_flight_file(&base.join(&dataset.recipe.flight))?;
        let sensor_kind = dataset.recipe.sensor;
        Ok(Setup {
            sensor: sensor_for(&plan, sensor_kind),
            world,
            world_source,
            plan,
            sensor_kind,
        })
    }

    /// Where the dataset's flight starts.
    pub fn start(&self) -> Point3<f64> {
        self.plan.waypoints[0]
    }

    /// Where the dataset's flight ends: reachable, where its goal may not be.
    pub fn end(&self) -> Point3<f64> {
        *self.plan.waypoints.last().expect("a flight has waypoints")
    }
}
