//! The training loop: collect with exploration noise, train TD3, evaluate on a fixed set of
//! episodes, log CSV, checkpoint atomically, resume.
//!
//! A run folder holds `config.toml` (the training config), `progress.csv` (one row per
//! evaluation), `checkpoint.safetensors` (weights, optimiser states, replay buffer, random
//! states, counters; one file, replaced atomically), `model/` (the latest evaluated model),
//! `best/` (the best evaluated model: highest success rate, then fewest mean steps),
//! `snapshots/STEPS/` (the model at every evaluation, about 64 KB each, for choosing one
//! on other scenes afterwards) and `curves.svg`. Models are calibrated for forecasting at
//! each evaluation ([`crate::forecast::calibrate`], 600 roll-outs).
//! On `--resume` training continues from the checkpoint exactly as the uninterrupted run
//! would have (bit-identical weights): the checkpoint also holds the episodes in progress
//! and every environment's random stream, the gradient steps owed, and floats as their bit
//! patterns. Evaluation rows logged after the checkpoint are dropped and redone.

use super::replay::{Batch, ReplayBuffer};
use super::td3::{Td3, Td3Config, TrainFreqUnit};
use crate::env::{
    EnvConfig, ObstacleConfig, ResetOptions, RewardConfig, VecEnv, VecEnvState, ACTION_DIM,
};
use crate::error::{check_positive, write_atomic, Error, Result};
use crate::eval::{evaluate, EvalReport};
use crate::geom::{CollisionModel, Real};
use crate::model::{push_mlp, read_mlp, Model};
use crate::nn::adam::Adam;
use crate::nn::mlp::{Mlp, MlpConfig};
use crate::robot::RobotConfig;
use crate::tensors::{NamedTensor, TensorFile};
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, StandardNormal};
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::Path;
use std::time::Instant;

/// A training run's configuration (the `train --config` TOML).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrainConfig {
    /// Scene preset to train on (see [`crate::env::PRESETS`]).
    pub env: String,
    /// Collision model during training.
    pub collision: CollisionModel,
    /// The robot (default Sigmaban).
    pub robot: RobotConfig,
    /// The reward, replacing the scene's (`None`: the preset's, i.e. the paper's).
    pub reward: Option<RewardConfig>,
    /// The obstacle distribution, replacing the preset's or adding one to a scene without
    /// (`None`: the preset's), e.g. to
    /// train for another obstacle size or add [`ObstaclePlacement::AroundStart`] starts
    /// (`[obstacle]` table, same fields as the model file's `env.obstacle`).
    ///
    /// [`ObstaclePlacement::AroundStart`]: crate::env::ObstaclePlacement::AroundStart
    pub obstacle: Option<ObstacleConfig>,
    /// The episodes' time limit in steps, replacing the preset's (`None`: the preset's,
    /// grown for a robot with shorter forward steps, [`EnvConfig::set_robot`]). Rotation
    /// limits do not enter that scaling: raise this for a robot that turns much slower
    /// than Sigmaban's 20° per step.
    pub max_episode_steps: Option<u32>,
    /// Parallel environments collecting experience.
    pub n_envs: usize,
    /// Total environment steps (the schedules' horizon).
    pub n_timesteps: u64,
    /// Seed of everything.
    pub seed: u64,
    /// Evaluate every this many steps.
    pub eval_freq: u64,
    /// Episodes per evaluation (a fixed set: seeds `eval_seed..`).
    pub eval_episodes: usize,
    /// First seed of the evaluation episodes.
    pub eval_seed: u64,
    /// Checkpoint every this many steps.
    pub checkpoint_freq: u64,
    /// Obstacles the policy sees (1: the paper's 8-float observation; up to
    /// [`crate::env::obs::MAX_VIEW`]: the nearest ones, [`crate::env::obs::encode_view`]).
    /// The model's observation layout records it.
    pub view_obstacles: usize,
    /// Start from this model's networks instead of random ones (`None`: random). It must
    /// have the config's hidden sizes and robot and see at most `view_obstacles`
    /// obstacles; its first layers are widened with zero weights for the further
    /// obstacles, so training starts from exactly its policy and values (e.g. the paper's
    /// 8-float model fine-tuned to see three obstacles). Optimiser states start fresh.
    pub init_model: Option<std::path::PathBuf>,
    /// TD3 hyperparameters.
    pub td3: Td3Config,
}

impl Default for TrainConfig {
    fn default() -> Self {
        Self {
            env: "general".into(),
            collision: CollisionModel::Exact,
            robot: RobotConfig::default(),
            reward: None,
            obstacle: None,
            max_episode_steps: None,
            n_envs: 1,
            n_timesteps: 10_000_000,
            seed: 0,
            eval_freq: 50_000,
            eval_episodes: 300,
            eval_seed: 1_000_000,
            checkpoint_freq: 100_000,
            view_obstacles: 1,
            init_model: None,
            td3: Td3Config::default(),
        }
    }
}

impl TrainConfig {
    /// Reads a TOML config and validates it.
    ///
    /// # Errors
    /// [`Error::Io`], [`Error::Format`] (malformed TOML, unknown key), or
    /// [`Error::InvalidConfig`] naming the field.
    pub fn from_toml_file(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let c: TrainConfig = toml::from_str(&text).map_err(|e| Error::Format {
            path: path.to_owned(),
            reason: e.to_string(),
        })?;
        c.validate()?;
        Ok(c)
    }

    /// The scene this config trains on.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for an unknown preset.
    pub fn env_config(&self) -> Result<EnvConfig> {
        let mut e =
            EnvConfig::preset(&self.env).map_err(|err| Error::config("env", err.to_string()))?;
        e.collision = self.collision;
        e.set_robot(self.robot.clone());
        if let Some(r) = &self.reward {
            e.reward = r.clone();
        }
        if let Some(o) = &self.obstacle {
            e.obstacle = Some(o.clone());
        }
        if let Some(m) = self.max_episode_steps {
            e.max_episode_steps = Some(m);
        }
        Ok(e)
    }

    /// Checks every field before any work starts.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] naming the field.
    pub fn validate(&self) -> Result<()> {
        self.env_config()?.validate()?;
        self.td3.validate()?;
        if self.n_envs == 0 || self.n_envs > 1024 {
            return Err(Error::config("n_envs", "must be in 1..=1024"));
        }
        // The checkpoint is TOML, whose integers are signed 64-bit: a larger seed would
        // fail the first checkpoint, after the run folder was made.
        if i64::try_from(self.seed).is_err() {
            return Err(Error::config(
                "seed",
                format!("must be below 2^63, got {}", self.seed),
            ));
        }
        for (n, v) in [
            ("n_timesteps", self.n_timesteps),
            ("eval_freq", self.eval_freq),
            ("checkpoint_freq", self.checkpoint_freq),
        ] {
            check_positive(n, v as f64)?;
        }
        if self.eval_episodes == 0 {
            return Err(Error::config("eval_episodes", "must be >= 1"));
        }
        if !(1..=crate::env::obs::MAX_VIEW).contains(&self.view_obstacles) {
            return Err(Error::config(
                "view_obstacles",
                format!(
                    "must be in 1..={}, got {}",
                    crate::env::obs::MAX_VIEW,
                    self.view_obstacles
                ),
            ));
        }
        Ok(())
    }
}

/// A snapshot of training progress, reported often.
#[derive(Debug, Clone, PartialEq)]
pub struct Progress {
    /// Environment steps so far.
    pub steps: u64,
    /// Total planned.
    pub total: u64,
    /// Episodes finished.
    pub episodes: u64,
    /// Success rate over the last 100 episodes.
    pub recent_success: Real,
    /// Mean episode length over the last 100 episodes.
    pub recent_length: Real,
    /// Steps per second since this process started.
    pub steps_per_s: Real,
}

/// One evaluation row (a line of `progress.csv`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EvalRecord {
    /// Environment steps.
    pub steps: u64,
    /// Training wall time so far, s (summed over resumed runs).
    pub wall_s: Real,
    /// The evaluation.
    pub report: EvalReport,
    /// Mean critic loss since the previous evaluation.
    pub critic_loss: Real,
    /// Learning rate now.
    pub learning_rate: Real,
    /// Exploration noise std now.
    pub noise_std: Real,
}

/// Receives training events; every method defaults to doing nothing.
pub trait TrainObserver {
    /// Called every few thousand steps.
    fn on_progress(&mut self, _p: &Progress) {}
    /// Called after each evaluation.
    fn on_eval(&mut self, _r: &EvalRecord) {}
    /// Called after each checkpoint.
    fn on_checkpoint(&mut self, _steps: u64) {}
    /// Called once when resuming from a checkpoint.
    fn on_resume(&mut self, _steps: u64) {}
}

/// An observer that ignores everything.
pub struct NoObserver;
impl TrainObserver for NoObserver {}

struct Counters {
    steps: u64,
    episodes: u64,
    wall_s: f64,
    best: Option<(Real, Real)>,
}

const CSV_HEADER: &str = "steps,wall_s,episodes,success_rate,collision_rate,truncation_rate,mean_steps,sd_steps,critic_loss,learning_rate,noise_std";

/// Exclusive use of a run folder by one training process: `DIR/train.lock` holds the
/// owner's process id, is created atomically and removed when the run ends. A lock whose
/// process is gone (a killed run; checked through `/proc` on Linux) is taken over.
struct RunLock {
    path: std::path::PathBuf,
}

impl RunLock {
    fn acquire(dir: &Path) -> Result<Self> {
        use std::io::Write;
        let path = dir.join("train.lock");
        for _ in 0..2 {
            match std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&path)
            {
                Ok(mut f) => {
                    write!(f, "{}", std::process::id()).map_err(|e| Error::io(&path, e))?;
                    return Ok(Self { path });
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let pid = std::fs::read_to_string(&path).unwrap_or_default();
                    let pid = pid.trim();
                    let alive = !pid.is_empty()
                        && (!Path::new("/proc/self").exists()
                            || Path::new("/proc").join(pid).exists());
                    if alive {
                        return Err(Error::Checkpoint(format!(
                            "{} is in use by another training process (pid {pid}); wait for it, or delete {} if no such process runs",
                            dir.display(),
                            path.display()
                        )));
                    }
                    // Stale: its process is gone.
                    std::fs::remove_file(&path).map_err(|e| Error::io(&path, e))?;
                }
                Err(e) => return Err(Error::io(&path, e)),
            }
        }
        Err(Error::Checkpoint(format!(
            "could not take {}",
            path.display()
        )))
    }
}

impl Drop for RunLock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

/// Trains (or resumes) a run in `out`.
///
/// # Errors
/// Config errors before any work starts; [`Error::Io`] when the folder is not writable;
/// [`Error::Checkpoint`] when `resume` finds an unusable checkpoint or a different config.
pub fn train(
    config: &TrainConfig,
    out: &Path,
    resume: bool,
    observer: &mut dyn TrainObserver,
) -> Result<Model> {
    config.validate()?;
    let env_cfg = config.env_config()?;
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    let _lock = RunLock::acquire(out)?;
    let ckpt_path = out.join("checkpoint.safetensors");
    let cfg_path = out.join("config.toml");
    let csv_path = out.join("progress.csv");
    let cfg_text = toml::to_string(config).map_err(|e| Error::Checkpoint(e.to_string()))?;

    let mut rng = Xoshiro256PlusPlus::seed_from_u64(config.seed);
    let view = config.view_obstacles;
    let od = crate::env::obs::obs_dim(view);
    let mut td3 = config.td3.init_with_obs_dim(&mut rng, od)?;
    if let Some(path) = &config.init_model {
        td3 = widened_start(config, path, od)?;
    }
    if config.td3.feasible_actions {
        td3.feasible = Some(super::td3::FeasibleSet::of_robot(&env_cfg.robot));
    }
    let mut buffer = ReplayBuffer::with_obs_dim(config.td3.buffer_size, od);
    let mut venv = VecEnv::with_view(&env_cfg, config.n_envs, config.seed.wrapping_add(1), view)?;
    let mut c = Counters {
        steps: 0,
        episodes: 0,
        wall_s: 0.0,
        best: None,
    };
    let mut resumed: Option<LoopState> = None;
    if resume && ckpt_path.exists() {
        let saved = std::fs::read_to_string(&cfg_path).map_err(|e| Error::io(&cfg_path, e))?;
        let saved: TrainConfig = toml::from_str(&saved)
            .map_err(|e| Error::Checkpoint(format!("{}: {e}", cfg_path.display())))?;
        if &saved != config {
            return Err(Error::Checkpoint(format!(
                "{} was made with another config; resume with the same config or use a new --out",
                out.display()
            )));
        }
        let state = load_checkpoint(&ckpt_path, &mut td3, &mut buffer, &mut rng, &mut c)?;
        match state {
            Some(l) => {
                venv.restore(&l.envs)
                    .map_err(|e| Error::Checkpoint(format!("{}: {e}", ckpt_path.display())))?;
                resumed = Some(l);
            }
            // A checkpoint of an older version: fresh episodes, from a stream that depends
            // on where we resume.
            None => {
                venv = VecEnv::with_view(
                    &env_cfg,
                    config.n_envs,
                    config.seed ^ c.steps.wrapping_mul(0x9E37_79B9),
                    view,
                )?;
            }
        }
        truncate_csv(&csv_path, c.steps)?;
        observer.on_resume(c.steps);
    } else {
        if ckpt_path.exists() {
            return Err(Error::Checkpoint(format!(
                "{} already holds a run; pass --resume to continue it or choose another --out",
                out.display()
            )));
        }
        write_atomic(&cfg_path, cfg_text.as_bytes())?;
        write_atomic(&csv_path, format!("{CSV_HEADER}\n").as_bytes())?;
    }

    let scale: [f32; 3] = {
        let (_, hi) = env_cfg.robot.action_box();
        [hi[0] as f32, hi[1] as f32, hi[2] as f32]
    };
    let cfg = &config.td3;
    let total = config.n_timesteps;
    let started = Instant::now();
    let wall0 = c.wall_s;
    let steps0 = c.steps;
    let mut batch = Batch::default();
    let mut recent: std::collections::VecDeque<(bool, u32)> = std::collections::VecDeque::new();
    let mut pending_grad_steps: u64 = 0;
    let mut loss_sum = 0.0f64;
    let mut loss_n = 0u64;
    let mut actions = vec![[0.0 as Real; 3]; config.n_envs];
    let mut scaled = vec![[0.0f32; 3]; config.n_envs];
    let mut ep_len = vec![0u32; config.n_envs];
    if let Some(l) = resumed {
        pending_grad_steps = l.pending_grad_steps;
        loss_sum = f64::from_bits(l.loss_sum);
        loss_n = l.loss_n;
        recent = l.recent.into();
        if l.ep_len.len() == ep_len.len() {
            ep_len = l.ep_len;
        }
    }
    let mut next_eval = (c.steps / config.eval_freq + 1) * config.eval_freq;
    let mut next_ckpt = (c.steps / config.checkpoint_freq + 1) * config.checkpoint_freq;
    let mut last_model: Option<Model> = None;

    while c.steps < total {
        let progress = c.steps as f64 / total as f64;
        let sigma = cfg.noise_schedule.at(cfg.noise_std, progress);
        for i in 0..config.n_envs {
            let a: [f32; 3] = if c.steps < cfg.learning_starts {
                std::array::from_fn(|_| rng.random_range(-1.0f32..1.0))
            } else {
                let mut a = td3.act(&venv.wide_observations()[i * od..(i + 1) * od]);
                for v in &mut a {
                    let z: f32 = StandardNormal.sample(&mut rng);
                    *v = (*v + sigma * z).clamp(-1.0, 1.0);
                }
                a
            };
            let mut a = a;
            if let Some(f) = &td3.feasible {
                f.project(&mut a);
            }
            scaled[i] = a;
            actions[i] = std::array::from_fn(|k| Real::from(a[k] * scale[k]));
        }
        let obs_before: Vec<f32> = venv.wide_observations().to_vec();
        let mut episode_ended = false;
        let outcomes: Vec<(f32, bool, bool)> = venv
            .step(&actions)
            .iter()
            .map(|s| (s.step.reward as f32, s.step.terminated, s.step.truncated))
            .collect();
        for (i, &(reward, terminated, truncated)) in outcomes.iter().enumerate() {
            let row = i * od..(i + 1) * od;
            buffer.push(
                &obs_before[row.clone()],
                &scaled[i],
                reward,
                &venv.stepped_observations()[row],
                terminated,
            );
            ep_len[i] += 1;
            if terminated || truncated {
                episode_ended = true;
                c.episodes += 1;
                recent.push_back((terminated, ep_len[i]));
                if recent.len() > 100 {
                    recent.pop_front();
                }
                ep_len[i] = 0;
            }
        }
        c.steps += config.n_envs as u64;
        pending_grad_steps += config.n_envs as u64;
        let train_now = match cfg.train_freq_unit {
            TrainFreqUnit::Episode => episode_ended,
            TrainFreqUnit::Step => pending_grad_steps >= u64::from(cfg.train_freq),
        };
        if train_now {
            if c.steps >= cfg.learning_starts && buffer.len() >= cfg.batch_size {
                let n = if cfg.gradient_steps < 0 {
                    pending_grad_steps
                } else {
                    cfg.gradient_steps as u64
                };
                let lr = cfg.lr_schedule.at(cfg.learning_rate, progress);
                for _ in 0..n {
                    buffer.sample(cfg.batch_size, &mut rng, &mut batch);
                    let l = td3.train_step(&batch, lr, &mut rng);
                    loss_sum += f64::from(l.critic);
                    loss_n += 1;
                }
            }
            pending_grad_steps = 0;
        }
        if c.steps % 2048 < config.n_envs as u64 {
            let el = started.elapsed().as_secs_f64().max(1e-9);
            let (succ, len) = recent_stats(&recent);
            observer.on_progress(&Progress {
                steps: c.steps,
                total,
                episodes: c.episodes,
                recent_success: succ,
                recent_length: len,
                steps_per_s: (c.steps - steps0) as f64 / el,
            });
        }
        if c.steps >= next_eval || c.steps >= total {
            next_eval += config.eval_freq;
            c.wall_s = wall0 + started.elapsed().as_secs_f64();
            let model = snapshot(&td3, config, &env_cfg, c.steps, None);
            let (report, _) =
                evaluate_model(&model, &env_cfg, config.eval_episodes, config.eval_seed)?;
            let rec = EvalRecord {
                steps: c.steps,
                wall_s: c.wall_s,
                report: report.clone(),
                critic_loss: if loss_n > 0 {
                    loss_sum / loss_n as f64
                } else {
                    Real::NAN
                },
                learning_rate: Real::from(cfg.lr_schedule.at(cfg.learning_rate, progress)),
                noise_std: Real::from(sigma),
            };
            loss_sum = 0.0;
            loss_n = 0;
            append_csv(&csv_path, &rec, c.episodes)?;
            let mut model = model;
            model.meta.last_evaluation = Some(report.clone());
            if let Ok(c) = crate::forecast::calibrate(&model, 600, config.eval_seed ^ 0xC0FFEE) {
                model.meta.forecast_calibration = Some(c.calibration);
            }
            model.save(&out.join("model"))?;
            model.save(&out.join("snapshots").join(c.steps.to_string()))?;
            let score = (report.success_rate, -nan_to(report.mean_steps, 1e9));
            if c.best.is_none_or(|b| score > b) {
                c.best = Some(score);
                model.save(&out.join("best"))?;
            }
            let _ = crate::render::plot::training_curves_svg(&csv_path)
                .map(|svg| write_atomic(&out.join("curves.svg"), svg.as_bytes()));
            observer.on_eval(&rec);
            last_model = Some(model);
        }
        if c.steps >= next_ckpt || c.steps >= total {
            next_ckpt += config.checkpoint_freq;
            c.wall_s = wall0 + started.elapsed().as_secs_f64();
            let l = LoopState {
                envs: venv.state(),
                pending_grad_steps,
                loss_sum: loss_sum.to_bits(),
                loss_n,
                ep_len: ep_len.clone(),
                recent: recent.iter().copied().collect(),
                best: c.best.map(|(a, b)| [a.to_bits(), b.to_bits()]),
            };
            save_checkpoint(&ckpt_path, &td3, &buffer, &rng, &c, &l)?;
            observer.on_checkpoint(c.steps);
        }
    }
    match last_model {
        Some(m) => Ok(m),
        None => Model::load(&out.join("model")),
    }
}

/// The agent of [`TrainConfig::init_model`]: that model's networks, their inputs widened
/// to `od` observation floats (the new columns zero, the critics' action columns moved
/// after them).
fn widened_start(config: &TrainConfig, path: &Path, od: usize) -> Result<Td3> {
    let m = Model::load(path).map_err(|e| Error::config("init_model", e.to_string()))?;
    if m.meta.robot != config.robot {
        return Err(Error::config(
            "init_model",
            "the model was trained for another robot",
        ));
    }
    let src_od = m.actor.config().input;
    if src_od > od {
        return Err(Error::config(
            "init_model",
            format!(
                "the model reads {src_od} observation floats, more than the {od} of view_obstacles"
            ),
        ));
    }
    let widen = |src: &Mlp, cfg: MlpConfig, map: &dyn Fn(usize) -> usize| -> Result<Mlp> {
        if src.config().hidden != cfg.hidden {
            return Err(Error::config(
                "init_model",
                format!(
                    "hidden layers {:?} differ from the config's {:?}",
                    src.config().hidden,
                    cfg.hidden
                ),
            ));
        }
        let mut net = Mlp::zeros(cfg).map_err(|e| Error::config("init_model", e))?;
        for i in 0..src.num_layers() {
            let l = src.layout()[i];
            let w = src.layer_weights(i);
            let b = src.layer_bias(i);
            let w = if i == 0 {
                let inp = net.layout()[0].input;
                let mut wide = vec![0.0f32; l.output * inp];
                for o in 0..l.output {
                    for j in 0..l.input {
                        wide[o * inp + map(j)] = w[o * l.input + j];
                    }
                }
                wide
            } else {
                w
            };
            net.set_layer(i, &w, b)
                .map_err(|e| Error::config("init_model", e))?;
        }
        Ok(net)
    };
    let actor = widen(&m.actor, config.td3.actor_config_for(od), &|j| j)?;
    let shift = |j: usize| if j < src_od { j } else { j + od - src_od };
    let c1 = widen(&m.critic1, config.td3.critic_config_for(od), &shift)?;
    let c2 = widen(&m.critic2, config.td3.critic_config_for(od), &shift)?;
    Ok(Td3::from_networks(config.td3.clone(), actor, c1, c2))
}

fn nan_to(v: Real, d: Real) -> Real {
    if v.is_nan() {
        d
    } else {
        v
    }
}

fn recent_stats(r: &std::collections::VecDeque<(bool, u32)>) -> (Real, Real) {
    if r.is_empty() {
        return (0.0, 0.0);
    }
    let n = r.len() as Real;
    (
        r.iter().filter(|x| x.0).count() as Real / n,
        r.iter().map(|x| Real::from(x.1)).sum::<Real>() / n,
    )
}

/// The current actor and critics as a model.
fn snapshot(
    td3: &Td3,
    config: &TrainConfig,
    env: &EnvConfig,
    steps: u64,
    eval: Option<EvalReport>,
) -> Model {
    let mut meta = Model::make_meta(
        &config.env,
        env,
        f64::from(config.td3.gamma),
        td3.actor.config(),
        td3.critic1.net.config(),
        steps,
        eval,
    );
    meta.feasible_actions = config.td3.feasible_actions;
    Model {
        meta,
        actor: td3.actor.clone(),
        critic1: td3.critic1.net.clone(),
        critic2: td3.critic2.net.clone(),
    }
}

/// Evaluates a model's deterministic actor on `episodes` episodes of `env`.
///
/// # Errors
/// As [`evaluate`].
pub fn evaluate_model(
    model: &Model,
    env: &EnvConfig,
    episodes: usize,
    seed: u64,
) -> Result<(EvalReport, Vec<crate::eval::EpisodeOutcome>)> {
    let mut scratch = Vec::new();
    let view = model.view_obstacles();
    if view > 1 {
        return crate::eval::evaluate_view(
            env,
            &ResetOptions::default(),
            episodes,
            seed,
            view,
            |o| model.policy_action(o, &mut scratch),
        );
    }
    evaluate(env, &ResetOptions::default(), episodes, seed, |o| {
        model.policy_action(o, &mut scratch)
    })
}

fn append_csv(path: &Path, r: &EvalRecord, episodes: u64) -> Result<()> {
    use std::io::Write;
    let mut f = std::fs::OpenOptions::new()
        .append(true)
        .open(path)
        .map_err(|e| Error::io(path, e))?;
    let e = &r.report;
    writeln!(
        f,
        "{},{:.1},{},{:.4},{:.4},{:.4},{:.3},{:.3},{:.6},{:.3e},{:.4}",
        r.steps,
        r.wall_s,
        episodes,
        e.success_rate,
        e.collision_rate,
        e.truncation_rate,
        e.mean_steps,
        e.sd_steps,
        r.critic_loss,
        r.learning_rate,
        r.noise_std
    )
    .and_then(|()| f.sync_data())
    .map_err(|e| Error::io(path, e))
}

/// Drops CSV rows logged after `steps` (they are redone after a resume).
fn truncate_csv(path: &Path, steps: u64) -> Result<()> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|_| format!("{CSV_HEADER}\n"));
    let mut out = String::new();
    for (i, line) in text.lines().enumerate() {
        let keep = i == 0
            || line
                .split(',')
                .next()
                .and_then(|s| s.parse::<u64>().ok())
                .is_some_and(|s| s <= steps);
        if keep {
            out.push_str(line);
            out.push('\n');
        }
    }
    write_atomic(path, out.as_bytes())
}

fn adam_tensors(out: &mut Vec<NamedTensor>, name: &str, a: &Adam) {
    let (m, v, _) = a.state();
    out.push((format!("{name}.m"), vec![m.len()], m.to_vec()));
    out.push((format!("{name}.v"), vec![v.len()], v.to_vec()));
}

fn save_checkpoint(
    path: &Path,
    td3: &Td3,
    buffer: &ReplayBuffer,
    rng: &Xoshiro256PlusPlus,
    c: &Counters,
    l: &LoopState,
) -> Result<()> {
    let mut owned = Vec::new();
    push_mlp(&mut owned, "actor", &td3.actor);
    push_mlp(&mut owned, "actor_target", &td3.actor_target);
    push_mlp(&mut owned, "critic1", &td3.critic1.net);
    push_mlp(&mut owned, "critic1_target", &td3.critic1.target);
    push_mlp(&mut owned, "critic2", &td3.critic2.net);
    push_mlp(&mut owned, "critic2_target", &td3.critic2.target);
    adam_tensors(&mut owned, "adam_actor", &td3.actor_opt);
    adam_tensors(&mut owned, "adam_critic1", &td3.critic1.opt);
    adam_tensors(&mut owned, "adam_critic2", &td3.critic2.opt);
    let (len, pos, arrays) = buffer.raw();
    for (name, a) in ["obs", "actions", "rewards", "next_obs", "terminated"]
        .iter()
        .zip(arrays)
    {
        owned.push((format!("replay.{name}"), vec![a.len()], a.to_vec()));
    }
    let state = CheckpointState {
        steps: c.steps,
        episodes: c.episodes,
        wall_s: c.wall_s,
        best: c.best,
        n_updates: td3.n_updates,
        adam_t: [
            td3.actor_opt.state().2,
            td3.critic1.opt.state().2,
            td3.critic2.opt.state().2,
        ],
        replay_capacity: buffer.capacity(),
        replay_len: len,
        replay_pos: pos,
        rng: rng.clone(),
        resume: Some(l.clone()),
    };
    let mut meta = HashMap::new();
    meta.insert(
        "state".to_string(),
        serde_json::to_string(&state).map_err(|e| Error::Checkpoint(e.to_string()))?,
    );
    let bytes = crate::tensors::to_bytes(&owned, Some(meta)).map_err(Error::Checkpoint)?;
    write_atomic(path, &bytes)
}

#[derive(Serialize, Deserialize)]
struct CheckpointState {
    steps: u64,
    episodes: u64,
    wall_s: f64,
    best: Option<(Real, Real)>,
    n_updates: u64,
    adam_t: [u64; 3],
    replay_capacity: usize,
    replay_len: usize,
    replay_pos: usize,
    rng: Xoshiro256PlusPlus,
    /// The rest of the loop's state (absent in checkpoints of older versions).
    #[serde(default)]
    resume: Option<LoopState>,
}

/// What, besides networks, optimisers, replay and the agent's random stream, decides how
/// training goes on; floats as bit patterns (JSON does not round-trip every f64).
#[derive(Debug, Clone, Serialize, Deserialize)]
struct LoopState {
    envs: VecEnvState,
    pending_grad_steps: u64,
    loss_sum: u64,
    loss_n: u64,
    ep_len: Vec<u32>,
    recent: Vec<(bool, u32)>,
    best: Option<[u64; 2]>,
}

fn load_checkpoint(
    path: &Path,
    td3: &mut Td3,
    buffer: &mut ReplayBuffer,
    rng: &mut Xoshiro256PlusPlus,
    c: &mut Counters,
) -> Result<Option<LoopState>> {
    let ck = |m: String| Error::Checkpoint(format!("{}: {m}", path.display()));
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let file = TensorFile::parse(&bytes).map_err(ck)?;
    let state: CheckpointState = serde_json::from_str(
        file.metadata
            .get("state")
            .ok_or_else(|| ck("no training state in the checkpoint".into()))?,
    )
    .map_err(|e| ck(e.to_string()))?;
    let net = |prefix: &str, cfg| read_mlp(&file, prefix, cfg).map_err(|e| ck(e.to_string()));
    let acfg = td3.actor.config().clone();
    let ccfg = td3.critic1.net.config().clone();
    td3.actor = net("actor", &acfg)?;
    td3.actor_target = net("actor_target", &acfg)?;
    td3.critic1.net = net("critic1", &ccfg)?;
    td3.critic1.target = net("critic1_target", &ccfg)?;
    td3.critic2.net = net("critic2", &ccfg)?;
    td3.critic2.target = net("critic2_target", &ccfg)?;
    let adam = |name: &str, n: usize, t: u64| -> Result<Adam> {
        let m = file.f32(&format!("{name}.m"), &[n]).map_err(ck)?;
        let v = file.f32(&format!("{name}.v"), &[n]).map_err(ck)?;
        Adam::from_state(m, v, t, td3.config.adam).map_err(ck)
    };
    td3.actor_opt = adam("adam_actor", td3.actor.num_params(), state.adam_t[0])?;
    td3.critic1.opt = adam(
        "adam_critic1",
        td3.critic1.net.num_params(),
        state.adam_t[1],
    )?;
    td3.critic2.opt = adam(
        "adam_critic2",
        td3.critic2.net.num_params(),
        state.adam_t[2],
    )?;
    td3.n_updates = state.n_updates;
    let cap = state.replay_capacity;
    if cap != buffer.capacity() {
        return Err(ck(format!(
            "replay capacity {cap} differs from the config's {}",
            buffer.capacity()
        )));
    }
    let arr = |name: &str, n: usize| file.f32(&format!("replay.{name}"), &[n]).map_err(ck);
    let od = buffer.obs_dim();
    *buffer = ReplayBuffer::from_raw(
        cap,
        od,
        state.replay_len,
        state.replay_pos,
        [
            arr("obs", cap * od)?,
            arr("actions", cap * ACTION_DIM)?,
            arr("rewards", cap)?,
            arr("next_obs", cap * od)?,
            arr("terminated", cap)?,
        ],
    )
    .map_err(ck)?;
    *rng = state.rng;
    c.steps = state.steps;
    c.episodes = state.episodes;
    c.wall_s = state.wall_s;
    c.best = state.best;
    if let Some(b) = state.resume.as_ref().and_then(|l| l.best) {
        c.best = Some((f64::from_bits(b[0]), f64::from_bits(b[1])));
    }
    Ok(state.resume)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::temp_dir;

    fn tiny() -> TrainConfig {
        TrainConfig {
            n_timesteps: 3_000,
            seed: 7,
            eval_freq: 1_000,
            eval_episodes: 3,
            checkpoint_freq: 1_000,
            td3: Td3Config {
                net_arch: vec![8, 8],
                learning_starts: 500,
                batch_size: 16,
                buffer_size: 5_000,
                feasible_actions: true,
                ..Td3Config::default()
            },
            ..TrainConfig::default()
        }
    }

    /// Dies (panics) right after the checkpoint at `at` steps, like a killed run.
    struct DieAt(u64);
    impl TrainObserver for DieAt {
        fn on_checkpoint(&mut self, steps: u64) {
            assert!(steps != self.0, "killed");
        }
    }

    /// Records where a run resumed.
    struct Resumed(Option<u64>);
    impl TrainObserver for Resumed {
        fn on_resume(&mut self, steps: u64) {
            self.0 = Some(steps);
        }
    }

    /// A run killed after a checkpoint resumes from it and finishes with one CSV row per
    /// evaluation; a fresh run refuses a folder that holds one, and a resume refuses
    /// another config.
    /// A run whose policy sees three obstacles among several circles writes a model whose
    /// layout says so; it loads, plans and forecasts with 14-float observations, resumes
    /// from its checkpoint, and its observation width is checked against its networks.
    #[test]
    fn a_wider_view_trains_a_model_that_loads_plans_and_resumes() {
        let dir = temp_dir("train_view3");
        let text = r#"
view_obstacles = 3
[obstacle]
radius = [0.05, 0.2]
count = [1, 4]
keep_feet_clear = true
[[obstacle.placements]]
weight = 1.0
placement = { kind = "between", t = [0.2, 0.8], lateral = 0.3 }
"#;
        let mut cfg: TrainConfig = toml::from_str(text).unwrap();
        let t = tiny();
        cfg.n_timesteps = t.n_timesteps;
        cfg.seed = t.seed;
        cfg.eval_freq = t.eval_freq;
        cfg.eval_episodes = t.eval_episodes;
        cfg.checkpoint_freq = t.checkpoint_freq;
        cfg.td3 = t.td3.clone();
        let killed = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            train(&cfg, &dir, false, &mut DieAt(2_000))
        }));
        assert!(killed.is_err());
        let model = train(&cfg, &dir, true, &mut NoObserver).unwrap();
        assert_eq!(model.view_obstacles(), 3);
        assert_eq!(model.actor.config().input, 14);
        let loaded = Model::load(&dir.join("model")).unwrap();
        assert_eq!(loaded.view_obstacles(), 3);
        assert_eq!(loaded.meta.env.obstacle.as_ref().unwrap().count, [1, 4]);
        let mut p = crate::planner::Planner::new(&loaded);
        assert_eq!(p.view_obstacles(), 3);
        let start = (
            crate::geom::Foot::Left,
            crate::geom::Pose2::new(-1.0, 0.3, 0.0),
        );
        let target = (
            crate::geom::Foot::Right,
            crate::geom::Pose2::new(0.0, 0.0, 0.0),
        );
        let circles = [
            crate::geom::Circle::new(-0.5, 0.1, 0.1),
            crate::geom::Circle::new(-0.3, -0.3, 0.1),
        ];
        let o = p.observe(start, target, &circles);
        assert_eq!(o.len(), 14);
        assert_eq!(o[10], 0.1f32); // the second nearest circle's radius
        let mut req = crate::planner::PlanRequest::new(start, target);
        req.obstacles = circles.to_vec();
        let plan = p.plan(&req).unwrap();
        assert!(plan.steps >= 1);
        assert!(p.forecast(start, target, &circles).steps >= 1.0);
        // The planner's plain roll-out is the actor in the environment, step for step,
        // among several circles: the planner observes them as the environment does.
        let env = loaded.meta.env.clone();
        let opts = ResetOptions::default();
        let mut scratch = Vec::new();
        let (a, oa) = crate::eval::evaluate_view(&env, &opts, 20, 3, 3, |o| {
            loaded.policy_action(o, &mut scratch)
        })
        .unwrap();
        let (_, ob) = crate::eval::evaluate_planner(&env, &opts, 20, 3, &mut p, 1, false).unwrap();
        assert_eq!(oa, ob);
        assert!(a.collision_rate > 0.0);
        // The paper's 8 floats read as "no further obstacle".
        let mut o14 = [0.0f32; 14];
        o14[..8].copy_from_slice(&o[..8]);
        assert_eq!(
            loaded.policy_action(&o[..8], &mut scratch),
            loaded.policy_action(&o14, &mut scratch)
        );
        // A layout that does not match the networks' width is refused.
        let (tensors, json) = loaded.to_bytes().unwrap();
        let mut meta: serde_json::Value = serde_json::from_str(&json).unwrap();
        meta["observation_layout"] = serde_json::json!(crate::env::obs::obs_layout(2));
        let e = Model::from_bytes(&tensors, &meta.to_string())
            .unwrap_err()
            .to_string();
        assert!(e.contains("actor must map 11 inputs"), "{e}");
        meta["observation_layout"] = serde_json::json!(["target_x"]);
        let e = Model::from_bytes(&tensors, &meta.to_string())
            .unwrap_err()
            .to_string();
        assert!(e.contains("observation layout"), "{e}");
        let bad = TrainConfig {
            view_obstacles: 5,
            ..cfg.clone()
        };
        assert!(bad
            .validate()
            .unwrap_err()
            .to_string()
            .contains("view_obstacles"));
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// `max_episode_steps` replaces the preset's time limit (after the robot's scaling);
    /// 0 is refused naming it.
    #[test]
    fn the_time_limit_can_be_set() {
        let c: TrainConfig = toml::from_str("max_episode_steps = 500").unwrap();
        assert_eq!(c.env_config().unwrap().max_episode_steps, Some(500));
        let preset = TrainConfig::default()
            .env_config()
            .unwrap()
            .max_episode_steps;
        assert!(preset.is_some_and(|m| m < 500), "{preset:?}");
        let e = toml::from_str::<TrainConfig>("max_episode_steps = 0")
            .unwrap()
            .validate()
            .unwrap_err()
            .to_string();
        assert!(e.contains("max_episode_steps"), "{e}");
    }

    /// Starting from the paper's model widened to three obstacles gives exactly its
    /// actions and values whatever the further obstacles; other sizes are refused.
    #[test]
    fn a_widened_start_acts_and_values_as_the_model_it_starts_from() {
        let dir = temp_dir("init_model");
        let m = Model::embedded().unwrap();
        m.save(&dir).unwrap();
        let cfg = TrainConfig {
            view_obstacles: 3,
            init_model: Some(dir.clone()),
            td3: Td3Config {
                net_arch: vec![64, 64],
                qf_net_arch: Some(vec![128, 128]),
                ..Td3Config::default()
            },
            ..TrainConfig::default()
        };
        let td3 = widened_start(&cfg, &dir, 14).unwrap();
        let o8 = [0.5f32, -0.2, 0.9, 0.1, 1.0, 0.3, 0.05, 0.12];
        let mut scratch = Vec::new();
        let mut a8 = [0.0f32; 3];
        m.actor.forward_one(&o8, &mut a8, &mut scratch);
        for extra in [0.0f32, 0.37, -1.5] {
            let mut o14 = [extra; 14];
            o14[..8].copy_from_slice(&o8);
            let a14 = td3.act(&o14);
            for k in 0..3 {
                assert!((a14[k] - a8[k]).abs() < 1e-5, "{a14:?} {a8:?}");
            }
            let mut x8 = o8.to_vec();
            x8.extend_from_slice(&a8);
            let mut x14 = o14.to_vec();
            x14.extend_from_slice(&a8);
            let (mut q8, mut q14) = ([0.0f32], [0.0f32]);
            m.critic1.forward_one(&x8, &mut q8, &mut scratch);
            td3.critic1.net.forward_one(&x14, &mut q14, &mut scratch);
            assert!((q8[0] - q14[0]).abs() < 1e-4, "{q8:?} {q14:?}");
        }
        // With weights on the further obstacles (so that they steer it) and a competent
        // policy, the planner's plain roll-out is still the actor in the environment,
        // episode for episode, among several circles.
        let mut actor = td3.actor.clone();
        let l = actor.layout()[0];
        let mut w = actor.layer_weights(0);
        for o in 0..l.output {
            for j in 8..14 {
                w[o * l.input + j] = 0.05 * (((o * 7 + j * 13) % 11) as f32 - 5.0) / 5.0;
            }
        }
        let b = actor.layer_bias(0).to_vec();
        actor.set_layer(0, &w, &b).unwrap();
        let mut env = m.meta.env.clone();
        env.obstacle.as_mut().unwrap().count = [2, 5];
        let mut meta = Model::make_meta(
            "general",
            &env,
            0.98,
            actor.config(),
            td3.critic1.net.config(),
            0,
            None,
        );
        meta.feasible_actions = m.meta.feasible_actions;
        let wide = Model {
            meta,
            actor,
            critic1: td3.critic1.net.clone(),
            critic2: td3.critic2.net.clone(),
        };
        assert_eq!(wide.view_obstacles(), 3);
        let opts = ResetOptions::default();
        let (a, oa) = crate::eval::evaluate_view(&env, &opts, 40, 11, 3, |o| {
            wide.policy_action(o, &mut scratch)
        })
        .unwrap();
        let mut p = crate::planner::Planner::new(&wide);
        let (b, ob) = crate::eval::evaluate_planner(&env, &opts, 40, 11, &mut p, 1, false).unwrap();
        assert_eq!(oa, ob);
        assert_eq!(a, b);
        assert!(a.success_rate > 0.5, "{a:?}");
        let other = TrainConfig {
            td3: Td3Config {
                net_arch: vec![32, 32],
                ..cfg.td3.clone()
            },
            ..cfg.clone()
        };
        let e = widened_start(&other, &dir, 14).err().unwrap().to_string();
        assert!(e.contains("hidden layers"), "{e}");
        let e = widened_start(&cfg, &dir, 5).err().unwrap().to_string();
        assert!(e.contains("more than"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_killed_run_resumes_from_its_checkpoint() {
        let dir = temp_dir("train_resume");
        let cfg = tiny();
        let killed = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            train(&cfg, &dir, false, &mut DieAt(2_000))
        }));
        assert!(killed.is_err());
        assert!(!dir.join("train.lock").exists(), "the lock is released");
        let e = train(&cfg, &dir, false, &mut NoObserver).unwrap_err();
        assert!(e.to_string().contains("--resume"), "{e}");
        let other = TrainConfig {
            seed: 8,
            ..cfg.clone()
        };
        let e = train(&other, &dir, true, &mut NoObserver).unwrap_err();
        assert!(e.to_string().contains("another config"), "{e}");

        let mut obs = Resumed(None);
        let model = train(&cfg, &dir, true, &mut obs).unwrap();
        assert_eq!(obs.0, Some(2_000));
        assert_eq!(model.meta.training_steps, 3_000);
        assert!(model.meta.feasible_actions);
        let csv = std::fs::read_to_string(dir.join("progress.csv")).unwrap();
        let steps: Vec<&str> = csv
            .lines()
            .skip(1)
            .map(|l| l.split(',').next().unwrap())
            .collect();
        assert_eq!(steps, ["1000", "2000", "3000"]);
        Model::load(&dir.join("model")).unwrap();
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// The CSV rows without their wall time.
    fn rows_without_wall_time(dir: &Path) -> Vec<String> {
        let csv = std::fs::read_to_string(dir.join("progress.csv")).unwrap();
        csv.lines()
            .map(|l| {
                let mut f: Vec<&str> = l.split(',').collect();
                f.remove(1);
                f.join(",")
            })
            .collect()
    }

    /// A run killed right after a checkpoint and resumed ends with the same weights (bit
    /// for bit), the same best model and the same CSV rows (wall time aside) as the run
    /// that was never interrupted: one environment trained per episode, and two trained
    /// every 64 steps with the kill in the middle of their episodes.
    #[test]
    fn a_resumed_run_ends_exactly_as_the_uninterrupted_one() {
        let one = tiny();
        let mut two = tiny();
        two.n_envs = 2;
        two.td3.train_freq_unit = TrainFreqUnit::Step;
        two.td3.train_freq = 64;
        two.checkpoint_freq = 700;
        for (k, cfg) in [one, two].iter().enumerate() {
            let whole = temp_dir(&format!("train_exact_whole{k}"));
            let a = train(cfg, &whole, false, &mut NoObserver).unwrap();
            let cut = temp_dir(&format!("train_exact_cut{k}"));
            let at = if k == 0 { 2_000 } else { 1_400 };
            let killed = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                train(cfg, &cut, false, &mut DieAt(at))
            }));
            assert!(killed.is_err());
            let mut obs = Resumed(None);
            let b = train(cfg, &cut, true, &mut obs).unwrap();
            assert_eq!(obs.0, Some(at));
            let bytes = |m: &Model| {
                let mut v = Vec::new();
                for net in [&m.actor, &m.critic1, &m.critic2] {
                    v.extend(net.params().iter().map(|x| x.to_bits()));
                }
                v
            };
            assert_eq!(bytes(&a), bytes(&b), "config {k}: weights differ");
            let best = |d: &Path| bytes(&Model::load(&d.join("best")).unwrap());
            assert_eq!(best(&whole), best(&cut), "config {k}: best model differs");
            assert_eq!(rows_without_wall_time(&whole), rows_without_wall_time(&cut));
            let _ = std::fs::remove_dir_all(&whole);
            let _ = std::fs::remove_dir_all(&cut);
        }
    }

    /// Same config and seed, same weights, whether the step's halves run on one thread
    /// or two (batch 64: the split path).
    #[test]
    fn training_is_deterministic_whatever_the_thread_count() {
        let mut cfg = tiny();
        cfg.n_timesteps = 1_500;
        cfg.td3.batch_size = 64;
        let run = |threads: usize, tag: &str| {
            let dir = temp_dir(tag);
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let m = pool.install(|| train(&cfg, &dir, false, &mut NoObserver).unwrap());
            let _ = std::fs::remove_dir_all(&dir);
            m
        };
        let (a, b) = (run(1, "train_det1"), run(2, "train_det2"));
        assert_eq!(a.actor.params(), b.actor.params());
        assert_eq!(a.critic1.params(), b.critic1.params());
        assert_eq!(a.meta.training_steps, 1_500);
    }

    /// An [obstacle] table replaces the preset's obstacle; its errors name the field.
    #[test]
    fn an_obstacle_table_replaces_the_scenes_obstacle() {
        let text = r#"
env = "any"
[obstacle]
radius = [0.1, 0.2]
keep_feet_clear = true
[[obstacle.placements]]
weight = 1.0
placement = { kind = "around_start", distance = [0.0, 0.3] }
"#;
        let cfg: TrainConfig = toml::from_str(text).unwrap();
        cfg.validate().unwrap();
        let o = cfg.env_config().unwrap().obstacle.unwrap();
        assert_eq!(o.radius, [0.1, 0.2]);
        assert_eq!(
            o.placements[0].placement,
            crate::env::ObstaclePlacement::AroundStart {
                distance: [0.0, 0.3]
            }
        );
        let bad: TrainConfig = toml::from_str(&text.replace("[0.0, 0.3]", "[0.3, 0.0]")).unwrap();
        let e = bad.validate().unwrap_err().to_string();
        assert!(e.contains("obstacle.placements[0].distance"), "{e}");
        let e = toml::from_str::<TrainConfig>(&text.replace("keep_feet_clear", "keep_clear"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("keep_clear"), "{e}");
        // A seed the TOML checkpoint cannot hold is refused before any folder is made.
        let big = TrainConfig {
            seed: 1 << 63,
            ..cfg.clone()
        };
        assert!(big.validate().unwrap_err().to_string().contains("seed"));
    }

    /// One process per run folder; a lock left by a dead process is taken over.
    #[test]
    fn run_folders_are_locked() {
        let dir = temp_dir("train_lock");
        std::fs::create_dir_all(&dir).unwrap();
        let lock = RunLock::acquire(&dir).unwrap();
        let e = RunLock::acquire(&dir).err().expect("second lock refused");
        assert!(
            e.to_string().contains("in use by another training process"),
            "{e}"
        );
        drop(lock);
        assert!(!dir.join("train.lock").exists());
        if Path::new("/proc/self").exists() {
            // No process has this id (above the kernel's pid_max).
            std::fs::write(dir.join("train.lock"), "999999999").unwrap();
            let l = RunLock::acquire(&dir).unwrap();
            drop(l);
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
