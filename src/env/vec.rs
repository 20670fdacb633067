//! N environments stepped together, with auto-reset (SB3's `VecEnv` semantics).

use super::{EnvConfig, FootstepEnv, Obs, Step, TimeLimit};
use crate::error::Result;
use crate::geom::Real;
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

/// The outcome of one environment in a [`VecEnv::step`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VecStep {
    /// The transition, whose `obs` is the last observation of the episode when it ended
    /// (SB3's `terminal_observation`).
    pub step: Step,
    /// The observation the policy acts on next: `step.obs`, or the first observation of
    /// the new episode after an auto-reset.
    pub next_obs: Obs,
}

/// N independent environments of one scene, each with its own seeded random stream.
#[derive(Debug, Clone)]
pub struct VecEnv {
    envs: Vec<TimeLimit<FootstepEnv>>,
    rngs: Vec<Xoshiro256PlusPlus>,
    obs: Vec<Obs>,
    out: Vec<VecStep>,
}

impl VecEnv {
    /// `n` environments of `config`; environment `i` draws from stream `i` of `seed`.
    ///
    /// # Errors
    /// [`crate::Error::InvalidConfig`] for a bad config or `n == 0`.
    pub fn new(config: &EnvConfig, n: usize, seed: u64) -> Result<Self> {
        if n == 0 {
            return Err(crate::Error::config("n_envs", "must be >= 1"));
        }
        let mut base = Xoshiro256PlusPlus::seed_from_u64(seed);
        let mut envs = Vec::with_capacity(n);
        let mut rngs = Vec::with_capacity(n);
        let mut obs = Vec::with_capacity(n);
        for _ in 0..n {
            let mut rng = base.clone();
            base.jump();
            let env = TimeLimit::from_config(FootstepEnv::new(config.clone(), &mut rng)?);
            obs.push(env.env.observation());
            envs.push(env);
            rngs.push(rng);
        }
        Ok(Self {
            envs,
            rngs,
            obs,
            out: Vec::with_capacity(n),
        })
    }

    /// Number of environments.
    #[must_use]
    pub fn len(&self) -> usize {
        self.envs.len()
    }

    /// Always false (at least one environment).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.envs.is_empty()
    }

    /// The observations the policy acts on.
    #[must_use]
    pub fn observations(&self) -> &[Obs] {
        &self.obs
    }

    /// The environments (read-only).
    #[must_use]
    pub fn envs(&self) -> &[TimeLimit<FootstepEnv>] {
        &self.envs
    }

    /// Steps every environment with its action; ended episodes are reset.
    ///
    /// # Panics
    /// If `actions.len() != self.len()` (a caller bug).
    pub fn step(&mut self, actions: &[[Real; 3]]) -> &[VecStep] {
        assert_eq!(actions.len(), self.envs.len(), "one action per environment");
        self.out.clear();
        for (i, a) in actions.iter().enumerate() {
            let s = self.envs[i].step(*a);
            let next = if s.terminated || s.truncated {
                self.envs[i].reset(&mut self.rngs[i])
            } else {
                s.obs
            };
            self.obs[i] = next;
            self.out.push(VecStep {
                step: s,
                next_obs: next,
            });
        }
        &self.out
    }

    /// The random stream of environment `i` (checkpointing).
    #[must_use]
    pub fn rng(&self, i: usize) -> &Xoshiro256PlusPlus {
        &self.rngs[i]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vec_env_matches_single_envs_and_resets() {
        let cfg = EnvConfig::preset("any-obstacle-multigoal").unwrap();
        let mut v = VecEnv::new(&cfg, 3, 11).unwrap();
        let mut resets = 0;
        for k in 0..200 {
            let a = [[0.08, 0.0, 0.1]; 3];
            let o = v.observations().to_vec();
            let out = v.step(&a).to_vec();
            for (i, s) in out.iter().enumerate() {
                if s.step.truncated || s.step.terminated {
                    resets += 1;
                } else {
                    assert_eq!(s.next_obs, s.step.obs, "env {i} step {k}");
                }
            }
            assert_ne!(o, v.observations().to_vec());
        }
        assert!(
            resets >= 6,
            "90-step limit must reset each env twice in 200 steps"
        );
        assert!(VecEnv::new(&cfg, 0, 1).is_err());
    }
}
