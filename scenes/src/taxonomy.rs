//! The two label vocabularies of Matterport3D: region (room) label codes and the mpcat40 object
//! categories.

use serde::{Deserialize, Serialize};

macro_rules! region_labels {
    ($( $variant:ident = $code:literal, $name:literal; )*) => {
        /// A region's label, as the one-character code of the `.house` R line.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
        pub enum RegionLabel {
            $(
                #[doc = $name]
                $variant,
            )*
        }

        impl RegionLabel {
            /// Every label, in the order of Matterport3D's documentation.
            pub const ALL: &'static [RegionLabel] = &[$(RegionLabel::$variant),*];

            /// The code written in a `.house` file (`-` for no label).
            pub fn code(self) -> &'static str {
                match self { $(RegionLabel::$variant => $code,)* }
            }

            /// The human-readable name ("bedroom", "dining room").
            pub fn name(self) -> &'static str {
                match self { $(RegionLabel::$variant => $name,)* }
            }

            /// Parses a code as written in a `.house` file.
            pub fn from_code(code: &str) -> Option<RegionLabel> {
                match code { $($code => Some(RegionLabel::$variant),)* _ => None }
            }
        }
    };
}

region_labels! {
    Bathroom = "a", "bathroom";
    Bedroom = "b", "bedroom";
    Closet = "c", "closet";
    DiningRoom = "d", "dining room";
    Entryway = "e", "entryway/foyer/lobby";
    FamilyRoom = "f", "familyroom";
    Garage = "g", "garage";
    Hallway = "h", "hallway";
    Library = "i", "library";
    LaundryRoom = "j", "laundryroom/mudroom";
    Kitchen = "k", "kitchen";
    LivingRoom = "l", "living room";
    MeetingRoom = "m", "meetingroom/conferenceroom";
    Lounge = "n", "lounge";
    Office = "o", "office";
    Porch = "p", "porch/terrace/deck/driveway";
    RecRoom = "r", "rec/game";
    Stairs = "s", "stairs";
    Toilet = "t", "toilet";
    UtilityRoom = "u", "utilityroom/toolroom";
    TvRoom = "v", "tv";
    Workout = "w", "workout/gym/exercise";
    Outdoor = "x", "outdoor";
    Balcony = "y", "balcony";
    OtherRoom = "z", "other room";
    Bar = "B", "bar";
    Classroom = "C", "classroom";
    DiningBooth = "D", "dining booth";
    Spa = "S", "spa/sauna";
    Junk = "Z", "junk";
    NoLabel = "-", "no label";
}

macro_rules! mpcat40 {
    ($( $variant:ident = $index:literal, $name:literal; )*) => {
        /// An mpcat40 object category (Matterport3D's `mpcat40.tsv`), by its index.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
        pub enum Mpcat40 {
            $(
                #[doc = $name]
                $variant = $index,
            )*
        }

        impl Mpcat40 {
            /// Every category, by index.
            pub const ALL: &'static [Mpcat40] = &[$(Mpcat40::$variant),*];

            /// The index in `mpcat40.tsv` (0 void ... 41 unlabeled).
            pub fn index(self) -> u32 {
                self as u32
            }

            /// The name in `mpcat40.tsv` ("chest_of_drawers").
            pub fn name(self) -> &'static str {
                match self { $(Mpcat40::$variant => $name,)* }
            }

            /// The category with this index.
            pub fn from_index(index: u32) -> Option<Mpcat40> {
                match index { $($index => Some(Mpcat40::$variant),)* _ => None }
            }

            /// The category with this name.
            pub fn from_name(name: &str) -> Option<Mpcat40> {
                match name { $($name => Some(Mpcat40::$variant),)* _ => None }
            }
        }
    };
}

mpcat40! {
    Void = 0, "void";
    Wall = 1, "wall";
    Floor = 2, "floor";
    Chair = 3, "chair";
    Door = 4, "door";
    Table = 5, "table";
    Picture = 6, "picture";
    Cabinet = 7, "cabinet";
    Cushion = 8, "cushion";
    Window = 9, "window";
    Sofa = 10, "sofa";
    Bed = 11, "bed";
    Curtain = 12, "curtain";
    ChestOfDrawers = 13, "chest_of_drawers";
    Plant = 14, "plant";
    Sink = 15, "sink";
    Stairs = 16, "stairs";
    Ceiling = 17, "ceiling";
    Toilet = 18, "toilet";
    Stool = 19, "stool";
    Towel = 20, "towel";
    Mirror = 21, "mirror";
    TvMonitor = 22, "tv_monitor";
    Shower = 23, "shower";
    Column = 24, "column";
    Bathtub = 25, "bathtub";
    Counter = 26, "counter";
    Fireplace = 27, "fireplace";
    Lighting = 28, "lighting";
    Beam = 29, "beam";
    Railing = 30, "railing";
    Shelving = 31, "shelving";
    Blinds = 32, "blinds";
    GymEquipment = 33, "gym_equipment";
    Seating = 34, "seating";
    BoardPanel = 35, "board_panel";
    Furniture = 36, "furniture";
    Appliances = 37, "appliances";
    Clothes = 38, "clothes";
    Objects = 39, "objects";
    Misc = 40, "misc";
    Unlabeled = 41, "unlabeled";
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn region_codes_round_trip() {
        for &l in RegionLabel::ALL {
            assert_eq!(RegionLabel::from_code(l.code()), Some(l));
        }
        assert_eq!(RegionLabel::ALL.len(), 31);
        assert_eq!(RegionLabel::from_code("q"), None);
    }

    #[test]
    fn mpcat40_indices_round_trip() {
        assert_eq!(Mpcat40::ALL.len(), 42);
        for (i, &c) in Mpcat40::ALL.iter().enumerate() {
            assert_eq!(c.index() as usize, i);
            assert_eq!(Mpcat40::from_index(c.index()), Some(c));
            assert_eq!(Mpcat40::from_name(c.name()), Some(c));
        }
    }
}
