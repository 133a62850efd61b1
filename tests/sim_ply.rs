//! `read_ply_points` on a real binary PLY scan from the shared data, and on the ASCII form
//! of the same points.

mod sim_support;

use airfar::sim::read_ply_points;
use std::fmt::Write;

#[test]
fn reads_the_real_outdoor_scan() {
    let Some(data) = sim_support::shared_data() else {
        return;
    };
    let points = read_ply_points(data.join("real/scan_a.ply")).unwrap();
    assert_eq!(points.len(), 69_792);
    assert!(points.iter().flatten().all(|v| v.is_finite()));
    let farthest = points.iter().map(|p| p[0].hypot(p[1])).fold(0.0, f64::max);
    assert!(
        farthest > 10.0 && farthest < 200.0,
        "an outdoor LiDAR scan in metres: {farthest}"
    );

    // Written as ASCII (float32 in its shortest exact decimal form) they read back the same.
    let mut text = format!(
        "ply\nformat ascii 1.0\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\nend_header\n",
        points.len()
    );
    for p in &points {
        writeln!(text, "{} {} {}", p[0] as f32, p[1] as f32, p[2] as f32).unwrap();
    }
    let dir = tempfile::tempdir().unwrap();
    let ascii = dir.path().join("scan_a_ascii.ply");
    std::fs::write(&ascii, text).unwrap();
    let back = read_ply_points(&ascii).unwrap();
    let as_f32 = |v: &[[f64; 3]]| v.iter().map(|p| p.map(|c| c as f32)).collect::<Vec<_>>();
    assert!(
        as_f32(&back) == as_f32(&points),
        "the ASCII copy reads back the same floats"
    );
}
