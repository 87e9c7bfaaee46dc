//! A floor loaded for episodes: its rooms, their facts and rendered views, its meshes, and
//! (for driving) its occupancy grid and a deterministic start.

use std::borrow::Cow;
use std::collections::BTreeMap;
use std::sync::{Arc, OnceLock};

use scenes::{Dataset, Floor, FloorId, RegionLabel, RegionMesh};
use sim::{
    GridConfig, OccupancyGrid, Pose2, SimError, SimWorld, StaticGeometry, ViewConfig, WorldConfig,
};

use crate::describe::{Annotations, RoomFacts, floor_facts};
use agent::nav::{DriveConfig, FootprintCheck, GridMap};
use agent::perceive::{FloorPercept, PerceptionConfig, Vocabulary, perceive_floor};
use agent::scorer::{FloorViews, RgbImage, RoomView, Scorer, ScorerError};

use crate::perception::agent_map;

use super::EpisodeError;

/// One floor, loaded once and shared by every episode on it.
#[derive(Debug, Clone)]
pub struct FloorScene {
    /// The floor's id.
    pub id: FloorId,
    /// The floor.
    pub floor: Floor,
    /// What the annotations say about each room, in floor order.
    pub facts: Vec<RoomFacts>,
    /// The region meshes, by region index.
    pub meshes: BTreeMap<usize, RegionMesh>,
    /// The rooms' top-down views, in floor order (the scorer's candidates).
    pub views: FloorViews,
    /// What the `.house` reader accepted but warned about (file, line and what), in the
    /// order read: a real scan's quirks, kept so that a run can report them.
    pub warnings: Vec<String>,
    /// The band geometry extracted with the first world configuration asked for, shared by the
    /// occupancy grid and every episode's physics world.
    geometry: OnceLock<(WorldConfig, StaticGeometry)>,
    /// The first world built, which later ones are copies of ([`SimWorld::rebuilt`]).
    world: OnceLock<(WorldConfig, Arc<SimWorld>)>,
    /// What the agent made of the rooms' views, read once with the first scorer asked.
    percept: OnceLock<Arc<FloorPercept>>,
}

impl FloorScene {
    /// The simulated person who means room `room` (a position on the floor) and speaks at
    /// `setting`, seeded by [`crate::person::user_seed`] from `seed` and this floor: the same person
    /// for the instruction a run scores and for the episode it drives.
    pub fn person(
        &self,
        room: usize,
        setting: crate::describe::Setting,
        config: &crate::person::UserConfig,
        seed: u64,
    ) -> crate::person::SimulatedUser<'_> {
        crate::person::SimulatedUser::seeded(&self.facts, room, setting, config, seed, &self.id)
    }

    /// The floor as its recorders draw it: each room's outline and label.
    pub fn floor_plan(&self) -> episode_events::FloorPlan {
        episode_events::FloorPlan {
            scan_id: self.floor.scan_id.clone(),
            level: self.floor.level.index,
            level_min_z_m: self.floor.level.bbox.min[2],
            rooms: self
                .floor
                .regions
                .iter()
                .map(|r| episode_events::RoomOutline {
                    region: r.index,
                    code: r.label.code().to_owned(),
                    label: r.label.name().to_owned(),
                    floor_z_m: r.floor_z,
                    footprint_m: r.footprint.clone(),
                })
                .collect(),
        }
    }

    /// Loads a floor of a dataset: its `.house` records, annotations sidecar (when present),
    /// region meshes, and one rendered view per room.
    ///
    /// # Errors
    ///
    /// [`EpisodeError::Floor`] naming the floor and what failed.
    pub fn load(
        dataset: &Dataset,
        id: &FloorId,
        view: &ViewConfig,
    ) -> Result<FloorScene, EpisodeError> {
        let floor_err = |message: String| EpisodeError::Floor {
            floor: id.to_string(),
            message,
        };
        let scenes_err = |what: &'static str| {
            move |e: scenes::Error| EpisodeError::Scenes {
                floor: id.to_string(),
                what,
                source: Box::new(e),
            }
        };
        let scenes::Loaded {
            value: floor,
            warnings,
        } = dataset
            .load_floor_with_warnings(id)
            .map_err(scenes_err("loading the floor"))?;
        let warnings: Vec<String> = warnings.iter().map(ToString::to_string).collect();
        if floor.regions.is_empty() {
            return Err(floor_err("the floor has no rooms".into()));
        }
        let annotations = match dataset.scan(&id.scan_id) {
            Some(scan) => {
                Annotations::read_scan(&scan.dir).map_err(|e| EpisodeError::Annotations {
                    floor: id.to_string(),
                    source: Box::new(e),
                })?
            }
            None => None,
        };
        let facts = floor_facts(&floor, &floor.door_graph(), annotations.as_ref());
        let mut meshes = BTreeMap::new();
        for r in &floor.regions {
            let mesh = floor
                .region_mesh(r.index)
                .map_err(scenes_err("reading a region mesh"))?;
            meshes.insert(r.index, mesh);
        }
        let rendered =
            sim::render_region_views(&floor, &meshes, view).map_err(|e| EpisodeError::Sim {
                floor: id.to_string(),
                what: "rendering room views",
                source: Box::new(e),
            })?;
        let mut by_region: BTreeMap<usize, RgbImage> = rendered.into_iter().collect();
        let mut rooms = Vec::with_capacity(floor.regions.len());
        for r in &floor.regions {
            let image = by_region.remove(&r.index).ok_or_else(|| {
                floor_err(format!(
                    "rendering room views: no view of region {}",
                    r.index
                ))
            })?;
            rooms.push(RoomView {
                region: r.index,
                image,
            });
        }
        Ok(FloorScene {
            id: id.clone(),
            views: FloorViews {
                key: id.to_string(),
                rooms,
            },
            floor,
            facts,
            meshes,
            warnings,
            geometry: OnceLock::new(),
            world: OnceLock::new(),
            percept: OnceLock::new(),
        })
    }

    /// An error of the simulation of this floor while doing `what`.
    pub(crate) fn sim_err(&self, what: &'static str, e: SimError) -> EpisodeError {
        EpisodeError::Sim {
            floor: self.id.to_string(),
            what,
            source: Box::new(e),
        }
    }

    /// What the agent makes of every room of the floor: each room read from its view with the
    /// agent's scorer, and its area and doors from the agent's map ([`agent_map`]: geometry
    /// only). Read once, with the first scorer asked (a floor is scored by one model).
    ///
    /// # Errors
    ///
    /// The scorer's errors (boxed: the error is large, the success a pointer).
    pub fn percept(&self, scorer: &dyn Scorer) -> Result<Arc<FloorPercept>, Box<ScorerError>> {
        if let Some(p) = self.percept.get() {
            return Ok(Arc::clone(p));
        }
        let p = perceive_floor(
            scorer,
            &self.views,
            &agent_map(&self.floor),
            &Vocabulary::default(),
            &PerceptionConfig::default(),
        )
        .map_err(Box::new)?;
        // Another thread may have stored its own first; both read the same views alike.
        Ok(Arc::clone(self.percept.get_or_init(|| Arc::new(p))))
    }

    /// Number of rooms.
    pub fn rooms(&self) -> usize {
        self.floor.regions.len()
    }

    /// The position on the floor of the region with this index.
    pub fn position_of(&self, region: usize) -> Option<usize> {
        self.floor.regions.iter().position(|r| r.index == region)
    }

    /// The occupancy grid of the floor for the chair.
    ///
    /// # Errors
    ///
    /// [`EpisodeError::Floor`] when the geometry cannot be built.
    pub fn grid(
        &self,
        world: &WorldConfig,
        grid: &GridConfig,
    ) -> Result<OccupancyGrid, EpisodeError> {
        self.geometry(world)
            .and_then(|g| OccupancyGrid::from_geometry(&g, grid))
            .map_err(|e| self.sim_err("building the occupancy grid", e))
    }

    /// A physics world of the floor (without the chair), from the same geometry as the grid.
    /// The first world of a configuration is kept, and every later one is a copy of it as
    /// built, equal to building it again but without building or inserting its colliders again.
    ///
    /// # Errors
    ///
    /// [`EpisodeError::Floor`] when the world cannot be built.
    pub fn world(&self, world: &WorldConfig) -> Result<SimWorld, EpisodeError> {
        let build = || {
            self.geometry(world)
                .and_then(|g| SimWorld::from_floor_geometry(&self.floor, g.into_owned(), world))
                .map_err(|e| self.sim_err("building the physics world", e))
        };
        match kept_for(&self.world, world, || build().map(Arc::new))? {
            Some(kept) => Ok(kept.rebuilt()),
            None => build(),
        }
    }

    /// The floor's band geometry for `world`: extracted on the first call and kept; a call with
    /// another configuration extracts its own.
    fn geometry(&self, world: &WorldConfig) -> Result<Cow<'_, StaticGeometry>, SimError> {
        let extract = || StaticGeometry::from_floor(&self.floor, &self.meshes, world);
        match kept_for(&self.geometry, world, extract)? {
            Some(g) => Ok(Cow::Borrowed(g)),
            None => extract().map(Cow::Owned),
        }
    }

    /// The chair's start: in the entryway or hallway whose centre lies nearest the level's
    /// centre (any other room when the floor has none), other than the target room, parked
    /// where the chair of `drive` (its planner's outline) can leave from, as a chair that drove
    /// there would stand: the cell nearest that room's centre inside it from which the chair
    /// can turn in place ([`DriveConfig::turn_clearance_m`] clear of every obstacle), facing
    /// +x; where the room has no such cell, the nearest cell at which one of
    /// [`START_HEADINGS`] keeps the footprint the guard's margin clear (so that the guard lets
    /// the chair leave), facing that way; where none does (or with no outline, or a grid that
    /// knows no distances), the free cell nearest the centre, facing +x.
    /// Deterministic: ties go to the lower region index.
    pub fn start_pose(
        &self,
        grid: &OccupancyGrid,
        target_region: usize,
        drive: &DriveConfig,
    ) -> Option<(usize, Pose2)> {
        let centre = {
            let b = &self.floor.level.bbox;
            let c = b.center();
            // A level's box can be degenerate (null in the file): use the rooms' centroids.
            if b.size()[0] > 0.0 && b.size()[1] > 0.0 {
                [c[0], c[1]]
            } else {
                let n = self.floor.regions.len().max(1) as f64;
                let s = self.floor.regions.iter().fold([0.0, 0.0], |s, r| {
                    let c = r.centroid_xy();
                    [s[0] + c[0], s[1] + c[1]]
                });
                [s[0] / n, s[1] / n]
            }
        };
        let dist = |p: [f64; 2]| ((p[0] - centre[0]).powi(2) + (p[1] - centre[1]).powi(2)).sqrt();
        let mut candidates: Vec<(u8, f64, usize)> = self
            .floor
            .regions
            .iter()
            .filter(|r| r.index != target_region && r.footprint.len() >= 3)
            .map(|r| {
                let rank = match r.label {
                    RegionLabel::Entryway => 0,
                    RegionLabel::Hallway => 1,
                    _ => 2,
                };
                (rank, dist(r.centroid_xy()), r.index)
            })
            .collect();
        candidates.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)).then(a.2.cmp(&b.2)));
        let check = drive
            .planner
            .footprint
            .as_ref()
            .and_then(|shape| FootprintCheck::new(grid, shape));
        let (turn_m, margin_m) = (drive.turn_clearance_m(), drive.guard.margin_m);
        let distances = GridMap::clearances_m(grid);
        for (_, _, index) in candidates {
            let Some(region) = self.floor.region(index) else {
                continue;
            };
            let c = region.centroid_xy();
            let inside = |p: [f64; 2]| region.contains_xy(p);
            if let Some(check) = check.as_ref() {
                let roomy = nearest_inside(grid, c, inside, |ix, iy, _| {
                    let d = distances.map_or(0.0, |d| f64::from(d[iy * grid.width() + ix]));
                    (d >= turn_m).then_some(0.0)
                });
                let fits = || {
                    nearest_inside(grid, c, inside, |_, _, p| {
                        START_HEADINGS
                            .iter()
                            .copied()
                            .find(|&yaw| check.clear(Pose2::new(p[0], p[1], yaw), margin_m))
                    })
                };
                if let Some((p, yaw)) = roomy.or_else(fits) {
                    return Some((index, Pose2::new(p[0], p[1], yaw)));
                }
            }
            if let Some((p, _)) = nearest_inside(grid, c, inside, |_, _, _| Some(0.0)) {
                return Some((index, Pose2::new(p[0], p[1], 0.0)));
            }
        }
        None
    }
}

/// The headings a start that leaves no room to turn may face, in the order tried: along the
/// axes, +x first, then the diagonals.
pub const START_HEADINGS: [f64; 8] = [
    0.0,
    std::f64::consts::FRAC_PI_2,
    std::f64::consts::PI,
    -std::f64::consts::FRAC_PI_2,
    std::f64::consts::FRAC_PI_4,
    3.0 * std::f64::consts::FRAC_PI_4,
    -3.0 * std::f64::consts::FRAC_PI_4,
    -std::f64::consts::FRAC_PI_4,
];

/// The free cell centre nearest to `c` that satisfies `inside` and that `accept` gives a
/// heading for, with that heading, searched ring by ring (the nearest of the first ring that
/// holds one; ties to the first found).
fn nearest_inside(
    g: &impl GridMap,
    c: [f64; 2],
    inside: impl Fn([f64; 2]) -> bool,
    accept: impl Fn(usize, usize, [f64; 2]) -> Option<f64>,
) -> Option<([f64; 2], f64)> {
    let (cx, cy) = g.world_to_cell(c[0], c[1])?;
    let max_r = g.width().max(g.height());
    for r in 0..max_r {
        let mut best: Option<(f64, [f64; 2], f64)> = None;
        let r = r as i64;
        for dy in -r..=r {
            for dx in -r..=r {
                if dx.abs() != r && dy.abs() != r {
                    continue;
                }
                let (x, y) = (cx as i64 + dx, cy as i64 + dy);
                if x < 0 || y < 0 {
                    continue;
                }
                let (x, y) = (x as usize, y as usize);
                if x >= g.width() || y >= g.height() || !g.is_free(x, y) {
                    continue;
                }
                let p = g.cell_to_world(x, y);
                if !inside(p) {
                    continue;
                }
                let d = (p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2);
                if best.is_some_and(|(bd, _, _)| d >= bd) {
                    continue;
                }
                if let Some(yaw) = accept(x, y, p) {
                    best = Some((d, p, yaw));
                }
            }
        }
        if let Some((_, p, yaw)) = best {
            return Some((p, yaw));
        }
    }
    None
}

/// The value `cell` keeps for `config`: made by `make` on the first call and kept; `None` when
/// the cell keeps the value of another configuration (the caller makes its own, not kept).
fn kept_for<'a, T, E>(
    cell: &'a OnceLock<(WorldConfig, T)>,
    config: &WorldConfig,
    make: impl FnOnce() -> Result<T, E>,
) -> Result<Option<&'a T>, E> {
    if cell.get().is_none() {
        // Another thread may have stored its own first; either serves.
        let _ = cell.set((config.clone(), make()?));
    }
    Ok(cell
        .get()
        .and_then(|(kept, value)| (kept == config).then_some(value)))
}
