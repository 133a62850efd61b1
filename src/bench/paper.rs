//! The figures the Air-FAR paper publishes for its scenes, printed beside ours in the report.
//! Cells are kept as the paper prints them ("> 1e4", "-" for not reported).

/// Where the paper measured its simulated scenes.
pub const MACHINE: &str = "a laptop with an i7-12700H (the paper's Sec. VI-A)";

/// One of the paper's methods, and its two cells in a table (initial path, refined).
pub type Row = (&'static str, &'static str, &'static str);

/// The paper's numbers for one scene.
pub struct PaperScene {
    pub name: &'static str,
    pub sensor: &'static str,
    /// "3D V-graph update time", ms: Air-FAR's, then FAR's.
    pub update_ms: f64,
    pub far_update_ms: f64,
    /// The search-time and path-quality tables, where the paper has them for the scene.
    pub search: Option<SearchTables>,
}

pub struct SearchTables {
    /// The length of the path the tables measure, m.
    pub path_m: f64,
    /// Search time, ms: (method, initial path, refined).
    pub time_ms: [Row; 5],
    /// Path quality, %: (method, initial path, refined).
    pub quality_pct: [Row; 5],
    /// System level: (method, travel distance m, travel time s).
    pub travel: [Row; 3],
}

pub const SCENES: [PaperScene; 3] = [
    PaperScene {
        name: "garage",
        sensor: "LiDAR",
        update_ms: 81.6,
        far_update_ms: 406.4,
        search: Some(SearchTables {
            path_m: 110.0,
            time_ms: [
                ("A*", "272.7", "-"),
                ("RRT*", "> 1e4", "-"),
                ("BIT*", "40.2", "275.2"),
                ("FAR", "12.8", "-"),
                ("Ours", "7.1", "18.9"),
            ],
            quality_pct: [
                ("A*", "100", "100"),
                ("RRT*", "-", "-"),
                ("BIT*", "50.2", "96.9"),
                ("FAR", "98.1", "98.1"),
                ("Ours", "97.3", "97.3"),
            ],
            travel: [
                ("A*", "703.8", "334.7"),
                ("FAR", "648.4", "341.7"),
                ("Ours", "529.6", "195.7"),
            ],
        }),
    },
    PaperScene {
        name: "factory",
        sensor: "LiDAR",
        update_ms: 153.6,
        far_update_ms: 4651.5,
        search: Some(SearchTables {
            path_m: 323.0,
            time_ms: [
                ("A*", "3.5e4", "-"),
                ("RRT*", "6.4e3", "3.0e4"),
                ("BIT*", "4.6e3", "9.0e3"),
                ("FAR", "-", "-"),
                ("Ours", "15.5", "61.8"),
            ],
            quality_pct: [
                ("A*", "100", "100"),
                ("RRT*", "75.5", "76.1"),
                ("BIT*", "88.0", "95.3"),
                ("FAR", "-", "-"),
                ("Ours", "95.8", "97.6"),
            ],
            travel: [
                ("A*", "1289.6", "682.4"),
                ("FAR", "-", "-"),
                ("Ours", "973.5", "483.9"),
            ],
        }),
    },
    PaperScene {
        name: "lab",
        sensor: "depth camera",
        update_ms: 112.7,
        far_update_ms: 382.3,
        search: None,
    },
];

/// The paper's real-world flight past a dead end (its Table of real-world metrics): travel
/// distance and time, as a table cell.
pub const REAL_WORLD_DEADEND: &str = "100.8 m / 194 s (real world)";

/// The paper's scene a dataset stands for: `garage_mini` is the garage's, `lab_mini` the lab's.
pub fn scene_of(dataset: &str) -> Option<&'static PaperScene> {
    SCENES.iter().find(|s| dataset.starts_with(s.name))
}

/// The paper's cells for `method` in one of its tables.
pub fn row<'a>(rows: &'a [Row], method: &str) -> Option<&'a Row> {
    rows.iter().find(|r| r.0 == method)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn datasets_find_the_scene_they_stand_for() {
        assert_eq!(scene_of("garage_mini").map(|s| s.name), Some("garage"));
        assert_eq!(scene_of("factory").map(|s| s.update_ms), Some(153.6));
        assert!(scene_of("boxes").is_none());
        let garage = scene_of("garage").and_then(|s| s.search.as_ref()).unwrap();
        assert_eq!(
            row(&garage.time_ms, "BIT*"),
            Some(&("BIT*", "40.2", "275.2"))
        );
    }
}
