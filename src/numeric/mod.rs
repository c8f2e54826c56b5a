//! Generic numerics the stages share, none of them specific to glTF or
//! to re-timing: Gauss–Legendre rules, golden-section search, and the f32
//! rounding that output keys go through.

pub(crate) mod f32;
pub(crate) mod gauss;
pub(crate) mod golden;
