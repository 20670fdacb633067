//! Observation encoding (the state of Sec. IV-1, in the reference code's order).
//!
//! | index | meaning |
//! |---|---|
//! | 0, 1 | target position in the support-foot frame (x, σ·y) |
//! | 2, 3 | cos, σ·sin of the target heading in that frame |
//! | 4 | 1 if the support foot is the target foot, else 0 |
//! | 5, 6 | obstacle centre in the support-foot frame (x, σ·y), 0 without obstacle |
//! | 7 | obstacle radius, 0 without obstacle |
//!
//! σ = +1 for a right support foot and −1 for a left one: the policy always sees the
//! problem as if it stood on its right foot (mirror symmetry).

use crate::geom::{Circle, Foot, Pose2, Real};

/// Observation length.
pub const OBS_DIM: usize = 8;
/// Action length: `(dx, dy, dθ)`.
pub const ACTION_DIM: usize = 3;

/// An observation (f32: what the networks read).
pub type Obs = [f32; OBS_DIM];

/// Names of the observation entries, in order (stored in model metadata).
pub const OBS_LAYOUT: [&str; OBS_DIM] = [
    "target_x",
    "target_y_mirrored",
    "target_cos_theta",
    "target_sin_theta_mirrored",
    "support_is_target_foot",
    "obstacle_x",
    "obstacle_y_mirrored",
    "obstacle_radius",
];

/// Encodes the observation for a support foot at `support` whose heading's sine and cosine
/// are `(sin, cos)` (passed in because the environment caches them).
#[inline]
#[must_use]
#[allow(clippy::too_many_arguments)]
pub fn encode_with_trig(
    support: Pose2,
    sin: Real,
    cos: Real,
    support_foot: Foot,
    target: Pose2,
    target_sin: Real,
    target_cos: Real,
    target_foot: Foot,
    obstacle: Option<&Circle>,
) -> Obs {
    let sigma = support_foot.sigma();
    let dx = target.x - support.x;
    let dy = target.y - support.y;
    let tx = cos * dx + sin * dy;
    let ty = -sin * dx + cos * dy;
    // cos/sin of (θt − θs) by the difference formulas: no trigonometric call.
    let rc = target_cos * cos + target_sin * sin;
    let rs = target_sin * cos - target_cos * sin;
    let (ox, oy, or) = match obstacle {
        Some(o) => {
            let ddx = o.center.x - support.x;
            let ddy = o.center.y - support.y;
            (cos * ddx + sin * ddy, -sin * ddx + cos * ddy, o.radius)
        }
        None => (0.0, 0.0, 0.0),
    };
    [
        tx as f32,
        (sigma * ty) as f32,
        rc as f32,
        (sigma * rs) as f32,
        if support_foot == target_foot {
            1.0
        } else {
            0.0
        },
        ox as f32,
        (sigma * oy) as f32,
        or as f32,
    ]
}

/// Encodes the observation of a support foot, a target foot and an optional obstacle.
///
/// # Example
/// ```
/// use footstepnet::env::obs::encode;
/// use footstepnet::geom::{Foot, Pose2};
/// let o = encode(Pose2::new(0.0, 0.0, 0.0), Foot::Left, Pose2::new(1.0, 0.5, 0.0), Foot::Left, None);
/// assert_eq!(o[0], 1.0);
/// assert_eq!(o[1], -0.5); // mirrored: left support
/// assert_eq!(o[4], 1.0);
/// ```
#[must_use]
pub fn encode(
    support: Pose2,
    support_foot: Foot,
    target: Pose2,
    target_foot: Foot,
    obstacle: Option<&Circle>,
) -> Obs {
    let (s, c) = support.theta.sin_cos();
    let (ts, tc) = target.theta.sin_cos();
    encode_with_trig(
        support,
        s,
        c,
        support_foot,
        target,
        ts,
        tc,
        target_foot,
        obstacle,
    )
}

/// Where [`fill_absent_obstacle`] puts its stand-in: this far in front of the target, m
/// (the `general` scene's ball-in-front placement).
pub const STAND_IN_DISTANCE: Real = 0.3;

/// Replaces the "no obstacle" encoding (entries 5–7 all zero) by a radius-0 obstacle
/// [`STAND_IN_DISTANCE`] in front of the target, for models trained on scenes that always
/// hold an obstacle (such as `general`, where a radius of 0 is in the training range but
/// an obstacle sitting exactly on the support foot is not). A radius-0 circle changes no
/// collision. Mirror-consistent: it is computed from the mirrored target entries.
#[inline]
pub fn fill_absent_obstacle(obs: &mut Obs) {
    if obs[5] == 0.0 && obs[6] == 0.0 && obs[7] == 0.0 {
        let d = STAND_IN_DISTANCE as f32;
        obs[5] = obs[0] + d * obs[2];
        obs[6] = obs[1] + d * obs[3];
    }
}

/// Distance to the target read from an observation: `‖obs[0..2]‖`.
#[inline]
#[must_use]
pub fn target_distance(obs: &Obs) -> Real {
    let (x, y) = (Real::from(obs[0]), Real::from(obs[1]));
    (x * x + y * y).sqrt()
}

/// Heading error to the target read from an observation: `arccos(clip(obs[2], −1, 1))`.
#[inline]
#[must_use]
pub fn target_angle_error(obs: &Obs) -> Real {
    Real::from(obs[2]).clamp(-1.0, 1.0).acos()
}
