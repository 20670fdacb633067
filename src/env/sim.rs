//! Footstep kinematics: mirroring the action, clipping it into the feasible set, placing the
//! swing foot and swapping the support foot (Sec. IV, Fig. 4).

use crate::geom::{Foot, Pose2, Real};
use crate::robot::RobotConfig;

/// The displacement actually taken for a raw policy action on `support_foot`: the action's
/// `dy`, `dθ` are negated on a left support (the policy acts in the right-support mirrored
/// frame), then it is clipped by [`RobotConfig::clip_step`]. The result is expressed in the
/// real support frame, relative to the neutral pose.
#[inline]
#[must_use]
pub fn displacement(robot: &RobotConfig, support_foot: Foot, action: [Real; 3]) -> [Real; 3] {
    let s = support_foot.sigma();
    robot.clip_step([action[0], s * action[1], s * action[2]])
}

/// [`displacement`] with the limits' reciprocals precomputed (the environment's hot path).
#[derive(Debug, Clone, Copy)]
pub struct StepClip {
    fwd: Real,
    bwd: Real,
    lat: Real,
    rot: Real,
    inv_fwd: Real,
    inv_bwd: Real,
    inv_lat: Real,
    inv_rot: Real,
}

impl StepClip {
    /// Precomputes the limits of `robot`.
    #[must_use]
    pub fn new(robot: &RobotConfig) -> Self {
        let rot = robot.max_rotation();
        Self {
            fwd: robot.max_forward,
            bwd: robot.max_backward,
            lat: robot.max_lateral,
            rot,
            inv_fwd: 1.0 / robot.max_forward,
            inv_bwd: 1.0 / robot.max_backward,
            inv_lat: 1.0 / robot.max_lateral,
            inv_rot: 1.0 / rot,
        }
    }

    /// Same result as [`displacement`] (to rounding).
    #[inline]
    #[must_use]
    pub fn clip(&self, support_foot: Foot, action: [Real; 3]) -> [Real; 3] {
        let sg = support_foot.sigma();
        let c = [
            action[0].clamp(-self.fwd, self.fwd),
            (sg * action[1]).clamp(-self.lat, self.lat),
            (sg * action[2]).clamp(-self.rot, self.rot),
        ];
        let (fx, ifx) = if c[0] >= 0.0 {
            (self.fwd, self.inv_fwd)
        } else {
            (self.bwd, self.inv_bwd)
        };
        let u = [c[0] * ifx, c[1] * self.inv_lat, c[2] * self.inv_rot];
        let n2 = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
        if n2 > 1.0 {
            let k = 1.0 / n2.sqrt();
            [u[0] * k * fx, u[1] * k * self.lat, u[2] * k * self.rot]
        } else {
            c
        }
    }
}

/// Where the swing foot lands for a displacement `d` (already in the real support frame):
/// `neutral ∘ d`. `sin`/`cos` are those of `support.theta`.
#[inline]
#[must_use]
pub fn place_foot(
    robot: &RobotConfig,
    support: Pose2,
    sin: Real,
    cos: Real,
    support_foot: Foot,
    d: [Real; 3],
) -> Pose2 {
    let off = support_foot.sigma() * robot.feet_spacing;
    // neutral = support ∘ (0, off, 0) shares the support's heading.
    let nx = support.x - sin * off;
    let ny = support.y + cos * off;
    Pose2::new(
        nx + cos * d[0] - sin * d[1],
        ny + sin * d[0] + cos * d[1],
        crate::geom::wrap_angle(support.theta + d[2]),
    )
}

/// One footstep from a raw action: returns the new support pose (the swing foot's landing
/// pose); the new support foot is `support_foot.other()`.
#[must_use]
pub fn step_pose(
    robot: &RobotConfig,
    support: Pose2,
    support_foot: Foot,
    action: [Real; 3],
) -> Pose2 {
    let d = displacement(robot, support_foot, action);
    let (s, c) = support.theta.sin_cos();
    place_foot(robot, support, s, c, support_foot, d)
}

/// The displacement (in the real support frame, relative to the neutral pose) that takes
/// the swing foot from `support` to `next`: the inverse of [`place_foot`]. Used to check
/// plans: a plan is feasible iff each of these is inside the ellipsoid.
#[must_use]
pub fn displacement_between(
    robot: &RobotConfig,
    support: Pose2,
    support_foot: Foot,
    next: Pose2,
) -> [Real; 3] {
    let neutral = crate::geom::neutral_pose(support, support_foot, robot.feet_spacing);
    let r = neutral.relative(next);
    [r.x, r.y, r.theta]
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    #[test]
    fn displacement_between_inverts_step() {
        let robot = RobotConfig::default();
        let s = Pose2::new(0.4, -0.2, 1.1);
        for foot in [Foot::Left, Foot::Right] {
            let a = [0.05, -0.02, 0.2];
            let n = step_pose(&robot, s, foot, a);
            let d = displacement_between(&robot, s, foot, n);
            let want = displacement(&robot, foot, a);
            for i in 0..3 {
                assert_abs_diff_eq!(d[i], want[i], epsilon = 1e-12);
            }
        }
    }

    #[test]
    fn step_clip_matches_displacement() {
        let robot = RobotConfig::default();
        let clip = StepClip::new(&robot);
        for (i, a) in [
            [0.1, 0.05, 0.5],
            [-0.08, 0.01, -0.1],
            [0.0, 0.0, 0.0],
            [0.02, -0.03, 0.2],
        ]
        .into_iter()
        .enumerate()
        {
            for foot in [Foot::Left, Foot::Right] {
                let x = clip.clip(foot, a);
                let y = displacement(&robot, foot, a);
                for k in 0..3 {
                    assert_abs_diff_eq!(x[k], y[k], epsilon = 1e-15);
                }
                assert!(robot.ellipsoid_norm(x) <= 1.0 + 1e-12, "case {i}");
            }
        }
    }

    #[test]
    fn zero_action_lands_on_neutral() {
        let robot = RobotConfig::default();
        let n = step_pose(&robot, Pose2::new(0.0, 0.0, 0.0), Foot::Right, [0.0; 3]);
        assert_abs_diff_eq!(n.y, 0.15, epsilon = 1e-15);
        let n = step_pose(&robot, Pose2::new(0.0, 0.0, 0.0), Foot::Left, [0.0; 3]);
        assert_abs_diff_eq!(n.y, -0.15, epsilon = 1e-15);
    }
}
