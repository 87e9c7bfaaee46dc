//! The drive loop in a physics world built from a hand-made floor: three 4 m rooms in a row,
//! their walls in the region meshes, joined by 0.95 m doors; the chair starts in the first room.

#![allow(clippy::unwrap_used)]

use std::collections::BTreeMap;
use std::path::PathBuf;

use agent::nav::{
    DriveConfig, DriveFailure, DriveOutcome, Footprint, INSIDE_MARGIN_M, drive_to_room,
};
use scenes::{Floor, Mpcat40, RegionLabel, RegionMesh, fixture};
use sim::fixture::{append_box, append_quad};
use sim::{GridConfig, OccupancyGrid, Pose2, SimWorld, WheelchairConfig, WorldConfig};

const T: f64 = 0.1;
const H: f64 = 2.5;
const DOOR_M: f64 = 0.95;
const DOOR_H: f64 = 2.1;
const GREY: [u8; 3] = [200, 200, 200];
const FLOOR_RGB: [u8; 3] = [120, 100, 80];

fn urdf() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../models/wheelchair.urdf")
}

fn wall(mesh: &mut RegionMesh, x0: f64, y0: f64, x1: f64, y1: f64) {
    append_box(mesh, [x0, y0, 0.0], [x1, y1, H], GREY, Mpcat40::Wall);
}

/// The footprint of room `k` (0, 1, 2): x from 4k (+ half a wall) to 4k + 4 (- half a wall),
/// y from 0 to 4.
fn footprint(k: usize) -> [[f64; 2]; 2] {
    let x0 = 4.0 * k as f64;
    let lo = if k == 0 { x0 } else { x0 + 0.5 * T };
    let hi = if k == 2 { x0 + 4.0 } else { x0 + 4.0 - 0.5 * T };
    [[lo, 0.0], [hi, 4.0]]
}

/// Three rooms in a row, with a door of `door_m` in the wall at x = 4 centred at
/// `door_ys[0]` and one in the wall at x = 8 centred at `door_ys[1]` (`None`: no door).
fn three_rooms(door_ys: [Option<f64>; 2], door_m: f64) -> (Floor, BTreeMap<usize, RegionMesh>) {
    three_rooms_with(door_ys, door_m, false)
}

/// [`three_rooms`], with a wall across the middle room at x = 6 when `barrier` is true.
fn three_rooms_with(
    door_ys: [Option<f64>; 2],
    door_m: f64,
    barrier: bool,
) -> (Floor, BTreeMap<usize, RegionMesh>) {
    let mut meshes = BTreeMap::new();
    let mut regions = Vec::new();
    let mut portals = Vec::new();
    let labels = [
        RegionLabel::Bedroom,
        RegionLabel::Hallway,
        RegionLabel::Kitchen,
    ];
    for (k, label) in labels.into_iter().enumerate() {
        let [lo, hi] = footprint(k);
        let x0 = 4.0 * k as f64;
        let mut m = RegionMesh::default();
        append_quad(
            &mut m,
            [
                [x0, 0.0, 0.0],
                [x0 + 4.0, 0.0, 0.0],
                [x0 + 4.0, 4.0, 0.0],
                [x0, 4.0, 0.0],
            ],
            FLOOR_RGB,
            Mpcat40::Floor,
        );
        wall(&mut m, lo[0], -T, hi[0], 0.0);
        wall(&mut m, lo[0], 4.0, hi[0], 4.0 + T);
        if k == 0 {
            wall(&mut m, -T, -T, 0.0, 4.0 + T);
        }
        if k == 2 {
            wall(&mut m, 12.0, -T, 12.0 + T, 4.0 + T);
        } else {
            // The wall to the next room, with its door, belongs to this room's mesh.
            let x = x0 + 4.0;
            if let Some(door_y) = door_ys[k] {
                let (d0, d1) = (door_y - 0.5 * door_m, door_y + 0.5 * door_m);
                wall(&mut m, x - 0.5 * T, -T, x + 0.5 * T, d0);
                wall(&mut m, x - 0.5 * T, d1, x + 0.5 * T, 4.0 + T);
                append_box(
                    &mut m,
                    [x - 0.5 * T, d0, DOOR_H],
                    [x + 0.5 * T, d1, H],
                    GREY,
                    Mpcat40::Wall,
                );
                portals.push(fixture::door(
                    portals.len(),
                    [k, k + 1],
                    [x - 0.5 * T, d0, 0.0],
                    [x + 0.5 * T, d1, DOOR_H],
                ));
            } else {
                wall(&mut m, x - 0.5 * T, -T, x + 0.5 * T, 4.0 + T);
            }
        }
        if k == 1 && barrier {
            wall(&mut m, 6.0 - 0.5 * T, 0.0, 6.0 + 0.5 * T, 4.0);
        }
        meshes.insert(k, m);
        regions.push(fixture::rect_region(k, label, lo, hi, H));
    }
    let floor = fixture::floor(
        "three_rooms",
        fixture::level([-T, -T, 0.0], [12.0 + T, 4.0 + T, H]),
        regions,
        portals,
        Vec::new(),
    );
    (floor, meshes)
}

fn room(k: usize) -> Footprint {
    let [lo, hi] = footprint(k);
    Footprint::new(&[lo, [hi[0], lo[1]], hi, [lo[0], hi[1]]]).unwrap()
}

/// The doors of most tests: at y = 1 and y = 3, so the chair has to turn between them.
const DOORS: [Option<f64>; 2] = [Some(1.0), Some(3.0)];

/// Builds the world and its grid, spawns the chair at `pose`, lets it settle and drives to room
/// `target`.
fn drive(
    doors: [Option<f64>; 2],
    door_m: f64,
    pose: Pose2,
    target: usize,
    config: &DriveConfig,
) -> DriveOutcome {
    let (floor, meshes) = three_rooms(doors, door_m);
    drive_in(&floor, &meshes, pose, target, config)
}

/// [`drive`] on a floor of the three rooms' footprints with these meshes.
fn drive_in(
    floor: &Floor,
    meshes: &BTreeMap<usize, RegionMesh>,
    pose: Pose2,
    target: usize,
    config: &DriveConfig,
) -> DriveOutcome {
    let mut world = SimWorld::from_floor(floor, meshes, &WorldConfig::default()).unwrap();
    let grid = OccupancyGrid::from_world(&world, &GridConfig::default()).unwrap();
    world
        .spawn_wheelchair(&urdf(), pose, &WheelchairConfig::default())
        .unwrap();
    world.run_for(0.3);
    drive_to_room(&mut world, &grid, &room(target), config).unwrap()
}

fn sixty_seconds() -> DriveConfig {
    DriveConfig {
        time_limit_s: 60.0,
        ..DriveConfig::default()
    }
}

#[test]
fn the_chair_drives_through_two_doors_into_the_third_room() {
    let out = drive(
        DOORS,
        DOOR_M,
        Pose2::new(1.5, 2.5, 0.5),
        2,
        &sixty_seconds(),
    );
    eprintln!(
        "reached {} failure {:?} travelled {:.2} m planned {:.2} m shortest {:?} m collisions {} \
         time {:.1} s replans {} final {:?}",
        out.reached,
        out.failure,
        out.path_length_m,
        out.planned_length_m,
        out.shortest_path_m,
        out.collisions,
        out.sim_time_s,
        out.replans,
        out.final_pose
    );
    assert!(out.reached, "{:?}", out.failure);
    assert_eq!(out.failure, None);
    assert_eq!(out.collisions, 0);
    assert_eq!(out.replans, 0);
    assert!(out.sim_time_s < 60.0);
    let shortest = out.shortest_path_m.unwrap();
    // At least the straight run from x = 1.5 to 0.75 m past the last door.
    assert!(shortest > 8.05 + 0.75 - 1.5, "{shortest}");
    assert!(out.planned_length_m >= shortest - 0.05);
    assert!(
        out.path_length_m >= shortest - 0.3,
        "{} vs {shortest}",
        out.path_length_m
    );
    assert!(out.path_length_m <= 1.5 * shortest);
    let spl = out.spl();
    assert!(spl > 0.6 && spl <= 1.0, "{spl}");
    assert!(room(2).depth_m([out.final_pose.x_m, out.final_pose.y_m]) >= 0.6);
    // The trace runs at about 10 Hz from the start to the end.
    let first = out.trace.first().unwrap();
    let last = out.trace.last().unwrap();
    assert_eq!(first.t_s, 0.0);
    assert!((last.t_s - out.sim_time_s).abs() < 1e-9);
    let expected = (out.sim_time_s * 10.0).floor() as usize + 1;
    assert!(
        out.trace.len().abs_diff(expected) <= 2,
        "{} vs {expected}",
        out.trace.len()
    );
    assert!(out.trace.windows(2).all(|w| w[1].t_s > w[0].t_s));
}

#[test]
fn driving_is_deterministic() {
    let a = drive(
        DOORS,
        DOOR_M,
        Pose2::new(2.0, 3.0, -2.5),
        1,
        &sixty_seconds(),
    );
    let b = drive(
        DOORS,
        DOOR_M,
        Pose2::new(2.0, 3.0, -2.5),
        1,
        &sixty_seconds(),
    );
    assert!(a.reached, "{:?}", a.failure);
    assert_eq!(a.collisions, 0);
    assert_eq!(a, b);
}

#[test]
fn a_walled_off_room_is_no_path() {
    let out = drive(
        [Some(1.0), None],
        DOOR_M,
        Pose2::new(1.5, 2.0, 0.0),
        2,
        &sixty_seconds(),
    );
    assert!(!out.reached);
    assert_eq!(out.failure, Some(DriveFailure::NoPath));
    assert_eq!(out.shortest_path_m, None);
    assert!(out.sim_time_s < 1e-9);
}

#[test]
fn a_short_time_limit_is_a_timeout() {
    let config = DriveConfig {
        time_limit_s: 3.0,
        ..DriveConfig::default()
    };
    let out = drive(DOORS, DOOR_M, Pose2::new(1.5, 2.0, 0.0), 2, &config);
    assert_eq!(out.failure, Some(DriveFailure::Timeout));
    assert!(!out.reached);
    assert!((out.sim_time_s - 3.0).abs() < 0.05);
    assert!(out.path_length_m > 0.2);
}

#[test]
fn every_start_in_the_first_room_reaches_the_third_without_touching_a_wall() {
    let mut failures = Vec::new();
    for (x, y) in [(0.8, 0.8), (0.8, 3.2), (2.0, 2.0), (3.2, 3.3), (3.0, 0.7)] {
        for yaw in [0.0, 1.6, 3.1, -1.6] {
            let out = drive(DOORS, DOOR_M, Pose2::new(x, y, yaw), 2, &sixty_seconds());
            // (3.2, 3.3) facing the wall at y = 4 leaves the footrest 8 cm from it: the guard
            // holds the turn there once, and the chair backs off and replans.
            if !out.reached || out.collisions > 0 || out.replans > 1 {
                failures.push(format!(
                    "({x}, {y}, {yaw}): reached {} {:?} collisions {} replans {} final {:?}",
                    out.reached, out.failure, out.collisions, out.replans, out.final_pose
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn narrow_doors_next_to_corners_are_passed_without_touching() {
    // 0.9 m doors in the corners: the chair must turn hard right after the first door and hard
    // left before the second.
    let mut failures = Vec::new();
    for doors in [
        [Some(3.5), Some(0.5)],
        [Some(0.5), Some(0.5)],
        [Some(3.5), Some(3.5)],
    ] {
        for (x, y, yaw) in [(1.0, 1.0, 0.0), (2.0, 3.0, 3.1)] {
            let out = drive(doors, 0.9, Pose2::new(x, y, yaw), 2, &sixty_seconds());
            eprintln!(
                "{doors:?} from ({x}, {y}, {yaw}): reached {} {:?} collisions {} replans {} \
                 travelled {:.2} shortest {:?} time {:.1}",
                out.reached,
                out.failure,
                out.collisions,
                out.replans,
                out.path_length_m,
                out.shortest_path_m,
                out.sim_time_s
            );
            if !out.reached || out.collisions > 0 {
                failures.push((doors, x, y, yaw, out.failure, out.collisions));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn an_obstacle_missing_from_the_grid_ends_in_bounded_replans() {
    // The world has a wall across the middle room that the grid does not know of: the chair
    // runs into it, backs off and replans until its replans are spent.
    let (floor, meshes) = three_rooms_with(DOORS, DOOR_M, true);
    let mut world = SimWorld::from_floor(&floor, &meshes, &WorldConfig::default()).unwrap();
    let (plain_floor, plain_meshes) = three_rooms(DOORS, DOOR_M);
    let grid = OccupancyGrid::from_floor(
        &plain_floor,
        &plain_meshes,
        &WorldConfig::default(),
        &GridConfig::default(),
    )
    .unwrap();
    world
        .spawn_wheelchair(
            &urdf(),
            Pose2::new(2.0, 1.0, 0.0),
            &WheelchairConfig::default(),
        )
        .unwrap();
    world.run_for(0.3);
    let config = DriveConfig {
        time_limit_s: 90.0,
        max_replans: 2,
        ..DriveConfig::default()
    };
    let out = drive_to_room(&mut world, &grid, &room(2), &config).unwrap();
    eprintln!(
        "failure {:?} collisions {} replans {} time {:.1} final {:?}",
        out.failure, out.collisions, out.replans, out.sim_time_s, out.final_pose
    );
    assert!(!out.reached);
    assert!(
        matches!(
            out.failure,
            Some(DriveFailure::CollisionStop | DriveFailure::Stuck)
        ),
        "{:?}",
        out.failure
    );
    assert_eq!(out.replans, 2);
    assert!(out.collisions >= 1);
    assert_eq!(out.plans.len(), 3);
    assert!(out.final_pose.x_m < 6.0);
}

/// The door positions of the door tests: in the middle of the wall, where the chair has to turn
/// between the doors, and next to corners, each shifted by a quarter cell at a time so that the
/// doors fall on the 5 cm grid every way they can.
fn door_layouts() -> Vec<[Option<f64>; 2]> {
    let mut out = Vec::new();
    for doors in [[2.0, 2.0], [1.0, 3.0], [3.5, 0.5]] {
        for shift in [0.0, 0.0125, 0.025, 0.0375] {
            out.push(doors.map(|y| Some(y + shift)));
        }
    }
    out
}

#[test]
fn doors_of_0_80_m_and_wider_are_passed_without_touching() {
    // The chair is 0.64 m wide (its URDF outline): a 0.80 m door, the accessibility minimum,
    // leaves it 8 cm to either side, in the middle of the wall and next to a corner, facing the
    // door or not, wherever the door falls on the grid.
    let mut failures = Vec::new();
    for door_m in [0.8, 0.85, 0.9] {
        for doors in door_layouts() {
            for (x, y, yaw) in [(1.0, 1.0, 0.0), (2.0, 3.0, 3.1)] {
                let out = drive(doors, door_m, Pose2::new(x, y, yaw), 2, &sixty_seconds());
                if !out.reached || out.collisions > 0 {
                    failures.push((door_m, doors, x, y, yaw, out.failure, out.collisions));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn doors_between_the_chair_and_0_80_m_are_passed_or_refused_never_touched() {
    // Below 0.80 m the chair passes where the door falls well on the grid and its tracking
    // allows; elsewhere the planner finds no way through, at the start or once the guard has
    // held the chair at the frame three times. It never touches the frame.
    let mut touched = Vec::new();
    let mut outcomes = BTreeMap::new();
    for door_m in [0.7, 0.72, 0.74, 0.76, 0.78] {
        for doors in door_layouts() {
            let out = drive(
                doors,
                door_m,
                Pose2::new(2.0, 3.0, 3.1),
                2,
                &sixty_seconds(),
            );
            *outcomes.entry(format!("{:?}", out.failure)).or_insert(0) += 1;
            if out.collisions > 0 {
                touched.push((door_m, doors, out.failure, out.collisions));
            }
        }
    }
    eprintln!("{outcomes:?}");
    assert!(touched.is_empty(), "{touched:#?}");
    // Both ends of the range are seen: some doors are passed, some refused before the start.
    assert!(outcomes.contains_key("None"), "{outcomes:?}");
    assert!(outcomes.contains_key("Some(NoPath)"), "{outcomes:?}");
    // A door the chair was held at three times is taken out of its plans, so a door it cannot
    // track through ends in "no path" and seldom in being stuck at the frame (13 of these 60
    // drives did before).
    assert!(
        outcomes.get("Some(Stuck)").copied().unwrap_or(0) <= 3,
        "{outcomes:?}"
    );
}

#[test]
fn a_door_narrower_than_the_chair_is_no_path_not_a_crash() {
    // A 0.6 m door is narrower than the chair's 0.64 m: the planner finds no way through, and the
    // drive ends before it starts, with that reason and without touching the frame.
    for door_m in [0.6, 0.66, 0.68] {
        let out = drive(
            [Some(2.0), Some(2.0)],
            door_m,
            Pose2::new(1.5, 2.0, 0.0),
            2,
            &sixty_seconds(),
        );
        assert!(!out.reached);
        assert_eq!(out.failure, Some(DriveFailure::NoPath), "{door_m} m");
        assert_eq!(out.collisions, 0);
        assert!(out.contacts.is_empty());
        assert_eq!(out.shortest_path_m, None);
    }
}

/// [`drive`] into the third room with a cabinet along its far side, leaving `free_m` of floor
/// between the door's wall and the cabinet, from the first room.
fn drive_into_shallow_room(free_m: f64) -> DriveOutcome {
    let doors = [Some(2.0), Some(2.0)];
    let (floor, mut meshes) = three_rooms(doors, DOOR_M);
    let x0 = footprint(2)[0][0];
    append_box(
        meshes.get_mut(&2).unwrap(),
        [x0 + free_m, 0.0, 0.0],
        [12.0, 4.0, 0.9],
        [90, 60, 40],
        Mpcat40::Cabinet,
    );
    drive_in(
        &floor,
        &meshes,
        Pose2::new(2.0, 2.0, 0.0),
        2,
        &sixty_seconds(),
    )
}

#[test]
fn a_chair_that_can_get_no_deeper_with_all_of_it_inside_the_room_has_arrived() {
    // 1.22 m of floor before the cabinet: the 1.10 m chair fits in whole, but its axle, 0.62 m
    // behind the footrest and kept off the cabinet by the guard, stays under 0.6 m from the
    // door's wall. The chair drives in as far as it fits and has reached the room there, with
    // every point of its outline inside it, without touching anything.
    let out = drive_into_shallow_room(1.22);
    let p = out.final_pose;
    let pose = Pose2::new(p.x_m, p.y_m, p.yaw_rad);
    assert!(out.reached, "{:?} at {p:?}", out.failure);
    assert_eq!(out.collisions, 0);
    assert!(room(2).depth_m([p.x_m, p.y_m]) < DriveConfig::default().arrive_depth_m);
    let shape = DriveConfig::default().planner.footprint.unwrap();
    assert!(room(2).holds_outline(&shape, pose, INSIDE_MARGIN_M));
    // The same chair a little further back, its anti-tip wheels still in the door, is not in.
    let back = Pose2::new(p.x_m - 0.1, p.y_m, p.yaw_rad);
    assert!(!room(2).holds_outline(&shape, back, INSIDE_MARGIN_M));
    // Deeper rooms are reached at the arrival depth, as before.
    let deep = drive_into_shallow_room(2.5);
    assert!(deep.reached);
    let q = deep.final_pose;
    assert!(room(2).depth_m([q.x_m, q.y_m]) >= DriveConfig::default().arrive_depth_m);
}
