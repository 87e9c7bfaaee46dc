//! Planning and driving: A* on the chair's inflated occupancy grid into a room's interior,
//! line-of-sight smoothing, a pure-pursuit path follower, and the drive loop that plans, follows,
//! detects being blocked and replans.
//!
//! The planner sees the floor only through the [`GridMap`] trait, so it runs on the simulation's
//! occupancy grid and on any other grid alike. Everything here is deterministic: the same grid,
//! start and room give the same path, and the same world gives the same drive.

pub mod astar;
pub mod clearance;
pub mod drive;
pub mod follow;
pub mod footprint;
pub mod grid;
pub mod guard;
pub mod plan;
pub mod room;
pub mod smooth;
pub mod tree;

pub use astar::{AStar, GoalSet, GridPath};
pub use clearance::{CellPenalties, ClearanceMap};
pub use drive::{
    ContactEvent, DriveConfig, DriveFailure, DriveOutcome, DrivePhase, DriveWorld, INSIDE_MARGIN_M,
    TracePoint, drive_to_room, drive_to_room_with,
};
pub use follow::{FollowMode, FollowStep, FollowerConfig, PathFollower};
pub use footprint::{ChairShape, FootprintCheck};
pub use grid::{GridMap, OccupancyMap};
pub use guard::{Guard, GuardConfig, GuardVerdict};
pub use plan::{GridClearance, Plan, Planner, PlannerConfig, grid_clearance, shortest_path_m};
pub use room::{Footprint, GoalKind, RoomGoal};
pub use smooth::{line_of_sight, polyline_length_m, smooth_path, smooth_path_with_clearance};
pub use tree::{DriveTree, TreeStats, TreeWorld};

/// What can go wrong while planning or driving.
#[derive(Debug, thiserror::Error)]
pub enum NavError {
    /// The grid's size or cell size is unusable.
    #[error("bad occupancy grid: {reason}")]
    BadGrid {
        /// What was wrong, with the values found.
        reason: String,
    },
    /// A room footprint that is not a polygon.
    #[error("bad room footprint: {reason}")]
    BadFootprint {
        /// What was wrong, with the values found.
        reason: String,
    },
    /// The chair stands outside the occupancy grid.
    #[error("the start ({x_m:.3}, {y_m:.3}) m lies outside the occupancy grid")]
    StartOutsideGrid {
        /// The start's x, metres.
        x_m: f64,
        /// The start's y, metres.
        y_m: f64,
    },
    /// The chair's cell is occupied and no free cell lies near it.
    #[error(
        "the start ({x_m:.3}, {y_m:.3}) m is occupied and no free cell lies within {radius_m} m"
    )]
    StartBlocked {
        /// The start's x, metres.
        x_m: f64,
        /// The start's y, metres.
        y_m: f64,
        /// How far the search for a free cell looked, metres.
        radius_m: f64,
    },
    /// A search was asked to start from an occupied cell.
    #[error("the search start cell {cell:?} is not free")]
    StartNotFree {
        /// The cell (ix, iy).
        cell: (usize, usize),
    },
    /// The room has no free cell to aim for (the grid has no free cell at all).
    #[error("the room has no free goal cell")]
    NoGoalCell,
    /// A configuration field out of range.
    #[error("bad configuration: {field} = {value} (expected {expected})")]
    Config {
        /// The field, as `Struct::field`.
        field: &'static str,
        /// The value found.
        value: String,
        /// What was expected.
        expected: &'static str,
    },
    /// The world has no wheelchair to drive.
    #[error("the world has no wheelchair: spawn one before driving")]
    NoWheelchair,
    /// The simulation refused a request.
    #[error("simulation: {0}")]
    Sim(#[from] sim::SimError),
    /// No goal cell can be reached from the start.
    #[error("no path into the room (the search expanded {expanded} cells)")]
    NoPath {
        /// How many cells the search expanded before giving up.
        expanded: usize,
    },
}

impl NavError {
    pub(crate) fn config(
        field: &'static str,
        value: impl std::fmt::Display,
        expected: &'static str,
    ) -> Self {
        Self::Config {
            field,
            value: value.to_string(),
            expected,
        }
    }

    /// The first of `fields` (name, value) that is not a finite number > 0, as an error.
    pub(crate) fn check_positive(fields: &[(&'static str, f64)]) -> Result<(), NavError> {
        match fields.iter().find(|(_, v)| !(v.is_finite() && *v > 0.0)) {
            Some(&(field, v)) => Err(NavError::config(field, v, "a finite number > 0")),
            None => Ok(()),
        }
    }

    /// The first of `fields` (name, value) that is not a finite number >= 0, as an error.
    pub(crate) fn check_non_negative(fields: &[(&'static str, f64)]) -> Result<(), NavError> {
        match fields.iter().find(|(_, v)| !(v.is_finite() && *v >= 0.0)) {
            Some(&(field, v)) => Err(NavError::config(field, v, "a finite number >= 0")),
            None => Ok(()),
        }
    }
}
