//! Building the physics world from a floor: what geometry goes in, ray and shape casts against
//! it, and clear errors for bad meshes.

#![allow(clippy::unwrap_used)]

use scenes::{MeshFace, MeshVertex, Mpcat40, RegionMesh};
use sim::fixture::{append_box, two_room_floor};
use sim::{DriveCommand, Pose2, SimError, SimWorld, StaticGeometry, WheelchairConfig, WorldConfig};

#[test]
fn the_band_keeps_walls_and_furniture_and_drops_floor_ceiling_and_door_faces() {
    let (floor, meshes) = two_room_floor(0.9);
    let g = StaticGeometry::from_floor(&floor, &meshes, &WorldConfig::default()).unwrap();
    let s = g.stats;
    // Two floor quads and two ceiling quads: 8 faces skipped by category.
    assert_eq!(s.faces_floor_ceiling, 8);
    assert_eq!(s.faces_degenerate, 0);
    // The door jambs (two faces on each side of the opening) lie inside the opening's box.
    assert_eq!(s.faces_in_doors, 4);
    // The lintel above the door and the wall tops lie above the band.
    assert!(s.faces_outside_band > 0);
    assert_eq!(s.objects_added, 2);
    for tris in g.region_triangles.values() {
        for t in tris {
            for p in t {
                assert!((0.05 - 1e-9..=1.6 + 1e-9).contains(&p[2]), "{p:?}");
            }
        }
    }
    assert_eq!(g.ground_z_m, 0.0);
    assert_eq!(g.walkable.len(), 3, "two footprints and the door");
}

#[test]
fn rays_hit_the_walls_and_pass_the_door() {
    let (floor, meshes) = two_room_floor(0.9);
    let world = SimWorld::from_floor(&floor, &meshes, &WorldConfig::default()).unwrap();
    // From the bedroom's middle toward the dividing wall, 1 m up.
    let hit = world
        .cast_ray([2.0, 3.0, 1.0], [1.0, 0.0, 0.0], 10.0)
        .unwrap();
    assert!((hit.distance_m - 1.95).abs() < 1e-3, "{hit:?}");
    assert!(hit.normal[0] < -0.99, "{hit:?}");
    // Through the door the ray reaches the table's box, then nothing stands before the far wall.
    let through = world
        .cast_ray([2.0, 2.2, 0.5], [1.0, 0.0, 0.0], 10.0)
        .unwrap();
    assert!((through.point_m[0] - 5.5).abs() < 1e-3, "{through:?}");
    let high = world
        .cast_ray([2.0, 2.0, 1.0], [1.0, 0.0, 0.0], 10.0)
        .unwrap();
    assert!((high.point_m[0] - 8.0).abs() < 1e-3, "{high:?}");
    // Straight down meets the ground.
    let down = world
        .cast_ray([1.0, 3.0, 1.0], [0.0, 0.0, -1.0], 5.0)
        .unwrap();
    assert!((down.distance_m - 1.0).abs() < 1e-4);
    assert_eq!(world.region_at(1.0, 1.0), Some(0));
    assert_eq!(world.region_at(6.0, 1.0), Some(1));
    assert_eq!(world.region_at(-1.0, 1.0), None);
}

#[test]
fn a_box_sweep_stops_at_the_wall() {
    let (floor, meshes) = two_room_floor(0.9);
    let world = SimWorld::from_floor(&floor, &meshes, &WorldConfig::default()).unwrap();
    let half = [0.55, 0.32, 0.4];
    let d = world
        .cast_box(Pose2::new(1.5, 3.2, 0.0), half, 0.08, [1.0, 0.0], 5.0)
        .unwrap();
    assert!((d - (3.95 - 1.5 - 0.55)).abs() < 0.01, "{d}");
    // Aligned with the door, the box passes into the living room.
    let d = world.cast_box(Pose2::new(3.2, 2.0, 0.0), half, 0.08, [1.0, 0.0], 1.5);
    assert_eq!(d, None);
}

fn vertex(p: [f32; 3]) -> MeshVertex {
    MeshVertex {
        position: p,
        normal: [0.0, 0.0, 1.0],
        texcoord: [0.0, 0.0],
        color: [1, 2, 3],
    }
}

#[test]
fn a_mesh_of_only_bad_faces_is_an_error_naming_the_region() {
    let (floor, mut meshes) = two_room_floor(0.9);
    let bad = RegionMesh {
        vertices: vec![
            vertex([0.0, 0.0, 0.0]),
            vertex([1.0, 0.0, 0.0]),
            vertex([f32::NAN, 0.0, 1.0]),
        ],
        faces: vec![
            // A repeated vertex (zero area), a missing vertex, a NaN coordinate.
            MeshFace {
                vertices: [0, 0, 1],
                material_id: 0,
                segment_id: 0,
                category_id: 1,
            },
            MeshFace {
                vertices: [0, 1, 7],
                material_id: 0,
                segment_id: 0,
                category_id: 1,
            },
            MeshFace {
                vertices: [0, 1, 2],
                material_id: 0,
                segment_id: 0,
                category_id: 1,
            },
        ],
    };
    meshes.insert(1, bad);
    let err = SimWorld::from_floor(&floor, &meshes, &WorldConfig::default()).unwrap_err();
    let text = err.to_string();
    assert!(
        matches!(err, SimError::UnusableMesh { region: 1, .. }),
        "{err:?}"
    );
    assert!(text.contains("region 1") && text.contains("1 with a vertex index out of range"));
    assert!(text.contains("1 with a non-finite coordinate") && text.contains("1 of zero area"));

    let (floor, mut meshes) = two_room_floor(0.9);
    meshes.insert(1, RegionMesh::default());
    let err = SimWorld::from_floor(&floor, &meshes, &WorldConfig::default()).unwrap_err();
    assert!(err.to_string().contains("region 1"), "{err}");
}

#[test]
fn bad_faces_among_good_ones_are_dropped() {
    let (floor, mut meshes) = two_room_floor(0.9);
    let m = meshes.get_mut(&1).unwrap();
    let n = m.vertices.len() as u32;
    m.faces.push(MeshFace {
        vertices: [0, 0, 0],
        material_id: 0,
        segment_id: 0,
        category_id: 1,
    });
    m.faces.push(MeshFace {
        vertices: [0, 1, n + 5],
        material_id: 0,
        segment_id: 0,
        category_id: 1,
    });
    let g = StaticGeometry::from_floor(&floor, &meshes, &WorldConfig::default()).unwrap();
    assert_eq!(g.stats.faces_degenerate, 2);
}

#[test]
fn a_mesh_for_a_region_not_on_the_floor_is_an_error() {
    let (floor, mut meshes) = two_room_floor(0.9);
    let mut m = RegionMesh::default();
    append_box(&mut m, [0.0; 3], [1.0; 3], [9, 9, 9], Mpcat40::Wall);
    meshes.insert(7, m);
    let err = SimWorld::from_floor(&floor, &meshes, &WorldConfig::default()).unwrap_err();
    assert!(
        matches!(err, SimError::UnknownRegion { region: 7, .. }),
        "{err:?}"
    );
}

#[test]
fn bad_configuration_is_an_error() {
    let (floor, meshes) = two_room_floor(0.9);
    let config = WorldConfig {
        band_min_m: 2.0,
        band_max_m: 1.0,
        ..WorldConfig::default()
    };
    let err = SimWorld::from_floor(&floor, &meshes, &config).unwrap_err();
    assert!(err.to_string().contains("band_min_m"), "{err}");
}

/// The bundled wheelchair's URDF.
fn urdf() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/wheelchair.urdf")
}

/// Places the bundled chair in the first room of `two_room_floor`, facing +x.
fn spawn_chair(world: &mut SimWorld) {
    world
        .spawn_wheelchair(
            &urdf(),
            Pose2::new(1.5, 3.0, 0.0),
            &WheelchairConfig::default(),
        )
        .unwrap();
}

/// The chair's poses and the world's collision count over a drive that turns into a wall.
fn drive_trace(mut world: SimWorld) -> (Vec<Pose2>, u64) {
    spawn_chair(&mut world);
    world.set_command(DriveCommand::new(1.0, 0.4)).unwrap();
    let poses = (0..360)
        .map(|_| {
            world.step();
            world.pose().unwrap()
        })
        .collect();
    (poses, world.collisions())
}

#[test]
fn a_rebuilt_world_drives_as_one_built_from_scratch() {
    let (floor, meshes) = two_room_floor(0.9);
    let config = WorldConfig::default();
    let fresh = drive_trace(SimWorld::from_floor(&floor, &meshes, &config).unwrap());
    assert!(fresh.1 >= 1, "the drive should meet a wall");
    let mut kept = SimWorld::from_floor(&floor, &meshes, &config).unwrap();
    assert_eq!(drive_trace(kept.rebuilt()), fresh);
    // A copy is the world as built, whatever the kept world did since.
    kept.spawn_wheelchair(
        &urdf(),
        Pose2::new(6.0, 1.0, 0.0),
        &WheelchairConfig::default(),
    )
    .unwrap();
    kept.run_for(1.0);
    let copy = kept.rebuilt();
    assert_eq!((copy.pose(), copy.steps(), copy.collisions()), (None, 0, 0));
    assert_eq!(drive_trace(copy), fresh);
}

#[test]
fn a_world_restored_from_a_snapshot_steps_on_as_the_world_it_was_taken_from() {
    let (floor, meshes) = two_room_floor(0.9);
    let config = WorldConfig::default();
    let mut world = SimWorld::from_floor(&floor, &meshes, &config).unwrap();
    spawn_chair(&mut world);
    // Commands that change along the drive, so that the rate limiter and the motors carry
    // state across the snapshots; the drive meets a wall.
    let command = |k: usize| {
        DriveCommand::new(
            1.0 - (k / 90) as f64 * 0.3,
            0.4 * ((k / 45) % 3) as f64 - 0.2,
        )
    };
    let state = |w: &SimWorld| {
        (
            w.pose().unwrap(),
            w.odometry().unwrap(),
            w.wheel_velocity().unwrap(),
            w.collisions(),
            w.steps(),
        )
    };
    let mut snapshots = Vec::new();
    let mut states = Vec::new();
    for k in 0..360 {
        if k % 40 == 0 {
            snapshots.push(world.snapshot());
        }
        world.set_command(command(k)).unwrap();
        world.step();
        states.push(state(&world));
    }
    assert!(world.collisions() >= 1, "the drive should meet a wall");
    for snap in &snapshots {
        let mut restored = snap.world();
        let from = snap.steps() as usize;
        for (k, expected) in states.iter().enumerate().skip(from) {
            restored.set_command(command(k)).unwrap();
            restored.step();
            assert_eq!(
                &state(&restored),
                expected,
                "step {k} from the snapshot of step {from}"
            );
        }
    }
}
