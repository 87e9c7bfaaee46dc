//! `swpc render`: a top-down view of one region, or the map of a whole floor, as PNG.

use std::collections::BTreeMap;
use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use clap::Args;
use scenes::{Dataset, FloorId};
use sim::{TopDownScene, ViewConfig};

/// Arguments of `swpc render`.
#[derive(Debug, Args)]
pub struct RenderArgs {
    /// A scan folder (holding `house_segmentations/` and `region_segmentations/`).
    #[arg(long)]
    pub scene: PathBuf,
    /// The level (floor) of the scan.
    #[arg(long, default_value_t = 0)]
    pub level: usize,
    /// The region to view (its `.house` region index).
    #[arg(long, conflicts_with = "map", required_unless_present = "map")]
    pub region: Option<usize>,
    /// Render the whole floor instead of one region.
    #[arg(long)]
    pub map: bool,
    /// The PNG file to write.
    #[arg(long)]
    pub out: PathBuf,
    /// Image size in pixels: a region view's side (default 224), or the map's longer side
    /// (default 1024).
    #[arg(long)]
    pub size: Option<u32>,
}

/// Runs `swpc render`.
pub fn run(args: RenderArgs) -> Result<()> {
    let dataset = Dataset::open(&args.scene)
        .with_context(|| format!("opening the scene {}", args.scene.display()))?;
    let scans = dataset.scans();
    let [scan] = scans else {
        bail!(
            "{} holds {} scans; give one scan folder",
            args.scene.display(),
            scans.len()
        );
    };
    let id = FloorId {
        scan_id: scan.id.clone(),
        level: args.level,
    };
    let floor = dataset
        .load_floor(&id)
        .with_context(|| format!("loading floor {id}"))?;
    if let Some(region) = args.region
        && floor.region(region).is_none()
    {
        let known: Vec<String> = floor.regions.iter().map(|r| r.index.to_string()).collect();
        bail!(
            "floor {id} has no region {region} (its regions: {})",
            known.join(", ")
        );
    }
    let mut meshes = BTreeMap::new();
    for r in &floor.regions {
        let mesh = floor
            .region_mesh(r.index)
            .with_context(|| format!("reading the mesh of region {} of {id}", r.index))?;
        meshes.insert(r.index, mesh);
    }
    let mut config = ViewConfig::default();
    match (args.region, args.size) {
        (Some(_), Some(s)) => config.size_px = s,
        (None, Some(s)) => config.map_size_px = s,
        _ => {}
    }
    let scene = TopDownScene::new(&floor, &meshes, &config)
        .with_context(|| format!("preparing the meshes of {id}"))?;
    let image = match args.region {
        Some(region) => scene
            .render_region(region)
            .with_context(|| format!("region {region} has no view"))?,
        None => scene.render_map(),
    };
    image
        .write_png(&args.out)
        .with_context(|| format!("writing {}", args.out.display()))?;
    println!(
        "wrote {} ({} x {} px)",
        args.out.display(),
        image.width,
        image.height
    );
    Ok(())
}
