//! A world of boxes gives exactly the returns an analytic ray–box (slab) test gives: the
//! same rays return, at the same points, with the same intensity (noise off).

use airfar::sim::lidar::LidarConfig;
use airfar::sim::noise::{stream, Purpose, Rng};
use airfar::sim::sensor::{scan, SensorConfig};
use airfar::sim::world::{parse_world, Solid};
use airfar::sim::Raycaster;
use nalgebra::{Isometry3, Point3, Vector3};
use std::fmt::Write;
use std::path::Path;

/// A walled 40 × 30 m room with a floor, a ceiling and boxes, some turned, as a world file.
fn box_world(rng: &mut Rng) -> String {
    let room = [
        "{min: [-20, -15, -0.3], max: [20, 15, 0]}",
        "{min: [-20, -15, 4], max: [20, 15, 4.3]}",
        "{min: [-20, -15, 0], max: [-19.7, 15, 4]}",
        "{min: [19.7, -15, 0], max: [20, 15, 4]}",
        "{min: [-20, -15, 0], max: [20, -14.7, 4]}",
        "{min: [-20, 14.7, 0], max: [20, 15, 4]}",
    ];
    let mut yaml = String::from("boxes:\n");
    for b in room {
        writeln!(yaml, "  - {b}").unwrap();
    }
    for _ in 0..40 {
        let (x, y) = (rng.between(-18.0, 18.0), rng.between(-13.0, 13.0));
        let (w, d, h) = (
            rng.between(0.3, 4.0),
            rng.between(0.3, 4.0),
            rng.between(0.5, 3.8),
        );
        let yaw = if rng.chance(0.5) {
            rng.between(-90.0, 90.0)
        } else {
            0.0
        };
        let z = if rng.chance(0.2) {
            rng.between(1.5, 3.0)
        } else {
            0.0
        };
        writeln!(
            yaml,
            "  - {{min: [{x}, {y}, {z}], max: [{}, {}, {}], yaw: {yaw}}}",
            x + w,
            y + d,
            (z + h).min(3.9)
        )
        .unwrap();
    }
    yaml
}

/// The first entry of the ray into an oriented box and the box's outward normal there, or
/// None when the ray misses it or starts inside it.
fn slab(
    world_from_box: &Isometry3<f64>,
    half: &Vector3<f64>,
    origin: &Point3<f64>,
    dir: &Vector3<f64>,
) -> Option<(f64, Vector3<f64>)> {
    let o = world_from_box.inverse_transform_point(origin);
    let d = world_from_box.inverse_transform_vector(dir);
    let (mut near, mut far, mut axis) = (f64::NEG_INFINITY, f64::INFINITY, 0);
    for i in 0..3 {
        if d[i] == 0.0 {
            if o[i].abs() > half[i] {
                return None;
            }
            continue;
        }
        let (t1, t2) = ((-half[i] - o[i]) / d[i], (half[i] - o[i]) / d[i]);
        let (lo, hi) = (t1.min(t2), t1.max(t2));
        if lo > near {
            near = lo;
            axis = i;
        }
        far = far.min(hi);
    }
    if near > far || near < 0.0 {
        return None;
    }
    let mut normal = Vector3::zeros();
    normal[axis] = -d[axis].signum();
    Some((near, world_from_box.rotation * normal))
}

#[test]
fn box_world_returns_match_the_slab_test() {
    let mut rng = stream(11, Purpose::SceneLayout, 0);
    let yaml = box_world(&mut rng);
    let world = parse_world(Path::new("boxes.yaml"), &yaml).unwrap();
    let caster = Raycaster::new(&world).unwrap();
    let blocks: Vec<_> = world
        .solids
        .iter()
        .map(|s| match s {
            Solid::Block(b) => b.clone(),
            other => panic!("only boxes expected, got {other:?}"),
        })
        .collect();
    let lidar = LidarConfig {
        beams: 16,
        azimuth_step: 0.5,
        ..LidarConfig::default()
    };
    let (rays, measurement) = (lidar.rays(), lidar.measurement().noiseless());
    let mut poses = 0;
    let mut returns = 0;
    while poses < 12 {
        let origin = Point3::new(
            rng.between(-18.0, 18.0),
            rng.between(-13.0, 13.0),
            rng.between(0.5, 3.5),
        );
        if world.solid_containing(&origin).is_some() {
            continue;
        }
        poses += 1;
        let world_from_sensor = Isometry3::new(
            origin.coords,
            Vector3::new(
                rng.between(-0.2, 0.2),
                rng.between(-0.2, 0.2),
                rng.between(-3.0, 3.0),
            ),
        );
        let expected: Vec<[f64; 4]> = rays
            .iter()
            .filter_map(|ray| {
                let dir = world_from_sensor.rotation * ray.direction;
                let (t, normal) = blocks
                    .iter()
                    .filter_map(|b| slab(&b.world_from_block, &b.half_extents, &origin, &dir))
                    .min_by(|a, b| a.0.total_cmp(&b.0))?;
                if t > measurement.max || t < measurement.min {
                    return None;
                }
                let p = origin + dir * t;
                Some([p.x, p.y, p.z, (100.0 * normal.dot(&dir).abs()).round()])
            })
            .collect();
        let mut unused = stream(0, Purpose::SensorNoise, 0);
        let simulated = scan(
            &rays,
            &measurement,
            &caster,
            &world_from_sensor,
            &mut unused,
        );
        assert_eq!(simulated.len(), expected.len(), "returns from {origin}");
        for (s, e) in simulated.iter().zip(&expected) {
            let gap = (0..3)
                .map(|i| (f64::from(s[i]) - e[i]).abs())
                .fold(0.0, f64::max);
            assert!(gap < 1e-4, "simulated {s:?} vs analytic {e:?}");
            assert!(
                (f64::from(s[3]) - e[3]).abs() <= 1.0,
                "intensity {s:?} vs {e:?}"
            );
        }
        returns += expected.len();
    }
    assert!(
        returns > 12 * 11_000,
        "most rays return in a closed room: {returns}"
    );
}
