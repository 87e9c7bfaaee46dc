//! Objects as compositions of boxes and prisms that read from above, one function per shape.

use rand::Rng;

use super::{Builder, Tag, shade};
use crate::synth::furnish::{Item, Shape};
use crate::synth::palette as pal;

/// An object being drawn: its face tags, its size and height range, and its colours.
#[derive(Clone, Copy)]
struct Part<'a> {
    /// The object.
    it: &'a Item,
    /// The tag of its faces in its own colour.
    tag: Tag,
    /// The tag of its faces in its accent colour.
    acc_tag: Tag,
    /// Width (across) and depth (back to front), metres.
    w: f64,
    d: f64,
    /// Half the width and half the depth, metres.
    a2: f64,
    b2: f64,
    /// The height of its base above the level's origin, metres.
    z: f64,
    /// Its height, metres.
    h: f64,
    /// The height of its supporting surface above its base (a seat, a mattress), metres.
    s: f64,
    /// Its colour and accent colour.
    c: [u8; 3],
    ac: [u8; 3],
}

impl Part<'_> {
    /// The rectangle from `a0` to `a1` across and `b0` to `b1` back to front, in the object's
    /// frame.
    fn local(&self, a0: f64, a1: f64, b0: f64, b1: f64) -> super::Rect {
        self.it.local(a0, a1, b0, b1)
    }
}

/// Draws one object at its place; `base` is the room's floor height.
pub(super) fn draw_item(b: &mut Builder, rng: &mut impl Rng, it: &Item, index: usize, base: f64) {
    let tag = Tag {
        category: it.cat.index() as i32,
        segment: index as i32,
        material: it.color.material.id(),
    };
    let acc_tag = Tag {
        material: it.accent.material.id(),
        ..tag
    };
    let (w, d) = (it.width(), it.depth());
    let (a2, b2) = (w / 2.0, d / 2.0);
    let z = base + it.z0;
    let h = it.z1 - it.z0;
    let s = it.support_z - it.z0;
    let c = it.color.rgb;
    let ac = it.accent.rgb;
    let part = Part {
        it,
        tag,
        acc_tag,
        w,
        d,
        a2,
        b2,
        z,
        h,
        s,
        c,
        ac,
    };
    match it.shape {
        Shape::Bed => bed(b, &part),
        Shape::Pillow | Shape::Panel | Shape::Railing => pillow(b, &part),
        Shape::Cabinet => cabinet(b, &part),
        Shape::Shelving => shelving(b, rng, &part),
        Shape::Table | Shape::PoolTable => table(b, &part),
        Shape::Chair => chair(b, &part),
        Shape::Sofa => sofa(b, &part),
        Shape::Counter => counter(b, &part),
        Shape::Sink { pedestal } => sink(b, &part, pedestal),
        Shape::Toilet => toilet(b, &part),
        Shape::Bathtub => bathtub(b, &part),
        Shape::Shower => shower(b, &part),
        Shape::Fridge => fridge(b, &part),
        Shape::Stove => stove(b, &part),
        Shape::Washer => washer(b, &part),
        Shape::Plant => plant(b, &part),
        Shape::Lamp => lamp(b, &part),
        Shape::Pendant => pendant(b, &part),
        Shape::Car => car(b, &part),
        Shape::Stairs => stairs(b, &part),
        Shape::Stairwell => stairwell(b, &part),
        Shape::Stool => stool(b, &part),
        Shape::Treadmill => treadmill(b, &part),
        Shape::Fireplace => fireplace(b, &part),
        Shape::Clothes => clothes(b, rng, &part),
        Shape::Boxes => boxes(b, &part),
        Shape::Bench => bench(b, &part),
        Shape::Tank => tank(b, &part),
        Shape::Block => block(b, &part),
    }
}

/// Draws a bed.
fn bed(b: &mut Builder, o: &Part<'_>) {
    b.block(
        &o.local(-o.a2, o.a2, -o.b2 + 0.06, o.b2),
        o.z,
        o.z + 0.28,
        o.ac,
        o.acc_tag,
    );
    b.block(
        &o.local(-o.a2, o.a2, -o.b2, -o.b2 + 0.06),
        o.z,
        o.z + o.h,
        shade(o.ac, 0.85),
        o.acc_tag,
    );
    let mattress = [238, 236, 230];
    b.block(
        &o.local(-o.a2 + 0.02, o.a2 - 0.02, -o.b2 + 0.07, o.b2 - 0.02),
        o.z + 0.28,
        o.z + o.s - 0.03,
        mattress,
        o.tag,
    );
    b.block(
        &o.local(-o.a2 + 0.01, o.a2 - 0.01, -o.b2 + 0.32 * o.d, o.b2 - 0.01),
        o.z + o.s - 0.03,
        o.z + o.s,
        o.c,
        o.tag,
    );
}

/// Draws a pillow, panel or railing.
fn pillow(b: &mut Builder, o: &Part<'_>) {
    b.block(&o.it.rect, o.z, o.z + o.h, o.c, o.tag);
}

/// Draws a cabinet.
fn cabinet(b: &mut Builder, o: &Part<'_>) {
    b.block(&o.it.rect, o.z, o.z + o.h - 0.02, o.c, o.tag);
    b.block(
        &o.local(-o.a2, o.a2, -o.b2, o.b2),
        o.z + o.h - 0.02,
        o.z + o.h,
        shade(o.c, 1.08),
        o.tag,
    );
    if o.d > 0.3 {
        // Handles along the front show which way o.it opens.
        b.block(
            &o.local(-o.a2 * 0.5, o.a2 * 0.5, o.b2 - 0.015, o.b2),
            o.z + o.h - 0.12,
            o.z + o.h - 0.1,
            [90, 90, 92],
            o.acc_tag,
        );
    }
}

/// Draws a shelving.
fn shelving(b: &mut Builder, rng: &mut impl Rng, o: &Part<'_>) {
    b.block(&o.it.rect, o.z, o.z + o.h - 0.22, o.c, o.tag);
    b.block(
        &o.local(-o.a2, -o.a2 + 0.03, -o.b2, o.b2),
        o.z + o.h - 0.22,
        o.z + o.h,
        o.c,
        o.tag,
    );
    b.block(
        &o.local(o.a2 - 0.03, o.a2, -o.b2, o.b2),
        o.z + o.h - 0.22,
        o.z + o.h,
        o.c,
        o.tag,
    );
    // Books, boxes or tools on the top shelf, in varied colours.
    let n = ((o.w - 0.06) / 0.18).floor().clamp(1.0, 10.0) as usize;
    let step = (o.w - 0.06) / n as f64;
    for k in 0..n {
        let a0 = -o.a2 + 0.03 + k as f64 * step + 0.01;
        let color = pal::pick(rng, pal::TEXTILE).rgb;
        let top = o.z + o.h - rng.random_range(0.02..0.1);
        b.block(
            &o.local(a0, a0 + step - 0.02, -o.b2 + 0.02, o.b2 - 0.03),
            o.z + o.h - 0.22,
            top,
            color,
            o.tag,
        );
    }
}

/// Draws a table or pool table.
fn table(b: &mut Builder, o: &Part<'_>) {
    let top = if o.it.shape == Shape::PoolTable {
        0.12
    } else {
        0.04
    };
    let lc = if o.it.shape == Shape::PoolTable {
        o.c
    } else {
        shade(o.c, 0.8)
    };
    for (sa, sb) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
        let (ca, cb) = (sa * (o.a2 - 0.07), sb * (o.b2 - 0.07));
        b.block(
            &o.local(ca - 0.03, ca + 0.03, cb - 0.03, cb + 0.03),
            o.z,
            o.z + o.h - top,
            lc,
            o.tag,
        );
    }
    if o.it.shape == Shape::PoolTable {
        let r = 0.1;
        for p in [
            o.local(-o.a2, o.a2, -o.b2, -o.b2 + r),
            o.local(-o.a2, o.a2, o.b2 - r, o.b2),
            o.local(-o.a2, -o.a2 + r, -o.b2 + r, o.b2 - r),
            o.local(o.a2 - r, o.a2, -o.b2 + r, o.b2 - r),
        ] {
            b.block(&p, o.z + o.h - top, o.z + o.h, o.c, o.tag);
        }
        b.block(
            &o.local(-o.a2 + r, o.a2 - r, -o.b2 + r, o.b2 - r),
            o.z + o.h - top,
            o.z + o.h - 0.03,
            o.ac,
            o.acc_tag,
        );
    } else {
        b.block(&o.it.rect, o.z + o.h - top, o.z + o.h, o.c, o.tag);
    }
}

/// Draws a chair.
fn chair(b: &mut Builder, o: &Part<'_>) {
    let seat = o.s.min(o.h - 0.05);
    b.block(
        &o.local(-o.a2, o.a2, -o.b2 + 0.04, o.b2),
        o.z + seat - 0.05,
        o.z + seat,
        o.c,
        o.tag,
    );
    b.block(
        &o.local(-o.a2, o.a2, -o.b2, -o.b2 + 0.05),
        o.z + seat - 0.05,
        o.z + o.h,
        shade(o.c, 0.9),
        o.tag,
    );
    for (sa, sb) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
        let (ca, cb) = (sa * (o.a2 - 0.03), sb * (o.b2 - 0.03));
        b.block(
            &o.local(ca - 0.02, ca + 0.02, cb - 0.02, cb + 0.02),
            o.z,
            o.z + seat - 0.05,
            shade(o.c, 0.7),
            o.tag,
        );
    }
}

/// Draws a sofa.
fn sofa(b: &mut Builder, o: &Part<'_>) {
    let arm = (o.w * 0.1).clamp(0.1, 0.2);
    let back = (o.d * 0.22).clamp(0.12, 0.22);
    let arm_h = (o.s + 0.2).min(o.h);
    b.block(
        &o.local(-o.a2 + arm, o.a2 - arm, -o.b2 + back, o.b2),
        o.z,
        o.z + o.s,
        o.c,
        o.tag,
    );
    b.block(
        &o.local(-o.a2, o.a2, -o.b2, -o.b2 + back),
        o.z,
        o.z + o.h,
        shade(o.c, 0.88),
        o.tag,
    );
    b.block(
        &o.local(-o.a2, -o.a2 + arm, -o.b2 + back, o.b2),
        o.z,
        o.z + arm_h,
        shade(o.c, 0.94),
        o.tag,
    );
    b.block(
        &o.local(o.a2 - arm, o.a2, -o.b2 + back, o.b2),
        o.z,
        o.z + arm_h,
        shade(o.c, 0.94),
        o.tag,
    );
}

/// Draws a counter.
fn counter(b: &mut Builder, o: &Part<'_>) {
    b.block(
        &o.local(-o.a2, o.a2, -o.b2, o.b2 - 0.03),
        o.z,
        o.z + o.h - 0.04,
        o.ac,
        o.acc_tag,
    );
    b.block(&o.it.rect, o.z + o.h - 0.04, o.z + o.h, o.c, o.tag);
}

/// Draws a sink.
fn sink(b: &mut Builder, o: &Part<'_>, pedestal: bool) {
    let basin_h = if pedestal { 0.16 } else { o.h };
    let zb = o.z + o.h - basin_h;
    if pedestal {
        b.block(
            &o.local(-0.09, 0.09, -o.b2 + 0.05, -o.b2 + 0.23),
            o.z,
            zb,
            o.c,
            o.tag,
        );
    }
    let rim = 0.05;
    for p in [
        o.local(-o.a2, o.a2, -o.b2, -o.b2 + rim + 0.03),
        o.local(-o.a2, o.a2, o.b2 - rim, o.b2),
        o.local(-o.a2, -o.a2 + rim, -o.b2 + rim + 0.03, o.b2 - rim),
        o.local(o.a2 - rim, o.a2, -o.b2 + rim + 0.03, o.b2 - rim),
    ] {
        b.block(&p, zb, o.z + o.h, o.c, o.tag);
    }
    b.block(
        &o.local(-o.a2 + rim, o.a2 - rim, -o.b2 + rim + 0.03, o.b2 - rim),
        zb,
        zb + 0.01,
        shade(o.c, 0.72),
        o.tag,
    );
    b.block(
        &o.local(-0.02, 0.02, -o.b2 + 0.01, -o.b2 + 0.07),
        o.z + o.h - 0.01,
        o.z + o.h,
        o.ac,
        o.acc_tag,
    );
}

/// Draws a toilet.
fn toilet(b: &mut Builder, o: &Part<'_>) {
    let tank = 0.2_f64.min(o.d * 0.3);
    b.block(
        &o.local(-o.a2, o.a2, -o.b2, -o.b2 + tank),
        o.z,
        o.z + o.h,
        o.c,
        o.tag,
    );
    let bc = o.it.point(0.0, tank / 2.0);
    let (rx, ry) = (o.a2 - 0.02, (o.d - tank) / 2.0 - 0.01);
    let (rx, ry) = if o.it.forward[0].abs() > 0.5 {
        (ry, rx)
    } else {
        (rx, ry)
    };
    let seat = (o.h * 0.55).min(o.h);
    b.prism(bc, rx, ry, o.z, o.z + seat, 12, o.c, o.tag);
    b.prism(
        bc,
        rx * 0.62,
        ry * 0.62,
        o.z + seat,
        o.z + seat + 0.005,
        12,
        [160, 190, 205],
        o.tag,
    );
}

/// Draws a bathtub.
fn bathtub(b: &mut Builder, o: &Part<'_>) {
    let rim = 0.08;
    for p in [
        o.local(-o.a2, o.a2, -o.b2, -o.b2 + rim),
        o.local(-o.a2, o.a2, o.b2 - rim, o.b2),
        o.local(-o.a2, -o.a2 + rim, -o.b2 + rim, o.b2 - rim),
        o.local(o.a2 - rim, o.a2, -o.b2 + rim, o.b2 - rim),
    ] {
        b.block(&p, o.z, o.z + o.h, o.c, o.tag);
    }
    b.block(
        &o.local(-o.a2 + rim, o.a2 - rim, -o.b2 + rim, o.b2 - rim),
        o.z,
        o.z + 0.12,
        shade(o.c, 0.86),
        o.tag,
    );
    let e = o.a2 - rim - 0.12;
    b.block(
        &o.local(e, e + 0.06, -0.03, 0.03),
        o.z + 0.12,
        o.z + 0.125,
        [70, 70, 74],
        o.acc_tag,
    );
}

/// Draws a shower.
fn shower(b: &mut Builder, o: &Part<'_>) {
    b.block(&o.it.rect, o.z, o.z + 0.06, o.ac, o.acc_tag);
    b.block(
        &o.local(-0.04, 0.04, -0.04, 0.04),
        o.z + 0.06,
        o.z + 0.065,
        [70, 70, 74],
        o.acc_tag,
    );
    b.block(
        &o.local(-o.a2, -o.a2 + 0.6 * o.w, o.b2 - 0.02, o.b2),
        o.z + 0.06,
        o.z + o.h,
        o.c,
        o.tag,
    );
    b.block(
        &o.local(-0.08, 0.08, -o.b2, -o.b2 + 0.16),
        o.z + o.h - 0.12,
        o.z + o.h - 0.08,
        [180, 182, 186],
        o.acc_tag,
    );
}

/// Draws a fridge.
fn fridge(b: &mut Builder, o: &Part<'_>) {
    b.block(&o.it.rect, o.z, o.z + o.h - 0.01, o.c, o.tag);
    b.block(
        &o.local(-o.a2 + 0.01, o.a2 - 0.01, -o.b2 + 0.01, o.b2 - 0.01),
        o.z + o.h - 0.01,
        o.z + o.h,
        shade(o.c, 0.9),
        o.tag,
    );
}

/// Draws a stove.
fn stove(b: &mut Builder, o: &Part<'_>) {
    b.block(&o.it.rect, o.z, o.z + o.h - 0.03, o.c, o.tag);
    b.block(
        &o.local(-o.a2, o.a2, -o.b2, o.b2),
        o.z + o.h - 0.03,
        o.z + o.h - 0.01,
        o.ac,
        o.acc_tag,
    );
    for (sa, sb) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
        let p = o.it.point(sa * o.w / 4.0, sb * o.d / 5.0);
        b.prism(
            p,
            0.08,
            0.08,
            o.z + o.h - 0.01,
            o.z + o.h,
            8,
            [95, 95, 98],
            o.acc_tag,
        );
    }
}

/// Draws a washer.
fn washer(b: &mut Builder, o: &Part<'_>) {
    b.block(&o.it.rect, o.z, o.z + o.h - 0.01, o.c, o.tag);
    let p = o.it.point(0.0, 0.05);
    let r = 0.33 * o.w.min(o.d);
    b.prism(
        p,
        r,
        r,
        o.z + o.h - 0.01,
        o.z + o.h,
        12,
        shade(o.ac, 1.6),
        o.acc_tag,
    );
}

/// Draws a plant.
fn plant(b: &mut Builder, o: &Part<'_>) {
    let pot_h = (o.h * 0.3).min(0.35);
    let p = o.it.point(0.0, 0.0);
    b.prism(
        p,
        o.a2 * 0.55,
        o.b2 * 0.55,
        o.z,
        o.z + pot_h,
        8,
        o.ac,
        o.acc_tag,
    );
    let (rx, ry) = if o.it.forward[0].abs() > 0.5 {
        (o.b2, o.a2)
    } else {
        (o.a2, o.b2)
    };
    b.prism(p, rx, ry, o.z + pot_h, o.z + o.h * 0.78, 8, o.c, o.tag);
    b.prism(
        p,
        rx * 0.65,
        ry * 0.65,
        o.z + o.h * 0.78,
        o.z + o.h,
        8,
        shade(o.c, 1.15),
        o.tag,
    );
}

/// Draws a lamp.
fn lamp(b: &mut Builder, o: &Part<'_>) {
    let p = o.it.point(0.0, 0.0);
    b.prism(
        p,
        o.a2 * 0.5,
        o.a2 * 0.5,
        o.z,
        o.z + 0.03,
        8,
        o.ac,
        o.acc_tag,
    );
    b.block(
        &o.local(-0.015, 0.015, -0.015, 0.015),
        o.z + 0.03,
        o.z + o.h * 0.6,
        o.ac,
        o.acc_tag,
    );
    b.prism(
        p,
        o.a2,
        o.b2.min(o.a2),
        o.z + o.h * 0.6,
        o.z + o.h,
        10,
        o.c,
        o.tag,
    );
}

/// Draws a pendant.
fn pendant(b: &mut Builder, o: &Part<'_>) {
    let p = o.it.point(0.0, 0.0);
    b.prism(p, o.a2, o.b2.min(o.a2), o.z, o.z + o.h, 10, o.c, o.tag);
}

/// Draws a car.
fn car(b: &mut Builder, o: &Part<'_>) {
    let wheel = [28, 28, 30];
    for (sa, sb) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
        let cb = sb * (o.b2 - 0.85);
        let a0 = if sa < 0.0 { -o.a2 } else { o.a2 - 0.22 };
        b.block(
            &o.local(a0, a0 + 0.22, cb - 0.32, cb + 0.32),
            o.z,
            o.z + 0.62,
            wheel,
            o.acc_tag,
        );
    }
    b.block(
        &o.local(-o.a2 + 0.03, o.a2 - 0.03, -o.b2, o.b2),
        o.z + 0.25,
        o.z + 0.85,
        o.c,
        o.tag,
    );
    b.block(
        &o.local(-o.a2 + 0.1, o.a2 - 0.1, -0.24 * o.d, 0.18 * o.d),
        o.z + 0.85,
        o.z + o.h - 0.04,
        [55, 65, 78],
        o.acc_tag,
    );
    b.block(
        &o.local(-o.a2 + 0.16, o.a2 - 0.16, -0.2 * o.d, 0.12 * o.d),
        o.z + o.h - 0.04,
        o.z + o.h,
        o.c,
        o.tag,
    );
}

/// Draws a stairs.
fn stairs(b: &mut Builder, o: &Part<'_>) {
    // Two flights of seven treads with a landing between: up along the left half from
    // the front, round the landing at the back, and up the right half to the front.
    let rise = o.h / 16.0;
    let landing = 1.0_f64.min(o.d * 0.35);
    let tread = (o.d - landing) / 7.0;
    for i in 0..7 {
        let b1 = o.b2 - i as f64 * tread;
        let f = if i % 2 == 0 { 1.0 } else { 0.9 };
        b.block(
            &o.local(-o.a2, -0.03, b1 - tread, b1),
            o.z,
            o.z + (i + 1) as f64 * rise,
            shade(o.c, f),
            o.tag,
        );
    }
    b.block(
        &o.local(-o.a2, o.a2, -o.b2, -o.b2 + landing),
        o.z,
        o.z + 8.0 * rise,
        o.c,
        o.tag,
    );
    for k in 0..7 {
        let b0 = -o.b2 + landing + k as f64 * tread;
        let f = if k % 2 == 0 { 1.0 } else { 0.9 };
        b.block(
            &o.local(0.03, o.a2, b0, b0 + tread),
            o.z,
            o.z + (9 + k) as f64 * rise,
            shade(o.c, f),
            o.tag,
        );
    }
    b.block(
        &o.local(-0.03, 0.03, -o.b2 + landing, o.b2),
        o.z,
        o.z + (8.0 * rise + 0.9).min(o.h),
        o.ac,
        o.acc_tag,
    );
}

/// Draws a stairwell.
fn stairwell(b: &mut Builder, o: &Part<'_>) {
    // The opening onto the flights below: dark, striped where the top treads show.
    b.block(&o.it.rect, o.z, o.z + 0.005, [28, 28, 32], o.tag);
    let tread = 0.28;
    let n = ((o.d - 0.1) / tread).floor().max(0.0) as usize;
    for k in 0..n.min(6) {
        let b1 = o.b2 - 0.05 - k as f64 * tread;
        let f = 2.4 - 0.3 * k as f64;
        b.block(
            &o.local(0.03, o.a2 - 0.05, b1 - tread + 0.03, b1),
            o.z + 0.005,
            o.z + 0.01,
            shade([28, 28, 32], f),
            o.tag,
        );
    }
    b.block(
        &o.local(-o.a2, o.a2, o.b2 - 0.05, o.b2),
        o.z,
        o.z + o.h,
        o.ac,
        o.acc_tag,
    );
    b.block(
        &o.local(o.a2 - 0.05, o.a2, -o.b2, o.b2 - 0.05),
        o.z,
        o.z + o.h,
        o.ac,
        o.acc_tag,
    );
}

/// Draws a stool.
fn stool(b: &mut Builder, o: &Part<'_>) {
    let p = o.it.point(0.0, 0.0);
    b.prism(p, 0.025, 0.025, o.z, o.z + o.h - 0.05, 6, o.ac, o.acc_tag);
    b.prism(p, o.a2, o.b2, o.z + o.h - 0.05, o.z + o.h, 12, o.c, o.tag);
}

/// Draws a treadmill.
fn treadmill(b: &mut Builder, o: &Part<'_>) {
    let console = 0.22_f64.min(o.d * 0.2);
    b.block(
        &o.local(-o.a2, o.a2, -o.b2 + console, o.b2),
        o.z,
        o.z + 0.18,
        o.c,
        o.tag,
    );
    b.block(
        &o.local(
            -o.a2 + 0.08,
            o.a2 - 0.08,
            -o.b2 + console + 0.05,
            o.b2 - 0.05,
        ),
        o.z + 0.18,
        o.z + 0.19,
        [30, 30, 30],
        o.tag,
    );
    b.block(
        &o.local(-o.a2, -o.a2 + 0.05, -o.b2, -o.b2 + console),
        o.z,
        o.z + o.h - 0.1,
        o.c,
        o.tag,
    );
    b.block(
        &o.local(o.a2 - 0.05, o.a2, -o.b2, -o.b2 + console),
        o.z,
        o.z + o.h - 0.1,
        o.c,
        o.tag,
    );
    b.block(
        &o.local(-o.a2, o.a2, -o.b2, -o.b2 + console),
        o.z + o.h - 0.1,
        o.z + o.h,
        o.ac,
        o.acc_tag,
    );
}

/// Draws a fireplace.
fn fireplace(b: &mut Builder, o: &Part<'_>) {
    b.block(&o.it.rect, o.z, o.z + o.h - 0.06, o.c, o.tag);
    b.block(
        &o.local(-o.a2, o.a2, -o.b2, o.b2),
        o.z + o.h - 0.06,
        o.z + o.h,
        shade(o.c, 1.1),
        o.tag,
    );
    b.block(
        &o.local(-o.w / 3.0, o.w / 3.0, o.b2 - 0.02, o.b2),
        o.z + 0.1,
        o.z + 0.6,
        [20, 18, 18],
        o.acc_tag,
    );
}

/// Draws a clothes.
fn clothes(b: &mut Builder, rng: &mut impl Rng, o: &Part<'_>) {
    b.block(
        &o.local(-o.a2, o.a2, -0.01, 0.01),
        o.z + o.h - 0.03,
        o.z + o.h,
        o.ac,
        o.acc_tag,
    );
    let n = ((o.w / 0.09).floor() as usize).clamp(1, 20);
    let step = o.w / n as f64;
    for k in 0..n {
        let a0 = -o.a2 + k as f64 * step;
        let color = pal::pick(rng, pal::CLOTHES).rgb;
        let bottom = o.z + o.h - rng.random_range(0.6..0.95);
        b.block(
            &o.local(a0 + 0.005, a0 + step - 0.005, -o.b2 + 0.03, o.b2 - 0.03),
            bottom,
            o.z + o.h - 0.04,
            color,
            o.tag,
        );
    }
}

/// Draws a boxes.
fn boxes(b: &mut Builder, o: &Part<'_>) {
    b.block(&o.it.rect, o.z, o.z + o.h - 0.005, o.c, o.tag);
    b.block(
        &o.local(-0.03, 0.03, -o.b2, o.b2),
        o.z + o.h - 0.005,
        o.z + o.h,
        shade(o.c, 1.25),
        o.tag,
    );
}

/// Draws a bench.
fn bench(b: &mut Builder, o: &Part<'_>) {
    b.block(&o.it.rect, o.z + o.h - 0.05, o.z + o.h, o.c, o.tag);
    b.block(
        &o.local(-o.a2, -o.a2 + 0.05, -o.b2, o.b2),
        o.z,
        o.z + o.h - 0.05,
        shade(o.ac, 0.9),
        o.acc_tag,
    );
    b.block(
        &o.local(o.a2 - 0.05, o.a2, -o.b2, o.b2),
        o.z,
        o.z + o.h - 0.05,
        shade(o.ac, 0.9),
        o.acc_tag,
    );
}

/// Draws a tank.
fn tank(b: &mut Builder, o: &Part<'_>) {
    let p = o.it.point(0.0, 0.0);
    b.prism(p, o.a2, o.b2, o.z, o.z + o.h, 12, o.c, o.tag);
}

/// Draws a block.
fn block(b: &mut Builder, o: &Part<'_>) {
    b.block(&o.it.rect, o.z, o.z + o.h - 0.02, o.c, o.tag);
    b.block(
        &o.local(-o.a2, o.a2, -o.b2, -o.b2 + 0.08),
        o.z + o.h - 0.02,
        o.z + o.h,
        o.ac,
        o.acc_tag,
    );
    b.block(
        &o.local(-o.a2, o.a2, -o.b2 + 0.08, o.b2),
        o.z + o.h - 0.02,
        o.z + o.h,
        shade(o.c, 0.94),
        o.tag,
    );
}
