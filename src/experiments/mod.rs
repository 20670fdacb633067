//! The paper's experiments (Sec. V-C, V-D): the situations NO, AO and FO, and Table I
//! (FootstepNet against ARA*) and Table II (forecast against roll-out).
//!
//! # Situations
//! The paper describes them in words only (Fig. 6/7 are not in the text we have); our
//! choices, drawn in `docs/figures/situations.svg`:
//! * **NO** — no obstacle; target: right foot at the origin facing +x; start: either foot,
//!   uniform in `[-2, 2]² × [-π, π)` (the 4 × 4 m area).
//! * **AO** — an obstacle of radius r (0.15 m in Table I) at the origin between two
//!   zones; start uniform in `x ∈ [-1.2, -0.8]`, `y ∈ [-0.3, 0.3]`, heading in ±30°;
//!   target uniform in the mirrored zone `x ∈ [0.8, 1.2]`, same `y` and heading ranges;
//!   feet random. Walking straight from zone to zone crosses the obstacle.
//! * **FO** — a ball of radius r at `(0.3, 0)`; target: right foot at the origin facing it
//!   (the reference's `withball` scene; a 0.25 m ball cuts the target foot's toe, so the
//!   robot must stop up to 5 cm short, within tolerance); start as in NO.
//!
//! Starts that overlap the obstacle are redrawn. Episode `i` of a run with seed `s` draws
//! from its own stream seeded by `(s, i)`, so results do not depend on thread scheduling.

pub mod compare;
pub mod reference;
pub mod scenes;
pub mod table1;
pub mod table2;

use crate::geom::{foot_collides, Circle, CollisionModel, Foot, Pose2, Real};
use crate::robot::RobotConfig;
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The paper's situations.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Situation {
    /// No obstacle.
    #[serde(rename = "NO")]
    No,
    /// Avoid an obstacle between two zones.
    #[serde(rename = "AO")]
    Ao,
    /// Face an obstacle (stop in front of a ball).
    #[serde(rename = "FO")]
    Fo,
}

impl Situation {
    /// `NO`, `AO` or `FO`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Situation::No => "NO",
            Situation::Ao => "AO",
            Situation::Fo => "FO",
        }
    }
}

/// One planning problem.
#[derive(Debug, Clone, PartialEq)]
pub struct Episode {
    /// Start support foot.
    pub start: (Foot, Pose2),
    /// Target foot.
    pub target: (Foot, Pose2),
    /// Obstacles (zero or one).
    pub obstacles: Vec<Circle>,
}

/// The random stream of episode `i` of a run seeded `seed`.
#[must_use]
pub fn episode_rng(seed: u64, i: u64) -> Xoshiro256PlusPlus {
    Xoshiro256PlusPlus::seed_from_u64(seed ^ i.wrapping_mul(0x9E37_79B9_7F4A_7C15).rotate_left(17))
}

fn foot(rng: &mut impl Rng) -> Foot {
    if rng.random::<bool>() {
        Foot::Left
    } else {
        Foot::Right
    }
}

/// The obstacle of a situation with radius `r` (none for NO).
#[must_use]
pub fn obstacle(situation: Situation, r: Real) -> Option<Circle> {
    obstacle_for(situation, r, &RobotConfig::default())
}

/// [`obstacle`] for `robot`: FO's ball stands `0.3 + (foot_length − 0.14) / 2` m ahead of
/// the target (0.3 m for Sigmaban), so that it cuts the same 2 cm into the toe of a longer
/// or shorter foot as into Sigmaban's with a 0.25 m ball (at 0.3 m a 0.25 m ball would
/// cut 3 cm into the NAO-like robot's 0.16 m foot, more than half the distance tolerance:
/// no pose within tolerance would be clear).
#[must_use]
pub fn obstacle_for(situation: Situation, r: Real, robot: &RobotConfig) -> Option<Circle> {
    match situation {
        Situation::No => None,
        Situation::Ao => Some(Circle::new(0.0, 0.0, r)),
        Situation::Fo => Some(Circle::new(0.3 + 0.5 * (robot.foot_length - 0.14), 0.0, r)),
    }
}

/// Draws the start pose of a situation (the target is drawn separately).
fn start_pose(situation: Situation, rng: &mut impl Rng) -> Pose2 {
    match situation {
        Situation::No | Situation::Fo => Pose2::new(
            rng.random_range(-2.0..2.0),
            rng.random_range(-2.0..2.0),
            rng.random_range(-PI..PI),
        ),
        Situation::Ao => Pose2::new(
            rng.random_range(-1.2..-0.8),
            rng.random_range(-0.3..0.3),
            rng.random_range(-PI / 6.0..PI / 6.0),
        ),
    }
}

/// Draws one episode of `situation` with obstacle radius `r`.
pub fn sample_episode(
    situation: Situation,
    r: Real,
    robot: &RobotConfig,
    rng: &mut impl Rng,
) -> Episode {
    let obstacles: Vec<Circle> = obstacle_for(situation, r, robot).into_iter().collect();
    let target = match situation {
        Situation::No | Situation::Fo => (Foot::Right, Pose2::new(0.0, 0.0, 0.0)),
        Situation::Ao => (
            foot(rng),
            Pose2::new(
                rng.random_range(0.8..1.2),
                rng.random_range(-0.3..0.3),
                rng.random_range(-PI / 6.0..PI / 6.0),
            ),
        ),
    };
    loop {
        let start = (foot(rng), start_pose(situation, rng));
        let clear = obstacles.iter().all(|o| {
            !foot_collides(
                start.1,
                robot.foot_length,
                robot.foot_width,
                o,
                CollisionModel::Exact,
            )
        });
        if clear {
            return Episode {
                start,
                target,
                obstacles,
            };
        }
    }
}

/// Mean and sample SD of integer step counts (NaN for none).
#[must_use]
pub fn mean_sd(v: &[usize]) -> (Real, Real) {
    let f: Vec<Real> = v.iter().map(|&x| x as Real).collect();
    crate::eval::mean_sd(&f)
}

/// A figure of a situation: `n` sampled starts (as footsteps), the target(s) and the
/// obstacle.
#[must_use]
pub fn situation_svg(
    situation: Situation,
    radius: Real,
    robot: &RobotConfig,
    n: u64,
    seed: u64,
) -> String {
    use crate::render::svg::{PlanLayer, RenderOptions, Scene};
    let eps: Vec<Episode> = (0..n)
        .map(|i| sample_episode(situation, radius, robot, &mut episode_rng(seed, i)))
        .collect();
    let starts: Vec<(Foot, Pose2)> = eps.iter().map(|e| e.start).collect();
    let mut extra: Vec<(Foot, Pose2, String)> = Vec::new();
    if situation == Situation::Ao {
        extra = eps
            .iter()
            .take(12)
            .map(|e| (e.target.0, e.target.1, String::new()))
            .collect();
    }
    let scene = Scene {
        robot: robot.clone(),
        obstacles: eps[0].obstacles.clone(),
        polygons: Vec::new(),
        target: (situation != Situation::Ao).then_some(eps[0].target),
        start: None,
        plans: vec![PlanLayer::new(format!("{n} sampled starts"), starts)],
        extra_targets: extra,
    };
    let opts = RenderOptions {
        title: Some(format!("Situation {} (r = {radius} m)", situation.name())),
        ..RenderOptions::default()
    };
    crate::render::svg::render_svg(&scene, &opts)
}

/// Progress callback type: called once per finished episode, from any thread.
pub type ProgressFn<'a> = &'a (dyn Fn() + Sync);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn episodes_follow_the_situations() {
        let robot = RobotConfig::default();
        for s in [Situation::No, Situation::Ao, Situation::Fo] {
            for i in 0..200 {
                let e = sample_episode(s, 0.25, &robot, &mut episode_rng(1, i));
                for o in &e.obstacles {
                    assert!(!foot_collides(
                        e.start.1,
                        0.14,
                        0.08,
                        o,
                        CollisionModel::Exact
                    ));
                }
                match s {
                    Situation::No => assert!(e.obstacles.is_empty()),
                    Situation::Ao => {
                        assert!(e.start.1.x < -0.79 && e.target.1.x > 0.79);
                        assert_eq!(e.obstacles[0].center.x, 0.0);
                    }
                    Situation::Fo => assert_eq!(e.target.1, Pose2::new(0.0, 0.0, 0.0)),
                }
            }
        }
        // Same seed and index, same episode; another index, another.
        let a = sample_episode(Situation::No, 0.0, &robot, &mut episode_rng(5, 3));
        let b = sample_episode(Situation::No, 0.0, &robot, &mut episode_rng(5, 3));
        let c = sample_episode(Situation::No, 0.0, &robot, &mut episode_rng(5, 4));
        assert_eq!(a, b);
        assert_ne!(a, c);
    }

    /// FO's ball follows the foot length: Sigmaban's stays at 0.3 m, and for the NAO-like
    /// robot's longer foot the 0.25 m ball cuts the toe without blocking the target.
    #[test]
    fn fo_ball_follows_the_foot_length() {
        let sig = RobotConfig::default();
        assert_eq!(
            obstacle_for(Situation::Fo, 0.25, &sig),
            Some(Circle::new(0.3, 0.0, 0.25))
        );
        let nao = RobotConfig::from_toml_file(std::path::Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/configs/robots/nao-like.toml"
        )))
        .unwrap();
        let target = Pose2::new(0.0, 0.0, 0.0);
        let at_03 = Circle::new(0.3, 0.0, 0.25);
        assert!(crate::env::target_blocked(target, &nao, &at_03));
        let o = obstacle_for(Situation::Fo, 0.25, &nao).unwrap();
        assert!(!crate::env::target_blocked(target, &nao, &o));
        assert!(foot_collides(
            target,
            nao.foot_length,
            nao.foot_width,
            &o,
            CollisionModel::Exact
        ));
    }
}
