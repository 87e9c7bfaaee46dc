//! The rapier3d world of one floor: z up, gravity along -z, a ground plane at the floor's height,
//! the region meshes' triangles in the chair's height band as static triangle meshes, and the
//! furniture boxes as static cuboids; plus the wheelchair once spawned.
//!
//! Stepping is at a fixed time step. Collisions are counted as the start of contact between the
//! chair and any static obstacle other than the ground.

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use rapier3d::parry::query::ShapeCastOptions;
use rapier3d::prelude::*;
use scenes::{Floor, RegionMesh};

use crate::error::SimError;
use crate::geometry::{StaticGeometry, WallBox};
use crate::wheelchair::{DriveCommand, Pose2, Wheelchair, WheelchairConfig, WheelchairModel};

/// How a floor becomes a physics world.
#[derive(Debug, Clone, PartialEq)]
pub struct WorldConfig {
    /// The lowest height above a region's floor at which geometry is an obstacle, metres:
    /// thresholds and rugs below it are driven over. Default 0.05.
    pub band_min_m: f64,
    /// The highest height above a region's floor at which geometry is an obstacle, metres: the
    /// seated user's head. Default 1.6.
    pub band_max_m: f64,
    /// The fixed time step, seconds. Default 1/60.
    pub dt_s: f64,
    /// Gravity's magnitude, m/s^2, pointing along -z. Default 9.81.
    pub gravity_mps2: f64,
    /// The ground's friction coefficient. Default 0.9.
    pub ground_friction: f64,
    /// The friction coefficient of walls and furniture. Default 0.5.
    pub obstacle_friction: f64,
    /// Whether the floor's object boxes (furniture) become cuboid obstacles. Default true.
    pub object_colliders: bool,
    /// How far outside a door opening's box a mesh face may reach and still be removed as part
    /// of the door (a door leaf), metres. Default 0.02.
    pub door_tolerance_m: f64,
    /// How far a door opening's box is grown on every side to join the two regions' footprints
    /// across the wall in the walkable area, metres. Default 0.25.
    pub door_walkable_margin_m: f64,
    /// Solver iterations per step. Default 4 (rapier's default).
    pub solver_iterations: usize,
    /// PGS iterations inside each solver iteration. Default 2: with rapier's default of 1 the
    /// wheel motors lag and the chair covers about 5% less ground than its wheels turn; 2 fixes
    /// that for less than 8 solver iterations would cost.
    pub pgs_iterations: usize,
    /// Whether rapier's continuous collision detection sweeps fast bodies between steps.
    /// Default false: at the chair's top speed of 1 m/s a step moves it 1.7 cm, a small part of
    /// its thinnest side, so every wall (even a scanned wall of no thickness) is met as a
    /// contact (`sim/tests/drive.rs`). On, the default run counts the same successes and
    /// collisions and takes over a third more CPU time.
    pub continuous_collision: bool,
}

impl Default for WorldConfig {
    fn default() -> Self {
        WorldConfig {
            band_min_m: 0.05,
            band_max_m: 1.6,
            dt_s: 1.0 / 60.0,
            gravity_mps2: 9.81,
            ground_friction: 0.9,
            obstacle_friction: 0.5,
            object_colliders: true,
            door_tolerance_m: 0.02,
            door_walkable_margin_m: 0.25,
            solver_iterations: 4,
            pgs_iterations: 2,
            continuous_collision: false,
        }
    }
}

impl WorldConfig {
    /// Checks every field's range.
    pub fn validate(&self) -> Result<(), SimError> {
        let finite_nonneg = [
            ("WorldConfig::gravity_mps2", self.gravity_mps2),
            ("WorldConfig::ground_friction", self.ground_friction),
            ("WorldConfig::obstacle_friction", self.obstacle_friction),
            ("WorldConfig::door_tolerance_m", self.door_tolerance_m),
            (
                "WorldConfig::door_walkable_margin_m",
                self.door_walkable_margin_m,
            ),
        ];
        SimError::check_non_negative(&finite_nonneg)?;
        if !(self.band_min_m.is_finite()
            && self.band_max_m.is_finite()
            && self.band_min_m < self.band_max_m)
        {
            return Err(SimError::config(
                "WorldConfig::band_min_m..band_max_m",
                format!("{}..{}", self.band_min_m, self.band_max_m),
                "finite heights with band_min_m < band_max_m",
            ));
        }
        // A step's cost is fixed, so the step and the iterations bound what simulated time
        // costs: below 0.1 ms, or past 64 iterations, a drive would run for hours.
        if !(self.dt_s.is_finite() && self.dt_s >= 1e-4 && self.dt_s <= 0.1) {
            return Err(SimError::config(
                "WorldConfig::dt_s",
                self.dt_s,
                "a time step in [0.0001, 0.1] seconds",
            ));
        }
        if !(1..=64).contains(&self.solver_iterations) {
            return Err(SimError::config(
                "WorldConfig::solver_iterations",
                self.solver_iterations,
                "1 to 64",
            ));
        }
        if !(1..=64).contains(&self.pgs_iterations) {
            return Err(SimError::config(
                "WorldConfig::pgs_iterations",
                self.pgs_iterations,
                "1 to 64",
            ));
        }
        Ok(())
    }
}

/// The collision groups of the world's colliders.
pub(crate) mod groups {
    use rapier3d::prelude::Group;

    /// The ground slab.
    pub const GROUND: Group = Group::GROUP_1;
    /// Walls and furniture.
    pub const OBSTACLE: Group = Group::GROUP_2;
    /// The chair's frame, seat, user, casters and wheels.
    pub const CHAIR: Group = Group::GROUP_3;
    /// The drive tyres' ground contacts.
    pub const TYRE: Group = Group::GROUP_4;
}

/// A ray's first hit on static geometry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RayHit {
    /// The distance along the ray, metres (the direction is normalised).
    pub distance_m: f64,
    /// The hit point, metres.
    pub point_m: [f64; 3],
    /// The surface normal at the hit point.
    pub normal: [f64; 3],
}

/// Counts chair-obstacle contact starts, and notes which parts of the chair started touching
/// during the current step. Only obstacle colliders ask for collision events, so every event
/// involves an obstacle; the chair's contacts with the ground raise none.
#[derive(Debug, Default)]
struct CollisionCounter {
    started: AtomicU64,
    /// Bit k: the chair's part k ([`WheelchairModel::parts`]) started a contact this step.
    parts: AtomicU64,
}

impl EventHandler for CollisionCounter {
    fn handle_collision_event(
        &self,
        bodies: &RigidBodySet,
        colliders: &ColliderSet,
        event: CollisionEvent,
        _contact_pair: Option<&ContactPair>,
    ) {
        if !event.started() {
            return;
        }
        let dynamic = |h: ColliderHandle| {
            colliders
                .get(h)
                .and_then(|c| c.parent())
                .and_then(|b| bodies.get(b))
                .is_some_and(|b| b.is_dynamic())
        };
        if dynamic(event.collider1()) || dynamic(event.collider2()) {
            self.started.fetch_add(1, Ordering::Relaxed);
            for h in [event.collider1(), event.collider2()] {
                let part = colliders.get(h).map_or(0, |c| c.user_data);
                if (1..=64).contains(&part) {
                    self.parts.fetch_or(1 << (part - 1), Ordering::Relaxed);
                }
            }
        }
    }

    fn handle_contact_force_event(
        &self,
        _dt: Real,
        _bodies: &RigidBodySet,
        _colliders: &ColliderSet,
        _contact_pair: &ContactPair,
        _total_force_magnitude: Real,
    ) {
    }

    fn handle_soft_body_tear_event(&self, _soft_bodies: &SoftBodySet, _event: &SoftBodyTearEvent) {}
}

/// What a world was built from and how it stood when built: shared by the world and every
/// [`SimWorld::rebuilt`] copy of it.
struct Built {
    sets: WorldSets,
    geometry: StaticGeometry,
    regions: Vec<(usize, Vec<[f64; 2]>)>,
}

/// The state of a [`PhysicsWorld`]: everything but its pipelines and CCD solver, which are
/// scratch space (a new world starts them empty, and stepping never reads what an earlier
/// step left in them).
#[derive(Clone)]
struct WorldSets {
    gravity: Vector,
    integration_parameters: IntegrationParameters,
    islands: IslandManager,
    broad_phase: BroadPhaseBvh,
    narrow_phase: NarrowPhase,
    bodies: RigidBodySet,
    colliders: ColliderSet,
    impulse_joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
    soft_bodies: SoftBodySet,
}

impl WorldSets {
    fn of(w: &PhysicsWorld) -> Self {
        WorldSets {
            gravity: w.gravity,
            integration_parameters: w.integration_parameters,
            islands: w.islands.clone(),
            broad_phase: w.broad_phase.clone(),
            narrow_phase: w.narrow_phase.clone(),
            bodies: w.bodies.clone(),
            colliders: w.colliders.clone(),
            impulse_joints: w.impulse_joints.clone(),
            multibody_joints: w.multibody_joints.clone(),
            soft_bodies: w.soft_bodies.clone(),
        }
    }

    /// A new world holding a copy of these sets, its pipelines empty.
    fn world(&self) -> PhysicsWorld {
        PhysicsWorld {
            gravity: self.gravity,
            integration_parameters: self.integration_parameters,
            islands: self.islands.clone(),
            broad_phase: self.broad_phase.clone(),
            narrow_phase: self.narrow_phase.clone(),
            bodies: self.bodies.clone(),
            colliders: self.colliders.clone(),
            impulse_joints: self.impulse_joints.clone(),
            multibody_joints: self.multibody_joints.clone(),
            soft_bodies: self.soft_bodies.clone(),
            ..PhysicsWorld::new()
        }
    }
}

/// A world as it stood after some step, chair included ([`SimWorld::snapshot`]): a world
/// restored from it ([`WorldSnapshot::world`]) steps on exactly as the world it was taken from
/// would have (`sim/tests/world.rs`).
#[derive(Clone)]
pub struct WorldSnapshot {
    sets: WorldSets,
    config: WorldConfig,
    built: Arc<Built>,
    ground: ColliderHandle,
    chair: Option<Wheelchair>,
    collisions: u64,
    contact_parts: u64,
    steps: u64,
}

impl std::fmt::Debug for WorldSnapshot {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("WorldSnapshot")
            .field("steps", &self.steps)
            .field("collisions", &self.collisions)
            .finish_non_exhaustive()
    }
}

impl WorldSnapshot {
    /// The step the world had taken when the snapshot was taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// A world in this state, with its pipelines empty.
    pub fn world(&self) -> SimWorld {
        SimWorld {
            physics: self.sets.world(),
            config: self.config.clone(),
            built: Arc::clone(&self.built),
            ground: self.ground,
            chair: self.chair.clone(),
            collisions: CollisionCounter {
                started: AtomicU64::new(self.collisions),
                parts: AtomicU64::new(self.contact_parts),
            },
            steps: self.steps,
        }
    }
}

/// A floor's physics world with (optionally) the wheelchair in it.
pub struct SimWorld {
    physics: PhysicsWorld,
    config: WorldConfig,
    /// The geometry, the region footprints and the world as built, shared by every
    /// [`SimWorld::rebuilt`] copy.
    built: Arc<Built>,
    ground: ColliderHandle,
    chair: Option<Wheelchair>,
    collisions: CollisionCounter,
    steps: u64,
}

impl std::fmt::Debug for SimWorld {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SimWorld")
            .field("config", &self.config)
            .field("ground_z_m", &self.built.geometry.ground_z_m)
            .field("bodies", &self.physics.bodies.len())
            .field("colliders", &self.physics.colliders.len())
            .field("steps", &self.steps)
            .finish()
    }
}

/// The builders of a world's static colliders, in the order they are inserted: the ground slab
/// first, then each region's band triangles as a triangle mesh, then the furniture boxes.
fn static_colliders(
    geometry: &StaticGeometry,
    config: &WorldConfig,
) -> Result<Vec<ColliderBuilder>, SimError> {
    // The ground: a slab whose top is the floor surface, reaching well past the floor.
    let [lo, hi] = geometry.bounds_m;
    let margin = 10.0;
    let half = [
        0.5 * (hi[0] - lo[0]) + margin,
        0.5 * (hi[1] - lo[1]) + margin,
    ];
    let ground_thickness = 1.0;
    let ground = ColliderBuilder::cuboid(
        half[0] as f32,
        half[1] as f32,
        (0.5 * ground_thickness) as f32,
    )
    .translation(Vector::new(
        (0.5 * (lo[0] + hi[0])) as f32,
        (0.5 * (lo[1] + hi[1])) as f32,
        (geometry.ground_z_m - 0.5 * ground_thickness) as f32,
    ))
    .friction(config.ground_friction as f32)
    .collision_groups(InteractionGroups::new(
        groups::GROUND,
        Group::ALL,
        InteractionTestMode::And,
    ));
    let mut out = vec![ground];
    let obstacle_groups =
        InteractionGroups::new(groups::OBSTACLE, Group::ALL, InteractionTestMode::And);

    for (&region, tris) in &geometry.region_triangles {
        if tris.is_empty() {
            continue;
        }
        let mut vertices = Vec::with_capacity(3 * tris.len());
        let mut indices = Vec::with_capacity(tris.len());
        for t in tris {
            let base = vertices.len() as u32;
            for p in t {
                vertices.push(Vector::new(p[0] as f32, p[1] as f32, p[2] as f32));
            }
            indices.push([base, base + 1, base + 2]);
        }
        // The band triangles were checked for finite, non-degenerate corners, so building
        // the mesh cannot fail on them; a failure is reported rather than assumed away.
        let builder = ColliderBuilder::trimesh_with_flags(vertices, indices, TriMeshFlags::empty())
            .map_err(|source| SimError::TriMesh {
                region,
                faces: tris.len(),
                source,
            })?;
        out.push(
            builder
                .friction(config.obstacle_friction as f32)
                .collision_groups(obstacle_groups)
                .active_events(ActiveEvents::COLLISION_EVENTS),
        );
    }
    for b in &geometry.boxes {
        let m = rapier3d::glamx::DMat3::from_cols(
            rapier3d::glamx::DVec3::from_array(b.axes[0]),
            rapier3d::glamx::DVec3::from_array(b.axes[1]),
            rapier3d::glamx::DVec3::from_array(b.axes[2]),
        );
        let q = rapier3d::glamx::DQuat::from_mat3(&m).normalize().as_quat();
        let pose = Pose::from_parts(
            Vector::new(
                b.center_m[0] as f32,
                b.center_m[1] as f32,
                b.center_m[2] as f32,
            ),
            q,
        );
        out.push(
            ColliderBuilder::cuboid(
                b.half_extents_m[0] as f32,
                b.half_extents_m[1] as f32,
                b.half_extents_m[2] as f32,
            )
            .position(pose)
            .friction(config.obstacle_friction as f32)
            .collision_groups(obstacle_groups)
            .active_events(ActiveEvents::COLLISION_EVENTS),
        );
    }
    Ok(out)
}

impl SimWorld {
    /// Builds the world of a floor from its region meshes (keyed by region index).
    pub fn from_floor(
        floor: &Floor,
        meshes: &BTreeMap<usize, RegionMesh>,
        config: &WorldConfig,
    ) -> Result<Self, SimError> {
        let geometry = StaticGeometry::from_floor(floor, meshes, config)?;
        Self::from_floor_geometry(floor, geometry, config)
    }

    /// Builds the world of a floor from its static geometry, extracted with the same `config`
    /// (so that one extraction serves the floor's occupancy grid and every world built on it).
    pub fn from_floor_geometry(
        floor: &Floor,
        geometry: StaticGeometry,
        config: &WorldConfig,
    ) -> Result<Self, SimError> {
        let regions = floor
            .regions
            .iter()
            .filter(|r| r.footprint.len() >= 3)
            .map(|r| (r.index, r.footprint.clone()))
            .collect();
        Self::from_geometry(geometry, regions, config)
    }

    /// Builds a world of boxes standing on a ground at `ground_z_m` (for tests and benches
    /// without a scanned floor).
    pub fn from_boxes(
        boxes: &[WallBox],
        ground_z_m: f64,
        config: &WorldConfig,
    ) -> Result<Self, SimError> {
        let geometry = StaticGeometry::from_boxes(boxes, ground_z_m)?;
        Self::from_geometry(geometry, Vec::new(), config)
    }

    fn from_geometry(
        geometry: StaticGeometry,
        regions: Vec<(usize, Vec<[f64; 2]>)>,
        config: &WorldConfig,
    ) -> Result<Self, SimError> {
        config.validate()?;
        let statics = static_colliders(&geometry, config)?;
        Ok(Self::from_statics(geometry, regions, config, &statics))
    }

    /// A world of the given static colliders, inserted in order, with no chair, at time 0.
    fn from_statics(
        geometry: StaticGeometry,
        regions: Vec<(usize, Vec<[f64; 2]>)>,
        config: &WorldConfig,
        statics: &[ColliderBuilder],
    ) -> Self {
        let mut physics = PhysicsWorld::new();
        physics.gravity = Vector::new(0.0, 0.0, -(config.gravity_mps2 as f32));
        physics.integration_parameters.dt = config.dt_s as f32;
        physics.integration_parameters.num_solver_iterations = config.solver_iterations;
        physics.integration_parameters.num_internal_pgs_iterations = config.pgs_iterations;
        if !config.continuous_collision {
            // Rapier's switch for all of its CCD, the automatic sweeps of fast bodies included.
            physics.integration_parameters.max_ccd_substeps = 0;
        }
        // `static_colliders` always starts with the ground.
        let mut ground = ColliderHandle::invalid();
        for (k, b) in statics.iter().enumerate() {
            let handle = physics.colliders.insert(b.clone().build());
            if k == 0 {
                ground = handle;
            }
        }
        // Fill the broad phase so that ray casts work before the first step.
        physics.detect_collisions(&(), &());
        let built = Arc::new(Built {
            sets: WorldSets::of(&physics),
            geometry,
            regions,
        });
        SimWorld {
            physics,
            config: config.clone(),
            built,
            ground,
            chair: None,
            collisions: CollisionCounter::default(),
            steps: 0,
        }
    }

    /// This world as it was built: the same configuration, geometry and static colliders, with
    /// no chair, at time 0. Equal to building it again from the same geometry, and cheaper: the
    /// world's sets as they stood when it was built (colliders, broad and narrow phase) are
    /// copied, so no collider is built or inserted again (`sim/tests/world.rs`).
    pub fn rebuilt(&self) -> SimWorld {
        SimWorld {
            physics: self.built.sets.world(),
            config: self.config.clone(),
            built: Arc::clone(&self.built),
            ground: self.ground,
            chair: None,
            collisions: CollisionCounter::default(),
            steps: 0,
        }
    }

    /// This world's state now, chair, collision count and step included: cheaper than
    /// stepping again to it, since only the sets are copied (the shapes are shared).
    pub fn snapshot(&self) -> WorldSnapshot {
        WorldSnapshot {
            sets: WorldSets::of(&self.physics),
            config: self.config.clone(),
            built: Arc::clone(&self.built),
            ground: self.ground,
            chair: self.chair.clone(),
            collisions: self.collisions(),
            contact_parts: self.contact_parts(),
            steps: self.steps,
        }
    }

    /// Loads the wheelchair from a URDF file and places it at `pose` on the ground.
    pub fn spawn_wheelchair(
        &mut self,
        urdf_path: &Path,
        pose: Pose2,
        config: &WheelchairConfig,
    ) -> Result<(), SimError> {
        let model = WheelchairModel::from_file(urdf_path, config)?;
        self.spawn_model(&model, pose)
    }

    /// Places an already loaded wheelchair model at `pose` on the ground.
    pub fn spawn_model(&mut self, model: &WheelchairModel, pose: Pose2) -> Result<(), SimError> {
        if self.chair.is_some() {
            return Err(SimError::WheelchairExists);
        }
        let chair = model.insert(&mut self.physics, pose, self.built.geometry.ground_z_m)?;
        self.chair = Some(chair);
        Ok(())
    }

    /// Sets the drive command the chair follows from the next step on (within its limits).
    pub fn set_command(&mut self, command: DriveCommand) -> Result<(), SimError> {
        let chair = self.chair.as_mut().ok_or(SimError::NoWheelchair)?;
        chair.target = command;
        Ok(())
    }

    /// Advances the world by one fixed time step.
    pub fn step(&mut self) {
        let dt = self.config.dt_s;
        if let Some(chair) = self.chair.as_mut() {
            chair.control(&mut self.physics, dt);
        }
        self.collisions.parts.store(0, Ordering::Relaxed);
        self.physics.step_with_events(&(), &self.collisions);
        if let Some(chair) = self.chair.as_mut() {
            chair.integrate_odometry(&self.physics, dt);
        }
        self.steps += 1;
    }

    /// Advances the world by `seconds` (rounded to whole steps).
    pub fn run_for(&mut self, seconds: f64) {
        let n = (seconds / self.config.dt_s).round().max(0.0) as u64;
        for _ in 0..n {
            self.step();
        }
    }

    /// The chair's ground-truth pose, or `None` before it is spawned.
    pub fn pose(&self) -> Option<Pose2> {
        self.chair.as_ref().map(|c| c.pose(&self.physics))
    }

    /// The chair's pose integrated from its wheel rotation since it was spawned.
    pub fn odometry(&self) -> Option<Pose2> {
        self.chair.as_ref().map(|c| c.odometry)
    }

    /// The command the motors follow now, after the speed and acceleration limits.
    pub fn limited_command(&self) -> Option<DriveCommand> {
        self.chair.as_ref().map(|c| c.current)
    }

    /// The chair's measured forward speed and turn rate (from its wheels), m/s and rad/s.
    pub fn wheel_velocity(&self) -> Option<DriveCommand> {
        self.chair.as_ref().map(|c| {
            let [vl, vr] = c.wheel_speeds_mps(&self.physics);
            DriveCommand::new(0.5 * (vl + vr), (vr - vl) / c.geometry.track_m)
        })
    }

    /// The drive's wheel radius, track and mass.
    pub fn drive_geometry(&self) -> Option<crate::wheelchair::DriveGeometry> {
        self.chair.as_ref().map(|c| c.geometry)
    }

    /// The chair's base link height above the ground, metres (about zero when it stands on its
    /// wheels).
    pub fn chair_height_m(&self) -> Option<f64> {
        let chair = self.chair.as_ref()?;
        let body = self.physics.bodies.get(chair.chassis)?;
        Some(f64::from(body.translation().z) - self.built.geometry.ground_z_m)
    }

    /// How many times the chair started touching a wall or a piece of furniture.
    pub fn collisions(&self) -> u64 {
        self.collisions.started.load(Ordering::Relaxed)
    }

    /// The chair's parts that started touching a wall or furniture during the last step: bit k
    /// is part k of [`WheelchairModel::parts`].
    pub fn contact_parts(&self) -> u64 {
        self.collisions.parts.load(Ordering::Relaxed)
    }

    /// Simulated time since the world was built, seconds.
    pub fn time_s(&self) -> f64 {
        self.steps as f64 * self.config.dt_s
    }

    /// Steps taken since the world was built.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The configuration.
    pub fn config(&self) -> &WorldConfig {
        &self.config
    }

    /// The static geometry the world was built from (shared with the occupancy grid).
    pub fn geometry(&self) -> &StaticGeometry {
        &self.built.geometry
    }

    /// The z of the ground surface, metres.
    pub fn ground_z_m(&self) -> f64 {
        self.built.geometry.ground_z_m
    }

    /// The region whose footprint holds the point, the lowest index when footprints overlap.
    pub fn region_at(&self, x_m: f64, y_m: f64) -> Option<usize> {
        self.built
            .regions
            .iter()
            .find(|(_, poly)| scenes::point_in_polygon([x_m, y_m], poly))
            .map(|(i, _)| *i)
    }

    /// The first static surface (walls, furniture, ground) a ray meets within `max_dist_m`; the
    /// chair is not seen. `dir` need not be normalised.
    pub fn cast_ray(&self, origin_m: [f64; 3], dir: [f64; 3], max_dist_m: f64) -> Option<RayHit> {
        let d = Vector::new(dir[0] as f32, dir[1] as f32, dir[2] as f32);
        let len = d.length();
        if !(len.is_finite() && len > 0.0 && max_dist_m.is_finite()) {
            return None;
        }
        let d = d / len;
        let o = Vector::new(origin_m[0] as f32, origin_m[1] as f32, origin_m[2] as f32);
        let ray = Ray::new(o, d);
        let (_, hit) = self.physics.cast_ray_and_get_normal(
            &ray,
            max_dist_m as f32,
            true,
            QueryFilter::exclude_dynamic(),
        )?;
        let p = ray.point_at(hit.time_of_impact);
        Some(RayHit {
            distance_m: f64::from(hit.time_of_impact),
            point_m: [f64::from(p.x), f64::from(p.y), f64::from(p.z)],
            normal: [
                f64::from(hit.normal.x),
                f64::from(hit.normal.y),
                f64::from(hit.normal.z),
            ],
        })
    }

    /// Sweeps an upright box (half-sizes in metres, its bottom `lift_m` above the ground) from
    /// `pose` along `direction` (x, y; need not be normalised) and returns the distance it
    /// travels before touching static geometry other than the ground, or `None` when it travels
    /// `max_dist_m` freely. A box that already touches returns 0.
    pub fn cast_box(
        &self,
        pose: Pose2,
        half_extents_m: [f64; 3],
        lift_m: f64,
        direction: [f64; 2],
        max_dist_m: f64,
    ) -> Option<f64> {
        let shape = Cuboid::new(Vector::new(
            half_extents_m[0] as f32,
            half_extents_m[1] as f32,
            half_extents_m[2] as f32,
        ));
        let len = direction[0].hypot(direction[1]);
        if !(len.is_finite() && len > 0.0) {
            return None;
        }
        let z = self.built.geometry.ground_z_m + lift_m + half_extents_m[2];
        let pos = Pose::from_parts(
            Vector::new(pose.x_m as f32, pose.y_m as f32, z as f32),
            Rotation::from_rotation_z(pose.yaw_rad as f32),
        );
        let vel = Vector::new(
            (direction[0] / len) as f32,
            (direction[1] / len) as f32,
            0.0,
        );
        let options = ShapeCastOptions {
            max_time_of_impact: max_dist_m as f32,
            stop_at_penetration: true,
            ..ShapeCastOptions::default()
        };
        let filter = QueryFilter::exclude_dynamic().exclude_collider(self.ground);
        self.physics
            .cast_shape(&pos, vel, &shape, options, filter)
            .map(|(_, hit)| f64::from(hit.time_of_impact))
    }

    /// The underlying rapier world, for inspection.
    pub fn physics(&self) -> &PhysicsWorld {
        &self.physics
    }
}
