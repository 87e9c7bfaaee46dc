//! The clarification dialogue: from the person's instruction to one chosen room.
//!
//! The agent extracts the room description from the instruction ([`crate::instruct`]), scores
//! it against every room of the floor, and forms a prediction set. It asks only when the set
//! does not name exactly one room:
//!
//! - one room: it drives there without a word;
//! - several rooms: it lists them with letters and short descriptions and asks which one (the
//!   person may answer "none of those" with a more detailed request, which is scored again,
//!   with the rooms already ruled out removed from the new set);
//! - no room (an empty set): it asks an open question and scores the detailed answer.
//!
//! Help, as in the paper, is "asked at least once". After [`DialogueConfig::max_questions`]
//! questions without an answer the agent stops asking and takes its most likely remaining
//! room; the outcome says so. Every turn is kept in a [`Transcript`].

use serde::{Deserialize, Serialize};

use crate::baselines::llm::parse_room_letter;
use crate::conformal::{ConformalError, Decision, PredictionSet};
use crate::instruct::InstructionParser;
use crate::scorer::ScorerError;
use crate::user::{Answer, Choice, Question, User};
use episode_events::Speaker;

/// How the agent runs the dialogue.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DialogueConfig {
    /// The most questions the agent asks before it takes its most likely remaining room.
    /// Default 3.
    pub max_questions: usize,
}

impl Default for DialogueConfig {
    fn default() -> Self {
        DialogueConfig { max_questions: 3 }
    }
}

/// One turn of the dialogue.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Turn {
    /// Who speaks.
    pub speaker: Speaker,
    /// What is said.
    pub text: String,
}

/// The turns of a dialogue, in order.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Transcript {
    /// The turns.
    pub turns: Vec<Turn>,
}

impl Transcript {
    fn say(&mut self, speaker: Speaker, text: impl Into<String>) {
        self.turns.push(Turn {
            speaker,
            text: text.into(),
        });
    }

    /// The transcript as lines `user: ...` / `agent: ...`.
    pub fn to_text(&self) -> String {
        let mut out = String::new();
        for t in &self.turns {
            out.push_str(t.speaker.name());
            out.push_str(": ");
            out.push_str(&t.text);
            out.push('\n');
        }
        out
    }
}

/// One scoring round: a description, its probabilities and the set formed from them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Round {
    /// The description the scorer was given (`None` when the request held none).
    pub description: Option<String>,
    /// The probabilities over the floor's rooms (empty when nothing was scored).
    pub probs: Vec<f64>,
    /// The set, rooms most likely first, after removing rooms already ruled out.
    pub set: Vec<usize>,
    /// Whether the set carries the conformal guarantee: only the instruction's first set does.
    /// A re-score after the person added detail (and ruled rooms out) follows a failure, so it
    /// is not exchangeable with the calibration pairs; no guarantee is claimed for it.
    pub calibrated: bool,
}

/// How the dialogue ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DialogueEnd {
    /// A set of one room: the agent chose without asking (or after the person added detail).
    Decided,
    /// The person named a candidate.
    Picked,
    /// The agent ran out of questions and took its most likely remaining room.
    GaveUp,
}

/// The result of a dialogue.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DialogueOutcome {
    /// The person's first instruction.
    pub instruction: String,
    /// The scoring rounds, the first one being the instruction's.
    pub rounds: Vec<Round>,
    /// The room the agent chose (position on the floor), if any.
    pub chosen: Option<usize>,
    /// Questions asked.
    pub questions: usize,
    /// Options read out, over every question that offered rooms.
    pub options_read: usize,
    /// How it ended.
    pub end: DialogueEnd,
    /// Every turn.
    pub transcript: Transcript,
}

impl DialogueOutcome {
    /// Whether the agent asked at least once (the paper's help).
    pub fn asked_help(&self) -> bool {
        self.questions > 0
    }

    /// The first set (of the instruction), rooms most likely first.
    pub fn first_set(&self) -> &[usize] {
        self.rounds.first().map_or(&[], |r| r.set.as_slice())
    }
}

/// Why a dialogue could not run.
#[derive(Debug, thiserror::Error)]
pub enum DialogueError {
    /// The scorer failed.
    #[error("scoring {description:?}")]
    Score {
        /// The description being scored.
        description: String,
        /// The scorer's error.
        #[source]
        source: Box<ScorerError>,
    },
    /// The prediction set could not be formed.
    #[error("forming the prediction set")]
    Set(#[from] ConformalError),
}

/// What the agent needs from the rest of the system to run a dialogue.
pub trait DialogueModel {
    /// The probabilities over the floor's rooms for a description.
    fn score(&mut self, description: &str) -> Result<Vec<f64>, ScorerError>;
    /// The prediction set of a row of probabilities.
    fn predict(&mut self, probs: &[f64]) -> Result<PredictionSet, ConformalError>;
    /// The short description the agent shows for a room (position on the floor).
    fn describe_room(&self, room: usize) -> String;
    /// Shows the person the floor map with the offered rooms lettered (`(letter, room)` pairs)
    /// and returns what the agent says about it; `None` when the agent has no map to show.
    fn show_options(&mut self, _options: &[(String, usize)]) -> Option<String> {
        None
    }
}

/// How many times a person may ask for the map before answering one question.
const MAP_REQUESTS_PER_QUESTION: usize = 3;

/// A room the agent offers when it asks: its position on the floor stays with the agent; the
/// person hears only the letter and the words ([`Choice`]).
#[derive(Debug, Clone, PartialEq, Eq)]
struct Candidate {
    room: usize,
    choice: Choice,
}

/// The candidates for `rooms` (positions on the floor), lettered in order, each worded by the
/// agent.
fn candidates(rooms: &[usize], model: &dyn DialogueModel) -> Vec<Candidate> {
    Choice::lettered(rooms.iter().map(|&r| model.describe_room(r)))
        .into_iter()
        .zip(rooms)
        .map(|(choice, &room)| Candidate { room, choice })
        .collect()
}

fn question_text(question: &Question) -> String {
    match question {
        Question::Open => {
            "I'm not sure which room you mean. Could you tell me more about it?".to_string()
        }
        Question::Choose(c) => {
            let list: Vec<String> = c
                .iter()
                .map(|c| format!("{}: {}", c.letter, c.description))
                .collect();
            format!(
                "I found {} rooms that could match. Which one do you mean? {}; or is it none of \
                 these?",
                c.len(),
                list.join("; ")
            )
        }
    }
}

/// The most likely room of `probs` not in `excluded` (ties: lower position).
fn top_remaining(probs: &[f64], excluded: &[usize]) -> Option<usize> {
    let mut best: Option<usize> = None;
    for (j, &p) in probs.iter().enumerate() {
        if excluded.contains(&j) {
            continue;
        }
        if best.is_none_or(|b| p > probs[b]) {
            best = Some(j);
        }
    }
    best
}

/// Runs the dialogue between the agent (`parser` and `model`) and `user`.
///
/// # Errors
///
/// [`DialogueError`] when scoring or the set fails; a request without a room phrase is not an
/// error (the agent asks an open question).
pub fn run_dialogue(
    user: &mut dyn User,
    parser: &dyn InstructionParser,
    model: &mut dyn DialogueModel,
    config: &DialogueConfig,
) -> Result<DialogueOutcome, DialogueError> {
    run_dialogue_with(user, parser, model, config, true)
}

/// The turns of a dialogue as they are spoken, or nothing when `on` is false (the text of a turn
/// is then never made).
struct Scribe {
    transcript: Transcript,
    on: bool,
}

impl Scribe {
    fn say(&mut self, speaker: Speaker, text: impl FnOnce() -> String) {
        if self.on {
            self.transcript.say(speaker, text());
        }
    }
}

/// [`run_dialogue`], keeping the transcript only when `transcribe` is true (else the outcome's
/// transcript is empty and everything else is the same): the embodied sweep runs hundreds of
/// thousands of dialogues whose words nobody reads.
pub(crate) fn run_dialogue_with(
    user: &mut dyn User,
    parser: &dyn InstructionParser,
    model: &mut dyn DialogueModel,
    config: &DialogueConfig,
    transcribe: bool,
) -> Result<DialogueOutcome, DialogueError> {
    let mut scribe = Scribe {
        transcript: Transcript::default(),
        on: transcribe,
    };
    let instruction = user.instruction();
    scribe.say(Speaker::User, || instruction.clone());
    let mut rounds = Vec::new();
    let mut excluded: Vec<usize> = Vec::new();
    let mut questions = 0;
    let mut options_read = 0;
    let mut request = instruction.clone();
    loop {
        let mut round = score_round(&request, parser, model, &excluded)?;
        round.calibrated = rounds.is_empty() && round.description.is_some();
        let decision = PredictionSet::new(round.set.clone(), round.probs.len().max(1))
            .map(|s| s.decision())
            .unwrap_or(Decision::AskOpen);
        let probs = round.probs.clone();
        rounds.push(round);
        let mut offered: Vec<Candidate> = Vec::new();
        let question = match decision {
            Decision::Single(room) => {
                return Ok(DialogueOutcome {
                    instruction,
                    rounds,
                    chosen: Some(room),
                    questions,
                    options_read,
                    end: DialogueEnd::Decided,
                    transcript: scribe.transcript,
                });
            }
            Decision::Ask(rooms) => {
                offered = candidates(&rooms, model);
                Question::Choose(offered.iter().map(|c| c.choice.clone()).collect())
            }
            Decision::AskOpen => Question::Open,
        };
        if questions >= config.max_questions {
            let chosen = match &question {
                Question::Choose(_) => offered.first().map(|c| c.room),
                Question::Open => top_remaining(&probs, &excluded),
            };
            if let Some(room) = chosen {
                scribe.say(Speaker::Agent, || {
                    format!("I'll take you to {}.", model.describe_room(room))
                });
            }
            return Ok(DialogueOutcome {
                instruction,
                rounds,
                chosen,
                questions,
                options_read,
                end: DialogueEnd::GaveUp,
                transcript: scribe.transcript,
            });
        }
        questions += 1;
        options_read += offered.len();
        scribe.say(Speaker::Agent, || question_text(&question));
        let mut map_requests = 0;
        let answer = loop {
            let answer = user.answer(&question);
            scribe.say(Speaker::User, || answer.text().to_string());
            if !matches!(answer, Answer::ShowMap { .. })
                || map_requests == MAP_REQUESTS_PER_QUESTION
            {
                break answer;
            }
            map_requests += 1;
            let options: Vec<(String, usize)> = offered
                .iter()
                .map(|c| (c.choice.letter.clone(), c.room))
                .collect();
            let said = model
                .show_options(&options)
                .unwrap_or_else(|| "I have no map to show, sorry.".to_string());
            scribe.say(Speaker::Agent, || said);
        };
        match answer {
            Answer::Pick { letter, .. } => {
                let picked = parse_room_letter(&letter)
                    .and_then(|i| offered.get(i))
                    .map(|c| c.room);
                if let Some(room) = picked {
                    scribe.say(Speaker::Agent, || {
                        format!("Okay, going to {}.", model.describe_room(room))
                    });
                    return Ok(DialogueOutcome {
                        instruction,
                        rounds,
                        chosen: Some(room),
                        questions,
                        options_read,
                        end: DialogueEnd::Picked,
                        transcript: scribe.transcript,
                    });
                }
                // A letter that names no candidate: ask again from the same request.
            }
            Answer::MoreDetail { request: r, .. } => {
                excluded.extend(offered.iter().map(|c| c.room));
                request = r;
            }
            // Too many requests for the map: ask again from the same request.
            Answer::ShowMap { .. } => {}
        }
    }
}

fn score_round(
    request: &str,
    parser: &dyn InstructionParser,
    model: &mut dyn DialogueModel,
    excluded: &[usize],
) -> Result<Round, DialogueError> {
    let Ok(description) = parser.room_description(request) else {
        return Ok(Round {
            description: None,
            probs: Vec::new(),
            set: Vec::new(),
            calibrated: false,
        });
    };
    let probs = model
        .score(&description)
        .map_err(|source| DialogueError::Score {
            description: description.clone(),
            source: Box::new(source),
        })?;
    let set = model.predict(&probs)?;
    let set = set
        .rooms()
        .iter()
        .copied()
        .filter(|r| !excluded.contains(r))
        .collect();
    Ok(Round {
        description: Some(description),
        probs,
        set,
        calibrated: false,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::conformal::Method;
    use crate::describe::fixtures::room;
    use crate::describe::{RoomFacts, Setting};
    use crate::instruct::RuleParser;
    use crate::user::{SimulatedUser, UserConfig};
    use scenes::{FloorId, RegionLabel};

    /// A scorer for the seam: a word-overlap softmax between the description and each room's
    /// facts, enough to exercise the dialogue's branches.
    struct OverlapModel {
        facts: Vec<RoomFacts>,
        qhat: f64,
    }

    impl DialogueModel for OverlapModel {
        fn score(&mut self, description: &str) -> Result<Vec<f64>, ScorerError> {
            let words: Vec<&str> = description.split_whitespace().collect();
            let logits: Vec<f64> = self
                .facts
                .iter()
                .map(|f| {
                    let mut s = 0.0;
                    let noun = f.label.name().to_lowercase();
                    if noun.split_whitespace().any(|n| words.contains(&n)) {
                        s += 2.0;
                    }
                    for o in &f.objects {
                        if words.contains(&o.name.as_str()) {
                            s += 1.5;
                        }
                        if let Some(c) = &o.attributes.colour
                            && words.contains(&c.as_str())
                        {
                            s += 1.0;
                        }
                    }
                    s
                })
                .collect();
            let max = logits.iter().copied().fold(f64::MIN, f64::max);
            let e: Vec<f64> = logits.iter().map(|l| (2.0 * (l - max)).exp()).collect();
            let z: f64 = e.iter().sum();
            Ok(e.iter().map(|x| x / z).collect())
        }

        fn predict(&mut self, probs: &[f64]) -> Result<PredictionSet, ConformalError> {
            let q = crate::conformal::Quantile {
                alpha: 0.1,
                n: 10,
                k: 9,
                qhat: self.qhat,
            };
            let p = crate::conformal::Predictor::new(Method::Lac, q)?;
            p.predict(probs, &mut rand::rng())
        }

        fn describe_room(&self, room: usize) -> String {
            let f = &self.facts[room];
            match f.objects.first() {
                Some(o) => format!(
                    "the {} with the {} {}",
                    f.label.name().to_lowercase(),
                    o.attributes.colour.as_deref().unwrap_or(""),
                    o.name
                ),
                None => format!("the {}", f.label.name().to_lowercase()),
            }
        }
    }

    fn facts() -> Vec<RoomFacts> {
        vec![
            room(
                0,
                RegionLabel::Bedroom,
                12.0,
                &[("bed", "white"), ("armchair", "green")],
                &[RegionLabel::Hallway],
            ),
            room(
                1,
                RegionLabel::Bedroom,
                10.0,
                &[("desk", "brown"), ("lamp", "black")],
                &[RegionLabel::Bathroom],
            ),
            room(2, RegionLabel::Kitchen, 14.0, &[("fridge", "silver")], &[]),
        ]
    }

    fn run(setting: Setting, intended: usize, qhat: f64, seed: u64) -> DialogueOutcome {
        let f = facts();
        let floor = FloorId {
            scan_id: "scan".into(),
            level: 0,
        };
        let mut user =
            SimulatedUser::seeded(&f, intended, setting, &UserConfig::default(), seed, &floor);
        let mut model = OverlapModel {
            facts: f.clone(),
            qhat,
        };
        run_dialogue(
            &mut user,
            &RuleParser,
            &mut model,
            &DialogueConfig::default(),
        )
        .expect("the dialogue runs")
    }

    #[test]
    fn ambiguous_bedroom_asks_and_the_user_picks() {
        // A q_hat of 0.9 keeps every room with probability >= 0.1: both bedrooms.
        let out = run(Setting::Ambiguous, 1, 0.9, 5);
        assert!(out.asked_help(), "{}", out.transcript.to_text());
        assert!(out.first_set().len() >= 2, "{:?}", out.rounds);
        assert_eq!(out.chosen, Some(1), "{}", out.transcript.to_text());
        assert_eq!(out.end, DialogueEnd::Picked);
        assert_eq!(out.questions, 1);
    }

    #[test]
    fn a_clear_request_needs_no_question() {
        let out = run(Setting::Brief, 2, 0.5, 1);
        assert_eq!(out.chosen, Some(2), "{}", out.transcript.to_text());
        assert!(!out.asked_help());
        assert_eq!(out.end, DialogueEnd::Decided);
        assert_eq!(out.transcript.turns.len(), 1);
    }

    #[test]
    fn empty_sets_ask_open_questions_and_give_up_after_the_limit() {
        // q_hat below 0 empties every set: the agent asks open questions, then guesses.
        let out = run(Setting::Ambiguous, 0, -1.0, 2);
        assert_eq!(out.questions, DialogueConfig::default().max_questions);
        assert_eq!(out.end, DialogueEnd::GaveUp);
        assert!(out.chosen.is_some());
        assert!(
            out.transcript.turns[1].text.contains("tell me more"),
            "{}",
            out.transcript.to_text()
        );
    }

    #[test]
    fn transcript_snapshot() {
        let out = run(Setting::Ambiguous, 1, 0.9, 11);
        insta::assert_snapshot!(out.transcript.to_text());
    }
}
