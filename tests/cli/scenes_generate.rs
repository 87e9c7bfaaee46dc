//! `swpc scenes generate`: writes synthetic houses in the Matterport3D layout that the
//! program's own loader reads back.

use std::path::Path;

use crate::util::swpc;

fn generate(out: &Path, houses: &str, seed: &str, extra: &[&str]) -> String {
    let mut args = vec!["scenes", "generate", "--out"];
    let out_s = out.to_str().expect("the temporary path is UTF-8");
    args.push(out_s);
    args.extend(["--houses", houses, "--seed", seed]);
    args.extend(extra);
    let result = swpc(&args);
    let stdout = String::from_utf8_lossy(&result.stdout).into_owned();
    assert!(
        result.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&result.stderr)
    );
    stdout
}

/// Every file under `dir`, relative path and bytes, sorted.
fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).expect("the folder lists") {
            let p = e.expect("an entry").path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let rel = p
                    .strip_prefix(dir)
                    .expect("under dir")
                    .to_string_lossy()
                    .into_owned();
                out.push((rel, std::fs::read(&p).expect("the file reads")));
            }
        }
    }
    out.sort();
    out
}

#[test]
fn generates_two_houses_that_load_back() {
    let tmp = tempfile::tempdir().expect("a temporary folder");
    let out = tmp.path().join("synthetic");
    let stdout = generate(&out, "2", "5", &["--stats"]);
    assert!(stdout.contains("generated 2 houses"), "{stdout}");
    assert!(stdout.contains("regions per level"), "{stdout}");
    assert!(stdout.contains("bathroom"), "{stdout}");

    let dataset = scenes::Dataset::open(&out).expect("the dataset opens");
    let ids: Vec<&str> = dataset.scans().iter().map(|s| s.id.as_str()).collect();
    assert_eq!(ids, ["synth-s5-h0000", "synth-s5-h0001"]);
    for scan in dataset.scans() {
        let house = dataset.load_house(&scan.id).expect("the house loads");
        assert_eq!(house.categories.len(), 42);
        assert!(!house.objects.is_empty());
        let sidecar = scenes::synth::SynthAnnotations::read(&scan.dir).expect("the sidecar reads");
        assert_eq!(sidecar.objects.len(), house.objects.len());
        assert_eq!(sidecar.regions.len(), house.regions.len());
        for floor in house.floors() {
            let region = &floor.regions[0];
            let mesh = floor
                .region_mesh(region.index)
                .expect("the region mesh reads");
            assert!(!mesh.faces.is_empty());
        }
    }

    // The info subcommand reads a generated scan like any other.
    let scan_dir = out.join("synth-s5-h0000");
    let info = swpc(&["scenes", "info", scan_dir.to_str().expect("UTF-8")]);
    assert!(
        info.status.success(),
        "{}",
        String::from_utf8_lossy(&info.stderr)
    );
    assert!(String::from_utf8_lossy(&info.stdout).contains("synth-s5-h0000"));
}

#[test]
fn the_same_seed_writes_the_same_bytes() {
    let tmp = tempfile::tempdir().expect("a temporary folder");
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    generate(&a, "2", "11", &[]);
    generate(&b, "2", "11", &[]);
    let (fa, fb) = (files(&a), files(&b));
    assert!(
        fa.len() > 4,
        "{:?}",
        fa.iter().map(|f| &f.0).collect::<Vec<_>>()
    );
    assert!(fa == fb, "the two runs differ");
}

#[test]
fn a_file_in_the_way_is_a_clear_error() {
    let tmp = tempfile::tempdir().expect("a temporary folder");
    let blocker = tmp.path().join("not-a-folder");
    std::fs::write(&blocker, b"x").expect("the file writes");
    let out = swpc(&[
        "scenes",
        "generate",
        "--out",
        blocker.to_str().expect("UTF-8"),
        "--houses",
        "1",
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("not-a-folder"), "{err}");
}
