#![allow(missing_docs)] // criterion macros generate undocumented items
//! Criterion benches of the hot paths: environment step, TD3 gradient step, actor and
//! critic inference, H = 5 plan, batch forecast, the proofs that no plan exists. Seeded
//! inputs throughout.
use criterion::{criterion_group, criterion_main, Criterion};
use footstepnet::env::{EnvConfig, FootstepEnv, TimeLimit};
use footstepnet::geom::{Circle, Foot, Pose2};
use footstepnet::model::Model;
use footstepnet::planner::{PlanRequest, Planner};
use footstepnet::rl::replay::{Batch, ReplayBuffer};
use footstepnet::rl::td3::Td3Config;
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use std::hint::black_box;

fn env_step(c: &mut Criterion) {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
    let cfg = EnvConfig::preset("any-obstacle-multigoal").unwrap();
    let mut env = TimeLimit::from_config(FootstepEnv::new(cfg, &mut rng).unwrap());
    c.bench_function("env_step_random_any_obstacle_multigoal", |b| {
        b.iter(|| {
            let a = [
                rng.random_range(-0.08..0.08),
                rng.random_range(-0.04..0.04),
                rng.random_range(-0.35..0.35),
            ];
            let s = env.step(black_box(a));
            if s.terminated || s.truncated {
                env.reset(&mut rng);
            }
            black_box(s.reward)
        });
    });
}

fn td3_step(c: &mut Criterion) {
    let mut g = c.benchmark_group("td3_step_batch256");
    g.sample_size(10);
    for arch in [vec![64, 64], vec![400, 300]] {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(2);
        let mut td3 = Td3Config {
            net_arch: arch.clone(),
            ..Td3Config::default()
        }
        .init(&mut rng)
        .unwrap();
        let mut buf = ReplayBuffer::new(4096);
        for _ in 0..4096 {
            let o: [f32; 8] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
            let a: [f32; 3] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
            buf.push(&o, &a, -1.0, &o, false);
        }
        let mut batch = Batch::default();
        g.bench_function(format!("{arch:?}"), |b| {
            b.iter(|| {
                buf.sample(256, &mut rng, &mut batch);
                black_box(td3.train_step(&batch, 1e-3, &mut rng))
            });
        });
    }
    g.finish();
}

fn inference(c: &mut Criterion) {
    let model = Model::embedded().unwrap();
    let mut planner = Planner::new(&model);
    let start = (Foot::Left, Pose2::new(-1.2, 0.6, -0.5));
    let target = (Foot::Right, Pose2::new(0.0, 0.0, 0.0));
    let obstacles = [Circle::new(-0.55, 0.25, 0.15)];
    let obs = planner.observe(start, target, &obstacles);
    c.bench_function("actor_one_footstep", |b| {
        b.iter(|| black_box(planner.act(black_box(&obs))));
    });
    c.bench_function("forecast_one_target", |b| {
        b.iter(|| black_box(planner.forecast(start, black_box(target), &obstacles)));
    });
    let mut req = PlanRequest::new(start, target);
    req.obstacles = obstacles.to_vec();
    req.horizon = Some(5);
    c.bench_function("plan_h5", |b| {
        b.iter(|| black_box(planner.plan(black_box(&req)).unwrap().steps));
    });
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(4);
    let targets: Vec<(Foot, Pose2)> = (0..64)
        .map(|_| {
            (
                Foot::Right,
                Pose2::new(
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-3.0..3.0),
                ),
            )
        })
        .collect();
    c.bench_function("forecast_batch64", |b| {
        b.iter(|| black_box(planner.forecast_candidates(start, black_box(&targets), &obstacles)));
    });
}

/// The proofs that no plan exists (`planner::certify`): the first-step proof on an open
/// start (a witness at once, what every plan with obstacles pays) and on a trapped one
/// (the whole subdivision), and the stance proof beside a ball and inside a ring.
fn proofs(c: &mut Criterion) {
    use footstepnet::planner::certify::{prove_first_step, prove_stance};
    use footstepnet::scene::Scene;
    let robot = footstepnet::robot::RobotConfig::default();
    let geo = footstepnet::stepset::StepGeometry::new(&robot);
    let scene = |start: Pose2, circles: Vec<Circle>| {
        let mut s = Scene::new(
            (Foot::Left, start),
            (Foot::Right, Pose2::new(0.0, 0.0, 0.0)),
        );
        s.circles = circles;
        s
    };
    let open = scene(
        Pose2::new(-1.2, 0.6, -0.5),
        vec![Circle::new(-0.55, 0.25, 0.15)],
    );
    let trapped = scene(
        Pose2::new(0.0063, 0.0060, 1.4038),
        vec![Circle::new(0.3, 0.0, 0.25)],
    );
    let ring = scene(
        Pose2::new(-2.0, 0.0, 0.0),
        (0..12)
            .map(|k| {
                let a = f64::from(k) * std::f64::consts::TAU / 12.0;
                Circle::new(0.2 * a.cos(), 0.2 * a.sin(), 0.1)
            })
            .collect(),
    );
    let beside = scene(
        Pose2::new(-2.0, 0.0, 0.0),
        vec![Circle::new(0.05, -0.2, 0.15)],
    );
    c.bench_function("prove_first_step_open", |b| {
        b.iter(|| black_box(prove_first_step(&robot, &geo, black_box(&open))));
    });
    c.bench_function("prove_first_step_trapped", |b| {
        b.iter(|| black_box(prove_first_step(&robot, &geo, black_box(&trapped))));
    });
    c.bench_function("prove_stance_beside_a_ball", |b| {
        b.iter(|| black_box(prove_stance(&robot, &geo, black_box(&beside))));
    });
    c.bench_function("prove_stance_ringed", |b| {
        b.iter(|| black_box(prove_stance(&robot, &geo, black_box(&ring))));
    });
}

criterion_group!(benches, env_step, td3_step, inference, proofs);
criterion_main!(benches);
