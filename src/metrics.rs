//! Plain result types shared across layers: the evaluation report that [`crate::eval`]
//! computes and [`crate::model::ModelMeta`] stores as a model's last evaluation. It lives
//! below both so that `model` does not import `eval` (see docs/decisions.md, "Module
//! layers"); its public path stays [`crate::eval::EvalReport`].

use crate::geom::Real;
use serde::{Deserialize, Serialize};

/// Aggregate results of an evaluation (the `eval --json` keys).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EvalReport {
    /// Episodes run.
    pub episodes: usize,
    /// Fraction of episodes that reached the target without any collision.
    pub success_rate: Real,
    /// Fraction of episodes with at least one colliding footstep.
    pub collision_rate: Real,
    /// Fraction of episodes cut by the time limit.
    pub truncation_rate: Real,
    /// Mean steps over successful episodes (NaN, written as JSON null, when none).
    #[serde(deserialize_with = "nan_from_null")]
    pub mean_steps: Real,
    /// Sample standard deviation of steps over successful episodes (NaN/null with fewer
    /// than two).
    #[serde(deserialize_with = "nan_from_null")]
    pub sd_steps: Real,
    /// Fraction of episodes whose start foot already overlaps the obstacle (the reference
    /// scenes allow it; only footsteps placed afterwards count as collisions, and some of
    /// these episodes cannot avoid one).
    #[serde(default)]
    pub start_overlap_rate: Real,
    /// Success rate over the other episodes (those with a clear start); NaN when none.
    #[serde(default = "nan", deserialize_with = "nan_from_null")]
    pub clear_start_success_rate: Real,
    /// Fraction of episodes that no policy can finish without a collision: the start foot
    /// overlaps the obstacle and every first step collides too
    /// ([`crate::eval::start_trapped`]).
    /// `1 − trapped_start_rate` bounds the success rate any policy can reach.
    #[serde(default)]
    pub trapped_start_rate: Real,
    /// Fraction of episodes in which a footstep would have landed on the support foot
    /// (issue 11). The environment refuses such a step (the actor alone: the episode
    /// goes on, the step is paid); a plan that contains one is a failure (the planner
    /// never emits one; this is checked on the world poses independently of
    /// [`crate::planner::check_plan`]). 0 for a robot whose step set cannot self-collide.
    #[serde(default)]
    pub self_collision_rate: Real,
}

fn nan() -> Real {
    Real::NAN
}

/// Reads a number or `null` (how JSON writes NaN) as NaN.
fn nan_from_null<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Real, D::Error> {
    Ok(Option::<Real>::deserialize(d)?.unwrap_or(Real::NAN))
}
