//! One simulated sensor frame, single-threaded: a VLP-16 turn (28 800 rays) in the garage
//! and in the factory, and a default depth-camera frame (25 440 rays) in the lab.

use airfar::sim::depth::DepthConfig;
use airfar::sim::lidar::LidarConfig;
use airfar::sim::noise::{stream, Purpose};
use airfar::sim::scenes;
use airfar::sim::sensor::SensorConfig;
use airfar::sim::{Raycaster, Sensor};
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use nalgebra::{Isometry3, Vector3};

fn frame(
    c: &mut Criterion,
    name: &str,
    scene: &str,
    config: &dyn SensorConfig,
    at: [f64; 3],
    yaw: f64,
) {
    let world = scenes::generate(scene, scenes::DEFAULT_SEED).expect("scene");
    let caster = Raycaster::new(&world).expect("triangles");
    let sensor = Sensor::new(config);
    let world_from_body = Isometry3::new(Vector3::from(at), Vector3::z() * yaw);
    let mut group = c.benchmark_group("sensor_frame");
    group.throughput(Throughput::Elements(sensor.rays.len() as u64));
    group.bench_function(name, |b| {
        b.iter(|| {
            let mut rng = stream(1, Purpose::SensorNoise, 0);
            sensor.scan(&caster, &world_from_body, &mut rng)
        })
    });
    group.finish();
}

fn benches(c: &mut Criterion) {
    let lidar = LidarConfig::default();
    frame(c, "lidar_garage", "garage", &lidar, [40.0, 73.0, 1.6], 0.3);
    frame(
        c,
        "lidar_factory",
        "factory",
        &lidar,
        [100.0, 150.0, 6.0],
        1.0,
    );
    frame(
        c,
        "depth_lab",
        "lab",
        &DepthConfig::default(),
        [5.0, 7.5, 1.2],
        0.2,
    );
}

criterion_group!(lidar_frames, benches);
criterion_main!(lidar_frames);
