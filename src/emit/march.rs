//! Output times of the fixed keys (corners, hold ends, sharp-turn apexes)
//! by one march along the whole channel.
//!
//! For a trial ratio `ρ` the keys are marched in output-time order from the
//! first key: each grid key lands on the path at chord `ρ·Δσ` from the key
//! before it (`Δσ` the eased distance over the interval, on the moving
//! clock), and when the next fixed point comes before the next grid key
//! (or within a quarter frame after it) it is reached by its own chord:
//! its output time is where the eased distance reaches `σ + chord/ρ`. A
//! hold then lasts its own duration. The miss at the far end, `σ_end − L`
//! (the eased distance at which the last key would be reached, less the
//! path length), falls as `ρ` grows; `ρ` is found by the secant method on
//! it. The first march also finds the sharp turns: where two consecutive
//! chords turn by more than [`SHARP_TURN_RAD`] a fixed point is put at the
//! largest curvature between the neighbouring keys, and the march steps
//! back one key.

use super::chord::{next_point, Cursor};
use super::f32_round3;
use super::linear::{Fixed, Kind, SHARP_TURN_RAD};
use crate::curve::{CubicPath, Curve};
use crate::golden::golden_min;
use crate::retime::TimeWarp;
use glam::DVec3;

/// Largest number of trial ratios.
const MAX_SHOTS: usize = 40;

/// The march's miss counts as closed within this fraction of the path
/// length (dimensionless): the fixed keys' times are then right to about
/// this fraction of the duration, far below what each stretch's own ratio
/// absorbs.
pub const MISS_REL_TOL: f64 = 1e-9;

/// Trial ratios before the key order is frozen (freezing after 2 or 3
/// left 39 or 27 of the benchmark's 200 long channels above 1e-4, after
/// 8 it leaves 21, none above 3.6e-4).
const FREE_SHOTS: usize = 8;

/// The ratio of the first march (chords a hair shorter than the eased
/// distance; dimensionless).
pub(super) const RHO_START: f64 = 1.0 - 1e-6;

/// One key of a march, in output-time order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Item {
    /// The grid time of this index.
    Grid(usize),
    /// The fixed key of this index.
    Fixed(usize),
}

#[derive(Debug, Clone, Copy)]
struct Key {
    /// Output time, seconds.
    tau: f64,
    /// Moving clock, seconds.
    m: f64,
    /// Eased distance label, scene units.
    sigma: f64,
    /// Path time, seconds.
    t: f64,
    p: DVec3,
    /// Index of the next grid time.
    gi: usize,
    fixed: bool,
}

/// Curvature |P′ × P″| / |P′|³ of `path` at `t` (1 / scene units).
fn curvature(path: &CubicPath, t: f64) -> f64 {
    let (v, a) = (path.velocity(t), path.acceleration(t));
    let s = v.length();
    if s > 0.0 {
        v.cross(a).length() / (s * s * s)
    } else {
        f64::MAX
    }
}

/// The path-time step to try from key `c` to the next grid key: the same
/// step as in the previous march when both keys were grid keys there (the
/// steps change far less between marches than the keys' places), else the
/// last step taken.
fn memo_guess(memo: &[f64], c: &Key, last: f64) -> f64 {
    if !c.fixed && c.gi >= 1 && c.gi < memo.len() {
        let dt = memo[c.gi] - memo[c.gi - 1];
        if dt > 0.0 {
            return dt;
        }
    }
    last
}

/// One march for ratio `rho` (see the module docs): sets every fixed key's
/// exact output time in `fixed[..].tau` and returns the miss in scene
/// units. With `detect`, sharp-turn apexes are added to `fixed`.
fn shoot(
    path: &CubicPath,
    warp: &TimeWarp<'_>,
    (grid, step): (&[f64], f64),
    fixed: &mut Vec<Fixed>,
    rho: f64,
    detect: bool,
    (seq, memo): (&mut Vec<Item>, &mut [f64]),
) -> f64 {
    seq.clear();
    let (t0, _) = warp.domain();
    let quarter = 0.25 * step;
    let mut cur = Cursor::new(path);
    let mut c = Key {
        tau: t0,
        m: 0.0,
        sigma: 0.0,
        t: fixed[0].t,
        p: fixed[0].p,
        gi: 0,
        fixed: true,
    };
    fixed[0].tau = t0;
    fixed[0].label = 0.0;
    let mut j = 1;
    if fixed.len() > 2 && fixed[1].kind == Kind::HoldEnd {
        // a hold at the very start
        c.tau = t0 + fixed[1].hold;
        c.t = fixed[1].t;
        c.p = fixed[1].p;
        fixed[1].tau = c.tau;
        fixed[1].label = 0.0;
        j = 2;
    }
    let mut prev: Option<Key> = None;
    let mut dt_guess = 0.0;
    loop {
        let f = fixed[j];
        let gap = if c.fixed { quarter } else { 0.0 };
        while c.gi < grid.len() && grid[c.gi] <= c.tau + gap {
            c.gi += 1;
        }
        let mut found = None;
        if let Some(&tg) = grid.get(c.gi) {
            let mg = c.m + (tg - c.tau);
            let sg = warp.distance_on_clock(mg);
            let chord = rho * (sg - c.sigma);
            let guess = memo_guess(memo, &c, dt_guess);
            if let Some((t, p)) = next_point(&mut cur, c.t, c.p, chord, guess, f.t) {
                // a fixed point within a quarter frame after the grid key
                // takes the grid key's place
                // (judged by path time, at the last step's pace: the path
                // may loop back near the fixed point long before it)
                let rest = (f.t - t) / (t - c.t) * (tg - c.tau);
                if f.kind == Kind::End || rest >= quarter || rest.is_nan() {
                    found = Some(Key {
                        tau: tg,
                        m: mg,
                        sigma: sg,
                        t,
                        p,
                        gi: c.gi + 1,
                        fixed: false,
                    });
                }
            }
        }
        if let Some(k) = found {
            if detect && !c.fixed {
                if let Some(pv) = prev.filter(|pv| !pv.fixed) {
                    let (a, b) = (c.p - pv.p, k.p - c.p);
                    if a != DVec3::ZERO
                        && b != DVec3::ZERO
                        && a.angle_between(b) > SHARP_TURN_RAD
                        && k.t > pv.t
                    {
                        let apex = golden_min(|t| -curvature(path, t), pv.t, k.t, 60);
                        if apex > pv.t && apex < k.t && apex < f.t {
                            fixed.insert(
                                j,
                                Fixed {
                                    kind: Kind::Corner,
                                    t: apex,
                                    p: f32_round3(path.position(apex)),
                                    base: warp.output_time(apex),
                                    tau: f64::NAN,
                                    hold: 0.0,
                                    label: f64::NAN,
                                },
                            );
                            if !c.fixed {
                                seq.pop();
                            }
                            c = pv;
                            prev = None;
                            continue;
                        }
                    }
                }
            }
            if k.t > c.t {
                dt_guess = k.t - c.t;
            }
            prev = Some(c);
            c = k;
            seq.push(Item::Grid(k.gi - 1));
            memo[k.gi - 1] = k.t;
            continue;
        }
        // the fixed point comes next
        let sf = c.sigma + (f.p - c.p).length() / rho;
        fixed[j].label = sf;
        seq.push(Item::Fixed(j));
        if f.kind == Kind::End {
            let last = fixed.len() - 1;
            fixed[last].tau = c.tau + (warp.moving_clock_at(sf) - c.m).max(0.0);
            return sf - warp.length();
        }
        let mf = warp.moving_clock_at(sf).max(c.m);
        let tau = c.tau + (mf - c.m);
        fixed[j].tau = tau;
        prev = Some(c);
        c = Key {
            tau,
            m: mf,
            sigma: sf,
            t: f.t,
            p: f.p,
            gi: c.gi,
            fixed: true,
        };
        j += 1;
        if f.kind == Kind::HoldStart && fixed[j].kind == Kind::HoldEnd {
            let end = fixed[j];
            c.tau = tau + end.hold;
            c.t = end.t;
            c.p = end.p;
            fixed[j].tau = c.tau;
            fixed[j].label = sf;
            seq.push(Item::Fixed(j));
            j += 1;
        }
        if j >= fixed.len() {
            return sf - warp.length();
        }
    }
}

/// A march for ratio `rho` with the key order `seq` of an earlier march
/// kept (which grid keys are left out near fixed keys, and on which side of
/// a grid key each fixed key falls), so that the miss is continuous in `ρ`
/// and the secant method can close it. Returns the miss in scene units.
fn shoot_frozen(
    path: &CubicPath,
    warp: &TimeWarp<'_>,
    grid: &[f64],
    fixed: &mut [Fixed],
    rho: f64,
    (seq, memo): (&[Item], &mut [f64]),
) -> f64 {
    let (t0, _) = warp.domain();
    let mut cur = Cursor::new(path);
    let (mut tau, mut m, mut sigma) = (t0, 0.0, 0.0);
    let (mut t, mut p) = (fixed[0].t, fixed[0].p);
    if fixed.len() > 2 && fixed[1].kind == Kind::HoldEnd {
        tau = t0 + fixed[1].hold;
        (t, p) = (fixed[1].t, fixed[1].p);
        fixed[1].tau = tau;
    }
    // path time of the next fixed key and output time of the next grid key
    // after each item
    let mut next_fixed = vec![fixed[fixed.len() - 1].t; seq.len()];
    let mut next_grid = vec![f64::INFINITY; seq.len()];
    let (mut upcoming, mut upcoming_grid) = (fixed[fixed.len() - 1].t, f64::INFINITY);
    for (n, item) in seq.iter().enumerate().rev() {
        next_fixed[n] = upcoming;
        next_grid[n] = upcoming_grid;
        match item {
            Item::Fixed(j) => upcoming = fixed[*j].t,
            Item::Grid(i) => upcoming_grid = grid[*i],
        }
    }
    let mut dt_guess = 0.0;
    let mut miss = 0.0;
    let mut last_grid: Option<usize> = None;
    for (n, item) in seq.iter().enumerate() {
        match *item {
            Item::Grid(i) => {
                let tg = grid[i];
                let mg = m + (tg - tau);
                let sg = warp.distance_on_clock(mg);
                let chord = rho * (sg - sigma);
                let end = next_fixed[n];
                let guess = match last_grid {
                    Some(g) if memo[i] > memo[g] => memo[i] - memo[g],
                    _ => dt_guess,
                };
                let (tn, pn) = next_point(&mut cur, t, p, chord, guess, end)
                    .unwrap_or_else(|| (end, cur.position(end)));
                if tn > t {
                    dt_guess = tn - t;
                }
                memo[i] = tn;
                last_grid = Some(i);
                (tau, m, sigma, t, p) = (tg, mg, sg, tn, pn);
            }
            Item::Fixed(j) => {
                last_grid = None;
                let f = fixed[j];
                if f.kind == Kind::HoldEnd && j > 0 && fixed[j - 1].kind == Kind::HoldStart {
                    tau = fixed[j - 1].tau + f.hold;
                    (t, p) = (f.t, f.p);
                    fixed[j].tau = tau;
                    fixed[j].label = sigma;
                    continue;
                }
                let sf = sigma + (f.p - p).length() / rho;
                let mut mf = warp.moving_clock_at(sf).max(m);
                // the frozen order must still hold: a fixed key pushed past
                // the next grid key (a ratio far from the one the order
                // came from) goes midway instead
                let hi = next_grid[n];
                let landed = tau + (mf - m);
                if f.kind != Kind::End && (landed >= hi || landed.is_nan()) {
                    mf = m + 0.5 * (hi - tau).max(0.0);
                }
                fixed[j].tau = tau + (mf - m);
                fixed[j].label = sf;
                miss = sf - warp.length();
                (tau, m, sigma, t, p) = (tau + (mf - m), mf, sf, f.t, f.p);
            }
        }
    }
    miss
}

/// Sets the exact output time and distance label of every fixed key
/// (`fixed[..].tau`, `.label`) and adds the sharp-turn apexes; returns the
/// ratio `ρ` found, the indices of the grid times the march keeps and the
/// path time of each kept grid key (NaN for the others).
/// `grid`: the inner grid times (f32, increasing); `step`: the grid
/// spacing, seconds.
pub(super) fn time_fixed(
    path: &CubicPath,
    warp: &TimeWarp<'_>,
    grid: &[f64],
    step: f64,
    fixed: &mut Vec<Fixed>,
) -> (f64, Vec<usize>, Vec<f64>) {
    let length = warp.length();
    let scale = fixed
        .iter()
        .fold(0.0f64, |a, f| a.max(f.p.abs().max_element()));
    let tol = (MISS_REL_TOL * length).max(1e3 * f64::EPSILON * scale);
    let mut seq = Vec::with_capacity(grid.len() + fixed.len());
    let mut memo = vec![f64::NAN; grid.len()];
    let (mut x0, mut f0) = (
        RHO_START,
        shoot(
            path,
            warp,
            (grid, step),
            fixed,
            RHO_START,
            true,
            (&mut seq, &mut memo),
        ),
    );
    // (ratio, signed miss, fixed keys, key order) of the best march
    let mut best = (x0, f0, fixed.clone(), seq.clone(), memo.clone());
    // the miss falls by about L/ρ per unit of ρ
    let mut x1 = x0 + f0 * x0 / length;
    let mut frozen: Option<Vec<Item>> = None;
    for shot in 0..MAX_SHOTS {
        if best.1.abs() <= tol || !(x1.is_finite() && x1 > 0.0) {
            break;
        }
        if frozen.is_none() && shot >= FREE_SHOTS {
            // the key order flips where a fixed key crosses a quarter
            // frame, which makes the miss jump: keep the best order
            frozen = Some(best.3.clone());
            *fixed = best.2.clone();
            (x0, f0) = (best.0, best.1);
            x1 = x0 + f0 * x0 / length;
        }
        let f1 = match &frozen {
            Some(order) => shoot_frozen(path, warp, grid, fixed, x1, (order, &mut memo)),
            None => shoot(
                path,
                warp,
                (grid, step),
                fixed,
                x1,
                false,
                (&mut seq, &mut memo),
            ),
        };
        if f1.abs() < best.1.abs() {
            let order = frozen.clone().unwrap_or_else(|| seq.clone());
            best = (x1, f1, fixed.clone(), order, memo.clone());
        }
        if f1 == f0 {
            break;
        }
        let x2 = x1 - f1 * (x1 - x0) / (f1 - f0);
        (x0, f0, x1) = (x1, f1, x2);
    }
    *fixed = best.2;
    let kept = best
        .3
        .iter()
        .filter_map(|x| match x {
            Item::Grid(i) => Some(*i),
            Item::Fixed(_) => None,
        })
        .collect();
    (best.0, kept, best.4)
}
