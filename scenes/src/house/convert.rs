//! Records to the domain model and back.

use super::HouseFile;
use super::records::{
    CategoryRecord, HeaderRecord, LevelRecord, ObjectRecord, PortalRecord, RecordKind,
    RegionRecord, SegmentRecord, SurfaceRecord, VertexRecord, zeros,
};
use super::validate::{IN_MEMORY, Locator, validate, written_line};
use crate::error::Error;
use crate::model::{Aabb, Category, House, Level, Object, OrientedBox, Portal, Region};
use crate::planar::signed_area2;
use crate::taxonomy::{Mpcat40, RegionLabel};

/// The label of the floor surfaces this crate writes; any case is read as a floor.
pub(crate) const FLOOR_LABEL: &str = "floor";

/// Whether an S record's label marks a floor surface.
pub(crate) fn is_floor_label(label: &str) -> bool {
    label.eq_ignore_ascii_case(FLOOR_LABEL)
}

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

/// A record index that [`validate`] has checked to be a non-negative index.
fn checked_index(v: i64) -> usize {
    // `validate` rejects negative references before conversion reads them, so the fallback
    // (which makes every later `get` miss) is never taken.
    usize::try_from(v).unwrap_or(usize::MAX)
}

/// An index as a reference field of the file holds it.
fn reference(i: usize) -> i64 {
    // Indices come from vectors in memory, which cannot hold `i64::MAX` elements.
    i64::try_from(i).unwrap_or(i64::MAX)
}

pub(crate) fn to_house(hf: &HouseFile) -> Result<House, Error> {
    validate(hf, &Locator::in_memory())?;
    to_house_validated(hf)
}

/// [`to_house`] for records [`validate`] has already passed, as every parsed file has: the
/// conversion without running the checks again.
pub(crate) fn to_house_validated(hf: &HouseFile) -> Result<House, Error> {
    let levels = hf
        .levels
        .iter()
        .map(|l| Level {
            index: l.level_index,
            label: l.label.clone(),
            position: l.position,
            bbox: l.bbox,
        })
        .collect();

    // Each region's floor surfaces, and each surface's owning region when it is a floor.
    let mut floor_of_surface: Vec<Option<usize>> = vec![None; hf.surfaces.len()];
    let mut floor_box_z: Vec<Option<f64>> = vec![None; hf.regions.len()];
    for (s, surface) in hf.surfaces.iter().enumerate() {
        if surface.region_index >= 0 && is_floor_label(&surface.label) {
            let r = checked_index(surface.region_index);
            floor_of_surface[s] = Some(r);
            if let Some(z) = floor_box_z.get_mut(r) {
                let zlo = surface.bbox.min[2];
                *z = Some(z.map_or(zlo, |z: f64| z.min(zlo)));
            }
        }
    }
    let mut footprints: Vec<Vec<[f64; 2]>> = vec![Vec::new(); hf.regions.len()];
    let mut floor_vertex_z: Vec<Option<f64>> = vec![None; hf.regions.len()];
    for v in &hf.vertices {
        if v.surface_index < 0 {
            continue;
        }
        let Some(&Some(r)) = floor_of_surface.get(checked_index(v.surface_index)) else {
            continue;
        };
        if let (Some(fp), Some(z)) = (footprints.get_mut(r), floor_vertex_z.get_mut(r)) {
            fp.push([v.position[0], v.position[1]]);
            let vz = v.position[2];
            *z = Some(z.map_or(vz, |z: f64| z.min(vz)));
        }
    }

    let mut regions = Vec::with_capacity(hf.regions.len());
    for (i, (r, mut footprint)) in hf.regions.iter().zip(footprints).enumerate() {
        let label = RegionLabel::from_code(&r.label).ok_or_else(|| Error::UnknownRegionLabel {
            file: IN_MEMORY.into(),
            line: written_line(hf, RecordKind::Region, i),
            region: r.region_index,
            code: r.label.clone(),
        })?;
        if signed_area2(&footprint) < 0.0 {
            footprint.reverse();
        }
        let floor_z = floor_vertex_z[i]
            .or(floor_box_z[i])
            .unwrap_or(r.bbox.min[2]);
        regions.push(Region {
            index: r.region_index,
            level: checked_index(r.level_index),
            label,
            position: r.position,
            bbox: r.bbox,
            height_m: r.height,
            footprint,
            floor_z,
        });
    }

    let portals = hf
        .portals
        .iter()
        .map(|p| Portal {
            index: p.portal_index,
            regions: [
                checked_index(p.region0_index),
                checked_index(p.region1_index),
            ],
            label: p.label.clone(),
            bbox: p.bbox,
        })
        .collect();

    let mut categories = Vec::with_capacity(hf.categories.len());
    for (i, c) in hf.categories.iter().enumerate() {
        let mpcat40 = u32::try_from(c.mpcat40_index)
            .ok()
            .and_then(Mpcat40::from_index)
            .ok_or_else(|| Error::UnknownMpcat40 {
                file: IN_MEMORY.into(),
                line: written_line(hf, RecordKind::Category, i),
                category: c.category_index,
                index: c.mpcat40_index,
            })?;
        categories.push(Category {
            index: c.category_index,
            mapping_index: c.category_mapping_index,
            name: decode_name(&c.category_mapping_name),
            mpcat40,
        });
    }

    let mut objects = Vec::with_capacity(hf.objects.len());
    for (i, o) in hf.objects.iter().enumerate() {
        let category = if o.category_index < 0 {
            None
        } else {
            let c = categories
                .get(checked_index(o.category_index))
                .ok_or_else(|| Error::IndexOutOfRange {
                    file: IN_MEMORY.into(),
                    line: written_line(hf, RecordKind::Object, i),
                    kind: RecordKind::Object,
                    field: "category_index",
                    index: o.category_index,
                    expected: format!("-1 or an index in 0..{}", categories.len()),
                })?;
            Some(c.clone())
        };
        objects.push(Object {
            index: o.object_index,
            region: checked_index(o.region_index),
            category,
            obb: OrientedBox {
                center: o.position,
                axis0: o.axis0,
                axis1: o.axis1,
                radii: o.radii,
            },
        });
    }

    let scan_id = if hf.header.name == "-" {
        String::new()
    } else {
        hf.header.name.clone()
    };
    Ok(House {
        scan_id,
        levels,
        regions,
        portals,
        objects,
        categories,
        region_dir: None,
    })
}

/// The smallest box holding every box given, or a zero box when none is.
fn union(boxes: impl Iterator<Item = Aabb>) -> Aabb {
    boxes.reduce(|a, b| a.union(&b)).unwrap_or(Aabb {
        min: [0.0; 3],
        max: [0.0; 3],
    })
}

pub(crate) fn from_house(house: &House) -> HouseFile {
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
        .map(|l| LevelRecord {
            level_index: l.index,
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
        .map(|r| RegionRecord {
            region_index: r.index,
            level_index: reference(r.level),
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
        .map(|p| PortalRecord {
            portal_index: p.index,
            region0_index: reference(p.regions[0]),
            region1_index: reference(p.regions[1]),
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
            region_index: reference(r.index),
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
        .map(|c| CategoryRecord {
            category_index: c.index,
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
        .map(|o| ObjectRecord {
            object_index: o.index,
            region_index: reference(o.region),
            category_index: o.category.as_ref().map_or(-1, |c| reference(c.index)),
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
                object_index: reference(o.index),
                id: reference(o.index),
                area: 2.0 * (a * b + b * c + a * c),
                position: o.obb.center,
                bbox: o.obb.aabb(),
                trailing: zeros(RecordKind::Segment.trailing_reserved()),
            }
        })
        .collect();

    let mut hf = HouseFile {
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
