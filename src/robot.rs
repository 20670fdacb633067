//! Robot parameters: foot size, feet spacing, the feasible step set of Eq. (1), goal
//! tolerances. `Default` is the paper's Sigmaban (Sec. V-A-1).
//!
//! # Example
//! ```
//! use footstepnet::robot::RobotConfig;
//! let robot: RobotConfig = toml::from_str("foot_length = 0.16\nmax_forward = 0.1").unwrap();
//! assert_eq!(robot.foot_width, 0.08); // unspecified fields keep Sigmaban's values
//! robot.validate().unwrap();
//! ```

use crate::error::{check_positive, Error, Result};
use crate::geom::Real;
pub use crate::stepset::{StepGeometry, StepSet};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A biped's geometry and step limits. Distances in metres, angles in degrees.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RobotConfig {
    /// Foot length (along the foot's x axis), m. Sigmaban: 0.14.
    pub foot_length: Real,
    /// Foot width, m. Sigmaban: 0.08.
    pub foot_width: Real,
    /// Lateral distance between the feet centres in the neutral stance, m. Sigmaban: 0.15.
    pub feet_spacing: Real,
    /// Largest forward displacement Δx_max (Eq. 1), m. Sigmaban: 0.08.
    pub max_forward: Real,
    /// Largest backward displacement, m (the ellipsoid is asymmetric in x). Sigmaban: 0.03.
    pub max_backward: Real,
    /// Largest lateral displacement Δy_max, either side, m. Sigmaban: 0.04.
    pub max_lateral: Real,
    /// Largest rotation Δθ_max, either side, degrees. Sigmaban: 20.
    pub max_rotation_deg: Real,
    /// Target reached when the foot is closer than this, m. Paper: 0.05.
    pub distance_tolerance: Real,
    /// ...and its heading is within this, degrees. Paper: 5.
    pub angle_tolerance_deg: Real,
    /// The feasible step set (`[step_set]` table; default: the paper's ellipsoid of the
    /// `max_*` fields). See [`crate::stepset`].
    #[serde(skip_serializing_if = "StepSet::is_default")]
    pub step_set: StepSet,
    /// A footstep is infeasible when its rectangle overlaps the support foot's grown by
    /// this much on every side, m. Default 0 (overlap only).
    #[serde(skip_serializing_if = "is_zero")]
    pub feet_clearance: Real,
}

#[allow(clippy::trivially_copy_pass_by_ref)] // serde's skip_serializing_if signature
fn is_zero(v: &Real) -> bool {
    *v == 0.0
}

impl Default for RobotConfig {
    fn default() -> Self {
        Self {
            foot_length: 0.14,
            foot_width: 0.08,
            feet_spacing: 0.15,
            max_forward: 0.08,
            max_backward: 0.03,
            max_lateral: 0.04,
            max_rotation_deg: 20.0,
            distance_tolerance: 0.05,
            angle_tolerance_deg: 5.0,
            step_set: StepSet::Ellipsoid {},
            feet_clearance: 0.0,
        }
    }
}

impl RobotConfig {
    /// Checks every field, naming the first bad one.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] for a non-finite, zero or negative size or limit, or a
    /// rotation limit of 180° or more.
    pub fn validate(&self) -> Result<()> {
        for (name, v) in [
            ("foot_length", self.foot_length),
            ("foot_width", self.foot_width),
            ("feet_spacing", self.feet_spacing),
            ("max_forward", self.max_forward),
            ("max_backward", self.max_backward),
            ("max_lateral", self.max_lateral),
            ("max_rotation_deg", self.max_rotation_deg),
            ("distance_tolerance", self.distance_tolerance),
            ("angle_tolerance_deg", self.angle_tolerance_deg),
        ] {
            check_positive(&format!("robot.{name}"), v)?;
        }
        if self.max_rotation_deg >= 180.0 {
            return Err(Error::config(
                "robot.max_rotation_deg",
                format!("must be < 180, got {}", self.max_rotation_deg),
            ));
        }
        if self.angle_tolerance_deg >= 180.0 {
            return Err(Error::config(
                "robot.angle_tolerance_deg",
                format!("must be < 180, got {}", self.angle_tolerance_deg),
            ));
        }
        crate::error::check_non_negative("robot.feet_clearance", self.feet_clearance)?;
        let geometry = StepGeometry::try_new(self)?;
        // Lateral steps are measured from the neutral stance, `feet_spacing` apart: an
        // inward limit past it puts the swing foot's centre beyond the support foot's,
        // legs crossed, which no biped's walk does.
        let inward = -geometry.bounds().0[1];
        if inward > self.feet_spacing {
            let field = match &self.step_set {
                StepSet::Ellipsoid {} => "robot.max_lateral",
                StepSet::AsymmetricEllipsoid { .. } => "robot.step_set.max_inward",
                StepSet::Polytope { .. } => "robot.step_set.halfspaces",
            };
            return Err(Error::config(
                field,
                format!(
                    "allows an inward step of {inward} m, more than feet_spacing {} m: the swing foot would cross over the support foot (crossed legs)",
                    self.feet_spacing
                ),
            ));
        }
        if geometry.self_collides([0.0; 3]) {
            return Err(Error::config(
                "robot.feet_spacing",
                format!(
                    "{} m puts the feet on each other in the neutral stance (foot_width {} + feet_clearance {})",
                    self.feet_spacing, self.foot_width, self.feet_clearance
                ),
            ));
        }
        Ok(())
    }

    /// Reads and validates a TOML robot file.
    ///
    /// # Errors
    /// [`Error::Io`] if unreadable, [`Error::Format`] if malformed or with unknown keys,
    /// [`Error::InvalidConfig`] if a value is out of range.
    pub fn from_toml_file(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let robot: RobotConfig = toml::from_str(&text).map_err(|e| Error::Format {
            path: path.to_owned(),
            reason: e.to_string(),
        })?;
        robot.validate()?;
        Ok(robot)
    }

    /// Δθ_max in radians.
    #[must_use]
    pub fn max_rotation(&self) -> Real {
        self.max_rotation_deg.to_radians()
    }

    /// The goal angle tolerance in radians.
    #[must_use]
    pub fn angle_tolerance(&self) -> Real {
        self.angle_tolerance_deg.to_radians()
    }

    /// The symmetric action box `(low, high)`: `±(max_forward, max_lateral, max_rotation)`
    /// for the paper's ellipsoid, the symmetric bounding box of the step set otherwise
    /// ([`StepGeometry::scale`]): the actor's action scale. Symmetric on purpose (0 = "do
    /// not move"); backward steps are bounded by the set.
    #[must_use]
    pub fn action_box(&self) -> ([Real; 3], [Real; 3]) {
        let h = if self.step_set.is_default() {
            [self.max_forward, self.max_lateral, self.max_rotation()]
        } else {
            StepGeometry::new(self).scale()
        };
        ([-h[0], -h[1], -h[2]], h)
    }

    /// The compiled step set ([`StepGeometry`]); build it once and reuse it.
    #[must_use]
    pub fn step_geometry(&self) -> StepGeometry {
        StepGeometry::new(self)
    }

    /// The ellipsoid norm of Eq. (1) of a displacement (≤ 1 means feasible), with the
    /// forward or backward x limit by the sign of `dx`.
    #[inline]
    #[must_use]
    pub fn ellipsoid_norm(&self, d: [Real; 3]) -> Real {
        let fx = if d[0] >= 0.0 {
            self.max_forward
        } else {
            self.max_backward
        };
        let u = [
            d[0] / fx,
            d[1] / self.max_lateral,
            d[2] / self.max_rotation(),
        ];
        (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt()
    }

    /// Is the displacement inside the feasible set (Eq. 1), with a relative slack `tol`?
    #[must_use]
    pub fn is_feasible(&self, d: [Real; 3], tol: Real) -> bool {
        d.iter().all(|v| v.is_finite()) && self.ellipsoid_norm(d) <= 1.0 + tol
    }

    /// The reference environment's step clip: clip to the action box, then into the
    /// ellipsoid (divide by the limits, divide by the norm if it exceeds 1, multiply back).
    /// The result is always feasible, and feasible steps are returned unchanged.
    #[inline]
    #[must_use]
    pub fn clip_step(&self, d: [Real; 3]) -> [Real; 3] {
        let rot = self.max_rotation();
        let mut c = [
            d[0].clamp(-self.max_forward, self.max_forward),
            d[1].clamp(-self.max_lateral, self.max_lateral),
            d[2].clamp(-rot, rot),
        ];
        let fx = if c[0] >= 0.0 {
            self.max_forward
        } else {
            self.max_backward
        };
        let u = [c[0] / fx, c[1] / self.max_lateral, c[2] / rot];
        let n = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt();
        if n > 1.0 {
            c = [u[0] / n * fx, u[1] / n * self.max_lateral, u[2] / n * rot];
        }
        c
    }
}

/// The robot's feasible step set in the actor's scaled action units (the action box mapped
/// to `[-1, 1]³`), for [`crate::rl::td3::Td3Config::feasible_actions`] and for models
/// trained with it: the projection the environment applies (its clip) and its backward
/// pass.
///
/// * The paper's ellipsoid: the radial projection of the reference's clip (actions of the
///   box are inside the clamp), gradients in closed form, penalty `w·max(0, ‖u‖_E − 1)²`.
/// * Other sets ([`StepSet`]): the exact Euclidean projection
///   ([`StepGeometry::project_scaled`]); its Jacobian and the penalty's gradient
///   `w·max(0, gauge(u) − 1)²` by central differences (h = 1e-6 in f64), which is exact
///   to O(h²) away from the set's edges and kinks.
#[derive(Debug, Clone, PartialEq)]
pub struct FeasibleSet {
    /// Semi-axes in scaled units: x forward, x backward, y, θ (the paper's ellipsoid).
    semi_axes: [f32; 4],
    /// The step set, for sets other than the paper's ellipsoid.
    exact: Option<Box<StepGeometry>>,
}

impl FeasibleSet {
    /// The step set of `robot` in units of its action box.
    #[must_use]
    pub fn of_robot(robot: &RobotConfig) -> Self {
        let (_, hi) = robot.action_box();
        let geometry = StepGeometry::new(robot);
        Self {
            semi_axes: [
                (robot.max_forward / hi[0]) as f32,
                (robot.max_backward / hi[0]) as f32,
                (robot.max_lateral / hi[1]) as f32,
                (robot.max_rotation() / hi[2]) as f32,
            ],
            exact: (!geometry.is_reference()).then(|| Box::new(geometry)),
        }
    }

    /// Per-axis semi-axes for an action (x by the sign of `u[0]`, as the environment).
    #[inline]
    fn axes(&self, u: &[f32]) -> [f32; 3] {
        let ax = if u[0] >= 0.0 {
            self.semi_axes[0]
        } else {
            self.semi_axes[1]
        };
        [ax, self.semi_axes[2], self.semi_axes[3]]
    }

    /// The gauge of a scaled action (≤ 1: feasible); the ellipsoid norm for the paper's set.
    #[inline]
    #[must_use]
    pub fn norm(&self, u: &[f32]) -> f32 {
        if let Some(g) = &self.exact {
            let s = g.scale();
            return g.gauge(std::array::from_fn(|k| f64::from(u[k]) * s[k])) as f32;
        }
        let ax = self.axes(u);
        ((u[0] / ax[0]).powi(2) + (u[1] / ax[1]).powi(2) + (u[2] / ax[2]).powi(2)).sqrt()
    }

    /// Projects a scaled action onto the set as the environment does (unchanged inside).
    #[inline]
    pub fn project(&self, u: &mut [f32]) {
        if let Some(g) = &self.exact {
            let p = g.project_scaled(std::array::from_fn(|k| f64::from(u[k])));
            for k in 0..3 {
                u[k] = p[k] as f32;
            }
            return;
        }
        let e = self.norm(u);
        if e > 1.0 {
            for v in u.iter_mut() {
                *v /= e;
            }
        }
    }

    /// The gradient of `L(project(u))` with respect to `u` given `g = ∂L/∂project(u)`,
    /// plus the penalty `w · max(0, norm(u) − 1)²`'s gradient; returns the penalty.
    #[inline]
    pub(crate) fn backward(&self, u: &[f32], g: &mut [f32], w: f32) -> f32 {
        if let Some(geo) = &self.exact {
            return Self::backward_exact(geo, u, g, w);
        }
        let e = self.norm(u);
        if e <= 1.0 {
            return 0.0;
        }
        let ax = self.axes(u);
        // ∂e/∂u_k = u_k / (a_k² e); ∂(u/e)/∂u = I/e − u (∂e/∂u)ᵀ / e².
        let de: [f32; 3] = std::array::from_fn(|k| u[k] / (ax[k] * ax[k] * e));
        let ug: f32 = (0..3).map(|k| u[k] * g[k]).sum();
        for k in 0..3 {
            g[k] = g[k] / e - de[k] * ug / (e * e) + 2.0 * w * (e - 1.0) * de[k];
        }
        w * (e - 1.0) * (e - 1.0)
    }

    /// [`FeasibleSet::backward`] for an exact projection: central differences.
    fn backward_exact(geo: &StepGeometry, u: &[f32], g: &mut [f32], w: f32) -> f32 {
        const H: f64 = 1e-6;
        let s = geo.scale();
        let x: [f64; 3] = std::array::from_fn(|k| f64::from(u[k]));
        let gauge = |v: [f64; 3]| geo.gauge(std::array::from_fn(|k| v[k] * s[k]));
        let e = gauge(x);
        if e <= 1.0 {
            return 0.0;
        }
        let gin: [f64; 3] = std::array::from_fn(|k| f64::from(g[k]));
        let mut out = [0.0f64; 3];
        for (j, o) in out.iter_mut().enumerate() {
            let (mut a, mut b) = (x, x);
            a[j] += H;
            b[j] -= H;
            let (pa, pb) = (geo.project_scaled(a), geo.project_scaled(b));
            let dp: f64 = (0..3).map(|k| gin[k] * (pa[k] - pb[k])).sum::<f64>() / (2.0 * H);
            let de = (gauge(a) - gauge(b)) / (2.0 * H);
            *o = dp + 2.0 * f64::from(w) * (e - 1.0) * de;
        }
        for k in 0..3 {
            g[k] = out[k] as f32;
        }
        (f64::from(w) * (e - 1.0) * (e - 1.0)) as f32
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_sigmaban_and_valid() {
        let r = RobotConfig::default();
        r.validate().unwrap();
        assert!((r.max_rotation() - 20f64.to_radians()).abs() < 1e-15);
    }

    #[test]
    fn validate_names_the_field() {
        let r = RobotConfig {
            max_lateral: f64::NAN,
            ..RobotConfig::default()
        };
        let e = r.validate().unwrap_err().to_string();
        assert!(e.contains("robot.max_lateral"), "{e}");
        let r = RobotConfig {
            foot_width: 0.0,
            ..RobotConfig::default()
        };
        assert!(r.validate().unwrap_err().to_string().contains("foot_width"));
        let r = RobotConfig {
            max_rotation_deg: 200.0,
            ..RobotConfig::default()
        };
        assert!(r.validate().is_err());
    }

    #[test]
    fn backward_clip_uses_backward_limit() {
        let r = RobotConfig::default();
        let c = r.clip_step([-0.08, 0.0, 0.0]);
        assert!((c[0] + 0.03).abs() < 1e-12, "{c:?}");
    }

    /// An inward limit past the feet's spacing crosses the legs: refused, naming the
    /// field of each kind of step set.
    #[test]
    fn crossed_legs_are_refused() {
        let mut r = RobotConfig {
            max_lateral: 0.2,
            ..RobotConfig::default()
        };
        let e = r.validate().unwrap_err().to_string();
        assert!(
            e.contains("robot.max_lateral") && e.contains("crossed legs"),
            "{e}"
        );
        r.max_lateral = 0.04;
        r.validate().unwrap();
        r.step_set = StepSet::AsymmetricEllipsoid {
            max_inward: 0.16,
            max_toe_in_deg: 10.0,
        };
        let e = r.validate().unwrap_err().to_string();
        assert!(e.contains("max_inward") && e.contains("0.16"), "{e}");
        r.step_set = StepSet::AsymmetricEllipsoid {
            max_inward: 0.14,
            max_toe_in_deg: 10.0,
        };
        r.validate().unwrap();
    }

    #[test]
    fn unknown_toml_key_rejected() {
        assert!(toml::from_str::<RobotConfig>("foot_lenght = 0.1").is_err());
        // Every step set type refuses keys it does not have, the default one too.
        let e = toml::from_str::<RobotConfig>("[step_set]\ntype = \"ellipsoid\"\nmax_inward = 0.1")
            .unwrap_err()
            .to_string();
        assert!(e.contains("max_inward"), "{e}");
        let r: RobotConfig = toml::from_str("[step_set]\ntype = \"ellipsoid\"").unwrap();
        assert!(r.step_set.is_default());
        let j: RobotConfig =
            serde_json::from_str(&serde_json::to_string(&RobotConfig::default()).unwrap()).unwrap();
        assert_eq!(j, RobotConfig::default());
    }

    /// The `[step_set]` table: each type parses, unknown types and keys are errors, bad
    /// values name their field, and Sigmaban's file without it serialises as before.
    #[test]
    fn step_set_tables_parse_and_validate() {
        let r: RobotConfig = toml::from_str(
            "[step_set]\ntype = \"asymmetric_ellipsoid\"\nmax_inward = 0.02\nmax_toe_in_deg = 10",
        )
        .unwrap();
        r.validate().unwrap();
        assert!(matches!(r.step_set, StepSet::AsymmetricEllipsoid { .. }));
        let r: RobotConfig = toml::from_str(
            "[step_set]\ntype = \"polytope\"\nhalfspaces = [[1, 0, 0, 0.08], [-1, 0, 0, 0.03], [0, 1, 0, 0.04], [0, -1, 0, 0.04], [0, 0, 1, 0.3], [0, 0, -1, 0.3]]",
        )
        .unwrap();
        r.validate().unwrap();
        assert_eq!(r.action_box().1, [0.08, 0.04, 0.3]);
        for bad in [
            "[step_set]\ntype = \"sphere\"",
            "[step_set]\ntype = \"asymmetric_ellipsoid\"\nmax_inward = 0.02\nmax_toe_in_deg = 10\nmax_outward = 0.1",
            "[step_set]\ntype = \"asymmetric_ellipsoid\"\nmax_inward = 0.02",
        ] {
            assert!(toml::from_str::<RobotConfig>(bad).is_err(), "{bad}");
        }
        let r: RobotConfig = toml::from_str(
            "[step_set]\ntype = \"asymmetric_ellipsoid\"\nmax_inward = -0.02\nmax_toe_in_deg = 10",
        )
        .unwrap();
        assert!(r.validate().unwrap_err().to_string().contains("max_inward"));
        // Feet that overlap in the neutral stance.
        let r = RobotConfig {
            feet_spacing: 0.07,
            ..RobotConfig::default()
        };
        assert!(r
            .validate()
            .unwrap_err()
            .to_string()
            .contains("feet_spacing"));
        let json = serde_json::to_string(&RobotConfig::default()).unwrap();
        assert!(
            !json.contains("step_set") && !json.contains("feet_clearance"),
            "{json}"
        );
    }
}
