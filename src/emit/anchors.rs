//! The fixed keys of LINEAR emission and their kinds: the keys that sit at
//! given points of the path, between which the other keys are placed.
//!
//! They are the ends, the corners (where the direction jumps), the two
//! ends of every hold, the apex of every sharp turn or loop (a point
//! LINEAR timing chooses: only a key there keeps the played path on the
//! turn) and every input key the polyline would otherwise miss by too much
//! (a knot: a chord cuts across a tight turn by its sagitta, curvature ×
//! chord² / 8). Between two fixed keys lies a *stretch*. A fixed key's
//! position is given; its output time is set by LINEAR timing and then
//! rounded to f32 ([`round_times`]).
//!
//! A leaf module: it imports nothing from the other stages.

use crate::curve::{CubicPath, Curve};
use crate::numeric::f32::{f32_next, f32_round, f32_round3};
use crate::retime::TimeWarp;
use glam::DVec3;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Kind {
    /// First or last key of the channel.
    End,
    /// A corner of the path.
    Corner,
    /// The apex of a sharp turn or loop: a point of the curve chosen by
    /// emission, which may move along the curve by a hair (see
    /// `stretches`).
    Apex,
    /// The object stops here (a hold begins).
    HoldStart,
    /// The object starts again (a hold ends); `hold` is its duration.
    HoldEnd,
    /// The curve's point at an input key that the polyline would otherwise
    /// miss by more than `KNOT_OFF_REL` of the length.
    Knot,
    /// Where the ease needs a key for its distance to be followed (keys
    /// for a stated bound only: the grid follows the ease otherwise).
    Ease,
}

#[derive(Debug, Clone, Copy)]
pub(super) struct Fixed {
    pub kind: Kind,
    /// Path (original) time, seconds.
    pub t: f64,
    /// Position as written (f32-exact).
    pub p: DVec3,
    /// Output time on the arc-length warp, seconds.
    pub base: f64,
    /// Output time of the key (f32-exact), seconds.
    pub tau: f64,
    /// Duration of the hold that ends here (hold ends only), seconds.
    pub hold: f64,
    /// Eased distance at which the march reaches the key (polyline length
    /// up to it over the ratio ρ), scene units.
    pub label: f64,
}

impl Fixed {
    /// A fixed key of `kind` at path time `t` of `path`, at output time
    /// `base` on the arc-length warp (its time `tau` rounded from it), not
    /// yet reached by a march.
    pub(super) fn at(path: &CubicPath, kind: Kind, t: f64, base: f64, hold: f64) -> Fixed {
        Fixed {
            kind,
            t,
            p: f32_round3(path.position(t)),
            base,
            tau: f32_round(base),
            hold,
            label: f64::NAN,
        }
    }

    /// A fixed key at the apex at path time `t`, not yet timed.
    pub(super) fn apex(path: &CubicPath, warp: &TimeWarp, t: f64) -> Fixed {
        Fixed {
            kind: Kind::Apex,
            t,
            p: f32_round3(path.position(t)),
            base: warp.output_time(t),
            tau: f64::NAN,
            hold: 0.0,
            label: f64::NAN,
        }
    }
}

/// True when the stretch from `a` to `b` is a hold (the object stands
/// still at `a`'s point).
pub(super) fn is_hold(a: &Fixed, b: &Fixed) -> bool {
    a.kind == Kind::HoldStart || b.kind == Kind::HoldEnd
}

/// (output time, path time) of `warp`'s corners strictly inside its
/// domain, one output time each; a corner that lands on a hold's end is
/// that key.
fn corners(warp: &TimeWarp) -> Vec<(f64, f64)> {
    let (t0, t1) = warp.domain();
    let holds = warp.holds();
    let mut corners: Vec<(f64, f64)> = warp
        .corners()
        .iter()
        .map(|&t| (warp.output_time(t), t))
        .filter(|&(tau, _)| {
            tau > t0
                && tau < t1
                && !holds
                    .iter()
                    .any(|hd| tau == hd.start || tau == hd.start + hd.duration)
        })
        .collect();
    corners.dedup_by(|x, y| x.0 == y.0);
    corners
}

/// The fixed points of `warp`'s path: ends, corners and hold ends, sorted.
pub(super) fn initial_fixed(path: &CubicPath, warp: &TimeWarp) -> Vec<Fixed> {
    let (t0, t1) = warp.domain();
    let (p0, p1) = path.domain();
    let at = |kind, t: f64, base: f64, hold| Fixed::at(path, kind, t, base, hold);
    let mut out = vec![at(Kind::End, p0, t0, 0.0)];
    let holds = warp.holds();
    let corners = corners(warp);
    let (mut h, mut c) = (0, 0);
    loop {
        let next_hold = holds.get(h).map(|hd| hd.start);
        let next_corner = corners.get(c).map(|x| x.0);
        match (next_hold, next_corner) {
            (Some(hs), nc) if nc.is_none_or(|x| hs <= x) => {
                let hd = holds[h];
                if hd.start > t0 {
                    out.push(at(Kind::HoldStart, hd.original_start, hd.start, 0.0));
                }
                let end = hd.start + hd.duration;
                if end < t1 {
                    out.push(at(
                        Kind::HoldEnd,
                        hd.original_start + hd.duration,
                        end,
                        hd.duration,
                    ));
                }
                h += 1;
            }
            (_, Some(_)) => {
                let (tau, t) = corners[c];
                out.push(at(Kind::Corner, t, tau, 0.0));
                c += 1;
            }
            _ => break,
        }
    }
    out.push(at(Kind::End, p1, t1, 0.0));
    out.retain(|f| f.base >= t0 && f.base <= t1);
    make_increasing(&mut out, t1);
    out
}

/// The fixed keys `base` with a [`Kind::Knot`] at each path time of
/// `knots` that is not already a fixed key or inside a hold, sorted and
/// strictly increasing as f32.
pub(super) fn with_knots(
    path: &CubicPath,
    warp: &TimeWarp,
    base: &[Fixed],
    knots: &[f64],
) -> Vec<Fixed> {
    let mut out = base.to_vec();
    if knots.is_empty() {
        return out;
    }
    for &t in knots {
        let j = out.partition_point(|f| f.t < t);
        let inside = j == 0
            || j >= out.len()
            || out[j].t == t
            || out[j - 1].kind == Kind::HoldStart
            || out[j].kind == Kind::HoldEnd;
        if !inside {
            out.insert(j, Fixed::at(path, Kind::Knot, t, warp.output_time(t), 0.0));
        }
    }
    let (_, t1) = warp.domain();
    make_increasing(&mut out, t1);
    out
}

/// Rounds the fixed keys' times (as the march set them) to f32, a hold
/// keeping its duration, strictly increasing and the last at `t1`.
pub(super) fn round_times(fixed: &mut Vec<Fixed>, t1: f64) {
    for j in 1..fixed.len() - 1 {
        let tau = match fixed[j].kind {
            Kind::HoldEnd => fixed[j - 1].tau + fixed[j].hold,
            _ => fixed[j].tau,
        };
        fixed[j].tau = f32_round(tau);
    }
    make_increasing(fixed, t1);
}

/// Makes the fixed keys' times strictly increasing as f32 (a key that
/// rounds onto the one before moves one f32 step later), the last kept at
/// `t1`; keys that cannot fit before `t1` are dropped.
fn make_increasing(fixed: &mut Vec<Fixed>, t1: f64) {
    for i in 1..fixed.len() {
        if fixed[i].tau <= fixed[i - 1].tau {
            fixed[i].tau = f64::from(f32_next(fixed[i - 1].tau as f32, true));
        }
    }
    let n = fixed.len();
    let t1 = f32_round(t1);
    if n >= 2 {
        fixed[n - 1].tau = t1;
        let last = fixed[n - 1];
        fixed.truncate(n - 1);
        fixed.retain(|f| f.tau < t1);
        fixed.push(last);
    }
}
