//! Integration tests: one binary.
mod ara_scene;
mod cli;
mod forecast;
mod geometry;
mod obstacle_view;
mod parity;
mod protocol;
mod robots;
