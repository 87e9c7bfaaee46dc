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
pub fn open_sinks(
    rrd: Option<&Path>,
    mcap: Option<&Path>,
) -> Result<Box<dyn EpisodeSink>, SinkError> {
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
