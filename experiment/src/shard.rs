//! Shards of a batch and their merge.
//!
//! `--shard K/N` runs part K (0-based) of N: every calibration floor and the test floors whose
//! position in the sorted test split is K modulo N (with their episodes). Each run folder holds
//! a `run.json` naming its configuration fingerprint and shard, so that [`merge`] refuses to
//! mix runs of different configurations and says which shards are missing. The merge sorts
//! every record by key; its output does not depend on how the work was cut or ordered.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use benchmark::describe::Setting;
use benchmark::episode::EpisodeOutcome;
use benchmark::split::SplitPart;

use crate::ExperimentError;
use crate::config::ExperimentConfig;
use crate::figures::{self, MapPanel, MapRoom, QualitativeCase};
use crate::journal::{FloorRecord, SweepRecord, read_floor_records, read_jsonl, write_atomic};
use crate::layout::{RunManifest, files, read_manifest, write_json};
use crate::report::{CalibrationFile, CurveRow, Results};
use crate::results;

/// Part K of N of a batch.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct ShardSpec {
    /// K, in 0..count.
    pub index: usize,
    /// N, at least 1.
    pub count: usize,
}

impl Default for ShardSpec {
    fn default() -> Self {
        ShardSpec { index: 0, count: 1 }
    }
}

impl ShardSpec {
    /// Parses `K/N` (0 <= K < N).
    pub fn parse(text: &str) -> Result<ShardSpec, ExperimentError> {
        let bad = || {
            ExperimentError::Config(format!(
                "--shard {text:?}: expected K/N with 0 <= K < N, e.g. 0/4"
            ))
        };
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        let index: usize = k.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(ShardSpec { index, count })
    }

    /// Whether this shard owns the test floor at `position` in the sorted test split.
    pub fn owns(&self, position: usize) -> bool {
        position % self.count == self.index
    }

    /// Whether this is the whole batch.
    pub fn is_whole(&self) -> bool {
        self.count == 1
    }
}

impl std::fmt::Display for ShardSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// What a merge wrote.
#[derive(Debug, Clone)]
pub struct MergeReport {
    /// The results.
    pub results: Results,
    /// The curves.
    pub curves: Vec<CurveRow>,
    /// The summary table.
    pub summary: String,
    /// Files written.
    pub written: Vec<PathBuf>,
    /// Problems that did not stop the merge (a figure that could not be drawn, say).
    pub warnings: Vec<String>,
    /// Files the merge was to write and could not (a full disk while the figures were
    /// written), each with its error: the caller reports them and fails.
    pub failed: Vec<String>,
}

/// Refuses an output folder that holds a run of `swpc experiment` other than the one run being
/// merged into its own folder: merging a batch into one of its shards would rewrite that
/// shard's `episodes.jsonl` with the whole batch's, and merging into another run's folder would
/// replace its results.
fn check_out(dirs: &[PathBuf], out: &Path) -> Result<(), ExperimentError> {
    let Ok(held) = read_manifest(out) else {
        return Ok(());
    };
    let out_r = crate::dataset::resolved(out);
    let is_input = dirs.iter().any(|d| crate::dataset::resolved(d) == out_r);
    if is_input && dirs.len() == 1 {
        return Ok(());
    }
    Err(ExperimentError::Mismatch(if is_input {
        format!(
            "--out {} is one of the shards being merged: the merge would rewrite its journal \
             with the whole batch's records; merge into a folder of its own",
            out.display()
        )
    } else {
        format!(
            "--out {} holds a run of swpc experiment (shard {}), whose results the merge would \
             replace; choose another --out",
            out.display(),
            held.shard
        )
    }))
}

/// Checks that the run folders are the shards of one configuration, all of them, once each.
fn check_shards(manifests: &[(PathBuf, RunManifest)]) -> Result<(), ExperimentError> {
    let Some((first_dir, first)) = manifests.first() else {
        return Err(ExperimentError::Mismatch("no run folder to merge".into()));
    };
    for (dir, m) in manifests {
        if m.config_fingerprint != first.config_fingerprint {
            return Err(ExperimentError::Mismatch(format!(
                "{} was run with configuration {} but {} with {}: shards of different \
                 configurations cannot be merged",
                dir.display(),
                m.config_fingerprint,
                first_dir.display(),
                first.config_fingerprint
            )));
        }
        if m.shard.count != first.shard.count {
            return Err(ExperimentError::Mismatch(format!(
                "{} is shard {} but {} is shard {}: every shard must come from one N",
                dir.display(),
                m.shard,
                first_dir.display(),
                first.shard
            )));
        }
    }
    let n = first.shard.count;
    let mut seen: BTreeMap<usize, &Path> = BTreeMap::new();
    for (dir, m) in manifests {
        if let Some(other) = seen.insert(m.shard.index, dir) {
            return Err(ExperimentError::Mismatch(format!(
                "shard {} appears twice: {} and {}",
                m.shard,
                other.display(),
                dir.display()
            )));
        }
    }
    let missing: Vec<String> = (0..n)
        .filter(|k| !seen.contains_key(k))
        .map(|k| format!("{k}/{n}"))
        .collect();
    if !missing.is_empty() {
        return Err(ExperimentError::Mismatch(format!(
            "missing shard(s) {}: pass every shard's folder",
            missing.join(", ")
        )));
    }
    Ok(())
}

/// The records of a batch: the calibration floors of the first shard (every shard scores the
/// same ones), the test floors of all shards, and every episode, each sorted and deduplicated
/// by key.
pub fn load_records(
    dirs: &[PathBuf],
) -> Result<(RunManifest, Vec<FloorRecord>, Vec<EpisodeOutcome>), ExperimentError> {
    let mut manifests = dirs
        .iter()
        .map(|d| read_manifest(d).map(|m| (d.clone(), m)))
        .collect::<Result<Vec<_>, _>>()?;
    check_shards(&manifests)?;
    let mut floors: Vec<FloorRecord> = Vec::new();
    let mut episodes: Vec<EpisodeOutcome> = Vec::new();
    manifests.sort_by_key(|(_, m)| m.shard.index);
    for (i, (dir, _)) in manifests.iter().enumerate() {
        let recs: Vec<FloorRecord> = read_floor_records(&dir.join(files::FLOORS))?;
        floors.extend(
            recs.into_iter()
                .filter(|r| i == 0 || r.part != SplitPart::Calibration),
        );
        episodes.extend(read_jsonl::<EpisodeOutcome>(&dir.join(files::EPISODES))?);
    }
    floors.sort_by(|a, b| (a.part, &a.floor).cmp(&(b.part, &b.floor)));
    floors.dedup_by(|a, b| a.part == b.part && a.floor == b.floor);
    episodes.sort_by_key(|e| e.key());
    episodes.dedup_by_key(|e| e.key());
    let first = manifests
        .into_iter()
        .next()
        .map(|(_, m)| m)
        .ok_or_else(|| ExperimentError::Mismatch("no run folder to merge".into()))?;
    Ok((first, floors, episodes))
}

/// The embodied sweeps of a batch's test floors, sorted and deduplicated by floor.
pub fn load_sweeps(dirs: &[PathBuf]) -> Result<Vec<SweepRecord>, ExperimentError> {
    let mut sweeps: Vec<SweepRecord> = Vec::new();
    for dir in dirs {
        sweeps.extend(read_jsonl::<SweepRecord>(&dir.join(files::SWEEP))?);
    }
    sweeps.sort_by(|a, b| a.floor.cmp(&b.floor));
    sweeps.dedup_by(|a, b| a.floor == b.floor);
    Ok(sweeps)
}

/// Merges run folders into `out`: results, curves, calibration, sorted episodes, figures and
/// the summary table.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<MergeReport, ExperimentError> {
    check_out(dirs, out)?;
    let (manifest, floors, episodes) = load_records(dirs)?;
    let config = ExperimentConfig::from_toml(&manifest.config, "run.json's configuration")?;
    let (test_total, test_done) = (
        manifest.test_floors.len(),
        floors.iter().filter(|f| f.part == SplitPart::Test).count(),
    );
    let mut warnings = Vec::new();
    if test_done < test_total {
        warnings.push(format!(
            "only {test_done} of {test_total} test floors have records: the batch is \
             incomplete (resume it with --resume)"
        ));
    }
    let calibration = results::calibrate(&config, &floors)?;
    let (mut results, curves) =
        results::evaluate(&config, &calibration, &floors, &episodes, &manifest.model)?;
    let sweeps = load_sweeps(dirs)?;
    let embodied_rows = if sweeps.is_empty() {
        Vec::new()
    } else {
        let (rows, embodied) = crate::embodied::embodied_curves(&config, &sweeps)?;
        if embodied.floors < test_done {
            warnings.push(format!(
                "only {} of {test_done} scored test floors have an embodied sweep: resume the \
                 batch with --resume",
                embodied.floors + embodied.failed_floors.len()
            ));
        }
        for (floor, e) in &embodied.failed_floors {
            warnings.push(format!("the embodied sweep of {floor} failed: {e}"));
        }
        results.embodied = Some(embodied);
        rows
    };
    std::fs::create_dir_all(out).map_err(|e| ExperimentError::io(out, e))?;
    let mut written = Vec::new();
    let path = out.join(files::RESULTS);
    write_json(&path, &results)?;
    written.push(path);
    let path = out.join(files::CURVES);
    crate::curves::write_csv(&path, &curves)?;
    written.push(path);
    if !embodied_rows.is_empty() {
        let path = out.join(files::EMBODIED_CURVES);
        crate::embodied::write_csv(&path, &embodied_rows)?;
        written.push(path);
    }
    let path = out.join(files::CALIBRATION);
    write_json(&path, &calibration)?;
    written.push(path);
    let path = out.join(files::EPISODES);
    let mut text = String::new();
    for e in &episodes {
        let line = serde_json::to_string(e).map_err(|e| ExperimentError::Format {
            path: path.clone(),
            message: e.to_string(),
        })?;
        text.push_str(&line);
        text.push('\n');
    }
    write_atomic(&path, text.as_bytes())?;
    written.push(path);
    let summary = crate::summary::summary_table(&results);
    let path = out.join(files::SUMMARY);
    write_atomic(&path, summary.as_bytes())?;
    written.push(path);
    // The agent's calibration pools every setting's pairs.
    let n_cal: usize = results.data.calibration_pairs.values().sum();
    type Draw<'a> = Box<dyn Fn(&Path) -> Result<(), ExperimentError> + 'a>;
    let figs: [(&str, Draw<'_>); 3] = [
        (files::FIG3A, Box::new(|p| figures::fig3a(p, &curves))),
        (files::FIG3B, Box::new(|p| figures::fig3b(p, &curves))),
        (
            files::COVERAGE,
            Box::new(|p| figures::coverage_figure(p, &curves, n_cal)),
        ),
    ];
    let task_curves: Vec<CurveRow> = embodied_rows
        .iter()
        .map(crate::report::EmbodiedRow::as_task_curve)
        .collect();
    let mut detail_figs: Vec<(&str, Draw<'_>)> = Vec::new();
    if config.conformal.methods.iter().any(|c| c.by_detail()) {
        detail_figs.push((
            files::COVERAGE_BY_SETTING,
            Box::new(|p| figures::coverage_by_setting_figure(p, &curves, config.episodes.alpha)),
        ));
    }
    let mut embodied_figs: Vec<(&str, Draw<'_>)> = Vec::new();
    if !task_curves.is_empty() {
        embodied_figs.push((
            files::FIG3A_EMBODIED,
            Box::new(|p| figures::fig3a_embodied(p, &task_curves)),
        ));
        embodied_figs.push((
            files::FIG3B_EMBODIED,
            Box::new(|p| figures::fig3b_embodied(p, &task_curves)),
        ));
    }
    // A figure that cannot be drawn is a warning; one that cannot be written (a full disk) is
    // a file the run was asked for and lacks, which fails it.
    let mut failed = Vec::new();
    let report =
        |name: &str, e: ExperimentError, warnings: &mut Vec<String>, failed: &mut Vec<String>| {
            let text = format!("{name}: {}", agent::error_chain(&e));
            if matches!(e, ExperimentError::Io { .. }) {
                failed.push(text);
            } else {
                warnings.push(text);
            }
        };
    for (name, draw) in figs.into_iter().chain(detail_figs).chain(embodied_figs) {
        let path = out.join(name);
        match draw(&path) {
            Ok(()) => written.push(path),
            Err(e) => report(name, e, &mut warnings, &mut failed),
        }
    }
    match qualitative_case(&config, &calibration, &floors) {
        Ok(Some(case)) => {
            let path = out.join(files::FIG4);
            match figures::qualitative_figure(&path, &case) {
                Ok(()) => written.push(path),
                Err(e) => report(files::FIG4, e, &mut warnings, &mut failed),
            }
        }
        Ok(None) => warnings.push(format!(
            "{}: no ambiguous test instruction with a conformal set of two or more rooms",
            files::FIG4
        )),
        Err(e) => warnings.push(format!("{}: {}", files::FIG4, agent::error_chain(&e))),
    }
    Ok(MergeReport {
        results,
        curves,
        summary,
        written,
        warnings,
        failed,
    })
}

/// The instruction Fig. 4 shows: in the most ambiguous setting run, the first test instruction
/// (in key order) whose conformal set at the episodes' alpha holds the intended room among two
/// or more rooms while Simple Set's misses it; failing that, the first with a set of two or more.
fn qualitative_case(
    config: &ExperimentConfig,
    calibration: &CalibrationFile,
    floors: &[FloorRecord],
) -> Result<Option<QualitativeCase>, ExperimentError> {
    let setting = [Setting::Ambiguous, Setting::Brief, Setting::Detailed]
        .into_iter()
        .find(|s| config.settings.contains(s))
        .unwrap_or(Setting::Ambiguous);
    let method = config.diagnosed_method();
    let predictor = calibration
        .calibration(method)?
        .predictor(config.episodes.alpha)?;
    let alpha = config.episodes.alpha;
    let mut fallback = None;
    let mut chosen = None;
    'outer: for rec in floors
        .iter()
        .filter(|r| r.part == SplitPart::Test && r.error.is_none())
    {
        for row in rec.rows.iter().filter(|r| r.setting == setting) {
            let probs = row.probs_f64();
            let mut rng =
                <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(config.seed);
            let cp = predictor.predict(&probs, &mut rng)?;
            if cp.len() < 2 || !cp.contains(row.room) {
                continue;
            }
            let simple = agent::baselines::simple_set(&probs, alpha)?;
            let c = (rec, row, cp.rooms().to_vec(), simple.rooms().to_vec());
            if !simple.contains(row.room) {
                chosen = Some(c);
                break 'outer;
            }
            if fallback.is_none() {
                fallback = Some(c);
            }
        }
    }
    let Some((rec, row, cp, simple)) = chosen.or(fallback) else {
        return Ok(None);
    };
    let data_err = |source| ExperimentError::Dataset {
        dir: config.data.dir.clone(),
        source: Box::new(source),
    };
    let dataset = scenes::Dataset::open(&config.data.dir).map_err(data_err)?;
    let floor = dataset.load_floor(&rec.floor.id()).map_err(data_err)?;
    let rooms = rec
        .regions
        .iter()
        .zip(&rec.labels)
        .map(|(&region, label)| MapRoom {
            polygon: floor
                .region(region)
                .map(|r| r.footprint.clone())
                .unwrap_or_default(),
            label: label.clone(),
        })
        .collect();
    Ok(Some(QualitativeCase {
        heading: format!("{}: \"{}\"", rec.floor, row.instruction),
        rooms,
        intended: row.room,
        panels: vec![
            MapPanel {
                title: format!(
                    "CP set ({}, alpha = {alpha}): {} rooms",
                    method.name(),
                    cp.len()
                ),
                set: cp,
                colour: [31, 119, 180],
            },
            MapPanel {
                title: format!(
                    "Simple Set (1 - alpha = {}): {} rooms",
                    1.0 - alpha,
                    simple.len()
                ),
                set: simple,
                colour: [255, 127, 14],
            },
        ],
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shard_specs() {
        assert_eq!(
            ShardSpec::parse("1/4").unwrap(),
            ShardSpec { index: 1, count: 4 }
        );
        assert!(ShardSpec::parse("4/4").is_err());
        assert!(ShardSpec::parse("0/0").is_err());
        assert!(ShardSpec::parse("x").is_err());
        let s = ShardSpec { index: 1, count: 3 };
        assert!(s.owns(1) && s.owns(4) && !s.owns(0));
    }

    fn manifest(k: usize, n: usize, fp: &str) -> (PathBuf, RunManifest) {
        (
            PathBuf::from(format!("d{k}")),
            RunManifest {
                config_fingerprint: fp.into(),
                config: String::new(),
                shard: ShardSpec { index: k, count: n },
                model: "m".into(),
                test_floors: vec![],
            },
        )
    }

    #[test]
    fn shard_sets_are_checked() {
        assert!(check_shards(&[manifest(0, 2, "a"), manifest(1, 2, "a")]).is_ok());
        let e = check_shards(&[manifest(0, 3, "a"), manifest(2, 3, "a")]).unwrap_err();
        assert!(e.to_string().contains("missing shard(s) 1/3"), "{e}");
        let e = check_shards(&[manifest(0, 2, "a"), manifest(1, 2, "b")]).unwrap_err();
        assert!(e.to_string().contains("different configurations"), "{e}");
        let e = check_shards(&[manifest(0, 2, "a"), manifest(0, 2, "a")]).unwrap_err();
        assert!(e.to_string().contains("twice"), "{e}");
    }
}
