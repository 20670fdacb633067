//! Measures the default planner (`Planner::embedded`, the CLI's `plan`) on generated
//! scenes: how often it plans validly, how long its plans are against the same planner
//! with a long budget, and its latency (wall clock, one thread).
//!
//! ```sh
//! # validity: scenes 0..N of seeds 0..S; each failure is retried with a 200 ms budget
//! cargo run --release --example anytime_probe -- validity CLUTTER 8 100
//! # steps at the default budget against a long one (ms), scenes LO..HI of seed S
//! cargo run --release --example anytime_probe -- budget WALL 0 60 300 1
//! ```
//!
//! Situations: NO, AO, FO, WALL, CLUTTER, POLY, BORDER
//! (`footstepnet::experiments::scenes`). Latencies are wall-clock: on a shared machine
//! they include the load (name the CPU and the load with them).

use anyhow::{bail, Context, Result};
use footstepnet::experiments::scenes::{generate, SceneKind};
use footstepnet::planner::{AnytimeOptions, Budget, Planner};
use std::time::{Duration, Instant};

fn main() -> Result<()> {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let num = |i: usize, what: &str| -> Result<u64> {
        a.get(i)
            .with_context(|| format!("missing {what}"))?
            .parse()
            .with_context(|| format!("{what} must be a whole number"))
    };
    let kind = SceneKind::parse(a.get(1).map_or("", String::as_str))?;
    let mut planner = Planner::embedded()?;
    match a.first().map(String::as_str) {
        Some("validity") => validity(&mut planner, kind, num(2, "seeds")?, num(3, "scenes")?),
        Some("budget") => budget(
            &mut planner,
            kind,
            num(2, "first scene")?..num(3, "end scene")?,
            num(4, "long budget (ms)")?,
            num(5, "seed")?,
        ),
        _ => bail!("usage: anytime_probe validity SITUATION SEEDS SCENES | budget SITUATION LO HI LONG_MS SEED"),
    }
}

fn percentile(v: &mut [f64], q: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * q).round() as usize]
}

fn with_budget(ms: u64) -> AnytimeOptions {
    AnytimeOptions {
        budget: Budget::Time(Duration::from_millis(ms)),
        ..AnytimeOptions::default()
    }
}

fn validity(planner: &mut Planner, kind: SceneKind, seeds: u64, n: u64) -> Result<()> {
    let (mut invalid, mut steps, mut valid) = (0, 0, 0);
    let mut lat = Vec::new();
    for seed in 0..seeds {
        for i in 0..n {
            let s = generate(kind, planner.robot(), seed, i);
            let t = Instant::now();
            let d = planner.plan_anytime(&s, &AnytimeOptions::default())?;
            lat.push(t.elapsed().as_secs_f64() * 1e3);
            if d.plan.valid {
                steps += d.plan.steps;
                valid += 1;
                continue;
            }
            invalid += 1;
            let t = Instant::now();
            let l = planner.plan_anytime(&s, &with_budget(200))?;
            println!(
                "seed {seed} scene {i}: not valid at the default budget; with 200 ms: valid {}, {} steps, in {:.1} ms ({}); {:?}",
                l.plan.valid,
                l.plan.steps,
                t.elapsed().as_secs_f64() * 1e3,
                l.source,
                l.plan.problems.last()
            );
        }
    }
    println!(
        "{}: {valid} of {} valid ({invalid} not); mean steps {:.2}; latency p50 {:.2} p95 {:.2} p99 {:.2} ms",
        kind.name(),
        seeds * n,
        steps as f64 / f64::from(valid.max(1)),
        percentile(&mut lat, 0.5),
        percentile(&mut lat, 0.95),
        percentile(&mut lat, 0.99)
    );
    Ok(())
}

fn budget(
    planner: &mut Planner,
    kind: SceneKind,
    range: std::ops::Range<u64>,
    long_ms: u64,
    seed: u64,
) -> Result<()> {
    let (mut sd, mut sl, mut both, mut invalid) = (0usize, 0usize, 0u32, 0u32);
    let mut lat = Vec::new();
    for i in range.clone() {
        let s = generate(kind, planner.robot(), seed, i);
        let t = Instant::now();
        let d = planner.plan_anytime(&s, &AnytimeOptions::default())?;
        lat.push(t.elapsed().as_secs_f64() * 1e3);
        let l = planner.plan_anytime(&s, &with_budget(long_ms))?;
        if !d.plan.valid {
            invalid += 1;
        } else if l.plan.valid {
            both += 1;
            sd += d.plan.steps;
            sl += l.plan.steps;
        }
    }
    let both = f64::from(both.max(1));
    println!(
        "{} seed {seed} scenes {range:?}: {invalid} not valid at the default budget; mean steps {:.2} (default) against {:.2} ({long_ms} ms), {:+.2} %; latency p50 {:.2} p95 {:.2} ms",
        kind.name(),
        sd as f64 / both,
        sl as f64 / both,
        100.0 * (sd as f64 / sl.max(1) as f64 - 1.0),
        percentile(&mut lat, 0.5),
        percentile(&mut lat, 0.95)
    );
    Ok(())
}
