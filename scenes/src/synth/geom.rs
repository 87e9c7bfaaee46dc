//! Plane geometry of floor plans: axis-aligned rectangles, wall sides and wall spans, metres.

use rand::Rng;

/// Coordinates are rounded to this step (1 mm) so that every value written to a `.house` file
/// reads back as the same `f64`, and so that two rooms sharing a wall compute the same number
/// for it.
pub(crate) const QUANTUM_M: f64 = 0.001;

/// Rounds to the millimetre (and turns `-0.0` into `0.0`).
pub(crate) fn q(v: f64) -> f64 {
    (v / QUANTUM_M).round() * QUANTUM_M + 0.0
}

/// A uniform draw in `[lo, hi)`, or `lo` when the range is empty (`rand` panics on those).
pub(crate) fn uniform(rng: &mut impl Rng, lo: f64, hi: f64) -> f64 {
    if hi > lo {
        lo + (hi - lo) * rng.random::<f64>()
    } else {
        lo
    }
}

/// Picks an index with probability proportional to its weight; `None` when no weight is
/// positive.
pub(crate) fn pick_weighted(rng: &mut impl Rng, weights: &[f64]) -> Option<usize> {
    let total: f64 = weights.iter().filter(|w| **w > 0.0).sum();
    if total <= 0.0 {
        return None;
    }
    let mut x = rng.random::<f64>() * total;
    let mut last = None;
    for (i, &w) in weights.iter().enumerate() {
        if w > 0.0 {
            if x < w {
                return Some(i);
            }
            x -= w;
            last = Some(i);
        }
    }
    // Rounding can leave a sliver of `x` past the last positive weight.
    last
}

/// A standard normal draw (Box-Muller).
pub(crate) fn normal(rng: &mut impl Rng) -> f64 {
    let u1 = 1.0 - rng.random::<f64>(); // (0, 1], so the logarithm is finite
    let u2 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// An axis-aligned rectangle, metres, `x0 <= x1` and `y0 <= y1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Rect {
    pub x0: f64,
    pub y0: f64,
    pub x1: f64,
    pub y1: f64,
}

impl Rect {
    /// The rectangle spanned by two corners in any order.
    pub fn new(xa: f64, ya: f64, xb: f64, yb: f64) -> Rect {
        Rect {
            x0: xa.min(xb),
            y0: ya.min(yb),
            x1: xa.max(xb),
            y1: ya.max(yb),
        }
    }

    /// The rectangle of the given size centred on `(cx, cy)`.
    pub fn centered(cx: f64, cy: f64, w: f64, h: f64) -> Rect {
        Rect::new(cx - w / 2.0, cy - h / 2.0, cx + w / 2.0, cy + h / 2.0)
    }

    pub fn w(&self) -> f64 {
        self.x1 - self.x0
    }

    pub fn h(&self) -> f64 {
        self.y1 - self.y0
    }

    pub fn area(&self) -> f64 {
        self.w() * self.h()
    }

    pub fn cx(&self) -> f64 {
        (self.x0 + self.x1) / 2.0
    }

    pub fn cy(&self) -> f64 {
        (self.y0 + self.y1) / 2.0
    }

    pub fn min_side(&self) -> f64 {
        self.w().min(self.h())
    }

    /// The rectangle shrunk by `d` on every side (grown when `d < 0`).
    pub fn inset(&self, d: f64) -> Rect {
        Rect {
            x0: self.x0 + d,
            y0: self.y0 + d,
            x1: self.x1 - d,
            y1: self.y1 - d,
        }
    }

    /// The area both rectangles cover.
    #[cfg(test)]
    pub fn overlap_area(&self, o: &Rect) -> f64 {
        let w = self.x1.min(o.x1) - self.x0.max(o.x0);
        let h = self.y1.min(o.y1) - self.y0.max(o.y0);
        if w > 0.0 && h > 0.0 { w * h } else { 0.0 }
    }

    /// Whether the interiors overlap by more than `eps` along both axes.
    pub fn overlaps(&self, o: &Rect, eps: f64) -> bool {
        self.x1.min(o.x1) - self.x0.max(o.x0) > eps && self.y1.min(o.y1) - self.y0.max(o.y0) > eps
    }

    /// Whether `o` lies inside this rectangle, up to `eps`.
    pub fn contains(&self, o: &Rect, eps: f64) -> bool {
        o.x0 >= self.x0 - eps
            && o.y0 >= self.y0 - eps
            && o.x1 <= self.x1 + eps
            && o.y1 <= self.y1 + eps
    }

    /// The corners, counter-clockwise from the low corner.
    pub fn corners_ccw(&self) -> [[f64; 2]; 4] {
        [
            [self.x0, self.y0],
            [self.x1, self.y0],
            [self.x1, self.y1],
            [self.x0, self.y1],
        ]
    }

    /// The distance from a point inside the rectangle to its boundary.
    pub fn inner_distance(&self, x: f64, y: f64) -> f64 {
        (x - self.x0)
            .min(self.x1 - x)
            .min(y - self.y0)
            .min(self.y1 - y)
    }
}

/// A side (wall) of a rectangular room.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) enum Side {
    /// The wall at `y0`.
    South,
    /// The wall at `x1`.
    East,
    /// The wall at `y1`.
    North,
    /// The wall at `x0`.
    West,
}

impl Side {
    pub const ALL: [Side; 4] = [Side::South, Side::East, Side::North, Side::West];

    /// The unit vector from this wall into the room.
    pub fn inward(self) -> [f64; 2] {
        match self {
            Side::South => [0.0, 1.0],
            Side::East => [-1.0, 0.0],
            Side::North => [0.0, -1.0],
            Side::West => [1.0, 0.0],
        }
    }

    /// Whether the wall runs along x (the south and north walls).
    pub fn along_x(self) -> bool {
        matches!(self, Side::South | Side::North)
    }

    /// The side whose inward normal is `dir` (an axis-aligned unit vector).
    pub fn facing(dir: [f64; 2]) -> Side {
        if dir[1] > 0.5 {
            Side::South
        } else if dir[1] < -0.5 {
            Side::North
        } else if dir[0] > 0.5 {
            Side::West
        } else {
            Side::East
        }
    }

    /// This wall's line coordinate on `r` (`y` for south and north walls, `x` otherwise) and its
    /// extent along the wall.
    pub fn line(self, r: &Rect) -> (f64, f64, f64) {
        match self {
            Side::South => (r.y0, r.x0, r.x1),
            Side::North => (r.y1, r.x0, r.x1),
            Side::West => (r.x0, r.y0, r.y1),
            Side::East => (r.x1, r.y0, r.y1),
        }
    }
}

/// A piece of a straight wall: along x at `y = c` (when `along_x`) or along y at `x = c`,
/// spanning `[s0, s1]` along the wall.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct WallSpan {
    pub along_x: bool,
    pub c: f64,
    pub s0: f64,
    pub s1: f64,
}

impl WallSpan {
    pub fn len(&self) -> f64 {
        self.s1 - self.s0
    }

    pub fn mid(&self) -> f64 {
        (self.s0 + self.s1) / 2.0
    }

    /// The side of `r` this span lies on, if it lies on one of its walls.
    pub fn side_of(&self, r: &Rect) -> Option<Side> {
        const EPS: f64 = 1e-6;
        let (lo, hi) = if self.along_x {
            (r.x0, r.x1)
        } else {
            (r.y0, r.y1)
        };
        if self.s0 < lo - EPS || self.s1 > hi + EPS {
            return None;
        }
        if self.along_x {
            if (self.c - r.y0).abs() < EPS {
                Some(Side::South)
            } else if (self.c - r.y1).abs() < EPS {
                Some(Side::North)
            } else {
                None
            }
        } else if (self.c - r.x0).abs() < EPS {
            Some(Side::West)
        } else if (self.c - r.x1).abs() < EPS {
            Some(Side::East)
        } else {
            None
        }
    }

    /// The rectangle swept from the opening `depth` metres to both sides of the wall, grown by
    /// `margin` along the wall.
    pub fn sweep(&self, depth: f64, margin: f64) -> Rect {
        if self.along_x {
            Rect::new(
                self.s0 - margin,
                self.c - depth,
                self.s1 + margin,
                self.c + depth,
            )
        } else {
            Rect::new(
                self.c - depth,
                self.s0 - margin,
                self.c + depth,
                self.s1 + margin,
            )
        }
    }
}

/// The shared wall of two rectangles that touch along a side, if it is longer than `min_len`.
pub(crate) fn shared_wall(a: &Rect, b: &Rect, min_len: f64) -> Option<WallSpan> {
    const EPS: f64 = 1e-6;
    let candidates = [
        (true, a.y1, b.y0),
        (true, a.y0, b.y1),
        (false, a.x1, b.x0),
        (false, a.x0, b.x1),
    ];
    for (along_x, ca, cb) in candidates {
        if (ca - cb).abs() > EPS {
            continue;
        }
        let (s0, s1) = if along_x {
            (a.x0.max(b.x0), a.x1.min(b.x1))
        } else {
            (a.y0.max(b.y0), a.y1.min(b.y1))
        };
        if s1 - s0 > min_len {
            return Some(WallSpan {
                along_x,
                c: ca,
                s0,
                s1,
            });
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn quantize_is_idempotent_and_positive_zero() {
        for v in [0.1234567, -3.2, 17.0005, 1e3 + 0.0004, -0.0] {
            assert_eq!(q(q(v)), q(v));
        }
        assert!(q(-0.0001).is_sign_positive());
    }

    #[test]
    fn shared_wall_of_neighbours() {
        let a = Rect::new(0.0, 0.0, 4.0, 3.0);
        let b = Rect::new(1.0, 3.0, 6.0, 5.0);
        let w = shared_wall(&a, &b, 0.5).unwrap();
        assert!(w.along_x);
        assert_eq!((w.c, w.s0, w.s1), (3.0, 1.0, 4.0));
        assert_eq!(w.side_of(&a), Some(Side::North));
        assert_eq!(w.side_of(&b), Some(Side::South));
        let c = Rect::new(5.0, 0.0, 6.0, 3.0);
        assert!(shared_wall(&a, &c, 0.0).is_none());
    }

    #[test]
    fn weighted_pick_follows_weights() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let mut counts = [0usize; 3];
        for _ in 0..30_000 {
            counts[pick_weighted(&mut rng, &[1.0, 0.0, 3.0]).unwrap()] += 1;
        }
        assert_eq!(counts[1], 0);
        let share = counts[2] as f64 / 30_000.0;
        assert!((share - 0.75).abs() < 0.02, "{share}");
        assert_eq!(pick_weighted(&mut rng, &[0.0, -1.0]), None);
    }

    #[test]
    fn normal_has_unit_variance() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
        let xs: Vec<f64> = (0..20_000).map(|_| normal(&mut rng)).collect();
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / xs.len() as f64;
        assert!(
            mean.abs() < 0.03 && (var - 1.0).abs() < 0.05,
            "{mean} {var}"
        );
    }
}
