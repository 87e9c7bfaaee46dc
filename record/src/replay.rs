//! Reading a recorded episode back from its MCAP file alone: what was asked, what the agent
//! decided and said, how it drove and how it ended.

use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};

use episode_events::{Outcome, RegionScore, Speaker};
use prost::Message as _;
use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::foxglove as fg;
use crate::mcap_sink::topics;

/// Why an MCAP file could not be read as an episode.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    /// The file could not be read.
    #[error("cannot read {}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// The file is not a valid MCAP file (or is cut short, or a CRC does not match).
    #[error("{} is not a valid MCAP file{}", path.display(), shape.words())]
    Mcap {
        /// The file.
        path: PathBuf,
        /// The reader's error.
        #[source]
        source: mcap::McapError,
        /// What the file's two ends say about it.
        shape: FileShape,
    },
    /// A message does not decode as its channel's schema says.
    #[error("{path}: message {sequence} on {topic} at {log_time_ns} ns does not decode: {reason}")]
    Decode {
        /// The file.
        path: PathBuf,
        /// The message's topic.
        topic: String,
        /// The message's sequence number.
        sequence: u32,
        /// The message's log time, nanoseconds.
        log_time_ns: u64,
        /// What went wrong.
        reason: String,
    },
    /// A chunk's header does not describe its records: what it says they unpack to is not what
    /// they do (the stock reader would wait forever for the missing bytes).
    #[error("{} is not a valid MCAP file: the chunk at byte {offset} {reason}", path.display())]
    BadChunk {
        /// The file.
        path: PathBuf,
        /// Where the chunk record starts, bytes from the file's start.
        offset: usize,
        /// What is wrong with it.
        reason: String,
    },
    /// The file holds none of an episode's channels.
    #[error(
        "{path} holds no episode recording (none of its {messages} messages is on an episode topic)"
    )]
    NotAnEpisode {
        /// The file.
        path: PathBuf,
        /// How many messages it holds.
        messages: usize,
    },
}

/// A room of the recorded floor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RoomSummary {
    /// The region index.
    pub index: usize,
    /// The room type's name.
    pub label: String,
}

/// The recorded prediction set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SetSummary {
    /// The region indices in the set.
    pub regions: Vec<usize>,
    /// Their room names.
    pub labels: Vec<String>,
    /// The method that built it.
    pub method: String,
    /// The miscoverage level (`None` for a rule without one).
    pub alpha: Option<f64>,
    /// The calibrated threshold (`None` for a rule that is not calibrated).
    pub q_hat: Option<f64>,
}

/// One recorded dialogue turn.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TurnSummary {
    /// Simulated time, seconds.
    pub t_s: f64,
    /// Who spoke.
    pub speaker: Speaker,
    /// What was said.
    pub text: String,
}

/// What an episode's MCAP file tells about it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeSummary {
    /// The scan id of the floor, when recorded.
    pub scan_id: Option<String>,
    /// The level index, when recorded.
    pub level: Option<usize>,
    /// The floor's rooms.
    pub rooms: Vec<RoomSummary>,
    /// The instruction.
    pub instruction: Option<String>,
    /// The last recorded scores, by region index.
    pub scores: Vec<RegionScore>,
    /// The last recorded prediction set.
    pub set: Option<SetSummary>,
    /// The dialogue, in time order.
    pub dialogue: Vec<TurnSummary>,
    /// The outcome, when the episode ended normally.
    pub outcome: Option<Outcome>,
    /// How many poses were recorded.
    pub poses: usize,
    /// The length of the path travelled (the polyline of the poses), metres.
    pub travelled_m: f64,
    /// How many collisions were recorded.
    pub collisions: usize,
    /// Simulated time from the first to the last message, seconds.
    pub duration_s: f64,
    /// Messages per topic.
    pub topics: BTreeMap<String, u64>,
}

impl EpisodeSummary {
    /// The person's answers: the user's turns of the dialogue.
    pub fn answers(&self) -> impl Iterator<Item = &TurnSummary> {
        self.dialogue.iter().filter(|t| t.speaker == Speaker::User)
    }

    fn room(&self, index: usize) -> String {
        self.rooms.iter().find(|r| r.index == index).map_or_else(
            || format!("region {index}"),
            |r| format!("{} ({index})", r.label),
        )
    }
}

impl fmt::Display for EpisodeSummary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let scan = self.scan_id.as_deref().unwrap_or("?");
        let level = self.level.map_or_else(|| "?".into(), |l| l.to_string());
        writeln!(f, "floor: {scan} level {level}, {} rooms", self.rooms.len())?;
        writeln!(
            f,
            "instruction: {}",
            self.instruction.as_deref().unwrap_or("(none recorded)")
        )?;
        if let Some(best) = self
            .scores
            .iter()
            .max_by(|a, b| a.probability.total_cmp(&b.probability))
        {
            writeln!(
                f,
                "top score: {} p = {:.3}",
                self.room(best.region),
                best.probability
            )?;
        }
        match &self.set {
            Some(s) => {
                let rooms: Vec<String> = s.regions.iter().map(|&r| self.room(r)).collect();
                writeln!(
                    f,
                    "set: {{{}}} (size {}, method {}, alpha {}, q_hat {})",
                    rooms.join(", "),
                    s.regions.len(),
                    s.method,
                    s.alpha.map_or_else(|| "none".into(), |a| a.to_string()),
                    s.q_hat.map_or_else(|| "none".into(), |q| format!("{q:.4}"))
                )?;
            }
            None => writeln!(f, "set: (none recorded)")?,
        }
        writeln!(f, "dialogue: {} turns", self.dialogue.len())?;
        for t in &self.dialogue {
            writeln!(f, "  [{:7.3} s] {}: {}", t.t_s, t.speaker.name(), t.text)?;
        }
        match &self.outcome {
            Some(o) => {
                let region = |r: Option<usize>| r.map_or_else(|| "none".into(), |r| self.room(r));
                writeln!(
                    f,
                    "outcome: {} (decision {}, reached {}); intended {}, chosen {}; {} question(s)",
                    o.reason,
                    if o.decision_success { "right" } else { "wrong" },
                    o.reached,
                    region(o.intended_region),
                    region(o.chosen_region),
                    o.questions
                )?;
            }
            None => writeln!(f, "outcome: (none recorded)")?,
        }
        writeln!(
            f,
            "driving: {} poses, {:.2} m travelled, {} collision(s)",
            self.poses, self.travelled_m, self.collisions
        )?;
        write!(f, "duration: {:.3} s (simulated)", self.duration_s)
    }
}

fn json_of(data: &[u8]) -> Result<Value, String> {
    serde_json::from_slice(data).map_err(|e| e.to_string())
}

fn field<'a>(v: &'a Value, name: &str) -> Result<&'a Value, String> {
    v.get(name)
        .ok_or_else(|| format!("it has no field `{name}`"))
}

/// What the ends of a file that fails to read as MCAP say about it: MCAP opens and closes with
/// the same magic bytes, so a recording cut short keeps the first and lacks the second.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FileShape {
    /// It does not open with MCAP's magic bytes: some other kind of file.
    NotMcap,
    /// It opens as MCAP but ends after this many bytes without the closing magic.
    Cut(usize),
    /// Both ends are MCAP's: the damage is inside.
    Whole,
}

impl FileShape {
    fn of(bytes: &[u8]) -> FileShape {
        if !bytes.starts_with(MCAP_MAGIC) {
            FileShape::NotMcap
        } else if !bytes.ends_with(MCAP_MAGIC) || bytes.len() < 2 * MCAP_MAGIC.len() {
            FileShape::Cut(bytes.len())
        } else {
            FileShape::Whole
        }
    }

    fn words(self) -> String {
        match self {
            FileShape::NotMcap => ": it does not start with MCAP's magic bytes".into(),
            FileShape::Cut(n) => format!(
                ": it is incomplete (it starts as an MCAP file but ends after {n} bytes without \
                 its closing footer, as a recording cut short by a killed process does)"
            ),
            FileShape::Whole => String::new(),
        }
    }
}

fn from_json<T: serde::de::DeserializeOwned>(v: &Value) -> Result<T, String> {
    T::deserialize(v).map_err(|e| e.to_string())
}

/// The magic bytes that open and close an MCAP file.
const MCAP_MAGIC: &[u8] = b"\x89MCAP0\r\n";

/// The largest chunk a recording may hold once unpacked, bytes: a chunk that says it holds more
/// is refused before it is unpacked.
const MAX_CHUNK_BYTES: u64 = 1 << 30;

/// Reads a little-endian integer of `N` bytes at `at`.
fn le<const N: usize>(bytes: &[u8], at: usize) -> Option<u64> {
    let b: [u8; N] = bytes.get(at..at.checked_add(N)?)?.try_into().ok()?;
    let mut v = 0u64;
    for (i, x) in b.iter().enumerate() {
        v |= u64::from(*x) << (8 * i);
    }
    Some(v)
}

/// How many bytes `reader` gives, counting at most `limit + 1`.
fn unpacked_len(reader: impl std::io::Read, limit: u64) -> std::io::Result<u64> {
    std::io::copy(
        &mut reader.take(limit.saturating_add(1)),
        &mut std::io::sink(),
    )
}

/// Checks every chunk record of an MCAP file: its records unpack to exactly the size its
/// header gives (MCAP's `Chunk` record: start and end times, `uncompressed_size`,
/// `uncompressed_crc`, `compression`, `records`). The stock reader trusts that size and, when
/// the records unpack to fewer bytes, waits for more forever at full CPU. Records that do not
/// parse are left to the stock reader, which names what is wrong with them.
fn check_chunks(bytes: &[u8]) -> Result<(), (usize, String)> {
    const CHUNK: u8 = 0x06;
    const FOOTER: u8 = 0x02;
    let mut at = MCAP_MAGIC.len();
    while let (Some(&op), Some(len)) = (bytes.get(at), le::<8>(bytes, at + 1)) {
        let body = at + 9;
        let Some(end) = usize::try_from(len).ok().and_then(|l| body.checked_add(l)) else {
            return Ok(());
        };
        if end > bytes.len() {
            return Ok(());
        }
        if op == FOOTER {
            return Ok(());
        }
        if op == CHUNK {
            let record = &bytes[body..end];
            let bad = |reason: String| (at, reason);
            let (Some(size), Some(name_len)) = (le::<8>(record, 16), le::<4>(record, 28)) else {
                return Ok(());
            };
            let name_end = 32 + name_len as usize;
            let (Some(name), Some(records_len)) =
                (record.get(32..name_end), le::<8>(record, name_end))
            else {
                return Ok(());
            };
            let start = name_end + 8;
            let Some(data) = usize::try_from(records_len)
                .ok()
                .and_then(|n| record.get(start..start.checked_add(n)?))
            else {
                return Ok(());
            };
            if size > MAX_CHUNK_BYTES {
                return Err(bad(format!(
                    "says it unpacks to {size} bytes, more than the {MAX_CHUNK_BYTES} a \
                     recording's chunk may"
                )));
            }
            let got = match name {
                b"" => Ok(data.len() as u64),
                b"zstd" => {
                    zstd::stream::read::Decoder::new(data).and_then(|d| unpacked_len(d, size))
                }
                b"lz4" => lz4::Decoder::new(data).and_then(|d| unpacked_len(d, size)),
                other => {
                    return Err(bad(format!(
                        "is compressed with {:?}, which MCAP does not name",
                        String::from_utf8_lossy(other)
                    )));
                }
            };
            // Only records that unpack to fewer bytes than the header says make the stock
            // reader wait; records that do not unpack, or unpack to more, it refuses itself,
            // naming the damage (a CRC, the decompressor's error), so they are left to it.
            if let Ok(n) = got
                && n < size
            {
                return Err(bad(format!(
                    "says its records unpack to {size} bytes, but they unpack to {n}"
                )));
            }
        }
        at = end;
    }
    Ok(())
}

/// Reads the episode recorded in the MCAP file at `path`, checking its CRCs.
pub fn read_episode(path: &Path) -> Result<EpisodeSummary, ReplayError> {
    let io = |e| ReplayError::Io {
        path: path.to_path_buf(),
        source: e,
    };
    // A FIFO would block the read forever; a folder is said to be one.
    atomicio::check_input(path).map_err(|e| io(e.into_io()))?;
    let bytes = std::fs::read(path).map_err(io)?;
    // Said in words: the reader's own ("bad magic") do not tell a user that a recording was cut
    // short.
    let shape = FileShape::of(&bytes);
    let mcap_err = |e| ReplayError::Mcap {
        path: path.to_path_buf(),
        source: e,
        shape,
    };
    // Reading the summary first rejects a truncated file (it has no footer) before any message
    // is trusted.
    mcap::read::footer(&bytes).map_err(mcap_err)?;
    check_chunks(&bytes).map_err(|(offset, reason)| ReplayError::BadChunk {
        path: path.to_path_buf(),
        offset,
        reason,
    })?;
    let mut summary = EpisodeSummary {
        scan_id: None,
        level: None,
        rooms: Vec::new(),
        instruction: None,
        scores: Vec::new(),
        set: None,
        dialogue: Vec::new(),
        outcome: None,
        poses: 0,
        travelled_m: 0.0,
        collisions: 0,
        duration_s: 0.0,
        topics: BTreeMap::new(),
    };
    let mut first_ns: Option<u64> = None;
    let mut last_ns: u64 = 0;
    let mut last_xy: Option<(f64, f64)> = None;
    let mut messages = 0usize;
    let mut episode_messages = 0usize;
    for message in mcap::MessageStream::new(&bytes).map_err(mcap_err)? {
        let message = message.map_err(mcap_err)?;
        messages += 1;
        let topic = message.channel.topic.as_str();
        *summary.topics.entry(topic.to_owned()).or_insert(0) += 1;
        first_ns = Some(first_ns.map_or(message.log_time, |t| t.min(message.log_time)));
        last_ns = last_ns.max(message.log_time);
        let data = message.data.as_ref();
        let t_s = message.log_time as f64 / 1e9;
        let decode = |reason: String| ReplayError::Decode {
            path: path.to_path_buf(),
            topic: topic.to_owned(),
            sequence: message.sequence,
            log_time_ns: message.log_time,
            reason,
        };
        let known = match topic {
            topics::FLOOR_REGIONS => {
                let v = json_of(data).map_err(decode)?;
                summary.scan_id = v.get("scan_id").and_then(Value::as_str).map(str::to_owned);
                summary.level = v
                    .get("level")
                    .and_then(Value::as_u64)
                    .and_then(|l| usize::try_from(l).ok());
                summary.rooms = field(&v, "regions")
                    .and_then(from_json::<Vec<RoomSummary>>)
                    .map_err(decode)?;
                true
            }
            topics::INSTRUCTION => {
                let v = json_of(data).map_err(decode)?;
                summary.instruction = Some(
                    field(&v, "text")
                        .and_then(from_json::<String>)
                        .map_err(decode)?,
                );
                true
            }
            topics::SCORES => {
                let v = json_of(data).map_err(decode)?;
                summary.scores = field(&v, "scores")
                    .and_then(from_json::<Vec<RegionScore>>)
                    .map_err(decode)?;
                true
            }
            topics::SET => {
                summary.set = Some(
                    json_of(data)
                        .and_then(|v| from_json::<SetSummary>(&v))
                        .map_err(decode)?,
                );
                true
            }
            topics::DIALOGUE => {
                let log = fg::Log::decode(data).map_err(|e| decode(e.to_string()))?;
                let speaker = Speaker::from_name(&log.name)
                    .ok_or_else(|| decode(format!("unknown speaker `{}`", log.name)))?;
                summary.dialogue.push(TurnSummary {
                    t_s,
                    speaker,
                    text: log.message,
                });
                true
            }
            topics::POSE => {
                let p = fg::PoseInFrame::decode(data).map_err(|e| decode(e.to_string()))?;
                let pos = p
                    .pose
                    .and_then(|p| p.position)
                    .ok_or_else(|| decode("the pose has no position".into()))?;
                if let Some((x, y)) = last_xy {
                    summary.travelled_m += (pos.x - x).hypot(pos.y - y);
                }
                last_xy = Some((pos.x, pos.y));
                summary.poses += 1;
                true
            }
            topics::COLLISIONS => {
                let u = fg::SceneUpdate::decode(data).map_err(|e| decode(e.to_string()))?;
                summary.collisions += u.entities.len();
                true
            }
            topics::OUTCOME => {
                summary.outcome = Some(
                    json_of(data)
                        .and_then(|v| from_json::<Outcome>(&v))
                        .map_err(decode)?,
                );
                true
            }
            _ => {
                topic == topics::TF
                    || topic.starts_with(topics::VIEWS_PREFIX)
                    || topic.starts_with("/floor/")
                    || topic.starts_with("/chair/")
                    || topic == topics::PLAN
            }
        };
        if known {
            episode_messages += 1;
        }
    }
    if episode_messages == 0 {
        return Err(ReplayError::NotAnEpisode {
            path: path.to_path_buf(),
            messages,
        });
    }
    summary.duration_s = first_ns.map_or(0.0, |f| (last_ns - f) as f64 / 1e9);
    Ok(summary)
}
