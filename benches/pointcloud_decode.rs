//! PointCloud2 decoding speed: CDR payload of a 30 000-point `x y z intensity` cloud to its
//! finite x, y, z points, the work `bag cat` and replay do for every scan.

use airfar::bag::msgs::{cdr, Decoded, Header, MessageType, PointCloud2, Time};
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::hint::black_box;

const POINTS: usize = 30_000;

fn scan_payload() -> Vec<u8> {
    let points: Vec<[f32; 4]> = (0..POINTS)
        .map(|i| {
            let a = i as f32 * 0.001;
            [
                20.0 * a.cos(),
                20.0 * a.sin(),
                (i % 64) as f32 * 0.05,
                (i % 256) as f32,
            ]
        })
        .collect();
    let header = Header {
        stamp: Time { sec: 1, nanosec: 0 },
        frame_id: "map".into(),
    };
    cdr::encode(&PointCloud2::from_xyzi(header, &points)).expect("a cloud encodes")
}

fn decode(c: &mut Criterion) {
    let payload = scan_payload();
    let mut group = c.benchmark_group("pointcloud2");
    group.throughput(Throughput::Elements(POINTS as u64));
    group.bench_function("decode_xyz_30k", |b| {
        b.iter(|| {
            let Ok(Decoded::PointCloud2(cloud)) =
                Decoded::decode(MessageType::PointCloud2, black_box(&payload))
            else {
                panic!("the bench cloud must decode");
            };
            black_box(cloud.xyz().map(|p| p.points.len()))
        })
    });
    group.finish();
}

criterion_group!(benches, decode);
criterion_main!(benches);
