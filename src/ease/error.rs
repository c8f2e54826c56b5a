//! Typed errors of the ease module: what was wrong with a `--ease` spec or
//! why the function it describes was refused.

use std::path::PathBuf;

/// The accepted `--ease` forms, appended to every error message so a user
/// sees the grammar at the point of failure.
pub const VALID_FORMS: &str = "valid forms: constant | NAME (see `gltf-pace eases`) | \
sine-ramps:K1,K2 | parabolic:T1,T2 | cubic-bezier(X1,Y1,X2,Y2) | keys:T=S[/V],... | \
velocity:T=V,... | smooth-keys | @FILE.json";

/// Where a distance-time function backs up: `E(later) < E(earlier)` with
/// `earlier < later` (normalized time, normalized distance).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Backtrack {
    /// The earlier time, at the highest distance reached before `later`.
    pub earlier: f64,
    /// `E(earlier)`.
    pub distance_earlier: f64,
    /// The later time, where the distance has dropped the most.
    pub later: f64,
    /// `E(later)`, less than `distance_earlier`.
    pub distance_later: f64,
}

/// Why a spec could not be parsed or built.
#[derive(Debug, thiserror::Error)]
pub enum EaseError {
    /// The spec's name is none of the known presets or forms.
    #[error("unknown ease `{spec}`\n{VALID_FORMS}")]
    Unknown {
        /// The spec as given.
        spec: String,
    },
    /// A known form with bad syntax or parameters out of range.
    #[error("malformed ease `{spec}`: {reason}\n{VALID_FORMS}")]
    Malformed {
        /// The spec as given.
        spec: String,
        /// What is wrong, e.g. "K1 must not exceed K2".
        reason: String,
    },
    /// The function backs up (distance decreases) and backtracking was not
    /// allowed.
    #[error(
        "{name} backs up: E({}) = {} < E({}) = {} (allow backtracking to accept it)\n{VALID_FORMS}",
        num(.at.later), num(.at.distance_later), num(.at.earlier), num(.at.distance_earlier)
    )]
    BacksUp {
        /// Canonical name of the refused function.
        name: String,
        /// Where it backs up.
        at: Backtrack,
    },
    /// An `@FILE.json` spec whose file could not be read.
    #[error("cannot read ease file {}: {source}\n{VALID_FORMS}", path.display())]
    Io {
        /// The file named after `@`.
        path: PathBuf,
        /// The underlying I/O error.
        source: std::io::Error,
    },
    /// An `@FILE.json` whose content does not follow the schema.
    #[error("ease file {} is not valid: {reason}\n{VALID_FORMS}", path.display())]
    File {
        /// The file named after `@`.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// `smooth-keys` was built without the original track's keys.
    #[error("smooth-keys needs the normalized keys of the original track, none were given")]
    MissingKeys,
    /// The keys given to `smooth-keys` are unusable (too few, not
    /// increasing in time, not finite, outside [0, 1]).
    #[error("smooth-keys cannot use the track's keys: {reason}")]
    BadKeys {
        /// What is wrong with them.
        reason: String,
    },
}

/// Formats a number for messages: four decimals, trailing zeros removed.
pub(crate) fn num(x: f64) -> String {
    let s = format!("{x:.4}");
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    };
    if s == "-0" {
        "0".to_string()
    } else {
        s
    }
}
