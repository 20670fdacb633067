//! Generated scenes beyond the paper's situations (issue 9): a free-kick wall, scattered
//! clutter, convex polygons among circles and a field border — each drawn from a seed,
//! beside the paper's NO, AO and FO drawn exactly as [`super::sample_episode`] draws them.
//!
//! # The kinds
//! Except for NO, AO and FO, a scene is drawn in a local frame where the start foot
//! stands near `(0, 0)` and the target `d` metres ahead on the x axis, then the whole
//! scene is turned by a uniform angle about the origin. Both feet are random; the start
//! heading is the direction to the target ± 90°, the target heading that direction ± 45°
//! (uniform). The target foot is always fully clear of every obstacle (never "cut" as in
//! FO), and the start foot too; two clear steps lead away from the start
//! ([`open_ends`]).
//! * **WALL** ("free-kick wall", `d ∈ [1.2, 2.0]` m) — 3–5 circles of radius 0.12–0.18 m
//!   in a row, consecutive centres `0.9–1.6 × ` their mean radius apart (so they overlap
//!   and no foot passes between them), 0.6–1.2 m wide in all, centred at 40–60 % of the
//!   way with its middle within ±20 % of its half-width of the straight line, turned
//!   ±20° from square to it; 0–2 more circles (radius 0.08–0.2 m) at least 0.6 m (edge to
//!   edge) from the wall and 0.3 m from the start and target feet, so that the way round
//!   the wall stays free.
//! * **CLUTTER** (`d ∈ [1.0, 2.0]` m) — 2–6 circles of radius 0.08–0.25 m; each one with
//!   probability 0.6 near the straight way (centre at 15–85 % of it, within ±0.3 m of
//!   it), else anywhere in the box 0.8 m around start and target; every two circles at
//!   least 0.35 m apart (edge to edge).
//! * **POLY** (`d ∈ [1.0, 2.0]` m) — 1–3 convex polygons (boxes 0.1–0.6 × 0.05–0.3 m at
//!   any heading, or triangles with vertices 0.1–0.3 m from a centre) and 1–3 circles
//!   (0.08–0.2 m), placed as CLUTTER's obstacles (gaps measured between bounding circles).
//! * **BORDER** — one thin box (1.5–3 m long, 0.03–0.1 m thick: a field border or a goal
//!   net) and the target 0.25–0.6 m from its long side (from the target foot's centre to
//!   the box), within the middle 80 % of its length, facing anywhere; the start 1–2 m from
//!   the target on the same side, at least 0.3 m from the box. The box's bounding circle
//!   holds the target (by at least 5 cm): only an exact polygon test plans this.
//!
//! [`generate_spread`] draws the same kinds with another start-to-target range
//! ([`Spread`], 1–10 m: `footstepnet generate` and `experiment table1|compare
//! --distance`), for fields larger than the kinds were made for.
//!
//! Scene `i` of a run seeded `s` draws from [`super::episode_rng`]`(s ⊕ kind, i)`, so a
//! scene does not depend on which others are drawn; an attempt that fails
//! [`Scene::validate`] (or the checks above) is redrawn from the same stream.
//!
//! # Example
//! ```
//! use footstepnet::experiments::scenes::{generate, SceneKind};
//! use footstepnet::robot::RobotConfig;
//! let robot = RobotConfig::default();
//! let s = generate(SceneKind::Wall, &robot, 7, 0);
//! s.validate(&robot, false).unwrap();
//! assert!((3..=7).contains(&s.circles.len()));
//! assert_eq!(s, generate(SceneKind::Wall, &robot, 7, 0));
//! ```

use super::{episode_rng, sample_episode, Situation};
use crate::error::{Error, Result};
use crate::geom::{Circle, ConvexPolygon, Foot, Pose2, Real, Vec2};
use crate::robot::RobotConfig;
use crate::scene::Scene;
use rand::Rng;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// A kind of generated scene (the paper's three and issue 9's four).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum SceneKind {
    /// The paper's NO (no obstacle).
    #[serde(rename = "NO")]
    No,
    /// The paper's AO (r = 0.15 m).
    #[serde(rename = "AO")]
    Ao,
    /// The paper's FO (r = 0.25 m).
    #[serde(rename = "FO")]
    Fo,
    /// A free-kick wall across the way.
    #[serde(rename = "WALL")]
    Wall,
    /// Scattered circles.
    #[serde(rename = "CLUTTER")]
    Clutter,
    /// Convex polygons among circles.
    #[serde(rename = "POLY")]
    Poly,
    /// A thin box (field border, goal net) near the target.
    #[serde(rename = "BORDER")]
    Border,
}

/// Every kind, the paper's first.
pub const ALL_KINDS: [SceneKind; 7] = [
    SceneKind::No,
    SceneKind::Ao,
    SceneKind::Fo,
    SceneKind::Wall,
    SceneKind::Clutter,
    SceneKind::Poly,
    SceneKind::Border,
];

impl SceneKind {
    /// `NO`, `AO`, `FO`, `WALL`, `CLUTTER`, `POLY` or `BORDER`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            SceneKind::No => "NO",
            SceneKind::Ao => "AO",
            SceneKind::Fo => "FO",
            SceneKind::Wall => "WALL",
            SceneKind::Clutter => "CLUTTER",
            SceneKind::Poly => "POLY",
            SceneKind::Border => "BORDER",
        }
    }

    /// Parses a name (case-insensitive).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] listing the names.
    pub fn parse(s: &str) -> Result<Self> {
        ALL_KINDS
            .into_iter()
            .find(|k| k.name().eq_ignore_ascii_case(s.trim()))
            .ok_or_else(|| {
                Error::InvalidInput(format!(
                    "unknown situation {s:?}: expected one of {}",
                    ALL_KINDS.map(SceneKind::name).join(", ")
                ))
            })
    }

    /// The paper's situation and its Table I obstacle radius, for NO, AO and FO.
    #[must_use]
    pub fn paper(self) -> Option<(Situation, Real)> {
        match self {
            SceneKind::No => Some((Situation::No, 0.0)),
            SceneKind::Ao => Some((Situation::Ao, 0.15)),
            SceneKind::Fo => Some((Situation::Fo, 0.25)),
            _ => None,
        }
    }

    fn salt(self) -> u64 {
        match self {
            SceneKind::No => 0,
            SceneKind::Ao => 1,
            SceneKind::Fo => 2,
            SceneKind::Wall => 0x5741_4c4c,
            SceneKind::Clutter => 0x434c_5554,
            SceneKind::Poly => 0x504f_4c59,
            SceneKind::Border => 0x424f_5244,
        }
    }
}

/// Scene `index` of kind `kind` in a run seeded `seed` (see the module docs). NO, AO and
/// FO are [`super::sample_episode`]'s episodes with the same seed and index (the paper's
/// radii: AO 0.15 m, FO 0.25 m). The result always passes `Scene::validate(robot, false)`.
#[must_use]
pub fn generate(kind: SceneKind, robot: &RobotConfig, seed: u64, index: u64) -> Scene {
    draw(kind, robot, seed, index, &Spread::DEFAULT, None)
        .unwrap_or_else(|| unreachable!("an unbounded draw returns a scene"))
}

/// How far apart a generated kind draws its start and target: the kind's own range (the
/// module docs) or one given, for fields larger than the kinds were made for.
///
/// The range replaces `d` of WALL, CLUTTER and POLY (start to target; the obstacles stay
/// where the kind puts them along the way, so a longer way holds them as thinly), and
/// BORDER's start-to-target distance. NO, AO and FO follow the paper and take none.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Spread {
    /// `[min, max)` start-to-target distance, m; `None`: the kind's own.
    pub distance: Option<[Real; 2]>,
}

/// The shortest start-to-target distance [`Spread`] takes, m: the kinds' own lower
/// bound (a wall or clutter drawn along a shorter way would cover the start itself).
pub const MIN_SPREAD_DISTANCE: Real = 1.0;

/// The longest start-to-target distance [`Spread`] takes, m: about 130 steps of Sigmaban
/// and 170 of the NAO-like robot, within the planners' default cap of 200 (past about
/// 12 m, the NAO-like robot's plans would not fit it).
pub const MAX_SPREAD_DISTANCE: Real = 10.0;

/// Draws [`generate_spread`] makes of one scene before it gives up (the kinds' own
/// ranges need a few; a range or a robot for which no draw is ever acceptable would
/// otherwise loop for ever).
pub const MAX_DRAWS: u64 = 10_000;

impl Spread {
    /// The kind's own ranges.
    pub const DEFAULT: Spread = Spread { distance: None };

    /// Parses `MIN,MAX` (metres).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming what is wrong: not two numbers, not finite, not
    /// `1 <= MIN < MAX <= 10` ([`MIN_SPREAD_DISTANCE`], [`MAX_SPREAD_DISTANCE`]).
    pub fn parse_distance(s: &str) -> Result<Self> {
        let v: Vec<&str> = s.split(',').map(str::trim).collect();
        let bad = || {
            Error::InvalidInput(format!(
                "distance range {s:?}: expected MIN,MAX in metres (e.g. 2,3.5)"
            ))
        };
        if v.len() != 2 {
            return Err(bad());
        }
        let lo: Real = v[0].parse().map_err(|_| bad())?;
        let hi: Real = v[1].parse().map_err(|_| bad())?;
        let spread = Spread {
            distance: Some([lo, hi]),
        };
        spread.check()?;
        Ok(spread)
    }

    /// Checks the range: finite, `MIN_SPREAD_DISTANCE <= min < max <= MAX_SPREAD_DISTANCE`.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming the range.
    pub fn check(&self) -> Result<()> {
        if let Some([lo, hi]) = self.distance {
            if !(lo.is_finite()
                && hi.is_finite()
                && lo >= MIN_SPREAD_DISTANCE
                && lo < hi
                && hi <= MAX_SPREAD_DISTANCE)
            {
                return Err(Error::InvalidInput(format!(
                    "distance range {lo},{hi}: expected {MIN_SPREAD_DISTANCE} <= MIN < MAX <= {MAX_SPREAD_DISTANCE} m"
                )));
            }
        }
        Ok(())
    }

    /// [`Spread::check`], and that every kind takes the range.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming the range, or the first of NO, AO and FO (the
    /// paper's draws) given a range.
    pub fn check_for(&self, kinds: &[SceneKind]) -> Result<()> {
        self.check()?;
        match kinds.iter().find(|k| k.paper().is_some()) {
            Some(k) if self.distance.is_some() => Err(Error::InvalidInput(format!(
                "{} is the paper's situation and draws its own distances: a distance range applies to WALL, CLUTTER, POLY and BORDER",
                k.name()
            ))),
            _ => Ok(()),
        }
    }

    /// `MIN,MAX` as parsed, or `None` for the kinds' own.
    #[must_use]
    pub fn label(&self) -> Option<String> {
        self.distance.map(|[lo, hi]| format!("{lo},{hi}"))
    }

    /// What a file of scenes drawn with this spread adds to its name: `_dMIN-MAX`, or
    /// nothing for the kinds' own (so that files of the two never collide).
    #[must_use]
    pub fn file_tag(&self) -> String {
        self.distance
            .map_or(String::new(), |[lo, hi]| format!("_d{lo}-{hi}"))
    }

    fn d(&self, rng: &mut impl Rng, own: std::ops::Range<Real>) -> Real {
        match self.distance {
            Some([lo, hi]) => rng.random_range(lo..hi),
            None => rng.random_range(own),
        }
    }
}

/// [`generate`] with another [`Spread`].
///
/// # Errors
/// [`Error::InvalidInput`] for a range [`Spread::check`] refuses, or any range given to
/// NO, AO or FO (the paper's draws).
pub fn generate_spread(
    kind: SceneKind,
    robot: &RobotConfig,
    seed: u64,
    index: u64,
    spread: &Spread,
) -> Result<Scene> {
    spread.check_for(&[kind])?;
    draw(kind, robot, seed, index, spread, Some(MAX_DRAWS)).ok_or_else(|| {
        Error::InvalidInput(format!(
            "no acceptable {} scene in {MAX_DRAWS} draws (seed {seed}, scene {index}{}): the robot's feet do not fit the kind's obstacles",
            kind.name(),
            spread.label().map_or(String::new(), |l| format!(", distance {l} m"))
        ))
    })
}

/// Scene `index`, redrawn until acceptable, at most `max_draws` times (`None`: without
/// end, as [`generate`] always has).
fn draw(
    kind: SceneKind,
    robot: &RobotConfig,
    seed: u64,
    index: u64,
    spread: &Spread,
    max_draws: Option<u64>,
) -> Option<Scene> {
    if let Some((sit, r)) = kind.paper() {
        let e = sample_episode(sit, r, robot, &mut episode_rng(seed, index));
        let mut s = Scene::new(e.start, e.target);
        s.circles = e.obstacles;
        return Some(s);
    }
    let mut rng = episode_rng(seed ^ kind.salt().rotate_left(32), index);
    let mut draws = 0u64;
    while max_draws.is_none_or(|m| draws < m) {
        draws += 1;
        let s = match kind {
            SceneKind::Wall => draw_wall(&mut rng, spread),
            SceneKind::Clutter => draw_clutter(&mut rng, spread),
            SceneKind::Poly => draw_poly(&mut rng, spread),
            _ => draw_border(&mut rng, spread),
        };
        if let Some(s) = s {
            if acceptable(&s, robot) {
                return Some(s);
            }
        }
    }
    None
}

/// `n` scenes `0..n` of a kind.
#[must_use]
pub fn generate_many(kind: SceneKind, robot: &RobotConfig, seed: u64, n: usize) -> Vec<Scene> {
    (0..n as u64)
        .map(|i| generate(kind, robot, seed, i))
        .collect()
}

/// Valid, both feet fully clear (the target not even cut), the start not trapped
/// ([`open_ends`]), and some clear footstep from which the target can be stepped onto
/// ([`crate::planner::has_clear_stance`]: without one no plan exists, e.g. a target
/// foot flanked by a circle where the other foot must stand — about 1 % of CLUTTER
/// draws and 0.5 % of POLY draws before this test).
fn acceptable(s: &Scene, robot: &RobotConfig) -> bool {
    s.validate(robot, false).is_ok()
        && !s.foot_collides(robot, s.target.1)
        && open_ends(s, robot)
        && crate::planner::has_clear_stance(robot, s)
}

/// Two clear steps lead away from the start: some step of
/// [`super::reference::step_lattice`] is clear and so is some step after it. (The
/// target side is not tested the same way: a clear support foot one *lattice* step from
/// the target can be missing where an exact final step exists.)
#[must_use]
pub fn open_ends(s: &Scene, robot: &RobotConfig) -> bool {
    use crate::env::sim::place_foot;
    let steps = super::reference::step_lattice(robot);
    let place = |(f, p): (Foot, Pose2), d: &[Real; 3]| {
        let (sn, cs) = p.theta.sin_cos();
        let g = f.sigma();
        (
            f.other(),
            place_foot(robot, p, sn, cs, f, [d[0], g * d[1], g * d[2]]),
        )
    };
    let escape = steps.iter().any(|d1| {
        let a = place(s.start, d1);
        !s.foot_collides(robot, a.1)
            && steps
                .iter()
                .any(|d2| !s.foot_collides(robot, place(a, d2).1))
    });
    escape
}

fn foot(rng: &mut impl Rng) -> Foot {
    if rng.random::<bool>() {
        Foot::Left
    } else {
        Foot::Right
    }
}

/// The start at the origin facing +x ± 90°, the target `d` ahead facing +x ± 45°.
fn ends(rng: &mut impl Rng, d: Real) -> ((Foot, Pose2), (Foot, Pose2)) {
    let start = (
        foot(rng),
        Pose2::new(0.0, 0.0, rng.random_range(-PI / 2.0..PI / 2.0)),
    );
    let target = (
        foot(rng),
        Pose2::new(d, 0.0, rng.random_range(-PI / 4.0..PI / 4.0)),
    );
    (start, target)
}

/// Turns a scene built in the local frame by a uniform angle about the origin.
fn turned(rng: &mut impl Rng, mut s: Scene) -> Option<Scene> {
    let t = Pose2::new(0.0, 0.0, rng.random_range(-PI..PI));
    s.start.1 = t.compose(s.start.1);
    s.target.1 = t.compose(s.target.1);
    for c in &mut s.circles {
        c.center = t.transform_point(c.center);
    }
    let mut polys = Vec::with_capacity(s.polygons.len());
    for p in &s.polygons {
        polys.push(
            ConvexPolygon::new(p.vertices().iter().map(|&v| t.transform_point(v)).collect())
                .ok()?,
        );
    }
    s.polygons = polys;
    Some(s)
}

/// Edge-to-edge distance between two circles.
fn gap(a: &Circle, b: &Circle) -> Real {
    (a.center - b.center).norm() - a.radius - b.radius
}

fn draw_wall(rng: &mut impl Rng, spread: &Spread) -> Option<Scene> {
    let d = spread.d(rng, 1.2..2.0);
    let (start, target) = ends(rng, d);
    let n = rng.random_range(3..=5usize);
    let radii: Vec<Real> = (0..n).map(|_| rng.random_range(0.12..0.18)).collect();
    let mean_r = radii.iter().sum::<Real>() / n as Real;
    let spacing: Vec<Real> = (1..n)
        .map(|i| {
            // Overlap guaranteed: consecutive centres closer than the smaller radius × 2.
            let s = rng.random_range(0.9..1.6) * mean_r;
            s.min(1.8 * radii[i].min(radii[i - 1]))
        })
        .collect();
    let along: Real = spacing.iter().sum();
    let width = along + radii[0] + radii[n - 1];
    if !(0.6..=1.2).contains(&width) {
        return None;
    }
    let cx = rng.random_range(0.4..0.6) * d;
    let cy = rng.random_range(-0.2..0.2) * 0.5 * width;
    let phi = PI / 2.0 + rng.random_range(-PI / 9.0..PI / 9.0);
    let (sn, cs) = phi.sin_cos();
    let mut s = Scene::new(start, target);
    let mut t = -0.5 * along;
    for i in 0..n {
        if i > 0 {
            t += spacing[i - 1];
        }
        s.circles
            .push(Circle::new(cx + t * cs, cy + t * sn, radii[i]));
    }
    let extra = rng.random_range(0..=2usize);
    let wall = s.circles.clone();
    for _ in 0..extra {
        for _ in 0..50 {
            let c = Circle::new(
                rng.random_range(-0.8..d + 0.8),
                rng.random_range(-1.2..1.2),
                rng.random_range(0.08..0.2),
            );
            let far_wall = wall.iter().all(|w| gap(w, &c) >= 0.6);
            let far_ends = [start.1, target.1]
                .iter()
                .all(|p| (c.center - p.position()).norm() - c.radius >= 0.3);
            let far_others = s.circles[wall.len()..].iter().all(|o| gap(o, &c) >= 0.35);
            if far_wall && far_ends && far_others {
                s.circles.push(c);
                break;
            }
        }
    }
    turned(rng, s)
}

/// A centre for an obstacle of (bounding) radius `r`: with probability 0.6 near the
/// straight way, else in the box around it.
fn place(rng: &mut impl Rng, d: Real) -> Vec2 {
    if rng.random_bool(0.6) {
        Vec2::new(
            rng.random_range(0.15..0.85) * d,
            rng.random_range(-0.3..0.3),
        )
    } else {
        Vec2::new(rng.random_range(-0.8..d + 0.8), rng.random_range(-0.8..0.8))
    }
}

/// Places circles of the given radii with pairwise gaps ≥ 0.35 m (also to `taken`).
fn place_all(rng: &mut impl Rng, d: Real, radii: &[Real], taken: &mut Vec<Circle>) -> bool {
    for &r in radii {
        let mut ok = false;
        for _ in 0..100 {
            let c = place(rng, d);
            let cand = Circle::new(c.x, c.y, r);
            if taken.iter().all(|o| gap(o, &cand) >= 0.35) {
                taken.push(cand);
                ok = true;
                break;
            }
        }
        if !ok {
            return false;
        }
    }
    true
}

fn draw_clutter(rng: &mut impl Rng, spread: &Spread) -> Option<Scene> {
    let d = spread.d(rng, 1.0..2.0);
    let (start, target) = ends(rng, d);
    let n = rng.random_range(2..=6usize);
    let radii: Vec<Real> = (0..n).map(|_| rng.random_range(0.08..0.25)).collect();
    let mut circles = Vec::new();
    if !place_all(rng, d, &radii, &mut circles) {
        return None;
    }
    let mut s = Scene::new(start, target);
    s.circles = circles;
    turned(rng, s)
}

/// A box or a triangle around the origin, and its bounding radius.
fn shape(rng: &mut impl Rng) -> Option<(Vec<Vec2>, Real)> {
    if rng.random_bool(0.5) {
        let (l, w) = (rng.random_range(0.1..0.6), rng.random_range(0.05..0.3));
        let p = ConvexPolygon::from_pose_box(Pose2::new(0.0, 0.0, rng.random_range(-PI..PI)), l, w)
            .ok()?;
        Some((p.vertices().to_vec(), 0.5 * l.hypot(w)))
    } else {
        // Three vertices at angles at least 60° apart.
        let a0 = rng.random_range(-PI..PI);
        let a1 = a0 + 2.0 * PI / 3.0 + rng.random_range(-PI / 6.0..PI / 6.0);
        let a2 = a0 + 4.0 * PI / 3.0 + rng.random_range(-PI / 6.0..PI / 6.0);
        let mut r_max: Real = 0.0;
        let v = [a0, a1, a2]
            .iter()
            .map(|&a| {
                let r = rng.random_range(0.1..0.3);
                r_max = r_max.max(r);
                Vec2::new(r * a.cos(), r * a.sin())
            })
            .collect();
        Some((v, r_max))
    }
}

fn draw_poly(rng: &mut impl Rng, spread: &Spread) -> Option<Scene> {
    let d = spread.d(rng, 1.0..2.0);
    let (start, target) = ends(rng, d);
    let np = rng.random_range(1..=3usize);
    let nc = rng.random_range(1..=3usize);
    let shapes: Vec<(Vec<Vec2>, Real)> = (0..np).map(|_| shape(rng)).collect::<Option<_>>()?;
    let mut taken = Vec::new();
    let radii: Vec<Real> = shapes.iter().map(|s| s.1).collect();
    if !place_all(rng, d, &radii, &mut taken) {
        return None;
    }
    let mut s = Scene::new(start, target);
    for ((v, _), at) in shapes.iter().zip(&taken) {
        s.polygons.push(
            ConvexPolygon::new(
                v.iter()
                    .map(|p| Vec2::new(p.x + at.center.x, p.y + at.center.y))
                    .collect(),
            )
            .ok()?,
        );
    }
    let cr: Vec<Real> = (0..nc).map(|_| rng.random_range(0.08..0.2)).collect();
    let first_circle = taken.len();
    if !place_all(rng, d, &cr, &mut taken) {
        return None;
    }
    s.circles = taken[first_circle..].to_vec();
    turned(rng, s)
}

fn draw_border(rng: &mut impl Rng, spread: &Spread) -> Option<Scene> {
    // The box along the x axis, its lower long side at y = 0; the target below it.
    let len = rng.random_range(1.5..3.0);
    let thick = rng.random_range(0.03..0.1);
    let border = ConvexPolygon::from_box(-0.5 * len, 0.0, 0.5 * len, thick).ok()?;
    let tx = rng.random_range(-0.4..0.4) * len;
    let ty = -rng.random_range(0.25..0.6);
    let target = (foot(rng), Pose2::new(tx, ty, rng.random_range(-PI..PI)));
    let dist = spread.d(rng, 1.0..2.0);
    let dir = rng.random_range(-PI..0.0);
    let sp = Vec2::new(tx + dist * dir.cos(), ty + dist * dir.sin());
    if border.signed_distance(sp) < 0.3 || sp.y > 0.0 {
        return None;
    }
    let bc = border.bounding_circle();
    if (bc.center - target.1.position()).norm() >= bc.radius - 0.05 {
        return None;
    }
    let start = (foot(rng), Pose2::new(sp.x, sp.y, rng.random_range(-PI..PI)));
    let mut s = Scene::new(start, target);
    s.polygons.push(border);
    turned(rng, s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_generated_scene_validates_and_is_deterministic() {
        let robot = RobotConfig::default();
        for kind in ALL_KINDS {
            for i in 0..150 {
                let s = generate(kind, &robot, 3, i);
                s.validate(&robot, false)
                    .unwrap_or_else(|e| panic!("{} {i}: {e}", kind.name()));
                if kind.paper().is_none() {
                    assert!(open_ends(&s, &robot), "{} {i}", kind.name());
                }
                assert_eq!(s, generate(kind, &robot, 3, i));
                let d = (s.start.1.position() - s.target.1.position()).norm();
                match kind {
                    SceneKind::No | SceneKind::Fo => {
                        assert!(s.target.1 == Pose2::new(0.0, 0.0, 0.0));
                    }
                    SceneKind::Ao => assert!(d > 1.5),
                    SceneKind::Wall => {
                        assert!((1.2..2.0).contains(&d), "{d}");
                        assert!((3..=7).contains(&s.circles.len()));
                        assert!(s.polygons.is_empty());
                    }
                    SceneKind::Clutter => {
                        assert!((1.0..2.0).contains(&d));
                        assert!((2..=6).contains(&s.circles.len()));
                        for (a, ca) in s.circles.iter().enumerate() {
                            assert!((0.08..0.25).contains(&ca.radius));
                            for cb in &s.circles[a + 1..] {
                                assert!(gap(ca, cb) >= 0.35 - 1e-9);
                            }
                        }
                    }
                    SceneKind::Poly => {
                        assert!((1..=3).contains(&s.polygons.len()));
                        assert!((1..=3).contains(&s.circles.len()));
                        for p in &s.polygons {
                            assert!(matches!(p.vertices().len(), 3 | 4));
                        }
                    }
                    SceneKind::Border => {
                        assert_eq!(s.polygons.len(), 1);
                        let b = &s.polygons[0];
                        let t = s.target.1.position();
                        assert!((0.25 - 1e-9..0.6 + 1e-9).contains(&b.signed_distance(t)));
                        // The bounding circle swallows the target.
                        let bc = b.bounding_circle();
                        assert!((t - bc.center).norm() < bc.radius);
                        assert!((1.0 - 1e-9..2.0).contains(&d));
                    }
                }
            }
        }
        // Another seed, other scenes; the paper's kinds are the episodes of the tables.
        assert_ne!(
            generate(SceneKind::Wall, &robot, 3, 0),
            generate(SceneKind::Wall, &robot, 4, 0)
        );
        let e = sample_episode(Situation::Fo, 0.25, &robot, &mut episode_rng(9, 5));
        let s = generate(SceneKind::Fo, &robot, 9, 5);
        assert_eq!(
            (s.start, s.target, &s.circles),
            (e.start, e.target, &e.obstacles)
        );
    }

    /// A straight walk from start to target (footsteps every ≤ 8 cm along the line, the
    /// feet beside it) meets the wall in every WALL scene.
    #[test]
    fn the_wall_blocks_the_straight_way() {
        let robot = RobotConfig::default();
        for i in 0..200 {
            let s = generate(SceneKind::Wall, &robot, 11, i);
            let (a, b) = (s.start.1.position(), s.target.1.position());
            let dir = b - a;
            let heading = dir.y.atan2(dir.x);
            let n = (dir.norm() / robot.max_forward).ceil() as usize;
            let mut support = (Foot::Right, Pose2::new(a.x, a.y, heading));
            let mut hit = false;
            for k in 1..=n {
                let c = a + dir.scale(k as Real / n as Real);
                // The swing foot beside the line, as a straight walk puts it.
                let line = Pose2::new(c.x, c.y, heading);
                let off = support.0.other().sigma() * 0.5 * robot.feet_spacing;
                let pose = line.compose(Pose2::new(0.0, -off, 0.0));
                hit |= s.foot_collides(&robot, pose);
                support = (support.0.other(), pose);
            }
            assert!(hit, "scene {i}: the straight walk passes the wall");
        }
    }

    #[test]
    fn kinds_parse_and_name() {
        for k in ALL_KINDS {
            assert_eq!(SceneKind::parse(&k.name().to_lowercase()).unwrap(), k);
        }
        assert!(SceneKind::parse("wal")
            .unwrap_err()
            .to_string()
            .contains("WALL"));
    }

    #[test]
    fn a_spread_draws_its_distances_and_only_those() {
        let robot = RobotConfig::default();
        let far = Spread::parse_distance("2.5, 3.5").unwrap();
        for kind in [
            SceneKind::Wall,
            SceneKind::Clutter,
            SceneKind::Poly,
            SceneKind::Border,
        ] {
            for i in 0..40 {
                // The default spread is `generate`, scene for scene.
                assert_eq!(
                    generate_spread(kind, &robot, 9, i, &Spread::DEFAULT).unwrap(),
                    generate(kind, &robot, 9, i)
                );
                let s = generate_spread(kind, &robot, 9, i, &far).unwrap();
                s.validate(&robot, false).unwrap();
                assert!(open_ends(&s, &robot));
                let d = (s.start.1.position() - s.target.1.position()).norm();
                // WALL, CLUTTER, POLY: the target d ahead of the start's centre; BORDER:
                // the start d from the target.
                assert!(
                    (2.5 - 1e-9..3.5 + 1e-9).contains(&d),
                    "{} {i}: {d}",
                    kind.name()
                );
                assert_eq!(s, generate_spread(kind, &robot, 9, i, &far).unwrap());
            }
        }
        for bad in [
            "3", "3,2", "0,2", "0.05,0.1", "1,nan", "1,inf", "1,11", "a,b", "1,2,3",
        ] {
            let e = Spread::parse_distance(bad).unwrap_err().to_string();
            assert!(e.contains("distance range"), "{bad}: {e}");
        }
        let e = generate_spread(SceneKind::Fo, &robot, 0, 0, &far).unwrap_err();
        assert!(e.to_string().contains("FO is the paper's"), "{e}");
        assert_eq!(far.label().as_deref(), Some("2.5,3.5"));
        assert_eq!(far.file_tag(), "_d2.5-3.5");
        assert_eq!(Spread::DEFAULT.file_tag(), "");
    }
}
