//! The agent's perception measured against the annotations: what the agent's map of a floor
//! holds (its rooms' areas and doors, never their labels or objects), and how often each kind
//! of word the agent says of a room (its type, an object, an object's colour or material) is
//! true of that room.

use std::collections::BTreeMap;

use agent::perceive::{FloorPercept, RoomGeometry};
use scenes::Floor;
use serde::{Deserialize, Serialize};

use crate::describe::{RoomFacts, room_nouns};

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

/// The agent's words of a set of floors, by kind, checked against the annotations.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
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
    for (room, seen) in facts.iter().zip(&percept.rooms) {
        t.rooms += 1;
        if let Some(ty) = seen.top_type() {
            t.room_type.add(room_nouns(room.label).contains(&ty.word));
        }
        let has = |word: &str| room.objects.iter().any(|f| f.name == word);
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
                .filter(|f| f.name == o.object.word)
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
