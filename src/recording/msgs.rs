//! The messages of a recording: their `ros2msg` schema texts (as rosbag2 stores them: the type's
//! definition, then each type it uses after a line of `=` and `MSG: pkg/Type`), the CDR structs
//! that `robot::ros2::msgs` does not already have, and CDR encoding with the 4-byte
//! encapsulation header through `cdr-encoding` (the crate ros2-client serialises with).
//!
//! Definitions are those of ROS 2 Jazzy (the distribution pile's ROS 2 backend speaks), without
//! comments and constants except where a reader needs the constants (`Marker`).

use byteorder::{BigEndian, LittleEndian};
use serde::{Deserialize, Serialize, de::DeserializeOwned};

pub use crate::robot::ros2::msgs::{
    CameraInfo, Header, Image, Point, Pose, PoseStamped, Quaternion, Time,
};

/// `sensor_msgs/msg/Image`.
pub const IMAGE: &str = "sensor_msgs/msg/Image";
/// `sensor_msgs/msg/CameraInfo`.
pub const CAMERA_INFO: &str = "sensor_msgs/msg/CameraInfo";
/// `geometry_msgs/msg/PoseStamped`.
pub const POSE_STAMPED: &str = "geometry_msgs/msg/PoseStamped";
/// `tf2_msgs/msg/TFMessage`.
pub const TF_MESSAGE: &str = "tf2_msgs/msg/TFMessage";
/// `visualization_msgs/msg/MarkerArray`.
pub const MARKER_ARRAY: &str = "visualization_msgs/msg/MarkerArray";
/// `std_msgs/msg/String`.
pub const STRING: &str = "std_msgs/msg/String";

const HEADER: (&str, &str) = (
    "std_msgs/Header",
    "builtin_interfaces/Time stamp\nstring frame_id\n",
);
const TIME: (&str, &str) = ("builtin_interfaces/Time", "int32 sec\nuint32 nanosec\n");
const DURATION: (&str, &str) = ("builtin_interfaces/Duration", "int32 sec\nuint32 nanosec\n");
const POINT: (&str, &str) = ("geometry_msgs/Point", "float64 x\nfloat64 y\nfloat64 z\n");
const VECTOR3: (&str, &str) = ("geometry_msgs/Vector3", "float64 x\nfloat64 y\nfloat64 z\n");
const QUATERNION: (&str, &str) = (
    "geometry_msgs/Quaternion",
    "float64 x\nfloat64 y\nfloat64 z\nfloat64 w\n",
);
const POSE: (&str, &str) = (
    "geometry_msgs/Pose",
    "geometry_msgs/Point position\ngeometry_msgs/Quaternion orientation\n",
);
const COLOR: (&str, &str) = (
    "std_msgs/ColorRGBA",
    "float32 r\nfloat32 g\nfloat32 b\nfloat32 a\n",
);

/// The `ros2msg` schema text of `type_name` (one of the constants above), `None` for others.
pub fn schema_text(type_name: &str) -> Option<String> {
    let (body, deps): (&str, &[(&str, &str)]) = match type_name {
        IMAGE => (
            "std_msgs/Header header\nuint32 height\nuint32 width\nstring encoding\n\
             uint8 is_bigendian\nuint32 step\nuint8[] data\n",
            &[HEADER, TIME],
        ),
        CAMERA_INFO => (
            "std_msgs/Header header\nuint32 height\nuint32 width\nstring distortion_model\n\
             float64[] d\nfloat64[9] k\nfloat64[9] r\nfloat64[12] p\nuint32 binning_x\n\
             uint32 binning_y\nsensor_msgs/RegionOfInterest roi\n",
            &[
                HEADER,
                TIME,
                (
                    "sensor_msgs/RegionOfInterest",
                    "uint32 x_offset\nuint32 y_offset\nuint32 height\nuint32 width\nbool do_rectify\n",
                ),
            ],
        ),
        POSE_STAMPED => (
            "std_msgs/Header header\ngeometry_msgs/Pose pose\n",
            &[HEADER, TIME, POSE, POINT, QUATERNION],
        ),
        TF_MESSAGE => (
            "geometry_msgs/TransformStamped[] transforms\n",
            &[
                (
                    "geometry_msgs/TransformStamped",
                    "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/Transform transform\n",
                ),
                HEADER,
                TIME,
                (
                    "geometry_msgs/Transform",
                    "geometry_msgs/Vector3 translation\ngeometry_msgs/Quaternion rotation\n",
                ),
                VECTOR3,
                QUATERNION,
            ],
        ),
        MARKER_ARRAY => (
            "visualization_msgs/Marker[] markers\n",
            &[
                ("visualization_msgs/Marker", MARKER),
                HEADER,
                TIME,
                POSE,
                POINT,
                QUATERNION,
                VECTOR3,
                COLOR,
                DURATION,
                (
                    "sensor_msgs/CompressedImage",
                    "std_msgs/Header header\nstring format\nuint8[] data\n",
                ),
                ("visualization_msgs/UVCoordinate", "float32 u\nfloat32 v\n"),
                (
                    "visualization_msgs/MeshFile",
                    "string filename\nuint8[] data\n",
                ),
            ],
        ),
        STRING => ("string data\n", &[]),
        _ => return None,
    };
    let mut text = body.to_string();
    for (name, def) in deps {
        text.push_str(&"=".repeat(80));
        text.push_str("\nMSG: ");
        text.push_str(name);
        text.push('\n');
        text.push_str(def);
    }
    Some(text)
}

const MARKER: &str = "int32 ARROW=0\nint32 CUBE=1\nint32 SPHERE=2\nint32 CYLINDER=3\n\
int32 LINE_STRIP=4\nint32 LINE_LIST=5\nint32 CUBE_LIST=6\nint32 SPHERE_LIST=7\nint32 POINTS=8\n\
int32 TEXT_VIEW_FACING=9\nint32 MESH_RESOURCE=10\nint32 TRIANGLE_LIST=11\nint32 ARROW_STRIP=12\n\
int32 ADD=0\nint32 MODIFY=0\nint32 DELETE=2\nint32 DELETEALL=3\n\
std_msgs/Header header\nstring ns\nint32 id\nint32 type\nint32 action\ngeometry_msgs/Pose pose\n\
geometry_msgs/Vector3 scale\nstd_msgs/ColorRGBA color\nbuiltin_interfaces/Duration lifetime\n\
bool frame_locked\ngeometry_msgs/Point[] points\nstd_msgs/ColorRGBA[] colors\n\
string texture_resource\nsensor_msgs/CompressedImage texture\n\
visualization_msgs/UVCoordinate[] uv_coordinates\nstring text\nstring mesh_resource\n\
visualization_msgs/MeshFile mesh_file\nbool mesh_use_embedded_materials\n";

/// `std_msgs/msg/String`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct StdString {
    /// The text.
    pub data: String,
}

/// `geometry_msgs/Transform`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Transform {
    /// Translation (a `geometry_msgs/Vector3`, laid out as a point).
    pub translation: Point,
    /// Rotation.
    pub rotation: Quaternion,
}

/// `geometry_msgs/TransformStamped`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TransformStamped {
    /// Stamp and parent frame.
    pub header: Header,
    /// Child frame.
    pub child_frame_id: String,
    /// Child-to-parent transform.
    pub transform: Transform,
}

/// `tf2_msgs/msg/TFMessage`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TfMessage {
    /// The transforms.
    pub transforms: Vec<TransformStamped>,
}

/// `std_msgs/ColorRGBA`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ColorRgba {
    /// Red, 0..1.
    pub r: f32,
    /// Green, 0..1.
    pub g: f32,
    /// Blue, 0..1.
    pub b: f32,
    /// Opacity, 0..1.
    pub a: f32,
}

/// `sensor_msgs/CompressedImage` (a marker's texture; always empty here).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct CompressedImage {
    /// Stamp and frame.
    pub header: Header,
    /// `jpeg` or `png`.
    pub format: String,
    /// Encoded bytes.
    pub data: Vec<u8>,
}

/// `visualization_msgs/UVCoordinate`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct UvCoordinate {
    /// u.
    pub u: f32,
    /// v.
    pub v: f32,
}

/// `visualization_msgs/MeshFile` (always empty here).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct MeshFile {
    /// File name.
    pub filename: String,
    /// File content.
    pub data: Vec<u8>,
}

/// `visualization_msgs/Marker` (Jazzy layout).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Marker {
    /// Stamp and frame of `pose` and `points`.
    pub header: Header,
    /// Namespace.
    pub ns: String,
    /// Id within the namespace.
    pub id: i32,
    /// `ARROW` = 0, `LINE_STRIP` = 4, `LINE_LIST` = 5, `TEXT_VIEW_FACING` = 9, ...
    #[serde(rename = "type")]
    pub kind: i32,
    /// `ADD` = 0, `DELETEALL` = 3.
    pub action: i32,
    /// Pose of the marker.
    pub pose: Pose,
    /// Scale (a `geometry_msgs/Vector3`): line width, arrow shaft and head, text height.
    pub scale: Point,
    /// Colour.
    pub color: ColorRgba,
    /// 0 = forever (a `builtin_interfaces/Duration`, laid out as a time).
    pub lifetime: Time,
    /// Whether the marker follows its frame.
    pub frame_locked: bool,
    /// Points of lines and arrows.
    pub points: Vec<Point>,
    /// Per-point colours (empty: `color`).
    pub colors: Vec<ColorRgba>,
    /// Unused.
    pub texture_resource: String,
    /// Unused.
    pub texture: CompressedImage,
    /// Unused.
    pub uv_coordinates: Vec<UvCoordinate>,
    /// Text of a text marker.
    pub text: String,
    /// Unused.
    pub mesh_resource: String,
    /// Unused.
    pub mesh_file: MeshFile,
    /// Unused.
    pub mesh_use_embedded_materials: bool,
}

/// `visualization_msgs/msg/MarkerArray`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MarkerArray {
    /// The markers, in order.
    pub markers: Vec<Marker>,
}

/// `msg` as a serialised ROS 2 message: the CDR little-endian encapsulation header
/// (`00 01 00 00`), then the CDR body (aligned from after the header).
pub fn encode<T: Serialize>(msg: &T) -> Result<Vec<u8>, String> {
    let mut out = vec![0u8, 1, 0, 0];
    cdr_encoding::to_writer::<T, LittleEndian, _>(&mut out, msg).map_err(|e| e.to_string())?;
    Ok(out)
}

/// A serialised ROS 2 message decoded as `T`: plain CDR, either byte order.
pub fn decode<T: DeserializeOwned>(data: &[u8]) -> Result<T, String> {
    let (body, little) = match data {
        [0, 1, _, _, body @ ..] => (body, true),
        [0, 0, _, _, body @ ..] => (body, false),
        [a, b, _, _, ..] => {
            return Err(format!(
                "encapsulation {a:#04x} {b:#04x} is not plain CDR (00 00 or 00 01)"
            ));
        }
        _ => return Err(format!("{} bytes: shorter than a CDR header", data.len())),
    };
    let decoded = if little {
        cdr_encoding::from_bytes::<T, LittleEndian>(body)
    } else {
        cdr_encoding::from_bytes::<T, BigEndian>(body)
    };
    decoded.map(|(msg, _)| msg).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strings_are_cdr_with_header_and_terminator() {
        let bytes = encode(&StdString { data: "ab".into() }).unwrap();
        assert_eq!(bytes, [0, 1, 0, 0, 3, 0, 0, 0, b'a', b'b', 0]);
        let back: StdString = decode(&bytes).unwrap();
        assert_eq!(back.data, "ab");
    }

    #[test]
    fn doubles_align_after_the_header() {
        // Header (stamp 8 bytes, frame "t": 4 + 2) then a pose: the doubles start at 16 of the
        // body, not at 16 of the whole message.
        let msg = PoseStamped {
            header: Header {
                stamp: Time { sec: 1, nanosec: 2 },
                frame_id: "t".into(),
            },
            pose: Pose {
                position: Point {
                    x: 1.0,
                    y: 2.0,
                    z: 3.0,
                },
                orientation: Quaternion {
                    x: 0.0,
                    y: 0.0,
                    z: 0.0,
                    w: 1.0,
                },
            },
        };
        let bytes = encode(&msg).unwrap();
        assert_eq!(bytes.len(), 4 + 16 + 7 * 8);
        assert_eq!(&bytes[4 + 16..4 + 24], &1.0f64.to_le_bytes());
        assert_eq!(decode::<PoseStamped>(&bytes).unwrap(), msg);
    }

    #[test]
    fn bad_headers_are_errors() {
        assert!(decode::<StdString>(&[0, 1]).is_err());
        assert!(decode::<StdString>(&[0, 3, 0, 0, 1, 0, 0, 0, 0]).is_err());
        assert!(decode::<StdString>(&[0, 1, 0, 0, 200, 0, 0, 0, 0]).is_err());
    }

    #[test]
    fn every_type_has_a_schema() {
        for t in [
            IMAGE,
            CAMERA_INFO,
            POSE_STAMPED,
            TF_MESSAGE,
            MARKER_ARRAY,
            STRING,
        ] {
            let text = schema_text(t).unwrap();
            assert!(text.ends_with('\n'), "{t}");
        }
        assert!(schema_text("x/msg/Y").is_none());
    }
}
