//! Opening the ONNX Runtime shared library (`libonnxruntime.so`, as the PyPI wheel `onnxruntime`
//! ships it in `onnxruntime/capi/`) and handing its C API table to `ort`.
//!
//! This is the only module with `unsafe` code: calling into a C library found at run time.
#![allow(unsafe_code)]

use std::ffi::CStr;
use std::path::Path;

use ort::sys::{ORT_API_VERSION, OrtApi, OrtApiBase};

use super::ScorerError;

/// ONNX Runtime's C API table and the version string of the library it came from.
pub(crate) struct OrtLibrary {
    /// The API table, for `ort::set_api`.
    pub api: OrtApi,
    /// The library's version ("1.31.1").
    pub version: String,
}

/// Opens the library at `path` and gets its C API at the version `ort` was built for.
pub(crate) fn open(path: &Path) -> Result<OrtLibrary, ScorerError> {
    let fail = |message: String| ScorerError::OnnxRuntimeLibrary {
        path: path.to_path_buf(),
        message,
    };
    if !path.is_file() {
        return Err(fail("no such file".to_string()));
    }
    // SAFETY: loading a shared library runs its initialisers. The caller names this file as
    // ONNX Runtime; its initialisers only set up the library's own state.
    let library = unsafe { libloading::Library::new(path) }.map_err(|e| fail(e.to_string()))?;
    // The API table holds function pointers into the library, and `ort` keeps the table for the
    // rest of the process: the library must never be unloaded, so it is leaked on purpose.
    let library: &'static libloading::Library = Box::leak(Box::new(library));
    // SAFETY: `OrtGetApiBase` is ONNX Runtime's documented entry point, with this signature
    // (`const OrtApiBase* ORT_API_CALL OrtGetApiBase(void)`, `extern "C"` on every platform
    // this builds for).
    let get_base: libloading::Symbol<'static, unsafe extern "C" fn() -> *const OrtApiBase> =
        unsafe { library.get(b"OrtGetApiBase\0") }
            .map_err(|e| fail(format!("not an ONNX Runtime library: {e}")))?;
    // SAFETY: the entry point takes no arguments and returns a pointer to a static table.
    let base = unsafe { get_base() };
    if base.is_null() {
        return Err(fail("OrtGetApiBase returned null".to_string()));
    }
    // SAFETY: `base` is non-null and points to the library's static `OrtApiBase`, which lives
    // as long as the (leaked) library.
    let base: &'static OrtApiBase = unsafe { &*base };
    // SAFETY: `GetVersionString` returns a pointer to a static NUL-terminated string.
    let version = unsafe { CStr::from_ptr((base.GetVersionString)()) }
        .to_string_lossy()
        .into_owned();
    // SAFETY: `GetApi` may be called with any version number; it returns null for versions the
    // library does not provide.
    let api = unsafe { (base.GetApi)(ORT_API_VERSION) };
    if api.is_null() {
        return Err(fail(format!(
            "ONNX Runtime {version} does not provide C API version {ORT_API_VERSION} (1.{ORT_API_VERSION} or newer is needed)"
        )));
    }
    // SAFETY: a non-null result points to the library's static API table of at least
    // `ORT_API_VERSION` entries, which is the layout of `OrtApi` in the `ort` build used here.
    let api = unsafe { (*api).clone() };
    Ok(OrtLibrary { api, version })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn missing_and_wrong_files_are_errors() {
        let e = open(Path::new("/nonexistent/libonnxruntime.so"))
            .err()
            .map(|e| e.to_string());
        assert!(
            e.as_deref().is_some_and(|e| e.contains("no such file")),
            "{e:?}"
        );
        let dir = tempfile::tempdir().expect("tempdir");
        let fake = dir.path().join("libonnxruntime.so");
        std::fs::write(&fake, b"not a library").expect("write");
        assert!(open(&fake).is_err());
    }
}
