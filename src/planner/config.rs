//! Every parameter of the planner with its unit and default; the defaults follow the paper
//! (0.15 m resolution, a 60 × 60 m local window) and the original implementation's settings.

use serde::{Deserialize, Serialize};

/// What the layers of a frame are built from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MapMemory {
    /// Every cloud so far, voxelized at the resolution (the original's world grid).
    Accumulate,
    /// The frame's own cloud only: what is not in it is not known.
    Frame,
}

/// Planner parameters. Lengths in metres, angles in degrees, budgets in counts of work.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Config {
    /// Raster cell size of every layer and voxel size of the map, m. Paper: 0.15.
    pub resolution: f64,
    /// Whether obstacles seen earlier are remembered.
    pub map_memory: MapMemory,
    /// Side of the square local window around the robot, m. Paper: 60.
    pub window_size: f64,
    /// How far below the robot layers are built, m.
    pub window_below: f64,
    /// How far above the robot layers are built, m.
    pub window_above: f64,
    /// Vertical distance between layer heights, m; layer k sits at z = k × spacing.
    /// Original default `layer_resoltion`: 0.75.
    pub layer_spacing: f64,
    /// Thickness of the slab of points that forms one layer, centred on its height, m.
    /// Thicker than the spacing, so an obstacle also blocks the layers just above and below
    /// it: the drone's own height. The original gathers three layers' worth (2.25 at 0.75).
    pub slab_thickness: f64,
    /// Height of the ground, m. Points below `ground_z + ground_clearance` are not obstacles
    /// and no layer is built there: the drone does not fly through the floor.
    pub ground_z: f64,
    /// See `ground_z`, m. The original drops returns within 0.2 of the ground.
    pub ground_clearance: f64,
    /// Half-width of the drone; obstacles are inflated by it, m.
    pub robot_radius: f64,
    /// A cell is occupied when at least this many points fall in it.
    pub min_points_per_cell: u32,
    /// Contours enclosing less than this area are dropped, m².
    pub min_polygon_area: f64,
    /// Douglas–Peucker tolerance, m.
    pub simplify_epsilon: f64,
    /// Obstacles with a perimeter up to this are pillars, m, measured before inflation (the
    /// inflated ring's perimeter less 8 × robot_radius). Original: 3.0.
    pub pillar_perimeter: f64,
    /// Surface directions are taken where the contour leaves this circle, m. Original: 0.75.
    pub around_distance: f64,
    /// A vertex whose two surface directions are within this of opposite is a wall, deg.
    /// Original: 15.
    pub wall_angle: f64,
    /// Vertical contour connections: neighbours per vertex on the layer above. Original: 2.
    pub vertical_k: usize,
    /// Vertical contour connections: search radius in the plane, m. Original: 2.0.
    pub vertical_radius: f64,
    /// Vertical contour connections only join corners whose bisectors turn by at most this,
    /// deg: the same corner of the same obstacle, one layer up. The original: cos > 0.5.
    pub vertical_max_turn: f64,
    /// An edge may enter a corner's obstacle wedge by at most this, deg. Original: 12.
    pub free_cone_margin: f64,
    /// Visibility edges steeper than this from horizontal are not made, deg. Original: 30.
    pub max_edge_slope: f64,
    /// Vertically connected vertices one vertex's walk visits, at most (Alg. 1's BFS from all
    /// it sees on its layer, farthest first). At 12, half the inter-layer tests of 32 on the
    /// garage benchmark frame, and no query of the quality bench gets longer.
    pub vertical_bfs_budget: usize,
    /// Sample vertices added per frame (paper: typically fewer than five).
    pub sample_vertices: usize,
    /// Draws allowed to find the sample vertices in free space.
    pub sample_attempts: usize,
    /// A local vertex matches a global one of the same layer within this distance, m; no two
    /// global vertices of a layer are ever closer. The original merges nodes within 0.75.
    pub match_radius: f64,
    /// Observations a global vertex's position is averaged over.
    pub position_filter: usize,
    /// A global vertex the window should have seen but did not is removed after this many
    /// frames in a row. Original `clear_dumper_thred`: 4.
    pub remove_after_misses: u32,
    /// An edge in view that the local graph does not make is removed after this many frames
    /// in a row (at once when an obstacle blocks it). The original votes over 3 frames.
    pub edge_remove_after_misses: u32,
    /// Robot and goal join the graph through at most this many nearest vertices (each a
    /// visibility test).
    pub join_candidates: usize,
    /// Refinement iterations (paper Alg. 2; near-optimal within two).
    pub refine_iterations: usize,
    /// Candidate waypoints the refinement may insert over all its iterations, at most; each
    /// costs a visibility test to every waypoint and candidate. 64 left long flights in the
    /// factory 4 % over the ground truth; 256 brings them within 1 %.
    pub refine_max_inserts: usize,
    /// Seed of the sample generator; each frame draws from (seed, frame index).
    pub seed: u64,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            resolution: 0.15,
            map_memory: MapMemory::Accumulate,
            window_size: 60.0,
            window_below: 3.0,
            window_above: 3.0,
            layer_spacing: 0.75,
            slab_thickness: 1.5,
            ground_z: 0.0,
            ground_clearance: 0.2,
            robot_radius: 0.4,
            min_points_per_cell: 1,
            min_polygon_area: 0.05,
            simplify_epsilon: 0.2,
            pillar_perimeter: 3.0,
            around_distance: 0.75,
            wall_angle: 15.0,
            vertical_k: 2,
            vertical_radius: 2.0,
            vertical_max_turn: 60.0,
            free_cone_margin: 12.0,
            max_edge_slope: 30.0,
            vertical_bfs_budget: 12,
            sample_vertices: 3,
            sample_attempts: 50,
            match_radius: 0.75,
            position_filter: 6,
            remove_after_misses: 4,
            edge_remove_after_misses: 3,
            join_candidates: 64,
            refine_iterations: 2,
            refine_max_inserts: 256,
            seed: 0,
        }
    }
}

/// A parameter outside the range where it makes sense.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("config: {field} = {value} is out of range (expected {expected})")]
pub struct ConfigError {
    pub field: &'static str,
    pub value: f64,
    pub expected: &'static str,
}

impl Config {
    /// Checks every parameter, so the pipeline can rely on positive sizes and sane budgets.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let positive = [
            ("resolution", self.resolution),
            ("window_size", self.window_size),
            ("layer_spacing", self.layer_spacing),
            ("slab_thickness", self.slab_thickness),
            ("simplify_epsilon", self.simplify_epsilon),
            ("around_distance", self.around_distance),
            ("vertical_radius", self.vertical_radius),
            ("match_radius", self.match_radius),
        ];
        for (field, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(ConfigError {
                    field,
                    value,
                    expected: "a finite number > 0",
                });
            }
        }
        let non_negative = [
            ("window_below", self.window_below),
            ("window_above", self.window_above),
            ("ground_clearance", self.ground_clearance),
            ("robot_radius", self.robot_radius),
            ("min_polygon_area", self.min_polygon_area),
            ("pillar_perimeter", self.pillar_perimeter),
        ];
        for (field, value) in non_negative {
            if !(value.is_finite() && value >= 0.0) {
                return Err(ConfigError {
                    field,
                    value,
                    expected: "a finite number >= 0",
                });
            }
        }
        if self.position_filter == 0 {
            return Err(ConfigError {
                field: "position_filter",
                value: 0.0,
                expected: "at least 1 observation",
            });
        }
        if !self.ground_z.is_finite() {
            return Err(ConfigError {
                field: "ground_z",
                value: self.ground_z,
                expected: "a finite number",
            });
        }
        let cells = self.window_size / self.resolution;
        if cells > 8192.0 {
            return Err(ConfigError {
                field: "window_size / resolution",
                value: cells,
                expected: "at most 8192 cells a side",
            });
        }
        let layers = (self.window_below + self.window_above) / self.layer_spacing;
        if layers > 256.0 {
            return Err(ConfigError {
                field: "(window_below + window_above) / layer_spacing",
                value: layers,
                expected: "at most 256 layers",
            });
        }
        for (field, value) in [
            ("wall_angle", self.wall_angle),
            ("vertical_max_turn", self.vertical_max_turn),
            ("free_cone_margin", self.free_cone_margin),
            ("max_edge_slope", self.max_edge_slope),
        ] {
            if !(0.0..=180.0).contains(&value) {
                return Err(ConfigError {
                    field,
                    value,
                    expected: "0 to 180 degrees",
                });
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_round_trip_through_yaml() {
        let c = Config::default();
        c.validate().unwrap();
        let text = serde_yaml::to_string(&c).unwrap();
        let back: Config = serde_yaml::from_str(&text).unwrap();
        assert_eq!(back, c);
        let partial: Config = serde_yaml::from_str("resolution: 0.2\n").unwrap();
        assert_eq!(partial.resolution, 0.2);
        assert_eq!(partial.window_size, 60.0);
        assert!(serde_yaml::from_str::<Config>("resolutoin: 0.2\n").is_err());
    }

    #[test]
    fn nonsense_values_are_refused() {
        let c = Config {
            resolution: 0.0,
            ..Config::default()
        };
        assert_eq!(c.validate().unwrap_err().field, "resolution");
        let c = Config {
            window_size: 1e6,
            ..Config::default()
        };
        assert!(c.validate().is_err());
    }
}
