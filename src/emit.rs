//! Key emission: turn a [`TimeWarp`] into new translation keys that a glTF
//! player plays at the requested speed.
//!
//! # Key times
//!
//! With `--fps F` keys fall at exact multiples of `1/F` from the first key
//! time, plus the exact last key time (a grid key closer than half a frame
//! to the end is left out, so no interval is shorter than half a frame);
//! with `--samples N` at `N` evenly spaced times. Keys are added where holds
//! begin and end and where the path turns a corner; with CUBICSPLINE output
//! also where the path passes each input key (the fitted curve is only C1
//! or G1 there, and one Hermite across such a key cannot keep the speed).
//! Grid keys closer than a quarter frame to those are left out. Times are rounded to f32 *before* anything else is computed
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
//! `ρ` (polyline length over arc length, just below 1) and the key
//! positions are found together by Newton's method on the chord equations
//! (one O(m) sweep per iteration, see `equalize_chords`), from the keys at
//! equal arcs, until every chord is within [`CHORD_ABS_TOL_REL`] of its
//! target. Each stretch between holds is solved on its own, so holds are
//! met exactly. Where two consecutive chords turn by more than
//! [`SHARP_TURN_RAD`] (a bend within one chord), the nearest key moves onto
//! the bend's apex and is fixed like a corner. Known limit: where Newton
//! still cannot settle a stretch it stops at its best iterate, and the
//! report shows the speed_dev reached.
//!
//! # CUBICSPLINE
//!
//! Keys sit on the curve at the target arc length (`Q_k = P(s⁻¹(σ(τ_k)))`)
//! with tangents `T̂ · dσ/dτ` (unit tangent times the target speed, per
//! second as glTF requires), so the Hermite a player evaluates matches the
//! re-timed curve's position and velocity at every key. In- and
//! out-tangents differ only where the target speed is one-sided (the ends
//! of a hold).

use crate::curve::{CubicPath, CubicSegment, Curve};
use crate::golden::golden_min;
use crate::retime::{one_sided_direction, Side, TimeWarp};
use crate::track::{Interpolation, Track};
use glam::DVec3;

/// Newton on the chord equations stops when every chord is within this
/// fraction of the stretch's arc length of its target (dimensionless).
pub const CHORD_ABS_TOL_REL: f64 = 1e-15;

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

/// The grid of `timing` over `warp`'s domain with the sorted output times
/// `breaks` merged in (grid keys within a quarter step of them left out),
/// rounded to f32 and strictly increasing.
fn merge_keys(warp: &TimeWarp<'_>, timing: Timing, breaks: &[f64]) -> Vec<f64> {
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
    if !breaks.is_empty() {
        let last = grid.len() - 1;
        let mut kept: Vec<f64> = grid
            .iter()
            .enumerate()
            .filter(|&(i, &t)| i == 0 || i == last || !near(breaks, t, 0.25 * step))
            .map(|(_, &t)| t)
            .collect();
        kept.extend_from_slice(breaks);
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

/// True when sorted `sorted` has a value within `tol` of `x` (binary search).
pub(crate) fn near(sorted: &[f64], x: f64, tol: f64) -> bool {
    let i = sorted.partition_point(|&v| v < x);
    (i < sorted.len() && sorted[i] - x < tol) || (i > 0 && x - sorted[i - 1] < tol)
}

/// Emits the re-timed translation track for `path` under `warp`, with keys
/// on the grid of `timing` plus the warp's breakpoints (see the module
/// docs), f32-exact and strictly increasing as f32.
pub fn emit(path: &CubicPath, warp: &TimeWarp<'_>, timing: Timing, mode: Emit) -> Track {
    // (key time as f32, exact output time, original time) of breakpoints,
    // found once: they place the keys and fix their targets
    let breaks: Vec<(f64, f64, f64)> = warp
        .breakpoints(mode == Emit::Cubic)
        .into_iter()
        .map(|(tau, t)| (f32_round(tau), tau, t))
        .collect();
    let exact_taus: Vec<f64> = breaks.iter().map(|b| b.1).collect();
    let times = merge_keys(warp, timing, &exact_taus);
    let times = &times[..];
    // at breakpoint keys the target distance and the original time come
    // from the exact breakpoint: rounding its time to f32 could land a hair
    // inside a hold, or (at a cusp) move the original time a long way
    let exact = |tau: f64| {
        let i = breaks.partition_point(|b| b.0 < tau);
        breaks.get(i).filter(|b| b.0 == tau)
    };
    let targets: Vec<f64> = times
        .iter()
        .map(|&tau| warp.distance(exact(tau).map_or(tau, |b| b.1)))
        .collect();
    let originals: Vec<f64> = times
        .iter()
        .map(|&tau| exact(tau).map_or_else(|| warp.original_time(tau), |b| b.2))
        .collect();
    let fixed: Vec<f64> = breaks.iter().map(|b| b.0).collect();
    match mode {
        Emit::Linear => emit_linear(path, warp, times, &targets, &originals, &fixed),
        Emit::Cubic => emit_cubic(path, warp, times, &originals),
    }
}

/// A CUBICSPLINE key at output time `tau`, original time `t`:
/// `[in-tangent, value, out-tangent]`, tangents per second, one-sided.
fn cubic_key(path: &CubicPath, warp: &TimeWarp<'_>, tau: f64, t: f64) -> [DVec3; 3] {
    let (t0, t1) = warp.domain();
    let v_in = one_sided_speed(warp, tau, if tau > t0 { t0 } else { tau });
    let v_out = one_sided_speed(warp, tau, if tau < t1 { t1 } else { tau });
    [
        one_sided_direction(path, t, Side::Before) * v_in,
        path.position(t),
        one_sided_direction(path, t, Side::After) * v_out,
    ]
}

/// Largest deviation of the played Hermite speed from the target speed
/// over the interval from key `a` to key `b`, as a fraction of `mean`
/// (sampled at [`CUBIC_CHECK_SAMPLES`] interior points).
fn cubic_interval_error(
    warp: &TimeWarp<'_>,
    a: (f64, &[DVec3; 3]),
    b: (f64, &[DVec3; 3]),
    mean: f64,
) -> f64 {
    let dt = b.0 - a.0;
    let seg = CubicSegment::hermite(a.1[1], a.1[2] * dt, b.1[1], b.1[0] * dt);
    (0..CUBIC_CHECK_SAMPLES)
        .map(|j| {
            let u = (j as f64 + 0.5) / CUBIC_CHECK_SAMPLES as f64;
            (seg.deriv(u).length() / dt - warp.speed(a.0 + u * dt)).abs() / mean
        })
        .fold(0.0, f64::max)
}

/// CUBICSPLINE emission with refinement: after placing the keys, any
/// interval whose played speed strays from the target by more than
/// [`CUBIC_SPEED_TOL`] of the mean speed gets a key at its middle, for up
/// to [`CUBIC_REFINE_PASSES`] rounds and down to intervals of
/// [`CUBIC_MIN_INTERVAL_S`]. On smooth, densely keyed paths no key is
/// added; keys are added only where one Hermite per frame cannot follow
/// the re-timed curve (a tight bend inside a short input segment).
fn emit_cubic(path: &CubicPath, warp: &TimeWarp<'_>, times: &[f64], originals: &[f64]) -> Track {
    let (t0, t1) = warp.domain();
    let mean = (warp.length() / (t1 - t0)).max(f64::MIN_POSITIVE);
    let mut keys: Vec<(f64, [DVec3; 3])> = times
        .iter()
        .zip(originals)
        .map(|(&tau, &t)| (tau, cubic_key(path, warp, tau, t)))
        .collect();
    for _ in 0..CUBIC_REFINE_PASSES {
        let mut refined: Vec<(f64, [DVec3; 3])> = Vec::with_capacity(keys.len());
        let mut added = false;
        for i in 0..keys.len() {
            refined.push(keys[i]);
            let Some(next) = keys.get(i + 1) else { break };
            let (a, b) = (keys[i].0, next.0);
            if b - a < 2.0 * CUBIC_MIN_INTERVAL_S
                || cubic_interval_error(warp, (a, &keys[i].1), (b, &next.1), mean)
                    <= CUBIC_SPEED_TOL
            {
                continue;
            }
            let mid = f32_round(0.5 * (a + b));
            if mid > a && mid < b {
                refined.push((mid, cubic_key(path, warp, mid, warp.original_time(mid))));
                added = true;
            }
        }
        keys = refined;
        if !added {
            break;
        }
    }
    Track {
        times: keys.iter().map(|k| k.0).collect(),
        width: 3,
        interpolation: Interpolation::CubicSpline,
        values: keys
            .iter()
            .flat_map(|k| k.1)
            .flat_map(|v| [v.x, v.y, v.z])
            .collect(),
    }
}

/// CUBICSPLINE refinement threshold: played speed within this fraction of
/// the mean speed of the target speed (dimensionless).
pub const CUBIC_SPEED_TOL: f64 = 1e-4;

/// Rounds of CUBICSPLINE refinement (each may halve an interval).
pub const CUBIC_REFINE_PASSES: usize = 10;

/// Intervals shorter than this are not split further, seconds.
pub const CUBIC_MIN_INTERVAL_S: f64 = 1e-4;

/// Interior points per interval at which refinement checks the speed.
const CUBIC_CHECK_SAMPLES: usize = 16;

/// The target speed at key time `tau` on the side of the neighbouring key
/// time `toward` (scene units per second). Where the ease's speed is not
/// finite (a vertical tangent, e.g. ease-in-circ at t = 1) the mean speed
/// over the first thousandth of the interval on that side is used.
fn one_sided_speed(warp: &TimeWarp<'_>, tau: f64, toward: f64) -> f64 {
    let h = toward - tau;
    if h == 0.0 {
        return warp.speed(tau);
    }
    // beyond the f32 rounding of key times, so a key at a hold's end
    // (rounded a hair into the hold) still sees the motion after it
    let eps = 4.0 * f64::from(f32::EPSILON) * (1.0 + tau.abs());
    let v = warp.speed(tau + eps * h.signum());
    if v.is_finite() {
        return v;
    }
    let dt = 1e-3 * h;
    (warp.distance(tau + dt) - warp.distance(tau)) / dt
}

fn emit_linear(
    path: &CubicPath,
    warp: &TimeWarp<'_>,
    times: &[f64],
    targets: &[f64],
    originals: &[f64],
    fixed: &[f64],
) -> Track {
    let n = times.len();
    let mut times = times.to_vec();
    let mut targets = targets.to_vec();
    let mut originals = originals.to_vec();
    let mut fixed = fixed.to_vec();
    let mut points: Vec<DVec3> = originals
        .iter()
        .map(|&t| f32_round3(path.position(t)))
        .collect();
    // Sharp turns: where two consecutive chords of the equal-arc keys turn
    // by more than SHARP_TURN_RAD, the path bends within about one chord
    // (a hairpin), and no chord system through it is well posed. The key
    // there moves onto the bend's apex (largest curvature) and is fixed.
    for k in 1..n.saturating_sub(1) {
        if !(targets[k - 1] < targets[k] && targets[k] < targets[k + 1])
            || is_fixed(&fixed, times[k])
        {
            continue;
        }
        let (a, b) = (points[k] - points[k - 1], points[k + 1] - points[k]);
        if a == DVec3::ZERO || b == DVec3::ZERO || a.angle_between(b) <= SHARP_TURN_RAD {
            continue;
        }
        let curvature = |t: f64| {
            let (v, acc) = (path.velocity(t), path.acceleration(t));
            let s = v.length();
            if s > 0.0 {
                v.cross(acc).length() / (s * s * s)
            } else {
                f64::MAX
            }
        };
        let apex = golden_min(|t| -curvature(t), originals[k - 1], originals[k + 1], 60);
        let tau = f32_round(warp.output_time(apex));
        // the key nearest the apex in time moves there, so no interval gets
        // much shorter than half a frame (short intervals magnify f32
        // rounding of positions into speed)
        let j = (k - 1..=k + 1)
            .min_by(|&x, &y| (times[x] - tau).abs().total_cmp(&(times[y] - tau).abs()))
            .expect("three candidates");
        if j == 0 || j + 1 >= n || is_fixed(&fixed, times[j]) {
            continue;
        }
        if tau > times[j - 1]
            && tau < times[j + 1]
            && apex > originals[j - 1]
            && apex < originals[j + 1]
            && targets[j - 1] < targets[j]
            && targets[j] < targets[j + 1]
        {
            times[j] = tau;
            originals[j] = apex;
            targets[j] = warp.distance(tau);
            points[j] = f32_round3(path.position(apex));
            let at = fixed.partition_point(|&f| f < tau);
            fixed.insert(at, tau);
        }
    }
    // Stretches: runs of moving intervals, split where the target distance
    // stays put (holds, stalls) and at fixed keys (corners, hold ends).
    let mut stretches: Vec<(usize, usize)> = Vec::new();
    let mut k = 0;
    while k + 1 < n {
        if targets[k + 1] <= targets[k] {
            k += 1;
            continue;
        }
        let mut end = k + 1;
        while end + 1 < n
            && targets[end + 1] > targets[end]
            && fixed
                .binary_search_by(|f| f.total_cmp(&times[end]))
                .is_err()
        {
            end += 1;
        }
        stretches.push((k, end));
        k = end;
    }
    // Groups: stretches chained through a shared key (a corner). Within a
    // group every stretch must play at the same chord/arc ratio, or the
    // speed steps at the corner; the corner keys' times are moved (within
    // their neighbours) until the ratios agree.
    let mut groups: Vec<Vec<(usize, usize)>> = Vec::new();
    for &st in &stretches {
        match groups.last_mut() {
            // chained through a shared key (a corner) or a stretch that
            // stands still (a hold or a stall of the ease)
            Some(g)
                if g.last()
                    .is_some_and(|last| targets[last.1] == targets[st.0]) =>
            {
                g.push(st)
            }
            _ => groups.push(vec![st]),
        }
    }
    for group in &groups {
        for _ in 0..CORNER_ITERATIONS {
            let polys: Vec<f64> = group
                .iter()
                .map(|&(a, b)| {
                    equalize_chords(path, &targets[a..=b], &originals[a..=b], &mut points[a..=b])
                })
                .collect();
            if group.len() == 1 {
                break;
            }
            let (first, last) = (group[0].0, group[group.len() - 1].1);
            let span = targets[last] - targets[first];
            let total: f64 = polys.iter().sum();
            let ratios: Vec<f64> = group
                .iter()
                .zip(&polys)
                .map(|(&(a, b), p)| p / (targets[b] - targets[a]))
                .collect();
            let mean = total / span;
            if ratios
                .iter()
                .all(|r| (r / mean - 1.0).abs() <= CORNER_RATIO_TOL)
            {
                break;
            }
            let mut done = 0.0;
            for j in 0..group.len() - 1 {
                done += polys[j];
                let want = targets[first] + span * done / total;
                let (b, a) = (group[j].1, group[j + 1].0);
                if a == b {
                    // a corner: move its key within its neighbours
                    let tau = f32_round(time_at_distance(warp, want, times[b - 1], times[b + 1]));
                    if tau > times[b - 1] && tau < times[b + 1] {
                        times[b] = tau;
                        targets[b] = warp.distance(tau);
                    }
                } else {
                    // a hold from key b to key a: shift it whole, keeping its
                    // duration, by the time the motion before it takes to
                    // cover the distance still wanted
                    let v = (targets[b] - targets[b - 1]) / (times[b] - times[b - 1]);
                    let shift = (want - targets[b]) / v;
                    let (nb, na) = (f32_round(times[b] + shift), f32_round(times[a] + shift));
                    if shift.is_finite()
                        && nb > times[b - 1]
                        && nb < times[b + 1]
                        && na > times[a - 1]
                        && na < times[a + 1]
                    {
                        times[b] = nb;
                        times[a] = na;
                        targets[b..=a].fill(want);
                    }
                }
            }
        }
    }
    Track {
        times,
        width: 3,
        interpolation: Interpolation::Linear,
        values: points.iter().flat_map(|p| [p.x, p.y, p.z]).collect(),
    }
}

/// Two consecutive chords turning by more than this angle mark a sharp
/// turn in LINEAR emission (radians; 0.5 rad ≈ 29°).
pub const SHARP_TURN_RAD: f64 = 0.5;

/// True when sorted `fixed` holds `tau`.
fn is_fixed(fixed: &[f64], tau: f64) -> bool {
    fixed.binary_search_by(|f| f.total_cmp(&tau)).is_ok()
}

/// Rounds of moving corner keys in [`emit_linear`].
const CORNER_ITERATIONS: usize = 20;

/// Stretches of one group agree when their chord/arc ratios are within this
/// fraction of each other (dimensionless).
const CORNER_RATIO_TOL: f64 = 1e-9;

/// The output time in `(lo, hi)` at which the warp's target distance is
/// `distance`, by bisection (the warp's distance is non-decreasing).
fn time_at_distance(warp: &TimeWarp<'_>, distance: f64, lo: f64, hi: f64) -> f64 {
    let (mut lo, mut hi) = (lo, hi);
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if warp.distance(mid) < distance {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Positions (or, with `velocity`, velocities per second) of `path` at the
/// increasing times `ts`, walking the knots once instead of a binary search
/// per time: O(n + m).
fn eval_sorted(path: &CubicPath, ts: &[f64], velocity: bool) -> Vec<DVec3> {
    let knots = path.knots();
    let segs = path.segments();
    let last = segs.len() - 1;
    let mut i = 0;
    ts.iter()
        .map(|&t| {
            while i < last && t >= knots[i + 1] {
                i += 1;
            }
            while i > 0 && t < knots[i] {
                i -= 1; // not increasing after all: walk back
            }
            if path.is_point() {
                return if velocity {
                    DVec3::ZERO
                } else {
                    segs[0].eval(0.0)
                };
            }
            let h = knots[i + 1] - knots[i];
            let u = ((t - knots[i]) / h).clamp(0.0, 1.0);
            if velocity {
                segs[i].deriv(u) / h
            } else {
                segs[i].eval(u)
            }
        })
        .collect()
}

/// Largest number of Newton iterations of [`equalize_chords`].
const MAX_NEWTON: usize = 50;

/// Places the keys of one moving stretch on the curve so that consecutive
/// chords are `ρ · Δσ_k` (see the module docs), the first and last keys
/// fixed at the stretch's ends.
///
/// Unknowns: the path times `t_1 … t_{m−2}` of the inner keys and the ratio
/// `ρ`; equations: `E_k = |P(t_{k+1}) − P(t_k)| − ρ·Δσ_k = 0`. The Jacobian
/// is lower bidiagonal in the `t_k` plus one dense column for `ρ`, so a
/// Newton step is one forward sweep writing each `δt_k = α_k + β_k·δρ`,
/// closed by `δt_{m−1} = 0`: O(m) per iteration. Started from the
/// equal-arc times (`originals`), where the chords are already within the
/// chord/arc ratio of their targets, it converges quadratically; steps are
/// halved until the key times stay increasing and the residual drops.
fn equalize_chords(
    path: &CubicPath,
    targets: &[f64],
    originals: &[f64],
    points: &mut [DVec3],
) -> f64 {
    let m = targets.len();
    let d: Vec<f64> = targets.windows(2).map(|w| w[1] - w[0]).collect();
    let mut t = originals.to_vec();
    let arc: f64 = d.iter().sum();
    let pos = |t: &[f64]| -> Vec<DVec3> { eval_sorted(path, t, false) };
    let mut p = pos(&t);
    let poly: f64 = p.windows(2).map(|w| (w[1] - w[0]).length()).sum();
    let mut rho = poly / arc;
    let residual = |p: &[DVec3], rho: f64| -> Vec<f64> {
        (0..m - 1)
            .map(|k| (p[k + 1] - p[k]).length() - rho * d[k])
            .collect()
    };
    let norm = |e: &[f64]| e.iter().fold(0.0f64, |a, &x| a.max(x.abs()));
    // merit for the damped steps: the sum of squares, so that a step that
    // settles the bulk of the stretch is taken even where one tight bend
    // (a turn within one chord) keeps its own residual
    let merit = |e: &[f64]| e.iter().map(|x| x * x).sum::<f64>();
    let mut e = residual(&p, rho);
    // the floor f64 can reach: a few ulps of the coordinates' magnitude
    let scale = p.iter().fold(0.0f64, |a, q| a.max(q.abs().max_element()));
    let tol = (CHORD_ABS_TOL_REL * arc)
        .max(16.0 * f64::EPSILON * scale)
        .max(f64::MIN_POSITIVE);
    let (mut alpha, mut beta) = (vec![0.0; m], vec![0.0; m]);
    for _ in 0..MAX_NEWTON {
        let err = norm(&e);
        let err2 = merit(&e);
        if err <= tol {
            break;
        }
        // forward sweep: a_k δt_k + b_k δt_{k+1} − d_k δρ = −E_k
        let vel = eval_sorted(path, &t, true);
        for k in 0..m - 1 {
            let chord = p[k + 1] - p[k];
            let u = chord.normalize_or_zero();
            let a = -u.dot(vel[k]);
            let b = u.dot(vel[k + 1]);
            if k + 1 == m - 1 {
                break;
            }
            let b = if b.abs() < 1e-300 { 1e-300 } else { b };
            alpha[k + 1] = (-e[k] - if k == 0 { 0.0 } else { a * alpha[k] }) / b;
            beta[k + 1] = (d[k] - if k == 0 { 0.0 } else { a * beta[k] }) / b;
        }
        // last equation: a δt_{m−2} − d δρ = −E  (δt_{m−1} = 0)
        let k = m - 2;
        let u = (p[k + 1] - p[k]).normalize_or_zero();
        let a = -u.dot(vel[k]);
        let (al, be) = if k == 0 {
            (0.0, 0.0)
        } else {
            (alpha[k], beta[k])
        };
        let denom = a * be - d[k];
        if denom == 0.0 || !denom.is_finite() {
            break;
        }
        let drho = (-e[k] - a * al) / denom;
        // damped step: keep times increasing and the residual falling
        let mut lambda = 1.0;
        let mut accepted = false;
        for _ in 0..30 {
            let mut tn = t.clone();
            for j in 1..m - 1 {
                // each key moves at most 40% of the way to its neighbours, so
                // one ill-conditioned spot (a bend within a chord) cannot
                // throttle the step everywhere else
                let step = lambda * (alpha[j] + beta[j] * drho);
                let room = if step > 0.0 {
                    t[j + 1] - t[j]
                } else {
                    t[j] - t[j - 1]
                }
                .max(0.0);
                tn[j] = t[j] + step.clamp(-0.4 * room, 0.4 * room);
            }
            let increasing = tn.windows(2).all(|w| w[1] > w[0]);
            if increasing && tn.iter().all(|x| x.is_finite()) {
                let pn = pos(&tn);
                let rn = rho + lambda * drho;
                let en = residual(&pn, rn);
                if merit(&en) < err2 {
                    (t, p, rho, e) = (tn, pn, rn, en);
                    accepted = true;
                    break;
                }
            }
            lambda *= 0.5;
        }
        if !accepted {
            break;
        }
    }
    for (dst, src) in points.iter_mut().zip(&p) {
        *dst = f32_round3(*src);
    }
    p.windows(2).map(|w| (w[1] - w[0]).length()).sum()
}
