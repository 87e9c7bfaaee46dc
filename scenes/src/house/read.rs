//! The `.house` parser: lines to typed records, with the H record's counts deciding how many
//! records of each kind follow (portals and panoramas share the tag `P`). Versions 1.0 and 1.1
//! are read in their own header layouts; any other `ASCII <version>` in 1.1's, with a warning,
//! as the official reader reads it.

use std::path::{Path, PathBuf};

use super::records::{
    CategoryRecord, HeaderRecord, ImageRecord, LevelRecord, ObjectRecord, PanoramaRecord,
    PortalRecord, RecordKind, RegionRecord, SegmentRecord, SurfaceRecord, VertexRecord,
};
use super::validate::{Locator, validate};
use super::{HouseFile, VERSION_1_0, VERSION_1_1};
use crate::error::Error;
use crate::model::Aabb;
use crate::warning::{Warning, WarningKind};

/// The tags a record line may start with.
const TAGS: [&str; 10] = ["H", "L", "R", "P", "S", "V", "I", "C", "O", "E"];

/// How much of an offending line or token an error quotes.
const QUOTE_MAX_CHARS: usize = 80;

/// Turns the bytes of a `.house` file into text, naming the first line that is not UTF-8.
pub(crate) fn decode_utf8(bytes: Vec<u8>, path: &Path) -> Result<String, Error> {
    String::from_utf8(bytes).map_err(|e| {
        let valid = e.utf8_error().valid_up_to();
        let line = 1 + e.as_bytes()[..valid]
            .iter()
            .filter(|&&b| b == b'\n')
            .count();
        Error::NotUtf8 {
            file: path.to_path_buf(),
            line,
        }
    })
}

/// A token or line as an error quotes it: at most [`QUOTE_MAX_CHARS`] characters.
pub(crate) fn quote(text: &str) -> String {
    if text.chars().count() <= QUOTE_MAX_CHARS {
        text.to_owned()
    } else {
        let mut s: String = text.chars().take(QUOTE_MAX_CHARS).collect();
        s.push_str("...");
        s
    }
}

/// The 1-based line of each record, by kind and position; the parser's map from records back
/// to the file for the checks after parsing.
#[derive(Debug, Default)]
pub(crate) struct RecordLines {
    /// The header's line.
    pub header: usize,
    /// For each body kind (in [`RecordKind::BODY`] order), the line of each record.
    pub body: [Vec<usize>; 10],
}

impl RecordLines {
    /// The line of record `ordinal` of `kind`, if it was read.
    pub fn get(&self, kind: RecordKind, ordinal: usize) -> Option<usize> {
        match body_slot(kind) {
            None => Some(self.header),
            Some(slot) => self.body[slot].get(ordinal).copied(),
        }
    }
}

/// The position of a body kind in [`RecordKind::BODY`]; `None` for the header.
pub(crate) fn body_slot(kind: RecordKind) -> Option<usize> {
    RecordKind::BODY.iter().position(|&k| k == kind)
}

/// The non-blank lines of the text, split into whitespace-separated tokens.
struct Lines<'a> {
    inner: std::iter::Enumerate<std::str::Lines<'a>>,
    /// The number of the last line read (0 before the first).
    last: usize,
}

impl<'a> Lines<'a> {
    fn new(text: &'a str) -> Self {
        Lines {
            inner: text.lines().enumerate(),
            last: 0,
        }
    }

    /// The next non-blank line: its 1-based number and its tokens (never empty).
    fn next_record(&mut self) -> Option<(usize, Vec<&'a str>)> {
        for (i, line) in self.inner.by_ref() {
            self.last = i + 1;
            let tokens: Vec<&str> = line.split_whitespace().collect();
            if !tokens.is_empty() {
                return Some((i + 1, tokens));
            }
        }
        None
    }
}

/// The fields of one record line after its tag, read in order by name.
struct Fields<'a, 'f> {
    tokens: &'f [&'a str],
    pos: usize,
    kind: RecordKind,
    names: &'static [&'static str],
    file: &'f Path,
    line: usize,
}

impl<'a, 'f> Fields<'a, 'f> {
    /// Checks that the line has every required field of `kind`.
    fn new(
        tokens: &'f [&'a str],
        kind: RecordKind,
        file: &'f Path,
        line: usize,
    ) -> Result<Self, Error> {
        Self::with_names(tokens, kind, kind.required_fields(), file, line)
    }

    /// Checks that the line has every field of `names`, the required fields of a record of
    /// `kind` in a layout other than version 1.1's.
    fn with_names(
        tokens: &'f [&'a str],
        kind: RecordKind,
        names: &'static [&'static str],
        file: &'f Path,
        line: usize,
    ) -> Result<Self, Error> {
        if tokens.len() < names.len() {
            return Err(Error::MissingField {
                file: file.to_path_buf(),
                line,
                kind,
                field: names.get(tokens.len()).copied().unwrap_or("?"),
                expected: names.len(),
                found: tokens.len(),
            });
        }
        Ok(Fields {
            tokens,
            pos: 0,
            kind,
            names,
            file,
            line,
        })
    }

    fn file(&self) -> PathBuf {
        self.file.to_path_buf()
    }

    /// The next token and its field name.
    fn next(&mut self) -> Result<(&'a str, &'static str), Error> {
        let name = self.names.get(self.pos).copied().unwrap_or("trailing");
        match self.tokens.get(self.pos) {
            Some(&t) => {
                self.pos += 1;
                Ok((t, name))
            }
            None => Err(Error::MissingField {
                file: self.file(),
                line: self.line,
                kind: self.kind,
                field: name,
                expected: self.names.len(),
                found: self.tokens.len(),
            }),
        }
    }

    fn bad(&self, field: &'static str, expected: &'static str, found: &str) -> Error {
        Error::BadNumber {
            file: self.file(),
            line: self.line,
            kind: self.kind,
            field,
            expected,
            found: quote(found),
        }
    }

    fn text(&mut self) -> Result<String, Error> {
        Ok(self.next()?.0.to_owned())
    }

    fn count(&mut self) -> Result<usize, Error> {
        let (t, name) = self.next()?;
        t.parse::<usize>()
            .map_err(|_| self.bad(name, "a non-negative integer", t))
    }

    fn int(&mut self) -> Result<i64, Error> {
        let (t, name) = self.next()?;
        t.parse::<i64>()
            .map_err(|_| self.bad(name, "an integer", t))
    }

    fn float(&mut self) -> Result<f64, Error> {
        let (t, name) = self.next()?;
        match t.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(self.bad(name, "a finite number", t)),
        }
    }

    fn vec3(&mut self) -> Result<[f64; 3], Error> {
        Ok([self.float()?, self.float()?, self.float()?])
    }

    fn floats<const N: usize>(&mut self) -> Result<[f64; N], Error> {
        let mut out = [0.0; N];
        for v in &mut out {
            *v = self.float()?;
        }
        Ok(out)
    }

    fn aabb(&mut self) -> Result<Aabb, Error> {
        Ok(Aabb {
            min: self.vec3()?,
            max: self.vec3()?,
        })
    }

    fn reserved<const N: usize>(&mut self) -> Result<[String; N], Error> {
        let mut out: [String; N] = std::array::from_fn(|_| String::new());
        for v in &mut out {
            *v = self.text()?;
        }
        Ok(out)
    }

    /// Every field after the required ones, as text.
    fn trailing(self) -> Vec<String> {
        self.tokens
            .get(self.pos..)
            .unwrap_or_default()
            .iter()
            .map(|t| (*t).to_owned())
            .collect()
    }
}

/// A file parsed and checked: its records, the line of each, and the warnings of reading it.
pub(crate) struct Parsed {
    /// The records.
    pub file: HouseFile,
    /// The 1-based line of each record.
    pub lines: RecordLines,
    /// What the parser and the checks accepted but would not take as written.
    pub warnings: Vec<Warning>,
}

/// The fields of version 1.0's H record: no segment, object, category or portal counts and no
/// reserved fields before the box (niessner/Matterport, `mpview/mp.cpp`, `ReadAsciiFile`).
const HEADER_1_0_FIELDS: &[&str] = &[
    "name",
    "label",
    "#images",
    "#panoramas",
    "#vertices",
    "#surfaces",
    "#regions",
    "#levels",
    "xlo",
    "ylo",
    "zlo",
    "xhi",
    "yhi",
    "zhi",
];

/// Parses and checks a whole file.
pub(crate) fn parse(text: &str, file: &Path) -> Result<Parsed, Error> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut lines = Lines::new(text);
    let mut warnings = Vec::new();

    let version = match lines.next_record() {
        None => {
            return Err(Error::Truncated {
                file: file.to_path_buf(),
                line: lines.last + 1,
                expected: "the version line `ASCII 1.1`".to_owned(),
            });
        }
        Some((n, tokens)) => match tokens.as_slice() {
            ["ASCII", version] => {
                if *version != VERSION_1_0 && *version != VERSION_1_1 {
                    warnings.push(Warning {
                        file: file.to_path_buf(),
                        line: n,
                        kind: WarningKind::OtherVersion {
                            found: quote(version),
                        },
                    });
                }
                (*version).to_owned()
            }
            _ => {
                return Err(Error::BadVersion {
                    file: file.to_path_buf(),
                    line: n,
                    found: quote(&tokens.join(" ")),
                });
            }
        },
    };

    let mut record_lines = RecordLines::default();
    let header = match lines.next_record() {
        None => {
            return Err(Error::Truncated {
                file: file.to_path_buf(),
                line: lines.last + 1,
                expected: "the H (header) record".to_owned(),
            });
        }
        Some((n, tokens)) => {
            check_tag(
                &tokens,
                RecordKind::Header,
                file,
                n,
                || "the H (header) record after the version line".to_owned(),
                |found| format!("a {found} record"),
            )?;
            record_lines.header = n;
            if version == VERSION_1_0 {
                parse_header_1_0(Fields::with_names(
                    &tokens[1..],
                    RecordKind::Header,
                    HEADER_1_0_FIELDS,
                    file,
                    n,
                )?)?
            } else {
                parse_header(Fields::new(&tokens[1..], RecordKind::Header, file, n)?)?
            }
        }
    };

    let mut hf = HouseFile {
        version,
        header,
        levels: Vec::new(),
        regions: Vec::new(),
        portals: Vec::new(),
        surfaces: Vec::new(),
        vertices: Vec::new(),
        panoramas: Vec::new(),
        images: Vec::new(),
        categories: Vec::new(),
        objects: Vec::new(),
        segments: Vec::new(),
    };

    for (slot, &kind) in RecordKind::BODY.iter().enumerate() {
        let count = hf.header.count(kind);
        // The counts come from the file, so they only bound the loop: nothing is allocated
        // from them up front.
        for ordinal in 0..count {
            let announced = || {
                format!(
                    "{kind} record {} of {count} (the H record's {} is {count})",
                    ordinal + 1,
                    kind.count_field()
                )
            };
            let Some((n, tokens)) = lines.next_record() else {
                return Err(Error::Truncated {
                    file: file.to_path_buf(),
                    line: lines.last + 1,
                    expected: announced(),
                });
            };
            check_tag(&tokens, kind, file, n, announced, |found| {
                format!("a {found} record after {ordinal} {kind} record(s)")
            })?;
            let fields = Fields::new(&tokens[1..], kind, file, n)?;
            push_record(&mut hf, fields)?;
            record_lines.body[slot].push(n);
        }
    }

    // The official reader reads the counted records and stops; what follows is not read.
    if let Some((n, _)) = lines.next_record() {
        let mut more = 1;
        while lines.next_record().is_some() {
            more += 1;
        }
        warnings.push(Warning {
            file: file.to_path_buf(),
            line: n,
            kind: WarningKind::LinesAfterLastRecord { lines: more },
        });
    }

    warnings.extend(validate(&hf, &Locator::parsed(file, &record_lines))?);
    Ok(Parsed {
        file: hf,
        lines: record_lines,
        warnings,
    })
}

/// Checks that a line starts with `kind`'s tag (see [`wrong_record`] for the error).
fn check_tag(
    tokens: &[&str],
    kind: RecordKind,
    file: &Path,
    line: usize,
    expected: impl FnOnce() -> String,
    found: impl FnOnce(&str) -> String,
) -> Result<(), Error> {
    let tag = tokens.first().copied().unwrap_or_default();
    if tag == kind.tag() {
        return Ok(());
    }
    Err(wrong_record(tag, file, line, expected, found))
}

/// The error for a line starting with `tag` where another record (or none) was due:
/// [`Error::UnknownRecord`] when `tag` is no record tag, else [`Error::CountMismatch`] with
/// `expected` and `found` (given the quoted tag).
fn wrong_record(
    tag: &str,
    file: &Path,
    line: usize,
    expected: impl FnOnce() -> String,
    found: impl FnOnce(&str) -> String,
) -> Error {
    if !TAGS.contains(&tag) {
        return Error::UnknownRecord {
            file: file.to_path_buf(),
            line,
            found: quote(tag),
        };
    }
    Error::CountMismatch {
        file: file.to_path_buf(),
        line,
        expected: expected(),
        found: found(&quote(tag)),
    }
}

/// A version 1.0 H record, with the counts it lacks zero and the reserved fields `0`.
fn parse_header_1_0(mut f: Fields<'_, '_>) -> Result<HeaderRecord, Error> {
    let (name, label) = (f.text()?, f.text()?);
    let (num_images, num_panoramas) = (f.count()?, f.count()?);
    let (num_vertices, num_surfaces) = (f.count()?, f.count()?);
    let (num_regions, num_levels) = (f.count()?, f.count()?);
    Ok(HeaderRecord {
        name,
        label,
        num_images,
        num_panoramas,
        num_vertices,
        num_surfaces,
        num_segments: 0,
        num_objects: 0,
        num_categories: 0,
        num_regions,
        num_portals: 0,
        num_levels,
        reserved: std::array::from_fn(|_| "0".to_owned()),
        bbox: f.aabb()?,
        trailing: f.trailing(),
    })
}

fn parse_header(mut f: Fields<'_, '_>) -> Result<HeaderRecord, Error> {
    Ok(HeaderRecord {
        name: f.text()?,
        label: f.text()?,
        num_images: f.count()?,
        num_panoramas: f.count()?,
        num_vertices: f.count()?,
        num_surfaces: f.count()?,
        num_segments: f.count()?,
        num_objects: f.count()?,
        num_categories: f.count()?,
        num_regions: f.count()?,
        num_portals: f.count()?,
        num_levels: f.count()?,
        reserved: f.reserved()?,
        bbox: f.aabb()?,
        trailing: f.trailing(),
    })
}

/// Parses one body record of the fields' kind and appends it to the file.
fn push_record(hf: &mut HouseFile, mut f: Fields<'_, '_>) -> Result<(), Error> {
    match f.kind {
        RecordKind::Header => {
            // Header records are read before the body loop, which never asks for this kind.
            hf.header = parse_header(f)?;
        }
        RecordKind::Level => hf.levels.push(LevelRecord {
            level_index: f.count()?,
            num_regions: f.count()?,
            label: f.text()?,
            position: f.vec3()?,
            bbox: f.aabb()?,
            trailing: f.trailing(),
        }),
        RecordKind::Region => hf.regions.push(RegionRecord {
            region_index: f.count()?,
            level_index: f.int()?,
            reserved: f.reserved()?,
            label: f.text()?,
            position: f.vec3()?,
            bbox: f.aabb()?,
            height: f.float()?,
            trailing: f.trailing(),
        }),
        RecordKind::Portal => hf.portals.push(PortalRecord {
            portal_index: f.count()?,
            region0_index: f.int()?,
            region1_index: f.int()?,
            label: f.text()?,
            bbox: f.aabb()?,
            trailing: f.trailing(),
        }),
        RecordKind::Surface => hf.surfaces.push(SurfaceRecord {
            surface_index: f.count()?,
            region_index: f.int()?,
            reserved: f.text()?,
            label: f.text()?,
            position: f.vec3()?,
            normal: f.vec3()?,
            bbox: f.aabb()?,
            trailing: f.trailing(),
        }),
        RecordKind::Vertex => hf.vertices.push(VertexRecord {
            vertex_index: f.count()?,
            surface_index: f.int()?,
            label: f.text()?,
            position: f.vec3()?,
            normal: f.vec3()?,
            trailing: f.trailing(),
        }),
        RecordKind::Panorama => hf.panoramas.push(PanoramaRecord {
            name: f.text()?,
            panorama_index: f.count()?,
            region_index: f.int()?,
            reserved: f.text()?,
            position: f.vec3()?,
            trailing: f.trailing(),
        }),
        RecordKind::Image => hf.images.push(ImageRecord {
            image_index: f.count()?,
            panorama_index: f.int()?,
            name: f.text()?,
            camera_index: f.int()?,
            yaw_index: f.int()?,
            extrinsics: f.floats()?,
            intrinsics: f.floats()?,
            width: f.count()?,
            height: f.count()?,
            position: f.vec3()?,
            trailing: f.trailing(),
        }),
        RecordKind::Category => hf.categories.push(CategoryRecord {
            category_index: f.count()?,
            category_mapping_index: f.int()?,
            category_mapping_name: f.text()?,
            mpcat40_index: f.int()?,
            mpcat40_name: f.text()?,
            trailing: f.trailing(),
        }),
        RecordKind::Object => hf.objects.push(ObjectRecord {
            object_index: f.count()?,
            region_index: f.int()?,
            category_index: f.int()?,
            position: f.vec3()?,
            axis0: f.vec3()?,
            axis1: f.vec3()?,
            radii: f.vec3()?,
            trailing: f.trailing(),
        }),
        RecordKind::Segment => hf.segments.push(SegmentRecord {
            segment_index: f.count()?,
            object_index: f.int()?,
            id: f.int()?,
            area: f.float()?,
            position: f.vec3()?,
            bbox: f.aabb()?,
            trailing: f.trailing(),
        }),
    }
    Ok(())
}
