//! `footstepnet export`: export a model's actor and critic as ONNX files (ONNX Runtime, OpenVINO).

use super::load_model;
use anyhow::{Context, Result};
use std::path::PathBuf;
use std::process::ExitCode;

/// The options of `footstepnet export`.
#[derive(clap::Args)]
pub struct ExportArgs {
    /// Output folder: actor.onnx, critic.onnx, reference.json.
    #[arg(long)]
    pub onnx: PathBuf,
    /// Model folder (default: the embedded model).
    #[arg(long)]
    pub model: Option<PathBuf>,
}

/// Runs `footstepnet export`.
pub fn run(args: ExportArgs) -> Result<ExitCode> {
    let ExportArgs { onnx, model } = args;
    let m = load_model(model.as_ref())?;
    footstepnet::export::onnx::write_onnx_dir(&onnx, &m.actor, &m.critic1, m.meta.action_scale)
        .with_context(|| format!("writing {}", onnx.display()))?;
    println!(
        "wrote {0}/actor.onnx (obs[batch,8] -> action, action_physical), {0}/critic.onnx (obs, action -> q) and {0}/reference.json; check with: python3 scripts/onnx_check.py {0}",
        onnx.display()
    );
    if m.meta.feasible_actions && !m.meta.robot.step_set.is_default() {
        println!(
            "note: this model's critic was trained on actions projected onto the robot's step set ({:?}): before feeding actor.onnx's `action` to critic.onnx, replace it by its Euclidean projection onto that set in scaled units (footstepnet::stepset::StepGeometry::project_scaled); the action scale is {:?}",
            m.meta.robot.step_set, m.meta.action_scale,
        );
    } else if m.meta.feasible_actions {
        println!(
            "note: this model's critic was trained on actions projected onto the feasible ellipsoid: before feeding actor.onnx's `action` to critic.onnx, divide it by its ellipsoid norm sqrt((x/a)^2 + y^2 + theta^2), a = {:.4} for x >= 0 and {:.4} for x < 0 (scaled units), when that exceeds 1",
            m.meta.robot.max_forward / m.meta.action_scale[0],
            m.meta.robot.max_backward / m.meta.action_scale[0],
        );
    }
    Ok(ExitCode::SUCCESS)
}
