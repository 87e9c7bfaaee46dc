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

use super::FloorScene;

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

/// The drive loop's configuration of an episode's drive with `chair`: the planner and the guard
/// check the chair's own outline from its URDF ([`sim::WheelchairModel::outline`]), or, should
/// the outline not be a polygon, none.
pub fn drive_config(
    config: &super::EpisodeConfig,
    chair: &sim::WheelchairModel,
) -> agent::nav::DriveConfig {
    let mut drive = agent::nav::DriveConfig {
        time_limit_s: config.max_sim_time_s,
        ..agent::nav::DriveConfig::default()
    };
    drive.planner.footprint = agent::nav::ChairShape::from_outline(&chair.outline()).ok();
    drive
}

/// Where on the floor a contact happened.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ContactPlace {
    /// Within [`DOORWAY_REACH_M`] of a door or opening.
    Doorway,
    /// In a hallway or entryway, away from its doors.
    Corridor,
    /// In the room the drive goes to, away from its doors.
    NearGoal,
    /// In another room.
    Room,
}

impl ContactPlace {
    /// The name written in files.
    pub fn name(self) -> &'static str {
        match self {
            ContactPlace::Doorway => "doorway",
            ContactPlace::Corridor => "corridor",
            ContactPlace::NearGoal => "near_goal",
            ContactPlace::Room => "room",
        }
    }
}

/// How far from a door's opening (its box seen from above) a contact counts as in the doorway,
/// metres: about the chair's length, so that a turn through the door counts.
pub const DOORWAY_REACH_M: f64 = 0.8;

/// Where the point `p` (metres) lies on the floor of `scene` for a drive into `room`.
pub fn contact_place(scene: &FloorScene, room: usize, p: [f64; 2]) -> ContactPlace {
    let near_door = scene.floor.portals.iter().any(|d| {
        let (lo, hi) = (d.bbox.min, d.bbox.max);
        let dx = (lo[0] - p[0]).max(p[0] - hi[0]).max(0.0);
        let dy = (lo[1] - p[1]).max(p[1] - hi[1]).max(0.0);
        dx.hypot(dy) <= DOORWAY_REACH_M
    });
    if near_door {
        return ContactPlace::Doorway;
    }
    let region = scene
        .floor
        .regions
        .iter()
        .find(|r| r.footprint.len() >= 3 && r.contains_xy(p));
    match region {
        Some(r) if r.index == room => ContactPlace::NearGoal,
        Some(r)
            if matches!(
                r.label,
                scenes::RegionLabel::Hallway | scenes::RegionLabel::Entryway
            ) =>
        {
            ContactPlace::Corridor
        }
        _ => ContactPlace::Room,
    }
}

/// One drive of [`survey_floor`].
#[derive(Debug, Clone, PartialEq)]
pub struct SurveyDrive {
    /// The region the drive starts in.
    pub start_region: usize,
    /// The room it drives to.
    pub room: usize,
    /// The drive.
    pub outcome: DriveOutcome,
}

/// Every drive an episode of `scene` can make: from each start an episode uses (one per target
/// room, [`FloorScene::start_pose`]) into every room of the floor, as the episodes drive
/// ([`drive_config`], the drives of a start sharing their steps). A diagnostic of the driving
/// alone: no dialogue, every room a destination.
///
/// # Errors
///
/// [`super::EpisodeError`] when the grid, the world or a drive cannot be built.
pub fn survey_floor(
    scene: &FloorScene,
    config: &super::EpisodeConfig,
    chair: &sim::WheelchairModel,
) -> Result<Vec<SurveyDrive>, super::EpisodeError> {
    let grid = scene.grid(&config.world, &config.grid)?;
    let drive_cfg = drive_config(config, chair);
    let clearance = agent::nav::grid_clearance(&grid, &drive_cfg.planner);
    let mut starts: Vec<(usize, Pose2)> = Vec::new();
    for r in &scene.floor.regions {
        if let Some(s) = scene.start_pose(&grid, r.index, &drive_cfg)
            && !starts.iter().any(|(_, p)| start_key(p) == start_key(&s.1))
        {
            starts.push(s);
        }
    }
    let mut out = Vec::new();
    for (start_region, start) in starts {
        let mut world = scene.world(&config.world)?;
        world
            .spawn_model(chair, start)
            .map_err(|e| scene.sim_err("placing the wheelchair", e))?;
        let tree =
            DriveTree::new(&world).map_err(|e| scene.sim_err("placing the wheelchair", e))?;
        for r in &scene.floor.regions {
            let Ok(footprint) = agent::nav::Footprint::new(&r.footprint) else {
                continue;
            };
            let mut w = tree.world();
            let outcome = agent::nav::drive_to_room_with(
                &mut w,
                &grid,
                clearance.clone(),
                &footprint,
                &drive_cfg,
                false,
            )?;
            w.finish();
            out.push(SurveyDrive {
                start_region,
                room: r.index,
                outcome,
            });
        }
    }
    Ok(out)
}
