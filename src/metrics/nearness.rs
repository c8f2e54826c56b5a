//! How far points lie from a played path: [`keys_off`] (the input keys
//! from the output) and [`path_dev`] (two paths from each other), exactly
//! per interval and searched through a bounding-volume hierarchy.

use super::{pieces, played_length, Piece, CUBIC_SAMPLES_PER_INTERVAL};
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
/// intervals, found without measuring every interval: a first sweep walks
/// along the played keys with the points (consecutive keys lie along the
/// path) and gives each point the distance to the two intervals at the
/// played key nearest to it, an upper bound of its true distance. Then the points
/// are taken in decreasing order of that bound and measured against every
/// interval (skipping intervals whose bounding box is no nearer than the
/// bound) until the bound of the next point cannot raise the maximum
/// found. Where many points need that, a bounding-volume hierarchy over
/// the intervals (`BoxTree`) answers them in about O(log n) boxes each.
pub fn keys_off(track: &Track, points: &[DVec3]) -> Option<f64> {
    let (worst, length) = farthest(track, points)?;
    Some(worst / length)
}

/// The farthest distance of `points` from the played path of `track`
/// (scene units; the search of [`keys_off`]) and the played length; `None`
/// where [`keys_off`] is.
fn farthest(track: &Track, points: &[DVec3]) -> Option<(f64, f64)> {
    let pieces = pieces(track)?;
    let length = played_length(track, pieces.iter().copied())?;
    if length <= 0.0 {
        return None;
    }
    let boxes: Vec<Aabb> = pieces.iter().map(|(p, _)| piece_box(p)).collect();
    let mut bounds: Vec<(f64, usize)> = Vec::with_capacity(points.len());
    let mut tree: Option<BoxTree> = None;
    let mut stack = Vec::new();
    let mut hint = 0;
    let mut prev: Option<DVec3> = None;
    for (k, &q) in points.iter().enumerate() {
        let (mut d, mut at) = walk_nearest(&pieces, &boxes, q, hint);
        // consecutive points lie along the path, so the nearest interval
        // is usually a step or two on and within the step between them: a
        // walk bound beyond that step may have lost its way where the path
        // folds back, and the tree finds the nearest interval (and so where
        // to walk on from)
        if let Some(pq) = prev {
            if d > (q - pq).length() {
                let tree = tree.get_or_insert_with(|| BoxTree::new(&boxes));
                let (exact, piece) = tree.nearest_piece(&pieces, q, d, &mut stack);
                if let Some(piece) = piece {
                    (d, at) = (exact, piece);
                }
            }
        }
        bounds.push((d, k));
        hint = at;
        prev = Some(q);
    }
    bounds.sort_unstable_by(|a, b| b.0.total_cmp(&a.0));
    let mut worst: f64 = 0.0;
    for (checked, &(bound, k)) in bounds.iter().enumerate() {
        if bound <= worst {
            break; // no later point can be farther than `worst`
        }
        let q = points[k];
        let d = if checked < EXHAUSTIVE_CHECKS {
            let mut best = bound;
            for (piece, b) in pieces.iter().zip(&boxes) {
                if box_distance(b, q) < best {
                    best = best.min(piece_distance(&piece.0, q));
                }
            }
            best
        } else {
            let tree = tree.get_or_insert_with(|| BoxTree::new(&boxes));
            tree.nearest(&pieces, q, bound, &mut stack)
        };
        worst = worst.max(d);
    }
    Some((worst, length))
}

/// Spacing of the points [`path_dev`] samples along each path, as a
/// fraction of its length (dimensionless): the distance to the other path
/// changes by at most the distance moved along this one, so a maximum
/// between samples is missed by at most half of it, 5e-4 of the length,
/// a fortieth of the 2e-2 at which a moved path is warned about.
pub(crate) const PATH_DEV_SPACING: f64 = 1e-3;

/// Points along the played path of `track` (width 3, LINEAR or
/// CUBICSPLINE; STEP as LINEAR, the shape its keys outline): every key,
/// and each interval cut into equal parameter steps of at most
/// [`PATH_DEV_SPACING`] of the length, up to
/// [`CUBIC_SAMPLES_PER_INTERVAL`] parts.
fn path_samples(track: &Track) -> Option<(Vec<DVec3>, f64)> {
    let pieces = pieces(track)?;
    let length = played_length(track, pieces.iter().copied())?;
    let step = PATH_DEV_SPACING * length;
    let mut out = Vec::with_capacity(pieces.len() + 1 + (1.0 / PATH_DEV_SPACING) as usize);
    for (piece, _) in &pieces {
        let len = piece.length_to(1.0);
        let parts = if step > 0.0 {
            ((len / step).ceil() as usize).clamp(1, CUBIC_SAMPLES_PER_INTERVAL)
        } else {
            1
        };
        out.extend((0..parts).map(|k| piece.eval(k as f64 / parts as f64)));
    }
    out.extend(pieces.last().map(|(p, _)| p.eval(1.0)));
    Some((out, length))
}

/// How far the played path of `output` strays from that of `input`: the
/// larger of the two one-sided distances (the farthest point of either
/// path from the other, a sampled Hausdorff distance, points
/// `PATH_DEV_SPACING` of the length apart), as a fraction of the input's
/// played length. A STEP input counts as the polyline through its keys.
/// `None` unless both are width-3 tracks of positive length.
pub fn path_dev(input: &Track, output: &Track) -> Option<f64> {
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
    let (in_points, length) = path_samples(input)?;
    let (out_points, _) = path_samples(output)?;
    if length <= 0.0 {
        return None;
    }
    let (away, _) = farthest(output, &in_points)?;
    let (back, _) = farthest(input, &out_points)?;
    Some(away.max(back) / length)
}

/// Points [`keys_off`] measures against every interval before it builds a
/// [`BoxTree`] for the rest.
const EXHAUSTIVE_CHECKS: usize = 8;

/// Keys ahead of the current one that [`walk_nearest`] looks at before
/// it stops.
const WALK_AHEAD: usize = 4;

/// An upper bound of the distance from `q` to the played path, and the
/// key near which it was found: walking from key `hint` (one back, then
/// forward while one of the next [`WALK_AHEAD`] keys is nearer) to the
/// nearest key, a point of the path, then the exact distance to the two
/// intervals that meet there (where their boxes are nearer than the key).
fn walk_nearest(pieces: &[(Piece, f64)], boxes: &[Aabb], q: DVec3, hint: usize) -> (f64, usize) {
    let n = pieces.len();
    // key k starts interval k; key n ends interval n − 1
    let key = |k: usize| {
        if k < n {
            pieces[k].0.eval(0.0)
        } else {
            pieces[n - 1].0.eval(1.0)
        }
    };
    let dist = |k: usize| (key(k) - q).length();
    let mut h = hint.min(n);
    let mut best = dist(h);
    if h > 0 {
        let d = dist(h - 1);
        if d < best {
            (h, best) = (h - 1, d);
        }
    }
    loop {
        let mut next = None;
        for k in h + 1..(h + 1 + WALK_AHEAD).min(n + 1) {
            let d = dist(k);
            if d < next.map_or(best, |(_, d)| d) {
                next = Some((k, d));
            }
        }
        match next {
            Some((k, d)) => (h, best) = (k, d),
            None => break,
        }
    }
    for j in [h.wrapping_sub(1), h] {
        if j < n && box_distance(&boxes[j], q) < best {
            best = best.min(piece_distance(&pieces[j].0, q));
        }
    }
    (best, h)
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

/// Pieces per leaf of [`BoxTree`].
const LEAF_PIECES: usize = 4;

/// One node of [`BoxTree`]: its box, and either the leaf's range in
/// `order` (`count > 0`) or, for an inner node, the index of its second
/// child (the first child follows the node itself).
#[derive(Debug, Clone, Copy)]
struct Node {
    bounds: Aabb,
    start: u32,
    count: u32,
    second: u32,
}

/// A bounding-volume hierarchy over the played intervals: each interval is
/// boxed (a chord by its end points, a Hermite piece by the hull of its
/// Bézier control points), and the boxes are split recursively at the
/// median of their centres along the widest axis (a top-down BVH; Ericson,
/// "Real-Time Collision Detection", §6.2). Splitting in space rather than
/// along the path keeps every level's boxes small even where the path
/// folds back through the same region many times, so a nearest-interval
/// query visits O(log n) nodes.
struct BoxTree {
    nodes: Vec<Node>,
    /// Piece indices, grouped by leaf.
    order: Vec<u32>,
}

impl BoxTree {
    fn new(boxes: &[Aabb]) -> Self {
        let mut order: Vec<u32> = (0..boxes.len() as u32).collect();
        let mut nodes = Vec::with_capacity(2 * boxes.len() / LEAF_PIECES + 1);
        Self::build(boxes, &mut order, 0, &mut nodes);
        BoxTree { nodes, order }
    }

    /// Appends the subtree over `items` (which start at `offset` in the
    /// whole order) to `nodes`, depth first.
    fn build(boxes: &[Aabb], items: &mut [u32], offset: usize, nodes: &mut Vec<Node>) {
        let at = nodes.len();
        nodes.push(Node {
            bounds: (DVec3::INFINITY, DVec3::NEG_INFINITY),
            start: offset as u32,
            count: items.len() as u32,
            second: 0,
        });
        if items.len() <= LEAF_PIECES {
            nodes[at].bounds = items.iter().fold(nodes[at].bounds, |(lo, hi), &i| {
                (lo.min(boxes[i as usize].0), hi.max(boxes[i as usize].1))
            });
            return;
        }
        let centre = |i: u32| boxes[i as usize].0 + boxes[i as usize].1;
        let (lo, hi) = items
            .iter()
            .fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(lo, hi), &i| {
                (lo.min(centre(i)), hi.max(centre(i)))
            });
        let extent = hi - lo;
        let axis = if extent.x >= extent.y && extent.x >= extent.z {
            0
        } else if extent.y >= extent.z {
            1
        } else {
            2
        };
        let mid = items.len() / 2;
        items.select_nth_unstable_by(mid, |&a, &b| centre(a)[axis].total_cmp(&centre(b)[axis]));
        let (left, right) = items.split_at_mut(mid);
        nodes[at].count = 0;
        Self::build(boxes, left, offset, nodes);
        nodes[at].second = nodes.len() as u32;
        Self::build(boxes, right, offset + mid, nodes);
        // an inner node's box is its children's, built bottom-up
        let (l, r) = (
            nodes[at + 1].bounds,
            nodes[nodes[at].second as usize].bounds,
        );
        nodes[at].bounds = (l.0.min(r.0), l.1.max(r.1));
    }

    /// The exact distance from `q` to the nearest piece, or `bound` if no
    /// piece is nearer: the tree is searched depth first, nearer child
    /// first, skipping boxes no nearer than the best so far. `stack` is
    /// scratch space.
    fn nearest(
        &self,
        pieces: &[(Piece, f64)],
        q: DVec3,
        bound: f64,
        stack: &mut Vec<(f64, u32)>,
    ) -> f64 {
        self.nearest_piece(pieces, q, bound, stack).0
    }

    /// [`BoxTree::nearest`], with the index of the nearest piece (`None`
    /// when none is nearer than `bound`).
    fn nearest_piece(
        &self,
        pieces: &[(Piece, f64)],
        q: DVec3,
        bound: f64,
        stack: &mut Vec<(f64, u32)>,
    ) -> (f64, Option<usize>) {
        let mut best = bound;
        let mut found = None;
        stack.clear();
        stack.push((box_distance(&self.nodes[0].bounds, q), 0));
        while let Some((d, n)) = stack.pop() {
            if d >= best {
                continue;
            }
            let node = &self.nodes[n as usize];
            if node.count > 0 {
                let (a, b) = (node.start as usize, (node.start + node.count) as usize);
                for &i in &self.order[a..b] {
                    let d = piece_distance(&pieces[i as usize].0, q);
                    if d < best {
                        (best, found) = (d, Some(i as usize));
                    }
                }
                continue;
            }
            let (first, second) = (n + 1, node.second);
            let df = box_distance(&self.nodes[first as usize].bounds, q);
            let ds = box_distance(&self.nodes[second as usize].bounds, q);
            // the nearer child is popped first
            if df <= ds {
                stack.push((ds, second));
                stack.push((df, first));
            } else {
                stack.push((df, first));
                stack.push((ds, second));
            }
        }
        (best, found)
    }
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
