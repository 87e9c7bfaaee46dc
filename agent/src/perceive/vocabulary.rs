//! The words the agent reads rooms with: the room types, household objects, colours and
//! materials a person names rooms by, and the phrases it scores them in. The lists are the
//! agent's general knowledge of homes, the same for every floor; they say nothing of any room.

/// The room types, each by its usual noun.
pub const ROOM_TYPES: &[&str] = &[
    "bathroom",
    "bedroom",
    "closet",
    "dining room",
    "entryway",
    "family room",
    "garage",
    "hallway",
    "library",
    "laundry room",
    "kitchen",
    "living room",
    "meeting room",
    "lounge",
    "office",
    "porch",
    "game room",
    "stairs",
    "toilet",
    "utility room",
    "tv room",
    "gym",
    "outdoor area",
    "balcony",
    "extra room",
    "bar",
    "classroom",
    "dining booth",
    "spa",
    "storage room",
];

/// Household objects, by the name a person calls them.
pub const OBJECTS: &[&str] = &[
    "armchair",
    "bar counter",
    "bar stool",
    "bathtub",
    "bed",
    "bench",
    "bookshelf",
    "boxes",
    "cabinet",
    "car",
    "chair",
    "chest of drawers",
    "coat rack",
    "coffee table",
    "computer monitor",
    "conference table",
    "console table",
    "counter",
    "curtain",
    "cushion",
    "desk",
    "dining table",
    "dresser",
    "dryer",
    "exercise bike",
    "filing cabinet",
    "fireplace",
    "floor lamp",
    "folding counter",
    "furnace",
    "game table",
    "grill",
    "hand basin",
    "hanging clothes",
    "kitchen island",
    "kitchen sink",
    "kitchen table",
    "laundry basket",
    "linen shelf",
    "microwave",
    "mirror",
    "nightstand",
    "office chair",
    "outdoor table",
    "pendant lamp",
    "piano",
    "picture",
    "pillow",
    "pool table",
    "potted plant",
    "railing",
    "refrigerator",
    "school desk",
    "shelf",
    "shoe cabinet",
    "shower",
    "side table",
    "sideboard",
    "sink",
    "sofa",
    "stove",
    "table",
    "table lamp",
    "toilet",
    "tool cabinet",
    "towel",
    "treadmill",
    "tv",
    "tv stand",
    "utility sink",
    "vanity",
    "wardrobe",
    "washing machine",
    "water heater",
    "weight bench",
    "weight rack",
    "whiteboard",
    "workbench",
];

/// Colour words.
pub const COLOURS: &[&str] = &[
    "white", "black", "grey", "silver", "red", "brown", "green", "blue", "beige", "yellow",
    "orange", "pink", "purple", "teal", "gold",
];

/// Material words, as adjectives.
pub const MATERIALS: &[&str] = &[
    "fabric", "wooden", "glass", "metal", "ceramic", "plastic", "stone", "leather",
];

/// The words and phrasings the agent reads rooms with.
#[derive(Debug, Clone, PartialEq)]
pub struct Vocabulary {
    /// The room types.
    pub types: Vec<&'static str>,
    /// The objects.
    pub objects: Vec<&'static str>,
    /// The colours.
    pub colours: Vec<&'static str>,
    /// The materials.
    pub materials: Vec<&'static str>,
}

impl Default for Vocabulary {
    fn default() -> Self {
        Vocabulary {
            types: ROOM_TYPES.to_vec(),
            objects: OBJECTS.to_vec(),
            colours: COLOURS.to_vec(),
            materials: MATERIALS.to_vec(),
        }
    }
}

/// "a" or "an" before `word` (a singular noun phrase): "an" before a vowel sound, so "a
/// utility room" and "a used sofa" but "an armchair".
pub fn article(word: &str) -> &'static str {
    // A "u" read as "you" takes "a".
    const YOU: &[&str] = &["uni", "use", "usu", "uti", "eu"];
    if YOU.iter().any(|p| word.starts_with(p)) {
        return "a";
    }
    match word.chars().next() {
        Some('a' | 'e' | 'i' | 'o' | 'u') => "an",
        _ => "a",
    }
}

/// Whether `words` ends in a plural noun of the vocabulary ("stairs", "hanging clothes"; not
/// "chest of drawers", one piece of furniture).
pub fn is_plural(words: &str) -> bool {
    const PLURALS: &[&str] = &["stairs", "steps", "boxes", "clothes", "drawers", "drapes"];
    let last = words.rsplit(' ').next().unwrap_or(words);
    PLURALS.contains(&last) && !words.starts_with("chest of") && !words.contains(" chest of ")
}

/// A room type as the agent names it in a question: with its article, or "the" before a
/// plural ("a bedroom", "the stairs").
pub fn type_with_article(room: &str) -> String {
    if is_plural(room) {
        format!("the {room}")
    } else {
        format!("{} {room}", article(room))
    }
}

/// `words` with its article: "a"/"an", or "some" before a plural ("some boxes", "some hanging
/// clothes").
pub fn with_article(words: &str) -> String {
    if is_plural(words) {
        format!("some {words}")
    } else {
        format!("{} {words}", article(words))
    }
}

impl Vocabulary {
    /// The phrase a room type is scored in ("a bedroom").
    pub fn type_phrase(&self, room: &str) -> String {
        with_article(room)
    }

    /// The phrase an object is scored in ("a desk").
    pub fn object_phrase(&self, object: &str) -> String {
        with_article(object)
    }

    /// The phrase an object's colour or material is scored in ("a green armchair").
    pub fn attribute_phrase(&self, attribute: &str, object: &str) -> String {
        with_article(&format!("{attribute} {object}"))
    }
}
