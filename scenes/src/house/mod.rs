//! The Matterport3D `.house` format (niessner/Matterport, `data_organization.md`): read,
//! checked, written, and converted to and from the domain model.
//!
//! A file is the line `ASCII 1.1`, then one record a line: H, then L x #levels, R x #regions,
//! P x #portals, S x #surfaces, V x #vertices, P x #panoramas, I x #images, C x #categories,
//! O x #objects, E x #segments. Portals and panoramas both start with `P`; their position in
//! the file tells them apart, so the H record's counts decide how each line is read. Version
//! 1.0's header lacks the segment, object, category and portal counts (those records are
//! absent); both versions are read.
//!
//! [`HouseFile`] holds every record, typed and in file order, with every field kept:
//! `HouseFile::parse(&file.write())` gives back `file`. [`HouseFile::to_house`] builds the
//! domain model ([`House`]) and [`HouseFile::from_house`] goes back, synthesising one floor
//! surface per region from its footprint.
//!
//! The reader takes what the official reader (niessner/Matterport, `mpview/mp.cpp`) and the
//! loaders used on the released files (smartscenes/sstk, habitat-sim) take: blank lines,
//! `\r\n`, fields after the documented ones, `-1` for "none" in every reference, an own index
//! that is not the record's position, unknown versions, labels and mpcat40 indices, lines after
//! the counted records. What it accepts but leaves out of the model or fills in is reported as a
//! [`Warning`] ([`HouseFile::parse_with_warnings`], [`HouseFile::to_house_with_warnings`]). It
//! refuses what no reader can make sense of: a first line that is not `ASCII <version>`, a
//! record without its documented fields, a number that is not one (or not finite), H counts
//! that do not match the records, and a reference to a record that does not exist. Each is an
//! [`Error`] naming the file, the line, the record kind and the field; bad input never panics.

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
use crate::warning::{Loaded, Warning};

/// The version of the `.house` files Matterport3D releases, and the one this crate writes.
pub const VERSION_1_1: &str = "1.1";
/// The earlier version, whose header lacks the segment, object, category and portal counts.
pub const VERSION_1_0: &str = "1.0";

/// A whole `.house` file: its records, typed, in file order.
///
/// The header's counts are part of the file; [`HouseFile::sync_counts`] sets them from the
/// record lists after editing.
#[derive(Debug, Clone, PartialEq)]
pub struct HouseFile {
    /// The version on the first line (`ASCII 1.1`): [`VERSION_1_1`], [`VERSION_1_0`] (whose
    /// header is written without the counts it lacks), or another, read and written in 1.1's
    /// layout.
    pub version: String,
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
    /// Parses the text of a `.house` file and checks it (counts, references). `source` names
    /// the file in errors. The warnings of [`HouseFile::parse_with_warnings`] are dropped.
    ///
    /// # Errors
    ///
    /// An error naming `source`, the 1-based line, the record kind and the field.
    pub fn parse(text: &str, source: &Path) -> Result<HouseFile, Error> {
        Ok(read::parse(text, source)?.file)
    }

    /// [`HouseFile::parse`], with the warnings of what the text holds that the reader accepts
    /// but not as written (an unknown version, lines after the counted records, own indices that
    /// are not positions), in line order.
    ///
    /// # Errors
    ///
    /// The errors of [`HouseFile::parse`].
    pub fn parse_with_warnings(text: &str, source: &Path) -> Result<Loaded<HouseFile>, Error> {
        let parsed = read::parse(text, source)?;
        Ok(Loaded::new(parsed.file, parsed.warnings))
    }

    /// Reads and parses a `.house` file.
    ///
    /// # Errors
    ///
    /// [`Error::Io`] when the file cannot be read, [`Error::NotUtf8`] when it is not text, and
    /// the errors of [`HouseFile::parse`].
    pub fn read(path: impl AsRef<Path>) -> Result<HouseFile, Error> {
        let path = path.as_ref();
        Ok(read::parse(&read_text(path)?, path)?.file)
    }

    /// Reads a `.house` file and builds its domain model, with the warnings of both steps in
    /// line order, each naming the file's own lines. The records are checked once.
    ///
    /// # Errors
    ///
    /// The errors of [`HouseFile::read`].
    pub(crate) fn read_house(path: &Path) -> Result<Loaded<House>, Error> {
        let parsed = read::parse(&read_text(path)?, path)?;
        let house = convert::convert(
            &parsed.file,
            &validate::Locator::parsed(path, &parsed.lines),
        );
        let mut warnings: Vec<Warning> = parsed.warnings;
        warnings.extend(house.warnings);
        warnings.sort_by_key(|w| w.line);
        Ok(Loaded::new(house.value, warnings))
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
    /// categories and objects, each numbered by its position in the file. `region_dir` is left
    /// `None` (the dataset sets it). The warnings of [`HouseFile::to_house_with_warnings`] are
    /// dropped.
    ///
    /// A region's floor surfaces are its S records labelled `F` (as the released files label
    /// them) or `floor`, in any case, and those with another label whose normal faces up
    /// (z >= 0.9, the official reader's test). Each one's V vertices, in file order, are a
    /// polygon; the region's footprint is the largest polygon of three vertices or more, made
    /// counter-clockwise, and its `floor_z` the lowest z of that polygon (without one: the
    /// lowest z of its floor vertices, else the lowest box z of its floor surfaces, else its own
    /// box's zlo). A height that is not positive is filled in as the region's box top above its
    /// floor. Regions on no level, portals without a region on each side and objects in no
    /// region are left out (and so are the portals and objects of a region left out); portal
    /// boxes are read as spans, either end the larger. An unknown region label reads as `-`, an
    /// unknown mpcat40 index as its name's category or `unlabeled`, and a category name `-` as
    /// empty. A level's empty box is filled in from its regions' boxes.
    ///
    /// # Errors
    ///
    /// The checks of [`HouseFile::parse`], for records built in memory; lines are then those
    /// the record would have in [`HouseFile::write`]'s text and the file is named
    /// `<house records>`. A parsed file always converts.
    pub fn to_house(&self) -> Result<House, Error> {
        Ok(convert::to_house(self)?.value)
    }

    /// [`HouseFile::to_house`], with a warning for each record it leaves out and each value it
    /// fills in, in line order (the lines of [`HouseFile::write`]'s text, the file named
    /// `<house records>`; [`crate::Dataset::load_house_with_warnings`] names a file's own lines).
    ///
    /// # Errors
    ///
    /// The errors of [`HouseFile::to_house`].
    pub fn to_house_with_warnings(&self) -> Result<Loaded<House>, Error> {
        convert::to_house(self)
    }

    /// The records of a house, in version 1.1: one floor S surface per region with its
    /// footprint as V vertices, one C record per category, one O record and one E segment per
    /// object (its `id` the object's index). No panoramas or images. References are positions
    /// in the file, so a house whose indices are not positions (one read with a region left
    /// out) is renumbered. `HouseFile::from_house(h).to_house()` gives back `h` (with
    /// `region_dir` `None`) when `h`'s indices are positional, its footprints counter-clockwise,
    /// its heights positive, its category names not `-` and its objects' categories those of
    /// `h.categories`.
    pub fn from_house(house: &House) -> HouseFile {
        convert::from_house(house)
    }
}

/// The text of a `.house` file.
fn read_text(path: &Path) -> Result<String, Error> {
    // Only a regular file is read: a FIFO would block the read forever.
    let bytes = atomicio::read(path).map_err(|e| Error::io(path, e.into_io()))?;
    read::decode_utf8(bytes, path)
}
