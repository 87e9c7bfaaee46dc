//! The command line's shared vocabulary: argument groups that several subcommands flatten in,
//! the closed sets as value enums, and the parsers of numbers with a range. The same mistake
//! gets the same words in every command, and a range is checked before any work starts.

use std::path::{Path, PathBuf};

use std::sync::LazyLock;

use benchmark::describe::{Setting, Wording};
use benchmark::split::SplitPart;
use clap::builder::PossibleValue;
use clap::{Args, ValueEnum};
use experiment::Contender;

/// One floor of one scan.
#[derive(Debug, Clone, Args)]
pub struct SceneArgs {
    /// A scan folder (holding `house_segmentations/` and `region_segmentations/`), or a scenes
    /// folder holding exactly one scan.
    #[arg(long)]
    pub scene: PathBuf,
    /// The level (floor) of the scan.
    #[arg(long, default_value_t = 0, value_parser = super::args::whole::<usize>)]
    pub level: usize,
}

/// The vision-language model.
#[derive(Debug, Clone, Args)]
pub struct ModelArgs {
    /// The model manifest (`model.toml`). Default: the bundled room-CLIP model.
    #[arg(long)]
    pub model: Option<PathBuf>,
}

impl ModelArgs {
    /// The manifest given, or the bundled model's.
    pub fn manifest(&self) -> PathBuf {
        self.model.clone().unwrap_or_else(default_model)
    }
}

/// How results are printed.
#[derive(Debug, Clone, Copy, Args)]
pub struct OutputArgs {
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// The default model: `models/roomclip/model.toml` under the working folder, else the one in
/// the source tree the program was built from.
pub fn default_model() -> PathBuf {
    let here = PathBuf::from("models/roomclip/model.toml");
    if here.is_file() {
        return here;
    }
    Path::new(env!("CARGO_MANIFEST_DIR")).join("models/roomclip/model.toml")
}

/// The instruction's level of detail (`--setting`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SettingName {
    /// Room type, objects, colours and neighbours.
    Detailed,
    /// Room type and one detail.
    Brief,
    /// A room type or a vague phrase.
    Ambiguous,
    /// Not one of the paper's settings: detailed, with the objects that set the room apart on
    /// its floor.
    #[value(name = "floor-aware")]
    FloorAware,
}

impl From<SettingName> for Setting {
    fn from(s: SettingName) -> Setting {
        match s {
            SettingName::Detailed => Setting::Detailed,
            SettingName::Brief => Setting::Brief,
            SettingName::Ambiguous => Setting::Ambiguous,
            SettingName::FloorAware => Setting::FloorAware,
        }
    }
}

/// The family of description templates (`--wording`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum WordingName {
    /// The wording of the bundled model's training texts.
    Training,
    /// The wording the experiment's people speak, held out from training.
    Evaluation,
    /// Both families.
    Both,
}

impl WordingName {
    /// The families it names.
    pub fn families(self) -> &'static [Wording] {
        match self {
            WordingName::Training => &[Wording::Training],
            WordingName::Evaluation => &[Wording::Evaluation],
            WordingName::Both => &Wording::ALL,
        }
    }
}

/// Declares a `--method` value type over the contenders `$of` yields: each value is a
/// contender's name, with its legend as help, so the command line takes its vocabulary from
/// the one registry ([`Contender`]).
macro_rules! contender_arg {
    ($(#[$doc:meta])* $name:ident, $of:expr) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub struct $name(pub Contender);

        impl ValueEnum for $name {
            fn value_variants<'a>() -> &'a [Self] {
                static VARIANTS: LazyLock<Vec<$name>> =
                    LazyLock::new(|| ($of).map($name).collect());
                VARIANTS.as_slice()
            }

            fn to_possible_value(&self) -> Option<PossibleValue> {
                Some(PossibleValue::new(self.0.name()).help(self.0.legend()))
            }
        }
    };
}

contender_arg!(
    /// The set rule of an episode (`--method`): any conformal method or baseline.
    MethodArg,
    Contender::ALL.iter().copied()
);

contender_arg!(
    /// A conformal method that needs only score rows (`--method` of `swpc conformal`: a score
    /// file holds no descriptions, so the methods calibrated by detail are not offered).
    ConformalMethodArg,
    Contender::conformal_on_rows()
);

/// The part of the floor split (`--split`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SplitName {
    /// The floors the model is trained on.
    Train,
    /// The floors conformal sets are calibrated on.
    Calibration,
    /// The floors results are reported on.
    Test,
}

impl SplitName {
    /// The part of the split.
    pub fn part(self) -> SplitPart {
        match self {
            SplitName::Train => SplitPart::Train,
            SplitName::Calibration => SplitPart::Calibration,
            SplitName::Test => SplitPart::Test,
        }
    }
}

fn number(text: &str) -> Result<f64, String> {
    text.trim()
        .parse::<f64>()
        .map_err(|_| format!("{text:?} is not a number"))
}

/// An error rate: a number in [0, 1] (`--alpha`).
pub fn alpha(text: &str) -> Result<f64, String> {
    let v = number(text)?;
    if (0.0..=1.0).contains(&v) {
        Ok(v)
    } else {
        Err(format!("must be a number in [0, 1], got {v}"))
    }
}

/// A finite number of seconds greater than 0 (`--max-sim-time-s`).
pub fn positive_seconds(text: &str) -> Result<f64, String> {
    let v = number(text)?;
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(format!("must be a finite number of seconds > 0, got {v}"))
    }
}

/// A finite number >= 0 (`--lambda`).
pub fn non_negative(text: &str) -> Result<f64, String> {
    let v = number(text)?;
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(format!("must be a finite number >= 0, got {v}"))
    }
}

/// A whole number >= 0 (`--level`, `--target`, `--houses`, seeds and counts).
pub fn whole<T: std::str::FromStr>(text: &str) -> Result<T, String> {
    let t = text.trim();
    if let Ok(v) = t.parse::<T>() {
        return Ok(v);
    }
    Err(match t.parse::<f64>() {
        Ok(v) if v < 0.0 => format!("must be a whole number >= 0, got {t}"),
        Ok(v) if v.fract() == 0.0 => format!("{t} is too large"),
        Ok(_) => format!("must be a whole number >= 0, got {t}"),
        Err(_) => format!("{text:?} is not a whole number"),
    })
}

/// An image side in pixels, 1 to 16384 (`--size`).
pub fn pixels(text: &str) -> Result<u32, String> {
    match text.trim().parse::<i64>() {
        Ok(v) if (1..=16384).contains(&v) => Ok(v as u32),
        Ok(v) => Err(format!("must be 1 to 16384 pixels, got {v}")),
        Err(_) => Err(format!("{text:?} is not a whole number of pixels")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_are_checked_with_the_same_words() {
        assert_eq!(alpha("0.1"), Ok(0.1));
        assert_eq!(alpha("1"), Ok(1.0));
        for bad in ["-1", "1.5", "NaN", "inf"] {
            let err = alpha(bad).unwrap_err();
            assert!(err.starts_with("must be a number in [0, 1]"), "{err}");
        }
        assert_eq!(alpha("abc").unwrap_err(), "\"abc\" is not a number");
        assert!(positive_seconds("0").is_err());
        assert!(positive_seconds("-5").is_err());
        assert_eq!(positive_seconds("2.5"), Ok(2.5));
        assert!(non_negative("-1").is_err());
        assert_eq!(non_negative("0"), Ok(0.0));
        assert!(pixels("0").is_err());
        assert!(pixels("-3").is_err());
        assert_eq!(pixels("64"), Ok(64));
        assert_eq!(whole::<usize>("7"), Ok(7));
        assert_eq!(
            whole::<usize>("-1").unwrap_err(),
            "must be a whole number >= 0, got -1"
        );
        assert_eq!(
            whole::<u64>("2.5").unwrap_err(),
            "must be a whole number >= 0, got 2.5"
        );
        assert_eq!(
            whole::<u64>("99999999999999999999").unwrap_err(),
            "99999999999999999999 is too large"
        );
        assert_eq!(
            whole::<u64>("x").unwrap_err(),
            "\"x\" is not a whole number"
        );
    }
}
