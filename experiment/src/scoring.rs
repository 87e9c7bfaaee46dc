//! Scored instructions: every (room, setting) instruction of a floor, spoken by the simulated
//! person, parsed and scored against the floor's room views (and, with an LLM server, the
//! Prompt Set and Binary Set answers of the test floors), as the floor's record.

use std::collections::BTreeSet;
use std::sync::Mutex;

use rayon::prelude::*;
use scenes::{Dataset, FloorId};
use sim::ViewConfig;

use agent::baselines::llm::{
    Candidate, LlmBaselines, LlmConfig, LlmOutcome, probe_server, short_text,
};
use agent::conformal::Decision;
use agent::dialogue::User;
use agent::instruct::{InstructionParser, RuleParser};
use agent::scorer::Scorer;
use benchmark::episode::FloorScene;
use benchmark::perception::tally;
use benchmark::split::SplitPart;

use crate::ExperimentError;
use crate::config::ExperimentConfig;
use crate::journal::{FloorKey, FloorRecord, InstructionRow, JsonlWriter, LlmAnswer};
use crate::runner::{RunEnv, lock};

/// The view configuration of the scorer's room views.
pub fn view_config(config: &ExperimentConfig) -> ViewConfig {
    ViewConfig {
        size_px: config.model.view_px,
        ..ViewConfig::default()
    }
}

/// Scores every (room, setting) instruction of a floor.
pub(crate) fn score_floor(
    config: &ExperimentConfig,
    scene: &FloorScene,
    part: SplitPart,
    scorer: &dyn Scorer,
    llm: Option<&LlmBaselines>,
) -> Result<FloorRecord, String> {
    let parser = RuleParser;
    let mut rows = Vec::new();
    for room in 0..scene.rooms() {
        for &setting in &config.settings {
            let mut user = scene.person(room, setting, &config.user, config.seed);
            let instruction = user.instruction();
            let description = parser
                .room_description(&instruction)
                .unwrap_or_else(|_| instruction.clone());
            rows.push(InstructionRow {
                room,
                setting,
                instruction,
                description,
                probs: Vec::new(),
                prompt_set: None,
                binary_set: None,
            });
        }
    }
    let texts: Vec<&str> = rows.iter().map(|r| r.description.as_str()).collect();
    let probs = scorer
        .score_batch(&scene.views, &texts)
        .map_err(|e| format!("scoring: {}", agent::error_chain(&e)))?;
    if probs.len() != rows.len() {
        return Err(format!(
            "scoring: the scorer returned {} rows for {} descriptions",
            probs.len(),
            rows.len()
        ));
    }
    for (row, p) in rows.iter_mut().zip(probs) {
        if p.len() != scene.rooms() {
            return Err(format!(
                "scoring: a row has {} probabilities for {} rooms",
                p.len(),
                scene.rooms()
            ));
        }
        row.probs = p;
    }
    if let Some(llm) = llm.filter(|l| l.is_configured() && part == SplitPart::Test) {
        let candidates = llm_candidates(scene)?;
        for row in &mut rows {
            row.prompt_set = Some(llm_answer(llm.prompt_set(&row.instruction, &candidates)));
            let top = agent::baselines::top_room(&row.probs_f64()).unwrap_or(0);
            row.binary_set = Some(llm_answer(llm.binary_set(
                &row.instruction,
                &candidates,
                top,
            )));
        }
    }
    rows.sort_by_key(|r| (r.room, r.setting));
    // The agent's words for the test floors' rooms, checked against their annotations.
    let perception = if part == SplitPart::Test {
        let percept = scene
            .percept(scorer)
            .map_err(|e| format!("reading the rooms: {}", agent::error_chain(&e)))?;
        Some(tally(&scene.facts, &percept))
    } else {
        None
    };
    Ok(FloorRecord {
        floor: FloorKey::from(&scene.id),
        part,
        regions: scene.floor.regions.iter().map(|r| r.index).collect(),
        labels: scene
            .floor
            .regions
            .iter()
            .map(|r| r.label.code().to_string())
            .collect(),
        rows,
        perception,
        error: None,
        warnings: crate::journal::kept_warnings(&scene.warnings),
    })
}

fn llm_candidates(scene: &FloorScene) -> Result<Vec<Candidate>, String> {
    scene
        .views
        .rooms
        .iter()
        .map(|v| {
            sim::RgbImage {
                width: v.image.width,
                height: v.image.height,
                pixels: v.image.pixels.clone(),
            }
            .to_png()
            .map(|png| Candidate {
                image_png: Some(png),
                caption: None,
            })
            .map_err(|e| format!("encoding a view for the LLM: {}", agent::error_chain(&e)))
        })
        .collect()
}

fn llm_answer(r: Result<LlmOutcome, agent::baselines::llm::LlmError>) -> LlmAnswer {
    match r {
        Ok(LlmOutcome::Decided { decision, .. }) => LlmAnswer::Set(match decision {
            Decision::Single(r) => vec![r],
            Decision::Ask(rooms) => rooms,
            Decision::AskOpen => Vec::new(),
        }),
        Ok(LlmOutcome::NotRun { reason }) => LlmAnswer::Failed(short_text(&reason)),
        // Kept short: a record holds the reason, never a server's whole reply.
        Err(e) => LlmAnswer::Failed(short_text(&agent::error_chain(&e))),
    }
}

pub(crate) fn failed_record(id: &FloorId, part: SplitPart, error: String) -> FloorRecord {
    FloorRecord {
        floor: FloorKey::from(id),
        part,
        regions: Vec::new(),
        labels: Vec::new(),
        rows: Vec::new(),
        perception: None,
        error: Some(error),
        warnings: Vec::new(),
    }
}

/// The multimodal-LLM baselines, when a chat server is configured: refused before any work
/// when no server listens there, and announced with the bounds of their requests.
pub(crate) fn llm_baselines(
    config: &ExperimentConfig,
    progress: &dyn crate::runner::Progress,
) -> Result<Option<LlmBaselines>, ExperimentError> {
    if config.baselines.llm_base_url.is_empty() {
        return Ok(None);
    }
    let b = &config.baselines;
    let c = LlmConfig {
        base_url: Some(b.llm_base_url.clone()),
        model: b.llm_model.clone(),
        timeout_secs: b.llm_timeout_s,
        max_failures_in_a_row: b.llm_max_failures_in_a_row,
        budget_s: b.llm_budget_s,
        ..LlmConfig::default()
    };
    let baselines = LlmBaselines::from_config(&c).map_err(ExperimentError::Llm)?;
    probe_server(&c).map_err(ExperimentError::Llm)?;
    progress.note(&format!(
        "Prompt Set and Binary Set ask {}: two requests per test instruction, each up to {} s, \
         {} s in all at most (baselines.llm_budget_s); after {} failures in a row \
         (baselines.llm_max_failures_in_a_row) the run asks no more",
        b.llm_base_url, b.llm_timeout_s, b.llm_budget_s, b.llm_max_failures_in_a_row
    ));
    Ok(Some(baselines))
}

/// Scores the calibration floors that `records` do not hold yet, in parallel, appending each
/// record to `writer` as it is done; returns the new records.
pub(crate) fn score_calibration_floors(
    config: &ExperimentConfig,
    env: &RunEnv<'_>,
    dataset: &Dataset,
    floors: &[FloorId],
    records: &[FloorRecord],
    writer: &Mutex<JsonlWriter>,
    view: &ViewConfig,
) -> Result<Vec<FloorRecord>, ExperimentError> {
    let done: BTreeSet<(SplitPart, FloorKey)> =
        records.iter().map(|r| (r.part, r.floor.clone())).collect();
    let todo: Vec<&FloorId> = floors
        .iter()
        .filter(|f| !done.contains(&(SplitPart::Calibration, FloorKey::from(*f))))
        .collect();
    let bar = env.progress.bar("calibration floors", todo.len() as u64);
    let results: Vec<Result<FloorRecord, ExperimentError>> = todo
        .par_iter()
        .map(|id| {
            let rec = FloorScene::load(dataset, id, view)
                .map_err(|e| e.to_string())
                .and_then(|scene| {
                    score_floor(config, &scene, SplitPart::Calibration, env.scorer, None)
                })
                .unwrap_or_else(|e| failed_record(id, SplitPart::Calibration, e));
            lock(writer)?.append(&rec)?;
            bar.inc();
            Ok(rec)
        })
        .collect();
    bar.finish();
    results.into_iter().collect()
}
