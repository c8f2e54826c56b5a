//! Options of the arc-length map: which quadrature or table, which inverse,
//! and how accurate, each a validated type with a named default.
//!
//! The CLI names are those of the command line (`--arc-length METHOD`,
//! `--inverse METHOD`); every enum parses its CLI name with [`FromStr`] and
//! prints it with [`fmt::Display`].

use std::fmt;
use std::str::FromStr;

/// Why an arc-length option could not be built or parsed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ArcLengthError {
    /// An accuracy was NaN, infinite, or outside [`Accuracy::MIN`]..=[`Accuracy::MAX`].
    #[error("accuracy {0} must be a number in [1e-14, 0.5] (relative to the segment length, dimensionless)")]
    Accuracy(f64),
    /// An accuracy string was not a number.
    #[error("accuracy `{0}` is not a number")]
    AccuracySyntax(String),
    /// A Gauss–Legendre point count outside 2..=64.
    #[error("{0} Gauss–Legendre points requested; 2 to 64 are supported")]
    GaussPoints(usize),
    /// A table step count outside 1..=4096 per segment.
    #[error("{0} table steps per segment requested; 1 to 4096 are supported")]
    TableSteps(usize),
    /// `--arc-length` got a name that is not one of [`Method::ALL`].
    #[error("unknown arc-length method `{0}` (expected gauss, adaptive-gauss, simpson, adaptive-simpson, trapezoid, table or adaptive-table)")]
    UnknownMethod(String),
    /// A path segment has a NaN or infinite coefficient
    /// ([`crate::arclen::ArcLengthMap::try_new`]).
    #[error("segment {0} has a coefficient that is NaN or infinite")]
    NonFiniteSegment(usize),
    /// `--inverse` got a name other than `newton` or `table`.
    #[error("unknown inverse method `{0}` (expected newton or table)")]
    UnknownInverse(String),
}

/// How segment lengths (and s(u) inside a segment) are computed.
///
/// The quadratures integrate the analytic speed |P′(u)| (Parent, "Computer
/// Animation", 3rd ed., §3.2; Burden & Faires, "Numerical Analysis",
/// ch. 4); the tables sum chord lengths (Parent, Table 3.1, "forward
/// differencing"). Every method starts from [`ArcLengthOptions::table_steps`] equal parameter
/// steps per segment, plus a step boundary at each interior cusp (P′ = 0),
/// except `AdaptiveGauss` on a segment without a cusp, which starts from
/// the whole segment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Method {
    /// Composite Gauss–Legendre with uniform panels, doubled until two
    /// successive sums differ by less than the tolerance.
    Gauss,
    /// Gauss–Legendre with local halving: a panel is halved until its two
    /// halves agree with the whole to the panel's share of the tolerance.
    /// The first panel is the whole segment (the table steps where the
    /// segment has an interior cusp), so a smooth segment costs three rules.
    #[default]
    AdaptiveGauss,
    /// Composite Simpson, panels doubled until two sums agree.
    Simpson,
    /// Adaptive Simpson (Lyness 1969): local halving as for `AdaptiveGauss`.
    AdaptiveSimpson,
    /// Composite trapezoid, panels doubled until two sums agree.
    Trapezoid,
    /// Fixed forward-differencing table: chords at [`ArcLengthOptions::table_steps`] equal
    /// parameter steps, linear interpolation between entries.
    Table,
    /// Adaptive forward differencing: a step is split while
    /// |chord(a,b) − (chord(a,m) + chord(m,b))| exceeds its share of the tolerance.
    AdaptiveTable,
}

impl Method {
    /// Every method, in the order of the CLI help.
    pub const ALL: [Method; 7] = [
        Method::Gauss,
        Method::AdaptiveGauss,
        Method::Simpson,
        Method::AdaptiveSimpson,
        Method::Trapezoid,
        Method::Table,
        Method::AdaptiveTable,
    ];

    /// The CLI name (`--arc-length NAME`).
    pub fn name(self) -> &'static str {
        match self {
            Method::Gauss => "gauss",
            Method::AdaptiveGauss => "adaptive-gauss",
            Method::Simpson => "simpson",
            Method::AdaptiveSimpson => "adaptive-simpson",
            Method::Trapezoid => "trapezoid",
            Method::Table => "table",
            Method::AdaptiveTable => "adaptive-table",
        }
    }

    /// True for the two chord tables (their s(u) is piecewise linear).
    pub fn is_table(self) -> bool {
        matches!(self, Method::Table | Method::AdaptiveTable)
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Method {
    type Err = ArcLengthError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Method::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| ArcLengthError::UnknownMethod(s.to_string()))
    }
}

/// How u(s) is found inside a segment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum InverseMethod {
    /// Newton–Raphson on s − LENGTH(0, u) with |P′(u)| as derivative (in
    /// Halley's form, which also uses d|P′|/du), started from the cubic
    /// Hermite interpolant of u(s) between the table entries
    /// s_i ≤ s ≤ s_{i+1} that bracket it, and falling back to bisection
    /// when a step leaves the bracket or |P′| is near zero.
    #[default]
    Newton,
    /// Binary search in the table, then linear interpolation between entries.
    Table,
}

impl InverseMethod {
    /// Both inverse methods.
    pub const ALL: [InverseMethod; 2] = [InverseMethod::Newton, InverseMethod::Table];

    /// The CLI name (`--inverse NAME`).
    pub fn name(self) -> &'static str {
        match self {
            InverseMethod::Newton => "newton",
            InverseMethod::Table => "table",
        }
    }
}

impl fmt::Display for InverseMethod {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for InverseMethod {
    type Err = ArcLengthError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        InverseMethod::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| ArcLengthError::UnknownInverse(s.to_string()))
    }
}

/// Requested accuracy of each segment's length, **relative** to that
/// segment's length (dimensionless).
///
/// The absolute target of a segment is `accuracy × L̂`, where L̂ is the
/// length of its chord polygon over [`ArcLengthOptions::table_steps`] steps (over four equal
/// steps where `adaptive-gauss` measures a cusp-free segment whole); a
/// chord polygon is never longer than the curve, so the target never exceeds
/// `accuracy × length`. Summed over segments the whole path meets the same
/// relative accuracy. Valid range [`Accuracy::MIN`]..=[`Accuracy::MAX`].
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
pub struct Accuracy(f64);

/// The default accuracy: 1e-9 relative to each segment's length.
pub const DEFAULT_ACCURACY: Accuracy = Accuracy(1e-9);

impl Accuracy {
    /// Tightest accuracy accepted (1e-14 relative: about 45 ulp of f64).
    pub const MIN: f64 = 1e-14;
    /// Loosest accuracy accepted (0.5 relative).
    pub const MAX: f64 = 0.5;

    /// A relative accuracy; errors unless finite and in [`Self::MIN`]..=[`Self::MAX`].
    pub fn new(relative: f64) -> Result<Self, ArcLengthError> {
        if relative.is_finite() && (Self::MIN..=Self::MAX).contains(&relative) {
            Ok(Accuracy(relative))
        } else {
            Err(ArcLengthError::Accuracy(relative))
        }
    }

    /// The relative tolerance (dimensionless).
    pub fn get(self) -> f64 {
        self.0
    }
}

impl Default for Accuracy {
    fn default() -> Self {
        DEFAULT_ACCURACY
    }
}

impl FromStr for Accuracy {
    type Err = ArcLengthError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let v: f64 = s
            .trim()
            .parse()
            .map_err(|_| ArcLengthError::AccuracySyntax(s.to_string()))?;
        Accuracy::new(v)
    }
}

/// Gauss–Legendre points per panel accepted: 2..=64. Nodes and weights
/// come from Newton's method on the Legendre polynomial, computed once per
/// count and cached; 5, 8, 16 and 24 are the counts the tests exercise.
pub(crate) const GAUSS_POINTS: std::ops::RangeInclusive<usize> = 2..=64;

/// Table steps per segment accepted: 1..=4096.
pub(crate) const TABLE_STEPS: std::ops::RangeInclusive<usize> = 1..=4096;

/// Everything [`crate::arclen::ArcLengthMap::new`] needs to know.
///
/// `Default` is the CLI default: adaptive Gauss (8 points) + Newton +
/// [`DEFAULT_ACCURACY`], 10 table steps, closed forms on. Built from it
/// with the `with_` methods (a field may be added, so there is no struct
/// literal).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct ArcLengthOptions {
    /// Quadrature or table for lengths.
    pub method: Method,
    /// Inverse u(s) inside a segment.
    pub inverse: InverseMethod,
    /// Relative accuracy per segment.
    pub accuracy: Accuracy,
    /// Points per Gauss–Legendre panel (Gauss methods only), 2 to 64
    /// (default 8).
    pub gauss_points: usize,
    /// Equal parameter steps per segment of the map's table, 1 to 4096
    /// (default 10, the size of Unreal Engine's spline reparametrisation
    /// table). The fixed table uses exactly these; every other method but
    /// `adaptive-gauss` on a cusp-free segment starts from them, and they
    /// set the chord polygon that scales the tolerance ([`Accuracy`]).
    pub table_steps: usize,
    /// Use exact closed forms for straight and quadratic segments (on by
    /// default; off only to compare methods on curves with known lengths).
    pub closed_forms: bool,
}

impl Default for ArcLengthOptions {
    fn default() -> Self {
        ArcLengthOptions {
            method: Method::default(),
            inverse: InverseMethod::default(),
            accuracy: DEFAULT_ACCURACY,
            gauss_points: 8,
            table_steps: 10,
            closed_forms: true,
        }
    }
}

impl ArcLengthOptions {
    /// These options with lengths measured by `method`.
    pub fn with_method(self, method: Method) -> Self {
        ArcLengthOptions { method, ..self }
    }

    /// These options with u(s) inside a segment found by `inverse`.
    pub fn with_inverse(self, inverse: InverseMethod) -> Self {
        ArcLengthOptions { inverse, ..self }
    }

    /// These options with each segment measured to `accuracy` (relative).
    pub fn with_accuracy(self, accuracy: Accuracy) -> Self {
        ArcLengthOptions { accuracy, ..self }
    }

    /// These options with `gauss_points` points per Gauss–Legendre panel
    /// (2 to 64; checked by
    /// [`crate::arclen::ArcLengthMap::try_new`]).
    pub fn with_gauss_points(self, gauss_points: usize) -> Self {
        ArcLengthOptions {
            gauss_points,
            ..self
        }
    }

    /// These options with `table_steps` equal steps per segment (1 to
    /// 4096; checked by
    /// [`crate::arclen::ArcLengthMap::try_new`]).
    pub fn with_table_steps(self, table_steps: usize) -> Self {
        ArcLengthOptions {
            table_steps,
            ..self
        }
    }

    /// These options with the exact closed forms for straight and
    /// quadratic segments on or off.
    pub fn with_closed_forms(self, closed_forms: bool) -> Self {
        ArcLengthOptions {
            closed_forms,
            ..self
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_unknown_names_fail() {
        for m in Method::ALL {
            assert_eq!(m.name().parse::<Method>(), Ok(m));
            assert_eq!(m.to_string(), m.name());
        }
        for m in InverseMethod::ALL {
            assert_eq!(m.name().parse::<InverseMethod>(), Ok(m));
        }
        assert!(matches!(
            "gauss-kronrod".parse::<Method>(),
            Err(ArcLengthError::UnknownMethod(_))
        ));
        assert!(matches!(
            "secant".parse::<InverseMethod>(),
            Err(ArcLengthError::UnknownInverse(_))
        ));
    }

    #[test]
    fn validated_values_reject_bad_input() {
        assert!(Accuracy::new(f64::NAN).is_err());
        assert!(Accuracy::new(0.0).is_err());
        assert!(Accuracy::new(1.0).is_err());
        assert_eq!("1e-6".parse::<Accuracy>().map(Accuracy::get), Ok(1e-6));
        assert!(matches!(
            "fine".parse::<Accuracy>(),
            Err(ArcLengthError::AccuracySyntax(_))
        ));
        let d = ArcLengthOptions::default();
        assert_eq!(
            (d.method, d.inverse, d.accuracy),
            (
                Method::AdaptiveGauss,
                InverseMethod::Newton,
                DEFAULT_ACCURACY
            )
        );
    }
}
