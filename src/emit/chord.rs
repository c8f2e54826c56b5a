//! The per-chord solver both LINEAR marches use: the first point along the
//! path at a given distance from a key ([`next_point`]), and a cursor that
//! evaluates the path at mostly increasing times.
//!
//! A leaf module: it imports nothing from the other stages.

use crate::curve::{CubicPath, CubicSegment};
use glam::DVec3;

/// A Halley step taken from a miss below this fraction of the chord is
/// accepted without another evaluation: it leaves an error of order the
/// cube of that fraction, about 1e-12 of the chord (dimensionless).
const STEP_ACCEPT_REL: f64 = 1e-3;

/// A chord within this fraction of its target length counts as met
/// (dimensionless; the f64 floor of the chord equations is near 1e-13).
const CHORD_REL_TOL: f64 = 1e-14;

/// The chord's own rounding floor: this many f64 epsilons of the
/// coordinates' magnitude (scene units per unit of coordinate).
const CHORD_FLOOR_EPS: f64 = 8.0 * f64::EPSILON;

/// A step of the search shorter than this many f64 epsilons of the time
/// (at least 1 s) is at the f64 floor of `t`.
const TIME_FLOOR_EPS: f64 = 2.0 * f64::EPSILON;

/// While no upper end is known, the first reach of the search in guessed
/// steps (dimensionless); each later reach doubles it.
const FIRST_REACH_STEPS: f64 = 4.0;

/// Largest number of Newton/bisection steps for one key.
const MAX_STEP_ITERATIONS: usize = 100;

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

/// A point found on the path: its time, position and velocity.
#[derive(Debug, Clone, Copy)]
pub(super) struct Hit {
    /// Path time, seconds.
    pub t: f64,
    /// Position, scene units.
    pub p: DVec3,
    /// Velocity, scene units per second (zero for a chord of zero length).
    pub v: DVec3,
}

/// One chord solve: the root of `g(t) = |P(t) − p_k| − c` after `t_k`,
/// kept inside the bracket `[lo, hi]` (`hi` unknown at first, `reach`
/// standing in for it).
struct Solve {
    t_k: f64,
    p_k: DVec3,
    /// The chord's length, scene units.
    c: f64,
    t_end: f64,
    /// `g` within this counts as zero, scene units.
    tol: f64,
    lo: f64,
    hi: Option<f64>,
    reach: f64,
}

/// What one evaluation of a chord solve leads to.
enum Step {
    /// The point is found.
    Found(Hit),
    /// The path stays within the chord up to `t_end`.
    Never,
    /// Evaluate here next.
    Next(f64),
}

/// The point and velocity `dt` after `(p, v)` with acceleration `a`, by
/// Taylor, found at path time `t`.
fn taylor(t: f64, (p, v, a): (DVec3, DVec3, DVec3), dt: f64) -> Hit {
    Hit {
        t,
        p: p + v * dt + a * (0.5 * dt * dt),
        v: v + a * dt,
    }
}

impl Solve {
    /// One step from time `t`, where the path is at `pva` (position,
    /// velocity, acceleration): done, or the next time to evaluate.
    fn step(&mut self, cur: &mut Cursor<'_>, t: f64, pva: (DVec3, DVec3, DVec3)) -> Step {
        let (p, v, a) = pva;
        let d = p - self.p_k;
        let dist = d.length();
        let g = dist - self.c;
        if g.abs() <= self.tol {
            return Step::Found(Hit { t, p, v });
        }
        if g < 0.0 {
            if t >= self.t_end {
                return Step::Never;
            }
            self.lo = t;
        } else {
            self.hi = Some(t);
        }
        let inv_dist = if dist > 0.0 { 1.0 / dist } else { 0.0 };
        let gp = d.dot(v) * inv_dist;
        let upper = self.hi.unwrap_or(self.reach);
        let close = g.abs() <= STEP_ACCEPT_REL * self.c;
        if gp > 0.0 && close {
            // one Halley step (g'' from the acceleration) leaves an error
            // of order (g/c)³ of the chord; the point there by Taylor, whose
            // cubic term is as small
            let gpp = (v.length_squared() + d.dot(a) - gp * gp) * inv_dist;
            let dt = -2.0 * g * gp / (2.0 * gp * gp - g * gpp);
            if dt.is_finite() && t + dt > self.lo && t + dt < upper {
                return Step::Found(taylor(t + dt, pva, dt));
            }
        }
        let newton = t - g / gp;
        if gp > 0.0 && newton > self.lo && newton < upper {
            if close {
                return Step::Found(taylor(newton, pva, newton - t));
            }
            return Step::Next(newton);
        }
        let next = self.fallback();
        if (next - t).abs() <= TIME_FLOOR_EPS * t.abs().max(1.0) {
            let (p, v, _) = cur.eval(next);
            return Step::Found(Hit { t: next, p, v });
        }
        Step::Next(next)
    }

    /// Where to look when Newton leaves the bracket: its middle, or while
    /// no upper end is known the reach, doubled each time.
    fn fallback(&mut self) -> f64 {
        match self.hi {
            Some(h) => 0.5 * (self.lo + h),
            None => {
                let r = self.reach;
                self.reach = (self.t_k + 2.0 * (self.reach - self.t_k)).min(self.t_end);
                if r <= self.lo {
                    self.reach
                } else {
                    r
                }
            }
        }
    }
}

/// The path time after `t_k` (at most `t_end`) at distance `c` from `p_k`
/// (= `P(t_k)`), starting from `t_k + dt_guess`; `None` when the path is
/// still within `c` of `p_k` at `t_end`. Newton on
/// `g(t) = |P(t) − p_k| − c`, kept inside a bracket `[lo, hi]`
/// (bisection when a Newton step leaves it). While no upper end is known
/// the search reaches at most [`FIRST_REACH_STEPS`] guesses ahead, then
/// twice as far each time, so it finds the first crossing and does not
/// jump over a loop of the path that comes back near `p_k`. Stops when `g`
/// is within [`CHORD_REL_TOL`] of `c` or the step is at the f64 floor of
/// `t`, or with one Halley step (Newton's with the second derivative,
/// cubically convergent; the point there by Taylor) once `g` is within
/// [`STEP_ACCEPT_REL`] of `c`. Also returns the path's velocity there,
/// which the stretch ratio's sensitivity needs, at no extra evaluation.
pub(super) fn next_point(
    cur: &mut Cursor<'_>,
    t_k: f64,
    p_k: DVec3,
    c: f64,
    dt_guess: f64,
    t_end: f64,
) -> Option<Hit> {
    if c <= 0.0 {
        return Some(Hit {
            t: t_k,
            p: p_k,
            v: DVec3::ZERO,
        });
    }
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
    let mut solve = Solve {
        t_k,
        p_k,
        c,
        t_end,
        // g's own rounding floor: a few ulps of the coordinates' magnitude
        tol: (CHORD_REL_TOL * c).max(CHORD_FLOOR_EPS * p_k.abs().max_element()),
        lo: t_k,
        hi: None,
        reach: (t_k + FIRST_REACH_STEPS * guess).min(t_end),
    };
    let mut t = (t_k + guess).min(t_end);
    for _ in 0..MAX_STEP_ITERATIONS {
        let pva = cur.eval(t);
        match solve.step(cur, t, pva) {
            Step::Found(hit) => return Some(hit),
            Step::Never => return None,
            Step::Next(next) => t = next,
        }
    }
    let (p, v, _) = cur.eval(t);
    Some(Hit { t, p, v })
}
