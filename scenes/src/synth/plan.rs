//! Floor plans: rectangular rooms along double-loaded corridors, joined by doors.
//!
//! A floor is one to six parallel corridors (along x), each with a band of rooms on either
//! side; when there are several, a spine corridor (along y) at their west end joins them, with
//! one more band of rooms on its far side. A band is a row of *units*, each touching the
//! corridor:
//!
//! - a single room;
//! - a suite: a room on the corridor with one or two small rooms behind it (a bedroom with
//!   its en-suite bathroom and walk-in closet, a kitchen with its pantry), reached through it;
//! - a wing: a short side hallway running into the band with small rooms on both sides
//!   (bathrooms, closets, toilets, laundry, utility rooms).
//!
//! Consecutive units can be linked by an extra opening (a kitchen next to its dining room next
//! to the living room). Corridors are split into hallway regions of 10-20 m joined by full-width
//! openings. Every room therefore shares a wall with a corridor or with the room that leads to
//! it, and a final pass adds a door between any two touching rooms that are not yet connected,
//! so the door graph of a floor is always connected.
//!
//! Rooms are disjoint rectangles (walls are shared, zero-thickness lines in the plan), every
//! door is at least the configured least width and at least 0.15 m from a corner, every
//! corridor is at least the configured least corridor width, and every coordinate is a whole
//! number of millimetres.

use rand::Rng;
use rand::seq::SliceRandom;

use super::SynthConfig;
use super::geom::{Rect, WallSpan, q, shared_wall, uniform};
use super::labels::{is_small, room_size, sample_labels, sample_width};
use crate::taxonomy::RegionLabel;

/// The least distance from a door to the corner of its wall, metres.
pub(crate) const DOOR_MARGIN_M: f64 = 0.15;
/// The most corridors (along x) on one floor.
const MAX_CORRIDORS: usize = 6;
/// The least length of a corridor or of a hallway segment, metres.
const MIN_SEGMENT_M: f64 = 2.5;
/// The most a band of rooms is stretched to end flush with the longer band across its
/// corridor; a shorter band leaves the corridor's wall there on the outside.
const MAX_STRETCH: f64 = 1.35;

/// A room of a floor plan.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PlanRoom {
    pub label: RegionLabel,
    pub rect: Rect,
}

/// Whether a portal holds a door or is an open passage.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum PortalKind {
    /// A door opening, 2.1 m high, in a wall.
    Door,
    /// A full-height opening: where two hallway segments meet, or between linked rooms.
    Opening,
}

impl PortalKind {
    /// The P record's label.
    pub fn label(self) -> &'static str {
        match self {
            PortalKind::Door => "door",
            PortalKind::Opening => "opening",
        }
    }
}

/// A door or opening between two rooms of a plan, on their shared wall.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PlanDoor {
    pub rooms: [usize; 2],
    pub span: WallSpan,
    pub kind: PortalKind,
}

/// One level's floor plan.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct FloorPlan {
    pub rooms: Vec<PlanRoom>,
    pub doors: Vec<PlanDoor>,
}

/// The stairwell every level of a multi-level house has in the same place: the first unit of
/// the first band, at `x` in `[0, width_m]` and `y` in `[0, depth_m]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct StairsCore {
    pub width_m: f64,
    pub depth_m: f64,
}

/// What to plan: one level of a house.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LevelSpec {
    /// Regions wanted on the level, hallways and stairs included.
    pub target_rooms: usize,
    pub level: usize,
    pub levels: usize,
    pub stairs: Option<StairsCore>,
}

/// Plans one level with close to `spec.target_rooms` regions (and within the configured
/// range). Retries with more or fewer rooms until the count is close; fails only when no
/// attempt lands in the configured range.
pub(crate) fn plan_floor(
    rng: &mut impl Rng,
    cfg: &SynthConfig,
    spec: &LevelSpec,
) -> Result<FloorPlan, String> {
    let target = spec.target_rooms as i64;
    let tolerance = (target / 12).max(1);
    let stairs = i64::from(spec.stairs.is_some());
    // About one region in eight is a hallway.
    let mut rooms = (target as f64 * 0.88).round() as i64 - stairs;
    let mut best: Option<(i64, FloorPlan)> = None;
    for _ in 0..10 {
        let plan = layout(rng, cfg, spec, rooms.max(1) as usize)?;
        let n = plan.rooms.len() as i64;
        let in_range = n >= cfg.rooms_min as i64 && n <= cfg.rooms_max as i64;
        let miss = (target - n).abs();
        if in_range && best.as_ref().is_none_or(|(m, _)| miss < *m) {
            best = Some((miss, plan));
        }
        if in_range && miss <= tolerance {
            break;
        }
        rooms += target - n;
    }
    best.map(|(_, p)| p).ok_or_else(|| {
        format!(
            "no floor plan with {} to {} regions for a target of {target}",
            cfg.rooms_min, cfg.rooms_max
        )
    })
}

/// A unit of a band: what occupies one stretch of a corridor's side.
#[derive(Debug, Clone)]
enum Unit {
    Single {
        label: RegionLabel,
        width: f64,
    },
    Suite {
        primary: RegionLabel,
        /// The rooms behind, with the width each would like.
        back: Vec<(RegionLabel, f64)>,
        back_depth: f64,
        width: f64,
    },
    Wing {
        /// The rooms on each side of the side hallway, with the length each would like.
        left: Vec<(RegionLabel, f64)>,
        right: Vec<(RegionLabel, f64)>,
        left_w: f64,
        stub_w: f64,
        right_w: f64,
    },
}

impl Unit {
    fn width(&self) -> f64 {
        match self {
            Unit::Single { width, .. } | Unit::Suite { width, .. } => *width,
            Unit::Wing {
                left_w,
                stub_w,
                right_w,
                ..
            } => left_w + stub_w + right_w,
        }
    }

    fn set_width(&mut self, w: f64) {
        match self {
            Unit::Single { width, .. } | Unit::Suite { width, .. } => *width = w,
            Unit::Wing {
                left,
                right,
                left_w,
                stub_w,
                right_w,
            } => {
                let extra = w - (*left_w + *stub_w + *right_w);
                match (left.is_empty(), right.is_empty()) {
                    (false, false) => {
                        *left_w = q(*left_w + extra / 2.0);
                        *right_w = q(w - *left_w - *stub_w);
                    }
                    (false, true) => *left_w = q(w - *stub_w - *right_w),
                    _ => *right_w = q(w - *stub_w - *left_w),
                }
            }
        }
    }

    fn is_stairs(&self) -> bool {
        matches!(
            self,
            Unit::Single {
                label: RegionLabel::Stairs,
                ..
            }
        )
    }
}

/// Units kept next to each other; `linked` adds an opening between consecutive ones.
#[derive(Debug, Clone)]
struct Block {
    units: Vec<Unit>,
    linked: bool,
}

impl Block {
    fn one(unit: Unit) -> Block {
        Block {
            units: vec![unit],
            linked: false,
        }
    }

    fn width(&self) -> f64 {
        self.units.iter().map(Unit::width).sum()
    }
}

/// A band's placement: `(u, v)` band coordinates (u along the corridor, v from the corridor's
/// wall into the band) to world coordinates.
#[derive(Debug, Clone, Copy)]
enum Frame {
    /// North of a corridor along x whose north wall is at `y = base`: `(x, y) = (u, base + v)`.
    North(f64),
    /// South of a corridor along x whose south wall is at `y = base`: `(x, y) = (u, base - v)`.
    South(f64),
    /// West of a corridor along y whose west wall is at `x = base`: `(x, y) = (base - v, u)`.
    West(f64),
}

impl Frame {
    fn rect(self, u0: f64, u1: f64, v0: f64, v1: f64) -> Rect {
        match self {
            Frame::North(b) => Rect::new(u0, q(b + v0), u1, q(b + v1)),
            Frame::South(b) => Rect::new(u0, q(b - v1), u1, q(b - v0)),
            Frame::West(b) => Rect::new(q(b - v1), u0, q(b - v0), u1),
        }
    }

    /// The wall at depth `v` spanning `[u0, u1]`.
    fn wall_v(self, v: f64, u0: f64, u1: f64) -> WallSpan {
        match self {
            Frame::North(b) => WallSpan {
                along_x: true,
                c: q(b + v),
                s0: u0,
                s1: u1,
            },
            Frame::South(b) => WallSpan {
                along_x: true,
                c: q(b - v),
                s0: u0,
                s1: u1,
            },
            Frame::West(b) => WallSpan {
                along_x: false,
                c: q(b - v),
                s0: u0,
                s1: u1,
            },
        }
    }

    /// The wall at `u` spanning depths `[v0, v1]`.
    fn wall_u(self, u: f64, v0: f64, v1: f64) -> WallSpan {
        match self {
            Frame::North(b) => WallSpan {
                along_x: false,
                c: u,
                s0: q(b + v0),
                s1: q(b + v1),
            },
            Frame::South(b) => WallSpan {
                along_x: false,
                c: u,
                s0: q(b - v1),
                s1: q(b - v0),
            },
            Frame::West(b) => WallSpan {
                along_x: true,
                c: u,
                s0: q(b - v1),
                s1: q(b - v0),
            },
        }
    }
}

/// One side of a corridor.
#[derive(Debug, Clone)]
struct Band {
    frame: Frame,
    /// Where the band starts along its corridor.
    u0: f64,
    depth: f64,
    /// The corridor it opens on (the spine is the last).
    corridor: usize,
    /// The longest row of units it can hold.
    cap: f64,
    blocks: Vec<Block>,
}

impl Band {
    fn frontage(&self) -> f64 {
        self.blocks.iter().map(Block::width).sum()
    }

    /// Stretches the units (not the stairwell, which stays where the levels above expect it)
    /// so that the band ends at `len`.
    fn stretch_to(&mut self, len: f64) {
        let fixed: f64 = self
            .blocks
            .iter()
            .flat_map(|b| &b.units)
            .filter(|u| u.is_stairs())
            .map(Unit::width)
            .sum();
        let free = self.frontage() - fixed;
        if free <= 0.0 {
            return;
        }
        let f = (len - fixed) / free;
        let mut total = 0.0;
        let mut last: Option<(usize, usize)> = None;
        for (bi, b) in self.blocks.iter_mut().enumerate() {
            for (ui, u) in b.units.iter_mut().enumerate() {
                if !u.is_stairs() {
                    u.set_width(q(u.width() * f));
                    last = Some((bi, ui));
                }
                total += u.width();
            }
        }
        if let Some((bi, ui)) = last {
            let u = &mut self.blocks[bi].units[ui];
            u.set_width(q(u.width() + len - total));
        }
    }
}

/// A room that needs a door (or, for a side hallway, an opening) onto a corridor.
#[derive(Debug, Clone, Copy)]
struct Request {
    room: usize,
    corridor: usize,
    u0: f64,
    u1: f64,
    frame: Frame,
    kind: PortalKind,
}

/// A corridor: its hallway segments as `(u0, u1, room)`, in order.
#[derive(Debug, Clone, Default)]
struct Corridor {
    segments: Vec<(f64, f64, usize)>,
}

#[derive(Default)]
struct Builder {
    plan: FloorPlan,
    requests: Vec<Request>,
}

impl Builder {
    fn room(&mut self, label: RegionLabel, rect: Rect) -> usize {
        self.plan.rooms.push(PlanRoom { label, rect });
        self.plan.rooms.len() - 1
    }

    fn door(&mut self, a: usize, b: usize, span: WallSpan, kind: PortalKind) {
        self.plan.doors.push(PlanDoor {
            rooms: [a, b],
            span,
            kind,
        });
    }
}

/// A door of a width in `widths` in `wall`, at least [`DOOR_MARGIN_M`] from either end, near
/// one end or centred; `None` when the wall is too short for the narrowest door.
fn door_in(rng: &mut impl Rng, wall: WallSpan, widths: (f64, f64)) -> Option<WallSpan> {
    let avail = wall.len() - 2.0 * DOOR_MARGIN_M;
    if avail < widths.0 {
        return None;
    }
    let w = q(uniform(rng, widths.0, widths.1).min(avail));
    // Rounding to the millimetre must not take the door under the least width.
    let w = if w < widths.0 { w + 0.001 } else { w };
    let slack = (avail - w).max(0.0);
    let lo = wall.s0 + DOOR_MARGIN_M;
    let start = match rng.random_range(0..5) {
        0 | 1 => lo + uniform(rng, 0.0, slack.min(0.3)),
        2 | 3 => lo + slack - uniform(rng, 0.0, slack.min(0.3)),
        _ => lo + slack / 2.0,
    };
    let s0 = q(start).max(q(lo)).min(q(lo + slack));
    Some(WallSpan {
        s0,
        s1: q(s0 + w),
        ..wall
    })
}

/// The least width of a room's wall on its corridor: the narrowest door and its margins.
fn min_room_width(cfg: &SynthConfig) -> f64 {
    q(cfg.door_width_m[0] + 2.0 * DOOR_MARGIN_M + 0.05).max(1.3)
}

fn door_widths(cfg: &SynthConfig) -> (f64, f64) {
    (cfg.door_width_m[0], cfg.door_width_m[1])
}

/// Groups room labels into blocks of units: bedroom suites, kitchens with their dining rooms,
/// wings of small rooms, and single rooms.
fn group(rng: &mut impl Rng, mut pool: Vec<RegionLabel>, cfg: &SynthConfig) -> Vec<Block> {
    use RegionLabel as L;
    let min_w = min_room_width(cfg);
    let width = |rng: &mut _, l| q(sample_width(rng, l, min_w));
    fn take(pool: &mut Vec<RegionLabel>, l: RegionLabel) -> bool {
        match pool.iter().position(|x| *x == l) {
            Some(i) => {
                pool.remove(i);
                true
            }
            None => false,
        }
    }
    fn drain(pool: &mut Vec<RegionLabel>, keep: impl Fn(RegionLabel) -> bool) -> Vec<RegionLabel> {
        let (out, rest): (Vec<_>, Vec<_>) = pool.iter().partition(|l| keep(**l));
        *pool = rest;
        out
    }
    let depth_lo = cfg.room_depth_m[0];
    let suite = |rng: &mut _, primary: L, back: Vec<L>| -> Unit {
        let pw = width(rng, primary);
        if back.is_empty() {
            return Unit::Single {
                label: primary,
                width: pw,
            };
        }
        let back: Vec<(L, f64)> = back.into_iter().map(|l| (l, width(rng, l))).collect();
        let back_sum: f64 = back.iter().map(|b| b.1).sum();
        let back_min = back
            .iter()
            .map(|b| room_size(b.0).min_side_m)
            .fold(0.0, f64::max);
        Unit::Suite {
            primary,
            back_depth: q(uniform(rng, back_min, back_min + 0.6)),
            width: q(pw.max(back_sum)),
            back,
        }
    };

    let mut blocks = Vec::new();
    for _ in drain(&mut pool, |l| l == L::Bedroom) {
        let mut back = Vec::new();
        if rng.random_bool(0.55) && take(&mut pool, L::Bathroom) {
            back.push(L::Bathroom);
        }
        if rng.random_bool(0.5) && take(&mut pool, L::Closet) {
            back.push(L::Closet);
        }
        back.shuffle(rng);
        blocks.push(Block::one(suite(rng, L::Bedroom, back)));
    }
    for _ in drain(&mut pool, |l| l == L::Kitchen) {
        let mut back = Vec::new();
        if rng.random_bool(0.35) {
            if take(&mut pool, L::Closet) {
                back.push(L::Closet);
            } else if take(&mut pool, L::LaundryRoom) {
                back.push(L::LaundryRoom);
            }
        }
        let mut units = vec![suite(rng, L::Kitchen, back)];
        let linked = take(&mut pool, L::DiningRoom);
        if linked {
            units.push(suite(rng, L::DiningRoom, Vec::new()));
            if rng.random_bool(0.4) && take(&mut pool, L::LivingRoom) {
                units.push(suite(rng, L::LivingRoom, Vec::new()));
            }
        }
        blocks.push(Block { units, linked });
    }
    while pool.contains(&L::DiningRoom) && pool.contains(&L::LivingRoom) && rng.random_bool(0.5) {
        take(&mut pool, L::DiningRoom);
        take(&mut pool, L::LivingRoom);
        let units = vec![
            suite(rng, L::LivingRoom, Vec::new()),
            suite(rng, L::DiningRoom, Vec::new()),
        ];
        blocks.push(Block {
            units,
            linked: true,
        });
    }
    for _ in drain(&mut pool, |l| l == L::Office) {
        let back = if rng.random_bool(0.25) && take(&mut pool, L::Closet) {
            vec![L::Closet]
        } else {
            Vec::new()
        };
        blocks.push(Block::one(suite(rng, L::Office, back)));
    }

    let mut small = drain(&mut pool, is_small);
    small.shuffle(rng);
    while !small.is_empty() {
        if small.len() >= 3 && rng.random_bool(0.35) {
            let want = rng.random_range(3..=6).min(small.len());
            let (mut left, mut right) = (Vec::new(), Vec::new());
            let (mut left_len, mut right_len) = (0.0, 0.0);
            while left.len() + right.len() < want {
                let Some(&l) = small.last() else { break };
                let need = room_size(l).min_side_m.max(min_w);
                let to_left = left_len <= right_len;
                let (col, len) = if to_left {
                    (&mut left, &mut left_len)
                } else {
                    (&mut right, &mut right_len)
                };
                if *len + need > depth_lo {
                    break;
                }
                *len += need;
                col.push((l, q(uniform(rng, need, need + 1.2))));
                small.pop();
            }
            let col_w = |rng: &mut _, col: &[(L, f64)]| {
                if col.is_empty() {
                    return 0.0;
                }
                let need = col
                    .iter()
                    .map(|c| room_size(c.0).min_side_m.max(min_w))
                    .fold(0.0, f64::max);
                q(uniform(rng, need, need + 1.0))
            };
            let left_w = col_w(rng, &left);
            let right_w = col_w(rng, &right);
            let cw = cfg.corridor_width_m;
            let stub_w = q(uniform(rng, cw[0], (cw[0] + 0.3).min(cw[1])));
            blocks.push(Block::one(Unit::Wing {
                left,
                right,
                left_w,
                stub_w,
                right_w,
            }));
        } else if small.len() >= 2 && rng.random_bool(0.6) {
            // Two small rooms one behind the other: a bathroom with a linen closet behind it.
            let (Some(front), Some(back)) = (small.pop(), small.pop()) else {
                break;
            };
            blocks.push(Block::one(suite(rng, front, vec![back])));
        } else if let Some(l) = small.pop() {
            pool.push(l);
        }
    }
    for l in pool {
        blocks.push(Block::one(suite(rng, l, Vec::new())));
    }
    blocks
}

/// Lays out one level with `n_rooms` rooms besides hallways and stairs.
fn layout(
    rng: &mut impl Rng,
    cfg: &SynthConfig,
    spec: &LevelSpec,
    n_rooms: usize,
) -> Result<FloorPlan, String> {
    let labels = sample_labels(rng, n_rooms, spec.level, spec.levels);
    let mut blocks = group(rng, labels, cfg);
    blocks.shuffle(rng);
    let stairs = spec.stairs.map(|s| {
        Block::one(Unit::Single {
            label: RegionLabel::Stairs,
            width: s.width_m,
        })
    });

    let frontage: f64 =
        blocks.iter().map(Block::width).sum::<f64>() + stairs.as_ref().map_or(0.0, Block::width);
    let len_target = uniform(rng, cfg.corridor_length_m[0], cfg.corridor_length_m[1]);
    let k = ((frontage / (2.0 * len_target)).round() as usize).clamp(1, MAX_CORRIDORS);

    // Corridors and their bands, south to north.
    let depth = |rng: &mut _| q(uniform(rng, cfg.room_depth_m[0], cfg.room_depth_m[1]));
    let cw = cfg.corridor_width_m;
    let mut bands = Vec::new();
    let mut corridor_y = Vec::new();
    let mut y = 0.0;
    for i in 0..k {
        let da = match (i, spec.stairs) {
            (0, Some(s)) => s.depth_m,
            _ => depth(rng),
        };
        let lo = q(y + da);
        let hi = q(lo + q(uniform(rng, cw[0], cw[1])));
        let db = depth(rng);
        for (frame, d) in [(Frame::South(lo), da), (Frame::North(hi), db)] {
            bands.push(Band {
                frame,
                u0: 0.0,
                depth: d,
                corridor: i,
                cap: f64::INFINITY,
                blocks: Vec::new(),
            });
        }
        corridor_y.push((lo, hi));
        y = q(hi + db);
    }
    let spine = (k >= 2).then(|| {
        let w = q(uniform(rng, cw[0], cw[1]));
        let (y0, y1) = (corridor_y[0].0, corridor_y[k - 1].1);
        bands.push(Band {
            frame: Frame::West(-w),
            u0: y0,
            depth: depth(rng),
            corridor: k,
            cap: y1 - y0,
            blocks: Vec::new(),
        });
        (w, y0, y1)
    });

    // Units to bands: the stairwell first in the first band, the spine's band filled to its
    // length, then each block to the corridor side with the shortest row so far.
    if let Some(s) = stairs {
        bands[0].blocks.push(s);
    }
    let mut rest = Vec::new();
    for b in blocks {
        match spine {
            Some(_) => {
                let wb = bands.len() - 1;
                let front = bands[wb].frontage();
                if front + b.width() <= bands[wb].cap && front < 0.9 * bands[wb].cap {
                    bands[wb].blocks.push(b);
                } else {
                    rest.push(b);
                }
            }
            None => rest.push(b),
        }
    }
    for b in rest {
        let mut best = 0;
        for i in 1..2 * k {
            if bands[i].frontage() < bands[best].frontage() - 1e-9 {
                best = i;
            }
        }
        bands[best].blocks.push(b);
    }

    // Corridor lengths; the shorter side is stretched to meet the longer when it is close.
    let mut lengths = Vec::with_capacity(k + 1);
    for i in 0..k {
        let (fa, fb) = (bands[2 * i].frontage(), bands[2 * i + 1].frontage());
        let len = q(fa.max(fb).max(MIN_SEGMENT_M));
        for b in [2 * i, 2 * i + 1] {
            let f = bands[b].frontage();
            if f > 0.0 && len / f <= MAX_STRETCH {
                bands[b].stretch_to(len);
            }
        }
        lengths.push(len);
    }
    if let Some((_, y0, y1)) = spine {
        let wb = bands.len() - 1;
        let f = bands[wb].frontage();
        if f > 0.0 && (y1 - y0) / f <= MAX_STRETCH {
            bands[wb].stretch_to(y1 - y0);
        }
    }

    let mut b = Builder::default();
    for band in &bands {
        realize_band(&mut b, rng, cfg, band);
    }

    // Hallway segments.
    let mut corridors = Vec::with_capacity(k + usize::from(spine.is_some()));
    for (i, (&(lo, hi), &len)) in corridor_y.iter().zip(&lengths).enumerate() {
        corridors.push(hallway(
            &mut b,
            rng,
            cfg,
            i,
            (0.0, len),
            &[],
            |s0, s1| Rect::new(s0, lo, s1, hi),
            |c| WallSpan {
                along_x: false,
                c,
                s0: lo,
                s1: hi,
            },
        ));
    }
    if let Some((w, y0, y1)) = spine {
        corridors.push(hallway(
            &mut b,
            rng,
            cfg,
            k,
            (y0, y1),
            &corridor_y,
            |s0, s1| Rect::new(-w, s0, 0.0, s1),
            |c| WallSpan {
                along_x: true,
                c,
                s0: -w,
                s1: 0.0,
            },
        ));
        // Each corridor opens onto the spine at its west end.
        for (i, &(lo, hi)) in corridor_y.iter().enumerate() {
            let first = corridors[i].segments[0].2;
            let seg = corridors[k]
                .segments
                .iter()
                .find(|s| s.0 <= lo + 1e-9 && s.1 >= hi - 1e-9)
                .map(|s| s.2);
            if let Some(seg) = seg {
                let wall = WallSpan {
                    along_x: false,
                    c: 0.0,
                    s0: lo,
                    s1: hi,
                };
                b.door(seg, first, wall, PortalKind::Opening);
            }
        }
    }

    // Doors from rooms to the hallway segment they share the most wall with.
    let requests = std::mem::take(&mut b.requests);
    for r in requests {
        let best = corridors[r.corridor]
            .segments
            .iter()
            .map(|&(s0, s1, room)| (r.u0.max(s0), r.u1.min(s1), room))
            .filter(|o| o.1 > o.0)
            .max_by(|a, b| (a.1 - a.0).total_cmp(&(b.1 - b.0)));
        let Some((o0, o1, seg)) = best else { continue };
        let wall = r.frame.wall_v(0.0, o0, o1);
        match r.kind {
            PortalKind::Door => {
                if let Some(span) = door_in(rng, wall, door_widths(cfg)) {
                    b.door(r.room, seg, span, PortalKind::Door);
                }
            }
            PortalKind::Opening => {
                if wall.len() >= cfg.corridor_width_m[0] - 1e-9 {
                    b.door(r.room, seg, wall, PortalKind::Opening);
                }
            }
        }
    }

    connect(rng, cfg, &mut b.plan)?;
    Ok(b.plan)
}

/// Corridor `corridor`, running from `start` to `end`, cut into hallway segments at the
/// [`split_points`] (with `keep_whole` as there) and joined by openings: `rect(s0, s1)` is
/// the segment from `s0` to `s1` and `wall(c)` the wall across the corridor at `c`.
#[allow(clippy::too_many_arguments)]
fn hallway(
    b: &mut Builder,
    rng: &mut impl Rng,
    cfg: &SynthConfig,
    corridor: usize,
    (start, end): (f64, f64),
    keep_whole: &[(f64, f64)],
    rect: impl Fn(f64, f64) -> Rect,
    wall: impl Fn(f64) -> WallSpan,
) -> Corridor {
    let forbid: Vec<Request> = b
        .requests
        .iter()
        .filter(|r| r.corridor == corridor)
        .copied()
        .collect();
    let cuts = split_points(rng, start, end, &forbid, keep_whole, min_room_width(cfg));
    let mut out = Corridor::default();
    let mut s0 = start;
    for &s1 in cuts.iter().chain(std::iter::once(&end)) {
        let room = b.room(RegionLabel::Hallway, rect(s0, s1));
        if let Some(&(_, _, prev)) = out.segments.last() {
            b.door(prev, room, wall(s0), PortalKind::Opening);
        }
        out.segments.push((s0, s1, room));
        s0 = s1;
    }
    out
}

/// Where to split a corridor running from `start` to `end` into hallway segments: points that
/// leave every room a long enough wall on one segment for its door, never cut a side
/// hallway's opening or (for the spine) a corridor's junction, and make segments of 10-20 m.
fn split_points(
    rng: &mut impl Rng,
    start: f64,
    end: f64,
    requests: &[Request],
    keep_whole: &[(f64, f64)],
    min_w: f64,
) -> Vec<f64> {
    let ok = |x: f64| {
        x - start >= MIN_SEGMENT_M
            && end - x >= MIN_SEGMENT_M
            && keep_whole
                .iter()
                .all(|&(a, b)| x <= a + 1e-9 || x >= b - 1e-9)
            && requests.iter().all(|r| {
                if x <= r.u0 + 1e-9 || x >= r.u1 - 1e-9 {
                    return true;
                }
                r.kind == PortalKind::Door && (x - r.u0).max(r.u1 - x) >= min_w
            })
    };
    let mut candidates: Vec<f64> = requests
        .iter()
        .flat_map(|r| [r.u0, r.u1])
        .chain(keep_whole.windows(2).map(|w| q((w[0].1 + w[1].0) / 2.0)))
        .filter(|&x| ok(x))
        .collect();
    candidates.sort_by(f64::total_cmp);
    candidates.dedup();
    let mut cuts = Vec::new();
    let mut last = start;
    let mut want = uniform(rng, 10.0, 20.0);
    for x in candidates {
        if x - last >= want {
            cuts.push(x);
            last = x;
            want = uniform(rng, 10.0, 20.0);
        }
    }
    cuts
}

/// Places a band's units: rooms, the doors inside units, and requests for corridor doors.
fn realize_band(b: &mut Builder, rng: &mut impl Rng, cfg: &SynthConfig, band: &Band) {
    let mut u = band.u0;
    for block in &band.blocks {
        let mut prev: Option<(usize, f64)> = None;
        for unit in &block.units {
            let u1 = q(u + unit.width());
            let primary = realize_unit(b, rng, cfg, band, unit, u, u1);
            if block.linked
                && let (Some((p, pd)), Some((r, rd))) = (prev, primary)
            {
                let wall = band.frame.wall_u(u, 0.0, pd.min(rd));
                if let Some(span) = door_in(rng, wall, (1.4, 2.4)) {
                    b.door(p, r, span, PortalKind::Opening);
                }
            }
            prev = primary;
            u = u1;
        }
    }
}

/// Splits `total` into parts of at least `mins[i]`, sharing what is left in proportion to
/// `wants[i] - mins[i]`; the parts are whole millimetres and sum to `total`.
fn partition(total: f64, mins: &[f64], wants: &[f64]) -> Vec<f64> {
    let min_sum: f64 = mins.iter().sum();
    let extra: Vec<f64> = mins
        .iter()
        .zip(wants)
        .map(|(m, w)| (w - m).max(0.0) + 0.01)
        .collect();
    let extra_sum: f64 = extra.iter().sum();
    let left = (total - min_sum).max(0.0);
    let mut parts: Vec<f64> = mins
        .iter()
        .zip(&extra)
        .map(|(m, e)| q(m + left * e / extra_sum))
        .collect();
    let sum: f64 = parts.iter().sum();
    if let Some(last) = parts.last_mut() {
        *last = q(*last + total - sum);
    }
    parts
}

/// Places one unit at `[u0, u1]` of a band; returns the room on the corridor and its depth.
fn realize_unit(
    b: &mut Builder,
    rng: &mut impl Rng,
    cfg: &SynthConfig,
    band: &Band,
    unit: &Unit,
    u0: f64,
    u1: f64,
) -> Option<(usize, f64)> {
    let f = band.frame;
    let d = band.depth;
    let min_w = min_room_width(cfg);
    let request = |b: &mut Builder, room, u0, u1, kind| {
        b.requests.push(Request {
            room,
            corridor: band.corridor,
            u0,
            u1,
            frame: f,
            kind,
        });
    };
    match unit {
        Unit::Single { label, .. } => {
            let r = b.room(*label, f.rect(u0, u1, 0.0, d));
            request(b, r, u0, u1, PortalKind::Door);
            Some((r, d))
        }
        Unit::Suite {
            primary,
            back,
            back_depth,
            ..
        } => {
            let pmin = room_size(*primary).min_side_m;
            let back_min = back
                .iter()
                .map(|x| room_size(x.0).min_side_m.max(min_w))
                .fold(0.0, f64::max);
            let s = back_depth.min(d - pmin);
            if s < back_min {
                // The band is too shallow for rooms behind: the primary room takes it all.
                let r = b.room(*primary, f.rect(u0, u1, 0.0, d));
                request(b, r, u0, u1, PortalKind::Door);
                return Some((r, d));
            }
            let vb = q(d - s);
            let r = b.room(*primary, f.rect(u0, u1, 0.0, vb));
            request(b, r, u0, u1, PortalKind::Door);
            let mins: Vec<f64> = back.iter().map(|_| min_w).collect();
            let wants: Vec<f64> = back.iter().map(|x| x.1).collect();
            let mut ub = u0;
            for (&(label, _), w) in back.iter().zip(partition(u1 - u0, &mins, &wants)) {
                let ue = q(ub + w);
                let room = b.room(label, f.rect(ub, ue, vb, d));
                if let Some(span) = door_in(rng, f.wall_v(vb, ub, ue), door_widths(cfg)) {
                    b.door(room, r, span, PortalKind::Door);
                }
                ub = ue;
            }
            Some((r, vb))
        }
        Unit::Wing {
            left,
            right,
            left_w,
            stub_w,
            ..
        } => {
            let s0 = q(u0 + left_w);
            let s1 = q(s0 + stub_w);
            let stub = b.room(RegionLabel::Hallway, f.rect(s0, s1, 0.0, d));
            request(b, stub, s0, s1, PortalKind::Opening);
            for (col, cu0, cu1, edge) in [(left, u0, s0, s0), (right, s1, u1, s1)] {
                if col.is_empty() {
                    continue;
                }
                let mins: Vec<f64> = col
                    .iter()
                    .map(|x| room_size(x.0).min_side_m.max(min_w))
                    .collect();
                let wants: Vec<f64> = col.iter().map(|x| x.1).collect();
                let mut v = 0.0;
                for (&(label, _), len) in col.iter().zip(partition(d, &mins, &wants)) {
                    let ve = q(v + len);
                    let room = b.room(label, f.rect(cu0, cu1, v, ve));
                    if let Some(span) = door_in(rng, f.wall_u(edge, v, ve), door_widths(cfg)) {
                        b.door(room, stub, span, PortalKind::Door);
                    }
                    v = ve;
                }
            }
            None
        }
    }
}

/// Adds doors between touching rooms until the door graph is connected (hallways first).
fn connect(rng: &mut impl Rng, cfg: &SynthConfig, plan: &mut FloorPlan) -> Result<(), String> {
    let n = plan.rooms.len();
    let mut parent: Vec<usize> = (0..n).collect();
    fn find(p: &mut [usize], mut i: usize) -> usize {
        while p[i] != i {
            p[i] = p[p[i]];
            i = p[i];
        }
        i
    }
    for d in &plan.doors {
        let (a, b) = (find(&mut parent, d.rooms[0]), find(&mut parent, d.rooms[1]));
        parent[a] = b;
    }
    let min_wall = cfg.door_width_m[0] + 2.0 * DOOR_MARGIN_M;
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by_key(|&i| plan.rooms[i].label != RegionLabel::Hallway);
    for &i in &order {
        for j in 0..n {
            if find(&mut parent, i) == find(&mut parent, j) {
                continue;
            }
            let Some(wall) = shared_wall(&plan.rooms[i].rect, &plan.rooms[j].rect, min_wall) else {
                continue;
            };
            if let Some(span) = door_in(rng, wall, door_widths(cfg)) {
                plan.doors.push(PlanDoor {
                    rooms: [i, j],
                    span,
                    kind: PortalKind::Door,
                });
                let (a, b) = (find(&mut parent, i), find(&mut parent, j));
                parent[a] = b;
            }
        }
    }
    let root = find(&mut parent, 0);
    if (0..n).all(|i| find(&mut parent, i) == root) {
        Ok(())
    } else {
        Err("the rooms of the floor plan cannot all be joined by doors".to_owned())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn plan(seed: u64, target: usize, stairs: bool) -> FloorPlan {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let spec = LevelSpec {
            target_rooms: target,
            level: 0,
            levels: 2,
            stairs: stairs.then_some(StairsCore {
                width_m: 2.6,
                depth_m: 5.2,
            }),
        };
        plan_floor(&mut rng, &SynthConfig::default(), &spec).unwrap()
    }

    #[test]
    fn rooms_are_disjoint_and_doors_lie_on_shared_walls() {
        for (seed, target) in [(1, 5), (2, 30), (3, 80), (4, 45)] {
            let p = plan(seed, target, seed % 2 == 0);
            for (i, a) in p.rooms.iter().enumerate() {
                for b in &p.rooms[i + 1..] {
                    assert!(a.rect.overlap_area(&b.rect) < 1e-9, "{a:?} {b:?}");
                }
            }
            for d in &p.doors {
                let [a, b] = d.rooms;
                assert!(d.span.side_of(&p.rooms[a].rect).is_some(), "{d:?}");
                assert!(d.span.side_of(&p.rooms[b].rect).is_some(), "{d:?}");
                assert!(d.span.len() >= 0.9 - 1e-9);
            }
        }
    }

    #[test]
    fn stairwell_is_in_the_same_place_on_every_level() {
        for seed in 0..6 {
            let p = plan(seed, 10 + 10 * seed as usize, true);
            let s: Vec<_> = p
                .rooms
                .iter()
                .filter(|r| r.label == RegionLabel::Stairs)
                .collect();
            assert_eq!(s.len(), 1);
            assert_eq!(s[0].rect, Rect::new(0.0, 0.0, 2.6, 5.2));
        }
    }

    #[test]
    fn counts_come_close_to_the_target() {
        for (seed, target) in [(5, 5), (6, 12), (7, 33), (8, 80)] {
            let n = plan(seed, target, false).rooms.len();
            assert!(
                n.abs_diff(target) <= (target / 12).max(1) + 2,
                "{n} vs {target}"
            );
        }
    }

    #[test]
    fn partition_respects_minimums_and_total() {
        let parts = partition(5.0, &[1.3, 1.9, 1.3], &[1.5, 3.0, 1.3]);
        assert!((parts.iter().sum::<f64>() - 5.0).abs() < 1e-9);
        for (p, m) in parts.iter().zip([1.3, 1.9, 1.3]) {
            assert!(*p >= m - 1e-9);
        }
    }
}
