//! The ARA* footstep-planner baseline of the paper's Table I: a re-implementation of the
//! ROS `footstep_planner` (Hornung et al., SBPL ARA*) on a footstep lattice, adapted to our
//! robot model (spec `ara-star-footstep-planner.md`, §1–§7).
//!
//! # Model
//! * **State** = the foot just placed (the next support foot): cell `(i, j)` of side
//!   `cell_size`, angle bin `k ∈ [0, N)`, side. Its *continuous pose* is the cell centre
//!   `((i + ½)·cell, (j + ½)·cell)` with heading `k·2π/N`; feasibility and collisions are
//!   always evaluated on these continuous poses. Two special states: the **start** (the
//!   given support foot, not snapped to the lattice) and the **goal** (the target foot on
//!   the exact target pose).
//! * **Footstep sets** ([`FootstepSet`]): the ROS sets A (`footsteps_asimo.yaml`) and B
//!   (`footsteps_nao.yaml`), rescaled to our ellipsoid by the §7 rule (A′, B′).
//! * **Successors** (forward search, the start's swing foot moves first): (1) the goal has
//!   none; (2) if the swing foot is the target foot and the target pose is one feasible step
//!   away (our ellipsoid, continuous poses), the goal is the **only** successor (spec §3.3);
//!   (3) otherwise every set step, through per-(side, bin) offset tables (spec §2), minus
//!   those whose foot collides (exact rectangle–circle test).
//! * **Rounding** — see [`FootstepSet`]: each set step is replaced, per (side, support bin),
//!   by the *nearest feasible* lattice offset, so every lattice edge is feasible between the
//!   continuous poses of its two states, by construction.
//! * **Cost** (spec §3, integer mm): `trunc(1000·‖Δcell‖·cell) + trunc(1000·step_cost)`;
//!   [`CostModel::Steps`] optionally makes the step count primary.
//! * **Heuristic** (spec §4): [`Heuristic::PathCost`] (16-connected 2D Dijkstra over a grid
//!   around the scene, obstacles inflated by half the foot width) or
//!   [`Heuristic::EuclStepCost`]. Both return "unreachable" outside the grid (bounding box of
//!   start, target and the obstacles reaching into it, [`crate::scene::planning_bounds`],
//!   plus [`AraPlannerConfig::margin`]), which bounds the search.
//! * **Search**: [`crate::search::ara`] (SBPL's ARAPlanner), initial ε 8, step 0.2, 10 s
//!   wall-clock limit *including* the heuristic's Dijkstra (spec §7).
//! * **Angle bins**: the ROS values by default (A 64, B 128; [`AraPlannerConfig::angle_bins`]
//!   overrides). 72 bins would make 20° exact, but a 20° lattice turn is feasible only when
//!   the translation rounds to exactly zero error (headings that are multiples of 90°), so
//!   the usable turn per step is 15° with 72 bins against 16.875° with 64 (and 19.7° /
//!   16.9° with 128): 72 buys nothing on this lattice. The last step (goal connection) is
//!   continuous anyway.
//! * **Start and goal** are *not* snapped: the start is the given support foot (its
//!   successors are snapped from its continuous pose with the same nearest-feasible rule),
//!   the goal is the target foot on its exact pose, connected from any state of the other
//!   side that has it within one feasible step (our ellipsoid, spec §7). The swing foot of
//!   the start moves first (forward search; the spec's backward search is not implemented).
//!
//! Every plan returned passes [`check_plan`]: each consecutive pair of footsteps is a
//! feasible displacement (ellipsoid norm ≤ 1 + 1e-9 via
//! [`crate::env::sim::displacement_between`]) and no footstep collides.

use crate::env::sim::{displacement_between, mirror, place_foot};
use crate::error::{Error, Result};
use crate::geom::{
    foot_collides_trig, wrap_angle, Circle, CollisionModel, ConvexPolygon, Foot, Pose2, Real,
};
use crate::robot::{RobotConfig, StepGeometry};
use crate::search::ara::{ara_star_indexed, AraConfig, StateIndex};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::time::{Duration, Instant};

/// Relative slack of the continuous feasibility check of output plans.
pub const FEASIBILITY_TOL: Real = 1e-9;

/// Largest heuristic grid accepted (cells); a larger scene is an input error.
const MAX_GRID_CELLS: i64 = 40_000_000;

/// Set A, `footsteps_asimo.yaml`: ROS `(x, y, θ)` of the swing foot in a RIGHT support
/// foot's frame (y includes the source separation 0.14 m).
const SET_A_ROS: [[Real; 3]; 14] = [
    [0.00, 0.14, 0.0],
    [0.22, 0.14, 0.0],
    [0.00, 0.26, 0.0],
    [-0.08, 0.12, 0.70],
    [0.12, 0.22, 0.30],
    [0.15, 0.11, -0.40],
    [0.08, 0.22, 0.0],
    [-0.04, 0.22, 0.30],
    [-0.10, 0.14, 0.0],
    [0.00, 0.12, 0.0],
    [0.15, 0.14, 0.0],
    [0.12, 0.12, 0.0],
    [0.12, 0.18, 0.0],
    [0.06, 0.14, -0.25],
];

/// Set B, `footsteps_nao.yaml` (source separation 0.095 m).
const SET_B_ROS: [[Real; 3]; 12] = [
    [0.00, 0.16, 0.0],
    [0.08, 0.09, 0.0],
    [-0.04, 0.09, 0.0],
    [0.00, 0.12, 0.0],
    [0.05, 0.14, 0.0],
    [0.01, 0.13, -0.50],
    [0.015, 0.10, 0.50],
    [0.04, 0.12, 0.30],
    [-0.03, 0.12, 0.50],
    [0.06, 0.12, 0.0],
    [0.04, 0.10, 0.0],
    [-0.02, 0.12, 0.0],
];

/// The two footstep sets of the paper's ARA* baseline, adapted to our robot (spec §7).
///
/// [`FootstepSet::steps`] gives the adapted set (A′ or B′) as **real** displacements
/// `(dx, dy, dθ)` for a right support foot (relative to the neutral pose, as
/// [`crate::env::sim::place_foot`]); a left support foot uses the mirror `(dx, −dy, −dθ)`.
///
/// **Adaptation** ([`adapt_step_set`], §7): `dy = y − separation_src`; each axis is scaled
/// so that the set's extremes hit our limits (x sign-aware: forward and backward separately;
/// lateral by the largest `|dy|`; rotation by the largest `|θ|`); a step whose ellipsoid
/// norm still exceeds 1 is scaled radially onto the ellipsoid.
///
/// **Lattice rounding.** Landing poses are snapped to the lattice (cell centres, angle
/// bins), which moves a step by up to ½ cell per axis and ½ bin, and the adapted steps lie
/// *on* the ellipsoid's boundary, so plain rounding leaves many of them infeasible. The
/// spec proposes re-checking after rounding and shrinking toward zero while outside. We do
/// better: for every (support side, support bin) and set step we evaluate the 27 lattice
/// poses around the nominal landing pose (rounded cell ±1 in x and y, rounded bin ±1) and
/// keep the **feasible one closest to the nominal step** in the ellipsoid-normalised metric
/// (shrinking radially toward zero only if none of the 27 is feasible, which does not
/// happen for A′/B′). Shrinking toward zero systematically loses reach (the steps are on
/// the boundary); the nearest feasible pose keeps each step's intent and length as much as
/// the lattice allows, may round *outward* on an axis with slack, and is feasible by
/// construction on the continuous poses. Steps that snap to the same offset are merged.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
pub enum FootstepSet {
    /// A′ from `footsteps_asimo.yaml` (14 steps): 64 angle bins, step cost 0.1 in ROS.
    #[default]
    A,
    /// B′ from `footsteps_nao.yaml` (12 steps): 128 angle bins, step cost 0.01 in ROS.
    B,
}

impl FootstepSet {
    /// The original ROS table `(x, y, θ)` (right support, y includes the separation).
    #[must_use]
    pub fn ros_table(self) -> &'static [[Real; 3]] {
        match self {
            FootstepSet::A => &SET_A_ROS,
            FootstepSet::B => &SET_B_ROS,
        }
    }

    /// The source robot's foot separation (A: 0.14 m, B: 0.095 m).
    #[must_use]
    pub fn source_separation(self) -> Real {
        match self {
            FootstepSet::A => 0.14,
            FootstepSet::B => 0.095,
        }
    }

    /// ROS `num_angle_bins` of the set's config (A: 64, B: 128).
    #[must_use]
    pub fn default_angle_bins(self) -> u32 {
        match self {
            FootstepSet::A => 64,
            FootstepSet::B => 128,
        }
    }

    /// ROS `step_cost` of the set's config (A: 0.1, B: 0.01).
    #[must_use]
    pub fn default_step_cost(self) -> Real {
        match self {
            FootstepSet::A => 0.1,
            FootstepSet::B => 0.01,
        }
    }

    /// The adapted set (A′ / B′) as real displacements `(dx, dy, dθ)` for a right support
    /// foot, all inside `robot`'s ellipsoid.
    #[must_use]
    pub fn steps(self, robot: &RobotConfig) -> Vec<[Real; 3]> {
        adapt_step_set(self.ros_table(), self.source_separation(), robot)
    }

    /// The adapted set in the ROS convention `(x, spacing + dy, θ)`, as listed in spec §7.
    #[must_use]
    pub fn ros_steps(self, robot: &RobotConfig) -> Vec<[Real; 3]> {
        self.steps(robot)
            .into_iter()
            .map(|d| [d[0], robot.feet_spacing + d[1], d[2]])
            .collect()
    }
}

/// The §7 scaling rule: maps a ROS footstep table (right support, `y` including
/// `separation`) onto `robot`'s ellipsoid, returning real displacements `(dx, dy, dθ)`.
///
/// Extremes are taken from the table itself: largest forward x, largest backward |x|,
/// largest `|y − separation|`, largest `|θ|`; an axis whose extreme is zero is left at 0.
#[must_use]
pub fn adapt_step_set(
    table: &[[Real; 3]],
    separation: Real,
    robot: &RobotConfig,
) -> Vec<[Real; 3]> {
    if !robot.step_set.is_default() {
        return adapt_step_set_general(table, separation, robot);
    }
    let fold = |f: &dyn Fn(&[Real; 3]) -> Real| table.iter().map(f).fold(0.0, Real::max);
    let fwd = fold(&|s| s[0].max(0.0));
    let bwd = fold(&|s| (-s[0]).max(0.0));
    let lat = fold(&|s| (s[1] - separation).abs());
    let rot = fold(&|s| s[2].abs());
    let ratio = |limit: Real, src: Real| if src > 0.0 { limit / src } else { 0.0 };
    table
        .iter()
        .map(|s| {
            let dx = if s[0] >= 0.0 {
                s[0] * ratio(robot.max_forward, fwd)
            } else {
                s[0] * ratio(robot.max_backward, bwd)
            };
            let d = [
                dx,
                (s[1] - separation) * ratio(robot.max_lateral, lat),
                s[2] * ratio(robot.max_rotation(), rot),
            ];
            let n = robot.ellipsoid_norm(d);
            if n > 1.0 {
                [d[0] / n, d[1] / n, d[2] / n]
            } else {
                d
            }
        })
        .collect()
}

/// The §7 rule for a step set other than the paper's ellipsoid
/// ([`crate::stepset::StepSet`]): every half-axis is scaled on its own, so that the
/// table's extremes hit the set's bounds in the canonical frame — forward / backward,
/// outward (`dy > 0`) / inward, toe-out (`dθ > 0`) / toe-in (a half-axis the table does
/// not use stays unused) —, then a step outside the set is scaled radially onto its
/// boundary (divided by its gauge). Steps that would put a foot on the other are left to
/// the lattice rounding, which keeps only feasible poses (self-collision included).
fn adapt_step_set_general(
    table: &[[Real; 3]],
    separation: Real,
    robot: &RobotConfig,
) -> Vec<[Real; 3]> {
    let g = robot.step_geometry();
    let (lo, hi) = g.bounds();
    let src = |s: &[Real; 3]| [s[0], s[1] - separation, s[2]];
    let fold = |f: &dyn Fn([Real; 3]) -> Real| table.iter().map(|s| f(src(s))).fold(0.0, Real::max);
    let pos: [Real; 3] = [fold(&|d| d[0]), fold(&|d| d[1]), fold(&|d| d[2])];
    let neg: [Real; 3] = [fold(&|d| -d[0]), fold(&|d| -d[1]), fold(&|d| -d[2])];
    let ratio = |limit: Real, src: Real| if src > 0.0 { limit / src } else { 0.0 };
    table
        .iter()
        .map(|s| {
            let d0 = src(s);
            let d: [Real; 3] = std::array::from_fn(|k| {
                if d0[k] >= 0.0 {
                    d0[k] * ratio(hi[k], pos[k])
                } else {
                    d0[k] * ratio(-lo[k], neg[k])
                }
            });
            let n = g.gauge(d);
            if n > 1.0 {
                d.map(|v| v / n)
            } else {
                d
            }
        })
        .collect()
}

/// The heuristic (spec §4), in mm, inflated by ARA*'s ε.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
pub enum Heuristic {
    /// ROS `PathCostHeuristic` (shipped default): `d + d/w_max·step_cost` with `d` the
    /// 16-connected 2D Dijkstra distance from the state's cell to the target foot's cell
    /// (costs `trunc(1000·cell·{1, 1.414, 2.236})`), over cells whose centre is farther than
    /// half the foot width from every obstacle (a foot centred closer collides whatever its
    /// heading), knight moves needing both crossed cells free. Without obstacles the same
    /// distance is computed in closed form (no Dijkstra run; equal by test).
    #[default]
    PathCost,
    /// ROS `EuclStepCost`: the same with the Euclidean distance between cell centres
    /// (ignores obstacles).
    EuclStepCost,
    /// Not in ROS: [`Heuristic::PathCost`] made aware of the goal *step*, to remove the
    /// plateau around the target that dominates the time to a first solution. (1) States
    /// whose next step moves the target foot measure their distance to the *pre-goal*
    /// support cell (the pose from which a zero step lands on the target) instead of the
    /// target itself; (2) the result is maxed with a turning bound,
    /// `ceil(|Δθ| / max_rotation) · (1000·(spacing − max_lateral) + step cost)`, where Δθ is
    /// the state's heading error to the target (each step turns at most `max_rotation` and
    /// moves at least `spacing − max_lateral`). Same lattice and costs, so the same optimum.
    PathCostHeading,
}

/// What a step costs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
pub enum CostModel {
    /// ROS (default, the baseline as published): `trunc(1000·distance) +
    /// trunc(1000·step_cost)` mm, the distance from the support foot to the new foot
    /// (so each step also pays ≈ the 0.15 m spacing).
    #[default]
    Ros,
    /// Step count first: each step costs [`STEP_WEIGHT_MM`] plus its ROS distance term (the
    /// distance only breaks ties between plans with equally many steps); the heuristic adds
    /// `STEP_WEIGHT_MM · floor(d / w_max)`, a lower bound on the steps left. Matches the
    /// paper's metric (number of steps) rather than the ROS cost.
    Steps,
}

/// Cost of one step under [`CostModel::Steps`], mm (100 m: more than any distance).
pub const STEP_WEIGHT_MM: u64 = 100_000;

/// Planner settings. `Default`: set A, cell 0.01 m, the set's bins (64) and step cost
/// (0.1), ROS cost, PathCost heuristic, ε 8 → 1 by 0.2, 10 s, margin 1.5 m.
#[derive(Debug, Clone, PartialEq)]
pub struct AraPlannerConfig {
    /// Footstep set (A′ or B′).
    pub set: FootstepSet,
    /// Lattice cell size, m (ROS: 0.01). In `[0.001, 0.5]`.
    pub cell_size: Real,
    /// Angle bins `N`; `None`: the set's ROS value (A 64, B 128). In `[8, 4096]`.
    pub angle_bins: Option<u32>,
    /// ROS `step_cost`, m; `None`: the set's value (A 0.1, B 0.01).
    pub step_cost: Option<Real>,
    /// How a step is costed.
    pub cost_model: CostModel,
    /// The heuristic.
    pub heuristic: Heuristic,
    /// Margin around the bounding box of start, target and obstacles that bounds the
    /// heuristic grid and hence the search, m (1.5).
    pub margin: Real,
    /// ARA* settings. Its `time_limit` covers the whole call (heuristic set-up included).
    pub ara: AraConfig,
}

impl Default for AraPlannerConfig {
    fn default() -> Self {
        Self {
            set: FootstepSet::A,
            cell_size: 0.01,
            angle_bins: None,
            step_cost: None,
            cost_model: CostModel::Ros,
            heuristic: Heuristic::PathCost,
            margin: 1.5,
            ara: AraConfig {
                initial_eps: 8.0,
                eps_step: 0.2,
                final_eps: 1.0,
                time_limit: Some(Duration::from_secs(10)),
                max_expansions: None,
                search_until_first_solution: false,
                clock: super::ara::Clock::Wall,
            },
        }
    }
}

impl AraPlannerConfig {
    /// The angle bins in use.
    #[must_use]
    pub fn bins(&self) -> u32 {
        self.angle_bins
            .unwrap_or_else(|| self.set.default_angle_bins())
    }

    /// The step cost in use, m.
    #[must_use]
    pub fn step_cost_m(&self) -> Real {
        self.step_cost
            .unwrap_or_else(|| self.set.default_step_cost())
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] naming the first bad field.
    pub fn validate(&self) -> Result<()> {
        if !(self.cell_size.is_finite() && (0.001..=0.5).contains(&self.cell_size)) {
            return Err(Error::config(
                "ara.cell_size",
                format!("must be in [0.001, 0.5], got {}", self.cell_size),
            ));
        }
        let n = self.bins();
        if !(8..=4096).contains(&n) {
            return Err(Error::config(
                "ara.angle_bins",
                format!("must be in [8, 4096], got {n}"),
            ));
        }
        let sc = self.step_cost_m();
        if !(sc.is_finite() && sc >= 0.0) {
            return Err(Error::config(
                "ara.step_cost",
                format!("must be finite and >= 0, got {sc}"),
            ));
        }
        if !(self.margin.is_finite() && self.margin >= 0.0) {
            return Err(Error::config(
                "ara.margin",
                format!("must be finite and >= 0, got {}", self.margin),
            ));
        }
        self.ara.validate().map_err(|e| Error::config("ara.ara", e))
    }
}

/// One completed ARA* round with a solution.
#[derive(Debug, Clone, PartialEq)]
pub struct AraImprovement {
    /// The round's ε (the solution's bound).
    pub eps: f64,
    /// Best cost known at the end of the round.
    pub cost: u64,
    /// Its number of steps.
    pub steps: usize,
    /// Time since [`plan_ara`] was called (heuristic set-up included).
    pub elapsed: Duration,
}

/// A footstep plan.
#[derive(Debug, Clone, PartialEq)]
pub struct AraPlan {
    /// First: the start support foot (as given); last: the target foot on the target pose
    /// exactly, or — where that overlaps an obstacle — [`AraPlan::goal_moved`] behind it;
    /// sides alternate. Steps = `footsteps.len() − 1`.
    pub footsteps: Vec<(Foot, Pose2)>,
    /// Plan cost (mm, per [`CostModel`]).
    pub cost: u64,
    /// ε of the last completed round (`cost ≤ ε·optimum` for a consistent heuristic);
    /// `None` if the time/expansion budget ran out in the first round.
    pub eps_bound: Option<f64>,
    /// ARA* expansions.
    pub expansions: usize,
    /// Whole call, heuristic set-up included (wall clock).
    pub elapsed: Duration,
    /// Whole call on the configured clock ([`super::ara::AraConfig::clock`]): the thread's
    /// CPU time for [`super::ara::Clock::ThreadCpu`] (what the time limit counts), else
    /// `elapsed`.
    pub clock_elapsed: Duration,
    /// Heuristic set-up (grid, Dijkstra) and lattice tables, on the configured clock.
    pub setup: Duration,
    /// Every completed round with a solution, in order (first = first solution).
    pub history: Vec<AraImprovement>,
    /// How far the goal foot stands behind the target, m: 0 unless the target itself
    /// overlaps an obstacle ([`ara_goal`]).
    pub goal_moved: Real,
}

impl AraPlan {
    /// Number of steps (`footsteps.len() − 1`).
    #[must_use]
    pub fn steps(&self) -> usize {
        self.footsteps.len().saturating_sub(1)
    }
}

/// Checks a footstep sequence on continuous poses: sides alternate, every consecutive pair
/// is a feasible displacement (ellipsoid norm ≤ 1 + [`FEASIBILITY_TOL`]) and no foot
/// collides with an obstacle (exact test).
///
/// # Errors
/// A description of the first violation.
pub fn check_plan(
    footsteps: &[(Foot, Pose2)],
    obstacles: &[Circle],
    robot: &RobotConfig,
) -> std::result::Result<(), String> {
    let fs: Vec<crate::planner::Footstep> = footsteps
        .iter()
        .map(|&(foot, pose)| crate::planner::Footstep { foot, pose })
        .collect();
    match crate::planner::check_plan(robot, &fs, obstacles)
        .into_iter()
        .next()
    {
        Some(problem) => Err(problem),
        None => Ok(()),
    }
}

// ---------------------------------------------------------------------------------------
// Lattice

/// Node kinds (`Node::kind`): sides of lattice states, then the two special states.
const RIGHT: u8 = 0;
const LEFT: u8 = 1;
const START: u8 = 2;
const GOAL: u8 = 3;

/// A search state. Lattice states: `kind` = side; START / GOAL ignore the other fields.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
struct Node {
    i: i32,
    j: i32,
    k: u16,
    kind: u8,
}

impl Node {
    const START: Node = Node {
        i: 0,
        j: 0,
        k: 0,
        kind: START,
    };
    const GOAL: Node = Node {
        i: 0,
        j: 0,
        k: 0,
        kind: GOAL,
    };
}

fn side_code(f: Foot) -> u8 {
    match f {
        Foot::Right => RIGHT,
        Foot::Left => LEFT,
    }
}

fn code_side(c: u8) -> Foot {
    if c == RIGHT {
        Foot::Right
    } else {
        Foot::Left
    }
}

/// A precomputed lattice successor: offsets from the support state, and the edge cost.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Offset {
    di: i32,
    dj: i32,
    dk: i32,
    cost: u64,
}

/// Lattice geometry and the per-(side, bin) successor tables.
struct Lattice {
    cell: Real,
    bins: i64,
    dtheta: Real,
    /// `(sin, cos)` of each bin's heading.
    trig: Vec<(Real, Real)>,
    /// Index `side · bins + k`.
    table: Vec<Vec<Offset>>,
    /// The adapted set (real displacements, right support).
    steps: Vec<[Real; 3]>,
    /// Per-step cost constant (mm).
    step_mm: u64,
    /// The robot's step set (feasibility of every lattice edge, self-collision included).
    geometry: StepGeometry,
}

impl Lattice {
    fn new(robot: &RobotConfig, config: &AraPlannerConfig) -> Self {
        let cell = config.cell_size;
        let bins = i64::from(config.bins());
        let dtheta = 2.0 * PI / bins as Real;
        let steps = config.set.steps(robot);
        let step_mm = match config.cost_model {
            CostModel::Ros => (1000.0 * config.step_cost_m()) as u64,
            CostModel::Steps => STEP_WEIGHT_MM,
        };
        let trig = (0..bins).map(|k| (k as Real * dtheta).sin_cos()).collect();
        let mut lat = Self {
            cell,
            bins,
            dtheta,
            trig,
            table: Vec::new(),
            steps,
            step_mm,
            geometry: robot.step_geometry(),
        };
        let mut table = Vec::with_capacity(2 * lat.bins as usize);
        for side in [Foot::Right, Foot::Left] {
            for k in 0..lat.bins {
                let support = lat.pose(0, 0, k);
                let mut offs: Vec<Offset> = Vec::with_capacity(lat.steps.len());
                for &d in &lat.steps {
                    let (i, j, kk) = lat.snap(robot, support, side, d);
                    let (di, dj, dk) = (i as i32, j as i32, (kk - k) as i32);
                    if !offs.iter().any(|o| (o.di, o.dj, o.dk) == (di, dj, dk)) {
                        let dist = (f64::from(di).hypot(f64::from(dj)) * cell * 1000.0) as u64;
                        offs.push(Offset {
                            di,
                            dj,
                            dk,
                            cost: dist + lat.step_mm,
                        });
                    }
                }
                table.push(offs);
            }
        }
        lat.table = table;
        lat
    }

    /// Continuous pose of cell `(i, j)`, bin `k` (any integer, taken mod N).
    fn pose(&self, i: i64, j: i64, k: i64) -> Pose2 {
        let k = k.rem_euclid(self.bins);
        Pose2::new(
            (i as Real + 0.5) * self.cell,
            (j as Real + 0.5) * self.cell,
            wrap_angle(k as Real * self.dtheta),
        )
    }

    fn node_pose(&self, n: Node) -> Pose2 {
        self.pose(i64::from(n.i), i64::from(n.j), i64::from(n.k))
    }

    /// Cost of a step of length `dist` m.
    fn cost(&self, dist: Real) -> u64 {
        (dist * 1000.0) as u64 + self.step_mm
    }

    /// The nearest feasible lattice pose `(i, j, k)` (k not reduced mod N) to the landing
    /// pose of step `d` (right-support real displacement, mirrored for a left support)
    /// from the continuous `support` pose; see [`FootstepSet`]. Always succeeds: the
    /// neutral pose itself rounds to a feasible pose.
    fn snap(
        &self,
        robot: &RobotConfig,
        support: Pose2,
        side: Foot,
        d: [Real; 3],
    ) -> (i64, i64, i64) {
        let sg = side.sigma();
        let mut scale = 1.0;
        loop {
            let want = [scale * d[0], scale * sg * d[1], scale * sg * d[2]];
            if let Some(c) = self.snap_exact(robot, support, side, want) {
                return c;
            }
            // No feasible pose around the nominal one: shrink toward zero (spec §7).
            scale -= 0.1;
            assert!(
                scale > -0.05,
                "no feasible lattice pose near the neutral pose"
            );
            scale = scale.max(0.0);
        }
    }

    fn snap_exact(
        &self,
        robot: &RobotConfig,
        support: Pose2,
        side: Foot,
        want: [Real; 3],
    ) -> Option<(i64, i64, i64)> {
        let (s, c) = support.theta.sin_cos();
        let nominal = place_foot(robot, support, s, c, side, want);
        let ui = (nominal.x / self.cell - 0.5).round() as i64;
        let uj = (nominal.y / self.cell - 0.5).round() as i64;
        // Bin of the nominal heading, unwrapped relative to the support's heading so that
        // k − k_support is the (small) bin difference.
        let ks = (support.theta / self.dtheta).round() as i64;
        let uk = ks + ((support.theta + want[2]) / self.dtheta - ks as Real).round() as i64;
        let (fx, lat, rot) = if self.geometry.is_reference() {
            let fx = if want[0] >= 0.0 {
                robot.max_forward
            } else {
                robot.max_backward
            };
            (fx, robot.max_lateral, robot.max_rotation())
        } else {
            let s = self.geometry.scale();
            (s[0], s[1], s[2])
        };
        let mut best: Option<((i64, i64, i64), Real)> = None;
        for k in uk - 1..=uk + 1 {
            for i in ui - 1..=ui + 1 {
                for j in uj - 1..=uj + 1 {
                    let p = self.pose(i, j, k);
                    let got = displacement_between(robot, support, side, p);
                    if !self.geometry.feasible(mirror(side, got), 0.0) {
                        continue;
                    }
                    let e = [
                        (got[0] - want[0]) / fx,
                        (got[1] - want[1]) / lat,
                        wrap_angle(got[2] - want[2]) / rot,
                    ];
                    let err = e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
                    if best.is_none_or(|(_, b)| err < b) {
                        best = Some(((i, j, k), err));
                    }
                }
            }
        }
        best.map(|(c, _)| c)
    }
}

/// Largest number of `(cell, side, heading group)` entries of a dense [`LatticeIndex`]
/// (64 MB); a larger scene indexes its states by hashing only.
const MAX_DENSE_INDEX_ENTRIES: i64 = 16_000_000;

/// Headings per slot group of [`LatticeIndex`]. A lattice cell is typically reached
/// with a few neighbouring headings only: groups of 8 are about 70 % full.
const HEADING_GROUP: usize = 8;

/// The ARA* state index of the lattice. Over the heuristic grid widened by one step (no
/// state outside it is ever generated, since states off the grid are never expanded),
/// a dense array gives per `(cell, side, heading group)` the first of
/// [`HEADING_GROUP`] consecutive slots, allocated on first use; START, GOAL and (in
/// principle) any other state get single slots through a hash map. Speed and memory
/// only: any index gives the same plans.
struct LatticeIndex {
    /// Cell of the first entry of `groups`.
    i0: i32,
    j0: i32,
    /// Size of the indexed area, cells.
    w: u32,
    h: u32,
    /// Heading groups per (cell, side).
    per_side: usize,
    /// Per `(cell, side, group)`: 1 + its first slot, 0 if none yet.
    groups: Vec<u32>,
    /// Outside the dense area.
    other: std::collections::HashMap<Node, u32>,
    /// Slots handed out.
    next: u32,
}

impl LatticeIndex {
    fn new(i0: i64, j0: i64, w: i64, h: i64, bins: i64) -> Self {
        let per_side = (bins as usize).div_ceil(HEADING_GROUP);
        let dense = w > 0
            && h > 0
            && w.saturating_mul(h).saturating_mul(2 * per_side as i64) <= MAX_DENSE_INDEX_ENTRIES
            && i32::try_from(i0).is_ok()
            && i32::try_from(j0).is_ok()
            && i32::try_from(i0 + w).is_ok()
            && i32::try_from(j0 + h).is_ok();
        let (w, h) = if dense { (w, h) } else { (0, 0) };
        Self {
            i0: i0 as i32,
            j0: j0 as i32,
            w: w as u32,
            h: h as u32,
            per_side,
            groups: vec![0; (w * h) as usize * 2 * per_side],
            other: std::collections::HashMap::new(),
            next: 0,
        }
    }

    fn take(&mut self, n: u32) -> u32 {
        let first = self.next;
        self.next = first
            .checked_add(n)
            .filter(|&e| e < u32::MAX)
            .expect("too many lattice states");
        first
    }
}

impl StateIndex<Node> for LatticeIndex {
    #[inline]
    fn slot(&mut self, n: &Node) -> u32 {
        // Negative offsets wrap to large unsigned values.
        let x = n.i.wrapping_sub(self.i0) as u32;
        let y = n.j.wrapping_sub(self.j0) as u32;
        if n.kind <= LEFT && x < self.w && y < self.h {
            let k = usize::from(n.k);
            let g = ((y as usize * self.w as usize + x as usize) * 2 + usize::from(n.kind))
                * self.per_side
                + k / HEADING_GROUP;
            let mut first = self.groups[g];
            if first == 0 {
                first = self.take(HEADING_GROUP as u32) + 1;
                self.groups[g] = first;
            }
            first - 1 + (k % HEADING_GROUP) as u32
        } else if let Some(&s) = self.other.get(n) {
            s
        } else {
            let s = self.take(1);
            self.other.insert(*n, s);
            s
        }
    }

    #[inline]
    fn slot_count(&self) -> usize {
        self.next as usize
    }
}

// ---------------------------------------------------------------------------------------
// Heuristic

/// Integer 16-connected move costs `trunc(1000·cell·{1, √2, √5})`, at least 1.
fn move_costs(cell: Real) -> [u32; 3] {
    [1000.0, 1414.0, 2236.0].map(|f: Real| ((cell * f) as u32).max(1))
}

/// Closed-form 16-connected grid distance on an obstacle-free unbounded grid (equal to the
/// Dijkstra distance, see tests): the cheapest decomposition of `(dx, dy)` into straight,
/// diagonal and knight moves.
fn free_grid_distance(dx: i64, dy: i64, c: [u32; 3]) -> u64 {
    let (a, b) = (dx.unsigned_abs(), dy.unsigned_abs());
    let (x, y) = (a.max(b), a.min(b));
    let [c1, c2, c3] = c.map(u64::from);
    // {straight, diagonal}: (x − y)·c1 + y·c2 (always possible).
    let mut best = (x - y) * c1 + y * c2;
    if 2 * y <= x {
        // {straight, knight}: y knights, x − 2y straights.
        best = best.min(y * c3 + (x - 2 * y) * c1);
    } else {
        // {knight, diagonal}: x − y knights, 2y − x diagonals.
        best = best.min((x - y) * c3 + (2 * y - x) * c2);
    }
    best
}

/// The 16 moves of the 2D search: `(dx, dy, cost index)`.
const MOVES16: [(i64, i64, usize); 16] = [
    (1, 0, 0),
    (-1, 0, 0),
    (0, 1, 0),
    (0, -1, 0),
    (1, 1, 1),
    (1, -1, 1),
    (-1, 1, 1),
    (-1, -1, 1),
    (2, 1, 2),
    (2, -1, 2),
    (-2, 1, 2),
    (-2, -1, 2),
    (1, 2, 2),
    (1, -2, 2),
    (-1, 2, 2),
    (-1, -2, 2),
];

/// 16-connected Dijkstra (a bucket queue: integer costs ≤ `c[2]`) from `seed` over a
/// `w × h` grid; `blocked` cells are never entered nor left, knight moves also need the two
/// cells they cross free. Unreached cells stay `u32::MAX`.
fn grid_dijkstra(w: i64, h: i64, blocked: &[bool], seed: (i64, i64), c: [u32; 3]) -> Vec<u32> {
    let n = (w * h) as usize;
    let mut dist = vec![u32::MAX; n];
    let idx = |x: i64, y: i64| (y * w + x) as usize;
    let free = |x: i64, y: i64| x >= 0 && y >= 0 && x < w && y < h && !blocked[idx(x, y)];
    if !free(seed.0, seed.1) {
        return dist;
    }
    let nb = c[2] as usize + 1;
    let mut buckets: Vec<Vec<u32>> = vec![Vec::new(); nb];
    dist[idx(seed.0, seed.1)] = 0;
    buckets[0].push(idx(seed.0, seed.1) as u32);
    let mut pending = 1usize;
    let mut d: u32 = 0;
    while pending > 0 {
        let b = d as usize % nb;
        while let Some(u) = buckets[b].pop() {
            pending -= 1;
            let u = u as usize;
            if dist[u] != d {
                continue;
            }
            let (x, y) = ((u as i64) % w, (u as i64) / w);
            for &(dx, dy, ci) in &MOVES16 {
                let (nx, ny) = (x + dx, y + dy);
                if !free(nx, ny) {
                    continue;
                }
                if ci == 2 {
                    // Knight move: the two cells it crosses.
                    let (ax, ay, bx, by) = if dx.abs() == 2 {
                        (x + dx / 2, y, x + dx / 2, y + dy)
                    } else {
                        (x, y + dy / 2, x + dx, y + dy / 2)
                    };
                    if !free(ax, ay) || !free(bx, by) {
                        continue;
                    }
                }
                let nd = d + c[ci];
                let v = idx(nx, ny);
                if nd < dist[v] {
                    dist[v] = nd;
                    buckets[nd as usize % nb].push(v as u32);
                    pending += 1;
                }
            }
        }
        d += 1;
    }
    dist
}

/// A 2D distance field towards one cell.
struct DistanceField {
    target: (i64, i64),
    kind: DistKind,
}

enum DistKind {
    /// Obstacle-free PathCost: closed form.
    Free,
    /// PathCost with obstacles: Dijkstra table (mm).
    Table(Vec<u32>),
    /// EuclStepCost.
    Euclid,
}

/// The largest rotation of a step of the robot's set, either way.
fn max_rotation(robot: &RobotConfig) -> Real {
    let (lo, hi) = robot.step_geometry().bounds();
    hi[2].max(-lo[2])
}

/// The turning lower bound of [`Heuristic::PathCostHeading`].
struct TurnBound {
    target_theta: Real,
    max_rotation: Real,
    min_step_mm: u64,
}

/// The heuristic over the bounded grid.
struct HeuristicGrid {
    x0: i64,
    y0: i64,
    w: i64,
    h: i64,
    moves: [u32; 3],
    cell: Real,
    /// Towards the target foot's cell.
    to_target: DistanceField,
    /// [`Heuristic::PathCostHeading`]: towards the pre-goal support cell, for the states
    /// whose swing foot is the target foot.
    to_pregoal: Option<DistanceField>,
    turn: Option<TurnBound>,
    /// `step_cost / w_max` (ROS) or `1 / w_max` (Steps), per metre.
    per_m: Real,
    model: CostModel,
}

impl HeuristicGrid {
    fn new(
        start: Pose2,
        target: (Foot, Pose2),
        obstacles: &[Circle],
        polygons: &[ConvexPolygon],
        robot: &RobotConfig,
        config: &AraPlannerConfig,
        w_max: Real,
    ) -> Result<Self> {
        let cell = config.cell_size;
        let m = config.margin;
        let (target_side, target_pose) = target;
        // The start, the target and the obstacles reaching into their box grown by the
        // margin (transitively): one far away cannot touch a footstep there, and only
        // grew the grid (a ball 100 m away made it 10 000 × 10 000 cells, refused).
        let (l, h) = crate::scene::planning_bounds(
            start.position(),
            target_pose.position(),
            obstacles,
            polygons,
            m,
        );
        let (lo, hi) = ([l.x, l.y], [h.x, h.y]);
        let to_cell = |v: Real| (v / cell).floor() as i64;
        let (x0, y0) = (to_cell(lo[0] - m), to_cell(lo[1] - m));
        let (w, h) = (to_cell(hi[0] + m) - x0 + 1, to_cell(hi[1] + m) - y0 + 1);
        if w.saturating_mul(h) > MAX_GRID_CELLS {
            return Err(Error::InvalidInput(format!(
                "scene too large for the heuristic grid: {w} x {h} cells"
            )));
        }
        let moves = move_costs(cell);
        let heading = config.heuristic == Heuristic::PathCostHeading;
        // The support pose from which a zero step puts the target foot on the target.
        let pregoal = target_pose.compose(Pose2::new(
            0.0,
            -target_side.other().sigma() * robot.feet_spacing,
            0.0,
        ));
        let mut seeds = vec![(to_cell(target_pose.x), to_cell(target_pose.y))];
        if heading {
            seeds.push((to_cell(pregoal.x), to_cell(pregoal.y)));
        }
        let mut fields: Vec<DistanceField> = match config.heuristic {
            Heuristic::EuclStepCost => seeds
                .iter()
                .map(|&t| DistanceField {
                    target: t,
                    kind: DistKind::Euclid,
                })
                .collect(),
            Heuristic::PathCost | Heuristic::PathCostHeading => {
                // Cells whose centre is within half the foot's smaller side of an obstacle:
                // a foot centred there collides whatever its heading.
                let inflate = 0.5 * robot.foot_length.min(robot.foot_width);
                let mut blocked = vec![false; (w * h) as usize];
                let mut any = false;
                for o in obstacles {
                    let r = o.radius + inflate;
                    let (ax, bx) = (
                        to_cell(o.center.x - r).max(x0),
                        to_cell(o.center.x + r).min(x0 + w - 1),
                    );
                    let (ay, by) = (
                        to_cell(o.center.y - r).max(y0),
                        to_cell(o.center.y + r).min(y0 + h - 1),
                    );
                    for y in ay..=by {
                        for x in ax..=bx {
                            let cx = (x as Real + 0.5) * cell - o.center.x;
                            let cy = (y as Real + 0.5) * cell - o.center.y;
                            if cx * cx + cy * cy < r * r {
                                blocked[((y - y0) * w + (x - x0)) as usize] = true;
                                any = true;
                            }
                        }
                    }
                }
                for o in polygons {
                    let bc = o.bounding_circle();
                    let r = bc.radius + inflate;
                    let (ax, bx) = (
                        to_cell(bc.center.x - r).max(x0),
                        to_cell(bc.center.x + r).min(x0 + w - 1),
                    );
                    let (ay, by) = (
                        to_cell(bc.center.y - r).max(y0),
                        to_cell(bc.center.y + r).min(y0 + h - 1),
                    );
                    for y in ay..=by {
                        for x in ax..=bx {
                            let c = crate::geom::Vec2::new(
                                (x as Real + 0.5) * cell,
                                (y as Real + 0.5) * cell,
                            );
                            if o.signed_distance(c) < inflate {
                                blocked[((y - y0) * w + (x - x0)) as usize] = true;
                                any = true;
                            }
                        }
                    }
                }
                seeds
                    .iter()
                    .map(|&t| {
                        let kind = if any {
                            let (tx, ty) = (t.0 - x0, t.1 - y0);
                            let mut b = blocked.clone();
                            // The target foot is collision-free (checked), but its cell
                            // centre may be up to half a cell closer to an obstacle: keep
                            // the seed free. (The pre-goal cell may be truly blocked; then
                            // its field is empty and those states fall back to the target's.)
                            if tx >= 0 && ty >= 0 && tx < w && ty < h && t == seeds[0] {
                                b[(ty * w + tx) as usize] = false;
                            }
                            DistKind::Table(grid_dijkstra(w, h, &b, (tx, ty), moves))
                        } else {
                            DistKind::Free
                        };
                        DistanceField { target: t, kind }
                    })
                    .collect()
            }
        };
        let to_pregoal = if fields.len() > 1 { fields.pop() } else { None };
        let to_target = fields.pop().expect("one field");
        let per_m = match config.cost_model {
            CostModel::Ros => config.step_cost_m() / w_max,
            CostModel::Steps => 1.0 / w_max,
        };
        let turn = heading.then(|| {
            let step_mm = match config.cost_model {
                CostModel::Ros => (1000.0 * config.step_cost_m()) as u64,
                CostModel::Steps => STEP_WEIGHT_MM,
            };
            TurnBound {
                target_theta: target_pose.theta,
                max_rotation: max_rotation(robot),
                // Consecutive feet are at least `spacing − max inward` apart.
                min_step_mm: (1000.0
                    * (robot.feet_spacing + robot.step_geometry().bounds().0[1]).max(0.0))
                    as u64
                    + step_mm,
            }
        });
        Ok(Self {
            x0,
            y0,
            w,
            h,
            moves,
            cell,
            to_target,
            to_pregoal,
            turn,
            per_m,
            model: config.cost_model,
        })
    }

    /// 2D distance (mm) from cell `(i, j)` to the field's target cell, `None` outside the
    /// grid or unreachable.
    fn distance(&self, field: &DistanceField, i: i64, j: i64) -> Option<u64> {
        let (x, y) = (i - self.x0, j - self.y0);
        if x < 0 || y < 0 || x >= self.w || y >= self.h {
            return None;
        }
        let (dx, dy) = (i - field.target.0, j - field.target.1);
        match &field.kind {
            DistKind::Free => Some(free_grid_distance(dx, dy, self.moves)),
            DistKind::Table(t) => {
                let d = t[(y * self.w + x) as usize];
                (d != u32::MAX).then_some(u64::from(d))
            }
            DistKind::Euclid => Some(((dx as Real).hypot(dy as Real) * self.cell * 1000.0) as u64),
        }
    }

    /// The heuristic of a lattice state (mm); `u64::MAX` if it cannot reach the target.
    /// `swing_is_target`: the state's next step moves the target foot.
    fn value(&self, i: i64, j: i64, theta: Real, swing_is_target: bool) -> u64 {
        let mut d = self.distance(&self.to_target, i, j);
        if swing_is_target {
            if let Some(f) = &self.to_pregoal {
                // Fall back to the target's field where the pre-goal one is empty.
                d = d.map(|dt| self.distance(f, i, j).unwrap_or(dt));
            }
        }
        let Some(d) = d else {
            return u64::MAX;
        };
        let base = match self.model {
            CostModel::Ros => d + (d as Real * self.per_m) as u64,
            CostModel::Steps => {
                d + STEP_WEIGHT_MM * ((d as Real / 1000.0) * self.per_m).floor() as u64
            }
        };
        match &self.turn {
            None => base,
            Some(t) => {
                let a = wrap_angle(theta - t.target_theta).abs();
                let steps = (a / t.max_rotation - 1e-9).ceil().max(0.0) as u64;
                base.max(steps * t.min_step_mm)
            }
        }
    }
}

// ---------------------------------------------------------------------------------------
// Planner

/// ARA*'s goal for a target: the target itself when clear, else the nearest clear pose
/// straight behind it (whole millimetres, up to 1 mm short of the distance tolerance),
/// and how far it moved (m); `None` when none is clear.
#[must_use]
pub fn ara_goal(
    robot: &RobotConfig,
    target: Pose2,
    circles: &[Circle],
    polygons: &[ConvexPolygon],
) -> Option<(Pose2, Real)> {
    (0..=ara_goal_max_mm(robot)).find_map(|mm| {
        let back = f64::from(mm) / 1000.0;
        let p = target.compose(Pose2::new(-back, 0.0, 0.0));
        (!crate::scene::foot_collides_any(robot, p, circles, polygons)).then_some((p, back))
    })
}

/// The farthest [`ara_goal`] looks behind the target, whole mm: 1 mm short of the
/// distance tolerance.
fn ara_goal_max_mm(robot: &RobotConfig) -> i32 {
    (robot.distance_tolerance * 1000.0) as i32 - 1
}

fn collides(
    pose: Pose2,
    sin: Real,
    cos: Real,
    obstacles: &[Circle],
    polygons: &[ConvexPolygon],
    robot: &RobotConfig,
) -> bool {
    let (l, w) = (robot.foot_length, robot.foot_width);
    obstacles
        .iter()
        .any(|o| foot_collides_trig(pose, sin, cos, l, w, o, CollisionModel::Exact))
        || polygons
            .iter()
            .any(|p| p.foot_collides_trig(pose, sin, cos, l, w))
}

/// [`collides`] for the lattice successors, with a bounding-circle pre-test: a foot
/// whose centre is farther than `radius + half diagonal` (plus a margin far above the
/// rounding error) from an obstacle's centre cannot touch it, and the exact test would
/// say so too, so the answers are the same.
struct LatticeCollider<'a> {
    obstacles: &'a [Circle],
    polygons: &'a [ConvexPolygon],
    /// Per polygon, its bounding circle's centre and squared clearance distance.
    poly_clear: Vec<(Real, Real, Real)>,
    /// Per obstacle, the squared distance beyond which the foot is clear.
    clear2: Vec<Real>,
    length: Real,
    width: Real,
}

impl<'a> LatticeCollider<'a> {
    fn new(obstacles: &'a [Circle], polygons: &'a [ConvexPolygon], robot: &RobotConfig) -> Self {
        let half_diag = 0.5 * robot.foot_length.hypot(robot.foot_width);
        let poly_clear = polygons
            .iter()
            .map(|p| {
                let b = p.bounding_circle();
                let r = b.radius + half_diag + 1e-6;
                (b.center.x, b.center.y, r * r)
            })
            .collect();
        let clear2 = obstacles
            .iter()
            .map(|o| {
                let r = o.radius + half_diag + 1e-6;
                r * r
            })
            .collect();
        Self {
            obstacles,
            polygons,
            poly_clear,
            clear2,
            length: robot.foot_length,
            width: robot.foot_width,
        }
    }

    /// Does a foot centred at `(x, y)` with heading `(sin, cos)` collide?
    #[inline]
    fn collides(&self, x: Real, y: Real, sin: Real, cos: Real) -> bool {
        // The exact test only uses the position of the pose and the given sin / cos.
        let pose = Pose2::new(x, y, 0.0);
        self.obstacles.iter().zip(&self.clear2).any(|(o, &c2)| {
            let (dx, dy) = (o.center.x - x, o.center.y - y);
            dx * dx + dy * dy <= c2
                && foot_collides_trig(
                    pose,
                    sin,
                    cos,
                    self.length,
                    self.width,
                    o,
                    CollisionModel::Exact,
                )
        }) || self
            .polygons
            .iter()
            .zip(&self.poly_clear)
            .any(|(p, &(cx, cy, c2))| {
                let (dx, dy) = (cx - x, cy - y);
                dx * dx + dy * dy <= c2
                    && p.foot_collides_trig(pose, sin, cos, self.length, self.width)
            })
    }
}

/// Is `to` one feasible step (the robot's step set, clear of the support foot) from the
/// support foot `from` of side `side`?
fn reachable(
    robot: &RobotConfig,
    geometry: &StepGeometry,
    from: Pose2,
    side: Foot,
    to: Pose2,
    reach2: Real,
) -> bool {
    let (dx, dy) = (to.x - from.x, to.y - from.y);
    dx * dx + dy * dy <= reach2
        && geometry.feasible(
            mirror(side, displacement_between(robot, from, side, to)),
            0.0,
        )
}

/// Plans footsteps with ARA* from the support foot `start` (the other foot moves first)
/// until the `target` foot stands exactly on its goal: the target's pose, or where that
/// overlaps an obstacle the nearest clear pose straight behind it within the distance
/// tolerance ([`ara_goal`], [`AraPlan::goal_moved`]).
///
/// If the start foot is already the target foot within the robot's goal tolerances of
/// the target (`distance_tolerance`, `angle_tolerance_deg`, as the RL environment), the
/// plan has no step. `obstacles` are circles (exact foot test).
///
/// # Errors
/// [`Error::InvalidInput`] for a non-finite pose, an invalid obstacle, a start foot that
/// collides, a target every planner refuses ([`crate::scene::validate_parts`]: its foot
/// shrunk by half the tolerance still overlaps an obstacle) or whose poses straight
/// behind it within the tolerance all collide, or a scene too large for the heuristic
/// grid;
/// [`Error::InvalidConfig`] for an invalid `robot` or `config`. `Ok(None)`: no plan within
/// the time / expansion budget (or none exists inside the planning area).
pub fn plan_ara(
    start: (Foot, Pose2),
    target: (Foot, Pose2),
    obstacles: &[Circle],
    robot: &RobotConfig,
    config: &AraPlannerConfig,
) -> Result<Option<AraPlan>> {
    plan_ara_polygons(start, target, obstacles, &[], robot, config)
}

/// [`plan_ara`] on a [`crate::scene::Scene`]: its start and target, every circle and
/// every convex polygon (exact footstep tests; the heuristic's 2-D grid blocks the cells
/// within half the foot's smaller side of a polygon as of a circle). The target foot
/// must be clear (ARA* lands exactly on it).
///
/// # Errors
/// As [`plan_ara`].
pub fn plan_ara_scene(
    scene: &crate::scene::Scene,
    robot: &RobotConfig,
    config: &AraPlannerConfig,
) -> Result<Option<AraPlan>> {
    plan_ara_polygons(
        scene.start,
        scene.target,
        &scene.circles,
        &scene.polygons,
        robot,
        config,
    )
}

fn plan_ara_polygons(
    start: (Foot, Pose2),
    target: (Foot, Pose2),
    obstacles: &[Circle],
    polygons: &[ConvexPolygon],
    robot: &RobotConfig,
    config: &AraPlannerConfig,
) -> Result<Option<AraPlan>> {
    let began = Instant::now();
    let clock = super::ara::Stopwatch::start(config.ara.clock);
    robot.validate()?;
    config.validate()?;
    // The planners' own checks (numbers finite and in range, circles valid, the start
    // clear, the target not buried), with their messages naming the obstacle.
    crate::scene::validate_parts(robot, (start, target), obstacles, polygons, false)?;
    // ARA* ends on one exact goal foot: where the target itself overlaps an obstacle
    // (a kick spot beside the ball), the nearest clear pose behind it within the
    // distance tolerance, as Table I has always done (`experiments::table1::ara_goal`).
    // (`validate_parts` has refused a target whose foot shrunk by half the tolerance
    // meets an obstacle, as every planner does: so the goal moves by at most about half
    // the tolerance here.)
    let (goal, goal_moved) = ara_goal(robot, target.1, obstacles, polygons).ok_or_else(|| {
        Error::InvalidInput(format!(
            "the target foot at ({:.3}, {:.3}) overlaps {}, and no pose up to {} mm behind it \
             (the distance tolerance) is clear: ARA* needs one clear goal foot",
            target.1.x,
            target.1.y,
            crate::scene::foot_hit(robot, target.1, obstacles, polygons)
                .unwrap_or_else(|| "an obstacle".into()),
            ara_goal_max_mm(robot)
        ))
    })?;
    let (start_side, start_pose) = start;
    // "Already there" is judged against the target itself, not the moved goal.
    let (target_side, target_pose) = target;
    let target = (target.0, goal);
    // Already there.
    if start_side == target_side {
        let d = (start_pose.position() - target_pose.position()).norm();
        let a = wrap_angle(start_pose.theta - target_pose.theta).abs();
        if d < robot.distance_tolerance && a < robot.angle_tolerance() {
            let elapsed = began.elapsed();
            // The whole call was set-up: one reading of the clock for both.
            let on_clock = clock.elapsed();
            return Ok(Some(AraPlan {
                footsteps: vec![start],
                cost: 0,
                eps_bound: Some(1.0),
                expansions: 0,
                elapsed,
                clock_elapsed: on_clock,
                setup: on_clock,
                goal_moved,
                history: vec![AraImprovement {
                    eps: 1.0,
                    cost: 0,
                    steps: 0,
                    elapsed,
                }],
            }));
        }
    }
    // From here on the search aims at the goal.
    let target_pose = target.1;

    let lattice = Lattice::new(robot, config);
    let w_max = lattice
        .steps
        .iter()
        .map(|d| d[0].hypot(robot.feet_spacing + d[1]))
        .fold(0.0, Real::max);
    let hgrid = HeuristicGrid::new(
        start_pose, target, obstacles, polygons, robot, config, w_max,
    )?;
    // Quick reject radius of the goal connection.
    let (lo, hi) = lattice.geometry.bounds();
    let reach = robot.feet_spacing + hi[0].max(-lo[0]).max(robot.max_backward) + hi[1];
    let reach2 = reach * reach * (1.0 + 1e-9);

    // The start's successors, computed once on its continuous pose.
    let start_succ: Vec<(Node, u64)> = {
        let swing = start_side.other();
        if swing == target_side
            && reachable(
                robot,
                &lattice.geometry,
                start_pose,
                start_side,
                target_pose,
                reach2,
            )
        {
            let d = (start_pose.position() - target_pose.position()).norm();
            vec![(Node::GOAL, lattice.cost(d))]
        } else {
            let mut v: Vec<(Node, u64)> = Vec::new();
            for &d in &lattice.steps {
                let (i, j, k) = lattice.snap(robot, start_pose, start_side, d);
                let node = Node {
                    i: i as i32,
                    j: j as i32,
                    k: k.rem_euclid(lattice.bins) as u16,
                    kind: side_code(swing),
                };
                if v.iter().any(|(n, _)| *n == node) {
                    continue;
                }
                let p = lattice.node_pose(node);
                let (s, c) = lattice.trig[usize::from(node.k)];
                if collides(p, s, c, obstacles, polygons, robot) {
                    continue;
                }
                let dist = (p.position() - start_pose.position()).norm();
                v.push((node, lattice.cost(dist)));
            }
            v
        }
    };

    let setup = clock.elapsed();
    let mut ara = config.ara.clone();
    ara.time_limit = ara.time_limit.map(|t| t.saturating_sub(setup));
    let target_code = side_code(target_side);
    let bins = lattice.bins;

    let collider = LatticeCollider::new(obstacles, polygons, robot);
    let successors = |n: &Node, out: &mut Vec<(Node, u64)>| match n.kind {
        GOAL => {}
        START => out.extend_from_slice(&start_succ),
        side => {
            let pose = lattice.node_pose(*n);
            let support = code_side(side);
            if side != target_code
                && reachable(robot, &lattice.geometry, pose, support, target_pose, reach2)
            {
                let d = (pose.position() - target_pose.position()).norm();
                out.push((Node::GOAL, lattice.cost(d)));
                return;
            }
            let new_kind = 1 - side;
            let offs = &lattice.table[side as usize * bins as usize + usize::from(n.k)];
            let cell = lattice.cell;
            for o in offs {
                let k = (i64::from(n.k) + i64::from(o.dk)).rem_euclid(bins) as u16;
                let m = Node {
                    i: n.i + o.di,
                    j: n.j + o.dj,
                    k,
                    kind: new_kind,
                };
                if !obstacles.is_empty() || !polygons.is_empty() {
                    // The position of `lattice.node_pose(m)`.
                    let x = (f64::from(m.i) + 0.5) * cell;
                    let y = (f64::from(m.j) + 0.5) * cell;
                    let (s, c) = lattice.trig[usize::from(k)];
                    if collider.collides(x, y, s, c) {
                        continue;
                    }
                }
                out.push((m, o.cost));
            }
        }
    };
    let heuristic = |n: &Node| -> u64 {
        match n.kind {
            // Expanded first anyway; 0 keeps a start whose cell is in the inflated zone
            // expandable.
            START | GOAL => 0,
            side => hgrid.value(
                i64::from(n.i),
                i64::from(n.j),
                lattice.node_pose(*n).theta,
                side != target_code,
            ),
        }
    };
    // Lattice states are at most one step outside the heuristic grid (states outside it
    // are never expanded).
    let reach_cells = lattice
        .table
        .iter()
        .flatten()
        .map(|o| i64::from(o.di.abs().max(o.dj.abs())))
        .max()
        .unwrap_or(0)
        + 1;
    let index = LatticeIndex::new(
        hgrid.x0 - reach_cells,
        hgrid.y0 - reach_cells,
        hgrid.w + 2 * reach_cells,
        hgrid.h + 2 * reach_cells,
        bins,
    );
    let mut history = Vec::new();
    let (solution, stats) = ara_star_indexed(
        &Node::START,
        index,
        successors,
        heuristic,
        |n: &Node| n.kind == GOAL,
        &ara,
        |s| {
            history.push(AraImprovement {
                eps: s.eps_bound.unwrap_or(f64::NAN),
                cost: s.cost,
                steps: s.path.len() - 1,
                elapsed: began.elapsed(),
            });
        },
    );
    let Some(solution) = solution else {
        return Ok(None);
    };
    let footsteps: Vec<(Foot, Pose2)> = solution
        .path
        .iter()
        .map(|&n| match n.kind {
            START => start,
            GOAL => target,
            side => (code_side(side), lattice.node_pose(n)),
        })
        .collect();
    debug_assert_eq!(check_plan(&footsteps, obstacles, robot), Ok(()));
    debug_assert!(footsteps
        .iter()
        .skip(1)
        .all(|f| !crate::scene::foot_collides_any(robot, f.1, &[], polygons)));
    Ok(Some(AraPlan {
        footsteps,
        cost: solution.cost,
        eps_bound: solution.eps_bound,
        expansions: stats.expansions,
        elapsed: began.elapsed(),
        clock_elapsed: clock.elapsed(),
        setup,
        history,
        goal_moved,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_xoshiro::Xoshiro256PlusPlus;

    fn robot() -> RobotConfig {
        RobotConfig::default()
    }

    /// No time limit (deterministic), optional expansion budget.
    fn config(set: FootstepSet, heuristic: Heuristic, budget: Option<usize>) -> AraPlannerConfig {
        let mut c = AraPlannerConfig {
            set,
            heuristic,
            ..AraPlannerConfig::default()
        };
        c.ara.time_limit = None;
        c.ara.max_expansions = budget;
        c
    }

    fn plan(
        start: (Foot, Pose2),
        target: (Foot, Pose2),
        obstacles: &[Circle],
        c: &AraPlannerConfig,
    ) -> Option<AraPlan> {
        let p = plan_ara(start, target, obstacles, &robot(), c).unwrap();
        if let Some(p) = &p {
            check_plan(&p.footsteps, obstacles, &robot()).unwrap();
            assert_eq!(p.footsteps[0], start);
            assert_eq!(
                *p.footsteps.last().unwrap(),
                target,
                "must end exactly on the target"
            );
            assert_eq!(p.steps(), p.footsteps.len() - 1);
        }
        p
    }

    #[test]
    fn adapted_sets_match_spec_section_7() {
        let a = [
            [0.0, 0.15, 0.0],
            [0.08, 0.15, 0.0],
            [0.0, 0.19, 0.0],
            [-0.0186, 0.1448, 0.2703],
            [0.0436, 0.1767, 0.1496],
            [0.0545, 0.14, -0.1995],
            [0.0291, 0.1767, 0.0],
            [-0.012, 0.1767, 0.1496],
            [-0.03, 0.15, 0.0],
            [0.0, 0.1433, 0.0],
            [0.0545, 0.15, 0.0],
            [0.0436, 0.1433, 0.0],
            [0.0436, 0.1633, 0.0],
            [0.0218, 0.15, -0.1247],
        ];
        let b = [
            [0.0, 0.19, 0.0],
            [0.0798, 0.1469, 0.0],
            [-0.0299, 0.1469, 0.0],
            [0.0, 0.1654, 0.0],
            [0.05, 0.1777, 0.0],
            [0.0088, 0.1689, -0.3055],
            [0.0147, 0.153, 0.3421],
            [0.04, 0.1654, 0.2094],
            [-0.0172, 0.1618, 0.2669],
            [0.06, 0.1654, 0.0],
            [0.04, 0.1531, 0.0],
            [-0.015, 0.1654, 0.0],
        ];
        let r = robot();
        for (set, want) in [(FootstepSet::A, &a[..]), (FootstepSet::B, &b[..])] {
            let got = set.ros_steps(&r);
            assert_eq!(got.len(), want.len());
            for (g, w) in got.iter().zip(want) {
                for c in 0..3 {
                    assert!((g[c] - w[c]).abs() < 1e-3, "{set:?}: {g:?} vs {w:?}");
                }
            }
            for d in set.steps(&r) {
                assert!(r.ellipsoid_norm(d) <= 1.0 + 1e-12, "{d:?}");
                assert!(d[1].abs() <= r.max_lateral + 1e-12);
            }
        }
    }

    #[test]
    fn lattice_edges_feasible_between_continuous_poses() {
        let r = robot();
        for (set, bins) in [
            (FootstepSet::A, None),
            (FootstepSet::B, None),
            (FootstepSet::A, Some(72)),
        ] {
            let c = AraPlannerConfig {
                set,
                angle_bins: bins,
                ..AraPlannerConfig::default()
            };
            let lat = Lattice::new(&r, &c);
            let n = lat.bins;
            let mut total = 0;
            for (t, offs) in lat.table.iter().enumerate() {
                let (side, k) = (code_side((t as i64 / n) as u8), t as i64 % n);
                assert!(
                    offs.len() >= 8,
                    "{set:?} bin {k}: only {} successors",
                    offs.len()
                );
                total += offs.len();
                // Far from the origin, where the table was built.
                for (ci, cj) in [(0, 0), (-437, 291), (1234, -5678)] {
                    let s = lat.pose(ci, cj, k);
                    for o in offs {
                        let p = lat.pose(
                            ci + i64::from(o.di),
                            cj + i64::from(o.dj),
                            k + i64::from(o.dk),
                        );
                        let d = displacement_between(&r, s, side, p);
                        assert!(
                            r.is_feasible(d, FEASIBILITY_TOL),
                            "{set:?} {side} k {k} {o:?}: {d:?}"
                        );
                    }
                }
            }
            assert!(total > 0);
            // At bin 0 (heading 0) the forward step (0.08, 0.15) is exact on a 1 cm grid.
            let fwd = &lat.table[usize::from(RIGHT) * n as usize];
            if set == FootstepSet::A {
                assert!(
                    fwd.iter().any(|o| (o.di, o.dj, o.dk) == (8, 15, 0)),
                    "{fwd:?}"
                );
            }
        }
    }

    #[test]
    fn free_distance_equals_dijkstra() {
        let (w, h) = (61, 47);
        let seed = (23, 30);
        let c = move_costs(0.01);
        assert_eq!(c, [10, 14, 22]);
        let dist = grid_dijkstra(w, h, &vec![false; (w * h) as usize], seed, c);
        for y in 0..h {
            for x in 0..w {
                let want = u64::from(dist[(y * w + x) as usize]);
                assert_eq!(
                    free_grid_distance(x - seed.0, y - seed.1, c),
                    want,
                    "({x}, {y})"
                );
            }
        }
        // A wall with a gap: the distance goes around.
        let mut blocked = vec![false; (w * h) as usize];
        for y in 0..h - 5 {
            blocked[(y * w + 40) as usize] = true;
        }
        let d2 = grid_dijkstra(w, h, &blocked, seed, c);
        let behind = ((10 * w) + 50) as usize;
        assert!(u64::from(d2[behind]) > free_grid_distance(50 - seed.0, 10 - seed.1, c));
        assert_eq!(d2[40], u32::MAX);
    }

    fn straight() -> ((Foot, Pose2), (Foot, Pose2)) {
        (
            (Foot::Right, Pose2::new(0.0, 0.0, 0.0)),
            (Foot::Left, Pose2::new(1.0, 0.15, 0.0)),
        )
    }

    #[test]
    fn straight_ahead_one_metre() {
        let (start, target) = straight();
        for set in [FootstepSet::A, FootstepSet::B] {
            let c = config(set, Heuristic::PathCost, Some(400_000));
            let p = plan(start, target, &[], &c).expect("plan");
            // Walking straight, footstep m stands at most 0.08·m ahead of the start (each
            // step lands at most max_forward ahead of the neutral pose beside the support),
            // and the target (a left foot) is at odd indices: at least 13 steps.
            // An optimal ROS-cost plan does not wander: at most a few more.
            let n = p.steps();
            assert!(
                p.eps_bound == Some(1.0),
                "{set:?}: not optimal within the budget: {p:?}"
            );
            assert!((13..=17).contains(&n), "{set:?}: {n} steps");
            assert!(n % 2 == 1);
            for (f, q) in &p.footsteps {
                assert!(q.theta.abs() < 0.2 && q.y > -0.1 && q.y < 0.25, "{f} {q:?}");
            }
        }
    }

    #[test]
    fn obstacle_on_the_line_forces_a_detour() {
        let (start, target) = straight();
        let ball = [Circle::new(0.5, 0.075, 0.15)];
        let c = config(FootstepSet::A, Heuristic::PathCost, Some(400_000));
        let free = plan(start, target, &[], &c).unwrap();
        // The straight plan would step on the ball.
        assert!(check_plan(&free.footsteps, &ball, &robot()).is_err());
        let p = plan(start, target, &ball, &c).expect("detour");
        assert!(p.steps() > free.steps());
        // It goes around: some foot is farther from the line than the ball's radius.
        assert!(p
            .footsteps
            .iter()
            .any(|(_, q)| (q.y - 0.075).abs() > 0.15 + 0.04));
        for (_, q) in &p.footsteps {
            assert!(!rect_hits(*q, &ball[0]));
        }
    }

    fn rect_hits(q: Pose2, o: &Circle) -> bool {
        crate::geom::foot_collides(q, 0.14, 0.08, o, CollisionModel::Exact)
    }

    /// A target whose foot cuts the ball in front of it (a kick spot) is planned to the
    /// nearest clear pose straight behind it, within the tolerance, as Table I does;
    /// before, the call failed with the pose's `Debug` dump.
    #[test]
    fn a_target_that_cuts_a_ball_ends_just_behind_it() {
        let r = robot();
        let start = (Foot::Left, Pose2::new(0.0, 0.0, 0.0));
        let target = (Foot::Right, Pose2::new(0.6, -0.075, 0.0));
        // The ball's edge 2 cm inside the foot's front edge.
        let ball = [Circle::new(0.6 + 0.07 + 0.05 - 0.02, -0.075, 0.05)];
        let mut c = config(FootstepSet::A, Heuristic::default(), Some(200_000));
        c.ara.time_limit = None;
        let p = plan_ara(start, target, &ball, &r, &c).unwrap().unwrap();
        check_plan(&p.footsteps, &ball, &r).unwrap();
        assert!(
            p.goal_moved >= 0.02 && p.goal_moved < 0.021 + 1e-9,
            "{}",
            p.goal_moved
        );
        let (foot, last) = *p.footsteps.last().unwrap();
        assert_eq!(foot, Foot::Right);
        assert!((last.x - (0.6 - p.goal_moved)).abs() < 1e-9 && last.y == -0.075);
        assert!((last.position() - target.1.position()).norm() < r.distance_tolerance);
        // A clear target is its own goal.
        let p = plan_ara(start, target, &[], &r, &c).unwrap().unwrap();
        assert_eq!(p.goal_moved, 0.0);
        assert_eq!(*p.footsteps.last().unwrap(), target);
        // A start within the tolerance of the moved goal but not of the target is not
        // "already there" (review: 70 mm from the target, 0 steps, "reached").
        let start_near = (Foot::Right, Pose2::new(0.53, -0.075, 0.0));
        let target_r = (Foot::Right, Pose2::new(0.6, -0.075, 0.0));
        let ball_r = [Circle::new(0.696, -0.075, 0.05)];
        let p = plan_ara(start_near, target_r, &ball_r, &r, &c)
            .unwrap()
            .unwrap();
        assert!(p.steps() > 0, "{:?}", p.footsteps);
        let (_, last) = *p.footsteps.last().unwrap();
        assert!((last.position() - target_r.1.position()).norm() < r.distance_tolerance);
        // A ball at the heel: nothing clear behind the target (ARA* looks only there).
        let heel = [Circle::new(0.49, -0.075, 0.05)];
        let Err(Error::InvalidInput(e)) = plan_ara(start, target, &heel, &r, &c) else {
            panic!("a target with its heel on a ball has no goal behind it")
        };
        assert!(
            e.contains("overlaps obstacle 0, and no pose up to 49 mm behind it (the distance tolerance) is clear"),
            "{e}"
        );
        // A start on an obstacle is named.
        let Err(Error::InvalidInput(e)) =
            plan_ara(start, target, &[Circle::new(0.0, 0.0, 0.03)], &r, &c)
        else {
            panic!("a start on a ball must be refused")
        };
        assert!(e.contains("start foot") && e.contains("obstacle 0"), "{e}");
    }

    #[test]
    fn invalid_inputs_are_errors() {
        let (start, target) = straight();
        let r = robot();
        let c = AraPlannerConfig::default();
        let on_target = [Circle::new(1.0, 0.15, 0.05)];
        assert!(matches!(
            plan_ara(start, target, &on_target, &r, &c),
            Err(Error::InvalidInput(_))
        ));
        let on_start = [Circle::new(0.05, 0.0, 0.03)];
        assert!(plan_ara(start, target, &on_start, &r, &c).is_err());
        let nan = (Foot::Left, Pose2::new(f64::NAN, 0.0, 0.0));
        let e = plan_ara(start, nan, &[], &r, &c).unwrap_err().to_string();
        assert!(e.contains("target pose must be finite"), "{e}");
        let far = (Foot::Left, Pose2::new(2e4, 0.0, 0.0));
        let e = plan_ara(far, target, &[], &r, &c).unwrap_err().to_string();
        assert!(e.contains("start pose (20000, 0) is out of range"), "{e}");
        let bad_circle = [Circle::new(0.5, 3.0, 0.1), Circle::new(3.0, 3.0, -1.0)];
        let e = plan_ara(start, target, &bad_circle, &r, &c)
            .unwrap_err()
            .to_string();
        assert!(e.contains("circle 1:"), "{e}");
        for bad in [
            AraPlannerConfig {
                cell_size: 0.0,
                ..AraPlannerConfig::default()
            },
            AraPlannerConfig {
                angle_bins: Some(3),
                ..AraPlannerConfig::default()
            },
            AraPlannerConfig {
                step_cost: Some(-1.0),
                ..AraPlannerConfig::default()
            },
            AraPlannerConfig {
                ara: AraConfig {
                    initial_eps: 0.5,
                    final_eps: 0.5,
                    ..AraConfig::default()
                },
                ..AraPlannerConfig::default()
            },
        ] {
            assert!(matches!(
                plan_ara(start, target, &[], &r, &bad),
                Err(Error::InvalidConfig { .. })
            ));
        }
    }

    /// Circles of radius 0.12 every 22.5° on a 0.5 m ring around the origin: closed.
    fn ring() -> Vec<Circle> {
        (0..16)
            .map(|m| {
                let a = f64::from(m) * PI / 8.0;
                Circle::new(0.5 * a.cos(), 0.5 * a.sin(), 0.12)
            })
            .collect()
    }

    #[test]
    fn enclosed_target_gives_none() {
        let obstacles = ring();
        let start = (Foot::Left, Pose2::new(1.5, 0.3, 2.0));
        let target = (Foot::Right, Pose2::new(0.0, 0.0, 0.0));
        // PathCost: the Dijkstra proves every lattice state outside the ring unreachable.
        let c = config(FootstepSet::A, Heuristic::PathCost, Some(2000));
        let t = Instant::now();
        assert!(plan(start, target, &obstacles, &c).is_none());
        assert!(t.elapsed() < Duration::from_secs(5));
        // EuclStepCost ignores obstacles: the search runs out of its expansion budget.
        let c = config(FootstepSet::B, Heuristic::EuclStepCost, Some(2000));
        assert!(plan(start, target, &obstacles, &c).is_none());
    }

    #[test]
    fn trivial_cases() {
        let r = robot();
        let c = AraPlannerConfig::default();
        // Already on the target (within the tolerances): no step.
        let s = (Foot::Left, Pose2::new(0.01, 0.0, 0.02));
        let p = plan_ara(s, (Foot::Left, Pose2::default()), &[], &r, &c)
            .unwrap()
            .unwrap();
        assert_eq!(p.steps(), 0);
        // One feasible step away: the goal connection is the only successor.
        let s = (Foot::Right, Pose2::new(0.0, 0.0, 0.0));
        let t = (Foot::Left, Pose2::new(0.05, 0.16, 0.1));
        let p = plan(s, t, &[], &c).unwrap();
        assert_eq!(p.footsteps, vec![s, t]);
        assert_eq!(p.cost, (1000.0 * 0.05f64.hypot(0.16)) as u64 + 100);
        // The same foot 0.1 m ahead: the other foot, then this one.
        let t = (Foot::Right, Pose2::new(0.1, 0.0, 0.0));
        let p = plan(
            s,
            t,
            &[],
            &config(FootstepSet::A, Heuristic::PathCost, None),
        )
        .unwrap();
        assert_eq!(p.steps(), 2);
    }

    fn random_problem(rng: &mut Xoshiro256PlusPlus) -> ((Foot, Pose2), (Foot, Pose2), Vec<Circle>) {
        let side = |rng: &mut Xoshiro256PlusPlus| {
            if rng.random_bool(0.5) {
                Foot::Left
            } else {
                Foot::Right
            }
        };
        let obstacles = if rng.random_bool(0.5) {
            vec![Circle::new(0.3, 0.0, rng.random_range(0.0..0.2))]
        } else {
            Vec::new()
        };
        let target = (side(rng), Pose2::new(0.0, 0.0, 0.0));
        loop {
            let p = Pose2::new(
                rng.random_range(-1.2..1.2),
                rng.random_range(-1.2..1.2),
                rng.random_range(-PI..PI),
            );
            if !obstacles.iter().any(|o| rect_hits(p, o)) {
                return ((side(rng), p), target, obstacles);
            }
        }
    }

    #[test]
    fn random_plans_pass_the_continuous_check() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
        let mut found = 0;
        for n in 0..16 {
            let (s, t, obstacles) = random_problem(&mut rng);
            let set = if n % 2 == 0 {
                FootstepSet::A
            } else {
                FootstepSet::B
            };
            let heuristic = if n % 4 < 2 {
                Heuristic::PathCostHeading
            } else {
                Heuristic::PathCost
            };
            let mut c = config(set, heuristic, Some(60_000));
            if n % 8 == 7 {
                c.cost_model = CostModel::Steps;
            }
            // `plan` runs check_plan and the exact-target checks.
            if let Some(p) = plan(s, t, &obstacles, &c) {
                found += 1;
                assert!(p.history.windows(2).all(|w| w[1].cost <= w[0].cost));
            }
        }
        assert!(found >= 12, "only {found} plans");
    }

    #[test]
    fn heading_heuristic_finds_first_solution_with_few_expansions() {
        // Start facing away from the target: the ROS heuristic has a plateau there.
        let s = (Foot::Left, Pose2::new(-1.0, 0.5, 3.0));
        let t = (Foot::Right, Pose2::new(0.0, 0.0, 0.0));
        let mut c = config(FootstepSet::A, Heuristic::PathCostHeading, Some(20_000));
        c.ara.search_until_first_solution = true;
        let p = plan(s, t, &[], &c).expect("first solution within 20k expansions");
        assert_eq!(p.eps_bound, Some(8.0));
    }

    #[test]
    fn deterministic_under_an_expansion_budget() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(99);
        for _ in 0..3 {
            let (s, t, obstacles) = random_problem(&mut rng);
            let c = config(FootstepSet::A, Heuristic::PathCost, Some(5000));
            let a = plan(s, t, &obstacles, &c);
            let b = plan(s, t, &obstacles, &c);
            match (a, b) {
                (Some(a), Some(b)) => {
                    assert_eq!(a.footsteps, b.footsteps);
                    assert_eq!(
                        (a.cost, a.eps_bound, a.expansions),
                        (b.cost, b.eps_bound, b.expansions)
                    );
                }
                (None, None) => {}
                _ => panic!("non-deterministic"),
            }
        }
    }

    /// For a robot whose set can put a foot on the other (the NAO-like example), every
    /// lattice edge of both sets is feasible and clear of the support foot, the adapted
    /// sets use the inward and toe-in half-axes within their own limits, and a plan
    /// passes the check (which includes self-collision) and the world-pose overlap test.
    #[test]
    fn nao_lattice_never_lands_on_the_support_foot() {
        let r = RobotConfig::from_toml_file(std::path::Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/configs/robots/nao-like.toml"
        )))
        .unwrap();
        let g = r.step_geometry();
        assert!(g.can_self_collide());
        for set in [FootstepSet::A, FootstepSet::B] {
            let steps = set.steps(&r);
            assert!(steps.iter().all(|d| g.contains(*d, 1e-12)), "{steps:?}");
            // A has inward (dy < 0) and toe-in (dθ < 0) steps, scaled to their own limits.
            if set == FootstepSet::A {
                assert!(steps.iter().any(|d| d[1] < -0.005));
                assert!(steps.iter().any(|d| d[2] < -0.05));
                assert!(steps
                    .iter()
                    .all(|d| d[1] >= -0.02 - 1e-12 && d[2] >= -10f64.to_radians() - 1e-12));
            }
            let c = AraPlannerConfig {
                set,
                ..AraPlannerConfig::default()
            };
            let lat = Lattice::new(&r, &c);
            let n = lat.bins;
            for (t, offs) in lat.table.iter().enumerate() {
                let (side, k) = (code_side((t as i64 / n) as u8), t as i64 % n);
                assert!(
                    offs.len() >= 6,
                    "{set:?} bin {k}: {} successors",
                    offs.len()
                );
                let s = lat.pose(0, 0, k);
                for o in offs {
                    let p = lat.pose(i64::from(o.di), i64::from(o.dj), k + i64::from(o.dk));
                    let d = mirror(side, displacement_between(&r, s, side, p));
                    assert!(g.feasible(d, 0.0), "{set:?} {side} k {k} {o:?}: {d:?}");
                    assert!(!crate::stepset::feet_overlap(
                        s,
                        p,
                        r.foot_length,
                        r.foot_width,
                        0.0
                    ));
                }
            }
            let start = (Foot::Left, Pose2::new(0.0, 0.05, 0.0));
            let target = (Foot::Right, Pose2::new(0.6, -0.3, -0.8));
            let mut c = AraPlannerConfig {
                set,
                ..AraPlannerConfig::default()
            };
            c.ara.time_limit = None;
            c.ara.search_until_first_solution = true;
            let plan = plan_ara(start, target, &[], &r, &c)
                .unwrap()
                .expect("a plan");
            check_plan(&plan.footsteps, &[], &r).unwrap();
            let fs: Vec<_> = plan
                .footsteps
                .iter()
                .map(|&(foot, pose)| crate::planner::Footstep { foot, pose })
                .collect();
            assert!(!crate::eval::plan_self_collides(&r, &fs));
        }
    }
}
