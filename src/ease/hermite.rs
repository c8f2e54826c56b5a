//! Piecewise cubic Hermite interpolation of distance-time keys, with
//! monotone slopes by Fritsch & Carlson, "Monotone Piecewise Cubic
//! Interpolation", SIAM J. Numer. Anal. 17(2), 1980.
//!
//! Slopes: the mean of the neighbouring secants at interior keys (0 where
//! they differ in sign or one is 0), the one-sided secant at the ends; then
//! per interval with secant Δ ≠ 0, α = m_k/Δ and β = m_{k+1}/Δ are scaled
//! by 3/√(α² + β²) when α² + β² > 9, which keeps each interval monotone
//! (Fritsch–Carlson's sufficient circle condition); a flat interval gets
//! zero slopes at both ends. Given slopes (keys `T=S/V`) replace the computed
//! ones unchanged, so such a curve is monotone only if they allow it; the
//! exact times where its speed changes sign are returned for the check.

/// A C¹ piecewise cubic through (t_i, s_i) with slopes m_i (per unit t).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Hermite {
    t: Vec<f64>,
    s: Vec<f64>,
    m: Vec<f64>,
}

impl Hermite {
    /// Through the points, with Fritsch–Carlson slopes where `given[i]` is
    /// `None`. Requires ≥ 2 points with strictly increasing finite t (the
    /// callers check) and `given.len() == t.len()`.
    pub fn new(t: Vec<f64>, s: Vec<f64>, given: &[Option<f64>]) -> Self {
        let mut m = fritsch_carlson(&t, &s);
        for (mi, g) in m.iter_mut().zip(given) {
            if let Some(v) = g {
                *mi = *v;
            }
        }
        Hermite { t, s, m }
    }

    fn interval(&self, t: f64) -> usize {
        let n = self.t.len();
        self.t.partition_point(|&k| k <= t).clamp(1, n - 1) - 1
    }

    /// Power-form coefficients (a, b, c, d) of interval i in the local
    /// parameter u ∈ [0, 1], and the interval width h.
    fn coeffs(&self, i: usize) -> ([f64; 4], f64) {
        let h = self.t[i + 1] - self.t[i];
        let (p0, p1) = (self.s[i], self.s[i + 1]);
        let (m0, m1) = (self.m[i] * h, self.m[i + 1] * h);
        (
            [
                2.0 * p0 + m0 - 2.0 * p1 + m1,
                -3.0 * p0 - 2.0 * m0 + 3.0 * p1 - m1,
                m0,
                p0,
            ],
            h,
        )
    }

    /// The value and slope at t (clamped to the knots' range).
    pub fn eval(&self, t: f64) -> (f64, f64) {
        let t = t.clamp(self.t[0], self.t[self.t.len() - 1]);
        let i = self.interval(t);
        let ([a, b, c, _], h) = self.coeffs(i);
        let u = (t - self.t[i]) / h;
        // Value in the Hermite basis, exact at the knots (u = 0 and u = 1).
        let (u2, u3) = (u * u, u * u * u);
        let value = self.s[i] * (2.0 * u3 - 3.0 * u2 + 1.0)
            + self.m[i] * h * (u3 - 2.0 * u2 + u)
            + self.s[i + 1] * (3.0 * u2 - 2.0 * u3)
            + self.m[i + 1] * h * (u3 - u2);
        (value, ((3.0 * a * u + 2.0 * b) * u + c) / h)
    }

    /// The integral of the interpolant over interval i from its start to
    /// local parameter u.
    pub fn integral(&self, i: usize, u: f64) -> f64 {
        let ([a, b, c, d], h) = self.coeffs(i);
        h * u * (((a / 4.0 * u + b / 3.0) * u + c / 2.0) * u + d)
    }

    /// Knot times.
    pub fn knots(&self) -> &[f64] {
        &self.t
    }

    /// Knot values.
    pub fn values(&self) -> &[f64] {
        &self.s
    }

    /// The knots and every time inside an interval where the slope is 0
    /// (roots of the quadratic derivative).
    pub fn critical_points(&self) -> Vec<f64> {
        let mut out = self.t.clone();
        for i in 0..self.t.len() - 1 {
            let ([a, b, c, _], h) = self.coeffs(i);
            for u in quadratic_roots(3.0 * a, 2.0 * b, c) {
                if u > 0.0 && u < 1.0 {
                    out.push(self.t[i] + u * h);
                }
            }
        }
        out
    }
}

/// Real roots of q·x² + r·x + c (degenerate cases included).
pub(crate) fn quadratic_roots(q: f64, r: f64, c: f64) -> Vec<f64> {
    let scale = q.abs().max(r.abs()).max(c.abs());
    if scale == 0.0 {
        return Vec::new();
    }
    if q.abs() <= 1e-14 * scale {
        return if r.abs() > 1e-14 * scale {
            vec![-c / r]
        } else {
            Vec::new()
        };
    }
    let disc = r * r - 4.0 * q * c;
    if disc < 0.0 {
        return Vec::new();
    }
    // Numerically stable form: one root from the larger-magnitude branch.
    let k = -0.5 * (r + r.signum() * disc.sqrt());
    if k == 0.0 {
        return vec![0.0];
    }
    vec![k / q, c / k]
}

/// Fritsch–Carlson monotone slopes for the points (t_i, s_i).
fn fritsch_carlson(t: &[f64], s: &[f64]) -> Vec<f64> {
    let n = t.len();
    let d: Vec<f64> = (0..n - 1)
        .map(|i| (s[i + 1] - s[i]) / (t[i + 1] - t[i]))
        .collect();
    let mut m = vec![0.0; n];
    m[0] = d[0];
    m[n - 1] = d[n - 2];
    for i in 1..n - 1 {
        m[i] = if d[i - 1] * d[i] > 0.0 {
            0.5 * (d[i - 1] + d[i])
        } else {
            0.0
        };
    }
    for i in 0..n - 1 {
        if d[i] == 0.0 {
            m[i] = 0.0;
            m[i + 1] = 0.0;
            continue;
        }
        let alpha = m[i] / d[i];
        let beta = m[i + 1] / d[i];
        let r2 = alpha * alpha + beta * beta;
        if r2 > 9.0 {
            let tau = 3.0 / r2.sqrt();
            m[i] = tau * alpha * d[i];
            m[i + 1] = tau * beta * d[i];
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reproduces_a_cubic_from_its_own_slopes() {
        // With exact slopes given, a Hermite reproduces any cubic exactly.
        let f = |t: f64| 0.3 * t * t * t - 0.2 * t * t + 0.9 * t;
        let df = |t: f64| 0.9 * t * t - 0.4 * t + 0.9;
        let t = vec![0.0, 0.3, 0.5, 1.0];
        let s = t.iter().map(|&x| f(x)).collect();
        let g: Vec<_> = t.iter().map(|&x| Some(df(x))).collect();
        let h = Hermite::new(t, s, &g);
        for i in 0..=100 {
            let x = i as f64 / 100.0;
            let (v, d) = h.eval(x);
            assert!((v - f(x)).abs() < 1e-14 && (d - df(x)).abs() < 1e-13);
        }
    }

    #[test]
    fn fritsch_carlson_slopes_by_hand() {
        // Secants 0.1 and 0.9; initial slopes 0.1, 0.5, 0.9. On the first
        // interval α = 1, β = 5, α² + β² = 26 > 9: both scaled by 3/√26.
        let h = Hermite::new(vec![0.0, 1.0, 2.0], vec![0.0, 0.1, 1.0], &[None; 3]);
        let tau = 3.0 / 26f64.sqrt();
        let want = [tau * 0.1, tau * 0.5, 0.9];
        for (m, w) in h.m.iter().zip(want) {
            assert!((m - w).abs() < 1e-15, "{m} vs {w}");
        }
        // A local extremum and a flat stretch get zero slopes.
        let h = Hermite::new(
            vec![0.0, 1.0, 2.0, 3.0],
            vec![0.0, 1.0, 1.0, 0.5],
            &[None; 4],
        );
        assert_eq!(h.m, vec![1.0, 0.0, 0.0, -0.5]);
    }

    #[test]
    fn integral_matches_simpson_on_each_interval() {
        let h = Hermite::new(vec![0.0, 0.4, 1.0], vec![1.0, 3.0, 2.0], &[None; 3]);
        for i in 0..2 {
            let (a, b) = (h.t[i], h.t[i + 1]);
            // Simpson's rule is exact for cubics.
            let simpson =
                (b - a) / 6.0 * (h.eval(a).0 + 4.0 * h.eval(0.5 * (a + b)).0 + h.eval(b).0);
            assert!((h.integral(i, 1.0) - simpson).abs() < 1e-14);
        }
    }

    #[test]
    fn quadratic_roots_are_roots() {
        for &(q, r, c) in &[
            (1.0, -3.0, 2.0),
            (1e-20, 2.0, -1.0),
            (2.0, 0.0, -8.0),
            (1.0, 1e8, 1.0),
        ] {
            for x in quadratic_roots(q, r, c) {
                let scale = (q * x * x).abs() + (r * x).abs() + c.abs();
                assert!(
                    (q * x * x + r * x + c).abs() <= 1e-12 * scale,
                    "{q} {r} {c} {x}"
                );
            }
        }
        assert!(quadratic_roots(1.0, 0.0, 1.0).is_empty());
    }
}
