//! Renders the documentation images from a generated floor: a 224 px view of a bedroom and a
//! small map of the whole floor (and the floor's occupancy grid, for inspection).
//!
//! `cargo run -p sim --example docs_views -- DATA_DIR OUT_DIR`: DATA_DIR holds scans written by
//! `swpc scenes generate --out DATA_DIR --houses 2 --seed 0`; when it holds none, the same call
//! of the generator writes them first.

use std::collections::BTreeMap;
use std::error::Error;
use std::path::PathBuf;

use scenes::{Dataset, RegionLabel};
use sim::{GridConfig, OccupancyGrid, TopDownScene, ViewConfig, WorldConfig};

fn main() -> Result<(), Box<dyn Error>> {
    let mut args = std::env::args().skip(1);
    let data = PathBuf::from(args.next().ok_or("usage: docs_views DATA_DIR OUT_DIR")?);
    let out = PathBuf::from(args.next().ok_or("usage: docs_views DATA_DIR OUT_DIR")?);
    let dataset = match Dataset::open(&data) {
        Ok(d) => d,
        Err(_) => {
            scenes::synth::generate_dataset(&data, 2, 0, &scenes::synth::SynthConfig::default())?;
            Dataset::open(&data)?
        }
    };
    // The first floor with a bedroom.
    for id in dataset.floors()? {
        let floor = dataset.load_floor(&id)?;
        let Some(bedroom) = floor
            .regions
            .iter()
            .find(|r| r.label == RegionLabel::Bedroom)
        else {
            continue;
        };
        let mut meshes = BTreeMap::new();
        for r in &floor.regions {
            meshes.insert(r.index, floor.region_mesh(r.index)?);
        }
        let config = ViewConfig {
            map_size_px: 640,
            ..ViewConfig::default()
        };
        let scene = TopDownScene::new(&floor, &meshes, &config)?;
        std::fs::create_dir_all(&out)?;
        let view = scene
            .render_region(bedroom.index)
            .ok_or("the bedroom has no view")?;
        view.write_png(&out.join("view_bedroom.png"))?;
        scene.render_map().write_png(&out.join("floor_map.png"))?;
        let grid = OccupancyGrid::from_floor(
            &floor,
            &meshes,
            &WorldConfig::default(),
            &GridConfig::default(),
        )?;
        grid.to_image()
            .write_png(&std::env::temp_dir().join("swpc_floor_grid.png"))?;
        println!(
            "{id}: bedroom is region {} ({} regions, {} triangles drawn); grid {} x {} cells, {} free",
            bedroom.index,
            floor.regions.len(),
            scene.triangle_count(),
            grid.width(),
            grid.height(),
            grid.free_count()
        );
        return Ok(());
    }
    Err("no generated floor has a bedroom".into())
}
