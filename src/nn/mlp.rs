//! Multi-layer perceptron with a flat parameter vector, batched
//! forward/backward for training and an allocation-free single-sample path.
//!
//! # Parameter layout
//!
//! All parameters live in one contiguous `Vec<f32>` (see [`Mlp::params`]).
//! Layer `l` occupies a contiguous block: first its weight matrix, then its
//! bias vector ([`LayerLayout::w_offset`], [`LayerLayout::b_offset`]).
//!
//! The weight matrix is stored **row-major `[in][out]`**, i.e. the transpose
//! of PyTorch's `nn.Linear.weight` (`[out][in]`): element
//! `params[w_offset + k * out + j]` is the weight from input `k` to output `j`.
//! With this layout a batch forward is a plain row-major `Y = X · W + b`
//! (`X` is `n × in`, row-major), the weight gradient is `dW = Xᵀ · dY`, which
//! lands directly in the same `[in][out]` layout, and the single-sample
//! forward is a sequence of contiguous AXPYs.
//!
//! Code that needs PyTorch's `[out][in]` order (serialisation, export) must use
//! [`Mlp::layer_weights`] / [`Mlp::set_layer`], which convert.
//!
//! # Batched training
//!
//! [`Mlp::forward`] records every layer's activations in an [`MlpCache`];
//! [`Mlp::backward`] then back-propagates a gradient of the output, accumulating
//! parameter gradients (`+=`) into a flat buffer with the same layout as the
//! parameters and/or writing the gradient with respect to the input.
//! Gradients are those of the *sum* over the batch; callers scale `grad_out`
//! (e.g. by `1/n`) for a mean loss.
//!
//! Matrix products go through `matmul::gemm` (single-threaded, the `gemm`
//! crate's runtime-dispatched AVX-512 / AVX2+FMA kernels).

use super::matmul::gemm;
use rand::Rng;
use serde::{Deserialize, Serialize};

/// Activation applied to the output layer.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum Activation {
    /// No activation (linear output), e.g. a critic's Q value.
    #[default]
    Identity,
    /// Hyperbolic tangent, e.g. an actor's bounded action.
    Tanh,
}

/// Architecture of an [`Mlp`]. Hidden layers use LeakyReLU.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MlpConfig {
    /// Input dimension.
    pub input: usize,
    /// Widths of the hidden layers (may be empty: a single linear layer).
    pub hidden: Vec<usize>,
    /// Output dimension.
    pub output: usize,
    /// Negative slope of the hidden LeakyReLU (PyTorch default `0.01`).
    /// Must be finite and `>= 0` (`0` gives a plain ReLU).
    pub leaky_slope: f32,
    /// Activation of the output layer.
    pub output_activation: Activation,
}

impl MlpConfig {
    /// Config with the PyTorch default LeakyReLU slope `0.01`.
    #[must_use]
    pub fn new(input: usize, hidden: Vec<usize>, output: usize, act: Activation) -> Self {
        MlpConfig {
            input,
            hidden,
            output,
            leaky_slope: 0.01,
            output_activation: act,
        }
    }

    /// Checks that all sizes are non-zero and the slope is valid.
    ///
    /// # Errors
    /// A message naming the bad size or slope.
    pub fn validate(&self) -> Result<(), String> {
        if self.input == 0 || self.output == 0 || self.hidden.contains(&0) {
            return Err(format!("MlpConfig: zero-sized layer in {self:?}"));
        }
        if !(self.leaky_slope.is_finite() && self.leaky_slope >= 0.0) {
            return Err(format!(
                "MlpConfig: leaky_slope must be finite and >= 0, got {}",
                self.leaky_slope
            ));
        }
        Ok(())
    }

    /// Layer widths `[input, hidden..., output]`.
    #[must_use]
    pub fn widths(&self) -> Vec<usize> {
        let mut w = Vec::with_capacity(self.hidden.len() + 2);
        w.push(self.input);
        w.extend_from_slice(&self.hidden);
        w.push(self.output);
        w
    }

    /// Number of parameters of a network with this config.
    #[must_use]
    pub fn num_params(&self) -> usize {
        self.widths().windows(2).map(|p| p[0] * p[1] + p[1]).sum()
    }

    /// Builds a network with PyTorch's `nn.Linear` default initialisation:
    /// every weight and bias of a layer ~ `U(-1/sqrt(fan_in), 1/sqrt(fan_in))`.
    /// Weights are drawn in PyTorch's `[out][in]` order, then the biases.
    ///
    /// # Panics
    /// If [`MlpConfig::validate`] fails.
    pub fn init(&self, rng: &mut impl Rng) -> Mlp {
        let mut mlp = Mlp::zeros(self.clone()).expect("invalid MlpConfig");
        for i in 0..mlp.layers.len() {
            let l = mlp.layers[i];
            let bound = 1.0 / (l.input as f32).sqrt();
            for j in 0..l.output {
                for k in 0..l.input {
                    mlp.params[l.w_offset + k * l.output + j] = rng.random_range(-bound..bound);
                }
            }
            for j in 0..l.output {
                mlp.params[l.b_offset + j] = rng.random_range(-bound..bound);
            }
        }
        mlp
    }
}

/// Position and shape of one layer inside the flat parameter vector.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LayerLayout {
    /// Input size (fan-in).
    pub input: usize,
    /// Output size.
    pub output: usize,
    /// Offset of the `[in][out]` row-major weight block (`input * output` values).
    pub w_offset: usize,
    /// Offset of the bias (`output` values), right after the weights.
    pub b_offset: usize,
}

/// Borrowed view of one layer (see [`Mlp::layers`]).
#[derive(Clone, Copy, Debug)]
pub struct LayerView<'a> {
    /// Input size.
    pub input: usize,
    /// Output size.
    pub output: usize,
    /// Weights, row-major **`[in][out]`** (`weights[k * output + j]`: input `k` → output `j`).
    pub weights: &'a [f32],
    /// Bias, `output` values.
    pub bias: &'a [f32],
}

/// A multi-layer perceptron: LeakyReLU hidden layers, configurable output activation.
#[derive(Clone, Debug, PartialEq)]
pub struct Mlp {
    config: MlpConfig,
    layers: Vec<LayerLayout>,
    params: Vec<f32>,
    max_width: usize,
}

/// Reusable buffers for a batched [`Mlp::forward`] / [`Mlp::backward`].
///
/// Holds the input and every layer's (post-activation) output for the last
/// batch, plus scratch for back-propagation. Buffers grow on demand and are
/// reused: no allocation happens while the batch size (and network) stay the
/// same. One cache may be shared by several networks as long as each
/// `backward` follows the `forward` of the same network.
#[derive(Clone, Debug, Default)]
pub struct MlpCache {
    n: usize,
    /// `acts[0]` = input, `acts[l + 1]` = output of layer `l` after activation.
    acts: Vec<Vec<f32>>,
    delta_a: Vec<f32>,
    delta_b: Vec<f32>,
}

impl MlpCache {
    /// Empty cache.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Batch size of the last forward pass.
    #[must_use]
    pub fn batch_size(&self) -> usize {
        self.n
    }

    /// Output (`n × output`, row-major) of the last forward pass.
    #[must_use]
    pub fn output(&self) -> &[f32] {
        self.acts.last().map_or(&[], std::vec::Vec::as_slice)
    }
}

impl Mlp {
    /// Network with the given config and all parameters zero.
    ///
    /// # Errors
    /// As [`MlpConfig::validate`].
    pub fn zeros(config: MlpConfig) -> Result<Mlp, String> {
        config.validate()?;
        let widths = config.widths();
        let mut layers = Vec::with_capacity(widths.len() - 1);
        let mut off = 0;
        for p in widths.windows(2) {
            let (i, o) = (p[0], p[1]);
            layers.push(LayerLayout {
                input: i,
                output: o,
                w_offset: off,
                b_offset: off + i * o,
            });
            off += i * o + o;
        }
        let max_width = *widths.iter().max().unwrap();
        Ok(Mlp {
            config,
            layers,
            params: vec![0.0; off],
            max_width,
        })
    }

    /// Network from a config and a flat parameter vector in this module's
    /// layout (as returned by [`Mlp::params`]), e.g. from a checkpoint.
    ///
    /// # Errors
    /// An invalid config or a parameter count that does not match it.
    pub fn from_params(config: MlpConfig, params: Vec<f32>) -> Result<Mlp, String> {
        let mut m = Mlp::zeros(config)?;
        if params.len() != m.params.len() {
            return Err(format!(
                "Mlp::from_params: expected {} parameters, got {}",
                m.params.len(),
                params.len()
            ));
        }
        m.params = params;
        Ok(m)
    }

    /// The architecture.
    #[must_use]
    pub fn config(&self) -> &MlpConfig {
        &self.config
    }

    /// Total number of parameters.
    #[must_use]
    pub fn num_params(&self) -> usize {
        self.params.len()
    }

    /// Number of linear layers (`hidden.len() + 1`).
    #[must_use]
    pub fn num_layers(&self) -> usize {
        self.layers.len()
    }

    /// Input dimension.
    #[must_use]
    pub fn input_dim(&self) -> usize {
        self.config.input
    }

    /// Output dimension.
    #[must_use]
    pub fn output_dim(&self) -> usize {
        self.config.output
    }

    /// Layout of every layer inside the flat parameter vector.
    #[must_use]
    pub fn layout(&self) -> &[LayerLayout] {
        &self.layers
    }

    /// All parameters, flat (see the module docs for the layout).
    #[must_use]
    pub fn params(&self) -> &[f32] {
        &self.params
    }

    /// All parameters, flat and mutable (e.g. for an optimiser step).
    pub fn params_mut(&mut self) -> &mut [f32] {
        &mut self.params
    }

    /// Per-layer views; weights are in the internal `[in][out]` order.
    #[must_use]
    pub fn layers(&self) -> Vec<LayerView<'_>> {
        self.layers
            .iter()
            .map(|l| LayerView {
                input: l.input,
                output: l.output,
                weights: &self.params[l.w_offset..l.b_offset],
                bias: &self.params[l.b_offset..l.b_offset + l.output],
            })
            .collect()
    }

    /// Weights of layer `i` in PyTorch's row-major **`[out][in]`** order
    /// (`w[j * in + k]`: input `k` → output `j`).
    ///
    /// # Panics
    /// If `i >= num_layers()`.
    #[must_use]
    pub fn layer_weights(&self, i: usize) -> Vec<f32> {
        let l = self.layers[i];
        let w = &self.params[l.w_offset..l.b_offset];
        let mut out = vec![0.0; l.input * l.output];
        for j in 0..l.output {
            for k in 0..l.input {
                out[j * l.input + k] = w[k * l.output + j];
            }
        }
        out
    }

    /// Bias of layer `i`.
    ///
    /// # Panics
    /// If `i >= num_layers()`.
    #[must_use]
    pub fn layer_bias(&self, i: usize) -> &[f32] {
        let l = self.layers[i];
        &self.params[l.b_offset..l.b_offset + l.output]
    }

    /// Sets layer `i` from weights in PyTorch's row-major `[out][in]` order and
    /// a bias.
    ///
    /// # Errors
    /// A bad layer index or length mismatch (nothing is changed then).
    pub fn set_layer(&mut self, i: usize, w_out_in: &[f32], b: &[f32]) -> Result<(), String> {
        let Some(&l) = self.layers.get(i) else {
            return Err(format!(
                "set_layer: layer {i} out of range ({} layers)",
                self.layers.len()
            ));
        };
        if w_out_in.len() != l.input * l.output {
            return Err(format!(
                "set_layer: layer {i} expects {}x{}={} weights, got {}",
                l.output,
                l.input,
                l.input * l.output,
                w_out_in.len()
            ));
        }
        if b.len() != l.output {
            return Err(format!(
                "set_layer: layer {i} expects {} biases, got {}",
                l.output,
                b.len()
            ));
        }
        for j in 0..l.output {
            for k in 0..l.input {
                self.params[l.w_offset + k * l.output + j] = w_out_in[j * l.input + k];
            }
        }
        self.params[l.b_offset..l.b_offset + l.output].copy_from_slice(b);
        Ok(())
    }

    /// Polyak update: `p = tau * src + (1 - tau) * p` for every parameter.
    ///
    /// # Panics
    /// If the networks have different parameter counts.
    pub fn soft_update_from(&mut self, src: &Mlp, tau: f32) {
        assert_eq!(
            self.params.len(),
            src.params.len(),
            "soft_update_from: shape mismatch"
        );
        let keep = 1.0 - tau;
        for (p, &s) in self.params.iter_mut().zip(&src.params) {
            *p = tau * s + keep * *p;
        }
    }

    /// Copies all parameters from `src` (hard update).
    ///
    /// # Panics
    /// If the networks have different parameter counts.
    pub fn copy_from(&mut self, src: &Mlp) {
        assert_eq!(
            self.params.len(),
            src.params.len(),
            "copy_from: shape mismatch"
        );
        self.params.copy_from_slice(&src.params);
    }

    #[inline]
    fn hidden_act(&self, v: &mut [f32]) {
        let s = self.config.leaky_slope;
        // Branch-free (the sign of a pre-activation is a coin flip, and a branch per
        // element mispredicts half the time): vectorises to a compare and a blend.
        for x in v {
            *x = if *x < 0.0 { *x * s } else { *x };
        }
    }

    #[inline]
    fn output_act(&self, v: &mut [f32]) {
        match self.config.output_activation {
            Activation::Identity => {}
            Activation::Tanh => v.iter_mut().for_each(|x| *x = x.tanh()),
        }
    }

    /// Single-sample forward pass: `x` has `input` values, `out` gets `output`
    /// values. `scratch` is grown once to `2 * max_width` and reused
    /// (allocation-free afterwards).
    ///
    /// # Panics
    /// On wrong `x` / `out` lengths.
    pub fn forward_one(&self, x: &[f32], out: &mut [f32], scratch: &mut Vec<f32>) {
        assert_eq!(x.len(), self.config.input, "forward_one: input length");
        assert_eq!(out.len(), self.config.output, "forward_one: output length");
        let mw = self.max_width;
        if scratch.len() < 2 * mw {
            scratch.resize(2 * mw, 0.0);
        }
        let (a, b) = scratch.split_at_mut(mw);
        let mut cur: &mut [f32] = a;
        let mut nxt: &mut [f32] = b;
        cur[..x.len()].copy_from_slice(x);
        let last = self.layers.len() - 1;
        for (li, l) in self.layers.iter().enumerate() {
            let w = &self.params[l.w_offset..l.b_offset];
            let y = &mut nxt[..l.output];
            y.copy_from_slice(&self.params[l.b_offset..l.b_offset + l.output]);
            for (k, &xk) in cur[..l.input].iter().enumerate() {
                let row = &w[k * l.output..(k + 1) * l.output];
                for (yj, &wj) in y.iter_mut().zip(row) {
                    *yj += xk * wj;
                }
            }
            if li == last {
                self.output_act(y);
            } else {
                self.hidden_act(y);
            }
            std::mem::swap(&mut cur, &mut nxt);
        }
        out.copy_from_slice(&cur[..self.config.output]);
    }

    /// Batched forward pass. `x` is `n × input` row-major; returns the
    /// `n × output` row-major output (also kept in `cache` for [`Mlp::backward`]).
    ///
    /// # Panics
    /// If `x.len() != n * input`.
    pub fn forward<'c>(&self, x: &[f32], n: usize, cache: &'c mut MlpCache) -> &'c [f32] {
        assert_eq!(x.len(), n * self.config.input, "forward: input length");
        let nl = self.layers.len();
        cache.n = n;
        cache.acts.resize_with(nl + 1, Vec::new);
        cache.acts[0].clear();
        cache.acts[0].extend_from_slice(x);
        for (li, l) in self.layers.iter().enumerate() {
            let (prev, rest) = cache.acts.split_at_mut(li + 1);
            let a = &prev[li];
            let y = &mut rest[0];
            y.resize(n * l.output, 0.0);
            let bias = &self.params[l.b_offset..l.b_offset + l.output];
            for row in y.chunks_exact_mut(l.output) {
                row.copy_from_slice(bias);
            }
            // Y[n, out] = A[n, in] · W[in, out] + Y
            gemm(
                n,
                l.input,
                l.output,
                a,
                (l.input, 1),
                &self.params[l.w_offset..l.b_offset],
                (l.output, 1),
                1.0,
                y,
            );
            if li == nl - 1 {
                self.output_act(y);
            } else {
                self.hidden_act(y);
            }
        }
        &cache.acts[nl]
    }

    /// Back-propagation after [`Mlp::forward`] on the same network and cache.
    ///
    /// * `grad_out`: `n × output` gradient of the loss w.r.t. the network output.
    /// * `grads`: if `Some`, parameter gradients (flat, same layout as
    ///   [`Mlp::params`]) are **accumulated** (`+=`) into it.
    /// * `grad_input`: if `Some`, the `n × input` gradient w.r.t. the input is
    ///   **written** (overwritten) into it.
    ///
    /// With `grads = None` only the input gradient is computed (e.g. TD3's
    /// `dQ/da` through the critic); no weight-gradient work is done then.
    ///
    /// # Panics
    /// On length mismatches or if `cache` does not hold a forward pass of this network.
    pub fn backward(
        &self,
        cache: &mut MlpCache,
        grad_out: &[f32],
        mut grads: Option<&mut [f32]>,
        mut grad_input: Option<&mut [f32]>,
    ) {
        let n = cache.n;
        let nl = self.layers.len();
        assert_eq!(
            cache.acts.len(),
            nl + 1,
            "backward: cache is not from this network"
        );
        for (i, l) in self.layers.iter().enumerate() {
            assert_eq!(cache.acts[i].len(), n * l.input, "backward: cache mismatch");
        }
        assert_eq!(
            cache.acts[nl].len(),
            n * self.config.output,
            "backward: cache mismatch"
        );
        assert_eq!(
            grad_out.len(),
            n * self.config.output,
            "backward: grad_out length"
        );
        if let Some(g) = grads.as_deref() {
            assert_eq!(g.len(), self.params.len(), "backward: grads length");
        }
        if let Some(g) = grad_input.as_deref() {
            assert_eq!(
                g.len(),
                n * self.config.input,
                "backward: grad_input length"
            );
        }
        if grads.is_none() && grad_input.is_none() {
            return;
        }
        let need = n * self.max_width;
        if cache.delta_a.len() < need {
            cache.delta_a.resize(need, 0.0);
            cache.delta_b.resize(need, 0.0);
        }
        let MlpCache {
            acts,
            delta_a,
            delta_b,
            ..
        } = cache;
        let mut d: &mut [f32] = delta_a;
        let mut dprev: &mut [f32] = delta_b;

        // delta of the output layer: grad_out * f'(z)
        {
            let y = &acts[nl];
            let dd = &mut d[..y.len()];
            match self.config.output_activation {
                Activation::Identity => dd.copy_from_slice(grad_out),
                Activation::Tanh => {
                    for ((di, &g), &yi) in dd.iter_mut().zip(grad_out).zip(y.iter()) {
                        *di = g * (1.0 - yi * yi);
                    }
                }
            }
        }
        let s = self.config.leaky_slope;
        for li in (0..nl).rev() {
            let l = self.layers[li];
            let a = &acts[li];
            let dl = &d[..n * l.output];
            if let Some(g) = grads.as_deref_mut() {
                // dW[in, out] += A^T[in, n] · D[n, out]
                gemm(
                    l.input,
                    n,
                    l.output,
                    a,
                    (1, l.input),
                    dl,
                    (l.output, 1),
                    1.0,
                    &mut g[l.w_offset..l.b_offset],
                );
                let gb = &mut g[l.b_offset..l.b_offset + l.output];
                for row in dl.chunks_exact(l.output) {
                    for (b, &v) in gb.iter_mut().zip(row) {
                        *b += v;
                    }
                }
            }
            if li == 0 && grad_input.is_none() {
                break;
            }
            // Dprev[n, in] = D[n, out] · W^T ; W is [in][out] so W^T has strides (1, out)
            let target: &mut [f32] = if li == 0 {
                grad_input.as_deref_mut().unwrap()
            } else {
                &mut dprev[..n * l.input]
            };
            gemm(
                n,
                l.output,
                l.input,
                dl,
                (l.output, 1),
                &self.params[l.w_offset..l.b_offset],
                (1, l.output),
                0.0,
                target,
            );
            if li == 0 {
                break;
            }
            // multiply by LeakyReLU'(z) of layer li-1, decided from its output
            // (valid because slope >= 0: y > 0 <=> z > 0).
            for (dv, &yv) in dprev[..n * l.input].iter_mut().zip(a.iter()) {
                *dv = if yv <= 0.0 { *dv * s } else { *dv };
            }
            std::mem::swap(&mut d, &mut dprev);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_xoshiro::Xoshiro256PlusPlus;

    fn rng(seed: u64) -> Xoshiro256PlusPlus {
        Xoshiro256PlusPlus::seed_from_u64(seed)
    }

    fn rand_vec(r: &mut impl Rng, n: usize) -> Vec<f32> {
        (0..n).map(|_| r.random_range(-1.0f32..1.0)).collect()
    }

    /// Naive f64 reference forward using PyTorch-order weights.
    fn reference_forward(m: &Mlp, x: &[f32]) -> Vec<f64> {
        let mut cur: Vec<f64> = x.iter().map(|&v| f64::from(v)).collect();
        let nl = m.num_layers();
        for i in 0..nl {
            let l = m.layout()[i];
            let w = m.layer_weights(i);
            let b = m.layer_bias(i);
            let mut y = vec![0.0f64; l.output];
            for j in 0..l.output {
                let mut s = f64::from(b[j]);
                for k in 0..l.input {
                    s += f64::from(w[j * l.input + k]) * cur[k];
                }
                y[j] = if i + 1 < nl {
                    if s > 0.0 {
                        s
                    } else {
                        s * f64::from(m.config().leaky_slope)
                    }
                } else {
                    match m.config().output_activation {
                        Activation::Identity => s,
                        Activation::Tanh => s.tanh(),
                    }
                };
            }
            cur = y;
        }
        cur
    }

    fn small_net(seed: u64, act: Activation) -> Mlp {
        let mut cfg = MlpConfig::new(5, vec![7, 6], 3, act);
        cfg.leaky_slope = 0.1; // exaggerate the negative branch so it is tested
        cfg.init(&mut rng(seed))
    }

    #[test]
    fn init_bounds_and_layout() {
        let cfg = MlpConfig::new(11, vec![64, 32], 1, Activation::Identity);
        let m = cfg.init(&mut rng(1));
        assert_eq!(m.num_params(), 11 * 64 + 64 + 64 * 32 + 32 + 32 + 1);
        assert_eq!(m.num_params(), cfg.num_params());
        for (i, lv) in m.layers().iter().enumerate() {
            let bound = 1.0 / (lv.input as f32).sqrt();
            assert!(lv.weights.iter().chain(lv.bias).all(|v| v.abs() <= bound));
            // not degenerate: uses most of the range
            let max = lv.weights.iter().fold(0.0f32, |a, v| a.max(v.abs()));
            assert!(max > 0.8 * bound, "layer {i}: max {max} bound {bound}");
            assert_eq!(lv.weights.len(), lv.input * lv.output);
        }
        let l = m.layout();
        assert_eq!(l[0].w_offset, 0);
        assert_eq!(l[0].b_offset, 11 * 64);
        assert_eq!(l[1].w_offset, 11 * 64 + 64);
        // same seed -> same net
        assert_eq!(m, cfg.init(&mut rng(1)));
        assert_ne!(m.params(), cfg.init(&mut rng(2)).params());
    }

    #[test]
    fn invalid_config_rejected() {
        let mut cfg = MlpConfig::new(3, vec![4], 2, Activation::Tanh);
        cfg.leaky_slope = -0.5;
        assert!(Mlp::zeros(cfg.clone()).is_err());
        cfg.leaky_slope = 0.01;
        cfg.hidden = vec![0];
        assert!(cfg.validate().is_err());
        let ok = MlpConfig::new(3, vec![4], 2, Activation::Tanh);
        assert!(Mlp::from_params(ok.clone(), vec![0.0; 5]).is_err());
        assert!(Mlp::from_params(ok.clone(), vec![0.5; ok.num_params()]).is_ok());
    }

    #[test]
    fn forward_matches_reference() {
        for (seed, act) in [(3, Activation::Tanh), (4, Activation::Identity)] {
            let m = small_net(seed, act);
            let mut r = rng(seed + 100);
            let n = 9;
            let x = rand_vec(&mut r, n * 5);
            let mut cache = MlpCache::new();
            let y = m.forward(&x, n, &mut cache).to_vec();
            assert_eq!(y.len(), n * 3);
            let mut scratch = Vec::new();
            let mut one = vec![0.0; 3];
            for i in 0..n {
                let r = reference_forward(&m, &x[i * 5..(i + 1) * 5]);
                m.forward_one(&x[i * 5..(i + 1) * 5], &mut one, &mut scratch);
                for j in 0..3 {
                    assert!(
                        (f64::from(y[i * 3 + j]) - r[j]).abs() < 1e-5,
                        "batch vs ref"
                    );
                    assert!((f64::from(one[j]) - r[j]).abs() < 1e-5, "one vs ref");
                    assert!((one[j] - y[i * 3 + j]).abs() < 1e-6, "one vs batch");
                }
            }
            assert_eq!(cache.output(), &y[..]);
            assert_eq!(cache.batch_size(), n);
        }
    }

    #[test]
    fn batch_forward_equals_forward_one_larger() {
        let cfg = MlpConfig::new(11, vec![64, 48], 2, Activation::Tanh);
        let m = cfg.init(&mut rng(7));
        let mut r = rng(8);
        let n = 37;
        let x = rand_vec(&mut r, n * 11);
        let mut cache = MlpCache::new();
        let y = m.forward(&x, n, &mut cache).to_vec();
        let mut scratch = Vec::new();
        let mut one = [0.0f32; 2];
        for i in 0..n {
            m.forward_one(&x[i * 11..(i + 1) * 11], &mut one, &mut scratch);
            for j in 0..2 {
                assert!((one[j] - y[i * 2 + j]).abs() < 1e-5);
            }
        }
        // reusing the cache with a different batch size still works
        let y2 = m.forward(&x[..3 * 11], 3, &mut cache).to_vec();
        assert_eq!(&y2[..], &y[..6]);
    }

    #[test]
    fn cache_reused_without_reallocation() {
        let m = small_net(41, Activation::Tanh);
        let mut r = rng(42);
        let n = 16;
        let x = rand_vec(&mut r, n * 5);
        let go = rand_vec(&mut r, n * 3);
        let mut g = vec![0.0; m.num_params()];
        let mut gi = vec![0.0; n * 5];
        let mut cache = MlpCache::new();
        m.forward(&x, n, &mut cache);
        m.backward(&mut cache, &go, Some(&mut g), Some(&mut gi));
        let ptrs = |c: &MlpCache| {
            let mut p: Vec<*const f32> = c.acts.iter().map(std::vec::Vec::as_ptr).collect();
            p.push(c.delta_a.as_ptr());
            p.push(c.delta_b.as_ptr());
            p
        };
        let before = ptrs(&cache);
        let y1 = cache.output().to_vec();
        let g1 = g.clone();
        m.forward(&x, n, &mut cache);
        m.backward(&mut cache, &go, Some(&mut g), Some(&mut gi));
        assert_eq!(before, ptrs(&cache));
        assert_eq!(y1, cache.output());
        for (a, b) in g.iter().zip(&g1) {
            assert!((a - 2.0 * b).abs() < 1e-5);
        }
    }

    /// Loss L = sum_ij c_ij * y_ij, so dL/dy = c.
    fn loss(m: &Mlp, x: &[f32], c: &[f32]) -> f64 {
        let in_dim = m.input_dim();
        x.chunks(in_dim)
            .enumerate()
            .map(|(i, xi)| {
                let y = reference_forward(m, xi);
                y.iter()
                    .zip(&c[i * y.len()..(i + 1) * y.len()])
                    .map(|(a, &b)| a * f64::from(b))
                    .sum::<f64>()
            })
            .sum()
    }

    fn rel_err(a: f64, b: f64) -> f64 {
        (a - b).abs() / (a.abs().max(b.abs()).max(1e-2))
    }

    #[test]
    #[allow(clippy::needless_range_loop)]
    fn backward_matches_finite_differences() {
        for (seed, act) in [(11, Activation::Tanh), (12, Activation::Identity)] {
            let m = small_net(seed, act);
            let mut r = rng(seed + 1);
            let n = 4;
            let x = rand_vec(&mut r, n * 5);
            let c = rand_vec(&mut r, n * 3);
            let mut cache = MlpCache::new();
            m.forward(&x, n, &mut cache);
            // grads accumulate: start from a known non-zero value
            let mut grads = vec![0.25f32; m.num_params()];
            let mut gin = vec![f32::NAN; n * 5];
            m.backward(&mut cache, &c, Some(&mut grads), Some(&mut gin));

            let eps = 1e-3f32;
            let mut checked = 0;
            let mut worst = 0.0f64;
            for p in 0..m.num_params() {
                let mut mp = m.clone();
                mp.params_mut()[p] += eps;
                let lp = loss(&mp, &x, &c);
                mp.params_mut()[p] -= 2.0 * eps;
                let lm = loss(&mp, &x, &c);
                let hp = f64::from(m.params()[p] + eps) - f64::from(m.params()[p] - eps);
                let fd = (lp - lm) / hp;
                let an = f64::from(grads[p]) - 0.25;
                worst = worst.max(rel_err(an, fd));
                assert!(
                    rel_err(an, fd) < 1e-2,
                    "param {p}: analytic {an} vs fd {fd}"
                );
                checked += usize::from(fd.abs() > 1e-3);
            }
            assert!(checked > m.num_params() / 2, "too many zero grads");
            for i in 0..x.len() {
                let mut xp = x.clone();
                xp[i] += eps;
                let lp = loss(&m, &xp, &c);
                xp[i] -= 2.0 * eps;
                let lm = loss(&m, &xp, &c);
                let hp = f64::from(x[i] + eps) - f64::from(x[i] - eps);
                let fd = (lp - lm) / hp;
                assert!(
                    rel_err(f64::from(gin[i]), fd) < 1e-2,
                    "input {i}: analytic {} vs fd {fd}",
                    gin[i]
                );
            }
            assert!(worst < 1e-2);

            // input-only backward gives the same grad_input and touches no grads
            let mut gin2 = vec![0.0f32; n * 5];
            m.backward(&mut cache, &c, None, Some(&mut gin2));
            assert_eq!(gin, gin2);
            // grads-only: accumulation doubles the (grads - 0.25)
            let mut g2 = grads.clone();
            m.backward(&mut cache, &c, Some(&mut g2), None);
            for (a, b) in g2.iter().zip(&grads) {
                assert!(((a - 0.25) - 2.0 * (b - 0.25)).abs() < 1e-5);
            }
        }
    }

    #[test]
    fn backward_no_hidden_layer() {
        // single linear layer, identity: dW = x^T c, db = sum c, dx = c W^T
        let cfg = MlpConfig::new(2, vec![], 1, Activation::Identity);
        let mut m = Mlp::zeros(cfg).unwrap();
        m.set_layer(0, &[2.0, -3.0], &[0.5]).unwrap();
        let x = [1.0, 2.0, -1.0, 4.0];
        let mut cache = MlpCache::new();
        let y = m.forward(&x, 2, &mut cache).to_vec();
        assert_eq!(y, vec![2.0 - 6.0 + 0.5, -2.0 - 12.0 + 0.5]);
        let mut g = vec![0.0; 3];
        let mut gi = vec![0.0; 4];
        m.backward(&mut cache, &[1.0, 0.5], Some(&mut g), Some(&mut gi));
        assert_eq!(g, vec![1.0 - 0.5, 2.0 + 2.0, 1.5]);
        assert_eq!(gi, vec![2.0, -3.0, 1.0, -1.5]);
    }

    #[test]
    fn soft_update_and_copy() {
        let cfg = MlpConfig::new(3, vec![4], 2, Activation::Tanh);
        let a = cfg.init(&mut rng(21));
        let mut b = cfg.init(&mut rng(22));
        let b0 = b.clone();
        b.soft_update_from(&a, 0.005);
        for ((&pb, &p0), &pa) in b.params().iter().zip(b0.params()).zip(a.params()) {
            let want = 0.005 * f64::from(pa) + 0.995 * f64::from(p0);
            assert!((f64::from(pb) - want).abs() < 1e-6);
        }
        let mut c = b0.clone();
        c.soft_update_from(&a, 1.0);
        assert_eq!(c.params(), a.params());
        let mut d = b0.clone();
        d.soft_update_from(&a, 0.0);
        assert_eq!(d.params(), b0.params());
        let mut e = b0.clone();
        e.copy_from(&a);
        assert_eq!(e, a);
    }

    #[test]
    fn set_layer_round_trip_and_errors() {
        let cfg = MlpConfig::new(3, vec![4], 2, Activation::Identity);
        let src = cfg.init(&mut rng(31));
        let mut dst = Mlp::zeros(cfg).unwrap();
        for i in 0..src.num_layers() {
            let w = src.layer_weights(i);
            let b = src.layer_bias(i).to_vec();
            dst.set_layer(i, &w, &b).unwrap();
            assert_eq!(dst.layer_weights(i), w);
        }
        assert_eq!(dst.params(), src.params());
        // [out][in] order: element (j=1, k=2) of layer 0 is internal [k][j]
        let w0 = src.layer_weights(0);
        assert_eq!(w0[3 + 2], src.layers()[0].weights[2 * 4 + 1]);
        // PyTorch semantics: y_j = b_j + sum_k W[j][k] x_k
        let mut m = Mlp::zeros(MlpConfig::new(2, vec![], 2, Activation::Identity)).unwrap();
        m.set_layer(0, &[1.0, 2.0, 3.0, 4.0], &[10.0, 20.0])
            .unwrap();
        let mut out = [0.0; 2];
        m.forward_one(&[1.0, -1.0], &mut out, &mut Vec::new());
        assert_eq!(out, [10.0 - 1.0, 20.0 - 1.0]);

        let before = dst.clone();
        assert!(dst.set_layer(0, &[0.0; 11], &[0.0; 4]).is_err());
        assert!(dst.set_layer(0, &[0.0; 12], &[0.0; 3]).is_err());
        assert!(dst.set_layer(2, &[0.0; 8], &[0.0; 2]).is_err());
        assert_eq!(dst, before);
    }

    #[test]
    fn config_serde_fields() {
        // serde derive exists (compile-time check) and Default activation
        fn is_serde<T: Serialize + for<'de> Deserialize<'de>>() {}
        is_serde::<MlpConfig>();
        is_serde::<Activation>();
        assert_eq!(Activation::default(), Activation::Identity);
    }
}
