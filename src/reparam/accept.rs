//! The `accept` pass: a re-timed track replaces its input only when it
//! plays clearly closer to what was asked (within the targets' accept
//! margin, or that many times closer), and never farther.

use super::outcome::Retiming;
use crate::targets::Targets;

/// What the input played, to judge the output by.
pub(super) struct Before {
    /// The ease asked for is constant speed.
    pub constant: bool,
    /// For a track with cuts: the worst piece's moving speed_dev, of the
    /// input and of the output, each on its own mean (each piece keeps its
    /// duration, so each is judged on its own speed).
    pub pieces: Option<(Option<f64>, Option<f64>)>,
    /// The input's moving speed_dev over the whole channel.
    pub moving: Option<f64>,
}

/// `None` when `r` improves clearly on what `before` says the input
/// played, else the note that says why it is left.
pub(super) fn accept(before: &Before, r: &Retiming, targets: &Targets) -> Option<String> {
    let (what, was, now) = match before.pieces {
        Some((was, now)) if before.constant => (
            "off constant speed while moving (the worst piece between jumps)",
            was,
            now,
        ),
        _ if before.constant => (
            "off constant speed while moving",
            before.moving,
            r.measured.moving,
        ),
        _ => (
            "off the ease",
            r.measured.ease_err_before,
            r.measured.ease_err,
        ),
    };
    let now = now?;
    let (within, gain) = (targets.accept_within, targets.accept_gain);
    let better = was.is_none_or(|b| now <= b);
    let clear = now <= within || was.is_some_and(|b| now * gain <= b);
    if better && clear {
        return None;
    }
    let was = was.map_or("-".to_string(), |b| format!("{b:.2e}"));
    let why = if better {
        format!("not within {within:.0e} nor {gain:.0}× closer")
    } else {
        "worse".to_string()
    };
    Some(format!(
        "the new keys would play {now:.2e} {what}, its input plays {was}: {why}; left as it is"
    ))
}
