//! The path follower: pure pursuit of a lookahead point on the planned polyline, with speed
//! scheduled on curvature, on the corners ahead and on the distance left, and turning in place
//! when the heading error is large.

use sim::{DriveCommand, Pose2};

use super::NavError;
use super::room::segment_projection;

/// How the follower drives.
#[derive(Debug, Clone, PartialEq)]
pub struct FollowerConfig {
    /// The lookahead distance along the path at full speed, metres. Default 0.6.
    pub lookahead_m: f64,
    /// The lookahead distance at standstill, metres; it grows linearly with speed up to
    /// `lookahead_m`. Default 0.3.
    pub min_lookahead_m: f64,
    /// The highest forward speed commanded, m/s. Default 0.8.
    pub max_speed_mps: f64,
    /// The lowest forward speed commanded while driving (creeping into corners and up to the
    /// goal), m/s. Default 0.12.
    pub min_speed_mps: f64,
    /// The highest turn rate commanded, rad/s. Default 1.0.
    pub max_angular_radps: f64,
    /// The sideways acceleration allowed on curves, m/s^2: the speed on a curve of curvature k
    /// is at most sqrt(a / k). Default 0.5.
    pub max_lateral_accel_mps2: f64,
    /// The deceleration planned for, m/s^2: the speed is at most sqrt(2 a d) at distance d before
    /// the goal and before a sharp corner. Default 0.5.
    pub decel_mps2: f64,
    /// How far ahead corners of the path slow the chair, metres. Default 1.5.
    pub corner_preview_m: f64,
    /// A heading error to the lookahead point above this, radians, stops the chair to turn in
    /// place. Default 0.9 (about 52 degrees).
    pub turn_in_place_rad: f64,
    /// Turning in place goes on until the heading error falls below this, radians. Default 0.25.
    pub turn_in_place_done_rad: f64,
    /// The turn rate per radian of heading error when turning in place, 1/s. Default 1.5.
    pub turn_gain_per_s: f64,
    /// The lowest turn rate while turning in place, rad/s, so that a small error does not stall
    /// against friction. Default 0.25.
    pub min_turn_radps: f64,
    /// The chair has arrived when it is this close to the path's end, metres. Default 0.15.
    pub goal_tolerance_m: f64,
}

impl Default for FollowerConfig {
    fn default() -> Self {
        Self {
            lookahead_m: 0.6,
            min_lookahead_m: 0.3,
            max_speed_mps: 0.8,
            min_speed_mps: 0.12,
            max_angular_radps: 1.0,
            max_lateral_accel_mps2: 0.5,
            decel_mps2: 0.5,
            corner_preview_m: 1.5,
            turn_in_place_rad: 0.9,
            turn_in_place_done_rad: 0.25,
            turn_gain_per_s: 1.5,
            min_turn_radps: 0.25,
            goal_tolerance_m: 0.15,
        }
    }
}

impl FollowerConfig {
    /// Checks every field's range.
    pub fn validate(&self) -> Result<(), NavError> {
        let positive = [
            ("FollowerConfig::lookahead_m", self.lookahead_m),
            ("FollowerConfig::min_lookahead_m", self.min_lookahead_m),
            ("FollowerConfig::max_speed_mps", self.max_speed_mps),
            ("FollowerConfig::max_angular_radps", self.max_angular_radps),
            (
                "FollowerConfig::max_lateral_accel_mps2",
                self.max_lateral_accel_mps2,
            ),
            ("FollowerConfig::decel_mps2", self.decel_mps2),
            ("FollowerConfig::turn_in_place_rad", self.turn_in_place_rad),
            ("FollowerConfig::turn_gain_per_s", self.turn_gain_per_s),
            ("FollowerConfig::goal_tolerance_m", self.goal_tolerance_m),
        ];
        NavError::check_positive(&positive)?;
        let non_negative = [
            ("FollowerConfig::min_speed_mps", self.min_speed_mps),
            ("FollowerConfig::corner_preview_m", self.corner_preview_m),
            (
                "FollowerConfig::turn_in_place_done_rad",
                self.turn_in_place_done_rad,
            ),
            ("FollowerConfig::min_turn_radps", self.min_turn_radps),
        ];
        NavError::check_non_negative(&non_negative)?;
        if self.min_lookahead_m > self.lookahead_m {
            return Err(NavError::config(
                "FollowerConfig::min_lookahead_m",
                self.min_lookahead_m,
                "at most lookahead_m",
            ));
        }
        if self.min_speed_mps > self.max_speed_mps {
            return Err(NavError::config(
                "FollowerConfig::min_speed_mps",
                self.min_speed_mps,
                "at most max_speed_mps",
            ));
        }
        if self.turn_in_place_done_rad > self.turn_in_place_rad {
            return Err(NavError::config(
                "FollowerConfig::turn_in_place_done_rad",
                self.turn_in_place_done_rad,
                "at most turn_in_place_rad",
            ));
        }
        Ok(())
    }
}

/// What the follower is doing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FollowMode {
    /// Driving along the path.
    Tracking,
    /// Stopped, turning toward the path.
    TurningInPlace,
    /// At the path's end: the command is a stop.
    Arrived,
}

/// One control step's result.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FollowStep {
    /// The command to send.
    pub command: DriveCommand,
    /// What the follower is doing.
    pub mode: FollowMode,
    /// The lookahead point pursued, metres.
    pub target_m: [f64; 2],
    /// The path length left from the chair's projection onto the path to its end, metres.
    pub remaining_m: f64,
    /// The chair's distance from the path, metres.
    pub cross_track_m: f64,
}

/// A pure-pursuit follower of one polyline.
#[derive(Debug, Clone)]
pub struct PathFollower {
    config: FollowerConfig,
    points: Vec<[f64; 2]>,
    /// Arc length at each vertex, metres.
    arc_m: Vec<f64>,
    /// How far along the path the chair has come (never decreases), metres.
    progress_m: f64,
    mode: FollowMode,
}

fn wrap(a: f64) -> f64 {
    let r = a.rem_euclid(std::f64::consts::TAU);
    if r > std::f64::consts::PI {
        r - std::f64::consts::TAU
    } else {
        r
    }
}

impl PathFollower {
    /// A follower of the polyline `points` (metres). Errors: no point, a non-finite point, or a
    /// configuration out of range.
    pub fn new(points: Vec<[f64; 2]>, config: FollowerConfig) -> Result<Self, NavError> {
        config.validate()?;
        if points.is_empty() {
            return Err(NavError::config(
                "path",
                "no point",
                "at least one waypoint",
            ));
        }
        if let Some(i) = points
            .iter()
            .position(|p| !(p[0].is_finite() && p[1].is_finite()))
        {
            return Err(NavError::config(
                "path",
                format!("waypoint {i} = {:?}", points[i]),
                "finite coordinates",
            ));
        }
        let mut arc_m = Vec::with_capacity(points.len());
        let mut s = 0.0;
        for (i, p) in points.iter().enumerate() {
            if i > 0 {
                let q = points[i - 1];
                s += (p[0] - q[0]).hypot(p[1] - q[1]);
            }
            arc_m.push(s);
        }
        Ok(Self {
            config,
            points,
            arc_m,
            progress_m: 0.0,
            mode: FollowMode::Tracking,
        })
    }

    /// The path's total length, metres.
    pub fn length_m(&self) -> f64 {
        self.arc_m.last().copied().unwrap_or(0.0)
    }

    /// The path being followed.
    pub fn points(&self) -> &[[f64; 2]] {
        &self.points
    }

    /// How far along the path the chair has come, metres.
    pub fn progress_m(&self) -> f64 {
        self.progress_m
    }

    /// The path point at arc length `s` (clamped to the path), metres.
    pub fn point_at(&self, s: f64) -> [f64; 2] {
        let s = s.clamp(0.0, self.length_m());
        let k = self.arc_m.partition_point(|&a| a <= s);
        if k == 0 {
            return self.points[0];
        }
        if k >= self.points.len() {
            return self.points[self.points.len() - 1];
        }
        let (a, b) = (self.points[k - 1], self.points[k]);
        let seg = self.arc_m[k] - self.arc_m[k - 1];
        let t = if seg > 0.0 {
            (s - self.arc_m[k - 1]) / seg
        } else {
            0.0
        };
        [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
    }

    /// Projects the position onto the path within a window ahead of the progress so far (so a
    /// path passing near itself does not make the chair jump ahead), and returns the arc length
    /// and the distance of the projection.
    fn project(&self, p: [f64; 2], window_m: f64) -> (f64, f64) {
        let lo = self.progress_m;
        let hi = self.progress_m + window_m;
        let mut best = (f64::INFINITY, lo);
        for k in 1..self.points.len() {
            let (s0, s1) = (self.arc_m[k - 1], self.arc_m[k]);
            if s1 < lo || s0 > hi {
                continue;
            }
            let t = segment_projection(p, self.points[k - 1], self.points[k]).1;
            let s = (s0 + t * (s1 - s0)).clamp(lo, hi);
            let q = self.point_at(s);
            let d = (q[0] - p[0]).hypot(q[1] - p[1]);
            if d < best.0 {
                best = (d, s);
            }
        }
        if self.points.len() == 1 {
            let q = self.points[0];
            best = ((q[0] - p[0]).hypot(q[1] - p[1]), 0.0);
        }
        (best.1, best.0)
    }

    /// The speed allowed by the corners within the preview distance ahead of arc length `s`:
    /// a corner turning by theta may be taken at a speed falling from full at 0 to the minimum
    /// at 90 degrees, and the chair must be able to slow to it in the distance left.
    fn corner_speed_mps(&self, s: f64) -> f64 {
        let c = &self.config;
        let mut v = c.max_speed_mps;
        for k in 1..self.points.len().saturating_sub(1) {
            let at = self.arc_m[k];
            if at <= s {
                continue;
            }
            if at > s + c.corner_preview_m {
                break;
            }
            let (a, b, d) = (self.points[k - 1], self.points[k], self.points[k + 1]);
            let h1 = (b[1] - a[1]).atan2(b[0] - a[0]);
            let h2 = (d[1] - b[1]).atan2(d[0] - b[0]);
            let theta = wrap(h2 - h1).abs();
            let frac = (1.0 - theta / std::f64::consts::FRAC_PI_2).clamp(0.0, 1.0);
            let v_corner = c.min_speed_mps + (c.max_speed_mps - c.min_speed_mps) * frac;
            let v_here = (v_corner * v_corner + 2.0 * c.decel_mps2 * (at - s)).sqrt();
            v = v.min(v_here);
        }
        v
    }

    /// The command for the chair at `pose` moving forward at `speed_mps`.
    pub fn step(&mut self, pose: Pose2, speed_mps: f64) -> FollowStep {
        let c = self.config.clone();
        let p = [pose.x_m, pose.y_m];
        let speed = if speed_mps.is_finite() {
            speed_mps.abs()
        } else {
            0.0
        };
        let lookahead = (c.min_lookahead_m
            + (c.lookahead_m - c.min_lookahead_m) * (speed / c.max_speed_mps).min(1.0))
        .max(1e-3);
        let (s, cross) = self.project(p, 2.0 * c.lookahead_m + 1.0);
        self.progress_m = self.progress_m.max(s);
        let end = self.points[self.points.len() - 1];
        let to_end = (end[0] - p[0]).hypot(end[1] - p[1]);
        let remaining = self.length_m() - self.progress_m;
        let stop = |mode, target_m| FollowStep {
            command: DriveCommand::default(),
            mode,
            target_m,
            remaining_m: remaining,
            cross_track_m: cross,
        };
        if self.mode == FollowMode::Arrived
            || to_end <= c.goal_tolerance_m
            || (remaining <= c.goal_tolerance_m && to_end <= 2.0 * c.goal_tolerance_m)
        {
            self.mode = FollowMode::Arrived;
            return stop(FollowMode::Arrived, end);
        }

        let mut target = self.point_at(self.progress_m + lookahead);
        let mut dist = (target[0] - p[0]).hypot(target[1] - p[1]);
        if dist < 0.5 * lookahead && remaining > lookahead {
            // The chair is off to the side of the lookahead point's neighbourhood: look further.
            target = self.point_at(self.progress_m + 2.0 * lookahead);
            dist = (target[0] - p[0]).hypot(target[1] - p[1]);
        }
        let bearing = (target[1] - p[1]).atan2(target[0] - p[0]);
        let alpha = wrap(bearing - pose.yaw_rad);

        let limit = if self.mode == FollowMode::TurningInPlace {
            c.turn_in_place_done_rad
        } else {
            c.turn_in_place_rad
        };
        if alpha.abs() > limit {
            self.mode = FollowMode::TurningInPlace;
            let w = (c.turn_gain_per_s * alpha.abs()).clamp(c.min_turn_radps, c.max_angular_radps);
            return FollowStep {
                command: DriveCommand::new(0.0, w.copysign(alpha)),
                mode: FollowMode::TurningInPlace,
                target_m: target,
                remaining_m: remaining,
                cross_track_m: cross,
            };
        }
        self.mode = FollowMode::Tracking;

        // Pure pursuit: the arc through the chair's position, tangent to its heading, that
        // passes through the lookahead point.
        let kappa = 2.0 * alpha.sin() / dist.max(1e-6);
        let mut v = c.max_speed_mps;
        if kappa.abs() > 1e-9 {
            v = v.min((c.max_lateral_accel_mps2 / kappa.abs()).sqrt());
        }
        v = v.min(self.corner_speed_mps(self.progress_m));
        let d_goal = remaining.max(to_end) - 0.5 * c.goal_tolerance_m;
        v = v.min((2.0 * c.decel_mps2 * d_goal.max(0.0)).sqrt());
        // Slow down with the heading error so the chair swings toward the path before it drives
        // far away from it.
        v *= alpha.cos().max(0.0);
        v = v.max(c.min_speed_mps);
        let mut w = v * kappa;
        if w.abs() > c.max_angular_radps {
            w = c.max_angular_radps.copysign(w);
            v = (c.max_angular_radps / kappa.abs()).max(c.min_speed_mps.min(v));
        }
        FollowStep {
            command: DriveCommand::new(v, w),
            mode: FollowMode::Tracking,
            target_m: target,
            remaining_m: remaining,
            cross_track_m: cross,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Integrates a unicycle (no dynamics) under the follower for `seconds`.
    fn drive(follower: &mut PathFollower, mut pose: Pose2, seconds: f64) -> (Pose2, f64, bool) {
        let dt = 1.0 / 60.0;
        let mut v = 0.0;
        let mut max_cross: f64 = 0.0;
        for _ in 0..(seconds / dt) as usize {
            let step = follower.step(pose, v);
            max_cross = max_cross.max(step.cross_track_m);
            if step.mode == FollowMode::Arrived {
                return (pose, max_cross, true);
            }
            v = step.command.linear_mps;
            let w = step.command.angular_radps;
            pose.x_m += v * dt * pose.yaw_rad.cos();
            pose.y_m += v * dt * pose.yaw_rad.sin();
            pose.yaw_rad += w * dt;
        }
        (pose, max_cross, false)
    }

    #[test]
    fn follows_an_l_path_to_its_end() {
        let path = vec![[0.0, 0.0], [4.0, 0.0], [4.0, 3.0]];
        let mut f = PathFollower::new(path, FollowerConfig::default()).unwrap();
        let (pose, cross, arrived) = drive(&mut f, Pose2::new(0.0, 0.0, 0.0), 30.0);
        assert!(arrived, "did not arrive: {pose:?}");
        assert!(pose.distance_m(&Pose2::new(4.0, 3.0, 0.0)) <= 0.15);
        assert!(cross < 0.25, "strayed {cross} m from the path");
    }

    #[test]
    fn turns_in_place_when_facing_away() {
        let path = vec![[0.0, 0.0], [-3.0, 0.0]];
        let mut f = PathFollower::new(path, FollowerConfig::default()).unwrap();
        let step = f.step(Pose2::new(0.0, 0.0, 0.0), 0.0);
        assert_eq!(step.mode, FollowMode::TurningInPlace);
        assert_eq!(step.command.linear_mps, 0.0);
        assert!(step.command.angular_radps.abs() > 0.0);
        let (_, _, arrived) = drive(&mut f, Pose2::new(0.0, 0.0, 0.0), 30.0);
        assert!(arrived);
    }

    #[test]
    fn bad_configs_and_paths_are_errors() {
        let c = FollowerConfig {
            lookahead_m: -1.0,
            ..FollowerConfig::default()
        };
        assert!(PathFollower::new(vec![[0.0, 0.0]], c).is_err());
        assert!(PathFollower::new(vec![], FollowerConfig::default()).is_err());
        assert!(PathFollower::new(vec![[f64::NAN, 0.0]], FollowerConfig::default()).is_err());
    }
}
