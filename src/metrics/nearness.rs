//! How far points lie from a played path: [`keys_off`] (the input keys
//! from the output) and [`path_dev`] (two paths from each other), exactly
//! per interval and searched through a linear bounding-volume hierarchy
//! over runs of consecutive intervals (`PathTree`).

use super::{piece_iter, pieces, played_length, Piece, CUBIC_SAMPLES_PER_INTERVAL};
use crate::curve::CubicSegment;
use crate::geometry::distance_to_segment;
use crate::numeric::golden::golden_min;
use crate::track::{Interpolation, Track};
use glam::DVec3;

/// The farthest distance of any of `points` from the path `track` plays, as
/// a fraction of its played length (`keys_off`); `None` where
/// [`speed_stats`](super::speed_stats) is `None` or the length is 0.
///
/// LINEAR: exact point–segment distances. CUBICSPLINE: the nearest of
/// `CUBIC_SAMPLES_PER_INTERVAL` samples per interval, refined by
/// golden-section search on the distance within the neighbouring samples.
///
/// The result is the maximum over the points of the minimum over all
/// intervals, found without measuring every interval (see
/// `Path::farthest`): a first sweep walks along the played keys with the
/// points and gives each point an upper bound of its distance; only the
/// points whose bound can still raise the maximum are then measured
/// exactly, through a bounding-volume hierarchy over the intervals
/// (`PathTree`).
pub fn keys_off(track: &Track, points: &[DVec3]) -> Option<f64> {
    let path = Path::new(track)?;
    if path.length <= 0.0 {
        return None;
    }
    Some(path.farthest(points) / path.length)
}

/// Spacing of the points [`path_dev`] samples along each path, as a
/// fraction of its length (dimensionless): the distance to the other path
/// changes by at most the distance moved along this one, so a maximum
/// between samples is missed by at most half of it, 5e-4 of the length,
/// a fortieth of the 2e-2 at which a moved path is warned about.
pub(crate) const PATH_DEV_SPACING: f64 = 1e-3;

/// How far the played path of `output` strays from that of `input`: the
/// larger of the two one-sided distances (the farthest point of either
/// path from the other, a sampled Hausdorff distance, points
/// `PATH_DEV_SPACING` of the length apart), as a fraction of the input's
/// played length. A STEP input counts as the polyline through its keys.
/// `None` unless both are width-3 tracks of positive length.
///
pub fn path_dev(input: &Track, output: &Track) -> Option<f64> {
    nearness(input, output, None).1
}

/// [`keys_off`] of `points` (when given) and [`path_dev`] of `input`
/// against `output`, the values those give, with the output's `Path`
/// built once for both and never two paths alive at once: the input's
/// samples are taken from its track, and the output's samples are kept
/// while the input's `Path` is built for the search back.
pub(crate) fn nearness(
    input: &Track,
    output: &Track,
    points: Option<&[DVec3]>,
) -> (Option<f64>, Option<f64>) {
    let Some(to) = Path::new(output) else {
        return (None, None);
    };
    let keys_off = points
        .filter(|_| to.length > 0.0)
        .map(|p| to.farthest(p) / to.length);
    let as_polyline;
    let input = if input.interpolation == Interpolation::Step {
        as_polyline = Track {
            interpolation: Interpolation::Linear,
            ..input.clone()
        };
        &as_polyline
    } else {
        input
    };
    let Some((in_samples, in_length)) = track_samples(input) else {
        return (keys_off, None);
    };
    if in_length <= 0.0 || to.length <= 0.0 {
        return (keys_off, None);
    }
    let away = to.farthest(&in_samples);
    drop(in_samples);
    let out_samples = to.samples();
    drop(to);
    let Some(from) = Path::new(input) else {
        return (keys_off, None);
    };
    let back = from.farthest(&out_samples);
    (keys_off, Some(away.max(back) / from.length))
}

/// The samples of [`Path::samples`] and the played length, from the
/// track's intervals one at a time (no `Path`); `None` where
/// [`Path::new`] is.
fn track_samples(track: &Track) -> Option<(Vec<DVec3>, f64)> {
    let length = played_length(track, piece_iter(track)?)?;
    let n = track.len() - 1;
    Some((samples(piece_iter(track)?, n, length), length))
}

/// Points along a path of `n` intervals `pieces` and played length
/// `length` ([`path_dev`] takes a STEP track as LINEAR, the shape its keys
/// outline): every key, and each interval cut into equal parameter steps
/// of at most [`PATH_DEV_SPACING`] of the length, up to
/// [`CUBIC_SAMPLES_PER_INTERVAL`] parts.
fn samples(pieces: impl Iterator<Item = (Piece, f64)>, n: usize, length: f64) -> Vec<DVec3> {
    let step = PATH_DEV_SPACING * length;
    let mut out = Vec::with_capacity(n + 1 + (1.0 / PATH_DEV_SPACING) as usize);
    let mut last = None;
    for (piece, _) in pieces {
        let len = piece.length_to(1.0);
        let parts = if step > 0.0 {
            ((len / step).ceil() as usize).clamp(1, CUBIC_SAMPLES_PER_INTERVAL)
        } else {
            1
        };
        out.extend((0..parts).map(|k| piece.eval(k as f64 / parts as f64)));
        last = Some(piece);
    }
    out.extend(last.map(|p| p.eval(1.0)));
    out
}

/// Keys ahead of the current one that [`Path::walk_nearest`] looks at
/// before it stops.
const WALK_AHEAD: usize = 4;

/// The played path of a width-3 LINEAR or CUBICSPLINE track, made ready
/// for nearest-interval queries: its intervals, their keys and boxes, and
/// the [`PathTree`] over those boxes.
struct Path {
    pieces: Vec<(Piece, f64)>,
    /// Key `k` starts interval `k`; the last key ends the last interval
    /// (each the interval's own end point, `eval(0)` or `eval(1)`,
    /// evaluated once here rather than at every step of a walk).
    keys: Vec<DVec3>,
    /// The box of each interval ([`piece_box`]).
    boxes: Vec<Aabb>,
    tree: PathTree,
    /// The played length ([`played_length`]).
    length: f64,
}

impl Path {
    /// `None` where [`pieces`] or [`played_length`] is.
    fn new(track: &Track) -> Option<Self> {
        let pieces = pieces(track)?;
        let length = played_length(track, pieces.iter().copied())?;
        let keys: Vec<DVec3> = pieces
            .iter()
            .map(|(p, _)| p.eval(0.0))
            .chain(pieces.last().map(|(p, _)| p.eval(1.0)))
            .collect();
        let boxes: Vec<Aabb> = pieces.iter().map(|(p, _)| piece_box(p)).collect();
        let tree = PathTree::new(&boxes);
        Some(Path {
            pieces,
            keys,
            boxes,
            tree,
            length,
        })
    }

    /// Points along the path ([`samples`]).
    fn samples(&self) -> Vec<DVec3> {
        samples(self.pieces.iter().copied(), self.pieces.len(), self.length)
    }

    /// The farthest distance of `points` from the path (scene units; 0
    /// without points): the maximum over the points of the minimum of
    /// [`piece_distance`] over the intervals.
    ///
    /// A first sweep walks along the keys with the points (consecutive
    /// points lie along the path; [`Path::walk_nearest`]) and gives each an
    /// upper bound of its distance; where a walk bound exceeds the step
    /// from the previous point the walk may have lost its way where the
    /// path folds back, and the tree gives the exact distance and the
    /// interval to walk on from. The point of the largest bound is then
    /// measured exactly, which gives a first maximum; only the points whose
    /// bound exceeds it are sorted, by decreasing bound, and measured until
    /// the next bound cannot raise the maximum. A measurement stops as soon
    /// as some interval is no farther than the maximum so far (that point
    /// cannot raise it), so every distance that does raise it is exact.
    fn farthest(&self, points: &[DVec3]) -> f64 {
        let mut bounds: Vec<f64> = Vec::with_capacity(points.len());
        let mut stack = Vec::new();
        let mut hint = 0;
        let mut prev: Option<DVec3> = None;
        for &q in points {
            let (mut d, mut at) = self.walk_nearest(q, hint);
            if let Some(pq) = prev {
                if d > (q - pq).length() {
                    let (exact, piece) = self.nearest(q, d, f64::NEG_INFINITY, &mut stack);
                    if let Some(piece) = piece {
                        (d, at) = (exact, piece);
                    }
                }
            }
            bounds.push(d);
            hint = at;
            prev = Some(q);
        }
        // the largest bound (NaN bounds are never measured: no distance
        // compares below them)
        let mut top: Option<(f64, usize)> = None;
        for (k, &b) in bounds.iter().enumerate() {
            if b > top.map_or(0.0, |(t, _)| t) {
                top = Some((b, k));
            }
        }
        let Some((bound, k)) = top else {
            return 0.0;
        };
        let mut worst = self.nearest(points[k], bound, 0.0, &mut stack).0;
        let mut rest: Vec<(f64, usize)> = bounds
            .iter()
            .enumerate()
            .filter(|&(j, &b)| b > worst && j != k)
            .map(|(j, &b)| (b, j))
            .collect();
        rest.sort_unstable_by(|a, b| b.0.total_cmp(&a.0));
        for (bound, k) in rest {
            if bound <= worst {
                break; // no later point can be farther than `worst`
            }
            worst = worst.max(self.nearest(points[k], bound, worst, &mut stack).0);
        }
        worst
    }

    /// An upper bound of the distance from `q` to the played path, and the
    /// key near which it was found: walking from key `hint` (one back, then
    /// forward while one of the next [`WALK_AHEAD`] keys is nearer) to the
    /// nearest key, a point of the path, then the exact distance to the two
    /// intervals that meet there, the one of the nearer box first, each
    /// where its box is nearer than the distance found so far.
    fn walk_nearest(&self, q: DVec3, hint: usize) -> (f64, usize) {
        let n = self.pieces.len();
        // keys are compared by squared distance (the same order, no square
        // root on the walk), and the nearest one's distance is then taken
        // as `length` would
        let squared = |k: usize| (self.keys[k] - q).length_squared();
        let mut h = hint.min(n);
        let mut nearest = squared(h);
        if h > 0 {
            let d = squared(h - 1);
            if d < nearest {
                (h, nearest) = (h - 1, d);
            }
        }
        loop {
            let mut next = None;
            for k in h + 1..(h + 1 + WALK_AHEAD).min(n + 1) {
                let d = squared(k);
                if d < next.map_or(nearest, |(_, d)| d) {
                    next = Some((k, d));
                }
            }
            match next {
                Some((k, d)) => (h, nearest) = (k, d),
                None => break,
            }
        }
        let mut best = nearest.sqrt();
        // the interval of the nearer box first: the other is then often no
        // nearer than the distance found, and left unmeasured
        let box_at = |j: usize| {
            if j < n {
                box_distance(&self.boxes[j], q)
            } else {
                f64::INFINITY
            }
        };
        let (before, after) = (h.wrapping_sub(1), h);
        let (db, da) = (box_at(before), box_at(after));
        let pair = if da < db {
            [(after, da), (before, db)]
        } else {
            [(before, db), (after, da)]
        };
        for (j, d) in pair {
            if d < best {
                best = best.min(piece_distance(&self.pieces[j].0, q));
            }
        }
        (best, h)
    }

    /// The exact distance from `q` to the nearest interval and its index,
    /// or `bound` and `None` if none is nearer than `bound`; the search
    /// stops early, with a distance no more than `floor`, once some
    /// interval is no farther than `floor` (`NEG_INFINITY`: never). The
    /// tree is searched depth first, nearer child first, skipping boxes no
    /// nearer than the best so far. `stack` is scratch space.
    fn nearest(
        &self,
        q: DVec3,
        bound: f64,
        floor: f64,
        stack: &mut Vec<(f64, u32)>,
    ) -> (f64, Option<usize>) {
        let tree = &self.tree;
        let mut best = bound;
        let mut found = None;
        stack.clear();
        stack.push((box_distance(&tree.nodes[1], q), 1));
        while let Some((d, i)) = stack.pop() {
            if d >= best {
                continue;
            }
            let i = i as usize;
            if i >= tree.leaves {
                let Some(&run) = tree.runs.get(i - tree.leaves) else {
                    continue; // an empty slot
                };
                let start = run as usize * LEAF_PIECES;
                let end = (start + LEAF_PIECES).min(self.pieces.len());
                for j in start..end {
                    if box_distance(&self.boxes[j], q) < best {
                        let d = piece_distance(&self.pieces[j].0, q);
                        if d < best {
                            (best, found) = (d, Some(j));
                            if best <= floor {
                                return (best, found);
                            }
                        }
                    }
                }
                continue;
            }
            let (a, b) = (2 * i, 2 * i + 1);
            let da = box_distance(&tree.nodes[a], q);
            let db = box_distance(&tree.nodes[b], q);
            // the nearer child is popped first
            if da <= db {
                stack.push((db, b as u32));
                stack.push((da, a as u32));
            } else {
                stack.push((da, a as u32));
                stack.push((db, b as u32));
            }
        }
        (best, found)
    }
}

/// The box of one interval: a chord by its end points, a Hermite piece by
/// the hull of its Bézier control points (which holds the curve).
fn piece_box(p: &Piece) -> Aabb {
    match *p {
        Piece::Line(a, b) => (a.min(b), a.max(b)),
        Piece::Hermite([p0, m0, p1, m1]) => {
            let (c1, c2) = (p0 + m0 / 3.0, p1 - m1 / 3.0);
            (p0.min(p1).min(c1).min(c2), p0.max(p1).max(c1).max(c2))
        }
    }
}

/// Distance from `q` to the box `b` (0 inside).
fn box_distance(b: &Aabb, q: DVec3) -> f64 {
    (b.0 - q).max(q - b.1).max(DVec3::ZERO).length()
}

/// An axis-aligned box (min corner, max corner).
type Aabb = (DVec3, DVec3);

/// The empty box: no point is within any distance of it.
const EMPTY: Aabb = (DVec3::INFINITY, DVec3::NEG_INFINITY);

/// Consecutive intervals per leaf of [`PathTree`].
const LEAF_PIECES: usize = 4;

/// Bits per axis of the Morton codes [`PathTree`] sorts its leaves by.
const MORTON_BITS: u32 = 10;

/// A bounding-volume hierarchy over the played intervals, a linear BVH
/// (Lauterbach et al., "Fast BVH Construction on GPUs", Eurographics
/// 2009): each leaf boxes a run of [`LEAF_PIECES`] consecutive intervals
/// (consecutive intervals lie next to each other, so a run's box is about
/// as small as the stretch of path it holds); the leaves are put in the
/// order of the Morton (Z-order) codes of their boxes' centres, quantized
/// to [`MORTON_BITS`] bits per axis over the whole path's box, and the
/// inner nodes form a complete binary tree over that order (padded with
/// empty leaves to a power of two), each the union of its two children's
/// boxes. The tree is stored implicitly as a heap: the root is node 1,
/// node `i` has children `2i` and `2i + 1`, and leaf slot `s` is node
/// `leaves + s`. Ordering the leaves in space rather than along the path
/// keeps the inner boxes small even where the path folds back through
/// the same region many times, so a nearest-interval query visits about
/// O(log n) nodes; building takes one sort of n / [`LEAF_PIECES`] integer
/// keys and O(n) box unions.
struct PathTree {
    /// Node boxes, index 0 unused.
    nodes: Vec<Aabb>,
    /// Leaf slots (a power of two), the index of the first leaf node.
    leaves: usize,
    /// The run of intervals in each leaf slot (run `r` holds intervals
    /// from `r · LEAF_PIECES`); slots past its end are empty.
    runs: Vec<u32>,
}

impl PathTree {
    fn new(boxes: &[Aabb]) -> Self {
        let run_boxes: Vec<Aabb> = boxes
            .chunks(LEAF_PIECES)
            .map(|run| run.iter().fold(EMPTY, union))
            .collect();
        let all = run_boxes.iter().fold(EMPTY, union);
        let top = ((1u32 << MORTON_BITS) - 1) as f64;
        let scale = top / (all.1 - all.0).max(DVec3::splat(f64::MIN_POSITIVE));
        // code above, run index below: sorted by code, ties in path order
        let mut keyed: Vec<u64> = run_boxes
            .iter()
            .enumerate()
            .map(|(r, b)| {
                // `as` saturates (and takes NaN to 0)
                let c = ((b.0 + b.1) * 0.5 - all.0) * scale;
                let code = spread(c.x as u32) | spread(c.y as u32) << 1 | spread(c.z as u32) << 2;
                code << 32 | r as u64
            })
            .collect();
        keyed.sort_unstable();
        let runs: Vec<u32> = keyed.iter().map(|&k| k as u32).collect();
        let leaves = runs.len().next_power_of_two();
        let mut nodes = vec![EMPTY; 2 * leaves];
        for (slot, &r) in runs.iter().enumerate() {
            nodes[leaves + slot] = run_boxes[r as usize];
        }
        // bottom-up, level by level, over the nodes that hold a leaf
        let (mut width, mut used) = (leaves, runs.len());
        while width > 1 {
            (width, used) = (width / 2, used.div_ceil(2));
            for i in width..width + used {
                nodes[i] = union(nodes[2 * i], &nodes[2 * i + 1]);
            }
        }
        PathTree {
            nodes,
            leaves,
            runs,
        }
    }
}

/// The low [`MORTON_BITS`] bits of `v` (larger values clamped), spread to
/// every third bit: one axis of a Morton code.
fn spread(v: u32) -> u64 {
    let mut x = u64::from(v.min((1 << MORTON_BITS) - 1));
    x = (x | x << 16) & 0x0300_00ff;
    x = (x | x << 8) & 0x0300_f00f;
    x = (x | x << 4) & 0x030c_30c3;
    x = (x | x << 2) & 0x0924_9249;
    x
}

/// The smallest box holding `a` and `b`.
fn union(a: Aabb, b: &Aabb) -> Aabb {
    (a.0.min(b.0), a.1.max(b.1))
}

pub(super) fn piece_distance(piece: &Piece, q: DVec3) -> f64 {
    match *piece {
        Piece::Line(a, b) => distance_to_segment(q, a, b),
        Piece::Hermite(_) => nearest_on_piece(piece, q),
    }
}

/// Distance from `q` to a Hermite piece: the squared distance
/// |P(u) − q|² is a polynomial of degree 6 in u, expanded once from the
/// power form of P − q; its nearest of [`CUBIC_SAMPLES_PER_INTERVAL`] + 1
/// samples is refined by golden-section search between the neighbouring
/// samples (all on that scalar polynomial), and the distance is then taken
/// from the points themselves, not from the expanded polynomial.
pub(super) fn nearest_on_piece(piece: &Piece, q: DVec3) -> f64 {
    let [p0, m0, p1, m1] = match *piece {
        Piece::Hermite(h) => h,
        Piece::Line(a, b) => [a, b - a, b, b - a],
    };
    // P(u) − q = a0 + a1 u + a2 u² + a3 u³ (the power form, less q)
    let [_, a1, a2, a3] = CubicSegment::hermite(p0, m0, p1, m1).coeffs;
    let a0 = p0 - q;
    let f = [
        a0.dot(a0),
        2.0 * a0.dot(a1),
        a1.dot(a1) + 2.0 * a0.dot(a2),
        2.0 * (a0.dot(a3) + a1.dot(a2)),
        a2.dot(a2) + 2.0 * a1.dot(a3),
        2.0 * a2.dot(a3),
        a3.dot(a3),
    ];
    let squared = |u: f64| f.iter().rev().fold(0.0, |acc, &c| acc * u + c);
    let m = CUBIC_SAMPLES_PER_INTERVAL;
    let (mut k_best, mut f_best) = (0, f64::INFINITY);
    for k in 0..=m {
        let v = squared(k as f64 / m as f64);
        if v < f_best {
            (k_best, f_best) = (k, v);
        }
    }
    let u = golden_min(
        squared,
        k_best.saturating_sub(1) as f64 / m as f64,
        (k_best + 1).min(m) as f64 / m as f64,
        60,
    );
    let dist = |u: f64| (piece.eval(u) - q).length();
    dist(k_best as f64 / m as f64).min(dist(u))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic stream in [−0.5, 0.5) (xorshift64).
    fn stream(seed: u64) -> impl FnMut() -> f64 {
        let mut x = seed | 1;
        move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        }
    }

    /// `n` keys of a random walk in a small box (it folds back on itself
    /// many times), with runs of repeated keys (holds) where `holds`;
    /// LINEAR or CUBICSPLINE with random tangents.
    fn walk_track(n: usize, cubic: bool, holds: bool, seed: u64) -> Track {
        let mut next = stream(seed);
        let mut p = [0.0f64; 3];
        let mut values = Vec::new();
        for i in 0..n {
            if !(holds && i % 7 < 3) {
                for c in &mut p {
                    *c = (*c + next()).clamp(-1.5, 1.5);
                }
            }
            if cubic {
                let m: Vec<f64> = (0..3).map(|_| 2.0 * next()).collect();
                values.extend(&m);
                values.extend(p);
                values.extend(&m);
            } else {
                values.extend(p);
            }
        }
        Track {
            times: (0..n).map(|i| i as f64 * 0.1).collect(),
            width: 3,
            interpolation: if cubic {
                Interpolation::CubicSpline
            } else {
                Interpolation::Linear
            },
            values,
        }
    }

    fn brute(path: &Path, q: DVec3) -> f64 {
        path.pieces
            .iter()
            .map(|(p, _)| piece_distance(p, q))
            .fold(f64::INFINITY, f64::min)
    }

    #[test]
    fn nearest_equals_measuring_every_interval() {
        // piece counts around the leaf size and powers of two (padding)
        for (n, cubic, holds) in [
            (2, false, false),
            (4, true, false),
            (5, false, true),
            (6, false, false),
            (18, true, true),
            (33, false, false),
            (130, false, true),
            (257, true, false),
            (700, false, false),
        ] {
            let path = Path::new(&walk_track(n, cubic, holds, n as u64)).unwrap();
            let mut next = stream(99);
            let mut stack = Vec::new();
            for _ in 0..200 {
                let q = DVec3::new(4.0 * next(), 4.0 * next(), 4.0 * next());
                let exact = brute(&path, q);
                let (d, at) = path.nearest(q, f64::INFINITY, f64::NEG_INFINITY, &mut stack);
                assert_eq!(d, exact, "{n} pieces, cubic {cubic}");
                assert_eq!(piece_distance(&path.pieces[at.unwrap()].0, q), exact);
                // a bound no nearer interval beats is returned as it is
                let (same, none) = path.nearest(q, exact, f64::NEG_INFINITY, &mut stack);
                assert_eq!((same, none), (exact, None));
                // stopping at a floor gives a distance no more than it, or
                // the exact one above it
                let (early, _) = path.nearest(q, f64::INFINITY, 1.5 * exact, &mut stack);
                assert!(early <= 1.5 * exact && early >= exact);
                let (late, _) = path.nearest(q, f64::INFINITY, 0.5 * exact, &mut stack);
                assert_eq!(late, exact);
            }
        }
    }

    #[test]
    fn farthest_equals_the_maximum_of_exact_distances() {
        for (n, cubic, holds) in [
            (3, false, false),
            (40, true, true),
            (300, false, true),
            (900, false, false),
            (150, true, false),
        ] {
            let track = walk_track(n, cubic, holds, 7 + n as u64);
            let path = Path::new(&track).unwrap();
            // points along a nearby path, along this one, and scattered
            let mut points = walk_track(n / 2 + 2, false, false, 3).points().unwrap();
            points.extend(path.samples());
            let mut next = stream(5);
            points.extend((0..50).map(|_| DVec3::new(5.0 * next(), 5.0 * next(), next())));
            for probe in [&points[..], &points[..1], &points[points.len() / 3..]] {
                let exact = probe.iter().map(|&q| brute(&path, q)).fold(0.0, f64::max);
                assert_eq!(path.farthest(probe), exact, "{n} pieces, cubic {cubic}");
            }
            assert_eq!(path.farthest(&[]), 0.0);
        }
    }

    #[test]
    fn path_dev_is_the_larger_one_sided_distance() {
        let (a, b) = (
            walk_track(200, false, true, 1),
            walk_track(90, true, false, 2),
        );
        let (pa, pb) = (Path::new(&a).unwrap(), Path::new(&b).unwrap());
        let one_sided = |from: &Path, to: &Path| {
            from.samples()
                .iter()
                .map(|&q| brute(to, q))
                .fold(0.0, f64::max)
        };
        let expected = one_sided(&pa, &pb).max(one_sided(&pb, &pa)) / pa.length;
        assert_eq!(path_dev(&a, &b), Some(expected));
        // a path from itself: rounding off 0 only
        assert!(path_dev(&a, &a).unwrap() < 1e-15);
    }
}
