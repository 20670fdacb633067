//! # footstepnet
//!
//! Fast on-line bipedal footstep planning and forecasting with a TD3 actor-critic, after
//! *FootstepNet* (Gaspard, Passault, Daniel, Ly — IROS 2024).
//!
//! Data flows one way: [`robot::RobotConfig`] → [`env`] (the footstep MDP) → policy →
//! planner / forecast → output.
#![warn(missing_docs)]

pub mod bench;
pub mod env;
pub mod error;
pub mod eval;
pub mod experiments;
pub mod export;
pub mod forecast;
pub mod geom;
pub mod model;
pub mod nn;
pub mod planner;
pub mod protocol;
pub mod render;
pub mod rl;
pub mod robot;
pub mod search;
pub mod tensors;

pub use error::{Error, Result};
pub use geom::{Circle, CollisionModel, Foot, Pose2, Real, Vec2};
pub use robot::RobotConfig;
