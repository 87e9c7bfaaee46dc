//! Fuzzes the region mesh reader: any bytes give a mesh or an error, never a panic; a mesh read
//! writes and reads back unchanged.

#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use scenes::ply::{PlyEncoding, parse_region_mesh, write_region_mesh_to};

fuzz_target!(|data: &[u8]| {
    let Ok(mesh) = parse_region_mesh(data, Path::new("fuzz.ply")) else {
        return;
    };
    let mut bytes = Vec::new();
    write_region_mesh_to(
        &mut bytes,
        &mesh,
        PlyEncoding::BinaryLittleEndian,
        Path::new("w.ply"),
    )
    .expect("a mesh read writes");
    let again = parse_region_mesh(&bytes, Path::new("w.ply")).expect("a written mesh reads");
    // NaN normals or texture coordinates are kept as read, so compare bit patterns.
    assert_eq!(again.faces, mesh.faces);
    assert_eq!(again.vertices.len(), mesh.vertices.len());
    for (a, b) in again.vertices.iter().zip(&mesh.vertices) {
        assert_eq!(a.position, b.position);
        assert_eq!(a.color, b.color);
        assert_eq!(a.normal.map(f32::to_bits), b.normal.map(f32::to_bits));
        assert_eq!(a.texcoord.map(f32::to_bits), b.texcoord.map(f32::to_bits));
    }
});
