//! Re-timing one translation channel and the node's other channels with
//! it: the checks that leave a channel as it is, the pieces between jumps,
//! the measures of the output as a player plays its f32 keys, and the rule
//! that a channel is changed only when that clearly improves it.

use super::report::{misses, ChannelReport, Hint, Miss, MissCause, Reason, Status, PATH_DEV_WARN};
use super::{Options, ReparamError, Siblings, SplineChoice};
use crate::arclen::ArcLengthMap;
use crate::curve::{CubicPath, Curve, Keys, SplineKind};
use crate::ease::Ease;
use crate::emit::{
    cubic_path_err, emit_keys_within, f32_next, f32_round, f32_ulp, grid_keys, tolerance, Emit,
};
use crate::geometry::{one_sided_direction, Side};
use crate::gltf_io::{Asset, Channel, ChannelInfo, StagedKeys};
use crate::metrics::{ease_err_signed, ease_err_with, nearness, path_err, speed_stats_cut};
use crate::retime::{moving_clock_keys, Hold, TimeWarp};
use crate::siblings::{warp_sibling, Clock};
use crate::track::{Interpolation, TargetPath, Track};
use glam::DVec3;

/// A channel whose extent (the largest side of the box it moves in) is
/// within this many f32 steps of its largest coordinate moves less than
/// its coordinates resolve, and is left (dimensionless). 2¹⁰ steps: the
/// low 10 of f32's 24 significand bits, about 1.2e-4 of the coordinate's
/// magnitude; on real assets bone jitter spans up to about 130 steps and
/// the smallest deliberate motion over 6e5.
pub(crate) const JITTER_STEPS: f64 = 1024.0;

/// A re-timed channel must play within this of the request (moving
/// speed_dev under constant speed, ease_err under an ease; dimensionless)
/// ...
pub(crate) const ACCEPT_WITHIN: f64 = 1e-3;

/// ... or this many times closer to it than its input, and never farther.
pub(crate) const ACCEPT_GAIN: f64 = 100.0;

/// The map from output time to original time that the node's other
/// channels and its animated descendants follow, as a table: output times
/// and the original time shown at each, joined linearly
/// ([`Clock::Keys`]); `grid` is the translation's new key times.
#[derive(Debug, Clone, Default)]
pub(super) struct ClockTable {
    output: Vec<f64>,
    path: Vec<f64>,
    grid: Vec<f64>,
}

impl ClockTable {
    /// The clock itself.
    fn clock(&self) -> Clock<'_> {
        Clock::Keys {
            output: &self.output,
            path: &self.path,
        }
    }

    /// Re-times a follower's track (`rotation`: slerp) by this clock.
    pub(super) fn warp(&self, track: &Track, rotation: bool) -> Track {
        warp_sibling(track, rotation, &self.clock(), &self.grid)
    }

    /// Appends one piece's table (`output`, `path`, `grid`), the first
    /// entry after a jump moved to the next f32 time.
    fn extend(&mut self, output: &[f64], path: &[f64], grid: &[f64]) {
        let jump = self.grid.last().copied();
        let bump = |t: f64| match jump {
            Some(j) if t <= j => f64::from(f32_next(j as f32, true)),
            _ => t,
        };
        for (&o, &p) in output.iter().zip(path) {
            let o = bump(o);
            if self.output.last().is_none_or(|&l| o > l) {
                self.output.push(o);
                self.path.push(p);
            }
        }
        for &g in grid {
            let g = bump(g);
            if self.grid.last().is_none_or(|&l| g > l) {
                self.grid.push(g);
            }
        }
    }
}

/// What re-timing one translation channel gave.
pub(super) enum Done {
    /// New keys for it and its siblings, staged in the asset; the clock
    /// when its descendants may need it.
    Retimed(Box<ChannelReport>, Vec<StagedKeys>, Option<ClockTable>),
    /// Left as it is ([`ChannelReport::reason`]).
    Left(Box<ChannelReport>),
}

/// A translation channel to re-time, with what moves with it.
pub(super) struct Leader<'a> {
    /// The translation channel.
    pub info: &'a ChannelInfo,
    /// Its node's other channels in the same animation.
    pub siblings: Vec<&'a ChannelInfo>,
    /// Keep the clock: animated descendants may follow it.
    pub keep_clock: bool,
    /// An ancestor of the node is animated in the same animation.
    pub ancestors_animated: bool,
}

/// The report of a channel before anything is done to it; `asset` holds
/// its accessors, whose bytes it counts.
pub(super) fn base_report(ch: &Channel, asset: Option<&Asset>) -> ChannelReport {
    let bytes = asset.map_or(0, |a| {
        a.accessor_bytes(ch.input_accessor) + a.accessor_bytes(ch.output_accessor)
    });
    ChannelReport {
        bytes_in: bytes,
        bytes_out: bytes,
        animation: ch.info.animation,
        animation_name: ch.info.animation_name.clone(),
        channel: ch.info.channel,
        node: ch.info.node,
        node_name: ch.info.node_name.clone(),
        ..track_report(&ch.track)
    }
}

/// The report of a track outside any asset, before anything is done to
/// it: its place is animation 0, channel 0, no node.
fn track_report(track: &Track) -> ChannelReport {
    let (t0, t1) = track.time_range().unwrap_or((0.0, 0.0));
    // the whole channel as a player plays it (jumps left out)
    let before = stats_of(track);
    ChannelReport {
        animation: 0,
        animation_name: None,
        channel: 0,
        node: None,
        node_name: None,
        status: Status::Left,
        reason: None,
        notes: Vec::new(),
        missed: Vec::new(),
        miss_cause: None,
        hint: None,
        spline: None,
        ease: None,
        emit: None,
        interpolation_in: track.interpolation.as_gltf(),
        keys_in: track.len(),
        keys_out: track.len(),
        bytes_in: f32_bytes(track),
        bytes_out: f32_bytes(track),
        duration: t1 - t0,
        length: None,
        speed_dev_before: before.map(|s| s.speed_dev),
        moving_speed_dev_before: before.map(|s| s.moving_speed_dev),
        speed_dev_after: None,
        moving_speed_dev_after: None,
        hold_time: None,
        keys_off: None,
        path_dev: None,
        tolerance: None,
        path_err: None,
        ease_err_before: None,
        ease_err: None,
        siblings: Vec::new(),
        descendants: Vec::new(),
        warped_by: None,
    }
}

/// The played speed of an input track or of one piece of an output: its
/// jumps repeat a key time, and every interval of positive duration plays.
fn stats_of(track: &Track) -> Option<crate::metrics::SpeedStats> {
    speed_stats_cut(track, &[])
}

/// The bytes of `track`'s keys as f32 times and values.
pub(super) fn f32_bytes(track: &Track) -> usize {
    4 * (track.times.len() + track.values.len())
}

/// The report of a channel that could not be decoded: left, reason fault.
pub(super) fn fault_report(info: &ChannelInfo, error: &str) -> ChannelReport {
    let empty = Channel {
        info: info.clone(),
        input_accessor: 0,
        output_accessor: 0,
        track: Track {
            times: Vec::new(),
            width: 3,
            interpolation: Interpolation::Linear,
            values: Vec::new(),
        },
    };
    let mut rep = base_report(&empty, None);
    rep.leave(Reason::Fault, format!("{error}; left as it is"));
    rep
}

/// The key ranges between jumps (a key repeating the previous key's
/// time starts a new range).
fn pieces(track: &Track) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut start = 0;
    for k in track.jumps() {
        out.push(start..k);
        start = k;
    }
    out.push(start..track.len());
    out
}

/// True when another channel of the same animation uses `ch`'s sampler:
/// editing it would re-time that channel too.
/// The keys `r` of `track`: the track itself when `r` holds them all (a
/// channel without jumps is one piece; no copy), else a copy.
fn range_of(track: &Track, r: std::ops::Range<usize>) -> std::borrow::Cow<'_, Track> {
    if r.start == 0 && r.end == track.len() {
        std::borrow::Cow::Borrowed(track)
    } else {
        std::borrow::Cow::Owned(track.slice(r))
    }
}

pub(super) fn shares_sampler(c: &ChannelInfo, all: &[ChannelInfo]) -> bool {
    all.iter()
        .any(|o| o.animation == c.animation && o.sampler == c.sampler && o.channel != c.channel)
}

/// The note for a channel that moves within [`JITTER_STEPS`] f32 steps,
/// `None` for one that moves more. The extent is the largest side of the
/// box holding its keys and, for CUBICSPLINE, the Bézier control points
/// of each interval (which hold the curve).
fn jitter(track: &Track, points: &[DVec3]) -> Option<String> {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    let mut magnitude: f64 = 0.0;
    for p in points {
        (lo, hi) = (lo.min(*p), hi.max(*p));
        magnitude = magnitude.max(p.abs().max_element());
    }
    if let Some((ins, outs)) = track.tangents() {
        for k in 0..points.len().saturating_sub(1) {
            let dt = track.times[k + 1] - track.times[k];
            for c in [
                points[k] + outs[k] * dt / 3.0,
                points[k + 1] - ins[k + 1] * dt / 3.0,
            ] {
                (lo, hi) = (lo.min(c), hi.max(c));
            }
        }
    }
    let extent = (hi - lo).max_element();
    let step = f32_ulp(magnitude);
    let steps = extent / step;
    (extent > 0.0 && steps <= JITTER_STEPS).then(|| {
        format!(
            "moves within {extent:.2e} ({steps:.0} f32 steps of {step:.2e} at coordinates near {magnitude:.2e}), less than the {JITTER_STEPS:.0} steps below which motion is rounding noise; left as it is"
        )
    })
}

/// True when `track` is a closed loop: at least four keys, not all on
/// one point, the last within [`JITTER_STEPS`] f32 steps of the first.
fn is_loop(track: &Track) -> bool {
    let Some(points) = track.points() else {
        return false;
    };
    let n = points.len();
    if n < 4 || track.interpolation == Interpolation::Step {
        return false;
    }
    let magnitude = points
        .iter()
        .fold(0.0f64, |m, p| m.max(p.abs().max_element()));
    (points[n - 1] - points[0]).abs().max_element() <= JITTER_STEPS * f32_ulp(magnitude)
}

/// One piece's output keys, fitted length (scene units) and the holds
/// its warp kept (output seconds, start and end).
struct PieceOut {
    out: Track,
    length: f64,
    holds: Vec<(f64, f64)>,
    /// Under a stated bound: (the bound, path_err), scene units.
    bound: Option<(f64, f64)>,
    /// Under an ease that backs up, each key interval's direction along
    /// the path (−1 backwards); empty otherwise.
    signs: Vec<f64>,
    /// Under an ease that leaves [0, 1], the input with its ends extended
    /// along the path's end tangents as far as the ease takes the object:
    /// the shape its output is measured against (path_dev).
    reach: Option<Track>,
    /// Near-cusps that CUBICSPLINE output takes as corners.
    cusps: usize,
}

/// `piece` with a straight key added before its first key, `below` scene
/// units back along `path`'s starting direction, and one after its last,
/// `above` units on along its final direction (each only when positive).
fn extended(piece: &Track, path: &CubicPath, (below, above): (f64, f64)) -> Track {
    let (t0, t1) = path.domain();
    let cubic = piece.interpolation == Interpolation::CubicSpline;
    let per_key = if cubic { 9 } else { 3 };
    let key = |p: DVec3| -> Vec<f64> {
        let v = [p.x, p.y, p.z];
        if cubic {
            [[0.0; 3], v, [0.0; 3]].concat()
        } else {
            v.to_vec()
        }
    };
    let mut out = piece.clone();
    if cubic {
        // the ends' outer tangents play no part in the input; straight
        // extensions need them zero
        let n = out.len();
        out.values[..3].fill(0.0);
        out.values[(n - 1) * per_key + 6..].fill(0.0);
    }
    if below > 0.0 {
        let dir = one_sided_direction(path, t0, Side::After);
        let p = path.position(t0) - dir * below;
        out.times.insert(0, t0 - 1.0);
        out.values.splice(0..0, key(p));
    }
    if above > 0.0 {
        let dir = one_sided_direction(path, t1, Side::Before);
        let p = path.position(t1) + dir * above;
        out.times.push(t1 + 1.0);
        out.values.extend(key(p));
    }
    out
}

/// Where a track being re-timed comes from, for its errors.
pub(super) enum Origin<'a> {
    /// A channel of the asset `file`.
    Channel(&'a str, &'a Channel),
    /// A track given on its own ([`super::retime_track`]).
    Track,
}

impl Origin<'_> {
    /// The error for keys that cannot be re-timed.
    fn keys(&self, reason: String) -> ReparamError {
        match self {
            Origin::Channel(file, ch) => ReparamError::Keys {
                file: file.to_string(),
                place: ch.info.place(),
                accessor: ch.output_accessor,
                reason,
            },
            Origin::Track => ReparamError::Track(reason),
        }
    }

    /// The error for an ease that cannot be built for these keys.
    fn ease(&self, source: crate::ease::EaseError) -> ReparamError {
        match self {
            Origin::Channel(file, ch) => ReparamError::Ease {
                file: file.to_string(),
                place: ch.info.place(),
                source,
            },
            Origin::Track => ReparamError::Track(source.to_string()),
        }
    }
}

/// Re-times one piece (keys between jumps) of `ch`, then hands its output
/// and clock to `then`, while the warp is alive; returns what `then` gave
/// and the ease built for the piece. A piece of one key or of zero length
/// is written as it stands (one key, or a hold of two), with no ease.
fn retime_piece<R>(
    origin: &Origin<'_>,
    (piece, closed): (&Track, bool),
    kind: &SplineKind,
    opts: &Options,
    then: impl FnOnce(PieceOut, &Clock<'_>) -> R,
) -> Result<(R, Option<Ease>), ReparamError> {
    let points = piece.points().expect("a translation track");
    let (t0, t1) = piece.time_range().expect("a piece has keys");
    let standing = |times: Vec<f64>| {
        let cubic = opts.emit == Emit::Cubic;
        let p = points[0];
        let mut values = Vec::new();
        for _ in &times {
            if cubic {
                values.extend([0.0; 3]);
            }
            values.extend([f32_round(p.x), f32_round(p.y), f32_round(p.z)]);
            if cubic {
                values.extend([0.0; 3]);
            }
        }
        Track {
            times,
            width: 3,
            interpolation: if cubic {
                Interpolation::CubicSpline
            } else {
                Interpolation::Linear
            },
            values,
        }
    };
    let identity = |times: &[f64]| (times.to_vec(), times.to_vec());
    if piece.len() < 2 || points.iter().all(|&p| p == points[0]) {
        let times: Vec<f64> = if piece.len() < 2 {
            vec![f32_round(t0)]
        } else {
            vec![f32_round(t0), f32_round(t1)]
        };
        let (o, p) = identity(&times);
        let out = standing(times);
        let clock = Clock::Keys {
            output: &o,
            path: &p,
        };
        let holds = vec![(t0, t1)];
        return Ok((
            then(
                PieceOut {
                    out,
                    length: 0.0,
                    holds,
                    bound: None,
                    signs: Vec::new(),
                    reach: None,
                    cusps: 0,
                },
                &clock,
            ),
            None,
        ));
    }
    let tangents = piece.tangents();
    let keys = Keys {
        times: &piece.times,
        points: &points,
        tangents: tangents.as_ref().map(|(a, b)| (a.as_slice(), b.as_slice())),
    };
    let fitted = if closed {
        CubicPath::fit_loop(&keys, kind)
    } else {
        CubicPath::fit(&keys, kind)
    };
    let path = fitted.map_err(|e| origin.keys(e.to_string()))?;
    // (the fitted path holds what the rest needs)
    drop((points, tangents));
    let map = ArcLengthMap::new(&path, &opts.arc_length);
    let key_profile = opts
        .ease
        .needs_keys()
        .then(|| moving_clock_keys(&path, &map, opts.holds));
    let ease = opts
        .ease
        .build(key_profile.as_deref(), opts.allow_backtrack)
        .map_err(|source| origin.ease(source))?;
    // CUBICSPLINE at constant speed takes near-cusps as corners
    let cornered = (opts.emit == Emit::Cubic && ease.is_constant())
        .then(|| crate::emit::frame_travel(&path, &map, opts.timing))
        .flatten()
        .and_then(|reach| crate::emit::corner_cusps(&path, &map, reach));
    let cusps = cornered.as_ref().map_or(0, |c| c.1);
    let (path, map) = match cornered {
        Some((p, _)) => {
            let m = ArcLengthMap::new(&p, &opts.arc_length);
            (p, m)
        }
        None => (path, map),
    };
    let warp =
        TimeWarp::new(&path, &map, &ease, opts.holds).map_err(|e| origin.keys(e.to_string()))?;
    let (out, path_times) = emit_keys_within(&path, &warp, opts.timing, opts.emit, opts.max_keys);
    let bound = tolerance(&path, opts.timing).map(|d| {
        let err = match &path_times {
            _ if warp.backs_up() => Some(crate::emit::backtrack_path_err(&path, &warp, &out, d)),
            Some(pt) => path_err(&path, &out, pt, d),
            None => Some(cubic_path_err(&path, &warp, &out, d)),
        };
        (d, err.unwrap_or(f64::INFINITY))
    });
    let length = map.total();
    // each interval's direction along the path: its keys sit at the eased
    // distance of their times
    let signs: Vec<f64> = if warp.backs_up() {
        out.times
            .windows(2)
            .map(|w| (warp.distance(w[1]) - warp.distance(w[0])).signum())
            .collect()
    } else {
        Vec::new()
    };
    let reach = warp.backs_up().then(|| {
        let sigma = out.times.iter().map(|&t| warp.distance(t));
        let (lo, hi) = sigma.fold((0.0f64, length), |(a, b), s| (a.min(s), b.max(s)));
        extended(piece, &path, (-lo, hi - length))
    });
    let holds = match &path_times {
        Some(pt) => held_intervals(&out, pt, warp.holds()),
        None => warp
            .holds()
            .iter()
            .map(|h| (h.start, h.start + h.duration))
            .collect(),
    };
    // the siblings follow the translation's keys where they sit off the
    // warp (LINEAR), as long as those move forward along the path
    let r = match &path_times {
        Some(pt) if pt.windows(2).all(|w| w[1] >= w[0]) => {
            let output = out.times.clone();
            let clock = Clock::Keys {
                output: &output,
                path: pt,
            };
            then(
                PieceOut {
                    out,
                    length,
                    holds,
                    bound,
                    signs,
                    reach,
                    cusps,
                },
                &clock,
            )
        }
        _ => then(
            PieceOut {
                out,
                length,
                holds,
                bound,
                signs,
                reach,
                cusps,
            },
            &Clock::Warp(&warp),
        ),
    };
    drop(warp);
    Ok((r, Some(ease)))
}

/// The output intervals of `out` (output seconds, start and end) that
/// play a hold of the warp: both keys at path times `path_times` within
/// its path-time span. LINEAR emission starts a hold where the march
/// reaches it, up to a frame from the warp's own output time, so the
/// warp's times would count part of a hold as motion (and a frame of
/// motion as held) when the ease is measured.
fn held_intervals(out: &Track, path_times: &[f64], holds: &[Hold]) -> Vec<(f64, f64)> {
    let spans: Vec<(f64, f64)> = holds
        .iter()
        .map(|h| (h.original_start, h.original_start + h.duration))
        .collect();
    let within = |t: f64, (a, b): (f64, f64)| {
        let slack = 1e-12 * a.abs().max(b.abs()).max(1.0);
        t >= a - slack && t <= b + slack
    };
    (0..out.len().saturating_sub(1))
        .filter(|&k| {
            let (t0, t1) = (path_times[k], path_times[k + 1]);
            t1 > t0 && spans.iter().any(|&s| within(t0, s) && within(t1, s))
        })
        .map(|k| (out.times[k], out.times[k + 1]))
        .collect()
}

/// The table of `clock` for followers: its own table for
/// [`Clock::Keys`]; for [`Clock::Warp`] the warp at every output key time
/// and at every input key time, where it may kink.
fn table_of(clock: &Clock<'_>, grid: &[f64], input_times: &[f64]) -> (Vec<f64>, Vec<f64>) {
    match clock {
        Clock::Keys { output, path } => (output.to_vec(), path.to_vec()),
        Clock::Warp(_) => {
            let mut pairs: Vec<(f64, f64)> = grid
                .iter()
                .map(|&tau| (tau, clock.original_time(tau)))
                .chain(input_times.iter().map(|&t| (clock.output_time(t), t)))
                .collect();
            pairs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
            let mut output = Vec::with_capacity(pairs.len());
            let mut path: Vec<f64> = Vec::with_capacity(pairs.len());
            for (o, p) in pairs {
                // keep the path times non-decreasing
                let p = path.last().map_or(p, |&l| p.max(l));
                output.push(o);
                path.push(p);
            }
            (output, path)
        }
    }
}

/// The played measures of the output over the whole channel: speeds with
/// one mean over every interval that is not a jump, the farthest keys and
/// path over the whole length; ease_err piece by piece (each piece between
/// jumps is eased over its own time), the worst kept.
#[derive(Default)]
struct Measured {
    speed_dev: Option<f64>,
    moving: Option<f64>,
    hold_time: f64,
    keys_off: Option<f64>,
    path_dev: Option<f64>,
    ease_err: Option<f64>,
    ease_err_before: Option<f64>,
    /// The worst piece's moving speed_dev on its own mean (a channel with
    /// jumps: each piece keeps its duration, so pieces may differ in speed).
    piece_moving: Option<f64>,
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

impl Measured {
    /// Adds one piece: its input keys, its output keys and the holds its
    /// warp kept (output seconds; the input's own holds count when
    /// `input_holds`).
    fn add(
        &mut self,
        (input, reach, out): (&Track, &Track, &Track),
        interpolating: bool,
        (ease, signs): (Option<&Ease>, &[f64]),
        (holds, input_holds): (&[(f64, f64)], bool),
    ) {
        let out_length = stats_of(out).map(|s| {
            self.piece_moving = max_opt(self.piece_moving, Some(s.moving_speed_dev));
            s.length
        });
        let in_length = stats_of(reach).map(|s| s.length);
        let points = interpolating.then(|| input.points().unwrap_or_default());
        let (keys_off, path_dev) = nearness(reach, out, points.as_deref());
        drop(points);
        let scaled = |f: Option<f64>, l: Option<f64>| f.zip(l).map(|(f, l)| f * l);
        self.keys_off_abs = max_opt(self.keys_off_abs, scaled(keys_off, out_length));
        self.path_dev_abs = max_opt(self.path_dev_abs, scaled(path_dev, in_length));
        if let Some(e) = ease {
            let held = |t: f64| holds.iter().any(|&(a, b)| t > a && t < b);
            let after = ease_err_signed(out, |t| e.distance(t), held, signs);
            self.ease_err = max_opt(self.ease_err, after);
            if input.interpolation != Interpolation::Step {
                let before = ease_err_with(input, |t| e.distance(t), |_| input_holds);
                self.ease_err_before = max_opt(self.ease_err_before, before);
            }
        }
    }

    /// Measures the whole output `out` (whose intervals `cuts` are its
    /// jumps) against the whole input `input` once every piece is added.
    fn finish(&mut self, input: &Track, (out, cuts): (&Track, &[usize])) {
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

/// What re-timing one track gave, glTF aside: its report (left or
/// re-timed), and when re-timed its new keys, its siblings' and, if asked
/// for, the clock its descendants follow.
pub(super) struct Core {
    pub report: ChannelReport,
    pub out: Option<Track>,
    pub siblings: Vec<Track>,
    pub clock: Option<ClockTable>,
}

/// How the glTF side asks a track to be re-timed.
#[derive(Clone, Copy, Default)]
pub(super) struct Ask {
    /// Its sampler drives another channel too: it is left.
    pub shared: bool,
    /// Keep the clock for descendants.
    pub keep_clock: bool,
    /// An ancestor is animated: a note says the speed is in its parent's
    /// space.
    pub ancestors_animated: bool,
}

/// Re-times `track` (a translation) and, by its clock, `siblings` (each
/// with whether it is a rotation), or leaves it (see the module docs);
/// `rep` is its report so far.
pub(super) fn retime_once(
    track: &Track,
    siblings: &[(&Track, bool)],
    opts: &Options,
    (origin, ask): (&Origin<'_>, Ask),
    mut rep: ChannelReport,
) -> Result<Core, ReparamError> {
    // a channel left: its report, nothing written
    fn left_as(report: ChannelReport) -> Result<Core, ReparamError> {
        Ok(Core {
            report,
            out: None,
            siblings: Vec::new(),
            clock: None,
        })
    }
    let left = |mut rep: ChannelReport, reason: Reason, note: String| {
        rep.leave(reason, note);
        rep.hint = (reason == Reason::Step).then_some(Hint::Spline);
        left_as(rep)
    };
    let kind = match (&opts.spline, track.interpolation) {
        (SplineChoice::Kind(k), _) => k.clone(),
        (SplineChoice::Auto, Interpolation::CubicSpline) => SplineKind::Hermite,
        (SplineChoice::Auto, Interpolation::Linear) => SplineKind::ShapePreserving,
        (SplineChoice::Auto, Interpolation::Step) => {
            let note = "STEP channel left alone".to_string();
            return left(rep, Reason::Step, note);
        }
    };
    if track.len() < 2 {
        return left(rep, Reason::SingleKey, "a single key: left as it is".into());
    }
    if ask.shared {
        let note = "its sampler also drives another channel; left as it is".to_string();
        return left(rep, Reason::SharedSampler, note);
    }
    let Some(points) = track.points() else {
        let note = format!(
            "translation with {} components per key; left as it is",
            track.width
        );
        return left(rep, Reason::Fault, note);
    };
    if points.iter().all(|&p| p == points[0]) {
        let note = "zero length: the node never moves; left as it is".to_string();
        return left(rep, Reason::ZeroLength, note);
    }
    if let Some(note) = jitter(track, &points) {
        return left(rep, Reason::Jitter, note);
    }
    // (24 bytes a key: rebuilt for the miss causes, not held meanwhile)
    drop(points);
    let merged = super::doubled::merge_doubled(track);
    let (track, doubled_note) = match &merged {
        Some((t, note)) => (t, Some(note.clone())),
        None => (track, None),
    };
    let ranges = pieces(track);
    // bounded work: the keys this channel would be given, before any is
    // computed (a clip of a few keys may span 1e30 s)
    let planned: f64 = ranges
        .iter()
        .map(|r| {
            let (a, b) = (track.times[r.start], track.times[r.end - 1]);
            grid_keys(opts.timing, b - a) + r.len() as f64
        })
        .sum();
    if planned > opts.max_keys as f64 {
        let (t0, t1) = track.time_range().unwrap_or((0.0, 0.0));
        let note = format!(
            "would take about {planned:.3e} keys over its {:.3e} s, more than the limit of {} keys per channel; left as it is",
            t1 - t0,
            opts.max_keys
        );
        rep.leave(Reason::Fault, note);
        rep.hint = Some(Hint::MaxKeys);
        return left_as(rep);
    }
    let single = ranges.len() == 1;
    let closed = single && opts.loops && is_loop(track);
    let mut table = ClockTable::default();
    let mut parts: Vec<(PieceOut, Option<Ease>)> = Vec::with_capacity(ranges.len());
    let mut length = 0.0;
    // one piece: the siblings are warped while its warp is alive
    let mut sibling_tracks: Option<Vec<Track>> = None;
    for r in &ranges {
        let input = range_of(track, r.clone());
        let (part, ease) = retime_piece(origin, (&input, closed), &kind, opts, |p, clock| {
            let grid = &p.out.times;
            if single {
                let warped = siblings
                    .iter()
                    .map(|&(s, rotation)| warp_sibling(s, rotation, clock, grid));
                sibling_tracks = Some(warped.collect());
            }
            if !single || ask.keep_clock {
                let (o, pt) = table_of(clock, grid, &input.times);
                table.extend(&o, &pt, grid);
            }
            p
        })?;
        length += part.length;
        parts.push((part, ease));
    }
    // the measured ease: that of the first piece that moves (all are built
    // from one spec; smooth-keys from each piece's own keys)
    let first_ease = parts.iter().find_map(|(_, e)| e.as_ref());
    let constant = first_ease.is_none_or(Ease::is_constant);
    let ease_name = first_ease.map(Ease::name);
    // one track: each piece after a jump starts at the next f32 time
    let mut out = Track {
        times: Vec::new(),
        width: 3,
        interpolation: parts[0].0.out.interpolation,
        values: Vec::new(),
    };
    let per_key = if out.interpolation == Interpolation::CubicSpline {
        9
    } else {
        3
    };
    let keys: usize = parts.iter().map(|(p, _)| p.out.times.len()).sum();
    out.times.reserve_exact(keys);
    out.values.reserve_exact(keys * per_key);
    let mut starts = Vec::with_capacity(parts.len() + 1);
    for (PieceOut { out: part, .. }, _) in &mut parts {
        starts.push(out.times.len());
        for (k, &t) in part.times.iter().enumerate() {
            let t = match out.times.last() {
                Some(&l) if t <= l => f64::from(f32_next(l as f32, true)),
                _ => t,
            };
            out.times.push(t);
            out.values
                .extend_from_slice(&part.values[k * per_key..(k + 1) * per_key]);
        }
        // (copied: its keys are not needed again)
        (part.times, part.values) = (Vec::new(), Vec::new());
    }
    starts.push(out.times.len());
    let mut measured = Measured::default();
    for (j, r) in ranges.iter().enumerate() {
        let input = range_of(track, r.clone());
        let played = range_of(&out, starts[j]..starts[j + 1]);
        let (
            PieceOut {
                holds,
                signs,
                reach,
                ..
            },
            ease,
        ) = &parts[j];
        let reach = reach.as_ref().unwrap_or(&input);
        let input_holds = opts.holds == crate::retime::Holds::Keep;
        measured.add(
            (&input, reach, &played),
            kind.is_interpolating(),
            (ease.as_ref(), signs),
            (holds, input_holds),
        );
    }
    let cuts: Vec<usize> = starts[1..starts.len() - 1].iter().map(|&s| s - 1).collect();
    measured.finish(track, (&out, &cuts));
    let bounds: Vec<(f64, f64)> = parts.iter().filter_map(|(p, _)| p.bound).collect();
    let cusps: usize = parts.iter().map(|(p, _)| p.cusps).sum();
    drop(parts);
    rep.tolerance = bounds.iter().map(|b| b.0).reduce(f64::min);
    rep.path_err = bounds.iter().map(|b| b.1).reduce(f64::max);
    rep.bytes_out = f32_bytes(&out);
    rep.spline = Some(kind.name().to_string());
    rep.length = Some(length);
    rep.status = Status::Retimed;
    rep.ease = ease_name;
    rep.emit = Some(out.interpolation.as_gltf());
    rep.keys_out = out.len();
    rep.speed_dev_after = measured.speed_dev;
    rep.moving_speed_dev_after = measured.moving;
    rep.hold_time = Some(measured.hold_time);
    rep.keys_off = measured.keys_off;
    rep.path_dev = measured.path_dev;
    rep.ease_err = measured.ease_err;
    rep.ease_err_before = measured.ease_err_before;
    // improve clearly, or leave it (a channel with jumps: each piece keeps
    // its duration, so each is judged on its own mean speed)
    let (what, before, after) = if constant && !single {
        let before = ranges
            .iter()
            .filter_map(|r| stats_of(&range_of(track, r.clone())))
            .map(|s| s.moving_speed_dev)
            .reduce(f64::max);
        (
            "off constant speed while moving (the worst piece between jumps)",
            before,
            measured.piece_moving,
        )
    } else if constant {
        (
            "off constant speed while moving",
            rep.moving_speed_dev_before,
            rep.moving_speed_dev_after,
        )
    } else {
        ("off the ease", rep.ease_err_before, rep.ease_err)
    };
    if let Some(after) = after {
        let better = before.is_none_or(|b| after <= b);
        let clear = after <= ACCEPT_WITHIN || before.is_some_and(|b| after * ACCEPT_GAIN <= b);
        if !(better && clear) {
            let before = before.map_or("-".to_string(), |b| format!("{b:.2e}"));
            let why = if better {
                format!("not within {ACCEPT_WITHIN:.0e} nor {ACCEPT_GAIN:.0}× closer")
            } else {
                "worse".to_string()
            };
            let note = format!(
                "the new keys would play {after:.2e} {what}, its input plays {before}: {why}; left as it is"
            );
            let density = (
                track.len(),
                out.len(),
                out.times.last().copied().unwrap_or(0.0),
            );
            let points = track.points().unwrap_or_default();
            let cause = misses(&rep, constant, density, &points).1;
            rep.leave(Reason::NoImprovement, note);
            rep.miss_cause = cause;
            return left_as(rep);
        }
    }
    if let Some(note) = doubled_note {
        rep.notes.push(note);
    }
    if cusps > 0 {
        rep.notes.push(format!(
            "{cusps} near-cusp(s) taken as corners: the direction reverses within a frame's travel, which no CUBICSPLINE interval follows at constant speed, so the path runs straight to the turn's tip and out again"
        ));
    }
    if closed {
        rep.notes.push(
            "closed loop: its last key is its first, so it is fitted across the seam and plays seamlessly when looped (--loop no fits it open)".into(),
        );
    }
    if ask.ancestors_animated {
        rep.notes.push(
            "an ancestor of its node is animated too: its speed is constant in its parent's space, not in the world".into(),
        );
    }
    if let Some(d) = rep.path_dev.filter(|&d| d > PATH_DEV_WARN) {
        rep.notes.push(format!(
            "the new path strays up to {d:.2e} of its length from the keyed one"
        ));
    }
    let density = (
        track.len(),
        out.len(),
        out.times.last().copied().unwrap_or(0.0),
    );
    let points = track.points().unwrap_or_default();
    (rep.missed, rep.miss_cause) = misses(&rep, constant, density, &points);
    if !single {
        // each piece keeps its duration: their speeds differ across a jump
        let speeds: Vec<f64> = (0..ranges.len())
            .filter_map(|j| stats_of(&range_of(&out, starts[j]..starts[j + 1])))
            .filter(|s| s.duration > s.hold_time && s.length > 0.0)
            .map(|s| s.length / (s.duration - s.hold_time))
            .collect();
        let even = rep.missed.iter().any(|m| match *m {
            Miss::Speed { target, .. } => measured.piece_moving.is_some_and(|p| p <= target),
            _ => false,
        });
        if even && speeds.len() > 1 {
            rep.miss_cause = Some(MissCause::Jumps {
                jumps: ranges.len() - 1,
                slowest: speeds.iter().copied().fold(f64::INFINITY, f64::min),
                fastest: speeds.iter().copied().fold(0.0, f64::max),
            });
        }
    }
    let sibling_tracks = match sibling_tracks {
        Some(t) => t,
        None => siblings
            .iter()
            .map(|&(s, rotation)| table.warp(s, rotation))
            .collect(),
    };
    Ok(Core {
        report: rep,
        out: Some(out),
        siblings: sibling_tracks,
        clock: ask.keep_clock.then_some(table),
    })
}

/// Re-times the translation channel of `leader` and its siblings and
/// stages their new keys in `asset`, or leaves them (see the module docs).
pub(super) fn retime_leader(
    asset: &Asset,
    leader: &Leader<'_>,
    all: &[ChannelInfo],
    opts: &Options,
) -> Result<Done, ReparamError> {
    let file = asset.name();
    let info = leader.info;
    let ch = match asset.decode_channel(info) {
        Ok(c) => c,
        Err(e) => return Ok(Done::Left(Box::new(fault_report(info, &e.detail())))),
    };
    let mut rep = base_report(&ch, Some(asset));
    // siblings are decoded (and so checked) whatever happens below
    let mut siblings: Vec<Channel> = Vec::new();
    if opts.siblings == Siblings::Warp {
        for s in &leader.siblings {
            match asset.decode_channel(s) {
                Ok(c) => siblings.push(c),
                Err(e) => {
                    let note = format!(
                        "{} moves with it and is broken: {}; left as it is",
                        s.place(),
                        e.detail()
                    );
                    rep.leave(Reason::Fault, note);
                    return Ok(Done::Left(Box::new(rep)));
                }
            }
        }
    }
    let tracks: Vec<(&Track, bool)> = siblings
        .iter()
        .map(|s| (&s.track, s.info.target == Some(TargetPath::Rotation)))
        .collect();
    let ask = Ask {
        shared: shares_sampler(&ch.info, all),
        keep_clock: leader.keep_clock,
        ancestors_animated: leader.ancestors_animated,
    };
    let core = super::rate::retime_core(
        &ch.track,
        &tracks,
        opts,
        (&Origin::Channel(file, &ch), ask),
        rep,
    )?;
    let Core {
        report: mut rep,
        out,
        siblings: sibling_tracks,
        clock,
    } = core;
    let Some(out) = out else {
        return Ok(Done::Left(Box::new(rep)));
    };
    let times_empty = out.times.is_empty();
    let mut staged = vec![asset.stage_sampler_keys(ch.info.animation, ch.info.sampler, &out)?];
    drop(out);
    debug_assert!(sibling_tracks.iter().all(|t| !t.is_empty()) || times_empty);
    for (sib, track) in siblings.iter().zip(&sibling_tracks) {
        let sib_place = sib.info.place();
        if shares_sampler(&sib.info, all) {
            rep.notes.push(format!(
                "{sib_place}: its sampler also drives another channel; left as it is"
            ));
            continue;
        }
        staged.push(asset.stage_sampler_keys(sib.info.animation, sib.info.sampler, track)?);
        rep.siblings.push(sib_place);
    }
    Ok(Done::Retimed(Box::new(rep), staged, clock))
}

/// [`super::rate::retime_core`] for a track outside any asset (see
/// [`super::retime_track`]).
pub(super) fn retime_alone(
    track: &Track,
    siblings: &[(&Track, bool)],
    opts: &Options,
) -> Result<Core, ReparamError> {
    super::rate::retime_core(
        track,
        siblings,
        opts,
        (&Origin::Track, Ask::default()),
        track_report(track),
    )
}
