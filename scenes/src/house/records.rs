//! The records of a `.house` file, one struct per record type, every field kept.
//!
//! Field names follow Matterport3D's `data_organization.md`. Text fields hold the file's token
//! as written (`-` for null, `#` for a space); references to other records are `i64` because
//! the format writes `-1` for "none"; a record's own index is a `usize` that equals its position
//! among the records of its kind. The reserved fields (documented as `0`) are kept as their text,
//! and so are any fields after the last documented one (`trailing`), so that writing a parsed
//! file reproduces every field.

use crate::model::Aabb;
pub use crate::record_kind::RecordKind;

/// The documented reserved zeros, as written for records built from the domain model.
pub(crate) fn zeros(n: usize) -> Vec<String> {
    vec!["0".to_owned(); n]
}

/// The `H` record: the house's name, label, record counts and bounding box.
#[derive(Debug, Clone, PartialEq)]
pub struct HeaderRecord {
    /// The house name (`-` for null).
    pub name: String,
    /// The house label (`-` for null).
    pub label: String,
    /// `#images`.
    pub num_images: usize,
    /// `#panoramas`.
    pub num_panoramas: usize,
    /// `#vertices`.
    pub num_vertices: usize,
    /// `#surfaces`.
    pub num_surfaces: usize,
    /// `#segments`.
    pub num_segments: usize,
    /// `#objects`.
    pub num_objects: usize,
    /// `#categories`.
    pub num_categories: usize,
    /// `#regions`.
    pub num_regions: usize,
    /// `#portals`.
    pub num_portals: usize,
    /// `#levels`.
    pub num_levels: usize,
    /// The five reserved fields between `#levels` and the box.
    pub reserved: [String; 5],
    /// The house's box, metres.
    pub bbox: Aabb,
    /// The fields after the box (documented as five zeros).
    pub trailing: Vec<String>,
}

impl HeaderRecord {
    /// The count the header announces for records of `kind` (1 for the header itself).
    pub fn count(&self, kind: RecordKind) -> usize {
        match kind {
            RecordKind::Header => 1,
            RecordKind::Level => self.num_levels,
            RecordKind::Region => self.num_regions,
            RecordKind::Portal => self.num_portals,
            RecordKind::Surface => self.num_surfaces,
            RecordKind::Vertex => self.num_vertices,
            RecordKind::Panorama => self.num_panoramas,
            RecordKind::Image => self.num_images,
            RecordKind::Category => self.num_categories,
            RecordKind::Object => self.num_objects,
            RecordKind::Segment => self.num_segments,
        }
    }
}

/// An `L` record: a level (storey).
#[derive(Debug, Clone, PartialEq)]
pub struct LevelRecord {
    /// `level_index`, equal to the record's position among the L records.
    pub level_index: usize,
    /// `#regions`: the number of regions on the level, as the file says.
    pub num_regions: usize,
    /// `label` (`-` for null).
    pub label: String,
    /// `px py pz`, metres.
    pub position: [f64; 3],
    /// The level's box, metres.
    pub bbox: Aabb,
    /// The fields after the box (documented as five zeros).
    pub trailing: Vec<String>,
}

/// An `R` record: a region (room).
#[derive(Debug, Clone, PartialEq)]
pub struct RegionRecord {
    /// `region_index`, equal to the record's position among the R records.
    pub region_index: usize,
    /// `level_index`: the level the region lies on.
    pub level_index: i64,
    /// The two reserved fields after `level_index`.
    pub reserved: [String; 2],
    /// `label`: the region label code (`a` bathroom, `b` bedroom, ..., `-` none).
    pub label: String,
    /// `px py pz`, metres.
    pub position: [f64; 3],
    /// The region's box, metres.
    pub bbox: Aabb,
    /// `height`, metres.
    pub height: f64,
    /// The fields after `height` (documented as four zeros).
    pub trailing: Vec<String>,
}

/// A `P` record of the first group: a portal (door or opening) between two regions.
#[derive(Debug, Clone, PartialEq)]
pub struct PortalRecord {
    /// `portal_index`, equal to the record's position among the portal records.
    pub portal_index: usize,
    /// `region0_index`.
    pub region0_index: i64,
    /// `region1_index`.
    pub region1_index: i64,
    /// `label` (`door`, `-`, ...).
    pub label: String,
    /// The opening's box, metres.
    pub bbox: Aabb,
    /// The fields after the box (documented as four zeros).
    pub trailing: Vec<String>,
}

/// An `S` record: a surface of a region (its floor, for one labelled `floor`).
#[derive(Debug, Clone, PartialEq)]
pub struct SurfaceRecord {
    /// `surface_index`, equal to the record's position among the S records.
    pub surface_index: usize,
    /// `region_index`, or -1.
    pub region_index: i64,
    /// The reserved field after `region_index`.
    pub reserved: String,
    /// `label` (`floor` for a floor surface).
    pub label: String,
    /// `px py pz`, metres.
    pub position: [f64; 3],
    /// `nx ny nz`.
    pub normal: [f64; 3],
    /// The surface's box, metres.
    pub bbox: Aabb,
    /// The fields after the box (documented as five zeros).
    pub trailing: Vec<String>,
}

/// A `V` record: a vertex of a surface's polygon.
#[derive(Debug, Clone, PartialEq)]
pub struct VertexRecord {
    /// `vertex_index`, equal to the record's position among the V records.
    pub vertex_index: usize,
    /// `surface_index`, or -1.
    pub surface_index: i64,
    /// `label`.
    pub label: String,
    /// `px py pz`, metres.
    pub position: [f64; 3],
    /// `nx ny nz`.
    pub normal: [f64; 3],
    /// The fields after the normal (documented as three zeros).
    pub trailing: Vec<String>,
}

/// A `P` record of the second group: a panorama (a camera position).
#[derive(Debug, Clone, PartialEq)]
pub struct PanoramaRecord {
    /// `name`.
    pub name: String,
    /// `panorama_index`, equal to the record's position among the panorama records.
    pub panorama_index: usize,
    /// `region_index`, or -1.
    pub region_index: i64,
    /// The reserved field after `region_index`.
    pub reserved: String,
    /// `px py pz`, metres.
    pub position: [f64; 3],
    /// The fields after the position (documented as five zeros).
    pub trailing: Vec<String>,
}

/// An `I` record: one image of a panorama with its camera.
#[derive(Debug, Clone, PartialEq)]
pub struct ImageRecord {
    /// `image_index`, equal to the record's position among the I records.
    pub image_index: usize,
    /// `panorama_index`, or -1.
    pub panorama_index: i64,
    /// `name` (the image file name).
    pub name: String,
    /// `camera_index`.
    pub camera_index: i64,
    /// `yaw_index`.
    pub yaw_index: i64,
    /// The 4x4 extrinsic matrix `e00 ... e33`, row-major.
    pub extrinsics: [f64; 16],
    /// The 3x3 intrinsic matrix `i00 ... i22`, row-major.
    pub intrinsics: [f64; 9],
    /// `width`, pixels.
    pub width: usize,
    /// `height`, pixels.
    pub height: usize,
    /// `px py pz`, metres.
    pub position: [f64; 3],
    /// The fields after the position (documented as five zeros).
    pub trailing: Vec<String>,
}

/// A `C` record: an object category and its mpcat40 mapping.
#[derive(Debug, Clone, PartialEq)]
pub struct CategoryRecord {
    /// `category_index`, equal to the record's position among the C records.
    pub category_index: usize,
    /// `category_mapping_index`: the raw category's index in `category_mapping.tsv`.
    pub category_mapping_index: i64,
    /// `category_mapping_name`, with `#` for a space.
    pub category_mapping_name: String,
    /// `mpcat40_index`.
    pub mpcat40_index: i64,
    /// `mpcat40_name`.
    pub mpcat40_name: String,
    /// The fields after `mpcat40_name` (documented as five zeros).
    pub trailing: Vec<String>,
}

/// An `O` record: an object with its oriented box.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectRecord {
    /// `object_index`, equal to the record's position among the O records.
    pub object_index: usize,
    /// `region_index`.
    pub region_index: i64,
    /// `category_index`, or -1.
    pub category_index: i64,
    /// `px py pz`: the box centre, metres.
    pub position: [f64; 3],
    /// `a0x a0y a0z`: the box's first axis.
    pub axis0: [f64; 3],
    /// `a1x a1y a1z`: the box's second axis.
    pub axis1: [f64; 3],
    /// `r0 r1 r2`: the box's half-sizes, metres.
    pub radii: [f64; 3],
    /// The fields after the radii (documented as eight zeros).
    pub trailing: Vec<String>,
}

/// An `E` record: a segment of the house mesh.
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentRecord {
    /// `segment_index`, equal to the record's position among the E records.
    pub segment_index: usize,
    /// `object_index`, or -1.
    pub object_index: i64,
    /// `id`: the segment id the mesh faces carry (`segment_id`).
    pub id: i64,
    /// `area`, square metres.
    pub area: f64,
    /// `px py pz`, metres.
    pub position: [f64; 3],
    /// The segment's box, metres.
    pub bbox: Aabb,
    /// The fields after the box (documented as five zeros).
    pub trailing: Vec<String>,
}
