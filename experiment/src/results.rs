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
    BinConfig, Calibration, ConformalError, Decision, GroupCalibration, Method, MondrianConfig,
    PredictionSet, SetMetrics, alpha_grid, nonconformity_scores,
};
use agent::instruct::{DescriptionDetail, DetailChoice, DetailGrouping, DetailMeasure};
use benchmark::describe::Setting;
use benchmark::episode::EpisodeOutcome;
use benchmark::perception::PerceptionTally;
use benchmark::split::SplitPart;

use crate::ExperimentError;
use crate::config::ExperimentConfig;
use crate::contender::Contender;
use crate::journal::{FloorRecord, LlmAnswer};

use crate::calibrated::CalibratedRule;
use crate::diagnostics::diagnostics;
use crate::draws::{rng_for, seed_for_group};
use crate::report::{
    AVERAGE, CalibrationFile, Comparisons, CurveRow, DataSummary, DetailCalibration, MethodResult,
    POOLED, Results, insert_scores,
};
use crate::summary::summarize_episodes;

/// One setting's labelled rows.
#[derive(Debug, Default)]
struct SettingRows {
    probs: Vec<Vec<f64>>,
    labels: Vec<usize>,
    /// What each row's description holds, as the agent's parser counts it.
    details: Vec<DescriptionDetail>,
    /// Each row's floor: its position in the records.
    floors: Vec<usize>,
    prompt: Vec<Option<LlmAnswer>>,
    binary: Vec<Option<LlmAnswer>>,
}

fn rows_of(records: &[&FloorRecord], setting: Setting) -> SettingRows {
    let mut out = SettingRows::default();
    for (f, rec) in records.iter().enumerate() {
        for row in rec.rows.iter().filter(|r| r.setting == setting) {
            out.probs.push(row.probs_f64());
            out.labels.push(row.room);
            out.details.push(DescriptionDetail::of(&row.description));
            out.floors.push(f);
            out.prompt.push(row.prompt_set.clone());
            out.binary.push(row.binary_set.clone());
        }
    }
    out
}

/// The grouping by detail chosen on calibration pairs ([`DetailGrouping::choose`]) from their
/// descriptions' `details`, their `scores` under the method and their `floors` (any index per
/// floor): the floors are cut into `conformal.by_detail_folds` folds by index (fewer when there
/// are fewer floors; with one floor nothing can be held out, and every pair is one group), and
/// the groups are chosen at `alpha`.
pub(crate) fn choose_grouping(
    config: &ExperimentConfig,
    details: &[DescriptionDetail],
    scores: &[f64],
    floors: &[usize],
    alpha: f64,
) -> Result<DetailChoice, ConformalError> {
    let mut distinct: Vec<usize> = floors.to_vec();
    distinct.sort_unstable();
    distinct.dedup();
    let k = config.conformal.by_detail_folds.min(distinct.len());
    if k < 2 {
        // Nothing to compare the counts on: one group, and no candidate with a cost (a cost of
        // NaN would not read back from JSON).
        return Ok(DetailChoice {
            grouping: DetailGrouping::new(DetailMeasure::ContentWords, Vec::new())?,
            candidates: Vec::new(),
        });
    }
    let folds: Vec<usize> = floors
        .iter()
        .map(|f| distinct.partition_point(|d| d < f) % k)
        .collect();
    let bins = BinConfig {
        min_group_size: config.conformal.by_detail_min_group,
    };
    DetailGrouping::choose(details, scores, &folds, alpha, bins)
}

/// The grouping by detail of the calibration pairs `rows` for `method` ([`choose_grouping`] at
/// `alpha`) and the calibration of each group.
fn calibrate_by_detail(
    config: &ExperimentConfig,
    method: Method,
    rows: &SettingRows,
    alpha: f64,
    rng: &mut ChaCha8Rng,
) -> Result<(DetailChoice, GroupCalibration<usize>), ConformalError> {
    // A deterministic method draws nothing; a randomised one's draws for the choice are not
    // those of its calibration, which draws again below.
    let scores = nonconformity_scores(&method, &rows.probs, &rows.labels, &mut rng.clone())?;
    let choice = choose_grouping(config, &rows.details, &scores, &rows.floors, alpha)?;
    let groups: Vec<usize> = rows
        .details
        .iter()
        .map(|d| choice.grouping.group_of_detail(d))
        .collect();
    let mondrian = MondrianConfig {
        min_group_size: config.conformal.by_detail_min_group,
    };
    let calibration =
        GroupCalibration::fit(method, &rows.probs, &rows.labels, &groups, mondrian, rng)?;
    Ok((choice, calibration))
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
        all.details.extend(rows.details);
        all.floors.extend(rows.floors);
    }
    let mut pooled = BTreeMap::new();
    for method in &methods {
        let seed = seed_for_group(config.seed, "calibrate", method.name(), POOLED);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let c = Calibration::fit(*method, &all.probs, &all.labels, &mut rng)?;
        insert_scores(&mut pooled, &c);
    }
    let mut by_detail = BTreeMap::new();
    for (contender, method) in config.conformal.contenders() {
        if !contender.by_detail() {
            continue;
        }
        let seed = seed_for_group(config.seed, "calibrate", contender.name(), POOLED);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (choice, c) =
            calibrate_by_detail(config, method, &all, config.episodes.alpha, &mut rng)?;
        by_detail.insert(
            contender.name().to_string(),
            DetailCalibration::new(choice.grouping, choice.candidates, &c),
        );
    }
    Ok(CalibrationFile {
        config_fingerprint: config.fingerprint(),
        pooled,
        per_setting,
        by_detail,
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
    let contenders: Vec<Contender> = config
        .conformal
        .contenders()
        .into_iter()
        .map(|(c, _)| c)
        .collect();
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
        reader_warnings: records
            .iter()
            .filter(|r| !r.warnings.is_empty())
            .map(|r| (r.floor.to_string(), r.warnings.clone()))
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
        for &contender in &contenders {
            // The agent's calibration (every setting pooled, or by detail, never by setting) on
            // this setting's instructions.
            let rule = CalibratedRule::of(config, calibration, contender)?.ok_or_else(|| {
                ExperimentError::Config(format!("{contender} is not a conformal method"))
            })?;
            let (probs, labels, details) = (&rows.probs, &rows.labels, &rows.details);
            let mut rng = rng_for(config.seed, "sweep", contender.name(), setting);
            let points = rule.sweep(probs, labels, details, &alphas, &mut rng)?;
            for p in &points {
                curves.push(CurveRow::new(contender, name, Some(p.alpha), &p.metrics));
            }
            let mut rng = rng_for(config.seed, "sweep", contender.name(), setting);
            let at = rule.sweep(probs, labels, details, &[alpha], &mut rng)?;
            let p = &at[0];
            let row = CurveRow::new(contender, name, Some(alpha), &p.metrics);
            per_method.insert(
                contender.name().to_string(),
                MethodResult::ok(&row, n, p.qhat.and_then(finite)),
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
    let comparisons = comparisons(&curves, &contenders, alpha);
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

fn comparisons(curves: &[CurveRow], conformal: &[Contender], alpha: f64) -> Comparisons {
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
    let contenders = conformal
        .iter()
        .copied()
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
