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
    /// Matterport3D's material id.
    pub material_id: i32,
    /// The segment (E record) the face belongs to, or -1.
    pub segment_id: i32,
    /// The face's category: an index of the house's C records (`category_index`), or -1. The
    /// synthetic generator writes one C record per mpcat40 category with `category_index` equal
    /// to the mpcat40 index, so for synthetic houses this is also the mpcat40 index.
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
