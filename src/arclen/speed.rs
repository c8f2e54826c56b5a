//! The speed integrand |P′(u)| of one cubic segment and its exact
//! antiderivatives where they exist.
//!
//! For P(u) = c0 + c1 u + c2 u² + c3 u³ the squared speed is the quartic
//! A u⁴ + B u³ + C u² + D u + E of [`CubicSegment::speed_squared_poly`]
//! (Parent, "Computer Animation", 3rd ed., §3.2, in 3-D), so
//! |P′(u)| = √(A u⁴ + B u³ + C u² + D u + E), evaluated by Horner's scheme
//! and clamped at 0 against round-off.
//!
//! Closed forms (used when [`Speed::new`] is asked for them):
//! - straight segment (c2 = c3 = 0): s(u) = |c1| u;
//! - quadratic segment (c3 = 0): P′(u) = p + q u with p = c1, q = 2 c2.
//!   Writing p + q u = q (u + u₀) + h with h ⊥ q gives
//!   |P′| = |q| √(x² + k²), x = u + u₀, u₀ = p·q / |q|², k = |h| / |q|, and
//!   ∫ √(x² + k²) dx = ½ (x √(x² + k²) + k² asinh(x / k))
//!   (a table integral; the vector form avoids the cancellation
//!   of the textbook ∫√(a u² + b u + c) when b² ≈ 4ac).
//!
//! A coefficient below [`NEGLIGIBLE_COEFF_REL`] of the others is treated as
//! zero (Hermite segments built from straight data carry such round-off);
//! dropping it changes the length by at most |c3| (or |c2| + |c3|), which
//! is added to the error bound.

use std::cmp::Ordering::Greater;

use crate::curve::CubicSegment;
use glam::DVec3;

/// A coefficient whose length is at most this fraction (dimensionless) of
/// the sum of the lower coefficients' lengths counts as zero.
pub const NEGLIGIBLE_COEFF_REL: f64 = 1e-14;

/// Largest condition number (|F(0)| + |F(1)|) / L (dimensionless) for
/// which the quadratic closed form is used; beyond it the subtraction
/// F(1) − F(0) would lose more than about 4 digits and quadrature is used.
const MAX_CLOSED_FORM_CONDITION: f64 = 1e4;

/// Which closed form a segment has, if any.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Form {
    /// P′ ≡ 0: the segment stays at one point; its length is 0.
    Zero,
    /// Straight at constant parametric speed (scene units per unit u).
    Line { speed: f64 },
    /// |P′(u)| = scale · √((u + u0)² + k²).
    Quadratic { scale: f64, u0: f64, k: f64 },
    /// No closed form used: integrate numerically.
    General,
}

/// The speed integrand of one segment, with the segment: what measuring
/// it needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Speed {
    seg: CubicSegment,
    integrand: Integrand,
}

/// The speed integrand alone, 80 bytes a segment: what the map keeps for
/// its queries, which never evaluate a position (chord tables
/// interpolate between their entries).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Integrand {
    poly: [f64; 5],
    form: Form,
    /// Upper bound (scene units) on the length change from dropped coefficients.
    neglected: f64,
}

impl std::ops::Deref for Speed {
    type Target = Integrand;

    fn deref(&self) -> &Integrand {
        &self.integrand
    }
}

impl Speed {
    /// The integrand of `seg`; with `closed_forms` the exact forms above are
    /// detected (a constant segment is always `Form::Zero`).
    pub fn new(seg: &CubicSegment, closed_forms: bool) -> Self {
        let [_, c1, c2, c3] = seg.coeffs;
        let (l1, l2, l3) = (c1.length(), c2.length(), c3.length());
        let mut speed = Integrand {
            poly: seg.speed_squared_poly(),
            form: Form::General,
            neglected: 0.0,
        };
        let with = |integrand| Speed {
            seg: *seg,
            integrand,
        };
        if l1 == 0.0 && l2 == 0.0 && l3 == 0.0 {
            speed.form = Form::Zero;
            speed.poly = [0.0; 5];
            return with(speed);
        }
        if !closed_forms || !(l1 + l2 + l3).is_finite() {
            return with(speed);
        }
        let negligible3 = l3 <= NEGLIGIBLE_COEFF_REL * (l1 + l2);
        let negligible2 = l2 <= NEGLIGIBLE_COEFF_REL * l1;
        if negligible3 && negligible2 {
            speed.form = Form::Line { speed: l1 };
            speed.neglected = l2 + l3;
        } else if negligible3 {
            if let Some(form) = quadratic(c1, 2.0 * c2) {
                speed.form = form;
                speed.neglected = l3;
            }
        }
        with(speed)
    }

    /// The integrand alone (what [`ArcLengthMap`](super::ArcLengthMap)
    /// keeps).
    pub fn integrand(&self) -> Integrand {
        self.integrand
    }

    /// Power-form coefficients `[c0, c1, c2, c3]` of the segment.
    pub fn coeffs(&self) -> [DVec3; 4] {
        self.seg.coeffs
    }

    /// Position P(u) (for the chord tables).
    pub fn point(&self, u: f64) -> DVec3 {
        self.seg.eval(u)
    }
}

impl Integrand {
    /// The closed form in use (or `General`).
    #[cfg(test)]
    pub fn form(&self) -> Form {
        self.form
    }

    /// True when lengths come from an exact antiderivative (or are zero).
    pub fn is_closed(&self) -> bool {
        self.form != Form::General
    }

    /// |P′(u)| = √(A u⁴ + B u³ + C u² + D u + E), scene units per unit u.
    pub fn at(&self, u: f64) -> f64 {
        let [a, b, c, d, e] = self.poly;
        let sq = (((a * u + b) * u + c) * u + d) * u + e;
        if sq > 0.0 {
            sq.sqrt()
        } else {
            0.0
        }
    }

    /// |P′(u)| and its derivative d|P′|/du = q′(u) / (2 |P′(u)|), q the
    /// quartic under the root; the derivative is 0 where |P′| is 0.
    pub fn at_with_slope(&self, u: f64) -> (f64, f64) {
        let [a, b, c, d, e] = self.poly;
        let sq = (((a * u + b) * u + c) * u + d) * u + e;
        if sq > 0.0 {
            let dsq = ((4.0 * a * u + 3.0 * b) * u + 2.0 * c) * u + d;
            let f = sq.sqrt();
            (f, 0.5 * dsq / f)
        } else {
            (0.0, 0.0)
        }
    }

    /// The exact antiderivative F(u) with F′ = |P′| (closed forms only;
    /// 0 for `General`).
    pub fn antiderivative(&self, u: f64) -> f64 {
        match self.form {
            Form::Zero | Form::General => 0.0,
            Form::Line { speed } => speed * u,
            Form::Quadratic { scale, u0, k } => scale * primitive(u + u0, k),
        }
    }

    /// Bound (scene units) on the error of F(b) − F(a) as an arc length:
    /// 8 ulp of the terms plus the dropped-coefficient bound.
    pub fn closed_form_error(&self, a: f64, b: f64) -> f64 {
        8.0 * f64::EPSILON * (self.antiderivative(a).abs() + self.antiderivative(b).abs())
            + self.neglected
    }
}

/// ½ (x √(x² + k²) + k² asinh(x / k)), the antiderivative of √(x² + k²).
fn primitive(x: f64, k: f64) -> f64 {
    let r = x.hypot(k);
    let k2 = k * k;
    let log_term = if k2 > 0.0 { k2 * (x / k).asinh() } else { 0.0 };
    0.5 * (x * r + log_term)
}

/// The quadratic form of |p + q u|, or `None` if ill-conditioned.
fn quadratic(p: DVec3, q: DVec3) -> Option<Form> {
    let qq = q.length_squared();
    if qq.partial_cmp(&0.0) != Some(Greater) {
        return None;
    }
    let scale = qq.sqrt();
    let u0 = p.dot(q) / qq;
    let k = (p - u0 * q).length() / scale;
    let (f0, f1) = (primitive(u0, k), primitive(1.0 + u0, k));
    let len = f1 - f0;
    let condition = (f0.abs() + f1.abs()) / len;
    (len > 0.0 && condition.is_finite() && condition <= MAX_CLOSED_FORM_CONDITION)
        .then_some(Form::Quadratic { scale, u0, k })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integrand_matches_derivative_length() {
        let seg = CubicSegment::new(
            DVec3::new(1.0, 0.0, 2.0),
            DVec3::new(0.5, -1.0, 3.0),
            DVec3::new(2.0, 1.0, -1.0),
            DVec3::new(-1.0, 0.25, 0.5),
        );
        let s = Speed::new(&seg, true);
        assert_eq!(s.form(), Form::General);
        for i in 0..=16 {
            let u = i as f64 / 16.0;
            let want = seg.deriv(u).length();
            assert!((s.at(u) - want).abs() <= 1e-14 * want.max(1.0));
            // the slope against a central difference (error O(h²) ≈ 1e-10)
            let h = 1e-5;
            let fd = (seg.deriv(u + h).length() - seg.deriv(u - h).length()) / (2.0 * h);
            let (f, slope) = s.at_with_slope(u);
            assert_eq!(f, s.at(u));
            assert!(
                (slope - fd).abs() <= 1e-8 * want.max(1.0),
                "{slope} vs {fd}"
            );
        }
    }

    #[test]
    fn forms_are_detected() {
        let z = DVec3::ZERO;
        let line = CubicSegment::line(DVec3::ONE, DVec3::new(4.0, 5.0, 1.0));
        assert_eq!(Speed::new(&line, true).form(), Form::Line { speed: 5.0 });
        assert_eq!(Speed::new(&line, false).form(), Form::General);
        let point = CubicSegment::constant(DVec3::ONE);
        assert_eq!(Speed::new(&point, false).form(), Form::Zero);
        let quad = CubicSegment::new(z, DVec3::X, DVec3::Y, z);
        assert!(matches!(
            Speed::new(&quad, true).form(),
            Form::Quadratic { .. }
        ));
        // A quadratic far from its vertex is ill-conditioned: numerical.
        let flat = CubicSegment::new(z, DVec3::X * 1e6, DVec3::new(1e-3, 1e-3, 0.0), z);
        assert_eq!(Speed::new(&flat, true).form(), Form::General);
    }

    #[test]
    fn quadratic_closed_form_derivative_is_the_speed() {
        // p ∥ q (k = 0, a turn-back cusp at u = 0.5) and a generic case
        let cases = [
            CubicSegment::new(DVec3::ZERO, -DVec3::X, 0.5 * DVec3::X, DVec3::ZERO),
            CubicSegment::new(
                DVec3::ZERO,
                DVec3::new(1.0, 2.0, 0.0),
                DVec3::new(0.0, -1.0, 3.0),
                DVec3::ZERO,
            ),
        ];
        for seg in cases {
            let s = Speed::new(&seg, true);
            assert!(s.is_closed());
            for i in 1..20 {
                let u = i as f64 / 20.0;
                let h = 1e-5;
                let fd = (s.antiderivative(u + h) - s.antiderivative(u - h)) / (2.0 * h);
                assert!((fd - s.at(u)).abs() < 1e-8, "u={u} fd={fd} at={}", s.at(u));
            }
        }
    }
}
