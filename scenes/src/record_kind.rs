//! The kinds of record of a `.house` file and their documented fields: the vocabulary that the
//! records, the parser, the checks and the errors share. It depends on nothing else in the crate,
//! so that the errors can name a record kind without reaching up into the `.house` modules.

use std::fmt;

/// The kinds of record of a `.house` file, in file order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum RecordKind {
    /// `H`: the house header with the record counts.
    Header,
    /// `L`: a level.
    Level,
    /// `R`: a region.
    Region,
    /// `P` (first group): a portal between two regions.
    Portal,
    /// `S`: a surface.
    Surface,
    /// `V`: a vertex of a surface.
    Vertex,
    /// `P` (second group): a panorama.
    Panorama,
    /// `I`: an image of a panorama.
    Image,
    /// `C`: an object category.
    Category,
    /// `O`: an object.
    Object,
    /// `E`: a mesh segment.
    Segment,
}

impl RecordKind {
    /// The record kinds after the header, in the order the file holds them.
    pub const BODY: [RecordKind; 10] = [
        RecordKind::Level,
        RecordKind::Region,
        RecordKind::Portal,
        RecordKind::Surface,
        RecordKind::Vertex,
        RecordKind::Panorama,
        RecordKind::Image,
        RecordKind::Category,
        RecordKind::Object,
        RecordKind::Segment,
    ];

    /// The tag that starts the record's line.
    pub fn tag(self) -> &'static str {
        match self {
            RecordKind::Header => "H",
            RecordKind::Level => "L",
            RecordKind::Region => "R",
            RecordKind::Portal | RecordKind::Panorama => "P",
            RecordKind::Surface => "S",
            RecordKind::Vertex => "V",
            RecordKind::Image => "I",
            RecordKind::Category => "C",
            RecordKind::Object => "O",
            RecordKind::Segment => "E",
        }
    }

    /// A lowercase name ("region", "panorama").
    pub fn name(self) -> &'static str {
        match self {
            RecordKind::Header => "header",
            RecordKind::Level => "level",
            RecordKind::Region => "region",
            RecordKind::Portal => "portal",
            RecordKind::Surface => "surface",
            RecordKind::Vertex => "vertex",
            RecordKind::Panorama => "panorama",
            RecordKind::Image => "image",
            RecordKind::Category => "category",
            RecordKind::Object => "object",
            RecordKind::Segment => "segment",
        }
    }

    /// The H record's count field for this kind (`#regions`); `H` for the header itself.
    pub fn count_field(self) -> &'static str {
        match self {
            RecordKind::Header => "H",
            RecordKind::Level => "#levels",
            RecordKind::Region => "#regions",
            RecordKind::Portal => "#portals",
            RecordKind::Surface => "#surfaces",
            RecordKind::Vertex => "#vertices",
            RecordKind::Panorama => "#panoramas",
            RecordKind::Image => "#images",
            RecordKind::Category => "#categories",
            RecordKind::Object => "#objects",
            RecordKind::Segment => "#segments",
        }
    }

    /// The names of the fields a record of this kind must have after its tag, in order
    /// (reserved fields inside the record included, trailing reserved fields not).
    pub fn required_fields(self) -> &'static [&'static str] {
        match self {
            RecordKind::Header => &[
                "name",
                "label",
                "#images",
                "#panoramas",
                "#vertices",
                "#surfaces",
                "#segments",
                "#objects",
                "#categories",
                "#regions",
                "#portals",
                "#levels",
                "reserved",
                "reserved",
                "reserved",
                "reserved",
                "reserved",
                "xlo",
                "ylo",
                "zlo",
                "xhi",
                "yhi",
                "zhi",
            ],
            RecordKind::Level => &[
                "level_index",
                "#regions",
                "label",
                "px",
                "py",
                "pz",
                "xlo",
                "ylo",
                "zlo",
                "xhi",
                "yhi",
                "zhi",
            ],
            RecordKind::Region => &[
                "region_index",
                "level_index",
                "reserved",
                "reserved",
                "label",
                "px",
                "py",
                "pz",
                "xlo",
                "ylo",
                "zlo",
                "xhi",
                "yhi",
                "zhi",
                "height",
            ],
            RecordKind::Portal => &[
                "portal_index",
                "region0_index",
                "region1_index",
                "label",
                "xlo",
                "ylo",
                "zlo",
                "xhi",
                "yhi",
                "zhi",
            ],
            RecordKind::Surface => &[
                "surface_index",
                "region_index",
                "reserved",
                "label",
                "px",
                "py",
                "pz",
                "nx",
                "ny",
                "nz",
                "xlo",
                "ylo",
                "zlo",
                "xhi",
                "yhi",
                "zhi",
            ],
            RecordKind::Vertex => &[
                "vertex_index",
                "surface_index",
                "label",
                "px",
                "py",
                "pz",
                "nx",
                "ny",
                "nz",
            ],
            RecordKind::Panorama => &[
                "name",
                "panorama_index",
                "region_index",
                "reserved",
                "px",
                "py",
                "pz",
            ],
            RecordKind::Image => &[
                "image_index",
                "panorama_index",
                "name",
                "camera_index",
                "yaw_index",
                "e00",
                "e01",
                "e02",
                "e03",
                "e10",
                "e11",
                "e12",
                "e13",
                "e20",
                "e21",
                "e22",
                "e23",
                "e30",
                "e31",
                "e32",
                "e33",
                "i00",
                "i01",
                "i02",
                "i10",
                "i11",
                "i12",
                "i20",
                "i21",
                "i22",
                "width",
                "height",
                "px",
                "py",
                "pz",
            ],
            RecordKind::Category => &[
                "category_index",
                "category_mapping_index",
                "category_mapping_name",
                "mpcat40_index",
                "mpcat40_name",
            ],
            RecordKind::Object => &[
                "object_index",
                "region_index",
                "category_index",
                "px",
                "py",
                "pz",
                "a0x",
                "a0y",
                "a0z",
                "a1x",
                "a1y",
                "a1z",
                "r0",
                "r1",
                "r2",
            ],
            RecordKind::Segment => &[
                "segment_index",
                "object_index",
                "id",
                "area",
                "px",
                "py",
                "pz",
                "xlo",
                "ylo",
                "zlo",
                "xhi",
                "yhi",
                "zhi",
            ],
        }
    }

    /// How many reserved `0` fields the documentation puts after the last named field; the
    /// number written for a record built from the domain model.
    pub fn trailing_reserved(self) -> usize {
        match self {
            RecordKind::Header
            | RecordKind::Level
            | RecordKind::Surface
            | RecordKind::Panorama
            | RecordKind::Image
            | RecordKind::Category
            | RecordKind::Segment => 5,
            RecordKind::Region | RecordKind::Portal => 4,
            RecordKind::Vertex => 3,
            RecordKind::Object => 8,
        }
    }
}

impl fmt::Display for RecordKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} ({})", self.tag(), self.name())
    }
}
