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
    let sc = parse_scene(&scene, false, false)?;
    let mut planner = super::planner_for(sc.model_path.as_ref(), &sc.model)?;
    let robot = planner.robot().clone();
    let scenes: Vec<_> = (0..sc.targets.len()).map(|k| sc.scene(k)).collect();
    // The start and the obstacles first (their errors are no candidate's), then each
    // candidate.
    let mut shared = sc.scene(0);
    shared.target = shared.start;
    shared.validate(&robot, false)?;
    for (i, s) in scenes.iter().enumerate() {
        s.validate(&robot, false).map_err(|e| {
            anyhow::anyhow!("candidate {i} (--target number {}): {}", i + 1, e.detail())
        })?;
    }
    let fcs: Vec<footstepnet::forecast::Forecast>;
    let best;
    let methods: Vec<(&str, bool)>;
    if scenes
        .iter()
        .all(|s| planner.critic_sees(s) && !planner.start_proved_trapped(s))
    {
        let (f, b) = planner.forecast_candidates(sc.start, &sc.targets, &sc.obstacles);
        fcs = f;
        best = b;
        methods = vec![("critic", true); fcs.len()];
    } else {
        // Each as forecast_scene does; critic numbers are planned too where they would
        // stand beside plans. (The start, obstacles and candidates are checked above.)
        let (f, b) = planner.forecast_scenes(&scenes)?;
        best = b;
        // A critic forecast keeps its critic value; the other methods have none.
        fcs = f
            .iter()
            .map(|f| footstepnet::forecast::Forecast {
                steps: f.steps,
                q: f.q,
            })
            .collect();
        methods = f.iter().map(|f| (f.method, f.in_training_range)).collect();
    }
    if json {
        let num = |v: f64| {
            if v.is_finite() {
                serde_json::json!(v)
            } else {
                serde_json::Value::Null
            }
        };
        let v = serde_json::json!({
            "candidates": sc.targets.iter().zip(&fcs).zip(&methods).map(|((t, f), m)| serde_json::json!({"foot": t.0, "pose": pose_json(t.1), "forecast_steps": num(f.steps), "q": num(f.q), "method": m.0, "in_training_range": m.1})).collect::<Vec<_>>(),
            "best": best,
        });
        println!("{v}");
    } else {
        for (i, ((t, f), m)) in sc.targets.iter().zip(&fcs).zip(&methods).enumerate() {
            let what = if f.steps.is_finite() {
                format!("{:.1} steps", f.steps)
            } else {
                super::no_steps_words(m.0).to_string()
            };
            println!(
                "{}{i}: {} foot at ({:.3}, {:.3}, {:.1}°): {what} ({}{})",
                if Some(i) == best { "*" } else { " " },
                t.0,
                t.1.x,
                t.1.y,
                t.1.theta.to_degrees(),
                m.0,
                if m.1 {
                    ""
                } else {
                    "; beyond the model's training distance"
                }
            );
        }
        if let Some(b) = best {
            println!("best: candidate {b}");
        }
    }
    Ok(ExitCode::SUCCESS)
}
