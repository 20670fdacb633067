//! `footstepnet eval`: evaluate a model: success, collision and truncation rates, steps.

use super::{load_model, scene};
use anyhow::{Context, Result};
use std::path::PathBuf;
use std::process::ExitCode;

/// The options of `footstepnet eval`.
#[derive(clap::Args)]
pub struct EvalArgs {
    /// Model folder (default: the embedded model).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Robot TOML file: the model must have been trained for it (checked); the episodes
    /// are always the model's robot's. Without --robot, whatever robot the model is for.
    #[arg(long)]
    pub robot: Option<PathBuf>,
    /// Scene preset.
    #[arg(long, default_value = "any")]
    pub preset: String,
    /// Fix the obstacle radius, m (scenes with an obstacle).
    #[arg(long)]
    pub obstacle_radius: Option<f64>,
    /// Foot-obstacle test of the actor's evaluation: exact (default) or corners (with
    /// --rollouts the planner is evaluated, always with the exact test).
    #[arg(long, default_value = "exact")]
    pub collision: String,
    /// Episodes.
    #[arg(long, default_value_t = 1000)]
    pub episodes: usize,
    /// First episode seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Evaluate the planner with K roll-outs per episode (shortest valid kept) and its
    /// collision guard instead of the actor alone (exact collision test).
    #[arg(long)]
    pub rollouts: Option<usize>,
    /// With --rollouts: turn the planner's collision guard off.
    #[arg(long, requires = "rollouts")]
    pub no_guard: bool,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// Runs `footstepnet eval`.
pub fn run(args: EvalArgs) -> Result<ExitCode> {
    let EvalArgs {
        model,
        robot,
        preset,
        obstacle_radius,
        collision,
        episodes,
        seed,
        rollouts,
        no_guard,
        json,
    } = args;
    let m = load_model(model.as_ref())?;
    if let Some(r) = &robot {
        let robot =
            footstepnet::RobotConfig::from_toml_file(r).context("reading the robot file")?;
        m.check_robot(&robot)?;
    }
    let mut cfg = scene(&preset, &collision, None)?;
    cfg.set_robot(m.meta.robot.clone());
    footstepnet::eval::check_episodes("--episodes", episodes)?;
    let opts = footstepnet::env::ResetOptions {
        obstacle_radius,
        ..Default::default()
    };
    if rollouts.is_some() && collision != "exact" {
        anyhow::bail!(
            "--collision {collision} applies to the actor's evaluation: the planner (--rollouts) is evaluated with the exact test"
        );
    }
    let (r, _) = if let Some(k) = rollouts {
        let mut planner = footstepnet::planner::Planner::new(&m);
        footstepnet::eval::evaluate_planner(
            &cfg,
            &opts,
            episodes,
            seed,
            &mut planner,
            k,
            !no_guard,
        )?
    } else {
        let mut scratch = Vec::new();
        footstepnet::eval::evaluate(&cfg, &opts, episodes, seed, |o| {
            m.policy_action(o, &mut scratch)
        })?
    };
    if json {
        println!("{}", serde_json::to_string(&r)?);
    } else {
        println!("episodes         {}", r.episodes);
        println!("success rate     {:.2} %", r.success_rate * 100.0);
        println!("collision rate   {:.2} %", r.collision_rate * 100.0);
        println!("truncation rate  {:.2} %", r.truncation_rate * 100.0);
        println!(
            "steps (success)  {:.2} mean, {:.2} SD",
            r.mean_steps, r.sd_steps
        );
        if r.start_overlap_rate > 0.0 {
            println!(
                "start in obstacle {:.2} % of episodes; success over the others {:.2} %",
                r.start_overlap_rate * 100.0,
                r.clear_start_success_rate * 100.0
            );
            println!(
                "trapped starts   {:.2} % (every first step collides: success ≤ {:.2} % for any policy)",
                r.trapped_start_rate * 100.0,
                (1.0 - r.trapped_start_rate) * 100.0
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}
