//! Load times of the formats: an 80-region floor (`.house` read, parse, conversion, floor
//! construction, and all of it through the dataset) and a region mesh of about 25 MB.

use std::collections::BTreeMap;
use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use scenes::dataset::{Dataset, FloorId, write_scan};
use scenes::house::HouseFile;
use scenes::ply::{PlyEncoding, read_region_mesh, write_region_mesh};
use scenes::{
    Aabb, Category, House, Level, MeshFace, MeshVertex, Mpcat40, Object, OrientedBox, Portal,
    Region, RegionLabel, RegionMesh,
};

const COLS: usize = 10;
const ROWS: usize = 8;
const OBJECTS_PER_REGION: usize = 6;

/// One level of 80 rectangular rooms in a 10 x 8 grid, doors between neighbours, six objects
/// a room.
fn big_floor() -> House {
    let (w, d, h) = (4.0, 3.5, 2.6);
    let categories: Vec<Category> = Mpcat40::ALL
        .iter()
        .take(24)
        .enumerate()
        .map(|(index, &m)| Category {
            index,
            mapping_index: 100 + index as i64,
            name: format!("{} item", m.name()),
            mpcat40: m,
        })
        .collect();
    let mut regions = Vec::new();
    let mut portals = Vec::new();
    let mut objects = Vec::new();
    for row in 0..ROWS {
        for col in 0..COLS {
            let index = row * COLS + col;
            let (x0, y0) = (col as f64 * w, row as f64 * d);
            regions.push(Region {
                index,
                level: 0,
                label: RegionLabel::ALL[index % RegionLabel::ALL.len()],
                position: [x0 + w / 2.0, y0 + d / 2.0, h / 2.0],
                bbox: Aabb {
                    min: [x0, y0, 0.0],
                    max: [x0 + w, y0 + d, h],
                },
                height_m: h,
                footprint: vec![[x0, y0], [x0 + w, y0], [x0 + w, y0 + d], [x0, y0 + d]],
                floor_z: 0.0,
            });
            if col + 1 < COLS {
                portals.push(Portal {
                    index: portals.len(),
                    regions: [index, index + 1],
                    label: "door".into(),
                    bbox: Aabb {
                        min: [x0 + w - 0.05, y0 + 1.2, 0.0],
                        max: [x0 + w + 0.05, y0 + 2.1, 2.0],
                    },
                });
            }
            if row + 1 < ROWS {
                portals.push(Portal {
                    index: portals.len(),
                    regions: [index, index + COLS],
                    label: "door".into(),
                    bbox: Aabb {
                        min: [x0 + 1.5, y0 + d - 0.05, 0.0],
                        max: [x0 + 2.4, y0 + d + 0.05, 2.0],
                    },
                });
            }
            for k in 0..OBJECTS_PER_REGION {
                let i = objects.len();
                let yaw = i as f64 * 0.7;
                objects.push(Object {
                    index: i,
                    region: index,
                    category: categories.get(i % categories.len()).cloned(),
                    obb: OrientedBox {
                        center: [x0 + 0.5 + 0.5 * k as f64, y0 + 1.0, 0.4],
                        axis0: [yaw.cos(), yaw.sin(), 0.0],
                        axis1: [-yaw.sin(), yaw.cos(), 0.0],
                        radii: [0.3, 0.2, 0.4],
                    },
                });
            }
        }
    }
    House {
        scan_id: "bench80".into(),
        levels: vec![Level {
            index: 0,
            label: "-".into(),
            position: [20.0, 14.0, 0.0],
            bbox: Aabb {
                min: [0.0, 0.0, 0.0],
                max: [COLS as f64 * w, ROWS as f64 * d, h],
            },
        }],
        regions,
        portals,
        objects,
        categories,
        region_dir: None,
    }
}

/// A grid mesh of `n x n` vertices and `2 (n-1)^2` triangles.
fn grid_mesh(n: u32) -> RegionMesh {
    let mut vertices = Vec::with_capacity((n * n) as usize);
    for j in 0..n {
        for i in 0..n {
            let (x, y) = (i as f32 * 0.01, j as f32 * 0.01);
            vertices.push(MeshVertex {
                position: [x, y, (x * 3.0).sin() * 0.1],
                normal: [0.0, 0.0, 1.0],
                texcoord: [x, y],
                color: [(i % 256) as u8, (j % 256) as u8, 128],
            });
        }
    }
    let mut faces = Vec::with_capacity((2 * (n - 1) * (n - 1)) as usize);
    for j in 0..n - 1 {
        for i in 0..n - 1 {
            let a = j * n + i;
            let seg = ((i / 50) + (j / 50) * 10) as i32;
            for v in [[a, a + 1, a + n + 1], [a, a + n + 1, a + n]] {
                faces.push(MeshFace {
                    vertices: v,
                    material_id: 0,
                    segment_id: seg,
                    category_id: seg % 42,
                });
            }
        }
    }
    RegionMesh { vertices, faces }
}

fn bench_floor(c: &mut Criterion) {
    let root = tempfile::tempdir().expect("a temporary folder");
    let house = big_floor();
    let scan = write_scan(root.path(), &house, &BTreeMap::new()).expect("the fixture is written");
    let house_path = scan.join("house_segmentations/bench80.house");
    let text = std::fs::read_to_string(&house_path).expect("the fixture reads back");
    let hf = HouseFile::parse(&text, &house_path).expect("the fixture parses");
    let parsed = hf.to_house().expect("the fixture converts");
    assert_eq!(parsed.floor(0).map(|f| f.regions.len()), Some(80));
    eprintln!(
        "fixture: {} bytes, {} regions, {} portals, {} objects",
        text.len(),
        parsed.regions.len(),
        parsed.portals.len(),
        parsed.objects.len()
    );

    let mut g = c.benchmark_group("floor80");
    g.measurement_time(Duration::from_secs(3))
        .warm_up_time(Duration::from_secs(1));
    g.bench_function("parse", |b| {
        b.iter(|| HouseFile::parse(black_box(&text), Path::new("bench80.house")))
    });
    g.bench_function("to_house", |b| b.iter(|| black_box(&hf).to_house()));
    g.bench_function("floor", |b| b.iter(|| black_box(&parsed).floor(0)));
    g.bench_function("read+parse+to_house+floor", |b| {
        b.iter(|| {
            HouseFile::read(black_box(&house_path))
                .and_then(|f| f.to_house())
                .map(|h| h.floor(0))
        })
    });
    let ds = Dataset::open(root.path()).expect("the dataset opens");
    let id = FloorId {
        scan_id: "bench80".into(),
        level: 0,
    };
    g.bench_function("dataset_load_floor", |b| {
        b.iter(|| ds.load_floor(black_box(&id)))
    });
    g.bench_function("write", |b| b.iter(|| black_box(&hf).write()));
    g.finish();
}

fn bench_ply(c: &mut Criterion) {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let path = dir.path().join("region0.ply");
    // 542 x 542 vertices: 294k vertices and 584k faces, about 25 MB in binary.
    let mesh = grid_mesh(542);
    write_region_mesh(&path, &mesh, PlyEncoding::BinaryLittleEndian).expect("the mesh is written");
    let bytes = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
    eprintln!(
        "mesh: {} bytes, {} vertices, {} faces",
        bytes,
        mesh.vertices.len(),
        mesh.faces.len()
    );
    let mut g = c.benchmark_group("ply");
    g.sample_size(10)
        .measurement_time(Duration::from_secs(5))
        .warm_up_time(Duration::from_secs(1));
    g.bench_function("read_binary_mesh", |b| {
        b.iter(|| read_region_mesh(black_box(&path)))
    });
    g.bench_function("write_binary_mesh", |b| {
        b.iter(|| write_region_mesh(black_box(&path), &mesh, PlyEncoding::BinaryLittleEndian))
    });
    g.finish();
}

criterion_group!(benches, bench_floor, bench_ply);
criterion_main!(benches);
