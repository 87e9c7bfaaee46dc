//! The bundled model on ONNX Runtime opened from the PyPI wheel's shared library: the same
//! embeddings as Python's onnxruntime, and a clear error for a library that is not there.

#![allow(clippy::unwrap_used)]

mod scorer_common;

use agent::scorer::{BackendChoice, BackendInfo, OnnxScorer, ScorerConfig};
use scorer_common::*;

#[test]
fn onnxruntime_backend_equals_python_onnxruntime() {
    let lib = onnxruntime_library();
    // A missing library is reported with its path before anything is set up.
    let missing = OnnxScorer::open(
        &bundled_manifest(),
        ScorerConfig {
            backend: BackendChoice::OnnxRuntime(Some(lib.with_extension("missing"))),
            ..ScorerConfig::default()
        },
    )
    .expect_err("no such library");
    assert!(missing.to_string().contains("no such file"), "{missing}");

    let s = OnnxScorer::open(
        &bundled_manifest(),
        ScorerConfig {
            backend: BackendChoice::OnnxRuntime(Some(lib.clone())),
            intra_threads: 1,
            ..ScorerConfig::default()
        },
    )
    .expect("the bundled model opens on ONNX Runtime");
    match s.backend() {
        BackendInfo::OnnxRuntime { path, version } => {
            assert_eq!(path, &lib);
            assert!(version.starts_with("1."), "{version}");
        }
        other => panic!("expected ONNX Runtime, got {other}"),
    }
    let images: Vec<_> = (0..4).map(|i| test_image(i + 7, 224, 224)).collect();
    let refs: Vec<_> = images.iter().collect();
    let pixels = s.pixel_values(&refs).expect("preprocess");
    let texts = [
        "the bedroom with the green armchair",
        "a kitchen",
        "somewhere to sleep",
    ];
    let (ids, mask) = s.tokenize(&texts).expect("tokenize");
    let l = s.manifest().text.context_length;
    let img: Vec<f32> = s.encode_pixels(&pixels, 4).expect("images").concat();
    let txt: Vec<f32> = s.encode_tokens(&ids, &mask, 3).expect("texts").concat();
    let (py_img, py_txt) = python_embeddings(&pixels, 4, &ids, &mask, 3, l);
    assert!(max_abs_diff(&img, &py_img) <= 1e-4);
    assert!(max_abs_diff(&txt, &py_txt) <= 1e-4);
}
