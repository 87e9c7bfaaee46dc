//! What the agent hears in a description: the words of its own vocabulary that the person
//! said of their room ([`Heard`]), so that it takes them as answers and never asks what it
//! was told ("Does it have a toilet?" after "the bathroom with a toilet").
//!
//! The agent understands only its own words ([`crate::perceive::vocabulary`]): the room types
//! by their usual noun, the objects, and the everyday words for a room's size. A room noun
//! after one of [`NEIGHBOUR_CUES`] ("off", "by", "next to", "across from"...) names a neighbour; the first
//! other room noun names the room's type; an object noun after it (the longest that matches:
//! "office chair", not "chair") names what the room has. A word the agent does not know
//! ("washroom", "guest room") is heard as nothing, as a deployed agent would miss it.

use std::collections::HashMap;
use std::sync::OnceLock;

use crate::perceive::{OBJECTS, ROOM_TYPES, SizeWord};

/// Words that say a room is small, and large: everyday English, not any benchmark's list.
const SMALL_WORDS: &[&str] = &["small", "little", "tiny", "compact", "cramped", "narrow"];
const LARGE_WORDS: &[&str] = &["large", "big", "spacious", "huge", "roomy", "wide", "vast"];

/// The words before a room noun that make it a neighbour.
const NEIGHBOUR_CUES: &[&[&str]] = &[
    &["off"],
    &["by"],
    &["beside"],
    &["besides"],
    &["near"],
    &["opposite"],
    &["next", "to"],
    &["close", "to"],
    &["across", "from"],
    &["adjacent", "to"],
];

/// What the person said of their room, in the agent's words.
#[derive(Debug, Clone, Default, PartialEq)]
pub(super) struct Heard {
    /// The room's type, when a room noun of the vocabulary named it.
    pub kind: Option<&'static str>,
    /// Its size, when a size word was said.
    pub size: Option<SizeWord>,
    /// The objects it has, in the order said, each once.
    pub objects: Vec<&'static str>,
    /// The types of rooms it is next to, each once.
    pub neighbours: Vec<&'static str>,
}

/// The lowercased words of `text`: runs of letters, digits, apostrophes and hyphens.
fn words(text: &str) -> Vec<String> {
    text.split(|c: char| !(c.is_alphanumeric() || c == '\'' || c == '-'))
        .filter(|w| !w.is_empty())
        .map(str::to_lowercase)
        .collect()
}

/// A list of phrases indexed by their first word, each with its words: built once.
struct Phrases(HashMap<&'static str, Vec<(&'static str, Vec<&'static str>)>>);

impl Phrases {
    fn of(list: &[&'static str]) -> Phrases {
        let mut by_first: HashMap<&'static str, Vec<(&'static str, Vec<&'static str>)>> =
            HashMap::new();
        for &p in list {
            let ws: Vec<&'static str> = p.split(' ').collect();
            by_first.entry(ws[0]).or_default().push((p, ws));
        }
        Phrases(by_first)
    }

    /// The longest phrase that starts at word `i`, with its length in words.
    fn longest(&self, ws: &[String], i: usize) -> Option<(&'static str, usize)> {
        self.0
            .get(ws[i].as_str())?
            .iter()
            .filter(|(_, p)| {
                ws.len() >= i + p.len() && p.iter().zip(&ws[i..]).all(|(a, b)| *a == b)
            })
            .map(|(p, w)| (*p, w.len()))
            .max_by_key(|&(p, n)| (n, std::cmp::Reverse(p)))
    }
}

fn rooms() -> &'static Phrases {
    static ROOMS: OnceLock<Phrases> = OnceLock::new();
    ROOMS.get_or_init(|| Phrases::of(ROOM_TYPES))
}

fn objects() -> &'static Phrases {
    static OBJECTS_BY_FIRST: OnceLock<Phrases> = OnceLock::new();
    OBJECTS_BY_FIRST.get_or_init(|| Phrases::of(OBJECTS))
}

/// Whether the words just before `i` say that a room noun at `i` is a neighbour (with "the",
/// "a" or "an" between).
fn after_cue(ws: &[String], i: usize) -> bool {
    let mut end = i;
    if end > 0 && matches!(ws[end - 1].as_str(), "the" | "a" | "an") {
        end -= 1;
    }
    NEIGHBOUR_CUES.iter().any(|cue| {
        end >= cue.len()
            && cue
                .iter()
                .zip(&ws[end - cue.len()..end])
                .all(|(a, b)| a == b)
    })
}

/// What the agent hears in `text`.
pub(super) fn hear(text: &str) -> Heard {
    let ws = words(text);
    let mut heard = Heard::default();
    let mut i = 0;
    while i < ws.len() {
        let w = ws[i].as_str();
        if heard.size.is_none() {
            if SMALL_WORDS.contains(&w) {
                heard.size = Some(SizeWord::Small);
            } else if LARGE_WORDS.contains(&w) {
                heard.size = Some(SizeWord::Large);
            } else if w == "medium-sized" || w == "medium" {
                heard.size = Some(SizeWord::Medium);
            }
        }
        let room = rooms().longest(&ws, i);
        let object = objects().longest(&ws, i);
        // A word both a room and an object ("toilet") is the room until the room is named.
        let as_room = match (room, object) {
            (Some((_, rn)), Some((_, on))) => {
                rn >= on && (heard.kind.is_none() || after_cue(&ws, i))
            }
            (Some(_), None) => true,
            _ => false,
        };
        if as_room && let Some((r, n)) = room {
            if after_cue(&ws, i) {
                if !heard.neighbours.contains(&r) {
                    heard.neighbours.push(r);
                }
            } else if heard.kind.is_none() {
                heard.kind = Some(r);
            }
            i += n;
            continue;
        }
        if let Some((o, n)) = object {
            if !heard.objects.contains(&o) {
                heard.objects.push(o);
            }
            i += n;
            continue;
        }
        i += 1;
    }
    heard
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_room_its_size_objects_and_neighbours_are_heard_in_the_agents_words() {
        let h = hear(
            "Could you take me to the spacious bathroom where there is a white toilet, \
             a grey office chair and a sauna bench, off the hallway?",
        );
        assert_eq!(h.kind, Some("bathroom"));
        assert_eq!(h.size, Some(SizeWord::Large));
        assert_eq!(h.objects, vec!["toilet", "office chair", "bench"]);
        assert_eq!(h.neighbours, vec!["hallway"]);
    }

    #[test]
    fn a_word_the_agent_does_not_know_is_heard_as_nothing() {
        let h = hear("the washroom next to the guest room, by the dining room");
        assert_eq!(h.kind, None);
        assert_eq!(h.neighbours, vec!["dining room"]);
        assert!(h.objects.is_empty());
        assert_eq!(h.size, None);
    }

    #[test]
    fn a_room_named_as_a_neighbour_is_not_the_rooms_type() {
        let h = hear("a small room next to the kitchen with a desk");
        assert_eq!(h.kind, None);
        assert_eq!(h.neighbours, vec!["kitchen"]);
        assert_eq!(h.objects, vec!["desk"]);
        assert_eq!(h.size, Some(SizeWord::Small));
        assert_eq!(hear("the toilet").kind, Some("toilet"));
        assert_eq!(hear("the toilet").objects, Vec::<&str>::new());
    }
}
