//! Region meshes in Matterport3D's PLY layout (`region_segmentations/region<k>.ply`), read and
//! written with `ply-rs-bw`.
//!
//! The layout: `element vertex` with `float x y z nx ny nz tx ty` and `uchar red green blue`;
//! `element face` with `list uchar int vertex_indices` and `int material_id segment_id
//! category_id`. Reading is tolerant of other scalar types, other element orders, extra
//! properties and extra elements, and of a missing normal, texture coordinate, colour or id
//! property (read as zero, or -1 for ids); it needs `x y z` and `vertex_indices`. Polygons with
//! more than three vertices are fanned into triangles. Anything malformed is an
//! [`Error::Ply`] naming the file; the header's counts are checked against the file's size
//! before any payload is read, so a lying header cannot make the reader allocate or loop
//! without bound.

use std::io::Write;
use std::path::Path;

use ply_rs_bw::parser::{Parser, Reader};
use ply_rs_bw::ply::{
    Addable, BeginList, ElementDef, Encoding, Header, Property, PropertyAccess,
    PropertyAccessResult, PropertyDef, PropertyType, ScalarType,
};
use ply_rs_bw::writer::Writer;

use crate::error::Error;
use crate::mesh::{MeshFace, MeshVertex, RegionMesh};

/// How a PLY file's payload is encoded.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PlyEncoding {
    /// `binary_little_endian 1.0`, as Matterport3D ships its meshes.
    #[default]
    BinaryLittleEndian,
    /// `ascii 1.0`, for reading by eye.
    Ascii,
}

/// The file name of region `k`'s mesh: `region<k>.ply`.
pub fn region_mesh_file_name(region: usize) -> String {
    format!("region{region}.ply")
}

/// Reads a region mesh.
///
/// # Errors
///
/// [`Error::Io`] when the file cannot be read, [`Error::Ply`] when it is malformed.
pub fn read_region_mesh(path: impl AsRef<Path>) -> Result<RegionMesh, Error> {
    let path = path.as_ref();
    // Only a regular file is read: a FIFO would block the read forever.
    let bytes = atomicio::read(path).map_err(|e| Error::io(path, e.into_io()))?;
    parse_region_mesh(&bytes, path)
}

/// Parses the bytes of a region mesh PLY file; `path` names it in errors.
///
/// # Errors
///
/// [`Error::Ply`] when the bytes are not a well-formed PLY file with the properties of a region
/// mesh, or when a face refers to a vertex that does not exist.
pub fn parse_region_mesh(bytes: &[u8], path: &Path) -> Result<RegionMesh, Error> {
    let bad = |message: String| Error::Ply {
        path: path.to_path_buf(),
        message,
    };
    let mut reader = Reader::new(bytes);
    let header = Parser::<Skip>::new()
        .read_header(&mut reader)
        .map_err(|e| bad(format!("header: {e}")))?;

    let vertex_def = header
        .elements
        .get("vertex")
        .ok_or_else(|| bad("no `element vertex` in the header".to_owned()))?;
    for name in ["x", "y", "z"] {
        require_scalar(vertex_def, name).map_err(&bad)?;
    }
    if let Some(face_def) = header.elements.get("face") {
        let has_list = |n: &str| {
            face_def
                .properties
                .get(n)
                .is_some_and(|p| matches!(p.data_type, PropertyType::List(..)))
        };
        if !has_list("vertex_indices") && !has_list("vertex_index") {
            return Err(bad(
                "`element face` has no list property `vertex_indices`".to_owned()
            ));
        }
    }
    check_sizes(&header, reader.get_ref().len()).map_err(&bad)?;

    let mut vertices: Vec<VertexIn> = Vec::new();
    let mut faces: Vec<FaceIn> = Vec::new();
    for (name, def) in &header.elements {
        let element_error =
            |e: ply_rs_bw::parser::ParseError| bad(format!("element `{name}`: {e}"));
        match name.as_str() {
            "vertex" => {
                vertices = Parser::<VertexIn>::new()
                    .read_payload_for_element(&mut reader, def, &header)
                    .map_err(element_error)?;
            }
            "face" => {
                faces = Parser::<FaceIn>::new()
                    .read_payload_for_element(&mut reader, def, &header)
                    .map_err(element_error)?;
            }
            _ => {
                Parser::<Skip>::new()
                    .read_payload_for_element(&mut reader, def, &header)
                    .map_err(element_error)?;
            }
        }
    }

    let mut mesh = RegionMesh {
        vertices: Vec::with_capacity(vertices.len()),
        faces: Vec::with_capacity(faces.len()),
    };
    for (i, v) in vertices.into_iter().enumerate() {
        if !v.0.position.iter().all(|c| c.is_finite()) {
            return Err(bad(format!(
                "vertex {i} has a non-finite position {:?}",
                v.0.position
            )));
        }
        mesh.vertices.push(v.0);
    }
    let n_vertices = mesh.vertices.len();
    for (i, f) in faces.iter().enumerate() {
        let ids = f.indices();
        if ids.len() < 3 {
            return Err(bad(format!(
                "face {i} has {} vertices (expected at least 3)",
                ids.len()
            )));
        }
        let index = |k: usize| -> Result<u32, Error> {
            let v = ids[k];
            match u32::try_from(v) {
                Ok(u) if (u as usize) < n_vertices => Ok(u),
                _ => Err(bad(format!(
                    "face {i} refers to vertex {v}, but the mesh has {n_vertices} vertices"
                ))),
            }
        };
        let first = index(0)?;
        for k in 1..ids.len() - 1 {
            mesh.faces.push(MeshFace {
                vertices: [first, index(k)?, index(k + 1)?],
                material_id: f.material_id,
                segment_id: f.segment_id,
                category_id: f.category_id,
            });
        }
    }
    Ok(mesh)
}

/// Checks that `def` has a scalar property `name`.
fn require_scalar(def: &ElementDef, name: &str) -> Result<(), String> {
    match def.properties.get(name) {
        Some(PropertyDef {
            data_type: PropertyType::Scalar(_),
            ..
        }) => Ok(()),
        Some(_) => Err(format!(
            "property `{name}` of `element {}` is a list (expected a number)",
            def.name
        )),
        None => Err(format!("`element {}` has no property `{name}`", def.name)),
    }
}

fn scalar_size(t: &ScalarType) -> usize {
    match t {
        ScalarType::Char | ScalarType::UChar => 1,
        ScalarType::Short | ScalarType::UShort => 2,
        ScalarType::Int | ScalarType::UInt | ScalarType::Float => 4,
        ScalarType::Double => 8,
    }
}

/// Checks the header's element counts against the bytes after the header. Each element takes
/// at least its smallest encoding: every value at least one byte and its separator in ASCII,
/// its fixed-size part in binary, and a face's vertex list at least the three indices a face
/// needs (faces of fewer are refused anyway). So a header cannot make the reader hold many
/// more elements than the file's bytes could encode: a file of empty faces, one byte each, would
/// otherwise be read into tens of bytes a face.
fn check_sizes(header: &Header, payload_bytes: usize) -> Result<(), String> {
    let mut needed: usize = 0;
    for (name, def) in &header.elements {
        if def.count > 0 && def.properties.is_empty() {
            return Err(format!(
                "`element {name}` declares {} elements but no properties",
                def.count
            ));
        }
        // Items a list must hold at least: a face's vertex indices, three.
        let least_items = |prop: &str| {
            if name == "face" && is_index_list(prop) {
                3
            } else {
                0
            }
        };
        let min_size: usize = match header.encoding {
            Encoding::Ascii => def
                .properties
                .iter()
                .map(|(prop, p)| match &p.data_type {
                    PropertyType::Scalar(_) => 2,
                    PropertyType::List(..) => 2 * (1 + least_items(prop)),
                })
                .sum(),
            Encoding::BinaryLittleEndian | Encoding::BinaryBigEndian => def
                .properties
                .iter()
                .map(|(prop, p)| match &p.data_type {
                    PropertyType::Scalar(t) => scalar_size(t),
                    PropertyType::List(count, item) => {
                        scalar_size(count) + least_items(prop) * scalar_size(item)
                    }
                })
                .sum(),
        };
        needed = def
            .count
            .checked_mul(min_size)
            .and_then(|n| needed.checked_add(n))
            .unwrap_or(usize::MAX);
        if needed > payload_bytes {
            return Err(format!(
                "the header declares more data than the file holds (up to `element {name}` at \
                 least {needed} bytes, {payload_bytes} after the header): the file is truncated"
            ));
        }
    }
    Ok(())
}

/// An element whose properties are all ignored.
struct Skip;

impl PropertyAccess for Skip {
    fn new() -> Self {
        Skip
    }
}

/// A vertex being read.
struct VertexIn(MeshVertex);

fn color_u8(p: &Property) -> Option<u8> {
    match p {
        Property::Float(v) => Some((v.clamp(0.0, 1.0) * 255.0).round() as u8),
        Property::Double(v) => Some((v.clamp(0.0, 1.0) * 255.0).round() as u8),
        Property::Char(v) => Some(u8::try_from(*v).unwrap_or(0)),
        Property::UChar(v) => Some(*v),
        Property::Short(v) => Some(u8::try_from((*v).clamp(0, 255)).unwrap_or(u8::MAX)),
        Property::UShort(v) => Some(u8::try_from(*v).unwrap_or(u8::MAX)),
        Property::Int(v) => Some(u8::try_from((*v).clamp(0, 255)).unwrap_or(u8::MAX)),
        Property::UInt(v) => Some(u8::try_from(*v).unwrap_or(u8::MAX)),
        _ => None,
    }
}

impl VertexIn {
    fn slot(&mut self, name: &str) -> Option<&mut f32> {
        let v = &mut self.0;
        Some(match name {
            "x" => &mut v.position[0],
            "y" => &mut v.position[1],
            "z" => &mut v.position[2],
            "nx" => &mut v.normal[0],
            "ny" => &mut v.normal[1],
            "nz" => &mut v.normal[2],
            "tx" | "u" | "s" | "texture_u" => &mut v.texcoord[0],
            "ty" | "v" | "t" | "texture_v" => &mut v.texcoord[1],
            _ => return None,
        })
    }

    fn color_slot(&mut self, name: &str) -> Option<&mut u8> {
        let c = &mut self.0.color;
        Some(match name {
            "red" | "r" => &mut c[0],
            "green" | "g" => &mut c[1],
            "blue" | "b" => &mut c[2],
            _ => return None,
        })
    }
}

impl PropertyAccess for VertexIn {
    fn new() -> Self {
        VertexIn(MeshVertex {
            position: [0.0; 3],
            normal: [0.0; 3],
            texcoord: [0.0; 2],
            color: [0; 3],
        })
    }

    fn set_float(&mut self, name: &str, value: f32) -> PropertyAccessResult {
        if let Some(s) = self.slot(name) {
            *s = value;
            PropertyAccessResult::Set
        } else {
            self.set_property(name, Property::Float(value))
        }
    }

    fn set_uchar(&mut self, name: &str, value: u8) -> PropertyAccessResult {
        if let Some(s) = self.color_slot(name) {
            *s = value;
            PropertyAccessResult::Set
        } else {
            self.set_property(name, Property::UChar(value))
        }
    }

    fn set_property(&mut self, name: &str, property: Property) -> PropertyAccessResult {
        if let Some(s) = self.color_slot(name) {
            return match color_u8(&property) {
                Some(c) => {
                    *s = c;
                    PropertyAccessResult::Set
                }
                None => PropertyAccessResult::UnsupportedType,
            };
        }
        if let Some(s) = self.slot(name) {
            return match property.to_f32_lossy() {
                Some(v) => {
                    *s = v;
                    PropertyAccessResult::Set
                }
                None => PropertyAccessResult::UnsupportedType,
            };
        }
        PropertyAccessResult::Ignored
    }
}

/// A face being read: its polygon and ids.
struct FaceIn {
    indices_int: Vec<i32>,
    indices_other: Vec<i64>,
    material_id: i32,
    segment_id: i32,
    category_id: i32,
}

impl FaceIn {
    fn indices(&self) -> Vec<i64> {
        if self.indices_other.is_empty() {
            self.indices_int.iter().map(|&i| i64::from(i)).collect()
        } else {
            self.indices_other.clone()
        }
    }

    fn id_slot(&mut self, name: &str) -> Option<&mut i32> {
        Some(match name {
            "material_id" => &mut self.material_id,
            "segment_id" => &mut self.segment_id,
            "category_id" => &mut self.category_id,
            _ => return None,
        })
    }
}

fn is_index_list(name: &str) -> bool {
    name == "vertex_indices" || name == "vertex_index"
}

impl PropertyAccess for FaceIn {
    fn new() -> Self {
        FaceIn {
            indices_int: Vec::new(),
            indices_other: Vec::new(),
            material_id: -1,
            segment_id: -1,
            category_id: -1,
        }
    }

    fn begin_list_int(&mut self, name: &str, _len: usize) -> BeginList<'_, i32> {
        if is_index_list(name) {
            BeginList::Fill(&mut self.indices_int)
        } else {
            BeginList::UseSetter
        }
    }

    fn set_int(&mut self, name: &str, value: i32) -> PropertyAccessResult {
        if let Some(s) = self.id_slot(name) {
            *s = value;
            PropertyAccessResult::Set
        } else {
            PropertyAccessResult::Ignored
        }
    }

    fn set_property(&mut self, name: &str, property: Property) -> PropertyAccessResult {
        if is_index_list(name) {
            let list: Option<Vec<i64>> = match property {
                Property::ListChar(v) => Some(v.into_iter().map(i64::from).collect()),
                Property::ListUChar(v) => Some(v.into_iter().map(i64::from).collect()),
                Property::ListShort(v) => Some(v.into_iter().map(i64::from).collect()),
                Property::ListUShort(v) => Some(v.into_iter().map(i64::from).collect()),
                Property::ListInt(v) => Some(v.into_iter().map(i64::from).collect()),
                Property::ListUInt(v) => Some(v.into_iter().map(i64::from).collect()),
                _ => None,
            };
            return match list {
                Some(l) => {
                    self.indices_other = l;
                    PropertyAccessResult::Set
                }
                None => PropertyAccessResult::UnsupportedType,
            };
        }
        if let Some(s) = self.id_slot(name) {
            let v: Option<i64> = match property {
                Property::Char(v) => Some(v.into()),
                Property::UChar(v) => Some(v.into()),
                Property::Short(v) => Some(v.into()),
                Property::UShort(v) => Some(v.into()),
                Property::Int(v) => Some(v.into()),
                Property::UInt(v) => Some(v.into()),
                _ => None,
            };
            return match v.and_then(|v| i32::try_from(v).ok()) {
                Some(v) => {
                    *s = v;
                    PropertyAccessResult::Set
                }
                None => PropertyAccessResult::UnsupportedType,
            };
        }
        PropertyAccessResult::Ignored
    }
}

/// A vertex being written.
struct VertexOut(MeshVertex);

impl PropertyAccess for VertexOut {
    fn new() -> Self {
        VertexOut(VertexIn::new().0)
    }

    fn get_float(&self, name: &str) -> Option<f32> {
        let v = &self.0;
        Some(match name {
            "x" => v.position[0],
            "y" => v.position[1],
            "z" => v.position[2],
            "nx" => v.normal[0],
            "ny" => v.normal[1],
            "nz" => v.normal[2],
            "tx" => v.texcoord[0],
            "ty" => v.texcoord[1],
            _ => return None,
        })
    }

    fn get_uchar(&self, name: &str) -> Option<u8> {
        let c = &self.0.color;
        Some(match name {
            "red" => c[0],
            "green" => c[1],
            "blue" => c[2],
            _ => return None,
        })
    }
}

/// A face being written.
struct FaceOut {
    indices: [i32; 3],
    ids: [i32; 3],
}

impl PropertyAccess for FaceOut {
    fn new() -> Self {
        FaceOut {
            indices: [0; 3],
            ids: [-1; 3],
        }
    }

    fn get_list_int(&self, name: &str) -> Option<&[i32]> {
        is_index_list(name).then_some(&self.indices[..])
    }

    fn get_int(&self, name: &str) -> Option<i32> {
        Some(match name {
            "material_id" => self.ids[0],
            "segment_id" => self.ids[1],
            "category_id" => self.ids[2],
            _ => return None,
        })
    }
}

/// The header of the Matterport3D region mesh layout.
fn mesh_header(encoding: PlyEncoding, n_vertices: usize, n_faces: usize) -> Header {
    let mut header = Header::new();
    header.encoding = match encoding {
        PlyEncoding::BinaryLittleEndian => Encoding::BinaryLittleEndian,
        PlyEncoding::Ascii => Encoding::Ascii,
    };
    header
        .comments
        .push("Matterport3D region mesh layout".to_owned());
    let scalar = |t| PropertyType::Scalar(t);
    let mut vertex = ElementDef::new("vertex".to_owned());
    vertex.count = n_vertices;
    for name in ["x", "y", "z", "nx", "ny", "nz", "tx", "ty"] {
        vertex
            .properties
            .add(PropertyDef::new(name.to_owned(), scalar(ScalarType::Float)));
    }
    for name in ["red", "green", "blue"] {
        vertex
            .properties
            .add(PropertyDef::new(name.to_owned(), scalar(ScalarType::UChar)));
    }
    let mut face = ElementDef::new("face".to_owned());
    face.count = n_faces;
    face.properties.add(PropertyDef::new(
        "vertex_indices".to_owned(),
        PropertyType::List(ScalarType::UChar, ScalarType::Int),
    ));
    for name in ["material_id", "segment_id", "category_id"] {
        face.properties
            .add(PropertyDef::new(name.to_owned(), scalar(ScalarType::Int)));
    }
    header.elements.add(vertex);
    header.elements.add(face);
    header
}

/// Writes a region mesh in the Matterport3D layout to `out`.
///
/// # Errors
///
/// [`Error::Ply`] (naming `path`) when a face refers to a vertex that does not exist, and
/// [`Error::Io`] when writing fails.
pub fn write_region_mesh_to(
    out: &mut dyn Write,
    mesh: &RegionMesh,
    encoding: PlyEncoding,
    path: &Path,
) -> Result<(), Error> {
    let n = mesh.vertices.len();
    let mut faces = Vec::with_capacity(mesh.faces.len());
    for (i, f) in mesh.faces.iter().enumerate() {
        let mut indices = [0i32; 3];
        for (o, &v) in indices.iter_mut().zip(&f.vertices) {
            *o = match i32::try_from(v) {
                Ok(x) if (v as usize) < n => x,
                _ => {
                    return Err(Error::Ply {
                        path: path.to_path_buf(),
                        message: format!(
                            "face {i} refers to vertex {v}, but the mesh has {n} vertices"
                        ),
                    });
                }
            };
        }
        faces.push(FaceOut {
            indices,
            ids: [f.material_id, f.segment_id, f.category_id],
        });
    }
    let vertices: Vec<VertexOut> = mesh.vertices.iter().map(|&v| VertexOut(v)).collect();
    let header = mesh_header(encoding, vertices.len(), faces.len());
    let io = |e: std::io::Error| Error::io(path, e);
    let mut out = out;
    Writer::<Skip>::new()
        .write_header(&mut out, &header)
        .map_err(io)?;
    let (Some(vdef), Some(fdef)) = (header.elements.get("vertex"), header.elements.get("face"))
    else {
        // `mesh_header` adds both elements just above.
        return Err(Error::Ply {
            path: path.to_path_buf(),
            message: "internal: the mesh header lacks its elements".to_owned(),
        });
    };
    Writer::<VertexOut>::new()
        .write_payload_of_element(&mut out, &vertices, vdef, &header)
        .map_err(io)?;
    Writer::<FaceOut>::new()
        .write_payload_of_element(&mut out, &faces, fdef, &header)
        .map_err(io)?;
    Ok(())
}

/// Writes a region mesh in the Matterport3D layout to `path`, atomically (a temporary file
/// beside it, then renamed).
///
/// # Errors
///
/// [`Error::Ply`] when a face refers to a vertex that does not exist, [`Error::Io`] when the
/// file cannot be written.
pub fn write_region_mesh(
    path: impl AsRef<Path>,
    mesh: &RegionMesh,
    encoding: PlyEncoding,
) -> Result<(), Error> {
    let path = path.as_ref();
    // Encode into memory first, so that a mesh error leaves no file behind and the temporary
    // file only ever receives complete content.
    let mut bytes = Vec::new();
    write_region_mesh_to(&mut bytes, mesh, encoding, path)?;
    crate::fsutil::write_atomic(path, &bytes)
}
