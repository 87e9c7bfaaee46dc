//! The seam between the agent and the person it talks to: the [`User`] trait, the agent's
//! [`Question`]s with their lettered [`Choice`]s, and the person's [`Answer`]s.
//!
//! A person hears only what the agent says: an option is a letter and the agent's words for a
//! room, never which room of the floor it is, so whoever answers (the benchmark's simulated
//! person, or a person at the keyboard) learns nothing the agent did not say.

use serde::{Deserialize, Serialize};

/// The letter of room `index`: A..Z, then AA, AB, ... (bijective base 26).
pub fn room_letter(index: usize) -> String {
    let mut n = index + 1;
    let mut out = Vec::new();
    while n > 0 {
        let d = (n - 1) % 26;
        out.push(b'A' + d as u8);
        n = (n - 1) / 26;
    }
    out.reverse();
    String::from_utf8(out).unwrap_or_default()
}

/// The room index of a letter label (uppercase A-Z only), the inverse of [`room_letter`].
pub fn parse_room_letter(label: &str) -> Option<usize> {
    if label.is_empty() || label.len() > 4 || !label.bytes().all(|b| b.is_ascii_uppercase()) {
        return None;
    }
    let n = label
        .bytes()
        .fold(0usize, |acc, b| acc * 26 + usize::from(b - b'A') + 1);
    Some(n - 1)
}

/// One option the agent reads out when it asks: a letter and the agent's words for the room.
/// The person hears nothing else (not which room of the floor it is).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Choice {
    /// The letter it is read out with ("A", "B", ...).
    pub letter: String,
    /// The agent's short description of the room.
    pub description: String,
}

impl Choice {
    /// Options for `descriptions`, lettered in order.
    pub fn lettered(descriptions: impl IntoIterator<Item = String>) -> Vec<Choice> {
        descriptions
            .into_iter()
            .enumerate()
            .map(|(i, description)| Choice {
                letter: room_letter(i),
                description,
            })
            .collect()
    }
}

/// A question of the agent. Every question carries only words: the letters and the agent's
/// words for each option, never which room of the floor an option is.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Question {
    /// "Which of these rooms do you mean, or is it something else?", with the rooms as the agent
    /// words them.
    Choose(Vec<Choice>),
    /// "What kind of room is it: a bedroom, a bathroom, or something else?", each option a room
    /// type.
    Kind(Vec<Choice>),
    /// "Is it a small, a medium-sized or a large room?", each option a size.
    Size(Vec<Choice>),
    /// A question answered yes or no ("Does it have a desk?", "Is it next to a kitchen?").
    YesNo(Feature),
    /// "Which room do you mean? Tell me more." (the set was empty, or too large to name).
    Open,
    /// "What else can you tell me about it?": more of the room, once the agent has heard a
    /// description and still cannot tell the likely rooms apart.
    More,
}

/// What a yes-or-no question asks about the room, in the agent's words.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Feature {
    /// Whether the room has an object ("a desk", "a green armchair").
    Has(String),
    /// Whether the room shares a door with a room of a type ("a kitchen").
    NextTo(String),
}

impl Feature {
    /// The question as the agent says it.
    pub fn question(&self) -> String {
        match self {
            Feature::Has(object) => format!("Does it have {object}?"),
            Feature::NextTo(room) => format!("Is it next to {room}?"),
        }
    }
}

impl Question {
    /// The options the agent reads out, "something else" counted where the question offers it
    /// (a yes-or-no or an open question reads none).
    pub fn options_read(&self) -> usize {
        match self {
            Question::Choose(c) | Question::Kind(c) => c.len() + 1,
            Question::Size(c) => c.len(),
            Question::YesNo(_) | Question::Open | Question::More => 0,
        }
    }
}

/// What the user means by an answer, with the words said.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Answer {
    /// The user names an option by its letter (or by its words, which the letter stands for).
    Pick {
        /// The letter of the option named.
        letter: String,
        /// The words said ("B, please.", "A bedroom.").
        text: String,
    },
    /// Yes, to a yes-or-no question.
    Yes {
        /// The words said.
        text: String,
    },
    /// No, to a yes-or-no question.
    No {
        /// The words said.
        text: String,
    },
    /// The user says it is something else (none of the options), or answers an open question,
    /// and says a new, more detailed request.
    MoreDetail {
        /// The new request, a full instruction the agent parses as it parsed the first one.
        request: String,
        /// The words said ("None of those. Take me to ...").
        text: String,
    },
    /// The person asks to see the options on the floor map before answering (a person at the
    /// keyboard; the simulated person never asks).
    ShowMap {
        /// The words said ("map").
        text: String,
    },
}

impl Answer {
    /// The words said.
    pub fn text(&self) -> &str {
        match self {
            Answer::Pick { text, .. }
            | Answer::Yes { text }
            | Answer::No { text }
            | Answer::MoreDetail { text, .. }
            | Answer::ShowMap { text } => text,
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
    /// Hears what the agent says that is not a question ("Okay, going to the bedroom."). A
    /// person at a keyboard reads it; the simulated person needs nothing from it.
    fn hear(&mut self, _text: &str) {}
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn letters_round_trip() {
        assert_eq!(room_letter(0), "A");
        assert_eq!(room_letter(25), "Z");
        assert_eq!(room_letter(26), "AA");
        assert_eq!(room_letter(27), "AB");
        assert_eq!(room_letter(701), "ZZ");
        assert_eq!(room_letter(702), "AAA");
        for i in 0..2000 {
            assert_eq!(parse_room_letter(&room_letter(i)), Some(i));
        }
        assert_eq!(parse_room_letter("b"), None);
        assert_eq!(parse_room_letter(""), None);
        assert_eq!(parse_room_letter("A1"), None);
    }
}
