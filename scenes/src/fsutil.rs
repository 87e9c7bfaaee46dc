//! Files written whole or not at all, through [`atomicio`], with its errors as the crate's.

use std::path::Path;

use crate::error::Error;

/// The folder a file lives in (`.` for a bare file name).
pub(crate) fn parent_dir(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// An atomic write's error as the crate's [`Error::Io`] on the path it names.
pub(crate) fn atomic_error(e: atomicio::Error) -> Error {
    let path = e.path().to_path_buf();
    Error::io(path, e.into_io())
}

/// Writes `bytes` to `path` through a temporary file in the same folder, so that readers see
/// either the old file or the whole new one.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    atomicio::write(path, bytes).map_err(atomic_error)
}
