//! The Matterport3D `.house` format (niessner/Matterport, `data_organization.md`): read,
//! checked, written, and converted to and from the domain model.
//!
//! A file is the line `ASCII 1.1`, then one record a line: H, then L x #levels, R x #regions,
//! P x #portals, S x #surfaces, V x #vertices, P x #panoramas, I x #images, C x #categories,
//! O x #objects, E x #segments. Portals and panoramas both start with `P`; their position in
//! the file tells them apart, so the H record's counts decide how each line is read.
//!
//! [`HouseFile`] holds every record, typed and in file order, with every field kept:
//! `HouseFile::parse(&file.write())` gives back `file`. [`HouseFile::to_house`] builds the
//! domain model ([`House`]) and [`HouseFile::from_house`] goes back, synthesising one floor
//! surface per region from its footprint.
//!
//! Parsing is tolerant where real files need it (blank lines, `\r\n`, fields after the
//! documented ones) and strict everywhere else: each record must have its documented fields,
//! the H record's counts must match the records, and every reference must point at a record
//! that exists. Any problem is an [`Error`] naming the file, the line, the record kind and the
//! field; bad input never panics.

mod convert;
mod read;
pub mod records;
mod validate;
mod write;

use std::path::Path;

pub use records::{
    CategoryRecord, HeaderRecord, ImageRecord, LevelRecord, ObjectRecord, PanoramaRecord,
    PortalRecord, RecordKind, RegionRecord, SegmentRecord, SurfaceRecord, VertexRecord,
};

use crate::error::Error;
use crate::model::House;

/// A whole `.house` file: its records, typed, in file order.
///
/// The header's counts are part of the file; [`HouseFile::sync_counts`] sets them from the
/// record lists after editing.
#[derive(Debug, Clone, PartialEq)]
pub struct HouseFile {
    /// The `H` record.
    pub header: HeaderRecord,
    /// The `L` records.
    pub levels: Vec<LevelRecord>,
    /// The `R` records.
    pub regions: Vec<RegionRecord>,
    /// The `P` records of the portal group.
    pub portals: Vec<PortalRecord>,
    /// The `S` records.
    pub surfaces: Vec<SurfaceRecord>,
    /// The `V` records.
    pub vertices: Vec<VertexRecord>,
    /// The `P` records of the panorama group.
    pub panoramas: Vec<PanoramaRecord>,
    /// The `I` records.
    pub images: Vec<ImageRecord>,
    /// The `C` records.
    pub categories: Vec<CategoryRecord>,
    /// The `O` records.
    pub objects: Vec<ObjectRecord>,
    /// The `E` records.
    pub segments: Vec<SegmentRecord>,
}

impl HouseFile {
    /// Parses the text of a `.house` file and checks it (counts, indices, references, region
    /// label codes, mpcat40 indices). `source` names the file in errors.
    ///
    /// # Errors
    ///
    /// An error naming `source`, the 1-based line, the record kind and the field.
    pub fn parse(text: &str, source: &Path) -> Result<HouseFile, Error> {
        read::parse(text, source)
    }

    /// Reads and parses a `.house` file.
    ///
    /// # Errors
    ///
    /// [`Error::Io`] when the file cannot be read, [`Error::NotUtf8`] when it is not text, and
    /// the errors of [`HouseFile::parse`].
    pub fn read(path: impl AsRef<Path>) -> Result<HouseFile, Error> {
        let path = path.as_ref();
        let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
        let text = read::decode_utf8(bytes, path)?;
        read::parse(&text, path)
    }

    /// Reads a `.house` file and builds its domain model: [`HouseFile::read`] then
    /// [`HouseFile::to_house`], with the records checked once (parsing checks them already).
    ///
    /// # Errors
    ///
    /// The errors of [`HouseFile::read`].
    pub(crate) fn read_house(path: &Path) -> Result<House, Error> {
        convert::to_house_validated(&HouseFile::read(path)?)
    }

    /// The file's text: `ASCII 1.1` and one record a line, in file order.
    ///
    /// Numbers are written in the shortest form that reads back to the same value; text fields
    /// as they are held, except that an empty one is written `-` and whitespace inside one `#`,
    /// so that each stays one field.
    pub fn write(&self) -> String {
        write::write(self)
    }

    /// Writes the file to `path` atomically: into a temporary file beside it, then renamed.
    ///
    /// # Errors
    ///
    /// [`Error::Io`] when the folder cannot be written.
    pub fn write_to(&self, path: impl AsRef<Path>) -> Result<(), Error> {
        crate::fsutil::write_atomic(path.as_ref(), self.write().as_bytes())
    }

    /// Sets the header's counts from the lengths of the record lists.
    pub fn sync_counts(&mut self) {
        let h = &mut self.header;
        h.num_levels = self.levels.len();
        h.num_regions = self.regions.len();
        h.num_portals = self.portals.len();
        h.num_surfaces = self.surfaces.len();
        h.num_vertices = self.vertices.len();
        h.num_panoramas = self.panoramas.len();
        h.num_images = self.images.len();
        h.num_categories = self.categories.len();
        h.num_objects = self.objects.len();
        h.num_segments = self.segments.len();
    }

    /// The number of records of `kind` the file holds.
    pub fn len_of(&self, kind: RecordKind) -> usize {
        match kind {
            RecordKind::Header => 1,
            RecordKind::Level => self.levels.len(),
            RecordKind::Region => self.regions.len(),
            RecordKind::Portal => self.portals.len(),
            RecordKind::Surface => self.surfaces.len(),
            RecordKind::Vertex => self.vertices.len(),
            RecordKind::Panorama => self.panoramas.len(),
            RecordKind::Image => self.images.len(),
            RecordKind::Category => self.categories.len(),
            RecordKind::Object => self.objects.len(),
            RecordKind::Segment => self.segments.len(),
        }
    }

    /// Builds the domain model: levels, regions with their floor footprints, portals,
    /// categories and objects. `region_dir` is left `None` (the dataset sets it).
    ///
    /// A region's footprint is the (x, y) polygon of the V vertices of its floor surfaces (S
    /// records labelled `floor`, in any case) in file order, made counter-clockwise; its
    /// `floor_z` is the lowest z of those vertices, else the lowest box z of its floor
    /// surfaces, else its own box's zlo.
    ///
    /// # Errors
    ///
    /// The checks of [`HouseFile::parse`], for records built in memory; lines are then those
    /// the record would have in [`HouseFile::write`]'s text and the file is named
    /// `<house records>`. A parsed file always converts.
    pub fn to_house(&self) -> Result<House, Error> {
        convert::to_house(self)
    }

    /// The records of a house: one floor S surface per region with its footprint as V
    /// vertices, one C record per category, one O record and one E segment per object
    /// (`segment_index`, `object_index` and `id` all the object's index). No panoramas or
    /// images. `HouseFile::from_house(h).to_house()` gives back `h` (with `region_dir` `None`)
    /// when `h`'s indices are positional, its footprints counter-clockwise and its objects'
    /// categories those of `h.categories`.
    pub fn from_house(house: &House) -> HouseFile {
        convert::from_house(house)
    }
}
