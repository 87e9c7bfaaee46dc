//! A file written under a temporary name beside its destination and renamed into place when
//! complete; removed when dropped before that.

use std::fs;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use episode_events::SinkError;

/// Tells apart the temporary files of several sinks of one process writing into one folder.
static NEXT_ID: AtomicU64 = AtomicU64::new(0);

/// The temporary path of a file being written, and where it goes when complete.
#[derive(Debug)]
pub(crate) struct TempFile {
    sink: &'static str,
    tmp: PathBuf,
    dest: PathBuf,
    armed: bool,
}

impl TempFile {
    /// Chooses a temporary name in `dest`'s folder (which must exist). Creates nothing.
    pub(crate) fn new(sink: &'static str, dest: &Path) -> Result<TempFile, SinkError> {
        let invalid = |reason: &str| SinkError::Io {
            sink,
            action: "cannot write",
            path: dest.to_path_buf(),
            source: std::io::Error::new(std::io::ErrorKind::InvalidInput, reason.to_owned()),
        };
        let name = dest
            .file_name()
            .ok_or_else(|| invalid("the path names no file"))?
            .to_string_lossy()
            .into_owned();
        let dir = match dest.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        if !dir.is_dir() {
            return Err(SinkError::Io {
                sink,
                action: "cannot write into the folder of",
                path: dest.to_path_buf(),
                source: std::io::Error::new(
                    std::io::ErrorKind::NotFound,
                    format!("{} is not a folder", dir.display()),
                ),
            });
        }
        if dest.is_dir() {
            return Err(invalid("the path is a folder"));
        }
        let id = NEXT_ID.fetch_add(1, Ordering::Relaxed);
        let tmp = dir.join(format!(".{name}.{}-{id}.partial", std::process::id()));
        Ok(TempFile {
            sink,
            tmp,
            dest: dest.to_path_buf(),
            armed: true,
        })
    }

    /// The temporary path to write to.
    pub(crate) fn path(&self) -> &Path {
        &self.tmp
    }

    /// The final path.
    pub(crate) fn dest(&self) -> &Path {
        &self.dest
    }

    /// Syncs the written file to disk and renames it to its final name.
    pub(crate) fn persist(mut self) -> Result<(), SinkError> {
        let io = |action, path: &Path, source| SinkError::Io {
            sink: self.sink,
            action,
            path: path.to_path_buf(),
            source,
        };
        // The data must be on disk before the rename is, or a crash could leave a final name
        // pointing at an empty file.
        fs::File::open(&self.tmp)
            .and_then(|f| f.sync_all())
            .map_err(|e| io("cannot sync", &self.tmp, e))?;
        fs::rename(&self.tmp, &self.dest).map_err(|e| io("cannot rename into", &self.dest, e))?;
        self.armed = false;
        Ok(())
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        if self.armed {
            // Nothing useful can be done if removal fails (the folder went away, say): the
            // final name was never written, which is what matters.
            let _ = fs::remove_file(&self.tmp);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
        assert!(err.to_string().contains("is not a folder"), "{err}");
        let dir = tempfile::tempdir().unwrap();
        let err = TempFile::new("test", dir.path()).unwrap_err();
        assert!(err.to_string().contains("folder"), "{err}");
    }
}
