//! The long-search reference: for a scene, the shortest plan a long beam search finds
//! (the "best known" steps of issue 9's targets), and a cheap proven lower bound.
//!
//! # The search
//! * **Successors** — a fixed lattice of displacements spanning the feasible set
//!   ([`step_lattice`]: a 7 × 7 × 9 grid of the action box in ellipsoid-normalised
//!   units, points outside the ellipsoid moved radially onto it, then into the robot's
//!   own step set where that is not the ellipsoid, duplicates merged: about 300 steps,
//!   most on the boundary where the long steps are), placed from the support
//!   foot's neutral pose as the environment does, each footstep checked exactly against
//!   every circle and polygon.
//! * **Final step** — from every state whose swing foot is the target foot, the step
//!   that puts it *exactly* on the target is computed and taken when it is feasible and
//!   clear; otherwise that step clipped into the feasible set, when it lands within the
//!   goal tolerances (98 % of them, a safety margin) and clear. Where the exact target
//!   foot cuts an obstacle (FO with a 0.25 m ball), the target moved straight back in
//!   1 mm steps until clear (at most the tolerance) stands for it, as for ARA*.
//! * **Beam** — breadth-first by steps (every step costs 1), keeping the
//!   [`ReferenceConfig::beam_width`] best states of each depth, ranked by a cost-to-go
//!   estimate in steps: the 2-D shortest-path distance to the target among the obstacles
//!   inflated by the foot's half-width (16-connected grid Dijkstra, from the robot's
//!   "body" — midway between the support foot and its neutral partner — at the end),
//!   walked after turning in place by a fraction β ∈ {0, ¼, ½, ¾, 1} of the angle between
//!   the foot and the path: `|β|/Δθ_max + √((D / v)² + (R / Δθ_max)²)`, with `v` the
//!   feasible set's reach in the remaining direction and `R` the turn still owed to the
//!   target heading (a step does `u` of its translation and `w` of its rotation with
//!   `u² + w² ≤ 1`), the best β kept. Near-identical states (same foot,
//!   1 cm, 2°) are merged, and a state seen at an earlier depth is not kept again. The
//!   first depth at which a final step succeeds gives the plan.
//!
//! It is not optimal (the beam prunes, the lattice is finite) but a long search: a few
//! seconds per scene at the default width. Every plan is checked with
//! [`check_scene_plan`] before it is returned.
//!
//! # Best known
//! The beam alone is about as strong as the anytime planner, not stronger (its ranking,
//! not its width, limits it). [`best_known`] keeps the shortest of the beam, long
//! deterministic runs of the anytime planner (thousands of perturbed roll-outs, each
//! shortened by trajectory optimization) and the best of them with every tail
//! re-planned from its footsteps ([`improve_tails`]). Measured and dropped: a beam
//! ranked by actor roll-outs from its states (the "pilot" of a roll-out algorithm) or
//! by the critic's forecast — no shorter plans than the plain beam on NO and WALL.
//!
//! # Lower bound
//! [`lower_bound`] is [`crate::planner::StepBound`]: heading changes by at most the set's
//! largest rotation per step, and a foot moves at most `2·reach + 2·spacing·sin(Δθ_max/2)`
//! in two steps — valid for every step set, cheap and loose (about 75 % of the true count
//! on open ground).

use crate::env::sim::{displacement_between, place_foot};
use crate::error::{Error, Result};
use crate::geom::{wrap_angle, Foot, Pose2, Real, Vec2};
use crate::planner::Planner;
use crate::robot::RobotConfig;
use crate::scene::Scene;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashSet};
use std::time::Instant;

/// Settings of the long search.
#[derive(Debug, Clone, PartialEq)]
pub struct ReferenceConfig {
    /// States kept per depth (default 2000).
    pub beam_width: usize,
    /// Deepest plan searched (default 200 steps).
    pub max_steps: usize,
    /// Cell of the 2-D distance grid, m (default 0.02).
    pub grid_cell: Real,
    /// Margin of the grid around the scene, m (default 1.0): the search stays inside.
    pub margin: Real,
}

impl Default for ReferenceConfig {
    fn default() -> Self {
        Self {
            beam_width: 2000,
            max_steps: 200,
            grid_cell: 0.02,
            margin: 1.0,
        }
    }
}

/// The reference plan of a scene.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReferencePlan {
    /// The footsteps, the start support foot first.
    pub footsteps: Vec<(Foot, Pose2)>,
    /// `footsteps.len() − 1`.
    pub steps: usize,
    /// [`lower_bound`] of the scene.
    pub lower_bound: usize,
    /// Wall time, s.
    pub time_s: Real,
    /// Which search found it (`beam`, `anytime-s<seed>`, `…+tails`).
    pub source: String,
}

/// The successor displacements for a **right** support foot (a left one mirrors `dy`,
/// `dθ`), in the real support frame relative to the neutral pose (see the module docs).
#[must_use]
pub fn step_lattice(robot: &RobotConfig) -> Vec<[Real; 3]> {
    let ux = [-1.0, -0.5, 0.0, 0.25, 0.5, 0.75, 1.0];
    let uy = [-1.0, -2.0 / 3.0, -1.0 / 3.0, 0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0];
    let ut = [-1.0, -0.75, -0.5, -0.25, 0.0, 0.25, 0.5, 0.75, 1.0];
    let rot = robot.max_rotation();
    // Into the robot's own step set (an ellipsoid's lattice point is already inside;
    // another set's may not be, and a step may put the swing foot on the support foot).
    let clip = crate::env::sim::StepClip::new(robot);
    let mut out: Vec<[Real; 3]> = Vec::new();
    let (mut seen, mut clipped) = (HashSet::new(), HashSet::new());
    for &a in &ux {
        for &b in &uy {
            for &c in &ut {
                let n = (a * a + b * b + c * c as Real).sqrt();
                let k = if n > 1.0 { (1.0 - 1e-12) / n } else { 1.0 };
                let u = [a * k, b * k, c * k];
                if !seen.insert(u.map(|v| (v * 1000.0).round() as i64)) {
                    continue;
                }
                let fx = if u[0] >= 0.0 {
                    robot.max_forward
                } else {
                    robot.max_backward
                };
                let d = [u[0] * fx, u[1] * robot.max_lateral, u[2] * rot];
                let d = if clip.feasible(Foot::Right, d, 0.0) {
                    d
                } else {
                    clip.clip(Foot::Right, d)
                };
                if clipped.insert(d.map(|v| (v * 1e5).round() as i64)) {
                    out.push(d);
                }
            }
        }
    }
    out
}

/// Checks a scene plan exactly: the first footstep is the start, sides alternate, every
/// displacement is feasible (relative slack 1e-9), no footstep after the start overlaps
/// a circle or a polygon, and the last footstep is the target foot within the goal
/// tolerances. Returns the problems (empty: sound).
#[must_use]
pub fn check_scene_plan(
    robot: &RobotConfig,
    footsteps: &[(Foot, Pose2)],
    scene: &Scene,
) -> Vec<String> {
    if footsteps.is_empty() {
        return vec!["empty plan".into()];
    }
    let fs: Vec<crate::planner::Footstep> = footsteps
        .iter()
        .map(|&(foot, pose)| crate::planner::Footstep { foot, pose })
        .collect();
    let mut problems = crate::planner::check_scene_plan(robot, &fs, scene);
    let last = footsteps[footsteps.len() - 1];
    if !reached(robot, last, scene.target) {
        problems.push("the last footstep is not the target foot on the target".into());
    }
    problems
}

/// The environment's goal test: the target foot within the distance and angle tolerances.
fn reached(robot: &RobotConfig, foot: (Foot, Pose2), target: (Foot, Pose2)) -> bool {
    foot.0 == target.0
        && (foot.1.position() - target.1.position()).norm() < robot.distance_tolerance
        && wrap_angle(foot.1.theta - target.1.theta).abs() < robot.angle_tolerance()
}

/// A proven lower bound on the steps of any plan of the scene (module docs).
#[must_use]
pub fn lower_bound(robot: &RobotConfig, scene: &Scene) -> usize {
    crate::planner::StepBound::new(robot, &crate::stepset::StepGeometry::new(robot))
        .steps(scene.start, scene.target)
}

/// The goal pose the exact final step aims at: the target, or where the target foot cuts
/// an obstacle, the target moved straight back in 1 mm steps until clear (within the
/// tolerance). `None`: no such pose.
#[must_use]
pub fn goal_pose(robot: &RobotConfig, scene: &Scene) -> Option<Pose2> {
    crate::search::lattice::ara_goal(robot, scene.target.1, &scene.circles, &scene.polygons)
        .map(|(p, _)| p)
}

/// The 2-D distance grid and its path directions.
struct Field {
    x0: Real,
    y0: Real,
    cell: Real,
    w: i64,
    h: i64,
    /// Distance to the target, m (∞: unreachable).
    dist: Vec<f32>,
    /// Direction of the path from the cell, rad.
    dir: Vec<f32>,
    /// Clearance of the cell centre from every obstacle, m (signed).
    clear: Vec<f32>,
}

impl Field {
    fn new(scene: &Scene, robot: &RobotConfig, cfg: &ReferenceConfig) -> Result<Self> {
        let (lo, hi) = scene.planning_bounds(cfg.margin);
        let cell = cfg.grid_cell;
        let (x0, y0) = (lo.x - cfg.margin, lo.y - cfg.margin);
        let w = ((hi.x + cfg.margin - x0) / cell).ceil() as i64 + 1;
        let h = ((hi.y + cfg.margin - y0) / cell).ceil() as i64 + 1;
        if w * h > 25_000_000 {
            return Err(Error::InvalidInput(format!(
                "scene too large for the reference grid: {w} x {h} cells"
            )));
        }
        let n = (w * h) as usize;
        let mut clear = vec![f32::INFINITY; n];
        for y in 0..h {
            for x in 0..w {
                let p = Vec2::new(x0 + (x as Real + 0.5) * cell, y0 + (y as Real + 0.5) * cell);
                let mut c = Real::INFINITY;
                for o in &scene.circles {
                    c = c.min((p - o.center).norm() - o.radius);
                }
                for o in &scene.polygons {
                    c = c.min(o.signed_distance(p));
                }
                clear[(y * w + x) as usize] = c as f32;
            }
        }
        // A clear foot's centre is at least half its width from every obstacle; its cell
        // centre at most half a cell diagonal further.
        let inflate = (0.5 * robot.foot_width.min(robot.foot_length) - cell * 0.7072).max(0.0);
        let blocked: Vec<bool> = clear.iter().map(|&c| Real::from(c) < inflate).collect();
        let mut f = Field {
            x0,
            y0,
            cell,
            w,
            h,
            dist: vec![f32::INFINITY; n],
            dir: vec![0.0; n],
            clear,
        };
        let t = body(robot, scene.target).position();
        let Some(ti) = f.index(t) else {
            return Err(Error::InvalidInput(
                "target outside the reference grid".into(),
            ));
        };
        // 16-connected Dijkstra from the target, in µm.
        let moves: Vec<(i64, i64, u64)> = [(1, 0), (0, 1), (1, 1), (1, 2), (2, 1)]
            .iter()
            .flat_map(|&(a, b): &(i64, i64)| {
                let mut v = vec![
                    (a, b),
                    (-a, b),
                    (a, -b),
                    (-a, -b),
                    (b, a),
                    (-b, a),
                    (b, -a),
                    (-b, -a),
                ];
                v.sort_unstable();
                v.dedup();
                v
            })
            .collect::<HashSet<_>>()
            .into_iter()
            .map(|(a, b)| (a, b, ((a as Real).hypot(b as Real) * cell * 1e6) as u64))
            .collect();
        let mut d = vec![u64::MAX; n];
        let mut parent = vec![usize::MAX; n];
        let mut heap = BinaryHeap::new();
        d[ti] = 0;
        parent[ti] = ti;
        heap.push(Reverse((0u64, ti)));
        while let Some(Reverse((dv, i))) = heap.pop() {
            if dv > d[i] {
                continue;
            }
            let (x, y) = ((i as i64) % w, (i as i64) / w);
            for &(a, b, c) in &moves {
                let (nx, ny) = (x + a, y + b);
                if nx < 0 || ny < 0 || nx >= w || ny >= h {
                    continue;
                }
                let j = (ny * w + nx) as usize;
                if blocked[j] {
                    continue;
                }
                // Knight moves need both cells they cross free.
                if a.abs() + b.abs() == 3 {
                    let (hx, hy) = (x + a / 2, y + b / 2);
                    let (kx, ky) = (x + a - a / 2, y + b - b / 2);
                    let idx = |px: i64, py: i64| (py * w + px) as usize;
                    if blocked[idx(hx, hy)] || blocked[idx(kx, ky)] {
                        continue;
                    }
                }
                let nd = dv + c;
                if nd < d[j] {
                    d[j] = nd;
                    parent[j] = i;
                    heap.push(Reverse((nd, j)));
                }
            }
        }
        for (i, &di) in d.iter().enumerate() {
            if di == u64::MAX {
                continue;
            }
            f.dist[i] = (di as f64 * 1e-6) as f32;
            // The direction toward the ancestor ~10 cells up the tree.
            let mut a = i;
            for _ in 0..10 {
                a = parent[a];
            }
            let (x, y) = ((i as i64) % w, (i as i64) / w);
            let (ax, ay) = ((a as i64) % w, (a as i64) / w);
            f.dir[i] = if a == i {
                0.0
            } else {
                ((ay - y) as f32).atan2((ax - x) as f32)
            };
        }
        Ok(f)
    }

    #[inline]
    fn index(&self, p: Vec2) -> Option<usize> {
        let x = ((p.x - self.x0) / self.cell).floor();
        let y = ((p.y - self.y0) / self.cell).floor();
        if x < 0.0 || y < 0.0 || x >= self.w as Real || y >= self.h as Real {
            return None;
        }
        Some((y as i64 * self.w + x as i64) as usize)
    }
}

/// The robot's "body" of a support foot: midway to where the other foot stands at rest.
#[inline]
fn body(robot: &RobotConfig, (f, p): (Foot, Pose2)) -> Pose2 {
    let o = 0.5 * f.sigma() * robot.feet_spacing;
    let (s, c) = p.theta.sin_cos();
    Pose2::new(p.x - s * o, p.y + c * o, p.theta)
}

/// The cost-to-go estimate (steps) of a support foot, `None`: outside or unreachable.
struct Ranker<'a> {
    field: &'a Field,
    robot: &'a RobotConfig,
    /// The body at the end (see [`body`]).
    target: Pose2,
    fwd: Real,
    bwd: Real,
    lat: Real,
    rot: Real,
}

impl Ranker<'_> {
    /// Walking `d` along direction `dir` either keeping the heading (sidestepping as
    /// needed) or turning to face the path first, turning to the final heading on the
    /// way: a step does `u` of its translation and `v` of its rotation with
    /// `u² + v² ≤ 1`, so `n` steps do translation `T` and rotation `R` (in steps of each)
    /// when `n ≥ √(T² + R²)`.
    #[inline]
    fn h(&self, foot: Foot, p: Pose2) -> Option<f32> {
        let b = body(self.robot, (foot, p));
        let i = self.field.index(b.position())?;
        let d = Real::from(self.field.dist[i]);
        if !d.is_finite() {
            return None;
        }
        let to_t = self.target.position() - b.position();
        // Close to the target the path is the straight line.
        let dir = if to_t.norm() < 0.25 {
            to_t.y.atan2(to_t.x)
        } else {
            Real::from(self.field.dir[i])
        };
        let a = wrap_angle(dir - p.theta);
        let mut best = Real::INFINITY;
        for k in [0.0, 0.25, 0.5, 0.75, 1.0] {
            // Turn by β toward the path in place, then walk at heading offset α − β.
            let beta = k * a;
            let off = a - beta;
            let (s, c) = off.sin_cos();
            let fx = if c >= 0.0 { self.fwd } else { self.bwd };
            let v = 1.0 / ((c / fx).powi(2) + (s / self.lat).powi(2)).sqrt();
            let end = wrap_angle(self.target.theta - p.theta - beta).abs() / self.rot;
            best = best.min(beta.abs() / self.rot + (d / v).hypot(end));
        }
        Some(best as f32)
    }
}

/// The reference plan of a scene (module docs). `Ok(None)`: the search found none.
///
/// # Errors
/// [`Error::InvalidInput`] if the scene does not validate or is too large for the grid.
pub fn reference_plan(
    scene: &Scene,
    robot: &RobotConfig,
    cfg: &ReferenceConfig,
) -> Result<Option<ReferencePlan>> {
    let began = Instant::now();
    scene.validate(robot, false)?;
    if cfg.beam_width == 0
        || cfg.max_steps == 0
        || cfg.grid_cell.is_nan()
        || cfg.grid_cell <= 0.0
        || cfg.margin.is_nan()
        || cfg.margin < 0.0
    {
        return Err(Error::InvalidInput(
            "reference: beam width, max steps and grid cell must be positive".into(),
        ));
    }
    let lb = lower_bound(robot, scene);
    let done = |footsteps: Vec<(Foot, Pose2)>| -> Result<Option<ReferencePlan>> {
        let problems = check_scene_plan(robot, &footsteps, scene);
        if !problems.is_empty() {
            return Err(Error::InvalidInput(format!(
                "reference plan failed its check: {}",
                problems.join("; ")
            )));
        }
        Ok(Some(ReferencePlan {
            steps: footsteps.len() - 1,
            footsteps,
            lower_bound: lb,
            time_s: began.elapsed().as_secs_f64(),
            source: "beam".to_string(),
        }))
    };
    if reached(robot, scene.start, scene.target) {
        return done(vec![scene.start]);
    }
    let field = Field::new(scene, robot, cfg)?;
    let ranker = Ranker {
        field: &field,
        robot,
        target: body(robot, scene.target),
        fwd: robot.max_forward,
        bwd: robot.max_backward,
        lat: robot.max_lateral,
        rot: robot.max_rotation(),
    };
    let goal = goal_pose(robot, scene);
    let steps = step_lattice(robot);
    let (l, w) = (robot.foot_length, robot.foot_width);
    let half_diag = 0.5 * l.hypot(w) + 1e-9;
    let collides = |p: Pose2| -> bool {
        match field.index(p.position()) {
            Some(i) if Real::from(field.clear[i]) > half_diag + field.cell => false,
            _ => scene.foot_collides(robot, p),
        }
    };
    let target_foot = scene.target.0;
    let tol_d = 0.98 * robot.distance_tolerance;
    let tol_a = 0.98 * robot.angle_tolerance();
    // The final step from a support foot whose swing foot is the target foot.
    // Feasible in the robot's own step set (Sigmaban's: the ellipsoid).
    let step_set = crate::env::sim::StepClip::new(robot);
    let final_step = |sf: Foot, sp: Pose2| -> Option<Pose2> {
        if let Some(g) = goal {
            let d = displacement_between(robot, sp, sf, g);
            if step_set.feasible(sf, d, 0.0) {
                return Some(g);
            }
        }
        let d = displacement_between(robot, sp, sf, scene.target.1);
        let d = step_set.clip(sf, crate::env::sim::mirror(sf, d));
        let (s, c) = sp.theta.sin_cos();
        let p = place_foot(robot, sp, s, c, sf, d);
        let ok = (p.position() - scene.target.1.position()).norm() < tol_d
            && wrap_angle(p.theta - scene.target.1.theta).abs() < tol_a
            && step_set.feasible(sf, displacement_between(robot, sp, sf, p), 0.0)
            && !scene.foot_collides(robot, p);
        ok.then_some(p)
    };
    // Arena of kept states: (foot, pose, parent).
    let (dedup_xy, dedup_th): (Real, Real) = (0.01, 2.0);
    let mut arena: Vec<(Foot, Pose2, u32)> = vec![(scene.start.0, scene.start.1, u32::MAX)];
    let mut frontier: Vec<u32> = vec![0];
    let key = |f: Foot, p: Pose2| -> (bool, i32, i32, i32) {
        (
            f == Foot::Left,
            (p.x / dedup_xy).round() as i32,
            (p.y / dedup_xy).round() as i32,
            (wrap_angle(p.theta) / dedup_th.to_radians()).round() as i32,
        )
    };
    let mut kept: HashSet<(bool, i32, i32, i32)> = HashSet::new();
    kept.insert(key(scene.start.0, scene.start.1));
    let path = |arena: &Vec<(Foot, Pose2, u32)>, mut i: u32, last: (Foot, Pose2)| {
        let mut v = vec![last];
        while i != u32::MAX {
            let (f, p, parent) = arena[i as usize];
            v.push((f, p));
            i = parent;
        }
        v.reverse();
        v
    };
    let mut cand: Vec<(f32, u32, Pose2)> = Vec::new();
    // Candidates sorted per depth: 8 × the beam (merging drops many).
    let pool_k = 8;
    for _depth in 1..=cfg.max_steps {
        // A final step from this depth's states?
        let mut best: Option<(u32, Pose2, Real)> = None;
        for &i in &frontier {
            let (sf, sp, _) = arena[i as usize];
            if sf.other() != target_foot {
                continue;
            }
            if let Some(p) = final_step(sf, sp) {
                let err = (p.position() - scene.target.1.position()).norm();
                if best.is_none_or(|b| err < b.2) {
                    best = Some((i, p, err));
                }
            }
        }
        if let Some((i, p, _)) = best {
            return done(path(&arena, i, (target_foot, p)));
        }
        cand.clear();
        for &i in &frontier {
            let (sf, sp, _) = arena[i as usize];
            let (s, c) = sp.theta.sin_cos();
            let sg = sf.sigma();
            for d in &steps {
                let p = place_foot(robot, sp, s, c, sf, [d[0], sg * d[1], sg * d[2]]);
                let Some(h) = ranker.h(sf.other(), p) else {
                    continue;
                };
                if collides(p) {
                    continue;
                }
                cand.push((h, i, p));
            }
        }
        if cand.is_empty() {
            return Ok(None);
        }
        let pool = (pool_k * cfg.beam_width).min(cand.len());
        if pool < cand.len() {
            cand.select_nth_unstable_by(pool, |a, b| a.0.total_cmp(&b.0));
            cand.truncate(pool);
        }
        cand.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
        let mut next = Vec::with_capacity(cfg.beam_width);
        for &(_, parent, p) in &cand {
            let f = arena[parent as usize].0.other();
            if !kept.insert(key(f, p)) {
                continue;
            }
            arena.push((f, p, parent));
            next.push((arena.len() - 1) as u32);
            if next.len() == cfg.beam_width {
                break;
            }
        }
        if next.is_empty() {
            return Ok(None);
        }
        frontier = next;
    }
    Ok(None)
}

/// Settings of [`best_known`].
#[derive(Debug, Clone, PartialEq)]
pub struct BestKnownConfig {
    /// The plain beam ([`reference_plan`]; beam width 0: not run).
    pub beam: ReferenceConfig,
    /// Improvement rounds of each long anytime-planner run (0: none).
    pub anytime_rounds: u32,
    /// Long anytime-planner runs, seeded `0..anytime_seeds`.
    pub anytime_seeds: u64,
    /// Improvement rounds of the anytime runs re-planning the best plan's tails
    /// ([`improve_tails`]; 0: not run).
    pub tail_rounds: u32,
    /// How many of the shortest distinct plans (at most 2 steps longer than the best)
    /// get their tails re-planned.
    pub tail_plans: usize,
}

impl Default for BestKnownConfig {
    fn default() -> Self {
        Self {
            beam: ReferenceConfig::default(),
            anytime_rounds: 3000,
            anytime_seeds: 2,
            tail_rounds: 300,
            tail_plans: 3,
        }
    }
}

/// One search of [`best_known`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Candidate {
    /// Which search (`beam`, `anytime-s<seed>`, `tails`; a plan's own source when one).
    pub source: String,
    /// Its plan's steps (`None`: no plan).
    pub steps: Option<usize>,
    /// Its time, s.
    pub time_s: Real,
}

/// The best known plan of a scene: the shortest of several long searches.
#[derive(Debug, Clone, PartialEq)]
pub struct BestKnown {
    /// The shortest plan (`None`: no search found one); its `source` names the search.
    pub plan: Option<ReferencePlan>,
    /// Every search run, in order.
    pub candidates: Vec<Candidate>,
    /// [`lower_bound`] of the scene.
    pub lower_bound: usize,
    /// Total time, s.
    pub time_s: Real,
}

/// The best known plan of a scene: the shortest of the beam ([`reference_plan`]), long
/// runs of the anytime planner ([`Planner::plan_anytime`] with
/// [`crate::planner::Budget::Rounds`] and no early stop, so deterministic), and the best
/// of those with its tails re-planned ([`improve_tails`]). Ties go to the earlier search.
/// Every plan kept passes [`check_scene_plan`]; the result is never longer than any
/// candidate.
///
/// # Errors
/// As [`reference_plan`]; an anytime plan that reaches but fails the check is an error.
pub fn best_known(
    scene: &Scene,
    planner: &mut Planner,
    cfg: &BestKnownConfig,
) -> Result<BestKnown> {
    let began = Instant::now();
    let robot = planner.robot().clone();
    scene.validate(&robot, false)?;
    let mut best: Option<ReferencePlan> = None;
    let mut candidates = Vec::new();
    let mut plans: Vec<ReferencePlan> = Vec::new();
    let offer = |p: Option<ReferencePlan>,
                 source: &str,
                 t: Instant,
                 best: &mut Option<ReferencePlan>,
                 candidates: &mut Vec<Candidate>,
                 plans: &mut Vec<ReferencePlan>| {
        candidates.push(Candidate {
            source: p.as_ref().map_or(source.to_string(), |p| p.source.clone()),
            steps: p.as_ref().map(|p| p.steps),
            time_s: t.elapsed().as_secs_f64(),
        });
        if let Some(p) = p {
            if best.as_ref().is_none_or(|b| p.steps < b.steps) {
                *best = Some(p.clone());
            }
            plans.push(p);
        }
    };
    if cfg.beam.beam_width > 0 {
        let t = Instant::now();
        offer(
            reference_plan(scene, &robot, &cfg.beam)?,
            "beam",
            t,
            &mut best,
            &mut candidates,
            &mut plans,
        );
    }
    if cfg.anytime_rounds > 0 {
        for seed in 0..cfg.anytime_seeds {
            let t = Instant::now();
            let plan = anytime_plan(scene, planner, cfg.anytime_rounds, seed, cfg.beam.max_steps)?
                .map(|footsteps| ReferencePlan {
                    steps: footsteps.len() - 1,
                    footsteps,
                    lower_bound: lower_bound(&robot, scene),
                    time_s: t.elapsed().as_secs_f64(),
                    source: format!("anytime-s{seed}"),
                });
            offer(
                plan,
                &format!("anytime-s{seed}"),
                t,
                &mut best,
                &mut candidates,
                &mut plans,
            );
        }
    }
    // Re-plan the tails of the shortest plans with the anytime planner.
    if cfg.tail_rounds > 0 {
        let top = best.as_ref().map_or(0, |b| b.steps) + 2;
        let mut done: Vec<Vec<(Foot, Pose2)>> = Vec::new();
        plans.sort_by_key(|p| p.steps);
        let first: Vec<ReferencePlan> = plans.iter().filter(|p| p.steps <= top).cloned().collect();
        for b in &first {
            if done.len() == cfg.tail_plans {
                break;
            }
            if done.contains(&b.footsteps) {
                continue;
            }
            done.push(b.footsteps.clone());
            let t = Instant::now();
            let f = improve_tails(
                scene,
                planner,
                &b.footsteps,
                cfg.tail_rounds,
                cfg.beam.max_steps,
            )?;
            let improved = (f.len() < b.footsteps.len()).then(|| ReferencePlan {
                steps: f.len() - 1,
                source: format!("{}+tails", b.source),
                footsteps: f,
                lower_bound: b.lower_bound,
                time_s: t.elapsed().as_secs_f64(),
            });
            offer(
                improved,
                &format!("{}+tails", b.source),
                t,
                &mut best,
                &mut candidates,
                &mut plans,
            );
        }
    }
    Ok(BestKnown {
        plan: best,
        candidates,
        lower_bound: lower_bound(&robot, scene),
        time_s: began.elapsed().as_secs_f64(),
    })
}

/// The anytime planner's plan of a scene with `rounds` improvement rounds and no early
/// stop (deterministic), checked; `None`: no valid plan.
fn anytime_plan(
    scene: &Scene,
    planner: &mut Planner,
    rounds: u32,
    seed: u64,
    max_steps: usize,
) -> Result<Option<Vec<(Foot, Pose2)>>> {
    use crate::planner::{AnytimeOptions, Budget};
    let opts = AnytimeOptions {
        budget: Budget::Rounds(rounds),
        patience: u32::MAX,
        seed,
        max_steps,
        ..AnytimeOptions::default()
    };
    let a = planner.plan_anytime(scene, &opts)?;
    if !(a.plan.valid && a.plan.reached) {
        return Ok(None);
    }
    let footsteps: Vec<(Foot, Pose2)> = a.plan.footsteps.iter().map(|f| (f.foot, f.pose)).collect();
    let problems = check_scene_plan(planner.robot(), &footsteps, scene);
    if !problems.is_empty() {
        return Err(Error::InvalidInput(format!(
            "anytime plan reported valid failed the check: {}",
            problems.join("; ")
        )));
    }
    Ok(Some(footsteps))
}

/// A plan with its tails re-planned: from each footstep `k` in turn, the anytime planner
/// ([`Planner::plan_anytime`] with `rounds` rounds and no early stop, seeded `k`) plans
/// the rest anew from it, and the first `k` footsteps plus a shorter rest replace the
/// plan. Never longer than `footsteps`; the result is checked.
///
/// # Errors
/// [`Error::InvalidInput`] for a bad scene, or a plan reported valid that fails the check.
pub fn improve_tails(
    scene: &Scene,
    planner: &mut Planner,
    footsteps: &[(Foot, Pose2)],
    rounds: u32,
    max_steps: usize,
) -> Result<Vec<(Foot, Pose2)>> {
    let mut best = footsteps.to_vec();
    // One sweep: re-planning from an earlier footstep again after a later tail improved
    // would give the same (deterministic) rest, no shorter than before.
    let mut k = 1;
    while k + 2 < best.len() - 1 {
        let mut sub = scene.clone();
        sub.start = best[k];
        if sub.validate(planner.robot(), false).is_ok() {
            if let Some(tail) = anytime_plan(&sub, planner, rounds, k as u64, max_steps)? {
                if k + tail.len() < best.len() {
                    let mut f = best[..k].to_vec();
                    f.extend(tail);
                    best = f;
                }
            }
        }
        k += 1;
    }
    let problems = check_scene_plan(planner.robot(), &best, scene);
    if !problems.is_empty() {
        return Err(Error::InvalidInput(format!(
            "re-planned tails failed the check: {}",
            problems.join("; ")
        )));
    }
    Ok(best)
}

/// [`reference_plan`] of many scenes, in parallel (rayon), in order.
#[must_use]
pub fn reference_many(
    scenes: &[Scene],
    robot: &RobotConfig,
    cfg: &ReferenceConfig,
    progress: super::ProgressFn<'_>,
) -> Vec<Result<Option<ReferencePlan>>> {
    scenes
        .par_iter()
        .map(|s| {
            let r = reference_plan(s, robot, cfg);
            progress();
            r
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiments::scenes::{generate, SceneKind};
    use crate::geom::Circle;

    #[test]
    fn step_lattice_spans_the_feasible_set() {
        let r = RobotConfig::default();
        let s = step_lattice(&r);
        assert!((250..=441).contains(&s.len()), "{}", s.len());
        assert!(s.iter().all(|d| r.is_feasible(*d, 0.0)));
        // The extremes of every axis are in.
        assert!(s.iter().any(|d| (d[0] - r.max_forward).abs() < 1e-9));
        assert!(s.iter().any(|d| (d[0] + r.max_backward).abs() < 1e-9));
        assert!(s.iter().any(|d| (d[1] - r.max_lateral).abs() < 1e-9));
        assert!(s.iter().any(|d| (d[2] + r.max_rotation()).abs() < 1e-9));
        // Another robot's step set (a polygon, feet that must not touch): every
        // displacement is feasible for it, none puts the swing foot on the support.
        let nao = RobotConfig::from_toml_file(
            &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/robots/nao-like.toml"),
        )
        .unwrap();
        let clip = crate::env::sim::StepClip::new(&nao);
        let s = step_lattice(&nao);
        assert!(s.len() > 100, "{}", s.len());
        assert!(s.iter().all(|d| clip.feasible(Foot::Right, *d, 1e-9)));
    }

    #[test]
    fn reference_plans_are_sound_and_not_below_the_bound() {
        let cfg = ReferenceConfig {
            beam_width: 200,
            ..ReferenceConfig::default()
        };
        let nao = RobotConfig::from_toml_file(
            &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/robots/nao-like.toml"),
        )
        .unwrap();
        // Sigmaban, and a robot with another step set whose feet must not touch.
        for (r, kinds) in [
            (
                RobotConfig::default(),
                &[
                    SceneKind::No,
                    SceneKind::Fo,
                    SceneKind::Wall,
                    SceneKind::Border,
                ][..],
            ),
            (nao, &[SceneKind::No, SceneKind::Wall][..]),
        ] {
            for (kind, i) in kinds.iter().flat_map(|&k| (0..2).map(move |i| (k, i))) {
                let s = generate(kind, &r, 1, i);
                let p = reference_plan(&s, &r, &cfg).unwrap().expect("a plan");
                assert!(check_scene_plan(&r, &p.footsteps, &s).is_empty());
                assert!(p.steps >= p.lower_bound, "{} < {}", p.steps, p.lower_bound);
                assert!(
                    p.steps <= 3 * p.lower_bound.max(10),
                    "{}: {} steps",
                    kind.name(),
                    p.steps
                );
            }
        }
    }

    #[test]
    fn straight_ahead_is_short_and_a_closed_ring_has_no_plan() {
        let r = RobotConfig::default();
        let cfg = ReferenceConfig {
            beam_width: 100,
            ..ReferenceConfig::default()
        };
        // 0.8 m straight ahead: 0.8 / 0.08 = 10 steps of the swing foot past the
        // support, so 10–12 steps.
        let s = Scene::new(
            (Foot::Left, Pose2::new(0.0, 0.0, 0.0)),
            (Foot::Right, Pose2::new(0.8, -0.15, 0.0)),
        );
        let p = reference_plan(&s, &r, &cfg).unwrap().unwrap();
        assert!((10..=12).contains(&p.steps), "{}", p.steps);
        assert!(lower_bound(&r, &s) <= p.steps);
        // The start inside a ring of touching circles: nothing gets out.
        let mut ring = Scene::new(
            (Foot::Left, Pose2::new(0.0, 0.0, 0.0)),
            (Foot::Right, Pose2::new(1.5, 0.0, 0.0)),
        );
        for k in 0..24 {
            let a = f64::from(k) * std::f64::consts::PI / 12.0;
            ring.circles
                .push(Circle::new(0.45 * a.cos(), 0.45 * a.sin(), 0.07));
        }
        let cfg = ReferenceConfig {
            beam_width: 50,
            max_steps: 30,
            ..ReferenceConfig::default()
        };
        assert!(reference_plan(&ring, &r, &cfg).unwrap().is_none());
    }

    fn small_best_known() -> BestKnownConfig {
        BestKnownConfig {
            beam: ReferenceConfig {
                beam_width: 200,
                ..ReferenceConfig::default()
            },
            anytime_rounds: 200,
            anytime_seeds: 2,
            tail_rounds: 30,
            tail_plans: 2,
        }
    }

    #[test]
    fn best_known_is_sound_deterministic_and_the_shortest_candidate() {
        let mut p = Planner::new(&crate::model::Model::embedded().unwrap());
        let r = p.robot().clone();
        let cfg = small_best_known();
        for kind in [
            SceneKind::No,
            SceneKind::Fo,
            SceneKind::Wall,
            SceneKind::Poly,
        ] {
            for i in 0..2 {
                let s = generate(kind, &r, 3, i);
                let b = best_known(&s, &mut p, &cfg).unwrap();
                let plan = b.plan.as_ref().expect("a plan");
                assert!(check_scene_plan(&r, &plan.footsteps, &s).is_empty());
                assert_eq!(plan.steps, plan.footsteps.len() - 1);
                assert!(
                    plan.steps >= b.lower_bound,
                    "{} < {}",
                    plan.steps,
                    b.lower_bound
                );
                // Beam, two anytime runs, one or two plans' tails.
                assert!((4..=5).contains(&b.candidates.len()), "{:?}", b.candidates);
                for c in &b.candidates {
                    if let Some(k) = c.steps {
                        assert!(plan.steps <= k, "{}: {} > {k}", c.source, plan.steps);
                    }
                }
                // Never worse than the anytime run it starts from, nor than the beam.
                let a = anytime_plan(&s, &mut p, cfg.anytime_rounds, 0, 200)
                    .unwrap()
                    .expect("an anytime plan");
                assert!(plan.steps < a.len(), "{} vs {}", plan.steps, a.len() - 1);
                let beam = reference_plan(&s, &r, &cfg.beam).unwrap().unwrap();
                assert!(plan.steps <= beam.steps);
                let again = best_known(&s, &mut p, &cfg).unwrap();
                assert_eq!(
                    again.plan.map(|q| q.footsteps),
                    Some(plan.footsteps.clone()),
                    "{} {i}: not deterministic",
                    kind.name()
                );
            }
        }
    }

    #[test]
    fn re_planned_tails_cut_a_detour() {
        let mut p = Planner::new(&crate::model::Model::embedded().unwrap());
        let r = p.robot().clone();
        let s = generate(SceneKind::No, &r, 5, 0);
        // Six steps in place (the swing foot to its neutral pose), then the anytime plan
        // from there: a plan with a six-step detour.
        let mut detour = vec![s.start];
        for _ in 0..6 {
            let (f, q) = detour[detour.len() - 1];
            let (sn, c) = q.theta.sin_cos();
            detour.push((f.other(), place_foot(&r, q, sn, c, f, [0.0, 0.0, 0.0])));
        }
        let mut from = s.clone();
        from.start = detour[detour.len() - 1];
        let rest = anytime_plan(&from, &mut p, 50, 0, 200).unwrap().unwrap();
        detour.extend_from_slice(&rest[1..]);
        assert!(check_scene_plan(&r, &detour, &s).is_empty());
        let better = improve_tails(&s, &mut p, &detour, 50, 200).unwrap();
        assert!(check_scene_plan(&r, &better, &s).is_empty());
        assert!(
            better.len() + 4 <= detour.len(),
            "{} vs {}",
            better.len(),
            detour.len()
        );
        assert_eq!(better[0], s.start);
        // A plan already re-planned is kept as it is or shortened, never lengthened.
        let again = improve_tails(&s, &mut p, &better, 50, 200).unwrap();
        assert!(again.len() <= better.len());
    }

    #[test]
    fn the_checker_names_each_fault() {
        let r = RobotConfig::default();
        let s = generate(SceneKind::Border, &r, 2, 0);
        let bad = vec![s.start, (s.start.0, s.start.1)];
        let p = check_scene_plan(&r, &bad, &s);
        assert!(p.iter().any(|m| m.contains("same foot")), "{p:?}");
        assert!(p.iter().any(|m| m.contains("not the target")), "{p:?}");
        // A footstep on the border polygon.
        let v = s.polygons[0].vertices();
        let on = Vec2::new(0.5 * (v[0].x + v[2].x), 0.5 * (v[0].y + v[2].y));
        let hit = vec![s.start, (s.start.0.other(), Pose2::new(on.x, on.y, 0.0))];
        assert!(check_scene_plan(&r, &hit, &s)
            .iter()
            .any(|m| m.contains("polygon 0")));
    }
}
