//! An independent high-precision arc-length reference for the arc-length
//! tests and benchmark: double-exponential (tanh-sinh) quadrature
//! (Takahasi & Mori 1974) of |P′(u)| computed from the derivative vector
//! (not from the speed quartic the library integrates), on equal panels,
//! with Neumaier-compensated sums. For an integrand analytic on each
//! panel the error falls like exp(−c/h); with h = 1/64 and 32 panels it is
//! at round-off level (checked below against closed forms).
//!
//! Also compiled into `benches/arclen.rs`
//! through `#[path]`.

use gltf_pace::curve::CubicSegment;
use std::f64::consts::FRAC_PI_2;

/// Panels the reference splits [a, b] into (even, so a kink at the middle
/// of [0, 1] falls on a panel edge).
pub const REFERENCE_PANELS: usize = 32;

/// Neumaier's compensated sum of `xs`.
pub fn compensated_sum(xs: impl IntoIterator<Item = f64>) -> f64 {
    let (mut sum, mut carry) = (0.0f64, 0.0f64);
    for x in xs {
        let t = sum + x;
        carry += if sum.abs() >= x.abs() {
            (sum - t) + x
        } else {
            (x - t) + sum
        };
        sum = t;
    }
    sum + carry
}

/// ∫ₐᵇ f by tanh-sinh with step 1/64 truncated at |t| ≤ 4 (the weights
/// beyond are below 1e-30).
pub fn tanh_sinh(a: f64, b: f64, f: impl Fn(f64) -> f64) -> f64 {
    let h = 1.0 / 64.0;
    let half = 0.5 * (b - a);
    let mid = 0.5 * (a + b);
    let terms = (-256i32..=256).map(|k| {
        let t = k as f64 * h;
        let inner = FRAC_PI_2 * t.sinh();
        let x = inner.tanh();
        let w = FRAC_PI_2 * t.cosh() / (inner.cosh() * inner.cosh());
        if w == 0.0 {
            0.0
        } else {
            h * w * f(mid + half * x)
        }
    });
    half * compensated_sum(terms.collect::<Vec<_>>())
}

/// Reference length of `seg` over u ∈ [a, b], scene units.
pub fn reference_length(seg: &CubicSegment, a: f64, b: f64) -> f64 {
    let n = REFERENCE_PANELS;
    let parts = (0..n).map(|j| {
        let pa = a + (b - a) * j as f64 / n as f64;
        let pb = a + (b - a) * (j + 1) as f64 / n as f64;
        tanh_sinh(pa, pb, |u| seg.deriv(u).length())
    });
    compensated_sum(parts.collect::<Vec<_>>())
}

/// Length of y = x² for x ∈ [0, X]: ½ X √(1 + 4X²) + ¼ asinh(2X).
pub fn parabola_length(x: f64) -> f64 {
    0.5 * x * (1.0 + 4.0 * x * x).sqrt() + 0.25 * (2.0 * x).asinh()
}

/// A small deterministic generator (SplitMix64; Steele, Lea & Flood,
/// OOPSLA 2014) for the test and benchmark curves.
#[allow(dead_code)] // each including target uses its own part
pub struct Rng(pub u64);

#[allow(dead_code, clippy::should_implement_trait)]
impl Rng {
    /// The next number, uniform in [0, 1).
    pub fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A vector with components uniform in [−scale, scale).
    pub fn vec(&mut self, scale: f64) -> glam::DVec3 {
        glam::DVec3::new(self.next() - 0.5, self.next() - 0.5, self.next() - 0.5) * 2.0 * scale
    }
}

#[cfg(test)]
mod reference_checks {
    use super::*;
    use glam::DVec3;

    #[test]
    fn reference_matches_closed_forms() {
        // parabola y = x², x = 2u, u ∈ [0, 1]
        let x = 2.0;
        let seg = CubicSegment::new(DVec3::ZERO, DVec3::X * x, DVec3::Y * x * x, DVec3::ZERO);
        let want = parabola_length(x);
        let got = reference_length(&seg, 0.0, 1.0);
        assert!((got - want).abs() <= 1e-15 * want, "{got} vs {want}");
        // semicubical cusp ((u−½)², (u−½)³): 2/27 ((4 + 9/4)^{3/2} − 8)
        let c = 0.5;
        let cusp = CubicSegment::new(
            DVec3::new(c * c, -c * c * c, 0.0),
            DVec3::new(-2.0 * c, 3.0 * c * c, 0.0),
            DVec3::new(1.0, -3.0 * c, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
        );
        let want = 2.0 / 27.0 * ((4.0f64 + 9.0 / 4.0).powf(1.5) - 8.0);
        let got = reference_length(&cusp, 0.0, 1.0);
        assert!((got - want).abs() <= 2e-15 * want, "{got} vs {want}");
    }
}
