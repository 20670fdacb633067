//! Measures the default planner (`Planner::embedded`, the CLI's `plan`) on generated
//! scenes: how often it plans validly, how long its plans are against the same planner
//! with a long budget, and its latency (wall clock, one thread).
//!
//! ```sh
//! # validity: scenes 0..N of seeds 0..S (FIRST_SEED=K: seeds K..K+S); each failure is
//! # retried with a 200 ms budget
//! cargo run --release --example anytime_probe -- validity CLUTTER 8 100
//! # steps at the default budget against a long one (ms), scenes LO..HI of seed S
//! cargo run --release --example anytime_probe -- budget WALL 0 60 300 1
//! # one scene: the default plan and the best known plan, step by step (displacements
//! # in the support foot's frame, normalised by the step limits)
//! cargo run --release --example anytime_probe -- detail FO 0 4
//! # one generated scene as JSON (for `footstepnet plan --scene` / `ara --scene`)
//! cargo run --release --example anytime_probe -- scene WALL 0 7
//! # per scene: the default plan's steps against a `experiment compare` reference cache
//! cargo run --release --example anytime_probe -- gaps FO 0 results/compare_s0/reference_FO_s0_b2000.json
//! # per scene: the default plan's steps (compare two builds scene by scene)
//! cargo run --release --example anytime_probe -- steps FO 4 0 100
//! # closed loop: plan, take the plan's first step, plan again from there, until the
//! # target; each scene walked afresh every time and from the last plan
//! # (`AnytimeOptions::previous`), side by side (SCENES=DIR: DIR/u0.json.. instead;
//! # NOISE=M: each step lands up to M metres and 5·M rad off, uniformly, but a plan's
//! # last step, which lands exactly unless NOISY_END=1; VERBOSE=1 says why a walk failed,
//! # TRACE=1 prints every plan)
//! cargo run --release --example anytime_probe -- replan WALL 0 0 30
//! ```
//!
//! `gaps` and `steps` take `BUDGET_MS=N` (with `PATIENCE=P`) for another time budget,
//! or `ROUNDS=N` for a rounds budget (deterministic: the same plans whatever the CPU, to
//! tell a change of speed from a change of what the planner does).
//!
//! `DISTANCE=MIN,MAX` draws the generated kinds with that start-to-target range in metres
//! (`experiments::scenes::Spread`), for fields larger than the kinds' own.
//!
//! `MODEL=DIR` plans with that model and its `assistant/` if any, as `--model DIR`
//! (e.g. `MODEL=models/nao-like`).
//!
//! Situations: NO, AO, FO, WALL, CLUTTER, POLY, BORDER
//! (`footstepnet::experiments::scenes`). Latencies are wall-clock: on a shared machine
//! they include the load (name the CPU and the load with them).

use anyhow::{bail, Context, Result};
use footstepnet::experiments::scenes::{generate_spread, SceneKind, Spread};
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
    // MODEL=DIR plans with that model (and its assistant/ when it has one), as `--model DIR` does.
    let mut planner = match std::env::var("MODEL") {
        Ok(dir) => Planner::load(std::path::Path::new(&dir))?,
        Err(_) => Planner::embedded()?,
    };
    match a.first().map(String::as_str) {
        Some("validity") => validity(&mut planner, kind, num(2, "seeds")?, num(3, "scenes")?),
        Some("budget") => budget(
            &mut planner,
            kind,
            num(2, "first scene")?..num(3, "end scene")?,
            num(4, "long budget (ms)")?,
            num(5, "seed")?,
        ),
        Some("scene") => {
            let s = scene(kind, planner.robot(), num(2, "seed")?, num(3, "scene")?)?;
            println!("{}", s.to_json());
            Ok(())
        }
        Some("gaps") => gaps(&mut planner, kind, num(2, "seed")?, a.get(3).context("missing reference cache")?),
        Some("steps") => steps(
            &mut planner,
            kind,
            num(2, "seed")?,
            num(3, "first scene")?..num(4, "end scene")?,
        ),
        Some("replan") => replan(
            &mut planner,
            kind,
            num(2, "seed")?,
            num(3, "first scene")?..num(4, "end scene")?,
        ),
        Some("detail") => detail(&mut planner, kind, num(2, "seed")?, num(3, "scene")?),
        _ => bail!("usage: anytime_probe validity SITUATION SEEDS SCENES | budget SITUATION LO HI LONG_MS SEED | detail SITUATION SEED SCENE | gaps SITUATION SEED CACHE.json | scene SITUATION SEED SCENE | steps SITUATION SEED LO HI | replan SITUATION SEED LO HI"),
    }
}

fn percentile(v: &mut [f64], q: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * q).round() as usize]
}

/// `validity` names every scene whose first plan took longer than this (ms; `SLOW_MS=N`
/// for another).
fn slow_ms() -> f64 {
    std::env::var("SLOW_MS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(30.0)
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
    // FIRST_SEED=K starts at seed K (fresh seeds, never tuned on).
    let first: u64 = std::env::var("FIRST_SEED").map_or(Ok(0), |v| v.parse())?;
    for seed in first..first + seeds {
        for i in 0..n {
            let s = scene(kind, planner.robot(), seed, i)?;
            let t = Instant::now();
            let d = planner.plan_anytime(&s, &AnytimeOptions::default())?;
            let ms = t.elapsed().as_secs_f64() * 1e3;
            lat.push(ms);
            if ms > slow_ms() {
                println!(
                    "seed {seed} scene {i}: {ms:.1} ms (valid {}, {} steps, {})",
                    d.plan.valid, d.plan.steps, d.source
                );
            }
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
        "{}: {valid} of {} valid ({invalid} not); mean steps {:.2}; latency p50 {:.2} p95 {:.2} p99 {:.2} max {:.1} ms",
        kind.name(),
        seeds * n,
        steps as f64 / f64::from(valid.max(1)),
        percentile(&mut lat, 0.5),
        percentile(&mut lat, 0.95),
        percentile(&mut lat, 0.99),
        percentile(&mut lat, 1.0)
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
        let s = scene(kind, planner.robot(), seed, i)?;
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

fn detail(planner: &mut Planner, kind: SceneKind, seed: u64, i: u64) -> Result<()> {
    use footstepnet::experiments::reference::{best_known, BestKnownConfig};
    let s = scene(kind, planner.robot(), seed, i)?;
    let robot = planner.robot().clone();
    let d = planner.plan_anytime(&s, &AnytimeOptions::default())?;
    let ours: Vec<_> = d.plan.footsteps.iter().map(|f| (f.foot, f.pose)).collect();
    let b = best_known(&s, planner, &BestKnownConfig::default())?;
    println!("{}", s.to_json());
    let show = |name: &str, f: &[(footstepnet::geom::Foot, footstepnet::geom::Pose2)]| {
        println!("{name}: {} steps", f.len() - 1);
        for (k, w) in f.windows(2).enumerate() {
            let u = footstepnet::env::sim::displacement_between(&robot, w[0].1, w[0].0, w[1].1);
            let sg = w[0].0.sigma();
            println!(
                "  {k:2} {:?} ({:+.3} {:+.3} {:+.3})  step ({:+.2} {:+.2} {:+.2})",
                w[1].0,
                w[1].1.x,
                w[1].1.y,
                w[1].1.theta,
                u[0] / robot.max_forward,
                sg * u[1] / robot.max_lateral,
                sg * u[2] / robot.max_rotation()
            );
        }
    };
    show(&format!("ours ({})", d.source), &ours);
    if let Some(p) = &b.plan {
        show(&format!("best known ({})", p.source), &p.footsteps);
    }
    Ok(())
}

/// The options of `gaps` and `steps`: the default, or `BUDGET_MS` (and `PATIENCE`), or
/// `ROUNDS`.
fn env_options() -> Result<AnytimeOptions> {
    Ok(
        match (std::env::var("BUDGET_MS"), std::env::var("ROUNDS")) {
            (_, Ok(rounds)) => AnytimeOptions {
                budget: Budget::Rounds(rounds.parse()?),
                ..AnytimeOptions::default()
            },
            (Ok(ms), _) => AnytimeOptions {
                patience: std::env::var("PATIENCE").map_or(Ok(6), |p| p.parse())?,
                ..with_budget(ms.parse()?)
            },
            _ => AnytimeOptions::default(),
        },
    )
}

/// Per scene: the plan's steps (`-` when not valid), then the mean over valid plans and
/// the latency: two builds' lines give paired differences without a reference.
fn steps(
    planner: &mut Planner,
    kind: SceneKind,
    seed: u64,
    range: std::ops::Range<u64>,
) -> Result<()> {
    let opts = env_options()?;
    let (mut sum, mut n) = (0usize, 0u32);
    let mut lat = Vec::new();
    let mut per = Vec::new();
    for i in range.clone() {
        let s = scene(kind, planner.robot(), seed, i)?;
        let t = Instant::now();
        let d = planner.plan_anytime(&s, &opts)?;
        lat.push(t.elapsed().as_secs_f64() * 1e3);
        if d.plan.valid {
            sum += d.plan.steps;
            n += 1;
            per.push(d.plan.steps.to_string());
        } else {
            per.push("-".into());
        }
    }
    println!("steps {}", per.join(" "));
    println!(
        "{} s{seed} scenes {range:?}: {n} valid, mean steps {:.3}; latency p50 {:.2} p95 {:.2} ms",
        kind.name(),
        sum as f64 / f64::from(n.max(1)),
        percentile(&mut lat, 0.5),
        percentile(&mut lat, 0.95)
    );
    Ok(())
}

fn gaps(planner: &mut Planner, kind: SceneKind, seed: u64, cache: &str) -> Result<()> {
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(cache)?)?;
    let scenes = v["scenes"].as_array().context("no scenes in the cache")?;
    let (mut ours, mut best, mut n) = (0, 0, 0);
    let mut lat = Vec::new();
    let opts = env_options()?;
    for (i, r) in scenes.iter().enumerate() {
        let s = scene(kind, planner.robot(), seed, i as u64)?;
        let t = Instant::now();
        let d = planner.plan_anytime(&s, &opts)?;
        lat.push(t.elapsed().as_secs_f64() * 1e3);
        let Some(b) = r["steps"].as_u64() else {
            continue;
        };
        if !d.plan.valid {
            println!("scene {i}: not valid");
            continue;
        }
        n += 1;
        ours += d.plan.steps;
        best += b as usize;
        if d.plan.steps as u64 > b {
            println!(
                "scene {i}: ours {} best {b} (+{}) {}",
                d.plan.steps,
                d.plan.steps as u64 - b,
                d.source
            );
        } else if (d.plan.steps as u64) < b {
            println!(
                "scene {i}: ours {} best {b} (shorter than the best known) {}",
                d.plan.steps, d.source
            );
        }
    }
    println!(
        "{} s{seed} {n} scenes: ours {:.2} best {:.2} ({:+.2} %); latency p50 {:.2} p95 {:.2} ms",
        kind.name(),
        ours as f64 / f64::from(n.max(1)),
        best as f64 / f64::from(n.max(1)),
        100.0 * (ours as f64 / best.max(1) as f64 - 1.0),
        percentile(&mut lat, 0.5),
        percentile(&mut lat, 0.95)
    );
    Ok(())
}

/// Walks scene `s` in closed loop: plans at the default budget, takes the plan's first
/// step (landing up to `noise` off), plans again from there, until the target foot is on
/// the target. With `warm`, each plan starts from the last (`AnytimeOptions::previous`).
/// Returns the steps taken (None: a plan failed or 400 steps passed), the first plan's
/// steps and the latencies (ms).
fn walk(
    planner: &mut Planner,
    s: &footstepnet::scene::Scene,
    warm: bool,
    noise: f64,
    rng: &mut impl footstepnet::rand::Rng,
) -> (Option<usize>, usize, Vec<f64>) {
    let mut s = s.clone();
    let mut last: Option<Vec<footstepnet::planner::Footstep>> = None;
    let (mut taken, mut first, mut lat) = (0, 0, Vec::new());
    while taken < 400 {
        let opts = AnytimeOptions {
            previous: if warm { last.clone() } else { None },
            // A step that landed off may touch what the plan passed by a hair: the robot
            // stands there all the same.
            allow_start_in_obstacle: noise > 0.0,
            ..AnytimeOptions::default()
        };
        let t = Instant::now();
        let a = match planner.plan_anytime(&s, &opts) {
            Ok(a) => a,
            Err(e) => {
                if std::env::var("VERBOSE").is_ok() {
                    println!("  warm {warm} step {taken}: {e}");
                }
                return (None, first, lat);
            }
        };
        lat.push(t.elapsed().as_secs_f64() * 1e3);
        if std::env::var("TRACE").is_ok() {
            println!(
                "  warm {warm} taken {taken}: {} steps, {}",
                a.plan.steps, a.source
            );
        }
        if taken == 0 {
            first = a.plan.steps;
        }
        if !a.plan.valid {
            if std::env::var("VERBOSE").is_ok() {
                println!("  warm {warm} step {taken}: {:?}", a.plan.problems);
            }
            return (None, first, lat);
        }
        if a.plan.steps == 0 {
            return (Some(taken), first, lat);
        }
        let mut next = a.plan.footsteps[1];
        if noise > 0.0 && (a.plan.steps > 1 || std::env::var("NOISY_END").is_ok()) {
            next.pose.x += rng.random_range(-noise..=noise);
            next.pose.y += rng.random_range(-noise..=noise);
            next.pose.theta += rng.random_range(-5.0 * noise..=5.0 * noise);
        }
        taken += 1;
        if a.plan.steps == 1 && noise == 0.0 {
            return (Some(taken), first, lat);
        }
        s.start = (next.foot, next.pose);
        last = Some(a.plan.footsteps);
    }
    if std::env::var("VERBOSE").is_ok() {
        println!("  warm {warm}: 400 steps");
    }
    (None, first, lat)
}

fn replan(
    planner: &mut Planner,
    kind: SceneKind,
    seed: u64,
    range: std::ops::Range<u64>,
) -> Result<()> {
    use footstepnet::rand::SeedableRng;
    let noise: f64 = std::env::var("NOISE").map_or(Ok(0.0), |v| v.parse())?;
    let dir = std::env::var("SCENES").ok();
    let (mut sums, mut fails, mut lats, mut n) =
        ([0usize; 3], [0usize; 2], [Vec::new(), Vec::new()], 0usize);
    for i in range {
        let s = match &dir {
            Some(d) => {
                footstepnet::scene::Scene::load(std::path::Path::new(&format!("{d}/u{i}.json")))?
            }
            None => scene(kind, planner.robot(), seed, i)?,
        };
        let mut out = Vec::new();
        for warm in [false, true] {
            let mut rng = footstepnet::rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(i);
            out.push(walk(planner, &s, warm, noise, &mut rng));
        }
        let (cold, warm) = (&out[0], &out[1]);
        println!(
            "scene {i}: first plan {} steps; walked {} cold, {} warm",
            cold.1,
            cold.0.map_or("FAILED".into(), |v| v.to_string()),
            warm.0.map_or("FAILED".into(), |v| v.to_string())
        );
        for (k, o) in out.iter().enumerate() {
            lats[k].extend_from_slice(&o.2);
        }
        match (cold.0, warm.0) {
            (Some(c), Some(w)) => {
                sums[0] += cold.1;
                sums[1] += c;
                sums[2] += w;
                n += 1;
            }
            (c, w) => {
                fails[0] += usize::from(c.is_none());
                fails[1] += usize::from(w.is_none());
            }
        }
    }
    let m = |v: usize| v as f64 / n.max(1) as f64;
    println!(
        "{n} scenes walked both ways: first plan {:.2} steps; walked {:.2} afresh, {:.2} from the last plan; failed {} / {}",
        m(sums[0]),
        m(sums[1]),
        m(sums[2]),
        fails[0],
        fails[1]
    );
    for (k, name) in ["afresh", "from the last plan"].iter().enumerate() {
        let l = &mut lats[k];
        println!(
            "latency {name}: p50 {:.2} p95 {:.2} max {:.2} ms over {} plans",
            percentile(l, 0.5),
            percentile(l, 0.95),
            percentile(l, 1.0),
            l.len()
        );
    }
    Ok(())
}

/// Scene `i` of seed `seed`, with `DISTANCE=MIN,MAX` if set.
fn scene(
    kind: SceneKind,
    robot: &footstepnet::robot::RobotConfig,
    seed: u64,
    i: u64,
) -> Result<footstepnet::scene::Scene> {
    let spread = match std::env::var("DISTANCE") {
        Ok(d) => Spread::parse_distance(&d)?,
        Err(_) => Spread::DEFAULT,
    };
    Ok(generate_spread(kind, robot, seed, i, &spread)?)
}
