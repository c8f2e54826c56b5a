//! The one representation every spline family compiles to: a piecewise cubic
//! in power form with knots in seconds.
//!
//! Segment `i` spans key times `knots[i]..knots[i+1]` and is written in its
//! local parameter `u = (t − knots[i]) / (knots[i+1] − knots[i])` ∈ [0, 1]:
//!
//! ```text
//! P(u) = c0 + c1·u + c2·u² + c3·u³
//! ```
//!
//! The power form is what the arc-length module needs to build the analytic
//! speed integrand |P′(u)|² = A·u⁴ + B·u³ + C·u² + D·u + E (Eberly,
//! "Moving Along a Curve with Specified Speed", 2008; Parent, "Computer
//! Animation", 3rd ed., §3.2.1).

use super::CurveError;
use glam::DVec3;

/// A cubic segment in power form over its local parameter `u` ∈ [0, 1].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CubicSegment {
    /// Power-form coefficients `[c0, c1, c2, c3]`.
    pub coeffs: [DVec3; 4],
}

impl CubicSegment {
    /// A segment from its power-form coefficients.
    pub fn new(c0: DVec3, c1: DVec3, c2: DVec3, c3: DVec3) -> Self {
        CubicSegment {
            coeffs: [c0, c1, c2, c3],
        }
    }

    /// A segment that stays at `p`.
    pub fn constant(p: DVec3) -> Self {
        CubicSegment::new(p, DVec3::ZERO, DVec3::ZERO, DVec3::ZERO)
    }

    /// The straight segment from `p0` to `p1` at constant parametric speed.
    pub fn line(p0: DVec3, p1: DVec3) -> Self {
        CubicSegment::new(p0, p1 - p0, DVec3::ZERO, DVec3::ZERO)
    }

    /// Cubic Hermite segment from end points and end derivatives with respect
    /// to `u` (a per-second tangent times the segment's duration).
    ///
    /// Uses the Hermite basis h00 = 2u³−3u²+1, h10 = u³−2u²+u,
    /// h01 = −2u³+3u², h11 = u³−u² (glTF 2.0 Appendix C).
    pub fn hermite(p0: DVec3, m0: DVec3, p1: DVec3, m1: DVec3) -> Self {
        let c2 = 3.0 * (p1 - p0) - 2.0 * m0 - m1;
        let c3 = 2.0 * (p0 - p1) + m0 + m1;
        CubicSegment::new(p0, m0, c2, c3)
    }

    /// Cubic Bézier segment from its four control points (Bernstein form).
    pub fn bezier(b0: DVec3, b1: DVec3, b2: DVec3, b3: DVec3) -> Self {
        let c1 = 3.0 * (b1 - b0);
        let c2 = 3.0 * (b2 - 2.0 * b1 + b0);
        let c3 = b3 - 3.0 * b2 + 3.0 * b1 - b0;
        CubicSegment::new(b0, c1, c2, c3)
    }

    /// Position at local parameter `u` (Horner's scheme).
    pub fn eval(&self, u: f64) -> DVec3 {
        let [c0, c1, c2, c3] = self.coeffs;
        ((c3 * u + c2) * u + c1) * u + c0
    }

    /// First derivative dP/du.
    pub fn deriv(&self, u: f64) -> DVec3 {
        let [_, c1, c2, c3] = self.coeffs;
        (3.0 * c3 * u + 2.0 * c2) * u + c1
    }

    /// Second derivative d²P/du².
    pub fn deriv2(&self, u: f64) -> DVec3 {
        let [_, _, c2, c3] = self.coeffs;
        6.0 * c3 * u + 2.0 * c2
    }

    /// Third derivative d³P/du³ (constant over the segment).
    pub fn deriv3(&self) -> DVec3 {
        6.0 * self.coeffs[3]
    }

    /// Coefficients `[A, B, C, D, E]` of |P′(u)|² = A·u⁴ + B·u³ + C·u² + D·u + E,
    /// the squared speed with respect to `u` (the 3-D form of Parent's A…E).
    pub fn speed_squared_poly(&self) -> [f64; 5] {
        // P'(u) = c1 + 2 c2 u + 3 c3 u²  =  p + q u + r u²
        let [_, c1, c2, c3] = self.coeffs;
        let (p, q, r) = (c1, 2.0 * c2, 3.0 * c3);
        [
            r.dot(r),
            2.0 * q.dot(r),
            q.dot(q) + 2.0 * p.dot(r),
            2.0 * p.dot(q),
            p.dot(p),
        ]
    }
}

/// A continuous path in 3-D over a time domain in seconds.
///
/// Every spline family compiles to [`CubicPath`], which implements this; the
/// trait exists so that measures and tests can treat any path alike.
pub trait Curve {
    /// First and last time of the path, in seconds.
    fn domain(&self) -> (f64, f64);
    /// Position at time `t` (seconds), clamped to the domain.
    fn position(&self, t: f64) -> DVec3;
    /// Velocity dP/dt at time `t`, in scene units per second.
    fn velocity(&self, t: f64) -> DVec3;
    /// Acceleration d²P/dt² at time `t`, in scene units per second².
    fn acceleration(&self, t: f64) -> DVec3;

    /// Curvature |P′ × P″| / |P′|³ at time `t`, per scene unit (any
    /// parametrization gives the same); infinite where the path stops.
    fn curvature(&self, t: f64) -> f64 {
        let v = self.velocity(t);
        let speed = v.length();
        if speed > 0.0 {
            v.cross(self.acceleration(t)).length() / (speed * speed * speed)
        } else {
            f64::INFINITY
        }
    }
}

/// A piecewise cubic path with knots at key times (seconds).
///
/// Invariants (checked by [`CubicPath::new`]): at least one segment;
/// `knots.len() == segments.len() + 1`; knots finite and strictly
/// increasing. A single key is represented by [`CubicPath::point`].
#[derive(Debug, Clone, PartialEq)]
pub struct CubicPath {
    knots: Vec<f64>,
    segments: Vec<CubicSegment>,
}

impl CubicPath {
    /// Builds a path from knots (seconds) and one segment per knot interval.
    pub fn new(knots: Vec<f64>, segments: Vec<CubicSegment>) -> Result<Self, CurveError> {
        if segments.is_empty() || knots.len() != segments.len() + 1 {
            return Err(CurveError::Shape {
                knots: knots.len(),
                segments: segments.len(),
            });
        }
        for (i, &k) in knots.iter().enumerate() {
            if !k.is_finite() || (i > 0 && k <= knots[i - 1]) {
                return Err(CurveError::Knot { index: i, value: k });
            }
        }
        Ok(CubicPath { knots, segments })
    }

    /// A path that is one point at time `t`: its domain is `(t, t)`.
    pub fn point(p: DVec3, t: f64) -> Self {
        CubicPath {
            knots: vec![t, t],
            segments: vec![CubicSegment::constant(p)],
        }
    }

    /// True for a path made by [`CubicPath::point`].
    pub fn is_point(&self) -> bool {
        self.knots[0] == self.knots[1] && self.segments.len() == 1
    }

    /// Knot times in seconds.
    pub fn knots(&self) -> &[f64] {
        &self.knots
    }

    /// The segments, one per knot interval.
    pub fn segments(&self) -> &[CubicSegment] {
        &self.segments
    }

    /// Duration of segment `i` in seconds.
    pub fn segment_duration(&self, i: usize) -> f64 {
        self.knots[i + 1] - self.knots[i]
    }

    /// The segment holding time `t` and the local parameter `u` ∈ [0, 1]
    /// there; times outside the domain clamp to its ends. A knot time
    /// belongs to the segment that starts there (the last knot to the last
    /// segment). O(log n) by binary search.
    pub fn locate(&self, t: f64) -> (usize, f64) {
        let n = self.segments.len();
        let (t0, t1) = (self.knots[0], self.knots[n]);
        if self.is_point() || t <= t0 || t.is_nan() {
            return (0, 0.0);
        }
        if t >= t1 {
            return (n - 1, 1.0);
        }
        // first knot greater than t, minus one
        let i = self.knots.partition_point(|&k| k <= t) - 1;
        let i = i.min(n - 1);
        let u = (t - self.knots[i]) / self.segment_duration(i);
        (i, u.clamp(0.0, 1.0))
    }
}

/// A segment on its own parameter `u` in [0, 1] (so its velocity is per
/// unit of `u`): curvature sampled per segment, as the cusp search does,
/// needs no time to find the segment again.
impl Curve for CubicSegment {
    fn domain(&self) -> (f64, f64) {
        (0.0, 1.0)
    }

    fn position(&self, u: f64) -> DVec3 {
        self.eval(u.clamp(0.0, 1.0))
    }

    fn velocity(&self, u: f64) -> DVec3 {
        self.deriv(u.clamp(0.0, 1.0))
    }

    fn acceleration(&self, u: f64) -> DVec3 {
        self.deriv2(u.clamp(0.0, 1.0))
    }
}

impl Curve for CubicPath {
    fn domain(&self) -> (f64, f64) {
        (
            self.knots[0],
            *self.knots.last().expect("at least two knots"),
        )
    }

    fn position(&self, t: f64) -> DVec3 {
        let (i, u) = self.locate(t);
        self.segments[i].eval(u)
    }

    fn velocity(&self, t: f64) -> DVec3 {
        if self.is_point() {
            return DVec3::ZERO;
        }
        let (i, u) = self.locate(t);
        self.segments[i].deriv(u) / self.segment_duration(i)
    }

    fn acceleration(&self, t: f64) -> DVec3 {
        if self.is_point() {
            return DVec3::ZERO;
        }
        let (i, u) = self.locate(t);
        let h = self.segment_duration(i);
        self.segments[i].deriv2(u) / (h * h)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hermite_and_bezier_forms_agree_at_ends() {
        let (p0, m0, p1, m1) = (
            DVec3::new(0.0, 1.0, 2.0),
            DVec3::new(3.0, 0.0, -1.0),
            DVec3::new(4.0, -2.0, 1.0),
            DVec3::new(1.0, 1.0, 1.0),
        );
        let h = CubicSegment::hermite(p0, m0, p1, m1);
        assert!((h.eval(0.0) - p0).length() < 1e-15);
        assert!((h.eval(1.0) - p1).length() < 1e-14);
        assert!((h.deriv(0.0) - m0).length() < 1e-14);
        assert!((h.deriv(1.0) - m1).length() < 1e-14);
        let b = CubicSegment::bezier(p0, p0 + m0 / 3.0, p1 - m1 / 3.0, p1);
        for k in 0..=10 {
            let u = k as f64 / 10.0;
            assert!((b.eval(u) - h.eval(u)).length() < 1e-13);
        }
    }

    #[test]
    fn speed_poly_matches_derivative() {
        let s = CubicSegment::new(
            DVec3::new(1.0, 2.0, 3.0),
            DVec3::new(-1.0, 0.5, 2.0),
            DVec3::new(0.3, -2.0, 1.0),
            DVec3::new(2.0, 1.0, -0.5),
        );
        let [a, b, c, d, e] = s.speed_squared_poly();
        for k in 0..=20 {
            let u = k as f64 / 20.0;
            let poly = (((a * u + b) * u + c) * u + d) * u + e;
            assert!((poly - s.deriv(u).length_squared()).abs() < 1e-12 * (1.0 + poly));
        }
    }

    #[test]
    fn locate_clamps_and_finds_segments() {
        let segs = vec![CubicSegment::constant(DVec3::ZERO); 3];
        let p = CubicPath::new(vec![0.0, 1.0, 3.0, 4.0], segs).unwrap();
        assert_eq!(p.locate(-1.0), (0, 0.0));
        assert_eq!(p.locate(0.5), (0, 0.5));
        assert_eq!(p.locate(1.0), (1, 0.0));
        assert_eq!(p.locate(2.0), (1, 0.5));
        assert_eq!(p.locate(4.0), (2, 1.0));
        assert_eq!(p.locate(9.0), (2, 1.0));
        assert!(CubicPath::new(vec![0.0, 0.0], vec![CubicSegment::constant(DVec3::ZERO)]).is_err());
    }
}
