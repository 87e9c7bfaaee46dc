//! A scripted episode on a small hand-built floor, for the recorders' tests, benchmarks and the
//! documentation's picture: three rooms in a row (kitchen, hallway, bedroom), a map and a view
//! per room as real PNGs, an ambiguous instruction, a two-room set, one question and its answer,
//! a planned path and the chair following it at constant speed, one collision, and an outcome.
//!
//! It exercises every event kind with realistic values; it is not a simulation (the `sim` and
//! `agent` crates make real episodes).

use episode_events::{
    ChairShape, Collision, ConformalSet, DialogueTurn, EpisodeEvent, EpisodeSink, FloorMap,
    FloorPlan, Outcome, Pose, RegionScore, RoomOutline, RoomView, SinkError, Speaker, Velocity,
};

/// The side of a map pixel, metres.
pub const MAP_METRES_PER_PIXEL: f64 = 0.05;

/// The instruction the sample episode records.
pub const INSTRUCTION: &str = "take me to the room where I sleep";

/// The agent's question and the person's answer.
pub const DIALOGUE: [(Speaker, &str); 2] = [
    (
        Speaker::Agent,
        "Do you mean the bedroom (2) or the kitchen (0)?",
    ),
    (Speaker::User, "The bedroom."),
];

/// A scripted episode's data.
#[derive(Debug, Clone)]
pub struct SampleEpisode {
    /// The floor's rooms.
    pub floor: FloorPlan,
    /// The top-down map, PNG.
    pub map_png: Vec<u8>,
    /// The world (x, y) of the map's top-left corner, metres.
    pub map_origin_m: [f64; 2],
    /// One view per room: (region index, PNG).
    pub views: Vec<(usize, Vec<u8>)>,
    /// The scores.
    pub scores: Vec<RegionScore>,
    /// The prediction set.
    pub set_regions: Vec<usize>,
    /// The planned path, metres.
    pub path_m: Vec<[f64; 2]>,
    /// The poses.
    pub poses: Vec<Pose>,
    /// The collisions.
    pub collisions: Vec<Collision>,
    /// The outcome.
    pub outcome: Outcome,
}

/// A rectangular room from x0 to x1 (metres) across the 3 m deep floor.
fn room(region: usize, code: &str, label: &str, x0: f64, x1: f64) -> RoomOutline {
    let (y0, y1) = (0.0, 3.0);
    RoomOutline {
        region,
        code: code.into(),
        label: label.into(),
        floor_z_m: 0.0,
        footprint_m: vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]],
    }
}

/// The (min, max) corners of a footprint, metres.
fn bounds(footprint: &[[f64; 2]]) -> ([f64; 2], [f64; 2]) {
    footprint.iter().fold(
        ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]),
        |(lo, hi), p| {
            (
                [lo[0].min(p[0]), lo[1].min(p[1])],
                [hi[0].max(p[0]), hi[1].max(p[1])],
            )
        },
    )
}

/// Encodes 8-bit RGB pixels of the declared size as a PNG, in memory.
fn encode_png_rgb(width: u32, height: u32, rgb: Vec<u8>) -> Vec<u8> {
    let mut out = Vec::new();
    let mut encoder = png::Encoder::new(&mut out, width, height);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    // The callers of this module always pass a buffer of the declared size, which encodes into
    // memory without failing.
    let mut writer = encoder
        .write_header()
        .expect("a PNG header encodes into memory");
    writer
        .write_image_data(&rgb)
        .expect("pixels of the declared size encode into memory");
    drop(writer);
    out
}

fn room_colour(code: &str) -> [u8; 3] {
    match code {
        "k" => [230, 200, 120],
        "h" => [200, 200, 200],
        "b" => [150, 180, 230],
        _ => [180, 180, 180],
    }
}

/// A 32 x 32 top-down view of a room: its floor colour with a darker piece of furniture whose
/// place depends on the room.
fn view_png(code: &str, index: usize) -> Vec<u8> {
    let (w, h) = (32u32, 32u32);
    let base = room_colour(code);
    let mut rgb = Vec::with_capacity((w * h * 3) as usize);
    for y in 0..h {
        for x in 0..w {
            let furniture = (x / 8) as usize % 3 == index % 3 && (8..24).contains(&y);
            let border = x == 0 || y == 0 || x == w - 1 || y == h - 1;
            let c = if border {
                [40, 40, 40]
            } else if furniture {
                base.map(|v| v / 2)
            } else {
                base
            };
            rgb.extend_from_slice(&c);
        }
    }
    encode_png_rgb(w, h, rgb)
}

fn map_png(floor: &FloorPlan, origin_m: [f64; 2], width: u32, height: u32) -> Vec<u8> {
    let mut rgb = vec![255u8; (width * height * 3) as usize];
    for py in 0..height {
        for px in 0..width {
            let x = origin_m[0] + (f64::from(px) + 0.5) * MAP_METRES_PER_PIXEL;
            let y = origin_m[1] - (f64::from(py) + 0.5) * MAP_METRES_PER_PIXEL;
            let inside = floor.rooms.iter().find_map(|r| {
                let (lo, hi) = bounds(&r.footprint_m);
                (x >= lo[0] && x < hi[0] && y >= lo[1] && y < hi[1]).then_some((r, lo, hi))
            });
            let c = match inside {
                Some((r, lo, hi)) => {
                    let near_wall = [x - lo[0], hi[0] - x, y - lo[1], hi[1] - y]
                        .iter()
                        .any(|d| *d < 0.08);
                    if near_wall {
                        [60, 60, 60]
                    } else {
                        room_colour(&r.code)
                    }
                }
                None => [255, 255, 255],
            };
            let i = ((py * width + px) * 3) as usize;
            rgb[i..i + 3].copy_from_slice(&c);
        }
    }
    encode_png_rgb(width, height, rgb)
}

/// The point at arc length `s` along `path`, and the heading of its segment.
fn along(path: &[[f64; 2]], mut s: f64) -> ([f64; 2], f64) {
    for seg in path.windows(2) {
        let (a, b) = (seg[0], seg[1]);
        let len = (b[0] - a[0]).hypot(b[1] - a[1]);
        let yaw = (b[1] - a[1]).atan2(b[0] - a[0]);
        if s <= len || len == 0.0 {
            let f = if len > 0.0 { s / len } else { 0.0 };
            return ([a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])], yaw);
        }
        s -= len;
    }
    let n = path.len();
    let yaw = if n >= 2 {
        (path[n - 1][1] - path[n - 2][1]).atan2(path[n - 1][0] - path[n - 2][0])
    } else {
        0.0
    };
    (path[n - 1], yaw)
}

impl SampleEpisode {
    /// The episode with `poses` poses spread evenly over `duration_s` seconds of driving (the
    /// tests use 300 over 5 s). `poses` must be at least 2.
    pub fn new(poses: usize, duration_s: f64) -> SampleEpisode {
        let poses = poses.max(2);
        let floor = FloorPlan {
            scan_id: "sample0000".into(),
            level: 0,
            level_min_z_m: 0.0,
            rooms: vec![
                room(0, "k", "kitchen", 0.0, 4.0),
                room(1, "h", "hallway", 4.0, 6.0),
                room(2, "b", "bedroom", 6.0, 10.0),
            ],
        };
        let origin = [-0.5, 3.5];
        let map = map_png(&floor, origin, 220, 80);
        let views = floor
            .rooms
            .iter()
            .map(|r| (r.region, view_png(&r.code, r.region)))
            .collect();
        let path_m: Vec<[f64; 2]> = vec![[2.0, 1.0], [4.5, 1.0], [5.5, 2.0], [8.0, 2.0]];
        let length: f64 = path_m
            .windows(2)
            .map(|s| (s[1][0] - s[0][0]).hypot(s[1][1] - s[0][1]))
            .sum();
        let speed = length / duration_s;
        let start_s = 0.5;
        let poses: Vec<Pose> = (0..poses)
            .map(|i| {
                let f = i as f64 / (poses - 1) as f64;
                let ([x, y], yaw) = along(&path_m, f * length);
                Pose {
                    t_s: start_s + f * duration_s,
                    x_m: x,
                    y_m: y,
                    yaw_rad: yaw,
                    velocity: Some(Velocity {
                        linear_mps: if i + 1 == poses { 0.0 } else { speed },
                        angular_radps: 0.0,
                    }),
                }
            })
            .collect();
        // The chair brushes the hallway's door frame on the diagonal.
        let hit = &poses[poses.len() * 45 / 100];
        let collisions = vec![Collision {
            t_s: hit.t_s,
            position_m: [hit.x_m + 0.3, hit.y_m - 0.35, 0.2],
        }];
        let end_s = start_s + duration_s;
        SampleEpisode {
            floor,
            map_png: map,
            map_origin_m: origin,
            views,
            scores: vec![
                RegionScore {
                    region: 0,
                    probability: 0.31,
                },
                RegionScore {
                    region: 1,
                    probability: 0.04,
                },
                RegionScore {
                    region: 2,
                    probability: 0.65,
                },
            ],
            set_regions: vec![2, 0],
            path_m,
            poses,
            collisions,
            outcome: Outcome {
                decision_success: true,
                reached: true,
                reason: "reached".into(),
                set_size: 2,
                questions: 1,
                intended_region: Some(2),
                chosen_region: Some(2),
                duration_s: end_s,
            },
        }
    }

    /// Sends the episode's events to `sink`, in time order, and returns how many it sent.
    /// Stops after `limit` events when given (a run cut short).
    pub fn play(
        &self,
        sink: &mut dyn EpisodeSink,
        limit: Option<usize>,
    ) -> Result<usize, SinkError> {
        let views: Vec<RoomView<'_>> = self
            .views
            .iter()
            .map(|(region, png)| RoomView {
                region: *region,
                png,
            })
            .collect();
        let mut events: Vec<EpisodeEvent<'_>> = vec![
            EpisodeEvent::Floor {
                plan: &self.floor,
                map: Some(FloorMap {
                    png: &self.map_png,
                    origin_m: self.map_origin_m,
                    metres_per_pixel: MAP_METRES_PER_PIXEL,
                }),
            },
            EpisodeEvent::Chair(ChairShape {
                length_m: 1.1,
                width_m: 0.65,
                height_m: 1.0,
                description: Some("mid-wheel-drive power wheelchair"),
            }),
            EpisodeEvent::Instruction {
                t_s: 0.0,
                text: INSTRUCTION,
            },
            EpisodeEvent::RoomViews {
                t_s: 0.0,
                views: &views,
            },
            EpisodeEvent::Scores {
                t_s: 0.05,
                scores: &self.scores,
            },
            EpisodeEvent::Set {
                t_s: 0.05,
                set: ConformalSet {
                    regions: &self.set_regions,
                    method: "conformal",
                    alpha: Some(0.1),
                    q_hat: Some(0.72),
                },
            },
        ];
        for (i, (speaker, text)) in DIALOGUE.iter().enumerate() {
            events.push(EpisodeEvent::Dialogue {
                t_s: 0.1 + 0.2 * i as f64,
                turn: DialogueTurn {
                    speaker: *speaker,
                    text,
                },
            });
        }
        events.push(EpisodeEvent::Plan {
            t_s: 0.5,
            path_m: &self.path_m,
        });
        let mut collisions = self.collisions.iter().peekable();
        for pose in &self.poses {
            while let Some(c) = collisions.next_if(|c| c.t_s <= pose.t_s) {
                events.push(EpisodeEvent::Collision(*c));
            }
            events.push(EpisodeEvent::Pose(*pose));
        }
        events.extend(collisions.map(|c| EpisodeEvent::Collision(*c)));
        events.push(EpisodeEvent::Outcome {
            t_s: self.outcome.duration_s,
            outcome: &self.outcome,
        });
        let n = limit.map_or(events.len(), |l| l.min(events.len()));
        for ev in &events[..n] {
            sink.event(ev)?;
        }
        Ok(n)
    }
}
