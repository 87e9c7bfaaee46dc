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
//! `lac-plus1` (their scores 1 - p never exceed 1) and as the largest finite double for `aps` and
//! `raps`; q_hat = -inf (k = 0, alpha = 1) is written as -1.0 (no score is below it). `k` tells
//! the two ends apart: 0 or n + 1.

use std::io::Write;
use std::path::{Path, PathBuf};

use agent::conformal::{
    Calibration, ConformalError, Method, PredictionSet, SetMetrics, validate_probs,
};
use anyhow::{Context, Result, bail};
use clap::{Args, ValueEnum};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;
use serde::{Deserialize, Serialize};

/// The method names of the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MethodName {
    /// Least ambiguous sets: every room with 1 - p <= q_hat (the paper's score).
    Lac,
    /// The paper's formula as written: the LAC set plus the next most likely room.
    #[value(name = "lac-plus1")]
    LacPlus1,
    /// Adaptive prediction sets.
    Aps,
    /// Regularised adaptive prediction sets.
    Raps,
}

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
    #[arg(long)]
    alpha: f64,
    /// Score function and set rule.
    #[arg(long, value_enum)]
    method: MethodName,
    /// Print JSON instead of a summary.
    #[arg(long)]
    json: bool,
    /// RAPS penalty per room beyond the first k-reg (default 0.01).
    #[arg(long)]
    lambda: Option<f64>,
    /// RAPS: number of top rooms without penalty (default 2).
    #[arg(long = "k-reg")]
    k_reg: Option<usize>,
    /// APS/RAPS: randomise (exact coverage, sets may be empty) instead of including the room
    /// that crosses the threshold (conservative).
    #[arg(long)]
    randomized: bool,
    /// Seed of the ChaCha8 generator used by --randomized (default 0).
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Line {
    label: Option<usize>,
    probs: Vec<f64>,
}

/// The rows of one file and, when present, their labels.
struct Rows {
    probs: Vec<Vec<f64>>,
    labels: Vec<Option<usize>>,
    lines: Vec<usize>,
}

fn read_rows(path: &Path) -> Result<Rows> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let mut rows = Rows {
        probs: Vec::new(),
        labels: Vec::new(),
        lines: Vec::new(),
    };
    for (i, raw) in text.lines().enumerate() {
        let line_no = i + 1;
        if raw.trim().is_empty() {
            continue;
        }
        let where_ = || format!("{}:{line_no}", path.display());
        let line: Line =
            serde_json::from_str(raw).with_context(|| format!("{}: bad JSON", where_()))?;
        validate_probs(0, &line.probs)
            .map_err(|e| anyhow::anyhow!("{}: {}", where_(), describe_row_error(&e)))?;
        if let Some(label) = line.label
            && label >= line.probs.len()
        {
            bail!(
                "{}: label {label} is out of range for {} rooms (labels count from 0)",
                where_(),
                line.probs.len()
            );
        }
        rows.probs.push(line.probs);
        rows.labels.push(line.label);
        rows.lines.push(line_no);
    }
    Ok(rows)
}

/// A row error in the words of the file (the library names rows by index, a user needs the
/// field).
fn describe_row_error(e: &ConformalError) -> String {
    match e {
        ConformalError::EmptyRow { .. } => {
            "\"probs\" is empty (a floor needs at least one room)".into()
        }
        ConformalError::BadProbability { room, value, .. } => {
            format!("probs[{room}] = {value} is not a finite non-negative number")
        }
        ConformalError::NotNormalised { sum, tolerance, .. } => {
            format!("probs sum to {sum}, expected 1 within {tolerance}")
        }
        other => other.to_string(),
    }
}

fn method_of(args: &ConformalArgs) -> Result<Method> {
    if args.method != MethodName::Raps && (args.lambda.is_some() || args.k_reg.is_some()) {
        bail!("--lambda and --k-reg apply to --method raps only");
    }
    if matches!(args.method, MethodName::Lac | MethodName::LacPlus1) && args.randomized {
        bail!("--randomized applies to --method aps and raps only");
    }
    let method = match args.method {
        MethodName::Lac => Method::Lac,
        MethodName::LacPlus1 => Method::LacPlus1,
        MethodName::Aps => Method::Aps {
            randomized: args.randomized,
        },
        MethodName::Raps => Method::Raps {
            lambda: args.lambda.unwrap_or(0.01),
            k_reg: args.k_reg.unwrap_or(2),
            randomized: args.randomized,
        },
    };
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
            Method::Lac | Method::LacPlus1 => 1.0,
            Method::Aps { .. } | Method::Raps { .. } => f64::MAX,
        }
    } else if qhat == f64::NEG_INFINITY {
        -1.0
    } else {
        qhat
    }
}

/// Runs `swpc conformal`.
pub fn run(args: ConformalArgs) -> Result<()> {
    if !(0.0..=1.0).contains(&args.alpha) {
        bail!("--alpha must be a number in [0, 1], got {}", args.alpha);
    }
    let method = method_of(&args)?;
    let calib = read_rows(&args.calib)?;
    if calib.probs.is_empty() {
        bail!(
            "{}: no calibration pairs (the file has no non-blank line)",
            args.calib.display()
        );
    }
    let mut calib_labels = Vec::with_capacity(calib.labels.len());
    for (label, line) in calib.labels.iter().zip(&calib.lines) {
        match label {
            Some(l) => calib_labels.push(*l),
            None => bail!(
                "{}:{line}: missing \"label\" (every calibration pair needs one)",
                args.calib.display()
            ),
        }
    }
    let test = read_rows(&args.test)?;
    if test.probs.is_empty() {
        bail!(
            "{}: no test rows (the file has no non-blank line)",
            args.test.display()
        );
    }
    let labelled = test.labels.iter().filter(|l| l.is_some()).count();
    if labelled != 0 && labelled != test.labels.len() {
        let line = test
            .labels
            .iter()
            .zip(&test.lines)
            .find(|(l, _)| l.is_none())
            .map_or(0, |(_, &n)| n);
        bail!(
            "{}:{line}: missing \"label\" (other lines have one: give it on all lines or none)",
            args.test.display()
        );
    }

    let mut rng = ChaCha8Rng::seed_from_u64(args.seed);
    let calibration = Calibration::fit(method, &calib.probs, &calib_labels, &mut rng)
        .with_context(|| format!("calibrating on {}", args.calib.display()))?;
    let predictor = calibration.predictor(args.alpha)?;
    let sets = predictor
        .predict_all(&test.probs, &mut rng)
        .with_context(|| format!("predicting {}", args.test.display()))?;

    let n_test = sets.len() as f64;
    let coverage = if labelled == 0 {
        None
    } else {
        let labels: Vec<usize> = test.labels.iter().flatten().copied().collect();
        Some(SetMetrics::from_sets(&sets, &labels)?.coverage())
    };
    let avg_set_size = sets.iter().map(PredictionSet::len).sum::<usize>() as f64 / n_test;
    let avg_normalized_set_size =
        sets.iter().map(PredictionSet::normalized_size).sum::<f64>() / n_test;
    let help_rate = sets.iter().filter(|s| s.decision().needs_help()).count() as f64 / n_test;
    let empty_rate = sets.iter().filter(|s| s.is_empty()).count() as f64 / n_test;
    let q = predictor.quantile();

    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    if args.json {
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
