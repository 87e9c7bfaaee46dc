//! The merge of a batch's shards: the same records cut into shards, in any order, give
//! byte-identical results to one run; failed floors are reported and skipped; conformal
//! coverage on exchangeable rows lies within the guarantee's bounds, on the fixed split and on
//! average over re-splits of the floors and of the pairs (the diagnostics of `results.json`).

#![allow(clippy::unwrap_used)]

use std::path::{Path, PathBuf};

use benchmark::describe::Setting;
use benchmark::split::SplitPart;
use experiment::Contender;
use experiment::ExperimentConfig;
use experiment::curves::{HEADER, parse_csv};
use experiment::journal::{FloorKey, FloorRecord, InstructionRow, JsonlWriter};
use experiment::layout::{RunManifest, files, write_json};
use experiment::shard::{ShardSpec, merge};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The room type codes of the synthetic floors, in turn.
const ROOM_TYPES: [&str; 3] = ["b", "k", "l"];

/// A floor of `k` rooms with one row per (room, setting): probabilities from a softmax of
/// noisy logits where the intended room gets a boost that shrinks with vaguer settings, so
/// calibration and test rows come from one distribution.
fn floor(scan: &str, part: SplitPart, k: usize, rng: &mut ChaCha8Rng) -> FloorRecord {
    let mut rows = Vec::new();
    for room in 0..k {
        for setting in Setting::ALL {
            let boost = match setting {
                Setting::Detailed | Setting::FloorAware => 3.0,
                Setting::Brief => 2.0,
                Setting::Ambiguous => 1.0,
            };
            let logits: Vec<f64> = (0..k)
                .map(|j| rng.random::<f64>() * 3.0 + if j == room { boost } else { 0.0 })
                .collect();
            let m = logits.iter().copied().fold(f64::MIN, f64::max);
            let e: Vec<f64> = logits.iter().map(|l| (l - m).exp()).collect();
            let z: f64 = e.iter().sum();
            rows.push(InstructionRow {
                room,
                setting,
                instruction: format!("take me to room {room}"),
                description: format!("room {room}"),
                probs: e.iter().map(|x| (x / z) as f32).collect(),
                prompt_set: None,
                binary_set: None,
            });
        }
    }
    FloorRecord {
        floor: FloorKey {
            scan: scan.into(),
            level: 0,
        },
        part,
        regions: (0..k).collect(),
        labels: (0..k).map(|j| ROOM_TYPES[j % 3].to_string()).collect(),
        rows,
        perception: None,
        error: None,
        warnings: Vec::new(),
    }
}

fn config() -> ExperimentConfig {
    let mut c = ExperimentConfig::default();
    c.data.dir = PathBuf::from("/nonexistent-swpc-data");
    c
}

fn write_run(dir: &Path, shard: ShardSpec, records: &[&FloorRecord], test_floors: &[String]) {
    std::fs::create_dir_all(dir).unwrap();
    let c = config();
    write_json(
        &dir.join(files::RUN),
        &RunManifest {
            config_fingerprint: c.fingerprint(),
            config: c.to_toml(),
            shard,
            model: "synthetic".into(),
            test_floors: test_floors.to_vec(),
        },
    )
    .unwrap();
    let mut w = JsonlWriter::open_append(&dir.join(files::FLOORS)).unwrap();
    for r in records {
        w.append(r).unwrap();
    }
}

fn batch() -> (Vec<FloorRecord>, Vec<FloorRecord>) {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let cal = (0..12)
        .map(|i| {
            floor(
                &format!("cal{i:02}"),
                SplitPart::Calibration,
                6 + i % 9,
                &mut rng,
            )
        })
        .collect();
    let test = (0..12)
        .map(|i| floor(&format!("test{i:02}"), SplitPart::Test, 6 + i % 9, &mut rng))
        .collect();
    (cal, test)
}

#[test]
fn shards_merge_to_the_single_run() {
    let (cal, test) = batch();
    let names: Vec<String> = test.iter().map(|r| r.floor.to_string()).collect();
    let tmp = tempfile::tempdir().unwrap();
    let whole = tmp.path().join("whole");
    let all: Vec<&FloorRecord> = cal.iter().chain(&test).collect();
    write_run(&whole, ShardSpec::default(), &all, &names);
    let single = merge(std::slice::from_ref(&whole), &whole).unwrap();

    // Three shards; each holds every calibration floor and its share of the test floors, in
    // reverse order to show that the order of records does not matter.
    let mut dirs = Vec::new();
    for k in 0..3 {
        let shard = ShardSpec { index: k, count: 3 };
        let mut recs: Vec<&FloorRecord> = cal.iter().collect();
        recs.extend(
            test.iter()
                .enumerate()
                .filter(|(i, _)| shard.owns(*i))
                .map(|(_, r)| r),
        );
        recs.reverse();
        let d = tmp.path().join(format!("shard{k}"));
        write_run(&d, shard, &recs, &names);
        dirs.push(d);
    }
    dirs.reverse();
    let out = tmp.path().join("merged");
    let merged = merge(&dirs, &out).unwrap();
    for name in [files::RESULTS, files::CURVES, files::CALIBRATION] {
        assert_eq!(
            std::fs::read(whole.join(name)).unwrap(),
            std::fs::read(out.join(name)).unwrap(),
            "{name} differs"
        );
    }
    // Methods that did not run carry NaN figures, so compare the serialised forms.
    assert_eq!(
        serde_json::to_string(&single.results).unwrap(),
        serde_json::to_string(&merged.results).unwrap()
    );
    // Fig. 4 needs the dataset, which this batch has none of: a warning, not an error.
    assert!(
        merged.warnings.iter().any(|w| w.contains("fig4")),
        "{:?}",
        merged.warnings
    );
    for f in [files::FIG3A, files::FIG3B, files::COVERAGE] {
        assert!(out.join(f).is_file(), "{f}");
    }

    // A missing shard is named.
    let err = merge(&dirs[..2], &tmp.path().join("bad"))
        .unwrap_err()
        .to_string();
    assert!(err.contains("missing shard(s) 0/3"), "{err}");
}

#[test]
fn curves_have_every_method_and_coverage_holds() {
    let (cal, test) = batch();
    let names: Vec<String> = test.iter().map(|r| r.floor.to_string()).collect();
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    let mut failed = floor(
        "broken",
        SplitPart::Test,
        3,
        &mut ChaCha8Rng::seed_from_u64(1),
    );
    failed.rows.clear();
    failed.error = Some("reading a region mesh: no such file".into());
    let all: Vec<&FloorRecord> = cal.iter().chain(&test).chain([&failed]).collect();
    write_run(&dir, ShardSpec::default(), &all, &names);
    let report = merge(std::slice::from_ref(&dir), &dir).unwrap();
    let text = std::fs::read_to_string(dir.join(files::CURVES)).unwrap();
    assert_eq!(text.lines().next(), Some(HEADER));
    let rows = parse_csv(&text).unwrap();
    for m in [
        "lac",
        "lac-plus1",
        "aps",
        "raps",
        "simple-set",
        "no-help",
        "top-k",
    ] {
        for s in ["detailed", "brief", "ambiguous", "average"] {
            assert!(
                rows.iter().any(|r| r.method.name() == m && r.setting == s),
                "{m} {s}"
            );
        }
    }
    // Without an LLM server the LLM baselines have no rows and say why in results.json.
    assert!(!rows.iter().any(|r| r.method == Contender::PromptSet));
    let avg = &report.results.settings["average"];
    assert_eq!(avg["prompt-set"].status, "not_run");
    assert_eq!(report.results.data.failed_floors.len(), 1);
    assert!(
        report.summary.contains("broken/level0"),
        "{}",
        report.summary
    );

    // The agent's calibration pools the settings, so the guarantee is on every setting's
    // instructions together (the `average` rows: equally many per setting): coverage of LAC at
    // alpha 0.1 and 0.2 within [1 - alpha, 1 - alpha + 1/(n+1)], with a tolerance of three
    // standard deviations for the finite test and calibration samples.
    let n_cal = report
        .results
        .data
        .calibration_pairs
        .values()
        .sum::<usize>() as f64;
    let n_test = report
        .results
        .data
        .test_instructions
        .values()
        .sum::<usize>() as f64;
    for alpha in [0.1, 0.2] {
        let at = |s: &str| {
            rows.iter()
                .find(|r| r.method == Contender::Lac && r.setting == s && r.alpha == Some(alpha))
                .unwrap()
                .coverage
        };
        let tol = 3.0 * (alpha * (1.0 - alpha) * (1.0 / n_test + 1.0 / n_cal)).sqrt();
        let avg = at("average");
        assert!(avg >= 1.0 - alpha - tol, "{alpha}: {avg}");
        assert!(
            avg <= 1.0 - alpha + 1.0 / (n_cal + 1.0) + tol,
            "{alpha}: {avg}"
        );
        // Per setting it holds on none in particular: the easier the wording, the higher the
        // coverage of one shared threshold (these rows make detailed the easiest).
        assert!(
            at("detailed") >= at("brief") && at("brief") >= at("ambiguous"),
            "{alpha}: {} {} {}",
            at("detailed"),
            at("brief"),
            at("ambiguous")
        );
    }
    // No Help never asks; CP buys success with help (on these rows LAC's sets, empty ones
    // counted as help, need help for about 60% of the descriptions at alpha 0.1).
    let no_help = rows
        .iter()
        .find(|r| r.method == Contender::NoHelp && r.setting == "average")
        .unwrap();
    assert_eq!(no_help.help_rate, 0.0);
    let cp = experiment::results::best_success(&rows, Contender::Lac, |r| r.help_rate <= 0.65)
        .expect("LAC has a point there");
    assert!(cp > no_help.success, "{cp} vs {}", no_help.success);
}

#[test]
fn diagnostics_resplit_coverage_is_near_the_target() {
    let (cal, test) = batch();
    let names: Vec<String> = test.iter().map(|r| r.floor.to_string()).collect();
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    let all: Vec<&FloorRecord> = cal.iter().chain(&test).collect();
    write_run(&dir, ShardSpec::default(), &all, &names);
    let report = merge(std::slice::from_ref(&dir), &dir).unwrap();
    let r = &report.results;
    let d = &r.diagnostics;
    assert_eq!(
        d.method, "lac-plus1",
        "the paper's rule is the episodes' method"
    );
    assert_eq!(d.alpha, r.alpha);
    assert_eq!(d.resplits, 200);
    let target = 1.0 - r.alpha;
    let cal_pairs: usize = r.data.calibration_pairs.values().sum();
    let test_pairs: usize = r.data.test_instructions.values().sum();
    // Every conformal method, with the agent's calibration (every setting pooled).
    for m in ["lac-plus1", "lac", "lac-nonempty", "aps", "raps"] {
        let x = d
            .coverage
            .get(m)
            .unwrap_or_else(|| panic!("no coverage diagnostics for {m}"));
        assert_eq!((x.calibration_pairs, x.test_pairs), (cal_pairs, test_pairs));
        // The fixed split's coverage is the per-method result's, averaged over the settings.
        let avg = r.settings["average"][m].coverage;
        assert!(
            (x.fixed_coverage - avg).abs() < 1e-12,
            "{m}: {x:?} vs {avg}"
        );

        // The floors are exchangeable, so the mean over re-splits of the pooled floors is at
        // least near 1 - alpha (plus the Monte Carlo error of the mean and a margin for the
        // clustering of pairs by floor); LAC, with no ties, is also at most 1/(n + 1) above.
        let f = x.floor_resplits.as_ref().unwrap();
        assert_eq!(f.repeats, 200);
        assert_eq!((f.calibration_floors, f.test_floors), (12, 12));
        let n_cal = x.calibration_pairs as f64;
        let tol = 0.02 + 3.0 * f.sd / (f.repeats as f64).sqrt();
        assert!(f.mean >= target - tol, "{m}: floor re-splits {f:?}");
        assert!(f.min <= f.mean && f.mean <= f.max && f.sd > 0.0, "{f:?}");
        let p = x.pair_resplits.as_ref().unwrap();
        assert_eq!(p.repeats, 200);
        assert_eq!((p.n_calib, p.n_test), (cal_pairs, test_pairs));
        let ptol = 0.02 + 3.0 * p.sd / (p.repeats as f64).sqrt();
        assert!(p.mean >= target - ptol, "{m}: pair re-splits {p:?}");
        if m == "lac" {
            assert!(f.mean <= target + 1.0 / (n_cal + 1.0) + tol, "{f:?}");
            assert!(p.mean <= target + 1.0 / (n_cal + 1.0) + ptol, "{p:?}");
            // The observed spread has the size theory predicts (a loose factor).
            let ratio = p.variance / p.expected_variance;
            assert!(ratio > 0.3 && ratio < 3.0, "{p:?}");
        }
    }
    for s in ["detailed", "brief", "ambiguous"] {
        let x = d
            .settings
            .get(s)
            .unwrap_or_else(|| panic!("no diagnostics for {s}"));
        assert_eq!(x.test_pairs, r.data.test_instructions[s]);
        // The fixed split's coverage is the per-method result's.
        assert_eq!(x.fixed_coverage, r.settings[s]["lac-plus1"].coverage);
        assert!(x.own_calibration_coverage > 0.5, "{x:?}");
        // Every room type of the test floors, and every test pair in one size bucket.
        let types: Vec<&str> = x.by_room_type.keys().map(String::as_str).collect();
        assert_eq!(types, ROOM_TYPES);
        assert_eq!(
            x.by_room_type.values().map(|g| g.n).sum::<usize>(),
            x.test_pairs
        );
        assert_eq!(x.by_set_size.len(), 7);
        assert_eq!(
            x.by_set_size.iter().map(|b| b.n).sum::<usize>(),
            x.test_pairs
        );
    }
    assert!(
        report.summary.contains("re-splits of the 24 floors")
            && report.summary.contains("re-splits of the pairs"),
        "{}",
        report.summary
    );

    // Re-splits off: no re-split figures, the rest as before.
    let mut c = config();
    c.conformal.resplits = 0;
    let records: Vec<FloorRecord> = cal.iter().chain(&test).cloned().collect();
    let calibration = experiment::results::calibrate(&c, &records).unwrap();
    let (off, _) =
        experiment::results::evaluate(&c, &calibration, &records, &[], "synthetic").unwrap();
    for (m, x) in &off.diagnostics.coverage {
        assert!(
            x.floor_resplits.is_none() && x.pair_resplits.is_none(),
            "{m}"
        );
    }
    for (s, x) in &off.diagnostics.settings {
        assert_eq!(x.by_room_type, d.settings[s].by_room_type);
    }
    let json = serde_json::to_string(&off).unwrap();
    assert!(!json.contains("floor_resplits"), "{json}");
}

#[test]
fn the_agent_is_not_handed_the_setting() {
    // The setting is the benchmark's label of an instruction. Relabelling every calibration
    // instruction (detailed -> brief -> ambiguous -> detailed) must leave the agent's
    // calibration, and so every episode's sets, exactly as they were.
    let (cal, test) = batch();
    let c = config();
    let records: Vec<FloorRecord> = cal.iter().chain(&test).cloned().collect();
    let rotated: Vec<FloorRecord> = records
        .iter()
        .cloned()
        .map(|mut r| {
            if r.part == SplitPart::Calibration {
                for row in &mut r.rows {
                    row.setting = match row.setting {
                        Setting::Detailed => Setting::Brief,
                        Setting::Brief => Setting::Ambiguous,
                        Setting::Ambiguous => Setting::Detailed,
                        Setting::FloorAware => Setting::FloorAware,
                    };
                }
            }
            r
        })
        .collect();
    let a = experiment::results::calibrate(&c, &records).unwrap();
    let b = experiment::results::calibrate(&c, &rotated).unwrap();
    assert_eq!(
        a.pooled, b.pooled,
        "the agent's calibration ignores the label"
    );
    assert_ne!(a.per_setting, b.per_setting, "the diagnostic does not");
    let (ra, _) = experiment::results::evaluate(&c, &a, &records, &[], "synthetic").unwrap();
    let (rb, _) = experiment::results::evaluate(&c, &b, &rotated, &[], "synthetic").unwrap();
    assert_eq!(
        ra.settings["average"]["lac-plus1"],
        rb.settings["average"]["lac-plus1"]
    );
}
