//! The anytime planner's last resort: weighted best-first search over a footstep
//! lattice with an exact final step (see [`super::anytime`] for its search space).

use super::guide::Guide;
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
const MAX_EXPANSIONS: usize = 400_000;

struct Node {
    foot: Foot,
    pose: Pose2,
    g: u32,
    parent: u32,
}

impl Planner {
    /// Searches the lattice; returns the plan found, if any, and whether the whole space
    /// was explored.
    pub(crate) fn lattice_search(
        &self,
        scene: &Scene,
        max_steps: usize,
        time: Option<Duration>,
    ) -> (Option<Vec<Footstep>>, bool) {
        let t0 = Instant::now();
        let robot = &self.robot;
        let margin = 1.5;
        let (lo, hi) = scene.bounds();
        let guide = Guide::new(
            scene.target.1.position(),
            &scene.circles,
            &scene.polygons,
            (lo, hi),
            margin,
            0.05,
            0.5 * robot.foot_width,
        );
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
        let h = |p: Pose2| {
            let d = guide.distance(p.position());
            let a = wrap_angle(p.theta - target.1.theta).abs();
            (d / stride).max(a / rot)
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
        let mut closed = HashSet::new();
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
            if expansions > MAX_EXPANSIONS
                || (expansions % 256 == 0 && time.is_some_and(|t| t0.elapsed() >= t))
            {
                return (None, false);
            }
            if g as usize >= max_steps {
                continue;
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
                        return (Some(rebuild(&nodes, k, Some(last))), false);
                    }
                }
            }
            let (s, c) = pose.theta.sin_cos();
            for d in &steps {
                let p = sim::place_foot(robot, pose, s, c, foot, *d);
                let f = foot.other();
                if !in_box(p)
                    || closed.contains(&key(f, p))
                    || foot_collides_any(robot, p, &scene.circles, &scene.polygons)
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
        (None, true)
    }
}

fn ord(v: Real) -> i64 {
    // Priorities to 1e-6 steps; ties broken by insertion order through the index.
    (v * 1e6) as i64
}
