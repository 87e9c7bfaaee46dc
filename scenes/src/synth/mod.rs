//! A deterministic generator of synthetic houses in the Matterport3D format.
//!
//! Real Matterport3D cannot be shipped, so the project's default data (for training the room
//! recogniser, for calibration and for the experiment) is generated here and written in the
//! official layout, so that real and synthetic floors go through the same loader.
//!
//! A house has one to three levels, stacked [`SynthConfig::slab_thickness_m`] plus the
//! ceiling height apart (about 3 m). Each level is a floor plan of rectangular rooms and
//! corridors ([`plan`]): 5 to 80 regions, about 34 on average, with room types following
//! Matterport3D's label mix ([`labels`]); every room is reachable through doors at least
//! 0.9 m wide, corridors are at least 1.2 m wide, and a multi-level house has a stairwell in
//! the same place on every level. Rooms are furnished with mpcat40 objects of real dimensions
//! and named colours and materials ([`furnish`], [`palette`]), leaving doorways and a 0.9 m
//! path clear. Each region gets a mesh ([`mesh`]): its patterned floor, its walls with the
//! door openings cut out, and its furniture drawn so that it reads from above.
//!
//! Determinism: a house's random numbers come from a ChaCha8 generator seeded with the
//! dataset seed on the stream of the house's index, so a house depends on `(seed, index)` and
//! the configuration only, and a dataset is byte-identical whatever the number of threads.
//!
//! Files: [`generate_dataset`] writes `<out>/<scan_id>/house_segmentations/<scan_id>.house`,
//! `region_segmentations/region<k>.ply` and the sidecar [`annotations::ANNOTATIONS_FILE`]
//! with each object's colour, material and size, which the `.house` format cannot carry.

pub mod annotations;
mod furnish;
mod geom;
pub mod labels;
mod mesh;
pub mod palette;
pub mod plan;
mod stats;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

pub use annotations::{ObjectAnnotation, RegionAnnotation, SynthAnnotations};
pub use palette::Material;
pub use stats::{DatasetSummary, HouseSummary, LEVEL_BUCKETS};

use crate::mesh::RegionMesh;
use crate::model::{Aabb, Category, House, Level, Object, OrientedBox, Portal, Region};
use crate::taxonomy::Mpcat40;
use furnish::{RoomDoor, RoomInput};
use geom::{pick_weighted, q, uniform};
use mesh::{DOOR_HEIGHT_M, RegionInput, WallOpening};
use plan::{FloorPlan, LevelSpec, PortalKind, StairsCore, plan_floor};

/// How synthetic houses are made. Every length is in metres.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SynthConfig {
    /// Relative weights of houses with 1, 2, 3, ... levels (the first entry is one level).
    /// Default `[0.25, 0.40, 0.35]`: 2.1 levels a house on average, as Matterport3D's 90
    /// houses gave 189 single-floor scenes.
    pub level_weights: Vec<f64>,
    /// The median number of regions on a level (hallways and stairs included). Default 29.
    pub rooms_median: f64,
    /// The spread of regions per level: the standard deviation of its natural logarithm.
    /// Default 0.55, which with the median gives a mean of about 34 and floors from about 5
    /// to about 80 regions.
    pub rooms_log_sd: f64,
    /// The fewest regions on a level. Default 5.
    pub rooms_min: usize,
    /// The most regions on a level. Default 80.
    pub rooms_max: usize,
    /// The range of ceiling heights (the regions' heights), metres. Default `[2.5, 3.0]`.
    pub ceiling_height_m: [f64; 2],
    /// The thickness of the slab between levels, metres. Default 0.3.
    pub slab_thickness_m: f64,
    /// The range of door widths, metres. Default `[0.9, 1.2]`: a power wheelchair needs 0.9.
    pub door_width_m: [f64; 2],
    /// The range of corridor widths, metres. Default `[1.3, 2.0]`.
    pub corridor_width_m: [f64; 2],
    /// The range of the depth of a band of rooms along a corridor, metres. Default
    /// `[4.8, 7.0]`.
    pub room_depth_m: [f64; 2],
    /// The range of corridor lengths a floor aims at, metres; floors with more rooms get more
    /// corridors. Default `[12.0, 26.0]`.
    pub corridor_length_m: [f64; 2],
}

impl Default for SynthConfig {
    fn default() -> Self {
        SynthConfig {
            level_weights: vec![0.25, 0.40, 0.35],
            rooms_median: 29.0,
            rooms_log_sd: 0.55,
            rooms_min: 5,
            rooms_max: 80,
            ceiling_height_m: [2.5, 3.0],
            slab_thickness_m: 0.3,
            door_width_m: [0.9, 1.2],
            corridor_width_m: [1.3, 2.0],
            room_depth_m: [4.8, 7.0],
            corridor_length_m: [12.0, 26.0],
        }
    }
}

impl SynthConfig {
    /// Checks that every field makes sense.
    ///
    /// # Errors
    ///
    /// [`SynthError::InvalidConfig`] naming the first field that does not.
    pub fn validate(&self) -> Result<(), SynthError> {
        let bad =
            |field: &'static str, reason: String| Err(SynthError::InvalidConfig { field, reason });
        if self.level_weights.is_empty()
            || self
                .level_weights
                .iter()
                .any(|w| !w.is_finite() || *w < 0.0)
            || self.level_weights.iter().sum::<f64>() <= 0.0
        {
            return bad(
                "level_weights",
                format!(
                    "expected non-negative weights with a positive sum, found {:?}",
                    self.level_weights
                ),
            );
        }
        if !(self.rooms_median.is_finite() && self.rooms_median >= 1.0) {
            return bad(
                "rooms_median",
                format!("expected at least 1, found {}", self.rooms_median),
            );
        }
        if !(self.rooms_log_sd.is_finite() && self.rooms_log_sd >= 0.0) {
            return bad(
                "rooms_log_sd",
                format!("expected at least 0, found {}", self.rooms_log_sd),
            );
        }
        if self.rooms_min < 3 || self.rooms_min > self.rooms_max {
            return bad(
                "rooms_min",
                format!(
                    "expected 3 <= rooms_min <= rooms_max, found {} and {}",
                    self.rooms_min, self.rooms_max
                ),
            );
        }
        let ranges: [(&'static str, [f64; 2], f64); 5] = [
            ("ceiling_height_m", self.ceiling_height_m, 2.2),
            ("door_width_m", self.door_width_m, 0.6),
            ("corridor_width_m", self.corridor_width_m, 0.9),
            ("room_depth_m", self.room_depth_m, 3.0),
            ("corridor_length_m", self.corridor_length_m, 3.0),
        ];
        for (field, [lo, hi], least) in ranges {
            if !(lo.is_finite() && hi.is_finite() && lo >= least && lo <= hi) {
                return bad(
                    field,
                    format!(
                        "expected a range [lo, hi] with {least} <= lo <= hi, found [{lo}, {hi}]"
                    ),
                );
            }
        }
        if self.corridor_width_m[0] < self.door_width_m[0] {
            return bad(
                "corridor_width_m",
                format!(
                    "corridors must be at least as wide as the narrowest door ({} m), found {} m",
                    self.door_width_m[0], self.corridor_width_m[0]
                ),
            );
        }
        if self.door_width_m[1] > 2.0 {
            return bad(
                "door_width_m",
                format!("expected at most 2 m, found {}", self.door_width_m[1]),
            );
        }
        if !(self.slab_thickness_m.is_finite() && self.slab_thickness_m >= 0.0) {
            return bad(
                "slab_thickness_m",
                format!("expected at least 0, found {}", self.slab_thickness_m),
            );
        }
        Ok(())
    }
}

/// What can go wrong generating or writing synthetic houses.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SynthError {
    /// A configuration field is out of range.
    #[error("invalid synthetic-house configuration: `{field}`: {reason}")]
    InvalidConfig {
        /// The field.
        field: &'static str,
        /// What was expected and found.
        reason: String,
    },
    /// No floor plan could be made for a level (this points at an unusual configuration).
    #[error("house {scan_id}, level {level}: {reason}")]
    Layout {
        /// The scan id.
        scan_id: String,
        /// The level.
        level: usize,
        /// What failed.
        reason: String,
    },
    /// A file or folder could not be read or created.
    #[error("cannot read or create {}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The annotations sidecar could not be encoded or decoded.
    #[error("{}: the annotations are not valid JSON of their format", path.display())]
    Json {
        /// The file.
        path: PathBuf,
        /// The JSON error.
        #[source]
        source: serde_json::Error,
    },
    /// The annotations sidecar is of another format or version.
    #[error("{}: {reason}", path.display())]
    Annotations {
        /// The file.
        path: PathBuf,
        /// What was expected and found.
        reason: String,
    },
    /// A scan could not be written.
    #[error("cannot write scan {scan_id}")]
    Write {
        /// The scan id.
        scan_id: String,
        /// Why.
        #[source]
        source: crate::error::Error,
    },
}

/// One generated house with everything written for it.
#[derive(Debug, Clone, PartialEq)]
pub struct SynthScan {
    /// The house.
    pub house: House,
    /// Each region's mesh, by region index.
    pub meshes: BTreeMap<usize, RegionMesh>,
    /// The sidecar: colours, materials and sizes.
    pub annotations: SynthAnnotations,
}

/// The scan id of house `index` of a dataset made with `seed`: `synth-s<seed>-h<index>`,
/// the index zero-padded to four digits so that ids sort in index order.
pub fn scan_id(seed: u64, index: usize) -> String {
    format!("synth-s{seed}-h{index:04}")
}

/// The random generator of house `index` of a dataset made with `seed`.
fn house_rng(seed: u64, index: usize) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(index as u64);
    rng
}

/// The categories every synthetic house lists: one per mpcat40 category, with
/// `index == mapping_index ==` the mpcat40 index and the category's name (spaces for
/// underscores) as the raw name.
pub fn synth_categories() -> Vec<Category> {
    Mpcat40::ALL
        .iter()
        .map(|&c| Category {
            index: c.index() as usize,
            mapping_index: i64::from(c.index()),
            name: c.name().replace('_', " "),
            mpcat40: c,
        })
        .collect()
}

/// Generates house `index` of the dataset made with `seed`: the house and its region meshes.
/// Pure and deterministic.
///
/// # Errors
///
/// [`SynthError::InvalidConfig`] for a bad configuration, [`SynthError::Layout`] when a level
/// cannot be planned.
pub fn generate_house(
    config: &SynthConfig,
    seed: u64,
    index: usize,
) -> Result<(House, BTreeMap<usize, RegionMesh>), SynthError> {
    let scan = generate_scan(config, seed, index)?;
    Ok((scan.house, scan.meshes))
}

/// Like [`generate_house`], with the annotations sidecar.
///
/// # Errors
///
/// As [`generate_house`].
pub fn generate_scan(
    config: &SynthConfig,
    seed: u64,
    index: usize,
) -> Result<SynthScan, SynthError> {
    config.validate()?;
    build_scan(config, seed, index)
}

/// [`generate_scan`] for a configuration that has passed [`SynthConfig::validate`].
fn build_scan(config: &SynthConfig, seed: u64, index: usize) -> Result<SynthScan, SynthError> {
    let id = scan_id(seed, index);
    let mut rng = house_rng(seed, index);
    let levels = pick_weighted(&mut rng, &config.level_weights).map_or(1, |i| i + 1);
    let ceiling = q(uniform(
        &mut rng,
        config.ceiling_height_m[0],
        config.ceiling_height_m[1],
    ));
    let spacing = q(ceiling + config.slab_thickness_m);
    // A single-level house sometimes has stairs down to a basement that is not part of it.
    let stairs = (levels > 1 || rng.random_bool(0.15)).then(|| {
        // The stairwell's band must hold the flights (3.4 m) and a clear doorway (1 m).
        let lo = config.room_depth_m[0].max(4.8);
        let hi = config.room_depth_m[1].max(lo);
        StairsCore {
            width_m: q(uniform(&mut rng, 2.4, 3.0)),
            depth_m: q(uniform(&mut rng, lo, hi)),
        }
    });
    let level_seeds: Vec<u64> = (0..levels).map(|_| rng.random()).collect();

    let mut out = SynthScan {
        house: House {
            scan_id: id.clone(),
            levels: Vec::new(),
            regions: Vec::new(),
            portals: Vec::new(),
            objects: Vec::new(),
            categories: synth_categories(),
            region_dir: None,
        },
        meshes: BTreeMap::new(),
        annotations: SynthAnnotations {
            format: annotations::ANNOTATIONS_FORMAT.to_owned(),
            version: annotations::ANNOTATIONS_VERSION,
            scan_id: id.clone(),
            seed,
            index,
            regions: Vec::new(),
            objects: Vec::new(),
        },
    };
    for (level, &level_seed) in level_seeds.iter().enumerate() {
        let mut lrng = ChaCha8Rng::seed_from_u64(level_seed);
        let spec = LevelSpec {
            target_rooms: sample_room_count(&mut lrng, config),
            level,
            levels,
            stairs,
        };
        let plan = plan_floor(&mut lrng, config, &spec).map_err(|reason| SynthError::Layout {
            scan_id: id.clone(),
            level,
            reason,
        })?;
        let z0 = q(level as f64 * spacing);
        add_level(
            &mut out,
            &mut lrng,
            &plan,
            level,
            z0,
            ceiling,
            level + 1 < levels,
        );
    }
    Ok(out)
}

/// Draws the number of regions of a level: log-normal around the median, within the range.
fn sample_room_count(rng: &mut impl Rng, config: &SynthConfig) -> usize {
    let ln = config.rooms_median.ln() + config.rooms_log_sd * geom::normal(rng);
    (ln.exp().round() as usize).clamp(config.rooms_min, config.rooms_max)
}

/// Turns a level's plan into regions, portals, objects, meshes and annotations.
fn add_level(
    out: &mut SynthScan,
    rng: &mut impl Rng,
    plan: &FloorPlan,
    level: usize,
    z0: f64,
    height: f64,
    level_above: bool,
) {
    let base = out.house.regions.len();
    let mut openings: Vec<Vec<WallOpening>> = vec![Vec::new(); plan.rooms.len()];
    for d in &plan.doors {
        for &r in &d.rooms {
            if let Some(side) = d.span.side_of(&plan.rooms[r].rect) {
                openings[r].push(WallOpening {
                    side,
                    span: d.span,
                    kind: d.kind,
                });
            }
        }
        let (top, t) = match d.kind {
            PortalKind::Door => (DOOR_HEIGHT_M, furnish::WALL_HALF_M),
            PortalKind::Opening => (height, furnish::WALL_HALF_M),
        };
        let s = d.span;
        let (min, max) = if s.along_x {
            ([s.s0, s.c - t, z0], [s.s1, s.c + t, q(z0 + top)])
        } else {
            ([s.c - t, s.s0, z0], [s.c + t, s.s1, q(z0 + top)])
        };
        out.house.portals.push(Portal {
            index: out.house.portals.len(),
            regions: [base + d.rooms[0], base + d.rooms[1]],
            label: d.kind.label().to_owned(),
            bbox: Aabb {
                min: min.map(q),
                max: max.map(q),
            },
        });
    }

    let mut level_box: Option<Aabb> = None;
    for (i, room) in plan.rooms.iter().enumerate() {
        let region_index = base + i;
        let r = room.rect;
        let bbox = Aabb {
            min: [r.x0, r.y0, z0],
            max: [r.x1, r.y1, q(z0 + height)],
        };
        level_box = Some(level_box.map_or(bbox, |b| b.union(&bbox)));
        out.house.regions.push(Region {
            index: region_index,
            level,
            label: room.label,
            position: [q(r.cx()), q(r.cy()), z0],
            bbox,
            height_m: height,
            footprint: r.corners_ccw().to_vec(),
            floor_z: z0,
        });

        // Each room draws from its own generator, so furnishing one room never shifts another.
        let mut rrng = ChaCha8Rng::seed_from_u64(rng.random());
        let finish = palette::floor_finish(&mut rrng, room.label);
        let paint = palette::wall_paint(&mut rrng);
        out.annotations.regions.push(RegionAnnotation {
            region_index,
            level,
            label: room.label.code().to_owned(),
            floor_material: finish.swatch.material,
            floor_color: finish.swatch.name.to_owned(),
            wall_color: paint.name.to_owned(),
        });
        let doors: Vec<RoomDoor> = openings[i]
            .iter()
            .map(|o| RoomDoor {
                side: o.side,
                span: o.span,
            })
            .collect();
        let items = furnish::furnish(
            &mut rrng,
            &RoomInput {
                label: room.label,
                rect: r,
                doors: &doors,
                height_m: height,
                level_above,
            },
        );
        let first = out.house.objects.len();
        for (k, it) in items.iter().enumerate() {
            let object_index = first + k;
            let f = it.forward;
            out.house.objects.push(Object {
                index: object_index,
                region: region_index,
                category: out.house.categories.get(it.cat.index() as usize).cloned(),
                obb: OrientedBox {
                    center: [
                        q(it.rect.cx()),
                        q(it.rect.cy()),
                        q(z0 + (it.z0 + it.z1) / 2.0),
                    ],
                    axis0: [f[0] + 0.0, f[1] + 0.0, 0.0],
                    axis1: [-f[1] + 0.0, f[0] + 0.0, 0.0],
                    radii: [
                        q(it.depth() / 2.0),
                        q(it.width() / 2.0),
                        q((it.z1 - it.z0) / 2.0),
                    ],
                },
            });
            out.annotations.objects.push(ObjectAnnotation {
                object_index,
                region_index,
                category: it.cat.name().to_owned(),
                name: it.name.to_owned(),
                color: it.color.name.to_owned(),
                color_rgb: it.color.rgb,
                material: it.color.material,
                secondary_color: it.accent.name.to_owned(),
                secondary_material: it.accent.material,
                size_class: it.size_class.to_owned(),
            });
        }
        let indexed: Vec<(usize, &furnish::Item)> = items
            .iter()
            .enumerate()
            .map(|(k, it)| (first + k, it))
            .collect();
        let mesh = mesh::region_mesh(
            &mut rrng,
            &RegionInput {
                rect: r,
                floor_z: z0,
                height_m: height,
                floor: finish,
                wall: paint,
                openings: &openings[i],
                items: &indexed,
            },
        );
        out.meshes.insert(region_index, mesh);
    }
    let bbox = level_box.unwrap_or(Aabb {
        min: [0.0, 0.0, z0],
        max: [0.0, 0.0, z0],
    });
    out.house.levels.push(Level {
        index: level,
        label: "-".to_owned(),
        position: [
            q((bbox.min[0] + bbox.max[0]) / 2.0),
            q((bbox.min[1] + bbox.max[1]) / 2.0),
            z0,
        ],
        bbox,
    });
}

/// Generates `houses` houses with `seed` in parallel and writes them under `out` in the
/// Matterport3D layout, with each scan's annotations sidecar. The files are the same whatever
/// the number of threads. The unfinished scans that a killed run left in `out` (hidden
/// `*.partial` folders) are removed first, so `out` must not be shared with another
/// generation running at the same time. Returns what was made, in index order.
///
/// # Errors
///
/// [`SynthError::InvalidConfig`] for a bad configuration, [`SynthError::Io`] when `out`
/// cannot be created, the errors of [`generate_scan`], and [`SynthError::Write`] when a scan
/// cannot be written. Scans written before an error stay on disk.
pub fn generate_dataset(
    out: &Path,
    houses: usize,
    seed: u64,
    config: &SynthConfig,
) -> Result<DatasetSummary, SynthError> {
    config.validate()?;
    std::fs::create_dir_all(out).map_err(|source| SynthError::Io {
        path: out.to_path_buf(),
        source,
    })?;
    // A killed generation leaves its unfinished scans under hidden temporary names; a rerun
    // clears them, so that it gives the same dataset as an uninterrupted run.
    atomicio::remove_partials(out).map_err(|e| SynthError::Io {
        path: e.path().to_path_buf(),
        source: e.into_io(),
    })?;
    let summaries: Vec<Result<HouseSummary, SynthError>> = (0..houses)
        .into_par_iter()
        .map(|i| {
            let scan = build_scan(config, seed, i)?;
            // The sidecar goes into the scan folder before it is renamed into place.
            let sidecar = scan
                .annotations
                .to_json(&SynthAnnotations::path(&out.join(&scan.house.scan_id)))?;
            crate::dataset::write_scan_with_files(
                out,
                &scan.house,
                &scan.meshes,
                &[(annotations::ANNOTATIONS_FILE, sidecar.as_bytes())],
            )
            .map_err(|source| SynthError::Write {
                scan_id: scan.house.scan_id.clone(),
                source,
            })?;
            Ok(HouseSummary::new(&scan.house, Some(&scan.meshes)))
        })
        .collect();
    let houses = summaries.into_iter().collect::<Result<Vec<_>, _>>()?;
    Ok(DatasetSummary { seed, houses })
}
