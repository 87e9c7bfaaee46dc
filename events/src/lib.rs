//! Episode events: what an episode tells its recorders, and the trait a recorder implements.
//!
//! An episode sends [`EpisodeEvent`]s to an [`EpisodeSink`] as it runs: first the static scene
//! (the floor and the wheelchair's shape), then, over simulated time, the decision (instruction,
//! room views, scores, the conformal set, the dialogue), the plan, the chair's poses, collisions
//! and the outcome. The events carry plain data (borrowed where the episode already owns it) and
//! no type of any viewer's SDK or of the agent: the crate is plain data (it depends on `serde`
//! and `thiserror` only), so the agent that sends events and the `record` crate that writes
//! them to Rerun and MCAP both depend on it, and neither depends on the other.
//!
//! Times are simulated time in seconds from the start of the episode. They never go back: every
//! sink checks that with an [`EventChecker`] and rejects an event that goes back in time, so a
//! file's timeline is always monotonic.

use std::collections::BTreeSet;
use std::path::PathBuf;

use serde::{Deserialize, Serialize};

/// The eight bytes every PNG file starts with.
const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', 0x0d, 0x0a, 0x1a, 0x0a];

/// A top-down image of the floor placed in the world frame (north up: image columns run along
/// world +x, image rows along world -y).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FloorMap<'a> {
    /// The image, as the bytes of a PNG file.
    pub png: &'a [u8],
    /// The world (x, y) of the image's top-left corner (the outer corner of pixel (0, 0)), metres.
    pub origin_m: [f64; 2],
    /// The side of one (square) pixel, metres.
    pub metres_per_pixel: f64,
}

/// A floor as its recorders draw it: its rooms' outlines and labels (plain data, built once per
/// floor by the agent from its floor model).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FloorPlan {
    /// The scan id of the house.
    pub scan_id: String,
    /// The level's index in the house.
    pub level: usize,
    /// The lowest z of the level's bounding box, metres (the floor height when no room has a
    /// finite one).
    pub level_min_z_m: f64,
    /// The rooms, in region index order.
    pub rooms: Vec<RoomOutline>,
}

/// One room of a [`FloorPlan`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RoomOutline {
    /// The region index (as in the `.house` file).
    pub region: usize,
    /// The Matterport3D region label code ("b").
    pub code: String,
    /// The label's name ("bedroom").
    pub label: String,
    /// The height of the room's floor, metres.
    pub floor_z_m: f64,
    /// The footprint polygon in world (x, y), metres.
    pub footprint_m: Vec<[f64; 2]>,
}

/// The wheelchair's shape, as a box around its footprint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChairShape<'a> {
    /// Length of the footprint along the chair's forward axis (its +x), metres.
    pub length_m: f64,
    /// Width of the footprint (along the chair's +y), metres.
    pub width_m: f64,
    /// Height of the box drawn for the chair, metres.
    pub height_m: f64,
    /// A short description of the model ("mid-wheel-drive power chair"), if known.
    pub description: Option<&'a str>,
}

/// One room's rendered view, shown to the scorer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RoomView<'a> {
    /// The region index (as in the `.house` file) the view shows.
    pub region: usize,
    /// The view, as the bytes of a PNG file.
    pub png: &'a [u8],
}

/// The score of one room for the instruction: the softmax over the floor's rooms.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RegionScore {
    /// The region index.
    pub region: usize,
    /// The probability f(X, Y) of the region, in [0, 1].
    pub probability: f64,
}

/// The conformal prediction set decided for the instruction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConformalSet<'a> {
    /// The region indices in the set, in the order the method ranks them.
    pub regions: &'a [usize],
    /// The name of the method that built the set ("lac-plus1", "no-help", ...).
    pub method: &'a str,
    /// The miscoverage level alpha, in [0, 1] (`None` for a rule without one, such as No
    /// Help).
    pub alpha: Option<f64>,
    /// The calibrated non-conformity threshold q_hat, in [0, 1] (`None` for a rule that is not
    /// calibrated, a baseline).
    pub q_hat: Option<f64>,
}

/// Who speaks in a dialogue turn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Speaker {
    /// The wheelchair's agent (a question).
    Agent,
    /// The person in the chair (an instruction or an answer).
    User,
}

impl Speaker {
    /// The lower-case name used in files and logs.
    pub fn name(self) -> &'static str {
        match self {
            Speaker::Agent => "agent",
            Speaker::User => "user",
        }
    }

    /// Parses [`Speaker::name`].
    pub fn from_name(name: &str) -> Option<Speaker> {
        match name {
            "agent" => Some(Speaker::Agent),
            "user" => Some(Speaker::User),
            _ => None,
        }
    }
}

/// One turn of the clarification dialogue.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DialogueTurn<'a> {
    /// Who speaks.
    pub speaker: Speaker,
    /// What is said.
    pub text: &'a str,
}

/// The chair's velocity in its own frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Velocity {
    /// Forward speed, metres per second.
    pub linear_mps: f64,
    /// Turn rate about z, radians per second (counter-clockwise positive).
    pub angular_radps: f64,
}

/// The chair's pose on the floor at one instant of simulated time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// Simulated time, seconds from the start of the episode.
    pub t_s: f64,
    /// Position x in the world frame, metres.
    pub x_m: f64,
    /// Position y in the world frame, metres.
    pub y_m: f64,
    /// Heading about z, radians (0 along world +x, counter-clockwise positive).
    pub yaw_rad: f64,
    /// The velocity, when the simulation reports it.
    pub velocity: Option<Velocity>,
}

/// A contact between the chair and the building.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Collision {
    /// Simulated time, seconds.
    pub t_s: f64,
    /// The contact point in the world frame, metres.
    pub position_m: [f64; 3],
}

/// The key facts of an episode's result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    /// The decision succeeded: the intended room was in the set (or was the single answer).
    pub decision_success: bool,
    /// The chair reached the chosen room.
    pub reached: bool,
    /// Why the episode ended ("reached", "timeout", "stuck", "no path", ...).
    pub reason: String,
    /// The size of the conformal set.
    pub set_size: usize,
    /// How many questions the agent asked.
    pub questions: usize,
    /// The room the person meant, when known.
    pub intended_region: Option<usize>,
    /// The room the agent drove to, if it chose one.
    pub chosen_region: Option<usize>,
    /// Simulated time the episode took, seconds.
    pub duration_s: f64,
}

/// Something that happened in an episode, as its recorders receive it.
#[derive(Debug, Clone, Copy)]
pub enum EpisodeEvent<'a> {
    /// The floor the episode runs on (static): its rooms with their footprints and labels, and
    /// optionally a top-down map image.
    Floor {
        /// The floor's rooms.
        plan: &'a FloorPlan,
        /// A top-down map image placed in the world frame.
        map: Option<FloorMap<'a>>,
    },
    /// The wheelchair's shape (static).
    Chair(ChairShape<'a>),
    /// The person's instruction.
    Instruction {
        /// Simulated time, seconds.
        t_s: f64,
        /// The instruction as said ("take me to the bedroom").
        text: &'a str,
    },
    /// The rooms' views shown to the scorer.
    RoomViews {
        /// Simulated time, seconds.
        t_s: f64,
        /// One view per room.
        views: &'a [RoomView<'a>],
    },
    /// The rooms' scores for the instruction.
    Scores {
        /// Simulated time, seconds.
        t_s: f64,
        /// One score per room.
        scores: &'a [RegionScore],
    },
    /// The prediction set.
    Set {
        /// Simulated time, seconds.
        t_s: f64,
        /// The set.
        set: ConformalSet<'a>,
    },
    /// A dialogue turn.
    Dialogue {
        /// Simulated time, seconds.
        t_s: f64,
        /// The turn.
        turn: DialogueTurn<'a>,
    },
    /// The planned path to the chosen room.
    Plan {
        /// Simulated time, seconds.
        t_s: f64,
        /// The path as a polyline of world (x, y), metres.
        path_m: &'a [[f64; 2]],
    },
    /// The chair's pose.
    Pose(Pose),
    /// A collision.
    Collision(Collision),
    /// The outcome (the last event of an episode).
    Outcome {
        /// Simulated time, seconds.
        t_s: f64,
        /// The outcome.
        outcome: &'a Outcome,
    },
}

impl EpisodeEvent<'_> {
    /// The event's simulated time, seconds; `None` for the static ones (floor, chair).
    pub fn time_s(&self) -> Option<f64> {
        match self {
            EpisodeEvent::Floor { .. } | EpisodeEvent::Chair(_) => None,
            EpisodeEvent::Instruction { t_s, .. }
            | EpisodeEvent::RoomViews { t_s, .. }
            | EpisodeEvent::Scores { t_s, .. }
            | EpisodeEvent::Set { t_s, .. }
            | EpisodeEvent::Dialogue { t_s, .. }
            | EpisodeEvent::Plan { t_s, .. }
            | EpisodeEvent::Outcome { t_s, .. } => Some(*t_s),
            EpisodeEvent::Pose(p) => Some(p.t_s),
            EpisodeEvent::Collision(c) => Some(c.t_s),
        }
    }

    /// The event's kind, as named in errors.
    pub fn kind(&self) -> &'static str {
        match self {
            EpisodeEvent::Floor { .. } => "floor",
            EpisodeEvent::Chair(_) => "chair",
            EpisodeEvent::Instruction { .. } => "instruction",
            EpisodeEvent::RoomViews { .. } => "room views",
            EpisodeEvent::Scores { .. } => "scores",
            EpisodeEvent::Set { .. } => "set",
            EpisodeEvent::Dialogue { .. } => "dialogue",
            EpisodeEvent::Plan { .. } => "plan",
            EpisodeEvent::Pose(_) => "pose",
            EpisodeEvent::Collision(_) => "collision",
            EpisodeEvent::Outcome { .. } => "outcome",
        }
    }
}

/// Why a sink could not record an event or finish its file.
#[derive(Debug, thiserror::Error)]
pub enum SinkError {
    /// An event's time lies before the previous event's.
    #[error(
        "{sink}: the {event} event at t = {t_s} s goes back in time (the previous event was at \
         t = {last_t_s} s)"
    )]
    TimeWentBack {
        /// The sink that rejected it.
        sink: &'static str,
        /// The event's kind.
        event: &'static str,
        /// The event's time, seconds.
        t_s: f64,
        /// The previous event's time, seconds.
        last_t_s: f64,
    },
    /// An event holds a value no file may hold.
    #[error("{sink}: invalid {event} event: {reason}")]
    InvalidEvent {
        /// The sink that rejected it.
        sink: &'static str,
        /// The event's kind.
        event: &'static str,
        /// What is wrong, and what was expected.
        reason: String,
    },
    /// Reading or writing a file failed.
    #[error("{sink}: {action} {path}")]
    Io {
        /// The sink.
        sink: &'static str,
        /// What it was doing ("cannot create", "cannot rename into").
        action: &'static str,
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// The format's writer failed.
    #[error("{sink}: writing {path} failed")]
    Backend {
        /// The sink.
        sink: &'static str,
        /// The file.
        path: PathBuf,
        /// The writer's error.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
}

/// Receives the events of one episode and writes them somewhere (one job: recording).
///
/// A sink is opened for one episode, gets its events in time order, and is consumed by
/// [`EpisodeSink::finish`], which completes its output. A sink dropped without `finish` (a
/// failed or aborted episode) leaves no output behind under its final name.
pub trait EpisodeSink: Send {
    /// Records one event. Rejects an invalid event or one that goes back in time; the sink stays
    /// usable after a rejected event.
    fn event(&mut self, ev: &EpisodeEvent<'_>) -> Result<(), SinkError>;

    /// Completes the output (flushes, writes indexes, renames the file into place).
    fn finish(self: Box<Self>) -> Result<(), SinkError>;

    /// Whether events are recorded at all; a caller may skip building costly events (encoding
    /// images, say) when this is false.
    fn is_recording(&self) -> bool {
        true
    }
}

/// A sink that records nothing, for when recording is off.
#[derive(Debug, Clone, Copy, Default)]
pub struct NullSink;

impl EpisodeSink for NullSink {
    fn event(&mut self, _ev: &EpisodeEvent<'_>) -> Result<(), SinkError> {
        Ok(())
    }

    fn finish(self: Box<Self>) -> Result<(), SinkError> {
        Ok(())
    }

    fn is_recording(&self) -> bool {
        false
    }
}

/// Sends every event to several sinks, in order.
#[derive(Default)]
pub struct MultiSink {
    sinks: Vec<Box<dyn EpisodeSink>>,
}

impl MultiSink {
    /// A sink that forwards to `sinks`.
    pub fn new(sinks: Vec<Box<dyn EpisodeSink>>) -> MultiSink {
        MultiSink { sinks }
    }

    /// Adds a sink.
    pub fn push(&mut self, sink: Box<dyn EpisodeSink>) {
        self.sinks.push(sink);
    }

    /// How many sinks it forwards to.
    pub fn len(&self) -> usize {
        self.sinks.len()
    }

    /// Whether it forwards to none.
    pub fn is_empty(&self) -> bool {
        self.sinks.is_empty()
    }
}

impl std::fmt::Debug for MultiSink {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MultiSink")
            .field("sinks", &self.sinks.len())
            .finish()
    }
}

impl EpisodeSink for MultiSink {
    fn event(&mut self, ev: &EpisodeEvent<'_>) -> Result<(), SinkError> {
        // Every sink gets the event even when an earlier one rejects it, so that the sinks stay
        // in step; the first error is reported.
        let mut first_err = None;
        for sink in &mut self.sinks {
            if let Err(e) = sink.event(ev) {
                first_err.get_or_insert(e);
            }
        }
        first_err.map_or(Ok(()), Err)
    }

    fn finish(self: Box<Self>) -> Result<(), SinkError> {
        // A failing sink must not keep the others from completing their files.
        let mut first_err = None;
        for sink in self.sinks {
            if let Err(e) = sink.finish() {
                first_err.get_or_insert(e);
            }
        }
        first_err.map_or(Ok(()), Err)
    }

    fn is_recording(&self) -> bool {
        self.sinks.iter().any(|s| s.is_recording())
    }
}

/// The checks every sink makes before it writes an event: values are finite and in range, PNGs
/// are PNGs, region indices name rooms of the floor (once a floor was recorded), and time never
/// goes back.
#[derive(Debug, Clone)]
pub struct EventChecker {
    sink: &'static str,
    last_t_s: Option<f64>,
    regions: Option<BTreeSet<usize>>,
}

impl EventChecker {
    /// A checker for the sink named `sink` (named in its errors).
    pub fn new(sink: &'static str) -> EventChecker {
        EventChecker {
            sink,
            last_t_s: None,
            regions: None,
        }
    }

    /// The latest time seen, seconds (0 before any timed event).
    pub fn now_s(&self) -> f64 {
        self.last_t_s.unwrap_or(0.0)
    }

    /// Checks `ev` and, if it is valid, advances the clock to its time. A rejected event leaves
    /// the checker as it was.
    pub fn check(&mut self, ev: &EpisodeEvent<'_>) -> Result<(), SinkError> {
        let invalid = |reason: String| SinkError::InvalidEvent {
            sink: self.sink,
            event: ev.kind(),
            reason,
        };
        if let Some(t_s) = ev.time_s() {
            if !t_s.is_finite() || t_s < 0.0 {
                return Err(invalid(format!(
                    "time must be a finite number of seconds >= 0, got {t_s}"
                )));
            }
            if let Some(last_t_s) = self.last_t_s
                && t_s < last_t_s
            {
                return Err(SinkError::TimeWentBack {
                    sink: self.sink,
                    event: ev.kind(),
                    t_s,
                    last_t_s,
                });
            }
        }
        self.check_values(ev).map_err(invalid)?;
        if let EpisodeEvent::Floor { plan, .. } = ev {
            self.regions = Some(plan.rooms.iter().map(|r| r.region).collect());
        }
        if let Some(t_s) = ev.time_s() {
            self.last_t_s = Some(t_s);
        }
        Ok(())
    }

    fn check_region(&self, region: usize) -> Result<(), String> {
        match &self.regions {
            Some(known) if !known.contains(&region) => Err(format!(
                "region {region} is not a room of the recorded floor (its rooms are {known:?})"
            )),
            _ => Ok(()),
        }
    }

    fn check_values(&self, ev: &EpisodeEvent<'_>) -> Result<(), String> {
        match ev {
            EpisodeEvent::Floor { plan, map } => {
                if self.regions.is_some() {
                    return Err("a floor was already recorded for this episode".into());
                }
                for room in &plan.rooms {
                    if let Some(p) = room.footprint_m.iter().find(|p| !finite(&p[..])) {
                        return Err(format!(
                            "region {} has a non-finite footprint point {p:?}",
                            room.region
                        ));
                    }
                }
                if let Some(map) = map {
                    check_png(map.png, "the floor map")?;
                    if !finite(&map.origin_m) {
                        return Err(format!("map origin {:?} is not finite", map.origin_m));
                    }
                    if !(map.metres_per_pixel.is_finite() && map.metres_per_pixel > 0.0) {
                        return Err(format!(
                            "map metres_per_pixel must be > 0, got {}",
                            map.metres_per_pixel
                        ));
                    }
                }
            }
            EpisodeEvent::Chair(shape) => {
                for (name, v) in [
                    ("length_m", shape.length_m),
                    ("width_m", shape.width_m),
                    ("height_m", shape.height_m),
                ] {
                    if !(v.is_finite() && v > 0.0) {
                        return Err(format!("chair {name} must be > 0, got {v}"));
                    }
                }
            }
            EpisodeEvent::Instruction { .. } | EpisodeEvent::Dialogue { .. } => {}
            EpisodeEvent::RoomViews { views, .. } => {
                let mut seen = BTreeSet::new();
                for view in *views {
                    self.check_region(view.region)?;
                    if !seen.insert(view.region) {
                        return Err(format!("region {} has two views", view.region));
                    }
                    check_png(view.png, &format!("the view of region {}", view.region))?;
                }
            }
            EpisodeEvent::Scores { scores, .. } => {
                let mut seen = BTreeSet::new();
                for s in *scores {
                    self.check_region(s.region)?;
                    if !seen.insert(s.region) {
                        return Err(format!("region {} is scored twice", s.region));
                    }
                    if !(0.0..=1.0).contains(&s.probability) {
                        return Err(format!(
                            "region {} has probability {}, expected a number in [0, 1]",
                            s.region, s.probability
                        ));
                    }
                }
            }
            EpisodeEvent::Set { set, .. } => {
                let mut seen = BTreeSet::new();
                for &r in set.regions {
                    self.check_region(r)?;
                    if !seen.insert(r) {
                        return Err(format!("region {r} is in the set twice"));
                    }
                }
                if let Some(alpha) = set.alpha.filter(|a| !(0.0..=1.0).contains(a)) {
                    return Err(format!("alpha must lie in [0, 1], got {alpha}"));
                }
                if let Some(q) = set.q_hat.filter(|q| !(0.0..=1.0).contains(q)) {
                    return Err(format!("q_hat must lie in [0, 1], got {q}"));
                }
            }
            EpisodeEvent::Plan { path_m, .. } => {
                if let Some(p) = path_m.iter().find(|p| !finite(&p[..])) {
                    return Err(format!("path point {p:?} is not finite"));
                }
            }
            EpisodeEvent::Pose(p) => {
                let v = p
                    .velocity
                    .map_or([0.0, 0.0], |v| [v.linear_mps, v.angular_radps]);
                if !finite(&[p.x_m, p.y_m, p.yaw_rad, v[0], v[1]]) {
                    return Err(format!("pose {p:?} is not finite"));
                }
            }
            EpisodeEvent::Collision(c) => {
                if !finite(&c.position_m) {
                    return Err(format!("position {:?} is not finite", c.position_m));
                }
            }
            EpisodeEvent::Outcome { outcome, .. } => {
                for r in [outcome.intended_region, outcome.chosen_region]
                    .into_iter()
                    .flatten()
                {
                    self.check_region(r)?;
                }
                if !(outcome.duration_s.is_finite() && outcome.duration_s >= 0.0) {
                    return Err(format!(
                        "duration_s must be >= 0, got {}",
                        outcome.duration_s
                    ));
                }
            }
        }
        Ok(())
    }
}

fn finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

fn check_png(bytes: &[u8], what: &str) -> Result<(), String> {
    if bytes.starts_with(&PNG_SIGNATURE) {
        Ok(())
    } else {
        Err(format!(
            "{what} is not a PNG file (it does not start with the PNG signature; {} bytes)",
            bytes.len()
        ))
    }
}

/// An error and its chain of causes on one line, `error: its cause: its cause ...`, for a record
/// that keeps errors as text and for tests of what a user reads (messages never repeat their
/// cause, so nothing is said twice).
pub fn error_chain(e: &dyn std::error::Error) -> String {
    let mut text = e.to_string();
    let mut cause = e.source();
    while let Some(c) = cause {
        text.push_str(": ");
        text.push_str(&c.to_string());
        cause = c.source();
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    fn floor() -> FloorPlan {
        let room = |region: usize, code: &str, label: &str| RoomOutline {
            region,
            code: code.into(),
            label: label.into(),
            floor_z_m: 0.0,
            footprint_m: vec![[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]],
        };
        FloorPlan {
            scan_id: "test".into(),
            level: 0,
            level_min_z_m: 0.0,
            rooms: vec![room(0, "k", "kitchen"), room(2, "b", "bedroom")],
        }
    }

    fn pose(t_s: f64) -> EpisodeEvent<'static> {
        EpisodeEvent::Pose(Pose {
            t_s,
            x_m: 1.0,
            y_m: 1.0,
            yaw_rad: 0.0,
            velocity: None,
        })
    }

    #[test]
    fn time_going_back_is_rejected_and_the_clock_stays() {
        let mut c = EventChecker::new("test");
        c.check(&pose(0.5)).unwrap();
        c.check(&pose(0.5)).unwrap();
        let err = c.check(&pose(0.25)).unwrap_err();
        assert!(
            matches!(err, SinkError::TimeWentBack { t_s, last_t_s, .. } if t_s == 0.25 && last_t_s == 0.5),
            "{err}"
        );
        assert!(err.to_string().contains("goes back in time"), "{err}");
        assert_eq!(c.now_s(), 0.5);
        c.check(&pose(1.0)).unwrap();
    }

    #[test]
    fn negative_and_nan_times_are_invalid() {
        let mut c = EventChecker::new("test");
        assert!(matches!(
            c.check(&pose(-1.0)),
            Err(SinkError::InvalidEvent { .. })
        ));
        assert!(matches!(
            c.check(&pose(f64::NAN)),
            Err(SinkError::InvalidEvent { .. })
        ));
    }

    #[test]
    fn regions_must_be_rooms_of_the_floor() {
        let floor = floor();
        let mut c = EventChecker::new("test");
        let scores = [RegionScore {
            region: 1,
            probability: 0.5,
        }];
        // Before the floor is known any index is taken; after it, only its rooms.
        c.check(&EpisodeEvent::Scores {
            t_s: 0.0,
            scores: &scores,
        })
        .unwrap();
        c.check(&EpisodeEvent::Floor {
            plan: &floor,
            map: None,
        })
        .unwrap();
        let err = c
            .check(&EpisodeEvent::Scores {
                t_s: 0.0,
                scores: &scores,
            })
            .unwrap_err();
        assert!(err.to_string().contains("region 1 is not a room"), "{err}");
        let ok = [RegionScore {
            region: 2,
            probability: 0.5,
        }];
        c.check(&EpisodeEvent::Scores {
            t_s: 0.0,
            scores: &ok,
        })
        .unwrap();
        let err = c
            .check(&EpisodeEvent::Floor {
                plan: &floor,
                map: None,
            })
            .unwrap_err();
        assert!(err.to_string().contains("already recorded"), "{err}");
    }

    #[test]
    fn bad_values_are_rejected_with_the_reason() {
        let mut c = EventChecker::new("test");
        let views = [RoomView {
            region: 0,
            png: b"GIF89a",
        }];
        let err = c
            .check(&EpisodeEvent::RoomViews {
                t_s: 0.0,
                views: &views,
            })
            .unwrap_err();
        assert!(err.to_string().contains("not a PNG"), "{err}");
        let scores = [RegionScore {
            region: 0,
            probability: 1.5,
        }];
        let err = c
            .check(&EpisodeEvent::Scores {
                t_s: 0.0,
                scores: &scores,
            })
            .unwrap_err();
        assert!(err.to_string().contains("[0, 1]"), "{err}");
        let set = ConformalSet {
            regions: &[0, 0],
            method: "conformal",
            alpha: Some(0.1),
            q_hat: Some(0.5),
        };
        let err = c.check(&EpisodeEvent::Set { t_s: 0.0, set }).unwrap_err();
        assert!(err.to_string().contains("twice"), "{err}");
        let err = c
            .check(&EpisodeEvent::Chair(ChairShape {
                length_m: 0.0,
                width_m: 0.6,
                height_m: 1.0,
                description: None,
            }))
            .unwrap_err();
        assert!(err.to_string().contains("length_m"), "{err}");
    }

    struct Counting {
        events: std::sync::Arc<std::sync::atomic::AtomicUsize>,
        checker: EventChecker,
    }

    impl EpisodeSink for Counting {
        fn event(&mut self, ev: &EpisodeEvent<'_>) -> Result<(), SinkError> {
            self.checker.check(ev)?;
            self.events
                .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            Ok(())
        }

        fn finish(self: Box<Self>) -> Result<(), SinkError> {
            Ok(())
        }
    }

    #[test]
    fn multi_sink_forwards_to_all_and_reports_the_first_error() {
        let n = std::sync::Arc::new(std::sync::atomic::AtomicUsize::new(0));
        let mk = || -> Box<dyn EpisodeSink> {
            Box::new(Counting {
                events: n.clone(),
                checker: EventChecker::new("count"),
            })
        };
        let mut multi = MultiSink::new(vec![mk(), mk()]);
        multi.push(Box::new(NullSink));
        assert_eq!(multi.len(), 3);
        assert!(multi.is_recording());
        multi.event(&pose(1.0)).unwrap();
        assert!(multi.event(&pose(0.0)).is_err());
        assert_eq!(n.load(std::sync::atomic::Ordering::Relaxed), 2);
        Box::new(multi).finish().unwrap();
        assert!(!NullSink.is_recording());
        assert!(!MultiSink::default().is_recording());
    }
}
