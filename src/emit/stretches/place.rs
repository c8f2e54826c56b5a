//! Chord-equalized placement of the keys of one moving stretch, by
//! shooting.
//!
//! Given the stretch's fixed end points `P(t_a)`, `P(t_b)` on the path and
//! the target distance of every key interval `Δσ_k`, the inner keys are
//! placed so that every chord is `ρ·Δσ_k`, with one ratio `ρ` (polyline
//! length over target length, just below 1) for the whole stretch.
//!
//! For a trial `ρ` the keys are *marched* from `P(t_a)`: key `k+1` is the
//! first point after key `k` whose distance from it is `ρ·Δσ_k` (one
//! safeguarded Newton solve, `chord::next_point`). The miss at the far end,
//! `h(ρ) = ρ·Δσ_last − |P(t_b) − P_last|`, increases with `ρ` (a longer
//! chord moves every key forward), with slope close to the stretch's
//! target length; `ρ` is found by bracketed Newton steps on `h` with the
//! slope each march gives by forward sensitivity (see [`march`]), or the
//! secant (a shooting method, e.g. Stoer & Bulirsch, *Introduction to
//! Numerical Analysis*, §7.3). The march is stable: a small change of one
//! key moves the next by a factor close to the ratio of the path's speeds
//! there.

use super::super::chord::{next_point, Cursor, Hit};
use super::APEX_REACH;
use crate::curve::CubicPath;
use glam::DVec3;

/// A stretch counts as closed when its last chord is within this fraction
/// of its target (dimensionless; f32 positions alone leave about 1e-6).
const CLOSE_REL_TOL: f64 = 1e-8;

/// The closing's own rounding floor: this many f64 epsilons of the ends'
/// largest coordinate (scene units per unit of coordinate).
const CLOSE_FLOOR_EPS: f64 = 64.0 * f64::EPSILON;

/// The march's slope of the miss is used for a Newton step only within
/// this factor of the stretch's target length, the slope on a straight
/// path (dimensionless).
const SLOPE_TRUST: f64 = 1.5;

/// With the root bracketed on one side only, the next trial goes past that
/// end by twice its distance from 1, and at least twice this (a ratio).
const MIN_REACH: f64 = 1e-3;

/// Largest number of trial ratios for one stretch.
const MAX_SHOTS: usize = 60;

/// An apex end moved by [`march_to`] must leave the last chord within this
/// fraction of its target (dimensionless): a hairpin's distance may peak
/// below it.
const APEX_CHORD_REL: f64 = 1e-9;

/// One stretch to place: path times and positions of its fixed ends and
/// the target distance of each key interval (`dsig.len()` intervals,
/// `dsig.len() + 1` keys).
pub(super) struct Stretch<'a> {
    pub t_a: f64,
    pub t_b: f64,
    pub p_a: DVec3,
    pub p_b: DVec3,
    pub dsig: &'a [f64],
}

/// Marches the keys of `st` for the ratio `rho` into `times`/`points` (ends
/// included); returns the miss `h(ρ)` (+∞ when the march reaches the far
/// end before the last interval) and its slope `h′(ρ)` (NaN where it is
/// not known). `guess` holds the previous march's times (or is empty): key
/// `k+1` starts from it, shifted by how far key `k` moved.
///
/// The slope comes from the march's forward sensitivity: differentiating
/// `|P(t_{k+1}) − P(t_k)| = ρ·Δσ_k` gives
/// `t′_{k+1} = (Δσ_k + (d̂·v_k) t′_k) / (d̂·v_{k+1})` (`d̂` the chord's unit
/// vector, `v` the path's velocity, `t′_0 = 0`), and
/// `h′ = Δσ_last + (ê·v_last) t′_last` for the last chord `ê`: a Newton
/// step on `h` without another march.
fn march(
    cur: &mut Cursor<'_>,
    st: &Stretch<'_>,
    rho: f64,
    guess: &[f64],
    times: &mut Vec<f64>,
    points: &mut Vec<DVec3>,
) -> (f64, f64) {
    let m = st.dsig.len();
    times.clear();
    points.clear();
    times.push(st.t_a);
    points.push(st.p_a);
    let mut dt_prev = 0.0;
    let mut c_prev = 0.0;
    // dt_k/dρ and the path's velocity at key k
    let (mut sens, mut v_k) = (0.0, DVec3::ZERO);
    for k in 0..m - 1 {
        let (t_k, p_k) = (times[k], points[k]);
        let c = rho * st.dsig[k];
        let dt_guess = if guess.len() == m + 1 && guess[k + 1] > t_k {
            // where the key was before: the root next to it, so a march
            // follows the same branch where the distance from the key
            // before barely grows (the path curls round a tight bend)
            guess[k + 1] - t_k
        } else if c_prev > 0.0 && dt_prev > 0.0 {
            dt_prev * c / c_prev
        } else {
            0.0 // next_point starts from the local speed
        };
        let Some(Hit { t, p, v }) = next_point(cur, t_k, p_k, c, dt_guess, st.t_b) else {
            return (f64::INFINITY, f64::NAN);
        };
        if c > 0.0 {
            (dt_prev, c_prev) = (t - t_k, c);
        }
        let d = p - p_k;
        sens = (st.dsig[k] * d.length() + d.dot(v_k) * sens) / d.dot(v);
        v_k = v;
        times.push(t);
        points.push(p);
    }
    times.push(st.t_b);
    points.push(st.p_b);
    let e = st.p_b - points[m - 1];
    let (last, miss) = (e.length(), rho * st.dsig[m - 1]);
    let slope = st.dsig[m - 1]
        + if last > 0.0 {
            e.dot(v_k) / last * sens
        } else {
            f64::NAN
        };
    (miss - last, slope)
}

/// The keys of a placed stretch, ends included.
pub(super) struct Placed {
    /// Path times, seconds.
    pub times: Vec<f64>,
    /// Positions on the path (not rounded).
    pub points: Vec<DVec3>,
}

/// The ratios tried whose miss was below zero (`lo`) and above (`hi`), the
/// last of each.
#[derive(Default)]
struct Bracket {
    lo: Option<f64>,
    hi: Option<f64>,
}

impl Bracket {
    fn record(&mut self, rho: f64, h: f64) {
        if h < 0.0 {
            self.lo = Some(rho);
        } else {
            self.hi = Some(rho);
        }
    }

    /// `next` kept inside the bracket (its middle otherwise), or with one
    /// end only, past that end when `next` is not.
    fn keep(&self, next: f64) -> f64 {
        match (self.lo, self.hi) {
            (Some(rl), Some(rh)) if !(next > rl.min(rh) && next < rl.max(rh)) => 0.5 * (rl + rh),
            (None, Some(rh)) if next >= rh || next.is_nan() => {
                // overshoot with no lower end yet: shorten the chords
                rh - 2.0 * (1.0 - rh).abs().max(MIN_REACH)
            }
            (Some(rl), None) if next <= rl || next.is_nan() => {
                rl + 2.0 * (1.0 - rl).abs().max(MIN_REACH)
            }
            _ => next,
        }
    }
}

/// The next trial ratio after `rho`, whose miss is `h` with the march's
/// slope `slope` (`prev`: the last finite trial and its miss; `total`: the
/// stretch's target length): a Newton step with the march's slope while it
/// stays within [`SLOPE_TRUST`] of `total` (where a chord reaches across a
/// turn the sensitivity says little about the next march), else the secant
/// through the last two finite misses, else a Newton step with `total`.
fn trial(rho: f64, (h, slope): (f64, f64), prev: Option<(f64, f64)>, total: f64) -> f64 {
    let trusted = slope > total / SLOPE_TRUST && slope < total * SLOPE_TRUST;
    match prev {
        _ if h.is_finite() && trusted => rho - h / slope,
        Some((r0, h0)) if h.is_finite() && h0.is_finite() && h != h0 => {
            rho - h * (rho - r0) / (h - h0)
        }
        _ if h.is_finite() => rho - h / total,
        _ => f64::NAN,
    }
}

/// Places the keys of `st` (see the module docs), starting from the ratio
/// `rho0` and the path times `start` (one per key, or empty): each key is
/// sought near where it was found before, so every march follows the same
/// branch where a chord could also reach across a tight bend. Where no
/// ratio closes the stretch (a bend within one chord can make the miss
/// jump) the best march found is kept.
pub(super) fn place(path: &CubicPath, st: &Stretch<'_>, rho0: f64, start: &[f64]) -> Placed {
    let m = st.dsig.len();
    if m == 1 {
        return Placed {
            times: vec![st.t_a, st.t_b],
            points: vec![st.p_a, st.p_b],
        };
    }
    let total: f64 = st.dsig.iter().sum();
    let mut cur = Cursor::at(path, st.t_a);
    let (mut times, mut points) = (Vec::with_capacity(m + 1), Vec::with_capacity(m + 1));
    let scale = st.p_a.abs().max_element().max(st.p_b.abs().max_element());
    let tol = |rho: f64| (CLOSE_REL_TOL * (rho * st.dsig[m - 1])).max(CLOSE_FLOOR_EPS * scale);
    // (miss, keys) of the best march
    let mut best: Option<(f64, Placed)> = None;
    let mut bracket = Bracket::default();
    let mut prev: Option<(f64, f64)> = None;
    // (a ratio of 1: chords as long as their targets)
    let mut rho = if rho0.is_finite() && rho0 > 0.0 {
        rho0
    } else {
        1.0
    };
    let usable = start.len() == m + 1 && start.iter().all(|t| t.is_finite());
    let mut guess: Vec<f64> = if usable { start.to_vec() } else { Vec::new() };
    for _ in 0..MAX_SHOTS {
        let (h, slope) = march(&mut cur, st, rho, &guess, &mut times, &mut points);
        if h.is_finite() && best.as_ref().is_none_or(|b| h.abs() < b.0.abs()) {
            let (times, points) = (times.clone(), points.clone());
            best = Some((h, Placed { times, points }));
        }
        if h.is_finite() && h.abs() <= tol(rho) {
            break;
        }
        bracket.record(rho, h);
        if h.is_finite() && times.len() == m + 1 {
            guess.clone_from(&times);
        }
        let next = bracket.keep(trial(rho, (h, slope), prev, total));
        if h.is_finite() {
            prev = Some((rho, h));
        }
        if !next.is_finite() || next <= 0.0 || next == rho {
            break;
        }
        rho = next;
    }
    best.map_or_else(|| evenly(&mut cur, st), |(_, placed)| placed)
}

/// The keys of `st` at equal path-time steps: where no march closed it.
fn evenly(cur: &mut Cursor<'_>, st: &Stretch<'_>) -> Placed {
    let m = st.dsig.len();
    let times: Vec<f64> = (0..m + 1)
        .map(|k| st.t_a + (st.t_b - st.t_a) * k as f64 / m as f64)
        .collect();
    let points = times.iter().map(|&t| cur.position(t)).collect();
    Placed { times, points }
}

/// The keys of `st` marched from its start with the ratio `rho` (no
/// shooting), the far end moved to where the last chord, `rho` times its
/// target, reaches the curve near `t_b`: for a far end that may move (a
/// sharp-turn apex), so the stretch plays at exactly that ratio. `None`
/// when the march reaches `t_b` too early or the end would move by more
/// than [`APEX_REACH`] of the last interval's path time. `start`: path
/// times to start each key from (as for [`place`]).
pub(super) fn march_to(
    path: &CubicPath,
    st: &Stretch<'_>,
    rho: f64,
    start: &[f64],
) -> Option<Placed> {
    let m = st.dsig.len();
    let mut cur = Cursor::at(path, st.t_a);
    let (mut times, mut points) = (Vec::with_capacity(m + 1), Vec::with_capacity(m + 1));
    if !march(&mut cur, st, rho, start, &mut times, &mut points)
        .0
        .is_finite()
    {
        return None;
    }
    let (tl, pl) = (times[m - 1], points[m - 1]);
    let reach = APEX_REACH * (st.t_b - tl);
    let Hit { t, p, .. } = next_point(
        &mut cur,
        tl,
        pl,
        rho * st.dsig[m - 1],
        st.t_b - tl,
        st.t_b + reach,
    )?;
    // (next_point gives up at the f64 floor of the time: the distance may
    // peak below the chord at a hairpin)
    let c = rho * st.dsig[m - 1];
    if (t - st.t_b).abs() > reach || ((p - pl).length() - c).abs() > APEX_CHORD_REL * c {
        return None;
    }
    times[m] = t;
    points[m] = p;
    Some(Placed { times, points })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::curve::{CubicSegment, Curve};

    /// A quarter circle of radius 1 as 4 Hermite segments of 1 s each
    /// (tangents of the circle, per second).
    fn quarter_circle() -> CubicPath {
        let n = 4;
        let at = |k: usize| {
            let a = std::f64::consts::FRAC_PI_2 * k as f64 / n as f64;
            let w = std::f64::consts::FRAC_PI_2 / n as f64;
            (
                DVec3::new(a.cos(), a.sin(), 0.0),
                DVec3::new(-a.sin(), a.cos(), 0.0) * w,
            )
        };
        let segs = (0..n)
            .map(|k| {
                let ((p0, m0), (p1, m1)) = (at(k), at(k + 1));
                CubicSegment::hermite(p0, m0, p1, m1)
            })
            .collect();
        CubicPath::new((0..=n).map(|k| k as f64).collect(), segs).unwrap()
    }

    #[test]
    fn the_march_slope_is_the_derivative_of_its_miss() {
        let path = quarter_circle();
        let (t_a, t_b) = (0.0, 4.0);
        // 12 intervals of equal target over the arc's length (π/2)
        let dsig = vec![std::f64::consts::FRAC_PI_2 / 12.0; 12];
        let st = Stretch {
            t_a,
            t_b,
            p_a: path.position(t_a),
            p_b: path.position(t_b),
            dsig: &dsig,
        };
        let total: f64 = dsig.iter().sum();
        let run = |rho: f64| {
            let mut cur = Cursor::at(&path, t_a);
            let (mut ts, mut ps) = (Vec::new(), Vec::new());
            march(&mut cur, &st, rho, &[], &mut ts, &mut ps)
        };
        // the closing ratio, by Newton steps from 0.99
        let mut closing = 0.99;
        for _ in 0..4 {
            let (h, slope) = run(closing);
            closing -= h / slope;
        }
        let rho = closing - 1e-4;
        let (h, slope) = run(rho);
        let dr = 1e-6;
        let fd = (run(rho + dr).0 - run(rho - dr).0) / (2.0 * dr);
        assert!(h.is_finite());
        assert!(
            (slope - fd).abs() <= 1e-6 * fd,
            "slope {slope}, finite difference {fd}"
        );
        // one Newton step with it closes the stretch from a miss of 1e-4
        // of the ratio; one with the target length (the slope on a
        // straight path, here 2e-4 off) does not
        let tol = CLOSE_REL_TOL * rho * dsig[11];
        let (by_total, _) = run(rho - h / total);
        assert!(
            by_total.abs() > tol,
            "miss after a step by the target length {by_total:e}"
        );
        let (h1, _) = run(rho - h / slope);
        assert!(h1.abs() <= tol, "miss after one step {h1:e}");
    }
}
