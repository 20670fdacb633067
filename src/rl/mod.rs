//! Reinforcement learning: replay buffer, TD3, the training loop.

pub mod replay;
pub mod td3;
pub mod train;
