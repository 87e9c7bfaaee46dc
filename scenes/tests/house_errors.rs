//! Malformed `.house` files: each is a specific error naming the file and the line, never a
//! panic.

#![allow(clippy::unwrap_used)]

use std::path::Path;

use scenes::house::{HouseFile, RecordKind};
use scenes::{Error, WarningKind};

const GOLDEN: &str = include_str!("data/golden.house");
const FILE: &str = "broken/scan.house";

fn parse(text: &str) -> Error {
    HouseFile::parse(text, Path::new(FILE)).expect_err("the text is malformed")
}

/// The golden file with line `n` (1-based) replaced.
fn with_line(n: usize, line: &str) -> String {
    let mut lines: Vec<&str> = GOLDEN.lines().collect();
    lines[n - 1] = line;
    lines.join("\n") + "\n"
}

fn assert_names(err: &Error, line: usize) {
    let msg = err.to_string();
    assert!(msg.starts_with(&format!("{FILE}:{line}:")), "{msg}");
}

#[test]
fn truncated_file() {
    let cut: String = GOLDEN.lines().take(20).collect::<Vec<_>>().join("\n");
    let err = parse(&cut);
    match &err {
        Error::Truncated { line, expected, .. } => {
            assert_eq!(*line, 21);
            assert!(expected.contains("V (vertex) record 7 of 13"), "{expected}");
        }
        other => panic!("{other:?}"),
    }
    assert_names(&err, 21);
    assert!(matches!(parse(""), Error::Truncated { line: 1, .. }));
    assert!(matches!(
        parse("ASCII 1.1\n"),
        Error::Truncated { line: 2, .. }
    ));
}

#[test]
fn wrong_header_counts() {
    // Three levels announced, two present: the first R line is where it shows.
    let text = with_line(
        2,
        "H golden1 - 2 2 13 4 3 3 3 4 2 3  0 0 0 0 0  0 0 0 4 3 5.5  0 0 0 0 0",
    );
    let err = parse(&text);
    assert!(
        matches!(err, Error::CountMismatch { line: 5, .. }),
        "{err:?}"
    );
    assert_names(&err, 5);
    assert!(err.to_string().contains("#levels"), "{err}");

    // One segment too few announced: the last E line is left over. The official reader reads
    // the counted records and stops, so the line is not read, with a warning.
    let text = with_line(
        2,
        "H golden1 - 2 2 13 4 2 3 3 4 2 2  0 0 0 0 0  0 0 0 4 3 5.5  0 0 0 0 0",
    );
    let read = HouseFile::parse_with_warnings(&text, Path::new(FILE)).unwrap();
    assert_eq!(read.value.segments.len(), 2);
    assert_eq!(read.warnings.len(), 1, "{:?}", read.warnings);
    let w = &read.warnings[0];
    assert_eq!(w.line, 40);
    assert!(
        matches!(w.kind, WarningKind::LinesAfterLastRecord { lines: 1 }),
        "{w}"
    );
    assert!(w.to_string().starts_with(&format!("{FILE}:40:")), "{w}");
}

#[test]
fn bad_number() {
    let err = parse(&with_line(
        5,
        "R 0 0 0 0 b  1.0 1.5 1.2  0.0 0.0 0.0 2.0 3.0 2.5  two 0 0 0 0",
    ));
    match &err {
        Error::BadNumber {
            line,
            kind,
            field,
            found,
            ..
        } => {
            assert_eq!((*line, *kind, *field), (5, RecordKind::Region, "height"));
            assert_eq!(found, "two");
        }
        other => panic!("{other:?}"),
    }
    assert_names(&err, 5);
    // Non-finite numbers are rejected too.
    let err = parse(&with_line(15, "V 0 0 -  nan 0.0 0.0  0 0 1  0 0 0"));
    assert!(
        matches!(
            err,
            Error::BadNumber {
                line: 15,
                field: "px",
                ..
            }
        ),
        "{err:?}"
    );
}

#[test]
fn index_out_of_range() {
    let err = parse(&with_line(
        9,
        "P 0 0 7 door  1.95 1.0 0.0  2.05 1.9 2.1  0 0 0 0",
    ));
    match &err {
        Error::IndexOutOfRange {
            line,
            kind,
            field,
            index,
            ..
        } => {
            assert_eq!(
                (*line, *kind, *field, *index),
                (9, RecordKind::Portal, "region1_index", 7)
            );
        }
        other => panic!("{other:?}"),
    }
    assert_names(&err, 9);
    assert!(err.to_string().contains("0..4"), "{err}");

    let err = parse(&with_line(
        35,
        "O 0 0 3  0.5 0.5 0.45  1 0 0  0 1 0  0.25 0.25 0.45  0 0 0 0 0 0 0 0",
    ));
    assert!(
        matches!(
            err,
            Error::IndexOutOfRange {
                line: 35,
                field: "category_index",
                ..
            }
        ),
        "{err:?}"
    );
}

#[test]
fn an_own_index_that_is_not_the_position_is_read_as_the_position() {
    let text = with_line(16, "V 5 0 -  0.0 3.0 0.0  0 0 1  0 0 0");
    let read = HouseFile::parse_with_warnings(&text, Path::new(FILE)).unwrap();
    assert_eq!(read.warnings.len(), 1, "{:?}", read.warnings);
    let w = &read.warnings[0];
    assert_eq!(w.line, 16);
    assert!(
        matches!(
            w.kind,
            WarningKind::IndexNotPosition {
                kind: RecordKind::Vertex,
                position: 1,
                found: 5,
                ..
            }
        ),
        "{w}"
    );
    // The vertex is still the second of region 0's floor.
    let house = read.value.to_house().unwrap();
    assert_eq!(house.regions[0].footprint.len(), 4);
}

#[test]
fn unknown_record() {
    let err = parse(&with_line(12, "X 1 1 0 floor"));
    assert!(
        matches!(&err, Error::UnknownRecord { line: 12, found, .. } if found == "X"),
        "{err:?}"
    );
    assert_names(&err, 12);
    // After the last announced record, lines are not read (as the official reader does not
    // read them), with a warning.
    let read =
        HouseFile::parse_with_warnings(&format!("{GOLDEN}Q 1 2 3\n\nR 9\n"), Path::new(FILE))
            .unwrap();
    assert_eq!(
        read.value,
        HouseFile::parse(GOLDEN, Path::new(FILE)).unwrap()
    );
    assert!(
        matches!(
            read.warnings.as_slice(),
            [w] if w.line == 41 && w.kind == WarningKind::LinesAfterLastRecord { lines: 2 }
        ),
        "{:?}",
        read.warnings
    );
}

#[test]
fn region_on_a_missing_level() {
    let err = parse(&with_line(
        7,
        "R 2 2 0 0 -  1.0 1.5 4.2  0.0 0.0 3.0 2.0 3.0 5.5  2.5 0 0 0 0",
    ));
    assert!(
        matches!(
            err,
            Error::MissingLevel {
                line: 7,
                region: 2,
                level: 2,
                levels: 2,
                ..
            }
        ),
        "{err:?}"
    );
    assert_names(&err, 7);
    assert!(
        err.to_string().contains("expected -1 or an index in 0..2"),
        "{err}"
    );
    let err = parse(&with_line(
        7,
        "R 2 -2 0 0 -  1.0 1.5 4.2  0.0 0.0 3.0 2.0 3.0 5.5  2.5 0 0 0 0",
    ));
    assert!(
        matches!(err, Error::MissingLevel { level: -2, .. }),
        "{err:?}"
    );
    // -1 is no level, as the official reader reads it: accepted.
    HouseFile::parse(
        &with_line(
            7,
            "R 2 -1 0 0 -  1.0 1.5 4.2  0.0 0.0 3.0 2.0 3.0 5.5  2.5 0 0 0 0",
        ),
        Path::new(FILE),
    )
    .unwrap();
}

#[test]
fn a_negative_reference_other_than_minus_one_is_refused() {
    let err = parse(&with_line(
        35,
        "O 0 -3 0  0.5 0.5 0.45  1 0 0  0 1 0  0.25 0.25 0.45  0 0 0 0 0 0 0 0",
    ));
    assert!(
        matches!(
            &err,
            Error::IndexOutOfRange {
                line: 35,
                field: "region_index",
                index: -3,
                ..
            }
        ),
        "{err:?}"
    );
}

#[test]
fn missing_field() {
    let err = parse(&with_line(9, "P 0 0 1 door  1.95 1.0 0.0  2.05 1.9"));
    match &err {
        Error::MissingField {
            line,
            kind,
            field,
            expected,
            found,
            ..
        } => {
            assert_eq!((*line, *kind, *field), (9, RecordKind::Portal, "zhi"));
            assert_eq!((*expected, *found), (10, 9));
        }
        other => panic!("{other:?}"),
    }
    assert_names(&err, 9);
}

#[test]
fn bad_version_line() {
    for line in ["PLY 1.1", "ASCII", "ASCII 1.1 extra", "ascii 1.1"] {
        let err = parse(&with_line(1, line));
        assert!(
            matches!(&err, Error::BadVersion { line: 1, found, .. } if found == line),
            "{err:?}"
        );
        assert_names(&err, 1);
    }
    // Another version is read in 1.1's layout, as the official reader reads it, with a warning.
    let read = HouseFile::parse_with_warnings(&with_line(1, "ASCII 2.0"), Path::new(FILE)).unwrap();
    assert_eq!(read.value.version, "2.0");
    assert!(
        matches!(
            read.warnings.as_slice(),
            [w] if w.line == 1 && matches!(&w.kind, WarningKind::OtherVersion { found } if found == "2.0")
        ),
        "{:?}",
        read.warnings
    );
    assert!(read.value.write().starts_with("ASCII 2.0\n"));
}

#[test]
fn not_utf8() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.house");
    let mut bytes = GOLDEN.as_bytes().to_vec();
    let at = GOLDEN.find("pano_a").unwrap();
    bytes[at] = 0xff;
    std::fs::write(&path, bytes).unwrap();
    let err = HouseFile::read(&path).unwrap_err();
    assert!(matches!(err, Error::NotUtf8 { line: 28, .. }), "{err:?}");
    let err = HouseFile::read(dir.path().join("missing.house")).unwrap_err();
    assert!(matches!(err, Error::Io { .. }), "{err:?}");
}

#[test]
fn records_built_in_memory_are_checked_before_conversion() {
    let mut hf = HouseFile::parse(GOLDEN, Path::new(FILE)).unwrap();
    hf.regions[3].level_index = 5;
    let err = hf.to_house().unwrap_err();
    // Line 8 is where `write` puts the fourth R record.
    assert!(
        matches!(err, Error::MissingLevel { line: 8, .. }),
        "{err:?}"
    );
    assert!(err.to_string().starts_with("<house records>:8:"), "{err}");

    let mut hf = HouseFile::parse(GOLDEN, Path::new(FILE)).unwrap();
    hf.objects.pop();
    let err = hf.to_house().unwrap_err();
    assert!(
        matches!(err, Error::CountMismatch { line: 2, .. }),
        "{err:?}"
    );
    hf.sync_counts();
    // Segment 1 still points at object 1, which exists; the house converts.
    assert_eq!(hf.to_house().unwrap().objects.len(), 2);
}

#[test]
fn every_prefix_and_every_line_deleted_gives_an_error_not_a_panic() {
    for n in 0..GOLDEN.len() {
        if GOLDEN.is_char_boundary(n) {
            let _ = HouseFile::parse(&GOLDEN[..n], Path::new(FILE));
        }
    }
    let lines: Vec<&str> = GOLDEN.lines().collect();
    for skip in 0..lines.len() {
        let text: Vec<&str> = lines
            .iter()
            .enumerate()
            .filter(|&(i, _)| i != skip)
            .map(|(_, l)| *l)
            .collect();
        assert!(
            HouseFile::parse(&text.join("\n"), Path::new(FILE)).is_err(),
            "line {skip}"
        );
    }
}
