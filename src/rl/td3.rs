//! TD3 (Fujimoto et al. 2018) as in Stable-Baselines3: a deterministic tanh actor, twin
//! critics, target networks with Polyak averaging, target policy smoothing and delayed
//! policy updates. The two critics are updated in parallel (rayon).

use super::replay::Batch;
use crate::env::{ACTION_DIM, OBS_DIM};
use crate::error::{check_non_negative, check_positive, Error, Result};
use crate::nn::adam::{Adam, AdamConfig};
use crate::nn::mlp::{Activation, Mlp, MlpCache, MlpConfig};
pub use crate::robot::FeasibleSet;
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

/// Largest replay buffer, transitions (about 5 GB of f32 observations for the paper's
/// 8-float observation; the paper's is 10⁶).
pub const MAX_BUFFER_SIZE: usize = 50_000_000;

/// TD3's hyperparameters. Names follow RL Baselines3 Zoo's `td3.yml`; defaults are the
/// paper's (Sec. V-B-1) and the published `hyperparams/td3.yml`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Td3Config {
    /// Hidden layer sizes of the actor (`policy_kwargs.net_arch`). Paper: [400, 300].
    pub net_arch: Vec<usize>,
    /// Hidden layer sizes of each critic; `None`: same as `net_arch`.
    pub qf_net_arch: Option<Vec<usize>>,
    /// LeakyReLU negative slope (PyTorch's default 0.01).
    pub leaky_slope: f32,
    /// Initial Adam learning rate. Paper: 1e-3.
    pub learning_rate: f32,
    /// `linear` (annealed to 0 at `n_timesteps`, as the paper) or `constant`.
    pub lr_schedule: Schedule,
    /// Replay capacity. 200 000.
    pub buffer_size: usize,
    /// Uniform random actions before this many steps; no training before. 10 000.
    pub learning_starts: u64,
    /// Minibatch size. 256.
    pub batch_size: usize,
    /// Polyak coefficient. 0.005.
    pub tau: f32,
    /// Discount γ. 0.98.
    pub gamma: f32,
    /// Actor and targets updated every this many critic updates. 2.
    pub policy_delay: u32,
    /// Std of the target smoothing noise (scaled action units). 0.2.
    pub target_policy_noise: f32,
    /// Clip of the target smoothing noise. 0.5.
    pub target_noise_clip: f32,
    /// Std of the Gaussian exploration noise, as a fraction of the action scale. 0.1.
    pub noise_std: f32,
    /// `linear` (decayed to 0 at `n_timesteps`, as the paper) or `constant`.
    pub noise_schedule: Schedule,
    /// Train after this many `train_freq_unit`s. 1.
    pub train_freq: u32,
    /// `episode` (SB3's `[1, "episode"]`) or `step`.
    pub train_freq_unit: TrainFreqUnit,
    /// Gradient steps per training call; −1: as many as environment steps collected.
    pub gradient_steps: i64,
    /// Adam's β1, β2, ε.
    pub adam: AdamConfig,
    /// Learn on the steps the robot can take (our change; `false`, the paper's SB3 TD3,
    /// by default). The environment projects every action of the box onto the feasible
    /// ellipsoid of Eq. (1), so in SB3's TD3 the critic learns a Q that is constant along
    /// rays outside it and the actor drifts to the box's corners, where tanh saturates:
    /// (0.08 m, 0.04 m, 20°) executes as (0.046 m, 0.023 m, 11.5°), and the shipped
    /// session-1 model walked with such zig-zag steps. With `true`, stored exploration
    /// actions and target-policy actions are projected as the environment executes them,
    /// the critic judges the projected actor output in the actor update, and the actor
    /// pays `action_penalty` · (ellipsoid norm − 1)² beyond the ellipsoid. See
    /// docs/decisions.md.
    pub feasible_actions: bool,
    /// Weight of the out-of-ellipsoid penalty of `feasible_actions`. 1.
    pub action_penalty: f32,
}

/// How a quantity evolves over training.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Schedule {
    /// Linearly from its initial value to 0 at the end of training.
    Linear,
    /// Constant.
    Constant,
}

impl Schedule {
    /// The value at `progress` ∈ [0, 1] of training.
    #[must_use]
    pub fn at(self, initial: f32, progress: f64) -> f32 {
        match self {
            Schedule::Linear => initial * (1.0 - progress.clamp(0.0, 1.0)) as f32,
            Schedule::Constant => initial,
        }
    }
}

/// The unit of `train_freq`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TrainFreqUnit {
    /// Train when an episode ends.
    Episode,
    /// Train every `train_freq` environment steps.
    Step,
}

impl Default for Td3Config {
    fn default() -> Self {
        Self {
            net_arch: vec![400, 300],
            qf_net_arch: None,
            leaky_slope: 0.01,
            learning_rate: 1e-3,
            lr_schedule: Schedule::Linear,
            buffer_size: 200_000,
            learning_starts: 10_000,
            batch_size: 256,
            tau: 0.005,
            gamma: 0.98,
            policy_delay: 2,
            target_policy_noise: 0.2,
            target_noise_clip: 0.5,
            noise_std: 0.1,
            noise_schedule: Schedule::Linear,
            train_freq: 1,
            train_freq_unit: TrainFreqUnit::Episode,
            gradient_steps: -1,
            adam: AdamConfig::default(),
            feasible_actions: false,
            action_penalty: 1.0,
        }
    }
}

impl Td3Config {
    /// Checks every field, naming the first bad one.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`].
    pub fn validate(&self) -> Result<()> {
        let arch = |name: &str, a: &[usize]| -> Result<()> {
            if a.is_empty() || a.contains(&0) || a.iter().any(|&w| w > 4096) {
                return Err(Error::config(
                    name,
                    format!("needs 1+ layers of 1..=4096 units, got {a:?}"),
                ));
            }
            Ok(())
        };
        arch("td3.net_arch", &self.net_arch)?;
        if let Some(q) = &self.qf_net_arch {
            arch("td3.qf_net_arch", q)?;
        }
        check_non_negative("td3.leaky_slope", f64::from(self.leaky_slope))?;
        check_positive("td3.learning_rate", f64::from(self.learning_rate))?;
        if self.buffer_size == 0 || self.buffer_size > MAX_BUFFER_SIZE {
            return Err(Error::config(
                "td3.buffer_size",
                format!(
                    "must be in 1..={MAX_BUFFER_SIZE} (about 100 bytes a transition), got {}",
                    self.buffer_size
                ),
            ));
        }
        if self.batch_size == 0 {
            return Err(Error::config("td3.batch_size", "must be >= 1"));
        }
        if !(self.tau > 0.0 && self.tau <= 1.0) {
            return Err(Error::config(
                "td3.tau",
                format!("must be in (0, 1], got {}", self.tau),
            ));
        }
        if !(self.gamma > 0.0 && self.gamma < 1.0) {
            return Err(Error::config(
                "td3.gamma",
                format!("must be in (0, 1), got {}", self.gamma),
            ));
        }
        if self.policy_delay == 0 {
            return Err(Error::config("td3.policy_delay", "must be >= 1"));
        }
        check_non_negative(
            "td3.target_policy_noise",
            f64::from(self.target_policy_noise),
        )?;
        check_non_negative("td3.target_noise_clip", f64::from(self.target_noise_clip))?;
        check_non_negative("td3.noise_std", f64::from(self.noise_std))?;
        if self.train_freq == 0 {
            return Err(Error::config("td3.train_freq", "must be >= 1"));
        }
        if self.gradient_steps == 0 || self.gradient_steps < -1 {
            return Err(Error::config(
                "td3.gradient_steps",
                format!("must be -1 or >= 1, got {}", self.gradient_steps),
            ));
        }
        for (n, v) in [
            ("td3.adam.beta1", self.adam.beta1),
            ("td3.adam.beta2", self.adam.beta2),
        ] {
            if !(0.0..1.0).contains(&v) {
                return Err(Error::config(n, format!("must be in [0, 1), got {v}")));
            }
        }
        check_positive("td3.adam.eps", f64::from(self.adam.eps))?;
        check_non_negative("td3.action_penalty", f64::from(self.action_penalty))?;
        Ok(())
    }

    /// The actor's network shape: obs → `net_arch` → 3, tanh output.
    #[must_use]
    pub fn actor_config(&self) -> MlpConfig {
        self.actor_config_for(OBS_DIM)
    }

    /// [`Td3Config::actor_config`] for observations of `obs_dim` floats.
    #[must_use]
    pub fn actor_config_for(&self, obs_dim: usize) -> MlpConfig {
        MlpConfig {
            input: obs_dim,
            hidden: self.net_arch.clone(),
            output: ACTION_DIM,
            leaky_slope: self.leaky_slope,
            output_activation: Activation::Tanh,
        }
    }

    /// A critic's shape: (obs, action) → `qf_net_arch` → 1.
    #[must_use]
    pub fn critic_config(&self) -> MlpConfig {
        self.critic_config_for(OBS_DIM)
    }

    /// [`Td3Config::critic_config`] for observations of `obs_dim` floats.
    #[must_use]
    pub fn critic_config_for(&self, obs_dim: usize) -> MlpConfig {
        MlpConfig {
            input: obs_dim + ACTION_DIM,
            hidden: self
                .qf_net_arch
                .clone()
                .unwrap_or_else(|| self.net_arch.clone()),
            output: 1,
            leaky_slope: self.leaky_slope,
            output_activation: Activation::Identity,
        }
    }

    /// Builds the agent with freshly initialised networks (targets are copies).
    ///
    /// # Errors
    /// [`Error::InvalidConfig`].
    pub fn init(&self, rng: &mut impl Rng) -> Result<Td3> {
        self.init_with_obs_dim(rng, OBS_DIM)
    }

    /// [`Td3Config::init`] for observations of `obs_dim` floats (a model that sees
    /// several obstacles).
    ///
    /// # Errors
    /// [`Error::InvalidConfig`].
    pub fn init_with_obs_dim(&self, rng: &mut impl Rng, obs_dim: usize) -> Result<Td3> {
        self.validate()?;
        let actor = self.actor_config_for(obs_dim).init(rng);
        let critic1 = self.critic_config_for(obs_dim).init(rng);
        let critic2 = self.critic_config_for(obs_dim).init(rng);
        Ok(Td3::from_networks(self.clone(), actor, critic1, critic2))
    }
}

/// One critic with its target, optimiser and buffers.
#[derive(Debug, Clone)]
pub struct Critic {
    /// The online network.
    pub net: Mlp,
    /// The target network.
    pub target: Mlp,
    /// Its optimiser.
    pub opt: Adam,
    grads: Vec<f32>,
    cache: MlpCache,
    target_cache: MlpCache,
    target_q: Vec<f32>,
}

impl Critic {
    fn new(net: Mlp, adam: AdamConfig) -> Self {
        let n = net.num_params();
        Self {
            target: net.clone(),
            opt: Adam::new(n, adam),
            grads: vec![0.0; n],
            net,
            cache: MlpCache::new(),
            target_cache: MlpCache::new(),
            target_q: Vec::new(),
        }
    }

    fn eval_target(&mut self, input: &[f32], n: usize) {
        let q = self.target.forward(input, n, &mut self.target_cache);
        self.target_q.clear();
        self.target_q.extend_from_slice(q);
    }

    /// One MSE regression step towards `y`; returns the loss.
    fn regress(&mut self, input: &[f32], y: &[f32], lr: f32) -> f32 {
        let n = y.len();
        let q = self.net.forward(input, n, &mut self.cache).to_vec();
        let mut g = vec![0.0f32; n];
        let mut loss = 0.0f64;
        let inv = 2.0 / n as f32;
        for i in 0..n {
            let e = q[i] - y[i];
            loss += f64::from(e * e);
            g[i] = inv * e;
        }
        self.grads.iter_mut().for_each(|x| *x = 0.0);
        self.net
            .backward(&mut self.cache, &g, Some(&mut self.grads), None);
        self.opt.step(self.net.params_mut(), &self.grads, lr);
        (loss / n as f64) as f32
    }
}

/// The TD3 agent: actor, twin critics, their targets and optimisers.
#[derive(Debug, Clone)]
pub struct Td3 {
    /// Hyperparameters.
    pub config: Td3Config,
    /// The actor π.
    pub actor: Mlp,
    /// The actor's target.
    pub actor_target: Mlp,
    /// The actor's optimiser.
    pub actor_opt: Adam,
    /// Critic 1 (also used for the actor loss and for forecasting).
    pub critic1: Critic,
    /// Critic 2.
    pub critic2: Critic,
    /// Critic updates done so far.
    pub n_updates: u64,
    /// The feasible set actions are projected onto ([`Td3Config::feasible_actions`]).
    pub feasible: Option<FeasibleSet>,
    /// Buffers of the two halves of the batch (see [`Td3::train_step`]).
    halves: [Half; 2],
    critic_in: Vec<f32>,
    next_in: Vec<f32>,
    y: Vec<f32>,
}

/// Losses of one [`Td3::train_step`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrainLosses {
    /// Sum of both critics' MSE.
    pub critic: f32,
    /// `−mean Q1(s, π(s))`, when the actor was updated.
    pub actor: Option<f32>,
}

impl Td3 {
    /// Builds an agent around given online networks (targets copied, fresh optimisers).
    #[must_use]
    pub fn from_networks(config: Td3Config, actor: Mlp, critic1: Mlp, critic2: Mlp) -> Self {
        let na = actor.num_params();
        Self {
            actor_target: actor.clone(),
            actor_opt: Adam::new(na, config.adam),
            critic1: Critic::new(critic1, config.adam),
            critic2: Critic::new(critic2, config.adam),
            actor,
            config,
            n_updates: 0,
            feasible: None,
            halves: [Half::new(na), Half::new(na)],
            critic_in: Vec::new(),
            next_in: Vec::new(),
            y: Vec::new(),
        }
    }

    /// Observation width of the actor's input.
    #[must_use]
    pub fn obs_dim(&self) -> usize {
        self.actor.config().input
    }

    /// Deterministic action of the actor, scaled to `[-1, 1]`.
    #[must_use]
    pub fn act(&self, obs: &[f32]) -> [f32; ACTION_DIM] {
        let mut out = [0.0f32; ACTION_DIM];
        let mut scratch = Vec::new();
        self.actor.forward_one(obs, &mut out, &mut scratch);
        out
    }

    /// One TD3 gradient step on `batch` with learning rate `lr`.
    pub fn train_step(&mut self, batch: &Batch, lr: f32, rng: &mut impl Rng) -> TrainLosses {
        let n = batch.len();
        let d = self.obs_dim();
        let cfg = &self.config;
        // Target actions with clipped smoothing noise (the target actor runs on the two
        // halves of the batch in parallel).
        let h = split_point(n);
        {
            let (xa, xb) = batch.next_obs.split_at(h * d);
            let [ha, hb] = &mut self.halves;
            let at = &self.actor_target;
            rayon::join(
                || {
                    at.forward(xa, h, &mut ha.actor_cache);
                },
                || {
                    at.forward(xb, n - h, &mut hb.actor_cache);
                },
            );
        }
        let [ha, hb] = &self.halves;
        let next_a = |i: usize, k: usize| {
            if i < h {
                ha.actor_cache.output()[i * ACTION_DIM + k]
            } else {
                hb.actor_cache.output()[(i - h) * ACTION_DIM + k]
            }
        };
        self.next_in.clear();
        for i in 0..n {
            self.next_in
                .extend_from_slice(&batch.next_obs[i * d..(i + 1) * d]);
            for k in 0..ACTION_DIM {
                let z: f32 = StandardNormal.sample(rng);
                let eps = (z * cfg.target_policy_noise)
                    .clamp(-cfg.target_noise_clip, cfg.target_noise_clip);
                self.next_in.push((next_a(i, k) + eps).clamp(-1.0, 1.0));
            }
            if let Some(f) = &self.feasible {
                let at = self.next_in.len() - ACTION_DIM;
                f.project(&mut self.next_in[at..]);
            }
        }
        let (c1, c2) = (&mut self.critic1, &mut self.critic2);
        let next_in = &self.next_in;
        rayon::join(|| c1.eval_target(next_in, n), || c2.eval_target(next_in, n));
        self.y.clear();
        for i in 0..n {
            let q = self.critic1.target_q[i].min(self.critic2.target_q[i]);
            self.y
                .push(batch.rewards[i] + (1.0 - batch.terminated[i]) * cfg.gamma * q);
        }
        build_critic_input(&mut self.critic_in, &batch.obs, &batch.actions, n, d);
        let (c1, c2) = (&mut self.critic1, &mut self.critic2);
        let (input, y) = (&self.critic_in, &self.y);
        let (l1, l2) = rayon::join(|| c1.regress(input, y, lr), || c2.regress(input, y, lr));
        self.n_updates += 1;
        let mut actor_loss = None;
        if self
            .n_updates
            .is_multiple_of(u64::from(self.config.policy_delay))
        {
            actor_loss = Some(self.actor_update(&batch.obs, n, lr));
            let tau = self.config.tau;
            let (c1, c2) = (&mut self.critic1, &mut self.critic2);
            rayon::join(
                || c1.target.soft_update_from(&c1.net, tau),
                || c2.target.soft_update_from(&c2.net, tau),
            );
            self.actor_target.soft_update_from(&self.actor, tau);
        }
        TrainLosses {
            critic: l1 + l2,
            actor: actor_loss,
        }
    }

    /// The delayed actor step: `−mean Q1(s, π(s))` (plus the feasible-set penalty),
    /// computed on the two halves of the batch in parallel and their gradients summed.
    fn actor_update(&mut self, obs: &[f32], n: usize, lr: f32) -> f32 {
        let h = split_point(n);
        let (oa, ob) = obs.split_at(h * self.obs_dim());
        let [ha, hb] = &mut self.halves;
        let (actor, critic) = (&self.actor, &self.critic1.net);
        let (feasible, penalty) = (self.feasible.as_ref(), self.config.action_penalty);
        let (la, lb) = rayon::join(
            || ha.actor_loss_grads(actor, critic, feasible, penalty, oa, n),
            || hb.actor_loss_grads(actor, critic, feasible, penalty, ob, n),
        );
        for (a, &b) in ha.grads.iter_mut().zip(&hb.grads) {
            *a += b;
        }
        self.actor_opt.step(self.actor.params_mut(), &ha.grads, lr);
        (la + lb) as f32
    }
}

/// Where the batch is cut in two for the parts of a step that split it across the
/// cores: halves of at least 32 rows, else no split (tiny batches in tests).
fn split_point(n: usize) -> usize {
    if n >= 64 {
        n / 2
    } else {
        n
    }
}

/// Buffers for one half of the batch: the actor's and the critic's caches, the critic
/// input and the half's actor gradient.
#[derive(Debug, Clone)]
struct Half {
    actor_cache: MlpCache,
    pi_cache: MlpCache,
    critic_in: Vec<f32>,
    acts: Vec<f32>,
    q_grad: Vec<f32>,
    grad_in: Vec<f32>,
    grad_a: Vec<f32>,
    grads: Vec<f32>,
}

impl Half {
    fn new(actor_params: usize) -> Self {
        Self {
            actor_cache: MlpCache::new(),
            pi_cache: MlpCache::new(),
            critic_in: Vec::new(),
            acts: Vec::new(),
            q_grad: Vec::new(),
            grad_in: Vec::new(),
            grad_a: Vec::new(),
            grads: vec![0.0; actor_params],
        }
    }

    /// This half's share of the actor loss over a batch of `total` rows, and its
    /// gradient written into `self.grads`. Empty halves give zero.
    fn actor_loss_grads(
        &mut self,
        actor: &Mlp,
        critic: &Mlp,
        feasible: Option<&FeasibleSet>,
        penalty: f32,
        obs: &[f32],
        total: usize,
    ) -> f64 {
        self.grads.iter_mut().for_each(|x| *x = 0.0);
        let d = actor.config().input;
        let m = obs.len() / d;
        if m == 0 {
            return 0.0;
        }
        let inv = 1.0 / total as f32;
        // The raw actor output stays in `actor_cache`; `acts` is the projected copy.
        self.acts.clear();
        self.acts
            .extend_from_slice(actor.forward(obs, m, &mut self.actor_cache));
        if let Some(f) = feasible {
            self.acts
                .chunks_exact_mut(ACTION_DIM)
                .for_each(|u| f.project(u));
        }
        build_critic_input(&mut self.critic_in, obs, &self.acts, m, d);
        let q = critic.forward(&self.critic_in, m, &mut self.pi_cache);
        let mut loss = -q.iter().map(|&v| f64::from(v)).sum::<f64>() * f64::from(inv);
        self.q_grad.clear();
        self.q_grad.resize(m, -inv);
        self.grad_in.resize(m * (d + ACTION_DIM), 0.0);
        critic.backward(
            &mut self.pi_cache,
            &self.q_grad,
            None,
            Some(&mut self.grad_in),
        );
        self.grad_a.clear();
        for row in self.grad_in.chunks_exact(d + ACTION_DIM) {
            self.grad_a.extend_from_slice(&row[d..]);
        }
        if let Some(f) = feasible {
            let w = penalty * inv;
            for (u, g) in self
                .actor_cache
                .output()
                .chunks_exact(ACTION_DIM)
                .zip(self.grad_a.chunks_exact_mut(ACTION_DIM))
            {
                loss += f64::from(f.backward(u, g, w));
            }
        }
        actor.backward(
            &mut self.actor_cache,
            &self.grad_a,
            Some(&mut self.grads),
            None,
        );
        loss
    }
}

/// Row-wise concatenation `[obs | actions]` of `n` rows, observations `d` wide.
fn build_critic_input(out: &mut Vec<f32>, obs: &[f32], actions: &[f32], n: usize, d: usize) {
    out.clear();
    for i in 0..n {
        out.extend_from_slice(&obs[i * d..(i + 1) * d]);
        out.extend_from_slice(&actions[i * ACTION_DIM..(i + 1) * ACTION_DIM]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rl::replay::ReplayBuffer;
    use rand::SeedableRng;

    fn small() -> Td3Config {
        Td3Config {
            net_arch: vec![16, 16],
            batch_size: 32,
            ..Td3Config::default()
        }
    }

    #[test]
    fn validation_names_fields() {
        let c = Td3Config {
            gamma: 1.0,
            ..Td3Config::default()
        };
        assert!(c.validate().unwrap_err().to_string().contains("td3.gamma"));
        let c = Td3Config {
            net_arch: vec![],
            ..Td3Config::default()
        };
        assert!(c.validate().unwrap_err().to_string().contains("net_arch"));
        Td3Config::default().validate().unwrap();
    }

    /// On a one-state bandit with terminal transitions, the critic learns the reward of the
    /// stored action and the actor moves towards the rewarded action.
    #[test]
    fn learns_a_bandit() {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(0);
        let mut td3 = small().init(&mut rng).unwrap();
        let mut buf = ReplayBuffer::new(4096);
        let obs = [0.5f32; OBS_DIM];
        for _ in 0..4096 {
            let a: [f32; 3] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
            // Reward peaks at a = (0.5, -0.5, 0).
            let r = -((a[0] - 0.5).powi(2) + (a[1] + 0.5).powi(2) + a[2].powi(2));
            buf.push(&obs, &a, r, &obs, true);
        }
        let mut batch = Batch::default();
        let mut last = f32::INFINITY;
        for _ in 0..6000 {
            buf.sample(64, &mut rng, &mut batch);
            last = td3.train_step(&batch, 2e-3, &mut rng).critic;
        }
        assert!(last < 0.02, "critic loss {last}");
        let a = td3.act(&obs);
        assert!(
            (a[0] - 0.5).abs() < 0.15 && (a[1] + 0.5).abs() < 0.15 && a[2].abs() < 0.15,
            "{a:?}"
        );
    }

    /// The projection matches the environment's clip, and its backward pass (with the
    /// penalty) matches finite differences of `L(u) = c·project(u) + w·(norm(u) − 1)₊²`.
    #[test]
    fn feasible_set_projects_like_the_environment_with_exact_gradients() {
        // The paper's ellipsoid (closed-form gradients) and an asymmetric one (the exact
        // projection, central-difference Jacobian inside `backward`).
        let asym = crate::robot::RobotConfig {
            max_lateral: 0.05,
            max_rotation_deg: 25.0,
            step_set: crate::robot::StepSet::AsymmetricEllipsoid {
                max_inward: 0.02,
                max_toe_in_deg: 10.0,
            },
            ..crate::robot::RobotConfig::default()
        };
        for robot in [crate::robot::RobotConfig::default(), asym] {
            let f = FeasibleSet::of_robot(&robot);
            let clip = crate::env::sim::StepClip::new(&robot);
            let (_, hi) = robot.action_box();
            let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(3);
            let c = [0.7f32, -1.3, 0.4];
            let w = 0.8f32;
            let loss = |u: &[f32; 3]| -> f64 {
                let mut p = *u;
                f.project(&mut p);
                let e = f64::from(f.norm(u));
                (0..3).map(|k| f64::from(c[k] * p[k])).sum::<f64>()
                    + f64::from(w) * (e - 1.0).max(0.0).powi(2)
            };
            let mut outside = 0;
            for _ in 0..500 {
                let u: [f32; 3] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
                // Same step as the environment's clip (physical units).
                let mut p = u;
                f.project(&mut p);
                let d = clip.clip_canonical(std::array::from_fn(|k| f64::from(u[k]) * hi[k]));
                for k in 0..3 {
                    assert!(
                        (f64::from(p[k]) * hi[k] - d[k]).abs() < 1e-6 * hi[k],
                        "{u:?}"
                    );
                }
                if f.norm(&u) < 1.01 || u.iter().any(|v| v.abs() < 0.02) {
                    continue; // keep the finite differences off the kinks
                }
                outside += 1;
                let mut g = c;
                let pen = f.backward(&u, &mut g, w);
                assert!(pen > 0.0);
                for k in 0..3 {
                    let h = 1e-3f32;
                    let (mut up, mut dn) = (u, u);
                    up[k] += h;
                    dn[k] -= h;
                    let fd = (loss(&up) - loss(&dn)) / (2.0 * f64::from(h));
                    assert!(
                        (fd - f64::from(g[k])).abs() < 2e-3,
                        "{u:?} axis {k}: {fd} vs {}",
                        g[k]
                    );
                }
            }
            assert!(outside > 100);
            // Inside: identity and no penalty.
            let mut g = c;
            assert_eq!(f.backward(&[0.2, 0.1, -0.1], &mut g, w), 0.0);
            assert_eq!(g, c);
        }
    }

    #[test]
    fn the_actor_step_split_over_two_halves_equals_one_pass_over_the_batch() {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(11);
        let mut td3 = Td3Config {
            net_arch: vec![24, 16],
            feasible_actions: true,
            action_penalty: 0.5,
            ..Td3Config::default()
        }
        .init(&mut rng)
        .unwrap();
        td3.feasible = Some(FeasibleSet::of_robot(&crate::robot::RobotConfig::default()));
        let n = 130; // odd halves would be a bug too: 65 + 65
        assert_eq!(split_point(n), 65);
        let obs: Vec<f32> = (0..n * OBS_DIM)
            .map(|_| rng.random_range(-2.0..2.0))
            .collect();
        // Reference: one Half over the whole batch.
        let mut whole = Half::new(td3.actor.num_params());
        let want_loss = whole.actor_loss_grads(
            &td3.actor,
            &td3.critic1.net,
            td3.feasible.as_ref(),
            0.5,
            &obs,
            n,
        );
        let mut reference = td3.actor.clone();
        let mut opt = td3.actor_opt.clone();
        opt.step(reference.params_mut(), &whole.grads, 1e-3);
        // The split step.
        let loss = td3.actor_update(&obs, n, 1e-3);
        assert!((f64::from(loss) - want_loss).abs() < 1e-5 * want_loss.abs().max(1.0));
        let (sum, one) = (&td3.halves[0].grads, &whole.grads);
        let scale = one.iter().fold(0.0f32, |m, g| m.max(g.abs()));
        assert!(scale > 0.0);
        for (a, b) in sum.iter().zip(one) {
            assert!((a - b).abs() <= 1e-5 * scale, "{a} vs {b}");
        }
        for (a, b) in td3.actor.params().iter().zip(reference.params()) {
            assert!((a - b).abs() < 1e-5, "{a} vs {b}");
        }
    }

    #[test]
    fn targets_track_slowly() {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(1);
        let mut td3 = small().init(&mut rng).unwrap();
        let before = td3.actor_target.params().to_vec();
        let mut buf = ReplayBuffer::new(64);
        for _ in 0..64 {
            buf.push(&[0.1; 8], &[0.2; 3], -1.0, &[0.1; 8], false);
        }
        let mut batch = Batch::default();
        buf.sample(32, &mut rng, &mut batch);
        let l = td3.train_step(&batch, 1e-3, &mut rng);
        assert!(
            l.actor.is_none(),
            "policy delay 2: no actor update on the first step"
        );
        assert_eq!(td3.actor_target.params(), &before[..]);
        let l = td3.train_step(&batch, 1e-3, &mut rng);
        assert!(l.actor.is_some());
        let moved: f32 = td3
            .actor_target
            .params()
            .iter()
            .zip(&before)
            .map(|(a, b)| (a - b).abs())
            .sum();
        assert!(moved > 0.0);
    }
}
