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

/// Every kind of object the recipes place, each defined once, grouped by the rooms they are
/// first found in.
mod kind {
    use super::{Kind, Shape as S, VARIES, pal};
    use crate::taxonomy::Mpcat40 as M;

    const BASIN: S = S::Sink { pedestal: false };
    const PEDESTAL: S = S::Sink { pedestal: true };

    // Found in many rooms.
    pub const CHAIR: Kind = Kind::new(M::Chair, "chair", S::Chair)
        .size((0.44, 0.5), (0.48, 0.55), (0.85, 0.95))
        .colors(pal::CHAIR, pal::CHAIR)
        .seat(0.46);
    pub const ARMCHAIR: Kind = Kind::new(M::Chair, "armchair", S::Sofa)
        .size((0.75, 0.9), (0.82, 0.98), (0.78, 0.9))
        .colors(pal::UPHOLSTERY, pal::WOOD)
        .seat(0.44);
    pub const SOFA: Kind = Kind::new(M::Sofa, "sofa", S::Sofa)
        .size((1.8, 2.4), (0.82, 0.98), (0.78, 0.9))
        .colors(pal::UPHOLSTERY, pal::WOOD)
        .seat(0.44);
    pub const SMALL_SOFA: Kind = Kind::new(M::Sofa, "sofa", S::Sofa)
        .size((1.6, 2.2), (0.82, 0.98), (0.78, 0.9))
        .colors(pal::UPHOLSTERY, pal::WOOD)
        .seat(0.44);
    pub const PLANT: Kind = Kind::new(M::Plant, "potted plant", S::Plant)
        .size((0.35, 0.6), (0.35, 0.6), (0.6, 1.5))
        .colors(pal::FOLIAGE, pal::POT);
    pub const PICTURE: Kind = Kind::new(M::Picture, "picture", S::Panel)
        .size((0.4, 1.0), (0.03, 0.04), (0.35, 0.7))
        .colors(pal::PICTURE, pal::WOOD);
    pub const SHELF: Kind = Kind::new(M::Shelving, "shelf", S::Shelving)
        .size((0.8, 1.8), (0.3, 0.42), (1.6, 2.1))
        .colors(pal::WOOD, pal::BOXES);
    pub const BOXES: Kind = Kind::new(M::Objects, "boxes", S::Boxes)
        .size((0.4, 0.8), (0.35, 0.6), (0.3, 0.7))
        .colors(pal::BOXES, pal::BOXES);
    pub const TABLE_LAMP: Kind = Kind::new(M::Lighting, "table lamp", S::Lamp)
        .size((0.22, 0.3), (0.22, 0.3), (0.4, 0.55))
        .colors(pal::LAMP, pal::METAL);
    pub const FLOOR_LAMP: Kind = Kind::new(M::Lighting, "floor lamp", S::Lamp)
        .size((0.35, 0.45), (0.35, 0.45), (1.5, 1.75))
        .colors(pal::LAMP, pal::METAL);
    pub const MIRROR: Kind = Kind::new(M::Mirror, "mirror", S::Panel)
        .size(VARIES, (0.03, 0.03), VARIES)
        .colors(pal::MIRROR, pal::METAL);
    pub const TOWEL: Kind = Kind::new(M::Towel, "towel", S::Panel)
        .size((0.35, 0.6), (0.05, 0.06), (0.45, 0.7))
        .colors(pal::TOWEL, pal::METAL);
    pub const TV: Kind = Kind::new(M::TvMonitor, "tv", S::Panel)
        .size(VARIES, (0.06, 0.08), (0.55, 0.85))
        .colors(pal::SCREEN, pal::SCREEN);
    pub const DESK: Kind = Kind::new(M::Table, "desk", S::Table)
        .size((1.1, 1.6), (0.6, 0.75), (0.73, 0.76))
        .colors(pal::TABLE, pal::WOOD);
    pub const OFFICE_CHAIR: Kind = Kind::new(M::Chair, "office chair", S::Chair)
        .size((0.55, 0.62), (0.55, 0.62), (0.9, 1.05))
        .colors(pal::CHAIR, pal::METAL)
        .seat(0.48);
    pub const MONITOR: Kind = Kind::new(M::TvMonitor, "computer monitor", S::Panel)
        .size((0.5, 0.65), (0.05, 0.06), (0.35, 0.45))
        .colors(pal::SCREEN, pal::SCREEN);
    pub const TOILET: Kind = Kind::new(M::Toilet, "toilet", S::Toilet)
        .size((0.38, 0.44), (0.66, 0.75), (0.72, 0.8))
        .colors(pal::PORCELAIN, pal::PORCELAIN);
    pub const SHOWER: Kind = Kind::new(M::Shower, "shower", S::Shower)
        .size((0.85, 1.0), (0.85, 1.0), (1.95, 2.1))
        .colors(pal::GLASS, pal::PORCELAIN);
    pub const EXERCISE_BIKE: Kind = Kind::new(M::GymEquipment, "exercise bike", S::Block)
        .size((0.55, 0.62), (1.1, 1.3), (1.2, 1.4))
        .colors(pal::METAL, pal::SCREEN);

    // Bedroom.
    pub const BED: Kind = Kind::new(M::Bed, "bed", S::Bed)
        .size(VARIES, VARIES, (0.9, 1.15))
        .colors(pal::TEXTILE, pal::WOOD);
    pub const PILLOW: Kind = Kind::new(M::Cushion, "pillow", S::Pillow)
        .size(VARIES, (0.32, 0.4), (0.1, 0.15))
        .colors(pal::TEXTILE, pal::TEXTILE);
    pub const NIGHTSTAND: Kind = Kind::new(M::ChestOfDrawers, "nightstand", S::Cabinet)
        .size((0.42, 0.55), (0.38, 0.45), (0.5, 0.65))
        .colors(pal::WOOD, pal::WOOD);
    pub const DRESSER: Kind = Kind::new(M::ChestOfDrawers, "dresser", S::Cabinet)
        .size((1.0, 1.6), (0.45, 0.55), (0.75, 0.95))
        .colors(pal::WOOD, pal::WOOD);
    pub const WARDROBE: Kind = Kind::new(M::Cabinet, "wardrobe", S::Cabinet)
        .size((1.0, 1.8), (0.55, 0.62), (1.9, 2.1))
        .colors(pal::WOOD, pal::WOOD);
    pub const CURTAIN: Kind = Kind::new(M::Curtain, "curtain", S::Panel)
        .size((1.2, 2.2), (0.06, 0.08), (1.5, 1.7))
        .colors(pal::TEXTILE, pal::METAL);

    // Bathroom and toilet.
    pub const VANITY: Kind = Kind::new(M::Cabinet, "vanity", S::Counter)
        .size((0.6, 1.5), (0.5, 0.56), (0.8, 0.86))
        .colors(pal::COUNTER_TOP, pal::WOOD);
    pub const VANITY_SINK: Kind = Kind::new(M::Sink, "sink", BASIN)
        .size((0.42, 0.5), (0.34, 0.4), (0.12, 0.16))
        .colors(pal::PORCELAIN, pal::METAL);
    pub const PEDESTAL_SINK: Kind = Kind::new(M::Sink, "sink", PEDESTAL)
        .size((0.5, 0.6), (0.42, 0.5), (0.82, 0.88))
        .colors(pal::PORCELAIN, pal::METAL);
    pub const BATHTUB: Kind = Kind::new(M::Bathtub, "bathtub", S::Bathtub)
        .size((1.52, 1.7), (0.76, 0.81), (0.5, 0.6))
        .colors(pal::PORCELAIN, pal::METAL);
    pub const HAND_BASIN: Kind = Kind::new(M::Sink, "hand basin", BASIN)
        .size((0.38, 0.45), (0.28, 0.34), (0.12, 0.15))
        .colors(pal::PORCELAIN, pal::METAL);

    // Closet.
    pub const HANGING_CLOTHES: Kind = Kind::new(M::Clothes, "hanging clothes", S::Clothes)
        .size((0.8, 2.0), (0.5, 0.6), (1.5, 1.8))
        .colors(pal::CLOTHES, pal::METAL);
    pub const CHEST_OF_DRAWERS: Kind = Kind::new(M::ChestOfDrawers, "chest of drawers", S::Cabinet)
        .size((0.6, 1.0), (0.45, 0.5), (0.8, 1.1))
        .colors(pal::WOOD, pal::WOOD);

    // Kitchen.
    pub const COUNTER: Kind = Kind::new(M::Counter, "counter", S::Counter)
        .size((1.8, 4.0), (0.6, 0.65), (0.9, 0.92))
        .colors(pal::COUNTER_TOP, pal::WOOD);
    pub const SECOND_COUNTER: Kind = Kind::new(M::Counter, "counter", S::Counter)
        .size((1.5, 3.0), (0.6, 0.65), (0.9, 0.92))
        .colors(pal::COUNTER_TOP, pal::WOOD);
    pub const KITCHEN_SINK: Kind = Kind::new(M::Sink, "kitchen sink", BASIN)
        .size((0.55, 0.8), (0.42, 0.48), (0.03, 0.05))
        .colors(pal::APPLIANCE, pal::METAL);
    pub const STOVE: Kind = Kind::new(M::Appliances, "stove", S::Stove)
        .size((0.76, 0.76), (0.62, 0.66), (0.91, 0.93))
        .colors(pal::APPLIANCE, pal::SCREEN);
    pub const FRIDGE: Kind = Kind::new(M::Appliances, "refrigerator", S::Fridge)
        .size((0.76, 0.91), (0.68, 0.76), (1.7, 1.85))
        .colors(pal::APPLIANCE, pal::METAL);
    pub const MICROWAVE: Kind = Kind::new(M::Appliances, "microwave", S::Block)
        .size((0.45, 0.55), (0.34, 0.4), (0.27, 0.32))
        .colors(pal::APPLIANCE, pal::SCREEN);
    pub const KITCHEN_ISLAND: Kind = Kind::new(M::Counter, "kitchen island", S::Counter)
        .size((0.9, 1.0), (1.5, 2.4), (0.9, 0.92))
        .colors(pal::COUNTER_TOP, pal::WOOD);
    pub const KITCHEN_STOOL: Kind = Kind::new(M::Stool, "bar stool", S::Stool)
        .size((0.36, 0.4), (0.36, 0.4), (0.65, 0.75))
        .colors(pal::CHAIR, pal::METAL);
    pub const KITCHEN_TABLE: Kind = Kind::new(M::Table, "kitchen table", S::Table)
        .size((0.75, 0.9), (0.9, 1.2), (0.73, 0.76))
        .colors(pal::TABLE, pal::WOOD);
    pub const PANTRY_CABINET: Kind = Kind::new(M::Cabinet, "pantry cabinet", S::Cabinet)
        .size((0.6, 1.0), (0.5, 0.6), (1.9, 2.1))
        .colors(pal::WOOD, pal::WOOD);

    // Dining room.
    pub const DINING_TABLE: Kind = Kind::new(M::Table, "dining table", S::Table)
        .size((0.9, 1.1), (1.4, 2.4), (0.74, 0.77))
        .colors(pal::TABLE, pal::WOOD);
    pub const PENDANT_LAMP: Kind = Kind::new(M::Lighting, "pendant lamp", S::Pendant)
        .size((0.35, 0.55), (0.35, 0.55), (0.25, 0.35))
        .colors(pal::LAMP, pal::METAL);
    pub const SIDEBOARD: Kind = Kind::new(M::Cabinet, "sideboard", S::Cabinet)
        .size((1.2, 1.8), (0.42, 0.5), (0.8, 0.9))
        .colors(pal::WOOD, pal::WOOD);

    // Living rooms.
    pub const CUSHION: Kind = Kind::new(M::Cushion, "cushion", S::Pillow)
        .size((0.38, 0.45), (0.12, 0.16), (0.36, 0.42))
        .colors(pal::TEXTILE, pal::TEXTILE);
    pub const COFFEE_TABLE: Kind = Kind::new(M::Table, "coffee table", S::Table)
        .size((0.9, 1.3), (0.5, 0.7), (0.4, 0.46))
        .colors(pal::TABLE, pal::WOOD);
    pub const TV_STAND: Kind = Kind::new(M::Furniture, "tv stand", S::Cabinet)
        .size((1.2, 1.8), (0.4, 0.5), (0.45, 0.6))
        .colors(pal::WOOD, pal::WOOD);
    pub const SIDE_TABLE: Kind = Kind::new(M::Table, "side table", S::Table)
        .size((0.4, 0.55), (0.4, 0.55), (0.5, 0.6))
        .colors(pal::TABLE, pal::WOOD);
    pub const LOUNGE_CHAIR: Kind = Kind::new(M::Seating, "armchair", S::Sofa)
        .size((0.75, 0.95), (0.82, 0.98), (0.78, 0.9))
        .colors(pal::UPHOLSTERY, pal::WOOD)
        .seat(0.44);
    pub const FIREPLACE: Kind = Kind::new(M::Fireplace, "fireplace", S::Fireplace)
        .size((1.2, 1.6), (0.4, 0.55), (1.0, 1.2))
        .colors(pal::FIREPLACE, pal::SCREEN);
    pub const GAME_TABLE: Kind = Kind::new(M::Table, "game table", S::Table)
        .size((0.8, 1.0), (0.8, 1.2), (0.72, 0.76))
        .colors(pal::TABLE, pal::WOOD);

    // Office.
    pub const FILING_CABINET: Kind = Kind::new(M::Cabinet, "filing cabinet", S::Cabinet)
        .size((0.4, 0.5), (0.55, 0.65), (0.7, 1.3))
        .colors(pal::WOOD, pal::WOOD);
    pub const WHITEBOARD: Kind = Kind::new(M::BoardPanel, "whiteboard", S::Panel)
        .size((0.9, 1.8), (0.03, 0.04), (0.6, 1.0))
        .colors(pal::BOARD, pal::METAL);

    // Entryway and hallway.
    pub const ENTRY_BENCH: Kind = Kind::new(M::Seating, "bench", S::Bench)
        .size((0.9, 1.4), (0.35, 0.45), (0.44, 0.5))
        .colors(pal::WOOD, pal::TEXTILE);
    pub const SHOE_CABINET: Kind = Kind::new(M::Cabinet, "shoe cabinet", S::Cabinet)
        .size((0.8, 1.2), (0.32, 0.4), (0.8, 1.1))
        .colors(pal::WOOD, pal::WOOD);
    pub const COAT_RACK: Kind = Kind::new(M::Furniture, "coat rack", S::Lamp)
        .size((0.45, 0.5), (0.45, 0.5), (1.7, 1.85))
        .colors(pal::WOOD, pal::METAL);
    pub const CONSOLE_TABLE: Kind = Kind::new(M::Table, "console table", S::Table)
        .size((0.9, 1.2), (0.3, 0.4), (0.75, 0.8))
        .colors(pal::TABLE, pal::WOOD);
    pub const HALL_TABLE: Kind = Kind::new(M::Table, "console table", S::Table)
        .size((0.8, 1.1), (0.3, 0.35), (0.75, 0.8))
        .colors(pal::TABLE, pal::WOOD);

    // Stairs.
    pub const STAIRS: Kind = Kind::new(M::Stairs, "stairs", S::Stairs)
        .size((1.9, 2.1), (3.1, 3.4), VARIES)
        .colors(pal::WOOD, pal::METAL);
    pub const STAIR_WELL: Kind = Kind::new(M::Stairs, "stair well", S::Stairwell)
        .size((1.9, 2.1), (3.1, 3.4), (1.0, 1.0))
        .colors(pal::WOOD, pal::METAL);

    // Laundry and utility rooms, garage.
    pub const WASHER: Kind = Kind::new(M::Appliances, "washing machine", S::Washer)
        .size((0.6, 0.69), (0.6, 0.7), (0.85, 0.9))
        .colors(pal::APPLIANCE, pal::SCREEN);
    pub const DRYER: Kind = Kind::new(M::Appliances, "dryer", S::Block)
        .size((0.6, 0.69), (0.6, 0.7), (0.85, 0.9))
        .colors(pal::APPLIANCE, pal::SCREEN);
    pub const UTILITY_SINK: Kind = Kind::new(M::Sink, "utility sink", PEDESTAL)
        .size((0.5, 0.6), (0.48, 0.55), (0.86, 0.9))
        .colors(pal::PORCELAIN, pal::METAL);
    pub const FOLDING_COUNTER: Kind = Kind::new(M::Counter, "folding counter", S::Counter)
        .size((1.0, 1.8), (0.55, 0.62), (0.88, 0.92))
        .colors(pal::COUNTER_TOP, pal::WOOD);
    pub const LAUNDRY_BASKET: Kind = Kind::new(M::Objects, "laundry basket", S::Boxes)
        .size((0.4, 0.55), (0.35, 0.45), (0.4, 0.55))
        .colors(pal::BOXES, pal::TEXTILE);
    pub const WATER_HEATER: Kind = Kind::new(M::Appliances, "water heater", S::Tank)
        .size((0.5, 0.65), (0.5, 0.65), (1.3, 1.6))
        .colors(pal::APPLIANCE, pal::METAL);
    pub const FURNACE: Kind = Kind::new(M::Appliances, "furnace", S::Block)
        .size((0.55, 0.8), (0.65, 0.8), (1.2, 1.5))
        .colors(pal::APPLIANCE, pal::METAL);
    pub const UTILITY_CABINET: Kind = Kind::new(M::Cabinet, "cabinet", S::Cabinet)
        .size((0.6, 1.2), (0.45, 0.6), (0.8, 1.9))
        .colors(pal::WOOD, pal::WOOD);
    pub const CAR: Kind = Kind::new(M::Misc, "car", S::Car)
        .size((1.75, 1.9), (4.2, 4.8), (1.4, 1.5))
        .colors(pal::CAR, pal::SCREEN);
    pub const WORKBENCH: Kind = Kind::new(M::Table, "workbench", S::Table)
        .size((1.4, 2.0), (0.6, 0.75), (0.85, 0.9))
        .colors(pal::TABLE, pal::WOOD);
    pub const TOOL_CABINET: Kind = Kind::new(M::Cabinet, "tool cabinet", S::Cabinet)
        .size((0.6, 1.2), (0.45, 0.6), (0.9, 1.8))
        .colors(pal::METAL, pal::METAL);

    // Porch, balcony and outdoors.
    pub const RAILING: Kind = Kind::new(M::Railing, "railing", S::Railing)
        .size((2.0, 6.0), (0.05, 0.06), (0.95, 1.05))
        .colors(pal::METAL, pal::WOOD);
    pub const OUTDOOR_TABLE: Kind = Kind::new(M::Table, "outdoor table", S::Table)
        .size((0.75, 1.0), (0.75, 1.2), (0.72, 0.76))
        .colors(pal::TABLE, pal::WOOD);
    pub const GARDEN_BENCH: Kind = Kind::new(M::Seating, "bench", S::Bench)
        .size((1.0, 1.6), (0.4, 0.5), (0.44, 0.5))
        .colors(pal::WOOD, pal::TEXTILE);
    pub const GRILL: Kind = Kind::new(M::Appliances, "grill", S::Stove)
        .size((0.9, 1.2), (0.5, 0.6), (0.95, 1.05))
        .colors(pal::METAL, pal::SCREEN);

    // Rec room, workout room, library.
    pub const POOL_TABLE: Kind = Kind::new(M::Table, "pool table", S::PoolTable)
        .size((1.4, 1.5), (2.5, 2.7), (0.78, 0.82))
        .colors(pal::WOOD, pal::FELT);
    pub const CARD_TABLE: Kind = Kind::new(M::Table, "card table", S::Table)
        .size((0.8, 0.9), (0.8, 0.9), (0.72, 0.75))
        .colors(pal::TABLE, pal::WOOD);
    pub const TREADMILL: Kind = Kind::new(M::GymEquipment, "treadmill", S::Treadmill)
        .size((0.75, 0.85), (1.8, 2.0), (1.3, 1.45))
        .colors(pal::METAL, pal::SCREEN);
    pub const WEIGHT_BENCH: Kind = Kind::new(M::GymEquipment, "weight bench", S::Bench)
        .size((0.5, 0.6), (1.2, 1.4), (0.44, 0.5))
        .colors(pal::METAL, pal::UPHOLSTERY);
    pub const WEIGHT_RACK: Kind = Kind::new(M::GymEquipment, "weight rack", S::Shelving)
        .size((1.0, 1.4), (0.45, 0.6), (0.9, 1.1))
        .colors(pal::METAL, pal::METAL);
    pub const READING_TABLE: Kind = Kind::new(M::Table, "reading table", S::Table)
        .size((0.8, 1.0), (1.2, 1.8), (0.74, 0.76))
        .colors(pal::TABLE, pal::WOOD);

    // Meeting room and classroom.
    pub const BLACKBOARD: Kind = Kind::new(M::BoardPanel, "blackboard", S::Panel)
        .size((1.8, 3.0), (0.03, 0.04), (0.9, 1.2))
        .colors(pal::BOARD, pal::WOOD);
    pub const SCHOOL_DESK: Kind = Kind::new(M::Table, "school desk", S::Table)
        .size((0.6, 0.7), (0.5, 0.55), (0.7, 0.74))
        .colors(pal::TABLE, pal::WOOD);
    pub const CONFERENCE_TABLE: Kind = Kind::new(M::Table, "conference table", S::Table)
        .size((1.0, 1.4), (2.4, 4.0), (0.74, 0.76))
        .colors(pal::TABLE, pal::WOOD);
    pub const MEETING_CABINET: Kind = Kind::new(M::Cabinet, "cabinet", S::Cabinet)
        .size((0.8, 1.4), (0.45, 0.55), (0.8, 0.95))
        .colors(pal::WOOD, pal::WOOD);

    // Bar and dining booth.
    pub const BAR_COUNTER: Kind = Kind::new(M::Counter, "bar counter", S::Counter)
        .size((2.0, 3.5), (0.55, 0.65), (1.02, 1.1))
        .colors(pal::COUNTER_TOP, pal::WOOD);
    pub const BAR_STOOL: Kind = Kind::new(M::Stool, "bar stool", S::Stool)
        .size((0.36, 0.4), (0.36, 0.4), (0.7, 0.8))
        .colors(pal::CHAIR, pal::METAL);
    pub const WINE_FRIDGE: Kind = Kind::new(M::Appliances, "wine fridge", S::Fridge)
        .size((0.5, 0.6), (0.55, 0.6), (0.85, 0.9))
        .colors(pal::APPLIANCE, pal::METAL);
    pub const BAR_TABLE: Kind = Kind::new(M::Table, "bar table", S::Table)
        .size((0.6, 0.8), (0.6, 0.8), (1.0, 1.05))
        .colors(pal::TABLE, pal::WOOD);
    pub const BOOTH_TABLE: Kind = Kind::new(M::Table, "booth table", S::Table)
        .size((0.7, 0.8), (1.1, 1.5), (0.72, 0.76))
        .colors(pal::TABLE, pal::WOOD);
    pub const BOOTH_BENCH: Kind = Kind::new(M::Seating, "booth bench", S::Sofa)
        .size(VARIES, (0.5, 0.6), (0.9, 1.0))
        .colors(pal::UPHOLSTERY, pal::WOOD)
        .seat(0.45);

    // Spa.
    pub const HOT_TUB: Kind = Kind::new(M::Bathtub, "hot tub", S::Bathtub)
        .size((1.8, 2.1), (1.8, 2.1), (0.85, 0.95))
        .colors(pal::PORCELAIN, pal::WOOD);
    pub const SAUNA_BENCH: Kind = Kind::new(M::Seating, "sauna bench", S::Bench)
        .size((1.5, 2.2), (0.5, 0.6), (0.45, 0.5))
        .colors(pal::WOOD, pal::WOOD);

    // Junk and other rooms.
    pub const OLD_FURNITURE: Kind = Kind::new(M::Misc, "old furniture", S::Block)
        .size((0.6, 1.2), (0.5, 0.8), (0.6, 1.2))
        .colors(pal::WOOD, pal::WOOD);
    pub const OTHER_CABINET: Kind = Kind::new(M::Cabinet, "cabinet", S::Cabinet)
        .size((0.8, 1.4), (0.45, 0.6), (0.8, 1.9))
        .colors(pal::WOOD, pal::WOOD);
    pub const TABLE: Kind = Kind::new(M::Table, "table", S::Table)
        .size((0.8, 1.0), (1.0, 1.6), (0.72, 0.76))
        .colors(pal::TABLE, pal::WOOD);
    pub const PIANO: Kind = Kind::new(M::Furniture, "piano", S::Cabinet)
        .size((1.4, 1.6), (0.58, 0.68), (1.15, 1.3))
        .colors(pal::SCREEN, pal::WOOD);
}

/// Where along a wall to put an object.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Align {
    Any,
    Center,
    End,
}

/// The free-floor check: a grid over the room with the cells where doors are.
struct PathGrid {
    x0: f64,
    y0: f64,
    nx: usize,
    ny: usize,
    /// Cells covered by objects on the floor.
    occupied: Vec<bool>,
    /// Distance from each cell's centre to the walls, metres.
    wall_clear: Vec<f64>,
    /// One cell just inside each door.
    doors: Vec<usize>,
    /// Whether a turning circle must stay reachable.
    turn: bool,
}

impl PathGrid {
    fn new(inner: Rect, door_points: &[[f64; 2]], turn: bool) -> PathGrid {
        let nx = ((inner.w() / CELL_M).ceil() as usize).max(1);
        let ny = ((inner.h() / CELL_M).ceil() as usize).max(1);
        let mut wall_clear = vec![0.0; nx * ny];
        for j in 0..ny {
            for i in 0..nx {
                let x = inner.x0 + (i as f64 + 0.5) * CELL_M;
                let y = inner.y0 + (j as f64 + 0.5) * CELL_M;
                wall_clear[j * nx + i] = inner.inner_distance(x, y);
            }
        }
        let mut g = PathGrid {
            x0: inner.x0,
            y0: inner.y0,
            nx,
            ny,
            occupied: vec![false; nx * ny],
            wall_clear,
            doors: Vec::new(),
            turn: false,
        };
        g.doors = door_points
            .iter()
            .filter_map(|p| g.cell_of(p[0], p[1]))
            .collect();
        g.doors.sort_unstable();
        g.doors.dedup();
        // Door cells that the empty room cannot reach (an odd corner) are not held against the
        // furniture; the turning circle is asked for only where the empty room has one.
        let clear = g.clearance(&g.occupied);
        let seen = g.reach(&clear);
        g.doors.retain(|&d| seen[d]);
        g.turn = turn
            && seen
                .iter()
                .zip(&clear)
                .any(|(s, c)| *s && *c >= TURN_RADIUS_M);
        g
    }

    fn cell_of(&self, x: f64, y: f64) -> Option<usize> {
        let i = ((x - self.x0) / CELL_M).floor();
        let j = ((y - self.y0) / CELL_M).floor();
        if i < 0.0 || j < 0.0 || i as usize >= self.nx || j as usize >= self.ny {
            return None;
        }
        Some(j as usize * self.nx + i as usize)
    }

    fn mark(&self, occ: &mut [bool], r: &Rect) {
        let i0 = ((r.x0 - self.x0) / CELL_M).floor().max(0.0) as usize;
        let j0 = ((r.y0 - self.y0) / CELL_M).floor().max(0.0) as usize;
        let i1 = (((r.x1 - self.x0) / CELL_M).ceil().max(0.0) as usize).min(self.nx);
        let j1 = (((r.y1 - self.y0) / CELL_M).ceil().max(0.0) as usize).min(self.ny);
        for j in j0..j1 {
            for i in i0..i1 {
                occ[j * self.nx + i] = true;
            }
        }
    }

    /// The clearance of each cell: its distance to the nearest wall or object, metres, taken
    /// short by half a cell's diagonal so that it never overstates the true distance.
    fn clearance(&self, occ: &[bool]) -> Vec<f64> {
        let sq = edt(occ, self.nx, self.ny);
        sq.iter()
            .zip(&self.wall_clear)
            .map(|(d2, w)| {
                let obj = d2.sqrt() * CELL_M - CELL_M * std::f64::consts::FRAC_1_SQRT_2;
                obj.min(*w)
            })
            .collect()
    }

    /// The cells reachable through cells of clearance at least half the path width from the
    /// first door.
    fn reach(&self, clear: &[f64]) -> Vec<bool> {
        let mut seen = vec![false; clear.len()];
        let Some(&start) = self.doors.first() else {
            return seen;
        };
        if clear[start] < PATH_HALF_WIDTH_M {
            return seen;
        }
        let mut stack = vec![start];
        seen[start] = true;
        while let Some(c) = stack.pop() {
            let (i, j) = (c % self.nx, c / self.nx);
            let mut push = |n: usize| {
                if !seen[n] && clear[n] >= PATH_HALF_WIDTH_M {
                    seen[n] = true;
                    stack.push(n);
                }
            };
            if i > 0 {
                push(c - 1);
            }
            if i + 1 < self.nx {
                push(c + 1);
            }
            if j > 0 {
                push(c - self.nx);
            }
            if j + 1 < self.ny {
                push(c + self.nx);
            }
        }
        seen
    }

    /// Whether the doors stay joined (and the turning circle reachable) with `r` added.
    fn allows(&self, r: &Rect) -> bool {
        if self.doors.is_empty() {
            return true;
        }
        let mut occ = self.occupied.clone();
        self.mark(&mut occ, r);
        let clear = self.clearance(&occ);
        let seen = self.reach(&clear);
        if !self.doors.iter().all(|&d| seen[d]) {
            return false;
        }
        !self.turn
            || seen
                .iter()
                .zip(&clear)
                .any(|(s, c)| *s && *c >= TURN_RADIUS_M)
    }

    fn add(&mut self, r: &Rect) {
        let mut occ = std::mem::take(&mut self.occupied);
        self.mark(&mut occ, r);
        self.occupied = occ;
    }
}

/// Squared Euclidean distance (in cells) from every cell to the nearest occupied one
/// (Felzenszwalb and Huttenlocher's separable transform).
fn edt(occ: &[bool], nx: usize, ny: usize) -> Vec<f64> {
    // A large finite stand-in for infinity keeps the parabola intersections finite.
    const FAR: f64 = 1e12;
    let mut f: Vec<f64> = occ.iter().map(|&o| if o { 0.0 } else { FAR }).collect();
    let n = nx.max(ny);
    let mut line = vec![0.0; n];
    let mut out = vec![0.0; n];
    let mut v = vec![0usize; n];
    let mut z = vec![0.0; n + 1];
    for i in 0..nx {
        for j in 0..ny {
            line[j] = f[j * nx + i];
        }
        edt_1d(&line[..ny], &mut out[..ny], &mut v, &mut z);
        for j in 0..ny {
            f[j * nx + i] = out[j];
        }
    }
    for j in 0..ny {
        line[..nx].copy_from_slice(&f[j * nx..(j + 1) * nx]);
        edt_1d(&line[..nx], &mut out[..nx], &mut v, &mut z);
        f[j * nx..(j + 1) * nx].copy_from_slice(&out[..nx]);
    }
    f
}

fn edt_1d(f: &[f64], d: &mut [f64], v: &mut [usize], z: &mut [f64]) {
    let n = f.len();
    if n == 0 {
        return;
    }
    let sq = |i: usize| (i * i) as f64;
    let mut k = 0usize;
    v[0] = 0;
    z[0] = f64::NEG_INFINITY;
    z[1] = f64::INFINITY;
    for qi in 1..n {
        let mut s;
        loop {
            let p = v[k];
            s = ((f[qi] + sq(qi)) - (f[p] + sq(p))) / (2.0 * (qi - p) as f64);
            if s <= z[k] && k > 0 {
                k -= 1;
            } else {
                break;
            }
        }
        k += 1;
        v[k] = qi;
        z[k] = s;
        z[k + 1] = f64::INFINITY;
    }
    k = 0;
    for (qi, dq) in d.iter_mut().enumerate() {
        while z[k + 1] < qi as f64 {
            k += 1;
        }
        let p = v[k];
        *dq = (qi as f64 - p as f64).powi(2) + f[p];
    }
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

    /// The walls, those without doors first, each group in random order.
    fn sides(&mut self) -> Vec<Side> {
        let mut sides = Side::ALL.to_vec();
        for i in (1..sides.len()).rev() {
            let j = self.rng.random_range(0..=i);
            sides.swap(i, j);
        }
        sides.sort_by_key(|s| self.door_sides.contains(s));
        sides
    }

    /// Puts `s` with its back against `side`, centred at `along` on the wall, at height `z0`.
    fn against(&mut self, s: &Spec, side: Side, along: f64, z0: f64) -> Option<usize> {
        let f = side.inward();
        let i = self.inner;
        let (cx, cy) = match side {
            Side::South => (along, i.y0 + s.d / 2.0),
            Side::North => (along, i.y1 - s.d / 2.0),
            Side::West => (i.x0 + s.d / 2.0, along),
            Side::East => (i.x1 - s.d / 2.0, along),
        };
        let item = self.item(s, oriented(q(cx), q(cy), f, s.w, s.d), f, z0, None);
        self.accept(item)
    }

    /// The range of centres along a wall for an object of width `w`.
    fn along_range(&self, side: Side, w: f64) -> Option<(f64, f64)> {
        let (lo, hi) = if side.along_x() {
            (self.inner.x0, self.inner.x1)
        } else {
            (self.inner.y0, self.inner.y1)
        };
        let (a, b) = (lo + w / 2.0, hi - w / 2.0);
        (b >= a).then_some((a, b))
    }

    /// Puts `s` against some wall at height `z0`.
    fn on_wall(&mut self, s: &Spec, align: Align, z0: f64) -> Option<usize> {
        let sides = self.sides();
        for t in 0..TRIES {
            let side = sides[t % 4];
            let Some((a, b)) = self.along_range(side, s.w) else {
                continue;
            };
            let along = match align {
                Align::Any => uniform(self.rng, a, b),
                Align::Center => {
                    let m = (a + b) / 2.0;
                    let j = ((b - a) / 2.0).min(0.3);
                    uniform(self.rng, m - j, m + j)
                }
                Align::End => {
                    if self.rng.random_bool(0.5) {
                        a
                    } else {
                        b
                    }
                }
            };
            if let Some(i) = self.against(s, side, along, z0) {
                return Some(i);
            }
        }
        None
    }

    fn wall(&mut self, s: &Spec, align: Align) -> Option<usize> {
        self.on_wall(s, align, 0.0)
    }

    /// Like [`Self::wall`], narrowing the object (down to `min_w`) until it fits.
    fn wall_fit(&mut self, s: &Spec, align: Align, min_w: f64) -> Option<usize> {
        let mut w = s.w;
        while w >= min_w - 1e-9 {
            if let Some(i) = self.wall(&s.clone().with_width(w), align) {
                return Some(i);
            }
            w *= 0.8;
        }
        None
    }

    /// Puts `s` beside `anchor` along the same wall, on its right (`right`) or left.
    fn beside(&mut self, anchor: usize, s: &Spec, right: bool, gap: f64) -> Option<usize> {
        let a = &self.items[anchor];
        let off = (a.width() / 2.0 + gap + s.w / 2.0) * if right { 1.0 } else { -1.0 };
        let c = a.point(off, -a.depth() / 2.0 + s.d / 2.0);
        let f = a.forward;
        let item = self.item(s, oriented(q(c[0]), q(c[1]), f, s.w, s.d), f, 0.0, None);
        self.accept(item)
    }

    /// Puts `s` in front of `anchor`, `gap` away, facing it (`facing`) or the same way.
    fn front(&mut self, anchor: usize, s: &Spec, gap: f64, facing: bool) -> Option<usize> {
        let a = &self.items[anchor];
        let c = a.point(0.0, a.depth() / 2.0 + gap + s.d / 2.0);
        let f = if facing {
            [-a.forward[0], -a.forward[1]]
        } else {
            a.forward
        };
        let item = self.item(s, oriented(q(c[0]), q(c[1]), f, s.w, s.d), f, 0.0, None);
        self.accept(item)
    }

    /// Puts `s` at the side of `anchor`, `gap` away, turned to face it.
    fn flank(&mut self, anchor: usize, s: &Spec, right: bool, gap: f64) -> Option<usize> {
        let a = &self.items[anchor];
        let sign = if right { 1.0 } else { -1.0 };
        let c = a.point(sign * (a.width() / 2.0 + gap + s.d / 2.0), 0.0);
        let s1 = a.axis1();
        let f = [-sign * s1[0], -sign * s1[1]];
        let item = self.item(s, oriented(q(c[0]), q(c[1]), f, s.w, s.d), f, 0.0, None);
        self.accept(item)
    }

    /// Puts `s` against the wall facing `anchor`'s front, across from it, at height `z0`.
    fn opposite(&mut self, anchor: usize, s: &Spec, z0: f64) -> Option<usize> {
        let a = &self.items[anchor];
        let side = Side::facing([-a.forward[0], -a.forward[1]]);
        let along = if side.along_x() {
            a.rect.cx()
        } else {
            a.rect.cy()
        };
        self.against(s, side, along, z0)
    }

    /// Puts `s` against the wall behind `anchor`, centred on it, at height `z0`.
    fn above(&mut self, anchor: usize, s: &Spec, z0: f64) -> Option<usize> {
        let a = &self.items[anchor];
        let side = Side::facing(a.forward);
        let along = if side.along_x() {
            a.rect.cx()
        } else {
            a.rect.cy()
        };
        self.against(s, side, along, z0)
    }

    /// Puts `s` free-standing near the middle of the room, along its longer side.
    fn center(&mut self, s: &Spec) -> Option<usize> {
        let i = self.inner;
        for t in 0..TRIES {
            let long_x = i.w() >= i.h();
            let f: [f64; 2] = match (long_x, self.rng.random_bool(0.5)) {
                // An object faces across the room's long axis when its depth is its long side.
                (true, true) => [1.0, 0.0],
                (true, false) => [-1.0, 0.0],
                (false, true) => [0.0, 1.0],
                (false, false) => [0.0, -1.0],
            };
            let (w_x, w_y) = if f[0].abs() > 0.5 {
                (s.d, s.w)
            } else {
                (s.w, s.d)
            };
            let spread = 0.15 + 0.05 * t as f64;
            let jx = ((i.w() - w_x) / 2.0).max(0.0) * spread;
            let jy = ((i.h() - w_y) / 2.0).max(0.0) * spread;
            let cx = i.cx() + uniform(self.rng, -jx, jx);
            let cy = i.cy() + uniform(self.rng, -jy, jy);
            let item = self.item(s, oriented(q(cx), q(cy), f, s.w, s.d), f, 0.0, None);
            if let Some(k) = self.accept(item) {
                return Some(k);
            }
        }
        None
    }

    /// Puts `s` on top of `anchor` at local `(a, b)`.
    fn on_top(&mut self, anchor: usize, s: &Spec, a: f64, b: f64) -> Option<usize> {
        let an = &self.items[anchor];
        let c = an.point(a, b);
        let f = an.forward;
        let z0 = an.support_z;
        let item = self.item(
            s,
            oriented(q(c[0]), q(c[1]), f, s.w, s.d),
            f,
            z0,
            Some(anchor),
        );
        self.accept(item)
    }

    /// Hangs `s` at height `z0` above the centre of `anchor`.
    fn hang_over(&mut self, anchor: usize, s: &Spec, z0: f64) -> Option<usize> {
        let an = &self.items[anchor];
        let (cx, cy, f) = (an.rect.cx(), an.rect.cy(), an.forward);
        let item = self.item(s, oriented(q(cx), q(cy), f, s.w, s.d), f, z0, None);
        self.accept(item)
    }

    /// Chairs (or benches) around a table, facing it: along both long sides, and at the ends
    /// when `ends`; at most `max`.
    fn around(&mut self, table: usize, make: &dyn Fn(&mut Self) -> Spec, max: usize, ends: bool) {
        let t = self.items[table].clone();
        let probe = make(self);
        let (tw, td) = (t.width(), t.depth());
        // The long sides are the ones along the table's longer extent.
        let long_is_depth = td >= tw;
        let (long, short) = if long_is_depth { (td, tw) } else { (tw, td) };
        let per_side = ((long / probe.w.max(0.5)).floor() as usize).clamp(1, 6);
        let mut spots: Vec<(f64, f64, [f64; 2])> = Vec::new();
        let gap = 0.05;
        for k in 0..per_side {
            let along = -long / 2.0 + long * (k as f64 + 0.5) / per_side as f64;
            for sign in [1.0, -1.0] {
                let off = sign * (short / 2.0 + gap + probe.d / 2.0);
                let (a, b) = if long_is_depth {
                    (off, along)
                } else {
                    (along, off)
                };
                spots.push((a, b, [0.0, 0.0]));
            }
        }
        if ends && long >= 1.5 {
            for sign in [1.0, -1.0] {
                let off = sign * (long / 2.0 + gap + probe.d / 2.0);
                let (a, b) = if long_is_depth {
                    (0.0, off)
                } else {
                    (off, 0.0)
                };
                spots.push((a, b, [0.0, 0.0]));
            }
        }
        let mut placed = 0;
        for (a, b, _) in spots {
            if placed >= max {
                break;
            }
            let s = if placed == 0 {
                probe.clone()
            } else {
                make(self)
            };
            let c = t.point(a, b);
            // Face the table: forward points from the chair to the table's centre.
            let (dx, dy) = (t.rect.cx() - c[0], t.rect.cy() - c[1]);
            let f = if dx.abs() > dy.abs() {
                [dx.signum(), 0.0]
            } else {
                [0.0, dy.signum()]
            };
            let item = self.item(&s, oriented(q(c[0]), q(c[1]), f, s.w, s.d), f, 0.0, None);
            if self.accept(item).is_some() {
                placed += 1;
            }
        }
    }

    // Objects found in many rooms, and the common ways of placing them.

    /// A shelf unit of wood or metal.
    fn shelf(&mut self, name: &'static str) -> Spec {
        let palette = if self.p(0.7) { pal::WOOD } else { pal::METAL };
        self.spec(&Kind {
            name,
            palette,
            ..kind::SHELF
        })
    }

    /// `n` shelf units against the walls, each narrowed (down to `min_w`) until it fits.
    fn shelves(&mut self, name: &'static str, n: usize, min_w: f64) {
        for _ in 0..n {
            let s = self.shelf(name);
            self.wall_fit(&s, Align::Any, min_w);
        }
    }

    fn mirror(&mut self, w: Range, h: Range) -> Spec {
        self.spec(&Kind {
            w,
            h,
            ..kind::MIRROR
        })
    }

    fn tv(&mut self, w: Range) -> Spec {
        self.spec(&Kind { w, ..kind::TV })
    }

    /// Something against a corner, such as a plant.
    fn corner(&mut self, s: &Spec) -> Option<usize> {
        self.wall(s, Align::End)
    }

    /// A `k` against a wall.
    fn put_wall(&mut self, k: &Kind, align: Align) -> Option<usize> {
        let s = self.spec(k);
        self.wall(&s, align)
    }

    /// A `k` against a wall, narrowed (down to `min_w`) until it fits.
    fn put_wall_fit(&mut self, k: &Kind, align: Align, min_w: f64) -> Option<usize> {
        let s = self.spec(k);
        self.wall_fit(&s, align, min_w)
    }

    /// A `k` on a wall at height `z0`.
    fn put_on_wall(&mut self, k: &Kind, align: Align, z0: f64) -> Option<usize> {
        let s = self.spec(k);
        self.on_wall(&s, align, z0)
    }

    /// A `k` against a corner.
    fn put_corner(&mut self, k: &Kind) -> Option<usize> {
        let s = self.spec(k);
        self.corner(&s)
    }

    /// A `k` free-standing near the middle of the room.
    fn put_center(&mut self, k: &Kind) -> Option<usize> {
        let s = self.spec(k);
        self.center(&s)
    }

    /// A `table` near the middle of the room with up to `max` seats of kind `seat` around it
    /// (see [`Self::around`]).
    fn seated_table(&mut self, table: &Kind, seat: &Kind, max: usize, ends: bool) -> Option<usize> {
        let t = self.put_center(table)?;
        self.around(t, &|f: &mut Self| f.spec(seat), max, ends);
        Some(t)
    }

    /// With probability `p`, a table lamp on `stand` (where it was placed).
    fn lamp_on(&mut self, stand: Option<usize>, p: f64) {
        if let Some(st) = stand
            && self.p(p)
        {
            let l = self.spec(&kind::TABLE_LAMP);
            self.on_top(st, &l, 0.0, 0.0);
        }
    }

    fn pictures(&mut self, n: usize) {
        for _ in 0..n {
            let s = self.spec(&kind::PICTURE);
            let z0 = uniform(self.rng, 1.2, 1.5);
            self.on_wall(&s, Align::Any, z0);
        }
    }

    // Recipes, one per room type.

    fn bedroom(&mut self) {
        let beds = [
            ("king", 1.93, 2.03),
            ("queen", 1.52, 2.03),
            ("full", 1.37, 1.91),
            ("twin", 0.99, 1.91),
        ];
        let side = self.inner.min_side();
        let first = if side >= 3.6 {
            self.rng.random_range(0..2)
        } else if side >= 2.9 {
            self.rng.random_range(1..3)
        } else {
            self.rng.random_range(2..4)
        };
        let mut bed = None;
        for &(class, w, d) in &beds[first..] {
            let s = self
                .spec(&Kind {
                    w: (w, w),
                    d: (d, d),
                    ..kind::BED
                })
                .with_support(uniform(self.rng, 0.5, 0.62))
                .with_class(class);
            bed = self.wall(&s, Align::Center);
            if bed.is_some() {
                break;
            }
        }
        if let Some(b) = bed {
            let (bw, bd) = (self.items[b].width(), self.items[b].depth());
            let color = pal::pick(self.rng, pal::TEXTILE);
            let n = if bw < 1.2 { 1 } else { 2 };
            for k in 0..n {
                let mut s = self.spec(&Kind {
                    w: (
                        (bw / n as f64 - 0.12).min(0.7),
                        (bw / n as f64 - 0.08).min(0.75),
                    ),
                    ..kind::PILLOW
                });
                s.color = color;
                let a = if n == 1 {
                    0.0
                } else {
                    (k as f64 - 0.5) * bw / 2.0
                };
                self.on_top(b, &s, a, -bd / 2.0 + 0.09 + s.d / 2.0);
            }
            for right in [false, true] {
                if self.p(0.8) {
                    let s = self.spec(&kind::NIGHTSTAND);
                    let ns = self.beside(b, &s, right, 0.05);
                    self.lamp_on(ns, 0.6);
                }
            }
            if self.p(0.4) {
                let s = self.spec(&kind::PICTURE);
                self.above(b, &s, 1.25);
            }
        }
        if self.p(0.65)
            && let Some(d) = self.put_wall(&kind::DRESSER, Align::Any)
            && self.p(0.25)
        {
            let t = self.tv((0.6, 0.9));
            let dd = self.items[d].depth();
            self.on_top(d, &t, 0.0, -dd / 2.0 + 0.06);
        }
        if self.p(0.3) {
            self.put_wall(&kind::WARDROBE, Align::End);
        }
        if self.p(0.25) {
            self.desk_with_chair();
        }
        if self.p(0.2) {
            self.put_corner(&kind::ARMCHAIR);
        }
        if self.p(0.3) {
            self.put_corner(&kind::PLANT);
        }
        if self.p(0.3) {
            self.put_on_wall(&kind::CURTAIN, Align::Center, 0.6);
        }
    }

    fn desk_with_chair(&mut self) -> Option<usize> {
        let d = self.put_wall(&kind::DESK, Align::Any)?;
        let c = self.spec(&kind::OFFICE_CHAIR);
        self.front(d, &c, 0.05, true);
        if self.p(0.6) {
            let m = self.spec(&kind::MONITOR);
            let dd = self.items[d].depth();
            self.on_top(d, &m, 0.0, -dd / 2.0 + 0.12);
        }
        Some(d)
    }

    fn sink_with_mirror(&mut self) {
        if self.p(0.7)
            && let Some(v) = self.put_wall_fit(&kind::VANITY, Align::Any, 0.6)
        {
            let vw = self.items[v].width();
            let n = if vw >= 1.3 { 2 } else { 1 };
            for k in 0..n {
                let sink = self.spec(&kind::VANITY_SINK);
                let a = if n == 1 {
                    0.0
                } else {
                    (k as f64 - 0.5) * vw / 2.0
                };
                self.on_top(v, &sink, a, 0.0);
            }
            let m = self.mirror((0.5, vw.max(0.55)), (0.6, 0.9));
            self.above(v, &m, 1.05);
            return;
        }
        if let Some(sk) = self.put_wall(&kind::PEDESTAL_SINK, Align::Any) {
            let m = self.mirror((0.45, 0.6), (0.6, 0.8));
            self.above(sk, &m, 1.05);
        }
    }

    fn bathroom(&mut self) {
        self.put_wall(&kind::TOILET, Align::Any);
        self.sink_with_mirror();
        let tub = if self.p(0.6) {
            self.put_wall(&kind::BATHTUB, Align::End)
        } else {
            None
        };
        if tub.is_none() {
            self.put_wall(&kind::SHOWER, Align::End);
        }
        let towels = self.rng.random_range(1..=2);
        for _ in 0..towels {
            let s = self.spec(&kind::TOWEL);
            let z0 = uniform(self.rng, 0.9, 1.1);
            self.on_wall(&s, Align::Any, z0);
        }
        if self.p(0.3) {
            let s = self.shelf("linen shelf");
            let s = Spec {
                w: q(s.w.min(0.8)),
                ..s
            };
            self.wall(&s, Align::End);
        }
        if self.p(0.1) {
            self.put_corner(&kind::PLANT);
        }
    }

    fn toilet_room(&mut self) {
        self.put_wall(&kind::TOILET, Align::Any);
        if let Some(sk) = self.put_on_wall(&kind::HAND_BASIN, Align::Any, 0.72) {
            let m = self.mirror((0.35, 0.45), (0.45, 0.6));
            self.above(sk, &m, 1.05);
        }
        self.put_on_wall(&kind::TOWEL, Align::Any, 0.95);
    }

    fn closet(&mut self) {
        let n = self.rng.random_range(1..=2);
        for _ in 0..n {
            self.put_wall_fit(&kind::HANGING_CLOTHES, Align::Any, 0.5);
        }
        self.shelves("shelf", 1, 0.5);
        if self.p(0.3) {
            self.put_wall(&kind::CHEST_OF_DRAWERS, Align::Any);
        }
        if self.p(0.4) {
            self.put_corner(&kind::BOXES);
        }
    }

    fn kitchen(&mut self) {
        if let Some(c) = self.put_wall_fit(&kind::COUNTER, Align::End, 1.0) {
            let (cw, cd) = (self.items[c].width(), self.items[c].depth());
            let sink = self.spec(&kind::KITCHEN_SINK);
            let slack = ((cw - sink.w) / 2.0 - 0.05).max(0.0);
            let a = uniform(self.rng, -slack, slack);
            self.on_top(c, &sink, a, 0.0);
            let right = self.p(0.5);
            let stove = self.spec(&kind::STOVE);
            if self.beside(c, &stove, right, 0.02).is_none() {
                self.wall(&stove, Align::Any);
            }
            let fridge = self.spec(&kind::FRIDGE);
            if self.beside(c, &fridge, !right, 0.02).is_none() {
                self.wall(&fridge, Align::End);
            }
            if self.p(0.5) {
                let m = self.spec(&kind::MICROWAVE);
                let a = (cw - m.w) / 2.0 - 0.02;
                let a = if self.p(0.5) { a } else { -a };
                self.on_top(c, &m, a, -cd / 2.0 + m.d / 2.0 + 0.02);
            }
        }
        if self.p(0.5) {
            self.put_wall_fit(&kind::SECOND_COUNTER, Align::End, 1.0);
        }
        if self.inner.min_side() >= 3.4 && self.p(0.6) {
            if let Some(i) = self.put_center(&kind::KITCHEN_ISLAND)
                && self.p(0.6)
            {
                let stool = |f: &mut Self| f.spec(&kind::KITCHEN_STOOL);
                self.around(i, &stool, 3, false);
            }
        } else if self.p(0.35) {
            self.seated_table(&kind::KITCHEN_TABLE, &kind::CHAIR, 4, false);
        }
        if self.p(0.3) {
            self.put_wall(&kind::PANTRY_CABINET, Align::End);
        }
        if self.p(0.2) {
            self.put_corner(&kind::PLANT);
        }
    }

    fn dining(&mut self) {
        if let Some(t) = self.seated_table(&kind::DINING_TABLE, &kind::CHAIR, 8, true)
            && self.p(0.5)
        {
            let l = self.spec(&kind::PENDANT_LAMP);
            let z0 = uniform(self.rng, 1.55, 1.75);
            self.hang_over(t, &l, z0);
        }
        if self.p(0.5) {
            self.put_wall(&kind::SIDEBOARD, Align::Center);
        }
        if self.p(0.3) {
            self.put_corner(&kind::PLANT);
        }
        if self.p(0.5) {
            self.pictures(1);
        }
    }

    fn living(&mut self) {
        let big_tv = self.label == RegionLabel::TvRoom;
        let sofa = self.put_wall(&kind::SOFA, Align::Center);
        if let Some(sf) = sofa {
            let (sw, sd) = (self.items[sf].width(), self.items[sf].depth());
            let n = self.rng.random_range(2..=3);
            let color = pal::pick(self.rng, pal::TEXTILE);
            for k in 0..n {
                let mut c = self.spec(&kind::CUSHION);
                c.color = color;
                let inner = sw - 0.5;
                let a = -inner / 2.0 + inner * (k as f64 + 0.5) / n as f64;
                self.on_top(sf, &c, a, -sd / 2.0 + 0.21 + c.d / 2.0);
            }
            let coffee = if self.p(0.8) {
                let t = self.spec(&kind::COFFEE_TABLE);
                self.front(sf, &t, 0.45, false)
            } else {
                None
            };
            if let Some(ct) = coffee {
                for right in [false, true] {
                    if self.p(0.45) {
                        let a = self.spec(&kind::ARMCHAIR);
                        self.flank(ct, &a, right, 0.35);
                    }
                }
            }
            let stand = self.spec(&kind::TV_STAND);
            let tv_w: (f64, f64) = if big_tv { (1.3, 1.8) } else { (0.95, 1.45) };
            if self.p(0.6)
                && let Some(st) = self.opposite(sf, &stand, 0.0)
            {
                let t = self.tv((tv_w.0.min(stand.w), tv_w.1.min(stand.w)));
                let dd = self.items[st].depth();
                self.on_top(st, &t, 0.0, -dd / 2.0 + 0.08);
            } else {
                let t = self.tv(tv_w);
                self.opposite(sf, &t, 1.0);
            }
            if self.p(0.4) {
                let t = self.spec(&kind::SIDE_TABLE);
                let right = self.p(0.5);
                let st = self.beside(sf, &t, right, 0.05);
                self.lamp_on(st, 0.5);
            }
            if self.p(0.5) {
                let p = self.spec(&kind::PICTURE);
                self.above(sf, &p, 1.2);
            }
        }
        if big_tv && self.p(0.5) {
            self.put_wall(&kind::SMALL_SOFA, Align::Center);
        }
        if self.label == RegionLabel::Lounge {
            let n = self.rng.random_range(1..=3);
            for _ in 0..n {
                self.put_wall(&kind::LOUNGE_CHAIR, Align::Any);
            }
        }
        if matches!(
            self.label,
            RegionLabel::LivingRoom | RegionLabel::FamilyRoom
        ) && self.p(0.25)
        {
            self.put_wall(&kind::FIREPLACE, Align::Center);
        }
        if self.p(0.35) {
            let s = self.shelf("bookshelf");
            self.wall(&s, Align::Any);
        }
        if self.label == RegionLabel::FamilyRoom && self.p(0.3) {
            self.seated_table(&kind::GAME_TABLE, &kind::CHAIR, 4, false);
        }
        let plants = self.rng.random_range(0..=2);
        for _ in 0..plants {
            self.put_corner(&kind::PLANT);
        }
        if self.p(0.3) {
            self.put_corner(&kind::FLOOR_LAMP);
        }
    }

    fn office(&mut self) {
        self.desk_with_chair();
        if self.inner.min_side() >= 3.2 && self.p(0.35) {
            self.desk_with_chair();
        }
        if self.p(0.7) {
            let s = self.shelf("bookshelf");
            self.wall(&s, Align::Any);
        }
        if self.p(0.5) {
            self.put_wall(&kind::FILING_CABINET, Align::End);
        }
        if self.p(0.3) {
            self.put_on_wall(&kind::WHITEBOARD, Align::Center, 0.9);
        }
        if self.p(0.3) {
            self.put_corner(&kind::PLANT);
        }
    }

    fn entryway(&mut self) {
        if self.p(0.5) {
            self.put_wall(&kind::ENTRY_BENCH, Align::Any);
        }
        if self.p(0.4) {
            self.put_wall(&kind::SHOE_CABINET, Align::Any);
        }
        if self.p(0.4) {
            self.put_corner(&kind::COAT_RACK);
        }
        if self.p(0.3) {
            self.put_wall(&kind::CONSOLE_TABLE, Align::Any);
        }
        if self.p(0.5) {
            let s = self.mirror((0.5, 0.9), (0.7, 1.1));
            self.on_wall(&s, Align::Any, 0.9);
        }
        if self.p(0.4) {
            self.put_corner(&kind::PLANT);
        }
    }

    fn hallway(&mut self) {
        let n = self.rng.random_range(0..=3);
        self.pictures(n);
        if self.inner.min_side() >= 1.75 {
            if self.p(0.3) {
                let s = self.spec(&kind::PLANT);
                let s = Spec {
                    w: q(s.w.min(0.4)),
                    d: q(s.d.min(0.4)),
                    ..s
                };
                self.corner(&s);
            }
            if self.p(0.2) {
                self.put_wall(&kind::HALL_TABLE, Align::Any);
            }
        }
    }

    fn stairs(&mut self, height: f64, level_above: bool) {
        let s = if level_above {
            let h = height - 0.02;
            self.spec(&Kind {
                h: (h, h),
                ..kind::STAIRS
            })
        } else {
            self.spec(&kind::STAIR_WELL)
        };
        if self.wall(&s, Align::Center).is_none() {
            let s = s.with_width(1.9);
            self.wall(&s, Align::Any);
        }
    }

    fn laundry(&mut self) {
        if let Some(wm) = self.put_wall(&kind::WASHER, Align::End) {
            let d = self.spec(&kind::DRYER);
            let right = self.p(0.5);
            if self.beside(wm, &d, right, 0.03).is_none() {
                self.beside(wm, &d, !right, 0.03);
            }
        }
        if self.p(0.45) {
            self.put_wall(&kind::UTILITY_SINK, Align::Any);
        }
        if self.p(0.5) {
            self.shelves("shelf", 1, 0.6);
        }
        if self.p(0.3) {
            self.put_wall_fit(&kind::FOLDING_COUNTER, Align::Any, 0.8);
        }
        if self.p(0.4) {
            self.put_corner(&kind::LAUNDRY_BASKET);
        }
    }

    fn utility(&mut self) {
        if self.p(0.6) {
            self.put_corner(&kind::WATER_HEATER);
        }
        if self.p(0.3) {
            self.put_wall(&kind::FURNACE, Align::Any);
        }
        let n = self.rng.random_range(1..=2);
        self.shelves("shelf", n, 0.6);
        if self.p(0.4) {
            self.put_wall(&kind::UTILITY_CABINET, Align::Any);
        }
        if self.p(0.5) {
            self.put_corner(&kind::BOXES);
        }
    }

    fn garage(&mut self) {
        self.put_center(&kind::CAR);
        let n = self.rng.random_range(1..=2);
        self.shelves("shelf", n, 0.6);
        if self.p(0.5) {
            self.put_wall(&kind::WORKBENCH, Align::Any);
        }
        if self.p(0.4) {
            self.put_wall(&kind::TOOL_CABINET, Align::Any);
        }
        if self.p(0.5) {
            self.put_corner(&kind::BOXES);
        }
    }

    fn outdoor(&mut self) {
        self.put_wall_fit(&kind::RAILING, Align::Center, 1.0);
        if self.p(0.6) {
            self.seated_table(&kind::OUTDOOR_TABLE, &kind::CHAIR, 4, false);
        }
        if self.p(0.5) {
            self.put_wall(&kind::GARDEN_BENCH, Align::Any);
        }
        if self.label != RegionLabel::Balcony && self.p(0.3) {
            self.put_wall(&kind::GRILL, Align::End);
        }
        let plants = self.rng.random_range(1..=4);
        for _ in 0..plants {
            self.put_corner(&kind::PLANT);
        }
    }

    fn rec_room(&mut self) {
        self.put_center(&kind::POOL_TABLE);
        if self.p(0.5) {
            self.put_wall(&kind::SMALL_SOFA, Align::Center);
        }
        if self.p(0.4) {
            let t = self.tv((1.0, 1.5));
            self.on_wall(&t, Align::Center, 1.0);
        }
        if self.p(0.3) {
            let s = self.shelf("shelf");
            self.wall(&s, Align::Any);
        }
        if self.p(0.3) {
            self.seated_table(&kind::CARD_TABLE, &kind::CHAIR, 4, false);
        }
    }

    fn workout(&mut self) {
        self.put_wall(&kind::TREADMILL, Align::Any);
        if self.p(0.7) {
            self.put_center(&kind::WEIGHT_BENCH);
        }
        if self.p(0.6) {
            self.put_wall(&kind::WEIGHT_RACK, Align::Any);
        }
        if self.p(0.5) {
            self.put_wall(&kind::EXERCISE_BIKE, Align::Any);
        }
        if self.p(0.6) {
            let s = self.mirror((1.4, 2.4), (1.2, 1.5));
            self.on_wall(&s, Align::Center, 0.5);
        }
    }

    fn library(&mut self) {
        let n = self.rng.random_range(2..=4);
        self.shelves("bookshelf", n, 0.8);
        if self.p(0.6) {
            self.seated_table(&kind::READING_TABLE, &kind::CHAIR, 6, false);
        }
        if self.p(0.5) {
            self.put_corner(&kind::ARMCHAIR);
        }
        if self.p(0.4) {
            self.put_corner(&kind::FLOOR_LAMP);
        }
    }

    fn meeting(&mut self) {
        let classroom = self.label == RegionLabel::Classroom;
        if classroom {
            self.put_on_wall(&kind::BLACKBOARD, Align::Center, 0.9);
            // Rows of desks facing the room's long axis, each with its chair.
            let n = self.rng.random_range(6..=16);
            for _ in 0..n {
                if let Some(di) = self.put_center(&kind::SCHOOL_DESK) {
                    let c = self.spec(&kind::CHAIR);
                    self.front(di, &c, 0.05, true);
                }
            }
            return;
        }
        self.seated_table(&kind::CONFERENCE_TABLE, &kind::CHAIR, 12, true);
        if self.p(0.7) {
            let t = self.tv((1.2, 1.8));
            self.on_wall(&t, Align::Center, 1.0);
        }
        if self.p(0.3) {
            self.put_wall(&kind::MEETING_CABINET, Align::Any);
        }
        if self.p(0.3) {
            self.put_corner(&kind::PLANT);
        }
    }

    fn bar(&mut self) {
        if let Some(c) = self.put_wall_fit(&kind::BAR_COUNTER, Align::Center, 1.2) {
            let n = self.rng.random_range(2..=4);
            let cw = self.items[c].width();
            for k in 0..n {
                let st = self.spec(&kind::BAR_STOOL);
                let a = -cw / 2.0 + cw * (k as f64 + 0.5) / n as f64;
                let it = &self.items[c];
                let p = it.point(a, it.depth() / 2.0 + 0.1 + st.d / 2.0);
                let f = [-it.forward[0], -it.forward[1]];
                let item = self.item(&st, oriented(q(p[0]), q(p[1]), f, st.w, st.d), f, 0.0, None);
                self.accept(item);
            }
        }
        if self.p(0.6) {
            let s = self.shelf("liquor shelf");
            self.wall(&s, Align::Any);
        }
        if self.p(0.4) {
            self.put_wall(&kind::WINE_FRIDGE, Align::End);
        }
        if self.p(0.4) {
            self.seated_table(&kind::BAR_TABLE, &kind::BAR_STOOL, 3, false);
        }
    }

    fn booth(&mut self) {
        if let Some(t) = self.put_center(&kind::BOOTH_TABLE) {
            let bench = |f: &mut Self| {
                let w = f.items[t].depth();
                f.spec(&Kind {
                    w: (w, w),
                    ..kind::BOOTH_BENCH
                })
            };
            self.around(t, &bench, 2, false);
        }
        if self.p(0.4) {
            self.pictures(1);
        }
    }

    fn spa(&mut self) {
        if self.p(0.6) {
            self.put_wall(&kind::HOT_TUB, Align::End);
        } else {
            self.put_wall_fit(&kind::SAUNA_BENCH, Align::Any, 1.0);
        }
        if self.p(0.4) {
            self.put_wall(&kind::SHOWER, Align::End);
        }
        let n = self.rng.random_range(1..=3);
        for _ in 0..n {
            self.put_on_wall(&kind::TOWEL, Align::Any, 1.0);
        }
        if self.p(0.3) {
            self.put_corner(&kind::PLANT);
        }
    }

    fn junk(&mut self) {
        let n = self.rng.random_range(3..=7);
        for _ in 0..n {
            let s = self.spec(&kind::BOXES);
            if self.p(0.5) {
                self.corner(&s);
            } else {
                self.wall(&s, Align::Any);
            }
        }
        if self.p(0.6) {
            self.shelves("shelf", 1, 0.6);
        }
        if self.p(0.4) {
            self.put_wall(&kind::OLD_FURNITURE, Align::Any);
        }
    }

    fn other(&mut self) {
        let n = self.rng.random_range(2..=5);
        for _ in 0..n {
            match self.rng.random_range(0..10) {
                0 => {
                    self.put_wall(&kind::OTHER_CABINET, Align::Any);
                }
                1 => {
                    let s = self.shelf("shelf");
                    self.wall(&s, Align::Any);
                }
                2 => {
                    self.seated_table(&kind::TABLE, &kind::CHAIR, 4, false);
                }
                3 => {
                    self.put_wall(&kind::SMALL_SOFA, Align::Center);
                }
                4 => {
                    self.put_corner(&kind::ARMCHAIR);
                }
                5 => {
                    self.desk_with_chair();
                }
                6 => {
                    self.put_corner(&kind::BOXES);
                }
                7 => {
                    self.put_corner(&kind::PLANT);
                }
                8 => {
                    self.put_wall(&kind::PIANO, Align::Any);
                }
                _ => {
                    self.put_wall(&kind::EXERCISE_BIKE, Align::Any);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn edt_matches_brute_force() {
        let (nx, ny) = (13, 9);
        let mut occ = vec![false; nx * ny];
        for &(i, j) in &[(2, 3), (10, 1), (6, 7)] {
            occ[j * nx + i] = true;
        }
        let d = edt(&occ, nx, ny);
        for j in 0..ny {
            for i in 0..nx {
                let want = [(2, 3), (10, 1), (6, 7)]
                    .iter()
                    .map(|&(a, b): &(i32, i32)| {
                        ((i as i32 - a).pow(2) + (j as i32 - b).pow(2)) as f64
                    })
                    .fold(f64::INFINITY, f64::min);
                assert_eq!(d[j * nx + i], want, "{i} {j}");
            }
        }
    }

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
