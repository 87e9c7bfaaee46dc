//! Line of sight over free cells and the smoothing of a grid path into a short polyline.
//!
//! Line of sight walks every cell a segment passes through (a supercover traversal in the
//! manner of Amanatides and Woo): where the segment passes exactly through a cell corner, both
//! cells beside the corner must be free, the same rule by which the A* search refuses to cut
//! corners. So every single step of an A* path has line of sight, and smoothing a valid path
//! always succeeds.
//!
//! With a clearance map, a shortcut is also refused when it passes closer to the walls than the
//! stretch of path it replaces (up to a cap, beyond which all clearance counts the same): the
//! smoothed path keeps the centring in doorways that the clearance penalty gave the A* path.

use sim::Pose2;

use super::clearance::ClearanceMap;
use super::footprint::FootprintCheck;
use super::grid::GridMap;

/// Two parameters closer than this along the segment are one crossing (a corner).
const CORNER_EPS: f64 = 1e-9;

fn free_i<G: GridMap + ?Sized>(grid: &G, ix: i64, iy: i64) -> bool {
    ix >= 0 && iy >= 0 && grid.is_free(ix as usize, iy as usize)
}

/// Whether the straight segment between two world points (metres) crosses only free cells.
pub fn line_of_sight<G: GridMap + ?Sized>(grid: &G, a_m: [f64; 2], b_m: [f64; 2]) -> bool {
    traverse(grid, a_m, b_m, |ix, iy| free_i(grid, ix, iy))
}

/// The smallest clearance, capped at `cap_m`, of the cells the segment crosses, or `None` when
/// it crosses a cell that is not free.
pub fn segment_clearance_m<G: GridMap + ?Sized>(
    grid: &G,
    clearance: &ClearanceMap,
    cap_m: f64,
    a_m: [f64; 2],
    b_m: [f64; 2],
) -> Option<f64> {
    let mut least = cap_m;
    let clear = traverse(grid, a_m, b_m, |ix, iy| {
        if !free_i(grid, ix, iy) {
            return false;
        }
        least = least.min(clearance.at(ix as usize, iy as usize));
        true
    });
    clear.then_some(least)
}

/// Walks the cells a segment passes through, start cell first, calling `visit` on each (and on
/// both cells beside a corner the segment passes exactly through); stops with `false` at the
/// first cell `visit` refuses.
fn traverse<G: GridMap + ?Sized>(
    grid: &G,
    a_m: [f64; 2],
    b_m: [f64; 2],
    mut visit: impl FnMut(i64, i64) -> bool,
) -> bool {
    let a = grid.world_to_grid_f(a_m[0], a_m[1]);
    let b = grid.world_to_grid_f(b_m[0], b_m[1]);
    if !(a.iter().chain(b.iter()).all(|v| v.is_finite())) {
        return false;
    }
    let (mut ix, mut iy) = (a[0].floor() as i64, a[1].floor() as i64);
    let (ex, ey) = (b[0].floor() as i64, b[1].floor() as i64);
    if !visit(ix, iy) {
        return false;
    }
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let sx: i64 = if dx > 0.0 { 1 } else { -1 };
    let sy: i64 = if dy > 0.0 { 1 } else { -1 };
    let t_delta_x = if dx != 0.0 {
        1.0 / dx.abs()
    } else {
        f64::INFINITY
    };
    let t_delta_y = if dy != 0.0 {
        1.0 / dy.abs()
    } else {
        f64::INFINITY
    };
    let mut t_max_x = if dx > 0.0 {
        (ix as f64 + 1.0 - a[0]) / dx
    } else if dx < 0.0 {
        (a[0] - ix as f64) / -dx
    } else {
        f64::INFINITY
    };
    let mut t_max_y = if dy > 0.0 {
        (iy as f64 + 1.0 - a[1]) / dy
    } else if dy < 0.0 {
        (a[1] - iy as f64) / -dy
    } else {
        f64::INFINITY
    };
    // Each iteration moves one cell closer to the end cell in x or y (or both), so the walk is
    // bounded by the Manhattan distance between the end cells.
    let max_steps = (ex - ix).unsigned_abs() + (ey - iy).unsigned_abs() + 2;
    for _ in 0..max_steps {
        if ix == ex && iy == ey {
            return true;
        }
        if (t_max_x - t_max_y).abs() <= CORNER_EPS {
            if !(visit(ix + sx, iy) && visit(ix, iy + sy)) {
                return false;
            }
            ix += sx;
            iy += sy;
            t_max_x += t_delta_x;
            t_max_y += t_delta_y;
        } else if t_max_x < t_max_y {
            ix += sx;
            t_max_x += t_delta_x;
        } else {
            iy += sy;
            t_max_y += t_delta_y;
        }
        if !visit(ix, iy) {
            return false;
        }
    }
    ix == ex && iy == ey
}

/// The length of a polyline, metres.
pub fn polyline_length_m(points: &[[f64; 2]]) -> f64 {
    points
        .windows(2)
        .map(|w| ((w[1][0] - w[0][0]).powi(2) + (w[1][1] - w[0][1]).powi(2)).sqrt())
        .sum()
}

/// Shortens a path by line of sight: from each kept vertex, the next kept vertex is the last one
/// of the run of vertices visible from it. The first and last points are kept. A vertex with no
/// line of sight to its successor (only possible for a start off the free cells) is kept as is,
/// so the result always visits the same end points in the same order.
pub fn smooth_path<G: GridMap + ?Sized>(grid: &G, points: &[[f64; 2]]) -> Vec<[f64; 2]> {
    smooth_by(points, |a, b, _| line_of_sight(grid, points[a], points[b]))
}

/// Like [`smooth_path`], but a shortcut must also keep at least the clearance (capped at
/// `cap_m`, less one cell for the grid's resolution) of the path points it replaces.
pub fn smooth_path_with_clearance<G: GridMap + ?Sized>(
    grid: &G,
    clearance: &ClearanceMap,
    cap_m: f64,
    points: &[[f64; 2]],
) -> Vec<[f64; 2]> {
    smooth_path_with_clearance_and(grid, clearance, cap_m, points, |_, _| true)
}

/// Like [`smooth_path_with_clearance`], but a shortcut between two points (metres) must also
/// pass `also` (the planner's footprint check, [`footprint_segment_clear`]).
pub fn smooth_path_with_clearance_and<G: GridMap + ?Sized>(
    grid: &G,
    clearance: &ClearanceMap,
    cap_m: f64,
    points: &[[f64; 2]],
    mut also: impl FnMut([f64; 2], [f64; 2]) -> bool,
) -> Vec<[f64; 2]> {
    let tolerance_m = grid.cell_size_m();
    let point_clearance = |p: [f64; 2]| {
        grid.world_to_cell(p[0], p[1])
            .map_or(0.0, |(ix, iy)| clearance.at(ix, iy).min(cap_m))
    };
    let per_point: Vec<f64> = points.iter().map(|&p| point_clearance(p)).collect();
    smooth_by(points, |a, b, required_from| {
        let required = per_point[required_from..=b]
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min)
            .min(per_point[a]);
        segment_clearance_m(grid, clearance, cap_m, points[a], points[b])
            .is_some_and(|c| c >= required - tolerance_m)
            && also(points[a], points[b])
    })
}

/// The step between the footprint poses checked along a segment, metres: as fine as the
/// footprint check's boundary sampling.
const FOOTPRINT_STEP_M: f64 = 0.04;

/// Whether the chair's footprint, oriented along the segment from `a_m` to `b_m` (metres) and
/// slid along it, keeps at least `margin_m` from every obstacle (poses at most
/// [`FOOTPRINT_STEP_M`] apart, both ends included).
pub fn footprint_segment_clear(
    check: &FootprintCheck<'_>,
    a_m: [f64; 2],
    b_m: [f64; 2],
    margin_m: f64,
) -> bool {
    let (dx, dy) = (b_m[0] - a_m[0], b_m[1] - a_m[1]);
    let len = dx.hypot(dy);
    if !len.is_finite() {
        return false;
    }
    if len < 1e-9 {
        return true;
    }
    let yaw = dy.atan2(dx);
    let n = (len / FOOTPRINT_STEP_M).ceil().max(1.0) as usize;
    (0..=n).all(|k| {
        let t = k as f64 / n as f64;
        check.clear(Pose2::new(a_m[0] + t * dx, a_m[1] + t * dy, yaw), margin_m)
    })
}

/// The greedy shortcut walk shared by both smoothers: `ok(anchor, j, from)` says whether the
/// segment from vertex `anchor` to vertex `j` may replace the path between them (`from` is the
/// first replaced vertex, `anchor + 1`).
pub(crate) fn smooth_by(
    points: &[[f64; 2]],
    mut ok: impl FnMut(usize, usize, usize) -> bool,
) -> Vec<[f64; 2]> {
    let n = points.len();
    if n <= 2 {
        return points.to_vec();
    }
    let mut out = vec![points[0]];
    let mut anchor = 0;
    while anchor < n - 1 {
        let mut j = anchor + 1;
        if ok(anchor, j, anchor + 1) {
            while j + 1 < n && ok(anchor, j + 1, anchor + 1) {
                j += 1;
            }
        }
        out.push(points[j]);
        anchor = j;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nav::grid::OccupancyMap;

    #[test]
    fn sight_is_blocked_by_a_wall_and_by_a_corner() {
        let m = OccupancyMap::from_ascii(&["....", ".#..", "....", "...."], 1.0, [0.0; 2]).unwrap();
        // Across the occupied cell (1, 2).
        assert!(!line_of_sight(&m, [0.5, 2.5], [3.5, 2.5]));
        // Row 0 is clear.
        assert!(line_of_sight(&m, [0.5, 0.5], [3.5, 0.5]));
        // The diagonal from (0, 2) to (1, 3) passes through the corner of the occupied cell.
        assert!(!line_of_sight(&m, [0.5, 2.5], [1.5, 3.5]));
        // Another diagonal clear of it.
        assert!(line_of_sight(&m, [1.5, 0.5], [3.5, 2.5]));
        // Outside the grid is not free.
        assert!(!line_of_sight(&m, [0.5, 0.5], [-0.5, 0.5]));
    }

    #[test]
    fn a_staircase_smooths_to_its_ends() {
        let m = OccupancyMap::new(10, 10, 0.5, [0.0; 2]).unwrap();
        // Nine steps keep every point inside the 5 m grid.
        let pts: Vec<[f64; 2]> = (0..9)
            .flat_map(|k| {
                let k = k as f64;
                [
                    [0.25 + 0.5 * k, 0.25 + 0.5 * k],
                    [0.75 + 0.5 * k, 0.25 + 0.5 * k],
                ]
            })
            .collect();
        let s = smooth_path(&m, &pts);
        assert_eq!(s.len(), 2);
        assert!(polyline_length_m(&s) < polyline_length_m(&pts));
    }
}
