//! The `.house` writer: records to text, one record a line, in file order.

use std::fmt::Write as _;

use super::{HouseFile, VERSION_1_0};
use crate::model::Aabb;

/// One record line being built: fields separated by single spaces.
struct Line<'a> {
    out: &'a mut String,
}

impl<'a> Line<'a> {
    fn start(out: &'a mut String, tag: &str) -> Self {
        out.push_str(tag);
        Line { out }
    }

    /// A text field as one token: empty becomes `-`, whitespace inside becomes `#`.
    fn text(&mut self, t: &str) -> &mut Self {
        self.out.push(' ');
        if t.is_empty() {
            self.out.push('-');
        } else if t.chars().any(char::is_whitespace) {
            self.out
                .extend(t.chars().map(|c| if c.is_whitespace() { '#' } else { c }));
        } else {
            self.out.push_str(t);
        }
        self
    }

    fn texts(&mut self, ts: &[String]) -> &mut Self {
        for t in ts {
            self.text(t);
        }
        self
    }

    fn int(&mut self, v: impl std::fmt::Display) -> &mut Self {
        // Writing to a String cannot fail.
        let _ = write!(self.out, " {v}");
        self
    }

    fn float(&mut self, v: f64) -> &mut Self {
        self.out.push(' ');
        push_f64(self.out, v);
        self
    }

    fn floats(&mut self, vs: &[f64]) -> &mut Self {
        for &v in vs {
            self.float(v);
        }
        self
    }

    fn aabb(&mut self, b: &Aabb) -> &mut Self {
        self.floats(&b.min).floats(&b.max)
    }

    fn end(&mut self) {
        self.out.push('\n');
    }
}

/// Writes `v` in the shortest form that parses back to the same value: plain decimals for
/// ordinary magnitudes, exponent notation for very small or very large ones.
pub(crate) fn push_f64(out: &mut String, v: f64) {
    let a = v.abs();
    // Writing to a String cannot fail.
    let _ = if a != 0.0 && !(1e-5..1e16).contains(&a) {
        write!(out, "{v:e}")
    } else {
        write!(out, "{v}")
    };
}

/// The whole file's text.
pub(crate) fn write(hf: &HouseFile) -> String {
    let mut out = String::with_capacity(
        64 + 96
            * (hf.levels.len()
                + hf.regions.len()
                + hf.portals.len()
                + hf.surfaces.len()
                + hf.vertices.len()
                + hf.panoramas.len()
                + hf.categories.len()
                + hf.objects.len()
                + hf.segments.len())
            + 400 * hf.images.len(),
    );
    out.push_str("ASCII");
    Line { out: &mut out }.text(&hf.version).end();

    let h = &hf.header;
    if hf.version == VERSION_1_0 {
        // Version 1.0's header has no segment, object, category or portal counts and no
        // reserved fields before the box.
        Line::start(&mut out, "H")
            .text(&h.name)
            .text(&h.label)
            .int(h.num_images)
            .int(h.num_panoramas)
            .int(h.num_vertices)
            .int(h.num_surfaces)
            .int(h.num_regions)
            .int(h.num_levels)
            .aabb(&h.bbox)
            .texts(&h.trailing)
            .end();
    } else {
        Line::start(&mut out, "H")
            .text(&h.name)
            .text(&h.label)
            .int(h.num_images)
            .int(h.num_panoramas)
            .int(h.num_vertices)
            .int(h.num_surfaces)
            .int(h.num_segments)
            .int(h.num_objects)
            .int(h.num_categories)
            .int(h.num_regions)
            .int(h.num_portals)
            .int(h.num_levels)
            .texts(&h.reserved)
            .aabb(&h.bbox)
            .texts(&h.trailing)
            .end();
    }

    for r in &hf.levels {
        Line::start(&mut out, "L")
            .int(r.level_index)
            .int(r.num_regions)
            .text(&r.label)
            .floats(&r.position)
            .aabb(&r.bbox)
            .texts(&r.trailing)
            .end();
    }
    for r in &hf.regions {
        Line::start(&mut out, "R")
            .int(r.region_index)
            .int(r.level_index)
            .texts(&r.reserved)
            .text(&r.label)
            .floats(&r.position)
            .aabb(&r.bbox)
            .float(r.height)
            .texts(&r.trailing)
            .end();
    }
    for r in &hf.portals {
        Line::start(&mut out, "P")
            .int(r.portal_index)
            .int(r.region0_index)
            .int(r.region1_index)
            .text(&r.label)
            .aabb(&r.bbox)
            .texts(&r.trailing)
            .end();
    }
    for r in &hf.surfaces {
        Line::start(&mut out, "S")
            .int(r.surface_index)
            .int(r.region_index)
            .text(&r.reserved)
            .text(&r.label)
            .floats(&r.position)
            .floats(&r.normal)
            .aabb(&r.bbox)
            .texts(&r.trailing)
            .end();
    }
    for r in &hf.vertices {
        Line::start(&mut out, "V")
            .int(r.vertex_index)
            .int(r.surface_index)
            .text(&r.label)
            .floats(&r.position)
            .floats(&r.normal)
            .texts(&r.trailing)
            .end();
    }
    for r in &hf.panoramas {
        Line::start(&mut out, "P")
            .text(&r.name)
            .int(r.panorama_index)
            .int(r.region_index)
            .text(&r.reserved)
            .floats(&r.position)
            .texts(&r.trailing)
            .end();
    }
    for r in &hf.images {
        Line::start(&mut out, "I")
            .int(r.image_index)
            .int(r.panorama_index)
            .text(&r.name)
            .int(r.camera_index)
            .int(r.yaw_index)
            .floats(&r.extrinsics)
            .floats(&r.intrinsics)
            .int(r.width)
            .int(r.height)
            .floats(&r.position)
            .texts(&r.trailing)
            .end();
    }
    for r in &hf.categories {
        Line::start(&mut out, "C")
            .int(r.category_index)
            .int(r.category_mapping_index)
            .text(&r.category_mapping_name)
            .int(r.mpcat40_index)
            .text(&r.mpcat40_name)
            .texts(&r.trailing)
            .end();
    }
    for r in &hf.objects {
        Line::start(&mut out, "O")
            .int(r.object_index)
            .int(r.region_index)
            .int(r.category_index)
            .floats(&r.position)
            .floats(&r.axis0)
            .floats(&r.axis1)
            .floats(&r.radii)
            .texts(&r.trailing)
            .end();
    }
    for r in &hf.segments {
        Line::start(&mut out, "E")
            .int(r.segment_index)
            .int(r.object_index)
            .int(r.id)
            .float(r.area)
            .floats(&r.position)
            .aabb(&r.bbox)
            .texts(&r.trailing)
            .end();
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floats_read_back_exactly() {
        for v in [
            0.0,
            -0.0,
            1.0,
            -2.5,
            0.1,
            1.0 / 3.0,
            1e-7,
            123456.789,
            1e300,
            -4.2e-300,
            1e16,
        ] {
            let mut s = String::new();
            push_f64(&mut s, v);
            assert_eq!(s.parse::<f64>().unwrap(), v, "{s}");
            assert!(!s.contains(' '));
        }
        let mut s = String::new();
        push_f64(&mut s, 2.0);
        assert_eq!(s, "2");
    }
}
