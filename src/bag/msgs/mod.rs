//! The ROS 2 message types airfar decodes and writes, and the dispatch from a type name to
//! its decoder; everything else in a bag is carried as opaque bytes.

pub mod cdr;
pub mod cloud;
pub mod common;
pub mod json;
pub mod markers;
pub mod schema;
pub mod stamped;

pub use cloud::{CloudPoints, PointCloud2, PointField};
pub use common::{Header, Point, Pose, Quaternion, Time, Transform, Twist, Vector3};
pub use markers::{ColorRgba, Marker, MarkerArray, Path};
pub use stamped::{
    Odometry, PointStamped, PoseStamped, PoseWithCovariance, TfMessage, TransformStamped,
    TwistWithCovariance,
};

use crate::bag::error::{DecodeError, EncodeError};

/// A message type airfar has a decoder for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum MessageType {
    PointCloud2,
    Odometry,
    PointStamped,
    PoseStamped,
    TfMessage,
    Path,
    MarkerArray,
}

impl MessageType {
    pub const ALL: [MessageType; 7] = [
        MessageType::PointCloud2,
        MessageType::Odometry,
        MessageType::PointStamped,
        MessageType::PoseStamped,
        MessageType::TfMessage,
        MessageType::Path,
        MessageType::MarkerArray,
    ];

    /// The type's full ROS 2 name, `pkg/msg/Type`.
    pub fn ros_name(self) -> &'static str {
        match self {
            MessageType::PointCloud2 => "sensor_msgs/msg/PointCloud2",
            MessageType::Odometry => "nav_msgs/msg/Odometry",
            MessageType::PointStamped => "geometry_msgs/msg/PointStamped",
            MessageType::PoseStamped => "geometry_msgs/msg/PoseStamped",
            MessageType::TfMessage => "tf2_msgs/msg/TFMessage",
            MessageType::Path => "nav_msgs/msg/Path",
            MessageType::MarkerArray => "visualization_msgs/msg/MarkerArray",
        }
    }

    /// Looks a type name up, accepting the older `pkg/Type` spelling too.
    pub fn from_ros_name(name: &str) -> Option<MessageType> {
        let full = normalize_type_name(name);
        MessageType::ALL.into_iter().find(|t| t.ros_name() == full)
    }

    /// The ros2msg schema text with its dependencies.
    pub fn schema_text(self) -> String {
        // Every type in ALL has a definition; the schema unit test walks them all.
        schema::ros2msg(self.ros_name()).unwrap_or_default()
    }
}

/// `pkg/Type` → `pkg/msg/Type`; names that already have three parts are kept as they are.
pub fn normalize_type_name(name: &str) -> String {
    let parts: Vec<&str> = name.split('/').collect();
    match parts.as_slice() {
        [pkg, ty] => format!("{pkg}/msg/{ty}"),
        _ => name.to_string(),
    }
}

/// A decoded message of one of our types; a cloud borrows its point bytes from the payload.
// Odometry's two covariance matrices make it the large variant; messages are decoded one at a
// time and never stored in bulk, so boxing would only add an allocation per message.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub enum Decoded<'a> {
    PointCloud2(PointCloud2<'a>),
    Odometry(Odometry),
    PointStamped(PointStamped),
    PoseStamped(PoseStamped),
    TfMessage(TfMessage),
    Path(Path),
    MarkerArray(MarkerArray),
}

impl<'a> Decoded<'a> {
    /// Decodes a CDR payload as `ty`.
    pub fn decode(ty: MessageType, payload: &'a [u8]) -> Result<Decoded<'a>, DecodeError> {
        Ok(match ty {
            MessageType::PointCloud2 => Decoded::PointCloud2(cdr::decode(payload)?),
            MessageType::Odometry => Decoded::Odometry(cdr::decode(payload)?),
            MessageType::PointStamped => Decoded::PointStamped(cdr::decode(payload)?),
            MessageType::PoseStamped => Decoded::PoseStamped(cdr::decode(payload)?),
            MessageType::TfMessage => Decoded::TfMessage(cdr::decode(payload)?),
            MessageType::Path => Decoded::Path(cdr::decode(payload)?),
            MessageType::MarkerArray => Decoded::MarkerArray(cdr::decode(payload)?),
        })
    }

    /// Encodes the message as little-endian CDR.
    pub fn encode(&self) -> Result<Vec<u8>, EncodeError> {
        match self {
            Decoded::PointCloud2(m) => cdr::encode(m),
            Decoded::Odometry(m) => cdr::encode(m),
            Decoded::PointStamped(m) => cdr::encode(m),
            Decoded::PoseStamped(m) => cdr::encode(m),
            Decoded::TfMessage(m) => cdr::encode(m),
            Decoded::Path(m) => cdr::encode(m),
            Decoded::MarkerArray(m) => cdr::encode(m),
        }
    }

    pub fn message_type(&self) -> MessageType {
        match self {
            Decoded::PointCloud2(_) => MessageType::PointCloud2,
            Decoded::Odometry(_) => MessageType::Odometry,
            Decoded::PointStamped(_) => MessageType::PointStamped,
            Decoded::PoseStamped(_) => MessageType::PoseStamped,
            Decoded::TfMessage(_) => MessageType::TfMessage,
            Decoded::Path(_) => MessageType::Path,
            Decoded::MarkerArray(_) => MessageType::MarkerArray,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header() -> Header {
        Header {
            stamp: Time {
                sec: 12,
                nanosec: 345,
            },
            frame_id: "map".into(),
        }
    }

    fn samples() -> Vec<Decoded<'static>> {
        let pose = Pose {
            position: Vector3 {
                x: 1.5,
                y: -2.0,
                z: 3.25,
            },
            orientation: Quaternion {
                x: 0.0,
                y: 0.0,
                z: 0.6,
                w: 0.8,
            },
        };
        let mut odom = Odometry {
            header: header(),
            child_frame_id: "sensor".into(),
            ..Default::default()
        };
        odom.pose.pose = pose;
        odom.pose.covariance[35] = 0.5;
        odom.twist.twist.linear.x = 2.0;
        vec![
            Decoded::PointCloud2(PointCloud2::from_xyzi(header(), &[[1.0, 2.0, 3.0, 4.0]])),
            Decoded::Odometry(odom),
            Decoded::PointStamped(PointStamped {
                header: header(),
                point: pose.position,
            }),
            Decoded::PoseStamped(PoseStamped {
                header: header(),
                pose,
            }),
            Decoded::TfMessage(TfMessage {
                transforms: vec![TransformStamped {
                    header: header(),
                    child_frame_id: "base".into(),
                    transform: Transform {
                        translation: pose.position,
                        rotation: pose.orientation,
                    },
                }],
            }),
        ]
    }

    #[test]
    fn every_type_round_trips_in_both_byte_orders() {
        for msg in samples() {
            let ty = msg.message_type();
            let le = msg.encode().unwrap();
            assert_eq!(&le[..4], &cdr::CDR_LE);
            assert_eq!(Decoded::decode(ty, &le).unwrap(), msg, "{ty:?} LE");
            let be = match &msg {
                Decoded::PointCloud2(m) => cdr::encode_big_endian(m).unwrap(),
                Decoded::Odometry(m) => cdr::encode_big_endian(m).unwrap(),
                Decoded::PointStamped(m) => cdr::encode_big_endian(m).unwrap(),
                Decoded::PoseStamped(m) => cdr::encode_big_endian(m).unwrap(),
                Decoded::TfMessage(m) => cdr::encode_big_endian(m).unwrap(),
                Decoded::Path(m) => cdr::encode_big_endian(m).unwrap(),
                Decoded::MarkerArray(m) => cdr::encode_big_endian(m).unwrap(),
            };
            assert_eq!(Decoded::decode(ty, &be).unwrap(), msg, "{ty:?} BE");
        }
    }

    #[test]
    fn outputs_round_trip() {
        let path = Decoded::Path(Path {
            header: header(),
            poses: vec![
                PoseStamped {
                    header: header(),
                    pose: Pose::default()
                };
                3
            ],
        });
        let marker = Marker {
            header: header(),
            ns: "graph".into(),
            id: 7,
            kind: Marker::LINE_LIST,
            points: vec![
                Vector3 {
                    x: 1.0,
                    y: 2.0,
                    z: 3.0
                };
                2
            ],
            colors: vec![ColorRgba {
                r: 1.0,
                g: 0.0,
                b: 0.0,
                a: 1.0,
            }],
            ..Default::default()
        };
        let array = Decoded::MarkerArray(MarkerArray {
            markers: vec![marker],
        });
        for msg in [path, array] {
            let ty = msg.message_type();
            assert_eq!(Decoded::decode(ty, &msg.encode().unwrap()).unwrap(), msg);
            assert!(ty.schema_text().contains("MSG: std_msgs/Header\n"));
        }
    }

    #[test]
    fn cloud_points_are_borrowed_from_the_payload_not_copied() {
        let payload = samples().remove(0).encode().unwrap();
        let Ok(Decoded::PointCloud2(cloud)) = Decoded::decode(MessageType::PointCloud2, &payload)
        else {
            panic!("decodes")
        };
        assert!(matches!(cloud.data, std::borrow::Cow::Borrowed(_)));
    }

    #[test]
    fn truncated_or_lying_payloads_are_errors() {
        let goal = samples().remove(2).encode().unwrap();
        for cut in 0..goal.len() {
            assert!(Decoded::decode(MessageType::PointStamped, &goal[..cut]).is_err());
        }
        // A frame_id whose length runs far past the buffer.
        let mut lying = goal.clone();
        lying[12..16].copy_from_slice(&u32::MAX.to_le_bytes());
        let err = Decoded::decode(MessageType::PointStamped, &lying).unwrap_err();
        assert!(matches!(err, DecodeError::Cdr(_)), "{err}");
        let mut xcdr = goal;
        xcdr[1] = 0x07;
        assert!(matches!(
            Decoded::decode(MessageType::PointStamped, &xcdr),
            Err(DecodeError::Encapsulation(0, 7))
        ));
    }

    #[test]
    fn old_style_type_names_are_accepted() {
        assert_eq!(
            MessageType::from_ros_name("sensor_msgs/PointCloud2"),
            Some(MessageType::PointCloud2)
        );
        assert_eq!(
            normalize_type_name("test_msgs/BasicTypes"),
            "test_msgs/msg/BasicTypes"
        );
        assert_eq!(MessageType::from_ros_name("std_msgs/msg/String"), None);
    }
}
