//! The footprint guard between the path follower and the wheels: it slows the chair near
//! obstacles and refuses any command after which the chair could not stop without touching.
//!
//! Two rules, both on the chair's outline from the URDF ([`ChairShape`]) against the grid's
//! distance field ([`FootprintCheck`]):
//!
//! - **Regulation** (as in regulated pure pursuit, Macenski et al., "Regulated pure pursuit for
//!   robot path tracking", Autonomous Robots 2023): the forward speed is scaled by the
//!   footprint's clearance, linearly from full speed at `slow_clearance_m` down to
//!   `slow_speed_fraction` of it at no clearance, with the turn rate scaled alike so the
//!   curvature stays.
//! - **The last-line stop** (as a collision monitor's "approach" model): a command is accepted
//!   only when the chair, holding it for `hold_s` and then braking at the drive's acceleration
//!   limits ([`sim::DriveLimits`], the same limiter the simulated chair obeys), keeps at least
//!   `margin_m` of footprint clearance at every predicted pose, or, where the chair already
//!   stands closer, gets no closer and never below `floor_m` (without the floor, a chair inside
//!   the margin could close in a few millimetres a command, each within the check's noise).
//!   Otherwise the same command at a lower speed is tried, then a stop. Since the check includes
//!   braking, a chair that stops at once after any accepted command stays clear, whatever comes
//!   next.
//!
//! The prediction integrates a unicycle at `predict_step_s`, short enough (a few centimetres
//! at the chair's top speed) that the footprint check's sampling holds between poses.

use sim::{DriveCommand, DriveLimits, Pose2};

use super::NavError;
use super::footprint::FootprintCheck;

/// How the guard slows and stops the chair.
#[derive(Debug, Clone, PartialEq)]
pub struct GuardConfig {
    /// Whether the guard acts at all (off: the follower's commands pass unchanged). Default
    /// true.
    pub enabled: bool,
    /// The footprint clearance a predicted pose must keep, metres. Default 0.03: above the
    /// footprint check's own error (about a centimetre) and the physics' contact skin.
    pub margin_m: f64,
    /// The footprint clearance no predicted pose may go below, even from a pose inside the
    /// margin, metres. Default 0.02: the chair's body leans a little on its tyres and casters
    /// when it turns or brakes, and its seat, half a metre up, then reaches about 2 cm beyond the
    /// outline the check places on the floor (seen in doors of 0.72 to 0.76 m, where it touched
    /// the frame with the floor at 1 cm).
    pub floor_m: f64,
    /// The footprint clearance below which the speed is regulated down, metres. Default 0.3.
    pub slow_clearance_m: f64,
    /// The share of the commanded speed kept at no clearance. Default 0.3.
    pub slow_speed_fraction: f64,
    /// How long a command is assumed held before braking begins, seconds: the control period
    /// and a reserve for the motors' lag. Default 0.25.
    pub hold_s: f64,
    /// The time step of the prediction, seconds. Default 0.05 (4 cm at 0.8 m/s).
    pub predict_step_s: f64,
    /// The drive's speed and acceleration limits the prediction brakes with. Default the
    /// simulated chair's ([`DriveLimits::default`]).
    pub limits: DriveLimits,
    /// The reverse speed of a turn made while creeping back, when a turn in place is refused,
    /// m/s. Default 0.1.
    pub creep_back_mps: f64,
}

impl Default for GuardConfig {
    fn default() -> Self {
        Self {
            enabled: true,
            margin_m: 0.03,
            floor_m: 0.02,
            slow_clearance_m: 0.3,
            slow_speed_fraction: 0.3,
            hold_s: 0.25,
            predict_step_s: 0.05,
            limits: DriveLimits::default(),
            creep_back_mps: 0.1,
        }
    }
}

impl GuardConfig {
    /// Checks every field's range.
    pub fn validate(&self) -> Result<(), NavError> {
        let positive = [
            ("GuardConfig::predict_step_s", self.predict_step_s),
            (
                "GuardConfig::limits.max_linear_accel_mps2",
                self.limits.max_linear_accel_mps2,
            ),
            (
                "GuardConfig::limits.max_angular_accel_radps2",
                self.limits.max_angular_accel_radps2,
            ),
        ];
        NavError::check_positive(&positive)?;
        let non_negative = [
            ("GuardConfig::margin_m", self.margin_m),
            ("GuardConfig::floor_m", self.floor_m),
            ("GuardConfig::slow_clearance_m", self.slow_clearance_m),
            ("GuardConfig::hold_s", self.hold_s),
            ("GuardConfig::creep_back_mps", self.creep_back_mps),
        ];
        NavError::check_non_negative(&non_negative)?;
        if !(self.slow_speed_fraction.is_finite()
            && (0.0..=1.0).contains(&self.slow_speed_fraction))
        {
            return Err(NavError::config(
                "GuardConfig::slow_speed_fraction",
                self.slow_speed_fraction,
                "a number in [0, 1]",
            ));
        }
        Ok(())
    }
}

/// What the guard did to a command.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GuardVerdict {
    /// The command passed (perhaps regulated down near obstacles).
    Clear,
    /// The command was refused; a slower one passed.
    Slowed,
    /// Every candidate was refused: the guard commands a stop.
    Stopped,
}

/// The guard of one drive on one grid.
#[derive(Debug, Clone)]
pub struct Guard<'g> {
    config: GuardConfig,
    check: Option<FootprintCheck<'g>>,
}

/// The speed fractions tried, in order, when a command is refused.
const FRACTIONS: [f64; 4] = [1.0, 0.5, 0.25, 0.1];

/// Clearance losses smaller than this, metres, count as none when the chair already stands
/// inside the margin: the check's own noise between two nearby poses.
const NOISE_M: f64 = 0.005;

/// The clearance loss allowed to a chair already below the floor: a millimetre, so that it
/// moves away and does not creep closer a few millimetres a command.
const FLOOR_NOISE_M: f64 = 0.001;

impl<'g> Guard<'g> {
    /// A guard with the footprint check `check` (`None`: the grid knows no distances, and the
    /// guard passes every command).
    pub fn new(config: GuardConfig, check: Option<FootprintCheck<'g>>) -> Self {
        Self { config, check }
    }

    /// The footprint's clearance at `pose`, metres (infinite without a check).
    pub fn clearance_m(&self, pose: Pose2) -> f64 {
        self.check
            .as_ref()
            .map_or(f64::INFINITY, |c| c.clearance_m(pose))
    }

    /// The command to send instead of `wanted`, for the chair at `pose` moving at `current`.
    pub fn command(
        &self,
        pose: Pose2,
        current: DriveCommand,
        wanted: DriveCommand,
    ) -> (DriveCommand, GuardVerdict) {
        let Some(check) = self.check.as_ref().filter(|_| self.config.enabled) else {
            return (wanted, GuardVerdict::Clear);
        };
        let c = &self.config;
        let now_m = check.clearance_m(pose);
        let mut wanted = wanted;
        if c.slow_clearance_m > 0.0 && now_m < c.slow_clearance_m {
            let f = c.slow_speed_fraction
                + (1.0 - c.slow_speed_fraction) * (now_m / c.slow_clearance_m).clamp(0.0, 1.0);
            wanted = DriveCommand::new(wanted.linear_mps * f, wanted.angular_radps * f);
        }
        // A predicted pose must keep the margin, or, from a pose already inside it, lose no
        // clearance beyond the check's noise and stay above the floor; a chair already below
        // the floor (the physics strayed from the prediction) may only move away.
        let need_m = if now_m >= c.floor_m {
            c.margin_m
                .min(now_m - NOISE_M)
                .max(c.floor_m.min(c.margin_m))
        } else {
            now_m - FLOOR_NOISE_M
        };
        for (k, f) in FRACTIONS.iter().enumerate() {
            let cmd = DriveCommand::new(wanted.linear_mps * f, wanted.angular_radps * f);
            if self.safe(check, pose, current, cmd, need_m) {
                let verdict = if k == 0 {
                    GuardVerdict::Clear
                } else {
                    GuardVerdict::Slowed
                };
                return (cmd, verdict);
            }
        }
        // A turn in place that would sweep a corner into an obstacle may still be made the
        // other way round, or while creeping back (the footrest, far ahead of the axle, then
        // sweeps less): the follower keeps turning whichever way it is turned.
        if wanted.linear_mps.abs() < 1e-9 && wanted.angular_radps != 0.0 {
            let w = wanted.angular_radps;
            let creep = -c.creep_back_mps;
            for cmd in [
                DriveCommand::new(0.0, -w),
                DriveCommand::new(creep, w),
                DriveCommand::new(creep, -w),
            ] {
                if self.safe(check, pose, current, cmd, need_m) {
                    return (cmd, GuardVerdict::Slowed);
                }
            }
        }
        (DriveCommand::default(), GuardVerdict::Stopped)
    }

    /// Whether holding `cmd` for `hold_s` and then braking keeps every predicted pose's
    /// clearance at least `need_m`.
    fn safe(
        &self,
        check: &FootprintCheck<'_>,
        pose: Pose2,
        current: DriveCommand,
        cmd: DriveCommand,
        need_m: f64,
    ) -> bool {
        let c = &self.config;
        let dt = c.predict_step_s;
        let mut p = pose;
        let mut v = current;
        let mut t = 0.0;
        // Holding and braking from at most the top speeds ends within this time; the bound
        // keeps a bad limit from looping long.
        let l = &c.limits;
        let t_max = c.hold_s
            + 2.0
                * (l.max_forward_mps.max(l.max_reverse_mps) / l.max_linear_accel_mps2)
                    .max(l.max_angular_radps / l.max_angular_accel_radps2)
            + dt;
        while t < t_max {
            let target = if t < c.hold_s {
                cmd
            } else {
                DriveCommand::default()
            };
            v = l.step(v, target, dt);
            if t >= c.hold_s && v.linear_mps == 0.0 && v.angular_radps == 0.0 {
                return true;
            }
            // Midpoint integration of the unicycle over the step.
            let yaw_mid = p.yaw_rad + 0.5 * v.angular_radps * dt;
            p = Pose2::new(
                p.x_m + v.linear_mps * dt * yaw_mid.cos(),
                p.y_m + v.linear_mps * dt * yaw_mid.sin(),
                p.yaw_rad + v.angular_radps * dt,
            );
            t += dt;
            if v.linear_mps.abs() < 1e-9 && v.angular_radps.abs() < 1e-9 {
                continue;
            }
            if !check.clear(p, need_m) {
                return false;
            }
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nav::footprint::ChairShape;
    use crate::nav::footprint::tests::walled;
    use crate::nav::grid::OccupancyMap;

    #[test]
    fn a_chair_driving_at_a_wall_stops_short_of_it() {
        let grid = walled();
        let shape = ChairShape::default();
        let guard = Guard::new(GuardConfig::default(), FootprintCheck::new(&grid, &shape));
        let ahead = DriveCommand::new(0.8, 0.0);
        // Far from the wall: the command passes.
        let (cmd, verdict) = guard.command(Pose2::new(1.0, 2.0, 0.0), ahead, ahead);
        assert_eq!((cmd, verdict), (ahead, GuardVerdict::Clear));
        // Unicycle integration under the guard: the footrest (0.62 m ahead of the axle) never
        // reaches the wall.
        let dt = 1.0 / 60.0;
        let mut pose = Pose2::new(1.0, 2.0, 0.0);
        let mut v = DriveCommand::default();
        let limits = DriveLimits::default();
        for _ in 0..600 {
            let (cmd, _) = guard.command(pose, v, ahead);
            v = limits.step(v, cmd, dt);
            pose.x_m += v.linear_mps * dt;
        }
        assert!(
            pose.x_m + 0.62 < 4.0,
            "the chair reached {:.3} m",
            pose.x_m + 0.62
        );
        assert!(
            pose.x_m + 0.62 > 3.8,
            "the chair stopped early at {:.3} m",
            pose.x_m
        );
        // Backing away from the wall is allowed.
        let (cmd, _) = guard.command(pose, DriveCommand::default(), DriveCommand::new(-0.2, 0.0));
        assert!(cmd.linear_mps < 0.0);
    }

    #[test]
    fn without_distances_or_disabled_the_guard_passes_commands() {
        let grid = OccupancyMap::new(10, 10, 0.1, [0.0, 0.0]).unwrap();
        let shape = ChairShape::default();
        let guard = Guard::new(GuardConfig::default(), FootprintCheck::new(&grid, &shape));
        let cmd = DriveCommand::new(0.5, 0.1);
        assert_eq!(
            guard.command(Pose2::new(0.5, 0.5, 0.0), cmd, cmd),
            (cmd, GuardVerdict::Clear)
        );
        let bad = GuardConfig {
            margin_m: f64::NAN,
            ..GuardConfig::default()
        };
        assert!(bad.validate().is_err());
    }
}
