//! Key emission: turn a [`TimeWarp`] into new translation keys that a glTF
//! player plays at the requested speed.
//!
//! # Key times
//!
//! With `--fps F` keys fall at exact multiples of `1/F` from the first key
//! time, plus the exact last key time (a grid key closer than half a frame
//! to the end is left out, so no interval is shorter than half a frame);
//! with `--samples N` at `N` evenly spaced times. Keys are added where holds
//! begin and end, and grid keys closer than a quarter frame to those are
//! left out. Times are rounded to f32 *before* anything else is computed
//! from them, so the speeds below hold for the times a player reads.
//!
//! # LINEAR: chord-equalized sampling
//!
//! A player moves along the straight chord between two keys at constant
//! speed `|Q₁ − Q₀| / Δτ`. Sampling the curve at equal *arcs* would leave a
//! speed error of the order of the chord/arc ratio spread (≈ 3e-3 at 30 fps
//! on curved paths). Instead the keys `Q_k` are placed on the curve so that
//! consecutive *chords* are proportional to the target distance covered in
//! each interval: `|Q_{k+1} − Q_k| = ρ · (σ(τ_{k+1}) − σ(τ_k))`. The ratio
//! `ρ` (polyline length over arc length, just below 1) is found by
//! shooting: march the chords from the stretch's start point, each found as
//! the first intersection of the curve with a sphere of that radius
//! (safeguarded Newton in path time), and adjust `ρ` by the Illinois
//! variant of regula falsi until the last key lands on the stretch's end
//! point to [`SHOOT_REL_TOL`]. Each stretch between holds is shot on its
//! own, so holds are met exactly. Positions are rounded to f32 as they are
//! placed and the next chord is measured from the rounded point, so
//! rounding errors do not accumulate.
//!
//! # CUBICSPLINE
//!
//! Keys sit on the curve at the target arc length (`Q_k = P(s⁻¹(σ(τ_k)))`)
//! with tangents `T̂ · dσ/dτ` (unit tangent times the target speed, per
//! second as glTF requires), so the Hermite a player evaluates matches the
//! re-timed curve's position and velocity at every key. In- and
//! out-tangents differ only where the target speed is one-sided (the ends
//! of a hold).

use crate::arclen::ArcLengthMap;
use crate::curve::{CubicPath, Curve};
use crate::retime::TimeWarp;
use crate::track::{Interpolation, Track};
use glam::DVec3;

/// Tolerance of the shooting for the chord ratio: the last key of a stretch
/// lands within this fraction of the stretch's arc length of its end
/// (dimensionless).
pub const SHOOT_REL_TOL: f64 = 1e-13;

/// Relative tolerance of one chord (dimensionless, relative to the chord).
const CHORD_REL_TOL: f64 = 1e-14;

/// Output key rate or count (`--fps` / `--samples`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Timing {
    /// Keys at multiples of 1/F seconds from the first key, plus the end.
    Fps(f64),
    /// This many evenly spaced keys (at least 2).
    Samples(usize),
}

impl Default for Timing {
    fn default() -> Self {
        Timing::Fps(30.0)
    }
}

/// Output interpolation (`--emit`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Emit {
    /// LINEAR keys, chord-equalized.
    #[default]
    Linear,
    /// CUBICSPLINE keys with tangents from the re-timed curve.
    Cubic,
}

impl std::str::FromStr for Emit {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "linear" => Ok(Emit::Linear),
            "cubic" => Ok(Emit::Cubic),
            _ => Err(format!(
                "unknown emit mode '{s}' (expected linear or cubic)"
            )),
        }
    }
}

/// Rounds to the nearest f32, back in f64.
fn f32_round(x: f64) -> f64 {
    x as f32 as f64
}

fn f32_round3(p: DVec3) -> DVec3 {
    DVec3::new(f32_round(p.x), f32_round(p.y), f32_round(p.z))
}

/// Output key times for `warp` (see the module docs), f32-exact and
/// strictly increasing as f32.
pub fn key_times(warp: &TimeWarp<'_>, timing: Timing) -> Vec<f64> {
    let (t0, t1) = warp.domain();
    let duration = t1 - t0;
    let (mut grid, step) = match timing {
        Timing::Fps(fps) => {
            let step = 1.0 / fps;
            let count = (duration * fps).floor() as usize;
            let mut g: Vec<f64> = (0..=count)
                .map(|k| t0 + k as f64 * step)
                .filter(|&t| t <= t1 - 0.5 * step)
                .collect();
            if g.is_empty() {
                g.push(t0);
            }
            (g, step)
        }
        Timing::Samples(n) => {
            let n = n.max(2);
            let step = duration / (n - 1) as f64;
            ((0..n - 1).map(|k| t0 + k as f64 * step).collect(), step)
        }
    };
    grid.push(t1);
    let breaks = warp.breakpoints();
    if !breaks.is_empty() {
        let last = grid.len() - 1;
        let mut kept: Vec<f64> = grid
            .iter()
            .enumerate()
            .filter(|&(i, &t)| {
                i == 0 || i == last || breaks.iter().all(|&b| (t - b).abs() >= 0.25 * step)
            })
            .map(|(_, &t)| t)
            .collect();
        kept.extend(breaks);
        kept.sort_by(f64::total_cmp);
        grid = kept;
    }
    let mut out: Vec<f64> = Vec::with_capacity(grid.len());
    for t in grid {
        let r = f32_round(t);
        if out.last().is_none_or(|&p| r > p) {
            out.push(r);
        }
    }
    out
}

/// Emits the re-timed translation track for `path` under `warp`, with keys
/// at `times` (from [`key_times`]).
pub fn emit(
    path: &CubicPath,
    map: &ArcLengthMap,
    warp: &TimeWarp<'_>,
    times: &[f64],
    mode: Emit,
) -> Track {
    let targets: Vec<f64> = times.iter().map(|&t| warp.distance(t)).collect();
    let originals: Vec<f64> = times.iter().map(|&t| warp.original_time(t)).collect();
    match mode {
        Emit::Linear => emit_linear(path, map, times, &targets, &originals),
        Emit::Cubic => emit_cubic(path, warp, times, &originals),
    }
}

fn emit_cubic(path: &CubicPath, warp: &TimeWarp<'_>, times: &[f64], originals: &[f64]) -> Track {
    let n = times.len();
    let mut values = Vec::with_capacity(9 * n);
    for k in 0..n {
        let t = originals[k];
        let p = path.position(t);
        let dir = unit_tangent(path, t);
        // one-sided target speeds: just before and just after the key
        let eps = 1e-9 * (1.0 + times[k].abs());
        let v_in = if k == 0 {
            warp.speed(times[k])
        } else {
            warp.speed(times[k] - eps)
        };
        let v_out = if k + 1 == n {
            warp.speed(times[k])
        } else {
            warp.speed(times[k] + eps)
        };
        for v in [dir * v_in, p, dir * v_out] {
            values.extend_from_slice(&[v.x, v.y, v.z]);
        }
    }
    Track {
        times: times.to_vec(),
        width: 3,
        interpolation: Interpolation::CubicSpline,
        values,
    }
}

/// The unit tangent of the path at time `t`; at a point of zero velocity,
/// the direction of the chord across it; zero if that is zero too.
fn unit_tangent(path: &CubicPath, t: f64) -> DVec3 {
    let v = path.velocity(t);
    if v.length_squared() > 0.0 {
        return v.normalize();
    }
    let (a, b) = path.domain();
    let h = 1e-6 * (b - a);
    (path.position((t + h).min(b)) - path.position((t - h).max(a))).normalize_or_zero()
}

fn emit_linear(
    path: &CubicPath,
    map: &ArcLengthMap,
    times: &[f64],
    targets: &[f64],
    originals: &[f64],
) -> Track {
    let n = times.len();
    let mut points = vec![DVec3::ZERO; n];
    // split at keys where the target distance stays put (holds, stalls):
    // each maximal run of moving intervals is one stretch, shot on its own.
    let mut k = 0;
    while k < n {
        let mut end = k;
        while end + 1 < n && targets[end + 1] > targets[end] {
            end += 1;
        }
        if end == k {
            points[k] = f32_round3(path.position(originals[k]));
            k += 1;
            continue;
        }
        shoot_stretch(
            path,
            map,
            &targets[k..=end],
            &originals[k..=end],
            &mut points[k..=end],
        );
        k = end + 1;
    }
    Track {
        times: times.to_vec(),
        width: 3,
        interpolation: Interpolation::Linear,
        values: points.iter().flat_map(|p| [p.x, p.y, p.z]).collect(),
    }
}

/// Result of one march of chords.
struct March {
    /// Signed miss: ≤ 0 short of the end (arc length left), > 0 overshoot.
    miss: f64,
}

/// Places `points` for one moving stretch by shooting on the chord ratio ρ.
fn shoot_stretch(
    path: &CubicPath,
    map: &ArcLengthMap,
    targets: &[f64],
    originals: &[f64],
    points: &mut [DVec3],
) {
    let m = targets.len();
    let t_end = originals[m - 1];
    let arc = targets[m - 1] - targets[0];
    let start = f32_round3(path.position(originals[0]));
    let end = path.position(t_end);
    // equal-arc points give the first estimate of ρ
    let poly: f64 = originals
        .windows(2)
        .map(|w| (path.position(w[1]) - path.position(w[0])).length())
        .sum();
    let rho0 = (poly / arc).min(1.0);
    let march = |rho: f64, pts: &mut [DVec3]| -> March {
        march_chords(path, map, rho, targets, originals, t_end, start, pts)
    };
    let tol = SHOOT_REL_TOL * arc;
    let mut best = rho0;
    let g0 = march(rho0, points);
    if g0.miss.abs() > tol {
        // bracket [lo, hi] with g(lo) < 0 < g(hi)
        let (mut lo, mut g_lo, mut hi, mut g_hi);
        if g0.miss < 0.0 {
            (lo, g_lo) = (rho0, g0.miss);
            hi = 1.0;
            g_hi = march(hi, points).miss;
        } else {
            (hi, g_hi) = (rho0, g0.miss);
            lo = rho0;
            g_lo = g0.miss;
            while g_lo >= 0.0 && lo > 1e-6 {
                lo *= 0.5;
                g_lo = march(lo, points).miss;
            }
        }
        if g_hi <= 0.0 {
            // chords equal to arcs land exactly: a straight stretch
            best = hi;
        } else {
            // Illinois regula falsi
            let mut side = 0i8;
            for _ in 0..200 {
                let r = (lo * g_hi - hi * g_lo) / (g_hi - g_lo);
                let r = if r > lo && r < hi { r } else { 0.5 * (lo + hi) };
                let g = march(r, points).miss;
                best = r;
                if g.abs() <= tol || hi - lo <= 4.0 * f64::EPSILON * hi {
                    break;
                }
                if g < 0.0 {
                    lo = r;
                    g_lo = g;
                    if side == -1 {
                        g_hi *= 0.5;
                    }
                    side = -1;
                } else {
                    hi = r;
                    g_hi = g;
                    if side == 1 {
                        g_lo *= 0.5;
                    }
                    side = 1;
                }
            }
        }
        march(best, points);
    }
    // the stretch ends exactly at its end point
    points[m - 1] = f32_round3(end);
}

/// Marches chords `ρ·Δσ` from `start`; fills `pts` and returns the signed miss at the end of the stretch.
#[allow(clippy::too_many_arguments)]
fn march_chords(
    path: &CubicPath,
    map: &ArcLengthMap,
    rho: f64,
    targets: &[f64],
    originals: &[f64],
    t_end: f64,
    start: DVec3,
    pts: &mut [DVec3],
) -> March {
    let m = targets.len();
    pts[0] = start;
    let mut q = start;
    let mut t = originals[0];
    for k in 0..m - 1 {
        let c = rho * (targets[k + 1] - targets[k]);
        // guess: the equal-arc time shifted by the current offset
        let guess = (originals[k + 1] + (t - originals[k])).clamp(t, t_end);
        match sphere_hit(path, q, c, t, guess, t_end) {
            Some(tn) => {
                t = tn;
                q = f32_round3(path.position(tn));
                pts[k + 1] = q;
            }
            None => {
                // overshoot: the rest of the chords do not fit before the end
                let rest: f64 = (k..m - 1)
                    .map(|j| rho * (targets[j + 1] - targets[j]))
                    .sum();
                let gap = (path.position(t_end) - q).length();
                let last = f32_round3(path.position(t_end));
                pts[k + 1..].fill(last);
                return March {
                    miss: (rest - gap).max(f64::MIN_POSITIVE),
                };
            }
        }
    }
    March {
        miss: -map.length_between(t, t_end),
    }
}

/// The first path time after `t_from` (searching from `guess`) at which the
/// path is at distance `c` from `q`; `None` if it never gets that far
/// before `t_end`. Safeguarded Newton on |P(t) − q|² − c² (Press et al.,
/// *Numerical Recipes*, `rtsafe`).
fn sphere_hit(
    path: &CubicPath,
    q: DVec3,
    c: f64,
    t_from: f64,
    guess: f64,
    t_end: f64,
) -> Option<f64> {
    let f = |t: f64| (path.position(t) - q).length_squared() - c * c;
    if c <= 0.0 {
        return Some(t_from);
    }
    let mut lo = t_from;
    let f_end = f(t_end);
    if f_end < 0.0 {
        return None;
    }
    // find hi with f(hi) >= 0, stepping out from the guess
    let mut step = (guess - t_from).max(1e-9 * (1.0 + t_from.abs()));
    let mut hi = (t_from + step).min(t_end);
    loop {
        if f(hi) >= 0.0 {
            break;
        }
        lo = hi;
        if hi >= t_end {
            return None;
        }
        step *= 2.0;
        hi = (t_from + step).min(t_end);
    }
    let mut x = if guess > lo && guess < hi {
        guess
    } else {
        0.5 * (lo + hi)
    };
    for _ in 0..100 {
        let d = path.position(x) - q;
        let fx = d.length_squared() - c * c;
        if fx.abs() <= 2.0 * CHORD_REL_TOL * c * c {
            return Some(x);
        }
        if fx < 0.0 {
            lo = x;
        } else {
            hi = x;
        }
        let dfx = 2.0 * d.dot(path.velocity(x));
        let newton = x - fx / dfx;
        x = if dfx > 0.0 && newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        if hi - lo <= 2.0 * f64::EPSILON * (1.0 + hi.abs()) {
            return Some(x);
        }
    }
    Some(x)
}
