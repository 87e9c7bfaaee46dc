//! The simulated person in the wheelchair: says where to go and answers the agent's questions.
//!
//! A [`SimulatedUser`] has one intended room on one floor and speaks at one of the three levels
//! of detail of [`Setting`]. Its instruction is a room description from [`crate::describe`]
//! wrapped in a request phrasing ([`wrap_request`]); calibration and test floors
//! go through exactly this process, so their instructions are exchangeable, which is what the
//! conformal guarantee needs.
//!
//! Answers come from what the agent says, never from which room of the floor an option is: the
//! agent reads out lettered options, each in its own words ([`Choice`], the agent's side of the seam), and the person keeps
//! the options whose every word is true of the room they mean ([`RoomKnowledge::fits`]). One
//! such option is named; of several that the words cannot tell apart, a seeded random one (as a
//! person who cannot tell them apart would guess); with none, the person says it is not among
//! them and asks again with more detail. Asked an open question, the person adds detail. Each
//! added detail raises the level one step (ambiguous, then brief, then detailed). With
//! [`UserConfig::error_rate`] above 0 the person sometimes answers wrongly (names an option
//! that does not fit, or names one when none fits).
//!
//! Every draw comes from a `ChaCha8Rng` seeded by [`user_seed`] from (seed, floor, room,
//! setting), so an episode's words do not depend on which thread runs it or in which order.

use std::collections::{BTreeSet, HashMap};
use std::sync::{Arc, Mutex, PoisonError};

use rand::seq::IndexedRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use scenes::FloorId;
use serde::{Deserialize, Serialize};

use agent::dialogue::{Answer, Choice, Feature, Question, User};

use crate::describe::{Describer, RoomFacts, Setting, TemplateConfig, TemplateDescriber};
use crate::seed::stable_hash;

/// How the simulated user behaves.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct UserConfig {
    /// Probability, per answer, that the user answers a clarification question wrongly: names
    /// a candidate other than the intended room, or names a candidate when the intended room is
    /// not listed. In [0, 1]; default 0 (a truthful user, as the paper assumes).
    pub error_rate: f64,
    /// How descriptions are worded (see [`TemplateConfig`]); defaults as there.
    pub describe: TemplateConfig,
}

impl Default for UserConfig {
    fn default() -> Self {
        UserConfig {
            error_rate: 0.0,
            describe: TemplateConfig::default(),
        }
    }
}

/// A stable 64-bit seed from the parts that name one user: the experiment's seed, the floor,
/// the intended room's region index and the setting. FNV-1a over the parts' bytes, finished
/// with SplitMix64 so that nearby inputs give unrelated seeds; independent of the platform and
/// of the Rust version (unlike `std`'s hashers, whose output is not guaranteed).
pub fn user_seed(seed: u64, floor: &FloorId, region: usize, setting: Setting) -> u64 {
    stable_hash(&[
        &seed.to_le_bytes(),
        floor.scan_id.as_bytes(),
        &(floor.level as u64).to_le_bytes(),
        &(region as u64).to_le_bytes(),
        setting.name().as_bytes(),
    ])
}

/// The request phrasings a person wraps a description in; `{}` is the description.
pub const REQUEST_TEMPLATES: &[&str] = &[
    "Could you take me to {}?",
    "Can you take me to {}, please?",
    "Please take me to {}.",
    "Take me to {}.",
    "I'd like to go to {}.",
    "I want to go to {}.",
    "Could you bring me to {}?",
    "Would you drive me to {}, please?",
    "Let's go to {}.",
    "I need to get to {}.",
    "Hi, can we head to {}?",
    "Please go to {}, thank you.",
    "Bring me to {} please.",
    "Can you help me get to {}?",
];

/// Wraps a room description in a request phrasing chosen by `rng`.
pub fn wrap_request(description: &str, rng: &mut ChaCha8Rng) -> String {
    let t = REQUEST_TEMPLATES
        .choose(rng)
        .copied()
        .unwrap_or("Take me to {}.");
    t.replacen("{}", description, 1)
}

/// What the person who means one room knows of it, in words: the nouns for its type, each
/// object's name with its attributes (colour, material, size), its floor's colour and material,
/// its size, and the types of the rooms that share a door with it (as anyone knows their own
/// home).
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct RoomKnowledge {
    /// The nouns for the room's type, as word lists ("living room").
    nouns: Vec<Vec<String>>,
    /// Each object: its name's words and its attribute words.
    objects: Vec<(Vec<String>, BTreeSet<String>)>,
    /// The floor's colour and material words.
    floor: BTreeSet<String>,
    /// The words that are true of the room's size ("small"; "large" and "big" of any room over
    /// 16 m2, "spacious" too over 25 m2; "medium-sized" between).
    size: BTreeSet<String>,
    /// The nouns of the types of the rooms it shares a door with.
    neighbours: Vec<Vec<String>>,
    /// Every word above.
    all: BTreeSet<String>,
}

/// Words that say nothing about a room ("the", "with", ...).
const FILLER: &[&str] = &[
    "a", "an", "the", "some", "with", "that", "has", "have", "in", "it", "and", "of", "is", "one",
];

/// The lower-case words of `text` (letters, digits and hyphens), filler words dropped.
fn content_words(text: &str) -> impl Iterator<Item = String> + '_ {
    text.split(|c: char| !(c.is_alphanumeric() || c == '-'))
        .filter(|w| !w.is_empty())
        .map(str::to_lowercase)
        .filter(|w| !FILLER.contains(&w.as_str()))
}

fn words(text: &str) -> Vec<String> {
    content_words(text).collect()
}

/// Whether `tokens` starts with `phrase` (a non-empty word list).
fn starts_with(tokens: &[String], phrase: &[String]) -> bool {
    !phrase.is_empty() && tokens.len() >= phrase.len() && tokens[..phrase.len()] == *phrase
}

/// How many words of an object's `name` `tokens` starts with, read as a person reads a name: a
/// compound noun is named by its head, its last words ("a bench" is said of a sauna bench and
/// "a table" of a coffee table; "a table" is not said of a table lamp). The longest of the
/// name's endings that `tokens` starts with, or 0.
fn names_head(tokens: &[String], name: &[String]) -> usize {
    (1..=name.len())
        .rev()
        .find(|&k| starts_with(tokens, &name[name.len() - k..]))
        .unwrap_or(0)
}

/// Whether `said` (an object's name as someone says it: "bench") names an object called `name`
/// ("sauna bench"): the words of `said` are the last words of `name` (see [`names_head`]).
pub fn names_object(said: &str, name: &str) -> bool {
    let said = words(said);
    !said.is_empty() && words(name).ends_with(&said)
}

/// The size words true of a room of `area_m2`: a person's idea of small, medium and large.
fn size_words(area_m2: f64) -> &'static [&'static str] {
    if area_m2 <= 0.0 {
        &[]
    } else if area_m2 < 8.0 {
        &["small"]
    } else if area_m2 > 25.0 {
        &["large", "big", "spacious"]
    } else if area_m2 > 16.0 {
        &["large", "big"]
    } else {
        &["medium-sized"]
    }
}

impl RoomKnowledge {
    /// What the person who means `facts` knows of it.
    pub fn of(facts: &RoomFacts) -> RoomKnowledge {
        let attributes = |a: &crate::describe::ObjectAttributes| -> BTreeSet<String> {
            [&a.colour, &a.material, &a.size]
                .into_iter()
                .flatten()
                .flat_map(|w| words(w))
                .collect()
        };
        let nouns_of = |label| -> Vec<Vec<String>> {
            let mut n: Vec<Vec<String>> = crate::describe::room_nouns(label)
                .into_iter()
                .map(words)
                .collect();
            // Longest nouns first, so that "living room" is read before "room".
            n.sort_by_key(|n| std::cmp::Reverse(n.len()));
            n
        };
        let mut k = RoomKnowledge {
            nouns: nouns_of(facts.label),
            objects: facts
                .objects
                .iter()
                .map(|o| (words(&o.name), attributes(&o.attributes)))
                .collect(),
            floor: attributes(&facts.floor),
            size: size_words(facts.area_m2)
                .iter()
                .map(|w| (*w).to_string())
                .collect(),
            neighbours: facts.neighbours.iter().flat_map(|&l| nouns_of(l)).collect(),
            all: BTreeSet::new(),
        };
        k.neighbours.sort_by_key(|n| std::cmp::Reverse(n.len()));
        // Longest names first, so that "coffee table" is read before "table".
        k.objects.sort_by_key(|o| std::cmp::Reverse(o.0.len()));
        let mut all: BTreeSet<String> = k.nouns.iter().flatten().cloned().collect();
        for (name, attrs) in &k.objects {
            all.extend(name.iter().cloned());
            all.extend(attrs.iter().cloned());
        }
        all.extend(k.floor.iter().cloned());
        all.extend(k.size.iter().cloned());
        all.insert("floors".into());
        k.all = all;
        k
    }

    /// Whether the room's type is called `noun` ("bedroom", "a guest room").
    pub fn is_a(&self, noun: &str) -> bool {
        let w = words(noun);
        self.nouns.contains(&w)
    }

    /// Whether the room has the object `phrase` says ("a desk", "a green armchair", "a bench"
    /// of a sauna bench): an object that name names (its whole name or its head, see
    /// [`names_head`]) whose attributes include the words before it.
    pub fn has(&self, phrase: &str) -> bool {
        let tokens = words(phrase);
        (0..tokens.len()).any(|i| {
            let (attrs, name) = tokens.split_at(i);
            !name.is_empty()
                && self
                    .objects
                    .iter()
                    .any(|(n, a)| n.ends_with(name) && attrs.iter().all(|w| a.contains(w)))
        })
    }

    /// Whether the room shares a door with a room called `noun` ("a kitchen").
    pub fn is_next_to(&self, noun: &str) -> bool {
        let w = words(noun);
        self.neighbours.contains(&w)
    }

    /// Whether what `description` says is true of the room, so that the agent could be
    /// speaking of it (see [`RoomKnowledge::fit`]).
    pub fn fits(&self, description: &str) -> bool {
        self.fit(description).is_some()
    }

    /// How well `description` fits the room: `None` when any of it is false, else how many of
    /// its words are true of the room. Every word must be one the person knows of the room; the
    /// words before an object's name are attributes of such an object of the room ("the white
    /// bed" does not fit a room whose bed is blue and whose chair is white), those before a
    /// room noun its size, those before "floors" its floor's, and "next to" is followed by the
    /// type of a room that shares a door with it.
    pub fn fit(&self, description: &str) -> Option<usize> {
        let tokens = words(description);
        let mut pending: Vec<&String> = Vec::new();
        let mut true_words = 0;
        let mut i = 0;
        while i < tokens.len() {
            let rest = &tokens[i..];
            if rest.len() >= 2 && rest[0] == "next" && rest[1] == "to" {
                if !pending.is_empty() {
                    return None;
                }
                let after = &rest[2..];
                let noun = self.neighbours.iter().find(|n| starts_with(after, n))?;
                true_words += noun.len();
                i += 2 + noun.len();
                continue;
            }
            // The longest object name (or a name's head: "bench" of a sauna bench) read here:
            // the words before it must describe one object it names.
            let longest = self
                .objects
                .iter()
                .map(|(name, _)| names_head(rest, name))
                .max()
                .filter(|&len| len > 0);
            if let Some(len) = longest {
                let described = self
                    .objects
                    .iter()
                    .filter(|(name, _)| names_head(rest, name) == len)
                    .any(|(_, attrs)| pending.iter().all(|w| attrs.contains(*w)));
                if !described {
                    return None;
                }
                true_words += pending.len() + len;
                pending.clear();
                i += len;
                continue;
            }
            if let Some(noun) = self.nouns.iter().find(|n| starts_with(rest, n)) {
                if !pending.iter().all(|w| self.size.contains(*w)) {
                    return None;
                }
                true_words += pending.len() + noun.len();
                pending.clear();
                i += noun.len();
                continue;
            }
            if tokens[i] == "floors" {
                if !pending.iter().all(|w| self.floor.contains(*w)) {
                    return None;
                }
                true_words += pending.len() + 1;
                pending.clear();
                i += 1;
                continue;
            }
            if !self.all.contains(&tokens[i]) {
                return None;
            }
            pending.push(&tokens[i]);
            i += 1;
        }
        // Words left over that describe nothing that follows them ("with a shower" of a room
        // without one, whose "shower" is only a word of its noun "shower room") are not true of
        // the room.
        if !pending.is_empty() {
            return None;
        }
        Some(true_words)
    }
}

/// What the person knows of the intended room, shared by the copies of one person (a sweep
/// starts every dialogue of an instruction from a copy), with what each option's words were
/// found to say of it: [`RoomKnowledge::fit`] is a pure function of the words, and the same
/// options come back in question after question.
#[derive(Debug)]
struct KnownRoom {
    knowledge: RoomKnowledge,
    fits: Mutex<HashMap<String, Option<usize>>>,
}

impl KnownRoom {
    fn fit(&self, description: &str) -> Option<usize> {
        let mut memo = self.fits.lock().unwrap_or_else(PoisonError::into_inner);
        if let Some(&fit) = memo.get(description) {
            return fit;
        }
        let fit = self.knowledge.fit(description);
        memo.insert(description.to_string(), fit);
        fit
    }
}

/// The simulated person in the chair, with one intended room that only it knows.
#[derive(Debug, Clone)]
pub struct SimulatedUser<'a> {
    facts: &'a [RoomFacts],
    intended: usize,
    knows: Arc<KnownRoom>,
    setting: Setting,
    level: Setting,
    describer: TemplateDescriber,
    error_rate: f64,
    rng: ChaCha8Rng,
    /// The words the person has said so far: of several options that fit, they prefer the one
    /// that says what they said.
    said: BTreeSet<String>,
}

const PICK_PHRASES: &[&str] = &[
    "{}, please.",
    "It's {}.",
    "I mean {}.",
    "{}.",
    "Room {}, thanks.",
    "That would be {}.",
];

const NOT_LISTED: &[&str] = &[
    "None of those.",
    "No, it's not one of these.",
    "It's not any of those.",
    "Something else.",
    "None of them.",
];

const KIND_PHRASES: &[&str] = &["{}.", "It's {}.", "Yes, {}.", "{}, I think."];

const YES: &[&str] = &["Yes.", "Yes, it does.", "It does.", "Yes, that's right."];
const NO: &[&str] = &[
    "No.",
    "No, it doesn't.",
    "I don't think so.",
    "No, not that one.",
];
const YES_NEXT: &[&str] = &["Yes.", "Yes, it is.", "It is, yes."];
const NO_NEXT: &[&str] = &["No.", "No, it isn't.", "Not that I know."];

const OPEN_OPENERS: &[&str] = &["Sure.", "Okay.", "Let me be clearer.", "Well,"];

impl<'a> SimulatedUser<'a> {
    /// A user who means room `intended` (a position in `facts`, the floor's rooms) and speaks
    /// at `setting`, drawing every choice from `rng`.
    pub fn new(
        facts: &'a [RoomFacts],
        intended: usize,
        setting: Setting,
        config: &UserConfig,
        rng: ChaCha8Rng,
    ) -> SimulatedUser<'a> {
        let knows = Arc::new(KnownRoom {
            knowledge: facts
                .get(intended)
                .map(RoomKnowledge::of)
                .unwrap_or_default(),
            fits: Mutex::default(),
        });
        SimulatedUser {
            facts,
            intended,
            knows,
            setting,
            level: setting,
            describer: TemplateDescriber::new(config.describe.clone()),
            error_rate: config.error_rate.clamp(0.0, 1.0),
            rng,
            said: BTreeSet::new(),
        }
    }

    /// A user seeded by [`user_seed`] for `(seed, floor, region of intended, setting)`.
    pub fn seeded(
        facts: &'a [RoomFacts],
        intended: usize,
        setting: Setting,
        config: &UserConfig,
        seed: u64,
        floor: &FloorId,
    ) -> SimulatedUser<'a> {
        let region = facts.get(intended).map_or(intended, |f| f.region);
        let rng = ChaCha8Rng::seed_from_u64(user_seed(seed, floor, region, setting));
        SimulatedUser::new(facts, intended, setting, config, rng)
    }

    /// The setting the user started at.
    pub fn setting(&self) -> Setting {
        self.setting
    }

    fn request(&mut self, level: Setting) -> String {
        let description = self
            .describer
            .describe(self.facts, self.intended, level, &mut self.rng);
        self.said.extend(content_words(&description));
        wrap_request(&description, &mut self.rng)
    }

    /// One level more detailed than the last one spoken (detailed stays detailed).
    fn raise_level(&mut self) -> Setting {
        self.level = self.level.more_detailed();
        self.level
    }

    fn phrase(&mut self, phrases: &[&str], fill: &str) -> String {
        let p = phrases.choose(&mut self.rng).copied().unwrap_or("{}.");
        let text = p.replacen("{}", fill, 1);
        // "a bedroom." at the start of a sentence: a capital letter.
        let mut chars = text.chars();
        match chars.next() {
            Some(c) => c.to_uppercase().chain(chars).collect(),
            None => text,
        }
    }

    fn pick(&mut self, letter: &str) -> Answer {
        Answer::Pick {
            letter: letter.to_string(),
            text: self.phrase(PICK_PHRASES, letter),
        }
    }

    fn more_detail(&mut self, opener_phrases: &[&str]) -> Answer {
        let opener = opener_phrases.choose(&mut self.rng).copied().unwrap_or("");
        let level = self.raise_level();
        let request = self.request(level);
        Answer::MoreDetail {
            text: format!("{opener} {request}").trim().to_string(),
            request,
        }
    }

    /// The options whose words fit the room, the best first: the ones that say most of what
    /// the person said, then the ones most of whose words are true of the room.
    fn best_fitting<'q>(&self, options: &'q [Choice]) -> Vec<&'q Choice> {
        let scored: Vec<(&Choice, (usize, usize))> = options
            .iter()
            .filter_map(|c| {
                let fit = self.knows.fit(&c.description)?;
                let own = content_words(&c.description)
                    .filter(|w| self.said.contains(w))
                    .count();
                Some((c, (own, fit)))
            })
            .collect();
        let Some(best) = scored.iter().map(|(_, k)| *k).max() else {
            return Vec::new();
        };
        scored
            .into_iter()
            .filter(|(_, k)| *k == best)
            .map(|(c, _)| c)
            .collect()
    }

    /// One of `pool` (a seeded guess among several), or, answering wrongly, one of the others.
    fn choose_letter(
        &mut self,
        options: &[Choice],
        pool: &[&Choice],
        wrong: bool,
    ) -> Option<String> {
        let others: Vec<&Choice> = options.iter().filter(|c| !pool.contains(c)).collect();
        let from = if wrong && !others.is_empty() {
            others
        } else {
            pool.to_vec()
        };
        from.choose(&mut self.rng).map(|c| c.letter.clone())
    }

    /// Names one of `pool` (a type or a size) in its own words, or, with none to name, says
    /// so and describes the room again, opening with one of `none`.
    fn say_pick(
        &mut self,
        options: &[Choice],
        pool: &[&Choice],
        wrong: bool,
        none: &[&str],
    ) -> Answer {
        match self.choose_letter(options, pool, wrong) {
            Some(letter) => {
                let words = options
                    .iter()
                    .find(|c| c.letter == letter)
                    .map_or(String::new(), |c| c.description.clone());
                Answer::Pick {
                    text: self.phrase(KIND_PHRASES, &words),
                    letter,
                }
            }
            None => self.more_detail(none),
        }
    }

    fn yes_no(&mut self, truth: bool, yes: &[&str], no: &[&str]) -> Answer {
        if truth {
            Answer::Yes {
                text: self.phrase(yes, ""),
            }
        } else {
            Answer::No {
                text: self.phrase(no, ""),
            }
        }
    }
}

impl User for SimulatedUser<'_> {
    fn instruction(&mut self) -> String {
        self.request(self.level)
    }

    /// Answers a question from what the person knows of their room and the words they hear,
    /// truthfully except with probability `error_rate`.
    fn answer(&mut self, question: &Question) -> Answer {
        let wrong = self.error_rate > 0.0 && self.rng.random_bool(self.error_rate);
        match question {
            Question::Open | Question::More => self.more_detail(OPEN_OPENERS),
            Question::Choose(options) => {
                let pool = self.best_fitting(options);
                // With no option that fits, the truthful person says so; one answering wrongly
                // names one anyway.
                if pool.is_empty() && !wrong {
                    return self.more_detail(NOT_LISTED);
                }
                match self.choose_letter(options, &pool, wrong) {
                    Some(letter) => self.pick(&letter),
                    None => self.more_detail(NOT_LISTED),
                }
            }
            Question::Kind(options) => {
                let knows = Arc::clone(&self.knows);
                let pool: Vec<&Choice> = options
                    .iter()
                    .filter(|c| knows.knowledge.is_a(&c.description))
                    .collect();
                if pool.is_empty() && !wrong {
                    return self.more_detail(NOT_LISTED);
                }
                self.say_pick(options, &pool, wrong, NOT_LISTED)
            }
            Question::Size(options) => {
                let knows = Arc::clone(&self.knows);
                let pool: Vec<&Choice> = options
                    .iter()
                    .filter(|c| knows.knowledge.size.contains(&c.description))
                    .collect();
                self.say_pick(options, &pool, wrong, OPEN_OPENERS)
            }
            Question::YesNo(Feature::Has(phrase)) => {
                let truth = self.knows.knowledge.has(phrase);
                self.yes_no(truth != wrong, YES, NO)
            }
            Question::YesNo(Feature::NextTo(phrase)) => {
                let truth = self.knows.knowledge.is_next_to(phrase);
                self.yes_no(truth != wrong, YES_NEXT, NO_NEXT)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::describe::fixtures::room;
    use agent::instruct::{InstructionParser, RuleParser};
    use scenes::RegionLabel;

    fn facts() -> Vec<RoomFacts> {
        vec![
            room(
                4,
                RegionLabel::Bedroom,
                12.0,
                &[("bed", "white"), ("armchair", "green")],
                &[RegionLabel::Hallway],
            ),
            room(
                7,
                RegionLabel::Bedroom,
                10.0,
                &[("bed", "blue"), ("desk", "brown")],
                &[RegionLabel::Bathroom],
            ),
            room(9, RegionLabel::Kitchen, 14.0, &[("fridge", "silver")], &[]),
        ]
    }

    fn floor() -> FloorId {
        FloorId {
            scan_id: "scan".into(),
            level: 0,
        }
    }

    #[test]
    fn seeds_are_stable_and_distinct() {
        let f = floor();
        let a = user_seed(0, &f, 4, Setting::Brief);
        assert_eq!(a, user_seed(0, &f, 4, Setting::Brief));
        assert_ne!(a, user_seed(1, &f, 4, Setting::Brief));
        assert_ne!(a, user_seed(0, &f, 5, Setting::Brief));
        assert_ne!(a, user_seed(0, &f, 4, Setting::Detailed));
    }

    #[test]
    fn instruction_is_a_request_for_the_room() {
        let f = facts();
        let mut u = SimulatedUser::seeded(
            &f,
            0,
            Setting::Ambiguous,
            &UserConfig::default(),
            3,
            &floor(),
        );
        let inst = u.instruction();
        assert!(!inst.contains("armchair"), "{inst}");
        let mut u =
            SimulatedUser::seeded(&f, 2, Setting::Brief, &UserConfig::default(), 3, &floor());
        let inst = u.instruction();
        assert!(inst.contains("fridge"), "{inst}");
    }

    /// The agent's words for the rooms of [`facts`].
    const WORDS: [&str; 3] = [
        "the bedroom with the white bed",
        "the bedroom with the blue bed",
        "the kitchen with a silver fridge",
    ];

    fn options(rooms: &[usize]) -> Question {
        Question::Choose(Choice::lettered(
            rooms.iter().map(|&r| WORDS[r].to_string()),
        ))
    }

    fn user(intended: usize, config: &UserConfig, seed: u64) -> SimulatedUser<'static> {
        let f: &'static [RoomFacts] = Box::leak(facts().into_boxed_slice());
        SimulatedUser::seeded(f, intended, Setting::Ambiguous, config, seed, &floor())
    }

    #[test]
    fn knowledge_fits_the_words_true_of_the_room() {
        let f = facts();
        let k = RoomKnowledge::of(&f[1]);
        assert!(k.fits("the bedroom with the blue bed"));
        assert!(k.fits("A bedroom that has a brown desk in it."));
        assert!(k.fits("a bedroom"), "a vaguer description still fits");
        assert!(
            !k.fits("the bedroom with the white bed"),
            "a colour it lacks"
        );
        assert!(!k.fits("the kitchen with a bed"), "another room type");
        assert!(
            !k.fits("the bedroom with a green armchair"),
            "an object it lacks"
        );
        assert!(
            !k.fits("the bedroom with the brown bed"),
            "a colour of another object"
        );
        assert!(k.fits("the blue bed and the brown desk"));
    }

    #[test]
    fn a_word_of_the_room_noun_is_not_an_object_it_has() {
        // "shower" is a word of the noun "shower room", not an object of this bathroom.
        let bath = room(
            3,
            RegionLabel::Bathroom,
            6.0,
            &[("sink", "white")],
            &[RegionLabel::Hallway],
        );
        let k = RoomKnowledge::of(&bath);
        assert!(k.fits("the shower room"));
        assert!(k.fits("the small bathroom with a sink"));
        assert!(!k.fits("the small bathroom with a shower"));
        assert!(
            k.fits("the bathroom with some sink"),
            "\"some\" says nothing"
        );
    }

    #[test]
    fn a_compound_object_is_named_by_its_head() {
        let sauna = room(
            4,
            RegionLabel::Spa,
            9.0,
            &[("sauna bench", "white"), ("table lamp", "black")],
            &[RegionLabel::Hallway],
        );
        let k = RoomKnowledge::of(&sauna);
        assert!(k.has("a bench"), "a sauna bench is a bench");
        assert!(k.has("a white bench"));
        assert!(k.has("the sauna bench"));
        assert!(!k.has("a black bench"), "the bench is white");
        assert!(!k.has("a table"), "a table lamp is a lamp, not a table");
        assert!(k.has("a lamp"));
        assert!(k.fits("the spa with a bench"));
        assert!(k.fits("the spa with a white bench and a black lamp"));
        assert!(!k.fits("the spa with a table"));
        assert!(names_object("bench", "sauna bench"));
        assert!(names_object("coffee table", "coffee table"));
        assert!(!names_object("table", "table lamp"));
        assert!(
            !names_object("sauna bench", "bench"),
            "a bench need not be a sauna's"
        );
    }

    #[test]
    fn truthful_answers_name_the_option_whose_words_fit() {
        let mut u = user(1, &UserConfig::default(), 0);
        match u.answer(&options(&[0, 1])) {
            Answer::Pick { letter, text } => {
                assert_eq!(letter, "B");
                assert!(text.contains('B'), "{text}");
            }
            other => panic!("{other:?}"),
        }
        // The same words in the other order: the letter follows the words.
        match u.answer(&options(&[1, 0])) {
            Answer::Pick { letter, .. } => assert_eq!(letter, "A"),
            other => panic!("{other:?}"),
        }
        match u.answer(&options(&[0, 2])) {
            Answer::MoreDetail { request, .. } => {
                // One level up from ambiguous: the type and one object.
                assert!(
                    request.contains("bed") || request.contains("desk"),
                    "{request}"
                );
            }
            other => panic!("{other:?}"),
        }
        assert!(matches!(
            u.answer(&Question::Open),
            Answer::MoreDetail { .. }
        ));
    }

    #[test]
    fn options_the_words_cannot_tell_apart_get_a_seeded_guess() {
        let same = || {
            Question::Choose(Choice::lettered(
                ["the bedroom with a bed", "a bedroom with a bed"].map(String::from),
            ))
        };
        let mut letters = std::collections::BTreeSet::new();
        for seed in 0..20 {
            let pick = |seed| match user(0, &UserConfig::default(), seed).answer(&same()) {
                Answer::Pick { letter, .. } => letter,
                other => panic!("{other:?}"),
            };
            assert_eq!(pick(seed), pick(seed), "seeded");
            letters.insert(pick(seed));
        }
        assert_eq!(letters.len(), 2, "either option: {letters:?}");
    }

    #[test]
    fn error_rate_one_always_misleads() {
        let config = UserConfig {
            error_rate: 1.0,
            ..UserConfig::default()
        };
        for seed in 0..20 {
            let mut u = user(1, &config, seed);
            match u.answer(&options(&[0, 1, 2])) {
                Answer::Pick { letter, .. } => assert_ne!(letter, "B"),
                other => panic!("{other:?}"),
            }
            assert!(matches!(u.answer(&options(&[0, 2])), Answer::Pick { .. }));
        }
    }

    #[test]
    fn wrapped_descriptions_come_back() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let descriptions = [
            "the bedroom with the green armchair",
            "a large kitchen with a black metal fridge and a wooden table, next to the dining room",
            "somewhere to sleep",
            "the toilet",
        ];
        for _ in 0..30 {
            for d in descriptions {
                let inst = wrap_request(d, &mut rng);
                let got = RuleParser.room_description(&inst).expect("a phrase");
                // Punctuation inside the description ("room, next") is dropped by the parser.
                assert_eq!(got, d.replace(',', ""), "{inst}");
            }
        }
        for t in REQUEST_TEMPLATES {
            let inst = t.replacen("{}", "the garage", 1);
            assert_eq!(
                RuleParser.room_description(&inst).expect("a phrase"),
                "the garage",
                "{t}"
            );
        }
    }
}
