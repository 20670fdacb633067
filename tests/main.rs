//! Integration tests: one binary.
mod cli;
mod forecast;
mod geometry;
mod parity;
mod protocol;
mod robots;
