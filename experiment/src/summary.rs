//! The summaries a run prints and stores: the embodied episodes' figures per setting, and the
//! text table of the run's summary (`summary.txt`).

use std::collections::BTreeMap;

use agent::describe::Setting;
use agent::episode::{EpisodeOutcome, FailureReason};

use crate::results::*;

fn summary_of(eps: &[&EpisodeOutcome]) -> EpisodeSummary {
    let n = eps.len();
    let nf = n.max(1) as f64;
    let share = |f: fn(&EpisodeOutcome) -> bool| eps.iter().filter(|e| f(e)).count() as f64 / nf;
    let mean = |f: fn(&EpisodeOutcome) -> f64| eps.iter().map(|e| f(e)).sum::<f64>() / nf;
    let mut failure_reasons = BTreeMap::new();
    for e in eps {
        *failure_reasons
            .entry(e.failure_reason.name().to_string())
            .or_insert(0) += 1;
    }
    EpisodeSummary {
        n,
        recognition_success: share(|e| e.recognition_success),
        navigation_success: share(|e| e.navigation_success),
        task_success: share(|e| e.task_success),
        help_rate: share(|e| e.asked_help),
        mean_questions: mean(|e| e.questions as f64),
        mean_set_size: mean(|e| e.set_size as f64),
        spl: mean(|e| e.spl),
        mean_path_length_m: mean(|e| e.path_length_m),
        mean_collisions: mean(|e| e.collisions as f64),
        mean_sim_time_s: mean(|e| e.sim_time_s),
        failure_reasons,
    }
}

/// Episode summaries per setting and over all of them (`average`), from episodes sorted by key.
pub fn summarize_episodes(episodes: &[EpisodeOutcome]) -> BTreeMap<String, EpisodeSummary> {
    let mut sorted: Vec<&EpisodeOutcome> = episodes.iter().collect();
    sorted.sort_by_key(|e| e.key());
    sorted.dedup_by_key(|e| e.key());
    let mut out = BTreeMap::new();
    if sorted.is_empty() {
        return out;
    }
    for setting in Setting::ALL {
        let eps: Vec<&EpisodeOutcome> = sorted
            .iter()
            .copied()
            .filter(|e| e.setting == setting)
            .collect();
        if !eps.is_empty() {
            out.insert(setting.name().to_string(), summary_of(&eps));
        }
    }
    out.insert(AVERAGE.into(), summary_of(&sorted));
    out
}

/// Whether an episode's failure is one of navigation (the drive, not the decision).
pub fn is_navigation_failure(reason: FailureReason) -> bool {
    matches!(
        reason,
        FailureReason::NoPath | FailureReason::CollisionStop | FailureReason::Timeout
    )
}

fn pct(x: f64) -> String {
    if x.is_finite() {
        format!("{:5.1}%", 100.0 * x)
    } else {
        "    -".into()
    }
}

fn num(x: f64) -> String {
    if x.is_finite() {
        format!("{x:6.2}")
    } else {
        "     -".into()
    }
}

/// The summary's lines on the diagnostics: the fixed split's coverage against its mean over
/// re-splits of the floors and of the pairs, per setting (nothing when there are none).
fn diagnostics_lines(d: &Diagnostics) -> String {
    let mut s = String::new();
    if d.settings.is_empty() {
        return s;
    }
    let floors = d
        .settings
        .values()
        .find_map(|x| x.floor_resplits.as_ref())
        .map(|f| f.calibration_floors + f.test_floors);
    match floors {
        Some(n) => s.push_str(&format!(
            "\nCoverage of {} at alpha {}: the fixed split is one draw; {} random re-splits of the \
             {n} floors (and of their pairs):\n",
            d.method, d.alpha, d.resplits
        )),
        None => s.push_str(&format!(
            "\nCoverage of {} at alpha {} on the fixed split (re-splits disabled):\n",
            d.method, d.alpha
        )),
    }
    let join = |f: &dyn Fn(&SettingDiagnostics) -> Option<String>| -> Option<String> {
        let parts: Vec<String> = d
            .settings
            .iter()
            .filter_map(|(name, x)| f(x).map(|v| format!("{name} {v}")))
            .collect();
        (!parts.is_empty()).then(|| parts.join(", "))
    };
    if let Some(line) = join(&|x| Some(pct(x.fixed_coverage).trim().to_string())) {
        s.push_str(&format!("  fixed split:     {line}\n"));
    }
    if let Some(line) = join(&|x| {
        x.floor_resplits.as_ref().map(|f| {
            format!(
                "{} (sd {}, {} to {})",
                pct(f.mean).trim(),
                pct(f.sd).trim(),
                pct(f.min).trim(),
                pct(f.max).trim()
            )
        })
    }) {
        s.push_str(&format!("  floor re-splits: {line}\n"));
    }
    if let Some(line) = join(&|x| {
        x.pair_resplits.as_ref().map(|p| {
            format!(
                "{} (sd {}, theory {})",
                pct(p.mean).trim(),
                pct(p.sd).trim(),
                pct(p.expected_sd).trim()
            )
        })
    }) {
        s.push_str(&format!("  pair re-splits:  {line}\n"));
    }
    s
}

/// The table `swpc experiment` prints: every method at the chosen alpha (average over the
/// settings), the paper's operating points, the episodes' method's coverage on the fixed split
/// against re-splits, and the embodied episodes.
pub fn summary_table(r: &Results) -> String {
    let mut s = String::new();
    s.push_str(&format!(
        "SwPC experiment: {} test floors ({} rooms), {} calibration floors ({} rooms), model {}\n",
        r.data.test_floors,
        r.data.test_rooms,
        r.data.calibration_floors,
        r.data.calibration_rooms,
        r.model
    ));
    s.push_str(&format!(
        "\nAverage over settings, alpha = {} for methods that have one:\n",
        r.alpha
    ));
    s.push_str("method        success  help    set size  norm size  coverage\n");
    if let Some(avg) = r.settings.get(AVERAGE) {
        for (name, m) in avg {
            if m.status != "ok" {
                s.push_str(&format!(
                    "{name:<12}  not run: {}\n",
                    m.reason.as_deref().unwrap_or("")
                ));
                continue;
            }
            s.push_str(&format!(
                "{name:<12}  {}  {}  {}    {}     {}\n",
                pct(m.success),
                pct(m.help_rate),
                num(m.avg_set_size),
                num(m.normalized_set_size),
                pct(m.coverage)
            ));
        }
    }
    s.push_str("\nPer setting (success / help):\n");
    for (setting, methods) in r.settings.iter().filter(|(k, _)| k.as_str() != AVERAGE) {
        let parts: Vec<String> = methods
            .iter()
            .filter(|(_, m)| m.status == "ok")
            .map(|(name, m)| {
                format!(
                    "{name} {} / {}",
                    pct(m.success).trim(),
                    pct(m.help_rate).trim()
                )
            })
            .collect();
        s.push_str(&format!("  {setting:<10} {}\n", parts.join(", ")));
    }
    let c = &r.comparisons;
    s.push_str("\nThe paper's operating points (paper: No Help ~12%; CP 53% at normalized size 0.13, 31% at 15% help):\n");
    s.push_str(&format!(
        "  No Help success: {}\n",
        pct(c.no_help_success).trim()
    ));
    for (m, v) in &c.success_at_normalized_size_0_13 {
        let h = c
            .success_at_help_rate_0_15
            .get(m)
            .copied()
            .unwrap_or(f64::NAN);
        s.push_str(&format!(
            "  {m:<10} success at normalized size <= 0.13: {}; at help rate <= 15%: {}\n",
            pct(*v).trim(),
            pct(h).trim()
        ));
    }
    s.push_str(&diagnostics_lines(&r.diagnostics));
    if let Some(ep) = r.episodes.get(AVERAGE) {
        s.push_str(&format!(
            "\nEmbodied episodes ({}): recognition {}, navigation {}, task {}, help {}, \
             questions {:.2}, SPL {:.3}, path {:.1} m, collisions {:.2}, sim time {:.1} s\n",
            ep.n,
            pct(ep.recognition_success).trim(),
            pct(ep.navigation_success).trim(),
            pct(ep.task_success).trim(),
            pct(ep.help_rate).trim(),
            ep.mean_questions,
            ep.spl,
            ep.mean_path_length_m,
            ep.mean_collisions,
            ep.mean_sim_time_s
        ));
        let reasons: Vec<String> = ep
            .failure_reasons
            .iter()
            .map(|(k, v)| format!("{k} {v}"))
            .collect();
        s.push_str(&format!("  outcomes: {}\n", reasons.join(", ")));
    }
    if !r.data.failed_floors.is_empty() {
        s.push_str(&format!(
            "\n{} floor(s) failed:\n",
            r.data.failed_floors.len()
        ));
        for (f, e) in &r.data.failed_floors {
            s.push_str(&format!("  {f}: {e}\n"));
        }
    }
    s
}
