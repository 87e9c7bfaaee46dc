//! Speed of the simulation's parts on a generated floor (the synthetic generator's house 0 of
//! seed 0, level 0): top-down views per second, the floor map, physics steps per second with the
//! chair driving on the full floor (divide by 60 for the real-time factor at 60 Hz), and the
//! occupancy grid's build time.
//!
//! Run with `cargo bench -p sim --bench sim`; every group runs on one thread.

use std::collections::BTreeMap;
use std::hint::black_box;
use std::path::PathBuf;
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use scenes::{Floor, RegionLabel, RegionMesh};
use sim::{
    DriveCommand, GridConfig, OccupancyGrid, Pose2, SimWorld, TopDownScene, ViewConfig,
    WheelchairConfig, WheelchairModel, WorldConfig,
};

fn generated_floor() -> (Floor, BTreeMap<usize, RegionMesh>) {
    let (house, meshes) =
        scenes::synth::generate_house(&scenes::synth::SynthConfig::default(), 0, 0)
            .expect("the generator makes house 0");
    let floor = house.floor(0).expect("the house has a level 0");
    let meshes = meshes
        .into_iter()
        .filter(|(i, _)| floor.region(*i).is_some())
        .collect();
    (floor, meshes)
}

/// A bedroom if the floor has one, else the region with the most triangles.
fn typical_region(floor: &Floor, meshes: &BTreeMap<usize, RegionMesh>) -> usize {
    floor
        .regions
        .iter()
        .find(|r| r.label == RegionLabel::Bedroom && meshes.contains_key(&r.index))
        .map(|r| r.index)
        .or_else(|| {
            meshes
                .iter()
                .max_by_key(|(_, m)| m.faces.len())
                .map(|(i, _)| *i)
        })
        .expect("the floor has a region")
}

fn views(c: &mut Criterion) {
    let (floor, meshes) = generated_floor();
    let config = ViewConfig::default();
    let scene = TopDownScene::new(&floor, &meshes, &config).expect("the floor prepares");
    let region = typical_region(&floor, &meshes);
    eprintln!(
        "floor {} level 0: {} regions, {} triangles drawn; region {region} ({:?}) has {} faces",
        floor.scan_id,
        floor.regions.len(),
        scene.triangle_count(),
        floor.region(region).map(|r| r.label),
        meshes[&region].faces.len()
    );
    let mut g = c.benchmark_group("render");
    g.measurement_time(Duration::from_secs(3))
        .warm_up_time(Duration::from_secs(1));
    g.throughput(Throughput::Elements(1));
    g.bench_function("region_view_224", |b| {
        b.iter(|| black_box(scene.render_region(black_box(region))))
    });
    g.bench_function("floor_map_1024", |b| {
        b.iter(|| black_box(scene.render_map()))
    });
    g.bench_function("prepare_floor", |b| {
        b.iter(|| black_box(TopDownScene::new(&floor, &meshes, &config)))
    });
    g.finish();
}

fn physics(c: &mut Criterion) {
    let (floor, meshes) = generated_floor();
    let urdf = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../models/wheelchair.urdf");
    let model = WheelchairModel::from_file(&urdf, &WheelchairConfig::default())
        .expect("the bundled URDF loads");
    let world_config = WorldConfig::default();
    let grid = OccupancyGrid::from_floor(&floor, &meshes, &world_config, &GridConfig::default())
        .expect("the grid builds");
    // Start on the free cell with the most clearance, so the chair drives circles there.
    let (mut best, mut at) = (0.0, [0.0, 0.0]);
    for iy in 0..grid.height() {
        for ix in 0..grid.width() {
            let c = grid.clearance_m(ix, iy).unwrap_or(0.0);
            if grid.is_free(ix, iy) && c > best {
                best = c;
                at = grid.cell_to_world(ix, iy);
            }
        }
    }
    let mut world = SimWorld::from_floor(&floor, &meshes, &world_config).expect("the world builds");
    world
        .spawn_model(&model, Pose2::new(at[0], at[1], 0.0))
        .expect("the chair spawns");
    world
        .set_command(DriveCommand::new(0.6, 0.4))
        .expect("the chair takes commands");
    eprintln!(
        "physics world: {} colliders; chair at ({:.2}, {:.2}) with {best:.2} m clearance",
        world.physics().colliders.len(),
        at[0],
        at[1]
    );
    let mut g = c.benchmark_group("physics");
    g.measurement_time(Duration::from_secs(3))
        .warm_up_time(Duration::from_secs(1));
    g.throughput(Throughput::Elements(1));
    g.bench_function("step_chair_in_floor", |b| b.iter(|| world.step()));
    g.finish();
    eprintln!("after the bench: {:?}", world.pose());

    let mut g = c.benchmark_group("build");
    g.measurement_time(Duration::from_secs(3))
        .warm_up_time(Duration::from_secs(1))
        .sample_size(20);
    g.bench_function("occupancy_grid", |b| {
        b.iter(|| {
            black_box(OccupancyGrid::from_floor(
                &floor,
                &meshes,
                &world_config,
                &GridConfig::default(),
            ))
        })
    });
    g.bench_function("world_from_floor", |b| {
        b.iter(|| black_box(SimWorld::from_floor(&floor, &meshes, &world_config)))
    });
    g.finish();
}

criterion_group!(benches, views, physics);
criterion_main!(benches);
