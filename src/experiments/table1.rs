//! Table I: FootstepNet against the ARA* footstep planner with sets A′ and B′ on the
//! situations NO, AO (r = 0.15 m) and FO (r = 0.25 m).
//!
//! For each episode FootstepNet rolls out its actor (up to 200 steps) and ARA* plans with
//! each set under the time limit, keeping the best plan found. Steps are counted until the
//! target foot is placed. Means and "fewer steps" are over episodes where both planners
//! succeeded; "equal or better" counts every episode, a failure of ARA* alone counting for
//! FootstepNet and a failure of FootstepNet alone against it.
//!
//! Issue 9 adds the generated situations WALL, CLUTTER, POLY and BORDER
//! ([`super::scenes`], [`run_scenes`]): there the FootstepNet column is our planner
//! ([`super::compare::ours`]) and ARA* plans on the whole scene (circles and polygons,
//! [`crate::search::lattice::plan_ara_scene`]). The paper's NO, AO and FO columns are
//! computed as before (single roll-out; 16 roll-outs + guard beside it).

use super::scenes::{generate, SceneKind};
use super::{mean_sd, ProgressFn};
use crate::geom::{Circle, Pose2, Real};
use crate::planner::{PlanRequest, Planner};
use crate::robot::RobotConfig;
use crate::scene::Scene;
use crate::search::ara::Clock;
use crate::search::lattice::{plan_ara_scene, AraPlannerConfig, FootstepSet};
use rayon::prelude::*;
use serde::Serialize;
use std::time::Duration;

/// One ARA* attempt.
#[derive(Debug, Clone, PartialEq)]
pub struct AraOutcome {
    /// Steps of the best plan (None: no plan in time).
    pub steps: Option<usize>,
    /// Wall time of the call, s.
    pub time_s: Real,
    /// ε bound of the returned plan.
    pub eps_bound: Option<Real>,
    /// The plan's footsteps.
    pub footsteps: Vec<(crate::geom::Foot, crate::geom::Pose2)>,
}

/// One episode of Table I.
#[derive(Debug, Clone, PartialEq)]
pub struct Table1Episode {
    /// The situation.
    pub situation: SceneKind,
    /// The problem.
    pub episode: Scene,
    /// FootstepNet's steps (None: not reached or invalid): the paper's single roll-out in
    /// NO, AO, FO; our planner ([`super::compare::ours`]) in the generated situations.
    pub footstepnet: Option<usize>,
    /// FootstepNet's wall time, s.
    pub footstepnet_time_s: Real,
    /// FootstepNet's footsteps.
    pub footstepnet_plan: Vec<(crate::geom::Foot, crate::geom::Pose2)>,
    /// Our planner: 16 roll-outs (the shortest valid kept) and the collision guard.
    pub footstepnet16: Option<usize>,
    /// ARA* with set A′.
    pub ara_a: AraOutcome,
    /// ARA* with set B′.
    pub ara_b: AraOutcome,
}

/// One column of Table I.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Table1Column {
    /// NO, AO, FO (the paper's), WALL, CLUTTER, POLY or BORDER.
    pub situation: SceneKind,
    /// Obstacle radius, m.
    pub obstacle_radius: Real,
    /// "A" or "B".
    pub set: String,
    /// Episodes run.
    pub episodes: usize,
    /// ARA* mean steps (episodes where both succeeded).
    pub ara_mean_steps: Real,
    /// Its SD.
    pub ara_sd_steps: Real,
    /// FootstepNet mean steps (same episodes).
    pub footstepnet_mean_steps: Real,
    /// Its SD.
    pub footstepnet_sd_steps: Real,
    /// Episodes where FootstepNet takes at most as many steps, %.
    pub equal_or_better_pct: Real,
    /// (ARA* mean − FootstepNet mean) / ARA* mean, %.
    pub fewer_steps_pct: Real,
    /// Episodes ARA* found no plan in time.
    pub ara_failures: usize,
    /// Episodes FootstepNet did not reach validly.
    pub footstepnet_failures: usize,
    /// Mean ARA* wall time per episode, s.
    pub ara_mean_time_s: Real,
    /// Mean FootstepNet wall time per episode, ms.
    pub footstepnet_mean_time_ms: Real,
    /// FootstepNet with 16 roll-outs: mean steps over the episodes where it and ARA*
    /// succeeded.
    pub best_of_16_mean_steps: Real,
    /// ... equal or better than ARA*, %.
    pub best_of_16_equal_or_better_pct: Real,
    /// ... fewer steps than ARA*, %.
    pub best_of_16_fewer_steps_pct: Real,
}

/// The paper's situations and radii for Table I.
pub const COLUMNS: [(SceneKind, Real); 3] = [
    (SceneKind::No, 0.0),
    (SceneKind::Ao, 0.15),
    (SceneKind::Fo, 0.25),
];

/// The generated situations of issue 9 (their obstacles are their own: radius column 0).
pub const GENERATED: [SceneKind; 4] = [
    SceneKind::Wall,
    SceneKind::Clutter,
    SceneKind::Poly,
    SceneKind::Border,
];

/// The paper's Table I: per (situation, set): ARA* mean, SD, FootstepNet mean, SD,
/// equal-or-better %, fewer-steps %.
pub const PAPER: [[Real; 6]; 6] = [
    [28.1, 7.7, 23.7, 6.8, 100.0, 15.91],
    [27.9, 8.1, 23.7, 6.8, 99.6, 14.93],
    [33.8, 4.6, 29.8, 4.1, 97.6, 12.30],
    [33.4, 5.1, 29.8, 4.1, 97.2, 11.0],
    [27.8, 8.2, 24.1, 7.8, 99.0, 14.97],
    [27.9, 8.5, 24.1, 7.8, 99.0, 14.79],
];

/// ARA* lands exactly on its goal; where the target foot cuts the obstacle (FO with a
/// 0.25 m ball), its goal is the target moved straight back in 1 mm steps until clear,
/// staying within the distance tolerance (as FootstepNet must stop short too).
#[must_use]
pub fn ara_goal(target: Pose2, obstacles: &[Circle], robot: &RobotConfig) -> Option<Pose2> {
    let mut s = Scene::new(
        (crate::geom::Foot::Left, target),
        (crate::geom::Foot::Right, target),
    );
    s.circles = obstacles.to_vec();
    super::reference::goal_pose(robot, &s)
}

/// ARA*'s time limit per plan and the clock it counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AraBudget {
    /// The limit (the paper: 10 s).
    pub time: Duration,
    /// Wall clock (the paper's protocol), or the thread's CPU time: the same search
    /// whatever else the machine runs, for a fair comparison on a shared machine.
    pub clock: Clock,
}

fn ara(ep: &Scene, planner: &Planner, set: FootstepSet, limit: AraBudget) -> AraOutcome {
    let mut cfg = AraPlannerConfig {
        set,
        ..AraPlannerConfig::default()
    };
    cfg.ara.time_limit = Some(limit.time);
    cfg.ara.clock = limit.clock;
    let failed = AraOutcome {
        steps: None,
        time_s: limit.time.as_secs_f64(),
        eps_bound: None,
        footsteps: Vec::new(),
    };
    let Some(goal) = super::reference::goal_pose(planner.robot(), ep) else {
        return failed;
    };
    let mut scene = ep.clone();
    scene.target.1 = goal;
    match plan_ara_scene(&scene, planner.robot(), &cfg) {
        Ok(Some(p)) => AraOutcome {
            steps: Some(p.steps()),
            time_s: p.elapsed.as_secs_f64(),
            eps_bound: p.eps_bound,
            footsteps: p.footsteps,
        },
        _ => failed,
    }
}

/// Runs `episodes` episodes of one of the paper's situations (NO, AO, FO: the radius of
/// [`COLUMNS`]; a generated kind runs [`run_scenes`]).
pub fn run_situation(
    planner: &Planner,
    situation: SceneKind,
    radius: Real,
    episodes: usize,
    seed: u64,
    ara_limit: AraBudget,
    progress: ProgressFn<'_>,
) -> Vec<Table1Episode> {
    let robot = planner.robot().clone();
    let Some(paper) = situation.paper().map(|p| p.0) else {
        return run_scenes(planner, situation, episodes, seed, ara_limit, progress);
    };
    (0..episodes as u64)
        .into_par_iter()
        .map_init(
            || planner.clone(),
            |pl, i| {
                let e =
                    super::sample_episode(paper, radius, &robot, &mut super::episode_rng(seed, i));
                let mut ep = Scene::new(e.start, e.target);
                ep.circles = e.obstacles;
                let mut req = PlanRequest::new(ep.start, ep.target);
                req.obstacles.clone_from(&ep.circles);
                req.guard = false; // the paper's plain roll-out
                let t = std::time::Instant::now();
                let plan = pl.plan(&req).ok();
                let footstepnet_time_s = t.elapsed().as_secs_f64();
                let footstepnet = plan.as_ref().filter(|p| p.valid).map(|p| p.steps);
                let footstepnet_plan = plan
                    .map(|p| p.footsteps.iter().map(|f| (f.foot, f.pose)).collect())
                    .unwrap_or_default();
                req.rollouts = 16;
                req.seed = i;
                req.guard = true; // our planner: 16 roll-outs and the collision guard
                let footstepnet16 = pl.plan(&req).ok().filter(|p| p.valid).map(|p| p.steps);
                let ara_a = ara(&ep, pl, FootstepSet::A, ara_limit);
                let ara_b = ara(&ep, pl, FootstepSet::B, ara_limit);
                progress();
                Table1Episode {
                    situation,
                    episode: ep,
                    footstepnet,
                    footstepnet_time_s,
                    footstepnet_plan,
                    footstepnet16,
                    ara_a,
                    ara_b,
                }
            },
        )
        .collect()
}

/// Runs `episodes` scenes of a generated situation ([`generate`] with `seed`, scene `i`):
/// our planner ([`super::compare::ours`], every plan checked against every circle and
/// polygon) and ARA* with sets A′ and B′ on the whole scene. `footstepnet16` repeats our
/// planner's result (the column of the paper's situations only).
pub fn run_scenes(
    planner: &Planner,
    kind: SceneKind,
    episodes: usize,
    seed: u64,
    ara_limit: AraBudget,
    progress: ProgressFn<'_>,
) -> Vec<Table1Episode> {
    let robot = planner.robot().clone();
    (0..episodes as u64)
        .into_par_iter()
        .map_init(
            || planner.clone(),
            |pl, i| {
                let ep = generate(kind, &robot, seed, i);
                let o = super::compare::ours(pl, &ep, i);
                let ara_a = ara(&ep, pl, FootstepSet::A, ara_limit);
                let ara_b = ara(&ep, pl, FootstepSet::B, ara_limit);
                progress();
                Table1Episode {
                    situation: kind,
                    footstepnet: o.steps(),
                    footstepnet_time_s: o.time_s,
                    footstepnet16: o.steps(),
                    footstepnet_plan: o.footsteps,
                    episode: ep,
                    ara_a,
                    ara_b,
                }
            },
        )
        .collect()
}

/// The two columns (sets A and B) of one situation.
#[must_use]
pub fn summarize(situation: SceneKind, radius: Real, eps: &[Table1Episode]) -> [Table1Column; 2] {
    // (ARA* steps, FootstepNet steps) where both succeeded, equal-or-better count, and the
    // failure counts, for one FootstepNet variant against one ARA* set.
    let compare = |fsn: &dyn Fn(&Table1Episode) -> Option<usize>,
                   pick: &dyn Fn(&Table1Episode) -> &AraOutcome| {
        let (mut a, mut f, mut better, mut ara_fail, mut fsn_fail) =
            (Vec::new(), Vec::new(), 0usize, 0usize, 0usize);
        for e in eps {
            match (fsn(e), pick(e).steps) {
                (Some(x), Some(y)) => {
                    a.push(y);
                    f.push(x);
                    better += usize::from(x <= y);
                }
                (Some(_), None) => {
                    better += 1;
                    ara_fail += 1;
                }
                (None, Some(_)) => fsn_fail += 1,
                (None, None) => {
                    ara_fail += 1;
                    fsn_fail += 1;
                }
            }
        }
        (a, f, better, ara_fail, fsn_fail)
    };
    let n = eps.len().max(1) as Real;
    let col = |set: &str, pick: &dyn Fn(&Table1Episode) -> &AraOutcome| {
        let (ara_steps, fsn_steps, better, ara_fail, fsn_fail) = compare(&|e| e.footstepnet, pick);
        let (a16, f16, better16, _, _) = compare(&|e| e.footstepnet16, pick);
        let time: Real = eps.iter().map(|e| pick(e).time_s).sum();
        let (am, asd) = mean_sd(&ara_steps);
        let (fm, fsd) = mean_sd(&fsn_steps);
        let (am16, _) = mean_sd(&a16);
        let (fm16, _) = mean_sd(&f16);
        Table1Column {
            situation,
            obstacle_radius: radius,
            set: set.into(),
            episodes: eps.len(),
            ara_mean_steps: am,
            ara_sd_steps: asd,
            footstepnet_mean_steps: fm,
            footstepnet_sd_steps: fsd,
            equal_or_better_pct: 100.0 * better as Real / n,
            fewer_steps_pct: 100.0 * (am - fm) / am,
            ara_failures: ara_fail,
            footstepnet_failures: fsn_fail,
            ara_mean_time_s: time / n,
            footstepnet_mean_time_ms: 1000.0
                * eps.iter().map(|e| e.footstepnet_time_s).sum::<Real>()
                / n,
            best_of_16_mean_steps: fm16,
            best_of_16_equal_or_better_pct: 100.0 * better16 as Real / n,
            best_of_16_fewer_steps_pct: 100.0 * (am16 - fm16) / am16,
        }
    };
    [col("A", &|e| &e.ara_a), col("B", &|e| &e.ara_b)]
}

/// The per-episode CSV header.
pub const CSV_HEADER: &str = "situation,obstacle_radius,episode,start_foot,start_x,start_y,start_theta,target_foot,target_x,target_y,target_theta,footstepnet_steps,footstepnet16_steps,ara_a_steps,ara_a_time_s,ara_a_eps,ara_b_steps,ara_b_time_s,ara_b_eps";

/// One CSV row of an episode.
#[must_use]
pub fn csv_row(i: usize, radius: Real, e: &Table1Episode) -> String {
    let o = |v: Option<usize>| v.map_or(String::new(), |x| x.to_string());
    let f = |v: Option<Real>| v.map_or(String::new(), |x| format!("{x:.2}"));
    let (s, t) = (e.episode.start, e.episode.target);
    format!(
        "{},{radius},{i},{},{:.4},{:.4},{:.4},{},{:.4},{:.4},{:.4},{},{},{},{:.3},{},{},{:.3},{}",
        e.situation.name(),
        s.0,
        s.1.x,
        s.1.y,
        s.1.theta,
        t.0,
        t.1.x,
        t.1.y,
        t.1.theta,
        o(e.footstepnet),
        o(e.footstepnet16),
        o(e.ara_a.steps),
        e.ara_a.time_s,
        f(e.ara_a.eps_bound),
        o(e.ara_b.steps),
        e.ara_b.time_s,
        f(e.ara_b.eps_bound),
    )
}
