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
    /// (issue 11). The environment moves such a step off it, outward, without penalty
    /// (`info.self_collision`; the actor alone: the episode goes on, and an actor that
    /// leans on this move — the NAO-like one, in nearly every episode — scores high
    /// here while never standing on its other foot); a plan that contains one is a
    /// failure (the planner never emits one; this is checked on the world poses
    /// independently of [`crate::planner::check_plan`]). 0 for a robot whose step set
    /// cannot self-collide.
    #[serde(default)]
    pub self_collision_rate: Real,
}

/// Below this evaluation success rate a trained model is not fit to plan with (the
/// default models reach 96–100 %; an OP3-like robot stopped at 300 k steps reached 6 %).
pub const FIT_SUCCESS_RATE: Real = 0.9;

impl EvalReport {
    /// The warning `footstepnet train` prints after its final evaluation when the success
    /// rate is below `FIT_SUCCESS_RATE` (0.9); `None` for a fit model.
    #[must_use]
    pub fn unfit_warning(&self) -> Option<String> {
        // A NaN rate (no episode) warns too.
        let fit = self.success_rate.is_finite() && self.success_rate >= FIT_SUCCESS_RATE;
        (!fit).then(|| {
            format!(
                "warning: the model reaches only {:.1} % of its evaluation targets (under {:.0} %): \
                 it is not fit to plan with; train longer (--resume with a larger --steps) or check \
                 the robot's limits",
                self.success_rate * 100.0,
                FIT_SUCCESS_RATE * 100.0
            )
        })
    }
}

fn nan() -> Real {
    Real::NAN
}

/// Reads a number or `null` (how JSON writes NaN) as NaN.
fn nan_from_null<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Real, D::Error> {
    Ok(Option::<Real>::deserialize(d)?.unwrap_or(Real::NAN))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_unfit_model_warns() {
        let r = |success_rate| EvalReport {
            episodes: 100,
            success_rate,
            collision_rate: 0.0,
            truncation_rate: 0.0,
            mean_steps: 30.0,
            sd_steps: 5.0,
            start_overlap_rate: 0.0,
            clear_start_success_rate: success_rate,
            trapped_start_rate: 0.0,
            self_collision_rate: 0.0,
        };
        let w = r(0.06).unfit_warning().expect("6 % must warn");
        assert!(w.contains("6.0 %"), "{w}");
        assert!(r(0.899).unfit_warning().is_some());
        assert!(r(Real::NAN).unfit_warning().is_some());
        assert!(r(0.9).unfit_warning().is_none());
        assert!(r(0.997).unfit_warning().is_none());
    }
}
