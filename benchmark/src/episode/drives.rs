//! The drives of one floor, each computed once.
//!
//! A drive depends only on the floor, where the chair starts and the room it drives to: not on
//! the instruction, the setting, the set rule or alpha that led there. A [`DriveCache`] keeps
//! every drive (and every shortest-path reference, and every target's start) of one floor's
//! [`super::DriveContext`], so that a sweep over thousands of dialogues drives each
//! (start, room) pair once. An episode assembled from a kept drive equals, field for field, the
//! episode run from scratch (`agent/tests/it/drive_cache.rs`).

use std::collections::HashMap;
use std::sync::{Arc, Mutex, PoisonError};

use serde::{Deserialize, Serialize};
use sim::Pose2;

use agent::nav::{DriveOutcome, DriveTree, GridClearance, PlannerConfig};

/// A start pose as a key: the bits of x, y and yaw.
type StartKey = [u64; 3];

fn start_key(p: &Pose2) -> StartKey {
    [p.x_m.to_bits(), p.y_m.to_bits(), p.yaw_rad.to_bits()]
}

/// How often a floor's cache computed and reused each kind of work.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct DriveStats {
    /// Drives run in the physics world.
    pub drives_run: usize,
    /// Drives taken from the cache.
    pub drives_reused: usize,
    /// Shortest-path references planned.
    pub references_run: usize,
    /// Shortest-path references taken from the cache.
    pub references_reused: usize,
    /// Physics steps the drives run simulated ([`DriveTree`]).
    #[serde(default)]
    pub steps_run: u64,
    /// Physics steps the drives run replayed from an earlier drive from the same start that
    /// gave the same commands.
    #[serde(default)]
    pub steps_replayed: u64,
}

impl DriveStats {
    /// Adds the work counted in `other`.
    pub fn add(&mut self, other: &DriveStats) {
        self.drives_run += other.drives_run;
        self.drives_reused += other.drives_reused;
        self.references_run += other.references_run;
        self.references_reused += other.references_reused;
        self.steps_run += other.steps_run;
        self.steps_replayed += other.steps_replayed;
    }

    /// The work counted since `before` (an earlier count of the same cache).
    pub fn since(&self, before: &DriveStats) -> DriveStats {
        DriveStats {
            drives_run: self.drives_run - before.drives_run,
            drives_reused: self.drives_reused - before.drives_reused,
            references_run: self.references_run - before.references_run,
            references_reused: self.references_reused - before.references_reused,
            steps_run: self.steps_run - before.steps_run,
            steps_replayed: self.steps_replayed - before.steps_replayed,
        }
    }
}

#[derive(Default)]
struct Kept {
    /// Per target region: the start region and pose (`None`: no free cell to start from).
    starts: HashMap<usize, Option<(usize, Pose2)>>,
    /// Per (start, region): the length of the shortest path into the room.
    references: HashMap<(StartKey, usize), Option<f64>>,
    /// Per (start, region, time limit bits): the drive.
    drives: HashMap<(StartKey, usize, u64), Arc<DriveOutcome>>,
    /// Per start: the drives from it, step by step.
    trees: HashMap<StartKey, Arc<DriveTree>>,
    /// The grid's clearance for the planner configuration it was computed for.
    clearance: Option<(PlannerConfig, Option<GridClearance>)>,
    stats: DriveStats,
}

/// The kept drives of one floor and one drive context (grid, chair, world): use one cache per
/// [`super::DriveContext`], never across floors.
#[derive(Default)]
pub struct DriveCache {
    kept: Mutex<Kept>,
}

impl std::fmt::Debug for DriveCache {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DriveCache")
            .field("stats", &self.stats())
            .finish_non_exhaustive()
    }
}

impl DriveCache {
    /// An empty cache.
    pub fn new() -> Self {
        Self::default()
    }

    /// How often work was computed and reused so far.
    pub fn stats(&self) -> DriveStats {
        let kept = self.lock();
        let mut stats = kept.stats;
        for tree in kept.trees.values() {
            let t = tree.stats();
            stats.steps_run += t.steps_run;
            stats.steps_replayed += t.steps_replayed;
        }
        stats
    }

    /// The tree of drives from `start`, made by `make` the first time (an error is returned and
    /// not kept). A tree once kept is never replaced, so its recorded drives and their step
    /// counts stay.
    pub(crate) fn tree<E>(
        &self,
        start: &Pose2,
        make: impl FnOnce() -> Result<DriveTree, E>,
    ) -> Result<Arc<DriveTree>, E> {
        let key = start_key(start);
        if let Some(t) = self.lock().trees.get(&key) {
            return Ok(Arc::clone(t));
        }
        let t = Arc::new(make()?);
        Ok(Arc::clone(self.lock().trees.entry(key).or_insert(t)))
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Kept> {
        // A panic elsewhere cannot leave a half-made entry: entries are inserted whole.
        self.kept.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// The start of the episodes whose target is `target`, computed by `make` the first time.
    pub(crate) fn start(
        &self,
        target: usize,
        make: impl FnOnce() -> Option<(usize, Pose2)>,
    ) -> Option<(usize, Pose2)> {
        if let Some(s) = self.lock().starts.get(&target) {
            return *s;
        }
        let s = make();
        self.lock().starts.insert(target, s);
        s
    }

    /// The grid's clearance for `config`, computed by `make` the first time (and again for
    /// another configuration).
    pub(crate) fn clearance(
        &self,
        config: &PlannerConfig,
        make: impl FnOnce() -> Option<GridClearance>,
    ) -> Option<GridClearance> {
        if let Some((c, g)) = &self.lock().clearance
            && c == config
        {
            return g.clone();
        }
        let g = make();
        self.lock().clearance = Some((config.clone(), g.clone()));
        g
    }

    /// The shortest-path reference from `start` into `region`, planned by `make` the first
    /// time.
    pub(crate) fn reference(
        &self,
        start: &Pose2,
        region: usize,
        make: impl FnOnce() -> Option<f64>,
    ) -> Option<f64> {
        let key = (start_key(start), region);
        {
            let mut kept = self.lock();
            if let Some(r) = kept.references.get(&key).copied() {
                kept.stats.references_reused += 1;
                return r;
            }
        }
        let r = make();
        let mut kept = self.lock();
        kept.stats.references_run += 1;
        kept.references.insert(key, r);
        r
    }

    /// The drive from `start` into `region` within `time_limit_s`, run by `make` the first
    /// time (an error is returned and not kept, so a later call tries again).
    pub(crate) fn drive<E>(
        &self,
        start: &Pose2,
        region: usize,
        time_limit_s: f64,
        make: impl FnOnce() -> Result<DriveOutcome, E>,
    ) -> Result<Arc<DriveOutcome>, E> {
        let key = (start_key(start), region, time_limit_s.to_bits());
        {
            let mut kept = self.lock();
            if let Some(d) = kept.drives.get(&key) {
                let d = Arc::clone(d);
                kept.stats.drives_reused += 1;
                return Ok(d);
            }
        }
        let d = Arc::new(make()?);
        let mut kept = self.lock();
        kept.stats.drives_run += 1;
        kept.drives.insert(key, Arc::clone(&d));
        Ok(d)
    }
}
