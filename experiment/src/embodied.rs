//! The embodied curves: the paper's Fig. 3 with the person and the chair in the loop.
//!
//! Every test floor's sweep ([`benchmark::episode::sweep`]) tallies, for every rule, point and
//! setting, the episodes of its instructions: the first set (by the one accounting of sets, so
//! the x axes are the recognition curves' help rate and normalized set size) and what the
//! dialogue and the drive made of it. The merge adds the floors' tallies in floor order, and
//! `embodied_curves.csv` holds one row per method, setting and alpha: the columns of
//! `curves.csv`, then the embodied ones. The setting `average` is the mean over the settings,
//! as in `curves.csv`.

use std::collections::BTreeMap;
use std::path::Path;

use benchmark::describe::Setting;
use benchmark::episode::sweep::EmbodiedTally;

use crate::ExperimentError;
use crate::config::ExperimentConfig;
use crate::contender::Contender;
use agent::dialogue::Strategy;

use crate::journal::{SweepRecord, write_atomic};
use crate::report::{AVERAGE, CurveRow, EmbodiedResults, EmbodiedRow};

/// The header line of `embodied_curves.csv` (without its newline): the columns of `curves.csv`
/// for the first sets, then the embodied ones.
pub const HEADER: &str = "method,setting,alpha,success,help_rate,avg_set_size,normalized_set_size,coverage,empty_rate,\
     unassisted_error,recognition_success,task_success,collision_free_task_success,spl,\
     questions_per_instruction,options_per_instruction,words_per_instruction,max_options_read,\
     recognition_when_covered,error_rate";

/// A point of a rule, merged over the floors: its alpha and its tallies by setting.
type MergedPoint = (Option<f64>, BTreeMap<Setting, EmbodiedTally>);

/// The floors' sweeps, merged: the curves (per setting, then the average over the settings)
/// and the summary for `results.json`. `records` must be sorted by floor.
pub fn embodied_curves(
    config: &ExperimentConfig,
    records: &[SweepRecord],
) -> Result<(Vec<EmbodiedRow>, EmbodiedResults), ExperimentError> {
    let mut results = EmbodiedResults::default();
    // Per rule, in the rules' order: its method and, per point, its alpha and tallies.
    let mut merged: Vec<(Contender, Option<Strategy>, Vec<MergedPoint>)> = Vec::new();
    for rec in records {
        if let Some(e) = &rec.error {
            results
                .failed_floors
                .insert(rec.floor.to_string(), e.clone());
            continue;
        }
        results.floors += 1;
        results.work.add(&rec.work);
        if merged.is_empty() {
            merged = rec
                .rules
                .iter()
                .map(|r| {
                    let method = Contender::from_name(&r.method).ok_or_else(|| {
                        ExperimentError::Mismatch(format!(
                            "sweep record of {} names an unknown method {:?} (expected one of {})",
                            rec.floor,
                            r.method,
                            Contender::names(Contender::ALL.iter().copied())
                        ))
                    })?;
                    let points = r
                        .points
                        .iter()
                        .map(|p| (p.alpha, BTreeMap::new()))
                        .collect();
                    Ok((method, r.strategy, points))
                })
                .collect::<Result<_, ExperimentError>>()?;
        }
        let same_shape = rec.rules.len() == merged.len()
            && rec
                .rules
                .iter()
                .zip(&merged)
                .all(|(r, (m, strategy, pts))| {
                    r.method == m.name()
                        && r.strategy == *strategy
                        && r.points.len() == pts.len()
                        && r.points
                            .iter()
                            .zip(pts)
                            .all(|(p, (a, _))| p.alpha.map(f64::to_bits) == a.map(f64::to_bits))
                });
        if !same_shape {
            return Err(ExperimentError::Mismatch(format!(
                "sweep record of {} has other rules or points than the first floor's",
                rec.floor
            )));
        }
        for (r, (_, _, pts)) in rec.rules.iter().zip(merged.iter_mut()) {
            for (p, (_, tallies)) in r.points.iter().zip(pts.iter_mut()) {
                for (setting, t) in &p.settings {
                    tallies.entry(*setting).or_default().merge(t);
                }
            }
        }
    }
    let mut rows = Vec::new();
    let mut average = Vec::new();
    for (method, strategy, pts) in &merged {
        for (alpha, tallies) in pts {
            let mut per_setting = Vec::new();
            for setting in &config.settings {
                let Some(t) = tallies.get(setting).filter(|t| t.n > 0) else {
                    continue;
                };
                per_setting.push(EmbodiedRow::of(*method, setting.name(), *alpha, t)?);
            }
            if per_setting.len() != config.settings.len() || per_setting.is_empty() {
                rows.extend(per_setting);
                continue;
            }
            let mean = mean_row(*method, *alpha, &per_setting);
            match strategy {
                // A comparison of strategies stays out of the curves.
                Some(s) => {
                    results.strategies.insert(s.name().to_string(), mean);
                }
                None => {
                    rows.extend(per_setting);
                    average.push(mean);
                }
            }
        }
    }
    let alpha = config.episodes.alpha;
    for row in &average {
        let at = row.first.alpha.is_none_or(|a| (a - alpha).abs() < 1e-9);
        if at {
            results
                .at_alpha
                .entry(row.first.method.name().to_string())
                .or_insert_with(|| row.clone());
        }
        let best = |map: &mut BTreeMap<String, Option<f64>>, ok: bool| {
            let e = map
                .entry(row.first.method.name().to_string())
                .or_insert(None);
            if ok {
                *e = Some(e.map_or(row.task_success, |x| x.max(row.task_success)));
            }
        };
        best(
            &mut results.task_success_at_help_rate_0_15,
            row.first.help_rate <= 0.15,
        );
        best(
            &mut results.task_success_at_normalized_size_0_13,
            row.first.normalized_set_size <= 0.13,
        );
    }
    if let Some(row) = results.at_alpha.get(Contender::LacPlus1.name()) {
        results
            .strategies
            .insert(config.dialogue.strategy.name().to_string(), row.clone());
    }
    rows.extend(average);
    Ok((rows, results))
}

/// The mean over the settings' rows of one method and alpha.
fn mean_row(method: Contender, alpha: Option<f64>, rows: &[EmbodiedRow]) -> EmbodiedRow {
    let n = rows.len() as f64;
    let mean = |f: fn(&EmbodiedRow) -> f64| rows.iter().map(f).sum::<f64>() / n;
    EmbodiedRow {
        first: CurveRow {
            method,
            setting: AVERAGE.into(),
            alpha,
            success: mean(|r| r.first.success),
            help_rate: mean(|r| r.first.help_rate),
            avg_set_size: mean(|r| r.first.avg_set_size),
            normalized_set_size: mean(|r| r.first.normalized_set_size),
            coverage: mean(|r| r.first.coverage),
            empty_rate: mean(|r| r.first.empty_rate),
            unassisted_error: mean(|r| r.first.unassisted_error),
        },
        recognition_success: mean(|r| r.recognition_success),
        task_success: mean(|r| r.task_success),
        collision_free_task_success: mean(|r| r.collision_free_task_success),
        spl: mean(|r| r.spl),
        questions_per_instruction: mean(|r| r.questions_per_instruction),
        options_per_instruction: mean(|r| r.options_per_instruction),
        words_per_instruction: mean(|r| r.words_per_instruction),
        max_options_read: rows.iter().map(|r| r.max_options_read).max().unwrap_or(0),
        recognition_when_covered: {
            let v: Vec<f64> = rows
                .iter()
                .filter_map(|r| r.recognition_when_covered)
                .collect();
            (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
        },
        error_rate: mean(|r| r.error_rate),
    }
}

/// The CSV text of `rows` (header included), numbers in Rust's shortest round-trip form.
pub fn to_csv(rows: &[EmbodiedRow]) -> String {
    let mut out = String::with_capacity(160 * (rows.len() + 1));
    out.push_str(HEADER);
    out.push('\n');
    for r in rows {
        let f = &r.first;
        let alpha = f.alpha.map(|a| a.to_string()).unwrap_or_default();
        out.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
            f.method,
            f.setting,
            alpha,
            f.success,
            f.help_rate,
            f.avg_set_size,
            f.normalized_set_size,
            f.coverage,
            f.empty_rate,
            f.unassisted_error,
            r.recognition_success,
            r.task_success,
            r.collision_free_task_success,
            r.spl,
            r.questions_per_instruction,
            r.options_per_instruction,
            r.words_per_instruction,
            r.max_options_read,
            r.recognition_when_covered
                .map(|x| x.to_string())
                .unwrap_or_default(),
            r.error_rate
        ));
    }
    out
}

/// Writes `embodied_curves.csv` atomically.
pub fn write_csv(path: &Path, rows: &[EmbodiedRow]) -> Result<(), ExperimentError> {
    write_atomic(path, to_csv(rows).as_bytes())
}

/// No Help's task success (average), the base of the bound task success <= it + help rate.
pub fn no_help_task_success(rows: &[EmbodiedRow]) -> Option<f64> {
    rows.iter()
        .find(|r| r.first.setting == AVERAGE && r.first.method == Contender::NoHelp)
        .map(|r| r.task_success)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::journal::{FloorKey, SweepPointRecord, SweepRuleRecord};
    use benchmark::episode::sweep::SweepWork;

    fn tally(n: usize, task: usize, spl: f64) -> EmbodiedTally {
        EmbodiedTally {
            n,
            covered: n,
            helps: n / 2,
            size_sum: 2 * n,
            normalized_sum: 0.1 * n as f64,
            recognized: task,
            task_successes: task,
            collision_free_successes: task / 2,
            spl_sum: spl,
            questions: n / 2,
            ..EmbodiedTally::default()
        }
    }

    fn record(scan: &str, n: usize, task: usize) -> SweepRecord {
        let point = |alpha| SweepPointRecord {
            alpha,
            settings: [Setting::Detailed, Setting::Brief, Setting::Ambiguous]
                .into_iter()
                .map(|s| (s, tally(n, task, 0.5 * task as f64)))
                .collect(),
        };
        SweepRecord {
            floor: FloorKey {
                scan: scan.into(),
                level: 0,
            },
            rules: vec![
                SweepRuleRecord {
                    method: "lac-plus1".into(),
                    strategy: None,
                    points: vec![point(Some(0.1)), point(Some(0.2))],
                },
                SweepRuleRecord {
                    method: Contender::NoHelp.name().into(),
                    strategy: None,
                    points: vec![point(None)],
                },
            ],
            work: SweepWork::default(),
            error: None,
        }
    }

    #[test]
    fn floors_add_up_and_the_average_is_the_mean_of_the_settings() {
        let config = ExperimentConfig::default();
        let records = vec![record("a", 10, 4), record("b", 30, 24)];
        let (rows, results) = embodied_curves(&config, &records).unwrap();
        // 3 points, each per setting and averaged.
        assert_eq!(rows.len(), 3 * (config.settings.len() + 1));
        let avg = rows
            .iter()
            .find(|r| r.first.setting == AVERAGE && r.first.alpha == Some(0.1))
            .unwrap();
        // The mean of three equal settings, up to rounding.
        let close = |a: f64, b: f64| assert!((a - b).abs() < 1e-12, "{a} against {b}");
        close(avg.task_success, 28.0 / 40.0);
        close(avg.spl, 14.0 / 40.0);
        close(avg.first.help_rate, 20.0 / 40.0);
        close(avg.questions_per_instruction, 20.0 / 40.0);
        assert_eq!(results.floors, 2);
        assert_eq!(results.at_alpha["lac-plus1"].first.alpha, Some(0.1));
        close(no_help_task_success(&rows).unwrap(), 0.7);
        let csv = to_csv(&rows);
        assert!(csv.starts_with(HEADER), "{csv}");
        assert_eq!(csv.lines().count(), rows.len() + 1);
        assert!(
            csv.lines()
                .all(|l| l.split(',').count() == HEADER.split(',').count())
        );
    }

    #[test]
    fn a_failed_floor_is_reported_and_a_mismatched_one_refused() {
        let config = ExperimentConfig::default();
        let mut failed = record("b", 30, 24);
        failed.rules.clear();
        failed.error = Some("no free cell to start from".into());
        let (rows, results) = embodied_curves(&config, &[record("a", 10, 4), failed]).unwrap();
        assert_eq!(results.floors, 1);
        assert_eq!(
            results.failed_floors["b/level0"],
            "no free cell to start from"
        );
        assert!(!rows.is_empty());
        let mut other = record("c", 10, 4);
        other.rules[0].points.pop();
        let err = embodied_curves(&config, &[record("a", 10, 4), other]).unwrap_err();
        assert!(err.to_string().contains("c/level0"), "{err}");
    }
}
