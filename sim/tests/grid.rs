//! The occupancy grid of the two-room floor: walls, furniture and the outside are obstacles, the
//! inflation keeps the chair's footprint off them, and a 0.9 m door stays passable.

#![allow(clippy::unwrap_used)]

use std::collections::VecDeque;

use sim::fixture::two_room_floor;
use sim::{GridConfig, OccupancyGrid, WorldConfig};

fn grid(door_width_m: f64) -> OccupancyGrid {
    let (floor, meshes) = two_room_floor(door_width_m);
    OccupancyGrid::from_floor(
        &floor,
        &meshes,
        &WorldConfig::default(),
        &GridConfig::default(),
    )
    .unwrap()
}

fn cell(g: &OccupancyGrid, x: f64, y: f64) -> (usize, usize) {
    g.world_to_cell(x, y).unwrap()
}

/// Whether free cells connect two points (4-connected).
fn connected(g: &OccupancyGrid, from: (f64, f64), to: (f64, f64)) -> bool {
    let start = cell(g, from.0, from.1);
    let goal = cell(g, to.0, to.1);
    assert!(g.is_free(start.0, start.1) && g.is_free(goal.0, goal.1));
    let mut seen = vec![false; g.width() * g.height()];
    let mut queue = VecDeque::from([start]);
    seen[start.1 * g.width() + start.0] = true;
    while let Some((x, y)) = queue.pop_front() {
        if (x, y) == goal {
            return true;
        }
        let next = [
            (x.wrapping_sub(1), y),
            (x + 1, y),
            (x, y.wrapping_sub(1)),
            (x, y + 1),
        ];
        for (nx, ny) in next {
            if g.is_free(nx, ny) && !seen[ny * g.width() + nx] {
                seen[ny * g.width() + nx] = true;
                queue.push_back((nx, ny));
            }
        }
    }
    false
}

#[test]
fn walls_furniture_and_outside_are_obstacles() {
    let g = grid(0.9);
    assert_eq!(g.cell_size_m(), 0.05);
    for (x, y) in [
        (4.0, 0.5),   // the dividing wall
        (4.0, 3.5),   // the dividing wall, north of the door
        (-0.05, 2.0), // the west wall
        (1.5, 1.25),  // the bed
        (6.0, 2.0),   // the table
        (-0.4, -0.4), // outside every footprint
        (8.3, 2.0),   // outside, east
    ] {
        let (cx, cy) = cell(&g, x, y);
        assert!(g.is_obstacle(cx, cy), "({x}, {y}) should be an obstacle");
        assert!(!g.is_free(cx, cy));
    }
    // The open middle of each room is free, and so is the doorway itself.
    for (x, y) in [(3.0, 3.0), (7.0, 3.3), (4.0, 2.0)] {
        let (cx, cy) = cell(&g, x, y);
        assert!(g.is_free(cx, cy), "({x}, {y}) should be free");
    }
    // Cells within the inflation radius of a wall are not free but are no obstacle.
    let (cx, cy) = cell(&g, 0.2, 3.0);
    assert!(!g.is_obstacle(cx, cy) && !g.is_free(cx, cy));
    assert!(g.clearance_m(cx, cy).unwrap() < 0.35);
}

#[test]
fn a_door_of_0_9_m_leaves_a_free_passage() {
    let g = grid(0.9);
    // Across the doorway (y from 1.55 to 2.45 at x = 4) some cells stay free.
    let free_across: Vec<f64> = (0..90)
        .map(|k| 1.55 + 0.01 * f64::from(k))
        .filter(|&y| {
            let (cx, cy) = cell(&g, 4.0, y);
            g.is_free(cx, cy)
        })
        .collect();
    assert!(
        free_across.len() >= 10,
        "only {} cm of the door are free",
        free_across.len()
    );
    assert!(connected(&g, (2.0, 3.0), (7.0, 3.3)));
}

#[test]
fn a_door_too_narrow_for_the_chair_is_closed() {
    // 0.6 m is less than the chair's 0.64 m width.
    let g = grid(0.6);
    let (cx, cy) = cell(&g, 4.0, 2.0);
    assert!(!g.is_obstacle(cx, cy), "the opening itself is no obstacle");
    assert!(!g.is_free(cx, cy));
    assert!(!connected(&g, (2.0, 3.0), (7.0, 3.3)));
}

#[test]
fn cells_and_world_points_round_trip() {
    let g = grid(0.9);
    let (cx, cy) = cell(&g, 1.234, 2.345);
    let c = g.cell_to_world(cx, cy);
    assert!((c[0] - 1.234).abs() <= 0.025 && (c[1] - 2.345).abs() <= 0.025);
    assert_eq!(g.world_to_cell(c[0], c[1]), Some((cx, cy)));
    let o = g.origin_m();
    assert_eq!(g.world_to_cell(o[0] - 0.01, o[1]), None);
    assert!(!g.is_free(g.width(), 0));
    assert!(g.is_obstacle(0, g.height()));
}
