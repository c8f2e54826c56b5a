//! Natural cubic spline; see
//! [`SplineKind::Natural`](super::SplineKind::Natural).
//!
//! With `h_i = t_{i+1} − t_i` and `δ_i = (p_{i+1} − p_i)/h_i`, the second
//! derivatives `M_i` (per second²) at the keys solve the diagonally dominant
//! tridiagonal system
//!
//! ```text
//! h_{i−1} M_{i−1} + 2 (h_{i−1} + h_i) M_i + h_i M_{i+1} = 6 (δ_i − δ_{i−1}),   i = 1 … n−2
//! M₀ = M_{n−1} = 0   (natural end conditions)
//! ```
//!
//! solved per coordinate at once (the matrix is scalar) by the Thomas
//! algorithm, which needs no pivoting for diagonally dominant systems
//! (Conte & de Boor, "Elementary Numerical Analysis"). The key
//! velocities `v_i = δ_i − h_i (2M_i + M_{i+1})/6` (and
//! `v_{n−1} = δ_{n−2} + h_{n−2}(M_{n−2} + 2M_{n−1})/6`) then give Hermite
//! segments equal to the spline (Burden & Faires, "Numerical Analysis",
//! ch. 3, natural cubic spline).

use super::{hermite, CubicSegment};
use glam::DVec3;

/// Natural cubic spline through a stretch of at least three keys.
pub(super) fn segments(times: &[f64], points: &[DVec3]) -> Vec<CubicSegment> {
    let n = points.len();
    let h: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
    let delta: Vec<DVec3> = (0..n - 1)
        .map(|i| (points[i + 1] - points[i]) / h[i])
        .collect();
    let m = second_derivatives(&h, &delta);
    let mut v = Vec::with_capacity(n);
    for i in 0..n - 1 {
        v.push(delta[i] - h[i] * (2.0 * m[i] + m[i + 1]) / 6.0);
    }
    v.push(delta[n - 2] + h[n - 2] * (m[n - 2] + 2.0 * m[n - 1]) / 6.0);
    hermite::from_velocities(times, points, &v, &v)
}

/// The second derivatives `M_0 … M_{n−1}` of the natural spline (Thomas
/// algorithm on the interior equations).
fn second_derivatives(h: &[f64], delta: &[DVec3]) -> Vec<DVec3> {
    let n = h.len() + 1;
    let mut m = vec![DVec3::ZERO; n];
    if n < 3 {
        return m;
    }
    // forward sweep over interior rows i = 1 … n−2
    let mut c_prime = vec![0.0; n];
    let mut r_prime = vec![DVec3::ZERO; n];
    for i in 1..n - 1 {
        let (a, b, c) = (h[i - 1], 2.0 * (h[i - 1] + h[i]), h[i]);
        let r = 6.0 * (delta[i] - delta[i - 1]);
        let (cp, rp) = if i == 1 {
            (0.0, DVec3::ZERO)
        } else {
            (c_prime[i - 1], r_prime[i - 1])
        };
        let pivot = b - a * cp;
        c_prime[i] = c / pivot;
        r_prime[i] = (r - a * rp) / pivot;
    }
    // back substitution; M_{n−1} = 0
    for i in (1..n - 1).rev() {
        m[i] = r_prime[i] - c_prime[i] * m[i + 1];
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Thomas solve against the dense tridiagonal system it stands for.
    #[test]
    fn thomas_solves_the_system() {
        let h = [0.5, 1.5, 0.25, 2.0, 1.0];
        let delta: Vec<DVec3> = (0..5)
            .map(|i| DVec3::new(i as f64, (i * i) as f64 - 3.0, (-1.0f64).powi(i)))
            .collect();
        let m = second_derivatives(&h, &delta);
        assert_eq!(m[0], DVec3::ZERO);
        assert_eq!(m[5], DVec3::ZERO);
        for i in 1..5 {
            let lhs = h[i - 1] * m[i - 1] + 2.0 * (h[i - 1] + h[i]) * m[i] + h[i] * m[i + 1];
            let rhs = 6.0 * (delta[i] - delta[i - 1]);
            assert!((lhs - rhs).length() < 1e-12 * rhs.length().max(1.0));
        }
    }
}
