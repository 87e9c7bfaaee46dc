//! The words a person uses for room types, and vague phrases for the ambiguous setting, in two
//! families: the [`Wording::Training`] family that the bundled model's training texts use and the
//! [`Wording::Evaluation`] family that the experiment's people speak. The usual noun of a room
//! type ("bedroom") is in both, since it is what the type is called; every other noun and every
//! vague phrase belongs to one family only.

use rand::Rng;
use rand::seq::IndexedRandom;
use rand_chacha::ChaCha8Rng;
use scenes::RegionLabel;

use super::Wording;

/// A room type's usual noun, and the other nouns of each family (training, evaluation).
fn nouns(
    label: RegionLabel,
) -> (
    &'static str,
    &'static [&'static str],
    &'static [&'static str],
) {
    use RegionLabel::*;
    match label {
        Bathroom => ("bathroom", &["washroom"], &["shower room"]),
        Bedroom => ("bedroom", &["sleeping room"], &["guest room"]),
        Closet => ("closet", &["walk-in closet"], &["dressing room"]),
        DiningRoom => ("dining room", &["eating area"], &["dining area"]),
        Entryway => ("entryway", &["foyer", "lobby"], &["entrance hall"]),
        FamilyRoom => ("family room", &["den"], &[]),
        Garage => ("garage", &[], &["carport"]),
        Hallway => ("hallway", &["corridor"], &["hall"]),
        Library => ("library", &["book room"], &["reading room"]),
        LaundryRoom => ("laundry room", &["mudroom"], &["laundry"]),
        Kitchen => ("kitchen", &[], &["kitchenette"]),
        LivingRoom => ("living room", &["sitting room"], &["front room"]),
        MeetingRoom => ("meeting room", &["boardroom"], &["conference room"]),
        Lounge => ("lounge", &[], &["lounge area"]),
        Office => ("office", &["study"], &["workroom"]),
        Porch => ("porch", &["terrace"], &["deck"]),
        RecRoom => ("game room", &["rec room"], &["playroom"]),
        Stairs => ("stairs", &["stairway"], &["staircase"]),
        Toilet => ("toilet", &["restroom"], &["powder room"]),
        UtilityRoom => ("utility room", &["tool room"], &["maintenance room"]),
        TvRoom => ("tv room", &["television room"], &["media room"]),
        Workout => ("gym", &["workout room"], &["exercise room"]),
        Outdoor => ("outdoor area", &["yard"], &["garden"]),
        Balcony => ("balcony", &[], &[]),
        OtherRoom => ("room", &["extra room"], &["spare room"]),
        Bar => ("bar", &[], &[]),
        Classroom => ("classroom", &[], &[]),
        DiningBooth => ("dining booth", &["booth"], &["breakfast nook"]),
        Spa => ("spa", &["sauna"], &["steam room"]),
        Junk => ("storage room", &["junk room"], &["box room"]),
        NoLabel => ("room", &[], &[]),
    }
}

/// Every noun people use for a room type, of both families; the first is the usual one.
pub fn room_nouns(label: RegionLabel) -> Vec<&'static str> {
    let (usual, training, evaluation) = nouns(label);
    let mut out = vec![usual];
    out.extend_from_slice(training);
    out.extend_from_slice(evaluation);
    out
}

/// A noun for a room type in one family, chosen by `rng`: the usual noun two times in three,
/// else one of the family's other nouns.
pub fn room_noun(label: RegionLabel, wording: Wording, rng: &mut ChaCha8Rng) -> &'static str {
    let (usual, training, evaluation) = nouns(label);
    let others = match wording {
        Wording::Training => training,
        Wording::Evaluation => evaluation,
    };
    if others.is_empty() || rng.random_bool(2.0 / 3.0) {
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
            &["somewhere to wash up", "a place to freshen up"],
            &["where I can take a shower", "somewhere to clean up"],
        ),
        Bedroom => (
            &["somewhere to sleep", "a place to rest"],
            &["where I can lie down", "somewhere to take a nap"],
        ),
        DiningRoom => (&["somewhere to eat"], &["where we have dinner"]),
        Kitchen => (
            &["where the cooking happens", "somewhere to cook"],
            &["where I can get a snack", "where meals are made"],
        ),
        LivingRoom | FamilyRoom | Lounge => {
            (&["a place to sit and relax"], &["somewhere to unwind"])
        }
        Office | Library => (&["a place to work"], &["somewhere quiet to read"]),
        Hallway | Entryway => (&["the way through"], &["the passage"]),
        Toilet => (&["where the toilet is"], &["the little room"]),
        LaundryRoom => (
            &["where the washing machine is"],
            &["where I can do laundry"],
        ),
        TvRoom => (&["somewhere to watch tv"], &["where I can see a film"]),
        Workout => (&["somewhere to exercise"], &["where I can work out"]),
        Porch | Balcony | Outdoor => (&["somewhere outside"], &["a spot for fresh air"]),
        Closet | Junk | UtilityRoom => (&["the storage space"], &["where things are kept"]),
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
        }
        for w in Wording::ALL {
            assert!(vague_phrase(RegionLabel::Bedroom, w, &mut rng).is_some());
            assert!(vague_phrase(RegionLabel::Classroom, w, &mut rng).is_none());
        }
    }

    #[test]
    fn the_families_share_only_the_usual_noun() {
        for &l in RegionLabel::ALL {
            let (usual, training, evaluation) = nouns(l);
            for t in training {
                assert!(!evaluation.contains(t), "{l:?}: {t} in both families");
                assert_ne!(*t, usual);
            }
            let (vt, ve) = vague_phrases(l);
            for p in vt {
                assert!(!ve.contains(p), "{l:?}: {p} in both families");
            }
            // A noun of one label is not a noun of another (the person could not tell them apart).
            for &m in RegionLabel::ALL {
                if m != l && nouns(m).0 != usual {
                    for n in room_nouns(l).iter().skip(1) {
                        assert!(!room_nouns(m).contains(n), "{n}: {l:?} and {m:?}");
                    }
                }
            }
        }
    }
}
