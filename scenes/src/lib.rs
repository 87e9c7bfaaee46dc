//! Matterport3D scenes: the `.house` format and region PLY meshes, read and written; the domain
//! model of houses, levels, floors, regions, portals and objects; the region-label and mpcat40
//! taxonomies; and a synthetic house generator that writes the same format.
//!
//! This crate knows nothing of physics, rendering, language or conformal prediction.

pub mod dataset;
pub mod error;
pub mod fixture;
mod floor;
mod fsutil;
pub mod house;
pub mod mesh;
pub mod model;
pub mod planar;
pub mod ply;
mod record_kind;
pub mod synth;
pub mod taxonomy;
pub mod warning;

pub use dataset::{Dataset, FloorId, ScanInfo};
pub use error::Error;
pub use house::HouseFile;

pub use mesh::{MeshFace, MeshVertex, RegionMesh};
pub use model::{
    Aabb, Category, DoorGraph, Floor, House, Level, Object, OrientedBox, Portal, Region,
};
pub use planar::{point_in_polygon, squared_distance_transform};
pub use taxonomy::{Mpcat40, RegionLabel};
pub use warning::{Loaded, Warning, WarningKind};
