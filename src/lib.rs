//! # footstepnet
//!
//! Fast on-line bipedal footstep planning and forecasting with a TD3 actor-critic, after
//! *FootstepNet: an Efficient Actor-Critic Method for Fast On-line Bipedal Footstep
//! Planning and Forecasting* (Gaspard, Passault, Daniel, Ly — IROS 2024).
//!
//! Data flows one way: [`robot::RobotConfig`] → [`env`](mod@env) (the footstep MDP of Sec. IV) →
//! the trained policy ([`model::Model`]) → [`planner`] (roll-out of the actor) and
//! [`forecast`] (the critic's estimate of the steps) → output ([`render`], JSON).
//! Training lives in [`rl`], the ARA* baseline in [`search`], the paper's tables in
//! [`experiments`].
//!
//! # Example: plan to a target and draw it
//! ```
//! use footstepnet::model::Model;
//! use footstepnet::planner::{PlanRequest, Planner};
//! use footstepnet::{Circle, Foot, Pose2};
//!
//! let model = Model::embedded()?; // the default model, trained for Sigmaban
//! let mut planner = Planner::new(&model);
//! let mut req = PlanRequest::new(
//!     (Foot::Left, Pose2::new(-1.0, 0.4, 0.0)),  // current support foot
//!     (Foot::Right, Pose2::new(0.0, 0.0, 0.0)),  // where the right foot must end
//! );
//! req.obstacles.push(Circle::new(-0.5, 0.2, 0.1));
//! let plan = planner.plan(&req)?;
//! if plan.valid {
//!     assert!(plan.reached && plan.problems.is_empty());
//! }
//! let steps = planner.forecast(req.start, req.target, &req.obstacles).steps;
//! assert!(steps > 5.0);
//! let svg = footstepnet::render::plan_svg(
//!     planner.robot(),
//!     &footstepnet::render::PlanSvg {
//!         footsteps: &plan.footsteps,
//!         target: Some(req.target),
//!         obstacles: &req.obstacles,
//!         numbers: true,
//!         label: "FootstepNet",
//!         title: Some("a plan"),
//!         ..Default::default()
//!     },
//! );
//! assert!(svg.starts_with("<svg") || svg.starts_with("<?xml"));
//! # Ok::<(), footstepnet::Error>(())
//! ```
#![warn(missing_docs)]

pub mod bench;
pub mod env;
pub mod error;
pub mod eval;
pub mod experiments;
pub mod export;
pub mod forecast;
pub mod geom;
mod metrics;
pub mod model;
pub mod nn;
pub mod planner;
pub mod protocol;
pub mod render;
pub mod rl;
pub mod robot;
pub mod scene;
pub mod search;
pub mod stepset;
pub mod tensors;

/// The `rand` the environment's `reset` and the training take a generator from (re-exported
/// so that a user's generator is of the same version).
pub use rand;
/// The generator the environment and the experiments use (`Xoshiro256PlusPlus`).
pub use rand_xoshiro;

pub use error::{Error, Result};
pub use geom::{Circle, CollisionModel, ConvexPolygon, Foot, Pose2, Real, Vec2};
pub use robot::RobotConfig;

#[cfg(test)]
pub(crate) mod testutil {
    /// An empty-to-be folder under the system's temp dir, unique per `tag` and process
    /// (removed first if a previous run left it).
    pub(crate) fn temp_dir(tag: &str) -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("fsn_{tag}_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }
}
