//! LINEAR stretches: every key placed at its output time once LINEAR
//! timing has timed the fixed keys.
//!
//! Each moving stretch between two fixed keys is chord-equalized by
//! [`place::place`] with its own ratio; holds stand still. A stretch's
//! targets are the eased distances on the moving clock of the fixed keys'
//! own times, so the ease keeps its shape: with constant speed the
//! stretch's time span mapped affinely onto its span on the arc-length
//! warp, with another ease the distances at the keys' own times (where an
//! ease's speed is unbounded, a shift `δ` of the times would move a key by
//! `√δ`). A stretch absorbs the f32 rounding of its ends' times with its
//! ratio, which costs it up to `ulp(τ)/(2Δ)` for a duration `Δ`; next to a
//! sharp-turn apex the apex moves instead (see [`layout`]). A stretch whose
//! speed is still off by more than [`REPAIR_REL`] is repaired from its
//! longer neighbour ([`repair`]) and everything is placed again. The keys
//! are written in f32 along the chain (`quantize`).

mod place;

use super::anchors::{is_hold, Fixed, Kind};
use super::quantize::round_chain;
use super::schedule::near;
use super::shared::RHO_START;
use crate::curve::{CubicPath, Curve};
use crate::numeric::f32::{f32_round, f32_round3};
use crate::retime::TimeWarp;
use glam::DVec3;
use place::{march_to, place, Placed, Stretch};

/// A stretch whose speed is off by more than this fraction is repaired by
/// moving the fixed key at one of its ends (dimensionless).
const REPAIR_REL: f64 = 2e-5;

/// An apex end may move along the curve by at most this fraction of the
/// path time of the interval next to it (dimensionless).
const APEX_REACH: f64 = 0.1;

/// Newton steps of [`at_distance`].
const AT_DISTANCE_ITERATIONS: usize = 12;

/// [`at_distance`] stops within this fraction of the distance sought
/// (dimensionless).
const AT_DISTANCE_REL: f64 = 1e-12;

/// Places every key (the entry point; see the module docs): the grid keys
/// the march kept (`kept`: output time, path time in the march, and the
/// gap in seconds within which a fixed key leaves it out) and the fixed
/// keys (`min_gap`: the repair's smallest gap between them, seconds), from
/// the march's ratio `rho`; a second layout after [`repair`] is kept when
/// its worst stretch is better.
pub(super) fn lay_out(
    path: &CubicPath,
    warp: &TimeWarp,
    (kept, min_gap): (&[(f64, f64, f64)], f64),
    mut fixed: Vec<Fixed>,
    rho: f64,
) -> Laid {
    let mut again = fixed.clone();
    let laid = layout(path, warp, &key_set(kept, &fixed), &mut fixed, rho);
    if laid.worst() > REPAIR_REL && repair(&mut again, &laid.pace, min_gap) {
        let second = layout(path, warp, &key_set(kept, &again), &mut again, rho);
        if second.worst() < laid.worst() {
            return second;
        }
    }
    laid
}

/// What [`layout`] placed.
pub(super) struct Laid {
    /// Output times of the keys, seconds.
    pub times: Vec<f64>,
    /// Their positions (f32).
    pub points: Vec<DVec3>,
    /// The path time at which each key sits, seconds.
    pub on_path: Vec<f64>,
    /// The eased distance at each key's output time, on the moving clock
    /// of the fixed keys' times (holds where the march put them), scene
    /// units.
    pub sigma: Vec<f64>,
    /// Per stretch, its polyline length over `ρ` times the eased distance
    /// over its output times: its speed over the channel's (1 for holds).
    pace: Vec<f64>,
}

impl Laid {
    /// The largest speed error of a stretch (dimensionless).
    fn worst(&self) -> f64 {
        self.pace
            .iter()
            .map(|q| (q - 1.0).abs())
            .fold(0.0, f64::max)
    }
}

/// The eased distance at an output time of one stretch, on the moving
/// clock of the fixed keys' times (`held`: output time spent in the holds
/// before the stretch, as the fixed keys place them).
struct Eased<'a> {
    warp: &'a TimeWarp,
    t0: f64,
    held: f64,
}

impl Eased<'_> {
    fn at(&self, tau: f64) -> f64 {
        self.warp.distance_on_clock(tau - self.t0 - self.held)
    }
}

/// Output time `tau` of the stretch from `a` to `b` mapped onto the
/// stretch's span on the arc-length warp.
fn on_arc_warp(a: &Fixed, b: &Fixed) -> impl Fn(f64) -> f64 {
    let scale = (b.base - a.base) / (b.tau - a.tau);
    let (base, tau_a) = (a.base, a.tau);
    move |tau| base + (tau - tau_a) * scale
}

/// Places every key at the given output times (`keys`: output time and
/// the path time the march found there, the fixed keys among them): holds
/// stand still, each moving stretch between two fixed keys is
/// chord-equalized from the march's ratio `rho`.
///
/// A sharp-turn apex is a point emission chose, so it may move along the
/// curve by the hair of its f32 rounding instead of a stretch: of the two
/// stretches that meet at an apex, the shorter is made exact (`ρ` times the
/// eased distance over its rounded times) and the longer takes up the
/// rest. The earlier one is marched at exactly that ratio with the apex
/// where its last chord lands ([`march_to`]); a later one that is a single
/// interval puts the apex at its chord from the far end.
fn layout(
    path: &CubicPath,
    warp: &TimeWarp,
    keys: &[(f64, f64)],
    fixed: &mut [Fixed],
    rho: f64,
) -> Laid {
    let times: Vec<f64> = keys.iter().map(|k| k.0).collect();
    let guess: Vec<f64> = keys.iter().map(|k| k.1).collect();
    let at: Vec<usize> = fixed
        .iter()
        .map(|f| times.partition_point(|&x| x < f.tau).min(times.len() - 1))
        .collect();
    let n = times.len();
    let mut lay = Layout {
        path,
        warp,
        rho,
        at,
        laid: Laid {
            times,
            points: vec![DVec3::ZERO; n],
            // the path time of each key as placed
            on_path: guess.clone(),
            sigma: vec![0.0; n],
            pace: vec![1.0; fixed.len() - 1],
        },
        guess,
    };
    let (t0, _) = warp.domain();
    // output time spent in the holds before the stretch, as the fixed keys
    // now place them (a hold starts where the march reached it, not where
    // the arc-length warp put it)
    let mut held = 0.0;
    for j in 0..fixed.len() - 1 {
        let (a, b) = (fixed[j], fixed[j + 1]);
        let eased = Eased { warp, t0, held };
        if is_hold(&a, &b) {
            held += b.tau - a.tau;
        }
        let (ka, kb) = (lay.at[j], lay.at[j + 1]);
        if kb <= ka {
            continue;
        }
        if is_hold(&a, &b) {
            lay.hold(&a, &b, (ka, kb), &eased);
        } else {
            lay.stretch(fixed, j, &eased);
        }
    }
    lay.laid
}

/// The state of one [`layout`].
struct Layout<'a> {
    path: &'a CubicPath,
    warp: &'a TimeWarp,
    rho: f64,
    /// The index of each fixed key among the keys.
    at: Vec<usize>,
    /// The path time the march found at each key, seconds.
    guess: Vec<f64>,
    laid: Laid,
}

impl Layout<'_> {
    /// The keys `ka..=kb` of a hold from `a` to `b`: every key stands at its
    /// point, while the path time runs through the hold's original span.
    fn hold(&mut self, a: &Fixed, b: &Fixed, (ka, kb): (usize, usize), eased: &Eased<'_>) {
        let laid = &mut self.laid;
        laid.points[ka..=kb].fill(a.p);
        laid.sigma[ka..=kb].fill(eased.at(a.tau));
        for k in ka..=kb {
            let u = ((laid.times[k] - a.tau) / (b.tau - a.tau)).clamp(0.0, 1.0);
            laid.on_path[k] = a.t + (b.t - a.t) * u;
        }
    }

    /// The keys of the moving stretch `j` of `fixed` (from key `j` to key
    /// `j + 1`), which may move an apex at its end.
    fn stretch(&mut self, fixed: &mut [Fixed], j: usize, eased: &Eased<'_>) {
        let (a, b) = (fixed[j], fixed[j + 1]);
        let (ka, kb) = (self.at[j], self.at[j + 1]);
        let Some((dsig, total)) = self.targets(&a, &b, (ka, kb), eased) else {
            // the ease backs up (or never moves) here: keys at equal arcs
            self.equal_arcs(&a, &b, (ka, kb));
            return;
        };
        // an apex end: which of its two stretches is made exact
        let longer_next = j + 2 < fixed.len()
            && fixed[j + 2].tau - b.tau > b.tau - a.tau
            && fixed[j + 2].kind != Kind::HoldEnd;
        let next_single = j + 2 < fixed.len() && self.at[j + 2] == kb + 1 && !longer_next;
        if b.kind == Kind::Apex && next_single {
            let c = fixed[j + 2];
            let want = self.rho * (eased.at(c.tau) - eased.at(b.tau));
            if let Some(t) = at_distance(self.path, c.p, want, b.t, APEX_REACH * (c.t - b.t)) {
                fixed[j + 1].t = t;
                fixed[j + 1].p = f32_round3(self.path.position(t));
            }
        }
        let (a, b) = (fixed[j], fixed[j + 1]);
        // `ρ` times the eased distance over the stretch's output times:
        // the polyline it should cover
        let target = self.rho * (eased.at(b.tau) - eased.at(a.tau));
        let st = Stretch {
            t_a: a.t,
            t_b: b.t,
            p_a: a.p,
            p_b: b.p,
            dsig: &dsig,
        };
        let guess = &self.guess[ka..=kb];
        let apex = (b.kind == Kind::Apex && longer_next)
            .then(|| march_to(self.path, &st, target / total, guess))
            .flatten();
        // (the next stretch starts from where an apex went)
        let placed = apex.unwrap_or_else(|| {
            // the march's ratio, rescaled from its distance labels to the
            // arc lengths of the warp
            let rho0 = Some(self.rho * (b.label - a.label) / total)
                .filter(|r| r.is_finite() && *r > 0.0)
                .unwrap_or(RHO_START);
            place(self.path, &st, rho0, guess)
        });
        self.store(fixed, j, &placed, target);
    }

    /// The target distance of each key interval of the stretch from `a` to
    /// `b` (keys `ka..=kb`) and their sum, or `None` where the ease backs
    /// up or never moves; records the eased distance at each key.
    fn targets(
        &mut self,
        a: &Fixed,
        b: &Fixed,
        (ka, kb): (usize, usize),
        eased: &Eased<'_>,
    ) -> Option<(Vec<f64>, f64)> {
        let Laid { times, sigma, .. } = &mut self.laid;
        for k in ka..=kb {
            sigma[k] = eased.at(times[k]);
        }
        let eased_at: Vec<f64> = if self.warp.is_constant_speed() {
            let phi = on_arc_warp(a, b);
            (ka..=kb)
                .map(|k| {
                    self.warp.distance(if k == ka {
                        a.base
                    } else if k == kb {
                        b.base
                    } else {
                        phi(times[k])
                    })
                })
                .collect()
        } else {
            sigma[ka..=kb].to_vec()
        };
        let dsig: Vec<f64> = eased_at.windows(2).map(|w| w[1] - w[0]).collect();
        let total: f64 = dsig.iter().sum();
        if dsig.iter().any(|&d| d < 0.0) || total <= 0.0 {
            return None;
        }
        Some((dsig, total))
    }

    /// The keys `ka..=kb` of the stretch from `a` to `b` at equal arcs.
    fn equal_arcs(&mut self, a: &Fixed, b: &Fixed, (ka, kb): (usize, usize)) {
        let phi = on_arc_warp(a, b);
        for k in ka..=kb {
            let t = if k == ka {
                a.t
            } else if k == kb {
                b.t
            } else {
                self.warp.original_time(phi(self.laid.times[k]))
            };
            self.laid.points[k] = f32_round3(self.path.position(t));
            self.laid.on_path[k] = t;
        }
    }

    /// Writes the keys `placed` of stretch `j` (in f32 along the chain),
    /// moves its end key to where they put it, and records its pace
    /// against `target`, the polyline it should cover.
    fn store(&mut self, fixed: &mut [Fixed], j: usize, placed: &Placed, target: f64) {
        let (ka, kb) = (self.at[j], self.at[j + 1]);
        let m = placed.points.len() - 1;
        self.laid.points[ka..=kb].copy_from_slice(&round_chain(&placed.points));
        self.laid.on_path[ka..=kb].copy_from_slice(&placed.times);
        fixed[j + 1].t = placed.times[m];
        fixed[j + 1].p = self.laid.points[kb];
        let polyline: f64 = placed
            .points
            .windows(2)
            .map(|w| (w[1] - w[0]).length())
            .sum();
        if target > 0.0 && polyline.is_finite() {
            self.laid.pace[j] = polyline / target;
        }
    }
}

/// The key set of a layout: the grid keys the march kept (output time,
/// path time in the march, gap) and the fixed keys, sorted; a grid key
/// within its gap (seconds) of a fixed key is left out.
fn key_set(kept: &[(f64, f64, f64)], fixed: &[Fixed]) -> Vec<(f64, f64)> {
    let taus: Vec<f64> = fixed.iter().map(|f| f.tau).collect();
    let mut keys: Vec<(f64, f64)> = kept
        .iter()
        .filter(|&&(tau, _, gap)| !near(&taus, tau, gap))
        .map(|&(tau, t, _)| (tau, t))
        .collect();
    keys.extend(fixed.iter().map(|f| (f.tau, f.t)));
    keys.sort_by(|a, b| a.0.total_cmp(&b.0));
    keys.dedup_by(|a, b| a.0 == b.0);
    keys
}

/// Mends the rare stretch whose march found its polyline on another
/// branch (a chord that can reach across a tight curl) than its own
/// placement does: every stretch whose speed is off by more than
/// [`REPAIR_REL`] (`pace`, from a first layout) gets the duration it needs
/// at the channel's speed, `Δ·pace`, by moving the fixed key at one of its
/// ends; the longer of its neighbouring stretches takes that time from its
/// own (a hold moves whole; a neighbour shorter than the stretch would be
/// hurt more, so then nothing moves). Returns whether any key moved.
fn repair(fixed: &mut [Fixed], pace: &[f64], min_gap: f64) -> bool {
    let mut moved = false;
    for j in 0..pace.len() {
        let (a, b) = (fixed[j], fixed[j + 1]);
        if (pace[j] - 1.0).abs() <= REPAIR_REL || is_hold(&a, &b) {
            continue;
        }
        let need = (b.tau - a.tau) * (pace[j] - 1.0);
        // the end: b (with the hold it starts) and the stretch after
        let last = if b.kind == Kind::HoldStart {
            j + 2
        } else {
            j + 1
        };
        let next = if b.kind != Kind::End && last + 1 < fixed.len() {
            fixed[last + 1].tau - fixed[last].tau
        } else {
            0.0
        };
        // the start: a (with the hold it ends) and the stretch before
        let first = if a.kind == Kind::HoldEnd {
            j.saturating_sub(1)
        } else {
            j
        };
        let prev = if first > 0 && !is_hold(&fixed[first - 1], &fixed[first]) {
            fixed[first].tau - fixed[first - 1].tau
        } else {
            0.0
        };
        let span = b.tau - a.tau;
        let (group, shift) = if next > span && next >= prev {
            (j + 1..=last, need)
        } else if prev > span {
            (first..=j, -need)
        } else {
            continue;
        };
        let (lo, hi) = (group.start() - 1, group.end() + 1);
        let shift = f32_round(fixed[*group.start()].tau + shift) - fixed[*group.start()].tau;
        if shift == 0.0
            || fixed[*group.start()].tau + shift <= fixed[lo].tau + min_gap
            || fixed[*group.end()].tau + shift >= fixed[hi].tau - min_gap
        {
            continue;
        }
        for f in &mut fixed[group] {
            f.tau = f32_round(f.tau + shift);
        }
        moved = true;
    }
    moved
}

/// The path time near `t` at distance `c` from `q` (Newton on
/// `|P(t) − q| − c`), when it lies within `reach` seconds of `t`.
fn at_distance(path: &CubicPath, q: DVec3, c: f64, t: f64, reach: f64) -> Option<f64> {
    let mut x = t;
    for _ in 0..AT_DISTANCE_ITERATIONS {
        let d = path.position(x) - q;
        let dist = d.length();
        let g = dist - c;
        if g.abs() <= AT_DISTANCE_REL * c {
            return ((x - t).abs() <= reach).then_some(x);
        }
        let gp = d.dot(path.velocity(x)) / dist;
        if !(gp.abs() > 0.0 && gp.is_finite()) {
            return None;
        }
        x -= g / gp;
        if (x - t).abs() > reach {
            return None;
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn key(kind: Kind, tau: f64) -> Fixed {
        Fixed {
            kind,
            t: tau,
            p: DVec3::ZERO,
            base: tau,
            tau,
            hold: 0.0,
            label: 0.0,
        }
    }

    #[test]
    fn repair_moves_the_end_into_the_longer_neighbour() {
        let mut fixed = vec![
            key(Kind::End, 0.0),
            key(Kind::Corner, 1.0),
            key(Kind::Corner, 10.0),
            key(Kind::End, 20.0),
        ];
        // the middle stretch (9 s) covers 1e-3 more than its time allows:
        // it needs 9 ms more, which the 10 s stretch after it gives
        assert!(repair(&mut fixed, &[1.0, 1.001, 1.0], 0.01));
        assert_eq!(fixed[1].tau, 1.0);
        assert!((fixed[2].tau - 10.009).abs() < 1e-6, "{}", fixed[2].tau);
        assert_eq!(fixed[3].tau, 20.0);
        // a stretch longer than both neighbours is left alone
        let mut fixed = vec![
            key(Kind::End, 0.0),
            key(Kind::Corner, 5.0),
            key(Kind::Corner, 15.0),
            key(Kind::End, 20.0),
        ];
        assert!(!repair(&mut fixed, &[1.0, 1.001, 1.0], 0.01));
        // the last stretch cannot move its end: its start moves instead
        let mut fixed = vec![
            key(Kind::End, 0.0),
            key(Kind::Corner, 10.0),
            key(Kind::End, 12.0),
        ];
        assert!(repair(&mut fixed, &[1.0, 0.999], 0.01));
        assert!((fixed[1].tau - 10.002).abs() < 1e-6, "{}", fixed[1].tau);
    }
}
