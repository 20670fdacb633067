//! `footstepnet train`: train a TD3 model (checkpoints and resumes).

use anyhow::Result;
use std::path::PathBuf;
use std::process::ExitCode;

/// The options of `footstepnet train`.
#[derive(clap::Args)]
pub struct TrainArgs {
    /// Training config TOML (see configs/).
    #[arg(long)]
    pub config: PathBuf,
    /// Run folder (checkpoint, CSV log, curves, models).
    #[arg(long)]
    pub out: PathBuf,
    /// Continue the run in --out from its last checkpoint.
    #[arg(long)]
    pub resume: bool,
    /// Override the config's seed.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Override the config's total steps.
    #[arg(long)]
    pub steps: Option<u64>,
    /// Robot TOML file (README "Robot configuration"): replaces the config's `[robot]`
    /// table (the same as pasting the file there). The observation, the action scale and
    /// the step set of the model follow the robot.
    #[arg(long)]
    pub robot: Option<PathBuf>,
}

/// Runs `footstepnet train`.
pub fn run(args: TrainArgs) -> Result<ExitCode> {
    let TrainArgs {
        config,
        out,
        resume,
        seed,
        steps,
        robot,
    } = args;
    let mut cfg = footstepnet::rl::train::TrainConfig::from_toml_file(&config)?;
    if let Some(s) = seed {
        cfg.seed = s;
    }
    if let Some(s) = steps {
        cfg.n_timesteps = s;
    }
    if let Some(path) = &robot {
        cfg.robot = footstepnet::RobotConfig::from_toml_file(path)?;
    }
    cfg.validate()?;
    if resume && !out.join("checkpoint.safetensors").exists() {
        eprintln!(
            "note: {} holds no checkpoint.safetensors: nothing to resume, starting a new run",
            out.display()
        );
    }
    let mut obs = BarObserver::new(cfg.n_timesteps);
    let model = footstepnet::rl::train::train(&cfg, &out, resume, &mut obs)?;
    obs.bar.finish();
    if let Some(e) = &model.meta.last_evaluation {
        println!(
            "done: {} steps; last evaluation: success {:.1}%, mean steps {:.2}; models in {}",
            model.meta.training_steps,
            e.success_rate * 100.0,
            e.mean_steps,
            out.display()
        );
        if let Some(w) = e.unfit_warning() {
            eprintln!("{w}");
        }
    }
    Ok(ExitCode::SUCCESS)
}

struct BarObserver {
    bar: indicatif::ProgressBar,
}

impl BarObserver {
    fn new(total: u64) -> Self {
        let bar = indicatif::ProgressBar::new(total);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:30} {pos}/{len} steps [{elapsed_precise} < {eta_precise}] {msg}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        Self { bar }
    }
}

impl footstepnet::rl::train::TrainObserver for BarObserver {
    fn on_progress(&mut self, p: &footstepnet::rl::train::Progress) {
        self.bar.set_position(p.steps);
        self.bar.set_message(format!(
            "{:.0} steps/s, {} episodes, success {:.0}%, mean length {:.1}",
            p.steps_per_s,
            p.episodes,
            p.recent_success * 100.0,
            p.recent_length
        ));
    }
    fn on_eval(&mut self, r: &footstepnet::rl::train::EvalRecord) {
        self.bar.println(format!(
            "eval @ {} steps: success {:.1}%, collisions {:.1}%, mean steps {:.2} (SD {:.2}), critic loss {:.4}",
            r.steps,
            r.report.success_rate * 100.0,
            r.report.collision_rate * 100.0,
            r.report.mean_steps,
            r.report.sd_steps,
            r.critic_loss
        ));
    }
    fn on_resume(&mut self, steps: u64) {
        self.bar
            .println(format!("resuming from the checkpoint at {steps} steps"));
        self.bar.set_position(steps);
    }
}
