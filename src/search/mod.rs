//! Search-based footstep planning: the ARA* baseline.

pub mod ara;
pub mod lattice;
