//! `swpc score`: a person's instruction scored against every room of one floor.

use std::fmt::Write as _;

use agent::instruct::{ChatConfig, ChatParser, InstructionParser, RuleParser};
use agent::scorer::{Scorer, ScorerConfig, render_floor_views};
use anyhow::{Context, Result};
use clap::Args;
use serde::Serialize;
use sim::ViewConfig;

use super::args::{ModelArgs, OutputArgs, SceneArgs};

/// Arguments of `swpc score`.
#[derive(Debug, Args)]
pub struct ScoreArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// The instruction or room description ("Could you take me to the bedroom?").
    #[arg(long)]
    pub text: String,
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub output: OutputArgs,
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
    let (dataset, id) = super::open_one_scan(&args.scene.scene, args.scene.level)?;
    let floor = dataset
        .load_floor(&id)
        .with_context(|| format!("loading floor {id}"))?;
    let description = match &args.llm_url {
        Some(url) => ChatParser::new(ChatConfig {
            base_url: url.clone(),
            model: args.llm_model.clone(),
            ..ChatConfig::default()
        })
        .context("--llm-url")?
        .room_description(&args.text)?,
        None => RuleParser.room_description(&args.text)?,
    };
    let scorer = super::open_scorer(&args.model.manifest(), ScorerConfig::default())?;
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
    if args.output.json {
        super::println(&serde_json::to_string_pretty(&out)?)
    } else {
        let mut text = format!(
            "\"{}\" on {} level {} ({}, {}):\n",
            out.description, id.scan_id, id.level, out.model, out.backend
        );
        for r in &out.rooms {
            // Writing to a String cannot fail.
            let _ = writeln!(
                text,
                "  region {:3}  {:28} {:.4}",
                r.region, r.label, r.prob
            );
        }
        super::print(&text)
    }
}
