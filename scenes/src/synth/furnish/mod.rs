//! Furniture: mpcat40 objects placed in each room by recipes per room type, with real
//! dimensions, a named colour and material each, and a clear path for a power wheelchair.
//!
//! Every object is placed by a rule a furnisher would follow (a bed's headboard against a wall
//! with nightstands beside it, chairs around a table facing it, a mirror above a sink, a
//! television on the wall opposite the sofa) and kept only when
//!
//! - it lies inside the room, inset by half a wall's thickness;
//! - it stays out of every doorway: the door's opening, grown by 5 cm along the wall, swept
//!   1.0 m into the room;
//! - it overlaps no other object (objects resting on another, such as pillows on a bed, lie
//!   within its footprint above its surface);
//! - for objects standing on the floor, the free floor still holds a path 0.9 m wide from
//!   every door of the room to every other, and, in rooms big enough, to a spot where a
//!   circle of 1.5 m diameter (where a wheelchair turns) is free. This is checked on a 10 cm
//!   grid with a Euclidean distance transform.
//!
//! Heights (`z0`, `z1`) are relative to the room's floor.

use rand::Rng;

use super::geom::{Rect, Side, WallSpan, q, uniform};
use super::palette::{self as pal, Swatch};
use crate::taxonomy::{Mpcat40, RegionLabel};

/// Walls are drawn this far into each room (half of a 10 cm wall).
pub(crate) const WALL_HALF_M: f64 = 0.05;
/// How far a doorway is kept clear into the room, metres.
pub(crate) const DOOR_CLEAR_DEPTH_M: f64 = 1.0;
/// How far beyond each side of a door opening the doorway is kept clear, metres.
const DOOR_CLEAR_MARGIN_M: f64 = 0.05;
/// Half the width of the clear path a wheelchair needs (0.9 m).
const PATH_HALF_WIDTH_M: f64 = 0.45;
/// Radius of the circle a wheelchair turns in (1.5 m across).
const TURN_RADIUS_M: f64 = 0.75;
/// Cell size of the clearance grid, metres.
const CELL_M: f64 = 0.1;
/// Placement attempts per object.
const TRIES: usize = 14;

/// How an object is drawn (see `mesh.rs`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Shape {
    Bed,
    Pillow,
    Cabinet,
    Shelving,
    Table,
    PoolTable,
    Chair,
    Sofa,
    Counter,
    Sink {
        pedestal: bool,
    },
    Toilet,
    Bathtub,
    Shower,
    Fridge,
    Stove,
    Washer,
    /// A thin panel: screens, mirrors, pictures, boards, towels, curtains.
    Panel,
    Plant,
    Lamp,
    Pendant,
    Car,
    /// Two flights of steps with a landing, rising to the level above.
    Stairs,
    /// The top of a stair well: the opening with a railing around it.
    Stairwell,
    Railing,
    Stool,
    Treadmill,
    Fireplace,
    Clothes,
    Boxes,
    Bench,
    Tank,
    Block,
}

/// A placed object.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Item {
    pub cat: Mpcat40,
    /// What it is ("nightstand", "refrigerator").
    pub name: &'static str,
    pub rect: Rect,
    pub z0: f64,
    pub z1: f64,
    /// The height of the surface things rest on.
    pub support_z: f64,
    /// The direction its front faces (a unit vector along x or y).
    pub forward: [f64; 2],
    pub shape: Shape,
    pub color: Swatch,
    pub accent: Swatch,
    pub size_class: &'static str,
    /// The object (index into the room's items) it rests on.
    pub anchor: Option<usize>,
}

impl Item {
    /// The unit vector to its right-hand side... seen from behind: `z x forward`.
    pub fn axis1(&self) -> [f64; 2] {
        [-self.forward[1], self.forward[0]]
    }

    /// The extent across (along `axis1`).
    pub fn width(&self) -> f64 {
        if self.forward[0].abs() > 0.5 {
            self.rect.h()
        } else {
            self.rect.w()
        }
    }

    /// The extent from back to front.
    pub fn depth(&self) -> f64 {
        if self.forward[0].abs() > 0.5 {
            self.rect.w()
        } else {
            self.rect.h()
        }
    }

    /// The rectangle of local coordinates `a` in `[a0, a1]` across and `b` in `[b0, b1]` from
    /// back to front, both measured from the centre.
    pub fn local(&self, a0: f64, a1: f64, b0: f64, b1: f64) -> Rect {
        let s = self.axis1();
        let f = self.forward;
        let (cx, cy) = (self.rect.cx(), self.rect.cy());
        let p = |a: f64, b: f64| (cx + a * s[0] + b * f[0], cy + a * s[1] + b * f[1]);
        let (xa, ya) = p(a0, b0);
        let (xb, yb) = p(a1, b1);
        Rect::new(xa, ya, xb, yb)
    }

    /// A point in local coordinates.
    pub fn point(&self, a: f64, b: f64) -> [f64; 2] {
        let s = self.axis1();
        let f = self.forward;
        [
            self.rect.cx() + a * s[0] + b * f[0],
            self.rect.cy() + a * s[1] + b * f[1],
        ]
    }

    /// Whether it stands on the floor and so is in a wheelchair's way.
    pub fn blocks_floor(&self) -> bool {
        self.anchor.is_none() && self.z0 < 0.5
    }
}

/// The rectangle of an object of width `w` and depth `d` centred at `(cx, cy)` facing `f`.
fn oriented(cx: f64, cy: f64, f: [f64; 2], w: f64, d: f64) -> Rect {
    if f[0].abs() > 0.5 {
        Rect::centered(cx, cy, d, w)
    } else {
        Rect::centered(cx, cy, w, d)
    }
}

/// An object about to be placed: what it is and its sampled size and colours.
#[derive(Debug, Clone)]
struct Spec {
    cat: Mpcat40,
    name: &'static str,
    shape: Shape,
    w: f64,
    d: f64,
    h: f64,
    /// The height of its top surface for things resting on it.
    support: f64,
    color: Swatch,
    accent: Swatch,
    size_class: &'static str,
}

impl Spec {
    fn with_support(mut self, s: f64) -> Spec {
        self.support = q(s);
        self
    }

    fn with_class(mut self, c: &'static str) -> Spec {
        self.size_class = c;
        self
    }

    fn with_width(mut self, w: f64) -> Spec {
        self.w = q(w);
        self
    }
}

/// A range a size is drawn from, metres: uniform in `[lo, hi)`.
type Range = (f64, f64);

/// A kind of object, as the recipes ask for it: what it is, the ranges its width (across),
/// depth (back to front) and height are drawn from, and the palettes of its colour and accent.
/// `Furnisher::spec` draws a `Spec` from it.
#[derive(Debug, Clone, Copy)]
struct Kind {
    cat: Mpcat40,
    name: &'static str,
    shape: Shape,
    w: Range,
    d: Range,
    h: Range,
    palette: &'static [Swatch],
    accent: &'static [Swatch],
    /// The height of the surface things rest on where it is not the top (a seat), metres.
    seat: Option<f64>,
}

/// A size range a recipe sets from the room (a bed's class, a pillow's share of the bed, the
/// storey's height, a television's wall or stand).
const VARIES: Range = (0.0, 0.0);

impl Kind {
    const fn new(cat: Mpcat40, name: &'static str, shape: Shape) -> Kind {
        Kind {
            cat,
            name,
            shape,
            w: VARIES,
            d: VARIES,
            h: VARIES,
            palette: &[],
            accent: &[],
            seat: None,
        }
    }

    const fn size(mut self, w: Range, d: Range, h: Range) -> Kind {
        self.w = w;
        self.d = d;
        self.h = h;
        self
    }

    const fn colors(mut self, palette: &'static [Swatch], accent: &'static [Swatch]) -> Kind {
        self.palette = palette;
        self.accent = accent;
        self
    }

    const fn seat(mut self, z: f64) -> Kind {
        self.seat = Some(z);
        self
    }
}

mod kind;
mod path_grid;
mod place;
mod recipes;

use path_grid::PathGrid;

/// Where along a wall to put an object.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Align {
    Any,
    Center,
    End,
}

/// A door of a room, as furnishing needs it: which wall and where.
#[derive(Debug, Clone, Copy)]
pub(crate) struct RoomDoor {
    pub side: Side,
    pub span: WallSpan,
}

/// What furnishing a room needs to know.
pub(crate) struct RoomInput<'a> {
    pub label: RegionLabel,
    /// The footprint.
    pub rect: Rect,
    pub doors: &'a [RoomDoor],
    /// The height from the floor to the ceiling, metres.
    pub height_m: f64,
    /// Whether a level lies above (stairs rise to it) or not (a stair well opens here).
    pub level_above: bool,
}

struct Furnisher<'a, R: Rng> {
    rng: &'a mut R,
    label: RegionLabel,
    inner: Rect,
    keepout: Vec<Rect>,
    door_sides: Vec<Side>,
    items: Vec<Item>,
    grid: PathGrid,
}

/// Furnishes one room.
pub(crate) fn furnish(rng: &mut impl Rng, room: &RoomInput<'_>) -> Vec<Item> {
    let inner = room.rect.inset(WALL_HALF_M);
    let keepout = room
        .doors
        .iter()
        .map(|d| d.span.sweep(DOOR_CLEAR_DEPTH_M, DOOR_CLEAR_MARGIN_M))
        .collect();
    let door_points: Vec<[f64; 2]> = room
        .doors
        .iter()
        .map(|d| {
            let (c, _, _) = d.side.line(&room.rect);
            let n = d.side.inward();
            let m = d.span.mid();
            let depth = 0.6;
            if d.span.along_x {
                [m, c + n[1] * depth]
            } else {
                [c + n[0] * depth, m]
            }
        })
        .collect();
    use RegionLabel as L;
    let lives_in = !matches!(
        room.label,
        L::Closet | L::Toilet | L::Hallway | L::Stairs | L::Junk | L::UtilityRoom | L::Balcony
    );
    let turn = lives_in && inner.min_side() >= 2.0;
    let mut f = Furnisher {
        rng,
        label: room.label,
        inner,
        keepout,
        door_sides: room.doors.iter().map(|d| d.side).collect(),
        items: Vec::new(),
        grid: PathGrid::new(inner, &door_points, turn),
    };
    match room.label {
        L::Bedroom => f.bedroom(),
        L::Bathroom => f.bathroom(),
        L::Toilet => f.toilet_room(),
        L::Closet => f.closet(),
        L::Kitchen => f.kitchen(),
        L::DiningRoom => f.dining(),
        L::LivingRoom | L::FamilyRoom | L::TvRoom | L::Lounge => f.living(),
        L::Office => f.office(),
        L::Entryway => f.entryway(),
        L::Hallway => f.hallway(),
        L::Stairs => f.stairs(room.height_m, room.level_above),
        L::LaundryRoom => f.laundry(),
        L::UtilityRoom => f.utility(),
        L::Garage => f.garage(),
        L::Porch | L::Balcony | L::Outdoor => f.outdoor(),
        L::RecRoom => f.rec_room(),
        L::Workout => f.workout(),
        L::Library => f.library(),
        L::MeetingRoom | L::Classroom => f.meeting(),
        L::Bar => f.bar(),
        L::DiningBooth => f.booth(),
        L::Spa => f.spa(),
        L::Junk => f.junk(),
        L::OtherRoom | L::NoLabel => f.other(),
    }
    f.items
}

impl<R: Rng> Furnisher<'_, R> {
    fn p(&mut self, p: f64) -> bool {
        self.rng.random_bool(p)
    }

    /// Draws an object of kind `k`: its size within the kind's ranges (its size class from
    /// where the draws fall in them), then its colour and accent.
    fn spec(&mut self, k: &Kind) -> Spec {
        let mut t = 0.0;
        let mut draw = |r: Range, rng: &mut R| {
            let x = uniform(rng, r.0, r.1);
            t += if r.1 > r.0 {
                (x - r.0) / (r.1 - r.0)
            } else {
                0.5
            };
            q(x)
        };
        let w = draw(k.w, self.rng);
        let d = draw(k.d, self.rng);
        let h = draw(k.h, self.rng);
        let t = t / 3.0;
        let size_class = if t < 1.0 / 3.0 {
            "small"
        } else if t < 2.0 / 3.0 {
            "medium"
        } else {
            "large"
        };
        Spec {
            cat: k.cat,
            name: k.name,
            shape: k.shape,
            w,
            d,
            h,
            support: k.seat.map_or(h, q),
            color: pal::pick(self.rng, k.palette),
            accent: pal::pick(self.rng, k.accent),
            size_class,
        }
    }

    fn item(
        &self,
        s: &Spec,
        rect: Rect,
        forward: [f64; 2],
        z0: f64,
        anchor: Option<usize>,
    ) -> Item {
        Item {
            cat: s.cat,
            name: s.name,
            rect,
            z0: q(z0),
            z1: q(z0 + s.h),
            support_z: q(z0 + s.support),
            forward,
            shape: s.shape,
            color: s.color,
            accent: s.accent,
            size_class: s.size_class,
            anchor,
        }
    }

    /// Keeps `item` when it fits (see the module documentation) and returns its index.
    fn accept(&mut self, item: Item) -> Option<usize> {
        if !self.inner.contains(&item.rect, 1e-9) {
            return None;
        }
        match item.anchor {
            Some(a) => {
                if !self.items[a].rect.contains(&item.rect, 1e-9) {
                    return None;
                }
            }
            None => {
                if self.keepout.iter().any(|k| k.overlaps(&item.rect, 1e-9)) {
                    return None;
                }
            }
        }
        let grown = item.rect.inset(-0.005);
        for (i, o) in self.items.iter().enumerate() {
            if Some(i) == item.anchor {
                continue;
            }
            let z_overlap = item.z1.min(o.z1) - item.z0.max(o.z0);
            if z_overlap > 1e-9 && grown.overlaps(&o.rect, 0.0) {
                return None;
            }
        }
        if item.blocks_floor() {
            if !self.grid.allows(&item.rect) {
                return None;
            }
            self.grid.add(&item.rect);
        }
        self.items.push(item);
        Some(self.items.len() - 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn door_on(side: Side, rect: &Rect, s0: f64, s1: f64) -> RoomDoor {
        let (c, _, _) = side.line(rect);
        RoomDoor {
            side,
            span: WallSpan {
                along_x: side.along_x(),
                c,
                s0,
                s1,
            },
        }
    }

    #[test]
    fn a_wall_across_the_room_is_refused() {
        // A 4 x 3 m room with doors at both ends: a 3 m deep block across the middle would
        // cut the path between them.
        let rect = Rect::new(0.0, 0.0, 4.0, 3.0);
        let doors = [
            door_on(Side::West, &rect, 1.0, 2.0),
            door_on(Side::East, &rect, 1.0, 2.0),
        ];
        let inner = rect.inset(WALL_HALF_M);
        let pts = [[0.6, 1.5], [3.4, 1.5]];
        let g = PathGrid::new(inner, &pts, false);
        assert_eq!(g.doors.len(), 2);
        assert!(!g.allows(&Rect::new(1.8, 0.05, 2.2, 2.95)));
        assert!(g.allows(&Rect::new(1.8, 0.05, 2.2, 1.0)));
        let _ = doors;
    }

    #[test]
    fn bedrooms_get_beds_and_keep_doorways_clear() {
        let rect = Rect::new(0.0, 0.0, 4.2, 3.8);
        let doors = [door_on(Side::South, &rect, 0.3, 1.2)];
        for seed in 0..20 {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let items = furnish(
                &mut rng,
                &RoomInput {
                    label: RegionLabel::Bedroom,
                    rect,
                    doors: &doors,
                    height_m: 2.7,
                    level_above: false,
                },
            );
            assert!(items.iter().any(|i| i.cat == Mpcat40::Bed), "seed {seed}");
            let sweep = doors[0].span.sweep(0.9, 0.0);
            for it in &items {
                assert!(!it.rect.overlaps(&sweep, 1e-9), "{it:?}");
                assert!(rect.contains(&it.rect, 1e-9));
            }
        }
    }
}
