//! Paths through keyframes: every spline family behind one [`Curve`] trait,
//! each compiled to a [`CubicPath`] (piecewise cubic, knots in seconds).
//!
//! The one public entry point is [`fit`]: key times, key points and
//! (optionally) per-second tangents in, a [`CubicPath`] out. This module
//! never sees glTF types.

mod cubic;

pub use cubic::{CubicPath, CubicSegment, Curve, PathError};

use glam::DVec3;

/// Which spline family to fit through (or, for `BSpline`, near) the keys.
#[derive(Debug, Clone, PartialEq)]
pub enum SplineKind {
    /// The polyline a player plays for LINEAR keys.
    Linear,
    /// Cubic Hermite with the keys' own tangents (glTF CUBICSPLINE).
    Hermite,
}

/// Keys to fit: times in seconds, points, and optional per-second tangents.
#[derive(Debug, Clone, Copy)]
pub struct Keys<'a> {
    /// Key times in seconds, strictly increasing.
    pub times: &'a [f64],
    /// Key positions.
    pub points: &'a [DVec3],
    /// In- and out-tangents per second (glTF CUBICSPLINE), if the keys have them.
    pub tangents: Option<(&'a [DVec3], &'a [DVec3])>,
}

/// Why keys could not be fitted.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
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
    /// A time or a point is NaN or infinite, or times do not increase.
    #[error(transparent)]
    Path(#[from] PathError),
    /// A key value is NaN or infinite.
    #[error("key {0} is not finite")]
    NonFinite(usize),
    /// The family needs tangents the keys do not have.
    #[error("{0} needs tangents, and the keys have none")]
    NeedsTangents(&'static str),
}

/// Fits a path of the given family through the keys.
pub fn fit(keys: &Keys<'_>, kind: &SplineKind) -> Result<CubicPath, FitError> {
    let n = keys.times.len();
    if n == 0 {
        return Err(FitError::Empty);
    }
    if keys.points.len() != n {
        return Err(FitError::Mismatch {
            times: n,
            points: keys.points.len(),
        });
    }
    if let Some(i) = keys.points.iter().position(|p| !p.is_finite()) {
        return Err(FitError::NonFinite(i));
    }
    if n == 1 {
        return Ok(CubicPath::point(keys.points[0], keys.times[0]));
    }
    let segments: Vec<CubicSegment> = match kind {
        SplineKind::Linear => keys
            .points
            .windows(2)
            .map(|w| CubicSegment::line(w[0], w[1]))
            .collect(),
        SplineKind::Hermite => {
            let (ins, outs) = keys.tangents.ok_or(FitError::NeedsTangents("hermite"))?;
            (0..n - 1)
                .map(|i| {
                    let h = keys.times[i + 1] - keys.times[i];
                    CubicSegment::hermite(
                        keys.points[i],
                        outs[i] * h,
                        keys.points[i + 1],
                        ins[i + 1] * h,
                    )
                })
                .collect()
        }
    };
    Ok(CubicPath::new(keys.times.to_vec(), segments)?)
}
