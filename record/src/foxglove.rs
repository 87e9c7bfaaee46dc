//! Foxglove's well-known message schemas in protobuf encoding: the message structs (field names
//! and numbers as Foxglove publishes them in `foxglove/*.proto`) and, for each schema, the
//! serialized `FileDescriptorSet` an MCAP schema record carries, taken from Foxglove's own
//! `foxglove` crate (default features off: its generated descriptors only, no server or
//! runtime).
//!
//! The structs are ours, not the crate's: they are what the recorder writes and the replay
//! reads, with `prost_types` timestamps. That they agree with Foxglove's descriptors is tested
//! here on the wire (decoding their bytes with the descriptors) and, field by field, against the
//! descriptors Foxglove publishes on PyPI (`record/tests`).
//!
//! Only the schemas an episode recording uses are here, with every message type they reference.

use prost_types::FileDescriptorSet;

pub use prost_types::{Duration, Timestamp};

/// A vector in 3D space that represents a direction only.
#[derive(Clone, Copy, PartialEq, prost::Message)]
pub struct Vector3 {
    /// x coordinate length.
    #[prost(double, tag = "1")]
    pub x: f64,
    /// y coordinate length.
    #[prost(double, tag = "2")]
    pub y: f64,
    /// z coordinate length.
    #[prost(double, tag = "3")]
    pub z: f64,
}

/// A quaternion representing a rotation in 3D space.
#[derive(Clone, Copy, PartialEq, prost::Message)]
pub struct Quaternion {
    /// x value.
    #[prost(double, tag = "1")]
    pub x: f64,
    /// y value.
    #[prost(double, tag = "2")]
    pub y: f64,
    /// z value.
    #[prost(double, tag = "3")]
    pub z: f64,
    /// w value.
    #[prost(double, tag = "4")]
    pub w: f64,
}

/// A point representing a position in 3D space.
#[derive(Clone, Copy, PartialEq, prost::Message)]
pub struct Point3 {
    /// x coordinate position.
    #[prost(double, tag = "1")]
    pub x: f64,
    /// y coordinate position.
    #[prost(double, tag = "2")]
    pub y: f64,
    /// z coordinate position.
    #[prost(double, tag = "3")]
    pub z: f64,
}

/// A color in RGBA format, each channel in [0, 1].
#[derive(Clone, Copy, PartialEq, prost::Message)]
pub struct Color {
    /// Red.
    #[prost(double, tag = "1")]
    pub r: f64,
    /// Green.
    #[prost(double, tag = "2")]
    pub g: f64,
    /// Blue.
    #[prost(double, tag = "3")]
    pub b: f64,
    /// Alpha.
    #[prost(double, tag = "4")]
    pub a: f64,
}

/// A position and orientation for an object or reference frame in 3D space.
#[derive(Clone, Copy, PartialEq, prost::Message)]
pub struct Pose {
    /// Point denoting position in 3D space.
    #[prost(message, optional, tag = "1")]
    pub position: Option<Vector3>,
    /// Quaternion denoting orientation in 3D space.
    #[prost(message, optional, tag = "2")]
    pub orientation: Option<Quaternion>,
}

/// A key with its associated value.
#[derive(Clone, PartialEq, prost::Message)]
pub struct KeyValuePair {
    /// Key.
    #[prost(string, tag = "1")]
    pub key: String,
    /// Value.
    #[prost(string, tag = "2")]
    pub value: String,
}

/// A transform between two reference frames in 3D space (`foxglove.FrameTransform`).
#[derive(Clone, PartialEq, prost::Message)]
pub struct FrameTransform {
    /// Timestamp of transform.
    #[prost(message, optional, tag = "1")]
    pub timestamp: Option<Timestamp>,
    /// Name of the parent frame.
    #[prost(string, tag = "2")]
    pub parent_frame_id: String,
    /// Name of the child frame.
    #[prost(string, tag = "3")]
    pub child_frame_id: String,
    /// Translation component of the transform.
    #[prost(message, optional, tag = "4")]
    pub translation: Option<Vector3>,
    /// Rotation component of the transform.
    #[prost(message, optional, tag = "5")]
    pub rotation: Option<Quaternion>,
}

/// A timestamped pose in a named coordinate frame (`foxglove.PoseInFrame`).
#[derive(Clone, PartialEq, prost::Message)]
pub struct PoseInFrame {
    /// Timestamp of pose.
    #[prost(message, optional, tag = "1")]
    pub timestamp: Option<Timestamp>,
    /// Frame of reference for pose position and orientation.
    #[prost(string, tag = "2")]
    pub frame_id: String,
    /// Pose in 3D space.
    #[prost(message, optional, tag = "3")]
    pub pose: Option<Pose>,
}

/// A compressed image (`foxglove.CompressedImage`).
#[derive(Clone, PartialEq, prost::Message)]
pub struct CompressedImage {
    /// Timestamp of image.
    #[prost(message, optional, tag = "1")]
    pub timestamp: Option<Timestamp>,
    /// Frame of reference for the image.
    #[prost(string, tag = "4")]
    pub frame_id: String,
    /// Compressed image data.
    #[prost(bytes = "vec", tag = "2")]
    pub data: Vec<u8>,
    /// Image format (`png`, `jpeg`, `webp`, `avif`).
    #[prost(string, tag = "3")]
    pub format: String,
}

/// A log message's level (`foxglove.Log.Level`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, prost::Enumeration)]
#[repr(i32)]
pub enum LogLevel {
    /// Unknown log level.
    Unknown = 0,
    /// Debug log level.
    Debug = 1,
    /// Info log level.
    Info = 2,
    /// Warning log level.
    Warning = 3,
    /// Error log level.
    Error = 4,
    /// Fatal log level.
    Fatal = 5,
}

/// A log message (`foxglove.Log`).
#[derive(Clone, PartialEq, prost::Message)]
pub struct Log {
    /// Timestamp of log message.
    #[prost(message, optional, tag = "1")]
    pub timestamp: Option<Timestamp>,
    /// Log level.
    #[prost(enumeration = "LogLevel", tag = "2")]
    pub level: i32,
    /// Log message.
    #[prost(string, tag = "3")]
    pub message: String,
    /// Process or node name.
    #[prost(string, tag = "4")]
    pub name: String,
    /// Filename.
    #[prost(string, tag = "5")]
    pub file: String,
    /// Line number in the file.
    #[prost(fixed32, tag = "6")]
    pub line: u32,
}

/// Which entities a deletion removes (`foxglove.SceneEntityDeletion.Type`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, prost::Enumeration)]
#[repr(i32)]
pub enum DeletionType {
    /// Delete the entity whose id matches.
    MatchingId = 0,
    /// Delete every entity on the topic.
    All = 1,
}

/// Command to remove previously published entities (`foxglove.SceneEntityDeletion`).
#[derive(Clone, PartialEq, prost::Message)]
pub struct SceneEntityDeletion {
    /// Only matching entities earlier than this timestamp are deleted.
    #[prost(message, optional, tag = "1")]
    pub timestamp: Option<Timestamp>,
    /// Type of deletion action to perform.
    #[prost(enumeration = "DeletionType", tag = "2")]
    pub r#type: i32,
    /// Identifier which must match if the type is `MATCHING_ID`.
    #[prost(string, tag = "3")]
    pub id: String,
}

/// A primitive representing an arrow.
#[derive(Clone, PartialEq, prost::Message)]
pub struct ArrowPrimitive {
    /// Position of the arrow's tail and orientation of the arrow.
    #[prost(message, optional, tag = "1")]
    pub pose: Option<Pose>,
    /// Length of the arrow shaft.
    #[prost(double, tag = "2")]
    pub shaft_length: f64,
    /// Diameter of the arrow shaft.
    #[prost(double, tag = "3")]
    pub shaft_diameter: f64,
    /// Length of the arrow head.
    #[prost(double, tag = "4")]
    pub head_length: f64,
    /// Diameter of the arrow head.
    #[prost(double, tag = "5")]
    pub head_diameter: f64,
    /// Color of the arrow.
    #[prost(message, optional, tag = "6")]
    pub color: Option<Color>,
}

/// A primitive representing a cube or rectangular prism.
#[derive(Clone, PartialEq, prost::Message)]
pub struct CubePrimitive {
    /// Position of the center of the cube and orientation of the cube.
    #[prost(message, optional, tag = "1")]
    pub pose: Option<Pose>,
    /// Size of the cube along each axis.
    #[prost(message, optional, tag = "2")]
    pub size: Option<Vector3>,
    /// Color of the cube.
    #[prost(message, optional, tag = "3")]
    pub color: Option<Color>,
}

/// A primitive representing a sphere or ellipsoid.
#[derive(Clone, PartialEq, prost::Message)]
pub struct SpherePrimitive {
    /// Position of the center of the sphere and orientation of the sphere.
    #[prost(message, optional, tag = "1")]
    pub pose: Option<Pose>,
    /// Size (diameter) of the sphere along each axis.
    #[prost(message, optional, tag = "2")]
    pub size: Option<Vector3>,
    /// Color of the sphere.
    #[prost(message, optional, tag = "3")]
    pub color: Option<Color>,
}

/// A primitive representing a cylinder, elliptic cylinder, or truncated cone.
#[derive(Clone, PartialEq, prost::Message)]
pub struct CylinderPrimitive {
    /// Position of the center of the cylinder and its orientation.
    #[prost(message, optional, tag = "1")]
    pub pose: Option<Pose>,
    /// Size of the cylinder's bounding box.
    #[prost(message, optional, tag = "2")]
    pub size: Option<Vector3>,
    /// Ratio of the bottom face's diameter to the bounding box's, in [0, 1].
    #[prost(double, tag = "3")]
    pub bottom_scale: f64,
    /// Ratio of the top face's diameter to the bounding box's, in [0, 1].
    #[prost(double, tag = "4")]
    pub top_scale: f64,
    /// Color of the cylinder.
    #[prost(message, optional, tag = "5")]
    pub color: Option<Color>,
}

/// How a line primitive's points form lines (`foxglove.LinePrimitive.Type`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, prost::Enumeration)]
#[repr(i32)]
pub enum LineType {
    /// Connected segments 0-1, 1-2, ..., (n-1)-n.
    LineStrip = 0,
    /// Closed polygon 0-1, 1-2, ..., (n-1)-n, n-0.
    LineLoop = 1,
    /// Separate segments 0-1, 2-3, 4-5, ...
    LineList = 2,
}

/// A primitive representing a series of points connected by lines.
#[derive(Clone, PartialEq, prost::Message)]
pub struct LinePrimitive {
    /// Drawing primitive to use for lines.
    #[prost(enumeration = "LineType", tag = "1")]
    pub r#type: i32,
    /// Origin of lines relative to reference frame.
    #[prost(message, optional, tag = "2")]
    pub pose: Option<Pose>,
    /// Line thickness.
    #[prost(double, tag = "3")]
    pub thickness: f64,
    /// Whether `thickness` is in screen pixels (true) or world units (false).
    #[prost(bool, tag = "4")]
    pub scale_invariant: bool,
    /// Points along the line.
    #[prost(message, repeated, tag = "5")]
    pub points: Vec<Point3>,
    /// Solid color for the whole line.
    #[prost(message, optional, tag = "6")]
    pub color: Option<Color>,
    /// Per-point colors.
    #[prost(message, repeated, tag = "7")]
    pub colors: Vec<Color>,
    /// Indices into `points` and `colors`.
    #[prost(fixed32, repeated, tag = "8")]
    pub indices: Vec<u32>,
}

/// A primitive representing a set of triangles.
#[derive(Clone, PartialEq, prost::Message)]
pub struct TriangleListPrimitive {
    /// Origin of triangles relative to reference frame.
    #[prost(message, optional, tag = "1")]
    pub pose: Option<Pose>,
    /// Vertices, as triples.
    #[prost(message, repeated, tag = "2")]
    pub points: Vec<Point3>,
    /// Solid color for the whole shape.
    #[prost(message, optional, tag = "3")]
    pub color: Option<Color>,
    /// Per-vertex colors.
    #[prost(message, repeated, tag = "4")]
    pub colors: Vec<Color>,
    /// Indices into `points` and `colors`.
    #[prost(fixed32, repeated, tag = "5")]
    pub indices: Vec<u32>,
}

/// A primitive representing a text label.
#[derive(Clone, PartialEq, prost::Message)]
pub struct TextPrimitive {
    /// Position of the center of the text box and orientation of the text.
    #[prost(message, optional, tag = "1")]
    pub pose: Option<Pose>,
    /// Whether the text always faces the camera.
    #[prost(bool, tag = "2")]
    pub billboard: bool,
    /// Font size (height of one line of text).
    #[prost(double, tag = "3")]
    pub font_size: f64,
    /// Whether `font_size` is in screen pixels (true) or world units (false).
    #[prost(bool, tag = "4")]
    pub scale_invariant: bool,
    /// Color of the text.
    #[prost(message, optional, tag = "5")]
    pub color: Option<Color>,
    /// Text.
    #[prost(string, tag = "6")]
    pub text: String,
}

/// A primitive representing a 3D model file.
#[derive(Clone, PartialEq, prost::Message)]
pub struct ModelPrimitive {
    /// Origin of model relative to reference frame.
    #[prost(message, optional, tag = "1")]
    pub pose: Option<Pose>,
    /// Scale factor to apply to the model along each axis.
    #[prost(message, optional, tag = "2")]
    pub scale: Option<Vector3>,
    /// Solid color for the whole model if `override_color` is true.
    #[prost(message, optional, tag = "3")]
    pub color: Option<Color>,
    /// Whether to use `color` instead of the model's materials.
    #[prost(bool, tag = "4")]
    pub override_color: bool,
    /// URL pointing to the model file.
    #[prost(string, tag = "5")]
    pub url: String,
    /// Media type of the embedded model.
    #[prost(string, tag = "6")]
    pub media_type: String,
    /// Embedded model.
    #[prost(bytes = "vec", tag = "7")]
    pub data: Vec<u8>,
}

/// A visual element in a 3D scene (`foxglove.SceneEntity`).
#[derive(Clone, PartialEq, prost::Message)]
pub struct SceneEntity {
    /// Timestamp of the entity.
    #[prost(message, optional, tag = "1")]
    pub timestamp: Option<Timestamp>,
    /// Frame of reference.
    #[prost(string, tag = "2")]
    pub frame_id: String,
    /// Identifier; an entity replaces any prior entity on the same topic with the same id.
    #[prost(string, tag = "3")]
    pub id: String,
    /// Time after which the entity is removed; zero keeps it until replaced or deleted.
    #[prost(message, optional, tag = "4")]
    pub lifetime: Option<Duration>,
    /// Whether the entity follows `frame_id` as it moves relative to the fixed frame.
    #[prost(bool, tag = "5")]
    pub frame_locked: bool,
    /// Additional metadata; keys must be unique.
    #[prost(message, repeated, tag = "6")]
    pub metadata: Vec<KeyValuePair>,
    /// Arrow primitives.
    #[prost(message, repeated, tag = "7")]
    pub arrows: Vec<ArrowPrimitive>,
    /// Cube primitives.
    #[prost(message, repeated, tag = "8")]
    pub cubes: Vec<CubePrimitive>,
    /// Sphere primitives.
    #[prost(message, repeated, tag = "9")]
    pub spheres: Vec<SpherePrimitive>,
    /// Cylinder primitives.
    #[prost(message, repeated, tag = "10")]
    pub cylinders: Vec<CylinderPrimitive>,
    /// Line primitives.
    #[prost(message, repeated, tag = "11")]
    pub lines: Vec<LinePrimitive>,
    /// Triangle list primitives.
    #[prost(message, repeated, tag = "12")]
    pub triangles: Vec<TriangleListPrimitive>,
    /// Text primitives.
    #[prost(message, repeated, tag = "13")]
    pub texts: Vec<TextPrimitive>,
    /// Model primitives.
    #[prost(message, repeated, tag = "14")]
    pub models: Vec<ModelPrimitive>,
}

/// An update to the entities displayed in a 3D scene (`foxglove.SceneUpdate`).
#[derive(Clone, PartialEq, prost::Message)]
pub struct SceneUpdate {
    /// Scene entities to delete.
    #[prost(message, repeated, tag = "1")]
    pub deletions: Vec<SceneEntityDeletion>,
    /// Scene entities to add or replace.
    #[prost(message, repeated, tag = "2")]
    pub entities: Vec<SceneEntity>,
}

/// A protobuf timestamp from nanoseconds.
pub fn timestamp(ns: u64) -> Timestamp {
    Timestamp {
        seconds: i64::try_from(ns / 1_000_000_000).unwrap_or(i64::MAX),
        // The remainder of a division by 1e9 always fits an i32.
        nanos: i32::try_from(ns % 1_000_000_000).unwrap_or(0),
    }
}

// --- Schema descriptors ------------------------------------------------------------------------

/// The schemas an episode recording writes, by their MCAP schema name.
pub const SCHEMA_NAMES: &[&str] = &[
    "foxglove.FrameTransform",
    "foxglove.PoseInFrame",
    "foxglove.CompressedImage",
    "foxglove.Log",
    "foxglove.SceneUpdate",
];

/// Foxglove's own schema of `full_name`, from the `foxglove` crate: the descriptor set Foxglove
/// generates from its `.proto` files with every file they import.
fn official_schema(full_name: &str) -> Option<foxglove::Schema> {
    use foxglove::Encode;
    use foxglove::messages as m;
    match full_name {
        "foxglove.FrameTransform" => m::FrameTransform::get_schema(),
        "foxglove.PoseInFrame" => m::PoseInFrame::get_schema(),
        "foxglove.CompressedImage" => m::CompressedImage::get_schema(),
        "foxglove.Log" => m::Log::get_schema(),
        "foxglove.SceneUpdate" => m::SceneUpdate::get_schema(),
        _ => None,
    }
}

/// The descriptor set for the schema `full_name` ("foxglove.SceneUpdate"): its file and every
/// file it imports, as Foxglove publishes them. `None` for a schema not listed in
/// [`SCHEMA_NAMES`].
pub fn descriptor_set(full_name: &str) -> Option<FileDescriptorSet> {
    let data = schema_data(full_name)?;
    // The crate's descriptors are generated by protoc; a failure to decode them would be a
    // broken build of that crate, which the tests catch.
    prost::Message::decode(data.as_slice()).ok()
}

/// [`descriptor_set`], serialized as an MCAP `protobuf` schema record's data.
pub fn schema_data(full_name: &str) -> Option<Vec<u8>> {
    let schema = official_schema(full_name)?;
    (schema.encoding == "protobuf").then(|| schema.data.into_owned())
}

#[cfg(test)]
mod tests {
    use super::*;
    use prost::Message;
    use prost_reflect::{DescriptorPool, DynamicMessage, Value};

    fn pool_for(name: &str) -> DescriptorPool {
        let bytes = schema_data(name).expect("a listed schema");
        DescriptorPool::decode(bytes.as_slice()).unwrap_or_else(|e| panic!("{name}: {e}"))
    }

    #[test]
    fn every_schema_is_a_closed_descriptor_set() {
        for name in SCHEMA_NAMES {
            let pool = pool_for(name);
            assert!(pool.get_message_by_name(name).is_some(), "{name}");
        }
        assert!(descriptor_set("foxglove.Nothing").is_none());
    }

    #[test]
    fn structs_and_descriptors_agree_on_the_wire() {
        let entity = SceneEntity {
            timestamp: Some(timestamp(1_500_000_000)),
            frame_id: "world".into(),
            id: "room-3".into(),
            lines: vec![LinePrimitive {
                r#type: LineType::LineLoop as i32,
                thickness: 0.05,
                points: vec![
                    Point3 {
                        x: 1.0,
                        y: 2.0,
                        z: 0.0,
                    },
                    Point3 {
                        x: 3.0,
                        y: 2.0,
                        z: 0.0,
                    },
                ],
                indices: vec![0, 1],
                ..Default::default()
            }],
            texts: vec![TextPrimitive {
                text: "kitchen".into(),
                font_size: 0.3,
                ..Default::default()
            }],
            ..Default::default()
        };
        let update = SceneUpdate {
            deletions: vec![SceneEntityDeletion {
                r#type: DeletionType::All as i32,
                ..Default::default()
            }],
            entities: vec![entity],
        };
        let pool = pool_for("foxglove.SceneUpdate");
        let desc = pool
            .get_message_by_name("foxglove.SceneUpdate")
            .expect("listed");
        let dynamic = DynamicMessage::decode(desc, update.encode_to_vec().as_slice())
            .expect("the bytes decode with the descriptor");
        let json = format!("{dynamic:?}");
        assert!(json.contains("kitchen"), "{json}");
        let Some(Value::List(entities)) = dynamic
            .get_field_by_name("entities")
            .map(|v| v.into_owned())
        else {
            panic!("entities is a list");
        };
        let Value::Message(e) = &entities[0] else {
            panic!("an entity is a message")
        };
        assert_eq!(
            e.get_field_by_name("id").map(|v| v.into_owned()),
            Some(Value::String("room-3".into()))
        );
        let Some(Value::List(lines)) = e.get_field_by_name("lines").map(|v| v.into_owned()) else {
            panic!("lines is a list");
        };
        let Value::Message(line) = &lines[0] else {
            panic!("a line is a message")
        };
        assert_eq!(
            line.get_field_by_name("type").map(|v| v.into_owned()),
            Some(Value::EnumNumber(1))
        );
        assert_eq!(
            line.get_field_by_name("indices").map(|v| v.into_owned()),
            Some(Value::List(vec![Value::U32(0), Value::U32(1)]))
        );

        let log = Log {
            timestamp: Some(timestamp(2_000_000_001)),
            level: LogLevel::Info as i32,
            message: "the bedroom".into(),
            name: "user".into(),
            line: 7,
            ..Default::default()
        };
        let pool = pool_for("foxglove.Log");
        let desc = pool.get_message_by_name("foxglove.Log").expect("listed");
        let d = DynamicMessage::decode(desc, log.encode_to_vec().as_slice()).expect("decodes");
        assert_eq!(
            d.get_field_by_name("line").map(|v| v.into_owned()),
            Some(Value::U32(7))
        );
        let Some(Value::Message(ts)) = d.get_field_by_name("timestamp").map(|v| v.into_owned())
        else {
            panic!("timestamp is a message")
        };
        assert_eq!(
            ts.get_field_by_name("nanos").map(|v| v.into_owned()),
            Some(Value::I32(1))
        );
        assert_eq!(
            ts.get_field_by_name("seconds").map(|v| v.into_owned()),
            Some(Value::I64(2))
        );

        let image = CompressedImage {
            frame_id: "region_2".into(),
            data: vec![1, 2, 3],
            format: "png".into(),
            ..Default::default()
        };
        let pool = pool_for("foxglove.CompressedImage");
        let desc = pool
            .get_message_by_name("foxglove.CompressedImage")
            .expect("listed");
        let d = DynamicMessage::decode(desc, image.encode_to_vec().as_slice()).expect("decodes");
        assert_eq!(
            d.get_field_by_name("frame_id").map(|v| v.into_owned()),
            Some(Value::String("region_2".into()))
        );
    }
}
