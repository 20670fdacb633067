//! `footstepnet plan`: plan footsteps with the actor (no arguments: a demo scene).

use super::{parse_scene, pose_json, print_footsteps, SceneArgs};
use anyhow::Result;
use footstepnet::render::PlanSvg;
use std::path::PathBuf;
use std::process::ExitCode;

/// The options of `footstepnet plan`.
#[derive(clap::Args)]
pub struct PlanArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Plan only H footsteps (the on-line horizon); default: until the target.
    #[arg(long)]
    pub horizon: Option<usize>,
    /// Step cap of a full roll-out.
    #[arg(long, default_value_t = 200)]
    pub max_steps: usize,
    /// Roll-outs to try: 1 is the paper's deterministic roll-out; K > 1 adds K−1
    /// perturbed ones and keeps the shortest valid plan (never longer than the
    /// deterministic one; 16 cost about 16× its microseconds).
    #[arg(long, default_value_t = 16)]
    pub rollouts: usize,
    /// Turn the collision guard off (the paper's plain roll-out): by default a step of
    /// the actor that would hit an obstacle is replaced by the clear candidate step the
    /// critic values most.
    #[arg(long)]
    pub no_guard: bool,
    /// Write an SVG picture of the plan.
    #[arg(long)]
    pub svg: Option<PathBuf>,
    /// Print step numbers in the SVG.
    #[arg(long)]
    pub numbers: bool,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// Runs `footstepnet plan`.
pub fn run(args: PlanArgs) -> Result<ExitCode> {
    let PlanArgs {
        scene,
        horizon,
        max_steps,
        rollouts,
        no_guard,
        svg,
        numbers,
        json,
    } = args;
    let sc = parse_scene(&scene, true)?;
    if sc.targets.len() != 1 {
        anyhow::bail!("plan takes one --target (use `forecast` to choose among candidates)");
    }
    let target = sc.targets[0];
    let mut planner = footstepnet::planner::Planner::new(&sc.model);
    let req = footstepnet::planner::PlanRequest {
        start: sc.start,
        target,
        obstacles: sc.obstacles.clone(),
        horizon,
        max_steps,
        rollouts,
        seed: 0,
        guard: !no_guard,
        allow_start_in_obstacle: false,
    };
    let plan = planner.plan(&req)?;
    let fc = planner.forecast(sc.start, target, &sc.obstacles);
    if let Some(path) = &svg {
        let text = footstepnet::render::plan_svg(
            planner.robot(),
            &PlanSvg {
                footsteps: &plan.footsteps,
                target: Some(target),
                obstacles: &sc.obstacles,
                numbers,
                label: &format!("FootstepNet ({} steps)", plan.steps),
                title: Some("FootstepNet plan"),
                ..PlanSvg::default()
            },
        );
        footstepnet::error::write_atomic(path, text.as_bytes())?;
    }
    if json {
        let v = serde_json::json!({
            "reached": plan.reached,
            "steps": plan.steps,
            "forecast_steps": fc.steps,
            "footsteps": plan.footsteps.iter().map(|f| serde_json::json!({"foot": f.foot, "pose": pose_json(f.pose)})).collect::<Vec<_>>(),
            "valid": plan.valid,
            "problems": plan.problems,
        });
        println!("{v}");
    } else {
        print_footsteps(&plan.footsteps);
        println!(
            "{} steps, target {}, plan {}; the critic forecast {:.1} steps",
            plan.steps,
            if plan.reached {
                "reached"
            } else {
                "not reached"
            },
            if plan.valid { "valid" } else { "INVALID" },
            fc.steps
        );
        for p in &plan.problems {
            println!("problem: {p}");
        }
        if let Some(p) = &svg {
            println!("wrote {}", p.display());
        }
    }
    Ok(if plan.valid {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
