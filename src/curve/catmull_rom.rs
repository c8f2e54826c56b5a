//! Catmull–Rom splines: uniform (knots at the key times), centripetal and
//! chordal; see [`SplineKind::CatmullRom`](super::SplineKind::CatmullRom),
//! [`Centripetal`](super::SplineKind::Centripetal) and
//! [`Chordal`](super::SplineKind::Chordal).
//!
//! Uniform: per-second tangents `v_i = (p_{i+1} − p_{i−1}) / (t_{i+1} − t_{i−1})`
//! (Kochanek & Bartels 1984: the uniform tangent rescaled for uneven
//! spacing), then Hermite segments.
//!
//! Centripetal and chordal: the Barry–Goldman pyramid with chord-parameter
//! spacing `d_i = |p_{i+1} − p_i|^α` is, on each segment, the Hermite cubic
//! whose end tangents are the derivatives of the parabolas through three
//! neighbouring keys (Yuksel, Schaefer & Keyser 2011, tangent form):
//!
//! ```text
//! m_i = (p_i − p_{i−1})/d_{i−1} − (p_{i+1} − p_{i−1})/(d_{i−1} + d_i) + (p_{i+1} − p_i)/d_i
//! segment i = Hermite(p_i, d_i·m_i, p_{i+1}, d_i·m_{i+1})
//! ```
//!
//! The phantom keys mirrored through the ends give `d₋₁ = d₀` and
//! `d₀·m₀ = p₁ − p₀` (likewise at the far end), which is used directly.
//! Callers pass stretches without holds, so every `d_i > 0`.

use super::{hermite, CubicSegment};
use glam::DVec3;

/// Per-second Catmull–Rom velocities at every key of a stretch, with the
/// mirrored-phantom end rule `v₀ = (p₁ − p₀)/h₀`.
pub(super) fn velocities(times: &[f64], points: &[DVec3]) -> Vec<DVec3> {
    let n = points.len();
    (0..n)
        .map(|i| {
            let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
            (points[b] - points[a]) / (times[b] - times[a])
        })
        .collect()
}

/// Uniform Catmull–Rom with knots at the key times.
pub(super) fn uniform(times: &[f64], points: &[DVec3]) -> Vec<CubicSegment> {
    let v = velocities(times, points);
    hermite::from_velocities(times, points, &v, &v)
}

/// Derivative at the middle node of the parabola through `(−da, p0)`,
/// `(0, p1)`, `(db, p2)`: Yuksel's tangent form of the Barry–Goldman curve.
pub(super) fn parabola_tangent(p0: DVec3, p1: DVec3, p2: DVec3, da: f64, db: f64) -> DVec3 {
    (p1 - p0) / da - (p2 - p0) / (da + db) + (p2 - p1) / db
}

/// Catmull–Rom with Barry–Goldman knot spacing `|p_{i+1} − p_i|^alpha`
/// (0.5 centripetal, 1 chordal; 0 is the uniform parameter spacing).
/// Each segment's chord-parameter interval maps linearly onto its key
/// interval, so the key times do not enter the shape.
pub(super) fn barry_goldman(points: &[DVec3], alpha: f64) -> Vec<CubicSegment> {
    let n = points.len();
    let d: Vec<f64> = points
        .windows(2)
        .map(|w| (w[1] - w[0]).length().powf(alpha))
        .collect();
    // m[i]: tangent at key i per unit chord parameter (interior keys only)
    let m: Vec<DVec3> = (0..n)
        .map(|i| {
            if i == 0 || i == n - 1 {
                DVec3::ZERO
            } else {
                parabola_tangent(points[i - 1], points[i], points[i + 1], d[i - 1], d[i])
            }
        })
        .collect();
    (0..n - 1)
        .map(|i| {
            let m0 = if i == 0 {
                points[1] - points[0]
            } else {
                m[i] * d[i]
            };
            let m1 = if i + 1 == n - 1 {
                points[n - 1] - points[n - 2]
            } else {
                m[i + 1] * d[i]
            };
            CubicSegment::hermite(points[i], m0, points[i + 1], m1)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// With α = 0 the Barry–Goldman spacing is uniform, so on evenly spaced
    /// keys it must equal the time-knot uniform Catmull–Rom.
    #[test]
    fn alpha_zero_is_uniform_on_even_keys() {
        let points = [
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.0, 2.0, 0.0),
            DVec3::new(3.0, 2.5, -1.0),
            DVec3::new(4.0, 0.0, 1.0),
            DVec3::new(6.0, -1.0, 0.0),
        ];
        let times = [0.5, 0.75, 1.0, 1.25, 1.5];
        let a = barry_goldman(&points, 0.0);
        let b = uniform(&times, &points);
        for (sa, sb) in a.iter().zip(&b) {
            for k in 0..4 {
                assert!((sa.coeffs[k] - sb.coeffs[k]).length() < 1e-13);
            }
        }
    }

    /// Closed form: the parabola tangent of points on y = x² at x = 1 is 2.
    #[test]
    fn parabola_tangent_closed_form() {
        let f = |x: f64| DVec3::new(x, x * x, 0.0);
        let m = parabola_tangent(f(0.2), f(1.0), f(2.5), 0.8, 1.5);
        assert!((m - DVec3::new(1.0, 2.0, 0.0)).length() < 1e-14);
    }
}
