//! The summaries a run prints and stores: the embodied episodes' figures per setting, and the
//! text table of the run's summary (`summary.txt`).

use std::collections::BTreeMap;

use benchmark::describe::Setting;
use benchmark::episode::EpisodeOutcome;

use crate::contender::Contender;
use crate::report::*;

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
    let recognition_among = |covered: bool| {
        let part: Vec<&&EpisodeOutcome> = eps
            .iter()
            .filter(|e| e.first_set_covered == covered)
            .collect();
        (!part.is_empty()).then(|| {
            part.iter().filter(|e| e.recognition_success).count() as f64 / part.len() as f64
        })
    };
    let options: usize = eps.iter().map(|e| e.options_read).sum();
    let questions: usize = eps.iter().map(|e| e.questions).sum();
    EpisodeSummary {
        n,
        recognition_success: share(|e| e.recognition_success),
        navigation_success: share(|e| e.navigation_success),
        task_success: share(|e| e.task_success),
        collision_free_task_success: share(|e| e.task_success && e.collisions == 0),
        first_set_coverage: share(|e| e.first_set_covered),
        recognition_when_covered: recognition_among(true),
        recognition_when_missed: recognition_among(false),
        mean_options_per_question: (questions > 0).then(|| options as f64 / questions as f64),
        rescored_share: share(|e| e.uncalibrated_sets > 0),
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
    for setting in Setting::EVERY {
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

/// The paper's rule at the experiment's alpha under each dialogue strategy, side by side: how
/// often the dialogue ends in the intended room when the first set held it, the task, and the
/// person's effort.
fn strategy_lines(e: &EmbodiedResults) -> String {
    if e.strategies.is_empty() {
        return String::new();
    }
    let mut s = String::from(
        "  dialogue strategies, paper's rule at alpha (same instructions and sets):\n\
         \x20   strategy   ends in the room   task     questions  options read  words heard  most options\n\
         \x20              when set held it                                                  in a question\n",
    );
    for (name, row) in &e.strategies {
        s.push_str(&format!(
            "    {:<9}  {}             {}   {:.2}       {:5.2}         {:6.1}       {}\n",
            name,
            row.recognition_when_covered
                .map_or_else(|| "   -".to_string(), pct),
            pct(row.task_success),
            row.questions_per_instruction,
            row.options_per_instruction,
            row.words_per_instruction,
            row.max_options_read
        ));
    }
    s
}

/// The agent's own words for the test floors' rooms, checked against their annotations.
fn perception_lines(p: &benchmark::perception::PerceptionTally) -> String {
    if p.rooms == 0 {
        return String::new();
    }
    let mut s = format!(
        "\nThe agent's words for what it saw ({} rooms of the test floors, each read from its view; \
         share true of the room):\n",
        p.rooms
    );
    for (kind, t) in [
        ("room type (likeliest)", p.room_type),
        ("object", p.object),
        ("colour of a true object", p.colour),
        ("material of a true object", p.material),
    ] {
        s.push_str(&format!(
            "  {kind:27} {} of {}\n",
            pct(t.precision()).trim(),
            t.said
        ));
    }
    s
}

/// The best success within an operating window, or "no point" when the curve has none there
/// (a 0% would read as a measured success).
fn point(x: Option<f64>) -> String {
    x.map_or_else(|| "no point".to_string(), pct)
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

/// How a method is named in the summary's tables: its contender's label (the tables are
/// keyed by the names the contenders gave them).
fn label(method: &str) -> &str {
    Contender::from_name(method).map_or(method, |c| c.label())
}

/// The order of the methods in the tables: the contenders' order (the paper's rule first, then
/// the other conformal methods, then the baselines).
fn rank(method: &str) -> usize {
    Contender::from_name(method).map_or(usize::MAX, |c| c as usize)
}

fn ordered<V>(map: &BTreeMap<String, V>) -> Vec<(&String, &V)> {
    let mut v: Vec<(&String, &V)> = map.iter().collect();
    v.sort_by_key(|(k, _)| (rank(k), (*k).clone()));
    v
}

/// The table beside the paper: per method, success at its operating points, coverage at alpha
/// on the fixed split and over floor re-splits, and the empty rate; then the bound.
fn beside_the_paper(r: &Results) -> String {
    let c = &r.comparisons;
    let mut s = String::new();
    s.push_str(&format!(
        "\nBeside the paper (average over settings; coverage and empty sets at alpha {}):\n",
        r.alpha
    ));
    s.push_str(
        "method            success at    success at     coverage   coverage over     empty\n\
         \x20                 help <= 15%   norm <= 0.13   (fixed)    floor re-splits   sets\n",
    );
    let avg = r.settings.get(AVERAGE);
    let mut names: Vec<&String> = c.success_at_help_rate_0_15.keys().collect();
    names.sort_by_key(|k| (rank(k), (*k).clone()));
    for name in names {
        let at_help = c.success_at_help_rate_0_15.get(name).copied().flatten();
        let at_size = c
            .success_at_normalized_size_0_13
            .get(name)
            .copied()
            .flatten();
        let result = avg.and_then(|a| a.get(name));
        let cov = r.diagnostics.coverage.get(name);
        let fixed = result.map_or(f64::NAN, |x| x.coverage);
        let resplit = cov
            .and_then(|x| x.floor_resplits.as_ref())
            .map(|f| format!("{} +- {}", pct(f.mean).trim(), pct(f.sd).trim()))
            .unwrap_or_else(|| "-".into());
        let empty = result.map_or(f64::NAN, |x| x.empty_rate);
        s.push_str(&format!(
            "{:<16}  {}        {}         {}     {:<16}  {}\n",
            label(name),
            point(at_help),
            point(at_size),
            pct(fixed),
            resplit,
            pct(empty)
        ));
    }
    s.push_str(
        "paper (its Fig. 3): No Help ~12%; CP 31% at 15% help, 53% at normalized size 0.13.\n",
    );
    let bound = c.no_help_success + 0.15;
    s.push_str(&format!(
        "Bound: a question at best turns one failure into a success, so at help rate h no method \
         exceeds No Help's success + h: here {} + 15% = {}. The paper's own figures break it: \
         31% at 15% help is above its 12% + 15% = 27%.\n",
        pct(c.no_help_success).trim(),
        pct(bound).trim()
    ));
    s.push_str(&ask_when_unsure_lines(r));
    s
}

/// What `ask-when-unsure` guarantees and what it gives: its unassisted error at alpha on the
/// fixed split and over floor re-splits, beside the other methods'.
fn ask_when_unsure_lines(r: &Results) -> String {
    let name = Contender::AskWhenUnsure.name();
    let Some(avg) = r.settings.get(AVERAGE) else {
        return String::new();
    };
    let Some(x) = avg.get(name) else {
        return String::new();
    };
    let mut s = format!(
        "Ask when unsure (conformal risk control of the unassisted error, the share of \
         instructions on which the agent acts alone on a wrong room; when it asks it offers the \
         paper's rule's set at conformal.ask_offer_alpha, at least two rooms): at alpha {} its \
         unassisted error is {} \
         (guaranteed at most {} in expectation)",
        r.alpha,
        pct(x.unassisted_error).trim(),
        pct(r.alpha).trim()
    );
    if let Some(f) = r
        .diagnostics
        .coverage
        .get(name)
        .and_then(|c| c.floor_resplits.as_ref())
    {
        s.push_str(&format!(
            ", {} on average over {} floor re-splits (at most {})",
            pct(f.unassisted_error_mean).trim(),
            f.repeats,
            pct(f.unassisted_error_max).trim()
        ));
    }
    s.push_str(&format!(
        ", with help {} and success {}.",
        pct(x.help_rate).trim(),
        pct(x.success).trim()
    ));
    let others: Vec<String> = ordered(avg)
        .into_iter()
        .filter(|(m, o)| m.as_str() != name && o.status == "ok" && o.unassisted_error.is_finite())
        .map(|(m, o)| format!("{} {}", label(m), pct(o.unassisted_error).trim()))
        .collect();
    if !others.is_empty() {
        s.push_str(&format!(
            " Unassisted error of the others at the same point: {}.",
            others.join(", ")
        ));
    }
    s.push('\n');
    s
}

/// The summary's lines on the episodes' method per setting: coverage with the agent's pooled
/// calibration, and (a diagnostic) with a calibration of each setting alone.
fn diagnostics_lines(d: &Diagnostics) -> String {
    let mut s = String::new();
    if d.settings.is_empty() {
        return s;
    }
    s.push_str(&format!(
        "\nCoverage of {} at alpha {} per setting, with the agent's calibration (every setting \
         pooled); in brackets, a diagnostic the agent cannot use: calibrated on that setting \
         alone:\n",
        label(&d.method),
        d.alpha
    ));
    let parts: Vec<String> = d
        .settings
        .iter()
        .map(|(name, x)| {
            format!(
                "{name} {} ({})",
                pct(x.fixed_coverage).trim(),
                pct(x.own_calibration_coverage).trim()
            )
        })
        .collect();
    s.push_str(&format!("  {}\n", parts.join(", ")));
    if let Some(f) = d
        .coverage
        .get(&d.method)
        .and_then(|c| c.floor_resplits.as_ref())
    {
        s.push_str(&format!(
            "  over {} re-splits of the {} floors: mean {}, sd {}, {} to {}\n",
            f.repeats,
            f.calibration_floors + f.test_floors,
            pct(f.mean).trim(),
            pct(f.sd).trim(),
            pct(f.min).trim(),
            pct(f.max).trim()
        ));
    }
    for (m, f) in ordered(&d.by_floor_size) {
        let groups: Vec<String> = f
            .groups
            .iter()
            .map(|(g, x)| {
                format!(
                    "{g} {} -> {}",
                    pct(x.marginal_coverage).trim(),
                    pct(x.mondrian_coverage).trim()
                )
            })
            .collect();
        s.push_str(&format!(
            "  {} calibrated by floor size (Mondrian) on the fixed split: {} -> {} ({})\n",
            label(m),
            pct(f.marginal_coverage).trim(),
            pct(f.mondrian_coverage).trim(),
            groups.join(", ")
        ));
    }
    if let Some(p) = d
        .coverage
        .get(&d.method)
        .and_then(|c| c.pair_resplits.as_ref())
    {
        s.push_str(&format!(
            "  over {} re-splits of the pairs, ignoring floors: mean {}, sd {} (theory {})\n",
            p.repeats,
            pct(p.mean).trim(),
            pct(p.sd).trim(),
            pct(p.expected_sd).trim()
        ));
    }
    s
}

/// The summary's lines on the methods calibrated by detail: the groups each chose on the
/// calibration pairs, and per setting its figure of guarantee (coverage, or for ask-when-unsure
/// the unassisted error) beside the same method pooled, on the fixed split and over floor
/// re-splits, against its target at alpha.
fn by_detail_lines(d: &Diagnostics) -> String {
    let mut s = String::new();
    if d.by_detail.is_empty() {
        return s;
    }
    s.push_str(&format!(
        "\nCalibrated by the detail of the description (the agent counts what each description \
         holds; the groups are chosen on the calibration pairs alone, never with the setting), \
         beside the same rule pooled, at alpha {}:\n",
        d.alpha
    ));
    for (name, x) in ordered(&d.by_detail) {
        let risk = Contender::from_name(name).is_some_and(|c| c.controls_unassisted_error());
        let groups: Vec<String> = x
            .groups
            .iter()
            .map(|g| format!("{} ({} pairs)", g.label, g.calibration_pairs))
            .collect();
        let others: Vec<String> = x
            .candidates
            .iter()
            .map(|c| format!("{} {:.2}", c.measure, c.cv_loss))
            .collect();
        s.push_str(&format!(
            "  {}: one q_hat per group of {}: {}\n    (cross-validated cost of each count's \
             best groups on the calibration floors: {}; the lowest is used)\n",
            label(name),
            x.measure,
            groups.join(", "),
            others.join(", ")
        ));
        let (what, target) = if risk {
            ("unassisted error", format!("<= {}", pct(d.alpha).trim()))
        } else {
            ("coverage", format!(">= {}", pct(1.0 - d.alpha).trim()))
        };
        s.push_str(&format!(
            "    {what} per setting (target {target}): {} pooled -> by detail\n",
            label(&x.pooled)
        ));
        // The setting farthest from the target: (distance, signed gap, setting); and the
        // lowest coverage's shortfall, which alone breaks the guarantee.
        let mut worst: Option<(f64, f64, &str)> = None;
        let mut shortfall = 0.0f64;
        for (setting, st) in &x.settings {
            let (pooled, by) = if risk {
                (st.pooled_unassisted_error, st.unassisted_error)
            } else {
                (st.pooled_coverage, st.coverage)
            };
            // The distance that counts: above alpha for the unassisted error, either way for
            // coverage.
            let gap = if risk {
                by - d.alpha
            } else {
                by - (1.0 - d.alpha)
            };
            let size = if risk { gap } else { gap.abs() };
            if !risk {
                shortfall = shortfall.max(-gap);
            }
            if worst.is_none_or(|(w, _, _)| size > w) {
                worst = Some((size, gap, setting));
            }
            let resplit = st
                .resplits
                .as_ref()
                .map(|r| {
                    let (p, b) = if risk {
                        (&r.pooled_unassisted_error, &r.unassisted_error)
                    } else {
                        (&r.pooled_coverage, &r.coverage)
                    };
                    format!(
                        "; over {} floor re-splits {} +- {} -> {} +- {}",
                        r.repeats,
                        pct(p.mean).trim(),
                        pct(p.sd).trim(),
                        pct(b.mean).trim(),
                        pct(b.sd).trim()
                    )
                })
                .unwrap_or_default();
            s.push_str(&format!(
                "      {setting:<10} {} -> {}{resplit}\n",
                pct(pooled),
                pct(by)
            ));
        }
        if let Some((size, gap, setting)) = worst {
            let ok = size <= 0.01;
            let verdict = match (risk, ok) {
                (true, true) => "at most a point above alpha in every setting",
                (true, false) => "more than a point above alpha in a setting",
                (false, true) => "within a point of 1 - alpha in every setting",
                (false, false) if shortfall <= 0.01 => {
                    "no setting a point below 1 - alpha, one more than a point above it \
                     (conservative)"
                }
                (false, false) => "more than a point below 1 - alpha in a setting",
            };
            s.push_str(&format!(
                "    by detail: {verdict} (the largest gap: {setting}, {}{:.1} points)\n",
                if gap >= 0.0 { "+" } else { "-" },
                100.0 * gap.abs()
            ));
        }
    }
    s
}

/// The table `swpc experiment` prints: every method at the chosen alpha (average over the
/// settings), the table beside the paper with the bound, the episodes' method's coverage per
/// setting and over re-splits, and the embodied episodes.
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
    s.push_str(
        "The agent is not told the setting: one calibration pools every setting's pairs. Help is \
         any question, so an\nempty set (the agent asks an open question) is help without \
         success.\n",
    );
    s.push_str(&format!(
        "\nAverage over settings, alpha = {} for methods that have one:\n",
        r.alpha
    ));
    s.push_str("method            success  help    empty   set size  norm size  coverage\n");
    if let Some(avg) = r.settings.get(AVERAGE) {
        for (name, m) in ordered(avg) {
            if m.status != "ok" {
                s.push_str(&format!(
                    "{:<16}  not run: {}\n",
                    label(name),
                    m.reason.as_deref().unwrap_or("")
                ));
                continue;
            }
            s.push_str(&format!(
                "{:<16}  {}   {}  {}  {}    {}     {}\n",
                label(name),
                pct(m.success),
                pct(m.help_rate),
                pct(m.empty_rate),
                num(m.avg_set_size),
                num(m.normalized_set_size),
                pct(m.coverage)
            ));
        }
    }
    if let Some(avg) = r.settings.get(AVERAGE) {
        for (name, m) in ordered(avg) {
            if let Some(failed) = m.failed_calls {
                s.push_str(&format!(
                    "{}: {failed} of {} calls failed; a failed call counts as help without \
                     success.\n",
                    label(name),
                    m.n
                ));
            }
        }
    }
    s.push_str("\nPer setting (success / help):\n");
    for (setting, methods) in r.settings.iter().filter(|(k, _)| k.as_str() != AVERAGE) {
        let parts: Vec<String> = ordered(methods)
            .into_iter()
            .filter(|(_, m)| m.status == "ok")
            .map(|(name, m)| {
                format!(
                    "{} {} / {}",
                    label(name),
                    pct(m.success).trim(),
                    pct(m.help_rate).trim()
                )
            })
            .collect();
        s.push_str(&format!("  {setting:<10} {}\n", parts.join(", ")));
    }
    s.push_str(&beside_the_paper(r));
    s.push_str(&diagnostics_lines(&r.diagnostics));
    s.push_str(&by_detail_lines(&r.diagnostics));
    if let Some(ep) = r.episodes.get(AVERAGE) {
        s.push_str(&format!(
            "\nEmbodied episodes ({}): recognition {}, navigation {}, task {} ({} without a \
             collision), help {}, questions {:.2}, SPL {:.3}, path {:.1} m, collisions {:.2}, \
             sim time {:.1} s\n",
            ep.n,
            pct(ep.recognition_success).trim(),
            pct(ep.navigation_success).trim(),
            pct(ep.task_success).trim(),
            pct(ep.collision_free_task_success).trim(),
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
        let opt = |x: Option<f64>| x.map_or("-".to_string(), |v| pct(v).trim().to_string());
        s.push_str(&format!(
            "  the first set held the intended room in {}; recognition then {}, otherwise {}; \
             {} options read out per question (an open question reads none; the person answers \
             from the agent's words only); {} re-scored after the person added detail, those \
             later sets uncalibrated (the guarantee covers the first set only)\n",
            pct(ep.first_set_coverage).trim(),
            opt(ep.recognition_when_covered),
            opt(ep.recognition_when_missed),
            ep.mean_options_per_question
                .map_or("-".to_string(), |v| format!("{v:.2}")),
            pct(ep.rescored_share).trim()
        ));
    }
    if let Some(e) = &r.embodied {
        s.push_str(&embodied_lines(e));
    }
    s.push_str(&perception_lines(&r.perception));
    if !r.data.failed_floors.is_empty() {
        s.push_str(&format!(
            "\n{} floor(s) failed:\n",
            r.data.failed_floors.len()
        ));
        for (f, e) in &r.data.failed_floors {
            s.push_str(&format!("  {f}: {e}\n"));
        }
    }
    if !r.data.reader_warnings.is_empty() {
        let n: usize = r.data.reader_warnings.values().map(Vec::len).sum();
        s.push_str(&format!(
            "\nThe .house reader accepted {} floor(s) with {n} warning(s) (results.json: \
             data.reader_warnings; docs/matterport3d.md says what each means):\n",
            r.data.reader_warnings.len()
        ));
        // A few lines per floor: the summary is read, results.json holds every warning.
        for (f, w) in &r.data.reader_warnings {
            for line in w.iter().take(3) {
                s.push_str(&format!("  {f}: {line}\n"));
            }
            if w.len() > 3 {
                s.push_str(&format!("  {f}: ... {} more\n", w.len() - 3));
            }
        }
    }
    s
}

/// The embodied sweep: per method, the task at the experiment's alpha and at the paper's two
/// operating points, with the work it took.
fn embodied_lines(e: &EmbodiedResults) -> String {
    let mut s = String::new();
    let w = &e.work;
    s.push_str(&format!(
        "\nEmbodied sweep (every test instruction, person and chair in the loop; {} floors, {} \
         episodes from {} dialogues and {} drives, {} drives reused; {} physics steps simulated, \
         {} replayed from an earlier drive from the same start with the same commands):\n",
        e.floors,
        w.episodes,
        w.dialogues_run,
        w.drives.drives_run,
        w.drives.drives_reused,
        w.drives.steps_run,
        w.drives.steps_replayed
    ));
    s.push_str(
        "method            task at alpha  collision-free  SPL    questions  task, help <= 15%  \
         task, norm <= 0.13\n",
    );
    for (name, row) in ordered(&e.at_alpha) {
        let at = |m: &BTreeMap<String, Option<f64>>| point(m.get(name).copied().flatten());
        s.push_str(&format!(
            "{:<16}  {}         {}          {:.3}  {:.2}       {}             {}\n",
            label(name),
            pct(row.task_success),
            pct(row.collision_free_task_success),
            row.spl,
            row.questions_per_instruction,
            at(&e.task_success_at_help_rate_0_15),
            at(&e.task_success_at_normalized_size_0_13)
        ));
    }
    s.push_str(&strategy_lines(e));
    if let Some(base) = e.at_alpha.get(Contender::NoHelp.name()) {
        s.push_str(&format!(
            "  bound: task success <= No Help's {} + help rate (a question turns at most one \
             failure into a success)\n",
            pct(base.task_success).trim()
        ));
    }
    if !e.failed_floors.is_empty() {
        s.push_str(&format!(
            "  {} floor(s) without a sweep: {}\n",
            e.failed_floors.len(),
            e.failed_floors
                .keys()
                .cloned()
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    s
}
