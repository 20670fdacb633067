//! Anytime Repairing A* (ARA*) over closures.
//!
//! This is a generic implementation of the ARA* algorithm (Likhachev, Gordon
//! and Thrun, 2003) following the structure of SBPL's `ARAPlanner`, with a
//! closure-based interface in the style of the `pathfinding` crate's `astar`.
//!
//! ARA* runs a sequence of weighted-A* searches ("rounds") with a decreasing
//! heuristic inflation factor `eps`, reusing the search effort of previous
//! rounds. Each completed round yields a solution whose cost is at most `eps`
//! times the optimal cost (for a consistent heuristic). When the time or
//! expansion budget runs out, the best solution found so far is returned.
//!
//! Costs are integers (`u64`, e.g. millimetres). A heuristic value of
//! [`u64::MAX`] means "the goal cannot be reached from this state": such
//! states are never expanded (they may still be reached, and be a goal). All
//! cost arithmetic saturates at `u64::MAX`; a state whose `g` would saturate
//! is never updated, so path costs should stay well below `u64::MAX`.
//!
//! (Not compiled as a doctest, since the module path depends on the host
//! crate; the same code runs as the unit test `doc_example`.)
//!
//! ```ignore
//! use crate::search::ara::{ara_star, AraConfig};
//! // Walk on the integer line from 0 to 10 with steps of +1 (cost 2) or +3 (cost 5).
//! let config = AraConfig { time_limit: None, ..AraConfig::default() };
//! let (solution, stats) = ara_star(
//!     &0i64,
//!     |&n| vec![(n + 1, 2), (n + 3, 5)].into_iter().filter(|&(m, _)| m <= 10),
//!     |&n| u64::try_from(10 - n).unwrap() * 5 / 3,
//!     |&n| n == 10,
//!     &config,
//! );
//! let solution = solution.unwrap();
//! assert_eq!(solution.cost, 17); // 3 + 3 + 3 + 1
//! assert_eq!(solution.path.first(), Some(&0));
//! assert_eq!(solution.path.last(), Some(&10));
//! assert_eq!(solution.eps_bound, Some(1.0));
//! assert!(stats.rounds_completed >= 1);
//! ```

use std::cmp::Ordering;
use std::collections::hash_map::Entry;
use std::collections::{BinaryHeap, HashMap};
use std::hash::{BuildHasherDefault, Hash, Hasher};
use std::time::{Duration, Instant};

/// Number of expansions between two wall-clock checks.
const TIME_CHECK_INTERVAL: usize = 16;

/// Tolerance used when stepping `eps` down, so that floating-point error
/// (e.g. `3.0 - 10 * 0.2 = 1.0000000000000009`) does not produce an extra,
/// practically identical round just above `final_eps`.
const EPS_SNAP: f64 = 1e-9;

/// Small, fast, non-cryptographic hasher (the "Fx" hash used by rustc) for
/// the state index. Search states are not attacker-controlled, so `HashDoS`
/// resistance is not needed; `SipHash` made whole searches markedly slower.
#[derive(Default, Clone, Copy)]
struct FxHasher {
    hash: u64,
}

impl FxHasher {
    const SEED: u64 = 0x51_7c_c1_b7_27_22_0a_95;

    #[inline]
    fn add(&mut self, word: u64) {
        self.hash = (self.hash.rotate_left(5) ^ word).wrapping_mul(Self::SEED);
    }
}

impl Hasher for FxHasher {
    #[inline]
    fn write(&mut self, bytes: &[u8]) {
        let mut chunks = bytes.chunks_exact(8);
        for c in &mut chunks {
            self.add(u64::from_le_bytes(c.try_into().expect("8-byte chunk")));
        }
        let rest = chunks.remainder();
        if !rest.is_empty() {
            let mut buf = [0u8; 8];
            buf[..rest.len()].copy_from_slice(rest);
            self.add(u64::from_le_bytes(buf));
        }
    }

    #[inline]
    fn write_u8(&mut self, i: u8) {
        self.add(u64::from(i));
    }

    #[inline]
    fn write_u16(&mut self, i: u16) {
        self.add(u64::from(i));
    }

    #[inline]
    fn write_u32(&mut self, i: u32) {
        self.add(u64::from(i));
    }

    #[inline]
    fn write_u64(&mut self, i: u64) {
        self.add(i);
    }

    #[inline]
    fn write_usize(&mut self, i: usize) {
        self.add(i as u64);
    }

    #[inline]
    fn finish(&self) -> u64 {
        self.hash
    }
}

type FxBuild = BuildHasherDefault<FxHasher>;

/// Marker for "no parent" / "no state".
const NONE: usize = usize::MAX;

/// Configuration of an ARA* search.
#[derive(Debug, Clone, PartialEq)]
pub struct AraConfig {
    /// Heuristic inflation of the first round (default `3.0`). Must be finite
    /// and `>= final_eps`.
    pub initial_eps: f64,
    /// Amount by which `eps` decreases after each completed round (default
    /// `0.2`). Must be finite and `> 0`.
    pub eps_step: f64,
    /// Inflation at which the search stops improving (default `1.0`, i.e.
    /// optimal). Must be finite and `>= 1`.
    pub final_eps: f64,
    /// Wall-clock budget for the whole search (default 10 s). `None` means
    /// unlimited. Ignored when `search_until_first_solution` is set.
    pub time_limit: Option<Duration>,
    /// Deterministic budget: maximum number of state expansions over all
    /// rounds (default `None`, unlimited). Also applies when
    /// `search_until_first_solution` is set.
    pub max_expansions: Option<usize>,
    /// Run a single round at `initial_eps`, without time limit, and return
    /// its solution (default `false`).
    pub search_until_first_solution: bool,
}

impl Default for AraConfig {
    fn default() -> Self {
        Self {
            initial_eps: 3.0,
            eps_step: 0.2,
            final_eps: 1.0,
            time_limit: Some(Duration::from_secs(10)),
            max_expansions: None,
            search_until_first_solution: false,
        }
    }
}

impl AraConfig {
    /// Checks that the parameters are usable.
    ///
    /// # Errors
    ///
    /// Returns a description of the first problem found: a non-finite `eps`
    /// value, `final_eps < 1`, `initial_eps < final_eps`, or `eps_step <= 0`.
    pub fn validate(&self) -> Result<(), String> {
        if !self.initial_eps.is_finite() {
            return Err(format!(
                "initial_eps must be finite, got {}",
                self.initial_eps
            ));
        }
        if !self.final_eps.is_finite() {
            return Err(format!("final_eps must be finite, got {}", self.final_eps));
        }
        if !self.eps_step.is_finite() {
            return Err(format!("eps_step must be finite, got {}", self.eps_step));
        }
        if self.final_eps < 1.0 {
            return Err(format!("final_eps must be >= 1, got {}", self.final_eps));
        }
        if self.initial_eps < self.final_eps {
            return Err(format!(
                "initial_eps ({}) must be >= final_eps ({})",
                self.initial_eps, self.final_eps
            ));
        }
        if self.eps_step <= 0.0 {
            return Err(format!("eps_step must be > 0, got {}", self.eps_step));
        }
        Ok(())
    }
}

/// A solution returned by ARA*.
#[derive(Debug, Clone, PartialEq)]
pub struct AraSolution<N> {
    /// States from the start (first) to a state satisfying `success` (last).
    pub path: Vec<N>,
    /// Sum of the edge costs along `path`.
    pub cost: u64,
    /// Suboptimality bound: the `eps` of the last completed round, so that
    /// `cost <= eps_bound * optimal cost` for a consistent heuristic. `None`
    /// when no round completed (the solution was found in an interrupted
    /// first round and carries no guarantee).
    pub eps_bound: Option<f64>,
}

/// Statistics of an ARA* search.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct AraStats {
    /// Number of state expansions over all rounds.
    pub expansions: usize,
    /// Number of rounds (`ImprovePath` calls) that ran to completion.
    pub rounds_completed: usize,
    /// Total wall-clock time of the search.
    pub elapsed: Duration,
    /// One entry `(eps, cost, elapsed)` per completed round that had a
    /// solution: the round's `eps`, the cost of the best solution known at
    /// the end of that round, and the time since the search started. Costs
    /// are non-increasing. A better solution found in an interrupted round
    /// is returned but not listed here.
    pub solutions: Vec<(f64, u64, Duration)>,
}

/// Runs ARA* from `start` until a state satisfying `success` is reached.
///
/// * `successors(&n)` returns the neighbours of `n` with the cost of the edge
///   to each of them.
/// * `heuristic(&n)` estimates the cost from `n` to the nearest success state.
///   It is called once per state, when the state is first generated. It
///   should be consistent (hence admissible) for the `eps` bounds to hold;
///   [`u64::MAX`] marks a state from which no success state is reachable.
/// * `success(&n)` tells whether `n` is a goal. It is called once per state,
///   when the state is first generated. Goal states are never expanded: a
///   round ends as soon as the cheapest goal reached so far has `g` no larger
///   than the smallest key in OPEN.
///
/// Edge costs are non-negative integers (zero is allowed). No state is
/// expanded twice within one round.
///
/// Returns the best solution found (if any) and statistics. See
/// [`ara_star_with`] for a variant that reports each improved solution.
///
/// # Panics
///
/// Panics if `config` is invalid (see [`AraConfig::validate`]).
pub fn ara_star<N, FN, IN, FH, FS>(
    start: &N,
    successors: FN,
    heuristic: FH,
    success: FS,
    config: &AraConfig,
) -> (Option<AraSolution<N>>, AraStats)
where
    N: Eq + Hash + Clone,
    FN: FnMut(&N) -> IN,
    IN: IntoIterator<Item = (N, u64)>,
    FH: FnMut(&N) -> u64,
    FS: FnMut(&N) -> bool,
{
    ara_star_with(start, successors, heuristic, success, config, |_| {})
}

/// Same as [`ara_star`], and calls `on_solution` at the end of every
/// completed round that has a solution, with the best solution known at that
/// point (its `eps_bound` is the round's `eps`). The solution passed to the
/// last call is not necessarily the one returned: an interrupted later round
/// may have improved it.
///
/// # Panics
///
/// Panics if `config` is invalid (see [`AraConfig::validate`]).
pub fn ara_star_with<N, FN, IN, FH, FS, FC>(
    start: &N,
    successors: FN,
    heuristic: FH,
    success: FS,
    config: &AraConfig,
    on_solution: FC,
) -> (Option<AraSolution<N>>, AraStats)
where
    N: Eq + Hash + Clone,
    FN: FnMut(&N) -> IN,
    IN: IntoIterator<Item = (N, u64)>,
    FH: FnMut(&N) -> u64,
    FS: FnMut(&N) -> bool,
    FC: FnMut(&AraSolution<N>),
{
    if let Err(e) = config.validate() {
        panic!("invalid AraConfig: {e}");
    }
    let mut search = Search::new(start, successors, heuristic, success, config);
    search.run(on_solution)
}

/// Per-state search data.
struct State<N> {
    node: N,
    /// Best known cost from the start.
    g: u64,
    /// Value of `g` when the state was last expanded (`u64::MAX` if never).
    v: u64,
    /// Heuristic, computed once.
    h: u64,
    /// Back-pointer (`NONE` for the start and unreached states).
    parent: usize,
    /// Cost of the edge `parent -> self`.
    parent_cost: u64,
    /// Round in which the state was last closed (0: never).
    closed_round: u32,
    /// Whether the state is currently in OPEN (heap entries of states not in
    /// OPEN, or with an outdated `g`, are stale).
    in_open: bool,
    /// Whether the state is in INCONS.
    in_incons: bool,
    /// Cached `success(node)`.
    is_goal: bool,
}

/// Entry of the OPEN heap. Ordered so that the `BinaryHeap` (a max-heap) pops
/// the smallest key first; ties are broken in favour of the larger `g`
/// (deeper states), which tends to reach goals sooner.
#[derive(Clone, Copy, PartialEq, Eq)]
struct HeapEntry {
    key: u64,
    g: u64,
    idx: usize,
}

impl Ord for HeapEntry {
    fn cmp(&self, other: &Self) -> Ordering {
        other
            .key
            .cmp(&self.key)
            .then_with(|| self.g.cmp(&other.g))
            .then_with(|| other.idx.cmp(&self.idx))
    }
}

impl PartialOrd for HeapEntry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// Priority `g + trunc(eps * h)`, saturating at `u64::MAX`. States with an
/// infinite `h` never enter OPEN, so a saturated key only means "very large".
#[allow(
    clippy::cast_precision_loss,
    clippy::cast_possible_truncation,
    clippy::cast_sign_loss
)]
fn key(g: u64, h: u64, eps: f64) -> u64 {
    // `eps >= 1` is guaranteed by validation, so `eps <= 1.0` means exactly
    // 1.0: use the integer value to avoid any float rounding.
    let inflated = if eps <= 1.0 {
        h
    } else {
        // Float-to-int `as` casts saturate, so huge products give u64::MAX.
        (eps * h as f64) as u64
    };
    g.saturating_add(inflated)
}

/// Why an `ImprovePath` call returned.
enum RoundEnd {
    /// The round terminated normally (solution bounded by eps, or none exists).
    Completed,
    /// The time or expansion budget ran out.
    OutOfBudget,
}

struct Search<'c, N, FN, FH, FS> {
    successors: FN,
    heuristic: FH,
    success: FS,
    config: &'c AraConfig,
    states: Vec<State<N>>,
    index: HashMap<N, usize, FxBuild>,
    open: BinaryHeap<HeapEntry>,
    incons: Vec<usize>,
    eps: f64,
    /// Current round number, starting at 1.
    round: u32,
    /// State satisfying `success` with the smallest `g` (`NONE` if none yet).
    best_goal: usize,
    started: Instant,
    deadline: Option<Instant>,
    stats: AraStats,
}

impl<'c, N, FN, IN, FH, FS> Search<'c, N, FN, FH, FS>
where
    N: Eq + Hash + Clone,
    FN: FnMut(&N) -> IN,
    IN: IntoIterator<Item = (N, u64)>,
    FH: FnMut(&N) -> u64,
    FS: FnMut(&N) -> bool,
{
    fn new(start: &N, successors: FN, heuristic: FH, success: FS, config: &'c AraConfig) -> Self {
        let started = Instant::now();
        let deadline = if config.search_until_first_solution {
            None
        } else {
            // An unrepresentable deadline is treated as no limit.
            config.time_limit.and_then(|t| started.checked_add(t))
        };
        let mut search = Self {
            successors,
            heuristic,
            success,
            config,
            states: Vec::new(),
            index: HashMap::default(),
            open: BinaryHeap::new(),
            incons: Vec::new(),
            eps: config.initial_eps,
            round: 1,
            best_goal: NONE,
            started,
            deadline,
            stats: AraStats::default(),
        };
        let s = search.state_index(start.clone());
        search.states[s].g = 0;
        if search.states[s].is_goal {
            search.best_goal = s;
        }
        search.push_open(s);
        search
    }

    /// Index of `node`, creating its state (and evaluating `heuristic` and
    /// `success` on it) if it was never seen.
    fn state_index(&mut self, node: N) -> usize {
        match self.index.entry(node) {
            Entry::Occupied(e) => *e.get(),
            Entry::Vacant(e) => {
                let idx = self.states.len();
                let h = (self.heuristic)(e.key());
                let is_goal = (self.success)(e.key());
                self.states.push(State {
                    node: e.key().clone(),
                    g: u64::MAX,
                    v: u64::MAX,
                    h,
                    parent: NONE,
                    parent_cost: 0,
                    closed_round: 0,
                    in_open: false,
                    in_incons: false,
                    is_goal,
                });
                e.insert(idx);
                idx
            }
        }
    }

    /// Inserts (or re-keys) `idx` in OPEN. States with an infinite heuristic
    /// are never put in OPEN, so they are never expanded.
    fn push_open(&mut self, idx: usize) {
        let st = &mut self.states[idx];
        if st.h == u64::MAX {
            return;
        }
        st.in_open = true;
        self.open.push(HeapEntry {
            key: key(st.g, st.h, self.eps),
            g: st.g,
            idx,
        });
    }

    fn out_of_time(&self) -> bool {
        self.deadline.is_some_and(|d| Instant::now() >= d)
    }

    /// Smallest valid OPEN entry, discarding stale ones.
    fn peek_open(&mut self) -> Option<HeapEntry> {
        while let Some(&top) = self.open.peek() {
            let st = &self.states[top.idx];
            if st.in_open && st.g == top.g {
                return Some(top);
            }
            self.open.pop();
        }
        None
    }

    /// One `ImprovePath` call at the current `eps`.
    fn improve_path(&mut self) -> RoundEnd {
        loop {
            let Some(top) = self.peek_open() else {
                return RoundEnd::Completed;
            };
            if self.best_goal != NONE && self.states[self.best_goal].g <= top.key {
                return RoundEnd::Completed;
            }
            if self
                .config
                .max_expansions
                .is_some_and(|m| self.stats.expansions >= m)
            {
                return RoundEnd::OutOfBudget;
            }
            if self.stats.expansions % TIME_CHECK_INTERVAL == 0 && self.out_of_time() {
                return RoundEnd::OutOfBudget;
            }
            self.open.pop();
            self.expand(top.idx);
        }
    }

    fn expand(&mut self, s: usize) {
        self.stats.expansions += 1;
        let st = &mut self.states[s];
        st.in_open = false;
        st.v = st.g;
        st.closed_round = self.round;
        let v = st.v;
        for (node, cost) in (self.successors)(&self.states[s].node) {
            let t = self.state_index(node);
            let new_g = v.saturating_add(cost);
            if self.states[t].g <= new_g {
                continue;
            }
            if self.states[t].is_goal
                && (self.best_goal == NONE || new_g < self.states[self.best_goal].g)
            {
                self.best_goal = t;
            }
            let tt = &mut self.states[t];
            tt.g = new_g;
            tt.parent = s;
            tt.parent_cost = cost;
            if tt.closed_round == self.round {
                if !tt.in_incons {
                    tt.in_incons = true;
                    self.incons.push(t);
                }
            } else {
                self.push_open(t);
            }
        }
    }

    /// Starts a new round at the current `eps`: OPEN := OPEN ∪ INCONS with
    /// keys recomputed, INCONS emptied, closed flags cleared.
    fn start_round(&mut self) {
        self.round += 1;
        let old = std::mem::take(&mut self.open).into_vec();
        let mut entries = Vec::with_capacity(old.len() + self.incons.len());
        for e in old {
            let st = &self.states[e.idx];
            // Valid entries are unique per state (a state's g strictly
            // decreases with every push within a round).
            if st.in_open && st.g == e.g {
                entries.push(HeapEntry {
                    key: key(st.g, st.h, self.eps),
                    g: st.g,
                    idx: e.idx,
                });
            }
        }
        for idx in std::mem::take(&mut self.incons) {
            let st = &mut self.states[idx];
            st.in_incons = false;
            // An INCONS state is closed, hence not in OPEN: no duplicate.
            st.in_open = true;
            entries.push(HeapEntry {
                key: key(st.g, st.h, self.eps),
                g: st.g,
                idx,
            });
        }
        self.open = BinaryHeap::from(entries);
    }

    /// Path from the start to `goal` through the back-pointers, and its cost.
    fn extract(&self, goal: usize) -> (Vec<N>, u64) {
        let mut idxs = Vec::new();
        let mut cost = 0u64;
        let mut cur = goal;
        while cur != NONE {
            assert!(
                idxs.len() <= self.states.len(),
                "cycle in ARA* back-pointers"
            );
            idxs.push(cur);
            cost = cost.saturating_add(self.states[cur].parent_cost);
            cur = self.states[cur].parent;
        }
        let path = idxs
            .iter()
            .rev()
            .map(|&i| self.states[i].node.clone())
            .collect();
        (path, cost)
    }

    /// Updates `best` with the current best goal if that is at least as good.
    fn update_best(&self, best: &mut Option<AraSolution<N>>, eps_bound: Option<f64>) {
        if self.best_goal == NONE {
            return;
        }
        // The back-pointer path costs at most g(goal); it may cost less when
        // states on it improved after their expansion.
        let g = self.states[self.best_goal].g;
        if let Some(b) = best.as_mut() {
            if b.cost < g {
                // The known path is strictly better than anything the current
                // back-pointers can give: keep it, only tighten its bound.
                if eps_bound.is_some() {
                    b.eps_bound = eps_bound;
                }
                return;
            }
        }
        let (path, cost) = self.extract(self.best_goal);
        match best {
            Some(b) if b.cost < cost => {
                if eps_bound.is_some() {
                    b.eps_bound = eps_bound;
                }
            }
            _ => {
                *best = Some(AraSolution {
                    path,
                    cost,
                    eps_bound,
                });
            }
        }
    }

    fn run<FC: FnMut(&AraSolution<N>)>(
        &mut self,
        mut on_solution: FC,
    ) -> (Option<AraSolution<N>>, AraStats) {
        let final_eps = self.config.final_eps;
        let mut best: Option<AraSolution<N>> = None;
        let mut eps_satisfied: Option<f64> = None;
        loop {
            match self.improve_path() {
                RoundEnd::Completed => {
                    self.stats.rounds_completed += 1;
                    eps_satisfied = Some(self.eps);
                    if self.best_goal == NONE {
                        // A completed round explored everything reachable
                        // (with finite heuristic): no later round can find a
                        // solution.
                        break;
                    }
                    self.update_best(&mut best, eps_satisfied);
                    if let Some(b) = &best {
                        self.stats
                            .solutions
                            .push((self.eps, b.cost, self.started.elapsed()));
                        on_solution(b);
                    }
                }
                RoundEnd::OutOfBudget => {
                    self.update_best(&mut best, eps_satisfied);
                    break;
                }
            }
            if self.config.search_until_first_solution
                || self.eps <= final_eps
                || self.out_of_time()
            {
                break;
            }
            let next = self.eps - self.config.eps_step;
            self.eps = if next <= final_eps + EPS_SNAP {
                final_eps
            } else {
                next
            };
            self.start_round();
        }
        self.stats.elapsed = self.started.elapsed();
        (best, std::mem::take(&mut self.stats))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use pathfinding::directed::dijkstra::dijkstra;
    use rand::{Rng, SeedableRng};
    use rand_xoshiro::Xoshiro256PlusPlus;
    use std::collections::HashSet;

    type Cell = (i32, i32);

    /// Grid with obstacles and per-cell entry weights in 1..=3.
    struct Grid {
        w: i32,
        h: i32,
        blocked: Vec<bool>,
        weight: Vec<u64>,
        eight: bool,
    }

    impl Grid {
        fn random(seed: u64, w: i32, h: i32, p_block: f64, eight: bool) -> Self {
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
            let n = usize::try_from(w * h).unwrap();
            let blocked = (0..n).map(|_| rng.random_bool(p_block)).collect();
            let weight = (0..n).map(|_| rng.random_range(1..=3)).collect();
            Self {
                w,
                h,
                blocked,
                weight,
                eight,
            }
        }

        fn idx(&self, (x, y): Cell) -> usize {
            usize::try_from(y * self.w + x).unwrap()
        }

        fn free(&self, c: Cell) -> bool {
            c.0 >= 0 && c.1 >= 0 && c.0 < self.w && c.1 < self.h && !self.blocked[self.idx(c)]
        }

        fn random_free(&self, rng: &mut Xoshiro256PlusPlus) -> Cell {
            loop {
                let c = (rng.random_range(0..self.w), rng.random_range(0..self.h));
                if self.free(c) {
                    return c;
                }
            }
        }

        #[allow(clippy::trivially_copy_pass_by_ref)] // matches the closure signature
        fn successors(&self, &(x, y): &Cell) -> Vec<(Cell, u64)> {
            let mut out = Vec::with_capacity(8);
            for dx in -1..=1 {
                for dy in -1..=1 {
                    let diag = dx != 0 && dy != 0;
                    if (dx == 0 && dy == 0) || (diag && !self.eight) {
                        continue;
                    }
                    let c = (x + dx, y + dy);
                    if self.free(c) {
                        let base = if diag { 14 } else { 10 };
                        out.push((c, base * self.weight[self.idx(c)]));
                    }
                }
            }
            out
        }

        /// Consistent lower bound of the cost from `a` to `b` (weights >= 1).
        fn h(&self, a: Cell, b: Cell) -> u64 {
            let dx = u64::from((a.0 - b.0).unsigned_abs());
            let dy = u64::from((a.1 - b.1).unsigned_abs());
            if self.eight {
                10 * dx.max(dy) + 4 * dx.min(dy)
            } else {
                10 * (dx + dy)
            }
        }
    }

    fn unlimited() -> AraConfig {
        AraConfig {
            time_limit: None,
            ..AraConfig::default()
        }
    }

    /// Checks that `sol.path` is a valid path from `start` to a success state
    /// whose edge costs sum to `sol.cost`.
    fn check_path<N, FN, IN>(
        sol: &AraSolution<N>,
        start: &N,
        mut successors: FN,
        success: impl Fn(&N) -> bool,
    ) where
        N: Eq + Hash + Clone + std::fmt::Debug,
        FN: FnMut(&N) -> IN,
        IN: IntoIterator<Item = (N, u64)>,
    {
        assert_eq!(sol.path.first(), Some(start));
        assert!(success(sol.path.last().unwrap()));
        let mut total = 0u64;
        for w in sol.path.windows(2) {
            let c = successors(&w[0])
                .into_iter()
                .filter(|(n, _)| *n == w[1])
                .map(|(_, c)| c)
                .min()
                .unwrap_or_else(|| panic!("{:?} -> {:?} is not an edge", w[0], w[1]));
            total += c;
        }
        assert_eq!(total, sol.cost, "path cost does not sum the edge costs");
    }

    /// Runs ARA* to eps = 1 and checks it against Dijkstra. Returns whether
    /// the first solution was strictly suboptimal.
    fn check_grid_instance(grid: &Grid, start: Cell, goals: &[Cell], eps0: f64) -> bool {
        let success = |c: &Cell| goals.contains(c);
        let heur = |c: &Cell| goals.iter().map(|&g| grid.h(*c, g)).min().unwrap();
        let config = AraConfig {
            initial_eps: eps0,
            ..unlimited()
        };
        let mut reported: Vec<AraSolution<Cell>> = Vec::new();
        let (sol, stats) = ara_star_with(
            &start,
            |c| grid.successors(c),
            heur,
            success,
            &config,
            |s| reported.push(s.clone()),
        );
        let reference = dijkstra(&start, |c| grid.successors(c), success);
        let Some((_, opt)) = reference else {
            assert!(sol.is_none());
            assert!(reported.is_empty() && stats.solutions.is_empty());
            assert_eq!(stats.rounds_completed, 1);
            return false;
        };
        let sol = sol.expect("ARA* missed an existing path");
        assert_eq!(sol.cost, opt, "final ARA* cost is not optimal");
        assert_eq!(sol.eps_bound, Some(1.0));
        check_path(&sol, &start, |c| grid.successors(c), success);
        assert!(!reported.is_empty());
        assert_eq!(reported.len(), stats.solutions.len());
        assert_eq!(reported.len(), stats.rounds_completed);
        let mut prev = u64::MAX;
        let mut prev_eps = f64::INFINITY;
        for (r, &(eps, cost, _)) in reported.iter().zip(&stats.solutions) {
            let bound = r.eps_bound.unwrap();
            assert!((bound - eps).abs() < 1e-12);
            assert_eq!(r.cost, cost);
            #[allow(clippy::cast_precision_loss)]
            let limit = bound * opt as f64 + 1e-6;
            #[allow(clippy::cast_precision_loss)]
            let c = r.cost as f64;
            assert!(c <= limit, "cost {} exceeds {bound} * {opt}", r.cost);
            assert!(r.cost <= prev, "solution costs increased");
            assert!(bound < prev_eps, "eps did not decrease");
            check_path(r, &start, |c| grid.successors(c), success);
            prev = r.cost;
            prev_eps = bound;
        }
        assert_eq!(reported.last().unwrap(), &sol);
        reported[0].cost > opt
    }

    #[test]
    fn grids_reach_optimum_with_bounded_intermediate_costs() {
        let mut suboptimal_first = 0;
        let mut instances = 0;
        for seed in 0..40u64 {
            for eight in [false, true] {
                let grid = Grid::random(seed, 30, 25, 0.3, eight);
                let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed ^ 0xABCD);
                let start = grid.random_free(&mut rng);
                let goal = grid.random_free(&mut rng);
                instances += 1;
                if check_grid_instance(&grid, start, &[goal], 3.0) {
                    suboptimal_first += 1;
                }
            }
        }
        assert_eq!(instances, 80);
        // The test is only meaningful if inflation actually mattered.
        assert!(
            suboptimal_first >= 10,
            "only {suboptimal_first} suboptimal first solutions"
        );
    }

    #[test]
    fn grids_with_several_goals_and_other_eps() {
        for seed in 100..120u64 {
            for eight in [false, true] {
                let grid = Grid::random(seed, 25, 25, 0.25, eight);
                let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
                let start = grid.random_free(&mut rng);
                let goals: Vec<Cell> = (0..3).map(|_| grid.random_free(&mut rng)).collect();
                check_grid_instance(&grid, start, &goals, 5.0);
                check_grid_instance(&grid, start, &goals, 1.0);
            }
        }
    }

    /// Random digraph with costs in 0..=20 (zero-cost edges included).
    fn random_digraph(seed: u64, n: usize, deg: usize) -> Vec<Vec<(usize, u64)>> {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        (0..n)
            .map(|_| {
                (0..rng.random_range(0..=deg))
                    .map(|_| (rng.random_range(0..n), rng.random_range(0..=20)))
                    .collect()
            })
            .collect()
    }

    #[test]
    fn digraphs_with_zero_costs_and_infinite_heuristic() {
        for seed in 0..60u64 {
            let n = 200;
            let adj = random_digraph(seed, n, 4);
            let goal = n - 1;
            // Exact cost-to-go via Dijkstra on the reversed graph; u64::MAX
            // where the goal is unreachable (a correct infinite heuristic).
            let mut radj = vec![Vec::new(); n];
            for (u, es) in adj.iter().enumerate() {
                for &(v, c) in es {
                    radj[v].push((u, c));
                }
            }
            let mut exact = vec![u64::MAX; n];
            let all = pathfinding::directed::dijkstra::dijkstra_all(&goal, |&u| radj[u].clone());
            for (u, (_, c)) in all {
                exact[u] = c;
            }
            exact[goal] = 0;
            let succ = |&u: &usize| adj[u].clone();
            let reference = dijkstra(&0usize, succ, |&u| u == goal).map(|(_, c)| c);
            for h in [
                Box::new(|_: &usize| 0u64) as Box<dyn Fn(&usize) -> u64>,
                Box::new(|&u: &usize| exact[u]),
                Box::new(|&u: &usize| {
                    if exact[u] == u64::MAX {
                        u64::MAX
                    } else {
                        exact[u] / 2
                    }
                }),
            ] {
                let (sol, stats) = ara_star(&0usize, succ, h, |&u| u == goal, &unlimited());
                assert_eq!(sol.as_ref().map(|s| s.cost), reference, "seed {seed}");
                if let Some(sol) = sol {
                    check_path(&sol, &0, succ, |&u| u == goal);
                    assert_eq!(sol.eps_bound, Some(1.0));
                } else {
                    assert_eq!(stats.rounds_completed, 1);
                }
            }
        }
    }

    #[test]
    fn infinite_heuristic_states_are_never_expanded() {
        // 0 -> 1 -> 3 and 0 -> 2 -> 3; state 2 claims to be a dead end.
        let adj: Vec<Vec<(usize, u64)>> =
            vec![vec![(1, 10), (2, 1)], vec![(3, 10)], vec![(3, 1)], vec![]];
        let mut expanded = HashSet::new();
        let (sol, _) = ara_star(
            &0usize,
            |&u| {
                expanded.insert(u);
                adj[u].clone()
            },
            |&u| if u == 2 { u64::MAX } else { 0 },
            |&u| u == 3,
            &unlimited(),
        );
        let sol = sol.unwrap();
        assert_eq!(sol.path, vec![0, 1, 3]);
        assert_eq!(sol.cost, 20);
        assert!(!expanded.contains(&2));
        // Infinite heuristic at the start: nothing is expanded.
        let (sol, stats) = ara_star(
            &0usize,
            |&u| adj[u].clone(),
            |_| u64::MAX,
            |&u| u == 3,
            &unlimited(),
        );
        assert!(sol.is_none());
        assert_eq!(stats.expansions, 0);
    }

    #[test]
    fn huge_costs_saturate_without_overflow() {
        let big = u64::MAX / 4;
        let (sol, _) = ara_star(
            &0u32,
            |&u| if u < 3 { vec![(u + 1, big)] } else { vec![] },
            |&u| u64::from(3 - u) * big,
            |&u| u == 3,
            &unlimited(),
        );
        let sol = sol.unwrap();
        assert_eq!(sol.path, vec![0, 1, 2, 3]);
        assert_eq!(sol.cost, 3 * big);
    }

    #[test]
    fn no_path_returns_none() {
        let grid = Grid::random(7, 10, 10, 0.0, true);
        // Wall the start in with the success predicate outside the grid.
        let (sol, stats) = ara_star(
            &(0, 0),
            |c| grid.successors(c),
            |_| 0,
            |_: &Cell| false,
            &unlimited(),
        );
        assert!(sol.is_none());
        assert_eq!(stats.rounds_completed, 1);
        assert_eq!(stats.expansions, 100);
        assert!(stats.solutions.is_empty());

        // Goal cell exists but is enclosed by obstacles.
        let mut grid = Grid::random(8, 10, 10, 0.0, false);
        for c in [(4, 5), (6, 5), (5, 4), (5, 6)] {
            let i = grid.idx(c);
            grid.blocked[i] = true;
        }
        let (sol, _) = ara_star(
            &(0, 0),
            |c| grid.successors(c),
            |c| grid.h(*c, (5, 5)),
            |c| *c == (5, 5),
            &unlimited(),
        );
        assert!(sol.is_none());
    }

    #[test]
    fn start_is_goal() {
        let mut calls = 0;
        let (sol, stats) = ara_star(
            &(3, 3),
            |_: &Cell| {
                calls += 1;
                Vec::new()
            },
            |_| 0,
            |c| *c == (3, 3),
            &AraConfig::default(),
        );
        let sol = sol.unwrap();
        assert_eq!(sol.path, vec![(3, 3)]);
        assert_eq!(sol.cost, 0);
        assert_eq!(sol.eps_bound, Some(1.0));
        assert_eq!(stats.expansions, 0);
        assert_eq!(calls, 0);
        // Even with a zero expansion budget.
        let config = AraConfig {
            max_expansions: Some(0),
            ..AraConfig::default()
        };
        let (sol, _) = ara_star(&1u8, |_| Vec::new(), |_| 0, |&n| n == 1, &config);
        assert_eq!(sol.unwrap().path, vec![1]);
    }

    /// A grid instance whose first (eps = 3) solution is strictly suboptimal.
    fn suboptimal_instance() -> (Grid, Cell, Cell, u64, u64, usize) {
        for seed in 0..100u64 {
            let grid = Grid::random(seed, 30, 25, 0.3, true);
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed ^ 0xABCD);
            let start = grid.random_free(&mut rng);
            let goal = grid.random_free(&mut rng);
            let Some((_, opt)) = dijkstra(&start, |c| grid.successors(c), |c| *c == goal) else {
                continue;
            };
            let first = AraConfig {
                search_until_first_solution: true,
                ..AraConfig::default()
            };
            let (sol, stats) = ara_star(
                &start,
                |c| grid.successors(c),
                |c| grid.h(*c, goal),
                |c| *c == goal,
                &first,
            );
            let sol = sol.unwrap();
            assert_eq!(stats.rounds_completed, 1);
            assert_eq!(sol.eps_bound, Some(3.0));
            if sol.cost > opt {
                return (grid, start, goal, opt, sol.cost, stats.expansions);
            }
        }
        panic!("no suboptimal instance found");
    }

    #[test]
    fn expansion_budget_returns_first_inflated_solution() {
        let (grid, start, goal, opt, first_cost, first_expansions) = suboptimal_instance();
        let run = |budget: Option<usize>| {
            let config = AraConfig {
                max_expansions: budget,
                ..unlimited()
            };
            ara_star(
                &start,
                |c| grid.successors(c),
                |c| grid.h(*c, goal),
                |c| *c == goal,
                &config,
            )
        };
        let (sol, full) = run(None);
        assert_eq!(sol.unwrap().cost, opt);
        assert!(full.expansions > first_expansions);
        // eps of the first round that improved on the first solution.
        let eps_improved = full
            .solutions
            .iter()
            .find(|s| s.1 < first_cost)
            .map(|s| s.0)
            .unwrap();

        // Exactly the first round's budget: the first solution. Later rounds
        // that need no expansion (the solution already meets their bound)
        // may still complete, but none that improves the cost.
        let (sol, stats) = run(Some(first_expansions));
        let sol = sol.unwrap();
        assert_eq!(sol.cost, first_cost);
        assert!(sol.cost > opt);
        let bound = sol.eps_bound.unwrap();
        assert!(bound > eps_improved && bound <= 3.0);
        assert!(stats.rounds_completed >= 1);
        assert_eq!(stats.solutions[0], (3.0, first_cost, stats.solutions[0].2));
        assert_eq!(stats.expansions, first_expansions);
        check_path(&sol, &start, |c| grid.successors(c), |c| *c == goal);

        // One expansion short: the first round is interrupted.
        let (sol, stats) = run(Some(first_expansions - 1));
        assert_eq!(stats.rounds_completed, 0);
        assert_eq!(stats.expansions, first_expansions - 1);
        assert!(stats.solutions.is_empty());
        if let Some(sol) = sol {
            assert_eq!(sol.eps_bound, None);
            check_path(&sol, &start, |c| grid.successors(c), |c| *c == goal);
        }

        // Zero budget: nothing.
        let (sol, stats) = run(Some(0));
        assert!(sol.is_none());
        assert_eq!(stats.expansions, 0);

        // Every intermediate budget gives a valid, bounded, non-increasing
        // answer.
        let mut prev = u64::MAX;
        for budget in (first_expansions..=full.expansions).step_by(7) {
            let (sol, stats) = run(Some(budget));
            let sol = sol.unwrap();
            check_path(&sol, &start, |c| grid.successors(c), |c| *c == goal);
            let bound = sol.eps_bound.unwrap();
            #[allow(clippy::cast_precision_loss)]
            let ok = sol.cost as f64 <= bound * opt as f64 + 1e-6;
            assert!(ok);
            assert!(sol.cost <= prev);
            assert!(stats.expansions <= budget);
            prev = sol.cost;
        }
    }

    #[test]
    fn search_until_first_solution_ignores_time_limit() {
        let (grid, start, goal, _, first_cost, _) = suboptimal_instance();
        let config = AraConfig {
            time_limit: Some(Duration::ZERO),
            ..AraConfig::default()
        };
        let (sol, stats) = ara_star(
            &start,
            |c| grid.successors(c),
            |c| grid.h(*c, goal),
            |c| *c == goal,
            &config,
        );
        // A zero time limit stops before the first expansion.
        assert!(sol.is_none());
        assert_eq!(stats.expansions, 0);
        assert_eq!(stats.rounds_completed, 0);

        let config = AraConfig {
            search_until_first_solution: true,
            ..config
        };
        let (sol, stats) = ara_star(
            &start,
            |c| grid.successors(c),
            |c| grid.h(*c, goal),
            |c| *c == goal,
            &config,
        );
        assert_eq!(sol.unwrap().cost, first_cost);
        assert_eq!(stats.rounds_completed, 1);
        assert_eq!(stats.solutions.len(), 1);
    }

    #[test]
    fn deterministic_results() {
        let (grid, start, goal, _, _, _) = suboptimal_instance();
        let go = || {
            ara_star(
                &start,
                |c| grid.successors(c),
                |c| grid.h(*c, goal),
                |c| *c == goal,
                &unlimited(),
            )
        };
        let (a, sa) = go();
        let (b, sb) = go();
        assert_eq!(a, b);
        assert_eq!(sa.expansions, sb.expansions);
        let costs = |s: &AraStats| s.solutions.iter().map(|x| (x.0, x.1)).collect::<Vec<_>>();
        assert_eq!(costs(&sa), costs(&sb));
    }

    #[test]
    fn doc_example() {
        // Walk on the integer line from 0 to 10 with steps of +1 (cost 2) or +3 (cost 5).
        let config = AraConfig {
            time_limit: None,
            ..AraConfig::default()
        };
        let (solution, stats) = ara_star(
            &0i64,
            |&n| {
                vec![(n + 1, 2), (n + 3, 5)]
                    .into_iter()
                    .filter(|&(m, _)| m <= 10)
            },
            |&n| u64::try_from(10 - n).unwrap() * 5 / 3,
            |&n| n == 10,
            &config,
        );
        let solution = solution.unwrap();
        assert_eq!(solution.cost, 17); // 3 + 3 + 3 + 1
        assert_eq!(solution.path.first(), Some(&0));
        assert_eq!(solution.path.last(), Some(&10));
        assert_eq!(solution.eps_bound, Some(1.0));
        assert!(stats.rounds_completed >= 1);
    }

    #[test]
    fn config_validation() {
        assert!(AraConfig::default().validate().is_ok());
        let bad = [
            AraConfig {
                initial_eps: f64::NAN,
                ..AraConfig::default()
            },
            AraConfig {
                initial_eps: f64::INFINITY,
                ..AraConfig::default()
            },
            AraConfig {
                initial_eps: 0.5,
                final_eps: 0.5,
                ..AraConfig::default()
            },
            AraConfig {
                final_eps: 0.9,
                ..AraConfig::default()
            },
            AraConfig {
                final_eps: f64::NAN,
                ..AraConfig::default()
            },
            AraConfig {
                initial_eps: 1.0,
                final_eps: 2.0,
                ..AraConfig::default()
            },
            AraConfig {
                eps_step: 0.0,
                ..AraConfig::default()
            },
            AraConfig {
                eps_step: -0.2,
                ..AraConfig::default()
            },
            AraConfig {
                eps_step: f64::NAN,
                ..AraConfig::default()
            },
            AraConfig {
                eps_step: f64::INFINITY,
                ..AraConfig::default()
            },
        ];
        for c in bad {
            assert!(c.validate().is_err(), "{c:?} accepted");
        }
        let ok = AraConfig {
            initial_eps: 1.0,
            eps_step: 10.0,
            ..AraConfig::default()
        };
        assert!(ok.validate().is_ok());
    }

    #[test]
    #[should_panic(expected = "invalid AraConfig")]
    fn invalid_config_panics() {
        let config = AraConfig {
            eps_step: 0.0,
            ..AraConfig::default()
        };
        let _ = ara_star(&0u8, |_| Vec::new(), |_| 0, |_| false, &config);
    }

    #[test]
    fn eps_schedule_ends_exactly_at_final_eps() {
        let (grid, start, goal, _, _, _) = suboptimal_instance();
        let (_, stats) = ara_star(
            &start,
            |c| grid.successors(c),
            |c| grid.h(*c, goal),
            |c| *c == goal,
            &unlimited(),
        );
        let eps: Vec<f64> = stats.solutions.iter().map(|s| s.0).collect();
        // 3.0, 2.8, ..., 1.2, 1.0: eleven rounds, no extra 1.0000000000000009.
        assert_eq!(eps.len(), 11, "{eps:?}");
        assert!((eps[0] - 3.0).abs() < 1e-12);
        assert!(eps.last().copied() == Some(1.0));
        assert_eq!(stats.rounds_completed, 11);
    }
}
