//! Observation encoding (the state of Sec. IV-1, in the reference code's order).
//!
//! | index | meaning |
//! |---|---|
//! | 0, 1 | target position in the support-foot frame (x, σ·y) |
//! | 2, 3 | cos, σ·sin of the target heading in that frame |
//! | 4 | 1 if the support foot is the target foot, else 0 |
//! | 5, 6 | obstacle centre in the support-foot frame (x, σ·y), 0 without obstacle |
//! | 7 | obstacle radius, 0 without obstacle |
//!
//! σ = +1 for a right support foot and −1 for a left one: the policy always sees the
//! problem as if it stood on its right foot (mirror symmetry).
//!
//! A model may see several obstacles (the *view* `k`, [`MAX_VIEW`] at most): its
//! observation is the paper's 8 floats, whose obstacle is then the nearest one, followed
//! by the `k − 1` next nearest (distance from the support foot's centre to the circle's
//! edge), 3 floats each — centre `(x, σ·y)` in the support-foot frame and radius —, all
//! zero where the scene holds fewer obstacles ([`obs_layout`], [`encode_view`]). The
//! paper's model is `k = 1`: exactly the 8 floats above.

use crate::geom::{Circle, Foot, Pose2, Real};

/// Observation length.
pub const OBS_DIM: usize = 8;
/// Action length: `(dx, dy, dθ)`.
pub const ACTION_DIM: usize = 3;

/// An observation (f32: what the networks read).
pub type Obs = [f32; OBS_DIM];

/// Names of the observation entries, in order (stored in model metadata).
pub const OBS_LAYOUT: [&str; OBS_DIM] = [
    "target_x",
    "target_y_mirrored",
    "target_cos_theta",
    "target_sin_theta_mirrored",
    "support_is_target_foot",
    "obstacle_x",
    "obstacle_y_mirrored",
    "obstacle_radius",
];

/// The most obstacles a model's observation may show.
pub const MAX_VIEW: usize = 4;
/// The longest observation ([`obs_dim`] of [`MAX_VIEW`]).
pub const MAX_OBS_DIM: usize = OBS_DIM + 3 * (MAX_VIEW - 1);

/// Observation length of a model that sees `view` obstacles (`view ≥ 1`).
#[must_use]
pub const fn obs_dim(view: usize) -> usize {
    OBS_DIM + 3 * (view - 1)
}

/// Names of the observation entries of a model that sees `view` obstacles: [`OBS_LAYOUT`]
/// followed by `obstacle{i}_x`, `obstacle{i}_y_mirrored`, `obstacle{i}_radius` for
/// `i = 2..=view` (stored in model metadata; loading a model reads its view from it).
#[must_use]
pub fn obs_layout(view: usize) -> Vec<String> {
    let mut v: Vec<String> = OBS_LAYOUT.iter().map(|s| (*s).to_string()).collect();
    for i in 2..=view {
        for f in ["x", "y_mirrored", "radius"] {
            v.push(format!("obstacle{i}_{f}"));
        }
    }
    v
}

/// The view (obstacles seen) a layout describes, if it is one of [`obs_layout`]'s.
#[must_use]
pub fn view_of_layout(layout: &[String]) -> Option<usize> {
    (1..=MAX_VIEW).find(|&k| {
        let l = obs_layout(k);
        l.len() == layout.len() && l.iter().zip(layout).all(|(a, b)| a == b)
    })
}

/// An observation of a model's width ([`obs_dim`] of its view): the paper's 8 floats and,
/// for a wider view, the further obstacles. Reads as a slice.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WideObs {
    data: [f32; MAX_OBS_DIM],
    len: usize,
}

impl WideObs {
    /// The paper's observation, with `view − 1` further obstacles all zero.
    #[inline]
    #[must_use]
    pub fn new(base: &Obs, view: usize) -> Self {
        let mut data = [0.0f32; MAX_OBS_DIM];
        data[..OBS_DIM].copy_from_slice(base);
        Self {
            data,
            len: obs_dim(view.clamp(1, MAX_VIEW)),
        }
    }

    /// The paper's 8 floats.
    #[inline]
    #[must_use]
    pub fn base(&self) -> &Obs {
        let b: &[f32; OBS_DIM] = self.data[..OBS_DIM]
            .try_into()
            .unwrap_or_else(|_| unreachable!("MAX_OBS_DIM >= OBS_DIM"));
        b
    }

    /// The paper's 8 floats, mutable.
    #[inline]
    pub fn base_mut(&mut self) -> &mut Obs {
        let b: &mut [f32; OBS_DIM] = (&mut self.data[..OBS_DIM])
            .try_into()
            .unwrap_or_else(|_| unreachable!("MAX_OBS_DIM >= OBS_DIM"));
        b
    }

    /// Sets further obstacle `i` (0: the second nearest) from the support foot at
    /// `support` (heading sine and cosine `(sin, cos)`, mirror `sigma`).
    #[inline]
    fn set_extra(
        &mut self,
        i: usize,
        support: Pose2,
        sin: Real,
        cos: Real,
        sigma: Real,
        o: &Circle,
    ) {
        let j = OBS_DIM + 3 * i;
        if j + 3 > self.len {
            return;
        }
        let ddx = o.center.x - support.x;
        let ddy = o.center.y - support.y;
        self.data[j] = (cos * ddx + sin * ddy) as f32;
        self.data[j + 1] = (sigma * (-sin * ddx + cos * ddy)) as f32;
        self.data[j + 2] = o.radius as f32;
    }
}

impl std::ops::Deref for WideObs {
    type Target = [f32];
    #[inline]
    fn deref(&self) -> &[f32] {
        &self.data[..self.len]
    }
}

/// Edge distance from a point to a circle (negative inside): the order of "nearest".
#[inline]
#[must_use]
pub fn edge_distance(p: crate::geom::Vec2, c: &Circle) -> Real {
    (c.center - p).norm() - c.radius
}

/// The `view` obstacles nearest to `support` (by [`edge_distance`], ties in input order),
/// nearest first, written into `out`; returns how many (at most `view` and
/// [`MAX_VIEW`]).
pub fn nearest_k(
    support: Pose2,
    obstacles: impl IntoIterator<Item = Circle>,
    view: usize,
    out: &mut [Circle; MAX_VIEW],
) -> usize {
    let k = view.clamp(1, MAX_VIEW);
    let p = support.position();
    let mut d = [Real::INFINITY; MAX_VIEW];
    let mut n = 0;
    for c in obstacles {
        let dc = edge_distance(p, &c);
        if n == k && dc >= d[k - 1] {
            continue;
        }
        // Insertion after every equal or nearer one (stable: ties keep input order).
        let mut i = n.min(k - 1);
        while i > 0 && d[i - 1] > dc {
            d[i] = d[i - 1];
            out[i] = out[i - 1];
            i -= 1;
        }
        d[i] = dc;
        out[i] = c;
        n = (n + 1).min(k);
    }
    n
}

/// Encodes the observation of a model that sees `view` obstacles: the paper's 8 floats
/// with the nearest of `nearest` (nearest first, as [`nearest_k`] gives them), then the
/// others, zeros for the missing ones. With `view = 1` this is [`encode`].
#[must_use]
pub fn encode_view(
    support: Pose2,
    support_foot: Foot,
    target: Pose2,
    target_foot: Foot,
    nearest: &[Circle],
    view: usize,
) -> WideObs {
    let (s, c) = support.theta.sin_cos();
    let (ts, tc) = target.theta.sin_cos();
    encode_view_with_trig(
        support,
        s,
        c,
        support_foot,
        (target, ts, tc, target_foot),
        nearest,
        view,
    )
}

/// [`encode_view`] with the support heading's sine and cosine given, and the target as
/// `(pose, sin, cos, foot)`.
#[inline]
#[must_use]
pub fn encode_view_with_trig(
    support: Pose2,
    sin: Real,
    cos: Real,
    support_foot: Foot,
    target: (Pose2, Real, Real, Foot),
    nearest: &[Circle],
    view: usize,
) -> WideObs {
    let base = encode_with_trig(
        support,
        sin,
        cos,
        support_foot,
        target.0,
        target.1,
        target.2,
        target.3,
        nearest.first(),
    );
    let mut w = WideObs::new(&base, view);
    let sigma = support_foot.sigma();
    for (i, o) in nearest.iter().skip(1).enumerate() {
        w.set_extra(i, support, sin, cos, sigma, o);
    }
    w
}

/// Encodes the observation for a support foot at `support` whose heading's sine and cosine
/// are `(sin, cos)` (passed in because the environment caches them).
#[inline]
#[must_use]
#[allow(clippy::too_many_arguments)]
pub fn encode_with_trig(
    support: Pose2,
    sin: Real,
    cos: Real,
    support_foot: Foot,
    target: Pose2,
    target_sin: Real,
    target_cos: Real,
    target_foot: Foot,
    obstacle: Option<&Circle>,
) -> Obs {
    let sigma = support_foot.sigma();
    let dx = target.x - support.x;
    let dy = target.y - support.y;
    let tx = cos * dx + sin * dy;
    let ty = -sin * dx + cos * dy;
    // cos/sin of (θt − θs) by the difference formulas: no trigonometric call.
    let rc = target_cos * cos + target_sin * sin;
    let rs = target_sin * cos - target_cos * sin;
    let (ox, oy, or) = match obstacle {
        Some(o) => {
            let ddx = o.center.x - support.x;
            let ddy = o.center.y - support.y;
            (cos * ddx + sin * ddy, -sin * ddx + cos * ddy, o.radius)
        }
        None => (0.0, 0.0, 0.0),
    };
    [
        tx as f32,
        (sigma * ty) as f32,
        rc as f32,
        (sigma * rs) as f32,
        if support_foot == target_foot {
            1.0
        } else {
            0.0
        },
        ox as f32,
        (sigma * oy) as f32,
        or as f32,
    ]
}

/// Encodes the observation of a support foot, a target foot and an optional obstacle.
///
/// # Example
/// ```
/// use footstepnet::env::obs::encode;
/// use footstepnet::geom::{Foot, Pose2};
/// let o = encode(Pose2::new(0.0, 0.0, 0.0), Foot::Left, Pose2::new(1.0, 0.5, 0.0), Foot::Left, None);
/// assert_eq!(o[0], 1.0);
/// assert_eq!(o[1], -0.5); // mirrored: left support
/// assert_eq!(o[4], 1.0);
/// ```
#[must_use]
pub fn encode(
    support: Pose2,
    support_foot: Foot,
    target: Pose2,
    target_foot: Foot,
    obstacle: Option<&Circle>,
) -> Obs {
    let (s, c) = support.theta.sin_cos();
    let (ts, tc) = target.theta.sin_cos();
    encode_with_trig(
        support,
        s,
        c,
        support_foot,
        target,
        ts,
        tc,
        target_foot,
        obstacle,
    )
}

/// Where [`fill_absent_obstacle`] puts its stand-in: this far in front of the target, m
/// (the `general` scene's ball-in-front placement).
pub const STAND_IN_DISTANCE: Real = 0.3;

/// Replaces the "no obstacle" encoding (entries 5–7 all zero) by a radius-0 obstacle
/// [`STAND_IN_DISTANCE`] in front of the target, for models trained on scenes that always
/// hold an obstacle (such as `general`, where a radius of 0 is in the training range but
/// an obstacle sitting exactly on the support foot is not). A radius-0 circle changes no
/// collision. Mirror-consistent: it is computed from the mirrored target entries.
#[inline]
pub fn fill_absent_obstacle(obs: &mut [f32]) {
    if obs[5] == 0.0 && obs[6] == 0.0 && obs[7] == 0.0 {
        let d = STAND_IN_DISTANCE as f32;
        obs[5] = obs[0] + d * obs[2];
        obs[6] = obs[1] + d * obs[3];
    }
}

/// Distance to the target read from an observation: `‖obs[0..2]‖`.
#[inline]
#[must_use]
pub fn target_distance(obs: &[f32]) -> Real {
    let (x, y) = (Real::from(obs[0]), Real::from(obs[1]));
    (x * x + y * y).sqrt()
}

/// Heading error to the target read from an observation: `arccos(clip(obs[2], −1, 1))`.
#[inline]
#[must_use]
pub fn target_angle_error(obs: &[f32]) -> Real {
    Real::from(obs[2]).clamp(-1.0, 1.0).acos()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_k_orders_by_edge_distance_keeping_ties_in_input_order() {
        let s = Pose2::new(0.0, 0.0, 0.0);
        let cs = [
            Circle::new(1.0, 0.0, 0.1),  // edge 0.9
            Circle::new(0.5, 0.0, 0.3),  // 0.2
            Circle::new(0.0, 2.0, 0.0),  // 2.0
            Circle::new(-0.5, 0.0, 0.3), // 0.2, after the other 0.2
        ];
        let mut out = [Circle::new(0.0, 0.0, 0.0); MAX_VIEW];
        assert_eq!(nearest_k(s, cs, 3, &mut out), 3);
        assert_eq!(out[..3], [cs[1], cs[3], cs[0]]);
        assert_eq!(nearest_k(s, cs, 1, &mut out), 1);
        assert_eq!(out[0], *crate::planner::nearest(s, &cs).unwrap());
        assert_eq!(nearest_k(s, cs[2..3].iter().copied(), 3, &mut out), 1);
        assert_eq!(nearest_k(s, std::iter::empty(), 3, &mut out), 0);
    }

    #[test]
    fn a_view_of_one_is_the_papers_observation_and_wider_views_append_the_next_nearest() {
        let s = Pose2::new(0.2, -0.1, 0.7);
        let t = Pose2::new(1.1, 0.4, -0.3);
        let near = [Circle::new(0.5, 0.1, 0.1), Circle::new(0.9, -0.4, 0.2)];
        let paper = encode(s, Foot::Left, t, Foot::Right, Some(&near[0]));
        let w1 = encode_view(s, Foot::Left, t, Foot::Right, &near, 1);
        assert_eq!(&*w1, &paper[..]);
        let w3 = encode_view(s, Foot::Left, t, Foot::Right, &near, 3);
        assert_eq!(w3.len(), 14);
        assert_eq!(&w3[..8], &paper[..]);
        assert_eq!(w3.base(), &paper);
        // The second obstacle reads as the paper's encoding would show it (mirrored: left
        // support), the missing third is all zero.
        let second = encode(s, Foot::Left, t, Foot::Right, Some(&near[1]));
        assert_eq!(&w3[8..11], &second[5..8]);
        assert_eq!(&w3[11..14], &[0.0; 3]);
        assert!(second[6] != 0.0);
    }

    #[test]
    fn layouts_name_their_view() {
        assert_eq!(obs_layout(1), OBS_LAYOUT);
        for k in 1..=MAX_VIEW {
            assert_eq!(obs_layout(k).len(), obs_dim(k));
            assert_eq!(view_of_layout(&obs_layout(k)), Some(k));
        }
        let mut bad = obs_layout(2);
        bad.swap(8, 9);
        assert_eq!(view_of_layout(&bad), None);
        assert_eq!(view_of_layout(&obs_layout(2)[..10]), None);
        assert_eq!(obs_layout(3)[13], "obstacle3_radius");
    }
}
