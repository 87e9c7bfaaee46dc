//! Hand-built floors for tests, benches and examples that must not depend on a dataset on
//! disk: rectangular rooms on one level, doors between them and box-shaped objects, with
//! geometry known exactly. The meshes that go with them are `sim`'s.

use crate::model::{Aabb, Category, Floor, House, Level, Object, OrientedBox, Portal, Region};
use crate::taxonomy::{Mpcat40, RegionLabel};

/// A rectangular room on level 0 with its floor at z = 0: the footprint `min` to `max`
/// counter-clockwise from `min`, the box from the floor to `height_m`, the position at the
/// box's centre.
pub fn rect_region(
    index: usize,
    label: RegionLabel,
    min: [f64; 2],
    max: [f64; 2],
    height_m: f64,
) -> Region {
    Region {
        index,
        level: 0,
        label,
        position: [
            0.5 * (min[0] + max[0]),
            0.5 * (min[1] + max[1]),
            0.5 * height_m,
        ],
        bbox: Aabb {
            min: [min[0], min[1], 0.0],
            max: [max[0], max[1], height_m],
        },
        height_m,
        footprint: vec![min, [max[0], min[1]], max, [min[0], max[1]]],
        floor_z: 0.0,
    }
}

/// Level 0 spanning the box `min` to `max`, its position at the centre of its plan on its
/// floor (`min`'s z).
pub fn level(min: [f64; 3], max: [f64; 3]) -> Level {
    Level {
        index: 0,
        label: "-".into(),
        position: [0.5 * (min[0] + max[0]), 0.5 * (min[1] + max[1]), min[2]],
        bbox: Aabb { min, max },
    }
}

/// A door joining `regions`, its opening the box `min` to `max`.
pub fn door(index: usize, regions: [usize; 2], min: [f64; 3], max: [f64; 3]) -> Portal {
    Portal {
        index,
        regions,
        label: "door".into(),
        bbox: Aabb { min, max },
    }
}

/// The category of an mpcat40 class as a `.house` file of this crate lists it: indexed by the
/// class's index and named after it.
pub fn category(c: Mpcat40) -> Category {
    Category {
        index: c.index() as usize,
        mapping_index: i64::from(c.index()),
        name: c.name().to_string(),
        mpcat40: c,
    }
}

/// An object of class `class` in `region` filling the axis-aligned box `min` to `max`.
pub fn box_object(
    index: usize,
    region: usize,
    class: Mpcat40,
    min: [f64; 3],
    max: [f64; 3],
) -> Object {
    Object {
        index,
        region,
        category: Some(category(class)),
        obb: OrientedBox {
            center: [
                0.5 * (min[0] + max[0]),
                0.5 * (min[1] + max[1]),
                0.5 * (min[2] + max[2]),
            ],
            axis0: [1.0, 0.0, 0.0],
            axis1: [0.0, 1.0, 0.0],
            radii: [
                0.5 * (max[0] - min[0]),
                0.5 * (max[1] - min[1]),
                0.5 * (max[2] - min[2]),
            ],
        },
    }
}

/// A floor of scan `scan_id` from its level and what lies on it, with no mesh folder (meshes
/// are given alongside).
pub fn floor(
    scan_id: &str,
    level: Level,
    regions: Vec<Region>,
    portals: Vec<Portal>,
    objects: Vec<Object>,
) -> Floor {
    Floor {
        scan_id: scan_id.into(),
        level,
        regions,
        portals,
        objects,
        categories: Vec::new(),
        region_dir: None,
    }
}

/// A one-level house that can be written as a `.house` file: its categories are those of
/// `objects`, numbered in order of first use as the file format requires (the objects' own
/// categories renumbered to match).
pub fn house(
    scan_id: &str,
    level: Level,
    regions: Vec<Region>,
    portals: Vec<Portal>,
    mut objects: Vec<Object>,
) -> House {
    let mut categories: Vec<Category> = Vec::new();
    for o in &mut objects {
        if let Some(c) = &mut o.category {
            let index = match categories.iter().position(|k| k.mpcat40 == c.mpcat40) {
                Some(i) => i,
                None => {
                    categories.push(Category {
                        index: categories.len(),
                        ..c.clone()
                    });
                    categories.len() - 1
                }
            };
            c.index = index;
        }
    }
    House {
        scan_id: scan_id.into(),
        levels: vec![level],
        regions,
        portals,
        objects,
        categories,
        region_dir: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rect_region_is_what_the_floor_model_reads() {
        let r = rect_region(3, RegionLabel::Kitchen, [1.0, 2.0], [4.0, 4.0], 2.5);
        assert!((r.area_m2() - 6.0).abs() < 1e-12);
        assert!(r.contains_xy([2.0, 3.0]) && !r.contains_xy([0.5, 3.0]));
        assert_eq!(r.centroid_xy(), [2.5, 3.0]);
        assert_eq!(r.position, [2.5, 3.0, 1.25]);
        let o = box_object(0, 3, Mpcat40::Table, [1.5, 2.5, 0.0], [2.5, 3.0, 0.75]);
        assert_eq!(o.obb.center, [2.0, 2.75, 0.375]);
        assert_eq!(o.obb.radii, [0.5, 0.25, 0.375]);
        assert_eq!(o.category.map(|c| c.mpcat40), Some(Mpcat40::Table));
        let l = level([-0.1, -0.1, 0.0], [8.1, 4.1, 2.5]);
        let want = [4.0, 2.0, 0.0];
        assert!(
            l.position
                .iter()
                .zip(want)
                .all(|(a, b)| (a - b).abs() < 1e-12),
            "{:?}",
            l.position
        );
    }

    #[test]
    fn a_house_numbers_its_categories_in_file_order() {
        let l = level([0.0, 0.0, 0.0], [4.0, 4.0, 2.5]);
        let r = rect_region(0, RegionLabel::Bedroom, [0.0, 0.0], [4.0, 4.0], 2.5);
        let objects = [Mpcat40::Bed, Mpcat40::Sofa, Mpcat40::Bed]
            .iter()
            .enumerate()
            .map(|(i, &c)| box_object(i, 0, c, [0.0, 0.0, 0.0], [1.0, 1.0, 1.0]))
            .collect();
        let h = house("h", l, vec![r], vec![], objects);
        let names: Vec<(usize, Mpcat40)> =
            h.categories.iter().map(|c| (c.index, c.mpcat40)).collect();
        assert_eq!(names, [(0, Mpcat40::Bed), (1, Mpcat40::Sofa)]);
        let used: Vec<usize> = h
            .objects
            .iter()
            .filter_map(|o| o.category.as_ref().map(|c| c.index))
            .collect();
        assert_eq!(used, [0, 1, 0]);
    }
}
