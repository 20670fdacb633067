//! Inference-only MLP for the on-line hot path (one footstep, one forecast).
//!
//! Hidden layers are stored `[in][out]` and evaluated as contiguous AXPYs (vectorised
//! across outputs); the last layer, with only 1–3 outputs, is stored `[out][in]` and
//! evaluated as dot products. On x86-64 CPUs with AVX2 and FMA (detected once at
//! construction) the kernels are compiled for those instructions; elsewhere a portable
//! version runs. Results match [`Mlp::forward`] within 1e-5 (FMA changes rounding only).

use super::matmul::gemm;
use super::mlp::{Activation, Mlp};

/// A frozen network laid out for single-sample inference.
#[derive(Debug, Clone)]
pub struct InferenceMlp {
    hidden: Vec<Layer>,
    last: Layer,
    slope: f32,
    tanh: bool,
    max_width: usize,
    input: usize,
    fast: bool,
}

#[derive(Debug, Clone)]
struct Layer {
    input: usize,
    output: usize,
    w: Aligned,
    b: Aligned,
}

/// `f32`s whose first one starts a 64-byte cache line, so that a layer's weight rows load
/// as vector registers that do not straddle two lines (every row when its length is a
/// multiple of 16 floats, as the hidden layers' 64 and 128 are; a `Vec<f32>` is only
/// 16-byte aligned: the critic's forward took 1.37 µs instead of 1.13 with the same
/// code, depending on where the allocator had put its weights). A clone re-aligns.
#[derive(Debug)]
struct Aligned {
    buf: Vec<f32>,
    off: usize,
    len: usize,
}

impl Aligned {
    fn new(v: &[f32]) -> Self {
        // 64 bytes are 16 floats: some offset below 16 starts a line.
        let mut buf = vec![0.0f32; v.len() + 16];
        let off = match buf.as_ptr().align_offset(64) {
            o if o < 16 => o,
            _ => 0,
        };
        buf[off..off + v.len()].copy_from_slice(v);
        Self {
            buf,
            off,
            len: v.len(),
        }
    }
}

impl Clone for Aligned {
    fn clone(&self) -> Self {
        Self::new(self)
    }
}

impl std::ops::Deref for Aligned {
    type Target = [f32];
    #[inline]
    fn deref(&self) -> &[f32] {
        &self.buf[self.off..self.off + self.len]
    }
}

/// Reusable buffers for [`InferenceMlp::forward`] and [`InferenceMlp::forward_batch`]
/// (no allocation per call once sized).
#[derive(Debug, Clone, Default)]
pub struct InferScratch {
    a: Vec<f32>,
    b: Vec<f32>,
    ba: Vec<f32>,
    bb: Vec<f32>,
}

impl InferenceMlp {
    /// Copies `net`'s weights into the inference layout.
    #[must_use]
    pub fn from_mlp(net: &Mlp) -> Self {
        let cfg = net.config();
        let views = net.layers();
        let n = views.len();
        let mut hidden = Vec::with_capacity(n - 1);
        for v in &views[..n - 1] {
            hidden.push(Layer {
                input: v.input,
                output: v.output,
                w: Aligned::new(v.weights),
                b: Aligned::new(v.bias),
            });
        }
        let lv = &views[n - 1];
        let last = Layer {
            input: lv.input,
            output: lv.output,
            w: Aligned::new(&net.layer_weights(n - 1)),
            b: Aligned::new(lv.bias),
        };
        let max_width = cfg.hidden.iter().copied().max().unwrap_or(0).max(cfg.input);
        Self {
            hidden,
            last,
            slope: cfg.leaky_slope,
            tanh: cfg.output_activation == Activation::Tanh,
            max_width,
            input: cfg.input,
            fast: fast_available(),
        }
    }

    /// Input size.
    #[must_use]
    pub fn input_dim(&self) -> usize {
        self.input
    }

    /// Output size.
    #[must_use]
    pub fn output_dim(&self) -> usize {
        self.last.output
    }

    /// Evaluates one sample: `out = net(x)`.
    ///
    /// # Panics
    /// If `x` or `out` have the wrong length (a caller bug).
    #[inline]
    pub fn forward(&self, x: &[f32], out: &mut [f32], scratch: &mut InferScratch) {
        assert_eq!(x.len(), self.input, "input length");
        assert_eq!(out.len(), self.last.output, "output length");
        if scratch.a.len() < self.max_width {
            scratch.a.resize(self.max_width, 0.0);
            scratch.b.resize(self.max_width, 0.0);
        }
        #[cfg(target_arch = "x86_64")]
        {
            if self.fast {
                // SAFETY: `fast` is true only when AVX2 and FMA were detected at runtime.
                unsafe { forward_avx2(self, x, out, scratch) };
                return;
            }
        }
        forward_generic::<false>(self, x, out, scratch);
    }
}

impl InferenceMlp {
    /// Evaluates `n` samples at once (rows of `x`, `n × input`; `out` is `n × output`),
    /// reusing each weight across the batch through the blocked `matmul::gemm`.
    /// Same results as `n` calls of [`InferenceMlp::forward`] to rounding.
    ///
    /// # Panics
    /// If `x` or `out` have the wrong length (a caller bug).
    pub fn forward_batch(&self, x: &[f32], n: usize, out: &mut [f32], scratch: &mut InferScratch) {
        assert_eq!(x.len(), n * self.input, "input length");
        assert_eq!(out.len(), n * self.last.output, "output length");
        let need = n * self.max_width;
        if scratch.ba.len() < need {
            scratch.ba.resize(need, 0.0);
            scratch.bb.resize(need, 0.0);
        }
        let InferScratch { ba, bb, .. } = scratch;
        let mut cur: &mut Vec<f32> = ba;
        let mut nxt: &mut Vec<f32> = bb;
        cur[..x.len()].copy_from_slice(x);
        for l in &self.hidden {
            let y = &mut nxt[..n * l.output];
            for row in y.chunks_exact_mut(l.output) {
                row.copy_from_slice(&l.b);
            }
            gemm(
                n,
                l.input,
                l.output,
                &cur[..n * l.input],
                (l.input, 1),
                &l.w,
                (l.output, 1),
                1.0,
                y,
            );
            let slope = self.slope;
            for v in y.iter_mut() {
                *v = if *v > 0.0 { *v } else { *v * slope };
            }
            std::mem::swap(&mut cur, &mut nxt);
        }
        let l = &self.last;
        for row in out.chunks_exact_mut(l.output) {
            row.copy_from_slice(&l.b);
        }
        // The last layer is stored [out][in]: B[k][j] = w[j·in + k].
        gemm(
            n,
            l.input,
            l.output,
            &cur[..n * l.input],
            (l.input, 1),
            &l.w,
            (1, l.input),
            1.0,
            out,
        );
        if self.tanh {
            for v in out.iter_mut() {
                *v = v.tanh();
            }
        }
    }
}

fn fast_available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn forward_avx2(net: &InferenceMlp, x: &[f32], out: &mut [f32], s: &mut InferScratch) {
    forward_generic::<true>(net, x, out, s);
}

#[inline(always)]
fn fmadd<const FMA: bool>(a: f32, b: f32, c: f32) -> f32 {
    if FMA {
        a.mul_add(b, c)
    } else {
        a * b + c
    }
}

/// Outputs per register block of a hidden layer (8 AVX2 registers, 4 AVX-512 ones).
const BLOCK: usize = 64;

#[inline(always)]
fn forward_generic<const FMA: bool>(
    net: &InferenceMlp,
    x: &[f32],
    out: &mut [f32],
    s: &mut InferScratch,
) {
    let InferScratch { a, b, .. } = s;
    let mut cur: &mut Vec<f32> = a;
    let mut nxt: &mut Vec<f32> = b;
    cur[..x.len()].copy_from_slice(x);
    let slope = net.slope;
    for l in &net.hidden {
        let y = &mut nxt[..l.output];
        let xin = &cur[..l.input];
        // Blocks of BLOCK outputs accumulate in registers over all the inputs (a fixed-size
        // array the compiler keeps in vector registers), so each weight is loaded once and
        // no partial sum goes through memory; the remainder runs as AXPYs.
        let blocks = l.output / BLOCK;
        for blk in 0..blocks {
            let j0 = blk * BLOCK;
            let mut acc = [0.0f32; BLOCK];
            acc.copy_from_slice(&l.b[j0..j0 + BLOCK]);
            for (k, &xk) in xin.iter().enumerate() {
                let row = &l.w[k * l.output + j0..k * l.output + j0 + BLOCK];
                for t in 0..BLOCK {
                    acc[t] = fmadd::<FMA>(xk, row[t], acc[t]);
                }
            }
            y[j0..j0 + BLOCK].copy_from_slice(&acc);
        }
        let j0 = blocks * BLOCK;
        if j0 < l.output {
            let tail = &mut y[j0..];
            tail.copy_from_slice(&l.b[j0..]);
            for (k, &xk) in xin.iter().enumerate() {
                let row = &l.w[k * l.output + j0..(k + 1) * l.output];
                for (yj, &wj) in tail.iter_mut().zip(row) {
                    *yj = fmadd::<FMA>(xk, wj, *yj);
                }
            }
        }
        for v in y.iter_mut() {
            *v = if *v > 0.0 { *v } else { *v * slope };
        }
        std::mem::swap(&mut cur, &mut nxt);
    }
    let l = &net.last;
    let xin = &cur[..l.input];
    for (j, o) in out.iter_mut().enumerate() {
        let row = &l.w[j * l.input..(j + 1) * l.input];
        // 8 partial sums so the dot product vectorises.
        let mut acc = [0.0f32; 8];
        let chunks = l.input / 8;
        for c in 0..chunks {
            for t in 0..8 {
                acc[t] = fmadd::<FMA>(xin[c * 8 + t], row[c * 8 + t], acc[t]);
            }
        }
        let mut sum = l.b[j];
        for (xv, wv) in xin[chunks * 8..].iter().zip(&row[chunks * 8..]) {
            sum = fmadd::<FMA>(*xv, *wv, sum);
        }
        sum += ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7]));
        *o = if net.tanh { sum.tanh() } else { sum };
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nn::mlp::{MlpCache, MlpConfig};
    use rand::{Rng, SeedableRng};

    #[test]
    fn weights_start_a_cache_line_and_clones_too() {
        for n in [1, 7, 128 * 128, 1000] {
            let v: Vec<f32> = (0..n).map(|i| i as f32 * 0.5).collect();
            let a = Aligned::new(&v);
            let b = a.clone();
            for x in [&a, &b] {
                assert_eq!(&x[..], &v[..]);
                assert_eq!(x.as_ptr() as usize % 64, 0, "{n} floats");
            }
        }
    }

    #[test]
    fn matches_training_forward() {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(3);
        for (hidden, out, act) in [
            (vec![64, 64], 3, Activation::Tanh),
            (vec![37, 20], 1, Activation::Identity),
            (vec![400, 300], 3, Activation::Tanh),
        ] {
            let cfg = MlpConfig::new(11, hidden, out, act);
            let net = cfg.init(&mut rng);
            let inf = InferenceMlp::from_mlp(&net);
            let mut scratch = InferScratch::default();
            let mut cache = MlpCache::new();
            for _ in 0..50 {
                let x: Vec<f32> = (0..11).map(|_| rng.random_range(-3.0..3.0)).collect();
                let want = net.forward(&x, 1, &mut cache).to_vec();
                let mut got = vec![0.0; out];
                inf.forward(&x, &mut got, &mut scratch);
                for (a, b) in got.iter().zip(&want) {
                    assert!((a - b).abs() <= 1e-5, "{a} vs {b}");
                }
                // The batch path agrees.
                let xs: Vec<f32> = x.iter().chain(x.iter()).copied().collect();
                let mut gb = vec![0.0; 2 * out];
                inf.forward_batch(&xs, 2, &mut gb, &mut scratch);
                for (a, b) in gb.iter().zip(want.iter().chain(want.iter())) {
                    assert!((a - b).abs() <= 1e-5, "batch {a} vs {b}");
                }
                // The portable path agrees too.
                let mut g2 = vec![0.0; out];
                forward_generic::<false>(&inf, &x, &mut g2, &mut scratch);
                for (a, b) in g2.iter().zip(&want) {
                    assert!((a - b).abs() <= 1e-5, "{a} vs {b}");
                }
            }
        }
    }
}
