//! Records to the domain model and back.
//!
//! Reading follows the official reader (niessner/Matterport, `mpview/mp.cpp`) and the loaders
//! used on the released files (smartscenes/sstk's `HouseLoader.js`, habitat-sim's
//! `Mp3dSemanticScene.cpp`) where the documentation is silent or the files differ from it; every
//! record it leaves out or value it fills in gives a warning. The rules, and the readers they
//! come from, are listed in `docs/matterport3d.md`.

use std::collections::BTreeMap;

use super::read::quote;
use super::records::{
    CategoryRecord, HeaderRecord, LevelRecord, ObjectRecord, PortalRecord, RecordKind,
    RegionRecord, SegmentRecord, SurfaceRecord, VertexRecord, zeros,
};
use super::validate::{Locator, validate};
use super::{HouseFile, VERSION_1_1};
use crate::error::Error;
use crate::model::{Aabb, Category, House, Level, Object, OrientedBox, Portal, Region};
use crate::planar::signed_area2;
use crate::taxonomy::{Mpcat40, RegionLabel};
use crate::warning::{Loaded, WarningKind};

/// The label of the floor surfaces this crate writes.
pub(crate) const FLOOR_LABEL: &str = "floor";

/// A category name as the file writes it (`#` for a space) turned into text.
pub(crate) fn decode_name(raw: &str) -> String {
    raw.replace('#', " ")
}

/// A text as the file writes it: one token, `#` for whitespace, `-` when empty.
pub(crate) fn encode_name(text: &str) -> String {
    if text.is_empty() {
        return "-".to_owned();
    }
    text.chars()
        .map(|c| if c.is_whitespace() { '#' } else { c })
        .collect()
}

/// A record index that [`validate`] has checked to be -1 or an index in range: `None` for -1.
fn checked_index(v: i64) -> Option<usize> {
    usize::try_from(v).ok()
}

/// An index as a reference field of the file holds it.
fn reference(i: usize) -> i64 {
    // Indices come from vectors in memory, which cannot hold `i64::MAX` elements.
    i64::try_from(i).unwrap_or(i64::MAX)
}

/// The labels that mark a floor surface, in any case: `F` in the released files (as
/// smartscenes/sstk's `HouseLoader.js` reads them) and `floor`, which this crate writes.
const FLOOR_LABELS: [&str; 2] = ["F", FLOOR_LABEL];

/// The smallest z component of a normal that faces up: the official reader takes a region's
/// floor to be a surface whose normal has z >= 0.9 (`MPRegion::FloorPolygon`).
const UP_NORMAL_Z: f64 = 0.9;

/// How a surface is read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum SurfaceRole {
    /// Labelled a floor.
    Floor,
    /// Not labelled a floor, but facing up: a floor, with a warning.
    FloorByNormal,
    /// Neither: left out, with a warning.
    Other,
}

fn surface_role(s: &SurfaceRecord) -> SurfaceRole {
    if FLOOR_LABELS.iter().any(|l| s.label.eq_ignore_ascii_case(l)) {
        SurfaceRole::Floor
    } else if s.normal[2] >= UP_NORMAL_Z {
        SurfaceRole::FloorByNormal
    } else {
        SurfaceRole::Other
    }
}

/// Whether a box is empty: a low corner above the high one on some axis, as the official
/// writer writes the box of something that holds nothing.
fn is_empty_box(b: &Aabb) -> bool {
    (0..3).any(|k| b.min[k] > b.max[k])
}

/// A portal's six numbers as a box: the official reader reads them as the two ends of a span,
/// so either end may hold the larger coordinate.
fn span_box(b: &Aabb) -> Aabb {
    Aabb {
        min: std::array::from_fn(|k| b.min[k].min(b.max[k])),
        max: std::array::from_fn(|k| b.min[k].max(b.max[k])),
    }
}

pub(crate) fn to_house(hf: &HouseFile) -> Result<Loaded<House>, Error> {
    let loc = Locator::in_memory();
    let mut warnings = validate(hf, &loc)?;
    let mut house = convert(hf, &loc);
    warnings.append(&mut house.warnings);
    warnings.sort_by_key(|w| w.line);
    Ok(Loaded::new(house.value, warnings))
}

/// The domain model of records that [`validate`] has passed, as every parsed file has, with
/// the warnings of what it leaves out or fills in (in the order it meets them); `loc` names
/// their lines.
pub(crate) fn convert(hf: &HouseFile, loc: &Locator<'_>) -> Loaded<House> {
    use RecordKind as K;
    let mut warnings = Vec::new();
    let mut warn = |kind: RecordKind, ordinal: usize, what: WarningKind| {
        warnings.push(loc.warning(hf, kind, ordinal, what));
    };

    // Regions on no level are on no floor: they, and what lies in them, are left out.
    let kept_region: Vec<bool> = hf.regions.iter().map(|r| r.level_index >= 0).collect();
    let is_kept = |r: usize| kept_region.get(r).copied().unwrap_or(false);

    // Each region's floor surfaces, and which surfaces are floors.
    let mut floors_of: Vec<Vec<usize>> = vec![Vec::new(); hf.regions.len()];
    let mut is_floor = vec![false; hf.surfaces.len()];
    for (s, surface) in hf.surfaces.iter().enumerate() {
        let Some(r) = checked_index(surface.region_index) else {
            warn(K::Surface, s, WarningKind::SurfaceInNoRegion { surface: s });
            continue;
        };
        if !is_kept(r) {
            continue;
        }
        match surface_role(surface) {
            SurfaceRole::Floor => {}
            SurfaceRole::FloorByNormal => warn(
                K::Surface,
                s,
                WarningKind::FloorByNormal {
                    surface: s,
                    label: surface.label.clone(),
                },
            ),
            SurfaceRole::Other => {
                warn(
                    K::Surface,
                    s,
                    WarningKind::SurfaceNotFloor {
                        surface: s,
                        label: surface.label.clone(),
                        normal_z: surface.normal[2],
                    },
                );
                continue;
            }
        }
        if let (Some(list), Some(f)) = (floors_of.get_mut(r), is_floor.get_mut(s)) {
            list.push(s);
            *f = true;
        }
    }
    // Each floor surface's polygon, its vertices in file order.
    let mut polygon: Vec<Vec<[f64; 3]>> = vec![Vec::new(); hf.surfaces.len()];
    for (v, vertex) in hf.vertices.iter().enumerate() {
        let Some(s) = checked_index(vertex.surface_index) else {
            warn(K::Vertex, v, WarningKind::VertexInNoSurface { vertex: v });
            continue;
        };
        if is_floor.get(s).copied().unwrap_or(false)
            && let Some(p) = polygon.get_mut(s)
        {
            p.push(vertex.position);
        }
    }

    let levels: Vec<Level> = hf
        .levels
        .iter()
        .enumerate()
        .map(|(i, l)| Level {
            index: i,
            label: l.label.clone(),
            position: l.position,
            bbox: l.bbox,
        })
        .collect();

    let mut regions = Vec::with_capacity(hf.regions.len());
    for (i, r) in hf.regions.iter().enumerate() {
        let Some(level) = checked_index(r.level_index) else {
            continue;
        };
        let label = RegionLabel::from_code(&r.label).unwrap_or_else(|| {
            warn(
                K::Region,
                i,
                WarningKind::UnknownRegionLabel {
                    region: i,
                    code: quote(&r.label),
                },
            );
            RegionLabel::NoLabel
        });

        // The region's floor polygons (three vertices or more), the largest first among equals
        // in file order.
        let mut candidates: Vec<(usize, f64)> = Vec::new();
        for &s in floors_of.get(i).map(Vec::as_slice).unwrap_or_default() {
            let poly = polygon.get(s).map(Vec::as_slice).unwrap_or_default();
            if poly.len() < 3 {
                warn(
                    K::Surface,
                    s,
                    WarningKind::FloorTooFewVertices {
                        surface: s,
                        region: i,
                        vertices: poly.len(),
                    },
                );
                continue;
            }
            let xy: Vec<[f64; 2]> = poly.iter().map(|p| [p[0], p[1]]).collect();
            candidates.push((s, 0.5 * signed_area2(&xy).abs()));
        }
        let chosen = candidates
            .iter()
            .copied()
            .reduce(|best, c| if c.1 > best.1 { c } else { best });
        let mut footprint: Vec<[f64; 2]> = Vec::new();
        let floor_z = match chosen {
            Some((s, area)) => {
                if candidates.len() > 1 {
                    warn(
                        K::Region,
                        i,
                        WarningKind::SeveralFloors {
                            region: i,
                            kept: (s, area),
                            left_out: candidates.iter().copied().filter(|c| c.0 != s).collect(),
                        },
                    );
                }
                let poly = polygon.get(s).map(Vec::as_slice).unwrap_or_default();
                footprint = poly.iter().map(|p| [p[0], p[1]]).collect();
                if signed_area2(&footprint) < 0.0 {
                    footprint.reverse();
                }
                poly.iter().map(|p| p[2]).fold(f64::INFINITY, f64::min)
            }
            None => {
                warn(K::Region, i, WarningKind::NoFloor { region: i });
                let floors = floors_of.get(i).map(Vec::as_slice).unwrap_or_default();
                let vertex_z = floors
                    .iter()
                    .flat_map(|&s| polygon.get(s).map(Vec::as_slice).unwrap_or_default())
                    .map(|p| p[2])
                    .reduce(f64::min);
                let box_z = floors
                    .iter()
                    .filter_map(|&s| hf.surfaces.get(s))
                    .map(|s| s.bbox.min[2])
                    .reduce(f64::min);
                vertex_z.or(box_z).unwrap_or(r.bbox.min[2])
            }
        };

        let height_m = if r.height > 0.0 {
            r.height
        } else {
            // The official reader fills a height that is not positive from the house's box
            // (`MPHouse::ReadAsciiFile`); sstk measures a region from its floor to its box's top.
            let own = r.bbox.max[2] - floor_z;
            let used = if own > 0.0 {
                own
            } else {
                hf.header.bbox.max[2] - floor_z
            };
            warn(
                K::Region,
                i,
                WarningKind::HeightFilled {
                    region: i,
                    found: r.height,
                    used,
                },
            );
            used
        };

        regions.push(Region {
            index: i,
            level,
            label,
            position: r.position,
            bbox: r.bbox,
            height_m,
            footprint,
            floor_z,
        });
    }

    // What lies in a region left out goes with it; the counts go in its warning.
    let mut left_with: Vec<(usize, usize)> = vec![(0, 0); hf.regions.len()];

    let mut portals = Vec::with_capacity(hf.portals.len());
    for (i, p) in hf.portals.iter().enumerate() {
        let (Some(a), Some(b)) = (
            checked_index(p.region0_index),
            checked_index(p.region1_index),
        ) else {
            warn(
                K::Portal,
                i,
                WarningKind::PortalOutsideRegions {
                    portal: i,
                    regions: [p.region0_index, p.region1_index],
                },
            );
            continue;
        };
        let dropped: Vec<usize> = [a, b].into_iter().filter(|&r| !is_kept(r)).collect();
        if !dropped.is_empty() {
            for r in dropped {
                if let Some(c) = left_with.get_mut(r) {
                    c.1 += 1;
                }
            }
            continue;
        }
        portals.push(Portal {
            index: i,
            regions: [a, b],
            label: p.label.clone(),
            bbox: span_box(&p.bbox),
        });
    }

    let mut categories = Vec::with_capacity(hf.categories.len());
    for (i, c) in hf.categories.iter().enumerate() {
        let named = Mpcat40::from_name(&c.mpcat40_name)
            .or_else(|| Mpcat40::from_name(&decode_name(&c.mpcat40_name)));
        let mpcat40 = match u32::try_from(c.mpcat40_index)
            .ok()
            .and_then(Mpcat40::from_index)
        {
            Some(m) => {
                if named != Some(m) && c.mpcat40_name != "-" {
                    warn(
                        K::Category,
                        i,
                        WarningKind::Mpcat40NameMismatch {
                            category: i,
                            index: c.mpcat40_index,
                            name: quote(&c.mpcat40_name),
                            expected: m.name(),
                        },
                    );
                }
                m
            }
            None => {
                let used = named.unwrap_or(Mpcat40::Unlabeled);
                warn(
                    K::Category,
                    i,
                    WarningKind::UnknownMpcat40 {
                        category: i,
                        index: c.mpcat40_index,
                        name: quote(&c.mpcat40_name),
                        used: used.name(),
                    },
                );
                used
            }
        };
        // `-` is the file's null, as the official reader reads it.
        let name = if c.category_mapping_name == "-" {
            String::new()
        } else {
            decode_name(&c.category_mapping_name)
        };
        categories.push(Category {
            index: i,
            mapping_index: c.category_mapping_index,
            name,
            mpcat40,
        });
    }

    let mut objects = Vec::with_capacity(hf.objects.len());
    for (i, o) in hf.objects.iter().enumerate() {
        let Some(region) = checked_index(o.region_index) else {
            warn(K::Object, i, WarningKind::ObjectInNoRegion { object: i });
            continue;
        };
        if !is_kept(region) {
            if let Some(c) = left_with.get_mut(region) {
                c.0 += 1;
            }
            continue;
        }
        let category = checked_index(o.category_index).and_then(|c| categories.get(c).cloned());
        objects.push(Object {
            index: i,
            region,
            category,
            obb: OrientedBox {
                center: o.position,
                axis0: o.axis0,
                axis1: o.axis1,
                radii: o.radii,
            },
        });
    }

    for (i, &kept) in kept_region.iter().enumerate() {
        if !kept {
            let (objects, portals) = left_with.get(i).copied().unwrap_or_default();
            warn(
                K::Region,
                i,
                WarningKind::RegionOnNoLevel {
                    region: i,
                    objects,
                    portals,
                },
            );
        }
    }

    // A level of several rooms with no door between them has no door graph.
    for i in 0..levels.len() {
        let on_level = regions.iter().filter(|r| r.level == i).count();
        let doors = portals
            .iter()
            .filter(|p| {
                p.regions.iter().all(|&r| {
                    regions
                        .iter()
                        .any(|region| region.index == r && region.level == i)
                })
            })
            .count();
        if on_level >= 2 && doors == 0 {
            warn(
                K::Level,
                i,
                WarningKind::NoPortals {
                    level: i,
                    regions: on_level,
                },
            );
        }
    }

    // A level's empty box is filled in from its regions' boxes.
    let mut levels = levels;
    for (i, level) in levels.iter_mut().enumerate() {
        if !is_empty_box(&level.bbox) {
            continue;
        }
        let filled = regions
            .iter()
            .filter(|r| r.level == i && !is_empty_box(&r.bbox))
            .map(|r| r.bbox)
            .reduce(|a, b| a.union(&b));
        if let Some(b) = filled {
            level.bbox = b;
        }
        warn(
            K::Level,
            i,
            WarningKind::EmptyLevelBox {
                level: i,
                filled: filled.is_some(),
            },
        );
    }

    let scan_id = if hf.header.name == "-" {
        String::new()
    } else {
        hf.header.name.clone()
    };
    Loaded::new(
        House {
            scan_id,
            levels,
            regions,
            portals,
            objects,
            categories,
            region_dir: None,
        },
        warnings,
    )
}

/// The smallest box holding every box given, or a zero box when none is.
fn union(boxes: impl Iterator<Item = Aabb>) -> Aabb {
    boxes.reduce(|a, b| a.union(&b)).unwrap_or(Aabb {
        min: [0.0; 3],
        max: [0.0; 3],
    })
}

/// For each index a list's items hold, the item's position in the list.
fn positions(indices: impl Iterator<Item = usize>) -> BTreeMap<usize, usize> {
    let mut out = BTreeMap::new();
    for (position, index) in indices.enumerate() {
        out.entry(index).or_insert(position);
    }
    out
}

/// The reference a file holds for the item with index `index`: its position, or the index
/// itself when no item has it.
fn position_of(map: &BTreeMap<usize, usize>, index: usize) -> i64 {
    reference(map.get(&index).copied().unwrap_or(index))
}

pub(crate) fn from_house(house: &House) -> HouseFile {
    // The file refers to records by their positions; a house's indices are its own (a region
    // left out on reading keeps the numbers of the others), so each is renumbered.
    let level_at = positions(house.levels.iter().map(|l| l.index));
    let region_at = positions(house.regions.iter().map(|r| r.index));
    let category_at = positions(house.categories.iter().map(|c| c.index));
    let object_at = positions(house.objects.iter().map(|o| o.index));
    let header = HeaderRecord {
        name: encode_name(&house.scan_id),
        label: "-".to_owned(),
        num_images: 0,
        num_panoramas: 0,
        num_vertices: 0,
        num_surfaces: 0,
        num_segments: 0,
        num_objects: 0,
        num_categories: 0,
        num_regions: 0,
        num_portals: 0,
        num_levels: 0,
        reserved: std::array::from_fn(|_| "0".to_owned()),
        bbox: union(
            house
                .levels
                .iter()
                .map(|l| l.bbox)
                .chain(house.regions.iter().map(|r| r.bbox)),
        ),
        trailing: zeros(RecordKind::Header.trailing_reserved()),
    };

    let levels = house
        .levels
        .iter()
        .enumerate()
        .map(|(i, l)| LevelRecord {
            level_index: i,
            num_regions: house.regions.iter().filter(|r| r.level == l.index).count(),
            label: encode_name(&l.label),
            position: l.position,
            bbox: l.bbox,
            trailing: zeros(RecordKind::Level.trailing_reserved()),
        })
        .collect();

    let regions = house
        .regions
        .iter()
        .enumerate()
        .map(|(i, r)| RegionRecord {
            region_index: i,
            level_index: position_of(&level_at, r.level),
            reserved: std::array::from_fn(|_| "0".to_owned()),
            label: r.label.code().to_owned(),
            position: r.position,
            bbox: r.bbox,
            height: r.height_m,
            trailing: zeros(RecordKind::Region.trailing_reserved()),
        })
        .collect();

    let portals = house
        .portals
        .iter()
        .enumerate()
        .map(|(i, p)| PortalRecord {
            portal_index: i,
            region0_index: position_of(&region_at, p.regions[0]),
            region1_index: position_of(&region_at, p.regions[1]),
            label: encode_name(&p.label),
            bbox: p.bbox,
            trailing: zeros(RecordKind::Portal.trailing_reserved()),
        })
        .collect();

    let mut surfaces = Vec::with_capacity(house.regions.len());
    let mut vertices = Vec::new();
    for (s, r) in house.regions.iter().enumerate() {
        let z = r.floor_z;
        let (min, max, centre) = if r.footprint.is_empty() {
            let c = [r.position[0], r.position[1], z];
            (c, c, c)
        } else {
            let lo = |k: usize| {
                r.footprint
                    .iter()
                    .map(|p| p[k])
                    .fold(f64::INFINITY, f64::min)
            };
            let hi = |k: usize| {
                r.footprint
                    .iter()
                    .map(|p| p[k])
                    .fold(f64::NEG_INFINITY, f64::max)
            };
            let n = r.footprint.len() as f64;
            let cx = r.footprint.iter().map(|p| p[0]).sum::<f64>() / n;
            let cy = r.footprint.iter().map(|p| p[1]).sum::<f64>() / n;
            ([lo(0), lo(1), z], [hi(0), hi(1), z], [cx, cy, z])
        };
        surfaces.push(SurfaceRecord {
            surface_index: s,
            region_index: reference(s),
            reserved: "0".to_owned(),
            label: FLOOR_LABEL.to_owned(),
            position: centre,
            normal: [0.0, 0.0, 1.0],
            bbox: Aabb { min, max },
            trailing: zeros(RecordKind::Surface.trailing_reserved()),
        });
        for p in &r.footprint {
            vertices.push(VertexRecord {
                vertex_index: vertices.len(),
                surface_index: reference(s),
                label: "-".to_owned(),
                position: [p[0], p[1], z],
                normal: [0.0, 0.0, 1.0],
                trailing: zeros(RecordKind::Vertex.trailing_reserved()),
            });
        }
    }

    let categories = house
        .categories
        .iter()
        .enumerate()
        .map(|(i, c)| CategoryRecord {
            category_index: i,
            category_mapping_index: c.mapping_index,
            category_mapping_name: encode_name(&c.name),
            mpcat40_index: i64::from(c.mpcat40.index()),
            mpcat40_name: c.mpcat40.name().to_owned(),
            trailing: zeros(RecordKind::Category.trailing_reserved()),
        })
        .collect();

    let objects = house
        .objects
        .iter()
        .enumerate()
        .map(|(i, o)| ObjectRecord {
            object_index: i,
            region_index: position_of(&region_at, o.region),
            category_index: o
                .category
                .as_ref()
                .map_or(-1, |c| position_of(&category_at, c.index)),
            position: o.obb.center,
            axis0: o.obb.axis0,
            axis1: o.obb.axis1,
            radii: o.obb.radii,
            trailing: zeros(RecordKind::Object.trailing_reserved()),
        })
        .collect();

    let segments = house
        .objects
        .iter()
        .enumerate()
        .map(|(k, o)| {
            let [a, b, c] = o.obb.radii.map(|r| 2.0 * r.abs());
            SegmentRecord {
                segment_index: k,
                object_index: position_of(&object_at, o.index),
                id: reference(o.index),
                area: 2.0 * (a * b + b * c + a * c),
                position: o.obb.center,
                bbox: o.obb.aabb(),
                trailing: zeros(RecordKind::Segment.trailing_reserved()),
            }
        })
        .collect();

    let mut hf = HouseFile {
        version: VERSION_1_1.to_owned(),
        header,
        levels,
        regions,
        portals,
        surfaces,
        vertices,
        panoramas: Vec::new(),
        images: Vec::new(),
        categories,
        objects,
        segments,
    };
    hf.sync_counts();
    hf
}
