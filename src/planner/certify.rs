//! Proofs that a scene has no plan at all, whatever the planner: the start is trapped
//! (every feasible step from it lands on an obstacle), or the target cannot be stepped
//! onto (every footstep of the other foot from which one feasible step lands within the
//! tolerances of the target meets an obstacle).
//!
//! Both are claims about a continuum of footsteps, so they are proved by interval
//! subdivision over boxes of footstep poses `(x, y, θ)`, not by sampling. A box is
//! *done* when either
//! - every pose in it meets an obstacle: the foot's rectangle at the box's centre,
//!   shrunk on every side by the margin `m = ‖(hx, hy)‖ + ρ·hθ` (`h` the box's half
//!   sizes, `ρ` the foot's half-diagonal), meets one. Every footprint of the box
//!   contains that shrunk rectangle: a point of it moves by at most `m` from one pose of
//!   the box to another;
//! - or no pose in it is a feasible step: the displacements it would take fill a box
//!   whose gauge, bounded below ([`StepGeometry::gauge_lower_bound`]), exceeds 1, or
//!   every one of them puts the swing foot on the support foot
//!   ([`StepGeometry::self_collides_all_within`]);
//! - or (last steps) every landing of the box is outside the tolerances or meets an
//!   obstacle (the same shrunk-rectangle test on the landing's dimensions).
//!
//! A test that reads only dimensions the last halving did not touch is skipped: it
//! gave the parent's answer, "no". The landing and self-collision tests (session 11)
//! cut the time to the first witness at the NAO-like CLUTTER keyhole of seed 7, scene
//! 89, from 100 to 42 ms (Xeon, one core).
//!
//! Otherwise a box whose centre is a clear, feasible footstep is a witness (no proof:
//! [`Proof::Open`]); any other box is halved along its widest side (weighted: an angle
//! by how far it moves the foot), coarse to fine, down to [`MIN_HALF`] and
//! [`FIRST_STEP_BOXES`] or [`STANCE_BOXES`] boxes ([`Proof::Unknown`] past them). For
//! the target's stances the boxes span the stance and the landing within the
//! tolerances together (six dimensions). A proof is exact up to floating-point rounding
//! in the bounds (each widened by `1e-9`). Measured on generated scenes (Xeon, one
//! core): a first-step proof takes under 5 µs in 99 % of scenes (at most 0.2 ms), a
//! stance proof under 0.4 ms in 99 % (at most 18 ms); they run only where they can
//! matter (the first step before any search, the stances when nothing valid was found).

use crate::env::sim;
use crate::geom::{rect_circle_intersect_trig, wrap_angle, Pose2, Real};
use crate::robot::RobotConfig;
use crate::scene::{foot_collides_any, Scene};
use crate::stepset::StepGeometry;
use std::collections::VecDeque;
use std::time::Instant;

/// What a proof attempt found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Proof {
    /// Proved: no footstep of the kind exists.
    Blocked,
    /// A clear, feasible footstep of the kind exists (found).
    Open,
    /// Neither, within the proof's box budget ([`FIRST_STEP_BOXES`], [`STANCE_BOXES`]).
    Unknown,
}

/// Most boxes [`prove_first_step`] examines (about 14 ms, where a proof needs them all).
pub const FIRST_STEP_BOXES: usize = 100_000;
/// Most boxes [`prove_stance`] examines.
pub const STANCE_BOXES: usize = 100_000;
/// Boxes are not halved below this weighted half size (m); such a box left undecided
/// makes the result [`Proof::Unknown`].
pub const MIN_HALF: Real = 2.5e-4;
/// Slack added to every bound (rounding).
const SLACK: Real = 1e-9;

/// The box containing every step the plan checker accepts (gauge ≤ 1 + 1e-9), widened
/// by a millionth.
fn checked_bounds(geometry: &StepGeometry) -> ([Real; 3], [Real; 3]) {
    let (lo, hi) = geometry.gauge_bounds();
    (lo.map(|v| v * (1.0 + 1e-6)), hi.map(|v| v * (1.0 + 1e-6)))
}

/// The distance and angle tolerances, widened to cover the planner's "reached", judged
/// on the f32 observation: its distance is within a few f32 ulps, its angle the `acos`
/// of an f32 cosine (half an ulp is 2⁻²⁵: about `2⁻²⁵ / sin(at)` of angle, which a
/// relative widening does not cover for tolerances of a degree or two).
pub(crate) fn reached_tolerances(robot: &RobotConfig) -> (Real, Real) {
    let at = robot.angle_tolerance();
    (
        robot.distance_tolerance * (1.0 + 1e-5),
        ((at.cos() - 1e-6).max(-1.0)).acos() + 1e-9,
    )
}

/// A box of footstep poses `(x, y, θ)` (dimensions 0–2), and for [`prove_stance`] of
/// landing offsets from the target `(x, y, θ)` (dimensions 3–5): centre and half sizes.
#[derive(Debug, Clone, Copy)]
struct PoseBox {
    c: [Real; 6],
    h: [Real; 6],
    /// The dimension halved to make this box from its parent ([`ROOT`] for a root). A
    /// test that reads only the other dimensions gives the parent's answer, which was
    /// "no" (else the parent would not have been halved), so it is skipped.
    split: usize,
}

/// [`PoseBox::split`] of a root box.
const ROOT: usize = 6;

impl PoseBox {
    fn pose(&self) -> Pose2 {
        Pose2::new(self.c[0], self.c[1], self.c[2])
    }
}

/// The foot's half-diagonal `ρ`: the farthest a point of the foot is from its centre.
fn foot_radius(robot: &RobotConfig) -> Real {
    (0.5 * robot.foot_length).hypot(0.5 * robot.foot_width)
}

/// Per axis, the largest magnitude of a box `[lo, hi]`.
pub(crate) fn extents(lo: [Real; 3], hi: [Real; 3]) -> [Real; 3] {
    std::array::from_fn(|k| lo[k].abs().max(hi[k].abs()))
}

/// How far a point of the foot moves between a pose and any pose within half sizes
/// `h = (hx, hy, hθ)` of it: `‖(hx, hy)‖ + ρ·hθ`, `ρ` the foot's half-diagonal.
fn pose_margin(robot: &RobotConfig, h: &[Real]) -> Real {
    h[0].hypot(h[1]) + foot_radius(robot) * h[2] + SLACK
}

/// [`pose_margin`] of the box's footstep (dimensions 0–2).
fn box_margin(robot: &RobotConfig, b: &PoseBox) -> Real {
    pose_margin(robot, &b.h[..3])
}

/// The box `[d − (r, r, t), d + (r, r, t)]` of canonical steps within `r` in position
/// and `t` in turn of `d`.
fn step_box(d: [Real; 3], r: Real, t: Real) -> ([Real; 3], [Real; 3]) {
    (
        [d[0] - r, d[1] - r, d[2] - t],
        [d[0] + r, d[1] + r, d[2] + t],
    )
}

/// No canonical step of the box `(l, h)` is in the set: its gauge's lower bound exceeds
/// 1 (and the slack), and its turn's interval does not wrap round ±π (where no bound is
/// taken).
fn outside_set(geometry: &StepGeometry, (l, h): ([Real; 3], [Real; 3])) -> bool {
    l[2].abs().max(h[2].abs()) < std::f64::consts::PI
        && geometry.gauge_lower_bound(l, h) > 1.0 + SLACK
}

/// Does every footstep pose within `margin` of `pose` meet an obstacle (the rectangle
/// shrunk by `margin` on every side meets one)?
fn all_collide(robot: &RobotConfig, scene: &Scene, pose: Pose2, margin: Real) -> bool {
    let (l, w) = (
        robot.foot_length - 2.0 * margin,
        robot.foot_width - 2.0 * margin,
    );
    if l <= 0.0 || w <= 0.0 {
        return false;
    }
    let (s, c) = pose.theta.sin_cos();
    scene
        .circles
        .iter()
        .any(|o| rect_circle_intersect_trig(pose, s, c, l, w, o))
        || scene.polygons.iter().any(|p| {
            rect_circle_intersect_trig(pose, s, c, l, w, &p.bounding_circle())
                && p.foot_collides_trig(pose, s, c, l, w)
        })
}

/// The interval subdivision, coarse to fine, resumable: its queue of boxes still to
/// examine. [`Subdivision::run`]'s `infeasible(box, margin)` says no footstep of the box
/// is a feasible one of the kind, `witness(box)` that the box's centre is one (called on
/// clear centres only). A box is halved along the dimension whose half size, times
/// `weights`, is largest.
struct Subdivision {
    queue: VecDeque<PoseBox>,
    weights: [Real; 6],
    /// Boxes examined so far.
    boxes: usize,
    /// A box was left undecided (at [`MIN_HALF`]).
    undecided: bool,
    /// Witnesses found so far (this run and the earlier ones).
    found: usize,
}

impl Subdivision {
    fn new(root: PoseBox, weights: [Real; 6]) -> Self {
        Self {
            queue: VecDeque::from([root]),
            weights,
            boxes: 0,
            undecided: false,
            found: 0,
        }
    }

    /// Examines boxes until `max_boxes` in all (this call and the earlier ones), the
    /// `deadline`, `max_witnesses` new witnesses (pushed onto `witnesses`), or the queue's
    /// end. Open: a witness is known (from this run or an earlier one); Blocked: every
    /// box was decided and none is one.
    #[allow(clippy::too_many_arguments)]
    fn run(
        &mut self,
        robot: &RobotConfig,
        scene: &Scene,
        infeasible: impl Fn(&PoseBox, Real) -> bool,
        witness: impl Fn(&PoseBox) -> bool,
        witnesses: &mut Vec<PoseBox>,
        (max_witnesses, max_boxes): (usize, usize),
        deadline: Option<Instant>,
    ) -> Proof {
        let mut stopped = false;
        let mut new = 0;
        // The clock every 1 024 boxes; every box in a crowded scene, where a box tests
        // every obstacle (1 024 of them among 4 096 pebbles took tens of ms).
        let every = if crate::scene::Near::crowded(scene.obstacle_count()) {
            1
        } else {
            1024
        };
        while new < max_witnesses && !self.queue.is_empty() {
            if self.boxes >= max_boxes
                || (self.boxes % every == every - 1
                    && deadline.is_some_and(|d| Instant::now() >= d))
            {
                stopped = true;
                break;
            }
            let Some(b) = self.queue.pop_front() else {
                break;
            };
            self.boxes += 1;
            let margin = box_margin(robot, &b);
            if infeasible(&b, margin) {
                continue;
            }
            let pose = b.pose();
            // The footstep's poses (dimensions 0–2) are the parent's when a landing
            // dimension was halved.
            if (b.split < 3 || b.split == ROOT) && all_collide(robot, scene, pose, margin) {
                continue;
            }
            if !foot_collides_any(robot, pose, &scene.circles, &scene.polygons) && witness(&b) {
                witnesses.push(b);
                new += 1;
                self.found += 1;
                continue;
            }
            let sides: [Real; 6] = std::array::from_fn(|k| b.h[k] * self.weights[k]);
            let k = (0..6).fold(0, |a, k| if sides[k] > sides[a] { k } else { a });
            if sides[k] < MIN_HALF {
                // No proof any more: only witnesses are still sought (none found yet:
                // the boxes left are as fine, so stop).
                self.undecided = true;
                if self.found == 0 {
                    break;
                }
                continue;
            }
            let mut h = b.h;
            h[k] *= 0.5;
            for sgn in [-1.0, 1.0] {
                let mut c = b.c;
                c[k] += sgn * h[k];
                self.queue.push_back(PoseBox { c, h, split: k });
            }
        }
        if self.found > 0 {
            Proof::Open
        } else if self.undecided || stopped || !self.queue.is_empty() {
            Proof::Unknown
        } else {
            Proof::Blocked
        }
    }
}

/// No pose of the box is a feasible first step from `scene.start`: the displacements
/// its poses would take (within `‖(hx, hy)‖` and `hθ` of the centre's: the start is
/// exact) are all outside the step set, or all put the swing foot on the support foot.
fn first_step_infeasible(
    robot: &RobotConfig,
    geometry: &StepGeometry,
    scene: &Scene,
    b: &PoseBox,
    margin: Real,
) -> bool {
    let (foot, start) = scene.start;
    // The canonical step (the mirror flips `y` and `θ` for the left foot: the box
    // around it is symmetric, so it is the mirrored box).
    let d = sim::mirror(
        foot,
        sim::displacement_between(robot, start, foot, b.pose()),
    );
    let steps = step_box(d, b.h[0].hypot(b.h[1]) + SLACK, b.h[2] + SLACK);
    outside_set(geometry, steps) || geometry.self_collides_all_within(d, margin)
}

/// The canonical displacements of every step from a stance of the box onto a landing of
/// it (the target offset by the box's dimensions 3–5): the centre's, and how far the
/// others are from it in position (`r`) and turn (`t`). For a stance `q` and a landing
/// `g`, `d_θ = g_θ − q_θ` and `(d_x, d_y + off) = R(−q_θ)(g − q)`; the rotation moves
/// `g − q` by at most `‖g − q‖·hθ`.
fn stance_step(robot: &RobotConfig, scene: &Scene, b: &PoseBox) -> ([Real; 3], Real, Real) {
    let (tfoot, target) = scene.target;
    let foot = tfoot.other();
    let off = foot.sigma() * robot.feet_spacing;
    let q = b.pose();
    let g = target.position() + crate::geom::Vec2::new(b.c[3], b.c[4]);
    let w = g - q.position();
    let r_w = b.h[3].hypot(b.h[4]) + b.h[0].hypot(b.h[1]);
    let (s, c) = q.theta.sin_cos();
    let v = [
        c * w.x + s * w.y,
        -s * w.x + c * w.y - off,
        wrap_angle(target.theta + b.c[5] - q.theta),
    ];
    let r = r_w + w.norm() * b.h[2] + SLACK;
    let t = b.h[5] + b.h[2] + SLACK;
    (sim::mirror(foot, v), r, t)
}

/// [`stance_step`] as a box of canonical displacements.
fn stance_step_box(robot: &RobotConfig, scene: &Scene, b: &PoseBox) -> ([Real; 3], [Real; 3]) {
    let (d, r, t) = stance_step(robot, scene, b);
    step_box(d, r, t)
}

/// No (stance, landing) of the box is a clear, feasible last step to a reached landing:
/// the landings are all outside the tolerances `dt`, `at` or all meet an obstacle, or
/// the steps are all outside the set or all put the swing foot on the support foot.
fn stance_infeasible(
    robot: &RobotConfig,
    geometry: &StepGeometry,
    scene: &Scene,
    b: &PoseBox,
    (dt, at): (Real, Real),
) -> bool {
    let near = [
        (b.c[3].abs() - b.h[3]).max(0.0),
        (b.c[4].abs() - b.h[4]).max(0.0),
    ];
    if near[0].hypot(near[1]) >= dt || b.c[5].abs() - b.h[5] >= at {
        return true;
    }
    let (d, r, t) = stance_step(robot, scene, b);
    if outside_set(geometry, step_box(d, r, t)) {
        return true;
    }
    if geometry.self_collides_all_within(d, r + foot_radius(robot) * t) {
        return true;
    }
    if b.split < 3 {
        // The landings (dimensions 3–5) are the parent's.
        return false;
    }
    let target = scene.target.1;
    let landing = Pose2::new(target.x + b.c[3], target.y + b.c[4], target.theta + b.c[5]);
    all_collide(robot, scene, landing, pose_margin(robot, &b.h[3..]))
}

/// Is the start (maybe) already on the target, so that the empty plan reaches it?
/// Judged with the widened tolerances: "maybe" is enough to rule out a proof.
fn already_there(robot: &RobotConfig, scene: &Scene) -> bool {
    let (dt, at) = reached_tolerances(robot);
    let ((sf, s), (tf, t)) = (scene.start, scene.target);
    sf == tf
        && (s.position() - t.position()).norm() < dt
        && wrap_angle(s.theta - t.theta).abs() < at
}

/// Can the first step leave the start? [`Proof::Blocked`]: every feasible step of the
/// swing foot from `scene.start` lands on an obstacle (or on the support foot), and the
/// start is not already on the target, so no plan exists. "Feasible" is what the plan
/// checker accepts ([`crate::planner::check_plan`]: gauge ≤ 1 + 1e-9, clear of the
/// support foot), a superset of the steps the environment's clip executes.
/// [`Proof::Unknown`] for a scene whose numbers are not finite or out of range
/// ([`Scene::check_numbers`]).
#[must_use]
pub fn prove_first_step(robot: &RobotConfig, geometry: &StepGeometry, scene: &Scene) -> Proof {
    if scene.check_numbers().is_err() {
        // NaN, infinities, numbers out of range: nothing to prove (the planners refuse
        // such a scene with an error naming the number).
        return Proof::Unknown;
    }
    let (foot, start) = scene.start;
    if already_there(robot, scene) {
        // The empty plan needs no step.
        return Proof::Open;
    }
    let (lo, hi) = checked_bounds(geometry);
    // Landings lie within the set's bounds around the neutral place.
    let (s, c) = start.theta.sin_cos();
    let off = foot.sigma() * robot.feet_spacing;
    let [ex, ey, turn] = extents(lo, hi);
    let reach = ex.hypot(ey);
    let root = PoseBox {
        c: [
            start.x - s * off,
            start.y + c * off,
            start.theta,
            0.0,
            0.0,
            0.0,
        ],
        h: [reach, reach, turn, 0.0, 0.0, 0.0],
        split: ROOT,
    };
    let infeasible =
        |b: &PoseBox, margin: Real| first_step_infeasible(robot, geometry, scene, b, margin);
    let witness = |b: &PoseBox| {
        let d = sim::displacement_between(robot, start, foot, b.pose());
        geometry.feasible(sim::mirror(foot, d), 0.0)
    };
    Subdivision::new(root, [1.0, 1.0, foot_radius(robot), 0.0, 0.0, 0.0]).run(
        robot,
        scene,
        infeasible,
        witness,
        &mut Vec::new(),
        (1, FIRST_STEP_BOXES),
        None,
    )
}

/// Can the target be stepped onto? [`Proof::Blocked`]: every footstep of the other foot
/// from which one feasible step lands the target foot within the tolerances of the
/// target (distance and angle, as a plan is judged reached) meets an obstacle, and the
/// start is no such footstep, so no plan exists. The boxes span the stance and the
/// landing together (six dimensions). [`Proof::Unknown`] for a scene whose numbers are
/// not finite or out of range ([`Scene::check_numbers`]).
#[must_use]
pub fn prove_stance(robot: &RobotConfig, geometry: &StepGeometry, scene: &Scene) -> Proof {
    if scene.check_numbers().is_err() {
        return Proof::Unknown;
    }
    let mut search = StanceSearch::new(robot, geometry, scene);
    let proof = search.run(&mut Vec::new(), (1, STANCE_BOXES), None);
    let (start_foot, start) = scene.start;
    if proof == Proof::Blocked && start_foot == scene.target.0.other() {
        // The start may be the stance although it meets an obstacle (a start may): then
        // the one-step plan from it is not ruled out.
        let (dt, at) = search.tolerances;
        let d_box = stance_step_box(
            robot,
            scene,
            &PoseBox {
                c: [start.x, start.y, start.theta, 0.0, 0.0, 0.0],
                h: [0.0, 0.0, 0.0, dt, dt, at],
                split: ROOT,
            },
        );
        if !outside_set(geometry, d_box) {
            return Proof::Unknown;
        }
    }
    proof
}

/// [`prove_stance`]'s subdivision, kept to be resumed: clear stances from which one
/// feasible step lands within the tolerances of the target, with their landings, found
/// coarse to fine (so spread over the region). Where the stances are a keyhole a sample
/// of steps misses, these find it.
pub(crate) struct StanceSearch<'a> {
    robot: &'a RobotConfig,
    geometry: &'a StepGeometry,
    scene: &'a Scene,
    /// The tolerances, a little wider: the planner judges "reached" on the f32
    /// observation, whose rounding may accept a landing a hair beyond them.
    tolerances: (Real, Real),
    sub: Subdivision,
    /// The start is already on the target: nothing to search.
    there: bool,
}

impl<'a> StanceSearch<'a> {
    pub(crate) fn new(
        robot: &'a RobotConfig,
        geometry: &'a StepGeometry,
        scene: &'a Scene,
    ) -> Self {
        let target = scene.target.1;
        let (dt, at) = reached_tolerances(robot);
        let (lo, hi) = checked_bounds(geometry);
        // The stance is `g ∘ (neutral ∘ d)⁻¹`: within `dt + ‖(d_x, d_y + off)‖` of the
        // target.
        let [ex, ey, turn] = extents(lo, hi);
        let arm = ex.hypot(robot.feet_spacing + ey);
        // Metres per radian of the set, to weigh an angle's half size against a position's.
        let per_rad = hi[0].max(hi[1]) / hi[2].max(1e-6);
        let root = PoseBox {
            c: [target.x, target.y, target.theta, 0.0, 0.0, 0.0],
            h: [dt + arm, dt + arm, at + turn, dt, dt, at],
            split: ROOT,
        };
        Self {
            robot,
            geometry,
            scene,
            tolerances: (dt, at),
            sub: Subdivision::new(
                root,
                [
                    1.0,
                    1.0,
                    foot_radius(robot).max(arm + dt),
                    1.0,
                    1.0,
                    per_rad,
                ],
            ),
            there: already_there(robot, scene),
        }
    }

    /// Subdivides on to `max_boxes` boxes in all, the `deadline`, or `max` new
    /// witnesses, returned as (stance, landing).
    pub(crate) fn witnesses(
        &mut self,
        max: usize,
        max_boxes: usize,
        deadline: Option<Instant>,
    ) -> Vec<(Pose2, Pose2)> {
        let mut found = Vec::new();
        self.run(&mut found, (max, max_boxes), deadline);
        let target = self.scene.target.1;
        found
            .iter()
            .map(|b| {
                (
                    b.pose(),
                    Pose2::new(target.x + b.c[3], target.y + b.c[4], target.theta + b.c[5]),
                )
            })
            .collect()
    }

    fn run(
        &mut self,
        found: &mut Vec<PoseBox>,
        limits: (usize, usize),
        deadline: Option<Instant>,
    ) -> Proof {
        if self.there {
            // The empty plan.
            return Proof::Open;
        }
        let Self {
            robot,
            geometry,
            scene,
            tolerances,
            ..
        } = *self;
        let foot = scene.target.0.other();
        let target = scene.target.1;
        // A landing offset from the target that counts as reached, and is clear.
        let landing = |o: [Real; 3]| {
            let g = Pose2::new(target.x + o[0], target.y + o[1], target.theta + o[2]);
            (o[0].hypot(o[1]) < robot.distance_tolerance
                && o[2].abs() < robot.angle_tolerance()
                && !foot_collides_any(robot, g, &scene.circles, &scene.polygons))
            .then_some(g)
        };
        let infeasible =
            |b: &PoseBox, _margin: Real| stance_infeasible(robot, geometry, scene, b, tolerances);
        let witness = |b: &PoseBox| {
            landing([b.c[3], b.c[4], b.c[5]]).is_some_and(|g| {
                let d = sim::displacement_between(robot, b.pose(), foot, g);
                geometry.feasible(sim::mirror(foot, d), 0.0)
            })
        };
        self.sub
            .run(robot, scene, infeasible, witness, found, limits, deadline)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::{Circle, Foot};
    use crate::stepset::test_sets::{nao_asym, poly};

    fn geometry(robot: &RobotConfig) -> StepGeometry {
        StepGeometry::new(robot)
    }

    /// Dense sample of the step set: is any step from the start clear?
    fn sampled_first_step_clear(robot: &RobotConfig, scene: &Scene) -> bool {
        let (foot, start) = scene.start;
        let (s, c) = start.theta.sin_cos();
        checker_steps(robot, 25).into_iter().any(|d| {
            let q = sim::place_foot(robot, start, s, c, foot, sim::mirror(foot, d));
            !foot_collides_any(robot, q, &scene.circles, &scene.polygons)
        })
    }

    /// The steps the plan checker accepts (gauge ≤ 1 + 1e-9, clear of the support foot),
    /// canonical: an `n`³ grid over the set's box, plus the environment's clip of an
    /// `n`³ grid over the action box (its boundary), so both what the checker allows and
    /// what the environment executes are sampled.
    fn checker_steps(robot: &RobotConfig, n: usize) -> Vec<[Real; 3]> {
        let geo = geometry(robot);
        let (lo, hi) = geo.gauge_bounds();
        let v = |i: usize| i as Real / (n - 1) as Real;
        let mut out: Vec<[Real; 3]> = (0..n * n * n)
            .map(|k| {
                let u = [v(k / (n * n)), v(k / n % n), v(k % n)];
                std::array::from_fn(|a| lo[a] + (hi[a] - lo[a]) * u[a])
            })
            .filter(|d| geo.contains(*d, 1e-9) && !geo.self_collides(*d))
            .collect();
        let (_, box_hi) = robot.action_box();
        out.extend((0..n * n * n).map(|k| {
            let u = [v(k / (n * n)), v(k / n % n), v(k % n)];
            geo.clip_feasible(std::array::from_fn(|a| (2.0 * u[a] - 1.0) * box_hi[a]))
        }));
        out
    }

    /// Dense sample of landings within the tolerances (to 99 % of them) and steps: is
    /// any stance clear?
    fn sampled_stance_clear(robot: &RobotConfig, scene: &Scene) -> bool {
        let (tfoot, target) = scene.target;
        let foot = tfoot.other();
        let steps = checker_steps(robot, 13);
        let (dt, at) = (
            0.99 * robot.distance_tolerance,
            0.99 * robot.angle_tolerance(),
        );
        for i in 0..7 {
            for j in 0..7 {
                for k in 0..3 {
                    let o = [
                        dt * (Real::from(i) - 3.0) / 3.0,
                        dt * (Real::from(j) - 3.0) / 3.0,
                    ];
                    if o[0].hypot(o[1]) > dt {
                        continue;
                    }
                    let g = Pose2::new(
                        target.x + o[0],
                        target.y + o[1],
                        target.theta + at * (Real::from(k) - 1.0),
                    );
                    if foot_collides_any(robot, g, &scene.circles, &scene.polygons) {
                        continue;
                    }
                    let clear = steps.iter().any(|d| {
                        let q = crate::planner::funnel::stance_for(
                            robot,
                            g,
                            foot,
                            sim::mirror(foot, *d),
                        );
                        !foot_collides_any(robot, q, &scene.circles, &scene.polygons)
                    });
                    if clear {
                        return true;
                    }
                }
            }
        }
        false
    }

    /// A scene with a NaN or an infinity proves nothing (it once panicked in `clamp`).
    #[test]
    fn scenes_with_bad_numbers_prove_nothing() {
        let r = RobotConfig::default();
        let g = StepGeometry::try_new(&r).unwrap();
        for bad in [f64::NAN, f64::INFINITY, 1e300] {
            let mut s = Scene::new(
                (Foot::Left, Pose2::new(bad, 0.0, 0.0)),
                (Foot::Right, Pose2::new(1.0, 0.0, 0.0)),
            );
            s.circles.push(crate::geom::Circle::new(0.3, 0.0, 0.1));
            assert_eq!(prove_first_step(&r, &g, &s), Proof::Unknown, "{bad}");
            assert_eq!(prove_stance(&r, &g, &s), Proof::Unknown, "{bad}");
            std::mem::swap(&mut s.start, &mut s.target);
            s.target.1.y = bad;
            assert_eq!(prove_first_step(&r, &g, &s), Proof::Unknown, "{bad}");
            assert_eq!(prove_stance(&r, &g, &s), Proof::Unknown, "{bad}");
        }
    }

    /// The paper's ellipsoid with backward steps longer than forward ones: its checker
    /// accepts backward steps beyond the reference clip's clamp box, and the proof must
    /// cover them (review of session 10: a false "blocked" before `gauge_bounds`).
    #[test]
    fn long_backward_steps_are_covered_by_the_first_step_proof() {
        let robot = RobotConfig {
            max_forward: 0.04,
            max_backward: 0.08,
            ..RobotConfig::default()
        };
        robot.validate().unwrap();
        let g = geometry(&robot);
        let mut s = Scene::new(
            (Foot::Right, Pose2::new(0.0, 0.0, 0.0)),
            (Foot::Left, Pose2::new(-1.0, 0.15, 0.0)),
        );
        s.polygons.push(
            crate::geom::ConvexPolygon::new(vec![
                crate::geom::Vec2::new(0.005, 0.045),
                crate::geom::Vec2::new(1.0, 0.045),
                crate::geom::Vec2::new(1.0, 0.5),
                crate::geom::Vec2::new(0.005, 0.5),
            ])
            .unwrap(),
        );
        let back = [
            crate::planner::Footstep {
                foot: Foot::Right,
                pose: s.start.1,
            },
            crate::planner::Footstep {
                foot: Foot::Left,
                pose: Pose2::new(-0.07, 0.15, 0.0),
            },
        ];
        assert!(crate::planner::check_scene_plan(&robot, &back, &s).is_empty());
        assert_ne!(prove_first_step(&robot, &g, &s), Proof::Blocked);
    }

    #[test]
    fn a_start_beside_a_ball_is_proved_trapped_and_an_open_one_is_not() {
        let robot = RobotConfig::default();
        let g = geometry(&robot);
        // The left foot stands beside a ball of radius 0.25 on its right: every step of
        // the right foot lands in it (the paper's FO episodes have such starts).
        let mut s = Scene::new(
            (Foot::Left, Pose2::new(0.0063, 0.0060, 1.4038)),
            (Foot::Right, Pose2::new(2.0, 0.0, 0.0)),
        );
        s.circles.push(Circle::new(0.3, 0.0, 0.25));
        assert_eq!(prove_first_step(&robot, &g, &s), Proof::Blocked);
        assert!(!sampled_first_step_clear(&robot, &s));
        s.circles[0] = Circle::new(0.6, 0.0, 0.25);
        assert_eq!(prove_first_step(&robot, &g, &s), Proof::Open);
        s.circles.clear();
        assert_eq!(prove_first_step(&robot, &g, &s), Proof::Open);
    }

    #[test]
    fn a_target_inside_a_ring_is_proved_unreachable() {
        let robot = RobotConfig::default();
        let g = geometry(&robot);
        // The target foot on a clear spot ringed by balls: every stance lands on one.
        let mut s = Scene::new(
            (Foot::Left, Pose2::new(-2.0, 0.0, 0.0)),
            (Foot::Right, Pose2::new(0.0, 0.0, 0.0)),
        );
        for k in 0..12 {
            let a = Real::from(k) * std::f64::consts::TAU / 12.0;
            s.circles
                .push(Circle::new(0.2 * a.cos(), 0.2 * a.sin(), 0.1));
        }
        assert_eq!(prove_stance(&robot, &g, &s), Proof::Blocked);
        assert!(!sampled_stance_clear(&robot, &s));
        s.circles.truncate(3);
        assert_eq!(prove_stance(&robot, &g, &s), Proof::Open);
    }

    /// Soundness on random scenes: whenever a proof says blocked, a dense sample finds
    /// no clear step either (a proof never contradicts a sampled witness).
    #[test]
    fn a_proof_never_contradicts_a_sampled_clear_step() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(11);
        for robot in [RobotConfig::default(), nao_asym(), poly()] {
            let g = geometry(&robot);
            let (mut blocked, mut open) = (0, 0);
            for _ in 0..60 {
                let mut s = Scene::new(
                    (
                        Foot::Right,
                        Pose2::new(0.0, 0.0, rng.random_range(-3.0..3.0)),
                    ),
                    (Foot::Left, Pose2::new(3.0, 0.0, 0.0)),
                );
                for _ in 0..rng.random_range(1..5) {
                    s.circles.push(Circle::new(
                        rng.random_range(-0.35..0.35),
                        rng.random_range(-0.35..0.35),
                        rng.random_range(0.05..0.25),
                    ));
                }
                match prove_first_step(&robot, &g, &s) {
                    Proof::Blocked => {
                        blocked += 1;
                        assert!(!sampled_first_step_clear(&robot, &s), "{s:?}");
                    }
                    Proof::Open => open += 1,
                    Proof::Unknown => {}
                }
            }
            assert!(blocked > 0 && open > 0, "{blocked} blocked, {open} open");
        }
    }

    /// The same for the target's stances: random balls round the target.
    #[test]
    fn a_stance_proof_never_contradicts_a_sampled_clear_stance() {
        use rand::SeedableRng;
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(12);
        // The NAO-like robot's asymmetric set (feet that may touch) too.
        for robot in [RobotConfig::default(), nao_asym()] {
            stance_soundness(&robot, &mut rng);
        }
    }

    fn stance_soundness(robot: &RobotConfig, rng: &mut impl rand::Rng) {
        let g = geometry(robot);
        let (mut blocked, mut open) = (0, 0);
        for _ in 0..80 {
            let mut s = Scene::new(
                (Foot::Right, Pose2::new(-3.0, 0.0, 0.0)),
                (
                    Foot::Left,
                    Pose2::new(0.0, 0.0, rng.random_range(-3.0..3.0)),
                ),
            );
            let n = rng.random_range(3..9);
            while s.circles.len() < n {
                let c = Circle::new(
                    rng.random_range(-0.35..0.35),
                    rng.random_range(-0.35..0.35),
                    rng.random_range(0.05..0.2),
                );
                // Keep the target itself clear.
                if !foot_collides_any(robot, s.target.1, &[c], &[]) {
                    s.circles.push(c);
                }
            }
            match prove_stance(robot, &g, &s) {
                Proof::Blocked => {
                    blocked += 1;
                    assert!(!sampled_stance_clear(robot, &s), "{s:?}");
                }
                Proof::Open => open += 1,
                Proof::Unknown => {}
            }
        }
        assert!(blocked > 0 && open > 0, "{blocked} blocked, {open} open");
    }

    /// A random pose of the box (dimensions 0–2) and landing offset (3–5).
    fn sample_in(b: &PoseBox, rng: &mut impl rand::Rng) -> [Real; 6] {
        std::array::from_fn(|k| b.c[k] + b.h[k] * rng.random_range(-1.0..=1.0))
    }

    /// The lemmas the proofs stand on, each checked on random boxes against random
    /// poses inside them: (1) a box `all_collide` accepts has every footprint on an
    /// obstacle; (2) a box `first_step_infeasible` accepts has no feasible first step;
    /// (3) a box `stance_infeasible` accepts has no feasible last step onto a reached
    /// landing. Each lemma is exercised (enough boxes accepted) and would catch a margin
    /// or a bound made too small.
    #[test]
    fn the_box_lemmas_hold_for_every_pose_in_the_box() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(13);
        for robot in [RobotConfig::default(), nao_asym(), poly()] {
            let geo = geometry(&robot);
            let (mut collide, mut first, mut stance) = (0, 0, 0);
            for _ in 0..3000 {
                let mut s = Scene::new(
                    (
                        Foot::Right,
                        Pose2::new(0.0, 0.0, rng.random_range(-3.0..3.0)),
                    ),
                    (
                        Foot::Left,
                        Pose2::new(
                            rng.random_range(-0.1..0.1),
                            rng.random_range(0.0..0.2),
                            rng.random_range(-3.0..3.0),
                        ),
                    ),
                );
                s.circles.push(Circle::new(
                    rng.random_range(-0.3..0.3),
                    rng.random_range(-0.3..0.3),
                    rng.random_range(0.03..0.2),
                ));
                s.polygons.push(
                    crate::geom::ConvexPolygon::new(vec![
                        crate::geom::Vec2::new(0.05, -0.25),
                        crate::geom::Vec2::new(0.25, -0.2),
                        crate::geom::Vec2::new(0.1, -0.05),
                    ])
                    .unwrap(),
                );
                let h = [
                    rng.random_range(0.0..0.03),
                    rng.random_range(0.0..0.03),
                    rng.random_range(0.0..0.3),
                    rng.random_range(0.0..0.03),
                    rng.random_range(0.0..0.03),
                    rng.random_range(0.0..0.1),
                ];
                let b = PoseBox {
                    c: [
                        rng.random_range(-0.3..0.3),
                        rng.random_range(-0.3..0.3),
                        rng.random_range(-3.0..3.0),
                        rng.random_range(-0.06..0.06),
                        rng.random_range(-0.06..0.06),
                        rng.random_range(-0.1..0.1),
                    ],
                    h,
                    split: ROOT,
                };
                if all_collide(&robot, &s, b.pose(), box_margin(&robot, &b)) {
                    collide += 1;
                    for _ in 0..40 {
                        let p = sample_in(&b, &mut rng);
                        let q = Pose2::new(p[0], p[1], p[2]);
                        assert!(
                            foot_collides_any(&robot, q, &s.circles, &s.polygons),
                            "{b:?} {q:?}"
                        );
                    }
                }
                // First steps: boxes near the neutral place of the start.
                let (foot, start) = s.start;
                let nb = PoseBox {
                    c: [
                        b.c[0] * 0.4 - start.theta.sin() * foot.sigma() * robot.feet_spacing,
                        b.c[1] * 0.4 + start.theta.cos() * foot.sigma() * robot.feet_spacing,
                        start.theta + b.c[2] * 0.2,
                        0.0,
                        0.0,
                        0.0,
                    ],
                    h: [h[0], h[1], h[2], 0.0, 0.0, 0.0],
                    split: ROOT,
                };
                if first_step_infeasible(&robot, &geo, &s, &nb, box_margin(&robot, &nb)) {
                    first += 1;
                    for _ in 0..40 {
                        let p = sample_in(&nb, &mut rng);
                        let d = sim::displacement_between(
                            &robot,
                            start,
                            foot,
                            Pose2::new(p[0], p[1], p[2]),
                        );
                        let c = sim::mirror(foot, d);
                        assert!(
                            !geo.contains(c, 1e-9) || geo.self_collides(c),
                            "{nb:?} {p:?}"
                        );
                    }
                }
                // Last steps: stances near the target, landings within the tolerances.
                let (tfoot, target) = s.target;
                let sb = PoseBox {
                    c: [
                        target.x + b.c[0] * 0.6,
                        target.y + b.c[1] * 0.6,
                        target.theta + b.c[2] * 0.2,
                        b.c[3],
                        b.c[4],
                        b.c[5],
                    ],
                    h,
                    split: ROOT,
                };
                let tol = (robot.distance_tolerance, robot.angle_tolerance());
                if stance_infeasible(&robot, &geo, &s, &sb, tol) {
                    stance += 1;
                    for _ in 0..40 {
                        let p = sample_in(&sb, &mut rng);
                        if p[3].hypot(p[4]) >= tol.0 || p[5].abs() >= tol.1 {
                            continue;
                        }
                        let g = Pose2::new(target.x + p[3], target.y + p[4], target.theta + p[5]);
                        let q = Pose2::new(p[0], p[1], p[2]);
                        let d = sim::displacement_between(&robot, q, tfoot.other(), g);
                        let c = sim::mirror(tfoot.other(), d);
                        assert!(
                            !geo.contains(c, 1e-9)
                                || geo.self_collides(c)
                                || foot_collides_any(&robot, g, &s.circles, &s.polygons),
                            "{sb:?} {p:?}"
                        );
                    }
                }
            }
            assert!(
                collide > 100 && first > 100 && stance > 100,
                "{collide} {first} {stance}"
            );
        }
    }

    /// A stance search resumed finds the same witnesses, in the same order, as one run
    /// with the combined limits (the funnel's keyhole search resumes the first one).
    #[test]
    fn a_resumed_stance_search_goes_on_where_it_stopped() {
        for robot in [RobotConfig::default(), nao_asym()] {
            let geo = geometry(&robot);
            let mut s = Scene::new(
                (Foot::Left, Pose2::new(-1.0, 0.0, 0.0)),
                (Foot::Right, Pose2::new(0.0, 0.0, 0.3)),
            );
            s.circles.push(Circle::new(0.0, 0.17, 0.1));
            s.circles.push(Circle::new(-0.2, -0.15, 0.08));
            let mut b = StanceSearch::new(&robot, &geo, &s);
            let once = b.witnesses(usize::MAX, 40_000, None);
            let key = |w: &[(Pose2, Pose2)]| -> Vec<[Real; 6]> {
                w.iter()
                    .map(|(q, g)| [q.x, q.y, q.theta, g.x, g.y, g.theta])
                    .collect()
            };
            // Stopped by the box limit, at many places (the first witnesses come after
            // about 10 000 boxes), then resumed.
            for stop in (10_000..30_000).step_by(1_000) {
                let mut a = StanceSearch::new(&robot, &geo, &s);
                let mut resumed = a.witnesses(usize::MAX, stop, None);
                resumed.extend(a.witnesses(usize::MAX, 40_000, None));
                assert_eq!(key(&resumed), key(&once), "stopped at {stop}");
                // Not a box lost or examined twice at the stop.
                assert_eq!(
                    (a.sub.boxes, a.sub.queue.len()),
                    (b.sub.boxes, b.sub.queue.len())
                );
            }
            // And by the witness limit.
            let mut a = StanceSearch::new(&robot, &geo, &s);
            let mut resumed = a.witnesses(1, 40_000, None);
            resumed.extend(a.witnesses(usize::MAX, 40_000, None));
            assert!(once.len() > 1);
            assert_eq!(key(&resumed), key(&once));
        }
    }

    /// A resumed subdivision that already found a witness goes on past boxes too small
    /// to halve, and stays "open", as one run does (a synthetic 1-D subdivision: one
    /// witness at the third level, the other boxes of the fourth level at MIN_HALF).
    #[test]
    fn a_resumed_subdivision_keeps_its_witnesses_past_min_half() {
        let robot = RobotConfig::default();
        let s = Scene::new(
            (Foot::Left, Pose2::new(-1.0, 0.0, 0.0)),
            (Foot::Right, Pose2::new(0.0, 0.0, 0.0)),
        );
        let u = MIN_HALF;
        let root = PoseBox {
            c: [0.0; 6],
            h: [4.0 * u, 0.0, 0.0, 0.0, 0.0, 0.0],
            split: ROOT,
        };
        let weights = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let never = |_: &PoseBox, _: Real| false;
        let witness = |b: &PoseBox| b.h[0] > 0.75 * u && b.c[0] > 0.0 && b.c[0] < 2.0 * u;
        let mut once = Subdivision::new(root, weights);
        let mut w1 = Vec::new();
        let p1 = once.run(&robot, &s, never, witness, &mut w1, (10, 1000), None);
        assert_eq!(
            (p1, w1.len(), once.boxes, once.queue.len()),
            (Proof::Open, 1, 13, 0)
        );
        let mut twice = Subdivision::new(root, weights);
        let mut w2 = Vec::new();
        let p2 = twice.run(&robot, &s, never, witness, &mut w2, (1, 1000), None);
        assert_eq!((p2, w2.len()), (Proof::Open, 1));
        let mut w3 = Vec::new();
        let p3 = twice.run(&robot, &s, never, witness, &mut w3, (10, 1000), None);
        assert_eq!(
            (p3, w3.len(), twice.boxes, twice.queue.len()),
            (Proof::Open, 0, 13, 0)
        );
    }

    /// Lemma (3) on last steps built to be feasible at the box's centre (a stance one
    /// interior step from the landing, obstacles near the landing, steps near the
    /// support foot), so that the landing-collision and self-collision prunings decide
    /// and are exercised: every sampled (stance, landing) of an accepted box is no clear
    /// feasible last step onto a reached landing.
    #[test]
    fn pruned_last_steps_have_no_clear_landing_or_free_swing() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(29);
        for robot in [RobotConfig::default(), nao_asym(), poly()] {
            let geo = geometry(&robot);
            let (lo, hi) = geo.gauge_bounds();
            let tol = (robot.distance_tolerance, robot.angle_tolerance());
            let (mut landing_pruned, mut swing_pruned) = (0, 0);
            for _ in 0..60_000 {
                let target = Pose2::new(0.0, 0.0, rng.random_range(-3.0..3.0));
                let tfoot = if rng.random_bool(0.5) {
                    Foot::Left
                } else {
                    Foot::Right
                };
                let foot = tfoot.other();
                let mut s = Scene::new((foot, Pose2::new(5.0, 5.0, 0.0)), (tfoot, target));
                let a: Real = rng.random_range(-3.2..3.2);
                let dist = rng.random_range(0.05..0.2);
                s.circles.push(Circle::new(
                    dist * a.cos(),
                    dist * a.sin(),
                    rng.random_range(0.02..0.12),
                ));
                // A canonical step inside the set, often near the support foot.
                let d: [Real; 3] = std::array::from_fn(|k| {
                    let u = rng.random_range(0.0..1.0);
                    lo[k]
                        + (hi[k] - lo[k])
                            * if k == 1 && rng.random_bool(0.5) {
                                0.3 * u
                            } else {
                                u
                            }
                });
                if !geo.contains(d, 0.0) {
                    continue;
                }
                // Often a wide turn of the stance: the swing margin's `ρ·t` then matters.
                let turn = if rng.random_bool(0.5) { 0.3 } else { 0.05 };
                let h: [Real; 6] = [
                    rng.random_range(0.0..0.01),
                    rng.random_range(0.0..0.01),
                    rng.random_range(0.0..turn),
                    rng.random_range(0.0..0.02),
                    rng.random_range(0.0..0.02),
                    rng.random_range(0.0..0.05),
                ];
                let o = [
                    rng.random_range(-0.03..0.03),
                    rng.random_range(-0.03..0.03),
                    rng.random_range(-0.06..0.06),
                ];
                let g = Pose2::new(target.x + o[0], target.y + o[1], target.theta + o[2]);
                let q = crate::planner::funnel::stance_for(&robot, g, foot, sim::mirror(foot, d));
                let b = PoseBox {
                    c: [q.x, q.y, q.theta, o[0], o[1], o[2]],
                    h,
                    split: ROOT,
                };
                if !stance_infeasible(&robot, &geo, &s, &b, tol) {
                    continue;
                }
                let centre_step = stance_step(&robot, &s, &b).0;
                if foot_collides_any(&robot, g, &s.circles, &s.polygons) {
                    landing_pruned += 1;
                } else if geo.self_collides(centre_step) {
                    swing_pruned += 1;
                }
                // Random poses of the box, and its 64 corners.
                for n in 0..124 {
                    let p: [Real; 6] = if n < 60 {
                        sample_in(&b, &mut rng)
                    } else {
                        std::array::from_fn(|k| {
                            b.c[k] + b.h[k] * if (n - 60) >> k & 1 == 1 { 1.0 } else { -1.0 }
                        })
                    };
                    if p[3].hypot(p[4]) >= tol.0 || p[5].abs() >= tol.1 {
                        continue;
                    }
                    let g = Pose2::new(target.x + p[3], target.y + p[4], target.theta + p[5]);
                    let q = Pose2::new(p[0], p[1], p[2]);
                    let c = sim::mirror(foot, sim::displacement_between(&robot, q, foot, g));
                    assert!(
                        !geo.contains(c, 1e-9)
                            || geo.self_collides(c)
                            || foot_collides_any(&robot, g, &s.circles, &s.polygons),
                        "{b:?} {p:?}"
                    );
                }
            }
            assert!(landing_pruned > 200, "{landing_pruned}");
            if geo.self_collides(sim::mirror(
                Foot::Right,
                [0.0, -0.5 * robot.feet_spacing, 0.0],
            )) {
                assert!(swing_pruned > 15, "{swing_pruned}");
            }
        }
    }
}
