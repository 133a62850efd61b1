//! A spinning multi-beam LiDAR, by default a Velodyne VLP-16: 16 beams over ±15°, a 0.2°
//! azimuth step (1800 columns, 28 800 rays a turn), 10 Hz, 30 m range, σ = 2 cm.
//!
//! A turn is cast from one pose (the scan's stamp), as a motion-compensated registered scan
//! would be; rays fire column by column, bottom beam first, azimuth counter-clockwise from x.

use super::sensor::{check_range, Measurement, Mount, NoiseModel, SensorConfig, SensorRay};
use nalgebra::Vector3;
use serde::Deserialize;

/// The `lidar:` section of a flight file; every field is optional.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LidarConfig {
    pub beams: u32,
    /// Elevation of the lowest beam, degrees (negative is down).
    pub fov_down: f64,
    /// Elevation of the highest beam, degrees.
    pub fov_up: f64,
    /// Degrees between firings of the same beam.
    pub azimuth_step: f64,
    /// Metres.
    pub range: f64,
    pub min_range: f64,
    pub rate_hz: f64,
    /// Standard deviation of the range, metres.
    pub noise_sd: f64,
    pub dropout: f64,
    pub mount: Mount,
}

impl Default for LidarConfig {
    fn default() -> Self {
        LidarConfig {
            beams: 16,
            fov_down: -15.0,
            fov_up: 15.0,
            azimuth_step: 0.2,
            range: 30.0,
            min_range: 0.4,
            rate_hz: 10.0,
            noise_sd: 0.02,
            dropout: 0.005,
            mount: Mount::default(),
        }
    }
}

/// More rays than this in one turn is a typo, not a sensor (a 128-beam unit at 0.1° is 460k).
const MAX_RAYS: u64 = 2_000_000;

impl LidarConfig {
    pub fn columns(&self) -> u32 {
        (360.0 / self.azimuth_step).round().max(1.0) as u32
    }

    /// Beam elevations in radians, lowest first, evenly spread over the field of view.
    pub fn elevations(&self) -> Vec<f64> {
        let n = self.beams;
        (0..n)
            .map(|i| {
                let share = if n == 1 {
                    0.5
                } else {
                    f64::from(i) / f64::from(n - 1)
                };
                (self.fov_down + share * (self.fov_up - self.fov_down)).to_radians()
            })
            .collect()
    }

    /// Checks every field; the message names the field and its allowed range.
    pub fn check(&self) -> Result<(), String> {
        let s = "lidar";
        if !(1..=512).contains(&self.beams) {
            return Err(format!("{s}.beams is {} (expected 1 to 512)", self.beams));
        }
        check_range(s, "fov_down", self.fov_down, -90.0, 90.0)?;
        check_range(s, "fov_up", self.fov_up, self.fov_down, 90.0)?;
        check_range(s, "azimuth_step", self.azimuth_step, 0.001, 360.0)?;
        check_range(s, "range", self.range, 0.01, 1000.0)?;
        check_range(s, "min_range", self.min_range, 0.0, self.range)?;
        check_range(s, "rate_hz", self.rate_hz, 0.1, 100.0)?;
        check_range(s, "noise_sd", self.noise_sd, 0.0, 1.0)?;
        check_range(s, "dropout", self.dropout, 0.0, 1.0)?;
        let rays = u64::from(self.beams) * u64::from(self.columns());
        if rays > MAX_RAYS {
            return Err(format!(
                "lidar has {rays} rays a turn (expected at most {MAX_RAYS})"
            ));
        }
        self.mount.check()
    }
}

impl SensorConfig for LidarConfig {
    fn rays(&self) -> Vec<SensorRay> {
        let elevations = self.elevations();
        let columns = self.columns();
        let mut rays = Vec::with_capacity(elevations.len() * columns as usize);
        for c in 0..columns {
            let azimuth = (f64::from(c) * self.azimuth_step).to_radians();
            let (sin_az, cos_az) = azimuth.sin_cos();
            for &elevation in &elevations {
                let (sin_el, cos_el) = elevation.sin_cos();
                rays.push(SensorRay {
                    direction: Vector3::new(cos_el * cos_az, cos_el * sin_az, sin_el),
                    axial: 1.0,
                });
            }
        }
        rays
    }

    fn measurement(&self) -> Measurement {
        Measurement {
            min: self.min_range,
            max: self.range,
            noise: NoiseModel::Constant { sd: self.noise_sd },
            dropout: self.dropout,
        }
    }

    fn placement(&self) -> (&Mount, f64) {
        (&self.mount, self.rate_hz)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_a_vlp16() {
        let lidar = LidarConfig::default();
        let rays = lidar.rays();
        assert_eq!(rays.len(), 28_800);
        let el = lidar.elevations();
        assert!(
            (el[0].to_degrees() + 15.0).abs() < 1e-12 && (el[15].to_degrees() - 15.0).abs() < 1e-12
        );
        assert!((el[1] - el[0]).to_degrees() - 2.0 < 1e-12);
        assert!(rays
            .iter()
            .all(|r| (r.direction.norm() - 1.0).abs() < 1e-12));
        assert!(lidar.check().is_ok());
    }

    #[test]
    fn configurable_64_beams() {
        let lidar = LidarConfig {
            beams: 64,
            fov_down: -24.8,
            fov_up: 2.0,
            azimuth_step: 0.4,
            ..LidarConfig::default()
        };
        assert_eq!(lidar.rays().len(), 64 * 900);
    }

    #[test]
    fn bad_fields_are_named() {
        let bad = |l: LidarConfig, words: &str| {
            let e = l.check().unwrap_err();
            assert!(e.contains(words), "{e:?} should say {words:?}");
        };
        bad(
            LidarConfig {
                beams: 0,
                ..Default::default()
            },
            "lidar.beams is 0",
        );
        bad(
            LidarConfig {
                fov_up: -20.0,
                ..Default::default()
            },
            "lidar.fov_up is -20",
        );
        bad(
            LidarConfig {
                range: f64::NAN,
                ..Default::default()
            },
            "lidar.range is NaN",
        );
        bad(
            LidarConfig {
                azimuth_step: 0.001,
                beams: 512,
                ..Default::default()
            },
            "rays a turn",
        );
    }
}
