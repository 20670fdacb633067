//! `footstepnet bench`: measure the hot paths on this machine.

use super::load_model;
use anyhow::Result;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

/// The options of `footstepnet bench`.
#[derive(clap::Args)]
pub struct BenchArgs {
    /// Model folder whose inference and TD3 step to time (default: the embedded model)
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Seconds per measurement.
    #[arg(long, default_value_t = 1.0)]
    pub seconds: f64,
}

/// Runs `footstepnet bench`.
pub fn run(args: BenchArgs) -> Result<ExitCode> {
    let BenchArgs {
        model,
        json,
        seconds,
    } = args;
    if !(seconds.is_finite() && seconds > 0.0 && seconds <= 600.0) {
        anyhow::bail!(
            "--seconds must be in (0, 600], got {}",
            footstepnet::error::short_number(seconds)
        );
    }
    let d = Duration::from_secs_f64(seconds);
    let mut results: Vec<(&str, f64, &str)> = Vec::new();
    results.push((
        "env_steps_per_s",
        footstepnet::bench::env_steps_per_s(d),
        "steps/s",
    ));
    let model_path = model;
    let model = load_model(model_path.as_ref())?;
    let [actor, fc, plan, batch] = footstepnet::bench::inference_us(&model, d);
    results.push(("actor_us", actor, "µs"));
    results.push(("forecast_us", fc, "µs"));
    results.push(("plan_h5_us", plan, "µs"));
    let mut planner = super::planner_for(model_path.as_ref(), &model)?;
    let [no95, first95, wall50, wall95] = footstepnet::bench::anytime_latency_ms(&mut planner);
    results.push(("plan_no_ms_p95", no95, "ms"));
    results.push(("plan_no_first_valid_ms_p95", first95, "ms"));
    results.push(("plan_wall_ms_p50", wall50, "ms"));
    results.push(("plan_wall_ms_p95", wall95, "ms"));
    results.push(("forecast_batch64_us_per_target", batch, "µs"));
    results.push((
        "td3_step_ms",
        footstepnet::bench::td3_step_ms(&[400, 300], &[400, 300], d),
        "ms (batch 256, 400-300)",
    ));
    results.push((
        "td3_step_ms_default_model_size",
        footstepnet::bench::td3_step_ms(&model.meta.actor.hidden, &model.meta.critic.hidden, d),
        "ms (batch 256, the model's sizes)",
    ));
    if json {
        let map: serde_json::Map<String, serde_json::Value> = results
            .iter()
            .map(|(k, v, _)| ((*k).to_string(), serde_json::json!(v)))
            .collect();
        println!("{}", serde_json::Value::Object(map));
    } else {
        println!("{:<40} {:>16}  unit", "measurement", "value");
        for (k, v, unit) in results {
            println!("{k:<40} {v:>16.3}  {unit}");
        }
    }
    Ok(ExitCode::SUCCESS)
}
