//! Runs the proofs of `footstepnet::planner::certify` (a trapped start, a target that
//! cannot be stepped onto) on generated scenes: what they conclude and how long they take.
//!
//! ```sh
//! cargo run --release --example proof_probe -- FO 8 100          # seeds 0..8, scenes 0..100
//! MODEL=models/nao-like cargo run --release --example proof_probe -- CLUTTER 8 100
//! ```
use footstepnet::experiments::scenes::{generate, SceneKind};
use footstepnet::planner::certify::{prove_first_step, prove_stance, Proof};
use footstepnet::planner::Planner;
use std::time::Instant;
fn main() -> anyhow::Result<()> {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let planner = match std::env::var("MODEL") {
        Ok(d) => Planner::load(std::path::Path::new(&d))?,
        Err(_) => Planner::embedded()?,
    };
    let robot = planner.robot().clone();
    let kind = SceneKind::parse(&a[0])?;
    let g = footstepnet::stepset::StepGeometry::new(&robot);
    let (seeds, n): (u64, u64) = (a[1].parse()?, a[2].parse()?);
    let (mut t1s, mut t2s) = (Vec::new(), Vec::new());
    let mut counts = std::collections::HashMap::new();
    for seed in 0..seeds {
        for i in 0..n {
            let s = generate(kind, &robot, seed, i);
            let t = Instant::now();
            let p1 = prove_first_step(&robot, &g, &s);
            t1s.push(t.elapsed().as_secs_f64() * 1e3);
            let t = Instant::now();
            let p2 = prove_stance(&robot, &g, &s);
            t2s.push(t.elapsed().as_secs_f64() * 1e3);
            *counts.entry(format!("{p1:?}/{p2:?}")).or_insert(0) += 1;
            if p1 != Proof::Open || p2 != Proof::Open {
                println!("seed {seed} scene {i}: first step {p1:?}, stance {p2:?}");
            }
        }
    }
    for v in [&mut t1s, &mut t2s] {
        v.sort_by(f64::total_cmp);
    }
    let q = |v: &Vec<f64>, p: f64| v[((v.len() - 1) as f64 * p) as usize];
    println!("{counts:?}\nfirst step ms p50 {:.4} p99 {:.4} max {:.3}; stance ms p50 {:.4} p99 {:.4} max {:.3}", q(&t1s,0.5), q(&t1s,0.99), q(&t1s,1.0), q(&t2s,0.5), q(&t2s,0.99), q(&t2s,1.0));
    Ok(())
}
