//! How much a room description says, as the agent's parser sees it, and the groups of
//! descriptions by detail that the agent's set rule is calibrated on.
//!
//! The agent is not told how much a person tends to say (the benchmark's settings: detailed,
//! brief, ambiguous), but it hears every description and can count what is in it. A rule
//! calibrated on every description pooled covers detailed descriptions more often than
//! 1 - alpha and terse ones less often; calibrating by detail (Mondrian calibration,
//! [`crate::conformal::GroupCalibration`]) gives the guarantee within each group of
//! descriptions that say about as much, and so for any person whose descriptions fall in them.
//!
//! [`DescriptionDetail::of`] counts three things, from the words alone (lowercased, split as
//! the [`super::RuleParser`] splits them):
//! - content words: the words left once the function words are gone (articles, pronouns,
//!   prepositions, conjunctions, auxiliaries, question words, and the words that join the
//!   things a description names: "with", "containing", "featuring", "has", "there");
//! - attribute words: content words that describe rather than name (colours, materials, sizes,
//!   shapes and finishes: "green", "wooden", "large");
//! - phrases: the runs of content words between function words, roughly the things named ("a
//!   large bedroom with a green armchair, next to the bathroom" names three).
//!
//! A [`DetailGrouping`] is one of the counts cut into contiguous bins. It is chosen on the
//! calibration pairs alone ([`DetailGrouping::choose`]: every count, cut by
//! [`crate::conformal::choose_bins`], and the count whose bins keep the held-out miss rate of
//! every kind of description closest to alpha), never on test pairs and never with the
//! setting, which the agent does not have. [`DetailRule`] is the set rule that uses it.

use serde::{Deserialize, Serialize};

use crate::conformal::{
    BinConfig, Bins, ConformalError, GroupPredictor, PredictionSet, Predictor, choose_bins,
};

/// Words that carry no detail of a room: articles, determiners, pronouns, prepositions,
/// conjunctions, auxiliaries, question words, politeness, and the words that join the things a
/// description names ("with", "containing", "featuring", "has", "there").
const FUNCTION_WORDS: &[&str] = &[
    "a",
    "about",
    "above",
    "across",
    "after",
    "against",
    "along",
    "also",
    "am",
    "among",
    "an",
    "and",
    "any",
    "are",
    "around",
    "as",
    "at",
    "be",
    "been",
    "behind",
    "being",
    "below",
    "beneath",
    "beside",
    "besides",
    "between",
    "beyond",
    "both",
    "but",
    "by",
    "can",
    "contain",
    "containing",
    "contains",
    "could",
    "did",
    "do",
    "does",
    "down",
    "each",
    "either",
    "every",
    "feature",
    "features",
    "featuring",
    "for",
    "from",
    "had",
    "has",
    "have",
    "having",
    "he",
    "her",
    "here",
    "his",
    "how",
    "i",
    "i'd",
    "i'm",
    "in",
    "inside",
    "into",
    "is",
    "it",
    "it's",
    "its",
    "just",
    "may",
    "me",
    "might",
    "must",
    "my",
    "near",
    "neither",
    "next",
    "nor",
    "of",
    "off",
    "on",
    "one",
    "onto",
    "or",
    "our",
    "out",
    "outside",
    "over",
    "please",
    "shall",
    "she",
    "should",
    "so",
    "some",
    "that",
    "the",
    "their",
    "them",
    "then",
    "there",
    "there's",
    "these",
    "they",
    "this",
    "those",
    "through",
    "to",
    "toward",
    "towards",
    "under",
    "until",
    "up",
    "upon",
    "us",
    "very",
    "was",
    "we",
    "were",
    "what",
    "when",
    "where",
    "which",
    "while",
    "who",
    "whose",
    "why",
    "will",
    "with",
    "within",
    "without",
    "would",
    "you",
    "your",
];

/// Content words that describe rather than name: colours and their shades, materials, sizes,
/// shapes, patterns and finishes.
const ATTRIBUTE_WORDS: &[&str] = &[
    // Colours and shades.
    "beige",
    "black",
    "blue",
    "bright",
    "brown",
    "burgundy",
    "charcoal",
    "cream",
    "dark",
    "gold",
    "golden",
    "gray",
    "green",
    "grey",
    "ivory",
    "light",
    "navy",
    "olive",
    "orange",
    "pale",
    "pink",
    "purple",
    "red",
    "silver",
    "tan",
    "teal",
    "turquoise",
    "violet",
    "white",
    "yellow",
    // Materials.
    "brass",
    "brick",
    "bronze",
    "canvas",
    "carpet",
    "carpeted",
    "ceramic",
    "chrome",
    "concrete",
    "cotton",
    "fabric",
    "glass",
    "granite",
    "iron",
    "laminate",
    "leather",
    "linen",
    "marble",
    "metal",
    "metallic",
    "oak",
    "pine",
    "plastic",
    "porcelain",
    "rattan",
    "sandstone",
    "slate",
    "steel",
    "stone",
    "tile",
    "tiled",
    "velvet",
    "vinyl",
    "wicker",
    "wood",
    "wooden",
    "wool",
    // Sizes and shapes.
    "big",
    "compact",
    "huge",
    "large",
    "little",
    "long",
    "low",
    "narrow",
    "round",
    "short",
    "small",
    "spacious",
    "square",
    "tall",
    "tiny",
    "wide",
    // Patterns and finishes.
    "checked",
    "floral",
    "glossy",
    "matte",
    "patterned",
    "plain",
    "polished",
    "striped",
];

/// What a description holds, counted from its words.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub struct DescriptionDetail {
    /// Words that are not function words.
    pub content_words: u32,
    /// Content words that are attributes (colour, material, size, shape, finish).
    pub attribute_words: u32,
    /// Runs of content words between function words: roughly the things named.
    pub phrases: u32,
    /// Whether the description names the place by what is done there rather than by a noun
    /// ("where meals are made", "somewhere to take a nap", "a spot for fresh air"): it opens
    /// with "where", "somewhere", "anywhere" or "someplace", or with "a place" or "a spot"
    /// followed by "for", "to" or "where". Such descriptions say as few words as a bare room
    /// noun, yet the scorer must infer the room type from an activity, so they are scored
    /// worse than a noun of the same length.
    pub by_activity: bool,
}

/// Words that open a description which names a place by its use.
const ACTIVITY_OPENERS: &[&str] = &["where", "somewhere", "anywhere", "someplace"];
/// Nouns that stand for any place ("a spot for ...").
const ANY_PLACE: &[&str] = &["place", "spot"];
/// Words after [`ANY_PLACE`] that say what the place is for.
const PLACE_FOR: &[&str] = &["for", "to", "where"];
/// Determiners before [`ANY_PLACE`].
const PLACE_DETERMINERS: &[&str] = &["a", "an", "the", "some", "any"];

impl DescriptionDetail {
    /// Counts the words of `description`.
    pub fn of(description: &str) -> Self {
        let mut out = DescriptionDetail::default();
        let words = words(description);
        let word = |i: usize| words.get(i).map_or("", String::as_str);
        out.by_activity = ACTIVITY_OPENERS.contains(&word(0))
            || (PLACE_DETERMINERS.contains(&word(0))
                && ANY_PLACE.contains(&word(1))
                && PLACE_FOR.contains(&word(2)));
        let mut in_phrase = false;
        for word in &words {
            if FUNCTION_WORDS.contains(&word.as_str()) {
                in_phrase = false;
                continue;
            }
            out.content_words += 1;
            if ATTRIBUTE_WORDS.contains(&word.as_str()) {
                out.attribute_words += 1;
            }
            if !in_phrase {
                out.phrases += 1;
                in_phrase = true;
            }
        }
        out
    }
}

/// The words of a text as the instruction parser splits them: lowercase, sentence punctuation
/// dropped, apostrophes and hyphens kept inside words.
fn words(text: &str) -> Vec<String> {
    let cleaned: String = text
        .chars()
        .map(|c| {
            if c.is_alphanumeric() || c == '\'' || c == '-' {
                c.to_ascii_lowercase()
            } else {
                ' '
            }
        })
        .collect();
    cleaned
        .split_whitespace()
        .map(|w| w.replace('\u{2019}', "'"))
        .collect()
}

/// Which count of [`DescriptionDetail`] a grouping cuts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DetailMeasure {
    /// [`DescriptionDetail::content_words`].
    ContentWords,
    /// [`DescriptionDetail::attribute_words`].
    AttributeWords,
    /// [`DescriptionDetail::phrases`].
    Phrases,
}

impl DetailMeasure {
    /// Every measure, in the order a tie is broken in ([`DetailGrouping::choose`]).
    pub const ALL: [DetailMeasure; 3] = [
        DetailMeasure::ContentWords,
        DetailMeasure::AttributeWords,
        DetailMeasure::Phrases,
    ];

    /// The name in files (`content-words`, ...).
    pub fn name(self) -> &'static str {
        match self {
            DetailMeasure::ContentWords => "content-words",
            DetailMeasure::AttributeWords => "attribute-words",
            DetailMeasure::Phrases => "phrases",
        }
    }

    /// The words for its unit in a sentence ("content words").
    pub fn words(self) -> &'static str {
        match self {
            DetailMeasure::ContentWords => "content words",
            DetailMeasure::AttributeWords => "attribute words",
            DetailMeasure::Phrases => "phrases",
        }
    }

    /// Its count in `detail`.
    pub fn of(self, detail: &DescriptionDetail) -> u32 {
        match self {
            DetailMeasure::ContentWords => detail.content_words,
            DetailMeasure::AttributeWords => detail.attribute_words,
            DetailMeasure::Phrases => detail.phrases,
        }
    }
}

/// Groups of descriptions by detail: one count, cut into contiguous bins (group i holds the
/// descriptions whose count lies in bin i; a count never seen in calibration still has a bin),
/// and, when it pays, the descriptions that name a place by what is done there
/// ([`DescriptionDetail::by_activity`]) in a group of their own after the bins.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "GroupingFields", into = "GroupingFields")]
pub struct DetailGrouping {
    measure: DetailMeasure,
    bins: Bins,
    activity_group: bool,
}

/// [`DetailGrouping`] as written in files.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct GroupingFields {
    /// The count the bins cut.
    measure: DetailMeasure,
    /// The upper bounds of every bin but the last, increasing.
    upper_bounds: Vec<u32>,
    /// Whether descriptions by activity have a group of their own (absent: no).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    activity_group: bool,
}

impl TryFrom<GroupingFields> for DetailGrouping {
    type Error = ConformalError;

    fn try_from(f: GroupingFields) -> Result<Self, Self::Error> {
        Ok(DetailGrouping::new(f.measure, f.upper_bounds)?.with_activity_group(f.activity_group))
    }
}

impl From<DetailGrouping> for GroupingFields {
    fn from(g: DetailGrouping) -> Self {
        GroupingFields {
            measure: g.measure,
            upper_bounds: g.bins.upper_bounds().to_vec(),
            activity_group: g.activity_group,
        }
    }
}

/// The grouping chosen on calibration pairs, and what every measure's best bins cost.
#[derive(Debug, Clone, PartialEq)]
pub struct DetailChoice {
    /// The grouping of the measure whose bins cost least.
    pub grouping: DetailGrouping,
    /// Every measure's best grouping and its cross-validated cost, in [`DetailMeasure::ALL`]'s
    /// order (empty when a caller had too few floors to hold any out, and kept one group).
    pub candidates: Vec<(DetailGrouping, f64)>,
}

impl DetailGrouping {
    /// The grouping of `measure` cut after each of `upper_bounds` (increasing), with no group
    /// of its own for descriptions by activity.
    ///
    /// # Errors
    ///
    /// [`ConformalError::InvalidParameter`] when the bounds do not strictly increase.
    pub fn new(measure: DetailMeasure, upper_bounds: Vec<u32>) -> Result<Self, ConformalError> {
        Ok(DetailGrouping {
            measure,
            bins: Bins::from_upper_bounds(upper_bounds)?,
            activity_group: false,
        })
    }

    /// The same bins, with (`true`) or without a last group for the descriptions that name a
    /// place by what is done there.
    pub fn with_activity_group(mut self, on: bool) -> Self {
        self.activity_group = on;
        self
    }

    /// Whether descriptions by activity have a group of their own (the last).
    pub fn has_activity_group(&self) -> bool {
        self.activity_group
    }

    /// The count it cuts.
    pub fn measure(&self) -> DetailMeasure {
        self.measure
    }

    /// Its bins.
    pub fn bins(&self) -> &Bins {
        &self.bins
    }

    /// Number of groups.
    pub fn len(&self) -> usize {
        self.bins.len() + usize::from(self.activity_group)
    }

    /// Always false: there is at least one group.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The group of a description's counts.
    pub fn group_of_detail(&self, detail: &DescriptionDetail) -> usize {
        if self.activity_group && detail.by_activity {
            self.bins.len()
        } else {
            self.bins.bin_of(self.measure.of(detail))
        }
    }

    /// The group of a description.
    pub fn group_of(&self, description: &str) -> usize {
        self.group_of_detail(&DescriptionDetail::of(description))
    }

    /// Group `i` in words ("0-1 content words", "14 or more content words", "named by what
    /// is done there").
    pub fn label(&self, i: usize) -> String {
        if self.activity_group && i == self.bins.len() {
            return "named by what is done there".to_string();
        }
        let unit = self.measure.words();
        match self.bins.range_of(i) {
            (None, None) => format!("any number of {unit}"),
            (None, Some(0)) => format!("no {unit}"),
            (None, Some(hi)) => format!("0-{hi} {unit}"),
            (Some(lo), None) => format!("{lo} or more {unit}"),
            // Every unit's plural is its singular and an "s".
            (Some(1), Some(1)) => format!("1 {}", unit.strip_suffix('s').unwrap_or(unit)),
            (Some(lo), Some(hi)) if lo == hi => format!("{lo} {unit}"),
            (Some(lo), Some(hi)) => format!("{lo}-{hi} {unit}"),
        }
    }

    /// Chooses the grouping on calibration pairs alone: for every measure, the contiguous bins
    /// of its count that keep the held-out miss rate of every kind of description (every
    /// distinct [`DescriptionDetail`]) closest to `alpha` ([`choose_bins`]), and the same with
    /// the descriptions by activity in a group of their own and the rest binned, when both
    /// parts hold at least `config.min_group_size` pairs in at least two folds; the cheaper of
    /// the two; then the measure whose grouping costs least (ties: the first of
    /// [`DetailMeasure::ALL`], and no activity group). `scores[i]` is pair i's score under the
    /// method to be calibrated, `folds[i]` its fold (the pairs of one floor in one fold).
    ///
    /// # Errors
    ///
    /// As [`choose_bins`]: no pairs, lengths that do not pair up, fewer than two folds, a NaN
    /// score, alpha out of range.
    pub fn choose(
        details: &[DescriptionDetail],
        scores: &[f64],
        folds: &[usize],
        alpha: f64,
        config: BinConfig,
    ) -> Result<DetailChoice, ConformalError> {
        let (apart, rest): (Vec<usize>, Vec<usize>) =
            (0..details.len()).partition(|&i| details[i].by_activity);
        let folds_of = |idx: &[usize]| {
            let mut f: Vec<usize> = idx.iter().map(|&i| folds[i]).collect();
            f.sort_unstable();
            f.dedup();
            f.len()
        };
        let can_split = [&apart, &rest]
            .iter()
            .all(|part| part.len() >= config.min_group_size.max(1) && folds_of(part) >= 2);
        let mut candidates = Vec::with_capacity(DetailMeasure::ALL.len());
        for measure in DetailMeasure::ALL {
            let values: Vec<u32> = details.iter().map(|d| measure.of(d)).collect();
            let pooled = choose_bins(&values, details, scores, folds, alpha, config)?;
            let mut best = (
                DetailGrouping::from_bins(measure, pooled.bins),
                pooled.cv_loss,
            );
            if can_split {
                let part = |idx: &[usize], min_group_size: usize| {
                    let v: Vec<u32> = idx.iter().map(|&i| values[i]).collect();
                    let d: Vec<DescriptionDetail> = idx.iter().map(|&i| details[i]).collect();
                    let s: Vec<f64> = idx.iter().map(|&i| scores[i]).collect();
                    let f: Vec<usize> = idx.iter().map(|&i| folds[i]).collect();
                    choose_bins(&v, &d, &s, &f, alpha, BinConfig { min_group_size })
                };
                // One bin of every description by activity: no bin may hold fewer than all.
                let one = part(&apart, apart.len())?;
                let binned = part(&rest, config.min_group_size)?;
                let loss = one.cv_loss + binned.cv_loss;
                if loss < best.1 {
                    best = (
                        DetailGrouping::from_bins(measure, binned.bins).with_activity_group(true),
                        loss,
                    );
                }
            }
            candidates.push(best);
        }
        let mut best = 0;
        for (i, (_, loss)) in candidates.iter().enumerate() {
            if *loss < candidates[best].1 {
                best = i;
            }
        }
        Ok(DetailChoice {
            grouping: candidates[best].0.clone(),
            candidates,
        })
    }

    /// The grouping of `measure` by `bins`, with no activity group.
    fn from_bins(measure: DetailMeasure, bins: Bins) -> Self {
        DetailGrouping {
            measure,
            bins,
            activity_group: false,
        }
    }
}

/// The agent's set rule calibrated by detail: a description's group picks the predictor its
/// row is tested with.
#[derive(Debug, Clone, PartialEq)]
pub struct DetailRule {
    grouping: DetailGrouping,
    predictor: GroupPredictor<usize>,
}

impl DetailRule {
    /// The rule of `grouping` with the predictors of its groups.
    pub fn new(grouping: DetailGrouping, predictor: GroupPredictor<usize>) -> Self {
        DetailRule {
            grouping,
            predictor,
        }
    }

    /// The grouping.
    pub fn grouping(&self) -> &DetailGrouping {
        &self.grouping
    }

    /// The predictors by group.
    pub fn predictor(&self) -> &GroupPredictor<usize> {
        &self.predictor
    }

    /// The predictor a description's row is tested with.
    pub fn predictor_for(&self, description: &str) -> &Predictor {
        self.predictor
            .for_group(&self.grouping.group_of(description))
    }

    /// The set of a row scored for `description`.
    ///
    /// # Errors
    ///
    /// [`ConformalError`] for a row that is not a probability vector.
    pub fn predict<R: rand::Rng + ?Sized>(
        &self,
        description: &str,
        probs: &[f64],
        rng: &mut R,
    ) -> Result<PredictionSet, ConformalError> {
        self.predictor_for(description).predict(probs, rng)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn d(content: u32, attribute: u32, phrases: u32) -> DescriptionDetail {
        DescriptionDetail {
            content_words: content,
            attribute_words: attribute,
            phrases,
            by_activity: false,
        }
    }

    fn activity(content: u32) -> DescriptionDetail {
        DescriptionDetail {
            by_activity: true,
            ..d(content, 0, content)
        }
    }

    /// 1200 pairs in 5 folds: `kind(i)` gives pair i's detail and whether it scores poorly
    /// (scores spread over [0.6, 1]) rather than well (over [0, 0.3]).
    fn scored_pairs(
        kind: impl Fn(usize) -> (DescriptionDetail, bool),
    ) -> (Vec<DescriptionDetail>, Vec<f64>, Vec<usize>) {
        let mut out = (Vec::new(), Vec::new(), Vec::new());
        for i in 0..1200usize {
            let (detail, poor) = kind(i);
            let spread = (i * 7919 % 1200) as f64 / 1200.0;
            out.0.push(detail);
            out.1.push(if poor {
                0.6 + 0.4 * spread
            } else {
                0.3 * spread
            });
            out.2.push(i % 5);
        }
        out
    }

    /// The grouping chosen at alpha 0.1 with bins of at least 100 pairs.
    fn choose(details: &[DescriptionDetail], scores: &[f64], folds: &[usize]) -> DetailChoice {
        let config = BinConfig {
            min_group_size: 100,
        };
        DetailGrouping::choose(details, scores, folds, 0.1, config).unwrap()
    }

    #[test]
    fn a_place_named_by_its_use_is_told_from_a_noun() {
        for text in [
            "where meals are made",
            "Somewhere to take a nap.",
            "a spot for fresh air",
            "a place where I can read",
        ] {
            assert!(DescriptionDetail::of(text).by_activity, "{text}");
        }
        for text in [
            "the kitchen",
            "a powder room",
            "the spot by the window",
            "the bedroom where the bed is",
            "",
        ] {
            assert!(!DescriptionDetail::of(text).by_activity, "{text}");
        }
    }

    #[test]
    fn descriptions_by_activity_get_a_group_when_they_score_apart() {
        // Nouns of one or two words score well; activities of the same length score poorly.
        let activity_or_noun = |i: usize| {
            let content = (i % 2) as u32 + 1;
            if i.is_multiple_of(3) {
                (activity(content), true)
            } else {
                (d(content, 0, 1), false)
            }
        };
        let (details, scores, folds) = scored_pairs(activity_or_noun);
        let choice = choose(&details, &scores, &folds);
        let g = &choice.grouping;
        assert!(g.has_activity_group(), "{g:?}");
        let last = g.len() - 1;
        assert_eq!(g.group_of_detail(&activity(1)), last);
        assert_eq!(g.group_of_detail(&activity(2)), last);
        assert_ne!(g.group_of_detail(&d(1, 0, 1)), last);
        assert_eq!(g.label(last), "named by what is done there");
        assert_eq!(g.group_of("somewhere to sleep"), last);
        let json = serde_json::to_string(g).unwrap();
        assert!(json.contains(r#""activity_group":true"#), "{json}");
        assert_eq!(&serde_json::from_str::<DetailGrouping>(&json).unwrap(), g);

        // When activities score like nouns, the group is not worth its noise.
        let alike: Vec<f64> = (0..1200usize)
            .map(|i| (i * 7919 % 1200) as f64 / 1200.0)
            .collect();
        let choice = choose(&details, &alike, &folds);
        assert!(
            !choice.grouping.has_activity_group(),
            "{:?}",
            choice.grouping
        );
    }

    #[test]
    fn the_parser_counts_what_a_description_names() {
        assert_eq!(DescriptionDetail::of("the kitchen"), d(1, 0, 1));
        assert_eq!(DescriptionDetail::of("somewhere to sleep"), activity(2));
        assert_eq!(
            DescriptionDetail::of(
                "A large bedroom with a green fabric armchair and a wooden bed, next to the \
                 bathroom."
            ),
            d(8, 4, 4)
        );
        assert_eq!(
            DescriptionDetail::of("the laundry room where the metal shelf is"),
            d(4, 1, 2)
        );
        assert_eq!(DescriptionDetail::of(""), d(0, 0, 0));
        assert_eq!(DescriptionDetail::of("With the, and; of!"), d(0, 0, 0));
    }

    #[test]
    fn a_grouping_places_every_description_and_reads_back() {
        let g = DetailGrouping::new(DetailMeasure::ContentWords, vec![1, 4]).unwrap();
        assert_eq!(g.len(), 3);
        assert_eq!(g.group_of("the kitchen"), 0);
        assert_eq!(g.group_of("the kitchen with the fridge"), 1);
        assert_eq!(
            g.group_of("a large kitchen with a grey granite counter and a black stove"),
            2
        );
        assert_eq!(g.label(0), "0-1 content words");
        assert_eq!(g.label(1), "2-4 content words");
        assert_eq!(g.label(2), "5 or more content words");
        let one = DetailGrouping::new(DetailMeasure::Phrases, vec![0, 1, 3]).unwrap();
        let labels: Vec<String> = (0..4).map(|i| one.label(i)).collect();
        assert_eq!(
            labels,
            ["no phrases", "1 phrase", "2-3 phrases", "4 or more phrases"]
        );
        let json = serde_json::to_string(&g).unwrap();
        assert_eq!(json, r#"{"measure":"content-words","upper_bounds":[1,4]}"#);
        assert_eq!(serde_json::from_str::<DetailGrouping>(&json).unwrap(), g);
        let bad = r#"{"measure":"phrases","upper_bounds":[4,1]}"#;
        assert!(serde_json::from_str::<DetailGrouping>(bad).is_err());
        assert!(DetailGrouping::new(DetailMeasure::Phrases, vec![2, 2]).is_err());
    }

    #[test]
    fn the_count_that_tells_the_scores_apart_is_chosen() {
        // Terse descriptions (few content words) score poorly, detailed ones well; the number
        // of attribute words says nothing of the scores.
        let (details, scores, folds) = scored_pairs(|i| {
            let content = (i % 6) as u32 + 1;
            (d(content, (i % 5) as u32, 1 + (i % 2) as u32), content <= 2)
        });
        let choice = choose(&details, &scores, &folds);
        assert_eq!(choice.grouping.measure(), DetailMeasure::ContentWords);
        assert_eq!(choice.candidates.len(), 3);
        let g = &choice.grouping;
        assert_ne!(
            g.group_of_detail(&d(2, 0, 1)),
            g.group_of_detail(&d(3, 0, 1))
        );
        let losses: Vec<f64> = choice.candidates.iter().map(|c| c.1).collect();
        assert!(losses[0] < losses[1] && losses[0] < losses[2], "{losses:?}");
    }
}
