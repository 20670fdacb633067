//! Property tests of the geometry and the step model.

use footstepnet::env::obs::encode;
use footstepnet::env::sim::step_pose;
use footstepnet::geom::{
    rect_circle_intersect, rect_corners_in_circle, wrap_angle, Circle, Foot, Pose2, Vec2,
};
use footstepnet::RobotConfig;
use proptest::prelude::*;

fn pose() -> impl Strategy<Value = Pose2> {
    (-3.0..3.0f64, -3.0..3.0f64, -4.0..4.0f64).prop_map(|(x, y, t)| Pose2::new(x, y, t))
}

fn foot() -> impl Strategy<Value = Foot> {
    prop_oneof![Just(Foot::Left), Just(Foot::Right)]
}

fn mirror_circle(c: Circle) -> Circle {
    Circle::new(c.center.x, -c.center.y, c.radius)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn clipped_steps_are_feasible_and_feasible_steps_unchanged(
        dx in -0.3..0.3f64, dy in -0.2..0.2f64, dt in -1.5..1.5f64
    ) {
        let r = RobotConfig::default();
        let c = r.clip_step([dx, dy, dt]);
        prop_assert!(r.ellipsoid_norm(c) <= 1.0 + 1e-12, "{:?} -> {:?}", [dx, dy, dt], c);
        if r.ellipsoid_norm([dx, dy, dt]) <= 1.0 {
            prop_assert_eq!(c, [dx, dy, dt]);
        }
        // Idempotent.
        let cc = r.clip_step(c);
        for k in 0..3 { prop_assert!((cc[k] - c[k]).abs() < 1e-15); }
    }

    #[test]
    fn compose_inverse_round_trip(a in pose(), b in pose()) {
        let id = a.compose(a.inverse());
        prop_assert!(id.x.abs() < 1e-12 && id.y.abs() < 1e-12 && wrap_angle(id.theta).abs() < 1e-12);
        let back = a.compose(a.relative(b));
        prop_assert!((back.x - b.x).abs() < 1e-12 && (back.y - b.y).abs() < 1e-12);
        prop_assert!(wrap_angle(back.theta - b.theta).abs() < 1e-12);
        let p = Vec2::new(b.x, b.y);
        let q = a.transform_point(a.inverse_transform_point(p));
        prop_assert!((q.x - p.x).abs() < 1e-12 && (q.y - p.y).abs() < 1e-12);
    }

    /// The exact test agrees with dense sampling of the rectangle (away from tangency,
    /// where a finite sample cannot decide).
    #[test]
    fn exact_test_agrees_with_point_sampling(
        p in pose(), cx in -0.3..0.3f64, cy in -0.3..0.3f64, r in 0.0..0.25f64
    ) {
        let foot = Pose2::new(0.0, 0.0, p.theta);
        let c = Circle::new(cx, cy, r);
        let (l, w) = (0.14, 0.08);
        let n = 60;
        let mut min_d = f64::INFINITY;
        for i in 0..=n {
            for j in 0..=n {
                let u = -l / 2.0 + l * f64::from(i) / f64::from(n);
                let v = -w / 2.0 + w * f64::from(j) / f64::from(n);
                let q = foot.transform_point(Vec2::new(u, v));
                min_d = min_d.min((q - c.center).norm());
            }
        }
        let spacing = (l / f64::from(n)).hypot(w / f64::from(n));
        let exact = rect_circle_intersect(foot, l, w, &c);
        if min_d < r - 1e-9 {
            prop_assert!(exact, "a sample point is inside the circle");
        }
        if min_d > r + spacing {
            prop_assert!(!exact, "every sample point is far outside");
        }
        // The corner test never sees more than the exact one.
        if rect_corners_in_circle(foot, l, w, &c) {
            prop_assert!(exact);
        }
    }

    /// Mirroring a scene across the x axis (and swapping feet) leaves the observation
    /// unchanged, and the same raw action gives mirrored footsteps.
    #[test]
    fn mirroring_a_scene_mirrors_observations(
        s in pose(), t in pose(), sf in foot(), tf in foot(),
        ox in -2.0..2.0f64, oy in -2.0..2.0f64, or in 0.0..0.25f64,
        a in (-0.08..0.08f64, -0.04..0.04f64, -0.35..0.35f64)
    ) {
        let o = Circle::new(ox, oy, or);
        let a = [a.0, a.1, a.2];
        let o1 = encode(s, sf, t, tf, Some(&o));
        let o2 = encode(s.mirrored(), sf.other(), t.mirrored(), tf.other(), Some(&mirror_circle(o)));
        for k in 0..8 {
            prop_assert!((o1[k] - o2[k]).abs() < 1e-5, "entry {}: {} vs {}", k, o1[k], o2[k]);
        }
        let r = RobotConfig::default();
        let n1 = step_pose(&r, s, sf, a);
        let n2 = step_pose(&r, s.mirrored(), sf.other(), a);
        let m = n1.mirrored();
        prop_assert!((m.x - n2.x).abs() < 1e-12 && (m.y - n2.y).abs() < 1e-12);
        prop_assert!(wrap_angle(m.theta - n2.theta).abs() < 1e-12);
    }
}
