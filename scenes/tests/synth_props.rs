//! Property tests of generated houses: the invariants the rest of the project relies on,
//! checked on the `House` values and meshes alone (no knowledge of how they were made).

#![allow(clippy::unwrap_used)]

use std::collections::BTreeMap;

use proptest::prelude::*;
use scenes::synth::{SynthConfig, generate_house, generate_scan};
use scenes::{House, Mpcat40, Object, RegionLabel, RegionMesh};

/// The least door width a power wheelchair needs, metres.
const DOOR_MIN_M: f64 = 0.9;
/// The least corridor width, metres.
const CORRIDOR_MIN_M: f64 = 1.2;
/// How far a doorway must be clear to each side of its wall, metres.
const DOORWAY_DEPTH_M: f64 = 0.9;
const EPS: f64 = 1e-6;

fn cross(o: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

fn area(poly: &[[f64; 2]]) -> f64 {
    let n = poly.len();
    (0..n)
        .map(|i| {
            let (a, b) = (poly[i], poly[(i + 1) % n]);
            a[0] * b[1] - b[0] * a[1]
        })
        .sum::<f64>()
        / 2.0
}

fn is_convex_ccw(poly: &[[f64; 2]]) -> bool {
    let n = poly.len();
    n >= 3 && (0..n).all(|i| cross(poly[i], poly[(i + 1) % n], poly[(i + 2) % n]) >= -EPS)
}

/// The part of `subject` inside the convex counter-clockwise polygon `clip`
/// (Sutherland-Hodgman).
fn clip(subject: &[[f64; 2]], clip: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut out = subject.to_vec();
    for i in 0..clip.len() {
        let (a, b) = (clip[i], clip[(i + 1) % clip.len()]);
        let input = std::mem::take(&mut out);
        for j in 0..input.len() {
            let (p, q) = (input[j], input[(j + 1) % input.len()]);
            let (sp, sq) = (cross(a, b, p), cross(a, b, q));
            if sp >= 0.0 {
                out.push(p);
            }
            if (sp >= 0.0) != (sq >= 0.0) {
                let t = sp / (sp - sq);
                out.push([p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])]);
            }
        }
        if out.is_empty() {
            break;
        }
    }
    out
}

fn inside_convex(poly: &[[f64; 2]], p: [f64; 2], tol: f64) -> bool {
    let n = poly.len();
    (0..n).all(|i| {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        let len = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
        cross(a, b, p) / len >= -tol
    })
}

/// The plan-view corners of an object's box.
fn corners(o: &Object) -> [[f64; 2]; 4] {
    let b = &o.obb;
    let c = [b.center[0], b.center[1]];
    let (u, v) = (b.axis0, b.axis1);
    let (r0, r1) = (b.radii[0], b.radii[1]);
    [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)].map(|(s, t)| {
        [
            c[0] + s * r0 * u[0] + t * r1 * v[0],
            c[1] + s * r0 * u[1] + t * r1 * v[1],
        ]
    })
}

/// The plan-view bounding box of an object: `[x0, y0, x1, y1]`.
fn plan_box(o: &Object) -> [f64; 4] {
    let cs = corners(o);
    let xs = cs.map(|c| c[0]);
    let ys = cs.map(|c| c[1]);
    [
        xs.iter().copied().fold(f64::INFINITY, f64::min),
        ys.iter().copied().fold(f64::INFINITY, f64::min),
        xs.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        ys.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    ]
}

fn boxes_overlap(a: [f64; 4], b: [f64; 4], tol: f64) -> bool {
    a[2].min(b[2]) - a[0].max(b[0]) > tol && a[3].min(b[3]) - a[1].max(b[1]) > tol
}

/// Whether an object stands on its region's floor (as opposed to resting on another object
/// or hanging on a wall).
fn on_floor(house: &House, o: &Object) -> bool {
    let floor = house.regions[o.region].floor_z;
    (o.obb.center[2] - o.obb.radii[2] - floor).abs() < 0.01
}

fn check_footprints(house: &House) -> Result<(), TestCaseError> {
    for r in &house.regions {
        prop_assert!(
            is_convex_ccw(&r.footprint),
            "region {} footprint {:?}",
            r.index,
            r.footprint
        );
        prop_assert!(area(&r.footprint) > 1.0, "region {} is tiny", r.index);
    }
    for (i, a) in house.regions.iter().enumerate() {
        for b in house
            .regions
            .iter()
            .skip(i + 1)
            .filter(|b| b.level == a.level)
        {
            let inter = clip(&a.footprint, &b.footprint);
            let overlap = if inter.len() >= 3 {
                area(&inter).abs()
            } else {
                0.0
            };
            prop_assert!(
                overlap < 1e-6,
                "regions {} and {} overlap by {overlap} m2",
                a.index,
                b.index
            );
        }
    }
    Ok(())
}

fn check_levels(house: &House, config: &SynthConfig) -> Result<(), TestCaseError> {
    prop_assert!((1..=3).contains(&house.levels.len()));
    let mut zs = Vec::new();
    for l in &house.levels {
        let n = house.regions.iter().filter(|r| r.level == l.index).count();
        prop_assert!(
            (config.rooms_min..=config.rooms_max).contains(&n),
            "level {} has {n} regions",
            l.index
        );
        let z = house
            .regions
            .iter()
            .find(|r| r.level == l.index)
            .map(|r| r.floor_z);
        zs.push(z.unwrap_or(f64::NAN));
    }
    for w in zs.windows(2) {
        let gap = w[1] - w[0];
        prop_assert!((2.7..=3.4).contains(&gap), "levels {gap} m apart");
    }
    Ok(())
}

fn check_doors_and_corridors(house: &House) -> Result<(), TestCaseError> {
    for p in &house.portals {
        prop_assert!(
            p.width_m() >= DOOR_MIN_M - EPS,
            "portal {} is {} m wide",
            p.index,
            p.width_m()
        );
        let [a, b] = p.regions;
        prop_assert_eq!(house.regions[a].level, house.regions[b].level);
    }
    for r in house
        .regions
        .iter()
        .filter(|r| r.label == RegionLabel::Hallway)
    {
        let s = r.bbox.size();
        prop_assert!(
            s[0].min(s[1]) >= CORRIDOR_MIN_M - EPS,
            "hallway {} is {s:?}",
            r.index
        );
    }
    for floor in house.floors() {
        let graph = floor.door_graph();
        let first = floor.regions[0].index;
        let reached = graph.component(first);
        prop_assert_eq!(
            reached.len(),
            floor.regions.len(),
            "level {} door graph is split",
            floor.level.index
        );
    }
    Ok(())
}

fn check_objects(house: &House) -> Result<(), TestCaseError> {
    prop_assert_eq!(house.categories.len(), 42);
    for (i, c) in house.categories.iter().enumerate() {
        prop_assert_eq!(c.index, i);
        prop_assert_eq!(c.mapping_index, i as i64);
        prop_assert_eq!(c.mpcat40.index() as usize, i);
    }
    for (i, o) in house.objects.iter().enumerate() {
        prop_assert_eq!(o.index, i);
        let cat = o.category.as_ref();
        prop_assert!(cat.is_some_and(|c| !matches!(c.mpcat40, Mpcat40::Void | Mpcat40::Unlabeled)));
        let region = &house.regions[o.region];
        for c in corners(o) {
            prop_assert!(
                inside_convex(&region.footprint, c, 1e-6),
                "object {i} sticks out of region {}",
                region.index
            );
        }
        let top = o.obb.center[2] + o.obb.radii[2];
        prop_assert!(
            top <= region.floor_z + region.height_m + 1e-6,
            "object {i} pierces the ceiling"
        );
    }
    // No object in a doorway: the opening swept 0.9 m into each side of its wall.
    for p in &house.portals {
        let b = p.bbox;
        let along_x = b.max[0] - b.min[0] >= b.max[1] - b.min[1];
        let (cx, cy) = ((b.min[0] + b.max[0]) / 2.0, (b.min[1] + b.max[1]) / 2.0);
        let sweep = if along_x {
            [
                b.min[0],
                cy - DOORWAY_DEPTH_M,
                b.max[0],
                cy + DOORWAY_DEPTH_M,
            ]
        } else {
            [
                cx - DOORWAY_DEPTH_M,
                b.min[1],
                cx + DOORWAY_DEPTH_M,
                b.max[1],
            ]
        };
        for o in house
            .objects
            .iter()
            .filter(|o| p.regions.contains(&o.region))
        {
            prop_assert!(
                !boxes_overlap(plan_box(o), sweep, 1e-6),
                "object {} in doorway {}",
                o.index,
                p.index
            );
        }
    }
    // Objects on the floor do not overlap in plan; objects off the floor do not overlap in 3D.
    let mut by_region: BTreeMap<usize, Vec<&Object>> = BTreeMap::new();
    for o in &house.objects {
        by_region.entry(o.region).or_default().push(o);
    }
    for objs in by_region.values() {
        for (i, a) in objs.iter().enumerate() {
            for b in &objs[i + 1..] {
                let (fa, fb) = (on_floor(house, a), on_floor(house, b));
                if fa != fb {
                    continue;
                }
                let plan = boxes_overlap(plan_box(a), plan_box(b), 0.003);
                let z = (a.obb.center[2] + a.obb.radii[2]).min(b.obb.center[2] + b.obb.radii[2])
                    - (a.obb.center[2] - a.obb.radii[2]).max(b.obb.center[2] - b.obb.radii[2]);
                prop_assert!(
                    !(plan && z > 0.003),
                    "objects {} and {} overlap",
                    a.index,
                    b.index
                );
            }
        }
    }
    Ok(())
}

/// Every region of a floor is reachable from every other by a 0.64 m wide chair: the floor is
/// rasterised at 5 cm (walls 5 cm into each region except door openings, objects standing on
/// the floor), obstacles are grown by the chair's half width and the free cells flood-filled.
fn check_reachable(house: &House) -> Result<(), TestCaseError> {
    const CELL: f64 = 0.05;
    const WALL: f64 = 0.05;
    const HALF_CHAIR: f64 = 0.32;
    for floor in house.floors() {
        let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
        for r in &floor.regions {
            x0 = x0.min(r.bbox.min[0]);
            y0 = y0.min(r.bbox.min[1]);
            x1 = x1.max(r.bbox.max[0]);
            y1 = y1.max(r.bbox.max[1]);
        }
        // Shift the grid off the millimetre coordinates of walls, so that no cell centre lies
        // exactly on the edge of a wall band.
        x0 -= 0.0137;
        y0 -= 0.0163;
        let nx = ((x1 - x0) / CELL).ceil() as usize;
        let ny = ((y1 - y0) / CELL).ceil() as usize;
        let center =
            |i: usize, j: usize| [x0 + (i as f64 + 0.5) * CELL, y0 + (j as f64 + 0.5) * CELL];
        let mut owner = vec![usize::MAX; nx * ny];
        let mut blocked = vec![true; nx * ny];
        for (k, r) in floor.regions.iter().enumerate() {
            let b = r.bbox;
            let (i0, i1) = (
                ((b.min[0] - x0) / CELL) as usize,
                (((b.max[0] - x0) / CELL).ceil() as usize).min(nx),
            );
            let (j0, j1) = (
                ((b.min[1] - y0) / CELL) as usize,
                (((b.max[1] - y0) / CELL).ceil() as usize).min(ny),
            );
            for j in j0..j1 {
                for i in i0..i1 {
                    let c = center(i, j);
                    if inside_convex(&r.footprint, c, 0.0) {
                        owner[j * nx + i] = k;
                        if inside_convex(&r.footprint, c, -WALL) {
                            blocked[j * nx + i] = false;
                        }
                    }
                }
            }
        }
        let mut fill = |b: [f64; 4], value: bool| {
            let (i0, i1) = (
                ((b[0] - x0) / CELL).max(0.0) as usize,
                (((b[2] - x0) / CELL).ceil() as usize).min(nx),
            );
            let (j0, j1) = (
                ((b[1] - y0) / CELL).max(0.0) as usize,
                (((b[3] - y0) / CELL).ceil() as usize).min(ny),
            );
            for j in j0..j1 {
                for i in i0..i1 {
                    let c = center(i, j);
                    if c[0] >= b[0] && c[0] <= b[2] && c[1] >= b[1] && c[1] <= b[3] {
                        blocked[j * nx + i] = value;
                    }
                }
            }
        };
        for p in &floor.portals {
            fill(
                [p.bbox.min[0], p.bbox.min[1], p.bbox.max[0], p.bbox.max[1]],
                false,
            );
        }
        for o in floor.objects.iter().filter(|o| on_floor(house, o)) {
            fill(plan_box(o), true);
        }
        // Grow the obstacles by the chair's half width (a square, which is stricter than the
        // chair's circle of the same width), with a 2D prefix sum of blocked cells.
        let r = (HALF_CHAIR / CELL).round() as usize;
        let mut sum = vec![0u32; (nx + 1) * (ny + 1)];
        for j in 0..ny {
            for i in 0..nx {
                sum[(j + 1) * (nx + 1) + i + 1] = u32::from(blocked[j * nx + i])
                    + sum[j * (nx + 1) + i + 1]
                    + sum[(j + 1) * (nx + 1) + i]
                    - sum[j * (nx + 1) + i];
            }
        }
        let free = |i: usize, j: usize| {
            let (a0, a1) = (i.saturating_sub(r), (i + r + 1).min(nx));
            let (b0, b1) = (j.saturating_sub(r), (j + r + 1).min(ny));
            let s = sum[b1 * (nx + 1) + a1] + sum[b0 * (nx + 1) + a0]
                - sum[b0 * (nx + 1) + a1]
                - sum[b1 * (nx + 1) + a0];
            s == 0 && i >= r && j >= r
        };
        // Start in the middle of a door: pockets behind furniture are not part of the path.
        let start = floor.portals.first().and_then(|p| {
            let c = [
                (p.bbox.min[0] + p.bbox.max[0]) / 2.0,
                (p.bbox.min[1] + p.bbox.max[1]) / 2.0,
            ];
            let (i, j) = (((c[0] - x0) / CELL) as usize, ((c[1] - y0) / CELL) as usize);
            free(i, j).then_some(j * nx + i)
        });
        prop_assert!(
            start.is_some(),
            "the first door of level {} is blocked",
            floor.level.index
        );
        let mut seen = vec![false; nx * ny];
        let mut stack = vec![start.unwrap_or(0)];
        seen[stack[0]] = true;
        while let Some(c) = stack.pop() {
            let (i, j) = (c % nx, c / nx);
            let mut next = Vec::with_capacity(4);
            if i > 0 {
                next.push(c - 1);
            }
            if i + 1 < nx {
                next.push(c + 1);
            }
            if j > 0 {
                next.push(c - nx);
            }
            if j + 1 < ny {
                next.push(c + nx);
            }
            for n in next {
                if !seen[n] && free(n % nx, n / nx) {
                    seen[n] = true;
                    stack.push(n);
                }
            }
        }
        let mut reached = vec![false; floor.regions.len()];
        for c in 0..nx * ny {
            if seen[c] && owner[c] != usize::MAX {
                reached[owner[c]] = true;
            }
        }
        let unreached: Vec<(usize, RegionLabel)> = floor
            .regions
            .iter()
            .zip(&reached)
            .filter(|(_, ok)| !**ok)
            .map(|(r, _)| (r.index, r.label))
            .collect();
        prop_assert!(
            unreached.is_empty(),
            "a wheelchair cannot reach regions {unreached:?} of {} on level {}",
            floor.regions.len(),
            floor.level.index
        );
    }
    Ok(())
}

fn check_meshes(house: &House, meshes: &BTreeMap<usize, RegionMesh>) -> Result<(), TestCaseError> {
    prop_assert_eq!(meshes.len(), house.regions.len());
    for (&k, m) in meshes {
        prop_assert!(
            m.faces.len() <= 6000,
            "region {k} has {} triangles",
            m.faces.len()
        );
        let region_objects: Vec<i32> = house
            .objects
            .iter()
            .filter(|o| o.region == k)
            .map(|o| o.index as i32)
            .collect();
        let mut floor_faces = 0;
        let mut wall_faces = 0;
        for f in &m.faces {
            prop_assert!((0..42).contains(&f.category_id));
            if f.segment_id == -1 {
                prop_assert!(
                    matches!(f.category_id, 1 | 2),
                    "unsegmented face of category {}",
                    f.category_id
                );
            } else {
                prop_assert!(
                    region_objects.contains(&f.segment_id),
                    "face of object {} in region {k}",
                    f.segment_id
                );
                let o = &house.objects[f.segment_id as usize];
                prop_assert_eq!(
                    o.category.as_ref().map(|c| c.index as i32),
                    Some(f.category_id)
                );
            }
            floor_faces += usize::from(f.category_id == 2);
            wall_faces += usize::from(f.category_id == 1);
            let [a, b, c] = f.vertices.map(|i| m.vertices[i as usize]);
            let e1 = [0, 1, 2].map(|i| f64::from(b.position[i] - a.position[i]));
            let e2 = [0, 1, 2].map(|i| f64::from(c.position[i] - a.position[i]));
            let n = [
                e1[1] * e2[2] - e1[2] * e2[1],
                e1[2] * e2[0] - e1[0] * e2[2],
                e1[0] * e2[1] - e1[1] * e2[0],
            ];
            let dot: f64 = (0..3).map(|i| n[i] * f64::from(a.normal[i])).sum();
            prop_assert!(dot > 0.0, "face {f:?} of region {k} winds clockwise");
        }
        prop_assert!(
            floor_faces > 0 && wall_faces > 0,
            "region {k} lacks a floor or walls"
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 4, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn generated_houses_hold_their_invariants(seed in any::<u64>(), index in 0usize..1000) {
        let config = SynthConfig::default();
        let (house, meshes) = generate_house(&config, seed, index)
            .map_err(|e| TestCaseError::fail(e.to_string()))?;
        check_levels(&house, &config)?;
        check_footprints(&house)?;
        check_doors_and_corridors(&house)?;
        check_objects(&house)?;
        check_reachable(&house)?;
        check_meshes(&house, &meshes)?;
    }

    #[test]
    fn small_and_large_floors_hold_their_invariants(seed in any::<u64>(), rooms in prop_oneof![Just(5usize), Just(80usize)]) {
        // Force every level to the end of the range, where plans are hardest.
        let config = SynthConfig { rooms_median: rooms as f64, rooms_log_sd: 0.0, level_weights: vec![1.0], ..SynthConfig::default() };
        let (house, _) = generate_house(&config, seed, 0).map_err(|e| TestCaseError::fail(e.to_string()))?;
        check_levels(&house, &config)?;
        check_footprints(&house)?;
        check_doors_and_corridors(&house)?;
        check_objects(&house)?;
        check_reachable(&house)?;
    }

    #[test]
    fn same_seed_same_house_other_seed_other_house(seed in any::<u64>(), index in 0usize..1000) {
        let config = SynthConfig::default();
        let a = generate_scan(&config, seed, index).map_err(|e| TestCaseError::fail(e.to_string()))?;
        let b = generate_scan(&config, seed, index).map_err(|e| TestCaseError::fail(e.to_string()))?;
        prop_assert_eq!(&a, &b);
        let c = generate_house(&config, seed.wrapping_add(1), index).map_err(|e| TestCaseError::fail(e.to_string()))?;
        prop_assert_ne!(&a.house.regions, &c.0.regions);
        prop_assert_ne!(&a.house.scan_id, &c.0.scan_id);
    }
}

#[test]
fn the_label_mix_has_shared_labels_on_a_floor() {
    // "The bedroom" must be ambiguous: most floors of a dataset have several rooms sharing a
    // label.
    let config = SynthConfig::default();
    let mut floors = 0;
    let mut with_repeats = 0;
    for index in 0..6 {
        let (house, _) =
            generate_house(&config, 7, index).expect("the default configuration plans");
        for floor in house.floors() {
            floors += 1;
            let mut counts: BTreeMap<RegionLabel, usize> = BTreeMap::new();
            for r in &floor.regions {
                *counts.entry(r.label).or_default() += 1;
            }
            let repeated = counts
                .iter()
                .filter(|(l, n)| **n >= 2 && !matches!(l, RegionLabel::Hallway))
                .count();
            with_repeats += usize::from(repeated > 0);
        }
    }
    assert!(
        with_repeats * 10 >= floors * 8,
        "{with_repeats} of {floors} floors repeat a room type"
    );
}

#[test]
fn invalid_configurations_are_refused() {
    let bad = SynthConfig {
        door_width_m: [1.2, 0.9],
        ..SynthConfig::default()
    };
    let err = generate_house(&bad, 0, 0).expect_err("a reversed range is refused");
    assert!(err.to_string().contains("door_width_m"), "{err}");
    let bad = SynthConfig {
        level_weights: vec![],
        ..SynthConfig::default()
    };
    assert!(generate_house(&bad, 0, 0).is_err());
}
