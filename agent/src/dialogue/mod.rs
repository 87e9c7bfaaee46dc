//! The clarification dialogue: from the person's instruction to one chosen room.
//!
//! The agent extracts the room description from the instruction ([`crate::instruct`]), scores
//! it against every room of the floor, and forms a prediction set. A set of one room is acted
//! on without a word. A larger set is turned into one room with the least of the person's
//! effort, in words the agent earned: every word it says of a room comes from its own reading
//! of the room's view and from its map ([`crate::perceive::FloorPercept`]), never from
//! annotations. Two strategies ([`Strategy`]):
//!
//! - [`Strategy::Narrow`] (the default): the agent keeps a belief over the rooms (the scores of
//!   the set's rooms, with a little weight left on the rest of the floor) and asks short
//!   questions chosen to split that belief as evenly as their answers allow (the greatest
//!   expected information gain): what kind of room it is, how large it is, whether it has an
//!   object or is next to a room of a type; then, once a few rooms hold most of the belief, it
//!   names at most [`DialogueConfig::max_options`] of them (something else counted), each in
//!   words that set it apart from the others offered ([`refer`]). Answers move the belief
//!   softly, weighted by the agent's confidence in what it perceived, so a misread room is not
//!   ruled out for good; "something else" with more detail is scored and joins the evidence.
//!   It listens: what the person said of their room in the agent's own words (a size, an
//!   object, a neighbour) is taken as answered (`listen.rs`), and a set too large for one
//!   question, or rooms no short question tells apart, make it ask the person to say more.
//! - [`Strategy::ReadAll`]: every room of the set read out at once, each by its likeliest type
//!   and most salient object; "none of those" with more detail is scored again with the rooms
//!   read out removed.
//!
//! An empty set makes the agent ask an open question and score the answer. Help, as in the
//! paper, is "asked at least once". After [`DialogueConfig::max_questions`] questions the
//! agent stops asking and takes its likeliest room; the outcome says so. Every turn is kept in
//! a [`Transcript`].

mod listen;
mod narrow;
mod refer;
mod user;

#[cfg(test)]
mod tests;

pub use user::{Answer, Choice, Feature, Question, User, parse_room_letter, room_letter};

use serde::{Deserialize, Serialize};

use crate::conformal::{ConformalError, Decision, PredictionSet};
use crate::instruct::InstructionParser;
use crate::perceive::FloorPercept;
use crate::scorer::ScorerError;
use episode_events::Speaker;

/// How the agent asks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Strategy {
    /// Short questions that split the belief over the rooms, then at most `max_options` rooms
    /// named apart.
    Narrow,
    /// Every room of the set read out at once.
    ReadAll,
}

impl Strategy {
    /// Both strategies.
    pub const ALL: [Strategy; 2] = [Strategy::Narrow, Strategy::ReadAll];

    /// The name in files and the configuration.
    pub fn name(self) -> &'static str {
        match self {
            Strategy::Narrow => "narrow",
            Strategy::ReadAll => "read-all",
        }
    }
}

/// Whether a dialogue of `strategy` whose first round formed `first_set` is steered by the sets
/// of its later rounds (those scored after the person added detail). A [`Strategy::Narrow`]
/// dialogue with a room in its first set is not: it reads only the probabilities of its later
/// rounds, which join its belief; their sets are formed (a rule that fails on a row fails the
/// dialogue) and kept in the outcome's rounds, never read. Before a first set holds a room it
/// asks open questions until one does, and [`Strategy::ReadAll`] reads every set out. A batch
/// shares the dialogue this says false of between set rules that form the same first set.
pub fn steered_by_later_sets(strategy: Strategy, first_set: &[usize]) -> bool {
    match strategy {
        Strategy::Narrow => first_set.is_empty(),
        Strategy::ReadAll => true,
    }
}

/// How the agent runs the dialogue.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DialogueConfig {
    /// How it asks. Default `narrow`.
    pub strategy: Strategy,
    /// The most questions the agent asks before it takes its likeliest room. Default 5.
    pub max_questions: usize,
    /// The most options a question reads out, "something else" counted (`narrow` only; the
    /// `read-all` strategy reads the whole set). At least 2. Default 4.
    pub max_options: usize,
    /// The share of the belief the rooms the agent can name apart must hold before it names
    /// them (`narrow`), in (0, 1]. Default 0.8.
    pub name_mass: f64,
    /// The weight left on each room outside the first set, relative to its score (`narrow`),
    /// in [0, 1]: the set may miss the room, and "something else" then moves the belief
    /// there. Default 0.05.
    pub outside_weight: f64,
    /// Whether the agent first asks the person to say more about their room when the set
    /// holds more rooms than one question can name (`narrow` only): their own words, heard and
    /// scored, tell it more than a yes or no on what it may have misread. Default true.
    pub describe_first: bool,
}

impl Default for DialogueConfig {
    fn default() -> Self {
        DialogueConfig {
            strategy: Strategy::Narrow,
            max_questions: 5,
            max_options: 4,
            name_mass: 0.8,
            outside_weight: 0.05,
            describe_first: true,
        }
    }
}

impl DialogueConfig {
    /// Checks the ranges: a name of the field and its range when one is out.
    ///
    /// # Errors
    ///
    /// The message names the field, the value and the range.
    pub fn validate(&self) -> Result<(), String> {
        if self.max_options < 2 {
            return Err(format!(
                "dialogue.max_options: must be at least 2 (one room and something else), got {}",
                self.max_options
            ));
        }
        if self.max_questions > 64 {
            return Err(format!(
                "dialogue.max_questions: must be at most 64, got {}",
                self.max_questions
            ));
        }
        if !(self.name_mass > 0.0 && self.name_mass <= 1.0) {
            return Err(format!(
                "dialogue.name_mass: must be in (0, 1], got {}",
                self.name_mass
            ));
        }
        if !(0.0..=1.0).contains(&self.outside_weight) {
            return Err(format!(
                "dialogue.outside_weight: must be in [0, 1], got {}",
                self.outside_weight
            ));
        }
        Ok(())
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
    /// Options read out, over every question ("something else" counted where offered).
    pub options_read: usize,
    /// The most options one question read out.
    pub max_options_read: usize,
    /// Words the agent said to the person, over every turn.
    pub words_spoken: usize,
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

/// What the agent needs from the rest of the system to run a dialogue: its scores and its set
/// rule (its words come from its perception of the floor, given beside).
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
    /// Shows the person the floor map with the offered rooms lettered (`(letter, room)` pairs)
    /// and returns what the agent says about it; `None` when the agent has no map to show.
    fn show_options(&mut self, _options: &[(String, usize)]) -> Option<String> {
        None
    }
    /// Whether the dialogue keeps its words in the outcome's transcript. Default true; a batch
    /// that runs hundreds of thousands of dialogues whose words nobody reads says false, and the
    /// text of a turn is then never kept (everything else is the same).
    fn transcribe(&self) -> bool {
        true
    }
}

/// How many times a person may ask for the map before answering one question.
const MAP_REQUESTS_PER_QUESTION: usize = 3;

/// The words of a question as the agent says it.
pub fn question_text(question: &Question) -> String {
    let list = |c: &[Choice]| -> String {
        c.iter()
            .map(|c| format!("{}: {}", c.letter, c.description))
            .collect::<Vec<_>>()
            .join("; ")
    };
    match question {
        Question::Open => {
            "I'm not sure which room you mean. Could you tell me more about it?".to_string()
        }
        Question::More => "What else can you tell me about it?".to_string(),
        Question::Choose(c) => format!("Is it {}; or something else?", list(c)),
        Question::Kind(c) => {
            let kinds: Vec<&str> = c.iter().map(|c| c.description.as_str()).collect();
            format!("Is it {}, or something else?", kinds.join(", "))
        }
        Question::Size(c) => {
            let sizes: Vec<String> = c
                .iter()
                .map(|c| format!("a {} room", c.description))
                .collect();
            format!("Is it {}?", or_list(&sizes))
        }
        Question::YesNo(f) => f.question(),
    }
}

/// "a, b or c".
fn or_list(items: &[String]) -> String {
    match items {
        [] => String::new(),
        [one] => one.clone(),
        [init @ .., last] => format!("{} or {last}", init.join(", ")),
    }
}

fn word_count(text: &str) -> usize {
    text.split_whitespace().count()
}

/// The state one dialogue shares between its strategies: who speaks, what is said, the rounds
/// scored and the questions asked.
pub(crate) struct Session<'a> {
    user: &'a mut dyn User,
    parser: &'a dyn InstructionParser,
    model: &'a mut dyn DialogueModel,
    percept: &'a FloorPercept,
    config: &'a DialogueConfig,
    transcript: Transcript,
    transcribe: bool,
    instruction: String,
    rounds: Vec<Round>,
    questions: usize,
    options_read: usize,
    max_options_read: usize,
    words_spoken: usize,
}

impl Session<'_> {
    fn say(&mut self, speaker: Speaker, text: String) {
        if speaker == Speaker::Agent {
            self.words_spoken += word_count(&text);
        }
        self.say_quietly(speaker, text);
    }

    /// Says `text` as the agent to the person (a statement, not a question: the person hears
    /// it), and keeps it.
    fn tell(&mut self, text: String) {
        self.user.hear(&text);
        self.say(Speaker::Agent, text);
    }

    fn say_quietly(&mut self, speaker: Speaker, text: String) {
        if self.transcribe {
            self.transcript.say(speaker, text);
        }
    }

    fn end(self, chosen: Option<usize>, end: DialogueEnd) -> DialogueOutcome {
        DialogueOutcome {
            instruction: self.instruction,
            rounds: self.rounds,
            chosen,
            questions: self.questions,
            options_read: self.options_read,
            max_options_read: self.max_options_read,
            words_spoken: self.words_spoken,
            end,
            transcript: self.transcript,
        }
    }

    /// Scores `request` (the first round is the instruction's, and only it is calibrated) and
    /// keeps the round; the set leaves out `excluded`.
    fn score(&mut self, request: &str, excluded: &[usize]) -> Result<Round, DialogueError> {
        let mut round = score_round(request, self.parser, self.model, excluded)?;
        round.calibrated = self.rounds.is_empty() && round.description.is_some();
        self.rounds.push(round.clone());
        Ok(round)
    }

    /// Asks `question` (with `offered`, the rooms behind its options, for a map) and returns
    /// the person's answer; a request to see the map is answered and the question asked again.
    fn ask(&mut self, question: &Question, offered: &[usize]) -> Answer {
        self.questions += 1;
        let read = question.options_read();
        self.options_read += read;
        self.max_options_read = self.max_options_read.max(read);
        self.say(Speaker::Agent, question_text(question));
        let mut map_requests = 0;
        loop {
            let answer = self.user.answer(question);
            self.say(Speaker::User, answer.text().to_string());
            if !matches!(answer, Answer::ShowMap { .. })
                || map_requests == MAP_REQUESTS_PER_QUESTION
            {
                return answer;
            }
            map_requests += 1;
            let options: Vec<(String, usize)> = offered
                .iter()
                .enumerate()
                .map(|(i, &room)| (room_letter(i), room))
                .collect();
            let said = self
                .model
                .show_options(&options)
                .unwrap_or_else(|| "I have no map to show, sorry.".to_string());
            self.tell(said);
        }
    }
}

/// Runs the dialogue between the agent (`parser`, `model` and its reading of the floor,
/// `percept`) and `user`.
///
/// # Errors
///
/// [`DialogueError`] when scoring or the set fails; a request without a room phrase is not an
/// error (the agent asks an open question).
pub fn run_dialogue(
    user: &mut dyn User,
    parser: &dyn InstructionParser,
    model: &mut dyn DialogueModel,
    percept: &FloorPercept,
    config: &DialogueConfig,
) -> Result<DialogueOutcome, DialogueError> {
    let transcribe = model.transcribe();
    let instruction = user.instruction();
    let mut session = Session {
        user,
        parser,
        model,
        percept,
        config,
        transcript: Transcript::default(),
        transcribe,
        instruction: instruction.clone(),
        rounds: Vec::new(),
        questions: 0,
        options_read: 0,
        max_options_read: 0,
        words_spoken: 0,
    };
    session.say(Speaker::User, instruction.clone());
    let first = session.score(&instruction, &[])?;
    match config.strategy {
        Strategy::Narrow => narrow::run(session, first),
        Strategy::ReadAll => read_all(session, first),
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

/// [`Strategy::ReadAll`]: every room of the set read out at once, each by its caption.
fn read_all(mut s: Session<'_>, first: Round) -> Result<DialogueOutcome, DialogueError> {
    let mut round = first;
    let mut excluded: Vec<usize> = Vec::new();
    loop {
        let decision = PredictionSet::new(round.set.clone(), round.probs.len().max(1))
            .map(|set| set.decision())
            .unwrap_or(Decision::AskOpen);
        let (question, offered) = match decision {
            Decision::Single(room) => return Ok(s.end(Some(room), DialogueEnd::Decided)),
            Decision::Ask(rooms) => {
                let words = rooms.iter().map(|&r| refer::caption(s.percept, r));
                (Question::Choose(Choice::lettered(words)), rooms)
            }
            Decision::AskOpen => (Question::Open, Vec::new()),
        };
        if s.questions >= s.config.max_questions {
            let chosen = offered
                .first()
                .copied()
                .or_else(|| top_remaining(&round.probs, &excluded));
            if let Some(room) = chosen {
                let words = refer::caption(s.percept, room);
                s.tell(format!("I'll take you to {words}."));
            }
            return Ok(s.end(chosen, DialogueEnd::GaveUp));
        }
        match s.ask(&question, &offered) {
            Answer::Pick { letter, .. } => {
                if let Some(&room) = parse_room_letter(&letter).and_then(|i| offered.get(i)) {
                    let words = refer::caption(s.percept, room);
                    s.tell(format!("Okay, going to {words}."));
                    return Ok(s.end(Some(room), DialogueEnd::Picked));
                }
                // A letter that names no option: ask again from the same request.
            }
            Answer::MoreDetail { request, .. } => {
                excluded.extend(offered.iter().copied());
                round = s.score(&request, &excluded)?;
            }
            // Too many requests for the map, or an answer that does not fit the question: ask
            // again from the same request.
            Answer::ShowMap { .. } | Answer::Yes { .. } | Answer::No { .. } => {}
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
