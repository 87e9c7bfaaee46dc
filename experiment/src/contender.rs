//! Every contender of the experiment in one place: each conformal method and each baseline, with
//! its name (in files, on the command line and in the configuration), its labels (in legends and
//! in the summary's tables), its colour in the figures, and whether it is swept over alpha.
//!
//! Adding a contender is one arm of [`contenders!`]'s list and the arms the compiler then asks
//! for in this file's matches; the command line, the configuration, the sweeps, the figures and
//! the summary all take it from here. A conformal method's name is the conformal library's own
//! ([`Method::name`]), so the two can never disagree; a method calibrated by the detail of the
//! description ([`Contender::by_detail`]) is named by its method with `-by-detail` after it.
//! How a conformal contender is calibrated and forms its sets is [`crate::calibrated`]'s.

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use agent::conformal::Method;

use crate::config::ConformalConfig;

/// Declares [`Contender`] and [`Contender::ALL`] from one list, so that the list of every
/// contender cannot miss a variant.
macro_rules! contenders {
    ($($(#[$doc:meta])* $variant:ident),* $(,)?) => {
        /// A method the experiment compares: a conformal method or a baseline.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum Contender {
            $($(#[$doc])* $variant),*
        }

        impl Contender {
            /// Every contender, in the order of the tables and legends: the paper's rule first,
            /// then the other conformal methods, then the baselines.
            pub const ALL: &[Contender] = &[$(Contender::$variant),*];
        }
    };
}

contenders! {
    /// The paper's rule, LAC + 1 (the headline method).
    LacPlus1,
    /// Least ambiguous sets.
    Lac,
    /// LAC with the most likely room in place of an empty set.
    LacNonempty,
    /// Adaptive prediction sets.
    Aps,
    /// Regularised adaptive prediction sets.
    Raps,
    /// Conformal risk control of when to ask.
    AskWhenUnsure,
    /// The paper's rule calibrated by the detail of the description (Mondrian calibration over
    /// groups of descriptions that say about as much, chosen on the calibration pairs).
    LacPlus1ByDetail,
    /// Ask-when-unsure calibrated by the detail of the description, as
    /// [`Contender::LacPlus1ByDetail`].
    AskWhenUnsureByDetail,
    /// Simple Set: the most likely rooms until their mass reaches 1 - alpha.
    SimpleSet,
    /// No Help: the most likely room, never a question.
    NoHelp,
    /// The k most likely rooms (`baselines.top_k`).
    TopK,
    /// The multimodal LLM asked for the set of rooms the person could mean.
    PromptSet,
    /// The multimodal LLM asked whether it is certain of the scorer's top room.
    BinarySet,
}

impl Contender {
    /// The conformal method with `config`'s parameters (RAPS's penalty, randomisation, the
    /// offered sets' alpha), or `None` for a baseline.
    pub fn method(self, config: &ConformalConfig) -> Option<Method> {
        self.method_with(
            config.randomized,
            config.raps_lambda,
            config.raps_k_reg,
            config.ask_offer_alpha,
        )
    }

    /// The conformal method for its name and kind: parameters that change neither.
    fn default_method(self) -> Option<Method> {
        self.method_with(false, 0.0, 0, 0.0)
    }

    fn method_with(
        self,
        randomized: bool,
        lambda: f64,
        k_reg: usize,
        offer_alpha: f64,
    ) -> Option<Method> {
        Some(match self {
            Contender::LacPlus1 | Contender::LacPlus1ByDetail => Method::LacPlus1,
            Contender::Lac => Method::Lac,
            Contender::LacNonempty => Method::LacNonEmpty,
            Contender::Aps => Method::Aps { randomized },
            Contender::Raps => Method::Raps {
                lambda,
                k_reg,
                randomized,
            },
            Contender::AskWhenUnsure | Contender::AskWhenUnsureByDetail => {
                Method::AskWhenUnsure { offer_alpha }
            }
            Contender::SimpleSet
            | Contender::NoHelp
            | Contender::TopK
            | Contender::PromptSet
            | Contender::BinarySet => return None,
        })
    }

    /// Whether it is a conformal method (calibrated on the calibration floors).
    pub fn is_conformal(self) -> bool {
        self.default_method().is_some()
    }

    /// Whether it is a conformal method calibrated by the detail of the description (one q_hat
    /// per group of descriptions) rather than on every pair pooled.
    pub fn by_detail(self) -> bool {
        matches!(
            self,
            Contender::LacPlus1ByDetail | Contender::AskWhenUnsureByDetail
        )
    }

    /// The contender calibrated on every pair pooled with the same method: itself for all but
    /// the contenders calibrated by detail.
    pub fn pooled(self) -> Contender {
        match self {
            Contender::LacPlus1ByDetail => Contender::LacPlus1,
            Contender::AskWhenUnsureByDetail => Contender::AskWhenUnsure,
            c => c,
        }
    }

    /// Whether its guarantee is on the unassisted error (ask-when-unsure, pooled or by detail)
    /// rather than on coverage.
    pub fn controls_unassisted_error(self) -> bool {
        self.pooled() == Contender::AskWhenUnsure
    }

    /// Whether its sets need the LLM server (Prompt Set, Binary Set).
    pub fn needs_llm(self) -> bool {
        matches!(self, Contender::PromptSet | Contender::BinarySet)
    }

    /// The name in files, on the command line and in the configuration (`lac-plus1`,
    /// `simple-set`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Contender::LacPlus1ByDetail => return "lac-plus1-by-detail",
            Contender::AskWhenUnsureByDetail => return "ask-when-unsure-by-detail",
            _ => {}
        }
        if let Some(m) = self.default_method() {
            return m.name();
        }
        match self {
            Contender::SimpleSet => "simple-set",
            Contender::NoHelp => "no-help",
            Contender::TopK => "top-k",
            Contender::PromptSet => "prompt-set",
            Contender::BinarySet => "binary-set",
            // The conformal methods are named above, by the conformal library.
            Contender::LacPlus1
            | Contender::Lac
            | Contender::LacNonempty
            | Contender::Aps
            | Contender::Raps
            | Contender::AskWhenUnsure
            | Contender::LacPlus1ByDetail
            | Contender::AskWhenUnsureByDetail => "",
        }
    }

    /// The contender of a name, as [`Contender::name`] writes it.
    pub fn from_name(name: &str) -> Option<Contender> {
        Contender::ALL.iter().copied().find(|c| c.name() == name)
    }

    /// The contender of a conformal method calibrated on every pair pooled.
    pub fn of_method(method: &Method) -> Option<Contender> {
        Contender::from_name(method.name())
    }

    /// The label in the figures' legends.
    pub fn legend(self) -> &'static str {
        match self {
            Contender::LacPlus1 => "CP (paper's rule, LAC+1)",
            Contender::Lac => "CP (LAC)",
            Contender::LacNonempty => "CP (LAC, never empty)",
            Contender::Aps => "CP (APS)",
            Contender::Raps => "CP (RAPS)",
            Contender::AskWhenUnsure => "Risk control (ask when unsure)",
            Contender::LacPlus1ByDetail => "CP (paper's rule) by detail",
            Contender::AskWhenUnsureByDetail => "Risk control by detail",
            Contender::SimpleSet => "Simple Set",
            Contender::NoHelp => "No Help",
            Contender::TopK => "Top-k",
            Contender::PromptSet => "Prompt Set",
            Contender::BinarySet => "Binary Set",
        }
    }

    /// The label in the summary's tables.
    pub fn label(self) -> &'static str {
        match self {
            Contender::LacPlus1 => "paper's rule",
            Contender::Lac => "LAC",
            Contender::LacNonempty => "LAC never empty",
            Contender::Aps => "APS",
            Contender::Raps => "RAPS",
            Contender::AskWhenUnsure => "ask when unsure",
            Contender::LacPlus1ByDetail => "LAC+1 by detail",
            Contender::AskWhenUnsureByDetail => "ask by detail",
            Contender::SimpleSet => "Simple Set",
            Contender::NoHelp => "No Help",
            Contender::TopK => "top-k",
            Contender::PromptSet => "Prompt Set",
            Contender::BinarySet => "Binary Set",
        }
    }

    /// Its colour in every figure (red, green, blue), so that it looks the same in each.
    pub fn colour(self) -> [u8; 3] {
        match self {
            Contender::LacPlus1 => [23, 190, 207],
            Contender::Lac => [31, 119, 180],
            Contender::LacNonempty => [188, 189, 34],
            Contender::Aps => [44, 160, 44],
            Contender::Raps => [148, 103, 189],
            Contender::AskWhenUnsure => [0, 0, 128],
            Contender::LacPlus1ByDetail => [0, 110, 120],
            Contender::AskWhenUnsureByDetail => [120, 120, 230],
            Contender::SimpleSet => [255, 127, 14],
            Contender::NoHelp => [214, 39, 40],
            Contender::TopK => [140, 86, 75],
            Contender::PromptSet => [227, 119, 194],
            Contender::BinarySet => [127, 127, 127],
        }
    }

    /// Whether it is swept over alpha (a curve in the figures): every conformal method and
    /// Simple Set; the other baselines have one operating point.
    pub fn swept(self) -> bool {
        self.is_conformal() || self == Contender::SimpleSet
    }

    /// The conformal contenders, in table order.
    pub fn conformal() -> impl Iterator<Item = Contender> {
        Contender::ALL.iter().copied().filter(|c| c.is_conformal())
    }

    /// The conformal contenders that need only rows of probabilities and labels (not the
    /// descriptions): every one but those calibrated by detail.
    pub fn conformal_on_rows() -> impl Iterator<Item = Contender> {
        Contender::conformal().filter(|c| !c.by_detail())
    }

    /// The names of every contender, for messages ("lac-plus1, lac, ...").
    pub fn names(of: impl Iterator<Item = Contender>) -> String {
        of.map(Contender::name).collect::<Vec<_>>().join(", ")
    }
}

impl std::fmt::Display for Contender {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Contender {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Contender::from_name(s).ok_or_else(|| {
            format!(
                "unknown method {s:?} (expected one of {})",
                Contender::names(Contender::ALL.iter().copied())
            )
        })
    }
}

impl Serialize for Contender {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.name())
    }
}

impl<'de> Deserialize<'de> for Contender {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let name = String::deserialize(deserializer)?;
        name.parse().map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_contender_has_one_name_that_reads_back() {
        let mut names = std::collections::BTreeSet::new();
        for &c in Contender::ALL {
            assert!(!c.name().is_empty(), "{c:?}");
            assert!(names.insert(c.name()), "{} twice", c.name());
            assert_eq!(Contender::from_name(c.name()), Some(c));
            assert_eq!(c.name().parse::<Contender>(), Ok(c));
            let json = serde_json::to_string(&c).expect("serialises");
            assert_eq!(json, format!("\"{}\"", c.name()));
            assert_eq!(serde_json::from_str::<Contender>(&json).expect("reads"), c);
        }
        let err = "lacc".parse::<Contender>().unwrap_err();
        assert!(
            err.contains("\"lacc\"") && err.contains("lac-plus1"),
            "{err}"
        );
    }

    #[test]
    fn conformal_contenders_are_the_conformal_library_s_methods() {
        let config = ConformalConfig::default();
        for c in Contender::conformal() {
            let m = c.method(&config).expect("conformal");
            assert_eq!(Contender::of_method(&m), Some(c.pooled()));
            assert!(c.swept());
            if c.by_detail() {
                assert_eq!(c.name(), format!("{}-by-detail", m.name()));
                assert!(!c.pooled().by_detail());
                assert_eq!(
                    c.controls_unassisted_error(),
                    c.pooled().controls_unassisted_error()
                );
            } else {
                assert_eq!(c.pooled(), c);
            }
        }
        assert_eq!(Contender::conformal_on_rows().count(), 6);
        assert_eq!(Contender::ALL[0], Contender::LacPlus1, "the headline first");
        assert!(Contender::SimpleSet.swept() && !Contender::NoHelp.swept());
        assert!(Contender::PromptSet.needs_llm() && !Contender::TopK.needs_llm());
    }

    #[test]
    fn colours_tell_the_contenders_apart() {
        let colours: std::collections::BTreeSet<[u8; 3]> =
            Contender::ALL.iter().map(|c| c.colour()).collect();
        assert_eq!(colours.len(), Contender::ALL.len());
    }
}
