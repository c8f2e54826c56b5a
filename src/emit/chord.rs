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
//! safeguarded Newton solve on `|P(t) − P_k|² = (ρΔσ_k)²`). The miss at
//! the far end, `h(ρ) = ρ·Δσ_last − |P(t_b) − P_last|`, increases with `ρ`
//! (a longer chord moves every key forward), with slope close to the
//! stretch's target length; `ρ` is found by bracketed Newton steps on `h`
//! with the slope each march gives by forward sensitivity (see `march`),
//! or the secant (a shooting method, e.g. Stoer & Bulirsch, *Introduction
//! to Numerical Analysis*, §7.3). Each march costs a few curve evaluations per key, and
//! the march is stable: a small change of one key moves the next by a
//! factor close to the ratio of the path's speeds there.

use crate::curve::{CubicPath, CubicSegment};
use glam::DVec3;

/// Positions and velocities of a path at times that mostly increase,
/// walking the knots from the last segment used instead of a binary search.
pub(super) struct Cursor<'a> {
    knots: &'a [f64],
    segs: &'a [CubicSegment],
    i: usize,
}

impl<'a> Cursor<'a> {
    pub(super) fn new(path: &'a CubicPath) -> Self {
        Cursor {
            knots: path.knots(),
            segs: path.segments(),
            i: 0,
        }
    }

    /// A cursor on `path`, first at the segment of time `t`.
    pub(super) fn at(path: &'a CubicPath, t: f64) -> Self {
        Cursor {
            knots: path.knots(),
            segs: path.segments(),
            i: path.locate(t).0,
        }
    }

    /// The segment of time `t`, the local parameter there and one over the
    /// segment's duration (0 for a segment of zero duration).
    fn seek(&mut self, t: f64) -> (usize, f64, f64) {
        let last = self.segs.len() - 1;
        while self.i < last && t >= self.knots[self.i + 1] {
            self.i += 1;
        }
        while self.i > 0 && t < self.knots[self.i] {
            self.i -= 1;
        }
        let i = self.i;
        let h = self.knots[i + 1] - self.knots[i];
        if h > 0.0 {
            let inv_h = 1.0 / h;
            (i, ((t - self.knots[i]) * inv_h).clamp(0.0, 1.0), inv_h)
        } else {
            (i, 0.0, 0.0)
        }
    }

    /// Position at time `t` (clamped to the domain).
    pub(super) fn position(&mut self, t: f64) -> DVec3 {
        let (i, u, _) = self.seek(t);
        self.segs[i].eval(u)
    }

    /// Position, velocity (scene units per second) and acceleration (per
    /// second squared) at time `t`.
    pub(super) fn eval(&mut self, t: f64) -> (DVec3, DVec3, DVec3) {
        let (i, u, inv_h) = self.seek(t);
        let seg = &self.segs[i];
        (
            seg.eval(u),
            seg.deriv(u) * inv_h,
            seg.deriv2(u) * (inv_h * inv_h),
        )
    }
}

/// The path time after `t_k` (at most `t_end`) at distance `c` from `p_k`
/// (= `P(t_k)`), starting from `t_k + dt_guess`; `None` when the path is
/// still within `c` of `p_k` at `t_end`. Newton on
/// `g(t) = |P(t) − p_k| − c`, kept inside a bracket `[lo, hi]`
/// (bisection when a Newton step leaves it). While no upper end is known
/// the search reaches at most four guesses ahead, then twice as far each
/// time, so it finds the first crossing and does not jump over a loop of
/// the path that comes back near `p_k`. Stops when `g` is within
/// [`CHORD_REL_TOL`] of `c` or the step is at the f64 floor of `t`, or
/// with one Halley step (Newton's with the second derivative, cubically
/// convergent; the point there by Taylor) once `g` is within
/// `STEP_ACCEPT_REL` of `c`. Also returns the path's velocity there (scene
/// units per second; zero where `c` is zero), which the ratio's
/// sensitivity in [`march`] needs, at no extra evaluation.
pub(super) fn next_point(
    cur: &mut Cursor<'_>,
    t_k: f64,
    p_k: DVec3,
    c: f64,
    dt_guess: f64,
    t_end: f64,
) -> Option<(f64, DVec3, DVec3)> {
    if c <= 0.0 {
        return Some((t_k, p_k, DVec3::ZERO));
    }
    // g's own rounding floor: a few ulps of the coordinates' magnitude
    let tol = (CHORD_REL_TOL * c).max(8.0 * f64::EPSILON * p_k.abs().max_element());
    let guess = if dt_guess > 0.0 && dt_guess.is_finite() {
        dt_guess
    } else {
        let (_, v, _) = cur.eval(t_k);
        let s = v.length();
        if s > 0.0 {
            c / s
        } else {
            t_end - t_k
        }
    };
    let (mut lo, mut hi) = (t_k, None::<f64>);
    let mut reach = (t_k + 4.0 * guess).min(t_end);
    let mut t = (t_k + guess).min(t_end);
    for _ in 0..MAX_STEP_ITERATIONS {
        let (p, v, a) = cur.eval(t);
        let d = p - p_k;
        let dist = d.length();
        let g = dist - c;
        if g.abs() <= tol {
            return Some((t, p, v));
        }
        if g < 0.0 {
            if t >= t_end {
                return None;
            }
            lo = t;
        } else {
            hi = Some(t);
        }
        let inv_dist = if dist > 0.0 { 1.0 / dist } else { 0.0 };
        let gp = d.dot(v) * inv_dist;
        let upper = hi.unwrap_or(reach);
        if gp > 0.0 && g.abs() <= STEP_ACCEPT_REL * c {
            // one Halley step (g'' from the acceleration) leaves an error
            // of order (g/c)³ of the chord; the point there by Taylor, whose
            // cubic term is as small
            let gpp = (v.length_squared() + d.dot(a) - gp * gp) * inv_dist;
            let dt = -2.0 * g * gp / (2.0 * gp * gp - g * gpp);
            if dt.is_finite() && t + dt > lo && t + dt < upper {
                return Some((t + dt, p + v * dt + a * (0.5 * dt * dt), v + a * dt));
            }
        }
        let newton = t - g / gp;
        if gp > 0.0 && newton > lo && newton < upper {
            if g.abs() <= STEP_ACCEPT_REL * c {
                let dt = newton - t;
                return Some((newton, p + v * dt + a * (0.5 * dt * dt), v + a * dt));
            }
            t = newton;
            continue;
        }
        let next = match hi {
            Some(h) => 0.5 * (lo + h),
            None => {
                let r = reach;
                reach = (t_k + 2.0 * (reach - t_k)).min(t_end);
                if r <= lo {
                    reach
                } else {
                    r
                }
            }
        };
        if (next - t).abs() <= 2.0 * f64::EPSILON * t.abs().max(1.0) {
            let (p, v, _) = cur.eval(next);
            return Some((next, p, v));
        }
        t = next;
    }
    let (p, v, _) = cur.eval(t);
    Some((t, p, v))
}

/// A Halley step taken from a miss below this fraction of the chord is
/// accepted without another evaluation: it leaves an error of order the
/// cube of that fraction, about 1e-12 of the chord (dimensionless).
const STEP_ACCEPT_REL: f64 = 1e-3;

/// A chord within this fraction of its target length counts as met
/// (dimensionless; the f64 floor of the chord equations is near 1e-13).
pub const CHORD_REL_TOL: f64 = 1e-14;

/// A stretch counts as closed when its last chord is within this fraction
/// of its target (dimensionless; f32 positions alone leave about 1e-6).
pub const CLOSE_REL_TOL: f64 = 1e-8;

/// Largest number of Newton/bisection steps for one key.
const MAX_STEP_ITERATIONS: usize = 100;

/// The march's slope of the miss is used for a Newton step only within
/// this factor of the stretch's target length, the slope on a straight
/// path (dimensionless; on the benchmark's curved paths it is within a
/// few percent of it).
const SLOPE_TRUST: f64 = 1.5;

/// Largest number of trial ratios for one stretch.
const MAX_SHOTS: usize = 60;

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
/// step on `h` without another march (the stretch's target length, the
/// slope's value on a straight path, is off by several percent on a
/// curved one).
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
        let Some((t, p, v)) = next_point(cur, t_k, p_k, c, dt_guess, st.t_b) else {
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

/// Places the keys of `st` (see the module docs), starting from the ratio
/// `rho0` and the path times `start` (one per key, or empty): each key is
/// sought near where it was found before, so every march follows the same
/// branch where a chord could also reach across a tight bend. Where no ratio closes the stretch (a bend within one chord can
/// make the miss jump) the best march found is kept.
pub(super) fn place(path: &CubicPath, st: &Stretch<'_>, rho0: f64, start: &[f64]) -> Placed {
    let m = st.dsig.len();
    let total: f64 = st.dsig.iter().sum();
    let mut cur = Cursor::at(path, st.t_a);
    let (mut times, mut points) = (Vec::with_capacity(m + 1), Vec::with_capacity(m + 1));
    if m == 1 {
        return Placed {
            times: vec![st.t_a, st.t_b],
            points: vec![st.p_a, st.p_b],
        };
    }
    let scale = st.p_a.abs().max_element().max(st.p_b.abs().max_element());
    let last_target = |rho: f64| rho * st.dsig[m - 1];
    let tol = |rho: f64| (CLOSE_REL_TOL * last_target(rho)).max(64.0 * f64::EPSILON * scale);
    // (ratio, miss) of the best march and of the bracket's ends
    let mut best: Option<(f64, f64, Vec<f64>, Vec<DVec3>)> = None;
    let mut lo: Option<(f64, f64)> = None; // miss < 0
    let mut hi: Option<(f64, f64)> = None; // miss > 0
    let mut prev: Option<(f64, f64)> = None;
    let mut rho = if rho0.is_finite() && rho0 > 0.0 {
        rho0
    } else {
        1.0
    };
    let mut guess: Vec<f64> = if start.len() == m + 1 && start.iter().all(|t| t.is_finite()) {
        start.to_vec()
    } else {
        Vec::new()
    };
    let mut shots = 0;
    while shots < MAX_SHOTS {
        shots += 1;
        let (h, slope) = march(&mut cur, st, rho, &guess, &mut times, &mut points);
        if h.is_finite() && best.as_ref().is_none_or(|b| h.abs() < b.1.abs()) {
            best = Some((rho, h, times.clone(), points.clone()));
        }
        if h.is_finite() && h.abs() <= tol(rho) {
            break;
        }
        if h < 0.0 {
            lo = Some((rho, h));
        } else {
            hi = Some((rho, h));
        }
        if h.is_finite() && times.len() == m + 1 {
            guess.clone_from(&times);
        }
        // next trial: a Newton step with the march's slope (while it
        // stays within a factor SLOPE_TRUST of the stretch's target
        // length: where a chord reaches across a turn the sensitivity
        // says little about the next march), else the secant through the
        // last two finite misses, else a Newton step with the slope ≈ the
        // target length; kept inside the bracket (bisection otherwise)
        let trusted = slope > total / SLOPE_TRUST && slope < total * SLOPE_TRUST;
        let mut next = match prev {
            _ if h.is_finite() && trusted => rho - h / slope,
            Some((r0, h0)) if h.is_finite() && h0.is_finite() && h != h0 => {
                rho - h * (rho - r0) / (h - h0)
            }
            _ if h.is_finite() => rho - h / total,
            _ => f64::NAN,
        };
        if h.is_finite() {
            prev = Some((rho, h));
        }
        match (lo, hi) {
            (Some((rl, _)), Some((rh, _))) if !(next > rl.min(rh) && next < rl.max(rh)) => {
                next = 0.5 * (rl + rh);
            }
            (None, Some((rh, _))) if next >= rh || next.is_nan() => {
                // overshoot with no lower end yet: shorten the chords
                next = rh - 2.0 * (1.0 - rh).abs().max(1e-3);
            }
            (Some((rl, _)), None) if next <= rl || next.is_nan() => {
                next = rl + 2.0 * (1.0 - rl).abs().max(1e-3);
            }
            _ => {}
        }
        if !next.is_finite() || next <= 0.0 || next == rho {
            break;
        }
        rho = next;
    }
    let (_, _, times, points) = best.unwrap_or_else(|| {
        // never closed: fall back to keys at equal path-time steps
        let n = m + 1;
        let ts: Vec<f64> = (0..n)
            .map(|k| st.t_a + (st.t_b - st.t_a) * k as f64 / m as f64)
            .collect();
        let ps = ts.iter().map(|&t| cur.position(t)).collect();
        (1.0, 0.0, ts, ps)
    });
    Placed { times, points }
}

/// The keys of `st` marched from its start with the ratio `rho` (no
/// shooting), the far end moved to where the last chord, `rho` times its
/// target, reaches the curve near `t_b`: for a far end that may move (a
/// sharp-turn apex), so the stretch plays at exactly that ratio. `None`
/// when the march reaches `t_b` too early or the end would move by more
/// than a tenth of the last interval's path time. `start`: path times to
/// start each key from (as for [`place`]).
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
    let reach = 0.1 * (st.t_b - tl);
    let (t, p, _) = next_point(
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
    if (t - st.t_b).abs() > reach || ((p - pl).length() - c).abs() > 1e-9 * c {
        return None;
    }
    times[m] = t;
    points[m] = p;
    Some(Placed { times, points })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::curve::Curve;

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
