//! The `retime` pass: one piece of a channel (the keys between two cuts)
//! fitted, measured by arc length, warped by the ease and emitted as new
//! keys, with what the measures and the followers need of it.

use super::{Options, ReparamError};
use crate::arclen::ArcLengthMap;
use crate::curve::{CubicPath, Curve, Keys, SplineKind};
use crate::ease::Ease;
use crate::emit::{backtrack_path_err, cubic_path_err, emit_keys_within, tolerance};
use crate::geometry::{one_sided_direction, Side};
use crate::gltf_io::Channel;
use crate::metrics::path_err;
use crate::numeric::f32::f32_round;
use crate::retime::{moving_clock_keys, Hold, KeyTable, TimeMap, TimeWarp};
use crate::track::{Interpolation, Track};
use glam::DVec3;

/// Where a track being re-timed comes from, for its errors.
pub(super) enum Origin<'a> {
    /// A channel of the asset `file`.
    Channel(&'a str, &'a Channel),
    /// A track given on its own ([`super::retime_track`]).
    Track,
}

impl Origin<'_> {
    /// The error for keys that cannot be re-timed.
    pub(super) fn keys(&self, source: super::TrackError) -> ReparamError {
        match self {
            Origin::Channel(file, ch) => ReparamError::Keys {
                file: file.to_string(),
                place: ch.info.place(),
                accessor: ch.output_accessor,
                source,
            },
            Origin::Track => ReparamError::Track(source),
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
            Origin::Track => ReparamError::Track(Box::new(source)),
        }
    }
}

/// The time map a piece's followers play by: the warp itself, or the
/// translation's LINEAR keys where they sit off it.
pub(super) enum PieceMap {
    Warp(Box<TimeWarp>),
    Keys(KeyTable),
}

impl TimeMap for PieceMap {
    fn original_time(&self, tau: f64) -> f64 {
        match self {
            PieceMap::Warp(w) => w.original_time(tau),
            PieceMap::Keys(k) => k.original_time(tau),
        }
    }
    fn output_time(&self, t: f64) -> f64 {
        match self {
            PieceMap::Warp(w) => w.output_time(t),
            PieceMap::Keys(k) => k.output_time(t),
        }
    }
}

/// One piece re-timed.
pub(super) struct Piece {
    /// Its output keys.
    pub out: Track,
    /// The fitted length, scene units.
    pub length: f64,
    /// The holds its warp kept (output seconds, start and end).
    pub holds: Vec<(f64, f64)>,
    /// Under a stated bound: (the bound, path_err), scene units.
    pub bound: Option<(f64, f64)>,
    /// Under an ease that backs up, each key interval's direction along
    /// the path (−1 backwards); empty otherwise.
    pub signs: Vec<f64>,
    /// Under an ease that leaves [0, 1], the input with its ends extended
    /// along the path's end tangents as far as the ease takes the object:
    /// the shape its output is measured against (path_dev).
    pub reach: Option<Track>,
    /// Near-cusps that CUBICSPLINE output takes as corners.
    pub cusps: usize,
    /// The ease built for it; `None` for a piece that stands still.
    pub ease: Option<Ease>,
    /// What its followers play by (dropped once they are warped).
    pub map: Option<PieceMap>,
}

/// A piece of one key, or of zero length, written as it stands (one key,
/// or a hold of two) from output time `start`, with no ease.
fn standing(piece: &Track, point: DVec3, cubic: bool, start: f64) -> Piece {
    let (p0, p1) = piece.time_range().expect("a piece has keys");
    let (t0, t1) = (start, start + (p1 - p0));
    let times: Vec<f64> = if piece.len() < 2 {
        vec![f32_round(t0)]
    } else {
        vec![f32_round(t0), f32_round(t1)]
    };
    let mut values = Vec::new();
    for _ in &times {
        if cubic {
            values.extend([0.0; 3]);
        }
        values.extend([point.x, point.y, point.z].map(f32_round));
        if cubic {
            values.extend([0.0; 3]);
        }
    }
    let path_times = if start == p0 {
        times.clone()
    } else {
        times.iter().map(|&t| t - start + p0).collect()
    };
    let map = PieceMap::Keys(KeyTable::new(times.clone(), path_times));
    let interpolation = if cubic {
        Interpolation::CubicSpline
    } else {
        Interpolation::Linear
    };
    Piece {
        out: Track {
            times,
            width: 3,
            interpolation,
            values,
        },
        length: 0.0,
        holds: vec![(t0, t1)],
        bound: None,
        signs: Vec::new(),
        reach: None,
        cusps: 0,
        ease: None,
        map: Some(map),
    }
}

/// The warp of `piece` for `opts`: its path fitted (as a loop when
/// `closed`), near-cusps taken as corners for CUBICSPLINE output, measured
/// and warped by the ease; and how many near-cusps were.
fn warp_of(
    origin: &Origin<'_>,
    (piece, closed): (&Track, bool),
    kind: &SplineKind,
    opts: &Options,
) -> Result<(TimeWarp, usize), ReparamError> {
    let points = piece.points().expect("a translation track");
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
    let path = fitted.map_err(|e| origin.keys(Box::new(e)))?;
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
    let cubic = opts.emit == Interpolation::CubicSpline;
    let cornered = (cubic && ease.is_constant())
        .then(|| {
            let (t0, t1) = path.domain();
            let duration = duration_of(map.total(), opts).unwrap_or(t1 - t0);
            crate::emit::frame_travel(map.total(), duration, opts.timing)
        })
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
    let warp = TimeWarp::new(path, map, ease, opts.holds).map_err(|e| origin.keys(Box::new(e)))?;
    Ok((warp, cusps))
}

/// A piece fitted, measured and warped, ready to emit: its warp and how
/// many near-cusps were taken as corners; `None` for a piece that stands
/// still (one key, or zero length).
pub(super) type Warped = Option<(TimeWarp, usize)>;

/// The warp of one piece (keys between jumps; `closed`: a loop) as
/// `kind` for `opts`, or `None` when it stands still.
pub(super) fn warp_piece(
    origin: &Origin<'_>,
    (piece, closed): (&Track, bool),
    kind: &SplineKind,
    opts: &Options,
) -> Result<Warped, ReparamError> {
    let points = piece.points().expect("a translation track");
    if piece.len() < 2 || points.iter().all(|&p| p == points[0]) {
        return Ok(None);
    }
    drop(points);
    warp_of(origin, (piece, closed), kind, opts).map(Some)
}

/// Re-times one piece from its warp ([`warp_piece`]) for `opts`; a piece
/// that stands still is written from output time `start`.
pub(super) fn retime(piece: &Track, warped: Warped, start: f64, opts: &Options) -> Piece {
    let Some((warp, cusps)) = warped else {
        let points = piece.points().expect("a translation track");
        let cubic = opts.emit == Interpolation::CubicSpline;
        return standing(piece, points[0], cubic, start);
    };
    let path = warp.path();
    let asked = (opts.timing, opts.emit, opts.max_keys);
    let (out, path_times) = emit_keys_within(path, &warp, asked, &opts.targets);
    let bound = tolerance(path, opts.timing).map(|d| {
        let err = match &path_times {
            _ if warp.backs_up() => Some(backtrack_path_err(path, &warp, &out, d)),
            Some(pt) => path_err(path, &out, pt, d),
            None => Some(cubic_path_err(path, &warp, &out, d)),
        };
        (d, err.unwrap_or(f64::INFINITY))
    });
    let length = warp.map().total();
    let (signs, reach) = backing_up(piece, &warp, &out);
    let holds = match &path_times {
        Some(pt) => held_intervals(&out, pt, warp.holds()),
        None => warp
            .holds()
            .iter()
            .map(|h| (h.start, h.start + h.duration))
            .collect(),
    };
    let ease = Some(warp.ease().clone());
    // the siblings follow the translation's keys where they sit off the
    // warp (LINEAR), as long as those move forward along the path
    let map = match path_times {
        Some(pt) if pt.windows(2).all(|w| w[1] >= w[0]) => {
            PieceMap::Keys(KeyTable::new(out.times.clone(), pt))
        }
        _ => PieceMap::Warp(Box::new(warp)),
    };
    Piece {
        out,
        length,
        holds,
        bound,
        signs,
        reach,
        cusps,
        ease,
        map: Some(map),
    }
}

/// Under an ease that backs up: each key interval's direction along the
/// path (its keys sit at the eased distance of their times), and the
/// input extended as far past its ends as the output goes ([`extended`]).
fn backing_up(piece: &Track, warp: &TimeWarp, out: &Track) -> (Vec<f64>, Option<Track>) {
    if !warp.backs_up() {
        return (Vec::new(), None);
    }
    let signs = out
        .times
        .windows(2)
        .map(|w| (warp.distance(w[1]) - warp.distance(w[0])).signum())
        .collect();
    let length = warp.length();
    let sigma = out.times.iter().map(|&t| warp.distance(t));
    let (lo, hi) = sigma.fold((0.0f64, length), |(a, b), s| (a.min(s), b.max(s)));
    (
        signs,
        Some(extended(piece, warp.path(), (-lo, hi - length))),
    )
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

/// The duration (seconds, holds aside) a path of `length` scene units
/// takes under `opts`' pace, `None` when it keeps its own.
pub(super) fn duration_of(length: f64, opts: &Options) -> Option<f64> {
    match (opts.speed, opts.duration) {
        (Some(v), _) => Some(length / v),
        (None, d) => d,
    }
}
