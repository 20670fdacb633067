//! FootstepNet forecasting (paper Sec. IV and V-D): the critic's `Q(s, π(s))` turned into a
//! number of steps, for one target or a batch of candidates, and the best candidate.
//!
//! # From Q to steps
//! If reaching the target takes `T` steps, the rewards are `r_t = −1 − σ_t` for
//! `t = 0 … T−2` and 0 for the last step, where `σ_t = w1·d + w2·δθ` is the shaping
//! after step `t`. Modelling the distance and heading error as shrinking linearly from their
//! current values `d0`, `δθ0` to 0 over the `T` steps, `σ_t = S0·(T−1−t)/T` with
//! `S0 = w1·d0 + w2·δθ0`, so
//!
//! `−Q = Σ_{t<n} γ^t + S0/T · Σ_{t<n} (n−t)·γ^t`,  `n = T − 1`,
//!
//! which increases with `T`. [`StepsFromQ`] tabulates both sums for integer `T` and inverts
//! by binary search plus linear interpolation. With γ = 0.98, 25 steps of −1 discount to
//! ≈ 19.7; the raw `−Q` would undercount by 5 steps.

use crate::geom::{Circle, Foot, Pose2, Real};
use crate::planner::Planner;
use serde::Serialize;

/// The Q → steps inversion for one γ and reward (see the module docs).
#[derive(Debug, Clone)]
pub struct StepsFromQ {
    a: Vec<Real>,
    b: Vec<Real>,
}

const MAX_T: usize = 1000;

impl StepsFromQ {
    /// Tabulates for discount `gamma` (0 < γ < 1).
    #[must_use]
    pub fn new(gamma: Real) -> Self {
        let mut a = Vec::with_capacity(MAX_T + 1);
        let mut b = Vec::with_capacity(MAX_T + 1);
        a.push(0.0); // T = 0 (unused)
        b.push(0.0);
        // With n = t − 1: a = Σ_{k<n} γᵏ, s = Σ_{k<n} (n − k) γᵏ, both carried from n to
        // n + 1 (a gains γⁿ, s gains the new a): O(MAX_T) where the direct sums were
        // O(MAX_T²) — 1.5 ms of every process that loads a model.
        let (mut g0, mut g, mut s) = (0.0, 1.0, 0.0);
        for t in 1..=MAX_T {
            a.push(g0);
            b.push(s / t as Real);
            g0 += g;
            s += g0;
            g *= gamma;
        }
        Self { a, b }
    }

    /// The modelled return `Σ` (positive) of an episode of `t` steps with initial shaping
    /// `s0` (interpolated between integer step counts).
    #[must_use]
    pub fn modelled_return(&self, t: Real, s0: Real) -> Real {
        let t = t.clamp(1.0, MAX_T as Real);
        let lo = (t.floor() as usize).clamp(1, MAX_T);
        let hi = (lo + 1).min(MAX_T);
        let f = |i: usize| self.a[i] + s0 * self.b[i];
        let w = t - lo as Real;
        f(lo) * (1.0 - w) + f(hi) * w
    }

    /// Steps `T ≥ 1` whose predicted return matches `neg_q = −Q`, for initial shaping `s0`.
    /// Returns 1 for `neg_q ≤ 0`, saturates at 1000 steps, and is NaN when `neg_q` or
    /// `s0` is (no number is made up).
    #[must_use]
    pub fn steps(&self, neg_q: Real, s0: Real) -> Real {
        let f = |t: usize| self.a[t] + s0 * self.b[t];
        if neg_q.is_nan() || s0.is_nan() {
            return Real::NAN;
        }
        if neg_q <= 0.0 {
            return 1.0;
        }
        if neg_q >= f(MAX_T) {
            return MAX_T as Real;
        }
        let (mut lo, mut hi) = (1usize, MAX_T);
        while hi - lo > 1 {
            let mid = usize::midpoint(lo, hi);
            if f(mid) <= neg_q {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let (flo, fhi) = (f(lo), f(hi));
        lo as Real + (neg_q - flo) / (fhi - flo).max(1e-12)
    }
}

/// The forecast for one candidate target.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Forecast {
    /// Estimated steps to place the target foot on the target.
    pub steps: Real,
    /// The critic's raw value `Q(s, π(s))`.
    pub q: Real,
}

/// A forecast in a scene, saying how it was made.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SceneForecast {
    /// Estimated steps (∞ when the planner found no way within its budget).
    pub steps: Real,
    /// `"critic"`: the critic's value (the paper's forecast), used when the scene is one
    /// the critic can read ([`Planner::critic_sees`]) — at most one circle, no polygon,
    /// the target within the training scenes' distance, the circle not beside the
    /// target; `"planner"`: the steps of the anytime planner's plan
    /// (budget [`SCENE_FORECAST_BUDGET_MS`]), used otherwise, since the critic sees only
    /// the nearest obstacle and extrapolates badly beyond its training range; `"proof"`:
    /// no plan exists, the start being proved trapped
    /// ([`crate::planner::certify::prove_first_step`]), and the steps are ∞; `"bound"`:
    /// no plan within the step cap can reach the target (a proven lower bound,
    /// [`crate::planner::StepBound`]), and the steps are ∞.
    pub method: &'static str,
    /// Is the target within the distance the model was trained on?
    pub in_training_range: bool,
    /// The critic's value `Q` behind a `"critic"` forecast; NaN for the other methods.
    pub q: Real,
}

/// Most candidates [`Planner::forecast_candidates`] runs through the networks at once.
pub const FORECAST_CHUNK: usize = 4096;

/// How near the target (its centre to the circle's edge, m) a circle may stand for the
/// critic to forecast the scene ([`Planner::critic_sees`]). Measured with the default
/// model on 200 random scenes of a ball (radius 0.03–0.25 m) beside a target facing it
/// (docs/results.md, session 16): with the ball's edge within 0.1 m of the target the
/// critic's forecast exceeded the plan's steps by 6.9 steps more than the same target's
/// forecast without the ball did, 4.3 within 0.1–0.2 m, 2.1 within 0.2–0.3, 1.0 within
/// 0.3–0.4, 0.5 or less beyond, while the plans themselves took 0–0.6 steps more. The
/// critic counts the collision penalties its training paid near the ball as steps.
pub const CRITIC_TARGET_CLEARANCE: Real = 0.4;

/// Most critic forecasts [`Planner::forecast_scenes`] replaces by plans, so that they
/// compare with the candidates the planner forecast (16 plans: about 50 ms), the
/// critic's fewest-steps first; beyond it the rest stay the critic's, each candidate
/// saying which method it is.
pub const MIXED_PLAN_LIMIT: usize = 16;

/// Budget of the planner behind a [`SceneForecast`] the critic cannot make, ms. As any
/// anytime plan's, it is the budget once a first valid plan exists: until then the
/// planner may take up to [`crate::planner::FIRST_PLAN_BUDGET_FACTOR`] budgets and its
/// last-resort search (a target walled in by 8 robots: 91 ms measured, and the forecast
/// is ∞), so a forecast of many such candidates takes that for each.
pub const SCENE_FORECAST_BUDGET_MS: u64 = 3;

impl Planner {
    /// Farthest start–target distance of the model's training scenes, m.
    #[must_use]
    pub fn trained_distance(&self) -> Real {
        self.trained_distance
    }

    /// Is the scene's target within the distance the model was trained on?
    #[must_use]
    pub fn in_training_range(&self, scene: &crate::scene::Scene) -> bool {
        (scene.target.1.position() - scene.start.1.position()).norm() <= self.trained_distance
    }

    /// Is the scene's start proved trapped (every feasible first step meets an obstacle
    /// or the support foot, [`crate::planner::certify::prove_first_step`]; microseconds),
    /// so that no plan exists? `false` when the start is already on the target (the
    /// proof's own test, with the tolerances widened to cover the f32 "reached").
    #[must_use]
    pub fn start_proved_trapped(&self, scene: &crate::scene::Scene) -> bool {
        scene.obstacle_count() > 0
            && crate::planner::certify::prove_first_step(&self.robot, self.clip.geometry(), scene)
                == crate::planner::certify::Proof::Blocked
    }

    /// Can the critic read this scene: at most one circle, no polygon, the target within
    /// the training distance, and the circle like the training scenes' — no larger than
    /// their largest radius, its centre within the training area's diagonal of the
    /// start (a model trained without obstacles reads only scenes without one) — and
    /// not within [`CRITIC_TARGET_CLEARANCE`] of the target? Where it cannot,
    /// [`Planner::forecast_scene`] plans: the critic extrapolates badly (a ball 140 m
    /// away read as 1 000 steps), and a ball beside the target, where a kick is
    /// planned, adds steps to its value that the plans do not walk.
    #[must_use]
    pub fn critic_sees(&self, scene: &crate::scene::Scene) -> bool {
        let t = scene.target.1.position();
        let circle_ok = |c: &crate::geom::Circle| {
            self.trained_radius.is_some_and(|r| c.radius <= r + 1e-9)
                && (c.center - scene.start.1.position()).norm() <= 2.0 * self.trained_distance
                && (c.center - t).norm() - c.radius >= CRITIC_TARGET_CLEARANCE
        };
        scene.polygons.is_empty()
            && scene.circles.len() <= 1
            && scene.circles.iter().all(circle_ok)
            && self.in_training_range(scene)
    }

    /// Forecasts the steps of a scene with whatever can see what matters (see
    /// [`SceneForecast::method`]).
    ///
    /// # Errors
    /// [`crate::Error::InvalidInput`] for a bad scene (as [`Planner::plan_anytime`]).
    pub fn forecast_scene(&mut self, scene: &crate::scene::Scene) -> crate::Result<SceneForecast> {
        let max_steps = crate::planner::AnytimeOptions::default().max_steps;
        self.forecast_scene_within(scene, max_steps)
    }

    /// [`Planner::forecast_scene`] with the step cap of the plans behind a `"planner"`
    /// forecast (the default's is 200).
    ///
    /// # Errors
    /// As [`Planner::forecast_scene`] (a target past `max_steps` is not an error: its
    /// forecast is `"bound"`, ∞ steps).
    pub fn forecast_scene_within(
        &mut self,
        scene: &crate::scene::Scene,
        max_steps: usize,
    ) -> crate::Result<SceneForecast> {
        scene.validate(&self.robot, false)?;
        let in_range = self.in_training_range(scene);
        if crate::planner::StepBound::new(&self.robot, self.clip.geometry())
            .steps(scene.start, scene.target)
            > max_steps
        {
            // No plan of at most `max_steps` can reach it (a proven bound): not an error,
            // so that one far candidate among several is forecast as out of reach.
            return Ok(SceneForecast {
                steps: Real::INFINITY,
                method: "bound",
                in_training_range: in_range,
                q: Real::NAN,
            });
        }
        if self.start_proved_trapped(scene) {
            // No plan exists: the critic would extrapolate a number, the planner say ∞
            // after its budget; the proof says it in microseconds.
            return Ok(SceneForecast {
                steps: Real::INFINITY,
                method: "proof",
                in_training_range: in_range,
                q: Real::NAN,
            });
        }
        if self.critic_sees(scene) {
            let f = self.forecast(scene.start, scene.target, &scene.circles);
            return Ok(SceneForecast {
                steps: f.steps,
                method: "critic",
                in_training_range: true,
                q: f.q,
            });
        }
        self.planned_forecast(scene, max_steps, in_range)
    }

    /// The `"planner"` forecast of a scene: the steps of the anytime planner's plan
    /// within [`SCENE_FORECAST_BUDGET_MS`] (∞ when none is valid).
    fn planned_forecast(
        &mut self,
        scene: &crate::scene::Scene,
        max_steps: usize,
        in_range: bool,
    ) -> crate::Result<SceneForecast> {
        let opts = crate::planner::AnytimeOptions {
            budget: crate::planner::Budget::Time(std::time::Duration::from_millis(
                SCENE_FORECAST_BUDGET_MS,
            )),
            max_steps,
            ..crate::planner::AnytimeOptions::default()
        };
        let a = self.plan_anytime(scene, &opts)?;
        Ok(SceneForecast {
            steps: if a.plan.valid {
                a.plan.steps as Real
            } else {
                Real::INFINITY
            },
            method: "planner",
            in_training_range: in_range,
            q: Real::NAN,
        })
    }

    /// Forecasts candidate scenes so that their steps compare, and picks the one of
    /// fewest (finite) steps: each as [`Planner::forecast_scene`] does, then, where some
    /// are the critic's and others the planner's, the critic's are planned too, the
    /// fewest-steps first, up to [`MIXED_PLAN_LIMIT`] of them. The critic estimates the steps of the
    /// policy's roll-out (the paper's forecast); the anytime planner's plans are shorter
    /// (by 2.4 steps, about 12 %, on 200 random targets 0.6–2 m away, default model), so
    /// a critic's number beside a plan's would lose against an equal candidate.
    ///
    /// # Errors
    /// As [`Planner::forecast_scene`], for the first bad scene, naming its index.
    pub fn forecast_scenes(
        &mut self,
        scenes: &[crate::scene::Scene],
    ) -> crate::Result<(Vec<SceneForecast>, Option<usize>)> {
        let max_steps = crate::planner::AnytimeOptions::default().max_steps;
        let named = |i: usize, e: crate::Error| {
            crate::Error::InvalidInput(format!("candidate {i}: {}", e.detail()))
        };
        let mut fcs = Vec::with_capacity(scenes.len());
        for (i, s) in scenes.iter().enumerate() {
            fcs.push(
                self.forecast_scene_within(s, max_steps)
                    .map_err(|e| named(i, e))?,
            );
        }
        if fcs.iter().any(|f| f.method == "planner") {
            // The most promising critic candidates first: past the limit, those left are
            // the ones the critic itself puts farthest.
            let mut critics: Vec<usize> = (0..fcs.len())
                .filter(|&i| fcs[i].method == "critic")
                .collect();
            critics.sort_by(|&a, &b| fcs[a].steps.total_cmp(&fcs[b].steps));
            for &i in critics.iter().take(MIXED_PLAN_LIMIT) {
                fcs[i] = self
                    .planned_forecast(&scenes[i], max_steps, fcs[i].in_training_range)
                    .map_err(|e| named(i, e))?;
            }
        }
        let best = fcs
            .iter()
            .enumerate()
            .filter(|(_, f)| f.steps.is_finite())
            .min_by(|a, b| a.1.steps.total_cmp(&b.1.steps))
            .map(|(i, _)| i);
        Ok((fcs, best))
    }

    /// [`Planner::forecast_scenes`] of candidate targets from one scene's start among its
    /// obstacles (the scene's own target is not used): the shared part is checked first,
    /// so that its errors name no candidate, then each candidate, named by its index.
    ///
    /// # Errors
    /// [`crate::Error::InvalidInput`] for a bad start or obstacle, or a bad candidate
    /// ("candidate i: …").
    pub fn forecast_targets(
        &mut self,
        scene: &crate::scene::Scene,
        targets: &[(Foot, Pose2)],
    ) -> crate::Result<(Vec<SceneForecast>, Option<usize>)> {
        let mut shared = scene.clone();
        shared.target = scene.start;
        shared.validate(&self.robot, false)?;
        let scenes: Vec<_> = targets
            .iter()
            .map(|&t| {
                let mut s = scene.clone();
                s.target = t;
                s
            })
            .collect();
        self.forecast_scenes(&scenes)
    }

    /// Shaping weight sum `S0` of an observation.
    fn initial_shaping(&self, obs: &[f32]) -> Real {
        if !self.reward.shaping {
            return 0.0;
        }
        self.reward.distance_weight * crate::env::obs::target_distance(obs)
            + self.reward.angle_weight * crate::env::obs::target_angle_error(obs)
    }

    /// All candidates through the batched networks (weights reused across candidates).
    fn forecast_batch(
        &mut self,
        support: (Foot, Pose2),
        targets: &[(Foot, Pose2)],
        obstacles: &[Circle],
    ) -> Vec<Forecast> {
        use crate::env::OBS_DIM;
        if self.view > 1 {
            return self.forecast_view_batch(support, targets, obstacles);
        }
        let n = targets.len();
        let (s, c) = support.1.theta.sin_cos();
        let near = crate::planner::nearest(support.1, obstacles);
        let mut obs = Vec::with_capacity(n * OBS_DIM);
        // Per candidate: reached?, initial shaping S0.
        let mut info = Vec::with_capacity(n);
        let (dtol, atol) = (self.robot.distance_tolerance, self.robot.angle_tolerance());
        let r = &self.reward;
        for &(tf, tp) in targets {
            let (ts, tc) = tp.theta.sin_cos();
            let mut o =
                crate::env::obs::encode_with_trig(support.1, s, c, support.0, tp, ts, tc, tf, near);
            // As `Planner::observe`: a model that never saw "no obstacle" reads a
            // radius-0 stand-in (without it the batch forecast of an obstacle-free scene
            // differed from the single one by up to 0.8 steps).
            if self.stand_in {
                crate::env::obs::fill_absent_obstacle(&mut o);
            }
            let d = crate::env::obs::target_distance(&o);
            let a = crate::geom::wrap_angle(tp.theta - support.1.theta).abs();
            let s0 = if r.shaping {
                r.distance_weight * d + r.angle_weight * a
            } else {
                0.0
            };
            info.push((o[4] == 1.0 && d < dtol && a < atol, s0));
            obs.extend_from_slice(&o);
        }
        self.forecast_rows(&obs, OBS_DIM, &info)
    }

    /// [`Planner::forecast_batch`] for a model that sees several obstacles: one
    /// observation per candidate, batched through the networks.
    fn forecast_view_batch(
        &mut self,
        support: (Foot, Pose2),
        targets: &[(Foot, Pose2)],
        obstacles: &[Circle],
    ) -> Vec<Forecast> {
        let n = targets.len();
        let d = crate::env::obs::obs_dim(self.view);
        let mut obs = Vec::with_capacity(n * d);
        let mut info = Vec::with_capacity(n);
        for &t in targets {
            let o = self.observe(support, t, obstacles);
            info.push((self.is_reached(&o), self.initial_shaping(&o)));
            obs.extend_from_slice(&o);
        }
        self.forecast_rows(&obs, d, &info)
    }

    /// The batched networks over `obs` (rows of `d` floats), one forecast per row from
    /// its `(reached, S0)`.
    fn forecast_rows(&mut self, obs: &[f32], d: usize, info: &[(bool, Real)]) -> Vec<Forecast> {
        use crate::env::ACTION_DIM;
        let n = info.len();
        let mut act = vec![0.0f32; n * ACTION_DIM];
        self.actor
            .forward_batch(obs, n, &mut act, &mut self.scratch);
        if let Some(f) = &self.feasible {
            act.chunks_exact_mut(ACTION_DIM).for_each(|u| f.project(u));
        }
        let mut x = Vec::with_capacity(n * (d + ACTION_DIM));
        for i in 0..n {
            x.extend_from_slice(&obs[i * d..(i + 1) * d]);
            x.extend_from_slice(&act[i * ACTION_DIM..(i + 1) * ACTION_DIM]);
        }
        let mut q = vec![0.0f32; n];
        self.critic.forward_batch(&x, n, &mut q, &mut self.scratch);
        info.iter()
            .zip(&q)
            .map(|(&(reached, s0), &q)| {
                if reached {
                    return Forecast { steps: 0.0, q: 0.0 };
                }
                let q = Real::from(q);
                Forecast {
                    steps: self.calibrated(q, s0),
                    q,
                }
            })
            .collect()
    }

    fn q_of(&mut self, obs: &[f32]) -> Real {
        let mut a = [0.0f32; 3];
        self.actor.forward(obs, &mut a, &mut self.scratch);
        if let Some(f) = &self.feasible {
            f.project(&mut a);
        }
        let m = obs.len();
        let mut x = [0.0f32; crate::env::obs::MAX_OBS_DIM + 3];
        x[..m].copy_from_slice(obs);
        x[m..m + 3].copy_from_slice(&a);
        let mut q = [0.0f32; 1];
        self.critic.forward(&x[..m + 3], &mut q, &mut self.scratch);
        Real::from(q[0])
    }

    /// Forecasts the steps from `support` to `target` (0 if already reached). Uses the
    /// nearest obstacle, as the planner.
    pub fn forecast(
        &mut self,
        support: (Foot, Pose2),
        target: (Foot, Pose2),
        obstacles: &[Circle],
    ) -> Forecast {
        match self.q_and_shaping(support, target, obstacles) {
            None => Forecast { steps: 0.0, q: 0.0 },
            Some((q, s0)) => Forecast {
                steps: self.calibrated(q, s0),
                q,
            },
        }
    }

    /// Steps from a critic value with the model's calibration `[k, c]`:
    /// `inverse(−Q / k, S0) + c` (at least 1 step).
    #[inline]
    fn calibrated(&self, q: Real, s0: Real) -> Real {
        let [k, c] = self.calibration;
        let t = self.steps_inv.steps(-q / k, s0) + c;
        // NaN (a non-finite observation, a corrupt network) stays NaN: never "1 step".
        if t.is_nan() {
            t
        } else {
            t.max(1.0)
        }
    }

    /// The critic's raw `Q(s, π(s))` and the initial shaping `S0` (for fitting a
    /// calibration); `None` when the target is already reached.
    pub fn q_and_shaping(
        &mut self,
        support: (Foot, Pose2),
        target: (Foot, Pose2),
        obstacles: &[Circle],
    ) -> Option<(Real, Real)> {
        let obs = self.observe(support, target, obstacles);
        if self.is_reached(&obs) {
            return None;
        }
        Some((self.q_of(&obs), self.initial_shaping(&obs)))
    }

    /// Forecasts every candidate target and returns them with the index of the best
    /// (fewest steps; `None` for an empty list).
    pub fn forecast_candidates(
        &mut self,
        support: (Foot, Pose2),
        targets: &[(Foot, Pose2)],
        obstacles: &[Circle],
    ) -> (Vec<Forecast>, Option<usize>) {
        let out: Vec<Forecast> = if targets.len() < 8 {
            targets
                .iter()
                .map(|&t| self.forecast(support, t, obstacles))
                .collect()
        } else {
            // Batches of at most FORECAST_CHUNK candidates: the networks' scratch grows
            // with the batch (about 1.1 KB a candidate), so a million candidates no
            // longer take a gigabyte at once; the weights are reused as well per chunk.
            targets
                .chunks(FORECAST_CHUNK)
                .flat_map(|c| self.forecast_batch(support, c, obstacles))
                .collect()
        };
        let best = best_of(&out);
        (out, best)
    }

    /// [`Planner::forecast_candidates`] for input nobody has checked (the bindings' batch
    /// forecasts): the start and the circles are checked as a scene's
    /// ([`crate::scene::validate_parts`]: finite, within range, at most
    /// [`crate::scene::MAX_OBSTACLES`] circles, the start foot clear of them) and every
    /// target's pose too. A target no foot can be placed on (so deep in a circle that no
    /// pose within the tolerance is clear) or that no plan of at most `max_steps` can
    /// reach ([`crate::planner::StepBound`]) is forecast at ∞ steps with a NaN `q`: no
    /// plan reaches it, and the critic's value there is no forecast (beyond about 25 m a
    /// flat 1 000 steps). Candidates are often drawn at random, so such a target is an
    /// answer, not an error. `best` is the candidate with the fewest finite steps.
    ///
    /// # Errors
    /// [`crate::Error::InvalidInput`] naming the start, the target (`target {i}`) or the
    /// circle whose numbers are wrong, or the circle the start foot overlaps.
    pub fn forecast_candidates_checked(
        &mut self,
        support: (Foot, Pose2),
        targets: &[(Foot, Pose2)],
        obstacles: &[Circle],
        max_steps: usize,
    ) -> crate::Result<(Vec<Forecast>, Option<usize>)> {
        crate::scene::validate_parts(&self.robot, (support, support), obstacles, &[], false)?;
        for (i, &(_, t)) in targets.iter().enumerate() {
            crate::geom::check_pose(&format!("target {i} pose"), t)?;
        }
        let (mut out, _) = self.forecast_candidates(support, targets, obstacles);
        let bound = crate::planner::StepBound::new(&self.robot, self.clip.geometry());
        for (f, &t) in out.iter_mut().zip(targets) {
            if bound.steps(support, t) > max_steps
                || obstacles
                    .iter()
                    .any(|o| crate::env::target_blocked(t.1, &self.robot, o))
            {
                *f = Forecast {
                    steps: Real::INFINITY,
                    q: Real::NAN,
                };
            }
        }
        let best = best_of(&out);
        Ok((out, best))
    }
}

/// The candidate with the fewest steps (NaN and infinite forecasts left out).
fn best_of(out: &[Forecast]) -> Option<usize> {
    out.iter()
        .enumerate()
        .filter(|(_, f)| f.steps.is_finite())
        .min_by(|a, b| a.1.steps.total_cmp(&b.1.steps))
        .map(|(i, _)| i)
}

/// How well a calibration fits.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CalibrationReport {
    /// Roll-outs run.
    pub rollouts: usize,
    /// Roll-outs used (valid ones).
    pub episodes: usize,
    /// `[k, c]` fitted.
    pub calibration: [Real; 2],
    /// Mean |estimate − steps| / steps before calibration.
    pub relative_error_before: Real,
    /// ... and after.
    pub relative_error_after: Real,
}

impl CalibrationReport {
    /// The warning `footstepnet calibrate` prints when under half the roll-outs reached
    /// their targets: the fit then rests on few, easy targets, and the model itself is
    /// likely undertrained. `None` otherwise.
    #[must_use]
    pub fn few_successes_warning(&self) -> Option<String> {
        (self.episodes * 2 < self.rollouts).then(|| {
            format!(
                "warning: only {} of {} roll-outs reached their targets: the calibration rests on \
                 few, easy targets, and the model is likely undertrained (see `footstepnet eval`)",
                self.episodes, self.rollouts
            )
        })
    }
}

/// Fits the forecast calibration `[k, c]` on roll-outs of the model from `episodes`
/// starts of its own training scene (half of them with the obstacle removed).
///
/// TD3's critic is pessimistic (clipped double Q, smoothed target policy): its `−Q`
/// exceeds the return of the actor's own roll-out by a roughly constant factor. `k` is the
/// median of `−Q` over the modelled return of the roll-out's actual step count (see the
/// module docs); `c` is then the median remaining error in steps. Medians keep the few
/// very long roll-outs from dominating.
///
/// # Errors
/// [`crate::Error::Model`] when fewer than 20 roll-outs succeed.
pub fn calibrate(
    model: &crate::model::Model,
    episodes: usize,
    seed: u64,
) -> crate::Result<CalibrationReport> {
    use crate::env::FootstepEnv;
    use crate::planner::PlanRequest;
    use rand::SeedableRng;
    crate::eval::check_episodes("calibration episodes", episodes)?;
    let mut planner = Planner::new(model);
    planner.calibration = [1.0, 0.0];
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut env = FootstepEnv::new(model.meta.env.clone(), &mut rng)?;
    // (−Q, S0, actual steps)
    let mut pts: Vec<(Real, Real, Real)> = Vec::with_capacity(episodes);
    for i in 0..episodes {
        env.reset(&mut rng);
        let start = (env.support_foot(), env.support_pose());
        let target = (env.target_foot(), env.target_pose());
        let obstacles: Vec<Circle> = if i % 2 == 0 {
            env.obstacles()
        } else {
            Vec::new()
        };
        let mut req = PlanRequest::new(start, target);
        req.obstacles.clone_from(&obstacles);
        req.guard = false; // the critic values the actor's own roll-out
        let Ok(plan) = planner.plan(&req) else {
            continue;
        };
        if !plan.valid || plan.steps == 0 {
            continue;
        }
        if let Some((q, s0)) = planner.q_and_shaping(start, target, &obstacles) {
            pts.push((-q, s0, plan.steps as Real));
        }
    }
    if pts.len() < 20 {
        return Err(crate::Error::Model(format!(
            "calibration needs at least 20 successful roll-outs, got {}",
            pts.len()
        )));
    }
    let median = |mut v: Vec<Real>| {
        v.sort_by(Real::total_cmp);
        v[v.len() / 2]
    };
    let inv = &planner.steps_inv;
    let k = median(
        pts.iter()
            .map(|p| p.0 / inv.modelled_return(p.2, p.1))
            .collect(),
    )
    .clamp(
        crate::model::CALIBRATION_MIN_A,
        crate::model::CALIBRATION_MAX_A,
    );
    // Within what loading accepts (a fit outside would save a model no one can load).
    let c = median(pts.iter().map(|p| p.2 - inv.steps(p.0 / k, p.1)).collect()).clamp(
        -crate::model::CALIBRATION_MAX_B,
        crate::model::CALIBRATION_MAX_B,
    );
    let n = pts.len() as Real;
    let err = |k: Real, c: Real| {
        pts.iter()
            .map(|p| ((inv.steps(p.0 / k, p.1) + c).max(1.0) - p.2).abs() / p.2)
            .sum::<Real>()
            / n
    };
    Ok(CalibrationReport {
        rollouts: episodes,
        episodes: pts.len(),
        calibration: [k, c],
        relative_error_before: err(1.0, 0.0),
        relative_error_after: err(k, c),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn few_successful_rollouts_warn() {
        let r = |episodes, rollouts| CalibrationReport {
            rollouts,
            episodes,
            calibration: [1.1, 0.0],
            relative_error_before: 0.1,
            relative_error_after: 0.05,
        };
        let w = r(120, 2000).few_successes_warning().expect("6 % must warn");
        assert!(w.contains("120 of 2000"), "{w}");
        assert!(r(999, 2000).few_successes_warning().is_some());
        assert!(r(1000, 2000).few_successes_warning().is_none());
        assert!(r(1990, 2000).few_successes_warning().is_none());
    }

    #[test]
    fn inversion_recovers_exact_returns() {
        let inv = StepsFromQ::new(0.98);
        for t in [1usize, 2, 5, 25, 60] {
            for s0 in [0.0, 0.2, 0.5] {
                // Sum the modelled rewards directly.
                let n = t - 1;
                let mut ret = 0.0;
                let mut g = 1.0;
                for k in 0..n {
                    ret += g * (1.0 + s0 * (n - k) as f64 / t as f64);
                    g *= 0.98;
                }
                let est = inv.steps(ret, s0);
                assert!((est - t as f64).abs() < 1e-6, "T {t} s0 {s0}: {est}");
            }
        }
        // The table carried step to step is the direct sums, up to rounding, to the
        // table's end and for other discounts.
        for gamma in [0.9, 0.98, 0.995] {
            let inv = StepsFromQ::new(gamma);
            for t in [1usize, 2, 7, 60, 333, 999, 1000] {
                for s0 in [0.0, 0.3] {
                    let n = t - 1;
                    let (mut ret, mut g) = (0.0, 1.0);
                    for k in 0..n {
                        ret += g * (1.0 + s0 * (n - k) as f64 / t as f64);
                        g *= gamma;
                    }
                    let m = inv.modelled_return(t as f64, s0);
                    assert!(
                        (m - ret).abs() <= 1e-12 * ret.max(1.0),
                        "γ {gamma} T {t}: {m} vs {ret}"
                    );
                }
            }
        }
        // 25 plain steps discount to about 19.7 (the module doc's figure).
        let r25: f64 = (0..24).map(|k| 0.98f64.powi(k)).sum();
        assert!((r25 - 19.2).abs() < 0.6, "{r25}");
        assert_eq!(inv.steps(-1.0, 0.0), 1.0);
        // No number made up from a NaN.
        assert!(inv.steps(f64::NAN, 0.0).is_nan());
        assert!(inv.steps(5.0, f64::NAN).is_nan());
    }
}

#[cfg(test)]
mod batch_tests {
    use super::MIXED_PLAN_LIMIT;
    use crate::geom::{Circle, Foot, Pose2, Real};
    use crate::model::Model;
    use crate::planner::Planner;
    use rand::{Rng, SeedableRng};

    /// The checked batch: bad input is an error naming it, a target out of reach of the
    /// step cap is ∞ (never the critic's flat extrapolation), the rest is the critic's.
    #[test]
    fn the_checked_batch_names_bad_input_and_bounds_far_targets() {
        fn err(
            p: &mut Planner,
            targets: &[(Foot, Pose2)],
            obs: &[Circle],
            start: (Foot, Pose2),
        ) -> String {
            p.forecast_candidates_checked(start, targets, obs, 200)
                .unwrap_err()
                .to_string()
        }
        let mut p = Planner::new(&Model::embedded().unwrap());
        let start = (Foot::Left, Pose2::new(0.0, 0.0, 0.0));
        let near = (Foot::Right, Pose2::new(1.0, 0.3, 0.2));
        let far = (Foot::Right, Pose2::new(40.0, 0.0, 0.0));
        let ball = [Circle::new(0.5, -0.6, 0.1)];
        let (f, best) = p
            .forecast_candidates_checked(start, &[far, near], &ball, 200)
            .unwrap();
        let (raw, _) = p.forecast_candidates(start, &[far, near], &ball);
        assert!(f[0].steps.is_infinite() && f[0].q.is_nan(), "{:?}", f[0]);
        assert!(
            raw[0].steps.is_finite(),
            "the critic alone answers a number"
        );
        assert_eq!(f[1], raw[1]);
        assert_eq!(best, Some(1));
        // Within the cap, the far target is the critic's again.
        let (f, _) = p
            .forecast_candidates_checked(start, &[far], &ball, 100_000)
            .unwrap();
        assert_eq!(f[0], raw[0]);
        // Every candidate out of reach: no best.
        let (_, best) = p
            .forecast_candidates_checked(start, &[far], &[], 200)
            .unwrap();
        assert_eq!(best, None);
        let nan = (Foot::Right, Pose2::new(f64::NAN, 0.0, 0.0));
        assert!(err(&mut p, &[near, nan], &ball, start).contains("target 1 pose must be finite"));
        let huge = (Foot::Right, Pose2::new(1e300, 0.0, 0.0));
        assert!(err(&mut p, &[huge], &ball, start).contains("target 0 pose"));
        // A target no foot can be placed on is out of reach, not an error.
        let inside = (Foot::Right, Pose2::new(0.5, -0.6, 0.0));
        let (f, best) = p
            .forecast_candidates_checked(
                start,
                &[inside, near],
                &[Circle::new(0.5, -0.6, 0.3)],
                200,
            )
            .unwrap();
        assert!(f[0].steps.is_infinite() && f[0].q.is_nan() && f[1].steps.is_finite());
        assert_eq!(best, Some(1));
        let e = err(&mut p, &[near], &[Circle::new(0.0, 0.0, 0.1)], start);
        assert!(e.contains("start foot"), "{e}");
        let e = err(&mut p, &[near], &[Circle::new(0.0, 0.0, f64::NAN)], start);
        assert!(
            e.contains("circle 0") && !e.contains("input: invalid"),
            "{e}"
        );
        let many = vec![Circle::new(9.0, 9.0, 0.01); crate::scene::MAX_OBSTACLES + 1];
        assert!(err(&mut p, &[near], &many, start).contains("at most 4096 obstacles"));
    }

    /// The critic reads only scenes like its training ones: a ball far away or larger
    /// than any it saw goes to the planner, and a NaN target is no "1 step".
    #[test]
    fn the_critic_reads_only_obstacles_like_its_training_ones() {
        let mut p = Planner::new(&Model::embedded().unwrap());
        let scene = |c: Option<Circle>| {
            let mut s = crate::scene::Scene::new(
                (Foot::Left, Pose2::new(0.0, 0.0, 0.0)),
                (Foot::Right, Pose2::new(2.0, 0.0, 0.0)),
            );
            s.circles.extend(c);
            s
        };
        assert!(p.critic_sees(&scene(None)));
        assert!(p.critic_sees(&scene(Some(Circle::new(1.0, 0.5, 0.2)))));
        assert!(!p.critic_sees(&scene(Some(Circle::new(100.0, 100.0, 0.2)))));
        assert!(!p.critic_sees(&scene(Some(Circle::new(1.0, 0.0, 0.6)))));
        let f = p
            .forecast_scene(&scene(Some(Circle::new(100.0, 100.0, 0.2))))
            .unwrap();
        assert_eq!(f.method, "planner");
        assert!((20.0..40.0).contains(&f.steps), "{}", f.steps);
        assert!(f.q.is_nan());
        // A critic forecast carries the critic's value, the single forecast's.
        let s = scene(Some(Circle::new(1.0, 0.5, 0.2)));
        let f = p.forecast_scene(&s).unwrap();
        assert_eq!(f.method, "critic");
        assert_eq!(f.q, p.forecast(s.start, s.target, &s.circles).q);
        let nan = p.forecast(
            (Foot::Left, Pose2::new(0.0, 0.0, 0.0)),
            (Foot::Right, Pose2::new(f64::NAN, 0.0, 0.0)),
            &[],
        );
        assert!(nan.steps.is_nan(), "{nan:?}");
    }

    /// A ball beside the target (a kick spot) is planned, not read: the critic's value
    /// there is steps too high (CRITIC_TARGET_CLEARANCE). Just past the clearance the
    /// critic reads it again.
    #[test]
    fn a_ball_beside_the_target_is_planned() {
        let mut p = Planner::new(&Model::embedded().unwrap());
        let with = |x: Real, y: Real, r: Real| {
            let mut s = crate::scene::Scene::new(
                (Foot::Left, Pose2::new(0.0, 0.0, 0.0)),
                (Foot::Right, Pose2::new(1.0, 0.0, 0.0)),
            );
            s.add_circle(Circle::new(x, y, r)).unwrap();
            s
        };
        // The edge at 0.08, 0.25 and 0.39 m from the target centre: planned.
        for (x, y, r) in [(1.15, 0.0, 0.07), (1.0, 0.4, 0.15), (0.5, 0.0, 0.11)] {
            let s = with(x, y, r);
            assert!(!p.critic_sees(&s), "{x} {y} {r}");
            let f = p.forecast_scene(&s).unwrap();
            assert_eq!(f.method, "planner", "{x} {y} {r}");
            assert!(f.steps.is_finite() && f.steps.fract() == 0.0, "{f:?}");
        }
        // 0.41 m: the critic's.
        let s = with(1.0, 0.56, 0.15);
        assert!(p.critic_sees(&s));
        assert_eq!(p.forecast_scene(&s).unwrap().method, "critic");
    }

    /// Candidates forecast by both methods are all planned, so that the best compares
    /// plans with plans; past MIXED_PLAN_LIMIT critic candidates they stay the critic's.
    #[test]
    fn forecast_scenes_compares_like_with_like() {
        let mut p = Planner::new(&Model::embedded().unwrap());
        let target = |x: Real, y: Real| {
            crate::scene::Scene::new(
                (Foot::Left, Pose2::new(0.0, 0.0, 0.0)),
                (Foot::Right, Pose2::new(x, y, 0.0)),
            )
        };
        // Clear targets: the critic's, and its best is the batched forecast's.
        let clear: Vec<_> = [(1.0, 0.0), (0.5, 0.3), (1.5, -0.4)]
            .iter()
            .map(|&(x, y)| target(x, y))
            .collect();
        let (f, best) = p.forecast_scenes(&clear).unwrap();
        assert!(f.iter().all(|f| f.method == "critic"), "{f:?}");
        assert_eq!(best, Some(1));
        // One beside a box (a polygon: the critic cannot read it): every candidate is
        // planned.
        let mut mixed = clear.clone();
        let mut walled = target(1.2, 0.0);
        walled
            .add_polygon(vec![
                crate::geom::Vec2::new(0.6, 0.5),
                crate::geom::Vec2::new(0.7, 0.5),
                crate::geom::Vec2::new(0.7, 0.6),
                crate::geom::Vec2::new(0.6, 0.6),
            ])
            .unwrap();
        mixed.push(walled);
        let (f, best) = p.forecast_scenes(&mixed).unwrap();
        assert!(f.iter().all(|f| f.method == "planner"), "{f:?}");
        assert!(
            f.iter()
                .all(|f| f.steps.is_finite() && f.steps.fract() == 0.0),
            "{f:?}"
        );
        let min = f.iter().map(|f| f.steps).fold(Real::INFINITY, Real::min);
        assert_eq!(f[best.unwrap()].steps, min);
        // Past the limit the critic's fewest-steps candidates are planned, and the rest
        // stay the critic's (and say so).
        let mut many: Vec<_> = (0..MIXED_PLAN_LIMIT + 2)
            .map(|k| target(1.3 - 0.05 * k as Real, 0.2))
            .collect();
        many.push(mixed[3].clone());
        let critic: Vec<Real> = many[..MIXED_PLAN_LIMIT + 2]
            .iter()
            .map(|s| p.forecast_scene(s).unwrap().steps)
            .collect();
        let (f, _) = p.forecast_scenes(&many).unwrap();
        let left: Vec<usize> = (0..f.len()).filter(|&i| f[i].method == "critic").collect();
        assert_eq!(left.len(), 2, "{f:?}");
        let mut order: Vec<usize> = (0..critic.len()).collect();
        order.sort_by(|&a, &b| critic[a].total_cmp(&critic[b]));
        let mut farthest = order[MIXED_PLAN_LIMIT..].to_vec();
        farthest.sort_unstable();
        assert_eq!(left, farthest);
        // Copies of a candidate do not change the pick: the planned copies win.
        let mut copies = vec![mixed[0].clone(); MIXED_PLAN_LIMIT + 1];
        copies.push(mixed[3].clone());
        let (f, best) = p.forecast_scenes(&copies).unwrap();
        let b = best.unwrap();
        assert!(
            b < MIXED_PLAN_LIMIT + 1 && f[b].method == "planner",
            "{f:?}"
        );
        // A bad candidate is named.
        let mut bad = clear;
        bad.push(target(f64::NAN, 0.0));
        let e = p.forecast_scenes(&bad).unwrap_err().to_string();
        assert!(e.contains("candidate 3"), "{e}");
    }

    /// More candidates than one chunk: the same forecasts as one at a time, across the
    /// chunk boundary.
    #[test]
    fn chunked_batches_equal_single_forecasts() {
        let mut p = Planner::new(&Model::embedded().unwrap());
        let start = (Foot::Left, Pose2::new(0.0, 0.0, 0.0));
        let n = super::FORECAST_CHUNK + 5;
        let targets: Vec<(Foot, Pose2)> = (0..n)
            .map(|i| {
                let a = i as f64 * 0.01;
                (Foot::Right, Pose2::new(1.5 * a.cos(), 1.5 * a.sin(), a))
            })
            .collect();
        let (all, best) = p.forecast_candidates(start, &targets, &[]);
        assert_eq!(all.len(), n);
        assert!(best.is_some());
        for i in [0, super::FORECAST_CHUNK - 1, super::FORECAST_CHUNK, n - 1] {
            let one = p.forecast(start, targets[i], &[]);
            assert!(
                (one.steps - all[i].steps).abs() < 1e-4,
                "{i}: {one:?} {:?}",
                all[i]
            );
        }
    }

    #[test]
    fn batch_forecast_equals_single_forecasts() {
        // The paper's 8-float model and the three-obstacle one (its own batch path).
        for m in [
            Model::embedded().unwrap(),
            Model::embedded_clutter().unwrap(),
        ] {
            batch_equals_single(&mut Planner::new(&m));
        }
    }

    fn batch_equals_single(p: &mut Planner) {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(8);
        let start = (Foot::Left, Pose2::new(-1.0, 0.5, 0.3));
        let obstacles = [
            Circle::new(-0.4, 0.2, 0.1),
            Circle::new(0.3, -0.2, 0.15),
            Circle::new(0.5, 0.6, 0.12),
        ];
        let mut targets: Vec<(Foot, Pose2)> = (0..20)
            .map(|_| {
                (
                    Foot::Right,
                    Pose2::new(
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-3.0..3.0),
                    ),
                )
            })
            .collect();
        targets.push(start); // already reached: 0 steps
        let (batch, best) = p.forecast_candidates(start, &targets, &obstacles);
        for (t, b) in targets.iter().zip(&batch) {
            let one = p.forecast(start, *t, &obstacles);
            assert!(
                (one.steps - b.steps).abs() < 1e-3,
                "{} vs {}",
                one.steps,
                b.steps
            );
        }
        assert_eq!(batch.last().unwrap().steps, 0.0);
        assert_eq!(best, Some(targets.len() - 1));
    }
}
