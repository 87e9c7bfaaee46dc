//! Region meshes as Matterport3D stores them (`region_segmentations/region<k>.ply`).

use serde::{Deserialize, Serialize};

/// One vertex of a region mesh: `x y z nx ny nz tx ty red green blue` in the PLY file.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MeshVertex {
    /// Position in metres, z up.
    pub position: [f32; 3],
    /// Unit normal.
    pub normal: [f32; 3],
    /// Texture coordinates.
    pub texcoord: [f32; 2],
    /// Vertex colour, sRGB.
    pub color: [u8; 3],
}

/// One triangle of a region mesh: `vertex_indices material_id segment_id category_id`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct MeshFace {
    /// Indices into the mesh's vertices, counter-clockwise seen from the side the normal faces.
    pub vertices: [u32; 3],
    /// `face_material` in Matterport3D's documentation: the id of the segment (the E record's
    /// `id`) the face belongs to, or -1.
    pub material_id: i32,
    /// `face_segment`: the id of the object instance the face belongs to, or -1.
    pub segment_id: i32,
    /// The face's category, or -1. In a file (`face_category`), the raw category index of
    /// `category_mapping.tsv`, which the C records list as `category_mapping_index`; in a mesh
    /// from [`crate::Floor::region_mesh`], the mpcat40 index it maps to. The synthetic generator
    /// writes one C record per mpcat40 category with both indices equal to the mpcat40 index,
    /// so for synthetic houses the two are the same.
    pub category_id: i32,
}

/// A region's triangle mesh with per-vertex colours.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct RegionMesh {
    /// The vertices.
    pub vertices: Vec<MeshVertex>,
    /// The triangles. Faces whose PLY polygon had more than three vertices are fanned.
    pub faces: Vec<MeshFace>,
}
