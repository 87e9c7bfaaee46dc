//! Episode recorders: the two [`episode_events::EpisodeSink`]s that write an episode for replay,
//! and a reader that summarises a recorded episode.
//!
//! - [`RerunSink`] writes a Rerun recording (`.rrd`, opened with `rerun FILE.rrd`): the floor,
//!   the wheelchair and its paths in 3D, the room views, the scores, the set, the dialogue and
//!   the outcome, on the `sim_time` timeline, with a blueprint that lays them out.
//! - [`McapSink`] writes an MCAP file with Foxglove's well-known schemas in protobuf encoding
//!   (opened in Foxglove, or imported by Rerun), plus JSON channels for the decision.
//! - [`replay::read_episode`] reads such an MCAP file back into an [`replay::EpisodeSummary`].
//!
//! Both sinks write to a temporary file in the destination's folder and rename it into place in
//! `finish`: a run killed mid-episode, or a sink dropped without `finish`, leaves no file under
//! the final name.
//!
//! This crate may depend on `agent` (for the seam), `scenes`, the `rerun` SDK, `mcap` and
//! `prost`; nothing in `agent` or `sim` depends on it.

mod atomic;
pub mod foxglove;
pub mod mcap_sink;
pub mod replay;
pub mod rerun_sink;
pub mod sample;

use std::path::Path;

pub use episode_events::{EpisodeEvent, EpisodeSink, MultiSink, NullSink, SinkError};
pub use mcap_sink::{McapConfig, McapSink};
pub use replay::{EpisodeSummary, ReplayError, read_episode};
pub use rerun_sink::{RerunConfig, RerunSink};

/// Opens the sinks an episode records to: a Rerun file at `rrd`, an MCAP file at `mcap`, both,
/// or none (a [`NullSink`], which costs nothing). The files appear under these names only when
/// the returned sink's `finish` succeeds.
///
/// # Errors
///
/// [`SinkError::Io`] when `rrd` and `mcap` name the same file (the second recording would
/// replace the first), or a file cannot be created.
pub fn open_sinks(
    rrd: Option<&Path>,
    mcap: Option<&Path>,
) -> Result<Box<dyn EpisodeSink>, SinkError> {
    if let (Some(a), Some(b)) = (rrd, mcap)
        && same_file(a, b)
    {
        return Err(SinkError::Io {
            sink: "recordings",
            action: "cannot write both recordings to",
            path: b.to_path_buf(),
            source: std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                format!(
                    "the Rerun recording goes to {} too, and one file cannot hold both: give \
                     each its own name",
                    a.display()
                ),
            ),
        });
    }
    let mut sinks: Vec<Box<dyn EpisodeSink>> = Vec::new();
    if let Some(path) = rrd {
        sinks.push(Box::new(RerunSink::create(path, RerunConfig::default())?));
    }
    if let Some(path) = mcap {
        sinks.push(Box::new(McapSink::create(path, McapConfig::default())?));
    }
    Ok(match sinks.len() {
        0 => Box::new(NullSink),
        1 => sinks.remove(0),
        _ => Box::new(MultiSink::new(sinks)),
    })
}

/// Whether two paths, which may not exist yet, name one file: equal once the folder each is
/// in is resolved (links, `..`), or, when both exist, the same file by device and inode.
fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if let (Ok(x), Ok(y)) = (std::fs::metadata(a), std::fs::metadata(b)) {
            return x.dev() == y.dev() && x.ino() == y.ino();
        }
    }
    let resolve = |p: &Path| {
        let dir = match p.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        std::fs::canonicalize(dir)
            .map(|d| d.join(p.file_name().unwrap_or_default()))
            .unwrap_or_else(|_| p.to_path_buf())
    };
    resolve(a) == resolve(b)
}

/// Simulated seconds to MCAP nanoseconds (rounded; times are checked finite and >= 0 before).
pub(crate) fn seconds_to_ns(t_s: f64) -> u64 {
    // A float-to-int `as` saturates, which is the wanted behaviour for absurdly long episodes.
    (t_s * 1e9).round() as u64
}

/// Whether `path` is the temporary file of a recording still being written (or left behind by a
/// killed run): a hidden name ending in `.partial` next to the final one.
pub fn is_partial_file(path: &Path) -> bool {
    atomicio::is_partial(path)
}

/// The colour a room label is drawn with, RGB: a fixed palette indexed by the label's code, so
/// that kitchens look alike across recordings and formats.
pub(crate) fn label_colour(code: &str) -> [u8; 3] {
    const PALETTE: [[u8; 3]; 10] = [
        [31, 119, 180],
        [255, 127, 14],
        [44, 160, 44],
        [214, 39, 40],
        [148, 103, 189],
        [140, 86, 75],
        [227, 119, 194],
        [127, 127, 127],
        [188, 189, 34],
        [23, 190, 207],
    ];
    let sum: usize = code.bytes().map(usize::from).sum();
    PALETTE[sum % PALETTE.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_file_for_both_recordings_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::create_dir(dir.path().join("sub")).unwrap();
        let a = dir.path().join("e.rec");
        // The same file under another spelling, before and after it exists.
        let b = dir.path().join("sub/../e.rec");
        for _ in 0..2 {
            let Err(err) = open_sinks(Some(&a), Some(&b)) else {
                panic!("one file for both recordings was accepted");
            };
            let text = episode_events::error_chain(&err);
            assert!(text.contains("one file cannot hold both"), "{text}");
            std::fs::write(&a, b"").unwrap();
        }
        assert!(open_sinks(Some(&a), Some(&dir.path().join("e.mcap"))).is_ok());
    }
}
