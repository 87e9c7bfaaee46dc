//! The simulated person in the wheelchair: says where to go and answers the agent's questions.
//!
//! A [`SimulatedUser`] has one intended room on one floor and speaks at one of the three levels
//! of detail of [`Setting`]. Its instruction is a room description from [`crate::describe`]
//! wrapped in a request phrasing ([`crate::instruct::wrap_request`]); calibration and test floors
//! go through exactly this process, so their instructions are exchangeable, which is what the
//! conformal guarantee needs.
//!
//! Answers come from the ground truth: shown candidate rooms (letters with short descriptions),
//! the user names the intended one, or says it is not among them and asks again with more
//! detail; asked an open question, it adds detail. Each added detail raises the level one step
//! (ambiguous, then brief, then detailed). With [`UserConfig::error_rate`] above 0 the user
//! sometimes answers wrongly (names another candidate, or names one when the room is not listed).
//!
//! Every draw comes from a `ChaCha8Rng` seeded by [`user_seed`] from (seed, floor, room,
//! setting), so an episode's words do not depend on which thread runs it or in which order.

use rand::seq::IndexedRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use scenes::FloorId;
use serde::{Deserialize, Serialize};

use crate::baselines::llm::room_letter;
use crate::describe::{Describer, RoomFacts, Setting, TemplateConfig, TemplateDescriber};
use crate::instruct::wrap_request;

/// How the simulated user behaves.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct UserConfig {
    /// Probability, per answer, that the user answers a clarification question wrongly: names
    /// a candidate other than the intended room, or names a candidate when the intended room is
    /// not listed. In [0, 1]; default 0 (a truthful user, as the paper assumes).
    pub error_rate: f64,
    /// How descriptions are worded (see [`TemplateConfig`]); defaults as there.
    pub describe: TemplateConfig,
}

impl Default for UserConfig {
    fn default() -> Self {
        UserConfig {
            error_rate: 0.0,
            describe: TemplateConfig::default(),
        }
    }
}

/// A stable 64-bit seed from the parts that name one user: the experiment's seed, the floor,
/// the intended room's region index and the setting. FNV-1a over the parts' bytes, finished
/// with SplitMix64 so that nearby inputs give unrelated seeds; independent of the platform and
/// of the Rust version (unlike `std`'s hashers, whose output is not guaranteed).
pub fn user_seed(seed: u64, floor: &FloorId, region: usize, setting: Setting) -> u64 {
    stable_hash(&[
        &seed.to_le_bytes(),
        floor.scan_id.as_bytes(),
        &(floor.level as u64).to_le_bytes(),
        &(region as u64).to_le_bytes(),
        setting.name().as_bytes(),
    ])
}

/// FNV-1a over parts (each followed by a 0xff separator so that ("ab", "c") and ("a", "bc")
/// differ), finished with SplitMix64.
pub fn stable_hash(parts: &[&[u8]]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for part in parts {
        for &b in part.iter().chain(std::iter::once(&0xff)) {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    splitmix64(h)
}

fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A room the agent shows the user when it asks.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct CandidateRoom {
    /// The room's position on the floor (index into the floor's rooms).
    pub room: usize,
    /// The letter it is shown with ("A", "B", ...).
    pub letter: String,
    /// A short description of it, as the agent sees it.
    pub description: String,
}

impl CandidateRoom {
    /// Candidates for `rooms` (positions on the floor), lettered in order.
    pub fn lettered(rooms: &[usize], describe: impl Fn(usize) -> String) -> Vec<CandidateRoom> {
        rooms
            .iter()
            .enumerate()
            .map(|(i, &room)| CandidateRoom {
                room,
                letter: room_letter(i),
                description: describe(room),
            })
            .collect()
    }
}

/// A question of the agent.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Question {
    /// "Which of these rooms do you mean?", with the candidates.
    Choose(Vec<CandidateRoom>),
    /// "Which room do you mean? Tell me more." (the set was empty).
    Open,
}

/// What the user means by an answer, with the words said.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Answer {
    /// The user names a candidate by its letter.
    Pick {
        /// The letter said.
        letter: String,
        /// The words said ("B, please.").
        text: String,
    },
    /// The user says the room is not among the candidates, or answers an open question, and
    /// says a new, more detailed request.
    MoreDetail {
        /// The new request, a full instruction the agent parses as it parsed the first one.
        request: String,
        /// The words said ("None of those. Take me to ...").
        text: String,
    },
}

impl Answer {
    /// The words said.
    pub fn text(&self) -> &str {
        match self {
            Answer::Pick { text, .. } | Answer::MoreDetail { text, .. } => text,
        }
    }
}

/// The person the agent talks to: they give the instruction and answer the agent's questions.
/// The dialogue sees a person only through this trait, so it cannot learn which room they mean
/// other than by asking.
pub trait User {
    /// The first instruction ("Could you take me to the bedroom with the green armchair?").
    fn instruction(&mut self) -> String;
    /// The answer to a question of the agent.
    fn answer(&mut self, question: &Question) -> Answer;
}

/// The simulated person in the chair, with one intended room that only it knows.
#[derive(Debug, Clone)]
pub struct SimulatedUser<'a> {
    facts: &'a [RoomFacts],
    intended: usize,
    setting: Setting,
    level: Setting,
    describer: TemplateDescriber,
    error_rate: f64,
    rng: ChaCha8Rng,
}

const PICK_PHRASES: &[&str] = &[
    "{}, please.",
    "It's {}.",
    "I mean {}.",
    "{}.",
    "Room {}, thanks.",
    "That would be {}.",
];

const NOT_LISTED: &[&str] = &[
    "None of those.",
    "No, it's not one of these.",
    "It's not any of those.",
    "Neither, actually.",
    "None of them.",
];

const OPEN_OPENERS: &[&str] = &["Sure.", "Okay.", "Let me be clearer.", "Well,"];

impl<'a> SimulatedUser<'a> {
    /// A user who means room `intended` (a position in `facts`, the floor's rooms) and speaks
    /// at `setting`, drawing every choice from `rng`.
    pub fn new(
        facts: &'a [RoomFacts],
        intended: usize,
        setting: Setting,
        config: &UserConfig,
        rng: ChaCha8Rng,
    ) -> SimulatedUser<'a> {
        SimulatedUser {
            facts,
            intended,
            setting,
            level: setting,
            describer: TemplateDescriber::new(config.describe.clone()),
            error_rate: config.error_rate.clamp(0.0, 1.0),
            rng,
        }
    }

    /// A user seeded by [`user_seed`] for `(seed, floor, region of intended, setting)`.
    pub fn seeded(
        facts: &'a [RoomFacts],
        intended: usize,
        setting: Setting,
        config: &UserConfig,
        seed: u64,
        floor: &FloorId,
    ) -> SimulatedUser<'a> {
        let region = facts.get(intended).map_or(intended, |f| f.region);
        let rng = ChaCha8Rng::seed_from_u64(user_seed(seed, floor, region, setting));
        SimulatedUser::new(facts, intended, setting, config, rng)
    }

    /// The setting the user started at.
    pub fn setting(&self) -> Setting {
        self.setting
    }

    fn request(&mut self, level: Setting) -> String {
        let description = self
            .describer
            .describe(self.facts, self.intended, level, &mut self.rng);
        wrap_request(&description, &mut self.rng)
    }

    /// One level more detailed than the last one spoken (detailed stays detailed).
    fn raise_level(&mut self) -> Setting {
        self.level = match self.level {
            Setting::Ambiguous => Setting::Brief,
            Setting::Brief | Setting::Detailed => Setting::Detailed,
        };
        self.level
    }

    fn pick(&mut self, letter: &str) -> Answer {
        let phrase = PICK_PHRASES.choose(&mut self.rng).copied().unwrap_or("{}.");
        Answer::Pick {
            letter: letter.to_string(),
            text: phrase.replacen("{}", letter, 1),
        }
    }

    fn more_detail(&mut self, opener_phrases: &[&str]) -> Answer {
        let opener = opener_phrases.choose(&mut self.rng).copied().unwrap_or("");
        let level = self.raise_level();
        let request = self.request(level);
        Answer::MoreDetail {
            text: format!("{opener} {request}").trim().to_string(),
            request,
        }
    }
}

impl User for SimulatedUser<'_> {
    fn instruction(&mut self) -> String {
        self.request(self.level)
    }

    /// Answers a question truthfully, except with probability `error_rate`.
    fn answer(&mut self, question: &Question) -> Answer {
        let wrong = self.error_rate > 0.0 && self.rng.random_bool(self.error_rate);
        match question {
            Question::Open => self.more_detail(OPEN_OPENERS),
            Question::Choose(candidates) => {
                let listed = candidates.iter().find(|c| c.room == self.intended);
                match (listed, wrong) {
                    (Some(c), false) => {
                        let letter = c.letter.clone();
                        self.pick(&letter)
                    }
                    (Some(_), true) => {
                        let others: Vec<&CandidateRoom> = candidates
                            .iter()
                            .filter(|c| c.room != self.intended)
                            .collect();
                        match others.choose(&mut self.rng) {
                            Some(c) => {
                                let letter = c.letter.clone();
                                self.pick(&letter)
                            }
                            // The only candidate is the intended room: no wrong pick exists.
                            None => {
                                let letter = candidates[0].letter.clone();
                                self.pick(&letter)
                            }
                        }
                    }
                    (None, true) if !candidates.is_empty() => {
                        let letter = candidates
                            .choose(&mut self.rng)
                            .map(|c| c.letter.clone())
                            .unwrap_or_default();
                        self.pick(&letter)
                    }
                    (None, _) => self.more_detail(NOT_LISTED),
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::describe::fixtures::room;
    use scenes::RegionLabel;

    fn facts() -> Vec<RoomFacts> {
        vec![
            room(
                4,
                RegionLabel::Bedroom,
                12.0,
                &[("bed", "white"), ("armchair", "green")],
                &[RegionLabel::Hallway],
            ),
            room(
                7,
                RegionLabel::Bedroom,
                10.0,
                &[("bed", "blue"), ("desk", "brown")],
                &[RegionLabel::Bathroom],
            ),
            room(9, RegionLabel::Kitchen, 14.0, &[("fridge", "silver")], &[]),
        ]
    }

    fn floor() -> FloorId {
        FloorId {
            scan_id: "scan".into(),
            level: 0,
        }
    }

    #[test]
    fn seeds_are_stable_and_distinct() {
        let f = floor();
        let a = user_seed(0, &f, 4, Setting::Brief);
        assert_eq!(a, user_seed(0, &f, 4, Setting::Brief));
        assert_ne!(a, user_seed(1, &f, 4, Setting::Brief));
        assert_ne!(a, user_seed(0, &f, 5, Setting::Brief));
        assert_ne!(a, user_seed(0, &f, 4, Setting::Detailed));
        assert_ne!(stable_hash(&[b"ab", b"c"]), stable_hash(&[b"a", b"bc"]));
        // A fixed value (FNV-1a with a 0xff separator, then SplitMix64, computed by hand): a
        // change of the hash would silently change every experiment.
        assert_eq!(stable_hash(&[b"swpc"]), 0xbaaa_f45e_c876_6b0f);
    }

    #[test]
    fn instruction_is_a_request_for_the_room() {
        let f = facts();
        let mut u = SimulatedUser::seeded(
            &f,
            0,
            Setting::Ambiguous,
            &UserConfig::default(),
            3,
            &floor(),
        );
        let inst = u.instruction();
        assert!(!inst.contains("armchair"), "{inst}");
        let mut u =
            SimulatedUser::seeded(&f, 2, Setting::Brief, &UserConfig::default(), 3, &floor());
        let inst = u.instruction();
        assert!(inst.contains("fridge"), "{inst}");
    }

    #[test]
    fn truthful_answers() {
        let f = facts();
        let mut u = SimulatedUser::seeded(
            &f,
            1,
            Setting::Ambiguous,
            &UserConfig::default(),
            0,
            &floor(),
        );
        let cands = CandidateRoom::lettered(&[0, 1], |r| format!("room {r}"));
        match u.answer(&Question::Choose(cands)) {
            Answer::Pick { letter, text } => {
                assert_eq!(letter, "B");
                assert!(text.contains('B'), "{text}");
            }
            other => panic!("{other:?}"),
        }
        let cands = CandidateRoom::lettered(&[0, 2], |r| format!("room {r}"));
        match u.answer(&Question::Choose(cands)) {
            Answer::MoreDetail { request, .. } => {
                // One level up from ambiguous: the type and one object.
                assert!(
                    request.contains("bed") || request.contains("desk"),
                    "{request}"
                );
            }
            other => panic!("{other:?}"),
        }
        assert!(matches!(
            u.answer(&Question::Open),
            Answer::MoreDetail { .. }
        ));
    }

    #[test]
    fn error_rate_one_always_misleads() {
        let f = facts();
        let config = UserConfig {
            error_rate: 1.0,
            ..UserConfig::default()
        };
        for seed in 0..20 {
            let mut u = SimulatedUser::seeded(&f, 1, Setting::Brief, &config, seed, &floor());
            let cands = CandidateRoom::lettered(&[0, 1, 2], |r| format!("room {r}"));
            match u.answer(&Question::Choose(cands)) {
                Answer::Pick { letter, .. } => assert_ne!(letter, "B"),
                other => panic!("{other:?}"),
            }
            let cands = CandidateRoom::lettered(&[0, 2], |r| format!("room {r}"));
            assert!(matches!(
                u.answer(&Question::Choose(cands)),
                Answer::Pick { .. }
            ));
        }
    }
}
