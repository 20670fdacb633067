//! A proven lower bound on the footsteps between a footstep and a target, for any
//! robot's step set: what no plan can beat, used to prune the lattice search against the
//! step cap, to answer "no plan of at most N steps" at once for a target too far away,
//! and as the references' lower bound.
//!
//! Two facts bound every plan, whatever the obstacles:
//! - **Heading.** Each footstep's heading differs from the foot before it by at most the
//!   set's largest rotation `r` (toe-out or toe-in), so `n` steps turn at most `n·r`.
//! - **Distance.** A step puts the swing foot at `support ∘ (dx, σ(s + dy), σdθ)` (`s`
//!   the feet spacing). Two steps move a foot from `a` to `a ∘ d₁ ∘ d₂`, whose distance
//!   from `a` is at most `|(dx₁, dy₁)| + |(dx₂, dy₂)| + 2·s·sin(|dθ₁|/2)`: the spacing
//!   terms of the two steps cancel up to the rotation between them. `|(dx, dy)|` is at
//!   most the set's *planar reach* (the largest semi-axis for the ellipsoids, the corner
//!   of the bounding box for a polytope). One step puts the swing foot at most
//!   `min(reach + s, |(max |dx|, max |s + dy|)|)` from the support foot.
//!
//! The last footstep is the target foot, so a plan from a footstep of the target foot
//! has an even number of steps, from the other foot an odd one. The bound is loose
//! where the way is blocked (it ignores obstacles) and on open ground about 75 % of
//! the true count; it is exact in what it claims.

use crate::geom::{wrap_angle, Foot, Pose2, Real};
use crate::robot::RobotConfig;
use crate::stepset::StepGeometry;

/// Relative slack on the reach and rotation bounds: plans are checked with a small
/// feasibility tolerance, so a step on the set's boundary may sit a hair outside it.
const SLACK: Real = 1e-6;

/// A robot's lower bound on plan lengths, compiled once ([`StepBound::new`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepBound {
    /// How far one step puts the swing foot from the support foot, m.
    one: Real,
    /// How far two steps move a foot, m.
    two: Real,
    /// The largest rotation of one step, rad.
    turn: Real,
    distance_tolerance: Real,
    angle_tolerance: Real,
}

impl StepBound {
    /// The bound of `robot`'s step set (its compiled `geometry`).
    #[must_use]
    pub fn new(robot: &RobotConfig, geometry: &StepGeometry) -> Self {
        let (lo, hi) = geometry.gauge_bounds();
        let ax = hi[0].max(-lo[0]);
        let reach = geometry.planar_reach();
        let s = robot.feet_spacing;
        let turn = hi[2].max(-lo[2]) * (1.0 + SLACK);
        let lateral = (s + lo[1]).abs().max((s + hi[1]).abs());
        let one = (reach + s).min(ax.hypot(lateral)) * (1.0 + SLACK);
        let two =
            (2.0 * reach + 2.0 * s * (0.5 * turn.min(std::f64::consts::PI)).sin()) * (1.0 + SLACK);
        // The tolerances as the planner's "reached" reads them (on the f32 observation),
        // widened as the proofs widen them.
        let (distance_tolerance, angle_tolerance) = super::certify::reached_tolerances(robot);
        Self {
            one,
            two,
            turn,
            distance_tolerance,
            angle_tolerance,
        }
    }

    /// The fewest footsteps any plan needs from `from` (the foot just placed: the other
    /// foot steps next) until the target foot lands within the tolerances of the target
    /// (0 when `from` already is there). Non-finite poses give 0 (no claim).
    #[must_use]
    pub fn steps(&self, from: (Foot, Pose2), target: (Foot, Pose2)) -> usize {
        let same = from.0 == target.0;
        let dist = (from.1.position() - target.1.position()).norm();
        let dangle = wrap_angle(target.1.theta - from.1.theta).abs();
        if !dist.is_finite() || !dangle.is_finite() {
            return 0;
        }
        let d = dist - self.distance_tolerance;
        let a = dangle - self.angle_tolerance;
        if same && d < 0.0 && a < 0.0 {
            return 0;
        }
        // `ceil` of a non-negative ratio, as a count (huge ratios saturate).
        let count = |x: Real| {
            if x <= 0.0 {
                0
            } else {
                x.ceil().min(1e15) as usize
            }
        };
        let turn = count(a / self.turn);
        let walk = if same {
            2 * count(d / self.two).max(1)
        } else {
            1 + 2 * count((d - self.one) / self.two)
        };
        let mut b = turn.max(walk);
        if (b % 2 == 0) != same {
            b += 1;
        }
        b
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::sim;
    use crate::robot::RobotConfig;
    use crate::stepset::test_sets::{nao_asym, poly};
    use rand::{Rng, SeedableRng};

    /// Random feasible walks of every robot kind: the bound from each footstep to every
    /// later footstep of the walk (as a target) never exceeds the steps between them.
    #[test]
    fn no_walk_is_shorter_than_the_bound() {
        for robot in [RobotConfig::default(), nao_asym(), poly()] {
            let geo = StepGeometry::new(&robot);
            let clip = sim::StepClip::new(&robot);
            let bound = StepBound::new(&robot, &geo);
            let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(7);
            let (lo, hi) = geo.gauge_bounds();
            let mut tight = 0usize;
            for walk in 0..300 {
                let mut feet = vec![(Foot::Left, Pose2::new(0.0, 0.0, 0.3))];
                // Mostly steps on the set's boundary (the longest), some inside; every
                // third walk repeats one step (mirrored by the feet: a zigzag whose
                // heading swings, faster than walking straight).
                let boundary = walk % 3 != 0;
                let repeat = walk % 3 == 1;
                let mut fixed = None;
                while feet.len() < 40 {
                    let u: [Real; 3] = std::array::from_fn(|k| rng.random_range(lo[k]..=hi[k]));
                    let mut d = clip.geometry().clip_feasible(u);
                    if boundary {
                        let g = geo.gauge(d);
                        if g > 1e-9 {
                            d = clip.geometry().clip_feasible(d.map(|v| v / g));
                        }
                    }
                    if let Some(f) = fixed {
                        d = f;
                    } else if !geo.feasible(d, 0.0) || geo.self_collides(d) {
                        continue;
                    } else if repeat {
                        fixed = Some(d);
                    }
                    let (f, p) = *feet.last().unwrap();
                    let (s, c) = p.theta.sin_cos();
                    let q = sim::place_foot(&robot, p, s, c, f, sim::mirror(f, d));
                    feet.push((f.other(), q));
                }
                for i in 0..feet.len() {
                    for j in i + 1..feet.len() {
                        let b = bound.steps(feet[i], feet[j]);
                        assert!(
                            b <= j - i,
                            "{robot:?}: bound {b} > {} steps from {:?} to {:?}",
                            j - i,
                            feet[i],
                            feet[j]
                        );
                        tight += usize::from(b + 2 >= j - i && j - i >= 6);
                    }
                }
            }
            // Not vacuous: on straight-ish boundary walks the bound comes close.
            assert!(tight > 0, "{robot:?}: the bound is never near the walk");
        }
    }

    #[test]
    fn the_bound_counts_the_walk_straight_ahead() {
        let robot = RobotConfig::default();
        let bound = StepBound::new(&robot, &StepGeometry::new(&robot));
        let start = (Foot::Left, Pose2::new(0.0, 0.0, 0.0));
        // 3 m ahead: a foot moves at most 0.16 m per two steps.
        let far = (Foot::Right, Pose2::new(3.0, -0.15, 0.0));
        let b = bound.steps(start, far);
        assert!((25..=38).contains(&b), "{b}");
        assert_eq!(b % 2, 1, "from the other foot the count is odd");
        // Already there: nothing to do; the same foot elsewhere: at least two steps.
        assert_eq!(bound.steps(start, start), 0);
        let near = (Foot::Left, Pose2::new(0.06, 0.0, 0.0));
        assert_eq!(bound.steps(start, near), 2);
        // Turning round in place: 180° at 20° a step, less the 5° tolerance.
        let behind = (Foot::Left, Pose2::new(0.0, 0.0, std::f64::consts::PI));
        assert_eq!(bound.steps(start, behind), 10);
        // Non-finite poses make no claim.
        let nan = (Foot::Right, Pose2::new(Real::NAN, 0.0, 0.0));
        assert_eq!(bound.steps(start, nan), 0);
    }
}
