//! The domain model built from a `.house` file: houses, levels, floors, regions (rooms),
//! portals (doors) and objects, in metres with z up.
//!
//! Indices are the ones of the `.house` file: a record's position among the records of its kind,
//! which is what its own index field (`region_index`, `portal_index`, ...) holds and what every
//! reference to it means, so that a region keeps its number from the file (and its mesh
//! `region<k>.ply`) to the experiment's output. A record left out on reading (a region on no
//! level) leaves a gap in the numbers.

use std::collections::BTreeMap;
use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use crate::taxonomy::{Mpcat40, RegionLabel};

/// An axis-aligned box, metres.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Aabb {
    /// The low corner (xlo, ylo, zlo).
    pub min: [f64; 3],
    /// The high corner (xhi, yhi, zhi).
    pub max: [f64; 3],
}

/// An oriented box, as an O record stores it: centre, two axes and three radii (half-sizes).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct OrientedBox {
    /// The centre, metres.
    pub center: [f64; 3],
    /// The first axis (unit), along which `radii[0]` extends.
    pub axis0: [f64; 3],
    /// The second axis (unit), along which `radii[1]` extends.
    pub axis1: [f64; 3],
    /// Half-sizes along axis0, axis1 and axis0 x axis1, metres.
    pub radii: [f64; 3],
}

/// A level (storey) of a house: an L record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Level {
    /// The L record's position (its `level_index`).
    pub index: usize,
    /// The L record's label (often `-`).
    pub label: String,
    /// The L record's position.
    pub position: [f64; 3],
    /// The L record's box.
    pub bbox: Aabb,
}

/// A region (room) of a house: an R record with its floor footprint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Region {
    /// The R record's position (its `region_index`).
    pub index: usize,
    /// The level it lies on (`level_index`).
    pub level: usize,
    /// The room type.
    pub label: RegionLabel,
    /// The R record's position.
    pub position: [f64; 3],
    /// The R record's box.
    pub bbox: Aabb,
    /// The R record's height, metres.
    pub height_m: f64,
    /// The floor footprint: the polygon (x, y) of the V vertices of its largest floor S
    /// surface, counter-clockwise. Empty when the region has no floor polygon.
    pub footprint: Vec<[f64; 2]>,
    /// The z of the region's floor, metres.
    pub floor_z: f64,
}

/// A portal (door or opening) between two regions: a P record of the portal kind.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Portal {
    /// The P record's position (its `portal_index`).
    pub index: usize,
    /// The two regions it joins (`region0_index`, `region1_index`).
    pub regions: [usize; 2],
    /// The P record's label (often `door`).
    pub label: String,
    /// The opening's box: its horizontal extent along the wall is the door's width. The file
    /// holds the two ends of the opening's span; the box spans them, whichever end is larger.
    pub bbox: Aabb,
}

/// An object category: a C record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Category {
    /// The C record's position (its `category_index`).
    pub index: usize,
    /// The raw category's mapping index (`category_mapping_index`).
    pub mapping_index: i64,
    /// The raw category name, with `#` turned back into spaces (empty for the file's null, `-`).
    pub name: String,
    /// The mpcat40 category it maps to.
    pub mpcat40: Mpcat40,
}

/// An object: an O record, resolved through its C record to mpcat40.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Object {
    /// The O record's position (its `object_index`).
    pub index: usize,
    /// The region it lies in.
    pub region: usize,
    /// Its category, or `None` when the O record's `category_index` is -1.
    pub category: Option<Category>,
    /// Its oriented box.
    pub obb: OrientedBox,
}

/// A house: every level, region, portal and object of one scan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct House {
    /// The scan id (the H record's name, or the folder name).
    pub scan_id: String,
    /// The levels, by index.
    pub levels: Vec<Level>,
    /// The regions, by index.
    pub regions: Vec<Region>,
    /// The portals, by index.
    pub portals: Vec<Portal>,
    /// The objects, by index.
    pub objects: Vec<Object>,
    /// The house's categories (C records), by index.
    pub categories: Vec<Category>,
    /// The folder holding `region<k>.ply`, when the house was loaded from a scan folder.
    pub region_dir: Option<PathBuf>,
}

/// One floor: one level of a house with its regions, the portals between them and their objects.
/// The paper's unit of evaluation ("189 single-floor scenes").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Floor {
    /// The scan id of the house.
    pub scan_id: String,
    /// The level.
    pub level: Level,
    /// The regions on this level, in index order.
    pub regions: Vec<Region>,
    /// The portals whose two regions both lie on this level.
    pub portals: Vec<Portal>,
    /// The objects in this level's regions.
    pub objects: Vec<Object>,
    /// The house's categories (C records), by index: what a region mesh's face category ids
    /// name.
    pub categories: Vec<Category>,
    /// The folder holding `region<k>.ply`, when known.
    pub region_dir: Option<PathBuf>,
}

/// The door graph of a floor: regions as nodes, portals as edges.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct DoorGraph {
    /// For each region index, the (neighbour region index, portal index) pairs, sorted.
    pub neighbours: BTreeMap<usize, Vec<(usize, usize)>>,
}
