//! The occupancy-grid seam of the planner: the [`GridMap`] trait, implemented for the
//! simulation's [`sim::OccupancyGrid`] and for [`OccupancyMap`], a plain grid for places where no
//! simulated floor exists (benches, tests, grids read from elsewhere).

use super::NavError;

/// A 2D occupancy grid on the floor plane (x, y in metres, z up), already inflated by the
/// chair's footprint so that the chair's reference point may stand on any free cell.
///
/// Cells are axis-aligned squares of side [`GridMap::cell_size_m`]; cell `(ix, iy)` covers
/// `ix * s <= x - x0 < (ix + 1) * s` (and the same for y), where `(x0, y0)` is the low corner of
/// cell `(0, 0)`.
pub trait GridMap {
    /// The number of cells along x.
    fn width(&self) -> usize;
    /// The number of cells along y.
    fn height(&self) -> usize;
    /// The side of a cell, metres.
    fn cell_size_m(&self) -> f64;
    /// Whether the chair may stand on the cell; cells outside the grid are not free.
    fn is_free(&self, ix: usize, iy: usize) -> bool;
    /// Every cell's [`GridMap::is_free`], row by row (`iy * width + ix`), when the grid keeps
    /// them as one slice: the planner then reads it directly. `None` (the default) makes it ask
    /// `is_free` cell by cell.
    fn free_mask(&self) -> Option<&[bool]> {
        None
    }
    /// Every cell's clearance, row by row: the distance from its centre to the nearest obstacle
    /// (not inflated), metres, when the grid knows its obstacles; the chair's footprint is
    /// checked against it ([`super::footprint::FootprintCheck`]). `None` (the default): the
    /// grid knows only where the reference point may stand, and the footprint goes unchecked.
    fn clearances_m(&self) -> Option<&[f32]> {
        None
    }
    /// The world coordinates (x, y) of the cell's centre, metres.
    fn cell_to_world(&self, ix: usize, iy: usize) -> [f64; 2];
    /// The cell holding a world point, or `None` when the point lies outside the grid.
    fn world_to_cell(&self, x_m: f64, y_m: f64) -> Option<(usize, usize)>;

    /// A world point in continuous cell units: cell `(ix, iy)` spans `[ix, ix + 1) x [iy, iy + 1)`.
    fn world_to_grid_f(&self, x_m: f64, y_m: f64) -> [f64; 2] {
        let c0 = self.cell_to_world(0, 0);
        let s = self.cell_size_m();
        [(x_m - c0[0]) / s + 0.5, (y_m - c0[1]) / s + 0.5]
    }
}

/// A plain occupancy grid: a row-major array of free flags (row `iy`, column `ix`).
#[derive(Debug, Clone, PartialEq)]
pub struct OccupancyMap {
    width: usize,
    height: usize,
    cell_size_m: f64,
    origin_m: [f64; 2],
    free: Vec<bool>,
    /// Each cell's distance to the nearest obstacle, metres, when known.
    clearance_m: Option<Vec<f32>>,
}

impl OccupancyMap {
    /// A grid of `width x height` cells of side `cell_size_m`, whose cell `(0, 0)` has its low
    /// corner at `origin_m`; every cell starts free.
    pub fn new(
        width: usize,
        height: usize,
        cell_size_m: f64,
        origin_m: [f64; 2],
    ) -> Result<Self, NavError> {
        if width == 0 || height == 0 || width.saturating_mul(height) > u32::MAX as usize / 2 {
            return Err(NavError::BadGrid {
                reason: format!("{width} x {height} cells (each side must be at least 1)"),
            });
        }
        if !(cell_size_m.is_finite() && cell_size_m > 0.0) {
            return Err(NavError::BadGrid {
                reason: format!("cell size {cell_size_m} m (expected a positive number)"),
            });
        }
        if !(origin_m[0].is_finite() && origin_m[1].is_finite()) {
            return Err(NavError::BadGrid {
                reason: format!("origin {origin_m:?} (expected finite coordinates)"),
            });
        }
        Ok(Self {
            width,
            height,
            cell_size_m,
            origin_m,
            free: vec![true; width * height],
            clearance_m: None,
        })
    }

    /// The grid with each cell's distance to the nearest obstacle ([`GridMap::clearances_m`]),
    /// row by row, metres. Errors: not one finite, non-negative value per cell.
    pub fn with_clearances(mut self, clearance_m: Vec<f32>) -> Result<Self, NavError> {
        if clearance_m.len() != self.width * self.height {
            return Err(NavError::BadGrid {
                reason: format!(
                    "{} clearances for {} x {} cells",
                    clearance_m.len(),
                    self.width,
                    self.height
                ),
            });
        }
        if let Some(i) = clearance_m
            .iter()
            .position(|d| !(d.is_finite() && *d >= 0.0))
        {
            return Err(NavError::BadGrid {
                reason: format!(
                    "clearance {} at cell {i} (expected a finite distance >= 0)",
                    clearance_m[i]
                ),
            });
        }
        self.clearance_m = Some(clearance_m);
        Ok(self)
    }

    /// A grid drawn as text, top row first (the highest y): `#` is occupied, anything else free.
    /// Rows must have equal length.
    pub fn from_ascii(
        rows: &[&str],
        cell_size_m: f64,
        origin_m: [f64; 2],
    ) -> Result<Self, NavError> {
        let height = rows.len();
        let width = rows.first().map_or(0, |r| r.chars().count());
        let mut map = Self::new(width, height, cell_size_m, origin_m)?;
        for (row_index, row) in rows.iter().enumerate() {
            let n = row.chars().count();
            if n != width {
                return Err(NavError::BadGrid {
                    reason: format!(
                        "row {row_index} has {n} cells, expected {width} like the first row"
                    ),
                });
            }
            let iy = height - 1 - row_index;
            for (ix, ch) in row.chars().enumerate() {
                map.set_free(ix, iy, ch != '#');
            }
        }
        Ok(map)
    }

    /// The world coordinates of the low corner of cell `(0, 0)`, metres.
    pub fn origin_m(&self) -> [f64; 2] {
        self.origin_m
    }

    /// Marks one cell free or occupied; cells outside the grid are ignored.
    pub fn set_free(&mut self, ix: usize, iy: usize, free: bool) {
        if ix < self.width && iy < self.height {
            self.free[iy * self.width + ix] = free;
        }
    }

    /// Marks every cell whose centre lies in the world rectangle `[x0, x1] x [y0, y1]` (metres).
    pub fn fill_rect_m(&mut self, lo_m: [f64; 2], hi_m: [f64; 2], free: bool) {
        for iy in 0..self.height {
            for ix in 0..self.width {
                let c = self.cell_to_world(ix, iy);
                if c[0] >= lo_m[0] && c[0] <= hi_m[0] && c[1] >= lo_m[1] && c[1] <= hi_m[1] {
                    self.set_free(ix, iy, free);
                }
            }
        }
    }

    /// The number of free cells.
    pub fn free_count(&self) -> usize {
        self.free.iter().filter(|f| **f).count()
    }
}

impl GridMap for OccupancyMap {
    fn width(&self) -> usize {
        self.width
    }

    fn height(&self) -> usize {
        self.height
    }

    fn cell_size_m(&self) -> f64 {
        self.cell_size_m
    }

    fn is_free(&self, ix: usize, iy: usize) -> bool {
        ix < self.width && iy < self.height && self.free[iy * self.width + ix]
    }

    fn free_mask(&self) -> Option<&[bool]> {
        Some(&self.free)
    }

    fn clearances_m(&self) -> Option<&[f32]> {
        self.clearance_m.as_deref()
    }

    fn cell_to_world(&self, ix: usize, iy: usize) -> [f64; 2] {
        [
            self.origin_m[0] + (ix as f64 + 0.5) * self.cell_size_m,
            self.origin_m[1] + (iy as f64 + 0.5) * self.cell_size_m,
        ]
    }

    fn world_to_cell(&self, x_m: f64, y_m: f64) -> Option<(usize, usize)> {
        let fx = ((x_m - self.origin_m[0]) / self.cell_size_m).floor();
        let fy = ((y_m - self.origin_m[1]) / self.cell_size_m).floor();
        if !(fx.is_finite() && fy.is_finite()) || fx < 0.0 || fy < 0.0 {
            return None;
        }
        let (ix, iy) = (fx as usize, fy as usize);
        (ix < self.width && iy < self.height).then_some((ix, iy))
    }
}

/// The simulation's occupancy grid: obstacles in the chair's height band and outside the
/// walkable footprints, inflated by the chair's radius.
impl GridMap for sim::OccupancyGrid {
    fn width(&self) -> usize {
        sim::OccupancyGrid::width(self)
    }

    fn height(&self) -> usize {
        sim::OccupancyGrid::height(self)
    }

    fn cell_size_m(&self) -> f64 {
        sim::OccupancyGrid::cell_size_m(self)
    }

    fn is_free(&self, ix: usize, iy: usize) -> bool {
        sim::OccupancyGrid::is_free(self, ix, iy)
    }

    fn free_mask(&self) -> Option<&[bool]> {
        Some(sim::OccupancyGrid::free_cells(self))
    }

    fn clearances_m(&self) -> Option<&[f32]> {
        Some(sim::OccupancyGrid::clearances_m(self))
    }

    fn cell_to_world(&self, ix: usize, iy: usize) -> [f64; 2] {
        sim::OccupancyGrid::cell_to_world(self, ix, iy)
    }

    fn world_to_cell(&self, x_m: f64, y_m: f64) -> Option<(usize, usize)> {
        sim::OccupancyGrid::world_to_cell(self, x_m, y_m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ascii_rows_map_top_row_to_highest_y() {
        let m = OccupancyMap::from_ascii(&["#..", "..."], 0.5, [1.0, 2.0]).unwrap();
        assert!(!m.is_free(0, 1));
        assert!(m.is_free(0, 0));
        assert_eq!(m.cell_to_world(0, 1), [1.25, 2.75]);
        assert_eq!(m.world_to_cell(1.26, 2.76), Some((0, 1)));
        assert_eq!(m.world_to_cell(0.99, 2.5), None);
        assert_eq!(m.world_to_cell(2.5, 2.5), None);
        assert_eq!(m.world_to_grid_f(1.25, 2.75), [0.5, 1.5]);
    }

    #[test]
    fn bad_grids_are_errors() {
        assert!(OccupancyMap::new(0, 3, 0.05, [0.0; 2]).is_err());
        assert!(OccupancyMap::new(3, 3, -1.0, [0.0; 2]).is_err());
        assert!(OccupancyMap::from_ascii(&["..", "."], 0.05, [0.0; 2]).is_err());
    }
}
