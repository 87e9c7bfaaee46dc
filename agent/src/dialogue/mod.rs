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

mod user;

pub use user::{Answer, Choice, Question, User, parse_room_letter, room_letter};

use serde::{Deserialize, Serialize};

use crate::conformal::{ConformalError, Decision, PredictionSet};
use crate::instruct::InstructionParser;
use crate::scorer::ScorerError;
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
    /// The prediction set of a row of probabilities, scored for `description` (a rule that
    /// conditions on what the description says reads it; the others use the row alone).
    fn predict(
        &mut self,
        description: &str,
        probs: &[f64],
    ) -> Result<PredictionSet, ConformalError>;
    /// The short description the agent shows for a room (position on the floor).
    fn describe_room(&self, room: usize) -> String;
    /// Shows the person the floor map with the offered rooms lettered (`(letter, room)` pairs)
    /// and returns what the agent says about it; `None` when the agent has no map to show.
    fn show_options(&mut self, _options: &[(String, usize)]) -> Option<String> {
        None
    }
    /// Whether the dialogue keeps its words in the outcome's transcript. Default true; a batch
    /// that runs hundreds of thousands of dialogues whose words nobody reads says false, and the
    /// text of a turn is then never made (everything else is the same).
    fn transcribe(&self) -> bool {
        true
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
    let mut scribe = Scribe {
        transcript: Transcript::default(),
        on: model.transcribe(),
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
    let set = model.predict(&description, &probs)?;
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
    use std::collections::{HashMap, VecDeque};

    use super::*;
    use crate::conformal::{Method, Predictor, Quantile};
    use crate::instruct::RuleParser;

    /// A person who says a fixed instruction and then the scripted answers, in order; it keeps
    /// every question it hears.
    struct Script {
        instruction: String,
        answers: VecDeque<Answer>,
        heard: Vec<Question>,
    }

    impl Script {
        fn new(instruction: &str, answers: Vec<Answer>) -> Script {
            Script {
                instruction: instruction.into(),
                answers: answers.into(),
                heard: Vec::new(),
            }
        }
    }

    impl User for Script {
        fn instruction(&mut self) -> String {
            self.instruction.clone()
        }
        fn answer(&mut self, question: &Question) -> Answer {
            self.heard.push(question.clone());
            self.answers.pop_front().unwrap_or(Answer::MoreDetail {
                request: "the room".into(),
                text: "the room".into(),
            })
        }
    }

    /// Fixed probabilities per description (uniform for any other), LAC sets at a fixed q_hat,
    /// and rooms worded by their position.
    struct Fixed {
        rows: HashMap<&'static str, Vec<f64>>,
        rooms: usize,
        qhat: f64,
        words: bool,
    }

    impl DialogueModel for Fixed {
        fn score(&mut self, description: &str) -> Result<Vec<f64>, ScorerError> {
            Ok(self
                .rows
                .get(description)
                .cloned()
                .unwrap_or_else(|| vec![1.0 / self.rooms as f64; self.rooms]))
        }
        fn predict(
            &mut self,
            _description: &str,
            probs: &[f64],
        ) -> Result<PredictionSet, ConformalError> {
            let q = Quantile {
                alpha: 0.1,
                n: 10,
                k: 9,
                qhat: self.qhat,
            };
            Predictor::new(Method::Lac, q)?.predict(probs, &mut rand::rng())
        }
        fn describe_room(&self, room: usize) -> String {
            format!("room {room}")
        }
        fn transcribe(&self) -> bool {
            self.words
        }
    }

    fn model(qhat: f64) -> Fixed {
        Fixed {
            rows: HashMap::from([
                ("the bedroom", vec![0.45, 0.45, 0.05, 0.05]),
                ("the bedroom with the desk", vec![0.3, 0.05, 0.15, 0.5]),
                ("the kitchen", vec![0.02, 0.02, 0.94, 0.02]),
            ]),
            rooms: 4,
            qhat,
            words: true,
        }
    }

    fn pick(letter: &str) -> Answer {
        Answer::Pick {
            letter: letter.into(),
            text: format!("{letter}, please."),
        }
    }

    fn run(user: &mut Script, model: &mut Fixed) -> DialogueOutcome {
        run_dialogue(user, &RuleParser, model, &DialogueConfig::default()).expect("runs")
    }

    #[test]
    fn one_room_is_chosen_without_a_word() {
        let mut user = Script::new("Take me to the kitchen.", vec![]);
        let out = run(&mut user, &mut model(0.5));
        assert_eq!(
            (out.chosen, out.end, out.questions),
            (Some(2), DialogueEnd::Decided, 0)
        );
        assert!(user.heard.is_empty());
        assert_eq!(out.transcript.turns.len(), 1);
    }

    #[test]
    fn a_set_of_several_rooms_is_read_out_and_the_named_one_chosen() {
        let mut user = Script::new("Take me to the bedroom.", vec![pick("B")]);
        let out = run(&mut user, &mut model(0.6));
        assert_eq!(out.first_set(), [0, 1]);
        assert_eq!((out.chosen, out.end), (Some(1), DialogueEnd::Picked));
        assert_eq!((out.questions, out.options_read), (1, 2));
        let Question::Choose(options) = &user.heard[0] else {
            panic!("{:?}", user.heard)
        };
        let words: Vec<&str> = options.iter().map(|c| c.description.as_str()).collect();
        assert_eq!(words, ["room 0", "room 1"]);
    }

    #[test]
    fn none_of_these_rules_the_offered_rooms_out_of_the_next_set() {
        let more = Answer::MoreDetail {
            request: "the bedroom with the desk".into(),
            text: "None of those. The bedroom with the desk.".into(),
        };
        // q_hat 0.9 keeps every room with p >= 0.1: rooms 0 and 1 first, then 3, 0 and 2 of
        // the answer, less room 0, which the person ruled out.
        let mut user = Script::new("the bedroom", vec![more, pick("A")]);
        let out = run(&mut user, &mut model(0.9));
        assert_eq!(out.rounds.len(), 2);
        assert_eq!(out.rounds[1].set, [3, 2], "rooms 0 and 1 were ruled out");
        assert!(out.rounds[0].calibrated && !out.rounds[1].calibrated);
        assert_eq!((out.chosen, out.questions), (Some(3), 2));
    }

    #[test]
    fn empty_sets_ask_open_questions_until_the_limit_then_take_the_top_room() {
        let mut user = Script::new("the bedroom", vec![]);
        let out = run(&mut user, &mut model(-1.0));
        assert_eq!(out.questions, DialogueConfig::default().max_questions);
        assert_eq!(out.end, DialogueEnd::GaveUp);
        assert!(user.heard.iter().all(|q| *q == Question::Open));
        assert!(out.chosen.is_some());
    }

    #[test]
    fn a_letter_that_names_no_option_is_asked_again() {
        let mut user = Script::new("the bedroom", vec![pick("Q"), pick("A")]);
        let out = run(&mut user, &mut model(0.6));
        assert_eq!((out.chosen, out.questions), (Some(0), 2));
    }

    #[test]
    fn a_dialogue_without_words_ends_the_same() {
        let answers = || vec![pick("B")];
        let spoken = run(&mut Script::new("the bedroom", answers()), &mut model(0.6));
        let mut quiet_model = model(0.6);
        quiet_model.words = false;
        let quiet = run(&mut Script::new("the bedroom", answers()), &mut quiet_model);
        assert!(quiet.transcript.turns.is_empty());
        assert_eq!(
            (quiet.chosen, quiet.questions, quiet.rounds),
            (spoken.chosen, spoken.questions, spoken.rounds)
        );
    }
}
