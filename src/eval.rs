//! Policy evaluation: success, collision and truncation rates and step statistics over a
//! fixed, seeded set of episodes.

use crate::env::{EnvConfig, FootstepEnv, Obs, ResetOptions, TimeLimit};
use crate::error::Result;
use crate::geom::Real;
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

pub use crate::metrics::EvalReport;

/// One evaluated episode.
#[derive(Debug, Clone, Copy, PartialEq)]
#[allow(clippy::struct_excessive_bools)] // independent outcome flags, not a state machine
pub struct EpisodeOutcome {
    /// Steps taken.
    pub steps: u32,
    /// Reached the target.
    pub reached: bool,
    /// Some footstep collided.
    pub collided: bool,
    /// Cut by the time limit.
    pub truncated: bool,
    /// The start foot overlapped the obstacle (exact test).
    pub start_overlap: bool,
    /// ... and no first step avoids a collision ([`start_trapped`]).
    pub trapped: bool,
    /// A footstep would have landed on (actor: was refused) or lands on (plan) the
    /// support foot.
    pub self_collided: bool,
}

/// Runs one episode of `env` (already reset) with a deterministic `policy`, which maps an
/// observation to a raw action in physical units.
pub fn run_episode(
    env: &mut TimeLimit<FootstepEnv>,
    policy: &mut impl FnMut(&Obs) -> [Real; 3],
) -> EpisodeOutcome {
    run_episode_view(env, 1, &mut |o: &[f32]| {
        let o: &Obs = o
            .try_into()
            .unwrap_or_else(|_| unreachable!("a view of 1 is the 8-float observation"));
        policy(o)
    })
}

/// [`run_episode`] for a policy that sees `view` obstacles
/// ([`FootstepEnv::wide_observation`]).
pub fn run_episode_view(
    env: &mut TimeLimit<FootstepEnv>,
    view: usize,
    policy: &mut impl FnMut(&[f32]) -> [Real; 3],
) -> EpisodeOutcome {
    let start_overlap = start_overlaps(&env.env);
    let trapped = start_overlap && start_trapped(&env.env);
    let mut obs = env.env.wide_observation(view);
    let mut collided = false;
    let mut self_collided = false;
    loop {
        let a = policy(&obs);
        let s = env.step(a);
        collided |= s.info.collision;
        self_collided |= s.info.self_collision;
        obs = if view == 1 {
            crate::env::obs::WideObs::new(&s.obs, 1)
        } else {
            env.env.wide_observation(view)
        };
        if s.terminated || s.truncated {
            return EpisodeOutcome {
                steps: env.elapsed(),
                reached: s.terminated,
                collided,
                truncated: s.truncated && !s.terminated,
                start_overlap,
                trapped,
                self_collided,
            };
        }
    }
}

/// Most episodes one evaluation, calibration or experiment runs (ten million: hours of
/// CPU; a larger count is a typo, and would first try to allocate its outcomes).
pub const MAX_EPISODES: usize = 10_000_000;

/// Checks an episode count is in `1..=`[`MAX_EPISODES`].
///
/// # Errors
/// [`crate::Error::InvalidInput`] naming `what` and the count.
pub fn check_episodes(what: &str, episodes: usize) -> Result<()> {
    if episodes == 0 || episodes > MAX_EPISODES {
        return Err(crate::Error::InvalidInput(format!(
            "{what} must be in 1..={MAX_EPISODES}, got {episodes}"
        )));
    }
    Ok(())
}

/// Evaluates `policy` on `episodes` episodes of `config`; episode `i` is reset from seed
/// `seed + i` with `options`, so the set is the same for every policy.
///
/// # Errors
/// [`crate::Error::InvalidConfig`] or [`crate::Error::InvalidInput`] for a bad scene or
/// options.
pub fn evaluate(
    config: &EnvConfig,
    options: &ResetOptions,
    episodes: usize,
    seed: u64,
    mut policy: impl FnMut(&Obs) -> [Real; 3],
) -> Result<(EvalReport, Vec<EpisodeOutcome>)> {
    evaluate_view(config, options, episodes, seed, 1, |o: &[f32]| {
        let o: &Obs = o
            .try_into()
            .unwrap_or_else(|_| unreachable!("a view of 1 is the 8-float observation"));
        policy(o)
    })
}

/// [`evaluate`] for a policy that sees `view` obstacles (same episodes).
///
/// # Errors
/// As [`evaluate`].
pub fn evaluate_view(
    config: &EnvConfig,
    options: &ResetOptions,
    episodes: usize,
    seed: u64,
    view: usize,
    mut policy: impl FnMut(&[f32]) -> [Real; 3],
) -> Result<(EvalReport, Vec<EpisodeOutcome>)> {
    check_episodes("episodes", episodes)?;
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut env = TimeLimit::from_config(FootstepEnv::new(config.clone(), &mut rng)?);
    let mut outcomes = Vec::with_capacity(episodes);
    for i in 0..episodes {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed.wrapping_add(i as u64));
        env.reset_with(&mut rng, options)?;
        outcomes.push(run_episode_view(&mut env, view, &mut policy));
    }
    Ok((summarize(&outcomes), outcomes))
}

/// Whether the current support foot of `env` overlaps its obstacle (exact test).
fn start_overlaps(env: &FootstepEnv) -> bool {
    crate::planner::collides_any(&env.config().robot, env.support_pose(), &env.obstacles())
}

/// Steps per axis of the action lattice [`start_trapped`] tries (21³ = 9 261 steps:
/// 8 mm, 4 mm and 2° apart over the Sigmaban box).
pub const TRAP_LATTICE: usize = 21;

/// Can no footstep avoid a collision from the current state of `env`? Tries every step
/// of a [`TRAP_LATTICE`]³ lattice over the action box, through the environment's own
/// `step` (its clip and collision model). Used on starts inside the obstacle: the
/// reference scenes draw some (about 2.5 % of `any-withball` episodes with a 0.25 m ball)
/// and more than half of those are such traps, which no policy can finish cleanly.
#[must_use]
pub fn start_trapped(env: &FootstepEnv) -> bool {
    let (_, hi) = env.config().robot.action_box();
    !crate::planner::action_lattice(TRAP_LATTICE).any(|u| {
        let mut e = env.clone();
        !e.step(std::array::from_fn(|k| u[k] * hi[k])).info.collision
    })
}

/// Does any footstep of a plan overlap the one before it (its support foot, grown by the
/// robot's clearance)? Tested on the world poses
/// ([`crate::stepset::feet_overlap`]), independently of the step-set code of
/// [`crate::planner::check_plan`].
#[must_use]
pub fn plan_self_collides(
    robot: &crate::robot::RobotConfig,
    footsteps: &[crate::planner::Footstep],
) -> bool {
    footsteps.windows(2).any(|w| {
        crate::stepset::feet_overlap(
            w[0].pose,
            w[1].pose,
            robot.foot_length,
            robot.foot_width,
            robot.feet_clearance,
        )
    })
}

/// Aggregates outcomes. Success means reached without collision.
#[must_use]
pub fn summarize(outcomes: &[EpisodeOutcome]) -> EvalReport {
    let n = outcomes.len().max(1) as Real;
    let ok: Vec<Real> = outcomes
        .iter()
        .filter(|o| o.reached && !o.collided)
        .map(|o| Real::from(o.steps))
        .collect();
    let (mean, sd) = mean_sd(&ok);
    let clear: Vec<_> = outcomes.iter().filter(|o| !o.start_overlap).collect();
    let clear_ok = clear.iter().filter(|o| o.reached && !o.collided).count();
    EvalReport {
        episodes: outcomes.len(),
        success_rate: ok.len() as Real / n,
        collision_rate: outcomes.iter().filter(|o| o.collided).count() as Real / n,
        truncation_rate: outcomes.iter().filter(|o| o.truncated).count() as Real / n,
        mean_steps: mean,
        sd_steps: sd,
        start_overlap_rate: (outcomes.len() - clear.len()) as Real / n,
        clear_start_success_rate: if clear.is_empty() {
            Real::NAN
        } else {
            clear_ok as Real / clear.len() as Real
        },
        trapped_start_rate: outcomes.iter().filter(|o| o.trapped).count() as Real / n,
        self_collision_rate: outcomes.iter().filter(|o| o.self_collided).count() as Real / n,
    }
}

/// Mean and sample standard deviation (NaN for empty input; SD 0 for one value).
#[must_use]
pub fn mean_sd(v: &[Real]) -> (Real, Real) {
    if v.is_empty() {
        return (Real::NAN, Real::NAN);
    }
    let n = v.len() as Real;
    let mean = v.iter().sum::<Real>() / n;
    if v.len() == 1 {
        return (mean, 0.0);
    }
    let var = v.iter().map(|x| (x - mean) * (x - mean)).sum::<Real>() / (n - 1.0);
    (mean, var.sqrt())
}

/// Evaluates the planner (with `rollouts` roll-outs per plan, see
/// [`crate::planner::PlanRequest::rollouts`], and its collision guard when `guard`, see
/// [`crate::planner::PlanRequest::guard`]) on the same episodes as [`evaluate`]: episode
/// `i` starts from the reset of seed `seed + i`, and a plan counts as reached when it
/// places the target foot within the scene's time limit. Collisions use the exact test.
/// An episode whose start foot overlaps the obstacle (the reference scenes allow it) is
/// planned as the environment runs it ([`crate::planner::PlanRequest::allow_start_in_obstacle`]).
/// With `rollouts == 1` and no guard this equals [`evaluate`] of the model's actor under
/// the exact collision model.
///
/// # Errors
/// As [`evaluate`].
pub fn evaluate_planner(
    config: &EnvConfig,
    options: &ResetOptions,
    episodes: usize,
    seed: u64,
    planner: &mut crate::planner::Planner,
    rollouts: usize,
    guard: bool,
) -> Result<(EvalReport, Vec<EpisodeOutcome>)> {
    check_episodes("episodes", episodes)?;
    if rollouts == 0 || rollouts > 10_000 {
        return Err(crate::Error::InvalidInput(format!(
            "rollouts must be in 1..=10000, got {rollouts}"
        )));
    }
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut env = FootstepEnv::new(config.clone(), &mut rng)?;
    let limit = config.max_episode_steps.unwrap_or(1000) as usize;
    let mut outcomes = Vec::with_capacity(episodes);
    for i in 0..episodes {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed.wrapping_add(i as u64));
        env.reset_with(&mut rng, options)?;
        let mut req = crate::planner::PlanRequest::new(
            (env.support_foot(), env.support_pose()),
            (env.target_foot(), env.target_pose()),
        );
        req.obstacles = env.obstacles();
        req.max_steps = limit;
        req.rollouts = rollouts;
        req.seed = i as u64;
        req.guard = guard;
        req.allow_start_in_obstacle = true;
        let start_overlap = start_overlaps(&env);
        let trapped = start_overlap && start_trapped(&env);
        // A target the obstacle blocks (random-target scenes allow it) cannot be reached
        // without a collision: no plan, a failure counted as a collision.
        let Ok(plan) = planner.plan(&req) else {
            outcomes.push(EpisodeOutcome {
                steps: 0,
                reached: false,
                collided: true,
                truncated: false,
                start_overlap,
                trapped,
                self_collided: false,
            });
            continue;
        };
        let collided = plan.problems.iter().any(|p| p.contains("collides"));
        let self_collided = plan_self_collides(&config.robot, &plan.footsteps);
        outcomes.push(EpisodeOutcome {
            steps: plan.steps as u32,
            reached: plan.reached && !self_collided,
            collided,
            truncated: !plan.reached,
            start_overlap,
            trapped,
            self_collided,
        });
    }
    Ok((summarize(&outcomes), outcomes))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A report without successes (NaN means) survives a JSON round trip.
    #[test]
    fn nan_statistics_round_trip_through_json() {
        let r = EvalReport {
            episodes: 3,
            success_rate: 0.0,
            collision_rate: 0.0,
            truncation_rate: 1.0,
            mean_steps: Real::NAN,
            sd_steps: Real::NAN,
            start_overlap_rate: 0.0,
            clear_start_success_rate: Real::NAN,
            trapped_start_rate: 0.0,
            self_collision_rate: 0.0,
        };
        let text = serde_json::to_string(&r).unwrap();
        assert!(text.contains("\"mean_steps\":null"), "{text}");
        let back: EvalReport = serde_json::from_str(&text).unwrap();
        assert!(back.mean_steps.is_nan() && back.sd_steps.is_nan());
        assert!(back.clear_start_success_rate.is_nan());
        // Files written before the start-overlap fields still read.
        let old = r#"{"episodes":2,"success_rate":1.0,"collision_rate":0.0,"truncation_rate":0.0,"mean_steps":3.0,"sd_steps":0.5}"#;
        let before: EvalReport = serde_json::from_str(old).unwrap();
        assert_eq!(before.start_overlap_rate, 0.0);
        assert!(before.clear_start_success_rate.is_nan());
        assert_eq!(back.episodes, 3);
    }

    #[test]
    fn standing_still_truncates_everything() {
        let cfg = EnvConfig::preset("any").unwrap();
        let opts = ResetOptions {
            start_foot_pose: Some([1.0, 1.0, 0.0]),
            ..Default::default()
        };
        let (r, _) = evaluate(&cfg, &opts, 5, 0, |_| [0.0; 3]).unwrap();
        assert_eq!(r.episodes, 5);
        assert_eq!(r.success_rate, 0.0);
        assert_eq!(r.truncation_rate, 1.0);
        assert!(r.mean_steps.is_nan());
    }

    #[test]
    fn planner_with_one_rollout_equals_the_actor_in_the_env() {
        let m = crate::model::Model::embedded().unwrap();
        let cfg = EnvConfig::preset("any").unwrap();
        let opts = ResetOptions::default();
        let mut scratch = Vec::new();
        let (a, oa) = evaluate(&cfg, &opts, 40, 5, |o| m.policy_action(o, &mut scratch)).unwrap();
        let mut p = crate::planner::Planner::new(&m);
        let (b, ob) = evaluate_planner(&cfg, &opts, 40, 5, &mut p, 1, false).unwrap();
        assert_eq!(a, b);
        assert_eq!(oa, ob);
        let (c, _) = evaluate_planner(&cfg, &opts, 40, 5, &mut p, 8, true).unwrap();
        assert!(c.success_rate >= b.success_rate);
        // Settings the planner refuses are errors, not episodes counted as collisions;
        // counts that would first allocate terabytes are errors too.
        for (e, r) in [(2, 0), (2, 10_001), (0, 1), (MAX_EPISODES + 1, 1)] {
            assert!(evaluate_planner(&cfg, &opts, e, 5, &mut p, r, false).is_err());
        }
        assert!(evaluate(&cfg, &opts, usize::MAX, 5, |_| [0.0; 3]).is_err());
    }

    #[test]
    fn a_start_deep_in_the_ball_is_trapped_one_at_its_edge_is_not() {
        let mut cfg = EnvConfig::preset("any-withball").unwrap();
        cfg.collision = crate::CollisionModel::Exact;
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
        let mut env = FootstepEnv::new(cfg, &mut rng).unwrap();
        let at = |x: Real, r: Real| ResetOptions {
            start_foot_pose: Some([x, 0.0, 0.0]),
            obstacle_radius: Some(r),
            ..Default::default()
        };
        // The ball (0.3, 0) of radius 0.25 swallows a foot at its centre and every foot
        // one step can place.
        env.reset_with(&mut rng, &at(0.3, 0.25)).unwrap();
        assert!(start_overlaps(&env) && start_trapped(&env));
        // Toe 1 cm inside a small ball in front: stepping back or sideways gets out.
        env.reset_with(&mut rng, &at(0.3 - 0.05 - 0.07 + 0.01, 0.05))
            .unwrap();
        assert!(start_overlaps(&env) && !start_trapped(&env));
        // In a scene, the rate is counted over the episodes.
        let mut cfg = EnvConfig::preset("any-withball").unwrap();
        cfg.collision = crate::CollisionModel::Exact;
        let (r, o) = evaluate(&cfg, &at(0.3, 0.25), 3, 0, |_| [0.0; 3]).unwrap();
        assert_eq!(r.trapped_start_rate, 1.0);
        assert!(o.iter().all(|e| e.trapped && e.start_overlap));
    }

    #[test]
    fn mean_sd_values() {
        let (m, s) = mean_sd(&[1.0, 2.0, 3.0]);
        assert!((m - 2.0).abs() < 1e-12 && (s - 1.0).abs() < 1e-12);
    }
}
