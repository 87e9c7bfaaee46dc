//! Room descriptions from annotations: the stand-in for the paper's multimodal LLM that describes
//! each room (it used LLaVA on the top-down views).
//!
//! A description is made from what the floor's annotations say about a room: its type, its
//! objects (with colour, material and size where a sidecar `synth_annotations.json` gives them;
//! real Matterport3D has only categories), its size, and its neighbours through doors. Three
//! levels of detail match the user settings of the experiment:
//!
//! - [`Setting::Detailed`]: the type, two to four distinctive objects with attributes, and a
//!   neighbour ("a large bedroom with a green fabric armchair and a wooden bed, next to the
//!   bathroom");
//! - [`Setting::Brief`]: the type and one object ("the kitchen with the fridge");
//! - [`Setting::Ambiguous`]: the type only, or a vague phrase ("somewhere to sleep").
//!
//! Wording varies, chosen by the seeded RNG the caller passes, so the same room gets many
//! phrasings across a dataset and the same seed always gives the same text.

mod facts;
mod vocabulary;

pub use facts::{
    AnnotationError, Annotations, ObjectAttributes, ObjectFacts, RoomFacts, floor_facts,
};
pub use vocabulary::{room_noun, room_nouns, vague_phrase};

use rand::seq::IndexedRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// The level of detail of a description or instruction (the paper's three settings).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Setting {
    /// Type, two to four distinctive objects with attributes, and a neighbour.
    Detailed,
    /// Type and one object.
    Brief,
    /// Type only, or a vague phrase.
    Ambiguous,
}

impl Setting {
    /// The three settings, from most to least detailed.
    pub const ALL: [Setting; 3] = [Setting::Detailed, Setting::Brief, Setting::Ambiguous];

    /// The lowercase name used on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            Setting::Detailed => "detailed",
            Setting::Brief => "brief",
            Setting::Ambiguous => "ambiguous",
        }
    }

    /// Parses a name as written by [`Setting::name`].
    pub fn from_name(name: &str) -> Option<Setting> {
        Setting::ALL.into_iter().find(|s| s.name() == name)
    }
}

/// Writes a description of one room of a floor at a level of detail.
pub trait Describer {
    /// Describes `floor[room]` at `setting`, drawing wording choices from `rng`.
    fn describe(
        &self,
        floor: &[RoomFacts],
        room: usize,
        setting: Setting,
        rng: &mut ChaCha8Rng,
    ) -> String;
}

/// How template descriptions are written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TemplateConfig {
    /// Probability that an ambiguous description is a vague phrase instead of the bare room
    /// type. Default 0.3.
    pub vague_phrase_prob: f64,
    /// Probability that a detailed description mentions the room's size. Default 0.5.
    pub size_prob: f64,
    /// The most objects a detailed description names. Default 4 (at least 2 when the room has
    /// them).
    pub max_detailed_objects: usize,
    /// Probability that a detailed description mentions the floor's colour and material, when
    /// annotated. Default 0.4.
    pub floor_prob: f64,
}

impl Default for TemplateConfig {
    fn default() -> Self {
        TemplateConfig {
            vague_phrase_prob: 0.3,
            size_prob: 0.5,
            max_detailed_objects: 4,
            floor_prob: 0.4,
        }
    }
}

/// Descriptions from sentence templates over the room's facts.
#[derive(Debug, Clone, Default)]
pub struct TemplateDescriber {
    /// The configuration.
    pub config: TemplateConfig,
}

impl TemplateDescriber {
    /// A describer with this configuration.
    pub fn new(config: TemplateConfig) -> TemplateDescriber {
        TemplateDescriber { config }
    }
}

impl Describer for TemplateDescriber {
    fn describe(
        &self,
        floor: &[RoomFacts],
        room: usize,
        setting: Setting,
        rng: &mut ChaCha8Rng,
    ) -> String {
        let Some(facts) = floor.get(room) else {
            return "a room".to_string();
        };
        match setting {
            Setting::Ambiguous => ambiguous(facts, &self.config, rng),
            Setting::Brief => brief(floor, room, rng),
            Setting::Detailed => detailed(floor, room, &self.config, rng),
        }
    }
}

/// The RNG that words the descriptions of one room at one setting: seeded from a stable hash
/// (FNV-1a) of the seed, the floor, the region and the setting, so a room's texts do not depend
/// on which other floors or rooms were described, or in what order.
pub fn room_rng(
    seed: u64,
    scan_id: &str,
    level: usize,
    region: usize,
    setting: Setting,
) -> ChaCha8Rng {
    let key = format!("{seed}/{scan_id}/{level}/{region}/{}", setting.name());
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in key.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    ChaCha8Rng::seed_from_u64(h)
}

fn article(rng: &mut ChaCha8Rng) -> &'static str {
    if rng.random_bool(0.5) { "the" } else { "a" }
}

/// "a"/"an" for the word that follows.
fn indefinite(word: &str) -> &'static str {
    match word.chars().next() {
        Some('a' | 'e' | 'i' | 'o' | 'u') => "an",
        _ => "a",
    }
}

fn ambiguous(facts: &RoomFacts, config: &TemplateConfig, rng: &mut ChaCha8Rng) -> String {
    if rng.random_bool(config.vague_phrase_prob)
        && let Some(phrase) = vague_phrase(facts.label, rng)
    {
        return phrase.to_string();
    }
    let noun = room_noun(facts.label, rng);
    let art = article(rng);
    let art = if art == "a" { indefinite(noun) } else { art };
    format!("{art} {noun}")
}

/// Objects of a room ordered from most to least distinctive on its floor: an object whose
/// (name, colour) pair no other room has comes first, then one whose name no other room has,
/// then the rest; ties keep the room's order.
fn distinctive_objects(floor: &[RoomFacts], room: usize) -> Vec<&ObjectFacts> {
    let facts = &floor[room];
    let mut scored: Vec<(usize, usize, &ObjectFacts)> = facts
        .objects
        .iter()
        .enumerate()
        .map(|(i, o)| {
            let others = floor.iter().enumerate().filter(|(j, _)| *j != room);
            let mut same_name = 0;
            let mut same_colour = 0;
            for (_, r) in others {
                if r.objects.iter().any(|p| p.name == o.name) {
                    same_name += 1;
                }
                if r.objects
                    .iter()
                    .any(|p| p.name == o.name && p.attributes.colour == o.attributes.colour)
                {
                    same_colour += 1;
                }
            }
            let rank = if same_colour == 0 && o.attributes.colour.is_some() {
                0
            } else if same_name == 0 {
                1
            } else {
                2 + same_colour
            };
            (rank, i, o)
        })
        .collect();
    scored.sort_by_key(|&(rank, i, _)| (rank, i));
    // One mention per object name keeps descriptions readable ("a bed and a bed" is not).
    let mut seen: Vec<&str> = Vec::new();
    let mut out = Vec::new();
    for (_, _, o) in scored {
        if !seen.contains(&o.name.as_str()) {
            seen.push(&o.name);
            out.push(o);
        }
    }
    out
}

/// An object phrase with a random subset of its attributes, most telling first
/// ("green fabric armchair", "large wooden bed").
fn object_phrase(o: &ObjectFacts, max_attributes: usize, rng: &mut ChaCha8Rng) -> String {
    let a = &o.attributes;
    let mut words: Vec<&str> = Vec::new();
    let candidates = [
        a.size.as_deref(),
        a.colour.as_deref(),
        a.material.as_deref(),
    ];
    // The colour is kept more often than size or material: it is what a top-down view shows
    // best.
    let keep = [0.5, 0.9, 0.6];
    for (c, p) in candidates.iter().zip(keep) {
        if let Some(w) = c
            && words.len() < max_attributes
            && rng.random_bool(p)
        {
            words.push(w);
        }
    }
    words.push(&o.name);
    words.join(" ")
}

fn brief(floor: &[RoomFacts], room: usize, rng: &mut ChaCha8Rng) -> String {
    let facts = &floor[room];
    let noun = room_noun(facts.label, rng);
    let objects = distinctive_objects(floor, room);
    let Some(first) = objects.first() else {
        let art = article(rng);
        let art = if art == "a" { indefinite(noun) } else { art };
        return format!("{art} {noun}");
    };
    let obj = object_phrase(first, 1, rng);
    let templates: &[&str] = &[
        "the {room} with the {obj}",
        "the {room} that has the {obj}",
        "{a_room} with {a_obj}",
        "the {room} with {a_obj} in it",
    ];
    fill(templates, noun, &obj, rng)
}

fn fill(templates: &[&str], noun: &str, obj: &str, rng: &mut ChaCha8Rng) -> String {
    let t = templates
        .choose(rng)
        .copied()
        .unwrap_or("the {room} with the {obj}");
    t.replace("{a_room}", &format!("{} {noun}", indefinite(noun)))
        .replace("{room}", noun)
        .replace("{a_obj}", &format!("{} {obj}", indefinite(obj)))
        .replace("{obj}", obj)
}

fn list(items: &[String]) -> String {
    match items {
        [] => String::new(),
        [one] => one.clone(),
        [init @ .., last] => format!("{} and {last}", init.join(", ")),
    }
}

fn detailed(
    floor: &[RoomFacts],
    room: usize,
    config: &TemplateConfig,
    rng: &mut ChaCha8Rng,
) -> String {
    let facts = &floor[room];
    let noun = room_noun(facts.label, rng);
    let objects = distinctive_objects(floor, room);
    let max = config.max_detailed_objects.max(2);
    let n = if objects.len() <= 2 {
        objects.len()
    } else {
        rng.random_range(2..=max.min(objects.len()))
    };
    let phrases: Vec<String> = objects[..n]
        .iter()
        .map(|o| {
            let p = object_phrase(o, 2, rng);
            format!("{} {p}", indefinite(&p))
        })
        .collect();
    let mut phrases = phrases;
    if let Some(colour) = &facts.floor.colour
        && rng.random_bool(config.floor_prob)
    {
        let material = facts.floor.material.as_deref().unwrap_or("");
        let floor = format!("{colour} {material} floors").replace("  ", " ");
        phrases.push(floor);
    }
    let size = if rng.random_bool(config.size_prob) {
        facts.size_word()
    } else {
        None
    };
    let head = match size {
        Some(s) => format!("{} {s} {noun}", indefinite(s)),
        None => format!("{} {noun}", indefinite(noun)),
    };
    let head = if rng.random_bool(0.5) {
        head
    } else {
        // "the large bedroom": swap the leading article.
        let rest = head.split_once(' ').map(|(_, r)| r).unwrap_or(&head);
        format!("the {rest}")
    };
    let mut text = if phrases.is_empty() {
        head
    } else {
        let joiner = [" with ", " that has ", " containing "]
            .choose(rng)
            .copied()
            .unwrap_or(" with ");
        format!("{head}{joiner}{}", list(&phrases))
    };
    if let Some(&neighbour) = facts.neighbours.choose(rng) {
        let nn = room_noun(neighbour, rng);
        let link = [
            ", next to the {n}",
            ", beside the {n}",
            ", connected to the {n}",
            ", off the {n}",
            " near the {n}",
        ]
        .choose(rng)
        .copied()
        .unwrap_or(", next to the {n}");
        text.push_str(&link.replace("{n}", nn));
    }
    text
}

/// Hand-written room facts for the unit tests of the modules that take them.
#[cfg(test)]
pub(crate) mod fixtures {
    use super::{ObjectAttributes, ObjectFacts, RoomFacts};
    use scenes::RegionLabel;

    /// A room with coloured objects, `(name, colour)`, and no floor attributes.
    pub(crate) fn room(
        region: usize,
        label: RegionLabel,
        area_m2: f64,
        objects: &[(&str, &str)],
        neighbours: &[RegionLabel],
    ) -> RoomFacts {
        RoomFacts {
            region,
            label,
            area_m2,
            objects: objects
                .iter()
                .map(|(name, colour)| ObjectFacts {
                    name: (*name).into(),
                    attributes: ObjectAttributes {
                        colour: Some((*colour).into()),
                        material: None,
                        size: None,
                    },
                })
                .collect(),
            neighbours: neighbours.to_vec(),
            floor: ObjectAttributes::default(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use scenes::RegionLabel;

    fn obj(name: &str, colour: &str) -> ObjectFacts {
        ObjectFacts {
            name: name.to_string(),
            attributes: ObjectAttributes {
                colour: Some(colour.to_string()),
                material: Some("wooden".to_string()),
                size: Some("large".to_string()),
            },
        }
    }

    fn floor() -> Vec<RoomFacts> {
        vec![
            RoomFacts {
                region: 0,
                label: RegionLabel::Bedroom,
                area_m2: 14.0,
                objects: vec![
                    obj("bed", "white"),
                    obj("armchair", "green"),
                    obj("lamp", "black"),
                ],
                neighbours: vec![RegionLabel::Bathroom],
                floor: ObjectAttributes::default(),
            },
            RoomFacts {
                region: 1,
                label: RegionLabel::Bedroom,
                area_m2: 9.0,
                objects: vec![obj("bed", "white"), obj("desk", "brown")],
                neighbours: vec![RegionLabel::Hallway],
                floor: ObjectAttributes::default(),
            },
            RoomFacts {
                region: 2,
                label: RegionLabel::Bathroom,
                area_m2: 5.0,
                objects: vec![],
                neighbours: vec![RegionLabel::Bedroom],
                floor: ObjectAttributes::default(),
            },
        ]
    }

    #[test]
    fn settings_differ_in_detail() {
        let d = TemplateDescriber::default();
        let f = floor();
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for _ in 0..50 {
            let det = d.describe(&f, 0, Setting::Detailed, &mut rng);
            let bri = d.describe(&f, 0, Setting::Brief, &mut rng);
            let amb = d.describe(&f, 0, Setting::Ambiguous, &mut rng);
            assert!(
                det.split_whitespace().count() > bri.split_whitespace().count(),
                "{det} / {bri}"
            );
            assert!(det.contains("armchair") || det.contains("lamp"), "{det}");
            assert!(!amb.contains("armchair") && !amb.contains("bed "), "{amb}");
            // The distinctive object comes first: the white bed is shared with room 1.
            assert!(bri.contains("armchair") || bri.contains("lamp"), "{bri}");
        }
    }

    #[test]
    fn same_seed_same_text_and_wording_varies() {
        let d = TemplateDescriber::default();
        let f = floor();
        let a: Vec<String> = (0..20)
            .map(|i| d.describe(&f, 0, Setting::Detailed, &mut ChaCha8Rng::seed_from_u64(i)))
            .collect();
        let b: Vec<String> = (0..20)
            .map(|i| d.describe(&f, 0, Setting::Detailed, &mut ChaCha8Rng::seed_from_u64(i)))
            .collect();
        assert_eq!(a, b);
        let mut distinct = a.clone();
        distinct.sort();
        distinct.dedup();
        assert!(distinct.len() > 10, "{distinct:?}");
    }

    #[test]
    fn rooms_without_objects_and_bad_index() {
        let d = TemplateDescriber::default();
        let f = floor();
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let t = d.describe(&f, 2, Setting::Brief, &mut rng);
        assert!(t.contains("bath") || t.contains("washroom"), "{t}");
        assert_eq!(d.describe(&f, 9, Setting::Brief, &mut rng), "a room");
        assert_eq!(Setting::from_name("brief"), Some(Setting::Brief));
        assert_eq!(indefinite("armchair"), "an");
    }
}
