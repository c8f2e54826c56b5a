//! The quality a re-timed channel is held to ([`Targets`]): the measures'
//! targets, the rule for changing a channel at all, and the floors below
//! which motion is noise. Every tolerance a stage works to is derived
//! from them here, so a caller who asks for more (or less) gets it all
//! the way down; how each default was chosen is in docs/tuning.md.

/// The targets of [`Options::targets`](crate::Options::targets); the
/// defaults are the command line's. Dimensionless unless said.
///
/// ```
/// use gltf_pace::Targets;
///
/// let mut strict = Targets::default();
/// strict.linear_speed = 1e-5; // LINEAR output even to 1e-5 while moving
/// assert!(strict.linear_speed < Targets::default().linear_speed);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct Targets {
    /// Played speed_dev while moving of LINEAR output under constant speed
    /// (1e-4: a hundredth of a percent, below what a viewer sees).
    pub linear_speed: f64,
    /// The same for CUBICSPLINE output (3e-4: a Hermite per interval
    /// follows the curve to about that at 30 keys/s).
    pub cubic_speed: f64,
    /// keys_off: the farthest input key from the played path, a fraction
    /// of the path length (1e-4).
    pub keys_off: f64,
    /// ease_err: played distance against the ease, a fraction of the
    /// length (1e-3).
    pub ease_err: f64,
    /// A channel is re-timed only when its output plays within this of
    /// the request (moving speed_dev, or ease_err under an ease; 1e-3) ...
    pub accept_within: f64,
    /// ... or this many times closer than its input, and never farther
    /// (100).
    pub accept_gain: f64,
    /// A channel whose extent is within this many f32 steps of its largest
    /// coordinate moves less than its coordinates resolve, and is left
    /// (1024: the low 10 of f32's 24 significand bits, about 1.2e-4 of the
    /// coordinate; bone jitter in real exports spans up to about 130).
    pub jitter_steps: f64,
    /// path_dev above which the summary warns that the new path strays
    /// from the keyed one (2e-2: over three times what a smooth path keyed
    /// at 12 points per turn strays, about half of a rounded L corner).
    pub path_dev_warn: f64,
}

impl Default for Targets {
    fn default() -> Self {
        Targets {
            linear_speed: 1e-4,
            cubic_speed: 3e-4,
            keys_off: 1e-4,
            ease_err: 1e-3,
            accept_within: 1e-3,
            accept_gain: 100.0,
            jitter_steps: 1024.0,
            path_dev_warn: 2e-2,
        }
    }
}

impl Targets {
    /// The speed target of an output, LINEAR or CUBICSPLINE.
    pub(crate) fn speed(&self, cubic: bool) -> f64 {
        if cubic {
            self.cubic_speed
        } else {
            self.linear_speed
        }
    }

    /// The eased distance may stray from its interpolation between two
    /// keys by this before the interval is split (fraction of the length):
    /// a 16th of the ease target, room for LINEAR joining two intervals.
    pub(crate) fn ease_refine(&self) -> f64 {
        self.ease_err / 16.0
    }

    /// An input key the LINEAR polyline misses by more than this becomes a
    /// fixed key (fraction of the length): half the keys_off target.
    pub(crate) fn knot_off(&self) -> f64 {
        self.keys_off / 2.0
    }

    /// A round of fixing knots may leave no interval's speed error above
    /// this (and above what it was): the LINEAR speed target under constant
    /// speed, the ease target under an ease (the distance is the target).
    pub(crate) fn knot_guard(&self, constant_speed: bool) -> f64 {
        if constant_speed {
            self.linear_speed
        } else {
            self.ease_err
        }
    }

    /// A knot is tried only where the nearest rounding of the shortest
    /// interval next to it may cost at most this speed: 4× the LINEAR
    /// target, as chain rounding leaves a fraction of nearest rounding's.
    pub(crate) fn knot_candidate_guard(&self) -> f64 {
        4.0 * self.linear_speed
    }

    /// The f32 rounding of the two chords of a loop's apex may cost at most
    /// this speed: the LINEAR target.
    pub(crate) fn loop_speed_guard(&self) -> f64 {
        self.linear_speed
    }

    /// CUBICSPLINE refinement splits an interval whose played speed strays
    /// by more than this: a third of the CUBICSPLINE target, rounded up (a
    /// third of 3e-4 is one f64 step below 1e-4).
    pub(crate) fn cubic_speed_tol(&self) -> f64 {
        let third = self.cubic_speed / 3.0;
        if third > 0.0 && third.is_finite() {
            f64::from_bits(third.to_bits() + 1)
        } else {
            third
        }
    }

    /// Under a stated bound, an interval whose eased distance strays from
    /// its interpolation by more than this is split (fraction of the
    /// length): half the ease target.
    pub(crate) fn reduce_ease(&self) -> f64 {
        self.ease_err / 2.0
    }

    /// An ease that backs up: an interval whose played position strays from
    /// the eased one by more than this is split (fraction of the length): a
    /// quarter of the ease target, the rest left to f32 rounding and the
    /// chords' shortfall against the arcs.
    pub(crate) fn backtrack_stray(&self) -> f64 {
        self.ease_err / 4.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derived_tolerances_are_the_values_the_stages_were_tuned_at() {
        let t = Targets::default();
        assert_eq!(t.ease_refine().to_bits(), 6.25e-5f64.to_bits());
        assert_eq!(t.knot_off().to_bits(), 5e-5f64.to_bits());
        assert_eq!(t.knot_candidate_guard().to_bits(), 4e-4f64.to_bits());
        assert_eq!(t.cubic_speed_tol().to_bits(), 1e-4f64.to_bits());
        assert_eq!(t.reduce_ease().to_bits(), 5e-4f64.to_bits());
        assert_eq!(t.backtrack_stray().to_bits(), 2.5e-4f64.to_bits());
    }
}
