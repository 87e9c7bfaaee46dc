//! Warnings: what a file holds that the reader accepts but does not carry into the domain model
//! as written, or fills in. Released Matterport3D files hold several such things (see
//! `docs/matterport3d.md`); each is reported with the file and line, and never printed by this
//! crate: a caller gets them beside the value it loaded ([`Loaded`]) and decides what to show.
//!
//! Like the errors, this module names nothing of the crate but the record kinds, so that every
//! module that reports warnings can use it.

use std::fmt;
use std::path::PathBuf;

use crate::record_kind::RecordKind;

/// A value read from files, with the warnings its reading gave, in file and line order.
#[derive(Debug, Clone, PartialEq)]
pub struct Loaded<T> {
    /// What was read.
    pub value: T,
    /// What the files held that the reader accepted but left out or filled in.
    pub warnings: Vec<Warning>,
}

impl<T> Loaded<T> {
    /// `value` with the warnings of reading it.
    pub fn new(value: T, warnings: Vec<Warning>) -> Self {
        Loaded { value, warnings }
    }

    /// The value with `f` applied and the same warnings.
    pub fn map<U>(self, f: impl FnOnce(T) -> U) -> Loaded<U> {
        Loaded {
            value: f(self.value),
            warnings: self.warnings,
        }
    }
}

/// One thing a file holds that the reader accepted but left out of the domain model or filled
/// in: the file, the 1-based line of the record concerned, and what.
#[derive(Debug, Clone, PartialEq)]
pub struct Warning {
    /// The file.
    pub file: PathBuf,
    /// The 1-based line of the record the warning is about.
    pub line: usize,
    /// What was accepted, left out or filled in.
    pub kind: WarningKind,
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}: {}", self.file.display(), self.line, self.kind)
    }
}

/// What a [`Warning`] is about.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum WarningKind {
    /// The version line names a version this reader does not know; the file was read in the
    /// layout of version 1.1, as the official reader reads every version but 1.0.
    OtherVersion {
        /// What the line holds after `ASCII`.
        found: String,
    },
    /// Lines after the last record the H record counts: they were not read, as the official
    /// reader does not read them.
    LinesAfterLastRecord {
        /// How many non-blank lines follow.
        lines: usize,
    },
    /// A record's own index is not its position among the records of its kind. The position is
    /// used, since every reference to the record (and the official reader) means the position.
    IndexNotPosition {
        /// The record kind.
        kind: RecordKind,
        /// The index field.
        field: &'static str,
        /// The record's position among its kind.
        position: usize,
        /// The index the record holds.
        found: usize,
    },
    /// A region on no level (`level_index` -1): it is on no floor, so it is left out of the
    /// house, with the objects in it and the portals to it.
    RegionOnNoLevel {
        /// The region's position.
        region: usize,
        /// How many objects in it were left out with it.
        objects: usize,
        /// How many portals to it were left out with it.
        portals: usize,
    },
    /// A portal with a side in no region (`region0_index` or `region1_index` -1): a door needs
    /// two rooms for the door graph, so it is left out.
    PortalOutsideRegions {
        /// The portal's position.
        portal: usize,
        /// `region0_index` and `region1_index` as the file holds them.
        regions: [i64; 2],
    },
    /// An object in no region (`region_index` -1): it is on no floor, so it is left out.
    ObjectInNoRegion {
        /// The object's position.
        object: usize,
    },
    /// A region label code that Matterport3D does not document: read as `-` (no label).
    UnknownRegionLabel {
        /// The region's position.
        region: usize,
        /// The code the file holds.
        code: String,
    },
    /// An `mpcat40_index` outside mpcat40's 0..=41: the category is read as the mpcat40
    /// category its `mpcat40_name` names, or as `unlabeled` when that is no mpcat40 name either.
    UnknownMpcat40 {
        /// The category's position.
        category: usize,
        /// The index the file holds.
        index: i64,
        /// The name the file holds.
        name: String,
        /// The mpcat40 category used.
        used: &'static str,
    },
    /// An `mpcat40_name` that is not the name of the record's `mpcat40_index`; the index is
    /// used.
    Mpcat40NameMismatch {
        /// The category's position.
        category: usize,
        /// The index the file holds.
        index: i64,
        /// The name the file holds.
        name: String,
        /// The name of the index.
        expected: &'static str,
    },
    /// A surface that is neither labelled a floor (`F` or `floor`) nor faces up: it is not a
    /// floor and the model holds no other surface, so it is left out.
    SurfaceNotFloor {
        /// The surface's position.
        surface: usize,
        /// The label the file holds.
        label: String,
        /// The z component of its normal.
        normal_z: f64,
    },
    /// A surface whose label is neither `F` nor `floor` but whose normal faces up: read as a
    /// floor, as the official reader takes a region's floor to be the surface facing up.
    FloorByNormal {
        /// The surface's position.
        surface: usize,
        /// The label the file holds.
        label: String,
    },
    /// A surface in no region (`region_index` -1): left out.
    SurfaceInNoRegion {
        /// The surface's position.
        surface: usize,
    },
    /// A vertex of no surface (`surface_index` -1): left out.
    VertexInNoSurface {
        /// The vertex's position.
        vertex: usize,
    },
    /// A floor surface with fewer than three vertices, which make no polygon: left out.
    FloorTooFewVertices {
        /// The surface's position.
        surface: usize,
        /// The region it belongs to.
        region: usize,
        /// How many vertices it has.
        vertices: usize,
    },
    /// A region with several floor polygons: the largest is its footprint (the model holds one
    /// polygon a region) and the others are left out.
    SeveralFloors {
        /// The region's position.
        region: usize,
        /// The surface kept and its area, square metres.
        kept: (usize, f64),
        /// The surfaces left out and their areas, square metres.
        left_out: Vec<(usize, f64)>,
    },
    /// A region with no floor polygon: it has no footprint, so its area is 0 and the world, the
    /// occupancy grid and the map leave it out.
    NoFloor {
        /// The region's position.
        region: usize,
    },
    /// A region whose `height` is not positive: filled in as the top of its box above its
    /// floor (or, when that is not positive either, the top of the house's box above it).
    HeightFilled {
        /// The region's position.
        region: usize,
        /// The height the file holds.
        found: f64,
        /// The height used, metres.
        used: f64,
    },
    /// A level with two regions or more and no portal between them: its door graph has no
    /// edge, and the walkable area of the world is its rooms' footprints alone, so a drive
    /// from room to room passes only where footprints touch.
    NoPortals {
        /// The level's position.
        level: usize,
        /// How many regions lie on it.
        regions: usize,
    },
    /// A level whose box is empty (a low corner above the high one, as the official writer
    /// writes the box of a level without regions).
    EmptyLevelBox {
        /// The level's position.
        level: usize,
        /// Whether it was filled in from the boxes of the level's regions (it has none when
        /// not).
        filled: bool,
    },
}

fn areas(list: &[(usize, f64)]) -> String {
    list.iter()
        .map(|(s, a)| format!("surface {s} ({a:.2} m^2)"))
        .collect::<Vec<_>>()
        .join(", ")
}

impl fmt::Display for WarningKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use WarningKind as W;
        match self {
            W::OtherVersion { found } => write!(
                f,
                "version `{found}` is neither 1.0 nor 1.1: read as 1.1, as the official reader does"
            ),
            W::LinesAfterLastRecord { lines } => write!(
                f,
                "{lines} line(s) after the last record the H record counts: not read, as the \
                 official reader does not read them"
            ),
            W::IndexNotPosition {
                kind,
                field,
                position,
                found,
            } => write!(
                f,
                "{kind} record: field `{field}` is {found}, not the record's position {position}: \
                 the position is used, as references to the record mean"
            ),
            W::RegionOnNoLevel {
                region,
                objects,
                portals,
            } => write!(
                f,
                "R (region) record: region {region} lies on no level (level_index -1): it is on \
                 no floor and left out, with {objects} object(s) in it and {portals} portal(s) \
                 to it"
            ),
            W::PortalOutsideRegions { portal, regions } => write!(
                f,
                "P (portal) record: portal {portal} joins regions {} and {}: a door needs a \
                 region on each side, so it is left out of the door graph",
                regions[0], regions[1]
            ),
            W::ObjectInNoRegion { object } => write!(
                f,
                "O (object) record: object {object} lies in no region (region_index -1): it is \
                 on no floor and left out"
            ),
            W::UnknownRegionLabel { region, code } => write!(
                f,
                "R (region) record: region {region}: unknown region label code `{code}`: read \
                 as `-` (no label)"
            ),
            W::UnknownMpcat40 {
                category,
                index,
                name,
                used,
            } => write!(
                f,
                "C (category) record: category {category}: mpcat40_index {index} is no mpcat40 \
                 index (0..=41): read as `{used}` (mpcat40_name `{name}`)"
            ),
            W::Mpcat40NameMismatch {
                category,
                index,
                name,
                expected,
            } => write!(
                f,
                "C (category) record: category {category}: mpcat40_name `{name}` is not the name \
                 of mpcat40 index {index} (`{expected}`): the index is used"
            ),
            W::SurfaceNotFloor {
                surface,
                label,
                normal_z,
            } => write!(
                f,
                "S (surface) record: surface {surface} is labelled `{label}` and does not face up \
                 (normal z {normal_z}): not a floor, left out"
            ),
            W::FloorByNormal { surface, label } => write!(
                f,
                "S (surface) record: surface {surface} is labelled `{label}`, not `F`, but faces \
                 up: read as a floor, as the official reader does"
            ),
            W::SurfaceInNoRegion { surface } => write!(
                f,
                "S (surface) record: surface {surface} belongs to no region (region_index -1): \
                 left out"
            ),
            W::VertexInNoSurface { vertex } => write!(
                f,
                "V (vertex) record: vertex {vertex} belongs to no surface (surface_index -1): \
                 left out"
            ),
            W::FloorTooFewVertices {
                surface,
                region,
                vertices,
            } => write!(
                f,
                "S (surface) record: floor surface {surface} of region {region} has {vertices} \
                 vertex(es), too few for a polygon: left out"
            ),
            W::SeveralFloors {
                region,
                kept,
                left_out,
            } => write!(
                f,
                "R (region) record: region {region} has {} floor polygons: the largest, {}, is \
                 its footprint; left out: {}",
                1 + left_out.len(),
                areas(std::slice::from_ref(kept)),
                areas(left_out)
            ),
            W::NoFloor { region } => write!(
                f,
                "R (region) record: region {region} has no floor polygon: its area is 0 and the \
                 world, the occupancy grid and the map leave it out"
            ),
            W::HeightFilled {
                region,
                found,
                used,
            } => write!(
                f,
                "R (region) record: region {region}: height {found} is not positive: {used:.3} m \
                 used (the top of its box above its floor)"
            ),
            W::NoPortals { level, regions } => write!(
                f,
                "L (level) record: level {level} has {regions} regions and no portal between \
                 them: its door graph has no edge, and a drive from room to room passes only \
                 where their footprints touch"
            ),
            W::EmptyLevelBox { level, filled } => {
                write!(
                    f,
                    "L (level) record: level {level}'s box is empty (its low corner lies above \
                     its high one)"
                )?;
                if *filled {
                    write!(f, ": filled in from its regions' boxes")
                } else {
                    write!(f, ": it has no region to fill it in from")
                }
            }
        }
    }
}
