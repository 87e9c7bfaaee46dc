//! Every kind of object the recipes place, each defined once, grouped by the rooms they are
//! first found in.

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
