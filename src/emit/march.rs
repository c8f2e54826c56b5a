//! Output times of the fixed keys (corners, hold ends, sharp-turn apexes)
//! by one march along the whole channel.
//!
//! For a trial ratio `ρ` the keys are marched in output-time order from the
//! first key: each grid key lands on the path at chord `ρ·Δσ` from the key
//! before it (`Δσ` the eased distance over the interval, on the moving
//! clock), and when the next fixed point comes before the next grid key
//! (or within [`FIXED_GAP_STEPS`] of a step after it; grid keys that close
//! after it are left out too) it is reached by its own chord:
//! its output time is where the eased distance reaches `σ + chord/ρ`. A
//! hold then lasts its own duration. The miss at the far end, `σ_end − L`
//! (the eased distance at which the last key would be reached, less the
//! path length), falls as `ρ` grows; `ρ` is found by the secant method on
//! it (its slope kept within a factor 4 of the expected `−L/ρ`, since the
//! miss jumps a little where the key order changes), with a hysteresis on
//! those order decisions ([`STICKY_GAP_STEPS`]) and, after eight marches,
//! the order frozen (a shooting method: Stoer & Bulirsch, *Introduction to
//! Numerical Analysis*, §7.3). What the best march still misses is spread over the
//! whole channel by scaling the distance labels. The first march also
//! finds the sharp turns: where two consecutive
//! chords turn by more than [`SHARP_TURN_RAD`] a fixed point is put at the
//! largest curvature between the neighbouring keys, and the march steps
//! back one key.

use super::chord::{next_point, Cursor};
use super::linear::{Fixed, Kind};
use super::{f32_round3, f32_ulp};
use crate::curve::{CubicPath, Curve};
use crate::geometry::distance_to_segment;
use crate::numeric::golden::golden_min;
use crate::retime::TimeWarp;
use glam::DVec3;

/// Grid keys closer than this many grid steps to a fixed key are left out
/// in the first march (dimensionless; a short chord makes the f32 rounding
/// of its end points a larger fraction of it). Half a frame, the shortest
/// interval the grid itself leaves at the end: over 1,200 channels of the
/// benchmark generator (seeds 1, 3, 5, 7, 11; 2,500 to 10,000 keys) 0.35
/// left 43 channels above 1e-4 (worst 7.1e-4) and 0.5 leaves 16 (worst
/// 4.2e-4); 0.6 left one seed-1 channel at 3.7e-3 (a longer chord next to
/// a fixed key can reach across a curl). The price is intervals of up to
/// 1.5 frames next to sharp-turn apexes, whose sagitta raises LINEAR
/// `keys_off` where input keys cannot be fixed: 3 to 10 of the 200
/// seed-1 channels of 2,500 keys above 1e-4.
pub const FIXED_GAP_STEPS: f64 = 0.5;

/// The bounds that replace [`FIXED_GAP_STEPS`] in later marches for a
/// fixed key whose neighbouring grid key was kept (lower) or left out
/// (upper) in the march before (grid steps): a hysteresis, so the key order
/// does not flip back and forth between marches of nearly equal ratios and
/// the miss stays continuous where the secant works.
pub const STICKY_GAP_STEPS: (f64, f64) = (0.45, 0.6);

/// The march's miss also counts as closed within this fraction of the
/// distance of the last stretch, which is placed again with its own ratio
/// and so takes up the miss (dimensionless: its speed error).
pub const MISS_ABSORB_REL: f64 = 1e-6;

/// cos([`SHARP_TURN_RAD`]): two chords turn by more than that angle when
/// their dot product is below this times their lengths' product.
const COS_SHARP_TURN: f64 = 0.877_582_561_890_372_8;

/// Golden-section steps for a sharp turn's apex: they shrink the search
/// interval (two key intervals) by 0.618⁴⁰ ≈ 4e-9 of it; the apex is only
/// wanted near the largest curvature, not at it to the last digit.
const APEX_ITERATIONS: usize = 40;

/// Largest number of trial ratios.
const MAX_SHOTS: usize = 40;

/// The march's miss counts as closed within this fraction of the path
/// length (dimensionless). The miss left is spread over the channel by
/// scaling the distance labels, which moves the fixed keys by up to this
/// fraction of the duration against the grid; the stretches' polyline
/// lengths change far less than the 1e-4 speed target from that (on the
/// benchmark's 200 long channels 1e-6 and 1e-9 leave the same worst
/// channel, 4.4e-4, with 3.9 and 5.3 marches after the first).
pub const MISS_REL_TOL: f64 = 1e-6;

/// Trial ratios before the key order is frozen.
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

/// What the last march did next to one fixed key: whether it left out the
/// grid key just before it and the grid keys just after it (`None`: not
/// reached yet).
type Sticky = [Option<bool>; 2];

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
    /// Path time of this grid key in the previous march (NaN if none).
    old: f64,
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
/// steps change far less between marches than the keys' places, so this
/// is the step from `c`'s old place, `c.old`, to the next key's), else the
/// last step taken.
fn memo_guess(memo: &[f64], c: &Key, last: f64) -> f64 {
    if !c.fixed && c.gi < memo.len() {
        let dt = memo[c.gi] - c.old;
        if dt > 0.0 {
            return dt;
        }
    }
    last
}

/// Starts a march at output time `t0`: the first key, and the end of a
/// hold at the very start; returns the output time reached and the index
/// of the next fixed key.
fn start(fixed: &mut [Fixed], t0: f64) -> (f64, usize) {
    fixed[0].tau = t0;
    fixed[0].label = 0.0;
    if fixed.len() > 2 && fixed[1].kind == Kind::HoldEnd {
        fixed[1].tau = t0 + fixed[1].hold;
        fixed[1].label = 0.0;
        return (fixed[1].tau, 2);
    }
    (t0, 1)
}

/// Where the march reaches fixed key `f` by its own chord from the point
/// `from`, at eased distance `sigma` and moving clock `m`: the distance
/// label `sigma + |f − from|/ρ` and the moving clock there (not before
/// `m`).
fn reach(
    warp: &TimeWarp<'_>,
    (sigma, m): (f64, f64),
    from: DVec3,
    f: &Fixed,
    rho: f64,
) -> (f64, f64) {
    let label = sigma + (f.p - from).length() / rho;
    (label, warp.moving_clock_at(label).max(m))
}

/// The apex of a sharp turn at key `b` between keys `a` and `c` (points
/// and path times): when the chords `a → b` and `b → c` turn by more than
/// [`SHARP_TURN_RAD`], the path time of the largest curvature strictly
/// between `a` and `c`.
fn sharp_turn(
    path: &CubicPath,
    (pa, ta): (DVec3, f64),
    (pb, _): (DVec3, f64),
    (pc, tc): (DVec3, f64),
) -> Option<f64> {
    let (u, v) = (pb - pa, pc - pb);
    if u == DVec3::ZERO
        || v == DVec3::ZERO
        || u.dot(v) >= COS_SHARP_TURN * (u.length() * v.length())
        || tc <= ta
    {
        return None;
    }
    let apex = golden_min(|t| -curvature(path, t), ta, tc, APEX_ITERATIONS);
    (apex > ta && apex < tc).then_some(apex)
}

/// A chord between two fixed keys whose stretch of path, inside one
/// segment of the curve, is more than this many times longer than the
/// chord gets an apex in the first march (dimensionless): the path loops
/// out and back (two keys at one point with tangents that leave it, as
/// CUBICSPLINE input can have) and the chord would skip the loop.
pub const LOOP_ARC_RATIO: f64 = 4.0;

/// The apex of a loop or hairpin inside one segment of the curve between
/// the fixed keys `a` and `b` (points and path times) that a chord from
/// `a` to `b` would skip: when
/// the arc between them is more than [`LOOP_ARC_RATIO`] times their chord
/// and at least half of `frame` (the distance of a mean frame, scene
/// units; a shorter loop costs less than it would cost the f32 rounding
/// of the short intervals an apex brings, which must also stay within
/// the 1e-4 speed target), the path time strictly between them farthest
/// from the chord (golden-section search).
fn loop_apex(
    path: &CubicPath,
    warp: &TimeWarp<'_>,
    (pa, ta): (DVec3, f64),
    (pb, tb): (DVec3, f64),
    frame: f64,
) -> Option<f64> {
    // (only within one segment of the curve: where an input key lies
    // between them, the turn is one of the keys themselves, which knots
    // and sharp-turn apexes follow; an apex there led a zigzag keyed
    // about as densely as the frames from 6.4e-6 to 8.2e-2)
    let knots = path.knots();
    let next_knot = knots.partition_point(|&k| k <= ta);
    if tb <= ta || knots.get(next_knot).is_some_and(|&k| k < tb) {
        return None;
    }
    let arc = warp.arc_length_at(tb) - warp.arc_length_at(ta);
    let ulp = f32_ulp(pa.abs().max_element().max(pb.abs().max_element()));
    if !(arc > LOOP_ARC_RATIO * (pb - pa).length() && arc >= 0.5 * frame)
        || 2.0 * ulp > LOOP_SPEED_GUARD * 0.25 * arc
    {
        return None;
    }
    let apex = golden_min(
        |t| -distance_to_segment(path.position(t), pa, pb),
        ta,
        tb,
        APEX_ITERATIONS,
    );
    (apex > ta && apex < tb).then_some(apex)
}

/// A fixed key at the apex at path time `t`, not yet timed.
fn apex_key(path: &CubicPath, warp: &TimeWarp<'_>, t: f64) -> Fixed {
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

/// The f32 rounding of the two chords of a loop's apex (each about half
/// the loop, a quarter where it is lopsided) may cost at most this much
/// speed (dimensionless; the 1e-4 LINEAR speed target).
const LOOP_SPEED_GUARD: f64 = 1e-4;

/// One march for ratio `rho` (see the module docs): sets every fixed key's
/// exact output time in `fixed[..].tau` and returns the miss in scene
/// units. With `detect`, sharp-turn apexes are added to `fixed`.
fn shoot(
    path: &CubicPath,
    warp: &TimeWarp<'_>,
    (grid, scale, step): (&[f64], &[f64], f64),
    fixed: &mut Vec<Fixed>,
    rho: f64,
    detect: bool,
    (seq, memo, sticky): (&mut Vec<Item>, &mut [f64], &mut Vec<Sticky>),
) -> f64 {
    seq.clear();
    sticky.resize(fixed.len(), [None; 2]);
    let (g_lo, g_mid, g_hi) = (
        STICKY_GAP_STEPS.0 * step,
        FIXED_GAP_STEPS * step,
        STICKY_GAP_STEPS.1 * step,
    );
    let gap_of = |was: Option<bool>| match was {
        None => g_mid,
        Some(true) => g_hi,
        Some(false) => g_lo,
    };
    let (t0, _) = warp.domain();
    // the distance of a mean frame
    let frame = if warp.moving_time() > 0.0 {
        warp.length() / warp.moving_time() * step
    } else {
        0.0
    };
    let mut cur = Cursor::new(path);
    let mut c = Key {
        tau: t0,
        m: 0.0,
        sigma: 0.0,
        t: fixed[0].t,
        p: fixed[0].p,
        gi: 0,
        fixed: true,
        old: f64::NAN,
    };
    let mut j;
    (c.tau, j) = start(fixed, t0);
    (c.t, c.p) = (fixed[j - 1].t, fixed[j - 1].p);
    let mut prev: Option<Key> = None;
    let mut dt_guess = 0.0;
    loop {
        let f = fixed[j];
        if c.fixed {
            let gap = gap_of(sticky[j - 1][1]);
            let mut skipped = false;
            while c.gi < grid.len() && grid[c.gi] <= c.tau + gap * scale[c.gi] {
                skipped |= grid[c.gi] > c.tau;
                c.gi += 1;
            }
            sticky[j - 1][1] = Some(skipped);
        }
        while c.gi < grid.len() && grid[c.gi] <= c.tau {
            c.gi += 1;
        }
        let mut found = None;
        let mut replaced = false;
        if let Some(&tg) = grid.get(c.gi) {
            let mg = c.m + (tg - c.tau);
            let sg = warp.distance_on_clock(mg);
            let chord = rho * (sg - c.sigma);
            let guess = memo_guess(memo, &c, dt_guess);
            if let Some((t, p, _)) = next_point(&mut cur, c.t, c.p, chord, guess, f.t) {
                // a fixed point within FIXED_GAP_STEPS (or its sticky
                // bounds) after the grid key takes the grid key's place
                // (judged by path time, at the last step's pace: the path
                // may loop back near the fixed point long before it)
                let mut rest = (f.t - t) / (t - c.t) * (tg - c.tau);
                if rest < step * scale[c.gi] {
                    // near: where the fixed key would land if it came next
                    rest = reach(warp, (sg, mg), p, &f, rho).1 - mg;
                }
                // (only the grid key just before it: with keys the ease
                // refinement added, more may come first)
                let adjacent = grid.get(c.gi + 1).is_none_or(|&next| tg + rest < next);
                if f.kind == Kind::End
                    || rest >= gap_of(sticky[j][0]) * scale[c.gi]
                    || rest.is_nan()
                    || !adjacent
                {
                    found = Some(Key {
                        tau: tg,
                        m: mg,
                        sigma: sg,
                        t,
                        p,
                        gi: c.gi + 1,
                        fixed: false,
                        old: memo[c.gi],
                    });
                } else {
                    replaced = true;
                }
            }
        }
        // the next key, if the march found one, or the fixed key
        let next = found.map_or((f.p, f.t), |k| (k.p, k.t));
        // a sharp turn at `c` on the way to the next key gets an apex
        // (before a knot too: a knot is a smooth point, and a chord to it
        // would cut the turn before it)
        if detect && !c.fixed && (found.is_some() || f.kind == Kind::Knot) {
            if let Some(apex) = prev
                .filter(|pv| !pv.fixed)
                .and_then(|pv| sharp_turn(path, (pv.p, pv.t), (c.p, c.t), next))
                .filter(|&apex| apex < f.t)
            {
                sticky.insert(j, [None; 2]);
                fixed.insert(j, apex_key(path, warp, apex));
                seq.pop();
                c = prev.unwrap_or(c);
                prev = None;
                continue;
            }
        }
        if let Some(k) = found {
            if k.t > c.t {
                dt_guess = k.t - c.t;
            }
            prev = Some(c);
            c = k;
            seq.push(Item::Grid(k.gi - 1));
            memo[k.gi - 1] = k.t;
            continue;
        }
        // the fixed point comes next: by a chord that would skip a loop or
        // hairpin, an apex first
        if detect && c.fixed && f.kind != Kind::HoldEnd {
            if let Some(apex) = loop_apex(path, warp, (c.p, c.t), (f.p, f.t), frame) {
                sticky.insert(j, [None; 2]);
                fixed.insert(j, apex_key(path, warp, apex));
                continue;
            }
        }
        sticky[j][0] = Some(replaced);
        let (sf, mf) = reach(warp, (c.sigma, c.m), c.p, &f, rho);
        fixed[j].label = sf;
        seq.push(Item::Fixed(j));
        let tau = c.tau + (mf - c.m);
        if f.kind == Kind::End {
            let last = fixed.len() - 1;
            fixed[last].tau = tau;
            return sf - warp.length();
        }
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
            old: f64::NAN,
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
/// and the secant method can close it. Returns the miss in scene units
/// and the number of keys where the order had to be forced (a fixed key
/// pushed past the next grid key, or a grid key the path has no room for
/// before the next fixed key).
fn shoot_frozen(
    path: &CubicPath,
    warp: &TimeWarp<'_>,
    grid: &[f64],
    fixed: &mut [Fixed],
    rho: f64,
    (seq, memo): (&[Item], &mut [f64]),
) -> (f64, usize) {
    let (t0, _) = warp.domain();
    let mut guards = 0;
    let mut cur = Cursor::new(path);
    let (mut tau, first) = start(fixed, t0);
    let (mut m, mut sigma) = (0.0, 0.0);
    let (mut t, mut p) = (fixed[first - 1].t, fixed[first - 1].p);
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
    // path time of the last grid key in the previous march
    let mut last_old = f64::NAN;
    for (n, item) in seq.iter().enumerate() {
        match *item {
            Item::Grid(i) => {
                let tg = grid[i];
                let mg = m + (tg - tau);
                let sg = warp.distance_on_clock(mg);
                let chord = rho * (sg - sigma);
                let end = next_fixed[n];
                let guess = match last_grid {
                    Some(_) if memo[i] > last_old => memo[i] - last_old,
                    _ => dt_guess,
                };
                last_old = memo[i];
                // (a grid key the path has no room for before the next
                // fixed key breaks the frozen order as a fixed key pushed
                // past a grid key does: the march is not consistent there)
                let (tn, pn, _) =
                    next_point(&mut cur, t, p, chord, guess, end).unwrap_or_else(|| {
                        guards += 1;
                        (end, cur.position(end), DVec3::ZERO)
                    });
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
                let (sf, mut mf) = reach(warp, (sigma, m), p, &f, rho);
                // the frozen order must still hold: a fixed key pushed past
                // the next grid key (a ratio far from the one the order
                // came from) goes midway instead
                let hi = next_grid[n];
                let landed = tau + (mf - m);
                if f.kind != Kind::End && (landed >= hi || landed.is_nan()) {
                    mf = m + 0.5 * (hi - tau).max(0.0);
                    guards += 1;
                }
                fixed[j].tau = tau + (mf - m);
                fixed[j].label = sf;
                miss = sf - warp.length();
                (tau, m, sigma, t, p) = (tau + (mf - m), mf, sf, f.t, f.p);
            }
        }
    }
    (miss, guards)
}

/// Times the fixed keys again from their distance labels scaled so that
/// the last one is reached exactly at the path length: what the best march
/// still missed is spread over the whole channel (every stretch's ratio
/// changes by the same factor) instead of landing on the last stretch.
/// The labels are scaled too; returns the factor by which that changes
/// the ratio.
fn close(warp: &TimeWarp<'_>, fixed: &mut [Fixed]) -> f64 {
    let n = fixed.len();
    let end = fixed[n - 1].label;
    if !(end.is_finite() && end > 0.0) || fixed.iter().any(|f| !f.label.is_finite()) {
        return 1.0;
    }
    let scale = warp.length() / end;
    for f in fixed.iter_mut() {
        f.label *= scale;
    }
    let clock = |label: f64| warp.moving_clock_at(label);
    for j in 1..n {
        let (a, b) = (fixed[j - 1], fixed[j]);
        fixed[j].tau = if b.kind == Kind::HoldEnd && (j == 1 || a.kind == Kind::HoldStart) {
            a.tau + b.hold
        } else {
            a.tau + (clock(b.label) - clock(a.label)).max(0.0)
        };
    }
    1.0 / scale
}

/// The distance the last stretch covers (scene units over ρ), or 0 when it
/// is a hold: the last stretch is placed again with its own ratio, so a
/// miss `δ` of the march costs it a speed error of about `δ` over this.
fn absorb(fixed: &[Fixed], length: f64) -> f64 {
    let n = fixed.len();
    if n < 2 || fixed[n - 2].kind == Kind::HoldStart {
        return 0.0;
    }
    (length - fixed[n - 2].label).max(0.0)
}

/// Sets the exact output time and distance label of every fixed key
/// (`fixed[..].tau`, `.label`) and adds the sharp-turn apexes; returns the
/// ratio `ρ` found (as the closing leaves it), the indices of the grid times the march keeps and the
/// path time of each kept grid key (NaN for the others).
/// `grid`: the inner grid times (f32, increasing), with each one's local
/// spacing over the grid step (`scale`: 1 except for keys the ease
/// refinement added, whose gaps to fixed keys shrink with it); `step`: the
/// grid spacing, seconds.
pub(super) fn time_fixed(
    path: &CubicPath,
    warp: &TimeWarp<'_>,
    (grid, spacing, step): (&[f64], &[f64], f64),
    fixed: &mut Vec<Fixed>,
) -> (f64, Vec<usize>, Vec<f64>) {
    let length = warp.length();
    let size = fixed
        .iter()
        .fold(0.0f64, |a, f| a.max(f.p.abs().max_element()));
    let tol = (MISS_REL_TOL * length).max(1e3 * f64::EPSILON * size);
    let mut seq = Vec::with_capacity(grid.len() + fixed.len());
    let mut memo = vec![f64::NAN; grid.len()];
    let mut sticky = Vec::new();
    let (mut x0, mut f0) = (
        RHO_START,
        shoot(
            path,
            warp,
            (grid, spacing, step),
            fixed,
            RHO_START,
            true,
            (&mut seq, &mut memo, &mut sticky),
        ),
    );
    // (ratio, signed miss, fixed keys, key order) of the best march
    let mut best = (x0, f0, fixed.clone(), seq.clone(), memo.clone());
    // the miss falls by about L/ρ per unit of ρ
    let mut x1 = x0 + f0 * x0 / length;
    let mut frozen: Option<Vec<Item>> = None;
    for shot in 0..MAX_SHOTS {
        if best.1.abs() <= tol.max(MISS_ABSORB_REL * absorb(&best.2, length))
            || !(x1.is_finite() && x1 > 0.0)
        {
            break;
        }
        if frozen.is_none() && shot >= FREE_SHOTS {
            // the key order flips where a fixed key crosses the gap
            // line, which makes the miss jump: keep the best order
            frozen = Some(best.3.clone());
            *fixed = best.2.clone();
            // (with the best march's step guesses too: a later march's
            // guesses can lead a chord solve onto another branch of a
            // tight curl, and the frozen march would not reproduce the
            // best one's miss)
            memo.copy_from_slice(&best.4);
            (x0, f0) = (best.0, best.1);
            x1 = x0 + f0 * x0 / length;
        }
        let (f1, guards) = match &frozen {
            Some(order) => shoot_frozen(path, warp, grid, fixed, x1, (order, &mut memo)),
            None => (
                shoot(
                    path,
                    warp,
                    (grid, spacing, step),
                    fixed,
                    x1,
                    false,
                    (&mut seq, &mut memo, &mut sticky),
                ),
                0,
            ),
        };
        // a march whose frozen order had to be forced is not consistent
        // at the forced keys: never the best
        if guards == 0 && f1.abs() < best.1.abs() {
            let order = frozen.clone().unwrap_or_else(|| seq.clone());
            best = (x1, f1, fixed.clone(), order, memo.clone());
        }
        // (a frozen march closed by forcing its order cannot do better)
        if f1 == f0 || (guards > 0 && f1.abs() <= tol) {
            break;
        }
        // the secant's slope unless it strays from the expected -L/ρ (the
        // miss jumps where the key order flips, which would send it far;
        // a frozen order can still need guards far from its own ratio)
        let expected = -length / x1;
        let secant = (f1 - f0) / (x1 - x0);
        let slope = if secant / expected > 0.25 && secant / expected < 4.0 {
            secant
        } else {
            expected
        };
        let x2 = x1 - f1 / slope;
        (x0, f0, x1) = (x1, f1, x2);
    }
    *fixed = best.2;
    let rho = best.0 * close(warp, fixed);
    let kept = best
        .3
        .iter()
        .filter_map(|x| match x {
            Item::Grid(i) => Some(*i),
            Item::Fixed(_) => None,
        })
        .collect();
    (rho, kept, best.4)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::emit::linear::SHARP_TURN_RAD;

    #[test]
    fn cos_sharp_turn_is_the_cosine_of_the_angle() {
        assert!((COS_SHARP_TURN - SHARP_TURN_RAD.cos()).abs() <= f64::EPSILON);
    }
}
