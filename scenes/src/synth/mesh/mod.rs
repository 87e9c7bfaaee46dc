//! Region meshes: the floor with its pattern, the walls up to the ceiling with door openings
//! cut out, and every object as a composition of boxes and prisms that reads from above (a bed
//! with its blanket and headboard, a toilet's tank and bowl, a sofa's back and arms, a
//! bathtub's rim, burners on a stove).
//!
//! Faces are triangles, counter-clockwise seen from the side their normal points to, with
//! flat outward normals. `category_id` is the mpcat40 index (wall 1, floor 2, objects their
//! own), `segment_id` the object's index for object faces and -1 otherwise, `material_id` the
//! [`Material`](super::palette::Material) id. Side faces are drawn a little darker than top
//! faces, and wall tops dark, so that a view from above shows outlines.

use rand::Rng;

mod item;

use super::furnish::{Item, WALL_HALF_M};
use super::geom::{Rect, Side, WallSpan};
use super::palette::{FloorFinish, Material, Pattern, Swatch};
use super::plan::PortalKind;
use crate::mesh::{MeshFace, MeshVertex, RegionMesh};
use crate::taxonomy::Mpcat40;
use item::draw_item;

/// The height of a door opening, metres.
pub(crate) const DOOR_HEIGHT_M: f64 = 2.1;
/// The most floor tiles or planks drawn in one room; bigger rooms get bigger tiles.
const MAX_FLOOR_PIECES: f64 = 400.0;
/// Pieces thinner than this (1 mm) are not drawn: in f32 they could be flat.
const MIN_EXTENT_M: f64 = 0.001;

/// What a face records besides its geometry.
#[derive(Debug, Clone, Copy)]
struct Tag {
    category: i32,
    segment: i32,
    material: i32,
}

/// A colour scaled by `f` (clamped).
fn shade(c: [u8; 3], f: f64) -> [u8; 3] {
    c.map(|v| (f64::from(v) * f).round().clamp(0.0, 255.0) as u8)
}

#[derive(Default)]
struct Builder {
    mesh: RegionMesh,
}

impl Builder {
    /// A planar quad, corners counter-clockwise seen from `n`.
    fn quad(&mut self, p: [[f64; 3]; 4], n: [f64; 3], color: [u8; 3], tag: Tag) {
        let base = self.mesh.vertices.len() as u32;
        let vertical = n[2].abs() < 0.5;
        for v in p {
            let texcoord = if vertical {
                [(v[0] + v[1]) as f32, v[2] as f32]
            } else {
                [v[0] as f32, v[1] as f32]
            };
            self.mesh.vertices.push(MeshVertex {
                position: v.map(|x| x as f32),
                normal: n.map(|x| x as f32),
                texcoord,
                color,
            });
        }
        for t in [[0, 1, 2], [0, 2, 3]] {
            self.mesh.faces.push(MeshFace {
                vertices: t.map(|i| base + i),
                material_id: tag.material,
                segment_id: tag.segment,
                category_id: tag.category,
            });
        }
    }

    /// An axis-aligned box over `r` from `z0` to `z1`, without its bottom face (boxes stand on
    /// something), the top in `top` and the sides in `side`.
    fn aabox(&mut self, r: &Rect, z0: f64, z1: f64, top: [u8; 3], side: [u8; 3], tag: Tag) {
        if r.w() < MIN_EXTENT_M || r.h() < MIN_EXTENT_M || z1 - z0 < MIN_EXTENT_M {
            return;
        }
        let (x0, y0, x1, y1) = (r.x0, r.y0, r.x1, r.y1);
        self.quad(
            [[x0, y0, z1], [x1, y0, z1], [x1, y1, z1], [x0, y1, z1]],
            [0.0, 0.0, 1.0],
            top,
            tag,
        );
        self.quad(
            [[x1, y0, z0], [x1, y1, z0], [x1, y1, z1], [x1, y0, z1]],
            [1.0, 0.0, 0.0],
            side,
            tag,
        );
        self.quad(
            [[x0, y0, z0], [x0, y0, z1], [x0, y1, z1], [x0, y1, z0]],
            [-1.0, 0.0, 0.0],
            side,
            tag,
        );
        self.quad(
            [[x0, y1, z0], [x0, y1, z1], [x1, y1, z1], [x1, y1, z0]],
            [0.0, 1.0, 0.0],
            side,
            tag,
        );
        self.quad(
            [[x0, y0, z0], [x1, y0, z0], [x1, y0, z1], [x0, y0, z1]],
            [0.0, -1.0, 0.0],
            side,
            tag,
        );
    }

    /// A box in one colour, sides a little darker.
    fn block(&mut self, r: &Rect, z0: f64, z1: f64, c: [u8; 3], tag: Tag) {
        self.aabox(r, z0, z1, c, shade(c, 0.82), tag);
    }

    /// A vertical prism over an ellipse (radii `rx`, `ry`) with `n` sides, without a bottom.
    #[allow(clippy::too_many_arguments)]
    fn prism(
        &mut self,
        c: [f64; 2],
        rx: f64,
        ry: f64,
        z0: f64,
        z1: f64,
        n: usize,
        color: [u8; 3],
        tag: Tag,
    ) {
        if rx < MIN_EXTENT_M || ry < MIN_EXTENT_M || z1 - z0 < MIN_EXTENT_M {
            return;
        }
        let ring: Vec<[f64; 2]> = (0..n)
            .map(|i| {
                let t = std::f64::consts::TAU * i as f64 / n as f64;
                [c[0] + rx * t.cos(), c[1] + ry * t.sin()]
            })
            .collect();
        let base = self.mesh.vertices.len() as u32;
        let up = [0.0f32, 0.0, 1.0];
        let vert = |p: [f64; 3], normal: [f32; 3], color: [u8; 3]| MeshVertex {
            position: p.map(|x| x as f32),
            normal,
            texcoord: [p[0] as f32, p[1] as f32],
            color,
        };
        self.mesh.vertices.push(vert([c[0], c[1], z1], up, color));
        for p in &ring {
            self.mesh.vertices.push(vert([p[0], p[1], z1], up, color));
        }
        for i in 0..n as u32 {
            let j = (i + 1) % n as u32;
            self.mesh.faces.push(MeshFace {
                vertices: [base, base + 1 + i, base + 1 + j],
                material_id: tag.material,
                segment_id: tag.segment,
                category_id: tag.category,
            });
        }
        let side = shade(color, 0.82);
        for i in 0..n {
            let (a, b) = (ring[i], ring[(i + 1) % n]);
            // The outward normal of a side of a convex polygon listed counter-clockwise.
            let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
            let len = (ex * ex + ey * ey).sqrt();
            let nrm = [ey / len, -ex / len, 0.0];
            self.quad(
                [
                    [a[0], a[1], z0],
                    [b[0], b[1], z0],
                    [b[0], b[1], z1],
                    [a[0], a[1], z1],
                ],
                nrm,
                side,
                tag,
            );
        }
    }
}

/// A door or opening in one of a room's walls.
#[derive(Debug, Clone, Copy)]
pub(crate) struct WallOpening {
    pub side: Side,
    pub span: WallSpan,
    pub kind: PortalKind,
}

/// What a region's mesh is made of.
pub(crate) struct RegionInput<'a> {
    pub rect: Rect,
    pub floor_z: f64,
    pub height_m: f64,
    pub floor: FloorFinish,
    pub wall: Swatch,
    pub openings: &'a [WallOpening],
    /// The room's objects with their house-wide object indices.
    pub items: &'a [(usize, &'a Item)],
}

/// Builds one region's mesh.
pub(crate) fn region_mesh(rng: &mut impl Rng, r: &RegionInput<'_>) -> RegionMesh {
    let mut b = Builder::default();
    floor(&mut b, rng, r);
    walls(&mut b, r);
    for &(index, item) in r.items {
        draw_item(&mut b, rng, item, index, r.floor_z);
    }
    b.mesh
}

fn floor(b: &mut Builder, rng: &mut impl Rng, r: &RegionInput<'_>) {
    let tag = Tag {
        category: Mpcat40::Floor.index() as i32,
        segment: -1,
        material: r.floor.swatch.material.id(),
    };
    let z = r.floor_z;
    let rect = r.rect;
    let c = r.floor.swatch.rgb;
    let up = [0.0, 0.0, 1.0];
    let piece = |b: &mut Builder, p: Rect, color: [u8; 3]| {
        // Rounding can leave a sliver of a tile at the room's edge, flat once in f32.
        if p.w() < MIN_EXTENT_M || p.h() < MIN_EXTENT_M {
            return;
        }
        b.quad(
            [
                [p.x0, p.y0, z],
                [p.x1, p.y0, z],
                [p.x1, p.y1, z],
                [p.x0, p.y1, z],
            ],
            up,
            color,
            tag,
        );
    };
    match r.floor.pattern {
        Pattern::Plain => piece(b, rect, c),
        Pattern::Tiles { size_m } => {
            let size = size_m.max((rect.area() / MAX_FLOOR_PIECES).sqrt());
            let nx = (rect.w() / size - 1e-9).ceil().max(1.0) as usize;
            let ny = (rect.h() / size - 1e-9).ceil().max(1.0) as usize;
            let alt = shade(c, 0.9);
            for j in 0..ny {
                for i in 0..nx {
                    let p = Rect::new(
                        rect.x0 + i as f64 * size,
                        rect.y0 + j as f64 * size,
                        (rect.x0 + (i + 1) as f64 * size).min(rect.x1),
                        (rect.y0 + (j + 1) as f64 * size).min(rect.y1),
                    );
                    piece(b, p, if (i + j) % 2 == 0 { c } else { alt });
                }
            }
        }
        Pattern::Planks { width_m } => {
            // Planks run along the longer side; their count is capped like tiles.
            let along_x = rect.w() >= rect.h();
            let short = rect.min_side();
            let width = width_m.max(short * short.max(1.0) / MAX_FLOOR_PIECES * 4.0);
            let n = (short / width - 1e-9).ceil().max(1.0) as usize;
            for k in 0..n {
                let s0 = k as f64 * width;
                let s1 = ((k + 1) as f64 * width).min(short);
                let p = if along_x {
                    Rect::new(rect.x0, rect.y0 + s0, rect.x1, rect.y0 + s1)
                } else {
                    Rect::new(rect.x0 + s0, rect.y0, rect.x0 + s1, rect.y1)
                };
                let f = rng.random_range(0.88..1.06);
                piece(b, p, shade(c, f));
            }
        }
    }
}

fn walls(b: &mut Builder, r: &RegionInput<'_>) {
    let tag = Tag {
        category: Mpcat40::Wall.index() as i32,
        segment: -1,
        material: Material::Paint.id(),
    };
    let t = WALL_HALF_M;
    let (z0, z1) = (r.floor_z, r.floor_z + r.height_m);
    let side_c = r.wall.rgb;
    let top_c = shade(side_c, 0.45);
    let rect = r.rect;
    for side in Side::ALL {
        // The wall's extent along itself; the east and west walls stop short of the corners
        // the south and north walls already fill.
        let (lo, hi) = if side.along_x() {
            (rect.x0, rect.x1)
        } else {
            (rect.y0 + t, rect.y1 - t)
        };
        let piece = |s0: f64, s1: f64| match side {
            Side::South => Rect::new(s0, rect.y0, s1, rect.y0 + t),
            Side::North => Rect::new(s0, rect.y1 - t, s1, rect.y1),
            Side::West => Rect::new(rect.x0, s0, rect.x0 + t, s1),
            Side::East => Rect::new(rect.x1 - t, s0, rect.x1, s1),
        };
        let mut gaps: Vec<(f64, f64, PortalKind)> = r
            .openings
            .iter()
            .filter(|o| o.side == side)
            .map(|o| (o.span.s0.max(lo), o.span.s1.min(hi), o.kind))
            .filter(|g| g.1 > g.0)
            .collect();
        gaps.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut at = lo;
        for &(g0, g1, kind) in &gaps {
            if g0 > at {
                b.aabox(&piece(at, g0), z0, z1, top_c, side_c, tag);
            }
            if kind == PortalKind::Door && z1 > z0 + DOOR_HEIGHT_M {
                b.aabox(&piece(g0, g1), z0 + DOOR_HEIGHT_M, z1, top_c, side_c, tag);
            }
            at = at.max(g1);
        }
        if hi > at {
            b.aabox(&piece(at, hi), z0, z1, top_c, side_c, tag);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth::palette as pal;

    fn cross(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    }

    /// Every face winds counter-clockwise around its normal.
    pub(crate) fn check_winding(m: &RegionMesh) {
        for f in &m.faces {
            let [a, b, c] = f.vertices.map(|i| m.vertices[i as usize]);
            let e1 = [0, 1, 2].map(|k| b.position[k] - a.position[k]);
            let e2 = [0, 1, 2].map(|k| c.position[k] - a.position[k]);
            let n = cross(e1, e2);
            let dot: f32 = (0..3).map(|k| n[k] * a.normal[k]).sum();
            assert!(dot > 0.0, "{f:?}");
        }
    }

    #[test]
    fn boxes_and_prisms_wind_outward() {
        let mut b = Builder::default();
        let tag = Tag {
            category: 5,
            segment: 3,
            material: 1,
        };
        b.block(&Rect::new(0.0, 0.0, 1.0, 2.0), 0.0, 1.0, [1, 2, 3], tag);
        b.prism([3.0, 3.0], 0.5, 0.3, 0.0, 1.0, 8, [1, 2, 3], tag);
        assert_eq!(b.mesh.faces.len(), 10 + 8 + 16);
        check_winding(&b.mesh);
    }

    #[test]
    fn walls_leave_door_openings() {
        use rand::SeedableRng;
        let rect = Rect::new(0.0, 0.0, 4.0, 3.0);
        let span = WallSpan {
            along_x: true,
            c: 0.0,
            s0: 1.0,
            s1: 2.0,
        };
        let openings = [WallOpening {
            side: Side::South,
            span,
            kind: PortalKind::Door,
        }];
        let r = RegionInput {
            rect,
            floor_z: 0.0,
            height_m: 2.7,
            floor: FloorFinish {
                swatch: pal::pick(&mut rand_chacha::ChaCha8Rng::seed_from_u64(0), pal::WOOD),
                pattern: Pattern::Plain,
            },
            wall: pal::wall_paint(&mut rand_chacha::ChaCha8Rng::seed_from_u64(0)),
            openings: &openings,
            items: &[],
        };
        let m = region_mesh(&mut rand_chacha::ChaCha8Rng::seed_from_u64(0), &r);
        check_winding(&m);
        // No wall vertex below the lintel inside the door opening.
        for f in m.faces.iter().filter(|f| f.category_id == 1) {
            for &v in &f.vertices {
                let p = m.vertices[v as usize].position;
                let inside = p[0] > 1.0 + 1e-4 && p[0] < 2.0 - 1e-4 && p[1] < 0.06;
                assert!(!(inside && p[2] < DOOR_HEIGHT_M as f32 - 1e-4), "{p:?}");
            }
        }
        assert!(m.faces.iter().all(|f| f.segment_id == -1));
    }
}
