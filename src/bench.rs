//! Measurements of the hot paths on the running machine (`footstepnet bench`).
//!
//! Each measurement repeats its operation for a fixed wall time after a warm-up and reports
//! the median of several batches. Speed is measured here and in criterion benches, never in
//! tests.

use crate::env::{EnvConfig, FootstepEnv, TimeLimit};
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use std::hint::black_box;
use std::time::{Duration, Instant};

/// Runs `op` in batches of `batch` calls for about `total`, returning the median time per
/// call in seconds.
pub fn median_time_per_call(mut op: impl FnMut(), batch: u32, total: Duration) -> f64 {
    for _ in 0..batch {
        op();
    }
    let mut samples = Vec::new();
    let start = Instant::now();
    while start.elapsed() < total || samples.len() < 5 {
        let t = Instant::now();
        for _ in 0..batch {
            op();
        }
        samples.push(t.elapsed().as_secs_f64() / f64::from(batch));
    }
    samples.sort_by(f64::total_cmp);
    samples[samples.len() / 2]
}

/// Environment steps per second on one core: the `any-obstacle-multigoal` preset, uniform
/// random actions over the action box, resets (with their sampling) included.
#[must_use]
pub fn env_steps_per_s(total: Duration) -> f64 {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
    let cfg = EnvConfig::preset("any-obstacle-multigoal").unwrap_or_else(|_| unreachable!());
    let (lo, hi) = cfg.robot.action_box();
    let mut env = TimeLimit::from_config(
        FootstepEnv::new(cfg, &mut rng).unwrap_or_else(|_| unreachable!("preset is valid")),
    );
    let t = median_time_per_call(
        || {
            let a = [
                rng.random_range(lo[0]..hi[0]),
                rng.random_range(lo[1]..hi[1]),
                rng.random_range(lo[2]..hi[2]),
            ];
            let s = env.step(black_box(a));
            if s.terminated || s.truncated {
                env.reset(&mut rng);
            }
            black_box(s.reward);
        },
        100_000,
        total,
    );
    1.0 / t
}

/// Milliseconds per TD3 gradient step (twin critics, delayed actor), batch 256, on random
/// data, for the actor's and the critics' hidden layers (the reference point:
/// [400, 300] for both).
#[must_use]
pub fn td3_step_ms(actor: &[usize], critic: &[usize], total: Duration) -> f64 {
    use crate::rl::replay::{Batch, ReplayBuffer};
    use crate::rl::td3::Td3Config;
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(2);
    let cfg = Td3Config {
        net_arch: actor.to_vec(),
        qf_net_arch: Some(critic.to_vec()),
        ..Td3Config::default()
    };
    let mut td3 = cfg
        .init(&mut rng)
        .unwrap_or_else(|_| unreachable!("valid config"));
    let mut buf = ReplayBuffer::new(10_000);
    for _ in 0..10_000 {
        let o: [f32; 8] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
        let a: [f32; 3] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
        buf.push(&o, &a, -1.0, &o, rng.random::<f32>() < 0.05);
    }
    let mut batch = Batch::default();
    let t = median_time_per_call(
        || {
            buf.sample(256, &mut rng, &mut batch);
            black_box(td3.train_step(&batch, 1e-3, &mut rng));
        },
        4,
        total,
    );
    t * 1e3
}

/// Inference timings of a model: `(actor_us, forecast_us, plan_h5_us,
/// forecast_batch64_us_per_target)` on random scenes of the `general` distribution.
#[must_use]
pub fn inference_us(model: &crate::model::Model, total: Duration) -> [f64; 4] {
    use crate::geom::{Circle, Foot, Pose2};
    use crate::planner::{PlanRequest, Planner};
    let mut planner = Planner::new(model);
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
    let pose = |rng: &mut Xoshiro256PlusPlus| {
        Pose2::new(
            rng.random_range(-2.0..2.0),
            rng.random_range(-2.0..2.0),
            rng.random_range(-3.1..3.1),
        )
    };
    let scenes: Vec<((Foot, Pose2), (Foot, Pose2))> = (0..256)
        .map(|_| ((Foot::Left, pose(&mut rng)), (Foot::Right, pose(&mut rng))))
        .collect();
    let obstacles = [Circle::new(0.3, 0.0, 0.15)];
    let mut k = 0usize;
    let actor = median_time_per_call(
        || {
            let (s, t) = scenes[k % scenes.len()];
            k += 1;
            let o = planner.observe(s, t, &obstacles);
            black_box(planner.act(black_box(&o)));
        },
        10_000,
        total,
    );
    let forecast = median_time_per_call(
        || {
            let (s, t) = scenes[k % scenes.len()];
            k += 1;
            black_box(planner.forecast(s, t, &obstacles));
        },
        10_000,
        total,
    );
    let plan = median_time_per_call(
        || {
            let (s, t) = scenes[k % scenes.len()];
            k += 1;
            let mut req = PlanRequest::new(s, t);
            req.obstacles = obstacles.to_vec();
            req.horizon = Some(5);
            black_box(planner.plan(&req).map_or(0, |p| p.steps));
        },
        2_000,
        total,
    );
    let targets: Vec<(Foot, Pose2)> = scenes.iter().take(64).map(|s| s.1).collect();
    let batch = median_time_per_call(
        || {
            let (s, _) = scenes[k % scenes.len()];
            k += 1;
            black_box(planner.forecast_candidates(s, &targets, &obstacles));
        },
        200,
        total,
    );
    [actor * 1e6, forecast * 1e6, plan * 1e6, batch * 1e6 / 64.0]
}

/// Fixed generated scenes for the anytime planner's latency: `(no, wall)`, 64 each,
/// seeded. NO: a random start within 2 m of the target, no obstacle. WALL: 3–5
/// overlapping circles of radius 0.12–0.18 m across the way at 40–60 % of it.
#[must_use]
pub fn latency_scenes() -> (Vec<crate::scene::Scene>, Vec<crate::scene::Scene>) {
    use crate::geom::{Circle, Foot, Pose2, Vec2};
    use crate::scene::Scene;
    let robot = crate::RobotConfig::default();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(11);
    let mut no = Vec::new();
    let mut wall = Vec::new();
    while no.len() < 64 || wall.len() < 64 {
        let d: f64 = rng.random_range(1.0..2.0);
        let a: f64 = rng.random_range(-3.1..3.1);
        let foot = |rng: &mut Xoshiro256PlusPlus| {
            if rng.random_bool(0.5) {
                Foot::Left
            } else {
                Foot::Right
            }
        };
        let start = (
            foot(&mut rng),
            Pose2::new(d * a.cos(), d * a.sin(), rng.random_range(-3.1..3.1)),
        );
        let target = (foot(&mut rng), Pose2::new(0.0, 0.0, 0.0));
        let s = Scene::new(start, target);
        if no.len() < 64 {
            no.push(s);
            continue;
        }
        let (p, t) = (start.1.position(), target.1.position());
        let m = p + (t - p).scale(rng.random_range(0.4..0.6));
        let dir = (t - p).scale(1.0 / (t - p).norm());
        let perp = Vec2::new(-dir.y, dir.x);
        let k = rng.random_range(3..=5);
        let r: f64 = rng.random_range(0.12..0.18);
        let mut w = s;
        for i in 0..k {
            let c = m + perp.scale((f64::from(i) - f64::from(k - 1) / 2.0) * r * 1.6);
            w.circles.push(Circle::new(c.x, c.y, r));
        }
        if w.validate(&robot, false).is_ok() {
            wall.push(w);
        }
    }
    (no, wall)
}

/// Anytime planner latency with the default budget on [`latency_scenes`], ms:
/// `(no_p95, no_first_valid_p95, wall_p50, wall_p95)`, for `planner` (the CLI's:
/// [`crate::planner::Planner::embedded`] for the embedded model).
#[must_use]
pub fn anytime_latency_ms(planner: &mut crate::planner::Planner) -> [f64; 4] {
    use crate::planner::AnytimeOptions;
    let (no, wall) = latency_scenes();
    let mut run = |scenes: &[crate::scene::Scene]| {
        let mut t = Vec::new();
        let mut first = Vec::new();
        for s in scenes {
            let t0 = std::time::Instant::now();
            if let Ok(a) = planner.plan_anytime(s, &AnytimeOptions::default()) {
                t.push(t0.elapsed().as_secs_f64() * 1e3);
                first.push(
                    a.first_valid
                        .map_or(f64::INFINITY, |d| d.as_secs_f64() * 1e3),
                );
            }
        }
        (t, first)
    };
    let q = |mut v: Vec<f64>, f: f64| {
        v.sort_by(f64::total_cmp);
        v[((v.len() - 1) as f64 * f).round() as usize]
    };
    let (no_t, no_first) = run(&no);
    let (wall_t, _) = run(&wall);
    [
        q(no_t, 0.95),
        q(no_first, 0.95),
        q(wall_t.clone(), 0.5),
        q(wall_t, 0.95),
    ]
}
