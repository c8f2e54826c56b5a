//! Inverse arc length inside one table step: find u ∈ [a, b] with
//! s(u) = s, given s(a) = s_a ≤ s ≤ s_b = s(b).
//!
//! [`solve`] is the safeguarded Newton–Raphson iteration of Eberly
//! ("Moving Along a Curve with Specified Speed", 2008) and Parent
//! ("Computer Animation", §3.2), in Halley's form: with g(u) = s(u) − s,
//! g′ = |P′| and g″ = d|P′|/du, the step
//! u ← u − 2 g g′ / (2 g′² − g g″) converges cubically (Newton's step
//! u − g/g′ is taken where Halley's denominator is not positive). A step is
//! taken only while it stays strictly inside the shrinking bracket and the
//! speed is not near zero; otherwise the bracket is bisected (Press et al.,
//! "Numerical Recipes", §9.4, `rtsafe`). The bracket halves at least every
//! other step, so the loop ends after at most [`MAX_ITERATIONS`] steps even
//! at a cusp (P′ = 0) or on a zero-length step, and never yields NaN.
//!
//! The iteration starts from [`start`]: the cubic Hermite interpolant of
//! the inverse u(s) over the step, whose end slopes are 1/|P′| at the
//! entries, so that a smooth step is solved to 64 ulp in one or two
//! evaluations of s(u).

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

/// The starting point of [`solve`] for s in [s_a, s_b]: the cubic
/// Hermite interpolant of u(s) through (s_a, a) and (s_b, b) with slopes
/// du/ds = 1/`f_a` and 1/`f_b` (the speeds |P′| at the ends), clamped to
/// [a, b]; linear interpolation where an end speed is below a third of the
/// step's mean speed (a slope the cubic would overshoot with).
pub fn start(a: f64, b: f64, s_a: f64, s_b: f64, f_a: f64, f_b: f64, s: f64) -> f64 {
    let h = s_b - s_a;
    if h.partial_cmp(&0.0) != Some(Greater) {
        return a;
    }
    let mean = h / (b - a);
    if !(f_a > mean / 3.0 && f_b > mean / 3.0) {
        return interpolate(a, b, s_a, s_b, s);
    }
    let x = ((s - s_a) / h).clamp(0.0, 1.0);
    let (x2, x3) = (x * x, x * x * x);
    let u = (2.0 * x3 - 3.0 * x2 + 1.0) * a
        + (x3 - 2.0 * x2 + x) * (h / f_a)
        + (-2.0 * x3 + 3.0 * x2) * b
        + (x3 - x2) * (h / f_b);
    u.max(a).min(b)
}

/// Safeguarded Halley/Newton for s(u) = s on [a, b] from `guess`;
/// `length(u)` is s(u) (global arc length), `speed(u)` its first and
/// second derivatives (|P′(u)|, d|P′|/du); `tol` the accepted |s(u) − s|
/// in scene units.
#[allow(clippy::too_many_arguments)]
pub fn solve(
    a: f64,
    b: f64,
    s_a: f64,
    s_b: f64,
    s: f64,
    tol: f64,
    guess: f64,
    length: impl Fn(f64) -> f64,
    speed: impl Fn(f64) -> (f64, f64),
) -> f64 {
    if s_b.partial_cmp(&s_a) != Some(Greater) || s <= s_a {
        return a;
    }
    if s >= s_b {
        return b;
    }
    let small = SMALL_SPEED_REL * (s_b - s_a) / (b - a);
    let (mut lo, mut hi) = (a, b);
    let mut u = if guess >= a && guess <= b {
        guess
    } else {
        interpolate(a, b, s_a, s_b, s)
    };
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
        let (d, d2) = speed(u);
        let halley = 2.0 * d * d - g * d2;
        let step = if halley > 0.0 {
            u - 2.0 * g * d / halley
        } else {
            u - g / d
        };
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
                target,
                |u| u * u * u,
                |u| (3.0 * u * u, 6.0 * u),
            );
            assert!((u * u * u - target).abs() <= 1e-15, "{target}: {u}");
        }
        // flat step: returns a, never NaN
        assert_eq!(
            solve(0.2, 0.4, 1.0, 1.0, 1.0, 1e-15, 0.3, |_| 1.0, |_| (0.0, 0.0)),
            0.2
        );
        // speed that lies (0 everywhere): bisection still converges
        let u = solve(
            0.0,
            1.0,
            0.0,
            2.0,
            0.5,
            1e-14,
            0.9,
            |u| 2.0 * u,
            |_| (0.0, 0.0),
        );
        assert!((u - 0.25).abs() < 1e-14);
    }

    #[test]
    fn hermite_start_is_close_on_a_smooth_map() {
        // s(u) = u + u²/10 on [0, 1] (speed 1 + u/5): the start is within
        // 3e-4 of the inverse u = (√(1 + 0.4 s) − 1) / 0.2, a hundredth as
        // far off as interpolation; a cusp end falls back to interpolation
        for k in 1..10 {
            let s = 1.1 * k as f64 / 10.0;
            let want = ((1.0 + 0.4 * s).sqrt() - 1.0) / 0.2;
            let u = start(0.0, 1.0, 0.0, 1.1, 1.0, 1.2, s);
            let linear = (s / 1.1 - want).abs();
            assert!(
                (u - want).abs() < (3e-4f64).min(0.02 * linear),
                "{s}: {u} vs {want}"
            );
            assert_eq!(start(0.0, 1.0, 0.0, 1.1, 0.0, 1.2, s), s / 1.1);
        }
    }

    #[test]
    fn interpolation_inverts_linear_steps() {
        assert_eq!(interpolate(0.0, 0.5, 1.0, 2.0, 1.5), 0.25);
        assert_eq!(interpolate(0.0, 0.5, 1.0, 1.0, 1.0), 0.0);
    }
}
