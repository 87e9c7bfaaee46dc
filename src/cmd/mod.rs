//! One module per subcommand; each parses its own arguments and prints its own output.

pub mod args;
pub mod conformal;
pub mod dataset;
pub mod episode;
pub mod experiment;
pub mod interrupt;
pub mod merge;
pub mod render;
pub mod replay;
pub mod scenes;
pub mod score;
pub mod terminal;

use std::io::Write;
use std::path::{Path, PathBuf};

use ::scenes::{Dataset, FloorId};
use agent::scorer::{OnnxScorer, ScorerConfig};
use anyhow::{Context, Result, bail};

/// A path as given, or under the source tree when it is relative and missing here (so the
/// bundled model and URDF are found from any working directory).
pub fn resolve(path: &Path) -> PathBuf {
    if path.is_relative() && !path.exists() {
        let alt = Path::new(env!("CARGO_MANIFEST_DIR")).join(path);
        if alt.exists() {
            return alt;
        }
    }
    path.to_path_buf()
}

/// What stands at `path`, in words, when it is neither a regular file nor a folder.
fn special_kind(t: std::fs::FileType) -> Option<&'static str> {
    use std::os::unix::fs::FileTypeExt;
    if t.is_file() || t.is_dir() {
        None
    } else if t.is_fifo() {
        Some("a FIFO (named pipe)")
    } else if t.is_char_device() || t.is_block_device() {
        Some("a device")
    } else if t.is_socket() {
        Some("a socket")
    } else {
        Some("a special file")
    }
}

/// Checks an input path (`what` names it: `--scene x`, `--calib x`) before anything opens it:
/// the message names the real cause (no such file, a link that loops, a FIFO, which a reader
/// would wait on forever) instead of a reader's guess.
pub fn check_input(what: &str, path: &Path) -> Result<()> {
    match std::fs::metadata(path) {
        Ok(meta) => match special_kind(meta.file_type()) {
            None => Ok(()),
            Some(kind) => bail!("{what}: {kind}, not a regular file or folder"),
        },
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            match std::fs::symlink_metadata(path) {
                Ok(m) if m.file_type().is_symlink() => {
                    bail!("{what}: a symbolic link to a file or folder that does not exist")
                }
                _ => bail!("{what}: no such file or folder"),
            }
        }
        Err(e) if e.raw_os_error() == Some(libc::ELOOP) => {
            bail!("{what}: a loop of symbolic links (each leads to the next, none to a file)")
        }
        Err(e) => Err(anyhow::Error::new(e).context(what.to_string())),
    }
}

/// Refuses a folder that the option `flag` names (`--out`, `--data`) when it cannot be made
/// because a file stands where it or one of its parents would go, before any work starts.
pub fn check_folder(flag: &str, out: &Path) -> Result<()> {
    let mut at = Some(out);
    while let Some(p) = at {
        if p.as_os_str().is_empty() {
            break;
        }
        if let Ok(meta) = std::fs::metadata(p) {
            if !meta.is_dir() {
                let kind = special_kind(meta.file_type()).unwrap_or("a file");
                anyhow::bail!(
                    "{flag} {}: {} is {kind}, not a folder",
                    out.display(),
                    p.display()
                );
            }
            break;
        }
        at = p.parent();
    }
    Ok(())
}

/// Opens the scorer of the model manifest `manifest` on the backend `SWPC_ORT_BACKEND` names:
/// the one way every command opens its model.
pub fn open_scorer(manifest: &Path, config: ScorerConfig) -> Result<OnnxScorer> {
    let manifest = resolve(manifest);
    OnnxScorer::open_from_env(&manifest, config)
        .with_context(|| format!("opening the model {}", manifest.display()))
}

/// Writes `text` to stdout. A closed pipe comes back as an error (which `main` treats as a
/// quiet end) instead of the panic of `print!`.
pub fn print(text: &str) -> Result<()> {
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes())?;
    out.flush()?;
    Ok(())
}

/// Writes `text` and a newline to stdout (see [`print`]).
pub fn println(text: &str) -> Result<()> {
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes())?;
    out.write_all(b"\n")?;
    out.flush()?;
    Ok(())
}

/// Opens a folder that holds exactly one scan and names its floor at `level`; the error names
/// the folder when it holds none or several, and the levels when `level` is not one of them.
pub fn open_one_scan(scene: &Path, level: usize) -> Result<(Dataset, FloorId)> {
    check_input(&format!("--scene {}", scene.display()), scene)?;
    let dataset =
        Dataset::open(scene).with_context(|| format!("opening --scene {}", scene.display()))?;
    let [scan] = dataset.scans() else {
        bail!(
            "{} holds {} scans; name one scan folder",
            scene.display(),
            dataset.scans().len()
        );
    };
    let id = FloorId {
        scan_id: scan.id.clone(),
        level,
    };
    let floors = dataset
        .floors()
        .with_context(|| format!("listing the levels of {}", scene.display()))?;
    if !floors.contains(&id) {
        let levels: Vec<String> = floors.iter().map(|f| f.level.to_string()).collect();
        bail!(
            "--level {level}: scan {} has no level {level} (its levels: {})",
            id.scan_id,
            levels.join(", ")
        );
    }
    Ok((dataset, id))
}
