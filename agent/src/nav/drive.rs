//! The drive loop: plan into the room, follow the plan in the physics world, notice being
//! blocked (a new collision, or no progress for a while), back off and replan, and report what
//! happened with the pose trace for recording.

use serde::{Deserialize, Serialize};
use sim::{DriveCommand, Pose2, SimError, SimWorld};

use super::NavError;
use super::follow::{FollowMode, FollowerConfig, PathFollower};
use super::footprint::FootprintCheck;
use super::grid::GridMap;
use super::guard::{Guard, GuardConfig, GuardVerdict};
use super::plan::{GridClearance, Planner, PlannerConfig, grid_clearance, shortest_path_m};
use super::room::{Footprint, RoomGoal, segment_projection};

/// How the drive loop plans, follows and gives up.
#[derive(Debug, Clone, PartialEq)]
pub struct DriveConfig {
    /// The planner's configuration.
    pub planner: PlannerConfig,
    /// The path follower's configuration.
    pub follower: FollowerConfig,
    /// How far inside the room's footprint the goal cells lie (from its edges, so past the
    /// door), metres. Default 0.75, so that the whole chair (0.62 m ahead of its axle, 0.48 m
    /// behind) is in the room when it stops.
    pub room_margin_m: f64,
    /// The chair has reached the room when its reference point lies inside the footprint at
    /// least this far from its edges, metres (or within the follower's goal tolerance of the
    /// path's end). Default 0.6. Where the room's furniture leaves no such pose the chair can
    /// drive to (a closet, a small bathroom entered the only way its door allows), the chair has
    /// also reached it when it can get no deeper, blocked by the guard or making no progress,
    /// with its whole outline inside the footprint ([`INSIDE_MARGIN_M`]): the chair is in the
    /// room, as far as it fits.
    pub arrive_depth_m: f64,
    /// Simulated time allowed for the drive, seconds. Default 120.
    pub time_limit_s: f64,
    /// How many times the loop may replan after being blocked before it gives up. Default 4.
    pub max_replans: u32,
    /// The chair counts as blocked when the path left has not shrunk by `stall_progress_m` for
    /// this long, seconds. Default 6.
    pub stall_time_s: f64,
    /// The progress along the path that resets the stall timer, metres. Default 0.15.
    pub stall_progress_m: f64,
    /// After a collision, how long the chair backs away before replanning, seconds. Default 1.0.
    pub backoff_s: f64,
    /// The reverse speed while backing away, m/s. Default 0.2.
    pub backoff_speed_mps: f64,
    /// How often the pose trace records the pose, Hz (the last pose is always recorded).
    /// Default 10.
    pub trace_rate_hz: f64,
    /// The footprint guard between the follower and the wheels; it checks the planner's chair
    /// outline ([`PlannerConfig::footprint`]), and passes every command without one.
    pub guard: GuardConfig,
    /// How long the guard may hold the chair stopped before the drive counts as blocked (and
    /// backs off and replans), seconds. Default 1.0.
    pub guard_block_s: f64,
}

impl Default for DriveConfig {
    fn default() -> Self {
        Self {
            planner: PlannerConfig::default(),
            follower: FollowerConfig::default(),
            room_margin_m: 0.75,
            arrive_depth_m: 0.6,
            time_limit_s: 120.0,
            max_replans: 4,
            stall_time_s: 6.0,
            stall_progress_m: 0.15,
            backoff_s: 1.0,
            backoff_speed_mps: 0.2,
            trace_rate_hz: 10.0,
            guard: GuardConfig::default(),
            guard_block_s: 1.0,
        }
    }
}

impl DriveConfig {
    /// Checks every field's range.
    pub fn validate(&self) -> Result<(), NavError> {
        self.follower.validate()?;
        self.guard.validate()?;
        let positive = [
            ("DriveConfig::guard_block_s", self.guard_block_s),
            ("DriveConfig::time_limit_s", self.time_limit_s),
            ("DriveConfig::stall_time_s", self.stall_time_s),
            ("DriveConfig::trace_rate_hz", self.trace_rate_hz),
        ];
        NavError::check_positive(&positive)?;
        let non_negative = [
            ("DriveConfig::room_margin_m", self.room_margin_m),
            ("DriveConfig::arrive_depth_m", self.arrive_depth_m),
            ("DriveConfig::stall_progress_m", self.stall_progress_m),
            ("DriveConfig::backoff_s", self.backoff_s),
            ("DriveConfig::backoff_speed_mps", self.backoff_speed_mps),
        ];
        NavError::check_non_negative(&non_negative)?;
        Ok(())
    }

    /// The clearance a cell needs for the chair to turn in place on it: the planner's chair
    /// outline's turning radius and the guard's margin, metres (0 without an outline).
    pub fn turn_clearance_m(&self) -> f64 {
        self.planner
            .footprint
            .as_ref()
            .map_or(0.0, |s| s.turn_radius_m() + self.guard.margin_m)
    }
}

/// Why a drive ended without reaching the room.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum DriveFailure {
    /// No path into the room from where the chair stood (at the start or at a replan). A
    /// replan leaves out every tight passage where the guard held the chair three times (a door
    /// narrower than the chair can track through), so such a door ends here, not in `Stuck`.
    NoPath,
    /// The chair kept colliding: a collision came after the last replan allowed.
    CollisionStop,
    /// The chair stopped making progress after the last replan allowed.
    Stuck,
    /// The time limit ran out.
    Timeout,
    /// The room has no pose where a drive into it ends (a goal cell, or the arrival depth)
    /// that the chair's footprint fits with the guard's margin, whichever way it faces
    /// ([`RoomGoal::holds_chair`]): a closet or a toilet smaller than the chair. Decided before
    /// the chair moves.
    RoomTooSmall,
}

/// One recorded pose.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TracePoint {
    /// Time since the drive began, seconds.
    pub t_s: f64,
    /// x, metres.
    pub x_m: f64,
    /// y, metres.
    pub y_m: f64,
    /// Heading, radians.
    pub yaw_rad: f64,
}

impl TracePoint {
    fn new(t_s: f64, p: Pose2) -> Self {
        Self {
            t_s,
            x_m: p.x_m,
            y_m: p.y_m,
            yaw_rad: p.yaw_rad,
        }
    }
}

/// What the drive loop was doing at a step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DrivePhase {
    /// Driving along the path.
    Following,
    /// Stopped, turning toward the path.
    TurningInPlace,
    /// Driving the last stretch of the path into the room.
    Arriving,
    /// Reversing away from an obstacle after a contact.
    BackingOff,
    /// Standing still: braking before a replan, or held by the safety stop.
    Stopping,
}

impl DrivePhase {
    /// The name written in files.
    pub fn name(self) -> &'static str {
        match self {
            DrivePhase::Following => "following",
            DrivePhase::TurningInPlace => "turning_in_place",
            DrivePhase::Arriving => "arriving",
            DrivePhase::BackingOff => "backing_off",
            DrivePhase::Stopping => "stopping",
        }
    }
}

/// A step at which the chair started touching a wall or furniture.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ContactEvent {
    /// Time since the drive began, seconds (after the step).
    pub t_s: f64,
    /// The chair's pose after the step.
    pub pose: TracePoint,
    /// The chair's forward speed before the step (from its wheels), m/s.
    pub speed_mps: f64,
    /// The chair's turn rate before the step (from its wheels), rad/s.
    pub turn_radps: f64,
    /// What the drive loop was doing.
    pub phase: DrivePhase,
    /// The contacts that started at this step.
    pub starts: u64,
    /// The chair's parts that started touching: bit k is part k of the world's chair
    /// ([`DriveWorld::contact_parts`]).
    pub parts: u64,
}

/// What a drive did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DriveOutcome {
    /// Whether the chair reached the room.
    pub reached: bool,
    /// Why it did not, when it did not.
    pub failure: Option<DriveFailure>,
    /// The distance the chair travelled, from its ground-truth poses at every step, metres.
    pub path_length_m: f64,
    /// The length of the first plan, metres (0 when there was none).
    pub planned_length_m: f64,
    /// The reference length for SPL ([`shortest_path_m`]): from the start pose to the nearest
    /// free cell at the arrival depth inside the room, metres; `None` when no path exists.
    pub shortest_path_m: Option<f64>,
    /// How many times the chair started touching a wall or furniture during the drive.
    pub collisions: u64,
    /// Simulated time the drive took, seconds.
    pub sim_time_s: f64,
    /// How many times the loop replanned.
    pub replans: u32,
    /// The last pose.
    pub final_pose: TracePoint,
    /// The poses at `trace_rate_hz`, first and last included.
    pub trace: Vec<TracePoint>,
    /// Every plan's polyline, metres, in the order planned.
    pub plans: Vec<Vec<[f64; 2]>>,
    /// Every step at which a contact started, in time order.
    #[serde(default)]
    pub contacts: Vec<ContactEvent>,
}

impl DriveOutcome {
    /// Success weighted by path length: `l / max(p, l)` when the room was reached (l the
    /// shortest path, p the travelled length), else 0.
    pub fn spl(&self) -> f64 {
        match (self.reached, self.shortest_path_m) {
            (true, Some(l)) => {
                let p = self.path_length_m.max(l);
                if p > 0.0 { l / p } else { 1.0 }
            }
            _ => 0.0,
        }
    }
}

/// What the drive loop reads of and does to a world with a chair in it: [`SimWorld`] itself, or
/// a [`super::tree::TreeWorld`] that replays the steps an earlier drive from the same start
/// already took with the same commands.
pub trait DriveWorld {
    /// The chair's pose ([`SimWorld::pose`]).
    fn pose(&self) -> Option<Pose2>;
    /// The chair's wheel speeds as a drive command ([`SimWorld::wheel_velocity`]).
    fn wheel_velocity(&self) -> Option<DriveCommand>;
    /// Collisions so far ([`SimWorld::collisions`]).
    fn collisions(&self) -> u64;
    /// The chair's parts that started touching during the last step
    /// ([`SimWorld::contact_parts`]).
    fn contact_parts(&self) -> u64;
    /// Simulated time, seconds ([`SimWorld::time_s`]).
    fn time_s(&self) -> f64;
    /// Sets the command of the next steps ([`SimWorld::set_command`]).
    fn set_command(&mut self, command: DriveCommand) -> Result<(), SimError>;
    /// Advances one time step ([`SimWorld::step`]).
    fn step(&mut self);
}

impl DriveWorld for SimWorld {
    fn pose(&self) -> Option<Pose2> {
        SimWorld::pose(self)
    }

    fn wheel_velocity(&self) -> Option<DriveCommand> {
        SimWorld::wheel_velocity(self)
    }

    fn collisions(&self) -> u64 {
        SimWorld::collisions(self)
    }

    fn contact_parts(&self) -> u64 {
        SimWorld::contact_parts(self)
    }

    fn time_s(&self) -> f64 {
        SimWorld::time_s(self)
    }

    fn set_command(&mut self, command: DriveCommand) -> Result<(), SimError> {
        SimWorld::set_command(self, command)
    }

    fn step(&mut self) {
        SimWorld::step(self);
    }
}

/// The path left below which following the path counts as arriving, metres.
const ARRIVING_M: f64 = 1.5;

/// How far inside the room's footprint every point of the chair's sampled outline must lie
/// for a chair that can get no deeper to count as in the room, metres: half the outline's
/// sample spacing ([`super::footprint::SAMPLE_SPACING_M`]), so that no stretch of the outline
/// between two samples crosses a straight edge of the room.
pub const INSIDE_MARGIN_M: f64 = 0.02;

enum Phase {
    Following,
    BackingOff { until_s: f64 },
}

/// Drives the world's wheelchair into the room with the given footprint, on the given occupancy
/// grid, until it arrives, fails or runs out of time.
///
/// The world is stepped at its own rate; the follower runs every step. Failures of the drive
/// (no path, collisions, being stuck, the time limit) are data in the outcome; errors are for
/// unusable inputs: a bad configuration or footprint, or a world without a chair.
pub fn drive_to_room<G: GridMap + ?Sized>(
    world: &mut SimWorld,
    grid: &G,
    footprint: &Footprint,
    config: &DriveConfig,
) -> Result<DriveOutcome, NavError> {
    let clearance = grid_clearance(grid, &config.planner);
    drive_to_room_with(world, grid, clearance, footprint, config, true)
}

/// [`drive_to_room`] with the grid's clearance already computed for `config.planner`
/// ([`grid_clearance`]), and the shortest-path reference only when `reference` is true (else
/// `shortest_path_m` is `None`): the drive itself is the same.
pub fn drive_to_room_with<G: GridMap + ?Sized, W: DriveWorld + ?Sized>(
    world: &mut W,
    grid: &G,
    clearance: Option<GridClearance>,
    footprint: &Footprint,
    config: &DriveConfig,
    reference: bool,
) -> Result<DriveOutcome, NavError> {
    config.validate()?;
    // The goal cells leave the chair room to turn in place, where the room has such cells.
    let room = RoomGoal::with_room_to_turn(
        grid,
        footprint.clone(),
        config.room_margin_m,
        config.turn_clearance_m(),
    )?;
    // The reference length ends where success is declared (at the arrival depth), not at the
    // deeper goal cells the plan aims for so that arrival is certain to trigger.
    let reference_room = if reference {
        Some(RoomGoal::new(
            grid,
            footprint.clone(),
            config.arrive_depth_m,
        )?)
    } else {
        None
    };
    let start = world.pose().ok_or(NavError::NoWheelchair)?;
    let t0 = world.time_s();
    let c0 = world.collisions();
    let trace_period_s = 1.0 / config.trace_rate_hz;

    let mut out = DriveOutcome {
        reached: false,
        failure: None,
        path_length_m: 0.0,
        planned_length_m: 0.0,
        shortest_path_m: reference_room
            .and_then(|goal| shortest_path_m(grid, [start.x_m, start.y_m], &goal).ok()),
        collisions: 0,
        sim_time_s: 0.0,
        replans: 0,
        final_pose: TracePoint::new(0.0, start),
        trace: vec![TracePoint::new(0.0, start)],
        plans: Vec::new(),
        contacts: Vec::new(),
    };
    let check = config
        .planner
        .footprint
        .as_ref()
        .and_then(|shape| FootprintCheck::new(grid, shape));
    let room = match &check {
        Some(check) => {
            let room = room.fitted_to_chair(grid, check, config.guard.margin_m);
            if !room.holds_chair(grid, check, config.arrive_depth_m, config.guard.margin_m) {
                out.failure = Some(DriveFailure::RoomTooSmall);
                return Ok(out);
            }
            room
        }
        None => room,
    };
    let mut planner = Planner::with_clearance(grid, config.planner.clone(), clearance);
    let mut follower = match plan_follower(&mut planner, start, &room, &config.follower)? {
        Some((f, len)) => {
            out.planned_length_m = len;
            out.plans.push(f.points().to_vec());
            f
        }
        None => {
            out.failure = Some(DriveFailure::NoPath);
            return Ok(out);
        }
    };

    let guard = Guard::new(config.guard.clone(), check.clone());
    // Since when the guard has held the chair stopped while following, seconds.
    let mut held_since_s: Option<f64> = None;
    // The tight places ahead of the chair where the guard held it.
    let mut held_at: Vec<[f64; 2]> = Vec::new();
    let mut phase = Phase::Following;
    let mut seen_collisions = c0;
    let mut best_remaining = f64::INFINITY;
    let mut best_at_s = 0.0;
    let mut next_trace_s = trace_period_s;
    let mut pose = start;
    loop {
        let t = world.time_s() - t0;
        if t >= next_trace_s {
            out.trace.push(TracePoint::new(t, pose));
            next_trace_s += trace_period_s;
        }
        let depth = room.footprint().depth_m([pose.x_m, pose.y_m]);
        if depth >= config.arrive_depth_m {
            out.reached = true;
            break;
        }
        if t >= config.time_limit_s {
            out.failure = Some(DriveFailure::Timeout);
            break;
        }
        let collisions_now = world.collisions();
        let new_collision = collisions_now > seen_collisions;
        seen_collisions = collisions_now;

        let moving = world.wheel_velocity().unwrap_or_default();
        let mut step_phase = DrivePhase::Stopping;
        let command = match phase {
            Phase::BackingOff { until_s } if t < until_s => {
                let (cmd, verdict) = guard.command(
                    pose,
                    moving,
                    DriveCommand::new(-config.backoff_speed_mps, 0.0),
                );
                if verdict != GuardVerdict::Stopped {
                    step_phase = DrivePhase::BackingOff;
                }
                cmd
            }
            Phase::BackingOff { .. } => {
                // Backed away: plan again from here.
                match plan_follower(&mut planner, pose, &room, &config.follower)? {
                    Some((f, _)) => {
                        out.plans.push(f.points().to_vec());
                        follower = f;
                    }
                    None => {
                        out.failure = Some(DriveFailure::NoPath);
                        break;
                    }
                }
                phase = Phase::Following;
                best_remaining = f64::INFINITY;
                best_at_s = t;
                held_since_s = None;
                DriveCommand::default()
            }
            Phase::Following => {
                let speed = world.wheel_velocity().map_or(0.0, |v| v.linear_mps);
                let step = follower.step(pose, speed);
                if step.mode == FollowMode::Arrived {
                    out.reached = true;
                    break;
                }
                if step.remaining_m < best_remaining - config.stall_progress_m {
                    best_remaining = step.remaining_m;
                    best_at_s = t;
                }
                let stalled = t - best_at_s > config.stall_time_s;
                let held = held_since_s.is_some_and(|s| t - s > config.guard_block_s);
                if new_collision || stalled || held {
                    // Blocked with the whole chair in the room: as far in as it fits.
                    let inside = || {
                        config.planner.footprint.as_ref().is_some_and(|shape| {
                            room.footprint().holds_outline(shape, pose, INSIDE_MARGIN_M)
                        })
                    };
                    if !new_collision && inside() {
                        out.reached = true;
                        break;
                    }
                    if out.replans >= config.max_replans {
                        out.failure = Some(if new_collision {
                            DriveFailure::CollisionStop
                        } else {
                            DriveFailure::Stuck
                        });
                        break;
                    }
                    out.replans += 1;
                    if held
                        && !new_collision
                        && let Some(check) = &check
                        && let Some(spot) = tight_spot_ahead(follower.points(), pose, check)
                    {
                        // Held a third time at the same tight passage: the chair cannot track
                        // through it. Plan around it, or find that no way is left.
                        let near =
                            |p: &[f64; 2]| (p[0] - spot[0]).hypot(p[1] - spot[1]) <= BLOCK_RADIUS_M;
                        if held_at.iter().filter(|p| near(p)).count() >= 2 {
                            planner.block_disc(spot, BLOCK_RADIUS_M);
                        }
                        held_at.push(spot);
                    }
                    held_since_s = None;
                    // After a contact, or held by the guard facing an obstacle, the chair backs
                    // away before it plans again; a stalled chair plans from where it stands.
                    phase = Phase::BackingOff {
                        until_s: t + if new_collision || held {
                            config.backoff_s
                        } else {
                            0.0
                        },
                    };
                    DriveCommand::default()
                } else {
                    let (cmd, verdict) = guard.command(pose, moving, step.command);
                    if verdict == GuardVerdict::Stopped {
                        held_since_s.get_or_insert(t);
                    } else {
                        held_since_s = None;
                        step_phase = match step.mode {
                            FollowMode::TurningInPlace => DrivePhase::TurningInPlace,
                            _ if step.remaining_m < ARRIVING_M => DrivePhase::Arriving,
                            _ => DrivePhase::Following,
                        };
                    }
                    cmd
                }
            }
        };
        let before = world.collisions();
        world.set_command(command)?;
        world.step();
        let next = world.pose().ok_or(NavError::NoWheelchair)?;
        out.path_length_m += next.distance_m(&pose);
        pose = next;
        let starts = world.collisions() - before;
        if starts > 0 {
            out.contacts.push(ContactEvent {
                t_s: world.time_s() - t0,
                pose: TracePoint::new(world.time_s() - t0, pose),
                speed_mps: moving.linear_mps,
                turn_radps: moving.angular_radps,
                phase: step_phase,
                starts,
                parts: world.contact_parts(),
            });
        }
    }
    world.set_command(DriveCommand::default())?;
    out.collisions = world.collisions() - c0;
    out.sim_time_s = world.time_s() - t0;
    out.final_pose = TracePoint::new(out.sim_time_s, pose);
    if out.trace.last().is_none_or(|p| p.t_s < out.sim_time_s) {
        out.trace.push(out.final_pose);
    }
    Ok(out)
}

/// How far along the path ahead of a held chair [`tight_spot_ahead`] looks, metres.
const LOOK_AHEAD_M: f64 = 1.5;
/// The footprint clearance below which the tightest place ahead of a held chair is taken out of
/// later plans, metres: what a door of 0.80 m (the accessibility minimum) leaves the chair, aligned
/// and centred, on either side, less the half cell the path may lie off its middle.
const TIGHT_M: f64 = 0.055;
/// The radius of the place taken out, metres: a door's frame on either side of the path.
const BLOCK_RADIUS_M: f64 = 0.2;

/// The tightest place on the path within [`LOOK_AHEAD_M`] ahead of the chair, when the chair,
/// standing on the path facing along it, keeps less than [`TIGHT_M`] of footprint clearance
/// somewhere there: the path's point nearest an obstacle (a door's middle), else `None`.
fn tight_spot_ahead(
    path: &[[f64; 2]],
    pose: Pose2,
    check: &FootprintCheck<'_>,
) -> Option<[f64; 2]> {
    if path.len() < 2 {
        return None;
    }
    // The segment nearest the chair, and the point on it.
    let at = [pose.x_m, pose.y_m];
    let (mut seg, mut t0, mut best) = (0, 0.0, f64::INFINITY);
    for (i, w) in path.windows(2).enumerate() {
        let (d, t) = segment_projection(at, w[0], w[1]);
        if d < best {
            (seg, t0, best) = (i, t, d);
        }
    }
    let mut tight = f64::INFINITY;
    let mut worst: Option<(f64, [f64; 2])> = None;
    let mut walked = 0.0;
    let step = 0.05;
    'path: for (i, w) in path.windows(2).enumerate().skip(seg) {
        let (a, b) = (w[0], w[1]);
        let len = (b[0] - a[0]).hypot(b[1] - a[1]);
        if len <= 1e-9 {
            continue;
        }
        let yaw = (b[1] - a[1]).atan2(b[0] - a[0]);
        let mut u = if i == seg { t0 * len } else { 0.0 };
        while u <= len {
            let p = [
                a[0] + (b[0] - a[0]) * u / len,
                a[1] + (b[1] - a[1]) * u / len,
            ];
            tight = tight.min(check.clearance_m(Pose2::new(p[0], p[1], yaw)));
            let c = check.point_m(p[0], p[1]);
            if worst.is_none_or(|(w, _)| c < w) {
                worst = Some((c, p));
            }
            walked += step;
            if walked > LOOK_AHEAD_M {
                break 'path;
            }
            u += step;
        }
    }
    worst.filter(|_| tight < TIGHT_M).map(|(_, p)| p)
}

/// A follower of a new plan from `pose`, with the plan's length; `None` when there is no path
/// (the start is blocked or no goal cell is reachable). Other errors pass through.
fn plan_follower<G: GridMap + ?Sized>(
    planner: &mut Planner<'_, G>,
    pose: Pose2,
    room: &RoomGoal,
    config: &FollowerConfig,
) -> Result<Option<(PathFollower, f64)>, NavError> {
    match planner.plan([pose.x_m, pose.y_m], room) {
        Ok(plan) => {
            let len = plan.length_m;
            Ok(Some((
                PathFollower::new(plan.waypoints, config.clone())?,
                len,
            )))
        }
        Err(
            NavError::NoPath { .. }
            | NavError::StartBlocked { .. }
            | NavError::StartOutsideGrid { .. },
        ) => Ok(None),
        Err(e) => Err(e),
    }
}
