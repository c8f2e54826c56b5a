//! Monotonicity check: finds where a distance-time function backs up.
//!
//! The function is sampled on a uniform grid of [`GRID_INTERVALS`] + 1
//! points joined with the family's own critical points (knots, and the
//! exact times where its speed changes sign, found analytically by each
//! family). The largest drop `max_{a ≤ b} E(a) − E(b)` over these points is
//! the witness; because every point where the speed changes sign is in the
//! set, a drop of a family with analytic critical points is found exactly.
//! For the Penner back/elastic/bounce sets (known from their formulas to
//! back up) the grid locates the drop, then a golden-section search
//! refines both ends within one grid step.

use super::error::Backtrack;

/// Uniform grid intervals on [0, 1] (resolution 1/4096 in normalized time).
pub const GRID_INTERVALS: usize = 4096;

/// Drops of at most this much normalized distance are rounding noise, not
/// backing up.
pub const BACKTRACK_TOL_DISTANCE: f64 = 1e-12;

/// Returns where `e` backs up the most, or `None` if it never drops by more
/// than [`BACKTRACK_TOL_DISTANCE`] over the grid and `critical` (times in
/// [0, 1]; others are ignored).
pub(crate) fn find_backtrack(e: &dyn Fn(f64) -> f64, critical: &[f64]) -> Option<Backtrack> {
    let mut ts: Vec<f64> = (0..=GRID_INTERVALS)
        .map(|i| i as f64 / GRID_INTERVALS as f64)
        .chain(critical.iter().copied().filter(|t| (0.0..=1.0).contains(t)))
        .collect();
    ts.sort_by(f64::total_cmp);
    ts.dedup();
    let mut best: Option<Backtrack> = None;
    let (mut t_max, mut e_max) = (ts[0], e(ts[0]));
    for &t in &ts[1..] {
        let v = e(t);
        if v > e_max {
            (t_max, e_max) = (t, v);
        } else if e_max - v > BACKTRACK_TOL_DISTANCE
            && best.is_none_or(|b| e_max - v > b.distance_earlier - b.distance_later)
        {
            best = Some(Backtrack {
                earlier: t_max,
                distance_earlier: e_max,
                later: t,
                distance_later: v,
            });
        }
    }
    best.map(|b| refine(e, b))
}

/// Polishes a witness: the earlier end to a local maximum and the later end
/// to a local minimum, each within one grid step, keeping their order.
fn refine(e: &dyn Fn(f64) -> f64, b: Backtrack) -> Backtrack {
    let step = 1.0 / GRID_INTERVALS as f64;
    let lo = (b.earlier - step).max(0.0);
    let hi = (b.earlier + step).min(b.later);
    let earlier = golden(&|t| -e(t), lo, hi, b.earlier);
    let lo = (b.later - step).max(earlier);
    let hi = (b.later + step).min(1.0);
    let later = golden(e, lo, hi, b.later);
    let out = Backtrack {
        earlier,
        distance_earlier: e(earlier),
        later,
        distance_later: e(later),
    };
    // Keep the sampled witness if polishing did not improve it.
    if out.distance_earlier - out.distance_later >= b.distance_earlier - b.distance_later {
        out
    } else {
        b
    }
}

/// Golden-section minimisation of `f` on [lo, hi]; returns `start` if that
/// is better than what the search finds.
fn golden(f: &dyn Fn(f64) -> f64, mut lo: f64, mut hi: f64, start: f64) -> f64 {
    const INV_PHI: f64 = 0.618_033_988_749_894_9;
    for _ in 0..60 {
        let a = hi - INV_PHI * (hi - lo);
        let b = lo + INV_PHI * (hi - lo);
        if f(a) < f(b) {
            hi = b;
        } else {
            lo = a;
        }
    }
    let m = 0.5 * (lo + hi);
    if f(m) < f(start) {
        m
    } else {
        start
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn monotone_function_has_no_witness() {
        assert!(find_backtrack(&|t| t * t, &[]).is_none());
        // A stall (flat stretch) is not backing up.
        assert!(find_backtrack(&|t: f64| t.clamp(0.3, 0.6), &[]).is_none());
    }

    #[test]
    fn dip_between_grid_points_is_found_through_critical_points() {
        // A narrow dip of depth 1e-3 centred at 0.3 + 1/8192 (between grid
        // points), width 1e-5: only the critical point reveals it.
        let c = 0.3 + 0.5 / GRID_INTERVALS as f64;
        let f = move |t: f64| t - 1e-3 * (-(((t - c) / 1e-6).powi(2))).exp();
        assert!(find_backtrack(&f, &[]).is_none());
        let w = find_backtrack(&f, &[c]).expect("dip found");
        assert!((w.later - c).abs() < 1e-6, "{w:?}");
        assert!(w.distance_earlier - w.distance_later > 9e-4);
    }

    #[test]
    fn dips_are_found_down_to_the_tolerance() {
        // A cubic dip of depth `depth` on [0.5, 0.5 + w] (w = 0.01), on top
        // of a stall: found with its exact depth for every depth above the
        // tolerance, none below it.
        for depth in [1e-1, 1e-3, 1e-6, 1e-9, 1e-11, 1e-13] {
            let f = move |t: f64| {
                let u = ((t - 0.5) / 0.01).clamp(0.0, 1.0);
                0.5 - depth * 27.0 / 4.0 * u * (1.0 - u) * (1.0 - u)
            };
            // Minimum of u(1 − u)² at u = 1/3, value 4/27.
            let w = find_backtrack(&f, &[0.5 + 0.01 / 3.0]);
            if depth > BACKTRACK_TOL_DISTANCE {
                let w = w.expect("dip found");
                let found = w.distance_earlier - w.distance_later;
                assert!(
                    (found - depth).abs() <= 1e-9 * depth + 1e-15,
                    "{depth}: {found}"
                );
            } else {
                assert!(w.is_none(), "{depth}");
            }
        }
    }

    #[test]
    fn witness_is_the_deepest_drop() {
        // Sine wave over a ramp: drops by ~0.17 on each descending flank.
        let f = |t: f64| 0.5 * t + 0.1 * (20.0 * t).sin();
        let w = find_backtrack(&f, &[]).expect("backs up");
        assert!(w.earlier < w.later);
        assert!(w.distance_later < w.distance_earlier);
        assert!((f(w.later) - w.distance_later).abs() < 1e-15);
    }
}
