//! Room descriptions from annotations: the stand-in for the paper's multimodal LLM that describes
//! each room (it used LLaVA on the top-down views).
//!
//! A description is made from what the annotations say about one room, as a captioning model
//! that sees that room's view would describe it: its type, its objects (with colour, material
//! and size where a sidecar `synth_annotations.json` gives them; real Matterport3D has only
//! categories), its size, and its neighbours through doors. The objects named are the room's
//! most visible ones (a draw weighted by how much of the top-down view an object covers), chosen
//! without looking at the other rooms of the floor. Three levels of detail match the paper's
//! user settings:
//!
//! - [`Setting::Detailed`]: the type, two to four objects with attributes, and a neighbour ("a
//!   large bedroom with a green fabric armchair and a wooden bed, next to the bathroom");
//! - [`Setting::Brief`]: the type and one object ("the kitchen with the fridge");
//! - [`Setting::Ambiguous`]: the type only, or a vague phrase ("somewhere to sleep").
//!
//! A fourth, [`Setting::FloorAware`], is not one of the paper's: it is the detailed form with the
//! objects that set the room apart from the rest of its floor, as a person who knows the whole
//! floor would choose them. The agent's own captions of its options ([`caption`]) are chosen the
//! same way, since the agent sees the whole floor.
//!
//! Wording comes in two families ([`Wording`]): the bundled model was trained on texts of the
//! training family, and the experiment's people speak the evaluation family. They share the
//! language (the nouns for room types but a few held out, the objects' names, colours and
//! materials, the words of the vague phrases; see `vocabulary`) and no template: no brief
//! template, no joiner of a room to its objects, no link to a neighbour, no floor noun and no
//! vague phrase of one family is the other's, so the experiment measures the model on
//! phrasings it never saw. The training family's templates hold of the evaluation templates'
//! words "with", "in", "it", "where", "is", "there", "that", "has" and "containing"; only the
//! evaluation family says "featuring", "the one", "beside", "off", "by" and "flooring".
//! Choices are drawn from the seeded RNG the caller passes, so the same room gets many
//! phrasings across a dataset and the same seed always gives the same text.
//!
//! Short phrases of one thing a room's view shows ("a green armchair") are in `phrases`.

mod facts;
mod phrases;
mod vocabulary;

pub use facts::{
    AnnotationError, Annotations, ObjectAttributes, ObjectFacts, RoomFacts, floor_facts,
};
pub use phrases::{Phrase, PhraseKind, training_phrases, vocabulary as phrase_vocabulary};
pub use vocabulary::{
    HELD_OUT_NOUNS, caption_noun, family_nouns, object_name, object_synonyms, room_noun,
    room_nouns, vague_phrase,
};

use rand::seq::IndexedRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// The level of detail of a description or instruction (the paper's three settings, and one
/// of ours).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Setting {
    /// Type, two to four of the room's objects with attributes, and a neighbour.
    Detailed,
    /// Type and one object.
    Brief,
    /// Type only, or a vague phrase.
    Ambiguous,
    /// Not one of the paper's settings: the detailed form with the objects that set the room
    /// apart on its floor (a person who knows the whole floor).
    FloorAware,
}

impl Setting {
    /// The paper's three settings, from most to least detailed: the experiment's default.
    pub const ALL: [Setting; 3] = [Setting::Detailed, Setting::Brief, Setting::Ambiguous];

    /// Every setting, the paper's three and [`Setting::FloorAware`].
    pub const EVERY: [Setting; 4] = [
        Setting::Detailed,
        Setting::Brief,
        Setting::Ambiguous,
        Setting::FloorAware,
    ];

    /// The name used on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            Setting::Detailed => "detailed",
            Setting::Brief => "brief",
            Setting::Ambiguous => "ambiguous",
            Setting::FloorAware => "floor-aware",
        }
    }

    /// Parses a name as written by [`Setting::name`].
    pub fn from_name(name: &str) -> Option<Setting> {
        Setting::EVERY.into_iter().find(|s| s.name() == name)
    }

    /// The next more detailed setting, as a person adds detail when asked (ambiguous, then
    /// brief, then detailed; detailed and floor-aware stay as they are).
    pub fn more_detailed(self) -> Setting {
        match self {
            Setting::Ambiguous => Setting::Brief,
            Setting::Brief | Setting::Detailed => Setting::Detailed,
            Setting::FloorAware => Setting::FloorAware,
        }
    }
}

/// A family of templates and vocabulary. The two share no template and no vague phrase; the
/// training family knows every room noun of the evaluation family but the
/// [`HELD_OUT_NOUNS`], and more.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Wording {
    /// The wording of the bundled model's training texts (`swpc dataset export`'s default).
    Training,
    /// The wording the experiment's people speak (the default of [`TemplateConfig`]).
    Evaluation,
}

impl Wording {
    /// Both families.
    pub const ALL: [Wording; 2] = [Wording::Training, Wording::Evaluation];

    /// The lowercase name used on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            Wording::Training => "training",
            Wording::Evaluation => "evaluation",
        }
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
    /// The family of templates and vocabulary. Default `evaluation`, the wording the bundled
    /// model was not trained on.
    pub wording: Wording,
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
            wording: Wording::Evaluation,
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

    /// A describer with the default configuration in the `wording` family.
    pub fn with_wording(wording: Wording) -> TemplateDescriber {
        TemplateDescriber::new(TemplateConfig {
            wording,
            ..TemplateConfig::default()
        })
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
        let w = self.config.wording;
        match setting {
            Setting::Ambiguous => ambiguous(facts, &self.config, rng),
            Setting::Brief => {
                let objects = salient_objects(facts, rng);
                let noun = room_noun(facts.label, w, rng);
                brief(noun, &objects, templates(w).brief, Some(w), rng)
            }
            Setting::Detailed => {
                let objects = salient_objects(facts, rng);
                detailed(facts, &objects, &self.config, rng)
            }
            Setting::FloorAware => {
                let objects = distinctive_objects(floor, room);
                detailed(facts, &objects, &self.config, rng)
            }
        }
    }
}

/// The agent's own short caption of `floor[room]` when it reads out its options ("the bedroom
/// with the green armchair"): the type and the object that best sets the room apart on its
/// floor, which the agent can choose because it sees the whole floor. Always in the agent's
/// four fixed templates, whose only words besides the room's are "the", "a", "with", "that",
/// "has", "in" and "it".
pub fn caption(floor: &[RoomFacts], room: usize, rng: &mut ChaCha8Rng) -> String {
    let Some(facts) = floor.get(room) else {
        return "a room".to_string();
    };
    let objects = distinctive_objects(floor, room);
    let noun = caption_noun(facts.label, rng);
    brief(noun, &objects, CAPTION_TEMPLATES, None, rng)
}

const CAPTION_TEMPLATES: &[&str] = &[
    "the {room} with the {obj}",
    "the {room} that has the {obj}",
    "{a_room} with {a_obj}",
    "the {room} with {a_obj} in it",
];

/// The templates of one wording family.
struct Templates {
    /// Brief descriptions: `{room}` / `{a_room}` is the room noun, `{obj}` / `{a_obj}` the
    /// object phrase.
    brief: &'static [&'static str],
    /// The words that join a detailed description's room to its objects.
    joiners: &'static [&'static str],
    /// The phrases that place a room beside a neighbour; `{n}` is the neighbour's noun.
    links: &'static [&'static str],
    /// The nouns after a floor's colour and material ("light brown wood floors").
    floor: &'static [&'static str],
}

const TRAINING_TEMPLATES: Templates = Templates {
    brief: &[
        "the {room} with the {obj}",
        "the {room} that has the {obj}",
        "{a_room} with {a_obj}",
        "the {room} that contains {a_obj}",
        "{a_room} which has {a_obj} in it",
        "the {room} in which the {obj} is",
        "{a_room} where you will find {a_obj}",
        "the {room}: there is {a_obj} in it",
        "the {room} equipped with {a_obj}",
    ],
    joiners: &[
        " with ",
        " containing ",
        " which has ",
        " furnished with ",
        " that includes ",
    ],
    links: &[
        ", next to the {n}",
        ", connected to the {n}",
        " near the {n}",
        ", opening onto the {n}",
        ", adjoining the {n}",
    ],
    floor: &["floors", "floor"],
};

const EVALUATION_TEMPLATES: Templates = Templates {
    brief: &[
        "the {room} with {a_obj} in it",
        "the {room} where the {obj} is",
        "{a_room} containing {a_obj}",
        "the {room}, the one with the {obj}",
    ],
    joiners: &[" that has ", " featuring ", " where there is "],
    links: &[", beside the {n}", ", off the {n}", ", by the {n}"],
    floor: &["flooring"],
};

fn templates(wording: Wording) -> &'static Templates {
    match wording {
        Wording::Training => &TRAINING_TEMPLATES,
        Wording::Evaluation => &EVALUATION_TEMPLATES,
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
        && let Some(phrase) = vague_phrase(facts.label, config.wording, rng)
    {
        return phrase.to_string();
    }
    let noun = room_noun(facts.label, config.wording, rng);
    let art = article(rng);
    let art = if art == "a" { indefinite(noun) } else { art };
    format!("{art} {noun}")
}

/// The room's objects, one per name (the largest of that name), in the order a captioner that
/// sees only this room would mention them: drawn one after another without replacement, each
/// with a weight of the top-down area it covers (at least 0.05 m2), so large furniture comes
/// first more often than a lamp.
fn salient_objects<'a>(facts: &'a RoomFacts, rng: &mut ChaCha8Rng) -> Vec<&'a ObjectFacts> {
    let mut by_name: Vec<&ObjectFacts> = Vec::new();
    for o in &facts.objects {
        match by_name.iter_mut().find(|p| p.name == o.name) {
            Some(p) if o.footprint_m2 > p.footprint_m2 => *p = o,
            Some(_) => {}
            None => by_name.push(o),
        }
    }
    let mut out = Vec::with_capacity(by_name.len());
    while !by_name.is_empty() {
        let weights: Vec<f64> = by_name.iter().map(|o| o.footprint_m2.max(0.05)).collect();
        let total: f64 = weights.iter().sum();
        let mut x = rng.random_range(0.0..total);
        let mut pick = by_name.len() - 1;
        for (i, w) in weights.iter().enumerate() {
            if x < *w {
                pick = i;
                break;
            }
            x -= w;
        }
        out.push(by_name.remove(pick));
    }
    out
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
/// ("green fabric armchair", "large wooden bed"), the object named as `wording` names objects
/// (`None`: by the generator's name).
fn object_phrase(
    o: &ObjectFacts,
    max_attributes: usize,
    wording: Option<Wording>,
    rng: &mut ChaCha8Rng,
) -> String {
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
    let name = match wording {
        Some(w) => object_name(&o.name, w, rng),
        None => &o.name,
    };
    words.push(name);
    words.join(" ")
}

/// The room's `noun` and the first of `objects` in one of `templates`, the object named as
/// `wording` names objects (`None`: by the generator's name, as the agent's captions do).
fn brief(
    noun: &str,
    objects: &[&ObjectFacts],
    templates: &[&str],
    wording: Option<Wording>,
    rng: &mut ChaCha8Rng,
) -> String {
    let Some(first) = objects.first() else {
        let art = article(rng);
        let art = if art == "a" { indefinite(noun) } else { art };
        return format!("{art} {noun}");
    };
    let obj = object_phrase(first, 1, wording, rng);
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

/// The type with its size, two to four of `objects`, perhaps the floor finish, and a neighbour.
fn detailed(
    facts: &RoomFacts,
    objects: &[&ObjectFacts],
    config: &TemplateConfig,
    rng: &mut ChaCha8Rng,
) -> String {
    let wording = config.wording;
    let noun = room_noun(facts.label, wording, rng);
    let max = config.max_detailed_objects.max(2);
    let n = if objects.len() <= 2 {
        objects.len()
    } else {
        rng.random_range(2..=max.min(objects.len()))
    };
    let mut phrases: Vec<String> = objects[..n]
        .iter()
        .map(|o| {
            let p = object_phrase(o, 2, Some(wording), rng);
            format!("{} {p}", indefinite(&p))
        })
        .collect();
    if let Some(colour) = &facts.floor.colour
        && rng.random_bool(config.floor_prob)
    {
        let material = facts.floor.material.as_deref().unwrap_or("");
        let finishes = templates(wording).floor;
        // One finish is said without a draw, so that the family's texts stay as they were.
        let finish = match finishes {
            [one] => *one,
            many => many.choose(rng).copied().unwrap_or("floor"),
        };
        phrases.push(format!("{colour} {material} {finish}").replace("  ", " "));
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
        let joiner = templates(wording)
            .joiners
            .choose(rng)
            .copied()
            .unwrap_or(" with ");
        format!("{head}{joiner}{}", list(&phrases))
    };
    if let Some(&neighbour) = facts.neighbours.choose(rng) {
        let nn = room_noun(neighbour, wording, rng);
        let link = templates(wording)
            .links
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
                    footprint_m2: 1.0,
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
    use std::collections::{BTreeMap, BTreeSet};

    fn obj(name: &str, colour: &str) -> ObjectFacts {
        ObjectFacts {
            name: name.to_string(),
            attributes: ObjectAttributes {
                colour: Some(colour.to_string()),
                material: Some("wooden".to_string()),
                size: Some("large".to_string()),
            },
            footprint_m2: 1.0,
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
            assert!(!amb.contains("armchair") && !amb.contains("bed "), "{amb}");
            // The floor-aware form names the objects no other room has first: the white bed
            // is shared with room 1, so its first object is the armchair or the lamp.
            let aware = d.describe(&f, 0, Setting::FloorAware, &mut rng);
            let first = aware
                .split(|c: char| !c.is_alphanumeric())
                .find(|w| ["bed", "armchair", "lamp"].contains(w));
            assert!(matches!(first, Some("armchair" | "lamp")), "{aware}");
        }
    }

    #[test]
    fn the_paper_settings_describe_a_room_from_that_room_alone() {
        // The same room on another floor, with other neighbours of the same kind: the texts of
        // the paper's three settings are the same, the floor-aware one is not always.
        let d = TemplateDescriber::default();
        let f = floor();
        let alone = vec![f[0].clone()];
        let mut differs = false;
        for seed in 0..40 {
            for s in Setting::ALL {
                let a = d.describe(&f, 0, s, &mut ChaCha8Rng::seed_from_u64(seed));
                let b = d.describe(&alone, 0, s, &mut ChaCha8Rng::seed_from_u64(seed));
                assert_eq!(a, b, "{s:?}");
            }
            let a = d.describe(
                &f,
                0,
                Setting::FloorAware,
                &mut ChaCha8Rng::seed_from_u64(seed),
            );
            let b = d.describe(
                &alone,
                0,
                Setting::FloorAware,
                &mut ChaCha8Rng::seed_from_u64(seed),
            );
            differs |= a != b;
        }
        assert!(differs);
    }

    #[test]
    fn larger_objects_are_named_first_more_often() {
        let mut room = floor()[0].clone();
        room.objects[0].footprint_m2 = 4.0; // the bed
        room.objects[2].footprint_m2 = 0.1; // the lamp
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let mut firsts = BTreeMap::new();
        for _ in 0..2000 {
            let o = salient_objects(&room, &mut rng);
            assert_eq!(o.len(), 3);
            *firsts.entry(o[0].name.clone()).or_insert(0) += 1;
        }
        // Weights 4, 1 and 0.1: the bed first about 78% of the time, the lamp about 2%.
        assert!(firsts["bed"] > 1400 && firsts["bed"] < 1700, "{firsts:?}");
        assert!(firsts["lamp"] < 100, "{firsts:?}");
    }

    /// The contract on templates: no brief template, joiner, link or floor noun of one family
    /// is the other's; no brief or detailed text of the evaluation family is a training text
    /// of any setting but a bare type ("the bathroom"); and no training text says a held-out
    /// noun's words.
    #[test]
    fn the_two_wordings_share_no_template_and_training_never_says_a_held_out_noun() {
        let (tr, ev) = (templates(Wording::Training), templates(Wording::Evaluation));
        for (t, e) in [
            (tr.brief, ev.brief),
            (tr.joiners, ev.joiners),
            (tr.links, ev.links),
            (tr.floor, ev.floor),
        ] {
            for x in t {
                assert!(!e.contains(x), "{x:?} is in both families");
            }
        }
        let mut f = floor();
        f[0].floor = ObjectAttributes {
            colour: Some("light brown".into()),
            material: Some("wood".into()),
            size: None,
        };
        // Rooms of every type with a held-out noun, so that the evaluation family says them.
        for &(label, _) in HELD_OUT_NOUNS {
            f.push(RoomFacts {
                region: f.len(),
                label,
                area_m2: 10.0,
                objects: vec![obj("cabinet", "white")],
                neighbours: vec![RegionLabel::Hallway, label],
                floor: ObjectAttributes::default(),
            });
        }
        let texts = |w: Wording, settings: &[Setting]| -> BTreeSet<String> {
            let d = TemplateDescriber::with_wording(w);
            let mut out = BTreeSet::new();
            for room in 0..f.len() {
                for &s in settings {
                    for i in 0..300 {
                        out.insert(d.describe(&f, room, s, &mut ChaCha8Rng::seed_from_u64(i)));
                    }
                }
            }
            out
        };
        let training = texts(Wording::Training, &Setting::EVERY);
        let evaluation = texts(Wording::Evaluation, &[Setting::Detailed, Setting::Brief]);
        assert!(training.len() > 500 && evaluation.len() > 200);
        // Only the bare type ("the shower room", for a room with nothing else to say) is in
        // both.
        let bare = |t: &str| {
            let noun = t.split_once(' ').map_or("", |(_, n)| n);
            RegionLabel::ALL
                .iter()
                .any(|&l| family_nouns(l, Wording::Evaluation).contains(&noun))
        };
        let shared: Vec<&String> = training
            .intersection(&evaluation)
            .filter(|t| !bare(t))
            .collect();
        assert!(shared.is_empty(), "{shared:?}");
        let held_out: Vec<String> = HELD_OUT_NOUNS
            .iter()
            .flat_map(|(_, h)| vocabulary::split_words(h))
            .filter(|w| w != "room")
            .collect();
        for t in &training {
            for w in vocabulary::split_words(t) {
                assert!(!held_out.contains(&w), "{t:?} says {w}");
            }
        }
        let said = |w: &str| evaluation.iter().any(|t| t.contains(w));
        assert!(
            said("kitchenette") && said("carport"),
            "the fixture says them"
        );
        // And the training family says the evaluation family's other nouns.
        assert!(training.iter().any(|t| t.contains("guest room")));
    }

    #[test]
    fn settings_round_trip_their_names() {
        for s in Setting::EVERY {
            assert_eq!(Setting::from_name(s.name()), Some(s));
            let json = serde_json::to_string(&s).unwrap();
            assert_eq!(json, format!("\"{}\"", s.name()));
        }
        assert_eq!(Setting::Ambiguous.more_detailed(), Setting::Brief);
        assert_eq!(Setting::FloorAware.more_detailed(), Setting::FloorAware);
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
        assert!(t.contains("bath") || t.contains("shower"), "{t}");
        assert_eq!(d.describe(&f, 9, Setting::Brief, &mut rng), "a room");
        assert_eq!(Setting::from_name("brief"), Some(Setting::Brief));
        assert_eq!(indefinite("armchair"), "an");
    }
}
