//! The split of floors into training, calibration and test floors.
//!
//! One deterministic function shared by everything that needs to know which floors a step may
//! see: the dataset export that feeds model training (training floors only), the calibration of
//! the conformal predictor (calibration floors) and the experiment (test floors). A floor is in
//! exactly one part, and the assignment depends only on the set of floor ids and the seed, never
//! on the order in which the floors were listed.
//!
//! The rule: sort the ids, shuffle them with a `ChaCha8Rng` seeded with [`SplitConfig::seed`],
//! take the first [`SplitConfig::test_floors`] as the test split, the next
//! [`SplitConfig::calibration_floors`] as the calibration split, and the rest as training. When
//! the dataset is too small for those counts (fewer than `test + calibration + 1` floors), the
//! counts shrink in proportion, keeping at least one floor in every part once there are three.
//! The defaults follow the paper: 43 test floors (it reports 1504 rooms on them).

use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

pub use scenes::FloorId;

/// One of the three parts of a split.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SplitPart {
    /// Floors the vision-language model is trained on.
    Train,
    /// Floors the conformal predictor is calibrated on.
    Calibration,
    /// Floors the experiment reports on.
    Test,
}

impl SplitPart {
    /// The lowercase name used on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            SplitPart::Train => "train",
            SplitPart::Calibration => "calibration",
            SplitPart::Test => "test",
        }
    }

    /// Parses a name as written by [`SplitPart::name`].
    pub fn from_name(name: &str) -> Option<SplitPart> {
        match name {
            "train" => Some(SplitPart::Train),
            "calibration" => Some(SplitPart::Calibration),
            "test" => Some(SplitPart::Test),
            _ => None,
        }
    }
}

/// How floors are split.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SplitConfig {
    /// The seed of the shuffle. Default 0.
    pub seed: u64,
    /// Floors in the test split. Default 43 (the paper's test set).
    pub test_floors: usize,
    /// Floors in the calibration split. Default 43.
    pub calibration_floors: usize,
}

impl Default for SplitConfig {
    fn default() -> Self {
        SplitConfig {
            seed: 0,
            test_floors: 43,
            calibration_floors: 43,
        }
    }
}

/// The three parts of a split, each sorted by floor id.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Split {
    /// Training floors.
    pub train: Vec<FloorId>,
    /// Calibration floors.
    pub calibration: Vec<FloorId>,
    /// Test floors.
    pub test: Vec<FloorId>,
}

impl Split {
    /// The floors of one part.
    pub fn part(&self, part: SplitPart) -> &[FloorId] {
        match part {
            SplitPart::Train => &self.train,
            SplitPart::Calibration => &self.calibration,
            SplitPart::Test => &self.test,
        }
    }

    /// The part a floor belongs to, or `None` when the floor was not split.
    pub fn part_of(&self, floor: &FloorId) -> Option<SplitPart> {
        [SplitPart::Train, SplitPart::Calibration, SplitPart::Test]
            .into_iter()
            .find(|&p| self.part(p).binary_search(floor).is_ok())
    }
}

/// Splits floors into training, calibration and test floors (see the module doc for the rule).
/// Duplicate ids are counted once.
pub fn split_floors(floors: &[FloorId], config: &SplitConfig) -> Split {
    let mut ids: Vec<FloorId> = floors.to_vec();
    ids.sort();
    ids.dedup();
    let n = ids.len();
    let (n_test, n_cal) = part_sizes(n, config.test_floors, config.calibration_floors);
    let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
    ids.shuffle(&mut rng);
    let mut test: Vec<FloorId> = ids[..n_test].to_vec();
    let mut calibration: Vec<FloorId> = ids[n_test..n_test + n_cal].to_vec();
    let mut train: Vec<FloorId> = ids[n_test + n_cal..].to_vec();
    test.sort();
    calibration.sort();
    train.sort();
    Split {
        train,
        calibration,
        test,
    }
}

/// The sizes of the test and calibration parts for `n` floors.
fn part_sizes(n: usize, test: usize, calibration: usize) -> (usize, usize) {
    if n > test + calibration {
        return (test, calibration);
    }
    if n < 3 {
        // Too few floors to give every part one: training comes last.
        return (n.min(1), n.saturating_sub(1).min(1));
    }
    // Shrink both counts in proportion so that training keeps a share like the one the full
    // counts would leave on a large dataset, with at least one floor in every part.
    let want = (test + calibration).max(1) as f64;
    let share = (n as f64 - 1.0) / (want + 1.0);
    let t = ((test as f64 * share).round() as usize).max(1);
    let c = ((calibration as f64 * share).round() as usize).max(1);
    let t = t.min(n - 2);
    let c = c.min(n - 1 - t);
    (t, c)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn id(scan_id: &str, level: usize) -> FloorId {
        FloorId {
            scan_id: scan_id.to_string(),
            level,
        }
    }

    fn ids(n: usize) -> Vec<FloorId> {
        (0..n)
            .map(|i| id(&format!("scan{:03}", i / 2), i % 2))
            .collect()
    }

    #[test]
    fn large_dataset_uses_the_configured_counts() {
        let floors = ids(200);
        let s = split_floors(&floors, &SplitConfig::default());
        assert_eq!(s.test.len(), 43);
        assert_eq!(s.calibration.len(), 43);
        assert_eq!(s.train.len(), 114);
        let mut all: Vec<FloorId> = s
            .train
            .iter()
            .chain(&s.calibration)
            .chain(&s.test)
            .cloned()
            .collect();
        all.sort();
        let mut expect = floors.clone();
        expect.sort();
        assert_eq!(all, expect, "every floor in exactly one part");
    }

    #[test]
    fn independent_of_input_order_and_deterministic() {
        let floors = ids(120);
        let mut reversed = floors.clone();
        reversed.reverse();
        let c = SplitConfig::default();
        assert_eq!(split_floors(&floors, &c), split_floors(&reversed, &c));
        let other = SplitConfig {
            seed: 1,
            ..SplitConfig::default()
        };
        assert_ne!(
            split_floors(&floors, &c).test,
            split_floors(&floors, &other).test
        );
    }

    #[test]
    fn small_datasets_keep_every_part() {
        for n in 3..=90 {
            let s = split_floors(&ids(n), &SplitConfig::default());
            assert!(!s.train.is_empty() && !s.test.is_empty() && !s.calibration.is_empty());
            assert_eq!(s.train.len() + s.test.len() + s.calibration.len(), n);
        }
        let s = split_floors(&ids(1), &SplitConfig::default());
        assert_eq!(s.test.len(), 1);
        assert!(split_floors(&[], &SplitConfig::default()).test.is_empty());
    }

    #[test]
    fn part_of_finds_each_floor() {
        let floors = ids(100);
        let s = split_floors(&floors, &SplitConfig::default());
        for f in &floors {
            let p = s.part_of(f).expect("every floor is split");
            assert!(s.part(p).contains(f));
        }
        assert_eq!(s.part_of(&id("nope", 0)), None);
        assert_eq!(
            SplitPart::from_name("calibration"),
            Some(SplitPart::Calibration)
        );
    }
}
