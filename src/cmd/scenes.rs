//! `swpc scenes ...`: generate and inspect scenes.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::Subcommand;
use scenes::{House, Loaded};
use serde::Serialize;

mod generate;

/// Subcommands of `swpc scenes`.
#[derive(Debug, Subcommand)]
pub enum ScenesCommand {
    /// Print a summary of a scan folder or `.house` file.
    Info(InfoArgs),
    /// Generate synthetic houses in the Matterport3D layout.
    Generate(generate::GenerateArgs),
}

/// Arguments of `swpc scenes info`.
#[derive(Debug, clap::Args)]
pub struct InfoArgs {
    /// A scan folder (official or unzipped download layout) or a `.house` file.
    pub path: PathBuf,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Runs a `swpc scenes` subcommand.
pub fn run(cmd: ScenesCommand) -> Result<()> {
    match cmd {
        ScenesCommand::Info(args) => info(&args),
        ScenesCommand::Generate(args) => generate::run(&args),
    }
}

/// The summary `swpc scenes info --json` prints.
#[derive(Debug, Serialize)]
struct Info {
    scan_id: String,
    levels: Vec<LevelInfo>,
    objects: usize,
    categories: usize,
    regions: usize,
    portals: usize,
    /// What the `.house` file holds that the reader accepted but left out or filled in.
    warnings: Vec<WarningInfo>,
}

/// One warning of the reader: the `.house` file's line and what (the file is the one given).
#[derive(Debug, Serialize)]
struct WarningInfo {
    line: usize,
    message: String,
}

#[derive(Debug, Serialize)]
struct LevelInfo {
    index: usize,
    regions: Vec<RegionInfo>,
    portals: usize,
}

#[derive(Debug, Serialize)]
struct RegionInfo {
    index: usize,
    label: String,
    label_name: String,
    area_m2: f64,
    objects: usize,
    height_m: f64,
    /// The names of its objects' categories, most frequent first ("chair x4", "table").
    object_names: Vec<String>,
}

/// The category names of `objects`, each once with its count, most frequent first (ties by
/// name); objects without a category are left out.
fn object_names<'a>(objects: impl Iterator<Item = &'a scenes::Object>) -> Vec<String> {
    let mut counts: std::collections::BTreeMap<&str, usize> = std::collections::BTreeMap::new();
    for o in objects {
        if let Some(c) = &o.category {
            *counts.entry(c.name.as_str()).or_default() += 1;
        }
    }
    let mut v: Vec<(&str, usize)> = counts.into_iter().collect();
    v.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(b.0)));
    v.into_iter()
        .map(|(name, n)| {
            if n > 1 {
                format!("{name} x{n}")
            } else {
                name.to_string()
            }
        })
        .collect()
}

/// Loads the house a path names, with the reader's warnings: a `.house` file, or a folder
/// holding exactly one scan.
fn load(path: &Path) -> Result<Loaded<House>> {
    super::check_input(&path.display().to_string(), path)?;
    if path.is_file() {
        return scenes::dataset::load_house_file_with_warnings(path)
            .with_context(|| format!("reading {}", path.display()));
    }
    let dataset = scenes::Dataset::open(path)?;
    let scans = dataset.scans();
    match scans {
        [scan] => Ok(dataset.load_house_with_warnings(&scan.id)?),
        _ => bail!(
            "{} holds {} scans ({}, ...); give one scan folder or .house file",
            path.display(),
            scans.len(),
            scans.first().map(|s| s.id.as_str()).unwrap_or_default()
        ),
    }
}

fn summarise(house: &House, warnings: Vec<WarningInfo>) -> Info {
    let levels = house
        .floors()
        .into_iter()
        .map(|floor| LevelInfo {
            index: floor.level.index,
            regions: floor
                .regions
                .iter()
                .map(|r| RegionInfo {
                    index: r.index,
                    label: r.label.code().to_owned(),
                    label_name: r.label.name().to_owned(),
                    area_m2: r.area_m2(),
                    objects: floor.objects.iter().filter(|o| o.region == r.index).count(),
                    height_m: r.height_m,
                    object_names: object_names(
                        floor.objects.iter().filter(|o| o.region == r.index),
                    ),
                })
                .collect(),
            portals: floor.portals.len(),
        })
        .collect();
    Info {
        scan_id: house.scan_id.clone(),
        levels,
        objects: house.objects.len(),
        categories: house.categories.len(),
        regions: house.regions.len(),
        portals: house.portals.len(),
        warnings,
    }
}

fn text(info: &Info) -> String {
    let mut s = String::new();
    // Writing to a String cannot fail.
    let _ = writeln!(
        s,
        "scan {}: {} level(s), {} region(s), {} portal(s), {} object(s), {} categories",
        info.scan_id,
        info.levels.len(),
        info.regions,
        info.portals,
        info.objects,
        info.categories
    );
    for level in &info.levels {
        let _ = writeln!(
            s,
            "\nlevel {}: {} region(s), {} portal(s)",
            level.index,
            level.regions.len(),
            level.portals
        );
        let _ = writeln!(
            s,
            "  {:>6}  {:<5}  {:<28}  {:>9}  {:>8}  {:>7}  what is in it",
            "region", "label", "name", "area_m2", "height_m", "objects"
        );
        for r in &level.regions {
            let _ = writeln!(
                s,
                "  {:>6}  {:<5}  {:<28}  {:>9.2}  {:>8.2}  {:>7}  {}",
                r.index,
                r.label,
                r.label_name,
                r.area_m2,
                r.height_m,
                r.objects,
                r.object_names.join(", ")
            );
        }
    }
    s
}

fn info(args: &InfoArgs) -> Result<()> {
    let Loaded {
        value: house,
        warnings,
    } = load(&args.path)?;
    // Warnings go to stderr, so that the summary on stdout stays what it was; JSON holds them
    // too, by line (the file is the one given).
    for w in &warnings {
        eprintln!("warning: {w}");
    }
    let warnings = warnings
        .iter()
        .map(|w| WarningInfo {
            line: w.line,
            message: w.kind.to_string(),
        })
        .collect();
    let info = summarise(&house, warnings);
    if args.json {
        super::println(&serde_json::to_string_pretty(&info)?)
    } else {
        super::print(&text(&info))
    }
}
