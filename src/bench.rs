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
