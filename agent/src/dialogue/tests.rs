//! The dialogue against scripted and truthful people on a hand-made reading of a floor.

use std::collections::{BTreeSet, VecDeque};

use super::*;
use crate::conformal::{Method, Predictor, Quantile};
use crate::instruct::RuleParser;
use crate::perceive::{ROOM_TYPES, RoomPercept, Seen, SeenObject, SizeWord};

/// What is true of one room, as its person knows it.
#[derive(Debug, Clone)]
struct Truth {
    kind: &'static str,
    objects: Vec<&'static str>,
    size: SizeWord,
    neighbours: Vec<usize>,
}

/// The agent's reading of a room: `kind` with probability `confidence` (the rest spread over
/// the other types), the objects seen with confidence 0.7.
fn percept_of(t: &Truth, confidence: f64) -> RoomPercept {
    let rest = (1.0 - confidence) / (ROOM_TYPES.len() - 1) as f64;
    let mut types: Vec<Seen> = ROOM_TYPES
        .iter()
        .map(|&w| Seen {
            word: w,
            confidence: if w == t.kind { confidence } else { rest },
        })
        .collect();
    types.sort_by(|a, b| b.confidence.total_cmp(&a.confidence));
    let seen = |word, confidence| Seen { word, confidence };
    RoomPercept::new(
        types,
        t.objects
            .iter()
            .map(|&o| SeenObject {
                object: seen(o, 0.7),
                colour: seen("white", 0.2),
                material: seen("wood", 0.3),
            })
            .collect(),
        Vec::new(),
        0.05,
        t.size,
        t.neighbours.clone(),
    )
}

fn truth(
    kind: &'static str,
    objects: &[&'static str],
    size: SizeWord,
    neighbours: &[usize],
) -> Truth {
    Truth {
        kind,
        objects: objects.to_vec(),
        size,
        neighbours: neighbours.to_vec(),
    }
}

/// Twelve rooms of seven types: three bedrooms and three bathrooms that differ in objects, size
/// or neighbours.
fn house() -> Vec<Truth> {
    use SizeWord::{Large, Medium, Small};
    vec![
        truth("bedroom", &["bed", "desk"], Medium, &[6]),
        truth("bedroom", &["bed", "armchair"], Large, &[6]),
        truth("bedroom", &["bed"], Small, &[3]),
        truth("bathroom", &["bathtub"], Medium, &[2]),
        truth("bathroom", &["shower"], Small, &[6]),
        truth("bathroom", &["bathtub", "mirror"], Large, &[8]),
        truth("hallway", &[], Medium, &[0, 1, 4, 7]),
        truth("kitchen", &["refrigerator"], Large, &[6, 8]),
        truth("living room", &["sofa"], Large, &[5, 7]),
        truth("office", &["desk"], Small, &[9]),
        truth("office", &["bookshelf"], Medium, &[10]),
        truth("closet", &[], Small, &[11]),
    ]
}

fn floor_of(rooms: &[Truth], confidence: f64) -> FloorPercept {
    FloorPercept {
        rooms: rooms.iter().map(|t| percept_of(t, confidence)).collect(),
    }
}

/// A person who knows their room (`intended`) and answers truthfully from it and the words
/// they hear; they keep every question.
struct Truthful {
    rooms: Vec<Truth>,
    intended: usize,
    instruction: String,
    heard: Vec<Question>,
}

impl Truthful {
    fn new(rooms: Vec<Truth>, intended: usize) -> Truthful {
        Truthful {
            rooms,
            intended,
            instruction: "Take me to the room.".into(),
            heard: Vec::new(),
        }
    }

    /// Every word true of the room, and the words that hold a phrase together.
    fn words(&self) -> BTreeSet<&str> {
        let t = &self.rooms[self.intended];
        let mut w: BTreeSet<&str> = ["the", "a", "an", "with", "next", "to"].into();
        w.extend(t.kind.split(' '));
        w.extend(t.objects.iter().flat_map(|o| o.split(' ')));
        w.extend(t.size.word());
        for &n in &t.neighbours {
            w.extend(self.rooms[n].kind.split(' '));
        }
        w
    }

    /// Whether every word of an option is true of the room: its type noun, its size and
    /// objects before "next to", and a neighbour's type after it.
    fn fits(&self, text: &str) -> bool {
        let t = &self.rooms[self.intended];
        let (head, next) = match text.split_once(" next to the ") {
            Some((h, n)) => (h, Some(n)),
            None => (text, None),
        };
        let w = self.words();
        let neighbour_ok =
            next.is_none_or(|n| t.neighbours.iter().any(|&r| self.rooms[r].kind == n));
        let kind_ok = head.contains(t.kind);
        let others: Vec<&str> = self.rooms.iter().map(|r| r.kind).collect();
        let foreign_kind = others
            .iter()
            .any(|k| *k != t.kind && !t.kind.contains(k) && head.contains(k));
        neighbour_ok && kind_ok && !foreign_kind && head.split_whitespace().all(|x| w.contains(x))
    }
}

impl User for Truthful {
    fn instruction(&mut self) -> String {
        self.instruction.clone()
    }

    fn answer(&mut self, question: &Question) -> Answer {
        self.heard.push(question.clone());
        let t = self.rooms[self.intended].clone();
        let pick = |letter: &str| Answer::Pick {
            letter: letter.into(),
            text: format!("{letter}."),
        };
        let none = Answer::MoreDetail {
            request: "the room".into(),
            text: "Something else.".into(),
        };
        match question {
            Question::Choose(c) => c
                .iter()
                .find(|c| self.fits(&c.description))
                .map_or(none, |c| pick(&c.letter)),
            Question::Kind(c) => c
                .iter()
                .find(|c| c.description.ends_with(t.kind))
                .map_or(none, |c| pick(&c.letter)),
            Question::Size(c) => {
                let word = match t.size {
                    SizeWord::Small => "small",
                    SizeWord::Medium => "medium-sized",
                    SizeWord::Large => "large",
                };
                c.iter()
                    .find(|c| c.description == word)
                    .map_or(none, |c| pick(&c.letter))
            }
            Question::YesNo(f) => {
                let truth = match f {
                    Feature::Has(o) => t.objects.iter().any(|x| o.ends_with(x)),
                    Feature::NextTo(k) => t
                        .neighbours
                        .iter()
                        .any(|&n| k.ends_with(self.rooms[n].kind)),
                };
                if truth {
                    Answer::Yes {
                        text: "Yes.".into(),
                    }
                } else {
                    Answer::No { text: "No.".into() }
                }
            }
            Question::Open | Question::More => none,
        }
    }
}

/// A person who says a fixed instruction and then the scripted answers, in order.
struct Script {
    answers: VecDeque<Answer>,
    heard: Vec<Question>,
}

impl User for Script {
    fn instruction(&mut self) -> String {
        "Take me to the room.".into()
    }
    fn answer(&mut self, question: &Question) -> Answer {
        self.heard.push(question.clone());
        self.answers.pop_front().unwrap_or(Answer::MoreDetail {
            request: "the room".into(),
            text: "the room".into(),
        })
    }
}

/// Fixed probabilities for every description; LAC sets at a fixed q_hat.
struct Fixed {
    probs: Vec<f64>,
    qhat: f64,
}

impl DialogueModel for Fixed {
    fn score(&mut self, _description: &str) -> Result<Vec<f64>, ScorerError> {
        Ok(self.probs.clone())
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
}

fn uniform(n: usize) -> Fixed {
    Fixed {
        probs: vec![1.0 / n as f64; n],
        qhat: 0.99,
    }
}

fn run(
    user: &mut dyn User,
    model: &mut Fixed,
    floor: &FloorPercept,
    config: &DialogueConfig,
) -> DialogueOutcome {
    run_dialogue(user, &RuleParser, model, floor, config).expect("the dialogue runs")
}

#[test]
fn every_room_of_a_large_set_is_reached_in_few_questions_of_at_most_four_options() {
    let rooms = house();
    let floor = floor_of(&rooms, 0.8);
    let mut questions = 0;
    for intended in 0..rooms.len() {
        let mut user = Truthful::new(rooms.clone(), intended);
        let out = run(
            &mut user,
            &mut uniform(rooms.len()),
            &floor,
            &DialogueConfig::default(),
        );
        assert_eq!(out.first_set().len(), rooms.len());
        assert_eq!(
            out.chosen,
            Some(intended),
            "room {intended}:\n{}",
            out.transcript.to_text()
        );
        assert!(out.max_options_read <= 4, "{}", out.transcript.to_text());
        questions += out.questions;
    }
    // Twelve equally likely rooms are 3.6 bits: a few questions, not one a room.
    let mean = questions as f64 / rooms.len() as f64;
    assert!(mean <= 4.0, "{mean} questions on average");
}

#[test]
fn a_set_that_spans_types_is_asked_its_type_before_its_rooms() {
    let rooms = house();
    let floor = floor_of(&rooms, 0.8);
    let mut user = Truthful::new(rooms.clone(), 4);
    run(
        &mut user,
        &mut uniform(rooms.len()),
        &floor,
        &DialogueConfig::default(),
    );
    // A type question comes before any list of rooms (a size question may come first: the
    // type answers are weighed through the type confusion, so on this floor the size splits
    // the belief better).
    let kind = user
        .heard
        .iter()
        .position(|q| matches!(q, Question::Kind(_)));
    let rooms = user
        .heard
        .iter()
        .position(|q| matches!(q, Question::Choose(_)));
    assert!(
        matches!((kind, rooms), (Some(k), Some(r)) if k < r) || (kind.is_some() && rooms.is_none()),
        "{:?}",
        user.heard
    );
}

#[test]
fn two_options_never_read_the_same() {
    // Two bedrooms the agent cannot tell apart and a kitchen.
    let mut rooms = vec![
        truth("bedroom", &["bed"], SizeWord::Medium, &[]),
        truth("bedroom", &["bed"], SizeWord::Medium, &[]),
        truth("kitchen", &["refrigerator"], SizeWord::Medium, &[]),
    ];
    rooms.extend(house().into_iter().skip(3).map(|mut t| {
        t.neighbours.clear();
        t
    }));
    let floor = floor_of(&rooms, 0.8);
    for intended in 0..2 {
        let mut user = Truthful::new(rooms.clone(), intended);
        let out = run(
            &mut user,
            &mut uniform(rooms.len()),
            &floor,
            &DialogueConfig::default(),
        );
        for q in &user.heard {
            if let Question::Choose(c) = q {
                let texts: BTreeSet<&str> = c.iter().map(|c| c.description.as_str()).collect();
                assert_eq!(texts.len(), c.len(), "{}", out.transcript.to_text());
            }
        }
        assert!(out.max_options_read <= 4);
    }
}

#[test]
fn a_room_the_agent_misreads_is_not_ruled_out_for_good() {
    // The agent reads the person's bedroom (room 0) as an office; the person says "bedroom"
    // and then, offered the other bedrooms, something else.
    let rooms = house();
    let mut floor = floor_of(&rooms, 0.8);
    let mut misread = rooms[0].clone();
    misread.kind = "office";
    floor.rooms[0] = percept_of(&misread, 0.6);
    // It still gives the bedroom a fair chance, as a misread view does.
    for t in &mut floor.rooms[0].types {
        if t.word == "bedroom" {
            t.confidence = 0.25;
        }
    }
    floor.rooms[0]
        .types
        .sort_by(|a, b| b.confidence.total_cmp(&a.confidence));
    let mut user = Truthful::new(rooms.clone(), 0);
    let config = DialogueConfig {
        max_questions: 10,
        ..DialogueConfig::default()
    };
    let out = run(&mut user, &mut uniform(rooms.len()), &floor, &config);
    assert_eq!(out.chosen, Some(0), "{}", out.transcript.to_text());
}

#[test]
fn one_room_is_chosen_without_a_word() {
    let rooms = house();
    let floor = floor_of(&rooms, 0.8);
    let mut probs = vec![0.001; rooms.len()];
    probs[7] = 1.0 - 0.001 * (rooms.len() - 1) as f64;
    let mut model = Fixed { probs, qhat: 0.5 };
    let mut user = Script {
        answers: VecDeque::new(),
        heard: Vec::new(),
    };
    let out = run(&mut user, &mut model, &floor, &DialogueConfig::default());
    assert_eq!(
        (out.chosen, out.questions, out.end),
        (Some(7), 0, DialogueEnd::Decided)
    );
    assert_eq!(out.words_spoken, 0);
}

#[test]
fn read_all_reads_the_whole_set_at_once() {
    let rooms = house();
    let floor = floor_of(&rooms, 0.8);
    let mut user = Script {
        answers: VecDeque::from([Answer::Pick {
            letter: "C".into(),
            text: "C.".into(),
        }]),
        heard: Vec::new(),
    };
    let config = DialogueConfig {
        strategy: Strategy::ReadAll,
        ..DialogueConfig::default()
    };
    let out = run(&mut user, &mut uniform(rooms.len()), &floor, &config);
    assert_eq!(out.max_options_read, rooms.len() + 1);
    assert_eq!(out.end, DialogueEnd::Picked);
    assert_eq!(out.chosen, Some(out.first_set()[2]));
}

/// The dialogue on [`house`] with a person who answers "something else" (with no more detail)
/// to every question, and what they heard.
fn never_says_which() -> (Script, DialogueOutcome) {
    let rooms = house();
    let floor = floor_of(&rooms, 0.8);
    let mut user = Script {
        answers: VecDeque::new(),
        heard: Vec::new(),
    };
    let out = run(
        &mut user,
        &mut uniform(rooms.len()),
        &floor,
        &DialogueConfig::default(),
    );
    (user, out)
}

#[test]
fn a_person_who_never_says_which_gets_the_likeliest_room_after_the_last_question() {
    let (user, out) = never_says_which();
    assert_eq!(out.end, DialogueEnd::GaveUp);
    assert_eq!(out.questions, DialogueConfig::default().max_questions);
    assert!(out.chosen.is_some());
    assert!(user.heard.iter().all(|q| q.options_read() <= 4));
}

#[test]
fn a_type_the_person_denied_is_never_offered_again() {
    // A person who answers "something else" to everything: each type word is offered in at
    // most one type question (asked again, the answer would be the same).
    let (user, out) = never_says_which();
    let mut offered: Vec<String> = Vec::new();
    for q in &user.heard {
        if let Question::Kind(choice) = q {
            for option in choice {
                assert!(
                    !offered.contains(&option.description),
                    "{} offered twice:\n{}",
                    option.description,
                    out.transcript.to_text()
                );
                offered.push(option.description.clone());
            }
        }
    }
    assert!(!offered.is_empty(), "{}", out.transcript.to_text());
}

#[test]
fn configuration_out_of_range_names_the_field() {
    let bad = DialogueConfig {
        max_options: 1,
        ..DialogueConfig::default()
    };
    assert!(bad.validate().unwrap_err().contains("dialogue.max_options"));
    let bad = DialogueConfig {
        name_mass: 0.0,
        ..DialogueConfig::default()
    };
    assert!(bad.validate().unwrap_err().contains("dialogue.name_mass"));
    assert!(DialogueConfig::default().validate().is_ok());
}

#[test]
fn the_same_options_are_never_read_twice() {
    // A person who answers "A" to everything: after an unsure pick the agent asks on, and the
    // options it would read again are taken as picked rather than read a second time.
    let rooms = house();
    let floor = floor_of(&rooms, 0.6);
    for config in [DialogueConfig::default()] {
        let mut user = Script {
            answers: (0..10)
                .map(|_| Answer::Pick {
                    letter: "A".into(),
                    text: "A.".into(),
                })
                .collect(),
            heard: Vec::new(),
        };
        let out = run(&mut user, &mut uniform(rooms.len()), &floor, &config);
        let chooses: Vec<&Question> = user
            .heard
            .iter()
            .filter(|q| matches!(q, Question::Choose(_)))
            .collect();
        for (i, q) in chooses.iter().enumerate() {
            assert!(
                chooses[i + 1..].iter().all(|p| p != q),
                "{}",
                out.transcript.to_text()
            );
        }
        assert!(out.chosen.is_some());
    }
}

#[test]
fn type_words_and_objects_take_their_article() {
    use crate::perceive::{article, type_with_article, with_article};
    assert_eq!(type_with_article("stairs"), "the stairs");
    assert_eq!(type_with_article("utility room"), "a utility room");
    assert_eq!(type_with_article("office"), "an office");
    assert_eq!(with_article("boxes"), "some boxes");
    assert_eq!(
        with_article("green hanging clothes"),
        "some green hanging clothes"
    );
    assert_eq!(
        with_article("brown chest of drawers"),
        "a brown chest of drawers"
    );
    assert_eq!(article("armchair"), "an");
}

#[test]
fn a_type_word_is_as_likely_true_as_the_confusion_says() {
    // A room read as a lounge is more often called a living room (measured on the calibration
    // floors), and the word the agent calls it by is the likelier one.
    // Read as a lounge at 0.9, as a living room at 0.05, the rest shared.
    let rest = 0.05 / (ROOM_TYPES.len() - 2) as f64;
    let mut types: Vec<Seen> = ROOM_TYPES
        .iter()
        .map(|&w| Seen {
            word: w,
            confidence: match w {
                "lounge" => 0.9,
                "living room" => 0.05,
                _ => rest,
            },
        })
        .collect();
    types.sort_by(|a, b| b.confidence.total_cmp(&a.confidence));
    let r = RoomPercept::new(
        types,
        Vec::new(),
        Vec::new(),
        0.05,
        SizeWord::Medium,
        Vec::new(),
    );
    assert!(r.word_probability("living room") > r.word_probability("lounge"));
    assert_eq!(r.type_word().map(|s| s.word), Some("living room"));
    let b = percept_of(&truth("bedroom", &[], SizeWord::Medium, &[]), 0.9);
    assert_eq!(b.type_word().map(|s| s.word), Some("bedroom"));
    assert!(b.word_probability("bedroom") > 0.8);
}

#[test]
fn a_set_too_large_for_one_question_first_asks_the_person_to_say_more() {
    let rooms = house();
    let floor = floor_of(&rooms, 0.8);
    let mut user = Truthful::new(rooms.clone(), 4);
    let out = run(
        &mut user,
        &mut uniform(rooms.len()),
        &floor,
        &DialogueConfig::default(),
    );
    assert_eq!(user.heard.first(), Some(&Question::Open));
    assert_eq!(out.chosen, Some(4), "{}", out.transcript.to_text());
    let off = DialogueConfig {
        describe_first: false,
        ..DialogueConfig::default()
    };
    let mut user = Truthful::new(rooms.clone(), 4);
    run(&mut user, &mut uniform(rooms.len()), &floor, &off);
    assert!(user.heard.iter().all(|q| *q != Question::Open));
    // A set one question can name is named at once.
    let mut small = uniform(rooms.len());
    small.probs = vec![0.0; rooms.len()];
    small.probs[4] = 0.5;
    small.probs[9] = 0.5;
    small.qhat = 0.6;
    let mut user = Truthful::new(rooms.clone(), 4);
    run(&mut user, &mut small, &floor, &DialogueConfig::default());
    assert!(matches!(user.heard.first(), Some(Question::Choose(_))));
}

#[test]
fn what_the_person_said_of_their_room_is_never_asked() {
    let rooms = house();
    let floor = floor_of(&rooms, 0.8);
    let mut user = Truthful::new(rooms.clone(), 0);
    user.instruction = "Take me to the bedroom with a desk, next to the hallway.".into();
    let out = run(
        &mut user,
        &mut uniform(rooms.len()),
        &floor,
        &DialogueConfig::default(),
    );
    assert_eq!(out.chosen, Some(0), "{}", out.transcript.to_text());
    for q in &user.heard {
        assert!(
            !matches!(q, Question::YesNo(Feature::Has(o)) if o == "a desk"),
            "{}",
            out.transcript.to_text()
        );
        assert!(
            !matches!(q, Question::YesNo(Feature::NextTo(k)) if k == "a hallway"),
            "{}",
            out.transcript.to_text()
        );
    }
    // What was said is evidence too: without the words, the same person is asked more.
    let mut user = Truthful::new(rooms.clone(), 0);
    let without = run(
        &mut user,
        &mut uniform(rooms.len()),
        &floor,
        &DialogueConfig::default(),
    );
    assert_eq!(without.chosen, Some(0), "{}", without.transcript.to_text());
    assert!(
        out.questions < without.questions,
        "{}\n\n{}",
        out.transcript.to_text(),
        without.transcript.to_text()
    );
}

#[test]
fn rooms_no_short_question_tells_apart_make_the_agent_ask_for_more_words() {
    // Two bedrooms the agent reads alike and a kitchen, a set of three: nothing the agent
    // perceived tells the bedrooms apart, so it asks the person to say more rather than name
    // one bedroom in words true of both.
    let rooms = vec![
        truth("bedroom", &["bed"], SizeWord::Medium, &[]),
        truth("bedroom", &["bed"], SizeWord::Medium, &[]),
        truth("kitchen", &["refrigerator"], SizeWord::Medium, &[]),
    ];
    let floor = floor_of(&rooms, 0.8);
    let mut model = Fixed {
        probs: vec![0.45, 0.45, 0.1],
        qhat: 0.95,
    };
    let mut user = Truthful::new(rooms.clone(), 1);
    let out = run(&mut user, &mut model, &floor, &DialogueConfig::default());
    assert_eq!(out.first_set().len(), 3);
    assert!(
        user.heard.contains(&Question::More),
        "{}",
        out.transcript.to_text()
    );
    assert!(out.questions <= DialogueConfig::default().max_questions);
}

/// Fixed probabilities; the first set at one q_hat, every later set at another.
struct LaterSets {
    first: Fixed,
    later_qhat: f64,
    calls: usize,
}

impl DialogueModel for LaterSets {
    fn score(&mut self, description: &str) -> Result<Vec<f64>, ScorerError> {
        self.first.score(description)
    }
    fn predict(
        &mut self,
        description: &str,
        probs: &[f64],
    ) -> Result<PredictionSet, ConformalError> {
        self.calls += 1;
        if self.calls > 1 {
            self.first.qhat = self.later_qhat;
        }
        self.first.predict(description, probs)
    }
}

#[test]
fn a_narrow_dialogue_with_a_room_in_its_first_set_is_not_steered_by_its_later_sets() {
    assert!(!steered_by_later_sets(Strategy::Narrow, &[0, 1]));
    assert!(steered_by_later_sets(Strategy::Narrow, &[]));
    assert!(steered_by_later_sets(Strategy::ReadAll, &[0, 1]));
    let rooms = house();
    let floor = floor_of(&rooms, 0.8);
    let mut rescored = 0;
    for intended in 0..rooms.len() {
        // Later sets of every room, and of none: the same dialogue.
        let outcomes: Vec<DialogueOutcome> = [0.99, 0.0]
            .into_iter()
            .map(|later_qhat| {
                let mut model = LaterSets {
                    first: uniform(rooms.len()),
                    later_qhat,
                    calls: 0,
                };
                let mut user = Truthful::new(rooms.clone(), intended);
                run_dialogue(
                    &mut user,
                    &RuleParser,
                    &mut model,
                    &floor,
                    &DialogueConfig::default(),
                )
                .expect("the dialogue runs")
            })
            .collect();
        let [all, none] = &outcomes[..] else {
            unreachable!("two outcomes")
        };
        assert_eq!(all.first_set(), none.first_set());
        assert_eq!(
            (all.chosen, all.questions, all.end, &all.transcript),
            (none.chosen, none.questions, none.end, &none.transcript)
        );
        assert_eq!(all.rounds.len(), none.rounds.len());
        if all.rounds.len() > 1 {
            assert_ne!(all.rounds[1].set, none.rounds[1].set);
            rescored += 1;
        }
    }
    assert!(rescored > 0, "no dialogue scored a later round");
}
