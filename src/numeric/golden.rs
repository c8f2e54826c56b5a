//! Golden-section search for the minimum of a unimodal function on an
//! interval (Kiefer, "Sequential minimax search for a maximum", 1953;
//! Press et al., *Numerical Recipes*, §10.2).

/// The point of `[a, b]` where `f` is smallest, for `f` unimodal there:
/// `iterations` golden-section steps, each shrinking the bracket by
/// 1/φ ≈ 0.618 (60 steps: 3e-13 of the interval; 80 steps: 2e-17).
pub fn golden_min(f: impl Fn(f64) -> f64, a: f64, b: f64, iterations: usize) -> f64 {
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut lo, mut hi) = (a, b);
    for _ in 0..iterations {
        let (c, d) = (hi - g * (hi - lo), lo + g * (hi - lo));
        if f(c) < f(d) {
            hi = d;
        } else {
            lo = c;
        }
    }
    0.5 * (lo + hi)
}

/// The point of `[a, b]` where `f` is largest, for `f` unimodal there:
/// [`golden_min`] of `−f`, except that of two equal values the lower part
/// of the bracket is kept (the search then settles at `a` on a plateau).
pub fn golden_max(f: impl Fn(f64) -> f64, a: f64, b: f64, iterations: usize) -> f64 {
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut lo, mut hi) = (a, b);
    for _ in 0..iterations {
        let (c, d) = (hi - g * (hi - lo), lo + g * (hi - lo));
        if f(c) >= f(d) {
            hi = d;
        } else {
            lo = c;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_vertex_of_a_parabola() {
        let x = golden_min(|x| (x - 0.3) * (x - 0.3) + 2.0, -1.0, 4.0, 80);
        // a smooth minimum is found to about sqrt(f64 epsilon) of the interval
        assert!((x - 0.3).abs() < 1e-6, "{x}");
    }
}
