//! A* on an occupancy grid: 8-connected, octile costs, no corner cutting, many goal cells.
//!
//! Costs are integers (a side step costs [`STRAIGHT_COST`], a diagonal step [`DIAGONAL_COST`],
//! 1000 and round(1000 * sqrt 2)) so that the order of expansion, and therefore the path, never
//! depends on floating-point rounding. The open list is ordered by (f, h, cell index): among equal
//! f the node nearer the goal goes first (fewer expansions on open floors), and the cell index
//! breaks the remaining ties, so the same grid always gives the same path. The heuristic is the
//! octile distance to the bounding box of the goal cells, which is consistent for any goal set,
//! so a closed cell is never reopened and the first goal cell popped ends an optimal search.

use std::cell::RefCell;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

use super::NavError;
use super::clearance::CellPenalties;
use super::grid::GridMap;

/// The cost of a step to a side neighbour (one cell side).
pub const STRAIGHT_COST: u32 = 1000;
/// The cost of a diagonal step: one cell side times sqrt 2, rounded.
pub const DIAGONAL_COST: u32 = 1414;

/// The eight neighbour offsets in the fixed order the search visits them: the four sides, then
/// the four diagonals.
const NEIGHBOURS: [(i32, i32); 8] = [
    (1, 0),
    (0, 1),
    (-1, 0),
    (0, -1),
    (1, 1),
    (-1, 1),
    (-1, -1),
    (1, -1),
];

/// The octile distance in integer cost units between two cell offsets.
pub fn octile_cost(dx: usize, dy: usize) -> u64 {
    let (lo, hi) = if dx < dy { (dx, dy) } else { (dy, dx) };
    u64::from(DIAGONAL_COST) * lo as u64 + u64::from(STRAIGHT_COST) * (hi - lo) as u64
}

/// A set of goal cells on a grid of known size, with its bounding box for the heuristic.
#[derive(Debug, Clone, PartialEq)]
pub struct GoalSet {
    width: usize,
    height: usize,
    cells: Vec<(usize, usize)>,
    mask: Vec<u64>,
    /// (ix_min, iy_min, ix_max, iy_max); meaningless when `cells` is empty.
    bbox: [usize; 4],
}

impl GoalSet {
    /// The goal set of the given cells on a `width x height` grid; cells outside it are dropped
    /// and duplicates merged. The cells are kept sorted by (iy, ix).
    pub fn new(
        width: usize,
        height: usize,
        cells: impl IntoIterator<Item = (usize, usize)>,
    ) -> Self {
        let mut mask = vec![0u64; (width * height).div_ceil(64)];
        let mut kept = Vec::new();
        let mut bbox = [usize::MAX, usize::MAX, 0, 0];
        for (ix, iy) in cells {
            if ix >= width || iy >= height {
                continue;
            }
            let i = iy * width + ix;
            if mask[i / 64] & (1 << (i % 64)) != 0 {
                continue;
            }
            mask[i / 64] |= 1 << (i % 64);
            kept.push((ix, iy));
            bbox = [
                bbox[0].min(ix),
                bbox[1].min(iy),
                bbox[2].max(ix),
                bbox[3].max(iy),
            ];
        }
        kept.sort_by_key(|&(ix, iy)| (iy, ix));
        Self {
            width,
            height,
            cells: kept,
            mask,
            bbox,
        }
    }

    /// Whether the cell is a goal.
    pub fn contains(&self, ix: usize, iy: usize) -> bool {
        if ix >= self.width || iy >= self.height {
            return false;
        }
        let i = iy * self.width + ix;
        self.mask[i / 64] & (1 << (i % 64)) != 0
    }

    /// The goal cells, sorted by (iy, ix).
    pub fn cells(&self) -> &[(usize, usize)] {
        &self.cells
    }

    /// The number of goal cells.
    pub fn len(&self) -> usize {
        self.cells.len()
    }

    /// Whether there is no goal cell.
    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }

    /// The grid size (width, height) the set was built for.
    pub fn grid_size(&self) -> (usize, usize) {
        (self.width, self.height)
    }

    /// The octile distance, in cost units, from a cell to the goals' bounding box: a lower bound
    /// of the cost to any goal that is also consistent (it is a distance to a set).
    pub fn heuristic(&self, ix: usize, iy: usize) -> u64 {
        let [x0, y0, x1, y1] = self.bbox;
        let dx = x0.saturating_sub(ix).max(ix.saturating_sub(x1));
        let dy = y0.saturating_sub(iy).max(iy.saturating_sub(y1));
        octile_cost(dx, dy)
    }
}

/// A path of grid cells from the start to a goal cell.
#[derive(Debug, Clone, PartialEq)]
pub struct GridPath {
    /// The cells, start first, goal last; consecutive cells are 8-neighbours.
    pub cells: Vec<(usize, usize)>,
    /// The path's length, metres: side steps times the cell size plus diagonal steps times the
    /// cell size times sqrt 2.
    pub length_m: f64,
    /// The integer cost of the path (see [`STRAIGHT_COST`]), penalties included.
    pub cost: u64,
    /// How many cells the search expanded.
    pub expanded: usize,
}

/// One cell's search state: its cost so far, the cell it was reached from, and a stamp telling
/// in which search it was last seen (`generation << 1`) or closed (`generation << 1 | 1`).
/// One array of these keeps a neighbour's whole state in one cache line.
#[derive(Debug, Clone, Copy, Default)]
struct Node {
    g: u64,
    parent: u32,
    stamp: u32,
}

/// An open-list entry: (f, h, cell index) packed high to low into one integer, so that the
/// heap compares one number and orders exactly as the tuple would (h and the index each fit in
/// 32 bits: see [`AStar::search_with_penalties`]).
fn open_key(f: u64, h: u64, i: u32) -> u128 {
    (u128::from(f) << 64) | (u128::from(h) << 32) | u128::from(i)
}

fn open_entry(key: u128) -> (u64, u64, u32) {
    ((key >> 64) as u64, ((key >> 32) as u32).into(), key as u32)
}

/// The open list: keys from [`open_key`], popped smallest first, exactly as one binary heap of
/// all of them would pop them.
///
/// Keys whose f is at most `last_f` (the f of the last bucket taken) wait in a binary heap;
/// the others wait unordered in radix buckets by f, bucket b holding the f whose highest bit
/// differing from `last_f` is bit b - 1, which costs nothing to push. When the heap runs out,
/// the lowest non-empty bucket's smallest f becomes `last_f`: its keys of that f go to the heap
/// and the rest to lower buckets. A* pushes no f below the one it last popped (the heuristic is
/// consistent and penalties only add cost), so the heap holds about one f's keys and stays
/// small; a key below `last_f` would still go to the heap and be popped in order.
#[derive(Debug)]
struct OpenList {
    near: BinaryHeap<Reverse<u128>>,
    last_f: u64,
    buckets: [Vec<u128>; 65],
    far: usize,
}

impl Default for OpenList {
    fn default() -> Self {
        Self {
            near: BinaryHeap::new(),
            last_f: 0,
            buckets: std::array::from_fn(|_| Vec::new()),
            far: 0,
        }
    }
}

impl OpenList {
    fn clear(&mut self) {
        self.near.clear();
        for b in &mut self.buckets {
            b.clear();
        }
        self.last_f = 0;
        self.far = 0;
    }

    fn bucket_of(&self, f: u64) -> usize {
        (64 - (f ^ self.last_f).leading_zeros()) as usize
    }

    fn push(&mut self, key: u128) {
        let f = (key >> 64) as u64;
        if f <= self.last_f {
            self.near.push(Reverse(key));
        } else {
            let b = self.bucket_of(f);
            self.buckets[b].push(key);
            self.far += 1;
        }
    }

    fn pop(&mut self) -> Option<u128> {
        if let Some(Reverse(key)) = self.near.pop() {
            return Some(key);
        }
        if self.far == 0 {
            return None;
        }
        // Bucket 0 would hold f == last_f, which go to the heap: it is always empty.
        let b = (1..self.buckets.len()).find(|&b| !self.buckets[b].is_empty())?;
        let mut bucket = std::mem::take(&mut self.buckets[b]);
        self.far -= bucket.len();
        self.last_f = bucket.iter().map(|&k| (k >> 64) as u64).min()?;
        for key in bucket.drain(..) {
            // Every key of this bucket is at least the new last_f and differs from it below
            // bit b - 1, so it goes to the heap or to a lower bucket.
            self.push(key);
        }
        self.buckets[b] = bucket;
        self.near.pop().map(|Reverse(key)| key)
    }
}

/// A search's buffers.
#[derive(Debug, Default)]
struct Buffers {
    nodes: Vec<Node>,
    generation: u32,
    heap: OpenList,
}

thread_local! {
    /// The buffers of the last search dropped on this thread, for the next one to reuse.
    static SPARE: RefCell<Option<Buffers>> = const { RefCell::new(None) };
}

/// A reusable A* search: its buffers are sized to the last grid and kept between searches, and
/// stamped with a generation number so that a new search does not clear them.
///
/// A dropped search leaves its buffers to the next one made on the same thread, so that the many
/// short-lived planners of a sweep share one grid-sized buffer instead of each allocating and
/// zeroing its own. A search never reads what a former one left (the stamps), so this changes
/// no result.
#[derive(Debug)]
pub struct AStar {
    buf: Buffers,
}

impl Default for AStar {
    fn default() -> Self {
        Self::new()
    }
}

impl Drop for AStar {
    fn drop(&mut self) {
        let buf = std::mem::take(&mut self.buf);
        // During a thread's teardown the spare slot may be gone: the buffers are then freed.
        let _ = SPARE.try_with(|s| *s.borrow_mut() = Some(buf));
    }
}

impl AStar {
    /// A search, with this thread's spare buffers when a former search left some.
    pub fn new() -> Self {
        let buf = SPARE
            .try_with(|s| s.borrow_mut().take())
            .ok()
            .flatten()
            .unwrap_or_default();
        Self { buf }
    }

    fn prepare(&mut self, n: usize) {
        let b = &mut self.buf;
        if b.nodes.len() != n || b.generation >= u32::MAX >> 1 {
            b.nodes = vec![Node::default(); n];
            b.generation = 0;
        }
        b.generation += 1;
        b.heap.clear();
    }

    /// The shortest 8-connected path over free cells from `start` to any cell of `goals`.
    ///
    /// A diagonal step is allowed only when both side cells it passes between are free, so the
    /// path never cuts a wall's corner. Errors: the start is outside the grid or not free, the
    /// goal set was built for another grid size or is empty, or no goal can be reached
    /// ([`NavError::NoPath`]).
    pub fn search<G: GridMap + ?Sized>(
        &mut self,
        grid: &G,
        start: (usize, usize),
        goals: &GoalSet,
    ) -> Result<GridPath, NavError> {
        self.search_with_penalties(grid, start, goals, None)
    }

    /// Like [`AStar::search`], but each step onto a cell also pays that cell's penalty, so the
    /// path is the cheapest rather than the shortest. The heuristic stays admissible because
    /// penalties only add cost.
    pub fn search_with_penalties<G: GridMap + ?Sized>(
        &mut self,
        grid: &G,
        start: (usize, usize),
        goals: &GoalSet,
        penalties: Option<&CellPenalties>,
    ) -> Result<GridPath, NavError> {
        let (w, h) = (grid.width(), grid.height());
        if let Some(p) = penalties
            && p.size() != (w, h)
        {
            return Err(NavError::BadGrid {
                reason: format!(
                    "penalties built for {:?} cells, grid has {w} x {h}",
                    p.size()
                ),
            });
        }
        if goals.grid_size() != (w, h) {
            return Err(NavError::BadGrid {
                reason: format!(
                    "goal set built for {:?} cells, grid has {w} x {h}",
                    goals.grid_size()
                ),
            });
        }
        // Cell indices and heuristics are packed in 32 bits each in the open list.
        if u32::try_from(w.saturating_mul(h)).is_err() || octile_cost(w, h) > u64::from(u32::MAX) {
            return Err(NavError::BadGrid {
                reason: format!("{w} x {h} cells is too large a grid to plan on"),
            });
        }
        if goals.is_empty() {
            return Err(NavError::NoGoalCell);
        }
        let (sx, sy) = start;
        if sx >= w || sy >= h || !grid.is_free(sx, sy) {
            return Err(NavError::StartNotFree { cell: start });
        }
        let free_mask = grid.free_mask().filter(|m| m.len() == w * h);
        let free = |x: usize, y: usize| match free_mask {
            Some(m) => m[y * w + x],
            None => grid.is_free(x, y),
        };
        self.prepare(w * h);
        let Buffers {
            nodes,
            generation,
            heap,
        } = &mut self.buf;
        let seen = *generation << 1;
        let closed = seen | 1;
        let start_i = (sy * w + sx) as u32;
        nodes[start_i as usize] = Node {
            g: 0,
            parent: start_i,
            stamp: seen,
        };
        let h0 = goals.heuristic(sx, sy);
        heap.push(open_key(h0, h0, start_i));
        let mut expanded = 0usize;

        while let Some(key) = heap.pop() {
            let (f, hh, i) = open_entry(key);
            let iu = i as usize;
            let here = nodes[iu];
            if here.stamp == closed || f - hh != here.g {
                // A stale entry: the cell was closed or reached more cheaply since.
                continue;
            }
            nodes[iu].stamp = closed;
            expanded += 1;
            let (x, y) = (iu % w, iu / w);
            if goals.contains(x, y) {
                return Ok(trace(nodes, w, grid.cell_size_m(), start_i, i, expanded));
            }
            let g_here = here.g;
            for (k, &(dx, dy)) in NEIGHBOURS.iter().enumerate() {
                let (Some(nx), Some(ny)) = (
                    x.checked_add_signed(dx as isize),
                    y.checked_add_signed(dy as isize),
                ) else {
                    continue;
                };
                if nx >= w || ny >= h || !free(nx, ny) {
                    continue;
                }
                let diagonal = k >= 4;
                if diagonal && !(free(nx, y) && free(x, ny)) {
                    continue;
                }
                let ni = ny * w + nx;
                let node = nodes[ni];
                if node.stamp == closed {
                    continue;
                }
                let base = u64::from(if diagonal {
                    DIAGONAL_COST
                } else {
                    STRAIGHT_COST
                });
                let step = match penalties {
                    Some(p) => base * (1000 + u64::from(p.extra_milli(ni))) / 1000,
                    None => base,
                };
                let g_new = g_here.saturating_add(step);
                if node.stamp == seen && node.g <= g_new {
                    continue;
                }
                nodes[ni] = Node {
                    g: g_new,
                    parent: i,
                    stamp: seen,
                };
                let hn = goals.heuristic(nx, ny);
                heap.push(open_key(g_new.saturating_add(hn), hn, ni as u32));
            }
        }
        Err(NavError::NoPath { expanded })
    }
}

fn trace(
    nodes: &[Node],
    w: usize,
    cell_m: f64,
    start_i: u32,
    goal_i: u32,
    expanded: usize,
) -> GridPath {
    let mut cells = Vec::new();
    let mut i = goal_i;
    loop {
        cells.push((i as usize % w, i as usize / w));
        if i == start_i {
            break;
        }
        i = nodes[i as usize].parent;
    }
    cells.reverse();
    let (mut straight, mut diagonal) = (0usize, 0usize);
    for pair in cells.windows(2) {
        if pair[0].0 != pair[1].0 && pair[0].1 != pair[1].1 {
            diagonal += 1;
        } else {
            straight += 1;
        }
    }
    GridPath {
        length_m: cell_m * (straight as f64 + diagonal as f64 * std::f64::consts::SQRT_2),
        cost: nodes[goal_i as usize].g,
        cells,
        expanded,
    }
}

/// The free cell nearest (by centre distance) to `cell` within `radius_cells` cells (a square
/// window), ties going to the lowest (iy, ix); `None` when the window holds no free cell.
pub fn nearest_free_cell<G: GridMap + ?Sized>(
    grid: &G,
    cell: (usize, usize),
    radius_cells: usize,
) -> Option<(usize, usize)> {
    let (cx, cy) = cell;
    let x0 = cx.saturating_sub(radius_cells);
    let y0 = cy.saturating_sub(radius_cells);
    let x1 = (cx + radius_cells).min(grid.width().saturating_sub(1));
    let y1 = (cy + radius_cells).min(grid.height().saturating_sub(1));
    let mut best: Option<(usize, (usize, usize))> = None;
    for iy in y0..=y1 {
        for ix in x0..=x1 {
            if !grid.is_free(ix, iy) {
                continue;
            }
            let d2 = ix.abs_diff(cx).pow(2) + iy.abs_diff(cy).pow(2);
            if best.is_none_or(|(b, _)| d2 < b) {
                best = Some((d2, (ix, iy)));
            }
        }
    }
    best.map(|(_, c)| c)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nav::grid::OccupancyMap;

    #[test]
    fn the_open_list_pops_as_one_binary_heap_does() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        for round in 0..200 {
            let mut open = OpenList::default();
            let mut heap = BinaryHeap::new();
            let mut f_min = 0u64;
            for _ in 0..2_000 {
                if rng.random_bool(0.55) {
                    // Mostly an A*'s pushes (f at least the last popped), sometimes any f, and
                    // duplicates; f spans small and huge values.
                    let f = if round % 4 == 0 || rng.random_bool(0.05) {
                        let bits = rng.random_range(1..64);
                        rng.random_range(0..1u64 << bits)
                    } else {
                        f_min + rng.random_range(0..3_000)
                    };
                    let key = open_key(f, rng.random_range(0..5), rng.random_range(0..9));
                    open.push(key);
                    heap.push(Reverse(key));
                } else {
                    let popped = open.pop();
                    assert_eq!(popped, heap.pop().map(|Reverse(k)| k), "round {round}");
                    if let Some(k) = popped {
                        f_min = open_entry(k).0;
                    }
                }
            }
            while let Some(Reverse(k)) = heap.pop() {
                assert_eq!(open.pop(), Some(k));
            }
            assert_eq!(open.pop(), None);
            // A cleared list is empty and takes new keys from f = 0.
            open.push(open_key(5, 0, 0));
            open.clear();
            assert_eq!(open.pop(), None);
            open.push(open_key(1, 0, 0));
            assert_eq!(open.pop(), Some(open_key(1, 0, 0)));
        }
    }

    #[test]
    fn open_grid_path_costs_the_octile_distance() {
        let m = OccupancyMap::new(20, 10, 0.1, [0.0; 2]).unwrap();
        let goals = GoalSet::new(20, 10, [(15, 7)]);
        let p = AStar::new().search(&m, (1, 2), &goals).unwrap();
        assert_eq!(p.cost, octile_cost(14, 5));
        assert_eq!(p.cells.first(), Some(&(1, 2)));
        assert_eq!(p.cells.last(), Some(&(15, 7)));
        let expected = 0.1 * (9.0 + 5.0 * std::f64::consts::SQRT_2);
        assert!((p.length_m - expected).abs() < 1e-9);
    }

    #[test]
    fn diagonal_steps_never_cut_a_corner() {
        // The only way from bottom-right to top-left squeezes between two blocks that touch at a
        // corner; without corner cutting there is no path.
        let m = OccupancyMap::from_ascii(&[".#", "#."], 1.0, [0.0; 2]).unwrap();
        let goals = GoalSet::new(2, 2, [(0, 1)]);
        assert!(matches!(
            AStar::new().search(&m, (1, 0), &goals),
            Err(NavError::NoPath { .. })
        ));
    }

    #[test]
    fn the_nearest_of_many_goals_wins() {
        let m = OccupancyMap::new(30, 5, 0.05, [0.0; 2]).unwrap();
        let goals = GoalSet::new(30, 5, [(29, 2), (3, 2), (20, 2)]);
        let p = AStar::new().search(&m, (0, 2), &goals).unwrap();
        assert_eq!(p.cells.last(), Some(&(3, 2)));
        assert_eq!(p.cost, 3 * u64::from(STRAIGHT_COST));
    }

    #[test]
    fn reused_search_gives_the_same_path() {
        let m = OccupancyMap::from_ascii(
            &[
                "..........",
                "..####....",
                ".....#....",
                "..........",
                "...#####..",
            ],
            0.05,
            [0.0; 2],
        )
        .unwrap();
        let goals = GoalSet::new(10, 5, [(9, 4)]);
        let mut a = AStar::new();
        let p1 = a.search(&m, (0, 0), &goals).unwrap();
        let p2 = a.search(&m, (0, 0), &goals).unwrap();
        assert_eq!(p1, p2);
        assert_eq!(p1, AStar::new().search(&m, (0, 0), &goals).unwrap());
    }

    #[test]
    fn occupied_start_is_an_error_and_nearest_free_cell_finds_a_way_out() {
        let m = OccupancyMap::from_ascii(&["....", ".##.", ".##."], 1.0, [0.0; 2]).unwrap();
        let goals = GoalSet::new(4, 3, [(3, 2)]);
        assert!(matches!(
            AStar::new().search(&m, (1, 0), &goals),
            Err(NavError::StartNotFree { .. })
        ));
        assert_eq!(nearest_free_cell(&m, (1, 0), 2), Some((0, 0)));
        assert_eq!(nearest_free_cell(&m, (2, 1), 0), None);
    }
}
