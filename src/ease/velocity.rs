//! `velocity:T=V,...`: a speed profile over normalized time, interpolated,
//! integrated exactly and normalized so the distance covered is 1.
//!
//! The velocity keys are joined by a Fritsch–Carlson monotone cubic (see
//! [`super::hermite`]), so between two keys the speed stays between their
//! values: non-negative keys give a non-negative speed, and the speed is C¹.
//! Before the first key and after the last the speed holds. The distance is
//! the exact integral of that cubic, D(t) = ∫₀ᵗ v, and E = D / D(1).

use super::hermite::Hermite;

/// A normalized, integrated velocity profile.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Velocity {
    v: Hermite,
    /// Integral of v from 0 to each knot.
    cum: Vec<f64>,
    area: f64,
    constant: bool,
}

impl Velocity {
    /// From keys (t_i, v_i) with strictly increasing t in [0, 1] (checked by
    /// the parser). Returns `None` if the total distance is not positive.
    pub fn new(keys: &[(f64, f64)]) -> Option<Self> {
        let mut t: Vec<f64> = keys.iter().map(|k| k.0).collect();
        let mut v: Vec<f64> = keys.iter().map(|k| k.1).collect();
        if t[0] > 0.0 {
            t.insert(0, 0.0);
            v.insert(0, v[0]);
        }
        if t[t.len() - 1] < 1.0 {
            t.push(1.0);
            v.push(v[v.len() - 1]);
        }
        let constant = v.iter().all(|&x| x == v[0]);
        let n = t.len();
        let h = Hermite::new(t, v, &vec![None; n]);
        let mut cum = vec![0.0; n];
        for i in 0..n - 1 {
            cum[i + 1] = cum[i] + h.integral(i, 1.0);
        }
        let area = cum[n - 1];
        (area > 0.0 && area.is_finite()).then_some(Velocity {
            v: h,
            cum,
            area,
            constant,
        })
    }

    /// E(t) and dE/dt for t in [0, 1].
    pub fn eval(&self, t: f64) -> (f64, f64) {
        let knots = self.v.knots();
        let n = knots.len();
        let i = knots.partition_point(|&k| k <= t).clamp(1, n - 1) - 1;
        let u = (t - knots[i]) / (knots[i + 1] - knots[i]);
        let d = if i == n - 2 && u >= 1.0 {
            self.area
        } else {
            self.cum[i] + self.v.integral(i, u)
        };
        (d / self.area, self.v.eval(t).0 / self.area)
    }

    /// The knots and the zero of the speed inside every interval whose ends
    /// differ in sign (one at most: the interpolant is monotone there).
    pub fn critical_points(&self) -> Vec<f64> {
        let (t, v) = (self.v.knots(), self.v.values());
        let mut out = t.to_vec();
        for i in 0..t.len() - 1 {
            if v[i] * v[i + 1] < 0.0 {
                let (mut lo, mut hi) = (t[i], t[i + 1]);
                for _ in 0..100 {
                    let mid = 0.5 * (lo + hi);
                    if (self.v.eval(mid).0 < 0.0) == (v[i] < 0.0) {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                out.push(0.5 * (lo + hi));
            }
        }
        out
    }

    /// Whether every velocity key is the same (then E(t) = t).
    pub fn is_constant(&self) -> bool {
        self.constant
    }
}
