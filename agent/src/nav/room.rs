//! The target of a drive: a room's footprint polygon and the goal cells inside it.

use sim::Pose2;

use super::NavError;
use super::astar::GoalSet;
use super::footprint::{ChairShape, FootprintCheck};
use super::grid::GridMap;

/// A simple polygon on the floor plane (x, y in metres), such as a region's footprint. Either
/// winding is accepted; inside is decided by the even-odd rule.
#[derive(Debug, Clone, PartialEq)]
pub struct Footprint {
    vertices: Vec<[f64; 2]>,
}

impl Footprint {
    /// A footprint from its vertices (the closing edge back to the first is implied; a repeated
    /// last vertex is dropped). Errors: fewer than three distinct vertices, a non-finite
    /// coordinate, or zero area.
    pub fn new(vertices: &[[f64; 2]]) -> Result<Self, NavError> {
        let mut v: Vec<[f64; 2]> = vertices.to_vec();
        if v.len() > 1 && v.first() == v.last() {
            v.pop();
        }
        if let Some(bad) = v
            .iter()
            .position(|p| !(p[0].is_finite() && p[1].is_finite()))
        {
            return Err(NavError::BadFootprint {
                reason: format!("vertex {bad} is not finite: {:?}", v[bad]),
            });
        }
        if v.len() < 3 {
            return Err(NavError::BadFootprint {
                reason: format!("{} vertices, expected at least 3", v.len()),
            });
        }
        let fp = Self { vertices: v };
        if fp.signed_area_m2().abs() < 1e-9 {
            return Err(NavError::BadFootprint {
                reason: "the polygon has zero area".to_owned(),
            });
        }
        Ok(fp)
    }

    /// The vertices, in the order given.
    pub fn vertices(&self) -> &[[f64; 2]] {
        &self.vertices
    }

    fn edges(&self) -> impl Iterator<Item = ([f64; 2], [f64; 2])> + '_ {
        let n = self.vertices.len();
        (0..n).map(move |i| (self.vertices[i], self.vertices[(i + 1) % n]))
    }

    /// The signed area (shoelace), square metres: positive for counter-clockwise vertices.
    pub fn signed_area_m2(&self) -> f64 {
        0.5 * self
            .edges()
            .map(|(a, b)| a[0] * b[1] - b[0] * a[1])
            .sum::<f64>()
    }

    /// The area centroid, metres.
    pub fn centroid_m(&self) -> [f64; 2] {
        let a = self.signed_area_m2();
        let (mut cx, mut cy) = (0.0, 0.0);
        for (p, q) in self.edges() {
            let cross = p[0] * q[1] - q[0] * p[1];
            cx += (p[0] + q[0]) * cross;
            cy += (p[1] + q[1]) * cross;
        }
        [cx / (6.0 * a), cy / (6.0 * a)]
    }

    /// The bounding box ([x_min, y_min], [x_max, y_max]), metres.
    pub fn bbox_m(&self) -> ([f64; 2], [f64; 2]) {
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        for p in &self.vertices {
            lo = [lo[0].min(p[0]), lo[1].min(p[1])];
            hi = [hi[0].max(p[0]), hi[1].max(p[1])];
        }
        (lo, hi)
    }

    /// Whether the point lies inside (even-odd rule; points on the boundary may go either way).
    pub fn contains(&self, p: [f64; 2]) -> bool {
        scenes::point_in_polygon(p, &self.vertices)
    }

    /// The distance from the point to the nearest edge, metres (inside or out).
    pub fn boundary_distance_m(&self, p: [f64; 2]) -> f64 {
        self.edges()
            .map(|(a, b)| segment_distance(p, a, b))
            .fold(f64::INFINITY, f64::min)
    }

    /// How far inside the polygon the point lies: the boundary distance when inside, its
    /// negative when outside, metres.
    pub fn depth_m(&self, p: [f64; 2]) -> f64 {
        let d = self.boundary_distance_m(p);
        if self.contains(p) { d } else { -d }
    }

    /// Whether the whole chair standing at `pose` lies inside the polygon: every point of its
    /// sampled outline ([`ChairShape::outline_at`], 4 cm apart) at least `margin_m` inside.
    pub fn holds_outline(&self, shape: &ChairShape, pose: Pose2, margin_m: f64) -> bool {
        shape
            .outline_at(pose)
            .into_iter()
            .all(|p| self.depth_m(p) >= margin_m)
    }
}

fn segment_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    segment_projection(p, a, b).0
}

/// The distance from `p` to the segment `ab`, and the fraction along it (0 at `a`, 1 at `b`) of
/// the segment's point nearest `p`.
pub(super) fn segment_projection(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> (f64, f64) {
    let (abx, aby) = (b[0] - a[0], b[1] - a[1]);
    let len2 = abx * abx + aby * aby;
    let t = if len2 > 0.0 {
        (((p[0] - a[0]) * abx + (p[1] - a[1]) * aby) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let (dx, dy) = (a[0] + t * abx - p[0], a[1] + t * aby - p[1]);
    ((dx * dx + dy * dy).sqrt(), t)
}

/// How a room's goal cells were chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GoalKind {
    /// Every free cell whose centre lies inside the footprint at least the margin from its edges.
    Interior,
    /// No cell met the margin: the single free cell nearest the footprint's pole of
    /// inaccessibility (its interior point farthest from the edges).
    NearestToPole,
}

/// A room as a planning target: its footprint and the goal cells the planner aims for.
#[derive(Debug, Clone, PartialEq)]
pub struct RoomGoal {
    footprint: Footprint,
    goals: GoalSet,
    kind: GoalKind,
    margin_m: f64,
    pole_m: [f64; 2],
}

impl RoomGoal {
    /// The goal cells of a room on a grid: the free cells whose centres lie inside the footprint
    /// at least `margin_m` from its edges, or, when there is none, the free cell nearest the
    /// pole of inaccessibility. Errors: the grid has no free cell at all.
    pub fn new<G: GridMap + ?Sized>(
        grid: &G,
        footprint: Footprint,
        margin_m: f64,
    ) -> Result<Self, NavError> {
        Self::with_room_to_turn(grid, footprint, margin_m, 0.0)
    }

    /// [`RoomGoal::new`], keeping of the interior cells those whose distance to the nearest
    /// obstacle ([`GridMap::clearances_m`]) is at least `turn_clearance_m` (the chair's turning
    /// radius and a margin: there the chair fits whichever way it faces). When no interior cell
    /// has that room, or the grid knows no distances, every interior cell stays a goal.
    pub fn with_room_to_turn<G: GridMap + ?Sized>(
        grid: &G,
        footprint: Footprint,
        margin_m: f64,
        turn_clearance_m: f64,
    ) -> Result<Self, NavError> {
        let distances = grid
            .clearances_m()
            .filter(|d| d.len() == grid.width() * grid.height());
        let margin_m = if margin_m.is_finite() {
            margin_m.max(0.0)
        } else {
            0.0
        };
        let (lo, hi) = footprint.bbox_m();
        let (w, h) = (grid.width(), grid.height());
        let range = |a: f64, b: f64, n: usize| -> (usize, usize) {
            let a = a.floor().max(0.0);
            let b = b.floor().min(n as f64 - 1.0);
            (a as usize, b.max(-1.0) as usize)
        };
        let g_lo = grid.world_to_grid_f(lo[0], lo[1]);
        let g_hi = grid.world_to_grid_f(hi[0], hi[1]);
        let (x0, x1) = range(g_lo[0], g_hi[0], w);
        let (y0, y1) = range(g_lo[1], g_hi[1], h);
        let in_grid = g_hi[0] >= 0.0 && g_hi[1] >= 0.0 && g_lo[0] < w as f64 && g_lo[1] < h as f64;

        let mut interior = Vec::new();
        let mut roomy = Vec::new();
        // The pole is searched at the grid's resolution over every cell centre inside the
        // footprint, free or not: it is a property of the room, not of the furniture.
        let mut pole: Option<(f64, [f64; 2])> = None;
        if in_grid {
            for iy in y0..=y1 {
                for ix in x0..=x1 {
                    let c = grid.cell_to_world(ix, iy);
                    if !footprint.contains(c) {
                        continue;
                    }
                    let d = footprint.boundary_distance_m(c);
                    if pole.is_none_or(|(best, _)| d > best) {
                        pole = Some((d, c));
                    }
                    if d >= margin_m && grid.is_free(ix, iy) {
                        interior.push((ix, iy));
                        if turn_clearance_m > 0.0
                            && distances.is_some_and(|dist| {
                                f64::from(dist[iy * w + ix]) >= turn_clearance_m
                            })
                        {
                            roomy.push((ix, iy));
                        }
                    }
                }
            }
        }
        let pole_m = pole.map_or_else(|| footprint.centroid_m(), |(_, c)| c);
        if !roomy.is_empty() {
            interior = roomy;
        }
        let (goals, kind) = if interior.is_empty() {
            let cell = nearest_free_to_point(grid, pole_m).ok_or(NavError::NoGoalCell)?;
            (GoalSet::new(w, h, [cell]), GoalKind::NearestToPole)
        } else {
            (GoalSet::new(w, h, interior), GoalKind::Interior)
        };
        Ok(Self {
            footprint,
            goals,
            kind,
            margin_m,
            pole_m,
        })
    }

    /// The room's footprint.
    pub fn footprint(&self) -> &Footprint {
        &self.footprint
    }

    /// The goal cells.
    pub fn goals(&self) -> &GoalSet {
        &self.goals
    }

    /// How the goal cells were chosen.
    pub fn kind(&self) -> GoalKind {
        self.kind
    }

    /// The margin the goal cells keep from the footprint's edges, metres.
    pub fn margin_m(&self) -> f64 {
        self.margin_m
    }

    /// The footprint's pole of inaccessibility at grid resolution, metres.
    pub fn pole_m(&self) -> [f64; 2] {
        self.pole_m
    }

    /// The room with its fallback goal ([`GoalKind::NearestToPole`]) moved, where the chair does
    /// not fit at it whichever way it faces, to the cell nearest the pole inside the footprint
    /// where it does ([`FootprintCheck::fits_at`] with `margin_m`): in a toilet the chair is
    /// sent where it can stand, not to the middle of the room against the bowl. Interior goals,
    /// and rooms with no such cell, are left as they are.
    pub fn fitted_to_chair<G: GridMap + ?Sized>(
        mut self,
        grid: &G,
        check: &FootprintCheck<'_>,
        margin_m: f64,
    ) -> Self {
        if self.kind != GoalKind::NearestToPole {
            return self;
        }
        let fits = |&(ix, iy): &(usize, usize)| {
            let c = grid.cell_to_world(ix, iy);
            check.fits_at(c[0], c[1], margin_m)
        };
        if self.goals.cells().iter().any(fits) {
            return self;
        }
        let mut cells: Vec<(f64, (usize, usize))> = self
            .room_cells(grid)
            .into_iter()
            .map(|(ix, iy)| {
                let c = grid.cell_to_world(ix, iy);
                let d = (c[0] - self.pole_m[0]).hypot(c[1] - self.pole_m[1]);
                (d, (ix, iy))
            })
            .collect();
        cells.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        if let Some(&(_, cell)) = cells.iter().find(|(_, cell)| fits(cell)) {
            self.goals = GoalSet::new(grid.width(), grid.height(), [cell]);
        }
        self
    }

    /// The free cells whose centres lie inside the footprint, row by row.
    fn room_cells<G: GridMap + ?Sized>(&self, grid: &G) -> Vec<(usize, usize)> {
        let (lo, hi) = self.footprint.bbox_m();
        let g_lo = grid.world_to_grid_f(lo[0], lo[1]);
        let g_hi = grid.world_to_grid_f(hi[0], hi[1]);
        let clamp = |v: f64, n: usize| v.floor().clamp(0.0, n as f64 - 1.0) as usize;
        let (x0, x1) = (clamp(g_lo[0], grid.width()), clamp(g_hi[0], grid.width()));
        let (y0, y1) = (clamp(g_lo[1], grid.height()), clamp(g_hi[1], grid.height()));
        let mut out = Vec::new();
        for iy in y0..=y1 {
            for ix in x0..=x1 {
                if grid.is_free(ix, iy) && self.footprint.contains(grid.cell_to_world(ix, iy)) {
                    out.push((ix, iy));
                }
            }
        }
        out
    }

    /// Whether the chair fits where a drive into this room ends: at some free cell that is a
    /// goal or lies at least `arrive_depth_m` inside the footprint, its footprint keeps
    /// `margin_m` from every obstacle facing some direction ([`FootprintCheck::fits_at`]). A
    /// closet shallower than the chair is long has no such pose: the drive's reason is then
    /// the room, not the driving. The roomiest cells are tried first, so a room that holds the
    /// chair answers at its first cell.
    pub fn holds_chair<G: GridMap + ?Sized>(
        &self,
        grid: &G,
        check: &FootprintCheck<'_>,
        arrive_depth_m: f64,
        margin_m: f64,
    ) -> bool {
        let clearance = grid.clearances_m();
        let mut cells: Vec<(f32, (usize, usize))> = self
            .room_cells(grid)
            .into_iter()
            .filter(|&(ix, iy)| {
                self.goals.contains(ix, iy)
                    || self.footprint.depth_m(grid.cell_to_world(ix, iy)) >= arrive_depth_m
            })
            .map(|(ix, iy)| {
                let d = clearance.map_or(0.0, |c| c[iy * grid.width() + ix]);
                (d, (ix, iy))
            })
            .collect();
        cells.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
        cells.iter().any(|&(_, (ix, iy))| {
            let c = grid.cell_to_world(ix, iy);
            check.fits_at(c[0], c[1], margin_m)
        })
    }
}

/// The free cell whose centre is nearest the point (ties to the lowest (iy, ix)), over the whole
/// grid; `None` when no cell is free.
fn nearest_free_to_point<G: GridMap + ?Sized>(grid: &G, p: [f64; 2]) -> Option<(usize, usize)> {
    let mut best: Option<(f64, (usize, usize))> = None;
    for iy in 0..grid.height() {
        for ix in 0..grid.width() {
            if !grid.is_free(ix, iy) {
                continue;
            }
            let c = grid.cell_to_world(ix, iy);
            let d2 = (c[0] - p[0]).powi(2) + (c[1] - p[1]).powi(2);
            if best.is_none_or(|(b, _)| d2 < b) {
                best = Some((d2, (ix, iy)));
            }
        }
    }
    best.map(|(_, c)| c)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nav::grid::OccupancyMap;

    fn square(x0: f64, y0: f64, side: f64) -> Footprint {
        Footprint::new(&[
            [x0, y0],
            [x0 + side, y0],
            [x0 + side, y0 + side],
            [x0, y0 + side],
        ])
        .unwrap()
    }

    #[test]
    fn polygon_geometry() {
        let s = square(1.0, 1.0, 2.0);
        assert!((s.signed_area_m2() - 4.0).abs() < 1e-12);
        assert_eq!(s.centroid_m(), [2.0, 2.0]);
        assert!(s.contains([1.5, 2.9]));
        assert!(!s.contains([3.1, 2.0]));
        assert!((s.boundary_distance_m([1.5, 2.0]) - 0.5).abs() < 1e-12);
        assert!((s.depth_m([4.0, 2.0]) + 1.0).abs() < 1e-12);
        assert!(Footprint::new(&[[0.0, 0.0], [1.0, 0.0]]).is_err());
        assert!(Footprint::new(&[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]).is_err());
    }

    #[test]
    fn goal_cells_keep_the_margin() {
        let m = OccupancyMap::new(40, 40, 0.1, [0.0; 2]).unwrap();
        let room = RoomGoal::new(&m, square(1.0, 1.0, 2.0), 0.5).unwrap();
        assert_eq!(room.kind(), GoalKind::Interior);
        // Centres 1.55..2.45 in each axis: ten cells a side.
        assert_eq!(room.goals().len(), 100);
        for &(ix, iy) in room.goals().cells() {
            let c = m.cell_to_world(ix, iy);
            assert!(room.footprint().boundary_distance_m(c) >= 0.5);
        }
    }

    #[test]
    fn tight_rooms_fall_back_to_the_pole() {
        let mut m = OccupancyMap::new(40, 40, 0.1, [0.0; 2]).unwrap();
        // The room's middle is furniture; the nearest free cell to its pole is outside it.
        m.fill_rect_m([0.9, 0.9], [2.1, 2.1], false);
        let room = RoomGoal::new(&m, square(1.0, 1.0, 1.0), 0.2).unwrap();
        assert_eq!(room.kind(), GoalKind::NearestToPole);
        assert_eq!(room.goals().len(), 1);
        let (ix, iy) = room.goals().cells()[0];
        assert!(m.is_free(ix, iy));
    }

    /// A walled box room with inner corners (0, 0) and (`w`, `h`) on a 5 cm grid, its cells'
    /// distances to the walls exact and free where they reach 0.35 m, as the sim's grid is.
    fn box_room(w: f64, h: f64) -> (OccupancyMap, Footprint) {
        let cell = 0.05;
        let (nx, ny) = ((w / cell).round() as usize, (h / cell).round() as usize);
        let mut m = OccupancyMap::new(nx, ny, cell, [0.0, 0.0]).unwrap();
        let mut d = vec![0.0f32; nx * ny];
        for iy in 0..ny {
            for ix in 0..nx {
                let [x, y] = m.cell_to_world(ix, iy);
                let c = x.min(w - x).min(y).min(h - y);
                d[iy * nx + ix] = c as f32;
                m.set_free(ix, iy, c >= 0.35);
            }
        }
        let room = Footprint::new(&[[0.0, 0.0], [w, 0.0], [w, h], [0.0, h]]).unwrap();
        (m.with_clearances(d).unwrap(), room)
    }

    #[test]
    fn a_room_holds_the_chair_only_where_its_footprint_fits() {
        use crate::nav::footprint::ChairShape;
        let shape = ChairShape::default();
        // (width, depth, fits): the chair is 1.10 m long and 0.64 m wide, and keeps 3 cm.
        for (w, h, fits) in [
            (3.0, 3.0, true),
            (1.4, 0.9, true),
            (0.9, 1.4, true),
            (1.0, 0.9, false),
            (1.1, 1.1, false),
        ] {
            let (m, footprint) = box_room(w, h);
            let check = FootprintCheck::new(&m, &shape).unwrap();
            let room = RoomGoal::new(&m, footprint, 0.75)
                .unwrap()
                .fitted_to_chair(&m, &check, 0.03);
            assert_eq!(
                room.holds_chair(&m, &check, 0.6, 0.03),
                fits,
                "{w} m x {h} m"
            );
        }
    }
}
