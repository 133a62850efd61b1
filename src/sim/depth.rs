//! A depth camera, by default like a RealSense D455: 87° × 58° field of view, 212 × 120
//! pixels (a quarter of 848 × 480 a side), 15 Hz, 6 m range, and stereo noise σ = k·z² with
//! k = 0.005 m⁻¹ (2 % at 4 m).
//!
//! The camera looks along the body's x axis; one ray goes through each pixel centre, row by
//! row from the top left, and the range limits apply to z-depth along the optical axis.

use super::sensor::{check_range, Measurement, Mount, NoiseModel, SensorConfig, SensorRay};
use nalgebra::Vector3;
use serde::Deserialize;

/// The `depth:` section of a flight file; every field is optional.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DepthConfig {
    pub width: u32,
    pub height: u32,
    /// Horizontal field of view, degrees.
    pub hfov: f64,
    /// Vertical field of view, degrees.
    pub vfov: f64,
    /// Largest z-depth reported, metres.
    pub range: f64,
    pub min_range: f64,
    pub rate_hz: f64,
    /// k in σ = k·z², per metre.
    pub noise_k: f64,
    pub dropout: f64,
    pub mount: Mount,
}

impl Default for DepthConfig {
    fn default() -> Self {
        DepthConfig {
            width: 212,
            height: 120,
            hfov: 87.0,
            vfov: 58.0,
            range: 6.0,
            min_range: 0.4,
            rate_hz: 15.0,
            noise_k: 0.005,
            dropout: 0.01,
            mount: Mount::default(),
        }
    }
}

const MAX_PIXELS: u64 = 4_000_000;

impl DepthConfig {
    pub fn check(&self) -> Result<(), String> {
        let s = "depth";
        for (name, v) in [("width", self.width), ("height", self.height)] {
            if !(1..=8192).contains(&v) {
                return Err(format!("{s}.{name} is {v} (expected 1 to 8192 pixels)"));
            }
        }
        let pixels = u64::from(self.width) * u64::from(self.height);
        if pixels > MAX_PIXELS {
            return Err(format!(
                "depth has {pixels} pixels (expected at most {MAX_PIXELS})"
            ));
        }
        check_range(s, "hfov", self.hfov, 1.0, 170.0)?;
        check_range(s, "vfov", self.vfov, 1.0, 170.0)?;
        check_range(s, "range", self.range, 0.01, 1000.0)?;
        check_range(s, "min_range", self.min_range, 0.0, self.range)?;
        check_range(s, "rate_hz", self.rate_hz, 0.1, 100.0)?;
        check_range(s, "noise_k", self.noise_k, 0.0, 1.0)?;
        check_range(s, "dropout", self.dropout, 0.0, 1.0)?;
        self.mount.check()
    }
}

impl SensorConfig for DepthConfig {
    fn rays(&self) -> Vec<SensorRay> {
        let half_w = (self.hfov.to_radians() / 2.0).tan();
        let half_h = (self.vfov.to_radians() / 2.0).tan();
        let (w, h) = (f64::from(self.width), f64::from(self.height));
        let mut rays = Vec::with_capacity((self.width * self.height) as usize);
        for v in 0..self.height {
            let down = (2.0 * (f64::from(v) + 0.5) / h - 1.0) * half_h;
            for u in 0..self.width {
                let right = (2.0 * (f64::from(u) + 0.5) / w - 1.0) * half_w;
                // Image right is the body's -y, image down its -z.
                let through_pixel = Vector3::new(1.0, -right, -down);
                let length = through_pixel.norm();
                rays.push(SensorRay {
                    direction: through_pixel / length,
                    axial: 1.0 / length,
                });
            }
        }
        rays
    }

    fn measurement(&self) -> Measurement {
        Measurement {
            min: self.min_range,
            max: self.range,
            noise: NoiseModel::Quadratic { k: self.noise_k },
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
    fn corner_rays_span_the_field_of_view() {
        let cam = DepthConfig::default();
        let rays = cam.rays();
        assert_eq!(rays.len(), 212 * 120);
        let top_left = rays[0].direction;
        let bottom_right = rays[rays.len() - 1].direction;
        let yaw = |d: Vector3<f64>| d.y.atan2(d.x).to_degrees();
        // Pixel centres sit half a pixel inside the edges of the 87° field.
        assert!(yaw(top_left) > 43.0 && yaw(top_left) < 43.5);
        assert!(yaw(bottom_right) < -43.0 && bottom_right.z < 0.0 && top_left.z > 0.0);
        assert!(rays.iter().all(|r| (r.axial - r.direction.x).abs() < 1e-12));
        assert!(cam.check().is_ok());
    }

    #[test]
    fn oversized_images_are_refused() {
        let cam = DepthConfig {
            width: 8000,
            height: 8000,
            ..Default::default()
        };
        assert!(cam.check().unwrap_err().contains("pixels"));
    }
}
