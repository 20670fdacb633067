//! Convex polygons: obstacles that are not discs (goal posts, the field border, a bench,
//! a robot's footprint), and the exact footstep–polygon test.
//!
//! A footstep is a closed rectangle, an obstacle an open set: touching is not a
//! collision, as for [`super::rect_circle_intersect`]. The test is the separating-axis
//! theorem on the rectangle's two axes and the polygon's edge normals, which is exact
//! for two convex shapes.

use super::{Circle, Pose2, Real, Vec2};
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// Smallest accepted polygon area, m² (1 mm²): anything thinner is a degenerate input.
pub const MIN_POLYGON_AREA: Real = 1e-6;

/// Most vertices accepted in one polygon.
pub const MAX_POLYGON_VERTICES: usize = 256;

/// A convex polygon, vertices counter-clockwise (whatever order it was given in).
///
/// Serialized as its vertex list `[[x, y], ...]`; deserializing validates it.
///
/// # Example
/// ```
/// use footstepnet::geom::{ConvexPolygon, Pose2, Vec2};
/// let post = ConvexPolygon::new(vec![
///     Vec2::new(1.0, 0.0), Vec2::new(1.1, 0.0), Vec2::new(1.1, 0.1), Vec2::new(1.0, 0.1),
/// ]).unwrap();
/// assert!(post.foot_collides(Pose2::new(0.95, 0.05, 0.0), 0.14, 0.08));
/// assert!(!post.foot_collides(Pose2::new(0.8, 0.05, 0.0), 0.14, 0.08));
/// // A bow tie is not convex.
/// assert!(ConvexPolygon::new(vec![
///     Vec2::new(0.0, 0.0), Vec2::new(1.0, 1.0), Vec2::new(1.0, 0.0), Vec2::new(0.0, 1.0),
/// ]).is_err());
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct ConvexPolygon {
    vertices: Vec<Vec2>,
    /// Outward unit normal of edge `i` (from vertex `i` to `i + 1`).
    normals: Vec<Vec2>,
    /// The disc around the vertices' centroid holding every vertex.
    bound: Circle,
}

impl ConvexPolygon {
    /// Validates and builds a polygon from its vertices, in either orientation; a
    /// closed ring (the first vertex repeated last) is taken as its open ring.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for fewer than 3 or more than [`MAX_POLYGON_VERTICES`]
    /// vertices, a non-finite coordinate, two equal consecutive vertices, three collinear
    /// consecutive vertices, a non-convex or self-intersecting outline, or an area below
    /// [`MIN_POLYGON_AREA`].
    pub fn new(mut vertices: Vec<Vec2>) -> Result<Self> {
        // A closed ring (the last vertex repeating the first, as GeoJSON and shapely
        // write it) is its open ring.
        if vertices.len() >= 4 && (vertices[vertices.len() - 1] - vertices[0]).norm() < 1e-9 {
            vertices.pop();
        }
        let n = vertices.len();
        if n < 3 {
            return Err(Error::InvalidInput(format!(
                "a polygon needs at least 3 vertices, got {n}"
            )));
        }
        if n > MAX_POLYGON_VERTICES {
            return Err(Error::InvalidInput(format!(
                "a polygon may have at most {MAX_POLYGON_VERTICES} vertices, got {n}"
            )));
        }
        for (i, v) in vertices.iter().enumerate() {
            if !(v.x.is_finite() && v.y.is_finite()) {
                return Err(Error::InvalidInput(format!(
                    "polygon vertex {i} must be finite, got ({}, {})",
                    v.x, v.y
                )));
            }
            // Checked before any product: 1e200 squared is infinite, and the convexity
            // tests then misjudged such a vertex "collinear".
            if v.x.abs() > super::MAX_COORDINATE || v.y.abs() > super::MAX_COORDINATE {
                return Err(Error::InvalidInput(format!(
                    "polygon vertex {i} ({}, {}) is out of range: coordinates must be within ±{} m",
                    crate::error::short_number(v.x),
                    crate::error::short_number(v.y),
                    super::MAX_COORDINATE
                )));
            }
        }
        for i in 0..n {
            let (a, b) = (vertices[i], vertices[(i + 1) % n]);
            if (b - a).norm() < 1e-9 {
                return Err(Error::InvalidInput(format!(
                    "polygon vertices {i} and {} are the same point ({}, {})",
                    (i + 1) % n,
                    a.x,
                    a.y
                )));
            }
        }
        let area2: Real = (0..n)
            .map(|i| cross(vertices[i], vertices[(i + 1) % n]))
            .sum();
        let reversed = area2 < 0.0;
        if reversed {
            vertices.reverse();
        }
        // Messages name vertices by their index in the input, not the reversed list.
        let input_index = |k: usize| if reversed { n - 1 - k } else { k };
        let area = area2.abs() / 2.0;
        // Every turn must be to the left, and the turns must add up to one full turn
        // (a pentagram turns left at every vertex but winds twice).
        let mut turning = 0.0;
        for i in 0..n {
            let (a, b, c) = (vertices[i], vertices[(i + 1) % n], vertices[(i + 2) % n]);
            let (e1, e2) = (b - a, c - b);
            let z = cross(e1, e2);
            let scale = e1.norm() * e2.norm();
            if z.abs() <= 1e-12 * scale {
                return Err(Error::InvalidInput(format!(
                    "polygon vertex {} at ({}, {}) is collinear with its neighbours (remove it)",
                    input_index((i + 1) % n),
                    b.x,
                    b.y
                )));
            }
            if z < 0.0 {
                return Err(Error::InvalidInput(format!(
                    "polygon is not convex: it turns the other way at vertex {} ({}, {})",
                    input_index((i + 1) % n),
                    b.x,
                    b.y
                )));
            }
            turning += z.atan2(dot(e1, e2));
        }
        if (turning - std::f64::consts::TAU).abs() > 1e-6 {
            return Err(Error::InvalidInput(format!(
                "polygon outline crosses itself (it winds {:.0} times)",
                turning / std::f64::consts::TAU
            )));
        }
        if area < MIN_POLYGON_AREA {
            return Err(Error::InvalidInput(format!(
                "polygon is degenerate: area {area:.3e} m² is below {MIN_POLYGON_AREA:e} m²"
            )));
        }
        let normals = (0..n)
            .map(|i| {
                let e = vertices[(i + 1) % n] - vertices[i];
                let l = e.norm();
                Vec2::new(e.y / l, -e.x / l)
            })
            .collect();
        let c = vertices
            .iter()
            .fold(Vec2::default(), |s, &v| s + v)
            .scale(1.0 / n as Real);
        let r = vertices
            .iter()
            .map(|&v| (v - c).norm())
            .fold(0.0, Real::max);
        Ok(Self {
            vertices,
            normals,
            bound: Circle {
                center: c,
                radius: r,
            },
        })
    }

    /// An axis-aligned box `[x0, x1] × [y0, y1]`.
    ///
    /// # Errors
    /// As [`ConvexPolygon::new`] (e.g. an empty box).
    pub fn from_box(x0: Real, y0: Real, x1: Real, y1: Real) -> Result<Self> {
        Self::new(vec![
            Vec2::new(x0, y0),
            Vec2::new(x1, y0),
            Vec2::new(x1, y1),
            Vec2::new(x0, y1),
        ])
    }

    /// A `length × width` rectangle centred on `pose` (length along its heading).
    ///
    /// # Errors
    /// As [`ConvexPolygon::new`].
    pub fn from_pose_box(pose: Pose2, length: Real, width: Real) -> Result<Self> {
        Self::new(super::rect_corners(pose, length, width).to_vec())
    }

    /// The vertices, counter-clockwise.
    #[must_use]
    pub fn vertices(&self) -> &[Vec2] {
        &self.vertices
    }

    /// The axis-aligned box of the vertices: `(min, max)` corners.
    #[must_use]
    pub fn bounding_box(&self) -> (Vec2, Vec2) {
        self.vertices.iter().fold(
            (
                Vec2::new(Real::INFINITY, Real::INFINITY),
                Vec2::new(Real::NEG_INFINITY, Real::NEG_INFINITY),
            ),
            |(a, b), v| {
                (
                    Vec2::new(a.x.min(v.x), a.y.min(v.y)),
                    Vec2::new(b.x.max(v.x), b.y.max(v.y)),
                )
            },
        )
    }

    /// The smallest disc around the vertices' centroid holding the polygon.
    #[must_use]
    pub fn bounding_circle(&self) -> Circle {
        self.bound
    }

    /// The area, m².
    #[must_use]
    pub fn area(&self) -> Real {
        let n = self.vertices.len();
        (0..n)
            .map(|i| cross(self.vertices[i], self.vertices[(i + 1) % n]))
            .sum::<Real>()
            / 2.0
    }

    /// The polygon with every edge moved outward by `margin` (≥ 0): the convex polygon
    /// bounded by the edges' offset lines. It holds every point within `margin` of this
    /// one (the Minkowski sum with a disc, whose rounded corners it completes to points:
    /// at a corner of interior angle `α` it reaches `margin / sin(α/2)` out, a 90° box
    /// corner 1.41 × `margin`).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for a negative or non-finite margin.
    pub fn inflated(&self, margin: Real) -> Result<Self> {
        if !(margin.is_finite() && margin >= 0.0) {
            return Err(Error::InvalidInput(format!(
                "a polygon's margin must be finite and >= 0, got {margin}"
            )));
        }
        let n = self.vertices.len();
        let vertices = (0..n)
            .map(|i| {
                // Vertex i joins edge i − 1 (normal a) and edge i (normal b); the offset
                // lines meet at v + m (a + b) / (1 + a·b) (convex: a·b > −1).
                let (a, b) = (self.normals[(i + n - 1) % n], self.normals[i]);
                let k = margin / (1.0 + dot(a, b));
                self.vertices[i] + (a + b).scale(k)
            })
            .collect();
        Self::new(vertices)
    }

    /// Is `p` strictly inside?
    #[must_use]
    pub fn contains(&self, p: Vec2) -> bool {
        self.vertices
            .iter()
            .zip(&self.normals)
            .all(|(&v, &n)| dot(p - v, n) < 0.0)
    }

    /// Signed distance from `p` to the outline: positive outside, negative inside.
    #[must_use]
    pub fn signed_distance(&self, p: Vec2) -> Real {
        let n = self.vertices.len();
        let mut best = Real::INFINITY;
        for i in 0..n {
            let (a, b) = (self.vertices[i], self.vertices[(i + 1) % n]);
            best = best.min(segment_distance(p, a, b));
        }
        if self.contains(p) {
            -best
        } else {
            best
        }
    }

    /// The point of the outline nearest to `p`.
    #[must_use]
    pub fn nearest_point(&self, p: Vec2) -> Vec2 {
        let n = self.vertices.len();
        let mut best = (Real::INFINITY, p);
        for i in 0..n {
            let (a, b) = (self.vertices[i], self.vertices[(i + 1) % n]);
            let q = segment_closest(p, a, b);
            let d = (q - p).norm_squared();
            if d < best.0 {
                best = (d, q);
            }
        }
        best.1
    }

    /// Exact test: does the closed `length × width` foot rectangle on `pose` meet the
    /// polygon's interior?
    #[inline]
    #[must_use]
    pub fn foot_collides(&self, pose: Pose2, length: Real, width: Real) -> bool {
        let (s, c) = pose.theta.sin_cos();
        self.foot_collides_trig(pose, s, c, length, width)
    }

    /// [`ConvexPolygon::foot_collides`] with the heading's sine and cosine given.
    #[must_use]
    pub fn foot_collides_trig(
        &self,
        pose: Pose2,
        sin: Real,
        cos: Real,
        length: Real,
        width: Real,
    ) -> bool {
        self.penetration_trig(pose, sin, cos, length, width) > 0.0
    }

    /// How deep the foot rectangle and the polygon overlap: the smallest overlap of
    /// their projections over the separating-axis candidates (the penetration depth
    /// for two convex shapes); `≤ 0` when they do not overlap (then minus the widest gap
    /// along those axes, a lower bound of their distance).
    #[must_use]
    pub fn penetration_trig(
        &self,
        pose: Pose2,
        sin: Real,
        cos: Real,
        length: Real,
        width: Real,
    ) -> Real {
        let (hl, hw) = (length / 2.0, width / 2.0);
        let center = pose.position();
        let ax = Vec2::new(cos, sin);
        let ay = Vec2::new(-sin, cos);
        let mut depth = Real::INFINITY;
        // The rectangle's own axes.
        for (axis, h) in [(ax, hl), (ay, hw)] {
            let c = dot(center, axis);
            let (lo, hi) = self.project(axis);
            depth = depth.min((c + h).min(hi) - (c - h).max(lo));
        }
        // The polygon's edge normals: its extent along normal i ends at edge i.
        for (&v, &n) in self.vertices.iter().zip(&self.normals) {
            let hi = dot(v, n);
            let lo = self.project(n).0;
            let c = dot(center, n);
            let r = hl * dot(ax, n).abs() + hw * dot(ay, n).abs();
            depth = depth.min((c + r).min(hi) - (c - r).max(lo));
        }
        depth
    }

    fn project(&self, axis: Vec2) -> (Real, Real) {
        self.vertices
            .iter()
            .fold((Real::INFINITY, Real::NEG_INFINITY), |(lo, hi), &v| {
                let p = dot(v, axis);
                (lo.min(p), hi.max(p))
            })
    }
}

impl Serialize for ConvexPolygon {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        use serde::ser::SerializeSeq;
        let mut seq = s.serialize_seq(Some(self.vertices.len()))?;
        for v in &self.vertices {
            seq.serialize_element(&[v.x, v.y])?;
        }
        seq.end()
    }
}

impl<'de> Deserialize<'de> for ConvexPolygon {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        // Vertices as lists, so that one of the wrong length is named (serde's own
        // message for `[Real; 2]` says "trailing characters").
        let pts: Vec<Vec<Real>> = Vec::deserialize(d)?;
        let v = vertices_from_lists(&pts).map_err(|(i, n)| {
            serde::de::Error::custom(format!(
                "polygon vertex {i}: expected 2 numbers (x, y), got {n}"
            ))
        })?;
        ConvexPolygon::new(v).map_err(|e| serde::de::Error::custom(e.detail()))
    }
}

/// Vertices given as lists of numbers (JSON's `[[x, y], ...]`); `Err((i, n))`: vertex
/// `i` has `n` numbers, not 2.
pub(crate) fn vertices_from_lists(
    pts: &[Vec<Real>],
) -> std::result::Result<Vec<Vec2>, (usize, usize)> {
    pts.iter()
        .enumerate()
        .map(|(i, p)| match p[..] {
            [x, y] => Ok(Vec2::new(x, y)),
            _ => Err((i, p.len())),
        })
        .collect()
}

#[inline]
fn cross(a: Vec2, b: Vec2) -> Real {
    a.x * b.y - a.y * b.x
}

#[inline]
fn dot(a: Vec2, b: Vec2) -> Real {
    a.x * b.x + a.y * b.y
}

/// The point of the segment `a`–`b` nearest to `p` (`a` for a zero-length segment).
pub(crate) fn segment_closest(p: Vec2, a: Vec2, b: Vec2) -> Vec2 {
    let ab = b - a;
    let l2 = ab.norm_squared();
    if l2 < 1e-18 {
        return a;
    }
    let t = (dot(p - a, ab) / l2).clamp(0.0, 1.0);
    a + ab.scale(t)
}

/// Distance from `p` to the segment `a`–`b`.
pub(crate) fn segment_distance(p: Vec2, a: Vec2, b: Vec2) -> Real {
    (segment_closest(p, a, b) - p).norm()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An inflated polygon holds every point within the margin of the original, and no
    /// point of it is farther out than its corners' `margin / sin(α/2)`; its edges lie
    /// exactly `margin` out.
    #[test]
    fn inflation_holds_the_margin_band() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(5);
        let shapes = [
            ConvexPolygon::from_box(-0.5, -0.02, 0.5, 0.02).unwrap(),
            ConvexPolygon::new(vec![
                Vec2::new(0.0, 0.0),
                Vec2::new(0.4, 0.05),
                Vec2::new(0.1, 0.3),
            ])
            .unwrap(),
            ConvexPolygon::new(
                (0..7)
                    .map(|k| {
                        let a = Real::from(k) * std::f64::consts::TAU / 7.0;
                        Vec2::new(0.2 * a.cos(), 0.1 * a.sin())
                    })
                    .collect(),
            )
            .unwrap(),
        ];
        for poly in &shapes {
            for m in [0.0, 0.01, 0.05, 0.2] {
                let big = poly.inflated(m).unwrap();
                assert_eq!(big.vertices().len(), poly.vertices().len());
                for (&v, &w) in poly.vertices().iter().zip(big.vertices()) {
                    assert!((v - w).norm() >= m - 1e-12);
                }
                for _ in 0..2000 {
                    let p = Vec2::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
                    let d = poly.signed_distance(p);
                    if d < m - 1e-9 {
                        assert!(big.contains(p), "{p:?} at {d} within {m} is outside");
                    }
                    if big.contains(p) {
                        // Every corner here is wider than 0.2 rad.
                        assert!(d <= m / 0.1f64.sin() + 1e-9, "{p:?} at {d}");
                    }
                }
            }
        }
        assert!(shapes[0].inflated(-0.1).is_err());
        assert!(shapes[0].inflated(Real::NAN).is_err());
    }
    use proptest::prelude::*;

    fn square() -> ConvexPolygon {
        ConvexPolygon::from_box(0.0, 0.0, 1.0, 1.0).unwrap()
    }

    #[test]
    fn orientation_is_normalised_and_measures_hold() {
        let cw = ConvexPolygon::new(vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(0.0, 1.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(1.0, 0.0),
        ])
        .unwrap();
        assert!((cw.area() - 1.0).abs() < 1e-12);
        assert!(cw.contains(Vec2::new(0.5, 0.5)));
        assert!(
            !cw.contains(Vec2::new(1.0, 0.5)),
            "the outline is not inside"
        );
        let s = square();
        assert!((s.signed_distance(Vec2::new(0.5, 0.5)) + 0.5).abs() < 1e-12);
        assert!((s.signed_distance(Vec2::new(2.0, 0.5)) - 1.0).abs() < 1e-12);
        assert_eq!(s.nearest_point(Vec2::new(2.0, 2.0)), Vec2::new(1.0, 1.0));
        let b = s.bounding_circle();
        assert!((b.radius - 0.5f64.hypot(0.5)).abs() < 1e-12);
    }

    #[test]
    fn bad_polygons_are_named() {
        let p = |v: &[(Real, Real)]| {
            ConvexPolygon::new(v.iter().map(|&(x, y)| Vec2::new(x, y)).collect())
                .unwrap_err()
                .to_string()
        };
        assert!(p(&[(0.0, 0.0), (1.0, 0.0)]).contains("at least 3"));
        assert!(p(&[(0.0, 0.0), (1.0, 0.0), (Real::NAN, 1.0)]).contains("vertex 2 must be finite"));
        assert!(p(&[(0.0, 0.0), (1.0, 0.0), (1.0, 0.0), (0.0, 1.0)]).contains("same point"));
        // A closed ring is the open one; a triangle "closed" into three points is not.
        let tri = |v: &[(Real, Real)]| v.iter().map(|&(x, y)| Vec2::new(x, y)).collect();
        assert_eq!(
            ConvexPolygon::new(tri(&[(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (0.0, 0.0)])).unwrap(),
            ConvexPolygon::new(tri(&[(0.0, 0.0), (1.0, 0.0), (0.0, 1.0)])).unwrap()
        );
        assert!(p(&[(0.0, 0.0), (1.0, 0.0), (0.0, 0.0)]).contains("same point"));
        assert!(p(&[(0.0, 0.0), (0.5, 0.0), (1.0, 0.0), (0.0, 1.0)]).contains("collinear"));
        assert!(p(&[(0.0, 0.0), (2.0, 0.0), (1.0, 0.3), (1.0, 2.0)]).contains("not convex"));
        assert!(p(&[(0.0, 0.0), (1.0, 1.0), (1.0, 0.0), (0.0, 1.0)]).contains("convex"));
        assert!(p(&[(0.0, 0.0), (1.0, 0.0), (0.0, 1e-7)]).contains("degenerate"));
        // A pentagram turns left at every vertex but winds twice.
        let star: Vec<(Real, Real)> = (0..5)
            .map(|k| {
                let a = std::f64::consts::TAU * f64::from(2 * k) / 5.0;
                (a.cos(), a.sin())
            })
            .collect();
        assert!(p(&star).contains("crosses itself"));
        let json: std::result::Result<ConvexPolygon, _> =
            serde_json::from_str("[[0,0],[1,0],[0.5,-0.2],[0.5,1]]");
        assert!(json.unwrap_err().to_string().contains("not convex"));
        let json: std::result::Result<ConvexPolygon, _> =
            serde_json::from_str("[[0,0],[1,0,0],[0,1]]");
        let e = json.unwrap_err().to_string();
        assert!(
            e.contains("polygon vertex 1: expected 2 numbers (x, y), got 3"),
            "{e}"
        );
    }

    #[test]
    fn serde_round_trip() {
        let s = square();
        let j = serde_json::to_string(&s).unwrap();
        assert_eq!(j, "[[0.0,0.0],[1.0,0.0],[1.0,1.0],[0.0,1.0]]");
        let back: ConvexPolygon = serde_json::from_str(&j).unwrap();
        assert_eq!(back, s);
    }

    #[test]
    fn foot_cases() {
        let s = square();
        let (l, w) = (0.14, 0.08);
        // Fully inside, cutting an edge, cutting only a corner, touching, far.
        assert!(s.foot_collides(Pose2::new(0.5, 0.5, 0.3), l, w));
        assert!(s.foot_collides(Pose2::new(-0.06, 0.5, 0.0), l, w));
        assert!(s.foot_collides(Pose2::new(-0.04, -0.04, std::f64::consts::FRAC_PI_4), l, w));
        assert!(!s.foot_collides(Pose2::new(-0.05, -0.05, std::f64::consts::FRAC_PI_4), l, w));
        assert!(
            !s.foot_collides(Pose2::new(-0.07, 0.5, 0.0), l, w),
            "touching"
        );
        assert!(!s.foot_collides(Pose2::new(-0.2, 0.5, 0.0), l, w));
        // A corner of the polygon poking into the middle of the foot's long side, which
        // no polygon vertex-in-rectangle or corner-in-polygon test alone would settle.
        let tri = ConvexPolygon::new(vec![
            Vec2::new(0.0, 0.03),
            Vec2::new(-0.3, 0.5),
            Vec2::new(0.3, 0.5),
        ])
        .unwrap();
        assert!(tri.foot_collides(Pose2::new(0.0, 0.0, 0.0), l, w));
        assert!(!tri.foot_collides(Pose2::new(0.0, -0.02, 0.0), l, w));
    }

    /// Sampled reference: points of the foot rectangle strictly inside the polygon, or a
    /// vertex of the polygon strictly inside the rectangle (a sharp tip poking in can
    /// pass between the grid's points however deep it reaches).
    fn sampled_overlap(p: &ConvexPolygon, pose: Pose2, l: Real, w: Real, n: usize) -> bool {
        let tip_inside = p.vertices().iter().any(|v| {
            let q = pose.inverse_transform_point(*v);
            q.x.abs() < l / 2.0 && q.y.abs() < w / 2.0
        });
        tip_inside
            || (0..=n).any(|i| {
                (0..=n).any(|j| {
                    let u = -l / 2.0 + l * i as Real / n as Real;
                    let v = -w / 2.0 + w * j as Real / n as Real;
                    p.contains(pose.transform_point(Vec2::new(u, v)))
                })
            })
    }

    /// A sliver triangle whose sharp tip reaches 6 mm into the foot between the points of
    /// an 80 × 80 grid (a case proptest found): the SAT sees it, and so does the
    /// reference, through the tip.
    #[test]
    fn a_sharp_tip_in_the_foot_is_a_collision() {
        let p = ConvexPolygon::new(vec![
            Vec2::new(0.260_785_457_167_704_4, 0.170_507_634_869_986_93),
            Vec2::new(0.255_930_294_801_857_36, 0.174_880_640_999_479_48),
            Vec2::new(-0.355_410_321_318_830_4, -0.153_729_329_756_156_44),
        ])
        .unwrap();
        let pose = Pose2::new(
            -0.317_062_744_912_384_84,
            -0.180_835_746_689_744_84,
            0.087_081_681_132_078_88,
        );
        assert!(p.foot_collides(pose, 0.14, 0.08));
        assert!(sampled_overlap(&p, pose, 0.14, 0.08, 80));
    }

    fn polygon_strategy() -> impl Strategy<Value = ConvexPolygon> {
        // A convex polygon: sorted angles on an ellipse, rotated and moved.
        (
            prop::collection::vec(0.0..std::f64::consts::TAU, 3..9),
            0.02f64..0.4,
            0.02f64..0.4,
            -3.2f64..3.2,
            -0.3f64..0.3,
            -0.3f64..0.3,
        )
            .prop_filter_map("degenerate", |(mut a, rx, ry, rot, cx, cy)| {
                a.sort_by(f64::total_cmp);
                let (s, c) = rot.sin_cos();
                let v = a
                    .iter()
                    .map(|t| {
                        let (x, y) = (rx * t.cos(), ry * t.sin());
                        Vec2::new(cx + c * x - s * y, cy + s * x + c * y)
                    })
                    .collect();
                ConvexPolygon::new(v).ok()
            })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(400))]
        /// SAT agrees with a dense sampling of the rectangle: a sampled overlap point
        /// means a collision, and a collision deeper than the sampling step shows in the
        /// samples.
        #[test]
        fn sat_matches_sampling(
            p in polygon_strategy(),
            x in -0.5f64..0.5, y in -0.5f64..0.5, th in -3.2f64..3.2,
        ) {
            let (l, w) = (0.14, 0.08);
            let pose = Pose2::new(x, y, th);
            let (s, c) = th.sin_cos();
            let hit = p.foot_collides(pose, l, w);
            let n = 80;
            let sampled = sampled_overlap(&p, pose, l, w, n);
            if sampled {
                prop_assert!(hit, "a sample point is inside but SAT says clear");
            }
            let depth = p.penetration_trig(pose, s, c, l, w);
            if depth > 2.0 * l / n as Real {
                prop_assert!(sampled, "SAT depth {depth} but no sample inside");
            }
            prop_assert_eq!(hit, depth > 0.0);
            // The bounding circle is a sound quick reject.
            let b = p.bounding_circle();
            let grown = Circle::new(b.center.x, b.center.y, b.radius + 1e-9);
            if hit {
                prop_assert!(crate::geom::rect_circle_intersect(pose, l, w, &grown));
            }
        }
    }
}
