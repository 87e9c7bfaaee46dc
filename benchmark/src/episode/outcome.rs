//! What one episode produced: the line of `episodes.jsonl` and of `swpc episode`'s output.

use serde::{Deserialize, Serialize};

use crate::describe::Setting;
use agent::dialogue::{DialogueEnd, Turn};

/// Why an episode did not reach the intended room.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FailureReason {
    /// The task succeeded.
    None,
    /// The agent chose, and reached, a room other than the intended one.
    WrongRoom,
    /// No path leads from the start into the chosen room.
    NoPath,
    /// The chair collided after its last replan allowed; the drive stopped.
    CollisionStop,
    /// The chair stopped making progress, without a new collision, after its last replan
    /// allowed; the drive stopped.
    Stuck,
    /// The drive ran out of simulated time.
    Timeout,
    /// The chosen room has no pose at its arrival depth where the chair fits (a closet or a
    /// toilet smaller than the chair); the chair did not set off.
    RoomTooSmall,
    /// The episode could not run (a floor, view, scorer or simulation error); see `error`.
    Error,
}

impl FailureReason {
    /// The name written in files.
    pub fn name(self) -> &'static str {
        match self {
            FailureReason::None => "none",
            FailureReason::WrongRoom => "wrong_room",
            FailureReason::NoPath => "no_path",
            FailureReason::CollisionStop => "collision_stop",
            FailureReason::Stuck => "stuck",
            FailureReason::Timeout => "timeout",
            FailureReason::RoomTooSmall => "room_too_small",
            FailureReason::Error => "error",
        }
    }
}

/// The key that names an episode: floor, intended room and setting (with the experiment's
/// seed, it fixes every draw of the episode).
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct EpisodeKey {
    /// The scan id.
    pub scan: String,
    /// The level index.
    pub level: usize,
    /// The intended room's region index.
    pub target: usize,
    /// The setting of the instruction.
    pub setting: Setting,
}

impl EpisodeKey {
    /// A file-name-safe name: `<scan>_level<L>_region<R>_<setting>`.
    pub fn file_stem(&self) -> String {
        let scan: String = self
            .scan
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || c == '-' {
                    c
                } else {
                    '_'
                }
            })
            .collect();
        format!(
            "{scan}_level{}_region{}_{}",
            self.level,
            self.target,
            self.setting.name()
        )
    }
}

/// The outcome of one episode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeOutcome {
    /// The scan id.
    pub scan: String,
    /// The level index.
    pub level: usize,
    /// The intended room's region index.
    pub target: usize,
    /// The setting of the instruction.
    pub setting: Setting,
    /// The experiment's seed.
    pub seed: u64,
    /// The error rate of the set rule (`null` for a rule without one, such as No Help).
    pub alpha: Option<f64>,
    /// The set rule: a conformal method or a baseline (`lac-plus1`, `no-help`, ...).
    pub method: String,
    /// The first instruction said.
    pub instruction: String,
    /// The room the agent chose to drive to (region index), if any.
    pub chosen: Option<usize>,
    /// The agent chose the intended room.
    pub recognition_success: bool,
    /// The chair reached the room it chose.
    pub navigation_success: bool,
    /// The chair reached the intended room.
    pub task_success: bool,
    /// The agent asked at least once.
    pub asked_help: bool,
    /// Questions asked.
    pub questions: usize,
    /// How the dialogue ended.
    pub dialogue_end: Option<DialogueEnd>,
    /// Size of the first prediction set.
    pub set_size: usize,
    /// Whether the first prediction set held the intended room.
    pub first_set_covered: bool,
    /// Options the agent read out, over all its questions ("something else" counted where
    /// offered).
    pub options_read: usize,
    /// The most options one question read out.
    #[serde(default)]
    pub max_options_read: usize,
    /// Words the agent said to the person.
    #[serde(default)]
    pub words_spoken: usize,
    /// Sets formed after the first, by re-scoring once the person added detail: they carry no
    /// conformal guarantee (only the first set does), and are reported as uncalibrated.
    pub uncalibrated_sets: usize,
    /// Rooms on the floor.
    pub rooms_on_floor: usize,
    /// Length of the path the chair drove, metres.
    pub path_length_m: f64,
    /// Length of the shortest path from the start to the arrival depth inside the intended
    /// room, metres (`null` when the reference plan failed or the episode did not drive).
    pub shortest_path_m: Option<f64>,
    /// Success weighted by path length: task success times shortest / max(driven, shortest);
    /// 0 when there is no reference path.
    pub spl: f64,
    /// Collisions counted by the simulation.
    pub collisions: u64,
    /// Simulated time of the drive, seconds.
    pub sim_time_s: f64,
    /// Why the task failed (`none` when it succeeded).
    pub failure_reason: FailureReason,
    /// The error, when the episode could not run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// The dialogue, turn by turn.
    #[serde(default)]
    pub transcript: Vec<Turn>,
}

impl EpisodeOutcome {
    /// The episode's key.
    pub fn key(&self) -> EpisodeKey {
        EpisodeKey {
            scan: self.scan.clone(),
            level: self.level,
            target: self.target,
            setting: self.setting,
        }
    }

    /// An episode that could not run: every success false, `failure_reason` `error`.
    pub fn failed(
        key: &EpisodeKey,
        seed: u64,
        alpha: Option<f64>,
        method: &str,
        error: String,
    ) -> Self {
        EpisodeOutcome {
            scan: key.scan.clone(),
            level: key.level,
            target: key.target,
            setting: key.setting,
            seed,
            alpha,
            method: method.to_string(),
            instruction: String::new(),
            chosen: None,
            recognition_success: false,
            navigation_success: false,
            task_success: false,
            asked_help: false,
            questions: 0,
            dialogue_end: None,
            set_size: 0,
            first_set_covered: false,
            options_read: 0,
            max_options_read: 0,
            words_spoken: 0,
            uncalibrated_sets: 0,
            rooms_on_floor: 0,
            path_length_m: 0.0,
            shortest_path_m: None,
            spl: 0.0,
            collisions: 0,
            sim_time_s: 0.0,
            failure_reason: FailureReason::Error,
            error: Some(error),
            transcript: Vec::new(),
        }
    }
}

/// Success weighted by path length (Anderson et al. 2018): `success * l / max(p, l)` with l the
/// shortest path and p the path driven; 1 for a success that needed no driving (l = 0, the
/// start inside the room), 0 without success or without a reference path (`None`: a failed
/// reference plan is not a path of length 0).
pub fn spl(success: bool, shortest_m: Option<f64>, driven_m: f64) -> f64 {
    match shortest_m {
        Some(l) if success && l.is_finite() && l >= 0.0 => {
            let p = driven_m.max(l);
            if p > 0.0 { l / p } else { 1.0 }
        }
        _ => 0.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spl_cases() {
        assert_eq!(spl(false, Some(5.0), 5.0), 0.0);
        assert_eq!(spl(true, Some(5.0), 10.0), 0.5);
        assert_eq!(spl(true, Some(5.0), 4.0), 1.0);
        // Starting inside the room: nothing to drive.
        assert_eq!(spl(true, Some(0.0), 0.0), 1.0);
        // A failed reference plan gives no SPL of 1.
        assert_eq!(spl(true, None, 0.0), 0.0);
        assert_eq!(spl(true, None, 7.0), 0.0);
    }

    #[test]
    fn names_and_json() {
        assert_eq!(FailureReason::CollisionStop.name(), "collision_stop");
        assert_eq!(FailureReason::Stuck.name(), "stuck");
        assert_eq!(
            serde_json::to_string(&FailureReason::Stuck).unwrap(),
            "\"stuck\""
        );
        let key = EpisodeKey {
            scan: "a b".into(),
            level: 1,
            target: 3,
            setting: Setting::Brief,
        };
        assert_eq!(key.file_stem(), "a_b_level1_region3_brief");
        let o = EpisodeOutcome::failed(&key, 0, Some(0.1), "lac", "boom".into());
        let text = serde_json::to_string(&o).unwrap();
        assert!(text.contains("\"failure_reason\":\"error\""), "{text}");
        let back: EpisodeOutcome = serde_json::from_str(&text).unwrap();
        assert_eq!(back, o);
        assert_eq!(back.key(), key);
    }
}
