//! The embodied sweep of one floor: every instruction, under every set rule at every point of
//! its sweep (every alpha of a conformal method), through the whole dialogue with the simulated
//! person (questions, answers, re-scores) and the drive to the room the dialogue ends on.
//!
//! Three things make it cheap without changing a single outcome:
//! - a drive depends only on the floor, the start and the room, so every (start, room) drive is
//!   run once ([`DriveCache`]) and shared by every instruction, rule and alpha that ends there;
//! - a dialogue depends on its rule only through the sets the rule forms on the rows it scores,
//!   so when the next alpha forms the same sets on those rows, the dialogue (and its outcome)
//!   is the one already run (and a dialogue that stopped at a text not scored yet stops there
//!   again, so a pass runs it once for all the alphas it serves);
//! - a narrow dialogue whose first set holds a room reads only the rows of its later rounds,
//!   not their sets ([`agent::dialogue::steered_by_later_sets`]), so every rule and alpha that
//!   forms the same first set (and a set on each later row) has the same dialogue: it is run
//!   once per instruction, strategy and first set, and shared between the rules;
//! - the person's more detailed answers are scored in batches, each text once per floor: the
//!   dialogues run in passes, a pass collecting the texts it could not score yet, and the next
//!   pass running again only the dialogues that stopped at one (the finished ones are kept).
//!
//! Each outcome is built by the same code as [`super::run_episode`]'s
//! (`decided_outcome`, `drive_episode`), with the instruction's first description scored as
//! the experiment scored it for its recognition curves.

use std::cell::OnceCell;
use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::sync::Arc;

use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use agent::baselines::SimpleRanked;
use agent::conformal::{ConformalError, PredictionSet, RankedProbs, SetTally};
use std::borrow::Cow;

use agent::dialogue::{DialogueConfig, DialogueModel, DialogueOutcome, Strategy, run_dialogue};
use agent::instruct::{DetailGrouping, InstructionParser};
use agent::perceive::FloorPercept;
use agent::scorer::ScorerError;
use episode_events::NullSink;

use crate::describe::Setting;
use crate::person::SimulatedUser;

use super::drives::{DriveCache, DriveStats};
use super::outcome::{EpisodeOutcome, FailureReason};
use super::rule::SetFn;
use super::run::{
    Agent, DriveContext, EpisodeConfig, decided_outcome, drive_episode, episode_set_rng, key_of,
    normalized_probs,
};
use super::{EpisodeError, FloorScene};

/// One rule of the sweep: a name and its points.
#[derive(Debug, Clone)]
pub struct SweepRule {
    /// The name written in the curves (`lac-plus1`, `simple-set`, `no-help`).
    pub name: String,
    /// Each point's alpha (`None` for a rule with one operating point) and set function.
    pub points: Vec<(Option<f64>, SetFn)>,
    /// How the agent asks under this rule (`None`: as the episodes' configuration says).
    pub strategy: Option<Strategy>,
}

/// One instruction of the floor, as the experiment scored it.
#[derive(Debug, Clone, Copy)]
pub struct SweepInstruction<'a> {
    /// The intended room's region index.
    pub target: usize,
    /// The setting the person speaks at.
    pub setting: Setting,
    /// The room description parsed from the instruction.
    pub description: &'a str,
    /// Its probabilities over the floor's rooms.
    pub probs: &'a [f64],
}

/// The running sums of a sweep point's episodes: the first set by the one accounting of sets
/// ([`SetTally`]: success is coverage, help any question), and what the dialogue and the drive
/// made of it.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct EmbodiedTally {
    /// Episodes.
    pub n: usize,
    /// First sets that held the intended room.
    pub covered: usize,
    /// First sets that made the agent ask (empty, or more than one room).
    pub helps: usize,
    /// Empty first sets.
    pub empties: usize,
    /// First sets of one wrong room (the agent acts alone, wrongly).
    pub wrong_alone: usize,
    /// The sum of first-set sizes.
    pub size_sum: usize,
    /// The sum of first-set size / rooms on the floor.
    pub normalized_sum: f64,
    /// Dialogues that ended on the intended room.
    pub recognized: usize,
    /// Chairs that reached the intended room.
    pub task_successes: usize,
    /// Chairs that reached the intended room without a collision.
    pub collision_free_successes: usize,
    /// The sum of SPL.
    pub spl_sum: f64,
    /// Questions asked.
    pub questions: usize,
    /// Options read out.
    pub options_read: usize,
    /// The most options one question read out, over the episodes.
    #[serde(default)]
    pub max_options_read: usize,
    /// Words the agent said.
    #[serde(default)]
    pub words_spoken: usize,
    /// Episodes whose first set held the intended room.
    #[serde(default)]
    pub covered_recognized: usize,
    /// Episodes that could not run (counted as failures).
    pub errors: usize,
}

impl EmbodiedTally {
    /// Adds one episode.
    pub fn add(&mut self, o: &EpisodeOutcome) {
        let mut first = SetTally::default();
        first.add(o.set_size, o.rooms_on_floor, o.first_set_covered);
        self.n += 1;
        self.covered += first.successes;
        self.helps += first.helps;
        self.empties += first.empties;
        self.wrong_alone += first.wrong_alone;
        self.size_sum += first.size_sum;
        self.normalized_sum += first.normalized_sum;
        self.recognized += usize::from(o.recognition_success);
        self.task_successes += usize::from(o.task_success);
        self.collision_free_successes += usize::from(o.task_success && o.collisions == 0);
        self.spl_sum += o.spl;
        self.questions += o.questions;
        self.options_read += o.options_read;
        self.max_options_read = self.max_options_read.max(o.max_options_read);
        self.words_spoken += o.words_spoken;
        self.covered_recognized += usize::from(o.first_set_covered && o.recognition_success);
        self.errors += usize::from(o.failure_reason == FailureReason::Error);
    }

    /// Adds every episode of `other`.
    pub fn merge(&mut self, other: &EmbodiedTally) {
        self.n += other.n;
        self.covered += other.covered;
        self.helps += other.helps;
        self.empties += other.empties;
        self.wrong_alone += other.wrong_alone;
        self.size_sum += other.size_sum;
        self.normalized_sum += other.normalized_sum;
        self.recognized += other.recognized;
        self.task_successes += other.task_successes;
        self.collision_free_successes += other.collision_free_successes;
        self.spl_sum += other.spl_sum;
        self.questions += other.questions;
        self.options_read += other.options_read;
        self.max_options_read = self.max_options_read.max(other.max_options_read);
        self.words_spoken += other.words_spoken;
        self.covered_recognized += other.covered_recognized;
        self.errors += other.errors;
    }

    /// The first sets' tally, for [`SetTally::finish`].
    pub fn first_sets(&self) -> SetTally {
        SetTally {
            n: self.n,
            successes: self.covered,
            helps: self.helps,
            empties: self.empties,
            wrong_alone: self.wrong_alone,
            size_sum: self.size_sum,
            normalized_sum: self.normalized_sum,
        }
    }
}

/// What a floor's sweep produced: per rule, per point, per setting, the tally of its episodes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FloorSweep {
    /// `tallies[r][p]`: rule r's point p, by setting.
    pub tallies: Vec<Vec<BTreeMap<Setting, EmbodiedTally>>>,
    /// How much work the sweep did and how much it shared.
    pub work: SweepWork,
}

/// The work behind a floor's sweep.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct SweepWork {
    /// Episodes (instruction, rule, point).
    pub episodes: usize,
    /// Dialogues run (the others were shared with the point before, or with another rule that
    /// formed the same first set).
    pub dialogues_run: usize,
    /// More detailed answers scored.
    pub texts_scored: usize,
    /// The drives and references run and reused.
    pub drives: DriveStats,
}

impl SweepWork {
    /// Adds the work of another floor.
    pub fn add(&mut self, other: &SweepWork) {
        self.episodes += other.episodes;
        self.dialogues_run += other.dialogues_run;
        self.texts_scored += other.texts_scored;
        self.drives.add(&other.drives);
    }
}

/// One scoring round of a traced dialogue: the description, its row and the set formed.
#[derive(Clone)]
struct TracedRound {
    /// The description scored (a rule may read it as well as the row).
    description: String,
    probs: Arc<[f64]>,
    rooms: Vec<usize>,
}

/// The agent's side of a dialogue in the sweep: scores from the experiment's rows and the
/// floor's scored texts, sets from the point's rule, and a trace of the rows and sets.
struct SweepModel<'a> {
    /// The instruction's own description and probabilities, served to the first round.
    first: Option<(&'a str, Arc<[f64]>)>,
    texts: &'a HashMap<String, Arc<[f64]>>,

    set: &'a SetFn,
    rng: ChaCha8Rng,
    /// A description not scored yet (the dialogue stopped there).
    missed: Option<String>,
    last: Option<Arc<[f64]>>,
    trace: Vec<TracedRound>,
}

impl DialogueModel for SweepModel<'_> {
    fn score(&mut self, description: &str) -> Result<Vec<f64>, ScorerError> {
        let probs = match self.first.take() {
            Some((d, p)) if d == description => Some(p),
            _ => self.texts.get(description).cloned(),
        };
        match probs {
            Some(p) => {
                let v = p.to_vec();
                self.last = Some(p);
                Ok(v)
            }
            None => {
                self.missed = Some(description.to_string());
                Err(ScorerError::Backend {
                    message: "not scored yet".into(),
                })
            }
        }
    }

    fn predict(
        &mut self,
        description: &str,
        probs: &[f64],
    ) -> Result<PredictionSet, ConformalError> {
        let set = self.set.set(description, probs, &mut self.rng)?;
        if let Some(p) = self.last.take() {
            self.trace.push(TracedRound {
                description: description.to_string(),
                probs: p,
                rooms: set.rooms().to_vec(),
            });
        }
        Ok(set)
    }

    /// The sweep's words are never read: its dialogues keep no transcript.
    fn transcribe(&self) -> bool {
        false
    }
}

/// A parser that parses each text once per floor (the sweep hears the same instructions and
/// answers under every rule and alpha); a text it cannot parse is passed to the inner parser
/// every time, so its error is the inner parser's.
struct MemoParser<'a> {
    inner: &'a dyn InstructionParser,
    parsed: std::cell::RefCell<HashMap<String, String>>,
}

impl InstructionParser for MemoParser<'_> {
    fn room_description(
        &self,
        instruction: &str,
    ) -> Result<String, agent::instruct::InstructError> {
        if let Some(d) = self.parsed.borrow().get(instruction) {
            return Ok(d.clone());
        }
        let d = self.inner.room_description(instruction)?;
        self.parsed
            .borrow_mut()
            .insert(instruction.to_string(), d.clone());
        Ok(d)
    }
}

/// A dialogue and the rows and sets it formed: finished, or stopped at a text not scored yet.
#[derive(Clone)]
struct Traced {
    /// The dialogue, or why it could not run (its error chain).
    dialogue: Result<DialogueOutcome, String>,
    /// The description not scored yet it stopped at, if any (then `dialogue` is that error).
    stopped_at: Option<String>,
    trace: Vec<TracedRound>,
    /// Whether the trace starts with the instruction's own round and that round's set alone
    /// steers the dialogue ([`agent::dialogue::steered_by_later_sets`] is false): a rule that
    /// forms the same first set, and a set without error on every later row, has the same
    /// dialogue, whatever sets it forms on those rows (they are kept in the outcome's rounds,
    /// and only their number is read).
    first_set_steers: bool,
    /// Whether it was taken from another rule's run of the same instruction ([`FirstSets`])
    /// rather than run.
    shared: bool,
}

/// One instruction's dialogues that their first set alone steers ([`Traced::first_set_steers`]),
/// by strategy and first set, in the current pass, for the other rules to share.
#[derive(Default)]
struct FirstSets {
    /// The instruction whose dialogues these are.
    instruction: Option<usize>,
    runs: HashMap<(Strategy, Vec<usize>), Traced>,
}

impl FirstSets {
    /// Forgets the runs unless they are `instruction`'s.
    fn keep_for(&mut self, instruction: usize) {
        if self.instruction != Some(instruction) {
            self.runs.clear();
            self.instruction = Some(instruction);
        }
    }

    /// A run of `strategy` whose first set `set` forms too on the instruction's description and
    /// row, and whose later rows it forms a set on without error. A non-randomised rule draws
    /// nothing from `rng`.
    fn find(
        &self,
        strategy: Strategy,
        set: &SetFn,
        (description, first): (&str, &[f64]),
        rng: &mut ChaCha8Rng,
    ) -> Option<Traced> {
        if self.runs.is_empty() || set.is_randomized() {
            return None;
        }
        let rooms = set.set(description, first, rng).ok()?.rooms().to_vec();
        let run = self.runs.get(&(strategy, rooms))?;
        let later_ok = run
            .trace
            .iter()
            .skip(1)
            .all(|t| set.set(&t.description, &t.probs, rng).is_ok());
        later_ok.then(|| Traced {
            shared: true,
            ..run.clone()
        })
    }

    /// Keeps `run` (of `strategy`) when its first set alone steers it.
    fn keep(&mut self, strategy: Strategy, run: &Traced) {
        if !run.first_set_steers || !(run.dialogue.is_ok() || run.stopped_at.is_some()) {
            return;
        }
        if let Some(t) = run.trace.first() {
            self.runs
                .entry((strategy, t.rooms.clone()))
                .or_insert_with(|| run.clone());
        }
    }
}

/// A trace's rows ranked for one kind of set rule.
enum Ranked {
    Conformal(Vec<RankedProbs>),
    /// Each row's group by detail and its ranking, for the rules of `grouping`.
    ByDetail {
        grouping: DetailGrouping,
        rows: Vec<(usize, RankedProbs)>,
    },
    Simple(Vec<SimpleRanked>),
    /// Rows no ranking serves (a randomised rule, a rule of one point, a row refused).
    Unranked,
}

impl Ranked {
    fn of(set: &SetFn, trace: &[TracedRound]) -> Self {
        let rows = trace.iter().map(|t| &t.probs);
        let ranked = match set {
            SetFn::Conformal(predictor) => rows
                .map(|p| predictor.rank(p).ok())
                .collect::<Option<Vec<_>>>()
                .map(Ranked::Conformal),
            SetFn::ByDetail(rule) => trace
                .iter()
                .map(|t| {
                    let group = rule.grouping().group_of(&t.description);
                    let predictor = rule.predictor().for_group(&group);
                    predictor.rank(&t.probs).ok().map(|r| (group, r))
                })
                .collect::<Option<Vec<_>>>()
                .map(|rows| Ranked::ByDetail {
                    grouping: rule.grouping().clone(),
                    rows,
                }),
            SetFn::SimpleSet(_) => rows
                .map(|p| SimpleRanked::new(p).ok())
                .collect::<Option<Vec<_>>>()
                .map(Ranked::Simple),
            SetFn::NoHelp | SetFn::TopK(_) => None,
        };
        ranked.unwrap_or(Ranked::Unranked)
    }

    /// The rooms `set` forms on trace row `i` when this ranking serves it.
    fn rooms(&self, set: &SetFn, i: usize) -> Option<&[usize]> {
        match (self, set) {
            (Ranked::Conformal(rows), SetFn::Conformal(p)) => p.ranked_rooms(rows.get(i)?),
            // Every group's predictor has the rule's method, so a row ranked for one serves
            // them all; the group is the description's under the same grouping.
            (Ranked::ByDetail { grouping, rows }, SetFn::ByDetail(rule))
                if rule.grouping() == grouping =>
            {
                let (group, ranked) = rows.get(i)?;
                rule.predictor().for_group(group).ranked_rooms(ranked)
            }
            (Ranked::Simple(rows), SetFn::SimpleSet(alpha)) => rows.get(i)?.rooms(*alpha),
            _ => None,
        }
    }
}

impl Traced {
    /// Whether `set` forms the same set on every row this dialogue scored (then the dialogue
    /// under `set` is this one: it asks the same questions, hears the same answers, and ends
    /// in the same room, or stops at the same text not scored yet); for a dialogue its first
    /// set alone steers ([`Traced::first_set_steers`]), the same first set and a set on every
    /// later row. A dialogue that failed otherwise is not shared.
    ///
    /// `ranked` holds this trace's rows ranked for the rule, made at the first check (a set is
    /// a prefix of its row's rank order), so that the checks at the rule's other points do not
    /// sort them again; a row no ranking serves is formed anew. A non-randomised rule draws
    /// nothing from `rng` either way.
    fn same_under(&self, set: &SetFn, ranked: &OnceCell<Ranked>, rng: &mut ChaCha8Rng) -> bool {
        if set.is_randomized() || !(self.dialogue.is_ok() || self.stopped_at.is_some()) {
            return false;
        }
        let ranked = ranked.get_or_init(|| Ranked::of(set, &self.trace));
        self.trace.iter().enumerate().all(|(i, t)| {
            if i > 0 && self.first_set_steers {
                // Whatever set it forms there, as long as it forms one.
                return set.set(&t.description, &t.probs, rng).is_ok();
            }
            match ranked.rooms(set, i) {
                Some(r) => r == t.rooms.as_slice(),
                None => set
                    .set(&t.description, &t.probs, rng)
                    .is_ok_and(|s| s.rooms() == t.rooms.as_slice()),
            }
        })
    }
}

/// One instruction's dialogues under one rule.
struct RuleRuns {
    /// Per point, the index of its run.
    of_point: Vec<usize>,
    /// The runs, each with the alpha of the first point it served.
    runs: Vec<(Option<f64>, Traced)>,
    /// The descriptions a run could not score yet: the runs are to be made again once they
    /// are scored.
    missed: BTreeSet<String>,
}

impl RuleRuns {
    /// The runs that did not stop at a text not scored yet, each at the point it was run for:
    /// the next pass takes them instead of running them again.
    fn finished_by_point(self, points: usize) -> Vec<Option<Traced>> {
        let mut by_point: Vec<Option<Traced>> = (0..points).map(|_| None).collect();
        let mut next_run = 0;
        let mut runs = self.runs.into_iter();
        for (p, &run) in self.of_point.iter().enumerate() {
            // A run serves its first point and the points after it that share it.
            if run == next_run {
                next_run += 1;
                if let Some((_, t)) = runs.next()
                    && t.stopped_at.is_none()
                {
                    by_point[p] = Some(t);
                }
            }
        }
        by_point
    }
}

/// What a floor's sweep shares between its dialogues.
struct Floor<'a> {
    scene: &'a FloorScene,
    parser: MemoParser<'a>,
    config: &'a EpisodeConfig,
    percept: Arc<FloorPercept>,
    texts: HashMap<String, Arc<[f64]>>,
}

impl Floor<'_> {
    /// The dialogue of `ins` under `set`, asked by `strategy` (stopped at the first description
    /// it could not score yet, if any).
    fn dialogue(
        &self,
        ins: &SweepInstruction<'_>,
        person: &SimulatedUser<'_>,
        first: &Arc<[f64]>,
        set: &SetFn,
        strategy: Strategy,
    ) -> Result<Traced, EpisodeError> {
        let key = key_of(self.scene, ins.target, ins.setting);
        // A copy of the person before a word is said: every dialogue starts from the same one.
        let mut user = person.clone();
        let mut model = SweepModel {
            first: Some((ins.description, Arc::clone(first))),
            texts: &self.texts,
            set,
            rng: episode_set_rng(&key, self.config),
            missed: None,
            last: None,
            trace: Vec::new(),
        };
        let dialogue = if strategy == self.config.dialogue.strategy {
            Cow::Borrowed(&self.config.dialogue)
        } else {
            Cow::Owned(DialogueConfig {
                strategy,
                ..self.config.dialogue.clone()
            })
        };
        let result = run_dialogue(
            &mut user,
            &self.parser,
            &mut model,
            &self.percept,
            &dialogue,
        );
        let dialogue = match result {
            Ok(d) => Ok(d),
            Err(e) => Err(agent::error_chain(&e)),
        };
        // The instruction's row is served only to its own description, which is the first
        // round's: a trace that starts with it starts with the first round.
        let first_set_steers = model.trace.first().is_some_and(|t| {
            Arc::ptr_eq(&t.probs, first)
                && !agent::dialogue::steered_by_later_sets(strategy, &t.rooms)
        });
        Ok(Traced {
            dialogue,
            stopped_at: model.missed.take(),
            trace: model.trace,
            first_set_steers,
            shared: false,
        })
    }

    /// The dialogues of `ins` under every point of `rule`: a point that forms the same sets as
    /// the last run shares it, and a point whose dialogue an earlier pass finished (`kept`, by
    /// point: it needed no text scored since, so it would run the same) takes that one.
    fn dialogues(
        &self,
        ins: &SweepInstruction<'_>,
        first: &Arc<[f64]>,
        rule: &SweepRule,
        mut kept: Vec<Option<Traced>>,
        first_sets: &mut FirstSets,
    ) -> Result<RuleRuns, EpisodeError> {
        let strategy = rule.strategy.unwrap_or(self.config.dialogue.strategy);
        let scene = self.scene;
        let key = key_of(scene, ins.target, ins.setting);
        let room = scene
            .position_of(ins.target)
            .ok_or_else(|| EpisodeError::Floor {
                floor: scene.id.to_string(),
                message: format!("region {} is not a room of this floor", ins.target),
            })?;
        let person = scene.person(room, ins.setting, &self.config.user, self.config.seed);
        let mut check_rng = episode_set_rng(&key, self.config);
        let mut out = RuleRuns {
            of_point: Vec::with_capacity(rule.points.len()),
            runs: Vec::new(),
            missed: BTreeSet::new(),
        };
        // The last run's rows ranked for the rule: only the last run is checked again.
        let mut ranked = OnceCell::new();
        for (p, (alpha, set)) in rule.points.iter().enumerate() {
            if let Some((_, last)) = out.runs.last()
                && last.same_under(set, &ranked, &mut check_rng)
            {
                out.of_point.push(out.runs.len() - 1);
                continue;
            }
            let t = match kept.get_mut(p).and_then(Option::take) {
                Some(t) => t,
                None => {
                    let shared =
                        first_sets.find(strategy, set, (ins.description, first), &mut check_rng);
                    let t = match shared {
                        Some(t) => t,
                        None => {
                            let t = self.dialogue(ins, &person, first, set, strategy)?;
                            first_sets.keep(strategy, &t);
                            t
                        }
                    };
                    out.missed.extend(t.stopped_at.clone());
                    t
                }
            };
            out.of_point.push(out.runs.len());
            out.runs.push((*alpha, t));
            ranked = OnceCell::new();
        }
        Ok(out)
    }

    /// The episode of a finished dialogue: the decision, then the drive (kept drives reused).
    fn outcome(
        &self,
        ctx: &DriveContext<'_>,
        ins: &SweepInstruction<'_>,
        traced: &Traced,
        rule: &str,
        alpha: Option<f64>,
    ) -> EpisodeOutcome {
        let scene = self.scene;
        let config = self.config;
        let key = key_of(scene, ins.target, ins.setting);
        let dialogue = match &traced.dialogue {
            Ok(d) => d,
            Err(e) => return EpisodeOutcome::failed(&key, config.seed, alpha, rule, e.clone()),
        };
        let mut out = decided_outcome(scene, &key, dialogue, rule, alpha, config);
        if !config.drive {
            super::run::decide_without_drive(&mut out);
            return out;
        }
        let chosen = out.chosen;
        match drive_episode(
            scene,
            ctx,
            ins.target,
            chosen,
            config,
            0.0,
            false,
            &mut NullSink,
            &mut out,
        ) {
            Ok(()) => out,
            Err(e) => {
                EpisodeOutcome::failed(&key, config.seed, alpha, rule, agent::error_chain(&e))
            }
        }
    }
}

/// One instruction's episodes under one rule: each point's run, and each run's episode as a
/// tally of one.
type RuleEpisodes = (Vec<usize>, Vec<EmbodiedTally>);

/// Runs the sweep of one floor: for every instruction, every rule and every point, the
/// dialogue with the simulated person and the drive to the room it ends on (through
/// `ctx.drives`, or a cache of its own when `ctx` has none). A dialogue or a drive that cannot
/// run is counted as an error episode, and the sweep goes on.
///
/// # Errors
///
/// [`EpisodeError`] when a target is not a room of the floor, or scoring the person's answers
/// fails.
pub(crate) fn sweep_floor(
    scene: &FloorScene,
    ctx: &DriveContext<'_>,
    agent: Agent<'_>,
    instructions: &[SweepInstruction<'_>],
    rules: &[SweepRule],
    config: &EpisodeConfig,
) -> Result<FloorSweep, EpisodeError> {
    let own_cache = DriveCache::new();
    let cache = ctx.drives.unwrap_or(&own_cache);
    let before = cache.stats();
    let ctx = DriveContext {
        drives: Some(cache),
        ..*ctx
    };
    let mut floor = Floor {
        scene,
        parser: MemoParser {
            inner: agent.parser,
            parsed: std::cell::RefCell::new(HashMap::new()),
        },
        config,
        percept: scene.percept(agent.scorer).map_err(|source| {
            agent::dialogue::DialogueError::Score {
                description: "the agent's reading of the rooms".into(),
                source,
            }
        })?,
        texts: HashMap::new(),
    };
    let firsts: Vec<Arc<[f64]>> = instructions.iter().map(|i| Arc::from(i.probs)).collect();
    let mut work = SweepWork::default();
    // Per (instruction, rule): each point's run, and each run's episode as a tally of one.
    let mut done: Vec<Vec<Option<RuleEpisodes>>> =
        vec![vec![None; rules.len()]; instructions.len()];
    // In passes: a pass runs every (instruction, rule) not done yet; those whose dialogues
    // could score every answer are driven, the others wait for the texts they stopped at,
    // which are scored in one batch before the next pass.
    let mut todo: Vec<(usize, usize)> = (0..instructions.len())
        .flat_map(|i| (0..rules.len()).map(move |r| (i, r)))
        .collect();
    // The dialogues an unfinished (instruction, rule) finished in the last pass, by point.
    let mut kept: HashMap<(usize, usize), Vec<Option<Traced>>> = HashMap::new();
    while !todo.is_empty() {
        let mut pending: BTreeSet<String> = BTreeSet::new();
        let mut again = Vec::new();
        // The runs a pass shares between the rules of one instruction (the next pass has more
        // texts scored, so its dialogues may go further).
        let mut first_sets = FirstSets::default();
        for &(i, r) in &todo {
            let (ins, rule) = (&instructions[i], &rules[r]);
            let earlier = kept.remove(&(i, r)).unwrap_or_default();
            first_sets.keep_for(i);
            let mut found = floor.dialogues(ins, &firsts[i], rule, earlier, &mut first_sets)?;
            if !found.missed.is_empty() {
                pending.append(&mut found.missed);
                kept.insert((i, r), found.finished_by_point(rule.points.len()));
                again.push((i, r));
                continue;
            }
            work.dialogues_run += found.runs.iter().filter(|(_, t)| !t.shared).count();
            let episodes = found
                .runs
                .iter()
                .map(|(alpha, run)| {
                    let mut t = EmbodiedTally::default();
                    t.add(&floor.outcome(&ctx, ins, run, &rule.name, *alpha));
                    t
                })
                .collect();
            done[i][r] = Some((found.of_point, episodes));
        }
        if !pending.is_empty() {
            let batch: Vec<&str> = pending.iter().map(String::as_str).collect();
            let scored = agent
                .scorer
                .score_batch(&scene.views, &batch)
                .map_err(|source| agent::dialogue::DialogueError::Score {
                    description: batch[0].to_string(),
                    source: Box::new(source),
                })?;
            work.texts_scored += batch.len();
            for (text, p) in batch.iter().zip(scored) {
                floor
                    .texts
                    .insert((*text).to_string(), Arc::from(normalized_probs(&p)));
            }
        } else if !again.is_empty() {
            // Every text a dialogue stopped at is scored, so this is a bug: never loop on it.
            return Err(EpisodeError::Floor {
                floor: scene.id.to_string(),
                message: "the sweep's dialogues stopped at texts that were scored".into(),
            });
        }
        todo = again;
    }
    // Tallied in instruction order, whatever pass each instruction finished in, so that the
    // sums are the same as for the episodes run one by one.
    let mut tallies: Vec<Vec<BTreeMap<Setting, EmbodiedTally>>> = rules
        .iter()
        .map(|rule| vec![BTreeMap::new(); rule.points.len()])
        .collect();
    for (ins, per_rule) in instructions.iter().zip(&done) {
        for (r, entry) in per_rule.iter().enumerate() {
            let Some((of_point, episodes)) = entry else {
                continue;
            };
            for (p, &run) in of_point.iter().enumerate() {
                tallies[r][p]
                    .entry(ins.setting)
                    .or_default()
                    .merge(&episodes[run]);
                work.episodes += 1;
            }
        }
    }
    let after = cache.stats();
    work.drives = after.since(&before);
    Ok(FloorSweep { tallies, work })
}
