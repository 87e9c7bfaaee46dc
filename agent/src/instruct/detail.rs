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
}

impl DescriptionDetail {
    /// Counts the words of `description`.
    pub fn of(description: &str) -> Self {
        let mut out = DescriptionDetail::default();
        let mut in_phrase = false;
        for word in words(description) {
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
/// descriptions whose count lies in bin i; a count never seen in calibration still has a bin).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "GroupingFields", into = "GroupingFields")]
pub struct DetailGrouping {
    measure: DetailMeasure,
    bins: Bins,
}

/// [`DetailGrouping`] as written in files.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct GroupingFields {
    /// The count the bins cut.
    measure: DetailMeasure,
    /// The upper bounds of every bin but the last, increasing.
    upper_bounds: Vec<u32>,
}

impl TryFrom<GroupingFields> for DetailGrouping {
    type Error = ConformalError;

    fn try_from(f: GroupingFields) -> Result<Self, Self::Error> {
        DetailGrouping::new(f.measure, f.upper_bounds)
    }
}

impl From<DetailGrouping> for GroupingFields {
    fn from(g: DetailGrouping) -> Self {
        GroupingFields {
            measure: g.measure,
            upper_bounds: g.bins.upper_bounds().to_vec(),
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
    /// The grouping of `measure` cut after each of `upper_bounds` (increasing).
    ///
    /// # Errors
    ///
    /// [`ConformalError::InvalidParameter`] when the bounds do not strictly increase.
    pub fn new(measure: DetailMeasure, upper_bounds: Vec<u32>) -> Result<Self, ConformalError> {
        Ok(DetailGrouping {
            measure,
            bins: Bins::from_upper_bounds(upper_bounds)?,
        })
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
        self.bins.len()
    }

    /// Always false: there is at least one group.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The group of a description's counts.
    pub fn group_of_detail(&self, detail: &DescriptionDetail) -> usize {
        self.bins.bin_of(self.measure.of(detail))
    }

    /// The group of a description.
    pub fn group_of(&self, description: &str) -> usize {
        self.group_of_detail(&DescriptionDetail::of(description))
    }

    /// Group `i` in words ("0-1 content words", "14 or more content words").
    pub fn label(&self, i: usize) -> String {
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
    /// distinct triple of counts) closest to `alpha` ([`choose_bins`]); then the measure whose
    /// bins cost least (ties: the first of [`DetailMeasure::ALL`]). `scores[i]` is pair i's
    /// non-conformity score under the method to be calibrated, `folds[i]` its fold (the pairs
    /// of one floor in one fold).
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
        let mut candidates = Vec::with_capacity(DetailMeasure::ALL.len());
        for measure in DetailMeasure::ALL {
            let values: Vec<u32> = details.iter().map(|d| measure.of(d)).collect();
            let choice = choose_bins(&values, details, scores, folds, alpha, config)?;
            candidates.push((
                DetailGrouping {
                    measure,
                    bins: choice.bins,
                },
                choice.cv_loss,
            ));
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
        }
    }

    #[test]
    fn the_parser_counts_what_a_description_names() {
        assert_eq!(DescriptionDetail::of("the kitchen"), d(1, 0, 1));
        assert_eq!(DescriptionDetail::of("somewhere to sleep"), d(2, 0, 2));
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
        let mut details = Vec::new();
        let mut scores = Vec::new();
        let mut folds = Vec::new();
        for i in 0..1200usize {
            let content = (i % 6) as u32 + 1;
            details.push(d(content, (i % 5) as u32, 1 + (i % 2) as u32));
            let spread = (i * 7919 % 1200) as f64 / 1200.0;
            scores.push(if content <= 2 {
                0.6 + 0.4 * spread
            } else {
                0.3 * spread
            });
            folds.push(i % 5);
        }
        let config = BinConfig {
            min_group_size: 100,
        };
        let choice = DetailGrouping::choose(&details, &scores, &folds, 0.1, config).unwrap();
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
