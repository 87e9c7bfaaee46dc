//! The Rerun recorder: an episode as a `.rrd` file.
//!
//! Entity layout (all in metres, z up, on the `sim_time` timeline in seconds):
//!
//! | entity | archetype | when |
//! | --- | --- | --- |
//! | `world` | ViewCoordinates (right-handed, z up) | static |
//! | `world/floor/rooms` | LineStrips3D: room footprints with labels | static |
//! | `world/floor/map` | Mesh3D: the map image as a textured quad | static |
//! | `world/chair` | Transform3D: the chair's pose | each pose |
//! | `world/chair/body`, `world/chair/heading` | Boxes3D, Arrows3D: the chair's shape | static |
//! | `world/trajectory` | LineStrips3D: the path travelled so far | every `trajectory_period_s` |
//! | `world/plan` | LineStrips3D: the planned path | each plan |
//! | `world/collisions` | Points3D: every collision so far | each collision |
//! | `map/image` | EncodedImage (PNG): the floor map, seen from above | static |
//! | `map/set` | LineStrips2D: the set's rooms, outlined and named | each decision |
//! | `map/plan`, `map/trajectory`, `map/collisions` | the same as in `world`, in map pixels | as in `world` |
//! | `map/chair` | Points2D and Arrows2D: the chair and its heading | each pose |
//! | `chair/speed_mps` | Scalars: forward speed | each pose with a velocity |
//! | `views/region_<k>` | EncodedImage (PNG): room k's view | each decision |
//! | `decision/scores` | BarChart: probability by region index | each decision |
//! | `decision/set` | TextDocument (markdown): the set | each decision |
//! | `dialogue` | TextLog: instruction, set, questions, answers, collisions, outcome | as they happen |
//! | `outcome` | TextDocument (markdown) | at the end |
//! | `episode` | TextDocument (markdown): scan, level, rooms | static |
//!
//! The `map/` entities exist only when the floor event carries a map image; they draw the episode
//! over it in its pixels (x right, y down), so that the layout can show the floor from above
//! without a camera setting. A blueprint stored in the file lays out what a person reads at a
//! glance: the map from above with the chair, its plan and its trajectory (the 3D scene in a
//! second tab); the views of the candidate rooms only (the set's, at most
//! `max_candidate_views`; every view is in the file, for other layouts); the bar chart, the set,
//! the outcome and the dialogue log. The time panel follows the latest data, so the viewer
//! opens at the end of the episode, where every panel has something to show.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::path::Path;

use episode_events::{
    ChairShape, Collision, ConformalSet, DialogueTurn, EpisodeEvent, EpisodeSink, EventChecker,
    FloorMap, FloorPlan, Outcome, Pose, RegionScore, RoomView, SinkError,
};
use rerun::blueprint::components::{PanelState, PlayState};
use rerun::blueprint::{
    BarChartView, Blueprint, BlueprintActivation, BlueprintPanel, ContainerLike, Grid, Horizontal,
    SelectionPanel, Spatial2DView, Spatial3DView, Tabs, TextDocumentView, TextLogView, TimePanel,
    Vertical,
};
use rerun::{RecordingStream, RecordingStreamBuilder};

const SINK: &str = "rerun";

/// The timeline every timed entity is logged on.
pub const TIMELINE: &str = "sim_time";

/// How the Rerun recorder draws an episode.
#[derive(Debug, Clone, PartialEq)]
pub struct RerunConfig {
    /// The application id the viewer groups recordings by. Default `"swpc"`.
    pub application_id: String,
    /// Least distance between two kept points of the travelled trajectory, metres; nearer poses
    /// only move the chair. Default 0.02.
    pub trajectory_min_step_m: f64,
    /// Simulated time between two logs of the travelled trajectory, seconds (it is also logged
    /// at the end). Default 0.2.
    pub trajectory_period_s: f64,
    /// Height above the room's floor at which paths and footprints are drawn, metres.
    /// Default 0.02.
    pub line_lift_m: f64,
    /// Most room views the layout shows: the set's rooms in the method's order (the top-scored
    /// rooms when the set is empty), then the chosen room if it is not among them. Default 6.
    pub max_candidate_views: usize,
}

impl Default for RerunConfig {
    fn default() -> Self {
        RerunConfig {
            application_id: "swpc".into(),
            trajectory_min_step_m: 0.02,
            trajectory_period_s: 0.2,
            line_lift_m: 0.02,
            max_candidate_views: 6,
        }
    }
}

/// Writes an episode to a Rerun `.rrd` file.
pub struct RerunSink {
    // Declared before `file`, so that on drop the stream is closed before the temporary file
    // is removed.
    rec: RecordingStream,
    config: RerunConfig,
    checker: EventChecker,
    labels: BTreeMap<usize, String>,
    /// Each region's footprint, metres (for outlining the set on the map).
    footprints: BTreeMap<usize, Vec<[f64; 2]>>,
    /// The map image's top-left corner (metres) and metres per pixel, when there is a map.
    map_px: Option<([f64; 2], f64)>,
    /// The chair's half length, metres (the heading arrow on the map).
    chair_half_length_m: f64,
    floor_z: f64,
    trajectory: Vec<[f32; 3]>,
    trajectory_logged_s: Option<f64>,
    trajectory_dirty: bool,
    collisions: Vec<[f32; 3]>,
    view_regions: BTreeSet<usize>,
    /// The latest scores, highest first (the candidates of an empty set).
    ranked: Vec<usize>,
    /// The latest set's regions, in the method's order.
    set_regions: Vec<usize>,
    /// The room the episode drove to.
    chosen: Option<usize>,
    file: crate::atomic::TempFile,
}

impl std::fmt::Debug for RerunSink {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RerunSink")
            .field("path", &self.file.dest())
            .finish_non_exhaustive()
    }
}

fn backend(path: &Path, e: impl std::error::Error + Send + Sync + 'static) -> SinkError {
    SinkError::Backend {
        sink: SINK,
        path: path.to_path_buf(),
        source: Box::new(e),
    }
}

impl RerunSink {
    /// Starts a recording that will be written to `path` when finished.
    pub fn create(path: &Path, config: RerunConfig) -> Result<RerunSink, SinkError> {
        let file = crate::atomic::TempFile::new(SINK, path)?;
        let app_id = rerun::ApplicationId::try_from(config.application_id.clone())
            .map_err(|e| backend(path, e))?;
        let rec = RecordingStreamBuilder::new(app_id)
            .save(file.path())
            .map_err(|e| backend(path, e))?;
        // Only simulated time matters for replay; wall-clock and tick timelines would just add
        // noise that differs between runs.
        rec.set_log_time_enabled(false);
        rec.set_log_tick_enabled(false);
        Ok(RerunSink {
            rec,
            config,
            checker: EventChecker::new(SINK),
            labels: BTreeMap::new(),
            footprints: BTreeMap::new(),
            map_px: None,
            chair_half_length_m: 0.5,
            floor_z: 0.0,
            trajectory: Vec::new(),
            trajectory_logged_s: None,
            trajectory_dirty: false,
            collisions: Vec::new(),
            view_regions: BTreeSet::new(),
            ranked: Vec::new(),
            set_regions: Vec::new(),
            chosen: None,
            file,
        })
    }

    fn err(&self, e: impl std::error::Error + Send + Sync + 'static) -> SinkError {
        backend(self.file.dest(), e)
    }

    fn log(&self, path: &str, a: &impl rerun::AsComponents) -> Result<(), SinkError> {
        self.rec.log(path, a).map_err(|e| self.err(e))
    }

    fn log_static(&self, path: &str, a: &impl rerun::AsComponents) -> Result<(), SinkError> {
        self.rec.log_static(path, a).map_err(|e| self.err(e))
    }

    fn text(&self, level: &str, text: String) -> Result<(), SinkError> {
        self.log(
            "dialogue",
            &rerun::TextLog::new(text).with_level(rerun::TextLogLevel::from(level)),
        )
    }

    fn label(&self, region: usize) -> String {
        self.labels
            .get(&region)
            .map_or_else(|| format!("region {region}"), |l| format!("{l} ({region})"))
    }

    fn lift(&self) -> f32 {
        (self.floor_z + self.config.line_lift_m) as f32
    }

    /// World (x, y) metres to map pixels, when there is a map.
    fn to_px(&self, x_m: f64, y_m: f64) -> Option<[f32; 2]> {
        let ([x0, y0], mpp) = self.map_px?;
        Some([((x_m - x0) / mpp) as f32, ((y0 - y_m) / mpp) as f32])
    }

    /// A path in map pixels; empty without a map.
    fn path_px(&self, points_m: impl IntoIterator<Item = [f64; 2]>) -> Vec<[f32; 2]> {
        points_m
            .into_iter()
            .filter_map(|[x, y]| self.to_px(x, y))
            .collect()
    }

    /// Map pixels per metre (1 without a map, where nothing is drawn on it).
    fn px_per_m(&self) -> f32 {
        self.map_px.map_or(1.0, |(_, mpp)| (1.0 / mpp) as f32)
    }

    fn floor(&mut self, floor: &FloorPlan, map: Option<&FloorMap<'_>>) -> Result<(), SinkError> {
        self.log_static("world", &rerun::ViewCoordinates::RIGHT_HAND_Z_UP())?;
        self.labels = floor
            .rooms
            .iter()
            .map(|r| (r.region, r.label.clone()))
            .collect();
        self.footprints = floor
            .rooms
            .iter()
            .map(|r| (r.region, r.footprint_m.clone()))
            .collect();
        self.floor_z = floor
            .rooms
            .iter()
            .map(|r| r.floor_z_m)
            .fold(f64::INFINITY, f64::min);
        if !self.floor_z.is_finite() {
            self.floor_z = floor.level_min_z_m;
        }
        let rooms: Vec<_> = floor
            .rooms
            .iter()
            .filter(|r| r.footprint_m.len() >= 2)
            .collect();
        if !rooms.is_empty() {
            let lift = self.config.line_lift_m;
            let strips: Vec<Vec<[f32; 3]>> = rooms
                .iter()
                .map(|r| {
                    let z = (r.floor_z_m + lift) as f32;
                    let mut s: Vec<[f32; 3]> = r
                        .footprint_m
                        .iter()
                        .map(|p| [p[0] as f32, p[1] as f32, z])
                        .collect();
                    // Close the loop: a footprint is a polygon.
                    s.push(s[0]);
                    s
                })
                .collect();
            let labels: Vec<String> = rooms
                .iter()
                .map(|r| format!("{} ({})", r.label.as_str(), r.region))
                .collect();
            let colours: Vec<rerun::Color> = rooms
                .iter()
                .map(|r| {
                    let [red, g, b] = crate::label_colour(&r.code);
                    rerun::Color::from_rgb(red, g, b)
                })
                .collect();
            self.log_static(
                "world/floor/rooms",
                &rerun::LineStrips3D::new(strips)
                    .with_labels(labels)
                    .with_colors(colours)
                    .with_radii([0.03_f32]),
            )?;
        }
        if let Some(map) = map {
            self.map(map)?;
        }
        let mut md = format!(
            "# Episode\n\nscan `{}`, level {}\n\n| region | room | floor z (m) |\n| --- | --- | --- |\n",
            floor.scan_id, floor.level
        );
        for r in &floor.rooms {
            let _ = writeln!(
                md,
                "| {} | {} | {:.2} |",
                r.region,
                r.label.as_str(),
                r.floor_z_m
            );
        }
        self.log_static("episode", &rerun::TextDocument::from_markdown(md))
    }

    /// The map image as a textured quad lying on the floor, just below the footprints, and as
    /// the background of the top-down map.
    fn map(&mut self, map: &FloorMap<'_>) -> Result<(), SinkError> {
        if !(map.metres_per_pixel.is_finite() && map.metres_per_pixel > 0.0) {
            return Err(SinkError::InvalidEvent {
                sink: SINK,
                event: "floor",
                reason: format!(
                    "the floor map's metres per pixel must be positive, got {}",
                    map.metres_per_pixel
                ),
            });
        }
        self.map_px = Some((map.origin_m, map.metres_per_pixel));
        self.log_static(
            "map/image",
            &rerun::EncodedImage::from_file_contents(map.png.to_vec())
                .with_media_type(rerun::MediaType::png()),
        )?;
        let (rgba, w, h) = decode_rgba(map.png).map_err(|e| SinkError::InvalidEvent {
            sink: SINK,
            event: "floor",
            reason: format!("the floor map PNG does not decode: {e}"),
        })?;
        let [x0, y0] = map.origin_m;
        let x1 = x0 + f64::from(w) * map.metres_per_pixel;
        let y1 = y0 - f64::from(h) * map.metres_per_pixel;
        let z = (self.floor_z - 0.01) as f32;
        let (x0, y0, x1, y1) = (x0 as f32, y0 as f32, x1 as f32, y1 as f32);
        let mesh = rerun::Mesh3D::new([[x0, y0, z], [x1, y0, z], [x1, y1, z], [x0, y1, z]])
            .with_triangle_indices([[0_u32, 2, 1], [0, 3, 2]])
            .with_vertex_normals([[0.0_f32, 0.0, 1.0]; 4])
            .with_vertex_texcoords([[0.0_f32, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
            .with_albedo_texture_image(rerun::Image::from_rgba32(rgba, [w, h]));
        self.log_static("world/floor/map", &mesh)
    }

    fn chair(&mut self, shape: &ChairShape<'_>) -> Result<(), SinkError> {
        let (l, w, h) = (
            shape.length_m as f32,
            shape.width_m as f32,
            shape.height_m as f32,
        );
        self.chair_half_length_m = shape.length_m / 2.0;
        let label = shape.description.unwrap_or("wheelchair");
        self.log_static(
            "world/chair/body",
            &rerun::Boxes3D::from_centers_and_half_sizes(
                [[0.0, 0.0, h / 2.0]],
                [[l / 2.0, w / 2.0, h / 2.0]],
            )
            .with_colors([rerun::Color::from_rgb(90, 90, 200)])
            .with_fill_mode(rerun::FillMode::Solid)
            .with_labels([label]),
        )?;
        self.log_static(
            "world/chair/heading",
            &rerun::Arrows3D::from_vectors([[l * 0.75, 0.0, 0.0]])
                .with_origins([[0.0, 0.0, h + 0.05]])
                .with_colors([rerun::Color::from_rgb(250, 200, 30)]),
        )
    }

    fn room_views(&mut self, views: &[RoomView<'_>]) -> Result<(), SinkError> {
        for v in views {
            self.view_regions.insert(v.region);
            self.log(
                &format!("views/region_{}", v.region),
                &rerun::EncodedImage::from_file_contents(v.png.to_vec())
                    .with_media_type(rerun::MediaType::png()),
            )?;
        }
        Ok(())
    }

    fn scores(&mut self, scores: &[RegionScore]) -> Result<(), SinkError> {
        let mut ranked = scores.to_vec();
        ranked.sort_by(|a, b| {
            b.probability
                .total_cmp(&a.probability)
                .then(a.region.cmp(&b.region))
        });
        self.ranked = ranked.iter().map(|s| s.region).collect();
        let mut sorted = scores.to_vec();
        sorted.sort_by_key(|s| s.region);
        let values: Vec<f64> = sorted.iter().map(|s| s.probability).collect();
        let regions: Vec<f64> = sorted.iter().map(|s| s.region as f64).collect();
        self.log(
            "decision/scores",
            &rerun::BarChart::new(values).with_abscissa(regions),
        )
    }

    fn set(&mut self, set: &ConformalSet<'_>) -> Result<(), SinkError> {
        self.set_regions = set.regions.to_vec();
        let rooms: Vec<String> = set.regions.iter().map(|&r| self.label(r)).collect();
        let alpha = set.alpha.map_or_else(|| "none".into(), |a| a.to_string());
        let q_hat = set
            .q_hat
            .map_or_else(|| "none".into(), |q| format!("{q:.4}"));
        let mut md = format!(
            "### Prediction set\n\n{} room(s), method `{}`, alpha = {alpha}, q_hat = {q_hat}\n\n",
            set.regions.len(),
            set.method,
        );
        for r in &rooms {
            let _ = writeln!(md, "- {r}");
        }
        self.log("decision/set", &rerun::TextDocument::from_markdown(md))?;
        if self.map_px.is_some() {
            let outlined: Vec<usize> = set
                .regions
                .iter()
                .copied()
                .filter(|r| self.footprints.get(r).is_some_and(|f| f.len() >= 2))
                .collect();
            let strips: Vec<Vec<[f32; 2]>> = outlined
                .iter()
                .map(|r| {
                    let fp = &self.footprints[r];
                    let mut s = self.path_px(fp.iter().copied());
                    s.push(s[0]);
                    s
                })
                .collect();
            self.log(
                "map/set",
                &rerun::LineStrips2D::new(strips)
                    .with_labels(outlined.iter().map(|&r| self.label(r)))
                    .with_colors([rerun::Color::from_rgb(255, 215, 0)])
                    .with_radii([rerun::Radius::new_ui_points(2.5)]),
            )?;
        }
        self.text(
            rerun::TextLogLevel::DEBUG,
            format!(
                "set ({}, alpha {}): {}",
                set.method,
                set.alpha.map_or_else(|| "none".into(), |a| a.to_string()),
                rooms.join(", ")
            ),
        )
    }

    fn plan(&self, path_m: &[[f64; 2]]) -> Result<(), SinkError> {
        let z = self.lift() + 0.01;
        let strip: Vec<[f32; 3]> = path_m
            .iter()
            .map(|p| [p[0] as f32, p[1] as f32, z])
            .collect();
        self.log(
            "world/plan",
            &rerun::LineStrips3D::new([strip])
                .with_colors([rerun::Color::from_rgb(30, 144, 255)])
                .with_radii([0.04_f32]),
        )?;
        if self.map_px.is_some() {
            self.log(
                "map/plan",
                &rerun::LineStrips2D::new([self.path_px(path_m.iter().copied())])
                    .with_colors([rerun::Color::from_rgb(30, 144, 255)])
                    .with_radii([rerun::Radius::new_ui_points(2.0)]),
            )?;
        }
        Ok(())
    }

    fn log_trajectory(&mut self) -> Result<(), SinkError> {
        self.trajectory_dirty = false;
        if self.trajectory.len() < 2 {
            return Ok(());
        }
        self.log(
            "world/trajectory",
            &rerun::LineStrips3D::new([self.trajectory.clone()])
                .with_colors([rerun::Color::from_rgb(240, 60, 60)])
                .with_radii([0.03_f32]),
        )?;
        if self.map_px.is_some() {
            let px = self.path_px(
                self.trajectory
                    .iter()
                    .map(|p| [f64::from(p[0]), f64::from(p[1])]),
            );
            self.log(
                "map/trajectory",
                &rerun::LineStrips2D::new([px])
                    .with_colors([rerun::Color::from_rgb(240, 60, 60)])
                    .with_radii([rerun::Radius::new_ui_points(2.0)]),
            )?;
        }
        Ok(())
    }

    fn pose(&mut self, p: &Pose) -> Result<(), SinkError> {
        let half = (p.yaw_rad / 2.0) as f32;
        self.log(
            "world/chair",
            &rerun::Transform3D::from_translation_rotation(
                [p.x_m as f32, p.y_m as f32, self.floor_z as f32],
                rerun::Quaternion::from_xyzw([0.0, 0.0, half.sin(), half.cos()]),
            ),
        )?;
        if let Some(v) = p.velocity {
            self.log("chair/speed_mps", &rerun::Scalars::new([v.linear_mps]))?;
        }
        if let Some(at) = self.to_px(p.x_m, p.y_m) {
            let arrow = (self.chair_half_length_m * 1.5) as f32 * self.px_per_m();
            // Map pixels grow downwards: a heading of +y points up the image.
            let (dx, dy) = (p.yaw_rad.cos() as f32, -p.yaw_rad.sin() as f32);
            self.log(
                "map/chair",
                &rerun::Points2D::new([at])
                    .with_radii([rerun::Radius::new_ui_points(6.0)])
                    .with_colors([rerun::Color::from_rgb(90, 90, 200)]),
            )?;
            self.log(
                "map/chair/heading",
                &rerun::Arrows2D::from_vectors([[dx * arrow, dy * arrow]])
                    .with_origins([at])
                    .with_colors([rerun::Color::from_rgb(250, 200, 30)]),
            )?;
        }
        let point = [p.x_m as f32, p.y_m as f32, self.lift()];
        let far_enough = self.trajectory.last().is_none_or(|last| {
            let (dx, dy) = (point[0] - last[0], point[1] - last[1]);
            f64::from(dx.hypot(dy)) >= self.config.trajectory_min_step_m
        });
        if far_enough {
            self.trajectory.push(point);
            self.trajectory_dirty = true;
        }
        let due = self
            .trajectory_logged_s
            .is_none_or(|t| p.t_s - t >= self.config.trajectory_period_s);
        if self.trajectory_dirty && due {
            self.trajectory_logged_s = Some(p.t_s);
            self.log_trajectory()?;
        }
        Ok(())
    }

    fn collision(&mut self, c: &Collision) -> Result<(), SinkError> {
        let [x, y, z] = c.position_m;
        self.collisions.push([x as f32, y as f32, z as f32]);
        self.log(
            "world/collisions",
            &rerun::Points3D::new(self.collisions.clone())
                .with_colors([rerun::Color::from_rgb(255, 0, 0)])
                .with_radii([0.08_f32]),
        )?;
        if self.map_px.is_some() {
            let px = self.path_px(
                self.collisions
                    .iter()
                    .map(|p| [f64::from(p[0]), f64::from(p[1])]),
            );
            self.log(
                "map/collisions",
                &rerun::Points2D::new(px)
                    .with_colors([rerun::Color::from_rgb(255, 0, 0)])
                    .with_radii([rerun::Radius::new_ui_points(5.0)]),
            )?;
        }
        self.text(
            rerun::TextLogLevel::WARN,
            format!("collision at ({x:.2}, {y:.2}, {z:.2}) m"),
        )
    }

    fn outcome(&mut self, o: &Outcome) -> Result<(), SinkError> {
        self.chosen = o.chosen_region;
        let region = |r: Option<usize>| r.map_or_else(|| "none".to_owned(), |r| self.label(r));
        let md = format!(
            "### Outcome\n\n| | |\n| --- | --- |\n| decision success | {} |\n| reached | {} |\n\
             | reason | {} |\n| set size | {} |\n| questions | {} |\n| intended room | {} |\n\
             | chosen room | {} |\n| duration | {:.2} s |\n",
            o.decision_success,
            o.reached,
            o.reason,
            o.set_size,
            o.questions,
            region(o.intended_region),
            region(o.chosen_region),
            o.duration_s
        );
        self.log("outcome", &rerun::TextDocument::from_markdown(md))?;
        self.text(
            if o.decision_success && o.reached {
                rerun::TextLogLevel::INFO
            } else {
                rerun::TextLogLevel::WARN
            },
            format!(
                "outcome: {} (decision {}, reached {})",
                o.reason,
                if o.decision_success { "right" } else { "wrong" },
                o.reached
            ),
        )
    }

    /// The rooms whose views the layout shows: the set's, or the best-scored three when the set is
    /// empty, then the chosen room; only rooms with a view, at most `max_candidate_views`.
    fn candidates(&self) -> Vec<usize> {
        let mut rooms: Vec<usize> = if self.set_regions.is_empty() {
            self.ranked.iter().copied().take(3).collect()
        } else {
            self.set_regions.clone()
        };
        rooms.extend(self.chosen);
        let mut seen = BTreeSet::new();
        rooms.retain(|r| self.view_regions.contains(r) && seen.insert(*r));
        rooms.truncate(self.config.max_candidate_views);
        rooms
    }

    fn blueprint(&self) -> Blueprint {
        let views: Vec<ContainerLike> = self
            .candidates()
            .into_iter()
            .map(|r| {
                Spatial2DView::new(self.label(r))
                    .with_origin(format!("views/region_{r}"))
                    .into()
            })
            .collect();
        let has_views = !views.is_empty();
        let mut right: Vec<ContainerLike> = Vec::new();
        if has_views {
            right.push(Grid::new(views).with_name("Candidate rooms").into());
        }
        right.push(
            BarChartView::new("Scores")
                .with_origin("decision/scores")
                .into(),
        );
        right.push(
            Horizontal::new([
                TextDocumentView::new("Set")
                    .with_origin("decision/set")
                    .into(),
                TextDocumentView::new("Outcome")
                    .with_origin("outcome")
                    .into(),
            ])
            .into(),
        );
        let scene = Spatial3DView::new("3D").with_origin("world");
        let map: ContainerLike = if self.map_px.is_some() {
            // The first tab is the one shown: the floor from above, with the 3D scene beside.
            Tabs::new([
                Spatial2DView::new("Map").with_origin("map").into(),
                scene.into(),
            ])
            .into()
        } else {
            scene.into()
        };
        let left = Vertical::new([
            map,
            TextLogView::new("Dialogue").with_origin("dialogue").into(),
        ])
        .with_row_shares([3.0, 1.2]);
        let shares: &[f32] = if has_views {
            &[1.6, 1.0, 1.6]
        } else {
            &[1.0, 1.0]
        };
        Blueprint::new(
            Horizontal::new([
                left.into(),
                Vertical::new(right).with_row_shares(shares.to_vec()).into(),
            ])
            .with_column_shares([3.0, 2.0]),
        )
        // Following the latest data opens the viewer at the episode's end: the set, the scores,
        // the outcome and the whole trajectory are all on screen.
        .with_time_panel(
            TimePanel::new()
                .with_timeline(TIMELINE)
                .with_play_state(PlayState::Following)
                .with_state(PanelState::Collapsed),
        )
        // The episode's panels get the whole window; the viewer's own panels open on a click.
        .with_blueprint_panel(BlueprintPanel::new().with_state(PanelState::Collapsed))
        .with_selection_panel(SelectionPanel::new().with_state(PanelState::Collapsed))
    }
}

/// Decodes a PNG into 8-bit RGBA pixels, whatever its colour type and depth: the pixels, the
/// width and the height.
///
/// # Errors
///
/// The decoder's error for bytes that are not a PNG it can read.
pub fn decode_rgba(png_bytes: &[u8]) -> Result<(Vec<u8>, u32, u32), png::DecodingError> {
    let mut decoder = png::Decoder::new(std::io::Cursor::new(png_bytes));
    decoder.set_transformations(png::Transformations::normalize_to_color8());
    let mut reader = decoder.read_info()?;
    let size = reader
        .output_buffer_size()
        .ok_or(png::DecodingError::LimitsExceeded)?;
    let mut buf = vec![0; size];
    let info = reader.next_frame(&mut buf)?;
    buf.truncate(info.buffer_size());
    let rgba = match info.color_type {
        png::ColorType::Rgba => buf,
        png::ColorType::Rgb => buf
            .chunks_exact(3)
            .flat_map(|p| [p[0], p[1], p[2], 255])
            .collect(),
        png::ColorType::GrayscaleAlpha => buf
            .chunks_exact(2)
            .flat_map(|p| [p[0], p[0], p[0], p[1]])
            .collect(),
        // Indexed images are expanded to RGB(A) by `normalize_to_color8`, so only grey is left.
        png::ColorType::Grayscale | png::ColorType::Indexed => {
            buf.iter().flat_map(|&g| [g, g, g, 255]).collect()
        }
    };
    Ok((rgba, info.width, info.height))
}

impl EpisodeSink for RerunSink {
    fn event(&mut self, ev: &EpisodeEvent<'_>) -> Result<(), SinkError> {
        self.checker.check(ev)?;
        if let Some(t_s) = ev.time_s() {
            self.rec.set_duration_secs(TIMELINE, t_s);
        }
        match ev {
            EpisodeEvent::Floor { plan, map } => self.floor(plan, map.as_ref()),
            EpisodeEvent::Chair(shape) => self.chair(shape),
            EpisodeEvent::Instruction { text, .. } => {
                self.text(rerun::TextLogLevel::INFO, format!("user: {text}"))
            }
            EpisodeEvent::RoomViews { views, .. } => self.room_views(views),
            EpisodeEvent::Scores { scores, .. } => self.scores(scores),
            EpisodeEvent::Set { set, .. } => self.set(set),
            EpisodeEvent::Dialogue {
                turn: DialogueTurn { speaker, text },
                ..
            } => self.text(
                rerun::TextLogLevel::INFO,
                format!("{}: {text}", speaker.name()),
            ),
            EpisodeEvent::Plan { path_m, .. } => self.plan(path_m),
            EpisodeEvent::Pose(p) => self.pose(p),
            EpisodeEvent::Collision(c) => self.collision(c),
            EpisodeEvent::Outcome { outcome, .. } => self.outcome(outcome),
        }
    }

    fn finish(mut self: Box<Self>) -> Result<(), SinkError> {
        if self.trajectory_dirty {
            self.rec.set_duration_secs(TIMELINE, self.checker.now_s());
            self.log_trajectory()?;
        }
        self.blueprint()
            .send(
                &self.rec,
                BlueprintActivation {
                    make_active: true,
                    make_default: true,
                },
            )
            .map_err(|e| self.err(e))?;
        self.rec.flush_blocking().map_err(|e| self.err(e))?;
        let RerunSink { rec, file, .. } = *self;
        // Dropping the last handle closes the stream: the file writer writes the footer and
        // its thread ends before `drop` returns.
        drop(rec);
        file.persist()
    }
}
