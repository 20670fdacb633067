//! The replay buffer: a ring of transitions stored as a struct of arrays.

use crate::env::{ACTION_DIM, OBS_DIM};
use rand::Rng;

/// A sampled minibatch, row-major, reused between samples.
#[derive(Debug, Clone, Default)]
pub struct Batch {
    /// Observations, `n × obs_dim` (the buffer's observation width).
    pub obs: Vec<f32>,
    /// Actions (scaled to `[-1, 1]`), `n × ACTION_DIM`.
    pub actions: Vec<f32>,
    /// Rewards, `n`.
    pub rewards: Vec<f32>,
    /// Next observations, `n × obs_dim`.
    pub next_obs: Vec<f32>,
    /// 1.0 where the transition terminated the MDP (not where it was truncated), `n`.
    pub terminated: Vec<f32>,
}

impl Batch {
    /// Rows in the batch.
    #[must_use]
    pub fn len(&self) -> usize {
        self.rewards.len()
    }
    /// No rows.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.rewards.is_empty()
    }
}

/// A fixed-capacity FIFO of transitions (oldest overwritten first).
#[derive(Debug, Clone, PartialEq)]
pub struct ReplayBuffer {
    capacity: usize,
    obs_dim: usize,
    len: usize,
    pos: usize,
    obs: Vec<f32>,
    actions: Vec<f32>,
    rewards: Vec<f32>,
    next_obs: Vec<f32>,
    terminated: Vec<f32>,
}

impl ReplayBuffer {
    /// An empty buffer holding up to `capacity` transitions (allocated up front).
    ///
    /// # Panics
    /// If `capacity == 0` (configs are validated before).
    #[must_use]
    pub fn new(capacity: usize) -> Self {
        Self::with_obs_dim(capacity, OBS_DIM)
    }

    /// [`ReplayBuffer::new`] for observations of `obs_dim` floats (a model that sees
    /// several obstacles, [`crate::env::obs::obs_dim`]).
    ///
    /// # Panics
    /// If `capacity == 0` or `obs_dim == 0`.
    #[must_use]
    pub fn with_obs_dim(capacity: usize, obs_dim: usize) -> Self {
        assert!(capacity > 0, "replay capacity must be > 0");
        assert!(obs_dim > 0, "observation width must be > 0");
        Self {
            capacity,
            obs_dim,
            len: 0,
            pos: 0,
            obs: vec![0.0; capacity * obs_dim],
            actions: vec![0.0; capacity * ACTION_DIM],
            rewards: vec![0.0; capacity],
            next_obs: vec![0.0; capacity * obs_dim],
            terminated: vec![0.0; capacity],
        }
    }

    /// Stored transitions.
    #[must_use]
    pub fn len(&self) -> usize {
        self.len
    }
    /// No transition stored.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
    /// Capacity.
    #[must_use]
    pub fn capacity(&self) -> usize {
        self.capacity
    }
    /// Observation width.
    #[must_use]
    pub fn obs_dim(&self) -> usize {
        self.obs_dim
    }

    /// Appends one transition.
    ///
    /// # Panics
    /// If an observation is not [`ReplayBuffer::obs_dim`] long (a caller bug).
    pub fn push(
        &mut self,
        obs: &[f32],
        action: &[f32; ACTION_DIM],
        reward: f32,
        next_obs: &[f32],
        terminated: bool,
    ) {
        let d = self.obs_dim;
        let i = self.pos;
        self.obs[i * d..(i + 1) * d].copy_from_slice(obs);
        self.actions[i * ACTION_DIM..(i + 1) * ACTION_DIM].copy_from_slice(action);
        self.rewards[i] = reward;
        self.next_obs[i * d..(i + 1) * d].copy_from_slice(next_obs);
        self.terminated[i] = if terminated { 1.0 } else { 0.0 };
        self.pos = (self.pos + 1) % self.capacity;
        self.len = (self.len + 1).min(self.capacity);
    }

    /// Samples `n` transitions uniformly with replacement into `batch`.
    ///
    /// # Panics
    /// If the buffer is empty.
    pub fn sample(&self, n: usize, rng: &mut impl Rng, batch: &mut Batch) {
        assert!(self.len > 0, "sampling an empty replay buffer");
        let d = self.obs_dim;
        batch.obs.resize(n * d, 0.0);
        batch.actions.resize(n * ACTION_DIM, 0.0);
        batch.rewards.resize(n, 0.0);
        batch.next_obs.resize(n * d, 0.0);
        batch.terminated.resize(n, 0.0);
        for r in 0..n {
            let i = rng.random_range(0..self.len);
            batch.obs[r * d..(r + 1) * d].copy_from_slice(&self.obs[i * d..(i + 1) * d]);
            batch.actions[r * ACTION_DIM..(r + 1) * ACTION_DIM]
                .copy_from_slice(&self.actions[i * ACTION_DIM..(i + 1) * ACTION_DIM]);
            batch.rewards[r] = self.rewards[i];
            batch.next_obs[r * d..(r + 1) * d].copy_from_slice(&self.next_obs[i * d..(i + 1) * d]);
            batch.terminated[r] = self.terminated[i];
        }
    }

    /// The raw arrays `(obs, actions, rewards, next_obs, terminated)` of the stored slots
    /// and the ring position (checkpointing).
    #[must_use]
    pub fn raw(&self) -> (usize, usize, [&[f32]; 5]) {
        (
            self.len,
            self.pos,
            [
                &self.obs,
                &self.actions,
                &self.rewards,
                &self.next_obs,
                &self.terminated,
            ],
        )
    }

    /// Rebuilds a buffer of observations `obs_dim` wide from [`ReplayBuffer::raw`] parts.
    ///
    /// # Errors
    /// A message when lengths do not match the capacity or `len`/`pos` are out of range.
    pub fn from_raw(
        capacity: usize,
        obs_dim: usize,
        len: usize,
        pos: usize,
        arrays: [Vec<f32>; 5],
    ) -> Result<Self, String> {
        let [obs, actions, rewards, next_obs, terminated] = arrays;
        if capacity == 0 || obs_dim == 0 || len > capacity || pos >= capacity {
            return Err(format!(
                "replay buffer: len {len} / pos {pos} out of range for capacity {capacity}"
            ));
        }
        if obs.len() != capacity * obs_dim
            || actions.len() != capacity * ACTION_DIM
            || rewards.len() != capacity
            || next_obs.len() != capacity * obs_dim
            || terminated.len() != capacity
        {
            return Err("replay buffer: array lengths do not match its capacity".into());
        }
        Ok(Self {
            capacity,
            obs_dim,
            len,
            pos,
            obs,
            actions,
            rewards,
            next_obs,
            terminated,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn ring_overwrites_oldest_and_samples_stored_rows() {
        let mut b = ReplayBuffer::new(3);
        for k in 0..5 {
            let v = k as f32;
            b.push(&[v; 8], &[v; 3], v, &[v + 0.5; 8], k % 2 == 0);
        }
        assert_eq!(b.len(), 3);
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(0);
        let mut batch = Batch::default();
        b.sample(100, &mut rng, &mut batch);
        for r in 0..100 {
            let v = batch.rewards[r];
            assert!((2.0..=4.0).contains(&v), "only the last 3 remain, got {v}");
            assert_eq!(batch.obs[r * 8], v);
            assert_eq!(batch.next_obs[r * 8 + 7], v + 0.5);
            assert_eq!(
                batch.terminated[r],
                if (v as i32) % 2 == 0 { 1.0 } else { 0.0 }
            );
        }
        let (len, pos, arrays) = b.raw();
        let arrays = arrays.map(<[f32]>::to_vec);
        let c = ReplayBuffer::from_raw(3, 8, len, pos, arrays.clone()).unwrap();
        assert_eq!(b, c);
        assert!(ReplayBuffer::from_raw(3, 14, len, pos, arrays).is_err());
        assert!(ReplayBuffer::from_raw(3, 8, 4, 0, Default::default()).is_err());
        // A wider buffer stores and samples rows of its width.
        let mut w = ReplayBuffer::with_obs_dim(2, 14);
        w.push(&[1.0; 14], &[0.0; 3], 1.0, &[2.0; 14], false);
        w.sample(4, &mut rng, &mut batch);
        assert_eq!(batch.obs, vec![1.0; 4 * 14]);
        assert_eq!(batch.next_obs, vec![2.0; 4 * 14]);
    }
}
