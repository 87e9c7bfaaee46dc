//! Room retrieval figures of a scorer: for each description, where its room ranks among the
//! rooms of its floor (top-1, top-3, the top room's type) beside the chance level.

use serde::Serialize;

/// The position of room `target` when `rooms` are ordered by `probs`, most likely first (ties
/// keep the floor's order); `rooms.len()` when `target` is not among them.
pub fn rank_of(probs: &[f32], rooms: &[usize], target: usize) -> usize {
    let order = ranking(probs);
    order
        .iter()
        .position(|&i| rooms.get(i) == Some(&target))
        .unwrap_or(rooms.len())
}

/// The room positions ordered by `probs`, most likely first; ties keep the floor's order.
pub fn ranking(probs: &[f32]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..probs.len()).collect();
    order.sort_by(|&a, &b| probs[b].total_cmp(&probs[a]));
    order
}

/// Retrieval figures of one set of queries (one setting).
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct RetrievalMetrics {
    /// Queries counted.
    pub queries: usize,
    /// Share of queries whose room ranks first.
    pub top1: f64,
    /// Share of queries whose room ranks in the first three.
    pub top3: f64,
    /// Share of queries whose top room has the intended room's type.
    pub room_type: f64,
    /// The top-1 share of a uniform guess (the mean of 1 / rooms).
    pub chance: f64,
}

impl RetrievalMetrics {
    /// Counts one query: the scorer's `probs` over a floor's `rooms` (region indices), whose
    /// types are `label_of(region)`, for the intended region `target`.
    pub fn add<L: PartialEq>(
        &mut self,
        probs: &[f32],
        rooms: &[usize],
        target: usize,
        label_of: impl Fn(usize) -> Option<L>,
    ) {
        let k = rooms.len();
        let order = ranking(probs);
        let rank = order
            .iter()
            .position(|&i| rooms.get(i) == Some(&target))
            .unwrap_or(k);
        self.queries += 1;
        self.top1 += f64::from(u8::from(rank == 0));
        self.top3 += f64::from(u8::from(rank < 3));
        let top_label = order
            .first()
            .and_then(|&i| rooms.get(i))
            .and_then(|&r| label_of(r));
        self.room_type += f64::from(u8::from(top_label == label_of(target)));
        self.chance += 1.0 / k.max(1) as f64;
    }

    /// The sums turned into shares (call once, after the last [`RetrievalMetrics::add`]).
    pub fn finish(&mut self) {
        let n = self.queries.max(1) as f64;
        self.top1 /= n;
        self.top3 /= n;
        self.room_type /= n;
        self.chance /= n;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranks_and_shares() {
        let rooms = [4, 7, 9];
        let probs = [0.2, 0.5, 0.3];
        assert_eq!(rank_of(&probs, &rooms, 7), 0);
        assert_eq!(rank_of(&probs, &rooms, 4), 2);
        assert_eq!(rank_of(&probs, &rooms, 5), 3);
        let labels = |r: usize| Some(if r == 4 { "b" } else { "k" });
        let mut m = RetrievalMetrics::default();
        m.add(&probs, &rooms, 7, labels);
        m.add(&probs, &rooms, 4, labels);
        m.finish();
        assert_eq!(m.queries, 2);
        assert_eq!(m.top1, 0.5);
        assert_eq!(m.top3, 1.0);
        assert_eq!(m.room_type, 0.5);
        assert!((m.chance - 1.0 / 3.0).abs() < 1e-12);
    }
}
