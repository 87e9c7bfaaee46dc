//! The ONNX implementation of [`Scorer`]: a CLIP-style dual encoder run through `ort`.

use std::collections::{HashMap, VecDeque};
use std::hash::{Hash, Hasher};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Condvar, Mutex, MutexGuard, PoisonError};

use ort::session::Session;
use ort::session::builder::GraphOptimizationLevel;
use ort::value::TensorRef;
use serde::{Deserialize, Serialize};
use tokenizers::{PaddingDirection, PaddingParams, PaddingStrategy, Tokenizer, TruncationParams};

use super::manifest::Manifest;
use super::preprocess::preprocess_into;
use super::runtime::{BackendChoice, BackendInfo, runtime};
use super::{FloorViews, RgbImage, Scorer, ScorerError, softmax};

/// How an [`OnnxScorer`] runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScorerConfig {
    /// The backend. Default [`BackendChoice::Auto`] (ONNX Runtime when `ORT_DYLIB_PATH` is set,
    /// else tract).
    pub backend: BackendChoice,
    /// Threads ONNX Runtime may use inside one operator; 0 lets it choose (one per core).
    /// tract runs on one thread and ignores this. Default 0.
    pub intra_threads: usize,
    /// The most images or texts sent to an encoder in one run. Default 32: on tract the bundled
    /// model encodes an image in about 1.8 ms in runs of 32 against 2.2 to 2.8 ms in runs of
    /// 64, and a text in 0.9 against 1.0 ms; the embeddings are the same bit for bit.
    pub batch_size: usize,
    /// How many floors' image embeddings are kept. Default 32.
    pub cache_floors: usize,
    /// How many texts' embeddings are kept on tract, where a text's embedding depends on the
    /// text alone, so that the instructions and answers of every floor share them. Default
    /// 65,536; 0 keeps none. ONNX Runtime keeps none: there a text's last bits depend on the
    /// size of its batch, and a cache shared by threads would make them depend on which
    /// floor's batch encoded it first.
    pub cache_texts: usize,
}

impl Default for ScorerConfig {
    fn default() -> Self {
        ScorerConfig {
            backend: BackendChoice::Auto,
            intra_threads: 0,
            batch_size: 32,
            cache_floors: 32,
            cache_texts: 65_536,
        }
    }
}

/// A floor's unit-length image embeddings, keyed by the floor's key and its images' content.
struct CachedFloor {
    key: String,
    content: u64,
    embeddings: Arc<Vec<Vec<f32>>>,
}

/// The text encoder's raw outputs by text, at most `most` of them, the oldest dropped first.
struct TextCache {
    most: usize,
    by_text: HashMap<String, Arc<[f32]>>,
    order: VecDeque<String>,
}

impl TextCache {
    /// The cache of a scorer on `backend`: `most` texts on tract, none on ONNX Runtime (see
    /// [`ScorerConfig::cache_texts`]).
    fn new(backend: &BackendInfo, most: usize) -> Self {
        let most = match backend {
            BackendInfo::Tract => most,
            BackendInfo::OnnxRuntime { .. } => 0,
        };
        TextCache {
            most,
            by_text: HashMap::new(),
            order: VecDeque::new(),
        }
    }

    fn insert(&mut self, text: &str, embedding: Arc<[f32]>) {
        if self.most == 0 || self.by_text.contains_key(text) {
            return;
        }
        while self.order.len() >= self.most {
            if let Some(old) = self.order.pop_front() {
                self.by_text.remove(&old);
            }
        }
        self.by_text.insert(text.to_string(), embedding);
        self.order.push_back(text.to_string());
    }
}

/// The sessions of one graph. A run takes an idle session; on tract, which runs a graph on the
/// calling thread, a run that finds every session busy opens another, so that threads scoring
/// at once do not queue behind one session. ONNX Runtime spreads one run over every core, so
/// it keeps one session and runs wait for it. Every session runs the same graph on the same
/// backend, so which one serves a run changes no output.
struct Sessions {
    path: PathBuf,
    runtime: &'static super::runtime::Runtime,
    config: ScorerConfig,
    /// The most sessions to open.
    most: usize,
    /// The idle sessions, and how many are open.
    state: Mutex<(Vec<Session>, usize)>,
    returned: Condvar,
}

impl Sessions {
    fn new(
        first: Session,
        runtime: &'static super::runtime::Runtime,
        path: &Path,
        config: &ScorerConfig,
    ) -> Self {
        let most = match runtime.info {
            BackendInfo::Tract => usize::MAX,
            BackendInfo::OnnxRuntime { .. } => 1,
        };
        Sessions {
            path: path.to_path_buf(),
            runtime,
            config: config.clone(),
            most,
            state: Mutex::new((vec![first], 1)),
            returned: Condvar::new(),
        }
    }

    fn lock(&self) -> MutexGuard<'_, (Vec<Session>, usize)> {
        // A session is taken out of the list while it runs, so a panic cannot leave one
        // half-used in it.
        self.state.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// How many sessions are open.
    fn open(&self) -> usize {
        self.lock().1
    }

    /// Runs `f` on an idle session (opening one when allowed and none is idle), then gives
    /// the session back.
    fn run<T>(
        &self,
        f: impl FnOnce(&mut Session) -> Result<T, ScorerError>,
    ) -> Result<T, ScorerError> {
        let mut session = {
            let mut state = self.lock();
            loop {
                if let Some(s) = state.0.pop() {
                    break s;
                }
                if state.1 < self.most {
                    state.1 += 1;
                    drop(state);
                    match open_session(self.runtime, &self.path, &self.config) {
                        Ok(s) => break s,
                        Err(e) => {
                            self.lock().1 -= 1;
                            return Err(e);
                        }
                    }
                }
                state = self
                    .returned
                    .wait(state)
                    .unwrap_or_else(PoisonError::into_inner);
            }
        };
        let out = f(&mut session);
        self.lock().0.push(session);
        self.returned.notify_one();
        out
    }
}

/// A CLIP-style dual encoder exported to ONNX, as a [`Scorer`].
pub struct OnnxScorer {
    manifest: Manifest,
    tokenizer: Tokenizer,
    /// The rows of the text encoder's embedding table, when its graph shows one: no token id
    /// may reach it.
    token_rows: Option<u64>,
    image: Sessions,
    text: Sessions,
    backend: BackendInfo,
    config: ScorerConfig,
    cache: Mutex<VecDeque<CachedFloor>>,
    texts: Mutex<TextCache>,
}

impl std::fmt::Debug for OnnxScorer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("OnnxScorer")
            .field("model", &self.manifest.name)
            .field("backend", &self.backend)
            .finish_non_exhaustive()
    }
}

/// An error of ONNX Runtime (or tract behind its API) while `what` on the graph at `path`.
fn ort_error<E: std::error::Error + Send + Sync + 'static>(
    path: &Path,
    what: &'static str,
    e: E,
) -> ScorerError {
    ScorerError::Runtime {
        path: path.to_path_buf(),
        what,
        source: Box::new(e),
    }
}

fn model_error(path: &Path, e: impl std::fmt::Display) -> ScorerError {
    ScorerError::Model {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

fn l2_normalise(v: &mut [f32]) {
    let n = v.iter().map(|x| x * x).sum::<f32>().sqrt();
    if n > 0.0 {
        for x in v {
            *x /= n;
        }
    }
}

impl OnnxScorer {
    /// Opens the model a manifest file describes.
    pub fn open(manifest_path: &Path, config: ScorerConfig) -> Result<OnnxScorer, ScorerError> {
        let manifest = Manifest::read(manifest_path)?;
        OnnxScorer::from_manifest(manifest, config)
    }

    /// Opens the model of `manifest_path` on the backend that `SWPC_ORT_BACKEND` names (see
    /// [`BackendChoice::from_env`]; unset means [`BackendChoice::Auto`]), with `config`'s other
    /// settings. Every command of the program opens its scorer this way.
    ///
    /// # Errors
    ///
    /// A bad `SWPC_ORT_BACKEND`, and the errors of [`OnnxScorer::open`].
    pub fn open_from_env(
        manifest_path: &Path,
        config: ScorerConfig,
    ) -> Result<OnnxScorer, ScorerError> {
        let config = ScorerConfig {
            backend: BackendChoice::from_env()?,
            ..config
        };
        OnnxScorer::open(manifest_path, config)
    }

    /// Opens the model of a manifest whose paths are already resolved.
    pub fn from_manifest(
        manifest: Manifest,
        config: ScorerConfig,
    ) -> Result<OnnxScorer, ScorerError> {
        for p in [
            &manifest.image.onnx,
            &manifest.text.onnx,
            &manifest.text.tokenizer,
        ] {
            super::manifest::check_input(p)?;
        }
        let tokenizer = load_tokenizer(&manifest)?;
        let token_rows = check_token_table(&manifest, &tokenizer)?;
        let rt = runtime(&config.backend)?;
        let image = open_session(rt, &manifest.image.onnx, &config)?;
        let text = open_session(rt, &manifest.text.onnx, &config)?;
        check_names(
            &image,
            &manifest.image.onnx,
            &[&manifest.image.input],
            &manifest.image.output,
        )?;
        let mut text_inputs = vec![manifest.text.input_ids.as_str()];
        if let Some(m) = &manifest.text.attention_mask {
            text_inputs.push(m);
        }
        check_names(
            &text,
            &manifest.text.onnx,
            &text_inputs,
            &manifest.text.output,
        )?;
        check_shapes(&manifest, &image, &text)?;
        let image = Sessions::new(image, rt, &manifest.image.onnx, &config);
        let text = Sessions::new(text, rt, &manifest.text.onnx, &config);
        let texts = Mutex::new(TextCache::new(&rt.info, config.cache_texts));
        Ok(OnnxScorer {
            manifest,
            tokenizer,
            token_rows,
            image,
            text,
            backend: rt.info.clone(),
            config,
            cache: Mutex::new(VecDeque::new()),
            texts,
        })
    }

    /// How many sessions of the image graph and of the text graph are open: one each on ONNX
    /// Runtime; on tract, as many as there were threads running that graph at once.
    pub fn sessions_open(&self) -> (usize, usize) {
        (self.image.open(), self.text.open())
    }

    /// The manifest.
    pub fn manifest(&self) -> &Manifest {
        &self.manifest
    }

    /// The backend the graphs run on.
    pub fn backend(&self) -> &BackendInfo {
        &self.backend
    }

    /// Preprocessed pixel values for `images`: `[N, 3, size, size]` flattened.
    pub fn pixel_values(&self, images: &[&RgbImage]) -> Result<Vec<f32>, ScorerError> {
        let spec = &self.manifest.image;
        let mut out = Vec::with_capacity(images.len() * 3 * (spec.size as usize).pow(2));
        for img in images {
            preprocess_into(img, spec, self.manifest.resize_px(), &mut out)?;
        }
        Ok(out)
    }

    /// The image encoder's raw output (not normalised) for preprocessed pixel values of `n`
    /// images.
    pub fn encode_pixels(&self, pixels: &[f32], n: usize) -> Result<Vec<Vec<f32>>, ScorerError> {
        let spec = &self.manifest.image;
        let s = spec.size as usize;
        let per = 3 * s * s;
        if pixels.len() != n * per {
            return Err(model_error(
                &spec.onnx,
                format!("{} pixel values for {n} images of 3x{s}x{s}", pixels.len()),
            ));
        }
        let mut out = Vec::with_capacity(n);
        let batch = self.config.batch_size.max(1);
        for start in (0..n).step_by(batch) {
            let b = batch.min(n - start);
            // A view of the caller's pixels: no copy of the batch (a copy of 19 MB for 32 views
            // was a third of the time Rust took over Python's onnxruntime).
            let chunk = &pixels[start * per..(start + b) * per];
            let tensor = TensorRef::from_array_view(([b, 3, s, s], chunk))
                .map_err(|e| ort_error(&spec.onnx, "building the input tensor", e))?;
            self.image.run(|session| {
                let outputs = session
                    .run(ort::inputs![spec.input.as_str() => tensor])
                    .map_err(|e| ort_error(&spec.onnx, "running the image encoder", e))?;
                rows(&outputs, &spec.output, &spec.onnx, b, &mut out)
            })?;
        }
        Ok(out)
    }

    /// The image encoder's raw output (not normalised) for `images`.
    pub fn encode_images(&self, images: &[&RgbImage]) -> Result<Vec<Vec<f32>>, ScorerError> {
        let pixels = self.pixel_values(images)?;
        self.encode_pixels(&pixels, images.len())
    }

    /// Token ids and attention masks for `texts`, each padded and truncated to the context
    /// length: `[N, L]` flattened, twice.
    pub fn tokenize(&self, texts: &[&str]) -> Result<(Vec<i64>, Vec<i64>), ScorerError> {
        let encodings = self
            .tokenizer
            .encode_batch(texts.to_vec(), true)
            .map_err(|e| ScorerError::Tokenizer {
                path: self.manifest.text.tokenizer.clone(),
                message: e.to_string(),
            })?;
        let l = self.manifest.text.context_length;
        let mut ids = Vec::with_capacity(texts.len() * l);
        let mut mask = Vec::with_capacity(texts.len() * l);
        for (e, text) in encodings.iter().zip(texts) {
            if let Some(rows) = self.token_rows
                && let Some(&id) = e.get_ids().iter().find(|&&i| u64::from(i) >= rows)
            {
                return Err(ScorerError::Tokenizer {
                    path: self.manifest.text.tokenizer.clone(),
                    message: format!(
                        "the text {text:?} gives token id {id}, past the {rows} rows of the \
                         embedding table of {}",
                        self.manifest.text.onnx.display()
                    ),
                });
            }
            // Padding and truncation are set to `l` on the tokenizer; guard the length anyway so
            // a tokenizer file that overrides them cannot give ragged rows.
            let pad = i64::from(self.manifest.text.pad_id);
            ids.extend(
                e.get_ids()
                    .iter()
                    .map(|&i| i64::from(i))
                    .chain(std::iter::repeat(pad))
                    .take(l),
            );
            mask.extend(
                e.get_attention_mask()
                    .iter()
                    .map(|&m| i64::from(m))
                    .chain(std::iter::repeat(0))
                    .take(l),
            );
        }
        Ok((ids, mask))
    }

    /// The text encoder's raw output (not normalised) for token ids and masks of `n` texts.
    pub fn encode_tokens(
        &self,
        ids: &[i64],
        mask: &[i64],
        n: usize,
    ) -> Result<Vec<Vec<f32>>, ScorerError> {
        let spec = &self.manifest.text;
        let l = spec.context_length;
        if ids.len() != n * l || mask.len() != n * l {
            return Err(model_error(
                &spec.onnx,
                format!("{} token ids for {n} texts of {l}", ids.len()),
            ));
        }
        let mut out = Vec::with_capacity(n);
        let batch = self.config.batch_size.max(1);
        for start in (0..n).step_by(batch) {
            let b = batch.min(n - start);
            let id_t = TensorRef::from_array_view(([b, l], &ids[start * l..(start + b) * l]))
                .map_err(|e| ort_error(&spec.onnx, "building the input tensor", e))?;
            let m_t = match &spec.attention_mask {
                Some(mask_name) => Some((
                    mask_name.as_str(),
                    TensorRef::from_array_view(([b, l], &mask[start * l..(start + b) * l]))
                        .map_err(|e| ort_error(&spec.onnx, "building the mask tensor", e))?,
                )),
                None => None,
            };
            self.text.run(|session| {
                let outputs = match m_t {
                    Some((mask_name, m_t)) => {
                        session.run(ort::inputs![spec.input_ids.as_str() => id_t, mask_name => m_t])
                    }
                    None => session.run(ort::inputs![spec.input_ids.as_str() => id_t]),
                }
                .map_err(|e| ort_error(&spec.onnx, "running the text encoder", e))?;
                rows(&outputs, &spec.output, &spec.onnx, b, &mut out)
            })?;
        }
        Ok(out)
    }

    /// The text encoder's raw output (not normalised) for `texts`. A text given twice is encoded
    /// once, and on tract the texts seen before (up to [`ScorerConfig::cache_texts`] of them)
    /// come from the cache: there a text's embedding does not depend on the texts batched with
    /// it (`agent/tests/it/scorer_tract.rs`), so the cache changes no output.
    pub fn encode_texts(&self, texts: &[&str]) -> Result<Vec<Vec<f32>>, ScorerError> {
        let found: Vec<Option<Arc<[f32]>>> = {
            let cache = self.texts.lock().unwrap_or_else(PoisonError::into_inner);
            texts
                .iter()
                .map(|t| cache.by_text.get(*t).cloned())
                .collect()
        };
        let mut missing: Vec<&str> = Vec::new();
        let mut seen: HashMap<&str, usize> = HashMap::new();
        for (t, f) in texts.iter().zip(&found) {
            if f.is_none() && !seen.contains_key(t) {
                seen.insert(t, missing.len());
                missing.push(t);
            }
        }
        let mut encoded: Vec<Arc<[f32]>> = Vec::new();
        if !missing.is_empty() {
            let (ids, mask) = self.tokenize(&missing)?;
            encoded = self
                .encode_tokens(&ids, &mask, missing.len())?
                .into_iter()
                .map(Arc::from)
                .collect();
            let mut cache = self.texts.lock().unwrap_or_else(PoisonError::into_inner);
            for (t, e) in missing.iter().zip(&encoded) {
                cache.insert(t, Arc::clone(e));
            }
        }
        Ok(texts
            .iter()
            .zip(found)
            .map(|(t, f)| f.as_deref().unwrap_or_else(|| &*encoded[seen[t]]).to_vec())
            .collect())
    }

    /// The unit-length image embeddings of a floor's rooms, from the cache when the floor (its
    /// key and its images) was seen before.
    pub fn floor_embeddings(&self, floor: &FloorViews) -> Result<Arc<Vec<Vec<f32>>>, ScorerError> {
        if floor.rooms.is_empty() {
            return Err(ScorerError::NoRooms {
                key: floor.key.clone(),
            });
        }
        let mut h = std::collections::hash_map::DefaultHasher::new();
        for r in &floor.rooms {
            r.region.hash(&mut h);
            r.image.width.hash(&mut h);
            r.image.height.hash(&mut h);
            r.image.pixels.hash(&mut h);
        }
        let content = h.finish();
        {
            let cache = self.cache.lock().unwrap_or_else(|p| p.into_inner());
            if let Some(c) = cache
                .iter()
                .find(|c| c.key == floor.key && c.content == content)
            {
                return Ok(Arc::clone(&c.embeddings));
            }
        }
        let images: Vec<&RgbImage> = floor.rooms.iter().map(|r| &r.image).collect();
        let mut emb = self.encode_images(&images)?;
        for e in &mut emb {
            l2_normalise(e);
        }
        let emb = Arc::new(emb);
        let mut cache = self.cache.lock().unwrap_or_else(|p| p.into_inner());
        cache.retain(|c| c.key != floor.key);
        cache.push_back(CachedFloor {
            key: floor.key.clone(),
            content,
            embeddings: Arc::clone(&emb),
        });
        while cache.len() > self.config.cache_floors.max(1) {
            cache.pop_front();
        }
        Ok(emb)
    }

    /// For each text, the scaled cosine similarities to the floor's rooms (the softmax's input).
    ///
    /// # Errors
    ///
    /// The encoders' errors, and [`ScorerError::Model`] when the text and image embeddings
    /// differ in size (graphs with dynamic output shapes get past the check at opening).
    pub fn logits(&self, floor: &FloorViews, texts: &[&str]) -> Result<Vec<Vec<f32>>, ScorerError> {
        let rooms = self.floor_embeddings(floor)?;
        let mut text_emb = self.encode_texts(texts)?;
        let scale = self.manifest.logit_scale;
        let image_dim = rooms.first().map_or(0, Vec::len);
        if let Some(t) = text_emb.iter().find(|t| t.len() != image_dim) {
            return Err(embedding_mismatch(&self.manifest, t.len(), image_dim));
        }
        Ok(text_emb
            .iter_mut()
            .map(|t| {
                l2_normalise(t);
                rooms
                    .iter()
                    .map(|r| scale * r.iter().zip(t.iter()).map(|(a, b)| a * b).sum::<f32>())
                    .collect()
            })
            .collect())
    }
}

impl Scorer for OnnxScorer {
    fn name(&self) -> &str {
        &self.manifest.name
    }

    fn provenance(&self) -> Option<&super::Provenance> {
        self.manifest.provenance.as_ref()
    }

    fn score_batch(
        &self,
        floor: &FloorViews,
        texts: &[&str],
    ) -> Result<Vec<Vec<f32>>, ScorerError> {
        Ok(self
            .logits(floor, texts)?
            .iter()
            .map(|l| softmax(l))
            .collect())
    }

    fn similarities(
        &self,
        floor: &FloorViews,
        texts: &[&str],
    ) -> Result<Vec<Vec<f32>>, ScorerError> {
        self.logits(floor, texts)
    }
}

/// The rows of the text encoder's embedding table (when its graph shows one), checked to hold
/// every token id the tokenizer can give and the padding id: an id past the table would be an
/// index out of range inside the runtime, where tract aborts the process.
fn check_token_table(
    manifest: &Manifest,
    tokenizer: &Tokenizer,
) -> Result<Option<u64>, ScorerError> {
    let spec = &manifest.text;
    let Some((table, rows)) = super::graph::token_table(&spec.onnx, &spec.input_ids)
        .map_err(|e| model_error(&spec.onnx, e))?
    else {
        return Ok(None);
    };
    let largest = tokenizer.get_vocab(true).into_values().max().unwrap_or(0);
    let pad = spec.pad_id;
    for (what, id) in [("token id", largest), ("pad_id", pad)] {
        if u64::from(id) >= rows {
            return Err(ScorerError::Tokenizer {
                path: spec.tokenizer.clone(),
                message: format!(
                    "its largest {what} is {id}, but the text encoder {} embeds ids 0 to {} \
                     only (its table {table:?} has {rows} rows): the tokenizer and the encoder \
                     are not one model's",
                    spec.onnx.display(),
                    rows.saturating_sub(1)
                ),
            });
        }
    }
    Ok(Some(rows))
}

fn load_tokenizer(manifest: &Manifest) -> Result<Tokenizer, ScorerError> {
    let spec = &manifest.text;
    let err = |message: String| ScorerError::Tokenizer {
        path: spec.tokenizer.clone(),
        message,
    };
    let mut tokenizer = Tokenizer::from_file(&spec.tokenizer).map_err(|e| err(e.to_string()))?;
    let pad_token = match &spec.pad_token {
        Some(t) => t.clone(),
        None => tokenizer
            .id_to_token(spec.pad_id)
            .ok_or_else(|| err(format!("pad_id {} is not in the vocabulary", spec.pad_id)))?,
    };
    tokenizer.with_padding(Some(PaddingParams {
        strategy: PaddingStrategy::Fixed(spec.context_length),
        direction: PaddingDirection::Right,
        pad_to_multiple_of: None,
        pad_id: spec.pad_id,
        pad_type_id: 0,
        pad_token,
    }));
    tokenizer
        .with_truncation(Some(TruncationParams {
            max_length: spec.context_length,
            ..TruncationParams::default()
        }))
        .map_err(|e| err(e.to_string()))?;
    Ok(tokenizer)
}

fn open_session(
    rt: &super::runtime::Runtime,
    path: &PathBuf,
    config: &ScorerConfig,
) -> Result<Session, ScorerError> {
    let mut builder =
        Session::builder(&rt.env).map_err(|e| ort_error(path, "creating a session", e))?;
    // The error of a builder option carries the builder back for recovery; keep its code and
    // message.
    let option_err = |e: ort::Error<ort::session::builder::SessionBuilder>| {
        let plain = ort::Error::new_with_code(e.code(), e.message());
        ort_error(path, "setting the session's threads", plain)
    };
    // Every graph optimisation, ONNX Runtime's default; behind `ort`'s API tract evaluates the
    // graph as written (its generic operators, no fused kernels) unless the session asks for
    // it, which made its text encoder 2.3 times slower.
    builder = builder
        .with_optimization_level(GraphOptimizationLevel::All)
        .map_err(|e| {
            let plain = ort::Error::new_with_code(e.code(), e.message());
            ort_error(path, "setting the session's optimisation level", plain)
        })?;
    if matches!(rt.info, BackendInfo::OnnxRuntime { .. }) {
        // One inter-op thread, as sequential execution uses no more (Python's onnxruntime is
        // measured with the same options).
        builder = builder.with_inter_threads(1).map_err(option_err)?;
        if config.intra_threads > 0 {
            builder = builder
                .with_intra_threads(config.intra_threads)
                .map_err(option_err)?;
        }
    }
    builder
        .commit_from_file(path)
        .map_err(|e| ort_error(path, "loading the graph", e))
}

fn check_names(
    session: &Session,
    path: &Path,
    inputs: &[&str],
    output: &str,
) -> Result<(), ScorerError> {
    let have_in: Vec<&str> = session.inputs().iter().map(|i| i.name()).collect();
    for want in inputs {
        if !have_in.contains(want) {
            return Err(model_error(
                path,
                format!("no input named {want:?} (inputs: {have_in:?})"),
            ));
        }
    }
    if have_in.len() != inputs.len() {
        return Err(model_error(
            path,
            format!("the graph takes inputs {have_in:?}; the manifest names {inputs:?}"),
        ));
    }
    let have_out: Vec<&str> = session.outputs().iter().map(|o| o.name()).collect();
    if !have_out.contains(&output) {
        return Err(model_error(
            path,
            format!("no output named {output:?} (outputs: {have_out:?})"),
        ));
    }
    Ok(())
}

/// The fixed size of dimension `i` of a graph input or output's declared shape, if it has one.
fn declared_dim(outlets: &[ort::value::Outlet], name: &str, i: usize) -> Option<i64> {
    let shape = outlets
        .iter()
        .find(|o| o.name() == name)?
        .dtype()
        .tensor_shape()?;
    shape.get(i).copied().filter(|&d| d > 0)
}

/// Refuses a manifest whose image size the image graph does not take, and two graphs whose
/// embeddings differ in size, where the graphs declare those dimensions. Otherwise the first
/// would fail inside the runtime in its words, and the second would compare vectors of
/// different lengths.
fn check_shapes(manifest: &Manifest, image: &Session, text: &Session) -> Result<(), ScorerError> {
    let spec = &manifest.image;
    for axis in [2, 3] {
        if let Some(d) = declared_dim(image.inputs(), &spec.input, axis)
            && d != i64::from(spec.size)
        {
            return Err(model_error(
                &spec.onnx,
                format!(
                    "its input {:?} takes {d} x {d} images, but the manifest's image.size is {}",
                    spec.input, spec.size
                ),
            ));
        }
    }
    let image_dim = declared_dim(image.outputs(), &spec.output, 1);
    let text_dim = declared_dim(text.outputs(), &manifest.text.output, 1);
    if let (Some(i), Some(t)) = (image_dim, text_dim)
        && i != t
    {
        return Err(embedding_mismatch(manifest, t as usize, i as usize));
    }
    Ok(())
}

fn embedding_mismatch(manifest: &Manifest, text_dim: usize, image_dim: usize) -> ScorerError {
    model_error(
        &manifest.text.onnx,
        format!(
            "its embeddings have {text_dim} values, those of the image encoder {} have \
             {image_dim}: the two graphs are not one model's",
            manifest.image.onnx.display()
        ),
    )
}

/// Appends the rows of a `[b, D]` f32 output to `out`.
fn rows(
    outputs: &ort::session::SessionOutputs<'_>,
    name: &str,
    path: &Path,
    b: usize,
    out: &mut Vec<Vec<f32>>,
) -> Result<(), ScorerError> {
    let value = outputs
        .get(name)
        .ok_or_else(|| model_error(path, format!("no output {name:?}")))?;
    let (shape, data) = value
        .try_extract_tensor::<f32>()
        .map_err(|e| ort_error(path, "reading an output as f32", e))?;
    let dims: Vec<i64> = shape.iter().copied().collect();
    if dims.len() != 2 || dims[0] as usize != b {
        return Err(model_error(
            path,
            format!("output {name:?} has shape {dims:?}, expected [{b}, D]"),
        ));
    }
    let d = dims[1] as usize;
    out.extend(data.chunks(d).map(|c| c.to_vec()));
    Ok(())
}
