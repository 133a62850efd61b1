//! ros2msg schema texts of the types we write, each followed by its dependencies in the
//! `=====` / `MSG: pkg/Type` layout that rosbag2's MCAP storage and Foxglove expect.

/// One definition: its name as `pkg/Type`, its body, and the types its fields name.
struct Def {
    name: &'static str,
    body: &'static str,
    uses: &'static [&'static str],
}

const DEFS: &[Def] = &[
    Def {
        name: "builtin_interfaces/Time",
        body: "int32 sec\nuint32 nanosec\n",
        uses: &[],
    },
    Def {
        name: "std_msgs/Header",
        body: "builtin_interfaces/Time stamp\nstring frame_id\n",
        uses: &["builtin_interfaces/Time"],
    },
    Def {
        name: "sensor_msgs/PointField",
        body: "uint8 INT8=1\nuint8 UINT8=2\nuint8 INT16=3\nuint8 UINT16=4\nuint8 INT32=5\n\
               uint8 UINT32=6\nuint8 FLOAT32=7\nuint8 FLOAT64=8\n\
               string name\nuint32 offset\nuint8 datatype\nuint32 count\n",
        uses: &[],
    },
    Def {
        name: "sensor_msgs/PointCloud2",
        body: "std_msgs/Header header\nuint32 height\nuint32 width\n\
               sensor_msgs/PointField[] fields\nbool is_bigendian\nuint32 point_step\n\
               uint32 row_step\nuint8[] data\nbool is_dense\n",
        uses: &["std_msgs/Header", "sensor_msgs/PointField"],
    },
    Def {
        name: "geometry_msgs/Point",
        body: "float64 x\nfloat64 y\nfloat64 z\n",
        uses: &[],
    },
    Def {
        name: "geometry_msgs/Vector3",
        body: "float64 x\nfloat64 y\nfloat64 z\n",
        uses: &[],
    },
    Def {
        name: "geometry_msgs/Quaternion",
        body: "float64 x\nfloat64 y\nfloat64 z\nfloat64 w\n",
        uses: &[],
    },
    Def {
        name: "geometry_msgs/Pose",
        body: "geometry_msgs/Point position\ngeometry_msgs/Quaternion orientation\n",
        uses: &["geometry_msgs/Point", "geometry_msgs/Quaternion"],
    },
    Def {
        name: "geometry_msgs/PoseWithCovariance",
        body: "geometry_msgs/Pose pose\nfloat64[36] covariance\n",
        uses: &["geometry_msgs/Pose"],
    },
    Def {
        name: "geometry_msgs/Twist",
        body: "geometry_msgs/Vector3 linear\ngeometry_msgs/Vector3 angular\n",
        uses: &["geometry_msgs/Vector3"],
    },
    Def {
        name: "geometry_msgs/TwistWithCovariance",
        body: "geometry_msgs/Twist twist\nfloat64[36] covariance\n",
        uses: &["geometry_msgs/Twist"],
    },
    Def {
        name: "nav_msgs/Odometry",
        body: "std_msgs/Header header\nstring child_frame_id\n\
               geometry_msgs/PoseWithCovariance pose\ngeometry_msgs/TwistWithCovariance twist\n",
        uses: &[
            "std_msgs/Header",
            "geometry_msgs/PoseWithCovariance",
            "geometry_msgs/TwistWithCovariance",
        ],
    },
    Def {
        name: "geometry_msgs/PointStamped",
        body: "std_msgs/Header header\ngeometry_msgs/Point point\n",
        uses: &["std_msgs/Header", "geometry_msgs/Point"],
    },
    Def {
        name: "geometry_msgs/PoseStamped",
        body: "std_msgs/Header header\ngeometry_msgs/Pose pose\n",
        uses: &["std_msgs/Header", "geometry_msgs/Pose"],
    },
    Def {
        name: "geometry_msgs/Transform",
        body: "geometry_msgs/Vector3 translation\ngeometry_msgs/Quaternion rotation\n",
        uses: &["geometry_msgs/Vector3", "geometry_msgs/Quaternion"],
    },
    Def {
        name: "geometry_msgs/TransformStamped",
        body: "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/Transform transform\n",
        uses: &["std_msgs/Header", "geometry_msgs/Transform"],
    },
    Def {
        name: "tf2_msgs/TFMessage",
        body: "geometry_msgs/TransformStamped[] transforms\n",
        uses: &["geometry_msgs/TransformStamped"],
    },
    Def {
        name: "nav_msgs/Path",
        body: "std_msgs/Header header\ngeometry_msgs/PoseStamped[] poses\n",
        uses: &["std_msgs/Header", "geometry_msgs/PoseStamped"],
    },
    Def {
        name: "builtin_interfaces/Duration",
        body: "int32 sec\nuint32 nanosec\n",
        uses: &[],
    },
    Def {
        name: "std_msgs/ColorRGBA",
        body: "float32 r\nfloat32 g\nfloat32 b\nfloat32 a\n",
        uses: &[],
    },
    Def {
        name: "sensor_msgs/CompressedImage",
        body: "std_msgs/Header header\nstring format\nuint8[] data\n",
        uses: &["std_msgs/Header"],
    },
    Def {
        name: "visualization_msgs/UVCoordinate",
        body: "float32 u\nfloat32 v\n",
        uses: &[],
    },
    Def {
        name: "visualization_msgs/MeshFile",
        body: "string filename\nuint8[] data\n",
        uses: &[],
    },
    Def {
        name: "visualization_msgs/Marker",
        body: "int32 ARROW=0\nint32 CUBE=1\nint32 SPHERE=2\nint32 CYLINDER=3\n\
               int32 LINE_STRIP=4\nint32 LINE_LIST=5\nint32 CUBE_LIST=6\nint32 SPHERE_LIST=7\n\
               int32 POINTS=8\nint32 TEXT_VIEW_FACING=9\nint32 MESH_RESOURCE=10\n\
               int32 TRIANGLE_LIST=11\nint32 ADD=0\nint32 MODIFY=0\nint32 DELETE=2\n\
               int32 DELETEALL=3\n\
               std_msgs/Header header\nstring ns\nint32 id\nint32 type\nint32 action\n\
               geometry_msgs/Pose pose\ngeometry_msgs/Vector3 scale\nstd_msgs/ColorRGBA color\n\
               builtin_interfaces/Duration lifetime\nbool frame_locked\n\
               geometry_msgs/Point[] points\nstd_msgs/ColorRGBA[] colors\n\
               string texture_resource\nsensor_msgs/CompressedImage texture\n\
               visualization_msgs/UVCoordinate[] uv_coordinates\nstring text\n\
               string mesh_resource\nvisualization_msgs/MeshFile mesh_file\n\
               bool mesh_use_embedded_materials\n",
        uses: &[
            "std_msgs/Header",
            "geometry_msgs/Pose",
            "geometry_msgs/Vector3",
            "std_msgs/ColorRGBA",
            "builtin_interfaces/Duration",
            "geometry_msgs/Point",
            "sensor_msgs/CompressedImage",
            "visualization_msgs/UVCoordinate",
            "visualization_msgs/MeshFile",
        ],
    },
    Def {
        name: "visualization_msgs/MarkerArray",
        body: "visualization_msgs/Marker[] markers\n",
        uses: &["visualization_msgs/Marker"],
    },
];

const SEPARATOR: &str =
    "================================================================================\n";

fn def(name: &str) -> Option<&'static Def> {
    DEFS.iter().find(|d| d.name == name)
}

/// The full ros2msg schema text of `ros_type` (`pkg/msg/Type` or `pkg/Type`), or None for a
/// type we do not know.
pub fn ros2msg(ros_type: &str) -> Option<String> {
    let short = ros_type.replacen("/msg/", "/", 1);
    let root = def(&short)?;
    let mut order: Vec<&'static str> = Vec::new();
    collect(root, &mut order);
    let mut text = root.body.to_string();
    for name in order {
        let d = def(name)?;
        text.push_str(SEPARATOR);
        text.push_str("MSG: ");
        text.push_str(name);
        text.push('\n');
        text.push_str(d.body);
    }
    Some(text)
}

/// Dependencies depth first, each once, in the order a reader meets them.
fn collect(d: &Def, order: &mut Vec<&'static str>) {
    for &used in d.uses {
        if !order.contains(&used) {
            order.push(used);
            if let Some(next) = def(used) {
                collect(next, order);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_dependency_is_defined_and_listed_once() {
        for d in DEFS {
            let text = ros2msg(d.name).unwrap();
            for line in text.lines().filter(|l| l.starts_with("MSG: ")) {
                assert_eq!(
                    text.matches(&format!("{line}\n")).count(),
                    1,
                    "{line} twice"
                );
            }
            for used in d.uses {
                assert!(
                    text.contains(&format!("MSG: {used}\n")),
                    "{} lacks {used}",
                    d.name
                );
            }
        }
    }

    #[test]
    fn odometry_schema_lists_nested_types() {
        let text = ros2msg("nav_msgs/msg/Odometry").unwrap();
        assert!(text.starts_with("std_msgs/Header header\n"));
        for t in [
            "builtin_interfaces/Time",
            "geometry_msgs/Point",
            "geometry_msgs/Vector3",
        ] {
            assert!(text.contains(&format!("MSG: {t}\n")));
        }
        assert!(ros2msg("std_msgs/msg/String").is_none());
    }
}
