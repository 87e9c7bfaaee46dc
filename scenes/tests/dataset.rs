//! Datasets on disk: the official and the unzipped download layouts, a single scan folder,
//! scans written atomically, floors listed and loaded, meshes read only when asked for.

#![allow(clippy::unwrap_used)]

use std::collections::BTreeMap;
use std::path::Path;

use scenes::dataset::{Dataset, FloorId, write_scan};
use scenes::house::HouseFile;
use scenes::ply::{PlyEncoding, write_region_mesh};
use scenes::{Error, House, MeshFace, MeshVertex, RegionMesh};

const GOLDEN: &str = include_str!("data/golden.house");

fn golden_house() -> House {
    HouseFile::parse(GOLDEN, Path::new("golden.house"))
        .and_then(|f| f.to_house())
        .expect("the golden file converts")
}

fn triangle(z: f32) -> RegionMesh {
    let v = |x: f32, y: f32| MeshVertex {
        position: [x, y, z],
        normal: [0.0, 0.0, 1.0],
        texcoord: [x, y],
        color: [90, 90, 90],
    };
    RegionMesh {
        vertices: vec![v(0.0, 0.0), v(1.0, 0.0), v(0.0, 1.0)],
        faces: vec![MeshFace {
            vertices: [0, 1, 2],
            material_id: 0,
            segment_id: -1,
            category_id: 2,
        }],
    }
}

fn hidden_entries(root: &Path) -> Vec<String> {
    std::fs::read_dir(root)
        .expect("the root lists")
        .map(|e| {
            e.expect("an entry")
                .file_name()
                .to_string_lossy()
                .into_owned()
        })
        .filter(|n| n.starts_with('.'))
        .collect()
}

#[test]
fn written_scan_opens_in_the_official_layout() {
    let root = tempfile::tempdir().unwrap();
    let house = golden_house();
    let meshes = BTreeMap::from([(0, triangle(0.0)), (2, triangle(3.0))]);
    let dir = write_scan(root.path(), &house, &meshes).unwrap();
    assert_eq!(dir, root.path().join("golden1"));
    assert!(dir.join("house_segmentations/golden1.house").is_file());
    assert!(dir.join("region_segmentations/region0.ply").is_file());
    assert!(dir.join("region_segmentations/region2.ply").is_file());
    assert!(hidden_entries(root.path()).is_empty());

    let ds = Dataset::open(root.path()).unwrap();
    assert_eq!(ds.scans().len(), 1);
    assert_eq!(ds.scans()[0].id, "golden1");
    let loaded = ds.load_house("golden1").unwrap();
    let mut expected = house.clone();
    expected.region_dir = Some(dir.join("region_segmentations"));
    assert_eq!(loaded, expected);

    let floors = ds.floors().unwrap();
    assert_eq!(
        floors,
        vec![
            FloorId {
                scan_id: "golden1".into(),
                level: 0
            },
            FloorId {
                scan_id: "golden1".into(),
                level: 1
            }
        ]
    );
    let f0 = ds.load_floor(&floors[0]).unwrap();
    assert_eq!(f0.regions.len(), 2);
    assert_eq!(f0.region_mesh(0).unwrap(), triangle(0.0));
    match f0.region_mesh(1) {
        Err(Error::MissingMesh { path, region: 1 }) => {
            assert!(
                path.ends_with("golden1/region_segmentations/region1.ply"),
                "{path:?}"
            );
        }
        other => panic!("{other:?}"),
    }
    let err = f0.region_mesh(1).unwrap_err().to_string();
    assert!(err.contains("region1.ply"), "{err}");
    let f1 = ds.load_floor(&floors[1]).unwrap();
    assert_eq!(f1.region_mesh(2).unwrap(), triangle(3.0));
    assert!(matches!(
        ds.load_floor(&FloorId {
            scan_id: "golden1".into(),
            level: 9
        }),
        Err(Error::NoSuchLevel { level: 9, .. })
    ));
    assert!(matches!(
        ds.load_house("nope"),
        Err(Error::UnknownScan { .. })
    ));
}

#[test]
fn meshes_are_read_lazily() {
    let root = tempfile::tempdir().unwrap();
    let dir = write_scan(
        root.path(),
        &golden_house(),
        &BTreeMap::from([(0, triangle(0.0))]),
    )
    .unwrap();
    // A corrupt mesh does not stop the dataset from opening or the floor from loading.
    std::fs::write(dir.join("region_segmentations/region0.ply"), b"not a ply").unwrap();
    let ds = Dataset::open(root.path()).unwrap();
    let floor = ds
        .load_floor(&FloorId {
            scan_id: "golden1".into(),
            level: 0,
        })
        .unwrap();
    assert!(matches!(floor.region_mesh(0), Err(Error::Ply { .. })));
}

#[test]
fn download_layout_and_single_scan_roots() {
    let root = tempfile::tempdir().unwrap();
    // <root>/<scan>/<scan>/house_segmentations/<scan>.house, as the download unzips.
    let mut a = golden_house();
    a.scan_id = "scanA".into();
    write_scan(&root.path().join("scanA"), &a, &BTreeMap::new()).unwrap();
    // <root>/<scan>/house_segmentations/<scan>.house, the official layout.
    let mut b = golden_house();
    b.scan_id = "scanB".into();
    let b_dir = write_scan(root.path(), &b, &BTreeMap::from([(3, triangle(3.1))])).unwrap();
    // Folders that are not scans are ignored.
    std::fs::create_dir_all(root.path().join("notes/house_segmentations")).unwrap();

    let ds = Dataset::open(root.path()).unwrap();
    let ids: Vec<&str> = ds.scans().iter().map(|s| s.id.as_str()).collect();
    assert_eq!(ids, ["scanA", "scanB"]);
    assert_eq!(ds.scans()[0].dir, root.path().join("scanA/scanA"));
    assert_eq!(ds.load_house("scanA").unwrap().regions.len(), 4);
    assert_eq!(ds.floors().unwrap().len(), 4);

    // A root that is itself one scan folder, in either layout.
    let single = Dataset::open(&b_dir).unwrap();
    assert_eq!(single.scans()[0].id, "scanB");
    let f = single
        .load_floor(&FloorId {
            scan_id: "scanB".into(),
            level: 1,
        })
        .unwrap();
    assert_eq!(f.region_mesh(3).unwrap(), triangle(3.1));
    let outer = Dataset::open(root.path().join("scanA")).unwrap();
    assert_eq!(outer.scans()[0].dir, root.path().join("scanA/scanA"));
}

#[test]
fn rewriting_a_scan_replaces_it() {
    let root = tempfile::tempdir().unwrap();
    let mut house = golden_house();
    write_scan(
        root.path(),
        &house,
        &BTreeMap::from([(0, triangle(0.0)), (1, triangle(0.0))]),
    )
    .unwrap();
    house.regions[0].height_m = 3.3;
    let dir = write_scan(root.path(), &house, &BTreeMap::from([(0, triangle(0.5))])).unwrap();
    assert!(!dir.join("region_segmentations/region1.ply").exists());
    assert!(hidden_entries(root.path()).is_empty());
    let ds = Dataset::open(root.path()).unwrap();
    assert_eq!(ds.load_house("golden1").unwrap().regions[0].height_m, 3.3);
    let mesh = scenes::ply::read_region_mesh(dir.join("region_segmentations/region0.ply")).unwrap();
    assert_eq!(mesh, triangle(0.5));
}

#[test]
fn bad_scan_ids_and_empty_roots() {
    let root = tempfile::tempdir().unwrap();
    for id in ["", ".", "..", "a/b", ".hidden", "two words"] {
        let mut house = golden_house();
        house.scan_id = id.into();
        assert!(
            matches!(
                write_scan(root.path(), &house, &BTreeMap::new()),
                Err(Error::InvalidScanId { .. })
            ),
            "{id:?}"
        );
    }
    assert!(matches!(
        Dataset::open(root.path()),
        Err(Error::NoScans { .. })
    ));
    assert!(matches!(
        Dataset::open(root.path().join("missing")),
        Err(Error::Io { .. })
    ));
}

#[test]
fn a_house_file_alone_finds_its_meshes() {
    let root = tempfile::tempdir().unwrap();
    let dir = write_scan(root.path(), &golden_house(), &BTreeMap::new()).unwrap();
    write_region_mesh(
        dir.join("region_segmentations/region1.ply"),
        &triangle(0.04),
        PlyEncoding::Ascii,
    )
    .unwrap();
    let house =
        scenes::dataset::load_house_file(dir.join("house_segmentations/golden1.house")).unwrap();
    assert_eq!(house.region_dir, Some(dir.join("region_segmentations")));
    assert_eq!(
        house.floor(0).unwrap().region_mesh(1).unwrap(),
        triangle(0.04)
    );
}
