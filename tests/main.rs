//! Integration tests: one binary.
mod cli;
mod geometry;
mod parity;
mod protocol;
