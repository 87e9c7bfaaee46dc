//! One writer per run folder: a lock file that a second process finds and names, and that a
//! killed holder leaves behind as a stale lock the next run takes over.
//!
//! The lock is `.swpc.lock` in the folder: one line of JSON with the holder's process id, the
//! kernel's start time of that process (so that a recycled process id is not mistaken for the
//! holder), when it started and its command line. It appears with its content in one step (a
//! temporary file hard-linked under the lock's name, which fails when a lock exists), and it is
//! removed when the [`RunLock`] is dropped. A lock whose process is gone is stale: a SIGKILL
//! leaves one, and the next run replaces it.

use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

use serde::{Deserialize, Serialize};

use crate::ExperimentError;

/// The lock file's name in a run folder.
pub const LOCK_FILE: &str = ".swpc.lock";

/// Who holds a lock.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct LockHolder {
    /// The process id.
    pub pid: u32,
    /// The process's start time as the kernel counts it (`/proc/<pid>/stat`, field 22), empty
    /// where there is no `/proc`.
    pub proc_start: String,
    /// When the lock was taken, seconds since the Unix epoch.
    pub since_unix_s: u64,
    /// The holder's command line.
    pub command: String,
}

impl LockHolder {
    /// This process, as a lock names its holder.
    pub fn this_process() -> LockHolder {
        let pid = std::process::id();
        LockHolder {
            pid,
            proc_start: proc_start(pid).unwrap_or_default(),
            since_unix_s: SystemTime::now()
                .duration_since(UNIX_EPOCH)
                .map_or(0, |d| d.as_secs()),
            // Arguments need not be UTF-8 (a path of another encoding): shown lossily, never a
            // panic.
            command: std::env::args_os()
                .map(|a| a.to_string_lossy().into_owned())
                .collect::<Vec<_>>()
                .join(" "),
        }
    }

    /// Whether the holder still runs. Without `/proc` there is no way to tell, and the holder
    /// is taken to be alive (the user removes a stale lock by hand).
    pub fn is_alive(&self) -> bool {
        if !Path::new("/proc/self/stat").exists() {
            return true;
        }
        match proc_start(self.pid) {
            Some(start) => self.proc_start.is_empty() || start == self.proc_start,
            None => false,
        }
    }
}

impl std::fmt::Display for LockHolder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let now = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map_or(0, |d| d.as_secs());
        write!(
            f,
            "process {} (`{}`, started {} s ago)",
            self.pid,
            self.command,
            now.saturating_sub(self.since_unix_s)
        )
    }
}

/// The start time of process `pid`: field 22 of `/proc/<pid>/stat`, counted after the command
/// name's closing parenthesis (the name itself may hold spaces and parentheses).
fn proc_start(pid: u32) -> Option<String> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    let after_name = &stat[stat.rfind(')')? + 1..];
    // Fields 3 onwards follow the name; the start time is field 22.
    after_name.split_whitespace().nth(22 - 3).map(str::to_owned)
}

/// A held lock on a run folder, released when dropped.
#[derive(Debug)]
pub struct RunLock {
    path: PathBuf,
    holder: LockHolder,
    /// The holder of a stale lock this one replaced, to tell the user.
    pub replaced: Option<LockHolder>,
}

impl RunLock {
    /// Takes the lock of the run folder `dir` (created if needed).
    ///
    /// # Errors
    ///
    /// [`ExperimentError::Locked`] when a live process holds it; IO errors.
    pub fn acquire(dir: &Path) -> Result<RunLock, ExperimentError> {
        std::fs::create_dir_all(dir).map_err(|e| ExperimentError::io(dir, e))?;
        let path = dir.join(LOCK_FILE);
        let holder = LockHolder::this_process();
        let mut line = serde_json::to_vec(&holder).map_err(|e| ExperimentError::Format {
            path: path.clone(),
            message: e.to_string(),
        })?;
        line.push(b'\n');
        let tmp = dir.join(format!(".swpc.lock.{}.partial", holder.pid));
        std::fs::write(&tmp, &line).map_err(|e| ExperimentError::io(&tmp, e))?;
        let mut replaced = None;
        let result = loop {
            match std::fs::hard_link(&tmp, &path) {
                Ok(()) => break Ok(()),
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    // Read only when it is a regular file: a FIFO under the lock's name would
                    // block the read forever.
                    let text = match std::fs::symlink_metadata(&path) {
                        Ok(m) if m.file_type().is_file() => {
                            std::fs::read_to_string(&path).unwrap_or_default()
                        }
                        _ => String::new(),
                    };
                    match serde_json::from_str::<LockHolder>(&text) {
                        Ok(other) if other.is_alive() => {
                            break Err(ExperimentError::Locked {
                                dir: dir.to_path_buf(),
                                holder: other.to_string(),
                            });
                        }
                        Ok(other) if replaced.is_none() => {
                            // Stale: its process is gone. Removed and tried once more, so that
                            // two runs that find the same stale lock do not both take it.
                            replaced = Some(other);
                            let _ = std::fs::remove_file(&path);
                        }
                        _ => {
                            break Err(ExperimentError::Locked {
                                dir: dir.to_path_buf(),
                                holder: format!(
                                    "an unreadable lock {} (remove it if no run is going on)",
                                    path.display()
                                ),
                            });
                        }
                    }
                }
                Err(e) => break Err(ExperimentError::io(&path, e)),
            }
        };
        let _ = std::fs::remove_file(&tmp);
        result.map(|()| RunLock {
            path,
            holder,
            replaced,
        })
    }

    /// The lock file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// A function that releases this lock as dropping it would, for a caller that ends the
    /// process without running destructors (a handler of Ctrl-C).
    pub fn releaser(&self) -> impl Fn() + Send + Sync + 'static {
        let (path, holder) = (self.path.clone(), self.holder.clone());
        move || release(&path, &holder)
    }
}

/// Removes the lock file `path` when `holder` holds it: a stale-lock takeover by another
/// process must survive.
fn release(path: &Path, holder: &LockHolder) {
    let ours = atomicio::read_to_string(path)
        .ok()
        .and_then(|t| serde_json::from_str::<LockHolder>(&t).ok())
        .is_some_and(|h| h == *holder);
    if ours {
        let _ = std::fs::remove_file(path);
    }
}

impl Drop for RunLock {
    fn drop(&mut self) {
        release(&self.path, &self.holder);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_lock_is_refused_and_the_first_is_released_on_drop() {
        let dir = tempfile::tempdir().unwrap();
        let lock = RunLock::acquire(dir.path()).unwrap();
        assert!(lock.path().exists());
        // Another holder that is alive: this test's own process under another record.
        let err = RunLock::acquire(dir.path()).unwrap_err();
        assert!(matches!(err, ExperimentError::Locked { .. }), "{err}");
        assert!(
            err.to_string()
                .contains(&format!("process {}", std::process::id())),
            "{err}"
        );
        drop(lock);
        assert!(!dir.path().join(LOCK_FILE).exists());
        let again = RunLock::acquire(dir.path()).unwrap();
        assert!(again.replaced.is_none());
    }

    #[test]
    fn a_lock_whose_process_is_gone_is_stale() {
        let dir = tempfile::tempdir().unwrap();
        let dead = LockHolder {
            // Beyond the kernel's largest process id (2^22).
            pid: 4_194_305,
            proc_start: "1".into(),
            since_unix_s: 0,
            command: "swpc experiment".into(),
        };
        assert!(!dead.is_alive());
        std::fs::write(
            dir.path().join(LOCK_FILE),
            serde_json::to_string(&dead).unwrap(),
        )
        .unwrap();
        let lock = RunLock::acquire(dir.path()).unwrap();
        assert_eq!(lock.replaced.as_ref(), Some(&dead));
        let garbage = tempfile::tempdir().unwrap();
        std::fs::write(garbage.path().join(LOCK_FILE), "not json").unwrap();
        let err = RunLock::acquire(garbage.path()).unwrap_err();
        assert!(err.to_string().contains("unreadable lock"), "{err}");
    }
}
