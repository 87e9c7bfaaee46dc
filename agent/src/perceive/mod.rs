//! The agent's own words for what it sees: each room of a floor read from its top-down view
//! with the agent's own model, as a deployed agent that captions rooms from their images would.
//!
//! Reading is retrieval: the agent scores a vocabulary of phrases ([`Vocabulary`]: room types,
//! objects, objects with a colour or a material) against every room's view with its
//! vision-language scorer ([`Scorer::similarities`]) and keeps what it is confident of:
//!
//! - the room's type: the softmax, over the type phrases, of their similarities to the view
//!   (sharpened by [`PerceptionConfig::type_sharpness`]); the word it calls the room by is the
//!   one likeliest true of it through the type confusion measured on the calibration floors
//!   ([`TYPE_TRUE`], [`RoomPercept::word_probability`]: a room read as a lounge is more often
//!   called a living room);
//! - its objects: the object phrases most similar to the view, the first two, each with the
//!   precision its rank has been measured to have ([`PerceptionConfig::object_confidence`]);
//!   centring the similarities (against the same phrase on the floor's other views) was tried
//!   and is worse: on the calibration floors it makes the first object true 38% of the time
//!   against 72% without;
//! - each kept object's colour and material: the softmax over the colour (material) phrases of
//!   that object on this view.
//!
//! What the agent knows of a room besides its view comes from its map, not from annotations: the
//! room's floor area and which rooms share a door with it ([`RoomGeometry`]). Every word may be
//! wrong, as perception is; each comes with the agent's confidence, which the dialogue weighs.
//! Nothing here reads a label, an object list or an attribute of the scene: the types in this
//! module take none.

mod confusion;
mod vocabulary;

pub use confusion::TYPE_TRUE;

pub use vocabulary::{
    COLOURS, MATERIALS, OBJECTS, ROOM_TYPES, Vocabulary, article, is_plural, type_with_article,
    with_article,
};

use crate::scorer::{FloorViews, Scorer, ScorerError};

/// What the agent's map says about one room: its floor area and its doors.
#[derive(Debug, Clone, PartialEq)]
pub struct RoomGeometry {
    /// The room's floor area, square metres.
    pub area_m2: f64,
    /// The positions on the floor of the rooms that share a door with it.
    pub neighbours: Vec<usize>,
}

/// How the agent reads rooms.
#[derive(Debug, Clone, PartialEq)]
pub struct PerceptionConfig {
    /// The agent's confidence in the object phrase ranked first, second, ... on a room's view;
    /// as many objects are kept as there are entries, those of at least [`SAY`] as objects
    /// it names (with their colour and material), the others as glimpses. Default: how often
    /// the bundled model's phrase of each rank is true of the room on the calibration floors
    /// (`swpc dataset perceive --split calibration`), so that the confidence the dialogue
    /// weighs is the precision measured, not a similarity.
    pub object_confidence: Vec<f64>,
    /// The agent's confidence that a room has an object it did not rank among the kept ones.
    /// Default: how often a room has an object the agent names in another room it reads as of
    /// the same type but does not rank on this room's view, on the calibration floors (9.7%,
    /// `unseen_plausible` of `swpc dataset perceive --split calibration --json`): those are the
    /// objects the dialogue asks about, so the share over every object of the vocabulary (about
    /// 3%) would make a "yes" rule the room out.
    pub unseen_object: f64,
    /// The factor by which the type phrases' similarities are multiplied before their softmax:
    /// it sets how sure the agent is of a room's type without changing which type it reads.
    /// Default 1.25: the factor under which the true types of the calibration floors are
    /// likeliest (`swpc dataset perceive --split calibration --json`, `type_nll`: 0.726 nats a
    /// room at 1, 0.709 at 1.25, 0.721 at 1.5).
    pub type_sharpness: f64,
}

/// The least confidence at which the agent says something of a room.
pub const SAY: f64 = 0.5;

impl Default for PerceptionConfig {
    fn default() -> Self {
        PerceptionConfig {
            object_confidence: vec![0.73, 0.57, 0.43, 0.35, 0.25, 0.20, 0.18, 0.13],
            unseen_object: 0.10,
            type_sharpness: 1.25,
        }
    }
}

/// A word the agent says, with how sure it is that the word is true of the room.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Seen {
    /// The word or phrase ("bedroom", "desk", "green").
    pub word: &'static str,
    /// The agent's confidence, in [0, 1].
    pub confidence: f64,
}

/// An object the agent sees in a room, with its likeliest colour and material.
#[derive(Debug, Clone, PartialEq)]
pub struct SeenObject {
    /// The object and the confidence that the room has one.
    pub object: Seen,
    /// Its likeliest colour, with the confidence among the colours.
    pub colour: Seen,
    /// Its likeliest material, with the confidence among the materials.
    pub material: Seen,
}

/// The size words a room's area earns (the same for everyone: they measure the floor).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum SizeWord {
    /// Under 8 m2.
    Small,
    /// 8 to 16 m2: not worth a word.
    Medium,
    /// Over 16 m2.
    Large,
}

impl SizeWord {
    /// The size word of a floor area, square metres.
    pub fn of_area(area_m2: f64) -> SizeWord {
        if area_m2 < 8.0 {
            SizeWord::Small
        } else if area_m2 > 16.0 {
            SizeWord::Large
        } else {
            SizeWord::Medium
        }
    }

    /// The word said, for a size worth a word.
    pub fn word(self) -> Option<&'static str> {
        match self {
            SizeWord::Small => Some("small"),
            SizeWord::Medium => None,
            SizeWord::Large => Some("large"),
        }
    }
}

/// What the agent makes of one room.
#[derive(Debug, Clone, PartialEq)]
pub struct RoomPercept {
    /// Every room type of the vocabulary with the agent's probability that the room is of it,
    /// likeliest first (the probabilities sum to 1).
    pub types: Vec<Seen>,
    /// The objects it sees well enough to name, most salient first.
    pub objects: Vec<SeenObject>,
    /// The objects it glimpses (ranked after those it names, with less confidence), most
    /// salient first.
    pub glimpsed: Vec<Seen>,
    /// The confidence that the room has an object neither named nor glimpsed.
    pub unseen_object: f64,
    /// The room's size word, from its area.
    pub size: SizeWord,
    /// The positions on the floor of the rooms that share a door with it.
    pub neighbours: Vec<usize>,
    /// [`RoomPercept::word_probability`] of every type word of [`ROOM_TYPES`], in its order:
    /// computed once from `types` by [`RoomPercept::new`], since the dialogue asks it for
    /// every room, question and answer it weighs.
    word_true: Vec<f64>,
}

/// The position of the type word `word` in [`ROOM_TYPES`] (the rows and columns of
/// [`TYPE_TRUE`]). The dialogue asks it for every room, question and answer it weighs, almost
/// always with a word taken from the list itself: the list's own string is found by its address
/// (thirty pointer comparisons), any other by a hashed lookup (a scan comparing the words was
/// most of a run's time, and the hash a tenth of it).
fn type_index(word: &str) -> Option<usize> {
    if let Some(i) = ROOM_TYPES
        .iter()
        .position(|t| std::ptr::eq(t.as_ptr(), word.as_ptr()) && t.len() == word.len())
    {
        return Some(i);
    }
    static INDEX: std::sync::OnceLock<std::collections::HashMap<&'static str, usize>> =
        std::sync::OnceLock::new();
    INDEX
        .get_or_init(|| {
            ROOM_TYPES
                .iter()
                .enumerate()
                .map(|(i, t)| (*t, i))
                .collect()
        })
        .get(word)
        .copied()
}

impl RoomPercept {
    /// A room as the agent perceives it; `types` every room type with its probability,
    /// likeliest first. The fields stay public to read; a caller that changes `types` after
    /// this makes a new percept instead.
    pub fn new(
        types: Vec<Seen>,
        objects: Vec<SeenObject>,
        glimpsed: Vec<Seen>,
        unseen_object: f64,
        size: SizeWord,
        neighbours: Vec<usize>,
    ) -> Self {
        let mut word_true = vec![0.0; ROOM_TYPES.len()];
        for s in &types {
            if let Some(t) = type_index(s.word) {
                for (w, p) in word_true.iter_mut().enumerate() {
                    *p += s.confidence * TYPE_TRUE[t][w];
                }
            }
        }
        for p in &mut word_true {
            *p = p.clamp(0.0, 1.0);
        }
        RoomPercept {
            types,
            objects,
            glimpsed,
            unseen_object,
            size,
            neighbours,
            word_true,
        }
    }

    /// The likeliest room type.
    pub fn top_type(&self) -> Option<Seen> {
        self.types.first().copied()
    }

    /// The agent's probability that the room is of the type `word`.
    pub fn type_probability(&self, word: &str) -> f64 {
        self.types
            .iter()
            .find(|s| s.word == word)
            .map_or(0.0, |s| s.confidence)
    }

    /// The agent's probability that the type word `word` is true of the room (that a person
    /// calls it so): its type probabilities through the type confusion measured on the
    /// calibration floors ([`TYPE_TRUE`]), which knows that a room read as a lounge is as often
    /// called a living room. A word outside the vocabulary's types: its type probability.
    pub fn word_probability(&self, word: &str) -> f64 {
        match type_index(word) {
            Some(w) => self.word_true[w],
            None => self.type_probability(word),
        }
    }

    /// The type word the agent calls the room by: the one likeliest to be true of it
    /// ([`RoomPercept::word_probability`]), with that probability.
    pub fn type_word(&self) -> Option<Seen> {
        let mut best: Option<Seen> = None;
        // The word likeliest true is among the likeliest types' words (each row of the
        // confusion is largest near its own type).
        for s in self.types.iter().take(6) {
            let p = self.word_probability(s.word);
            if best.is_none_or(|b| p > b.confidence) {
                best = Some(Seen {
                    word: s.word,
                    confidence: p,
                });
            }
        }
        best
    }

    /// The agent's confidence that the room has `object`: as named, as glimpsed, or the
    /// confidence in an object it did not see.
    pub fn object_confidence(&self, object: &str) -> f64 {
        self.objects
            .iter()
            .map(|o| o.object)
            .chain(self.glimpsed.iter().copied())
            .find(|o| o.word == object)
            .map_or(self.unseen_object, |o| o.confidence)
    }
}

/// What the agent makes of every room of a floor, in floor order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FloorPercept {
    /// The rooms, in the order of the floor's views.
    pub rooms: Vec<RoomPercept>,
}

fn softmax(xs: &[f32]) -> Vec<f64> {
    let max = xs.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    let e: Vec<f64> = xs.iter().map(|&x| f64::from(x - max).exp()).collect();
    let z: f64 = e.iter().sum();
    e.into_iter().map(|x| x / z).collect()
}

/// The index of the largest value (the first of equals).
fn argmax(xs: &[f64]) -> usize {
    let mut best = 0;
    for (i, &x) in xs.iter().enumerate() {
        if x > xs[best] {
            best = i;
        }
    }
    best
}

/// Reads every room of a floor: `views` from the agent's camera, `map` (one entry per view,
/// in the same order) from its map, `vocab` the words it knows.
///
/// # Errors
///
/// The scorer's errors, and [`ScorerError::Backend`] when the map and the views disagree in
/// number.
pub fn perceive_floor(
    scorer: &dyn Scorer,
    views: &FloorViews,
    map: &[RoomGeometry],
    vocab: &Vocabulary,
    config: &PerceptionConfig,
) -> Result<FloorPercept, ScorerError> {
    let k = views.rooms.len();
    if map.len() != k {
        return Err(ScorerError::Backend {
            message: format!("the map has {} rooms and the floor {k} views", map.len()),
        });
    }
    if k == 0 {
        return Ok(FloorPercept::default());
    }
    // Every phrase of the vocabulary against every view, in one batch: the texts are the same
    // on every floor, so a scorer that keeps text embeddings encodes them once.
    let type_texts: Vec<String> = vocab.types.iter().map(|t| vocab.type_phrase(t)).collect();
    let object_texts: Vec<String> = vocab
        .objects
        .iter()
        .map(|o| vocab.object_phrase(o))
        .collect();
    let texts: Vec<&str> = type_texts
        .iter()
        .chain(&object_texts)
        .map(String::as_str)
        .collect();
    let sims = scorer.similarities(views, &texts)?;
    let (type_sims, object_sims) = sims.split_at(type_texts.len());
    let mut rooms = Vec::with_capacity(k);
    let mut kept: Vec<Vec<(usize, f32)>> = Vec::with_capacity(k);
    for (r, geometry) in map.iter().enumerate() {
        let sharpness = config.type_sharpness as f32;
        let column: Vec<f32> = type_sims.iter().map(|row| row[r] * sharpness).collect();
        let mut types: Vec<Seen> = softmax(&column)
            .into_iter()
            .zip(&vocab.types)
            .map(|(p, &word)| Seen {
                word,
                confidence: p,
            })
            .collect();
        types.sort_by(|a, b| b.confidence.total_cmp(&a.confidence));
        let mut objects: Vec<(usize, f32)> = object_sims
            .iter()
            .enumerate()
            .map(|(o, row)| (o, row[r]))
            .collect();
        objects.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
        objects.truncate(config.object_confidence.len());
        let named = config
            .object_confidence
            .iter()
            .take_while(|&&c| c >= SAY)
            .count()
            .min(objects.len());
        let glimpsed = objects[named..]
            .iter()
            .zip(&config.object_confidence[named..])
            .map(|(&(o, _), &confidence)| Seen {
                word: vocab.objects[o],
                confidence,
            })
            .collect();
        objects.truncate(named);
        kept.push(objects);
        rooms.push(RoomPercept::new(
            types,
            Vec::new(),
            glimpsed,
            config.unseen_object,
            SizeWord::of_area(geometry.area_m2),
            geometry.neighbours.clone(),
        ));
    }
    // The colours and materials of the kept objects, each object's phrases in one batch.
    let mut attribute_texts: Vec<String> = Vec::new();
    for objects in &kept {
        for &(o, _) in objects {
            let name = vocab.objects[o];
            for c in &vocab.colours {
                attribute_texts.push(vocab.attribute_phrase(c, name));
            }
            for m in &vocab.materials {
                attribute_texts.push(vocab.attribute_phrase(m, name));
            }
        }
    }
    attribute_texts.sort();
    attribute_texts.dedup();
    let refs: Vec<&str> = attribute_texts.iter().map(String::as_str).collect();
    let attribute_sims = if refs.is_empty() {
        Vec::new()
    } else {
        scorer.similarities(views, &refs)?
    };
    let sim_of = |text: &str, r: usize| -> f32 {
        attribute_texts
            .binary_search_by(|t| t.as_str().cmp(text))
            .ok()
            .and_then(|i| attribute_sims.get(i))
            .map_or(f32::NEG_INFINITY, |row| row[r])
    };
    for (r, objects) in kept.iter().enumerate() {
        for (rank, &(o, _)) in objects.iter().enumerate() {
            let name = vocab.objects[o];
            let pick = |words: &[&'static str]| -> Seen {
                let s: Vec<f32> = words
                    .iter()
                    .map(|w| sim_of(&vocab.attribute_phrase(w, name), r))
                    .collect();
                let p = softmax(&s);
                let i = argmax(&p);
                Seen {
                    word: words[i],
                    confidence: p[i],
                }
            };
            rooms[r].objects.push(SeenObject {
                object: Seen {
                    word: name,
                    confidence: config.object_confidence[rank],
                },
                colour: pick(&vocab.colours),
                material: pick(&vocab.materials),
            });
        }
    }
    Ok(FloorPercept { rooms })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn size_words_measure_the_floor() {
        assert_eq!(SizeWord::of_area(5.0), SizeWord::Small);
        assert_eq!(SizeWord::of_area(12.0), SizeWord::Medium);
        assert_eq!(SizeWord::of_area(30.0).word(), Some("large"));
        assert_eq!(SizeWord::Medium.word(), None);
    }
}
