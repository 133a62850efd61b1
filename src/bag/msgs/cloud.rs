//! sensor_msgs/msg/PointCloud2: the message, the checks its layout must pass, and the
//! extraction of its finite x, y, z points straight from the borrowed payload.

use super::common::Header;
use crate::bag::error::DecodeError;
use serde::{Deserialize, Serialize};
use std::borrow::Cow;

/// sensor_msgs/msg/PointField.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct PointField {
    pub name: String,
    pub offset: u32,
    pub datatype: u8,
    pub count: u32,
}

/// The PointField datatype codes of sensor_msgs.
pub mod datatype {
    pub const INT8: u8 = 1;
    pub const UINT8: u8 = 2;
    pub const INT16: u8 = 3;
    pub const UINT16: u8 = 4;
    pub const INT32: u8 = 5;
    pub const UINT32: u8 = 6;
    pub const FLOAT32: u8 = 7;
    pub const FLOAT64: u8 = 8;

    /// Bytes of one element, or None for a code sensor_msgs does not define.
    pub fn size(code: u8) -> Option<usize> {
        match code {
            INT8 | UINT8 => Some(1),
            INT16 | UINT16 => Some(2),
            INT32 | UINT32 | FLOAT32 => Some(4),
            FLOAT64 => Some(8),
            _ => None,
        }
    }
}

/// sensor_msgs/msg/PointCloud2, with `data` borrowed from the message payload.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PointCloud2<'a> {
    pub header: Header,
    pub height: u32,
    pub width: u32,
    pub fields: Vec<PointField>,
    pub is_bigendian: bool,
    pub point_step: u32,
    pub row_step: u32,
    #[serde(borrow, with = "serde_bytes")]
    pub data: Cow<'a, [u8]>,
    pub is_dense: bool,
}

/// The finite points of a cloud, in row-major order, and how many were not finite.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CloudPoints {
    pub points: Vec<[f64; 3]>,
    pub dropped: u64,
}

/// Where x, y and z sit in one point record.
#[derive(Debug, Clone, Copy)]
struct Coord {
    offset: usize,
    datatype: u8,
}

impl PointCloud2<'_> {
    /// Checks the layout against the data and reads every point's x, y, z.
    /// Points with a NaN or infinite coordinate are dropped and counted.
    pub fn xyz(&self) -> Result<CloudPoints, DecodeError> {
        let coords = self.coords()?;
        let point_step = self.point_step as usize;
        let row_step = self.row_step as usize;
        let width = self.width as usize;
        let big = self.is_bigendian;
        let total = (self.width as usize) * (self.height as usize);
        let mut out = CloudPoints {
            points: Vec::with_capacity(total),
            dropped: 0,
        };
        for row in 0..self.height as usize {
            let row_bytes = &self.data[row * row_step..row * row_step + width * point_step];
            for record in row_bytes.chunks_exact(point_step) {
                let p = coords.map(|c| read_scalar(&record[c.offset..], c.datatype, big));
                if p.iter().all(|v| v.is_finite()) {
                    out.points.push(p);
                } else {
                    out.dropped += 1;
                }
            }
        }
        Ok(out)
    }

    /// Validates the whole layout once, so the loop in `xyz` can slice without checks failing.
    fn coords(&self) -> Result<[Coord; 3], DecodeError> {
        let bad = |reason: String| Err(DecodeError::Cloud(reason));
        let points = u64::from(self.width) * u64::from(self.height);
        if points > 0 && self.point_step == 0 {
            return bad("point_step is 0".into());
        }
        for field in &self.fields {
            let Some(size) = datatype::size(field.datatype) else {
                return bad(format!(
                    "field `{}` has unknown datatype {} (expected 1..=8)",
                    field.name, field.datatype
                ));
            };
            let end = u64::from(field.offset) + size as u64 * u64::from(field.count.max(1));
            if end > u64::from(self.point_step) {
                return bad(format!(
                    "field `{}` ends at byte {end}, past point_step {}",
                    field.name, self.point_step
                ));
            }
        }
        let find = |name: &str| -> Result<Coord, DecodeError> {
            let field = self.fields.iter().find(|f| f.name == name).ok_or_else(|| {
                DecodeError::Cloud(format!("no field `{name}` (expected x, y and z)"))
            })?;
            Ok(Coord {
                offset: field.offset as usize,
                datatype: field.datatype,
            })
        };
        let coords = [find("x")?, find("y")?, find("z")?];
        if points == 0 {
            return Ok(coords);
        }
        // In u128 nothing overflows, so a lying width or height is caught before any sum.
        let payload = u128::from(points) * u128::from(self.point_step);
        if payload > self.data.len() as u128 {
            return bad(format!(
                "width {} × height {} × point_step {} needs {payload} bytes, data holds {}",
                self.width,
                self.height,
                self.point_step,
                self.data.len()
            ));
        }
        let row_bytes = u64::from(self.width)
            .checked_mul(u64::from(self.point_step))
            .filter(|n| *n <= usize::MAX as u64);
        let Some(row_bytes) = row_bytes else {
            return bad(format!(
                "width {} × point_step {} overflows",
                self.width, self.point_step
            ));
        };
        if self.height > 1 && u64::from(self.row_step) < row_bytes {
            return bad(format!(
                "row_step {} is shorter than width {} × point_step {}",
                self.row_step, self.width, self.point_step
            ));
        }
        // The last row needs only its points, not its trailing padding.
        let needed = u64::from(self.height - 1)
            .checked_mul(u64::from(self.row_step))
            .and_then(|n| n.checked_add(row_bytes));
        match needed {
            Some(n) if n <= self.data.len() as u64 => Ok(coords),
            Some(n) => bad(format!(
                "data holds {} bytes, expected at least {n} for {} × {} points of {} bytes",
                self.data.len(),
                self.width,
                self.height,
                self.point_step
            )),
            None => bad(format!(
                "width {} × height {} × point_step {} overflows",
                self.width, self.height, self.point_step
            )),
        }
    }

    /// A dense, unorganized `x y z intensity` float32 cloud, the layout of `/registered_scan`.
    pub fn from_xyzi(header: Header, points: &[[f32; 4]]) -> PointCloud2<'static> {
        let mut data = Vec::with_capacity(points.len() * 16);
        for p in points {
            for v in p {
                data.extend_from_slice(&v.to_le_bytes());
            }
        }
        let field = |name: &str, offset| PointField {
            name: name.into(),
            offset,
            datatype: datatype::FLOAT32,
            count: 1,
        };
        PointCloud2 {
            header,
            height: 1,
            width: points.len() as u32,
            fields: vec![
                field("x", 0),
                field("y", 4),
                field("z", 8),
                field("intensity", 12),
            ],
            is_bigendian: false,
            point_step: 16,
            row_step: (points.len() * 16) as u32,
            data: Cow::Owned(data),
            is_dense: true,
        }
    }
}

/// Reads one scalar of `datatype` at the start of `bytes`; `coords` proved the bytes are there.
fn read_scalar(bytes: &[u8], datatype: u8, big: bool) -> f64 {
    fn take<const N: usize>(bytes: &[u8], big: bool) -> [u8; N] {
        let mut a = [0u8; N];
        a.copy_from_slice(&bytes[..N]);
        if big {
            a.reverse();
        }
        a
    }
    match datatype {
        datatype::FLOAT32 => f64::from(f32::from_le_bytes(take(bytes, big))),
        datatype::FLOAT64 => f64::from_le_bytes(take(bytes, big)),
        datatype::INT8 => f64::from(bytes[0] as i8),
        datatype::UINT8 => f64::from(bytes[0]),
        datatype::INT16 => f64::from(i16::from_le_bytes(take(bytes, big))),
        datatype::UINT16 => f64::from(u16::from_le_bytes(take(bytes, big))),
        datatype::INT32 => f64::from(i32::from_le_bytes(take(bytes, big))),
        datatype::UINT32 => f64::from(u32::from_le_bytes(take(bytes, big))),
        _ => f64::NAN,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cloud(points: &[[f32; 4]]) -> PointCloud2<'static> {
        PointCloud2::from_xyzi(Header::default(), points)
    }

    #[test]
    fn reads_points_and_drops_non_finite_ones() {
        let c = cloud(&[
            [1.0, 2.0, 3.0, 0.5],
            [f32::NAN, 0.0, 0.0, 0.0],
            [4.0, f32::INFINITY, 6.0, 0.0],
            [7.0, 8.0, 9.0, 1.0],
        ]);
        let p = c.xyz().unwrap();
        assert_eq!(p.points, vec![[1.0, 2.0, 3.0], [7.0, 8.0, 9.0]]);
        assert_eq!(p.dropped, 2);
    }

    #[test]
    fn organized_cloud_skips_row_padding() {
        // Two rows of two float64 xyz points, each row padded by 8 bytes.
        let mut data = Vec::new();
        for row in 0..2 {
            for col in 0..2 {
                for axis in 0..3 {
                    let v = (row * 100 + col * 10 + axis) as f64;
                    data.extend_from_slice(&v.to_be_bytes());
                }
            }
            data.extend_from_slice(&[0xAA; 8]);
        }
        let f = |name: &str, offset| PointField {
            name: name.into(),
            offset,
            datatype: datatype::FLOAT64,
            count: 1,
        };
        let c = PointCloud2 {
            header: Header::default(),
            height: 2,
            width: 2,
            fields: vec![f("x", 0), f("y", 8), f("z", 16)],
            is_bigendian: true,
            point_step: 24,
            row_step: 56,
            data: Cow::Owned(data[..104].to_vec()),
            is_dense: true,
        };
        let p = c.xyz().unwrap();
        assert_eq!(
            p.points,
            vec![
                [0.0, 1.0, 2.0],
                [10.0, 11.0, 12.0],
                [100.0, 101.0, 102.0],
                [110.0, 111.0, 112.0]
            ]
        );
    }

    #[test]
    fn bad_layouts_are_errors_not_panics() {
        let good = cloud(&[[1.0, 2.0, 3.0, 4.0]; 3]);
        let mut short = good.clone();
        short.data = Cow::Owned(good.data[..40].to_vec());
        let mut zero_step = good.clone();
        zero_step.point_step = 0;
        let mut past_step = good.clone();
        past_step.fields[3].offset = 14;
        let mut unknown = good.clone();
        unknown.fields[0].datatype = 9;
        let mut huge = good.clone();
        huge.width = u32::MAX;
        huge.height = u32::MAX;
        huge.point_step = u32::MAX;
        huge.row_step = u32::MAX;
        let mut no_z = good.clone();
        no_z.fields.retain(|f| f.name != "z");
        for (c, words) in [
            (short, "data holds 40"),
            (zero_step, "point_step is 0"),
            (past_step, "past point_step"),
            (unknown, "unknown datatype 9"),
            (huge, "needs 79228162458924105385300197375 bytes"),
            (no_z, "no field `z`"),
        ] {
            let err = c.xyz().unwrap_err().to_string();
            assert!(err.contains(words), "{err:?} should say {words:?}");
        }
    }
}
