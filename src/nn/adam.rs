//! Adam optimiser over a flat parameter vector, matching `torch.optim.Adam`
//! (no weight decay, no AMSGrad):
//!
//! ```text
//! m = beta1 * m + (1 - beta1) * g
//! v = beta2 * v + (1 - beta2) * g^2
//! p -= lr * m_hat / (sqrt(v_hat) + eps),  m_hat = m / (1 - beta1^t),  v_hat = v / (1 - beta2^t)
//! ```
//!
//! The element-wise operation order follows PyTorch's single-tensor
//! implementation (`denom = sqrt(v) / sqrt(1 - beta2^t) + eps`,
//! `p -= (lr / (1 - beta1^t)) * m / denom`, bias corrections in f64).
//!
//! Use it with [`super::mlp::Mlp::params_mut`] and a gradient buffer in the same layout.

use serde::{Deserialize, Serialize};

/// Adam hyper-parameters (PyTorch defaults via [`Default`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct AdamConfig {
    /// First-moment decay (default `0.9`).
    pub beta1: f32,
    /// Second-moment decay (default `0.999`).
    pub beta2: f32,
    /// Added to `sqrt(v_hat)` in the denominator (default `1e-8`).
    pub eps: f32,
}

impl Default for AdamConfig {
    fn default() -> Self {
        AdamConfig {
            beta1: 0.9,
            beta2: 0.999,
            eps: 1e-8,
        }
    }
}

/// Adam state for one flat parameter vector.
#[derive(Clone, Debug, PartialEq)]
pub struct Adam {
    m: Vec<f32>,
    v: Vec<f32>,
    t: u64,
    config: AdamConfig,
}

impl Adam {
    /// Fresh optimiser state (zero moments, step 0) for `num_params` parameters.
    #[must_use]
    pub fn new(num_params: usize, config: AdamConfig) -> Adam {
        Adam {
            m: vec![0.0; num_params],
            v: vec![0.0; num_params],
            t: 0,
            config,
        }
    }

    /// Restores a state saved with [`Adam::state`]; `m` and `v` must have equal lengths.
    ///
    /// # Errors
    /// A message when the lengths differ.
    pub fn from_state(
        m: Vec<f32>,
        v: Vec<f32>,
        t: u64,
        config: AdamConfig,
    ) -> Result<Adam, String> {
        if m.len() != v.len() {
            return Err(format!(
                "Adam::from_state: m has {} values but v has {}",
                m.len(),
                v.len()
            ));
        }
        Ok(Adam { m, v, t, config })
    }

    /// Like [`Adam::from_state`], also checking the length against the parameter count.
    ///
    /// # Errors
    /// A message when a length is wrong.
    pub fn from_state_checked(
        m: Vec<f32>,
        v: Vec<f32>,
        t: u64,
        config: AdamConfig,
        num_params: usize,
    ) -> Result<Adam, String> {
        if m.len() != num_params {
            return Err(format!(
                "Adam::from_state: state has {} values, network has {num_params} parameters",
                m.len()
            ));
        }
        Self::from_state(m, v, t, config)
    }

    /// `(m, v, t)`: first moments, second moments and the number of steps taken.
    #[must_use]
    pub fn state(&self) -> (&[f32], &[f32], u64) {
        (&self.m, &self.v, self.t)
    }

    /// Hyper-parameters.
    #[must_use]
    pub fn config(&self) -> &AdamConfig {
        &self.config
    }

    /// Number of parameters this state is for.
    #[must_use]
    pub fn num_params(&self) -> usize {
        self.m.len()
    }

    /// Number of steps taken.
    #[must_use]
    pub fn steps(&self) -> u64 {
        self.t
    }

    /// One Adam step: updates `params` in place from `grads` with learning rate `lr`.
    ///
    /// # Panics
    /// If `params` or `grads` do not have [`Adam::num_params`] values.
    pub fn step(&mut self, params: &mut [f32], grads: &[f32], lr: f32) {
        assert_eq!(params.len(), self.m.len(), "Adam::step: params length");
        assert_eq!(grads.len(), self.m.len(), "Adam::step: grads length");
        self.t += 1;
        let AdamConfig { beta1, beta2, eps } = self.config;
        let t = self.t as f64;
        let bc1 = 1.0 - f64::from(beta1).powf(t);
        let bc2 = 1.0 - f64::from(beta2).powf(t);
        let step_size = (f64::from(lr) / bc1) as f32;
        let bc2_sqrt = bc2.sqrt() as f32;
        let w1 = 1.0 - beta1;
        let w2 = 1.0 - beta2;
        for (((p, &g), m), v) in params
            .iter_mut()
            .zip(grads)
            .zip(self.m.iter_mut())
            .zip(self.v.iter_mut())
        {
            // torch: exp_avg.lerp_(grad, 1 - beta1)
            *m += w1 * (g - *m);
            // torch: exp_avg_sq.mul_(beta2).addcmul_(grad, grad, value = 1 - beta2)
            *v = *v * beta2 + w2 * g * g;
            let denom = v.sqrt() / bc2_sqrt + eps;
            *p -= step_size * (*m / denom);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GRADS: [[f32; 2]; 3] = [[0.1, -2.0], [0.3, 0.5], [-0.2, 1.0]];

    fn run(cfg: AdamConfig, lr: f32) -> Vec<[f32; 2]> {
        let mut p = [0.5f32, -1.5];
        let mut adam = Adam::new(2, cfg);
        GRADS
            .iter()
            .map(|g| {
                adam.step(&mut p, g, lr);
                p
            })
            .collect()
    }

    /// Expected values computed in f64 with the PyTorch formula
    /// `p -= lr * m_hat / (sqrt(v_hat) + eps)`.
    #[test]
    fn matches_pytorch_default_hyperparameters() {
        let want = [
            [0.4900000009999999, -1.49000000005],
            [0.480822190220559, -1.4853053183701335],
            [0.4782431522889793, -1.4848309838264913],
        ];
        let got = run(AdamConfig::default(), 0.01);
        for (g, w) in got.iter().zip(&want) {
            for i in 0..2 {
                assert!(
                    (f64::from(g[i]) - w[i]).abs() < 2e-6,
                    "got {g:?} want {w:?}"
                );
            }
        }
    }

    /// Large eps so its placement (outside the sqrt, after bias correction) matters.
    #[test]
    fn matches_pytorch_large_eps() {
        let cfg = AdamConfig {
            beta1: 0.8,
            beta2: 0.99,
            eps: 0.1,
        };
        let want = [
            [0.475, -1.4523809523809523],
            [0.44242673545634603, -1.4327247903122946],
            [0.4356880460770412, -1.4344576132663143],
        ];
        let got = run(cfg, 0.05);
        for (g, w) in got.iter().zip(&want) {
            for i in 0..2 {
                assert!(
                    (f64::from(g[i]) - w[i]).abs() < 2e-6,
                    "got {g:?} want {w:?}"
                );
            }
        }
    }

    #[test]
    fn state_round_trip() {
        let mut p = [0.5f32, -1.5];
        let mut a = Adam::new(2, AdamConfig::default());
        a.step(&mut p, &GRADS[0], 0.01);
        let (m, v, t) = a.state();
        assert_eq!(t, 1);
        assert!((m[1] - -0.2).abs() < 1e-7);
        assert!((v[1] - 0.004).abs() < 1e-7);
        let mut b = Adam::from_state(m.to_vec(), v.to_vec(), t, *a.config()).unwrap();
        assert_eq!(a, b);
        let mut q = p;
        a.step(&mut p, &GRADS[1], 0.01);
        b.step(&mut q, &GRADS[1], 0.01);
        assert_eq!(p, q);
        assert!(Adam::from_state(vec![0.0; 2], vec![0.0; 3], 1, AdamConfig::default()).is_err());
        assert!(
            Adam::from_state_checked(vec![0.0; 2], vec![0.0; 2], 1, AdamConfig::default(), 3)
                .is_err()
        );
    }
}
