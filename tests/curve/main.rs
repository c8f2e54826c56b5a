//! The spline families: interpolation, continuity, cusps and properties.

#[path = "../curve_common/mod.rs"]
mod curve_common;

mod continuity;
mod cusp;
mod interpolation;
mod props;
