//! Cardinal spline: Catmull–Rom tangents scaled by `1 − tension`; see
//! [`SplineKind::Cardinal`](super::SplineKind::Cardinal).
//!
//! `v_i = (1 − T) (p_{i+1} − p_{i−1}) / (t_{i+1} − t_{i−1})` per second, with
//! the mirrored-phantom end rule `v₀ = (1 − T)(p₁ − p₀)/h₀`, then Hermite
//! segments (Foley et al., "Computer Graphics: Principles and Practice",
//! 2nd ed., ch. 11).

use super::{catmull_rom, hermite, CubicSegment};
use glam::DVec3;

/// Cardinal spline through a stretch of keys with tension `tension`.
pub(super) fn segments(times: &[f64], points: &[DVec3], tension: f64) -> Vec<CubicSegment> {
    let v: Vec<DVec3> = catmull_rom::velocities(times, points)
        .into_iter()
        .map(|v| v * (1.0 - tension))
        .collect();
    hermite::from_velocities(times, points, &v, &v)
}
