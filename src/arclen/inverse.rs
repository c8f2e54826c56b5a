//! Inverse arc length inside one table step: find u ∈ [a, b] with
//! s(u) = s, given s(a) = s_a ≤ s ≤ s_b = s(b).
//!
//! [`solve`] is the safeguarded Newton–Raphson iteration of Eberly
//! ("Moving Along a Curve with Specified Speed", 2008) and Parent
//! ("Computer Animation", §3.2): the step u ← u − (s(u) − s)/|P′(u)| is
//! taken only while it stays strictly inside the shrinking bracket and the
//! speed is not near zero; otherwise the bracket is bisected (Press et al.,
//! "Numerical Recipes", §9.4, `rtsafe`). The bracket halves at least every
//! other step, so the loop ends after at most [`MAX_ITERATIONS`] steps even
//! at a cusp (P′ = 0) or on a zero-length step, and never yields NaN.

use std::cmp::Ordering::Greater;

/// Most iterations; 2 × 64 halvings shrink any bracket in [0, 1] below one ulp.
pub const MAX_ITERATIONS: usize = 128;

/// A speed below this fraction (dimensionless) of the step's mean speed
/// counts as "near zero": bisect rather than divide by it.
pub const SMALL_SPEED_REL: f64 = 1e-8;

/// Linear interpolation between the table entries (the table inverse).
pub fn interpolate(a: f64, b: f64, s_a: f64, s_b: f64, s: f64) -> f64 {
    if s_b > s_a {
        (a + (b - a) * ((s - s_a) / (s_b - s_a))).max(a).min(b)
    } else {
        a
    }
}

/// Safeguarded Newton for s(u) = s on [a, b]; `length(u)` is s(u) (global
/// arc length), `speed(u)` its derivative; `tol` the accepted |s(u) − s|
/// in scene units.
#[allow(clippy::too_many_arguments)]
pub fn solve(
    a: f64,
    b: f64,
    s_a: f64,
    s_b: f64,
    s: f64,
    tol: f64,
    length: impl Fn(f64) -> f64,
    speed: impl Fn(f64) -> f64,
) -> f64 {
    if s_b.partial_cmp(&s_a) != Some(Greater) || s <= s_a {
        return a;
    }
    if s >= s_b {
        return b;
    }
    let small = SMALL_SPEED_REL * (s_b - s_a) / (b - a);
    let (mut lo, mut hi) = (a, b);
    let mut u = interpolate(a, b, s_a, s_b, s);
    let mut best = (f64::INFINITY, u);
    for _ in 0..MAX_ITERATIONS {
        let g = length(u) - s;
        if g.abs() < best.0 {
            best = (g.abs(), u);
        }
        if g.abs() <= tol {
            return u;
        }
        if g < 0.0 {
            lo = u;
        } else {
            hi = u;
        }
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break; // bracket is one ulp wide
        }
        let d = speed(u);
        let step = u - g / d;
        u = if d > small && step > lo && step < hi {
            step
        } else {
            mid
        };
    }
    best.1
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn newton_solves_a_smooth_map_and_a_cusp() {
        // s(u) = u³ on [0, 1]: a cusp of zero speed at u = 0
        for &target in &[1e-12, 1e-6, 0.001, 0.3, 0.999] {
            let u = solve(
                0.0,
                1.0,
                0.0,
                1.0,
                target,
                1e-15,
                |u| u * u * u,
                |u| 3.0 * u * u,
            );
            assert!((u * u * u - target).abs() <= 1e-15, "{target}: {u}");
        }
        // flat step: returns a, never NaN
        assert_eq!(solve(0.2, 0.4, 1.0, 1.0, 1.0, 1e-15, |_| 1.0, |_| 0.0), 0.2);
        // speed that lies (0 everywhere): bisection still converges
        let u = solve(0.0, 1.0, 0.0, 2.0, 0.5, 1e-14, |u| 2.0 * u, |_| 0.0);
        assert!((u - 0.25).abs() < 1e-14);
    }

    #[test]
    fn interpolation_inverts_linear_steps() {
        assert_eq!(interpolate(0.0, 0.5, 1.0, 2.0, 1.5), 0.25);
        assert_eq!(interpolate(0.0, 0.5, 1.0, 1.0, 1.0), 0.0);
    }
}
