//! Does the planner miss shorter plans round the *other* end of a wall? For each WALL
//! scene: the plan with a long budget, then the same scene with one end of the wall
//! extended by a 3 m box (so the plan must go round the other end), each end in turn;
//! a plan of a variant is valid in the original scene (it has fewer obstacles), so the
//! shortest of the three is a plan of the scene.
//!
//! ```sh
//! cargo run --release --example homotopy_probe -- 0 50 300   # seed 0, scenes 0..50, 300 ms
//! ```
use footstepnet::experiments::scenes::{generate, SceneKind};
use footstepnet::geom::{ConvexPolygon, Vec2};
use footstepnet::planner::{AnytimeOptions, Budget, Planner};
use std::time::Duration;

fn main() -> anyhow::Result<()> {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let (seed, n, ms): (u64, u64, u64) = (a[0].parse()?, a[1].parse()?, a[2].parse()?);
    let mut planner = Planner::embedded()?;
    let robot = planner.robot().clone();
    let opts = AnytimeOptions {
        budget: Budget::Time(Duration::from_millis(ms)),
        patience: 1_000_000,
        ..AnytimeOptions::default()
    };
    let (mut base_sum, mut best_sum, mut count) = (0usize, 0usize, 0u32);
    for i in 0..n {
        let s = generate(SceneKind::Wall, &robot, seed, i);
        // The wall: the chain of overlapping circles from circle 0.
        let mut k = 1;
        while k < s.circles.len() {
            let (p, q) = (&s.circles[k - 1], &s.circles[k]);
            if (p.center - q.center).norm() >= p.radius + q.radius {
                break;
            }
            k += 1;
        }
        let (c0, c1) = (&s.circles[0], &s.circles[k - 1]);
        let dir = (c1.center - c0.center).scale(1.0 / (c1.center - c0.center).norm());
        let base = planner.plan_anytime(&s, &opts)?;
        let mut best = if base.plan.valid {
            base.plan.steps
        } else {
            usize::MAX
        };
        let mut sides = Vec::new();
        for (end, out) in [(c0, dir.scale(-1.0)), (c1, dir)] {
            let nrm = Vec2::new(-out.y, out.x).scale(end.radius);
            let far = end.center + out.scale(3.0);
            let poly = ConvexPolygon::new(vec![
                end.center + nrm,
                end.center - nrm,
                far - nrm,
                far + nrm,
            ])?;
            let mut v = s.clone();
            v.polygons.push(poly);
            let p = planner.plan_anytime(&v, &opts)?;
            let ok = p.plan.valid
                && footstepnet::planner::check_scene_plan(&robot, &p.plan.footsteps, &s).is_empty();
            sides.push(if ok { p.plan.steps as i64 } else { -1 });
            if ok {
                best = best.min(p.plan.steps);
            }
        }
        if base.plan.valid && best < usize::MAX {
            count += 1;
            base_sum += base.plan.steps;
            best_sum += best;
        }
        if best < base.plan.steps {
            println!(
                "scene {i}: long budget {} steps; ends blocked {:?}: {} steps",
                base.plan.steps, sides, best
            );
        }
    }
    println!(
        "WALL s{seed}, {count} scenes, {ms} ms: long budget {:.2}, best of both ends {:.2} ({:+.2} %)",
        base_sum as f64 / f64::from(count),
        best_sum as f64 / f64::from(count),
        100.0 * (best_sum as f64 / base_sum as f64 - 1.0)
    );
    Ok(())
}
