//! The spline families: interpolation, continuity, cusps and properties.

#[path = "../common/mod.rs"]
mod common;

mod continuity;
mod cusp;
mod interpolation;
mod props;
