//! What [`super::reparam`] did, channel by channel: a typed report the
//! command line renders as text or JSON.

use crate::numeric::f32::f32_ulp;
use crate::targets::Targets;
use glam::DVec3;
use serde::Serialize;

/// What happened to one translation channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Re-timed: new keys.
    Retimed,
    /// Left byte-identical ([`ChannelReport::reason`] says why).
    Left,
    /// Not re-timed on its own clock, but moved with an animated ancestor's
    /// re-timing so the rig stays in step ([`ChannelReport::warped_by`]).
    Warped,
}

impl Status {
    /// The JSON spelling.
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Retimed => "retimed",
            Status::Left => "left",
            Status::Warped => "warped",
        }
    }
}

/// Why a translation channel was not re-timed; serialized in snake case
/// (`"no_improvement"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Reason {
    /// A skin joint, a node inside a joint hierarchy, or a node carrying an
    /// animated skeleton (`--joints` re-times them).
    Joint,
    /// It moves less than its f32 coordinates resolve.
    Jitter,
    /// The output would not play clearly closer to the request than the
    /// input does.
    NoImprovement,
    /// Its sampler, or a channel that must move with it, is broken.
    Fault,
    /// STEP interpolation under `--spline auto`.
    Step,
    /// A single key: nothing to re-time.
    SingleKey,
    /// The path has zero length: the node never moves.
    ZeroLength,
    /// Its sampler also drives another channel.
    SharedSampler,
}

impl Reason {
    /// The JSON spelling.
    pub fn as_str(self) -> &'static str {
        match self {
            Reason::Joint => "joint",
            Reason::Jitter => "jitter",
            Reason::NoImprovement => "no_improvement",
            Reason::Fault => "fault",
            Reason::Step => "step",
            Reason::SingleKey => "single_key",
            Reason::ZeroLength => "zero_length",
            Reason::SharedSampler => "shared_sampler",
        }
    }
}

/// A measure of a re-timed channel's output above its target; serialized
/// as its sentence.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Miss {
    /// Played speed_dev while moving under constant speed (dimensionless).
    Speed {
        /// The output's figure.
        dev: f64,
        /// Its target.
        target: f64,
    },
    /// The farthest input key from the played path (fraction of the length).
    KeysOff {
        /// The output's figure.
        off: f64,
        /// Its target.
        target: f64,
    },
    /// ease_err (fraction of the length).
    EaseErr {
        /// The output's figure.
        err: f64,
        /// Its target.
        target: f64,
    },
    /// path_err above the stated bound (scene units).
    PathErr {
        /// The output's figure.
        err: f64,
        /// The bound.
        target: f64,
    },
}

impl std::fmt::Display for Miss {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            Miss::Speed { dev, target } => write!(
                f,
                "plays {dev:.2e} off constant speed while moving, above the {target:.0e} target"
            ),
            Miss::KeysOff { off, target } => write!(
                f,
                "an input key is {off:.2e} of the length off the played path, above the {target:.0e} target"
            ),
            Miss::EaseErr { err, target } => write!(
                f,
                "follows the ease within {err:.2e}, above the {target:.0e} target"
            ),
            Miss::PathErr { err, target } => write!(
                f,
                "strays up to {err:.3e} from the fitted curve, above the {target:.3e} bound"
            ),
        }
    }
}

/// Why an output misses a target, when the cause is known; serialized as
/// its sentence.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MissCause {
    /// f32 key times late in a long clip are `step` seconds apart near
    /// `last_time`, `fraction` of a key interval; more keys make it worse.
    CoarseTimes {
        /// The last output key time (s).
        last_time: f64,
        /// One f32 step there (s).
        step: f64,
        /// `step` over a key interval's duration.
        fraction: f64,
    },
    /// The input is keyed about as densely as the output, which resamples
    /// the path between its keys: more output keys follow it more closely.
    DenseInput {
        /// Input keys.
        keys_in: usize,
        /// Output keys.
        keys_out: usize,
    },
    /// One f32 step of coordinates near `scale` is `fraction` of a key
    /// interval's `chord`; a chord's two ends round by up to a step each.
    CoarseCoordinates {
        /// The largest coordinate magnitude.
        scale: f64,
        /// Half of two steps over the chord.
        fraction: f64,
        /// A key interval's chord (scene units).
        chord: f64,
    },
    /// A turn within a small part of a frame (tight turn or near-cusp),
    /// which one CUBICSPLINE interval cannot follow at the target speed;
    /// LINEAR output keys its apex.
    TightTurn,
    /// The channel has jumps (cuts) that keep their times, so each piece
    /// between them keeps its duration and plays at its own constant
    /// speed, from `slowest` to `fastest` (scene units per second).
    Jumps {
        /// Jumps in the channel.
        jumps: usize,
        /// The slowest piece's moving speed.
        slowest: f64,
        /// The fastest piece's moving speed.
        fastest: f64,
    },
}

impl std::fmt::Display for MissCause {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            MissCause::CoarseTimes { last_time, step, fraction } => write!(f, "key times late in the clip (near {last_time:.4e} s) are f32 values {step:.1e} s apart, {fraction:.1e} of a key interval, and each interval's duration rounds by up to one such step; more keys make the intervals shorter and this worse, a clip that starts nearer 0 s keeps its times finer"),
            MissCause::DenseInput { keys_in, keys_out } => write!(f, "the input has {keys_in} keys for {keys_out} output keys: the output resamples the path between its keys, and more keys follow it more closely"),
            MissCause::CoarseCoordinates { scale, fraction, chord } => write!(f, "one f32 step of coordinates near {scale:.2e} is {fraction:.1e} of a key interval's chord ({chord:.2e}), and a chord's two ends round by up to a step each"),
            MissCause::TightTurn => f.write_str("where the path turns within a small part of a frame (a tight turn or near-cusp) one CUBICSPLINE interval cannot follow it at the target speed; LINEAR output puts a key at such a turn's apex"),
            MissCause::Jumps { jumps, slowest, fastest } => write!(f, "its {jumps} jump(s) keep their times, so each piece between them keeps its duration and plays at its own constant speed, from {slowest:.3e} to {fastest:.3e} units/s"),
        }
    }
}

/// Serializes a [`Miss`] or [`MissCause`] as its sentence.
macro_rules! serialize_as_text {
    ($($t:ty),*) => {$(
        impl Serialize for $t {
            fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                s.collect_str(self)
            }
        }
    )*};
}
serialize_as_text!(Miss, MissCause);

/// The option of [`super::Options`] that would re-time a channel left as
/// it is; serialized in snake case.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Hint {
    /// `joints` re-times a skin joint or a node inside a joint hierarchy.
    Joints,
    /// `joints` re-times a node that carries an animated skeleton, and
    /// warps the skeleton with it.
    JointsAndSkeleton,
    /// A `spline` other than auto re-times a STEP channel.
    Spline,
    /// A larger `max_keys` re-times a channel that needs more keys.
    MaxKeys,
}

/// What happened to one translation channel.
#[derive(Debug, Clone, Serialize)]
#[non_exhaustive]
pub struct ChannelReport {
    /// Animation index.
    pub animation: usize,
    /// Animation name.
    pub animation_name: Option<String>,
    /// Channel index within the animation.
    pub channel: usize,
    /// Target node index.
    pub node: Option<usize>,
    /// Target node name.
    pub node_name: Option<String>,
    /// Re-timed, left, or warped with an ancestor.
    pub status: Status,
    /// Why it was not re-timed on its own clock (`None` when it was).
    pub reason: Option<Reason>,
    /// Remarks; for a channel left, the last one gives the figures behind
    /// the reason.
    pub notes: Vec<String>,
    /// The measures of the output above their targets (empty when every
    /// target is met or the channel was not re-timed).
    pub missed: Vec<Miss>,
    /// The likely cause of [`ChannelReport::missed`], or of a channel left
    /// for [`Reason::NoImprovement`], when it is known.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub miss_cause: Option<MissCause>,
    /// For a channel left, the option that would re-time it, if one would.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hint: Option<Hint>,
    /// Spline family used (CLI name).
    pub spline: Option<String>,
    /// Ease used (canonical spec).
    pub ease: Option<String>,
    /// Output interpolation.
    pub emit: Option<&'static str>,
    /// Input interpolation.
    pub interpolation_in: &'static str,
    /// Keys before.
    pub keys_in: usize,
    /// Keys after (equal to `keys_in` when left).
    pub keys_out: usize,
    /// Bytes of the keys before: the channel's time and value accessors,
    /// tightly packed.
    pub bytes_in: usize,
    /// Bytes of the keys after (f32 times and values; `bytes_in` when
    /// left).
    pub bytes_out: usize,
    /// Duration in seconds (kept unless paced).
    pub duration: f64,
    /// Under a pace (`--speed`, `--duration`): the output's duration,
    /// seconds.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub duration_after: Option<f64>,
    /// Fitted path length in scene units.
    pub length: Option<f64>,
    /// Played speed_dev of the input over the whole clip (holds included).
    pub speed_dev_before: Option<f64>,
    /// Played speed_dev of the input while moving (holds left out).
    pub moving_speed_dev_before: Option<f64>,
    /// Played speed_dev of the output over the whole clip.
    pub speed_dev_after: Option<f64>,
    /// Played speed_dev of the output while moving (holds left out).
    pub moving_speed_dev_after: Option<f64>,
    /// Seconds the output stands still in holds.
    pub hold_time: Option<f64>,
    /// Farthest input key from the played output path, fraction of length.
    pub keys_off: Option<f64>,
    /// Largest distance between the played input and output paths,
    /// fraction of the input's played length.
    pub path_dev: Option<f64>,
    /// Under a stated bound ([`crate::emit::Timing::Tolerance`]): the
    /// bound, scene units.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tolerance: Option<f64>,
    /// Under a stated bound: the farthest the played path strays from the
    /// fitted curve, scene units, by a bound that cannot miss.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub path_err: Option<f64>,
    /// The input's ease_err against the requested ease (moving clock).
    pub ease_err_before: Option<f64>,
    /// Largest gap between played and requested normalized distance, on
    /// the moving clock.
    pub ease_err: Option<f64>,
    /// Sibling channels re-timed with this one (`animations[a].channels[c]`).
    pub siblings: Vec<String>,
    /// Channels of animated descendants warped with this one.
    pub descendants: Vec<String>,
    /// For a [`Status::Warped`] channel, the re-timed ancestor's channel.
    pub warped_by: Option<String>,
    /// The path_dev above which [`ChannelReport::strays`] says so (the
    /// targets' warning).
    #[serde(skip)]
    pub(crate) path_dev_warn: f64,
}

impl ChannelReport {
    /// Marks the channel left for `reason`, with `note`; drops whatever
    /// was measured of an output.
    pub(crate) fn leave(&mut self, reason: Reason, note: impl Into<String>) {
        self.status = Status::Left;
        self.reason = Some(reason);
        self.notes.push(note.into());
        self.missed.clear();
        self.miss_cause = None;
        self.hint = None;
        self.keys_out = self.keys_in;
        self.bytes_out = self.bytes_in;
        self.tolerance = None;
        self.path_err = None;
        self.speed_dev_after = None;
        self.moving_speed_dev_after = None;
        self.hold_time = None;
        self.keys_off = None;
        self.path_dev = None;
        self.ease_err = None;
        self.siblings.clear();
        self.descendants.clear();
        self.emit = None;
        self.duration_after = None;
    }

    /// True when the re-timed path strays from the keyed one by more
    /// than the targets' warning (`path_dev`, 2 % of its length by
    /// default), which a summary should warn about: smoothing moved a
    /// corner, or the shape collapsed.
    pub fn strays(&self) -> bool {
        self.path_dev.is_some_and(|d| d > self.path_dev_warn)
    }

    /// `animations[a].channels[c]`.
    pub fn place(&self) -> String {
        format!("animations[{}].channels[{}]", self.animation, self.channel)
    }
}

/// The outcome of [`super::reparam`] on one asset.
#[derive(Debug, Clone, Default, Serialize)]
#[non_exhaustive]
pub struct Report {
    /// One entry per translation channel considered.
    pub channels: Vec<ChannelReport>,
    /// Remarks about the asset as a whole: faults confined to a channel
    /// (the channel is left as it is), resources kept unread, accessors
    /// kept for extensions.
    pub warnings: Vec<String>,
    /// Channels outside the translations (rotation, scale, weights,
    /// pointers) whose sampler is broken and that were left as they are.
    pub faults: usize,
}

/// What [`misses`] reads of a re-timed channel's output.
pub(crate) struct Figures {
    /// CUBICSPLINE output.
    pub cubic: bool,
    /// Its measures (see [`ChannelReport`]).
    pub moving: Option<f64>,
    pub keys_off: Option<f64>,
    pub ease_err: Option<f64>,
    /// Under a stated bound: path_err and the bound, scene units.
    pub path_err: Option<f64>,
    pub tolerance: Option<f64>,
    /// The fitted length, scene units, and the duration, seconds.
    pub length: Option<f64>,
    pub duration: f64,
}

/// The measures of `f` above their `targets` ([`ChannelReport::missed`])
/// and their likely cause. For a speed miss, the larger of two f32 floors
/// where one is high: key times late in a long clip (`density`'s last
/// output time), whose step is a large part of a key interval, or
/// coordinates (of the input keys `points`) whose steps are a large part
/// of a key interval's chord (`2·ulp/chord`, the floor of nearest
/// rounding). Otherwise input keyed about as densely as the output
/// (`density`: input and output key counts) or, for CUBICSPLINE output, a
/// turn sharper than one Hermite interval can follow.
pub(crate) fn misses(
    f: &Figures,
    constant_speed: bool,
    (keys_in, keys_out, last_time): (usize, usize, f64),
    (points, targets): (&[DVec3], &Targets),
) -> (Vec<Miss>, Option<MissCause>) {
    let speed_target = targets.speed(f.cubic);
    let mut missed = Vec::new();
    if let Some(dev) = f.moving.filter(|&d| constant_speed && d > speed_target) {
        missed.push(Miss::Speed {
            dev,
            target: speed_target,
        });
    }
    // under a stated bound the input keys, on the curve, are within
    // path_err of the played path: that bound is the target
    match (f.path_err, f.tolerance) {
        (Some(err), Some(target)) => {
            if err.is_nan() || err > target {
                missed.push(Miss::PathErr { err, target });
            }
        }
        _ => {
            if let Some(off) = f.keys_off.filter(|&o| o > targets.keys_off) {
                missed.push(Miss::KeysOff {
                    off,
                    target: targets.keys_off,
                });
            }
        }
    }
    if let Some(err) = f.ease_err.filter(|&e| e > targets.ease_err) {
        missed.push(Miss::EaseErr {
            err,
            target: targets.ease_err,
        });
    }
    if missed.is_empty() {
        return (missed, None);
    }
    let cause = cause(
        f,
        (keys_in, keys_out, last_time),
        points,
        (&missed, speed_target),
        targets,
    );
    (missed, cause)
}

/// The likely cause of `missed` (see [`misses`]).
fn cause(
    f: &Figures,
    (keys_in, keys_out, last_time): (usize, usize, f64),
    points: &[DVec3],
    (missed, speed_target): (&[Miss], f64),
    targets: &Targets,
) -> Option<MissCause> {
    let scale = points
        .iter()
        .fold(0.0f64, |a, p| a.max(p.abs().max_element()));
    let chord = f.length.unwrap_or(0.0) / keys_out.saturating_sub(1).max(1) as f64;
    let floor = 2.0 * f32_ulp(scale) / chord;
    // an interval's duration rounds by up to one f32 step of its times
    let interval = f.duration / keys_out.saturating_sub(1).max(1) as f64;
    let step = f32_ulp(last_time);
    // a floor explains a speed miss only, and where both are high the
    // larger one is named
    let speed_missed = missed.iter().any(|m| matches!(m, Miss::Speed { .. }));
    let (times, coordinates) = (step / interval, 0.5 * floor);
    let coarse = |fraction: f64| speed_missed && fraction > 0.5 * speed_target;
    let dense = 4 * keys_in >= keys_out && f.tolerance.is_none();
    let cause = if coarse(times) && times >= coordinates {
        MissCause::CoarseTimes {
            last_time,
            step,
            fraction: times,
        }
    } else if coarse(coordinates) && (coarse(times) || !dense) {
        MissCause::CoarseCoordinates {
            scale,
            fraction: coordinates,
            chord,
        }
    } else if dense {
        MissCause::DenseInput { keys_in, keys_out }
    } else if f.cubic && f.keys_off.is_none_or(|o| o <= targets.keys_off) {
        MissCause::TightTurn
    } else {
        return None;
    };
    Some(cause)
}
