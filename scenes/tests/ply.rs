//! Region meshes: binary and ASCII round trips, the Matterport3D layout, polygon fanning, and
//! malformed files as errors.

#![allow(clippy::unwrap_used)]

use std::path::Path;

use scenes::Error;
use scenes::ply::{PlyEncoding, parse_region_mesh, read_region_mesh, write_region_mesh};
use scenes::{MeshFace, MeshVertex, RegionMesh};

fn sample_mesh(n: u32) -> RegionMesh {
    let vertices = (0..n)
        .map(|i| {
            let f = i as f32;
            MeshVertex {
                position: [f * 0.1, -f * 0.37, 1.0 / (f + 1.0)],
                normal: [0.0, (f * 0.01).sin(), 1.0],
                texcoord: [f / n as f32, 1.0 - f / 7.0],
                color: [(i % 256) as u8, (i * 7 % 256) as u8, 255],
            }
        })
        .collect();
    let faces = (0..n.saturating_sub(2))
        .map(|i| MeshFace {
            vertices: [i, i + 1, i + 2],
            material_id: (i % 3) as i32,
            segment_id: if i % 2 == 0 { -1 } else { i as i32 },
            category_id: (i % 42) as i32 - 1,
        })
        .collect();
    RegionMesh { vertices, faces }
}

#[test]
fn binary_and_ascii_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = sample_mesh(500);
    for (enc, name) in [
        (PlyEncoding::BinaryLittleEndian, "b.ply"),
        (PlyEncoding::Ascii, "a.ply"),
    ] {
        let path = dir.path().join(name);
        write_region_mesh(&path, &mesh, enc).unwrap();
        assert_eq!(read_region_mesh(&path).unwrap(), mesh, "{name}");
    }
    let binary = std::fs::read(dir.path().join("b.ply")).unwrap();
    let header_end = binary
        .windows(11)
        .position(|w| w == b"end_header\n")
        .unwrap()
        + 11;
    let header = std::str::from_utf8(&binary[..header_end]).unwrap();
    for line in [
        "format binary_little_endian 1.0",
        "element vertex 500",
        "property float x",
        "property float ty",
        "property uchar red",
        "element face 498",
        "property list uchar int vertex_indices",
        "property int material_id",
        "property int segment_id",
        "property int category_id",
    ] {
        assert!(header.contains(line), "{header}");
    }
    // 11 properties of 4 or 1 bytes per vertex, a count byte, 3 indices and 3 ids per face.
    assert_eq!(
        binary.len() - header_end,
        500 * (8 * 4 + 3) + 498 * (1 + 12 + 12)
    );
}

#[test]
fn empty_mesh_round_trips() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("e.ply");
    write_region_mesh(
        &path,
        &RegionMesh::default(),
        PlyEncoding::BinaryLittleEndian,
    )
    .unwrap();
    assert_eq!(read_region_mesh(&path).unwrap(), RegionMesh::default());
}

const QUAD: &str = "ply
format ascii 1.0
comment a quad, a triangle, an extra property and an extra element
element vertex 5
property float x
property float y
property float z
property float nx
property float ny
property float nz
property float tx
property float ty
property uchar red
property uchar green
property uchar blue
property float quality
element face 2
property list uchar int vertex_indices
property int material_id
property int segment_id
property int category_id
element edge 1
property int vertex1
property int vertex2
end_header
0 0 0 0 0 1 0 0 10 20 30 0.5
1 0 0 0 0 1 1 0 10 20 30 0.5
1 1 0 0 0 1 1 1 10 20 30 0.5
0 1 0 0 0 1 0 1 10 20 30 0.5
2 2 1 0 0 1 0.5 0.5 200 100 0 0.5
4 0 1 2 3 7 4 5
3 1 4 2 8 -1 -1
0 1
";

#[test]
fn polygons_are_fanned_and_extras_ignored() {
    let mesh = parse_region_mesh(QUAD.as_bytes(), Path::new("quad.ply")).unwrap();
    assert_eq!(mesh.vertices.len(), 5);
    assert_eq!(mesh.vertices[4].color, [200, 100, 0]);
    assert_eq!(mesh.vertices[2].texcoord, [1.0, 1.0]);
    let tris: Vec<[u32; 3]> = mesh.faces.iter().map(|f| f.vertices).collect();
    assert_eq!(tris, vec![[0, 1, 2], [0, 2, 3], [1, 4, 2]]);
    assert_eq!(
        (
            mesh.faces[1].material_id,
            mesh.faces[1].segment_id,
            mesh.faces[1].category_id
        ),
        (7, 4, 5)
    );
    assert_eq!(mesh.faces[2].segment_id, -1);
}

#[test]
fn other_scalar_types_are_read() {
    let text = "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\n\
                property double z\nproperty float red\nelement face 1\n\
                property list uchar uint vertex_indices\nproperty short segment_id\nend_header\n\
                0 0 0 1.0\n1 0 0 0.5\n0 1 0 0\n3 0 1 2 9\n";
    let mesh = parse_region_mesh(text.as_bytes(), Path::new("d.ply")).unwrap();
    assert_eq!(mesh.vertices[1].position, [1.0, 0.0, 0.0]);
    assert_eq!(mesh.vertices[0].color[0], 255);
    assert_eq!(mesh.vertices[1].color[0], 128);
    assert_eq!(mesh.faces[0].vertices, [0, 1, 2]);
    assert_eq!(
        (mesh.faces[0].segment_id, mesh.faces[0].material_id),
        (9, -1)
    );
}

fn ply_error(bytes: &[u8]) -> String {
    match parse_region_mesh(bytes, Path::new("bad/region3.ply")) {
        Err(e @ Error::Ply { .. }) => {
            let msg = e.to_string();
            assert!(msg.starts_with("bad/region3.ply: malformed PLY"), "{msg}");
            msg
        }
        other => panic!("expected a PLY error, got {other:?}"),
    }
}

#[test]
fn malformed_files_are_errors() {
    ply_error(b"");
    ply_error(b"hello world\n");
    ply_error(b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n");
    let msg = ply_error(b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n0 0\n");
    assert!(msg.contains("`z`"), "{msg}");
    let msg = ply_error(QUAD.replace("3 1 4 2 8", "3 1 9 2 8").as_bytes());
    assert!(msg.contains("face 1 refers to vertex 9"), "{msg}");
    let msg = ply_error(QUAD.replace("3 1 4 2 8", "2 1 4 8").as_bytes());
    assert!(msg.contains("face 1 has 2 vertices"), "{msg}");
    ply_error(
        QUAD.replace("1 1 0 0 0 1 1 1", "1 x 0 0 0 1 1 1")
            .as_bytes(),
    );
    ply_error(
        QUAD.replace(
            "property list uchar int vertex_indices",
            "property int vertex_indices",
        )
        .as_bytes(),
    );

    // A truncated binary file.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("t.ply");
    write_region_mesh(&path, &sample_mesh(50), PlyEncoding::BinaryLittleEndian).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    for cut in [bytes.len() - 1, bytes.len() - 30, bytes.len() / 2, 40] {
        ply_error(&bytes[..cut]);
    }
}

#[test]
fn lying_counts_fail_fast() {
    // Billions of elements announced in a few bytes: refused before reading.
    let msg = ply_error(b"ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n\0\0\0\0");
    assert!(msg.contains("truncated"), "{msg}");
    let msg = ply_error(b"ply\nformat binary_little_endian 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\nelement nothing 18446744073709551615\nend_header\n");
    assert!(msg.contains("no properties"), "{msg}");
    let msg = ply_error(b"ply\nformat ascii 1.0\nelement vertex 99999999999\nproperty float x\nproperty float y\nproperty float z\nend_header\n1 2 3\n");
    assert!(msg.contains("truncated"), "{msg}");
}

#[test]
fn non_finite_positions_are_errors() {
    let mut mesh = sample_mesh(3);
    mesh.vertices[1].position[2] = f32::NAN;
    let mut bytes = Vec::new();
    scenes::ply::write_region_mesh_to(
        &mut bytes,
        &mesh,
        PlyEncoding::BinaryLittleEndian,
        Path::new("n.ply"),
    )
    .unwrap();
    let msg = ply_error(&bytes);
    assert!(msg.contains("vertex 1"), "{msg}");
}

#[test]
fn writing_a_face_with_a_missing_vertex_is_an_error_and_leaves_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("w.ply");
    let mut mesh = sample_mesh(4);
    mesh.faces[0].vertices[2] = 4;
    let err = write_region_mesh(&path, &mesh, PlyEncoding::Ascii).unwrap_err();
    assert!(matches!(err, Error::Ply { .. }), "{err:?}");
    assert!(!path.exists());
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}
