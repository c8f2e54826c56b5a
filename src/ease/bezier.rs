//! `cubic-bezier(X1,Y1,X2,Y2)` as CSS Easing Functions Level 1 (§2.2,
//! "cubic Bézier easing functions") defines it: the Bézier curve from
//! (0, 0) to (1, 1) with control points (X1, Y1), (X2, Y2), X in [0, 1], read
//! as y over x. For a time t the curve parameter p with x(p) = t is found by
//! Newton's method from p = t, falling back to bisection (x is monotone in p
//! because X1, X2 ∈ [0, 1]) when Newton stalls or leaves [0, 1].

/// |x(p) − t| at which the parameter solve stops (normalized time).
pub const BEZIER_TIME_TOL: f64 = 1e-9;

use super::hermite::quadratic_roots;

/// Newton iterations tried before bisection.
const NEWTON_STEPS: usize = 8;

/// Power-form coefficients `((a·p + b)·p + c)·p` of one coordinate.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Poly {
    a: f64,
    b: f64,
    c: f64,
}

impl Poly {
    fn new(p1: f64, p2: f64) -> Self {
        let c = 3.0 * p1;
        let b = 3.0 * (p2 - p1) - c;
        Poly {
            a: 1.0 - c - b,
            b,
            c,
        }
    }
    fn at(&self, p: f64) -> f64 {
        ((self.a * p + self.b) * p + self.c) * p
    }
    fn d1(&self, p: f64) -> f64 {
        (3.0 * self.a * p + 2.0 * self.b) * p + self.c
    }
    fn d2(&self, p: f64) -> f64 {
        6.0 * self.a * p + 2.0 * self.b
    }
    fn d3(&self) -> f64 {
        6.0 * self.a
    }
}

/// A CSS cubic-bezier timing function.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct CubicBezier {
    x: Poly,
    y: Poly,
    identity: bool,
}

impl CubicBezier {
    /// Requires x1, x2 in [0, 1] (checked by the parser); y1, y2 any finite.
    pub fn new(x1: f64, y1: f64, x2: f64, y2: f64) -> Self {
        CubicBezier {
            x: Poly::new(x1, x2),
            y: Poly::new(y1, y2),
            identity: x1 == y1 && x2 == y2,
        }
    }

    /// The curve parameter p with |x(p) − t| ≤ `tol` (normalized time).
    pub fn solve(&self, t: f64, tol: f64) -> f64 {
        let mut p = t;
        for _ in 0..NEWTON_STEPS {
            let err = self.x.at(p) - t;
            if err.abs() <= tol {
                return p;
            }
            let d = self.x.d1(p);
            if d.abs() < 1e-12 {
                break;
            }
            p -= err / d;
            if !(0.0..=1.0).contains(&p) {
                break;
            }
        }
        let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
        p = t;
        for _ in 0..200 {
            let err = self.x.at(p) - t;
            if err.abs() <= tol {
                break;
            }
            if err < 0.0 {
                lo = p;
            } else {
                hi = p;
            }
            p = 0.5 * (lo + hi);
        }
        p
    }

    /// E(t) and dE/dt for t in [0, 1], solved to [`BEZIER_TIME_TOL`].
    pub fn eval(&self, t: f64) -> (f64, f64) {
        if self.identity {
            return (t, 1.0);
        }
        let p = self.solve(t, BEZIER_TIME_TOL);
        (self.y.at(p), self.slope(p))
    }

    /// dy/dx at parameter p; where x'(p) = 0 the limit by l'Hôpital's rule
    /// (±∞ if y moves first).
    fn slope(&self, p: f64) -> f64 {
        const EPS: f64 = 1e-12;
        let pairs = [
            (self.x.d1(p), self.y.d1(p)),
            (self.x.d2(p), self.y.d2(p)),
            (self.x.d3(), self.y.d3()),
        ];
        for (dx, dy) in pairs {
            if dx.abs() > EPS {
                return dy / dx;
            }
            if dy.abs() > EPS {
                return dy.signum() * f64::INFINITY;
            }
        }
        0.0
    }

    /// Times where dy/dp changes sign (so the function may back up).
    pub fn critical_points(&self) -> Vec<f64> {
        let y = &self.y;
        quadratic_roots(3.0 * y.a, 2.0 * y.b, y.c)
            .into_iter()
            .filter(|p| *p > 0.0 && *p < 1.0)
            .map(|p| self.x.at(p))
            .collect()
    }

    /// Whether E(t) = t (both control points on the diagonal).
    pub fn is_constant(&self) -> bool {
        self.identity
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solve_meets_each_tolerance_of_a_sweep() {
        for &(x1, y1, x2, y2) in &[
            (0.25, 0.1, 0.25, 1.0),
            (0.42, 0.0, 0.58, 1.0),
            (0.0, 0.9, 1.0, 0.1),
            (1.0, 0.0, 0.0, 1.0),
        ] {
            let b = CubicBezier::new(x1, y1, x2, y2);
            for &tol in &[1e-3, 1e-6, 1e-9, 1e-12, 1e-14] {
                for i in 0..=200 {
                    let t = i as f64 / 200.0;
                    let p = b.solve(t, tol);
                    assert!((0.0..=1.0).contains(&p));
                    assert!((b.x.at(p) - t).abs() <= tol, "tol {tol} t {t}");
                }
            }
        }
    }

    #[test]
    fn slope_limits_at_flat_x() {
        // X1 = 0, Y1 > 0: vertical tangent at the start.
        assert_eq!(
            CubicBezier::new(0.0, 0.5, 0.5, 1.0).eval(0.0).1,
            f64::INFINITY
        );
        // X1 = Y1 = 0: l'Hôpital gives Y2 / X2 at p = 0.
        let s = CubicBezier::new(0.0, 0.0, 0.5, 0.25).eval(0.0).1;
        assert!((s - 0.5).abs() < 1e-12, "{s}");
    }
}
