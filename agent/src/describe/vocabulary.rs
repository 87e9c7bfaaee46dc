//! The words a person uses for room types, and vague phrases for the ambiguous setting.

use rand::seq::IndexedRandom;
use rand_chacha::ChaCha8Rng;
use scenes::RegionLabel;

/// The nouns people use for a room type; the first is the usual one (repeats weight the
/// choice of [`room_noun`]).
pub fn room_nouns(label: RegionLabel) -> &'static [&'static str] {
    use RegionLabel::*;
    match label {
        Bathroom => &["bathroom", "bathroom", "washroom"],
        Bedroom => &["bedroom", "bedroom", "bedroom", "sleeping room"],
        Closet => &["closet", "closet", "walk-in closet"],
        DiningRoom => &["dining room"],
        Entryway => &["entryway", "foyer", "entrance hall", "lobby"],
        FamilyRoom => &["family room"],
        Garage => &["garage"],
        Hallway => &["hallway", "hallway", "corridor"],
        Library => &["library", "reading room"],
        LaundryRoom => &["laundry room", "laundry room", "mudroom"],
        Kitchen => &["kitchen"],
        LivingRoom => &["living room", "living room", "sitting room"],
        MeetingRoom => &["meeting room", "conference room"],
        Lounge => &["lounge"],
        Office => &["office", "office", "study"],
        Porch => &["porch", "terrace", "deck"],
        RecRoom => &["game room", "rec room", "playroom"],
        Stairs => &["stairs", "staircase"],
        Toilet => &["toilet", "restroom", "powder room"],
        UtilityRoom => &["utility room", "tool room"],
        TvRoom => &["tv room", "media room"],
        Workout => &["gym", "workout room", "exercise room"],
        Outdoor => &["outdoor area", "yard"],
        Balcony => &["balcony"],
        OtherRoom => &["room", "spare room"],
        Bar => &["bar"],
        Classroom => &["classroom"],
        DiningBooth => &["dining booth", "breakfast nook"],
        Spa => &["spa", "sauna"],
        Junk => &["storage room", "junk room"],
        NoLabel => &["room"],
    }
}

/// A noun for a room type, chosen by `rng` among the ones people use ("bedroom", "study").
pub fn room_noun(label: RegionLabel, rng: &mut ChaCha8Rng) -> &'static str {
    room_nouns(label).choose(rng).copied().unwrap_or("room")
}

/// A vague phrase for a room type ("somewhere to sleep"), or `None` for types without one.
pub fn vague_phrase(label: RegionLabel, rng: &mut ChaCha8Rng) -> Option<&'static str> {
    use RegionLabel::*;
    let phrases: &[&str] = match label {
        Bathroom => &[
            "somewhere to wash up",
            "a place to freshen up",
            "where I can take a shower",
        ],
        Bedroom => &[
            "somewhere to sleep",
            "a place to rest",
            "where I can lie down",
        ],
        DiningRoom => &["somewhere to eat", "where we have dinner"],
        Kitchen => &[
            "where the cooking happens",
            "somewhere to cook",
            "where I can get a snack",
        ],
        LivingRoom | FamilyRoom | Lounge => &["a place to sit and relax", "somewhere to relax"],
        Office | Library => &["a place to work", "somewhere quiet to read"],
        Hallway | Entryway => &["the way through", "the passage"],
        Toilet => &["where the toilet is", "the little room"],
        LaundryRoom => &["where the washing machine is", "where I can do laundry"],
        TvRoom => &["somewhere to watch tv"],
        Workout => &["somewhere to exercise"],
        Porch | Balcony | Outdoor => &["somewhere outside", "a spot for fresh air"],
        Closet | Junk | UtilityRoom => &["the storage space", "where things are kept"],
        _ => &[],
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
            assert!(!room_noun(l, &mut rng).is_empty());
        }
        assert!(vague_phrase(RegionLabel::Bedroom, &mut rng).is_some());
        assert!(vague_phrase(RegionLabel::Classroom, &mut rng).is_none());
    }
}
