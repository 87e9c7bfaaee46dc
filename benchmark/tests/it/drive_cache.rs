//! Reusing work is exact: an episode assembled from a kept drive equals, field for field, the
//! episode run from scratch, and the embodied sweep (kept drives, dialogues shared between
//! alphas, answers scored in batches) tallies exactly the episodes run one by one.

#![allow(clippy::unwrap_used)]
// The scorer wrapper returns the `Scorer` trait's own error type.
#![allow(clippy::result_large_err)]

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::OnceLock;

use agent::conformal::{Calibration, GroupCalibration, Method, MondrianConfig};
use agent::dialogue::User;
use agent::instruct::{DetailGrouping, DetailMeasure, DetailRule, InstructionParser, RuleParser};
use agent::nav::{
    DriveConfig, DriveTree, DriveWorld, Footprint, drive_to_room_with, grid_clearance,
};
use agent::scorer::{BackendChoice, FloorViews, OnnxScorer, Scorer, ScorerConfig, ScorerError};
use benchmark::describe::Setting;
use benchmark::episode::sweep::{EmbodiedTally, SweepInstruction, SweepRule};
use benchmark::episode::{
    Agent, EpisodeConfig, EpisodeKey, EpisodeOutcome, EpisodeSetup, FloorEpisodes, FloorScene,
    SetFn, SetRule,
};
use episode_events::NullSink;
use scenes::Dataset;
use sim::{GridConfig, OccupancyGrid, ViewConfig, WheelchairConfig, WheelchairModel, WorldConfig};

use crate::scorer_common::bundled_manifest;

fn repo(path: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(path)
}

/// The bundled model, scoring every text on its own, so that a text's probabilities do not
/// depend on the batch it came in (the sweep scores answers in batches, an episode one by one).
struct OneByOne(OnnxScorer);

impl Scorer for OneByOne {
    fn name(&self) -> &str {
        self.0.name()
    }

    fn score_batch(
        &self,
        floor: &FloorViews,
        texts: &[&str],
    ) -> Result<Vec<Vec<f32>>, ScorerError> {
        texts
            .iter()
            .map(|t| self.0.probabilities(floor, t))
            .collect()
    }

    fn similarities(
        &self,
        floor: &FloorViews,
        texts: &[&str],
    ) -> Result<Vec<Vec<f32>>, ScorerError> {
        self.0.similarities(floor, texts)
    }
}

struct Fixture {
    _dir: tempfile::TempDir,
    scene: FloorScene,
    grid: OccupancyGrid,
    chair: WheelchairModel,
    scorer: OneByOne,
    calibration: Calibration,
    setup: EpisodeSetup,
}

/// A generated floor of a seed no training house used, the bundled model and a calibration.
fn fixture() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        scenes::synth::generate_dataset(dir.path(), 1, 31_337, &Default::default()).unwrap();
        let dataset = Dataset::open(dir.path()).unwrap();
        let id = dataset.floors().unwrap().into_iter().next().unwrap();
        let scene = FloorScene::load(&dataset, &id, &ViewConfig::default()).unwrap();
        assert!(scene.rooms() >= 6, "{} rooms", scene.rooms());
        let grid = scene
            .grid(&WorldConfig::default(), &GridConfig::default())
            .unwrap();
        let chair = WheelchairModel::from_file(
            &repo("models/wheelchair.urdf"),
            &WheelchairConfig::default(),
        )
        .unwrap();
        let scorer = OneByOne(
            OnnxScorer::open(
                &bundled_manifest(),
                ScorerConfig {
                    backend: BackendChoice::Tract,
                    ..ScorerConfig::default()
                },
            )
            .unwrap(),
        );
        // Scores spread over [0, 1): sets of every size as alpha moves.
        let scores: Vec<f64> = (0..400).map(|i| (f64::from(i) / 400.0).powf(0.7)).collect();
        let calibration = Calibration::from_scores(Method::LacPlus1, scores).unwrap();
        Fixture {
            _dir: dir,
            scene,
            grid,
            chair,
            scorer,
            calibration,
            setup: EpisodeSetup::new(config()).unwrap(),
        }
    })
}

fn config() -> EpisodeConfig {
    EpisodeConfig {
        urdf: repo("models/wheelchair.urdf"),
        ..EpisodeConfig::default()
    }
}

fn agent(f: &Fixture) -> Agent<'_> {
    Agent {
        scorer: &f.scorer,
        parser: &RuleParser,
    }
}

/// The episode of `target` at `setting` under the paper's rule at `alpha`, on `floor`'s
/// episodes, or on episodes of their own with every drive from scratch when `floor` is `None`.
fn episode(
    f: &Fixture,
    target: usize,
    setting: Setting,
    alpha: f64,
    floor: Option<&FloorEpisodes<'_>>,
) -> EpisodeOutcome {
    let set = SetFn::Conformal(f.calibration.predictor(alpha).unwrap());
    let rule = SetRule {
        name: "lac-plus1",
        alpha: Some(alpha),
        set: &set,
    };
    episode_with(f, target, setting, rule, floor)
}

/// The episode of `target` at `setting` under `rule`, as [`episode`].
fn episode_with(
    f: &Fixture,
    target: usize,
    setting: Setting,
    rule: SetRule<'_>,
    floor: Option<&FloorEpisodes<'_>>,
) -> EpisodeOutcome {
    let key = EpisodeKey {
        scan: f.scene.id.scan_id.clone(),
        level: f.scene.id.level,
        target,
        setting,
    };
    let scratch;
    let floor = match floor {
        Some(floor) => floor,
        None => {
            scratch = f.setup.floor_from_scratch(&f.scene).unwrap();
            &scratch
        }
    };
    floor
        .run(&key, agent(f), rule, None, &mut NullSink)
        .unwrap()
}

#[test]
fn an_episode_from_a_kept_drive_equals_the_episode_run_from_scratch() {
    let f = fixture();
    let kept = f.setup.floor(&f.scene).unwrap();
    let targets: Vec<usize> = f.scene.floor.regions.iter().map(|r| r.index).collect();
    let mut compared = 0;
    // Two alphas: at the larger one the agent mostly acts alone, at the smaller it asks, so
    // many episodes end in a room an earlier episode already drove to.
    for alpha in [0.5, 0.2] {
        for &target in targets.iter().take(8) {
            for setting in [Setting::Ambiguous, Setting::Detailed] {
                let scratch = episode(f, target, setting, alpha, None);
                let from_kept = episode(f, target, setting, alpha, Some(&kept));
                assert_eq!(
                    from_kept, scratch,
                    "target {target}, {setting:?}, alpha {alpha}"
                );
                compared += 1;
            }
        }
    }
    let cache = kept.drives().unwrap();
    let stats = cache.stats();
    assert!(stats.drives_reused > 0, "{stats:?}");
    // The drives from the episodes' shared starts replayed the steps they had in common.
    assert!(stats.steps_replayed > 0, "{stats:?}");
    assert!(stats.references_reused > 0, "{stats:?}");
    assert!(
        stats.drives_run + stats.drives_reused <= compared,
        "{stats:?} for {compared} episodes"
    );
    // A second pass drives nothing: every episode is assembled from kept drives.
    let before = cache.stats();
    for &target in targets.iter().take(8) {
        let scratch = episode(f, target, Setting::Brief, 0.2, None);
        let first = episode(f, target, Setting::Brief, 0.2, Some(&kept));
        let again = episode(f, target, Setting::Brief, 0.2, Some(&kept));
        assert_eq!(first, scratch);
        assert_eq!(again, scratch);
    }
    let after = cache.stats();
    assert!(after.drives_reused >= before.drives_reused + 8, "{after:?}");
}

/// The sweep's instructions: every room at two settings, scored as an episode scores them.
fn instructions(f: &Fixture) -> Vec<(usize, Setting, String, Vec<f64>)> {
    let mut out = Vec::new();
    for (room, r) in f.scene.floor.regions.iter().enumerate() {
        for setting in [Setting::Ambiguous, Setting::Brief] {
            let mut user = f.scene.person(room, setting, &config().user, config().seed);
            let description = RuleParser.room_description(&user.instruction()).unwrap();
            let p = f
                .scorer
                .probabilities(&f.scene.views, &description)
                .unwrap();
            let v: Vec<f64> = p.iter().map(|&x| f64::from(x)).collect();
            let s: f64 = v.iter().sum();
            out.push((
                r.index,
                setting,
                description,
                v.iter().map(|x| x / s).collect(),
            ));
        }
    }
    out
}

fn sweep(
    f: &Fixture,
    rows: &[(usize, Setting, String, Vec<f64>)],
    rules: &[SweepRule],
) -> Vec<Vec<EmbodiedTally>> {
    let ins: Vec<SweepInstruction<'_>> = rows
        .iter()
        .map(|(target, setting, d, p)| SweepInstruction {
            target: *target,
            setting: *setting,
            description: d,
            probs: p,
        })
        .collect();
    // Episodes of their own: the sweep shares drives among its own episodes only.
    let floor = f.setup.floor(&f.scene).unwrap();
    let swept = floor.sweep(agent(f), &ins, rules).unwrap();
    swept
        .tallies
        .into_iter()
        .map(|points| {
            points
                .into_iter()
                .map(|by_setting| {
                    let mut t = EmbodiedTally::default();
                    for v in by_setting.values() {
                        t.merge(v);
                    }
                    t
                })
                .collect()
        })
        .collect()
}

#[test]
fn the_sweep_tallies_exactly_the_episodes_run_one_by_one() {
    let f = fixture();
    let rows = instructions(f);
    let alphas = [0.15, 0.3, 0.31, 0.6];
    let rule = SweepRule {
        name: "lac-plus1".into(),
        points: alphas
            .iter()
            .map(|&a| {
                (
                    Some(a),
                    SetFn::Conformal(f.calibration.predictor(a).unwrap()),
                )
            })
            .collect(),
        strategy: None,
    };
    let swept = sweep(f, &rows, std::slice::from_ref(&rule));
    for (p, &alpha) in alphas.iter().enumerate() {
        // The sweep tallies by setting (each in instruction order), then the test merges the
        // settings: the same order of sums here.
        let mut by_setting: BTreeMap<Setting, EmbodiedTally> = BTreeMap::new();
        for (target, setting, _, _) in &rows {
            let o = episode(f, *target, *setting, alpha, None);
            by_setting.entry(*setting).or_default().add(&o);
        }
        let mut by_hand = EmbodiedTally::default();
        for t in by_setting.values() {
            by_hand.merge(t);
        }
        assert_eq!(swept[0][p], by_hand, "alpha {alpha}");
    }
    // The points that asked and the ones that did not were both exercised.
    assert!(
        swept[0][0].helps > 0 && swept[0][3].helps < swept[0][3].n,
        "{swept:?}"
    );
    assert!(swept[0][0].questions > 0, "{swept:?}");
}

#[test]
fn sharing_dialogues_between_alphas_changes_no_tally() {
    let f = fixture();
    let rows = instructions(f);
    let alphas: Vec<f64> = (1..20).map(|i| f64::from(i) / 20.0).collect();
    let point = |a: f64| {
        (
            Some(a),
            SetFn::Conformal(f.calibration.predictor(a).unwrap()),
        )
    };
    let together = SweepRule {
        name: "lac-plus1".into(),
        points: alphas.iter().map(|&a| point(a)).collect(),
        strategy: None,
    };
    let one_each: Vec<SweepRule> = alphas
        .iter()
        .map(|&a| SweepRule {
            name: "lac-plus1".into(),
            points: vec![point(a)],
            strategy: None,
        })
        .collect();
    let a = sweep(f, &rows, &[together]);
    let b = sweep(f, &rows, &one_each);
    for (p, alpha) in alphas.iter().enumerate() {
        assert_eq!(a[0][p], b[p][0], "alpha {alpha}");
    }
    // Baselines too: Simple Set over the grid, No Help and top-k.
    let baselines = vec![
        SweepRule {
            name: "simple-set".into(),
            points: alphas
                .iter()
                .map(|&a| (Some(a), SetFn::SimpleSet(a)))
                .collect(),
            strategy: None,
        },
        SweepRule {
            name: "no-help".into(),
            points: vec![(None, SetFn::NoHelp)],
            strategy: None,
        },
        SweepRule {
            name: "top-k".into(),
            points: vec![(None, SetFn::TopK(3))],
            strategy: None,
        },
    ];
    let t = sweep(f, &rows, &baselines);
    assert_eq!(t[1][0].helps, 0, "No Help never asks");
    assert_eq!(t[1][0].questions, 0);
    assert_eq!(t[2][0].helps, t[2][0].n, "top-3 always asks");
    assert!(t[0].iter().all(|x| x.n == rows.len()));
}

/// The paper's rule calibrated by detail at `alpha`: descriptions of at most two content words
/// (the terse ones) get wider sets than the others.
fn by_detail(alpha: f64) -> SetFn {
    let grouping = DetailGrouping::new(DetailMeasure::ContentWords, vec![2]).unwrap();
    let scores = |power: f64| -> Vec<f64> {
        (0..200)
            .map(|i| (f64::from(i) / 200.0).powf(power))
            .collect()
    };
    let groups = BTreeMap::from([(0, (scores(0.3), None)), (1, (scores(1.5), None))]);
    let calibration =
        GroupCalibration::from_group_scores(Method::LacPlus1, groups, MondrianConfig::default())
            .unwrap();
    SetFn::ByDetail(DetailRule::new(
        grouping,
        calibration.predictor(alpha).unwrap(),
    ))
}

#[test]
fn a_rule_by_detail_tallies_exactly_the_episodes_run_one_by_one_and_shares_exactly() {
    let f = fixture();
    let rows = instructions(f);
    // Both groups are heard: terse (ambiguous) and fuller (brief) descriptions.
    let grouping = DetailGrouping::new(DetailMeasure::ContentWords, vec![2]).unwrap();
    let groups: std::collections::BTreeSet<usize> = rows
        .iter()
        .map(|(_, _, d, _)| grouping.group_of(d))
        .collect();
    assert_eq!(groups.len(), 2, "{rows:?}");
    let alphas = [0.15, 0.3, 0.6];
    let rule = |points: &[f64]| SweepRule {
        name: "lac-plus1-by-detail".into(),
        points: points.iter().map(|&a| (Some(a), by_detail(a))).collect(),
        strategy: None,
    };
    let together = sweep(f, &rows, &[rule(&alphas)]);
    let one_each: Vec<SweepRule> = alphas.iter().map(|&a| rule(&[a])).collect();
    let apart = sweep(f, &rows, &one_each);
    for (p, &alpha) in alphas.iter().enumerate() {
        assert_eq!(together[0][p], apart[p][0], "alpha {alpha}");
        let set = by_detail(alpha);
        let sr = SetRule {
            name: "lac-plus1-by-detail",
            alpha: Some(alpha),
            set: &set,
        };
        let mut by_setting: BTreeMap<Setting, EmbodiedTally> = BTreeMap::new();
        for (target, setting, _, _) in &rows {
            let o = episode_with(f, *target, *setting, sr, None);
            by_setting.entry(*setting).or_default().add(&o);
        }
        let mut by_hand = EmbodiedTally::default();
        for t in by_setting.values() {
            by_hand.merge(t);
        }
        assert_eq!(together[0][p], by_hand, "alpha {alpha}");
    }
    // The rule is not the pooled one under another name: its sets differ from the paper's
    // rule calibrated on either group's scores alone.
    let pooled = |power: f64, a: f64| {
        let scores = (0..200)
            .map(|i| (f64::from(i) / 200.0).powf(power))
            .collect();
        let c = Calibration::from_scores(Method::LacPlus1, scores).unwrap();
        SweepRule {
            name: "lac-plus1".into(),
            points: vec![(Some(a), SetFn::Conformal(c.predictor(a).unwrap()))],
            strategy: None,
        }
    };
    let terse = sweep(f, &rows, &[pooled(0.3, 0.3)]);
    let full = sweep(f, &rows, &[pooled(1.5, 0.3)]);
    assert_ne!(together[0][1], terse[0][0]);
    assert_ne!(together[0][1], full[0][0]);
}

#[test]
fn drives_from_one_start_through_a_tree_equal_the_drives_run_from_scratch() {
    let f = fixture();
    let world = WorldConfig::default();
    let first = f.scene.floor.regions[0].index;
    let config = DriveConfig::default();
    let (_, start) = f.scene.start_pose(&f.grid, first, &config).unwrap();
    let placed = || {
        let mut w = f.scene.world(&world).unwrap();
        w.spawn_model(&f.chair, start).unwrap();
        w
    };
    let clearance = grid_clearance(&f.grid, &config.planner);
    let drive = |w: &mut dyn DriveWorld, room: usize| {
        let r = f.scene.floor.region(room).unwrap();
        let footprint = Footprint::new(&r.footprint).unwrap();
        drive_to_room_with(w, &f.grid, clearance.clone(), &footprint, &config, true).unwrap()
    };
    let tree = DriveTree::new(&placed()).unwrap();
    let rooms: Vec<usize> = f.scene.floor.regions.iter().map(|r| r.index).collect();
    let mut reached = 0;
    for &room in &rooms {
        let scratch = drive(&mut placed(), room);
        let mut shared = tree.world();
        let replayed = drive(&mut shared, room);
        shared.finish();
        assert_eq!(replayed, scratch, "room {room}");
        reached += usize::from(scratch.reached);
    }
    assert!(
        reached >= rooms.len() / 2,
        "{reached} of {} rooms reached",
        rooms.len()
    );
    let stats = tree.stats();
    assert!(
        stats.steps_replayed > 0 && stats.steps_run > 0,
        "the drives should share their first steps: {stats:?}"
    );
    // A drive taken again is replayed whole: no step is simulated.
    let mut again = tree.world();
    let d = drive(&mut again, rooms[rooms.len() / 2]);
    assert_eq!(again.stats().steps_run, 0, "{:?}", again.stats());
    assert!(again.stats().steps_replayed > 0);
    assert_eq!(d, drive(&mut placed(), rooms[rooms.len() / 2]));
}
