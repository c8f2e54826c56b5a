//! Kochanek–Bartels (TCB) splines; see
//! [`SplineKind::Tcb`](super::SplineKind::Tcb) and
//! [`SplineKind::TcbPerKey`](super::SplineKind::TcbPerKey).
//!
//! With `Δ⁻ = p_i − p_{i−1}`, `Δ⁺ = p_{i+1} − p_i` and key `i`'s tension `T`,
//! continuity `C` and bias `B`, the tangents per unit parameter of the
//! uniform spline are (Kochanek & Bartels 1984)
//!
//! ```text
//! outgoing  d_i = (1−T)(1+B)(1+C)/2 · Δ⁻ + (1−T)(1−B)(1−C)/2 · Δ⁺
//! incoming  s_i = (1−T)(1+B)(1−C)/2 · Δ⁻ + (1−T)(1−B)(1+C)/2 · Δ⁺
//! ```
//!
//! For uneven key times the paper scales the outgoing tangent by
//! `2h_i/(h_{i−1}+h_i)` and the incoming one by `2h_{i−1}/(h_{i−1}+h_i)`;
//! this module writes that as per-second velocities `2d_i/(h_{i−1}+h_i)` and
//! `2s_i/(h_{i−1}+h_i)` which the Hermite builder scales by each segment's
//! duration, so TCB(0, 0, 0) is exactly [`catmull_rom`](super::catmull_rom)'s
//! uniform spline. Ends use mirrored phantom keys (`Δ⁻ = Δ⁺`, `h₋₁ = h₀`).

use super::{hermite, CubicSegment, CurveError};
use glam::DVec3;

/// Tension, continuity and bias of one key, each in `[−1, 1]`.
///
/// Tension > 0 tightens (shorter tangents), < 0 slackens; continuity ≠ 0
/// makes in- and out-tangents differ (−1: a corner); bias > 0 leans the
/// tangent towards the incoming chord ("overshoot"), < 0 towards the
/// outgoing one (Kochanek & Bartels 1984).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Tcb {
    /// Tension `T`.
    pub tension: f64,
    /// Continuity `C`.
    pub continuity: f64,
    /// Bias `B`.
    pub bias: f64,
}

/// Checks the parameters of a TCB spline over `keys` keys: `params` holds
/// one [`Tcb`] for every key (`per_key` false) or one per key, each value
/// finite and in `[−1, 1]`.
pub(super) fn check(params: &[Tcb], per_key: bool, keys: usize) -> Result<(), CurveError> {
    if per_key && params.len() != keys {
        return Err(CurveError::PerKeyCount {
            keys,
            params: params.len(),
        });
    }
    for p in params {
        for (name, value) in [
            ("tension", p.tension),
            ("continuity", p.continuity),
            ("bias", p.bias),
        ] {
            if !(value.is_finite() && (-1.0..=1.0).contains(&value)) {
                return Err(CurveError::Parameter { name, value });
            }
        }
    }
    Ok(())
}

/// TCB spline through a stretch of keys whose first key is key `first` of
/// the whole track (to look up per-key parameters in `params`).
pub(super) fn segments(
    times: &[f64],
    points: &[DVec3],
    params: &[Tcb],
    first: usize,
) -> Vec<CubicSegment> {
    // one set for every key, or one per key (checked by `check`)
    let at = |i: usize| {
        if params.len() == 1 {
            params[0]
        } else {
            params[i]
        }
    };
    let n = points.len();
    let mut ins = Vec::with_capacity(n);
    let mut outs = Vec::with_capacity(n);
    for i in 0..n {
        // neighbours, with mirrored phantoms at the ends
        let (d_in, h_in) = if i > 0 {
            (points[i] - points[i - 1], times[i] - times[i - 1])
        } else {
            (points[1] - points[0], times[1] - times[0])
        };
        let (d_out, h_out) = if i + 1 < n {
            (points[i + 1] - points[i], times[i + 1] - times[i])
        } else {
            (points[i] - points[i - 1], times[i] - times[i - 1])
        };
        let Tcb {
            tension: t,
            continuity: c,
            bias: b,
        } = at(first + i);
        let k = (1.0 - t) / (h_in + h_out); // (1−T)/2 · 2/(h⁻ + h⁺)
        outs.push(k * ((1.0 + b) * (1.0 + c) * d_in + (1.0 - b) * (1.0 - c) * d_out));
        ins.push(k * ((1.0 + b) * (1.0 - c) * d_in + (1.0 - b) * (1.0 + c) * d_out));
    }
    hermite::from_velocities(times, points, &ins, &outs)
}
