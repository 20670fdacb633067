//! The neural networks: a small hand-written f32 MLP with manual backprop (batched over
//! `matrixmultiply`'s sgemm) and Adam. Chosen by measurement: see `docs/decisions.md`.

pub mod adam;
pub mod infer;
pub mod mlp;
