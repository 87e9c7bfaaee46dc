//! Geometry and floor construction on the domain model: a house's floors, a floor's door
//! graph and region meshes, region areas and containment, door widths, box corners.

use std::collections::{BTreeMap, BTreeSet};

use crate::error::Error;
use crate::mesh::RegionMesh;
use crate::model::{Aabb, DoorGraph, Floor, House, OrientedBox, Portal, Region};
use crate::planar::signed_area2;

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

impl Aabb {
    /// The box's size along x, y and z, metres.
    pub fn size(&self) -> [f64; 3] {
        std::array::from_fn(|k| self.max[k] - self.min[k])
    }

    /// The box's centre, metres.
    pub fn center(&self) -> [f64; 3] {
        std::array::from_fn(|k| 0.5 * (self.min[k] + self.max[k]))
    }

    /// The smallest box holding this box and `other`.
    pub(crate) fn union(&self, other: &Aabb) -> Aabb {
        Aabb {
            min: std::array::from_fn(|k| self.min[k].min(other.min[k])),
            max: std::array::from_fn(|k| self.max[k].max(other.max[k])),
        }
    }
}

impl OrientedBox {
    /// The third axis, `axis0 x axis1`, along which `radii[2]` extends.
    pub fn axis2(&self) -> [f64; 3] {
        cross(self.axis0, self.axis1)
    }

    /// The eight corners, metres: corner `k` takes `+radii[j]` along axis `j` when bit `j` of
    /// `k` is set and `-radii[j]` otherwise (so corner 0 is the low one, corner 7 the high).
    pub fn corners(&self) -> [[f64; 3]; 8] {
        let axes = [self.axis0, self.axis1, self.axis2()];
        std::array::from_fn(|k| {
            let mut p = self.center;
            for (j, axis) in axes.iter().enumerate() {
                let s = if k & (1 << j) != 0 { 1.0 } else { -1.0 };
                for (c, a) in p.iter_mut().zip(axis) {
                    *c += s * self.radii[j] * a;
                }
            }
            p
        })
    }

    /// The smallest axis-aligned box holding the corners.
    pub fn aabb(&self) -> Aabb {
        let corners = self.corners();
        corners[1..].iter().fold(
            Aabb {
                min: corners[0],
                max: corners[0],
            },
            |b, &c| b.union(&Aabb { min: c, max: c }),
        )
    }
}

impl Region {
    /// The footprint's area, square metres (shoelace formula; 0 without a footprint).
    pub fn area_m2(&self) -> f64 {
        0.5 * signed_area2(&self.footprint).abs()
    }

    /// Whether the point (x, y) lies inside the footprint (even-odd rule; points exactly on an
    /// edge may fall either way). Always false without a footprint.
    pub fn contains_xy(&self, p: [f64; 2]) -> bool {
        crate::planar::point_in_polygon(p, &self.footprint)
    }

    /// The footprint's centroid (x, y), metres; the box centre without a usable footprint.
    pub fn centroid_xy(&self) -> [f64; 2] {
        let poly = &self.footprint;
        let a2 = signed_area2(poly);
        if poly.len() < 3 || a2.abs() < 1e-12 {
            let c = self.bbox.center();
            return [c[0], c[1]];
        }
        let n = poly.len();
        let (mut cx, mut cy) = (0.0, 0.0);
        for i in 0..n {
            let (a, b) = (poly[i], poly[(i + 1) % n]);
            let w = a[0] * b[1] - b[0] * a[1];
            cx += (a[0] + b[0]) * w;
            cy += (a[1] + b[1]) * w;
        }
        [cx / (3.0 * a2), cy / (3.0 * a2)]
    }
}

impl Portal {
    /// The door's width, metres: the opening box's extent along its longer horizontal side.
    pub fn width_m(&self) -> f64 {
        let s = self.bbox.size();
        s[0].abs().max(s[1].abs())
    }

    /// The region on the other side of the portal from `region`, if it touches `region`.
    pub fn other(&self, region: usize) -> Option<usize> {
        match self.regions {
            [a, b] if a == region => Some(b),
            [a, b] if b == region => Some(a),
            _ => None,
        }
    }
}

impl House {
    /// Level `level` as a floor: the regions on it, the portals whose two regions both lie on
    /// it, the objects in its regions, and the house's categories and `region_dir`. `None` when
    /// the house has no level with that index.
    pub fn floor(&self, level: usize) -> Option<Floor> {
        let lvl = self.levels.iter().find(|l| l.index == level)?;
        let regions: Vec<Region> = self
            .regions
            .iter()
            .filter(|r| r.level == level)
            .cloned()
            .collect();
        let on_floor: BTreeSet<usize> = regions.iter().map(|r| r.index).collect();
        let portals = self
            .portals
            .iter()
            .filter(|p| p.regions.iter().all(|r| on_floor.contains(r)))
            .cloned()
            .collect();
        let objects = self
            .objects
            .iter()
            .filter(|o| on_floor.contains(&o.region))
            .cloned()
            .collect();
        Some(Floor {
            scan_id: self.scan_id.clone(),
            level: lvl.clone(),
            regions,
            portals,
            objects,
            categories: self.categories.clone(),
            region_dir: self.region_dir.clone(),
        })
    }

    /// Every level as a floor, in level order.
    pub fn floors(&self) -> Vec<Floor> {
        self.levels
            .iter()
            .filter_map(|l| self.floor(l.index))
            .collect()
    }
}

impl Floor {
    /// The region with this `.house` index, if it lies on this floor.
    pub fn region(&self, index: usize) -> Option<&Region> {
        self.regions.iter().find(|r| r.index == index)
    }

    /// The regions as nodes (each one present, possibly without neighbours) and the portals
    /// as edges in both directions. A portal from a region to itself adds no edge.
    pub fn door_graph(&self) -> DoorGraph {
        let mut graph = DoorGraph::default();
        for r in &self.regions {
            graph.neighbours.entry(r.index).or_default();
        }
        for p in &self.portals {
            let [a, b] = p.regions;
            if a == b {
                continue;
            }
            graph.neighbours.entry(a).or_default().push((b, p.index));
            graph.neighbours.entry(b).or_default().push((a, p.index));
        }
        for list in graph.neighbours.values_mut() {
            list.sort_unstable();
            list.dedup();
        }
        graph
    }

    /// Reads the mesh of region `region_index` from `region_dir/region<k>.ply`, each face's
    /// `category_id` made an mpcat40 index.
    ///
    /// A region mesh's faces name their category by its raw category index
    /// (`category_mapping.tsv`'s `index` column, the C records' `category_mapping_index`), as
    /// Matterport3D's `data_organization.md` documents `face_category`; the floor's C records
    /// map each to its mpcat40 category. An id that no C record lists is kept as it is (the
    /// files this crate writes list only their objects' categories and give walls, floors and
    /// ceilings their mpcat40 index there), and -1 stays -1. Files this crate writes give every
    /// category `category_mapping_index` equal to its mpcat40 index, so for them nothing
    /// changes.
    ///
    /// # Errors
    ///
    /// [`Error::RegionNotOnFloor`] when the region is not on this floor, [`Error::NoRegionDir`]
    /// when the floor was not loaded from a scan folder, [`Error::MissingMesh`] (naming the
    /// path) when the file does not exist, and the errors of [`crate::ply::read_region_mesh`].
    pub fn region_mesh(&self, region_index: usize) -> Result<RegionMesh, Error> {
        if self.region(region_index).is_none() {
            return Err(Error::RegionNotOnFloor {
                scan_id: self.scan_id.clone(),
                level: self.level.index,
                region: region_index,
            });
        }
        let dir = self.region_dir.as_ref().ok_or_else(|| Error::NoRegionDir {
            scan_id: self.scan_id.clone(),
            region: region_index,
        })?;
        let path = dir.join(crate::ply::region_mesh_file_name(region_index));
        // Missing is what is not there; anything else (a FIFO, a folder) is read and refused
        // by the reader, which says what it is.
        if std::fs::symlink_metadata(&path).is_err() {
            return Err(Error::MissingMesh {
                path,
                region: region_index,
            });
        }
        let mut mesh = crate::ply::read_region_mesh(&path)?;
        self.face_categories_to_mpcat40(&mut mesh);
        Ok(mesh)
    }

    /// Maps each face's raw category id to its mpcat40 index through the floor's categories.
    fn face_categories_to_mpcat40(&self, mesh: &mut RegionMesh) {
        let mut mpcat40_of: BTreeMap<i64, i32> = BTreeMap::new();
        for c in self.categories.iter().filter(|c| c.mapping_index >= 0) {
            // The mpcat40 indices run 0..=41, so they always fit.
            let m = i32::try_from(c.mpcat40.index()).unwrap_or(-1);
            mpcat40_of.entry(c.mapping_index).or_insert(m);
        }
        if mpcat40_of.iter().all(|(&raw, &m)| raw == i64::from(m)) {
            return;
        }
        for face in &mut mesh.faces {
            if let Some(&m) = mpcat40_of.get(&i64::from(face.category_id)) {
                face.category_id = m;
            }
        }
    }
}

impl DoorGraph {
    /// The regions reachable from `start` through portals, `start` included, sorted.
    pub fn component(&self, start: usize) -> Vec<usize> {
        let mut seen = BTreeSet::new();
        let mut stack = vec![start];
        while let Some(r) = stack.pop() {
            if seen.insert(r)
                && let Some(ns) = self.neighbours.get(&r)
            {
                stack.extend(ns.iter().map(|&(n, _)| n));
            }
        }
        seen.into_iter().collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Level;
    use crate::taxonomy::RegionLabel;

    fn rect(index: usize, level: usize, x0: f64, y0: f64, x1: f64, y1: f64) -> Region {
        Region {
            level,
            ..crate::fixture::rect_region(index, RegionLabel::Bedroom, [x0, y0], [x1, y1], 2.5)
        }
    }

    #[test]
    fn area_and_containment_of_an_l_shape() {
        let mut r = rect(0, 0, 0.0, 0.0, 1.0, 1.0);
        r.footprint = vec![
            [0.0, 0.0],
            [2.0, 0.0],
            [2.0, 1.0],
            [1.0, 1.0],
            [1.0, 2.0],
            [0.0, 2.0],
        ];
        assert!((r.area_m2() - 3.0).abs() < 1e-12);
        assert!(r.contains_xy([0.5, 1.5]));
        assert!(r.contains_xy([1.5, 0.5]));
        assert!(!r.contains_xy([1.5, 1.5]));
        assert!(!r.contains_xy([-0.1, 0.5]));
        let c = r.centroid_xy();
        assert!((c[0] - 5.0 / 6.0).abs() < 1e-12 && (c[1] - 5.0 / 6.0).abs() < 1e-12);
    }

    #[test]
    fn obb_corners_and_axis2() {
        let b = OrientedBox {
            center: [1.0, 2.0, 3.0],
            axis0: [0.0, 1.0, 0.0],
            axis1: [-1.0, 0.0, 0.0],
            radii: [0.5, 0.25, 1.0],
        };
        assert_eq!(b.axis2(), [0.0, 0.0, 1.0]);
        let c = b.corners();
        assert_eq!(c[0], [1.25, 1.5, 2.0]);
        assert_eq!(c[7], [0.75, 2.5, 4.0]);
        let bb = b.aabb();
        assert_eq!(bb.min, [0.75, 1.5, 2.0]);
        assert_eq!(bb.max, [1.25, 2.5, 4.0]);
    }

    #[test]
    fn floors_split_by_level_and_door_graph() {
        let level = |index| Level {
            index,
            label: "-".into(),
            position: [0.0; 3],
            bbox: Aabb {
                min: [0.0; 3],
                max: [1.0; 3],
            },
        };
        let portal = |index, regions, w: f64| Portal {
            index,
            regions,
            label: "door".into(),
            bbox: Aabb {
                min: [1.0, 0.0, 0.0],
                max: [1.05, w, 2.0],
            },
        };
        let house = House {
            scan_id: "s".into(),
            levels: vec![level(0), level(1)],
            regions: vec![
                rect(0, 0, 0.0, 0.0, 1.0, 1.0),
                rect(1, 0, 1.0, 0.0, 2.0, 1.0),
                rect(2, 1, 0.0, 0.0, 1.0, 1.0),
                rect(3, 0, 2.0, 0.0, 3.0, 1.0),
            ],
            portals: vec![
                portal(0, [0, 1], 0.9),
                portal(1, [1, 2], 0.8),
                portal(2, [3, 1], 1.2),
            ],
            objects: vec![],
            categories: vec![],
            region_dir: None,
        };
        let f0 = house.floor(0).unwrap();
        assert_eq!(
            f0.regions.iter().map(|r| r.index).collect::<Vec<_>>(),
            [0, 1, 3]
        );
        assert_eq!(
            f0.portals.iter().map(|p| p.index).collect::<Vec<_>>(),
            [0, 2]
        );
        assert!((f0.portals[0].width_m() - 0.9).abs() < 1e-12);
        let g = f0.door_graph();
        assert_eq!(g.neighbours[&1], vec![(0, 0), (3, 2)]);
        assert_eq!(g.neighbours[&0], vec![(1, 0)]);
        assert_eq!(g.component(0), vec![0, 1, 3]);
        let f1 = house.floor(1).unwrap();
        assert!(f1.portals.is_empty());
        assert_eq!(f1.door_graph().neighbours[&2], vec![]);
        assert!(house.floor(2).is_none());
        assert_eq!(house.floors().len(), 2);
        assert!(matches!(
            f0.region_mesh(2),
            Err(Error::RegionNotOnFloor { region: 2, .. })
        ));
        assert!(matches!(
            f0.region_mesh(0),
            Err(Error::NoRegionDir { region: 0, .. })
        ));
    }
}
