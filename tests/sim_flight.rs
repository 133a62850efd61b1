//! Properties of the flight state machine over random routes and clock steps: it never
//! moves faster than its speed, never turns faster than its yaw rate, keeps the yaw in
//! (-π, π], and arrives at the last waypoint.

use airfar::sim::Flyer;
use nalgebra::Point3;
use proptest::prelude::*;

fn point() -> impl Strategy<Value = Point3<f64>> {
    (-50.0..50.0f64, -50.0..50.0f64, 0.5..10.0f64).prop_map(|(x, y, z)| Point3::new(x, y, z))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn flies_within_its_limits_and_arrives(
        start in point(),
        route in prop::collection::vec(point(), 1..6),
        speed in 0.5..8.0f64,
        steps in prop::collection::vec(0.001..0.2f64, 20..60),
    ) {
        let max_yaw_rate = 1.5;
        let mut flyer = Flyer::new(start, 0.0, speed, max_yaw_rate);
        flyer.set_route(route.iter().copied());
        let length: f64 = std::iter::once(start)
            .chain(route.iter().copied())
            .collect::<Vec<_>>()
            .windows(2)
            .map(|w| (w[1] - w[0]).norm())
            .sum();
        let mut elapsed = 0.0;
        for dt in steps.iter().copied().cycle() {
            let before = *flyer.state();
            flyer.step(dt);
            elapsed += dt;
            let after = flyer.state();
            prop_assert!((after.position - before.position).norm() <= speed * dt * (1.0 + 1e-9) + 1e-12);
            prop_assert!(after.yaw_rate.abs() <= max_yaw_rate * (1.0 + 1e-9));
            prop_assert!(after.yaw > -std::f64::consts::PI && after.yaw <= std::f64::consts::PI);
            if flyer.arrived() {
                break;
            }
            prop_assert!(elapsed <= length / speed + 1.0, "still flying after {elapsed} s");
        }
        prop_assert!((flyer.state().position - route[route.len() - 1]).norm() < 1e-9);
    }
}
