//! Pick the cheapest of several kick positions around a ball with the critic, then plan to
//! it (the paper's Fig. 1). `cargo run --release --example forecast_candidates`
use footstepnet::model::Model;
use footstepnet::planner::{PlanRequest, Planner};
use footstepnet::{Circle, Foot, Pose2};

fn main() -> footstepnet::Result<()> {
    let mut planner = Planner::new(&Model::embedded()?);
    let ball = Circle::new(0.3, 0.0, 0.1);
    let start = (Foot::Left, Pose2::new(-0.8, 0.9, -1.2));
    // Four positions 0.3 m from the ball, facing it.
    let candidates: Vec<(Foot, Pose2)> = (0..4)
        .map(|k| {
            let phi = f64::from(k) * std::f64::consts::FRAC_PI_2;
            (
                Foot::Right,
                Pose2::new(0.3 - 0.3 * phi.cos(), -0.3 * phi.sin(), phi),
            )
        })
        .collect();
    let (forecasts, best) = planner.forecast_candidates(start, &candidates, &[ball]);
    for (i, (c, f)) in candidates.iter().zip(&forecasts).enumerate() {
        let mut req = PlanRequest::new(start, *c);
        req.obstacles.push(ball);
        let plan = planner.plan(&req)?;
        println!(
            "candidate {i} at ({:.2}, {:.2}, {:.0}°): forecast {:.1} steps, roll-out {} steps{}",
            c.1.x,
            c.1.y,
            c.1.theta.to_degrees(),
            f.steps,
            plan.steps,
            if Some(i) == best { "  <- chosen" } else { "" }
        );
    }
    Ok(())
}
