//! The checks of a [`HouseFile`] beyond its syntax: the H record's counts, each record's own
//! index, and every reference to another record.
//!
//! They refuse what no reader can make sense of (counts that do not match the records, a
//! reference to a record that does not exist) and accept what the official reader accepts: a
//! reference of -1 ("none") in any reference field, and an own index that is not the record's
//! position (read as the position, with a warning). Region label codes and mpcat40 indices are
//! read, with warnings where unknown, when the records are converted.
//!
//! The same checks run after parsing (errors name the file's lines) and before converting
//! records built in memory (errors name the lines [`HouseFile::write`] would give them).

use std::path::Path;

use super::HouseFile;
use super::read::{RecordLines, body_slot};
use super::records::RecordKind;
use crate::error::Error;
use crate::warning::{Warning, WarningKind};

/// How the file named `<house records>` stands for records that were built in memory.
pub(crate) const IN_MEMORY: &str = "<house records>";

/// Where a record lies: the file and a way to find its line.
pub(crate) struct Locator<'a> {
    file: &'a Path,
    lines: Option<&'a RecordLines>,
}

impl<'a> Locator<'a> {
    /// Records read from `file`, at the lines the parser saw.
    pub fn parsed(file: &'a Path, lines: &'a RecordLines) -> Self {
        Locator {
            file,
            lines: Some(lines),
        }
    }

    /// Records built in memory, at the lines [`HouseFile::write`] would give them.
    pub fn in_memory() -> Self {
        Locator {
            file: Path::new(IN_MEMORY),
            lines: None,
        }
    }

    /// The line of record `ordinal` of `kind`.
    pub fn line(&self, hf: &HouseFile, kind: RecordKind, ordinal: usize) -> usize {
        self.lines
            .and_then(|l| l.get(kind, ordinal))
            .unwrap_or_else(|| written_line(hf, kind, ordinal))
    }

    /// A warning about record `ordinal` of `kind`.
    pub fn warning(
        &self,
        hf: &HouseFile,
        kind: RecordKind,
        ordinal: usize,
        what: WarningKind,
    ) -> Warning {
        Warning {
            file: self.file.to_path_buf(),
            line: self.line(hf, kind, ordinal),
            kind: what,
        }
    }
}

/// The line record `ordinal` of `kind` has in [`HouseFile::write`]'s text.
pub(crate) fn written_line(hf: &HouseFile, kind: RecordKind, ordinal: usize) -> usize {
    // The version line is line 1 and the header line 2; each kind follows the ones before.
    match body_slot(kind) {
        None => 2,
        Some(slot) => {
            let before: usize = RecordKind::BODY[..slot].iter().map(|&k| hf.len_of(k)).sum();
            3 + before + ordinal
        }
    }
}

/// A reference field's allowed range in words.
fn range_text(count: usize) -> String {
    format!("-1 or an index in 0..{count}")
}

struct Checker<'a> {
    hf: &'a HouseFile,
    loc: &'a Locator<'a>,
    warnings: Vec<Warning>,
}

impl Checker<'_> {
    fn line(&self, kind: RecordKind, ordinal: usize) -> usize {
        self.loc.line(self.hf, kind, ordinal)
    }

    /// A record's own index that is not its position is read as its position, with a warning.
    fn own_index(&mut self, kind: RecordKind, ordinal: usize, field: &'static str, found: usize) {
        if found != ordinal {
            let w = self.loc.warning(
                self.hf,
                kind,
                ordinal,
                WarningKind::IndexNotPosition {
                    kind,
                    field,
                    position: ordinal,
                    found,
                },
            );
            self.warnings.push(w);
        }
    }

    fn reference(
        &self,
        kind: RecordKind,
        ordinal: usize,
        field: &'static str,
        index: i64,
        count: usize,
    ) -> Result<(), Error> {
        // Every reference may be -1 ("none"), as the official reader takes it.
        let ok = index == -1 || usize::try_from(index).is_ok_and(|i| i < count);
        if ok {
            return Ok(());
        }
        Err(Error::IndexOutOfRange {
            file: self.loc.file.to_path_buf(),
            line: self.line(kind, ordinal),
            kind,
            field,
            index,
            expected: range_text(count),
        })
    }

    fn counts(&self) -> Result<(), Error> {
        for kind in RecordKind::BODY {
            let announced = self.hf.header.count(kind);
            let held = self.hf.len_of(kind);
            if announced != held {
                return Err(Error::CountMismatch {
                    file: self.loc.file.to_path_buf(),
                    line: self.line(RecordKind::Header, 0),
                    expected: format!(
                        "{} = {held}, the number of {kind} records",
                        kind.count_field()
                    ),
                    found: format!("{} = {announced}", kind.count_field()),
                });
            }
        }
        Ok(())
    }

    fn all(&mut self) -> Result<(), Error> {
        use RecordKind as K;
        let hf = self.hf;
        self.counts()?;
        let (n_levels, n_regions, n_surfaces) =
            (hf.levels.len(), hf.regions.len(), hf.surfaces.len());
        let (n_panoramas, n_categories, n_objects) =
            (hf.panoramas.len(), hf.categories.len(), hf.objects.len());

        for (i, r) in hf.levels.iter().enumerate() {
            self.own_index(K::Level, i, "level_index", r.level_index);
        }
        for (i, r) in hf.regions.iter().enumerate() {
            self.own_index(K::Region, i, "region_index", r.region_index);
            let on_level = usize::try_from(r.level_index).is_ok_and(|l| l < n_levels);
            if !on_level && r.level_index != -1 {
                return Err(Error::MissingLevel {
                    file: self.loc.file.to_path_buf(),
                    line: self.line(K::Region, i),
                    region: i,
                    level: r.level_index,
                    levels: n_levels,
                });
            }
        }
        for (i, r) in hf.portals.iter().enumerate() {
            self.own_index(K::Portal, i, "portal_index", r.portal_index);
            self.reference(K::Portal, i, "region0_index", r.region0_index, n_regions)?;
            self.reference(K::Portal, i, "region1_index", r.region1_index, n_regions)?;
        }
        for (i, r) in hf.surfaces.iter().enumerate() {
            self.own_index(K::Surface, i, "surface_index", r.surface_index);
            self.reference(K::Surface, i, "region_index", r.region_index, n_regions)?;
        }
        for (i, r) in hf.vertices.iter().enumerate() {
            self.own_index(K::Vertex, i, "vertex_index", r.vertex_index);
            self.reference(K::Vertex, i, "surface_index", r.surface_index, n_surfaces)?;
        }
        for (i, r) in hf.panoramas.iter().enumerate() {
            self.own_index(K::Panorama, i, "panorama_index", r.panorama_index);
            self.reference(K::Panorama, i, "region_index", r.region_index, n_regions)?;
        }
        for (i, r) in hf.images.iter().enumerate() {
            self.own_index(K::Image, i, "image_index", r.image_index);
            let n = n_panoramas;
            self.reference(K::Image, i, "panorama_index", r.panorama_index, n)?;
        }
        for (i, r) in hf.categories.iter().enumerate() {
            self.own_index(K::Category, i, "category_index", r.category_index);
        }
        for (i, r) in hf.objects.iter().enumerate() {
            self.own_index(K::Object, i, "object_index", r.object_index);
            self.reference(K::Object, i, "region_index", r.region_index, n_regions)?;
            let n = n_categories;
            self.reference(K::Object, i, "category_index", r.category_index, n)?;
        }
        for (i, r) in hf.segments.iter().enumerate() {
            self.own_index(K::Segment, i, "segment_index", r.segment_index);
            self.reference(K::Segment, i, "object_index", r.object_index, n_objects)?;
        }
        Ok(())
    }
}

/// Runs every check, in file order: the first problem is the error; what is accepted but not
/// as written comes back as warnings.
pub(crate) fn validate(hf: &HouseFile, loc: &Locator<'_>) -> Result<Vec<Warning>, Error> {
    let mut checker = Checker {
        hf,
        loc,
        warnings: Vec::new(),
    };
    checker.all()?;
    Ok(checker.warnings)
}
