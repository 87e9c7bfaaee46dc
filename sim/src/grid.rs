//! The occupancy grid of a floor at the chair's height band: the same obstacles the physics
//! world collides with (band triangles and furniture boxes), plus everything outside the
//! regions' footprints and door openings, inflated by the chair's footprint radius.
//!
//! Inflation: a cell is free when it is not an obstacle and the distance from its centre to the
//! nearest obstacle cell's centre is at least `inflation_radius_m`. The default radius, 0.35 m,
//! is half the chair's 0.64 m width plus 3 cm: the planner places the chair's reference point on
//! free cells with the chair aligned to its path, as it is in a doorway. A 0.9 m door then keeps
//! a free gap of at least 0.9 - 2 x 0.35 - 2 x (half a cell, the rasterisation's overreach) =
//! 0.15 m, three cells at the default 5 cm. Turning in place needs more room (the chair's
//! corners sweep a 0.6 m radius); that is the planner's concern.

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
            clearance_m: Vec::new(),
            free: Vec::new(),
        };
        for t in geometry.all_triangles() {
            grid.mark_triangle(&[[t[0][0], t[0][1]], [t[1][0], t[1][1]], [t[2][0], t[2][1]]]);
        }
        if !geometry.walkable.is_empty() {
            let allowed = grid.fill_polygons(&geometry.walkable);
            for (o, a) in grid.obstacle.iter_mut().zip(allowed) {
                *o |= !a;
            }
        }
        grid.clearance_m = scenes::squared_distance_transform(&grid.obstacle, width, height)
            .into_iter()
            .map(|d2| (d2.sqrt() * s) as f32)
            .collect();
        let r = grid.inflation_radius_m - 1e-9;
        grid.free = grid
            .obstacle
            .iter()
            .zip(&grid.clearance_m)
            .map(|(&o, &c)| !o && f64::from(c) >= r)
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

    /// Whether the chair's reference point may stand on the cell: not an obstacle and at least
    /// the inflation radius from every obstacle. Cells outside the grid are not free.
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

    /// The distance from the cell's centre to the nearest obstacle cell's centre, metres
    /// (infinite on a grid without obstacles), or `None` outside the grid.
    pub fn clearance_m(&self, ix: usize, iy: usize) -> Option<f64> {
        self.index(ix, iy).map(|k| f64::from(self.clearance_m[k]))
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
