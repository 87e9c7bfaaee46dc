//! `swpc render`: top-down views of a generated floor's region and of the whole floor, written
//! as PNG files that an independent decoder reads.

use std::path::{Path, PathBuf};

use crate::util::swpc;

fn run_ok(args: &[&str]) -> String {
    let out = swpc(args);
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "swpc {args:?} failed:\n{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

/// Generates one house and returns its scan folder.
fn generated_scan(root: &Path) -> PathBuf {
    let root_s = root.to_str().expect("UTF-8 temporary path");
    run_ok(&[
        "scenes", "generate", "--out", root_s, "--houses", "1", "--seed", "0",
    ]);
    let mut scans: Vec<PathBuf> = std::fs::read_dir(root)
        .expect("the output folder lists")
        .map(|e| e.expect("an entry").path())
        .filter(|p| p.join("house_segmentations").is_dir())
        .collect();
    scans.sort();
    assert_eq!(scans.len(), 1, "{scans:?}");
    scans.remove(0)
}

/// Decodes a PNG: (width, height, RGB bytes).
fn decode(path: &Path) -> (u32, u32, Vec<u8>) {
    let file = std::fs::File::open(path).expect("the PNG opens");
    let decoder = png::Decoder::new(std::io::BufReader::new(file));
    let mut reader = decoder.read_info().expect("a PNG header");
    let mut buf = vec![0; reader.output_buffer_size().expect("a buffer size")];
    let info = reader.next_frame(&mut buf).expect("a PNG frame");
    assert_eq!(info.color_type, png::ColorType::Rgb);
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

#[test]
fn render_a_region_view_and_a_floor_map() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let scan = generated_scan(dir.path());
    let scan_s = scan.to_str().expect("UTF-8 path");

    let view = dir.path().join("view.png");
    let view_s = view.to_str().expect("UTF-8 path");
    let text = run_ok(&[
        "render", "--scene", scan_s, "--level", "0", "--region", "0", "--out", view_s,
    ]);
    assert!(text.contains("224 x 224"), "{text}");
    let (w, h, pixels) = decode(&view);
    assert_eq!((w, h), (224, 224));
    // A room seen from above is mostly not background.
    let drawn = pixels.chunks_exact(3).filter(|p| p != &[0, 0, 0]).count();
    assert!(drawn > 224 * 224 / 2, "{drawn} pixels drawn");

    let small = dir.path().join("small.png");
    let small_s = small.to_str().expect("UTF-8 path");
    run_ok(&[
        "render", "--scene", scan_s, "--level", "0", "--region", "0", "--out", small_s, "--size",
        "64",
    ]);
    assert_eq!(decode(&small).0, 64);

    let map = dir.path().join("map.png");
    let map_s = map.to_str().expect("UTF-8 path");
    run_ok(&[
        "render", "--scene", scan_s, "--level", "0", "--map", "--out", map_s, "--size", "300",
    ]);
    let (mw, mh, _) = decode(&map);
    assert_eq!(mw.max(mh), 300);

    // The same command writes the same bytes.
    let again = dir.path().join("again.png");
    let again_s = again.to_str().expect("UTF-8 path");
    run_ok(&[
        "render", "--scene", scan_s, "--level", "0", "--region", "0", "--out", again_s,
    ]);
    assert_eq!(
        std::fs::read(&view).expect("reads"),
        std::fs::read(&again).expect("reads")
    );
}

#[test]
fn render_names_a_missing_region() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let scan = generated_scan(dir.path());
    let out = dir.path().join("x.png");
    let result = swpc(&[
        "render",
        "--scene",
        scan.to_str().expect("UTF-8 path"),
        "--level",
        "0",
        "--region",
        "999",
        "--out",
        out.to_str().expect("UTF-8 path"),
    ]);
    assert!(!result.status.success());
    let err = String::from_utf8_lossy(&result.stderr);
    assert!(err.contains("no region 999"), "{err}");
    assert!(!out.exists());
}
