//! The LLM inference module of the paper: from a person's instruction ("Could you take me to the
//! bedroom with the green armchair?") to the room description the scorer takes ("the bedroom
//! with the green armchair").
//!
//! Two [`InstructionParser`]s: [`RuleParser`], deterministic and the default, strips greetings,
//! politeness and the request framing and keeps the room phrase; [`ChatParser`] asks a local
//! OpenAI-compatible chat server (`POST {base_url}/chat/completions`) to do the same, for use
//! with a local LLM.
//!
//! What the agent observes of a description beyond its words, how much detail it holds, is
//! counted in [`detail`]: [`DescriptionDetail`], and the [`DetailGrouping`] of descriptions by
//! detail that the agent's set rule can be calibrated on ([`DetailRule`]).

mod chat;
pub mod detail;

pub use chat::{ChatConfig, ChatParser};
pub use detail::{DescriptionDetail, DetailChoice, DetailGrouping, DetailMeasure, DetailRule};

/// An error turning an instruction into a description.
#[derive(Debug, thiserror::Error)]
pub enum InstructError {
    /// The instruction holds no room phrase once the request framing is removed.
    #[error("no room description in the instruction {instruction:?}")]
    Empty {
        /// The instruction as given.
        instruction: String,
    },
    /// The chat server could not be reached, answered with an error, or answered something
    /// that is not a chat completion.
    #[error("asking the chat server for the room description")]
    Chat(#[from] crate::chat::ChatError),
}

/// Turns an instruction into the room description the scorer takes.
pub trait InstructionParser {
    /// The room description in `instruction`.
    fn room_description(&self, instruction: &str) -> Result<String, InstructError>;
}

/// The deterministic parser: lowercases, strips greetings and politeness, the request verb
/// phrase ("could you take me to", "I'd like to go to") and trailing thanks and punctuation,
/// and returns the rest, the room phrase.
#[derive(Debug, Clone, Copy, Default)]
pub struct RuleParser;

/// Words that open an instruction without being part of the request ("hi", "please").
const OPENERS: &[&str] = &[
    "hi",
    "hello",
    "hey",
    "ok",
    "okay",
    "so",
    "please",
    "excuse",
    "me",
    "robot",
    "wheelchair",
    "um",
    "uh",
    "well",
];

/// Request verb phrases, as word sequences, longest first within each family. Matching is on
/// whole words after the openers are gone.
const REQUESTS: &[&[&str]] = &[
    &["can", "you", "help", "me", "get", "to"],
    &["could", "you", "help", "me", "get", "to"],
    &["i", "would", "like", "to", "go", "to"],
    &["i'd", "like", "to", "go", "to"],
    &["i", "would", "like", "to", "be", "in"],
    &["i'd", "like", "to", "be", "in"],
    &["i", "want", "to", "go", "to"],
    &["i", "wanna", "go", "to"],
    &["i", "need", "to", "go", "to"],
    &["i", "need", "to", "get", "to"],
    &["let's", "go", "to"],
    &["let", "us", "go", "to"],
    &["let's", "head", "to"],
    &["can", "we", "go", "to"],
    &["can", "we", "head", "to"],
    &["could", "we", "go", "to"],
    &["go", "to"],
    &["head", "to"],
    &["navigate", "to"],
];

/// Verbs of "take me to"-style requests, with the words that may sit around them.
const MODALS: &[&str] = &["could", "can", "would", "will", "you", "please", "kindly"];
const VERBS: &[&str] = &[
    "take", "bring", "drive", "get", "move", "wheel", "guide", "lead", "push",
];
const OBJECTS: &[&str] = &["me", "us"];
const PREPOSITIONS: &[&str] = &["to", "into", "towards", "toward"];
const OVER: &[&str] = &["over", "back", "down"];

/// Words that close an instruction without being part of the room phrase.
const CLOSERS: &[&str] = &["please", "thanks", "thank", "you", "now", "pls"];

fn strip_prefix_words<'a>(words: &'a [String], prefix: &[&str]) -> Option<&'a [String]> {
    if words.len() >= prefix.len() && words.iter().zip(prefix).all(|(w, p)| w == p) {
        Some(&words[prefix.len()..])
    } else {
        None
    }
}

/// Strips "could you please take me over to" and the like.
fn strip_verb_request(words: &[String]) -> Option<&[String]> {
    let mut i = 0;
    while i < words.len() && MODALS.contains(&words[i].as_str()) {
        i += 1;
    }
    if i < words.len() && VERBS.contains(&words[i].as_str()) {
        i += 1;
    } else {
        return None;
    }
    while i < words.len() && OBJECTS.contains(&words[i].as_str()) {
        i += 1;
    }
    while i < words.len() && OVER.contains(&words[i].as_str()) {
        i += 1;
    }
    if i < words.len() && PREPOSITIONS.contains(&words[i].as_str()) {
        i += 1;
    }
    Some(&words[i..])
}

impl RuleParser {
    /// The room phrase of an instruction, or an empty string when there is none.
    pub fn extract(instruction: &str) -> String {
        // Sentence punctuation is dropped; apostrophes and hyphens stay inside words.
        let cleaned: String = instruction
            .chars()
            .map(|c| {
                if c.is_alphanumeric() || c == '\'' || c == '-' {
                    c.to_ascii_lowercase()
                } else {
                    ' '
                }
            })
            .collect();
        let words: Vec<String> = cleaned
            .split_whitespace()
            .map(|w| w.replace('\u{2019}', "'"))
            .collect();
        let mut rest: &[String] = &words;
        while let Some(first) = rest.first() {
            if OPENERS.contains(&first.as_str()) {
                rest = &rest[1..];
            } else {
                break;
            }
        }
        if let Some(r) = REQUESTS.iter().find_map(|p| strip_prefix_words(rest, p)) {
            rest = r;
        } else if let Some(r) = strip_verb_request(rest) {
            rest = r;
        }
        while let Some(last) = rest.last() {
            if CLOSERS.contains(&last.as_str()) {
                rest = &rest[..rest.len() - 1];
            } else {
                break;
            }
        }
        rest.join(" ")
    }
}

impl InstructionParser for RuleParser {
    fn room_description(&self, instruction: &str) -> Result<String, InstructError> {
        let d = RuleParser::extract(instruction);
        if d.is_empty() {
            Err(InstructError::Empty {
                instruction: instruction.to_string(),
            })
        } else {
            Ok(d)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strips_request_framing() {
        let p = RuleParser;
        let cases = [
            (
                "Could you take me to the bedroom with the green armchair?",
                "the bedroom with the green armchair",
            ),
            ("Hi, can we head to the kitchen?", "the kitchen"),
            (
                "I'd like to go to somewhere to sleep.",
                "somewhere to sleep",
            ),
            (
                "Please take me over to a small bathroom, thank you!",
                "a small bathroom",
            ),
            ("the office", "the office"),
            (
                "Would you drive me to the living room, please?",
                "the living room",
            ),
        ];
        for (inst, want) in cases {
            assert_eq!(p.room_description(inst).expect("a phrase"), want, "{inst}");
        }
        assert!(matches!(
            p.room_description("Please, thank you."),
            Err(InstructError::Empty { .. })
        ));
    }
}
