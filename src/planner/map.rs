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

    /// Adds the voxels of `points` whose centre is not below `min_z` (nothing under the ground
    /// clearance is an obstacle, and the floor is much of a scan); non-finite points, and
    /// points more than 2³¹ voxels from the origin, are ignored. The frame's voxels are sorted once and merged into each chunk
    /// in one pass: inserting them one by one into the sorted lists would move a chunk's tail
    /// for every new voxel.
    pub fn insert(&mut self, points: &[Point3<f64>], min_z: f64) {
        let v = self.voxel;
        let mut keys: Vec<u128> = points
            .iter()
            .filter_map(|p| {
                let index = |c: f64| {
                    let i = (c / v).floor();
                    (i >= i32::MIN as f64 && i <= i32::MAX as f64).then_some(i as i64)
                };
                let z = index(p.z).filter(|&z| centre(z, v) >= min_z)?;
                Some(pack((index(p.x)?, index(p.y)?, z)))
            })
            .collect();
        keys.sort_unstable();
        keys.dedup();
        for run in keys.chunk_by(|a, b| a >> CHUNK_SHIFT == b >> CHUNK_SHIFT) {
            let chunk = self.chunks.entry(chunk_of(unpack(run[0]))).or_default();
            // Most of a frame's voxels are known already: a chunk is rebuilt only for new ones.
            let new = missing(chunk, run.iter().map(|&k| unpack(k)));
            if !new.is_empty() {
                self.len += new.len();
                *chunk = merge_sorted(chunk, new.into_iter());
            }
        }
    }

    /// Voxel centres in the box from `min` to `max` (x and y by voxel, z by centre), in chunk
    /// then index order.
    pub fn points_in(&self, min: [f64; 3], max: [f64; 3]) -> Vec<Point3<f64>> {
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
                        .filter(|&&(x, y, z)| {
                            (x0..=x1).contains(&x)
                                && (y0..=y1).contains(&y)
                                && (min[2]..=max[2]).contains(&centre(z, v))
                        })
                        .map(|&(x, y, z)| Point3::new(centre(x, v), centre(y, v), centre(z, v))),
                );
            }
        }
        out
    }
}

/// The centre of voxel `i` of side `v` along one axis.
fn centre(i: i64, v: f64) -> f64 {
    (i as f64 + 0.5) * v
}

/// The low bits of a packed voxel below its chunk key.
const CHUNK_SHIFT: u32 = 44;

fn chunk_of((x, y, _): Voxel) -> ChunkKey {
    (y.div_euclid(CHUNK), x.div_euclid(CHUNK))
}

/// A voxel as one integer that sorts like (chunk key, voxel): chunk y and x (32 bits each),
/// then x and y within the chunk (6 bits each) and z (32 bits). Indices must fit in an i32.
fn pack(v: Voxel) -> u128 {
    let biased = |i: i64| (i as i32 as u32 ^ 0x8000_0000) as u128;
    let (cy, cx) = chunk_of(v);
    let (lx, ly) = (v.0.rem_euclid(CHUNK) as u128, v.1.rem_euclid(CHUNK) as u128);
    biased(cy) << 76 | biased(cx) << CHUNK_SHIFT | lx << 38 | ly << 32 | biased(v.2)
}

fn unpack(k: u128) -> Voxel {
    let unbiased = |bits: u128| (bits as u32 ^ 0x8000_0000) as i32 as i64;
    let (cy, cx) = (unbiased(k >> 76), unbiased(k >> CHUNK_SHIFT));
    let (lx, ly) = (
        (k >> 38) as i64 & (CHUNK - 1),
        (k >> 32) as i64 & (CHUNK - 1),
    );
    (cx * CHUNK + lx, cy * CHUNK + ly, unbiased(k))
}

/// The voxels of the sorted `run` that the sorted `chunk` lacks. Each is looked for by
/// galloping from where the last one was, since a frame's voxels cluster.
fn missing(chunk: &[Voxel], run: impl Iterator<Item = Voxel>) -> Vec<Voxel> {
    let mut rest = chunk;
    let mut new = Vec::new();
    for key in run {
        let mut step = 1;
        while step < rest.len() && rest[step] < key {
            step *= 2;
        }
        match rest[..rest.len().min(step + 1)].binary_search(&key) {
            Ok(i) => rest = &rest[i + 1..],
            Err(i) => {
                new.push(key);
                rest = &rest[i..];
            }
        }
    }
    new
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
    fn packed_voxels_sort_like_chunk_then_voxel_and_unpack_exactly() {
        let edge = [
            i32::MIN as i64,
            -65,
            -64,
            -63,
            -1,
            0,
            1,
            63,
            64,
            65,
            i32::MAX as i64,
        ];
        let mut voxels: Vec<Voxel> = Vec::new();
        for &x in &edge {
            for &y in &edge {
                voxels.extend(edge.iter().map(|&z| (x, y, z)));
            }
        }
        for &v in &voxels {
            assert_eq!(unpack(pack(v)), v);
        }
        let mut by_tuple = voxels.clone();
        by_tuple.sort_by_key(|&v| (chunk_of(v), v));
        let mut by_key = voxels;
        by_key.sort_by_key(|&v| pack(v));
        assert_eq!(by_key, by_tuple);
    }

    #[test]
    fn galloping_finds_exactly_the_voxels_a_chunk_lacks() {
        let voxel = |k: u64| ((k % 13) as i64, (k % 7) as i64, (k % 5) as i64);
        for seed in 0..50u64 {
            let draw = |n: u64, salt: u64| -> Vec<Voxel> {
                let mut v: Vec<Voxel> = (0..n)
                    .map(|i| voxel((i + seed * 131 + salt).wrapping_mul(2654435761) >> 7))
                    .collect();
                v.sort_unstable();
                v.dedup();
                v
            };
            let (chunk, run) = (draw(seed * 7, 1), draw(seed * 3 + 1, 2));
            let expected: Vec<Voxel> = run.iter().copied().filter(|v| !chunk.contains(v)).collect();
            assert_eq!(missing(&chunk, run.into_iter()), expected);
        }
    }

    #[test]
    fn voxels_below_the_floor_are_not_kept_and_windows_cut_by_height() {
        let mut m = ObstacleMap::new(0.5);
        // Centres at 0.25 (below the floor of 0.3), 0.75 and 2.25.
        let column = [0.1, 0.6, 2.4].map(|z| Point3::new(1.1, 1.1, z));
        m.insert(&column, 0.3);
        assert_eq!(m.len(), 2);
        let all = m.points_in([0.0, 0.0, f64::NEG_INFINITY], [2.0, 2.0, f64::INFINITY]);
        assert_eq!(
            all.iter().map(|p| p.z).collect::<Vec<_>>(),
            vec![0.75, 2.25]
        );
        let low = m.points_in([0.0, 0.0, 0.0], [2.0, 2.0, 1.0]);
        assert_eq!(low, vec![Point3::new(1.25, 1.25, 0.75)]);
    }

    #[test]
    fn far_points_are_ignored_like_non_finite_ones() {
        let mut m = ObstacleMap::new(0.5);
        m.insert(
            &[Point3::new(1e300, 0.0, 0.0), Point3::new(0.0, -2e9, 0.0)],
            f64::NEG_INFINITY,
        );
        assert!(m.is_empty());
    }

    #[test]
    fn points_collapse_to_voxels_and_windows_select_them() {
        let mut m = ObstacleMap::new(0.5);
        m.insert(
            &[
                Point3::new(0.1, 0.1, 0.1),
                Point3::new(0.2, 0.3, 0.4),
                Point3::new(40.0, -3.0, 1.0),
                Point3::new(f64::NAN, 0.0, 0.0),
            ],
            f64::NEG_INFINITY,
        );
        assert_eq!(m.len(), 2);
        assert_eq!(
            m.points_in([-1.0, -1.0, f64::NEG_INFINITY], [1.0, 1.0, f64::INFINITY]),
            vec![Point3::new(0.25, 0.25, 0.25)]
        );
        assert_eq!(
            m.points_in([39.0, -4.0, f64::NEG_INFINITY], [41.0, -2.0, f64::INFINITY])
                .len(),
            1
        );
        assert!(m
            .points_in([10.0, 10.0, f64::NEG_INFINITY], [20.0, 20.0, f64::INFINITY])
            .is_empty());
        // A window spanning several chunk columns takes nothing from other rows.
        m.insert(&[Point3::new(100.0, 60.0, 0.0)], f64::NEG_INFINITY);
        assert_eq!(
            m.points_in(
                [-100.0, -1.0, f64::NEG_INFINITY],
                [200.0, 1.0, f64::INFINITY]
            )
            .len(),
            1
        );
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
        stepwise.insert(&a, f64::NEG_INFINITY);
        stepwise.insert(&b, f64::NEG_INFINITY);
        stepwise.insert(&a, f64::NEG_INFINITY);
        let mut at_once = ObstacleMap::new(0.5);
        at_once.insert(&[a.clone(), b.clone()].concat(), f64::NEG_INFINITY);
        assert_eq!(stepwise, at_once);
        let everywhere =
            at_once.points_in([-1e3, -1e3, f64::NEG_INFINITY], [1e3, 1e3, f64::INFINITY]);
        assert_eq!(everywhere.len(), at_once.len());
    }
}
