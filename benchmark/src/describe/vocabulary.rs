//! The words a person uses for room types and objects, and vague phrases for the ambiguous
//! setting, in two families: the [`Wording::Training`] family that the bundled model's training
//! texts use and the [`Wording::Evaluation`] family that the experiment's people speak.
//!
//! What the families share and what the evaluation family holds out:
//!
//! - Room nouns: the training family knows every noun of the evaluation family but the
//!   [`HELD_OUT_NOUNS`], and many more of its own ("nursery", "home office"), as a pretrained
//!   model knows the words people use. The held-out nouns appear in no training text at all
//!   (no noun, phrase or template of the family holds their words), so that
//!   `swpc dataset eval` can measure how much the model relies on having seen a word.
//! - Vague phrases: no phrase is in both families, but every word of an evaluation phrase
//!   ("somewhere to unwind") is in some training phrase or noun ("a place to unwind").
//! - Object names: the generator's names ("refrigerator") in both; the training family also
//!   calls objects by other common names ("fridge") now and then.
//! - Templates are in `describe`: no template is in both families.

use rand::Rng;
use rand::seq::IndexedRandom;
use rand_chacha::ChaCha8Rng;
use scenes::RegionLabel;

use super::Wording;

/// The nouns of the evaluation family that no training text holds, with their room types: the
/// diagnostic of how much the model relies on having seen a word.
pub const HELD_OUT_NOUNS: &[(RegionLabel, &str)] = &[
    (RegionLabel::Kitchen, "kitchenette"),
    (RegionLabel::Toilet, "powder room"),
    (RegionLabel::Garage, "carport"),
    (RegionLabel::TvRoom, "media room"),
];

/// A room type's nouns: the usual one; the others of the agent's captions (the training
/// family's nouns before it grew, kept so that captions read as they always have); the others
/// of the evaluation family; and the training family's own further nouns.
struct Nouns {
    usual: &'static str,
    caption: &'static [&'static str],
    evaluation: &'static [&'static str],
    training: &'static [&'static str],
}

const fn n(
    usual: &'static str,
    caption: &'static [&'static str],
    evaluation: &'static [&'static str],
    training: &'static [&'static str],
) -> Nouns {
    Nouns {
        usual,
        caption,
        evaluation,
        training,
    }
}

fn nouns(label: RegionLabel) -> Nouns {
    use RegionLabel::*;
    match label {
        Bathroom => n(
            "bathroom",
            &["washroom"],
            &["shower room"],
            &["en suite", "main bathroom", "family bathroom", "wet room"],
        ),
        Bedroom => n(
            "bedroom",
            &["sleeping room"],
            &["guest room"],
            &[
                "master bedroom",
                "guest bedroom",
                "spare bedroom",
                "main bedroom",
                "kids' room",
                "nursery",
                "bedchamber",
            ],
        ),
        Closet => n(
            "closet",
            &["walk-in closet"],
            &["dressing room"],
            &[
                "linen closet",
                "coat closet",
                "cupboard",
                "walk-in wardrobe",
            ],
        ),
        DiningRoom => n(
            "dining room",
            &["eating area"],
            &["dining area"],
            &["dining hall", "formal dining room", "dinner room"],
        ),
        Entryway => n(
            "entryway",
            &["foyer", "lobby"],
            &["entrance hall"],
            &["entrance", "entry", "vestibule", "front entrance"],
        ),
        FamilyRoom => n(
            "family room",
            &["den"],
            &[],
            &["rumpus room", "great room", "family area"],
        ),
        Garage => n(
            "garage",
            &[],
            &["carport"],
            &["double garage", "parking space", "car space"],
        ),
        Hallway => n(
            "hallway",
            &["corridor"],
            &["hall"],
            &["passageway", "landing", "hall area"],
        ),
        Library => n(
            "library",
            &["book room"],
            &["reading room"],
            &["home library", "book-lined room"],
        ),
        LaundryRoom => n(
            "laundry room",
            &["mudroom"],
            &["laundry"],
            &["laundry area", "washing room"],
        ),
        Kitchen => n(
            "kitchen",
            &[],
            &["kitchenette"],
            &["cooking area", "galley kitchen", "kitchen area", "scullery"],
        ),
        LivingRoom => n(
            "living room",
            &["sitting room"],
            &["front room"],
            &["parlor", "parlour", "drawing room"],
        ),
        MeetingRoom => n(
            "meeting room",
            &["boardroom"],
            &["conference room"],
            &["meeting space", "briefing room"],
        ),
        Lounge => n(
            "lounge",
            &[],
            &["lounge area"],
            &["sitting area", "relaxation room", "lounging area"],
        ),
        Office => n(
            "office",
            &["study"],
            &["workroom"],
            &["home office", "workspace", "office room"],
        ),
        Porch => n(
            "porch",
            &["terrace"],
            &["deck"],
            &["veranda", "patio", "front porch", "sun porch"],
        ),
        RecRoom => n(
            "game room",
            &["rec room"],
            &["playroom"],
            &["recreation room", "games room", "billiard room"],
        ),
        Stairs => n(
            "stairs",
            &["stairway"],
            &["staircase"],
            &["stairwell", "steps"],
        ),
        Toilet => n(
            "toilet",
            &["restroom"],
            &["powder room"],
            &["lavatory", "loo", "half bath", "wc"],
        ),
        UtilityRoom => n(
            "utility room",
            &["tool room"],
            &["maintenance room"],
            &[
                "boiler room",
                "plant room",
                "service room",
                "mechanical room",
            ],
        ),
        TvRoom => n(
            "tv room",
            &["television room"],
            &["media room"],
            &["movie room", "home cinema", "screening room"],
        ),
        Workout => n(
            "gym",
            &["workout room"],
            &["exercise room"],
            &["home gym", "fitness room", "weight room"],
        ),
        Outdoor => n(
            "outdoor area",
            &["yard"],
            &["garden"],
            &["backyard", "outdoor space", "courtyard", "lawn"],
        ),
        Balcony => n("balcony", &[], &[], &["loggia"]),
        OtherRoom => n(
            "room",
            &["extra room"],
            &["spare room"],
            &["bonus room", "multipurpose room", "other room"],
        ),
        Bar => n("bar", &[], &[], &["home bar", "bar area", "wet bar"]),
        Classroom => n(
            "classroom",
            &[],
            &[],
            &["schoolroom", "teaching room", "lecture room"],
        ),
        DiningBooth => n(
            "dining booth",
            &["booth"],
            &["breakfast nook"],
            &["dining nook", "banquette", "eating booth"],
        ),
        Spa => n(
            "spa",
            &["sauna"],
            &["steam room"],
            &["wellness room", "spa room", "hot tub room"],
        ),
        Junk => n(
            "storage room",
            &["junk room"],
            &["box room"],
            &["storeroom", "lumber room"],
        ),
        NoLabel => n("room", &[], &[], &[]),
    }
}

/// Whether `noun` is one of the [`HELD_OUT_NOUNS`].
fn held_out(noun: &str) -> bool {
    HELD_OUT_NOUNS.iter().any(|&(_, h)| h == noun)
}

/// The nouns of the experiment's people and of the agent's captions for a room type; the first
/// is the usual one. (The training family's further nouns are not among them: the person who
/// reads the agent's captions needs only the captions' nouns.)
pub fn room_nouns(label: RegionLabel) -> Vec<&'static str> {
    let ns = nouns(label);
    let mut out = vec![ns.usual];
    out.extend_from_slice(ns.caption);
    out.extend_from_slice(ns.evaluation);
    out
}

/// Every noun of a room type in one family, the usual one first: the evaluation family's own
/// ones, or, for the training family, its own, the captions' and the evaluation family's but
/// the held-out ones.
pub fn family_nouns(label: RegionLabel, wording: Wording) -> Vec<&'static str> {
    let ns = nouns(label);
    let mut out = vec![ns.usual];
    match wording {
        Wording::Evaluation => out.extend_from_slice(ns.evaluation),
        Wording::Training => {
            for &x in ns.caption.iter().chain(ns.training).chain(ns.evaluation) {
                if !held_out(x) && !out.contains(&x) {
                    out.push(x);
                }
            }
        }
    }
    out
}

/// A noun for a room type in one family, chosen by `rng`. The evaluation family says the usual
/// noun two times in three, else one of its other nouns; the training family, which knows many
/// more, the usual noun half the time, else any of its other nouns.
pub fn room_noun(label: RegionLabel, wording: Wording, rng: &mut ChaCha8Rng) -> &'static str {
    let ns = nouns(label);
    match wording {
        Wording::Evaluation => pick_noun(ns.usual, ns.evaluation, 2.0 / 3.0, rng),
        Wording::Training => {
            let all = family_nouns(label, wording);
            pick_noun(ns.usual, &all[1..], 0.5, rng)
        }
    }
}

/// A noun for a room type as the agent's captions name it: the usual noun two times in three,
/// else one of the captions' other nouns.
pub fn caption_noun(label: RegionLabel, rng: &mut ChaCha8Rng) -> &'static str {
    let ns = nouns(label);
    pick_noun(ns.usual, ns.caption, 2.0 / 3.0, rng)
}

fn pick_noun(
    usual: &'static str,
    others: &[&'static str],
    p_usual: f64,
    rng: &mut ChaCha8Rng,
) -> &'static str {
    if others.is_empty() || rng.random_bool(p_usual) {
        usual
    } else {
        others.choose(rng).copied().unwrap_or(usual)
    }
}

/// A room type's vague phrases, per family (training, evaluation).
fn vague_phrases(label: RegionLabel) -> (&'static [&'static str], &'static [&'static str]) {
    use RegionLabel::*;
    match label {
        Bathroom => (
            &[
                "somewhere to wash up",
                "a place to freshen up",
                "where I can have a bath",
                "somewhere to take a bath",
                "where you clean your teeth",
                "a place to shower",
            ],
            &["where I can take a shower", "somewhere to clean up"],
        ),
        Bedroom => (
            &[
                "somewhere to sleep",
                "a place to rest",
                "where I sleep",
                "a place to nap",
                "a room to lie down in",
                "a room for sleeping",
                "where I can go to bed",
            ],
            &["where I can lie down", "somewhere to take a nap"],
        ),
        DiningRoom => (
            &[
                "somewhere to eat",
                "where we eat meals",
                "a place to have dinner",
            ],
            &["where we have dinner"],
        ),
        Kitchen => (
            &[
                "where the cooking happens",
                "somewhere to cook",
                "where food is made",
                "a place to make a snack",
                "somewhere to get something to eat",
            ],
            &["where I can get a snack", "where meals are made"],
        ),
        LivingRoom | FamilyRoom | Lounge => (
            &[
                "a place to sit and relax",
                "a place to unwind",
                "somewhere comfortable to sit",
                "where we sit together",
            ],
            &["somewhere to unwind"],
        ),
        Office | Library => (
            &[
                "a place to work",
                "somewhere to read a book",
                "a quiet place to study",
            ],
            &["somewhere quiet to read"],
        ),
        Hallway | Entryway => (
            &["the way through", "a passage between rooms", "the way in"],
            &["the passage"],
        ),
        Toilet => (
            &[
                "where the toilet is",
                "a little room with a toilet",
                "somewhere to use the toilet",
            ],
            &["the little room"],
        ),
        LaundryRoom => (
            &[
                "where the washing machine is",
                "somewhere to do the washing",
                "where the laundry gets done",
            ],
            &["where I can do laundry"],
        ),
        TvRoom => (
            &[
                "somewhere to watch tv",
                "a place to watch a film",
                "where we see movies",
            ],
            &["where I can see a film"],
        ),
        Workout => (
            &[
                "somewhere to exercise",
                "a place to work out",
                "where I train",
            ],
            &["where I can work out"],
        ),
        Porch | Balcony | Outdoor => (
            &[
                "somewhere outside",
                "a place to get some fresh air",
                "a spot in the sun",
            ],
            &["a spot for fresh air"],
        ),
        Closet | Junk | UtilityRoom => (
            &[
                "the storage space",
                "where we keep things",
                "where the tools are kept",
            ],
            &["where things are kept"],
        ),
        _ => (&[], &[]),
    }
}

/// A vague phrase for a room type in one family ("somewhere to sleep"), or `None` for types
/// without one.
pub fn vague_phrase(
    label: RegionLabel,
    wording: Wording,
    rng: &mut ChaCha8Rng,
) -> Option<&'static str> {
    let (training, evaluation) = vague_phrases(label);
    let phrases = match wording {
        Wording::Training => training,
        Wording::Evaluation => evaluation,
    };
    phrases.choose(rng).copied()
}

/// The other common names of an object of the generator ("fridge" for "refrigerator"), which
/// the training family uses now and then; the evaluation family says the generator's name.
pub fn object_synonyms(name: &str) -> &'static [&'static str] {
    match name {
        "sofa" => &["couch", "settee"],
        "armchair" => &["easy chair"],
        "refrigerator" => &["fridge"],
        "tv" => &["television", "tv set"],
        "potted plant" => &["houseplant", "plant"],
        "picture" => &["painting", "framed picture"],
        "nightstand" => &["bedside table"],
        "wardrobe" => &["armoire"],
        "bathtub" => &["tub"],
        "washing machine" => &["washer"],
        "dryer" => &["tumble dryer"],
        "computer monitor" => &["monitor", "screen"],
        "table lamp" => &["lamp"],
        "floor lamp" => &["standing lamp"],
        "bar stool" => &["stool"],
        "stove" => &["cooker", "oven"],
        "microwave" => &["microwave oven"],
        "coffee table" => &["low table"],
        "chest of drawers" => &["drawers"],
        "bookshelf" => &["bookcase"],
        "curtain" => &["drapes"],
        "grill" => &["barbecue"],
        "treadmill" => &["running machine"],
        "exercise bike" => &["stationary bike"],
        "pool table" => &["billiard table"],
        "side table" => &["end table"],
        "office chair" => &["desk chair"],
        "boxes" => &["cardboard boxes"],
        "water heater" => &["boiler"],
        _ => &[],
    }
}

/// A name for an object in one family: the training family says one of its other names
/// (`object_synonyms`) one time in five, when it has any; the evaluation family always says
/// the generator's name, and draws nothing from `rng`.
pub fn object_name<'a>(name: &'a str, wording: Wording, rng: &mut ChaCha8Rng) -> &'a str {
    let others = object_synonyms(name);
    if wording == Wording::Training && !others.is_empty() && rng.random_bool(0.2) {
        others.choose(rng).copied().unwrap_or(name)
    } else {
        name
    }
}

/// The words of every noun and vague phrase of one family (lowercase, split at spaces and
/// hyphens), for the tests that state what the families share.
#[cfg(test)]
pub(crate) fn family_words(wording: Wording) -> std::collections::BTreeSet<String> {
    let mut words = std::collections::BTreeSet::new();
    for &l in RegionLabel::ALL {
        let (vt, ve) = vague_phrases(l);
        let phrases = match wording {
            Wording::Training => vt,
            Wording::Evaluation => ve,
        };
        for t in family_nouns(l, wording).iter().chain(phrases) {
            words.extend(split_words(t));
        }
    }
    words
}

/// A text's words, lowercase, split at spaces and hyphens.
#[cfg(test)]
pub(crate) fn split_words(text: &str) -> Vec<String> {
    text.split(|c: char| c.is_whitespace() || c == '-' || c == ',' || c == ':')
        .filter(|w| !w.is_empty())
        .map(str::to_lowercase)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn every_label_has_a_noun() {
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        for &l in RegionLabel::ALL {
            for w in Wording::ALL {
                assert!(!room_noun(l, w, &mut rng).is_empty());
            }
            assert!(!caption_noun(l, &mut rng).is_empty());
        }
        for w in Wording::ALL {
            assert!(vague_phrase(RegionLabel::Bedroom, w, &mut rng).is_some());
            assert!(vague_phrase(RegionLabel::Classroom, w, &mut rng).is_none());
        }
    }

    /// The contract between the families: the training family knows every evaluation noun
    /// but the held-out ones and every word of the evaluation phrases, never says a held-out
    /// noun's words, and shares no vague phrase; a noun names one room type only.
    #[test]
    fn the_families_share_their_words_but_no_phrase_and_no_held_out_noun() {
        let training_words = family_words(Wording::Training);
        let held_out_words: Vec<String> = HELD_OUT_NOUNS
            .iter()
            .flat_map(|(_, h)| split_words(h))
            .filter(|w| w != "room")
            .collect();
        for &l in RegionLabel::ALL {
            let training = family_nouns(l, Wording::Training);
            let evaluation = family_nouns(l, Wording::Evaluation);
            for e in &evaluation {
                assert_eq!(
                    training.contains(e),
                    !held_out(e),
                    "{l:?}: {e} must be a training noun exactly when it is not held out"
                );
            }
            // The agent's captions and the person's nouns are training nouns too.
            for c in room_nouns(l) {
                assert!(training.contains(&c) || held_out(c), "{l:?}: {c}");
            }
            let (vt, ve) = vague_phrases(l);
            for p in ve {
                assert!(!vt.contains(p), "{l:?}: {p} in both families");
                for w in split_words(p) {
                    assert!(training_words.contains(&w), "{l:?}: {w} of {p:?}");
                }
            }
            // A noun of one label is not a noun of another (the person could not tell them
            // apart), in either family.
            for &m in RegionLabel::ALL {
                if m == l || nouns(m).usual == nouns(l).usual {
                    continue;
                }
                for w in Wording::ALL {
                    let other = family_nouns(m, w);
                    for x in family_nouns(l, w) {
                        assert!(!other.contains(&x), "{x}: {l:?} and {m:?}");
                    }
                }
            }
        }
        for w in &held_out_words {
            assert!(
                !training_words.contains(w),
                "{w}: a held-out word is said in training"
            );
        }
        for &(l, h) in HELD_OUT_NOUNS {
            assert!(family_nouns(l, Wording::Evaluation).contains(&h), "{h}");
            for s in ["sofa", "refrigerator", "tv", "picture", "stove"] {
                for x in object_synonyms(s) {
                    assert!(!split_words(x).iter().any(|w| held_out_words.contains(w)));
                }
            }
        }
    }

    #[test]
    fn the_evaluation_family_draws_its_nouns_as_it_always_has() {
        // The evaluation family's draw (usual noun two times in three, else one of its own)
        // must not change when the training family grows: the experiment's texts depend on it.
        let mut a = ChaCha8Rng::seed_from_u64(4);
        let mut b = ChaCha8Rng::seed_from_u64(4);
        for _ in 0..200 {
            let x = room_noun(RegionLabel::Bedroom, Wording::Evaluation, &mut a);
            let y = if b.random_bool(2.0 / 3.0) {
                "bedroom"
            } else {
                ["guest room"].choose(&mut b).copied().unwrap()
            };
            assert_eq!(x, y);
        }
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        assert_eq!(
            object_name("refrigerator", Wording::Evaluation, &mut rng),
            "refrigerator"
        );
        let names: std::collections::BTreeSet<&str> = (0..200)
            .map(|_| object_name("refrigerator", Wording::Training, &mut rng))
            .collect();
        assert_eq!(names.len(), 2, "{names:?}");
    }
}
