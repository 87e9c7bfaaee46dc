//! Short phrases of what one room's view shows: its type ("a bedroom"), an object ("a bed"),
//! an object with its colour ("a green armchair") or its material ("a wooden table").
//!
//! Scoring a vocabulary of such phrases against a room's view and keeping the best of each kind
//! describes the room from what the model sees, without annotations. The bundled model is
//! trained on them (`swpc dataset export --phrases` writes the training family's phrases of
//! each room beside its descriptions), and `swpc dataset eval` measures, for each kind, how
//! often the phrase the model is most confident of for a room is true of that room.
//!
//! The measured vocabulary ([`vocabulary`]) says each type by its usual noun and each object
//! by the generator's name, in one template, `a {words}`: it is the agent's own wording, which
//! the training phrases share (they also use the training family's other nouns and names).

use std::collections::BTreeSet;

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use scenes::RegionLabel;
use serde::{Deserialize, Serialize};

use super::{RoomFacts, Wording, indefinite, object_name, room_noun};

/// What a phrase names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PhraseKind {
    /// The room's type ("a bedroom").
    Type,
    /// An object ("a bed").
    Object,
    /// An object and its colour ("a green armchair").
    Colour,
    /// An object and its material ("a wooden table").
    Material,
}

impl PhraseKind {
    /// Every kind, in the order results are printed.
    pub const ALL: [PhraseKind; 4] = [
        PhraseKind::Type,
        PhraseKind::Object,
        PhraseKind::Colour,
        PhraseKind::Material,
    ];

    /// The lowercase name used in files and tables.
    pub fn name(self) -> &'static str {
        match self {
            PhraseKind::Type => "type",
            PhraseKind::Object => "object",
            PhraseKind::Colour => "colour",
            PhraseKind::Material => "material",
        }
    }
}

/// A phrase and what must hold of a room for it to be true.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
pub struct Phrase {
    /// What it names.
    pub kind: PhraseKind,
    /// The words ("a green armchair").
    pub text: String,
    /// The room type it names ([`PhraseKind::Type`]).
    pub label: Option<RegionLabel>,
    /// The generator's name of the object it names (the other kinds).
    pub object: Option<String>,
    /// The colour or material word the object must have ([`PhraseKind::Colour`],
    /// [`PhraseKind::Material`]).
    pub attribute: Option<String>,
}

impl Phrase {
    /// Whether the phrase is true of the room: its type is the phrase's, or one of its objects
    /// has the phrase's name and, for a colour or material phrase, that colour or material.
    pub fn is_true_of(&self, room: &RoomFacts) -> bool {
        match self.kind {
            PhraseKind::Type => self.label == Some(room.label),
            PhraseKind::Object | PhraseKind::Colour | PhraseKind::Material => {
                room.objects.iter().any(|o| {
                    Some(&o.name) == self.object.as_ref()
                        && match self.kind {
                            PhraseKind::Colour => o.attributes.colour == self.attribute,
                            PhraseKind::Material => o.attributes.material == self.attribute,
                            _ => true,
                        }
                })
            }
        }
    }
}

/// The words with an article: "a"/"an", or "some" before a plural ("some stairs", "some
/// boxes").
fn with_article(words: &str) -> String {
    const PLURALS: &[&str] = &["stairs", "steps", "boxes", "clothes", "drawers", "drapes"];
    let last = words.rsplit(' ').next().unwrap_or(words);
    if PLURALS.contains(&last) && !words.starts_with("chest of") {
        format!("some {words}")
    } else {
        format!("{} {words}", indefinite(words))
    }
}

fn object_phrases<'a>(
    room: &'a RoomFacts,
) -> impl Iterator<Item = (PhraseKind, &'a str, Option<&'a str>)> + 'a {
    room.objects.iter().flat_map(|o| {
        let a = &o.attributes;
        [
            Some((PhraseKind::Object, o.name.as_str(), None)),
            a.colour
                .as_deref()
                .map(|c| (PhraseKind::Colour, o.name.as_str(), Some(c))),
            a.material
                .as_deref()
                .map(|m| (PhraseKind::Material, o.name.as_str(), Some(m))),
        ]
        .into_iter()
        .flatten()
    })
}

/// The measured vocabulary over some rooms: a type phrase for every room type but the unnamed
/// ones ("a room" says nothing), and an object, colour and material phrase for every object
/// name, (colour, name) and (material, name) that one of `rooms` has; sorted, each once.
pub fn vocabulary<'a>(rooms: impl IntoIterator<Item = &'a RoomFacts>) -> Vec<Phrase> {
    let mut out: BTreeSet<Phrase> = RegionLabel::ALL
        .iter()
        .filter(|l| !matches!(l, RegionLabel::NoLabel | RegionLabel::OtherRoom))
        .map(|&l| Phrase {
            kind: PhraseKind::Type,
            text: with_article(super::room_nouns(l)[0]),
            label: Some(l),
            object: None,
            attribute: None,
        })
        .collect();
    for room in rooms {
        for (kind, name, attribute) in object_phrases(room) {
            let words = match attribute {
                Some(a) => format!("{a} {name}"),
                None => name.to_string(),
            };
            out.insert(Phrase {
                kind,
                text: with_article(&words),
                label: None,
                object: Some(name.to_string()),
                attribute: attribute.map(str::to_string),
            });
        }
    }
    out.into_iter().collect()
}

/// The training family's phrases of one room, each true of it: two of its type (in the
/// family's nouns, drawn by `rng`), and each distinct object, colour and material phrase of its
/// objects, the object named as the training family names it (now and then not by the
/// generator's name).
pub fn training_phrases(room: &RoomFacts, rng: &mut ChaCha8Rng) -> Vec<Phrase> {
    let mut out: Vec<Phrase> = Vec::new();
    let mut push = |p: Phrase| {
        if !out.iter().any(|q| q.text == p.text) {
            out.push(p);
        }
    };
    for _ in 0..2 {
        let noun = room_noun(room.label, Wording::Training, rng);
        push(Phrase {
            kind: PhraseKind::Type,
            text: with_article(noun),
            label: Some(room.label),
            object: None,
            attribute: None,
        });
    }
    for (kind, name, attribute) in object_phrases(room) {
        let said = object_name(name, Wording::Training, rng);
        // A size is said now and then before a plain object ("a large bed").
        let words = match attribute {
            Some(a) => format!("{a} {said}"),
            None => match room
                .objects
                .iter()
                .find(|o| o.name == name)
                .and_then(|o| o.attributes.size.as_deref())
            {
                Some(s) if rng.random_bool(0.2) => format!("{s} {said}"),
                _ => said.to_string(),
            },
        };
        push(Phrase {
            kind,
            text: with_article(&words),
            label: None,
            object: Some(name.to_string()),
            attribute: attribute.map(str::to_string),
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::super::fixtures::room;
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn the_vocabulary_holds_every_kind_once_and_each_phrase_is_judged_by_its_room() {
        let bedroom = room(
            0,
            RegionLabel::Bedroom,
            12.0,
            &[("bed", "white"), ("armchair", "green")],
            &[],
        );
        let kitchen = room(1, RegionLabel::Kitchen, 10.0, &[("armchair", "red")], &[]);
        let v = vocabulary([&bedroom, &kitchen]);
        let texts: Vec<&str> = v.iter().map(|p| p.text.as_str()).collect();
        for t in [
            "a bedroom",
            "a kitchen",
            "a bed",
            "an armchair",
            "a green armchair",
            "some stairs",
        ] {
            assert_eq!(texts.iter().filter(|x| **x == t).count(), 1, "{t}");
        }
        assert!(!texts.contains(&"a room"));
        let find = |t: &str| v.iter().find(|p| p.text == t).unwrap();
        assert!(find("a bedroom").is_true_of(&bedroom));
        assert!(!find("a bedroom").is_true_of(&kitchen));
        assert!(find("an armchair").is_true_of(&kitchen));
        assert!(find("a green armchair").is_true_of(&bedroom));
        assert!(!find("a green armchair").is_true_of(&kitchen));
        assert!(!find("a bed").is_true_of(&kitchen));
    }

    #[test]
    fn training_phrases_are_true_of_their_room() {
        let mut bedroom = room(
            0,
            RegionLabel::Bedroom,
            12.0,
            &[("bed", "white"), ("sofa", "green")],
            &[],
        );
        bedroom.objects[0].attributes.material = Some("wooden".into());
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let mut said = BTreeSet::new();
        for _ in 0..50 {
            for p in training_phrases(&bedroom, &mut rng) {
                assert!(p.is_true_of(&bedroom), "{p:?}");
                said.insert(p.text);
            }
        }
        for t in [
            "a bed",
            "a white bed",
            "a wooden bed",
            "a green sofa",
            "a couch",
        ] {
            assert!(said.contains(t), "{t}: {said:?}");
        }
    }
}
