//! Coverage diagnostics: every conformal method's fixed-split coverage against seeded random
//! re-splits of the floors and of the pairs (the agent's calibration, every setting pooled), and,
//! for the episodes' method, coverage per setting, by room type and by set size, and with a
//! calibration of each setting alone (which the agent cannot use). They show that the fixed
//! split's coverage is one draw of many.

use std::collections::BTreeMap;

use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;

use agent::conformal::{
    Calibration, ConformalError, Method, PreparedPairs, SetMetrics, SizeBucket, SplitConfig,
    coverage_by_group, coverage_by_set_size, coverage_over_splits,
};
use agent::instruct::DescriptionDetail;
use benchmark::describe::Setting;

use crate::ExperimentError;
use crate::calibrated::CalibratedRule;
use crate::config::ExperimentConfig;
use crate::contender::Contender;
use crate::draws::{rng_for, seed_for_group};
use crate::journal::FloorRecord;
use crate::report::*;
use crate::results::choose_grouping;

/// Every row of `floors` with its floor-size group.
fn group_rows(floors: &[FloorRows]) -> (Vec<&[f64]>, Vec<usize>, Vec<&'static str>) {
    let mut probs = Vec::new();
    let mut labels = Vec::new();
    let mut groups = Vec::new();
    for f in floors {
        for (p, &l) in f.probs.iter().zip(&f.labels) {
            probs.push(p.as_slice());
            labels.push(l);
            groups.push(size_group(p.len()));
        }
    }
    (probs, labels, groups)
}

/// The floor-size group of a floor of `k` rooms.
fn size_group(k: usize) -> &'static str {
    match k {
        0..=30 => "<= 30 rooms",
        31..=45 => "31-45 rooms",
        _ => "> 45 rooms",
    }
}

/// [`FloorSizeCoverage`] of `method` at `alpha` on pooled calibration and test floors, against
/// the agent's calibration `pooled` (of the same pairs).
fn floor_size_coverage(
    method: Method,
    pooled: &Calibration,
    alpha: f64,
    cal: &[FloorRows],
    test: &[FloorRows],
    seed: u64,
) -> Result<FloorSizeCoverage, ConformalError> {
    use agent::conformal::{MondrianCalibration, MondrianConfig};
    let (cp, cl, cg) = group_rows(cal);
    let (tp, tl, tg) = group_rows(test);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let marginal = pooled.predictor(alpha)?;
    let mondrian =
        MondrianCalibration::fit(method, &cp, &cl, &cg, MondrianConfig::default(), &mut rng)?
            .predictor(alpha)?;
    let mut sums: BTreeMap<&str, (usize, usize, usize, usize)> = BTreeMap::new();
    for g in &cg {
        sums.entry(g).or_default().0 += 1;
    }
    let (mut hit_m, mut hit_g) = (0usize, 0usize);
    for ((p, &l), g) in tp.iter().zip(&tl).zip(&tg) {
        let a = marginal.predict(p, &mut rng)?.contains(l);
        let b = mondrian
            .predict(p, &vec![*g; p.len()], &mut rng)?
            .contains(l);
        let e = sums.entry(g).or_default();
        e.1 += 1;
        e.2 += usize::from(a);
        e.3 += usize::from(b);
        hit_m += usize::from(a);
        hit_g += usize::from(b);
    }
    let n = tl.len().max(1) as f64;
    let share = |x: usize, of: usize| {
        if of == 0 {
            f64::NAN
        } else {
            x as f64 / of as f64
        }
    };
    Ok(FloorSizeCoverage {
        marginal_coverage: hit_m as f64 / n,
        mondrian_coverage: hit_g as f64 / n,
        groups: sums
            .into_iter()
            .map(|(g, (nc, nt, a, b))| {
                (
                    g.to_string(),
                    FloorSizeGroup {
                        calibration_pairs: nc,
                        test_pairs: nt,
                        marginal_coverage: share(a, nt),
                        mondrian_coverage: share(b, nt),
                    },
                )
            })
            .collect(),
    })
}

/// One floor's rows of one setting: probabilities, intended rooms and their type codes, what
/// each description holds, and each row's setting.
#[derive(Debug, Default)]
struct FloorRows {
    probs: Vec<Vec<f64>>,
    labels: Vec<usize>,
    types: Vec<String>,
    details: Vec<DescriptionDetail>,
    settings: Vec<Setting>,
}

/// One floor's rows of `setting`, or of every setting (in record order) for `None`.
fn floor_rows(rec: &FloorRecord, setting: Option<Setting>) -> FloorRows {
    let mut out = FloorRows::default();
    for row in rec
        .rows
        .iter()
        .filter(|r| setting.is_none_or(|s| r.setting == s))
    {
        out.probs.push(row.probs_f64());
        out.labels.push(row.room);
        out.details.push(DescriptionDetail::of(&row.description));
        out.settings.push(row.setting);
        out.types.push(
            rec.labels
                .get(row.room)
                .cloned()
                .unwrap_or_else(|| "unknown".into()),
        );
    }
    out
}

/// The rows of many floors, in order, as one list.
fn flatten(floors: &[FloorRows]) -> (Vec<&[f64]>, Vec<usize>) {
    let probs = floors
        .iter()
        .flat_map(|f| f.probs.iter().map(Vec::as_slice))
        .collect();
    let labels = floors
        .iter()
        .flat_map(|f| f.labels.iter().copied())
        .collect();
    (probs, labels)
}

/// Mean, sample standard deviation, min and max of a non-empty list.
fn spread(xs: &[f64]) -> (f64, f64, f64, f64) {
    let n = xs.len() as f64;
    let mean = xs.iter().sum::<f64>() / n;
    let sd = if xs.len() > 1 {
        (xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
    } else {
        0.0
    };
    let min = xs.iter().copied().fold(f64::INFINITY, f64::min);
    let max = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    (mean, sd, min, max)
}

/// Coverage over `repeats` random re-splits of `floors` into `n_cal` calibration floors and
/// the rest as test floors. Every shuffle, fit and randomised draw comes from `rng`, in order.
/// A re-split whose calibration or test half has no pair is skipped; `None` when none is left.
fn floor_resplits(
    method: Method,
    alpha: f64,
    floors: &[FloorRows],
    n_cal: usize,
    repeats: usize,
    rng: &mut ChaCha8Rng,
) -> Result<Option<FloorResplits>, ConformalError> {
    if repeats == 0 || n_cal == 0 || n_cal >= floors.len() {
        return Ok(None);
    }
    let mut idx: Vec<usize> = (0..floors.len()).collect();
    let mut per_split = Vec::with_capacity(repeats);
    let mut errors = Vec::with_capacity(repeats);
    // A deterministic method draws nothing from `rng` (the shuffles are the same either way):
    // its pairs are scored and ranked once, and each re-split costs a selection and a binary
    // search per pair.
    let (all_probs, all_labels) = flatten(floors);
    let prepared = PreparedPairs::new(method, &all_probs, &all_labels)?;
    let mut first = Vec::with_capacity(floors.len());
    let mut next = 0;
    for f in floors {
        first.push(next);
        next += f.labels.len();
    }
    let pairs_of = |fs: &[usize]| -> Vec<usize> {
        fs.iter()
            .flat_map(|&f| first[f]..first[f] + floors[f].labels.len())
            .collect()
    };
    for _ in 0..repeats {
        idx.shuffle(rng);
        let (cal, test) = idx.split_at(n_cal);
        if let Some(p) = &prepared {
            let (cal_pairs, test_pairs) = (pairs_of(cal), pairs_of(test));
            if cal_pairs.is_empty() || test_pairs.is_empty() {
                continue;
            }
            let m = p.metrics(&cal_pairs, &test_pairs, alpha)?;
            per_split.push(m.coverage());
            errors.push(m.unassisted_error_rate);
            continue;
        }
        let cal_probs: Vec<&[f64]> = cal
            .iter()
            .flat_map(|&f| floors[f].probs.iter().map(Vec::as_slice))
            .collect();
        let cal_labels: Vec<usize> = cal
            .iter()
            .flat_map(|&f| floors[f].labels.iter().copied())
            .collect();
        let n_test: usize = test.iter().map(|&f| floors[f].labels.len()).sum();
        if cal_probs.is_empty() || n_test == 0 {
            continue;
        }
        let predictor = Calibration::fit(method, &cal_probs, &cal_labels, rng)?.predictor(alpha)?;
        let (mut covered, mut wrong_alone) = (0usize, 0usize);
        for &f in test {
            for (p, &label) in floors[f].probs.iter().zip(&floors[f].labels) {
                let set = predictor.predict(p, rng)?;
                covered += usize::from(set.contains(label));
                wrong_alone += usize::from(set.len() == 1 && !set.contains(label));
            }
        }
        per_split.push(covered as f64 / n_test as f64);
        errors.push(wrong_alone as f64 / n_test as f64);
    }
    if per_split.is_empty() {
        return Ok(None);
    }
    let (mean, sd, min, max) = spread(&per_split);
    let (unassisted_error_mean, _, _, unassisted_error_max) = spread(&errors);
    Ok(Some(FloorResplits {
        repeats: per_split.len(),
        calibration_floors: n_cal,
        test_floors: floors.len() - n_cal,
        mean,
        sd,
        min,
        max,
        unassisted_error_mean,
        unassisted_error_max,
    }))
}

/// The coverage diagnostics at `alpha`: every conformal method's coverage with the pooled
/// calibration against re-splits of the floors and of the pairs (methods in parallel, each from
/// its own seeded RNG), and the episodes' method per setting (the sets of the per-method
/// results, drawn from the same seeded RNG). A pure function of the sorted records, the
/// calibration and the seed.
pub(crate) fn diagnostics(
    config: &ExperimentConfig,
    calibration: &CalibrationFile,
    cal: &[&FloorRecord],
    test: &[&FloorRecord],
    average: &BTreeMap<String, MethodResult>,
    alpha: f64,
) -> Result<Diagnostics, ExperimentError> {
    use rayon::prelude::*;

    let repeats = config.conformal.resplits;
    // Calibration floors, then test floors, each in key order, every setting's rows.
    let n_cal_floors = cal.len();
    let pooled: Vec<FloorRows> = cal
        .iter()
        .chain(test)
        .map(|r| floor_rows(r, None))
        .collect();
    let (cal_floors, _) = pooled.split_at(n_cal_floors);
    let (cal_probs, _) = flatten(cal_floors);
    let n_cal_pairs = cal_probs.len();
    let contenders = config.conformal.contenders();
    // Per method calibrated by detail: its re-splits, per setting, beside its pooled method's
    // on the same re-splits.
    let per_setting_resplits: std::sync::Mutex<BTreeMap<String, BTreeMap<String, DetailResplits>>> =
        std::sync::Mutex::default();
    let coverage = contenders
        .par_iter()
        .map(
            |&(contender, method)| -> Result<(String, MethodCoverage), ExperimentError> {
                let name = contender.name();
                // The fixed split's figures are the per-method results' (average over the
                // settings, with the same pooled calibration and the same draws).
                let fixed = average.get(name).ok_or_else(|| {
                    ExperimentError::Mismatch(format!("no average result for {name}"))
                })?;
                let mut rng = ChaCha8Rng::seed_from_u64(seed_for_group(
                    config.seed,
                    "floor-resplits",
                    name,
                    POOLED,
                ));
                let (floor_resplits, pair_resplits) = if contender.by_detail() {
                    let found = detail_resplits(
                        config,
                        method,
                        alpha,
                        &pooled,
                        n_cal_floors,
                        repeats,
                        &mut rng,
                    )?;
                    let overall = found.map(|(overall, by_setting)| {
                        if let Ok(mut m) = per_setting_resplits.lock() {
                            m.insert(name.to_string(), by_setting);
                        }
                        overall
                    });
                    // Re-splits of the pairs ignoring floors have no floors to cut into folds.
                    (overall, None)
                } else {
                    (
                        floor_resplits(method, alpha, &pooled, n_cal_floors, repeats, &mut rng)?,
                        pair_resplits(config, method, alpha, &pooled, n_cal_pairs)?,
                    )
                };
                Ok((
                    name.to_string(),
                    MethodCoverage {
                        calibration_pairs: n_cal_pairs,
                        test_pairs: fixed.n,
                        fixed_coverage: fixed.coverage,
                        floor_resplits,
                        pair_resplits,
                    },
                ))
            },
        )
        .collect::<Result<BTreeMap<_, _>, _>>()?;
    let mut per_setting_resplits = per_setting_resplits.into_inner().unwrap_or_default();
    let mut by_detail = BTreeMap::new();
    for &(contender, method) in contenders.iter().filter(|(c, _)| c.by_detail()) {
        let mut d = detail_diagnostics(config, calibration, contender, method, test, alpha)?;
        if let Some(mut by_setting) = per_setting_resplits.remove(contender.name()) {
            for (setting, stat) in d.settings.iter_mut() {
                stat.resplits = by_setting.remove(setting);
            }
        }
        by_detail.insert(contender.name().to_string(), d);
    }

    let method = config.diagnosed_method();
    let name = method.name();
    let predictor = calibration.calibration(method)?.predictor(alpha)?;
    let mut settings = BTreeMap::new();
    for &setting in &config.settings {
        let test_floors: Vec<FloorRows> =
            test.iter().map(|r| floor_rows(r, Some(setting))).collect();
        let (test_probs, test_labels) = flatten(&test_floors);
        let test_types: Vec<&str> = test_floors
            .iter()
            .flat_map(|f| f.types.iter().map(String::as_str))
            .collect();
        // The fixed split: the same sets as the per-method results (one draw per test row, in
        // order, from the sweep's RNG).
        let mut rng = rng_for(config.seed, "sweep", name, setting);
        let sets = predictor.predict_all(&test_probs, &mut rng)?;
        let fixed = SetMetrics::from_sets(&sets, &test_labels)?;
        // What a calibration on this setting alone would give (not the agent's).
        let own = calibration
            .setting_calibration(setting, method)?
            .predictor(alpha)?;
        let mut rng = rng_for(config.seed, "sweep", name, setting);
        let own_sets = own.predict_all(&test_probs, &mut rng)?;
        let own_coverage = SetMetrics::from_sets(&own_sets, &test_labels)?.coverage();
        let by_room_type = coverage_by_group(&sets, &test_labels, &test_types)?
            .into_iter()
            .map(|(t, g)| {
                (
                    t.to_string(),
                    GroupStat {
                        n: g.n,
                        coverage: g.coverage,
                        avg_set_size: g.avg_set_size,
                    },
                )
            })
            .collect();
        let by_set_size =
            coverage_by_set_size(&sets, &test_labels, &SizeBucket::default_buckets())?
                .into_iter()
                .map(|s| SizeStat {
                    min_size: s.bucket.min,
                    max_size: s.bucket.max,
                    n: s.n,
                    coverage: s.coverage,
                })
                .collect();
        settings.insert(
            setting.name().to_string(),
            SettingDiagnostics {
                test_pairs: test_probs.len(),
                fixed_coverage: fixed.coverage(),
                own_calibration_coverage: own_coverage,
                by_room_type,
                by_set_size,
            },
        );
    }
    let (cal_floors, test_floors) = pooled.split_at(n_cal_floors);
    let mut by_floor_size = BTreeMap::new();
    // The episodes' method, and LAC when the run calibrated it.
    for m in [method, Method::Lac] {
        // A method that decides when to ask has no per-group sets to calibrate.
        if m.offers_a_set() {
            continue;
        }
        let Ok(pooled) = calibration.calibration(m) else {
            continue;
        };
        let seed = seed_for_group(config.seed, "floor-size", m.name(), POOLED);
        by_floor_size.insert(
            m.name().to_string(),
            floor_size_coverage(m, &pooled, alpha, cal_floors, test_floors, seed)?,
        );
    }
    Ok(Diagnostics {
        method: name.to_string(),
        alpha,
        resplits: repeats,
        coverage,
        settings,
        by_floor_size,
        by_detail,
    })
}

/// The spread of a non-empty list.
fn spread_of(xs: &[f64]) -> Spread {
    let (mean, sd, min, max) = spread(xs);
    Spread { mean, sd, min, max }
}

/// The figures of a rule by detail over floor re-splits: its overall coverage, and per setting
/// its figures beside its pooled rule's.
type DetailResplitFigures = (FloorResplits, BTreeMap<String, DetailResplits>);

/// Coverage and unassisted error of `method` calibrated by detail against the same method
/// pooled, over `repeats` random re-splits of `floors` into `n_cal` calibration floors and the
/// rest: on each re-split the grouping is chosen again on its calibration floors alone, and
/// both calibrations are made of those floors' pairs. Every shuffle comes from `rng`, in order;
/// the re-splits are then evaluated in parallel. The overall coverage of the rule by detail,
/// and per setting both rules' figures; `None` when re-splits are disabled, a part would be
/// empty, or the method is randomised (its draws depend on the split).
fn detail_resplits(
    config: &ExperimentConfig,
    method: Method,
    alpha: f64,
    floors: &[FloorRows],
    n_cal: usize,
    repeats: usize,
    rng: &mut ChaCha8Rng,
) -> Result<Option<DetailResplitFigures>, ExperimentError> {
    use rayon::prelude::*;

    if repeats == 0 || n_cal == 0 || n_cal >= floors.len() {
        return Ok(None);
    }
    let (all_probs, all_labels) = flatten(floors);
    let Some(prepared) = PreparedPairs::new(method, &all_probs, &all_labels)? else {
        return Ok(None);
    };
    let details: Vec<DescriptionDetail> = floors
        .iter()
        .flat_map(|f| f.details.iter().copied())
        .collect();
    let settings: Vec<Setting> = floors
        .iter()
        .flat_map(|f| f.settings.iter().copied())
        .collect();
    let floor_of: Vec<usize> = floors
        .iter()
        .enumerate()
        .flat_map(|(i, f)| std::iter::repeat_n(i, f.labels.len()))
        .collect();
    let mut first = Vec::with_capacity(floors.len());
    let mut next = 0;
    for f in floors {
        first.push(next);
        next += f.labels.len();
    }
    let pairs_of = |fs: &[usize]| -> Vec<usize> {
        fs.iter()
            .flat_map(|&f| first[f]..first[f] + floors[f].labels.len())
            .collect()
    };
    let mut idx: Vec<usize> = (0..floors.len()).collect();
    let splits: Vec<Vec<usize>> = (0..repeats)
        .map(|_| {
            idx.shuffle(rng);
            idx.clone()
        })
        .collect();
    let min_group = config.conformal.by_detail_min_group;
    let mut kinds: Vec<Setting> = settings.clone();
    kinds.sort();
    kinds.dedup();
    // Per re-split: overall (coverage, unassisted error) by detail, and per setting the pooled
    // and by-detail metrics.
    type SplitFigures = (SetMetrics, Vec<(SetMetrics, SetMetrics)>);
    let per_split: Vec<Option<SplitFigures>> = splits
        .par_iter()
        .map(|order| -> Result<Option<SplitFigures>, ExperimentError> {
            let (cal, test) = order.split_at(n_cal);
            let (cal_pairs, test_pairs) = (pairs_of(cal), pairs_of(test));
            if cal_pairs.is_empty() || test_pairs.is_empty() {
                return Ok(None);
            }
            let pick_details: Vec<DescriptionDetail> =
                cal_pairs.iter().map(|&i| details[i]).collect();
            let pick_scores: Vec<f64> = cal_pairs.iter().map(|&i| prepared.scores()[i]).collect();
            let pick_floors: Vec<usize> = cal_pairs.iter().map(|&i| floor_of[i]).collect();
            let choice = choose_grouping(config, &pick_details, &pick_scores, &pick_floors, alpha)?;
            let groups: Vec<usize> = details
                .iter()
                .map(|d| choice.grouping.group_of_detail(d))
                .collect();
            let overall =
                prepared.group_metrics(&cal_pairs, &test_pairs, &groups, alpha, min_group)?;
            let mut by_setting = Vec::with_capacity(kinds.len());
            for s in &kinds {
                let part: Vec<usize> = test_pairs
                    .iter()
                    .copied()
                    .filter(|&i| settings[i] == *s)
                    .collect();
                if part.is_empty() {
                    return Ok(None);
                }
                let pooled = prepared.metrics(&cal_pairs, &part, alpha)?;
                let grouped =
                    prepared.group_metrics(&cal_pairs, &part, &groups, alpha, min_group)?;
                by_setting.push((pooled, grouped));
            }
            Ok(Some((overall, by_setting)))
        })
        .collect::<Result<_, _>>()?;
    let done: Vec<SplitFigures> = per_split.into_iter().flatten().collect();
    if done.is_empty() {
        return Ok(None);
    }
    let column = |f: &dyn Fn(&SplitFigures) -> f64| -> Vec<f64> { done.iter().map(f).collect() };
    let coverage = column(&|x| x.0.coverage());
    let errors = column(&|x| x.0.unassisted_error_rate);
    let (mean, sd, min, max) = spread(&coverage);
    let (unassisted_error_mean, _, _, unassisted_error_max) = spread(&errors);
    let overall = FloorResplits {
        repeats: done.len(),
        calibration_floors: n_cal,
        test_floors: floors.len() - n_cal,
        mean,
        sd,
        min,
        max,
        unassisted_error_mean,
        unassisted_error_max,
    };
    let mut by_setting = BTreeMap::new();
    for (k, s) in kinds.iter().enumerate() {
        by_setting.insert(
            s.name().to_string(),
            DetailResplits {
                repeats: done.len(),
                pooled_coverage: spread_of(&column(&|x| x.1[k].0.coverage())),
                coverage: spread_of(&column(&|x| x.1[k].1.coverage())),
                pooled_unassisted_error: spread_of(&column(&|x| x.1[k].0.unassisted_error_rate)),
                unassisted_error: spread_of(&column(&|x| x.1[k].1.unassisted_error_rate)),
            },
        );
    }
    Ok(Some((overall, by_setting)))
}

/// `contender` (calibrated by detail, of `method`) against `method` pooled on the fixed split:
/// its groups (calibration pairs, q_hat, and the coverage and unassisted error of each group's
/// test pairs under both calibrations), the counts it chose among, and per setting both rules'
/// coverage and unassisted error (the per-method results' sets: the same draws).
fn detail_diagnostics(
    config: &ExperimentConfig,
    calibration: &CalibrationFile,
    contender: Contender,
    method: Method,
    test: &[&FloorRecord],
    alpha: f64,
) -> Result<DetailDiagnostics, ExperimentError> {
    let by = CalibratedRule::of(config, calibration, contender)?
        .ok_or_else(|| ExperimentError::Config(format!("{contender} is not a conformal method")))?;
    let CalibratedRule::ByDetail {
        grouping,
        calibration: by_groups,
    } = &by
    else {
        return Err(ExperimentError::Config(format!(
            "{contender} is not calibrated by detail"
        )));
    };
    let pooled_contender = contender.pooled();
    let pooled = CalibratedRule::Pooled(calibration.calibration(method)?);
    let record = calibration.by_detail.get(contender.name());
    let predictor = by_groups.predictor(alpha)?;
    let sizes = by_groups.group_sizes();
    // Per group: test pairs by setting, and (covered, wrong alone) under each calibration.
    let n_groups = grouping.len();
    let mut counts: Vec<BTreeMap<String, usize>> = vec![BTreeMap::new(); n_groups];
    let mut tallies = vec![[0usize; 4]; n_groups];
    let mut settings = BTreeMap::new();
    for &setting in &config.settings {
        let rows: Vec<FloorRows> = test.iter().map(|r| floor_rows(r, Some(setting))).collect();
        let (probs, labels) = flatten(&rows);
        let details: Vec<DescriptionDetail> = rows
            .iter()
            .flat_map(|f| f.details.iter().copied())
            .collect();
        let mut rng = rng_for(config.seed, "sweep", pooled_contender.name(), setting);
        let pooled_sets = pooled.sets(&probs, &details, alpha, &mut rng)?;
        let mut rng = rng_for(config.seed, "sweep", contender.name(), setting);
        let by_sets = by.sets(&probs, &details, alpha, &mut rng)?;
        let pm = SetMetrics::from_sets(&pooled_sets, &labels)?;
        let bm = SetMetrics::from_sets(&by_sets, &labels)?;
        for (i, d) in details.iter().enumerate() {
            let g = grouping.group_of_detail(d);
            *counts[g].entry(setting.name().to_string()).or_default() += 1;
            let alone_wrong = |s: &agent::conformal::PredictionSet| {
                usize::from(s.len() == 1 && !s.contains(labels[i]))
            };
            tallies[g][0] += usize::from(pooled_sets[i].contains(labels[i]));
            tallies[g][1] += usize::from(by_sets[i].contains(labels[i]));
            tallies[g][2] += alone_wrong(&pooled_sets[i]);
            tallies[g][3] += alone_wrong(&by_sets[i]);
        }
        settings.insert(
            setting.name().to_string(),
            DetailSettingStat {
                test_pairs: labels.len(),
                pooled_coverage: pm.coverage(),
                coverage: bm.coverage(),
                pooled_unassisted_error: pm.unassisted_error_rate,
                unassisted_error: bm.unassisted_error_rate,
                resplits: None,
            },
        );
    }
    let groups = (0..n_groups)
        .map(|g| {
            let n: usize = counts[g].values().sum();
            let share = |x: usize| {
                if n == 0 {
                    f64::NAN
                } else {
                    x as f64 / n as f64
                }
            };
            let qhat = (!predictor.uses_fallback(&g))
                .then(|| predictor.for_group(&g).quantile().qhat)
                .filter(|q| q.is_finite());
            DetailGroupStat {
                label: grouping.label(g),
                calibration_pairs: sizes.get(&g).copied().unwrap_or(0),
                qhat,
                test_pairs: counts[g].clone(),
                pooled_coverage: share(tallies[g][0]),
                coverage: share(tallies[g][1]),
                pooled_unassisted_error: share(tallies[g][2]),
                unassisted_error: share(tallies[g][3]),
            }
        })
        .collect();
    let candidates = record
        .map(|r| {
            r.candidates
                .iter()
                .map(|(g, loss)| DetailCandidate {
                    measure: g.measure().name().to_string(),
                    groups: (0..g.len()).map(|i| g.label(i)).collect(),
                    cv_loss: *loss,
                })
                .collect()
        })
        .unwrap_or_default();
    Ok(DetailDiagnostics {
        pooled: pooled_contender.name().to_string(),
        measure: grouping.measure().name().to_string(),
        groups,
        candidates,
        settings,
    })
}

/// Coverage over re-splits of the pooled pairs, `n_cal` calibration pairs each (`None` when
/// re-splits are disabled or a part would be empty).
fn pair_resplits(
    config: &ExperimentConfig,
    method: Method,
    alpha: f64,
    pooled: &[FloorRows],
    n_cal: usize,
) -> Result<Option<PairResplits>, ExperimentError> {
    let (probs, labels) = flatten(pooled);
    let repeats = config.conformal.resplits;
    if repeats == 0 || n_cal == 0 || n_cal >= probs.len() {
        return Ok(None);
    }
    let split = coverage_over_splits(
        method,
        &probs,
        &labels,
        SplitConfig {
            n_calib: n_cal,
            repeats,
            alpha,
            seed: seed_for_group(config.seed, "pair-resplits", method.name(), POOLED),
        },
    )?;
    Ok(Some(PairResplits {
        repeats: split.repeats,
        n_calib: split.n_calib,
        n_test: split.n_test,
        mean: split.mean,
        variance: split.variance,
        sd: split.variance.sqrt(),
        min: split.min,
        max: split.max,
        expected_variance: split.expected_variance,
        expected_sd: split.expected_variance.sqrt(),
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `count` floors of 4 rooms, one row per room, the intended room the most likely.
    fn floors(count: usize) -> Vec<FloorRows> {
        (0..count)
            .map(|f| {
                let mut out = FloorRows::default();
                for room in 0..4 {
                    let top = 0.4 + 0.05 * ((f + room) % 7) as f64;
                    let rest = (1.0 - top) / 3.0;
                    let p: Vec<f64> = (0..4).map(|j| if j == room { top } else { rest }).collect();
                    out.probs.push(p);
                    out.labels.push(room);
                    out.types.push("b".into());
                }
                out
            })
            .collect()
    }

    #[test]
    fn floor_resplits_are_seeded_and_can_be_disabled() {
        let fl = floors(10);
        let run = |seed: u64, repeats: usize| {
            let mut rng = rng_for(seed, "floor-resplits", "lac", Setting::Brief);
            floor_resplits(Method::Lac, 0.1, &fl, 5, repeats, &mut rng).unwrap()
        };
        let a = run(0, 30).unwrap();
        assert_eq!(Some(&a), run(0, 30).as_ref());
        assert_eq!((a.repeats, a.calibration_floors, a.test_floors), (30, 5, 5));
        assert!(a.min <= a.mean && a.mean <= a.max && a.sd >= 0.0, "{a:?}");
        assert!(run(0, 0).is_none());
        let mut rng = rng_for(0, "floor-resplits", "lac", Setting::Brief);
        assert!(
            floor_resplits(Method::Lac, 0.1, &fl, 10, 5, &mut rng)
                .unwrap()
                .is_none()
        );
        assert_eq!(spread(&[1.0, 3.0]), (2.0, 2f64.sqrt(), 1.0, 3.0));
    }
}
