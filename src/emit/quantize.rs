//! f32 rounding of a chain of key positions (LINEAR keys, and CUBICSPLINE
//! key values) that keeps the chords' lengths, not only the points.
//!
//! A player moves along the chords between f32 key values, so what it
//! plays is `|p_{k+1} − p_k| / Δτ_k`. Rounding every point to its nearest
//! f32 value on its own moves each end of a chord by up to half an f32
//! spacing `u` per coordinate, so a chord's length changes by up to about
//! `u·(|d_x| + |d_y| + |d_z|)` (d the chord's unit direction) and the
//! played speed by that over the chord: the floor `2·ulp(|p|)/chord` that
//! slow movers, short intervals and large coordinates hit first.
//!
//! The length is what matters, and a point may sit a hair to either side
//! of its exact place (the played path moves by a few f32 spacings, far
//! below any `keys_off` target). So each inner key of a stretch is chosen
//! in order, from the key before it (already chosen), as the f32 point
//! near its place whose chord is nearest a target length: the coordinate
//! whose f32 step moves the length most takes the two values around the
//! length, and the other two, in their own (often much finer) spacings,
//! make up what is left (see [`nearest_by_axes`]). The target is the
//! exact chord, bent by a share of the chain's offset from the line
//! between its ends (the start is exact, the end a fixed key rounded to
//! nearest): the offset is pulled back over the next [`RELAX_KEYS`] keys
//! instead of drifting out of reach or landing on the last chord, and the
//! last inner key is chosen for both of its chords (a greedy path that
//! spreads the rounding residue, as error diffusion does; Floyd &
//! Steinberg, "An adaptive algorithm for spatial greyscale", 1976).
//!
//! Where the chord has two or three large components the lengths within
//! reach are dense and the chord error falls well below nearest
//! rounding's (docs/tuning.md). Along
//! a coordinate axis only that coordinate counts: the chords' errors must
//! average out for the points to stay near their places, and they are no
//! better than nearest rounding's.
//!
//! A leaf module: it imports nothing from the other stages.

use crate::numeric::f32::{f32_next, f32_round3, f32_ulp};
use glam::DVec3;

/// Keys over which a chain's offset is pulled back toward its line.
const RELAX_KEYS: usize = 8;

/// The f32 positions of a chain of keys whose exact places are `exact`:
/// the first point is kept as it is (it is already an f32 point, the end
/// of the stretch before), the last is rounded to nearest (it is a fixed
/// key, whose rounded place other stretches use), and each inner point is
/// chosen near its place so that its chord from the point before is
/// nearest the exact chord (see the module docs).
pub(super) fn round_chain(exact: &[DVec3]) -> Vec<DVec3> {
    let n = exact.len();
    let mut out = Vec::with_capacity(n);
    let Some(&first) = exact.first() else {
        return out;
    };
    out.push(first);
    if n == 1 {
        return out;
    }
    let last = f32_round3(exact[n - 1]);
    let end_offset = last - exact[n - 1];
    for k in 1..n - 1 {
        let prev = out[k - 1];
        let offset = prev - exact[k - 1];
        // pull the chain's offset toward its line from the start (0) to
        // the end's, by an equal share over the keys left or over
        // RELAX_KEYS, whichever is fewer
        let goal = end_offset * (k as f64 / (n - 1) as f64);
        let share = (goal - offset) / (n - k).min(RELAX_KEYS) as f64;
        let want = exact[k] + offset + share - prev;
        // the last inner key also makes the chord into the fixed end
        let next = (k + 2 == n).then(|| (last, (exact[n - 1] - exact[k]).length_squared()));
        out.push(nearest_length(
            exact[k],
            (prev, want.length_squared()),
            next,
        ));
    }
    out.push(last);
    out
}

/// The f32 point near `x` for a key between the f32 points `from.0` and
/// `to.0` whose squared distances from them should be `from.1` and `to.1`
/// (squared scene units): the one whose larger relative miss is least, as
/// for the last inner key of a chain.
pub(super) fn round_between(x: DVec3, from: (DVec3, f64), to: (DVec3, f64)) -> DVec3 {
    nearest_length(x, from, Some(to))
}

/// An f32 point near `x` whose squared distance from `from.0` is nearest
/// `from.1` (squared scene units); with `to`, the one whose larger
/// relative miss of that and of its squared distance to `to.0` against
/// `to.1` is least, among that point and the 27 f32 points within one
/// spacing of the nearest one per coordinate.
fn nearest_length(x: DVec3, from: (DVec3, f64), to: Option<(DVec3, f64)>) -> DVec3 {
    let near = f32_round3(x);
    let p = nearest_by_axes(near, from);
    let Some(to) = to else {
        return p;
    };
    let rel =
        |p: DVec3, (q, target): (DVec3, f64)| ((p - q).length_squared() - target).abs() / target;
    let miss = |p: DVec3| rel(p, from).max(rel(p, to));
    let mut best = (miss(p), p);
    let step = |v: f64, n: i32| {
        let r = v as f32;
        f64::from(match n {
            -1 => f32_next(r, false),
            1 => f32_next(r, true),
            _ => r,
        })
    };
    for i in -1..=1 {
        for j in -1..=1 {
            for l in -1..=1 {
                let q = DVec3::new(step(near.x, i), step(near.y, j), step(near.z, l));
                let m = miss(q);
                if m < best.0 {
                    best = (m, q);
                }
            }
        }
    }
    best.1
}

/// Most f32 spacings of its largest coordinate a chain point may move
/// from its exact place along any axis.
const REACH: f64 = 1.5;

/// A squared chord length within this fraction of its target is taken
/// as it is (dimensionless: the length within half of it, 5e-8, far
/// below the f32 floor this module lowers).
const GOOD_REL: f64 = 1e-7;

/// The f32 point near `near` (an f32 point) whose squared distance from
/// `from.0` is nearest `from.1`, to first order (the squared distance
/// moves by `2(p − from)·δ` for a shift `δ` of a few f32 spacings; the
/// second-order term, `|δ|²`, is far below the spacing of the lengths
/// reachable). The coordinate whose f32 step moves the distance most
/// takes the two f32 values around the shift that would close the miss
/// alone (at most [`REACH`] spacings of the largest coordinate away); for
/// each, the next coordinate takes the two around the shift that would
/// close the rest, and the finest coordinate likewise for what is left
/// (eight candidates, the first within [`GOOD_REL`] taken): where one
/// coordinate dominates the chord's direction, the fine coordinates (in
/// their own, possibly much finer, spacings) make up the length the
/// coarse one cannot.
fn nearest_by_axes(near: DVec3, (from, target): (DVec3, f64)) -> DVec3 {
    let miss0 = (near - from).length_squared() - target;
    if miss0.abs() <= GOOD_REL * target {
        return near;
    }
    let grad = 2.0 * (near - from);
    let spacing = DVec3::new(f32_ulp(near.x), f32_ulp(near.y), f32_ulp(near.z));
    let pull = (grad * spacing).abs();
    let a = if pull.x >= pull.y && pull.x >= pull.z {
        0
    } else if pull.y >= pull.z {
        1
    } else {
        2
    };
    let (b, c) = match a {
        0 if pull.y >= pull.z => (1, 2),
        0 => (2, 1),
        1 if pull.x >= pull.z => (0, 2),
        1 => (2, 0),
        _ if pull.x >= pull.y => (0, 1),
        _ => (1, 0),
    };
    let reach = REACH * spacing.max_element();
    let inv = |g: f64| if g != 0.0 { 1.0 / g } else { 0.0 };
    let inv_grad = DVec3::new(inv(grad.x), inv(grad.y), inv(grad.z));
    // (the two f32 values of axis `i` around the shift that closes `miss`,
    // at most `reach` away, as shifts from `near`)
    let around = |i: usize, miss: f64| -> [f64; 2] {
        let want = near[i] + (-miss * inv_grad[i]).clamp(-reach, reach);
        let r = want as f32;
        let other = if f64::from(r) < want {
            f32_next(r, true)
        } else {
            f32_next(r, false)
        };
        [f64::from(r) - near[i], f64::from(other) - near[i]]
    };
    let good = GOOD_REL * target;
    let mut best = (miss0.abs(), DVec3::ZERO);
    for da in around(a, miss0) {
        let m_a = miss0 + grad[a] * da;
        for db in around(b, m_a) {
            let m_b = m_a + grad[b] * db;
            for dc in around(c, m_b) {
                let m_c = (m_b + grad[c] * dc).abs();
                if m_c < best.0 {
                    let mut d = DVec3::ZERO;
                    (d[a], d[b], d[c]) = (da, db, dc);
                    best = (m_c, d);
                    if m_c <= good {
                        return near + d;
                    }
                }
            }
        }
    }
    near + best.1
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Speed error of each chord of `pts` against the exact chords.
    fn chord_errors(pts: &[DVec3], exact: &[DVec3]) -> Vec<f64> {
        pts.windows(2)
            .zip(exact.windows(2))
            .map(|(p, e)| (p[1] - p[0]).length() / (e[1] - e[0]).length() - 1.0)
            .collect()
    }

    /// A slow arc of radius 35 far from the origin, in the plane of `e1`
    /// and `e2`: chords of 3.5e-3 at coordinates near 500, where an f32
    /// spacing is 6.1e-5.
    fn far_arc(n: usize, e1: DVec3, e2: DVec3) -> Vec<DVec3> {
        let centre = DVec3::new(500.0, 480.0, 310.0);
        (0..n)
            .map(|k| {
                let a = k as f64 * 1e-4;
                centre + 35.0 * (a.cos() * e1 + a.sin() * e2)
            })
            .collect()
    }

    /// Worst chord error of nearest rounding and of `round_chain` on `exact`.
    fn worst_errors(mut exact: Vec<DVec3>) -> (f64, f64) {
        exact[0] = f32_round3(exact[0]);
        let nearest: Vec<DVec3> = exact.iter().map(|&p| f32_round3(p)).collect();
        let chain = round_chain(&exact);
        let worst = |e: Vec<f64>| e.into_iter().map(f64::abs).fold(0.0, f64::max);
        (
            worst(chord_errors(&nearest, &exact)),
            worst(chord_errors(&chain, &exact)),
        )
    }

    /// An f32 spacing at 512 to 1024 over the chord, 3.5e-3: 1.7e-2.
    const SPACING_OVER_CHORD: f64 = 6.103515625e-5 / 3.5e-3;

    #[test]
    fn chain_rounding_keeps_chords_far_better_than_nearest_rounding() {
        // a direction with all three components large
        let e1 = DVec3::new(0.6, -0.48, 0.64).normalize();
        let e2 = e1.cross(DVec3::new(0.3, 0.9, -0.2)).normalize();
        let (w_near, w_chain) = worst_errors(far_arc(400, e1, e2));
        assert!(
            w_near > 0.5 * SPACING_OVER_CHORD,
            "nearest rounding should be coarse here: {w_near:e}"
        );
        assert!(
            w_chain < w_near / 4.0,
            "chain {w_chain:e} vs nearest {w_near:e}"
        );
    }

    #[test]
    fn along_an_axis_the_chords_are_no_worse_than_nearest_rounding() {
        // the chords run along y (near 480, spacing 3.05e-5), with x and z
        // hardly moving: only the y spacing counts, and the chords' errors
        // must average out for the points to stay near their places
        let (w_near, w_chain) = worst_errors(far_arc(400, DVec3::X, DVec3::Y));
        assert!(w_near > 0.3 * SPACING_OVER_CHORD, "{w_near:e}");
        assert!(
            w_chain <= w_near * (1.0 + 1e-6),
            "chain {w_chain:e} vs nearest {w_near:e}"
        );
    }

    #[test]
    fn chain_points_are_f32_near_their_places_with_fixed_ends() {
        let e1 = DVec3::new(0.6, -0.48, 0.64).normalize();
        let mut exact = far_arc(50, e1, DVec3::Z.cross(e1).normalize());
        exact[0] = f32_round3(exact[0]);
        let chain = round_chain(&exact);
        assert_eq!(chain.len(), exact.len());
        assert_eq!(chain[0], exact[0]);
        assert_eq!(chain[49], f32_round3(exact[49]));
        for (p, e) in chain.iter().zip(&exact) {
            assert_eq!(f32_round3(*p), *p);
            // within REACH spacings of the nearest f32 point, and the
            // f32 value on the far side of the shift: REACH + 1.5
            assert!((*p - *e).abs().max_element() <= (REACH + 1.5) * 6.2e-5);
        }
    }

    #[test]
    fn f32_next_steps_to_the_adjacent_f32() {
        for x in [
            0.0f32,
            -0.0,
            1.0,
            -1.0,
            3.5e-3,
            -250.75,
            1e30,
            f32::MIN_POSITIVE,
        ] {
            let (up, down) = (f32_next(x, true), f32_next(x, false));
            assert!(up > x && down < x, "{x}");
            assert_eq!(f32_next(up, false), if x == 0.0 { 0.0 } else { x });
            assert_eq!(f32_next(down, true), if x == 0.0 { 0.0 } else { x });
            // nothing lies between: the midpoint rounds to one of the two
            let mid = (f64::from(x) + f64::from(up)) / 2.0;
            assert!(mid as f32 == x || mid as f32 == up);
        }
        assert!(f32_next(f32::NAN, true).is_nan());
        assert_eq!(f32_next(f32::INFINITY, true), f32::INFINITY);
        assert_eq!(f32_next(f32::MAX, true), f32::INFINITY);
    }

    #[test]
    fn short_chains_are_kept() {
        assert!(round_chain(&[]).is_empty());
        let one = [DVec3::new(1.0, 2.0, 3.0)];
        assert_eq!(round_chain(&one), one.to_vec());
        let two = [DVec3::new(1.0, 2.0, 3.0), DVec3::new(1.1, 2.1, 3.1)];
        assert_eq!(round_chain(&two), vec![two[0], f32_round3(two[1])]);
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(256))]

        /// Any chain, anywhere, at any scale: its ends kept, and every
        /// point an f32 within reach of its place.
        #[test]
        fn chains_stay_near_their_places(
            origin in proptest::array::uniform3(-2000.0f64..2000.0),
            scale in 1e-4f64..10.0,
            steps in proptest::collection::vec(proptest::array::uniform3(-1.0f64..1.0), 1..60),
        ) {
            let mut exact = vec![f32_round3(DVec3::from(origin))];
            for s in &steps {
                let last = exact[exact.len() - 1];
                exact.push(last + DVec3::from(*s) * scale);
            }
            let chain = round_chain(&exact);
            proptest::prop_assert_eq!(chain.len(), exact.len());
            proptest::prop_assert_eq!(chain[0], exact[0]);
            proptest::prop_assert_eq!(chain[chain.len() - 1], f32_round3(exact[exact.len() - 1]));
            for (p, e) in chain.iter().zip(&exact) {
                proptest::prop_assert_eq!(f32_round3(*p), *p);
                let spacing = f32_ulp(e.abs().max_element() * (1.0 + 1e-6));
                proptest::prop_assert!(
                    (*p - *e).abs().max_element() <= (REACH + 1.5) * spacing,
                    "{:?} from {:?}", p, e
                );
            }
        }
    }
}
