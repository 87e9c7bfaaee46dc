//! The `.house` files and region meshes as Matterport3D releases them, read as the official
//! reader and the loaders used on them read them: the fixture scan `fixtureMP3D`
//! (`tests/data/mp3d/`, made by `make_fixture.py` from the documented conventions) and variants
//! of its text, each with the warning it gives.

#![allow(clippy::unwrap_used)]

use std::path::{Path, PathBuf};

use scenes::house::HouseFile;
use scenes::ply::read_region_mesh;
use scenes::{Dataset, FloorId, Mpcat40, RegionLabel, Warning, WarningKind};

const FIXTURE: &str = include_str!("data/mp3d/fixtureMP3D/house_segmentations/fixtureMP3D.house");
const FILE: &str = "fixtureMP3D.house";

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/mp3d")
}

/// The fixture's text with line `n` (1-based) replaced.
fn with_line(n: usize, line: &str) -> String {
    let mut lines: Vec<&str> = FIXTURE.lines().collect();
    lines[n - 1] = line;
    lines.join("\n") + "\n"
}

/// The house and its warnings from `text`, as the dataset reads a file.
fn read(text: &str) -> (scenes::House, Vec<Warning>) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(FILE);
    std::fs::write(&path, text).unwrap();
    let loaded = scenes::dataset::load_house_file_with_warnings(&path).unwrap();
    (loaded.value, loaded.warnings)
}

/// Each warning's line and kind, areas rounded to the centimetre square.
fn kinds(warnings: &[Warning]) -> Vec<(usize, WarningKind)> {
    let round = |(s, a): (usize, f64)| (s, (a * 1e4).round() / 1e4);
    warnings
        .iter()
        .map(|w| {
            let kind = match &w.kind {
                WarningKind::SeveralFloors {
                    region,
                    kept,
                    left_out,
                } => WarningKind::SeveralFloors {
                    region: *region,
                    kept: round(*kept),
                    left_out: left_out.iter().copied().map(round).collect(),
                },
                other => other.clone(),
            };
            (w.line, kind)
        })
        .collect()
}

#[test]
fn the_fixture_scan_reads_in_the_released_conventions() {
    let dataset = Dataset::open(root()).unwrap();
    let ids: Vec<&str> = dataset.scans().iter().map(|s| s.id.as_str()).collect();
    assert_eq!(ids, ["fixtureMP3D"]);
    let loaded = dataset.load_house_with_warnings("fixtureMP3D").unwrap();
    let house = &loaded.value;

    // Floor surfaces labelled `F` make footprints: every room on level 0 has its area.
    let summary: Vec<(usize, usize, RegionLabel, f64)> = house
        .regions
        .iter()
        .map(|r| {
            (
                r.index,
                r.level,
                r.label,
                (r.area_m2() * 100.0).round() / 100.0,
            )
        })
        .collect();
    assert_eq!(
        summary,
        [
            (0, 0, RegionLabel::Hallway, 16.0),
            (1, 0, RegionLabel::Kitchen, 12.92),
            (2, 0, RegionLabel::Bedroom, 15.2),
        ]
    );
    // The hallway's polygon is written clockwise: it is made counter-clockwise.
    assert_eq!(
        house.regions[0].footprint,
        [[4.0, 0.0], [4.0, 4.0], [0.0, 4.0], [0.0, 0.0]]
    );
    // The bedroom's height of 0 is filled in from its box.
    assert_eq!(house.regions[2].height_m, 2.5);
    assert_eq!(house.regions[0].height_m, 2.5);

    // The two inner doors; the second's span, written from its high end, is a box.
    assert_eq!(house.portals.len(), 2);
    assert_eq!(house.portals[1].regions, [1, 2]);
    assert_eq!(house.portals[1].bbox.min, [8.0, 1.5, 0.0]);
    assert_eq!(house.portals[1].bbox.max, [8.2, 2.5, 2.1]);
    assert!((house.portals[1].width_m() - 1.0).abs() < 1e-12);

    // Objects: the one in the junk region and the one in no region are left out; the one
    // with no category is kept without one.
    assert_eq!(house.objects.len(), 15);
    assert!(house.objects.iter().all(|o| o.region <= 2));
    assert!(house.objects[14].category.is_none());
    let bed = house.objects[13].category.as_ref().unwrap();
    assert_eq!((bed.mapping_index, bed.mpcat40), (10, Mpcat40::Bed));
    assert_eq!(house.categories[4].name, "kitchen cabinet");

    // Level 1 has no region: its empty box stays, and it is no floor.
    assert_eq!(house.levels.len(), 2);
    assert_eq!(
        dataset.floors().unwrap(),
        [FloorId {
            scan_id: "fixtureMP3D".into(),
            level: 0
        }]
    );

    let warnings = kinds(&loaded.warnings);
    assert_eq!(
        warnings,
        [
            (
                4,
                WarningKind::EmptyLevelBox {
                    level: 1,
                    filled: false
                }
            ),
            (
                6,
                WarningKind::SeveralFloors {
                    region: 1,
                    kept: (1, 12.92),
                    left_out: vec![(2, 2.28)],
                }
            ),
            (
                7,
                WarningKind::HeightFilled {
                    region: 2,
                    found: 0.0,
                    used: 2.5
                }
            ),
            (
                8,
                WarningKind::RegionOnNoLevel {
                    region: 3,
                    objects: 1,
                    portals: 1
                }
            ),
            (
                11,
                WarningKind::PortalOutsideRegions {
                    portal: 2,
                    regions: [0, -1]
                }
            ),
            (68, WarningKind::ObjectInNoRegion { object: 16 }),
        ],
        "{:#?}",
        loaded.warnings
    );
    // Each names the file and the line.
    let file = root().join("fixtureMP3D/house_segmentations/fixtureMP3D.house");
    assert!(
        loaded.warnings[1].to_string().starts_with(&format!(
            "{}:6: R (region) record: region 1 has 2 floor polygons",
            file.display()
        )),
        "{}",
        loaded.warnings[1]
    );
}

#[test]
fn a_floor_gives_its_meshes_with_mpcat40_face_categories() {
    let dataset = Dataset::open(root()).unwrap();
    let id = FloorId {
        scan_id: "fixtureMP3D".into(),
        level: 0,
    };
    let loaded = dataset.load_floor_with_warnings(&id).unwrap();
    assert_eq!(loaded.warnings.len(), 6);
    let floor = loaded.value;
    assert_eq!(floor.door_graph().component(0), [0, 1, 2]);
    let path = root().join("fixtureMP3D/region_segmentations/region1.ply");
    let raw = read_region_mesh(&path).unwrap();
    let mesh = floor.region_mesh(1).unwrap();
    assert_eq!(raw.faces.len(), mesh.faces.len());
    // The file names raw categories (floor 4, ceiling 3, chair 7, ...); the floor's C records
    // map them to mpcat40 (floor 2, ceiling 17, chair 3).
    let pairs: std::collections::BTreeSet<(i32, i32)> = raw
        .faces
        .iter()
        .zip(&mesh.faces)
        .map(|(a, b)| (a.category_id, b.category_id))
        .collect();
    let want = [
        (1, Mpcat40::Wall),
        (3, Mpcat40::Ceiling),
        (4, Mpcat40::Floor),
        (7, Mpcat40::Chair),
        (8, Mpcat40::Table),
        (11, Mpcat40::Cabinet),
    ]
    .map(|(raw, m)| (raw, m.index() as i32));
    assert_eq!(pairs.into_iter().collect::<Vec<_>>(), want);
    // Everything else is the file's.
    for (a, b) in raw.faces.iter().zip(&mesh.faces) {
        assert_eq!(
            (a.vertices, a.material_id, a.segment_id),
            (b.vertices, b.material_id, b.segment_id)
        );
    }
    assert_eq!(raw.vertices, mesh.vertices);
}

#[test]
fn the_fixture_writes_back_to_the_same_records() {
    let hf = HouseFile::parse(FIXTURE, Path::new(FILE)).unwrap();
    let again = HouseFile::parse(&hf.write(), Path::new("written.house")).unwrap();
    assert_eq!(again, hf);
    // Its house writes as records that read back to it (region 3 was left out; it had the last
    // index, so nothing is renumbered).
    let house = hf.to_house().unwrap();
    let back = HouseFile::from_house(&house).to_house().unwrap();
    assert_eq!(back.regions, house.regions);
    assert_eq!(back.portals, house.portals);
    assert_eq!(back.objects.len(), house.objects.len());
}

#[test]
fn a_region_left_out_renumbers_the_rest_when_written() {
    // The kitchen on no level: it goes with its objects and both doors.
    let (house, warnings) = read(&with_line(
        6,
        "R  1  -1  0 0  k  6.1 2 0  4.2 0 0 8 4 2.5  2.5  0 0 0 0",
    ));
    assert!(warnings.iter().any(|w| w.line == 6
        && w.kind
            == WarningKind::RegionOnNoLevel {
                region: 1,
                objects: 6,
                portals: 3
            }));
    assert_eq!(
        house.regions.iter().map(|r| r.index).collect::<Vec<_>>(),
        [0, 2]
    );
    assert!(house.portals.is_empty());
    let back = HouseFile::from_house(&house).to_house().unwrap();
    assert_eq!(
        back.regions
            .iter()
            .map(|r| (r.index, r.label))
            .collect::<Vec<_>>(),
        [(0, RegionLabel::Hallway), (1, RegionLabel::Bedroom)]
    );
    assert_eq!(back.objects.len(), house.objects.len());
    assert!(back.objects.iter().all(|o| o.region <= 1));
}

#[test]
fn surfaces_are_floors_by_label_or_by_facing_up() {
    // The hallway's floor labelled `floor` (this crate's writer), `f` and `Floor`: floors.
    for label in ["floor", "f", "Floor"] {
        let (house, warnings) = read(&with_line(
            13,
            &format!("S  0  0  0  {label}  2 2 0  0 0 1  0 0 0 4 4 0  0 0 0 0 0"),
        ));
        assert_eq!(house.regions[0].area_m2(), 16.0, "{label}");
        assert!(
            warnings.iter().all(|w| w.line != 13),
            "{label}: {warnings:?}"
        );
    }
    // Labelled otherwise but facing up: a floor, as the official reader takes it.
    let (house, warnings) = read(&with_line(
        13,
        "S  0  0  0  -  2 2 0  0 0 1  0 0 0 4 4 0  0 0 0 0 0",
    ));
    assert_eq!(house.regions[0].area_m2(), 16.0);
    assert!(kinds(&warnings).contains(&(
        13,
        WarningKind::FloorByNormal {
            surface: 0,
            label: "-".into()
        }
    )));
    // Labelled otherwise and facing sideways: no floor, so the hallway has no footprint.
    let (house, warnings) = read(&with_line(
        13,
        "S  0  0  0  W  2 0 1.25  0 1 0  0 0 0 4 0 2.5  0 0 0 0 0",
    ));
    assert_eq!(house.regions[0].area_m2(), 0.0);
    let k = kinds(&warnings);
    assert!(k.contains(&(
        13,
        WarningKind::SurfaceNotFloor {
            surface: 0,
            label: "W".into(),
            normal_z: 0.0
        }
    )));
    assert!(
        k.contains(&(5, WarningKind::NoFloor { region: 0 })),
        "{k:?}"
    );
}

#[test]
fn vertices_and_surfaces_in_nothing_and_short_polygons_are_left_out() {
    // The hallway's fourth vertex in no surface: its floor has three vertices left.
    let (house, warnings) = read(&with_line(21, "V  3  -1  F  4 0 0  0 0 1  0 0 0"));
    assert_eq!(house.regions[0].footprint.len(), 3);
    assert!(kinds(&warnings).contains(&(21, WarningKind::VertexInNoSurface { vertex: 3 })));
    // Two of them in no surface: too few for a polygon.
    let text = with_line(21, "V  3  -1  F  4 0 0  0 0 1  0 0 0");
    let text: String = text.replacen("V  2  0  F", "V  2  -1  F", 1);
    let (house, warnings) = read(&text);
    assert!(house.regions[0].footprint.is_empty());
    assert!(kinds(&warnings).contains(&(
        13,
        WarningKind::FloorTooFewVertices {
            surface: 0,
            region: 0,
            vertices: 2
        }
    )));
    // The bedroom's floor surface in no region.
    let (house, warnings) = read(&with_line(
        16,
        "S  3  -1  0  F  10.1 2 0  0 0 1  8.2 0 0 12 4 0  0 0 0 0 0",
    ));
    assert!(house.regions[2].footprint.is_empty());
    assert!(kinds(&warnings).contains(&(16, WarningKind::SurfaceInNoRegion { surface: 3 })));
}

#[test]
fn unknown_labels_and_mpcat40_indices_are_read_with_warnings() {
    let text = with_line(5, "R  0  0  0 0  Q  2 2 0  0 0 0 4 4 2.5  2.5  0 0 0 0");
    let text = text
        .replacen("C  7  10  bed  11  bed", "C  7  10  bed  99  bed", 1)
        .replacen("C  8  42  shelf  31  shelving", "C  8  42  shelf  -1  -", 1)
        .replacen("C  5  8  table  5  table", "C  5  8  table  5  desk", 1);
    let (house, warnings) = read(&text);
    assert_eq!(house.regions[0].label, RegionLabel::NoLabel);
    assert_eq!(house.categories[7].mpcat40, Mpcat40::Bed);
    assert_eq!(house.categories[8].mpcat40, Mpcat40::Unlabeled);
    assert_eq!(house.categories[5].mpcat40, Mpcat40::Table);
    let k = kinds(&warnings);
    for want in [
        (
            5,
            WarningKind::UnknownRegionLabel {
                region: 0,
                code: "Q".into(),
            },
        ),
        (
            48,
            WarningKind::Mpcat40NameMismatch {
                category: 5,
                index: 5,
                name: "desk".into(),
                expected: "table",
            },
        ),
        (
            50,
            WarningKind::UnknownMpcat40 {
                category: 7,
                index: 99,
                name: "bed".into(),
                used: "bed",
            },
        ),
        (
            51,
            WarningKind::UnknownMpcat40 {
                category: 8,
                index: -1,
                name: "-".into(),
                used: "unlabeled",
            },
        ),
    ] {
        assert!(k.contains(&want), "{want:?} not in {k:?}");
    }
}

#[test]
fn own_indices_are_positions_and_lines_after_the_records_are_not_read() {
    // The kitchen numbered 7 in its own record: the position (1) is its index, as the portals
    // and objects that refer to it mean.
    let text = with_line(6, "R  7  0  0 0  k  6.1 2 0  4.2 0 0 8 4 2.5  2.5  0 0 0 0")
        + "X  trailing garbage\n";
    let (house, warnings) = read(&text);
    assert_eq!(house.regions[1].index, 1);
    assert_eq!(house.regions[1].label, RegionLabel::Kitchen);
    let k = kinds(&warnings);
    assert!(k.contains(&(
        6,
        WarningKind::IndexNotPosition {
            kind: scenes::house::RecordKind::Region,
            field: "region_index",
            position: 1,
            found: 7
        }
    )));
    assert!(k.contains(&(86, WarningKind::LinesAfterLastRecord { lines: 1 })));
}

#[test]
fn version_1_0_files_read_in_their_own_header_layout() {
    // Version 1.0's header counts images, panoramas, vertices, surfaces, regions and levels,
    // then the box and eight zeros; its R records hold 0 for the height.
    let text = "ASCII 1.0\n\
        H  -  -  0 0 4 1 1 1  0 0 0 3 2 2.5  0 0 0 0 0 0 0 0\n\
        L  0  1  -  1.5 1 0  0 0 0 3 2 2.5  0 0 0 0 0\n\
        R  0 0  0 1  b  1.5 1 0  0 0 0 3 2 2.5  0 0 0 0 0\n\
        S  0 0  4  F  1.5 1 0  0 0 1  0 0 0 3 2 0  0 0 0 0 0\n\
        V  0 0  F  0 0 0  0 0 1  0 0 0\n\
        V  1 0  F  3 0 0  0 0 1  0 0 0\n\
        V  2 0  F  3 2 0  0 0 1  0 0 0\n\
        V  3 0  F  0 2 0  0 0 1  0 0 0\n";
    let loaded = HouseFile::parse_with_warnings(text, Path::new("old.house")).unwrap();
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
    let hf = loaded.value;
    assert_eq!(hf.version, "1.0");
    assert_eq!((hf.header.num_regions, hf.header.num_portals), (1, 0));
    assert_eq!(hf.header.trailing.len(), 8);
    let written = hf.write();
    assert!(written.starts_with("ASCII 1.0\nH - - 0 0 4 1 1 1 0 0 0 3 2 2.5 0 0 0 0 0 0 0 0\n"));
    assert_eq!(
        HouseFile::parse(&written, Path::new("w.house")).unwrap(),
        hf
    );
    let house = hf.to_house_with_warnings().unwrap();
    assert_eq!(house.value.regions[0].area_m2(), 6.0);
    assert_eq!(house.value.regions[0].height_m, 2.5);
    assert!(matches!(
        house.warnings.as_slice(),
        [w] if matches!(w.kind, WarningKind::HeightFilled { region: 0, .. })
    ));
}

#[test]
fn a_level_with_an_empty_box_and_regions_is_filled_in_from_them() {
    let (house, warnings) = read(&with_line(
        3,
        "L  0  3  -  6 2 0  3.40282e+38 3.40282e+38 3.40282e+38 -3.40282e+38 -3.40282e+38 -3.40282e+38  0 0 0 0 0",
    ));
    assert_eq!(house.levels[0].bbox.min, [0.0, 0.0, 0.0]);
    assert_eq!(house.levels[0].bbox.max, [12.0, 4.0, 2.5]);
    assert!(kinds(&warnings).contains(&(
        3,
        WarningKind::EmptyLevelBox {
            level: 0,
            filled: true
        }
    )));
}
