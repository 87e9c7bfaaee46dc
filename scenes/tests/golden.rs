//! The hand-written golden `.house` file (every record type, two levels, panoramas and images,
//! `-` nulls, `#` in a category name, a trailing extra field) read to exact values and written
//! back.

#![allow(clippy::unwrap_used)]

use std::path::Path;

use scenes::house::{HouseFile, RecordKind};
use scenes::{Mpcat40, RegionLabel};

const GOLDEN: &str = include_str!("data/golden.house");

fn golden() -> HouseFile {
    HouseFile::parse(GOLDEN, Path::new("golden.house")).expect("the golden file parses")
}

#[test]
fn header_and_counts() {
    let hf = golden();
    let h = &hf.header;
    assert_eq!(h.name, "golden1");
    assert_eq!(h.label, "-");
    assert_eq!(
        [
            h.num_images,
            h.num_panoramas,
            h.num_vertices,
            h.num_surfaces,
            h.num_segments,
            h.num_objects,
            h.num_categories,
            h.num_regions,
            h.num_portals,
            h.num_levels
        ],
        [2, 2, 13, 4, 3, 3, 3, 4, 2, 2]
    );
    assert_eq!(h.bbox.min, [0.0, 0.0, 0.0]);
    assert_eq!(h.bbox.max, [4.0, 3.0, 5.5]);
    assert_eq!(h.reserved, ["0", "0", "0", "0", "0"].map(String::from));
    assert_eq!(h.trailing, vec!["0"; 5]);
    for kind in RecordKind::BODY {
        assert_eq!(h.count(kind), hf.len_of(kind), "{kind}");
    }
}

#[test]
fn every_record_kind_reads_to_exact_values() {
    let hf = golden();

    let l1 = &hf.levels[1];
    assert_eq!((l1.level_index, l1.num_regions), (1, 2));
    assert_eq!(l1.label, "upstairs");
    assert_eq!(l1.position, [1.0, 1.5, 3.0]);
    assert_eq!(l1.bbox.max, [2.0, 3.0, 5.5]);

    let r1 = &hf.regions[1];
    assert_eq!((r1.region_index, r1.level_index), (1, 0));
    assert_eq!(r1.label, "k");
    assert_eq!(r1.reserved, ["0", "0"].map(String::from));
    assert_eq!(r1.bbox.min, [2.0, 0.0, 0.04]);
    assert_eq!(r1.height, 2.45);
    assert_eq!(r1.trailing.len(), 4);
    assert_eq!(hf.regions[2].label, "-");

    let p0 = &hf.portals[0];
    assert_eq!(
        (p0.portal_index, p0.region0_index, p0.region1_index),
        (0, 0, 1)
    );
    assert_eq!(p0.label, "door");
    assert_eq!(p0.bbox.min, [1.95, 1.0, 0.0]);
    assert_eq!(hf.portals[1].label, "-");

    let s2 = &hf.surfaces[2];
    assert_eq!((s2.surface_index, s2.region_index), (2, 1));
    assert_eq!(s2.label, "wall");
    assert_eq!(s2.normal, [0.0, 1.0, 0.0]);
    assert_eq!(hf.surfaces[3].label, "Floor");

    let v7 = &hf.vertices[7];
    assert_eq!((v7.vertex_index, v7.surface_index), (7, 1));
    assert_eq!(v7.position, [2.0, 3.0, 0.05]);
    assert_eq!(v7.trailing, ["0", "0", "0", "7"].map(String::from));

    let pa = &hf.panoramas[0];
    assert_eq!(
        (pa.name.as_str(), pa.panorama_index, pa.region_index),
        ("pano_a", 0, 0)
    );
    assert_eq!(pa.position, [1.0, 1.5, 1.5]);
    let pb = &hf.panoramas[1];
    assert_eq!(
        (pb.name.as_str(), pb.panorama_index, pb.region_index),
        ("-", 1, -1)
    );

    let i1 = &hf.images[1];
    assert_eq!((i1.image_index, i1.panorama_index), (1, 1));
    assert_eq!(i1.name, "img_b_i1_2.jpg");
    assert_eq!((i1.camera_index, i1.yaw_index), (1, 2));
    assert_eq!(
        i1.extrinsics,
        [
            0.0, -1.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.5, 0.0, 0.0, 1.0, 4.5, 0.0, 0.0, 0.0, 1.0
        ]
    );
    assert_eq!(
        i1.intrinsics,
        [1076.5, 0.0, 630.1, 0.0, 1077.2, 521.9, 0.0, 0.0, 1.0]
    );
    assert_eq!((i1.width, i1.height), (1280, 1024));
    assert_eq!(i1.position, [1.0, 1.5, 4.5]);

    let c1 = &hf.categories[1];
    assert_eq!((c1.category_index, c1.category_mapping_index), (1, 40));
    assert_eq!(c1.category_mapping_name, "kitchen#cabinet");
    assert_eq!((c1.mpcat40_index, c1.mpcat40_name.as_str()), (7, "cabinet"));
    assert_eq!(hf.categories[2].category_mapping_index, -1);

    let o1 = &hf.objects[1];
    assert_eq!(
        (o1.object_index, o1.region_index, o1.category_index),
        (1, 1, 1)
    );
    assert_eq!(o1.axis0, [0.0, 1.0, 0.0]);
    assert_eq!(o1.axis1, [-1.0, 0.0, 0.0]);
    assert_eq!(o1.radii, [0.6, 0.2, 0.5]);
    assert_eq!(o1.trailing.len(), 8);
    assert_eq!(hf.objects[2].category_index, -1);

    let e2 = &hf.segments[2];
    assert_eq!((e2.segment_index, e2.object_index, e2.id), (2, -1, 23));
    assert_eq!(e2.area, 0.1);
    assert_eq!(e2.bbox.max, [1.1, 1.1, 3.6]);
}

#[test]
fn domain_model_of_the_golden_house() {
    let house = golden().to_house().unwrap();
    assert_eq!(house.scan_id, "golden1");
    assert_eq!(house.levels.len(), 2);
    assert_eq!(house.levels[0].label, "-");

    let labels: Vec<RegionLabel> = house.regions.iter().map(|r| r.label).collect();
    assert_eq!(
        labels,
        [
            RegionLabel::Bedroom,
            RegionLabel::Kitchen,
            RegionLabel::NoLabel,
            RegionLabel::Hallway
        ]
    );

    // Region 0's floor is written clockwise: it is reversed to counter-clockwise.
    let r0 = &house.regions[0];
    assert_eq!(
        r0.footprint,
        vec![[2.0, 0.0], [2.0, 3.0], [0.0, 3.0], [0.0, 0.0]]
    );
    assert_eq!(r0.floor_z, 0.0);
    assert!((r0.area_m2() - 6.0).abs() < 1e-12);
    assert!(r0.contains_xy([1.0, 1.0]));
    assert!(!r0.contains_xy([3.0, 1.0]));

    // Region 1: the wall surface's vertices are not part of the footprint; floor_z is the
    // lowest floor vertex.
    let r1 = &house.regions[1];
    assert_eq!(
        r1.footprint,
        vec![[2.0, 0.0], [4.0, 0.0], [4.0, 3.0], [2.0, 3.0]]
    );
    assert_eq!(r1.floor_z, 0.04);
    assert_eq!(r1.height_m, 2.45);

    // Region 2's floor surface is labelled `Floor`.
    let r2 = &house.regions[2];
    assert_eq!(r2.footprint, vec![[0.0, 0.0], [2.0, 0.0], [1.0, 3.0]]);
    assert_eq!(r2.floor_z, 3.0);
    assert!((r2.area_m2() - 3.0).abs() < 1e-12);

    // Region 3 has no floor surface: no footprint, floor_z from its box.
    let r3 = &house.regions[3];
    assert!(r3.footprint.is_empty());
    assert_eq!(r3.floor_z, 3.1);
    assert_eq!(r3.area_m2(), 0.0);

    assert_eq!(house.categories.len(), 3);
    assert_eq!(house.categories[1].name, "kitchen cabinet");
    assert_eq!(house.categories[1].mpcat40, Mpcat40::Cabinet);
    assert_eq!(house.categories[2].mpcat40, Mpcat40::Unlabeled);

    assert_eq!(
        house.objects[0].category.as_ref().unwrap().mpcat40,
        Mpcat40::Chair
    );
    assert_eq!(house.objects[1].region, 1);
    assert_eq!(house.objects[1].obb.axis2(), [0.0, 0.0, 1.0]);
    assert!(house.objects[2].category.is_none());

    let f0 = house.floor(0).unwrap();
    let f1 = house.floor(1).unwrap();
    assert_eq!(
        f0.regions.iter().map(|r| r.index).collect::<Vec<_>>(),
        [0, 1]
    );
    assert_eq!(
        f1.regions.iter().map(|r| r.index).collect::<Vec<_>>(),
        [2, 3]
    );
    assert_eq!(f0.portals.len(), 1);
    assert!((f0.portals[0].width_m() - 0.9).abs() < 1e-12);
    assert!((f1.portals[0].width_m() - 0.8).abs() < 1e-12);
    assert_eq!(f0.objects.len(), 2);
    assert_eq!(f1.objects.len(), 1);
    assert_eq!(f0.door_graph().neighbours[&0], vec![(1, 0)]);
    assert_eq!(f1.door_graph().neighbours[&3], vec![(2, 1)]);
    assert_eq!(f1.region(3).unwrap().label, RegionLabel::Hallway);
    assert!(f1.region(0).is_none());
}

#[test]
fn golden_round_trips_through_the_writer() {
    let hf = golden();
    let text = hf.write();
    assert!(text.starts_with(
        "ASCII 1.1\nH golden1 - 2 2 13 4 3 3 3 4 2 2 0 0 0 0 0 0 0 0 4 3 5.5 0 0 0 0 0\n"
    ));
    assert!(
        text.contains("\nV 7 1 - 2 3 0.05 0 0 1 0 0 0 7\n"),
        "{text}"
    );
    assert!(text.contains("\nC 1 40 kitchen#cabinet 7 cabinet 0 0 0 0 0\n"));
    assert_eq!(text.lines().count(), 40);
    let again = HouseFile::parse(&text, Path::new("written.house")).unwrap();
    assert_eq!(again, hf);
    assert_eq!(again.write(), text);
}

#[test]
fn golden_reads_from_disk_and_writes_atomically() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("g.house");
    golden().write_to(&path).unwrap();
    assert_eq!(HouseFile::read(&path).unwrap(), golden());
    // Only the finished file is left: no temporary file beside it.
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, vec![std::ffi::OsString::from("g.house")]);
}

#[test]
fn crlf_and_blank_lines_are_tolerated() {
    let text = GOLDEN.replace('\n', "\r\n\r\n");
    let hf = HouseFile::parse(&text, Path::new("crlf.house")).unwrap();
    assert_eq!(hf, golden());
}
