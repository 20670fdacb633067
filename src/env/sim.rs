//! Footstep kinematics: mirroring the action, clipping it into the feasible set, placing the
//! swing foot and swapping the support foot (Sec. IV, Fig. 4).

use crate::geom::{Foot, Pose2, Real};
use crate::robot::{RobotConfig, StepGeometry};

/// The displacement actually taken for a raw policy action on `support_foot`: the action
/// (in the policy's mirrored, canonical frame: right support) is clipped onto the robot's
/// step set and moved off the support foot if it would land on it
/// ([`crate::stepset::StepGeometry::clip_feasible`]), then mirrored to the real support
/// frame (`dy`, `dθ` negated on a left support, [`mirror`]). For the paper's symmetric
/// ellipsoid this is bit for bit the reference's "mirror, then clip". The result is
/// relative to the neutral pose. Compiles the step set on every call: hot paths use
/// [`StepClip`].
#[inline]
#[must_use]
pub fn displacement(robot: &RobotConfig, support_foot: Foot, action: [Real; 3]) -> [Real; 3] {
    StepClip::new(robot).clip(support_foot, action)
}

/// The canonical (right-support) step of a real displacement on `support_foot`, and back:
/// `(dx, σ·dy, σ·dθ)` with σ = −1 on a left support (its own inverse).
#[inline]
#[must_use]
pub fn mirror(support_foot: Foot, d: [Real; 3]) -> [Real; 3] {
    let s = support_foot.sigma();
    [d[0], s * d[1], s * d[2]]
}

/// [`displacement`] with the step set compiled once (the environment's and the planner's
/// hot path), plus the self-collision test.
#[derive(Debug, Clone, PartialEq)]
pub struct StepClip {
    geometry: StepGeometry,
}

impl StepClip {
    /// Compiles the step set of `robot`.
    #[must_use]
    pub fn new(robot: &RobotConfig) -> Self {
        Self {
            geometry: StepGeometry::new(robot),
        }
    }

    /// The step set.
    #[must_use]
    pub fn geometry(&self) -> &StepGeometry {
        &self.geometry
    }

    /// The real displacement for a raw action on `support_foot` (see [`displacement`]):
    /// the feasible clip ([`StepGeometry::clip_feasible`]) mirrored, what the environment
    /// executes.
    #[inline]
    #[must_use]
    pub fn clip(&self, support_foot: Foot, action: [Real; 3]) -> [Real; 3] {
        mirror(support_foot, self.geometry.clip_feasible(action))
    }

    /// The clipped step in the canonical frame.
    #[inline]
    #[must_use]
    pub fn clip_canonical(&self, action: [Real; 3]) -> [Real; 3] {
        self.geometry.clip(action)
    }

    /// Is the real displacement `d` on `support_foot` feasible (inside the set with slack
    /// `tol`, swing foot clear of the support foot)?
    #[inline]
    #[must_use]
    pub fn feasible(&self, support_foot: Foot, d: [Real; 3], tol: Real) -> bool {
        self.geometry.feasible(mirror(support_foot, d), tol)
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
        // "Clip in the canonical frame, then mirror" is bit for bit the environment's
        // former "mirror, then clip" (this function, the code before issue 11) for the
        // paper's ellipsoid, and within rounding of robot.clip_step.
        fn former(robot: &RobotConfig, foot: Foot, a: [Real; 3]) -> [Real; 3] {
            let sg = foot.sigma();
            let (fwd, bwd, lat, rot) = (
                robot.max_forward,
                robot.max_backward,
                robot.max_lateral,
                robot.max_rotation(),
            );
            let c = [
                a[0].clamp(-fwd, fwd),
                (sg * a[1]).clamp(-lat, lat),
                (sg * a[2]).clamp(-rot, rot),
            ];
            let (fx, ifx) = if c[0] >= 0.0 {
                (fwd, 1.0 / fwd)
            } else {
                (bwd, 1.0 / bwd)
            };
            let u = [c[0] * ifx, c[1] * (1.0 / lat), c[2] * (1.0 / rot)];
            let n2 = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
            if n2 > 1.0 {
                let k = 1.0 / n2.sqrt();
                [u[0] * k * fx, u[1] * k * lat, u[2] * k * rot]
            } else {
                c
            }
        }
        let robot = RobotConfig::default();
        let clip = StepClip::new(&robot);
        for (i, a) in [
            [0.1, 0.05, 0.5],
            [-0.08, 0.01, -0.1],
            [0.0, 0.0, 0.0],
            [0.02, -0.03, 0.2],
            [0.07, -0.039, -0.33],
        ]
        .into_iter()
        .enumerate()
        {
            for foot in [Foot::Left, Foot::Right] {
                let x = clip.clip(foot, a);
                assert_eq!(x, former(&robot, foot, a), "case {i}");
                let s = foot.sigma();
                let y = robot.clip_step([a[0], s * a[1], s * a[2]]);
                for k in 0..3 {
                    assert!((x[k] - y[k]).abs() <= 1e-15, "case {i}");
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
