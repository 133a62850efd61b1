//! Every point of a simulated cloud lies on a world surface, within the noise: checked
//! against the world mesh with parry's point projection, for LiDAR and depth frames and
//! for the clouds of the committed garage_mini bag.

mod sim_support;

use airfar::bag::msgs::Decoded;
use airfar::bag::Bag;
use airfar::sim::depth::DepthConfig;
use airfar::sim::lidar::LidarConfig;
use airfar::sim::noise::{stream, Purpose};
use airfar::sim::sensor::SensorConfig;
use airfar::sim::{load_world, scenes, Raycaster, Sensor};
use nalgebra::{Isometry3, Point3, Vector3};

/// The farthest any point of one frame lies from the surfaces, and the number of points.
fn worst_gap(
    caster: &Raycaster,
    sensor: &Sensor,
    world_from_body: &Isometry3<f64>,
    seed: u64,
    bound: impl Fn(f64) -> f64,
) -> usize {
    let mut rng = stream(seed, Purpose::SensorNoise, 0);
    let points = sensor.scan(caster, world_from_body, &mut rng);
    let origin = Point3::from(world_from_body.translation.vector);
    for p in &points {
        let point = Point3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2]));
        let gap = caster.distance_to_surface(&point);
        let range = (point - origin).norm();
        assert!(
            gap <= bound(range),
            "{point} is {gap} m from the nearest surface (range {range} m)"
        );
    }
    points.len()
}

/// float32 coordinates of the map frame round by up to a few micrometres.
const ROUNDING: f64 = 1e-4;

fn scene_caster(name: &str) -> Raycaster {
    Raycaster::new(&scenes::generate(name, scenes::DEFAULT_SEED).unwrap()).unwrap()
}

#[test]
fn lidar_points_lie_on_the_garage() {
    let caster = scene_caster("garage");
    let lidar = LidarConfig::default();
    let noisy = Sensor::new(&lidar);
    let mut exact = noisy.clone();
    exact.measurement = exact.measurement.noiseless();
    for (x, y, z, yaw) in [
        (5.0, 17.0, 1.6, 0.0),
        (70.0, 40.0, 1.6, 1.2),
        (33.0, 33.0, 5.0, -2.0),
    ] {
        let pose = Isometry3::new(Vector3::new(x, y, z), Vector3::z() * yaw);
        let n = worst_gap(&caster, &exact, &pose, 1, |_| ROUNDING);
        assert!(
            n > 20_000,
            "a garage frame sees floor and ceiling nearly everywhere: {n}"
        );
        // Six standard deviations: not one of these points is that far out.
        worst_gap(&caster, &noisy, &pose, 2, |_| {
            6.0 * lidar.noise_sd + ROUNDING
        });
    }
}

#[test]
fn depth_points_lie_on_the_lab() {
    let caster = scene_caster("lab");
    let depth = DepthConfig::default();
    let sensor = Sensor::new(&depth);
    let k = depth.noise_k;
    for (x, y, yaw) in [(1.5, 7.5, 0.0), (12.0, 7.0, 2.0), (18.0, 8.0, 3.1)] {
        let pose = Isometry3::new(Vector3::new(x, y, 1.2), Vector3::z() * yaw);
        // σ = k·z² and z ≤ range, so 6·k·range² bounds every point's error.
        let n = worst_gap(&caster, &sensor, &pose, 3, |range| {
            6.0 * k * range * range + ROUNDING
        });
        assert!(n > depth.rays().len() / 2, "{n} points");
    }
}

#[test]
fn committed_garage_mini_clouds_lie_on_the_mini_world() {
    let world = load_world(
        sim_support::datasets()
            .join("worlds/mini.yaml")
            .to_str()
            .unwrap(),
    )
    .unwrap();
    let caster = Raycaster::new(&world).unwrap();
    let bag = Bag::open(sim_support::datasets().join("garage_mini")).unwrap();
    let mut points = 0;
    for m in bag.messages().filter(|m| m.topic == "/registered_scan") {
        let Some(Decoded::PointCloud2(cloud)) = m.decode().unwrap() else {
            panic!("a cloud")
        };
        for p in cloud.xyz().unwrap().points {
            let gap = caster.distance_to_surface(&Point3::from(p));
            assert!(
                gap <= 6.0 * LidarConfig::default().noise_sd + ROUNDING,
                "{p:?} is {gap} m off"
            );
            points += 1;
        }
    }
    assert!(points > 100_000, "{points}");
}
