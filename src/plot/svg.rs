//! The charts of one channel, as inline SVG (four 595-unit-wide charts
//! in a 2 × 2 grid): series decimated to one
//! column of pixels each, axes with ticks and units, and the plot area
//! in `data-*` attributes so the page's script (and a test) can map a
//! pixel back to a value.

use crate::ease::Ease;
use crate::track::{Interpolation, Track};
use glam::DVec3;
use std::fmt::Write as _;

/// A chart's frame in SVG units: the whole box and the plot area in it.
struct Frame {
    width: f64,
    height: f64,
    left: f64,
    top: f64,
    w: f64,
    h: f64,
}

impl Frame {
    /// A chart `width` wide (the full row of the page: 1200; half: 595).
    fn new(width: f64) -> Frame {
        let height = 260.0;
        let (left, right, top, bottom) = (64.0, 16.0, 16.0, 44.0);
        Frame {
            width,
            height,
            left,
            top,
            w: width - left - right,
            h: height - top - bottom,
        }
    }
}

/// Value ranges of a chart's axes.
#[derive(Clone, Copy)]
struct Range {
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
}

impl Range {
    fn px(&self, f: &Frame, x: f64) -> f64 {
        f.left + (x - self.x0) / (self.x1 - self.x0) * f.w
    }

    fn py(&self, f: &Frame, y: f64) -> f64 {
        f.top + f.h - (y - self.y0) / (self.y1 - self.y0) * f.h
    }

    /// A range with room for rounding: never empty.
    fn sane(mut self) -> Range {
        if self.x1.partial_cmp(&self.x0) != Some(std::cmp::Ordering::Greater) {
            self.x1 = self.x0 + 1.0;
        }
        if self.y1.partial_cmp(&self.y0) != Some(std::cmp::Ordering::Greater) {
            self.y1 = self.y0 + 1.0;
        }
        self
    }
}

/// About `n` round tick values over `[a, b]` (steps of 1, 2 or 5 × 10ᵏ).
fn ticks(a: f64, b: f64, n: usize) -> Vec<f64> {
    let span = b - a;
    if span.is_nan() || span <= 0.0 || !span.is_finite() {
        return vec![a];
    }
    let raw = span / n as f64;
    let mag = 10f64.powf(raw.log10().floor());
    // the round step nearest the raw one (in ratio)
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .min_by(|x, y| (x / raw).ln().abs().total_cmp(&(y / raw).ln().abs()))
        .unwrap_or(mag);
    let first = (a / step).ceil();
    (0..20)
        .map(|i| (first + i as f64) * step)
        .take_while(|&t| t <= b + 1e-9 * span)
        .map(|t| if t.abs() < 1e-12 * span { 0.0 } else { t })
        .collect()
}

fn num(v: f64) -> String {
    let a = v.abs();
    if a != 0.0 && !(1e-3..1e5).contains(&a) {
        format!("{v:.1e}")
    } else {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        if s.is_empty() || s == "-" {
            "0".into()
        } else {
            s.to_string()
        }
    }
}

/// The opening of a chart: its box, axes, ticks and labels, and the
/// mapping in data attributes.
fn open(f: &Frame, r: &Range, names: (&str, &str), units: (&str, &str), class: &str) -> String {
    let mut s = String::new();
    let _ = write!(
        s,
        "<svg class=\"chart {class}\" viewBox=\"0 0 {} {}\" data-left=\"{}\" data-top=\"{}\" data-w=\"{}\" data-h=\"{}\" \
         data-x0=\"{:?}\" data-x1=\"{:?}\" data-y0=\"{:?}\" data-y1=\"{:?}\" data-xname=\"{}\" data-xunit=\"{}\" data-yunit=\"{}\" role=\"img\">",
        f.width, f.height, f.left, f.top, f.w, f.h, r.x0, r.x1, r.y0, r.y1, names.0, units.0, units.1
    );
    for t in ticks(r.x0, r.x1, 8) {
        let x = r.px(f, t);
        let _ = write!(
            s,
            "<line class=\"grid\" x1=\"{x:.1}\" y1=\"{:.1}\" x2=\"{x:.1}\" y2=\"{:.1}\"/><text x=\"{x:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{}</text>",
            f.top,
            f.top + f.h,
            f.top + f.h + 14.0,
            num(t)
        );
    }
    for t in ticks(r.y0, r.y1, 5) {
        let y = r.py(f, t);
        let _ = write!(
            s,
            "<line class=\"grid\" x1=\"{:.1}\" y1=\"{y:.1}\" x2=\"{:.1}\" y2=\"{y:.1}\"/><text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">{}</text>",
            f.left,
            f.left + f.w,
            f.left - 4.0,
            y + 4.0,
            num(t)
        );
    }
    let _ = write!(
        s,
        "<rect class=\"axis\" x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/>\
         <text class=\"label\" x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{} ({})</text>\
         <text class=\"label\" transform=\"translate(14 {:.1}) rotate(-90)\" text-anchor=\"middle\">{} ({})</text>",
        f.left,
        f.top,
        f.w,
        f.h,
        f.left + f.w / 2.0,
        f.height - 6.0,
        names.0,
        units.0,
        f.top + f.h / 2.0,
        names.1,
        units.1
    );
    s
}

/// `pts` without the points that lie within 0.1 px of the straight line
/// through their neighbours kept (a flat or straight run becomes its two
/// ends): what is drawn does not change.
fn simplify(pts: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = Vec::with_capacity(pts.len());
    for (i, &p) in pts.iter().enumerate() {
        if out.len() >= 2 && i + 1 < pts.len() {
            let a = out[out.len() - 1];
            let b = pts[i + 1];
            let (dx, dy) = (b.0 - a.0, b.1 - a.1);
            let len = dx.hypot(dy);
            let off = if len > 0.0 {
                ((p.0 - a.0) * dy - (p.1 - a.1) * dx).abs() / len
            } else {
                (p.0 - a.0).hypot(p.1 - a.1)
            };
            // within the segment, and on it
            let along = (p.0 - a.0) * dx + (p.1 - a.1) * dy;
            if off < 0.1 && along >= 0.0 && along <= len * len {
                continue;
            }
        }
        out.push(p);
    }
    out
}

/// A polyline of pixel points, simplified and rounded to 0.1 px.
fn polyline(class: &str, name: &str, pts: &[(f64, f64)]) -> String {
    if pts.is_empty() {
        return String::new();
    }
    let pts = simplify(pts);
    let mut s = format!("<polyline class=\"{class}\" data-name=\"{name}\" points=\"");
    for (i, (x, y)) in pts.iter().enumerate() {
        if i > 0 {
            s.push(' ');
        }
        let _ = write!(s, "{},{}", short(*x), short(*y));
    }
    s.push_str("\"/>");
    s
}

/// `v` rounded to 0.1, written without a trailing `.0`.
fn short(v: f64) -> String {
    let s = format!("{v:.1}");
    match s.strip_suffix(".0") {
        Some(i) => i.to_string(),
        None => s,
    }
}

/// A stretch of played speed: start and end (seconds), slowest and
/// fastest speed in it (scene units per second).
type Interval = (f64, f64, f64, f64);

/// Points of a chart in value units (x, y).
type Points = Vec<(f64, f64)>;

/// The speed of `track` over time, as intervals (start, end, slowest,
/// fastest) in seconds and scene units per second: LINEAR one speed per
/// key interval; CUBICSPLINE the Hermite's speed sampled 8 times per
/// interval (as sub-intervals); STEP none.
fn speed_intervals(track: &Track) -> Vec<Interval> {
    let mut out = Vec::new();
    if track.width != 3 || track.len() < 2 {
        return out;
    }
    let p = |i: usize| DVec3::from_slice(track.key_value(i));
    for i in 0..track.len() - 1 {
        let (t0, t1) = (track.times[i], track.times[i + 1]);
        let dt = t1 - t0;
        if dt <= 0.0 {
            continue;
        }
        match track.interpolation {
            Interpolation::Step => {}
            Interpolation::Linear => {
                let v = (p(i + 1) - p(i)).length() / dt;
                out.push((t0, t1, v, v));
            }
            Interpolation::CubicSpline => {
                let m0 = DVec3::from_slice(track.out_tangent(i).unwrap_or(&[0.0; 3])) * dt;
                let m1 = DVec3::from_slice(track.in_tangent(i + 1).unwrap_or(&[0.0; 3])) * dt;
                let seg = crate::curve::CubicSegment::hermite(p(i), m0, p(i + 1), m1);
                const PARTS: usize = 8;
                for k in 0..PARTS {
                    let (ua, ub) = (k as f64 / PARTS as f64, (k + 1) as f64 / PARTS as f64);
                    let (va, vb) = (seg.deriv(ua).length() / dt, seg.deriv(ub).length() / dt);
                    out.push((t0 + ua * dt, t0 + ub * dt, va.min(vb), va.max(vb)));
                }
            }
        }
    }
    out
}

/// The moving mean speed of `track`: played length over the time it
/// moves (scene units per second).
fn mean_speed(iv: &[Interval]) -> f64 {
    let (mut len, mut moving) = (0.0, 0.0);
    for &(a, b, lo, hi) in iv {
        let v = 0.5 * (lo + hi);
        if v > 0.0 {
            len += v * (b - a);
            moving += b - a;
        }
    }
    if moving > 0.0 {
        len / moving
    } else {
        0.0
    }
}

/// `intervals` decimated to one column of `k` pixels each: per column its slowest
/// and fastest value (the first of them the one nearer the column's first
/// value, so the line runs on), as pixel points.
fn columns((f, r, k): (&Frame, &Range, f64), iv: &[Interval], scale: f64) -> Vec<(f64, f64)> {
    let cols = (f.w / k).ceil() as usize + 1;
    // (first, min, max, last) per column
    let mut acc: Vec<Option<Interval>> = vec![None; cols];
    for &(a, b, lo, hi) in iv {
        let (lo, hi) = (lo * scale, hi * scale);
        let ca = (((r.px(f, a) - f.left) / k).floor().max(0.0) as usize).min(cols - 1);
        let cb = (((r.px(f, b) - f.left) / k).floor().max(0.0) as usize).min(cols - 1);
        for slot in &mut acc[ca..=cb] {
            *slot = Some(match *slot {
                None => (lo, lo.min(hi), lo.max(hi), hi),
                Some((first, mn, mx, _)) => (first, mn.min(lo), mx.max(hi), hi),
            });
        }
    }
    let mut out = Vec::new();
    for (c, v) in acc.iter().enumerate() {
        let Some((first, mn, mx, last)) = *v else {
            continue;
        };
        let x = f.left + (c as f64 + 0.5) * k;
        let _ = last;
        let ends = if (first - mn).abs() <= (mx - first).abs() {
            [mn, mx]
        } else {
            [mx, mn]
        };
        for y in ends {
            let p = (x, r.py(f, y));
            if out.last() != Some(&p) {
                out.push(p);
            }
        }
    }
    out
}

/// Speed over time, before and after on the same axes; `normalized`
/// divides each by its own moving mean speed.
pub(super) fn speed(
    before: Option<&Track>,
    after: Option<&Track>,
    normalized: bool,
    k: f64,
) -> String {
    let f = Frame::new(595.0);
    let series: Vec<(&str, &str, Vec<Interval>)> = [("before", before), ("after", after)]
        .into_iter()
        .filter_map(|(n, t)| t.map(|t| (n, n, speed_intervals(t))))
        .collect();
    let scale = |iv: &[Interval]| {
        if normalized {
            let m = mean_speed(iv);
            if m > 0.0 {
                1.0 / m
            } else {
                0.0
            }
        } else {
            1.0
        }
    };
    let (mut x0, mut x1, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, 0.0f64);
    for (_, _, iv) in &series {
        let s = scale(iv);
        for &(a, b, _, hi) in iv {
            x0 = x0.min(a);
            x1 = x1.max(b);
            if hi.is_finite() {
                y1 = y1.max(hi * s);
            }
        }
    }
    let r = Range {
        x0: if x0.is_finite() { x0 } else { 0.0 },
        x1: if x1.is_finite() { x1 } else { 1.0 },
        y0: 0.0,
        y1: if normalized {
            y1.max(1.2) * 1.05
        } else {
            y1 * 1.05
        },
    }
    .sane();
    let (yname, yunit, class) = if normalized {
        ("speed / moving mean", "1", "speed-normalized")
    } else {
        ("speed", "units/s", "speed")
    };
    let mut s = open(&f, &r, ("time", yname), ("s", yunit), class);
    s = s.replacen("<svg ", &format!("<svg data-column=\"{k}\" "), 1);
    for (class, name, iv) in &series {
        s.push_str(&polyline(class, name, &columns((&f, &r, k), iv, scale(iv))));
    }
    s.push_str("</svg>");
    s
}

/// The played distance of `track` at each key, over its total (0 to 1),
/// with the key times, and the intervals in which it stands still.
fn distances(track: &Track) -> (Points, Points) {
    let iv = speed_intervals(track);
    let total: f64 = iv
        .iter()
        .map(|&(a, b, lo, hi)| 0.5 * (lo + hi) * (b - a))
        .sum();
    let mut out = Vec::with_capacity(iv.len() + 1);
    let mut holds = Vec::new();
    let mut s = 0.0;
    if let Some(&(a, ..)) = iv.first() {
        out.push((a, 0.0));
    }
    for &(a, b, lo, hi) in &iv {
        s += 0.5 * (lo + hi) * (b - a);
        out.push((b, if total > 0.0 { s / total } else { 0.0 }));
        if hi == 0.0 {
            holds.push((a, b));
        }
    }
    (out, holds)
}

/// Pixel points of `(x, y)` values, one per `k` pixels it moves.
fn thin((f, r, k): (&Frame, &Range, f64), pts: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = Vec::new();
    for (i, &(x, y)) in pts.iter().enumerate() {
        let p = (r.px(f, x), r.py(f, y));
        let last = i + 1 == pts.len();
        if last
            || out
                .last()
                .is_none_or(|q| (p.0 - q.0).abs() >= k || (p.1 - q.1).abs() >= k)
        {
            out.push(p);
        }
    }
    out
}

/// Distance over time (over the length) before and after, against the
/// requested ease laid over the moving clock of the output.
pub(super) fn distance(
    (before, after): (Option<&Track>, Option<&Track>),
    ease: Option<&Ease>,
    k: f64,
) -> String {
    let f = Frame::new(595.0);
    let b = before.map(distances);
    let a = after.map(distances);
    let all: Vec<&(f64, f64)> = b.iter().chain(&a).flat_map(|(p, _)| p).collect();
    let x0 = all.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
    let x1 = all.iter().map(|p| p.0).fold(f64::NEG_INFINITY, f64::max);
    let r = Range {
        x0: if x0.is_finite() { x0 } else { 0.0 },
        x1: if x1.is_finite() { x1 } else { 1.0 },
        y0: 0.0,
        y1: 1.0,
    }
    .sane();
    let mut s = open(
        &f,
        &r,
        ("time", "distance / length"),
        ("s", "1"),
        "distance",
    );
    if let Some((pts, _)) = &b {
        s.push_str(&polyline("before", "before", &thin((&f, &r, k), pts)));
    }
    if let Some((pts, _)) = &a {
        s.push_str(&polyline("after", "after", &thin((&f, &r, k), pts)));
    }
    // the requested distance on the moving clock of the output (or the
    // input, when there is none), drawn last: dotted, it shows over an
    // output that follows it
    if let Some((pts, holds)) = a.as_ref().or(b.as_ref()) {
        let (t0, t1) = (
            pts.first().map_or(0.0, |p| p.0),
            pts.last().map_or(1.0, |p| p.0),
        );
        let held: f64 = holds.iter().map(|(a, b)| b - a).sum();
        let moving = (t1 - t0 - held).max(f64::MIN_POSITIVE);
        // every other pixel: the ease is smooth, or a straight run
        let n = (f.w / (2.0 * k)).ceil() as usize;
        let mut curve = Vec::with_capacity(n + 1);
        for k in 0..=n {
            let t = t0 + (t1 - t0) * k as f64 / n as f64;
            let still: f64 = holds.iter().map(|&(a, b)| (t.min(b) - a).max(0.0)).sum();
            let m = ((t - t0 - still) / moving).clamp(0.0, 1.0);
            let e = ease.map_or(m, |e| e.distance(m));
            curve.push((r.px(&f, t), r.py(&f, e)));
        }
        s.push_str(&polyline("ease", "ease", &curve));
    }
    s.push_str("</svg>");
    s
}

/// Points along the played path of `track` (CUBICSPLINE sampled 8 times
/// per interval), and its keys.
fn path_points(track: &Track) -> (Vec<DVec3>, Vec<DVec3>) {
    let keys: Vec<DVec3> = (0..track.len())
        .map(|i| DVec3::from_slice(track.key_value(i)))
        .collect();
    if track.interpolation != Interpolation::CubicSpline {
        return (keys.clone(), keys);
    }
    let mut out = Vec::new();
    for i in 0..track.len().saturating_sub(1) {
        let dt = track.times[i + 1] - track.times[i];
        let m0 = DVec3::from_slice(track.out_tangent(i).unwrap_or(&[0.0; 3])) * dt;
        let m1 = DVec3::from_slice(track.in_tangent(i + 1).unwrap_or(&[0.0; 3])) * dt;
        let seg = crate::curve::CubicSegment::hermite(keys[i], m0, keys[i + 1], m1);
        for k in 0..8 {
            out.push(seg.eval(k as f64 / 8.0));
        }
    }
    out.extend(keys.last());
    (out, keys)
}

/// The keys of `keys` where the direction of travel turns by over 20°
/// (a stand of equal keys counted once, at its first key, so a corner
/// held still is one too).
fn turns(keys: &[DVec3]) -> Vec<usize> {
    let cos20 = 20f64.to_radians().cos();
    let at: Vec<usize> = (0..keys.len())
        .filter(|&k| k == 0 || keys[k] != keys[k - 1])
        .collect();
    at.windows(3)
        .filter(|w| {
            let (d0, d1) = (keys[w[1]] - keys[w[0]], keys[w[2]] - keys[w[1]]);
            d0.normalize().dot(d1.normalize()) < cos20
        })
        .map(|w| w[1])
        .collect()
}

/// Most points of a path's polyline: a few per pixel of the plot's width
/// (515), enough for the shape, whatever the keys.
const PATH_POINTS: usize = 1200;

/// Side of the square cell (SVG units, about screen pixels) that holds at
/// most one marker of a kind: a marker is 8 wide.
const MARK_CELL: f64 = 6.0;

/// Most markers of a kind on one path (keys, holds and turns).
const MARKS: usize = 250;

/// A path plot: the frame, the plane of the paths' two widest axes at one
/// scale, and the budgets of points and markers.
struct PathPlot {
    f: Frame,
    r: Range,
    /// The axes drawn across and up (0 x, 1 y, 2 z).
    axes: (usize, usize),
    /// Most points of a polyline and most markers of a kind.
    points_cap: usize,
    marks_cap: usize,
}

impl PathPlot {
    /// The plot of `paths` (their points), plotted `k` times wider than
    /// the page's one column.
    fn new<'a>(paths: impl Iterator<Item = &'a Vec<DVec3>>, k: f64) -> PathPlot {
        let f = Frame::new(595.0);
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        for p in paths.flatten() {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        let ext = (hi - lo).max(DVec3::ZERO);
        let mut axes = [0usize, 1, 2];
        axes.sort_by(|&i, &j| ext[j].total_cmp(&ext[i]));
        let (ax, ay) = (axes[0].min(axes[1]), axes[0].max(axes[1]));
        // one scale for both axes, so the shape is true
        let span = ext[ax].max(ext[ay] * f.w / f.h).max(f64::MIN_POSITIVE);
        let (cx, cy) = (0.5 * (lo[ax] + hi[ax]), 0.5 * (lo[ay] + hi[ay]));
        let r = Range {
            x0: cx - 0.55 * span,
            x1: cx + 0.55 * span,
            y0: cy - 0.55 * span * f.h / f.w,
            y1: cy + 0.55 * span * f.h / f.w,
        }
        .sane();
        PathPlot {
            f,
            r,
            axes: (ax, ay),
            points_cap: (PATH_POINTS as f64 / k) as usize,
            marks_cap: (MARKS as f64 / k).max(1.0) as usize,
        }
    }

    /// `p` in pixels.
    fn px(&self, p: &DVec3) -> (f64, f64) {
        (
            self.r.px(&self.f, p[self.axes.0]),
            self.r.py(&self.f, p[self.axes.1]),
        )
    }

    /// A point every `gap` pixels along the path, the gap doubled until at
    /// most `points_cap` remain (a path that crosses itself many times).
    fn thin(&self, pts: &[DVec3]) -> Vec<(f64, f64)> {
        let mut gap = 0.7;
        loop {
            let mut out: Vec<(f64, f64)> = Vec::new();
            for (i, p) in pts.iter().enumerate() {
                let q = self.px(p);
                let last = i + 1 == pts.len();
                if last
                    || out
                        .last()
                        .is_none_or(|o| (q.0 - o.0).hypot(q.1 - o.1) >= gap)
                {
                    out.push(q);
                }
            }
            if out.len() <= self.points_cap {
                return out;
            }
            gap *= 2.0;
        }
    }

    /// At most one marker of a kind in a cell of MARK_CELL pixels, and at
    /// most `marks_cap` of them.
    fn markers(&self, pts: &[DVec3]) -> Vec<(f64, f64)> {
        let mut cells = std::collections::HashSet::new();
        let mut out = Vec::new();
        for p in pts {
            let q = self.px(p);
            let cell = ((q.0 / MARK_CELL) as i64, (q.1 / MARK_CELL) as i64);
            if cells.insert(cell) {
                out.push(q);
                if out.len() == self.marks_cap {
                    break;
                }
            }
        }
        out
    }
}

/// The cells of MARK_CELL pixels that holds and turns have taken: one
/// budget for both, so a hold or turn is drawn once, where it is keyed.
struct Cells {
    taken: std::collections::HashSet<(i64, i64)>,
    cap: usize,
}

impl Cells {
    /// True when `q`'s cell is free and the budget is not spent (taking it).
    fn take(&mut self, q: (f64, f64)) -> bool {
        self.taken.len() < self.cap
            && (self.taken).insert(((q.0 / MARK_CELL) as i64, (q.1 / MARK_CELL) as i64))
    }
}

/// Draws into `s` a square at each hold of the output `track` (a key
/// equal to the one before, later in time), in `cells`.
fn holds(s: &mut String, plot: &PathPlot, (keys, track): (&[DVec3], &Track), cells: &mut Cells) {
    for k in 1..keys.len() {
        if keys[k] == keys[k - 1] && track.times[k] > track.times[k - 1] {
            let (x, y) = plot.px(&keys[k]);
            if cells.take((x, y)) {
                let _ = write!(
                    s,
                    "<rect class=\"hold\" x=\"{:.1}\" y=\"{:.1}\" width=\"8\" height=\"8\"/>",
                    x - 4.0,
                    y - 4.0
                );
            }
        }
    }
}

/// Draws into `s` a triangle at each turn over 20° of `keys`, in `cells`.
fn turn_marks(s: &mut String, plot: &PathPlot, keys: &[DVec3], cells: &mut Cells) {
    for k in turns(keys) {
        let (x, y) = plot.px(&keys[k]);
        if cells.take((x, y)) {
            let _ = write!(
                s,
                "<path class=\"turn\" d=\"M{:.1} {:.1} L{:.1} {:.1} L{:.1} {:.1} Z\"/>",
                x,
                y - 5.0,
                x + 5.0,
                y + 4.0,
                x - 5.0,
                y + 4.0
            );
        }
    }
}

/// Draws into `s` a circle of `class` and radius `r` at each marker of
/// `keys`.
fn key_marks(s: &mut String, plot: &PathPlot, keys: &[DVec3], (class, r): (&str, &str)) {
    for (x, y) in plot.markers(keys) {
        let _ = write!(
            s,
            "<circle class=\"{class}\" cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"{r}\"/>"
        );
    }
}

/// The path in the plane of its two widest axes, before and after, with
/// input and output keys, holds, and the output's turns over 20°.
pub(super) fn path(before: Option<&Track>, after: Option<&Track>, k: f64) -> String {
    let b = before.filter(|t| t.width == 3).map(path_points);
    let a = after.filter(|t| t.width == 3).map(path_points);
    let plot = PathPlot::new(b.iter().chain(&a).map(|(pts, _)| pts), k);
    let names = ["x", "y", "z"];
    let (ax, ay) = plot.axes;
    let mut s = open(
        &plot.f,
        &plot.r,
        (names[ax], names[ay]),
        ("units", "units"),
        "path",
    );
    if let Some((pts, _)) = &b {
        s.push_str(&polyline("before", "before", &plot.thin(pts)));
    }
    if let Some((pts, _)) = &a {
        s.push_str(&polyline("after", "after", &plot.thin(pts)));
    }
    if let Some((_, keys)) = &b {
        key_marks(&mut s, &plot, keys, ("key-in", "4"));
    }
    let mut cells = Cells {
        taken: Default::default(),
        cap: plot.marks_cap,
    };
    if let (Some((_, keys)), Some(track)) = (&a, after) {
        key_marks(&mut s, &plot, keys, ("key-out", "1.6"));
        holds(&mut s, &plot, (keys, track), &mut cells);
    }
    // turns over 20°: the input's keyed corners, then the output's apexes
    for (_, keys) in b.iter().chain(&a) {
        turn_marks(&mut s, &plot, keys, &mut cells);
    }
    s.push_str("</svg>");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_and_cover_the_range() {
        let t = ticks(0.0, 1.0, 5);
        let want = [0.0, 0.2, 0.4, 0.6, 0.8, 1.0];
        assert!(
            t.len() == 6 && t.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-12),
            "{t:?}"
        );
        let t = ticks(0.37, 12.9, 6);
        assert_eq!(t.first(), Some(&2.0));
        assert!(t.windows(2).all(|w| (w[1] - w[0] - 2.0).abs() < 1e-12));
    }

    #[test]
    fn a_long_speed_series_is_one_column_a_pixel() {
        let n = 100_000;
        let track = Track {
            times: (0..n).map(|i| i as f64 * 0.01).collect(),
            width: 3,
            interpolation: Interpolation::Linear,
            values: (0..n)
                .flat_map(|i| [(i as f64 * 0.37).sin(), i as f64 * 0.01, 0.0])
                .collect(),
        };
        let svg = speed(Some(&track), None, false, 1.0);
        // at most 4 points per column of a 515-pixel plot
        let points = svg.matches(',').count();
        assert!(points <= 4 * 516, "{points}");
        assert!(svg.len() < 40_000, "{}", svg.len());
    }
}
