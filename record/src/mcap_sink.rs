//! The MCAP recorder: an episode as an `.mcap` file with Foxglove's well-known schemas.
//!
//! Channels (log and publish times are simulated time in nanoseconds; frames `world` and
//! `chair`, metres, z up):
//!
//! | topic | schema (encoding) | what |
//! | --- | --- | --- |
//! | `/tf` | `foxglove.FrameTransform` (protobuf) | `world` -> `chair`, each pose |
//! | `/chair/pose` | `foxglove.PoseInFrame` (protobuf) | the chair's pose in `world` |
//! | `/chair/shape` | `foxglove.SceneUpdate` (protobuf) | the chair's box, locked to `chair` |
//! | `/floor/scene` | `foxglove.SceneUpdate` (protobuf) | room footprints with labels |
//! | `/floor/map` | `foxglove.CompressedImage` (protobuf) | the floor map, PNG |
//! | `/floor/regions` | `swpc.FloorRegions` (JSON) | scan, level, rooms, map placement |
//! | `/chair/info` | `swpc.ChairShape` (JSON) | the chair's dimensions |
//! | `/instruction` | `swpc.Instruction` (JSON) | the person's instruction |
//! | `/views/region_<k>` | `foxglove.CompressedImage` (protobuf) | room k's view, PNG |
//! | `/decision/scores` | `swpc.Scores` (JSON) | probability per room |
//! | `/decision/set` | `swpc.ConformalSet` (JSON) | the prediction set |
//! | `/dialogue` | `foxglove.Log` (protobuf) | one turn: `name` is the speaker |
//! | `/plan` | `foxglove.SceneUpdate` (protobuf) | the planned path |
//! | `/collisions` | `foxglove.SceneUpdate` (protobuf) | one sphere per collision |
//! | `/outcome` | `swpc.Outcome` (JSON) | the outcome |
//!
//! The file also holds a metadata record `swpc.episode` (scan id, level, format version).

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use episode_events::{
    ChairShape, Collision, ConformalSet, DialogueTurn, EpisodeEvent, EpisodeSink, EventChecker,
    FloorMap, FloorPlan, Outcome, Pose, RegionScore, RoomView, SinkError,
};
use serde_json::{Value, json};

use crate::atomic::TempFile;
use crate::foxglove as fg;

const SINK: &str = "mcap";

/// The `format` value of the file's `swpc.episode` metadata record.
pub const FORMAT_VERSION: &str = "swpc-episode/1";

/// Topic names, shared with the reader.
pub mod topics {
    /// Transforms `world` -> `chair`.
    pub const TF: &str = "/tf";
    /// The chair's pose.
    pub const POSE: &str = "/chair/pose";
    /// The chair's shape as a scene entity.
    pub const CHAIR_SHAPE: &str = "/chair/shape";
    /// The chair's dimensions (JSON).
    pub const CHAIR_INFO: &str = "/chair/info";
    /// Room footprints and labels.
    pub const FLOOR_SCENE: &str = "/floor/scene";
    /// The floor map image.
    pub const FLOOR_MAP: &str = "/floor/map";
    /// The floor's rooms (JSON).
    pub const FLOOR_REGIONS: &str = "/floor/regions";
    /// The instruction (JSON).
    pub const INSTRUCTION: &str = "/instruction";
    /// The prefix of the per-room view topics (`/views/region_<k>`).
    pub const VIEWS_PREFIX: &str = "/views/region_";
    /// The scores (JSON).
    pub const SCORES: &str = "/decision/scores";
    /// The prediction set (JSON).
    pub const SET: &str = "/decision/set";
    /// The dialogue.
    pub const DIALOGUE: &str = "/dialogue";
    /// The planned path.
    pub const PLAN: &str = "/plan";
    /// Collisions.
    pub const COLLISIONS: &str = "/collisions";
    /// The outcome (JSON).
    pub const OUTCOME: &str = "/outcome";
}

/// How the MCAP recorder writes its file.
#[derive(Debug, Clone)]
pub struct McapConfig {
    /// Chunk compression; `None` writes uncompressed chunks. Default zstd.
    pub compression: Option<mcap::Compression>,
    /// Uncompressed size at which a chunk is closed, bytes. Default 1 MiB.
    pub chunk_size_bytes: u64,
    /// Thickness of drawn lines (footprints, the plan), metres. Default 0.03.
    pub line_thickness_m: f64,
}

impl Default for McapConfig {
    fn default() -> Self {
        McapConfig {
            compression: Some(mcap::Compression::Zstd),
            chunk_size_bytes: 1 << 20,
            line_thickness_m: 0.03,
        }
    }
}

type Writer = mcap::Writer<BufWriter<File>>;

/// Writes an episode to an MCAP file.
pub struct McapSink {
    // Both are `Some` until `finish` takes them; the writer goes first on drop so that the file
    // is closed before the temporary name is removed.
    writer: Option<Writer>,
    file: Option<TempFile>,
    config: McapConfig,
    checker: EventChecker,
    schemas: BTreeMap<&'static str, u16>,
    channels: BTreeMap<String, u16>,
    sequences: BTreeMap<u16, u32>,
    labels: BTreeMap<usize, String>,
    floor_z: f64,
    collisions: usize,
}

impl std::fmt::Debug for McapSink {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("McapSink")
            .field("path", &self.file.as_ref().map(|t| t.dest()))
            .finish_non_exhaustive()
    }
}

fn rgba([r, g, b]: [u8; 3], a: f64) -> fg::Color {
    fg::Color {
        r: f64::from(r) / 255.0,
        g: f64::from(g) / 255.0,
        b: f64::from(b) / 255.0,
        a,
    }
}

fn yaw_quaternion(yaw_rad: f64) -> fg::Quaternion {
    fg::Quaternion {
        x: 0.0,
        y: 0.0,
        z: (yaw_rad / 2.0).sin(),
        w: (yaw_rad / 2.0).cos(),
    }
}

fn identity_pose(position: [f64; 3]) -> fg::Pose {
    fg::Pose {
        position: Some(fg::Vector3 {
            x: position[0],
            y: position[1],
            z: position[2],
        }),
        orientation: Some(yaw_quaternion(0.0)),
    }
}

/// The JSON Schemas of the JSON channels, by schema name.
fn json_schema(name: &str) -> Value {
    let number = json!({"type": "number"});
    let index = json!({"type": "integer", "minimum": 0});
    let t = json!({"type": "number", "minimum": 0, "description": "simulated time, s"});
    let props = match name {
        "swpc.FloorRegions" => json!({
            "scan_id": {"type": "string"},
            "level": index,
            "floor_z_m": number,
            "regions": {"type": "array", "items": {"type": "object", "properties": {
                "index": index, "label": {"type": "string"}, "code": {"type": "string"},
                "floor_z_m": number,
                "footprint_m": {"type": "array", "items": {"type": "array", "items": number}}
            }}},
            "map": {"type": ["object", "null"], "properties": {
                "origin_m": {"type": "array", "items": number},
                "metres_per_pixel": number,
                "width_px": index, "height_px": index
            }}
        }),
        "swpc.ChairShape" => json!({
            "length_m": number, "width_m": number, "height_m": number,
            "description": {"type": ["string", "null"]}
        }),
        "swpc.Instruction" => json!({"t_s": t, "text": {"type": "string"}}),
        "swpc.Scores" => json!({"t_s": t, "scores": {"type": "array", "items": {
        "type": "object", "properties": {
            "region": index, "label": {"type": "string"},
            "probability": {"type": "number", "minimum": 0, "maximum": 1}
        }}}}),
        "swpc.ConformalSet" => json!({
            "t_s": t,
            "regions": {"type": "array", "items": index},
            "labels": {"type": "array", "items": {"type": "string"}},
            "method": {"type": "string"},
            "alpha": {"type": ["number", "null"]},
            "q_hat": {"type": ["number", "null"]}
        }),
        _ => json!({
            "t_s": t,
            "decision_success": {"type": "boolean"},
            "reached": {"type": "boolean"},
            "reason": {"type": "string"},
            "set_size": index,
            "questions": index,
            "intended_region": {"type": ["integer", "null"]},
            "chosen_region": {"type": ["integer", "null"]},
            "duration_s": number
        }),
    };
    json!({
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": name,
        "type": "object",
        "properties": props
    })
}

impl McapSink {
    /// Starts a recording that will be written to `path` when finished.
    pub fn create(path: &Path, config: McapConfig) -> Result<McapSink, SinkError> {
        let file = TempFile::new(SINK, path)?;
        let f = File::create(file.path()).map_err(|e| SinkError::Io {
            sink: SINK,
            action: "cannot create",
            path: file.path().to_path_buf(),
            source: e,
        })?;
        let writer = mcap::WriteOptions::new()
            .compression(config.compression)
            .chunk_size(Some(config.chunk_size_bytes))
            .profile("")
            .library(concat!("swpc-record ", env!("CARGO_PKG_VERSION")))
            .create(BufWriter::new(f))
            .map_err(|e| backend(path, e))?;
        Ok(McapSink {
            writer: Some(writer),
            file: Some(file),
            config,
            checker: EventChecker::new(SINK),
            schemas: BTreeMap::new(),
            channels: BTreeMap::new(),
            sequences: BTreeMap::new(),
            labels: BTreeMap::new(),
            floor_z: 0.0,
            collisions: 0,
        })
    }

    fn dest(&self) -> &Path {
        self.file.as_ref().map_or(Path::new(""), |f| f.dest())
    }

    fn err(&self, e: mcap::McapError) -> SinkError {
        backend(self.dest(), e)
    }

    fn writer(&mut self) -> Result<&mut Writer, SinkError> {
        // `writer` is only `None` after `finish`, which consumes the sink.
        self.writer.as_mut().ok_or_else(|| SinkError::InvalidEvent {
            sink: SINK,
            event: "any",
            reason: "the recording is already finished".into(),
        })
    }

    fn schema(&mut self, name: &'static str, json: bool) -> Result<u16, SinkError> {
        if let Some(&id) = self.schemas.get(name) {
            return Ok(id);
        }
        let (encoding, data) = if json {
            ("jsonschema", json_schema(name).to_string().into_bytes())
        } else {
            let data = fg::schema_data(name).ok_or_else(|| SinkError::InvalidEvent {
                sink: SINK,
                event: "any",
                reason: format!("no descriptor for schema {name}"),
            })?;
            ("protobuf", data)
        };
        let result = self.writer()?.add_schema(name, encoding, &data);
        let id = result.map_err(|e| self.err(e))?;
        self.schemas.insert(name, id);
        Ok(id)
    }

    fn channel(&mut self, topic: &str, schema: &'static str) -> Result<u16, SinkError> {
        if let Some(&id) = self.channels.get(topic) {
            return Ok(id);
        }
        let json = schema.starts_with("swpc.");
        let schema_id = self.schema(schema, json)?;
        let encoding = if json { "json" } else { "protobuf" };
        let result = self
            .writer()?
            .add_channel(schema_id, topic, encoding, &BTreeMap::new());
        let id = result.map_err(|e| self.err(e))?;
        self.channels.insert(topic.to_owned(), id);
        Ok(id)
    }

    fn write(
        &mut self,
        topic: &str,
        schema: &'static str,
        t_ns: u64,
        data: &[u8],
    ) -> Result<(), SinkError> {
        let channel_id = self.channel(topic, schema)?;
        let seq = self.sequences.entry(channel_id).or_insert(0);
        *seq += 1;
        let header = mcap::records::MessageHeader {
            channel_id,
            sequence: *seq,
            log_time: t_ns,
            publish_time: t_ns,
        };
        let result = self.writer()?.write_to_known_channel(&header, data);
        result.map_err(|e| self.err(e))
    }

    fn proto(
        &mut self,
        topic: &str,
        schema: &'static str,
        t_ns: u64,
        msg: &impl prost::Message,
    ) -> Result<(), SinkError> {
        self.write(topic, schema, t_ns, &msg.encode_to_vec())
    }

    fn json(
        &mut self,
        topic: &str,
        schema: &'static str,
        t_ns: u64,
        value: &Value,
    ) -> Result<(), SinkError> {
        self.write(topic, schema, t_ns, value.to_string().as_bytes())
    }

    fn label(&self, region: usize) -> String {
        self.labels
            .get(&region)
            .cloned()
            .unwrap_or_else(|| format!("region {region}"))
    }

    fn floor(
        &mut self,
        floor: &FloorPlan,
        map: Option<&FloorMap<'_>>,
        t_ns: u64,
    ) -> Result<(), SinkError> {
        self.labels = floor
            .rooms
            .iter()
            .map(|r| (r.region, r.label.clone()))
            .collect();
        let floor_z = floor
            .rooms
            .iter()
            .map(|r| r.floor_z_m)
            .fold(f64::INFINITY, f64::min);
        self.floor_z = if floor_z.is_finite() {
            floor_z
        } else {
            floor.level_min_z_m
        };
        let mut metadata = BTreeMap::new();
        metadata.insert("format".to_owned(), FORMAT_VERSION.to_owned());
        metadata.insert("scan_id".to_owned(), floor.scan_id.clone());
        metadata.insert("level".to_owned(), floor.level.to_string());
        let md = mcap::records::Metadata {
            name: "swpc.episode".into(),
            metadata,
        };
        let result = self.writer()?.write_metadata(&md);
        result.map_err(|e| self.err(e))?;

        let ts = fg::timestamp(t_ns);
        let mut entities = Vec::new();
        for r in &floor.rooms {
            if r.footprint_m.len() < 2 {
                continue;
            }
            let z = r.floor_z_m + 0.02;
            let n = r.footprint_m.len() as f64;
            let (cx, cy) = r
                .footprint_m
                .iter()
                .fold((0.0, 0.0), |(x, y), p| (x + p[0] / n, y + p[1] / n));
            let colour = rgba(crate::label_colour(&r.code), 1.0);
            entities.push(fg::SceneEntity {
                timestamp: Some(ts),
                frame_id: "world".into(),
                id: format!("room-{}", r.region),
                metadata: vec![
                    fg::KeyValuePair {
                        key: "region".into(),
                        value: r.region.to_string(),
                    },
                    fg::KeyValuePair {
                        key: "label".into(),
                        value: r.label.as_str().into(),
                    },
                ],
                lines: vec![fg::LinePrimitive {
                    r#type: fg::LineType::LineLoop as i32,
                    pose: Some(identity_pose([0.0; 3])),
                    thickness: self.config.line_thickness_m,
                    points: r
                        .footprint_m
                        .iter()
                        .map(|p| fg::Point3 {
                            x: p[0],
                            y: p[1],
                            z,
                        })
                        .collect(),
                    color: Some(colour),
                    ..Default::default()
                }],
                texts: vec![fg::TextPrimitive {
                    pose: Some(identity_pose([cx, cy, z + 0.1])),
                    billboard: true,
                    font_size: 0.35,
                    color: Some(colour),
                    text: format!("{} ({})", r.label.as_str(), r.region),
                    ..Default::default()
                }],
                ..Default::default()
            });
        }
        self.proto(
            topics::FLOOR_SCENE,
            "foxglove.SceneUpdate",
            t_ns,
            &fg::SceneUpdate {
                deletions: vec![],
                entities,
            },
        )?;
        let mut map_json = Value::Null;
        if let Some(map) = map {
            let (w, h) = png_size(map.png).ok_or_else(|| SinkError::InvalidEvent {
                sink: SINK,
                event: "floor",
                reason: "the floor map PNG has no readable header".into(),
            })?;
            map_json = json!({
                "origin_m": map.origin_m,
                "metres_per_pixel": map.metres_per_pixel,
                "width_px": w,
                "height_px": h,
            });
            self.proto(
                topics::FLOOR_MAP,
                "foxglove.CompressedImage",
                t_ns,
                &fg::CompressedImage {
                    timestamp: Some(ts),
                    frame_id: "map".into(),
                    data: map.png.to_vec(),
                    format: "png".into(),
                },
            )?;
        }
        let regions: Vec<Value> = floor
            .rooms
            .iter()
            .map(|r| {
                json!({
                    "index": r.region,
                    "label": r.label.as_str(),
                    "code": &r.code,
                    "floor_z_m": r.floor_z_m,
                    "footprint_m": r.footprint_m,
                })
            })
            .collect();
        self.json(
            topics::FLOOR_REGIONS,
            "swpc.FloorRegions",
            t_ns,
            &json!({
                "scan_id": floor.scan_id,
                "level": floor.level,
                "floor_z_m": self.floor_z,
                "regions": regions,
                "map": map_json,
            }),
        )
    }

    fn chair(&mut self, shape: &ChairShape<'_>, t_ns: u64) -> Result<(), SinkError> {
        let (l, w, h) = (shape.length_m, shape.width_m, shape.height_m);
        let entity = fg::SceneEntity {
            timestamp: Some(fg::timestamp(t_ns)),
            frame_id: "chair".into(),
            id: "chair".into(),
            frame_locked: true,
            cubes: vec![fg::CubePrimitive {
                pose: Some(identity_pose([0.0, 0.0, h / 2.0])),
                size: Some(fg::Vector3 { x: l, y: w, z: h }),
                color: Some(rgba([90, 90, 200], 0.8)),
            }],
            arrows: vec![fg::ArrowPrimitive {
                pose: Some(identity_pose([0.0, 0.0, h + 0.05])),
                shaft_length: l * 0.5,
                shaft_diameter: 0.04,
                head_length: l * 0.25,
                head_diameter: 0.1,
                color: Some(rgba([250, 200, 30], 1.0)),
            }],
            ..Default::default()
        };
        self.proto(
            topics::CHAIR_SHAPE,
            "foxglove.SceneUpdate",
            t_ns,
            &fg::SceneUpdate {
                deletions: vec![],
                entities: vec![entity],
            },
        )?;
        self.json(
            topics::CHAIR_INFO,
            "swpc.ChairShape",
            t_ns,
            &json!({
                "length_m": l, "width_m": w, "height_m": h, "description": shape.description
            }),
        )
    }

    fn room_views(&mut self, views: &[RoomView<'_>], t_ns: u64) -> Result<(), SinkError> {
        for v in views {
            self.proto(
                &format!("{}{}", topics::VIEWS_PREFIX, v.region),
                "foxglove.CompressedImage",
                t_ns,
                &fg::CompressedImage {
                    timestamp: Some(fg::timestamp(t_ns)),
                    frame_id: format!("region_{}", v.region),
                    data: v.png.to_vec(),
                    format: "png".into(),
                },
            )?;
        }
        Ok(())
    }

    fn scores(&mut self, scores: &[RegionScore], t_s: f64, t_ns: u64) -> Result<(), SinkError> {
        let list: Vec<Value> = scores
            .iter()
            .map(|s| json!({"region": s.region, "label": self.label(s.region), "probability": s.probability}))
            .collect();
        self.json(
            topics::SCORES,
            "swpc.Scores",
            t_ns,
            &json!({"t_s": t_s, "scores": list}),
        )
    }

    fn set(&mut self, set: &ConformalSet<'_>, t_s: f64, t_ns: u64) -> Result<(), SinkError> {
        let labels: Vec<String> = set.regions.iter().map(|&r| self.label(r)).collect();
        self.json(
            topics::SET,
            "swpc.ConformalSet",
            t_ns,
            &json!({
                "t_s": t_s,
                "regions": set.regions,
                "labels": labels,
                "method": set.method,
                "alpha": set.alpha,
                "q_hat": set.q_hat,
            }),
        )
    }

    fn dialogue(&mut self, turn: &DialogueTurn<'_>, t_ns: u64) -> Result<(), SinkError> {
        self.proto(
            topics::DIALOGUE,
            "foxglove.Log",
            t_ns,
            &fg::Log {
                timestamp: Some(fg::timestamp(t_ns)),
                level: fg::LogLevel::Info as i32,
                message: turn.text.to_owned(),
                name: turn.speaker.name().to_owned(),
                file: String::new(),
                line: 0,
            },
        )
    }

    fn plan(&mut self, path_m: &[[f64; 2]], t_ns: u64) -> Result<(), SinkError> {
        let z = self.floor_z + 0.03;
        let entity = fg::SceneEntity {
            timestamp: Some(fg::timestamp(t_ns)),
            frame_id: "world".into(),
            id: "plan".into(),
            lines: vec![fg::LinePrimitive {
                r#type: fg::LineType::LineStrip as i32,
                pose: Some(identity_pose([0.0; 3])),
                thickness: self.config.line_thickness_m * 1.5,
                points: path_m
                    .iter()
                    .map(|p| fg::Point3 {
                        x: p[0],
                        y: p[1],
                        z,
                    })
                    .collect(),
                color: Some(rgba([30, 144, 255], 1.0)),
                ..Default::default()
            }],
            ..Default::default()
        };
        self.proto(
            topics::PLAN,
            "foxglove.SceneUpdate",
            t_ns,
            &fg::SceneUpdate {
                deletions: vec![],
                entities: vec![entity],
            },
        )
    }

    fn pose(&mut self, p: &Pose, t_ns: u64) -> Result<(), SinkError> {
        let ts = fg::timestamp(t_ns);
        let translation = fg::Vector3 {
            x: p.x_m,
            y: p.y_m,
            z: self.floor_z,
        };
        let rotation = yaw_quaternion(p.yaw_rad);
        self.proto(
            topics::TF,
            "foxglove.FrameTransform",
            t_ns,
            &fg::FrameTransform {
                timestamp: Some(ts),
                parent_frame_id: "world".into(),
                child_frame_id: "chair".into(),
                translation: Some(translation),
                rotation: Some(rotation),
            },
        )?;
        self.proto(
            topics::POSE,
            "foxglove.PoseInFrame",
            t_ns,
            &fg::PoseInFrame {
                timestamp: Some(ts),
                frame_id: "world".into(),
                pose: Some(fg::Pose {
                    position: Some(translation),
                    orientation: Some(rotation),
                }),
            },
        )
    }

    fn collision(&mut self, c: &Collision, t_ns: u64) -> Result<(), SinkError> {
        let entity = fg::SceneEntity {
            timestamp: Some(fg::timestamp(t_ns)),
            frame_id: "world".into(),
            id: format!("collision-{}", self.collisions),
            spheres: vec![fg::SpherePrimitive {
                pose: Some(identity_pose(c.position_m)),
                size: Some(fg::Vector3 {
                    x: 0.16,
                    y: 0.16,
                    z: 0.16,
                }),
                color: Some(rgba([255, 0, 0], 0.9)),
            }],
            ..Default::default()
        };
        self.collisions += 1;
        self.proto(
            topics::COLLISIONS,
            "foxglove.SceneUpdate",
            t_ns,
            &fg::SceneUpdate {
                deletions: vec![],
                entities: vec![entity],
            },
        )
    }

    fn outcome(&mut self, o: &Outcome, t_s: f64, t_ns: u64) -> Result<(), SinkError> {
        let mut value = serde_json::to_value(o).map_err(|e| backend(self.dest(), e))?;
        if let Value::Object(map) = &mut value {
            map.insert("t_s".into(), json!(t_s));
        }
        self.json(topics::OUTCOME, "swpc.Outcome", t_ns, &value)
    }
}

fn backend(path: &Path, e: impl std::error::Error + Send + Sync + 'static) -> SinkError {
    SinkError::Backend {
        sink: SINK,
        path: path.to_path_buf(),
        source: Box::new(e),
    }
}

/// The width and height in a PNG's IHDR chunk (which the PNG format puts first).
fn png_size(png: &[u8]) -> Option<(u32, u32)> {
    let ihdr = png.get(12..24)?;
    if &ihdr[..4] != b"IHDR" {
        return None;
    }
    let w = u32::from_be_bytes(ihdr[4..8].try_into().ok()?);
    let h = u32::from_be_bytes(ihdr[8..12].try_into().ok()?);
    Some((w, h))
}

impl EpisodeSink for McapSink {
    fn event(&mut self, ev: &EpisodeEvent<'_>) -> Result<(), SinkError> {
        self.checker.check(ev)?;
        let t_s = ev.time_s().unwrap_or_else(|| self.checker.now_s());
        let t_ns = crate::seconds_to_ns(t_s);
        match ev {
            EpisodeEvent::Floor { plan, map } => self.floor(plan, map.as_ref(), t_ns),
            EpisodeEvent::Chair(shape) => self.chair(shape, t_ns),
            EpisodeEvent::Instruction { text, .. } => self.json(
                topics::INSTRUCTION,
                "swpc.Instruction",
                t_ns,
                &json!({"t_s": t_s, "text": text}),
            ),
            EpisodeEvent::RoomViews { views, .. } => self.room_views(views, t_ns),
            EpisodeEvent::Scores { scores, .. } => self.scores(scores, t_s, t_ns),
            EpisodeEvent::Set { set, .. } => self.set(set, t_s, t_ns),
            EpisodeEvent::Dialogue { turn, .. } => self.dialogue(turn, t_ns),
            EpisodeEvent::Plan { path_m, .. } => self.plan(path_m, t_ns),
            EpisodeEvent::Pose(p) => self.pose(p, t_ns),
            EpisodeEvent::Collision(c) => self.collision(c, t_ns),
            EpisodeEvent::Outcome { outcome, .. } => self.outcome(outcome, t_s, t_ns),
        }
    }

    fn finish(mut self: Box<Self>) -> Result<(), SinkError> {
        let result = self.writer()?.finish();
        result.map_err(|e| self.err(e))?;
        let writer = self.writer.take();
        let file = self.file.take();
        let (Some(writer), Some(file)) = (writer, file) else {
            return Err(SinkError::InvalidEvent {
                sink: SINK,
                event: "finish",
                reason: "the recording is already finished".into(),
            });
        };
        let dest = file.dest().to_path_buf();
        writer
            .into_inner()
            .into_inner()
            .map_err(|e| SinkError::Io {
                sink: SINK,
                action: "cannot write",
                path: dest,
                source: e.into_error(),
            })?;
        file.persist()
    }
}

impl Drop for McapSink {
    fn drop(&mut self) {
        // An unfinished recording is abandoned: close the file without writing the summary
        // (the temporary file is removed when `file` drops, after this).
        if let Some(w) = self.writer.take() {
            drop(w.into_inner());
        }
    }
}
