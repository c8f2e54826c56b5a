//! The report in the command line's words: the typed notes, misses and
//! hints of a [`ChannelReport`] as the sentences the summary, the plots
//! page and `--report` show, naming the flags that change them.

use crate::reparam::{ChannelReport, Hint, MissCause, Reason};
use serde::Serialize as _;

/// The notes of `c`; the reason's note (the last) ends with the flag that
/// would re-time the channel, or the cause of a `no_improvement`.
pub(super) fn notes(c: &ChannelReport) -> Vec<String> {
    let mut notes = c.notes.clone();
    let tail = match (c.hint, c.miss_cause) {
        (Some(h), _) => Some(hint(h).to_string()),
        (None, Some(m)) if c.reason == Some(Reason::NoImprovement) => Some(cause(&m)),
        _ => None,
    };
    if let (Some(tail), Some(last)) = (tail, notes.last_mut()) {
        last.push_str(&format!(" ({tail})"));
    }
    notes
}

/// The misses of a re-timed `c`, one sentence each, then their cause.
pub(super) fn missed(c: &ChannelReport) -> Vec<String> {
    let mut lines: Vec<String> = c.missed.iter().map(ToString::to_string).collect();
    if !lines.is_empty() {
        lines.extend(c.miss_cause.as_ref().map(cause));
    }
    lines
}

/// A [`MissCause`], with the flags that act on it.
fn cause(m: &MissCause) -> String {
    match *m {
        MissCause::DenseInput { keys_in, keys_out } => format!("the input has {keys_in} keys for {keys_out} output keys: the output resamples the path between its keys, and more keys (a higher --fps, or --samples) follow it more closely"),
        MissCause::TightTurn => "where the path turns within a small part of a frame (a tight turn or near-cusp) one CUBICSPLINE interval cannot follow it at the target speed; LINEAR output (--emit linear) puts a key at such a turn's apex".to_string(),
        _ => m.to_string(),
    }
}

/// A [`Hint`] as the flag to give.
fn hint(h: Hint) -> &'static str {
    match h {
        Hint::Joints => "--joints re-times it",
        Hint::JointsAndSkeleton => "--joints re-times it and warps the skeleton with it",
        Hint::Spline => {
            "--spline linear re-times it, moving in straight lines between its keys instead of jumping"
        }
        Hint::MaxKeys => "--max-keys raises the limit",
    }
}

/// Serializes channel reports for `--report`: each as the library does,
/// with [`notes`] and [`missed`] in place of the typed fields.
pub(super) fn channels<S: serde::Serializer>(
    channels: &[ChannelReport],
    s: S,
) -> Result<S::Ok, S::Error> {
    use serde::ser::Error as _;
    let mut out = Vec::with_capacity(channels.len());
    for c in channels {
        let mut v = serde_json::to_value(c).map_err(S::Error::custom)?;
        let Some(map) = v.as_object_mut() else {
            return Err(S::Error::custom("a channel report is not an object"));
        };
        map.insert("notes".into(), notes(c).into());
        map.insert("missed".into(), missed(c).into());
        map.shift_remove("miss_cause");
        map.shift_remove("hint");
        out.push(v);
    }
    out.serialize(s)
}

/// `x` short for a message: three significant digits, without an
/// exponent from 0.001 to 99,999 (`15.0`, `0.1`, `99.7`), with one beyond
/// (`1.13e-6`).
pub(super) fn short(x: f64) -> String {
    let a = x.abs();
    if !x.is_finite() || a == 0.0 {
        return format!("{x}");
    }
    if !(1e-3..1e5).contains(&a) {
        return format!("{x:.2e}");
    }
    let digits = (2 - a.log10().floor() as i32).max(0) as usize;
    let s = format!("{x:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// `n thing` or `n things`.
pub(super) fn plural(n: usize, thing: &str) -> String {
    if n == 1 {
        format!("1 {thing}")
    } else {
        format!("{n} {thing}s")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_keeps_three_digits_and_drops_trailing_zeros() {
        assert_eq!(short(15.0393), "15");
        assert_eq!(short(0.1), "0.1");
        assert_eq!(short(99.72), "99.7");
        assert_eq!(short(0.30000001192092896), "0.3");
        assert_eq!(short(1234.6), "1235");
        assert_eq!(short(1.13e-6), "1.13e-6");
        assert_eq!(short(0.0), "0");
        assert_eq!(plural(1, "key"), "1 key");
        assert_eq!(plural(3, "key"), "3 keys");
    }
}
