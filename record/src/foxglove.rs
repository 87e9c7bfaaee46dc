//! Foxglove's well-known message schemas in protobuf encoding: the message structs (field names
//! and numbers as Foxglove publishes them in `foxglove/*.proto`) and, for each schema, the
//! serialized `FileDescriptorSet` an MCAP schema record carries, built in code so that no
//! `protoc` is needed.
//!
//! Only the schemas an episode recording uses are here, with every message type they reference
//! (a descriptor set must be closed under references for a reader to decode it).

use prost_types::{
    DescriptorProto, EnumDescriptorProto, EnumValueDescriptorProto, FieldDescriptorProto,
    FileDescriptorProto, FileDescriptorSet, field_descriptor_proto,
};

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

/// The type of one field in a schema table.
#[derive(Clone, Copy)]
enum Ty {
    Double,
    Bool,
    Str,
    Bytes,
    Fixed32,
    Int32,
    Int64,
    /// A message type, fully qualified without the leading dot.
    Msg(&'static str),
    /// An enum type, fully qualified without the leading dot.
    Enum(&'static str),
}

/// One field: name, number, type, repeated.
type FieldSpec = (&'static str, i32, Ty, bool);

struct MessageSpec {
    name: &'static str,
    fields: &'static [FieldSpec],
    /// Nested enums: name and (value name, number) pairs.
    enums: &'static [(&'static str, &'static [(&'static str, i32)])],
}

struct FileSpec {
    /// The file name, as imported ("foxglove/Color.proto").
    name: &'static str,
    package: &'static str,
    deps: &'static [&'static str],
    message: MessageSpec,
}

const fn f(name: &'static str, number: i32, ty: Ty) -> FieldSpec {
    (name, number, ty, false)
}

const fn rep(name: &'static str, number: i32, ty: Ty) -> FieldSpec {
    (name, number, ty, true)
}

const fn file(
    name: &'static str,
    deps: &'static [&'static str],
    message: &'static str,
    fields: &'static [FieldSpec],
) -> FileSpec {
    FileSpec {
        name,
        package: "foxglove",
        deps,
        message: MessageSpec {
            name: message,
            fields,
            enums: &[],
        },
    }
}

const TS: &str = "google/protobuf/timestamp.proto";
const DUR: &str = "google/protobuf/duration.proto";
const COLOR: &str = "foxglove/Color.proto";
const POSE: &str = "foxglove/Pose.proto";
const VEC3: &str = "foxglove/Vector3.proto";
const QUAT: &str = "foxglove/Quaternion.proto";
const POINT3: &str = "foxglove/Point3.proto";

/// Every file the recording's schemas need, as Foxglove publishes them.
static FILES: &[FileSpec] = &[
    FileSpec {
        name: TS,
        package: "google.protobuf",
        deps: &[],
        message: MessageSpec {
            name: "Timestamp",
            fields: &[f("seconds", 1, Ty::Int64), f("nanos", 2, Ty::Int32)],
            enums: &[],
        },
    },
    FileSpec {
        name: DUR,
        package: "google.protobuf",
        deps: &[],
        message: MessageSpec {
            name: "Duration",
            fields: &[f("seconds", 1, Ty::Int64), f("nanos", 2, Ty::Int32)],
            enums: &[],
        },
    },
    file(
        VEC3,
        &[],
        "Vector3",
        &[
            f("x", 1, Ty::Double),
            f("y", 2, Ty::Double),
            f("z", 3, Ty::Double),
        ],
    ),
    file(
        QUAT,
        &[],
        "Quaternion",
        &[
            f("x", 1, Ty::Double),
            f("y", 2, Ty::Double),
            f("z", 3, Ty::Double),
            f("w", 4, Ty::Double),
        ],
    ),
    file(
        POINT3,
        &[],
        "Point3",
        &[
            f("x", 1, Ty::Double),
            f("y", 2, Ty::Double),
            f("z", 3, Ty::Double),
        ],
    ),
    file(
        COLOR,
        &[],
        "Color",
        &[
            f("r", 1, Ty::Double),
            f("g", 2, Ty::Double),
            f("b", 3, Ty::Double),
            f("a", 4, Ty::Double),
        ],
    ),
    file(
        POSE,
        &[QUAT, VEC3],
        "Pose",
        &[
            f("position", 1, Ty::Msg("foxglove.Vector3")),
            f("orientation", 2, Ty::Msg("foxglove.Quaternion")),
        ],
    ),
    file(
        "foxglove/KeyValuePair.proto",
        &[],
        "KeyValuePair",
        &[f("key", 1, Ty::Str), f("value", 2, Ty::Str)],
    ),
    file(
        "foxglove/FrameTransform.proto",
        &[QUAT, VEC3, TS],
        "FrameTransform",
        &[
            f("timestamp", 1, Ty::Msg("google.protobuf.Timestamp")),
            f("parent_frame_id", 2, Ty::Str),
            f("child_frame_id", 3, Ty::Str),
            f("translation", 4, Ty::Msg("foxglove.Vector3")),
            f("rotation", 5, Ty::Msg("foxglove.Quaternion")),
        ],
    ),
    file(
        "foxglove/PoseInFrame.proto",
        &[POSE, TS],
        "PoseInFrame",
        &[
            f("timestamp", 1, Ty::Msg("google.protobuf.Timestamp")),
            f("frame_id", 2, Ty::Str),
            f("pose", 3, Ty::Msg("foxglove.Pose")),
        ],
    ),
    file(
        "foxglove/CompressedImage.proto",
        &[TS],
        "CompressedImage",
        &[
            f("timestamp", 1, Ty::Msg("google.protobuf.Timestamp")),
            f("frame_id", 4, Ty::Str),
            f("data", 2, Ty::Bytes),
            f("format", 3, Ty::Str),
        ],
    ),
    FileSpec {
        name: "foxglove/Log.proto",
        package: "foxglove",
        deps: &[TS],
        message: MessageSpec {
            name: "Log",
            fields: &[
                f("timestamp", 1, Ty::Msg("google.protobuf.Timestamp")),
                f("level", 2, Ty::Enum("foxglove.Log.Level")),
                f("message", 3, Ty::Str),
                f("name", 4, Ty::Str),
                f("file", 5, Ty::Str),
                f("line", 6, Ty::Fixed32),
            ],
            enums: &[(
                "Level",
                &[
                    ("UNKNOWN", 0),
                    ("DEBUG", 1),
                    ("INFO", 2),
                    ("WARNING", 3),
                    ("ERROR", 4),
                    ("FATAL", 5),
                ],
            )],
        },
    },
    FileSpec {
        name: "foxglove/SceneEntityDeletion.proto",
        package: "foxglove",
        deps: &[TS],
        message: MessageSpec {
            name: "SceneEntityDeletion",
            fields: &[
                f("timestamp", 1, Ty::Msg("google.protobuf.Timestamp")),
                f("type", 2, Ty::Enum("foxglove.SceneEntityDeletion.Type")),
                f("id", 3, Ty::Str),
            ],
            enums: &[("Type", &[("MATCHING_ID", 0), ("ALL", 1)])],
        },
    },
    file(
        "foxglove/ArrowPrimitive.proto",
        &[COLOR, POSE],
        "ArrowPrimitive",
        &[
            f("pose", 1, Ty::Msg("foxglove.Pose")),
            f("shaft_length", 2, Ty::Double),
            f("shaft_diameter", 3, Ty::Double),
            f("head_length", 4, Ty::Double),
            f("head_diameter", 5, Ty::Double),
            f("color", 6, Ty::Msg("foxglove.Color")),
        ],
    ),
    file(
        "foxglove/CubePrimitive.proto",
        &[COLOR, POSE, VEC3],
        "CubePrimitive",
        &[
            f("pose", 1, Ty::Msg("foxglove.Pose")),
            f("size", 2, Ty::Msg("foxglove.Vector3")),
            f("color", 3, Ty::Msg("foxglove.Color")),
        ],
    ),
    file(
        "foxglove/SpherePrimitive.proto",
        &[COLOR, POSE, VEC3],
        "SpherePrimitive",
        &[
            f("pose", 1, Ty::Msg("foxglove.Pose")),
            f("size", 2, Ty::Msg("foxglove.Vector3")),
            f("color", 3, Ty::Msg("foxglove.Color")),
        ],
    ),
    file(
        "foxglove/CylinderPrimitive.proto",
        &[COLOR, POSE, VEC3],
        "CylinderPrimitive",
        &[
            f("pose", 1, Ty::Msg("foxglove.Pose")),
            f("size", 2, Ty::Msg("foxglove.Vector3")),
            f("bottom_scale", 3, Ty::Double),
            f("top_scale", 4, Ty::Double),
            f("color", 5, Ty::Msg("foxglove.Color")),
        ],
    ),
    FileSpec {
        name: "foxglove/LinePrimitive.proto",
        package: "foxglove",
        deps: &[COLOR, POINT3, POSE],
        message: MessageSpec {
            name: "LinePrimitive",
            fields: &[
                f("type", 1, Ty::Enum("foxglove.LinePrimitive.Type")),
                f("pose", 2, Ty::Msg("foxglove.Pose")),
                f("thickness", 3, Ty::Double),
                f("scale_invariant", 4, Ty::Bool),
                rep("points", 5, Ty::Msg("foxglove.Point3")),
                f("color", 6, Ty::Msg("foxglove.Color")),
                rep("colors", 7, Ty::Msg("foxglove.Color")),
                rep("indices", 8, Ty::Fixed32),
            ],
            enums: &[(
                "Type",
                &[("LINE_STRIP", 0), ("LINE_LOOP", 1), ("LINE_LIST", 2)],
            )],
        },
    },
    file(
        "foxglove/TriangleListPrimitive.proto",
        &[COLOR, POINT3, POSE],
        "TriangleListPrimitive",
        &[
            f("pose", 1, Ty::Msg("foxglove.Pose")),
            rep("points", 2, Ty::Msg("foxglove.Point3")),
            f("color", 3, Ty::Msg("foxglove.Color")),
            rep("colors", 4, Ty::Msg("foxglove.Color")),
            rep("indices", 5, Ty::Fixed32),
        ],
    ),
    file(
        "foxglove/TextPrimitive.proto",
        &[COLOR, POSE],
        "TextPrimitive",
        &[
            f("pose", 1, Ty::Msg("foxglove.Pose")),
            f("billboard", 2, Ty::Bool),
            f("font_size", 3, Ty::Double),
            f("scale_invariant", 4, Ty::Bool),
            f("color", 5, Ty::Msg("foxglove.Color")),
            f("text", 6, Ty::Str),
        ],
    ),
    file(
        "foxglove/ModelPrimitive.proto",
        &[COLOR, POSE, VEC3],
        "ModelPrimitive",
        &[
            f("pose", 1, Ty::Msg("foxglove.Pose")),
            f("scale", 2, Ty::Msg("foxglove.Vector3")),
            f("color", 3, Ty::Msg("foxglove.Color")),
            f("override_color", 4, Ty::Bool),
            f("url", 5, Ty::Str),
            f("media_type", 6, Ty::Str),
            f("data", 7, Ty::Bytes),
        ],
    ),
    file(
        "foxglove/SceneEntity.proto",
        &[
            "foxglove/ArrowPrimitive.proto",
            "foxglove/CubePrimitive.proto",
            "foxglove/CylinderPrimitive.proto",
            "foxglove/KeyValuePair.proto",
            "foxglove/LinePrimitive.proto",
            "foxglove/ModelPrimitive.proto",
            "foxglove/SpherePrimitive.proto",
            "foxglove/TextPrimitive.proto",
            "foxglove/TriangleListPrimitive.proto",
            DUR,
            TS,
        ],
        "SceneEntity",
        &[
            f("timestamp", 1, Ty::Msg("google.protobuf.Timestamp")),
            f("frame_id", 2, Ty::Str),
            f("id", 3, Ty::Str),
            f("lifetime", 4, Ty::Msg("google.protobuf.Duration")),
            f("frame_locked", 5, Ty::Bool),
            rep("metadata", 6, Ty::Msg("foxglove.KeyValuePair")),
            rep("arrows", 7, Ty::Msg("foxglove.ArrowPrimitive")),
            rep("cubes", 8, Ty::Msg("foxglove.CubePrimitive")),
            rep("spheres", 9, Ty::Msg("foxglove.SpherePrimitive")),
            rep("cylinders", 10, Ty::Msg("foxglove.CylinderPrimitive")),
            rep("lines", 11, Ty::Msg("foxglove.LinePrimitive")),
            rep("triangles", 12, Ty::Msg("foxglove.TriangleListPrimitive")),
            rep("texts", 13, Ty::Msg("foxglove.TextPrimitive")),
            rep("models", 14, Ty::Msg("foxglove.ModelPrimitive")),
        ],
    ),
    file(
        "foxglove/SceneUpdate.proto",
        &[
            "foxglove/SceneEntity.proto",
            "foxglove/SceneEntityDeletion.proto",
        ],
        "SceneUpdate",
        &[
            rep("deletions", 1, Ty::Msg("foxglove.SceneEntityDeletion")),
            rep("entities", 2, Ty::Msg("foxglove.SceneEntity")),
        ],
    ),
];

/// The schemas an episode recording writes, by their MCAP schema name.
pub const SCHEMA_NAMES: &[&str] = &[
    "foxglove.FrameTransform",
    "foxglove.PoseInFrame",
    "foxglove.CompressedImage",
    "foxglove.Log",
    "foxglove.SceneUpdate",
];

fn field_proto(spec: &FieldSpec) -> FieldDescriptorProto {
    use field_descriptor_proto::{Label, Type};
    let (name, number, ty, repeated) = *spec;
    let (ty, type_name) = match ty {
        Ty::Double => (Type::Double, None),
        Ty::Bool => (Type::Bool, None),
        Ty::Str => (Type::String, None),
        Ty::Bytes => (Type::Bytes, None),
        Ty::Fixed32 => (Type::Fixed32, None),
        Ty::Int32 => (Type::Int32, None),
        Ty::Int64 => (Type::Int64, None),
        Ty::Msg(n) => (Type::Message, Some(format!(".{n}"))),
        Ty::Enum(n) => (Type::Enum, Some(format!(".{n}"))),
    };
    FieldDescriptorProto {
        name: Some(name.to_owned()),
        number: Some(number),
        label: Some(if repeated {
            Label::Repeated
        } else {
            Label::Optional
        } as i32),
        r#type: Some(ty as i32),
        type_name,
        json_name: Some(json_name(name)),
        ..Default::default()
    }
}

/// The lowerCamelCase name protoc records for a field.
fn json_name(name: &str) -> String {
    let mut out = String::with_capacity(name.len());
    let mut upper = false;
    for c in name.chars() {
        if c == '_' {
            upper = true;
        } else if upper {
            out.extend(c.to_uppercase());
            upper = false;
        } else {
            out.push(c);
        }
    }
    out
}

fn file_proto(spec: &FileSpec) -> FileDescriptorProto {
    let enums = spec
        .message
        .enums
        .iter()
        .map(|(name, values)| EnumDescriptorProto {
            name: Some((*name).to_owned()),
            value: values
                .iter()
                .map(|(v, n)| EnumValueDescriptorProto {
                    name: Some((*v).to_owned()),
                    number: Some(*n),
                    options: None,
                })
                .collect(),
            ..Default::default()
        })
        .collect();
    FileDescriptorProto {
        name: Some(spec.name.to_owned()),
        package: Some(spec.package.to_owned()),
        dependency: spec.deps.iter().map(|d| (*d).to_owned()).collect(),
        message_type: vec![DescriptorProto {
            name: Some(spec.message.name.to_owned()),
            field: spec.message.fields.iter().map(field_proto).collect(),
            enum_type: enums,
            ..Default::default()
        }],
        syntax: Some("proto3".to_owned()),
        ..Default::default()
    }
}

fn find_file(name: &str) -> Option<&'static FileSpec> {
    FILES.iter().find(|f| f.name == name)
}

/// The descriptor set for the schema `full_name` ("foxglove.SceneUpdate"): its file and every
/// file it imports, directly or not, dependencies first. `None` for a schema not listed in
/// [`SCHEMA_NAMES`] or one of the types they use.
pub fn descriptor_set(full_name: &str) -> Option<FileDescriptorSet> {
    let (package, message) = full_name.rsplit_once('.')?;
    let root = FILES
        .iter()
        .find(|f| f.package == package && f.message.name == message)?;
    let mut ordered: Vec<&'static FileSpec> = Vec::new();
    fn visit(spec: &'static FileSpec, ordered: &mut Vec<&'static FileSpec>) {
        if ordered.iter().any(|s| s.name == spec.name) {
            return;
        }
        for dep in spec.deps {
            if let Some(d) = find_file(dep) {
                visit(d, ordered);
            }
        }
        ordered.push(spec);
    }
    visit(root, &mut ordered);
    Some(FileDescriptorSet {
        file: ordered.into_iter().map(file_proto).collect(),
    })
}

/// [`descriptor_set`], serialized as an MCAP `protobuf` schema record's data.
pub fn schema_data(full_name: &str) -> Option<Vec<u8>> {
    descriptor_set(full_name).map(|set| prost::Message::encode_to_vec(&set))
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
    fn every_file_lists_the_files_its_fields_need() {
        for spec in FILES {
            for (field, _, ty, _) in spec.message.fields {
                let (Ty::Msg(n) | Ty::Enum(n)) = ty else {
                    continue;
                };
                let owner = FILES
                    .iter()
                    .find(|f| {
                        n.starts_with(f.package)
                            && n[f.package.len() + 1..].split('.').next() == Some(f.message.name)
                    })
                    .unwrap_or_else(|| panic!("{n} has no file"));
                assert!(
                    owner.name == spec.name || spec.deps.contains(&owner.name),
                    "{}: field {field} needs {}",
                    spec.name,
                    owner.name
                );
            }
        }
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

    #[test]
    fn json_names_are_lower_camel_case() {
        assert_eq!(json_name("parent_frame_id"), "parentFrameId");
        assert_eq!(json_name("x"), "x");
    }
}
