//! The chair's footprint and the check of it against a grid's clearance.
//!
//! The footprint is the chair seen from above ([`ChairShape`]: a convex polygon in the chair's
//! frame, x forward, y left, the origin at the middle of the drive axle), taken from the URDF
//! ([`sim::WheelchairModel::outline`]). A [`FootprintCheck`] places it at a pose and bounds
//! from below its distance to the nearest obstacle, from the grid's clearance field
//! ([`GridMap::clearances_m`]: each cell centre's exact distance to the geometry):
//!
//! - a point p in the cell of centre c is at least `D(c) - |p - c|` from every obstacle (a
//!   distance is 1-Lipschitz), so a point's bound is off by at most half a cell's diagonal;
//! - the polygon's boundary is sampled every [`SAMPLE_SPACING_M`] at most, and every boundary
//!   point lies within half that of a sample;
//! - in the open, one look-up suffices: the polygon lies within its circumradius R of its
//!   circumcentre, so it is at least `D(centre) - R` from every obstacle.
//!
//! An obstacle can only come inside the footprint by crossing its boundary, so a chair that
//! moves in steps shorter than the sampling from a clear pose stays clear when every boundary
//! bound stays positive.

use sim::{ChairOutline, Pose2};

use super::NavError;
use super::grid::GridMap;

/// The largest distance between two neighbouring samples of the footprint's boundary, metres.
pub const SAMPLE_SPACING_M: f64 = 0.04;

/// The chair seen from above: a convex polygon in its own frame (x forward, y left, metres, the
/// origin at the middle of the drive axle), counter-clockwise.
#[derive(Debug, Clone, PartialEq)]
pub struct ChairShape {
    polygon_m: Vec<[f64; 2]>,
}

impl Default for ChairShape {
    /// The bundled chair (`models/wheelchair.urdf`): the hull of its collision shapes, 1.10 m
    /// long (0.62 m ahead of the axle to the footrest's front, 0.48 m behind it to the anti-tip
    /// wheels) and 0.64 m wide at the seat.
    fn default() -> Self {
        ChairShape {
            polygon_m: vec![
                [-0.48, -0.2],
                [-0.34, -0.25],
                [-0.25, -0.32],
                [0.25, -0.32],
                [0.42, -0.275],
                [0.62, -0.2],
                [0.62, 0.2],
                [0.42, 0.275],
                [0.25, 0.32],
                [-0.25, 0.32],
                [-0.34, 0.25],
                [-0.48, 0.2],
            ],
        }
    }
}

impl ChairShape {
    /// A shape from its corners in the chair's frame, counter-clockwise or clockwise. Errors:
    /// fewer than three corners, a non-finite one, or no area.
    pub fn new(polygon_m: Vec<[f64; 2]>) -> Result<Self, NavError> {
        if polygon_m.len() < 3 || polygon_m.iter().flatten().any(|v| !v.is_finite()) {
            return Err(NavError::config(
                "ChairShape::polygon_m",
                format!("{polygon_m:?}"),
                "at least three finite corners",
            ));
        }
        let area2: f64 = (0..polygon_m.len())
            .map(|i| {
                let (a, b) = (polygon_m[i], polygon_m[(i + 1) % polygon_m.len()]);
                a[0] * b[1] - b[0] * a[1]
            })
            .sum();
        if area2.abs() < 1e-9 {
            return Err(NavError::config(
                "ChairShape::polygon_m",
                format!("{polygon_m:?}"),
                "a polygon with an area",
            ));
        }
        let mut polygon_m = polygon_m;
        if area2 < 0.0 {
            polygon_m.reverse();
        }
        Ok(ChairShape { polygon_m })
    }

    /// The outline of a loaded chair ([`sim::WheelchairModel::outline`]).
    pub fn from_outline(outline: &ChairOutline) -> Result<Self, NavError> {
        Self::new(outline.polygon_m.clone())
    }

    /// The corners, counter-clockwise, metres.
    pub fn polygon_m(&self) -> &[[f64; 2]] {
        &self.polygon_m
    }

    /// The radius the chair sweeps turning in place: its corner farthest from the axle's
    /// middle, metres.
    pub fn turn_radius_m(&self) -> f64 {
        self.polygon_m
            .iter()
            .map(|p| p[0].hypot(p[1]))
            .fold(0.0, f64::max)
    }

    /// How far the shape reaches to either side of the chair's axis, metres (half its width).
    pub fn half_width_m(&self) -> f64 {
        self.polygon_m
            .iter()
            .map(|p| p[1].abs())
            .fold(0.0, f64::max)
    }

    /// How far the shape reaches ahead of the axle (x > 0) and behind it (as a positive
    /// number), metres.
    pub fn reach_m(&self) -> (f64, f64) {
        let front = self.polygon_m.iter().map(|p| p[0]).fold(0.0, f64::max);
        let back = self.polygon_m.iter().map(|p| -p[0]).fold(0.0, f64::max);
        (front, back)
    }

    /// Points on the outline of the chair standing at `pose`, in the world's frame, at most
    /// [`SAMPLE_SPACING_M`] apart, corners included.
    pub fn outline_at(&self, pose: Pose2) -> Vec<[f64; 2]> {
        let (s, c) = pose.yaw_rad.sin_cos();
        self.boundary_samples(SAMPLE_SPACING_M)
            .into_iter()
            .map(|q| {
                [
                    pose.x_m + c * q[0] - s * q[1],
                    pose.y_m + s * q[0] + c * q[1],
                ]
            })
            .collect()
    }

    /// Points on the boundary at most `spacing_m` apart, corners included.
    fn boundary_samples(&self, spacing_m: f64) -> Vec<[f64; 2]> {
        let n = self.polygon_m.len();
        let mut out = Vec::new();
        for i in 0..n {
            let (a, b) = (self.polygon_m[i], self.polygon_m[(i + 1) % n]);
            let len = (b[0] - a[0]).hypot(b[1] - a[1]);
            let k = (len / spacing_m).ceil().max(1.0) as usize;
            for j in 0..k {
                let t = j as f64 / k as f64;
                out.push([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]);
            }
        }
        out
    }

    /// `n` discs holding the shape between them: its bounding box cut into `n` equal slabs
    /// across its length, each slab's disc centred on it and reaching its corners.
    fn cover(&self, n: usize) -> Vec<([f64; 2], f64)> {
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        for p in &self.polygon_m {
            lo = [lo[0].min(p[0]), lo[1].min(p[1])];
            hi = [hi[0].max(p[0]), hi[1].max(p[1])];
        }
        let step = (hi[0] - lo[0]) / n as f64;
        (0..n)
            .map(|k| {
                let c = [lo[0] + (k as f64 + 0.5) * step, 0.5 * (lo[1] + hi[1])];
                (c, (0.5 * step).hypot(0.5 * (hi[1] - lo[1])))
            })
            .collect()
    }

    /// The centre and radius of a circle holding the shape (the middle of its bounding box, and
    /// the farthest corner from it), metres.
    fn enclosing_circle(&self) -> ([f64; 2], f64) {
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        for p in &self.polygon_m {
            lo = [lo[0].min(p[0]), lo[1].min(p[1])];
            hi = [hi[0].max(p[0]), hi[1].max(p[1])];
        }
        let c = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])];
        let r = self
            .polygon_m
            .iter()
            .map(|p| (p[0] - c[0]).hypot(p[1] - c[1]))
            .fold(0.0, f64::max);
        (c, r)
    }
}

/// The footprint's distance to the obstacles of one grid, bounded from below (module docs).
#[derive(Debug, Clone)]
pub struct FootprintCheck<'g> {
    clearance: &'g [f32],
    width: usize,
    height: usize,
    cell_m: f64,
    /// The centre of cell (0, 0), metres.
    c0: [f64; 2],
    samples: Vec<[f64; 2]>,
    centre: [f64; 2],
    radius_m: f64,
    turn_radius_m: f64,
    /// Discs covering the shape, (centre in the chair's frame, radius): a pose they keep clear
    /// is clear without a look at the boundary.
    cover: Vec<([f64; 2], f64)>,
    cap_m: f64,
}

/// How many discs, side by side along the chair, cover it ([`ChairShape::cover`]).
const COVER_DISCS: usize = 4;

/// The headings [`FootprintCheck::fits_at`] tries.
pub const FIT_HEADINGS: usize = 16;

impl<'g> FootprintCheck<'g> {
    /// The check of `shape` on `grid`, or `None` when the grid knows no clearance
    /// ([`GridMap::clearances_m`]).
    pub fn new<G: GridMap + ?Sized>(grid: &'g G, shape: &ChairShape) -> Option<Self> {
        let (w, h) = (grid.width(), grid.height());
        let clearance = grid.clearances_m().filter(|c| c.len() == w * h)?;
        let cap_m = clearance.iter().copied().fold(0.0f32, f32::max).into();
        let (centre, radius_m) = shape.enclosing_circle();
        Some(FootprintCheck {
            clearance,
            width: w,
            height: h,
            cell_m: grid.cell_size_m(),
            c0: grid.cell_to_world(0, 0),
            samples: shape.boundary_samples(SAMPLE_SPACING_M),
            centre,
            radius_m,
            turn_radius_m: shape.turn_radius_m(),
            cover: shape.cover(COVER_DISCS),
            cap_m,
        })
    }

    /// Whether the chair standing with its axle's middle at the point keeps `margin_m` facing
    /// one of [`FIT_HEADINGS`] directions: at once where the point is clear by the turning radius
    /// (every heading fits), else heading by heading.
    pub fn fits_at(&self, x_m: f64, y_m: f64, margin_m: f64) -> bool {
        if self.point_m(x_m, y_m) >= self.turn_radius_m + margin_m {
            return true;
        }
        (0..FIT_HEADINGS).any(|k| {
            let yaw = std::f64::consts::TAU * k as f64 / FIT_HEADINGS as f64;
            self.clear(Pose2::new(x_m, y_m, yaw), margin_m)
        })
    }

    /// A lower bound of the distance from the world point to the nearest obstacle, metres
    /// (negative outside the grid): the best of `D(c) - |p - c|` over the four cell centres
    /// around the point. Next to a wall the centre on the far side of the point bounds it within
    /// about a centimetre; the nearest centre alone can be off by half a cell's diagonal.
    #[inline]
    pub fn point_m(&self, x_m: f64, y_m: f64) -> f64 {
        let gx = (x_m - self.c0[0]) / self.cell_m;
        let gy = (y_m - self.c0[1]) / self.cell_m;
        let (fx, fy) = (gx.floor(), gy.floor());
        if !(fx >= 0.0
            && fy >= 0.0
            && fx + 1.0 < self.width as f64
            && fy + 1.0 < self.height as f64)
        {
            return -1.0;
        }
        let (ix, iy) = (fx as usize, fy as usize);
        let (dx, dy) = ((gx - fx) * self.cell_m, (gy - fy) * self.cell_m);
        let s = self.cell_m;
        let k = iy * self.width + ix;
        let d = |k: usize| f64::from(self.clearance[k]);
        // Offsets within a cell are below a metre: the plain root is exact enough and several
        // times cheaper than `hypot`, which the guard calls millions of times a run.
        let norm = |x: f64, y: f64| (x * x + y * y).sqrt();
        let a = d(k) - norm(dx, dy);
        let b = d(k + 1) - norm(s - dx, dy);
        let c = d(k + self.width) - norm(dx, s - dy);
        let e = d(k + self.width + 1) - norm(s - dx, s - dy);
        a.max(b).max(c).max(e)
    }

    /// A lower bound of the distance from the footprint at `pose` to the nearest obstacle,
    /// metres (at most the grid's clearance cap less the footprint's radius in the open;
    /// negative when it may touch).
    pub fn clearance_m(&self, pose: Pose2) -> f64 {
        self.clearance_below(pose, None)
    }

    /// Whether the footprint at `pose` keeps at least `margin_m` from every obstacle.
    #[inline]
    pub fn clear(&self, pose: Pose2, margin_m: f64) -> bool {
        self.clearance_below(pose, Some(margin_m)) >= margin_m
    }

    /// The bound of [`FootprintCheck::clearance_m`]; with `need_m`, computed only as far as
    /// needed to tell whether it reaches `need_m` (once an edge falls below it, that edge's
    /// bound).
    ///
    /// Between two neighbouring samples `a` and `b` of an edge, `h` apart, with point bounds
    /// `Da` and `Db`, no obstacle lies in the two open discs of those radii, so the edge is at
    /// least as far from every obstacle as the nearest point outside both discs: where the two
    /// circles cross, `sqrt(Da^2 - t^2)` with `t = (Da^2 - Db^2 + h^2) / 2h` along the edge
    /// when `0 < t < h`, else the smaller radius. Along a wall it loses a few millimetres where
    /// the plain `min(Da, Db) - h / 2` loses a centimetre.
    fn clearance_below(&self, pose: Pose2, need_m: Option<f64>) -> f64 {
        let (s, c) = pose.yaw_rad.sin_cos();
        let to_world = |p: [f64; 2]| {
            [
                pose.x_m + c * p[0] - s * p[1],
                pose.y_m + s * p[0] + c * p[1],
            ]
        };
        let centre = to_world(self.centre);
        let open = self.point_m(centre[0], centre[1]) - self.radius_m;
        if need_m.is_some_and(|n| open >= n) || open >= self.cap_m - self.radius_m - self.cell_m {
            return open;
        }
        // The covering discs bound the shape more loosely than its boundary but with a few
        // look-ups: enough wherever the chair is clear by a few centimetres more than asked.
        let cover = self
            .cover
            .iter()
            .map(|&(c, r)| {
                let q = to_world(c);
                self.point_m(q[0], q[1]) - r
            })
            .fold(f64::INFINITY, f64::min);
        if need_m.is_some_and(|n| cover >= n) {
            return cover;
        }
        let bound = |p: [f64; 2]| {
            let q = to_world(p);
            self.point_m(q[0], q[1])
        };
        let Some(&last) = self.samples.last() else {
            return open;
        };
        let mut prev = (last, bound(last));
        let mut least = f64::INFINITY;
        for &p in &self.samples {
            let here = (p, bound(p));
            let d = edge_bound(prev, here);
            prev = here;
            if d < least {
                least = d;
                if need_m.is_some_and(|n| least < n) {
                    return least;
                }
            }
        }
        least.max(open).max(cover)
    }
}

/// The lower bound of an edge's distance to the obstacles from its two end samples'
/// (point, bound) pairs ([`FootprintCheck::clearance_below`]).
#[inline]
fn edge_bound((a, da): ([f64; 2], f64), (b, db): ([f64; 2], f64)) -> f64 {
    let h = (b[0] - a[0]).hypot(b[1] - a[1]);
    if da <= 0.0 || db <= 0.0 || h <= 0.0 {
        return da.min(db) - 0.5 * h;
    }
    let t = (da * da - db * db + h * h) / (2.0 * h);
    if t <= 0.0 {
        da
    } else if t >= h {
        db
    } else {
        (da * da - t * t).max(0.0).sqrt()
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::nav::grid::OccupancyMap;

    /// A 6 m x 4 m room at 5 cm with a wall at x = 4 m (cells from x = 4 m on are occupied), its
    /// distances exact.
    pub(crate) fn walled() -> OccupancyMap {
        let (w, h, cell) = (120, 80, 0.05);
        let mut m = OccupancyMap::new(w, h, cell, [0.0, 0.0]).unwrap();
        let mut d = vec![0.0f32; w * h];
        for iy in 0..h {
            for ix in 0..w {
                let x = (ix as f64 + 0.5) * cell;
                d[iy * w + ix] = (4.0 - x).max(0.0) as f32;
                if x >= 4.0 {
                    m.set_free(ix, iy, false);
                }
            }
        }
        m.with_clearances(d).unwrap()
    }

    #[test]
    fn the_default_shape_is_the_bundled_chair() {
        let s = ChairShape::default();
        assert!((s.turn_radius_m() - 0.62f64.hypot(0.2)).abs() < 1e-9);
        assert!((s.half_width_m() - 0.32).abs() < 1e-12);
        assert_eq!(s.reach_m(), (0.62, 0.48));
        // Clockwise corners are turned around.
        let mut cw = s.polygon_m().to_vec();
        cw.reverse();
        assert_eq!(ChairShape::new(cw).unwrap(), s);
        assert!(ChairShape::new(vec![[0.0, 0.0], [1.0, 0.0]]).is_err());
        let samples = s.boundary_samples(SAMPLE_SPACING_M);
        for w in samples.windows(2) {
            assert!((w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]) <= SAMPLE_SPACING_M + 1e-12);
        }
    }

    #[test]
    fn the_clearance_is_that_of_the_nearest_edge_and_a_tight_bound() {
        let m = walled();
        let shape = ChairShape::default();
        let check = FootprintCheck::new(&m, &shape).unwrap();
        // Facing the wall, the footrest (0.62 m ahead) is nearest; side on, the seat's edge
        // (0.32 m to the side); backing onto it, the anti-tip wheels (0.48 m behind).
        for gap in [0.02, 0.05, 0.08, 0.13] {
            for (yaw, reach) in [
                (0.0, 0.62),
                (std::f64::consts::FRAC_PI_2, 0.32),
                (-std::f64::consts::FRAC_PI_2, 0.32),
                (std::f64::consts::PI, 0.48),
            ] {
                for dy in [0.0, 0.013, 0.027] {
                    let pose = Pose2::new(4.0 - gap - reach, 2.0 + dy, yaw);
                    let bound = check.clearance_m(pose);
                    assert!(bound <= gap + 1e-6, "gap {gap} yaw {yaw}: bound {bound}");
                    assert!(!check.clear(pose, gap + 0.001));
                    // Within a cell of the wall the bound loses up to half a cell's diagonal;
                    // beyond, a centimetre and a half at most.
                    if gap >= 0.05 {
                        assert!(bound >= gap - 0.015, "gap {gap} yaw {yaw}: bound {bound}");
                        assert!(check.clear(pose, gap - 0.015));
                    }
                }
            }
        }
    }
}
