//! The experiment's dataset: a generated synthetic dataset reused while its manifest matches
//! the configuration, regenerated otherwise, and a folder of scans the run did not generate
//! (real Matterport3D) used as it is, never overwritten.
//!
//! The data folder is locked as the run folder is, with two advisory locks (`flock`) on hidden
//! files in it, which the kernel releases when their process ends, however it ends:
//!
//! - `.swpc-data-generate.lock`, held exclusively by the one process that checks the folder and
//!   generates it: shards started together on a fresh folder take turns, and all but the first
//!   find the dataset made and reuse it (each waiting one says for whom it waits);
//! - `.swpc-data.lock`, held shared by every run that reads the dataset and exclusively while it
//!   is generated: a run of another `[data]` is refused while a run reads the folder, instead
//!   of deleting its floors under it.
//!
//! Generation clears the folder but for these two files, so the locks stay on the files every
//! process opens.

use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

use scenes::Dataset;
use serde::{Deserialize, Serialize};

use crate::ExperimentError;
use crate::config::ExperimentConfig;
use crate::layout::{read_text, write_json};
use crate::lock::LockHolder;
use crate::runner::Progress;

/// The manifest of a generated dataset, `swpc-dataset.json` in its folder.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DatasetManifest {
    /// Houses generated.
    pub houses: usize,
    /// The generator's seed.
    pub seed: u64,
    /// The generator's configuration, as JSON.
    pub synth: serde_json::Value,
}

/// The manifest's file name.
pub const DATASET_MANIFEST: &str = "swpc-dataset.json";
const GENERATING_MARK: &str = ".swpc-generating";
/// The lock the runs reading a data folder share, and its generator holds alone.
pub const USE_LOCK: &str = ".swpc-data.lock";
/// The lock of the one process that checks or generates a data folder.
pub const GENERATE_LOCK: &str = ".swpc-data-generate.lock";

/// Whether `name` is one of the data folder's lock files, which belong to no dataset.
fn is_lock_file(name: &std::ffi::OsStr) -> bool {
    name == USE_LOCK || name == GENERATE_LOCK
}

/// A data folder held for reading: while it lives, no other process regenerates the folder.
/// Released when dropped (or when the process ends).
#[derive(Debug)]
pub struct DataLock {
    _file: Option<File>,
}

impl DataLock {
    /// A lock that holds nothing (a folder of scans swpc never writes).
    fn none() -> DataLock {
        DataLock { _file: None }
    }

    /// Takes the data folder `dir` for writing, as `swpc scenes generate` does: refused while a
    /// run reads it. A folder that does not exist, or that no run has locked, needs no lock.
    ///
    /// # Errors
    ///
    /// [`ExperimentError::DataInUse`] when a run holds it; IO errors.
    pub fn for_writing(dir: &Path) -> Result<DataLock, ExperimentError> {
        let path = dir.join(USE_LOCK);
        if !path.is_file() {
            return Ok(DataLock::none());
        }
        let file = open_lock_file(&path)?;
        match file.try_lock() {
            Ok(()) => Ok(DataLock { _file: Some(file) }),
            Err(std::fs::TryLockError::WouldBlock) => Err(ExperimentError::DataInUse {
                dir: dir.to_path_buf(),
                what: "scenes written into it would change that run's floors".into(),
            }),
            Err(std::fs::TryLockError::Error(e)) => Err(ExperimentError::io(&path, e)),
        }
    }
}

fn open_lock_file(path: &Path) -> Result<File, ExperimentError> {
    std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(path)
        .map_err(|e| ExperimentError::io(path, e))
}

/// The generator lock of `dir`, waited for (with a note naming its holder) when another process
/// holds it. The holder's line is written into the file for the next waiter to read.
fn generate_lock(dir: &Path, progress: &dyn Progress) -> Result<File, ExperimentError> {
    let path = dir.join(GENERATE_LOCK);
    let mut file = open_lock_file(&path)?;
    match file.try_lock() {
        Ok(()) => {}
        Err(std::fs::TryLockError::WouldBlock) => {
            let holder = std::fs::read_to_string(&path)
                .ok()
                .and_then(|t| serde_json::from_str::<LockHolder>(t.trim()).ok())
                .map_or_else(|| "another swpc process".to_string(), |h| h.to_string());
            progress.note(&format!(
                "waiting for {holder}, which is preparing the dataset {}",
                dir.display()
            ));
            file.lock().map_err(|e| ExperimentError::io(&path, e))?;
        }
        Err(std::fs::TryLockError::Error(e)) => return Err(ExperimentError::io(&path, e)),
    }
    let line = serde_json::to_string(&LockHolder::this_process()).unwrap_or_default();
    // Who holds it is news for a waiter only; the lock itself is the kernel's.
    let _ = file
        .set_len(0)
        .and_then(|()| file.write_all(format!("{line}\n").as_bytes()));
    Ok(file)
}

/// Whether `dir` holds anything but the data folder's lock files.
fn holds_files(dir: &Path) -> bool {
    std::fs::read_dir(dir).is_ok_and(|d| d.flatten().any(|e| !is_lock_file(&e.file_name())))
}

/// Removes everything in `dir` but its lock files.
fn clear(dir: &Path) -> Result<(), ExperimentError> {
    let entries = std::fs::read_dir(dir).map_err(|e| ExperimentError::io(dir, e))?;
    for entry in entries {
        let entry = entry.map_err(|e| ExperimentError::io(dir, e))?;
        if is_lock_file(&entry.file_name()) {
            continue;
        }
        let p = entry.path();
        let removed = if entry.file_type().is_ok_and(|t| t.is_dir()) {
            std::fs::remove_dir_all(&p)
        } else {
            std::fs::remove_file(&p)
        };
        removed.map_err(|e| ExperimentError::io(&p, e))?;
    }
    Ok(())
}

/// Refuses a generated dataset that holds scans the generator did not make there: they would
/// enter the split unseen.
fn check_scans(
    dataset: &Dataset,
    dir: &Path,
    manifest: &DatasetManifest,
) -> Result<(), ExperimentError> {
    let made: std::collections::BTreeSet<String> = (0..manifest.houses)
        .map(|i| scenes::synth::scan_id(manifest.seed, i))
        .collect();
    let extra: Vec<&str> = dataset
        .scans()
        .iter()
        .map(|s| s.id.as_str())
        .filter(|id| !made.contains(*id))
        .collect();
    if extra.is_empty() {
        return Ok(());
    }
    Err(ExperimentError::ForeignScans {
        dir: dir.to_path_buf(),
        count: extra.len(),
        scans: extra.iter().take(3).map(|s| s.to_string()).collect(),
    })
}

/// Makes sure the dataset of `config` exists and holds it for reading: reuses a generated one
/// whose manifest matches, and otherwise (re)generates it. A folder of scans without the
/// manifest is used as it is when `data.generate` is false, and refused when it is true (it may
/// be real data).
///
/// # Errors
///
/// [`ExperimentError::NotGenerated`] for a folder of other files, [`ExperimentError::DataInUse`]
/// when it would have to be regenerated while another run reads it,
/// [`ExperimentError::ForeignScans`] for scans added to a generated dataset, and the errors of
/// reading and generating it.
pub fn ensure_dataset(
    config: &ExperimentConfig,
    progress: &dyn Progress,
) -> Result<(Dataset, DataLock), ExperimentError> {
    let dir = &config.data.dir;
    let data_err = |source: scenes::Error| ExperimentError::Dataset {
        dir: dir.clone(),
        source: Box::new(source),
    };
    let manifest_path = dir.join(DATASET_MANIFEST);
    if !config.data.generate {
        let dataset = Dataset::open(dir).map_err(data_err)?;
        // Only a folder swpc generated is ever regenerated: that one is held while it is read.
        let lock = if manifest_path.is_file() {
            let path = dir.join(USE_LOCK);
            match open_lock_file(&path) {
                Ok(file) => {
                    file.lock_shared()
                        .map_err(|e| ExperimentError::io(&path, e))?;
                    DataLock { _file: Some(file) }
                }
                // A folder the user may not write to cannot be regenerated by them either.
                Err(_) => DataLock::none(),
            }
        } else {
            DataLock::none()
        };
        return Ok((dataset, lock));
    }
    let synth = scenes::synth::SynthConfig::default();
    let want = DatasetManifest {
        houses: config.data.houses,
        seed: config.data.seed,
        synth: serde_json::to_value(&synth).map_err(|e| ExperimentError::Format {
            path: manifest_path.clone(),
            message: e.to_string(),
        })?,
    };
    let ours = || manifest_path.exists() || dir.join(GENERATING_MARK).exists();
    // A folder of other files is refused before anything is written into it.
    if holds_files(dir) && !ours() {
        return Err(ExperimentError::NotGenerated(dir.display().to_string()));
    }
    std::fs::create_dir_all(dir).map_err(|e| ExperimentError::io(dir, e))?;
    let generating = generate_lock(dir, progress)?;
    let use_path = dir.join(USE_LOCK);
    let users = open_lock_file(&use_path)?;
    let have = read_text(&manifest_path)
        .ok()
        .and_then(|text| serde_json::from_str::<DatasetManifest>(&text).ok());
    if have.as_ref() == Some(&want) && !dir.join(GENERATING_MARK).exists() {
        let dataset = Dataset::open(dir).map_err(data_err)?;
        check_scans(&dataset, dir, &want)?;
        users
            .lock_shared()
            .map_err(|e| ExperimentError::io(&use_path, e))?;
        drop(generating);
        return Ok((dataset, DataLock { _file: Some(users) }));
    }
    // Checked again under the lock: another process may have written into it meanwhile.
    if holds_files(dir) && !ours() {
        return Err(ExperimentError::NotGenerated(dir.display().to_string()));
    }
    match users.try_lock() {
        Ok(()) => {}
        Err(std::fs::TryLockError::WouldBlock) => {
            return Err(ExperimentError::DataInUse {
                dir: dir.clone(),
                what: match &have {
                    Some(h) => format!(
                        "it holds {} houses of seed {}, and generating {} houses of seed {} \
                         there would change that run's floors",
                        h.houses, h.seed, want.houses, want.seed
                    ),
                    None => "generating the dataset there would change that run's floors".into(),
                },
            });
        }
        Err(std::fs::TryLockError::Error(e)) => return Err(ExperimentError::io(&use_path, e)),
    }
    clear(dir)?;
    let mark = dir.join(GENERATING_MARK);
    std::fs::write(&mark, b"").map_err(|e| ExperimentError::io(&mark, e))?;
    progress.note(&format!(
        "generating {} synthetic houses (seed {}) into {}",
        config.data.houses,
        config.data.seed,
        dir.display()
    ));
    scenes::synth::generate_dataset(dir, config.data.houses, config.data.seed, &synth).map_err(
        |source| ExperimentError::Generate {
            dir: dir.clone(),
            source: Box::new(source),
        },
    )?;
    write_json(&manifest_path, &want)?;
    std::fs::remove_file(&mark).map_err(|e| ExperimentError::io(&mark, e))?;
    let dataset = Dataset::open(dir).map_err(data_err)?;
    // From writer to reader: the next process waiting for the generator lock reuses it.
    users
        .lock_shared()
        .map_err(|e| ExperimentError::io(&use_path, e))?;
    drop(generating);
    Ok((dataset, DataLock { _file: Some(users) }))
}

/// The folder a path names once its links are resolved, for paths that may not exist yet: the
/// longest part that exists made canonical, the rest appended.
pub fn resolved(path: &Path) -> PathBuf {
    let absolute = if path.is_absolute() {
        path.to_path_buf()
    } else {
        std::env::current_dir().map_or_else(|_| path.to_path_buf(), |d| d.join(path))
    };
    let mut rest: Vec<&std::ffi::OsStr> = Vec::new();
    let mut at = absolute.as_path();
    loop {
        if let Ok(c) = std::fs::canonicalize(at) {
            let mut out = c;
            for part in rest.iter().rev() {
                out.push(part);
            }
            return out;
        }
        match (at.parent(), at.file_name()) {
            (Some(parent), Some(name)) => {
                rest.push(name);
                at = parent;
            }
            _ => return absolute,
        }
    }
}

/// Refuses a run folder and a data folder that overlap: generating the dataset clears its
/// folder, which would take the run's results with it, and a run folder inside the dataset
/// would be read as a scan.
///
/// # Errors
///
/// [`ExperimentError::Config`] naming both folders.
pub fn check_apart(out: &Path, data: &Path) -> Result<(), ExperimentError> {
    let (o, d) = (resolved(out), resolved(data));
    if o.starts_with(&d) || d.starts_with(&o) {
        let how = if o == d {
            "are the same folder"
        } else if o.starts_with(&d) {
            "overlap: the run folder is inside the data folder"
        } else {
            "overlap: the data folder is inside the run folder"
        };
        return Err(ExperimentError::Config(format!(
            "--out {} and the data folder {} {how}; the dataset is cleared when it is \
             generated, so the two must be apart: choose another --out or --data",
            out.display(),
            data.display()
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overlapping_folders_are_refused() {
        let tmp = tempfile::tempdir().unwrap();
        let t = tmp.path();
        assert!(check_apart(&t.join("run"), &t.join("data")).is_ok());
        let e = check_apart(&t.join("data"), &t.join("data")).unwrap_err();
        assert!(e.to_string().contains("are the same folder"), "{e}");
        let e = check_apart(&t.join("data/run"), &t.join("data")).unwrap_err();
        assert!(e.to_string().contains("inside the data folder"), "{e}");
        let e = check_apart(&t.join("run"), &t.join("run/data")).unwrap_err();
        assert!(e.to_string().contains("inside the run folder"), "{e}");
        std::fs::create_dir(t.join("real")).unwrap();
        std::os::unix::fs::symlink(t.join("real"), t.join("link")).unwrap();
        assert!(check_apart(&t.join("link"), &t.join("real")).is_err());
        // A common prefix of names is not an overlap.
        assert!(check_apart(&t.join("data2"), &t.join("data")).is_ok());
    }

    #[test]
    fn a_folder_read_by_a_run_is_not_written_into() {
        let tmp = tempfile::tempdir().unwrap();
        assert!(DataLock::for_writing(tmp.path()).is_ok());
        let users = open_lock_file(&tmp.path().join(USE_LOCK)).unwrap();
        users.lock_shared().unwrap();
        let e = DataLock::for_writing(tmp.path()).unwrap_err();
        assert!(matches!(e, ExperimentError::DataInUse { .. }), "{e}");
        drop(users);
        assert!(DataLock::for_writing(tmp.path()).is_ok());
    }
}
