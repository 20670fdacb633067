//! A planner against the long-search reference ([`super::reference`]) on generated
//! scenes ([`super::scenes`]): reached %, valid %, mean steps, + % over the best known
//! plans, latency percentiles. `footstepnet experiment compare` runs it.
//!
//! "Ours" is [`ours`]: the one place that says which planner the experiments call.

use super::reference::{best_known, check_scene_plan, BestKnownConfig, Candidate};
use super::scenes::{generate_spread, SceneKind, Spread};
use super::ProgressFn;
use crate::error::{Error, Result};
use crate::geom::{Foot, Pose2, Real};
use crate::planner::{PlanRequest, Planner};
use crate::robot::RobotConfig;
use crate::scene::Scene;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::time::Instant;

/// What our planner did on one scene.
#[derive(Debug, Clone, PartialEq)]
pub struct OursOutcome {
    /// The footsteps (the start first; empty if the planner refused the scene).
    pub footsteps: Vec<(Foot, Pose2)>,
    /// The last footstep is the target foot on the target.
    pub reached: bool,
    /// Reached, and [`check_scene_plan`] finds nothing wrong (every circle and polygon).
    pub valid: bool,
    /// Not valid, and the scene has no plan as far as a dense sample shows: a trapped
    /// start ([`crate::planner::has_clear_first_step`]) or a target that cannot be
    /// stepped onto ([`crate::planner::has_clear_stance`]).
    pub no_plan: bool,
    /// Wall time of the call, s.
    pub time_s: Real,
}

impl OursOutcome {
    /// Steps of a valid plan.
    #[must_use]
    pub fn steps(&self) -> Option<usize> {
        self.valid.then(|| self.footsteps.len() - 1)
    }
}

/// Our planner on a scene — **the one place that says which**: `Planner::plan_anytime`
/// with its default options (the CLI's default budget), seeded by `seed`
/// ([`ours_rollouts16`] is the earlier `plan` with 16 roll-outs + guard, circles only).
/// Every plan is re-checked here against every circle and polygon.
pub fn ours(planner: &mut Planner, scene: &Scene, seed: u64) -> OursOutcome {
    anytime(planner, scene, seed, None)
}

/// `Planner::plan_anytime` with a time budget (`None`: the default one).
pub fn anytime(
    planner: &mut Planner,
    scene: &Scene,
    seed: u64,
    budget_ms: Option<Real>,
) -> OursOutcome {
    let t = Instant::now();
    let mut opts = crate::planner::AnytimeOptions {
        seed,
        ..crate::planner::AnytimeOptions::default()
    };
    if let Some(ms) = budget_ms {
        opts.budget = crate::planner::Budget::Time(std::time::Duration::from_secs_f64(ms / 1000.0));
    }
    let plan = planner.plan_anytime(scene, &opts).map(|p| p.plan);
    let time_s = t.elapsed().as_secs_f64();
    let footsteps: Vec<(Foot, Pose2)> = plan
        .map(|p| p.footsteps.iter().map(|f| (f.foot, f.pose)).collect())
        .unwrap_or_default();
    judge(planner.robot(), scene, footsteps, time_s)
}

/// `Planner::plan` with 16 roll-outs and the collision guard, as before the anytime
/// planner.
pub fn ours_rollouts16(planner: &mut Planner, scene: &Scene, seed: u64) -> OursOutcome {
    let t = Instant::now();
    let mut req = PlanRequest::from_scene(scene);
    req.rollouts = 16;
    req.seed = seed;
    let plan = planner.plan(&req);
    let time_s = t.elapsed().as_secs_f64();
    let footsteps: Vec<(Foot, Pose2)> = plan
        .map(|p| p.footsteps.iter().map(|f| (f.foot, f.pose)).collect())
        .unwrap_or_default();
    judge(planner.robot(), scene, footsteps, time_s)
}

/// Checks footsteps of any planner on a scene.
#[must_use]
pub fn judge(
    robot: &RobotConfig,
    scene: &Scene,
    footsteps: Vec<(Foot, Pose2)>,
    time_s: Real,
) -> OursOutcome {
    if footsteps.is_empty() {
        return OursOutcome {
            footsteps,
            reached: false,
            valid: false,
            no_plan: no_plan_sampled(robot, scene),
            time_s,
        };
    }
    let problems = check_scene_plan(robot, &footsteps, scene);
    let reached = !problems.iter().any(|p| p.contains("not the target"));
    let valid = problems.is_empty();
    OursOutcome {
        valid,
        no_plan: !valid && no_plan_sampled(robot, scene),
        reached,
        footsteps,
        time_s,
    }
}

/// [`OursOutcome::no_plan`] for a scene without a valid plan: a trapped start or a
/// target that cannot be stepped onto, on the planner's dense samples.
fn no_plan_sampled(robot: &RobotConfig, scene: &Scene) -> bool {
    !crate::planner::has_clear_first_step(robot, scene)
        || !crate::planner::has_clear_stance(robot, scene)
}

/// The reference of one scene as cached: its steps and bound (`None`: none found).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CachedReference {
    /// The scene file's JSON (to detect a stale cache).
    pub scene: String,
    /// Best known steps ([`best_known`]).
    pub steps: Option<usize>,
    /// Which search found them.
    pub source: Option<String>,
    /// Every search's steps.
    pub candidates: Vec<Candidate>,
    /// Proven lower bound.
    pub lower_bound: usize,
    /// Search time, s.
    pub time_s: Real,
}

/// Version of the reference search; a cache written by another is recomputed. The cache
/// also records the [`BestKnownConfig`]; it does not know the planner's code or the
/// model, so after changing either use a fresh `--out` folder (or bump this). 5: the
/// anytime planner with tails and the stretched-plan polish (its long runs are part of
/// the reference). Version 5 also covers the step lattice and final step taken in the
/// robot's own step set (`c24c299`): for Sigmaban the lattice is the same and the final
/// step the same up to rounding, so the committed Sigmaban caches stand; a cache of
/// another robot written at `4cb50aa`–`c24c299` must be recomputed (none was kept).
/// 6: the anytime planner with the optimizer's active set and guided roll-outs along a
/// clear way (session 7; its long runs find shorter plans). The version-5 caches of
/// `results/compare_s0`–`s2` and `results/compare_nao-like_s0` were kept as they were
/// (docs/results.md, "Session 7": read with version 5, they compare the new planner
/// with session 6's reference); `results/compare_s3` is version 6.
/// 7: the anytime planner completes roll-outs that stop short of the target (session 8,
/// `Shortener::complete`). `results/compare_s4` is version 7; `results/compare_nao-like_s2`
/// and `_s3` (FO and CLUTTER) were computed just before that change and are version 6.
pub const REFERENCE_VERSION: u32 = 7;

/// The reference cache file of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReferenceCache {
    /// [`REFERENCE_VERSION`] that wrote it.
    pub version: u32,
    /// Situation.
    pub situation: SceneKind,
    /// Seed of the scenes.
    pub seed: u64,
    /// Beam width used.
    pub beam_width: usize,
    /// The whole [`BestKnownConfig`] (`Debug` form).
    pub config: String,
    /// One per scene index.
    pub scenes: Vec<CachedReference>,
}

/// The references ([`best_known`]) of scenes `0..n` of a kind: read from `cache` (a JSON
/// file) where it holds them for the same scenes and configuration, else computed in
/// parallel (a clone of `planner` per scene) and written there (atomically). The scenes' JSON is compared, so a changed generator recomputes;
/// a changed search must bump [`REFERENCE_VERSION`].
///
/// # Errors
/// [`Error::Io`] writing the cache; a reference search error.
pub fn references(
    kind: SceneKind,
    planner: &Planner,
    seed: u64,
    scenes: &[Scene],
    cfg: &BestKnownConfig,
    cache: Option<&Path>,
    progress: ProgressFn<'_>,
) -> Result<Vec<CachedReference>> {
    let mut have: Vec<CachedReference> = Vec::new();
    if let Some(path) = cache {
        if let Ok(text) = std::fs::read_to_string(path) {
            if let Ok(c) = serde_json::from_str::<ReferenceCache>(&text) {
                if c.version == REFERENCE_VERSION
                    && c.situation == kind
                    && c.seed == seed
                    && c.beam_width == cfg.beam.beam_width
                    && c.config == format!("{cfg:?}")
                {
                    have = c.scenes;
                }
            }
        }
    }
    let fresh: Vec<Result<CachedReference>> = scenes
        .par_iter()
        .enumerate()
        .map(|(i, s)| {
            let json = s.to_json();
            if let Some(c) = have.get(i).filter(|c| c.scene == json) {
                progress();
                return Ok(c.clone());
            }
            let mut planner = planner.clone();
            let r = best_known(s, &mut planner, cfg)?;
            progress();
            Ok(CachedReference {
                scene: json,
                steps: r.plan.as_ref().map(|p| p.steps),
                source: r.plan.map(|p| p.source),
                candidates: r.candidates,
                lower_bound: r.lower_bound,
                time_s: r.time_s,
            })
        })
        .collect();
    let out: Vec<CachedReference> = fresh.into_iter().collect::<Result<_>>()?;
    if let Some(path) = cache {
        // Keep more scenes than asked for if the cache had them.
        let mut all = out.clone();
        if have.len() > all.len() && have[..all.len()] == all[..] {
            all.extend_from_slice(&have[out.len()..]);
        }
        let c = ReferenceCache {
            version: REFERENCE_VERSION,
            situation: kind,
            seed,
            beam_width: cfg.beam.beam_width,
            config: format!("{cfg:?}"),
            scenes: all,
        };
        let text = serde_json::to_string(&c)
            .map_err(|e| Error::InvalidInput(format!("reference cache: {e}")))?;
        crate::error::write_atomic(path, text.as_bytes())?;
    }
    Ok(out)
}

/// One situation of the comparison.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CompareSummary {
    /// Situation.
    pub situation: SceneKind,
    /// Scenes.
    pub scenes: usize,
    /// Our plans reaching the target, %.
    pub reached_pct: Real,
    /// Our plans reaching it validly (no collision, feasible steps), %.
    pub valid_pct: Real,
    /// Our plans that reach but are invalid (collide or infeasible) in scenes not shown
    /// to have no plan: never reported valid.
    pub reached_invalid: usize,
    /// Scenes with no plan as far as a dense sample shows ([`OursOutcome::no_plan`]).
    pub no_plan: usize,
    /// Scenes the reference solved.
    pub reference_solved: usize,
    /// Our mean steps over the scenes where both we (validly) and the reference planned.
    pub mean_steps: Real,
    /// The reference's mean steps over the same scenes.
    pub best_mean_steps: Real,
    /// `100 · (mean_steps / best_mean_steps − 1)`: over the reference.
    pub over_best_pct: Real,
    /// The same over the best known plan of each scene: the shorter of ours and the
    /// reference's (never negative), as a ratio of the means.
    pub over_best_known_pct: Real,
    /// The mean over the scenes of each scene's `100 · (ours / best known − 1)`.
    pub over_best_known_scene_pct: Real,
    /// Mean best known steps (the shorter of ours and the reference's).
    pub best_known_mean_steps: Real,
    /// Scenes where we took fewer steps than the reference.
    pub better_than_reference: usize,
    /// Mean proven lower bound over the same scenes.
    pub lower_bound_mean: Real,
    /// Our latency percentiles, ms.
    pub p50_ms: Real,
    /// 95th percentile.
    pub p95_ms: Real,
    /// Worst.
    pub max_ms: Real,
    /// Mean reference search time per scene, s.
    pub reference_mean_s: Real,
}

/// Percentile (nearest rank) of unsorted values.
#[must_use]
pub fn percentile(v: &[Real], q: Real) -> Real {
    if v.is_empty() {
        return Real::NAN;
    }
    let mut s = v.to_vec();
    s.sort_by(Real::total_cmp);
    let k = ((q / 100.0 * s.len() as Real).ceil() as usize).clamp(1, s.len());
    s[k - 1]
}

/// Summarises one situation.
#[must_use]
pub fn summarize(
    kind: SceneKind,
    ours: &[OursOutcome],
    refs: &[CachedReference],
) -> CompareSummary {
    let n = ours.len();
    let pct = |k: usize| 100.0 * k as Real / n.max(1) as Real;
    let (mut a, mut b, mut lb, mut better, mut known) = (0usize, 0usize, 0usize, 0usize, 0usize);
    let mut paired = 0usize;
    let mut per_scene = 0.0;
    for (o, r) in ours.iter().zip(refs) {
        if let (Some(x), Some(y)) = (o.steps(), r.steps) {
            a += x;
            b += y;
            lb += r.lower_bound;
            paired += 1;
            better += usize::from(x < y);
            known += x.min(y);
            per_scene += 100.0 * (x as Real / x.min(y).max(1) as Real - 1.0);
        }
    }
    let times: Vec<Real> = ours.iter().map(|o| 1000.0 * o.time_s).collect();
    let m = |s: usize| s as Real / paired as Real;
    CompareSummary {
        situation: kind,
        scenes: n,
        reached_pct: pct(ours.iter().filter(|o| o.reached).count()),
        valid_pct: pct(ours.iter().filter(|o| o.valid).count()),
        reached_invalid: ours
            .iter()
            .filter(|o| o.reached && !o.valid && !o.no_plan)
            .count(),
        no_plan: ours.iter().filter(|o| o.no_plan).count(),
        reference_solved: refs.iter().filter(|r| r.steps.is_some()).count(),
        mean_steps: m(a),
        best_mean_steps: m(b),
        over_best_pct: 100.0 * (a as Real / b as Real - 1.0),
        over_best_known_pct: 100.0 * (a as Real / known as Real - 1.0),
        over_best_known_scene_pct: per_scene / paired as Real,
        best_known_mean_steps: m(known),
        better_than_reference: better,
        lower_bound_mean: m(lb),
        p50_ms: percentile(&times, 50.0),
        p95_ms: percentile(&times, 95.0),
        max_ms: times.iter().copied().fold(Real::NAN, Real::max),
        reference_mean_s: refs.iter().map(|r| r.time_s).sum::<Real>() / refs.len().max(1) as Real,
    }
}

/// Which planner a comparison runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Contender {
    /// [`anytime`] with this budget, ms (`None`: the default).
    Anytime(Option<Real>),
    /// [`ours_rollouts16`].
    Rollouts16,
}

impl Contender {
    /// A name for the reports.
    #[must_use]
    pub fn describe(self) -> String {
        match self {
            Contender::Anytime(None) => format!(
                "plan_anytime, default budget ({} ms)",
                crate::planner::DEFAULT_BUDGET_MS
            ),
            Contender::Anytime(Some(ms)) => format!("plan_anytime, budget {ms} ms"),
            Contender::Rollouts16 => "plan, 16 roll-outs + guard".into(),
        }
    }
}

/// Runs a planner on scenes, one after another on this thread (so that latencies are one
/// core's), seeded by the scene index.
pub fn run_ours(
    planner: &mut Planner,
    scenes: &[Scene],
    who: Contender,
    progress: ProgressFn<'_>,
) -> Vec<OursOutcome> {
    scenes
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let o = match who {
                Contender::Anytime(b) => anytime(planner, s, i as u64, b),
                Contender::Rollouts16 => ours_rollouts16(planner, s, i as u64),
            };
            progress();
            o
        })
        .collect()
}

/// The scenes of a comparison: `0..n` of `kind` and `seed`, drawn with `spread`.
///
/// # Errors
/// [`crate::Error::InvalidInput`] for a spread the kind does not take
/// ([`super::scenes::generate_spread`]).
pub fn scenes(
    kind: SceneKind,
    robot: &RobotConfig,
    seed: u64,
    n: usize,
    spread: &Spread,
) -> Result<Vec<Scene>> {
    (0..n as u64)
        .map(|i| generate_spread(kind, robot, seed, i, spread))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Model;

    #[test]
    fn compare_counts_what_it_says() {
        let robot = RobotConfig::default();
        let mut planner = Planner::new(&Model::embedded().unwrap());
        let sc = scenes(SceneKind::No, &robot, 4, 3, &Spread::DEFAULT).unwrap();
        let cfg = BestKnownConfig {
            beam: crate::experiments::reference::ReferenceConfig {
                beam_width: 100,
                ..Default::default()
            },
            anytime_rounds: 20,
            anytime_seeds: 1,
            tail_rounds: 10,
            tail_plans: 1,
        };
        let dir = crate::testutil::temp_dir("compare");
        std::fs::create_dir_all(&dir).unwrap();
        let cache = dir.join("ref.json");
        let refs = references(SceneKind::No, &planner, 4, &sc, &cfg, Some(&cache), &|| {}).unwrap();
        assert!(refs.iter().all(|r| r.steps.is_some()));
        // The cache gives the same answers (time included: nothing recomputed).
        let again =
            references(SceneKind::No, &planner, 4, &sc, &cfg, Some(&cache), &|| {}).unwrap();
        for (a, b) in refs.iter().zip(&again) {
            assert_eq!(
                (&a.scene, a.steps, a.lower_bound),
                (&b.scene, b.steps, b.lower_bound)
            );
            assert!((a.time_s - b.time_s).abs() < 1e-9);
        }
        // Another configuration is not read from that cache: recomputed, so new times.
        let other = BestKnownConfig {
            tail_rounds: 11,
            ..cfg.clone()
        };
        let fresh = references(
            SceneKind::No,
            &planner,
            4,
            &sc,
            &other,
            Some(&cache),
            &|| {},
        )
        .unwrap();
        assert!(fresh
            .iter()
            .zip(&refs)
            .any(|(a, b)| (a.time_s - b.time_s).abs() > 1e-9));
        let ours = run_ours(&mut planner, &sc, Contender::Rollouts16, &|| {});
        let s = summarize(SceneKind::No, &ours, &refs);
        assert_eq!(s.scenes, 3);
        assert!(s.over_best_known_pct >= 0.0 && s.over_best_known_pct >= s.over_best_pct);
        let valid = ours.iter().filter(|o| o.valid).count();
        assert!((s.valid_pct - 100.0 * valid as Real / 3.0).abs() < 1e-9);
        // A plan that stops short is neither reached nor valid.
        let mut short = ours[0].clone();
        short.footsteps.truncate(2);
        let j = judge(&robot, &sc[0], short.footsteps, 0.0);
        assert!(!j.reached && !j.valid && j.steps().is_none());
        assert!(!j.no_plan, "a scene with a plan");
        // A trapped start (FO seed 2 scene 18): no plan, counted apart from the plans
        // that reach through an obstacle.
        let mut trapped = Scene::new(
            (Foot::Left, Pose2::new(0.0063, 0.0060, 1.4038)),
            (Foot::Right, Pose2::new(0.0, 0.0, 0.0)),
        );
        trapped
            .circles
            .push(crate::geom::Circle::new(0.3, 0.0, 0.25));
        let through = vec![trapped.start, (Foot::Right, Pose2::new(0.0, 0.0, 0.0))];
        let j = judge(&robot, &trapped, through, 0.0);
        assert!(j.reached && !j.valid && j.no_plan);
        let s = summarize(SceneKind::Fo, &[j], &refs[..1]);
        assert_eq!((s.reached_invalid, s.no_plan), (0, 1));
        assert_eq!(percentile(&[3.0, 1.0, 2.0, 4.0], 50.0), 2.0);
        assert_eq!(percentile(&[3.0, 1.0, 2.0, 4.0], 95.0), 4.0);
    }
}
