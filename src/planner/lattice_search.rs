//! The anytime planner's last resort: weighted best-first search over a footstep
//! lattice with an exact final step (see [`super::anytime`] for its search space).

use super::funnel::{stance_for, Funnel};
use super::guide::{Field, Guide};
use super::{action_lattice, Footstep, Planner};
use crate::env::sim;
use crate::geom::{wrap_angle, Foot, Pose2, Real};
use crate::scene::{foot_collides_any, Scene};
use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashSet};
use std::time::{Duration, Instant};

/// Cell sizes of the closed set: position (m) and heading (rad).
const CELL_XY: Real = 0.025;
const CELL_TH: Real = 7.5 * std::f64::consts::PI / 180.0;
/// Weight of the cost-to-go (weighted A*).
const WEIGHT: Real = 3.0;
/// Most nodes expanded.
pub(crate) const MAX_EXPANSIONS: usize = 400_000;

/// How a lattice search ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum LatticeEnd {
    /// A plan was found.
    Found,
    /// The whole space (within the step cap) was explored: no plan in it.
    Exhausted,
    /// The expansion cap ([`MAX_EXPANSIONS`]) was reached first.
    Capped,
    /// The time given ran out first.
    OutOfTime,
}

struct Node {
    foot: Foot,
    pose: Pose2,
    g: u32,
    parent: u32,
}

impl Planner {
    /// Searches the lattice; returns the plan found, if any, and how the search ended.
    pub(crate) fn lattice_search(
        &self,
        scene: &Scene,
        max_steps: usize,
        time: Option<Duration>,
        funnel: Option<&Funnel>,
    ) -> (Option<Vec<Footstep>>, LatticeEnd) {
        let t0 = Instant::now();
        let robot = &self.robot;
        // No plan within the cap from here (a proven bound, obstacles aside): prune —
        // before any field is built.
        let bound = super::StepBound::new(robot, self.clip.geometry());
        if bound.steps(scene.start, scene.target) > max_steps {
            return (None, LatticeEnd::Exhausted);
        }
        let margin = 1.5;
        let (lo, hi) = scene.planning_bounds(margin);
        let scale = self.scale;
        let mut steps: Vec<[Real; 3]> = Vec::new();
        for u in action_lattice(5) {
            let d = self
                .clip
                .geometry()
                .clip_feasible(std::array::from_fn(|k| u[k] * scale[k]));
            if !steps
                .iter()
                .any(|s| (0..3).all(|k| (s[k] - d[k]).abs() < 1e-9))
            {
                steps.push(d);
            }
        }
        // `steps` are canonical (a right support foot's); a left support foot takes their
        // mirror images. A set symmetric under the mirror (Sigmaban's ellipsoid) keeps
        // the same list, in the same order, for both feet.
        let mirrored: Vec<[Real; 3]> = steps.iter().map(|d| sim::mirror(Foot::Left, *d)).collect();
        let symmetric = mirrored.iter().all(|m| {
            steps
                .iter()
                .any(|d| (0..3).all(|k| (d[k] - m[k]).abs() < 1e-9))
        });
        let left_steps = if symmetric { steps.clone() } else { mirrored };
        let steps_of = |f: Foot| if f == Foot::Left { &left_steps } else { &steps };
        // The target, then poses within 80 % of the tolerances around it.
        let (dt, at) = (
            0.8 * robot.distance_tolerance,
            0.8 * robot.angle_tolerance(),
        );
        let mut goals = vec![scene.target.1];
        for (u, v, w) in [
            (dt, 0.0, 0.0),
            (-dt, 0.0, 0.0),
            (0.0, dt, 0.0),
            (0.0, -dt, 0.0),
            (0.0, 0.0, at),
            (0.0, 0.0, -at),
            (0.7 * dt, 0.7 * dt, 0.0),
            (0.7 * dt, -0.7 * dt, 0.0),
            (-0.7 * dt, 0.7 * dt, 0.0),
            (-0.7 * dt, -0.7 * dt, 0.0),
        ] {
            goals.push(scene.target.1.compose(Pose2::new(u, v, w)));
        }
        let stride = robot.max_forward.max(1e-3);
        let rot = robot.max_rotation().max(1e-3);
        let target = scene.target;
        // The stances: clear footsteps of the other foot from which one lattice step
        // lands on a goal. The cost-to-go is the geodesic distance to the nearest stance
        // (beside a target that an obstacle flanks, only one side can be stood on), or
        // to the target itself when no stance is clear.
        let stance_foot = target.0.other();
        let mut stances = Vec::new();
        for g in &goals {
            for d in steps_of(stance_foot) {
                let q = stance_for(robot, *g, stance_foot, *d);
                if !foot_collides_any(robot, q, &scene.circles, &scene.polygons) {
                    stances.push(q.position());
                }
            }
        }
        if let Some(fu) = funnel {
            // The funnel's stances: a keyhole target's only approach.
            stances.extend(fu.stance_positions(stance_foot));
        }
        if stances.is_empty() {
            stances.push(target.1.position());
        }
        let field = |inflate: Real| {
            let f = Field {
                circles: &scene.circles,
                polygons: &scene.polygons,
                bounds: (lo, hi),
                margin,
                h: 0.05,
                inflate,
            };
            Guide::new_multi(&stances, &f)
        };
        let guide = field(0.5 * robot.foot_width);
        // The same field with the obstacles grown by half the biped's narrowest width
        // (`guide::body_half_width`): where it reaches, it is the cost-to-go, so that a
        // slot only a point fits does not hold the search at its mouth (with a 13 cm
        // gap in a 6 m wall, 400 000 expansions went to the gap and none round the
        // wall); where it does not (a target in a tight spot), the plain field.
        let body = field(super::guide::body_half_width(robot, self.clip.geometry()));
        let h = |p: Pose2| {
            let d = match body.distance(p.position()) {
                d if d.is_finite() => d,
                _ => guide.distance(p.position()),
            };
            let a = (wrap_angle(p.theta - target.1.theta).abs() - rot).max(0.0);
            (d / stride).max(a / rot) + 1.0
        };
        let key = |f: Foot, p: Pose2| {
            (
                (p.x / CELL_XY).round() as i64,
                (p.y / CELL_XY).round() as i64,
                (wrap_angle(p.theta) / CELL_TH).round() as i64,
                f == Foot::Left,
            )
        };
        let in_box = |p: Pose2| {
            p.x >= lo.x - margin
                && p.x <= hi.x + margin
                && p.y >= lo.y - margin
                && p.y <= hi.y + margin
        };
        let mut nodes = vec![Node {
            foot: scene.start.0,
            pose: scene.start.1,
            g: 0,
            parent: u32::MAX,
        }];
        // Hashed with ARA*'s Fx hasher: the closed set is the search's hot path (two
        // lookups per successor, 125 successors per expansion), where SipHash took 7 %.
        let mut closed: HashSet<_, crate::search::ara::FxBuild> = HashSet::default();
        let mut heap = BinaryHeap::new();
        heap.push(Reverse((ord(WEIGHT * h(scene.start.1)), 0u32)));
        let rebuild = |nodes: &[Node], mut k: u32, last: Option<Footstep>| {
            let mut out = Vec::new();
            if let Some(l) = last {
                out.push(l);
            }
            while k != u32::MAX {
                let n = &nodes[k as usize];
                out.push(Footstep {
                    foot: n.foot,
                    pose: n.pose,
                });
                k = n.parent;
            }
            out.reverse();
            out
        };
        // An expansion tests 125 successors against every obstacle: in a crowded scene
        // only against those within a step's reach (`Near`), and the clock is read at
        // every expansion (256 of them among 4 096 pebbles took a quarter of a second).
        let check_every = if crate::scene::Near::crowded(scene.obstacle_count()) {
            1
        } else {
            256
        };
        let mut near = crate::scene::Near::new(&scene.circles, &scene.polygons);
        let mut placed: Vec<Pose2> = Vec::with_capacity(steps.len());
        let mut expansions = 0;
        while let Some(Reverse((_, k))) = heap.pop() {
            let (foot, pose, g) = {
                let n = &nodes[k as usize];
                (n.foot, n.pose, n.g)
            };
            if !closed.insert(key(foot, pose)) {
                continue;
            }
            expansions += 1;
            if expansions > MAX_EXPANSIONS {
                return (None, LatticeEnd::Capped);
            }
            if expansions % check_every == 0 && time.is_some_and(|t| t0.elapsed() >= t) {
                return (None, LatticeEnd::OutOfTime);
            }
            if g as usize >= max_steps {
                continue;
            }
            // A step into the target's funnel (its chain ends on the target).
            if let Some(fu) = funnel {
                let here = Footstep { foot, pose };
                // The chain from a footstep of level `l` is `l` steps after the join.
                let within = |l: u16| g as usize + 1 + usize::from(l) <= max_steps;
                if let Some((_, j)) = fu.join(robot, &self.clip, here).filter(|&(l, _)| within(l)) {
                    let mut plan = rebuild(&nodes, k, None);
                    plan.extend(fu.chain(j));
                    return (Some(plan), LatticeEnd::Found);
                }
            }
            // A final step onto the target, or onto a pose within 80 % of the
            // tolerances (a target between obstacles may be reachable only off-centre).
            if foot.other() == target.0 {
                let geo = self.clip.geometry();
                let sg = foot.sigma();
                for g in &goals {
                    let d = sim::displacement_between(robot, pose, foot, *g);
                    if geo.feasible([d[0], sg * d[1], sg * d[2]], 0.0)
                        && !foot_collides_any(robot, *g, &scene.circles, &scene.polygons)
                    {
                        let last = Footstep {
                            foot: target.0,
                            pose: *g,
                        };
                        return (Some(rebuild(&nodes, k, Some(last))), LatticeEnd::Found);
                    }
                }
            }
            let (s, c) = pose.theta.sin_cos();
            placed.clear();
            placed.extend(
                steps_of(foot)
                    .iter()
                    .map(|d| sim::place_foot(robot, pose, s, c, foot, *d)),
            );
            let at = pose.position();
            near.gather(robot, at, || {
                placed
                    .iter()
                    .map(|p| (p.position() - at).norm())
                    .fold(0.0, Real::max)
            });
            for &p in &placed {
                let f = foot.other();
                if !in_box(p)
                    || g as usize + 1 + bound.steps((f, p), target) > max_steps
                    || closed.contains(&key(f, p))
                    || near.foot_collides(robot, p)
                {
                    continue;
                }
                let mut hv = h(p);
                if !hv.is_finite() {
                    // Off the guide's field (e.g. a foot close to an obstacle): the
                    // straight-line distance keeps the search complete.
                    hv = (target.1.position() - p.position()).norm() / stride + 10.0;
                }
                nodes.push(Node {
                    foot: f,
                    pose: p,
                    g: g + 1,
                    parent: k,
                });
                let idx = (nodes.len() - 1) as u32;
                heap.push(Reverse((ord(Real::from(g + 1) + WEIGHT * hv), idx)));
            }
        }
        (None, LatticeEnd::Exhausted)
    }
}

/// Is there a clear footstep of the other foot from which one feasible step lands the
/// target foot on the target (or within 70 % of the tolerances around it)? A necessary
/// condition for any plan that ends on the target (the start excepted): when it fails,
/// no planner can reach the target. Tested on a dense sample: 15 × 15 × 15 actions over
/// the action box (clipped to the feasible set) from 5 × 5 × 3 landing poses; stops at
/// the first clear one (cheap whenever the target is open).
#[must_use]
pub fn has_clear_stance(robot: &crate::robot::RobotConfig, scene: &Scene) -> bool {
    let clip = sim::StepClip::new(robot);
    if scene.start.0 == scene.target.0.other() {
        // Already standing on the other foot: the start itself may be the stance.
        let d = sim::displacement_between(robot, scene.start.1, scene.start.0, scene.target.1);
        let sg = scene.start.0.sigma();
        if clip.geometry().feasible([d[0], sg * d[1], sg * d[2]], 1e-9) {
            return true;
        }
    }
    let foot = scene.target.0.other();
    let (dt, at) = (
        0.7 * robot.distance_tolerance,
        0.95 * robot.angle_tolerance(),
    );
    for gi in 0..5 {
        for gj in 0..5 {
            for gk in 0..3 {
                let g = scene.target.1.compose(Pose2::new(
                    dt * (Real::from(gi) - 2.0) / 2.0,
                    dt * (Real::from(gj) - 2.0) / 2.0,
                    at * (Real::from(gk) - 1.0),
                ));
                if foot_collides_any(robot, g, &scene.circles, &scene.polygons) {
                    continue;
                }
                for a in dense_actions(robot) {
                    let q = stance_for(robot, g, foot, clip.clip(foot, a));
                    if !foot_collides_any(robot, q, &scene.circles, &scene.polygons) {
                        return true;
                    }
                }
            }
        }
    }
    false
}

/// Is there a clear first step: a feasible displacement from the start support foot
/// whose footstep meets no obstacle? A necessary condition for any plan that is not
/// empty: when it fails the start is trapped (in the paper's FO episodes the start may
/// stand beside the ball so that every step of the other foot lands in it) and no
/// planner can leave it. Tested on the same dense sample as [`has_clear_stance`]:
/// 15 × 15 × 15 actions over the action box, clipped to the feasible set (about 0.14 of
/// the box per axis apart, so a narrower clear step between samples is not ruled out).
#[must_use]
pub fn has_clear_first_step(robot: &crate::robot::RobotConfig, scene: &Scene) -> bool {
    let clip = sim::StepClip::new(robot);
    let (foot, pose) = scene.start;
    let (s, c) = pose.theta.sin_cos();
    dense_actions(robot).any(|a| {
        let q = sim::place_foot(robot, pose, s, c, foot, clip.clip(foot, a));
        !foot_collides_any(robot, q, &scene.circles, &scene.polygons)
    })
}

/// The dense sample of [`has_clear_stance`] and [`has_clear_first_step`]: 15 × 15 × 15
/// raw actions spanning the action box (to be clipped into the feasible set).
fn dense_actions(robot: &crate::robot::RobotConfig) -> impl Iterator<Item = [Real; 3]> {
    let (_, hi) = robot.action_box();
    let n = 15;
    let v = move |i: usize| -1.0 + 2.0 * i as Real / (n - 1) as Real;
    (0..n * n * n).map(move |k| {
        [
            v(k / (n * n)) * hi[0],
            v(k / n % n) * hi[1],
            v(k % n) * hi[2],
        ]
    })
}

fn ord(v: Real) -> i64 {
    // Priorities to 1e-6 steps; ties broken by insertion order through the index.
    (v * 1e6) as i64
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::RobotConfig;

    #[test]
    fn a_target_flanked_where_the_other_foot_stands_has_no_stance() {
        use crate::geom::Circle;
        let robot = RobotConfig::default();
        // Right target foot facing +x; a ball 0.2 m to its left, where the left support
        // foot must stand to step onto it (CLUTTER seed 2 scene 19, mirrored).
        let mut s = Scene::new(
            (Foot::Left, Pose2::new(-1.0, 0.0, 0.0)),
            (Foot::Right, Pose2::new(0.0, 0.0, 0.0)),
        );
        assert!(has_clear_stance(&robot, &s));
        s.circles.push(Circle::new(-0.034, 0.25, 0.194));
        assert!(
            !s.foot_collides(&robot, s.target.1),
            "the target itself is clear"
        );
        assert!(!has_clear_stance(&robot, &s));
        // The same ball on the other side blocks nothing the left foot needs.
        s.circles[0] = Circle::new(-0.034, -0.25, 0.194);
        assert!(has_clear_stance(&robot, &s));
    }

    #[test]
    fn a_start_beside_the_ball_is_trapped() {
        use crate::geom::Circle;
        let robot = RobotConfig::default();
        // FO seed 2 scene 18: the left foot on the target's spot, turned 80° so that its
        // right side, where the right foot must land, faces the ball.
        let mut s = Scene::new(
            (Foot::Left, Pose2::new(0.0063, 0.0060, 1.4038)),
            (Foot::Right, Pose2::new(0.0, 0.0, 0.0)),
        );
        assert!(has_clear_first_step(&robot, &s));
        s.circles.push(Circle::new(0.3, 0.0, 0.25));
        assert!(
            !s.foot_collides(&robot, s.start.1),
            "the start itself is clear"
        );
        assert!(!has_clear_first_step(&robot, &s));
        // Turned the other way, the right foot steps away from the ball.
        s.start.1 = Pose2::new(0.0063, 0.0060, -1.4038);
        assert!(has_clear_first_step(&robot, &s));
    }

    #[test]
    fn lattice_plans_are_feasible_for_an_asymmetric_step_set() {
        use crate::geom::Circle;
        use crate::model::Model;
        // The NAO-like robot's set is not its own mirror image (the swing foot stays on
        // its side of the support foot): a left support foot needs the mirrored steps.
        let m =
            Model::load(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/nao-like"))
                .unwrap();
        let p = Planner::new(&m);
        for (start, target) in [
            (Pose2::new(0.0, 0.0, 0.0), Pose2::new(0.6, 0.25, 0.8)),
            (Pose2::new(0.2, -0.3, 2.0), Pose2::new(-0.4, 0.3, -1.0)),
        ] {
            let mut s = Scene::new((Foot::Left, start), (Foot::Right, target));
            s.circles.push(Circle::new(
                0.5 * (start.x + target.x),
                0.5 * (start.y + target.y),
                0.08,
            ));
            let (f, _) = p.lattice_search(&s, 200, None, None);
            let f = f.expect("a plan");
            let problems = super::super::check_footsteps(&p.robot, &f, &s.circles, &s.polygons);
            assert!(problems.is_empty(), "{problems:?}");
        }
    }

    /// A wall with a slot a point with the foot's half-width fits but two feet do not:
    /// the search goes round the wall instead of spending its expansions at the slot's
    /// mouth (before the body-width field it hit its cap there).
    #[test]
    fn the_lattice_goes_round_a_wall_whose_slot_is_too_narrow() {
        use crate::geom::{ConvexPolygon, Vec2};
        use crate::model::Model;
        let p = Planner::new(&Model::embedded().unwrap());
        let mut s = Scene::new(
            (Foot::Left, Pose2::new(-0.6, -0.35, 0.0)),
            (Foot::Left, Pose2::new(0.6, -0.35, 0.0)),
        );
        let wall = |y0: f64, y1: f64| {
            ConvexPolygon::new(vec![
                Vec2::new(0.03, y0),
                Vec2::new(0.2, y0),
                Vec2::new(0.2, y1),
                Vec2::new(0.03, y1),
            ])
            .unwrap()
        };
        s.polygons.push(wall(-3.0, -0.41));
        s.polygons.push(wall(-0.28, 3.0));
        let (f, end) = p.lattice_search(&s, 200, None, None);
        let f = f.unwrap_or_else(|| panic!("no plan: {end:?}"));
        let problems = super::super::check_footsteps(&p.robot, &f, &s.circles, &s.polygons);
        assert!(problems.is_empty(), "{problems:?}");
        // Round an end of the wall.
        assert!(f.iter().any(|x| x.pose.y.abs() > 3.0), "{}", f.len());
    }

    #[test]
    fn stance_for_inverts_the_step() {
        let robot = RobotConfig::default();
        let landing = Pose2::new(0.7, -0.3, 2.5);
        for foot in [Foot::Left, Foot::Right] {
            for d in [[0.05, -0.02, 0.2], [-0.03, 0.01, -0.3], [0.0, 0.0, 0.0]] {
                let q = stance_for(&robot, landing, foot, d);
                let (s, c) = q.theta.sin_cos();
                let p = sim::place_foot(&robot, q, s, c, foot, d);
                assert!((p.x - landing.x).abs() < 1e-12 && (p.y - landing.y).abs() < 1e-12);
                assert!(wrap_angle(p.theta - landing.theta).abs() < 1e-12);
            }
        }
    }
}
