//! Ease-in/ease-out with a constant-speed middle: sinusoidal ramps and
//! parabolic (constant-acceleration) ramps.
//!
//! Both follow Rick Parent, *Computer Animation: Algorithms and Techniques*
//! (3rd ed., §3.2.3 "Ease-in/ease-out"): the speed rises from 0 to its
//! cruise value on [0, K1], holds it on [K1, K2] and falls back to 0 on
//! [K2, 1]; the cruise speed is chosen so the distance covered is 1.

use std::f64::consts::{FRAC_PI_2, PI};

/// Sinusoidal acceleration on [0, k1], constant speed, sinusoidal
/// deceleration on [k2, 1] (Parent's `ease(t)` with
/// f = 2k1/π + k2 − k1 + 2(1 − k2)/π).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SineRamps {
    k1: f64,
    k2: f64,
    f: f64,
}

impl SineRamps {
    /// Requires 0 ≤ k1 ≤ k2 ≤ 1 (checked by the parser).
    pub fn new(k1: f64, k2: f64) -> Self {
        let f = 2.0 * k1 / PI + k2 - k1 + 2.0 * (1.0 - k2) / PI;
        SineRamps { k1, k2, f }
    }

    /// E(t) and dE/dt for t in [0, 1].
    pub fn eval(&self, t: f64) -> (f64, f64) {
        let (k1, k2, f) = (self.k1, self.k2, self.f);
        if t < k1 {
            let a = t / k1 * FRAC_PI_2;
            (
                k1 * 2.0 / PI * ((a - FRAC_PI_2).sin() + 1.0) / f,
                a.sin() / f,
            )
        } else if t <= k2 {
            ((2.0 * k1 / PI + t - k1) / f, 1.0 / f)
        } else {
            let a = (t - k2) / (1.0 - k2) * FRAC_PI_2;
            (
                (2.0 * k1 / PI + k2 - k1 + (1.0 - k2) * 2.0 / PI * a.sin()) / f,
                a.cos() / f,
            )
        }
    }

    /// The knots k1, k2.
    pub fn critical_points(&self) -> Vec<f64> {
        vec![self.k1, self.k2]
    }

    /// Whether E(t) = t (no ramps).
    pub fn is_constant(&self) -> bool {
        self.k1 == 0.0 && self.k2 == 1.0
    }
}

/// Constant acceleration on [0, t1], constant speed v0 = 2/(1 − t1 + t2),
/// constant deceleration on [t2, 1].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Parabolic {
    t1: f64,
    t2: f64,
    v0: f64,
}

impl Parabolic {
    /// Requires 0 ≤ t1 ≤ t2 ≤ 1 (checked by the parser).
    pub fn new(t1: f64, t2: f64) -> Self {
        Parabolic {
            t1,
            t2,
            v0: 2.0 / (1.0 - t1 + t2),
        }
    }

    /// E(t) and dE/dt for t in [0, 1].
    pub fn eval(&self, t: f64) -> (f64, f64) {
        let (t1, t2, v0) = (self.t1, self.t2, self.v0);
        if t < t1 {
            (v0 * t * t / (2.0 * t1), v0 * t / t1)
        } else if t <= t2 {
            (v0 * t1 / 2.0 + v0 * (t - t1), v0)
        } else {
            let u = t - t2;
            let r = u / (1.0 - t2);
            (
                v0 * t1 / 2.0 + v0 * (t2 - t1) + v0 * (1.0 - r / 2.0) * u,
                v0 * (1.0 - r),
            )
        }
    }

    /// The knots t1, t2.
    pub fn critical_points(&self) -> Vec<f64> {
        vec![self.t1, self.t2]
    }

    /// Whether E(t) = t (no ramps).
    pub fn is_constant(&self) -> bool {
        self.t1 == 0.0 && self.t2 == 1.0
    }
}
