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

/// Reads the episode recorded in the MCAP file at `path`, checking its CRCs.
pub fn read_episode(path: &Path) -> Result<EpisodeSummary, ReplayError> {
    let bytes = std::fs::read(path).map_err(|e| ReplayError::Io {
        path: path.to_path_buf(),
        source: e,
    })?;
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
