//! Paths through keyframes: every spline family behind one [`Curve`] trait,
//! each compiled to a [`CubicPath`] (piecewise cubic, knots in seconds).
//!
//! The one public entry point is [`CubicPath::fit`]: key times, key points and
//! (optionally) per-second tangents in, a [`CubicPath`] out. This module
//! never sees glTF types.
//!
//! # Conventions shared by every family
//!
//! - **Knots** are the key times in seconds; segment `i` spans
//!   `[t_i, t_{i+1}]` and its local parameter `u` runs linearly in time.
//! - **Velocities are per second.** A family that builds tangents computes
//!   them per second and multiplies by the segment's duration `h_i` when it
//!   builds the segment, so uneven key spacing is respected.
//! - **Ends.** Families that need a neighbour beyond the first (last) key use
//!   a phantom key mirrored through it, `p₋₁ = 2p₀ − p₁` at
//!   `t₋₁ = 2t₀ − t₁`, unless their docs say otherwise.
//! - **Holds.** Two consecutive equal keys are a hold: that segment is
//!   constant (all coefficients but `c0` exactly zero). The keys are split at
//!   every hold and each moving stretch between holds is fitted on its own,
//!   with the family's end conditions at the hold, so no family overshoots
//!   into a hold and no division by a zero chord occurs. At a hold boundary
//!   every family is therefore C0 only (the velocity drops to zero).
//!   [`SplineKind::Hermite`] with tangents given is the exception: it is
//!   exactly the curve a glTF player plays, so a hold there is still only if
//!   its tangents are zero (which is how CUBICSPLINE encodes a hold).
//! - **Two keys** give one straight segment (for [`SplineKind::Hermite`]
//!   with given tangents: the segment those tangents define); **one key**
//!   gives [`CubicPath::point`].

mod bezier;
mod blended_parabolas;
mod bspline;
mod cardinal;
mod catmull_rom;
mod cubic;
mod four_point;
mod hermite;
mod kochanek_bartels;
mod linear;
mod natural;
mod poly;
mod shape_preserving;

pub use cubic::{CubicPath, CubicSegment, Curve};
pub use kochanek_bartels::Tcb;

use glam::DVec3;

/// Which spline family to fit through (or, for `BSpline`, near) the keys.
///
/// Each variant's docs have the same sections: interpolation, tangents,
/// continuity (at knots that are not hold boundaries, see the module docs),
/// parametrization and reference. "In time" means with respect to the key
/// times in seconds, which is what a player sees.
#[derive(Debug, Clone, PartialEq)]
pub enum SplineKind {
    /// The polyline a player plays for LINEAR keys.
    ///
    /// - Interpolation: through every key.
    /// - Tangents: none; each segment is `P(u) = p_i + u (p_{i+1} − p_i)`.
    /// - Continuity: C0.
    /// - Parametrization: linear in time within each key interval.
    /// - Reference: glTF 2.0 specification, Appendix C "Linear".
    Linear,
    /// Cubic Hermite: the keys' own tangents (glTF CUBICSPLINE), or
    /// estimated ones when the keys have none.
    ///
    /// - Interpolation: through every key.
    /// - Tangents: given tangents are per second (glTF in/out tangents) and
    ///   are scaled by the key interval: segment `i` is the Hermite cubic
    ///   with `m₀ = h_i · out_i`, `m₁ = h_i · in_{i+1}`. Without tangents they
    ///   are estimated as Catmull–Rom central differences per second,
    ///   `v_i = (p_{i+1} − p_{i−1}) / (t_{i+1} − t_{i−1})`, one-sided
    ///   `(p₁ − p₀)/h₀` at the ends (identical to [`SplineKind::CatmullRom`]).
    /// - Continuity: C1 in time where a key's in- and out-tangent agree
    ///   (always for estimated tangents), else C0.
    /// - Parametrization: linear in time within each key interval.
    /// - Reference: glTF 2.0 specification, Appendix C "Cubic Spline".
    Hermite,
    /// Uniform Catmull–Rom spline, with Kochanek–Bartels' timing adjustment
    /// for uneven key times.
    ///
    /// - Interpolation: through every key.
    /// - Tangents: per second `v_i = (p_{i+1} − p_{i−1}) / (t_{i+1} − t_{i−1})`;
    ///   for evenly spaced keys this is the classic `(p_{i+1} − p_{i−1})/2`
    ///   per unit parameter. Mirrored phantom keys at the ends.
    /// - Continuity: C1 in time.
    /// - Parametrization: knots at the key times (uniform for even keys).
    /// - Reference: Catmull & Rom, "A class of local interpolating splines",
    ///   1974; Kochanek & Bartels, SIGGRAPH 1984 (adjustment for
    ///   uneven key spacing).
    CatmullRom,
    /// Centripetal Catmull–Rom (α = 0.5): no cusps or self-intersections
    /// within a segment.
    ///
    /// - Interpolation: through every key.
    /// - Tangents: Barry–Goldman curve with knot spacing
    ///   `d_i = |p_{i+1} − p_i|^α`, in Yuksel's equivalent tangent form
    ///   `m_i = (p_i − p_{i−1})/d_{i−1} − (p_{i+1} − p_{i−1})/(d_{i−1} + d_i) +
    ///   (p_{i+1} − p_i)/d_i` (per unit of the chord parameter), times `d_i`
    ///   for segment `i`. Mirrored phantom keys at the ends (the end tangent
    ///   is the end chord).
    /// - Continuity: C1 in the chord parameter, G1 (continuous direction) in
    ///   time.
    /// - Parametrization: each segment's chord-parameter interval is mapped
    ///   linearly onto its key interval in seconds.
    /// - Reference: Barry & Goldman, SIGGRAPH 1988; Yuksel, Schaefer &
    ///   Keyser, "Parameterization and applications of Catmull–Rom curves",
    ///   Computer-Aided Design 43(7), 2011.
    Centripetal,
    /// Centripetal Catmull–Rom that keeps keyed straight runs straight and
    /// keyed corners sharp: what `--spline auto` fits through LINEAR keys.
    ///
    /// - Interpolation: through every key.
    /// - Tangents: [`SplineKind::Centripetal`]'s, except that three keys on
    ///   one line (to a few f32 steps, turning under 0.5 mrad) make both
    ///   their segments that line, a run's end key gives the curve beside
    ///   it the run's direction, and
    ///   at a corner (two straight segments meeting at an angle, or a run
    ///   turning by over 20° into a curve that turns less than half as much)
    ///   each side ends as a stretch does (on its chord).
    /// - Continuity: G1 in time, except G0 at corners.
    /// - Parametrization: as [`SplineKind::Centripetal`]; straight segments
    ///   are linear in time.
    /// - Reference: Yuksel, Schaefer & Keyser 2011 for the curve; the
    ///   no-overshoot rule of auto-clamped handles (Blender's default),
    ///   made independent of the axes.
    ShapePreserving,
    /// Chordal Catmull–Rom (α = 1): as [`SplineKind::Centripetal`] with knot
    /// spacing equal to the chord length.
    ///
    /// - Continuity: C1 in the chord parameter, G1 in time.
    /// - Reference: as for `Centripetal`.
    Chordal,
    /// Cardinal spline: Catmull–Rom tangents scaled by `1 − tension`.
    ///
    /// - Interpolation: through every key.
    /// - Tangents: `v_i = (1 − T)(p_{i+1} − p_{i−1}) / (t_{i+1} − t_{i−1})` per
    ///   second; `T = 0` is [`SplineKind::CatmullRom`], `T = 1` gives zero
    ///   tangents. `T` must be finite and in `[−1, 1]`.
    /// - Continuity: C1 in time.
    /// - Parametrization: knots at the key times.
    /// - Reference: Foley, van Dam, Feiner & Hughes, "Computer Graphics:
    ///   Principles and Practice", 2nd ed., ch. 11.
    Cardinal {
        /// Tension `T` in `[−1, 1]`: 0 is Catmull–Rom, 1 is zero tangents.
        tension: f64,
    },
    /// Kochanek–Bartels (TCB) spline: one tension, continuity and bias
    /// ([`Tcb`]) at every key.
    ///
    /// - Interpolation: through every key.
    /// - Continuity: C1 in time when every continuity parameter is 0, else C0
    ///   (in- and out-tangents differ on purpose).
    /// - Parametrization: knots at the key times.
    /// - Reference: Kochanek & Bartels, "Interpolating splines with local
    ///   tension, continuity, and bias control", SIGGRAPH 1984.
    Tcb(Tcb),
    /// [`SplineKind::Tcb`] with its own [`Tcb`] at each key (one per key,
    /// in the key order of [`Keys`]); named `tcb` too.
    TcbPerKey(Vec<Tcb>),
    /// Four-point interpolation: segment `i` is the middle piece of the
    /// cubic through the four keys `i−1 … i+2` at their times.
    ///
    /// - Interpolation: through every key.
    /// - Tangents: none; each segment is the Lagrange cubic (Newton divided
    ///   differences) of its four keys. The first and last segments use the
    ///   nearest four keys of their stretch; a stretch of three keys uses
    ///   the parabola through them.
    /// - Continuity: C0 (neighbouring cubics differ in slope at a knot).
    /// - Parametrization: the key times.
    /// - Reference: Burden & Faires, "Numerical Analysis", ch. 3
    ///   (Lagrange and Newton interpolating polynomials).
    FourPoint,
    /// Parabolic blending (Overhauser): on each segment, the linear-in-time
    /// blend of the parabola through keys `i−1, i, i+1` and the parabola
    /// through keys `i, i+1, i+2`.
    ///
    /// - Interpolation: through every key.
    /// - Tangents: implied; at key `i` the velocity is the derivative of the
    ///   parabola through its two neighbours (the Bessel three-point
    ///   derivative). The end segments are the single parabola through the
    ///   first (last) three keys.
    /// - Continuity: C1 in time.
    /// - Parametrization: the key times (parabolas and blend weight both in
    ///   seconds).
    /// - Reference: Overhauser, "Analytic definition of curves and surfaces
    ///   by parabolic blending", Ford Motor Co. report, 1968; Brewer &
    ///   Anderson, SIGGRAPH 1977; Rogers & Adams, "Mathematical Elements for
    ///   Computer Graphics", 2nd ed., ch. 5.
    BlendedParabolas,
    /// Interpolating piecewise cubic Bézier; inner control points from the
    /// neighbours with arm lengths proportional to the adjacent chords.
    ///
    /// - Interpolation: through every key (Bernstein form, `b₀ = p_i`,
    ///   `b₃ = p_{i+1}`).
    /// - Tangents: at key `i` along `p_{i+1} − p_{i−1}`, with
    ///   `b₁ = p_i + L_i/(3(L_{i−1} + L_i)) · (p_{i+1} − p_{i−1})` and
    ///   `b₂ = p_{i+1} − L_i/(3(L_i + L_{i+1})) · (p_{i+2} − p_i)`, `L` the chord
    ///   lengths (FMILL tangents with chord-length spacing). Mirrored
    ///   phantom keys at the ends, so the end arm lies on the end chord.
    /// - Continuity: G1 in time (collinear arms; the speed jumps where
    ///   chord and time spacing disagree).
    /// - Parametrization: Bernstein parameter linear in time per segment.
    /// - Reference: Farin, "Curves and Surfaces for CAGD", 5th ed., 2002,
    ///   C1 piecewise cubic interpolation (FMILL tangents).
    Bezier,
    /// Uniform cubic B-spline with the keys as control points
    /// (approximating).
    ///
    /// - Interpolation: only the first and last key of each stretch; the
    ///   curve stays in the convex hull of the keys.
    /// - Control points: the keys with a mirrored phantom at each end,
    ///   `[2p₀ − p₁, p₀, …, p_{n−1}, 2p_{n−1} − p_{n−2}]`, which makes the
    ///   curve start at `p₀` and end at `p_{n−1}` and keeps every point a
    ///   convex combination of real keys.
    /// - Time mapping: `n` keys give `n − 1` B-spline segments; segment `i`
    ///   (controls `p_{i−1} … p_{i+2}`) is mapped linearly onto
    ///   `[t_i, t_{i+1}]`, so the domain is exactly `[t₀, t_{n−1}]`.
    /// - Continuity: C2 in the uniform B-spline parameter; in time C2 for
    ///   evenly spaced keys, else G2 (direction and curvature continuous).
    /// - Reference: de Boor, "A Practical Guide to Splines", 1978; Rogers &
    ///   Adams, "Mathematical Elements for Computer Graphics", 2nd ed., ch. 5.
    BSpline,
    /// Natural cubic spline: the C2 interpolant with zero second derivative
    /// at both ends, solved by the Thomas algorithm.
    ///
    /// - Interpolation: through every key.
    /// - Tangents: from the second derivatives `M_i` (per second²) solving
    ///   `h_{i−1} M_{i−1} + 2(h_{i−1} + h_i) M_i + h_i M_{i+1}
    ///   = 6 (δ_i − δ_{i−1})`, `δ_i = (p_{i+1} − p_i)/h_i`, `M₀ = M_{n−1} = 0`.
    /// - Continuity: C2 in time.
    /// - Parametrization: the key times.
    /// - Reference: Burden & Faires, "Numerical Analysis", ch. 3 (natural
    ///   cubic spline); Conte & de Boor, "Elementary Numerical Analysis"
    ///   (tridiagonal solve).
    Natural,
}

/// The families' names, in the order the documentation lists them.
const NAMES: [&str; 13] = [
    "linear",
    "hermite",
    "catmull-rom",
    "centripetal",
    "shape-preserving",
    "chordal",
    "cardinal",
    "tcb",
    "four-point",
    "blended-parabolas",
    "bezier",
    "bspline",
    "natural",
];

impl SplineKind {
    /// Every family's [`SplineKind::name`], in the order the
    /// documentation lists them.
    pub fn names() -> &'static [&'static str] {
        &NAMES
    }

    /// The family's name (one of [`SplineKind::names`]), as the report
    /// gives it.
    pub fn name(&self) -> &'static str {
        match self {
            SplineKind::Linear => "linear",
            SplineKind::Hermite => "hermite",
            SplineKind::CatmullRom => "catmull-rom",
            SplineKind::Centripetal => "centripetal",
            SplineKind::ShapePreserving => "shape-preserving",
            SplineKind::Chordal => "chordal",
            SplineKind::Cardinal { .. } => "cardinal",
            SplineKind::Tcb(_) | SplineKind::TcbPerKey(_) => "tcb",
            SplineKind::FourPoint => "four-point",
            SplineKind::BlendedParabolas => "blended-parabolas",
            SplineKind::Bezier => "bezier",
            SplineKind::BSpline => "bspline",
            SplineKind::Natural => "natural",
        }
    }

    /// True when the path passes through every key (every family except
    /// [`SplineKind::BSpline`]).
    pub fn is_interpolating(&self) -> bool {
        !matches!(self, SplineKind::BSpline)
    }
}

/// Keys to fit: times in seconds, points, and optional per-second tangents.
#[derive(Debug, Clone, Copy)]
pub struct Keys<'a> {
    /// Key times in seconds, strictly increasing.
    pub times: &'a [f64],
    /// Key positions.
    pub points: &'a [DVec3],
    /// In- and out-tangents per second (glTF CUBICSPLINE), if the keys have
    /// them; one of each per key. Only [`SplineKind::Hermite`] uses them;
    /// every other family ignores them.
    pub tangents: Option<(&'a [DVec3], &'a [DVec3])>,
}

/// Why keys could not be fitted, or a [`CubicPath`] built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CurveError {
    /// No keys at all.
    #[error("no keys to fit")]
    Empty,
    /// Times and points (or tangents) differ in count.
    #[error("{times} times but {points} points or tangents")]
    Mismatch {
        /// Number of times.
        times: usize,
        /// Number of points or tangents.
        points: usize,
    },
    /// A path's knots are not one more than its segments, or it has no
    /// segment.
    #[error("a path needs one more knot than segments and at least one segment (got {knots} knots, {segments} segments)")]
    Shape {
        /// Knots given.
        knots: usize,
        /// Segments given.
        segments: usize,
    },
    /// A key time (knot) is NaN or infinite, or not greater than the one
    /// before.
    #[error("knot {index} ({value} s) is not finite or not greater than the previous knot")]
    Knot {
        /// Index of the offending knot.
        index: usize,
        /// Its value in seconds.
        value: f64,
    },
    /// A key value or tangent is NaN or infinite.
    #[error("key {0} is not finite")]
    NonFinite(usize),
    /// A tension, continuity or bias is NaN, infinite or outside `[−1, 1]`.
    #[error("{name} must be a finite number in [-1, 1], got {value}")]
    Parameter {
        /// `"tension"`, `"continuity"` or `"bias"`.
        name: &'static str,
        /// The value given.
        value: f64,
    },
    /// Per-key TCB parameters were given, but not one per key.
    #[error("{params} per-key TCB parameters for {keys} keys")]
    PerKeyCount {
        /// Number of keys.
        keys: usize,
        /// Number of per-key parameter sets.
        params: usize,
    },
    /// The fitted path has a NaN or infinite coefficient (keys so far apart
    /// or so close in time that the arithmetic overflows).
    #[error("segment {0} overflowed while fitting (keys too large or too close in time)")]
    Overflow(usize),
}

/// Splits key indices `0..n` into maximal moving stretches: ranges of keys
/// with no two consecutive equal points. A hold (`p_i == p_{i+1}`) ends one
/// stretch at `i` and starts the next at `i + 1`.
fn stretches(points: &[DVec3]) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut start = 0;
    for i in 0..points.len().saturating_sub(1) {
        if is_hold(points[i], points[i + 1]) {
            out.push(start..i + 1);
            start = i + 1;
        }
    }
    out.push(start..points.len());
    out
}

/// True when two consecutive keys are a hold: equal, or so close that their
/// distance underflows to zero (the families would divide by it).
fn is_hold(a: DVec3, b: DVec3) -> bool {
    a == b || (b - a).length() == 0.0
}

impl CubicPath {
    /// Checks the keys and fits a path of the given family through them (for
    /// [`SplineKind::BSpline`], near them). See the module docs for the
    /// conventions shared by every family and [`SplineKind`] for each family's
    /// formula.
    ///
    /// Errors: [`CurveError::Empty`] for no keys, [`CurveError::Mismatch`] when
    /// points or tangents are not one per time, [`CurveError::Knot`] when times are
    /// not finite and strictly increasing, [`CurveError::NonFinite`] for a NaN or
    /// infinite point or tangent, [`CurveError::Parameter`] /
    /// [`CurveError::PerKeyCount`] for bad cardinal/TCB parameters, and
    /// [`CurveError::Overflow`] if the arithmetic overflows.
    ///
    /// ```
    /// use gltf_pace::curve::{CubicPath, Curve, Keys, SplineKind};
    /// use glam::DVec3;
    ///
    /// let times = [0.0, 1.0, 1.5, 3.0];
    /// let points = [DVec3::ZERO, DVec3::X, DVec3::new(1.0, 1.0, 0.0), DVec3::Y];
    /// let keys = Keys { times: &times, points: &points, tangents: None };
    /// let kind = SplineKind::Centripetal;
    /// let path = CubicPath::fit(&keys, &kind).unwrap();
    /// assert_eq!(path.domain(), (0.0, 3.0));
    /// assert!((path.position(1.5) - points[2]).length() < 1e-12);
    /// ```
    pub fn fit(keys: &Keys<'_>, kind: &SplineKind) -> Result<CubicPath, CurveError> {
        fit(keys, kind)
    }

    /// [`CubicPath::fit`] for a closed loop, whose last key is its first:
    /// each end gets its tangent from the keys on both sides of the seam,
    /// so the path is as smooth across it as between any two keys. The
    /// keys are wrapped (three past each end, at the loop's own
    /// intervals), fitted, and the wrapped segments dropped: exact for the
    /// families whose tangents come from neighbouring keys, and within a
    /// few percent of the periodic spline for [`SplineKind::Natural`].
    /// [`SplineKind::Linear`], given tangents and fewer than four keys are
    /// fitted as [`CubicPath::fit`] does.
    ///
    /// ```
    /// use gltf_pace::curve::{CubicPath, Curve, Keys, SplineKind};
    /// use glam::DVec3;
    ///
    /// let times: Vec<f64> = (0..9).map(f64::from).collect();
    /// let points: Vec<DVec3> = (0..9)
    ///     .map(|i| {
    ///         let a = std::f64::consts::TAU * f64::from(i) / 8.0;
    ///         DVec3::new(a.cos(), 0.0, a.sin())
    ///     })
    ///     .collect();
    /// let keys = Keys { times: &times, points: &points, tangents: None };
    /// let path = CubicPath::fit_loop(&keys, &SplineKind::Centripetal).unwrap();
    /// let (start, end) = (path.velocity(0.0), path.velocity(8.0));
    /// assert!(start.angle_between(end) < 1e-9);
    /// ```
    pub fn fit_loop(keys: &Keys<'_>, kind: &SplineKind) -> Result<CubicPath, CurveError> {
        fit_loop(keys, kind)
    }
}

/// Keys wrapped past each end of a closed loop by [`CubicPath::fit_loop`]:
/// three, the widest reach of a family's tangent rule (four-point uses two
/// neighbours; the rest but natural use one).
const LOOP_WRAP: usize = 3;

/// [`CubicPath::fit_loop`].
fn fit_loop(keys: &Keys<'_>, kind: &SplineKind) -> Result<CubicPath, CurveError> {
    let open = fit(keys, kind)?;
    let n = keys.times.len();
    let given = matches!(kind, SplineKind::Hermite) && keys.tangents.is_some();
    if n < 4 || given || matches!(kind, SplineKind::Linear) {
        return Ok(open);
    }
    let w = LOOP_WRAP.min(n - 2);
    let (t0, t1) = (keys.times[0], keys.times[n - 1]);
    let before = (1..=w).rev().map(|j| n - 1 - j);
    let after = 1..=w;
    let times: Vec<f64> = before
        .clone()
        .map(|i| t0 - (t1 - keys.times[i]))
        .chain(keys.times.iter().copied())
        .chain(after.clone().map(|i| t1 + (keys.times[i] - t0)))
        .collect();
    let points: Vec<DVec3> = before
        .clone()
        .chain(0..n)
        .chain(after.clone())
        .map(|i| keys.points[i])
        .collect();
    let wrapped_kind = match kind {
        SplineKind::TcbPerKey(v) => {
            SplineKind::TcbPerKey(before.chain(0..n).chain(after).map(|i| v[i]).collect())
        }
        k => k.clone(),
    };
    let wrapped = Keys {
        times: &times,
        points: &points,
        tangents: None,
    };
    let path = fit(&wrapped, &wrapped_kind)?;
    CubicPath::new(keys.times.to_vec(), path.segments()[w..w + n - 1].to_vec())
}

/// The in- and out-tangents given with a Hermite family's keys.
type Given<'k> = (&'k [DVec3], &'k [DVec3]);

/// The checks of [`CubicPath::fit`] on `keys` for `kind`, and the given
/// tangents the Hermite family plays.
fn checked<'k>(keys: &Keys<'k>, kind: &SplineKind) -> Result<Option<Given<'k>>, CurveError> {
    let n = keys.times.len();
    if n == 0 {
        return Err(CurveError::Empty);
    }
    if keys.points.len() != n {
        return Err(CurveError::Mismatch {
            times: n,
            points: keys.points.len(),
        });
    }
    for (i, &t) in keys.times.iter().enumerate() {
        if !t.is_finite() || (i > 0 && t <= keys.times[i - 1]) {
            return Err(CurveError::Knot { index: i, value: t });
        }
    }
    if let Some(i) = keys.points.iter().position(|p| !p.is_finite()) {
        return Err(CurveError::NonFinite(i));
    }
    let given = match (kind, keys.tangents) {
        (SplineKind::Hermite, Some((ins, outs))) => {
            for len in [ins.len(), outs.len()] {
                if len != n {
                    return Err(CurveError::Mismatch {
                        times: n,
                        points: len,
                    });
                }
            }
            let bad = (0..n).find(|&i| !ins[i].is_finite() || !outs[i].is_finite());
            if let Some(i) = bad {
                return Err(CurveError::NonFinite(i));
            }
            Some((ins, outs))
        }
        _ => None,
    };
    match kind {
        SplineKind::Cardinal { tension } => {
            check_fit_param("tension", *tension)?;
        }
        SplineKind::Tcb(t) => kochanek_bartels::check(std::slice::from_ref(t), false, n)?,
        SplineKind::TcbPerKey(v) => kochanek_bartels::check(v, true, n)?,
        _ => {}
    }
    Ok(given)
}

/// The segments of `kind` through `keys`, each moving stretch between
/// holds fitted on its own.
fn stretch_segments(keys: &Keys<'_>, kind: &SplineKind) -> Vec<CubicSegment> {
    let mut segments = Vec::with_capacity(keys.times.len() - 1);
    for range in stretches(keys.points) {
        if range.start > 0 {
            // the hold that ended the previous stretch
            let p = keys.points[range.start - 1];
            segments.push(CubicSegment::line(p, keys.points[range.start]));
        }
        let times = &keys.times[range.clone()];
        let points = &keys.points[range.clone()];
        if points.len() >= 2 {
            segments.extend(fit_stretch(times, points, range.start, kind));
        }
    }
    segments
}

/// [`CubicPath::fit`].
fn fit(keys: &Keys<'_>, kind: &SplineKind) -> Result<CubicPath, CurveError> {
    let given = checked(keys, kind)?;
    if keys.times.len() == 1 {
        return Ok(CubicPath::point(keys.points[0], keys.times[0]));
    }
    let segments = match given {
        Some((ins, outs)) => still_holds(
            keys.points,
            hermite::given(keys.times, keys.points, ins, outs),
        ),
        None => stretch_segments(keys, kind),
    };
    if let Some(i) = segments
        .iter()
        .position(|s| s.coeffs.iter().any(|c| !c.is_finite()))
    {
        return Err(CurveError::Overflow(i));
    }
    CubicPath::new(keys.times.to_vec(), segments)
}

/// A given-tangent segment between two equal keys whose Bézier control
/// polygon is shorter than this fraction of the keys' polyline stands
/// still (dimensionless): its excursion, at most half the polygon, stays
/// within half the keys_off target (1e-4 of the length), below what that
/// measure sees, while keying it at constant speed would take an interval
/// of a hair.
const HOLD_WIGGLE_REL: f64 = 1e-4;

/// `segments` with each one between two equal `points` that barely leaves
/// their point ([`HOLD_WIGGLE_REL`]) made a hold: the keys say the object
/// stands still, and only tangents that are not zero there (an unclamped
/// spline's overshoot) move it.
fn still_holds(points: &[DVec3], mut segments: Vec<CubicSegment>) -> Vec<CubicSegment> {
    let polyline: f64 = points.windows(2).map(|w| (w[1] - w[0]).length()).sum();
    let limit = HOLD_WIGGLE_REL * polyline;
    for (i, seg) in segments.iter_mut().enumerate() {
        if points[i] != points[i + 1] {
            continue;
        }
        // derivatives in u at both ends; the polygon's legs are a third of
        // the first, of their sum and of the second
        let [_, c1, c2, c3] = seg.coeffs;
        let d1 = c1 + 2.0 * c2 + 3.0 * c3;
        let polygon = (c1.length() + (c1 + d1).length() + d1.length()) / 3.0;
        if polygon <= limit {
            *seg = CubicSegment::constant(points[i]);
        }
    }
    segments
}

/// Checks a tension, continuity or bias: finite and in `[−1, 1]`.
fn check_fit_param(name: &'static str, value: f64) -> Result<(), CurveError> {
    if value.is_finite() && (-1.0..=1.0).contains(&value) {
        Ok(())
    } else {
        Err(CurveError::Parameter { name, value })
    }
}

/// Fits one moving stretch (at least two keys, no holds) whose first key has
/// index `first` in the whole track. Returns `points.len() − 1` segments.
fn fit_stretch(
    times: &[f64],
    points: &[DVec3],
    first: usize,
    kind: &SplineKind,
) -> Vec<CubicSegment> {
    if points.len() == 2 {
        return vec![CubicSegment::line(points[0], points[1])];
    }
    match kind {
        SplineKind::Linear => linear::segments(points),
        SplineKind::Hermite | SplineKind::CatmullRom => catmull_rom::uniform(times, points),
        SplineKind::Centripetal => catmull_rom::barry_goldman(points, 0.5),
        SplineKind::ShapePreserving => shape_preserving::segments(points),
        SplineKind::Chordal => catmull_rom::barry_goldman(points, 1.0),
        SplineKind::Cardinal { tension } => cardinal::segments(times, points, *tension),
        SplineKind::Tcb(t) => {
            kochanek_bartels::segments(times, points, std::slice::from_ref(t), first)
        }
        SplineKind::TcbPerKey(v) => kochanek_bartels::segments(times, points, v, first),
        SplineKind::FourPoint => four_point::segments(times, points),
        SplineKind::BlendedParabolas => blended_parabolas::segments(times, points),
        SplineKind::Bezier => bezier::segments(points),
        SplineKind::BSpline => bspline::segments(points),
        SplineKind::Natural => natural::segments(times, points),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_hold_that_barely_moves_stands_still_and_a_real_loop_stays() {
        let (a, b, c) = (DVec3::ZERO, DVec3::X * 10.0, DVec3::new(10.0, 10.0, 0.0));
        let fitted = |dt: f64| {
            let times = [0.0, 2.0, 2.0 + dt, 4.0];
            let m = [
                DVec3::X * 5.0,
                DVec3::new(2.5, 2.5, 0.0),
                DVec3::new(2.5, 2.5, 0.0),
                DVec3::Y * 5.0,
            ];
            let keys = Keys {
                times: &times,
                points: &[a, b, b, c],
                tangents: Some((&m, &m)),
            };
            CubicPath::fit(&keys, &SplineKind::Hermite).unwrap()
        };
        // a polygon of 4/3 · |m| · dt against 1e-4 of the 20-unit polyline
        let still = fitted(3e-4);
        assert_eq!(still.segments()[1], CubicSegment::constant(b));
        let looping = fitted(0.2);
        // (furthest out at a fifth of the interval: 0.096 · |m| · dt)
        assert!(looping.position(2.042).distance(b) > 0.05);
        assert_eq!(looping.segments()[0], still.segments()[0]);
    }

    #[test]
    fn stretches_split_at_holds() {
        let a = DVec3::X;
        let b = DVec3::Y;
        assert_eq!(stretches(&[a, b, b, a]), vec![0..2, 2..4]);
        assert_eq!(stretches(&[a, a, a]), vec![0..1, 1..2, 2..3]);
        assert_eq!(stretches(&[a, b]), vec![0..2]);
    }

    #[test]
    fn bad_input_gives_typed_errors() {
        let p = [DVec3::ZERO, DVec3::X];
        let keys = |times: &'static [f64]| Keys {
            times,
            points: &p,
            tangents: None,
        };
        let k = SplineKind::Natural;
        assert_eq!(fit(&keys(&[]), &k), Err(CurveError::Empty));
        assert!(matches!(
            fit(&keys(&[0.0]), &k),
            Err(CurveError::Mismatch { .. })
        ));
        assert!(matches!(
            fit(&keys(&[1.0, 1.0]), &k),
            Err(CurveError::Knot { index: 1, .. })
        ));
        assert!(matches!(
            fit(&keys(&[0.0, f64::NAN]), &k),
            Err(CurveError::Knot { index: 1, .. })
        ));
        let bad = [DVec3::ZERO, DVec3::new(f64::NAN, 0.0, 0.0)];
        let keys_nan = Keys {
            times: &[0.0, 1.0],
            points: &bad,
            tangents: None,
        };
        assert_eq!(fit(&keys_nan, &k), Err(CurveError::NonFinite(1)));
        let t = [DVec3::ZERO];
        let keys_t = Keys {
            times: &[0.0, 1.0],
            points: &p,
            tangents: Some((&t, &t)),
        };
        assert!(matches!(
            fit(&keys_t, &SplineKind::Hermite),
            Err(CurveError::Mismatch { .. })
        ));
        assert!(matches!(
            fit(&keys(&[0.0, 1.0]), &SplineKind::Cardinal { tension: 2.0 }),
            Err(CurveError::Parameter { .. })
        ));
        let huge = [DVec3::splat(-1e308), DVec3::splat(1e308)];
        let keys_huge = Keys {
            times: &[0.0, 1e-300],
            points: &huge,
            tangents: None,
        };
        assert!(matches!(
            fit(&keys_huge, &SplineKind::CatmullRom),
            Err(CurveError::Overflow(0))
        ));
    }
}
