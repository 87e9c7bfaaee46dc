//! The per-scan sidecar `<scan>/synth_annotations.json`: what the `.house` format cannot
//! carry about synthetic objects and rooms.
//!
//! A `.house` C record names a raw category, shared by every object of that category, so the
//! colour, material and size of one particular bed have no place in it. The generator writes
//! them beside the scan's `house_segmentations/` and `region_segmentations/` folders:
//!
//! ```json
//! {
//!   "format": "swpc-synth-annotations",
//!   "version": 1,
//!   "scan_id": "synth-s0-h0000",
//!   "seed": 0,
//!   "index": 0,
//!   "regions": [
//!     { "region_index": 0, "level": 0, "label": "b",
//!       "floor_material": "wood", "floor_color": "light brown", "wall_color": "white" }
//!   ],
//!   "objects": [
//!     { "object_index": 0, "region_index": 0, "category": "bed", "name": "bed",
//!       "color": "navy blue", "color_rgb": [36, 50, 100], "material": "fabric",
//!       "secondary_color": "brown", "secondary_material": "wood", "size_class": "queen" }
//!   ]
//! }
//! ```
//!
//! - `regions` has one entry per R record, in index order; `label` is the R record's code.
//! - `objects` has one entry per O record, in index order: `object_index` is the O record's
//!   index (and the E segment's, and the `segment_id` of the object's mesh faces),
//!   `category` its mpcat40 name, `name` what it is ("nightstand", "kitchen island"),
//!   `color`/`material` its dominant colour and material as seen from above (a bed's blanket,
//!   a sofa's upholstery), `secondary_*` the second one (a bed's frame, a plant's pot, a
//!   counter's cabinets), and `size_class` `small`, `medium` or `large` within its kind's
//!   range of sizes (beds: `twin`, `full`, `queen`, `king`).
//! - Materials are the names of [`Material`].

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::SynthError;
use super::palette::Material;

/// The sidecar's file name inside a scan folder.
pub const ANNOTATIONS_FILE: &str = "synth_annotations.json";
/// The value of the sidecar's `format` field.
pub const ANNOTATIONS_FORMAT: &str = "swpc-synth-annotations";
/// The sidecar version this crate writes and reads.
pub const ANNOTATIONS_VERSION: u32 = 1;

/// A synthetic scan's sidecar (see the module documentation).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SynthAnnotations {
    /// Always [`ANNOTATIONS_FORMAT`].
    pub format: String,
    /// Always [`ANNOTATIONS_VERSION`].
    pub version: u32,
    /// The scan id.
    pub scan_id: String,
    /// The dataset seed the house was generated from.
    pub seed: u64,
    /// The house's index in its dataset.
    pub index: usize,
    /// One entry per region, by index.
    pub regions: Vec<RegionAnnotation>,
    /// One entry per object, by index.
    pub objects: Vec<ObjectAnnotation>,
}

/// What a region looks like.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct RegionAnnotation {
    /// The R record's index.
    pub region_index: usize,
    /// The level it lies on.
    pub level: usize,
    /// The R record's label code.
    pub label: String,
    /// The floor's material.
    pub floor_material: Material,
    /// The floor's colour name.
    pub floor_color: String,
    /// The walls' paint colour name.
    pub wall_color: String,
}

/// What an object looks like.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ObjectAnnotation {
    /// The O record's index.
    pub object_index: usize,
    /// The region it lies in.
    pub region_index: usize,
    /// Its mpcat40 category name.
    pub category: String,
    /// What it is ("nightstand").
    pub name: String,
    /// The dominant colour's name.
    pub color: String,
    /// The dominant colour, sRGB.
    pub color_rgb: [u8; 3],
    /// The dominant material.
    pub material: Material,
    /// The second colour's name.
    pub secondary_color: String,
    /// The second material.
    pub secondary_material: Material,
    /// `small`, `medium` or `large` (beds: `twin`, `full`, `queen`, `king`).
    pub size_class: String,
}

impl SynthAnnotations {
    /// The sidecar's path in a scan folder.
    pub fn path(scan_dir: &Path) -> PathBuf {
        scan_dir.join(ANNOTATIONS_FILE)
    }

    /// The annotation of an object, by O record index.
    pub fn object(&self, object_index: usize) -> Option<&ObjectAnnotation> {
        self.objects
            .get(object_index)
            .filter(|o| o.object_index == object_index)
            .or_else(|| self.objects.iter().find(|o| o.object_index == object_index))
    }

    /// The annotation of a region, by R record index.
    pub fn region(&self, region_index: usize) -> Option<&RegionAnnotation> {
        self.regions
            .get(region_index)
            .filter(|r| r.region_index == region_index)
            .or_else(|| self.regions.iter().find(|r| r.region_index == region_index))
    }

    /// Reads the sidecar of a scan folder.
    ///
    /// # Errors
    ///
    /// [`SynthError::Io`] when the file cannot be read, [`SynthError::Json`] when it is not
    /// this format's JSON, [`SynthError::Annotations`] when its format or version differ.
    pub fn read(scan_dir: &Path) -> Result<SynthAnnotations, SynthError> {
        let path = Self::path(scan_dir);
        let text = std::fs::read_to_string(&path).map_err(|source| SynthError::Io {
            path: path.clone(),
            source,
        })?;
        let a: SynthAnnotations =
            serde_json::from_str(&text).map_err(|source| SynthError::Json {
                path: path.clone(),
                source,
            })?;
        if a.format != ANNOTATIONS_FORMAT || a.version != ANNOTATIONS_VERSION {
            return Err(SynthError::Annotations {
                path,
                reason: format!(
                    "expected format `{ANNOTATIONS_FORMAT}` version {ANNOTATIONS_VERSION}, \
                     found `{}` version {}",
                    a.format, a.version
                ),
            });
        }
        Ok(a)
    }

    /// The sidecar's text (pretty JSON and a final newline); `path` names it in errors.
    pub(crate) fn to_json(&self, path: &Path) -> Result<String, SynthError> {
        let mut text = serde_json::to_string_pretty(self).map_err(|source| SynthError::Json {
            path: path.to_path_buf(),
            source,
        })?;
        text.push('\n');
        Ok(text)
    }

    /// Writes the sidecar into a scan folder, whole or not at all.
    ///
    /// # Errors
    ///
    /// [`SynthError::Json`] when encoding fails, [`SynthError::Write`] when writing fails.
    pub fn write(&self, scan_dir: &Path) -> Result<PathBuf, SynthError> {
        let path = Self::path(scan_dir);
        let text = self.to_json(&path)?;
        crate::fsutil::write_atomic(&path, text.as_bytes()).map_err(|source| {
            SynthError::Write {
                scan_id: self.scan_id.clone(),
                source,
            }
        })?;
        Ok(path)
    }
}
