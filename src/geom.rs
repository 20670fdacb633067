//! Planar geometry: the one math module.
//!
//! [`Real`] is the float type of all geometry (f64: plans are compared to 1e-4 and
//! poses are composed over a hundred steps). Poses are SE(2) elements `(x, y, θ)`, feet are
//! rectangles centred on their pose, obstacles are circles and convex polygons
//! ([`polygon`]).

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

pub mod polygon;
pub use polygon::ConvexPolygon;

/// The float type of all geometry.
pub type Real = f64;

/// Wraps an angle into `[-π, π)`.
///
/// # Example
/// ```
/// use footstepnet::geom::wrap_angle;
/// assert!((wrap_angle(3.0 * std::f64::consts::PI) + std::f64::consts::PI).abs() < 1e-12);
/// ```
#[inline]
#[must_use]
pub fn wrap_angle(a: Real) -> Real {
    if (-PI..PI).contains(&a) {
        return a;
    }
    let w = (a + PI).rem_euclid(2.0 * PI) - PI;
    // rem_euclid can round up to exactly 2π for tiny negative inputs.
    if w >= PI {
        w - 2.0 * PI
    } else {
        w
    }
}

/// A 2D vector (or point), in metres.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Vec2 {
    /// x, m.
    pub x: Real,
    /// y, m.
    pub y: Real,
}

impl Vec2 {
    /// Builds a vector.
    #[inline]
    #[must_use]
    pub const fn new(x: Real, y: Real) -> Self {
        Self { x, y }
    }
    /// Euclidean norm.
    #[inline]
    #[must_use]
    pub fn norm(self) -> Real {
        self.x.hypot(self.y)
    }
    /// Squared norm.
    #[inline]
    #[must_use]
    pub fn norm_squared(self) -> Real {
        self.x * self.x + self.y * self.y
    }
    /// `k · self`.
    #[inline]
    #[must_use]
    pub fn scale(self, k: Real) -> Vec2 {
        Vec2::new(self.x * k, self.y * k)
    }
}

impl std::ops::Sub for Vec2 {
    type Output = Vec2;
    #[inline]
    fn sub(self, o: Vec2) -> Vec2 {
        Vec2::new(self.x - o.x, self.y - o.y)
    }
}

impl std::ops::Add for Vec2 {
    type Output = Vec2;
    #[inline]
    fn add(self, o: Vec2) -> Vec2 {
        Vec2::new(self.x + o.x, self.y + o.y)
    }
}

/// An SE(2) pose: position (m) and heading θ (rad), e.g. a foot in the world frame.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Pose2 {
    /// x, m.
    pub x: Real,
    /// y, m.
    pub y: Real,
    /// Heading, rad.
    pub theta: Real,
}

impl Pose2 {
    /// Builds a pose.
    #[inline]
    #[must_use]
    pub const fn new(x: Real, y: Real, theta: Real) -> Self {
        Self { x, y, theta }
    }

    /// The position part.
    #[inline]
    #[must_use]
    pub fn position(self) -> Vec2 {
        Vec2::new(self.x, self.y)
    }

    /// `true` when all three numbers are finite.
    #[must_use]
    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.theta.is_finite()
    }

    /// Composition `self ∘ other`: `other` is expressed in `self`'s frame; the result is in
    /// the frame `self` is expressed in. The heading is wrapped into `[-π, π)`.
    #[inline]
    #[must_use]
    pub fn compose(self, other: Pose2) -> Pose2 {
        let (s, c) = self.theta.sin_cos();
        Pose2::new(
            self.x + c * other.x - s * other.y,
            self.y + s * other.x + c * other.y,
            wrap_angle(self.theta + other.theta),
        )
    }

    /// The inverse transform: `p.compose(p.inverse())` is the identity.
    #[inline]
    #[must_use]
    pub fn inverse(self) -> Pose2 {
        let (s, c) = self.theta.sin_cos();
        Pose2::new(
            -c * self.x - s * self.y,
            s * self.x - c * self.y,
            wrap_angle(-self.theta),
        )
    }

    /// `other` expressed in `self`'s frame: `self⁻¹ ∘ other`.
    #[inline]
    #[must_use]
    pub fn relative(self, other: Pose2) -> Pose2 {
        let (s, c) = self.theta.sin_cos();
        let dx = other.x - self.x;
        let dy = other.y - self.y;
        Pose2::new(
            c * dx + s * dy,
            -s * dx + c * dy,
            wrap_angle(other.theta - self.theta),
        )
    }

    /// A point given in this pose's frame, expressed in the outer frame.
    #[inline]
    #[must_use]
    pub fn transform_point(self, p: Vec2) -> Vec2 {
        let (s, c) = self.theta.sin_cos();
        Vec2::new(self.x + c * p.x - s * p.y, self.y + s * p.x + c * p.y)
    }

    /// A point given in the outer frame, expressed in this pose's frame.
    #[inline]
    #[must_use]
    pub fn inverse_transform_point(self, p: Vec2) -> Vec2 {
        let (s, c) = self.theta.sin_cos();
        let dx = p.x - self.x;
        let dy = p.y - self.y;
        Vec2::new(c * dx + s * dy, -s * dx + c * dy)
    }

    /// Mirror image across the world x axis (`y → −y`, `θ → −θ`).
    #[must_use]
    pub fn mirrored(self) -> Pose2 {
        Pose2::new(self.x, -self.y, wrap_angle(-self.theta))
    }
}

/// Which foot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Foot {
    /// The left foot.
    Left,
    /// The right foot.
    Right,
}

impl Foot {
    /// The other foot.
    #[inline]
    #[must_use]
    pub fn other(self) -> Foot {
        match self {
            Foot::Left => Foot::Right,
            Foot::Right => Foot::Left,
        }
    }

    /// `"left"` or `"right"`.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Foot::Left => "left",
            Foot::Right => "right",
        }
    }

    /// The mirror sign σ of the paper: +1 for a right support foot, −1 for a left one.
    #[inline]
    #[must_use]
    pub fn sigma(self) -> Real {
        match self {
            Foot::Left => -1.0,
            Foot::Right => 1.0,
        }
    }
}

impl std::fmt::Display for Foot {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl std::str::FromStr for Foot {
    type Err = crate::Error;
    fn from_str(s: &str) -> crate::Result<Foot> {
        match s.trim().to_ascii_lowercase().as_str() {
            "left" | "l" => Ok(Foot::Left),
            "right" | "r" => Ok(Foot::Right),
            other => Err(crate::Error::InvalidInput(format!(
                "unknown foot {other:?} (expected left or right)"
            ))),
        }
    }
}

/// The pose of the swing foot when it stands beside the support foot, parallel, at the
/// feet spacing `spacing` (the "neutral" pose): `+spacing` along the support's y axis when
/// the support is the right foot, `−spacing` when it is the left foot.
#[inline]
#[must_use]
pub fn neutral_pose(support: Pose2, support_foot: Foot, spacing: Real) -> Pose2 {
    support.compose(Pose2::new(0.0, support_foot.sigma() * spacing, 0.0))
}

/// Checks a pose for a plan or a scene, naming it `what`: finite, x and y within
/// ±[`MAX_COORDINATE`], the heading within ±1000 rad.
///
/// # Errors
/// [`crate::Error::InvalidInput`] naming `what` and the number.
pub fn check_pose(what: &str, p: Pose2) -> crate::Result<()> {
    if !p.is_finite() {
        return Err(crate::Error::InvalidInput(format!(
            "{what} must be finite, got ({}, {}, {})",
            p.x, p.y, p.theta
        )));
    }
    if p.x.abs() > MAX_COORDINATE || p.y.abs() > MAX_COORDINATE {
        return Err(crate::Error::InvalidInput(format!(
            "{what} ({}, {}) is out of range: coordinates must be within ±{MAX_COORDINATE} m",
            crate::error::short_number(p.x),
            crate::error::short_number(p.y)
        )));
    }
    if p.theta.abs() > 1.0e3 {
        return Err(crate::Error::InvalidInput(format!(
            "{what} heading {} rad ({}°) is out of range (|θ| ≤ 1000 rad)",
            crate::error::short_number(p.theta),
            crate::error::short_number(p.theta.to_degrees())
        )));
    }
    Ok(())
}

/// The range checks of an environment's reset options (finite numbers checked first):
/// poses as [`check_pose`], the obstacle within ±[`MAX_COORDINATE`].
///
/// # Errors
/// [`crate::Error::InvalidInput`] naming the option.
#[cold]
pub(crate) fn check_reset_ranges(
    start: Option<[Real; 3]>,
    target: Option<[Real; 3]>,
    radius: Option<Real>,
    position: Option<[Real; 2]>,
) -> crate::Result<()> {
    use crate::error::short_number;
    for (name, p) in [("start_foot_pose", start), ("target_foot_pose", target)] {
        if let Some(p) = p {
            check_pose(name, Pose2::new(p[0], p[1], p[2]))?;
        }
    }
    if let Some(r) = radius.filter(|r| *r > MAX_COORDINATE) {
        return Err(crate::Error::InvalidInput(format!(
            "obstacle_radius must be in [0, {MAX_COORDINATE}] m, got {}",
            short_number(r)
        )));
    }
    if let Some(p) = position.filter(|p| p.iter().any(|x| x.abs() > MAX_COORDINATE)) {
        return Err(crate::Error::InvalidInput(format!(
            "obstacle_position must be within ±{MAX_COORDINATE} m, got [{}, {}]",
            short_number(p[0]),
            short_number(p[1])
        )));
    }
    Ok(())
}

/// Largest coordinate (and radius) of a pose or an obstacle, m: footstep scenes are
/// metres across, and beyond this `f64` poses lose the millimetres a footstep needs.
pub const MAX_COORDINATE: Real = 1.0e4;

/// A circular obstacle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Circle {
    /// Centre, m.
    pub center: Vec2,
    /// Radius, m.
    pub radius: Real,
}

impl Circle {
    /// Builds a circle.
    #[must_use]
    pub const fn new(x: Real, y: Real, radius: Real) -> Self {
        Self {
            center: Vec2::new(x, y),
            radius,
        }
    }

    /// Checks the numbers are finite and the radius non-negative.
    ///
    /// # Errors
    /// [`crate::Error::InvalidInput`] naming the bad number.
    pub fn validate(&self) -> crate::Result<()> {
        if !(self.center.x.is_finite() && self.center.y.is_finite()) {
            return Err(crate::Error::InvalidInput(format!(
                "obstacle centre must be finite, got ({}, {})",
                self.center.x, self.center.y
            )));
        }
        if !self.radius.is_finite() || self.radius < 0.0 {
            return Err(crate::Error::InvalidInput(format!(
                "obstacle radius must be finite and >= 0, got {}",
                self.radius
            )));
        }
        if self.center.x.abs() > MAX_COORDINATE
            || self.center.y.abs() > MAX_COORDINATE
            || self.radius > MAX_COORDINATE
        {
            return Err(crate::Error::InvalidInput(format!(
                "obstacle ({}, {}, r {}) is out of range (within ±{MAX_COORDINATE} m)",
                crate::error::short_number(self.center.x),
                crate::error::short_number(self.center.y),
                crate::error::short_number(self.radius)
            )));
        }
        Ok(())
    }
}

/// How a foot is tested against an obstacle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CollisionModel {
    /// Exact rectangle–circle intersection (the default everywhere).
    #[default]
    Exact,
    /// The reference environment's test: a collision iff one of the foot's four corners is
    /// strictly inside the circle. Misses circles that cut an edge without containing a
    /// corner; kept for parity with the published environment.
    Corners,
}

impl std::str::FromStr for CollisionModel {
    type Err = crate::Error;
    fn from_str(s: &str) -> crate::Result<Self> {
        match s.trim().to_ascii_lowercase().as_str() {
            "exact" => Ok(CollisionModel::Exact),
            "corners" | "corner" => Ok(CollisionModel::Corners),
            other => Err(crate::Error::InvalidInput(format!(
                "unknown collision model {other:?} (expected exact or corners)"
            ))),
        }
    }
}

/// The four corners of a `length × width` rectangle centred on `pose` (length along the
/// pose's x axis), counter-clockwise from front-left.
#[must_use]
pub fn rect_corners(pose: Pose2, length: Real, width: Real) -> [Vec2; 4] {
    let (hl, hw) = (length / 2.0, width / 2.0);
    [
        pose.transform_point(Vec2::new(hl, hw)),
        pose.transform_point(Vec2::new(-hl, hw)),
        pose.transform_point(Vec2::new(-hl, -hw)),
        pose.transform_point(Vec2::new(hl, -hw)),
    ]
}

/// Exact test: does the closed `length × width` rectangle centred on `pose` meet the open
/// disc of `circle`? (Touching at one point is not a collision.)
///
/// # Example
/// ```
/// use footstepnet::geom::{rect_circle_intersect, Circle, Pose2};
/// let foot = Pose2::new(0.0, 0.0, 0.0);
/// // A circle cutting the middle of the front edge, containing no corner.
/// assert!(rect_circle_intersect(foot, 0.14, 0.08, &Circle::new(0.09, 0.0, 0.03)));
/// assert!(!rect_circle_intersect(foot, 0.14, 0.08, &Circle::new(0.2, 0.0, 0.03)));
/// ```
#[inline]
#[must_use]
pub fn rect_circle_intersect(pose: Pose2, length: Real, width: Real, circle: &Circle) -> bool {
    let (s, c) = pose.theta.sin_cos();
    rect_circle_intersect_trig(pose, s, c, length, width, circle)
}

/// [`rect_circle_intersect`] with the pose heading's sine and cosine given.
#[inline]
#[must_use]
pub fn rect_circle_intersect_trig(
    pose: Pose2,
    sin: Real,
    cos: Real,
    length: Real,
    width: Real,
    circle: &Circle,
) -> bool {
    let dx = circle.center.x - pose.x;
    let dy = circle.center.y - pose.y;
    let local = Vec2::new(cos * dx + sin * dy, -sin * dx + cos * dy);
    let qx = local.x.abs() - length / 2.0;
    let qy = local.y.abs() - width / 2.0;
    let dx = qx.max(0.0);
    let dy = qy.max(0.0);
    dx * dx + dy * dy < circle.radius * circle.radius
}

/// The reference environment's test: is one of the rectangle's corners strictly inside the
/// circle? See [`CollisionModel::Corners`].
#[inline]
#[must_use]
pub fn rect_corners_in_circle(pose: Pose2, length: Real, width: Real, circle: &Circle) -> bool {
    let (s, c) = pose.theta.sin_cos();
    rect_corners_in_circle_trig(pose, s, c, length, width, circle)
}

/// [`rect_corners_in_circle`] with the pose heading's sine and cosine given.
#[inline]
#[must_use]
pub fn rect_corners_in_circle_trig(
    pose: Pose2,
    sin: Real,
    cos: Real,
    length: Real,
    width: Real,
    circle: &Circle,
) -> bool {
    let r2 = circle.radius * circle.radius;
    let (hl, hw) = (length / 2.0, width / 2.0);
    // Corner offsets from the centre, in the world frame, relative to the circle centre.
    let cx = pose.x - circle.center.x;
    let cy = pose.y - circle.center.y;
    [(hl, hw), (-hl, hw), (-hl, -hw), (hl, -hw)]
        .iter()
        .any(|&(u, v)| {
            let x = cx + cos * u - sin * v;
            let y = cy + sin * u + cos * v;
            x * x + y * y < r2
        })
}

/// [`foot_collides`] with the pose heading's sine and cosine given.
#[inline]
#[must_use]
pub fn foot_collides_trig(
    pose: Pose2,
    sin: Real,
    cos: Real,
    length: Real,
    width: Real,
    circle: &Circle,
    model: CollisionModel,
) -> bool {
    match model {
        CollisionModel::Exact => rect_circle_intersect_trig(pose, sin, cos, length, width, circle),
        CollisionModel::Corners => {
            rect_corners_in_circle_trig(pose, sin, cos, length, width, circle)
        }
    }
}

/// Foot-versus-obstacle test under `model`.
#[inline]
#[must_use]
pub fn foot_collides(
    pose: Pose2,
    length: Real,
    width: Real,
    circle: &Circle,
    model: CollisionModel,
) -> bool {
    match model {
        CollisionModel::Exact => rect_circle_intersect(pose, length, width, circle),
        CollisionModel::Corners => rect_corners_in_circle(pose, length, width, circle),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    #[test]
    fn wrap_angle_range() {
        for k in -10..10 {
            let a = f64::from(k) * 0.7;
            let w = wrap_angle(a);
            assert!((-PI..PI).contains(&w), "{a} -> {w}");
            assert_abs_diff_eq!((a - w).sin(), 0.0, epsilon = 1e-9);
        }
        assert_abs_diff_eq!(wrap_angle(PI), -PI);
    }

    #[test]
    fn compose_relative_consistent() {
        let a = Pose2::new(0.3, -1.2, 2.5);
        let b = Pose2::new(-0.7, 0.4, -2.9);
        let r = a.relative(b);
        let back = a.compose(r);
        assert_abs_diff_eq!(back.x, b.x, epsilon = 1e-12);
        assert_abs_diff_eq!(back.y, b.y, epsilon = 1e-12);
        assert_abs_diff_eq!(wrap_angle(back.theta - b.theta), 0.0, epsilon = 1e-12);
    }

    #[test]
    fn neutral_pose_sides() {
        let s = Pose2::new(1.0, 2.0, PI / 2.0);
        let l = neutral_pose(s, Foot::Right, 0.15);
        // Right support facing +y: the left foot stands at -x.
        assert_abs_diff_eq!(l.x, 0.85, epsilon = 1e-12);
        assert_abs_diff_eq!(l.y, 2.0, epsilon = 1e-12);
        let r = neutral_pose(s, Foot::Left, 0.15);
        assert_abs_diff_eq!(r.x, 1.15, epsilon = 1e-12);
    }

    #[test]
    fn exact_catches_edge_cut_that_corners_miss() {
        let foot = Pose2::new(0.0, 0.0, 0.3);
        let c = Circle {
            center: foot.transform_point(Vec2::new(0.0, 0.05)),
            radius: 0.02,
        };
        assert!(rect_circle_intersect(foot, 0.14, 0.08, &c));
        assert!(!rect_corners_in_circle(foot, 0.14, 0.08, &c));
    }
}
