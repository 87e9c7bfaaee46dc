//! `swpc dataset ...`: room views and descriptions of one split's floors, for training the
//! room-CLIP model (`export`) and for measuring a model's room retrieval (`eval`).

use std::collections::BTreeMap;
use std::io::Write;
use std::path::PathBuf;

use agent::scorer::{FloorViews, Scorer, ScorerConfig, render_floor_views};
use anyhow::{Context, Result, bail};
use benchmark::describe::{
    Annotations, Describer, RoomFacts, Setting, TemplateDescriber, Wording, floor_facts, room_rng,
};
use benchmark::retrieval::RetrievalMetrics;
use benchmark::split::{SplitConfig, split_floors};
use clap::{Args, Subcommand};
use experiment::journal::write_atomic;
use scenes::{Dataset, Floor, FloorId};
use serde::Serialize;
use sim::ViewConfig;

use super::args::{ModelArgs, OutputArgs, SplitName, WordingName};

/// Subcommands of `swpc dataset`.
#[derive(Debug, Subcommand)]
pub enum DatasetCommand {
    /// Write the room views (PNG) and descriptions (`pairs.jsonl`) of one split's floors.
    Export(ExportArgs),
    /// Score each room's descriptions against its floor's rooms and print top-1 and top-3
    /// accuracy per wording family and setting beside chance.
    Eval(EvalArgs),
    /// Print the floors of one part of the split, `<scan id> <level>` a line (the format of a
    /// model's list of training floors, `provenance.training_floors` in its manifest).
    Floors(SplitArgs),
    /// Read every room of one split's floors as the agent does (its own words for each room's
    /// type, objects, colours and materials, from its view) and print how often each kind of
    /// word is true of the room.
    Perceive(EvalArgs),
}

/// Which floors, and how they are split and described.
#[derive(Debug, Args)]
pub struct SplitArgs {
    /// The scenes folder (Matterport3D layout).
    #[arg(long)]
    pub scenes: PathBuf,
    /// The part of the split.
    #[arg(long, value_enum)]
    pub split: SplitName,
    /// The seed of the floor split (benchmark::split).
    #[arg(long, default_value_t = 0, value_parser = super::args::whole::<u64>)]
    pub split_seed: u64,
    /// Floors in the test split.
    #[arg(long, default_value_t = 43, value_parser = super::args::whole::<usize>)]
    pub test_floors: usize,
    /// Floors in the calibration split.
    #[arg(long, default_value_t = 43, value_parser = super::args::whole::<usize>)]
    pub calibration_floors: usize,
    /// The seed of the description wording.
    #[arg(long, default_value_t = 0, value_parser = super::args::whole::<u64>)]
    pub seed: u64,
    /// Use at most this many floors of the part (0: all), the first in floor order.
    #[arg(long, default_value_t = 0, value_parser = super::args::whole::<usize>)]
    pub max_floors: usize,
}

/// Arguments of `swpc dataset export`.
#[derive(Debug, Args)]
pub struct ExportArgs {
    #[command(flatten)]
    pub split: SplitArgs,
    /// The output folder: `images/*.png` and `pairs.jsonl`.
    #[arg(long)]
    pub out: PathBuf,
    /// Descriptions written per room, setting and wording family (differently worded).
    #[arg(long, default_value_t = 3, value_parser = super::args::whole::<usize>)]
    pub texts_per_setting: usize,
    /// The family of templates the descriptions are worded in: `training` for a model's
    /// training texts (the experiment's people speak the `evaluation` family).
    #[arg(long, value_enum, default_value = "training")]
    pub wording: WordingName,
}

/// Arguments of `swpc dataset eval`.
#[derive(Debug, Args)]
pub struct EvalArgs {
    #[command(flatten)]
    pub split: SplitArgs,
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub output: OutputArgs,
}

/// One line of `pairs.jsonl`.
#[derive(Debug, Serialize)]
struct Pair<'a> {
    image: &'a str,
    text: &'a str,
    scan_id: &'a str,
    level: usize,
    region: usize,
    label: &'a str,
    setting: &'a str,
    wording: &'a str,
}

/// A floor with what describing and scoring it needs.
struct LoadedFloor {
    floor: Floor,
    facts: Vec<RoomFacts>,
}

fn part_floors(args: &SplitArgs) -> Result<(Dataset, Vec<FloorId>)> {
    if !args.scenes.exists() {
        bail!("--scenes {}: no such folder", args.scenes.display());
    }
    let dataset = Dataset::open(&args.scenes)
        .with_context(|| format!("opening --scenes {}", args.scenes.display()))?;
    let floors = dataset.floors().context("listing floors")?;
    let config = SplitConfig {
        seed: args.split_seed,
        test_floors: args.test_floors,
        calibration_floors: args.calibration_floors,
    };
    let split = split_floors(&floors, &config);
    let mut ids = split.part(args.split.part()).to_vec();
    if args.max_floors > 0 {
        ids.truncate(args.max_floors);
    }
    if ids.is_empty() {
        bail!(
            "the {} split of {} is empty ({} floors in the dataset)",
            args.split.part().name(),
            args.scenes.display(),
            floors.len()
        );
    }
    Ok((dataset, ids))
}

fn load(dataset: &Dataset, id: &FloorId) -> Result<LoadedFloor> {
    let floor = dataset
        .load_floor(id)
        .with_context(|| format!("loading floor {id}"))?;
    let scan = dataset
        .scan(&id.scan_id)
        .with_context(|| format!("scan {} not in the dataset", id.scan_id))?;
    let annotations = Annotations::read_scan(&scan.dir)?;
    let facts = floor_facts(&floor, &floor.door_graph(), annotations.as_ref());
    Ok(LoadedFloor { floor, facts })
}

/// The descriptions of one room at one setting in one family: `n` differently worded texts, the
/// first being the one `eval` uses.
fn texts(
    seed: u64,
    f: &LoadedFloor,
    room: usize,
    setting: Setting,
    wording: Wording,
    n: usize,
) -> Vec<String> {
    let describer = TemplateDescriber::with_wording(wording);
    let region = f.facts[room].region;
    let mut rng = room_rng(seed, &f.floor.scan_id, f.floor.level.index, region, setting);
    let mut out: Vec<String> = Vec::new();
    // Rooms with few facts have few wordings: stop after a bounded number of tries.
    for _ in 0..n * 4 {
        let t = describer.describe(&f.facts, room, setting, &mut rng);
        if !out.contains(&t) {
            out.push(t);
        }
        if out.len() == n {
            break;
        }
    }
    out
}

fn export(args: &ExportArgs) -> Result<()> {
    super::check_folder("--out", &args.out)?;
    let (dataset, ids) = part_floors(&args.split)?;
    let images_dir = args.out.join("images");
    std::fs::create_dir_all(&images_dir)
        .with_context(|| format!("creating {}", images_dir.display()))?;
    let view_config = ViewConfig::default();
    let mut lines = Vec::new();
    let mut rooms = 0usize;
    let bar = super::experiment::progress_on_stderr().bar("exporting floors", ids.len() as u64);
    for id in &ids {
        let f = load(&dataset, id)?;
        let views = render_floor_views(&f.floor, &view_config)?;
        let by_region: BTreeMap<usize, usize> = views
            .rooms
            .iter()
            .enumerate()
            .map(|(i, r)| (r.region, i))
            .collect();
        for (room, facts) in f.facts.iter().enumerate() {
            let Some(&v) = by_region.get(&facts.region) else {
                continue;
            };
            let name = format!("images/{}_L{}_R{}.png", id.scan_id, id.level, facts.region);
            let png = views.rooms[v].image.to_png()?;
            write_atomic(&args.out.join(&name), &png)?;
            rooms += 1;
            for &wording in args.wording.families() {
                for setting in Setting::ALL {
                    for text in texts(
                        args.split.seed,
                        &f,
                        room,
                        setting,
                        wording,
                        args.texts_per_setting.max(1),
                    ) {
                        let pair = Pair {
                            image: &name,
                            text: &text,
                            scan_id: &id.scan_id,
                            level: id.level,
                            region: facts.region,
                            label: facts.label.name(),
                            setting: setting.name(),
                            wording: wording.name(),
                        };
                        lines.push(serde_json::to_string(&pair)?);
                    }
                }
            }
        }
        bar.inc();
    }
    bar.finish();
    let mut body = Vec::new();
    for l in &lines {
        writeln!(body, "{l}")?;
    }
    write_atomic(&args.out.join("pairs.jsonl"), &body)?;
    super::println(&format!(
        "wrote {} rooms of {} {} floors and {} descriptions to {}",
        rooms,
        ids.len(),
        args.split.split.part().name(),
        lines.len(),
        args.out.display()
    ))
}

fn eval(args: &EvalArgs) -> Result<()> {
    let (dataset, ids) = part_floors(&args.split)?;
    let model = args.model.manifest();
    let scorer = super::open_scorer(&model, ScorerConfig::default())?;
    let view_config = ViewConfig::default();
    let mut sums: BTreeMap<(Wording, Setting), RetrievalMetrics> = BTreeMap::new();
    let mut rooms_total = 0usize;
    let bar = super::experiment::progress_on_stderr().bar("scoring floors", ids.len() as u64);
    for id in &ids {
        let f = load(&dataset, id)?;
        let views: FloorViews = render_floor_views(&f.floor, &view_config)?;
        rooms_total += views.rooms.len();
        let regions: Vec<usize> = views.rooms.iter().map(|r| r.region).collect();
        let label_of: BTreeMap<usize, scenes::RegionLabel> =
            f.facts.iter().map(|r| (r.region, r.label)).collect();
        for wording in Wording::ALL {
            for setting in Setting::EVERY {
                let mut queries = Vec::new();
                for (room, facts) in f.facts.iter().enumerate() {
                    if let Some(t) = texts(args.split.seed, &f, room, setting, wording, 1)
                        .into_iter()
                        .next()
                    {
                        queries.push((facts.region, t));
                    }
                }
                let refs: Vec<&str> = queries.iter().map(|(_, t)| t.as_str()).collect();
                let probs = scorer.score_batch(&views, &refs)?;
                let m = sums.entry((wording, setting)).or_default();
                for ((region, _), p) in queries.iter().zip(&probs) {
                    m.add(p, &regions, *region, |r| label_of.get(&r));
                }
            }
        }
        bar.inc();
    }
    bar.finish();
    for m in sums.values_mut() {
        m.finish();
    }
    let split = args.split.split.part().name();
    if args.output.json {
        let mut by_wording: BTreeMap<&str, BTreeMap<&str, &RetrievalMetrics>> = BTreeMap::new();
        for ((w, s), m) in &sums {
            by_wording.entry(w.name()).or_default().insert(s.name(), m);
        }
        let v = serde_json::json!({
            "model": scorer.manifest().name,
            "backend": scorer.backend().to_string(),
            "split": split,
            "floors": ids.len(),
            "rooms": rooms_total,
            "wordings": by_wording,
        });
        super::println(&serde_json::to_string_pretty(&v)?)
    } else {
        let mut text = format!(
            "{} on {} ({}): {} {split} floors, {} rooms\n",
            scorer.manifest().name,
            scorer.backend(),
            model.display(),
            ids.len(),
            rooms_total
        );
        text.push_str(&format!(
            "{:11} {:12} {:>8} {:>7} {:>7} {:>9} {:>8}\n",
            "wording", "setting", "queries", "top-1", "top-3", "room type", "chance"
        ));
        for ((w, s), m) in &sums {
            text.push_str(&format!(
                "{:11} {:12} {:>8} {:>7.3} {:>7.3} {:>9.3} {:>8.3}\n",
                w.name(),
                s.name(),
                m.queries,
                m.top1,
                m.top3,
                m.room_type,
                m.chance
            ));
        }
        super::print(&text)
    }
}

/// Runs a `swpc dataset` subcommand.
pub fn run(cmd: DatasetCommand) -> Result<()> {
    match cmd {
        DatasetCommand::Export(a) => export(&a),
        DatasetCommand::Eval(a) => eval(&a),
        DatasetCommand::Floors(a) => floors(&a),
        DatasetCommand::Perceive(a) => perceive(&a),
    }
}

/// `swpc dataset perceive`: the agent's words checked against the annotations.
fn perceive(args: &EvalArgs) -> Result<()> {
    use agent::perceive::{PerceptionConfig, Vocabulary, perceive_floor};
    use benchmark::perception::{PerceptionTally, agent_map, tally};
    let (dataset, ids) = part_floors(&args.split)?;
    let model = args.model.manifest();
    let scorer = super::open_scorer(&model, ScorerConfig::default())?;
    let view_config = ViewConfig::default();
    let vocab = Vocabulary::default();
    let config = PerceptionConfig::default();
    let mut total = PerceptionTally::default();
    let bar = super::experiment::progress_on_stderr().bar("reading floors", ids.len() as u64);
    for id in &ids {
        let f = load(&dataset, id)?;
        let views: FloorViews = render_floor_views(&f.floor, &view_config)?;
        let percept = perceive_floor(&scorer, &views, &agent_map(&f.floor), &vocab, &config)?;
        total.merge(&tally(&f.facts, &percept));
        bar.inc();
    }
    bar.finish();
    if args.output.json {
        return super::println(&serde_json::to_string_pretty(&total)?);
    }
    let mut text = format!(
        "{} on {} rooms of {} {} floors: how often the agent's words are true of the room\n",
        scorer.manifest().name,
        total.rooms,
        ids.len(),
        args.split.split.part().name()
    );
    for (kind, t) in [
        ("room type (likeliest)", total.room_type),
        ("object", total.object),
        ("colour of a true object", total.colour),
        ("material of a true object", total.material),
    ] {
        text.push_str(&format!(
            "  {kind:27} {:>6} said, {:>5.1}% true\n",
            t.said,
            100.0 * t.precision()
        ));
    }
    text.push_str("  object phrases by rank on the view (named, then glimpsed): share true\n   ");
    for (rank, t) in total.object_by_rank.iter().enumerate() {
        text.push_str(&format!(" #{} {:.1}%", rank + 1, 100.0 * t.precision()));
    }
    text.push('\n');
    super::print(&text)
}

/// `swpc dataset floors`: the part's floors, one a line.
fn floors(args: &SplitArgs) -> Result<()> {
    let (_, ids) = part_floors(args)?;
    let text: String = ids
        .iter()
        .map(|f| format!("{} {}\n", f.scan_id, f.level))
        .collect();
    super::println(text.trim_end())
}
