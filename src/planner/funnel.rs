//! The target's funnel: footsteps from which the target is a few steps away, found by
//! searching *backwards* from it.
//!
//! Some targets can only be stepped onto from a narrow set of stances: beside an
//! obstacle that flanks the target, the last footstep of the other foot has a few
//! centimetres to stand on, and the step before it as little. A forward search (the
//! actor's roll-outs, the lattice search with its 2.5 cm cells and 5 × 5 × 5 steps)
//! rarely lands in that keyhole, and then finds no plan although one exists (measured:
//! two of the NAO-like robot's 800 CLUTTER scenes, where the roll-outs circled
//! centimetres from the target and the lattice search and ARA* found nothing in 30 s).
//! Backwards, the keyhole is where the search starts: level 0 holds the target and poses
//! within the tolerances around it, level `k + 1` the clear footsteps of the other foot
//! from which one feasible step lands on a footstep of level `k`, for a dense,
//! deterministic sample of the steps (a Kronecker sequence over the action box, clipped
//! into the feasible set), merged per (1 cm, 1 cm, 0.04 rad, foot) cell. A forward
//! footstep that is one feasible step from any of them *joins* the funnel: its plan is
//! the forward footsteps, then the funnel's chain down to the target. Every chain step
//! is feasible by construction (the clip) and every chain footstep clear (checked), so a
//! joined plan is valid when its forward part is.

use super::{certify, Footstep};
use crate::env::sim;
use crate::geom::{wrap_angle, Foot, Pose2, Real};
use crate::robot::RobotConfig;
use crate::scene::{foot_collides_any, Scene};
use std::collections::{HashMap, HashSet};
use std::time::Instant;

/// Levels of the funnel (footsteps before the target).
pub(crate) const LEVELS: u16 = 8;
/// Most footsteps the funnel keeps.
const MAX_NODES: usize = 6_000;
/// Most steps sampled in all (each costs one collision test).
const MAX_SAMPLES: usize = 120_000;
/// Steps sampled per footstep of a level: at least, at most.
const SAMPLES_PER_NODE: (usize, usize) = (24, 600);
/// Share of the distance and angle tolerances within which level 0's landings lie (a
/// plan is reached within the tolerances; the margin keeps it so under rounding).
const LANDING_SHARE: Real = 0.98;
/// Stances the stance proof's subdivision adds to level 1, and its box budget.
const WITNESSES: usize = 48;
const WITNESS_BOXES: usize = 150_000;
/// The keyhole search, when level 1 is still empty: the same subdivision resumed, to
/// this many more witnesses or this many boxes in all. Measured (Xeon, one core): the
/// NAO-like CLUTTER scene 89 of seed 7 finds its first witness after 42 ms, 8 after
/// 80 ms (48 after 137 ms: more witnesses did not make its plan shorter, and the
/// whole plan must fit the first-plan deadline, 180 ms at the default budget).
const KEYHOLE: (usize, usize) = (8, 4_000_000);
/// Share of the tolerances within which a witness's landing may lie (an exact pose, kept
/// this far inside so that the f32 "reached" holds: its error is about 1e-6 relative).
const WITNESS_LANDING_SHARE: Real = 0.999;
/// Merge cells: position (m) and heading (rad).
const CELL_XY: Real = 0.01;
const CELL_TH: Real = 0.04;

#[derive(Debug, Clone, Copy)]
struct Node {
    foot: Foot,
    pose: Pose2,
    level: u16,
    /// The footstep of level `level − 1` this one steps onto (`u32::MAX` at level 0).
    next: u32,
}

/// Footsteps from which the target is a few feasible steps away (module docs).
#[derive(Debug, Clone)]
pub(crate) struct Funnel {
    nodes: Vec<Node>,
    /// Node indices by position cell of side `reach`.
    cells: HashMap<(i64, i64), Vec<u32>, crate::search::ara::FxBuild>,
    /// The most a step moves the swing foot from its neutral place (m).
    reach: Real,
}

/// The `k`-th point of the R3 Kronecker sequence in `[-1, 1]³` (well spread for any
/// number of points; deterministic).
fn kronecker(k: usize) -> [Real; 3] {
    const G: Real = 1.220_744_084_605_759_5; // the plastic number's cube root: x³ = x + 1
    let a = [1.0 / G, 1.0 / (G * G), 1.0 / (G * G * G)];
    std::array::from_fn(|i| 2.0 * (0.5 + k as Real * a[i]).fract() - 1.0)
}

/// The pose of a `foot` support from which real displacement `d` lands the other foot on
/// `landing` (the inverse of [`sim::place_foot`]).
pub(crate) fn stance_for(robot: &RobotConfig, landing: Pose2, foot: Foot, d: [Real; 3]) -> Pose2 {
    let theta = wrap_angle(landing.theta - d[2]);
    let (s, c) = theta.sin_cos();
    let (u, v) = (d[0], d[1] + foot.sigma() * robot.feet_spacing);
    Pose2::new(
        landing.x - (c * u - s * v),
        landing.y - (s * u + c * v),
        theta,
    )
}

/// The landing poses of level 0: the target, then a 9 × 9 × 5 grid of poses within
/// [`LANDING_SHARE`] of the tolerances around it, each kept when clear.
pub(crate) fn target_landings(robot: &RobotConfig, scene: &Scene) -> Vec<Pose2> {
    let (dt, at) = (
        LANDING_SHARE * robot.distance_tolerance,
        LANDING_SHARE * robot.angle_tolerance(),
    );
    let mut out = vec![scene.target.1];
    for i in -4i32..=4 {
        for j in -4i32..=4 {
            for k in -2i32..=2 {
                let (u, v) = (dt * Real::from(i) / 4.0, dt * Real::from(j) / 4.0);
                if (i, j, k) == (0, 0, 0) || u.hypot(v) > dt + 1e-12 {
                    continue;
                }
                out.push(
                    scene
                        .target
                        .1
                        .compose(Pose2::new(u, v, at * Real::from(k) / 2.0)),
                );
            }
        }
    }
    out.retain(|g| !foot_collides_any(robot, *g, &scene.circles, &scene.polygons));
    out
}

impl Funnel {
    /// Searches backwards from the target for up to [`LEVELS`] levels (fewer when the
    /// node or sample cap, or `deadline`, comes first). Deterministic without a deadline.
    pub(crate) fn build(
        robot: &RobotConfig,
        clip: &sim::StepClip,
        scene: &Scene,
        deadline: Option<Instant>,
    ) -> Self {
        let (lo, hi) = clip.geometry().bounds();
        let [ex, ey, _] = certify::extents(lo, hi);
        let reach = ex.hypot(ey).max(1e-3);
        let (_, box_hi) = robot.action_box();
        let key = |f: Foot, p: Pose2| {
            (
                (p.x / CELL_XY).round() as i64,
                (p.y / CELL_XY).round() as i64,
                (wrap_angle(p.theta) / CELL_TH).round() as i64,
                f == Foot::Left,
            )
        };
        let mut seen: HashSet<_, crate::search::ara::FxBuild> = HashSet::default();
        let mut nodes: Vec<Node> = Vec::new();
        for g in target_landings(robot, scene) {
            if seen.insert(key(scene.target.0, g)) {
                nodes.push(Node {
                    foot: scene.target.0,
                    pose: g,
                    level: 0,
                    next: u32::MAX,
                });
            }
        }
        let mut frontier: Vec<u32> = (0..nodes.len() as u32).collect();
        // Level 1 from the stance proof's subdivision too: where the stances are a
        // keyhole (a landing near the tolerances' edge, one narrow step) the sample of
        // steps below misses them; the subdivision finds them (coarse to fine). A
        // witness is an exact clear stance and landing: its landing may lie up to
        // WITNESS_LANDING_SHARE of the tolerances from the target.
        // One subdivision, resumed where the keyhole needs more boxes.
        let mut stances = certify::StanceSearch::new(robot, clip.geometry(), scene);
        let mut add_witnesses = |nodes: &mut Vec<Node>,
                                 seen: &mut HashSet<_, crate::search::ara::FxBuild>,
                                 (max, max_boxes): (usize, usize)| {
            let mut level1 = Vec::new();
            let found = stances.witnesses(max, max_boxes, deadline);
            for (q, g) in found {
                let near = (g.position() - scene.target.1.position()).norm()
                    < WITNESS_LANDING_SHARE * robot.distance_tolerance
                    && wrap_angle(g.theta - scene.target.1.theta).abs()
                        < WITNESS_LANDING_SHARE * robot.angle_tolerance();
                if !near || !seen.insert(key(scene.target.0.other(), q)) {
                    continue;
                }
                nodes.push(Node {
                    foot: scene.target.0,
                    pose: g,
                    level: 0,
                    next: u32::MAX,
                });
                nodes.push(Node {
                    foot: scene.target.0.other(),
                    pose: q,
                    level: 1,
                    next: (nodes.len() - 1) as u32,
                });
                level1.push((nodes.len() - 1) as u32);
            }
            level1
        };
        let mut witnesses = add_witnesses(&mut nodes, &mut seen, (WITNESSES, WITNESS_BOXES));
        let mut samples = 0usize;
        let mut seq = 0usize;
        'levels: for level in 1..=LEVELS {
            if frontier.is_empty() {
                break;
            }
            let levels_left = usize::from(LEVELS - level + 1);
            let per = ((MAX_SAMPLES - samples) / levels_left / frontier.len())
                .clamp(SAMPLES_PER_NODE.0, SAMPLES_PER_NODE.1);
            let mut next = if level == 1 {
                std::mem::take(&mut witnesses)
            } else {
                Vec::new()
            };
            for &n in &frontier {
                if samples >= MAX_SAMPLES
                    || nodes.len() >= MAX_NODES
                    || deadline.is_some_and(|d| Instant::now() >= d)
                {
                    break 'levels;
                }
                let Node { foot, pose, .. } = nodes[n as usize];
                let support = foot.other();
                for _ in 0..per {
                    let u = kronecker(seq);
                    seq += 1;
                    samples += 1;
                    let d = clip.clip(support, std::array::from_fn(|k| u[k] * box_hi[k]));
                    let q = stance_for(robot, pose, support, d);
                    if foot_collides_any(robot, q, &scene.circles, &scene.polygons)
                        || !seen.insert(key(support, q))
                    {
                        continue;
                    }
                    nodes.push(Node {
                        foot: support,
                        pose: q,
                        level,
                        next: n,
                    });
                    next.push((nodes.len() - 1) as u32);
                }
            }
            if level == 1 && next.is_empty() {
                // A keyhole the first witness search and the samples both missed: search
                // on, to a larger budget (and the deadline).
                next = add_witnesses(&mut nodes, &mut seen, KEYHOLE);
            }
            frontier = next;
        }
        let mut cells: HashMap<(i64, i64), Vec<u32>, crate::search::ara::FxBuild> =
            HashMap::default();
        for (i, n) in nodes.iter().enumerate() {
            cells
                .entry((
                    (n.pose.x / reach).floor() as i64,
                    (n.pose.y / reach).floor() as i64,
                ))
                .or_default()
                .push(i as u32);
        }
        Self {
            nodes,
            cells,
            reach,
        }
    }

    /// Footsteps in the funnel (level 0 included).
    #[cfg(test)]
    pub(crate) fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Footsteps of level `level`.
    #[cfg(test)]
    pub(crate) fn level_len(&self, level: u16) -> usize {
        self.nodes.iter().filter(|n| n.level == level).count()
    }

    /// The funnel footstep of the fewest levels that one feasible step from `from` lands
    /// on (its level and index), if any.
    pub(crate) fn join(
        &self,
        robot: &RobotConfig,
        clip: &sim::StepClip,
        from: Footstep,
    ) -> Option<(u16, u32)> {
        let (s, c) = from.pose.theta.sin_cos();
        let off = from.foot.sigma() * robot.feet_spacing;
        // The swing foot's neutral place: every feasible landing is within `reach` of it.
        let (nx, ny) = (from.pose.x - s * off, from.pose.y + c * off);
        let (cx, cy) = (
            (nx / self.reach).floor() as i64,
            (ny / self.reach).floor() as i64,
        );
        let mut best: Option<(u16, u32)> = None;
        for i in cx - 1..=cx + 1 {
            for j in cy - 1..=cy + 1 {
                let Some(v) = self.cells.get(&(i, j)) else {
                    continue;
                };
                for &k in v {
                    let n = &self.nodes[k as usize];
                    if n.foot == from.foot
                        || best.is_some_and(|b| b <= (n.level, k))
                        || (n.pose.x - nx).hypot(n.pose.y - ny) > self.reach + 1e-9
                    {
                        continue;
                    }
                    let d = sim::displacement_between(robot, from.pose, from.foot, n.pose);
                    if clip.feasible(from.foot, d, 0.0) {
                        best = Some((n.level, k));
                    }
                }
            }
        }
        best
    }

    /// The chain from funnel footstep `k` down to the target landing (both included).
    pub(crate) fn chain(&self, mut k: u32) -> Vec<Footstep> {
        let mut out = Vec::new();
        while k != u32::MAX {
            let n = &self.nodes[k as usize];
            out.push(Footstep {
                foot: n.foot,
                pose: n.pose,
            });
            k = n.next;
        }
        out
    }

    /// The positions of the funnel's footsteps of the target's other foot (the stances
    /// a forward search should head for).
    pub(crate) fn stance_positions(&self, foot: Foot) -> Vec<crate::geom::Vec2> {
        self.nodes
            .iter()
            .filter(|n| n.foot == foot)
            .map(|n| n.pose.position())
            .collect()
    }

    /// Joins a forward attempt (which may stop short or collide): over its valid prefix
    /// (clear footsteps, feasible steps), the join that gives the fewest steps in all;
    /// the plan is the prefix to that footstep, then the funnel's chain.
    pub(crate) fn join_attempt(
        &self,
        robot: &RobotConfig,
        clip: &sim::StepClip,
        scene: &Scene,
        attempt: &[Footstep],
    ) -> Option<Vec<Footstep>> {
        let mut best: Option<(usize, usize, u32)> = None;
        for (i, f) in attempt.iter().enumerate() {
            if i > 0 {
                let p = attempt[i - 1];
                if f.foot != p.foot.other()
                    || !f.pose.is_finite()
                    || !clip.feasible(
                        p.foot,
                        sim::displacement_between(robot, p.pose, p.foot, f.pose),
                        1e-9,
                    )
                    || foot_collides_any(robot, f.pose, &scene.circles, &scene.polygons)
                {
                    break;
                }
            }
            if best.is_some_and(|b| b.0 <= i + 1) {
                break;
            }
            if let Some((level, k)) = self.join(robot, clip, *f) {
                let total = i + 1 + usize::from(level);
                if best.is_none_or(|b| total < b.0) {
                    best = Some((total, i, k));
                }
            }
        }
        let (_, i, k) = best?;
        let mut plan = attempt[..=i].to_vec();
        plan.extend(self.chain(k));
        Some(plan)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Circle;
    use crate::planner::check_footsteps;

    fn keyhole_scene() -> Scene {
        // A ball beside the target.
        Scene {
            start: (Foot::Left, Pose2::new(-1.0, 0.2, 0.0)),
            target: (Foot::Right, Pose2::new(0.0, 0.0, 0.0)),
            circles: vec![Circle::new(0.05, -0.2, 0.15)],
            polygons: vec![],
        }
    }

    #[test]
    fn kronecker_points_spread_over_the_cube() {
        let mut octants = [0usize; 8];
        for k in 0..800 {
            let u = kronecker(k);
            assert!(u.iter().all(|x| (-1.0..=1.0).contains(x)));
            let o = usize::from(u[0] > 0.0)
                | usize::from(u[1] > 0.0) << 1
                | usize::from(u[2] > 0.0) << 2;
            octants[o] += 1;
        }
        // 100 per octant for a uniform spread.
        assert!(
            octants.iter().all(|&n| (85..=115).contains(&n)),
            "{octants:?}"
        );
    }

    #[test]
    fn every_chain_is_clear_feasible_and_ends_on_the_target() {
        let robot = RobotConfig::default();
        let clip = sim::StepClip::new(&robot);
        let scene = keyhole_scene();
        let f = Funnel::build(&robot, &clip, &scene, None);
        // It goes back several levels (until its node cap).
        assert!(f.level_len(0) > 1 && f.level_len(2) > 0, "{}", f.len());
        assert!(f.len() <= MAX_NODES + SAMPLES_PER_NODE.1);
        for k in (0..f.len() as u32).step_by(37) {
            let chain = f.chain(k);
            assert_eq!(chain.len(), usize::from(f.nodes[k as usize].level) + 1);
            let end = chain[chain.len() - 1];
            assert_eq!(end.foot, scene.target.0);
            assert!(
                (end.pose.position() - scene.target.1.position()).norm() < robot.distance_tolerance
            );
            // A chain is a plan from its first footstep, with every footstep but the
            // first checked; check the first too.
            assert!(check_footsteps(&robot, &chain, &scene.circles, &scene.polygons).is_empty());
            assert!(!foot_collides_any(
                &robot,
                chain[0].pose,
                &scene.circles,
                &scene.polygons
            ));
        }
    }

    #[test]
    fn a_joined_attempt_is_a_valid_plan_to_the_target() {
        let robot = RobotConfig::default();
        let clip = sim::StepClip::new(&robot);
        let scene = keyhole_scene();
        let f = Funnel::build(&robot, &clip, &scene, None);
        // An attempt that walks straight at the target and stops 0.2 m short of it.
        let mut attempt = vec![Footstep {
            foot: scene.start.0,
            pose: scene.start.1,
        }];
        while attempt.last().unwrap().pose.x < -0.2 {
            let l = *attempt.last().unwrap();
            let d = clip.clip(l.foot, [0.04, 0.0, 0.0]);
            let (s, c) = l.pose.theta.sin_cos();
            attempt.push(Footstep {
                foot: l.foot.other(),
                pose: sim::place_foot(&robot, l.pose, s, c, l.foot, d),
            });
        }
        let plan = f
            .join_attempt(&robot, &clip, &scene, &attempt)
            .expect("joins");
        assert!(check_footsteps(&robot, &plan, &scene.circles, &scene.polygons).is_empty());
        assert_eq!(plan[0].pose, scene.start.1);
        let end = plan[plan.len() - 1];
        assert_eq!(end.foot, scene.target.0);
        assert!(
            (end.pose.position() - scene.target.1.position()).norm() < robot.distance_tolerance
        );
        // The join is at the footstep nearest to the target the prefix allows: no
        // earlier footstep of the attempt gives fewer steps.
        assert!(plan.len() <= attempt.len() + usize::from(LEVELS) + 1);
    }

    #[test]
    fn an_attempt_far_from_the_funnel_does_not_join() {
        let robot = RobotConfig::default();
        let clip = sim::StepClip::new(&robot);
        let scene = keyhole_scene();
        let f = Funnel::build(&robot, &clip, &scene, None);
        let far = [Footstep {
            foot: Foot::Left,
            pose: Pose2::new(-3.0, 2.0, 1.0),
        }];
        assert!(f.join_attempt(&robot, &clip, &scene, &far).is_none());
    }
}
