//! The planner: from the chair's position to a room's goal cells, A* (with a clearance penalty)
//! then line-of-sight smoothing, with the path lengths an episode reports.

use std::sync::Arc;

use super::NavError;
use super::astar::{AStar, GridPath, nearest_free_cell};
use super::clearance::{CellPenalties, ClearanceMap};
use super::footprint::{ChairShape, FootprintCheck};
use super::grid::GridMap;
use super::room::RoomGoal;
use super::smooth::{
    footprint_segment_clear, polyline_length_m, smooth_by, smooth_path, smooth_path_with_clearance,
    smooth_path_with_clearance_and,
};

/// How the planner chooses its start and shapes its path.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannerConfig {
    /// How far from the chair's cell, metres, to look for a free cell to start from when the
    /// chair's own cell is occupied (it touches a wall after inflation). Default 1.0.
    pub start_search_radius_m: f64,
    /// The clearance from the inflated obstacles below which a step costs extra, metres.
    /// Default 0.3.
    pub preferred_clearance_m: f64,
    /// How much extra a step costs on a cell right at the inflated boundary, as a multiple of
    /// its length (falling linearly to nothing at `preferred_clearance_m`); 0 plans the
    /// shortest path. Default 3.0.
    pub clearance_weight: f64,
    /// Whether to shorten the A* path by line of sight. Default true.
    pub smooth: bool,
    /// The chair's outline from above, checked against the grid's distances
    /// ([`GridMap::clearances_m`]): a shortcut of the smoothing must keep it `footprint_margin_m`
    /// clear all along, oriented along the shortcut, and the goal cells must leave it room to
    /// turn in place. `None` plans for the reference point alone. Default the bundled chair
    /// ([`ChairShape::default`]).
    pub footprint: Option<ChairShape>,
    /// The footprint clearance a shortcut keeps, metres. Default 0.03 (the guard's margin,
    /// [`super::guard::GuardConfig::margin_m`]).
    pub footprint_margin_m: f64,
}

impl Default for PlannerConfig {
    fn default() -> Self {
        Self {
            start_search_radius_m: 1.0,
            preferred_clearance_m: 0.3,
            clearance_weight: 3.0,
            smooth: true,
            footprint: Some(ChairShape::default()),
            footprint_margin_m: 0.03,
        }
    }
}

impl PlannerConfig {
    /// The configuration of the shortest-path reference: the defaults without the clearance
    /// penalty or the footprint, so the path is the shortest over free cells, smoothed by plain
    /// line of sight.
    pub fn shortest() -> Self {
        Self {
            clearance_weight: 0.0,
            footprint: None,
            ..Self::default()
        }
    }
}

/// A planned path.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The polyline to follow, metres: the chair's position first (then the free cell it starts
    /// from when its own cell was occupied), the goal cell's centre last.
    pub waypoints: Vec<[f64; 2]>,
    /// The A* path of cells the polyline was made from.
    pub grid_path: GridPath,
    /// Whether the search started from a free cell near the chair instead of the chair's cell.
    pub start_moved: bool,
    /// The length of `waypoints`, metres.
    pub length_m: f64,
}

impl Plan {
    /// The length of the unsmoothed A* path, metres.
    pub fn grid_length_m(&self) -> f64 {
        self.grid_path.length_m
    }

    /// The goal cell reached.
    pub fn goal_cell(&self) -> Option<(usize, usize)> {
        self.grid_path.cells.last().copied()
    }
}

/// A grid's clearance and the step penalties a planner configuration derives from it:
/// computed once per grid and configuration, shared by every planner on that grid.
pub type GridClearance = Arc<(ClearanceMap, CellPenalties)>;

/// The clearance a planner with `config` uses on `grid` (`None` when the configuration plans
/// without a clearance penalty).
pub fn grid_clearance<G: GridMap + ?Sized>(
    grid: &G,
    config: &PlannerConfig,
) -> Option<GridClearance> {
    let use_clearance = config.clearance_weight.is_finite()
        && config.clearance_weight > 0.0
        && config.preferred_clearance_m.is_finite()
        && config.preferred_clearance_m > 0.0;
    use_clearance.then(|| {
        let map = ClearanceMap::new(grid);
        let penalties = map.penalties(config.preferred_clearance_m, config.clearance_weight);
        Arc::new((map, penalties))
    })
}

/// A planner on one grid: it computes the grid's clearance once and keeps its search buffers
/// between plans.
#[derive(Debug)]
pub struct Planner<'g, G: GridMap + ?Sized> {
    grid: &'g G,
    config: PlannerConfig,
    clearance: Option<GridClearance>,
    search: AStar,
    /// The grid's free cells less those [`Planner::block_disc`] took out, once any was.
    blocked: Option<Vec<bool>>,
}

/// A grid with some of its free cells taken out: the planner's view once it has blocked a
/// place the chair could not pass.
struct Blocked<'a, G: GridMap + ?Sized> {
    grid: &'a G,
    free: &'a [bool],
}

impl<G: GridMap + ?Sized> GridMap for Blocked<'_, G> {
    fn width(&self) -> usize {
        self.grid.width()
    }
    fn height(&self) -> usize {
        self.grid.height()
    }
    fn cell_size_m(&self) -> f64 {
        self.grid.cell_size_m()
    }
    fn is_free(&self, ix: usize, iy: usize) -> bool {
        ix < self.width() && iy < self.height() && self.free[iy * self.width() + ix]
    }
    fn free_mask(&self) -> Option<&[bool]> {
        Some(self.free)
    }
    fn clearances_m(&self) -> Option<&[f32]> {
        self.grid.clearances_m()
    }
    fn cell_to_world(&self, ix: usize, iy: usize) -> [f64; 2] {
        self.grid.cell_to_world(ix, iy)
    }
    fn world_to_cell(&self, x_m: f64, y_m: f64) -> Option<(usize, usize)> {
        self.grid.world_to_cell(x_m, y_m)
    }
}

impl<'g, G: GridMap + ?Sized> Planner<'g, G> {
    /// A planner for the grid with the given configuration.
    pub fn new(grid: &'g G, config: PlannerConfig) -> Self {
        let clearance = grid_clearance(grid, &config);
        Self::with_clearance(grid, config, clearance)
    }

    /// A planner with the clearance already computed for this grid and configuration by
    /// [`grid_clearance`] (plans equal [`Planner::new`]'s).
    pub fn with_clearance(
        grid: &'g G,
        config: PlannerConfig,
        clearance: Option<GridClearance>,
    ) -> Self {
        Self {
            grid,
            config,
            clearance,
            search: AStar::new(),
            blocked: None,
        }
    }

    /// Takes the free cells whose centres lie within `radius_m` of `centre_m` out of every later
    /// plan: a place the chair was held at and could not pass (a door narrower than it can
    /// track through). Returns how many cells were free there.
    pub fn block_disc(&mut self, centre_m: [f64; 2], radius_m: f64) -> usize {
        let grid = self.grid;
        let (w, h) = (grid.width(), grid.height());
        let free = self
            .blocked
            .get_or_insert_with(|| (0..w * h).map(|i| grid.is_free(i % w, i / w)).collect());
        let s = grid.cell_size_m();
        let r = (radius_m.max(0.0) / s).ceil() as isize + 1;
        let Some((cx, cy)) = grid.world_to_cell(centre_m[0], centre_m[1]) else {
            return 0;
        };
        let mut n = 0;
        for dy in -r..=r {
            for dx in -r..=r {
                let (ix, iy) = (cx as isize + dx, cy as isize + dy);
                if ix < 0 || iy < 0 || ix as usize >= w || iy as usize >= h {
                    continue;
                }
                let (ix, iy) = (ix as usize, iy as usize);
                let c = grid.cell_to_world(ix, iy);
                if (c[0] - centre_m[0]).hypot(c[1] - centre_m[1]) <= radius_m && free[iy * w + ix] {
                    free[iy * w + ix] = false;
                    n += 1;
                }
            }
        }
        n
    }

    /// The configuration.
    pub fn config(&self) -> &PlannerConfig {
        &self.config
    }

    /// The grid.
    pub fn grid(&self) -> &'g G {
        self.grid
    }

    /// A path from the world point `start_m` (metres) into the room.
    ///
    /// Errors: the start lies outside the grid ([`NavError::StartOutsideGrid`]), its cell and
    /// every cell within `start_search_radius_m` are occupied ([`NavError::StartBlocked`]), or
    /// no goal cell can be reached ([`NavError::NoPath`]).
    pub fn plan(&mut self, start_m: [f64; 2], room: &RoomGoal) -> Result<Plan, NavError> {
        match self.blocked.take() {
            None => self.plan_on(self.grid, start_m, room),
            Some(free) => {
                let grid = Blocked {
                    grid: self.grid,
                    free: &free,
                };
                let plan = self.plan_on(&grid, start_m, room);
                self.blocked = Some(free);
                plan
            }
        }
    }

    fn plan_on<M: GridMap + ?Sized>(
        &mut self,
        grid: &M,
        start_m: [f64; 2],
        room: &RoomGoal,
    ) -> Result<Plan, NavError> {
        let cell =
            grid.world_to_cell(start_m[0], start_m[1])
                .ok_or(NavError::StartOutsideGrid {
                    x_m: start_m[0],
                    y_m: start_m[1],
                })?;
        let (start_cell, start_moved) = if grid.is_free(cell.0, cell.1) {
            (cell, false)
        } else {
            let r = (self.config.start_search_radius_m.max(0.0) / grid.cell_size_m()).ceil();
            let r = if r.is_finite() { r as usize } else { 0 };
            let free = nearest_free_cell(grid, cell, r).ok_or(NavError::StartBlocked {
                x_m: start_m[0],
                y_m: start_m[1],
                radius_m: self.config.start_search_radius_m,
            })?;
            (free, true)
        };
        let grid_path = self.search.search_with_penalties(
            grid,
            start_cell,
            room.goals(),
            self.clearance.as_ref().map(|c| &c.1),
        )?;
        let mut points: Vec<[f64; 2]> = Vec::with_capacity(grid_path.cells.len() + 1);
        points.push(start_m);
        let skip = usize::from(!start_moved);
        points.extend(
            grid_path
                .cells
                .iter()
                .skip(skip)
                .map(|&(ix, iy)| grid.cell_to_world(ix, iy)),
        );
        if points.len() == 1 {
            // The chair already stands on a goal cell: a path of one point, its own position.
            points.push(start_m);
        }
        let check = self
            .config
            .footprint
            .as_ref()
            .and_then(|shape| FootprintCheck::new(grid, shape));
        let margin_m = self.config.footprint_margin_m;
        let waypoints = match (&self.clearance, self.config.smooth, &check) {
            (_, false, _) => points,
            (Some(c), true, None) => {
                smooth_path_with_clearance(grid, &c.0, self.config.preferred_clearance_m, &points)
            }
            (Some(c), true, Some(check)) => smooth_path_with_clearance_and(
                grid,
                &c.0,
                self.config.preferred_clearance_m,
                &points,
                |a, b| footprint_segment_clear(check, a, b, margin_m),
            ),
            (None, true, None) => smooth_path(grid, &points),
            (None, true, Some(check)) => smooth_by(&points, |a, b, _| {
                super::smooth::line_of_sight(grid, points[a], points[b])
                    && footprint_segment_clear(check, points[a], points[b], margin_m)
            }),
        };
        Ok(Plan {
            length_m: polyline_length_m(&waypoints),
            waypoints,
            grid_path,
            start_moved,
        })
    }
}

/// The reference length for SPL: the length of the smoothed shortest path from `start_m` into
/// the room, metres, planned with [`PlannerConfig::shortest`] so that every episode measures it
/// the same way, whatever the planner that drives uses.
pub fn shortest_path_m<G: GridMap + ?Sized>(
    grid: &G,
    start_m: [f64; 2],
    room: &RoomGoal,
) -> Result<f64, NavError> {
    Planner::new(grid, PlannerConfig::shortest())
        .plan(start_m, room)
        .map(|p| p.length_m)
}
