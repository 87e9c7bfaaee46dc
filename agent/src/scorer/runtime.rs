//! The process-wide inference backend behind `ort`.
//!
//! `ort` is built with `alternative-backend`: the C API table it calls is chosen at run time,
//! once per process. Two backends:
//!
//! - **tract** (`ort-tract`, pure Rust): always available, so every command works on a fresh
//!   machine with nothing installed;
//! - **ONNX Runtime**, opened from a shared library file (the PyPI wheel's
//!   `onnxruntime/capi/libonnxruntime.so.*` works): faster, and needed for large models such as
//!   LongCLIP.
//!
//! [`BackendChoice::Auto`] (the default) takes ONNX Runtime when the environment variable
//! `ORT_DYLIB_PATH` names a library, and tract otherwise. `SWPC_ORT_BACKEND` (`tract`,
//! `onnxruntime` or `auto`) overrides the choice from the environment. A library path that does
//! not exist or is not ONNX Runtime is an error, never a silent fallback.

use std::path::PathBuf;
use std::sync::{Mutex, OnceLock};

use serde::{Deserialize, Serialize};

use super::{ScorerError, ort_dylib};

/// Which backend to run the ONNX graphs on.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BackendChoice {
    /// ONNX Runtime when `ORT_DYLIB_PATH` is set, tract otherwise.
    #[default]
    Auto,
    /// The pure-Rust tract backend.
    Tract,
    /// ONNX Runtime from this shared library, or from `ORT_DYLIB_PATH` when `None`.
    OnnxRuntime(Option<PathBuf>),
}

impl BackendChoice {
    /// The choice the environment asks for: `SWPC_ORT_BACKEND` if set, else `Auto`.
    pub fn from_env() -> Result<BackendChoice, ScorerError> {
        match std::env::var("SWPC_ORT_BACKEND").ok().as_deref() {
            None | Some("") | Some("auto") => Ok(BackendChoice::Auto),
            Some("tract") => Ok(BackendChoice::Tract),
            Some("onnxruntime") | Some("ort") => Ok(BackendChoice::OnnxRuntime(None)),
            Some(other) => Err(ScorerError::Backend {
                message: format!(
                    "SWPC_ORT_BACKEND={other:?}: expected \"auto\", \"tract\" or \"onnxruntime\""
                ),
            }),
        }
    }
}

/// The backend in use.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub enum BackendInfo {
    /// tract, pure Rust.
    Tract,
    /// ONNX Runtime from a shared library.
    OnnxRuntime {
        /// The library file.
        path: PathBuf,
        /// Its version.
        version: String,
    },
}

impl std::fmt::Display for BackendInfo {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            BackendInfo::Tract => write!(f, "tract"),
            BackendInfo::OnnxRuntime { version, .. } => write!(f, "onnxruntime {version}"),
        }
    }
}

/// The backend and its `ort` environment, set up once.
pub(crate) struct Runtime {
    pub env: ort::environment::Environment,
    pub info: BackendInfo,
}

static RUNTIME: OnceLock<Runtime> = OnceLock::new();
static INIT: Mutex<()> = Mutex::new(());

fn resolve(choice: &BackendChoice) -> Result<BackendChoice, ScorerError> {
    let from_env = || {
        std::env::var_os("ORT_DYLIB_PATH")
            .filter(|p| !p.is_empty())
            .map(PathBuf::from)
    };
    Ok(match choice {
        BackendChoice::Auto => match from_env() {
            Some(p) => BackendChoice::OnnxRuntime(Some(p)),
            None => BackendChoice::Tract,
        },
        BackendChoice::Tract => BackendChoice::Tract,
        BackendChoice::OnnxRuntime(Some(p)) => BackendChoice::OnnxRuntime(Some(p.clone())),
        BackendChoice::OnnxRuntime(None) => match from_env() {
            Some(p) => BackendChoice::OnnxRuntime(Some(p)),
            None => {
                return Err(ScorerError::Backend {
                    message:
                        "ONNX Runtime was asked for but ORT_DYLIB_PATH is not set; point it at \
                              libonnxruntime.so (the PyPI wheel `onnxruntime` ships one in \
                              onnxruntime/capi/)"
                            .to_string(),
                });
            }
        },
    })
}

/// The process's runtime, set up with `choice` on first use. Later calls return the same
/// runtime; asking for a different backend then is an error, since `ort` can use only one C API
/// per process.
pub(crate) fn runtime(choice: &BackendChoice) -> Result<&'static Runtime, ScorerError> {
    let want = resolve(choice)?;
    let _guard = INIT.lock().unwrap_or_else(|p| p.into_inner());
    if let Some(rt) = RUNTIME.get() {
        let same = match (&want, &rt.info) {
            (BackendChoice::Tract, BackendInfo::Tract) => true,
            (BackendChoice::OnnxRuntime(Some(p)), BackendInfo::OnnxRuntime { path, .. }) => {
                p == path
            }
            _ => false,
        };
        if same || *choice == BackendChoice::Auto {
            return Ok(rt);
        }
        return Err(ScorerError::Backend {
            message: format!(
                "this process already runs models on {}; one backend per process",
                rt.info
            ),
        });
    }
    let info = match want {
        BackendChoice::OnnxRuntime(Some(path)) => {
            let lib = ort_dylib::open(&path)?;
            ort::set_api(lib.api);
            BackendInfo::OnnxRuntime {
                path,
                version: lib.version,
            }
        }
        _ => {
            ort::set_api(ort_tract::api());
            BackendInfo::Tract
        }
    };
    let env = ort::init()
        .with_name("swpc")
        .with_telemetry(false)
        .build()
        .map_err(|e| ScorerError::Environment {
            backend: info.to_string(),
            source: Box::new(e),
        })?;
    Ok(RUNTIME.get_or_init(|| Runtime { env, info }))
}

/// The backend this process runs models on, once one has been set up.
pub fn current_backend() -> Option<BackendInfo> {
    RUNTIME.get().map(|r| r.info.clone())
}
