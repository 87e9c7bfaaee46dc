//! The agent's dialogue with the simulated person: a word-overlap model over the rooms' facts
//! stands in for the scorer, enough to run the dialogue's branches end to end.

use crate::describe::fixtures::room;
use crate::describe::{RoomFacts, Setting};
use crate::person::{SimulatedUser, UserConfig};
use agent::conformal::Method;
use agent::conformal::{ConformalError, PredictionSet};
use agent::dialogue::{DialogueConfig, DialogueEnd, DialogueModel, DialogueOutcome, run_dialogue};
use agent::instruct::RuleParser;
use agent::perceive::{
    COLOURS, FloorPercept, OBJECTS, ROOM_TYPES, RoomPercept, Seen, SeenObject, SizeWord,
};
use agent::scorer::ScorerError;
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

    fn predict(
        &mut self,
        _description: &str,
        probs: &[f64],
    ) -> Result<PredictionSet, ConformalError> {
        let q = agent::conformal::Quantile {
            alpha: 0.1,
            n: 10,
            k: 9,
            qhat: self.qhat,
        };
        let p = agent::conformal::Predictor::new(Method::Lac, q)?;
        p.predict(probs, &mut rand::rng())
    }
}

/// A reading of the floor as good as perception gets: every room's type read with confidence
/// 0.9 and its first two objects named (with their colour where the agent has the word).
fn percept(facts: &[RoomFacts]) -> FloorPercept {
    let rooms = facts
        .iter()
        .map(|f| {
            let kind = crate::describe::room_nouns(f.label)
                .into_iter()
                .find_map(|n| ROOM_TYPES.iter().copied().find(|t| *t == n))
                .unwrap_or("extra room");
            let rest = 0.1 / (ROOM_TYPES.len() - 1) as f64;
            let mut types: Vec<Seen> = ROOM_TYPES
                .iter()
                .map(|&word| Seen {
                    word,
                    confidence: if word == kind { 0.9 } else { rest },
                })
                .collect();
            types.sort_by(|a, b| b.confidence.total_cmp(&a.confidence));
            let objects = f
                .objects
                .iter()
                .take(2)
                .filter_map(|o| {
                    let word = OBJECTS.iter().copied().find(|w| *w == o.name)?;
                    let colour = o
                        .attributes
                        .colour
                        .as_deref()
                        .and_then(|c| COLOURS.iter().copied().find(|w| *w == c))
                        .unwrap_or("white");
                    Some(SeenObject {
                        object: Seen {
                            word,
                            confidence: 0.8,
                        },
                        colour: Seen {
                            word: colour,
                            confidence: 0.7,
                        },
                        material: Seen {
                            word: "wood",
                            confidence: 0.2,
                        },
                    })
                })
                .collect();
            RoomPercept::new(
                types,
                objects,
                Vec::new(),
                0.03,
                SizeWord::of_area(f.area_m2),
                Vec::new(),
            )
        })
        .collect();
    FloorPercept { rooms }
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
        &percept(&f),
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
