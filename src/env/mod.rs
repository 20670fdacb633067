//! The footstep-planning MDP (Sec. IV) with Gymnasium semantics, reproducing the authors'
//! environment (`footstepnet_envs`) transition for transition.
//!
//! * [`EnvConfig`] describes a scene distribution: robot, target foot and pose, obstacle,
//!   reward, collision model, time limit. The reference's 15 registered variants are named
//!   presets ([`EnvConfig::preset`]); everything else is free configuration.
//! * [`FootstepEnv`] is one environment, built already reset. [`FootstepEnv::step`] never
//!   truncates; [`TimeLimit`] does (as Gymnasium's wrapper).
//! * [`VecEnv`] steps N environments at once with auto-reset (what training uses).
//!
//! # Example
//! ```
//! use footstepnet::env::{EnvConfig, FootstepEnv};
//! use rand::SeedableRng;
//! let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(7);
//! let mut env = FootstepEnv::new(EnvConfig::preset("any").unwrap(), &mut rng).unwrap();
//! let step = env.step([0.08, 0.0, 0.0]);
//! assert!(step.reward < -1.0); // one step, plus shaping
//! assert!(!step.terminated);
//! ```

pub mod obs;
pub mod sim;
pub mod space;
mod vec;

pub use obs::{Obs, ACTION_DIM, OBS_DIM};
pub use vec::{VecEnv, VecEnvState, VecStep};

use crate::error::{check_finite, check_non_negative, check_positive, Error, Result};
use crate::geom::{foot_collides, Circle, CollisionModel, Foot, Pose2, Real};
use crate::robot::RobotConfig;
use rand::Rng;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Which foot must end on the target.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TargetFoot {
    /// Always the left foot.
    Left,
    /// Always the right foot.
    Right,
    /// Left or right with probability ½ each, drawn at reset.
    Any,
}

/// Where the target foot is.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum TargetPose {
    /// A fixed world pose (the reference's plain and withball variants: the origin).
    Fixed {
        /// x, m.
        x: Real,
        /// y, m.
        y: Real,
        /// Heading, rad.
        theta: Real,
    },
    /// Uniform over the area `[-a, a]² × [-π, π)` (the multigoal variants).
    Uniform,
}

/// Where the obstacle's centre is drawn at reset.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ObstaclePlacement {
    /// A fixed world position (the reference: `(0.3, 0)`).
    World {
        /// x, m.
        x: Real,
        /// y, m.
        y: Real,
    },
    /// Uniform in a world rectangle.
    Uniform {
        /// x range, m.
        x: [Real; 2],
        /// y range, m.
        y: [Real; 2],
    },
    /// A fixed position in the target foot's frame (e.g. `(0.3, 0)`: a ball to face).
    TargetRelative {
        /// x in the target frame, m.
        x: Real,
        /// y in the target frame, m.
        y: Real,
    },
    /// On the start–target segment at a uniform fraction in `t`, shifted sideways by a
    /// uniform offset in `±lateral` (an obstacle to walk around).
    Between {
        /// Fraction range along the segment, in `[0, 1]`.
        t: [Real; 2],
        /// Largest sideways offset, m.
        lateral: Real,
    },
    /// At a uniform distance in `distance` from the start foot's centre, in a uniform
    /// direction. Such an obstacle may overlap the start foot, and is kept even when
    /// [`ObstacleConfig::keep_feet_clear`] is on (the target is still kept clear): it
    /// teaches a policy to step out of an obstacle it starts in, which the reference scenes
    /// require (2.5 % of `any-withball` episodes with a 0.25 m ball start inside it).
    AroundStart {
        /// Distance range of the centre from the start foot, m.
        distance: [Real; 2],
    },
}

/// One weighted choice of [`ObstaclePlacement`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WeightedPlacement {
    /// Relative probability (> 0).
    pub weight: Real,
    /// The placement.
    pub placement: ObstaclePlacement,
}

/// The circular obstacle of a scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleConfig {
    /// Radius range `[lo, hi]`, m, drawn uniformly at reset (`lo == hi`: fixed).
    pub radius: [Real; 2],
    /// Centre placements, one drawn per reset by weight.
    pub placements: Vec<WeightedPlacement>,
    /// Redraw the obstacle (up to 64 times) while it overlaps the start foot or blocks the
    /// target (overlaps the target foot shrunk by half the distance tolerance on each side;
    /// exact test). Off in the reference presets, on in the `general` training scene.
    #[serde(default)]
    pub keep_feet_clear: bool,
    /// How many circles a scene holds, `[lo, hi]`, drawn uniformly at reset (default
    /// `[1, 1]`: the paper's one obstacle). Each is drawn independently as above (radius,
    /// placement, feet kept clear); the reset options' radius and position apply to the
    /// first only. The observation's obstacle is then the nearest one (see
    /// [`obs`]), and every circle counts for collisions and the reward.
    #[serde(default = "one_obstacle", skip_serializing_if = "is_one_obstacle")]
    pub count: [u32; 2],
}

fn one_obstacle() -> [u32; 2] {
    [1, 1]
}

#[allow(clippy::trivially_copy_pass_by_ref)] // serde's skip_serializing_if signature
fn is_one_obstacle(c: &[u32; 2]) -> bool {
    *c == [1, 1]
}

impl ObstacleConfig {
    /// The reference's obstacle: centre fixed at world `(0.3, 0)`, radius `[lo, hi]`.
    #[must_use]
    pub fn reference(lo: Real, hi: Real) -> Self {
        Self {
            radius: [lo, hi],
            placements: vec![WeightedPlacement {
                weight: 1.0,
                placement: ObstaclePlacement::World { x: 0.3, y: 0.0 },
            }],
            keep_feet_clear: false,
            count: one_obstacle(),
        }
    }
}

/// The reward of Sec. IV-3: `R = −1 − w1·δp − w2·δθ − w3·1[collision]`, 0 on reaching.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RewardConfig {
    /// Cost of a step (1).
    pub step_penalty: Real,
    /// Cost of a step whose foot collides, replacing `step_penalty` (10, i.e. w3 = 9).
    pub collision_penalty: Real,
    /// Whether the shaping terms are applied (all registered variants: yes).
    pub shaping: bool,
    /// w1, per metre of distance to the target (0.1).
    pub distance_weight: Real,
    /// w2, per radian of heading error (0.05: the reference's 0.1 · error / 2).
    pub angle_weight: Real,
    /// Safety margin, m (0: the reference). A step whose foot comes within this distance
    /// of an obstacle (overlaps the circle grown by it) pays `collision_penalty`, which
    /// teaches a policy to keep clear by that much; `StepInfo::collision` still reports
    /// only real overlaps, so evaluation is unchanged.
    pub collision_margin: Real,
    /// Charge `collision_penalty` on the step that reaches the target when its foot
    /// collides (or comes within `collision_margin`), instead of the reference's reward 0
    /// (`false`). The episode still ends there. Without it, reaching the target with the
    /// toe in the ball in front of it (situation FO) is free, and a policy learns to do
    /// exactly that.
    pub penalize_reaching_collision: bool,
}

impl Default for RewardConfig {
    fn default() -> Self {
        Self {
            step_penalty: 1.0,
            collision_penalty: 10.0,
            shaping: true,
            distance_weight: 0.1,
            angle_weight: 0.05,
            collision_margin: 0.0,
            penalize_reaching_collision: false,
        }
    }
}

/// A scene distribution and the MDP's parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvConfig {
    /// The robot.
    #[serde(default)]
    pub robot: RobotConfig,
    /// Which foot must end on the target.
    pub target_foot: TargetFoot,
    /// The target distribution.
    pub target: TargetPose,
    /// Start poses (and uniform targets) are drawn in `[-a, a]²`, m (the paper's 4 × 4 m
    /// area: 2).
    #[serde(default = "default_area")]
    pub area_half_size: Real,
    /// The obstacle, if any.
    #[serde(default)]
    pub obstacle: Option<ObstacleConfig>,
    /// The reward.
    #[serde(default)]
    pub reward: RewardConfig,
    /// Foot–obstacle test.
    #[serde(default)]
    pub collision: CollisionModel,
    /// TimeLimit truncation, steps (`None`: never truncate).
    #[serde(default)]
    pub max_episode_steps: Option<u32>,
}

fn default_area() -> Real {
    2.0
}

/// Names of the reference's 15 variants (without `footsteps-planning-` and `-v0`) and of
/// our own scenes.
pub const PRESETS: [&str; 16] = [
    "right",
    "left",
    "any",
    "right-withball",
    "left-withball",
    "any-withball",
    "right-multigoal",
    "left-multigoal",
    "any-multigoal",
    "right-withball-multigoal",
    "left-withball-multigoal",
    "any-withball-multigoal",
    "right-obstacle-multigoal",
    "left-obstacle-multigoal",
    "any-obstacle-multigoal",
    "general",
];

impl EnvConfig {
    /// Puts `robot` in this scene. The presets' time limits count Sigmaban's steps; for
    /// a robot whose longest forward step is shorter, the limit grows in proportion
    /// (`ceil(limit · old / new)`; never shrinks), so that the same targets stay
    /// reachable in time. Sigmaban's scenes are unchanged.
    pub fn set_robot(&mut self, robot: RobotConfig) {
        let forward = |r: &RobotConfig| r.step_geometry().bounds().1[0];
        let ratio = forward(&self.robot) / forward(&robot);
        if let Some(limit) = self.max_episode_steps.as_mut() {
            if ratio > 1.0 && ratio.is_finite() {
                *limit = (Real::from(*limit) * ratio - 1e-9).ceil() as u32;
            }
        }
        self.robot = robot;
    }

    /// A named preset: one of [`PRESETS`]. The 15 reference variants use the `corners`
    /// collision model only if asked (the default is `exact`; set
    /// [`EnvConfig::collision`] for parity). `general` is the default model's training
    /// scene: any foot, random target, and an obstacle of radius uniform in [0, 0.25] m
    /// placed a third of the time in front of the target (situation FO), a third between
    /// start and target (AO), a third anywhere in the area, never on the start or target
    /// foot; 90-step limit.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for an unknown name, listing the known ones.
    pub fn preset(name: &str) -> Result<Self> {
        let name = name
            .trim()
            .trim_start_matches("footsteps-planning-")
            .trim_end_matches("-v0");
        if name == "general" {
            return Ok(Self::general());
        }
        let (foot, scene) = name.split_once('-').map_or((name, ""), |(f, s)| (f, s));
        let target_foot = match foot {
            "right" => TargetFoot::Right,
            "left" => TargetFoot::Left,
            "any" => TargetFoot::Any,
            _ => return Err(unknown_preset(name)),
        };
        let origin = TargetPose::Fixed {
            x: 0.0,
            y: 0.0,
            theta: 0.0,
        };
        let (target, obstacle, limit) = match scene {
            "" => (origin, None, 50),
            "withball" => (origin, Some(ObstacleConfig::reference(0.15, 0.15)), 90),
            "multigoal" => (TargetPose::Uniform, None, 70),
            "withball-multigoal" => (
                TargetPose::Uniform,
                Some(ObstacleConfig::reference(0.15, 0.15)),
                90,
            ),
            "obstacle-multigoal" => (
                TargetPose::Uniform,
                Some(ObstacleConfig::reference(0.0, 0.25)),
                90,
            ),
            _ => return Err(unknown_preset(name)),
        };
        Ok(Self {
            robot: RobotConfig::default(),
            target_foot,
            target,
            area_half_size: 2.0,
            obstacle,
            reward: RewardConfig::default(),
            collision: CollisionModel::Exact,
            max_episode_steps: Some(limit),
        })
    }

    fn general() -> Self {
        let p = |weight, placement| WeightedPlacement { weight, placement };
        Self {
            robot: RobotConfig::default(),
            target_foot: TargetFoot::Any,
            target: TargetPose::Uniform,
            area_half_size: 2.0,
            obstacle: Some(ObstacleConfig {
                radius: [0.0, 0.25],
                placements: vec![
                    p(1.0, ObstaclePlacement::TargetRelative { x: 0.3, y: 0.0 }),
                    p(
                        1.0,
                        ObstaclePlacement::Between {
                            t: [0.15, 0.85],
                            lateral: 0.3,
                        },
                    ),
                    p(
                        1.0,
                        ObstaclePlacement::Uniform {
                            x: [-2.0, 2.0],
                            y: [-2.0, 2.0],
                        },
                    ),
                ],
                keep_feet_clear: true,
                count: one_obstacle(),
            }),
            reward: RewardConfig::default(),
            collision: CollisionModel::Exact,
            max_episode_steps: Some(90),
        }
    }

    /// Checks every field, naming the first bad one.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`].
    pub fn validate(&self) -> Result<()> {
        self.robot.validate()?;
        check_positive("area_half_size", self.area_half_size)?;
        check_scene_size(
            self.area_half_size,
            self.obstacle.as_ref().map(|o| o.radius[1]),
        )?;
        if let TargetPose::Fixed { x, y, theta } = self.target {
            check_finite("target.x", x)?;
            check_finite("target.y", y)?;
            check_finite("target.theta", theta)?;
        }
        if let Some(o) = &self.obstacle {
            check_non_negative("obstacle.radius[0]", o.radius[0])?;
            check_non_negative("obstacle.radius[1]", o.radius[1])?;
            if o.radius[0] > o.radius[1] {
                return Err(Error::config("obstacle.radius", "needs lo <= hi"));
            }
            if o.placements.is_empty() {
                return Err(Error::config("obstacle.placements", "must not be empty"));
            }
            if o.count[0] == 0 || o.count[0] > o.count[1] || o.count[1] > 64 {
                return Err(Error::config(
                    "obstacle.count",
                    format!("needs 1 <= lo <= hi <= 64, got {:?}", o.count),
                ));
            }
            for (i, wp) in o.placements.iter().enumerate() {
                let f = |n: &str| format!("obstacle.placements[{i}].{n}");
                check_positive(&f("weight"), wp.weight)?;
                match wp.placement {
                    ObstaclePlacement::World { x, y }
                    | ObstaclePlacement::TargetRelative { x, y } => {
                        check_finite(&f("x"), x)?;
                        check_finite(&f("y"), y)?;
                    }
                    ObstaclePlacement::Uniform { x, y } => {
                        for (n, r) in [("x", x), ("y", y)] {
                            check_finite(&f(n), r[0])?;
                            check_finite(&f(n), r[1])?;
                            if r[0] > r[1] {
                                return Err(Error::config(f(n), "needs lo <= hi"));
                            }
                        }
                    }
                    ObstaclePlacement::AroundStart { distance: d } => {
                        check_non_negative(&f("distance[0]"), d[0])?;
                        check_non_negative(&f("distance[1]"), d[1])?;
                        if d[0] > d[1] {
                            return Err(Error::config(f("distance"), "needs lo <= hi"));
                        }
                    }
                    ObstaclePlacement::Between { t, lateral } => {
                        check_non_negative(&f("lateral"), lateral)?;
                        if !(0.0..=1.0).contains(&t[0])
                            || !(0.0..=1.0).contains(&t[1])
                            || t[0] > t[1]
                        {
                            return Err(Error::config(f("t"), "needs 0 <= lo <= hi <= 1"));
                        }
                    }
                }
            }
        }
        let r = &self.reward;
        check_non_negative("reward.step_penalty", r.step_penalty)?;
        check_non_negative("reward.collision_penalty", r.collision_penalty)?;
        check_non_negative("reward.distance_weight", r.distance_weight)?;
        check_non_negative("reward.angle_weight", r.angle_weight)?;
        check_non_negative("reward.collision_margin", r.collision_margin)?;
        if self.max_episode_steps == Some(0) {
            return Err(Error::config("max_episode_steps", "must be >= 1"));
        }
        Ok(())
    }
}

fn unknown_preset(name: &str) -> Error {
    Error::InvalidInput(format!(
        "unknown preset {name:?}; known presets: {}",
        PRESETS.join(", ")
    ))
}

/// Reset options, as the reference's `reset(options=...)`; a `None` means "the scene's
/// distribution". Poses are `[x, y, θ]` (m, m, rad).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ResetOptions {
    /// Start support foot pose.
    #[serde(default)]
    pub start_foot_pose: Option<[Real; 3]>,
    /// Start support foot.
    #[serde(default)]
    pub start_support_foot: Option<Foot>,
    /// Target foot pose.
    #[serde(default)]
    pub target_foot_pose: Option<[Real; 3]>,
    /// Which foot must end on the target.
    #[serde(default)]
    pub target_support_foot: Option<Foot>,
    /// Obstacle radius (scenes with an obstacle only).
    #[serde(default)]
    pub obstacle_radius: Option<Real>,
    /// Obstacle centre `[x, y]` in the world (scenes with an obstacle only; an extension
    /// of the reference, which fixes it at (0.3, 0)).
    #[serde(default)]
    pub obstacle_position: Option<[Real; 2]>,
}

impl ResetOptions {
    /// Checks numbers are finite and the radius non-negative.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming the bad option.
    pub fn validate(&self) -> Result<()> {
        for (name, v) in [
            ("start_foot_pose", self.start_foot_pose),
            ("target_foot_pose", self.target_foot_pose),
        ] {
            if let Some(p) = v {
                if p.iter().any(|x| !x.is_finite()) {
                    return Err(Error::InvalidInput(format!(
                        "{name} must be finite, got {p:?}"
                    )));
                }
            }
        }
        if let Some(r) = self.obstacle_radius {
            if !r.is_finite() || r < 0.0 {
                return Err(Error::InvalidInput(format!(
                    "obstacle_radius must be finite and >= 0, got {r}"
                )));
            }
        }
        if let Some(p) = self.obstacle_position {
            if p.iter().any(|x| !x.is_finite()) {
                return Err(Error::InvalidInput(format!(
                    "obstacle_position must be finite, got {p:?}"
                )));
            }
        }
        crate::geom::check_reset_ranges(
            self.start_foot_pose,
            self.target_foot_pose,
            self.obstacle_radius,
            self.obstacle_position,
        )
    }
}

/// Extra information of a transition.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StepInfo {
    /// Did the new support foot hit the obstacle?
    pub collision: bool,
    /// Would the clipped action have put the swing foot on the support foot
    /// ([`crate::stepset::StepGeometry::self_collides`])? The step taken was then moved
    /// off it ([`crate::stepset::StepGeometry::clip_feasible`]); no penalty. Never for
    /// Sigmaban's default set.
    pub self_collision: bool,
    /// The support foot after the step.
    pub support_foot: Foot,
    /// Its world pose.
    pub support_pose: Pose2,
}

/// The result of [`FootstepEnv::step`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// The next observation.
    pub obs: Obs,
    /// The reward.
    pub reward: Real,
    /// The MDP ended (target reached).
    pub terminated: bool,
    /// A time limit cut the episode (only set by [`TimeLimit`]).
    pub truncated: bool,
    /// Collision, support foot and pose.
    pub info: StepInfo,
}

/// One footstep-planning environment. Built already reset.
#[derive(Debug, Clone)]
pub struct FootstepEnv {
    config: EnvConfig,
    support: Pose2,
    sin: Real,
    cos: Real,
    support_foot: Foot,
    target: Pose2,
    target_sin: Real,
    target_cos: Real,
    target_foot: Foot,
    obstacle: Option<Circle>,
    /// The scene's further circles ([`ObstacleConfig::count`] > 1; empty otherwise).
    others: Vec<Circle>,
    angle_tol: Real,
    clip: sim::StepClip,
}

impl FootstepEnv {
    /// Validates `config` and builds a reset environment.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] naming the bad field.
    pub fn new(config: EnvConfig, rng: &mut impl Rng) -> Result<Self> {
        config.validate()?;
        let angle_tol = config.robot.angle_tolerance();
        let clip = sim::StepClip::new(&config.robot);
        let mut env = Self {
            clip,
            config,
            support: Pose2::default(),
            sin: 0.0,
            cos: 1.0,
            support_foot: Foot::Right,
            target: Pose2::default(),
            target_sin: 0.0,
            target_cos: 1.0,
            target_foot: Foot::Right,
            obstacle: None,
            others: Vec::new(),
            angle_tol,
        };
        env.reset(rng);
        Ok(env)
    }

    /// The configuration.
    #[must_use]
    pub fn config(&self) -> &EnvConfig {
        &self.config
    }

    /// Resets from the scene distribution and returns the first observation.
    pub fn reset(&mut self, rng: &mut impl Rng) -> Obs {
        // Default options never fail validation.
        self.reset_with(rng, &ResetOptions::default())
            .unwrap_or_else(|_| unreachable!("default reset options are valid"))
    }

    /// Resets with the reference's options (each `None` drawn from the scene).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for a non-finite pose, a negative radius, or obstacle
    /// options on a scene without obstacle.
    pub fn reset_with(&mut self, rng: &mut impl Rng, opts: &ResetOptions) -> Result<Obs> {
        opts.validate()?;
        if self.config.obstacle.is_none()
            && (opts.obstacle_radius.is_some() || opts.obstacle_position.is_some())
        {
            return Err(Error::InvalidInput(
                "obstacle_radius/obstacle_position given, but this scene has no obstacle".into(),
            ));
        }
        let a = self.config.area_half_size;
        let start = match opts.start_foot_pose {
            Some(p) => Pose2::new(p[0], p[1], p[2]),
            None => uniform_pose(rng, a),
        };
        let start_foot = match opts.start_support_foot {
            Some(f) => f,
            None => random_foot(rng),
        };
        let target_foot = match (opts.target_support_foot, self.config.target_foot) {
            (Some(f), _) => f,
            (None, TargetFoot::Left) => Foot::Left,
            (None, TargetFoot::Right) => Foot::Right,
            (None, TargetFoot::Any) => random_foot(rng),
        };
        let target = match (opts.target_foot_pose, self.config.target) {
            (Some(p), _) => Pose2::new(p[0], p[1], p[2]),
            (None, TargetPose::Fixed { x, y, theta }) => Pose2::new(x, y, theta),
            (None, TargetPose::Uniform) => uniform_pose(rng, a),
        };
        self.obstacle = match &self.config.obstacle {
            None => None,
            Some(oc) => Some(draw_obstacle(
                rng,
                oc,
                opts,
                start,
                target,
                &self.config.robot,
            )),
        };
        self.others.clear();
        if let Some(oc) = self.config.obstacle.as_ref().filter(|o| o.count[1] > 1) {
            let n = rng.random_range(oc.count[0]..=oc.count[1]);
            for _ in 1..n {
                let c = draw_obstacle(
                    rng,
                    oc,
                    &ResetOptions::default(),
                    start,
                    target,
                    &self.config.robot,
                );
                self.others.push(c);
            }
        }
        self.set_state(start, start_foot, target, target_foot);
        Ok(self.observation())
    }

    /// Puts the environment in an explicit state (planner use). The obstacle is kept.
    pub fn set_state(
        &mut self,
        support: Pose2,
        support_foot: Foot,
        target: Pose2,
        target_foot: Foot,
    ) {
        self.support = support;
        (self.sin, self.cos) = support.theta.sin_cos();
        self.support_foot = support_foot;
        self.target = target;
        (self.target_sin, self.target_cos) = target.theta.sin_cos();
        self.target_foot = target_foot;
    }

    /// Replaces the obstacle (planner use); `None` removes it. Further circles are kept.
    pub fn set_obstacle(&mut self, obstacle: Option<Circle>) {
        self.obstacle = obstacle;
    }

    /// Replaces every obstacle (the first, then further ones).
    pub fn set_obstacles(&mut self, obstacles: &[Circle]) {
        self.obstacle = obstacles.first().copied();
        self.others = obstacles.iter().skip(1).copied().collect();
    }

    /// Every circle of the episode (the first obstacle, then the further ones).
    #[must_use]
    pub fn obstacles(&self) -> Vec<Circle> {
        self.all_obstacles().copied().collect()
    }

    fn all_obstacles(&self) -> impl Iterator<Item = &Circle> {
        self.obstacle.iter().chain(&self.others)
    }

    /// Does the support foot meet an obstacle grown by `margin`? (The first obstacle,
    /// then the further ones: a plain loop, which the hot path inlines where the chained
    /// iterator's `any` cost 2–5 % of the environment's steps per second.)
    #[inline]
    fn support_meets_obstacle(&self, margin: Real) -> bool {
        let robot = &self.config.robot;
        let meets = |c: &Circle| {
            crate::geom::foot_collides_trig(
                self.support,
                self.sin,
                self.cos,
                robot.foot_length,
                robot.foot_width,
                &Circle::new(c.center.x, c.center.y, c.radius + margin),
                self.config.collision,
            )
        };
        if let Some(c) = &self.obstacle {
            if meets(c) {
                return true;
            }
        }
        for c in &self.others {
            if meets(c) {
                return true;
            }
        }
        false
    }

    /// The observation of a model that sees `view` obstacles ([`obs::encode_view`]): the
    /// nearest ones to the support foot. `view = 1` is [`FootstepEnv::observation`].
    #[must_use]
    pub fn wide_observation(&self, view: usize) -> obs::WideObs {
        let mut near = [Circle::new(0.0, 0.0, 0.0); obs::MAX_VIEW];
        let n = obs::nearest_k(self.support, self.all_obstacles().copied(), view, &mut near);
        obs::encode_view_with_trig(
            self.support,
            self.sin,
            self.cos,
            self.support_foot,
            (
                self.target,
                self.target_sin,
                self.target_cos,
                self.target_foot,
            ),
            &near[..n],
            view,
        )
    }

    /// The current observation (with several circles, of the nearest one).
    #[inline]
    #[must_use]
    pub fn observation(&self) -> Obs {
        if !self.others.is_empty() {
            return *self.wide_observation(1).base();
        }
        obs::encode_with_trig(
            self.support,
            self.sin,
            self.cos,
            self.support_foot,
            self.target,
            self.target_sin,
            self.target_cos,
            self.target_foot,
            self.obstacle.as_ref(),
        )
    }

    /// The support foot's world pose.
    #[must_use]
    pub fn support_pose(&self) -> Pose2 {
        self.support
    }
    /// The support foot.
    #[must_use]
    pub fn support_foot(&self) -> Foot {
        self.support_foot
    }
    /// The target pose.
    #[must_use]
    pub fn target_pose(&self) -> Pose2 {
        self.target
    }
    /// The target foot.
    #[must_use]
    pub fn target_foot(&self) -> Foot {
        self.target_foot
    }
    /// The obstacle of this episode.
    #[must_use]
    pub fn obstacle(&self) -> Option<Circle> {
        self.obstacle
    }

    /// Is the target reached in observation `o` (within the robot's tolerances, on the
    /// target foot)?
    #[inline]
    #[must_use]
    pub fn is_reached(&self, o: &Obs) -> bool {
        o[4] == 1.0
            && obs::target_distance(o) < self.config.robot.distance_tolerance
            && obs::target_angle_error(o) < self.angle_tol
    }

    /// One footstep with a raw action `(dx, dy, dθ)` (m, m, rad) in the policy's mirrored
    /// frame; it is clipped into the feasible set. Never truncates (see [`TimeLimit`]).
    /// Non-finite action components are treated as 0 — use [`FootstepEnv::try_step`] to
    /// reject them instead.
    #[inline]
    pub fn step(&mut self, action: [Real; 3]) -> Step {
        let action = action.map(|v| if v.is_finite() { v } else { 0.0 });
        let canonical = self.clip.clip_canonical(action);
        let g = self.clip.geometry();
        // A step onto the support foot is moved off it (never for Sigmaban's set).
        let (canonical, self_collision) = if g.self_collides(canonical) {
            (g.clip_feasible(canonical), true)
        } else {
            (canonical, false)
        };
        let d = sim::mirror(self.support_foot, canonical);
        let robot = &self.config.robot;
        let off = self.support_foot.sigma() * robot.feet_spacing;
        let (s, c) = (self.sin, self.cos);
        // neutral = support ∘ (0, off, 0), then the displacement d (Fig. 4).
        let nx = self.support.x - s * off;
        let ny = self.support.y + c * off;
        let theta = crate::geom::wrap_angle(self.support.theta + d[2]);
        self.support = Pose2::new(nx + c * d[0] - s * d[1], ny + s * d[0] + c * d[1], theta);
        (self.sin, self.cos) = rotate_trig(s, c, d[2], theta);
        self.support_foot = self.support_foot.other();
        let o = self.observation();
        let collision = self.support_meets_obstacle(0.0);
        let margin = self.config.reward.collision_margin;
        let penalized = collision || (margin > 0.0 && self.support_meets_obstacle(margin));
        let info = StepInfo {
            collision,
            self_collision,
            support_foot: self.support_foot,
            support_pose: self.support,
        };
        let dist = obs::target_distance(&o);
        // The reference's arccos(clip(obs[2])) is |wrap(θt − θs)|: no trigonometric call.
        let ang = crate::geom::wrap_angle(self.target.theta - theta).abs();
        let reached = o[4] == 1.0 && dist < robot.distance_tolerance && ang < self.angle_tol;
        let reward = if reached {
            if penalized && self.config.reward.penalize_reaching_collision {
                -self.config.reward.collision_penalty
            } else {
                0.0
            }
        } else {
            let r = &self.config.reward;
            let base = if penalized {
                r.collision_penalty
            } else {
                r.step_penalty
            };
            let shaping = if r.shaping {
                r.distance_weight * dist + r.angle_weight * ang
            } else {
                0.0
            };
            -base - shaping
        };
        Step {
            obs: o,
            reward,
            terminated: reached,
            truncated: false,
            info,
        }
    }

    /// [`FootstepEnv::step`], rejecting non-finite actions.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] when an action component is NaN or infinite.
    pub fn try_step(&mut self, action: [Real; 3]) -> Result<Step> {
        if action.iter().any(|v| !v.is_finite()) {
            return Err(Error::InvalidInput(format!(
                "action must be finite, got {action:?}"
            )));
        }
        Ok(self.step(action))
    }
}

/// sin and cos of `θ + dθ` from those of `θ`: a rotation by `dθ`, whose sine and cosine
/// are short Taylor series for the small `dθ` of a footstep (|dθ| ≤ 0.5 rad: error below
/// 1e-15); larger rotations fall back to `sin_cos` of the new heading.
#[inline]
fn rotate_trig(s: Real, c: Real, dtheta: Real, theta: Real) -> (Real, Real) {
    if dtheta.abs() > 0.5 {
        return theta.sin_cos();
    }
    let x2 = dtheta * dtheta;
    // sin x = x(1 − x²/6 + x⁴/120 − x⁶/5040 + x⁸/362880 − x¹⁰/39916800 + x¹²/6227020800)
    let sd = dtheta
        * (1.0
            + x2 * (-1.0 / 6.0
                + x2 * (1.0 / 120.0
                    + x2 * (-1.0 / 5040.0
                        + x2 * (1.0 / 362_880.0
                            + x2 * (-1.0 / 39_916_800.0 + x2 * (1.0 / 6_227_020_800.0)))))));
    // cos x = 1 − x²/2 + x⁴/24 − x⁶/720 + x⁸/40320 − x¹⁰/3628800 + x¹²/479001600
    let cd = 1.0
        + x2 * (-0.5
            + x2 * (1.0 / 24.0
                + x2 * (-1.0 / 720.0
                    + x2 * (1.0 / 40_320.0
                        + x2 * (-1.0 / 3_628_800.0 + x2 * (1.0 / 479_001_600.0))))));
    (s * cd + c * sd, c * cd - s * sd)
}

fn uniform_pose(rng: &mut impl Rng, a: Real) -> Pose2 {
    Pose2::new(
        rng.random_range(-a..a),
        rng.random_range(-a..a),
        rng.random_range(-PI..PI),
    )
}

fn random_foot(rng: &mut impl Rng) -> Foot {
    if rng.random::<bool>() {
        Foot::Left
    } else {
        Foot::Right
    }
}

fn draw_range(rng: &mut impl Rng, r: [Real; 2]) -> Real {
    if r[0] >= r[1] {
        r[0]
    } else {
        rng.random_range(r[0]..r[1])
    }
}

fn draw_obstacle(
    rng: &mut impl Rng,
    oc: &ObstacleConfig,
    opts: &ResetOptions,
    start: Pose2,
    target: Pose2,
    robot: &RobotConfig,
) -> Circle {
    let total: Real = oc.placements.iter().map(|p| p.weight).sum();
    let mut circle = Circle::new(0.0, 0.0, 0.0);
    for _ in 0..64 {
        let radius = opts
            .obstacle_radius
            .unwrap_or_else(|| draw_range(rng, oc.radius));
        let mut start_may_overlap = false;
        let center = if let Some(p) = opts.obstacle_position {
            crate::geom::Vec2::new(p[0], p[1])
        } else {
            let mut pick = rng.random::<Real>() * total;
            let mut chosen = oc.placements[oc.placements.len() - 1].placement;
            for wp in &oc.placements {
                if pick < wp.weight {
                    chosen = wp.placement;
                    break;
                }
                pick -= wp.weight;
            }
            start_may_overlap = matches!(chosen, ObstaclePlacement::AroundStart { .. });
            place(rng, chosen, start, target)
        };
        circle = Circle { center, radius };
        let start_overlaps = || {
            !start_may_overlap
                && foot_collides(
                    start,
                    robot.foot_length,
                    robot.foot_width,
                    &circle,
                    CollisionModel::Exact,
                )
        };
        if !oc.keep_feet_clear
            || opts.obstacle_position.is_some()
            || !(start_overlaps() || target_blocked(target, robot, &circle))
        {
            break;
        }
    }
    circle
}

/// Is the target unreachable without collision? The target foot may overlap the obstacle a
/// little, since any pose within the distance tolerance counts (e.g. a 0.25 m ball 0.3 m
/// ahead of the target cuts its toe by 2 cm: situation FO); it is blocked when the circle
/// meets the foot shrunk by half the tolerance on every side.
#[must_use]
pub fn target_blocked(target: Pose2, robot: &RobotConfig, circle: &Circle) -> bool {
    let m = robot.distance_tolerance;
    let l = (robot.foot_length - m).max(0.0);
    let w = (robot.foot_width - m).max(0.0);
    foot_collides(target, l, w, circle, CollisionModel::Exact)
}

fn place(
    rng: &mut impl Rng,
    p: ObstaclePlacement,
    start: Pose2,
    target: Pose2,
) -> crate::geom::Vec2 {
    use crate::geom::Vec2;
    match p {
        ObstaclePlacement::World { x, y } => Vec2::new(x, y),
        ObstaclePlacement::Uniform { x, y } => Vec2::new(draw_range(rng, x), draw_range(rng, y)),
        ObstaclePlacement::TargetRelative { x, y } => target.transform_point(Vec2::new(x, y)),
        ObstaclePlacement::Between { t, lateral } => {
            let f = draw_range(rng, t);
            let d = target.position() - start.position();
            let n = d.norm();
            let (ux, uy) = if n > 1e-9 {
                (d.x / n, d.y / n)
            } else {
                (1.0, 0.0)
            };
            let off = draw_range(rng, [-lateral, lateral]);
            Vec2::new(start.x + f * d.x - uy * off, start.y + f * d.y + ux * off)
        }
        ObstaclePlacement::AroundStart { distance } => {
            let r = draw_range(rng, distance);
            let a = draw_range(rng, [-std::f64::consts::PI, std::f64::consts::PI]);
            Vec2::new(start.x + r * a.cos(), start.y + r * a.sin())
        }
    }
}

/// Gymnasium's `TimeLimit`: sets `truncated` after `max_steps` steps.
#[derive(Debug, Clone)]
pub struct TimeLimit<E> {
    /// The wrapped environment.
    pub env: E,
    max_steps: u32,
    elapsed: u32,
}

impl TimeLimit<FootstepEnv> {
    /// Wraps `env` with its config's `max_episode_steps` (or no limit).
    #[must_use]
    pub fn from_config(env: FootstepEnv) -> Self {
        let max = env.config().max_episode_steps.unwrap_or(u32::MAX);
        Self::new(env, max)
    }

    /// Resets the environment and the step counter.
    pub fn reset(&mut self, rng: &mut impl Rng) -> Obs {
        self.elapsed = 0;
        self.env.reset(rng)
    }

    /// Resets with options.
    ///
    /// # Errors
    /// As [`FootstepEnv::reset_with`].
    pub fn reset_with(&mut self, rng: &mut impl Rng, opts: &ResetOptions) -> Result<Obs> {
        let o = self.env.reset_with(rng, opts)?;
        self.elapsed = 0;
        Ok(o)
    }

    /// Steps, truncating at the limit.
    #[inline]
    pub fn step(&mut self, action: [Real; 3]) -> Step {
        let mut s = self.env.step(action);
        self.elapsed += 1;
        if self.elapsed >= self.max_steps {
            s.truncated = true;
        }
        s
    }

    /// Steps a validated action.
    ///
    /// # Errors
    /// As [`FootstepEnv::try_step`].
    pub fn try_step(&mut self, action: [Real; 3]) -> Result<Step> {
        let mut s = self.env.try_step(action)?;
        self.elapsed += 1;
        if self.elapsed >= self.max_steps {
            s.truncated = true;
        }
        Ok(s)
    }
}

impl<E> TimeLimit<E> {
    /// Wraps `env` with a limit of `max_steps` steps per episode.
    pub fn new(env: E, max_steps: u32) -> Self {
        Self {
            env,
            max_steps,
            elapsed: 0,
        }
    }
    /// Steps taken in this episode.
    pub fn elapsed(&self) -> u32 {
        self.elapsed
    }
    /// The limit.
    pub fn max_steps(&self) -> u32 {
        self.max_steps
    }
}

/// Largest `area_half_size` (and obstacle radius) an environment may have, m: a
/// footstep scene is metres across; a bigger one is a typo or a corrupt model file.
pub const MAX_AREA_HALF_SIZE: Real = 100.0;

#[cold]
fn check_scene_size(area_half_size: Real, radius: Option<Real>) -> Result<()> {
    let short = crate::error::short_number;
    if area_half_size > MAX_AREA_HALF_SIZE {
        return Err(Error::config(
            "area_half_size",
            format!(
                "must be <= {MAX_AREA_HALF_SIZE} m (a footstep scene), got {}",
                short(area_half_size)
            ),
        ));
    }
    if let Some(r) = radius.filter(|r| *r > MAX_AREA_HALF_SIZE) {
        return Err(Error::config(
            "obstacle.radius[1]",
            format!("must be <= {MAX_AREA_HALF_SIZE} m, got {}", short(r)),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_xoshiro::Xoshiro256PlusPlus as Rng64;

    /// From right support at the origin, a zero step (the left foot lands at (0, 0.15))
    /// towards `target` next to `circle`.
    fn zero_step(cfg: &EnvConfig, target: (Foot, Pose2), circle: Circle, rng: &mut Rng64) -> Step {
        let mut env = FootstepEnv::new(cfg.clone(), rng).unwrap();
        env.set_state(Pose2::new(0.0, 0.0, 0.0), Foot::Right, target.1, target.0);
        env.set_obstacle(Some(circle));
        env.step([0.0; 3])
    }

    /// The collision margin penalises a near miss without reporting a collision.
    #[test]
    fn collision_margin_penalises_near_misses_only() {
        let mut rng = Rng64::seed_from_u64(0);
        let mut cfg = EnvConfig::preset("any-withball").unwrap();
        // The circle sits `gap` beyond the toe of the left foot at (0, 0.15).
        let run = |cfg: &EnvConfig, gap: Real, rng: &mut Rng64| {
            let s = zero_step(
                cfg,
                (Foot::Right, Pose2::new(1.5, 0.0, 0.0)),
                Circle::new(0.07 + gap + 0.1, 0.15, 0.1),
                rng,
            );
            (s.reward, s.info.collision)
        };
        let (r0, c0) = run(&cfg, 0.01, &mut rng);
        assert!(!c0 && r0 > -2.0, "{r0}");
        cfg.reward.collision_margin = 0.02;
        let (r1, c1) = run(&cfg, 0.01, &mut rng);
        assert!(!c1 && r1 < -9.0, "{r1}");
        let (r2, c2) = run(&cfg, 0.03, &mut rng);
        assert!(!c2 && r2 > -2.0, "{r2}");
        let (r3, c3) = run(&cfg, -0.01, &mut rng);
        assert!(c3 && r3 < -9.0, "{r3}");
    }

    /// Reaching the target with a colliding foot is free in the reference, and costs the
    /// collision penalty with `penalize_reaching_collision`.
    #[test]
    fn reaching_collision_penalty() {
        let mut rng = Rng64::seed_from_u64(0);
        let mut cfg = EnvConfig::preset("any-withball").unwrap();
        // The zero step reaches a left target at (0, 0.15).
        let run = |cfg: &EnvConfig, r: Real, rng: &mut Rng64| {
            let s = zero_step(
                cfg,
                (Foot::Left, Pose2::new(0.0, 0.15, 0.0)),
                Circle::new(0.3, 0.15, r),
                rng,
            );
            assert!(s.terminated);
            (s.reward, s.info.collision)
        };
        assert_eq!(run(&cfg, 0.25, &mut rng), (0.0, true));
        assert_eq!(run(&cfg, 0.2, &mut rng), (0.0, false));
        cfg.reward.penalize_reaching_collision = true;
        assert_eq!(run(&cfg, 0.25, &mut rng), (-10.0, true));
        assert_eq!(run(&cfg, 0.2, &mut rng), (0.0, false));
        cfg.reward.collision_margin = 0.08;
        assert_eq!(run(&cfg, 0.2, &mut rng), (-10.0, false));
    }

    #[test]
    fn rotate_trig_matches_sin_cos() {
        for i in -50..=50 {
            let d = f64::from(i) * 0.01;
            for t in [-3.0_f64, -1.0, 0.2, 2.9] {
                let (s, c) = t.sin_cos();
                let (s2, c2) = rotate_trig(s, c, d, t + d);
                let (s3, c3) = (t + d).sin_cos();
                assert!(
                    (s2 - s3).abs() < 1e-14 && (c2 - c3).abs() < 1e-14,
                    "{t} {d}"
                );
            }
        }
    }

    #[test]
    fn all_presets_build() {
        let mut rng = Rng64::seed_from_u64(0);
        for p in PRESETS {
            let c = EnvConfig::preset(p).unwrap();
            FootstepEnv::new(c, &mut rng).unwrap();
        }
        assert!(EnvConfig::preset("footsteps-planning-any-withball-v0").is_ok());
        let e = EnvConfig::preset("anywhere").unwrap_err().to_string();
        assert!(e.contains("known presets"), "{e}");
    }

    #[test]
    fn time_limits_match_reference() {
        let l = |p: &str| EnvConfig::preset(p).unwrap().max_episode_steps;
        assert_eq!(l("left"), Some(50));
        assert_eq!(l("any-multigoal"), Some(70));
        assert_eq!(l("right-withball"), Some(90));
        assert_eq!(l("any-obstacle-multigoal"), Some(90));
    }

    #[test]
    fn same_seed_same_episode() {
        let run = || {
            let mut rng = Rng64::seed_from_u64(42);
            let mut env = TimeLimit::from_config(
                FootstepEnv::new(EnvConfig::preset("general").unwrap(), &mut rng).unwrap(),
            );
            let mut out = vec![];
            for _ in 0..300 {
                let a = [
                    rng.random_range(-0.08..0.08),
                    rng.random_range(-0.04..0.04),
                    rng.random_range(-0.3..0.3),
                ];
                let s = env.step(a);
                out.push((s.obs, s.reward.to_bits()));
                if s.terminated || s.truncated {
                    env.reset(&mut rng);
                }
            }
            out
        };
        assert_eq!(run(), run());
    }

    #[test]
    fn truncates_at_limit() {
        let mut rng = Rng64::seed_from_u64(3);
        let mut env = TimeLimit::from_config(
            FootstepEnv::new(EnvConfig::preset("left").unwrap(), &mut rng).unwrap(),
        );
        let opts = ResetOptions {
            start_foot_pose: Some([1.5, 1.5, 0.0]),
            ..Default::default()
        };
        env.reset_with(&mut rng, &opts).unwrap();
        for i in 1..=50 {
            let s = env.step([0.0, 0.0, 0.0]);
            assert_eq!(s.truncated, i == 50);
            assert!(!s.terminated);
        }
    }

    #[test]
    fn general_keeps_feet_clear() {
        let mut rng = Rng64::seed_from_u64(9);
        let mut env = FootstepEnv::new(EnvConfig::preset("general").unwrap(), &mut rng).unwrap();
        let r = RobotConfig::default();
        let mut big_in_front = 0;
        for _ in 0..3000 {
            env.reset(&mut rng);
            let c = env.obstacle().unwrap();
            assert!(!target_blocked(env.target_pose(), &r, &c));
            assert!(!foot_collides(
                env.support_pose(),
                r.foot_length,
                r.foot_width,
                &c,
                CollisionModel::Exact
            ));
            let rel = env.target_pose().inverse_transform_point(c.center);
            if c.radius > 0.235 && (rel.x - 0.3).abs() < 1e-9 {
                big_in_front += 1;
            }
        }
        // Situation FO with a 0.25 m ball (which cuts the target foot's toe) is trained on.
        assert!(big_in_front > 30, "{big_in_front}");
    }

    #[test]
    fn several_circles_keep_the_feet_clear_and_the_observation_shows_the_nearest() {
        let mut cfg = EnvConfig::preset("general").unwrap();
        cfg.obstacle.as_mut().unwrap().count = [2, 5];
        let r = cfg.robot.clone();
        let mut rng = Rng64::seed_from_u64(3);
        let mut env = FootstepEnv::new(cfg, &mut rng).unwrap();
        let mut counts = [0usize; 6];
        for _ in 0..500 {
            env.reset(&mut rng);
            let all = env.obstacles();
            counts[all.len()] += 1;
            for c in &all {
                assert!(!target_blocked(env.target_pose(), &r, c));
                assert!(!foot_collides(
                    env.support_pose(),
                    r.foot_length,
                    r.foot_width,
                    c,
                    CollisionModel::Exact
                ));
            }
            let near = crate::planner::nearest(env.support_pose(), &all);
            let o = env.observation();
            let paper = obs::encode(
                env.support_pose(),
                env.support_foot(),
                env.target_pose(),
                env.target_foot(),
                near,
            );
            assert_eq!(o, paper);
            let w = env.wide_observation(3);
            assert_eq!(w.base(), &o);
            assert_eq!(w.len(), 14);
            assert!(w[10] > 0.0 || all.len() < 2 || all.iter().any(|c| c.radius == 0.0));
        }
        assert!(counts[2..=5].iter().all(|&n| n > 50), "{counts:?}");
        assert_eq!(counts[0] + counts[1], 0);
    }

    #[test]
    fn a_bad_obstacle_count_is_named() {
        for bad in [[0, 2], [3, 2], [1, 65]] {
            let mut cfg = EnvConfig::preset("general").unwrap();
            cfg.obstacle.as_mut().unwrap().count = bad;
            let e = cfg.validate().unwrap_err().to_string();
            assert!(e.contains("obstacle.count"), "{e}");
        }
        // The paper's one obstacle is not written out (model files stay as they were).
        let json = serde_json::to_string(&EnvConfig::preset("general").unwrap()).unwrap();
        assert!(!json.contains("count"), "{json}");
    }

    #[test]
    fn every_circle_counts_for_collisions_and_the_reward() {
        let cfg = EnvConfig::preset("general").unwrap();
        let mut rng = Rng64::seed_from_u64(4);
        let mut env = FootstepEnv::new(cfg, &mut rng).unwrap();
        let far = Circle::new(5.0, 5.0, 0.1);
        // From right support at the origin, a zero step puts the left foot at (0, 0.15).
        let on_it = Circle::new(0.0, 0.15, 0.05);
        for (obstacles, hit) in [(vec![far], false), (vec![far, on_it], true)] {
            env.set_obstacles(&obstacles);
            env.set_state(
                Pose2::new(0.0, 0.0, 0.0),
                Foot::Right,
                Pose2::new(1.0, 0.0, 0.0),
                Foot::Right,
            );
            let s = env.step([0.0, 0.0, 0.0]);
            assert_eq!(s.info.collision, hit);
            assert_eq!(s.reward < -9.0, hit, "{}", s.reward);
            assert_eq!(env.obstacles(), obstacles);
        }
    }

    #[test]
    fn around_start_obstacles_may_overlap_the_start_but_never_block_the_target() {
        let mut rng = Rng64::seed_from_u64(4);
        let mut cfg = EnvConfig::preset("general").unwrap();
        let o = cfg.obstacle.as_mut().unwrap();
        o.radius = [0.2, 0.25];
        o.placements = vec![WeightedPlacement {
            weight: 1.0,
            placement: ObstaclePlacement::AroundStart {
                distance: [0.0, 0.2],
            },
        }];
        let mut env = FootstepEnv::new(cfg, &mut rng).unwrap();
        let r = RobotConfig::default();
        let mut overlaps = 0;
        for _ in 0..500 {
            env.reset(&mut rng);
            let c = env.obstacle().unwrap();
            assert!((c.center - env.support_pose().position()).norm() <= 0.2 + 1e-12);
            assert!(!target_blocked(env.target_pose(), &r, &c));
            if foot_collides(
                env.support_pose(),
                r.foot_length,
                r.foot_width,
                &c,
                CollisionModel::Exact,
            ) {
                overlaps += 1;
            }
        }
        // A ball of 0.2 m or more within 0.2 m of the foot's centre always covers part of it.
        assert_eq!(overlaps, 500);
    }

    #[test]
    fn obstacle_option_on_plain_scene_is_an_error() {
        let mut rng = Rng64::seed_from_u64(3);
        let mut env = FootstepEnv::new(EnvConfig::preset("any").unwrap(), &mut rng).unwrap();
        let opts = ResetOptions {
            obstacle_radius: Some(0.1),
            ..Default::default()
        };
        assert!(env.reset_with(&mut rng, &opts).is_err());
        let opts = ResetOptions {
            start_foot_pose: Some([f64::NAN, 0.0, 0.0]),
            ..Default::default()
        };
        assert!(env
            .reset_with(&mut rng, &opts)
            .unwrap_err()
            .to_string()
            .contains("start_foot_pose"));
    }

    fn nao() -> RobotConfig {
        RobotConfig::from_toml_file(std::path::Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/configs/robots/nao-like.toml"
        )))
        .unwrap()
    }

    /// A step that would land on the support foot is moved off it, outward (towards the
    /// support foot is inward on either side: the mirrored frame); `info.self_collision`
    /// says so; no penalty. A clear step is taken as given.
    #[test]
    fn self_colliding_step_is_moved_off_the_support_foot() {
        let mut cfg = EnvConfig::preset("any").unwrap();
        cfg.robot = nao();
        let r = cfg.robot.clone();
        let mut rng = Rng64::seed_from_u64(0);
        let mut env = FootstepEnv::new(cfg, &mut rng).unwrap();
        for foot in [Foot::Left, Foot::Right] {
            let start = Pose2::new(0.3, -0.2, 0.4);
            let target = Pose2::new(1.5, 0.5, 0.0);
            env.set_state(start, foot, target, foot.other());
            let s = env.step([0.0, -0.02, 0.0]);
            assert!(s.info.self_collision && !s.info.collision && !s.terminated);
            assert_eq!(env.support_foot(), foot.other());
            assert!(s.reward > -2.0, "{}", s.reward);
            let p = env.support_pose();
            assert!(!crate::stepset::feet_overlap(
                start,
                p,
                r.foot_length,
                r.foot_width,
                0.0
            ));
            // Moved outward just enough: the feet 0.09 m apart, side by side.
            let rel = start.relative(p);
            assert!((rel.y - foot.sigma() * 0.09).abs() < 2e-6, "{rel:?}");
            assert!(rel.x.abs() < 1e-12 && rel.theta.abs() < 1e-12, "{rel:?}");
            // Outward, and a little inward (1 cm leaves the feet apart): taken as given.
            for dy in [0.02, -0.009] {
                env.set_state(start, foot, target, foot.other());
                let s = env.step([0.0, dy, 0.0]);
                assert!(!s.info.self_collision);
                let rel = start.relative(env.support_pose());
                assert!(
                    (rel.y - foot.sigma() * (0.10 + dy)).abs() < 1e-12,
                    "{rel:?}"
                );
            }
        }
        // Whatever the action, the foot never lands on the support foot.
        for _ in 0..3000 {
            let support = env.support_pose();
            let a: [Real; 3] =
                std::array::from_fn(|k| rng.random_range(-1.5..1.5) * [0.06, 0.05, 0.44][k]);
            let foot = env.support_foot();
            let s = env.step(a);
            assert!(
                !crate::stepset::feet_overlap(
                    support,
                    s.info.support_pose,
                    r.foot_length,
                    r.foot_width,
                    0.0
                ),
                "{foot} {a:?} {:?} {}",
                support.relative(s.info.support_pose),
                s.info.self_collision
            );
            if s.terminated {
                env.reset(&mut rng);
            }
        }
    }

    /// Sigmaban's environment never moves a step off the support foot (its set cannot
    /// self-collide).
    #[test]
    fn sigmaban_never_refuses_a_step() {
        let cfg = EnvConfig::preset("any").unwrap();
        let mut rng = Rng64::seed_from_u64(1);
        let mut env = FootstepEnv::new(cfg, &mut rng).unwrap();
        let (_, hi) = env.config().robot.action_box();
        for _ in 0..2000 {
            let a: [Real; 3] = std::array::from_fn(|k| rng.random_range(-1.5..1.5) * hi[k]);
            assert!(!env.step(a).info.self_collision);
        }
    }
}
