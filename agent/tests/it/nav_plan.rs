//! The planner on hand-made grids: known shortest paths, walled-off rooms, occupied starts,
//! centring in doorways, determinism, and (property tests) that A* is optimal and that smoothed
//! paths never cross an occupied cell.

#![allow(clippy::unwrap_used)]

use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::f64::consts::SQRT_2;

use agent::nav::astar::{DIAGONAL_COST, STRAIGHT_COST};
use agent::nav::{
    AStar, Footprint, GoalKind, GoalSet, GridMap, NavError, OccupancyMap, Planner, PlannerConfig,
    RoomGoal, shortest_path_m, smooth_path,
};
use proptest::prelude::*;

const CELL: f64 = 0.05;

fn square(x0: f64, y0: f64, x1: f64, y1: f64) -> Footprint {
    Footprint::new(&[[x0, y0], [x1, y0], [x1, y1], [x0, y1]]).unwrap()
}

/// An L corridor: a horizontal arm (x cells 0..100, y cells 0..20) and a vertical arm (x cells
/// 80..100, y cells 0..100); everything else occupied.
fn l_corridor() -> OccupancyMap {
    let mut m = OccupancyMap::new(100, 100, CELL, [0.0, 0.0]).unwrap();
    for iy in 0..100 {
        for ix in 0..100 {
            let free = iy < 20 || ix >= 80;
            m.set_free(ix, iy, free);
        }
    }
    m
}

#[test]
fn l_corridor_grid_path_has_the_octile_length_through_the_corner() {
    let m = l_corridor();
    let goals = GoalSet::new(100, 100, [(90, 95)]);
    let p = AStar::new().search(&m, (5, 10), &goals).unwrap();
    // Any path must enter the vertical arm from a cell (80, y <= 19); the best crossing is
    // (80, 19): octile (75, 9) then octile (10, 76), i.e. 132 side steps and 19 diagonals.
    let analytic_m = CELL * (132.0 + 19.0 * SQRT_2);
    assert!(
        (p.length_m - analytic_m).abs() < CELL,
        "{} m vs {analytic_m} m",
        p.length_m
    );
    assert_eq!(
        p.cost,
        132 * u64::from(STRAIGHT_COST) + 19 * u64::from(DIAGONAL_COST)
    );
}

#[test]
fn l_corridor_smoothed_path_is_the_euclidean_path_round_the_corner() {
    let m = l_corridor();
    let goals = GoalSet::new(100, 100, [(90, 95)]);
    let p = AStar::new().search(&m, (5, 10), &goals).unwrap();
    let pts: Vec<[f64; 2]> = p
        .cells
        .iter()
        .map(|&(x, y)| m.cell_to_world(x, y))
        .collect();
    let s = smooth_path(&m, &pts);
    let (a, corner, g) = (m.cell_to_world(5, 10), [4.0, 1.0], m.cell_to_world(90, 95));
    let d = |p: [f64; 2], q: [f64; 2]| (p[0] - q[0]).hypot(p[1] - q[1]);
    let analytic_m = d(a, corner) + d(corner, g);
    let len = agent::nav::polyline_length_m(&s);
    assert!(
        len >= analytic_m - 1e-9 && len <= analytic_m + CELL,
        "{len} m vs {analytic_m} m, {s:?}"
    );
    assert!(s.len() <= 4, "{s:?}");
}

#[test]
fn a_walled_off_room_has_no_path() {
    let mut m = OccupancyMap::new(120, 80, CELL, [0.0, 0.0]).unwrap();
    // A closed box of walls around the room [3, 5] x [1, 3] m.
    m.fill_rect_m([2.8, 0.8], [5.2, 1.0], false);
    m.fill_rect_m([2.8, 3.0], [5.2, 3.2], false);
    m.fill_rect_m([2.8, 0.8], [3.0, 3.2], false);
    m.fill_rect_m([5.0, 0.8], [5.2, 3.2], false);
    let room = RoomGoal::new(&m, square(3.0, 1.0, 5.0, 3.0), 0.3).unwrap();
    let mut planner = Planner::new(&m, PlannerConfig::default());
    let err = planner.plan([0.5, 0.5], &room).unwrap_err();
    assert!(
        matches!(err, NavError::NoPath { expanded } if expanded > 1000),
        "{err}"
    );
    assert!(shortest_path_m(&m, [0.5, 0.5], &room).is_err());
    // Open a door and the same room is reachable.
    m.fill_rect_m([3.8, 0.8], [4.2, 1.0], true);
    let mut planner = Planner::new(&m, PlannerConfig::default());
    let plan = planner.plan([0.5, 0.5], &room).unwrap();
    let end = *plan.waypoints.last().unwrap();
    assert!(room.footprint().depth_m(end) >= 0.3);
}

#[test]
fn a_blocked_place_is_planned_around_and_blocking_every_way_is_no_path() {
    // A wall across the map at x = 3 m with two doors: at y = 1 m (the short way) and y = 3 m.
    let mut m = OccupancyMap::new(120, 80, CELL, [0.0, 0.0]).unwrap();
    m.fill_rect_m([2.9, 0.0], [3.1, 4.0], false);
    m.fill_rect_m([2.9, 0.7], [3.1, 1.3], true);
    m.fill_rect_m([2.9, 2.7], [3.1, 3.3], true);
    let room = RoomGoal::new(&m, square(4.0, 0.0, 6.0, 4.0), 0.3).unwrap();
    let mut planner = Planner::new(&m, PlannerConfig::shortest());
    let through = |plan: &agent::nav::Plan, y: f64| {
        plan.grid_path.cells.iter().any(|&(ix, iy)| {
            let c = m.cell_to_world(ix, iy);
            (c[0] - 3.0).abs() < 0.1 && (c[1] - y).abs() < 0.35
        })
    };
    let first = planner.plan([1.0, 1.0], &room).unwrap();
    assert!(through(&first, 1.0));
    assert!(planner.block_disc([3.0, 1.0], 0.35) > 0);
    let second = planner.plan([1.0, 1.0], &room).unwrap();
    assert!(!through(&second, 1.0) && through(&second, 3.0));
    assert!(second.length_m > first.length_m);
    // A planner of its own still sees the first door.
    let fresh = Planner::new(&m, PlannerConfig::shortest()).plan([1.0, 1.0], &room);
    assert_eq!(fresh.unwrap().waypoints, first.waypoints);
    planner.block_disc([3.0, 3.0], 0.35);
    assert!(matches!(
        planner.plan([1.0, 1.0], &room),
        Err(NavError::NoPath { .. })
    ));
}

#[test]
fn the_path_ends_at_the_nearest_interior_cell_of_the_room() {
    let m = OccupancyMap::new(200, 60, CELL, [0.0, 0.0]).unwrap();
    let room = RoomGoal::new(&m, square(6.0, 0.0, 10.0, 3.0), 0.5).unwrap();
    assert_eq!(room.kind(), GoalKind::Interior);
    let plan = Planner::new(&m, PlannerConfig::shortest())
        .plan([1.0, 1.5], &room)
        .unwrap();
    let end = *plan.waypoints.last().unwrap();
    // The first interior column lies 0.5 m past the room's edge at x = 6.
    assert!((end[0] - 6.525).abs() < 1e-9, "{end:?}");
    assert!((plan.length_m - 5.525).abs() < CELL, "{}", plan.length_m);
    assert_eq!(plan.waypoints.len(), 2);
}

#[test]
fn an_occupied_start_plans_from_the_nearest_free_cell() {
    let mut m = OccupancyMap::new(100, 40, CELL, [0.0, 0.0]).unwrap();
    m.fill_rect_m([0.0, 0.0], [5.0, 0.3], false);
    let room = RoomGoal::new(&m, square(4.0, 0.0, 5.0, 2.0), 0.2).unwrap();
    let plan = Planner::new(&m, PlannerConfig::default())
        .plan([0.5, 0.2], &room)
        .unwrap();
    assert!(plan.start_moved);
    assert_eq!(plan.waypoints[0], [0.5, 0.2]);
    let first_free = plan.grid_path.cells[0];
    assert!(m.is_free(first_free.0, first_free.1));
    assert!((m.cell_to_world(first_free.0, first_free.1)[1] - 0.325).abs() < 1e-9);

    let mut boxed = OccupancyMap::new(100, 100, CELL, [0.0, 0.0]).unwrap();
    boxed.fill_rect_m([0.0, 0.0], [3.0, 3.0], false);
    let room = RoomGoal::new(&boxed, square(4.0, 4.0, 5.0, 5.0), 0.2).unwrap();
    let err = Planner::new(&boxed, PlannerConfig::default())
        .plan([1.0, 1.0], &room)
        .unwrap_err();
    assert!(matches!(err, NavError::StartBlocked { .. }), "{err}");
    let err = Planner::new(&boxed, PlannerConfig::default())
        .plan([-1.0, 1.0], &room)
        .unwrap_err();
    assert!(matches!(err, NavError::StartOutsideGrid { .. }), "{err}");
}

#[test]
fn the_clearance_penalty_centres_the_path_in_a_doorway() {
    // A wall at x = 3 m with a 0.6 m free gap at y in [1.0, 1.6]; start and room both low, so
    // the shortest path hugs the gap's lower jamb.
    let mut m = OccupancyMap::new(120, 60, CELL, [0.0, 0.0]).unwrap();
    m.fill_rect_m([2.9, 0.0], [3.1, 1.0], false);
    m.fill_rect_m([2.9, 1.6], [3.1, 3.0], false);
    let room = RoomGoal::new(&m, square(3.1, 0.0, 6.0, 3.0), 0.4).unwrap();
    let crossing_y = |plan: &agent::nav::Plan| {
        // The y at which the polyline crosses x = 3 m.
        plan.waypoints
            .windows(2)
            .find_map(|w| {
                let (a, b) = (w[0], w[1]);
                ((a[0] - 3.0) * (b[0] - 3.0) <= 0.0 && a[0] != b[0])
                    .then(|| a[1] + (3.0 - a[0]) / (b[0] - a[0]) * (b[1] - a[1]))
            })
            .unwrap()
    };
    let shortest = Planner::new(&m, PlannerConfig::shortest())
        .plan([1.0, 0.3], &room)
        .unwrap();
    let centred = Planner::new(&m, PlannerConfig::default())
        .plan([1.0, 0.3], &room)
        .unwrap();
    assert!(crossing_y(&shortest) < 1.1, "{:?}", shortest.waypoints);
    assert!(
        (crossing_y(&centred) - 1.3).abs() < 0.1,
        "{:?}",
        centred.waypoints
    );
    assert!(centred.length_m >= shortest.length_m);
}

#[test]
fn planning_is_deterministic() {
    let m = l_corridor();
    let room = RoomGoal::new(&m, square(4.0, 4.0, 5.0, 5.0), 0.2).unwrap();
    let a = Planner::new(&m, PlannerConfig::default())
        .plan([0.3, 0.5], &room)
        .unwrap();
    let mut planner = Planner::new(&m, PlannerConfig::default());
    let _ = planner.plan([4.5, 0.5], &room).unwrap();
    let b = planner.plan([0.3, 0.5], &room).unwrap();
    assert_eq!(a, b);
}

/// An independent Dijkstra over the same moves and integer costs.
fn dijkstra(m: &OccupancyMap, start: (usize, usize), goals: &GoalSet) -> Option<u64> {
    let (w, h) = (m.width(), m.height());
    let mut dist = vec![u64::MAX; w * h];
    let mut heap = BinaryHeap::new();
    dist[start.1 * w + start.0] = 0;
    heap.push(Reverse((0u64, start)));
    while let Some(Reverse((d, (x, y)))) = heap.pop() {
        if d > dist[y * w + x] {
            continue;
        }
        if goals.contains(x, y) {
            return Some(d);
        }
        for dx in -1i64..=1 {
            for dy in -1i64..=1 {
                if dx == 0 && dy == 0 {
                    continue;
                }
                let (nx, ny) = (x as i64 + dx, y as i64 + dy);
                if nx < 0 || ny < 0 || nx >= w as i64 || ny >= h as i64 {
                    continue;
                }
                let (nx, ny) = (nx as usize, ny as usize);
                let diagonal = dx != 0 && dy != 0;
                if !m.is_free(nx, ny) || (diagonal && !(m.is_free(nx, y) && m.is_free(x, ny))) {
                    continue;
                }
                let nd = d + u64::from(if diagonal {
                    DIAGONAL_COST
                } else {
                    STRAIGHT_COST
                });
                if nd < dist[ny * w + nx] {
                    dist[ny * w + nx] = nd;
                    heap.push(Reverse((nd, (nx, ny))));
                }
            }
        }
    }
    None
}

/// Every point of the segment, sampled every 1/20 of a cell, lies in a free cell.
fn segment_is_free(m: &OccupancyMap, a: [f64; 2], b: [f64; 2]) -> bool {
    let len = (b[0] - a[0]).hypot(b[1] - a[1]);
    let n = ((len / CELL) * 20.0).ceil().max(1.0) as usize;
    (0..=n).all(|k| {
        let t = k as f64 / n as f64;
        let p = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
        m.world_to_cell(p[0], p[1])
            .is_some_and(|(x, y)| m.is_free(x, y))
    })
}

fn random_grid(rects: &[(usize, usize, usize, usize)]) -> OccupancyMap {
    let mut m = OccupancyMap::new(40, 30, CELL, [0.0, 0.0]).unwrap();
    for &(x, y, w, h) in rects {
        for iy in y..(y + h).min(30) {
            for ix in x..(x + w).min(40) {
                m.set_free(ix, iy, false);
            }
        }
    }
    m
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    #[test]
    fn astar_is_optimal_and_smoothing_stays_on_free_cells(
        rects in prop::collection::vec((0usize..40, 0usize..30, 1usize..12, 1usize..12), 0..14),
        start in (0usize..40, 0usize..30),
        goal in (0usize..40, 0usize..30),
        clearance in any::<bool>(),
    ) {
        let mut m = random_grid(&rects);
        m.set_free(start.0, start.1, true);
        m.set_free(goal.0, goal.1, true);
        let goals = GoalSet::new(40, 30, [goal]);
        let reference = dijkstra(&m, start, &goals);
        let found = AStar::new().search(&m, start, &goals);
        match (&found, reference) {
            (Ok(p), Some(d)) => {
                prop_assert_eq!(p.cost, d);
                for w in p.cells.windows(2) {
                    let ((x0, y0), (x1, y1)) = (w[0], w[1]);
                    prop_assert!(x0.abs_diff(x1) <= 1 && y0.abs_diff(y1) <= 1);
                    prop_assert!(m.is_free(x1, y1) && m.is_free(x1, y0) && m.is_free(x0, y1));
                }
            }
            (Err(NavError::NoPath { .. }), None) => {}
            (other, d) => prop_assert!(false, "A* {other:?}, Dijkstra {d:?}"),
        }

        // A room of one cell around the goal, planned from an exact point inside the start cell.
        let c = m.cell_to_world(goal.0, goal.1);
        let h = 0.5 * CELL;
        let room = RoomGoal::new(&m, square(c[0] - h, c[1] - h, c[0] + h, c[1] + h), 0.0).unwrap();
        let s = m.cell_to_world(start.0, start.1);
        let start_m = [s[0] + 0.3 * CELL, s[1] - 0.2 * CELL];
        let config = if clearance { PlannerConfig::default() } else { PlannerConfig::shortest() };
        if let Ok(plan) = Planner::new(&m, config).plan(start_m, &room) {
            prop_assert_eq!(plan.waypoints[0], start_m);
            prop_assert!(plan.length_m <= plan.grid_length_m() + CELL);
            for w in plan.waypoints.windows(2) {
                prop_assert!(segment_is_free(&m, w[0], w[1]), "{:?} -> {:?}", w[0], w[1]);
            }
        }
    }
}
