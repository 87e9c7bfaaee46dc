//! The agent's perception measured against the annotations: what the agent's map of a floor
//! holds (its rooms' areas and doors, never their labels or objects), and how often each kind
//! of word the agent says of a room (its type, an object, an object's colour or material) is
//! true of that room.

use std::collections::BTreeMap;

use agent::perceive::{FloorPercept, RoomGeometry};
use scenes::Floor;
use serde::{Deserialize, Serialize};

use crate::describe::{RoomFacts, room_nouns};
use crate::person::names_object;

/// The agent's map of `floor`, one entry per region in floor order: each room's floor area
/// (from its footprint) and the rooms it shares a door with (from the portals). Geometry only:
/// no label, object or attribute reaches the agent through it.
pub fn agent_map(floor: &Floor) -> Vec<RoomGeometry> {
    let doors = floor.door_graph();
    let position: BTreeMap<usize, usize> = floor
        .regions
        .iter()
        .enumerate()
        .map(|(i, r)| (r.index, i))
        .collect();
    floor
        .regions
        .iter()
        .map(|r| {
            let mut neighbours: Vec<usize> = doors
                .neighbours
                .get(&r.index)
                .map(|v| {
                    v.iter()
                        .filter(|&&(n, _)| n != r.index)
                        .filter_map(|(n, _)| position.get(n).copied())
                        .collect()
                })
                .unwrap_or_default();
            neighbours.sort_unstable();
            neighbours.dedup();
            RoomGeometry {
                area_m2: r.area_m2(),
                neighbours,
            }
        })
        .collect()
}

/// How many words of one kind the agent said, and how many were true.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct WordTally {
    /// Words said.
    pub said: usize,
    /// Words true of their room.
    pub true_: usize,
}

impl WordTally {
    fn add(&mut self, truth: bool) {
        self.said += 1;
        self.true_ += usize::from(truth);
    }

    /// The share of words said that were true (NaN when none were said).
    pub fn precision(&self) -> f64 {
        if self.said == 0 {
            f64::NAN
        } else {
            self.true_ as f64 / self.said as f64
        }
    }

    /// Adds another tally.
    pub fn merge(&mut self, other: &WordTally) {
        self.said += other.said;
        self.true_ += other.true_;
    }
}

/// The sharpnesses at which [`PerceptionTally::type_nll`] scores the agent's type
/// probabilities: each raises them to that power and renormalises (the same as multiplying the
/// similarities the softmax is taken of), so the best one on the calibration floors is the
/// factor by which [`agent::perceive::PerceptionConfig::type_sharpness`] should change.
pub const TYPE_SHARPNESS_GRID: [f64; 9] = [0.5, 0.75, 1.0, 1.25, 1.5, 2.0, 2.5, 3.0, 4.0];

/// The agent's words of a set of floors, by kind, checked against the annotations.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PerceptionTally {
    /// Rooms read.
    pub rooms: usize,
    /// The likeliest type of each room.
    pub room_type: WordTally,
    /// Each object the agent names.
    pub object: WordTally,
    /// Every object phrase the agent keeps (named or glimpsed), by its rank on the view.
    pub object_by_rank: [WordTally; 8],
    /// The colour of each object the agent sees that the room does have.
    pub colour: WordTally,
    /// The material of each object the agent sees that the room does have (rooms whose objects
    /// carry a material).
    pub material: WordTally,
    /// The sum over rooms of the agent's probability for its likeliest type (its confidence),
    /// to set beside how often that type is true ([`PerceptionTally::room_type`]).
    #[serde(default)]
    pub type_confidence_sum: f64,
    /// The negative log-likelihood (nats, summed over rooms whose type the vocabulary names) of
    /// the room's true type under the agent's type probabilities sharpened by each factor of
    /// [`TYPE_SHARPNESS_GRID`]: the lowest says how sure the agent should be of its types.
    #[serde(default)]
    pub type_nll: [f64; 9],
    /// The rooms scored in [`PerceptionTally::type_nll`].
    #[serde(default)]
    pub type_rooms: usize,
    /// Objects the agent did not rank on a room's view that it names in another room of the
    /// floor it reads as of the same type: whether the room has one all the same. These are
    /// the objects the dialogue asks about (those of the rooms the person may mean), so this
    /// share, not the share over every object of the vocabulary, is how likely a room is to
    /// have an object the agent did not see in it.
    #[serde(default)]
    pub unseen_plausible: WordTally,
    /// The agent's type confusion, in soft counts over the vocabulary's room types (in
    /// [`agent::perceive::ROOM_TYPES`] order): `type_true[t][w]` sums, over rooms, the agent's
    /// probability that the room is of type `t` when the type word `w` is true of it (a noun a
    /// person calls it by); with [`PerceptionTally::type_mass`] it gives how often each word is
    /// true of a room the agent reads as each type ([`agent::perceive::TYPE_TRUE`]).
    #[serde(default)]
    pub type_true: Vec<Vec<f64>>,
    /// `type_mass[t]` sums, over rooms, the agent's probability that the room is of type `t`.
    #[serde(default)]
    pub type_mass: Vec<f64>,
}

impl PerceptionTally {
    /// Adds another tally.
    pub fn merge(&mut self, other: &PerceptionTally) {
        self.rooms += other.rooms;
        self.room_type.merge(&other.room_type);
        self.object.merge(&other.object);
        for (a, b) in self.object_by_rank.iter_mut().zip(&other.object_by_rank) {
            a.merge(b);
        }
        self.colour.merge(&other.colour);
        self.material.merge(&other.material);
        self.type_confidence_sum += other.type_confidence_sum;
        for (a, b) in self.type_nll.iter_mut().zip(&other.type_nll) {
            *a += b;
        }
        self.type_rooms += other.type_rooms;
        self.unseen_plausible.merge(&other.unseen_plausible);
        add_rows(&mut self.type_true, &other.type_true);
        add_row(&mut self.type_mass, &other.type_mass);
    }

    /// The sharpness of [`TYPE_SHARPNESS_GRID`] under which the true types are likeliest
    /// (`None` with no room scored).
    pub fn best_type_sharpness(&self) -> Option<f64> {
        if self.type_rooms == 0 {
            return None;
        }
        let mut best = 0;
        for (i, nll) in self.type_nll.iter().enumerate() {
            if *nll < self.type_nll[best] {
                best = i;
            }
        }
        Some(TYPE_SHARPNESS_GRID[best])
    }
}

/// Adds `other` to `row` element by element, growing `row` to fit.
fn add_row(row: &mut Vec<f64>, other: &[f64]) {
    if row.len() < other.len() {
        row.resize(other.len(), 0.0);
    }
    for (a, b) in row.iter_mut().zip(other) {
        *a += b;
    }
}

fn add_rows(rows: &mut Vec<Vec<f64>>, other: &[Vec<f64>]) {
    if rows.len() < other.len() {
        rows.resize(other.len(), Vec::new());
    }
    for (a, b) in rows.iter_mut().zip(other) {
        add_row(a, b);
    }
}

fn words(text: &str) -> impl Iterator<Item = &str> {
    text.split(|c: char| !(c.is_alphanumeric() || c == '-'))
        .filter(|w| !w.is_empty())
}

/// Checks what the agent made of every room of a floor (`percept`, in floor order) against the
/// annotations of its rooms (`facts`, in the same order).
pub fn tally(facts: &[RoomFacts], percept: &FloorPercept) -> PerceptionTally {
    let mut t = PerceptionTally::default();
    for (i, (room, seen)) in facts.iter().zip(&percept.rooms).enumerate() {
        let kind = seen.top_type().map(|s| s.word);
        let ranked: Vec<&str> = seen
            .objects
            .iter()
            .map(|o| o.object.word)
            .chain(seen.glimpsed.iter().map(|g| g.word))
            .collect();
        let mut plausible: Vec<&str> = percept
            .rooms
            .iter()
            .enumerate()
            .filter(|&(j, other)| j != i && other.top_type().map(|s| s.word) == kind)
            .flat_map(|(_, other)| other.objects.iter().map(|o| o.object.word))
            .filter(|w| !ranked.contains(w))
            .collect();
        plausible.sort_unstable();
        plausible.dedup();
        for word in plausible {
            t.unseen_plausible
                .add(room.objects.iter().any(|f| f.name == word));
        }
    }
    for (room, seen) in facts.iter().zip(&percept.rooms) {
        t.rooms += 1;
        let nouns = room_nouns(room.label);
        if let Some(ty) = seen.top_type() {
            t.room_type.add(nouns.contains(&ty.word));
            t.type_confidence_sum += ty.confidence;
        }
        {
            use agent::perceive::ROOM_TYPES;
            let n = ROOM_TYPES.len();
            if t.type_true.len() != n {
                t.type_true = vec![vec![0.0; n]; n];
                t.type_mass = vec![0.0; n];
            }
            for s in &seen.types {
                let Some(ti) = ROOM_TYPES.iter().position(|w| *w == s.word) else {
                    continue;
                };
                t.type_mass[ti] += s.confidence;
                for (wi, w) in ROOM_TYPES.iter().enumerate() {
                    if nouns.contains(w) {
                        t.type_true[ti][wi] += s.confidence;
                    }
                }
            }
        }
        if seen.types.iter().any(|s| nouns.contains(&s.word)) {
            t.type_rooms += 1;
            for (nll, &k) in t.type_nll.iter_mut().zip(&TYPE_SHARPNESS_GRID) {
                let powered = |s: &agent::perceive::Seen| s.confidence.max(1e-300).powf(k);
                let z: f64 = seen.types.iter().map(powered).sum();
                let true_: f64 = seen
                    .types
                    .iter()
                    .filter(|s| nouns.contains(&s.word))
                    .map(powered)
                    .sum();
                *nll -= (true_ / z).max(1e-12).ln();
            }
        }
        // An object word is true of the room as the person takes it: of an object it names, by its
        // whole name or its head ("bench" of a sauna bench).
        let has = |word: &str| room.objects.iter().any(|f| names_object(word, &f.name));
        let kept = seen.objects.iter().map(|o| o.object.word);
        for (rank, word) in kept.chain(seen.glimpsed.iter().map(|g| g.word)).enumerate() {
            if let Some(r) = t.object_by_rank.get_mut(rank) {
                r.add(has(word));
            }
        }
        for o in &seen.objects {
            let same: Vec<_> = room
                .objects
                .iter()
                .filter(|f| names_object(o.object.word, &f.name))
                .collect();
            t.object.add(!same.is_empty());
            if same.is_empty() {
                continue;
            }
            if same.iter().any(|f| f.attributes.colour.is_some()) {
                t.colour.add(same.iter().any(|f| {
                    f.attributes
                        .colour
                        .as_deref()
                        .is_some_and(|c| words(c).any(|w| w == o.colour.word))
                }));
            }
            if same.iter().any(|f| f.attributes.material.is_some()) {
                t.material.add(
                    same.iter()
                        .any(|f| f.attributes.material.as_deref() == Some(o.material.word)),
                );
            }
        }
    }
    t
}
