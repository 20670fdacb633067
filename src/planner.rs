//! The FootstepNet planner: roll out the actor from the support foot to the target foot
//! (paper Sec. IV "roll-out"), then check the plan.
//!
//! The policy sees one obstacle (the paper's MDP). With several obstacles, each step
//! observes the one nearest to the current support foot (distance to its edge); the check
//! covers all of them.
//!
//! # Example
//! ```
//! use footstepnet::planner::{Planner, PlanRequest};
//! use footstepnet::{Foot, Pose2, model::Model};
//! let mut planner = Planner::new(&Model::embedded().unwrap());
//! let req = PlanRequest::new((Foot::Left, Pose2::new(-1.0, 0.3, 0.0)), (Foot::Right, Pose2::new(0.0, 0.0, 0.0)));
//! let plan = planner.plan(&req).unwrap();
//! assert_eq!(plan.footsteps[0].pose, Pose2::new(-1.0, 0.3, 0.0));
//! if plan.valid { assert!(plan.reached); }
//! ```

mod anytime;
mod bound;
pub mod certify;
mod funnel;
mod guide;
mod lattice_search;
mod optimize;

pub use anytime::{
    AnytimeOptions, AnytimePlan, Budget, DEFAULT_BUDGET_MS, FIRST_PLAN_BUDGET_FACTOR,
    MAX_PREVIOUS_FOOTSTEPS, MAX_TIME_BUDGET, PREVIOUS_PLAN_ANGLE, PREVIOUS_PLAN_DISTANCE,
    REPAIR_MAX_STEPS,
};
pub use bound::StepBound;
pub use lattice_search::{has_clear_first_step, has_clear_stance};
pub use optimize::CLEARANCE;

use crate::env::obs::{encode_with_trig, target_angle_error, target_distance, WideObs};
use crate::env::{sim, RewardConfig};
use crate::error::{Error, Result};
use crate::geom::{foot_collides, Circle, CollisionModel, ConvexPolygon, Foot, Pose2, Real};
use crate::model::Model;
use crate::nn::infer::{InferScratch, InferenceMlp};
use crate::robot::RobotConfig;
use crate::scene::{foot_collides_any, Scene};
use serde::{Deserialize, Serialize};

/// A footstep: which foot, where. Serialized as the CLI's JSON writes one,
/// `{"foot": "left", "pose": [x, y, θ]}` (metres, radians).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Footstep {
    /// The foot.
    pub foot: Foot,
    /// Its world pose.
    #[serde(with = "crate::scene::pose_array")]
    pub pose: Pose2,
}

/// What to plan.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanRequest {
    /// The current support foot.
    pub start: (Foot, Pose2),
    /// The foot to place and where.
    pub target: (Foot, Pose2),
    /// Circular obstacles.
    pub obstacles: Vec<Circle>,
    /// Convex polygonal obstacles. The policy observes the nearest obstacle of either
    /// kind; a polygon is shown to it as the disc of radius [`POLYGON_STAND_IN_RADIUS`]
    /// tangent to the polygon's point nearest to the support foot.
    pub polygons: Vec<ConvexPolygon>,
    /// Plan only this many footsteps (the paper's on-line horizon H); `None`: until the
    /// target is reached or `max_steps`.
    pub horizon: Option<usize>,
    /// Step cap of a full roll-out (default 200).
    pub max_steps: usize,
    /// Roll-outs to try (default 1: the paper's deterministic roll-out). With `K > 1`,
    /// `K − 1` further roll-outs perturb the actor's actions with Gaussian noise
    /// (σ = [`ROLLOUT_NOISE`] of the action scale, seeded by `seed`) and the valid plan with
    /// the fewest steps is kept — never worse than the deterministic one. With a horizon,
    /// the best full plan is cut to `H` footsteps.
    pub rollouts: usize,
    /// Seed of the perturbed roll-outs.
    pub seed: u64,
    /// The collision guard (default on; off is the paper's plain roll-out). When the
    /// actor's footstep would overlap an obstacle (any of them, exact test — the policy
    /// itself only sees the nearest one), the planner takes instead the collision-free
    /// candidate step with the highest critic value `Q(s, a)`, among a fixed lattice of
    /// [`GUARD_LATTICE`]³ displacements spanning the feasible set and the actor's step
    /// shortened to 3/4, 1/2 and 1/4. If every candidate collides the actor's step is
    /// kept and the plan is reported invalid. A step that does not collide is never
    /// changed, so the guard costs nothing on obstacle-free paths.
    pub guard: bool,
    /// Accept a start foot that overlaps an obstacle (default `false`: an error, the
    /// scene is usually wrong). The start footstep is where the robot stands, so it is
    /// never checked; every new footstep still must be clear. The reference scenes let an
    /// episode start there (2.5 % of `any-withball` episodes with a 0.25 m ball), and
    /// [`crate::eval::evaluate_planner`] plans them as the environment runs them.
    pub allow_start_in_obstacle: bool,
}

/// Radius of the disc a polygon is shown to the policy as (see [`PlanRequest::polygons`]),
/// m: a mid-size obstacle of the training range.
pub const POLYGON_STAND_IN_RADIUS: Real = 0.15;

/// Points per axis of the collision guard's candidate lattice (see
/// [`PlanRequest::guard`]).
pub const GUARD_LATTICE: usize = 5;

/// Noise of the extra roll-outs, as a fraction of the action scale.
pub const ROLLOUT_NOISE: f32 = 0.15;

impl PlanRequest {
    /// A full roll-out request without obstacles.
    #[must_use]
    pub fn new(start: (Foot, Pose2), target: (Foot, Pose2)) -> Self {
        Self {
            start,
            target,
            obstacles: Vec::new(),
            polygons: Vec::new(),
            horizon: None,
            max_steps: 200,
            rollouts: 1,
            seed: 0,
            guard: true,
            allow_start_in_obstacle: false,
        }
    }

    /// A full roll-out request for a scene.
    #[must_use]
    pub fn from_scene(scene: &Scene) -> Self {
        let mut r = Self::new(scene.start, scene.target);
        r.obstacles.clone_from(&scene.circles);
        r.polygons.clone_from(&scene.polygons);
        r
    }

    /// The scene this request plans in.
    #[must_use]
    pub fn scene(&self) -> Scene {
        Scene {
            start: self.start,
            target: self.target,
            circles: self.obstacles.clone(),
            polygons: self.polygons.clone(),
        }
    }

    /// Checks numbers are finite, radii non-negative, the start foot clear of every
    /// obstacle (exact test) and the target not blocked: the target foot may cut an
    /// obstacle a little, as any pose within the distance tolerance counts (a 0.25 m ball
    /// 0.3 m ahead of the target cuts its toe by 2 cm), but not so much that the foot
    /// shrunk by half the tolerance on every side meets it
    /// ([`crate::scene::validate_parts`], the scene's own check); then that the target is
    /// in range and the target within `max_steps` steps ([`StepBound`]: a proven lower
    /// bound on the steps, obstacles aside).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming the problem.
    pub fn validate(&self, robot: &RobotConfig) -> Result<()> {
        self.validate_with(robot, &crate::stepset::StepGeometry::new(robot))
    }

    /// [`PlanRequest::validate`] with the robot's step set compiled once (a planner holds
    /// it; compiling a 64-row polytope takes about 1.5 ms).
    ///
    /// # Errors
    /// As [`PlanRequest::validate`].
    pub fn validate_with(
        &self,
        robot: &RobotConfig,
        geometry: &crate::stepset::StepGeometry,
    ) -> Result<()> {
        crate::scene::validate_parts(
            robot,
            (self.start, self.target),
            &self.obstacles,
            &self.polygons,
            self.allow_start_in_obstacle,
        )?;
        if self.max_steps == 0 || self.max_steps > 100_000 {
            return Err(Error::InvalidInput(format!(
                "max_steps must be in 1..=100000, got {}",
                self.max_steps
            )));
        }
        // A horizon plans only its first steps towards the target, whatever the cap.
        let need = StepBound::new(robot, geometry).steps(self.start, self.target);
        if self.horizon.is_none() && need > self.max_steps {
            let dist = (self.target.1.position() - self.start.1.position()).norm();
            return Err(Error::InvalidInput(format!(
                "no plan of at most {} steps exists: the target is {} m from the start and \
                 any plan needs at least {need} footsteps (the robot's step limits, \
                 obstacles aside); raise max_steps or plan to a nearer target",
                self.max_steps,
                crate::error::short_number(dist),
            )));
        }
        if let Some(h) = self.horizon {
            if h == 0 || h > self.max_steps {
                return Err(Error::InvalidInput(format!(
                    "horizon must be in 1..=max_steps ({}), got {h}",
                    self.max_steps
                )));
            }
        }
        if self.rollouts == 0 || self.rollouts > 10_000 {
            return Err(Error::InvalidInput(format!(
                "rollouts must be in 1..=10000, got {}",
                self.rollouts
            )));
        }
        Ok(())
    }
}

/// A planned footstep sequence and its check.
///
/// Serialized with the keys of `footstepnet plan --json` (`footsteps`, `reached`,
/// `steps`, `valid`, `problems`); deserializing reads that output back, ignoring its
/// other keys (`forecast_steps`, `source`, ...), and refuses a plan without footsteps or
/// whose `steps` is not their number less one, or one `valid` with problems. It does
/// not re-check the plan: [`check_scene_plan`] does.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "PlanFile")]
pub struct Plan {
    /// The footsteps; the first is the start support foot.
    pub footsteps: Vec<Footstep>,
    /// The target foot is on the target (within the robot's tolerances).
    pub reached: bool,
    /// Number of steps (`footsteps.len() − 1`).
    pub steps: usize,
    /// Every displacement is feasible and every footstep collision-free; for a full
    /// roll-out also that the target was reached.
    pub valid: bool,
    /// What failed the check, if anything.
    pub problems: Vec<String>,
}

/// [`Plan`] as read, before its consistency checks.
#[derive(Deserialize)]
struct PlanFile {
    footsteps: Vec<Footstep>,
    reached: bool,
    steps: usize,
    valid: bool,
    problems: Vec<String>,
}

impl TryFrom<PlanFile> for Plan {
    type Error = String;
    fn try_from(f: PlanFile) -> std::result::Result<Self, String> {
        if f.footsteps.is_empty() {
            return Err("a plan holds at least its start footstep".into());
        }
        if f.steps != f.footsteps.len() - 1 {
            return Err(format!(
                "`steps` is {} but the plan has {} footsteps ({} steps)",
                f.steps,
                f.footsteps.len(),
                f.footsteps.len() - 1
            ));
        }
        if f.valid && !f.problems.is_empty() {
            return Err(format!(
                "the plan says it is valid but lists {} problem(s)",
                f.problems.len()
            ));
        }
        Ok(Plan {
            footsteps: f.footsteps,
            reached: f.reached,
            steps: f.steps,
            valid: f.valid,
            problems: f.problems,
        })
    }
}

/// The actor (and critic) ready for on-line use; reuse one per thread.
#[derive(Debug, Clone)]
pub struct Planner {
    pub(crate) actor: InferenceMlp,
    pub(crate) critic: InferenceMlp,
    pub(crate) scale: [Real; 3],
    pub(crate) robot: RobotConfig,
    pub(crate) reward: RewardConfig,
    pub(crate) scratch: InferScratch,
    pub(crate) steps_inv: crate::forecast::StepsFromQ,
    pub(crate) clip: sim::StepClip,
    pub(crate) stand_in: bool,
    pub(crate) calibration: [Real; 2],
    /// Project actor outputs before the critic ([`crate::model::ModelMeta::feasible_actions`]).
    pub(crate) feasible: Option<crate::robot::FeasibleSet>,
    /// Farthest start–target distance of the model's training scenes, m.
    pub(crate) trained_distance: Real,
    /// Largest obstacle radius of the model's training scenes, m (`None`: trained
    /// without obstacles).
    pub(crate) trained_radius: Option<Real>,
    /// Obstacles the model sees ([`Model::view_obstacles`]; 1: the paper's).
    pub(crate) view: usize,
    /// A second model whose roll-outs the anytime planner adds as candidates where the
    /// way is blocked ([`Planner::with_assistant`]).
    pub(crate) assistant: Option<Box<Planner>>,
}

impl Planner {
    /// Prepares a model for inference.
    #[must_use]
    pub fn new(model: &Model) -> Self {
        Self {
            actor: InferenceMlp::from_mlp(&model.actor),
            critic: InferenceMlp::from_mlp(&model.critic1),
            scale: model.meta.action_scale,
            robot: model.meta.robot.clone(),
            reward: model.meta.reward.clone(),
            scratch: InferScratch::default(),
            steps_inv: crate::forecast::StepsFromQ::new(model.meta.gamma),
            clip: sim::StepClip::new(&model.meta.robot),
            stand_in: model.needs_obstacle_stand_in(),
            calibration: model.meta.forecast_calibration.unwrap_or([1.0, 0.0]),
            feasible: model
                .meta
                .feasible_actions
                .then(|| crate::robot::FeasibleSet::of_robot(&model.meta.robot)),
            trained_distance: model.meta.env.area_half_size * std::f64::consts::SQRT_2,
            trained_radius: model.meta.env.obstacle.as_ref().map(|o| o.radius[1]),
            view: model.view_obstacles(),
            assistant: None,
        }
    }

    /// The default planner: the embedded model with the embedded three-obstacle model
    /// ([`Model::embedded_clutter`]) as its assistant ([`Planner::with_assistant`]) — what
    /// `footstepnet plan` and `forecast` use without `--model`.
    ///
    /// # Errors
    /// [`crate::Error::Model`] if an embedded model is corrupt (a build defect).
    pub fn embedded() -> crate::error::Result<Self> {
        Planner::new(&Model::embedded()?).with_embedded_assistant()
    }

    /// The planner of a model folder (as [`Model::load`]), with the folder's
    /// `assistant/` model as its assistant ([`Planner::with_assistant`]) when the folder
    /// holds one (`models/nao-like/assistant`, the NAO-like robot's three-obstacle
    /// model): what `--model DIR` plans with.
    ///
    /// # Errors
    /// As [`Model::load`] for either model (an `assistant` folder that is not a model of
    /// the same robot is an error, not ignored).
    pub fn load(path: &std::path::Path) -> crate::error::Result<Self> {
        Planner::new(&Model::load(path)?).with_assistant_of(path)
    }

    /// [`Planner::with_assistant`] with the `assistant/` model of the model folder at
    /// `path` when it has one ([`Model::load_assistant`]), else unchanged: for a planner
    /// of that folder's model, already loaded.
    ///
    /// # Errors
    /// As [`Model::load`] for the assistant; [`crate::Error::Model`] naming its folder
    /// when it was trained for another robot.
    pub fn with_assistant_of(self, path: &std::path::Path) -> crate::error::Result<Self> {
        match Model::load_assistant(path)? {
            Some(a) => self.with_assistant(&a).map_err(|e| match e {
                crate::Error::InvalidInput(m) => crate::Error::Model(format!(
                    "{}: {m}",
                    crate::model::assistant_path(path).display()
                )),
                other => other,
            }),
            None => Ok(self),
        }
    }

    /// [`Planner::with_assistant`] with the embedded three-obstacle model (for a planner
    /// of the embedded default model, already loaded).
    ///
    /// # Errors
    /// As [`Planner::with_assistant`]; [`crate::Error::Model`] if the embedded model is
    /// corrupt (a build defect).
    pub fn with_embedded_assistant(self) -> crate::error::Result<Self> {
        self.with_assistant(&Model::embedded_clutter()?)
    }

    /// Adds a second model (e.g. `models/clutter`, which sees the three nearest
    /// obstacles) whose roll-outs [`Planner::plan_anytime`] offers as further candidates
    /// where the way to the target is blocked; this planner's own model still plans
    /// everywhere else and forecasts.
    ///
    /// # Errors
    /// [`crate::Error::InvalidInput`] when the two models are for different robots.
    pub fn with_assistant(mut self, model: &Model) -> crate::error::Result<Self> {
        if model.meta.robot != self.robot {
            return Err(crate::Error::InvalidInput(
                "the assistant model was trained for another robot than the planner's model".into(),
            ));
        }
        self.assistant = Some(Box::new(Planner::new(model)));
        Ok(self)
    }

    /// How many obstacles the model sees (1: the paper's; more: the nearest ones, see
    /// [`crate::env::obs::encode_view`]).
    #[must_use]
    pub fn view_obstacles(&self) -> usize {
        self.view
    }

    /// The robot the model was trained for.
    #[must_use]
    pub fn robot(&self) -> &RobotConfig {
        &self.robot
    }

    /// The observation of a support foot for a target and the obstacle nearest to it (the
    /// nearest ones, for a model that sees several), as this model reads it (see
    /// [`Model::needs_obstacle_stand_in`]).
    #[inline]
    #[must_use]
    pub fn observe(
        &self,
        support: (Foot, Pose2),
        target: (Foot, Pose2),
        obstacles: &[Circle],
    ) -> WideObs {
        if self.view > 1 {
            return self.observe_view(support, target, obstacles, &[]);
        }
        self.observe_one(support, target, nearest(support.1, obstacles))
    }

    /// The paper's observation of one obstacle (the stand-in filled in where the model
    /// needs it).
    #[inline]
    fn observe_one(
        &self,
        support: (Foot, Pose2),
        target: (Foot, Pose2),
        near: Option<&Circle>,
    ) -> WideObs {
        let (s, c) = support.1.theta.sin_cos();
        let (ts, tc) = target.1.theta.sin_cos();
        let mut o = encode_with_trig(support.1, s, c, support.0, target.1, ts, tc, target.0, near);
        if self.stand_in {
            crate::env::obs::fill_absent_obstacle(&mut o);
        }
        WideObs::new(&o, 1)
    }

    /// The observation of a model that sees several obstacles: the nearest circles and
    /// polygon stand-in discs ([`nearest_view`]), nearest first.
    fn observe_view(
        &self,
        support: (Foot, Pose2),
        target: (Foot, Pose2),
        circles: &[Circle],
        polygons: &[ConvexPolygon],
    ) -> WideObs {
        let p = support.1.position();
        let mut near = [Circle::new(0.0, 0.0, 0.0); crate::env::obs::MAX_VIEW];
        let n = crate::env::obs::nearest_k(
            support.1,
            circles
                .iter()
                .copied()
                .chain(polygons.iter().map(|poly| polygon_view(p, poly).1)),
            self.view,
            &mut near,
        );
        let mut o = crate::env::obs::encode_view(
            support.1,
            support.0,
            target.1,
            target.0,
            &near[..n],
            self.view,
        );
        if self.stand_in {
            crate::env::obs::fill_absent_obstacle(o.base_mut());
        }
        o
    }

    /// [`Planner::observe`] with polygons too: the nearest obstacle of either kind, a
    /// polygon shown as its stand-in disc (see [`PlanRequest::polygons`]).
    #[inline]
    #[must_use]
    pub fn observe_all(
        &self,
        support: (Foot, Pose2),
        target: (Foot, Pose2),
        circles: &[Circle],
        polygons: &[ConvexPolygon],
    ) -> WideObs {
        if polygons.is_empty() {
            return self.observe(support, target, circles);
        }
        if self.view > 1 {
            return self.observe_view(support, target, circles, polygons);
        }
        let near = nearest_view(support.1, circles, polygons);
        self.observe_one(support, target, near.as_ref())
    }

    /// The actor's raw action for an observation of the model's width (physical units,
    /// mirrored frame).
    ///
    /// # Panics
    /// If `obs` is not the model's observation width (8 for the paper's model; the
    /// observations of [`Planner::observe`] and [`Planner::observe_all`] always are).
    #[inline]
    pub fn act(&mut self, obs: &[f32]) -> [Real; 3] {
        let mut a = [0.0f32; 3];
        self.actor.forward(obs, &mut a, &mut self.scratch);
        [
            Real::from(a[0]) * self.scale[0],
            Real::from(a[1]) * self.scale[1],
            Real::from(a[2]) * self.scale[2],
        ]
    }

    /// Is the target reached from this observation?
    ///
    /// # Panics
    /// If `obs` is shorter than the paper's 8 floats (an observation of
    /// [`Planner::observe`] or [`Planner::observe_all`] never is).
    #[inline]
    #[must_use]
    pub fn is_reached(&self, obs: &[f32]) -> bool {
        obs[4] == 1.0
            && target_distance(obs) < self.robot.distance_tolerance
            && target_angle_error(obs) < self.robot.angle_tolerance()
    }

    /// The next footstep from `support` (one actor inference).
    #[inline]
    pub fn next_footstep(
        &mut self,
        support: (Foot, Pose2),
        target: (Foot, Pose2),
        obstacles: &[Circle],
    ) -> Footstep {
        let obs = self.observe(support, target, obstacles);
        let a = self.act(&obs);
        self.place(support, a)
    }

    /// The footstep a raw action (physical units, mirrored frame) takes from `support`:
    /// clipped into the feasible set, placed from the neutral pose.
    #[inline]
    fn place(&self, support: (Foot, Pose2), action: [Real; 3]) -> Footstep {
        let d = self.clip.clip(support.0, action);
        let (s, c) = support.1.theta.sin_cos();
        Footstep {
            foot: support.0.other(),
            pose: sim::place_foot(&self.robot, support.1, s, c, support.0, d),
        }
    }

    /// Would a footstep at `pose` from the support foot `support` overlap it
    /// ([`crate::stepset::StepGeometry::self_collides`])? Always `false` for a step set
    /// that cannot self-collide (Sigmaban's), without computing anything.
    #[cfg(test)]
    fn lands_on_support(&self, support: (Foot, Pose2), pose: Pose2) -> bool {
        let g = self.clip.geometry();
        g.can_self_collide() && {
            let d = sim::displacement_between(&self.robot, support.1, support.0, pose);
            g.self_collides(sim::mirror(support.0, d))
        }
    }

    /// Rolls the actor out for `req` and checks the result.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for non-finite numbers or a start/target inside an
    /// obstacle. Failing to reach is not an error: the plan says `valid: false`.
    pub fn plan(&mut self, req: &PlanRequest) -> Result<Plan> {
        use rand::SeedableRng;
        req.validate_with(&self.robot, self.clip.geometry())?;
        let full = req.rollouts > 1;
        let cap = if full {
            req.max_steps
        } else {
            req.horizon.unwrap_or(req.max_steps)
        };
        let (mut footsteps, mut reached) = self.rollout(req, cap, None);
        if full {
            let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(req.seed);
            let mut best_ok = reached
                && check_footsteps_with(
                    &self.clip,
                    &self.robot,
                    &footsteps,
                    &req.obstacles,
                    &req.polygons,
                )
                .is_empty();
            for _ in 1..req.rollouts {
                let (f, r) = self.rollout(req, cap, Some(&mut rng));
                let ok = r
                    && check_footsteps_with(
                        &self.clip,
                        &self.robot,
                        &f,
                        &req.obstacles,
                        &req.polygons,
                    )
                    .is_empty();
                if ok && (!best_ok || f.len() < footsteps.len()) {
                    footsteps = f;
                    reached = r;
                    best_ok = true;
                }
            }
            if let Some(h) = req.horizon {
                if footsteps.len() > h + 1 {
                    footsteps.truncate(h + 1);
                    reached = false;
                }
            }
        }
        let mut problems = check_footsteps_with(
            &self.clip,
            &self.robot,
            &footsteps,
            &req.obstacles,
            &req.polygons,
        );
        if !reached && req.horizon.is_none() {
            problems.push(format!("target not reached within {} steps", req.max_steps));
        }
        Ok(Plan {
            steps: footsteps.len() - 1,
            footsteps,
            reached,
            valid: problems.is_empty(),
            problems,
        })
    }

    /// One roll-out of at most `cap` steps; with `noise`, actions are perturbed.
    fn rollout(
        &mut self,
        req: &PlanRequest,
        cap: usize,
        mut noise: Option<&mut rand_xoshiro::Xoshiro256PlusPlus>,
    ) -> (Vec<Footstep>, bool) {
        use rand_distr::{Distribution, StandardNormal};
        let mut footsteps = Vec::with_capacity(cap.min(256) + 1);
        let mut cur = req.start;
        footsteps.push(Footstep {
            foot: cur.0,
            pose: cur.1,
        });
        let mut obs = self.observe_all(cur, req.target, &req.obstacles, &req.polygons);
        let mut reached = self.is_reached(&obs);
        while !reached && footsteps.len() <= cap {
            let mut a = self.act(&obs);
            if let Some(rng) = noise.as_deref_mut() {
                for (k, v) in a.iter_mut().enumerate() {
                    let z: f32 = StandardNormal.sample(rng);
                    *v += Real::from(ROLLOUT_NOISE * z) * self.scale[k];
                }
            }
            let mut f = self.place(cur, a);
            if req.guard && foot_collides_any(&self.robot, f.pose, &req.obstacles, &req.polygons) {
                if let Some(g) = self.guarded_step(cur, &obs, a, &req.obstacles, &req.polygons) {
                    f = g;
                }
            }
            footsteps.push(f);
            cur = (f.foot, f.pose);
            obs = self.observe_all(cur, req.target, &req.obstacles, &req.polygons);
            reached = self.is_reached(&obs);
        }
        (footsteps, reached)
    }
}

impl Planner {
    /// The collision guard's replacement for a colliding step `a` from `cur` (see
    /// [`PlanRequest::guard`]): the clear candidate with the highest `Q(obs, a)`.
    fn guarded_step(
        &mut self,
        cur: (Foot, Pose2),
        obs: &[f32],
        a: [Real; 3],
        obstacles: &[Circle],
        polygons: &[ConvexPolygon],
    ) -> Option<Footstep> {
        let shortened = [0.75, 0.5, 0.25].map(|s| a.map(|v| v * s));
        let scale = self.scale;
        let physical = action_lattice(GUARD_LATTICE)
            .map(|u| std::array::from_fn(|k| u[k] * scale[k]))
            .chain(shortened);
        let placed: Vec<([Real; 3], Footstep)> =
            physical.map(|cand| (cand, self.place(cur, cand))).collect();
        // In a crowded scene only the obstacles within reach of a candidate are tested
        // (the same answer, without 128 tests of every obstacle per step).
        let mut near = crate::scene::Near::new(obstacles, polygons);
        let at = cur.1.position();
        near.gather(&self.robot, at, || {
            placed
                .iter()
                .map(|(_, f)| (f.pose.position() - at).norm())
                .fold(0.0, Real::max)
        });
        // The clear candidates, then one batched critic pass over them.
        let mut feet = Vec::with_capacity(placed.len());
        let mut x = Vec::with_capacity(feet.capacity() * (obs.len() + 3));
        for &(cand, f) in &placed {
            if near.foot_collides(&self.robot, f.pose) {
                continue;
            }
            // The critic judges the executed (clipped) step in the policy's frame
            // (right support: no mirroring), in scaled units.
            let d = self.clip.clip(Foot::Right, cand);
            x.extend_from_slice(obs);
            x.extend(d.iter().zip(&self.scale).map(|(v, s)| (v / s) as f32));
            feet.push(f);
        }
        if feet.is_empty() {
            return None;
        }
        let mut q = vec![0.0f32; feet.len()];
        self.critic
            .forward_batch(&x, feet.len(), &mut q, &mut self.scratch);
        let mut best = 0;
        for (i, v) in q.iter().enumerate() {
            if *v > q[best] {
                best = i;
            }
        }
        Some(feet[best])
    }
}

/// A lattice of `n` values per axis over the (symmetric) action box, in scaled units
/// `[-1, 1]` (the environment's clip brings them into the feasible set), the last axis
/// varying fastest: the collision guard's candidates and [`crate::eval::start_trapped`]'s
/// steps.
pub(crate) fn action_lattice(n: usize) -> impl Iterator<Item = [Real; 3]> {
    let v = move |i: usize| Real::from(-1.0 + 2.0 * i as f32 / (n - 1) as f32);
    (0..n * n * n).map(move |c| [v(c / (n * n)), v(c / n % n), v(c % n)])
}

/// Does a foot at `pose` overlap any obstacle (exact test)?
pub(crate) fn collides_any(robot: &RobotConfig, pose: Pose2, obstacles: &[Circle]) -> bool {
    obstacles.iter().any(|o| {
        foot_collides(
            pose,
            robot.foot_length,
            robot.foot_width,
            o,
            CollisionModel::Exact,
        )
    })
}

/// The obstacle nearest to a foot, as the policy is shown it: a circle itself, or a
/// polygon's stand-in disc of radius [`POLYGON_STAND_IN_RADIUS`] touching the polygon's
/// point nearest to the foot from inside.
#[must_use]
pub fn nearest_view(pose: Pose2, circles: &[Circle], polygons: &[ConvexPolygon]) -> Option<Circle> {
    let p = pose.position();
    let mut best: Option<(Real, Circle)> =
        nearest(pose, circles).map(|c| ((c.center - p).norm() - c.radius, *c));
    for poly in polygons {
        let b = poly.bounding_circle();
        if best.is_some_and(|(d, _)| (b.center - p).norm() - b.radius >= d) {
            continue;
        }
        let (d, disc) = polygon_view(p, poly);
        if best.is_none_or(|(bd, _)| d < bd) {
            best = Some((d, disc));
        }
    }
    best.map(|(_, c)| c)
}

/// A polygon as the policy is shown it from `p`: its signed distance and the stand-in
/// disc of radius [`POLYGON_STAND_IN_RADIUS`] touching its point nearest to `p` from
/// inside.
fn polygon_view(p: crate::geom::Vec2, poly: &ConvexPolygon) -> (Real, Circle) {
    let d = poly.signed_distance(p);
    let q = poly.nearest_point(p);
    let dir = q - p;
    let len = dir.norm();
    let r = POLYGON_STAND_IN_RADIUS;
    let center = if d > 1e-9 && len > 1e-9 {
        q + dir.scale(r / len)
    } else {
        q
    };
    (d, Circle { center, radius: r })
}

/// The obstacle nearest to a foot (by distance to its edge).
#[must_use]
pub fn nearest(pose: Pose2, obstacles: &[Circle]) -> Option<&Circle> {
    // Each distance once (a `min_by` computes two per comparison); the first of equal
    // ones, as `min_by` returns. A circle whose centre is, squared, clearly farther than
    // the best distance plus its radius cannot be nearer: skipped before its `hypot`
    // (the margin, 1e-12 relative, dwarfs the rounding of either side, so the answer is
    // the one the plain loop gives; among 4 096 pebbles the hypots were 45 % of a plan).
    if obstacles.len() <= 1 {
        // The paper's scenes: no distance needed (the environment's hot path).
        return obstacles.first();
    }
    let p = pose.position();
    let mut best: Option<(Real, &Circle)> = None;
    for o in obstacles {
        let v = o.center - p;
        if let Some((b, _)) = best {
            let r = b + o.radius;
            if r > 0.0 && v.x * v.x + v.y * v.y > r * r * (1.0 + 1e-12) {
                continue;
            }
        }
        let d = v.norm() - o.radius;
        if best.is_none_or(|(b, _)| d.total_cmp(&b).is_lt()) {
            best = Some((d, o));
        }
    }
    best.map(|(_, o)| o)
}

/// [`check_plan`] against circles and polygons.
#[must_use]
pub fn check_footsteps(
    robot: &RobotConfig,
    footsteps: &[Footstep],
    circles: &[Circle],
    polygons: &[ConvexPolygon],
) -> Vec<String> {
    if let Some(bad) = invalid_robot(robot) {
        return vec![bad];
    }
    check_footsteps_with(
        &sim::StepClip::new(robot),
        robot,
        footsteps,
        circles,
        polygons,
    )
}

/// [`check_footsteps`] with the step set compiled, for a robot already validated (the
/// planners' own, checked when their model was loaded: their hot loops check every
/// candidate plan, and neither the validation nor the compiled set needs redoing).
pub(crate) fn check_footsteps_with(
    clip: &sim::StepClip,
    robot: &RobotConfig,
    footsteps: &[Footstep],
    circles: &[Circle],
    polygons: &[ConvexPolygon],
) -> Vec<String> {
    let mut problems = check_plan_with(clip, robot, footsteps, circles);
    for (i, f) in footsteps.iter().enumerate().skip(1) {
        if !f.pose.is_finite() {
            continue;
        }
        for (k, o) in polygons.iter().enumerate() {
            if o.foot_collides(f.pose, robot.foot_length, robot.foot_width) {
                problems.push(format!(
                    "footstep {i} ({}) collides with polygon {k}",
                    f.foot
                ));
            }
        }
    }
    problems
}

/// Checks a scene's plan: [`check_footsteps`] with the scene's obstacles, and that the
/// plan starts on the scene's start foot. Whether it reaches the target is not judged
/// here (a plan cut at a horizon is sound without): the end-to-end check, the last
/// footstep the target foot within the tolerances too, is
/// [`crate::experiments::reference::check_scene_plan`].
#[must_use]
pub fn check_scene_plan(robot: &RobotConfig, footsteps: &[Footstep], scene: &Scene) -> Vec<String> {
    let mut p = check_footsteps(robot, footsteps, &scene.circles, &scene.polygons);
    match footsteps.first() {
        Some(f) if f.foot == scene.start.0 && f.pose == scene.start.1 => {}
        _ => p.insert(
            0,
            "the plan does not start on the scene's start foot".into(),
        ),
    }
    p
}

/// Checks a footstep sequence: sides alternate, each displacement lies inside the robot's
/// feasible step set (its gauge ≤ 1 + 1e-9, [`crate::stepset::StepGeometry::contains`];
/// the ellipsoid norm of Eq. (1) for the paper's set), no footstep overlaps the support
/// foot it is taken from (self-collision, with the robot's `feet_clearance`) and none
/// overlaps an obstacle (exact). Returns the problems found (empty: the plan is sound;
/// an invalid `robot` is one problem, naming its field). Any planner's output can be
/// checked with it.
#[must_use]
pub fn check_plan(
    robot: &RobotConfig,
    footsteps: &[Footstep],
    obstacles: &[Circle],
) -> Vec<String> {
    if let Some(bad) = invalid_robot(robot) {
        return vec![bad];
    }
    check_plan_with(&sim::StepClip::new(robot), robot, footsteps, obstacles)
}

/// A robot that is not one (a negative foot width, a NaN spacing) cannot judge a plan:
/// every answer would be wrong. The one problem the checkers then return.
fn invalid_robot(robot: &RobotConfig) -> Option<String> {
    robot
        .validate()
        .err()
        .map(|e| format!("the robot is invalid: {}", e.detail()))
}

/// [`check_plan`] with the step set compiled.
pub(crate) fn check_plan_with(
    clip: &sim::StepClip,
    robot: &RobotConfig,
    footsteps: &[Footstep],
    obstacles: &[Circle],
) -> Vec<String> {
    let geometry = clip.geometry();
    let mut problems = Vec::new();
    for (i, f) in footsteps.iter().enumerate() {
        if !f.pose.is_finite() {
            problems.push(format!("footstep {i}: non-finite pose"));
            continue;
        }
        if i > 0 {
            for (k, o) in obstacles.iter().enumerate() {
                if foot_collides(
                    f.pose,
                    robot.foot_length,
                    robot.foot_width,
                    o,
                    CollisionModel::Exact,
                ) {
                    problems.push(format!(
                        "footstep {i} ({}) collides with obstacle {k}",
                        f.foot
                    ));
                }
            }
            let prev = footsteps[i - 1];
            if prev.foot == f.foot {
                problems.push(format!(
                    "footstep {i}: the same foot ({}) twice in a row",
                    f.foot
                ));
                continue;
            }
            let d = sim::displacement_between(robot, prev.pose, prev.foot, f.pose);
            let c = sim::mirror(prev.foot, d);
            if !geometry.contains(c, 1e-9) {
                problems.push(format!(
                    "footstep {i}: displacement ({:.4}, {:.4}, {:.4}) is outside the feasible set (gauge {:.4})",
                    d[0],
                    d[1],
                    d[2],
                    geometry.gauge(c)
                ));
            }
            if geometry.self_collides(c) {
                problems.push(format!(
                    "footstep {i} ({}) overlaps the support foot (self-collision)",
                    f.foot
                ));
            }
        }
    }
    problems
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Model;

    /// An invalid robot cannot judge a plan: one problem naming its field, not an answer.
    #[test]
    fn check_plan_refuses_an_invalid_robot() {
        let r = RobotConfig {
            foot_width: -1.0,
            ..RobotConfig::default()
        };
        let f = [
            Footstep {
                foot: Foot::Left,
                pose: Pose2::new(0.0, 0.0, 0.0),
            },
            Footstep {
                foot: Foot::Right,
                pose: Pose2::new(0.0, -0.15, 0.0),
            },
        ];
        let p = check_plan(&r, &f, &[Circle::new(0.0, -0.15, 0.1)]);
        assert_eq!(p.len(), 1, "{p:?}");
        assert!(p[0].contains("robot.foot_width"), "{p:?}");
        let wall = ConvexPolygon::from_box(-0.1, -0.3, 0.1, 0.0).unwrap();
        let p = check_footsteps(&r, &f, &[], std::slice::from_ref(&wall));
        assert_eq!(p.len(), 1, "{p:?}");
        assert!(check_plan(&RobotConfig::default(), &f, &[]).is_empty());
    }

    /// The pruned `nearest` picks the circle a plain `min_by` over every distance picks,
    /// ties (copies of one circle, concentric ones) and overlapped feet included.
    #[test]
    fn nearest_is_the_plain_minimum() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(3);
        let plain = |pose: Pose2, obs: &[Circle]| -> Option<usize> {
            (0..obs.len()).min_by(|&a, &b| {
                let da = (obs[a].center - pose.position()).norm() - obs[a].radius;
                let db = (obs[b].center - pose.position()).norm() - obs[b].radius;
                da.total_cmp(&db)
            })
        };
        for n in [0usize, 1, 2, 5, 40, 400] {
            for _ in 0..200 {
                let mut obs: Vec<Circle> = (0..n)
                    .map(|_| {
                        Circle::new(
                            rng.random_range(-1.0..1.0),
                            rng.random_range(-1.0..1.0),
                            rng.random_range(0.0..0.5),
                        )
                    })
                    .collect();
                if n > 2 {
                    obs[n - 1] = obs[0];
                    obs[n - 2] = Circle::new(obs[1].center.x, obs[1].center.y, 0.5 * obs[1].radius);
                }
                let pose = Pose2::new(
                    rng.random_range(-1.2..1.2),
                    rng.random_range(-1.2..1.2),
                    0.0,
                );
                let got = nearest(pose, &obs)
                    .map(|c| obs.iter().position(|o| std::ptr::eq(o, c)).unwrap());
                assert_eq!(got, plain(pose, &obs), "n {n} pose {pose:?}");
            }
        }
    }

    #[test]
    fn a_model_folder_plans_with_its_assistant() {
        let dir = std::path::Path::new("models/nao-like");
        let p = Planner::load(dir).unwrap();
        let a = p.assistant.as_ref().expect("models/nao-like/assistant");
        assert_eq!(a.view_obstacles(), 3);
        assert_eq!(a.robot(), p.robot());
        // A folder without one plans alone.
        assert!(Planner::load(std::path::Path::new("models/clutter"))
            .unwrap()
            .assistant
            .is_none());
        // An assistant for another robot is an error naming it, not ignored.
        let tmp = crate::testutil::temp_dir("assistant");
        Model::embedded().unwrap().save(&tmp).unwrap();
        Model::load(dir)
            .unwrap()
            .save(&tmp.join("assistant"))
            .unwrap();
        let e = Planner::load(&tmp).unwrap_err().to_string();
        assert!(
            e.contains("assistant") && e.contains("another robot"),
            "{e}"
        );
        // So is a corrupt one.
        std::fs::write(tmp.join("assistant/model.json"), "{").unwrap();
        let e = Planner::load(&tmp).unwrap_err().to_string();
        assert!(e.contains("assistant"), "{e}");
        std::fs::remove_dir_all(&tmp).unwrap();
    }

    /// A plan serializes in the CLI's shape and reads back from it, extra keys and all;
    /// a plan whose parts disagree is refused.
    #[test]
    fn a_plan_reads_back_from_the_cli_json() {
        let mut p = Planner::embedded().unwrap();
        let mut s = Scene::new(
            (Foot::Left, Pose2::new(-0.8, 0.1, 0.0)),
            (Foot::Right, Pose2::new(0.3, 0.0, 0.2)),
        );
        s.circles.push(Circle::new(-0.2, 0.0, 0.12));
        let opts = AnytimeOptions {
            budget: Budget::Rounds(1),
            ..AnytimeOptions::default()
        };
        let plan = p.plan_anytime(&s, &opts).unwrap().plan;
        assert!(plan.valid && plan.steps > 3);
        let mut v = serde_json::to_value(&plan).unwrap();
        let pose = &v["footsteps"][0]["pose"];
        assert_eq!(pose, &serde_json::json!([-0.8, 0.1, 0.0]), "{v}");
        assert_eq!(v["footsteps"][0]["foot"], "left");
        v["forecast_steps"] = 12.5.into();
        v["source"] = "guided-rollout".into();
        let back: Plan = serde_json::from_value(v.clone()).unwrap();
        assert_eq!(back, plan);
        let mut wrong = v.clone();
        wrong["steps"] = (plan.steps + 1).into();
        let e = serde_json::from_value::<Plan>(wrong)
            .unwrap_err()
            .to_string();
        assert!(e.contains(&format!("`steps` is {}", plan.steps + 1)), "{e}");
        let mut wrong = v.clone();
        wrong["problems"] = serde_json::json!(["footstep 3 collides"]);
        assert!(serde_json::from_value::<Plan>(wrong).is_err());
        let mut wrong = v.clone();
        wrong["footsteps"][1]["pose"] = serde_json::json!([0.1, 0.2]);
        let e = serde_json::from_value::<Plan>(wrong)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("expected an array of 3 numbers (x, y, theta), got 2"),
            "{e}"
        );
        let mut wrong = v;
        wrong["footsteps"] = serde_json::json!([]);
        assert!(serde_json::from_value::<Plan>(wrong).is_err());
    }

    /// A horizon past the step cap (a C caller's `SIZE_MAX` for "no limit") is an error,
    /// not an empty plan: `h + 1` once wrapped to 0 and cut the plan to nothing.
    #[test]
    fn a_horizon_must_be_within_the_step_cap() {
        let mut p = Planner::new(&Model::embedded().unwrap());
        let mut req = PlanRequest::new(
            (Foot::Left, Pose2::new(0.0, 0.0, 0.0)),
            (Foot::Right, Pose2::new(1.0, 0.0, 0.0)),
        );
        for (rollouts, h) in [(1, usize::MAX), (16, usize::MAX), (1, 201), (16, 0)] {
            req.rollouts = rollouts;
            req.horizon = Some(h);
            let e = p.plan(&req).unwrap_err().to_string();
            assert!(e.contains("horizon must be in 1..=max_steps (200)"), "{e}");
        }
        req.horizon = Some(200);
        let plan = p.plan(&req).unwrap();
        assert!(plan.valid && plan.reached, "{plan:?}");
    }

    #[test]
    fn more_rollouts_never_plan_longer() {
        let mut p = Planner::new(&Model::embedded().unwrap());
        for (i, (sx, sy, st)) in [(-1.5, 0.7, 2.0), (1.2, -1.0, 0.3), (0.4, 1.6, -2.5)]
            .into_iter()
            .enumerate()
        {
            let mut req = PlanRequest::new(
                (Foot::Left, Pose2::new(sx, sy, st)),
                (Foot::Right, Pose2::new(0.0, 0.0, 0.0)),
            );
            req.obstacles.push(Circle::new(0.3, 0.0, 0.1));
            let one = p.plan(&req).unwrap();
            req.rollouts = 16;
            req.seed = i as u64;
            let many = p.plan(&req).unwrap();
            assert!(many.valid, "{:?}", many.problems);
            if one.valid {
                assert!(many.steps <= one.steps, "{} > {}", many.steps, one.steps);
            }
            // Deterministic for a seed.
            assert_eq!(p.plan(&req).unwrap(), many);
            // A horizon cuts the best plan.
            req.horizon = Some(5);
            let h = p.plan(&req).unwrap();
            assert_eq!(h.footsteps[..], many.footsteps[..6]);
        }
    }

    /// The guard replaces a colliding step by a clear, feasible one, and leaves plans
    /// whose steps are all clear untouched.
    #[test]
    fn collision_guard_replaces_only_colliding_steps() {
        let mut p = Planner::new(&Model::embedded().unwrap());
        let start = (Foot::Right, Pose2::new(0.0, 0.0, 0.0));
        let target = (Foot::Left, Pose2::new(1.5, 0.3, 0.2));
        let obs = p.observe(start, target, &[]);
        let a = p.act(&obs);
        let step = p.place(start, a);
        // A small obstacle under the toe of the actor's footstep.
        let (sn, cs) = step.pose.theta.sin_cos();
        let wall = [Circle::new(
            step.pose.x + 0.06 * cs,
            step.pose.y + 0.06 * sn,
            0.02,
        )];
        assert!(collides_any(&p.robot, step.pose, &wall));
        let g = p
            .guarded_step(start, &obs, a, &wall, &[])
            .expect("a clear candidate");
        assert!(!collides_any(&p.robot, g.pose, &wall));
        let plan = [
            Footstep {
                foot: start.0,
                pose: start.1,
            },
            g,
        ];
        assert!(check_plan(&p.robot, &plan, &wall).is_empty());

        for i in 0..30u64 {
            let y = -1.5 + 0.1 * i as Real;
            let mut req = PlanRequest::new(
                (Foot::Left, Pose2::new(-1.4, y, 0.1 * i as Real)),
                (Foot::Right, Pose2::new(0.0, 0.0, 0.0)),
            );
            req.obstacles = vec![Circle::new(0.3, 0.0, 0.25), Circle::new(-0.7, 0.4, 0.15)];
            req.guard = false;
            let plain = p.plan(&req).unwrap();
            req.guard = true;
            let guarded = p.plan(&req).unwrap();
            if !plain.problems.iter().any(|m| m.contains("collides")) {
                assert_eq!(plain, guarded, "episode {i}");
            }
        }

        // An actor that never moves (zero weights: tanh(0) = 0) puts its next foot on the
        // neutral pose, which this obstacle cuts: the guard steps aside.
        let mut m = Model::embedded().unwrap();
        m.actor.params_mut().fill(0.0);
        let mut still = Planner::new(&m);
        let mut req = PlanRequest::new(
            (Foot::Right, Pose2::new(0.0, 0.0, 0.0)),
            (Foot::Left, Pose2::new(1.0, 0.15, 0.0)),
        );
        req.obstacles = vec![Circle::new(0.0, 0.24, 0.06)];
        req.horizon = Some(1);
        req.guard = false;
        let plain = still.plan(&req).unwrap();
        assert_eq!(plain.footsteps[1].pose, Pose2::new(0.0, 0.15, 0.0));
        assert!(plain
            .problems
            .iter()
            .any(|m| m.contains("footstep 1 (left) collides")));
        req.guard = true;
        let guarded = still.plan(&req).unwrap();
        assert!(guarded.valid, "{:?}", guarded.problems);
        assert_ne!(guarded.footsteps[1].pose, plain.footsteps[1].pose);
    }

    #[test]
    fn check_plan_catches_bad_steps() {
        let r = RobotConfig::default();
        let s = Footstep {
            foot: Foot::Right,
            pose: Pose2::new(0.0, 0.0, 0.0),
        };
        let ok = Footstep {
            foot: Foot::Left,
            pose: Pose2::new(0.05, 0.15, 0.0),
        };
        assert!(check_plan(&r, &[s, ok], &[]).is_empty());
        let far = Footstep {
            foot: Foot::Left,
            pose: Pose2::new(0.2, 0.15, 0.0),
        };
        assert!(check_plan(&r, &[s, far], &[])[0].contains("feasible"));
        let same = Footstep {
            foot: Foot::Right,
            pose: Pose2::new(0.05, 0.0, 0.0),
        };
        assert!(check_plan(&r, &[s, same], &[])[0].contains("same foot"));
        let o = Circle::new(0.05, 0.2, 0.05);
        assert!(check_plan(&r, &[s, ok], &[o])[0].contains("collides"));
    }

    /// An actor that always steps 2 cm inward (onto the support foot of the NAO-like
    /// robot): the planner moves each such step off the support foot exactly as the
    /// environment does, with or without the guard, and every plan it returns is clear of
    /// the support feet; check_plan reports a self-colliding step.
    #[test]
    fn planner_never_lands_on_the_support_foot() {
        let robot = RobotConfig::from_toml_file(std::path::Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/configs/robots/nao-like.toml"
        )))
        .unwrap();
        let scale = robot.action_box().1;
        let want = [0.03, -0.02, 0.0];
        let mut m = Model::embedded().unwrap();
        let params = m.actor.params_mut();
        params.fill(0.0);
        let n = params.len();
        for k in 0..3 {
            params[n - 3 + k] = ((want[k] / scale[k]) as f32).atanh();
        }
        m.meta.robot = robot.clone();
        m.meta.action_scale = scale;
        let mut p = Planner::new(&m);
        let start = (Foot::Right, Pose2::new(0.0, 0.0, 0.0));
        let target = (Foot::Left, Pose2::new(1.0, 0.1, 0.0));
        let a = p.act(&p.observe(start, target, &[]));
        for k in 0..3 {
            assert!((a[k] - want[k]).abs() < 1e-6, "{a:?}");
        }
        // The clipped action lands on the support foot; the planner's step is moved off it
        // as the environment moves it.
        let g = p.clip.geometry().clone();
        let raw = g.clip(a);
        assert!(g.self_collides(raw));
        let (sn, cs) = start.1.theta.sin_cos();
        let bad = Footstep {
            foot: start.0.other(),
            pose: sim::place_foot(&robot, start.1, sn, cs, start.0, raw),
        };
        assert!(p.lands_on_support(start, bad.pose));
        let moved = p.place(start, a);
        assert!(!p.lands_on_support(start, moved.pose));
        assert_eq!(moved.pose, {
            use rand::SeedableRng;
            let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(0);
            let mut cfg = crate::env::EnvConfig::preset("any").unwrap();
            cfg.robot = robot.clone();
            let mut env = crate::env::FootstepEnv::new(cfg, &mut rng).unwrap();
            env.set_state(start.1, start.0, target.1, target.0);
            env.step(a).info.support_pose
        });
        let plan = [
            Footstep {
                foot: start.0,
                pose: start.1,
            },
            bad,
        ];
        assert!(check_plan(&robot, &plan, &[])
            .iter()
            .any(|m| m.contains("self-collision")));
        for guard in [false, true] {
            let mut req = PlanRequest::new(start, target);
            req.horizon = Some(12);
            req.guard = guard;
            let plan = p.plan(&req).unwrap();
            assert_eq!(plan.steps, 12);
            assert!(plan.problems.is_empty(), "{:?}", plan.problems);
            assert!(!crate::eval::plan_self_collides(&robot, &plan.footsteps));
        }
    }
}
