//! The wheelchair's dynamics in simple worlds: straight driving, turning in place, stopping at a
//! wall at full speed, and passing a 0.9 m door.

#![allow(clippy::unwrap_used)]

use std::path::PathBuf;

use sim::{DriveCommand, Pose2, SimWorld, WallBox, WheelchairConfig, WorldConfig};

fn urdf() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../models/wheelchair.urdf")
}

fn world_with_chair(boxes: &[WallBox], pose: Pose2) -> SimWorld {
    let mut world = SimWorld::from_boxes(boxes, 0.0, &WorldConfig::default()).unwrap();
    world
        .spawn_wheelchair(&urdf(), pose, &WheelchairConfig::default())
        .unwrap();
    // Let the chair settle onto its wheels.
    world.run_for(0.5);
    world
}

/// Drives with `command` for `seconds`, then stops and waits until the chair stands; returns
/// the distance and turn the limited command asked for (its integral).
fn drive(world: &mut SimWorld, command: DriveCommand, seconds: f64) -> (f64, f64) {
    let dt = world.config().dt_s;
    let (mut dist, mut turn) = (0.0, 0.0);
    let mut step = |world: &mut SimWorld| {
        world.step();
        let c = world.limited_command().unwrap();
        dist += c.linear_mps * dt;
        turn += c.angular_radps * dt;
    };
    world.set_command(command).unwrap();
    for _ in 0..(seconds / dt).round() as usize {
        step(world);
    }
    world.set_command(DriveCommand::default()).unwrap();
    for _ in 0..(3.0 / dt) as usize {
        step(world);
    }
    (dist, turn)
}

#[test]
fn drives_two_metres_straight_within_a_few_centimetres() {
    let start_pose = Pose2::new(1.0, -2.0, 0.3);
    let mut world = world_with_chair(&[], start_pose);
    let start = world.pose().unwrap();
    // 0.5 m/s for 4 s asks for 2 m (the ramps up and down cancel).
    let (asked, _) = drive(&mut world, DriveCommand::new(0.5, 0.0), 4.0);
    assert!((asked - 2.0).abs() < 0.05, "{asked}");
    let end = world.pose().unwrap();
    let along =
        (end.x_m - start.x_m) * start.yaw_rad.cos() + (end.y_m - start.y_m) * start.yaw_rad.sin();
    let across =
        -(end.x_m - start.x_m) * start.yaw_rad.sin() + (end.y_m - start.y_m) * start.yaw_rad.cos();
    assert!((along - asked).abs() < 0.05, "drove {along} m of {asked}");
    assert!(across.abs() < 0.03, "drifted {across} m sideways");
    assert!(
        (end.yaw_rad - start.yaw_rad).abs() < 0.03,
        "turned to {}",
        end.yaw_rad
    );
    // Wheel odometry agrees with the ground truth.
    let odo = world.odometry().unwrap();
    assert!(odo.distance_m(&end) < 0.05, "odometry {odo:?} vs {end:?}");
    assert_eq!(world.collisions(), 0);
    assert!(world.chair_height_m().unwrap().abs() < 0.01);
}

#[test]
fn turns_in_place() {
    let mut world = world_with_chair(&[], Pose2::new(0.0, 0.0, 0.0));
    let start = world.pose().unwrap();
    // Half a turn, counter-clockwise.
    let (_, asked) = drive(&mut world, DriveCommand::new(0.0, 0.8), 3.93);
    assert!((asked - std::f64::consts::PI).abs() < 0.05, "{asked}");
    let end = world.pose().unwrap();
    let turned = sim::wheelchair::wrap_angle(end.yaw_rad - start.yaw_rad);
    assert!(
        sim::wheelchair::wrap_angle(turned - asked).abs() < 0.08,
        "turned {turned} rad of {asked}"
    );
    assert!(
        end.distance_m(&start) < 0.05,
        "moved {} m",
        end.distance_m(&start)
    );
    let odo = world.odometry().unwrap();
    assert!(sim::wheelchair::wrap_angle(odo.yaw_rad - end.yaw_rad).abs() < 0.08);
}

/// Drives straight ahead at full speed for 8 s, into a wall: checks that the chair reached its
/// top speed and that the crash was counted, and returns the furthest x the chair reached.
fn crash_at_full_speed(world: &mut SimWorld) -> f64 {
    world.set_command(DriveCommand::new(1.0, 0.0)).unwrap();
    let (mut top_speed, mut furthest) = (0.0_f64, 0.0_f64);
    for _ in 0..(8.0 / world.config().dt_s) as usize {
        world.step();
        top_speed = top_speed.max(world.wheel_velocity().unwrap().linear_mps);
        furthest = furthest.max(world.pose().unwrap().x_m);
    }
    assert!(top_speed > 0.95, "reached only {top_speed} m/s");
    assert!(world.collisions() >= 1, "the crash was not counted");
    furthest
}

#[test]
fn stops_at_a_wall_at_full_speed() {
    // A 10 cm wall across the path 4 m ahead.
    let wall = WallBox::from_corners([4.0, -3.0, 0.0], [4.1, 3.0, 2.5]);
    let mut world = world_with_chair(&[wall], Pose2::new(0.0, 0.0, 0.0));
    let furthest = crash_at_full_speed(&mut world);
    // The footrest reaches 0.62 m ahead of the base link: the chair stops at the wall's face.
    assert!(furthest < 4.0 - 0.55, "the chair reached x = {furthest}");
    assert!(
        furthest > 4.0 - 0.75,
        "the chair stopped early at x = {furthest}"
    );
    let end = world.pose().unwrap();
    assert!(end.x_m > 2.5 && end.y_m.abs() < 0.3, "{end:?}");
    assert!(
        world.chair_height_m().unwrap().abs() < 0.05,
        "the chair tipped over"
    );
}

#[test]
fn stops_at_a_scanned_wall_of_no_thickness_at_full_speed() {
    // A scanned wall is a surface: one quad of two triangles across the path 4 m ahead, as a
    // region mesh's band triangles, with nothing behind it.
    let (floor, _) = sim::fixture::two_room_floor(0.9);
    let mut geometry = sim::StaticGeometry::from_boxes(&[], 0.0).unwrap();
    let [a, b, c, d] = [
        [4.0, -3.0, 0.0],
        [4.0, 3.0, 0.0],
        [4.0, 3.0, 2.5],
        [4.0, -3.0, 2.5],
    ];
    geometry
        .region_triangles
        .insert(0, vec![[a, b, c], [a, c, d]]);
    geometry.bounds_m = [[-1.0, -3.0], [5.0, 3.0]];
    let mut world =
        SimWorld::from_floor_geometry(&floor, geometry, &WorldConfig::default()).unwrap();
    world
        .spawn_wheelchair(
            &urdf(),
            Pose2::new(0.0, 0.0, 0.0),
            &WheelchairConfig::default(),
        )
        .unwrap();
    world.run_for(0.5);
    let furthest = crash_at_full_speed(&mut world);
    assert!(
        furthest < 4.0 - 0.55,
        "the chair passed the wall: x = {furthest}"
    );
    assert!(world.pose().unwrap().x_m < 4.0, "{:?}", world.pose());
}

#[test]
fn passes_a_0_9_m_door_when_aligned() {
    let t = 0.1;
    let walls = [
        WallBox::from_corners([3.0, -4.0, 0.0], [3.0 + t, -0.45, 2.5]),
        WallBox::from_corners([3.0, 0.45, 0.0], [3.0 + t, 4.0, 2.5]),
    ];
    let mut world = world_with_chair(&walls, Pose2::new(0.0, 0.0, 0.0));
    let (asked, _) = drive(&mut world, DriveCommand::new(0.8, 0.0), 7.0);
    let end = world.pose().unwrap();
    assert!(
        end.x_m > 5.0,
        "stopped at {end:?} after asking for {asked} m"
    );
    // Open-loop driving drifts a little; 0.15 m over 5 m still keeps the chair in the doorway.
    assert!(end.y_m.abs() < 0.15 && end.yaw_rad.abs() < 0.1, "{end:?}");
    assert_eq!(world.collisions(), 0, "touched the door frame");
}

#[test]
fn a_door_narrower_than_the_chair_stops_it() {
    let walls = [
        WallBox::from_corners([3.0, -4.0, 0.0], [3.1, -0.3, 2.5]),
        WallBox::from_corners([3.0, 0.3, 0.0], [3.1, 4.0, 2.5]),
    ];
    let mut world = world_with_chair(&walls, Pose2::new(0.0, 0.0, 0.0));
    drive(&mut world, DriveCommand::new(0.8, 0.0), 7.0);
    assert!(world.pose().unwrap().x_m < 3.0, "{:?}", world.pose());
    assert!(world.collisions() >= 1);
}

#[test]
fn commands_need_a_chair_and_one_chair_only() {
    let mut world = SimWorld::from_boxes(&[], 0.0, &WorldConfig::default()).unwrap();
    assert!(world.set_command(DriveCommand::new(1.0, 0.0)).is_err());
    assert_eq!(world.pose(), None);
    world
        .spawn_wheelchair(&urdf(), Pose2::default(), &WheelchairConfig::default())
        .unwrap();
    let again = world.spawn_wheelchair(&urdf(), Pose2::default(), &WheelchairConfig::default());
    assert!(matches!(again, Err(sim::SimError::WheelchairExists)));
}
