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
//! ```
//! use footstepnet::search::ara::{ara_star, AraConfig};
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

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hash, Hasher};
use std::time::{Duration, Instant};

/// Number of expansions between two wall-clock checks.
const TIME_CHECK_INTERVAL: usize = 16;

/// Tolerance used when stepping `eps` down, so that floating-point error
/// (e.g. `3.0 - 10 * 0.2 = 1.0000000000000009`) does not produce an extra,
/// practically identical round just above `final_eps`.
const EPS_SNAP: f64 = 1e-9;

/// Small, fast, non-cryptographic hasher (the "Fx" hash used by rustc) for
/// the state index (and the planner's lattice search's closed set). Search states are
/// not attacker-controlled, so `HashDoS` resistance is not needed; `SipHash` made whole
/// searches markedly slower.
#[derive(Default, Clone, Copy)]
pub(crate) struct FxHasher {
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

/// The [`FxHasher`] for hash maps and sets.
pub(crate) type FxBuild = BuildHasherDefault<FxHasher>;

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
    /// Time budget for the whole search (default 10 s), on [`AraConfig::clock`]. `None`
    /// means unlimited. Ignored when `search_until_first_solution` is set.
    pub time_limit: Option<Duration>,
    /// Deterministic budget: maximum number of state expansions over all
    /// rounds (default `None`, unlimited). Also applies when
    /// `search_until_first_solution` is set.
    pub max_expansions: Option<usize>,
    /// Run a single round at `initial_eps`, without time limit, and return
    /// its solution (default `false`).
    pub search_until_first_solution: bool,
    /// Which clock `time_limit` counts (default [`Clock::Wall`]).
    pub clock: Clock,
}

/// The clock of a time limit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Clock {
    /// Wall-clock time (what a robot waits).
    #[default]
    Wall,
    /// CPU time of the calling thread: the same search whatever else runs on the
    /// machine (benchmarks on a shared machine). Where the platform has no per-thread CPU
    /// clock (not Unix), wall-clock time.
    ThreadCpu,
}

/// Time since a start, on a [`Clock`].
#[derive(Debug, Clone, Copy)]
pub struct Stopwatch {
    wall: Instant,
    /// The thread's CPU time at the start: set on [`Clock::ThreadCpu`] where it can be
    /// read, else `None` (the wall clock).
    cpu: Option<Duration>,
}

impl Stopwatch {
    /// Starts now.
    #[must_use]
    pub fn start(clock: Clock) -> Self {
        Self {
            wall: Instant::now(),
            cpu: match clock {
                Clock::Wall => None,
                Clock::ThreadCpu => thread_cpu_time(),
            },
        }
    }

    /// Time elapsed on its clock.
    #[must_use]
    pub fn elapsed(&self) -> Duration {
        // The wall clock never asks the kernel for the thread's time.
        match self
            .cpu
            .and_then(|c0| Some(thread_cpu_time()?.saturating_sub(c0)))
        {
            Some(d) => d,
            None => self.wall.elapsed(),
        }
    }
}

/// CPU time used by the calling thread so far (`None` off Unix or on failure).
#[must_use]
pub fn thread_cpu_time() -> Option<Duration> {
    #[cfg(unix)]
    {
        let mut ts = libc::timespec {
            tv_sec: 0,
            tv_nsec: 0,
        };
        // SAFETY: `ts` is a valid, writable timespec; the call only writes to it.
        let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &raw mut ts) };
        (rc == 0).then(|| {
            Duration::new(
                u64::try_from(ts.tv_sec).unwrap_or(0),
                u32::try_from(ts.tv_nsec).unwrap_or(0),
            )
        })
    }
    #[cfg(not(unix))]
    {
        None
    }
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
            clock: Clock::Wall,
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
    let mut successors = successors;
    ara_star_indexed(
        start,
        HashIndex::default(),
        |n: &N, out: &mut Vec<(N, u64)>| out.extend(successors(n)),
        heuristic,
        success,
        config,
        on_solution,
    )
}

/// Same as [`ara_star_with`], with the state index supplied by the caller and a
/// successor function that appends the neighbours of `n` (with edge costs) to `out`
/// (given empty) instead of returning them, so that no allocation is needed per
/// expansion. Results are identical to [`ara_star_with`] for the same successors (in
/// the same order), whatever the index.
///
/// # Panics
///
/// Panics if `config` is invalid (see [`AraConfig::validate`]), or if more than
/// `u32::MAX - 1` states are generated.
pub fn ara_star_indexed<N, I, FN, FH, FS, FC>(
    start: &N,
    index: I,
    successors: FN,
    heuristic: FH,
    success: FS,
    config: &AraConfig,
    on_solution: FC,
) -> (Option<AraSolution<N>>, AraStats)
where
    N: Clone,
    I: StateIndex<N>,
    FN: FnMut(&N, &mut Vec<(N, u64)>),
    FH: FnMut(&N) -> u64,
    FS: FnMut(&N) -> bool,
    FC: FnMut(&AraSolution<N>),
{
    if let Err(e) = config.validate() {
        panic!("invalid AraConfig: {e}");
    }
    let mut search = Search::new(start, index, successors, heuristic, success, config);
    search.run(on_solution)
}

/// Maps search nodes to *slots*, for [`ara_star_indexed`]: small integers, equal for
/// equal nodes and distinct for distinct ones, handed out on first request. The search
/// keeps the data it reads on every generated successor in an array indexed by slot, so
/// an index that gives nearby slots to states that are often generated together (for
/// example the headings of one lattice cell) makes it faster; slots may be left unused.
///
/// [`HashIndex`] works for any `N: Eq + Hash + Clone`. The index only affects speed and
/// memory, never the result (ties are broken by order of creation, not by slot).
pub trait StateIndex<N> {
    /// The slot of `node`, allocated if `node` has none yet.
    fn slot(&mut self, node: &N) -> u32;
    /// One more than the largest slot handed out so far.
    fn slot_count(&self) -> usize;
}

/// The generic [`StateIndex`]: a hash map with a fast non-cryptographic hasher, slots
/// in order of first request.
pub struct HashIndex<N> {
    map: HashMap<N, u32, FxBuild>,
}

impl<N> Default for HashIndex<N> {
    fn default() -> Self {
        Self {
            map: HashMap::default(),
        }
    }
}

impl<N: Eq + Hash + Clone> StateIndex<N> for HashIndex<N> {
    #[inline]
    fn slot(&mut self, node: &N) -> u32 {
        if let Some(&slot) = self.map.get(node) {
            return slot;
        }
        let slot = u32::try_from(self.map.len()).expect("ARA*: too many states");
        self.map.insert(node.clone(), slot);
        slot
    }

    #[inline]
    fn slot_count(&self) -> usize {
        self.map.len()
    }
}

/// Per-state data read on every generated successor, indexed by slot (24 bytes). The
/// node, back-pointer and edge cost live in arrays indexed by id (order of creation).
#[derive(Clone, Copy)]
struct Hot {
    /// Best known cost from the start.
    g: u64,
    /// Heuristic, computed once.
    h: u64,
    /// Id of the state (`NO_ID`: the slot holds no state yet).
    id: u32,
    /// Round (modulo renumbering, see `start_round`) in which the state was last
    /// closed (0: never).
    closed_round: u16,
    /// `IN_OPEN | IN_INCONS | IS_GOAL`.
    flags: u8,
}

impl Hot {
    const EMPTY: Hot = Hot {
        g: u64::MAX,
        h: 0,
        id: NO_ID,
        closed_round: 0,
        flags: 0,
    };
}

/// The state is currently in OPEN (heap entries of states not in OPEN, or with an
/// outdated `g`, are stale).
const IN_OPEN: u8 = 1;
/// The state is in INCONS.
const IN_INCONS: u8 = 2;
/// Cached `success(node)`.
const IS_GOAL: u8 = 4;

/// Back-pointer of a state.
#[derive(Clone, Copy)]
struct Back {
    /// Cost of the edge `parent -> self`.
    cost: u64,
    /// Id of the parent state (`NO_ID` for the start and unreached states).
    parent: u32,
}

/// Hints the CPU to fetch the cache line of `p` (a no-op elsewhere than x86-64). The
/// per-state arrays are accessed in a random order: fetching the lines of all the
/// successors of a state at once overlaps the cache misses.
#[inline(always)]
fn prefetch<T>(p: &T) {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: a prefetch never faults (any address is allowed) and SSE is part of the
    // x86-64 baseline.
    unsafe {
        use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
        _mm_prefetch::<_MM_HINT_T0>(std::ptr::from_ref(p).cast());
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = p;
}

/// Marker for "no state" in the `u32` ids.
const NO_ID: u32 = u32::MAX;

/// Entry of the OPEN heap, a min-heap on `(key, !g, id)`: smallest key first, ties
/// broken in favour of the larger `g` (deeper states, which tends to reach goals
/// sooner), then of the older state. The order is total over the valid entries, so
/// the sequence of expansions does not depend on the heap's implementation.
#[derive(Clone, Copy, PartialEq, Eq)]
struct HeapEntry {
    key: u64,
    /// `!g`, so that a larger `g` sorts first.
    ng: u64,
    /// Id of the state (order of creation).
    idx: u32,
    /// Its slot.
    slot: u32,
}

impl HeapEntry {
    #[inline]
    fn new(key: u64, g: u64, hot: &Hot, slot: u32) -> Self {
        Self {
            key,
            ng: !g,
            idx: hot.id,
            slot,
        }
    }

    #[inline]
    fn g(self) -> u64 {
        !self.ng
    }

    /// Pops before `other`.
    #[inline]
    fn before(self, other: Self) -> bool {
        let a = (u128::from(self.key) << 64) | u128::from(self.ng);
        let b = (u128::from(other.key) << 64) | u128::from(other.ng);
        a < b || (a == b && self.idx < other.idx)
    }
}

/// Arity of the OPEN heap: a 4-ary heap is half as deep as a binary one, and the
/// four children of a node are adjacent in memory (fewer cache misses per pop).
const ARITY: usize = 4;

/// `ARITY`-ary min-heap of [`HeapEntry`].
#[derive(Default)]
struct OpenHeap {
    data: Vec<HeapEntry>,
}

impl OpenHeap {
    fn from_vec(data: Vec<HeapEntry>) -> Self {
        let mut heap = Self { data };
        let n = heap.data.len();
        if n > 1 {
            for i in (0..=(n - 2) / ARITY).rev() {
                heap.sift_down(i);
            }
        }
        heap
    }

    #[inline]
    fn peek(&self) -> Option<HeapEntry> {
        self.data.first().copied()
    }

    #[inline]
    fn push(&mut self, e: HeapEntry) {
        self.data.push(e);
        let n = self.data.len();
        self.sift_up(n - 1, e);
    }

    /// Moves `e` (to be placed at the hole `pos`) up to its place.
    #[inline]
    fn sift_up(&mut self, mut pos: usize, e: HeapEntry) {
        while pos > 0 {
            let parent = (pos - 1) / ARITY;
            let p = self.data[parent];
            if !e.before(p) {
                break;
            }
            self.data[pos] = p;
            pos = parent;
        }
        self.data[pos] = e;
    }

    /// Index of the smallest of the children `first..first + ARITY` (clipped to the
    /// length), `first < len`.
    #[inline]
    fn min_child(&self, first: usize) -> usize {
        let end = (first + ARITY).min(self.data.len());
        let mut best = first;
        for c in first + 1..end {
            if self.data[c].before(self.data[best]) {
                best = c;
            }
        }
        best
    }

    /// Sift-down of the element at `pos`.
    fn sift_down(&mut self, mut pos: usize) {
        let e = self.data[pos];
        loop {
            let first = ARITY * pos + 1;
            if first >= self.data.len() {
                break;
            }
            let child = self.min_child(first);
            if !self.data[child].before(e) {
                break;
            }
            self.data[pos] = self.data[child];
            pos = child;
        }
        self.data[pos] = e;
    }

    /// Removes the smallest entry.
    #[inline]
    fn pop(&mut self) {
        let Some(last) = self.data.pop() else {
            return;
        };
        let n = self.data.len();
        if n == 0 {
            return;
        }
        // Move the hole at the root down to a leaf along the smallest children, then
        // put `last` there and sift it up (fewer comparisons than a classic sift-down).
        let mut pos = 0;
        loop {
            let first = ARITY * pos + 1;
            if first >= n {
                break;
            }
            let child = self.min_child(first);
            self.data[pos] = self.data[child];
            pos = child;
        }
        self.sift_up(pos, last);
    }

    fn into_vec(self) -> Vec<HeapEntry> {
        self.data
    }
}

/// Priority `g + trunc(eps * h)`, saturating at `u64::MAX`. States with an
/// infinite `h` never enter OPEN, so a saturated key only means "very large".
#[allow(
    clippy::cast_precision_loss,
    clippy::cast_possible_truncation,
    clippy::cast_sign_loss
)]
#[inline]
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

struct Search<'c, N, I, FN, FH, FS> {
    successors: FN,
    heuristic: FH,
    success: FS,
    config: &'c AraConfig,
    /// Indexed by slot.
    hot: Vec<Hot>,
    /// Indexed by id.
    back: Vec<Back>,
    nodes: Vec<N>,
    index: I,
    /// Reused successor buffer.
    buf: Vec<(N, u64)>,
    /// Slots of the successors in `buf`.
    slots: Vec<u32>,
    open: OpenHeap,
    /// Slots.
    incons: Vec<u32>,
    eps: f64,
    /// Current round number, starting at 1, renumbered to 1 when it would overflow.
    round: u16,
    /// Slot of the state satisfying `success` with the smallest `g` (`NO_ID` if none
    /// yet).
    best_goal: u32,
    started: Instant,
    /// The time limit (none when unlimited or searching until the first solution), on
    /// `clock`.
    limit: Option<Duration>,
    clock: Stopwatch,
    stats: AraStats,
}

impl<'c, N, I, FN, FH, FS> Search<'c, N, I, FN, FH, FS>
where
    N: Clone,
    I: StateIndex<N>,
    FN: FnMut(&N, &mut Vec<(N, u64)>),
    FH: FnMut(&N) -> u64,
    FS: FnMut(&N) -> bool,
{
    fn new(
        start: &N,
        index: I,
        successors: FN,
        heuristic: FH,
        success: FS,
        config: &'c AraConfig,
    ) -> Self {
        let started = Instant::now();
        let limit = if config.search_until_first_solution {
            None
        } else {
            config.time_limit
        };
        let mut search = Self {
            successors,
            heuristic,
            success,
            config,
            hot: Vec::new(),
            back: Vec::new(),
            nodes: Vec::new(),
            index,
            buf: Vec::new(),
            slots: Vec::new(),
            open: OpenHeap::default(),
            incons: Vec::new(),
            eps: config.initial_eps,
            round: 1,
            best_goal: NO_ID,
            started,
            limit,
            clock: Stopwatch::start(config.clock),
            stats: AraStats::default(),
        };
        let s = search.slot(start);
        search.create(s, start);
        search.hot[s as usize].g = 0;
        if search.hot[s as usize].flags & IS_GOAL != 0 {
            search.best_goal = s;
        }
        search.push_open(s);
        search
    }

    /// Slot of `node` (its state may not exist yet).
    #[inline(always)]
    fn slot(&mut self, node: &N) -> u32 {
        let slot = self.index.slot(node);
        if slot as usize >= self.hot.len() {
            self.grow(slot);
        }
        slot
    }

    /// Makes room in `hot` for `slot` and the slots the index handed out.
    #[cold]
    #[inline(never)]
    fn grow(&mut self, slot: u32) {
        let n = self.index.slot_count().max(slot as usize + 1);
        self.hot.resize(n, Hot::EMPTY);
    }

    /// Creates the state of `node` at its (empty) slot, evaluating `heuristic` and
    /// `success` on it.
    #[inline(never)]
    fn create(&mut self, slot: u32, node: &N) {
        let id = u32::try_from(self.nodes.len())
            .ok()
            .filter(|&id| id != NO_ID)
            .expect("ARA*: too many states for u32 ids");
        let h = (self.heuristic)(node);
        let is_goal = (self.success)(node);
        self.hot[slot as usize] = Hot {
            g: u64::MAX,
            h,
            id,
            closed_round: 0,
            flags: if is_goal { IS_GOAL } else { 0 },
        };
        self.back.push(Back {
            cost: 0,
            parent: NO_ID,
        });
        self.nodes.push(node.clone());
    }

    /// Inserts (or re-keys) `idx` in OPEN. States with an infinite heuristic
    /// are never put in OPEN, so they are never expanded.
    #[inline]
    fn push_open(&mut self, slot: u32) {
        let st = &mut self.hot[slot as usize];
        if st.h == u64::MAX {
            return;
        }
        st.flags |= IN_OPEN;
        self.open
            .push(HeapEntry::new(key(st.g, st.h, self.eps), st.g, st, slot));
    }

    fn out_of_time(&self) -> bool {
        self.limit.is_some_and(|t| self.clock.elapsed() >= t)
    }

    /// Smallest valid OPEN entry, discarding stale ones.
    #[inline]
    fn peek_open(&mut self) -> Option<HeapEntry> {
        while let Some(top) = self.open.peek() {
            let st = &self.hot[top.slot as usize];
            if st.flags & IN_OPEN != 0 && st.g == top.g() {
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
            if self.best_goal != NO_ID && self.hot[self.best_goal as usize].g <= top.key {
                return RoundEnd::Completed;
            }
            if self
                .config
                .max_expansions
                .is_some_and(|m| self.stats.expansions >= m)
            {
                return RoundEnd::OutOfBudget;
            }
            if self.stats.expansions.is_multiple_of(TIME_CHECK_INTERVAL) && self.out_of_time() {
                return RoundEnd::OutOfBudget;
            }
            self.open.pop();
            // The next top is often still the top after this expansion: fetch its data
            // while expanding.
            if let Some(next) = self.open.peek() {
                prefetch(&self.hot[next.slot as usize]);
                prefetch(&self.nodes[next.idx as usize]);
            }
            self.expand(top.slot, top.idx);
        }
    }

    /// Expands the state of id `s_id` at slot `s`.
    fn expand(&mut self, s: u32, s_id: u32) {
        self.stats.expansions += 1;
        let st = &mut self.hot[s as usize];
        st.flags &= !IN_OPEN;
        st.closed_round = self.round;
        let v = st.g;
        let mut buf = std::mem::take(&mut self.buf);
        let mut slots = std::mem::take(&mut self.slots);
        buf.clear();
        slots.clear();
        (self.successors)(&self.nodes[s_id as usize], &mut buf);
        // First all the slots, fetching their data (the misses overlap), then the
        // updates, creating new states in successor order.
        for (node, _) in &buf {
            let t = self.slot(node);
            prefetch(&self.hot[t as usize]);
            slots.push(t);
        }
        for (&t, (node, cost)) in slots.iter().zip(&buf) {
            if self.hot[t as usize].id == NO_ID {
                self.create(t, node);
            }
            let new_g = v.saturating_add(*cost);
            let tt = &mut self.hot[t as usize];
            if tt.g <= new_g {
                continue;
            }
            if tt.flags & IS_GOAL != 0
                && (self.best_goal == NO_ID || new_g < self.hot[self.best_goal as usize].g)
            {
                self.best_goal = t;
            }
            let tt = &mut self.hot[t as usize];
            tt.g = new_g;
            self.back[tt.id as usize] = Back {
                cost: *cost,
                parent: s_id,
            };
            if tt.closed_round == self.round {
                if tt.flags & IN_INCONS == 0 {
                    tt.flags |= IN_INCONS;
                    self.incons.push(t);
                }
            } else {
                self.push_open(t);
            }
        }
        self.buf = buf;
        self.slots = slots;
    }

    /// Starts a new round at the current `eps`: OPEN := OPEN ∪ INCONS with
    /// keys recomputed, INCONS emptied, closed flags cleared.
    fn start_round(&mut self) {
        if self.round == u16::MAX {
            // Renumber: no state is closed in the new round.
            for st in &mut self.hot {
                st.closed_round = 0;
            }
            self.round = 1;
        } else {
            self.round += 1;
        }
        let old = std::mem::take(&mut self.open).into_vec();
        let mut entries = Vec::with_capacity(old.len() + self.incons.len());
        for (i, &e) in old.iter().enumerate() {
            if let Some(ahead) = old.get(i + 16) {
                prefetch(&self.hot[ahead.slot as usize]);
            }
            let st = &self.hot[e.slot as usize];
            // Valid entries are unique per state (a state's g strictly
            // decreases with every push within a round).
            if st.flags & IN_OPEN != 0 && st.g == e.g() {
                entries.push(HeapEntry::new(key(st.g, st.h, self.eps), st.g, st, e.slot));
            }
        }
        for slot in std::mem::take(&mut self.incons) {
            let st = &mut self.hot[slot as usize];
            // An INCONS state is closed, hence not in OPEN: no duplicate.
            st.flags = (st.flags & !IN_INCONS) | IN_OPEN;
            entries.push(HeapEntry::new(key(st.g, st.h, self.eps), st.g, st, slot));
        }
        self.open = OpenHeap::from_vec(entries);
    }

    /// Path from the start to the state at slot `goal` through the back-pointers, and
    /// its cost.
    fn extract(&self, goal: u32) -> (Vec<N>, u64) {
        let mut idxs = Vec::new();
        let mut cost = 0u64;
        let mut cur = self.hot[goal as usize].id;
        while cur != NO_ID {
            assert!(
                idxs.len() <= self.nodes.len(),
                "cycle in ARA* back-pointers"
            );
            idxs.push(cur);
            let b = self.back[cur as usize];
            cost = cost.saturating_add(b.cost);
            cur = b.parent;
        }
        let path = idxs
            .iter()
            .rev()
            .map(|&i| self.nodes[i as usize].clone())
            .collect();
        (path, cost)
    }

    /// Updates `best` with the current best goal if that is at least as good.
    fn update_best(&self, best: &mut Option<AraSolution<N>>, eps_bound: Option<f64>) {
        if self.best_goal == NO_ID {
            return;
        }
        // The back-pointer path costs at most g(goal); it may cost less when
        // states on it improved after their expansion.
        let g = self.hot[self.best_goal as usize].g;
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
                    if self.best_goal == NO_ID {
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

    #[test]
    fn the_thread_cpu_clock_counts_this_threads_work() {
        let w = Stopwatch::start(Clock::ThreadCpu);
        let wall = Instant::now();
        let mut x = 0u64;
        // Spin until the clock has seen 5 ms of this thread's CPU time (on a loaded
        // machine that takes longer in wall time; 30 s is a safety stop, not a timing).
        while w.elapsed() < Duration::from_millis(5) && wall.elapsed() < Duration::from_secs(30) {
            x = x.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
        }
        std::hint::black_box(x);
        if cfg!(unix) {
            assert!(thread_cpu_time().is_some());
        }
        assert!(w.elapsed() >= Duration::from_millis(5));
        // A sleeping thread uses no CPU: its CPU clock stands still while the wall clock
        // runs.
        let c = Stopwatch::start(Clock::ThreadCpu);
        std::thread::sleep(Duration::from_millis(30));
        if cfg!(unix) {
            assert!(c.elapsed() < Duration::from_millis(25), "{:?}", c.elapsed());
        }
    }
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
