//! `footstepnet calibrate`: fit the forecast calibration of a model on roll-outs and store it in its model.json.

use anyhow::{Context, Result};
use std::path::PathBuf;
use std::process::ExitCode;

/// The options of `footstepnet calibrate`.
#[derive(clap::Args)]
pub struct CalibrateArgs {
    /// Model folder (rewritten in place, atomically).
    #[arg(long)]
    pub model: PathBuf,
    /// Roll-outs to fit on.
    #[arg(long, default_value_t = 2000)]
    pub episodes: usize,
    /// Seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

/// Runs `footstepnet calibrate`.
pub fn run(args: CalibrateArgs) -> Result<ExitCode> {
    let CalibrateArgs {
        model,
        episodes,
        seed,
    } = args;
    let mut m = footstepnet::model::Model::load(&model)
        .with_context(|| format!("loading the model {}", model.display()))?;
    let r = footstepnet::forecast::calibrate(&m, episodes, seed)?;
    m.meta.forecast_calibration = Some(r.calibration);
    m.save(&model)?;
    println!(
        "calibration k = {:.4}, c = {:.3} on {} roll-outs: mean relative error {:.2} % -> {:.2} %; saved in {}",
        r.calibration[0],
        r.calibration[1],
        r.episodes,
        r.relative_error_before * 100.0,
        r.relative_error_after * 100.0,
        model.display()
    );
    if let Some(w) = r.few_successes_warning() {
        eprintln!("{w}");
    }
    Ok(ExitCode::SUCCESS)
}
