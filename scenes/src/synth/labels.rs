//! The mix of region labels on synthetic floors and the size of each room type.
//!
//! The mix follows the region statistics of Matterport3D's 90 houses (its paper's region-type
//! histogram): bathrooms, bedrooms, hallways, closets and "other room" make up more than half
//! of all regions; kitchens, living rooms, dining rooms, offices, stairs, entryways, family
//! rooms, laundry rooms, toilets, porches, tv rooms, utility rooms and garages follow; the rest
//! are rare. Approximate shares, percent of all regions:
//!
//! | label | code | share % | | label | code | share % |
//! | --- | --- | ---: | --- | --- | --- | ---: |
//! | bathroom | a | 14.5 | | tv room | v | 2.0 |
//! | bedroom | b | 10.5 | | utility room | u | 2.0 |
//! | hallway | h | 12.0 | | garage | g | 1.5 |
//! | closet | c | 8.5 | | lounge | n | 1.5 |
//! | other room | z | 7.0 | | outdoor | x | 1.0 |
//! | kitchen | k | 4.0 | | balcony | y | 1.0 |
//! | living room | l | 4.0 | | rec/game room | r | 1.0 |
//! | dining room | d | 3.5 | | workout/gym | w | 1.0 |
//! | office | o | 3.5 | | library | i | 0.7 |
//! | stairs | s | 3.5 | | junk | Z | 0.7 |
//! | entryway/foyer | e | 3.1 | | meeting room | m | 0.5 |
//! | family room | f | 3.0 | | bar | B | 0.5 |
//! | laundry/mudroom | j | 3.0 | | spa/sauna | S | 0.5 |
//! | toilet | t | 3.0 | | dining booth | D | 0.3 |
//! | porch/terrace | p | 2.5 | | classroom | C | 0.2 |
//!
//! Hallways and stairs are not drawn from the mix: hallways are the corridors the floor plan
//! needs (about one region in eight), and every level of a multi-level house has one stairs
//! region. The other labels are drawn from the mix renormalised without them, with multipliers
//! by level in multi-level houses (kitchens, dining and living rooms, entryways, garages and
//! porches on the ground level; bedrooms and bathrooms upstairs).

use rand::Rng;

use super::geom::{pick_weighted, uniform};
use crate::taxonomy::RegionLabel;

/// Approximate share of each region label among Matterport3D's regions, percent (see the
/// module documentation).
pub(crate) const LABEL_MIX: &[(RegionLabel, f64)] = &[
    (RegionLabel::Bathroom, 14.5),
    (RegionLabel::Bedroom, 10.5),
    (RegionLabel::Hallway, 12.0),
    (RegionLabel::Closet, 8.5),
    (RegionLabel::OtherRoom, 7.0),
    (RegionLabel::Kitchen, 4.0),
    (RegionLabel::LivingRoom, 4.0),
    (RegionLabel::DiningRoom, 3.5),
    (RegionLabel::Office, 3.5),
    (RegionLabel::Stairs, 3.5),
    (RegionLabel::Entryway, 3.1),
    (RegionLabel::FamilyRoom, 3.0),
    (RegionLabel::LaundryRoom, 3.0),
    (RegionLabel::Toilet, 3.0),
    (RegionLabel::Porch, 2.5),
    (RegionLabel::TvRoom, 2.0),
    (RegionLabel::UtilityRoom, 2.0),
    (RegionLabel::Garage, 1.5),
    (RegionLabel::Lounge, 1.5),
    (RegionLabel::Outdoor, 1.0),
    (RegionLabel::Balcony, 1.0),
    (RegionLabel::RecRoom, 1.0),
    (RegionLabel::Workout, 1.0),
    (RegionLabel::Library, 0.7),
    (RegionLabel::Junk, 0.7),
    (RegionLabel::MeetingRoom, 0.5),
    (RegionLabel::Bar, 0.5),
    (RegionLabel::Spa, 0.5),
    (RegionLabel::DiningBooth, 0.3),
    (RegionLabel::Classroom, 0.2),
];

/// How much more (or less) likely a label is on the ground level (`ground == true`) or on an
/// upper level of a multi-level house.
fn level_multiplier(label: RegionLabel, ground: bool) -> f64 {
    use RegionLabel as L;
    match (label, ground) {
        (L::Kitchen | L::DiningRoom | L::LivingRoom, true) => 1.8,
        (L::Kitchen | L::DiningRoom, false) => 0.3,
        (L::LivingRoom, false) => 0.5,
        (L::Entryway | L::Garage | L::Porch, true) => 2.0,
        (L::Entryway | L::Porch, false) => 0.3,
        (L::Garage, false) => 0.0,
        (L::FamilyRoom | L::LaundryRoom, true) => 1.3,
        (L::Bedroom, true) => 0.6,
        (L::Bedroom, false) => 1.4,
        (L::Bathroom | L::Closet, false) => 1.2,
        (L::Balcony, false) => 2.0,
        (L::Balcony, true) => 0.3,
        _ => 1.0,
    }
}

/// Draws the labels of `n` rooms of one level (no hallways, no stairs). A ground level of at
/// least 8 rooms gets a kitchen, and a level of at least 6 rooms a bathroom, as every house has.
pub(crate) fn sample_labels(
    rng: &mut impl Rng,
    n: usize,
    level: usize,
    levels: usize,
) -> Vec<RegionLabel> {
    let ground = level == 0;
    let candidates: Vec<(RegionLabel, f64)> = LABEL_MIX
        .iter()
        .filter(|(l, _)| !matches!(l, RegionLabel::Hallway | RegionLabel::Stairs))
        .map(|&(l, w)| {
            let m = if levels > 1 {
                level_multiplier(l, ground)
            } else {
                1.0
            };
            (l, w * m)
        })
        .collect();
    let weights: Vec<f64> = candidates.iter().map(|c| c.1).collect();
    let mut labels: Vec<RegionLabel> = (0..n)
        .filter_map(|_| pick_weighted(rng, &weights).map(|i| candidates[i].0))
        .collect();
    let ensure = |label: RegionLabel, min_rooms: usize, labels: &mut Vec<RegionLabel>| {
        if n >= min_rooms && !labels.contains(&label) {
            // Replace a room of the most common label, so the count stays `n`.
            if let Some(slot) = labels
                .iter()
                .position(|l| matches!(l, RegionLabel::OtherRoom | RegionLabel::Closet))
            {
                labels[slot] = label;
            } else if let Some(slot) = labels.last_mut() {
                *slot = label;
            }
        }
    };
    if ground {
        ensure(RegionLabel::Kitchen, 8, &mut labels);
    }
    ensure(RegionLabel::Bathroom, 6, &mut labels);
    labels
}

/// The size of a room type: its width along the corridor it opens on and the least depth.
#[derive(Debug, Clone, Copy)]
pub(crate) struct RoomSize {
    /// Width along the corridor, metres (lo, hi).
    pub width_m: (f64, f64),
    /// The least length of either side, metres.
    pub min_side_m: f64,
}

/// The size of each room type. Every room is at least 1.3 m on a side, so that a 0.9 m door
/// fits in any of its walls and a 0.64 x 1.1 m wheelchair can enter; rooms one lives in are at
/// least 2.4 m, enough for the chair to turn.
pub(crate) fn room_size(label: RegionLabel) -> RoomSize {
    use RegionLabel as L;
    let (lo, hi, min) = match label {
        L::Bedroom => (3.0, 4.8, 3.0),
        L::Bathroom => (1.9, 3.0, 1.9),
        L::Closet => (1.3, 2.2, 1.3),
        L::Kitchen => (3.0, 5.0, 3.0),
        L::LivingRoom => (4.0, 7.0, 3.6),
        L::DiningRoom => (3.0, 4.6, 3.0),
        L::Office => (2.6, 4.0, 2.6),
        L::Entryway => (2.0, 3.6, 2.0),
        L::FamilyRoom => (4.0, 6.5, 3.6),
        L::LaundryRoom => (1.8, 3.0, 1.8),
        L::Toilet => (1.3, 1.8, 1.3),
        L::TvRoom => (3.2, 5.0, 3.2),
        L::Porch => (3.0, 6.0, 2.4),
        L::UtilityRoom => (1.8, 3.0, 1.8),
        L::Garage => (3.2, 6.5, 3.2),
        L::RecRoom => (4.0, 6.0, 3.6),
        L::Workout => (3.0, 5.0, 3.0),
        L::Library => (3.0, 5.0, 3.0),
        L::MeetingRoom => (4.0, 7.0, 3.6),
        L::Lounge => (3.5, 6.0, 3.2),
        L::Outdoor => (3.0, 6.0, 3.0),
        L::Balcony => (2.5, 5.0, 1.5),
        L::OtherRoom => (2.0, 4.0, 2.0),
        L::Bar => (3.0, 5.0, 3.0),
        L::Classroom => (5.0, 8.0, 4.8),
        L::DiningBooth => (2.2, 3.2, 2.2),
        L::Spa => (2.4, 4.0, 2.2),
        L::Junk => (1.5, 3.0, 1.4),
        L::Stairs => (2.4, 3.0, 2.4),
        L::Hallway => (1.3, 2.0, 1.3),
        L::NoLabel => (2.0, 4.0, 2.0),
    };
    RoomSize {
        width_m: (lo, hi),
        min_side_m: min,
    }
}

/// A width for a room of this type, at least `min_w` (what its door needs).
pub(crate) fn sample_width(rng: &mut impl Rng, label: RegionLabel, min_w: f64) -> f64 {
    let s = room_size(label);
    uniform(rng, s.width_m.0, s.width_m.1).max(min_w)
}

/// Small rooms: the ones that may open off a short side hallway or sit behind a bigger room.
pub(crate) fn is_small(label: RegionLabel) -> bool {
    use RegionLabel as L;
    matches!(
        label,
        L::Bathroom | L::Closet | L::Toilet | L::LaundryRoom | L::UtilityRoom | L::Junk
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn mix_sums_to_one_hundred_and_covers_every_room_label() {
        let total: f64 = LABEL_MIX.iter().map(|m| m.1).sum();
        assert!((total - 100.0).abs() < 1e-9, "{total}");
        for &l in RegionLabel::ALL {
            let listed = LABEL_MIX.iter().any(|m| m.0 == l);
            assert_eq!(listed, l != RegionLabel::NoLabel, "{l:?}");
        }
    }

    #[test]
    fn sampled_labels_follow_the_mix() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let labels = sample_labels(&mut rng, 20_000, 0, 1);
        assert_eq!(labels.len(), 20_000);
        assert!(!labels.contains(&RegionLabel::Hallway));
        assert!(!labels.contains(&RegionLabel::Stairs));
        let share = |l| labels.iter().filter(|x| **x == l).count() as f64 / labels.len() as f64;
        // 14.5 % of all regions is 14.5 / 84.5 of the regions that are not hallways or stairs.
        assert!((share(RegionLabel::Bathroom) - 14.5 / 84.5).abs() < 0.01);
        assert!((share(RegionLabel::Bedroom) - 10.5 / 84.5).abs() < 0.01);
    }

    #[test]
    fn upper_levels_have_no_garage() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
        let labels = sample_labels(&mut rng, 5_000, 1, 2);
        assert!(!labels.contains(&RegionLabel::Garage));
    }

    #[test]
    fn every_room_fits_a_door() {
        for &l in RegionLabel::ALL {
            let s = room_size(l);
            assert!(s.min_side_m >= 1.3 || l == RegionLabel::Balcony, "{l:?}");
            assert!(s.width_m.0 >= s.min_side_m.min(s.width_m.0));
        }
    }
}
