//! The mapping flight, replayed with each graph update timed, and the whole mapped area as one
//! layer stack: the known obstacles every query of a scene plans against.

use super::{ms_since, BenchError};
use crate::bag::Bag;
use crate::planner::layers::build_layers;
use crate::planner::search::SearchBase;
use crate::planner::{Config, Frame, LayerStack, Planner};
use crate::replay::{FrameOptions, Frames};
use nalgebra::Point3;
use std::path::Path;
use std::time::Instant;

/// A scene after its mapping flight.
pub struct Mapped {
    pub planner: Planner,
    /// Where the robot was at each frame.
    pub route: Vec<Point3<f64>>,
    /// Each frame's graph update (layers, local graph, merge), ms.
    pub update_ms: Vec<f64>,
    /// The smallest and largest corner of the route's bounding box.
    pub route_min: Point3<f64>,
    pub route_max: Point3<f64>,
}

/// Replays every frame of `bag` through a planner, timing `Planner::update`; the bag's own goals
/// are left out, as the queries bring theirs.
pub fn map_flight(bag: &Bag, bag_dir: &Path, config: &Config) -> Result<Mapped, BenchError> {
    let mut planner = Planner::new(config.clone());
    let mut route = Vec::new();
    let mut update_ms = Vec::new();
    for frame in Frames::new(bag, FrameOptions::default())? {
        let frame = Frame {
            goal: None,
            ..frame?
        };
        let clock = Instant::now();
        let mut report = planner.update(&frame);
        update_ms.push(ms_since(clock));
        planner.search(&frame, &mut report);
        route.push(frame.robot);
    }
    if route.is_empty() {
        return Err(BenchError::Input(format!(
            "{}: no frame could be assembled from /registered_scan and /state_estimation",
            bag_dir.display()
        )));
    }
    let (route_min, route_max) = route.iter().fold(
        (Point3::from([f64::MAX; 3]), Point3::from([f64::MIN; 3])),
        |(lo, hi), p| (lo.inf(p), hi.sup(p)),
    );
    Ok(Mapped {
        planner,
        route,
        update_ms,
        route_min,
        route_max,
    })
}

/// Beyond the route's box, how far the whole map reaches across, m: as far as the LiDAR's
/// window saw.
pub const MARGIN_M: f64 = 30.0;

/// The mapped area as one layer stack, and the mapped graph ready to search on it.
pub struct WholeMap {
    pub stack: LayerStack,
    /// The planner's config with a window that holds the whole area.
    pub config: Config,
    pub base: SearchBase,
}

impl WholeMap {
    pub fn of(mapped: &Mapped) -> WholeMap {
        let (lo, hi) = (mapped.route_min, mapped.route_max);
        let centre = nalgebra::center(&lo, &hi);
        let side = (hi.x - lo.x).max(hi.y - lo.y) + 2.0 * MARGIN_M;
        let planner = &mapped.planner;
        let config = Config {
            window_size: side,
            window_below: centre.z + 1.0,
            window_above: (hi.z - centre.z) + 6.0,
            ..planner.config.clone()
        };
        let points = planner.map.points_in(
            [
                centre.x - side / 2.0,
                centre.y - side / 2.0,
                f64::NEG_INFINITY,
            ],
            [centre.x + side / 2.0, centre.y + side / 2.0, f64::INFINITY],
        );
        let stack = build_layers(&points, &centre, &config);
        let base = SearchBase::new(&planner.graph, &stack);
        WholeMap {
            stack,
            config,
            base,
        }
    }
}
