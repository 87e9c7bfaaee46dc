//! Clearance: each free cell's distance to the nearest occupied cell, and the step-cost
//! penalty that keeps planned paths away from walls where there is room to.
//!
//! The occupancy grid is already inflated by the chair's footprint, so a path on free cells is
//! collision-free only for a chair that follows it exactly. Paying extra to pass near the
//! inflated boundary centres the path in doorways and corridors, which leaves the path follower
//! the slack it needs when it cuts a corner or turns.

use super::grid::GridMap;

/// Each cell's distance to the nearest occupied cell (centre to centre) or to the grid's edge,
/// metres: the exact Euclidean distance ([`scenes::planar::squared_distance_transform`]).
#[derive(Debug, Clone, PartialEq)]
pub struct ClearanceMap {
    width: usize,
    height: usize,
    dist_m: Vec<f32>,
}

impl ClearanceMap {
    /// The clearance of every cell of a grid; occupied cells have clearance 0.
    pub fn new<G: GridMap + ?Sized>(grid: &G) -> Self {
        let (w, h) = (grid.width(), grid.height());
        let s = grid.cell_size_m();
        // Beyond the edge nothing is free: the grid is framed by a ring of occupied cells, so
        // an edge cell is one cell from an obstacle.
        let (pw, ph) = (w + 2, h + 2);
        let mut occupied = vec![true; pw * ph];
        for iy in 0..h {
            for ix in 0..w {
                occupied[(iy + 1) * pw + ix + 1] = !grid.is_free(ix, iy);
            }
        }
        let squared = scenes::planar::squared_distance_transform(&occupied, pw, ph);
        let mut dist = Vec::with_capacity(w * h);
        for iy in 0..h {
            for ix in 0..w {
                dist.push((squared[(iy + 1) * pw + ix + 1].sqrt() * s) as f32);
            }
        }
        Self {
            width: w,
            height: h,
            dist_m: dist,
        }
    }

    /// The grid size (width, height).
    pub fn size(&self) -> (usize, usize) {
        (self.width, self.height)
    }

    /// A cell's clearance, metres; 0 outside the grid.
    pub fn at(&self, ix: usize, iy: usize) -> f64 {
        if ix < self.width && iy < self.height {
            f64::from(self.dist_m[iy * self.width + ix])
        } else {
            0.0
        }
    }

    /// The per-cell step-cost penalties for a preferred clearance: a step onto a cell of
    /// clearance `d` costs `1 + weight * max(0, 1 - d / preferred_m)` times its length, held as
    /// thousandths of the length. Cells at or beyond the preferred clearance cost nothing extra.
    pub fn penalties(&self, preferred_m: f64, weight: f64) -> CellPenalties {
        let ok = preferred_m.is_finite() && preferred_m > 0.0 && weight.is_finite() && weight > 0.0;
        let extra_milli = self
            .dist_m
            .iter()
            .map(|&d| {
                if !ok {
                    return 0;
                }
                let shortfall = (1.0 - f64::from(d) / preferred_m).max(0.0);
                // Bounded by 1000 * weight; saturate absurd weights instead of wrapping.
                (1000.0 * weight * shortfall)
                    .round()
                    .min(f64::from(u16::MAX)) as u16
            })
            .collect();
        CellPenalties {
            width: self.width,
            height: self.height,
            extra_milli,
        }
    }
}

/// Extra step costs per cell, in thousandths of the step's length (see
/// [`ClearanceMap::penalties`]).
#[derive(Debug, Clone, PartialEq)]
pub struct CellPenalties {
    width: usize,
    height: usize,
    extra_milli: Vec<u16>,
}

impl CellPenalties {
    /// The grid size (width, height).
    pub fn size(&self) -> (usize, usize) {
        (self.width, self.height)
    }

    /// The extra cost of stepping onto cell index `iy * width + ix`, thousandths.
    pub(crate) fn extra_milli(&self, index: usize) -> u32 {
        u32::from(self.extra_milli[index])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nav::grid::OccupancyMap;

    #[test]
    fn clearance_grows_away_from_walls() {
        let m =
            OccupancyMap::from_ascii(&["#......", "#......", "#......"], 0.1, [0.0; 2]).unwrap();
        let c = ClearanceMap::new(&m);
        assert_eq!(c.at(0, 1), 0.0);
        assert!((c.at(1, 1) - 0.1).abs() < 1e-6);
        assert!((c.at(3, 1) - 0.2).abs() < 1e-6, "{}", c.at(3, 1));
        let p = c.penalties(0.2, 2.0);
        assert_eq!(p.extra_milli(7 + 1), 1000);
        assert_eq!(p.extra_milli(7 + 3), 0);
    }

    #[test]
    fn clearance_is_the_euclidean_distance() {
        // One obstacle in a large open grid: a cell 3 across and 4 up is 5 cells away (a
        // chamfer transform would say 3 sqrt 2 + 1 = 5.24).
        let mut rows = vec![".".repeat(21); 21];
        rows[10].replace_range(10..11, "#");
        let refs: Vec<&str> = rows.iter().map(String::as_str).collect();
        let m = OccupancyMap::from_ascii(&refs, 0.1, [0.0; 2]).unwrap();
        let c = ClearanceMap::new(&m);
        assert!((c.at(13, 14) - 0.5).abs() < 1e-6, "{}", c.at(13, 14));
        assert!((c.at(11, 11) - 0.1 * 2f64.sqrt()).abs() < 1e-6);
    }
}
