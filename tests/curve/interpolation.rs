//! What each family passes through, reproduces and agrees with: closed
//! forms, independent reference formulations, and convergence orders over a
//! sweep of key densities.

use crate::common::curve as curve_common;

use curve_common::*;
use glam::DVec3;
use gltf_pace::curve::{CubicPath, Curve, CurveError, Keys, SplineKind, Tcb};

/// Relative tolerance for "passes through the key" (dimensionless, times
/// the key set's scale in scene units).
const THROUGH_REL: f64 = 1e-12;

fn with_holds() -> (Vec<f64>, Vec<DVec3>) {
    let (mut times, mut points) = uneven_keys();
    // hold at key 2 (keys 2 and 3 equal) and a double hold at the end
    points.insert(3, points[2]);
    times.insert(3, 0.9);
    let last = *points.last().unwrap();
    points.push(last);
    points.push(last);
    times.push(4.0);
    times.push(4.2);
    (times, points)
}

#[test]
fn interpolating_families_pass_through_every_key() {
    for (times, points) in [uneven_keys(), with_holds()] {
        let tol = THROUGH_REL * scale(&points);
        for kind in all_kinds().iter().filter(|k| k.is_interpolating()) {
            let path = fit_points(&times, &points, kind);
            assert_eq!(path.knots(), &times[..]);
            for (i, (&t, &p)) in times.iter().zip(&points).enumerate() {
                let err = (path.position(t) - p).length();
                assert!(err <= tol, "{} key {i}: off by {err}", kind.name());
                if i > 0 {
                    let end = path.segments()[i - 1].eval(1.0);
                    let err = (end - p).length();
                    assert!(
                        err <= tol,
                        "{} end of segment {}: {err}",
                        kind.name(),
                        i - 1
                    );
                }
            }
        }
    }
}

/// Weights of the real keys in a point of B-spline segment `i` of a stretch
/// of `n` keys: the uniform cubic basis on controls `p_{i−1} … p_{i+2}`,
/// with each mirrored phantom (`2p₀ − p₁`, `2p_{n−1} − p_{n−2}`) folded into
/// the keys it is made of.
fn bspline_weights(n: usize, i: usize, u: f64) -> Vec<f64> {
    let basis = [
        (1.0 - u).powi(3) / 6.0,
        (3.0 * u * u * u - 6.0 * u * u + 4.0) / 6.0,
        (-3.0 * u * u * u + 3.0 * u * u + 3.0 * u + 1.0) / 6.0,
        u * u * u / 6.0,
    ];
    let mut w = vec![0.0; n];
    for (k, b) in basis.into_iter().enumerate() {
        let j = i as isize - 1 + k as isize;
        if j < 0 {
            w[0] += 2.0 * b;
            w[1] -= b;
        } else if j as usize >= n {
            w[n - 1] += 2.0 * b;
            w[n - 2] -= b;
        } else {
            w[j as usize] += b;
        }
    }
    w
}

#[test]
fn bspline_is_a_convex_combination_of_the_keys() {
    let (times, points) = uneven_keys();
    let n = points.len();
    let path = fit_points(&times, &points, &SplineKind::BSpline);
    let tol = THROUGH_REL * scale(&points);
    assert!((path.position(times[0]) - points[0]).length() <= tol);
    assert!((path.position(times[n - 1]) - points[n - 1]).length() <= tol);
    let (lo, hi) = points
        .iter()
        .fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(*p), hi.max(*p))
        });
    for (i, seg) in path.segments().iter().enumerate() {
        for k in 0..=50 {
            let u = k as f64 / 50.0;
            let w = bspline_weights(n, i, u);
            assert!(w.iter().all(|&x| x >= -1e-15), "segment {i} u {u}: {w:?}");
            assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-14);
            let combo: DVec3 = w.iter().zip(&points).map(|(&x, &p)| x * p).sum();
            let p = seg.eval(u);
            assert!(
                (p - combo).length() < 1e-12 * scale(&points),
                "segment {i} u {u}"
            );
            assert!(p.cmpge(lo - tol).all() && p.cmple(hi + tol).all());
        }
    }
}

fn assert_same_path(a: &CubicPath, b: &CubicPath, what: &str) {
    assert_eq!(a.knots(), b.knots(), "{what}");
    for (i, (sa, sb)) in a.segments().iter().zip(b.segments()).enumerate() {
        for k in 0..4 {
            let d = (sa.coeffs[k] - sb.coeffs[k]).length();
            assert!(
                d < 1e-12 * (1.0 + sa.coeffs[k].length()),
                "{what}: segment {i} c{k} differs by {d}"
            );
        }
    }
}

#[test]
fn tcb_zero_and_cardinal_zero_are_catmull_rom() {
    for (times, points) in [uneven_keys(), with_holds()] {
        let cr = fit_points(&times, &points, &SplineKind::CatmullRom);
        let tcb0 = fit_points(&times, &points, &SplineKind::Tcb(Tcb::default()));
        let card0 = fit_points(&times, &points, &SplineKind::Cardinal { tension: 0.0 });
        let herm = fit_points(&times, &points, &SplineKind::Hermite);
        assert_same_path(&tcb0, &cr, "tcb(0,0,0) vs catmull-rom");
        assert_same_path(&card0, &cr, "cardinal(0) vs catmull-rom");
        assert_same_path(&herm, &cr, "estimated hermite vs catmull-rom");
        for tension in [-0.7, 0.25, 1.0] {
            let card = fit_points(&times, &points, &SplineKind::Cardinal { tension });
            let tcb = SplineKind::Tcb(Tcb {
                tension,
                ..Tcb::default()
            });
            assert_same_path(
                &card,
                &fit_points(&times, &points, &tcb),
                "cardinal vs tcb(T,0,0)",
            );
        }
    }
}

/// Closed form: on evenly spaced keys the classic Catmull–Rom matrix
/// `½[[0,2,0,0],[−1,0,1,0],[2,−5,4,−1],[−1,3,−3,1]]` gives each interior
/// segment.
#[test]
fn catmull_rom_matches_the_classic_matrix_on_even_keys() {
    let (_, points) = uneven_keys();
    let times: Vec<f64> = (0..points.len()).map(|i| 0.25 * i as f64).collect();
    let path = fit_points(&times, &points, &SplineKind::CatmullRom);
    for i in 1..points.len() - 2 {
        let [p0, p1, p2, p3] = [points[i - 1], points[i], points[i + 1], points[i + 2]];
        let want = [
            p1,
            0.5 * (p2 - p0),
            0.5 * (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3),
            0.5 * (-p0 + 3.0 * p1 - 3.0 * p2 + p3),
        ];
        for (k, w) in want.iter().enumerate() {
            assert!((path.segments()[i].coeffs[k] - *w).length() < 1e-13);
        }
    }
}

#[test]
fn per_key_tcb_overrides_global() {
    let (times, points) = uneven_keys();
    let g = Tcb {
        tension: 0.1,
        continuity: 0.3,
        bias: -0.2,
    };
    let global = fit_points(&times, &points, &SplineKind::Tcb(g));
    let same = vec![g; points.len()];
    assert_same_path(
        &fit_points(&times, &points, &SplineKind::TcbPerKey(same)),
        &global,
        "per-key = global",
    );
    // changing key 3 only changes the two segments that meet there
    let mut v = vec![g; points.len()];
    v[3].tension = 0.9;
    let local = fit_points(&times, &points, &SplineKind::TcbPerKey(v));
    for i in 0..points.len() - 1 {
        let changed = local.segments()[i] != global.segments()[i];
        assert_eq!(changed, i == 2 || i == 3, "segment {i}");
    }
    let keys = Keys {
        times: &times,
        points: &points,
        tangents: None,
    };
    let short = SplineKind::TcbPerKey(vec![g; 3]);
    assert_eq!(
        CubicPath::fit(&keys, &short),
        Err(CurveError::PerKeyCount {
            keys: points.len(),
            params: 3
        })
    );
}

/// Polynomial in time with vector coefficients.
fn poly_at(c: &[DVec3], t: f64) -> DVec3 {
    c.iter().rev().fold(DVec3::ZERO, |acc, &ci| acc * t + ci)
}

#[test]
fn reproduction_of_polynomials_in_time() {
    let (times, _) = uneven_keys();
    let line = [DVec3::new(1.0, -2.0, 0.5), DVec3::new(0.5, 3.0, -1.0)];
    let quad = [line[0], line[1], DVec3::new(-1.5, 0.25, 2.0)];
    let cubic = [quad[0], quad[1], quad[2], DVec3::new(0.75, -0.5, 0.3)];
    let check = |coeffs: &[DVec3], kind: &SplineKind| {
        let points: Vec<DVec3> = times.iter().map(|&t| poly_at(coeffs, t)).collect();
        let path = fit_points(&times, &points, kind);
        for k in 0..=350 {
            let t = k as f64 * 0.01;
            let err = (path.position(t) - poly_at(coeffs, t)).length();
            assert!(
                err < 1e-11,
                "{} degree {}: {err} at {t}",
                kind.name(),
                coeffs.len() - 1
            );
        }
    };
    // straight lines in time: every family that uses the key times
    for kind in [
        SplineKind::Linear,
        SplineKind::CatmullRom,
        SplineKind::FourPoint,
        SplineKind::BlendedParabolas,
        SplineKind::Natural,
    ] {
        check(&line, &kind);
    }
    check(&quad, &SplineKind::BlendedParabolas);
    check(&quad, &SplineKind::FourPoint);
    check(&cubic, &SplineKind::FourPoint);
}

/// Independent reference for blended parabolas: Hermite segments whose
/// velocities are the derivatives of the Lagrange parabola through each key
/// and its two neighbours, `v_i = (h_i δ_{i−1} + h_{i−1} δ_i)/(h_{i−1} + h_i)`.
#[test]
fn blended_parabolas_equal_bessel_hermite_inside() {
    let (times, points) = uneven_keys();
    let n = points.len();
    let path = fit_points(&times, &points, &SplineKind::BlendedParabolas);
    let v: Vec<DVec3> = (1..n - 1)
        .map(|i| {
            let (h0, h1) = (times[i] - times[i - 1], times[i + 1] - times[i]);
            let (d0, d1) = (
                (points[i] - points[i - 1]) / h0,
                (points[i + 1] - points[i]) / h1,
            );
            (h1 * d0 + h0 * d1) / (h0 + h1)
        })
        .collect();
    for i in 1..n - 2 {
        let h = times[i + 1] - times[i];
        let want = gltf_pace::curve::CubicSegment::hermite(
            points[i],
            v[i - 1] * h,
            points[i + 1],
            v[i] * h,
        );
        for k in 0..4 {
            let d = (path.segments()[i].coeffs[k] - want.coeffs[k]).length();
            assert!(d < 1e-11, "segment {i} c{k}: {d}");
        }
    }
}

/// Independent reference for the natural spline: the full 4(n−1) × 4(n−1)
/// system (interpolation, C1, C2, natural ends) in each segment's power
/// form, solved by Gaussian elimination with partial pivoting.
#[test]
#[allow(clippy::needless_range_loop)] // dense matrix rows and columns read clearest by index
fn natural_matches_dense_reference() {
    let (times, points) = uneven_keys();
    let n = points.len();
    let m = n - 1;
    let path = fit_points(&times, &points, &SplineKind::Natural);
    for axis in 0..3 {
        let dim = 4 * m;
        let mut a = vec![vec![0.0f64; dim + 1]; dim];
        let mut row = 0;
        let h: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
        // unknowns: per segment, coefficients of (t − t_i)^k, k = 0..3
        for i in 0..m {
            a[row][4 * i] = 1.0;
            a[row][dim] = points[i][axis];
            row += 1;
            for k in 0..4 {
                a[row][4 * i + k] = h[i].powi(k as i32);
            }
            a[row][dim] = points[i + 1][axis];
            row += 1;
        }
        for i in 0..m - 1 {
            // C1: b_i + 2c_i h + 3d_i h² − b_{i+1} = 0
            a[row][4 * i + 1] = 1.0;
            a[row][4 * i + 2] = 2.0 * h[i];
            a[row][4 * i + 3] = 3.0 * h[i] * h[i];
            a[row][4 * (i + 1) + 1] = -1.0;
            row += 1;
            // C2: 2c_i + 6d_i h − 2c_{i+1} = 0
            a[row][4 * i + 2] = 2.0;
            a[row][4 * i + 3] = 6.0 * h[i];
            a[row][4 * (i + 1) + 2] = -2.0;
            row += 1;
        }
        a[row][2] = 2.0;
        row += 1;
        a[row][4 * (m - 1) + 2] = 2.0;
        a[row][4 * (m - 1) + 3] = 6.0 * h[m - 1];
        row += 1;
        assert_eq!(row, dim);
        for col in 0..dim {
            let piv = (col..dim)
                .max_by(|&x, &y| a[x][col].abs().total_cmp(&a[y][col].abs()))
                .unwrap();
            a.swap(col, piv);
            for r in 0..dim {
                if r != col {
                    let f = a[r][col] / a[col][col];
                    for c in col..=dim {
                        a[r][c] -= f * a[col][c];
                    }
                }
            }
        }
        for i in 0..m {
            for k in 0..4 {
                let want = a[4 * i + k][dim] / a[4 * i + k][4 * i + k] * h[i].powi(k as i32);
                let got = path.segments()[i].coeffs[k][axis];
                assert!(
                    (got - want).abs() < 1e-10 * (1.0 + want.abs()),
                    "axis {axis} seg {i} c{k}: {got} vs {want}"
                );
            }
        }
    }
}

/// glTF 2.0 Appendix C cubic spline formula, written out independently.
#[test]
fn hermite_with_tangents_is_what_a_player_plays() {
    let times = [0.0, 0.5, 2.0];
    let points = [
        DVec3::ZERO,
        DVec3::new(1.0, 1.0, 0.0),
        DVec3::new(3.0, 0.0, 1.0),
    ];
    let ins = [
        DVec3::X,
        DVec3::new(0.5, -1.0, 0.0),
        DVec3::new(0.0, 2.0, 1.0),
    ];
    let outs = [
        DVec3::new(2.0, 0.0, 0.0),
        DVec3::new(1.5, 0.0, 0.5),
        DVec3::Z,
    ];
    let keys = Keys {
        times: &times,
        points: &points,
        tangents: Some((&ins, &outs)),
    };
    let path = CubicPath::fit(&keys, &SplineKind::Hermite).unwrap();
    for k in 0..=40 {
        let t = 2.0 * k as f64 / 40.0;
        let i = if t < 0.5 { 0 } else { 1 };
        let td = times[i + 1] - times[i];
        let s = ((t - times[i]) / td).min(1.0);
        let (s2, s3) = (s * s, s * s * s);
        let want = (2.0 * s3 - 3.0 * s2 + 1.0) * points[i]
            + td * (s3 - 2.0 * s2 + s) * outs[i]
            + (-2.0 * s3 + 3.0 * s2) * points[i + 1]
            + td * (s3 - s2) * ins[i + 1];
        assert!((path.position(t) - want).length() < 1e-14, "t {t}");
    }
    // zero tangents on equal keys: the CUBICSPLINE encoding of a hold
    let held = [DVec3::ONE, DVec3::ONE];
    let zero = [DVec3::ZERO; 2];
    let keys = Keys {
        times: &times[..2],
        points: &held,
        tangents: Some((&zero, &zero)),
    };
    let seg = CubicPath::fit(&keys, &SplineKind::Hermite)
        .unwrap()
        .segments()[0];
    assert_eq!(&seg.coeffs[1..], &[DVec3::ZERO; 3]);
}

#[test]
fn one_key_is_a_point_and_two_keys_a_line() {
    for kind in all_kinds() {
        let p = fit_points(&[1.5], &[DVec3::ONE], &kind);
        assert!(p.is_point());
        assert_eq!(p.domain(), (1.5, 1.5));
        assert_eq!(p.position(7.0), DVec3::ONE);
        let (a, b) = (DVec3::new(1.0, 2.0, 3.0), DVec3::new(-1.0, 0.0, 5.0));
        let l = fit_points(&[0.0, 2.0], &[a, b], &kind);
        assert_eq!(
            l.segments()[0].coeffs,
            [a, b - a, DVec3::ZERO, DVec3::ZERO],
            "{}",
            kind.name()
        );
    }
}

#[test]
fn holds_stay_exactly_still() {
    let (times, points) = with_holds();
    for kind in all_kinds() {
        let path = fit_points(&times, &points, &kind);
        for (i, seg) in path.segments().iter().enumerate() {
            if points[i] == points[i + 1] {
                assert_eq!(
                    &seg.coeffs[1..],
                    &[DVec3::ZERO; 3],
                    "{} segment {i}",
                    kind.name()
                );
                assert_eq!(seg.coeffs[0], points[i]);
            }
        }
    }
}

/// Keys on a helix `(cos 2πt, sin 2πt, t)` at `n` smoothly uneven times on
/// [0, 1] (`t = x + 0.15 sin 2πx` for even `x`), so chords and key intervals
/// vary along the path.
fn helix(n: usize) -> (Vec<f64>, Vec<DVec3>) {
    let times: Vec<f64> = (0..n)
        .map(|i| i as f64 / (n - 1) as f64)
        .map(|x| x + 0.15 * (std::f64::consts::TAU * x).sin())
        .collect();
    let points = times.iter().map(|&t| helix_at(t)).collect();
    (times, points)
}

fn helix_at(t: f64) -> DVec3 {
    let a = std::f64::consts::TAU * t;
    DVec3::new(a.cos(), a.sin(), t)
}

/// Max error against the helix over a dense sampling, in scene units: at
/// the same time (`shape == false`), or the distance to the nearest helix
/// point (`shape == true`, by Newton's method on `(P − H(τ))·H′(τ) = 0`
/// from `τ = t`), which ignores how the path is timed.
fn helix_error(kind: &SplineKind, n: usize, interior: bool, shape: bool) -> f64 {
    let (times, points) = helix(n);
    let path = fit_points(&times, &points, kind);
    let (lo, hi) = if interior { (0.25, 0.75) } else { (0.0, 1.0) };
    let tau = std::f64::consts::TAU;
    (0..=2000)
        .map(|k| lo + (hi - lo) * k as f64 / 2000.0)
        .map(|t| {
            let p = path.position(t);
            let mut s = t;
            if shape {
                for _ in 0..20 {
                    let a = tau * s;
                    let d1 = DVec3::new(-tau * a.sin(), tau * a.cos(), 1.0);
                    let d2 = DVec3::new(-tau * tau * a.cos(), -tau * tau * a.sin(), 0.0);
                    let r = p - helix_at(s);
                    let g = r.dot(d1);
                    let dg = r.dot(d2) - d1.dot(d1);
                    s -= g / dg;
                }
            }
            (p - helix_at(s)).length()
        })
        .fold(0.0, f64::max)
}

/// Convergence over a sweep of key densities: halving the spacing must cut
/// the error by about 2^order, the order each method's theory gives
/// (linear and the approximating B-spline 2, Catmull–Rom family 3 as they
/// reproduce quadratics, four-point and natural (inside, away from the
/// natural ends) 4).
#[test]
fn convergence_orders_over_a_sweep_of_key_counts() {
    // (family, order, interior only, shape distance instead of same-time)
    let cases: [(SplineKind, f64, bool, bool); 12] = [
        (SplineKind::Linear, 2.0, false, false),
        (SplineKind::BSpline, 2.0, true, false),
        (SplineKind::CatmullRom, 3.0, true, false),
        (SplineKind::Cardinal { tension: 0.0 }, 3.0, true, false),
        (SplineKind::Centripetal, 2.0, true, false),
        (SplineKind::Centripetal, 3.0, true, true),
        (SplineKind::Chordal, 3.0, true, true),
        (SplineKind::BlendedParabolas, 3.0, false, false),
        (SplineKind::Bezier, 3.0, true, false),
        (SplineKind::Bezier, 3.0, true, true),
        (SplineKind::FourPoint, 4.0, false, false),
        (SplineKind::Natural, 4.0, true, false),
    ];
    for (kind, order, interior, shape) in cases {
        let errs: Vec<f64> = [17, 33, 65, 129, 257]
            .iter()
            .map(|&n| helix_error(&kind, n, interior, shape))
            .collect();
        eprintln!(
            "{:>18} (shape {shape}): max error {:?}",
            kind.name(),
            errs.iter().map(|e| format!("{e:.2e}")).collect::<Vec<_>>()
        );
        for w in errs.windows(2) {
            let observed = (w[0] / w[1]).log2();
            assert!(
                observed > order - 0.35,
                "{}: errors {errs:?}, observed order {observed:.2}",
                kind.name()
            );
        }
    }
}

/// Closed forms of Kochanek–Bartels on evenly spaced keys: continuity −1
/// makes each segment the straight chord (in- and out-tangents are the
/// adjacent chords), tension 1 gives zero tangents, bias 1 takes the
/// incoming chord as the tangent.
#[test]
fn tcb_closed_forms_on_even_keys() {
    let (_, points) = uneven_keys();
    let n = points.len();
    let h = 0.5;
    let times: Vec<f64> = (0..n).map(|i| h * i as f64).collect();
    let tcb = |tension, continuity, bias| {
        fit_points(
            &times,
            &points,
            &SplineKind::Tcb(Tcb {
                tension,
                continuity,
                bias,
            }),
        )
    };
    let close = |a: DVec3, b: DVec3| (a - b).length() < 1e-12 * scale(&points);
    let corners = tcb(0.0, -1.0, 0.0);
    let linear = fit_points(&times, &points, &SplineKind::Linear);
    for k in 0..=140 {
        let t = 3.5 * k as f64 / 140.0;
        assert!(close(corners.position(t), linear.position(t)), "t {t}");
    }
    let tight = tcb(1.0, 0.0, 0.0);
    for (i, seg) in tight.segments().iter().enumerate() {
        assert!(
            close(seg.deriv(0.0), DVec3::ZERO) && close(seg.deriv(1.0), DVec3::ZERO),
            "segment {i}"
        );
    }
    let biased = tcb(0.0, 0.0, 1.0);
    for i in 1..n - 1 {
        let seg = &biased.segments()[i];
        assert!(close(seg.deriv(0.0), points[i] - points[i - 1]), "key {i}");
    }
}

/// Independent reference for centripetal and chordal: the Barry–Goldman
/// pyramid itself (three levels of knot-weighted linear interpolation over
/// knots spaced `|p_{i+1} − p_i|^α`, phantom keys mirrored at the ends),
/// evaluated directly and compared with the fitted Hermite (tangent) form.
#[test]
fn barry_goldman_pyramid_equals_tangent_form() {
    let (times, points) = uneven_keys();
    let n = points.len();
    let mut ext = vec![2.0 * points[0] - points[1]];
    ext.extend_from_slice(&points);
    ext.push(2.0 * points[n - 1] - points[n - 2]);
    let lerp = |a: DVec3, b: DVec3, ta: f64, tb: f64, t: f64| {
        (tb - t) / (tb - ta) * a + (t - ta) / (tb - ta) * b
    };
    for (kind, alpha) in [(SplineKind::Centripetal, 0.5), (SplineKind::Chordal, 1.0)] {
        let path = fit_points(&times, &points, &kind);
        for i in 0..n - 1 {
            let p = [ext[i], ext[i + 1], ext[i + 2], ext[i + 3]];
            let mut tau = [0.0; 4];
            for k in 1..4 {
                tau[k] = tau[k - 1] + (p[k] - p[k - 1]).length().powf(alpha);
            }
            for k in 0..=20 {
                let u = k as f64 / 20.0;
                let t = tau[1] + u * (tau[2] - tau[1]);
                let a1 = lerp(p[0], p[1], tau[0], tau[1], t);
                let a2 = lerp(p[1], p[2], tau[1], tau[2], t);
                let a3 = lerp(p[2], p[3], tau[2], tau[3], t);
                let b1 = lerp(a1, a2, tau[0], tau[2], t);
                let b2 = lerp(a2, a3, tau[1], tau[3], t);
                let c = lerp(b1, b2, tau[1], tau[2], t);
                let got = path.segments()[i].eval(u);
                assert!(
                    (got - c).length() < 1e-12 * scale(&points),
                    "{} segment {i} u {u}: {got} vs {c}",
                    kind.name()
                );
            }
        }
    }
}
