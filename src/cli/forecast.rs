//! `footstepnet forecast`: forecast the steps to one or several candidate targets with the critic.

use super::{parse_scene, pose_json, SceneArgs};
use anyhow::Result;
use std::process::ExitCode;

/// The options of `footstepnet forecast`.
#[derive(clap::Args)]
pub struct ForecastArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// Runs `footstepnet forecast`.
pub fn run(args: ForecastArgs) -> Result<ExitCode> {
    let ForecastArgs { scene, json } = args;
    let sc = parse_scene(&scene, false)?;
    let mut planner = footstepnet::planner::Planner::new(&sc.model);
    let robot = planner.robot().clone();
    for (i, t) in sc.targets.iter().enumerate() {
        for o in &sc.obstacles {
            if footstepnet::env::target_blocked(t.1, &robot, o) {
                anyhow::bail!("--target {i} overlaps an obstacle");
            }
        }
    }
    for o in &sc.obstacles {
        if footstepnet::geom::foot_collides(
            sc.start.1,
            robot.foot_length,
            robot.foot_width,
            o,
            footstepnet::CollisionModel::Exact,
        ) {
            anyhow::bail!("the start foot overlaps an obstacle");
        }
    }
    let (fcs, best) = planner.forecast_candidates(sc.start, &sc.targets, &sc.obstacles);
    if json {
        let v = serde_json::json!({
            "candidates": sc.targets.iter().zip(&fcs).map(|(t, f)| serde_json::json!({"foot": t.0, "pose": pose_json(t.1), "forecast_steps": f.steps, "q": f.q})).collect::<Vec<_>>(),
            "best": best,
        });
        println!("{v}");
    } else {
        for (i, (t, f)) in sc.targets.iter().zip(&fcs).enumerate() {
            println!(
                "{}{i}: {} foot at ({:.3}, {:.3}, {:.1}°): {:.1} steps",
                if Some(i) == best { "*" } else { " " },
                t.0,
                t.1.x,
                t.1.y,
                t.1.theta.to_degrees(),
                f.steps
            );
        }
        if let Some(b) = best {
            println!("best: candidate {b}");
        }
    }
    Ok(ExitCode::SUCCESS)
}
