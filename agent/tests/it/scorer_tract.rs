//! The bundled model on the pure-Rust tract backend: the same embeddings as Python's
//! onnxruntime on the same inputs, and probabilities that behave like a CLIP scorer's.

#![allow(clippy::unwrap_used)]

use crate::scorer_common::*;
use agent::scorer::{
    BackendChoice, BackendInfo, FloorViews, OnnxScorer, RoomView, Scorer, ScorerConfig,
};

fn scorer() -> OnnxScorer {
    tract(ScorerConfig::default())
}

/// The bundled model on tract with `config`'s other settings.
fn tract(config: ScorerConfig) -> OnnxScorer {
    OnnxScorer::open(
        &bundled_manifest(),
        ScorerConfig {
            backend: BackendChoice::Tract,
            ..config
        },
    )
    .expect("the bundled model opens on tract")
}

const TEXTS: &[&str] = &[
    "a large bedroom with a green fabric armchair and a wooden bed, next to the bathroom",
    "the kitchen with the black fridge",
    "somewhere to sleep",
    "Could you take me to the bathroom?",
    "an unseen-word zyxwv blorp room",
];

#[test]
fn tract_embeddings_equal_python_onnxruntime() {
    let s = scorer();
    assert_eq!(s.backend(), &BackendInfo::Tract);
    let images: Vec<_> = (0..5).map(|i| test_image(i, 224, 224)).collect();
    let refs: Vec<_> = images.iter().collect();
    let pixels = s.pixel_values(&refs).expect("preprocess");
    let (ids, mask) = s.tokenize(TEXTS).expect("tokenize");
    let l = s.manifest().text.context_length;
    let rust_img: Vec<f32> = s.encode_pixels(&pixels, 5).expect("images").concat();
    let rust_txt: Vec<f32> = s
        .encode_tokens(&ids, &mask, TEXTS.len())
        .expect("texts")
        .concat();
    let (py_img, py_txt) = python_embeddings(&pixels, 5, &ids, &mask, TEXTS.len(), l);
    let di = max_abs_diff(&rust_img, &py_img);
    let dt = max_abs_diff(&rust_txt, &py_txt);
    assert!(di <= 1e-4, "image embeddings differ by {di}");
    assert!(dt <= 1e-4, "text embeddings differ by {dt}");
    // Embeddings of different inputs differ: the comparison above is not vacuous.
    assert!(
        max_abs_diff(
            &rust_img[..rust_img.len() / 5],
            &rust_img[rust_img.len() / 5..2 * rust_img.len() / 5]
        ) > 1e-3
    );
}

#[test]
fn threads_encoding_at_once_get_the_embeddings_of_one_thread() {
    let s = scorer();
    let images: Vec<_> = (0..3).map(|i| test_image(i, 224, 224)).collect();
    let refs: Vec<_> = images.iter().collect();
    let alone_txt = s.encode_texts(TEXTS).expect("texts");
    let alone_img = s.encode_images(&refs).expect("images");
    let threads = 4;
    let start = std::sync::Barrier::new(threads);
    std::thread::scope(|scope| {
        let runs: Vec<_> = (0..threads)
            .map(|_| {
                scope.spawn(|| {
                    start.wait();
                    (0..3)
                        .map(|_| {
                            (
                                s.encode_texts(TEXTS).expect("texts"),
                                s.encode_images(&refs).expect("images"),
                            )
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        for run in runs {
            for (txt, img) in run.join().expect("a thread") {
                assert_eq!(txt, alone_txt);
                assert_eq!(img, alone_img);
            }
        }
    });
    let (image_sessions, text_sessions) = s.sessions_open();
    assert!((1..=threads).contains(&image_sessions), "{image_sessions}");
    assert!((1..=threads).contains(&text_sessions), "{text_sessions}");
}

#[test]
fn batches_and_cache_give_the_same_probabilities() {
    let s = tract(ScorerConfig {
        batch_size: 2,
        ..ScorerConfig::default()
    });
    let floor = FloorViews {
        key: "test/level0".to_string(),
        rooms: (0..5)
            .map(|i| RoomView {
                region: i as usize,
                image: test_image(i, 224, 224),
            })
            .collect(),
    };
    let batch = s.score_batch(&floor, TEXTS).expect("scores");
    assert_eq!(batch.len(), TEXTS.len());
    for (t, row) in TEXTS.iter().zip(&batch) {
        assert_eq!(row.len(), 5);
        assert!((row.iter().sum::<f32>() - 1.0).abs() < 1e-5);
        // Cached floor embeddings, one text at a time, batch size 2 above: the same numbers.
        let one = s.probabilities(&floor, t).expect("score");
        assert!(max_abs_diff(row, &one) < 1e-5, "{t}");
    }
    // A floor with the same key but other images is not served from the cache.
    let mut other = floor.clone();
    other.rooms.swap(0, 1);
    let swapped = s.probabilities(&other, TEXTS[0]).expect("score");
    assert!((swapped[0] - batch[0][1]).abs() < 1e-5 && (swapped[1] - batch[0][0]).abs() < 1e-5);
    // Rectangular views are resized and cropped, not rejected.
    let wide = FloorViews {
        key: "wide".to_string(),
        rooms: vec![
            RoomView {
                region: 0,
                image: test_image(1, 300, 224),
            },
            RoomView {
                region: 1,
                image: test_image(2, 224, 400),
            },
        ],
    };
    assert_eq!(s.probabilities(&wide, TEXTS[1]).expect("score").len(), 2);
    let empty = FloorViews {
        key: "none".to_string(),
        rooms: vec![],
    };
    assert!(s.probabilities(&empty, TEXTS[0]).is_err());
}

#[test]
fn a_text_gets_the_same_embedding_alone_in_any_batch_and_from_the_cache() {
    let uncached = tract(ScorerConfig {
        batch_size: 3,
        cache_texts: 0,
        ..ScorerConfig::default()
    });
    // The encoder's own output, one text a run: nothing batched with it, nothing cached.
    let alone: Vec<Vec<f32>> = TEXTS
        .iter()
        .map(|t| uncached.encode_texts(&[t]).expect("encodes").remove(0))
        .collect();
    // Batched with other texts, in another order and with a text given twice: bit for bit
    // the same (what makes the cache exact).
    let mut mixed: Vec<&str> = TEXTS.iter().rev().copied().collect();
    mixed.push(TEXTS[1]);
    let batched = uncached.encode_texts(&mixed).expect("encodes");
    for (t, e) in mixed.iter().zip(&batched) {
        let i = TEXTS.iter().position(|x| x == t).unwrap();
        assert_eq!(e, &alone[i], "{t}");
    }
    // With a cache of two texts: the first call fills it, the second takes two texts from it
    // and encodes the others again; every answer is the encoder's own.
    let cached = tract(ScorerConfig {
        cache_texts: 2,
        ..ScorerConfig::default()
    });
    for _ in 0..2 {
        let got = cached.encode_texts(&mixed).expect("encodes");
        for (t, e) in mixed.iter().zip(&got) {
            let i = TEXTS.iter().position(|x| x == t).unwrap();
            assert_eq!(e, &alone[i], "{t}");
        }
    }
    // Different texts get different embeddings: the comparisons above are not vacuous.
    assert!(max_abs_diff(&alone[0], &alone[1]) > 1e-3);
}

#[test]
fn text_longer_than_the_context_is_truncated() {
    let s = scorer();
    let long = "the bedroom with the green armchair ".repeat(40);
    let (ids, mask) = s
        .tokenize(&[long.as_str(), "the kitchen"])
        .expect("tokenize");
    let l = s.manifest().text.context_length;
    assert_eq!(ids.len(), 2 * l);
    assert!(mask[..l].iter().all(|&m| m == 1));
    assert!(mask[l..].contains(&0));
    assert!(s.encode_texts(&[long.as_str()]).is_ok());
}

#[test]
fn asking_for_a_second_backend_is_an_error_not_a_panic() {
    let _s = scorer();
    let err = OnnxScorer::open(
        &bundled_manifest(),
        ScorerConfig {
            backend: BackendChoice::OnnxRuntime(Some("/nonexistent/libonnxruntime.so".into())),
            ..ScorerConfig::default()
        },
    )
    .expect_err("a second backend cannot be used in this process");
    // tract is already set up here, so the one-backend rule answers before the library is
    // looked at; either way it is an error with the reason, not a panic.
    let msg = err.to_string();
    assert!(
        msg.contains("one backend per process") || msg.contains("/nonexistent"),
        "{msg}"
    );
}
