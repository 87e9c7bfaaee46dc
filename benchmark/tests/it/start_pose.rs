//! The episodes' start: the chair is parked where its footprint can leave from, on generated
//! floors whose hallways are narrower than the chair is long.

use std::path::PathBuf;

use agent::nav::{ChairShape, DriveConfig, FootprintCheck, GridMap, PlannerConfig};
use benchmark::episode::FloorScene;
use scenes::Dataset;
use sim::{GridConfig, ViewConfig, WheelchairConfig, WheelchairModel, WorldConfig};

fn repo(path: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(path)
}

#[test]
fn every_start_leaves_the_footprint_clear_and_most_leave_room_to_turn() {
    let dir = tempfile::tempdir().unwrap();
    scenes::synth::generate_dataset(dir.path(), 3, 4_242, &Default::default()).unwrap();
    let dataset = Dataset::open(dir.path()).unwrap();
    let chair = WheelchairModel::from_file(
        &repo("models/wheelchair.urdf"),
        &WheelchairConfig::default(),
    )
    .unwrap();
    let shape = ChairShape::from_outline(&chair.outline()).unwrap();
    let drive = DriveConfig {
        planner: PlannerConfig {
            footprint: Some(shape.clone()),
            ..PlannerConfig::default()
        },
        ..DriveConfig::default()
    };
    // The old start: no outline to park by.
    let plain_drive = DriveConfig {
        planner: PlannerConfig {
            footprint: None,
            ..PlannerConfig::default()
        },
        ..DriveConfig::default()
    };
    let (turn_m, margin_m) = (drive.turn_clearance_m(), drive.guard.margin_m);
    let (mut starts, mut roomy, mut facing_x_would_touch) = (0, 0, 0);
    for id in dataset.floors().unwrap() {
        let scene = FloorScene::load(&dataset, &id, &ViewConfig::default()).unwrap();
        let grid = scene
            .grid(&WorldConfig::default(), &GridConfig::default())
            .unwrap();
        let check = FootprintCheck::new(&grid, &shape).unwrap();
        let distances = GridMap::clearances_m(&grid).unwrap();
        for r in &scene.floor.regions {
            let Some((region, start)) = scene.start_pose(&grid, r.index, &drive) else {
                continue;
            };
            starts += 1;
            assert_ne!(region, r.index, "{id}: the start is not in the target room");
            assert!(
                check.clear(start, margin_m),
                "{id}: the start {start:?} for room {} leaves {:.3} m of footprint clearance",
                r.index,
                check.clearance_m(start)
            );
            let (ix, iy) = grid.world_to_cell(start.x_m, start.y_m).unwrap();
            if f64::from(distances[iy * grid.width() + ix]) >= turn_m {
                roomy += 1;
            }
            // Where the old start (the free cell nearest the room's centre, facing +x) stood.
            let (_, plain) = scene.start_pose(&grid, r.index, &plain_drive).unwrap();
            if !check.clear(plain, margin_m) {
                facing_x_would_touch += 1;
            }
        }
    }
    eprintln!(
        "{starts} starts, {roomy} with room to turn, {facing_x_would_touch} where the plain \
         start facing +x leaves no margin"
    );
    assert!(starts >= 20, "{starts} starts");
    assert!(
        facing_x_would_touch > 0,
        "no start on these floors tests the footprint"
    );
    assert!(
        2 * roomy >= starts,
        "{roomy} of {starts} starts leave room to turn"
    );
}
