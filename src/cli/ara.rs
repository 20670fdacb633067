//! `footstepnet ara`: plan with the ARA* footstep planner baseline (sets A' or B').

use super::{parse_scene, print_footsteps, SceneArgs};
use anyhow::Result;
use footstepnet::render::PlanSvg;
use footstepnet::search::lattice::{plan_ara_scene, AraPlannerConfig, FootstepSet};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

/// The options of `footstepnet ara`.
#[derive(clap::Args)]
pub struct AraArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Footstep set: A (ASIMO-based) or B (NAO-based), adapted to the robot.
    #[arg(long, default_value = "A")]
    pub set: String,
    /// Time limit, s (the paper: 10).
    #[arg(long, default_value_t = 10.0)]
    pub time_limit: f64,
    /// Write an SVG picture of the plan.
    #[arg(long)]
    pub svg: Option<PathBuf>,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// Runs `footstepnet ara`.
pub fn run(args: AraArgs) -> Result<ExitCode> {
    let AraArgs {
        scene,
        set,
        time_limit,
        svg,
        json,
    } = args;
    let set = match set.trim().to_ascii_uppercase().as_str() {
        "A" => FootstepSet::A,
        "B" => FootstepSet::B,
        other => anyhow::bail!("--set {other:?}: expected A or B"),
    };
    if !(time_limit.is_finite() && time_limit > 0.0 && time_limit <= 3600.0) {
        anyhow::bail!(
            "--time-limit must be in (0, 3600] s, got {}",
            footstepnet::error::short_number(time_limit)
        );
    }
    let sc = parse_scene(&scene, false, true)?;
    if sc.targets.len() != 1 {
        anyhow::bail!("ara takes one --target");
    }
    let target = sc.targets[0];
    let robot = sc.robot.clone();
    let mut cfg = AraPlannerConfig {
        set,
        ..AraPlannerConfig::default()
    };
    cfg.ara.time_limit = Some(Duration::from_secs_f64(time_limit));
    let scene = sc.scene(0);
    let began = std::time::Instant::now();
    let plan = plan_ara_scene(&scene, &robot, &cfg)?;
    let spent = began.elapsed().as_secs_f64();
    let failure = if spent < 0.9 * time_limit {
        format!(
            "ARA* found no plan: it stopped after {} s, before its time limit of {} s (no plan in its lattice, or its start or goal foot collides once snapped to the lattice)",
            footstepnet::error::short_number((spent * 1e3).round() / 1e3),
            footstepnet::error::short_number(time_limit)
        )
    } else {
        format!(
            "no plan found within {} s",
            footstepnet::error::short_number(time_limit)
        )
    };
    let footsteps: Vec<footstepnet::planner::Footstep> = plan.as_ref().map_or_else(
        || {
            vec![footstepnet::planner::Footstep {
                foot: sc.start.0,
                pose: sc.start.1,
            }]
        },
        |p| {
            p.footsteps
                .iter()
                .map(|&(foot, pose)| footstepnet::planner::Footstep { foot, pose })
                .collect()
        },
    );
    let mut problems = footstepnet::planner::check_scene_plan(&robot, &footsteps, &scene);
    if plan.is_none() {
        problems.push(failure.clone());
    }
    let reached = plan.is_some();
    let valid = problems.is_empty();
    if let Some(path) = &svg {
        let label = format!(
            "ARA* set {} ({} steps)",
            if matches!(set, FootstepSet::A) {
                "A"
            } else {
                "B"
            },
            footsteps.len() - 1
        );
        let text = footstepnet::render::plan_svg(
            &robot,
            &PlanSvg {
                footsteps: &footsteps,
                target: Some(target),
                obstacles: &sc.obstacles,
                polygons: &sc.polygons,
                label: &label,
                title: Some("ARA* plan"),
                ..PlanSvg::default()
            },
        );
        footstepnet::error::write_atomic(path, text.as_bytes())?;
    }
    if json {
        let v = serde_json::json!({
            "reached": reached,
            "steps": footsteps.len() - 1,
            "forecast_steps": serde_json::Value::Null,
            "footsteps": serde_json::to_value(&footsteps)?,
            "valid": valid,
            "problems": problems,
            "eps_bound": plan.as_ref().and_then(|p| p.eps_bound),
            "time_s": plan.as_ref().map(|p| p.elapsed.as_secs_f64()),
            "goal_moved_m": plan.as_ref().map(|p| p.goal_moved),
        });
        println!("{v}");
    } else {
        print_footsteps(&footsteps);
        match &plan {
            Some(p) => println!(
                "{} steps in {:.3} s (ε bound {}), plan {}",
                p.steps(),
                p.elapsed.as_secs_f64(),
                p.eps_bound.map_or("none".into(), |e| format!("{e:.1}")),
                if valid { "valid" } else { "INVALID" }
            ),
            None => println!("{failure}"),
        }
        if let Some(p) = plan.as_ref().filter(|p| p.goal_moved > 0.0) {
            println!(
                "the target overlaps {}: the plan ends {:.0} mm behind it, within the distance tolerance",
                footstepnet::scene::foot_hit(&robot, target.1, &scene.circles, &scene.polygons)
                    .unwrap_or_else(|| "an obstacle".into()),
                p.goal_moved * 1000.0
            );
        }
        for p in &problems {
            println!("problem: {p}");
        }
    }
    Ok(if valid {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
