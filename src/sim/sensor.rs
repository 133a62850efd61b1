//! What every simulated range sensor shares: a fixed pattern of rays in the sensor frame,
//! a measurement model (range limits, seeded Gaussian noise, dropouts), the mount on the
//! body, and the casting of one frame into a registered cloud of `x y z intensity` points.
//!
//! Intensity is 100·|cos θ|, θ the angle between the ray and the surface normal, rounded to
//! a whole number: a Lambertian echo strength (the planner never reads it).

use super::noise::Rng;
use super::raycast::Raycaster;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use serde::Deserialize;

/// One ray of a sensor in the sensor frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorRay {
    /// Unit direction.
    pub direction: Vector3<f64>,
    /// What the sensor measures per metre along the ray: 1 for a LiDAR's range, the cosine
    /// to the optical axis for a depth camera's z-depth.
    pub axial: f64,
}

/// How the standard deviation of a measurement grows with the measurement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum NoiseModel {
    /// The same σ at every range (time of flight).
    Constant { sd: f64 },
    /// σ = k·m², as a stereo camera's depth error grows with the square of depth.
    Quadratic { k: f64 },
}

/// Turns a true measurement into what the sensor reports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement {
    pub min: f64,
    pub max: f64,
    pub noise: NoiseModel,
    /// Probability that a ray which should return reports nothing.
    pub dropout: f64,
}

impl Measurement {
    /// A measurement with its noise and dropouts turned off, for exact comparisons.
    pub fn noiseless(self) -> Measurement {
        Measurement {
            noise: NoiseModel::Constant { sd: 0.0 },
            dropout: 0.0,
            ..self
        }
    }

    fn sd(&self, measured: f64) -> f64 {
        match self.noise {
            NoiseModel::Constant { sd } => sd,
            NoiseModel::Quadratic { k } => k * measured * measured,
        }
    }
}

/// Where the sensor sits on the body: translation in metres, rotation as roll, pitch, yaw
/// in degrees. The default is the CMU stack's: the odometry pose is the sensor's.
#[derive(Debug, Clone, Copy, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Mount {
    pub translation: [f64; 3],
    pub rotation: [f64; 3],
}

impl Mount {
    pub fn body_from_sensor(&self) -> Isometry3<f64> {
        let [roll, pitch, yaw] = self.rotation.map(f64::to_radians);
        Isometry3::from_parts(
            Translation3::from(Vector3::from(self.translation)),
            UnitQuaternion::from_euler_angles(roll, pitch, yaw),
        )
    }

    pub(crate) fn check(&self) -> Result<(), String> {
        let all = self.translation.iter().chain(&self.rotation);
        if all.clone().any(|v| !v.is_finite()) || self.translation.iter().any(|v| v.abs() > 100.0) {
            return Err(format!(
                "mount {{translation: {:?}, rotation: {:?}}} is not finite metres within 100 m and degrees",
                self.translation, self.rotation
            ));
        }
        Ok(())
    }
}

/// Which sensor a flight records.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SensorKind {
    Lidar,
    Depth,
}

impl std::str::FromStr for SensorKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "lidar" => Ok(SensorKind::Lidar),
            "depth" => Ok(SensorKind::Depth),
            _ => Err(format!("unknown sensor `{s}` (expected lidar or depth)")),
        }
    }
}

impl std::fmt::Display for SensorKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            SensorKind::Lidar => "lidar",
            SensorKind::Depth => "depth",
        })
    }
}

/// A configured sensor, ready to cast frames.
#[derive(Debug, Clone)]
pub struct Sensor {
    pub rays: Vec<SensorRay>,
    pub measurement: Measurement,
    pub body_from_sensor: Isometry3<f64>,
    pub rate_hz: f64,
}

/// A sensor section of a flight file: what it takes to build a [`Sensor`].
pub trait SensorConfig {
    /// The rays of one frame, in firing order.
    fn rays(&self) -> Vec<SensorRay>;
    fn measurement(&self) -> Measurement;
    /// The mount on the body and the frame rate in hertz.
    fn placement(&self) -> (&Mount, f64);
}

impl Sensor {
    pub fn new(config: &dyn SensorConfig) -> Sensor {
        let (mount, rate_hz) = config.placement();
        Sensor {
            rays: config.rays(),
            measurement: config.measurement(),
            body_from_sensor: mount.body_from_sensor(),
            rate_hz,
        }
    }

    /// The lowest and highest elevation its rays reach above the body's horizon, radians: what
    /// a planner can know it cannot see.
    pub fn elevation_range(&self) -> (f64, f64) {
        self.rays
            .iter()
            .map(|r| {
                let d = self.body_from_sensor.rotation * r.direction;
                d.z.atan2(d.xy().norm())
            })
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), e| {
                (lo.min(e), hi.max(e))
            })
    }

    /// One frame from the body pose: registered points (`map` frame) in ray order.
    pub fn scan(
        &self,
        caster: &Raycaster,
        world_from_body: &Isometry3<f64>,
        rng: &mut Rng,
    ) -> Vec<[f32; 4]> {
        let world_from_sensor = world_from_body * self.body_from_sensor;
        scan(
            &self.rays,
            &self.measurement,
            caster,
            &world_from_sensor,
            rng,
        )
    }
}

/// Casts every ray from the sensor pose and keeps the returns, in ray order.
///
/// Each ray draws the same three numbers whether or not it returns, so the noise on ray i
/// depends only on the frame's stream and i, never on what the world looked like before it.
pub fn scan(
    rays: &[SensorRay],
    measurement: &Measurement,
    caster: &Raycaster,
    world_from_sensor: &Isometry3<f64>,
    rng: &mut Rng,
) -> Vec<[f32; 4]> {
    let origin = world_from_sensor.translation.vector.into();
    let rotation = world_from_sensor.rotation;
    let mut points = Vec::with_capacity(rays.len());
    for ray in rays {
        let dropped = rng.chance(measurement.dropout);
        let gaussian = rng.gaussian();
        if dropped {
            continue;
        }
        let direction = rotation * ray.direction;
        let Some(hit) = caster.cast(&origin, &direction, measurement.max / ray.axial) else {
            continue;
        };
        let truth = hit.distance * ray.axial;
        if truth < measurement.min {
            continue;
        }
        let reported = truth + measurement.sd(truth) * gaussian;
        if reported <= 0.0 || reported > measurement.max {
            continue;
        }
        let point_in_world = origin + direction * (reported / ray.axial);
        let intensity = (100.0 * hit.normal.dot(&direction).abs()).round();
        points.push([
            point_in_world.x as f32,
            point_in_world.y as f32,
            point_in_world.z as f32,
            intensity as f32,
        ]);
    }
    points
}

/// Checks a number of a sensor section: finite and in `lo..=hi`.
pub(crate) fn check_range(
    section: &str,
    name: &str,
    value: f64,
    lo: f64,
    hi: f64,
) -> Result<(), String> {
    if value.is_finite() && (lo..=hi).contains(&value) {
        Ok(())
    } else {
        Err(format!(
            "{section}.{name} is {value} (expected {lo} to {hi})"
        ))
    }
}
