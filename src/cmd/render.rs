//! `swpc render`: a top-down view of one region, or the map of a whole floor, as PNG.

use std::collections::BTreeMap;
use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use clap::Args;
use experiment::figures::{MapLabel, label_map};
use sim::{TopDownScene, ViewConfig};

use super::args::SceneArgs;

/// Arguments of `swpc render`.
#[derive(Debug, Args)]
pub struct RenderArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// The region to view (its `.house` region index).
    #[arg(long, conflicts_with = "map", required_unless_present = "map", value_parser = super::args::whole::<usize>)]
    pub region: Option<usize>,
    /// Render the whole floor instead of one region.
    #[arg(long)]
    pub map: bool,
    /// The PNG file to write.
    #[arg(long)]
    pub out: PathBuf,
    /// Image size in pixels, 1 to 16384: a region view's side (default 224), or the map's
    /// longer side (default 1024).
    #[arg(long, value_parser = super::args::pixels)]
    pub size: Option<u32>,
    /// With `--map`: leave out the labels (each room's region number and type, written at its
    /// centre), as the agent's recordings show the map.
    #[arg(long, requires = "map")]
    pub no_labels: bool,
}

/// Runs `swpc render`.
pub fn run(args: RenderArgs) -> Result<()> {
    // The bytes are PNG's whatever the name says: a name that says otherwise is refused, so
    // that no viewer is handed PNG bytes as JPEG.
    let png = args
        .out
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("png"));
    if !png {
        bail!(
            "--out {}: swpc render writes PNG images; name the file with .png",
            args.out.display()
        );
    }
    if let Some(parent) = args.out.parent()
        && !parent.as_os_str().is_empty()
        && !parent.is_dir()
    {
        bail!(
            "--out {}: {} is not a folder",
            args.out.display(),
            parent.display()
        );
    }
    let (dataset, id) = super::open_one_scan(&args.scene.scene, args.scene.level)?;
    let floor = dataset
        .load_floor(&id)
        .with_context(|| format!("loading floor {id}"))?;
    if let Some(region) = args.region
        && floor.region(region).is_none()
    {
        let known: Vec<String> = floor.regions.iter().map(|r| r.index.to_string()).collect();
        bail!(
            "--region {region}: floor {id} has no region {region} (its regions: {})",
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
        None if args.no_labels => scene.render_map(),
        None => {
            let frame = scene.map_frame();
            let labels: Vec<MapLabel> = floor
                .regions
                .iter()
                .filter_map(|r| {
                    let c = r.centroid_xy();
                    let (col, row) = frame.world_to_pixel(c[0], c[1])?;
                    Some(MapLabel {
                        at_px: (col as i32, row as i32),
                        // The first of a label's names ("porch" of "porch/terrace/deck/driveway").
                        text: format!(
                            "{}\n{}",
                            r.index,
                            r.label.name().split('/').next().unwrap_or_default()
                        ),
                    })
                })
                .collect();
            label_map(&scene.render_map(), &labels).context("labelling the map")?
        }
    };
    image
        .write_png(&args.out)
        .with_context(|| format!("writing {}", args.out.display()))?;
    super::println(&format!(
        "wrote {} ({} x {} px)",
        args.out.display(),
        image.width,
        image.height
    ))
}
