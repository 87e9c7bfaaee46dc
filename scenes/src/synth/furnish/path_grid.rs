//! The free-floor check: whether the doors of a room stay joined by a path a wheelchair fits,
//! and a turning circle stays reachable, as objects are added (see the parent module).

use super::{CELL_M, PATH_HALF_WIDTH_M, TURN_RADIUS_M};
use crate::synth::geom::Rect;

/// The free-floor check: a grid over the room with the cells where doors are.
pub(super) struct PathGrid {
    x0: f64,
    y0: f64,
    nx: usize,
    ny: usize,
    /// Cells covered by objects on the floor.
    occupied: Vec<bool>,
    /// Distance from each cell's centre to the walls, metres.
    wall_clear: Vec<f64>,
    /// One cell just inside each door.
    pub(super) doors: Vec<usize>,
    /// Whether a turning circle must stay reachable.
    turn: bool,
}

impl PathGrid {
    pub(super) fn new(inner: Rect, door_points: &[[f64; 2]], turn: bool) -> PathGrid {
        let nx = ((inner.w() / CELL_M).ceil() as usize).max(1);
        let ny = ((inner.h() / CELL_M).ceil() as usize).max(1);
        let mut wall_clear = vec![0.0; nx * ny];
        for j in 0..ny {
            for i in 0..nx {
                let x = inner.x0 + (i as f64 + 0.5) * CELL_M;
                let y = inner.y0 + (j as f64 + 0.5) * CELL_M;
                wall_clear[j * nx + i] = inner.inner_distance(x, y);
            }
        }
        let mut g = PathGrid {
            x0: inner.x0,
            y0: inner.y0,
            nx,
            ny,
            occupied: vec![false; nx * ny],
            wall_clear,
            doors: Vec::new(),
            turn: false,
        };
        g.doors = door_points
            .iter()
            .filter_map(|p| g.cell_of(p[0], p[1]))
            .collect();
        g.doors.sort_unstable();
        g.doors.dedup();
        // Door cells that the empty room cannot reach (an odd corner) are not held against the
        // furniture; the turning circle is asked for only where the empty room has one.
        let clear = g.clearance(&g.occupied);
        let seen = g.reach(&clear);
        g.doors.retain(|&d| seen[d]);
        g.turn = turn
            && seen
                .iter()
                .zip(&clear)
                .any(|(s, c)| *s && *c >= TURN_RADIUS_M);
        g
    }

    fn cell_of(&self, x: f64, y: f64) -> Option<usize> {
        let i = ((x - self.x0) / CELL_M).floor();
        let j = ((y - self.y0) / CELL_M).floor();
        if i < 0.0 || j < 0.0 || i as usize >= self.nx || j as usize >= self.ny {
            return None;
        }
        Some(j as usize * self.nx + i as usize)
    }

    fn mark(&self, occ: &mut [bool], r: &Rect) {
        let i0 = ((r.x0 - self.x0) / CELL_M).floor().max(0.0) as usize;
        let j0 = ((r.y0 - self.y0) / CELL_M).floor().max(0.0) as usize;
        let i1 = (((r.x1 - self.x0) / CELL_M).ceil().max(0.0) as usize).min(self.nx);
        let j1 = (((r.y1 - self.y0) / CELL_M).ceil().max(0.0) as usize).min(self.ny);
        for j in j0..j1 {
            for i in i0..i1 {
                occ[j * self.nx + i] = true;
            }
        }
    }

    /// The clearance of each cell: its distance to the nearest wall or object, metres, taken
    /// short by half a cell's diagonal so that it never overstates the true distance.
    fn clearance(&self, occ: &[bool]) -> Vec<f64> {
        let sq = crate::planar::squared_distance_transform(occ, self.nx, self.ny);
        sq.iter()
            .zip(&self.wall_clear)
            .map(|(d2, w)| {
                let obj = d2.sqrt() * CELL_M - CELL_M * std::f64::consts::FRAC_1_SQRT_2;
                obj.min(*w)
            })
            .collect()
    }

    /// The cells reachable through cells of clearance at least half the path width from the
    /// first door.
    fn reach(&self, clear: &[f64]) -> Vec<bool> {
        let mut seen = vec![false; clear.len()];
        let Some(&start) = self.doors.first() else {
            return seen;
        };
        if clear[start] < PATH_HALF_WIDTH_M {
            return seen;
        }
        let mut stack = vec![start];
        seen[start] = true;
        while let Some(c) = stack.pop() {
            let (i, j) = (c % self.nx, c / self.nx);
            let mut push = |n: usize| {
                if !seen[n] && clear[n] >= PATH_HALF_WIDTH_M {
                    seen[n] = true;
                    stack.push(n);
                }
            };
            if i > 0 {
                push(c - 1);
            }
            if i + 1 < self.nx {
                push(c + 1);
            }
            if j > 0 {
                push(c - self.nx);
            }
            if j + 1 < self.ny {
                push(c + self.nx);
            }
        }
        seen
    }

    /// Whether the doors stay joined (and the turning circle reachable) with `r` added.
    pub(super) fn allows(&self, r: &Rect) -> bool {
        if self.doors.is_empty() {
            return true;
        }
        let mut occ = self.occupied.clone();
        self.mark(&mut occ, r);
        let clear = self.clearance(&occ);
        let seen = self.reach(&clear);
        if !self.doors.iter().all(|&d| seen[d]) {
            return false;
        }
        !self.turn
            || seen
                .iter()
                .zip(&clear)
                .any(|(s, c)| *s && *c >= TURN_RADIUS_M)
    }

    pub(super) fn add(&mut self, r: &Rect) {
        let mut occ = std::mem::take(&mut self.occupied);
        self.mark(&mut occ, r);
        self.occupied = occ;
    }
}
