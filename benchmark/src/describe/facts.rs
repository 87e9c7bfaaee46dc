//! What the annotations say about each room of a floor: the input of a describer.

use std::collections::BTreeMap;
use std::path::Path;

use scenes::synth::{Material, SynthAnnotations};
use scenes::{DoorGraph, Floor, Mpcat40, Object, RegionLabel};
use serde::{Deserialize, Serialize};

/// The visual attributes of an object, as words ("green", "wooden", "large").
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct ObjectAttributes {
    /// The colour word, when annotated.
    pub colour: Option<String>,
    /// The material word, when annotated.
    pub material: Option<String>,
    /// The size word, when annotated.
    pub size: Option<String>,
}

/// One object of a room, as a description names it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ObjectFacts {
    /// What it is, in words ("armchair", "chest of drawers").
    pub name: String,
    /// Its attributes (all `None` on real Matterport3D).
    pub attributes: ObjectAttributes,
    /// How much of a top-down view it covers, square metres: its box's extent along its first
    /// two axes, which are horizontal in Matterport3D and the generator.
    pub footprint_m2: f64,
}

/// Everything a description may say about one room.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RoomFacts {
    /// The region index in the `.house` file.
    pub region: usize,
    /// The room type.
    pub label: RegionLabel,
    /// The floor area, square metres.
    pub area_m2: f64,
    /// The room's describable objects, in object index order.
    pub objects: Vec<ObjectFacts>,
    /// The types of the rooms it shares a door with, sorted by region index.
    pub neighbours: Vec<RegionLabel>,
    /// The floor's colour and material words ("light brown", "wood"), when annotated.
    pub floor: ObjectAttributes,
}

impl RoomFacts {
    /// A size word for the room's area: "small" under 8 m2, "spacious" over 25 m2, "large" over
    /// 16 m2, otherwise none (a medium room is not worth a word).
    pub fn size_word(&self) -> Option<&'static str> {
        if self.area_m2 <= 0.0 {
            None
        } else if self.area_m2 < 8.0 {
            Some("small")
        } else if self.area_m2 > 25.0 {
            Some("spacious")
        } else if self.area_m2 > 16.0 {
            Some("large")
        } else {
            None
        }
    }
}

/// An error reading an annotation sidecar.
#[derive(Debug, thiserror::Error)]
pub enum AnnotationError {
    /// The sidecar exists but could not be read or parsed.
    #[error(transparent)]
    Synth(#[from] scenes::synth::SynthError),
}

/// What a scan's sidecar `synth_annotations.json` says about its objects and rooms.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Annotations {
    /// For each object index, the object's name ("nightstand") and attributes.
    pub objects: BTreeMap<usize, (Option<String>, ObjectAttributes)>,
    /// For each region index, its floor's colour and material.
    pub floors: BTreeMap<usize, ObjectAttributes>,
}

/// The adjective a description uses for a material ("wooden"), or `None` for materials that
/// are not worth a word on an object.
fn material_word(m: Material) -> Option<&'static str> {
    match m {
        Material::Wood => Some("wooden"),
        Material::Paint | Material::Plant | Material::Paper => None,
        Material::Tile => Some("tiled"),
        Material::Carpet => Some("carpeted"),
        other => Some(other.name()),
    }
}

impl Annotations {
    /// The file name of the sidecar inside a scan folder.
    pub const FILE_NAME: &'static str = scenes::synth::annotations::ANNOTATIONS_FILE;

    /// The description-relevant part of a generator sidecar.
    pub fn from_synth(a: &SynthAnnotations) -> Annotations {
        let objects = a
            .objects
            .iter()
            .map(|o| {
                // A medium size says nothing; bed sizes (twin ... king) and small or large do.
                let size = Some(o.size_class.clone()).filter(|s| !s.is_empty() && s != "medium");
                let attributes = ObjectAttributes {
                    colour: Some(o.color.clone()).filter(|c| !c.is_empty()),
                    material: material_word(o.material).map(str::to_string),
                    size,
                };
                (
                    o.object_index,
                    (Some(o.name.clone()).filter(|n| !n.is_empty()), attributes),
                )
            })
            .collect();
        let floors = a
            .regions
            .iter()
            .map(|r| {
                let attributes = ObjectAttributes {
                    colour: Some(r.floor_color.clone()).filter(|c| !c.is_empty()),
                    material: Some(r.floor_material.name().to_string()),
                    size: None,
                };
                (r.region_index, attributes)
            })
            .collect();
        Annotations { objects, floors }
    }

    /// Reads the sidecar of a scan folder, or `Ok(None)` when the scan has none (real
    /// Matterport3D).
    pub fn read_scan(scan_dir: &Path) -> Result<Option<Annotations>, AnnotationError> {
        if !SynthAnnotations::path(scan_dir).is_file() {
            return Ok(None);
        }
        let a = SynthAnnotations::read(scan_dir)?;
        Ok(Some(Annotations::from_synth(&a)))
    }
}

/// Categories that are part of the building or too generic to name in a description.
fn describable(c: Mpcat40) -> bool {
    use Mpcat40::*;
    !matches!(
        c,
        Void | Wall
            | Floor
            | Ceiling
            | Door
            | Window
            | Column
            | Beam
            | Railing
            | Stairs
            | Objects
            | Misc
            | Unlabeled
            | Lighting
            | Blinds
            | Curtain
            | BoardPanel
    )
}

/// The object's name from its category: the raw name in words, lowercase.
fn category_words(o: &Object) -> Option<String> {
    let c = o.category.as_ref()?;
    if !describable(c.mpcat40) {
        return None;
    }
    let name = c.name.trim().replace(['_', '#'], " ").to_lowercase();
    let name = if name.is_empty() {
        c.mpcat40.name().replace('_', " ")
    } else {
        name
    };
    Some(match name.as_str() {
        "tv monitor" => "tv".to_string(),
        "gym equipment" => "exercise machine".to_string(),
        _ => name,
    })
}

/// The area of a polygon, square metres (shoelace formula).
fn polygon_area(points: &[[f64; 2]]) -> f64 {
    let n = points.len();
    if n < 3 {
        return 0.0;
    }
    let twice: f64 = (0..n)
        .map(|i| {
            let a = points[i];
            let b = points[(i + 1) % n];
            a[0] * b[1] - b[0] * a[1]
        })
        .sum();
    twice.abs() / 2.0
}

/// The facts of every room of a floor, in region order, from its annotations: object categories
/// from the `.house` file, attributes from the sidecar when given, neighbours from the door
/// graph.
pub fn floor_facts(
    floor: &Floor,
    doors: &DoorGraph,
    annotations: Option<&Annotations>,
) -> Vec<RoomFacts> {
    let label_of: BTreeMap<usize, RegionLabel> =
        floor.regions.iter().map(|r| (r.index, r.label)).collect();
    floor
        .regions
        .iter()
        .map(|r| {
            let mut objs: Vec<&Object> = floor
                .objects
                .iter()
                .filter(|o| o.region == r.index)
                .collect();
            objs.sort_by_key(|o| o.index);
            let objects = objs
                .into_iter()
                .filter_map(|o| {
                    let base = category_words(o)?;
                    let (name, attributes) = match annotations.and_then(|a| a.objects.get(&o.index))
                    {
                        Some((name, attrs)) => (name.clone().unwrap_or(base), attrs.clone()),
                        None => (base, ObjectAttributes::default()),
                    };
                    Some(ObjectFacts {
                        name: name.replace('_', " "),
                        attributes,
                        footprint_m2: 4.0 * o.obb.radii[0] * o.obb.radii[1],
                    })
                })
                .collect();
            let area = polygon_area(&r.footprint);
            let area_m2 = if area > 0.0 {
                area
            } else {
                (r.bbox.max[0] - r.bbox.min[0]).max(0.0) * (r.bbox.max[1] - r.bbox.min[1]).max(0.0)
            };
            let mut neighbour_regions: Vec<usize> = doors
                .neighbours
                .get(&r.index)
                .map(|v| v.iter().map(|&(n, _)| n).collect())
                .unwrap_or_default();
            neighbour_regions.sort_unstable();
            neighbour_regions.dedup();
            let neighbours = neighbour_regions
                .into_iter()
                .filter(|&n| n != r.index)
                .filter_map(|n| label_of.get(&n).copied())
                .collect();
            let floor = annotations
                .and_then(|a| a.floors.get(&r.index).cloned())
                .unwrap_or_default();
            RoomFacts {
                region: r.index,
                label: r.label,
                area_m2,
                objects,
                neighbours,
                floor,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sidecar_attributes_become_words() {
        let text = r#"{"format": "swpc-synth-annotations", "version": 1, "scan_id": "s", "seed": 0, "index": 0,
          "regions": [{"region_index": 0, "level": 0, "label": "b", "floor_material": "wood",
                       "floor_color": "light brown", "wall_color": "white"}],
          "objects": [{"object_index": 0, "region_index": 0, "category": "chair", "name": "armchair",
                       "color": "green", "color_rgb": [0, 200, 0], "material": "fabric",
                       "secondary_color": "brown", "secondary_material": "wood", "size_class": "medium"},
                      {"object_index": 1, "region_index": 0, "category": "bed", "name": "bed",
                       "color": "navy blue", "color_rgb": [36, 50, 100], "material": "wood",
                       "secondary_color": "brown", "secondary_material": "wood", "size_class": "queen"}]}"#;
        let synth: SynthAnnotations = serde_json::from_str(text).expect("valid sidecar");
        let a = Annotations::from_synth(&synth);
        let (name, attrs) = &a.objects[&0];
        assert_eq!(name.as_deref(), Some("armchair"));
        assert_eq!(attrs.colour.as_deref(), Some("green"));
        assert_eq!(attrs.material.as_deref(), Some("fabric"));
        assert_eq!(attrs.size, None, "medium says nothing");
        assert_eq!(a.objects[&1].1.material.as_deref(), Some("wooden"));
        assert_eq!(a.objects[&1].1.size.as_deref(), Some("queen"));
        assert_eq!(a.floors[&0].colour.as_deref(), Some("light brown"));
        let dir = tempfile::tempdir().expect("tempdir");
        assert_eq!(
            Annotations::read_scan(dir.path()).expect("no sidecar is fine"),
            None
        );
        std::fs::write(dir.path().join(Annotations::FILE_NAME), "{").expect("write");
        let err = Annotations::read_scan(dir.path()).expect_err("bad JSON");
        assert!(err.to_string().contains("synth_annotations.json"), "{err}");
    }

    #[test]
    fn area_and_size_words() {
        assert!(
            (polygon_area(&[[0.0, 0.0], [4.0, 0.0], [4.0, 3.0], [0.0, 3.0]]) - 12.0).abs() < 1e-9
        );
        let mut r = RoomFacts {
            region: 0,
            label: RegionLabel::Kitchen,
            area_m2: 5.0,
            objects: vec![],
            neighbours: vec![],
            floor: ObjectAttributes::default(),
        };
        assert_eq!(r.size_word(), Some("small"));
        r.area_m2 = 30.0;
        assert_eq!(r.size_word(), Some("spacious"));
    }
}
