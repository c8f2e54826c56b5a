//! Gauss–Legendre rules on [−1, 1], computed once per point count and cached.
//!
//! The nodes are the roots of the Legendre polynomial Pₙ, found by Newton's
//! method from Tricomi's initial guess xᵢ ≈ cos(π(i − ¼)/(n + ½)), with Pₙ
//! and Pₙ′ from the three-term recurrence
//! (k+1)P_{k+1} = (2k+1)x P_k − k P_{k−1}; the weights are
//! wᵢ = 2 / ((1 − xᵢ²) Pₙ′(xᵢ)²) (Abramowitz & Stegun 25.4.29; Press et al.,
//! "Numerical Recipes", 3rd ed., §4.6.1). Newton converges quadratically,
//! so the nodes reach full f64 precision in a handful of steps.

use std::sync::OnceLock;

/// An n-point Gauss–Legendre rule on [−1, 1], exact for polynomials of
/// degree ≤ 2n − 1. Nodes ascend.
#[derive(Debug, Clone, PartialEq)]
pub struct GaussLegendre {
    nodes: Vec<f64>,
    weights: Vec<f64>,
}

const MAX_POINTS: usize = 64;

static RULES: [OnceLock<GaussLegendre>; MAX_POINTS + 1] =
    [const { OnceLock::new() }; MAX_POINTS + 1];

/// The cached n-point rule, for 1 ≤ n ≤ 64 (`None` otherwise).
#[cfg(test)]
fn gauss_legendre(n: usize) -> Option<&'static GaussLegendre> {
    if n == 0 || n > MAX_POINTS {
        return None;
    }
    Some(RULES[n].get_or_init(|| GaussLegendre::compute(n)))
}

/// The cached rule for `n` clamped to 1..=64 (the arc-length map clamps
/// its point count to 2..=64 first).
pub(crate) fn cached(n: usize) -> &'static GaussLegendre {
    let n = n.clamp(1, MAX_POINTS);
    RULES[n].get_or_init(|| GaussLegendre::compute(n))
}

/// Pₙ(x) and Pₙ′(x) by the three-term recurrence (|x| < 1).
fn legendre(n: usize, x: f64) -> (f64, f64) {
    let (mut p0, mut p1) = (1.0, x);
    for k in 1..n {
        let kf = k as f64;
        let p2 = ((2.0 * kf + 1.0) * x * p1 - kf * p0) / (kf + 1.0);
        p0 = p1;
        p1 = p2;
    }
    if n == 0 {
        return (1.0, 0.0);
    }
    // Pₙ′ = n (x Pₙ − Pₙ₋₁) / (x² − 1)
    let dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
    (p1, dp)
}

/// The positive nodes and their weights of the 16-point rule as
/// published (Abramowitz & Stegun, Table 25.4), which the computed rule
/// matches within 1.2e-16: tabulated so that the played measures built on
/// it keep their last bits.
const TABLE_16: ([f64; 8], [f64; 8]) = (
    [
        0.095_012_509_837_637_44,
        0.281_603_550_779_258_9,
        0.458_016_777_657_227_4,
        0.617_876_244_402_643_7,
        0.755_404_408_355_003,
        0.865_631_202_387_831_7,
        0.944_575_023_073_232_6,
        0.989_400_934_991_649_9,
    ],
    [
        0.189_450_610_455_068_5,
        0.182_603_415_044_923_6,
        0.169_156_519_395_002_5,
        0.149_595_988_816_576_7,
        0.124_628_971_255_533_9,
        0.095_158_511_682_492_78,
        0.062_253_523_938_647_89,
        0.027_152_459_411_754_1,
    ],
);

impl GaussLegendre {
    fn compute(n: usize) -> Self {
        if n == 16 {
            let (x, w) = TABLE_16;
            let nodes = x.iter().rev().map(|v| -v).chain(x).collect();
            let weights = w.iter().rev().chain(&w).copied().collect();
            return GaussLegendre { nodes, weights };
        }
        Self::newton(n)
    }

    /// The rule by Newton's method on Pₙ (see the module docs).
    fn newton(n: usize) -> Self {
        let mut nodes = vec![0.0; n];
        let mut weights = vec![0.0; n];
        let nf = n as f64;
        for i in 0..n.div_ceil(2) {
            // i-th largest root
            let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (nf + 0.5)).cos();
            for _ in 0..100 {
                let (p, dp) = legendre(n, x);
                let dx = p / dp;
                x -= dx;
                if dx.abs() <= 1e-17 {
                    break;
                }
            }
            if n % 2 == 1 && i == n / 2 {
                x = 0.0; // the middle root is exactly zero
            }
            let (_, dp) = legendre(n, x);
            let w = 2.0 / ((1.0 - x * x) * dp * dp);
            nodes[n - 1 - i] = x;
            nodes[i] = -x;
            weights[n - 1 - i] = w;
            weights[i] = w;
        }
        GaussLegendre { nodes, weights }
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Nodes on [−1, 1], ascending.
    pub fn nodes(&self) -> &[f64] {
        &self.nodes
    }

    /// Weights, summing to 2.
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// ∫ₐᵇ f by this rule mapped affinely onto [a, b].
    pub fn integrate(&self, a: f64, b: f64, mut f: impl FnMut(f64) -> f64) -> f64 {
        let half = 0.5 * (b - a);
        let mid = 0.5 * (a + b);
        let mut sum = 0.0;
        for (x, w) in self.nodes.iter().zip(&self.weights) {
            sum += w * f(mid + half * x);
        }
        half * sum
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tabulated_16_point_rule_is_the_computed_one() {
        let (table, newton) = (cached(16), GaussLegendre::newton(16));
        for (a, b) in table.nodes().iter().zip(newton.nodes()) {
            assert!((a - b).abs() <= 1.2e-16, "{a} {b}");
        }
        for (a, b) in table.weights().iter().zip(newton.weights()) {
            assert!((a - b).abs() <= 1.2e-16, "{a} {b}");
        }
    }

    #[test]
    fn five_points_match_closed_form() {
        // A&S 25.4.30: x = 0, ±⅓√(5 ∓ 2√(10/7)); w = 128/225, (322 ± 13√70)/900
        let r = gauss_legendre(5).unwrap();
        let x1 = (5.0 - 2.0 * (10.0f64 / 7.0).sqrt()).sqrt() / 3.0;
        let x2 = (5.0 + 2.0 * (10.0f64 / 7.0).sqrt()).sqrt() / 3.0;
        let s70 = 70.0f64.sqrt();
        let want_x = [-x2, -x1, 0.0, x1, x2];
        let want_w = [
            (322.0 - 13.0 * s70) / 900.0,
            (322.0 + 13.0 * s70) / 900.0,
            128.0 / 225.0,
            (322.0 + 13.0 * s70) / 900.0,
            (322.0 - 13.0 * s70) / 900.0,
        ];
        for i in 0..5 {
            assert!((r.nodes()[i] - want_x[i]).abs() < 2e-16, "node {i}");
            assert!((r.weights()[i] - want_w[i]).abs() < 4e-16, "weight {i}");
        }
    }

    #[test]
    fn rules_integrate_polynomials_of_degree_2n_minus_1_exactly() {
        for n in [1usize, 2, 5, 8, 16, 24, 40, 64] {
            let r = gauss_legendre(n).unwrap();
            assert_eq!(r.len(), n);
            let wsum: f64 = r.weights().iter().sum();
            assert!((wsum - 2.0).abs() < 1e-14, "n={n} weights sum {wsum}");
            for d in 0..2 * n {
                // ∫₀¹ (d+1) x^d dx = 1
                let got = r.integrate(0.0, 1.0, |x| (d as f64 + 1.0) * x.powi(d as i32));
                assert!((got - 1.0).abs() < 4e-14, "n={n} degree {d}: {got}");
            }
        }
        assert!(gauss_legendre(0).is_none() && gauss_legendre(65).is_none());
    }
}
