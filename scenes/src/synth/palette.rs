//! Named colours and materials: per-category palettes for objects, floor finishes by room
//! type, and wall paints.

use rand::Rng;
use serde::{Deserialize, Serialize};

use super::geom::uniform;
use crate::taxonomy::RegionLabel;

/// A surface material. Its [`Material::id`] is the `material_id` of the region mesh faces.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Material {
    /// Painted plaster (walls).
    Paint,
    /// Wood, bare or varnished.
    Wood,
    /// Ceramic or stone tiles (floors).
    Tile,
    /// Carpet.
    Carpet,
    /// Concrete.
    Concrete,
    /// Stone: granite, marble, slate.
    Stone,
    /// Woven fabric.
    Fabric,
    /// Leather.
    Leather,
    /// Porcelain and ceramic ware.
    Ceramic,
    /// Metal.
    Metal,
    /// Glass.
    Glass,
    /// Plastic.
    Plastic,
    /// Leaves.
    Plant,
    /// Paper and cardboard.
    Paper,
}

impl Material {
    /// Every material, by id.
    pub const ALL: [Material; 14] = [
        Material::Paint,
        Material::Wood,
        Material::Tile,
        Material::Carpet,
        Material::Concrete,
        Material::Stone,
        Material::Fabric,
        Material::Leather,
        Material::Ceramic,
        Material::Metal,
        Material::Glass,
        Material::Plastic,
        Material::Plant,
        Material::Paper,
    ];

    /// The `material_id` written on mesh faces of this material.
    pub fn id(self) -> i32 {
        self as i32
    }

    /// The material's name ("wood").
    pub fn name(self) -> &'static str {
        match self {
            Material::Paint => "paint",
            Material::Wood => "wood",
            Material::Tile => "tile",
            Material::Carpet => "carpet",
            Material::Concrete => "concrete",
            Material::Stone => "stone",
            Material::Fabric => "fabric",
            Material::Leather => "leather",
            Material::Ceramic => "ceramic",
            Material::Metal => "metal",
            Material::Glass => "glass",
            Material::Plastic => "plastic",
            Material::Plant => "plant",
            Material::Paper => "paper",
        }
    }
}

/// A named colour of a material.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Swatch {
    pub name: &'static str,
    pub rgb: [u8; 3],
    pub material: Material,
}

const fn sw(name: &'static str, r: u8, g: u8, b: u8, material: Material) -> Swatch {
    Swatch {
        name,
        rgb: [r, g, b],
        material,
    }
}

use Material as M;

/// Wooden furniture: frames, cabinets, tables, shelves.
pub(crate) const WOOD: &[Swatch] = &[
    sw("light brown", 196, 158, 112, M::Wood),
    sw("brown", 139, 94, 58, M::Wood),
    sw("dark brown", 88, 60, 44, M::Wood),
    sw("reddish brown", 128, 62, 44, M::Wood),
    sw("white", 236, 234, 228, M::Wood),
    sw("black", 38, 36, 36, M::Wood),
    sw("grey", 128, 128, 126, M::Wood),
];
/// Bed linen, pillows and cushions.
pub(crate) const TEXTILE: &[Swatch] = &[
    sw("white", 242, 242, 238, M::Fabric),
    sw("grey", 150, 152, 156, M::Fabric),
    sw("navy blue", 36, 50, 100, M::Fabric),
    sw("light blue", 150, 190, 225, M::Fabric),
    sw("green", 70, 130, 80, M::Fabric),
    sw("beige", 220, 200, 165, M::Fabric),
    sw("red", 180, 40, 45, M::Fabric),
    sw("pink", 232, 160, 180, M::Fabric),
    sw("yellow", 235, 200, 70, M::Fabric),
    sw("purple", 110, 70, 140, M::Fabric),
    sw("orange", 230, 130, 50, M::Fabric),
    sw("teal", 40, 130, 130, M::Fabric),
];
/// Sofas and armchairs.
pub(crate) const UPHOLSTERY: &[Swatch] = &[
    sw("grey", 130, 132, 136, M::Fabric),
    sw("dark grey", 70, 72, 76, M::Fabric),
    sw("beige", 210, 190, 155, M::Fabric),
    sw("brown", 110, 70, 45, M::Leather),
    sw("black", 30, 30, 32, M::Leather),
    sw("navy blue", 40, 55, 105, M::Fabric),
    sw("green", 60, 110, 70, M::Fabric),
    sw("red", 160, 40, 40, M::Fabric),
    sw("white", 235, 235, 230, M::Fabric),
    sw("mustard yellow", 205, 160, 50, M::Fabric),
];
/// Chairs and stools.
pub(crate) const CHAIR: &[Swatch] = &[
    sw("brown", 139, 94, 58, M::Wood),
    sw("light brown", 196, 158, 112, M::Wood),
    sw("black", 35, 35, 35, M::Plastic),
    sw("white", 238, 238, 236, M::Plastic),
    sw("grey", 140, 140, 140, M::Fabric),
    sw("red", 180, 45, 45, M::Plastic),
    sw("blue", 50, 90, 170, M::Fabric),
];
/// Table tops.
pub(crate) const TABLE: &[Swatch] = &[
    sw("light brown", 196, 158, 112, M::Wood),
    sw("brown", 139, 94, 58, M::Wood),
    sw("dark brown", 88, 60, 44, M::Wood),
    sw("white", 238, 238, 236, M::Wood),
    sw("black", 36, 36, 36, M::Wood),
    sw("glass", 175, 205, 210, M::Glass),
    sw("white marble", 230, 230, 226, M::Stone),
];
/// Kitchen and bar counter tops.
pub(crate) const COUNTER_TOP: &[Swatch] = &[
    sw("grey granite", 120, 120, 122, M::Stone),
    sw("black granite", 40, 40, 44, M::Stone),
    sw("white marble", 232, 232, 228, M::Stone),
    sw("beige", 214, 196, 160, M::Stone),
    sw("light brown", 190, 150, 100, M::Wood),
    sw("white", 245, 245, 242, M::Stone),
];
/// Toilets, sinks, bathtubs.
pub(crate) const PORCELAIN: &[Swatch] = &[
    sw("white", 248, 248, 246, M::Ceramic),
    sw("white", 248, 248, 246, M::Ceramic),
    sw("white", 248, 248, 246, M::Ceramic),
    sw("off-white", 236, 230, 214, M::Ceramic),
    sw("light grey", 205, 207, 210, M::Ceramic),
    sw("black", 40, 40, 42, M::Ceramic),
];
/// Towels.
pub(crate) const TOWEL: &[Swatch] = &[
    sw("white", 246, 246, 244, M::Fabric),
    sw("blue", 60, 110, 190, M::Fabric),
    sw("grey", 150, 150, 152, M::Fabric),
    sw("green", 90, 160, 100, M::Fabric),
    sw("pink", 235, 160, 180, M::Fabric),
    sw("yellow", 240, 210, 90, M::Fabric),
    sw("red", 190, 50, 50, M::Fabric),
    sw("beige", 220, 200, 165, M::Fabric),
];
/// Appliances.
pub(crate) const APPLIANCE: &[Swatch] = &[
    sw("silver", 190, 192, 196, M::Metal),
    sw("silver", 190, 192, 196, M::Metal),
    sw("white", 244, 244, 244, M::Metal),
    sw("black", 32, 32, 34, M::Metal),
];
/// Screens.
pub(crate) const SCREEN: &[Swatch] = &[sw("black", 22, 22, 26, M::Glass)];
/// Mirrors.
pub(crate) const MIRROR: &[Swatch] = &[sw("silver", 200, 212, 220, M::Glass)];
/// Shower glass.
pub(crate) const GLASS: &[Swatch] = &[sw("clear", 190, 215, 225, M::Glass)];
/// Leaves.
pub(crate) const FOLIAGE: &[Swatch] = &[
    sw("green", 60, 130, 60, M::Plant),
    sw("dark green", 35, 90, 45, M::Plant),
    sw("light green", 120, 180, 80, M::Plant),
];
/// Flower pots.
pub(crate) const POT: &[Swatch] = &[
    sw("terracotta", 190, 100, 60, M::Ceramic),
    sw("white", 240, 240, 238, M::Ceramic),
    sw("grey", 120, 120, 120, M::Ceramic),
    sw("black", 40, 40, 40, M::Plastic),
];
/// Lamp shades.
pub(crate) const LAMP: &[Swatch] = &[
    sw("white", 245, 242, 230, M::Fabric),
    sw("beige", 225, 205, 170, M::Fabric),
    sw("black", 35, 35, 35, M::Metal),
    sw("gold", 200, 165, 80, M::Metal),
];
/// Cars.
pub(crate) const CAR: &[Swatch] = &[
    sw("red", 180, 30, 35, M::Metal),
    sw("blue", 40, 70, 150, M::Metal),
    sw("silver", 185, 188, 192, M::Metal),
    sw("black", 25, 25, 28, M::Metal),
    sw("white", 240, 240, 240, M::Metal),
    sw("dark green", 30, 80, 50, M::Metal),
];
/// Metal: railings, gym equipment, water heaters, shelving frames.
pub(crate) const METAL: &[Swatch] = &[
    sw("black", 35, 35, 38, M::Metal),
    sw("grey", 120, 122, 126, M::Metal),
    sw("silver", 190, 192, 196, M::Metal),
    sw("red", 170, 40, 40, M::Metal),
];
/// Storage boxes and clutter.
pub(crate) const BOXES: &[Swatch] = &[
    sw("brown", 170, 130, 85, M::Paper),
    sw("brown", 170, 130, 85, M::Paper),
    sw("white", 235, 235, 232, M::Plastic),
    sw("blue", 60, 100, 180, M::Plastic),
    sw("red", 180, 50, 45, M::Plastic),
    sw("clear", 200, 205, 210, M::Plastic),
];
/// Pictures (the colour the picture mostly shows).
pub(crate) const PICTURE: &[Swatch] = &[
    sw("blue", 60, 100, 170, M::Paper),
    sw("red", 180, 60, 50, M::Paper),
    sw("yellow", 230, 190, 70, M::Paper),
    sw("green", 80, 140, 80, M::Paper),
    sw("orange", 225, 130, 60, M::Paper),
    sw("black and white", 120, 120, 120, M::Paper),
];
/// Boards: whiteboards, chalkboards, cork boards.
pub(crate) const BOARD: &[Swatch] = &[
    sw("white", 246, 246, 246, M::Plastic),
    sw("black", 40, 48, 44, M::Stone),
    sw("brown", 180, 140, 95, M::Wood),
];
/// Garments hanging in closets.
pub(crate) const CLOTHES: &[Swatch] = TEXTILE;
/// Billiard cloth.
pub(crate) const FELT: &[Swatch] = &[
    sw("green", 30, 110, 60, M::Fabric),
    sw("blue", 40, 80, 150, M::Fabric),
    sw("red", 150, 30, 40, M::Fabric),
];
/// Fireplaces.
pub(crate) const FIREPLACE: &[Swatch] = &[
    sw("red brick", 150, 70, 55, M::Stone),
    sw("grey stone", 130, 128, 124, M::Stone),
    sw("white", 236, 234, 228, M::Stone),
];

/// Picks a colour from a palette.
pub(crate) fn pick(rng: &mut impl Rng, palette: &[Swatch]) -> Swatch {
    palette[rng.random_range(0..palette.len())]
}

/// The pattern a floor is drawn with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Pattern {
    /// A checker of square tiles.
    Tiles { size_m: f64 },
    /// Planks along the room's longer side.
    Planks { width_m: f64 },
    /// One colour.
    Plain,
}

/// A room's floor: its colour and material, and its pattern.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct FloorFinish {
    pub swatch: Swatch,
    pub pattern: Pattern,
}

const TILE_FLOORS: &[Swatch] = &[
    sw("white", 232, 232, 228, M::Tile),
    sw("light grey", 196, 198, 200, M::Tile),
    sw("beige", 214, 198, 168, M::Tile),
    sw("blue", 120, 160, 200, M::Tile),
    sw("dark grey", 90, 92, 96, M::Tile),
    sw("terracotta", 186, 110, 76, M::Tile),
];
const WOOD_FLOORS: &[Swatch] = &[
    sw("light brown", 200, 160, 112, M::Wood),
    sw("brown", 150, 102, 64, M::Wood),
    sw("dark brown", 96, 66, 46, M::Wood),
    sw("grey", 150, 146, 140, M::Wood),
];
const CARPETS: &[Swatch] = &[
    sw("beige", 206, 190, 160, M::Carpet),
    sw("grey", 140, 140, 144, M::Carpet),
    sw("blue", 70, 90, 140, M::Carpet),
    sw("brown", 120, 90, 70, M::Carpet),
    sw("green", 90, 120, 90, M::Carpet),
    sw("red", 140, 50, 50, M::Carpet),
];
const CONCRETE: &[Swatch] = &[sw("grey", 150, 150, 146, M::Concrete)];
const STONE_FLOORS: &[Swatch] = &[
    sw("grey", 140, 138, 134, M::Stone),
    sw("sandstone", 200, 180, 140, M::Stone),
    sw("slate", 80, 86, 92, M::Stone),
];

/// Picks a floor for a room of this type: tiles in wet rooms, wood or carpet where people
/// live, concrete in garages and utility rooms, decking or stone outdoors.
pub(crate) fn floor_finish(rng: &mut impl Rng, label: RegionLabel) -> FloorFinish {
    use RegionLabel as L;
    // (tile, wood, carpet, concrete, stone) weights.
    let w: [f64; 5] = match label {
        L::Bathroom | L::Toilet | L::Spa => [1.0, 0.0, 0.0, 0.0, 0.15],
        L::LaundryRoom => [0.7, 0.0, 0.0, 0.3, 0.0],
        L::Kitchen | L::Bar => [0.6, 0.4, 0.0, 0.0, 0.1],
        L::Bedroom | L::Closet | L::Library | L::TvRoom => [0.0, 0.5, 0.5, 0.0, 0.0],
        L::LivingRoom | L::FamilyRoom | L::Lounge | L::DiningRoom | L::Office => {
            [0.05, 0.6, 0.35, 0.0, 0.0]
        }
        L::Hallway | L::Entryway | L::Stairs => [0.3, 0.5, 0.2, 0.0, 0.1],
        L::Garage | L::UtilityRoom | L::Junk => [0.0, 0.0, 0.0, 1.0, 0.0],
        L::Porch | L::Balcony | L::Outdoor => [0.0, 0.5, 0.0, 0.0, 0.5],
        L::Workout | L::RecRoom => [0.0, 0.5, 0.3, 0.2, 0.0],
        _ => [0.2, 0.4, 0.3, 0.1, 0.0],
    };
    let kind = super::geom::pick_weighted(rng, &w).unwrap_or(1);
    let (palette, pattern) = match kind {
        0 => (
            TILE_FLOORS,
            Pattern::Tiles {
                size_m: [0.3, 0.45, 0.6][rng.random_range(0..3)],
            },
        ),
        1 => (
            WOOD_FLOORS,
            Pattern::Planks {
                width_m: uniform(rng, 0.14, 0.24),
            },
        ),
        2 => (CARPETS, Pattern::Plain),
        3 => (CONCRETE, Pattern::Plain),
        _ => (
            STONE_FLOORS,
            Pattern::Tiles {
                size_m: [0.4, 0.6][rng.random_range(0..2)],
            },
        ),
    };
    FloorFinish {
        swatch: pick(rng, palette),
        pattern,
    }
}

const PAINTS: &[Swatch] = &[
    sw("white", 240, 240, 236, M::Paint),
    sw("white", 240, 240, 236, M::Paint),
    sw("off-white", 236, 230, 214, M::Paint),
    sw("light grey", 210, 212, 214, M::Paint),
    sw("beige", 226, 212, 186, M::Paint),
    sw("pale blue", 196, 214, 230, M::Paint),
    sw("pale green", 204, 222, 196, M::Paint),
    sw("pale yellow", 240, 228, 180, M::Paint),
    sw("dark grey", 100, 104, 110, M::Paint),
];

/// Picks a wall paint.
pub(crate) fn wall_paint(rng: &mut impl Rng) -> Swatch {
    pick(rng, PAINTS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn material_ids_are_positions() {
        for (i, m) in Material::ALL.iter().enumerate() {
            assert_eq!(m.id() as usize, i);
        }
    }

    #[test]
    fn wet_rooms_get_hard_floors() {
        use rand::SeedableRng;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        for _ in 0..200 {
            let f = floor_finish(&mut rng, RegionLabel::Bathroom);
            assert!(matches!(
                f.swatch.material,
                Material::Tile | Material::Stone
            ));
        }
    }
}
