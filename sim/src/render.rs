//! Top-down views of a floor: an orthographic, z-buffered software rasteriser of the region
//! meshes seen from above with the ceiling cut away, vertex colours interpolated and shaded with
//! a fixed light (Lambert).
//!
//! A region's view is square and framed on its footprint with a margin; it shows every mesh of
//! the floor that falls in the frame, so neighbouring rooms show through doors. The floor map
//! frames the whole floor and keeps its aspect. Output is deterministic to the byte: each view is
//! drawn by one thread in a fixed triangle order (ties in depth keep the first triangle drawn),
//! so the thread count changes nothing.
//!
//! Its shortcuts change no byte (this module's tests): rows are walked only over the span the
//! exact edge tests can pass, four pixels of a row are tested at a time with the same
//! operations per lane as one pixel alone, shading is deferred and done four pixels at a time
//! where they show one triangle, and colours are rounded without libm.

use std::collections::BTreeMap;

use rayon::prelude::*;
use scenes::{Floor, Mpcat40, RegionMesh};
use wide::{f32x4, u32x4};

use crate::error::SimError;
use crate::geometry::{
    Bounds2, clip_z, cross, dot, face_category, face_corners, ground_z, mesh_floor_z, norm, sub,
};
use crate::image::RgbImage;

/// The most times a floor's triangles may cover its map seen from above: a scanned or
/// generated floor's cover it a few times (floor, furniture tops), and each time costs a pass
/// over every view's pixels.
pub const MAX_COVERAGE: f64 = 1000.0;

/// How views are framed and shaded.
#[derive(Debug, Clone, PartialEq)]
pub struct ViewConfig {
    /// A region view's width and height, pixels. Default 224 (CLIP's input size).
    pub size_px: u32,
    /// The margin around a region's footprint box in its view, metres. Default 0.3.
    pub margin_m: f64,
    /// The longer side of the floor map, pixels. Default 1024.
    pub map_size_px: u32,
    /// The margin around the floor in the map, metres. Default 0.5.
    pub map_margin_m: f64,
    /// Geometry higher than this above its region's floor is cut away, metres. Default 2.0.
    pub cut_height_m: f64,
    /// The colour where no geometry is seen (sRGB). Default black.
    pub background: [u8; 3],
    /// The direction toward the light (need not be normalised). Default (0.3, 0.5, 1.0): high,
    /// from the upper right of the image.
    pub light_dir: [f64; 3],
    /// The share of light that reaches every surface regardless of its orientation, 0 to 1.
    /// Default 0.4.
    pub ambient: f64,
}

impl Default for ViewConfig {
    fn default() -> Self {
        ViewConfig {
            size_px: 224,
            margin_m: 0.3,
            map_size_px: 1024,
            map_margin_m: 0.5,
            cut_height_m: 2.0,
            background: [0, 0, 0],
            light_dir: [0.3, 0.5, 1.0],
            ambient: 0.4,
        }
    }
}

impl ViewConfig {
    fn validate(&self) -> Result<(), SimError> {
        for (field, v) in [
            ("ViewConfig::size_px", self.size_px),
            ("ViewConfig::map_size_px", self.map_size_px),
        ] {
            if v == 0 || v > 16384 {
                return Err(SimError::config(field, v, "1 to 16384 pixels"));
            }
        }
        SimError::check_non_negative(&[
            ("ViewConfig::margin_m", self.margin_m),
            ("ViewConfig::map_margin_m", self.map_margin_m),
        ])?;
        if !self.cut_height_m.is_finite() {
            return Err(SimError::config(
                "ViewConfig::cut_height_m",
                self.cut_height_m,
                "a finite height",
            ));
        }
        if !(0.0..=1.0).contains(&self.ambient) {
            return Err(SimError::config(
                "ViewConfig::ambient",
                self.ambient,
                "a share from 0 to 1",
            ));
        }
        let l = self.light_dir;
        let n = norm(l);
        if !(n.is_finite() && n > 0.0) {
            return Err(SimError::config(
                "ViewConfig::light_dir",
                format!("{l:?}"),
                "a finite, non-zero direction",
            ));
        }
        Ok(())
    }
}

/// An orthographic window onto the floor plane: what a view shows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// The x of the image's left edge, metres.
    pub x_min_m: f64,
    /// The y of the image's top edge, metres (y grows up the image).
    pub y_max_m: f64,
    /// The side of a pixel, metres.
    pub m_per_px: f64,
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
}

impl Frame {
    /// The pixel (column, row) holding a floor point, or `None` outside the image.
    pub fn world_to_pixel(&self, x_m: f64, y_m: f64) -> Option<(u32, u32)> {
        let c = ((x_m - self.x_min_m) / self.m_per_px).floor();
        let r = ((self.y_max_m - y_m) / self.m_per_px).floor();
        (c >= 0.0 && r >= 0.0 && c < f64::from(self.width) && r < f64::from(self.height))
            .then_some((c as u32, r as u32))
    }

    /// The floor point at a pixel's centre.
    pub fn pixel_to_world(&self, col: u32, row: u32) -> [f64; 2] {
        [
            self.x_min_m + (f64::from(col) + 0.5) * self.m_per_px,
            self.y_max_m - (f64::from(row) + 0.5) * self.m_per_px,
        ]
    }

    fn bounds(&self) -> [[f32; 2]; 2] {
        let x1 = self.x_min_m + f64::from(self.width) * self.m_per_px;
        let y0 = self.y_max_m - f64::from(self.height) * self.m_per_px;
        [
            [self.x_min_m as f32, y0 as f32],
            [x1 as f32, self.y_max_m as f32],
        ]
    }
}

/// A triangle ready to draw: corners (x, y, z) and shaded corner colours (0 to 255).
#[derive(Debug, Clone, Copy)]
struct Tri {
    p: [[f32; 3]; 3],
    c: [[f32; 3]; 3],
}

/// A run of consecutive triangles with their horizontal bounds, for culling.
#[derive(Debug, Clone, Copy)]
struct Chunk {
    start: usize,
    end: usize,
    min: [f32; 2],
    max: [f32; 2],
}

const CHUNK: usize = 64;

/// A floor's meshes prepared for drawing from above: ceiling removed, cut at the cut height,
/// shaded. Prepare once, draw many views.
#[derive(Debug, Clone)]
pub struct TopDownScene {
    tris: Vec<Tri>,
    chunks: Vec<Chunk>,
    /// Region index -> its view's frame.
    region_frames: BTreeMap<usize, Frame>,
    map_frame: Frame,
    background: [u8; 3],
}

impl TopDownScene {
    /// Prepares the meshes of a floor (keyed by region index) for drawing.
    pub fn new(
        floor: &Floor,
        meshes: &BTreeMap<usize, RegionMesh>,
        config: &ViewConfig,
    ) -> Result<Self, SimError> {
        config.validate()?;
        let ground = ground_z(floor).unwrap_or(0.0);
        let regions: BTreeMap<usize, &scenes::Region> =
            floor.regions.iter().map(|r| (r.index, r)).collect();
        let l = config.light_dir;
        let ln = norm(l);
        let light = l.map(|v| v / ln);

        let mut tris = Vec::new();
        let mut chunks = Vec::new();
        let mut extent = Bounds2::empty();
        for (&index, mesh) in meshes {
            let floor_z = mesh_floor_z(floor, &regions, index, ground)?;
            let cut = floor_z + config.cut_height_m;
            let first = tris.len();
            for face in &mesh.faces {
                if face_category(face.category_id) == Some(Mpcat40::Ceiling) {
                    continue;
                }
                let Some(t) = face_corners(mesh, face) else {
                    continue;
                };
                let n = cross(sub(t[1], t[0]), sub(t[2], t[0]));
                let len = norm(n);
                // Seen from straight above, a face whose normal has no z part covers no pixel
                // (|n.z| is twice its projected area).
                if n[2].abs() < 1e-12 {
                    continue;
                }
                // Faces are lit from the side the camera sees.
                let s = if n[2] < 0.0 { -1.0 / len } else { 1.0 / len };
                let lambert = dot(n, light) * s;
                let shade = (config.ambient + (1.0 - config.ambient) * lambert.max(0.0)) as f32;
                let poly: Vec<([f64; 3], [f32; 3])> = (0..3)
                    .map(|k| {
                        let v = &mesh.vertices[face.vertices[k] as usize];
                        (
                            t[k],
                            [
                                f32::from(v.color[0]) * shade,
                                f32::from(v.color[1]) * shade,
                                f32::from(v.color[2]) * shade,
                            ],
                        )
                    })
                    .collect();
                let poly = if t.iter().any(|p| p[2] > cut) {
                    clip_z(&poly, cut, true)
                } else {
                    poly
                };
                if poly.len() < 3 {
                    continue;
                }
                for k in 1..poly.len() - 1 {
                    let corners = [poly[0], poly[k], poly[k + 1]];
                    tris.push(Tri {
                        p: corners.map(|(p, _)| [p[0] as f32, p[1] as f32, p[2] as f32]),
                        c: corners.map(|(_, c)| c),
                    });
                    for (p, _) in corners {
                        extent.add([p[0], p[1]]);
                    }
                }
            }
            // Consecutive faces of a scanned mesh lie close together, so runs of them make
            // tight boxes for culling.
            let mut start = first;
            while start < tris.len() {
                let end = (start + CHUNK).min(tris.len());
                let mut min = [f32::INFINITY; 2];
                let mut max = [f32::NEG_INFINITY; 2];
                for t in &tris[start..end] {
                    for p in &t.p {
                        for k in 0..2 {
                            min[k] = min[k].min(p[k]);
                            max[k] = max[k].max(p[k]);
                        }
                    }
                }
                chunks.push(Chunk {
                    start,
                    end,
                    min,
                    max,
                });
                start = end;
            }
        }

        let mut region_frames = BTreeMap::new();
        for region in &floor.regions {
            let mut b = Bounds2::empty();
            if region.footprint.len() >= 3 {
                for &p in &region.footprint {
                    b.add(p);
                }
            }
            if b.is_empty() {
                b.add([region.bbox.min[0], region.bbox.min[1]]);
                b.add([region.bbox.max[0], region.bbox.max[1]]);
            }
            if b.is_empty() {
                return Err(SimError::EmptyFloor {
                    scan_id: floor.scan_id.clone(),
                    level: floor.level.index,
                    reason: format!(
                        "region {} has neither a footprint nor a finite box to frame its view",
                        region.index
                    ),
                });
            }
            for &p in &region.footprint {
                extent.add(p);
            }
            let side = (b.max[0] - b.min[0]).max(b.max[1] - b.min[1]) + 2.0 * config.margin_m;
            let side = side.max(0.01);
            let c = [0.5 * (b.min[0] + b.max[0]), 0.5 * (b.min[1] + b.max[1])];
            region_frames.insert(
                region.index,
                Frame {
                    x_min_m: c[0] - 0.5 * side,
                    y_max_m: c[1] + 0.5 * side,
                    m_per_px: side / f64::from(config.size_px),
                    width: config.size_px,
                    height: config.size_px,
                },
            );
        }
        if extent.is_empty() {
            return Err(SimError::EmptyFloor {
                scan_id: floor.scan_id.clone(),
                level: floor.level.index,
                reason: "no footprint and no visible triangle to draw".into(),
            });
        }
        let w = extent.max[0] - extent.min[0] + 2.0 * config.map_margin_m;
        let h = extent.max[1] - extent.min[1] + 2.0 * config.map_margin_m;
        let m_per_px = (w.max(h) / f64::from(config.map_size_px)).max(1e-6);
        let map_frame = Frame {
            x_min_m: extent.min[0] - config.map_margin_m,
            y_max_m: extent.max[1] + config.map_margin_m,
            m_per_px,
            width: ((w / m_per_px).round() as u32).clamp(1, config.map_size_px),
            height: ((h / m_per_px).round() as u32).clamp(1, config.map_size_px),
        };
        // The rasteriser's work grows with the area the triangles cover: bounded, so that a
        // hostile mesh is refused at once instead of taking minutes a view.
        let covered_m2: f64 = tris
            .iter()
            .map(|t| {
                let [a, b, c] = t.p.map(|p| [f64::from(p[0]), f64::from(p[1])]);
                0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])).abs()
            })
            .sum();
        let coverage = covered_m2 / (w * h).max(1e-12);
        if coverage > MAX_COVERAGE {
            return Err(SimError::Overdrawn {
                scan_id: floor.scan_id.clone(),
                level: floor.level.index,
                coverage,
                limit: MAX_COVERAGE,
            });
        }
        Ok(TopDownScene {
            tris,
            chunks,
            region_frames,
            map_frame,
            background: config.background,
        })
    }

    /// The frame of a region's view, or `None` for a region not on the floor.
    pub fn region_frame(&self, region: usize) -> Option<Frame> {
        self.region_frames.get(&region).copied()
    }

    /// The frame of the floor map.
    pub fn map_frame(&self) -> Frame {
        self.map_frame
    }

    /// The regions that have a view, by index.
    pub fn regions(&self) -> impl Iterator<Item = usize> + '_ {
        self.region_frames.keys().copied()
    }

    /// How many triangles are drawn (after cutting).
    pub fn triangle_count(&self) -> usize {
        self.tris.len()
    }

    /// Draws the floor as seen in `frame`.
    ///
    /// Deferred shading: the rasteriser keeps, per pixel, the depth and which triangle won
    /// there with its barycentric weights; each pixel's colour is computed once at the end from
    /// those, so pixels drawn over (a floor under furniture) cost no colour work. The weights
    /// and the colour sums are the same operations in the same order as shading each triangle
    /// as it is drawn, so the image is too.
    pub fn render(&self, frame: &Frame) -> RgbImage {
        let (w, h) = (frame.width as usize, frame.height as usize);
        SCRATCH.with(|scratch| {
            let mut buffers = scratch.borrow_mut();
            buffers.reset(w * h);
            self.render_into(frame, &mut buffers)
        })
    }

    /// [`TopDownScene::render`] with the caller's (reset) per-pixel buffers.
    fn render_into(&self, frame: &Frame, buffers: &mut Buffers) -> RgbImage {
        let (w, h) = (frame.width as usize, frame.height as usize);
        let [fmin, fmax] = frame.bounds();
        let inv = (1.0 / frame.m_per_px) as f32;
        let x0 = frame.x_min_m as f32;
        let y1 = frame.y_max_m as f32;
        for chunk in &self.chunks {
            if chunk.max[0] < fmin[0]
                || chunk.min[0] > fmax[0]
                || chunk.max[1] < fmin[1]
                || chunk.min[1] > fmax[1]
            {
                continue;
            }
            for (index, t) in self.tris[chunk.start..chunk.end].iter().enumerate() {
                // Pixel coordinates: column right, row down.
                let q = t.p.map(|p| [(p[0] - x0) * inv, (y1 - p[1]) * inv, p[2]]);
                raster((w, h), buffers, &q, (chunk.start + index) as u32);
            }
        }
        let mut img = RgbImage::filled(frame.width, frame.height, self.background);
        shade(&self.tris, buffers, &mut img.pixels);
        img
    }

    /// Draws a region's view, or `None` for a region not on the floor.
    pub fn render_region(&self, region: usize) -> Option<RgbImage> {
        self.region_frame(region).map(|f| self.render(&f))
    }

    /// Draws the floor map.
    pub fn render_map(&self) -> RgbImage {
        self.render(&self.map_frame)
    }
}

/// The rasteriser's per-pixel state: the depth, and which triangle shows there (its index,
/// with [`SWAPPED`] set when its corners 1 and 2 were swapped to turn it counter-clockwise) with
/// its barycentric weights of the first and second corner. Arrays of one field each, so the
/// inner loop is branch-free selects over contiguous memory.
struct Buffers {
    depth: Vec<f32>,
    tri: Vec<u32>,
    l0: Vec<f32>,
    l1: Vec<f32>,
}

/// No triangle: the background shows.
const NO_TRIANGLE: u32 = u32::MAX;
/// The bit of a triangle index that says its corners 1 and 2 were swapped.
const SWAPPED: u32 = 1 << 31;

impl Buffers {
    /// Empty buffers for `n` pixels, keeping the memory of earlier renders (a fresh allocation
    /// per view cost a tenth of its time in page faults).
    fn reset(&mut self, n: usize) {
        self.depth.clear();
        self.depth.resize(n, f32::NEG_INFINITY);
        self.tri.clear();
        self.tri.resize(n, NO_TRIANGLE);
        self.l0.clear();
        self.l0.resize(n, 0.0);
        self.l1.clear();
        self.l1.resize(n, 0.0);
    }
}

thread_local! {
    /// Each thread's per-pixel buffers, reused from view to view.
    static SCRATCH: std::cell::RefCell<Buffers> = const {
        std::cell::RefCell::new(Buffers {
            depth: Vec::new(),
            tri: Vec::new(),
            l0: Vec::new(),
            l1: Vec::new(),
        })
    };
}

/// Rasterises triangle `tri` (below 2^31), given in pixel coordinates (x right, y down, z up) of
/// a `size` image, into the pixels where it is higher than what the depth buffer holds.
fn raster(size: (usize, usize), buf: &mut Buffers, q: &[[f32; 3]; 3], tri: u32) {
    let (w, h) = size;
    let (a, mut b, mut cc) = (q[0], q[1], q[2]);
    let edge = |a: [f32; 3], b: [f32; 3], px: f32, py: f32| {
        (b[0] - a[0]) * (py - a[1]) - (b[1] - a[1]) * (px - a[0])
    };
    let mut area = edge(a, b, cc[0], cc[1]);
    let swapped = area < 0.0;
    if swapped {
        std::mem::swap(&mut b, &mut cc);
        area = -area;
    }
    let id = if swapped { tri | SWAPPED } else { tri };
    // NaN areas (degenerate input) are skipped too.
    if area.is_nan() || area <= 1e-12 {
        return;
    }
    let xmin = a[0].min(b[0]).min(cc[0]);
    let xmax = a[0].max(b[0]).max(cc[0]);
    let ymin = a[1].min(b[1]).min(cc[1]);
    let ymax = a[1].max(b[1]).max(cc[1]);
    // Pixel centres at (i + 0.5, j + 0.5) inside the box.
    let i0 = (xmin - 0.5).ceil().max(0.0);
    let i1 = (xmax - 0.5).floor().min(w as f32 - 1.0);
    let j0 = (ymin - 0.5).ceil().max(0.0);
    let j1 = (ymax - 0.5).floor().min(h as f32 - 1.0);
    if !(i0 <= i1 && j0 <= j1) {
        return;
    }
    let (i0, i1, j0, j1) = (i0 as usize, i1 as usize, j0 as usize, j1 as usize);
    let inv_area = 1.0 / area;
    // Barycentric weights of a, b, c: the edge functions of the opposite edges, stepped along
    // rows and columns by their constant differences.
    let dx0 = -(cc[1] - b[1]);
    let dx1 = -(a[1] - cc[1]);
    let dx2 = -(b[1] - a[1]);
    let px0 = i0 as f32 + 0.5;
    let span = i1 - i0;
    for j in j0..=j1 {
        let py = j as f32 + 0.5;
        // Evaluated from the row start with one multiply per pixel (not accumulated), so
        // rounding cannot drift along a row and open cracks between neighbouring triangles.
        let r0 = edge(b, cc, px0, py);
        let r1 = edge(cc, a, px0, py);
        let r2 = edge(a, b, px0, py);
        let Some((lo, hi)) = row_span([(r0, dx0), (r1, dx1), (r2, dx2)], span) else {
            continue;
        };
        let row = j * w;
        let (start, end) = (row + i0 + lo, row + i0 + hi + 1);
        let row_edges = [(r0, dx0), (r1, dx1), (r2, dx2)];
        raster_run(
            buf,
            start..end,
            lo,
            row_edges,
            inv_area,
            [a[2], b[2], cc[2]],
            id,
        );
    }
}

/// The pixels `run` of one row, the first at offset `lo` from the row start: each takes the
/// triangle where all three edge functions `r + offset * dx` are non-negative and its height is
/// above the depth buffer's. Four pixels at a time, with the same operations in the same order
/// on each lane as one pixel alone (the rest one by one), so the buffers end the same.
fn raster_run(
    buf: &mut Buffers,
    run: std::ops::Range<usize>,
    lo: usize,
    edges: [(f32, f32); 3],
    inv_area: f32,
    heights: [f32; 3],
    id: u32,
) {
    let [(r0, dx0), (r1, dx1), (r2, dx2)] = edges;
    let [za, zb, zc] = heights;
    let (depth, rest_d) = buf.depth[run.clone()].as_chunks_mut::<4>();
    let (tris, rest_t) = buf.tri[run.clone()].as_chunks_mut::<4>();
    let (l0s, rest_0) = buf.l0[run.clone()].as_chunks_mut::<4>();
    let (l1s, rest_1) = buf.l1[run].as_chunks_mut::<4>();
    // Pixel offsets from the row start, counted in f32: exact, as they stay below 2^24.
    let lanes = f32x4::new([0.0, 1.0, 2.0, 3.0]);
    let zero = f32x4::splat(0.0);
    let one = f32x4::splat(1.0);
    let (vr0, vr1, vr2) = (f32x4::splat(r0), f32x4::splat(r1), f32x4::splat(r2));
    let (vdx0, vdx1, vdx2) = (f32x4::splat(dx0), f32x4::splat(dx1), f32x4::splat(dx2));
    let vinv = f32x4::splat(inv_area);
    let (vza, vzb, vzc) = (f32x4::splat(za), f32x4::splat(zb), f32x4::splat(zc));
    let vid = u32x4::splat(id);
    let mut first = lo;
    for (((d, t), s0), s1) in depth
        .iter_mut()
        .zip(tris.iter_mut())
        .zip(l0s.iter_mut())
        .zip(l1s.iter_mut())
    {
        let di = f32x4::splat(first as f32) + lanes;
        first += 4;
        let e0 = vr0 + di * vdx0;
        let e1 = vr1 + di * vdx1;
        let e2 = vr2 + di * vdx2;
        let l0 = e0 * vinv;
        let l1 = e1 * vinv;
        let l2 = one - l0 - l1;
        let z = l0 * vza + l1 * vzb + l2 * vzc;
        let old = f32x4::new(*d);
        let win = e0.simd_ge(zero) & e1.simd_ge(zero) & e2.simd_ge(zero) & z.simd_gt(old);
        *d = win.select(z, old).to_array();
        let win_bits: u32x4 = wide::bytemuck::cast(win);
        *t = win_bits.select(vid, u32x4::new(*t)).to_array();
        *s0 = win.select(l0, f32x4::new(*s0)).to_array();
        *s1 = win.select(l1, f32x4::new(*s1)).to_array();
    }
    for (k, (((d, t), s0), s1)) in rest_d
        .iter_mut()
        .zip(rest_t.iter_mut())
        .zip(rest_0.iter_mut())
        .zip(rest_1.iter_mut())
        .enumerate()
    {
        let di = (first + k) as f32;
        let e0 = r0 + di * dx0;
        let e1 = r1 + di * dx1;
        let e2 = r2 + di * dx2;
        let l0 = e0 * inv_area;
        let l1 = e1 * inv_area;
        let l2 = 1.0 - l0 - l1;
        let z = l0 * za + l1 * zb + l2 * zc;
        let win = (e0 >= 0.0) & (e1 >= 0.0) & (e2 >= 0.0) & (z > *d);
        if win {
            *d = z;
            *t = id;
            *s0 = l0;
            *s1 = l1;
        }
    }
}

/// Colours the pixels a triangle won (the rest keep the background already in `pixels`, RGB
/// bytes): each interpolates its triangle's corner colours with the weights the rasteriser kept.
/// Four pixels that show the same triangle are shaded together, with the same operations in
/// the same order on each lane as one pixel alone, so the bytes are the same.
fn shade(tris: &[Tri], buffers: &Buffers, pixels: &mut [u8]) {
    // Neighbouring pixels mostly show the same triangle: its corner colours are looked up again
    // only when the winner changes.
    let mut shown = NO_TRIANGLE;
    let mut corners = [[0.0f32; 3]; 3];
    let mut corners_of = |win: u32| {
        if win != shown {
            let c = &tris[(win & !SWAPPED) as usize].c;
            corners = if win & SWAPPED != 0 {
                [c[0], c[2], c[1]]
            } else {
                [c[0], c[1], c[2]]
            };
            shown = win;
        }
        corners
    };
    let n = pixels.len() / 3;
    let (quads, rest) = pixels.as_chunks_mut::<12>();
    let (wins, rest_w) = buffers.tri[..n].as_chunks::<4>();
    let (l0s, rest_0) = buffers.l0[..n].as_chunks::<4>();
    let (l1s, rest_1) = buffers.l1[..n].as_chunks::<4>();
    for (((px, win), l0), l1) in quads.iter_mut().zip(wins).zip(l0s).zip(l1s) {
        let w0 = win[0];
        if w0 != NO_TRIANGLE && win.iter().all(|&w| w == w0) {
            let [ca, cb, cc] = corners_of(w0);
            let (l0, l1) = (f32x4::new(*l0), f32x4::new(*l1));
            let l2 = f32x4::splat(1.0) - l0 - l1;
            for ch in 0..3 {
                let v = l0 * f32x4::splat(ca[ch])
                    + l1 * f32x4::splat(cb[ch])
                    + l2 * f32x4::splat(cc[ch]);
                for (k, byte) in round_to_u8x4(v).into_iter().enumerate() {
                    px[3 * k + ch] = byte;
                }
            }
        } else {
            let one = px.as_chunks_mut::<3>().0;
            for (((px, &win), &l0), &l1) in one.iter_mut().zip(win).zip(l0).zip(l1) {
                if win != NO_TRIANGLE {
                    shade_pixel(px, corners_of(win), l0, l1);
                }
            }
        }
    }
    let rest = rest.as_chunks_mut::<3>().0;
    for (((px, &win), &l0), &l1) in rest.iter_mut().zip(rest_w).zip(rest_0).zip(rest_1) {
        if win != NO_TRIANGLE {
            shade_pixel(px, corners_of(win), l0, l1);
        }
    }
}

/// One pixel's colour from its triangle's corner colours and weights.
#[inline]
fn shade_pixel(px: &mut [u8; 3], [ca, cb, cc]: [[f32; 3]; 3], l0: f32, l1: f32) {
    let l2 = 1.0 - l0 - l1;
    for ch in 0..3 {
        let v = l0 * ca[ch] + l1 * cb[ch] + l2 * cc[ch];
        px[ch] = round_to_u8(v);
    }
}

/// [`round_to_u8`] of four values, to the bit: the clamp is two compares and selects, so NaN
/// stays NaN through it, and the truncation sends NaN to 0 as the scalar cast does.
#[inline]
fn round_to_u8x4(v: f32x4) -> [u8; 4] {
    let half = (v & f32x4::splat(-0.0)) | f32x4::splat(BELOW_HALF);
    let s = v + half;
    let zero = f32x4::splat(0.0);
    let top = f32x4::splat(255.0);
    let s = s.simd_lt(zero).select(zero, s);
    let s = s.simd_gt(top).select(top, s);
    s.trunc_int().to_array().map(|i| i as u8)
}

/// The largest f32 below one half: added with a value's sign and truncated, it rounds half away
/// from zero ([`round_to_u8`]).
const BELOW_HALF: f32 = 0.499_999_97;

/// `v.round().clamp(0.0, 255.0) as u8` to the bit, without a call into libm or a branch: the
/// default x86-64 target has no rounding instruction, and `roundf` took a quarter of a view's
/// time. Adding the largest f32 below one half, with `v`'s sign, and truncating rounds half
/// away from zero as `f32::round` does (the sum's own rounding carries exactly the halves and
/// above to the next integer); the saturating cast sends NaN to 0 as the cast of NaN does.
#[inline]
fn round_to_u8(v: f32) -> u8 {
    // Clamped before the cast, which gives the same integer as clamping the saturated cast
    // after it (NaN stays NaN and casts to 0), and lets the cast drop most of its range checks.
    (v + BELOW_HALF.copysign(v)).clamp(0.0, 255.0) as u8
}

/// The pixels `lo..=hi` (offsets from the row's first pixel, within `0..=span`) outside which
/// no pixel of a row can pass the edge tests `r + di * dx >= 0` of all three edges, or `None`
/// when none can. Only a bound: the exact tests still decide every pixel inside it, so the
/// image is the same as testing the whole row. Each edge's crossing -r / dx is widened by more
/// than the rounding of the tests (a few ulps of |r| + span |dx|, divided by |dx|, plus two
/// pixels), so a nearly horizontal edge, whose crossing is ill-conditioned, bounds nothing.
fn row_span(edges: [(f32, f32); 3], span: usize) -> Option<(usize, usize)> {
    let (mut lo, mut hi) = (0.0f64, span as f64);
    for (r, dx) in edges {
        let (r, dx) = (f64::from(r), f64::from(dx));
        if dx == 0.0 {
            if r < 0.0 {
                return None;
            }
            continue;
        }
        let slack = (r.abs() + span as f64 * dx.abs()) * 1e-5 / dx.abs() + 2.0;
        let crossing = -r / dx;
        if dx > 0.0 {
            lo = lo.max(crossing - slack);
        } else {
            hi = hi.min(crossing + slack);
        }
    }
    if lo > hi {
        return None;
    }
    // Both are at least 0 here: truncation is the floor, and one more than it bounds the ceiling
    // (the bounds need not be tight).
    Some((lo as usize, (hi as usize + 1).min(span)))
}

/// One view per region of the floor, square and framed on the region's footprint, drawn in
/// parallel; in region index order.
pub fn render_region_views(
    floor: &Floor,
    meshes: &BTreeMap<usize, RegionMesh>,
    config: &ViewConfig,
) -> Result<Vec<(usize, RgbImage)>, SimError> {
    let scene = TopDownScene::new(floor, meshes, config)?;
    let frames: Vec<(usize, Frame)> = scene.region_frames.iter().map(|(&i, &f)| (i, f)).collect();
    Ok(frames
        .par_iter()
        .map(|(i, f)| (*i, scene.render(f)))
        .collect())
}

/// The view of one region.
pub fn render_region_view(
    floor: &Floor,
    meshes: &BTreeMap<usize, RegionMesh>,
    region: usize,
    config: &ViewConfig,
) -> Result<RgbImage, SimError> {
    let scene = TopDownScene::new(floor, meshes, config)?;
    scene
        .render_region(region)
        .ok_or_else(|| SimError::UnknownRegion {
            region,
            scan_id: floor.scan_id.clone(),
            level: floor.level.index,
        })
}

/// The whole floor seen from above, its longer side `config.map_size_px` pixels.
pub fn render_floor_map(
    floor: &Floor,
    meshes: &BTreeMap<usize, RegionMesh>,
    config: &ViewConfig,
) -> Result<RgbImage, SimError> {
    Ok(TopDownScene::new(floor, meshes, config)?.render_map())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The edge values of the colour rounding: specials, every f32 near the half-integers of
    /// the colour range, and a sweep of the range.
    fn rounding_inputs() -> Vec<f32> {
        let mut specials = vec![
            0.0f32,
            -0.0,
            0.5,
            -0.5,
            1.5,
            2.5,
            254.5,
            255.49998,
            255.5,
            -0.49999997,
            0.49999997,
            1e9,
            -1e9,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            f32::MAX,
            f32::MIN,
            8388609.0,
        ];
        // Every f32 near the half-integers of the colour range, and a sweep of the range.
        for k in -2..=258 {
            let h = k as f32 + 0.5;
            let mut x = h;
            for _ in 0..4 {
                x = f32::from_bits(x.to_bits() - 1);
            }
            for _ in 0..9 {
                specials.push(x);
                specials.push(-x);
                x = f32::from_bits(x.to_bits() + 1);
            }
        }
        specials.extend((0..100_000).map(|i| -10.0 + i as f32 * 0.0027));
        specials
    }

    #[test]
    fn round_to_u8_is_round_then_clamp_to_the_bit() {
        for v in rounding_inputs() {
            assert_eq!(round_to_u8(v), v.round().clamp(0.0, 255.0) as u8, "{v:?}");
        }
    }

    #[test]
    fn four_lanes_round_as_one_does() {
        let inputs = rounding_inputs();
        // Every input in every lane, beside the others.
        for offset in 0..4 {
            for quad in inputs[offset..].chunks_exact(4) {
                let lanes = [quad[0], quad[1], quad[2], quad[3]];
                assert_eq!(
                    round_to_u8x4(f32x4::new(lanes)),
                    lanes.map(round_to_u8),
                    "{lanes:?}"
                );
            }
        }
    }

    #[test]
    fn shading_four_pixels_at_a_time_gives_the_bytes_of_one_at_a_time() {
        let mut next = uniform(0x5851_f42d_4c95_7f2d);
        let tris: Vec<Tri> = (0..5)
            .map(|_| Tri {
                p: [[0.0; 3]; 3],
                c: std::array::from_fn(|_| std::array::from_fn(|_| (next() + 1.0) * 128.0)),
            })
            .collect();
        for case in 0..400 {
            // Runs of one winner of every length, background and swapped corners among them,
            // over images whose pixel count is not a multiple of four.
            let n = 37 + case % 11;
            let mut tri = Vec::with_capacity(n);
            while tri.len() < n {
                let run = 1 + (next().abs() * 9.0) as usize;
                let pick = (next().abs() * 6.0) as u32;
                let win = match pick {
                    5.. => NO_TRIANGLE,
                    t if next() < 0.0 => t | SWAPPED,
                    t => t,
                };
                tri.extend(std::iter::repeat_n(win, run.min(n - tri.len())));
            }
            let buffers = Buffers {
                depth: vec![0.0; n],
                tri,
                l0: (0..n).map(|_| next() * 1.2).collect(),
                l1: (0..n).map(|_| next() * 1.2).collect(),
            };
            let mut fast = vec![7u8; 3 * n];
            shade(&tris, &buffers, &mut fast);
            let mut slow = vec![7u8; 3 * n];
            for (k, px) in slow.chunks_exact_mut(3).enumerate() {
                let win = buffers.tri[k];
                if win == NO_TRIANGLE {
                    continue;
                }
                let c = &tris[(win & !SWAPPED) as usize].c;
                let [ca, cb, cc] = if win & SWAPPED != 0 {
                    [c[0], c[2], c[1]]
                } else {
                    [c[0], c[1], c[2]]
                };
                let (l0, l1) = (buffers.l0[k], buffers.l1[k]);
                let l2 = 1.0 - l0 - l1;
                for ch in 0..3 {
                    px[ch] = (l0 * ca[ch] + l1 * cb[ch] + l2 * cc[ch])
                        .round()
                        .clamp(0.0, 255.0) as u8;
                }
            }
            assert_eq!(fast, slow, "case {case}");
        }
    }

    /// A xorshift stream of numbers in [-1, 1) from a non-zero seed.
    fn uniform(seed: u64) -> impl FnMut() -> f32 {
        let mut state = seed;
        move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 1.0
        }
    }

    #[test]
    fn a_row_span_holds_every_pixel_that_passes() {
        // Edges of every slope, nearly horizontal ones included: no pixel that passes the exact
        // tests lies outside the span.
        let mut next = uniform(0x2545_f491_4f6c_dd1d);
        let span = 223;
        for _ in 0..20_000 {
            let scale = [1e-6f32, 1e-3, 1.0, 300.0][(next().abs() * 3.99) as usize];
            let edges: [(f32, f32); 3] = std::array::from_fn(|_| (next() * 300.0, next() * scale));
            let passes = |di: usize| edges.iter().all(|&(r, dx)| r + di as f32 * dx >= 0.0);
            let inside: Vec<usize> = (0..=span).filter(|&d| passes(d)).collect();
            match row_span(edges, span) {
                Some((lo, hi)) => {
                    assert!(inside.iter().all(|&d| lo <= d && d <= hi), "{edges:?}")
                }
                None => assert!(inside.is_empty(), "{edges:?}"),
            }
        }
    }

    #[test]
    fn a_run_four_pixels_at_a_time_fills_the_buffers_as_pixel_by_pixel() {
        let mut next = uniform(0x9e37_79b9_7f4a_7c15);
        for case in 0..5_000 {
            // Runs of every length around the four lanes, at offsets of every residue.
            let len = case % 19;
            let lo = (case / 19) % 7;
            let n = lo + len + 3;
            let edges: [(f32, f32); 3] = std::array::from_fn(|_| (next() * 4.0, next()));
            let inv_area = 1.0 + next().abs();
            let heights = [next(), next(), next()];
            let mut simd = Buffers {
                depth: (0..n).map(|_| next() * 0.5).collect(),
                tri: (0..n as u32).collect(),
                l0: (0..n).map(|_| next()).collect(),
                l1: (0..n).map(|_| next()).collect(),
            };
            let mut scalar = Buffers {
                depth: simd.depth.clone(),
                tri: simd.tri.clone(),
                l0: simd.l0.clone(),
                l1: simd.l1.clone(),
            };
            raster_run(&mut simd, lo..lo + len, lo, edges, inv_area, heights, 7);
            // The one-pixel reference: the tests and sums in the order the loop used to make
            // them, the offset counted from the row start.
            let [(r0, dx0), (r1, dx1), (r2, dx2)] = edges;
            for k in lo..lo + len {
                let di = k as f32;
                let (e0, e1, e2) = (r0 + di * dx0, r1 + di * dx1, r2 + di * dx2);
                let (l0, l1) = (e0 * inv_area, e1 * inv_area);
                let l2 = 1.0 - l0 - l1;
                let z = l0 * heights[0] + l1 * heights[1] + l2 * heights[2];
                if e0 >= 0.0 && e1 >= 0.0 && e2 >= 0.0 && z > scalar.depth[k] {
                    scalar.depth[k] = z;
                    scalar.tri[k] = 7;
                    scalar.l0[k] = l0;
                    scalar.l1[k] = l1;
                }
            }
            let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&simd.depth), bits(&scalar.depth), "case {case}");
            assert_eq!(simd.tri, scalar.tri, "case {case}");
            assert_eq!(bits(&simd.l0), bits(&scalar.l0), "case {case}");
            assert_eq!(bits(&simd.l1), bits(&scalar.l1), "case {case}");
        }
    }
}
