//! Arc length of a [`CubicPath`] and its inverse: the distance travelled
//! by time t, s(t) (scene units, t in seconds), and the earliest time a
//! distance is reached, t(s). The one entry is [`ArcLengthMap::new`];
//! docs/arc-length.md has the methods, their accuracy and cost.
//!
//! | stage | module |
//! |---|---|
//! | the speed integrand \|P′(u)\| and its closed forms | `speed` |
//! | one segment's table of (u_j, step length) by a [`Method`] | `segment` |
//! | t(s) inside one table step by an [`InverseMethod`] | `inverse` |
//! | the options, [`Accuracy`] and their names | `options` |
//! | the tables of all segments, s(t) and t(s) over the path | this module |
//!
//! ```
//! use gltf_pace::arclen::{ArcLengthMap, ArcLengthOptions};
//! use gltf_pace::curve::{CubicPath, CubicSegment};
//! use glam::DVec3;
//! let seg = CubicSegment::bezier(DVec3::ZERO, DVec3::X, DVec3::new(2.0, 1.0, 0.0), DVec3::new(3.0, 1.0, 1.0));
//! let path = CubicPath::new(vec![0.0, 2.0], vec![seg]).unwrap();
//! let map = ArcLengthMap::new(&path, &ArcLengthOptions::default());
//! let half = map.time_at(0.5 * map.total());
//! assert!((map.length_at(half) - 0.5 * map.total()).abs() <= 1e-12 * map.total());
//! ```

use std::cmp::Ordering::Greater;
use std::sync::atomic::{AtomicUsize, Ordering::Relaxed};

mod inverse;
mod options;
mod segment;
mod speed;

pub use options::{
    Accuracy, ArcLengthError, ArcLengthOptions, InverseMethod, Method, DEFAULT_ACCURACY,
};

use crate::curve::{CubicPath, CubicSegment};
use glam::DVec3;
use segment::{measure_segment, Rule, Scratch};
use speed::{Integrand, Speed};

/// Accepted |s(u(s)) − s| of the Newton inverse, relative to s
/// (dimensionless): 64 ulp.
pub(crate) const INVERSE_TOLERANCE_REL: f64 = 64.0 * f64::EPSILON;

/// Arc length s(t) and its inverse t(s) over a whole [`CubicPath`].
///
/// Built once by [`ArcLengthMap::new`]; every query is O(log n) in the
/// number of table entries and allocation-free. `length_at` is
/// non-decreasing in t and `time_at` returns the earliest time at which a
/// distance is reached (so a hold, a stretch of zero length, maps to its
/// start).
///
/// Each query first tries the segment the previous query of its kind
/// landed in and the next one (a relaxed atomic, so the map stays `Sync`),
/// so a sweep with increasing arguments finds its segments in O(1); any
/// other query falls back to binary search, with the same result.
#[derive(Debug)]
pub struct ArcLengthMap {
    knots: Vec<f64>,
    /// Each segment's speed integrand.
    speeds: Vec<Integrand>,
    rule: Rule,
    inverse: InverseMethod,
    /// Segment i owns table entries `offsets[i]..offsets[i + 1]` (u from 0 to 1).
    offsets: Vec<usize>,
    node_u: Vec<f64>,
    /// Cumulative length from the path start at each table entry.
    node_s: Vec<f64>,
    seg_len: Vec<f64>,
    /// Cumulative length at the end of each segment.
    seg_end: Vec<f64>,
    total: f64,
    bound: f64,
    evals: usize,
    /// Interior cusps as (segment, u), in path order.
    cusps: Vec<(usize, f64)>,
    /// Segment of the last `locate` (a search hint only).
    last_t: AtomicUsize,
    /// Segment of the last `param_at` (a search hint only).
    last_s: AtomicUsize,
}

impl Clone for ArcLengthMap {
    fn clone(&self) -> Self {
        ArcLengthMap {
            knots: self.knots.clone(),
            speeds: self.speeds.clone(),
            rule: self.rule,
            inverse: self.inverse,
            offsets: self.offsets.clone(),
            node_u: self.node_u.clone(),
            node_s: self.node_s.clone(),
            seg_len: self.seg_len.clone(),
            seg_end: self.seg_end.clone(),
            total: self.total,
            bound: self.bound,
            evals: self.evals,
            cusps: self.cusps.clone(),
            last_t: AtomicUsize::new(self.last_t.load(Relaxed)),
            last_s: AtomicUsize::new(self.last_s.load(Relaxed)),
        }
    }
}

/// Neumaier's compensated running sum (Neumaier 1974).
#[derive(Debug, Default, Clone, Copy)]
struct Compensated {
    sum: f64,
    carry: f64,
}

impl Compensated {
    fn add(&mut self, x: f64) {
        let t = self.sum + x;
        self.carry += if self.sum.abs() >= x.abs() {
            (self.sum - t) + x
        } else {
            (x - t) + self.sum
        };
        self.sum = t;
    }
    fn value(self) -> f64 {
        self.sum + self.carry
    }
}

impl ArcLengthMap {
    /// Measures `path` with `opts` (see the module docs for the method),
    /// rejecting a point or step count out of range and a segment whose
    /// coefficients are not all finite.
    pub fn try_new(
        path: &CubicPath,
        opts: &ArcLengthOptions,
    ) -> Result<ArcLengthMap, ArcLengthError> {
        if !options::GAUSS_POINTS.contains(&opts.gauss_points) {
            return Err(ArcLengthError::GaussPoints(opts.gauss_points));
        }
        if !options::TABLE_STEPS.contains(&opts.table_steps) {
            return Err(ArcLengthError::TableSteps(opts.table_steps));
        }
        match path
            .segments()
            .iter()
            .position(|s| !s.coeffs.iter().all(|c| c.is_finite()))
        {
            Some(i) => Err(ArcLengthError::NonFiniteSegment(i)),
            None => Ok(ArcLengthMap::new(path, opts)),
        }
    }

    /// Measures `path` with `opts` (see the module docs for the method).
    ///
    /// Point and step counts out of range are clamped into it. A segment
    /// with a NaN or infinite coefficient (which [`CubicPath::fit`](crate::curve::CubicPath::fit)
    /// never builds from finite keys) is measured as a hold of zero
    /// length, so the map stays finite. [`Self::try_new`] rejects both.
    pub fn new(path: &CubicPath, opts: &ArcLengthOptions) -> ArcLengthMap {
        let opts = &ArcLengthOptions {
            gauss_points: opts
                .gauss_points
                .clamp(*options::GAUSS_POINTS.start(), *options::GAUSS_POINTS.end()),
            table_steps: opts
                .table_steps
                .clamp(*options::TABLE_STEPS.start(), *options::TABLE_STEPS.end()),
            ..*opts
        };
        let gauss = crate::numeric::gauss::cached(opts.gauss_points);
        let rule = Rule::of(opts.method, gauss);
        let mut map = ArcLengthMap::empty(path, rule, opts.inverse);
        let (mut us, mut lens) = (Vec::new(), Vec::new());
        let mut scratch = Scratch::default();
        let mut running = Compensated::default();
        for seg in path.segments() {
            let finite = seg.coeffs.iter().all(|c| c.is_finite());
            let held = CubicSegment::constant(if seg.coeffs[0].is_finite() {
                seg.coeffs[0]
            } else {
                DVec3::ZERO
            });
            let sp = Speed::new(if finite { seg } else { &held }, opts.closed_forms);
            let stats = measure_segment(&sp, rule, opts, &mut scratch, &mut us, &mut lens);
            let i = map.speeds.len();
            map.cusps
                .extend(scratch.interior_cusps().iter().map(|&u| (i, u)));
            map.push_table(&us, &lens, &mut running);
            map.bound += stats.bound;
            map.evals += stats.evals;
            map.speeds.push(sp.integrand());
        }
        map.offsets.push(map.node_u.len());
        map.total = map.seg_end.last().copied().unwrap_or(0.0);
        map
    }

    /// A map of `path`'s knots with no segment measured yet, its tables
    /// reserved for two steps per segment (what adaptive-gauss keeps on a
    /// smooth one).
    fn empty(path: &CubicPath, rule: Rule, inverse: InverseMethod) -> ArcLengthMap {
        let n = path.segments().len();
        ArcLengthMap {
            knots: path.knots().to_vec(),
            speeds: Vec::with_capacity(n),
            rule,
            inverse,
            offsets: Vec::with_capacity(n + 1),
            node_u: Vec::with_capacity(3 * n + 1),
            node_s: Vec::with_capacity(3 * n + 1),
            seg_len: Vec::with_capacity(n),
            seg_end: Vec::with_capacity(n),
            total: 0.0,
            bound: 0.0,
            evals: 0,
            cusps: Vec::new(),
            last_t: AtomicUsize::new(0),
            last_s: AtomicUsize::new(0),
        }
    }

    /// Appends the next segment's table: its entries `us` (from 0 to 1)
    /// and the length of each step `lens`, summed onto `running`.
    fn push_table(&mut self, us: &[f64], lens: &[f64], running: &mut Compensated) {
        // past the reserve, grow by a sixteenth, not by doubling: the
        // tables are the map's largest part
        if self.node_u.capacity() - self.node_u.len() < us.len() {
            let extra = (self.node_u.capacity() / 16).max(us.len());
            self.node_u.reserve_exact(extra);
            self.node_s.reserve_exact(extra);
        }
        self.offsets.push(self.node_u.len());
        self.node_u.push(0.0);
        self.node_s.push(self.node_s.last().copied().unwrap_or(0.0));
        let mut within = Compensated::default();
        for (&u, &len) in us[1..].iter().zip(lens) {
            running.add(len);
            within.add(len);
            self.node_u.push(u);
            // the compensated value could in principle dip by an ulp;
            // the table must never decrease
            let prev = self.node_s.last().copied().unwrap_or(0.0);
            self.node_s.push(running.value().max(prev));
        }
        self.seg_len.push(within.value());
        self.seg_end
            .push(self.node_s.last().copied().unwrap_or(0.0));
    }

    /// Whole length of the path, scene units.
    pub fn total(&self) -> f64 {
        self.total
    }

    /// Length of each segment, scene units.
    pub fn segment_lengths(&self) -> &[f64] {
        &self.seg_len
    }

    /// Sum of the segments' error bounds (estimates), scene units: what the
    /// method reports about |total − true length|.
    pub fn error_bound(&self) -> f64 {
        self.bound
    }

    /// Integrand (or, for the tables, position) evaluations spent building
    /// the map; queries are not counted.
    pub fn evaluations(&self) -> usize {
        self.evals
    }

    /// The cusps inside segments, where the path stops (P′ = 0) and may
    /// turn back, as (segment, local parameter u ∈ (0, 1)) in path order.
    ///
    /// They are found while measuring, for every method and closed form,
    /// as the common roots of the three components of P′ (quadratics in u,
    /// solved in closed form) at which |P′| is at most 1e-6 of the
    /// segment's speed scale |c1| + 2|c2| + 3|c3|; on a segment measured
    /// numerically each is also a table entry. Cusps at a knot (u = 0 or
    /// 1) are not listed.
    pub fn cusps(&self) -> &[(usize, f64)] {
        &self.cusps
    }

    /// Number of table entries over the whole path (memory is 16 bytes each).
    pub fn table_len(&self) -> usize {
        self.node_u.len()
    }

    /// Segment and local parameter of time `t` (seconds), clamped to the
    /// domain; a knot belongs to the segment starting there, as in
    /// [`CubicPath::locate`].
    fn locate(&self, t: f64) -> (usize, f64) {
        let n = self.speeds.len();
        let (t0, t1) = (self.knots[0], self.knots[n]);
        if t.partial_cmp(&t0) != Some(Greater) || t1.partial_cmp(&t0) != Some(Greater) {
            return (0, 0.0);
        }
        if t >= t1 {
            return (n - 1, 1.0);
        }
        // the last knot at or before t: segment c holds t when
        // knots[c] ≤ t < knots[c + 1] (the last segment also holds t1)
        let holds = |c: usize| self.knots[c] <= t && (c == n - 1 || self.knots[c + 1] > t);
        let i = hinted(&self.last_t, n, holds, || {
            (self.knots.partition_point(|&k| k <= t) - 1).min(n - 1)
        });
        let u = (t - self.knots[i]) / (self.knots[i + 1] - self.knots[i]);
        (i, u.clamp(0.0, 1.0))
    }

    /// Cumulative length at parameter `u` inside table step `k` of segment `i`.
    fn step_length(&self, i: usize, k: usize, u: f64) -> f64 {
        let (a, b) = (self.node_u[k], self.node_u[k + 1]);
        let (s_a, s_b) = (self.node_s[k], self.node_s[k + 1]);
        if u <= a {
            return s_a;
        }
        if u >= b {
            return s_b;
        }
        let sp = &self.speeds[i];
        let mut evals = 0;
        let part = if sp.is_closed() {
            sp.antiderivative(u) - sp.antiderivative(a)
        } else if let (Some(ea), Some(eu)) = (
            self.rule.integrand_end(sp, a, &mut evals),
            self.rule.integrand_end(sp, u, &mut evals),
        ) {
            self.rule.panel(sp, a, u, ea, eu, &mut evals)
        } else {
            // a chord table: linear between its entries
            (s_b - s_a) * ((u - a) / (b - a))
        };
        (s_a + part).max(s_a).min(s_b)
    }

    /// Distance travelled by time `t` (seconds), scene units; clamps `t` to
    /// the domain (NaN counts as the start). Non-decreasing in `t`.
    pub fn length_at(&self, t: f64) -> f64 {
        let (i, u) = self.locate(t);
        self.length_at_param(i, u)
    }

    /// Distance travelled (scene units) up to local parameter `u` of
    /// segment `i`; `u` is clamped to [0, 1] (NaN counts as 0) and `i`
    /// to the last segment. The parameter-level form of [`Self::length_at`].
    pub fn length_at_param(&self, i: usize, u: f64) -> f64 {
        let i = i.min(self.speeds.len() - 1);
        let u = if u > 0.0 { u.min(1.0) } else { 0.0 };
        let (lo, hi) = (self.offsets[i], self.offsets[i + 1]);
        // last entry with u_j ≤ u, as a step index
        let k = lo + self.node_u[lo..hi].partition_point(|&x| x <= u);
        let k = k.saturating_sub(1).clamp(lo, hi - 2);
        self.step_length(i, k, u)
    }

    /// Distance between two times, `length_at(t_b) − length_at(t_a)`
    /// (negative when `t_b < t_a`), scene units.
    pub fn length_between(&self, t_a: f64, t_b: f64) -> f64 {
        self.length_at(t_b) - self.length_at(t_a)
    }

    /// The earliest time (seconds) at which the distance `s` is reached;
    /// `s` is clamped to [0, total] (NaN counts as 0).
    ///
    /// Closed-form segments are always inverted exactly (Newton on the
    /// antiderivative); chord-table segments by interpolation, which is
    /// exact for their piecewise-linear s(u); other segments by the
    /// chosen [`InverseMethod`].
    pub fn time_at(&self, s: f64) -> f64 {
        let (i, u) = self.param_at(s);
        self.time_of(i, u)
    }

    /// The earliest segment and local parameter `(i, u)` at which the
    /// distance `s` is reached, `s` clamped to [0, total]: the
    /// parameter-level form of [`Self::time_at`], free of the rounding of
    /// u to a time in seconds.
    pub fn param_at(&self, s: f64) -> (usize, f64) {
        let n = self.speeds.len();
        if s.partial_cmp(&0.0) != Some(Greater) || self.total.partial_cmp(&0.0) != Some(Greater) {
            return (0, 0.0);
        }
        let s = s.min(self.total);
        // the first segment ending at or after s: segment c when
        // seg_end[c − 1] < s ≤ seg_end[c] (the last segment also takes more)
        let ends_at_or_after =
            |c: usize| (c == 0 || self.seg_end[c - 1] < s) && (c == n - 1 || self.seg_end[c] >= s);
        let i = hinted(&self.last_s, n, ends_at_or_after, || {
            self.seg_end.partition_point(|&e| e < s).min(n - 1)
        });
        let (lo, hi) = (self.offsets[i], self.offsets[i + 1]);
        // first entry after the segment start with s_j ≥ s, as a step index
        let k = lo + self.node_s[lo + 1..hi].partition_point(|&x| x < s);
        let k = k.min(hi - 2);
        let (a, b) = (self.node_u[k], self.node_u[k + 1]);
        let (s_a, s_b) = (self.node_s[k], self.node_s[k + 1]);
        let sp = &self.speeds[i];
        // closed-form segments always invert exactly; chord tables are
        // linear between entries, so interpolation is their exact inverse
        let linear = !sp.is_closed()
            && (self.inverse == InverseMethod::Table || matches!(self.rule, Rule::Chord));
        let u = if linear {
            inverse::interpolate(a, b, s_a, s_b, s)
        } else {
            let tol = INVERSE_TOLERANCE_REL * s;
            let guess = inverse::start(a, b, s_a, s_b, sp.at(a), sp.at(b), s);
            inverse::solve(
                a,
                b,
                s_a,
                s_b,
                s,
                tol,
                guess,
                |u| self.step_length(i, k, u),
                |u| sp.at_with_slope(u),
            )
        };
        (i, u)
    }

    /// The time after `t_a` (seconds) at which `ds` more scene units have
    /// been travelled: LENGTH(t_a, t_b) = ds, clamped to the domain.
    pub fn time_after(&self, t_a: f64, ds: f64) -> f64 {
        self.time_at(self.length_at(t_a) + ds)
    }

    /// Distance (scene units) of the table entry nearest to time `t` in
    /// parameter: the plain nearest-entry lookup of Parent's Table 3.1.
    pub fn table_length_nearest(&self, t: f64) -> f64 {
        let (i, u) = self.locate(t);
        let (lo, hi) = (self.offsets[i], self.offsets[i + 1]);
        let k = nearest(&self.node_u[lo..hi], u);
        self.node_s[lo + k]
    }

    /// Time (seconds) of the table entry whose distance is nearest to `s`:
    /// the nearest-entry inverse lookup of Parent's Table 3.1.
    pub fn table_time_nearest(&self, s: f64) -> f64 {
        let s = if s > 0.0 { s.min(self.total) } else { 0.0 };
        let j = nearest(&self.node_s, s);
        let i = (self.offsets.partition_point(|&o| o <= j) - 1).min(self.speeds.len() - 1);
        self.time_of(i, self.node_u[j])
    }

    fn time_of(&self, i: usize, u: f64) -> f64 {
        let (t_a, t_b) = (self.knots[i], self.knots[i + 1]);
        if u >= 1.0 {
            t_b
        } else {
            (t_a + u * (t_b - t_a)).min(t_b)
        }
    }
}

/// Index of the entry of ascending `xs` nearest to `x` (ties to the lower).
fn nearest(xs: &[f64], x: f64) -> usize {
    let j = xs.partition_point(|&v| v < x);
    if j == 0 {
        0
    } else if j >= xs.len() {
        xs.len() - 1
    } else if x - xs[j - 1] <= xs[j] - x {
        j - 1
    } else {
        j
    }
}

/// The segment index that `fits` (one of `n`), tried first at the one
/// `cache` holds and the next (queries mostly move forward), else by
/// `search`; the answer is cached for the next query.
fn hinted(
    cache: &AtomicUsize,
    n: usize,
    fits: impl Fn(usize) -> bool,
    search: impl FnOnce() -> usize,
) -> usize {
    let hint = cache.load(Relaxed).min(n - 1);
    let i = if fits(hint) {
        hint
    } else if hint + 1 < n && fits(hint + 1) {
        hint + 1
    } else {
        search()
    };
    cache.store(i, Relaxed);
    i
}
