//! A file written under a temporary name beside its destination and renamed into place when
//! complete; removed when dropped before that. The recorders' view of [`atomicio`].

use std::path::Path;

use episode_events::SinkError;

/// The temporary path of a file being written, and where it goes when complete: an
/// [`atomicio::PendingFile`] whose errors are the sink's.
#[derive(Debug)]
pub(crate) struct TempFile {
    sink: &'static str,
    file: atomicio::PendingFile,
}

impl TempFile {
    /// Creates an empty hidden temporary file in `dest`'s folder (which must exist).
    pub(crate) fn new(sink: &'static str, dest: &Path) -> Result<TempFile, SinkError> {
        let file = atomicio::PendingFile::new(dest).map_err(|e| {
            let action = match e {
                atomicio::Error::NotAFolder { .. } => "cannot write into the folder of",
                _ => "cannot write",
            };
            sink_error(sink, action, dest, e)
        })?;
        Ok(TempFile { sink, file })
    }

    /// The temporary path to write to.
    pub(crate) fn path(&self) -> &Path {
        self.file.path()
    }

    /// The final path.
    pub(crate) fn dest(&self) -> &Path {
        self.file.dest()
    }

    /// Syncs the written file to disk and renames it to its final name.
    pub(crate) fn persist(self) -> Result<(), SinkError> {
        let sink = self.sink;
        self.file.persist().map_err(|e| {
            let action = match &e {
                atomicio::Error::Io { action: "sync", .. } => "cannot sync",
                _ => "cannot rename into",
            };
            let path = e.path().to_path_buf();
            sink_error(sink, action, &path, e)
        })
    }
}

/// An atomic write's error as the sink's [`SinkError::Io`].
fn sink_error(
    sink: &'static str,
    action: &'static str,
    path: &Path,
    e: atomicio::Error,
) -> SinkError {
    SinkError::Io {
        sink,
        action,
        path: path.to_path_buf(),
        source: e.into_io(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::fs;

    #[test]
    fn persist_renames_and_drop_removes() {
        let dir = tempfile::tempdir().unwrap();
        let dest = dir.path().join("a.bin");
        let t = TempFile::new("test", &dest).unwrap();
        assert_eq!(t.path().parent(), Some(dir.path()));
        fs::write(t.path(), b"x").unwrap();
        t.persist().unwrap();
        assert_eq!(fs::read(&dest).unwrap(), b"x");

        let dest2 = dir.path().join("b.bin");
        let t = TempFile::new("test", &dest2).unwrap();
        fs::write(t.path(), b"y").unwrap();
        let tmp = t.path().to_path_buf();
        drop(t);
        assert!(!tmp.exists());
        assert!(!dest2.exists());
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn a_missing_folder_is_a_clear_error() {
        let err = TempFile::new("test", Path::new("/nonexistent-dir/x/a.rrd")).unwrap_err();
        let text = episode_events::error_chain(&err);
        assert!(
            text.contains("a.rrd") && text.contains("is not a folder"),
            "{text}"
        );
        // The message names the file once and leaves the cause to the chain.
        assert!(!err.to_string().contains("is not a folder"), "{err}");
        let dir = tempfile::tempdir().unwrap();
        let err = TempFile::new("test", dir.path()).unwrap_err();
        assert!(
            episode_events::error_chain(&err).contains("folder"),
            "{err}"
        );
    }
}
