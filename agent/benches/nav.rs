//! Planner speed on a floor of realistic size: 40 m x 30 m at 5 cm cells (800 x 600), a grid of
//! 4 x 3 rooms of 10 m with 0.9 m doors, inflated by a 0.35 m chair half-width, planned from
//! one corner room to the opposite one.
//!
//! `astar/own` and `astar/pathfinding` run the same search (same costs, heuristic and goal
//! set) with this crate's dense-array A* and with the `pathfinding` crate's `astar`, and check
//! that both find the same cost. `plan` is a full plan (clearance-penalised A* and smoothing)
//! on a prepared planner; `prepare` is the clearance transform a planner computes once.

use std::hint::black_box;
use std::time::Duration;

use agent::nav::astar::{DIAGONAL_COST, STRAIGHT_COST};
use agent::nav::{AStar, Footprint, GridMap, OccupancyMap, Planner, PlannerConfig, RoomGoal};
use criterion::{Criterion, criterion_group, criterion_main};

const CELL_M: f64 = 0.05;
const INFLATE_M: f64 = 0.35;
const WALL_M: f64 = 0.1;
const DOOR_M: f64 = 0.9;

fn floor() -> OccupancyMap {
    let mut m = OccupancyMap::new(800, 600, CELL_M, [0.0, 0.0]).expect("a valid grid size");
    let half = 0.5 * WALL_M + INFLATE_M;
    // Outer walls and the inner walls every 10 m, inflated.
    for k in 0..=4 {
        let x = 10.0 * f64::from(k);
        m.fill_rect_m([x - half, -1.0], [x + half, 31.0], false);
    }
    for k in 0..=3 {
        let y = 10.0 * f64::from(k);
        m.fill_rect_m([-1.0, y - half], [41.0, y + half], false);
    }
    // A door in the middle of every inner wall segment; its free gap is the door less the
    // inflation on both jambs.
    let gap = 0.5 * DOOR_M - INFLATE_M;
    for k in 1..4 {
        let x = 10.0 * f64::from(k);
        for j in 0..3 {
            let yc = 10.0 * f64::from(j) + 5.0;
            m.fill_rect_m([x - half, yc - gap], [x + half, yc + gap], true);
        }
    }
    for k in 1..3 {
        let y = 10.0 * f64::from(k);
        for i in 0..4 {
            let xc = 10.0 * f64::from(i) + 5.0;
            m.fill_rect_m([xc - gap, y - half], [xc + gap, y + half], true);
        }
    }
    m
}

fn bench(c: &mut Criterion) {
    let grid = floor();
    let target = Footprint::new(&[[30.0, 20.0], [40.0, 20.0], [40.0, 30.0], [30.0, 30.0]])
        .expect("a square footprint");
    let room = RoomGoal::new(&grid, target, 0.5).expect("free cells in the room");
    let start_m = [2.0, 2.0];
    let start = grid
        .world_to_cell(start_m[0], start_m[1])
        .expect("start on the grid");
    let goals = room.goals();

    let own = AStar::new().search(&grid, start, goals).expect("a path");
    let (w, h) = (grid.width(), grid.height());
    let successors = |&(x, y): &(usize, usize)| {
        let mut next = Vec::with_capacity(8);
        for (dx, dy) in [
            (1, 0),
            (0, 1),
            (-1, 0),
            (0, -1),
            (1, 1),
            (-1, 1),
            (-1, -1),
            (1, -1),
        ] {
            let (nx, ny) = (x as i64 + dx, y as i64 + dy);
            if nx < 0 || ny < 0 || nx >= w as i64 || ny >= h as i64 {
                continue;
            }
            let (nx, ny) = (nx as usize, ny as usize);
            if !grid.is_free(nx, ny) {
                continue;
            }
            let diagonal = dx != 0 && dy != 0;
            if diagonal && !(grid.is_free(nx, y) && grid.is_free(x, ny)) {
                continue;
            }
            let cost = u64::from(if diagonal {
                DIAGONAL_COST
            } else {
                STRAIGHT_COST
            });
            next.push(((nx, ny), cost));
        }
        next
    };
    let reference = pathfinding::directed::astar::astar(
        &start,
        successors,
        |&(x, y)| goals.heuristic(x, y),
        |&(x, y)| goals.contains(x, y),
    )
    .expect("a path");
    assert_eq!(
        own.cost, reference.1,
        "both searches must find the same cost"
    );
    eprintln!(
        "path {:.2} m, {} cells, {} expanded of {} free",
        own.length_m,
        own.cells.len(),
        own.expanded,
        grid.free_count()
    );

    let mut group = c.benchmark_group("nav_800x600");
    group
        .sample_size(20)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4));
    let mut search = AStar::new();
    group.bench_function("astar/own", |b| {
        b.iter(|| black_box(search.search(&grid, start, goals).map(|p| p.cost)))
    });
    group.bench_function("astar/pathfinding", |b| {
        b.iter(|| {
            black_box(
                pathfinding::directed::astar::astar(
                    &start,
                    successors,
                    |&(x, y)| goals.heuristic(x, y),
                    |&(x, y)| goals.contains(x, y),
                )
                .map(|p| p.1),
            )
        })
    });
    let mut planner = Planner::new(&grid, PlannerConfig::default());
    group.bench_function("plan", |b| {
        b.iter(|| black_box(planner.plan(start_m, &room).map(|p| p.length_m)))
    });
    group.bench_function("prepare", |b| {
        b.iter(|| {
            black_box(
                Planner::new(&grid, PlannerConfig::default())
                    .config()
                    .smooth,
            )
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
