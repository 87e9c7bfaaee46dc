//! Where objects go: against a wall, beside, in front of, across from or on top of another, in
//! a corner or the middle of the room; and the objects many rooms share.

use rand::Rng;

use super::*;

impl<R: Rng> Furnisher<'_, R> {
    /// The walls, those without doors first, each group in random order.
    pub(super) fn sides(&mut self) -> Vec<Side> {
        let mut sides = Side::ALL.to_vec();
        for i in (1..sides.len()).rev() {
            let j = self.rng.random_range(0..=i);
            sides.swap(i, j);
        }
        sides.sort_by_key(|s| self.door_sides.contains(s));
        sides
    }

    /// Puts `s` with its back against `side`, centred at `along` on the wall, at height `z0`.
    pub(super) fn against(&mut self, s: &Spec, side: Side, along: f64, z0: f64) -> Option<usize> {
        let f = side.inward();
        let i = self.inner;
        let (cx, cy) = match side {
            Side::South => (along, i.y0 + s.d / 2.0),
            Side::North => (along, i.y1 - s.d / 2.0),
            Side::West => (i.x0 + s.d / 2.0, along),
            Side::East => (i.x1 - s.d / 2.0, along),
        };
        let item = self.item(s, oriented(q(cx), q(cy), f, s.w, s.d), f, z0, None);
        self.accept(item)
    }

    /// The range of centres along a wall for an object of width `w`.
    pub(super) fn along_range(&self, side: Side, w: f64) -> Option<(f64, f64)> {
        let (lo, hi) = if side.along_x() {
            (self.inner.x0, self.inner.x1)
        } else {
            (self.inner.y0, self.inner.y1)
        };
        let (a, b) = (lo + w / 2.0, hi - w / 2.0);
        (b >= a).then_some((a, b))
    }

    /// Puts `s` against some wall at height `z0`.
    pub(super) fn on_wall(&mut self, s: &Spec, align: Align, z0: f64) -> Option<usize> {
        let sides = self.sides();
        for t in 0..TRIES {
            let side = sides[t % 4];
            let Some((a, b)) = self.along_range(side, s.w) else {
                continue;
            };
            let along = match align {
                Align::Any => uniform(self.rng, a, b),
                Align::Center => {
                    let m = (a + b) / 2.0;
                    let j = ((b - a) / 2.0).min(0.3);
                    uniform(self.rng, m - j, m + j)
                }
                Align::End => {
                    if self.rng.random_bool(0.5) {
                        a
                    } else {
                        b
                    }
                }
            };
            if let Some(i) = self.against(s, side, along, z0) {
                return Some(i);
            }
        }
        None
    }

    pub(super) fn wall(&mut self, s: &Spec, align: Align) -> Option<usize> {
        self.on_wall(s, align, 0.0)
    }

    /// Like [`Self::wall`], narrowing the object (down to `min_w`) until it fits.
    pub(super) fn wall_fit(&mut self, s: &Spec, align: Align, min_w: f64) -> Option<usize> {
        let mut w = s.w;
        while w >= min_w - 1e-9 {
            if let Some(i) = self.wall(&s.clone().with_width(w), align) {
                return Some(i);
            }
            w *= 0.8;
        }
        None
    }

    /// Puts `s` beside `anchor` along the same wall, on its right (`right`) or left.
    pub(super) fn beside(
        &mut self,
        anchor: usize,
        s: &Spec,
        right: bool,
        gap: f64,
    ) -> Option<usize> {
        let a = &self.items[anchor];
        let off = (a.width() / 2.0 + gap + s.w / 2.0) * if right { 1.0 } else { -1.0 };
        let c = a.point(off, -a.depth() / 2.0 + s.d / 2.0);
        let f = a.forward;
        let item = self.item(s, oriented(q(c[0]), q(c[1]), f, s.w, s.d), f, 0.0, None);
        self.accept(item)
    }

    /// Puts `s` in front of `anchor`, `gap` away, facing it (`facing`) or the same way.
    pub(super) fn front(
        &mut self,
        anchor: usize,
        s: &Spec,
        gap: f64,
        facing: bool,
    ) -> Option<usize> {
        let a = &self.items[anchor];
        let c = a.point(0.0, a.depth() / 2.0 + gap + s.d / 2.0);
        let f = if facing {
            [-a.forward[0], -a.forward[1]]
        } else {
            a.forward
        };
        let item = self.item(s, oriented(q(c[0]), q(c[1]), f, s.w, s.d), f, 0.0, None);
        self.accept(item)
    }

    /// Puts `s` at the side of `anchor`, `gap` away, turned to face it.
    pub(super) fn flank(
        &mut self,
        anchor: usize,
        s: &Spec,
        right: bool,
        gap: f64,
    ) -> Option<usize> {
        let a = &self.items[anchor];
        let sign = if right { 1.0 } else { -1.0 };
        let c = a.point(sign * (a.width() / 2.0 + gap + s.d / 2.0), 0.0);
        let s1 = a.axis1();
        let f = [-sign * s1[0], -sign * s1[1]];
        let item = self.item(s, oriented(q(c[0]), q(c[1]), f, s.w, s.d), f, 0.0, None);
        self.accept(item)
    }

    /// Puts `s` against the wall facing `anchor`'s front, across from it, at height `z0`.
    pub(super) fn opposite(&mut self, anchor: usize, s: &Spec, z0: f64) -> Option<usize> {
        let a = &self.items[anchor];
        let side = Side::facing([-a.forward[0], -a.forward[1]]);
        let along = if side.along_x() {
            a.rect.cx()
        } else {
            a.rect.cy()
        };
        self.against(s, side, along, z0)
    }

    /// Puts `s` against the wall behind `anchor`, centred on it, at height `z0`.
    pub(super) fn above(&mut self, anchor: usize, s: &Spec, z0: f64) -> Option<usize> {
        let a = &self.items[anchor];
        let side = Side::facing(a.forward);
        let along = if side.along_x() {
            a.rect.cx()
        } else {
            a.rect.cy()
        };
        self.against(s, side, along, z0)
    }

    /// Puts `s` free-standing near the middle of the room, along its longer side.
    pub(super) fn center(&mut self, s: &Spec) -> Option<usize> {
        let i = self.inner;
        for t in 0..TRIES {
            let long_x = i.w() >= i.h();
            let f: [f64; 2] = match (long_x, self.rng.random_bool(0.5)) {
                // An object faces across the room's long axis when its depth is its long side.
                (true, true) => [1.0, 0.0],
                (true, false) => [-1.0, 0.0],
                (false, true) => [0.0, 1.0],
                (false, false) => [0.0, -1.0],
            };
            let (w_x, w_y) = if f[0].abs() > 0.5 {
                (s.d, s.w)
            } else {
                (s.w, s.d)
            };
            let spread = 0.15 + 0.05 * t as f64;
            let jx = ((i.w() - w_x) / 2.0).max(0.0) * spread;
            let jy = ((i.h() - w_y) / 2.0).max(0.0) * spread;
            let cx = i.cx() + uniform(self.rng, -jx, jx);
            let cy = i.cy() + uniform(self.rng, -jy, jy);
            let item = self.item(s, oriented(q(cx), q(cy), f, s.w, s.d), f, 0.0, None);
            if let Some(k) = self.accept(item) {
                return Some(k);
            }
        }
        None
    }

    /// Puts `s` on top of `anchor` at local `(a, b)`.
    pub(super) fn on_top(&mut self, anchor: usize, s: &Spec, a: f64, b: f64) -> Option<usize> {
        let an = &self.items[anchor];
        let c = an.point(a, b);
        let f = an.forward;
        let z0 = an.support_z;
        let item = self.item(
            s,
            oriented(q(c[0]), q(c[1]), f, s.w, s.d),
            f,
            z0,
            Some(anchor),
        );
        self.accept(item)
    }

    /// Hangs `s` at height `z0` above the centre of `anchor`.
    pub(super) fn hang_over(&mut self, anchor: usize, s: &Spec, z0: f64) -> Option<usize> {
        let an = &self.items[anchor];
        let (cx, cy, f) = (an.rect.cx(), an.rect.cy(), an.forward);
        let item = self.item(s, oriented(q(cx), q(cy), f, s.w, s.d), f, z0, None);
        self.accept(item)
    }

    /// Chairs (or benches) around a table, facing it: along both long sides, and at the ends
    /// when `ends`; at most `max`.
    pub(super) fn around(
        &mut self,
        table: usize,
        make: &dyn Fn(&mut Self) -> Spec,
        max: usize,
        ends: bool,
    ) {
        let t = self.items[table].clone();
        let probe = make(self);
        let (tw, td) = (t.width(), t.depth());
        // The long sides are the ones along the table's longer extent.
        let long_is_depth = td >= tw;
        let (long, short) = if long_is_depth { (td, tw) } else { (tw, td) };
        let per_side = ((long / probe.w.max(0.5)).floor() as usize).clamp(1, 6);
        let mut spots: Vec<(f64, f64, [f64; 2])> = Vec::new();
        let gap = 0.05;
        for k in 0..per_side {
            let along = -long / 2.0 + long * (k as f64 + 0.5) / per_side as f64;
            for sign in [1.0, -1.0] {
                let off = sign * (short / 2.0 + gap + probe.d / 2.0);
                let (a, b) = if long_is_depth {
                    (off, along)
                } else {
                    (along, off)
                };
                spots.push((a, b, [0.0, 0.0]));
            }
        }
        if ends && long >= 1.5 {
            for sign in [1.0, -1.0] {
                let off = sign * (long / 2.0 + gap + probe.d / 2.0);
                let (a, b) = if long_is_depth {
                    (0.0, off)
                } else {
                    (off, 0.0)
                };
                spots.push((a, b, [0.0, 0.0]));
            }
        }
        let mut placed = 0;
        for (a, b, _) in spots {
            if placed >= max {
                break;
            }
            let s = if placed == 0 {
                probe.clone()
            } else {
                make(self)
            };
            let c = t.point(a, b);
            // Face the table: forward points from the chair to the table's centre.
            let (dx, dy) = (t.rect.cx() - c[0], t.rect.cy() - c[1]);
            let f = if dx.abs() > dy.abs() {
                [dx.signum(), 0.0]
            } else {
                [0.0, dy.signum()]
            };
            let item = self.item(&s, oriented(q(c[0]), q(c[1]), f, s.w, s.d), f, 0.0, None);
            if self.accept(item).is_some() {
                placed += 1;
            }
        }
    }

    // Objects found in many rooms, and the common ways of placing them.

    /// A shelf unit of wood or metal.
    pub(super) fn shelf(&mut self, name: &'static str) -> Spec {
        let palette = if self.p(0.7) { pal::WOOD } else { pal::METAL };
        self.spec(&Kind {
            name,
            palette,
            ..kind::SHELF
        })
    }

    /// `n` shelf units against the walls, each narrowed (down to `min_w`) until it fits.
    pub(super) fn shelves(&mut self, name: &'static str, n: usize, min_w: f64) {
        for _ in 0..n {
            let s = self.shelf(name);
            self.wall_fit(&s, Align::Any, min_w);
        }
    }

    pub(super) fn mirror(&mut self, w: Range, h: Range) -> Spec {
        self.spec(&Kind {
            w,
            h,
            ..kind::MIRROR
        })
    }

    pub(super) fn tv(&mut self, w: Range) -> Spec {
        self.spec(&Kind { w, ..kind::TV })
    }

    /// Something against a corner, such as a plant.
    pub(super) fn corner(&mut self, s: &Spec) -> Option<usize> {
        self.wall(s, Align::End)
    }

    /// A `k` against a wall.
    pub(super) fn put_wall(&mut self, k: &Kind, align: Align) -> Option<usize> {
        let s = self.spec(k);
        self.wall(&s, align)
    }

    /// A `k` against a wall, narrowed (down to `min_w`) until it fits.
    pub(super) fn put_wall_fit(&mut self, k: &Kind, align: Align, min_w: f64) -> Option<usize> {
        let s = self.spec(k);
        self.wall_fit(&s, align, min_w)
    }

    /// A `k` on a wall at height `z0`.
    pub(super) fn put_on_wall(&mut self, k: &Kind, align: Align, z0: f64) -> Option<usize> {
        let s = self.spec(k);
        self.on_wall(&s, align, z0)
    }

    /// A `k` against a corner.
    pub(super) fn put_corner(&mut self, k: &Kind) -> Option<usize> {
        let s = self.spec(k);
        self.corner(&s)
    }

    /// A `k` free-standing near the middle of the room.
    pub(super) fn put_center(&mut self, k: &Kind) -> Option<usize> {
        let s = self.spec(k);
        self.center(&s)
    }

    /// A `table` near the middle of the room with up to `max` seats of kind `seat` around it
    /// (see [`Self::around`]).
    pub(super) fn seated_table(
        &mut self,
        table: &Kind,
        seat: &Kind,
        max: usize,
        ends: bool,
    ) -> Option<usize> {
        let t = self.put_center(table)?;
        self.around(t, &|f: &mut Self| f.spec(seat), max, ends);
        Some(t)
    }

    /// With probability `p`, a table lamp on `stand` (where it was placed).
    pub(super) fn lamp_on(&mut self, stand: Option<usize>, p: f64) {
        if let Some(st) = stand
            && self.p(p)
        {
            let l = self.spec(&kind::TABLE_LAMP);
            self.on_top(st, &l, 0.0, 0.0);
        }
    }

    pub(super) fn pictures(&mut self, n: usize) {
        for _ in 0..n {
            let s = self.spec(&kind::PICTURE);
            let z0 = uniform(self.rng, 1.2, 1.5);
            self.on_wall(&s, Align::Any, z0);
        }
    }
}
