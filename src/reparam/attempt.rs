//! One attempt at re-timing a translation track with its options: the
//! passes in order ([`select`](super::select), [`retime`](super::retime)
//! per piece, the measures, [`accept`](super::accept)), giving an
//! [`Outcome`].

use super::accept::{accept, Before};
use super::measure::{stats_of, Measured, PieceKeys};
use super::outcome::{Clock, Left, Outcome, Retiming, Tried};
use super::pace::{is_paced, pace, retime_paced, Unpaced};
use super::report::{misses, Figures, Miss, MissCause, Reason};
use super::retime::{warp_piece, Origin, Piece, PieceMap, Warped};
use super::select::{range_of, select, Leave, Selected};
use super::{Options, ReparamError};
use crate::ease::Ease;
use crate::numeric::f32::f32_next;
use crate::retime::{Holds, KeyTable, TimeMap};
use crate::siblings::warp_sibling;
use crate::track::{Interpolation, TargetPath, Track};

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

/// A sibling to re-time by the translation's clock: its keys and how they
/// play (`None`: a pointer's property).
pub(super) type Sibling<'a> = (&'a Track, Option<TargetPath>);

/// The table of `map` for followers: its own table for the translation's
/// keys; for the warp itself, the warp at every output key time (`grid`)
/// and at every input key time, where it may kink.
fn table_of(map: &PieceMap, grid: &[f64], input_times: &[f64]) -> KeyTable {
    match map {
        PieceMap::Keys(k) => k.clone(),
        PieceMap::Warp(_) => {
            let mut pairs: Vec<(f64, f64)> = grid
                .iter()
                .map(|&tau| (tau, map.original_time(tau)))
                .chain(input_times.iter().map(|&t| (map.output_time(t), t)))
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
            KeyTable::new(output, path)
        }
    }
}

/// The pieces of a selected track re-timed, the siblings warped while
/// a single piece's map is alive, and the clock for followers.
struct Retimed {
    parts: Vec<Piece>,
    siblings: Option<Vec<Track>>,
    clock: Clock,
}

/// Every piece's warp and output start.
type Pieces = (Vec<Warped>, Vec<f64>);

/// The warp of every piece of `sel`, paced ([`pace`]), with each
/// piece's output start; or why the track is left.
fn warp_pieces(
    sel: &Selected<'_>,
    opts: &Options,
    origin: &Origin<'_>,
) -> Result<Result<Pieces, Leave>, ReparamError> {
    let mut warps = Vec::with_capacity(sel.ranges.len());
    for r in &sel.ranges {
        let input = sel.piece(r);
        warps.push(warp_piece(origin, (&input, sel.closed), &sel.kind, opts)?);
    }
    match pace(sel, &mut warps, opts) {
        Ok(starts) => Ok(Ok((warps, starts))),
        Err(Unpaced::Leave(leave)) => Ok(Err(leave)),
        Err(Unpaced::Warp(e)) => Err(origin.keys(Box::new(e))),
    }
}

/// Re-times every piece of `sel` from its warp and start; the siblings
/// follow a single piece's own map, several pieces' joined clock (built
/// when asked for or needed).
fn retime_pieces(
    sel: &Selected<'_>,
    (warps, starts): Pieces,
    siblings: &[Sibling<'_>],
    (opts, ask): (&Options, Ask),
) -> Retimed {
    let single = sel.ranges.len() == 1;
    let mut done = Retimed {
        parts: Vec::with_capacity(sel.ranges.len()),
        siblings: None,
        clock: Clock::default(),
    };
    for ((r, warped), start) in sel.ranges.iter().zip(warps).zip(starts) {
        let input = sel.piece(r);
        // at a speed, a piece starts where the one before ended as played
        let start = match done.parts.last().and_then(|p| p.out.times.last()) {
            Some(&end) if opts.speed.is_some() => end,
            _ => start,
        };
        let mut part = retime_paced(&input, warped, start, opts);
        let map = part.map.take().expect("a piece's map");
        let grid = &part.out.times;
        if single {
            let warped = siblings
                .iter()
                .map(|&(s, target)| warp_sibling(s, target, &map, grid));
            done.siblings = Some(warped.collect());
        }
        if !single || ask.keep_clock {
            done.clock.extend(&table_of(&map, grid, &input.times), grid);
        }
        drop(map);
        done.parts.push(part);
    }
    done
}

/// The pieces' keys as one track, each piece after a jump starting at the
/// next f32 time; and where each piece starts in it.
fn join(parts: &mut [Piece]) -> (Track, Vec<usize>) {
    let interpolation = parts[0].out.interpolation;
    let per_key = if interpolation == Interpolation::CubicSpline {
        9
    } else {
        3
    };
    let keys: usize = parts.iter().map(|p| p.out.times.len()).sum();
    let mut out = Track {
        times: Vec::with_capacity(keys),
        width: 3,
        interpolation,
        values: Vec::with_capacity(keys * per_key),
    };
    let mut starts = Vec::with_capacity(parts.len() + 1);
    for part in parts.iter_mut() {
        starts.push(out.times.len());
        for (k, &t) in part.out.times.iter().enumerate() {
            let t = match out.times.last() {
                Some(&l) if t <= l => f64::from(f32_next(l as f32, true)),
                _ => t,
            };
            out.times.push(t);
            out.values
                .extend_from_slice(&part.out.values[k * per_key..(k + 1) * per_key]);
        }
        // (copied: its keys are not needed again)
        (part.out.times, part.out.values) = (Vec::new(), Vec::new());
    }
    starts.push(out.times.len());
    (out, starts)
}

/// The measures of `out` (its pieces from `starts`) against `sel`'s track.
fn measure(
    sel: &Selected<'_>,
    parts: &[Piece],
    (out, starts): (&Track, &[usize]),
    opts: &Options,
) -> Measured {
    let mut measured = Measured::default();
    for (j, r) in sel.ranges.iter().enumerate() {
        let input = sel.piece(r);
        let played = range_of(out, starts[j]..starts[j + 1]);
        let part = &parts[j];
        measured.add(PieceKeys {
            input: &input,
            reach: part.reach.as_ref().unwrap_or(&input),
            out: &played,
            interpolating: sel.kind.is_interpolating(),
            ease: part.ease.as_ref(),
            signs: &part.signs,
            holds: &part.holds,
            input_holds: opts.holds == Holds::Keep,
        });
    }
    let cuts: Vec<usize> = starts[1..starts.len() - 1].iter().map(|&s| s - 1).collect();
    measured.finish(&sel.track, (out, &cuts));
    measured
}

/// The notes of a re-timed track, in the order the report gives them.
fn notes(
    sel: &Selected<'_>,
    parts: &[Piece],
    ask: Ask,
    (path_dev, warn): (Option<f64>, f64),
) -> Vec<String> {
    let mut notes = Vec::new();
    if let Some(note) = &sel.doubled {
        notes.push(note.clone());
    }
    let cusps: usize = parts.iter().map(|p| p.cusps).sum();
    if cusps > 0 {
        notes.push(format!(
            "{cusps} near-cusp(s) taken as corners: the direction reverses within a frame's travel, which no CUBICSPLINE interval follows at constant speed, so the path runs straight to the turn's tip and out again"
        ));
    }
    if sel.closed {
        notes.push(
            "closed loop: its last key is its first, so it is fitted across the seam and plays seamlessly when looped (--loop no fits it open)".into(),
        );
    }
    if ask.ancestors_animated {
        notes.push(
            "an ancestor of its node is animated too: its speed is constant in its parent's space, not in the world".into(),
        );
    }
    if let Some(d) = path_dev.filter(|&d| d > warn) {
        notes.push(format!(
            "the new path strays up to {d:.2e} of its length from the keyed one"
        ));
    }
    notes
}

/// For a channel with cuts whose pieces each play within the speed target
/// but not at one speed: the cause of its speed miss.
fn cut_cause(
    r: &Retiming,
    (out, starts): (&Track, &[usize]),
    piece_moving: Option<f64>,
) -> Option<MissCause> {
    let pieces = starts.len() - 1;
    let speeds: Vec<f64> = (0..pieces)
        .filter_map(|j| stats_of(&range_of(out, starts[j]..starts[j + 1])))
        .filter(|s| s.duration > s.hold_time && s.length > 0.0)
        .map(|s| s.length / (s.duration - s.hold_time))
        .collect();
    let even = r.missed.iter().any(|m| match *m {
        Miss::Speed { target, .. } => piece_moving.is_some_and(|p| p <= target),
        _ => false,
    });
    (even && speeds.len() > 1).then(|| MissCause::Jumps {
        jumps: pieces - 1,
        slowest: speeds.iter().copied().fold(f64::INFINITY, f64::min),
        fastest: speeds.iter().copied().fold(0.0, f64::max),
    })
}

/// The retiming of `sel` from its pieces and their keys joined in `out`.
fn retiming(sel: &Selected<'_>, parts: &[Piece], out: Track, measured: Measured) -> Retiming {
    let bounds: Vec<(f64, f64)> = parts.iter().filter_map(|p| p.bound).collect();
    Retiming {
        spline: sel.kind.name(),
        length: parts.iter().map(|p| p.length).sum(),
        // the measured ease: that of the first piece that moves (all are
        // built from one spec; smooth-keys from each piece's own keys)
        ease: first_ease(parts).map(Ease::name),
        measured,
        tolerance: bounds.iter().map(|b| b.0).reduce(f64::min),
        path_err: bounds.iter().map(|b| b.1).reduce(f64::max),
        notes: Vec::new(),
        missed: Vec::new(),
        cause: None,
        siblings: Vec::new(),
        clock: None,
        duration: None,
        world_out: None,
        out,
    }
}

/// The ease of the first piece that moves.
fn first_ease(parts: &[Piece]) -> Option<&Ease> {
    parts.iter().find_map(|p| p.ease.as_ref())
}

/// The targets `r` misses and their likely cause (`track`: the input).
fn shortfall(
    r: &Retiming,
    (sel, track): (&Selected<'_>, &Track),
    constant: bool,
    opts: &Options,
) -> (Vec<Miss>, Option<MissCause>) {
    let figures = Figures {
        cubic: r.out.interpolation == Interpolation::CubicSpline,
        moving: r.measured.moving,
        keys_off: r.measured.keys_off,
        ease_err: r.measured.ease_err,
        path_err: r.path_err,
        tolerance: r.tolerance,
        length: Some(r.length),
        duration: r
            .duration
            .unwrap_or_else(|| track.time_range().map_or(0.0, |(a, b)| b - a)),
    };
    let density = (
        sel.track.len(),
        r.out.len(),
        r.out.times.last().copied().unwrap_or(0.0),
    );
    let points = sel.track.points().unwrap_or_default();
    misses(&figures, constant, density, (&points, &opts.targets))
}

/// What the input played, to judge `sel`'s output by: its moving
/// speed_dev `moving` and, with cuts, the worst piece's of input and
/// output.
fn before_of(sel: &Selected<'_>, m: &Measured, constant: bool, moving: Option<f64>) -> Before {
    let pieces = (sel.ranges.len() > 1).then(|| {
        let worst = sel
            .ranges
            .iter()
            .filter_map(|g| stats_of(&sel.piece(g)))
            .map(|s| s.moving_speed_dev)
            .reduce(f64::max);
        (worst, m.piece_moving)
    });
    Before {
        constant,
        pieces,
        moving,
    }
}

/// `r` left for no improvement, with `note` and the `cause` of its
/// shortfall.
fn left_for(r: &Retiming, note: String, cause: Option<MissCause>) -> Outcome {
    let tried = Tried {
        spline: r.spline,
        length: r.length,
        ease: r.ease.clone(),
        ease_err_before: r.measured.ease_err_before,
    };
    let leave = Leave {
        reason: Reason::NoImprovement,
        note,
        hint: None,
    };
    Outcome::Left(Box::new(Left {
        leave,
        cause,
        tried: Some(tried),
    }))
}

/// Re-times `track` (a translation; `before` its input's moving speed_dev)
/// and, by its clock, `siblings`, or leaves it (see the module docs).
pub(super) fn attempt(
    track: &Track,
    siblings: &[Sibling<'_>],
    opts: &Options,
    (origin, ask): (&Origin<'_>, Ask),
    before: Option<f64>,
) -> Result<Outcome, ReparamError> {
    let sel = match select(track, opts, ask.shared) {
        Ok(s) => s,
        Err(leave) => return Ok(Outcome::left(leave)),
    };
    let pieces = match warp_pieces(&sel, opts, origin)? {
        Ok(p) => p,
        Err(leave) => return Ok(Outcome::left(leave)),
    };
    let Retimed {
        mut parts,
        siblings: warped,
        clock,
    } = retime_pieces(&sel, pieces, siblings, (opts, ask));
    let constant = first_ease(&parts).is_none_or(Ease::is_constant);
    let (out, starts) = join(&mut parts);
    let measured = measure(&sel, &parts, (&out, &starts), opts);
    let mut r = retiming(&sel, &parts, out, measured);
    if is_paced(opts) {
        r.duration = r.out.time_range().map(|(a, b)| b - a);
    }
    let (missed, cause) = shortfall(&r, (&sel, track), constant, opts);
    let judged = before_of(&sel, &r.measured, constant, before);
    if let Some(note) = accept(&judged, &r, &opts.targets) {
        return Ok(left_for(&r, note, cause));
    }
    r.notes = notes(
        &sel,
        &parts,
        ask,
        (r.measured.path_dev, opts.targets.path_dev_warn),
    );
    r.notes.extend(super::pace::note(&sel.track, &r.out, opts));
    (r.missed, r.cause) = (missed, cause);
    if sel.ranges.len() > 1 {
        if let Some(c) = cut_cause(&r, (&r.out, &starts), r.measured.piece_moving) {
            r.cause = Some(c);
        }
    }
    r.siblings = match warped {
        Some(t) => t,
        None => siblings
            .iter()
            .map(|&(s, target)| clock.warp(s, target))
            .collect(),
    };
    r.clock = ask.keep_clock.then_some(clock);
    Ok(Outcome::Retimed(Box::new(r)))
}
