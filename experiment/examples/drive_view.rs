//! One drive drawn from above, close up: the occupancy grid (obstacles black, cells the chair's
//! reference point may not stand on grey), the room's footprint (blue), its goal cells (green),
//! every plan (thin, one colour each) and the chair's outline along its trace (every second,
//! orange; the last pose red). A diagnostic for looking at a drive that failed.
//!
//! ```sh
//! cargo run --release -p experiment --example drive_view -- runs/experiment \
//!     synth-s0-h0015/level1 55 drive.png [PIXELS_PER_METRE]
//! ```
//!
//! The chair starts where an episode whose target is the room starts
//! (`FloorScene::start_pose`) and drives as the episodes drive (`benchmark::episode::
//! drive_config`); the outcome is printed.

use std::path::PathBuf;

use plotters::prelude::*;
use scenes::Dataset;
use sim::{WheelchairConfig, WheelchairModel};

use agent::nav::{ChairShape, Footprint, RoomGoal, drive_to_room_with, grid_clearance};
use benchmark::episode::{FloorScene, drive_config};
use experiment::ExperimentConfig;
use experiment::episodes::episode_config;
use experiment::layout::read_manifest;
use experiment::scoring::view_config;

/// Pixels per metre unless told.
const SCALE: f64 = 60.0;
/// Room around what is drawn, metres.
const PAD_M: f64 = 1.0;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (run, floor, room, png, scale) = match args.as_slice() {
        [run, floor, room, png] => (run, floor, room, png, SCALE),
        [run, floor, room, png, scale] => (
            run,
            floor,
            room,
            png,
            scale
                .parse()
                .ok()
                .filter(|s: &f64| *s > 0.0 && *s <= 400.0)
                .ok_or_else(|| format!("{scale}: expected pixels per metre, 1 to 400"))?,
        ),
        _ => {
            return Err(
                "usage: drive_view RUN_FOLDER SCAN/levelN ROOM OUT.png [PIXELS_PER_METRE]".into(),
            );
        }
    };
    let room: usize = room
        .parse()
        .map_err(|_| format!("{room}: expected a region index"))?;
    let manifest = read_manifest(&PathBuf::from(run))?;
    let config = ExperimentConfig::from_toml(&manifest.config, "run.json")?;
    let dataset = Dataset::open(&config.data.dir)?;
    let episodes = episode_config(&config);
    let chair = WheelchairModel::from_file(&episodes.urdf, &WheelchairConfig::default())?;
    let id = dataset
        .floors()?
        .into_iter()
        .find(|f| f.to_string() == *floor)
        .ok_or_else(|| format!("{floor}: no such floor in {}", config.data.dir.display()))?;
    let scene = FloorScene::load(&dataset, &id, &view_config(&config))?;
    let grid = scene.grid(&episodes.world, &episodes.grid)?;
    let drive = drive_config(&episodes, &chair);
    let region = scene
        .floor
        .regions
        .iter()
        .find(|r| r.index == room)
        .ok_or_else(|| format!("{floor}: no region {room}"))?;
    let footprint = Footprint::new(&region.footprint)?;
    let (_, start) = scene
        .start_pose(&grid, room, &drive)
        .ok_or("no start pose on this floor")?;
    let mut world = scene.world(&episodes.world)?;
    world.spawn_model(&chair, start)?;
    let clearance = grid_clearance(&grid, &drive.planner);
    let out = drive_to_room_with(&mut world, &grid, clearance, &footprint, &drive, false)?;
    println!(
        "reached {} failure {:?} replans {} path {:.2} m time {:.1} s collisions {}",
        out.reached, out.failure, out.replans, out.path_length_m, out.sim_time_s, out.collisions
    );
    let goal = RoomGoal::with_room_to_turn(
        &grid,
        footprint.clone(),
        drive.room_margin_m,
        drive.turn_clearance_m(),
    )?;
    let shape = ChairShape::from_outline(&chair.outline())?;

    // What is drawn: the room and the trace, padded.
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    let mut grow = |p: [f64; 2]| {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k] - PAD_M);
            hi[k] = hi[k].max(p[k] + PAD_M);
        }
    };
    region.footprint.iter().for_each(|&p| grow(p));
    out.trace.iter().for_each(|p| grow([p.x_m, p.y_m]));
    let size = (
        ((hi[0] - lo[0]) * scale).ceil() as u32,
        ((hi[1] - lo[1]) * scale).ceil() as u32,
    );
    let px = |p: [f64; 2]| -> (i32, i32) {
        (
            ((p[0] - lo[0]) * scale).round() as i32,
            ((hi[1] - p[1]) * scale).round() as i32,
        )
    };
    let mut buf = vec![255u8; size.0 as usize * size.1 as usize * 3];
    let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
    let s = grid.cell_size_m();
    let half = 0.5 * s;
    for iy in 0..grid.height() {
        for ix in 0..grid.width() {
            let c = grid.cell_to_world(ix, iy);
            if c[0] < lo[0] || c[0] > hi[0] || c[1] < lo[1] || c[1] > hi[1] {
                continue;
            }
            let colour = if grid.is_obstacle(ix, iy) {
                BLACK
            } else if !grid.is_free(ix, iy) {
                RGBColor(200, 200, 200)
            } else {
                continue;
            };
            root.draw(&Rectangle::new(
                [
                    px([c[0] - half, c[1] + half]),
                    px([c[0] + half, c[1] - half]),
                ],
                colour.filled(),
            ))?;
        }
    }
    for &(ix, iy) in goal.goals().cells() {
        let c = grid.cell_to_world(ix, iy);
        root.draw(&Circle::new(px(c), 2, RGBColor(44, 160, 44).filled()))?;
    }
    let mut ring: Vec<(i32, i32)> = region.footprint.iter().map(|&p| px(p)).collect();
    ring.push(ring[0]);
    root.draw(&PathElement::new(
        ring,
        RGBColor(31, 119, 180).stroke_width(3),
    ))?;
    for (k, plan) in out.plans.iter().enumerate() {
        let colour = Palette99::pick(k).mix(0.9);
        root.draw(&PathElement::new(
            plan.iter().map(|&p| px(p)).collect::<Vec<_>>(),
            colour.stroke_width(2),
        ))?;
    }
    let outline = |x: f64, y: f64, yaw: f64| -> Vec<(i32, i32)> {
        let (sn, cs) = yaw.sin_cos();
        let mut v: Vec<(i32, i32)> = shape
            .polygon_m()
            .iter()
            .map(|q| px([x + cs * q[0] - sn * q[1], y + sn * q[0] + cs * q[1]]))
            .collect();
        v.push(v[0]);
        v
    };
    let mut next_s = 0.0;
    for p in &out.trace {
        if p.t_s >= next_s {
            root.draw(&PathElement::new(
                outline(p.x_m, p.y_m, p.yaw_rad),
                RGBColor(255, 127, 14).mix(0.6).stroke_width(1),
            ))?;
            next_s = p.t_s + 1.0;
        }
    }
    root.draw(&PathElement::new(
        out.trace
            .iter()
            .map(|p| px([p.x_m, p.y_m]))
            .collect::<Vec<_>>(),
        RED.stroke_width(1),
    ))?;
    let f = out.final_pose;
    root.draw(&PathElement::new(
        outline(f.x_m, f.y_m, f.yaw_rad),
        RED.stroke_width(3),
    ))?;
    root.present()?;
    drop(root);
    let image = sim::RgbImage {
        width: size.0,
        height: size.1,
        pixels: buf,
    };
    atomicio::write(std::path::Path::new(png), &image.to_png()?)?;
    println!("wrote {png}");
    Ok(())
}
