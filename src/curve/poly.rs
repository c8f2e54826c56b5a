//! Interpolating polynomials in a segment's local parameter, for the
//! families that fit polynomials through keys (four-point, blended
//! parabolas).
//!
//! Newton's divided differences give the interpolant through nodes
//! `(s_k, y_k)`; it is then expanded into power form by the nested
//! multiplication `N(s) = a₀ + (s − s₀)(a₁ + (s − s₁)(a₂ + …))` (Burden &
//! Faires, "Numerical Analysis", ch. 3, divided differences). Putting the segment's start key
//! first (`s₀ = 0`) makes the constant coefficient exactly that key.

use glam::DVec3;

/// Power-form coefficients `[c0, c1, c2, c3]` of the polynomial of degree
/// `nodes.len() − 1` (at most 3) through `(nodes[k], values[k])`. Nodes must
/// be distinct.
pub(super) fn interpolate(nodes: &[f64], values: &[DVec3]) -> [DVec3; 4] {
    let m = nodes.len();
    debug_assert!((1..=4).contains(&m) && values.len() == m);
    // divided differences, in place: a[k] = f[s_0, …, s_k]
    let mut a = [DVec3::ZERO; 4];
    a[..m].copy_from_slice(values);
    for order in 1..m {
        for k in (order..m).rev() {
            a[k] = (a[k] - a[k - 1]) / (nodes[k] - nodes[k - order]);
        }
    }
    // nested multiplication, keeping power-form coefficients in c
    let mut c = [DVec3::ZERO; 4];
    c[0] = a[m - 1];
    for k in (0..m - 1).rev() {
        // c ← c·(s − s_k) + a[k]
        let sk = nodes[k];
        for j in (1..4).rev() {
            c[j] = c[j - 1] - sk * c[j];
        }
        c[0] = a[k] - sk * c[0];
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_a_cubic_from_four_points() {
        let q = [
            DVec3::new(1.0, -2.0, 0.5),
            DVec3::new(0.3, 4.0, -1.0),
            DVec3::new(-2.0, 0.0, 3.0),
            DVec3::new(0.7, 1.0, -0.25),
        ];
        let f = |s: f64| ((q[3] * s + q[2]) * s + q[1]) * s + q[0];
        let nodes = [0.0, 1.0, -0.6, 2.3];
        let values: Vec<DVec3> = nodes.iter().map(|&s| f(s)).collect();
        let c = interpolate(&nodes, &values);
        assert_eq!(c[0], values[0]);
        for k in 0..4 {
            assert!((c[k] - q[k]).abs().max_element() < 1e-13, "{k}: {:?}", c[k]);
        }
        let c2 = interpolate(&nodes[..3], &values[..3]);
        assert_eq!(c2[3], DVec3::ZERO);
        for (s, v) in nodes[..3].iter().zip(&values[..3]) {
            let p = (c2[2] * *s + c2[1]) * *s + c2[0];
            assert!((p - *v).abs().max_element() < 1e-12);
        }
    }
}
