//! Distance-time functions ("eases"): an [`Ease`] maps normalized time
//! t ∈ [0, 1] to normalized distance s (E(0) = 0, E(1) = 1), with its
//! speed dE/dt. [`EaseSpec::parse`] reads a spec, [`EaseSpec::build`]
//! checks it; this module never sees glTF. docs/eases.md has the grammar,
//! the sources and the checks.
//!
//! | stage | module |
//! |---|---|
//! | spec text and `@FILE.json` to a form | `spec` |
//! | `constant`, `smoothstep`, the Penner set | `penner` |
//! | `sine-ramps`, `parabolic` | `ramps` |
//! | `cubic-bezier(...)`, the CSS keywords | `bezier` |
//! | `keys:...`, `smooth-keys` (monotone cubic) | `hermite` |
//! | `velocity:...` (the cubic on speed, integrated) | `velocity` |
//! | where an ease backs up | `check` |
//! | why a spec is refused | `error` |
//!
//! ```
//! use gltf_pace::ease;
//! let e = ease::EaseSpec::parse("sine-ramps:0.2,0.8")?.build(None, false)?;
//! assert_eq!(e.distance(0.0), 0.0);
//! assert!((e.distance(1.0) - 1.0).abs() < 1e-15);
//! assert!(ease::EaseSpec::parse("ease-in-back")?.build(None, false).is_err());
//! # Ok::<(), ease::EaseError>(())
//! ```

mod bezier;
mod check;
mod error;
mod hermite;
mod penner;
mod ramps;
mod spec;
mod velocity;

pub use error::{Backtrack, EaseError};

use bezier::CubicBezier;
use hermite::Hermite;
use penner::{Penner, DIRECTIONS, FAMILIES};
use ramps::{Parabolic, SineRamps};
use spec::{Form, CSS_KEYWORDS};
use std::sync::Arc;
use velocity::Velocity;

/// Slack allowed on the normalized keys given to `smooth-keys`: values
/// within this much outside [0, 1] (normalized time or distance) are
/// clamped, as rounding of `(t − t₀)/(t_n − t₀)` and `s_i / L` can produce.
pub(crate) const KEY_SLACK: f64 = 1e-9;

/// A parsed `--ease` spec, range-checked but not yet built (built only once
/// the original keys are known, for `smooth-keys`).
#[derive(Debug, Clone, PartialEq)]
pub struct EaseSpec {
    name: String,
    form: Form,
}

impl EaseSpec {
    /// Parses an ease spec (grammar in `docs/eases.md`); `@FILE.json`
    /// reads and parses the file now.
    ///
    /// Errors: [`EaseError::Unknown`], [`EaseError::Malformed`], and for
    /// files [`EaseError::Io`] or [`EaseError::File`].
    pub fn parse(spec: &str) -> Result<EaseSpec, EaseError> {
        let (name, form) = spec::parse(spec)?;
        Ok(EaseSpec { name, form })
    }

    /// True for `smooth-keys`, whose [`build`](Self::build) needs the
    /// original track's normalized keys.
    pub fn needs_keys(&self) -> bool {
        self.form == Form::SmoothKeys
    }

    /// Canonical spec text (as [`Ease::name`] will report it).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Builds the function. `keys` are the original track's normalized
    /// (t_i, s_i) (time and arc length over their totals), used only by
    /// `smooth-keys`. Unless `allow_backtrack`, a function that backs up is
    /// refused with [`EaseError::BacksUp`] saying where.
    ///
    /// Other errors: [`EaseError::MissingKeys`], [`EaseError::BadKeys`]
    /// (`smooth-keys`), [`EaseError::Malformed`] (a velocity profile that
    /// covers no distance).
    pub fn build(
        &self,
        keys: Option<&[(f64, f64)]>,
        allow_backtrack: bool,
    ) -> Result<Ease, EaseError> {
        let kind = match &self.form {
            Form::Constant => Kind::Constant,
            Form::Smoothstep => Kind::Smoothstep,
            Form::Penner(f, d) => Kind::Penner(Penner::new(*f, *d)),
            Form::SineRamps(a, b) => Kind::SineRamps(SineRamps::new(*a, *b)),
            Form::Parabolic(a, b) => Kind::Parabolic(Parabolic::new(*a, *b)),
            Form::Bezier(p) => Kind::Bezier(CubicBezier::new(p[0], p[1], p[2], p[3])),
            Form::Keys(k) => hermite_kind(k),
            Form::Velocity(k) => Kind::Velocity(Arc::new(Velocity::new(k).ok_or_else(|| {
                EaseError::Malformed {
                    spec: self.name.clone(),
                    reason:
                        "the velocity profile covers no distance (its integral is not positive)"
                            .into(),
                }
            })?)),
            Form::SmoothKeys => {
                let keys = keys.ok_or(EaseError::MissingKeys)?;
                hermite_kind(&track_keys(keys)?)
            }
        };
        let mut ease = Ease {
            name: self.name.as_str().into(),
            kind,
            constant: false,
            backs_up: false,
        };
        ease.constant = ease.reduces_to_constant();
        if let Some(at) = ease.backtrack() {
            if !allow_backtrack {
                return Err(EaseError::BacksUp {
                    name: self.name.clone(),
                    at,
                });
            }
            ease.backs_up = true;
        }
        Ok(ease)
    }
}

/// Validates the track's normalized keys for `smooth-keys`.
fn track_keys(keys: &[(f64, f64)]) -> Result<Vec<spec::Key>, EaseError> {
    let bad = |reason: String| EaseError::BadKeys { reason };
    if keys.len() < 2 {
        return Err(bad(format!("need at least 2 keys, got {}", keys.len())));
    }
    let snap = |x: f64| {
        if (-KEY_SLACK..=1.0 + KEY_SLACK).contains(&x) {
            Ok(x.clamp(0.0, 1.0))
        } else {
            Err(bad(format!("{x} is outside [0, 1]")))
        }
    };
    let mut out = Vec::with_capacity(keys.len());
    for &(t, s) in keys {
        out.push((snap(t)?, snap(s)?, None));
    }
    let n = out.len();
    (out[0].0, out[0].1, out[n - 1].0, out[n - 1].1) = (0.0, 0.0, 1.0, 1.0);
    if (keys[0].0.abs() > KEY_SLACK) || (keys[n - 1].0 - 1.0).abs() > KEY_SLACK {
        return Err(bad(
            "the first key must be at time 0 and the last at time 1".into(),
        ));
    }
    if (keys[0].1.abs() > KEY_SLACK) || (keys[n - 1].1 - 1.0).abs() > KEY_SLACK {
        return Err(bad(
            "the first key must be at distance 0 and the last at distance 1".into(),
        ));
    }
    spec::check_keys(&out).map_err(bad)?;
    Ok(out)
}

/// A Fritsch–Carlson Hermite through keys, closed with (0, 0) and (1, 1).
fn hermite_kind(keys: &[spec::Key]) -> Kind {
    let mut k = keys.to_vec();
    if k[0].0 > 0.0 {
        k.insert(0, (0.0, 0.0, None));
    }
    if k[k.len() - 1].0 < 1.0 {
        k.push((1.0, 1.0, None));
    }
    let constant = k
        .iter()
        .all(|&(t, s, v)| t == s && v.is_none_or(|v| v == 1.0));
    let (t, s, g): (Vec<_>, Vec<_>, Vec<_>) = k.into_iter().fold(
        (Vec::new(), Vec::new(), Vec::new()),
        |(mut t, mut s, mut g), (a, b, c)| {
            t.push(a);
            s.push(b);
            g.push(c);
            (t, s, g)
        },
    );
    Kind::Hermite(Arc::new(Hermite::new(t, s, &g)), constant)
}

#[derive(Debug, Clone)]
enum Kind {
    Constant,
    Smoothstep,
    Penner(Penner),
    SineRamps(SineRamps),
    Parabolic(Parabolic),
    Bezier(CubicBezier),
    Hermite(Arc<Hermite>, bool),
    Velocity(Arc<Velocity>),
}

/// A built distance-time function: cheap to clone (shared data behind
/// `Arc`), `Send + Sync`.
#[derive(Debug, Clone)]
pub struct Ease {
    name: Arc<str>,
    kind: Kind,
    /// E(t) = t identically: evaluated as such, exactly.
    constant: bool,
    /// The distance falls somewhere ([`Ease::backtrack`] finds where).
    backs_up: bool,
}

impl Ease {
    /// E(t) and dE/dt together, t clamped to [0, 1] (NaN reads as 0).
    pub fn eval(&self, t: f64) -> (f64, f64) {
        let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
        if self.constant {
            return (t, 1.0);
        }
        match &self.kind {
            Kind::Constant => (t, 1.0),
            Kind::Smoothstep => penner::smoothstep(t),
            Kind::Penner(p) => p.eval(t),
            Kind::SineRamps(r) => r.eval(t),
            Kind::Parabolic(r) => r.eval(t),
            Kind::Bezier(b) => b.eval(t),
            Kind::Hermite(h, _) => h.eval(t),
            Kind::Velocity(v) => v.eval(t),
        }
    }

    /// E(t): normalized distance at normalized time t (clamped to [0, 1]).
    pub fn distance(&self, t: f64) -> f64 {
        self.eval(t).0
    }

    /// dE/dt at t (clamped to [0, 1]); one-sided at the ends and at kinks.
    /// It is +∞ where the curve is vertical: at t = 1 for ease-in-circ, at
    /// the middle of ease-in-out-circ, at an end of a cubic-bezier with
    /// X = 0 (or 1) and Y ≠ 0 (or 1).
    pub fn speed(&self, t: f64) -> f64 {
        self.eval(t).1
    }

    /// Canonical spec text, for reports (parses back to the same function).
    pub fn name(&self) -> String {
        self.name.to_string()
    }

    /// True when E(t) = t exactly (constant speed): `constant`, and forms
    /// that reduce to it (sine-ramps:0,1, parabolic:0,1, cubic-bezier with
    /// both control points on the diagonal, keys on the diagonal, equal
    /// velocity keys).
    pub fn is_constant(&self) -> bool {
        self.constant
    }

    /// True when the distance falls somewhere (back, elastic, bounce, and
    /// other specs built with backtracking allowed): the path is then
    /// travelled back and forth, and extended past its ends.
    pub fn backs_up(&self) -> bool {
        self.backs_up
    }

    fn reduces_to_constant(&self) -> bool {
        match &self.kind {
            Kind::Constant => true,
            Kind::SineRamps(r) => r.is_constant(),
            Kind::Parabolic(r) => r.is_constant(),
            Kind::Bezier(b) => b.is_constant(),
            Kind::Hermite(_, c) => *c,
            Kind::Velocity(v) => v.is_constant(),
            Kind::Smoothstep | Kind::Penner(_) => false,
        }
    }

    /// Where this function backs up the most, or `None` if it never does
    /// (by more than `check::BACKTRACK_TOL_DISTANCE`); see `check`.
    pub fn backtrack(&self) -> Option<Backtrack> {
        let critical = match &self.kind {
            Kind::Constant | Kind::Smoothstep => Vec::new(),
            // The monotone Penner families need no search: their speed is
            // non-negative by formula.
            Kind::Penner(p) if !p.backs_up() => return None,
            Kind::Penner(p) => p.critical_points(),
            Kind::SineRamps(r) => r.critical_points(),
            Kind::Parabolic(r) => r.critical_points(),
            Kind::Bezier(b) => b.critical_points(),
            Kind::Hermite(h, _) => h.critical_points(),
            Kind::Velocity(v) => v.critical_points(),
        };
        check::find_backtrack(&|t| self.distance(t), &critical)
    }
}

impl EaseSpec {
    /// Every preset name and form a spec accepts, with a one-line
    /// description, in the order the documentation lists them.
    pub fn catalogue() -> Vec<(String, String)> {
        let mut out: Vec<(String, String)> = vec![
            (
                "constant".into(),
                "E(t) = t: constant speed along the path (the default)".into(),
            ),
            (
                "smoothstep".into(),
                "slow start and finish, fastest at the middle (3t^2 - 2t^3)".into(),
            ),
        ];
        for (name, p) in CSS_KEYWORDS {
            let how = match name {
                "ease" => "slow start, speeds up early, slow finish",
                "ease-in" => "slow start, fast finish",
                "ease-out" => "fast start, slow finish",
                _ => "slow start and finish",
            };
            out.push((
                name.into(),
                format!(
                    "{how} (the CSS keyword, cubic-bezier({},{},{},{}))",
                    p[0], p[1], p[2], p[3]
                ),
            ));
        }
        for (f, fname) in FAMILIES {
            for (d, dname) in DIRECTIONS {
                let p = Penner::new(f, d);
                let warn = if p.backs_up() { "; backs up" } else { "" };
                out.push((
                    format!("{dname}-{fname}"),
                    format!("Penner {fname}: {}{warn}", p.describe()),
                ));
            }
        }
        let forms = [
            ("sine-ramps:K1,K2", "sine acceleration to K1, constant speed, sine deceleration from K2 (0<=K1<=K2<=1)"),
            ("parabolic:T1,T2", "constant acceleration to T1, constant speed, constant deceleration from T2 (0<=T1<=T2<=1)"),
            ("cubic-bezier(X1,Y1,X2,Y2)", "CSS cubic Bezier timing function, X1 and X2 in [0,1]"),
            ("keys:T=S[/V],...", "distance S at time T (optional speed V), monotone cubic between keys"),
            ("velocity:T=V,...", "speed V at time T, interpolated and integrated, scaled to cover the path"),
            ("smooth-keys", "passes every original key at its original time, smooth speed between"),
            ("@FILE.json", "any of these from a JSON file: {\"ease\":SPEC} | {\"keys\":[[t,s],...]} | {\"velocity\":[[t,v],...]}"),
        ];
        out.extend(forms.iter().map(|(a, b)| (a.to_string(), b.to_string())));
        out
    }
}
