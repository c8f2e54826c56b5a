//! Measuring one segment: the breakpoint table (u_j, length of each step)
//! that the map stores, built by the chosen quadrature or chord table.
//!
//! Every method starts from `table_steps` equal parameter steps. Then:
//! - uniform methods (`gauss`, `simpson`, `trapezoid`) split every step
//!   into m equal panels, m = 1, 2, 4, …, until two successive totals
//!   differ by at most the absolute target T (the composite-rule
//!   refinement of Burden & Faires, "Numerical Analysis", §4.4); the
//!   reported bound is that last difference, which exceeds the error of
//!   the finer total by the factor 2^p − 1 (p = 2, 4, 2n) when the rule
//!   is in its asymptotic regime;
//! - adaptive methods (`adaptive-gauss`, `adaptive-simpson`,
//!   `adaptive-table`) halve a panel [a, b] until
//!   |R(a,m) + R(m,b) − R(a,b)| ≤ T (b − a) (its share of T by width,
//!   the segment being 1 wide in u),
//!   keep the two halves, and add that difference to the bound
//!   (Lyness, "Notes on the adaptive Simpson quadrature routine", JACM
//!   1969; for chords, Parent, "Computer Animation", §3.2.2, adaptive
//!   forward differencing);
//! - `table` keeps the `table_steps` chords (Parent, Table 3.1); its bound
//!   is twice the summed chord-halving differences, since a chord's error
//!   is about 4/3 of that difference for a smooth arc.
//!
//! T = accuracy × (chord polygon length over the steps). Closed-form
//! segments get the steps with exact step lengths.

use super::gauss::GaussLegendre;
use super::options::{ArcLengthOptions, Method};
use super::speed::Speed;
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
        match self {
            Rule::Gauss(_) => End::default(),
            Rule::Simpson | Rule::Trapezoid => {
                *evals += 1;
                End {
                    f: sp.at(u),
                    p: DVec3::ZERO,
                }
            }
            Rule::Chord => {
                *evals += 1;
                End {
                    f: 0.0,
                    p: sp.point(u),
                }
            }
        }
    }

    /// The rule's value over [a, b]; the same call answers queries, so a
    /// query at a table entry reproduces the stored step exactly.
    pub fn panel(self, sp: &Speed, a: f64, b: f64, ea: End, eb: End, evals: &mut usize) -> f64 {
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

/// Measures one segment: appends its table entries u_j (from 0 to 1
/// inclusive) to `us` and the length of each step to `lens`.
pub fn measure_segment(
    sp: &Speed,
    rule: Rule,
    opts: &ArcLengthOptions,
    us: &mut Vec<f64>,
    lens: &mut Vec<f64>,
) -> SegmentStats {
    us.clear();
    lens.clear();
    let steps = opts.table_steps.get();
    let grid = |j: usize, n: usize| if j == n { 1.0 } else { j as f64 / n as f64 };
    if sp.is_closed() {
        let mut prev = sp.antiderivative(0.0);
        us.push(0.0);
        for j in 1..=steps {
            let u = grid(j, steps);
            let f = sp.antiderivative(u);
            us.push(u);
            lens.push((f - prev).max(0.0));
            prev = f;
        }
        return SegmentStats {
            bound: sp.closed_form_error(0.0, 1.0),
            evals: 0,
        };
    }
    let mut stats = SegmentStats::default();
    if opts.method == Method::Table {
        fixed_table(sp, steps, us, lens, &mut stats);
        return stats;
    }
    // chord polygon: a lower bound of the length, to scale the tolerance
    let mut polygon = 0.0;
    let mut prev = sp.point(0.0);
    for j in 1..=steps {
        let p = sp.point(grid(j, steps));
        polygon += (p - prev).length();
        prev = p;
    }
    stats.evals += steps + 1;
    let target = opts.accuracy.get() * polygon;
    match opts.method {
        Method::Gauss | Method::Simpson | Method::Trapezoid => {
            uniform(sp, rule, steps, target, us, lens, &mut stats)
        }
        // adaptive-gauss, adaptive-simpson, adaptive-table (table returned above)
        _ => adaptive(sp, rule, steps, target, us, lens, &mut stats),
    }
    stats
}

/// One level of a uniform rule with `n` panels; returns the total.
fn uniform_level(
    sp: &Speed,
    rule: Rule,
    n: usize,
    us: &mut Vec<f64>,
    lens: &mut Vec<f64>,
    evals: &mut usize,
) -> f64 {
    us.clear();
    lens.clear();
    let u_at = |j: usize| if j == n { 1.0 } else { j as f64 / n as f64 };
    let mut a = 0.0;
    let mut ea = rule.end(sp, a, evals);
    us.push(a);
    let mut total = 0.0;
    for j in 1..=n {
        let b = u_at(j);
        let eb = rule.end(sp, b, evals);
        let v = rule.panel(sp, a, b, ea, eb, evals);
        us.push(b);
        lens.push(v);
        total += v;
        (a, ea) = (b, eb);
    }
    total
}

fn uniform(
    sp: &Speed,
    rule: Rule,
    steps: usize,
    target: f64,
    us: &mut Vec<f64>,
    lens: &mut Vec<f64>,
    stats: &mut SegmentStats,
) {
    let mut n = steps;
    let mut prev = uniform_level(sp, rule, n, us, lens, &mut stats.evals);
    loop {
        if 2 * n > MAX_PANELS_PER_SEGMENT {
            // cannot refine: the bound is the last difference seen (or, on
            // the first level, the whole value: nothing is known).
            if stats.bound == 0.0 {
                stats.bound = prev.abs();
            }
            return;
        }
        n *= 2;
        let next = uniform_level(sp, rule, n, us, lens, &mut stats.evals);
        let diff = (next - prev).abs();
        stats.bound = diff;
        if diff <= target {
            return;
        }
        prev = next;
    }
}

fn adaptive(
    sp: &Speed,
    rule: Rule,
    steps: usize,
    target: f64,
    us: &mut Vec<f64>,
    lens: &mut Vec<f64>,
    stats: &mut SegmentStats,
) {
    struct Panel {
        a: f64,
        b: f64,
        ea: End,
        eb: End,
        value: f64,
        depth: u32,
    }
    let evals = &mut stats.evals;
    let mut stack: Vec<Panel> = Vec::with_capacity(64);
    us.push(0.0);
    let mut ea0 = rule.end(sp, 0.0, evals);
    for j in 0..steps {
        let a = if j == 0 { 0.0 } else { j as f64 / steps as f64 };
        let b = if j + 1 == steps {
            1.0
        } else {
            (j + 1) as f64 / steps as f64
        };
        let eb0 = rule.end(sp, b, evals);
        let value = rule.panel(sp, a, b, ea0, eb0, evals);
        stack.push(Panel {
            a,
            b,
            ea: ea0,
            eb: eb0,
            value,
            depth: 0,
        });
        while let Some(p) = stack.pop() {
            let m = 0.5 * (p.a + p.b);
            let em = rule.end(sp, m, evals);
            let left = rule.panel(sp, p.a, m, p.ea, em, evals);
            let right = rule.panel(sp, m, p.b, em, p.eb, evals);
            let diff = (left + right - p.value).abs();
            let full = us.len() + stack.len() + 2 >= MAX_PANELS_PER_SEGMENT;
            if diff <= target * (p.b - p.a) || p.depth >= MAX_DEPTH || full || m <= p.a || m >= p.b
            {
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
        ea0 = eb0;
    }
}

fn fixed_table(
    sp: &Speed,
    steps: usize,
    us: &mut Vec<f64>,
    lens: &mut Vec<f64>,
    stats: &mut SegmentStats,
) {
    let u_at = |j: usize| {
        if j == steps {
            1.0
        } else {
            j as f64 / steps as f64
        }
    };
    let mut a = 0.0;
    let mut pa = sp.point(a);
    us.push(a);
    let mut halving = 0.0;
    for j in 1..=steps {
        let b = u_at(j);
        let pb = sp.point(b);
        let pm = sp.point(0.5 * (a + b));
        let chord = (pb - pa).length();
        halving += ((pm - pa).length() + (pb - pm).length() - chord).abs();
        us.push(b);
        lens.push(chord);
        (a, pa) = (b, pb);
    }
    stats.evals += 2 * steps + 1;
    stats.bound = 2.0 * halving;
}
