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

/// A question of the agent.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Question {
    /// "Which of these rooms do you mean?", with the options as the agent words them.
    Choose(Vec<Choice>),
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
