//! `swpc conformal`: calibrate a conformal room-set method on one JSON Lines file of scored
//! descriptions and form the sets of another.
//!
//! Input, one pair a line: `{"label": 3, "probs": [0.1, ...]}` (the probabilities over the rooms
//! of that description's floor, and the intended room). Lines may differ in length; blank lines
//! are skipped. Every calibration line needs a label; test lines have labels on all lines
//! (coverage is then reported) or on none. Probabilities must be finite, non-negative and sum to
//! 1 within 1e-3.
//!
//! `--json` output: `{"method", "alpha", "n", "k", "qhat", "n_test", "sets", "coverage",
//! "avg_set_size", "avg_normalized_set_size", "help_rate", "empty_rate"}`, `sets` in test-file
//! order, each most likely room first. `qhat` is always a finite number that gives the same
//! sets: an infinite q_hat (k > n, every room in every set) is written as 1.0 for `lac` and
//! `lac-plus1` and `lac-nonempty` (their scores 1 - p never exceed 1) and as the largest finite double for `aps` and
//! `raps`; q_hat = -inf (k = 0, alpha = 1) is written as -1.0 (no score is below it). `k` tells
//! the two ends apart: 0 or n + 1.

use std::io::Write;
use std::path::{Path, PathBuf};

use agent::conformal::{Calibration, Method, PredictionSet, SetMetrics, SetSizes};
use anyhow::{Context, Result, bail};
use benchmark::scorefile;
use clap::Args;
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;
use serde::Serialize;

use experiment::Contender;
use experiment::config::ConformalConfig;

use super::args::{ConformalMethodArg, OutputArgs};

/// Arguments of `swpc conformal`.
#[derive(Debug, Args)]
pub struct ConformalArgs {
    /// Calibration pairs, JSON Lines: {"label": 3, "probs": [...]} per line.
    #[arg(long)]
    calib: PathBuf,
    /// Test rows, JSON Lines; `label` optional (all lines or none).
    #[arg(long)]
    test: PathBuf,
    /// Error rate in [0, 1]: sets hold the intended room with probability at least 1 - alpha.
    #[arg(long, value_parser = super::args::alpha)]
    alpha: f64,
    /// Score function and set rule.
    #[arg(long, value_enum)]
    method: ConformalMethodArg,
    #[command(flatten)]
    output: OutputArgs,
    /// RAPS penalty per room beyond the first k-reg, a finite number >= 0 (default 0.01).
    #[arg(long, value_parser = super::args::non_negative)]
    lambda: Option<f64>,
    /// RAPS: number of top rooms without penalty (default 2).
    #[arg(long = "k-reg", value_parser = super::args::whole::<usize>)]
    k_reg: Option<usize>,
    /// APS/RAPS: randomise (exact coverage, sets may be empty) instead of including the room
    /// that crosses the threshold (conservative).
    #[arg(long)]
    randomized: bool,
    /// Seed of the ChaCha8 generator used by --randomized (default 0).
    #[arg(long, default_value_t = 0, value_parser = super::args::whole::<u64>)]
    seed: u64,
}

fn method_of(args: &ConformalArgs) -> Result<Method> {
    let c = args.method.0;
    if c != Contender::Raps && (args.lambda.is_some() || args.k_reg.is_some()) {
        bail!("--lambda and --k-reg apply to --method raps only");
    }
    if !matches!(c, Contender::Aps | Contender::Raps) && args.randomized {
        bail!("--randomized applies to --method aps and raps only");
    }
    let defaults = ConformalConfig::default();
    let params = ConformalConfig {
        randomized: args.randomized,
        raps_lambda: args.lambda.unwrap_or(defaults.raps_lambda),
        raps_k_reg: args.k_reg.unwrap_or(defaults.raps_k_reg),
        ..defaults
    };
    let method = c
        .method(&params)
        .with_context(|| format!("--method {c}: not a conformal method"))?;
    method.validate().context("--lambda")?;
    Ok(method)
}

#[derive(Debug, Serialize)]
struct Output<'a> {
    method: &'a str,
    alpha: f64,
    n: usize,
    k: usize,
    qhat: f64,
    randomized: bool,
    seed: u64,
    n_test: usize,
    sets: Vec<&'a [usize]>,
    coverage: Option<f64>,
    avg_set_size: f64,
    avg_normalized_set_size: f64,
    help_rate: f64,
    empty_rate: f64,
}

/// q_hat as a finite number that gives the same sets (see the module docs).
fn finite_qhat(method: &Method, qhat: f64) -> f64 {
    if qhat == f64::INFINITY {
        match method {
            Method::Lac | Method::LacPlus1 | Method::LacNonEmpty | Method::AskWhenUnsure { .. } => {
                1.0
            }
            Method::Aps { .. } | Method::Raps { .. } => f64::MAX,
        }
    } else if qhat == f64::NEG_INFINITY {
        -1.0
    } else {
        qhat
    }
}

/// Reads the score file that the option `flag` names; a file that cannot be read is named with
/// its option.
fn read_scores(flag: &str, path: &Path) -> Result<scorefile::ScoreRows> {
    super::check_input(&format!("{flag} {}", path.display()), path)?;
    scorefile::read(path).map_err(|e| match e {
        scorefile::ScoreFileError::Io { path, source } => {
            anyhow::anyhow!("{flag} {}: {source}", path.display())
        }
        other => other.into(),
    })
}

/// Runs `swpc conformal`.
pub fn run(args: ConformalArgs) -> Result<()> {
    let method = method_of(&args)?;
    let calib = read_scores("--calib", &args.calib)?;
    if calib.probs.is_empty() {
        bail!(
            "{}: no calibration pairs (the file has no non-blank line)",
            args.calib.display()
        );
    }
    let calib_labels = calib.all_labels(&args.calib, "every calibration pair needs one")?;
    let test = read_scores("--test", &args.test)?;
    if test.probs.is_empty() {
        bail!(
            "{}: no test rows (the file has no non-blank line)",
            args.test.display()
        );
    }
    let test_labels = test.labels_all_or_none(&args.test)?;

    let mut rng = ChaCha8Rng::seed_from_u64(args.seed);
    let calibration = Calibration::fit(method, &calib.probs, &calib_labels, &mut rng)
        .with_context(|| format!("calibrating on {}", args.calib.display()))?;
    let predictor = calibration.predictor(args.alpha)?;
    let sets = predictor
        .predict_all(&test.probs, &mut rng)
        .with_context(|| format!("predicting {}", args.test.display()))?;

    // The conformal core's one accounting, as in the experiment's curves.
    let (coverage, sizes) = match &test_labels {
        None => (None, SetSizes::of(&sets)?),
        Some(labels) => {
            let m = SetMetrics::from_sets(&sets, labels)?;
            (Some(m.coverage()), m.sizes())
        }
    };
    let SetSizes {
        avg_set_size,
        avg_normalized_set_size,
        help_rate,
        empty_rate,
        ..
    } = sizes;
    let q = predictor.quantile();

    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    if args.output.json {
        let output = Output {
            method: method.name(),
            alpha: args.alpha,
            n: q.n,
            k: q.k,
            qhat: finite_qhat(&method, q.qhat),
            randomized: method.is_randomized(),
            seed: args.seed,
            n_test: sets.len(),
            sets: sets.iter().map(PredictionSet::rooms).collect(),
            coverage,
            avg_set_size,
            avg_normalized_set_size,
            help_rate,
            empty_rate,
        };
        serde_json::to_writer(&mut out, &output)?;
        writeln!(out)?;
    } else {
        let ends = if q.is_full() {
            " (k > n: every room in every set)"
        } else if q.is_empty() {
            " (k = 0: empty sets)"
        } else {
            ""
        };
        writeln!(
            out,
            "{} at alpha {}: q_hat {} from k = {} of n = {} calibration scores{ends}",
            method.name(),
            args.alpha,
            q.qhat,
            q.k,
            q.n
        )?;
        let cov = coverage.map_or("n/a (unlabelled)".to_string(), |c| format!("{c:.4}"));
        writeln!(
            out,
            "{} test rows: coverage {cov}, average set size {avg_set_size:.3} (normalized \
             {avg_normalized_set_size:.4}), help rate {help_rate:.4}, empty sets {empty_rate:.4}",
            sets.len()
        )?;
    }
    out.flush()?;
    Ok(())
}
