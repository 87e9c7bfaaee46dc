//! The drives from one start share their beginnings: a [`DriveTree`] keeps every drive's
//! commands and what the drive loop saw after each step, and a later drive from the same start
//! replays the steps an earlier one already took with the same commands instead of simulating
//! them again.
//!
//! A step's outcome depends only on the world's state and the command, and the drive loop's
//! next command only on what it has seen, so two drives that gave the same commands (to the
//! bit) up to a step stand in the same state after it. A drive through a [`TreeWorld`] reads
//! the recorded pose, wheel speeds and collision count while its commands follow a recorded
//! drive's; at the first command no recorded drive gave, the world is restored from the last
//! snapshot on the shared path ([`sim::WorldSnapshot`]), stepped with the shared commands up to
//! that step, and simulated from there on. Its drive equals, field for field, the drive run
//! from scratch (`agent/tests/it/drive_cache.rs`).

use std::sync::{Arc, Mutex, PoisonError};

use serde::{Deserialize, Serialize};
use sim::{DriveCommand, Pose2, SimError, SimWorld, WorldSnapshot};

use super::drive::DriveWorld;

/// Steps between two snapshots of a simulated stretch: a drive leaving a recorded one
/// simulates again at most this many steps of the shared path.
const SNAPSHOT_EVERY: u64 = 128;

/// A command as its bits: equal commands, and only they, give equal steps.
type CommandBits = [u64; 2];

fn bits(c: DriveCommand) -> CommandBits {
    [c.linear_mps.to_bits(), c.angular_radps.to_bits()]
}

fn command(b: CommandBits) -> DriveCommand {
    DriveCommand::new(f64::from_bits(b[0]), f64::from_bits(b[1]))
}

/// What the drive loop reads of the world after a step.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Seen {
    pose: Option<Pose2>,
    wheels: Option<DriveCommand>,
    collisions: u64,
    parts: u64,
}

impl Seen {
    fn of(world: &SimWorld) -> Self {
        Seen {
            pose: world.pose(),
            wheels: world.wheel_velocity(),
            collisions: world.collisions(),
            parts: world.contact_parts(),
        }
    }
}

/// One recorded drive: its commands, what followed each, and snapshots of the world along the
/// stretches it simulated.
#[derive(Debug, Default)]
struct Branch {
    /// `commands[i]`: the command of step i.
    commands: Vec<CommandBits>,
    /// `seen[i]`: the world after step i.
    seen: Vec<Seen>,
    /// The world before some steps it simulated, in step order.
    snapshots: Vec<WorldSnapshot>,
}

impl Branch {
    /// How many leading commands this branch shares with `commands`.
    fn shared(&self, commands: &[CommandBits]) -> usize {
        self.commands
            .iter()
            .zip(commands)
            .take_while(|(a, b)| a == b)
            .count()
    }
}

/// How many steps the drives of a tree simulated and replayed.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct TreeStats {
    /// Steps simulated in the physics world (a stretch simulated again after a snapshot
    /// included).
    pub steps_run: u64,
    /// Steps replayed from a recorded drive.
    pub steps_replayed: u64,
}

/// The recorded drives from one start in one world.
pub struct DriveTree {
    /// The world with the chair at the start, before the first step.
    base: WorldSnapshot,
    start: Seen,
    dt_s: f64,
    branches: Mutex<Vec<Arc<Branch>>>,
    stats: Mutex<TreeStats>,
}

impl std::fmt::Debug for DriveTree {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DriveTree")
            .field("drives", &self.lock_branches().len())
            .field("stats", &self.stats())
            .finish_non_exhaustive()
    }
}

impl DriveTree {
    /// The tree of drives starting from `world` as it stands (with its chair).
    ///
    /// # Errors
    ///
    /// [`SimError::NoWheelchair`] when the world has no chair.
    pub fn new(world: &SimWorld) -> Result<Self, SimError> {
        let start = Seen::of(world);
        if start.pose.is_none() {
            return Err(SimError::NoWheelchair);
        }
        Ok(DriveTree {
            base: world.snapshot(),
            start,
            dt_s: world.config().dt_s,
            branches: Mutex::new(Vec::new()),
            stats: Mutex::new(TreeStats::default()),
        })
    }

    /// A world for one more drive from the start; [`TreeWorld::finish`] records its drive.
    pub fn world(&self) -> TreeWorld<'_> {
        TreeWorld {
            tree: self,
            known: self.lock_branches().clone(),
            following: None,
            mine: Branch::default(),
            live: None,
            next: DriveCommand::default(),
            stats: TreeStats::default(),
        }
    }

    /// How many steps the recorded drives simulated and replayed.
    pub fn stats(&self) -> TreeStats {
        *self.stats.lock().unwrap_or_else(PoisonError::into_inner)
    }

    fn lock_branches(&self) -> std::sync::MutexGuard<'_, Vec<Arc<Branch>>> {
        // Branches are pushed whole, so a panic elsewhere cannot leave one half-made.
        self.branches.lock().unwrap_or_else(PoisonError::into_inner)
    }
}

/// The world of one drive of a [`DriveTree`]: it replays recorded steps while its commands
/// follow a recorded drive's and simulates the rest.
pub struct TreeWorld<'a> {
    tree: &'a DriveTree,
    /// The drives recorded when this one began.
    known: Vec<Arc<Branch>>,
    /// The recorded drive whose commands this one's have followed so far.
    following: Option<usize>,
    mine: Branch,
    /// The simulated world, once this drive left every recorded one.
    live: Option<SimWorld>,
    /// The command of the next step.
    next: DriveCommand,
    stats: TreeStats,
}

impl TreeWorld<'_> {
    /// Records this drive in its tree, for the drives after it.
    pub fn finish(self) {
        let mut stats = self
            .tree
            .stats
            .lock()
            .unwrap_or_else(PoisonError::into_inner);
        stats.steps_run += self.stats.steps_run;
        stats.steps_replayed += self.stats.steps_replayed;
        drop(stats);
        self.tree.lock_branches().push(Arc::new(self.mine));
    }

    /// How many steps this drive simulated and replayed so far.
    pub fn stats(&self) -> TreeStats {
        self.stats
    }

    fn seen(&self) -> &Seen {
        self.mine.seen.last().unwrap_or(&self.tree.start)
    }

    /// The recorded drive that gave this one's commands through step `i` (the last one
    /// given), if any: the one followed so far when it gave the same command, else any other.
    fn recorded_through(&self, i: usize) -> Option<usize> {
        let c = self.mine.commands[i];
        if let Some(b) = self.following
            && self.known[b].commands.get(i) == Some(&c)
        {
            return Some(b);
        }
        self.known
            .iter()
            .position(|b| b.commands.len() > i && b.shared(&self.mine.commands) > i)
    }

    /// The simulated world before step `i`, restored from the last snapshot on the path this
    /// drive shares with a recorded one and stepped with the shared commands up to step `i`.
    fn restored_before(&mut self, i: usize) -> SimWorld {
        let base = self.tree.base.steps();
        let mut best = &self.tree.base;
        for b in &self.known {
            let shared = b.shared(&self.mine.commands[..i]) as u64;
            if let Some(s) = b
                .snapshots
                .iter()
                .rev()
                .find(|s| s.steps() - base <= shared)
                && s.steps() > best.steps()
            {
                best = s;
            }
        }
        let mut world = best.world();
        let from = (best.steps() - base) as usize;
        for &c in &self.mine.commands[from..i] {
            step_live(&mut world, c);
            self.stats.steps_run += 1;
        }
        world
    }
}

fn step_live(world: &mut SimWorld, c: CommandBits) {
    // The world has its chair (the tree was made of a world with one), so the command is
    // taken.
    let _ = world.set_command(command(c));
    world.step();
}

impl DriveWorld for TreeWorld<'_> {
    fn pose(&self) -> Option<Pose2> {
        self.seen().pose
    }

    fn wheel_velocity(&self) -> Option<DriveCommand> {
        self.seen().wheels
    }

    fn collisions(&self) -> u64 {
        self.seen().collisions
    }

    fn contact_parts(&self) -> u64 {
        self.seen().parts
    }

    fn time_s(&self) -> f64 {
        (self.tree.base.steps() + self.mine.commands.len() as u64) as f64 * self.tree.dt_s
    }

    fn set_command(&mut self, command: DriveCommand) -> Result<(), SimError> {
        self.next = command;
        Ok(())
    }

    fn step(&mut self) {
        let c = bits(self.next);
        let i = self.mine.commands.len();
        self.mine.commands.push(c);
        let mut world = match self.live.take() {
            Some(world) => world,
            None => {
                if let Some(b) = self.recorded_through(i) {
                    self.following = Some(b);
                    self.mine.seen.push(self.known[b].seen[i]);
                    self.stats.steps_replayed += 1;
                    return;
                }
                self.restored_before(i)
            }
        };
        if i > 0 && world.steps() % SNAPSHOT_EVERY == 0 {
            self.mine.snapshots.push(world.snapshot());
        }
        step_live(&mut world, c);
        self.stats.steps_run += 1;
        self.mine.seen.push(Seen::of(&world));
        self.live = Some(world);
    }
}
