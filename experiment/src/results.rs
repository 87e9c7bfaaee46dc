//! From scored records to the paper's numbers: calibration per setting, the alpha sweep of
//! every conformal method, every baseline, their average over the settings, the summary of
//! the embodied episodes, and coverage diagnostics of the episodes' method (its coverage over
//! random re-splits of the floors and of the pairs, by room type and by set size), which show
//! that the fixed split's coverage is one draw.
//!
//! Everything here is a pure function of the records (sorted by key before use) and the
//! configuration: the same records give byte-identical `results.json` and `curves.csv` however
//! many threads or shards produced them.

use std::collections::BTreeMap;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use agent::baselines::{no_help, simple_set, top_k};
use agent::conformal::{
    Calibration, ConformalError, Decision, Method, PredictionSet, SetMetrics, alpha_grid, sweep,
};
use benchmark::describe::Setting;
use benchmark::episode::EpisodeOutcome;
use benchmark::perception::PerceptionTally;
use benchmark::split::SplitPart;

use crate::ExperimentError;
use crate::config::ExperimentConfig;
use crate::contender::Contender;
use crate::journal::{FloorRecord, LlmAnswer};

use crate::diagnostics::diagnostics;
use crate::draws::{rng_for, seed_for_group};
use crate::report::{
    AVERAGE, CalibrationFile, Comparisons, CurveRow, DataSummary, MethodResult, POOLED, Results,
    insert_scores,
};
use crate::summary::summarize_episodes;

/// One setting's labelled rows.
#[derive(Debug, Default)]
struct SettingRows {
    probs: Vec<Vec<f64>>,
    labels: Vec<usize>,
    prompt: Vec<Option<LlmAnswer>>,
    binary: Vec<Option<LlmAnswer>>,
}

fn rows_of(records: &[&FloorRecord], setting: Setting) -> SettingRows {
    let mut out = SettingRows::default();
    for rec in records {
        for row in rec.rows.iter().filter(|r| r.setting == setting) {
            out.probs.push(row.probs_f64());
            out.labels.push(row.room);
            out.prompt.push(row.prompt_set.clone());
            out.binary.push(row.binary_set.clone());
        }
    }
    out
}

/// Sorted, deduplicated, error-free records of one part.
fn usable(records: &[FloorRecord], part: SplitPart) -> Vec<&FloorRecord> {
    let mut v: Vec<&FloorRecord> = records
        .iter()
        .filter(|r| r.part == part && r.error.is_none())
        .collect();
    v.sort_by(|a, b| a.floor.cmp(&b.floor));
    v.dedup_by(|a, b| a.floor == b.floor);
    v
}

/// Fits every configured method on the calibration floors: on every setting's pairs pooled
/// (the agent's calibration), and on each setting's alone (a diagnostic).
pub fn calibrate(
    config: &ExperimentConfig,
    records: &[FloorRecord],
) -> Result<CalibrationFile, ExperimentError> {
    let cal = usable(records, SplitPart::Calibration);
    let mut methods = config.conformal.parsed_methods();
    let episode_method = config.diagnosed_method();
    if !methods.contains(&episode_method) {
        methods.push(episode_method);
    }
    let mut per_setting = BTreeMap::new();
    let mut all = SettingRows::default();
    for &setting in &config.settings {
        let rows = rows_of(&cal, setting);
        if rows.probs.is_empty() {
            return Err(ExperimentError::NoData(format!(
                "no calibration instructions in the {} setting (every calibration floor failed?)",
                setting.name()
            )));
        }
        let mut per_method = BTreeMap::new();
        for method in &methods {
            let mut rng = rng_for(config.seed, "calibrate", method.name(), setting);
            let c = Calibration::fit(*method, &rows.probs, &rows.labels, &mut rng)?;
            insert_scores(&mut per_method, &c);
        }
        per_setting.insert(setting, per_method);
        all.probs.extend(rows.probs);
        all.labels.extend(rows.labels);
    }
    let mut pooled = BTreeMap::new();
    for method in &methods {
        let seed = seed_for_group(config.seed, "calibrate", method.name(), POOLED);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let c = Calibration::fit(*method, &all.probs, &all.labels, &mut rng)?;
        insert_scores(&mut pooled, &c);
    }
    Ok(CalibrationFile {
        config_fingerprint: config.fingerprint(),
        pooled,
        per_setting,
    })
}

fn llm_decision(answer: &Option<LlmAnswer>, k: usize) -> Option<Decision> {
    match answer.as_ref()? {
        LlmAnswer::Set(rooms) => Some(
            PredictionSet::new(rooms.clone(), k)
                .map(|s| s.decision())
                .unwrap_or(Decision::AskOpen),
        ),
        // A failed call names no room: it is counted as an open question (help, no success).
        LlmAnswer::Failed(_) => Some(Decision::AskOpen),
    }
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

/// The curves and per-method results of the test floors.
pub fn evaluate(
    config: &ExperimentConfig,
    calibration: &CalibrationFile,
    records: &[FloorRecord],
    episodes: &[EpisodeOutcome],
    model: &str,
) -> Result<(Results, Vec<CurveRow>), ExperimentError> {
    let test = usable(records, SplitPart::Test);
    let cal = usable(records, SplitPart::Calibration);
    let alphas = alpha_grid(config.conformal.alpha_step)?;
    let alpha = config.episodes.alpha;
    let methods = config.conformal.parsed_methods();
    let mut curves: Vec<CurveRow> = Vec::new();
    let mut settings: BTreeMap<String, BTreeMap<String, MethodResult>> = BTreeMap::new();
    let mut data = DataSummary {
        calibration_floors: cal.len(),
        test_floors: test.len(),
        calibration_rooms: cal.iter().map(|r| r.regions.len()).sum(),
        test_rooms: test.iter().map(|r| r.regions.len()).sum(),
        calibration_pairs: BTreeMap::new(),
        test_instructions: BTreeMap::new(),
        failed_floors: records
            .iter()
            .filter_map(|r| r.error.as_ref().map(|e| (r.floor.to_string(), e.clone())))
            .collect(),
    };
    for &setting in &config.settings {
        let name = setting.name();
        let rows = rows_of(&test, setting);
        if rows.probs.is_empty() {
            return Err(ExperimentError::NoData(format!(
                "no test instructions in the {name} setting (every test floor failed?)"
            )));
        }
        let n = rows.probs.len();
        data.test_instructions.insert(name.into(), n);
        let ks: Vec<usize> = rows.probs.iter().map(Vec::len).collect();
        let cal_pairs: usize = cal
            .iter()
            .map(|r| r.rows.iter().filter(|x| x.setting == setting).count())
            .sum();
        data.calibration_pairs.insert(name.into(), cal_pairs);
        let mut per_method = BTreeMap::new();
        for method in &methods {
            let contender = Contender::of_method(method).ok_or_else(|| {
                ExperimentError::Config(format!("{} is not a contender", method.name()))
            })?;
            // The agent's calibration (every setting pooled) on this setting's instructions.
            let c = calibration.calibration(*method)?;
            let mut rng = rng_for(config.seed, "sweep", method.name(), setting);
            let points = sweep(&c, &rows.probs, &rows.labels, &alphas, &mut rng)?;
            for p in &points {
                curves.push(CurveRow::new(contender, name, Some(p.alpha), &p.metrics));
            }
            let mut rng = rng_for(config.seed, "sweep", method.name(), setting);
            let at = sweep(&c, &rows.probs, &rows.labels, &[alpha], &mut rng)?;
            let p = &at[0];
            let row = CurveRow::new(contender, name, Some(alpha), &p.metrics);
            per_method.insert(
                method.name().to_string(),
                MethodResult::ok(&row, n, finite(p.quantile.qhat)),
            );
        }
        // The metrics of a set baseline's sets on the rows.
        let set_metrics = |set_of: &dyn Fn(&[f64]) -> Result<PredictionSet, ConformalError>| {
            let sets = rows
                .probs
                .iter()
                .map(|p| set_of(p))
                .collect::<Result<Vec<_>, _>>()?;
            SetMetrics::from_sets(&sets, &rows.labels)
        };
        // Simple Set over the same grid.
        for &a in &alphas {
            let m = set_metrics(&|p| simple_set(p, a))?;
            curves.push(CurveRow::new(Contender::SimpleSet, name, Some(a), &m));
        }
        let m = set_metrics(&|p| simple_set(p, alpha))?;
        let row = CurveRow::new(Contender::SimpleSet, name, Some(alpha), &m);
        per_method.insert(
            Contender::SimpleSet.name().into(),
            MethodResult::ok(&row, n, None),
        );
        // No Help and top-k: one operating point each.
        let decisions = rows
            .probs
            .iter()
            .map(|p| no_help(p))
            .collect::<Result<Vec<_>, _>>()?;
        let m = SetMetrics::from_decisions(&decisions, &rows.labels, &ks)?;
        let row = CurveRow::new(Contender::NoHelp, name, None, &m);
        per_method.insert(
            Contender::NoHelp.name().into(),
            MethodResult::ok(&row, n, None),
        );
        curves.push(row);
        let m = set_metrics(&|p| top_k(p, config.baselines.top_k))?;
        let row = CurveRow::new(Contender::TopK, name, None, &m);
        per_method.insert(
            Contender::TopK.name().into(),
            MethodResult::ok(&row, n, None),
        );
        curves.push(row);
        // The LLM baselines, when their answers were collected.
        for (method, answers) in [
            (Contender::PromptSet, &rows.prompt),
            (Contender::BinarySet, &rows.binary),
        ] {
            let decisions: Option<Vec<Decision>> = answers
                .iter()
                .zip(&ks)
                .map(|(a, &k)| llm_decision(a, k))
                .collect();
            match decisions {
                Some(d) => {
                    let m = SetMetrics::from_decisions(&d, &rows.labels, &ks)?;
                    let row = CurveRow::new(method, name, None, &m);
                    let failed = answers
                        .iter()
                        .filter(|a| matches!(a, Some(LlmAnswer::Failed(_))))
                        .count();
                    per_method.insert(
                        method.name().into(),
                        MethodResult {
                            failed_calls: Some(failed),
                            ..MethodResult::ok(&row, n, None)
                        },
                    );
                    curves.push(row);
                }
                None => {
                    per_method.insert(
                        method.name().into(),
                        MethodResult::not_run(
                            "no LLM server configured (baselines.llm_base_url is empty)",
                        ),
                    );
                }
            }
        }
        settings.insert(name.into(), per_method);
    }
    let averaged = average_curves(&curves, config.settings.len());
    curves.extend(averaged);
    settings.insert(AVERAGE.into(), average_results(&settings));
    let comparisons = comparisons(&curves, &methods, alpha);
    let diagnostics = diagnostics(config, calibration, &cal, &test, &settings[AVERAGE], alpha)?;
    let results = Results {
        config_fingerprint: config.fingerprint(),
        seed: config.seed,
        alpha,
        model: model.to_string(),
        data,
        settings,
        comparisons,
        episodes: summarize_episodes(episodes),
        diagnostics,
        embodied: None,
        perception: test.iter().filter_map(|r| r.perception.as_ref()).fold(
            PerceptionTally::default(),
            |mut t, p| {
                t.merge(p);
                t
            },
        ),
    };
    Ok((results, curves))
}

/// The mean over settings of every (method, alpha) that every setting has, in the order the
/// rows first appear.
fn average_curves(curves: &[CurveRow], settings: usize) -> Vec<CurveRow> {
    // A curve point's key: the method and the bits of its alpha.
    type Key = (Contender, Option<u64>);
    let mut groups: Vec<(Key, Vec<&CurveRow>)> = Vec::new();
    let mut index: BTreeMap<Key, usize> = BTreeMap::new();
    for row in curves {
        let key = (row.method, row.alpha.map(f64::to_bits));
        match index.get(&key) {
            Some(&i) => groups[i].1.push(row),
            None => {
                index.insert(key, groups.len());
                groups.push((key, vec![row]));
            }
        }
    }
    groups
        .into_iter()
        .filter(|(_, rows)| rows.len() == settings)
        .map(|((method, _), rows)| {
            let n = rows.len() as f64;
            let mean = |f: fn(&CurveRow) -> f64| rows.iter().map(|r| f(r)).sum::<f64>() / n;
            CurveRow {
                method,
                setting: AVERAGE.into(),
                alpha: rows[0].alpha,
                success: mean(|r| r.success),
                help_rate: mean(|r| r.help_rate),
                avg_set_size: mean(|r| r.avg_set_size),
                normalized_set_size: mean(|r| r.normalized_set_size),
                coverage: mean(|r| r.coverage),
                empty_rate: mean(|r| r.empty_rate),
                unassisted_error: mean(|r| r.unassisted_error),
            }
        })
        .collect()
}

fn average_results(
    settings: &BTreeMap<String, BTreeMap<String, MethodResult>>,
) -> BTreeMap<String, MethodResult> {
    let mut out = BTreeMap::new();
    let Some(first) = settings.values().next() else {
        return out;
    };
    for (method, r0) in first {
        let all: Vec<&MethodResult> = settings.values().filter_map(|s| s.get(method)).collect();
        if all.iter().any(|r| r.status != "ok") || all.len() != settings.len() {
            out.insert(method.clone(), r0.clone());
            continue;
        }
        let k = all.len() as f64;
        let mean = |f: fn(&MethodResult) -> f64| all.iter().map(|r| f(r)).sum::<f64>() / k;
        out.insert(
            method.clone(),
            MethodResult {
                status: "ok".into(),
                reason: None,
                alpha: r0.alpha,
                qhat: None,
                n: all.iter().map(|r| r.n).sum(),
                success: mean(|r| r.success),
                help_rate: mean(|r| r.help_rate),
                avg_set_size: mean(|r| r.avg_set_size),
                normalized_set_size: mean(|r| r.normalized_set_size),
                coverage: mean(|r| r.coverage),
                empty_rate: mean(|r| r.empty_rate),
                unassisted_error: mean(|r| r.unassisted_error),
                failed_calls: all.iter().map(|r| r.failed_calls).sum::<Option<usize>>(),
            },
        );
    }
    out
}

/// The best success among a method's average-curve points that satisfy `ok` (`None` when the
/// curve has no point there: a success of 0 would read as a measured one).
pub fn best_success(
    curves: &[CurveRow],
    method: Contender,
    ok: impl Fn(&CurveRow) -> bool,
) -> Option<f64> {
    curves
        .iter()
        .filter(|r| r.setting == AVERAGE && r.method == method && ok(r))
        .map(|r| r.success)
        .reduce(f64::max)
}

fn comparisons(curves: &[CurveRow], methods: &[Method], alpha: f64) -> Comparisons {
    let avg = |method: Contender| {
        curves.iter().find(|r| {
            r.setting == AVERAGE && r.method == method && r.alpha.is_none_or(|a| a == alpha)
        })
    };
    let no_help_success = avg(Contender::NoHelp).map_or(f64::NAN, |r| r.success);
    let simple_help = curves
        .iter()
        .find(|r| {
            r.setting == AVERAGE && r.method == Contender::SimpleSet && r.alpha == Some(alpha)
        })
        .map(|r| (r.help_rate, r.success));
    let mut c = Comparisons {
        no_help_success,
        success_at_normalized_size_0_13: BTreeMap::new(),
        success_at_help_rate_0_15: BTreeMap::new(),
        success_at_simple_set_help_rate: BTreeMap::new(),
    };
    let contenders = methods
        .iter()
        .filter_map(Contender::of_method)
        .chain([Contender::SimpleSet, Contender::NoHelp]);
    for contender in contenders {
        let name = contender.name();
        c.success_at_normalized_size_0_13.insert(
            name.into(),
            best_success(curves, contender, |r| r.normalized_set_size <= 0.13),
        );
        c.success_at_help_rate_0_15.insert(
            name.into(),
            best_success(curves, contender, |r| r.help_rate <= 0.15),
        );
        if let Some((h, _)) = simple_help
            && contender != Contender::SimpleSet
            && contender != Contender::NoHelp
        {
            c.success_at_simple_set_help_rate.insert(
                name.into(),
                best_success(curves, contender, |r| r.help_rate <= h),
            );
        }
    }
    if let Some((_, s)) = simple_help {
        c.success_at_simple_set_help_rate
            .insert(Contender::SimpleSet.name().into(), Some(s));
    }
    c
}
