//! The played measures of a re-timed channel ([`Measured`]), taken from
//! its f32 keys as a player plays them: speeds with one mean over the
//! whole channel (jumps left out), the farthest keys and path over its
//! whole length, ease_err piece by piece (each piece between cuts is eased
//! over its own time), the worst kept.

use crate::ease::Ease;
use crate::metrics::{ease_err_signed, ease_err_with, nearness, speed_stats_cut, SpeedStats};
use crate::track::{Interpolation, Track};

/// The played speed of an input track or of one piece of an output: its
/// jumps repeat a key time, and every interval of positive duration plays.
pub(super) fn stats_of(track: &Track) -> Option<SpeedStats> {
    speed_stats_cut(track, &[])
}

/// The measures of one channel's output.
#[derive(Debug, Default, Clone)]
pub(super) struct Measured {
    /// Played speed_dev over the whole clip, and while moving.
    pub speed_dev: Option<f64>,
    pub moving: Option<f64>,
    /// Seconds the output stands still in holds.
    pub hold_time: f64,
    /// keys_off and path_dev, fractions of the length.
    pub keys_off: Option<f64>,
    pub path_dev: Option<f64>,
    /// ease_err of the output and of the input.
    pub ease_err: Option<f64>,
    pub ease_err_before: Option<f64>,
    /// The worst piece's moving speed_dev on its own mean (a channel with
    /// jumps: each piece keeps its duration, so pieces may differ in speed).
    pub piece_moving: Option<f64>,
    /// Farthest input key and path distances so far, scene units.
    keys_off_abs: Option<f64>,
    path_dev_abs: Option<f64>,
}

fn max_opt(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(x), Some(y)) => Some(x.max(y)),
        (x, None) => x,
        (None, y) => y,
    }
}

/// One piece as [`Measured::add`] takes it.
pub(super) struct PieceKeys<'a> {
    /// Its input keys.
    pub input: &'a Track,
    /// The shape its output is measured against: the input, or under an
    /// ease that leaves [0, 1] the input extended past its ends.
    pub reach: &'a Track,
    /// Its output keys.
    pub out: &'a Track,
    /// The spline passes through the input keys (keys_off is measured).
    pub interpolating: bool,
    /// The ease it was built for, and each interval's direction along the
    /// path (empty: forwards).
    pub ease: Option<&'a Ease>,
    pub signs: &'a [f64],
    /// The holds its warp kept (output seconds); the input's own holds
    /// count when `input_holds`.
    pub holds: &'a [(f64, f64)],
    pub input_holds: bool,
}

impl Measured {
    /// Adds one piece.
    pub(super) fn add(&mut self, p: PieceKeys<'_>) {
        let out_length = stats_of(p.out).map(|s| {
            self.piece_moving = max_opt(self.piece_moving, Some(s.moving_speed_dev));
            s.length
        });
        let in_length = stats_of(p.reach).map(|s| s.length);
        let points = p
            .interpolating
            .then(|| p.input.points().unwrap_or_default());
        let (keys_off, path_dev) = nearness(p.reach, p.out, points.as_deref());
        drop(points);
        let scaled = |f: Option<f64>, l: Option<f64>| f.zip(l).map(|(f, l)| f * l);
        self.keys_off_abs = max_opt(self.keys_off_abs, scaled(keys_off, out_length));
        self.path_dev_abs = max_opt(self.path_dev_abs, scaled(path_dev, in_length));
        if let Some(e) = p.ease {
            let held = |t: f64| p.holds.iter().any(|&(a, b)| t > a && t < b);
            let after = ease_err_signed(p.out, |t| e.distance(t), held, p.signs);
            self.ease_err = max_opt(self.ease_err, after);
            if p.input.interpolation != Interpolation::Step {
                let input_holds = p.input_holds;
                let before = ease_err_with(p.input, |t| e.distance(t), |_| input_holds);
                self.ease_err_before = max_opt(self.ease_err_before, before);
            }
        }
    }

    /// Measures the whole output `out` (whose intervals `cuts` are its
    /// jumps) against the whole input `input` once every piece is added.
    pub(super) fn finish(&mut self, input: &Track, (out, cuts): (&Track, &[usize])) {
        let whole = speed_stats_cut(out, cuts);
        if let Some(s) = whole {
            self.speed_dev = Some(s.speed_dev);
            self.moving = Some(s.moving_speed_dev);
            self.hold_time = s.hold_time;
        }
        let of = |abs: Option<f64>, length: Option<f64>| {
            abs.zip(length.filter(|&l| l > 0.0)).map(|(a, l)| a / l)
        };
        self.keys_off = of(self.keys_off_abs, whole.map(|s| s.length));
        self.path_dev = of(self.path_dev_abs, stats_of(input).map(|s| s.length));
    }
}
