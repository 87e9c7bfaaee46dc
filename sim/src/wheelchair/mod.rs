//! The power wheelchair: loaded from URDF into rapier bodies and joints, driven by a
//! differential-drive command through wheel motors, with wheel odometry.
//!
//! The drive command (forward speed, turn rate) passes through a rate limiter with the speed and
//! acceleration limits of an indoor power chair, is turned into the two wheels' angular speeds
//! and handed to the wheel joints' velocity motors, whose torque is capped at the motor's peak
//! torque. The chair then moves only through contact forces of its tyres on the ground: it
//! slows on a slope, stalls against a wall and can slip.

pub(crate) mod urdf;

use std::collections::BTreeMap;
use std::path::Path;

use rapier3d::prelude::*;
use rapier3d_urdf::{UrdfLoaderOptions, UrdfRobot, urdf_rs};

use crate::error::SimError;
use crate::world::groups;

/// A pose in the floor plane: position in metres and heading (yaw about +z, 0 along +x) in
/// radians.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Pose2 {
    /// x, metres.
    pub x_m: f64,
    /// y, metres.
    pub y_m: f64,
    /// Heading, radians, counter-clockwise from +x.
    pub yaw_rad: f64,
}

impl Pose2 {
    /// A pose.
    pub fn new(x_m: f64, y_m: f64, yaw_rad: f64) -> Self {
        Pose2 { x_m, y_m, yaw_rad }
    }

    /// The distance between the positions of two poses, metres.
    pub fn distance_m(&self, other: &Pose2) -> f64 {
        (self.x_m - other.x_m).hypot(self.y_m - other.y_m)
    }
}

/// A differential-drive command: forward speed and turn rate of the chair's reference point (the
/// middle of the drive axle).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DriveCommand {
    /// Forward speed, m/s (negative drives backwards).
    pub linear_mps: f64,
    /// Turn rate, rad/s, counter-clockwise seen from above.
    pub angular_radps: f64,
}

impl DriveCommand {
    /// A command.
    pub fn new(linear_mps: f64, angular_radps: f64) -> Self {
        DriveCommand {
            linear_mps,
            angular_radps,
        }
    }
}

/// The speed and acceleration limits the drive controller applies to commands, typical of a
/// power chair's indoor drive profile.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveLimits {
    /// The highest forward speed, m/s. Default 1.0 (indoor profile; outdoor chairs reach 1.5-2.7).
    pub max_forward_mps: f64,
    /// The highest reverse speed, m/s. Default 0.5.
    pub max_reverse_mps: f64,
    /// The highest turn rate, rad/s. Default 1.0.
    pub max_angular_radps: f64,
    /// The largest change of forward speed, m/s^2, speeding up and slowing down. Default 0.8.
    pub max_linear_accel_mps2: f64,
    /// The largest change of turn rate, rad/s^2. Default 2.0.
    pub max_angular_accel_radps2: f64,
}

impl Default for DriveLimits {
    fn default() -> Self {
        DriveLimits {
            max_forward_mps: 1.0,
            max_reverse_mps: 0.5,
            max_angular_radps: 1.0,
            max_linear_accel_mps2: 0.8,
            max_angular_accel_radps2: 2.0,
        }
    }
}

impl DriveLimits {
    /// The command after one control period of `dt_s` seconds, moving from `current` toward
    /// `target` within the speed and acceleration limits. Non-finite targets count as a stop.
    pub fn step(&self, current: DriveCommand, target: DriveCommand, dt_s: f64) -> DriveCommand {
        let finite = |v: f64| if v.is_finite() { v } else { 0.0 };
        let v_target = finite(target.linear_mps).clamp(-self.max_reverse_mps, self.max_forward_mps);
        let w_target =
            finite(target.angular_radps).clamp(-self.max_angular_radps, self.max_angular_radps);
        let dv = self.max_linear_accel_mps2 * dt_s;
        let dw = self.max_angular_accel_radps2 * dt_s;
        DriveCommand {
            linear_mps: current.linear_mps + (v_target - current.linear_mps).clamp(-dv, dv),
            angular_radps: current.angular_radps
                + (w_target - current.angular_radps).clamp(-dw, dw),
        }
    }

    fn validate(&self) -> Result<(), SimError> {
        let fields = [
            ("DriveLimits::max_forward_mps", self.max_forward_mps),
            ("DriveLimits::max_reverse_mps", self.max_reverse_mps),
            ("DriveLimits::max_angular_radps", self.max_angular_radps),
            (
                "DriveLimits::max_linear_accel_mps2",
                self.max_linear_accel_mps2,
            ),
            (
                "DriveLimits::max_angular_accel_radps2",
                self.max_angular_accel_radps2,
            ),
        ];
        SimError::check_non_negative(&fields)?;
        Ok(())
    }
}

/// How the wheelchair URDF is read and driven.
#[derive(Debug, Clone, PartialEq)]
pub struct WheelchairConfig {
    /// The chassis link; the links fixed to it (casters, the user) become part of its body.
    /// Default `base_link`.
    pub base_link: String,
    /// The left drive wheel's continuous joint. Default `left_wheel_joint`.
    pub left_wheel_joint: String,
    /// The right drive wheel's continuous joint. Default `right_wheel_joint`.
    pub right_wheel_joint: String,
    /// Links whose collision shapes are swivel casters: frictionless, so they roll any way.
    /// Default the two front casters and the two rear anti-tip wheels of the bundled model.
    pub caster_links: Vec<String>,
    /// The speed and acceleration limits of the drive.
    pub limits: DriveLimits,
    /// Friction coefficient of the drive tyres (rubber on indoor floors). Default 1.0.
    pub tyre_friction: f64,
    /// Friction coefficient of the chair's other parts (frame, seat, user) against walls and
    /// furniture. Default 0.3.
    pub body_friction: f64,
    /// The wheel motors' velocity gain (rapier's motor damping factor, 1/s in its
    /// acceleration-based model); high values track the target speed closely. Default 1000.
    pub motor_gain: f64,
    /// The peak motor torque at each wheel, N m, used when the URDF joint has no positive
    /// `<limit effort>`. Default 60.
    pub default_max_torque_nm: f64,
    /// Height above the ground at which the chair is placed, metres, so that it settles onto its
    /// wheels instead of starting in contact. Default 0.002.
    pub spawn_clearance_m: f64,
}

impl Default for WheelchairConfig {
    fn default() -> Self {
        WheelchairConfig {
            base_link: "base_link".into(),
            left_wheel_joint: "left_wheel_joint".into(),
            right_wheel_joint: "right_wheel_joint".into(),
            caster_links: [
                "front_left_caster",
                "front_right_caster",
                "rear_left_antitip",
                "rear_right_antitip",
            ]
            .map(String::from)
            .to_vec(),
            limits: DriveLimits::default(),
            tyre_friction: 1.0,
            body_friction: 0.3,
            motor_gain: 1000.0,
            default_max_torque_nm: 60.0,
            spawn_clearance_m: 0.002,
        }
    }
}

impl WheelchairConfig {
    fn validate(&self) -> Result<(), SimError> {
        self.limits.validate()?;
        let fields = [
            ("WheelchairConfig::tyre_friction", self.tyre_friction),
            ("WheelchairConfig::body_friction", self.body_friction),
            ("WheelchairConfig::motor_gain", self.motor_gain),
            (
                "WheelchairConfig::default_max_torque_nm",
                self.default_max_torque_nm,
            ),
            (
                "WheelchairConfig::spawn_clearance_m",
                self.spawn_clearance_m,
            ),
        ];
        SimError::check_non_negative(&fields)?;
        Ok(())
    }
}

/// The geometry of the drive read from the URDF.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveGeometry {
    /// The drive wheels' radius, metres.
    pub wheel_radius_m: f64,
    /// The distance between the drive wheels' contact points, metres.
    pub track_m: f64,
    /// The chair's total mass, kg.
    pub mass_kg: f64,
}

/// One collision shape of the chair (a URDF collision element) and its extent in the base
/// link's frame (x forward, y left, z up from the ground under the drive axle), at rest.
#[derive(Debug, Clone, PartialEq)]
pub struct ChairPart {
    /// `<link>` or `<link>/<collision name>` of the URDF, before fixed joints were merged
    /// (`base_link/footrest`, `occupant/shins`, `front_left_caster`, `left_wheel`).
    pub name: String,
    /// The low corner of the shape's axis-aligned box, metres.
    pub min_m: [f64; 3],
    /// The high corner, metres.
    pub max_m: [f64; 3],
}

/// The chair seen from above: the convex hull of its collision shapes' boxes, in the base
/// link's frame (x forward, y left), counter-clockwise. The chair touches an obstacle in its
/// height band only where this polygon, placed at its pose, does.
#[derive(Debug, Clone, PartialEq)]
pub struct ChairOutline {
    /// The hull's corners, counter-clockwise, metres.
    pub polygon_m: Vec<[f64; 2]>,
}

impl ChairOutline {
    /// The convex hull of the parts' boxes projected on the floor.
    fn of_parts(parts: &[ChairPart]) -> Self {
        let mut points: Vec<[f64; 2]> = parts
            .iter()
            .flat_map(|p| {
                [
                    [p.min_m[0], p.min_m[1]],
                    [p.max_m[0], p.min_m[1]],
                    [p.max_m[0], p.max_m[1]],
                    [p.min_m[0], p.max_m[1]],
                ]
            })
            .collect();
        ChairOutline {
            polygon_m: convex_hull(&mut points),
        }
    }

    /// The bounding rectangle `[[x_min, y_min], [x_max, y_max]]`, metres.
    pub fn bounds_m(&self) -> [[f64; 2]; 2] {
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        for p in &self.polygon_m {
            lo = [lo[0].min(p[0]), lo[1].min(p[1])];
            hi = [hi[0].max(p[0]), hi[1].max(p[1])];
        }
        [lo, hi]
    }

    /// The farthest corner from the base frame's origin (the drive axle's middle), metres: the
    /// radius the chair sweeps turning in place.
    pub fn turn_radius_m(&self) -> f64 {
        self.polygon_m
            .iter()
            .map(|p| p[0].hypot(p[1]))
            .fold(0.0, f64::max)
    }
}

/// The convex hull of points (Andrew's monotone chain), counter-clockwise, collinear points
/// dropped.
fn convex_hull(points: &mut [[f64; 2]]) -> Vec<[f64; 2]> {
    points.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut hull: Vec<[f64; 2]> = Vec::with_capacity(points.len() + 1);
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &[f64; 2]>> = if pass == 0 {
            Box::new(points.iter())
        } else {
            Box::new(points.iter().rev())
        };
        for &p in iter {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 1e-12
            {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    hull
}

/// One drive wheel in the world.
#[derive(Debug, Clone, Copy)]
struct Wheel {
    body: RigidBodyHandle,
    joint: ImpulseJointHandle,
    /// The joint axis in the chassis frame.
    axis_in_chassis: Vector,
    /// +1 when a positive joint speed rolls the chair forward, -1 when the axis points right.
    forward_sign: f64,
    max_torque_nm: f64,
}

/// The wheelchair inside a world: its bodies, its drive state and its odometry.
#[derive(Debug, Clone)]
pub(crate) struct Wheelchair {
    pub chassis: RigidBodyHandle,
    wheels: [Wheel; 2],
    pub geometry: DriveGeometry,
    config: WheelchairConfig,
    /// The command as given.
    pub target: DriveCommand,
    /// The command after the rate limiter, as the motors receive it.
    pub current: DriveCommand,
    /// The pose integrated from wheel rotation.
    pub odometry: Pose2,
}

/// A loaded and checked wheelchair URDF, ready to be placed in worlds.
#[derive(Debug, Clone)]
pub struct WheelchairModel {
    lumped: urdf::LumpedRobot,
    path: std::path::PathBuf,
    config: WheelchairConfig,
    /// Every collision shape, in the order of [`WheelchairModel::parts`].
    parts: Vec<urdf::PartExtent>,
}

impl WheelchairModel {
    /// Reads and checks a wheelchair URDF: it must be a tree of links with mass, whose named
    /// base link carries the two named drive joints (directly or through fixed joints).
    pub fn from_file(path: &Path, config: &WheelchairConfig) -> Result<Self, SimError> {
        let robot = urdf::read(path)?;
        Self::from_robot(&robot, path, config)
    }

    /// Parses and checks URDF text; `path` names it in errors and anchors relative paths.
    pub fn from_str(text: &str, path: &Path, config: &WheelchairConfig) -> Result<Self, SimError> {
        let robot = urdf::parse(text, path)?;
        Self::from_robot(&robot, path, config)
    }

    fn from_robot(
        robot: &urdf_rs::Robot,
        path: &Path,
        config: &WheelchairConfig,
    ) -> Result<Self, SimError> {
        config.validate()?;
        urdf::validate(robot, path)?;
        let invalid = |reason: String| SimError::UrdfInvalid {
            path: path.to_path_buf(),
            reason,
        };
        if !robot.links.iter().any(|l| l.name == config.base_link) {
            return Err(invalid(format!(
                "the base link `{}` is not defined",
                config.base_link
            )));
        }
        for caster in &config.caster_links {
            if !robot.links.iter().any(|l| &l.name == caster) {
                return Err(invalid(format!(
                    "the caster link `{caster}` is not defined"
                )));
            }
        }
        let lumped = urdf::lump_fixed_joints(robot);
        for name in [&config.left_wheel_joint, &config.right_wheel_joint] {
            let Some(joint) = lumped.robot.joints.iter().find(|j| &j.name == name) else {
                let all: Vec<&str> = robot.joints.iter().map(|j| j.name.as_str()).collect();
                return Err(invalid(format!(
                    "the drive joint `{name}` is not defined (joints: {})",
                    all.join(", ")
                )));
            };
            if !matches!(
                joint.joint_type,
                urdf_rs::JointType::Continuous | urdf_rs::JointType::Revolute
            ) {
                return Err(invalid(format!(
                    "the drive joint `{name}` is {:?}; a wheel needs a continuous joint",
                    joint.joint_type
                )));
            }
            if joint.parent.link != config.base_link {
                return Err(invalid(format!(
                    "the drive joint `{name}` hangs on `{}`, not on the base link `{}`",
                    joint.parent.link, config.base_link
                )));
            }
        }
        let parts = urdf::part_extents(&lumped, &config.base_link);
        if parts.is_empty() || parts.len() > 64 {
            return Err(invalid(format!(
                "{} collision shapes on the base link and the drive wheels (expected 1 to 64)",
                parts.len()
            )));
        }
        let model = WheelchairModel {
            lumped,
            path: path.to_path_buf(),
            config: config.clone(),
            parts,
        };
        model.drive_geometry()?;
        Ok(model)
    }

    fn joint(&self, name: &str) -> Option<&urdf_rs::Joint> {
        self.lumped.robot.joints.iter().find(|j| j.name == name)
    }

    /// The drive's wheel radius and track, and the chair's mass, from the URDF.
    pub fn drive_geometry(&self) -> Result<DriveGeometry, SimError> {
        let invalid = |reason: String| SimError::UrdfInvalid {
            path: self.path.clone(),
            reason,
        };
        let mut radii = Vec::new();
        let mut origins = Vec::new();
        for name in [
            &self.config.left_wheel_joint,
            &self.config.right_wheel_joint,
        ] {
            let joint = self
                .joint(name)
                .ok_or_else(|| invalid(format!("the drive joint `{name}` is not defined")))?;
            let link = self
                .lumped
                .robot
                .links
                .iter()
                .find(|l| l.name == joint.child.link)
                .ok_or_else(|| {
                    invalid(format!(
                        "the wheel link `{}` is not defined",
                        joint.child.link
                    ))
                })?;
            let radius = link
                .collision
                .iter()
                .filter_map(|c| match c.geometry {
                    urdf_rs::Geometry::Cylinder { radius, .. }
                    | urdf_rs::Geometry::Sphere { radius } => Some(radius),
                    _ => None,
                })
                .fold(0.0f64, f64::max);
            if radius <= 0.0 {
                return Err(invalid(format!(
                    "the wheel link `{}` has no cylinder or sphere collision shape to roll on",
                    link.name
                )));
            }
            radii.push(radius);
            origins.push(joint.origin.xyz.0);
        }
        let track = (origins[0][0] - origins[1][0]).hypot(origins[0][1] - origins[1][1]);
        if track < 1e-3 {
            return Err(invalid("the two drive wheels sit at the same place".into()));
        }
        Ok(DriveGeometry {
            wheel_radius_m: 0.5 * (radii[0] + radii[1]),
            track_m: track,
            mass_kg: self
                .lumped
                .robot
                .links
                .iter()
                .map(|l| l.inertial.mass.value)
                .sum(),
        })
    }

    /// The configuration the model was checked against and is driven with.
    pub fn config(&self) -> &WheelchairConfig {
        &self.config
    }

    /// Every collision shape of the chair with its extent at rest, in a fixed order: the
    /// index of a part is its bit in [`crate::SimWorld::contact_parts`].
    pub fn parts(&self) -> Vec<ChairPart> {
        self.parts
            .iter()
            .map(|p| ChairPart {
                name: p.name.clone(),
                min_m: p.min_m,
                max_m: p.max_m,
            })
            .collect()
    }

    /// The chair seen from above ([`ChairOutline`]).
    pub fn outline(&self) -> ChairOutline {
        ChairOutline::of_parts(&self.parts())
    }

    /// Places the chair in a rapier world with its base link's origin at `pose` on a ground at
    /// `ground_z_m`.
    pub(crate) fn insert(
        &self,
        world: &mut PhysicsWorld,
        pose: Pose2,
        ground_z_m: f64,
    ) -> Result<Wheelchair, SimError> {
        let config = &self.config;
        let invalid = |reason: String| SimError::UrdfInvalid {
            path: self.path.clone(),
            reason,
        };
        if !(pose.x_m.is_finite() && pose.y_m.is_finite() && pose.yaw_rad.is_finite()) {
            return Err(SimError::config(
                "pose",
                format!("{pose:?}"),
                "finite values",
            ));
        }
        let geometry = self.drive_geometry()?;
        let shift = Pose::from_parts(
            Vector::new(
                pose.x_m as f32,
                pose.y_m as f32,
                (ground_z_m + config.spawn_clearance_m) as f32,
            ),
            Rotation::from_rotation_z(pose.yaw_rad as f32),
        );
        let options = UrdfLoaderOptions {
            shift,
            squeeze_empty_fixed_links: false,
            ..Default::default()
        };
        let mesh_dir = self.path.parent().unwrap_or_else(|| Path::new("."));
        let robot = UrdfRobot::from_robot(&self.lumped.robot, options, mesh_dir);
        // Names and collision sources by the loader's indices, taken before the robot is moved
        // into the world.
        let link_names: Vec<String> = robot
            .links
            .iter()
            .map(|l| self.lumped.robot.links[l.urdf_link_index].name.clone())
            .collect();
        let collider_sources: Vec<Vec<String>> = robot
            .links
            .iter()
            .map(|l| self.lumped.collision_sources[l.urdf_link_index].clone())
            .collect();
        for (i, l) in robot.links.iter().enumerate() {
            if l.colliders.len() != collider_sources[i].len() {
                return Err(invalid(format!(
                    "link `{}`: {} collision shapes were built from {} collision elements",
                    link_names[i],
                    l.colliders.len(),
                    collider_sources[i].len()
                )));
            }
        }
        let joint_names: Vec<String> = robot
            .joints
            .iter()
            .map(|j| self.lumped.robot.joints[j.urdf_joint_index].name.clone())
            .collect();
        let handles = robot.insert_using_impulse_joints(
            &mut world.bodies,
            &mut world.colliders,
            &mut world.impulse_joints,
        );

        let by_link: BTreeMap<&str, usize> = link_names
            .iter()
            .enumerate()
            .map(|(i, n)| (n.as_str(), i))
            .collect();
        let chassis_index = *by_link.get(config.base_link.as_str()).ok_or_else(|| {
            invalid(format!(
                "the base link `{}` was not built",
                config.base_link
            ))
        })?;
        let chassis = handles.links[chassis_index].body;

        let mut wheel_bodies = Vec::new();
        let mut wheels = Vec::new();
        for name in [&config.left_wheel_joint, &config.right_wheel_joint] {
            let k = joint_names
                .iter()
                .position(|n| n == name)
                .ok_or_else(|| invalid(format!("the drive joint `{name}` was not built")))?;
            let jh = &handles.joints[k];
            let joint = world
                .impulse_joints
                .get(jh.joint)
                .ok_or_else(|| invalid(format!("the drive joint `{name}` was not inserted")))?;
            let axis = joint.data.local_frame1.rotation * Vector::X;
            if axis.y.abs() < 0.9 {
                return Err(invalid(format!(
                    "the drive joint `{name}` turns about {:?} in the base frame; a drive \
                     wheel's axle must point sideways (along y)",
                    [axis.x, axis.y, axis.z]
                )));
            }
            let effort = self
                .joint(name)
                .map(|j| j.limit.effort)
                .filter(|e| e.is_finite() && *e > 0.0)
                .unwrap_or(config.default_max_torque_nm);
            wheel_bodies.push(jh.link2);
            wheels.push(Wheel {
                body: jh.link2,
                joint: jh.joint,
                axis_in_chassis: axis,
                forward_sign: f64::from(axis.y.signum()),
                max_torque_nm: effort,
            });
        }

        let body_groups = InteractionGroups::new(
            groups::CHAIR,
            groups::GROUND.union(groups::OBSTACLE),
            InteractionTestMode::And,
        );
        for (i, link) in handles.links.iter().enumerate() {
            let is_wheel = wheel_bodies.contains(&link.body);
            for (c, ch) in link.colliders.iter().enumerate() {
                let Some(collider) = world.colliders.get_mut(ch.handle) else {
                    continue;
                };
                let source = &collider_sources[i][c];
                // The part's index, plus one, tells the collision events which part touched
                // (obstacles keep 0).
                if let Some(k) = self
                    .parts
                    .iter()
                    .position(|p| p.link == link_names[i] && p.index == c)
                {
                    collider.user_data = k as u128 + 1;
                }
                collider.set_collision_groups(body_groups);
                if is_wheel {
                    // The wheel's own shape meets walls and furniture; the ground is met by
                    // the tyre contact added below.
                    collider.set_friction(config.body_friction as f32);
                    collider.set_collision_groups(InteractionGroups::new(
                        groups::CHAIR,
                        groups::OBSTACLE,
                        InteractionTestMode::And,
                    ));
                } else if config.caster_links.iter().any(|s| s == source) {
                    collider.set_friction(0.0);
                    collider.set_friction_combine_rule(CoefficientCombineRule::Min);
                } else {
                    collider.set_friction(config.body_friction as f32);
                }
            }
            if is_wheel {
                // The tyre's contact with the floor: a sphere of the tyre's radius at the hub
                // touches a flat floor at the same point under the axle as the wheel's
                // cylinder, but rolls without the judder and sideways creep that the
                // cylinder-on-box contact showed. It meets only the ground, so the sphere's
                // sides never widen the chair against walls.
                let tyre = ColliderBuilder::ball(geometry.wheel_radius_m as f32)
                    .density(0.0)
                    .friction(config.tyre_friction as f32)
                    .collision_groups(InteractionGroups::new(
                        groups::TYRE,
                        groups::GROUND,
                        InteractionTestMode::And,
                    ))
                    .build();
                world
                    .colliders
                    .insert_with_parent(tyre, link.body, &mut world.bodies);
            }
        }
        let [left, right]: [Wheel; 2] = wheels
            .try_into()
            .map_err(|_| invalid("expected two drive wheels".into()))?;
        let chair = Wheelchair {
            chassis,
            wheels: [left, right],
            geometry,
            config: config.clone(),
            target: DriveCommand::default(),
            current: DriveCommand::default(),
            odometry: pose,
        };
        chair.apply_motors(world);
        Ok(chair)
    }
}

impl Wheelchair {
    /// Moves the limited command one control period toward the target and hands the wheel
    /// speeds to the motors.
    pub fn control(&mut self, world: &mut PhysicsWorld, dt_s: f64) {
        self.current = self.config.limits.step(self.current, self.target, dt_s);
        self.apply_motors(world);
    }

    fn apply_motors(&self, world: &mut PhysicsWorld) {
        let r = self.geometry.wheel_radius_m;
        let half_track = 0.5 * self.geometry.track_m;
        let v = self.current.linear_mps;
        let w = self.current.angular_radps;
        let speeds = [(v - w * half_track) / r, (v + w * half_track) / r];
        let moving = v != 0.0 || w != 0.0;
        for (wheel, speed) in self.wheels.iter().zip(speeds) {
            if let Some(joint) = world.impulse_joints.get_mut(wheel.joint, moving) {
                joint
                    .data
                    .set_motor_velocity(
                        JointAxis::AngX,
                        (wheel.forward_sign * speed) as f32,
                        self.config.motor_gain as f32,
                    )
                    .set_motor_max_force(JointAxis::AngX, wheel.max_torque_nm as f32);
            }
        }
    }

    /// The wheels' rolling speeds (left, right), m/s, measured from their rotation relative to
    /// the chassis, as wheel encoders would.
    pub fn wheel_speeds_mps(&self, world: &PhysicsWorld) -> [f64; 2] {
        let Some(chassis) = world.bodies.get(self.chassis) else {
            return [0.0; 2];
        };
        let rot = *chassis.rotation();
        let w_chassis = chassis.angvel();
        self.wheels.map(|wheel| {
            let w_wheel = world
                .bodies
                .get(wheel.body)
                .map_or(w_chassis, |b| b.angvel());
            let axis = rot * wheel.axis_in_chassis;
            let rate = f64::from((w_wheel - w_chassis).dot(axis));
            wheel.forward_sign * rate * self.geometry.wheel_radius_m
        })
    }

    /// Integrates the odometry over one step of `dt_s` seconds from the wheel speeds.
    pub fn integrate_odometry(&mut self, world: &PhysicsWorld, dt_s: f64) {
        let [vl, vr] = self.wheel_speeds_mps(world);
        let v = 0.5 * (vl + vr);
        let w = (vr - vl) / self.geometry.track_m;
        let mid = self.odometry.yaw_rad + 0.5 * w * dt_s;
        self.odometry.x_m += v * dt_s * mid.cos();
        self.odometry.y_m += v * dt_s * mid.sin();
        self.odometry.yaw_rad = wrap_angle(self.odometry.yaw_rad + w * dt_s);
    }

    /// The ground-truth pose of the base link.
    pub fn pose(&self, world: &PhysicsWorld) -> Pose2 {
        let Some(body) = world.bodies.get(self.chassis) else {
            return Pose2::default();
        };
        let t = body.translation();
        let forward = *body.rotation() * Vector::X;
        Pose2 {
            x_m: f64::from(t.x),
            y_m: f64::from(t.y),
            yaw_rad: f64::from(forward.y).atan2(f64::from(forward.x)),
        }
    }
}

/// An angle wrapped into (-pi, pi].
pub fn wrap_angle(a: f64) -> f64 {
    let two_pi = std::f64::consts::TAU;
    let mut r = a.rem_euclid(two_pi);
    if r > std::f64::consts::PI {
        r -= two_pi;
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_limiter_ramps_at_the_acceleration_limit() {
        let limits = DriveLimits::default();
        let mut c = DriveCommand::default();
        let target = DriveCommand::new(5.0, -3.0);
        for _ in 0..60 {
            c = limits.step(c, target, 1.0 / 60.0);
        }
        // One second at 0.8 m/s^2 reaches 0.8 m/s; the turn rate saturates at -1 rad/s.
        assert!((c.linear_mps - 0.8).abs() < 1e-9, "{c:?}");
        assert!((c.angular_radps + 1.0).abs() < 1e-9, "{c:?}");
        for _ in 0..120 {
            c = limits.step(c, target, 1.0 / 60.0);
        }
        assert!((c.linear_mps - 1.0).abs() < 1e-9);
        let stop = limits.step(c, DriveCommand::new(f64::NAN, 0.0), 1.0 / 60.0);
        assert!(stop.linear_mps < c.linear_mps);
    }

    #[test]
    fn angles_wrap() {
        assert!((wrap_angle(3.0 * std::f64::consts::PI) - std::f64::consts::PI).abs() < 1e-12);
        assert!((wrap_angle(-0.5) + 0.5).abs() < 1e-12);
    }
}
