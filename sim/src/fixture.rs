//! Small hand-built floors and meshes with known geometry, for tests, benches and examples that
//! must not depend on a dataset on disk: the meshes of [`scenes::fixture`]'s rooms.

use std::collections::BTreeMap;

use scenes::{Floor, MeshFace, MeshVertex, Mpcat40, RegionLabel, RegionMesh, fixture};

/// Appends a quad (four corners, counter-clockwise seen from the side its normal faces) as two
/// triangles.
pub fn append_quad(
    mesh: &mut RegionMesh,
    corners: [[f64; 3]; 4],
    color: [u8; 3],
    category: Mpcat40,
) {
    let e1 = [
        corners[1][0] - corners[0][0],
        corners[1][1] - corners[0][1],
        corners[1][2] - corners[0][2],
    ];
    let e2 = [
        corners[2][0] - corners[0][0],
        corners[2][1] - corners[0][1],
        corners[2][2] - corners[0][2],
    ];
    let n = [
        e1[1] * e2[2] - e1[2] * e2[1],
        e1[2] * e2[0] - e1[0] * e2[2],
        e1[0] * e2[1] - e1[1] * e2[0],
    ];
    let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt().max(1e-12);
    let normal = [
        (n[0] / len) as f32,
        (n[1] / len) as f32,
        (n[2] / len) as f32,
    ];
    let base = mesh.vertices.len() as u32;
    for c in corners {
        mesh.vertices.push(MeshVertex {
            position: [c[0] as f32, c[1] as f32, c[2] as f32],
            normal,
            texcoord: [0.0, 0.0],
            color,
        });
    }
    for tri in [[0, 1, 2], [0, 2, 3]] {
        mesh.faces.push(MeshFace {
            vertices: tri.map(|k| base + k),
            material_id: 0,
            segment_id: -1,
            category_id: category.index() as i32,
        });
    }
}

/// Appends an axis-aligned box (its six faces, normals outward).
pub fn append_box(
    mesh: &mut RegionMesh,
    min: [f64; 3],
    max: [f64; 3],
    color: [u8; 3],
    category: Mpcat40,
) {
    let [x0, y0, z0] = min;
    let [x1, y1, z1] = max;
    let faces = [
        [[x0, y0, z1], [x1, y0, z1], [x1, y1, z1], [x0, y1, z1]],
        [[x0, y0, z0], [x0, y1, z0], [x1, y1, z0], [x1, y0, z0]],
        [[x0, y0, z0], [x1, y0, z0], [x1, y0, z1], [x0, y0, z1]],
        [[x1, y1, z0], [x0, y1, z0], [x0, y1, z1], [x1, y1, z1]],
        [[x0, y1, z0], [x0, y0, z0], [x0, y0, z1], [x0, y1, z1]],
        [[x1, y0, z0], [x1, y1, z0], [x1, y1, z1], [x1, y0, z1]],
    ];
    for f in faces {
        append_quad(mesh, f, color, category);
    }
}

/// The colour of the bed in [`two_room_floor`].
pub const BED_COLOR: [u8; 3] = [200, 40, 40];
/// The colour of the table in [`two_room_floor`].
pub const TABLE_COLOR: [u8; 3] = [40, 160, 40];
/// The colour of the first room's floor in [`two_room_floor`].
pub const BEDROOM_FLOOR_COLOR: [u8; 3] = [150, 110, 70];
/// The colour of the second room's floor in [`two_room_floor`].
pub const LIVING_FLOOR_COLOR: [u8; 3] = [110, 110, 150];
/// The colour of the walls in [`two_room_floor`].
pub const WALL_COLOR: [u8; 3] = [210, 210, 210];
/// The colour of the ceilings in [`two_room_floor`] (never seen from above).
pub const CEILING_COLOR: [u8; 3] = [255, 255, 0];

/// The wall thickness of [`two_room_floor`], metres.
pub const WALL_THICKNESS_M: f64 = 0.1;
/// The wall height of [`two_room_floor`], metres.
pub const WALL_HEIGHT_M: f64 = 2.5;

/// Two rooms side by side on one level, with walls `WALL_THICKNESS_M` thick and
/// `WALL_HEIGHT_M` high and a door of width `door_width_m` (2.1 m high) in the wall between them,
/// centred at y = 2:
///
/// - region 0, a bedroom: footprint x 0 to 3.95, y 0 to 4, with a bed (x 0.5 to 2.5, y 0.5 to 2.0,
///   0.55 m high, [`BED_COLOR`]);
/// - region 1, a living room: footprint x 4.05 to 8, y 0 to 4, with a table (x 5.5 to 6.5, y 1.5
///   to 2.5, 0.75 m high, [`TABLE_COLOR`]).
///
/// The dividing wall (x 3.95 to 4.05) belongs to the bedroom's mesh, the outer walls to each
/// room's; both rooms have a ceiling at the wall height.
pub fn two_room_floor(door_width_m: f64) -> (Floor, BTreeMap<usize, RegionMesh>) {
    let t = WALL_THICKNESS_M;
    let h = WALL_HEIGHT_M;
    let door = [2.0 - 0.5 * door_width_m, 2.0 + 0.5 * door_width_m];
    let door_h = 2.1;

    let mut m0 = RegionMesh::default();
    append_quad(
        &mut m0,
        [
            [0.0, 0.0, 0.0],
            [4.0, 0.0, 0.0],
            [4.0, 4.0, 0.0],
            [0.0, 4.0, 0.0],
        ],
        BEDROOM_FLOOR_COLOR,
        Mpcat40::Floor,
    );
    append_quad(
        &mut m0,
        [[0.0, 0.0, h], [0.0, 4.0, h], [4.0, 4.0, h], [4.0, 0.0, h]],
        CEILING_COLOR,
        Mpcat40::Ceiling,
    );
    // Outer walls of the bedroom: west, south, north.
    append_box(
        &mut m0,
        [-t, -t, 0.0],
        [0.0, 4.0 + t, h],
        WALL_COLOR,
        Mpcat40::Wall,
    );
    append_box(
        &mut m0,
        [0.0, -t, 0.0],
        [4.0 - 0.5 * t, 0.0, h],
        WALL_COLOR,
        Mpcat40::Wall,
    );
    append_box(
        &mut m0,
        [0.0, 4.0, 0.0],
        [4.0 - 0.5 * t, 4.0 + t, h],
        WALL_COLOR,
        Mpcat40::Wall,
    );
    // The dividing wall with its door opening and the lintel above it.
    let wx = [4.0 - 0.5 * t, 4.0 + 0.5 * t];
    append_box(
        &mut m0,
        [wx[0], -t, 0.0],
        [wx[1], door[0], h],
        WALL_COLOR,
        Mpcat40::Wall,
    );
    append_box(
        &mut m0,
        [wx[0], door[1], 0.0],
        [wx[1], 4.0 + t, h],
        WALL_COLOR,
        Mpcat40::Wall,
    );
    append_box(
        &mut m0,
        [wx[0], door[0], door_h],
        [wx[1], door[1], h],
        WALL_COLOR,
        Mpcat40::Wall,
    );
    append_box(
        &mut m0,
        [0.5, 0.5, 0.0],
        [2.5, 2.0, 0.55],
        BED_COLOR,
        Mpcat40::Bed,
    );

    let mut m1 = RegionMesh::default();
    append_quad(
        &mut m1,
        [
            [4.0, 0.0, 0.0],
            [8.0, 0.0, 0.0],
            [8.0, 4.0, 0.0],
            [4.0, 4.0, 0.0],
        ],
        LIVING_FLOOR_COLOR,
        Mpcat40::Floor,
    );
    append_quad(
        &mut m1,
        [[4.0, 0.0, h], [4.0, 4.0, h], [8.0, 4.0, h], [8.0, 0.0, h]],
        CEILING_COLOR,
        Mpcat40::Ceiling,
    );
    append_box(
        &mut m1,
        [8.0, -t, 0.0],
        [8.0 + t, 4.0 + t, h],
        WALL_COLOR,
        Mpcat40::Wall,
    );
    append_box(
        &mut m1,
        [4.0 + 0.5 * t, -t, 0.0],
        [8.0, 0.0, h],
        WALL_COLOR,
        Mpcat40::Wall,
    );
    append_box(
        &mut m1,
        [4.0 + 0.5 * t, 4.0, 0.0],
        [8.0, 4.0 + t, h],
        WALL_COLOR,
        Mpcat40::Wall,
    );
    append_box(
        &mut m1,
        [5.5, 1.5, 0.0],
        [6.5, 2.5, 0.75],
        TABLE_COLOR,
        Mpcat40::Table,
    );

    let floor = fixture::floor(
        "fixture_two_rooms",
        fixture::level([-t, -t, 0.0], [8.0 + t, 4.0 + t, h]),
        vec![
            fixture::rect_region(0, RegionLabel::Bedroom, [0.0, 0.0], [4.0 - 0.5 * t, 4.0], h),
            fixture::rect_region(
                1,
                RegionLabel::LivingRoom,
                [4.0 + 0.5 * t, 0.0],
                [8.0, 4.0],
                h,
            ),
        ],
        vec![fixture::door(
            0,
            [0, 1],
            [wx[0], door[0], 0.0],
            [wx[1], door[1], door_h],
        )],
        vec![
            fixture::box_object(0, 0, Mpcat40::Bed, [0.5, 0.5, 0.0], [2.5, 2.0, 0.55]),
            fixture::box_object(1, 1, Mpcat40::Table, [5.5, 1.5, 0.0], [6.5, 2.5, 0.75]),
        ],
    );
    (floor, BTreeMap::from([(0, m0), (1, m1)]))
}
