//! The errors of the `sim` crate: each names what it was working on (the URDF file and its link
//! or joint, the region whose mesh was bad, the PNG being written) and what was expected.

use std::path::PathBuf;

/// Everything that can go wrong building a world, loading the wheelchair, rendering or writing.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// A file could not be read.
    #[error("cannot read {}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },

    /// A URDF file is not well-formed URDF XML.
    #[error("{}: not a valid URDF file", path.display())]
    UrdfParse {
        /// The file.
        path: PathBuf,
        /// The parser's error.
        #[source]
        source: rapier3d_urdf::urdf_rs::UrdfError,
    },

    /// A URDF file parses but does not describe a usable robot (a joint naming a missing link,
    /// a link without mass, two roots, an unsupported geometry, ...).
    #[error("{}: {reason}", path.display())]
    UrdfInvalid {
        /// The file.
        path: PathBuf,
        /// What is wrong, naming the link or joint.
        reason: String,
    },

    /// A region's mesh has no triangle that can be used (every face is degenerate, refers to a
    /// missing vertex or has a non-finite coordinate).
    #[error(
        "region {region}: the mesh has no usable triangle ({faces} faces, {vertices} vertices; {reason})"
    )]
    UnusableMesh {
        /// The region index.
        region: usize,
        /// How many faces the mesh has.
        faces: usize,
        /// How many vertices the mesh has.
        vertices: usize,
        /// Why the faces were dropped.
        reason: String,
    },

    /// rapier could not build the triangle mesh of a region's obstacles in the chair's band.
    #[error("region {region}: rapier could not build the band triangle mesh of {faces} faces")]
    TriMesh {
        /// The region index.
        region: usize,
        /// How many band triangles the mesh had.
        faces: usize,
        /// rapier's error.
        #[source]
        source: rapier3d::parry::shape::TriMeshBuilderError,
    },

    /// A mesh was given for a region that the floor does not have.
    #[error("a mesh was given for region {region}, which is not on floor {scan_id} level {level}")]
    UnknownRegion {
        /// The region index.
        region: usize,
        /// The floor's scan.
        scan_id: String,
        /// The floor's level.
        level: usize,
    },

    /// The floor has nothing to build a world, a view or a grid from.
    #[error("floor {scan_id} level {level}: {reason}")]
    EmptyFloor {
        /// The floor's scan.
        scan_id: String,
        /// The floor's level.
        level: usize,
        /// What is missing.
        reason: String,
    },

    /// The floor's meshes would cost too much to draw: seen from above they cover its map many
    /// more times over than a scanned floor does (a mesh of huge overlapping faces).
    #[error(
        "floor {scan_id} level {level}: its meshes cover the floor {coverage:.0} times over \
         seen from above (at most {limit} are drawn; a scanned floor's cover it a few times): \
         drawing its views would take too long"
    )]
    Overdrawn {
        /// The floor's scan.
        scan_id: String,
        /// The floor's level.
        level: usize,
        /// The faces' area seen from above over the map's area.
        coverage: f64,
        /// The most allowed.
        limit: f64,
    },

    /// A configuration value is out of its range.
    #[error("invalid configuration: {field} = {value} ({expected})")]
    BadConfig {
        /// The field, as `Struct::field`.
        field: &'static str,
        /// The value given.
        value: String,
        /// What is expected.
        expected: &'static str,
    },

    /// An operation needs the wheelchair but none was spawned.
    #[error("no wheelchair in the world: call `spawn_wheelchair` first")]
    NoWheelchair,

    /// A wheelchair was spawned twice in the same world.
    #[error("a wheelchair is already in the world")]
    WheelchairExists,

    /// A PNG could not be encoded.
    #[error("cannot encode a {width} x {height} PNG")]
    Png {
        /// The image width, pixels.
        width: u32,
        /// The image height, pixels.
        height: u32,
        /// The encoder's error.
        #[source]
        source: png::EncodingError,
    },

    /// An image's pixel buffer does not hold three bytes for each of its pixels.
    #[error("a {width} x {height} image holds {len} bytes of pixels, expected {expected}")]
    PixelBuffer {
        /// The image width, pixels.
        width: u32,
        /// The image height, pixels.
        height: u32,
        /// The bytes it holds.
        len: usize,
        /// The bytes it should hold, `width * height * 3`.
        expected: usize,
    },

    /// A file could not be written whole (see [`atomicio`]).
    #[error(transparent)]
    Write(#[from] atomicio::Error),
}

impl SimError {
    /// A `BadConfig` error.
    pub(crate) fn config(
        field: &'static str,
        value: impl ToString,
        expected: &'static str,
    ) -> Self {
        SimError::BadConfig {
            field,
            value: value.to_string(),
            expected,
        }
    }

    /// The `BadConfig` error of the first field (name, value) that is not a finite number >= 0.
    pub(crate) fn check_non_negative(fields: &[(&'static str, f64)]) -> Result<(), Self> {
        match fields.iter().find(|(_, v)| !(v.is_finite() && *v >= 0.0)) {
            Some(&(field, v)) => Err(Self::config(field, v, "a finite number >= 0")),
            None => Ok(()),
        }
    }
}
