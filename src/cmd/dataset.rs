//! `swpc dataset ...`: room views and descriptions of one split's floors, for training the
//! room-CLIP model (`export`) and for measuring a model's room retrieval, the meaning of its
//! confidence and its phrases of what a room shows (`eval`).

use std::collections::BTreeMap;
use std::io::Write;
use std::path::PathBuf;

use agent::scorer::{FloorViews, Scorer, ScorerConfig, render_floor_views};
use anyhow::{Context, Result, bail};
use benchmark::describe::{
    Annotations, Describer, HELD_OUT_NOUNS, PhraseKind, RoomFacts, Setting, TemplateDescriber,
    Wording, floor_facts, object_synonyms, phrase_vocabulary, room_nouns, room_rng,
    training_phrases,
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
    /// Write the room views (PNG), descriptions (`pairs.jsonl`) and facts (`rooms.jsonl`) of
    /// one split's floors.
    Export(ExportArgs),
    /// Score each room's descriptions against its floor's rooms and print, per wording family
    /// and setting, top-1 and top-3 accuracy beside chance, how often the intended room gets a
    /// tiny probability, and the reliability of the top room's probability; then, per kind of
    /// phrase, how often the phrase the model is most confident of for a room is true of it,
    /// and the held-out nouns' diagnostic.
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
    /// Also write each room's short phrases of the training family ("a green armchair",
    /// setting `phrase`, with their `kind`), when the training family is exported.
    #[arg(long)]
    pub phrases: bool,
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
    /// The kind of a phrase (`setting` = `phrase`).
    #[serde(skip_serializing_if = "Option::is_none")]
    kind: Option<&'a str>,
}

/// One line of `rooms.jsonl`: what the annotations say of a room, for training that needs to
/// know which texts are true of which rooms.
#[derive(Debug, Serialize)]
struct RoomLine<'a> {
    image: &'a str,
    scan_id: &'a str,
    level: usize,
    region: usize,
    label: &'a str,
    area_m2: f64,
    /// The nouns of its type in the training family.
    nouns: Vec<&'a str>,
    objects: Vec<ObjectLine<'a>>,
    /// The types of the rooms it shares a door with.
    neighbours: Vec<&'a str>,
    floor_colour: Option<&'a str>,
    floor_material: Option<&'a str>,
}

/// An object of a [`RoomLine`].
#[derive(Debug, Serialize)]
struct ObjectLine<'a> {
    /// The generator's name.
    name: &'a str,
    /// Every name the training family calls it by, the generator's first.
    names: Vec<&'a str>,
    colour: Option<&'a str>,
    material: Option<&'a str>,
    size: Option<&'a str>,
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

fn room_line<'a>(image: &'a str, id: &'a FloorId, facts: &'a RoomFacts) -> RoomLine<'a> {
    RoomLine {
        image,
        scan_id: &id.scan_id,
        level: id.level,
        region: facts.region,
        label: facts.label.name(),
        area_m2: facts.area_m2,
        nouns: benchmark::describe::family_nouns(facts.label, Wording::Training),
        objects: facts
            .objects
            .iter()
            .map(|o| ObjectLine {
                name: &o.name,
                names: std::iter::once(o.name.as_str())
                    .chain(object_synonyms(&o.name).iter().copied())
                    .collect(),
                colour: o.attributes.colour.as_deref(),
                material: o.attributes.material.as_deref(),
                size: o.attributes.size.as_deref(),
            })
            .collect(),
        neighbours: facts.neighbours.iter().map(|l| l.name()).collect(),
        floor_colour: facts.floor.colour.as_deref(),
        floor_material: facts.floor.material.as_deref(),
    }
}

fn export(args: &ExportArgs) -> Result<()> {
    super::check_folder("--out", &args.out)?;
    let (dataset, ids) = part_floors(&args.split)?;
    let images_dir = args.out.join("images");
    std::fs::create_dir_all(&images_dir)
        .with_context(|| format!("creating {}", images_dir.display()))?;
    let view_config = ViewConfig::default();
    let mut lines = Vec::new();
    let mut room_lines = Vec::new();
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
            room_lines.push(serde_json::to_string(&room_line(&name, id, facts))?);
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
                            kind: None,
                        };
                        lines.push(serde_json::to_string(&pair)?);
                    }
                }
            }
            if args.phrases && args.wording.families().contains(&Wording::Training) {
                let mut rng = room_rng(
                    args.split.seed,
                    &id.scan_id,
                    id.level,
                    facts.region,
                    Setting::Brief,
                );
                // Another stream than the brief texts' for the same room.
                rand_chacha::rand_core::RngCore::next_u64(&mut rng);
                for phrase in training_phrases(facts, &mut rng) {
                    let pair = Pair {
                        image: &name,
                        text: &phrase.text,
                        scan_id: &id.scan_id,
                        level: id.level,
                        region: facts.region,
                        label: facts.label.name(),
                        setting: "phrase",
                        wording: Wording::Training.name(),
                        kind: Some(phrase.kind.name()),
                    };
                    lines.push(serde_json::to_string(&pair)?);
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
    let mut body = Vec::new();
    for l in &room_lines {
        writeln!(body, "{l}")?;
    }
    write_atomic(&args.out.join("rooms.jsonl"), &body)?;
    super::println(&format!(
        "wrote {} rooms of {} {} floors and {} descriptions to {}",
        rooms,
        ids.len(),
        args.split.split.part().name(),
        lines.len(),
        args.out.display()
    ))
}

/// The probability below which the intended room counts as all but ruled out.
const TINY: f32 = 1e-4;
/// Equal-width bins of the top room's probability in the expected calibration error.
const ECE_BINS: usize = 15;

/// What a model's probabilities mean over one set of queries: how often the intended room is
/// all but ruled out, and how well the top room's probability matches how often it is right.
#[derive(Debug, Clone, Default, Serialize)]
struct Confidence {
    /// Share of queries whose intended room gets a probability below [`TINY`].
    tiny: f64,
    /// Expected calibration error of the top room: over [`ECE_BINS`] equal-width bins of its
    /// probability, the queries' share in a bin times the gap between the bin's mean
    /// probability and how often its top room is the intended one, summed.
    ece: f64,
    /// Mean negative log-likelihood of the intended room.
    nll: f64,
    /// Mean probability of the top room.
    top_probability: f64,
    #[serde(skip)]
    bins: [(f64, f64, usize); ECE_BINS],
    #[serde(skip)]
    queries: usize,
}

impl Confidence {
    /// Counts one query: the probabilities over a floor's rooms and the intended room's
    /// position among them.
    fn add(&mut self, probs: &[f32], target: usize) {
        let p = probs.get(target).copied().unwrap_or(0.0);
        let top = benchmark::retrieval::ranking(probs).first().copied();
        let conf = top.map_or(0.0, |t| f64::from(probs[t]));
        let bin = ((conf * ECE_BINS as f64) as usize).min(ECE_BINS - 1);
        self.bins[bin].0 += conf;
        self.bins[bin].1 += f64::from(u8::from(top == Some(target)));
        self.bins[bin].2 += 1;
        self.tiny += f64::from(u8::from(p < TINY));
        self.nll -= f64::from(p.max(1e-30)).ln();
        self.top_probability += conf;
        self.queries += 1;
    }

    /// The sums turned into shares and means (once, after the last [`Confidence::add`]).
    fn finish(&mut self) {
        let n = self.queries.max(1) as f64;
        self.ece = self.bins.iter().map(|b| (b.0 - b.1).abs()).sum::<f64>() / n;
        self.tiny /= n;
        self.nll /= n;
        self.top_probability /= n;
    }
}

/// Retrieval and confidence figures of one set of queries.
#[derive(Debug, Clone, Default, Serialize)]
struct QueryMetrics {
    #[serde(flatten)]
    retrieval: RetrievalMetrics,
    #[serde(flatten)]
    confidence: Confidence,
}

impl QueryMetrics {
    fn add(
        &mut self,
        probs: &[f32],
        regions: &[usize],
        target: usize,
        label_of: &BTreeMap<usize, scenes::RegionLabel>,
    ) {
        self.retrieval
            .add(probs, regions, target, |r| label_of.get(&r));
        if let Some(i) = regions.iter().position(|&r| r == target) {
            self.confidence.add(probs, i);
        }
    }

    fn finish(&mut self) {
        self.retrieval.finish();
        self.confidence.finish();
    }
}

/// For one kind of phrase: how often the phrase of the vocabulary the model is most confident
/// of for a room's view is true of the room, beside a uniform guess.
#[derive(Debug, Clone, Default, Serialize)]
struct PhraseMetrics {
    /// Rooms counted.
    rooms: usize,
    /// Phrases of the kind in the vocabulary.
    phrases: usize,
    /// Share of rooms whose best phrase is true of them.
    top_true: f64,
    /// The same share for a uniform guess (the mean share of the kind's phrases true of a
    /// room).
    chance: f64,
}

fn eval(args: &EvalArgs) -> Result<()> {
    let (dataset, ids) = part_floors(&args.split)?;
    let model = args.model.manifest();
    let scorer = super::open_scorer(&model, ScorerConfig::default())?;
    let view_config = ViewConfig::default();
    // The phrase vocabulary of every room of the part's floors.
    let mut all_facts = Vec::new();
    for id in &ids {
        all_facts.extend(load(&dataset, id)?.facts);
    }
    let vocabulary = phrase_vocabulary(&all_facts);
    drop(all_facts);
    let phrase_texts: Vec<&str> = vocabulary.iter().map(|p| p.text.as_str()).collect();
    let mut phrase_emb = scorer.encode_texts(&phrase_texts)?;
    for e in &mut phrase_emb {
        let norm = e.iter().map(|x| x * x).sum::<f32>().sqrt().max(1e-12);
        e.iter_mut().for_each(|x| *x /= norm);
    }
    let mut sums: BTreeMap<(Wording, Setting), QueryMetrics> = BTreeMap::new();
    let mut phrases: BTreeMap<PhraseKind, PhraseMetrics> = BTreeMap::new();
    let mut nouns: BTreeMap<&str, QueryMetrics> = BTreeMap::new();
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
                    m.add(p, &regions, *region, &label_of);
                }
            }
        }
        // The held-out nouns' diagnostic: each room of a type with a held-out noun named by
        // its usual noun and by the held-out one, and each room of another type by each of the
        // evaluation family's other nouns (which training says).
        let mut diag: Vec<(&str, usize, String)> = Vec::new();
        for facts in &f.facts {
            let held: Vec<&str> = HELD_OUT_NOUNS
                .iter()
                .filter(|(l, _)| *l == facts.label)
                .map(|&(_, h)| h)
                .collect();
            let nouns_of = benchmark::describe::family_nouns(facts.label, Wording::Evaluation);
            if held.is_empty() {
                for n in nouns_of.iter().skip(1) {
                    diag.push(("other evaluation nouns", facts.region, format!("the {n}")));
                }
            } else {
                diag.push((
                    "usual nouns of those types",
                    facts.region,
                    format!("the {}", room_nouns(facts.label)[0]),
                ));
                for h in held {
                    diag.push(("held-out nouns", facts.region, format!("the {h}")));
                }
            }
        }
        if !diag.is_empty() {
            let refs: Vec<&str> = diag.iter().map(|(_, _, t)| t.as_str()).collect();
            let probs = scorer.score_batch(&views, &refs)?;
            for ((row, region, _), p) in diag.iter().zip(&probs) {
                nouns
                    .entry(*row)
                    .or_default()
                    .add(p, &regions, *region, &label_of);
            }
        }
        // Phrases: the best of each kind for each room's view.
        let images = scorer.floor_embeddings(&views)?;
        let facts_of: BTreeMap<usize, &RoomFacts> = f.facts.iter().map(|r| (r.region, r)).collect();
        for (room, image) in views.rooms.iter().zip(images.iter()) {
            let Some(facts) = facts_of.get(&room.region) else {
                continue;
            };
            for kind in PhraseKind::ALL {
                let mut best: Option<(f32, usize)> = None;
                let mut of_kind = 0usize;
                let mut true_of = 0usize;
                for (i, (p, e)) in vocabulary.iter().zip(&phrase_emb).enumerate() {
                    if p.kind != kind {
                        continue;
                    }
                    of_kind += 1;
                    true_of += usize::from(p.is_true_of(facts));
                    let sim: f32 = image.iter().zip(e).map(|(a, b)| a * b).sum();
                    if best.is_none_or(|(s, _)| sim > s) {
                        best = Some((sim, i));
                    }
                }
                // A room with no object has no true object phrase: it is not counted there.
                if of_kind == 0 || (kind != PhraseKind::Type && true_of == 0) {
                    continue;
                }
                let m = phrases.entry(kind).or_default();
                m.rooms += 1;
                m.phrases = of_kind;
                m.chance += true_of as f64 / of_kind as f64;
                if let Some((_, i)) = best {
                    m.top_true += f64::from(u8::from(vocabulary[i].is_true_of(facts)));
                }
            }
        }
        bar.inc();
    }
    bar.finish();
    for m in sums.values_mut().chain(nouns.values_mut()) {
        m.finish();
    }
    for m in phrases.values_mut() {
        let n = m.rooms.max(1) as f64;
        m.top_true /= n;
        m.chance /= n;
    }
    let split = args.split.split.part().name();
    if args.output.json {
        let mut by_wording: BTreeMap<&str, BTreeMap<&str, &QueryMetrics>> = BTreeMap::new();
        for ((w, s), m) in &sums {
            by_wording.entry(w.name()).or_default().insert(s.name(), m);
        }
        let by_kind: BTreeMap<&str, &PhraseMetrics> =
            phrases.iter().map(|(k, m)| (k.name(), m)).collect();
        let v = serde_json::json!({
            "model": scorer.manifest().name,
            "backend": scorer.backend().to_string(),
            "split": split,
            "floors": ids.len(),
            "rooms": rooms_total,
            "logit_scale": scorer.manifest().logit_scale,
            "wordings": by_wording,
            "phrases": by_kind,
            "held_out_nouns": nouns,
        });
        super::println(&serde_json::to_string_pretty(&v)?)
    } else {
        let mut text = format!(
            "{} on {} ({}, logit scale {}): {} {split} floors, {} rooms\n",
            scorer.manifest().name,
            scorer.backend(),
            model.display(),
            scorer.manifest().logit_scale,
            ids.len(),
            rooms_total
        );
        let header = |first: &str, second: &str| {
            format!(
                "{first:11} {second:26} {:>7} {:>6} {:>6} {:>9} {:>6} {:>9} {:>6} {:>6} {:>6}\n",
                "queries",
                "top-1",
                "top-3",
                "room type",
                "chance",
                "p < 1e-4",
                "ECE",
                "top p",
                "NLL"
            )
        };
        let row = |first: &str, second: &str, m: &QueryMetrics| {
            let (r, c) = (&m.retrieval, &m.confidence);
            format!(
                "{first:11} {second:26} {:>7} {:>6.3} {:>6.3} {:>9.3} {:>6.3} {:>9.3} {:>6.3} {:>6.3} {:>6.3}\n",
                r.queries,
                r.top1,
                r.top3,
                r.room_type,
                r.chance,
                c.tiny,
                c.ece,
                c.top_probability,
                c.nll
            )
        };
        text.push_str(&header("wording", "setting"));
        for ((w, s), m) in &sums {
            text.push_str(&row(w.name(), s.name(), m));
        }
        text.push_str(&format!(
            "\nphrases: the most confident of {} phrases for each room's view\n",
            vocabulary.len()
        ));
        text.push_str(&format!(
            "{:9} {:>7} {:>8} {:>9} {:>7}\n",
            "kind", "rooms", "phrases", "top true", "chance"
        ));
        for (k, m) in &phrases {
            text.push_str(&format!(
                "{:9} {:>7} {:>8} {:>9.3} {:>7.3}\n",
                k.name(),
                m.rooms,
                m.phrases,
                m.top_true,
                m.chance
            ));
        }
        let held: Vec<&str> = HELD_OUT_NOUNS.iter().map(|(_, h)| *h).collect();
        text.push_str(&format!(
            "\nnouns: \"the <noun>\" (held out of training: {})\n",
            held.join(", ")
        ));
        text.push_str(&header("", "nouns"));
        for (name, m) in &nouns {
            text.push_str(&row("", name, m));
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
