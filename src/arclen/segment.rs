//! Measuring one segment: the table of parameter values u_j and step
//! lengths that the map stores, built by the chosen quadrature or chord
//! table to T = accuracy × the segment's chord polygon (scene units), with
//! any interior cusp made a table entry. docs/arc-length.md describes each
//! method.

use super::options::{ArcLengthOptions, Method};
use super::speed::{Integrand, Speed};
use crate::numeric::gauss::GaussLegendre;
use glam::DVec3;

/// Most panels (table entries) one segment may hold; refinement stops
/// there and the bound reports what was reached.
pub const MAX_PANELS_PER_SEGMENT: usize = 1 << 16;

/// Deepest halving of one step by the adaptive methods (width 2⁻³⁰ of a step).
const MAX_DEPTH: u32 = 30;

/// The rule a segment's panels are measured with.
#[derive(Debug, Clone, Copy)]
pub enum Rule {
    /// n-point Gauss–Legendre on the panel.
    Gauss(&'static GaussLegendre),
    /// Simpson's rule (ends and midpoint).
    Simpson,
    /// Trapezoid rule.
    Trapezoid,
    /// Chord length |P(b) − P(a)|.
    Chord,
}

/// What a rule needs at a panel end.
#[derive(Debug, Clone, Copy, Default)]
pub struct End {
    f: f64,
    p: DVec3,
}

impl Rule {
    /// The rule a method uses.
    pub fn of(method: Method, gauss: &'static GaussLegendre) -> Rule {
        match method {
            Method::Gauss | Method::AdaptiveGauss => Rule::Gauss(gauss),
            Method::Simpson | Method::AdaptiveSimpson => Rule::Simpson,
            Method::Trapezoid => Rule::Trapezoid,
            Method::Table | Method::AdaptiveTable => Rule::Chord,
        }
    }

    /// End data at `u`; counts the evaluations in `evals`.
    pub fn end(self, sp: &Speed, u: f64, evals: &mut usize) -> End {
        match self.integrand_end(sp, u, evals) {
            Some(end) => end,
            None => {
                *evals += 1;
                End {
                    f: 0.0,
                    p: sp.point(u),
                }
            }
        }
    }

    /// [`Rule::end`] from the integrand alone: `None` for [`Rule::Chord`],
    /// whose ends are points of the segment (a chord table's queries
    /// interpolate between its entries instead).
    pub fn integrand_end(self, sp: &Integrand, u: f64, evals: &mut usize) -> Option<End> {
        match self {
            Rule::Gauss(_) => Some(End::default()),
            Rule::Simpson | Rule::Trapezoid => {
                *evals += 1;
                Some(End {
                    f: sp.at(u),
                    p: DVec3::ZERO,
                })
            }
            Rule::Chord => None,
        }
    }

    /// The rule's value over [a, b]; the same call answers queries, so a
    /// query at a table entry reproduces the stored step exactly.
    pub fn panel(self, sp: &Integrand, a: f64, b: f64, ea: End, eb: End, evals: &mut usize) -> f64 {
        match self {
            Rule::Gauss(g) => {
                *evals += g.len();
                g.integrate(a, b, |u| sp.at(u))
            }
            Rule::Simpson => {
                *evals += 1;
                (b - a) / 6.0 * (ea.f + 4.0 * sp.at(0.5 * (a + b)) + eb.f)
            }
            Rule::Trapezoid => 0.5 * (b - a) * (ea.f + eb.f),
            Rule::Chord => (eb.p - ea.p).length(),
        }
    }
}

/// Bound and cost of one segment's measurement.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SegmentStats {
    /// Error bound (estimate) on the segment length, scene units.
    pub bound: f64,
    /// Integrand or position evaluations spent.
    pub evals: usize,
}

/// A panel of the adaptive methods awaiting its halving test.
#[derive(Debug, Clone, Copy)]
pub struct Panel {
    a: f64,
    b: f64,
    ea: End,
    eb: End,
    value: f64,
    depth: u32,
}

/// Working space of [`measure_segment`], reused from one segment to the
/// next so that measuring a path allocates only its table.
#[derive(Debug, Default)]
pub struct Scratch {
    base: Vec<f64>,
    cusps: Vec<f64>,
    stack: Vec<Panel>,
}

impl Scratch {
    /// The interior cusps (u in (0, 1), ascending) of the segment last
    /// given to [`measure_segment`].
    pub fn interior_cusps(&self) -> &[f64] {
        match self.cusps.len() {
            0..=2 => &[],
            n => &self.cusps[1..n - 1],
        }
    }
}

/// The table of a closed-form segment: entries `base`, exact step
/// lengths.
fn closed_table(sp: &Speed, base: &[f64], us: &mut Vec<f64>, lens: &mut Vec<f64>) -> SegmentStats {
    let mut prev = sp.antiderivative(0.0);
    us.push(0.0);
    for &u in &base[1..] {
        let f = sp.antiderivative(u);
        us.push(u);
        lens.push((f - prev).max(0.0));
        prev = f;
    }
    SegmentStats {
        bound: sp.closed_form_error(0.0, 1.0),
        evals: 0,
    }
}

/// The length of the chord polygon through the segment's points at
/// `corners`: a lower bound of its length, to scale the tolerance.
fn polygon(sp: &Speed, corners: &[f64]) -> f64 {
    let mut polygon = 0.0;
    let mut prev = sp.point(0.0);
    for &u in &corners[1..] {
        let p = sp.point(u);
        polygon += (p - prev).length();
        prev = p;
    }
    polygon
}

/// Measures one segment: appends its table entries u_j (from 0 to 1
/// inclusive) to `us` and the length of each step to `lens`.
pub fn measure_segment(
    sp: &Speed,
    rule: Rule,
    opts: &ArcLengthOptions,
    scratch: &mut Scratch,
    us: &mut Vec<f64>,
    lens: &mut Vec<f64>,
) -> SegmentStats {
    us.clear();
    lens.clear();
    let steps = opts.table_steps;
    let Scratch { base, cusps, stack } = scratch;
    base.clear();
    base.extend((0..=steps).map(|j| {
        if j == steps {
            1.0
        } else {
            j as f64 / steps as f64
        }
    }));
    // cusps are found for closed forms too (for `Scratch::interior_cusps`),
    // but cost them nothing: their lengths need no evaluation
    let mut stats = SegmentStats::default();
    let mut cusp_evals = 0;
    cusps.clear();
    cusps.extend([0.0, 1.0]);
    insert_cusps(sp, cusps, &mut cusp_evals);
    if sp.is_closed() {
        return closed_table(sp, base, us, lens);
    }
    stats.evals += cusp_evals;
    for &c in &cusps[1..cusps.len() - 1] {
        add_breakpoint(base, c);
    }
    if opts.method == Method::Table {
        fixed_table(sp, base, us, lens, &mut stats);
        return stats;
    }
    // (over quarters where adaptive-gauss halves the whole segment)
    let whole = opts.method == Method::AdaptiveGauss && cusps.len() == 2;
    let corners: &[f64] = if whole { &QUARTERS } else { base };
    let polygon = polygon(sp, corners);
    stats.evals += corners.len();
    let target = opts.accuracy.get() * polygon;
    let out = (us, lens, &mut stats);
    match opts.method {
        Method::Gauss | Method::Simpson | Method::Trapezoid => {
            uniform((sp, rule), base, target, out)
        }
        // a Gauss rule resolves a smooth cubic's speed over the whole
        // segment: halve from the segment itself
        Method::AdaptiveGauss if whole => adaptive((sp, rule), cusps, target, stack, out),
        // adaptive-simpson, adaptive-table (table returned above)
        _ => adaptive((sp, rule), base, target, stack, out),
    }
    stats
}

/// The points of the chord polygon that scales the tolerance of
/// `adaptive-gauss` on a segment it measures whole.
const QUARTERS: [f64; 5] = [0.0, 0.25, 0.5, 0.75, 1.0];

/// A speed at most this fraction (dimensionless) of the segment's speed
/// scale |c1| + 2|c2| + 3|c3| marks a cusp.
const CUSP_SPEED_REL: f64 = 1e-6;

/// Closest table entries a cusp may sit to an existing one (in u) and
/// still be added.
const CUSP_MIN_GAP: f64 = 1e-9;

/// Adds interior cusps of the segment (common roots of the components of
/// P′ in (0, 1)) to the ascending breakpoints `base`.
fn insert_cusps(sp: &Speed, base: &mut Vec<f64>, evals: &mut usize) {
    let [_, c1, c2, c3] = sp.coeffs();
    let scale = c1.length() + 2.0 * c2.length() + 3.0 * c3.length();
    for k in 0..3 {
        // P′_k(u) = 3 c3 u² + 2 c2 u + c1
        for r in quadratic_roots(3.0 * c3[k], 2.0 * c2[k], c1[k])
            .into_iter()
            .flatten()
        {
            if !(r > 0.0 && r < 1.0) {
                continue;
            }
            *evals += 1;
            if sp.at(r) > CUSP_SPEED_REL * scale {
                continue;
            }
            add_breakpoint(base, r);
        }
    }
}

/// Inserts `r` into the ascending breakpoints `base` unless one is within
/// [`CUSP_MIN_GAP`] of it.
fn add_breakpoint(base: &mut Vec<f64>, r: f64) {
    let j = base.partition_point(|&u| u < r);
    let near = |i: usize| base.get(i).is_some_and(|&u| (u - r).abs() < CUSP_MIN_GAP);
    if !near(j) && (j == 0 || !near(j - 1)) {
        base.insert(j, r);
    }
}

/// Real roots of a x² + b x + c (a double root once; none if all vanish),
/// by the cancellation-free formula q = −½ (b + sign(b) √(b² − 4ac)).
fn quadratic_roots(a: f64, b: f64, c: f64) -> [Option<f64>; 2] {
    if a == 0.0 {
        return [(b != 0.0).then(|| -c / b), None];
    }
    let mut disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        // a double root rounded to a slightly negative discriminant
        if disc >= -8.0 * f64::EPSILON * b * b {
            disc = 0.0;
        } else {
            return [None, None];
        }
    }
    let q = -0.5 * (b + b.signum() * disc.sqrt());
    if q == 0.0 {
        return [Some(0.0), None];
    }
    [Some(q / a), Some(c / q)]
}

/// One level of a uniform rule: every base interval split into `m` equal
/// panels; returns the total.
fn uniform_level(
    sp: &Speed,
    rule: Rule,
    base: &[f64],
    m: usize,
    us: &mut Vec<f64>,
    lens: &mut Vec<f64>,
    evals: &mut usize,
) -> f64 {
    us.clear();
    lens.clear();
    let mut a = 0.0;
    let mut ea = rule.end(sp, a, evals);
    us.push(a);
    let mut total = 0.0;
    for w in base.windows(2) {
        let (lo, hi) = (w[0], w[1]);
        for j in 1..=m {
            let b = if j == m {
                hi
            } else {
                lo + (hi - lo) * (j as f64 / m as f64)
            };
            let eb = rule.end(sp, b, evals);
            let v = rule.panel(sp, a, b, ea, eb, evals);
            us.push(b);
            lens.push(v);
            total += v;
            (a, ea) = (b, eb);
        }
    }
    total
}

/// Where a segment's measurement goes: its table entries, the length of
/// each step, and its bound and cost.
type Out<'a> = (&'a mut Vec<f64>, &'a mut Vec<f64>, &'a mut SegmentStats);

/// A uniform rule on the steps `base`: every step split into m = 1, 2,
/// 4, … equal panels until two successive totals differ by at most
/// `target` (scene units), the bound being that last difference.
fn uniform((sp, rule): (&Speed, Rule), base: &[f64], target: f64, (us, lens, stats): Out<'_>) {
    let steps = base.len() - 1;
    let mut m = 1;
    let mut prev = uniform_level(sp, rule, base, m, us, lens, &mut stats.evals);
    loop {
        if 2 * m * steps > MAX_PANELS_PER_SEGMENT {
            // cannot refine: the bound is the last difference seen (or, on
            // the first level, the whole value: nothing is known).
            if stats.bound == 0.0 {
                stats.bound = prev.abs();
            }
            return;
        }
        m *= 2;
        let next = uniform_level(sp, rule, base, m, us, lens, &mut stats.evals);
        let diff = (next - prev).abs();
        stats.bound = diff;
        if diff <= target {
            return;
        }
        prev = next;
    }
}

/// Halves `first` and its halves (depth first, left before right) until
/// each passes the halving test against `target`, appending the halves
/// kept.
fn halve(
    (sp, rule): (&Speed, Rule),
    first: Panel,
    target: f64,
    stack: &mut Vec<Panel>,
    (us, lens, stats): Out<'_>,
) {
    let evals = &mut stats.evals;
    stack.push(first);
    while let Some(p) = stack.pop() {
        let m = 0.5 * (p.a + p.b);
        let em = rule.end(sp, m, evals);
        let left = rule.panel(sp, p.a, m, p.ea, em, evals);
        let right = rule.panel(sp, m, p.b, em, p.eb, evals);
        let diff = (left + right - p.value).abs();
        let full = us.len() + stack.len() + 2 >= MAX_PANELS_PER_SEGMENT;
        if diff <= target * (p.b - p.a) || p.depth >= MAX_DEPTH || full || m <= p.a || m >= p.b {
            stats.bound += diff;
            us.push(m);
            lens.push(left);
            us.push(p.b);
            lens.push(right);
        } else {
            // right first, so the left half is refined (and emitted) first
            stack.push(Panel {
                a: m,
                b: p.b,
                ea: em,
                eb: p.eb,
                value: right,
                depth: p.depth + 1,
            });
            stack.push(Panel {
                a: p.a,
                b: m,
                ea: p.ea,
                eb: em,
                value: left,
                depth: p.depth + 1,
            });
        }
    }
}

/// An adaptive rule on the steps `base`: each panel halved until
/// |R(a,m) + R(m,b) − R(a,b)| ≤ `target` × its width (its share of the
/// target, the segment being 1 wide in u), the bound summing those.
fn adaptive(
    (sp, rule): (&Speed, Rule),
    base: &[f64],
    target: f64,
    stack: &mut Vec<Panel>,
    (us, lens, stats): Out<'_>,
) {
    stack.clear();
    us.push(0.0);
    let mut ea0 = rule.end(sp, 0.0, &mut stats.evals);
    for w in base.windows(2) {
        let (a, b) = (w[0], w[1]);
        let eb0 = rule.end(sp, b, &mut stats.evals);
        let value = rule.panel(sp, a, b, ea0, eb0, &mut stats.evals);
        let first = Panel {
            a,
            b,
            ea: ea0,
            eb: eb0,
            value,
            depth: 0,
        };
        halve((sp, rule), first, target, stack, (us, lens, stats));
        ea0 = eb0;
    }
}

/// The `table` method: one chord per step of `base` (Parent, Table 3.1);
/// the bound is twice the summed chord-halving differences, a chord's
/// error being about 4/3 of that difference on a smooth arc.
fn fixed_table(
    sp: &Speed,
    base: &[f64],
    us: &mut Vec<f64>,
    lens: &mut Vec<f64>,
    stats: &mut SegmentStats,
) {
    let mut a = 0.0;
    let mut pa = sp.point(a);
    us.push(a);
    let mut halving = 0.0;
    for &b in &base[1..] {
        let pb = sp.point(b);
        let pm = sp.point(0.5 * (a + b));
        let chord = (pb - pa).length();
        halving += ((pm - pa).length() + (pb - pm).length() - chord).abs();
        us.push(b);
        lens.push(chord);
        (a, pa) = (b, pb);
    }
    stats.evals += 2 * base.len() - 1;
    stats.bound = 2.0 * halving;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::curve::CubicSegment;

    #[test]
    fn quadratic_roots_are_accurate_and_handle_degenerate_cases() {
        let [r0, r1] = quadratic_roots(1.0, -1e8, 1.0);
        let (big, small) = (r0.unwrap(), r1.unwrap());
        assert!((big - 1e8).abs() < 1e-6 && (small - 1e-8).abs() < 1e-22);
        assert_eq!(quadratic_roots(0.0, 2.0, -1.0), [Some(0.5), None]);
        assert_eq!(quadratic_roots(0.0, 0.0, 1.0), [None, None]);
        assert_eq!(quadratic_roots(1.0, 0.0, 1.0), [None, None]);
        // (u − 0.3)², rounded
        let [a, b] = quadratic_roots(1.0, -0.6, 0.09);
        assert!((a.unwrap() - 0.3).abs() < 1e-8 && (b.unwrap() - 0.3).abs() < 1e-8);
    }

    #[test]
    fn interior_cusps_become_table_entries() {
        let c = 0.437;
        let cusp = CubicSegment::new(
            DVec3::new(c * c, -c * c * c, 0.0),
            DVec3::new(-2.0 * c, 3.0 * c * c, 0.0),
            DVec3::new(1.0, -3.0 * c, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
        );
        let sp = Speed::new(&cusp, true);
        let opts = ArcLengthOptions::default();
        let rule = Rule::of(opts.method, crate::numeric::gauss::cached(8));
        let (mut us, mut lens) = (Vec::new(), Vec::new());
        measure_segment(
            &sp,
            rule,
            &opts,
            &mut Scratch::default(),
            &mut us,
            &mut lens,
        );
        assert!(us.iter().any(|&u| (u - c).abs() < 1e-12), "{us:?}");
        assert!(us.windows(2).all(|w| w[0] < w[1]));
        // a smooth segment gets none
        let smooth = CubicSegment::new(DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z);
        let mut base = vec![0.0, 0.5, 1.0];
        insert_cusps(&Speed::new(&smooth, true), &mut base, &mut 0);
        assert_eq!(base, vec![0.0, 0.5, 1.0]);
    }
}
