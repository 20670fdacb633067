//! The robot's feasible step set and the feet's self-collision (issue 11).
//!
//! # Frame
//! A step is a displacement `(dx, dy, dθ)` of the swing foot from its neutral pose (the
//! support foot shifted by `feet_spacing` sideways, Fig. 4 of the paper), expressed in the
//! **canonical frame**: the frame of a *right* support foot, the policy's mirrored frame.
//! There `dy > 0` is **outward** (away from the support foot), `dy < 0` inward (towards
//! it), `dθ > 0` turns the swing foot's toe **out** and `dθ < 0` turns it in. On a left
//! support the real displacement is the mirror `(dx, −dy, −dθ)`
//! ([`crate::env::sim::displacement`]); every set below is defined in the canonical frame,
//! so asymmetric limits mean the same thing for both feet.
//!
//! # The three sets ([`StepSet`], the `[step_set]` table of a robot file)
//! * `ellipsoid` (default): the paper's Eq. (1), semi-axes `max_forward` / `max_backward`
//!   (by the sign of `dx`), `max_lateral`, `max_rotation_deg`.
//! * `asymmetric_ellipsoid`: eight ellipsoid octants with a semi-axis per half-axis:
//!   `max_forward` / `max_backward`, `max_lateral` outward / `max_inward` inward,
//!   `max_rotation_deg` toe-out / `max_toe_in_deg` toe-in. Convex (its gauge is a
//!   Euclidean norm of per-axis convex functions).
//! * `polytope`: the intersection of half-spaces `a·(dx, dy, dθ) ≤ b` (dθ in **radians**),
//!   `halfspaces = [[a_x, a_y, a_θ, b], ...]`, e.g. exported from a walking engine's
//!   limits. It must be bounded and contain the zero step strictly inside (`b > 0`). The
//!   top-level `max_forward`, `max_backward`, `max_lateral` and `max_rotation_deg` are not
//!   used by a polytope: its action scale is its bounding box.
//!
//! # What "clip" means ([`StepGeometry::clip`]), per set
//! * `ellipsoid`: **the reference environment's clip**, kept bit for bit for parity
//!   (`tests/parity.rs`): clamp each axis to the action box `±(max_forward, max_lateral,
//!   max_rotation)`, then, if the clamped step's ellipsoid norm `n` exceeds 1, divide the
//!   step by `n` (a radial scaling toward the zero step). This is **not** a nearest-point
//!   projection in any metric; it is the paper's MDP.
//! * `asymmetric_ellipsoid` and `polytope`: the **exact Euclidean projection in scaled
//!   action units** — the nearest point of the set in the metric
//!   `‖((dx − dx')/s_x, (dy − dy')/s_y, (dθ − dθ')/s_θ)‖₂`, where `s` is the action scale
//!   (the symmetric bounding box of the set, [`StepGeometry::scale`], what the actor's
//!   `tanh` output is multiplied by). Steps inside the set (within 1e-12 of the gauge) are
//!   returned unchanged, so the clip is idempotent. The ellipsoid's projection solves the
//!   secular equation of the octant of the step by Newton's method; the polytope's enumerates
//!   active sets of one, two and three half-spaces and keeps the one satisfying the KKT
//!   conditions.
//!
//! # The feasible clip ([`StepGeometry::clip_feasible`]): what the environment executes
//! A clipped step that would put the swing foot on the support foot is moved off it, in
//! this order: (1) outward along `dy` to the nearest clear position for the same `dx`
//! and `dθ` (the overlapping `dy` form an interval; bisection to its outer end), if that
//! is inside the set; (2) else the set's clip of that point, if clear; (3) else the
//! longest clear fraction of the step toward the zero step (the neutral stance, clear by
//! validation). The result is always feasible, feasible steps are unchanged, and it is
//! the clip itself for a set that cannot self-collide (Sigmaban). It is a projection onto
//! the feasible part along `dy` (the swing foot slides outward past the support foot, as
//! a walking engine would place it), not a nearest point in 3D.
//!
//! # Self-collision ([`StepGeometry::self_collides`])
//! A step is infeasible when the swing foot's `foot_length × foot_width` rectangle overlaps
//! the support foot's rectangle grown by `feet_clearance` on every side (a larger
//! rectangle, exact separating-axis test, touching is not an overlap). Whether any step of
//! the set can do so is decided once from a bound ([`StepGeometry::can_self_collide`]):
//! when the closest a swing-foot centre can come sideways (`feet_spacing − max inward`)
//! exceeds the support's half width plus clearance plus the swing foot's largest lateral
//! half extent over the set's rotations, no step can; Sigmaban's default set is such a case
//! (0.11 m against 0.1015 m), so nothing changes for it.

use crate::error::{Error, Result};
use crate::geom::{Pose2, Real};
use serde::{Deserialize, Serialize};

/// The feasible step set of a robot file's `[step_set]` table (see the module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum StepSet {
    /// The paper's ellipsoid of Eq. (1) (the robot's `max_*` fields). A struct variant
    /// with no fields, not a unit one: serde lets a unit variant of a tagged enum take
    /// any unknown key (`max_inward` under `type = "ellipsoid"` was silently ignored).
    Ellipsoid {},
    /// Separate inward and toe-in limits; outward and toe-out are `max_lateral` and
    /// `max_rotation_deg`, forward and backward `max_forward` and `max_backward`.
    AsymmetricEllipsoid {
        /// Largest inward lateral displacement (towards the support foot), m.
        max_inward: Real,
        /// Largest toe-in rotation, degrees.
        max_toe_in_deg: Real,
    },
    /// `a·(dx, dy, dθ) ≤ b` for every row `[a_x, a_y, a_θ, b]` (m, m, rad).
    Polytope {
        /// The half-spaces.
        halfspaces: Vec<[Real; 4]>,
    },
}

impl Default for StepSet {
    /// The paper's ellipsoid.
    fn default() -> Self {
        StepSet::Ellipsoid {}
    }
}

impl StepSet {
    /// Is this the paper's ellipsoid (the default)?
    #[must_use]
    pub fn is_default(&self) -> bool {
        *self == StepSet::Ellipsoid {}
    }
}

/// Most half-spaces a polytope may have.
pub const MAX_HALFSPACES: usize = 64;

/// How far past the self-collision boundary a step moved off the support foot lands (m,
/// or a fraction of the step toward zero).
const MOVE_OFF_MARGIN: Real = 1e-6;

/// A step inside the set within this gauge slack is left unchanged by the clip.
const INSIDE_SLACK: Real = 1e-12;

#[derive(Debug, Clone, PartialEq)]
enum Kind {
    /// The reference's box clamp + radial scaling (the paper's ellipsoid).
    Reference {
        fwd: Real,
        bwd: Real,
        lat: Real,
        rot: Real,
        inv_fwd: Real,
        inv_bwd: Real,
        inv_lat: Real,
        inv_rot: Real,
    },
    /// Octant ellipsoid in scaled units: semi-axes for the positive and negative half-axes,
    /// and their inverses in step units (`1 / (axis · scale)`: the gauge without
    /// divisions).
    Ellipsoid {
        pos: [Real; 3],
        neg: [Real; 3],
        inv_pos: [Real; 3],
        inv_neg: [Real; 3],
    },
    /// Polytope in scaled units: unit normals and offsets (`n·u ≤ b`, `b > 0`).
    Polytope { n: Vec<[Real; 3]>, b: Vec<Real> },
}

/// A robot's step set ready for use: gauge, clip, bounds and self-collision test, all in the
/// canonical frame (module docs). Build it once ([`StepGeometry::new`]) and reuse it.
#[derive(Debug, Clone, PartialEq)]
pub struct StepGeometry {
    kind: Kind,
    scale: [Real; 3],
    lo: [Real; 3],
    hi: [Real; 3],
    // Self-collision.
    spacing: Real,
    half_length: Real,
    half_width: Real,
    support_half: [Real; 2],
    can_self_collide: bool,
}

impl StepGeometry {
    /// Compiles `robot`'s step set (its fields are assumed valid; see
    /// [`StepGeometry::try_new`]).
    #[must_use]
    pub fn new(robot: &crate::robot::RobotConfig) -> Self {
        Self::try_new(robot).unwrap_or_else(|_| {
            Self::try_new(&crate::robot::RobotConfig {
                step_set: StepSet::Ellipsoid {},
                ..robot.clone()
            })
            .unwrap_or_else(|_| unreachable!("the ellipsoid always compiles"))
        })
    }

    /// Compiles and validates `robot`'s step set.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] naming the field: non-positive limits, a polytope with
    /// fewer than 4 or more than [`MAX_HALFSPACES`] rows, a zero or non-finite normal, an
    /// offset `b ≤ 0` (the zero step must be strictly inside), an unbounded polytope.
    pub fn try_new(robot: &crate::robot::RobotConfig) -> Result<Self> {
        let rot = robot.max_rotation();
        let (kind, scale, lo, hi) = match &robot.step_set {
            StepSet::Ellipsoid {} => (
                Kind::Reference {
                    fwd: robot.max_forward,
                    bwd: robot.max_backward,
                    lat: robot.max_lateral,
                    rot,
                    inv_fwd: 1.0 / robot.max_forward,
                    inv_bwd: 1.0 / robot.max_backward,
                    inv_lat: 1.0 / robot.max_lateral,
                    inv_rot: 1.0 / rot,
                },
                [robot.max_forward, robot.max_lateral, rot],
                [
                    -robot.max_backward.min(robot.max_forward),
                    -robot.max_lateral,
                    -rot,
                ],
                [robot.max_forward, robot.max_lateral, rot],
            ),
            StepSet::AsymmetricEllipsoid {
                max_inward,
                max_toe_in_deg,
            } => {
                crate::error::check_positive("robot.step_set.max_inward", *max_inward)?;
                crate::error::check_positive("robot.step_set.max_toe_in_deg", *max_toe_in_deg)?;
                if *max_toe_in_deg >= 180.0 {
                    return Err(Error::config(
                        "robot.step_set.max_toe_in_deg",
                        format!("must be < 180, got {max_toe_in_deg}"),
                    ));
                }
                let toe_in = max_toe_in_deg.to_radians();
                let lo = [-robot.max_backward, -max_inward, -toe_in];
                let hi = [robot.max_forward, robot.max_lateral, rot];
                let scale: [Real; 3] = std::array::from_fn(|k| hi[k].max(-lo[k]));
                (
                    Kind::Ellipsoid {
                        pos: std::array::from_fn(|k| hi[k] / scale[k]),
                        neg: std::array::from_fn(|k| -lo[k] / scale[k]),
                        inv_pos: hi.map(|v| 1.0 / v),
                        inv_neg: lo.map(|v| -1.0 / v),
                    },
                    scale,
                    lo,
                    hi,
                )
            }
            StepSet::Polytope { halfspaces } => compile_polytope(halfspaces)?,
        };
        let half_length = robot.foot_length / 2.0;
        let half_width = robot.foot_width / 2.0;
        let c = robot.feet_clearance;
        let support_half = [half_length + c, half_width + c];
        // The swing foot's largest lateral half extent over |θ| ≤ the set's rotation:
        // hl·|sin θ| + hw·cos θ, increasing up to θ* = atan2(hl, hw).
        let max_rot = (-lo[2]).max(hi[2]);
        let extent = if max_rot >= half_length.atan2(half_width) {
            half_length.hypot(half_width)
        } else {
            half_length * max_rot.sin() + half_width * max_rot.cos()
        };
        let closest = robot.feet_spacing + lo[1];
        let can_self_collide = closest <= support_half[1] + extent + 1e-12;
        Ok(Self {
            kind,
            scale,
            lo,
            hi,
            spacing: robot.feet_spacing,
            half_length,
            half_width,
            support_half,
            can_self_collide,
        })
    }

    /// The action scale: the half-widths of the symmetric box containing the set (m, m,
    /// rad). For the paper's ellipsoid `(max_forward, max_lateral, max_rotation)`.
    #[must_use]
    pub fn scale(&self) -> [Real; 3] {
        self.scale
    }

    /// Per-axis bounds of the set in the canonical frame: `(lo, hi)` with `lo[1]` = −(most
    /// inward) and `lo[2]` = −(most toe-in).
    #[must_use]
    pub fn bounds(&self) -> ([Real; 3], [Real; 3]) {
        (self.lo, self.hi)
    }

    /// The box containing every canonical step [`StepGeometry::contains`] accepts with
    /// no slack: [`StepGeometry::bounds`], except for the paper's ellipsoid, whose
    /// `bounds` are the reference clip's clamp box (backward steps to
    /// `min(max_backward, max_forward)`) while its gauge accepts backward steps to
    /// `max_backward`. What a proof over all feasible steps must cover.
    #[must_use]
    pub fn gauge_bounds(&self) -> ([Real; 3], [Real; 3]) {
        match &self.kind {
            Kind::Reference { bwd, .. } => {
                let mut lo = self.lo;
                lo[0] = lo[0].min(-bwd);
                (lo, self.hi)
            }
            _ => (self.lo, self.hi),
        }
    }

    /// The largest planar displacement `|(dx, dy)|` of a step the set accepts: the
    /// largest semi-axis of the ellipsoids (a quarter ellipse lies within its larger
    /// semi-axis), the corner of the bounding box for a polytope.
    #[must_use]
    pub fn planar_reach(&self) -> Real {
        let (lo, hi) = self.gauge_bounds();
        let (ax, ay) = (hi[0].max(-lo[0]), hi[1].max(-lo[1]));
        match self.kind {
            Kind::Reference { .. } | Kind::Ellipsoid { .. } => ax.max(ay),
            Kind::Polytope { .. } => ax.hypot(ay),
        }
    }

    /// Is this the paper's ellipsoid (the reference's clip)?
    #[must_use]
    pub fn is_reference(&self) -> bool {
        matches!(self.kind, Kind::Reference { .. })
    }

    /// The gauge of a canonical step: ≤ 1 inside the set, 1 on its boundary, homogeneous
    /// of degree 1 (for the ellipsoids the ellipsoid norm, for the polytope
    /// `max_i a_i·d / b_i`).
    #[inline]
    #[must_use]
    pub fn gauge(&self, d: [Real; 3]) -> Real {
        match &self.kind {
            Kind::Reference { .. } | Kind::Ellipsoid { .. } => {
                let w = self.ellipsoid_weights(d);
                let u = [d[0] * w[0], d[1] * w[1], d[2] * w[2]];
                (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt()
            }
            Kind::Polytope { n, b } => {
                let u = self.to_scaled(d);
                n.iter()
                    .zip(b)
                    .map(|(n, b)| dot(n, &u) / b)
                    .fold(0.0, Real::max)
            }
        }
    }

    /// For the two ellipsoids, the inverse semi-axes (per metre, metre, radian) of the
    /// octant of `d`: the gauge is `‖d ∘ w‖`. (Zero for the polytope, which has none.)
    #[inline]
    fn ellipsoid_weights(&self, d: [Real; 3]) -> [Real; 3] {
        match &self.kind {
            Kind::Reference {
                inv_fwd,
                inv_bwd,
                inv_lat,
                inv_rot,
                ..
            } => [
                if d[0] >= 0.0 { *inv_fwd } else { *inv_bwd },
                *inv_lat,
                *inv_rot,
            ],
            Kind::Ellipsoid {
                inv_pos, inv_neg, ..
            } => octant_axes(inv_pos, inv_neg, d),
            Kind::Polytope { .. } => [0.0; 3],
        }
    }

    /// The gradient of [`StepGeometry::gauge`] at a canonical step (per metre, metre and
    /// radian), exact: for the ellipsoids `d_k w_k² / g` with `w_k` the inverse semi-axis
    /// of `d`'s octant (continuous across octants: the term vanishes where `d_k` changes
    /// sign), for the polytope the normal of the half-space that attains the gauge. At
    /// the zero step (no gradient) zero.
    #[inline]
    #[must_use]
    pub fn gauge_gradient(&self, d: [Real; 3]) -> [Real; 3] {
        match &self.kind {
            Kind::Reference { .. } | Kind::Ellipsoid { .. } => {
                let w = self.ellipsoid_weights(d);
                let u = [d[0] * w[0], d[1] * w[1], d[2] * w[2]];
                let g = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt();
                if g > 0.0 {
                    std::array::from_fn(|k| u[k] * w[k] / g)
                } else {
                    [0.0; 3]
                }
            }
            Kind::Polytope { n, b } => {
                let u = self.to_scaled(d);
                let best = n.iter().zip(b).map(|(n, b)| (dot(n, &u) / b, n, b)).fold(
                    None,
                    |acc: Option<(Real, &[Real; 3], &Real)>, x| match acc {
                        Some(a) if a.0 >= x.0 => Some(a),
                        _ => Some(x),
                    },
                );
                match best {
                    Some((g, n, b)) if g > 0.0 => {
                        std::array::from_fn(|k| n[k] / (b * self.scale[k]))
                    }
                    _ => [0.0; 3],
                }
            }
        }
    }

    /// A lower bound on [`StepGeometry::gauge`] over the box of canonical steps
    /// `lo ≤ d ≤ hi`: when it exceeds `1 + tol`, no step of the box is in the set. Exact
    /// for the ellipsoids (each octant's norm grows with every `|d_k|`, so the minimum is
    /// at the box's point nearest to zero coordinate by coordinate); for the polytope the
    /// largest of the half-spaces' minima over the box (each linear, so exact per
    /// half-space), which is at most the minimum of their maximum.
    #[must_use]
    pub fn gauge_lower_bound(&self, lo: [Real; 3], hi: [Real; 3]) -> Real {
        match &self.kind {
            Kind::Reference { .. } | Kind::Ellipsoid { .. } => {
                self.gauge(std::array::from_fn(|k| 0.0_f64.clamp(lo[k], hi[k])))
            }
            Kind::Polytope { n, b } => {
                let (l, h) = (self.to_scaled(lo), self.to_scaled(hi));
                n.iter()
                    .zip(b)
                    .map(|(n, b)| (0..3).map(|k| (n[k] * l[k]).min(n[k] * h[k])).sum::<Real>() / b)
                    .fold(0.0, Real::max)
            }
        }
    }

    /// Does every swing foot within `margin` of the canonical step `d` overlap the
    /// support foot (grown by the clearance)? Tested with the swing foot's rectangle
    /// shrunk by `margin` on every side: a rectangle within `margin` (position plus
    /// rotation times the half-diagonal) of `d`'s contains the shrunk one. `false` when the
    /// set cannot self-collide or `margin` swallows the foot.
    #[must_use]
    pub fn self_collides_all_within(&self, d: [Real; 3], margin: Real) -> bool {
        let (hl, hw) = (self.half_length - margin, self.half_width - margin);
        self.can_self_collide
            && hl > 0.0
            && hw > 0.0
            && rects_overlap(
                self.support_half,
                Pose2::new(d[0], self.spacing + d[1], d[2]),
                [hl, hw],
            )
    }

    /// Is the canonical step inside the set with a relative slack `tol` on the gauge?
    #[inline]
    #[must_use]
    pub fn contains(&self, d: [Real; 3], tol: Real) -> bool {
        d.iter().all(|v| v.is_finite()) && self.gauge(d) <= 1.0 + tol
    }

    /// The clip of a canonical step onto the set (module docs: the reference's clip for
    /// the paper's ellipsoid, the Euclidean projection in scaled units otherwise).
    /// Non-finite input gives the zero step.
    #[inline]
    #[must_use]
    #[allow(clippy::single_match_else)] // the reference's arm reads as the original code
    pub fn clip(&self, d: [Real; 3]) -> [Real; 3] {
        match &self.kind {
            Kind::Reference {
                fwd,
                bwd,
                lat,
                rot,
                inv_fwd,
                inv_bwd,
                inv_lat,
                inv_rot,
            } => {
                let c = [
                    d[0].clamp(-fwd, *fwd),
                    d[1].clamp(-lat, *lat),
                    d[2].clamp(-rot, *rot),
                ];
                let (fx, ifx) = if c[0] >= 0.0 {
                    (*fwd, *inv_fwd)
                } else {
                    (*bwd, *inv_bwd)
                };
                let u = [c[0] * ifx, c[1] * inv_lat, c[2] * inv_rot];
                let n2 = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
                if n2 > 1.0 {
                    let k = 1.0 / n2.sqrt();
                    [u[0] * k * fx, u[1] * k * lat, u[2] * k * rot]
                } else {
                    c
                }
            }
            _ => {
                if !d.iter().all(|v| v.is_finite()) {
                    return [0.0; 3];
                }
                if self.gauge(d) <= 1.0 + INSIDE_SLACK {
                    return d;
                }
                let u = self.to_scaled(d);
                let p = self.project_scaled(u);
                std::array::from_fn(|k| p[k] * self.scale[k])
            }
        }
    }

    /// The Euclidean projection of a scaled step `u = d / scale` onto the set (scaled
    /// units). For the paper's ellipsoid, the reference's clip in scaled units.
    #[must_use]
    pub fn project_scaled(&self, u: [Real; 3]) -> [Real; 3] {
        match &self.kind {
            Kind::Reference { .. } => {
                let d = self.clip(std::array::from_fn(|k| u[k] * self.scale[k]));
                std::array::from_fn(|k| d[k] / self.scale[k])
            }
            Kind::Ellipsoid { pos, neg, .. } => {
                let ax = octant_axes(pos, neg, u);
                project_ellipsoid(ax, u)
            }
            Kind::Polytope { n, b } => project_polytope(n, b, u),
        }
    }

    #[inline]
    fn to_scaled(&self, d: [Real; 3]) -> [Real; 3] {
        [
            d[0] / self.scale[0],
            d[1] / self.scale[1],
            d[2] / self.scale[2],
        ]
    }

    /// Can any step of the set put the swing foot on the support foot? (A conservative
    /// bound, see the module docs; `false` proves that no step can.)
    #[must_use]
    pub fn can_self_collide(&self) -> bool {
        self.can_self_collide
    }

    /// Does the canonical step `d` put the swing foot's rectangle on the support foot's
    /// (grown by the clearance)? Exact separating-axis test.
    #[inline]
    #[must_use]
    pub fn self_collides(&self, d: [Real; 3]) -> bool {
        self.can_self_collide
            && rects_overlap(
                self.support_half,
                Pose2::new(d[0], self.spacing + d[1], d[2]),
                [self.half_length, self.half_width],
            )
    }

    /// The separation of the swing foot from the support foot (grown by the clearance)
    /// for the canonical step `d` ([`rects_separation`]): non-negative when clear; `+∞` for a
    /// set that cannot self-collide.
    #[inline]
    #[must_use]
    pub fn support_separation(&self, d: [Real; 3]) -> Real {
        if !self.can_self_collide {
            return Real::INFINITY;
        }
        rects_separation(
            self.support_half,
            Pose2::new(d[0], self.spacing + d[1], d[2]),
            [self.half_length, self.half_width],
        )
    }

    /// The environment's and the planner's step: [`StepGeometry::clip`], then, if the
    /// swing foot would land on the support foot, moved off it (module docs, "The feasible
    /// clip"). Always feasible; a feasible step is returned unchanged; for a set that
    /// cannot self-collide it is [`StepGeometry::clip`].
    #[inline]
    #[must_use]
    pub fn clip_feasible(&self, d: [Real; 3]) -> [Real; 3] {
        let c = self.clip(d);
        if !self.self_collides(c) {
            return c;
        }
        self.off_support(c)
    }

    /// Moves a self-colliding step `c` (inside the set) to a feasible one.
    #[cold]
    fn off_support(&self, c: [Real; 3]) -> [Real; 3] {
        // 1. Outward along dy to the nearest clear position: for fixed (dx, dθ) the
        // overlapping dy form an interval (a slice of the convex set of overlapping
        // translations), above which a lateral gap of both half extents is clear.
        let (s, co) = c[2].sin_cos();
        let extent = self.half_length * s.abs() + self.half_width * co.abs();
        let mut hi = self.support_half[1] + extent - self.spacing + 1e-9;
        let mut lo = c[1];
        if hi > lo {
            // Only dy moves: the swing foot's heading (s, co) is fixed.
            let collides = |dy: Real| {
                rects_overlap_trig(
                    self.support_half,
                    [c[0], self.spacing + dy],
                    s,
                    co,
                    [self.half_length, self.half_width],
                )
            };
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if collides(mid) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
        } else {
            hi = lo;
        }
        // 1 µm beyond the boundary, so that the same test on world poses (other rounding)
        // agrees.
        let out = [c[0], hi + MOVE_OFF_MARGIN, c[2]];
        if self.contains(out, 0.0) && !self.self_collides(out) {
            return out;
        }
        // 2. Outside the set there: its clip, if clear.
        let back = self.clip(out);
        if self.contains(back, 0.0) && !self.self_collides(back) {
            return back;
        }
        // 3. Toward the zero step (clear, checked by validation) along the segment to `c`:
        // the largest clear fraction found by a scan and a bisection.
        let at = |t: Real| c.map(|v| v * t);
        let mut t_clear = 0.0;
        for i in (0..32).rev() {
            let t = Real::from(i) / 32.0;
            if !self.self_collides(at(t)) {
                t_clear = t;
                break;
            }
        }
        let (mut a, mut b) = (t_clear, (t_clear + 1.0 / 32.0).min(1.0));
        for _ in 0..40 {
            let m = 0.5 * (a + b);
            if self.self_collides(at(m)) {
                b = m;
            } else {
                a = m;
            }
        }
        at((a - MOVE_OFF_MARGIN).max(0.0))
    }

    /// Is the canonical step feasible: inside the set (slack `tol`) and clear of the
    /// support foot?
    #[inline]
    #[must_use]
    pub fn feasible(&self, d: [Real; 3], tol: Real) -> bool {
        self.contains(d, tol) && !self.self_collides(d)
    }
}

/// Do two rectangles overlap (open interiors; touching is not an overlap)? The first is
/// centred at the origin, axis-aligned, with half sizes `a` (x, y); the second is centred
/// on `pose` with half sizes `b` along its own axes. Exact: the separating-axis theorem
/// over the four edge normals.
#[inline]
#[must_use]
pub fn rects_overlap(a: [Real; 2], pose: Pose2, b: [Real; 2]) -> bool {
    let (sn, cs) = pose.theta.sin_cos();
    rects_overlap_trig(a, [pose.x, pose.y], sn, cs, b)
}

/// [`rects_overlap`] with the second rectangle's `sin θ`, `cos θ` given (a caller moving
/// it without turning computes them once).
#[inline]
fn rects_overlap_trig(a: [Real; 2], p: [Real; 2], sn: Real, cs: Real, b: [Real; 2]) -> bool {
    let (s, c) = (sn.abs(), cs.abs());
    // Axes of A (x, y): B's projected half extent is b0·|cos| + b1·|sin| (x), b0·|sin| +
    // b1·|cos| (y).
    if p[0].abs() >= a[0] + b[0] * c + b[1] * s {
        return false;
    }
    if p[1].abs() >= a[1] + b[0] * s + b[1] * c {
        return false;
    }
    // Axes of B: the centre offset along B's axes.
    let ox = (cs * p[0] + sn * p[1]).abs();
    let oy = (-sn * p[0] + cs * p[1]).abs();
    if ox >= b[0] + a[0] * c + a[1] * s {
        return false;
    }
    oy < b[1] + a[0] * s + a[1] * c
}

/// The separation of the rectangles of [`rects_overlap`]: the largest gap between them
/// along the four axes of the two rectangles: non-negative exactly when they do not
/// overlap (then a lower bound on their distance; 0 when they touch, which
/// [`rects_overlap`] does not count), negative when they do (minus the smallest of the
/// four overlaps). Continuous in the pose; what the shortener keeps positive.
#[must_use]
pub fn rects_separation(a: [Real; 2], pose: Pose2, b: [Real; 2]) -> Real {
    let (sn, cs) = pose.theta.sin_cos();
    let (s, c) = (sn.abs(), cs.abs());
    let ox = (cs * pose.x + sn * pose.y).abs();
    let oy = (-sn * pose.x + cs * pose.y).abs();
    (pose.x.abs() - (a[0] + b[0] * c + b[1] * s))
        .max(pose.y.abs() - (a[1] + b[0] * s + b[1] * c))
        .max(ox - (b[0] + a[0] * c + a[1] * s))
        .max(oy - (b[1] + a[0] * s + a[1] * c))
}

/// Do two `length × width` foot rectangles at world poses `a` and `b` overlap, the first
/// grown by `clearance` on every side? ([`rects_overlap`] in `a`'s frame.)
#[must_use]
pub fn feet_overlap(a: Pose2, b: Pose2, length: Real, width: Real, clearance: Real) -> bool {
    rects_overlap(
        [length / 2.0 + clearance, width / 2.0 + clearance],
        a.relative(b),
        [length / 2.0, width / 2.0],
    )
}

#[inline]
fn dot(a: &[Real; 3], b: &[Real; 3]) -> Real {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline]
fn octant_axes(pos: &[Real; 3], neg: &[Real; 3], u: [Real; 3]) -> [Real; 3] {
    std::array::from_fn(|k| if u[k] >= 0.0 { pos[k] } else { neg[k] })
}

/// Nearest point of the axis-aligned ellipsoid with semi-axes `a` to `u` (Euclidean).
/// Inside (gauge ≤ 1 + [`INSIDE_SLACK`]): `u` itself. Outside, the nearest point is
/// `q_k = a_k² u_k / (a_k² + t)` with `t > 0` the root of `‖q(t)/a‖ = 1`, i.e. of
/// `ψ(t) = 1/√h(t) − 1` with `h(t) = Σ (a_k u_k / (a_k² + t))²`. As in Moré and Sorensen's
/// trust-region solver, Newton's method runs on `ψ`, not on `h − 1`: `1/√h` is exactly
/// linear in `t` when one axis dominates and concave in general, so from `t = 0`
/// (`ψ < 0`) the iterates climb to the root monotonically, without overshoot, in 2–6
/// steps (against 5–20+ for Newton on `h − 1`, the same nearest point within 1e-15:
/// measured on 100 000 steps 0–10 % outside the NAO-like set), until they stop making
/// progress (machine precision). `q` keeps the signs of `u`, so the octant of `u` is the
/// octant of its projection.
fn project_ellipsoid(a: [Real; 3], u: [Real; 3]) -> [Real; 3] {
    let g2: Real = (0..3).map(|k| (u[k] / a[k]).powi(2)).sum();
    if g2 <= (1.0 + INSIDE_SLACK) * (1.0 + INSIDE_SLACK) {
        return u;
    }
    let a2 = a.map(|v| v * v);
    let au2: [Real; 3] = std::array::from_fn(|k| a2[k] * u[k] * u[k]);
    let mut t: Real = 0.0;
    for _ in 0..100 {
        let (mut h, mut dh) = (0.0, 0.0);
        for k in 0..3 {
            let r = 1.0 / (a2[k] + t);
            h += au2[k] * r * r;
            dh -= 2.0 * au2[k] * r * r * r;
        }
        if h <= 1.0 || dh >= 0.0 {
            break;
        }
        // ψ / ψ' = 2h(√h − 1)/h' (h' < 0): the step is positive while h > 1.
        let next = t + 2.0 * h * (1.0 - h.sqrt()) / dh;
        if next <= t {
            break;
        }
        t = next;
    }
    let q: [Real; 3] = std::array::from_fn(|k| a2[k] * u[k] / (a2[k] + t));
    // Newton stops at f ≥ 0 up to rounding: pull q in by what is left.
    let g = (0..3).map(|k| (q[k] / a[k]).powi(2)).sum::<Real>().sqrt();
    if g > 1.0 {
        q.map(|v| v / g)
    } else {
        q
    }
}

/// Nearest point of `{v : n_i·v ≤ b_i}` (unit normals) to `u`: enumerates active sets of
/// size 1, 2, 3 (linearly independent normals), projects `u` onto their affine set, and
/// returns the first candidate that is feasible with non-negative multipliers (the KKT
/// conditions, sufficient for this convex problem, so that candidate is the unique
/// nearest point). Inside: `u`.
fn project_polytope(n: &[[Real; 3]], b: &[Real], u: [Real; 3]) -> [Real; 3] {
    const TOL: Real = 1e-10;
    let viol = |v: &[Real; 3]| {
        n.iter()
            .zip(b)
            .map(|(ni, bi)| (dot(ni, v) - bi) / bi)
            .fold(Real::NEG_INFINITY, Real::max)
    };
    if viol(&u) <= INSIDE_SLACK {
        return u;
    }
    let m = n.len();
    let feasible = |v: &[Real; 3]| {
        n.iter()
            .zip(b)
            .all(|(ni, bi)| dot(ni, v) <= bi + TOL * bi.max(1.0))
    };
    // One active half-space: only violated ones can be active.
    for i in 0..m {
        let r = dot(&n[i], &u) - b[i];
        if r > 0.0 {
            let q = [u[0] - r * n[i][0], u[1] - r * n[i][1], u[2] - r * n[i][2]];
            if feasible(&q) {
                return finish(n, b, q);
            }
        }
    }
    // Two: q = u − λi ni − λj nj with ni·q = bi, nj·q = bj.
    for i in 0..m {
        for j in i + 1..m {
            let g = dot(&n[i], &n[j]);
            let det = 1.0 - g * g;
            if det < 1e-12 {
                continue;
            }
            let ri = dot(&n[i], &u) - b[i];
            let rj = dot(&n[j], &u) - b[j];
            let li = (ri - g * rj) / det;
            let lj = (rj - g * ri) / det;
            if li < -TOL || lj < -TOL {
                continue;
            }
            let q: [Real; 3] = std::array::from_fn(|k| u[k] - li * n[i][k] - lj * n[j][k]);
            if feasible(&q) {
                return finish(n, b, q);
            }
        }
    }
    // Three: the vertex, with multipliers from u − q = Σ λ n.
    let mut best: Option<([Real; 3], Real)> = None;
    for i in 0..m {
        for j in i + 1..m {
            for k in j + 1..m {
                let Some(q) = solve3([n[i], n[j], n[k]], [b[i], b[j], b[k]]) else {
                    continue;
                };
                if !feasible(&q) {
                    continue;
                }
                let r: [Real; 3] = std::array::from_fn(|c| u[c] - q[c]);
                // Columns are the normals: solve [ni nj nk] λ = r.
                let cols = [
                    [n[i][0], n[j][0], n[k][0]],
                    [n[i][1], n[j][1], n[k][1]],
                    [n[i][2], n[j][2], n[k][2]],
                ];
                if let Some(l) = solve3(cols, r) {
                    if l.iter().all(|&v| v >= -1e-9) {
                        return finish(n, b, q);
                    }
                }
                // Fallback (degenerate vertices): the nearest feasible vertex.
                let dist = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
                if best.is_none_or(|(_, bd)| dist < bd) {
                    best = Some((q, dist));
                }
            }
        }
    }
    finish(n, b, best.map_or([0.0; 3], |(q, _)| q))
}

/// Pulls a projected point inside by the rounding left (gauge ≤ 1), so that it passes the
/// inside test and the clip is idempotent.
fn finish(n: &[[Real; 3]], b: &[Real], q: [Real; 3]) -> [Real; 3] {
    let g = n
        .iter()
        .zip(b)
        .map(|(ni, bi)| dot(ni, &q) / bi)
        .fold(0.0, Real::max);
    if g > 1.0 {
        q.map(|v| v / g)
    } else {
        q
    }
}

/// Solves `A x = y` (rows of `A`) by Cramer's rule; `None` when near-singular.
fn solve3(a: [[Real; 3]; 3], y: [Real; 3]) -> Option<[Real; 3]> {
    let det3 = |m: [[Real; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det3(a);
    if d.abs() < 1e-12 {
        return None;
    }
    Some(std::array::from_fn(|c| {
        let mut m = a;
        for r in 0..3 {
            m[r][c] = y[r];
        }
        det3(m) / d
    }))
}

type Compiled = (Kind, [Real; 3], [Real; 3], [Real; 3]);

fn compile_polytope(rows: &[[Real; 4]]) -> Result<Compiled> {
    /// The far box added to detect unboundedness.
    const FAR: Real = 100.0;
    let field = "robot.step_set.halfspaces";
    if rows.len() < 4 || rows.len() > MAX_HALFSPACES {
        return Err(Error::config(
            field,
            format!(
                "needs 4 to {MAX_HALFSPACES} rows [a_x, a_y, a_theta, b], got {}",
                rows.len()
            ),
        ));
    }
    let mut n = Vec::with_capacity(rows.len());
    let mut b = Vec::with_capacity(rows.len());
    for (i, r) in rows.iter().enumerate() {
        if !r.iter().all(|v| v.is_finite()) {
            return Err(Error::config(field, format!("row {i} {r:?} is not finite")));
        }
        let norm = r[0].hypot(r[1]).hypot(r[2]);
        if norm < 1e-12 {
            return Err(Error::config(field, format!("row {i} has a zero normal")));
        }
        if r[3] <= 0.0 {
            return Err(Error::config(
                field,
                format!(
                    "row {i}: b = {} must be > 0 (the zero step must be strictly inside the set)",
                    r[3]
                ),
            ));
        }
        // Unit normals: the vertex solver's singularity threshold is absolute.
        n.push([r[0] / norm, r[1] / norm, r[2] / norm]);
        b.push(r[3] / norm);
    }
    // Bounding box from the vertices, with a far box added to detect unboundedness.
    let mut all_n = n.clone();
    let mut all_b = b.clone();
    for k in 0..3 {
        let mut e = [0.0; 3];
        e[k] = 1.0;
        all_n.push(e);
        all_b.push(FAR);
        e[k] = -1.0;
        all_n.push(e);
        all_b.push(FAR);
    }
    let (mut lo, mut hi) = ([Real::INFINITY; 3], [Real::NEG_INFINITY; 3]);
    let m = all_n.len();
    for i in 0..m {
        for j in i + 1..m {
            for k in j + 1..m {
                let Some(q) = solve3(
                    [all_n[i], all_n[j], all_n[k]],
                    [all_b[i], all_b[j], all_b[k]],
                ) else {
                    continue;
                };
                if all_n
                    .iter()
                    .zip(&all_b)
                    .all(|(ni, bi)| dot(ni, &q) <= bi + 1e-9 * bi.max(1.0))
                {
                    for c in 0..3 {
                        lo[c] = lo[c].min(q[c]);
                        hi[c] = hi[c].max(q[c]);
                    }
                }
            }
        }
    }
    if (0..3).any(|c| !lo[c].is_finite() || !hi[c].is_finite()) {
        return Err(Error::config(
            field,
            "the polytope has no vertex (degenerate rows)",
        ));
    }
    if (0..3).any(|c| lo[c] <= -FAR * 0.999 || hi[c] >= FAR * 0.999) {
        return Err(Error::config(field, "the polytope is unbounded"));
    }
    let scale: [Real; 3] = std::array::from_fn(|k| hi[k].max(-lo[k]));
    // Scaled: a·d ≤ b with d = s∘u is (a∘s)·u ≤ b; normalise the rows.
    let mut sn = Vec::with_capacity(n.len());
    let mut sb = Vec::with_capacity(n.len());
    for (ni, bi) in n.iter().zip(&b) {
        let a: [Real; 3] = std::array::from_fn(|k| ni[k] * scale[k]);
        let l = a[0].hypot(a[1]).hypot(a[2]);
        sn.push(a.map(|v| v / l));
        sb.push(bi / l);
    }
    Ok((Kind::Polytope { n: sn, b: sb }, scale, lo, hi))
}

/// Step sets for tests elsewhere in the crate (the proofs' tests use them too).
#[cfg(test)]
pub(crate) mod test_sets {
    use super::StepSet;
    use crate::robot::RobotConfig;

    /// The NAO-like robot of issue 11 with an asymmetric ellipsoid.
    pub fn nao_asym() -> RobotConfig {
        RobotConfig {
            foot_length: 0.16,
            foot_width: 0.09,
            feet_spacing: 0.10,
            max_forward: 0.06,
            max_backward: 0.04,
            max_lateral: 0.05,
            max_rotation_deg: 25.0,
            step_set: StepSet::AsymmetricEllipsoid {
                max_inward: 0.02,
                max_toe_in_deg: 10.0,
            },
            ..RobotConfig::default()
        }
    }

    /// A polytope: a box with two corners cut (a long step allows less turn; inward
    /// steps limited), in m / rad.
    pub fn poly() -> RobotConfig {
        RobotConfig {
            step_set: StepSet::Polytope {
                halfspaces: vec![
                    [1.0, 0.0, 0.0, 0.06],
                    [-1.0, 0.0, 0.0, 0.04],
                    [0.0, 1.0, 0.0, 0.05],
                    [0.0, -1.0, 0.0, 0.02],
                    [0.0, 0.0, 1.0, 0.4],
                    [0.0, 0.0, -1.0, 0.2],
                    [1.0, 0.0, 0.1, 0.07],
                    [1.0, 1.0, 0.0, 0.09],
                    [-0.5, 0.3, -0.2, 0.05],
                ],
            },
            ..nao_asym()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::test_sets::{nao_asym, poly};
    use super::*;
    use crate::robot::RobotConfig;
    use proptest::prelude::*;

    fn sample_inside(g: &StepGeometry, rng: &mut impl rand::Rng, n: usize) -> Vec<[Real; 3]> {
        let (lo, hi) = g.bounds();
        let mut v = Vec::with_capacity(n);
        while v.len() < n {
            let d: [Real; 3] = std::array::from_fn(|k| rng.random_range(lo[k]..=hi[k]));
            if g.contains(d, 0.0) {
                v.push(d);
            }
        }
        v
    }

    fn scaled_dist(g: &StepGeometry, a: [Real; 3], b: [Real; 3]) -> Real {
        let s = g.scale();
        (0..3)
            .map(|k| ((a[k] - b[k]) / s[k]).powi(2))
            .sum::<Real>()
            .sqrt()
    }

    #[test]
    fn reference_clip_is_the_robots_clip_step() {
        let r = RobotConfig::default();
        let g = StepGeometry::new(&r);
        assert!(g.is_reference());
        for d in [
            [0.1, 0.05, 0.5],
            [-0.08, 0.01, -0.1],
            [0.0, 0.0, 0.0],
            [0.02, -0.03, 0.2],
        ] {
            // Same map; the environment's form multiplies by 1/n where clip_step divides.
            let (a, b) = (g.clip(d), r.clip_step(d));
            for k in 0..3 {
                assert!((a[k] - b[k]).abs() <= 1e-15, "{a:?} {b:?}");
            }
            assert_eq!(g.gauge(d), r.ellipsoid_norm(d));
        }
        assert_eq!(g.scale(), r.action_box().1);
    }

    /// Sigmaban's set cannot put a foot on the other: the bound says so, and a dense grid
    /// over the ellipsoid (boundary included) confirms it with the exact test.
    #[test]
    fn sigmaban_cannot_self_collide() {
        let r = RobotConfig::default();
        let g = StepGeometry::new(&r);
        assert!(!g.can_self_collide());
        let probe = StepGeometry {
            can_self_collide: true,
            ..g.clone()
        };
        let n = 40;
        let mut tested = 0;
        for i in 0..=n {
            for j in 0..=n {
                for k in 0..=n {
                    let t = |m: usize| -1.0 + 2.0 * m as Real / n as Real;
                    let d = g.clip([
                        t(i) * r.max_forward,
                        t(j) * r.max_lateral,
                        t(k) * r.max_rotation(),
                    ]);
                    assert!(!probe.self_collides(d), "{d:?}");
                    tested += 1;
                }
            }
        }
        assert!(tested > 60_000);
        // The worst case (most inward, most turned) still has 8 mm to spare.
        assert!(!probe.self_collides([0.0, -0.04, 0.0]));
    }

    #[test]
    fn nao_self_collision_cases() {
        let g = StepGeometry::new(&nao_asym());
        assert!(g.can_self_collide());
        // 0.10 m spacing, 0.09 m feet: 1 cm inward touches, 2 cm overlaps.
        assert!(!g.self_collides([0.0, -0.009, 0.0]));
        assert!(g.self_collides([0.0, -0.015, 0.0]));
        // Toe-in of 10° at zero step: half extent 0.08 sin + 0.045 cos = 0.0582 > 0.055.
        assert!(g.self_collides([0.0, 0.0, -10f64.to_radians()]));
        // 5°: 0.08 sin + 0.045 cos = 0.0518 < 0.055.
        assert!(!g.self_collides([0.0, 0.0, -5f64.to_radians()]));
        // A forward step with the toe out brings the heel inward onto the support's toe.
        assert!(g.self_collides([0.05, 0.0, 25f64.to_radians()]));
        assert!(!g.self_collides([0.05, 0.0, -10f64.to_radians()]));
        assert!(!g.self_collides([0.0, 0.0, 0.0]));
        // Clearance grows the support foot.
        let mut r = nao_asym();
        r.feet_clearance = 0.006;
        let g = StepGeometry::new(&r);
        assert!(g.self_collides([0.0, -0.005, 0.0]));
    }

    #[test]
    fn rects_separation_is_negative_exactly_when_they_overlap() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(5);
        let (a, b) = ([0.08, 0.045], [0.07, 0.04]);
        for _ in 0..20_000 {
            let pose = Pose2::new(
                rng.random_range(-0.3..0.3),
                rng.random_range(-0.3..0.3),
                rng.random_range(-3.2..3.2),
            );
            let sep = rects_separation(a, pose, b);
            assert_eq!(sep < 0.0, rects_overlap(a, pose, b), "{pose:?}: {sep}");
        }
        // A lateral gap is the separation itself.
        let sep = rects_separation(a, Pose2::new(0.0, 0.1, 0.0), b);
        assert!((sep - (0.1 - 0.085)).abs() < 1e-12);
    }

    #[test]
    fn rects_overlap_matches_brute_force() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(3);
        let (a, b) = ([0.08, 0.045], [0.07, 0.04]);
        let inside = |p: [Real; 2], h: [Real; 2]| p[0].abs() < h[0] && p[1].abs() < h[1];
        let mut hits = 0;
        for _ in 0..3000 {
            let pose = Pose2::new(
                rng.random_range(-0.25..0.25),
                rng.random_range(-0.2..0.2),
                rng.random_range(-3.2..3.2),
            );
            // Brute force: sample points of B and test them in A (and edges crossing).
            let (s, c) = pose.theta.sin_cos();
            let mut any = false;
            for i in 0..=40 {
                for j in 0..=40 {
                    let u = -b[0] + 2.0 * b[0] * f64::from(i) / 40.0;
                    let v = -b[1] + 2.0 * b[1] * f64::from(j) / 40.0;
                    let p = [pose.x + c * u - s * v, pose.y + s * u + c * v];
                    any |= inside(p, a);
                }
            }
            let sat = rects_overlap(a, pose, b);
            // The sampled test can miss thin overlaps, never invent one.
            if any {
                assert!(sat, "{pose:?}");
                hits += 1;
            }
        }
        assert!(hits > 300);
        // A thin overlap the grid may miss is still found; touching is not an overlap.
        assert!(rects_overlap(a, Pose2::new(0.0, 0.0849, 0.0), b));
        assert!(!rects_overlap(a, Pose2::new(0.0, 0.085, 0.0), b));
        // Diagonal corner-to-corner case that fails on A's axes only with SAT on B's axes.
        assert!(!rects_overlap(
            [0.05, 0.05],
            Pose2::new(0.1, 0.1, std::f64::consts::FRAC_PI_4),
            [0.05, 0.01]
        ));
    }

    #[test]
    fn polytope_validation_names_the_problem() {
        let mut r = poly();
        let StepSet::Polytope { halfspaces } = &mut r.step_set else {
            unreachable!()
        };
        // No row bounds dx from above any more: unbounded forward.
        halfspaces.retain(|h| h[0] <= 0.0);
        let e = StepGeometry::try_new(&r).unwrap_err().to_string();
        assert!(e.contains("unbounded"), "{e}");
        let mut r = poly();
        let StepSet::Polytope { halfspaces } = &mut r.step_set else {
            unreachable!()
        };
        halfspaces[2][3] = 0.0;
        let e = StepGeometry::try_new(&r).unwrap_err().to_string();
        assert!(e.contains("strictly inside"), "{e}");
        let r = RobotConfig {
            step_set: StepSet::Polytope {
                halfspaces: vec![[1.0, 0.0, 0.0, 1.0]],
            },
            ..RobotConfig::default()
        };
        assert!(StepGeometry::try_new(&r).is_err());
    }

    #[test]
    fn polytope_bounds_are_its_box() {
        let g = StepGeometry::new(&poly());
        let (lo, hi) = g.bounds();
        for (a, b) in lo.iter().zip([-0.04, -0.02, -0.2]) {
            assert!((a - b).abs() < 1e-12, "{lo:?}");
        }
        assert!(
            (hi[0] - 0.06).abs() < 1e-12 && (hi[1] - 0.05).abs() < 1e-12,
            "{hi:?}"
        );
        assert!((g.scale()[0] - 0.06).abs() < 1e-12);
    }

    fn check_projection(g: &StepGeometry, d: [Real; 3], inside: &[[Real; 3]]) {
        let p = g.clip(d);
        assert!(g.contains(p, 1e-9), "{d:?} -> {p:?} gauge {}", g.gauge(p));
        // Idempotent (exactly).
        assert_eq!(g.clip(p), p);
        // Nearest: no sampled point of the set is closer (scaled metric).
        let dp = scaled_dist(g, d, p);
        for &q in inside {
            assert!(
                scaled_dist(g, d, q) >= dp - 1e-9,
                "{q:?} closer to {d:?} than {p:?}"
            );
        }
        if g.contains(d, 0.0) {
            assert_eq!(p, d);
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        #[test]
        fn asymmetric_ellipsoid_clip_is_the_nearest_point(
            x in -0.15f64..0.15, y in -0.12f64..0.12, t in -1.0f64..1.0,
        ) {
            use rand::SeedableRng;
            let g = StepGeometry::new(&nao_asym());
            let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(7);
            let mut inside = sample_inside(&g, &mut rng, 3000);
            // Boundary points too: radial scalings of samples onto the surface.
            let surface: Vec<_> = inside.iter().map(|d| {
                let k = g.gauge(*d);
                d.map(|v| v / k)
            }).collect();
            inside.extend(surface);
            check_projection(&g, [x, y, t], &inside);
        }

        #[test]
        fn polytope_clip_is_the_nearest_point(
            x in -0.15f64..0.15, y in -0.12f64..0.12, t in -1.0f64..1.0,
        ) {
            use rand::SeedableRng;
            let g = StepGeometry::new(&poly());
            let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(8);
            let mut inside = sample_inside(&g, &mut rng, 3000);
            let surface: Vec<_> = inside.iter().map(|d| {
                let k = g.gauge(*d);
                d.map(|v| v / k)
            }).collect();
            inside.extend(surface);
            check_projection(&g, [x, y, t], &inside);
        }

        /// The analytic gauge gradient is the gauge's derivative (central differences),
        /// for all three kinds of set, away from the polytope's ties between faces.
        #[test]
        fn gauge_gradient_matches_finite_differences(
            x in -0.15f64..0.15, y in -0.12f64..0.12, t in -1.0f64..1.0,
        ) {
            for r in [RobotConfig::default(), nao_asym(), poly()] {
                let g = StepGeometry::new(&r);
                let d = [x, y, t];
                let h = 1e-7;
                let fd: [Real; 3] = std::array::from_fn(|k| {
                    let (mut a, mut b) = (d, d);
                    a[k] += h;
                    b[k] -= h;
                    (g.gauge(a) - g.gauge(b)) / (2.0 * h)
                });
                // One-sided differences agree where the gauge is smooth at d.
                let smooth = (0..3).all(|k| {
                    let mut a = d;
                    a[k] += h;
                    let mut b = d;
                    b[k] -= h;
                    let right = (g.gauge(a) - g.gauge(d)) / h;
                    let left = (g.gauge(d) - g.gauge(b)) / h;
                    (right - left).abs() <= 1e-4 * (1.0 + right.abs())
                });
                prop_assume!(smooth);
                let an = g.gauge_gradient(d);
                for k in 0..3 {
                    prop_assert!(
                        (an[k] - fd[k]).abs() <= 1e-5 * (1.0 + fd[k].abs()),
                        "{:?}: {:?} against {:?}", r.step_set, an, fd
                    );
                }
            }
        }

        /// The reference clip lands inside and is idempotent up to one rounding (a clipped
        /// step's norm may come out at 1 + 1 ulp, which a second clip rescales); it is not
        /// a nearest point.
        #[test]
        fn reference_clip_idempotent_inside(
            x in -0.2f64..0.2, y in -0.2f64..0.2, t in -1.0f64..1.0,
        ) {
            let g = StepGeometry::new(&RobotConfig::default());
            let p = g.clip([x, y, t]);
            prop_assert!(g.contains(p, 1e-12));
            let q = g.clip(p);
            for k in 0..3 {
                prop_assert!((q[k] - p[k]).abs() <= 1e-15, "{:?} {:?}", p, q);
            }
        }
    }

    /// Rows scaled by any positive factor are the same half-spaces: the same set, the
    /// same bounds (the vertex solver works on unit normals).
    #[test]
    fn polytope_rows_of_any_scale_compile_alike() {
        let StepSet::Polytope { halfspaces: rows } = poly().step_set else {
            unreachable!()
        };
        let a = StepGeometry::try_new(&poly()).unwrap();
        for f in [1e-5, 1e3] {
            let r = RobotConfig {
                step_set: StepSet::Polytope {
                    halfspaces: rows.iter().map(|r| r.map(|v| v * f)).collect(),
                },
                ..poly()
            };
            let b = StepGeometry::try_new(&r).unwrap();
            for k in 0..3 {
                assert!((a.bounds().0[k] - b.bounds().0[k]).abs() < 1e-9, "{f}");
                assert!((a.bounds().1[k] - b.bounds().1[k]).abs() < 1e-9, "{f}");
            }
        }
    }

    /// The projection of a point far beyond a polytope vertex is that vertex; a point
    /// beyond a face lands on the face.
    #[test]
    fn polytope_faces_and_vertices() {
        let r = RobotConfig {
            step_set: StepSet::Polytope {
                halfspaces: vec![
                    [1.0, 0.0, 0.0, 0.05],
                    [-1.0, 0.0, 0.0, 0.05],
                    [0.0, 1.0, 0.0, 0.05],
                    [0.0, -1.0, 0.0, 0.05],
                    [0.0, 0.0, 1.0, 0.5],
                    [0.0, 0.0, -1.0, 0.5],
                ],
            },
            ..RobotConfig::default()
        };
        let g = StepGeometry::new(&r);
        let p = g.clip([1.0, 1.0, 10.0]);
        for (a, b) in p.iter().zip([0.05, 0.05, 0.5]) {
            assert!((a - b).abs() < 1e-12, "{p:?}");
        }
        let p = g.clip([0.07, 0.01, 0.1]);
        for (a, b) in p.iter().zip([0.05, 0.01, 0.1]) {
            assert!((a - b).abs() < 1e-12, "{p:?}");
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        /// The feasible clip always lands inside the set and off the support foot, leaves
        /// feasible steps alone, and is the plain clip for Sigmaban.
        #[test]
        fn feasible_clip_is_feasible(
            x in -0.1f64..0.1, y in -0.08f64..0.08, t in -0.8f64..0.8,
        ) {
            let sig = StepGeometry::new(&RobotConfig::default());
            prop_assert_eq!(sig.clip_feasible([x, y, t]), sig.clip([x, y, t]));
            for r in [nao_asym(), poly()] {
                let g = StepGeometry::new(&r);
                let p = g.clip_feasible([x, y, t]);
                prop_assert!(g.contains(p, 1e-9), "{:?}", p);
                prop_assert!(!g.self_collides(p), "{:?}", p);
                prop_assert_eq!(g.clip_feasible(p), p);
                let c = g.clip([x, y, t]);
                if !g.self_collides(c) {
                    prop_assert_eq!(p, c);
                }
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(128))]

        /// The gauge's lower bound over a box is at most the gauge at every point of the
        /// box (sampled), and for the ellipsoids attained at the box's point nearest zero.
        #[test]
        fn gauge_lower_bound_bounds_the_box(
            x in -0.12f64..0.12, y in -0.1f64..0.1, t in -0.8f64..0.8,
            hx in 0.0f64..0.05, hy in 0.0f64..0.05, ht in 0.0f64..0.4,
        ) {
            use rand::{Rng, SeedableRng};
            let (lo, hi) = ([x - hx, y - hy, t - ht], [x + hx, y + hy, t + ht]);
            let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(9);
            for r in [RobotConfig::default(), nao_asym(), poly()] {
                let g = StepGeometry::new(&r);
                let lb = g.gauge_lower_bound(lo, hi);
                for _ in 0..200 {
                    let d: [Real; 3] = std::array::from_fn(|k| rng.random_range(lo[k]..=hi[k]));
                    prop_assert!(g.gauge(d) >= lb - 1e-12, "{:?}: {} < {}", r.step_set, g.gauge(d), lb);
                }
                if !matches!(r.step_set, StepSet::Polytope { .. }) {
                    let near: [Real; 3] = std::array::from_fn(|k| 0.0_f64.clamp(lo[k], hi[k]));
                    prop_assert!((g.gauge(near) - lb).abs() < 1e-12);
                }
            }
        }

        /// A step whose shrunk foot overlaps the support foot has every step within the
        /// margin overlapping it (sampled, position and rotation).
        #[test]
        fn self_collision_within_a_margin_holds_for_every_nearby_step(
            x in -0.05f64..0.05, y in -0.06f64..0.02, t in -0.5f64..0.5, m in 0.0f64..0.02,
        ) {
            use rand::{Rng, SeedableRng};
            let g = StepGeometry::new(&nao_asym());
            prop_assume!(g.self_collides_all_within([x, y, t], m));
            let rho = g.half_length.hypot(g.half_width);
            let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(10);
            for _ in 0..200 {
                // Split the margin between position and rotation.
                let share: Real = rng.random_range(0.0..=1.0);
                let (r, a) = (share * m, (1.0 - share) * m / rho);
                let phi: Real = rng.random_range(0.0..std::f64::consts::TAU);
                let e = [r * phi.cos(), r * phi.sin(), a * if rng.random_bool(0.5) { 1.0 } else { -1.0 }];
                let d = [x + e[0], y + e[1], t + e[2]];
                prop_assert!(g.self_collides(d), "{:?} within {} of {:?}", d, m, [x, y, t]);
            }
        }
    }
}
