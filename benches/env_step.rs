//! Criterion benches of the hot paths.
use criterion::{criterion_group, criterion_main, Criterion};
use footstepnet::env::{EnvConfig, FootstepEnv, TimeLimit};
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

criterion_group!(benches, env_step);
criterion_main!(benches);
