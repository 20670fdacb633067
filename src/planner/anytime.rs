//! The anytime planner for scenes with any number of circles and convex polygons:
//! a valid plan fast, then shorter ones until the budget runs out.
//!
//! # How it plans
//! 1. **Roll-outs.** The actor's deterministic roll-out with the collision guard
//!    (the planner of [`Planner::plan`]). When the straight way to the target is blocked,
//!    also *guided* roll-outs: the actor is given, at each step, a carrot target on the
//!    2-D shortest way round the obstacles ([`guide`](super::guide)) `L` metres ahead, until the
//!    rest of the way is shorter than `L`; this takes it round walls and robots side by
//!    side, which the policy (it sees one obstacle) would walk into. With an assistant
//!    model ([`Planner::with_assistant`]; the default planner, [`Planner::embedded`], has
//!    the three-obstacle model), a blocked way also gets its roll-out: that model sees the
//!    wall the paper's model walks into. When the way is clear, guided roll-outs along
//!    it too (carrots on the straight way, or the way round a ball beside it, each
//!    facing along it): from a start facing away they turn first and walk forwards, where
//!    the actor alone may walk backwards and turn late. The valid roll-outs are offered
//!    shortest first. Up to [`COMPLETE_TRIES`] of those that stopped short of the target
//!    (the actor circling near a target it cannot quite reach, tight between obstacles)
//!    are then *completed*: cut where they first came nearest, and pulled onto the
//!    target by the optimizer with a few more steps (`Shortener::complete`). On the
//!    NAO-like robot's cluttered scenes this turned a 39-step plan (every roll-out
//!    trapped; the assistant's late one, shortened) into 27 (best known 25).
//! 2. **Shortening.** Every new valid plan is shortened two steps at a time by trajectory
//!    optimization ([`optimize`](super::optimize)): two steps are removed and the others re-optimized
//!    until the target is reached again with every footstep clear and feasible.
//! 3. **More candidates** while the budget lasts: perturbed roll-outs (direct and
//!    guided, with several carrot distances; the assistant's every other round), each
//!    shortened in turn. The loop stops early
//!    after [`AnytimeOptions::patience`] rounds without a shorter plan, and when the way is
//!    blocked at [`BLOCKED_LOOP_SHARE`] of the budget.
//! 4. **Tails** (obstacles, but a clear straight way: FO, a robot beside the way). From
//!    each footstep `k` of the first [`TAIL_SHARE`] of the best plan, the actor's roll-out to the target, shortened once on its own,
//!    replaces the rest of the plan when that is shorter: from a footstep of an optimized
//!    plan the actor often finds a rest two steps shorter than the optimizer's, which
//!    cannot leave its basin.
//! 5. **Polish.** The best plan is shortened further with feasibility as a penalty (slower,
//!    finds more), and in a scene with obstacles, when that fails, from the plan
//!    stretched to two steps fewer over its whole length or a window of it
//!    (`Shortener::shorten_extended` in [`optimize`](super::optimize)): until the budget's end in a
//!    scene with obstacles, for [`POLISH_SHARE`] of it without (NO: there the roll-outs
//!    are near their shortest, and the latency target is 2 ms). A first valid plan found
//!    late still gets [`LATE_PLAN_GRACE`] budgets (or [`LATE_PLAN_SHARE`] of the time it
//!    took, when longer).
//! 6. **Keyholes.** If no roll-out gave a valid plan, the target's *funnel*
//!    ([`funnel`](super::funnel)): footsteps a few feasible steps before the target,
//!    searched backwards from it; a roll-out's valid prefix that is one feasible step from
//!    one of them joins it (`+funnel` in the source), as does any footstep of the lattice
//!    search.
//! 7. **Last resort.** If still nothing is valid, and the target is not proved impossible
//!    to step onto ([`certify::prove_stance`]), a best-first search over the
//!    footstep lattice ([`lattice_search`](super::lattice_search)) with the guide's distance
//!    as cost-to-go, ending on the target or in the funnel.
//!
//! A start proved trapped ([`certify::prove_first_step`], microseconds) is answered at
//! once, without any search: no plan exists.
//!
//! Until a first valid plan exists, the roll-outs and the lattice search may use up to
//! [`FIRST_PLAN_BUDGET_FACTOR`] budgets; once one exists, the loop stops at the budget
//! ([`CLEAR_SCENE_SHARE`] of it in a scene without obstacles; checked inside the
//! roll-outs and the optimizer's iterations).
//!
//! Every plan returned as valid passes [`check_footsteps`](super::check_footsteps): sides
//! alternate, every displacement is feasible, no footstep meets an obstacle.
//!
//! **Search space and completeness.** The planner is complete over the lattice search's
//! space: footstep sequences made of the lattice's displacements (the feasible set's
//! boundary and interior on a 5 × 5 × 5 grid of the action box, clipped) from the start,
//! ending with one exact step onto the target (or a pose within 80 % of its tolerances)
//! or with one feasible step into the funnel and its chain, with footstep poses merged
//! per (2.5 cm, 2.5 cm, 7.5°, foot) cell, inside the scene's box grown by 1.5 m. If a
//! plan exists there and the budget allows the search to finish, it is found; when the
//! budget ends first, the result says so (`exhausted: false`). Beyond the search space,
//! the two proofs of [`certify`] show when no plan exists at all (`exhausted: true`, and a
//! problem that starts "no plan exists:").

use super::certify::{self, Proof};
use super::funnel::Funnel;
use super::guide::{path_length, segment_clear, Carrot, Field, Guide};
use super::lattice_search::{has_clear_first_step, has_clear_stance};
use super::optimize::{cut_for_completion, steps_left, Chain, Shortener};
use super::{check_footsteps_with, Footstep, Plan, PlanRequest, Planner};
use crate::error::Result;
use crate::geom::{Foot, Pose2, Real};
use crate::robot::RobotConfig;
use crate::scene::Scene;
use std::time::{Duration, Instant};

/// When the anytime planner stops.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Budget {
    /// Wall-clock time (it may stop earlier: see [`AnytimeOptions::patience`]; a scene
    /// without obstacles stops at `CLEAR_SCENE_SHARE` (0.3) of it).
    Time(Duration),
    /// A number of improvement rounds, whatever the time (deterministic: for tests and
    /// references). No clock bounds the first plan either: where no roll-out gives a
    /// valid one, the funnel and the last-resort lattice search run to their own caps
    /// (4 M boxes, 400 000 expansions: seconds; 24.6 s were measured in a scene without
    /// a way through before the body-width guide — a target past the step cap is
    /// refused up front by [`super::StepBound`]).
    /// `Rounds(0)`: no improvement rounds at all — the first roll-outs, their
    /// shortening, the funnel and the lattice search only.
    Rounds(u32),
}

/// Roll-outs that stopped short of the target that the planner tries to complete
/// (`Shortener::complete`), the most promising first (a completion that converges takes
/// well under a millisecond; one that fails, up to three solves).
pub const COMPLETE_TRIES: usize = 2;

/// A roll-out whose way left (along its guide path, then straight to the target; for a
/// roll-out without a path, the straight distance all along) has not shrunk by
/// [`STALL_PROGRESS`] metres in this many steps is stopped: it is trapped
/// (pacing at the mouth of a cup, against a wall's end), and every further step is a
/// guarded one, the dearest kind. Measured on U-shaped traps (`scripts/u-traps.py`,
/// docs/results.md, session 17): such roll-outs took the whole step cap (125 steps, a
/// third of the time before the lattice search); a free one shrinks its way by a
/// stride a step, and a turn on the spot (180° in 9 Sigmaban steps) is far shorter.
pub(crate) const STALL_STEPS: usize = 30;

/// The body-wide roll-outs (stage 2b and its rounds: tried only when no other roll-out
/// gave a valid plan) take at most this many times the strides of their way, plus
/// [`ROLLOUT_CAP_TURNS`] steps; the other roll-outs twice plus 40. From inside a
/// thin-walled cup (a 3.4 m way) the body-wide roll-out walked out, round the cup's side
/// and was 1.5 m from the target at its 127th step, and the plan came from the lattice
/// search after 80 ms (70 steps); now in 7 ms (62–64 steps). With [`STALL_STEPS`]
/// stopping trapped roll-outs the longer cap costs only the ones making progress. Given
/// to every roll-out, it made first plans sooner but plans from inside a cup 8 % longer
/// at the default budget (58.4 → 63.1 steps, seed 3: a long raw roll-out valid just
/// before the budget's end is hardly shortened, where a later first plan gets
/// [`LATE_PLAN_SHARE`] of its time).
pub(crate) const ROLLOUT_CAP_STRIDES: Real = 3.0;

/// See [`ROLLOUT_CAP_STRIDES`].
pub(crate) const ROLLOUT_CAP_TURNS: usize = 60;

/// The shortener keeps a plan's end within this share of the robot's tolerances when
/// the plan it shortens ends outside its usual margin (a keyhole's landing, which the
/// funnel finds within 99.9 % of them): it asked for an end within 95 %, which such a
/// target may not have, and no plan ending there was ever shortened (such a plan is
/// also cut over windows that keep its last steps, `Shortener::shorten`). Measured: a
/// POLY scene's funnel plan (seed 1403, scene 27: 50 steps of circling before a keyhole
/// by a triangle) 79 → 39 steps, 29 with the windows; CLUTTER seed 1404 scene 62 28 → 26
/// (with the windows); NAO-like POLY seed 1405 scene 50 26 → 24; with rounds
/// budgets the same plans as before on 100 scenes each of WALL, CLUTTER, POLY, FO,
/// BORDER, NO (seed 1401) and NAO-like POLY (seed 1404), one NAO-like CLUTTER scene of
/// 100 two steps shorter.
pub(crate) const SHORTEN_END_TOLERANCE: Real = 0.999;

/// The body-wide guides (stage 2b: tried only when no other roll-out gave a valid plan)
/// grow the obstacles by these multiples of the biped's half width, the next only while
/// no plan is valid yet (and not when the last found no way at all); the rounds then
/// alternate between them. Round a thin wall's end (a start inside a cup, its way out
/// back through the mouth and round a side) the first hugs the end too tightly for the
/// feet to turn round it, and the plan came from the lattice search after 55–110 ms;
/// with the growth doubled, body-guided roll-outs in 9–17 ms (U traps, seed 6, scenes 91
/// and 127; growths of 1.5 and 2.5 times did as well).
pub(crate) const BODY_GUIDE_WIDENINGS: [Real; 2] = [1.0, 2.0];

/// See [`STALL_STEPS`], m.
pub(crate) const STALL_PROGRESS: Real = 0.02;

/// The longest time budget: a longer one (up to `Duration::MAX`, as "no limit") is
/// taken as this, a day, within which the planner stops anyway once its rounds stop
/// improving the plan ([`AnytimeOptions::patience`]).
pub const MAX_TIME_BUDGET: Duration = Duration::from_secs(86_400);

/// The default time budget of [`AnytimeOptions`], ms.
pub const DEFAULT_BUDGET_MS: u64 = 6;

/// Until it has a first valid plan, the planner may run this many time budgets (the
/// roll-outs, then the lattice search): a valid plan matters more than latency.
pub const FIRST_PLAN_BUDGET_FACTOR: u32 = 30;

/// A first valid plan found after the budget's end (a hard scene: the roll-outs or the
/// lattice search needed longer), or in a scene with obstacles within this many budgets
/// of its end, still gets this many budgets of shortening: such a
/// first plan is often far from the shortest (a detour of twice the steps), and a few
/// milliseconds of shortening recover most of it. A plan found earlier keeps the end
/// (extending every first plan put the WALL p95 at 12 ms when the CPU ran 2.5× slower;
/// this extension ends within 1.5 budgets). Measured (session 17): a raw roll-out of
/// 100+ steps valid at 5.4 ms was left nearly unshortened; from inside a cup (U traps,
/// seed 3, two runs each) 60.4–62.0 → 57.2–57.6 mean steps; the generated kinds' means
/// and p95 unchanged on seeds 1300–1307 (p95 6.03–6.04 ms, p99 ≤ 7.1 ms).
pub const LATE_PLAN_GRACE: f64 = 0.5;

/// A first valid plan found after the budget's end gets this share of the time it took
/// as its shortening, when that is longer than [`LATE_PLAN_GRACE`] budgets: a plan found after
/// tens of milliseconds (a target inside a cup, reached through the funnel) is often
/// twice the length of the shortest, and 3 ms of shortening left it so. Measured on
/// U-shaped traps (`scripts/u-traps.py`, seed 2, 90 scenes, two runs each): from inside
/// a cup 62.7–63.1 → 60.8 mean steps; one target inside a cup (scene 44, best known 55)
/// 73–123 → 57 steps, for 35 → 51–80 ms. Plans found within the budget are unchanged.
pub const LATE_PLAN_SHARE: f64 = 0.5;

/// In a scene without obstacles (NO) the planner stops at this share of the time
/// budget (1.8 ms of the default 6 ms): there the first roll-outs and a few shortenings
/// give nearly all of the gain, and the latency target is 2 ms whatever the CPU (a
/// slower one ends with fewer improvements, not later). Measured on 150 NO scenes (seeds
/// 0–2, `experiment compare`): with 0.25 one scene of seed 0 and one of seed 2 ended 2
/// steps longer (+1.46 % over the best known plans instead of +1.30 %), with 0.3 none;
/// bench `plan_no_ms_p95` 1.65 ms (no cap) → 1.70 (0.3), 1.51 (0.25).
pub const CLEAR_SCENE_SHARE: f64 = 0.3;

/// Share of the time budget the final polish (the slower shortening of the best plan)
/// may take in a scene without obstacles (NO): there the roll-outs are near their
/// shortest already, and a longer polish only costs latency (measured: the same mean
/// steps on 100 NO scenes with the whole budget, 40 % more time). With obstacles the
/// polish runs to the budget's end (with the stretched plans it shortens FO and WALL
/// plans further: FO +1.9 → +1.0 % over the best known plans with the tails, WALL +0.9 →
/// +0.3 / +0.8 %).
pub const POLISH_SHARE: f64 = 0.12;

/// The tails stage (a scene with obstacles and a clear way) re-plans the rest of the
/// best plan from each of its first `TAIL_SHARE` footsteps. Measured on 150 FO scenes
/// (seeds 0–2, default budget) against the best known plans: without tails +1.9 /
/// +2.5 / +1.6 %; from the first quarter +1.3 / +1.4 / +1.2 %, from the first half
/// +1.0–1.3 / +0.8–1.1 / +0.5–1.0 % (timing noise), from all of them +1.4 / +1.4 / +1.0 %.
/// With 100 ms, 10 of the 11 tails that shortened a plan started in its first tenth.
pub const TAIL_SHARE: f64 = 0.5;

/// Share of the time budget the candidate loop (perturbed and guided roll-outs) may
/// take when the way is blocked; the polish then runs until the budget's end. Measured
/// on 60 generated scenes each (seed 0): mean steps over the planner's own 300 ms
/// plans went from +3.5 / +1.8 / +2.4 % (WALL / POLY / CLUTTER, loop to the end and a
/// 12 % polish) to +0.7–1.6 / 0.0–0.6 / +0.2 % (shares 0.3–0.5), at the same p95.
pub const BLOCKED_LOOP_SHARE: f64 = 0.5;

/// Options of [`Planner::plan_anytime`].
#[derive(Debug, Clone, PartialEq)]
pub struct AnytimeOptions {
    /// When to stop (default [`DEFAULT_BUDGET_MS`] ms).
    pub budget: Budget,
    /// Rounds without a shorter plan after which the loop stops early (default 6).
    pub patience: u32,
    /// Seed of the perturbed roll-outs.
    pub seed: u64,
    /// Step cap (default 200): of a roll-out, and of the plan returned — a longer one,
    /// however found, is not taken.
    pub max_steps: usize,
    /// Accept a start foot inside an obstacle (see [`PlanRequest::allow_start_in_obstacle`]).
    pub allow_start_in_obstacle: bool,
    /// Return only the plan's first `H` steps (the paper's on-line horizon), in
    /// `1..=max_steps`; `None` (default): the whole plan. The planner still plans to the
    /// target (a horizon does not shorten the search) and cuts the best plan it found:
    /// the cut plan is not `reached` (unless it has at most `H` steps), and is `valid`
    /// when the whole plan was (its first `H` footsteps are then feasible and clear). The
    /// first `H` steps of a failed attempt are never valid: they keep the attempt's
    /// problems except those about footsteps past the cut (so why no plan exists stays),
    /// and one more saying that no valid plan was found.
    pub horizon: Option<usize>,
    /// The plan this robot is walking (the last call's), to start from: re-planning
    /// every step or control cycle, planned afresh each time the planner may take
    /// another way round the same wall from one step to the next. The rest of the last
    /// plan is taken from the footstep of the start's side nearest the start, when
    /// within [`PREVIOUS_PLAN_DISTANCE`] and [`PREVIOUS_PLAN_ANGLE`] of it (where the
    /// robot stepped a little off the plan); the start replaces that footstep. The rest
    /// is offered after the first roll-outs, as it is when still valid (its steps
    /// clipped into the step set), else re-optimized onto the target and clear of the
    /// obstacles (a target or obstacles that moved) with the same steps, or completed
    /// with more (sources `previous-plan`, `previous-plan+repaired`,
    /// `previous-plan+completed`; a rest of more than [`REPAIR_MAX_STEPS`] only as it
    /// is, one past `max_steps` not at all). It is kept when strictly shorter than the
    /// best of the first roll-outs' plans, and the rounds go on from the best. `None`
    /// (default), or no footstep near the start: planned afresh. (Walking scenes step
    /// by step: `anytime_probe replan`, docs/results.md.)
    pub previous: Option<Vec<Footstep>>,
}

/// How far from the start the footstep of a previous plan ([`AnytimeOptions::previous`])
/// may be to be taken as where the robot stands, m.
pub const PREVIOUS_PLAN_DISTANCE: Real = 0.1;

/// How far the start's heading may be from that footstep's, rad (20°).
pub const PREVIOUS_PLAN_ANGLE: Real = 0.35;

/// The rest of a previous plan longer than this many steps is taken only as it is, not
/// re-optimized when it no longer fits ([`AnytimeOptions::previous`]): the solve over a
/// whole chain costs the cube of its steps (the deep cups' 60–80-step rests are
/// re-optimized within the default budget).
pub const REPAIR_MAX_STEPS: usize = 120;

/// Most footsteps of a previous plan ([`AnytimeOptions::previous`]).
pub const MAX_PREVIOUS_FOOTSTEPS: usize = 100_000;

impl Default for AnytimeOptions {
    fn default() -> Self {
        Self {
            budget: Budget::Time(Duration::from_millis(DEFAULT_BUDGET_MS)),
            patience: 6,
            seed: 0,
            max_steps: 200,
            allow_start_in_obstacle: false,
            horizon: None,
            previous: None,
        }
    }
}

/// The anytime planner's result.
#[derive(Debug, Clone, PartialEq)]
pub struct AnytimePlan {
    /// The best plan found (if none is valid, the best invalid attempt, with its
    /// problems).
    pub plan: Plan,
    /// When the first valid plan was found.
    pub first_valid: Option<Duration>,
    /// Time spent.
    pub elapsed: Duration,
    /// Which method produced the returned plan: `rollout`, `guided-rollout`,
    /// `body-guided-rollout`, `perturbed-rollout`, `assistant-rollout`
    /// ([`Planner::with_assistant`]), `lattice-search`, `previous-plan`
    /// ([`AnytimeOptions::previous`]), with `+completed` when the optimizer pulled a
    /// roll-out that stopped short onto the target, `+repaired` when it re-optimized a
    /// previous plan's rest, `+funnel` when the target's funnel joined it, `+tails` when
    /// a re-planned tail replaced its rest and `+shortened` when the optimizer shortened
    /// it; `none` when no plan is valid.
    pub source: String,
    /// Improvement rounds run.
    pub rounds: u32,
    /// Whether the lattice search (when it ran) explored its whole space, or a proof
    /// ([`certify`](super::certify)) showed that the scene has no plan at all: with no
    /// plan found, `true` means there is none in the search space.
    pub exhausted: bool,
}

/// For footsteps that stop short of the target: the steps a completion
/// (`Shortener::complete`) would at least take: to its cut, then [`steps_left`].
fn stopped_short(robot: &RobotConfig, f: &[Footstep], target: Pose2) -> Option<Real> {
    let k = cut_for_completion(robot, f, target)?;
    Some(k as Real + steps_left(robot, f[k].pose, target))
}

/// A previous plan's footsteps must be finite, within range and alternate
/// ([`AnytimeOptions::previous`]).
fn check_previous(f: &[Footstep]) -> Result<()> {
    if f.len() > MAX_PREVIOUS_FOOTSTEPS {
        return Err(crate::Error::InvalidInput(format!(
            "previous plan: at most {MAX_PREVIOUS_FOOTSTEPS} footsteps, got {}",
            f.len()
        )));
    }
    for (i, s) in f.iter().enumerate() {
        crate::geom::check_pose(&format!("previous plan: footstep {i}"), s.pose)?;
        if i > 0 && f[i - 1].foot == s.foot {
            return Err(crate::Error::InvalidInput(format!(
                "previous plan: footsteps {} and {i} are both the {} foot (sides alternate)",
                i - 1,
                s.foot.as_str()
            )));
        }
    }
    Ok(())
}

/// The rest of a previous plan from the start ([`AnytimeOptions::previous`]): the start,
/// then the footsteps after the one of its side nearest it, if that one is near enough
/// and has a footstep after it.
fn previous_rest(previous: &[Footstep], start: (Foot, Pose2)) -> Option<Vec<Footstep>> {
    let (foot, pose) = start;
    let near = |f: &Footstep| {
        let d = (f.pose.position() - pose.position()).norm();
        let a = crate::geom::wrap_angle(f.pose.theta - pose.theta).abs();
        (f.foot == foot && d <= PREVIOUS_PLAN_DISTANCE && a <= PREVIOUS_PLAN_ANGLE)
            .then_some(d + 0.1 * a)
    };
    let k = previous[..previous.len().saturating_sub(1)]
        .iter()
        .enumerate()
        .filter_map(|(k, f)| Some((k, near(f)?)))
        .min_by(|a, b| a.1.total_cmp(&b.1))?
        .0;
    let mut rest = Vec::with_capacity(previous.len() - k);
    rest.push(Footstep { foot, pose });
    rest.extend_from_slice(&previous[k + 1..]);
    Some(rest)
}

/// Keeps a plan's first `h` steps ([`AnytimeOptions::horizon`]). The first footsteps of
/// a valid plan are a valid horizon. Those of a failed attempt are not, whatever their
/// own check says (they may lead into a trap): they keep the attempt's problems that are
/// not about a footstep past the cut (why no plan exists, or what was tried), and one
/// more saying so.
fn cut_to_horizon(plan: &mut Plan, h: usize) {
    if plan.footsteps.len() <= h + 1 {
        return;
    }
    plan.footsteps.truncate(h + 1);
    plan.steps = h;
    plan.reached = false;
    if !plan.valid {
        plan.problems
            .retain(|m| footstep_index(m).is_none_or(|i| i <= h));
        plan.problems.push(format!(
            "no valid plan to the target was found: these are the first {h} steps of a failed attempt"
        ));
    }
}

/// The footstep a checker's problem is about (`"footstep 7 (left) collides …"`,
/// `"footstep 7: …"`), if any.
fn footstep_index(problem: &str) -> Option<usize> {
    problem
        .strip_prefix("footstep ")?
        .split(|c: char| !c.is_ascii_digit())
        .next()?
        .parse()
        .ok()
}

/// A plan's end error as shares of the robot's distance and angle tolerances.
fn end_error(robot: &RobotConfig, f: &[Footstep], target: Pose2) -> (Real, Real) {
    let last = f[f.len() - 1].pose;
    (
        (last.position() - target.position()).norm() / robot.distance_tolerance,
        crate::geom::wrap_angle(last.theta - target.theta).abs() / robot.angle_tolerance(),
    )
}

/// The problem reported for a start proved trapped ([`certify::prove_first_step`]).
fn trapped_start(scene: &Scene) -> String {
    format!(
        "no plan exists: the start is trapped: every feasible step of the {} foot from it \
         meets an obstacle or the support foot (proved over the whole step set)",
        scene.start.0.other()
    )
}

impl Planner {
    /// Plans in a scene with any obstacles: a valid plan whenever the search space holds
    /// one (module docs), then shorter ones until the budget is spent.
    ///
    /// # Errors
    /// [`crate::Error::InvalidInput`] for a bad scene (non-finite or out-of-range
    /// numbers, start or target inside an obstacle, target beyond `max_steps`, a
    /// horizon outside `1..=max_steps`).
    pub fn plan_anytime(&mut self, scene: &Scene, opts: &AnytimeOptions) -> Result<AnytimePlan> {
        if let Some(h) = opts
            .horizon
            .filter(|&h| (h == 0 || h > opts.max_steps) && opts.max_steps > 0)
        {
            return Err(crate::Error::InvalidInput(format!(
                "horizon must be in 1..=max_steps ({}), got {h}",
                opts.max_steps
            )));
        }
        if let Some(p) = &opts.previous {
            check_previous(p)?;
        }
        let mut a = self.plan_anytime_whole(scene, opts)?;
        if let Some(h) = opts.horizon {
            cut_to_horizon(&mut a.plan, h);
        }
        Ok(a)
    }

    /// [`Planner::plan_anytime`] without the horizon.
    fn plan_anytime_whole(&mut self, scene: &Scene, opts: &AnytimeOptions) -> Result<AnytimePlan> {
        use rand::SeedableRng;
        let t0 = Instant::now();
        // A budget past MAX_TIME_BUDGET is that (`Duration::MAX`, "no limit", would
        // overflow the deadlines).
        let opts = &AnytimeOptions {
            budget: match opts.budget {
                Budget::Time(d) => Budget::Time(d.min(MAX_TIME_BUDGET)),
                b @ Budget::Rounds(_) => b,
            },
            ..opts.clone()
        };
        let mut req = PlanRequest::from_scene(scene);
        req.max_steps = opts.max_steps;
        req.allow_start_in_obstacle = opts.allow_start_in_obstacle;
        req.validate_with(&self.robot, self.clip.geometry())?;
        // A trapped start is proved in microseconds (and an open one found in fewer):
        // no need to search. (The proof is open for a start already on the target.)
        let start_proof = if scene.obstacle_count() == 0 {
            Proof::Open
        } else {
            certify::prove_first_step(&self.robot, self.clip.geometry(), scene)
        };
        if start_proof == Proof::Blocked {
            return Ok(AnytimePlan {
                plan: Plan {
                    steps: 0,
                    footsteps: vec![Footstep {
                        foot: scene.start.0,
                        pose: scene.start.1,
                    }],
                    reached: false,
                    valid: false,
                    problems: vec![trapped_start(scene)],
                },
                first_valid: None,
                elapsed: t0.elapsed(),
                source: "none".to_string(),
                rounds: 0,
                exhausted: true,
            });
        }
        // The deadline moves once: a first valid plan found after it gets
        // LATE_PLAN_GRACE budgets of shortening, or LATE_PLAN_SHARE of the time it took
        // when longer (below, in `offer`).
        // A scene without obstacles stops at CLEAR_SCENE_SHARE of the budget.
        let deadline = std::cell::Cell::new(match opts.budget {
            Budget::Time(d) if scene.obstacle_count() == 0 => {
                Some(t0 + d.mul_f64(CLEAR_SCENE_SHARE))
            }
            Budget::Time(d) => Some(t0 + d),
            Budget::Rounds(_) => None,
        });
        let max_rounds = match opts.budget {
            Budget::Rounds(n) => n,
            Budget::Time(_) => u32::MAX,
        };
        // Until a first valid plan is found the planner may use up to
        // FIRST_PLAN_BUDGET_FACTOR budgets: a valid plan matters more than latency.
        let first_deadline = match opts.budget {
            Budget::Time(d) => Some(t0 + d * FIRST_PLAN_BUDGET_FACTOR),
            Budget::Rounds(_) => None,
        };
        let out_of_time = || deadline.get().is_some_and(|d| Instant::now() >= d);
        let robot = self.robot.clone();
        let clip = self.clip.clone();
        let shortener = |deadline| Shortener {
            robot: &robot,
            clip: clip.clone(),
            circles: &scene.circles,
            polygons: &scene.polygons,
            target: scene.target,
            iterations: 30,
            deadline,
            goal_tolerance: 1.0,
        };
        // A plan whose end is valid but outside GOAL_MARGIN of the tolerances (a keyhole's
        // landing, found within 99.9 % of them) is shortened keeping an end as good as
        // its own (SHORTEN_END_TOLERANCE).
        let end_tolerance = |f: &[Footstep]| {
            let (d, a) = end_error(&robot, f, scene.target.1);
            let e = d.max(a);
            if e > super::optimize::GOAL_MARGIN {
                (e * (1.0 + 1e-9)).min(SHORTEN_END_TOLERANCE) / super::optimize::GOAL_MARGIN
            } else {
                1.0
            }
        };
        let mut best: Option<(Vec<Footstep>, String)> = None;
        let mut first_valid = None;
        // A plan past the step cap was found (and not taken).
        let capped = std::cell::Cell::new(false);
        let mut fallback: Option<Vec<Footstep>> = None;
        let ok = |f: &[Footstep], reached: bool| {
            reached
                && check_footsteps_with(&clip, &robot, f, &scene.circles, &scene.polygons)
                    .is_empty()
        };
        // Offer a candidate (`valid`: it reached the target and passed `ok`): keep it if
        // valid and shorter, then shorten it.
        let mut offer = |f: Vec<Footstep>,
                         valid: bool,
                         src: &str,
                         best: &mut Option<(Vec<Footstep>, String)>,
                         fallback: &mut Option<Vec<Footstep>>|
         -> bool {
            // No plan longer than the step cap: one past it (a completion, the funnel's
            // chain) is kept, cut at the cap, only as the fallback attempt.
            let (f, valid) = if f.len() > opts.max_steps + 1 {
                capped.set(capped.get() || valid);
                (f[..=opts.max_steps].to_vec(), false)
            } else {
                (f, valid)
            };
            if !valid {
                if fallback.is_none() {
                    *fallback = Some(f);
                }
                return false;
            }
            if first_valid.is_none() {
                first_valid = Some(t0.elapsed());
                if let (Budget::Time(d), Some(end)) = (opts.budget, deadline.get()) {
                    let now = Instant::now();
                    if now >= end {
                        let grace = d
                            .mul_f64(LATE_PLAN_GRACE)
                            .max(t0.elapsed().mul_f64(LATE_PLAN_SHARE));
                        deadline.set(Some(now + grace));
                    } else if scene.obstacle_count() > 0 && now + d.mul_f64(LATE_PLAN_GRACE) > end {
                        // Found in the budget's last half: it still gets half a budget
                        // (so at most 1.5 budgets in all, 9 ms by default, whatever the
                        // CPU's speed).
                        deadline.set(Some(now + d.mul_f64(LATE_PLAN_GRACE)));
                    }
                }
            }
            let bl = best.as_ref().map_or(usize::MAX, |b| b.0.len());
            // Only a candidate that can beat the best after shortening is worth it.
            if f.len() > bl {
                return false;
            }
            let sh = Shortener {
                goal_tolerance: end_tolerance(&f),
                ..shortener(deadline.get())
            };
            let mut cur = f;
            let mut tag = src.to_string();
            while !out_of_time() {
                match sh.shorten(&cur, true, false) {
                    Some(s) => {
                        cur = s;
                        if !tag.ends_with("+shortened") {
                            tag.push_str("+shortened");
                        }
                    }
                    None => break,
                }
            }
            if cur.len() < bl {
                *best = Some((cur, tag));
                true
            } else {
                false
            }
        };

        // 0. The rest of the plan the robot walks (AnytimeOptions::previous), offered
        // after the first roll-outs (below).
        let warm_rest = opts
            .previous
            .as_deref()
            .and_then(|p| previous_rest(p, scene.start));

        // The guide, when something may stand in the way.
        let (s_pos, t_pos) = (scene.start.1.position(), scene.target.1.position());
        let straight = (t_pos - s_pos).norm();
        let mut guide_path: Option<Vec<crate::geom::Vec2>> = None;
        let mut blocked = false;
        let mut way = straight;
        // The way round the obstacles grown by `inflate`: a 2-D field over the planning
        // box, searched from the target until it has what the path from the start reads.
        let plan_box = scene.planning_bounds(1.0);
        let guide_round = |inflate: Real| {
            let field = Field {
                circles: &scene.circles,
                polygons: &scene.polygons,
                bounds: plan_box,
                margin: 1.0,
                h: 0.05,
                inflate,
            };
            Guide::path_between(s_pos, t_pos, &field)
        };
        if scene.obstacle_count() > 0 {
            if let Some(p) = guide_round(0.5 * robot.foot_width) {
                way = path_length(&p);
                blocked = way > 1.01 * straight;
                guide_path = Some(p);
            }
        }
        // A roll-out's step cap: twice the way's strides plus 40 steps of turning; the
        // body-wide roll-outs, tried only when nothing else gave a valid plan, three times
        // plus 60 (ROLLOUT_CAP_STRIDES, ROLLOUT_CAP_TURNS).
        let way_cap = |w: Real, (k, turns): (Real, usize)| {
            ((k * w / robot.max_forward.max(1e-3)) as usize + turns).min(req.max_steps)
        };
        let cap0 = way_cap(way, (2.0, 40));
        let cap = |best: &Option<(Vec<Footstep>, String)>| {
            best.as_ref().map_or(cap0, |b| cap0.min(b.0.len() - 1))
        };
        let carrots: [Real; 3] = [0.6, 0.35, 1.0];

        // 1. The deterministic roll-outs (guided ones too when the way is blocked), then
        // offered valid and shortest first: the shortest is shortened first, and a longer
        // one only when it can still beat it (a wall's direct way round may need 27 raw
        // steps where the guided roll-outs need 41, and shortening the 41 first spent
        // the budget).
        // Each candidate (footsteps, reached) is checked once, then the valid ones come
        // first, shortest first.
        let rank = |c: Vec<(Vec<Footstep>, bool, &'static str)>| {
            let mut c: Vec<_> = c.into_iter().map(|(f, r, t)| (ok(&f, r), f, t)).collect();
            c.sort_by_key(|(v, f, _)| (!*v, f.len()));
            c
        };
        let mut cands = Vec::with_capacity(3);
        if let (true, Some(p)) = (blocked, &guide_path) {
            for &l in &carrots[..2] {
                let (f, r) = self.guided_rollout(&req, Some(p), l, cap0, first_deadline, None);
                cands.push((f, r, "guided-rollout"));
            }
        }
        let (f, r) = self.guided_rollout(&req, None, 0.0, cap0, first_deadline, None);
        cands.push((f, r, "rollout"));
        if !blocked {
            // A clear way: roll-outs towards carrots on it too, each facing along the
            // way. From a start facing away the actor may walk backwards and turn late
            // (a slow way for a robot whose backward steps are short); the carrots make
            // it turn to face the way first, and the shorter of the two is kept.
            let straight_path = [s_pos, t_pos];
            let p: &[crate::geom::Vec2] = guide_path.as_deref().unwrap_or(&straight_path);
            for &l in &carrots[..2] {
                let (f, r) = self.guided_rollout(&req, Some(p), l, cap0, first_deadline, None);
                cands.push((f, r, "guided-rollout"));
            }
        }
        if let (true, Some(a)) = (blocked, self.assistant.as_deref_mut()) {
            let (f, r) = a.guided_rollout(&req, None, 0.0, cap0, first_deadline, None);
            cands.push((f, r, "assistant-rollout"));
        }
        let ranked = rank(cands);
        let mut short: Vec<(Real, Vec<Footstep>, &'static str)> = Vec::new();
        let mut attempts: Vec<(Vec<Footstep>, &'static str)> = Vec::new();
        for (v, f, tag) in ranked {
            if !v {
                if let Some(e) = stopped_short(&robot, &f, scene.target.1) {
                    short.push((e, f.clone(), tag));
                }
                attempts.push((f.clone(), tag));
            }
            offer(f, v, tag, &mut best, &mut fallback);
        }
        // The previous plan's rest, as it is when valid, else re-optimized with the same
        // steps or completed with more: after the first roll-outs, so that it wins only
        // when shorter than the best of them. (Offered first, it took the budget's
        // shortening from them: walking with 1 cm landing errors, FO +2.4 % and CLUTTER
        // +1.4 % more steps than planning afresh every step; offered here, within 0.2 %.)
        // A rest past the step cap is not taken; one longer than REPAIR_MAX_STEPS only
        // as it is (the whole-chain solve costs the cube of its steps).
        if let Some(rest) = warm_rest.filter(|r| r.len() <= opts.max_steps + 1) {
            // (A rest ending in a keyhole keeps its end: SHORTEN_END_TOLERANCE.)
            let sh = Shortener {
                goal_tolerance: end_tolerance(&rest),
                ..shortener(if best.is_some() {
                    deadline.get()
                } else {
                    first_deadline
                })
            };
            let chain = Chain::of(&robot, &rest);
            let found = match sh.accept(&chain) {
                Some(f) => Some((f, "previous-plan")),
                None if rest.len() > REPAIR_MAX_STEPS + 1 => None,
                None => match sh.solve(chain, false) {
                    Some(f) => Some((f, "previous-plan+repaired")),
                    None => sh.complete(&rest).map(|f| (f, "previous-plan+completed")),
                },
            };
            if let Some((f, tag)) = found {
                offer(f, true, tag, &mut best, &mut fallback);
            }
        }
        // 2. Roll-outs that stopped short of the target, completed by the solver
        // (Shortener::complete), the most promising first.
        short.sort_by(|a, b| a.0.total_cmp(&b.0));
        for (e, f, tag) in short.into_iter().take(COMPLETE_TRIES) {
            let bl = best
                .as_ref()
                .map_or(Real::INFINITY, |b| (b.0.len() - 1) as Real);
            if e + 2.0 > bl {
                continue;
            }
            let dl = if best.is_some() {
                deadline.get()
            } else {
                first_deadline
            };
            if let Some(g) = shortener(dl).complete(&f) {
                offer(
                    g,
                    true,
                    &format!("{tag}+completed"),
                    &mut best,
                    &mut fallback,
                );
            }
        }

        // 2b. Still nothing valid: the guide may lead through a slot the feet cannot pass
        // (a point with the foot's half-width fits a 13 cm gap in a wall; two feet do
        // not), or round a corner too tightly for the body (the plain guide hugs a box's
        // end at half a foot's width; the carrots then pull the feet into it). The way
        // round with the obstacles grown by half the biped's narrowest width: guided
        // roll-outs along it, now and in the rounds below (cheap: before the funnel).
        // When those fail too, the same with the growth doubled (BODY_GUIDE_WIDENINGS).
        let mut body_paths: Vec<(Vec<crate::geom::Vec2>, usize)> = Vec::new();
        for &k in &BODY_GUIDE_WIDENINGS {
            if best.is_some() || scene.obstacle_count() == 0 {
                break;
            }
            let grown = k * super::guide::body_half_width(&robot, clip.geometry());
            let Some(p) = guide_round(grown) else {
                // No way at this growth: none at a larger one either.
                break;
            };
            let c = way_cap(path_length(&p), (ROLLOUT_CAP_STRIDES, ROLLOUT_CAP_TURNS));
            let mut cands = Vec::with_capacity(2);
            for &l in &carrots[..2] {
                let (f, r) = self.guided_rollout(&req, Some(&p), l, c, first_deadline, None);
                cands.push((f, r, "body-guided-rollout"));
            }
            for (v, f, tag) in rank(cands) {
                if !v {
                    attempts.push((f.clone(), tag));
                }
                offer(f, v, tag, &mut best, &mut fallback);
            }
            body_paths.push((p, c));
        }

        // 2c. Still nothing valid: the target's funnel (footsteps a few steps before it,
        // searched backwards), joined by the roll-outs' valid prefixes. A target flanked
        // by obstacles may be reachable only through a keyhole no roll-out lands in.
        let mut funnel: Option<Funnel> = None;
        if best.is_none() {
            let fu = Funnel::build(&robot, &clip, scene, first_deadline);
            let joined = attempts
                .iter()
                .filter_map(|(f, tag)| Some((fu.join_attempt(&robot, &clip, scene, f)?, *tag)))
                .min_by_key(|(g, _)| g.len());
            if let Some((g, tag)) = joined {
                let v = ok(&g, true);
                offer(g, v, &format!("{tag}+funnel"), &mut best, &mut fallback);
            }
            funnel = Some(fu);
        }

        // 3. Perturbed roll-outs; round a blocked way only for BLOCKED_LOOP_SHARE of the
        // budget, the rest goes to the polish.
        let loop_over = || match opts.budget {
            Budget::Time(d) => blocked && Instant::now() >= t0 + d.mul_f64(BLOCKED_LOOP_SHARE),
            Budget::Rounds(_) => false,
        };
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(opts.seed);
        let mut rounds = 0;
        let mut idle = 0;
        while rounds < max_rounds
            && (best.is_some() && !out_of_time() && idle < opts.patience && !loop_over()
                || best.is_none() && first_deadline.is_none_or(|d| Instant::now() < d))
        {
            let dl = if best.is_some() {
                deadline.get()
            } else {
                first_deadline
            };
            rounds += 1;
            let mut improved = false;
            let mut cands = Vec::with_capacity(2);
            let c = cap(&best);
            if !blocked || rounds % 2 == 0 {
                let (f, r) = self.guided_rollout(&req, None, 0.0, c, dl, Some(&mut rng));
                cands.push((f, r, "perturbed-rollout"));
            }
            let body_path = body_paths.get((rounds as usize / 2) % body_paths.len().max(1));
            if let (true, Some((p, bc))) = (best.is_none() && rounds % 2 == 1, body_path) {
                let l = carrots[rounds as usize % carrots.len()];
                let (f, r) = self.guided_rollout(&req, Some(p), l, *bc, dl, Some(&mut rng));
                cands.push((f, r, "body-guided-rollout"));
            } else if let (true, Some(p)) = (blocked || best.is_none(), &guide_path) {
                let l = carrots[rounds as usize % carrots.len()];
                let (f, r) = self.guided_rollout(&req, Some(p), l, c, dl, Some(&mut rng));
                cands.push((f, r, "guided-rollout"));
            }
            if let (true, Some(a)) = (blocked && rounds % 2 == 1, self.assistant.as_deref_mut()) {
                let (f, r) = a.guided_rollout(&req, None, 0.0, c, dl, Some(&mut rng));
                cands.push((f, r, "assistant-rollout"));
            }
            for (v, f, tag) in rank(cands) {
                let joined = match (&funnel, v || best.is_some()) {
                    (Some(fu), false) => fu.join_attempt(&robot, &clip, scene, &f),
                    _ => None,
                };
                improved |= offer(f, v, tag, &mut best, &mut fallback);
                if let Some(g) = joined {
                    let v = ok(&g, true);
                    improved |= offer(g, v, &format!("{tag}+funnel"), &mut best, &mut fallback);
                }
            }
            if improved {
                idle = 0;
            } else {
                idle += 1;
            }
            if best.is_none() && rounds >= 8 {
                break;
            }
        }

        // 4a. Tails (obstacles but a clear way: FO, a robot beside the way): from each
        // footstep `k` of the first TAIL_SHARE of the best plan,
        // the actor's roll-out, shortened once on its own, replaces the plan's rest when
        // shorter.
        if !blocked && scene.obstacle_count() > 0 {
            if let Some((b, tag)) = best.as_mut() {
                let sh = shortener(deadline.get());
                let mut sub = req.clone();
                let mut k = 1;
                while k + 3 < b.len() && (k as f64) <= TAIL_SHARE * b.len() as f64 && !out_of_time()
                {
                    let rest = b.len() - 1 - k;
                    sub.start = (b[k].foot, b[k].pose);
                    let (t, r) = self.guided_rollout(&sub, None, 0.0, rest, deadline.get(), None);
                    if r && ok(&t, true) {
                        let t = sh.shorten(&t, true, true).unwrap_or(t);
                        let mut f = b[..k].to_vec();
                        f.extend_from_slice(&t);
                        if f.len() < b.len() && ok(&f, true) {
                            *b = f;
                            if !tag.ends_with("+tails") {
                                tag.push_str("+tails");
                            }
                        }
                    }
                    k += 1;
                }
            }
        }

        // 4b. Polish the best plan with the slower, stronger shortening: with obstacles
        // to the budget's end, and when the cuts fail the stretched plans
        // ([`Shortener::shorten_extended`]); without obstacles (NO) for at most
        // POLISH_SHARE of the budget (and within it).
        if let Some((b, tag)) = best.as_mut() {
            let extended = scene.obstacle_count() > 0;
            let polish = Shortener {
                goal_tolerance: end_tolerance(b),
                ..shortener(match opts.budget {
                    Budget::Time(d) => deadline.get().map(|end| {
                        if extended {
                            end
                        } else {
                            (Instant::now() + d.mul_f64(POLISH_SHARE)).min(end)
                        }
                    }),
                    Budget::Rounds(_) => None,
                })
            };
            // The best plan came out of `offer`, whose hard cuts all failed on it (or
            // its time ran out): the first polish tries the soft cuts only.
            let mut hard = false;
            while polish.deadline.is_none_or(|d| Instant::now() < d) {
                let shorter = polish
                    .shorten(b, hard, true)
                    .or_else(|| extended.then(|| polish.shorten_extended(b)).flatten());
                match shorter {
                    Some(s) => {
                        hard = true;
                        *b = s;
                        if !tag.ends_with("+shortened") {
                            tag.push_str("+shortened");
                        }
                    }
                    None => break,
                }
            }
        }

        // 6. Nothing valid: first the proof that no plan exists at all (the target's
        // stances all blocked), then the lattice search.
        let mut exhausted = false;
        let mut lattice_capped = false;
        let mut proved: Option<String> = None;
        // (The start was proved open or undecided above.)
        let mut stance_proof = Proof::Unknown;
        if best.is_none() {
            stance_proof = certify::prove_stance(&robot, clip.geometry(), scene);
            if stance_proof == Proof::Blocked {
                proved = Some(format!(
                    "no plan exists: the target cannot be stepped onto: every footstep of the \
                     {} foot from which one feasible step lands the {} foot within the \
                     tolerances of the target meets an obstacle (proved over the whole step set)",
                    scene.target.0.other(),
                    scene.target.0
                ));
            }
            exhausted = proved.is_some();
        }
        if best.is_none() && proved.is_none() {
            // The completeness guarantee gets at least the (scene's) budget of its own,
            // and in any case up to the FIRST_PLAN_BUDGET_FACTOR deadline.
            let remaining = first_deadline.map(|d| {
                d.saturating_duration_since(Instant::now()).max(
                    deadline
                        .get()
                        .map_or(Duration::ZERO, |e| e.saturating_duration_since(t0)),
                )
            });
            let (found, end) =
                self.lattice_search(scene, opts.max_steps, remaining, funnel.as_ref());
            exhausted = end == super::lattice_search::LatticeEnd::Exhausted;
            lattice_capped = end == super::lattice_search::LatticeEnd::Capped;
            if let Some(f) = found {
                let v = ok(&f, true);
                offer(f, v, "lattice-search", &mut best, &mut fallback);
            }
        }

        let (footsteps, source, reached) = if let Some((f, s)) = best {
            (f, s, true)
        } else {
            {
                let f = fallback.unwrap_or_else(|| {
                    vec![Footstep {
                        foot: scene.start.0,
                        pose: scene.start.1,
                    }]
                });
                let reached = {
                    let last = f[f.len() - 1];
                    let obs = self.observe((last.foot, last.pose), scene.target, &[]);
                    self.is_reached(&obs)
                };
                (f, "none".to_string(), reached)
            }
        };
        let mut problems =
            check_footsteps_with(&clip, &robot, &footsteps, &scene.circles, &scene.polygons);
        // No valid plan: say why, as far as known (the attempt returned may still reach the
        // target through an obstacle).
        if let Some(p) = proved {
            problems.push(p);
        } else if source == "none" {
            // Where the guide found no way at all, say so: a larger budget rarely helps.
            let enclosed = if scene.obstacle_count() > 0 && guide_path.is_none() {
                "; the start and the target look walled off from each other: no way as wide \
                 as a foot leads from one to the other between the obstacles (feet step over \
                 only what is narrower than a step), so a larger budget is unlikely to find one"
            } else {
                ""
            };
            if start_proof == Proof::Unknown && !has_clear_first_step(&robot, scene) {
                problems.push(format!(
                    "the start looks trapped: every feasible step of the {} foot from the start \
                     meets an obstacle (on a dense sample of the steps: a narrower clear one \
                     cannot be ruled out)",
                    scene.start.0.other()
                ));
            }
            problems.push(
                if stance_proof == Proof::Unknown && !has_clear_stance(&robot, scene) {
                    format!(
                        "the target cannot be stepped onto: every {} footstep from which one \
                     feasible step lands the {} foot on the target (sampled densely) meets an \
                     obstacle",
                        scene.target.0.other(),
                        scene.target.0
                    )
                } else if capped.get() || !reached && footsteps.len() > opts.max_steps {
                    format!(
                        "target not reached within the step cap of {} footsteps{} (raise \
                     max_steps, the CLI's --max-steps)",
                        opts.max_steps,
                        if capped.get() {
                            ": a longer valid plan was found"
                        } else {
                            ""
                        }
                    )
                } else if exhausted {
                    format!(
                        "no plan of at most {} steps exists in the planner's search space (the \
                     lattice search explored all of it)",
                        opts.max_steps
                    )
                } else if lattice_capped {
                    format!(
                        "no valid plan found: the lattice search stopped at its cap of {} \
                     expansions without one (a very large or closed-off scene){enclosed}",
                        super::lattice_search::MAX_EXPANSIONS
                    )
                } else if reached {
                    format!("no valid plan found within the budget{enclosed}")
                } else {
                    format!("target not reached within the budget{enclosed}")
                },
            );
        }
        Ok(AnytimePlan {
            plan: Plan {
                steps: footsteps.len() - 1,
                footsteps,
                reached,
                valid: problems.is_empty(),
                problems,
            },
            first_valid,
            elapsed: t0.elapsed(),
            source,
            rounds,
            exhausted,
        })
    }

    /// A guarded roll-out of at most `cap` steps (stopping at `deadline`), towards
    /// carrots `ahead` metres along `path` then the target, or straight to the target
    /// without a path; with `noise`, actions are perturbed.
    fn guided_rollout(
        &mut self,
        req: &PlanRequest,
        path: Option<&[crate::geom::Vec2]>,
        ahead: Real,
        cap: usize,
        deadline: Option<Instant>,
        mut noise: Option<&mut rand_xoshiro::Xoshiro256PlusPlus>,
    ) -> (Vec<Footstep>, bool) {
        use rand_distr::{Distribution, StandardNormal};
        let mut footsteps = Vec::with_capacity(64);
        let mut cur = req.start;
        footsteps.push(Footstep {
            foot: cur.0,
            pose: cur.1,
        });
        let mut reached =
            self.is_reached(&self.observe_all(cur, req.target, &req.obstacles, &req.polygons));
        let mut final_leg = path.is_none();
        let mut carrot = Carrot::default();
        // What is left of the way (the path beyond the carrot's progress, then the
        // distance to the target): a roll-out that does not shorten it by STALL_PROGRESS
        // in STALL_STEPS steps is stopped.
        let path_len = path.map(path_length);
        let (mut least, mut since) = (Real::INFINITY, 0);
        // The clock is read every 16 steps (a step costs a few µs), every step in a
        // crowded scene (each guarded step tests every obstacle: a 16-step chunk among
        // 4 096 pebbles took tens of ms, and overran the first-plan cap several times).
        let every = if crate::scene::Near::crowded(req.obstacles.len() + req.polygons.len()) {
            1
        } else {
            16
        };
        while !reached && footsteps.len() <= cap {
            if footsteps.len() % every == 0 && deadline.is_some_and(|d| Instant::now() >= d) {
                break;
            }
            let goal = if final_leg {
                req.target
            } else if let Some((c, th)) = path.and_then(|p| {
                // The sight test, from the support foot's centre against the obstacles
                // themselves, is skipped in a crowded scene (past 16 obstacles: a chain
                // of robots, a field of pebbles), where each test would cost a pass over
                // them all; measured on U traps, testing up to 64 changed nothing.
                carrot.next_visible(p, cur.1.position(), ahead, |a, b| {
                    every == 1 || segment_clear(&req.obstacles, &req.polygons, 1e-3, a, b)
                })
            }) {
                (req.target.0, Pose2::new(c.x, c.y, th))
            } else {
                final_leg = true;
                req.target
            };
            let left = match (final_leg, path_len) {
                (false, Some(l)) => l - carrot.progress(),
                _ => (req.target.1.position() - cur.1.position()).norm(),
            };
            if left < least - STALL_PROGRESS {
                (least, since) = (left, footsteps.len());
            } else if footsteps.len() - since > STALL_STEPS {
                break;
            }
            let obs = self.observe_all(cur, goal, &req.obstacles, &req.polygons);
            let mut a = self.act(&obs);
            if let Some(rng) = noise.as_deref_mut() {
                for (k, v) in a.iter_mut().enumerate() {
                    let z: f32 = StandardNormal.sample(rng);
                    *v += Real::from(super::ROLLOUT_NOISE * z) * self.scale[k];
                }
            }
            let mut f = self.place(cur, a);
            if crate::scene::foot_collides_any(&self.robot, f.pose, &req.obstacles, &req.polygons) {
                if let Some(g) = self.guarded_step(cur, &obs, a, &req.obstacles, &req.polygons) {
                    f = g;
                }
            }
            footsteps.push(f);
            cur = (f.foot, f.pose);
            reached =
                self.is_reached(&self.observe_all(cur, req.target, &req.obstacles, &req.polygons));
        }
        (footsteps, reached)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::sim;
    use crate::experiments::scenes::SceneKind;
    use crate::geom::{Circle, ConvexPolygon};
    use crate::model::Model;

    /// The plan of `s` with a budget of `rounds` rounds, checked valid.
    fn valid_plan(p: &mut Planner, s: &Scene, rounds: u32) -> AnytimePlan {
        let opts = AnytimeOptions {
            budget: Budget::Rounds(rounds),
            ..AnytimeOptions::default()
        };
        let a = p.plan_anytime(s, &opts).unwrap();
        assert!(a.plan.valid, "{:?}", a.plan.problems);
        a
    }

    fn wall_scene() -> Scene {
        let mut s = Scene::new(
            (Foot::Left, Pose2::new(-1.2, 0.1, 0.0)),
            (Foot::Right, Pose2::new(0.4, 0.0, 0.0)),
        );
        // A wall of robots across the way, and a box beside it.
        for k in 0..4 {
            s.circles
                .push(Circle::new(-0.4, -0.36 + 0.24 * f64::from(k), 0.15));
        }
        s.polygons
            .push(ConvexPolygon::from_box(-0.5, 0.45, -0.3, 0.6).unwrap());
        s
    }

    #[test]
    fn plans_round_a_wall_validly_and_deterministically() {
        let mut p = Planner::new(&Model::embedded().unwrap());
        let s = wall_scene();
        // The plain roll-out walks into the wall.
        let mut req = PlanRequest::from_scene(&s);
        req.guard = false;
        assert!(!p.plan(&req).unwrap().valid);
        let opts = AnytimeOptions {
            budget: Budget::Rounds(4),
            ..AnytimeOptions::default()
        };
        let a = p.plan_anytime(&s, &opts).unwrap();
        assert!(a.plan.valid && a.plan.reached, "{:?}", a.plan.problems);
        assert!(super::super::check_scene_plan(&p.robot, &a.plan.footsteps, &s).is_empty());
        assert!(a.first_valid.is_some());
        assert_eq!(a.plan.steps, a.plan.footsteps.len() - 1);
        let b = p.plan_anytime(&s, &opts).unwrap();
        assert_eq!(a.plan, b.plan, "rounds budgets are deterministic");
    }

    #[test]
    fn never_longer_than_the_roll_out_and_shortens_some() {
        let mut p = Planner::new(&Model::embedded().unwrap());
        let mut shorter = 0;
        for i in 0..8 {
            let a = 0.8 * f64::from(i);
            let s = Scene::new(
                (Foot::Left, Pose2::new(1.5 * a.cos(), 1.5 * a.sin(), -a)),
                (Foot::Right, Pose2::new(0.0, 0.0, 0.0)),
            );
            let base = p.plan(&PlanRequest::from_scene(&s)).unwrap();
            let opts = AnytimeOptions {
                budget: Budget::Rounds(3),
                ..AnytimeOptions::default()
            };
            let any = p.plan_anytime(&s, &opts).unwrap();
            assert!(any.plan.valid, "{:?}", any.plan.problems);
            if base.valid {
                assert!(any.plan.steps <= base.steps);
                shorter += usize::from(any.plan.steps < base.steps);
            }
        }
        assert!(shorter > 0, "the optimizer never shortened a roll-out");
    }

    #[test]
    fn tails_shorten_plans_beside_an_obstacle() {
        use crate::experiments::scenes::{generate, SceneKind};
        let mut p = Planner::new(&Model::embedded().unwrap());
        let opts = AnytimeOptions {
            budget: Budget::Rounds(2),
            ..AnytimeOptions::default()
        };
        let mut tails = 0;
        for i in 14..32 {
            // No tails without obstacles (module docs, 4).
            let c = generate(SceneKind::No, p.robot(), 0, i);
            let a = p.plan_anytime(&c, &opts).unwrap();
            assert!(a.plan.valid, "NO scene {i}: {:?}", a.plan.problems);
            assert!(!a.source.contains("+tails"), "NO scene {i}: {}", a.source);
        }
        for i in 0..16 {
            let s = generate(SceneKind::Fo, p.robot(), 0, i);
            let a = p.plan_anytime(&s, &opts).unwrap();
            assert!(a.plan.valid, "scene {i}: {:?}", a.plan.problems);
            assert!(super::super::check_scene_plan(&p.robot, &a.plan.footsteps, &s).is_empty());
            tails += usize::from(a.source.contains("+tails"));
        }
        assert!(tails > 0, "no FO plan was shortened by a re-planned tail");
    }

    #[test]
    fn a_walled_in_target_is_reported_not_reached() {
        let mut p = Planner::new(&Model::embedded().unwrap());
        let mut s = Scene::new(
            (Foot::Left, Pose2::new(-1.0, 0.0, 0.0)),
            (Foot::Right, Pose2::new(0.0, 0.0, 0.0)),
        );
        for k in 0..16 {
            let a = std::f64::consts::TAU * f64::from(k) / 16.0;
            s.circles
                .push(Circle::new(0.45 * a.cos(), 0.45 * a.sin(), 0.1));
        }
        let opts = AnytimeOptions {
            budget: Budget::Time(Duration::from_millis(30)),
            ..AnytimeOptions::default()
        };
        let a = p.plan_anytime(&s, &opts).unwrap();
        // The attempt returned may reach the target by stepping through the ring.
        assert!(!a.plan.valid);
        assert_eq!(a.source, "none");
        assert!(
            a.plan
                .problems
                .iter()
                .any(|m| m.contains("within the budget") || m.contains("no plan exists")),
            "{:?}",
            a.plan.problems
        );
        // No way between the circles: the budget message says a larger one won't help.
        for m in &a.plan.problems {
            assert!(
                !m.contains("within the budget") || m.contains("walled off"),
                "{m}"
            );
        }
    }

    #[test]
    fn the_default_planners_assistant_walks_round_walls() {
        use crate::experiments::scenes::{generate, SceneKind};
        let mut p = Planner::embedded().unwrap();
        assert!(p.assistant.is_some());
        let opts = AnytimeOptions {
            budget: Budget::Rounds(3),
            ..AnytimeOptions::default()
        };
        let mut used = 0;
        for i in 0..12 {
            let s = generate(SceneKind::Wall, p.robot(), 5, i);
            let a = p.plan_anytime(&s, &opts).unwrap();
            assert!(a.plan.valid, "scene {i}: {:?}", a.plan.problems);
            used += usize::from(a.source.starts_with("assistant-rollout"));
        }
        assert!(used > 0, "no wall plan came from the assistant's roll-outs");
        // Another robot's model cannot assist.
        let mut other = Model::embedded().unwrap();
        other.meta.robot.max_forward *= 1.5;
        assert!(Planner::new(&Model::embedded().unwrap())
            .with_assistant(&other)
            .is_err());
    }

    /// `Duration::MAX` ("no limit") is a budget of a day, not an overflow panic; and
    /// `Rounds(0)` plans with the first candidates alone.
    #[test]
    fn budgets_at_the_extremes_plan() {
        let mut p = Planner::embedded().unwrap();
        let s = wall_scene();
        for budget in [Budget::Time(Duration::MAX), Budget::Rounds(0)] {
            let opts = AnytimeOptions {
                budget,
                ..AnytimeOptions::default()
            };
            let a = p.plan_anytime(&s, &opts).unwrap();
            assert!(a.plan.valid, "{budget:?}: {:?}", a.plan.problems);
        }
    }

    #[test]
    fn a_horizon_keeps_the_first_steps_of_the_plan() {
        let mut p = Planner::embedded().unwrap();
        let s = wall_scene();
        let opts = AnytimeOptions {
            budget: Budget::Rounds(3),
            ..AnytimeOptions::default()
        };
        let whole = p.plan_anytime(&s, &opts).unwrap().plan;
        assert!(whole.valid && whole.steps > 8, "{whole:?}");
        let cut = p
            .plan_anytime(
                &s,
                &AnytimeOptions {
                    horizon: Some(7),
                    ..opts.clone()
                },
            )
            .unwrap()
            .plan;
        assert_eq!(cut.footsteps[..], whole.footsteps[..8]);
        assert_eq!(cut.steps, 7);
        assert!(
            cut.valid && !cut.reached && cut.problems.is_empty(),
            "{cut:?}"
        );
        // A horizon past the plan's end keeps it whole.
        let long = AnytimeOptions {
            horizon: Some(whole.steps),
            ..opts.clone()
        };
        assert_eq!(p.plan_anytime(&s, &long).unwrap().plan, whole);
        for h in [0, opts.max_steps + 1] {
            let bad = AnytimeOptions {
                horizon: Some(h),
                ..opts.clone()
            };
            let e = p.plan_anytime(&s, &bad).unwrap_err().to_string();
            assert!(e.contains("horizon must be in 1..=max_steps (200)"), "{e}");
        }
    }

    /// Re-planning from a footstep of the last plan with that plan given: its rest is
    /// offered, so the new plan is never longer than it, and where the planner alone
    /// finds a longer one from there the rest is what comes back; where the target
    /// moved a little, the rest is re-optimized onto it; a plan that is not one is bad
    /// input.
    #[test]
    fn a_previous_plan_is_walked_on() {
        let mut p = Planner::embedded().unwrap();
        let s = wall_scene();
        let rounds = |n| AnytimeOptions {
            budget: Budget::Rounds(n),
            ..AnytimeOptions::default()
        };
        // Re-planning from every footstep of a plan: never longer than its rest. On the
        // first scenes where the planner alone finds a longer way somewhere, the rest
        // is what comes back there.
        let walk_on = |p: &mut Planner, s: &Scene| {
            let whole = p.plan_anytime(s, &rounds(6)).unwrap().plan;
            assert!(whole.valid, "{whole:?}");
            let with_previous = AnytimeOptions {
                previous: Some(whole.footsteps.clone()),
                ..rounds(1)
            };
            let mut kept = 0;
            for k in 1..whole.steps.saturating_sub(1) {
                let mut from = s.clone();
                from.start = (whole.footsteps[k].foot, whole.footsteps[k].pose);
                let a = p.plan_anytime(&from, &with_previous).unwrap();
                assert!(a.plan.valid, "{k}: {:?}", a.plan.problems);
                assert!(
                    a.plan.steps <= whole.steps - k,
                    "{k}: {} steps",
                    a.plan.steps
                );
                let afresh = p.plan_anytime(&from, &rounds(1)).unwrap();
                if afresh.plan.steps > whole.steps - k {
                    assert!(a.source.starts_with("previous-plan"), "{k}: {}", a.source);
                    kept += 1;
                }
            }
            (whole, kept)
        };
        let (whole, mut kept) = walk_on(&mut p, &s);
        let robot = p.robot().clone();
        for i in 0..12 {
            if kept > 0 {
                break;
            }
            let g = crate::experiments::scenes::generate(SceneKind::Wall, &robot, 0, i);
            kept += walk_on(&mut p, &g).1;
        }
        assert!(
            kept > 0,
            "the planner alone always did as well: the test shows nothing"
        );
        let with_previous = AnytimeOptions {
            previous: Some(whole.footsteps.clone()),
            ..rounds(1)
        };
        // The target 8 cm further and 3° turned: the rest no longer reaches it. From
        // each footstep the plan is valid (by a check of its own), and where the rest
        // wins it was pulled onto the target.
        let mut moved = s.clone();
        let t = moved.target.1;
        moved.target.1 = Pose2::new(t.x + 0.08, t.y, t.theta + 0.05);
        let mut repaired = 0;
        for k in 1..whole.steps - 2 {
            moved.start = (whole.footsteps[k].foot, whole.footsteps[k].pose);
            let a = p.plan_anytime(&moved, &with_previous).unwrap();
            assert!(a.plan.valid && a.plan.reached, "{k}: {:?}", a.plan.problems);
            assert_eq!(
                super::super::check_scene_plan(&robot, &a.plan.footsteps, &moved),
                Vec::<String>::new()
            );
            if a.source.starts_with("previous-plan") {
                assert!(
                    a.source.starts_with("previous-plan+repaired")
                        || a.source.starts_with("previous-plan+completed"),
                    "{k}: {}",
                    a.source
                );
                repaired += 1;
            }
        }
        assert!(
            repaired > 0,
            "no re-optimized rest ever won: the test shows nothing"
        );
        // A start far from every footstep of the plan: planned afresh.
        let mut far = s.clone();
        far.start.1 = Pose2::new(-1.2, 0.5, 0.0);
        let a = p.plan_anytime(&far, &with_previous).unwrap();
        assert!(!a.source.starts_with("previous-plan"), "{}", a.source);
        // Not a plan: named.
        let mut refused = |bad: Vec<Footstep>| {
            let o = AnytimeOptions {
                previous: Some(bad),
                ..rounds(1)
            };
            p.plan_anytime(&s, &o).unwrap_err().to_string()
        };
        let mut bad = whole.footsteps.clone();
        bad[2].pose.x = f64::NAN;
        let e = refused(bad);
        assert!(
            e.contains("previous plan: footstep 2 must be finite"),
            "{e}"
        );
        let mut bad = whole.footsteps.clone();
        bad[3].foot = bad[2].foot;
        let e = refused(bad);
        assert!(e.contains("footsteps 2 and 3 are both"), "{e}");
    }

    #[test]
    fn the_rest_of_a_previous_plan_starts_at_its_footstep_nearest_the_start() {
        let step = |foot, x: Real, y: Real| Footstep {
            foot,
            pose: Pose2::new(x, y, 0.0),
        };
        let plan: Vec<Footstep> = (0..6)
            .map(|k| {
                let foot = if k % 2 == 0 { Foot::Left } else { Foot::Right };
                step(
                    foot,
                    0.1 * Real::from(k),
                    if k % 2 == 0 { 0.05 } else { -0.05 },
                )
            })
            .collect();
        // Landed 3 cm off footstep 2 (left): the start, then footsteps 3..
        let start = (Foot::Left, Pose2::new(0.23, 0.05, 0.1));
        let rest = previous_rest(&plan, start).unwrap();
        assert_eq!(
            rest[0],
            Footstep {
                foot: start.0,
                pose: start.1
            }
        );
        assert_eq!(rest[1..], plan[3..]);
        // The right foot near footstep 2: no footstep of its side is near.
        assert!(previous_rest(&plan, (Foot::Right, Pose2::new(0.2, 0.05, 0.0))).is_none());
        // Too far, or turned too much.
        assert!(previous_rest(&plan, (Foot::Left, Pose2::new(0.2, 0.16, 0.0))).is_none());
        assert!(previous_rest(&plan, (Foot::Left, Pose2::new(0.2, 0.05, 0.4))).is_none());
        // On the last footstep: nothing is left to walk.
        assert!(previous_rest(&plan, (Foot::Right, plan[5].pose)).is_none());
    }

    #[test]
    fn the_first_steps_of_a_failed_attempt_are_not_valid() {
        let robot = RobotConfig::default();
        let clip = sim::StepClip::new(&robot);
        let s = wall_scene();
        // A straight walk into the wall: its first two steps are clear, a later one is
        // not (every footstep is checked below, so the test sees what it cuts).
        let mut footsteps = vec![Footstep {
            foot: s.start.0,
            pose: s.start.1,
        }];
        for k in 1..=12 {
            let foot = footsteps[k - 1].foot.other();
            let y = if foot == Foot::Left { 0.1 } else { -0.05 };
            footsteps.push(Footstep {
                foot,
                pose: Pose2::new(-1.2 + 0.06 * k as Real, y, 0.0),
            });
        }
        let mut problems = check_footsteps_with(&clip, &robot, &footsteps, &s.circles, &s.polygons);
        let first_bad = problems
            .iter()
            .filter_map(|m| footstep_index(m))
            .min()
            .expect("the walk meets the wall");
        assert!(first_bad > 2, "{problems:?}");
        // The attempt's own word on the scene stays whatever the cut.
        let why = "the start and the target look walled off from each other";
        problems.push(why.into());
        let attempt = Plan {
            steps: footsteps.len() - 1,
            footsteps,
            reached: false,
            valid: false,
            problems,
        };
        let mut cut = attempt.clone();
        cut_to_horizon(&mut cut, 2);
        assert_eq!(cut.footsteps[..], attempt.footsteps[..3]);
        assert!(!cut.valid && !cut.reached);
        assert_eq!(cut.problems.len(), 2, "{:?}", cut.problems);
        assert_eq!(cut.problems[0], why);
        assert!(cut.problems[1].contains("first 2 steps of a failed attempt"));
        // Cut past the first bad footstep, its problem stays, and none past the cut.
        let mut cut = attempt.clone();
        cut_to_horizon(&mut cut, first_bad);
        assert!(cut
            .problems
            .iter()
            .any(|m| footstep_index(m) == Some(first_bad)));
        assert!(cut
            .problems
            .iter()
            .all(|m| footstep_index(m).is_none_or(|i| i <= first_bad)));
        assert!(attempt
            .problems
            .iter()
            .any(|m| footstep_index(m).is_some_and(|i| i > first_bad)));
    }

    /// A plan that ends in a keyhole (the funnel's landing, within 99.9 % of the
    /// tolerances: a target beside a triangle, POLY seed 1403 scene 27) was never
    /// shortened: the shortener asked for an end within 95 % of them, which that target
    /// does not have. 79 steps (50 of them circling) before; it keeps its end now (39),
    /// and cuts over windows before the keyhole shorten it further (29).
    #[test]
    fn a_plan_ending_in_a_keyhole_is_shortened() {
        let mut p = Planner::embedded().unwrap();
        let robot = p.robot().clone();
        let s = crate::experiments::scenes::generate(SceneKind::Poly, &robot, 1403, 27);
        let a = valid_plan(&mut p, &s, 2);
        assert!(a.source.contains("+funnel"), "{}", a.source);
        assert!(a.plan.steps < 35, "{} steps ({})", a.plan.steps, a.source);
        let (d, t) = end_error(&robot, &a.plan.footsteps, s.target.1);
        assert!(d.max(t) <= SHORTEN_END_TOLERANCE, "{d} {t}");
    }

    /// From inside a cup of three thin boxes, beside its side (`scripts/u-traps.py`,
    /// kind "inside", seed 6, scene 91), the way out is back through the mouth and round
    /// the side's thin end: the body-wide guide hugs that end too tightly for the feet,
    /// and the plan came from the lattice search (88 steps raw, 82 shortened, after
    /// 55–110 ms); the guide grown twice as much takes a roll-out round it.
    #[test]
    fn a_start_beside_a_cup_side_walks_round_its_end() {
        let mut p = Planner::embedded().unwrap();
        let s = Scene::from_json(
            r#"{"start": {"foot": "right", "pose": [-0.9367, -1.30375, -1.83494]},
            "target": {"foot": "right", "pose": [-0.79613, -4.02213, -0.31089]},
            "polygons": [
              [[-0.99587, -0.40495], [-1.16546, -1.60658], [-1.20021, -1.60167], [-1.03062, -0.40005]],
              [[0.07234, -0.55571], [-0.09725, -1.75734], [-0.13200, -1.75243], [0.03759, -0.55081]],
              [[-1.19531, -1.56692], [-0.09235, -1.72259], [-0.09725, -1.75734], [-1.20021, -1.60167]]]}"#,
        )
        .unwrap();
        let a = valid_plan(&mut p, &s, 2);
        assert!(a.source.starts_with("body-guided-rollout"), "{}", a.source);
        assert!(a.plan.steps < 85, "{} steps", a.plan.steps);
    }

    /// From inside a cup of three thin boxes (`scripts/u-traps.py`, kind "inside",
    /// seed 2, scene 10), the way out is back through its mouth and round its side: a
    /// path that folds back along the side. The carrot used to jump to the far leg
    /// through the wall and every roll-out paced at the mouth until its step cap; the
    /// lattice search then found a 118-step plan after 90 ms. Now a guided roll-out
    /// walks out, and the plan is far shorter.
    #[test]
    fn a_start_inside_a_cup_walks_out_of_its_mouth() {
        let mut p = Planner::embedded().unwrap();
        // A cup of three boxes (their corners), the start foot and the target (x, y, θ).
        let cup = |start: [Real; 3], target: [Real; 3], walls: [[[Real; 2]; 4]; 3]| {
            let mut s = Scene::new(
                (Foot::Left, Pose2::new(start[0], start[1], start[2])),
                (Foot::Left, Pose2::new(target[0], target[1], target[2])),
            );
            s.polygons = walls
                .iter()
                .map(|w| {
                    let v = w
                        .iter()
                        .map(|&[x, y]| crate::geom::Vec2::new(x, y))
                        .collect();
                    ConvexPolygon::new(v).unwrap()
                })
                .collect();
            s
        };
        let opts = AnytimeOptions {
            budget: Budget::Rounds(2),
            ..AnytimeOptions::default()
        };
        let s = cup(
            [0.1575, -0.1899, 2.699],
            [-2.6073, 0.5857, 3.6708],
            [
                [
                    [0.8958, 0.0105],
                    [0.1126, 0.3668],
                    [0.1383, 0.4232],
                    [0.9214, 0.067],
                ],
                [
                    [0.479, -0.9056],
                    [-0.3041, -0.5493],
                    [-0.2784, -0.4929],
                    [0.5047, -0.8492],
                ],
                [
                    [0.1947, 0.3975],
                    [-0.2477, -0.575],
                    [-0.3041, -0.5493],
                    [0.1383, 0.4232],
                ],
            ],
        );
        let a = p.plan_anytime(&s, &opts).unwrap();
        assert!(a.plan.valid, "{:?}", a.plan.problems);
        assert!(a.source.contains("guided-rollout"), "{}", a.source);
        assert!(a.plan.steps <= 80, "{} steps", a.plan.steps);
        // A thinner cup (seed 1, scene 4), the start facing its bottom: the body-wide
        // roll-out walks out and round the side, and needed more than the old step cap
        // of twice the way's strides plus 40 (the plan came from the lattice search, 70
        // steps after 80 ms).
        let s = cup(
            [-0.7998, 1.2715, 2.2403],
            [-1.7146, 2.7099, 2.9216],
            [
                [
                    [-0.0695, 0.8522],
                    [-0.4433, 1.695],
                    [-0.4141, 1.7079],
                    [-0.0403, 0.8652],
                ],
                [
                    [-0.9256, 0.4726],
                    [-1.2993, 1.3153],
                    [-1.2701, 1.3283],
                    [-0.8963, 0.4855],
                ],
                [
                    [-0.4011, 1.6787],
                    [-1.2864, 1.2861],
                    [-1.2993, 1.3153],
                    [-0.4141, 1.7079],
                ],
            ],
        );
        let a = p.plan_anytime(&s, &opts).unwrap();
        assert!(a.plan.valid, "{:?}", a.plan.problems);
        assert!(a.source.starts_with("body-guided-rollout"), "{}", a.source);
        assert!(a.plan.steps <= 64, "{} steps", a.plan.steps);
    }

    #[test]
    fn a_target_reached_only_through_a_keyhole_is_planned_through_the_funnel() {
        // NAO-like CLUTTER scene 56 of seed 7: the target's last stances lie in a narrow
        // gap beside a ball; every roll-out circles short of it, and before the funnel
        // neither the lattice search nor ARA* (30 s, either set) found a plan.
        use crate::experiments::scenes::{generate, SceneKind};
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/nao-like");
        let mut p = Planner::load(&dir).unwrap();
        let s = generate(SceneKind::Clutter, p.robot(), 7, 56);
        let opts = AnytimeOptions {
            budget: Budget::Rounds(2),
            ..AnytimeOptions::default()
        };
        let a = p.plan_anytime(&s, &opts).unwrap();
        assert!(a.plan.valid, "{:?}", a.plan.problems);
        assert!(a.source.contains("+funnel"), "{}", a.source);
        let robot = p.robot().clone();
        assert!(crate::planner::check_scene_plan(&robot, &a.plan.footsteps, &s).is_empty());
        let end = a.plan.footsteps[a.plan.footsteps.len() - 1];
        assert_eq!(end.foot, s.target.0);
        assert!((end.pose.position() - s.target.1.position()).norm() < robot.distance_tolerance);
    }

    #[test]
    fn an_unreachable_target_names_its_cause() {
        let mut p = Planner::new(&Model::embedded().unwrap());
        let mut s = Scene::new(
            (Foot::Left, Pose2::new(-1.0, 0.0, 0.0)),
            (Foot::Right, Pose2::new(0.0, 0.0, 0.0)),
        );
        s.circles.push(Circle::new(-0.034, 0.25, 0.194));
        let a = p
            .plan_anytime(
                &s,
                &AnytimeOptions {
                    budget: Budget::Time(Duration::from_millis(10)),
                    ..AnytimeOptions::default()
                },
            )
            .unwrap();
        assert!(!a.plan.valid);
        assert!(
            a.plan
                .problems
                .iter()
                .any(|m| m.contains("cannot be stepped onto")),
            "{:?}",
            a.plan.problems
        );
    }

    #[test]
    fn a_trapped_start_names_its_cause() {
        let mut p = Planner::new(&Model::embedded().unwrap());
        let mut s = Scene::new(
            (Foot::Left, Pose2::new(0.0063, 0.0060, 1.4038)),
            (Foot::Right, Pose2::new(0.0, 0.0, 0.0)),
        );
        s.circles.push(Circle::new(0.3, 0.0, 0.25));
        let opts = AnytimeOptions {
            budget: Budget::Rounds(2),
            ..AnytimeOptions::default()
        };
        let a = p.plan_anytime(&s, &opts).unwrap();
        assert!(!a.plan.valid);
        assert!(
            a.plan
                .problems
                .iter()
                .any(|m| m.starts_with("no plan exists: the start is trapped")),
            "{:?}",
            a.plan.problems
        );
        // Proved, so the lattice search was not run.
        assert!(a.exhausted);
    }

    /// A target beyond what the step cap allows (but within the request's reach check)
    /// says that the cap stopped it, and how to raise it.
    #[test]
    fn a_target_past_the_step_cap_names_the_cap() {
        let mut p = Planner::new(&Model::embedded().unwrap());
        let s = Scene::new(
            (Foot::Left, Pose2::new(0.0, 0.0, 0.0)),
            (Foot::Right, Pose2::new(3.0, -0.15, 0.0)),
        );
        let opts = AnytimeOptions {
            budget: Budget::Time(Duration::from_millis(30)),
            max_steps: 30,
            ..AnytimeOptions::default()
        };
        let a = p.plan_anytime(&s, &opts).unwrap();
        // The completed roll-outs reach it in about 37 steps: not taken (the proven
        // bound, 27 steps, is within the cap: not an error up front).
        assert!(
            !a.plan.valid && !a.plan.reached,
            "{} {}",
            a.plan.steps,
            a.source
        );
        assert!(
            a.plan
                .problems
                .iter()
                .any(|m| m.contains("step cap of 30 footsteps")),
            "{:?}",
            a.plan.problems
        );
    }

    #[test]
    fn bad_scenes_are_errors() {
        let mut p = Planner::new(&Model::embedded().unwrap());
        let ahead = |x: f64| {
            Scene::new(
                (Foot::Left, Pose2::new(0.0, 0.0, 0.0)),
                (Foot::Right, Pose2::new(x, 0.0, 0.0)),
            )
        };
        let mut refused = |s: &Scene| {
            p.plan_anytime(s, &AnytimeOptions::default())
                .unwrap_err()
                .to_string()
        };
        let e = refused(&ahead(500.0));
        assert!(e.contains("no plan of at most 200 steps"), "{e}");
        // Past the proven bound though within a loose reach (200 steps of 0.08 m a foot
        // do not make 40 m): an error up front, not a long search.
        let far = ahead(40.0);
        let e = refused(&far);
        assert!(e.contains("needs at least"), "{e}");
        let nan = Scene::new(
            (Foot::Left, Pose2::new(0.0, f64::NAN, 0.0)),
            (Foot::Right, Pose2::new(1.0, 0.0, 0.0)),
        );
        assert!(p.plan_anytime(&nan, &AnytimeOptions::default()).is_err());
        // A forecast says it is out of reach (a flagged answer, so that one far candidate
        // does not fail a forecast of several).
        let f = p.forecast_scene(&far).unwrap();
        assert!(f.steps.is_infinite() && f.method == "bound" && !f.in_training_range);
        let beyond = Scene::new(
            (Foot::Left, Pose2::new(0.0, 0.0, 0.0)),
            (Foot::Right, Pose2::new(6.0, 0.0, 0.0)),
        );
        let f = p.forecast_scene(&beyond).unwrap();
        assert_eq!(f.method, "planner");
        assert!(f.steps > 60.0, "{}", f.steps);
        assert!(!f.in_training_range);
        let huge = Scene::new(
            (Foot::Left, Pose2::new(0.0, 0.0, 0.0)),
            (Foot::Right, Pose2::new(1e308, 0.0, 0.0)),
        );
        assert!(p
            .forecast_scene(&huge)
            .unwrap_err()
            .to_string()
            .contains("out of range"));
        let clear = Scene::new(
            (Foot::Left, Pose2::new(-1.0, 0.3, 0.0)),
            (Foot::Right, Pose2::new(0.0, 0.0, 0.0)),
        );
        assert_eq!(p.forecast_scene(&clear).unwrap().method, "critic");
        assert_eq!(p.forecast_scene(&wall_scene()).unwrap().method, "planner");
    }
}
