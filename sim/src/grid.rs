//! The occupancy grid of a floor at the chair's height band: the same obstacles the physics
//! world collides with (band triangles and furniture boxes), plus everything outside the
//! regions' footprints and door openings, inflated by the chair's footprint radius.
//!
//! Each cell also keeps its clearance: the exact distance from its centre to the nearest obstacle
//! (the band triangles and furniture boxes seen from above, measured to the geometry itself, not
//! to the cells it touches), or to the nearest cell outside the walkable area, capped at
//! [`CLEARANCE_CAP_M`]. It is the distance field the planner and the controller check the
//! chair's footprint against.
//!
//! Inflation: a cell is free when it is not an obstacle and its clearance is at least
//! `inflation_radius_m`. The default radius, 0.35 m, is half the chair's 0.64 m width plus 3 cm:
//! the planner places the chair's reference point on free cells with the chair aligned to its
//! path, as it is in a doorway. A 0.8 m door then keeps a free gap of 0.8 - 2 x 0.35 = 0.1 m, two
//! cells at the default 5 cm. Turning in place needs more room (the chair's corners sweep a
//! 0.65 m radius); that is the planner's concern.

use std::collections::BTreeMap;

use scenes::{Floor, RegionMesh};

use crate::error::SimError;
use crate::geometry::StaticGeometry;
use crate::image::RgbImage;
use crate::world::{SimWorld, WorldConfig};

/// How the grid is laid out and inflated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridConfig {
    /// The side of a cell, metres. Default 0.05.
    pub cell_size_m: f64,
    /// The chair's footprint radius: free cells are at least this far from every obstacle cell,
    /// metres. Default 0.35 (half of 0.64 m plus 3 cm).
    pub inflation_radius_m: f64,
    /// Extra room around the floor's extent, metres. Default 0.5.
    pub margin_m: f64,
}

impl Default for GridConfig {
    fn default() -> Self {
        GridConfig {
            cell_size_m: 0.05,
            inflation_radius_m: 0.35,
            margin_m: 0.5,
        }
    }
}

/// The largest grid built, cells: 400 m x 400 m at 5 cm.
const MAX_CELLS: usize = 64_000_000;

/// The largest clearance a cell records, metres: beyond it every cell is as clear (the chair's
/// footprint reaches 0.65 m from its axle, so nothing farther matters to it).
pub const CLEARANCE_CAP_M: f64 = 1.0;

/// A 2D occupancy grid on the floor plane (x, y, metres). Cell `(ix, iy)` covers
/// `origin + [ix, ix + 1) x [iy, iy + 1)` cells; rows are stored with `iy` major.
#[derive(Debug, Clone, PartialEq)]
pub struct OccupancyGrid {
    width: usize,
    height: usize,
    cell_size_m: f64,
    origin_m: [f64; 2],
    inflation_radius_m: f64,
    obstacle: Vec<bool>,
    clearance_m: Vec<f32>,
    /// [`OccupancyGrid::is_free`] of every cell, worked out once: the planner asks it of the
    /// same cells many times in every search.
    free: Vec<bool>,
}

impl OccupancyGrid {
    /// The grid of a floor built from its region meshes (keyed by region index).
    pub fn from_floor(
        floor: &Floor,
        meshes: &BTreeMap<usize, RegionMesh>,
        world_config: &WorldConfig,
        config: &GridConfig,
    ) -> Result<Self, SimError> {
        let geometry = StaticGeometry::from_floor(floor, meshes, world_config)?;
        Self::from_geometry(&geometry, config)
    }

    /// The grid of a world's static geometry.
    pub fn from_world(world: &SimWorld, config: &GridConfig) -> Result<Self, SimError> {
        Self::from_geometry(world.geometry(), config)
    }

    /// The grid of extracted static geometry.
    pub fn from_geometry(geometry: &StaticGeometry, config: &GridConfig) -> Result<Self, SimError> {
        let s = config.cell_size_m;
        if !(s.is_finite() && s > 0.0) {
            return Err(SimError::config(
                "GridConfig::cell_size_m",
                s,
                "a positive size",
            ));
        }
        if !(config.inflation_radius_m.is_finite() && config.inflation_radius_m >= 0.0) {
            return Err(SimError::config(
                "GridConfig::inflation_radius_m",
                config.inflation_radius_m,
                "a finite radius >= 0",
            ));
        }
        if !(config.margin_m.is_finite() && config.margin_m >= 0.0) {
            return Err(SimError::config(
                "GridConfig::margin_m",
                config.margin_m,
                "a finite margin >= 0",
            ));
        }
        let [lo, hi] = geometry.bounds_m;
        let origin_m = [lo[0] - config.margin_m, lo[1] - config.margin_m];
        let width = (((hi[0] + config.margin_m - origin_m[0]) / s).ceil() as usize).max(1);
        let height = (((hi[1] + config.margin_m - origin_m[1]) / s).ceil() as usize).max(1);
        if width.saturating_mul(height) > MAX_CELLS {
            return Err(SimError::config(
                "GridConfig::cell_size_m",
                s,
                "a cell size giving at most 64 million cells for this floor",
            ));
        }
        let mut grid = OccupancyGrid {
            width,
            height,
            cell_size_m: s,
            origin_m,
            inflation_radius_m: config.inflation_radius_m,
            obstacle: vec![false; width * height],
            clearance_m: vec![CLEARANCE_CAP_M as f32; width * height],
            free: Vec::new(),
        };
        let flat = |t: &crate::geometry::Triangle| {
            [[t[0][0], t[0][1]], [t[1][0], t[1][1]], [t[2][0], t[2][1]]]
        };
        for tris in geometry.region_triangles.values() {
            for t in tris {
                let t = flat(t);
                grid.mark_triangle(&t);
                grid.lower_clearance(&t);
            }
        }
        for b in &geometry.boxes {
            for t in b.triangles() {
                grid.mark_triangle(&flat(&t));
            }
            grid.lower_clearance(&box_outline(b));
        }
        if !geometry.walkable.is_empty() {
            let allowed = grid.fill_polygons(&geometry.walkable);
            // The walkable area's edge lies between a walkable cell's centre and the centre of
            // the cell beyond it: half a cell closer than that cell's centre.
            let outside: Vec<bool> = allowed.iter().map(|a| !a).collect();
            let d2 = scenes::squared_distance_transform(&outside, width, height);
            for (k, a) in allowed.iter().enumerate() {
                grid.obstacle[k] |= !a;
                let d = ((d2[k].sqrt() - 0.5) * s).max(0.0) as f32;
                grid.clearance_m[k] = grid.clearance_m[k].min(d);
            }
        }
        for (c, &o) in grid.clearance_m.iter_mut().zip(&grid.obstacle) {
            // An obstacle cell's centre may lie just outside the geometry it touches: it still
            // counts as touching.
            if o {
                *c = c.min(0.5 * s as f32);
            }
        }
        // Free by the exact clearance of the cell's centre, not by its distance to the nearest
        // obstacle cell: obstacle cells are marked wherever geometry touches them, so the cell
        // distance can fall up to a cell short of the geometry, and a door a few centimetres
        // wider than twice the radius would keep no free cell.
        let r = (grid.inflation_radius_m - 1e-6) as f32;
        grid.free = grid
            .obstacle
            .iter()
            .zip(&grid.clearance_m)
            .map(|(&o, &c)| !o && c >= r)
            .collect();
        Ok(grid)
    }

    /// Marks every cell the triangle's projection touches (conservatively: any overlap).
    fn mark_triangle(&mut self, t: &[[f64; 2]; 3]) {
        if t.iter().flatten().any(|v| !v.is_finite()) {
            return;
        }
        let s = self.cell_size_m;
        let ymin = t.iter().map(|p| p[1]).fold(f64::INFINITY, f64::min);
        let ymax = t.iter().map(|p| p[1]).fold(f64::NEG_INFINITY, f64::max);
        let r0 = ((ymin - self.origin_m[1]) / s).floor().max(0.0);
        let r1 = ((ymax - self.origin_m[1]) / s)
            .floor()
            .min(self.height as f64 - 1.0);
        if r0 > r1 {
            return;
        }
        for r in r0 as usize..=r1 as usize {
            let y_lo = self.origin_m[1] + r as f64 * s;
            let y_hi = y_lo + s;
            let Some((xa, xb)) = x_extent_in_strip(t, y_lo, y_hi) else {
                continue;
            };
            let c0 = ((xa - self.origin_m[0]) / s).floor().max(0.0);
            let c1 = ((xb - self.origin_m[0]) / s)
                .floor()
                .min(self.width as f64 - 1.0);
            if c0 > c1 {
                continue;
            }
            let row = r * self.width;
            for c in c0 as usize..=c1 as usize {
                self.obstacle[row + c] = true;
            }
        }
    }

    /// Lowers the clearance of every cell within [`CLEARANCE_CAP_M`] of the convex polygon
    /// (a triangle, a box seen from above; degenerate ones, such as a vertical wall's triangle,
    /// are segments) to the distance from its centre to the polygon.
    fn lower_clearance(&mut self, poly: &[[f64; 2]]) {
        if poly.iter().flatten().any(|v| !v.is_finite()) || poly.is_empty() {
            return;
        }
        let s = self.cell_size_m;
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        for p in poly {
            lo = [lo[0].min(p[0]), lo[1].min(p[1])];
            hi = [hi[0].max(p[0]), hi[1].max(p[1])];
        }
        let range = |a: f64, b: f64, o: f64, n: usize| {
            let i0 = ((a - CLEARANCE_CAP_M - o) / s - 0.5).ceil().max(0.0);
            let i1 = ((b + CLEARANCE_CAP_M - o) / s - 0.5)
                .floor()
                .min(n as f64 - 1.0);
            (i0 as usize, i1)
        };
        let (x0, x1) = range(lo[0], hi[0], self.origin_m[0], self.width);
        let (y0, y1) = range(lo[1], hi[1], self.origin_m[1], self.height);
        if x1 < x0 as f64 || y1 < y0 as f64 {
            return;
        }
        for iy in y0..=y1 as usize {
            let y = self.origin_m[1] + (iy as f64 + 0.5) * s;
            let row = iy * self.width;
            let dy = (lo[1] - y).max(y - hi[1]).max(0.0);
            for ix in x0..=x1 as usize {
                let x = self.origin_m[0] + (ix as f64 + 0.5) * s;
                let c = &mut self.clearance_m[row + ix];
                // The polygon is no nearer than its bounding box: a cell already nearer to
                // something else than to the box keeps its clearance, and most cells are (the
                // exact distance is the run's costliest arithmetic). The margin keeps the skip
                // safe from rounding, so the clearances are those of the full computation.
                let dx = (lo[0] - x).max(x - hi[0]).max(0.0);
                let reach = f64::from(*c) + 1e-6;
                if dx * dx + dy * dy > reach * reach {
                    continue;
                }
                let d = convex_distance([x, y], poly) as f32;
                if d < *c {
                    *c = d;
                }
            }
        }
    }

    /// The cells whose centres lie inside any of the polygons (even-odd rule per polygon).
    fn fill_polygons(&self, polygons: &[Vec<[f64; 2]>]) -> Vec<bool> {
        let mut inside = vec![false; self.width * self.height];
        let s = self.cell_size_m;
        let mut xs = Vec::new();
        for poly in polygons.iter().filter(|p| p.len() >= 3) {
            for r in 0..self.height {
                let y = self.origin_m[1] + (r as f64 + 0.5) * s;
                xs.clear();
                for i in 0..poly.len() {
                    let a = poly[i];
                    let b = poly[(i + 1) % poly.len()];
                    if (a[1] > y) != (b[1] > y) {
                        xs.push(a[0] + (y - a[1]) * (b[0] - a[0]) / (b[1] - a[1]));
                    }
                }
                xs.sort_by(f64::total_cmp);
                for pair in xs.chunks_exact(2) {
                    // Cell centres x = origin + (c + 0.5) s inside [pair[0], pair[1]).
                    let c0 = ((pair[0] - self.origin_m[0]) / s - 0.5).ceil().max(0.0);
                    let c1 = ((pair[1] - self.origin_m[0]) / s - 0.5)
                        .ceil()
                        .min(self.width as f64);
                    if c0 < c1 {
                        let row = r * self.width;
                        for c in c0 as usize..c1 as usize {
                            inside[row + c] = true;
                        }
                    }
                }
            }
        }
        inside
    }

    /// The number of cells along x.
    pub fn width(&self) -> usize {
        self.width
    }

    /// The number of cells along y.
    pub fn height(&self) -> usize {
        self.height
    }

    /// The side of a cell, metres.
    pub fn cell_size_m(&self) -> f64 {
        self.cell_size_m
    }

    /// The low corner (x, y) of cell (0, 0), metres.
    pub fn origin_m(&self) -> [f64; 2] {
        self.origin_m
    }

    /// The inflation radius the grid was built with, metres.
    pub fn inflation_radius_m(&self) -> f64 {
        self.inflation_radius_m
    }

    fn index(&self, ix: usize, iy: usize) -> Option<usize> {
        (ix < self.width && iy < self.height).then_some(iy * self.width + ix)
    }

    /// Whether the chair's reference point may stand on the cell: not an obstacle and its
    /// clearance at least the inflation radius. Cells outside the grid are not free.
    #[inline]
    pub fn is_free(&self, ix: usize, iy: usize) -> bool {
        self.index(ix, iy).is_some_and(|k| self.free[k])
    }

    /// Every cell's [`OccupancyGrid::is_free`], row by row (`iy * width + ix`).
    pub fn free_cells(&self) -> &[bool] {
        &self.free
    }

    /// Whether the cell itself holds an obstacle (before inflation). Cells outside the grid are
    /// obstacles.
    pub fn is_obstacle(&self, ix: usize, iy: usize) -> bool {
        self.index(ix, iy).is_none_or(|k| self.obstacle[k])
    }

    /// The distance from the cell's centre to the nearest obstacle (the geometry itself) or to
    /// the edge of the walkable area, capped at [`CLEARANCE_CAP_M`], metres; `None` outside the
    /// grid.
    pub fn clearance_m(&self, ix: usize, iy: usize) -> Option<f64> {
        self.index(ix, iy).map(|k| f64::from(self.clearance_m[k]))
    }

    /// Every cell's [`OccupancyGrid::clearance_m`], row by row (`iy * width + ix`).
    pub fn clearances_m(&self) -> &[f32] {
        &self.clearance_m
    }

    /// The cell holding a floor point, or `None` outside the grid.
    pub fn world_to_cell(&self, x_m: f64, y_m: f64) -> Option<(usize, usize)> {
        let cx = ((x_m - self.origin_m[0]) / self.cell_size_m).floor();
        let cy = ((y_m - self.origin_m[1]) / self.cell_size_m).floor();
        (cx >= 0.0 && cy >= 0.0 && cx < self.width as f64 && cy < self.height as f64)
            .then_some((cx as usize, cy as usize))
    }

    /// The centre (x, y) of a cell, metres.
    pub fn cell_to_world(&self, ix: usize, iy: usize) -> [f64; 2] {
        [
            self.origin_m[0] + (ix as f64 + 0.5) * self.cell_size_m,
            self.origin_m[1] + (iy as f64 + 0.5) * self.cell_size_m,
        ]
    }

    /// How many cells are free.
    pub fn free_count(&self) -> usize {
        (0..self.height)
            .flat_map(|y| (0..self.width).map(move |x| (x, y)))
            .filter(|&(x, y)| self.is_free(x, y))
            .count()
    }

    /// The grid as an image, north up: obstacles black, inflated cells grey, free cells white.
    pub fn to_image(&self) -> RgbImage {
        let mut img = RgbImage::filled(self.width as u32, self.height as u32, [255; 3]);
        for iy in 0..self.height {
            for ix in 0..self.width {
                let color = if self.is_obstacle(ix, iy) {
                    [0, 0, 0]
                } else if self.is_free(ix, iy) {
                    [255, 255, 255]
                } else {
                    [170, 170, 170]
                };
                let row = self.height - 1 - iy;
                let k = 3 * (row * self.width + ix);
                img.pixels[k..k + 3].copy_from_slice(&color);
            }
        }
        img
    }
}

/// A box seen from above: the convex hull of its corners' projections.
fn box_outline(b: &crate::geometry::ObstacleBox) -> Vec<[f64; 2]> {
    let mut pts: Vec<[f64; 2]> = b.corners().iter().map(|c| [c[0], c[1]]).collect();
    pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut hull: Vec<[f64; 2]> = Vec::with_capacity(9);
    for pass in 0..2 {
        let start = hull.len();
        for i in 0..pts.len() {
            let p = if pass == 0 {
                pts[i]
            } else {
                pts[pts.len() - 1 - i]
            };
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0
            {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    hull
}

/// The distance from a point to a convex polygon given by its corners in either order around
/// it (0 inside; a degenerate polygon is its segments), metres.
fn convex_distance(p: [f64; 2], poly: &[[f64; 2]]) -> f64 {
    let n = poly.len();
    if n == 1 {
        return (p[0] - poly[0][0]).hypot(p[1] - poly[0][1]);
    }
    let mut best = f64::INFINITY;
    let (mut pos, mut neg) = (false, false);
    for i in 0..n {
        let a = poly[i];
        let b = poly[(i + 1) % n];
        let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
        let (px, py) = (p[0] - a[0], p[1] - a[1]);
        let cross = ex * py - ey * px;
        if cross > 0.0 {
            pos = true;
        } else if cross < 0.0 {
            neg = true;
        }
        let len2 = ex * ex + ey * ey;
        let t = if len2 > 0.0 {
            ((px * ex + py * ey) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let d = (px - t * ex).hypot(py - t * ey);
        best = best.min(d);
    }
    // Inside a proper polygon the point is on one side of every edge.
    if n >= 3 && !(pos && neg) && (pos || neg) {
        return 0.0;
    }
    best
}

/// The x range of a triangle's part inside the strip `y_lo <= y <= y_hi`.
fn x_extent_in_strip(t: &[[f64; 2]; 3], y_lo: f64, y_hi: f64) -> Option<(f64, f64)> {
    let mut xmin = f64::INFINITY;
    let mut xmax = f64::NEG_INFINITY;
    let mut take = |x: f64| {
        xmin = xmin.min(x);
        xmax = xmax.max(x);
    };
    // Vertices inside the strip, and the crossings of each edge with the strip's two lines.
    for i in 0..3 {
        let a = t[i];
        let b = t[(i + 1) % 3];
        if a[1] >= y_lo && a[1] <= y_hi {
            take(a[0]);
        }
        for y in [y_lo, y_hi] {
            if (a[1] - y) * (b[1] - y) < 0.0 {
                take(a[0] + (y - a[1]) * (b[0] - a[0]) / (b[1] - a[1]));
            }
        }
    }
    (xmin <= xmax).then_some((xmin, xmax))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strip_extent_of_a_segment() {
        // A vertical wall seen from above is a segment.
        let t = [[1.0, 0.0], [1.0, 2.0], [1.0, 2.0]];
        assert_eq!(x_extent_in_strip(&t, 0.5, 0.6), Some((1.0, 1.0)));
        assert_eq!(x_extent_in_strip(&t, 2.5, 2.6), None);
        let diag = [[0.0, 0.0], [2.0, 2.0], [2.0, 2.0]];
        let (a, b) = x_extent_in_strip(&diag, 1.0, 1.5).unwrap();
        assert!((a - 1.0).abs() < 1e-12 && (b - 1.5).abs() < 1e-12);
    }
}
