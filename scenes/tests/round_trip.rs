//! Round trips between the domain model, the records and the text: `to_house(from_house(h))
//! == h` and `parse(write(f)) == f`, for a hand-built house and for random ones.

#![allow(clippy::unwrap_used)]

use std::path::Path;

use proptest::prelude::*;
use scenes::house::HouseFile;
use scenes::{
    Aabb, Category, House, Level, Mpcat40, Object, OrientedBox, Portal, Region, RegionLabel,
};

fn rect(x0: f64, y0: f64, w: f64, d: f64) -> Vec<[f64; 2]> {
    vec![[x0, y0], [x0 + w, y0], [x0 + w, y0 + d], [x0, y0 + d]]
}

fn sample_house() -> House {
    let bbox = |x0: f64, x1: f64, z0: f64| Aabb {
        min: [x0, 0.0, z0],
        max: [x1, 4.0, z0 + 2.6],
    };
    let chair = Category {
        index: 0,
        mapping_index: 3,
        name: "office chair".into(),
        mpcat40: Mpcat40::Chair,
    };
    let bed = Category {
        index: 1,
        mapping_index: 11,
        name: "bed".into(),
        mpcat40: Mpcat40::Bed,
    };
    House {
        scan_id: "sample0".into(),
        levels: vec![
            Level {
                index: 0,
                label: "-".into(),
                position: [3.0, 2.0, 0.0],
                bbox: bbox(0.0, 6.0, 0.0),
            },
            Level {
                index: 1,
                label: "attic".into(),
                position: [3.0, 2.0, 3.0],
                bbox: bbox(0.0, 6.0, 3.0),
            },
        ],
        regions: vec![
            Region {
                index: 0,
                level: 0,
                label: RegionLabel::Office,
                position: [1.5, 2.0, 1.3],
                bbox: bbox(0.0, 3.0, 0.0),
                height_m: 2.6,
                footprint: rect(0.0, 0.0, 3.0, 4.0),
                floor_z: 0.0,
            },
            Region {
                index: 1,
                level: 0,
                label: RegionLabel::Bedroom,
                position: [4.5, 2.0, 1.3],
                bbox: bbox(3.0, 6.0, 0.0),
                height_m: 2.6,
                footprint: vec![[3.0, 0.0], [6.0, 0.0], [6.0, 4.0], [4.5, 5.0], [3.0, 4.0]],
                floor_z: 0.02,
            },
            Region {
                index: 2,
                level: 1,
                label: RegionLabel::Junk,
                position: [3.0, 2.0, 4.3],
                bbox: bbox(0.0, 6.0, 3.0),
                height_m: 2.1,
                footprint: vec![],
                floor_z: 3.0,
            },
        ],
        portals: vec![Portal {
            index: 0,
            regions: [0, 1],
            label: "door".into(),
            bbox: Aabb {
                min: [2.95, 1.5, 0.0],
                max: [3.05, 2.4, 2.0],
            },
        }],
        objects: vec![
            Object {
                index: 0,
                region: 0,
                category: Some(chair.clone()),
                obb: OrientedBox {
                    center: [1.0, 1.0, 0.5],
                    axis0: [0.6, 0.8, 0.0],
                    axis1: [-0.8, 0.6, 0.0],
                    radii: [0.3, 0.3, 0.5],
                },
            },
            Object {
                index: 1,
                region: 1,
                category: Some(bed.clone()),
                obb: OrientedBox {
                    center: [5.0, 2.0, 0.3],
                    axis0: [1.0, 0.0, 0.0],
                    axis1: [0.0, 1.0, 0.0],
                    radii: [1.0, 0.8, 0.3],
                },
            },
            Object {
                index: 2,
                region: 2,
                category: None,
                obb: OrientedBox {
                    center: [3.0, 2.0, 3.2],
                    axis0: [1.0, 0.0, 0.0],
                    axis1: [0.0, 1.0, 0.0],
                    radii: [0.2, 0.2, 0.2],
                },
            },
        ],
        categories: vec![chair, bed],
        region_dir: None,
    }
}

#[test]
fn house_to_records_and_back() {
    let house = sample_house();
    let hf = HouseFile::from_house(&house);
    assert_eq!(hf.surfaces.len(), 3);
    assert!(hf.surfaces.iter().all(|s| s.label == "floor"));
    assert_eq!(hf.vertices.len(), 9);
    assert_eq!(hf.categories[0].category_mapping_name, "office#chair");
    assert_eq!(hf.levels[0].num_regions, 2);
    assert_eq!(hf.segments.len(), 3);
    for (k, s) in hf.segments.iter().enumerate() {
        assert_eq!(s.segment_index, k);
        assert_eq!(s.object_index, k as i64);
        assert_eq!(s.id, k as i64);
    }
    assert_eq!(hf.objects[2].category_index, -1);
    // The rotated chair's box: half-extents 0.42 in x and y.
    let b = hf.segments[0].bbox;
    assert!((b.max[0] - b.min[0] - 0.84).abs() < 1e-12, "{b:?}");
    assert_eq!(hf.to_house().unwrap(), house);

    let text = hf.write();
    let parsed = HouseFile::parse(&text, Path::new("sample.house")).unwrap();
    assert_eq!(parsed, hf);
    assert_eq!(parsed.to_house().unwrap(), house);
}

#[test]
fn clockwise_footprints_come_back_counter_clockwise() {
    let mut house = sample_house();
    house.regions[0].footprint.reverse();
    let back = HouseFile::from_house(&house).to_house().unwrap();
    let mut expected = house.regions[0].footprint.clone();
    expected.reverse();
    assert_eq!(back.regions[0].footprint, expected);
    assert_eq!(back.regions[0].area_m2(), house.regions[0].area_m2());
}

prop_compose! {
    fn coord()(v in -1000.0f64..1000.0) -> f64 { v }
}

prop_compose! {
    fn aabb()(a in [coord(), coord(), coord()], s in [0.0f64..50.0, 0.0f64..50.0, 0.0f64..5.0]) -> Aabb {
        Aabb { min: a, max: [a[0] + s[0], a[1] + s[1], a[2] + s[2]] }
    }
}

fn token() -> impl Strategy<Value = String> {
    prop_oneof![Just("-".to_owned()), "[a-z_]{1,8}"]
}

prop_compose! {
    fn region_shape()(
        label in proptest::sample::select(RegionLabel::ALL),
        position in [coord(), coord(), coord()],
        bbox in aabb(),
        height in 0.5f64..5.0,
        corner in [coord(), coord()],
        size in [0.1f64..30.0, 0.1f64..30.0],
        has_floor in proptest::bool::weighted(0.8),
        floor_z in coord(),
    ) -> (RegionLabel, [f64; 3], Aabb, f64, Vec<[f64; 2]>, f64) {
        let fp = if has_floor { rect(corner[0], corner[1], size[0], size[1]) } else { vec![] };
        (label, position, bbox, height, fp, floor_z)
    }
}

fn random_house() -> impl Strategy<Value = House> {
    (
        "[A-Za-z0-9]{1,11}",
        proptest::collection::vec((token(), [coord(), coord(), coord()], aabb()), 1..4),
        proptest::collection::vec(region_shape(), 1..10),
        proptest::collection::vec(
            (
                any::<proptest::sample::Index>(),
                proptest::sample::select(Mpcat40::ALL),
                "[a-z]{1,6}( [a-z]{1,6}){0,2}",
                -5i64..2000,
            ),
            0..6,
        ),
        any::<u64>(),
    )
        .prop_flat_map(|(scan_id, levels, regions, cats, seed)| {
            let n_levels = levels.len();
            let n_regions = regions.len();
            let n_cats = cats.len();
            let levels: Vec<Level> = levels
                .into_iter()
                .enumerate()
                .map(|(index, (label, position, bbox))| Level {
                    index,
                    label,
                    position,
                    bbox,
                })
                .collect();
            let categories: Vec<Category> = cats
                .into_iter()
                .enumerate()
                .map(|(index, (_, mpcat40, name, mapping_index))| Category {
                    index,
                    mapping_index,
                    name,
                    mpcat40,
                })
                .collect();
            let region_levels = proptest::collection::vec(0..n_levels, n_regions);
            let portals =
                proptest::collection::vec((0..n_regions, 0..n_regions, token(), aabb()), 0..8);
            let objects = proptest::collection::vec(
                (
                    0..n_regions,
                    proptest::option::of(0..n_cats.max(1)),
                    [coord(), coord(), coord()],
                    [0.01f64..3.0, 0.01f64..3.0, 0.01f64..3.0],
                    0.0f64..std::f64::consts::TAU,
                ),
                0..12,
            );
            (
                Just(scan_id),
                Just(levels),
                Just(regions),
                Just(categories),
                region_levels,
                portals,
                objects,
                Just(seed),
            )
        })
        .prop_map(
            |(scan_id, levels, regions, categories, region_levels, portals, objects, _)| {
                let regions = regions
                    .into_iter()
                    .zip(region_levels)
                    .enumerate()
                    .map(
                        |(
                            index,
                            ((label, position, bbox, height_m, footprint, floor_z), level),
                        )| {
                            Region {
                                index,
                                level,
                                label,
                                position,
                                bbox,
                                height_m,
                                footprint,
                                floor_z,
                            }
                        },
                    )
                    .collect();
                let portals = portals
                    .into_iter()
                    .enumerate()
                    .map(|(index, (a, b, label, bbox))| Portal {
                        index,
                        regions: [a, b],
                        label,
                        bbox,
                    })
                    .collect();
                let objects = objects
                    .into_iter()
                    .enumerate()
                    .map(|(index, (region, cat, center, radii, yaw))| Object {
                        index,
                        region,
                        category: cat.and_then(|c| categories.get(c).cloned()),
                        obb: OrientedBox {
                            center,
                            axis0: [yaw.cos(), yaw.sin(), 0.0],
                            axis1: [-yaw.sin(), yaw.cos(), 0.0],
                            radii,
                        },
                    })
                    .collect();
                House {
                    scan_id,
                    levels,
                    regions,
                    portals,
                    objects,
                    categories,
                    region_dir: None,
                }
            },
        )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn random_houses_round_trip(house in random_house()) {
        let hf = HouseFile::from_house(&house);
        prop_assert_eq!(&hf.to_house().expect("converts"), &house);
        let parsed = HouseFile::parse(&hf.write(), Path::new("random.house")).expect("converts");
        prop_assert_eq!(&parsed, &hf);
        prop_assert_eq!(&parsed.to_house().expect("converts"), &house);
        for floor in house.floors() {
            let on: Vec<usize> = floor.regions.iter().map(|r| r.index).collect();
            for p in &floor.portals {
                prop_assert!(on.contains(&p.regions[0]) && on.contains(&p.regions[1]));
            }
            for o in &floor.objects {
                prop_assert!(on.contains(&o.region));
            }
        }
    }
}
