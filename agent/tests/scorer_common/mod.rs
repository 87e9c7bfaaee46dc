//! Helpers shared by the scorer's integration tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

use agent::scorer::RgbImage;

/// The bundled model's manifest.
pub fn bundled_manifest() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/roomclip/model.toml")
}

/// The Python with the test tools: `SWPC_PYTHON`, else the repository's `.venv`.
pub fn python() -> PathBuf {
    if let Some(p) = std::env::var_os("SWPC_PYTHON").filter(|p| !p.is_empty()) {
        return PathBuf::from(p);
    }
    let venv = Path::new(env!("CARGO_MANIFEST_DIR")).join("../.venv/bin/python");
    if venv.is_file() {
        return venv;
    }
    panic!(
        "no Python with the test tools: set SWPC_PYTHON or run scripts/setup.sh (it creates .venv \
         with onnxruntime and numpy from scripts/requirements-test.txt)"
    );
}

/// The ONNX Runtime library the Python `onnxruntime` wheel ships.
pub fn onnxruntime_library() -> PathBuf {
    let out = Command::new(python())
        .args([
            "-c",
            "import onnxruntime, pathlib; d = pathlib.Path(onnxruntime.__file__).parent / 'capi'; \
             print(sorted(d.glob('libonnxruntime.so.*'))[0])",
        ])
        .output()
        .expect("python runs");
    assert!(
        out.status.success(),
        "finding the onnxruntime library: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    PathBuf::from(String::from_utf8_lossy(&out.stdout).trim())
}

/// A deterministic image with blocks of colour, so embeddings differ between seeds.
pub fn test_image(seed: u32, width: u32, height: u32) -> RgbImage {
    let mut pixels = Vec::with_capacity((width * height * 3) as usize);
    for y in 0..height {
        for x in 0..width {
            let v = (x / 16 + y / 16 * 7 + seed * 13).wrapping_mul(2654435761);
            pixels.extend_from_slice(&[(v >> 8) as u8, (v >> 16) as u8, (v >> 24) as u8]);
        }
    }
    RgbImage {
        width,
        height,
        pixels,
    }
}

fn write_f32(path: &Path, v: &[f32]) {
    let bytes: Vec<u8> = v.iter().flat_map(|x| x.to_le_bytes()).collect();
    std::fs::write(path, bytes).expect("write inputs");
}

fn write_i64(path: &Path, v: &[i64]) {
    let bytes: Vec<u8> = v.iter().flat_map(|x| x.to_le_bytes()).collect();
    std::fs::write(path, bytes).expect("write inputs");
}

/// Runs the bundled ONNX graphs in Python's onnxruntime on the given inputs and returns
/// (image embeddings, text embeddings), flattened.
pub fn python_embeddings(
    pixels: &[f32],
    n_images: usize,
    ids: &[i64],
    mask: &[i64],
    n_texts: usize,
    context: usize,
) -> (Vec<f32>, Vec<f32>) {
    let dir = tempfile::tempdir().expect("tempdir");
    write_f32(&dir.path().join("px.bin"), pixels);
    write_i64(&dir.path().join("ids.bin"), ids);
    write_i64(&dir.path().join("mask.bin"), mask);
    let model = bundled_manifest();
    let model_dir = model.parent().expect("folder");
    let script = format!(
        r#"
import numpy as np, onnxruntime as ort, sys
d = sys.argv[1]; m = sys.argv[2]
px = np.fromfile(d + "/px.bin", dtype="<f4").reshape({n_images}, 3, 224, 224)
ids = np.fromfile(d + "/ids.bin", dtype="<i8").reshape({n_texts}, {context})
mask = np.fromfile(d + "/mask.bin", dtype="<i8").reshape({n_texts}, {context})
o = ort.SessionOptions(); o.intra_op_num_threads = 1
img = ort.InferenceSession(m + "/image.onnx", o, providers=["CPUExecutionProvider"])
txt = ort.InferenceSession(m + "/text.onnx", o, providers=["CPUExecutionProvider"])
img.run(["image_embeds"], {{"pixel_values": px}})[0].astype("<f4").tofile(d + "/img_out.bin")
txt.run(["text_embeds"], {{"input_ids": ids, "attention_mask": mask}})[0].astype("<f4").tofile(d + "/txt_out.bin")
"#
    );
    let out = Command::new(python())
        .arg("-c")
        .arg(script)
        .arg(dir.path())
        .arg(model_dir)
        .output()
        .expect("python runs");
    assert!(
        out.status.success(),
        "python onnxruntime failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let read = |name: &str| -> Vec<f32> {
        std::fs::read(dir.path().join(name))
            .expect("outputs")
            .chunks(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect()
    };
    (read("img_out.bin"), read("txt_out.bin"))
}

/// The largest absolute difference between two equally long vectors.
pub fn max_abs_diff(a: &[f32], b: &[f32]) -> f32 {
    assert_eq!(a.len(), b.len(), "lengths differ");
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f32::max)
}
