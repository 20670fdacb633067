//! N environments stepped together, with auto-reset (SB3's `VecEnv` semantics).

use super::{EnvConfig, FootstepEnv, Obs, Step, TimeLimit};
use crate::error::{Error, Result};
use crate::geom::{Circle, Foot, Pose2, Real};
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::{Deserialize, Serialize};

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
    /// Obstacles the policy sees ([`crate::env::obs::obs_dim`] gives the width).
    view: usize,
    /// The observations the policy acts on at that width, `n × width`.
    wide: Vec<f32>,
    /// The last step's observations at that width (before any auto-reset), `n × width`.
    stepped: Vec<f32>,
}

impl VecEnv {
    /// `n` environments of `config`; environment `i` draws from stream `i` of `seed`.
    ///
    /// # Errors
    /// [`crate::Error::InvalidConfig`] for a bad config or `n == 0`.
    pub fn new(config: &EnvConfig, n: usize, seed: u64) -> Result<Self> {
        Self::with_view(config, n, seed, 1)
    }

    /// [`VecEnv::new`] for a policy that sees `view` obstacles
    /// ([`crate::env::obs::encode_view`]; 1 to [`crate::env::obs::MAX_VIEW`]), whose
    /// observations [`VecEnv::wide_observations`] and [`VecEnv::stepped_observations`]
    /// give. The environments step exactly as with [`VecEnv::new`].
    ///
    /// # Errors
    /// As [`VecEnv::new`], and for a view out of range.
    pub fn with_view(config: &EnvConfig, n: usize, seed: u64, view: usize) -> Result<Self> {
        if !(1..=super::obs::MAX_VIEW).contains(&view) {
            return Err(crate::Error::config(
                "view_obstacles",
                format!("must be in 1..={}, got {view}", super::obs::MAX_VIEW),
            ));
        }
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
        let width = super::obs::obs_dim(view);
        let mut wide = Vec::with_capacity(n * width);
        for e in &envs {
            wide.extend_from_slice(&e.env.wide_observation(view));
        }
        Ok(Self {
            envs,
            rngs,
            obs,
            out: Vec::with_capacity(n),
            view,
            stepped: wide.clone(),
            wide,
        })
    }

    /// Width of [`VecEnv::wide_observations`]' rows.
    #[must_use]
    pub fn obs_width(&self) -> usize {
        super::obs::obs_dim(self.view)
    }

    /// The observations the policy acts on, at the view's width, one row per environment.
    #[must_use]
    pub fn wide_observations(&self) -> &[f32] {
        &self.wide
    }

    /// The last [`VecEnv::step`]'s observations at the view's width, before any
    /// auto-reset (the transitions' next observations).
    #[must_use]
    pub fn stepped_observations(&self) -> &[f32] {
        &self.stepped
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
        let w = super::obs::obs_dim(self.view);
        for (i, a) in actions.iter().enumerate() {
            let s = self.envs[i].step(*a);
            let row = i * w..(i + 1) * w;
            if self.view == 1 {
                self.stepped[row.clone()].copy_from_slice(&s.obs);
            } else {
                self.stepped[row.clone()]
                    .copy_from_slice(&self.envs[i].env.wide_observation(self.view));
            }
            let next = if s.terminated || s.truncated {
                let o = self.envs[i].reset(&mut self.rngs[i]);
                if self.view == 1 {
                    self.wide[row].copy_from_slice(&o);
                } else {
                    self.wide[row].copy_from_slice(&self.envs[i].env.wide_observation(self.view));
                }
                o
            } else {
                let (a, b) = (&mut self.wide, &self.stepped);
                a[row.clone()].copy_from_slice(&b[row]);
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

    /// Everything that decides the next steps: each environment's episode (poses, their
    /// incrementally rotated sines and cosines, obstacle, steps taken) and random stream,
    /// floats as their bit patterns so a checkpoint restores them exactly.
    #[must_use]
    pub fn state(&self) -> VecEnvState {
        let envs = self
            .envs
            .iter()
            .map(|t| {
                let e = &t.env;
                let o = e.obstacle.unwrap_or(Circle::new(0.0, 0.0, 0.0));
                let f = [
                    e.support.x,
                    e.support.y,
                    e.support.theta,
                    e.sin,
                    e.cos,
                    e.target.x,
                    e.target.y,
                    e.target.theta,
                    e.target_sin,
                    e.target_cos,
                    o.center.x,
                    o.center.y,
                    o.radius,
                ];
                EpisodeState {
                    floats: f.map(f64::to_bits),
                    support_foot: e.support_foot,
                    target_foot: e.target_foot,
                    obstacle: e.obstacle.is_some(),
                    others: e
                        .others
                        .iter()
                        .map(|c| [c.center.x, c.center.y, c.radius].map(f64::to_bits))
                        .collect(),
                    elapsed: t.elapsed,
                }
            })
            .collect();
        VecEnvState {
            envs,
            rngs: self.rngs.clone(),
        }
    }

    /// Puts every environment back in a state taken by [`VecEnv::state`] (of a vector of
    /// the same size and scene).
    ///
    /// # Errors
    /// [`Error::Checkpoint`] when the sizes differ or an obstacle is missing or extra.
    pub fn restore(&mut self, s: &VecEnvState) -> Result<()> {
        if s.envs.len() != self.envs.len() || s.rngs.len() != self.envs.len() {
            return Err(Error::Checkpoint(format!(
                "the checkpoint holds {} environments, the config asks for {}",
                s.envs.len(),
                self.envs.len()
            )));
        }
        for (i, (t, st)) in self.envs.iter_mut().zip(&s.envs).enumerate() {
            if st.obstacle != t.env.config.obstacle.is_some() {
                return Err(Error::Checkpoint(format!(
                    "environment {i}'s obstacle does not match the scene"
                )));
            }
            let f = st.floats.map(f64::from_bits);
            let e = &mut t.env;
            e.support = Pose2::new(f[0], f[1], f[2]);
            (e.sin, e.cos) = (f[3], f[4]);
            e.support_foot = st.support_foot;
            e.target = Pose2::new(f[5], f[6], f[7]);
            (e.target_sin, e.target_cos) = (f[8], f[9]);
            e.target_foot = st.target_foot;
            e.obstacle = st.obstacle.then(|| Circle::new(f[10], f[11], f[12]));
            e.others = st
                .others
                .iter()
                .map(|b| {
                    let [x, y, r] = b.map(f64::from_bits);
                    Circle::new(x, y, r)
                })
                .collect();
            t.elapsed = st.elapsed;
            self.obs[i] = e.observation();
            let w = super::obs::obs_dim(self.view);
            self.wide[i * w..(i + 1) * w].copy_from_slice(&e.wide_observation(self.view));
        }
        self.rngs.clone_from(&s.rngs);
        Ok(())
    }
}

/// The state of a [`VecEnv`] ([`VecEnv::state`]), serialisable into a checkpoint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VecEnvState {
    envs: Vec<EpisodeState>,
    rngs: Vec<Xoshiro256PlusPlus>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct EpisodeState {
    /// Support x, y, θ, sin θ, cos θ; target x, y, θ, sin, cos; obstacle x, y, r (bits).
    floats: [u64; 13],
    support_foot: Foot,
    target_foot: Foot,
    obstacle: bool,
    /// The further circles (x, y, r bits), when the scene holds several.
    #[serde(default)]
    others: Vec<[u64; 3]>,
    elapsed: u32,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The wide rows are the environments' own wide observations: before an auto-reset
    /// the last step's, after it the new episode's.
    #[test]
    fn wide_rows_follow_the_environments() {
        let mut cfg = EnvConfig::preset("general").unwrap();
        cfg.obstacle.as_mut().unwrap().count = [1, 4];
        let mut v = VecEnv::with_view(&cfg, 2, 3, 3).unwrap();
        let mut resets = 0;
        for _ in 0..300 {
            let out = v.step(&[[0.08, 0.0, 0.1], [0.05, 0.02, -0.2]]).to_vec();
            for (i, s) in out.iter().enumerate() {
                let row = &v.stepped_observations()[i * 14..(i + 1) * 14];
                assert_eq!(&row[..8], &s.step.obs[..]);
                let now = &v.wide_observations()[i * 14..(i + 1) * 14];
                assert_eq!(now, &*v.envs()[i].env.wide_observation(3));
                assert_eq!(&now[..8], &s.next_obs[..]);
                if s.step.terminated || s.step.truncated {
                    resets += 1;
                } else {
                    assert_eq!(row, now);
                }
            }
        }
        assert!(resets >= 4, "{resets}");
    }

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

    /// A vector restored from a state (through JSON, as in a checkpoint) steps exactly as
    /// the original from there on; a state of another size is refused.
    #[test]
    fn a_restored_vec_env_continues_exactly() {
        let cfg = EnvConfig::preset("any-obstacle-multigoal").unwrap();
        let mut v = VecEnv::new(&cfg, 3, 5).unwrap();
        let a = [[0.05, 0.02, 0.3], [0.08, -0.01, -0.2], [-0.02, 0.04, 0.1]];
        for _ in 0..37 {
            v.step(&a);
        }
        let json = serde_json::to_string(&v.state()).unwrap();
        let mut w = VecEnv::new(&cfg, 3, 99).unwrap();
        w.restore(&serde_json::from_str(&json).unwrap()).unwrap();
        assert_eq!(w.observations(), v.observations());
        for _ in 0..200 {
            assert_eq!(v.step(&a), w.step(&a));
        }
        let mut small = VecEnv::new(&cfg, 2, 5).unwrap();
        assert!(small.restore(&v.state()).is_err());
        // Scenes of several circles, seen three at a time, restore as exactly.
        let mut many = EnvConfig::preset("general").unwrap();
        many.obstacle.as_mut().unwrap().count = [2, 5];
        let mut v = VecEnv::with_view(&many, 2, 5, 3).unwrap();
        let a2 = [a[0], a[1]];
        for _ in 0..37 {
            v.step(&a2);
        }
        let json = serde_json::to_string(&v.state()).unwrap();
        let mut w = VecEnv::with_view(&many, 2, 99, 3).unwrap();
        w.restore(&serde_json::from_str(&json).unwrap()).unwrap();
        assert_eq!(w.wide_observations(), v.wide_observations());
        assert_eq!(v.obs_width(), 14);
        for _ in 0..200 {
            assert_eq!(v.step(&a2), w.step(&a2));
            assert_eq!(v.stepped_observations(), w.stepped_observations());
            assert_eq!(v.wide_observations(), w.wide_observations());
        }
        assert!(VecEnv::with_view(&many, 2, 5, 0).is_err());
        assert!(VecEnv::with_view(&many, 2, 5, crate::env::obs::MAX_VIEW + 1).is_err());
        let plain = EnvConfig::preset("any").unwrap();
        let mut p = VecEnv::new(&plain, 3, 5).unwrap();
        assert!(p.restore(&v.state()).is_err());
    }
}
