//! LINEAR timing: the output times of the fixed keys (corners, hold ends,
//! apexes, knots) by one march along the whole channel, shot for the
//! chord ratio `ρ`.
//!
//! For a trial ratio `ρ` the keys are marched in output-time order from the
//! first key (`march`): each grid key lands on the path at chord `ρ·Δσ`
//! from the key before it (`Δσ` the eased distance over the interval, on
//! the moving clock), and when the next fixed point comes before the next
//! grid key (or within [`FIXED_GAP_STEPS`] of a step after it; grid keys
//! that close after it are left out too) it is reached by its own chord:
//! its output time is where the eased distance reaches `σ + chord/ρ`. A
//! hold then lasts its own duration. The miss at the far end, `σ_end − L`
//! (the eased distance at which the last key would be reached, less the
//! path length), falls as `ρ` grows; `ρ` is found by the secant method on
//! it (its slope kept within [`SLOPE_RANGE`] of the expected `−L/ρ`, since
//! the miss jumps a little where the key order changes), with a hysteresis
//! on those order decisions and, after [`FREE_SHOTS`] marches, the order
//! frozen (a shooting method: Stoer & Bulirsch, *Introduction to Numerical
//! Analysis*, §7.3). What the best march still misses is spread over the
//! whole channel by scaling the distance labels ([`close`]). The first
//! march also finds the sharp turns and loops (`turns`): an apex is put
//! there, and at a sharp turn the march steps back one key.
//!
//! This search is not the stretches' (`stretches::place`): that one is
//! bracketed and steps by Newton with the march's sensitivity; this one is
//! an unbracketed secant whose function changes when the order freezes.
//!
//! [`FIXED_GAP_STEPS`]: super::targets::FIXED_GAP_STEPS

mod march;
mod turns;

use super::anchors::{Fixed, Kind};
use super::schedule::Refined;
use super::shared::RHO_START;
use crate::curve::CubicPath;
use crate::retime::TimeWarp;
use crate::targets::Targets;
use march::{shoot, shoot_frozen, Channel, Item, Memory};

/// The march's miss counts as closed within this fraction of the path
/// length (dimensionless); the rest is spread over the channel by scaling
/// the labels, far below the speed target.
const MISS_REL_TOL: f64 = 1e-6;

/// The miss's own rounding floor: this many f64 epsilons of the largest
/// coordinate (scene units per unit of coordinate).
const MISS_FLOOR_EPS: f64 = 1e3 * f64::EPSILON;

/// The miss also counts as closed within this fraction of the distance of
/// the last stretch, which is placed again with its own ratio and so takes
/// up the miss (dimensionless: its speed error).
const MISS_ABSORB_REL: f64 = 1e-6;

/// Largest number of trial ratios.
const MAX_SHOTS: usize = 40;

/// Trial ratios before the key order is frozen.
const FREE_SHOTS: usize = 8;

/// The secant's slope is used while it is within this range of times the
/// expected `−L/ρ` (dimensionless: a factor 4 either way); else the
/// expected slope.
const SLOPE_RANGE: (f64, f64) = (0.25, 4.0);

/// What LINEAR timing found.
pub(super) struct Timed {
    /// The ratio `ρ` found, as the closing leaves it (dimensionless).
    pub rho: f64,
    /// The indices of the grid times the march keeps.
    pub kept: Vec<usize>,
    /// The path time of each kept grid key (NaN for the others), seconds.
    pub path_times: Vec<f64>,
}

/// A march worth keeping: its ratio and signed miss, and what reproduces
/// it (the fixed keys as it timed them, its key order and step guesses).
struct Shot {
    rho: f64,
    miss: f64,
    fixed: Vec<Fixed>,
    order: Vec<Item>,
    memo: Vec<f64>,
}

/// The secant iteration on the miss: the last two ratios, the miss at the
/// first, and the next ratio to try.
struct Secant {
    x0: f64,
    f0: f64,
    x1: f64,
}

impl Secant {
    /// From the march at `x0` with miss `f0`: the miss falls by about
    /// `L/ρ` per unit of ρ (`length`: `L`).
    fn from(x0: f64, f0: f64, length: f64) -> Secant {
        Secant {
            x0,
            f0,
            x1: x0 + f0 * x0 / length,
        }
    }

    /// Takes the miss `f1` at `x1`: the secant's slope unless it strays
    /// from the expected `−L/ρ` (the miss jumps where the key order flips,
    /// which would send it far; a frozen order can still need guards far
    /// from its own ratio).
    fn step(&mut self, f1: f64, length: f64) {
        let Secant { x0, f0, x1 } = *self;
        let expected = -length / x1;
        let secant = (f1 - f0) / (x1 - x0);
        let slope = if secant / expected > SLOPE_RANGE.0 && secant / expected < SLOPE_RANGE.1 {
            secant
        } else {
            expected
        };
        let x2 = x1 - f1 / slope;
        *self = Secant {
            x0: x1,
            f0: f1,
            x1: x2,
        };
    }
}

/// Sets the exact output time and distance label of every fixed key
/// (`fixed[..].tau`, `.label`) and adds the apexes; `grid`: the inner grid
/// times with each one's local spacing, `step`: the grid spacing, seconds.
pub(super) fn time_fixed(
    path: &CubicPath,
    warp: &TimeWarp,
    (grid, step): (&Refined, f64),
    fixed: &mut Vec<Fixed>,
    targets: &Targets,
) -> Timed {
    let ch = Channel {
        path,
        warp,
        grid: &grid.times,
        scale: &grid.scale,
        step,
        loop_guard: targets.loop_speed_guard(),
    };
    let best = search(&ch, fixed);
    *fixed = best.fixed;
    let rho = best.rho * close(warp, fixed);
    let kept = best
        .order
        .iter()
        .filter_map(|x| match x {
            Item::Grid(i) => Some(*i),
            Item::Fixed(_) => None,
        })
        .collect();
    Timed {
        rho,
        kept,
        path_times: best.memo,
    }
}

/// The best march over `ch` (see the module docs), starting from the fixed
/// keys `fixed` (left as the last march timed them).
fn search(ch: &Channel<'_>, fixed: &mut Vec<Fixed>) -> Shot {
    let length = ch.warp.length();
    let size = fixed
        .iter()
        .fold(0.0f64, |a, f| a.max(f.p.abs().max_element()));
    let tol = (MISS_REL_TOL * length).max(MISS_FLOOR_EPS * size);
    let (mut best, mut mem) = first_shot(ch, fixed);
    let miss = best.miss;
    let mut sec = Secant::from(RHO_START, miss, length);
    let mut frozen: Option<Vec<Item>> = None;
    for shot in 0..MAX_SHOTS {
        if best.miss.abs() <= tol.max(MISS_ABSORB_REL * absorb(&best.fixed, length))
            || !(sec.x1.is_finite() && sec.x1 > 0.0)
        {
            break;
        }
        if frozen.is_none() && shot >= FREE_SHOTS {
            // the key order flips where a fixed key crosses the gap line,
            // which makes the miss jump: keep the best order (with its step
            // guesses: a later march's can lead a chord solve onto another
            // branch of a tight curl, and the frozen march would not
            // reproduce the best one's miss)
            frozen = Some(best.order.clone());
            *fixed = best.fixed.clone();
            mem.memo.copy_from_slice(&best.memo);
            sec = Secant::from(best.rho, best.miss, length);
        }
        let out = match &frozen {
            Some(order) => shoot_frozen(ch, fixed, sec.x1, order, &mut mem.memo),
            None => shoot(ch, fixed, sec.x1, false, &mut mem),
        };
        // a march whose frozen order had to be forced is not consistent at
        // the forced keys: never the best
        if out.forced == 0 && out.miss.abs() < best.miss.abs() {
            best = Shot {
                rho: sec.x1,
                miss: out.miss,
                fixed: fixed.clone(),
                order: frozen.clone().unwrap_or_else(|| mem.seq.clone()),
                memo: mem.memo.clone(),
            };
        }
        // (a frozen march closed by forcing its order cannot do better)
        if out.miss == sec.f0 || (out.forced > 0 && out.miss.abs() <= tol) {
            break;
        }
        sec.step(out.miss, length);
    }
    best
}

/// The march at [`RHO_START`] that opens [`search`], with the memory the
/// later marches reuse.
fn first_shot(ch: &Channel<'_>, fixed: &mut Vec<Fixed>) -> (Shot, Memory) {
    let n = ch.grid.len();
    let mut mem = Memory {
        seq: Vec::with_capacity(n + fixed.len()),
        memo: vec![f64::NAN; n],
        sticky: Vec::new(),
    };
    let miss = shoot(ch, fixed, RHO_START, true, &mut mem).miss;
    let best = Shot {
        rho: RHO_START,
        miss,
        fixed: fixed.clone(),
        order: mem.seq.clone(),
        memo: mem.memo.clone(),
    };
    (best, mem)
}

/// Times the fixed keys again from their distance labels scaled so that
/// the last one is reached exactly at the path length: what the best march
/// still missed is spread over the whole channel (every stretch's ratio
/// changes by the same factor) instead of landing on the last stretch.
/// The labels are scaled too; returns the factor by which that changes
/// the ratio.
fn close(warp: &TimeWarp, fixed: &mut [Fixed]) -> f64 {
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
