//! Constants more than one emission stage shares (the tolerances derived
//! from the quality targets are [`Targets`](crate::Targets)' own).

/// The ratio `ρ` (polyline over eased distance) of the first march, and of
/// a stretch whose own starting ratio is not usable (dimensionless: chords
/// a hair shorter than the eased distance).
pub(super) const RHO_START: f64 = 1.0 - 1e-6;

/// Grid keys closer than this many grid steps to a fixed key are left out
/// by the first march (dimensionless; half a frame, the shortest interval
/// the grid itself leaves at the end, and so the knot guard's).
pub(super) const FIXED_GAP_STEPS: f64 = 0.5;
