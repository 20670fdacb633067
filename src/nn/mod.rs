//! The neural networks: a small hand-written f32 MLP with manual backprop (batched over
//! the `gemm` crate's kernels, see `matmul`) and Adam. Chosen by measurement: see
//! `docs/decisions.md`.

pub mod adam;
pub mod infer;
pub(crate) mod matmul;
pub mod mlp;
