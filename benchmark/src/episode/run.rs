//! Runs one episode: the user speaks, the agent decides (asking when its set is ambiguous), and
//! the wheelchair drives to the chosen room in a physics world of the floor.

use std::path::PathBuf;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use sim::{
    GridConfig, OccupancyGrid, SimWorld, ViewConfig, WheelchairConfig, WheelchairModel, WorldConfig,
};

use agent::conformal::{ConformalError, PredictionSet};
use agent::dialogue::{
    DialogueConfig, DialogueError, DialogueModel, DialogueOutcome, User, run_dialogue,
};
use agent::instruct::InstructionParser;
use agent::nav::{
    DriveFailure, DriveOutcome, DriveTree, Footprint, RoomGoal, drive_to_room_with, grid_clearance,
    shortest_path_m,
};
use agent::scorer::{Scorer, ScorerError};

use crate::describe::Setting;
use crate::person::UserConfig;
use crate::seed::stable_hash;
use episode_events::{
    ChairShape, ConformalSet, DialogueTurn, EpisodeEvent, EpisodeSink, FloorMap, Outcome, Pose,
    RegionScore, RoomView,
};

use super::EpisodeError;
use super::drives::DriveCache;
use super::outcome::{EpisodeKey, EpisodeOutcome, FailureReason, spl};
use super::rule::{SetFn, SetRule};
use super::scene::FloorScene;

/// How episodes run: the person, the dialogue, the drive and its physics.
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeConfig {
    /// The experiment's seed (with the floor, room and setting it seeds the user). Default 0.
    pub seed: u64,
    /// The simulated user.
    pub user: UserConfig,
    /// The dialogue.
    pub dialogue: DialogueConfig,
    /// Whether to drive (false: recognition and dialogue only). Default true.
    pub drive: bool,
    /// Simulated time the drive may take before it times out, seconds. Default 180.
    pub max_sim_time_s: f64,
    /// Simulated time one dialogue turn takes on the recording's timeline, seconds. Default 2.
    pub turn_time_s: f64,
    /// The wheelchair URDF. Default `models/wheelchair.urdf`.
    pub urdf: PathBuf,
    /// The physics world the chair drives in (time step, solver). Default
    /// [`WorldConfig::default`].
    pub world: WorldConfig,
    /// The occupancy grid the chair plans on. Default [`GridConfig::default`].
    pub grid: GridConfig,
}

impl Default for EpisodeConfig {
    fn default() -> Self {
        EpisodeConfig {
            seed: 0,
            user: UserConfig::default(),
            dialogue: DialogueConfig::default(),
            drive: true,
            max_sim_time_s: 180.0,
            turn_time_s: 2.0,
            urdf: PathBuf::from("models/wheelchair.urdf"),
            world: WorldConfig::default(),
            grid: GridConfig::default(),
        }
    }
}

/// What an embodied episode drives in: the floor's grid and the chair model, built once per
/// floor and shared by its episodes.
pub(crate) struct DriveContext<'a> {
    /// The occupancy grid of the floor.
    pub grid: &'a OccupancyGrid,
    /// The wheelchair model.
    pub chair: &'a WheelchairModel,
    /// The physics world's configuration.
    pub world: &'a WorldConfig,
    /// The floor's kept drives: a drive (and a shortest-path reference) already run from the
    /// same start into the same room is taken from here instead of run again. `None` runs every
    /// drive.
    pub drives: Option<&'a DriveCache>,
}

impl std::fmt::Debug for DriveContext<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DriveContext").finish_non_exhaustive()
    }
}

/// Draws the floor map with the offered rooms lettered, for a person who asks to see it (a
/// person at the keyboard; the simulated person never asks).
pub trait OptionsMap {
    /// Draws `scene` with `options` (`(letter, room position)`) marked, and returns what the
    /// agent says about it (where the picture is), or why it could not draw it.
    fn show(&self, scene: &FloorScene, options: &[(String, usize)]) -> Result<String, String>;
}

/// The dialogue's view of the scorer, the predictor and the agent's room descriptions.
struct AgentModel<'a> {
    scene: &'a FloorScene,
    scorer: &'a dyn Scorer,
    set: &'a SetFn,
    rng: ChaCha8Rng,
    map: Option<&'a dyn OptionsMap>,
}

impl DialogueModel for AgentModel<'_> {
    fn score(&mut self, description: &str) -> Result<Vec<f64>, ScorerError> {
        let p = self.scorer.probabilities(&self.scene.views, description)?;
        Ok(normalized_probs(&p))
    }

    fn predict(
        &mut self,
        description: &str,
        probs: &[f64],
    ) -> Result<PredictionSet, ConformalError> {
        self.set.set(description, probs, &mut self.rng)
    }

    fn show_options(&mut self, options: &[(String, usize)]) -> Option<String> {
        let map = self.map?;
        Some(
            map.show(self.scene, options)
                .unwrap_or_else(|e| format!("I could not draw the map: {e}")),
        )
    }
}

/// The seed of the agent's own draws in an episode (randomised set rules).
pub(crate) fn episode_set_rng(key: &EpisodeKey, config: &EpisodeConfig) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(stable_hash(&[
        b"episode-set",
        key.file_stem().as_bytes(),
        &config.seed.to_le_bytes(),
    ]))
}

pub(crate) fn key_of(scene: &FloorScene, target: usize, setting: Setting) -> EpisodeKey {
    EpisodeKey {
        scan: scene.id.scan_id.clone(),
        level: scene.id.level,
        target,
        setting,
    }
}

/// The person of an episode and what the agent can show them.
pub struct Person<'a> {
    /// Who gives the instruction and answers (the simulated person, or one at the keyboard).
    pub user: &'a mut dyn User,
    /// The lettered map the agent shows on request, if it can draw one.
    pub map: Option<&'a dyn OptionsMap>,
}

/// The agent's side of an episode: its scorer and its instruction parser (its set rule is
/// given per episode).
#[derive(Clone, Copy)]
pub struct Agent<'a> {
    /// Scores a description against the floor's room views.
    pub scorer: &'a dyn Scorer,
    /// Turns what the person says into the description the scorer takes.
    pub parser: &'a dyn InstructionParser,
}

impl std::fmt::Debug for Agent<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Agent")
            .field("scorer", &self.scorer.name())
            .finish_non_exhaustive()
    }
}

pub(crate) fn position(scene: &FloorScene, target: usize) -> Result<usize, EpisodeError> {
    scene
        .position_of(target)
        .ok_or_else(|| EpisodeError::Floor {
            floor: scene.id.to_string(),
            message: format!("region {target} is not a room of this floor"),
        })
}

/// Runs one episode on `scene`: `person` (the simulated person who means `key.target` and
/// speaks at `key.setting` when `None`) gives the instruction; the agent decides with `rule`
/// and, with `drive`, the chair drives to the chosen room. `key.target` is the room the person
/// means, which only the benchmark's figures use (whether the task succeeded, SPL); the agent
/// learns it only from what the person says. Events go to `sink`. Failures of the task are
/// data in the outcome; an error is returned only when the episode could not run at all.
pub(crate) fn run_one(
    scene: &FloorScene,
    drive: Option<&DriveContext<'_>>,
    config: &EpisodeConfig,
    key: &EpisodeKey,
    episode: (Agent<'_>, SetRule<'_>, Option<Person<'_>>),
    sink: &mut dyn EpisodeSink,
) -> Result<EpisodeOutcome, EpisodeError> {
    let (agent, rule, person) = episode;
    let room = position(scene, key.target)?;
    match person {
        Some(person) => run_with(scene, drive, config, key, (agent, rule, person), sink),
        None => {
            let mut simulated = scene.person(room, key.setting, &config.user, config.seed);
            let person = Person {
                user: &mut simulated,
                map: None,
            };
            run_with(scene, drive, config, key, (agent, rule, person), sink)
        }
    }
}

/// [`run_one`] with its person.
fn run_with(
    scene: &FloorScene,
    drive: Option<&DriveContext<'_>>,
    config: &EpisodeConfig,
    key: &EpisodeKey,
    episode: (Agent<'_>, SetRule<'_>, Person<'_>),
    sink: &mut dyn EpisodeSink,
) -> Result<EpisodeOutcome, EpisodeError> {
    let (agent, rule, person) = episode;
    let target = key.target;
    let recording = sink.is_recording();
    if recording {
        record_static(scene, sink)?;
    }
    let user = person.user;
    let mut model = AgentModel {
        scene,
        scorer: agent.scorer,
        set: rule.set,
        rng: episode_set_rng(key, config),
        map: person.map,
    };
    let percept = scene
        .percept(agent.scorer)
        .map_err(|source| DialogueError::Score {
            description: "the agent's reading of the rooms".into(),
            source,
        })?;
    let dialogue = run_dialogue(user, agent.parser, &mut model, &percept, &config.dialogue)?;
    let t_decided = if recording {
        record_decision(scene, &dialogue, rule, config.turn_time_s, sink)?
    } else {
        0.0
    };
    let mut out = decided_outcome(scene, key, &dialogue, rule.name, rule.alpha, config);
    let chosen_region = out.chosen;
    if let (true, Some(ctx)) = (config.drive, drive) {
        drive_episode(
            scene,
            ctx,
            target,
            chosen_region,
            config,
            t_decided,
            recording,
            sink,
            &mut out,
        )?;
    } else {
        decide_without_drive(&mut out);
    }
    if recording {
        let outcome = Outcome {
            decision_success: out.recognition_success,
            reached: out.navigation_success,
            reason: out.failure_reason.name().to_string(),
            set_size: out.set_size,
            questions: out.questions,
            intended_region: Some(target),
            chosen_region: out.chosen,
            duration_s: t_decided + out.sim_time_s,
        };
        sink.event(&EpisodeEvent::Outcome {
            t_s: t_decided + out.sim_time_s,
            outcome: &outcome,
        })?;
    }
    Ok(out)
}

/// Recognition only: the task is the decision.
pub(crate) fn decide_without_drive(out: &mut EpisodeOutcome) {
    out.navigation_success = out.chosen.is_some();
    out.task_success = out.recognition_success;
}

/// Probabilities as the agent uses them: in f64, renormalised to sum to 1 (a row summing to 0
/// is kept as it is).
pub(crate) fn normalized_probs(p: &[f32]) -> Vec<f64> {
    let v: Vec<f64> = p.iter().map(|&x| f64::from(x)).collect();
    let s: f64 = v.iter().sum();
    if s > 0.0 {
        v.iter().map(|x| x / s).collect()
    } else {
        v
    }
}

/// The outcome of an episode once its dialogue has decided, before any drive: what the agent
/// chose, whether that was the intended room, and the dialogue's figures.
pub(crate) fn decided_outcome(
    scene: &FloorScene,
    key: &EpisodeKey,
    dialogue: &DialogueOutcome,
    method: &str,
    alpha: Option<f64>,
    config: &EpisodeConfig,
) -> EpisodeOutcome {
    let room = scene.position_of(key.target);
    let chosen = dialogue.chosen;
    let chosen_region = chosen
        .and_then(|c| scene.floor.regions.get(c))
        .map(|r| r.index);
    let recognition_success = chosen.is_some() && chosen == room;
    EpisodeOutcome {
        scan: key.scan.clone(),
        level: key.level,
        target: key.target,
        setting: key.setting,
        seed: config.seed,
        alpha,
        method: method.to_string(),
        instruction: dialogue.instruction.clone(),
        chosen: chosen_region,
        recognition_success,
        navigation_success: false,
        task_success: false,
        asked_help: dialogue.asked_help(),
        questions: dialogue.questions,
        dialogue_end: Some(dialogue.end),
        set_size: dialogue.first_set().len(),
        first_set_covered: room.is_some_and(|r| dialogue.first_set().contains(&r)),
        options_read: dialogue.options_read,
        max_options_read: dialogue.max_options_read,
        words_spoken: dialogue.words_spoken,
        uncalibrated_sets: dialogue.rounds.iter().filter(|r| !r.calibrated).count(),
        rooms_on_floor: scene.rooms(),
        path_length_m: 0.0,
        shortest_path_m: None,
        spl: 0.0,
        collisions: 0,
        sim_time_s: 0.0,
        failure_reason: if recognition_success {
            FailureReason::None
        } else {
            FailureReason::WrongRoom
        },
        error: None,
        transcript: dialogue.transcript.turns.clone(),
    }
}

#[allow(clippy::too_many_arguments)]
pub(crate) fn drive_episode(
    scene: &FloorScene,
    ctx: &DriveContext<'_>,
    target: usize,
    chosen_region: Option<usize>,
    config: &EpisodeConfig,
    t0: f64,
    recording: bool,
    sink: &mut dyn EpisodeSink,
    out: &mut EpisodeOutcome,
) -> Result<(), EpisodeError> {
    let grid = ctx.grid;
    let floor_err = |m: String| EpisodeError::Floor {
        floor: scene.id.to_string(),
        message: m,
    };
    let drive_cfg = super::drives::drive_config(config, ctx.chair);
    let start = match ctx.drives {
        Some(cache) => cache.start(target, || scene.start_pose(grid, target, &drive_cfg)),
        None => scene.start_pose(grid, target, &drive_cfg),
    };
    let (_, start) = start.ok_or_else(|| floor_err("no free cell to start from".into()))?;
    let footprint_of = |region: usize| {
        scene
            .floor
            .region(region)
            .ok_or_else(|| floor_err(format!("region {region} is not on the floor")))
            .and_then(|r| Footprint::new(&r.footprint).map_err(|e| floor_err(e.to_string())))
    };
    // The reference for SPL is the intended room, whichever room the agent chose, and it ends
    // where the arrival test declares success (the arrival depth, as the drive's own
    // reference); a failed reference plan leaves it unknown.
    let intended = footprint_of(target)?;
    let reference = || {
        RoomGoal::new(grid, intended, drive_cfg.arrive_depth_m)
            .ok()
            .and_then(|goal| shortest_path_m(grid, [start.x_m, start.y_m], &goal).ok())
    };
    out.shortest_path_m = match ctx.drives {
        Some(cache) => cache.reference(&start, target, reference),
        None => reference(),
    };
    let Some(chosen) = chosen_region else {
        out.failure_reason = FailureReason::WrongRoom;
        return Ok(());
    };
    let footprint = footprint_of(chosen)?;
    let clearance = || grid_clearance(grid, &drive_cfg.planner);
    let clearance = match ctx.drives {
        Some(cache) => cache.clearance(&drive_cfg.planner, clearance),
        None => clearance(),
    };
    let placed = || -> Result<SimWorld, EpisodeError> {
        let mut world = scene.world(ctx.world)?;
        world
            .spawn_model(ctx.chair, start)
            .map_err(|e| scene.sim_err("placing the wheelchair", e))?;
        Ok(world)
    };
    // The episode's reference is the intended room's, planned above: the drive's own (into the
    // chosen room) is not needed.
    let kept;
    let fresh;
    let drive: &DriveOutcome = match ctx.drives {
        Some(cache) => {
            kept = cache.drive(&start, chosen, drive_cfg.time_limit_s, || {
                // The drives from one start share the steps they take with the same commands.
                let tree = cache.tree(&start, || {
                    DriveTree::new(&placed()?)
                        .map_err(|e| scene.sim_err("placing the wheelchair", e))
                })?;
                let mut world = tree.world();
                let d = drive_to_room_with(
                    &mut world,
                    grid,
                    clearance.clone(),
                    &footprint,
                    &drive_cfg,
                    false,
                )?;
                world.finish();
                Ok::<_, EpisodeError>(d)
            })?;
            &kept
        }
        None => {
            let mut world = placed()?;
            fresh = drive_to_room_with(&mut world, grid, clearance, &footprint, &drive_cfg, false)?;
            &fresh
        }
    };
    out.navigation_success = drive.reached;
    out.task_success = drive.reached && chosen == target;
    out.path_length_m = drive.path_length_m;
    out.collisions = drive.collisions;
    out.sim_time_s = drive.sim_time_s;
    out.spl = spl(out.task_success, out.shortest_path_m, out.path_length_m);
    out.failure_reason = match drive.failure {
        Some(DriveFailure::NoPath) => FailureReason::NoPath,
        Some(DriveFailure::CollisionStop) => FailureReason::CollisionStop,
        Some(DriveFailure::Stuck) => FailureReason::Stuck,
        Some(DriveFailure::Timeout) => FailureReason::Timeout,
        Some(DriveFailure::RoomTooSmall) => FailureReason::RoomTooSmall,
        None if chosen != target => FailureReason::WrongRoom,
        None => FailureReason::None,
    };
    if recording {
        if let Some(plan) = drive.plans.first() {
            sink.event(&EpisodeEvent::Plan {
                t_s: t0,
                path_m: plan,
            })?;
        }
        for p in &drive.trace {
            sink.event(&EpisodeEvent::Pose(Pose {
                t_s: t0 + p.t_s,
                x_m: p.x_m,
                y_m: p.y_m,
                yaw_rad: p.yaw_rad,
                velocity: None,
            }))?;
        }
    }
    Ok(())
}

fn record_static(scene: &FloorScene, sink: &mut dyn EpisodeSink) -> Result<(), EpisodeError> {
    let view = ViewConfig::default();
    let png_err = |e: sim::SimError| scene.sim_err("rendering the floor map", e);
    let topdown = sim::TopDownScene::new(&scene.floor, &scene.meshes, &view).map_err(png_err)?;
    let frame = topdown.map_frame();
    let png = topdown.render_map().to_png().map_err(png_err)?;
    let plan = scene.floor_plan();
    sink.event(&EpisodeEvent::Floor {
        plan: &plan,
        map: Some(FloorMap {
            png: &png,
            origin_m: [frame.x_min_m, frame.y_max_m],
            metres_per_pixel: frame.m_per_px,
        }),
    })?;
    sink.event(&EpisodeEvent::Chair(ChairShape {
        length_m: 1.1,
        width_m: 0.64,
        height_m: 1.0,
        description: Some("mid-wheel-drive power chair (models/wheelchair.urdf)"),
    }))?;
    Ok(())
}

/// Records the instruction, the views, the scores and sets of each round and the dialogue;
/// returns the time the decision was made.
fn record_decision(
    scene: &FloorScene,
    dialogue: &DialogueOutcome,
    rule: SetRule<'_>,
    turn_time_s: f64,
    sink: &mut dyn EpisodeSink,
) -> Result<f64, EpisodeError> {
    let pngs: Vec<(usize, Vec<u8>)> = scene
        .views
        .rooms
        .iter()
        .map(|v| v.image.to_png().map(|png| (v.region, png)))
        .collect::<Result<_, _>>()
        .map_err(|e| scene.sim_err("encoding a room view", e))?;
    let views: Vec<RoomView<'_>> = pngs
        .iter()
        .map(|(region, png)| RoomView {
            region: *region,
            png,
        })
        .collect();
    let mut t = 0.0;
    let mut turns = dialogue.transcript.turns.iter();
    if let Some(first) = turns.next() {
        sink.event(&EpisodeEvent::Instruction {
            t_s: t,
            text: &first.text,
        })?;
        sink.event(&EpisodeEvent::Dialogue {
            t_s: t,
            turn: DialogueTurn {
                speaker: first.speaker,
                text: &first.text,
            },
        })?;
    }
    sink.event(&EpisodeEvent::RoomViews {
        t_s: t,
        views: &views,
    })?;
    let region_of = |pos: usize| scene.floor.regions.get(pos).map_or(pos, |r| r.index);
    for round in &dialogue.rounds {
        t += 0.5 * turn_time_s;
        let scores: Vec<RegionScore> = round
            .probs
            .iter()
            .enumerate()
            .map(|(i, &p)| RegionScore {
                region: region_of(i),
                probability: p.clamp(0.0, 1.0),
            })
            .collect();
        if !scores.is_empty() {
            sink.event(&EpisodeEvent::Scores {
                t_s: t,
                scores: &scores,
            })?;
        }
        let regions: Vec<usize> = round.set.iter().map(|&p| region_of(p)).collect();
        let q = rule.set.q_hat(round.description.as_deref());
        // Only the first set is the rule's, with its guarantee: a set formed again after the
        // person added detail is labelled as such, with no alpha or q_hat to claim.
        let (method, alpha, q_hat) = if round.calibrated {
            (rule.name.to_string(), rule.alpha, q)
        } else {
            (
                format!("{} (re-scored, uncalibrated)", rule.name),
                None,
                None,
            )
        };
        sink.event(&EpisodeEvent::Set {
            t_s: t,
            set: ConformalSet {
                regions: &regions,
                method: &method,
                alpha,
                q_hat,
            },
        })?;
    }
    for turn in turns {
        t += turn_time_s;
        sink.event(&EpisodeEvent::Dialogue {
            t_s: t,
            turn: DialogueTurn {
                speaker: turn.speaker,
                text: &turn.text,
            },
        })?;
    }
    Ok(t + 0.5 * turn_time_s)
}

/// An error outcome for `key` (the batch records it and goes on).
pub fn failed_outcome(
    key: &EpisodeKey,
    config: &EpisodeConfig,
    rule: SetRule<'_>,
    e: &EpisodeError,
) -> EpisodeOutcome {
    EpisodeOutcome::failed(
        key,
        config.seed,
        rule.alpha,
        rule.name,
        // The error and its causes on one line, as the episode's record keeps it.
        agent::error_chain(e),
    )
}

/// The wheelchair of `config.urdf`, loaded once and shared by every episode of a run.
///
/// # Errors
///
/// [`EpisodeError::Wheelchair`] naming the file.
pub(crate) fn load_wheelchair(config: &EpisodeConfig) -> Result<WheelchairModel, EpisodeError> {
    WheelchairModel::from_file(&config.urdf, &WheelchairConfig::default()).map_err(|source| {
        EpisodeError::Wheelchair {
            path: config.urdf.clone(),
            source: Box::new(source),
        }
    })
}
