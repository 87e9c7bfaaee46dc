//! Generated houses written in the Matterport3D layout read back as the same houses, meshes
//! and annotations, and a dataset is the same bytes whatever the number of threads.

#![allow(clippy::unwrap_used)]

use std::collections::BTreeMap;
use std::path::Path;

use scenes::synth::{SynthAnnotations, SynthConfig, generate_dataset, generate_scan, scan_id};
use scenes::{Dataset, dataset::write_scan};

fn files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).expect("the folder lists") {
            let p = e.expect("an entry").path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let rel = p.strip_prefix(dir).expect("under dir");
                out.insert(
                    rel.to_string_lossy().into_owned(),
                    std::fs::read(&p).expect("reads"),
                );
            }
        }
    }
    out
}

#[test]
fn generate_write_read_back_is_the_same_house() {
    let config = SynthConfig::default();
    let tmp = tempfile::tempdir().expect("a temporary folder");
    for index in [0, 3] {
        let scan = generate_scan(&config, 42, index).expect("the default configuration plans");
        let dir = write_scan(tmp.path(), &scan.house, &scan.meshes).expect("the scan is written");
        scan.annotations
            .write(&dir)
            .expect("the sidecar is written");

        let dataset = Dataset::open(tmp.path()).expect("the dataset opens");
        let mut read = dataset
            .load_house(&scan.house.scan_id)
            .expect("the house loads");
        assert!(read.region_dir.is_some());
        read.region_dir = None;
        assert_eq!(
            read, scan.house,
            "house {index} changed on the way through the files"
        );

        let house = dataset
            .load_house(&scan.house.scan_id)
            .expect("the house loads");
        for floor in house.floors() {
            for r in &floor.regions {
                let mesh = floor.region_mesh(r.index).expect("the mesh reads");
                assert_eq!(&mesh, &scan.meshes[&r.index], "region {} mesh", r.index);
            }
        }
        let sidecar = SynthAnnotations::read(&dir).expect("the sidecar reads");
        assert_eq!(sidecar, scan.annotations);
        for (i, o) in house.objects.iter().enumerate() {
            let a = sidecar.object(i).expect("every object is annotated");
            assert_eq!(a.region_index, o.region);
            let cat = o.category.as_ref().expect("every object has a category");
            assert_eq!(a.category, cat.mpcat40.name());
            assert!(!a.color.is_empty() && !a.size_class.is_empty());
        }
    }
}

#[test]
fn a_dataset_is_the_same_bytes_on_one_thread_and_on_many() {
    let config = SynthConfig::default();
    let tmp = tempfile::tempdir().expect("a temporary folder");
    let (one, many) = (tmp.path().join("one"), tmp.path().join("many"));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a pool");
    let a = pool
        .install(|| generate_dataset(&one, 3, 9, &config))
        .expect("one thread writes");
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(3)
        .build()
        .expect("a pool");
    let b = pool
        .install(|| generate_dataset(&many, 3, 9, &config))
        .expect("three threads write");
    assert_eq!(a, b);
    assert_eq!(a.houses.len(), 3);
    assert_eq!(a.houses[2].scan_id, scan_id(9, 2));
    let (fa, fb) = (files(&one), files(&many));
    assert!(fa.keys().any(|k| k.ends_with("synth_annotations.json")));
    assert!(fa.keys().any(|k| k.ends_with(".house")));
    assert!(fa.keys().any(|k| k.ends_with("region0.ply")));
    assert!(
        !fa.keys().any(|k| k.contains(".tmp")),
        "a temporary file was left behind"
    );
    assert_eq!(fa.keys().collect::<Vec<_>>(), fb.keys().collect::<Vec<_>>());
    assert!(fa == fb, "the files differ");
}

#[test]
fn a_sidecar_of_another_format_is_refused() {
    let tmp = tempfile::tempdir().expect("a temporary folder");
    let scan = generate_scan(&SynthConfig::default(), 1, 0).expect("plans");
    let mut other = scan.annotations.clone();
    other.version = 99;
    other.write(tmp.path()).expect("writes");
    let err = SynthAnnotations::read(tmp.path()).expect_err("version 99 is refused");
    assert!(err.to_string().contains("version 99"), "{err}");
    std::fs::write(SynthAnnotations::path(tmp.path()), "{ not json").expect("writes");
    assert!(SynthAnnotations::read(tmp.path()).is_err());
}
