//! Issue 9 item 3: does a model that sees several obstacles plan or forecast better?
//!
//! For each model given and each situation, on the same generated scenes
//! (`experiments::scenes::generate(kind, robot, seed, i)`, `i < N`):
//! * the actor's plain roll-out (no guard), the guarded roll-out (1 and 16 roll-outs:
//!   `Planner::plan` with `PlanRequest::from_scene`): valid %, collision % (a footstep on
//!   an obstacle), mean steps of the valid plans, and mean steps on the scenes every model
//!   solved;
//! * the anytime planner (`Planner::plan_anytime`, default options): valid %, mean steps
//!   on the commonly solved scenes, p50 / p95 latency;
//! * the critic's forecast (`Planner::forecast` on all circles) against the best valid
//!   anytime plan of any model (the same truth for every model): MAE, mean signed error.
//!
//! ```sh
//! cargo run --release --example obstacle_view -- --scenes 200 --seed 9031 \
//!     --situations CLUTTER,WALL,NO,FO models/default models/clutter
//! ```

use footstepnet::experiments::scenes::{generate, SceneKind};
use footstepnet::model::Model;
use footstepnet::planner::{AnytimeOptions, PlanRequest, Planner};
use std::time::Instant;

#[derive(Default, Clone)]
struct Tally {
    valid: Vec<bool>,
    collided: Vec<bool>,
    steps: Vec<usize>,
}

impl Tally {
    fn push(&mut self, p: &footstepnet::planner::Plan) {
        self.valid.push(p.valid);
        self.collided
            .push(p.problems.iter().any(|s| s.contains("collides with")));
        self.steps.push(p.steps);
    }
}

fn pct(v: &[bool]) -> f64 {
    100.0 * v.iter().filter(|b| **b).count() as f64 / v.len().max(1) as f64
}

fn mean_where(steps: &[usize], keep: &[bool]) -> f64 {
    let v: Vec<f64> = steps
        .iter()
        .zip(keep)
        .filter(|(_, k)| **k)
        .map(|(s, _)| *s as f64)
        .collect();
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

fn quantile(mut v: Vec<f64>, q: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * q).round() as usize]
}

type Res<T> = Result<T, Box<dyn std::error::Error>>;

fn main() -> Res<()> {
    let mut args = std::env::args().skip(1);
    let (mut n, mut seed) = (200usize, 9031u64);
    let mut kinds = vec!["CLUTTER", "WALL", "NO", "FO"]
        .into_iter()
        .map(String::from)
        .collect::<Vec<_>>();
    let mut dirs = Vec::new();
    while let Some(a) = args.next() {
        match a.as_str() {
            "--scenes" => n = args.next().unwrap_or_default().parse()?,
            "--seed" => seed = args.next().unwrap_or_default().parse()?,
            "--situations" => {
                kinds = args
                    .next()
                    .unwrap_or_default()
                    .split(',')
                    .map(String::from)
                    .collect();
            }
            d => dirs.push(d.to_string()),
        }
    }
    if dirs.is_empty() {
        return Err("give one or more model folders".into());
    }
    let models: Vec<(String, Model)> = dirs
        .iter()
        .map(|d| Ok((d.clone(), Model::load(std::path::Path::new(d))?)))
        .collect::<Res<_>>()?;
    let robot = models[0].1.meta.robot.clone();
    println!("scenes per situation: {n}, seed {seed}");
    for k in &kinds {
        let kind = SceneKind::parse(k)?;
        let scenes: Vec<_> = (0..n as u64)
            .map(|i| generate(kind, &robot, seed, i))
            .collect();
        // Per model: plain, guarded 1, guarded 16, anytime (+ latency), forecasts.
        let mut res = Vec::new();
        for (_, m) in &models {
            let mut p = Planner::new(m);
            let (mut plain, mut g1, mut g16, mut any) = (
                Tally::default(),
                Tally::default(),
                Tally::default(),
                Tally::default(),
            );
            let mut ms = Vec::new();
            let mut fc = Vec::new();
            for (i, s) in scenes.iter().enumerate() {
                let mut req = PlanRequest::from_scene(s);
                req.guard = false;
                plain.push(&p.plan(&req)?);
                req.guard = true;
                g1.push(&p.plan(&req)?);
                req.rollouts = 16;
                req.seed = i as u64;
                g16.push(&p.plan(&req)?);
                let t = Instant::now();
                let a = p.plan_anytime(s, &AnytimeOptions::default())?;
                ms.push(t.elapsed().as_secs_f64() * 1e3);
                any.push(&a.plan);
                fc.push(p.forecast(s.start, s.target, &s.circles).steps);
            }
            res.push((plain, g1, g16, any, ms, fc));
        }
        let all = |f: &dyn Fn(usize) -> bool| (0..n).map(f).collect::<Vec<bool>>();
        println!("\n## {k}");
        println!(
            "| model | view | plain valid % / coll % | guard×1 valid % / coll % | guard×16 valid % / coll % | guard×1 steps (common) | guard×16 steps (common) | anytime valid % | anytime steps (common) | anytime p50 / p95 ms | forecast MAE / bias (n) |"
        );
        println!("|---|---|---|---|---|---|---|---|---|---|---|");
        let common1 = all(&|i| res.iter().all(|r| r.1.valid[i]));
        let common16 = all(&|i| res.iter().all(|r| r.2.valid[i]));
        let common_any = all(&|i| res.iter().all(|r| r.3.valid[i]));
        let truth: Vec<Option<usize>> = (0..n)
            .map(|i| {
                res.iter()
                    .filter(|r| r.3.valid[i])
                    .map(|r| r.3.steps[i])
                    .min()
            })
            .collect();
        for ((name, m), (plain, g1, g16, any, ms, fc)) in models.iter().zip(&res) {
            let errs: Vec<f64> = (0..n)
                .filter_map(|i| truth[i].map(|t| fc[i] - t as f64))
                .filter(|e| e.is_finite())
                .collect();
            let mae = errs.iter().map(|e| e.abs()).sum::<f64>() / errs.len().max(1) as f64;
            let bias = errs.iter().sum::<f64>() / errs.len().max(1) as f64;
            println!(
                "| {name} | {} | {:.1} / {:.1} | {:.1} / {:.1} | {:.1} / {:.1} | {:.2} ({}) | {:.2} ({}) | {:.1} | {:.2} ({}) | {:.2} / {:.2} | {:.2} / {:+.2} ({}) |",
                m.view_obstacles(),
                pct(&plain.valid),
                pct(&plain.collided),
                pct(&g1.valid),
                pct(&g1.collided),
                pct(&g16.valid),
                pct(&g16.collided),
                mean_where(&g1.steps, &common1),
                common1.iter().filter(|b| **b).count(),
                mean_where(&g16.steps, &common16),
                common16.iter().filter(|b| **b).count(),
                pct(&any.valid),
                mean_where(&any.steps, &common_any),
                common_any.iter().filter(|b| **b).count(),
                quantile(ms.clone(), 0.5),
                quantile(ms.clone(), 0.95),
                mae,
                bias,
                errs.len(),
            );
        }
    }
    Ok(())
}
