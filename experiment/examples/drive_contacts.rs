//! A diagnostic of the chair's driving on a run's test floors: every drive an episode can make
//! (from each episode start into every room, as the episodes drive, `benchmark::episode::
//! survey_floor`), every contact it makes classified by where it happened (doorway, corridor,
//! room, the room driven to), which part of the chair touched (its URDF collision shapes), at
//! what speed and in which phase of the drive, and every failed drive by its reason.
//!
//! ```sh
//! cargo run --release -p experiment --example drive_contacts -- runs/experiment \
//!     [contacts.jsonl] [clearance.png]
//! ```
//!
//! It reads the run folder's `run.json` (its configuration and test floors) and the dataset the
//! configuration names; with an argument ending in `.jsonl` it also writes one JSON line per
//! contact. It also prints the least footprint clearance of each drive (the chair's URDF
//! outline checked at every pose of its 10 Hz trace against the grid's distance field,
//! `agent::nav::FootprintCheck`) as a histogram, and draws it in 1 cm bins into an argument
//! ending in `.png` (`docs/clearance.png`).

use std::collections::BTreeMap;
use std::path::PathBuf;

use rayon::prelude::*;
use scenes::Dataset;
use sim::{WheelchairConfig, WheelchairModel};

use agent::nav::{ChairShape, Footprint, FootprintCheck};

use benchmark::episode::{FloorScene, SurveyDrive, contact_place, drive_config, survey_floor};
use experiment::ExperimentConfig;
use experiment::episodes::episode_config;
use experiment::layout::read_manifest;
use experiment::scoring::view_config;

/// One classified contact.
#[derive(Debug, Clone, serde::Serialize)]
struct Contact {
    floor: String,
    start_region: usize,
    room: usize,
    t_s: f64,
    x_m: f64,
    y_m: f64,
    yaw_rad: f64,
    speed_mps: f64,
    turn_radps: f64,
    phase: &'static str,
    part: String,
    place: &'static str,
    reached: bool,
}

/// Counts of a key, printed as a table with shares.
fn table(title: &str, counts: &BTreeMap<String, usize>) {
    let total: usize = counts.values().sum();
    println!("\n{title} ({total} contacts):");
    let mut rows: Vec<(&String, &usize)> = counts.iter().collect();
    rows.sort_by(|a, b| b.1.cmp(a.1).then(a.0.cmp(b.0)));
    for (k, n) in rows {
        println!(
            "  {k:<44} {n:>6}  {:>5.1}%",
            100.0 * *n as f64 / total.max(1) as f64
        );
    }
}

fn speed_bin(v: f64) -> String {
    let v = v.abs();
    let bin = if v < 0.05 {
        "< 0.05 m/s (standing, turning)"
    } else if v < 0.2 {
        "0.05-0.2 m/s"
    } else if v < 0.4 {
        "0.2-0.4 m/s"
    } else if v < 0.6 {
        "0.4-0.6 m/s"
    } else {
        ">= 0.6 m/s"
    };
    bin.to_string()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let run = PathBuf::from(args.next().unwrap_or_else(|| "runs/experiment".into()));
    let rest: Vec<PathBuf> = args.map(PathBuf::from).collect();
    let ends = |ext: &str| {
        rest.iter()
            .find(|p| p.extension().is_some_and(|e| e == ext))
            .cloned()
    };
    let jsonl = ends("jsonl");
    let png = ends("png");
    if let Some(other) = rest
        .iter()
        .find(|p| Some(*p) != jsonl.as_ref() && Some(*p) != png.as_ref())
    {
        return Err(format!(
            "{}: expected a .jsonl file for the contacts or a .png file for the figure",
            other.display()
        )
        .into());
    }
    let manifest = read_manifest(&run)?;
    let config = ExperimentConfig::from_toml(&manifest.config, "run.json")?;
    let dataset = Dataset::open(&config.data.dir)?;
    let episodes = episode_config(&config);
    let chair = WheelchairModel::from_file(&episodes.urdf, &WheelchairConfig::default())?;
    let parts = chair.parts();
    let floors: Vec<_> = dataset
        .floors()?
        .into_iter()
        .filter(|f| manifest.test_floors.contains(&f.to_string()))
        .collect();
    let view = view_config(&config);
    let shape = ChairShape::from_outline(&chair.outline())?;
    /// One floor's contacts, drives and least clearances.
    type FloorSurvey = (Vec<Contact>, Vec<SurveyDrive>, Vec<f64>, usize);
    type Surveyed = (
        String,
        Result<Vec<Contact>, String>,
        Vec<SurveyDrive>,
        Vec<f64>,
        usize,
    );
    let arrive_depth_m = drive_config(&episodes, &chair).arrive_depth_m;
    let surveyed: Vec<Surveyed> = floors
        .par_iter()
        .map(|id| {
            let run = || -> Result<FloorSurvey, String> {
                let scene = FloorScene::load(&dataset, id, &view).map_err(|e| e.to_string())?;
                let drives = survey_floor(&scene, &episodes, &chair).map_err(|e| {
                    let mut s = e.to_string();
                    let mut src = std::error::Error::source(&e);
                    while let Some(c) = src {
                        s.push_str(&format!(": {c}"));
                        src = c.source();
                    }
                    s
                })?;
                let mut contacts = Vec::new();
                for d in &drives {
                    for c in &d.outcome.contacts {
                        let (s, co) = c.pose.yaw_rad.sin_cos();
                        for (k, part) in parts.iter().enumerate() {
                            if c.parts & (1 << k) == 0 {
                                continue;
                            }
                            let cx = 0.5 * (part.min_m[0] + part.max_m[0]);
                            let cy = 0.5 * (part.min_m[1] + part.max_m[1]);
                            let at = [c.pose.x_m + co * cx - s * cy, c.pose.y_m + s * cx + co * cy];
                            contacts.push(Contact {
                                floor: id.to_string(),
                                start_region: d.start_region,
                                room: d.room,
                                t_s: c.t_s,
                                x_m: c.pose.x_m,
                                y_m: c.pose.y_m,
                                yaw_rad: c.pose.yaw_rad,
                                speed_mps: c.speed_mps,
                                turn_radps: c.turn_radps,
                                phase: c.phase.name(),
                                part: part.name.clone(),
                                place: contact_place(&scene, d.room, at).name(),
                                reached: d.outcome.reached,
                            });
                        }
                    }
                }
                let grid = scene
                    .grid(&episodes.world, &episodes.grid)
                    .map_err(|e| e.to_string())?;
                let check = FootprintCheck::new(&grid, &shape)
                    .ok_or_else(|| "the grid has no clearance field".to_string())?;
                let least: Vec<f64> = drives
                    .iter()
                    .map(|d| {
                        d.outcome
                            .trace
                            .iter()
                            .map(|p| check.clearance_m(sim::Pose2::new(p.x_m, p.y_m, p.yaw_rad)))
                            .fold(f64::INFINITY, f64::min)
                    })
                    .collect();
                // Drives that reached the room with the whole chair in it, short of the
                // arrival depth: as far in as the chair fits.
                let shallow = drives
                    .iter()
                    .filter(|d| {
                        let p = d.outcome.final_pose;
                        d.outcome.reached
                            && scene
                                .floor
                                .regions
                                .iter()
                                .find(|r| r.index == d.room)
                                .and_then(|r| Footprint::new(&r.footprint).ok())
                                .is_some_and(|f| f.depth_m([p.x_m, p.y_m]) < arrive_depth_m)
                    })
                    .count();
                Ok((contacts, drives, least, shallow))
            };
            match run() {
                Ok((c, d, l, n)) => (id.to_string(), Ok(c), d, l, n),
                Err(e) => (id.to_string(), Err(e), Vec::new(), Vec::new(), 0),
            }
        })
        .collect();

    let mut all = Vec::new();
    let mut drives = 0usize;
    let mut touching = 0usize;
    let mut starts = 0u64;
    let mut driven_m = 0.0;
    let mut failures: BTreeMap<String, usize> = BTreeMap::new();
    let mut failed_floors = 0;
    let mut least_all: Vec<f64> = Vec::new();
    let mut shallow_all = 0;
    for (floor, contacts, ds, least, shallow) in &surveyed {
        least_all.extend(least);
        shallow_all += shallow;
        match contacts {
            Ok(c) => all.extend(c.iter().cloned()),
            Err(e) => {
                failed_floors += 1;
                eprintln!("{floor}: {e}");
            }
        }
        for d in ds {
            drives += 1;
            touching += usize::from(d.outcome.collisions > 0);
            starts += d.outcome.collisions;
            driven_m += d.outcome.path_length_m;
            let reason = match d.outcome.failure {
                None => "reached".to_string(),
                Some(f) => format!("{f:?}"),
            };
            *failures.entry(reason).or_default() += 1;
        }
    }
    println!(
        "{} test floors ({failed_floors} failed), {drives} drives, {touching} with a contact, \
         {starts} contact starts, {:.2} per 100 m over {:.0} m",
        surveyed.len(),
        100.0 * starts as f64 / driven_m.max(1e-9),
        driven_m
    );
    println!("\nDrives by outcome:");
    for (k, n) in &failures {
        println!("  {k:<20} {n:>6}");
    }
    println!(
        "  of those reached, {shallow_all} with the whole chair in the room short of the \
         arrival depth ({arrive_depth_m} m): as far in as it fits"
    );
    println!("\nFailed drives (floor, start region -> room: reason, replans, metres driven):");
    for (floor, _, ds, _, _) in &surveyed {
        for d in ds.iter().filter(|d| !d.outcome.reached) {
            println!(
                "  {floor} {} -> {}: {:?}, {}, {:.1}",
                d.start_region,
                d.room,
                d.outcome.failure,
                d.outcome.replans,
                d.outcome.path_length_m
            );
        }
    }
    println!("\nLeast footprint clearance along each drive's trace (a lower bound):");
    let edges = [f64::NEG_INFINITY, 0.0, 0.02, 0.05, 0.1, 0.2, f64::INFINITY];
    for w in edges.windows(2) {
        let n = least_all.iter().filter(|&&c| c >= w[0] && c < w[1]).count();
        println!(
            "  [{:>5}, {:>5}) m {n:>6}  {:>5.1}%",
            w[0],
            w[1],
            100.0 * n as f64 / least_all.len().max(1) as f64
        );
    }
    if let Some(png) = &png {
        experiment::figures::clearance_histogram(png, &least_all)?;
        println!("  drawn in {}", png.display());
    }
    let count = |f: &dyn Fn(&Contact) -> String| {
        let mut m: BTreeMap<String, usize> = BTreeMap::new();
        for c in &all {
            *m.entry(f(c)).or_default() += 1;
        }
        m
    };
    table("Contacts by place", &count(&|c| c.place.to_string()));
    table("Contacts by part", &count(&|c| c.part.clone()));
    table("Contacts by phase", &count(&|c| c.phase.to_string()));
    table("Contacts by speed", &count(&|c| speed_bin(c.speed_mps)));
    table(
        "Contacts by place and phase",
        &count(&|c| format!("{} / {}", c.place, c.phase)),
    );
    table(
        "Contacts by place and part",
        &count(&|c| format!("{} / {}", c.place, c.part)),
    );
    table(
        "Contacts by drive result",
        &count(&|c| {
            if c.reached {
                "reached".into()
            } else {
                "failed".into()
            }
        }),
    );
    if let Some(path) = jsonl {
        let mut text = String::new();
        for c in &all {
            text.push_str(&serde_json::to_string(c)?);
            text.push('\n');
        }
        std::fs::write(&path, text)?;
        println!("\n{} contacts written to {}", all.len(), path.display());
    }
    Ok(())
}
