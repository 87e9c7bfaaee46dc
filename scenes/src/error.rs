//! The errors of the `scenes` crate: each names the file, and for `.house` files the 1-based
//! line, the record kind and the field, with what was expected and what was found.
//!
//! This module sits below every module that returns its errors: it names nothing of the crate
//! but the record kinds (the `record_kind` module, which depends on nothing), so that the
//! `.house`, PLY, floor and dataset modules use it without any of them depending on each other
//! through it.

use std::path::PathBuf;

use crate::record_kind::RecordKind;

/// Everything that can go wrong reading, checking or writing scenes.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A file or folder could not be read or written.
    #[error("{}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },

    /// A `.house` file is not UTF-8 text.
    #[error("{}:{line}: not UTF-8 text", file.display())]
    NotUtf8 {
        /// The file.
        file: PathBuf,
        /// The first line holding a byte that is not UTF-8.
        line: usize,
    },

    /// The first line of a `.house` file is not `ASCII <version>`.
    #[error("{}:{line}: expected the version line `ASCII <version>` (`ASCII 1.1` in the released files), found `{found}`", file.display())]
    BadVersion {
        /// The file.
        file: PathBuf,
        /// The line.
        line: usize,
        /// What the line holds.
        found: String,
    },

    /// A `.house` file ends before the records its H record announces.
    #[error("{}:{line}: the file ends early: expected {expected}", file.display())]
    Truncated {
        /// The file.
        file: PathBuf,
        /// The line after the last one.
        line: usize,
        /// The record that was expected ("R (region) record 3 of 5, from the H record's #regions").
        expected: String,
    },

    /// The records of a `.house` file do not match the counts of its H record.
    #[error("{}:{line}: the H record's counts do not match the records: expected {expected}, found {found}", file.display())]
    CountMismatch {
        /// The file.
        file: PathBuf,
        /// The line where the mismatch shows.
        line: usize,
        /// What the counts call for at this line.
        expected: String,
        /// What the line holds.
        found: String,
    },

    /// A line of a `.house` file starts with a tag that is no record type.
    #[error("{}:{line}: unknown record type `{found}` (expected one of H L R P S V I C O E)", file.display())]
    UnknownRecord {
        /// The file.
        file: PathBuf,
        /// The line.
        line: usize,
        /// The line's first token.
        found: String,
    },

    /// A record has fewer fields than its type requires.
    #[error("{}:{line}: {kind} record: field `{field}` is missing (expected at least {expected} fields after the tag, found {found})", file.display())]
    MissingField {
        /// The file.
        file: PathBuf,
        /// The line.
        line: usize,
        /// The record kind.
        kind: RecordKind,
        /// The first missing field.
        field: &'static str,
        /// How many fields the record type requires after its tag.
        expected: usize,
        /// How many the line holds.
        found: usize,
    },

    /// A field that should hold a number does not.
    #[error("{}:{line}: {kind} record: field `{field}`: expected {expected}, found `{found}`", file.display())]
    BadNumber {
        /// The file.
        file: PathBuf,
        /// The line.
        line: usize,
        /// The record kind.
        kind: RecordKind,
        /// The field.
        field: &'static str,
        /// What the field should hold ("a finite number", "an integer").
        expected: &'static str,
        /// What it holds.
        found: String,
    },

    /// A reference to another record is out of range.
    #[error("{}:{line}: {kind} record: field `{field}`: expected {expected}, found {index}", file.display())]
    IndexOutOfRange {
        /// The file.
        file: PathBuf,
        /// The line.
        line: usize,
        /// The record kind.
        kind: RecordKind,
        /// The reference field.
        field: &'static str,
        /// The index found.
        index: i64,
        /// The range allowed ("-1 or an index in 0..3").
        expected: String,
    },

    /// A region lies on a level the house does not have (-1, no level, is accepted).
    #[error("{}:{line}: R (region) record: region {region} lies on level {level}, but the house has {levels} level(s) (expected -1 or an index in 0..{levels})", file.display())]
    MissingLevel {
        /// The file.
        file: PathBuf,
        /// The line.
        line: usize,
        /// The region index.
        region: usize,
        /// Its `level_index`.
        level: i64,
        /// How many levels the house has.
        levels: usize,
    },

    /// A PLY file is malformed or lacks the properties of a region mesh.
    #[error("{}: malformed PLY: {message}", path.display())]
    Ply {
        /// The file.
        path: PathBuf,
        /// What is wrong, with the line or element where known.
        message: String,
    },

    /// A region's mesh file does not exist.
    #[error("{}: the mesh of region {region} is missing", path.display())]
    MissingMesh {
        /// The path where the mesh was looked for.
        path: PathBuf,
        /// The region index.
        region: usize,
    },

    /// A floor was not loaded from a scan folder, so its meshes cannot be found.
    #[error(
        "scan {scan_id}: no region_segmentations folder is known, so region {region}'s mesh cannot be read"
    )]
    NoRegionDir {
        /// The scan id.
        scan_id: String,
        /// The region index.
        region: usize,
    },

    /// A region index was asked of a floor that does not hold it.
    #[error("scan {scan_id}, level {level}: no region {region} on this floor")]
    RegionNotOnFloor {
        /// The scan id.
        scan_id: String,
        /// The level.
        level: usize,
        /// The region index asked for.
        region: usize,
    },

    /// A dataset root holds no scan.
    #[error("{}: no scan found (expected <root>/<scan>/house_segmentations/<scan>.house, <root>/<scan>/<scan>/house_segmentations/<scan>.house, or a scan folder)", root.display())]
    NoScans {
        /// The root folder.
        root: PathBuf,
    },

    /// A scan id that the dataset does not hold.
    #[error("{}: no scan `{scan_id}`", root.display())]
    UnknownScan {
        /// The root folder.
        root: PathBuf,
        /// The scan id asked for.
        scan_id: String,
    },

    /// A level that the house does not have.
    #[error("scan {scan_id}: no level {level}")]
    NoSuchLevel {
        /// The scan id.
        scan_id: String,
        /// The level asked for.
        level: usize,
    },

    /// A scan id that cannot be a folder name.
    #[error(
        "scan id `{scan_id}` cannot name a folder (it must be non-empty, not `.` or `..`, without `/`, `\\` or whitespace)"
    )]
    InvalidScanId {
        /// The scan id.
        scan_id: String,
    },
}

impl Error {
    /// An [`Error::Io`] for `path`.
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Error {
        Error::Io {
            path: path.into(),
            source,
        }
    }
}
