//! The records a run writes as it goes, one JSON object a line, and the append-only files that
//! hold them.
//!
//! - `floors.jsonl`: one [`FloorRecord`] per floor scored (calibration and test floors), with
//!   every instruction's probabilities over the floor's rooms, or the error that stopped it.
//! - `episodes.jsonl`: one [`benchmark::episode::EpisodeOutcome`] per embodied episode.
//! - `sweep.jsonl`: one [`SweepRecord`] per test floor, the tallies of its embodied sweep.
//!
//! Lines are appended and flushed one at a time, so a killed run leaves every finished record
//! in place and at most one partial last line, which [`JsonlWriter::open_append`] cuts off
//! before writing on. Readers sort records by key, so the order in which threads finished
//! never shows in the results.

use std::collections::BTreeMap;
use std::io::{BufRead, Write};
use std::path::{Path, PathBuf};

use scenes::FloorId;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use agent::dialogue::Strategy;
use benchmark::describe::Setting;
use benchmark::episode::sweep::{EmbodiedTally, SweepWork};
use benchmark::perception::PerceptionTally;
use benchmark::split::SplitPart;

use crate::ExperimentError;

/// One point of a rule of the embodied sweep, on one floor: its episodes' tallies by setting.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepPointRecord {
    /// The error rate (`None` for a baseline with one operating point).
    pub alpha: Option<f64>,
    /// The tallies, by setting.
    pub settings: BTreeMap<Setting, EmbodiedTally>,
}

/// One rule of the embodied sweep on one floor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepRuleRecord {
    /// The method, as in the curves.
    pub method: String,
    /// The dialogue strategy, when the rule asks otherwise than the episodes' configuration
    /// (a comparison at one point, kept out of the curves).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub strategy: Option<Strategy>,
    /// Its points, in the order of its grid.
    pub points: Vec<SweepPointRecord>,
}

/// The embodied sweep of one test floor (a line of `sweep.jsonl`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepRecord {
    /// The floor.
    pub floor: FloorKey,
    /// Every rule swept.
    pub rules: Vec<SweepRuleRecord>,
    /// The work it took.
    pub work: SweepWork,
    /// Why the floor's sweep could not run, when it could not.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

/// A floor id as written in records.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct FloorKey {
    /// The scan id.
    pub scan: String,
    /// The level index.
    pub level: usize,
}

impl From<&FloorId> for FloorKey {
    fn from(f: &FloorId) -> Self {
        FloorKey {
            scan: f.scan_id.clone(),
            level: f.level,
        }
    }
}

impl FloorKey {
    /// The floor id.
    pub fn id(&self) -> FloorId {
        FloorId {
            scan_id: self.scan.clone(),
            level: self.level,
        }
    }
}

impl std::fmt::Display for FloorKey {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/level{}", self.scan, self.level)
    }
}

/// What a multimodal-LLM baseline answered for one instruction.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LlmAnswer {
    /// The set it named (positions on the floor); empty means an open question.
    Set(Vec<usize>),
    /// The call failed; the reason is kept and the instruction counts as a failure of the
    /// baseline.
    Failed(String),
}

/// One instruction of the simulated user on one floor, scored.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InstructionRow {
    /// The intended room, as a position in the floor's rooms (the label of the row).
    pub room: usize,
    /// The setting the instruction was said at.
    pub setting: Setting,
    /// The instruction as said.
    pub instruction: String,
    /// The description the parser extracted (the instruction itself when it found none).
    pub description: String,
    /// The scorer's probabilities over the floor's rooms, in floor order.
    pub probs: Vec<f32>,
    /// Prompt Set's answer, when an LLM server is configured.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub prompt_set: Option<LlmAnswer>,
    /// Binary Set's answer (the set it leads to), when an LLM server is configured.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub binary_set: Option<LlmAnswer>,
}

impl InstructionRow {
    /// The probabilities as f64, renormalised so that rounding in f32 never trips the
    /// conformal core's sum check.
    pub fn probs_f64(&self) -> Vec<f64> {
        let p: Vec<f64> = self.probs.iter().map(|&x| f64::from(x)).collect();
        let sum: f64 = p.iter().sum();
        if sum > 0.0 && sum.is_finite() {
            p.iter().map(|x| x / sum).collect()
        } else {
            p
        }
    }
}

/// One floor's scored instructions (or the reason it could not be scored).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FloorRecord {
    /// The floor.
    pub floor: FloorKey,
    /// Its part of the split.
    pub part: SplitPart,
    /// The region indices of its rooms, in floor order.
    pub regions: Vec<usize>,
    /// The room type codes of its rooms (`b` bedroom, ...), in floor order.
    pub labels: Vec<String>,
    /// The scored instructions, sorted by (room, setting).
    pub rows: Vec<InstructionRow>,
    /// How often the agent's words for the floor's rooms are true of them (test floors).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub perception: Option<PerceptionTally>,
    /// Why the floor could not be scored, when it could not.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// What the `.house` reader warned about while loading the floor (file, line and what):
    /// at most [`MAX_FLOOR_WARNINGS`], the last one counting the rest.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
}

/// Most reader warnings a floor's record keeps: a malformed real file can warn on every
/// record, and the journal holds every floor.
pub const MAX_FLOOR_WARNINGS: usize = 20;

/// `warnings` cut to [`MAX_FLOOR_WARNINGS`], the last kept line saying how many were left out.
pub fn kept_warnings(warnings: &[String]) -> Vec<String> {
    if warnings.len() <= MAX_FLOOR_WARNINGS {
        return warnings.to_vec();
    }
    let mut kept = warnings[..MAX_FLOOR_WARNINGS - 1].to_vec();
    kept.push(format!(
        "... and {} more warnings",
        warnings.len() - (MAX_FLOOR_WARNINGS - 1)
    ));
    kept
}

impl FloorRecord {
    /// Checks that the record fits its own floor: a label per room, and in every row a room of
    /// the floor, one probability per room (finite, not negative) and LLM answers that name
    /// rooms of the floor. A record of a failed floor holds no rows to check.
    ///
    /// # Errors
    ///
    /// What does not fit, in words.
    pub fn check(&self) -> Result<(), String> {
        let n = self.regions.len();
        if self.labels.len() != n {
            return Err(format!(
                "floor {} has {n} rooms but {} labels",
                self.floor,
                self.labels.len()
            ));
        }
        if self.error.is_some() {
            return Ok(());
        }
        if n == 0 {
            return Err(format!("floor {} has no rooms and no error", self.floor));
        }
        for (i, row) in self.rows.iter().enumerate() {
            let at = || format!("floor {}, row {i} (room {})", self.floor, row.room);
            if row.room >= n {
                return Err(format!("{}: the floor has {n} rooms", at()));
            }
            if row.probs.len() != n {
                return Err(format!(
                    "{}: {} probabilities for the floor's {n} rooms",
                    at(),
                    row.probs.len()
                ));
            }
            if let Some((k, p)) = row
                .probs
                .iter()
                .enumerate()
                .find(|(_, p)| !(p.is_finite() && **p >= 0.0))
            {
                return Err(format!(
                    "{}: probability {k} is {p}, not a finite number >= 0",
                    at()
                ));
            }
            for answer in [&row.prompt_set, &row.binary_set].into_iter().flatten() {
                if let LlmAnswer::Set(rooms) = answer
                    && let Some(r) = rooms.iter().find(|&&r| r >= n)
                {
                    return Err(format!(
                        "{}: an LLM answer names room {r}, but the floor has {n} rooms",
                        at()
                    ));
                }
            }
        }
        Ok(())
    }
}

/// Reads the floor records of `path` ([`read_jsonl`]), each checked to fit its floor
/// ([`FloorRecord::check`]): a record that does not would change the results.
///
/// # Errors
///
/// As [`read_jsonl`]; [`ExperimentError::Format`] naming the file and line of a record that
/// does not fit.
pub fn read_floor_records(path: &Path) -> Result<Vec<FloorRecord>, ExperimentError> {
    read_jsonl_checked(path, FloorRecord::check)
}

/// Appends JSON lines to a file, flushing each one.
#[derive(Debug)]
pub struct JsonlWriter {
    path: PathBuf,
    file: std::fs::File,
}

impl JsonlWriter {
    /// Opens `path` for appending, creating it if needed. A last line without its newline (the
    /// trace of a killed run) is cut off first, so every line of the file stays whole.
    pub fn open_append(path: &Path) -> Result<JsonlWriter, ExperimentError> {
        if path.exists() {
            let bytes = atomicio::read(path).map_err(|e| ExperimentError::io(path, e.into_io()))?;
            let keep = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
            if keep != bytes.len() {
                let f = std::fs::OpenOptions::new()
                    .write(true)
                    .open(path)
                    .map_err(|e| ExperimentError::io(path, e))?;
                f.set_len(keep as u64)
                    .map_err(|e| ExperimentError::io(path, e))?;
            }
        }
        let file = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
            .map_err(|e| ExperimentError::io(path, e))?;
        Ok(JsonlWriter {
            path: path.to_path_buf(),
            file,
        })
    }

    /// Writes one record as one line and flushes it to the operating system.
    pub fn append<T: Serialize>(&mut self, record: &T) -> Result<(), ExperimentError> {
        let mut line = serde_json::to_vec(record).map_err(|e| ExperimentError::Format {
            path: self.path.clone(),
            message: e.to_string(),
        })?;
        line.push(b'\n');
        // One write call per line: with O_APPEND a line is never interleaved with another.
        self.file
            .write_all(&line)
            .and_then(|()| self.file.flush())
            .map_err(|e| ExperimentError::io(&self.path, e))
    }
}

/// Reads every whole line of a JSON-lines file (a missing file reads as empty). A partial last
/// line without its newline is ignored: it is what a killed run leaves.
pub fn read_jsonl<T: DeserializeOwned>(path: &Path) -> Result<Vec<T>, ExperimentError> {
    read_jsonl_checked(path, |_: &T| Ok(()))
}

/// [`read_jsonl`], with each record passed through `check`, whose refusal is an
/// [`ExperimentError::Format`] naming the file and line.
fn read_jsonl_checked<T: DeserializeOwned>(
    path: &Path,
    check: impl Fn(&T) -> Result<(), String>,
) -> Result<Vec<T>, ExperimentError> {
    match atomicio::check_input(path) {
        Ok(()) => {}
        Err(atomicio::Error::Io { source, .. })
            if source.kind() == std::io::ErrorKind::NotFound =>
        {
            return Ok(Vec::new());
        }
        Err(e) => return Err(ExperimentError::io(path, e.into_io())),
    }
    let file = std::fs::File::open(path).map_err(|e| ExperimentError::io(path, e))?;
    let mut reader = std::io::BufReader::new(file);
    let mut out = Vec::new();
    let mut line = String::new();
    let mut number = 0;
    loop {
        line.clear();
        let n = reader
            .read_line(&mut line)
            .map_err(|e| ExperimentError::io(path, e))?;
        if n == 0 || !line.ends_with('\n') {
            break;
        }
        number += 1;
        if line.trim().is_empty() {
            continue;
        }
        let rec = serde_json::from_str(&line).map_err(|source| ExperimentError::Json {
            path: path.to_path_buf(),
            line: number,
            source,
        })?;
        check(&rec).map_err(|message| ExperimentError::Format {
            path: path.to_path_buf(),
            message: format!("line {number}: {message}"),
        })?;
        out.push(rec);
    }
    Ok(out)
}

/// How many whole records (lines) a JSON-lines file holds: 0 when it is missing or not a
/// regular file. For messages only.
pub fn count_lines(path: &Path) -> usize {
    atomicio::read(path).map_or(0, |b| b.iter().filter(|&&c| c == b'\n').count())
}

/// Writes `bytes` to `path` whole or not at all ([`atomicio::write`]: a hidden temporary in the
/// same folder, synced, renamed into place), creating the folder first.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ExperimentError> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(|e| ExperimentError::io(dir, e))?;
    atomicio::write(path, bytes).map_err(|e| ExperimentError::io(path, e.into_io()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, PartialEq, Serialize, Deserialize)]
    struct R {
        k: u32,
    }

    #[test]
    fn append_cuts_partial_lines_and_read_skips_them() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("x.jsonl");
        let mut w = JsonlWriter::open_append(&path).unwrap();
        w.append(&R { k: 1 }).unwrap();
        w.append(&R { k: 2 }).unwrap();
        drop(w);
        // A killed run's half line.
        let mut f = std::fs::OpenOptions::new()
            .append(true)
            .open(&path)
            .unwrap();
        f.write_all(b"{\"k\":").unwrap();
        drop(f);
        assert_eq!(
            read_jsonl::<R>(&path).unwrap(),
            vec![R { k: 1 }, R { k: 2 }]
        );
        let mut w = JsonlWriter::open_append(&path).unwrap();
        w.append(&R { k: 3 }).unwrap();
        assert_eq!(
            read_jsonl::<R>(&path).unwrap(),
            vec![R { k: 1 }, R { k: 2 }, R { k: 3 }]
        );
        assert!(
            read_jsonl::<R>(&dir.path().join("none.jsonl"))
                .unwrap()
                .is_empty()
        );
        std::fs::write(&path, "{\"k\":1}\nnot json\n").unwrap();
        let err = read_jsonl::<R>(&path).unwrap_err().to_string();
        assert!(
            err.ends_with("x.jsonl:2: not a record of this file"),
            "{err}"
        );
    }

    #[test]
    fn a_floor_keeps_its_first_warnings_and_counts_the_rest() {
        let few: Vec<String> = (0..3).map(|i| format!("w{i}")).collect();
        assert_eq!(kept_warnings(&few), few);
        let many: Vec<String> = (0..50).map(|i| format!("w{i}")).collect();
        let kept = kept_warnings(&many);
        assert_eq!(kept.len(), MAX_FLOOR_WARNINGS);
        assert_eq!(kept[0], "w0");
        assert_eq!(
            kept[MAX_FLOOR_WARNINGS - 2],
            format!("w{}", MAX_FLOOR_WARNINGS - 2)
        );
        assert_eq!(
            kept[MAX_FLOOR_WARNINGS - 1],
            format!("... and {} more warnings", 50 - (MAX_FLOOR_WARNINGS - 1))
        );
    }

    #[test]
    fn a_row_that_does_not_fit_its_floor_is_refused_with_its_line() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("floors.jsonl");
        let row = |probs: Vec<f32>| InstructionRow {
            room: 0,
            setting: Setting::Brief,
            instruction: "the kitchen".into(),
            description: "the kitchen".into(),
            probs,
            prompt_set: None,
            binary_set: None,
        };
        let record = |probs: Vec<f32>| FloorRecord {
            floor: FloorKey {
                scan: "s".into(),
                level: 0,
            },
            part: SplitPart::Test,
            regions: vec![3, 5],
            labels: vec!["k".into(), "b".into()],
            rows: vec![row(probs)],
            perception: None,
            error: None,
            warnings: Vec::new(),
        };
        let mut w = JsonlWriter::open_append(&path).unwrap();
        w.append(&record(vec![0.25, 0.75])).unwrap();
        w.append(&record(vec![1.0])).unwrap();
        drop(w);
        let err = read_floor_records(&path).unwrap_err().to_string();
        assert!(
            err.contains(
                "floors.jsonl: line 2: floor s/level0, row 0 (room 0): 1 probabilities \
                          for the floor's 2 rooms"
            ),
            "{err}"
        );
        std::fs::write(&path, "").unwrap();
        let mut w = JsonlWriter::open_append(&path).unwrap();
        w.append(&record(vec![f32::NAN, 1.0])).unwrap();
        drop(w);
        // NaN is written as null, which is no f32.
        assert!(read_floor_records(&path).is_err());
        let mut bad = record(vec![0.5, 0.5]);
        bad.rows[0].prompt_set = Some(LlmAnswer::Set(vec![2]));
        assert!(bad.check().unwrap_err().contains("names room 2"));
    }

    #[test]
    fn atomic_write_replaces() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a/b.json");
        write_atomic(&path, b"1").unwrap();
        write_atomic(&path, b"2").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"2");
        assert_eq!(
            std::fs::read_dir(path.parent().unwrap()).unwrap().count(),
            1
        );
    }
}
