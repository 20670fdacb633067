//! Plan shortening by trajectory optimization.
//!
//! A plan of `N` steps is a start support foot and `N` displacements (each in its support
//! foot's frame, relative to the neutral pose, inside the feasible set). To find a plan of
//! `N − 2` steps (the feet alternate, so the step count's parity is fixed), two
//! consecutive displacements are removed and the remaining `N − 2` are optimized by
//! projected Levenberg–Marquardt on
//! - the goal residual: the last footstep's position and heading error to the target,
//!   scaled by the tolerances;
//! - one hinge residual per footstep and obstacle closer than [`CLEARANCE`]: the
//!   penetration of the foot rectangle (circles: exact signed rectangle–point distance;
//!   polygons: the separating-axis depth), differentiated numerically in the foot's pose
//!   and chained analytically through the footstep kinematics.
//!
//! After each step every displacement is clipped back into the feasible set (the
//! environment's clip). A step on the set's boundary (or grazing the support foot) that
//! the descent direction pushes outwards is held to that boundary's tangent plane for
//! the next step (an active set,
//! `Shortener::restrict_to_boundary`), so that it slides along the boundary instead of
//! being pushed out and clipped back. A plan of more than [`WINDOW_ABOVE`] steps tries
//! each cut first over a window of [`WINDOW_HALF`] steps on either side of it (the rest of
//! the plan unchanged, carried from the window's end): the optimizer's cost grows with
//! the cube of the steps it moves, and across 4–8 m (plans of 50–90 steps) a window is 3–8 times
//! cheaper per cut. A candidate is accepted only when the exact plan check passes
//! and the target is reached within 95 % of the tolerances, so the optimizer can never
//! return a worse or an invalid plan; it only ever *shortens* a valid one.

use super::{check_footsteps_with, Footstep};
use crate::env::sim::{self, StepClip};
use crate::geom::{wrap_angle, Circle, ConvexPolygon, Foot, Pose2, Real};
use crate::robot::RobotConfig;

/// Distance the optimizer keeps between a foot and an obstacle, m.
pub const CLEARANCE: Real = 0.008;

/// A step whose swing foot is closer than this to the support foot (m, the separation of
/// [`crate::stepset::rects_separation`]) has the support foot as a possible active
/// constraint (`Shortener::restrict_to_boundary`).
const SUPPORT_NEAR: Real = 0.002;

/// Weight of the feasibility penalty (per unit of normalised step outside the set).
const FEAS_WEIGHT: Real = 30.0;

/// Fraction of the distance and angle tolerances a shortened plan must reach within.
pub(crate) const GOAL_MARGIN: Real = 0.95;

/// A lower estimate of the steps from a footstep to the target: the larger of the
/// straight strides and the turns left.
pub(crate) fn steps_left(robot: &RobotConfig, from: Pose2, target: Pose2) -> Real {
    let stride = robot.max_forward.max(robot.max_lateral).max(1e-3);
    let d = ((from.position() - target.position()).norm() - robot.distance_tolerance).max(0.0);
    let a = (wrap_angle(from.theta - target.theta).abs() - robot.angle_tolerance()).max(0.0);
    (d / stride).max(a / robot.max_rotation().max(1e-3))
}

/// Where [`Shortener::complete`] cuts a plan that stopped short: its first footstep
/// within one step of the nearest it came to the target ([`steps_left`]), so that the
/// steps it spent circling there are dropped.
pub(crate) fn cut_for_completion(
    robot: &RobotConfig,
    footsteps: &[Footstep],
    target: Pose2,
) -> Option<usize> {
    let left: Vec<Real> = footsteps
        .iter()
        .map(|f| steps_left(robot, f.pose, target))
        .collect();
    let nearest = left.iter().copied().fold(Real::INFINITY, Real::min);
    left.iter().position(|&l| l <= nearest + 1.0)
}

/// Shortens plans in one scene.
pub(crate) struct Shortener<'a> {
    pub robot: &'a RobotConfig,
    pub clip: StepClip,
    pub circles: &'a [Circle],
    pub polygons: &'a [ConvexPolygon],
    pub target: (Foot, Pose2),
    /// LM iterations per attempt.
    pub iterations: usize,
    /// Give up when this instant passes.
    pub deadline: Option<std::time::Instant>,
    /// Fraction of the robot's distance and angle tolerances the plan's end must meet: 1
    /// for a plan's target; [`WINDOW_END_TOLERANCE`] for a window's end, whose
    /// footstep the rest of the plan is carried from.
    pub goal_tolerance: Real,
}

/// Plans longer than this many steps first try each cut over a window of the steps
/// around it, then over the whole plan ([`Shortener::shorten`]): the optimizer's cost grows with the cube of the steps it
/// moves (every active constraint is a row of a dense `J Jᵀ`), and a cut needs only the
/// steps near it to close the gap.
pub const WINDOW_ABOVE: usize = 40;

/// Steps on each side of a cut that a window moves.
pub const WINDOW_HALF: usize = 12;

/// How closely a window must end on the footstep the rest of the plan starts from (a
/// fraction of the tolerances): the rest, carried rigidly from the window's end, then
/// moves by under a millimetre (the whole plan is checked again anyway).
pub const WINDOW_END_TOLERANCE: Real = 1e-3;

/// A plan as displacements.
#[derive(Debug, Clone)]
pub(crate) struct Chain {
    pub start: (Foot, Pose2),
    pub d: Vec<[Real; 3]>,
}

impl Chain {
    /// The displacements of a footstep sequence.
    pub fn of(robot: &RobotConfig, footsteps: &[Footstep]) -> Self {
        let d = footsteps
            .windows(2)
            .map(|w| sim::displacement_between(robot, w[0].pose, w[0].foot, w[1].pose))
            .collect();
        Chain {
            start: (footsteps[0].foot, footsteps[0].pose),
            d,
        }
    }

    /// The footsteps (the solver takes them from the poses it has computed).
    #[cfg(test)]
    pub fn footsteps(&self, robot: &RobotConfig) -> Vec<Footstep> {
        let mut out = Vec::with_capacity(self.d.len() + 1);
        let (mut foot, mut pose) = self.start;
        out.push(Footstep { foot, pose });
        for d in &self.d {
            let (s, c) = pose.theta.sin_cos();
            pose = sim::place_foot(robot, pose, s, c, foot, *d);
            foot = foot.other();
            out.push(Footstep { foot, pose });
        }
        out
    }
}

/// Penetration of the foot at `pose` into `circle` grown by `margin` (> 0: overlap).
fn circle_pen(pose: Pose2, l: Real, w: Real, c: &Circle, margin: Real) -> Real {
    let (s, co) = pose.theta.sin_cos();
    let dx = c.center.x - pose.x;
    let dy = c.center.y - pose.y;
    let lx = (co * dx + s * dy).abs() - l / 2.0;
    let ly = (-s * dx + co * dy).abs() - w / 2.0;
    let outside = lx.max(0.0).hypot(ly.max(0.0));
    let inside = lx.max(ly).min(0.0);
    c.radius + margin - (outside + inside)
}

fn poly_pen(pose: Pose2, l: Real, w: Real, p: &ConvexPolygon, margin: Real) -> Real {
    let (s, c) = pose.theta.sin_cos();
    p.penetration_trig(pose, s, c, l + 2.0 * margin, w + 2.0 * margin)
}

impl Shortener<'_> {
    /// Has the deadline passed?
    fn expired(&self) -> bool {
        self.deadline
            .is_some_and(|d| std::time::Instant::now() >= d)
    }

    fn poses(&self, ch: &Chain) -> Vec<(Foot, Pose2)> {
        self.poses_trig(ch, &mut Vec::new())
    }

    /// [`Self::poses`], with `trig[j]` = (sin, cos) of pose `j`'s heading for `j < n` (what
    /// the chain Jacobian needs: computed once here instead of again per iteration).
    fn poses_trig(&self, ch: &Chain, trig: &mut Vec<(Real, Real)>) -> Vec<(Foot, Pose2)> {
        let mut out = Vec::with_capacity(ch.d.len() + 1);
        trig.clear();
        let (mut foot, mut pose) = ch.start;
        out.push((foot, pose));
        for d in &ch.d {
            let (s, c) = pose.theta.sin_cos();
            trig.push((s, c));
            pose = sim::place_foot(self.robot, pose, s, c, foot, *d);
            foot = foot.other();
            out.push((foot, pose));
        }
        out
    }

    fn goal_scale(&self) -> (Real, Real) {
        (
            0.7 * self.goal_tolerance * self.robot.distance_tolerance,
            0.7 * self.goal_tolerance * self.robot.angle_tolerance(),
        )
    }

    /// Goal residual (3) and the hinge residuals with their footstep index and pose
    /// gradient.
    fn residuals(&self, poses: &[(Foot, Pose2)]) -> (Vec<Real>, Vec<(usize, [Real; 3])>) {
        let (sd, sa) = self.goal_scale();
        let last = poses[poses.len() - 1].1;
        let t = self.target.1;
        let mut r = vec![
            (last.x - t.x) / sd,
            (last.y - t.y) / sd,
            wrap_angle(last.theta - t.theta) / sa,
        ];
        let mut rows = Vec::new();
        let (l, w) = (self.robot.foot_length, self.robot.foot_width);
        let k = 1.0 / CLEARANCE;
        let reach = 0.5 * l.hypot(w) + CLEARANCE;
        for (i, &(_, p)) in poses.iter().enumerate().skip(1) {
            for c in self.circles {
                if (c.center - p.position()).norm_squared() > (c.radius + reach).powi(2) {
                    continue;
                }
                let pen = circle_pen(p, l, w, c, CLEARANCE);
                if pen > 0.0 {
                    r.push(pen * k);
                    rows.push((i, num_grad(p, |q| circle_pen(q, l, w, c, CLEARANCE) * k)));
                }
            }
            for poly in self.polygons {
                let b = poly.bounding_circle();
                if (b.center - p.position()).norm_squared() > (b.radius + reach).powi(2) {
                    continue;
                }
                let pen = poly_pen(p, l, w, poly, CLEARANCE);
                if pen > 0.0 {
                    r.push(pen * k);
                    rows.push((i, num_grad(p, |q| poly_pen(q, l, w, poly, CLEARANCE) * k)));
                }
            }
        }
        (r, rows)
    }

    /// Feasibility hinge residuals: per step outside the set, `FEAS_WEIGHT ·` its
    /// normalised distance to its clipped value, with the gradient in the step's scaled
    /// variables.
    fn feas_residuals(
        &self,
        ch: &Chain,
        s: [Real; 3],
        soft: bool,
    ) -> (Vec<Real>, Vec<(usize, [Real; 3])>) {
        let mut r = Vec::new();
        let mut rows = Vec::new();
        if !soft {
            return (r, rows);
        }
        let mut foot = ch.start.0;
        for (j, d) in ch.d.iter().enumerate() {
            let sg = foot.sigma();
            let c = self.clip.clip(foot, [d[0], sg * d[1], sg * d[2]]);
            let v = [
                (d[0] - c[0]) / s[0],
                (d[1] - c[1]) / s[1],
                (d[2] - c[2]) / s[2],
            ];
            let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            if n > 1e-12 {
                r.push(FEAS_WEIGHT * n);
                rows.push((j, v.map(|x| FEAS_WEIGHT * x / n)));
            }
            foot = foot.other();
        }
        (r, rows)
    }

    /// Do these poses (a chain's) reach the target within the margin?
    fn reaches(&self, poses: &[(Foot, Pose2)]) -> bool {
        let (foot, last) = poses[poses.len() - 1];
        let t = self.target.1;
        foot == self.target.0
            && (last.position() - t.position()).norm()
                < GOAL_MARGIN * self.goal_tolerance * self.robot.distance_tolerance
            && wrap_angle(last.theta - t.theta).abs()
                < GOAL_MARGIN * self.goal_tolerance * self.robot.angle_tolerance()
    }

    /// Is the chain a valid plan reaching the target?
    pub fn accept(&self, ch: &Chain) -> Option<Vec<Footstep>> {
        let mut ch = ch.clone();
        self.project(&mut ch);
        self.accept_posed(&self.poses(&ch))
    }

    /// [`Self::accept`] for a chain that its projection leaves unchanged, given its poses
    /// (the chain's footsteps are its poses).
    fn accept_projected(&self, ch: &Chain, poses: &[(Foot, Pose2)]) -> Option<Vec<Footstep>> {
        let mut p = ch.clone();
        self.project(&mut p);
        if p.d != ch.d {
            return self.accept(ch);
        }
        self.accept_posed(poses)
    }

    fn accept_posed(&self, poses: &[(Foot, Pose2)]) -> Option<Vec<Footstep>> {
        if !self.reaches(poses) {
            return None;
        }
        let f: Vec<Footstep> = poses
            .iter()
            .map(|&(foot, pose)| Footstep { foot, pose })
            .collect();
        check_footsteps_with(&self.clip, self.robot, &f, self.circles, self.polygons)
            .is_empty()
            .then_some(f)
    }

    fn project(&self, ch: &mut Chain) {
        let mut foot = ch.start.0;
        for d in &mut ch.d {
            let sg = foot.sigma();
            *d = self.clip.clip(foot, [d[0], sg * d[1], sg * d[2]]);
            foot = foot.other();
        }
    }

    /// The active set of the projected solve: a step on the set's boundary, or with its
    /// swing foot within [`SUPPORT_NEAR`] of the support foot, whose descent direction
    /// (`−Jᵀr`) points out through that constraint keeps to its tangent plane (its three
    /// columns of `jac` lose their components along the orthonormalised outward
    /// normals). The Gauss–Newton step then slides such steps along the boundary instead
    /// of pushing them out, where the projection (the clip, and its move off the support
    /// foot) would undo it: without this, plans whose steps sit on the boundary (most of
    /// a roll-out's) converged in 60–80 iterations or not at all (the NAO-like robot's
    /// asymmetric set, whose turning steps also graze the support foot), with it in a few.
    fn restrict_to_boundary(&self, ch: &Chain, jac: &mut [Real], r: &[Real], s: [Real; 3]) {
        let n = ch.d.len();
        let m = r.len();
        let geo = self.clip.geometry();
        let mut foot = ch.start.0;
        for (j, d) in ch.d.iter().enumerate() {
            let sg = foot.sigma();
            foot = foot.other();
            let canonical = |e: [Real; 3]| [e[0], sg * e[1], sg * e[2]];
            // The constraints met at this step, as outward normals in the scaled
            // variables: the set's boundary (gauge 1; its exact gradient), and the
            // support foot (separation 0, the outward normal pointing into it; central
            // differences).
            let (mut normals, mut n_normals) = ([[0.0; 3]; 2], 0);
            let grad = |f: &dyn Fn([Real; 3]) -> Real| -> [Real; 3] {
                std::array::from_fn(|k| {
                    let h = 1e-6;
                    let (mut a, mut b) = (*d, *d);
                    a[k] += h * s[k];
                    b[k] -= h * s[k];
                    (f(a) - f(b)) / (2.0 * h)
                })
            };
            let cd = canonical(*d);
            if geo.gauge(cd) >= 1.0 - 1e-3 {
                // The gauge's exact gradient, in the step's scaled variables.
                let g = geo.gauge_gradient(cd);
                normals[n_normals] = [g[0] * s[0], sg * g[1] * s[1], sg * g[2] * s[2]];
                n_normals += 1;
            }
            if geo.support_separation(cd) < SUPPORT_NEAR {
                normals[n_normals] = grad(&|e| -geo.support_separation(canonical(e)));
                n_normals += 1;
            }
            // Active: the descent direction leads out through it. Orthonormalised, then
            // projected out of the step's three columns. (Fixed arrays: this runs for
            // every step of every iteration.)
            let (mut basis, mut n_basis) = ([[0.0; 3]; 2], 0);
            for mut nrm in normals.into_iter().take(n_normals) {
                let mut gn = 0.0;
                for p in 0..m {
                    let row = &jac[p * 3 * n + 3 * j..p * 3 * n + 3 * j + 3];
                    gn += r[p] * (row[0] * nrm[0] + row[1] * nrm[1] + row[2] * nrm[2]);
                }
                if gn >= 0.0 {
                    continue; // descent leads inside: not blocking
                }
                for q in &basis[..n_basis] {
                    let v = nrm[0] * q[0] + nrm[1] * q[1] + nrm[2] * q[2];
                    for k in 0..3 {
                        nrm[k] -= v * q[k];
                    }
                }
                let len = (nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]).sqrt();
                if len.is_nan() || len <= 1e-9 {
                    continue;
                }
                basis[n_basis] = nrm.map(|v| v / len);
                n_basis += 1;
            }
            for q in &basis[..n_basis] {
                for p in 0..m {
                    let row = &mut jac[p * 3 * n + 3 * j..p * 3 * n + 3 * j + 3];
                    let v = row[0] * q[0] + row[1] * q[1] + row[2] * q[2];
                    for k in 0..3 {
                        row[k] -= v * q[k];
                    }
                }
            }
        }
    }

    /// Projected Levenberg–Marquardt from `ch`; returns the footsteps when it ends on a
    /// valid plan.
    pub fn solve(&self, mut ch: Chain, soft: bool) -> Option<Vec<Footstep>> {
        let n = ch.d.len();
        if n == 0 {
            return None;
        }
        self.project(&mut ch);
        let s = [
            self.robot.max_forward,
            self.robot.max_lateral,
            self.robot.max_rotation(),
        ];
        let mut lambda = 1e-2;
        let mut trig = Vec::with_capacity(n);
        let mut trial_trig = Vec::with_capacity(n);
        let mut poses = self.poses_trig(&ch, &mut trig);
        let (mut r, mut rows) = self.residuals(&poses);
        let (fr, mut frows) = self.feas_residuals(&ch, s, soft);
        r.extend(fr);
        let mut cost: Real = r.iter().map(|v| v * v).sum();
        // The Jacobian, J Jᵀ and the damped system, reused by every iteration (they were
        // allocated anew each time: most of a plan's 24 MB of allocations).
        let (mut jac, mut jjt, mut a): (Vec<Real>, Vec<Real>, Vec<Real>) =
            (Vec::new(), Vec::new(), Vec::new());
        for _ in 0..self.iterations {
            // Not soft: `ch` is projected already (above, and each accepted trial).
            let accepted = if soft {
                self.accept(&ch)
            } else {
                self.accept_projected(&ch, &poses)
            };
            if let Some(f) = accepted {
                return Some(f);
            }
            if self.expired() {
                return None;
            }
            let m = r.len();
            // Jacobian rows over the 3n scaled variables.
            jac.clear();
            jac.resize(m * 3 * n, 0.0);
            let (sd, sa) = self.goal_scale();
            let last = poses[n].1;
            for j in 1..=n {
                let pj = poses[j].1;
                let (sn, cs) = trig[j - 1];
                let base = 3 * (j - 1);
                // Goal rows: d pose_n / d u_j.
                let cols = pose_jac(last, pj, sn, cs, s);
                for (c, col) in cols.iter().enumerate() {
                    jac[base + c] = col[0] / sd;
                    jac[3 * n + base + c] = col[1] / sd;
                    jac[6 * n + base + c] = col[2] / sa;
                }
                for (row, &(i, g)) in rows.iter().enumerate() {
                    if j > i {
                        continue;
                    }
                    let pi = poses[i].1;
                    let cols = pose_jac(pi, pj, sn, cs, s);
                    for (c, col) in cols.iter().enumerate() {
                        jac[(3 + row) * 3 * n + base + c] =
                            g[0] * col[0] + g[1] * col[1] + g[2] * col[2];
                    }
                }
            }
            for (row, &(j, g)) in frows.iter().enumerate() {
                let at = (3 + rows.len() + row) * 3 * n + 3 * j;
                jac[at..at + 3].copy_from_slice(&g);
            }
            if !soft {
                self.restrict_to_boundary(&ch, &mut jac, &r, s);
            }
            // Δu = −Jᵀ (J Jᵀ + λ I)⁻¹ r.
            // Feasibility rows touch only their step's three columns.
            let dense = 3 + rows.len();
            let cols = |p: usize| {
                if p < dense {
                    0..3 * n
                } else {
                    let j = frows[p - dense].0;
                    3 * j..3 * j + 3
                }
            };
            jjt.clear();
            jjt.resize(m * m, 0.0);
            for p in 0..m {
                for q in p..m {
                    if p >= dense && q > p {
                        // Two different steps' feasibility rows never share a column.
                        if frows[p - dense].0 != frows[q - dense].0 {
                            continue;
                        }
                    }
                    let range = if q >= dense { cols(q) } else { cols(p) };
                    let v: Real = range.map(|k| jac[p * 3 * n + k] * jac[q * 3 * n + k]).sum();
                    jjt[p * m + q] = v;
                    jjt[q * m + p] = v;
                }
            }
            let mut improved = false;
            for _ in 0..6 {
                a.clear();
                a.extend_from_slice(&jjt);
                for p in 0..m {
                    a[p * m + p] += lambda;
                }
                let Some(z) = solve_spd(&mut a, &r, m) else {
                    lambda *= 10.0;
                    continue;
                };
                let mut trial = ch.clone();
                for (j, d) in trial.d.iter_mut().enumerate() {
                    for c in 0..3 {
                        let du: Real = (0..m).map(|p| jac[p * 3 * n + 3 * j + c] * z[p]).sum();
                        d[c] -= du * s[c];
                    }
                }
                if !soft {
                    self.project(&mut trial);
                }
                let tp = self.poses_trig(&trial, &mut trial_trig);
                let (mut tr, trows) = self.residuals(&tp);
                let (tfr, tfrows) = self.feas_residuals(&trial, s, soft);
                tr.extend(tfr);
                let tc: Real = tr.iter().map(|v| v * v).sum();
                if tc < cost {
                    ch = trial;
                    poses = tp;
                    std::mem::swap(&mut trig, &mut trial_trig);
                    r = tr;
                    rows = trows;
                    frows = tfrows;
                    cost = tc;
                    lambda = (lambda * 0.3).max(1e-6);
                    improved = true;
                    break;
                }
                lambda *= 8.0;
            }
            if !improved {
                break;
            }
        }
        self.accept(&ch)
    }

    /// The plan resampled to two steps fewer over the window of old footsteps
    /// `a..=b`: new footstep `j` of the window is the old plan's pose at
    /// `a + (j − a)·L/(L − 2)` (`L = b − a`; interpolated between the two same-foot
    /// footsteps around it), the footsteps before the window kept, those after it
    /// shifted: the missing length is spread over the window's steps instead of one
    /// cut. (Windows shorter than 4 steps are not stretched: see the callers.)
    fn stretched_window(&self, footsteps: &[Footstep], a: usize, b: usize) -> Chain {
        let n = footsteps.len() - 1;
        debug_assert!(b >= a + 4 && b <= n, "window {a}..{b} of {n} steps");
        let (l, m) = ((b - a) as Real, n - 2);
        let mut resampled = Vec::with_capacity(m + 1);
        for j in 0..=m {
            let t = if j <= a {
                j as Real
            } else if j + 2 <= b {
                a as Real + (j - a) as Real * l / (l - 2.0)
            } else {
                (j + 2) as Real
            };
            let mut i0 = t.floor() as usize;
            if i0 % 2 != j % 2 {
                i0 -= 1;
            }
            // The next footstep of the same foot (none past the last: then w is 0).
            let i1 = if i0 + 2 <= n { i0 + 2 } else { i0 };
            let w = if i1 == i0 {
                0.0
            } else {
                ((t - i0 as Real) / 2.0).clamp(0.0, 1.0)
            };
            let (p, q) = (footsteps[i0].pose, footsteps[i1].pose);
            resampled.push(Footstep {
                // Same parity as `j`: the feet alternate as before.
                foot: footsteps[i0].foot,
                pose: Pose2::new(
                    p.x + w * (q.x - p.x),
                    p.y + w * (q.y - p.y),
                    wrap_angle(p.theta + w * wrap_angle(q.theta - p.theta)),
                ),
            });
        }
        Chain::of(self.robot, &resampled)
    }

    /// The windows of old footsteps that [`Self::stretched_window`] resamples, likeliest
    /// first: the whole plan, then its thirds, two-thirds and halves.
    fn windows(n: usize) -> [(usize, usize); 8] {
        [
            (0, n),
            (0, n / 3),
            (0, 2 * n / 3),
            (n / 3, n),
            (0, n / 2),
            (n / 2, n),
            (n / 3, 2 * n / 3),
            (2 * n / 3, n),
        ]
    }

    /// The extended search for a shorter plan, for a polish with time to spare after
    /// [`Self::shorten`] failed: the soft solve from the plan stretched to two steps
    /// fewer over the whole plan, then over its thirds, two-thirds and halves
    /// ([`Self::stretched_window`]). Measured on 150 FO scenes (seeds 0–2) once the
    /// cuts had failed: the whole stretch succeeded 14 times in 166, the windows 1–2 %
    /// each, the soft solve from every cut 0 times in 886 (so it is not tried).
    pub fn shorten_extended(&self, footsteps: &[Footstep]) -> Option<Vec<Footstep>> {
        let n = footsteps.len() - 1;
        if n < 4 {
            return None;
        }
        for (a, b) in Self::windows(n) {
            if self.expired() {
                return None;
            }
            if b < a + 4 {
                continue;
            }
            if let Some(f) = self.solve(self.stretched_window(footsteps, a, b), true) {
                return Some(f);
            }
        }
        None
    }

    /// The cuts [`Self::shorten`] tries, likeliest first: the pair whose removal leaves
    /// the last footstep nearest the target, the weakest consecutive pair (smallest
    /// normalised displacements), the last, the first and the middle pair. (Removing
    /// steps `k, k + 1` moves the rest of the plan rigidly from footstep `k + 2` onto
    /// footstep `k`, so the end pose of each cut costs one composition. Measured on 30
    /// NAO-like and 50 Sigmaban scenes per kind at the default budget, against the
    /// weakest pair first: NAO-like FO +2.29 → +1.67 %, POLY +1.78 → +1.02 %, WALL +0.80
    /// → −0.20 %; Sigmaban FO +0.47 → +0.32 %, POLY +1.09 → +0.73 %, WALL +0.31 →
    /// +0.15 %; no kind longer.)
    fn cuts(&self, ch: &Chain) -> Vec<usize> {
        let n = ch.d.len();
        let s = [
            self.robot.max_forward,
            self.robot.max_lateral,
            self.robot.max_rotation(),
        ];
        let norm = |d: &[Real; 3]| (0..3).map(|k| (d[k] / s[k]) * (d[k] / s[k])).sum::<Real>();
        let weakest = (0..n - 1)
            .min_by(|&a, &b| {
                (norm(&ch.d[a]) + norm(&ch.d[a + 1]))
                    .total_cmp(&(norm(&ch.d[b]) + norm(&ch.d[b + 1])))
            })
            .unwrap_or(0);
        let poses = self.poses(ch);
        let (sd, sa) = self.goal_scale();
        let (t, last) = (self.target.1, poses[n].1);
        let goal_error = |k: usize| {
            let end = poses[k].1.compose(poses[k + 2].1.relative(last));
            ((end.x - t.x) / sd).powi(2)
                + ((end.y - t.y) / sd).powi(2)
                + (wrap_angle(end.theta - t.theta) / sa).powi(2)
        };
        let nearest = (0..n - 1)
            .min_by(|&a, &b| goal_error(a).total_cmp(&goal_error(b)))
            .unwrap_or(0);
        let mut cuts = Vec::with_capacity(5);
        for k in [nearest, weakest, n - 2, 0, n / 2 - 1] {
            if !cuts.contains(&k) {
                cuts.push(k);
            }
        }
        cuts
    }

    /// Completes a roll-out that stopped short of the target (the actor circling near a
    /// target it cannot quite reach: tight between obstacles, or behind it): the plan is
    /// cut after its footstep `k` ([`cut_for_completion`]: where it first came about as
    /// near as it ever came), `m` neutral steps are appended (`m` the steps left by
    /// [`steps_left`], with the parity that ends on the target foot; then `m + 2`,
    /// `m + 4`), and the projected solve pulls the whole chain onto the target. Returns
    /// the first valid plan; `None` when none converges.
    pub fn complete(&self, footsteps: &[Footstep]) -> Option<Vec<Footstep>> {
        if footsteps.len() < 2 {
            return None;
        }
        let ch = Chain::of(self.robot, footsteps);
        let k = cut_for_completion(self.robot, footsteps, self.target.1)?;
        let same = footsteps[k].foot == self.target.0;
        let left = steps_left(self.robot, footsteps[k].pose, self.target.1);
        let mut m = (left.ceil() as usize).max(1);
        if m.is_multiple_of(2) != same {
            m += 1;
        }
        for extra in [0, 2, 4] {
            if self.expired() {
                return None;
            }
            let mut c = Chain {
                start: ch.start,
                d: ch.d[..k].to_vec(),
            };
            c.d.resize(k + m + extra, [0.0; 3]);
            if let Some(f) = self.solve(c, false) {
                return Some(f);
            }
        }
        None
    }

    /// Tries to shorten a valid plan by two steps (several ways of removing two
    /// consecutive steps); `None` when none converges. With `hard`, each cut is tried
    /// with projection after every iteration; with `soft`, then (or only, without `hard`:
    /// for a plan the hard pass is known to fail on) the two likeliest cuts with
    /// feasibility as a penalty (projecting only to accept): slower, and it finds more.
    pub fn shorten(&self, footsteps: &[Footstep], hard: bool, soft: bool) -> Option<Vec<Footstep>> {
        let ch = Chain::of(self.robot, footsteps);
        let n = ch.d.len();
        if n < 3 {
            return None;
        }
        let mut seen = Vec::new();
        for k in self.cuts(&ch) {
            if !seen.contains(&k) {
                seen.push(k);
            }
        }
        // A long plan: each cut over its window first (cheap), then as a short one.
        // A plan ending in a keyhole (its end tolerance widened past the usual margin by
        // the anytime planner) gets windows too, whatever its length, after the whole-plan
        // cuts: a whole-plan solve may move its last steps out of the keyhole, where a
        // window before them keeps them (keyhole plans of 28 and 39 steps: 26 and 29;
        // windows first instead made a third, 32 steps, 34).
        let keyhole = self.goal_tolerance > 1.0 && n <= WINDOW_ABOVE;
        let long = n > WINDOW_ABOVE || keyhole;
        // (windowed, soft, cuts). The soft passes, slower, for the two likeliest cuts:
        // feasibility as a penalty lets the steps slide along the set's boundary, which
        // projecting after every iteration does not.
        let passes: &[(bool, bool, usize)] = if keyhole {
            &[
                (false, false, usize::MAX),
                (false, true, 2),
                (true, false, usize::MAX),
                (true, true, 2),
            ]
        } else {
            &[
                (true, false, usize::MAX),
                (false, false, usize::MAX),
                (true, true, 2),
                (false, true, 2),
            ]
        };
        for &(windowed, soft_pass, count) in passes {
            if windowed && !long || soft_pass && !soft || !soft_pass && !hard {
                continue;
            }
            for &k in seen.iter().take(count) {
                let f = if windowed {
                    self.solve_window(footsteps, &ch, k, soft_pass)
                } else {
                    let mut c = ch.clone();
                    c.d.drain(k..k + 2);
                    self.solve(c, soft_pass)
                };
                if f.is_some() {
                    return f;
                }
            }
        }
        None
    }
}

impl Shortener<'_> {
    /// The cut `k..k + 2` of a long plan solved over the window of its steps
    /// `a..b` = `k − WINDOW_HALF .. k + 2 + WINDOW_HALF` (within the plan): the window's
    /// other steps close the gap, ending within [`WINDOW_END_TOLERANCE`] of the footstep
    /// `b` (or on the target, for a window that reaches it); the steps before `a` stay,
    /// the rest is carried from the window's end by its own displacements. The whole
    /// plan is checked (reach and [`check_footsteps`]) before it is returned.
    fn solve_window(
        &self,
        footsteps: &[Footstep],
        ch: &Chain,
        k: usize,
        soft: bool,
    ) -> Option<Vec<Footstep>> {
        let n = ch.d.len();
        let a = k.saturating_sub(WINDOW_HALF);
        let b = (k + 2 + WINDOW_HALF).min(n);
        if a == 0 && b == n {
            let mut c = ch.clone();
            c.d.drain(k..k + 2);
            return self.solve(c, soft);
        }
        let mut d = ch.d[a..b].to_vec();
        d.drain(k - a..k - a + 2);
        let sub = Chain {
            start: (footsteps[a].foot, footsteps[a].pose),
            d,
        };
        let end = footsteps[b];
        let window = Shortener {
            robot: self.robot,
            clip: self.clip.clone(),
            circles: self.circles,
            polygons: self.polygons,
            target: if b == n {
                self.target
            } else {
                (end.foot, end.pose)
            },
            iterations: self.iterations,
            deadline: self.deadline,
            goal_tolerance: if b == n {
                self.goal_tolerance
            } else {
                WINDOW_END_TOLERANCE
            },
        };
        let w = window.solve(sub, soft)?;
        let mut f = footsteps[..a].to_vec();
        f.extend_from_slice(&w);
        // The rest, by its own displacements from the window's end.
        let rest = Chain {
            start: (end.foot, w[w.len() - 1].pose),
            d: ch.d[b..].to_vec(),
        };
        f.extend(
            self.poses(&rest)
                .into_iter()
                .skip(1)
                .map(|(foot, pose)| Footstep { foot, pose }),
        );
        let last = f[f.len() - 1];
        (self.reaches(&[(last.foot, last.pose)])
            && check_footsteps_with(&self.clip, self.robot, &f, self.circles, self.polygons)
                .is_empty())
        .then_some(f)
    }
}

/// Columns `d pose_i / d u_j` (x, y, θ rows) for the footstep `j` placed from a support
/// with heading sine/cosine `sn`/`cs`, `pj` the footstep's pose, `pi` a later one.
#[inline]
fn pose_jac(pi: Pose2, pj: Pose2, sn: Real, cs: Real, s: [Real; 3]) -> [[Real; 3]; 3] {
    [
        [cs * s[0], sn * s[0], 0.0],
        [-sn * s[1], cs * s[1], 0.0],
        [-(pi.y - pj.y) * s[2], (pi.x - pj.x) * s[2], s[2]],
    ]
}

/// Central-difference gradient of `f` in the pose.
fn num_grad(p: Pose2, f: impl Fn(Pose2) -> Real) -> [Real; 3] {
    let h = 1e-6;
    [
        (f(Pose2::new(p.x + h, p.y, p.theta)) - f(Pose2::new(p.x - h, p.y, p.theta))) / (2.0 * h),
        (f(Pose2::new(p.x, p.y + h, p.theta)) - f(Pose2::new(p.x, p.y - h, p.theta))) / (2.0 * h),
        (f(Pose2::new(p.x, p.y, p.theta + h)) - f(Pose2::new(p.x, p.y, p.theta - h))) / (2.0 * h),
    ]
}

/// `Σ a[k]·b[k]` over the shorter length, with four partial sums (the compiler can keep
/// them in vector registers; the Cholesky's and the normal equations' inner loop).
#[inline]
fn dot(a: &[Real], b: &[Real]) -> Real {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for k in 0..4 {
            acc[k] += x[k] * y[k];
        }
    }
    let tail: Real = ra.iter().zip(rb).map(|(x, y)| x * y).sum();
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

/// Solves `A x = b` for a symmetric positive definite `m × m` `A` (Cholesky, in place:
/// the factor's rows `L[i][..=i]` overwrite `A`'s lower triangle).
fn solve_spd(a: &mut [Real], b: &[Real], m: usize) -> Option<Vec<Real>> {
    for j in 0..m {
        let row_j = &a[j * m..j * m + j];
        let d = a[j * m + j] - dot(row_j, row_j);
        if d <= 0.0 || !d.is_finite() {
            return None;
        }
        let d = d.sqrt();
        a[j * m + j] = d;
        for i in j + 1..m {
            let (upper, lower) = a.split_at_mut(i * m);
            let row_j = &upper[j * m..j * m + j];
            lower[j] = (lower[j] - dot(&lower[..j], row_j)) / d;
        }
    }
    let mut y = b.to_vec();
    for i in 0..m {
        let row = &a[i * m..=i * m + i];
        y[i] = (y[i] - dot(&row[..i], &y[..i])) / row[i];
    }
    for i in (0..m).rev() {
        let mut v = y[i];
        for k in i + 1..m {
            v -= a[k * m + i] * y[k];
        }
        y[i] = v / a[i * m + i];
    }
    Some(y)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::check_footsteps;

    /// A planner's shortener among circles, 30 iterations, no deadline.
    fn planner_shortener<'a>(
        p: &'a crate::planner::Planner,
        circles: &'a [Circle],
        target: (Foot, Pose2),
    ) -> Shortener<'a> {
        Shortener {
            robot: &p.robot,
            clip: p.clip.clone(),
            circles,
            polygons: &[],
            target,
            iterations: 30,
            deadline: None,
            goal_tolerance: 1.0,
        }
    }

    /// A shortener in a scene without obstacles, target 1 m ahead (for the tests of
    /// its kinematics, which do not solve).
    fn open_shortener(robot: &RobotConfig) -> Shortener<'_> {
        Shortener {
            robot,
            clip: StepClip::new(robot),
            circles: &[],
            polygons: &[],
            target: (Foot::Right, Pose2::new(1.0, 0.0, 0.0)),
            iterations: 30,
            deadline: None,
            goal_tolerance: 1.0,
        }
    }

    /// The projected solve slides steps along the step set's boundary: from a roll-out
    /// of the NAO-like model (an asymmetric set: most of its steps end on the toe-in or
    /// inward limit), removing any two consecutive steps and re-solving with the
    /// default 30 iterations finds a plan two steps shorter for nearly every cut.
    /// Before the active set ([`Shortener::restrict_to_boundary`]) none of the 19 did.
    /// The second start's roll-out turns with its swing foot grazing the support foot:
    /// 1 of its 43 cuts converged with the set's boundary alone in the active set,
    /// most do with the support foot in it too.
    #[test]
    fn projected_solves_slide_along_the_boundary() {
        for start in [
            Pose2::new(-0.471_042_8, -0.561_531_2, -3.069_615_6),
            Pose2::new(-1.332_046_5, -1.711_289_5, -1.987_755_1),
        ] {
            shortens_most_cuts((Foot::Right, start));
        }
    }

    fn shortens_most_cuts(start: (Foot, Pose2)) {
        let m = crate::model::Model::load(std::path::Path::new("models/nao-like")).unwrap();
        let mut p = crate::planner::Planner::new(&m);
        let circles = [Circle::new(0.31, 0.0, 0.25)];
        let target = (Foot::Right, Pose2::new(0.0, 0.0, 0.0));
        let mut req = crate::planner::PlanRequest::new(start, target);
        req.obstacles = circles.to_vec();
        let plan = p.plan(&req).unwrap();
        assert!(plan.valid && plan.steps >= 12, "{plan:?}");
        let sh = planner_shortener(&p, &circles, target);
        let ch = Chain::of(&p.robot, &plan.footsteps);
        let n = ch.d.len();
        let mut shortened = 0;
        for k in 0..n - 1 {
            let mut c = ch.clone();
            c.d.drain(k..k + 2);
            if let Some(f) = sh.solve(c, false) {
                assert_eq!(f.len(), plan.footsteps.len() - 2);
                assert!(check_footsteps(&p.robot, &f, &circles, &[]).is_empty());
                shortened += 1;
            }
        }
        assert!(2 * shortened > n - 1, "{shortened} of {} cuts", n - 1);
    }

    /// A plan that circles near the target instead of reaching it (its last footsteps
    /// replaced by steps on the spot, 4–16 cm short) is completed into a valid plan
    /// that reaches it, no longer than the original plan plus the few steps added.
    #[test]
    fn a_plan_that_stops_short_is_completed() {
        let m = crate::model::Model::load(std::path::Path::new("models/nao-like")).unwrap();
        let mut p = crate::planner::Planner::new(&m);
        let circles = [Circle::new(0.31, 0.0, 0.25)];
        let target = (Foot::Right, Pose2::new(0.0, 0.0, 0.0));
        let mut completed = 0;
        for start in [
            (Foot::Left, Pose2::new(-1.2, 0.5, 0.3)),
            (Foot::Right, Pose2::new(-0.9, -0.8, 1.2)),
            (Foot::Left, Pose2::new(-1.5, 0.2, -0.4)),
        ] {
            let mut req = crate::planner::PlanRequest::new(start, target);
            req.obstacles = circles.to_vec();
            let plan = p.plan(&req).unwrap();
            assert!(plan.valid, "{plan:?}");
            // Cut where the plan is still 4–16 cm away, then mark time there.
            let far = |f: &Footstep| (f.pose.position() - target.1.position()).norm();
            let Some(k) = plan
                .footsteps
                .iter()
                .rposition(|f| far(f) > 0.04 && far(f) < 0.16)
            else {
                continue;
            };
            let mut stuck = plan.footsteps[..=k].to_vec();
            for _ in 0..20 {
                let last = stuck[stuck.len() - 1];
                let (s, c) = last.pose.theta.sin_cos();
                let pose = sim::place_foot(&p.robot, last.pose, s, c, last.foot, [0.0; 3]);
                stuck.push(Footstep {
                    foot: last.foot.other(),
                    pose,
                });
            }
            let sh = planner_shortener(&p, &circles, target);
            let f = sh.complete(&stuck).expect("completed");
            assert!(check_footsteps(&p.robot, &f, &circles, &[]).is_empty());
            let end = f[f.len() - 1];
            assert_eq!(end.foot, target.0);
            assert!(
                (end.pose.position() - target.1.position()).norm() < p.robot.distance_tolerance
            );
            assert!(
                f.len() <= plan.footsteps.len() + 4,
                "{} against {}",
                f.len(),
                plan.footsteps.len()
            );
            completed += 1;
        }
        assert!(completed >= 2, "{completed} plans cut and completed");
    }

    /// The end pose `cuts` predicts for removing steps `k, k + 1` (the rest moved
    /// rigidly from footstep `k + 2` onto footstep `k`) is the removed chain's end pose.
    #[test]
    fn a_cut_moves_the_rest_of_the_plan_rigidly() {
        let robot = RobotConfig::default();
        let sh = open_shortener(&robot);
        let d: Vec<[Real; 3]> = (0..9)
            .map(|i| {
                let x = f64::from(i);
                [0.03 + 0.01 * x.sin(), 0.01 * x.cos(), 0.2 * (0.7 * x).sin()]
            })
            .collect();
        let ch = Chain {
            start: (Foot::Left, Pose2::new(0.2, -0.1, 0.4)),
            d,
        };
        let poses = sh.poses(&ch);
        let n = ch.d.len();
        for k in 0..n - 1 {
            let predicted = poses[k].1.compose(poses[k + 2].1.relative(poses[n].1));
            let mut c = ch.clone();
            c.d.drain(k..k + 2);
            let end = *sh.poses(&c).last().unwrap();
            assert_eq!(end.0, poses[n].0);
            assert!(
                (end.1.x - predicted.x).abs() < 1e-12
                    && (end.1.y - predicted.y).abs() < 1e-12
                    && wrap_angle(end.1.theta - predicted.theta).abs() < 1e-12,
                "cut {k}: {:?} against {predicted:?}",
                end.1
            );
        }
    }

    /// The analytic chain Jacobian matches finite differences of the kinematics.
    #[test]
    fn chain_jacobian_matches_finite_differences() {
        let robot = RobotConfig::default();
        let sh = open_shortener(&robot);
        let ch = Chain {
            start: (Foot::Left, Pose2::new(0.1, -0.2, 0.7)),
            d: vec![
                [0.05, 0.01, 0.2],
                [0.03, -0.02, -0.1],
                [0.06, 0.0, 0.25],
                [0.0, 0.02, 0.1],
            ],
        };
        let s = [robot.max_forward, robot.max_lateral, robot.max_rotation()];
        let poses = sh.poses(&ch);
        let n = ch.d.len();
        for j in 1..=n {
            let (sn, cs) = poses[j - 1].1.theta.sin_cos();
            for i in j..=n {
                let cols = pose_jac(poses[i].1, poses[j].1, sn, cs, s);
                for c in 0..3 {
                    let h = 1e-6;
                    let mut a = ch.clone();
                    a.d[j - 1][c] += h * s[c];
                    let mut b = ch.clone();
                    b.d[j - 1][c] -= h * s[c];
                    let (pa, pb) = (sh.poses(&a)[i].1, sh.poses(&b)[i].1);
                    let fd = [
                        (pa.x - pb.x) / (2.0 * h),
                        (pa.y - pb.y) / (2.0 * h),
                        wrap_angle(pa.theta - pb.theta) / (2.0 * h),
                    ];
                    for k in 0..3 {
                        assert!(
                            (fd[k] - cols[c][k]).abs() < 1e-5,
                            "i {i} j {j} c {c} k {k}: {} vs {}",
                            fd[k],
                            cols[c][k]
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn cholesky_solves() {
        let mut a = vec![4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0];
        let a0 = a.clone();
        let b = [1.0, -2.0, 0.5];
        let x = solve_spd(&mut a, &b, 3).unwrap();
        for i in 0..3 {
            let v: Real = (0..3).map(|k| a0[i * 3 + k] * x[k]).sum();
            assert!((v - b[i]).abs() < 1e-12);
        }
        assert!(solve_spd(&mut [0.0], &[1.0], 1).is_none());
    }

    #[test]
    fn cholesky_solves_systems_longer_than_the_dot_products_chunks() {
        // A = Bᵀ B + I for a fixed pseudo-random B, 13 × 13 (chunks of 4 and a remainder).
        let m = 13;
        let b: Vec<Real> = (0..m * m)
            .map(|i| ((i * 7919 % 101) as Real / 50.0) - 1.0)
            .collect();
        let mut a = vec![0.0; m * m];
        for i in 0..m {
            for j in 0..m {
                a[i * m + j] = (0..m).map(|k| b[k * m + i] * b[k * m + j]).sum::<Real>()
                    + if i == j { 1.0 } else { 0.0 };
            }
        }
        let a0 = a.clone();
        let rhs: Vec<Real> = (0..m).map(|i| (i as Real).sin()).collect();
        let x = solve_spd(&mut a, &rhs, m).unwrap();
        for i in 0..m {
            let v: Real = (0..m).map(|k| a0[i * m + k] * x[k]).sum();
            assert!((v - rhs[i]).abs() < 1e-9, "row {i}: {v} vs {}", rhs[i]);
        }
        assert_eq!(dot(&[1.0, 2.0, 3.0, 4.0, 5.0], &[1.0; 5]), 15.0);
    }

    #[test]
    fn stretched_windows_keep_the_ends_and_drop_two_steps() {
        let robot = RobotConfig::default();
        let sh = open_shortener(&robot);
        // A curving plan of 20 steps.
        let mut ch = Chain {
            start: (Foot::Left, Pose2::new(0.0, 0.0, 0.3)),
            d: Vec::new(),
        };
        for k in 0..20 {
            ch.d.push([0.04, 0.0, if k % 2 == 0 { 0.15 } else { -0.05 }]);
        }
        let old = ch.footsteps(&robot);
        let n = 20;
        for (a, b) in [(0, n), (0, n / 3), (n / 2, n), (n / 3, 2 * n / 3)] {
            let c = sh.stretched_window(&old, a, b);
            assert_eq!(c.d.len(), n - 2);
            let new = c.footsteps(&robot);
            let close = |p: Pose2, q: Pose2| {
                (p.x - q.x).abs() < 1e-9
                    && (p.y - q.y).abs() < 1e-9
                    && wrap_angle(p.theta - q.theta).abs() < 1e-9
            };
            for j in 0..=n - 2 {
                assert_eq!(new[j].foot, old[j].foot, "feet alternate as before");
                if j <= a {
                    assert!(close(new[j].pose, old[j].pose), "window {a}..{b}: {j} kept");
                } else if j + 2 > b {
                    assert!(
                        close(new[j].pose, old[j + 2].pose),
                        "window {a}..{b}: {j} shifted"
                    );
                }
            }
        }
    }

    #[test]
    fn circle_penetration_is_signed_distance() {
        let p = Pose2::new(0.0, 0.0, 0.0);
        // 0.1 m ahead of the toe: distance 0.1, radius 0.05 → −0.05.
        let c = Circle::new(0.17, 0.0, 0.05);
        assert!((circle_pen(p, 0.14, 0.08, &c, 0.0) + 0.05).abs() < 1e-12);
        // Centre inside the foot, 0.02 from the side edge.
        let c = Circle::new(0.0, 0.02, 0.01);
        assert!((circle_pen(p, 0.14, 0.08, &c, 0.0) - 0.03).abs() < 1e-12);
    }
}

#[cfg(test)]
mod window_tests {
    use super::*;
    use crate::experiments::scenes::{generate_spread, SceneKind, Spread};
    use crate::planner::{check_footsteps, PlanRequest, Planner};

    /// A long plan's cuts solved over their windows: every plan returned is valid, two
    /// steps shorter, reaches the target, and keeps the footsteps before its window;
    /// some cut succeeds (raw roll-outs across 4–8 m of clutter have slack).
    #[test]
    fn windowed_cuts_return_only_valid_shorter_plans() {
        let mut p = Planner::embedded().unwrap();
        let spread = Spread::parse_distance("4,8").unwrap();
        let mut shortened = 0;
        for i in 0..6 {
            let s = generate_spread(SceneKind::Clutter, p.robot(), 800, i, &spread).unwrap();
            let mut req = PlanRequest::from_scene(&s);
            req.guard = true;
            let plan = p.plan(&req).unwrap();
            if !plan.valid {
                continue;
            }
            let f = plan.footsteps;
            let sh = Shortener {
                robot: &p.robot,
                clip: p.clip.clone(),
                circles: &s.circles,
                polygons: &s.polygons,
                target: s.target,
                iterations: 30,
                deadline: None,
                goal_tolerance: 1.0,
            };
            let ch = Chain::of(sh.robot, &f);
            let n = ch.d.len();
            assert!(n > WINDOW_ABOVE, "scene {i}: {n} steps");
            for k in sh.cuts(&ch) {
                let Some(g) = sh.solve_window(&f, &ch, k, false) else {
                    continue;
                };
                shortened += 1;
                assert_eq!(g.len(), f.len() - 2, "scene {i} cut {k}");
                assert!(check_footsteps(&p.robot, &g, &s.circles, &s.polygons).is_empty());
                let poses: Vec<(Foot, Pose2)> = g.iter().map(|x| (x.foot, x.pose)).collect();
                assert!(sh.reaches(&poses), "scene {i} cut {k}");
                let a = k.saturating_sub(WINDOW_HALF);
                assert_eq!(g[..=a], f[..=a], "scene {i} cut {k}: before the window");
                // From the window's end on (a window short of the target), the old
                // footsteps two places later, carried by well under a millimetre.
                let b = k + 2 + WINDOW_HALF;
                for j in (b..=n).filter(|_| b < n) {
                    let (x, y) = (g[j - 2], f[j]);
                    assert_eq!(x.foot, y.foot);
                    let moved = (x.pose.position() - y.pose.position()).norm();
                    let turned = wrap_angle(x.pose.theta - y.pose.theta).abs();
                    assert!(
                        moved < 5e-4 && turned < 1e-4,
                        "scene {i} cut {k} footstep {j}: {moved} m, {turned} rad"
                    );
                }
            }
        }
        assert!(shortened > 0);
    }
}
