//! The model manifest `model.toml`: everything the scorer needs to know to run a CLIP-style dual
//! encoder exported to ONNX, so that any CLIP, LongCLIP or the bundled room-CLIP runs by pointing
//! at its manifest.
//!
//! ```toml
//! name = "roomclip-small"
//! logit_scale = 40.0
//!
//! [image]
//! onnx = "image.onnx"        # relative to the manifest's folder
//! input = "pixel_values"     # [B, 3, size, size] f32
//! output = "image_embeds"    # [B, D] f32
//! size = 224                 # the centre crop, pixels
//! resize = 224               # the shortest side before the crop, pixels
//! resample = "bicubic"       # or "bilinear"
//! mean = [0.48145466, 0.4578275, 0.40821073]
//! std = [0.26862954, 0.26130258, 0.27577711]
//!
//! [text]
//! onnx = "text.onnx"
//! tokenizer = "tokenizer.json"
//! input_ids = "input_ids"    # [B, L] i64
//! attention_mask = "attention_mask"   # optional: [B, L] i64, when the graph takes it
//! output = "text_embeds"     # [B, D] f32
//! context_length = 77        # L: pad and truncate to it (LongCLIP: 248)
//! pad_id = 0
//! ```

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use scenes::FloorId;

use super::ScorerError;

/// The resampling filter used to resize images (the ones of PIL that CLIP preprocessing uses).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Resample {
    /// Triangle filter (PIL `BILINEAR`), antialiased when shrinking.
    Bilinear,
    /// Keys cubic filter with a = -0.5 (PIL `BICUBIC`), antialiased when shrinking. CLIP's.
    Bicubic,
}

/// The image encoder's part of the manifest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImageSpec {
    /// The ONNX file, relative to the manifest's folder.
    pub onnx: PathBuf,
    /// The input name (pixel values, [B, 3, size, size], f32).
    pub input: String,
    /// The output name (image embeddings, [B, D], f32).
    pub output: String,
    /// The side of the square centre crop fed to the encoder, pixels.
    pub size: u32,
    /// The shortest side after resizing and before cropping, pixels. Default: `size`.
    #[serde(default)]
    pub resize: Option<u32>,
    /// The resampling filter. Default bicubic.
    #[serde(default = "default_resample")]
    pub resample: Resample,
    /// The per-channel mean subtracted from pixel values in [0, 1] (RGB).
    pub mean: [f32; 3],
    /// The per-channel standard deviation pixel values are divided by (RGB).
    pub std: [f32; 3],
}

fn default_resample() -> Resample {
    Resample::Bicubic
}

/// The text encoder's part of the manifest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TextSpec {
    /// The ONNX file, relative to the manifest's folder.
    pub onnx: PathBuf,
    /// The Hugging Face `tokenizer.json`, relative to the manifest's folder.
    pub tokenizer: PathBuf,
    /// The token id input name ([B, L], i64).
    pub input_ids: String,
    /// The attention mask input name ([B, L], i64: 1 for tokens, 0 for padding), when the graph
    /// takes one.
    #[serde(default)]
    pub attention_mask: Option<String>,
    /// The output name (text embeddings, [B, D], f32).
    pub output: String,
    /// The context length L: every text is padded and truncated to it.
    pub context_length: usize,
    /// The token id used for padding.
    pub pad_id: u32,
    /// The padding token's text, for the tokenizer. Default: looked up from `pad_id`.
    #[serde(default)]
    pub pad_token: Option<String>,
}

/// A model manifest, with its paths resolved against the manifest's folder.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// A short name printed with results ("roomclip-small", "longclip-l").
    pub name: String,
    /// The multiplier of cosine similarities before the softmax (CLIP's `exp(logit_scale)`,
    /// 100 for OpenAI CLIP).
    pub logit_scale: f32,
    /// The image encoder.
    pub image: ImageSpec,
    /// The text encoder.
    pub text: TextSpec,
    /// Free-form notes (training data, source checkpoint); ignored by the scorer.
    #[serde(default)]
    pub notes: Option<String>,
    /// What the model was trained on, when it was trained on floors of this project's
    /// generator (absent for a model trained elsewhere, such as a public CLIP).
    #[serde(default)]
    pub provenance: Option<Provenance>,
}

/// What a model was trained on: the generated dataset, the split its training floors came
/// from when they are one part of a split, and the list of every floor the model saw in
/// training or validation (a file beside the manifest, `<scan id> <level>` per line, with its
/// SHA-256). The bundled model was trained on every floor of houses of a generator seed that no
/// experiment, test or quick run uses, so it has no split; an experiment on any split of the
/// experiment's own houses uses only floors it never saw, and one on houses of the training
/// seed is refused.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Provenance {
    /// The seed of `swpc scenes generate`.
    pub generator_seed: u64,
    /// The houses generated.
    pub houses: usize,
    /// The seed of the floor split, when the training floors are a split's training part.
    #[serde(default)]
    pub split_seed: Option<u64>,
    /// Test floors of that split.
    #[serde(default)]
    pub test_floors: Option<usize>,
    /// Calibration floors of that split.
    #[serde(default)]
    pub calibration_floors: Option<usize>,
    /// The list of training floors (resolved against the manifest's folder).
    pub training_floors: PathBuf,
    /// The SHA-256 of that file, lower-case hex.
    pub training_floors_sha256: String,
    /// The name of the wording family of its training texts (`training` for the bundled
    /// model), when they came from the benchmark's describer; the benchmark checks it.
    #[serde(default)]
    pub wording: Option<String>,
}

impl Provenance {
    /// The training floors, read from their list and checked against its digest.
    ///
    /// # Errors
    ///
    /// [`ScorerError::Io`] when the list cannot be read, [`ScorerError::Manifest`] when its
    /// digest differs or a line is not `<scan id> <level>`.
    pub fn read_training_floors(&self) -> Result<BTreeSet<FloorId>, ScorerError> {
        use sha2::{Digest, Sha256};
        let path = &self.training_floors;
        check_input(path)?;
        let bytes = std::fs::read(path).map_err(|source| ScorerError::Io {
            path: path.clone(),
            source,
        })?;
        let digest: String = Sha256::digest(&bytes)
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect();
        let bad = |message: String| ScorerError::Manifest {
            path: path.clone(),
            message,
        };
        if digest != self.training_floors_sha256.to_ascii_lowercase() {
            return Err(bad(format!(
                "SHA-256 {digest}, but the manifest says {} (the list was changed)",
                self.training_floors_sha256
            )));
        }
        let text = String::from_utf8_lossy(&bytes);
        let mut floors = BTreeSet::new();
        for (i, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let mut parts = line.split_whitespace();
            let floor = match (
                parts.next(),
                parts.next().map(str::parse::<usize>),
                parts.next(),
            ) {
                (Some(scan), Some(Ok(level)), None) => FloorId {
                    scan_id: scan.to_string(),
                    level,
                },
                _ => {
                    return Err(bad(format!(
                        "line {}: expected `<scan id> <level>`, got {line:?}",
                        i + 1
                    )));
                }
            };
            floors.insert(floor);
        }
        Ok(floors)
    }
}

/// Checks that a file the model needs is a regular file (or a link to one) before it is
/// opened: a FIFO would block its reader forever, and "no such file" would name the wrong
/// cause for a folder, a FIFO or a link that loops.
///
/// # Errors
///
/// [`ScorerError::Io`] naming the file, with the system's reason or what the path is instead.
pub fn check_input(path: &Path) -> Result<(), ScorerError> {
    let io = |source| ScorerError::Io {
        path: path.to_path_buf(),
        source,
    };
    let meta = std::fs::metadata(path).map_err(io)?;
    if meta.is_file() {
        return Ok(());
    }
    let what = if meta.is_dir() {
        "a folder"
    } else {
        #[cfg(unix)]
        {
            use std::os::unix::fs::FileTypeExt;
            let t = meta.file_type();
            if t.is_fifo() {
                "a FIFO (named pipe)"
            } else if t.is_char_device() || t.is_block_device() {
                "a device"
            } else {
                "a special file"
            }
        }
        #[cfg(not(unix))]
        "a special file"
    };
    Err(io(std::io::Error::new(
        std::io::ErrorKind::InvalidInput,
        format!("{what}, not a regular file"),
    )))
}

/// The largest `image.size` a manifest may give, pixels (CLIP's largest input is 336).
pub const MAX_IMAGE_PX: u32 = 1024;
/// The largest `image.resize`, pixels.
pub const MAX_RESIZE_PX: u32 = 4096;
/// The largest `text.context_length`, tokens (CLIP's is 77, LongCLIP's 248).
pub const MAX_CONTEXT: usize = 4096;

impl Manifest {
    /// Reads a manifest and resolves its file paths against the manifest's folder.
    pub fn read(path: &Path) -> Result<Manifest, ScorerError> {
        check_input(path)?;
        let text = std::fs::read_to_string(path).map_err(|source| ScorerError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let mut m = Manifest::parse(&text, path)?;
        let dir = path.parent().unwrap_or(Path::new("."));
        m.image.onnx = dir.join(&m.image.onnx);
        m.text.onnx = dir.join(&m.text.onnx);
        m.text.tokenizer = dir.join(&m.text.tokenizer);
        if let Some(p) = &mut m.provenance {
            p.training_floors = dir.join(&p.training_floors);
        }
        Ok(m)
    }

    /// Parses manifest TOML and checks its values; `path` is only used in error messages.
    pub fn parse(text: &str, path: &Path) -> Result<Manifest, ScorerError> {
        let m: Manifest = toml::from_str(text).map_err(|e| ScorerError::Manifest {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        let bad = |message: String| ScorerError::Manifest {
            path: path.to_path_buf(),
            message,
        };
        // Sizes are bounded before they size a buffer: every view of a floor is preprocessed
        // at once, 12 bytes a pixel at `size`, and resized first at `resize`.
        if !(1..=MAX_IMAGE_PX).contains(&m.image.size) {
            return Err(bad(format!(
                "image.size must be 1 to {MAX_IMAGE_PX} pixels, got {}",
                m.image.size
            )));
        }
        if m.image.resize.is_some_and(|r| r < m.image.size) {
            return Err(bad(format!(
                "image.resize ({}) must be at least image.size ({})",
                m.image.resize.unwrap_or(0),
                m.image.size
            )));
        }
        if let Some(r) = m.image.resize
            && r > MAX_RESIZE_PX
        {
            return Err(bad(format!(
                "image.resize must be at most {MAX_RESIZE_PX} pixels, got {r}"
            )));
        }
        if m.image.std.iter().any(|&s| s.is_nan() || s <= 0.0) {
            return Err(bad(format!(
                "image.std must be positive, got {:?}",
                m.image.std
            )));
        }
        if !(1..=MAX_CONTEXT).contains(&m.text.context_length) {
            return Err(bad(format!(
                "text.context_length must be 1 to {MAX_CONTEXT} tokens, got {}",
                m.text.context_length
            )));
        }
        if !(m.logit_scale.is_finite() && m.logit_scale > 0.0) {
            return Err(bad(format!(
                "logit_scale must be positive, got {}",
                m.logit_scale
            )));
        }
        Ok(m)
    }

    /// The shortest side images are resized to before the centre crop.
    pub fn resize_px(&self) -> u32 {
        self.image.resize.unwrap_or(self.image.size)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"
name = "x"
logit_scale = 100.0
[image]
onnx = "i.onnx"
input = "pixel_values"
output = "image_embeds"
size = 224
mean = [0.5, 0.5, 0.5]
std = [0.5, 0.5, 0.5]
[text]
onnx = "t.onnx"
tokenizer = "tokenizer.json"
input_ids = "input_ids"
output = "text_embeds"
context_length = 248
pad_id = 0
"#;

    #[test]
    fn parses_and_resolves_paths() {
        let dir = tempfile::tempdir().expect("tempdir");
        let p = dir.path().join("model.toml");
        std::fs::write(&p, GOOD).expect("write");
        let m = Manifest::read(&p).expect("valid");
        assert_eq!(m.text.context_length, 248);
        assert_eq!(m.image.resample, Resample::Bicubic);
        assert_eq!(m.resize_px(), 224);
        assert_eq!(m.image.onnx, dir.path().join("i.onnx"));
        assert!(m.text.attention_mask.is_none());
    }

    #[test]
    fn a_provenance_names_a_split_or_none() {
        let head = "[provenance]\ngenerator_seed = 1000\nhouses = 1000\n";
        let tail = "training_floors = \"f.txt\"\ntraining_floors_sha256 = \"00\"\n";
        let whole = format!("{GOOD}{head}{tail}");
        let p = Manifest::parse(&whole, Path::new("m.toml"))
            .expect("a whole generated dataset")
            .provenance
            .expect("provenance");
        assert_eq!(
            (p.split_seed, p.test_floors, p.calibration_floors),
            (None, None, None)
        );
        assert_eq!(p.generator_seed, 1000);
        let split = format!(
            "{GOOD}{head}split_seed = 0\ntest_floors = 43\ncalibration_floors = 43\n{tail}"
        );
        let p = Manifest::parse(&split, Path::new("m.toml"))
            .expect("a split's training part")
            .provenance
            .expect("provenance");
        assert_eq!(
            (p.split_seed, p.test_floors, p.calibration_floors),
            (Some(0), Some(43), Some(43))
        );
        // A misspelt field is an error, not a provenance without a split.
        let bad = format!("{GOOD}{head}split_sed = 0\n{tail}");
        let e = Manifest::parse(&bad, Path::new("m.toml")).expect_err("unknown field");
        assert!(e.to_string().contains("split_sed"), "{e}");
    }

    #[test]
    fn the_bundled_model_never_saw_a_floor_of_the_experiment_the_quick_run_or_a_test() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/roomclip/model.toml");
        let m = Manifest::read(&path).expect("the bundled manifest");
        let p = m.provenance.expect("its provenance");
        let floors = p.read_training_floors().expect("its training floors");
        assert!(floors.len() >= 1000, "{} floors", floors.len());
        // Every floor is of its one generator seed, which is none of the experiment's (0), the
        // quick run's (1) or those the tests generate houses of (0 to 11, 31,337, 987,654).
        assert!(
            p.generator_seed > 11 && ![31_337, 987_654].contains(&p.generator_seed),
            "seed {}",
            p.generator_seed
        );
        let prefix = format!("synth-s{}-h", p.generator_seed);
        assert!(floors.iter().all(|f| f.scan_id.starts_with(&prefix)));
        let houses: BTreeSet<&str> = floors.iter().map(|f| f.scan_id.as_str()).collect();
        assert_eq!(houses.len(), p.houses);
        assert_eq!(p.split_seed, None);
    }

    #[test]
    fn rejects_bad_values_with_context() {
        let e = Manifest::parse(&GOOD.replace("size = 224", "size = 0"), Path::new("m.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("m.toml") && e.contains("image.size"), "{e}");
        for (from, to, key) in [
            ("size = 224", "size = 100000", "image.size"),
            (
                "context_length = 248",
                "context_length = 1000000000",
                "text.context_length",
            ),
            (
                "size = 224",
                "size = 224\nresize = 4000000000",
                "image.resize",
            ),
        ] {
            let e = Manifest::parse(&GOOD.replace(from, to), Path::new("m.toml"))
                .unwrap_err()
                .to_string();
            assert!(e.contains(key) && e.contains("must be"), "{e}");
        }
        let e = Manifest::parse(&GOOD.replace("pad_id = 0", ""), Path::new("m.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("pad_id"), "{e}");
        let e = Manifest::parse(
            &GOOD.replace("logit_scale = 100.0", "logit_scale = -1.0"),
            Path::new("m.toml"),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("logit_scale"), "{e}");
    }
}
