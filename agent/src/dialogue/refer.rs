//! The agent's words for a room it offers: a referring expression in the sense of Dale and
//! Reiter's incremental algorithm ("Computational interpretations of the Gricean maxims in the
//! generation of referring expressions", 1995). The type comes first, in the usual noun, then
//! the fewest attributes that rule the other offered rooms out, in a fixed order of
//! preference: the room's size, an object it has (with its colour when the agent is sure of
//! it), then a room it shares a door with. Every word comes from the agent's own reading of
//! the room ([`crate::perceive`]) or its map (size, doors), each with the agent's confidence
//! that it is true, so the expression carries the probability that all its words are.

use crate::perceive::{FloorPercept, RoomPercept, SAY, SizeWord, with_article};

/// The most confidence at which the agent takes a word to rule a room out.
const RULES_OUT: f64 = 0.3;
/// How sure the agent is of a size word: areas are measured, so only a person's idea of the
/// edges of "small" and "large" can make one wrong.
pub(super) const SIZE_TRUST: f64 = 0.97;
/// How likely the type word must be true of a room the person may mean for the words to have
/// to rule it out, whatever the agent calls that room.
const BYSTANDER_TYPE: f64 = 0.1;
/// The least confidence at which the agent names an object's colour.
const SAY_COLOUR: f64 = 0.6;

/// One attribute of an expression, with the agent's confidence that it is true of its room.
#[derive(Debug, Clone, PartialEq)]
enum Attribute {
    Size(SizeWord),
    Object {
        name: &'static str,
        colour: Option<&'static str>,
        confidence: f64,
    },
    NextTo {
        room: &'static str,
        confidence: f64,
    },
}

impl Attribute {
    fn confidence(&self) -> f64 {
        match self {
            Attribute::Size(_) => SIZE_TRUST,
            Attribute::Object { confidence, .. } | Attribute::NextTo { confidence, .. } => {
                *confidence
            }
        }
    }

    /// The agent's confidence that this attribute is true of `other`.
    fn of(&self, other: &RoomPercept, floor: &FloorPercept) -> f64 {
        match self {
            Attribute::Size(s) => {
                if other.size == *s {
                    SIZE_TRUST
                } else {
                    1.0 - SIZE_TRUST
                }
            }
            Attribute::Object { name, colour, .. } => {
                let has = other.object_confidence(name);
                match colour {
                    Some(c) => {
                        let same = other
                            .objects
                            .iter()
                            .find(|o| o.object.word == *name)
                            .is_some_and(|o| o.colour.word == *c);
                        if same { has } else { has * 0.3 }
                    }
                    None => has,
                }
            }
            Attribute::NextTo { room, .. } => next_to(other, room, floor),
        }
    }
}

/// The agent's confidence that `room` shares a door with a room of type `kind`: that at least
/// one neighbour is of it.
pub(super) fn next_to(room: &RoomPercept, kind: &str, floor: &FloorPercept) -> f64 {
    1.0 - room
        .neighbours
        .iter()
        .filter_map(|&n| floor.rooms.get(n))
        .map(|n| 1.0 - n.word_probability(kind))
        .product::<f64>()
}

/// An expression for one offered room.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Expression {
    /// The words ("the small bedroom with a desk").
    pub text: String,
    /// The agent's probability that every word is true of the room.
    pub fit: f64,
    /// Whether the words rule out every other offered room, as far as the agent knows.
    pub distinct: bool,
    /// The type word said.
    word: &'static str,
    /// The attributes said after it.
    said: Vec<Attribute>,
}

impl Expression {
    /// The agent's probability that every word of the expression is true of `other` (a room
    /// the person may mean instead): the chance that a person who means it takes this option
    /// for theirs.
    pub fn fit_of(
        &self,
        other: &RoomPercept,
        floor: &FloorPercept,
        stated: Option<&'static str>,
    ) -> f64 {
        // The person's own word is true of their room (they said so); another type word is as
        // likely as the agent reads `other` to be of it.
        let type_fit = if stated == Some(self.word) {
            1.0
        } else {
            other.word_probability(self.word)
        };
        self.said
            .iter()
            .fold(type_fit, |p, a| p * a.of(other, floor))
    }
}

/// The least probability of the person's own type word for a room that the agent calls by it.
const STATED_FLOOR: f64 = 0.05;

/// The type word of `room` when offered: the person's own word when they said one and the
/// agent reads the room as possibly of it, else the agent's likeliest type, with the agent's
/// confidence in it (1 for the person's word: if this is their room, they said so).
pub(super) fn type_word(room: &RoomPercept, stated: Option<&'static str>) -> (&'static str, f64) {
    match stated {
        Some(w) if room.word_probability(w) >= STATED_FLOOR => (w, 1.0),
        _ => room
            .type_word()
            .map_or(("room", 1.0), |t| (t.word, t.confidence)),
    }
}

/// The attributes the agent could say of `room`, in order of preference.
fn attributes(room: &RoomPercept, floor: &FloorPercept) -> Vec<Attribute> {
    let mut out = Vec::new();
    if room.size != SizeWord::Medium {
        out.push(Attribute::Size(room.size));
    }
    for o in &room.objects {
        if o.object.confidence >= SAY {
            let colour = (o.colour.confidence >= SAY_COLOUR).then_some(o.colour.word);
            if colour.is_some() {
                out.push(Attribute::Object {
                    name: o.object.word,
                    colour,
                    confidence: o.object.confidence * o.colour.confidence,
                });
            }
            out.push(Attribute::Object {
                name: o.object.word,
                colour: None,
                confidence: o.object.confidence,
            });
        }
    }
    for &n in &room.neighbours {
        if let Some(t) = floor.rooms.get(n).and_then(RoomPercept::type_word)
            && t.confidence >= SAY
        {
            out.push(Attribute::NextTo {
                room: t.word,
                confidence: next_to(room, t.word, floor),
            });
        }
    }
    out
}

fn text_of(type_word: &str, said: &[Attribute]) -> String {
    let mut size = "";
    let mut object = None;
    let mut next = None;
    for a in said {
        match a {
            Attribute::Size(s) => size = s.word().unwrap_or(""),
            Attribute::Object { name, colour, .. } => object = Some((*name, *colour)),
            Attribute::NextTo { room, .. } => next = Some(*room),
        }
    }
    let mut t = String::from("the ");
    if !size.is_empty() {
        t.push_str(size);
        t.push(' ');
    }
    t.push_str(type_word);
    if let Some((name, colour)) = object {
        match colour {
            Some(c) => t.push_str(&format!(" with the {c} {name}")),
            None => t.push_str(&format!(" with {}", with_article(name))),
        }
    }
    if let Some(room) = next {
        t.push_str(&format!(" next to the {room}"));
    }
    t
}

/// The expression for `offered[which]` among the rooms `offered` (positions on the floor),
/// each called by `type_word` (the person's word when they said one). The words must rule out
/// the other offered rooms (else the expression is not `distinct`) and, where an attribute
/// can, the rooms of `context` too: rooms the person may mean that are not offered, whom words
/// true of them would mislead into picking this option.
pub(super) fn refer(
    floor: &FloorPercept,
    offered: &[usize],
    which: usize,
    stated: Option<&'static str>,
    context: &[usize],
) -> Expression {
    let Some(&this) = offered.get(which) else {
        return unknown();
    };
    let Some(room) = floor.rooms.get(this) else {
        return unknown();
    };
    let (word, type_fit) = type_word(room, stated);
    // The other rooms the type word does not already rule out: offered ones first.
    let same_type = |r: &usize| {
        floor
            .rooms
            .get(*r)
            .filter(|other| type_word(other, stated).0 == word)
    };
    let mut distractors: Vec<&RoomPercept> = offered
        .iter()
        .filter(|&&r| r != this)
        .filter_map(same_type)
        .collect();
    let mut bystanders: Vec<&RoomPercept> = context
        .iter()
        .filter(|&&r| r != this && !offered.contains(&r))
        .filter_map(|r| floor.rooms.get(*r))
        .filter(|other| {
            type_word(other, stated).0 == word || other.word_probability(word) >= BYSTANDER_TYPE
        })
        .collect();
    let mut said: Vec<Attribute> = Vec::new();
    let mut fit = type_fit;
    for a in attributes(room, floor) {
        if distractors.is_empty() && bystanders.is_empty() {
            break;
        }
        // One attribute of each kind: a second size or object would read oddly.
        let same_kind = said
            .iter()
            .any(|s| std::mem::discriminant(s) == std::mem::discriminant(&a));
        if same_kind {
            continue;
        }
        let before = (distractors.len(), bystanders.len());
        distractors.retain(|d| a.of(d, floor) > RULES_OUT);
        // A bystander is worth a word only when the word costs little doubt.
        if a.confidence() >= SAY {
            bystanders.retain(|d| a.of(d, floor) > RULES_OUT);
        }
        if (distractors.len(), bystanders.len()) != before {
            fit *= a.confidence();
            said.push(a);
        }
    }
    Expression {
        text: text_of(word, &said),
        fit,
        distinct: distractors.is_empty(),
        word,
        said,
    }
}

fn unknown() -> Expression {
    Expression {
        text: "a room".into(),
        fit: 0.0,
        distinct: false,
        word: "room",
        said: Vec::new(),
    }
}

/// The agent's short caption of a room when it reads out every room of a set at once: its
/// likeliest type and, when it sees one, its most salient object.
pub(super) fn caption(floor: &FloorPercept, room: usize) -> String {
    let Some(r) = floor.rooms.get(room) else {
        return "a room".into();
    };
    let (word, _) = type_word(r, None);
    match r.objects.first().filter(|o| o.object.confidence >= SAY) {
        Some(o) => format!("the {word} with {}", with_article(o.object.word)),
        None => format!("the {word}"),
    }
}
