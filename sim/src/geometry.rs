//! The static geometry a seated user and the chair can hit, extracted once from a floor and
//! shared by the physics world and the occupancy grid, so that both see the same obstacles.
//!
//! From each region mesh it keeps the triangles in the height band above the region's floor
//! (clipped to the band, floor and ceiling faces skipped, degenerate faces dropped, faces inside
//! door openings removed so that doors stay open), and from the floor's objects the oriented
//! boxes of furniture that reach into the band.

use std::collections::BTreeMap;

use scenes::{Floor, Mpcat40, Object, RegionMesh};

use crate::error::SimError;
use crate::world::WorldConfig;

/// A triangle in world coordinates, metres.
pub type Triangle = [[f64; 3]; 3];

/// An oriented box obstacle: a piece of furniture or a wall piece.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObstacleBox {
    /// The object index (O record) it came from, or `None` for a box given directly.
    pub object: Option<usize>,
    /// The centre, metres.
    pub center_m: [f64; 3],
    /// Half-sizes along the three axes, metres.
    pub half_extents_m: [f64; 3],
    /// The box's axes as orthonormal unit vectors (a right-handed frame).
    pub axes: [[f64; 3]; 3],
}

impl ObstacleBox {
    /// The eight corners, metres.
    pub fn corners(&self) -> [[f64; 3]; 8] {
        let mut out = [[0.0; 3]; 8];
        for (i, corner) in out.iter_mut().enumerate() {
            let s = [
                if i & 1 == 0 { -1.0 } else { 1.0 },
                if i & 2 == 0 { -1.0 } else { 1.0 },
                if i & 4 == 0 { -1.0 } else { 1.0 },
            ];
            for (k, c) in corner.iter_mut().enumerate() {
                *c = self.center_m[k]
                    + (0..3)
                        .map(|a| s[a] * self.half_extents_m[a] * self.axes[a][k])
                        .sum::<f64>();
            }
        }
        out
    }

    /// The lowest and highest z of the box, metres.
    pub fn z_range_m(&self) -> [f64; 2] {
        let reach: f64 = (0..3)
            .map(|a| (self.half_extents_m[a] * self.axes[a][2]).abs())
            .sum();
        [self.center_m[2] - reach, self.center_m[2] + reach]
    }

    /// The box's 12 surface triangles.
    pub fn triangles(&self) -> [Triangle; 12] {
        let c = self.corners();
        // Corner index bits: 1 = +axis0, 2 = +axis1, 4 = +axis2. Each face is two triangles.
        const FACES: [[usize; 4]; 6] = [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ];
        let mut out = [[[0.0; 3]; 3]; 12];
        for (f, q) in FACES.iter().enumerate() {
            out[2 * f] = [c[q[0]], c[q[1]], c[q[2]]];
            out[2 * f + 1] = [c[q[0]], c[q[2]], c[q[3]]];
        }
        out
    }
}

/// A wall (or any obstacle) box for worlds built without a scanned floor: axis-aligned in z,
/// turned by `yaw_rad` about its centre.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallBox {
    /// The centre, metres.
    pub center_m: [f64; 3],
    /// The full size along its x, y and z, metres.
    pub size_m: [f64; 3],
    /// The turn about z, radians.
    pub yaw_rad: f64,
}

impl WallBox {
    /// An axis-aligned box between two corners.
    pub fn from_corners(min_m: [f64; 3], max_m: [f64; 3]) -> Self {
        WallBox {
            center_m: [
                0.5 * (min_m[0] + max_m[0]),
                0.5 * (min_m[1] + max_m[1]),
                0.5 * (min_m[2] + max_m[2]),
            ],
            size_m: [
                (max_m[0] - min_m[0]).abs(),
                (max_m[1] - min_m[1]).abs(),
                (max_m[2] - min_m[2]).abs(),
            ],
            yaw_rad: 0.0,
        }
    }

    fn to_obstacle(self) -> ObstacleBox {
        let (s, c) = self.yaw_rad.sin_cos();
        ObstacleBox {
            object: None,
            center_m: self.center_m,
            half_extents_m: [
                0.5 * self.size_m[0],
                0.5 * self.size_m[1],
                0.5 * self.size_m[2],
            ],
            axes: [[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]],
        }
    }
}

/// What happened to the input while the band geometry was extracted.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct GeometryStats {
    /// Faces read from the region meshes.
    pub faces_total: usize,
    /// Faces dropped for being degenerate: zero area, a non-finite coordinate or a vertex index
    /// out of range.
    pub faces_degenerate: usize,
    /// Faces skipped for their category (floor, ceiling).
    pub faces_floor_ceiling: usize,
    /// Faces with no part inside the band.
    pub faces_outside_band: usize,
    /// Faces removed because they lie inside a door opening.
    pub faces_in_doors: usize,
    /// Triangles kept (after clipping to the band, one face can give up to three).
    pub triangles_kept: usize,
    /// Objects added as boxes.
    pub objects_added: usize,
    /// Objects left out (structural category, no category, outside the band, or a degenerate
    /// box).
    pub objects_skipped: usize,
}

/// The static obstacles of a floor in the chair's height band, plus the area the chair may use.
#[derive(Debug, Clone, PartialEq)]
pub struct StaticGeometry {
    /// The z of the ground surface, metres: the median of the regions' floor z.
    pub ground_z_m: f64,
    /// Band triangles per region index, world coordinates.
    pub region_triangles: BTreeMap<usize, Vec<Triangle>>,
    /// Obstacle boxes: furniture from the floor's objects, or the boxes of a box world.
    pub boxes: Vec<ObstacleBox>,
    /// The polygons (x, y) the chair may stand in: region footprints and the door openings
    /// between them. Empty means "anywhere inside `bounds_m`" (a box world).
    pub walkable: Vec<Vec<[f64; 2]>>,
    /// The horizontal extent of everything above, `[[xmin, ymin], [xmax, ymax]]`, metres.
    pub bounds_m: [[f64; 2]; 2],
    /// Counts of what was kept and dropped.
    pub stats: GeometryStats,
}

/// Object categories that are never obstacles of their own: the building's structure (its mesh
/// already holds it, and an O record's box around an L-shaped wall would close doorways) and
/// things hung on walls or ceilings.
const NON_OBSTACLE_CATEGORIES: [Mpcat40; 14] = [
    Mpcat40::Void,
    Mpcat40::Wall,
    Mpcat40::Floor,
    Mpcat40::Ceiling,
    Mpcat40::Door,
    Mpcat40::Window,
    Mpcat40::Picture,
    Mpcat40::Curtain,
    Mpcat40::Blinds,
    Mpcat40::Lighting,
    Mpcat40::Beam,
    Mpcat40::Mirror,
    Mpcat40::Unlabeled,
    Mpcat40::Misc,
];

/// The mpcat40 category of a mesh face, or `None` for -1 and unknown indices.
pub(crate) fn face_category(category_id: i32) -> Option<Mpcat40> {
    u32::try_from(category_id)
        .ok()
        .and_then(Mpcat40::from_index)
}

/// A face's three corners, or `None` when an index is out of range or a coordinate is not
/// finite.
pub(crate) fn face_corners(mesh: &RegionMesh, face: &scenes::MeshFace) -> Option<Triangle> {
    let mut out = [[0.0; 3]; 3];
    for (corner, &vi) in out.iter_mut().zip(face.vertices.iter()) {
        let v = mesh.vertices.get(usize::try_from(vi).ok()?)?;
        for (c, &p) in corner.iter_mut().zip(v.position.iter()) {
            if !p.is_finite() {
                return None;
            }
            *c = f64::from(p);
        }
    }
    Some(out)
}

/// Twice the area of a triangle, square metres.
pub(crate) fn double_area(t: &Triangle) -> f64 {
    let u = sub(t[1], t[0]);
    let v = sub(t[2], t[0]);
    norm(cross(u, v))
}

pub(crate) fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub(crate) fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

pub(crate) fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub(crate) fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

/// Clips a convex polygon against the half-space `z <= plane_z` (`keep_below`) or
/// `z >= plane_z`, keeping `T` (a vertex payload such as a colour) interpolated along cut edges.
pub(crate) fn clip_z<T: Copy + Lerp>(
    poly: &[([f64; 3], T)],
    plane_z: f64,
    keep_below: bool,
) -> Vec<([f64; 3], T)> {
    let inside = |p: &[f64; 3]| {
        if keep_below {
            p[2] <= plane_z
        } else {
            p[2] >= plane_z
        }
    };
    let mut out = Vec::with_capacity(poly.len() + 2);
    for i in 0..poly.len() {
        let a = poly[i];
        let b = poly[(i + 1) % poly.len()];
        let (ia, ib) = (inside(&a.0), inside(&b.0));
        if ia {
            out.push(a);
        }
        if ia != ib {
            let t = (plane_z - a.0[2]) / (b.0[2] - a.0[2]);
            let p = [
                a.0[0] + t * (b.0[0] - a.0[0]),
                a.0[1] + t * (b.0[1] - a.0[1]),
                plane_z,
            ];
            out.push((p, a.1.lerp(b.1, t)));
        }
    }
    out
}

/// Linear interpolation of a vertex payload along a clipped edge.
pub(crate) trait Lerp {
    /// `self + t (other - self)`.
    fn lerp(self, other: Self, t: f64) -> Self;
}

impl Lerp for () {
    fn lerp(self, _other: Self, _t: f64) -> Self {}
}

impl Lerp for [f32; 3] {
    fn lerp(self, other: Self, t: f64) -> Self {
        let t = t as f32;
        [
            self[0] + t * (other[0] - self[0]),
            self[1] + t * (other[1] - self[1]),
            self[2] + t * (other[2] - self[2]),
        ]
    }
}

/// The floor height of the region a mesh belongs to (the level's ground where the region gives
/// none), or the error naming a mesh without its region.
pub(crate) fn mesh_floor_z(
    floor: &Floor,
    regions: &BTreeMap<usize, &scenes::Region>,
    index: usize,
    ground_z_m: f64,
) -> Result<f64, SimError> {
    let region = regions.get(&index).ok_or_else(|| SimError::UnknownRegion {
        region: index,
        scan_id: floor.scan_id.clone(),
        level: floor.level.index,
    })?;
    Ok(if region.floor_z.is_finite() {
        region.floor_z
    } else {
        ground_z_m
    })
}

/// The median of the regions' floor z, or `None` for a floor without regions.
pub(crate) fn ground_z(floor: &Floor) -> Option<f64> {
    let mut zs: Vec<f64> = floor
        .regions
        .iter()
        .map(|r| r.floor_z)
        .filter(|z| z.is_finite())
        .collect();
    if zs.is_empty() {
        return None;
    }
    zs.sort_by(f64::total_cmp);
    Some(zs[zs.len() / 2])
}

/// An axis-aligned rectangle in the plane, `[[xmin, ymin], [xmax, ymax]]`, growing from empty.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Bounds2 {
    pub min: [f64; 2],
    pub max: [f64; 2],
}

impl Bounds2 {
    pub fn empty() -> Self {
        Bounds2 {
            min: [f64::INFINITY; 2],
            max: [f64::NEG_INFINITY; 2],
        }
    }

    pub fn add(&mut self, p: [f64; 2]) {
        if p[0].is_finite() && p[1].is_finite() {
            for (k, v) in p.into_iter().enumerate() {
                self.min[k] = self.min[k].min(v);
                self.max[k] = self.max[k].max(v);
            }
        }
    }

    pub fn is_empty(&self) -> bool {
        !(self.min[0] <= self.max[0] && self.min[1] <= self.max[1])
    }

    pub fn to_array(self) -> [[f64; 2]; 2] {
        [self.min, self.max]
    }
}

/// A door opening's horizontal rectangle (grown by `grow_m` on every side) and its z range.
fn portal_rect(portal: &scenes::Portal, grow_m: f64) -> Option<([[f64; 2]; 2], [f64; 2])> {
    let b = &portal.bbox;
    let ok = b.min.iter().chain(b.max.iter()).all(|v| v.is_finite())
        && b.min[0] <= b.max[0]
        && b.min[1] <= b.max[1];
    ok.then(|| {
        (
            [
                [b.min[0] - grow_m, b.min[1] - grow_m],
                [b.max[0] + grow_m, b.max[1] + grow_m],
            ],
            [b.min[2], b.max[2]],
        )
    })
}

fn in_rect(p: [f64; 3], r: &[[f64; 2]; 2]) -> bool {
    p[0] >= r[0][0] && p[0] <= r[1][0] && p[1] >= r[0][1] && p[1] <= r[1][1]
}

/// An object's oriented box as an obstacle, or `None` when the box is degenerate.
fn object_box(object: &Object) -> Option<ObstacleBox> {
    let o = &object.obb;
    let finite = o
        .center
        .iter()
        .chain(o.axis0.iter())
        .chain(o.axis1.iter())
        .chain(o.radii.iter())
        .all(|v| v.is_finite());
    if !finite || o.radii.iter().any(|&r| r <= 0.0) {
        return None;
    }
    // Scanned axes are only nearly orthonormal; Gram-Schmidt makes a proper frame.
    let n0 = norm(o.axis0);
    if n0 < 1e-9 {
        return None;
    }
    let a0 = [o.axis0[0] / n0, o.axis0[1] / n0, o.axis0[2] / n0];
    let d = dot(o.axis1, a0);
    let v1 = [
        o.axis1[0] - d * a0[0],
        o.axis1[1] - d * a0[1],
        o.axis1[2] - d * a0[2],
    ];
    let n1 = norm(v1);
    if n1 < 1e-9 {
        return None;
    }
    let a1 = [v1[0] / n1, v1[1] / n1, v1[2] / n1];
    let a2 = cross(a0, a1);
    Some(ObstacleBox {
        object: Some(object.index),
        center_m: o.center,
        half_extents_m: o.radii,
        axes: [a0, a1, a2],
    })
}

impl StaticGeometry {
    /// Extracts the band geometry of a floor from its region meshes (keyed by region index) and
    /// its objects.
    ///
    /// Errors: a mesh for a region not on the floor; a mesh with faces none of which is a usable
    /// triangle (named by its region); a floor with no region; a bad band in `config`.
    pub fn from_floor(
        floor: &Floor,
        meshes: &BTreeMap<usize, RegionMesh>,
        config: &WorldConfig,
    ) -> Result<Self, SimError> {
        config.validate()?;
        let ground_z_m = ground_z(floor).ok_or_else(|| SimError::EmptyFloor {
            scan_id: floor.scan_id.clone(),
            level: floor.level.index,
            reason: "it has no region with a finite floor z".into(),
        })?;
        let regions: BTreeMap<usize, &scenes::Region> =
            floor.regions.iter().map(|r| (r.index, r)).collect();
        let doors: Vec<([[f64; 2]; 2], [f64; 2])> = floor
            .portals
            .iter()
            .filter_map(|p| portal_rect(p, config.door_tolerance_m))
            .collect();

        let mut stats = GeometryStats::default();
        let mut bounds = Bounds2::empty();
        let mut region_triangles = BTreeMap::new();
        for (&index, mesh) in meshes {
            let floor_z = mesh_floor_z(floor, &regions, index, ground_z_m)?;
            let band = [floor_z + config.band_min_m, floor_z + config.band_max_m];
            let tris = band_triangles(index, mesh, band, &doors, &mut stats)?;
            for t in &tris {
                for p in t {
                    bounds.add([p[0], p[1]]);
                }
            }
            region_triangles.insert(index, tris);
        }

        let mut boxes = Vec::new();
        if config.object_colliders {
            for object in &floor.objects {
                let category = object.category.as_ref().map(|c| c.mpcat40);
                let structural = category.is_none_or(|c| NON_OBSTACLE_CATEGORIES.contains(&c));
                let floor_z = regions
                    .get(&object.region)
                    .map(|r| r.floor_z)
                    .filter(|z| z.is_finite())
                    .unwrap_or(ground_z_m);
                let b = if structural { None } else { object_box(object) };
                match b {
                    Some(b)
                        if b.z_range_m()[1] > floor_z + config.band_min_m
                            && b.z_range_m()[0] < floor_z + config.band_max_m =>
                    {
                        for c in b.corners() {
                            bounds.add([c[0], c[1]]);
                        }
                        boxes.push(b);
                        stats.objects_added += 1;
                    }
                    _ => stats.objects_skipped += 1,
                }
            }
        }

        let mut walkable = Vec::new();
        for region in &floor.regions {
            if region.footprint.len() >= 3 {
                for &p in &region.footprint {
                    bounds.add(p);
                }
                walkable.push(region.footprint.clone());
            }
        }
        for portal in &floor.portals {
            if let Some((r, _)) = portal_rect(portal, config.door_walkable_margin_m) {
                walkable.push(vec![r[0], [r[1][0], r[0][1]], r[1], [r[0][0], r[1][1]]]);
            }
        }
        if bounds.is_empty() {
            return Err(SimError::EmptyFloor {
                scan_id: floor.scan_id.clone(),
                level: floor.level.index,
                reason: "no footprint, mesh triangle or object to bound it".into(),
            });
        }
        Ok(StaticGeometry {
            ground_z_m,
            region_triangles,
            boxes,
            walkable,
            bounds_m: bounds.to_array(),
            stats,
        })
    }

    /// The geometry of a world made of boxes standing on a ground at `ground_z_m`; the chair may
    /// go anywhere the boxes leave free.
    pub fn from_boxes(boxes: &[WallBox], ground_z_m: f64) -> Result<Self, SimError> {
        if !ground_z_m.is_finite() {
            return Err(SimError::config(
                "ground_z_m",
                ground_z_m,
                "a finite height",
            ));
        }
        let mut bounds = Bounds2::empty();
        let mut out = Vec::with_capacity(boxes.len());
        for (i, b) in boxes.iter().enumerate() {
            let finite = b
                .center_m
                .iter()
                .chain(b.size_m.iter())
                .all(|v| v.is_finite())
                && b.yaw_rad.is_finite();
            if !finite || b.size_m.iter().any(|&s| s <= 0.0) {
                return Err(SimError::config(
                    "WallBox",
                    format!("box {i}: {b:?}"),
                    "finite values and positive sizes",
                ));
            }
            let ob = b.to_obstacle();
            for c in ob.corners() {
                bounds.add([c[0], c[1]]);
            }
            out.push(ob);
        }
        if bounds.is_empty() {
            bounds.add([0.0, 0.0]);
        }
        Ok(StaticGeometry {
            ground_z_m,
            region_triangles: BTreeMap::new(),
            boxes: out,
            walkable: Vec::new(),
            bounds_m: bounds.to_array(),
            stats: GeometryStats::default(),
        })
    }

    /// Every band triangle and every box surface triangle, in a fixed order.
    pub fn all_triangles(&self) -> impl Iterator<Item = Triangle> + '_ {
        self.region_triangles
            .values()
            .flat_map(|v| v.iter().copied())
            .chain(self.boxes.iter().flat_map(|b| b.triangles()))
    }
}

/// The triangles of one region mesh inside the band `[z_lo, z_hi]`.
fn band_triangles(
    region: usize,
    mesh: &RegionMesh,
    band: [f64; 2],
    doors: &[([[f64; 2]; 2], [f64; 2])],
    stats: &mut GeometryStats,
) -> Result<Vec<Triangle>, SimError> {
    let mut out = Vec::new();
    let mut usable = 0usize;
    let mut bad_index = 0usize;
    let mut non_finite = 0usize;
    let mut zero_area = 0usize;
    // A face smaller than a square millimetre's millionth carries no geometry.
    const MIN_DOUBLE_AREA_M2: f64 = 1e-12;
    for face in &mesh.faces {
        stats.faces_total += 1;
        let Some(t) = face_corners(mesh, face) else {
            stats.faces_degenerate += 1;
            if face
                .vertices
                .iter()
                .any(|&v| usize::try_from(v).map_or(true, |v| v >= mesh.vertices.len()))
            {
                bad_index += 1;
            } else {
                non_finite += 1;
            }
            continue;
        };
        if double_area(&t) <= MIN_DOUBLE_AREA_M2 {
            stats.faces_degenerate += 1;
            zero_area += 1;
            continue;
        }
        usable += 1;
        if matches!(
            face_category(face.category_id),
            Some(Mpcat40::Floor | Mpcat40::Ceiling)
        ) {
            stats.faces_floor_ceiling += 1;
            continue;
        }
        let zmin = t.iter().map(|p| p[2]).fold(f64::INFINITY, f64::min);
        let zmax = t.iter().map(|p| p[2]).fold(f64::NEG_INFINITY, f64::max);
        if zmax < band[0] || zmin > band[1] {
            stats.faces_outside_band += 1;
            continue;
        }
        let in_door = doors.iter().any(|(rect, z)| {
            t.iter().all(|p| in_rect(*p, rect)) && zmax >= z[0] && zmin <= z[1].max(band[1])
        });
        if in_door {
            stats.faces_in_doors += 1;
            continue;
        }
        let poly: Vec<([f64; 3], ())> = t.iter().map(|&p| (p, ())).collect();
        let poly = clip_z(&poly, band[1], true);
        let poly = clip_z(&poly, band[0], false);
        if poly.len() < 3 {
            stats.faces_outside_band += 1;
            continue;
        }
        for k in 1..poly.len() - 1 {
            let tri = [poly[0].0, poly[k].0, poly[k + 1].0];
            if double_area(&tri) > MIN_DOUBLE_AREA_M2 {
                out.push(tri);
                stats.triangles_kept += 1;
            }
        }
    }
    if usable == 0 {
        return Err(SimError::UnusableMesh {
            region,
            faces: mesh.faces.len(),
            vertices: mesh.vertices.len(),
            reason: format!(
                "{bad_index} with a vertex index out of range, {non_finite} with a non-finite \
                 coordinate, {zero_area} of zero area"
            ),
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clipping_a_wall_triangle_to_the_band_keeps_its_middle() {
        let poly = vec![
            ([0.0, 0.0, 0.0], ()),
            ([1.0, 0.0, 0.0], ()),
            ([0.0, 0.0, 3.0], ()),
        ];
        let p = clip_z(&poly, 2.0, true);
        let p = clip_z(&p, 0.5, false);
        assert!(p.len() >= 3);
        for (v, _) in &p {
            assert!((0.5..=2.0).contains(&v[2]), "{v:?}");
        }
    }

    #[test]
    fn box_corners_and_z_range() {
        let b = WallBox {
            center_m: [1.0, 2.0, 0.5],
            size_m: [2.0, 0.2, 1.0],
            yaw_rad: std::f64::consts::FRAC_PI_2,
        }
        .to_obstacle();
        let zr = b.z_range_m();
        assert!((zr[0] - 0.0).abs() < 1e-12 && (zr[1] - 1.0).abs() < 1e-12);
        // Turned a quarter, the 2 m side runs along y.
        let ys: Vec<f64> = b.corners().iter().map(|c| c[1]).collect();
        let span = ys.iter().cloned().fold(f64::MIN, f64::max)
            - ys.iter().cloned().fold(f64::MAX, f64::min);
        assert!((span - 2.0).abs() < 1e-9, "{span}");
        // Each box face's two triangles cover its area: total surface is 2(ab+bc+ca).
        let area: f64 = b.triangles().iter().map(|t| 0.5 * double_area(t)).sum();
        assert!((area - 2.0 * (2.0 * 0.2 + 0.2 * 1.0 + 1.0 * 2.0)).abs() < 1e-9);
    }
}
