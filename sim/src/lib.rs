//! Simulation of a floor: the rapier3d world built from a `scenes` floor, the wheelchair loaded
//! from URDF and its differential drive, the top-down renderer and the occupancy grid.
//!
//! - [`geometry`]: the static obstacles in the chair's height band, extracted once from a floor
//!   and shared by the world and the grid.
//! - [`world`]: the rapier3d world (z up, gravity along -z) with the chair, stepped at a fixed
//!   time step, with ray and shape casts.
//! - [`wheelchair`]: the URDF model, its differential drive with speed and acceleration limits,
//!   and wheel odometry.
//! - [`render`]: top-down views of regions and floors for the vision-language scorer.
//! - [`grid`]: the inflated occupancy grid the planner searches.
//! - [`fixture`]: small hand-built floors for tests and benches.
//!
//! This crate knows floors and physics; it never decides where to go.

pub mod error;
pub mod fixture;
pub mod geometry;
pub mod grid;
pub mod image;
pub mod render;
pub mod wheelchair;
pub mod world;

pub use error::SimError;
pub use geometry::{GeometryStats, ObstacleBox, StaticGeometry, WallBox};
pub use grid::{GridConfig, OccupancyGrid};
pub use image::RgbImage;
pub use render::{
    Frame, TopDownScene, ViewConfig, render_floor_map, render_region_view, render_region_views,
};
pub use wheelchair::{
    ChairOutline, ChairPart, DriveCommand, DriveGeometry, DriveLimits, Pose2, WheelchairConfig,
    WheelchairModel,
};
pub use world::{RayHit, SimWorld, WorldConfig, WorldSnapshot};
