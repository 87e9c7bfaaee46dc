//! `swpc score`: a person's instruction scored against every room of one floor.

use std::path::PathBuf;

use agent::instruct::{ChatConfig, ChatParser, InstructionParser, RuleParser};
use agent::scorer::{OnnxScorer, Scorer, ScorerConfig, render_floor_views};
use anyhow::{Context, Result, bail};
use clap::Args;
use serde::Serialize;
use sim::ViewConfig;

/// Arguments of `swpc score`.
#[derive(Debug, Args)]
pub struct ScoreArgs {
    /// A scan folder (or a scenes folder holding one scan).
    #[arg(long)]
    pub scene: PathBuf,
    /// The level (floor) of the scan.
    #[arg(long)]
    pub level: usize,
    /// The instruction or room description ("Could you take me to the bedroom?").
    #[arg(long)]
    pub text: String,
    /// The model manifest. Default: the bundled room-CLIP model.
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Turn the instruction into a description with this OpenAI-compatible chat server (its
    /// base URL, up to `/v1`) instead of the built-in rules.
    #[arg(long)]
    pub llm_url: Option<String>,
    /// The model name sent to the chat server.
    #[arg(long, default_value = "local")]
    pub llm_model: String,
}

#[derive(Debug, Serialize)]
struct Room {
    region: usize,
    label: String,
    prob: f32,
}

#[derive(Debug, Serialize)]
struct Output {
    rooms: Vec<Room>,
    model: String,
    description: String,
    backend: String,
}

/// Runs `swpc score`.
pub fn run(args: ScoreArgs) -> Result<()> {
    let (dataset, id) = super::open_one_scan(&args.scene, args.level)?;
    let floors = dataset.floors()?;
    if !floors.contains(&id) {
        let levels: Vec<usize> = floors.iter().map(|f| f.level).collect();
        bail!(
            "scan {} has no level {} (levels: {levels:?})",
            id.scan_id,
            args.level
        );
    }
    let floor = dataset
        .load_floor(&id)
        .with_context(|| format!("loading floor {id}"))?;
    let description = match &args.llm_url {
        Some(url) => ChatParser::new(ChatConfig {
            base_url: url.clone(),
            model: args.llm_model.clone(),
            ..ChatConfig::default()
        })
        .room_description(&args.text)?,
        None => RuleParser.room_description(&args.text)?,
    };
    let model = args
        .model
        .clone()
        .unwrap_or_else(super::dataset::default_model);
    let scorer = OnnxScorer::open(&model, ScorerConfig::default())
        .with_context(|| format!("opening the model {}", model.display()))?;
    let views = render_floor_views(&floor, &ViewConfig::default())?;
    let probs = scorer.probabilities(&views, &description)?;
    let mut rooms: Vec<Room> = views
        .rooms
        .iter()
        .zip(&probs)
        .map(|(v, &prob)| Room {
            region: v.region,
            label: floor
                .region(v.region)
                .map(|r| r.label.name().to_string())
                .unwrap_or_default(),
            prob,
        })
        .collect();
    rooms.sort_by(|a, b| b.prob.total_cmp(&a.prob).then(a.region.cmp(&b.region)));
    let out = Output {
        rooms,
        model: scorer.name().to_string(),
        description,
        backend: scorer.backend().to_string(),
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        println!(
            "\"{}\" on {} level {} ({}, {}):",
            out.description, id.scan_id, id.level, out.model, out.backend
        );
        for r in &out.rooms {
            println!("  region {:3}  {:28} {:.4}", r.region, r.label, r.prob);
        }
    }
    Ok(())
}
