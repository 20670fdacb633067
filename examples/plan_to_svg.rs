//! Plan around an obstacle and write the figure. `cargo run --release --example plan_to_svg -- out.svg`
use footstepnet::model::Model;
use footstepnet::planner::{PlanRequest, Planner};
use footstepnet::{Circle, Foot, Pose2};

fn main() -> footstepnet::Result<()> {
    let path = std::env::args().nth(1).unwrap_or_else(|| "plan.svg".into());
    let mut planner = Planner::new(&Model::embedded()?);
    let mut req = PlanRequest::new(
        (Foot::Right, Pose2::new(-1.5, -0.2, 0.3)),
        (Foot::Left, Pose2::new(0.2, 0.3, 1.2)),
    );
    req.obstacles.push(Circle::new(-0.6, 0.05, 0.2));
    let plan = planner.plan(&req)?;
    let svg = footstepnet::render::plan_svg(
        planner.robot(),
        &plan.footsteps,
        Some(req.target),
        &req.obstacles,
        &[],
        true,
        &format!("FootstepNet ({} steps)", plan.steps),
        Some("plan_to_svg example".into()),
    );
    footstepnet::error::write_atomic(std::path::Path::new(&path), svg.as_bytes())?;
    println!("{} steps, valid: {}; wrote {path}", plan.steps, plan.valid);
    Ok(())
}
