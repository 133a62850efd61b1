//! The obstacle points the planner remembers: every frame's cloud reduced to voxels of the
//! map resolution, stored in chunks so a window is gathered without visiting the whole map.

use nalgebra::Point3;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Voxel indices (x, y, z) of one chunk, sorted.
type Voxels = Vec<Voxel>;

/// A voxel's indices (x, y, z).
type Voxel = (i64, i64, i64);

/// A chunk's key (cy, cx).
type ChunkKey = (i64, i64);

/// Voxels per chunk side in x and y.
const CHUNK: i64 = 64;

#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ObstacleMap {
    pub voxel: f64,
    /// Per chunk (cy, cx) — y first, so one row of chunks is one contiguous range — its
    /// voxels as sorted (x, y, z) indices.
    #[serde(with = "pairs")]
    chunks: BTreeMap<ChunkKey, Voxels>,
    len: usize,
}

impl ObstacleMap {
    pub fn new(voxel: f64) -> ObstacleMap {
        ObstacleMap {
            voxel,
            ..Default::default()
        }
    }

    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Adds the voxels of `points`; non-finite points are ignored. The frame's voxels are
    /// sorted once and merged into each chunk in one pass: inserting them one by one into the
    /// sorted lists would move a chunk's tail for every new voxel.
    pub fn insert(&mut self, points: &[Point3<f64>]) {
        let mut keys: Vec<(ChunkKey, Voxel)> = points
            .iter()
            .filter(|p| p.x.is_finite() && p.y.is_finite() && p.z.is_finite())
            .map(|p| {
                let key = (
                    (p.x / self.voxel).floor() as i64,
                    (p.y / self.voxel).floor() as i64,
                    (p.z / self.voxel).floor() as i64,
                );
                ((key.1.div_euclid(CHUNK), key.0.div_euclid(CHUNK)), key)
            })
            .collect();
        keys.sort_unstable();
        keys.dedup();
        for run in keys.chunk_by(|a, b| a.0 == b.0) {
            let chunk = self.chunks.entry(run[0].0).or_default();
            // Most of a frame's voxels are known already: a chunk is rebuilt only for new ones.
            let new: Vec<Voxel> = run
                .iter()
                .map(|(_, key)| *key)
                .filter(|key| chunk.binary_search(key).is_err())
                .collect();
            if !new.is_empty() {
                self.len += new.len();
                *chunk = merge_sorted(chunk, new.into_iter());
            }
        }
    }

    /// Voxel centres with x and y in [min, max), in chunk then index order.
    pub fn points_in(&self, min: [f64; 2], max: [f64; 2]) -> Vec<Point3<f64>> {
        let v = self.voxel;
        let cell = |x: f64| (x / v).floor() as i64;
        let (x0, y0, x1, y1) = (cell(min[0]), cell(min[1]), cell(max[0]), cell(max[1]));
        let mut out = Vec::new();
        for cy in y0.div_euclid(CHUNK)..=y1.div_euclid(CHUNK) {
            let range = (cy, x0.div_euclid(CHUNK))..=(cy, x1.div_euclid(CHUNK));
            for (_, voxels) in self.chunks.range(range) {
                out.extend(
                    voxels
                        .iter()
                        .filter(|(x, y, _)| (x0..=x1).contains(x) && (y0..=y1).contains(y))
                        .map(|&(x, y, z)| {
                            Point3::new(
                                (x as f64 + 0.5) * v,
                                (y as f64 + 0.5) * v,
                                (z as f64 + 0.5) * v,
                            )
                        }),
                );
            }
        }
        out
    }
}

/// The union of two sorted, repeat-free lists, sorted and repeat-free.
fn merge_sorted(old: &[Voxel], new: impl Iterator<Item = Voxel>) -> Voxels {
    let mut out = Vec::with_capacity(old.len() + new.size_hint().0);
    let mut old = old.iter().copied().peekable();
    for key in new {
        while let Some(o) = old.next_if(|o| *o < key) {
            out.push(o);
        }
        if old.peek() != Some(&key) {
            out.push(key);
        }
    }
    out.extend(old);
    out
}

/// Serializes the chunk map as a list of (key, voxels) pairs: JSON keys must be strings.
mod pairs {
    use super::Voxels;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};
    use std::collections::BTreeMap;

    type Chunks = BTreeMap<(i64, i64), Voxels>;

    pub fn serialize<S: Serializer>(map: &Chunks, s: S) -> Result<S::Ok, S::Error> {
        map.iter().collect::<Vec<_>>().serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Chunks, D::Error> {
        Ok(Vec::<((i64, i64), Vec<(i64, i64, i64)>)>::deserialize(d)?
            .into_iter()
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_collapse_to_voxels_and_windows_select_them() {
        let mut m = ObstacleMap::new(0.5);
        m.insert(&[
            Point3::new(0.1, 0.1, 0.1),
            Point3::new(0.2, 0.3, 0.4),
            Point3::new(40.0, -3.0, 1.0),
            Point3::new(f64::NAN, 0.0, 0.0),
        ]);
        assert_eq!(m.len(), 2);
        assert_eq!(
            m.points_in([-1.0, -1.0], [1.0, 1.0]),
            vec![Point3::new(0.25, 0.25, 0.25)]
        );
        assert_eq!(m.points_in([39.0, -4.0], [41.0, -2.0]).len(), 1);
        assert!(m.points_in([10.0, 10.0], [20.0, 20.0]).is_empty());
        // A window spanning several chunk columns takes nothing from other rows.
        m.insert(&[Point3::new(100.0, 60.0, 0.0)]);
        assert_eq!(m.points_in([-100.0, -1.0], [200.0, 1.0]).len(), 1);
        let back: ObstacleMap = serde_json::from_str(&serde_json::to_string(&m).unwrap()).unwrap();
        assert_eq!(back, m);
    }

    #[test]
    fn frames_merged_one_after_another_equal_one_frame_of_all_their_points() {
        let cloud = |seed: u64| -> Vec<Point3<f64>> {
            (0..500u64)
                .map(|i| {
                    let k = (i + seed * 7919).wrapping_mul(2654435761) % 100_003;
                    Point3::new(
                        (k % 97) as f64 * 0.9 - 40.0,
                        (k % 89) as f64 * 1.1,
                        (k % 7) as f64,
                    )
                })
                .collect()
        };
        let (a, b) = (cloud(1), cloud(2));
        let mut stepwise = ObstacleMap::new(0.5);
        stepwise.insert(&a);
        stepwise.insert(&b);
        stepwise.insert(&a);
        let mut at_once = ObstacleMap::new(0.5);
        at_once.insert(&[a.clone(), b.clone()].concat());
        assert_eq!(stepwise, at_once);
        let everywhere = at_once.points_in([-1e3, -1e3], [1e3, 1e3]);
        assert_eq!(everywhere.len(), at_once.len());
    }
}
