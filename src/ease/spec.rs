//! Parsing of `--ease SPEC` text and of `@FILE.json` files into a [`Form`].
//!
//! Grammar (names are case-insensitive, blanks around numbers are ignored):
//!
//! ```text
//! constant | smoothstep | ease | ease-in | ease-out | ease-in-out
//! | (ease-in|ease-out|ease-in-out)-(quad|cubic|quart|quint|sine|expo|circ|back|elastic|bounce)
//! | sine-ramps:K1,K2          0 ≤ K1 ≤ K2 ≤ 1
//! | parabolic:T1,T2           0 ≤ T1 ≤ T2 ≤ 1
//! | cubic-bezier(X1,Y1,X2,Y2) X1, X2 in [0, 1]
//! | keys:T=S[/V],...          T strictly increasing in [0, 1], S in [0, 1]
//! | velocity:T=V,...          T strictly increasing in [0, 1]
//! | smooth-keys
//! | @FILE.json
//! ```

use super::error::EaseError;
use super::penner::{Direction, Family, DIRECTIONS, FAMILIES};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// The CSS Easing Functions keywords and their control points.
pub(crate) const CSS_KEYWORDS: [(&str, [f64; 4]); 4] = [
    ("ease", [0.25, 0.1, 0.25, 1.0]),
    ("ease-in", [0.42, 0.0, 1.0, 1.0]),
    ("ease-out", [0.0, 0.0, 0.58, 1.0]),
    ("ease-in-out", [0.42, 0.0, 0.58, 1.0]),
];

/// One distance-time key: time, distance and optionally speed.
pub(crate) type Key = (f64, f64, Option<f64>);

/// A parsed, range-checked spec (not yet checked for backing up).
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Form {
    Constant,
    Smoothstep,
    Penner(Family, Direction),
    SineRamps(f64, f64),
    Parabolic(f64, f64),
    Bezier([f64; 4]),
    Keys(Vec<Key>),
    Velocity(Vec<(f64, f64)>),
    SmoothKeys,
}

/// Parses `spec`; returns its canonical text and form. `@FILE.json` reads
/// the file (its canonical text stays `@FILE.json`).
pub(crate) fn parse(spec: &str) -> Result<(String, Form), EaseError> {
    let text = spec.trim();
    if let Some(path) = text.strip_prefix('@') {
        let form = parse_file(Path::new(path))?;
        return Ok((text.to_string(), form));
    }
    parse_inline(text).map(|form| (canonical(&form, text), form))
}

fn malformed(spec: &str, reason: impl Into<String>) -> EaseError {
    EaseError::Malformed {
        spec: spec.to_string(),
        reason: reason.into(),
    }
}

/// The form a whole name stands for: a keyword, a CSS keyword or a
/// Penner ease (`lower`: the name in lower case).
fn named(lower: &str) -> Option<Form> {
    match lower {
        "constant" => return Some(Form::Constant),
        "smoothstep" => return Some(Form::Smoothstep),
        "smooth-keys" => return Some(Form::SmoothKeys),
        _ => {}
    }
    if let Some((_, p)) = CSS_KEYWORDS.iter().find(|k| k.0 == lower) {
        return Some(Form::Bezier(*p));
    }
    for (d, dn) in DIRECTIONS {
        for (f, fname) in FAMILIES {
            if lower == format!("{dn}-{fname}") {
                return Some(Form::Penner(f, d));
            }
        }
    }
    None
}

/// `cubic-bezier(X1,Y1,X2,Y2)` after its name: four numbers, X1 and X2
/// in [0, 1].
fn cubic_bezier(rest: &str) -> Result<Form, String> {
    let inner = rest
        .trim()
        .strip_prefix('(')
        .and_then(|r| r.strip_suffix(')'))
        .ok_or_else(|| "expected cubic-bezier(X1,Y1,X2,Y2)".to_string())?;
    let v = numbers(inner, 4)?;
    for (i, x) in [(1, v[0]), (2, v[2])] {
        if !(0.0..=1.0).contains(&x) {
            return Err(format!("X{i} = {x} is outside [0, 1] (CSS requires it)"));
        }
    }
    Ok(Form::Bezier([v[0], v[1], v[2], v[3]]))
}

/// `sine-ramps:K1,K2` or `parabolic:T1,T2` (`head`) after the colon:
/// `0 ≤ first ≤ second ≤ 1`.
fn two_times(head: &str, args: &str) -> Result<Form, String> {
    let v = numbers(args, 2)?;
    let ramps = head == "sine-ramps";
    let names = if ramps { ("K1", "K2") } else { ("T1", "T2") };
    if !(0.0 <= v[0] && v[0] <= v[1] && v[1] <= 1.0) {
        return Err(format!(
            "need 0 ≤ {} ≤ {} ≤ 1, got {} = {}, {} = {}",
            names.0, names.1, names.0, v[0], names.1, v[1]
        ));
    }
    Ok(if ramps {
        Form::SineRamps(v[0], v[1])
    } else {
        Form::Parabolic(v[0], v[1])
    })
}

/// `keys:T=S[/V],...` after the colon.
fn distance_keys(args: &str) -> Result<Form, String> {
    let mut keys = Vec::new();
    for item in args.split(',') {
        let (t, rest) = item
            .split_once('=')
            .ok_or_else(|| format!("key `{}` is not T=S or T=S/V", item.trim()))?;
        let (s, v) = match rest.split_once('/') {
            Some((s, v)) => (s, Some(number(v)?)),
            None => (rest, None),
        };
        keys.push((number(t)?, number(s)?, v));
    }
    check_keys(&keys)?;
    Ok(Form::Keys(keys))
}

/// `velocity:T=V,...` after the colon.
fn velocity_keys(args: &str) -> Result<Form, String> {
    let mut keys = Vec::new();
    for item in args.split(',') {
        let (t, v) = item
            .split_once('=')
            .ok_or_else(|| format!("key `{}` is not T=V", item.trim()))?;
        keys.push((number(t)?, number(v)?));
    }
    check_velocity(&keys)?;
    Ok(Form::Velocity(keys))
}

/// A spec that is not `@FILE.json`.
fn parse_inline(text: &str) -> Result<Form, EaseError> {
    let lower = text.to_ascii_lowercase();
    if let Some(form) = named(&lower) {
        return Ok(form);
    }
    let bad = |reason: String| malformed(text, reason);
    if let Some(rest) = lower.strip_prefix("cubic-bezier") {
        return cubic_bezier(rest).map_err(bad);
    }
    let unknown = || EaseError::Unknown {
        spec: text.to_string(),
    };
    let Some((head, args)) = lower.split_once(':') else {
        let forms = [
            ("sine-ramps", "sine-ramps:K1,K2"),
            ("parabolic", "parabolic:T1,T2"),
            ("keys", "keys:T=S,..."),
            ("velocity", "velocity:T=V,..."),
        ];
        return match forms.iter().find(|f| f.0 == lower) {
            Some((_, form)) => Err(bad(format!("expected {form}"))),
            None => Err(unknown()),
        };
    };
    match head.trim() {
        head @ ("sine-ramps" | "parabolic") => two_times(head, args).map_err(bad),
        "keys" => distance_keys(args).map_err(bad),
        "velocity" => velocity_keys(args).map_err(bad),
        _ => Err(unknown()),
    }
}

/// A finite number.
fn number(s: &str) -> Result<f64, String> {
    let s = s.trim();
    match s.parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(x),
        _ => Err(format!("`{s}` is not a finite number")),
    }
}

/// Exactly `n` comma-separated finite numbers.
fn numbers(s: &str, n: usize) -> Result<Vec<f64>, String> {
    let v = s.split(',').map(number).collect::<Result<Vec<_>, _>>()?;
    if v.len() != n {
        return Err(format!("expected {n} numbers, got {}", v.len()));
    }
    Ok(v)
}

fn check_times<'a>(ts: impl Iterator<Item = &'a f64>) -> Result<(), String> {
    let mut prev: Option<f64> = None;
    for &t in ts {
        if !(0.0..=1.0).contains(&t) {
            return Err(format!("time {t} is outside [0, 1]"));
        }
        if let Some(p) = prev {
            if t <= p {
                return Err(format!("times must increase strictly, but {t} follows {p}"));
            }
        }
        prev = Some(t);
    }
    if prev.is_none() {
        return Err("no keys given".into());
    }
    Ok(())
}

/// Distance keys: times strictly increasing in [0, 1], distances in
/// [0, 1], a key at t = 0 must have S = 0 and one at t = 1 must have S = 1.
pub(crate) fn check_keys(keys: &[Key]) -> Result<(), String> {
    check_times(keys.iter().map(|k| &k.0))?;
    for &(t, s, _) in keys {
        if !(0.0..=1.0).contains(&s) {
            return Err(format!("distance {s} at time {t} is outside [0, 1]"));
        }
        if (t == 0.0 && s != 0.0) || (t == 1.0 && s != 1.0) {
            return Err(format!(
                "the key at time {t} must have distance {t}, got {s}"
            ));
        }
    }
    Ok(())
}

fn check_velocity(keys: &[(f64, f64)]) -> Result<(), String> {
    check_times(keys.iter().map(|k| &k.0))
}

/// Canonical spec text of a form (re-parses to the same form).
fn canonical(form: &Form, text: &str) -> String {
    match form {
        Form::Constant => "constant".into(),
        Form::Smoothstep => "smoothstep".into(),
        Form::SmoothKeys => "smooth-keys".into(),
        Form::Penner(f, d) => {
            let dn = DIRECTIONS.iter().find(|x| x.0 == *d).map_or("", |x| x.1);
            let fname = FAMILIES.iter().find(|x| x.0 == *f).map_or("", |x| x.1);
            format!("{dn}-{fname}")
        }
        Form::SineRamps(a, b) => format!("sine-ramps:{a},{b}"),
        Form::Parabolic(a, b) => format!("parabolic:{a},{b}"),
        Form::Bezier(p) => {
            let lower = text.to_ascii_lowercase();
            match CSS_KEYWORDS.iter().find(|k| k.0 == lower) {
                Some(k) => k.0.to_string(),
                None => format!("cubic-bezier({},{},{},{})", p[0], p[1], p[2], p[3]),
            }
        }
        Form::Keys(keys) => {
            let items: Vec<String> = keys
                .iter()
                .map(|(t, s, v)| match v {
                    Some(v) => format!("{t}={s}/{v}"),
                    None => format!("{t}={s}"),
                })
                .collect();
            format!("keys:{}", items.join(","))
        }
        Form::Velocity(keys) => {
            let items: Vec<String> = keys.iter().map(|(t, v)| format!("{t}={v}")).collect();
            format!("velocity:{}", items.join(","))
        }
    }
}

/// The `@FILE.json` schema: exactly one of `ease`, `keys`, `velocity`;
/// optional `normalize` (keys/velocity only) and `comment`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileSpec {
    #[serde(default)]
    #[allow(dead_code)]
    comment: Option<String>,
    ease: Option<String>,
    keys: Option<Vec<Vec<f64>>>,
    velocity: Option<Vec<Vec<f64>>>,
    #[serde(default)]
    normalize: bool,
}

/// The `keys` of an `@FILE.json`: `[t, s]` or `[t, s, v]` each, mapped
/// onto [0, 1] with `normalize`.
fn file_keys(points: &[Vec<f64>], normalize: bool) -> Result<Form, String> {
    let mut keys = Vec::with_capacity(points.len());
    for (i, p) in points.iter().enumerate() {
        match p.as_slice() {
            [t, s] => keys.push((*t, *s, None)),
            [t, s, v] => keys.push((*t, *s, Some(*v))),
            _ => return Err(format!("keys[{i}] must be [t, s] or [t, s, v]")),
        }
    }
    if normalize {
        normalize_keys(&mut keys)?;
    }
    check_keys(&keys)?;
    Ok(Form::Keys(keys))
}

/// The `velocity` of an `@FILE.json`: `[t, v]` each, times mapped onto
/// [0, 1] with `normalize`.
fn file_velocity(points: &[Vec<f64>], normalize: bool) -> Result<Form, String> {
    let mut keys = Vec::with_capacity(points.len());
    for (i, p) in points.iter().enumerate() {
        match p.as_slice() {
            [t, v] => keys.push((*t, *v)),
            _ => return Err(format!("velocity[{i}] must be [t, v]")),
        }
    }
    if normalize {
        let (t0, t1) = match (keys.first(), keys.last()) {
            (Some(a), Some(b)) if b.0 > a.0 => (a.0, b.0),
            _ => return Err("normalize needs two keys with different times".into()),
        };
        for k in &mut keys {
            k.0 = ((k.0 - t0) / (t1 - t0)).clamp(0.0, 1.0);
        }
    }
    check_velocity(&keys)?;
    Ok(Form::Velocity(keys))
}

/// An `@FILE.json` spec: the file read and checked against [`FileSpec`].
fn parse_file(path: &Path) -> Result<Form, EaseError> {
    let file_err = |reason: String| EaseError::File {
        path: PathBuf::from(path),
        reason,
    };
    let text = std::fs::read_to_string(path).map_err(|source| EaseError::Io {
        path: PathBuf::from(path),
        source,
    })?;
    let spec: FileSpec = serde_json::from_str(&text).map_err(|e| file_err(e.to_string()))?;
    let given = [
        spec.ease.is_some(),
        spec.keys.is_some(),
        spec.velocity.is_some(),
    ];
    if given.iter().filter(|g| **g).count() != 1 {
        return Err(file_err(
            "give exactly one of \"ease\", \"keys\", \"velocity\"".into(),
        ));
    }
    if let Some(inner) = spec.ease {
        if spec.normalize {
            return Err(file_err(
                "\"normalize\" applies to \"keys\" and \"velocity\" only".into(),
            ));
        }
        if inner.trim().starts_with('@') {
            return Err(file_err("\"ease\" cannot name another file".into()));
        }
        return parse_inline(inner.trim()).map_err(|e| file_err(e.to_string()));
    }
    match spec.keys {
        Some(points) => file_keys(&points, spec.normalize),
        None => file_velocity(&spec.velocity.unwrap_or_default(), spec.normalize),
    }
    .map_err(file_err)
}

/// Maps the first key to (0, 0) and the last to (1, 1) affinely (speeds
/// scaled by the same factors), for points in a curve editor's own units.
fn normalize_keys(keys: &mut [Key]) -> Result<(), String> {
    let (first, last) = match (keys.first(), keys.last()) {
        (Some(a), Some(b)) => (*a, *b),
        _ => return Err("no keys given".into()),
    };
    let (dt, ds) = (last.0 - first.0, last.1 - first.1);
    if !(dt > 0.0 && ds > 0.0) {
        return Err("normalize needs the last key later and farther than the first".into());
    }
    for k in keys.iter_mut() {
        // Clamp rounding at the ends (exact for the first and last key).
        k.0 = ((k.0 - first.0) / dt).clamp(0.0, 1.0);
        k.1 = (k.1 - first.1) / ds;
        k.2 = k.2.map(|v| v * dt / ds);
    }
    let n = keys.len();
    keys[n - 1].0 = 1.0;
    keys[n - 1].1 = 1.0;
    Ok(())
}
