//! The quality targets emission aims at, every tolerance derived from
//! them, and the constants more than one stage shares.
//!
//! The four targets are also the report's (`reparam::report` names a
//! channel that misses one), which reads them from here. Tolerances that only bound a numerical solve (a chord
//! solve, the closing of a march) live with their solver; how each value
//! was chosen is recorded in docs/tuning.md.

// --- the targets ---

/// Played speed_dev while moving that LINEAR output aims to stay within
/// under constant speed (dimensionless).
pub(crate) const LINEAR_SPEED_TARGET: f64 = 1e-4;

/// Played speed_dev while moving that CUBICSPLINE output aims to stay
/// within under constant speed (dimensionless; emission aims at
/// [`CUBIC_SPEED_TOL`], inside it).
pub(crate) const CUBIC_SPEED_TARGET: f64 = 3e-4;

/// Largest distance of an input key from the played path (keys_off, as a
/// fraction of the path length).
pub(crate) const KEYS_OFF_TARGET: f64 = 1e-4;

/// Largest distance of the played motion from the eased distance
/// (ease_err, as a fraction of the path length).
pub(crate) const EASE_ERR_TARGET: f64 = 1e-3;

// --- derived from them ---

/// Largest stray of the eased distance from its interpolation between two
/// keys before the interval is split (fraction of the path length): a 16th
/// of the ease_err target, room for LINEAR joining two intervals (4×).
pub(super) const EASE_REFINE_TOL: f64 = EASE_ERR_TARGET / 16.0;

/// An input key the LINEAR polyline misses by more than this becomes a
/// fixed key (fraction of the path length): half the keys_off target.
pub(super) const KNOT_OFF_REL: f64 = KEYS_OFF_TARGET / 2.0;

/// A round of fixing knots may leave no interval's speed error above this
/// and above what it was before (dimensionless): the LINEAR speed target.
pub(super) const KNOT_SPEED_GUARD: f64 = LINEAR_SPEED_TARGET;

/// A knot is tried only where the nearest rounding of the shortest interval
/// next to it may cost at most this speed (dimensionless): 4× the LINEAR
/// speed target, as chain rounding leaves a fraction of nearest rounding's.
pub(super) const KNOT_CANDIDATE_GUARD: f64 = 4.0 * LINEAR_SPEED_TARGET;

/// [`KNOT_SPEED_GUARD`] under an ease other than constant speed
/// (dimensionless): the distance is the target there, so the ease_err
/// target.
pub(super) const KNOT_EASED_SPEED_GUARD: f64 = EASE_ERR_TARGET;

/// The f32 rounding of the two chords of a loop's apex may cost at most
/// this speed (dimensionless): the LINEAR speed target.
pub(super) const LOOP_SPEED_GUARD: f64 = LINEAR_SPEED_TARGET;

/// CUBICSPLINE refinement splits an interval whose played speed strays by
/// more than this fraction of the mean speed (dimensionless): a third of
/// the CUBICSPLINE target (the literal: `3e-4 / 3.0` is one ulp below).
pub(super) const CUBIC_SPEED_TOL: f64 = 1e-4;

// --- shared by more than one stage ---

/// The ratio `ρ` (polyline over eased distance) of the first march, and of
/// a stretch whose own starting ratio is not usable (dimensionless: chords
/// a hair shorter than the eased distance).
pub(super) const RHO_START: f64 = 1.0 - 1e-6;

/// Grid keys closer than this many grid steps to a fixed key are left out
/// by the first march (dimensionless; half a frame, the shortest interval
/// the grid itself leaves at the end, and so the knot guard's).
pub(super) const FIXED_GAP_STEPS: f64 = 0.5;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derived_tolerances_are_the_literals_they_replace() {
        assert_eq!(EASE_REFINE_TOL.to_bits(), 6.25e-5f64.to_bits());
        assert_eq!(KNOT_OFF_REL.to_bits(), 5e-5f64.to_bits());
        assert_eq!(KNOT_CANDIDATE_GUARD.to_bits(), 4e-4f64.to_bits());
        // one ulp apart: why CUBIC_SPEED_TOL keeps its literal
        let third = CUBIC_SPEED_TARGET / 3.0;
        assert_ne!(third.to_bits(), CUBIC_SPEED_TOL.to_bits());
        assert_eq!(third.to_bits() + 1, CUBIC_SPEED_TOL.to_bits());
    }
}
