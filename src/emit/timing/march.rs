//! One march along the whole channel for a trial ratio `ρ`: the free
//! march ([`shoot`]), which decides the key order (and, the first time,
//! adds the apexes), and the frozen march ([`shoot_frozen`]), which keeps
//! an earlier march's order so that the miss is continuous in `ρ`.

use super::super::anchors::{Fixed, Kind};
use super::super::chord::{next_point, Cursor, Hit};
use super::super::shared::FIXED_GAP_STEPS;
use super::turns::{loop_apex, sharp_turn};
use crate::curve::CubicPath;
use crate::retime::TimeWarp;
use glam::DVec3;

/// The bounds that replace [`FIXED_GAP_STEPS`] in later marches for a fixed
/// key whose neighbouring grid key was kept (lower) or left out (upper)
/// before (grid steps): a hysteresis, so the key order does not flip.
const STICKY_GAP_STEPS: (f64, f64) = (0.45, 0.6);

/// One key of a march, in output-time order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Item {
    /// The grid time of this index.
    Grid(usize),
    /// The fixed key of this index.
    Fixed(usize),
}

/// What the last free march did next to one fixed key (`None`: not
/// reached yet).
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Sticky {
    /// Whether the fixed key took the place of the grid key just before it.
    before: Option<bool>,
    /// Whether it left out grid keys just after it.
    after: Option<bool>,
}

/// The channel a march runs over, the same for every march.
pub(super) struct Channel<'a> {
    pub path: &'a CubicPath,
    pub warp: &'a TimeWarp,
    /// The inner grid times (f32, increasing), seconds.
    pub grid: &'a [f64],
    /// Each grid time's local spacing over the grid step (dimensionless: 1
    /// except for keys the ease refinement added, whose gaps shrink with it).
    pub scale: &'a [f64],
    /// The grid spacing, seconds.
    pub step: f64,
    /// The speed the f32 rounding of a loop apex's chords may cost
    /// (dimensionless).
    pub loop_guard: f64,
}

/// What carries from one march to the next.
pub(super) struct Memory {
    /// The key order of the last free march.
    pub seq: Vec<Item>,
    /// The path time of each grid key in the last march (NaN if none):
    /// the next march's step guesses.
    pub memo: Vec<f64>,
    /// Per fixed key, what the last free march did next to it.
    pub sticky: Vec<Sticky>,
}

/// How a march ended.
#[derive(Debug, Clone, Copy)]
pub(super) struct Outcome {
    /// The eased distance at which the last key is reached less the path
    /// length, scene units.
    pub miss: f64,
    /// Keys where a frozen order had to be forced (0 for a free march).
    pub forced: usize,
}

/// Where a march is.
#[derive(Debug, Clone, Copy)]
struct Place {
    /// Output time, seconds.
    tau: f64,
    /// Moving clock, seconds.
    m: f64,
    /// Eased distance label, scene units.
    sigma: f64,
    /// Path time, seconds.
    t: f64,
    p: DVec3,
}

impl Place {
    /// At fixed key `f`, output time `tau`, before anything is marched.
    fn at_fixed(tau: f64, f: &Fixed) -> Place {
        Place {
            tau,
            m: 0.0,
            sigma: 0.0,
            t: f.t,
            p: f.p,
        }
    }
}

/// One key of a free march.
#[derive(Debug, Clone, Copy)]
struct Key {
    at: Place,
    /// Index of the next grid time.
    gi: usize,
    fixed: bool,
    /// Path time of this grid key in the previous march (NaN if none).
    old: f64,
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

/// Where the march reaches fixed key `f` by its own chord from `at`: the
/// distance label `σ + |f − P|/ρ` and the moving clock there (not before
/// `at`'s).
fn reach(warp: &TimeWarp, at: &Place, f: &Fixed, rho: f64) -> (f64, f64) {
    let label = at.sigma + (f.p - at.p).length() / rho;
    (label, warp.moving_clock_at(label).max(at.m))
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

/// The gap after a fixed key within which grid keys are left out, seconds:
/// [`FIXED_GAP_STEPS`], or its sticky bounds where the last march kept
/// (`Some(false)`) or left out (`Some(true)`) the neighbouring grid key.
struct Gaps {
    lo: f64,
    mid: f64,
    hi: f64,
}

impl Gaps {
    fn new(step: f64) -> Gaps {
        Gaps {
            lo: STICKY_GAP_STEPS.0 * step,
            mid: FIXED_GAP_STEPS * step,
            hi: STICKY_GAP_STEPS.1 * step,
        }
    }

    fn of(&self, was: Option<bool>) -> f64 {
        match was {
            None => self.mid,
            Some(true) => self.hi,
            Some(false) => self.lo,
        }
    }
}

/// One free march for ratio `rho` (see the parent module's docs): sets
/// every fixed key's exact output time in `fixed[..].tau` and its label,
/// and records the key order in `mem`. With `detect`, sharp-turn and loop
/// apexes are added to `fixed`.
pub(super) fn shoot(
    ch: &Channel<'_>,
    fixed: &mut Vec<Fixed>,
    rho: f64,
    detect: bool,
    mem: &mut Memory,
) -> Outcome {
    mem.seq.clear();
    mem.sticky.resize(fixed.len(), Sticky::default());
    let warp = ch.warp;
    let (t0, _) = warp.domain();
    // the distance of a mean frame
    let frame = if warp.moving_time() > 0.0 {
        warp.length() / warp.moving_time() * ch.step
    } else {
        0.0
    };
    let (tau, j) = start(fixed, t0);
    let c = Key {
        at: Place::at_fixed(tau, &fixed[j - 1]),
        gi: 0,
        fixed: true,
        old: f64::NAN,
    };
    let march = FreeMarch {
        ch,
        fixed,
        mem,
        rho,
        detect,
        gaps: Gaps::new(ch.step),
        frame,
        cur: Cursor::new(ch.path),
        c,
        prev: None,
        j,
        dt_guess: 0.0,
    };
    Outcome {
        miss: march.run(),
        forced: 0,
    }
}

/// The state of one free march.
struct FreeMarch<'r, 'a> {
    ch: &'r Channel<'a>,
    fixed: &'r mut Vec<Fixed>,
    mem: &'r mut Memory,
    rho: f64,
    /// Whether apexes are added.
    detect: bool,
    gaps: Gaps,
    /// The distance of a mean frame, scene units.
    frame: f64,
    cur: Cursor<'a>,
    /// The key reached last, and the one before.
    c: Key,
    prev: Option<Key>,
    /// Index of the next fixed key.
    j: usize,
    /// The last path-time step taken, seconds.
    dt_guess: f64,
}

impl FreeMarch<'_, '_> {
    /// Marches to the last key; returns the miss (scene units).
    fn run(mut self) -> f64 {
        let grid = self.ch.grid;
        loop {
            let f = self.fixed[self.j];
            if f.kind == Kind::End && self.c.fixed && self.fixed[self.j - 1].kind == Kind::HoldStart
            {
                return self.reach_end_after_hold();
            }
            if self.c.fixed {
                self.leave_out_after_fixed();
            }
            while self.c.gi < grid.len() && grid[self.c.gi] <= self.c.at.tau {
                self.c.gi += 1;
            }
            let (found, replaced) = self.next_grid_key(&f);
            // a sharp turn at `c` on the way to the next key gets an apex
            // (before a knot too: a knot is a smooth point, and a chord to
            // it would cut the turn before it), and the march steps back
            if self.detect && !self.c.fixed && (found.is_some() || f.kind == Kind::Knot) {
                if let Some(apex) = self.sharp_turn_apex(&f, found) {
                    self.insert_apex(apex);
                    self.mem.seq.pop();
                    self.c = self.prev.unwrap_or(self.c);
                    self.prev = None;
                    continue;
                }
            }
            if let Some(k) = found {
                self.reach_grid_key(k);
                continue;
            }
            // the fixed key comes next: by a chord that would skip a loop
            // or hairpin, an apex first
            if self.detect && self.c.fixed && f.kind != Kind::HoldEnd {
                let c = self.c.at;
                let (path, warp) = (self.ch.path, self.ch.warp);
                let reach = (self.frame, self.ch.loop_guard);
                if let Some(apex) = loop_apex(path, warp, (c.p, c.t), (f.p, f.t), reach) {
                    self.insert_apex(apex);
                    continue;
                }
            }
            if let Some(miss) = self.reach_fixed_key(&f, replaced) {
                return miss;
            }
        }
    }

    /// After a fixed key: passes the grid keys within its gap (with the
    /// hysteresis of the last march), and records whether any was left out.
    fn leave_out_after_fixed(&mut self) {
        let (grid, scale) = (self.ch.grid, self.ch.scale);
        let gap = self.gaps.of(self.mem.sticky[self.j - 1].after);
        let c = &mut self.c;
        let mut skipped = false;
        while c.gi < grid.len() && grid[c.gi] <= c.at.tau + gap * scale[c.gi] {
            skipped |= grid[c.gi] > c.at.tau;
            c.gi += 1;
        }
        self.mem.sticky[self.j - 1].after = Some(skipped);
    }

    /// The next grid key, by its chord from `c`, unless fixed key `f` comes
    /// first; and whether `f` takes the grid key's place (it falls within
    /// its gap after it).
    fn next_grid_key(&mut self, f: &Fixed) -> (Option<Key>, bool) {
        let (ch, c) = (self.ch, self.c);
        let Some(&tg) = ch.grid.get(c.gi) else {
            return (None, false);
        };
        let mg = c.at.m + (tg - c.at.tau);
        let sg = ch.warp.distance_on_clock(mg);
        let chord = self.rho * (sg - c.at.sigma);
        let guess = memo_guess(&self.mem.memo, &c, self.dt_guess);
        let Some(Hit { t, p, .. }) = next_point(&mut self.cur, c.at.t, c.at.p, chord, guess, f.t)
        else {
            return (None, false);
        };
        let at = Place {
            tau: tg,
            m: mg,
            sigma: sg,
            t,
            p,
        };
        // a fixed point within FIXED_GAP_STEPS (or its sticky bounds) after
        // the grid key takes the grid key's place (judged by path time, at
        // the last step's pace: the path may loop back near the fixed point
        // long before it)
        let mut rest = (f.t - t) / (t - c.at.t) * (tg - c.at.tau);
        if rest < ch.step * ch.scale[c.gi] {
            // near: where the fixed key would land if it came next
            rest = reach(ch.warp, &at, f, self.rho).1 - mg;
        }
        // (only the grid key just before it: with keys the ease refinement
        // added, more may come first)
        let adjacent = ch.grid.get(c.gi + 1).is_none_or(|&next| tg + rest < next);
        if f.kind == Kind::End
            || rest >= self.gaps.of(self.mem.sticky[self.j].before) * ch.scale[c.gi]
            || rest.is_nan()
            || !adjacent
        {
            let old = self.mem.memo[c.gi];
            let key = Key {
                at,
                gi: c.gi + 1,
                fixed: false,
                old,
            };
            (Some(key), false)
        } else {
            (None, true)
        }
    }

    /// The apex of a sharp turn at `c` between the key before it (a grid
    /// key) and the next key (`found`, or fixed key `f`), if before `f`.
    fn sharp_turn_apex(&self, f: &Fixed, found: Option<Key>) -> Option<f64> {
        let next = found.map_or((f.p, f.t), |k| (k.at.p, k.at.t));
        let c = self.c.at;
        self.prev
            .filter(|pv| !pv.fixed)
            .and_then(|pv| sharp_turn(self.ch.path, (pv.at.p, pv.at.t), (c.p, c.t), next))
            .filter(|&apex| apex < f.t)
    }

    /// A fixed key at the apex at path time `t`, next.
    fn insert_apex(&mut self, t: f64) {
        self.mem.sticky.insert(self.j, Sticky::default());
        let apex = Fixed::apex(self.ch.path, self.ch.warp, t);
        self.fixed.insert(self.j, apex);
    }

    /// Moves on to grid key `k`.
    fn reach_grid_key(&mut self, k: Key) {
        if k.at.t > self.c.at.t {
            self.dt_guess = k.at.t - self.c.at.t;
        }
        self.prev = Some(self.c);
        self.c = k;
        self.mem.seq.push(Item::Grid(k.gi - 1));
        self.mem.memo[k.gi - 1] = k.at.t;
    }

    /// Ends a march whose last hold lasts to the end: nothing moves after
    /// the hold's start, so the miss is its label's, and the grid keys
    /// inside the hold are left out as inside any hold (marching them
    /// would clamp their distance at the path length and hide the miss).
    fn reach_end_after_hold(&mut self) -> f64 {
        let j = self.j;
        self.mem.sticky[j].before = Some(false);
        self.fixed[j].label = self.c.at.sigma;
        self.fixed[j].tau = self.fixed[j].base;
        self.mem.seq.push(Item::Fixed(j));
        self.c.at.sigma - self.ch.warp.length()
    }

    /// Moves on to fixed key `f` (through the hold it starts); `replaced`:
    /// whether it took the place of a grid key. Returns the miss when the
    /// march has reached the last key.
    fn reach_fixed_key(&mut self, f: &Fixed, replaced: bool) -> Option<f64> {
        let warp = self.ch.warp;
        let j = self.j;
        self.mem.sticky[j].before = Some(replaced);
        let (sf, mf) = reach(warp, &self.c.at, f, self.rho);
        self.fixed[j].label = sf;
        self.mem.seq.push(Item::Fixed(j));
        let tau = self.c.at.tau + (mf - self.c.at.m);
        if f.kind == Kind::End {
            let last = self.fixed.len() - 1;
            self.fixed[last].tau = tau;
            return Some(sf - warp.length());
        }
        self.fixed[j].tau = tau;
        self.prev = Some(self.c);
        self.c = Key {
            at: Place {
                tau,
                m: mf,
                sigma: sf,
                t: f.t,
                p: f.p,
            },
            gi: self.c.gi,
            fixed: true,
            old: f64::NAN,
        };
        self.j += 1;
        if f.kind == Kind::HoldStart && self.fixed[self.j].kind == Kind::HoldEnd {
            // a hold lasts its own duration
            let end = self.fixed[self.j];
            self.c.at.tau = tau + end.hold;
            self.c.at.t = end.t;
            self.c.at.p = end.p;
            self.fixed[self.j].tau = self.c.at.tau;
            self.fixed[self.j].label = sf;
            self.mem.seq.push(Item::Fixed(self.j));
            self.j += 1;
        }
        (self.j >= self.fixed.len()).then(|| sf - warp.length())
    }
}

/// A march for ratio `rho` with the key order `seq` of an earlier march
/// kept (which grid keys are left out near fixed keys, and on which side of
/// a grid key each fixed key falls), so that the miss is continuous in `ρ`
/// and the secant method can close it; `memo`: the step guesses, updated.
/// The outcome counts the keys where the order had to be forced (a fixed
/// key pushed past the next grid key, or a grid key the path has no room
/// for before the next fixed key).
pub(super) fn shoot_frozen(
    ch: &Channel<'_>,
    fixed: &mut [Fixed],
    rho: f64,
    seq: &[Item],
    memo: &mut [f64],
) -> Outcome {
    let (t0, _) = ch.warp.domain();
    let (tau, first) = start(fixed, t0);
    let mut march = FrozenMarch {
        ch,
        rho,
        cur: Cursor::new(ch.path),
        at: Place::at_fixed(tau, &fixed[first - 1]),
        dt_guess: 0.0,
        after_grid: false,
        last_old: f64::NAN,
        outcome: Outcome {
            miss: 0.0,
            forced: 0,
        },
    };
    let (next_fixed, next_grid) = lookahead(ch.grid, fixed, seq);
    for (n, item) in seq.iter().enumerate() {
        match *item {
            Item::Grid(i) => march.grid_key(i, next_fixed[n], memo),
            Item::Fixed(j) => march.fixed_key(fixed, j, next_grid[n]),
        }
    }
    march.outcome
}

/// For each item of `seq`, the path time of the next fixed key and the
/// output time of the next grid key after it.
fn lookahead(grid: &[f64], fixed: &[Fixed], seq: &[Item]) -> (Vec<f64>, Vec<f64>) {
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
    (next_fixed, next_grid)
}

/// The state of one frozen march.
struct FrozenMarch<'r, 'a> {
    ch: &'r Channel<'a>,
    rho: f64,
    cur: Cursor<'a>,
    at: Place,
    /// The last path-time step taken, seconds.
    dt_guess: f64,
    /// Whether the last key was a grid key.
    after_grid: bool,
    /// Path time of the last grid key in the previous march.
    last_old: f64,
    outcome: Outcome,
}

impl FrozenMarch<'_, '_> {
    /// Moves on to grid key `i`, before the fixed key at path time `end`.
    fn grid_key(&mut self, i: usize, end: f64, memo: &mut [f64]) {
        let at = self.at;
        let tg = self.ch.grid[i];
        let mg = at.m + (tg - at.tau);
        let sg = self.ch.warp.distance_on_clock(mg);
        let chord = self.rho * (sg - at.sigma);
        let guess = if self.after_grid && memo[i] > self.last_old {
            memo[i] - self.last_old
        } else {
            self.dt_guess
        };
        self.last_old = memo[i];
        // (a grid key the path has no room for before the next fixed key
        // breaks the frozen order as a fixed key pushed past a grid key
        // does: the march is not consistent there)
        let hit = next_point(&mut self.cur, at.t, at.p, chord, guess, end).unwrap_or_else(|| {
            self.outcome.forced += 1;
            Hit {
                t: end,
                p: self.cur.position(end),
                v: DVec3::ZERO,
            }
        });
        if hit.t > at.t {
            self.dt_guess = hit.t - at.t;
        }
        memo[i] = hit.t;
        self.after_grid = true;
        self.at = Place {
            tau: tg,
            m: mg,
            sigma: sg,
            t: hit.t,
            p: hit.p,
        };
    }

    /// Moves on to fixed key `j` of `fixed`, before the grid key at output
    /// time `hi`.
    fn fixed_key(&mut self, fixed: &mut [Fixed], j: usize, hi: f64) {
        self.after_grid = false;
        let (at, f) = (self.at, fixed[j]);
        if f.kind == Kind::HoldEnd && j > 0 && fixed[j - 1].kind == Kind::HoldStart {
            self.at.tau = fixed[j - 1].tau + f.hold;
            (self.at.t, self.at.p) = (f.t, f.p);
            fixed[j].tau = self.at.tau;
            fixed[j].label = at.sigma;
            return;
        }
        let (sf, mut mf) = reach(self.ch.warp, &at, &f, self.rho);
        // the frozen order must still hold: a fixed key pushed past the
        // next grid key (a ratio far from the one the order came from) goes
        // midway instead
        let landed = at.tau + (mf - at.m);
        if f.kind != Kind::End && (landed >= hi || landed.is_nan()) {
            mf = at.m + 0.5 * (hi - at.tau).max(0.0);
            self.outcome.forced += 1;
        }
        fixed[j].tau = at.tau + (mf - at.m);
        fixed[j].label = sf;
        self.outcome.miss = sf - self.ch.warp.length();
        self.at = Place {
            tau: at.tau + (mf - at.m),
            m: mf,
            sigma: sf,
            t: f.t,
            p: f.p,
        };
    }
}
