//! Files and folders written whole or not at all.
//!
//! Every writer here puts its data under a hidden temporary name in the destination's own
//! folder (`.NAME.XXXXXX.partial`, so that the final rename never crosses a file system), syncs
//! it to disk, renames it to its final name and syncs the folder. A reader, or a machine that
//! crashes, sees either the earlier destination or the whole new one, never half of it.
//!
//! - [`write`] and [`write_with`]: a file's bytes, given or produced into a buffered writer.
//! - [`PendingFile`]: a temporary file for a writer that opens the path itself (a recorder
//!   library), renamed by [`PendingFile::persist`].
//! - [`PendingDir`]: a temporary folder filled file by file, then renamed into place by
//!   [`PendingDir::persist`], replacing an earlier folder of the same name.
//!
//! A temporary that is dropped before it is persisted is removed, so a failed write leaves the
//! folder as it was; a killed process leaves at most its hidden `.partial` temporary, which
//! [`is_partial`] recognises.
//!
//! Outputs go only to regular files: a destination that is a FIFO, a device or a socket is
//! refused ([`Error::NotARegularFile`]), since the rename would replace it (as root, writing
//! to `/dev/null` would replace the system's), and a symbolic link is followed to the regular
//! file it names, which is written in its place, the link kept. Inputs are read only from
//! regular files too ([`read`], [`read_to_string`], [`check_input`]): opening a FIFO for
//! reading blocks until a writer comes, which a program would wait for forever.

use std::fs;
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// The ending of every temporary name.
pub const PARTIAL_SUFFIX: &str = ".partial";

/// What can go wrong writing a file or folder atomically.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The destination names no file or folder (an empty path, or one ending in `..`).
    #[error("{}: the path names no file", path.display())]
    NoFileName {
        /// The destination.
        path: PathBuf,
    },
    /// The folder the destination would go in does not exist or is not a folder.
    #[error("{}: {} is not a folder", path.display(), dir.display())]
    NotAFolder {
        /// The destination.
        path: PathBuf,
        /// Its folder.
        dir: PathBuf,
    },
    /// A file's destination is a folder.
    #[error("{}: the path is a folder", path.display())]
    IsAFolder {
        /// The destination.
        path: PathBuf,
    },
    /// The path names something other than a regular file (a FIFO, a device, a socket), or a
    /// link that leads to none.
    #[error("{}: {what}, not a regular file", path.display())]
    NotARegularFile {
        /// The path.
        path: PathBuf,
        /// What it is, in words ("a FIFO (named pipe)").
        what: String,
    },
    /// An operation of the file system failed.
    #[error("cannot {action} {}", path.display())]
    Io {
        /// What was being done ("create a temporary file in", "sync", "rename into").
        action: &'static str,
        /// The file or folder it was done to.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: io::Error,
    },
}

impl Error {
    /// The file or folder the error is about.
    pub fn path(&self) -> &Path {
        match self {
            Error::NoFileName { path }
            | Error::NotAFolder { path, .. }
            | Error::IsAFolder { path }
            | Error::NotARegularFile { path, .. }
            | Error::Io { path, .. } => path,
        }
    }

    /// The error as an operating-system error, for callers whose own error type holds a path
    /// and an [`io::Error`]: the system's error itself, or the reason as an error of kind
    /// [`io::ErrorKind::InvalidInput`] or [`io::ErrorKind::NotFound`].
    pub fn into_io(self) -> io::Error {
        match self {
            Error::Io { source, .. } => source,
            Error::NoFileName { .. } => {
                io::Error::new(io::ErrorKind::InvalidInput, "the path names no file")
            }
            Error::IsAFolder { .. } => {
                io::Error::new(io::ErrorKind::InvalidInput, "the path is a folder")
            }
            Error::NotARegularFile { what, .. } => io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("{what}, not a regular file"),
            ),
            Error::NotAFolder { dir, .. } => io::Error::new(
                io::ErrorKind::NotFound,
                format!("{} is not a folder", dir.display()),
            ),
        }
    }
}

/// The [`Error::Io`] of `action` on `path`, for `map_err`.
fn io_error(action: &'static str, path: &Path) -> impl FnOnce(io::Error) -> Error + use<> {
    let path = path.to_path_buf();
    move |source| Error::Io {
        action,
        path,
        source,
    }
}

/// Whether `path` names a temporary of this crate (a hidden name ending in `.partial`): one
/// being written, or one a killed process left behind.
pub fn is_partial(path: &Path) -> bool {
    path.file_name()
        .and_then(|n| n.to_str())
        .is_some_and(|n| n.starts_with('.') && n.ends_with(PARTIAL_SUFFIX))
}

/// The destination's file name and folder (`.` for a bare name), the folder checked to exist.
fn split(dest: &Path) -> Result<(String, PathBuf), Error> {
    let name = dest
        .file_name()
        .ok_or_else(|| Error::NoFileName {
            path: dest.to_path_buf(),
        })?
        .to_string_lossy()
        .into_owned();
    let dir = match dest.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if !dir.is_dir() {
        return Err(Error::NotAFolder {
            path: dest.to_path_buf(),
            dir,
        });
    }
    Ok((name, dir))
}

/// What a file system entry of type `t` is, in words, when it is neither a regular file, a
/// folder nor a link.
fn kind_words(t: fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "a FIFO (named pipe)";
        }
        if t.is_char_device() {
            return "a character device";
        }
        if t.is_block_device() {
            return "a block device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    let _ = t;
    "a special file"
}

/// Where a file written to `dest` goes: `dest` itself when nothing or a regular file is there,
/// the regular file a symbolic link leads to when `dest` is one (so the link is kept), and an
/// error for anything else: a folder, a FIFO, a device, a socket, a link that leads nowhere.
fn resolve_dest(dest: &Path) -> Result<PathBuf, Error> {
    let meta = match fs::symlink_metadata(dest) {
        Ok(m) => m,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(dest.to_path_buf()),
        Err(e) => return Err(io_error("inspect", dest)(e)),
    };
    let t = meta.file_type();
    if t.is_file() {
        return Ok(dest.to_path_buf());
    }
    if t.is_dir() {
        return Err(Error::IsAFolder {
            path: dest.to_path_buf(),
        });
    }
    if t.is_symlink() {
        let target = fs::canonicalize(dest).map_err(|e| Error::NotARegularFile {
            path: dest.to_path_buf(),
            what: format!("a symbolic link that leads to no file ({e})"),
        })?;
        let target_type = fs::metadata(&target)
            .map_err(io_error("inspect", &target))?
            .file_type();
        if target_type.is_file() {
            return Ok(target);
        }
        let what = if target_type.is_dir() {
            "a folder".to_string()
        } else {
            kind_words(target_type).to_string()
        };
        return Err(Error::NotARegularFile {
            path: dest.to_path_buf(),
            what: format!("a symbolic link to {} ({what})", target.display()),
        });
    }
    Err(Error::NotARegularFile {
        path: dest.to_path_buf(),
        what: kind_words(t).to_string(),
    })
}

/// The folder and the name of a file destination, checked: the folder exists and the
/// destination is nothing yet or a regular file (a link is followed to the file it names).
fn file_dest(dest: &Path) -> Result<(PathBuf, String, PathBuf), Error> {
    split(dest)?;
    let dest = resolve_dest(dest)?;
    let (name, dir) = split(&dest)?;
    Ok((dir, name, dest))
}

/// Checks that `path` can be read as an input: it is a regular file (or a link to one). A FIFO,
/// a device, a socket or a folder is refused before it is opened, since opening a FIFO waits
/// for a writer and reading a device may never end.
///
/// # Errors
///
/// [`Error::Io`] when the path cannot be inspected (it does not exist, a link loops),
/// [`Error::IsAFolder`] for a folder, [`Error::NotARegularFile`] for anything else.
pub fn check_input(path: &Path) -> Result<(), Error> {
    let meta = fs::metadata(path).map_err(io_error("read", path))?;
    let t = meta.file_type();
    if t.is_file() {
        Ok(())
    } else if t.is_dir() {
        Err(Error::IsAFolder {
            path: path.to_path_buf(),
        })
    } else {
        Err(Error::NotARegularFile {
            path: path.to_path_buf(),
            what: kind_words(t).to_string(),
        })
    }
}

/// Reads a whole regular file ([`check_input`] first).
///
/// # Errors
///
/// As [`check_input`]; [`Error::Io`] when reading fails.
pub fn read(path: &Path) -> Result<Vec<u8>, Error> {
    check_input(path)?;
    fs::read(path).map_err(io_error("read", path))
}

/// Reads a whole regular file as UTF-8 text ([`check_input`] first).
///
/// # Errors
///
/// As [`read`]; [`Error::Io`] of kind [`io::ErrorKind::InvalidData`] when the file is not
/// UTF-8.
pub fn read_to_string(path: &Path) -> Result<String, Error> {
    check_input(path)?;
    fs::read_to_string(path).map_err(io_error("read", path))
}

/// A new empty temporary file `.NAME.XXXXXX.partial` in `dir`, readable like any file the user
/// writes (temporary files are private by default).
fn temp_file_in(dir: &Path, name: &str) -> Result<tempfile::NamedTempFile, Error> {
    let prefix = format!(".{name}.");
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix).suffix(PARTIAL_SUFFIX);
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(fs::Permissions::from_mode(0o644));
    }
    builder
        .tempfile_in(dir)
        .map_err(io_error("create a temporary file in", dir))
}

/// Syncs a folder, so that a rename into it is on disk. Folders cannot be opened for syncing
/// on every system; where they cannot, the rename is as durable as the system makes it.
fn sync_dir(dir: &Path) -> Result<(), Error> {
    #[cfg(unix)]
    {
        fs::File::open(dir)
            .and_then(|f| f.sync_all())
            .map_err(io_error("sync", dir))?;
    }
    #[cfg(not(unix))]
    let _ = dir;
    Ok(())
}

/// Writes `bytes` to `path` whole or not at all (see the crate documentation), replacing an
/// earlier file.
///
/// # Errors
///
/// [`Error::NotAFolder`] when `path`'s folder does not exist, [`Error::IsAFolder`] when `path`
/// is a folder, [`Error::NotARegularFile`] when it is a FIFO, a device, a socket or a link to
/// none of a regular file, [`Error::NoFileName`] when it names no file, [`Error::Io`] when
/// writing, syncing or renaming fails.
pub fn write(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    write_with(path, |w| w.write_all(bytes))
}

/// Like [`write`], with the content produced by `fill` into a buffered writer.
///
/// # Errors
///
/// As [`write`]; an error of `fill` is an [`Error::Io`] on the temporary file.
pub fn write_with(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> Result<(), Error> {
    let (dir, name, path) = file_dest(path)?;
    let tmp = temp_file_in(&dir, &name)?;
    {
        let mut w = io::BufWriter::new(tmp.as_file());
        fill(&mut w).map_err(io_error("write", tmp.path()))?;
        w.flush().map_err(io_error("write", tmp.path()))?;
    }
    // The data must be on disk before the rename is, or a crash could leave the final name
    // pointing at an empty file.
    tmp.as_file()
        .sync_all()
        .map_err(io_error("sync", tmp.path()))?;
    tmp.persist(&path)
        .map_err(|e| io_error("rename into", &path)(e.error))?;
    sync_dir(&dir)
}

/// A temporary file beside its destination, for a writer that opens the path itself: it
/// writes [`PendingFile::path`], then [`PendingFile::persist`] renames it into place. Dropped
/// before that, the temporary is removed and the destination untouched.
#[derive(Debug)]
pub struct PendingFile {
    tmp: tempfile::TempPath,
    dest: PathBuf,
    dir: PathBuf,
}

impl PendingFile {
    /// Creates an empty temporary file `.NAME.XXXXXX.partial` in `dest`'s folder, which must
    /// exist (when `dest` is a link to a regular file, in that file's folder).
    ///
    /// # Errors
    ///
    /// [`Error::NotAFolder`], [`Error::IsAFolder`], [`Error::NotARegularFile`],
    /// [`Error::NoFileName`] as for [`write`]; [`Error::Io`] when the temporary cannot be
    /// created.
    pub fn new(dest: &Path) -> Result<PendingFile, Error> {
        let (dir, name, dest) = file_dest(dest)?;
        let tmp = temp_file_in(&dir, &name)?.into_temp_path();
        Ok(PendingFile { tmp, dest, dir })
    }

    /// The temporary path to write to.
    pub fn path(&self) -> &Path {
        &self.tmp
    }

    /// The final path (the regular file a link given as the destination leads to).
    pub fn dest(&self) -> &Path {
        &self.dest
    }

    /// Syncs the written file to disk, renames it to its final name (replacing an earlier
    /// file) and syncs the folder.
    ///
    /// # Errors
    ///
    /// [`Error::Io`] when syncing or renaming fails; the temporary is then removed.
    pub fn persist(self) -> Result<(), Error> {
        fs::File::open(&self.tmp)
            .and_then(|f| f.sync_all())
            .map_err(io_error("sync", &self.tmp))?;
        self.tmp
            .persist(&self.dest)
            .map_err(|e| io_error("rename into", &self.dest)(e.error))?;
        sync_dir(&self.dir)
    }
}

/// Tells apart the set-aside names of several folders one process replaces at once.
static NEXT_ASIDE: AtomicU64 = AtomicU64::new(0);

/// A temporary folder beside its destination, filled through [`PendingDir::path`], then
/// renamed into place by [`PendingDir::persist`]. Dropped before that, it is removed with
/// everything in it and the destination is untouched.
#[derive(Debug)]
pub struct PendingDir {
    tmp: tempfile::TempDir,
    name: String,
    dest: PathBuf,
    dir: PathBuf,
}

impl PendingDir {
    /// Creates an empty temporary folder `.NAME.XXXXXX.partial` in `dest`'s folder, which must
    /// exist, readable like any folder the user makes (temporary folders are private).
    ///
    /// # Errors
    ///
    /// [`Error::NotAFolder`] and [`Error::NoFileName`] as for [`write`];
    /// [`Error::NotARegularFile`] when `dest` is a FIFO, a device or a socket (which
    /// [`PendingDir::persist`] would replace); [`Error::Io`] when the temporary cannot be
    /// created.
    pub fn new(dest: &Path) -> Result<PendingDir, Error> {
        let (name, dir) = split(dest)?;
        if let Ok(meta) = fs::symlink_metadata(dest) {
            let t = meta.file_type();
            if !(t.is_dir() || t.is_file() || t.is_symlink()) {
                return Err(Error::NotARegularFile {
                    path: dest.to_path_buf(),
                    what: kind_words(t).to_string(),
                });
            }
        }
        let prefix = format!(".{name}.");
        let tmp = tempfile::Builder::new()
            .prefix(&prefix)
            .suffix(PARTIAL_SUFFIX)
            .tempdir_in(&dir)
            .map_err(io_error("create a temporary folder in", &dir))?;
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            fs::set_permissions(tmp.path(), fs::Permissions::from_mode(0o755))
                .map_err(io_error("set the permissions of", tmp.path()))?;
        }
        Ok(PendingDir {
            tmp,
            name,
            dest: dest.to_path_buf(),
            dir,
        })
    }

    /// The temporary folder to write into.
    pub fn path(&self) -> &Path {
        self.tmp.path()
    }

    /// The final path.
    pub fn dest(&self) -> &Path {
        &self.dest
    }

    /// Syncs everything written in the folder, renames it to its final name and syncs the
    /// parent folder. An earlier file or folder of that name is set aside first and removed
    /// once the new one is in place; when the rename fails it is put back, so a failed write
    /// leaves the destination as it was.
    ///
    /// # Errors
    ///
    /// [`Error::Io`] when syncing, setting aside, renaming or removing the earlier folder
    /// fails.
    pub fn persist(self) -> Result<(), Error> {
        sync_tree(self.tmp.path())?;
        let aside = if fs::symlink_metadata(&self.dest).is_ok() {
            let aside = self.aside_name();
            fs::rename(&self.dest, &aside).map_err(io_error("set aside", &self.dest))?;
            Some(aside)
        } else {
            None
        };
        if let Err(e) = fs::rename(self.tmp.path(), &self.dest) {
            if let Some(aside) = &aside {
                // Nothing better can be done if this fails too: the error below names the
                // destination, and the earlier folder is still under its set-aside name.
                let _ = fs::rename(aside, &self.dest);
            }
            return Err(io_error("rename into", &self.dest)(e));
        }
        // The folder now lives under its final name; the temporary name is gone.
        let _ = self.tmp.keep();
        if let Some(aside) = aside {
            remove_any(&aside).map_err(io_error("remove", &aside))?;
        }
        sync_dir(&self.dir)
    }

    /// A hidden name in the destination's folder that nothing uses yet.
    fn aside_name(&self) -> PathBuf {
        loop {
            let n = NEXT_ASIDE.fetch_add(1, Ordering::Relaxed);
            let p = self
                .dir
                .join(format!(".{}.{}-{n}.old", self.name, std::process::id()));
            if fs::symlink_metadata(&p).is_err() {
                return p;
            }
        }
    }
}

/// Removes the temporaries (files and folders) that a killed process left directly in `dir`,
/// and returns how many. A folder that does not exist holds none. Call it only where no other
/// process is writing into `dir`: their temporaries look the same.
///
/// # Errors
///
/// [`Error::Io`] when `dir` cannot be read or a temporary cannot be removed.
pub fn remove_partials(dir: &Path) -> Result<usize, Error> {
    let entries = match fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(0),
        Err(e) => return Err(io_error("read", dir)(e)),
    };
    let mut removed = 0;
    for entry in entries {
        let path = entry.map_err(io_error("read", dir))?.path();
        if is_partial(&path) {
            remove_any(&path).map_err(io_error("remove", &path))?;
            removed += 1;
        }
    }
    Ok(removed)
}

/// Removes a file or a folder with everything in it.
fn remove_any(path: &Path) -> io::Result<()> {
    if fs::symlink_metadata(path)?.is_dir() {
        fs::remove_dir_all(path)
    } else {
        fs::remove_file(path)
    }
}

/// Syncs every file and folder below `dir`, then `dir` itself (links are not followed).
fn sync_tree(dir: &Path) -> Result<(), Error> {
    let entries = fs::read_dir(dir).map_err(io_error("read", dir))?;
    for entry in entries {
        let entry = entry.map_err(io_error("read", dir))?;
        let path = entry.path();
        let kind = entry.file_type().map_err(io_error("read", &path))?;
        if kind.is_dir() {
            sync_tree(&path)?;
        } else if kind.is_file() {
            fs::File::open(&path)
                .and_then(|f| f.sync_all())
                .map_err(io_error("sync", &path))?;
        }
    }
    sync_dir(dir)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn remove_partials_removes_left_temporaries_only() {
        let dir = tempfile::tempdir().unwrap();
        let keep = dir.path().join("scan");
        fs::create_dir(&keep).unwrap();
        fs::write(dir.path().join("a.txt"), b"kept").unwrap();
        fs::write(dir.path().join(".hidden"), b"kept").unwrap();
        // What a killed writer leaves: a file and a filled folder.
        let file = PendingFile::new(&dir.path().join("b.txt")).unwrap();
        fs::write(file.path(), b"half").unwrap();
        std::mem::forget(file);
        let folder = PendingDir::new(&dir.path().join("scan2")).unwrap();
        fs::write(folder.path().join("x"), b"half").unwrap();
        std::mem::forget(folder);
        assert_eq!(names(dir.path()).len(), 5);
        assert_eq!(remove_partials(dir.path()).unwrap(), 2);
        assert_eq!(names(dir.path()), [".hidden", "a.txt", "scan"]);
        assert_eq!(remove_partials(&dir.path().join("missing")).unwrap(), 0);
    }

    #[test]
    fn write_replaces_and_leaves_only_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.txt");
        write(&path, b"one").unwrap();
        write(&path, b"two").unwrap();
        assert_eq!(fs::read(&path).unwrap(), b"two");
        assert_eq!(names(dir.path()), ["a.txt"]);
    }

    #[test]
    fn a_failed_fill_leaves_the_earlier_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.txt");
        write(&path, b"old").unwrap();
        let err = write_with(&path, |w| {
            w.write_all(b"half")?;
            Err(io::Error::other("the producer failed"))
        })
        .unwrap_err();
        assert!(
            matches!(
                err,
                Error::Io {
                    action: "write",
                    ..
                }
            ),
            "{err}"
        );
        assert!(is_partial(err.path()), "{}", err.path().display());
        assert_eq!(fs::read(&path).unwrap(), b"old");
        assert_eq!(names(dir.path()), ["a.txt"]);
    }

    #[test]
    fn a_pending_file_is_hidden_until_persisted_and_removed_when_dropped() {
        let dir = tempfile::tempdir().unwrap();
        let dest = dir.path().join("a.bin");
        let p = PendingFile::new(&dest).unwrap();
        assert_eq!(p.path().parent(), Some(dir.path()));
        assert!(is_partial(p.path()), "{}", p.path().display());
        let name = p.path().file_name().unwrap().to_string_lossy().into_owned();
        assert!(name.starts_with(".a.bin."), "{name}");
        fs::write(p.path(), b"x").unwrap();
        assert!(!dest.exists());
        p.persist().unwrap();
        assert_eq!(fs::read(&dest).unwrap(), b"x");

        let p = PendingFile::new(&dest).unwrap();
        fs::write(p.path(), b"y").unwrap();
        let tmp = p.path().to_path_buf();
        drop(p);
        assert!(!tmp.exists());
        assert_eq!(fs::read(&dest).unwrap(), b"x");
        assert_eq!(names(dir.path()), ["a.bin"]);
    }

    #[test]
    fn bad_destinations_are_clear_errors() {
        let err = PendingFile::new(Path::new("/nonexistent-dir/x/a.rrd")).unwrap_err();
        assert!(err.to_string().contains("is not a folder"), "{err}");
        assert_eq!(err.into_io().kind(), io::ErrorKind::NotFound);
        let dir = tempfile::tempdir().unwrap();
        let err = write(dir.path(), b"x").unwrap_err();
        assert!(matches!(err, Error::IsAFolder { .. }), "{err}");
        let err = PendingDir::new(&dir.path().join("missing").join("scan")).unwrap_err();
        assert!(matches!(err, Error::NotAFolder { .. }), "{err}");
        assert!(matches!(
            write(Path::new("/"), b"x").unwrap_err(),
            Error::NoFileName { .. }
        ));
    }

    #[cfg(unix)]
    fn fifo(path: &Path) {
        let status = std::process::Command::new("mkfifo")
            .arg(path)
            .status()
            .unwrap();
        assert!(status.success());
    }

    #[cfg(unix)]
    #[test]
    fn special_files_are_never_replaced_and_links_are_written_through() {
        let dir = tempfile::tempdir().unwrap();
        let pipe = dir.path().join("pipe");
        fifo(&pipe);
        let err = write(&pipe, b"x").unwrap_err();
        assert!(matches!(err, Error::NotARegularFile { .. }), "{err}");
        assert!(
            err.to_string()
                .contains("a FIFO (named pipe), not a regular file"),
            "{err}"
        );
        assert!(matches!(
            PendingFile::new(&pipe).unwrap_err(),
            Error::NotARegularFile { .. }
        ));
        assert!(matches!(
            PendingDir::new(&pipe).unwrap_err(),
            Error::NotARegularFile { .. }
        ));
        let err = write(Path::new("/dev/null"), b"x").unwrap_err();
        assert!(err.to_string().contains("a character device"), "{err}");
        assert!(!fs::metadata("/dev/null").unwrap().file_type().is_file());

        // A link to a regular file: the file is replaced whole, the link stays a link.
        let target = dir.path().join("target.txt");
        fs::write(&target, b"old").unwrap();
        let link = dir.path().join("link.txt");
        std::os::unix::fs::symlink(&target, &link).unwrap();
        write(&link, b"new").unwrap();
        assert_eq!(fs::read(&target).unwrap(), b"new");
        assert!(
            fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        // A link to a FIFO or to nothing is refused.
        let to_pipe = dir.path().join("to-pipe");
        std::os::unix::fs::symlink(&pipe, &to_pipe).unwrap();
        let err = write(&to_pipe, b"x").unwrap_err();
        assert!(err.to_string().contains("a symbolic link to"), "{err}");
        let dangling = dir.path().join("dangling");
        std::os::unix::fs::symlink(dir.path().join("nowhere"), &dangling).unwrap();
        let err = write(&dangling, b"x").unwrap_err();
        assert!(err.to_string().contains("leads to no file"), "{err}");
        assert!(
            fs::symlink_metadata(&dangling)
                .unwrap()
                .file_type()
                .is_symlink()
        );
    }

    #[cfg(unix)]
    #[test]
    fn inputs_are_read_only_from_regular_files() {
        let dir = tempfile::tempdir().unwrap();
        let pipe = dir.path().join("pipe");
        fifo(&pipe);
        // Refused at once: opening the FIFO would wait for a writer forever.
        let err = read(&pipe).unwrap_err();
        assert!(err.to_string().contains("a FIFO (named pipe)"), "{err}");
        assert!(matches!(
            read_to_string(dir.path()).unwrap_err(),
            Error::IsAFolder { .. }
        ));
        let err = read(&dir.path().join("missing")).unwrap_err();
        assert_eq!(err.into_io().kind(), io::ErrorKind::NotFound);
        let file = dir.path().join("a.txt");
        fs::write(&file, b"text").unwrap();
        assert_eq!(read_to_string(&file).unwrap(), "text");
        assert!(check_input(Path::new("/dev/zero")).is_err());
    }

    #[test]
    fn a_pending_folder_replaces_the_earlier_one_whole() {
        let root = tempfile::tempdir().unwrap();
        let dest = root.path().join("scan");
        fs::create_dir(&dest).unwrap();
        fs::write(dest.join("stale.txt"), b"old").unwrap();

        let p = PendingDir::new(&dest).unwrap();
        assert!(is_partial(p.path()), "{}", p.path().display());
        fs::create_dir(p.path().join("sub")).unwrap();
        fs::write(p.path().join("sub").join("a.txt"), b"new").unwrap();
        assert!(dest.join("stale.txt").exists());
        p.persist().unwrap();

        assert_eq!(fs::read(dest.join("sub").join("a.txt")).unwrap(), b"new");
        assert!(!dest.join("stale.txt").exists());
        assert_eq!(names(root.path()), ["scan"]);
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let mode = fs::metadata(&dest).unwrap().permissions().mode();
            assert_eq!(mode & 0o777, 0o755);
        }
    }

    #[test]
    fn a_dropped_pending_folder_is_removed() {
        let root = tempfile::tempdir().unwrap();
        let dest = root.path().join("scan");
        let p = PendingDir::new(&dest).unwrap();
        fs::write(p.path().join("a.txt"), b"x").unwrap();
        let tmp = p.path().to_path_buf();
        drop(p);
        assert!(!tmp.exists());
        assert!(!dest.exists());
        assert!(names(root.path()).is_empty());
    }
}
