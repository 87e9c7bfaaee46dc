//! Simulation of a floor: the rapier3d world built from a `scenes` floor, the wheelchair loaded
//! from URDF and its differential drive, the top-down renderer and the occupancy grid.
//!
//! This crate knows floors and physics; it never decides where to go.
