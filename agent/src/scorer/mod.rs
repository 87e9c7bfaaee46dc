//! The vision-language scorer: how well a room description matches each room of a floor.
//!
//! A [`Scorer`] takes a floor's room views (top-down images) and a text and returns the
//! probabilities over the floor's rooms: the softmax, over the rooms, of the cosine similarities
//! between the text embedding and each view's embedding times the model's logit scale. These are
//! the scores f(X, Y_j) the conformal predictor calibrates.
//!
//! [`OnnxScorer`] runs a CLIP-style dual encoder exported to ONNX (image and text encoders as
//! two graphs, described by a [`Manifest`]) through `ort`, on tract or ONNX Runtime (see
//! [`BackendChoice`]), with a Hugging Face `tokenizer.json` through `tokenizers`. Image
//! embeddings are cached per floor: an agent scores many instructions against one floor.

mod graph;
mod manifest;
mod onnx;
mod ort_dylib;
mod preprocess;
mod runtime;
mod views;

use std::path::PathBuf;

pub use manifest::{ImageSpec, Manifest, Provenance, Resample, TextSpec};
pub use onnx::{OnnxScorer, ScorerConfig};
pub use preprocess::preprocess_into;
pub use runtime::{BackendChoice, BackendInfo, current_backend};
pub use views::render_floor_views;

/// An 8-bit RGB image, rows top to bottom, pixels interleaved: the renderer's type.
pub use sim::RgbImage;

/// One room's view.
#[derive(Debug, Clone, PartialEq)]
pub struct RoomView {
    /// The region index of the room.
    pub region: usize,
    /// The top-down view of the room.
    pub image: RgbImage,
}

/// The views of every room of a floor: the candidates a description is scored against.
#[derive(Debug, Clone, PartialEq)]
pub struct FloorViews {
    /// A name for the floor ("scan/level0"), used with the images' content as the cache key.
    pub key: String,
    /// The rooms, in the order probabilities are returned.
    pub rooms: Vec<RoomView>,
}

/// An error scoring.
#[derive(Debug, thiserror::Error)]
pub enum ScorerError {
    /// A file could not be read.
    #[error("reading {path}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The manifest is malformed.
    #[error("model manifest {path}: {message}")]
    Manifest {
        /// The manifest file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The tokenizer could not be loaded or failed on a text.
    #[error("tokenizer {path}: {message}")]
    Tokenizer {
        /// The tokenizer file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// The ONNX Runtime library could not be used.
    #[error("ONNX Runtime library {path}: {message}")]
    OnnxRuntimeLibrary {
        /// The library file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// The runtime's environment could not be created.
    #[error("creating the {backend} environment")]
    Environment {
        /// The backend, in words.
        backend: String,
        /// The runtime's error.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// The backend could not be set up.
    #[error("inference backend: {message}")]
    Backend {
        /// What went wrong.
        message: String,
    },
    /// The runtime failed to load or run an ONNX graph.
    #[error("ONNX model {path}: {what}")]
    Runtime {
        /// The ONNX file.
        path: PathBuf,
        /// What was being done ("loading the graph", "running the text encoder").
        what: &'static str,
        /// The runtime's error.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// An ONNX graph does not have the expected inputs or outputs.
    #[error("ONNX model {path}: {message}")]
    Model {
        /// The ONNX file.
        path: PathBuf,
        /// What went wrong, with input or output names where they matter.
        message: String,
    },
    /// An image cannot be preprocessed.
    #[error("bad image: {message}")]
    BadImage {
        /// What is wrong.
        message: String,
    },
    /// A floor's region mesh could not be read.
    #[error("floor {floor}: reading its region meshes")]
    Mesh {
        /// The floor ("scan/level0").
        floor: String,
        /// The reader's error.
        #[source]
        source: scenes::Error,
    },
    /// A floor's rooms could not be drawn.
    #[error("floor {floor}: drawing its room views")]
    Render {
        /// The floor ("scan/level0").
        floor: String,
        /// The renderer's error.
        #[source]
        source: sim::SimError,
    },
    /// A floor with no rooms was scored.
    #[error("floor {key} has no rooms to score")]
    NoRooms {
        /// The floor's key.
        key: String,
    },
}

/// Scores room descriptions against the rooms of a floor.
pub trait Scorer {
    /// A short name of the model, printed with results.
    fn name(&self) -> &str;

    /// For each text, the probabilities over `floor.rooms` (in that order; each row sums to 1).
    fn score_batch(&self, floor: &FloorViews, texts: &[&str])
    -> Result<Vec<Vec<f32>>, ScorerError>;

    /// What the model was trained on, when its manifest says (`None`: not known, or not
    /// trained on this project's floors).
    fn provenance(&self) -> Option<&Provenance> {
        None
    }

    /// For each text, the scaled cosine similarity to each of `floor.rooms` (the logits the
    /// softmax of [`Scorer::score_batch`] takes). Unlike the probabilities they compare texts
    /// with each other on one room, which is how the agent reads a view with words
    /// ([`crate::perceive`]). A scorer that cannot give them says so.
    ///
    /// # Errors
    ///
    /// [`ScorerError::Backend`] when the scorer has no similarities to give; its own errors.
    fn similarities(
        &self,
        floor: &FloorViews,
        texts: &[&str],
    ) -> Result<Vec<Vec<f32>>, ScorerError> {
        let _ = (floor, texts);
        Err(ScorerError::Backend {
            message: format!("scorer {} gives no similarities", self.name()),
        })
    }

    /// The probabilities over `floor.rooms` for one text.
    fn probabilities(&self, floor: &FloorViews, text: &str) -> Result<Vec<f32>, ScorerError> {
        Ok(self
            .score_batch(floor, &[text])?
            .into_iter()
            .next()
            .unwrap_or_default())
    }
}

/// The softmax of `logits`, computed stably (max subtracted first).
pub fn softmax(logits: &[f32]) -> Vec<f32> {
    let max = logits.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    let exp: Vec<f32> = logits.iter().map(|&l| (l - max).exp()).collect();
    let sum: f32 = exp.iter().sum();
    exp.into_iter().map(|e| e / sum).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn softmax_is_a_distribution_and_stable() {
        let p = softmax(&[1000.0, 999.0, 0.0]);
        assert!((p.iter().sum::<f32>() - 1.0).abs() < 1e-6);
        assert!(p[0] > p[1] && p[1] > p[2]);
        assert!((p[0] / p[1] - std::f32::consts::E).abs() < 1e-3);
    }
}
