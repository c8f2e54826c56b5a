//! The text `reparam` prints for one file: a headline with the measure
//! asked for, then a line per channel with `-v`, then what a user must
//! not miss (channels left as no better, targets missed, paths that
//! stray, warnings). Only the figures that exist are printed.

use super::file::FileReport;
use crate::cli::render::{self, plural, short};
use crate::reparam::{ChannelReport, Hint, Miss, Reason, Status};

/// `x` with three significant digits in exponent form (`1.13e-6`), or `-`.
fn fmt_opt(x: Option<f64>) -> String {
    x.map_or("-".into(), |v| format!("{v:.2e}"))
}

/// The largest of `f` over the re-timed channels of `r`.
fn worst(r: &FileReport, f: impl Fn(&ChannelReport) -> Option<f64>) -> Option<f64> {
    retimed(r).filter_map(f).reduce(f64::max)
}

/// The re-timed channels of `r`.
fn retimed(r: &FileReport) -> impl Iterator<Item = &ChannelReport> {
    r.channels.iter().filter(|c| c.status == Status::Retimed)
}

/// `animations[a].channels[c] (node 'name')` for messages.
fn channel_name(c: &ChannelReport) -> String {
    match (&c.node_name, c.node) {
        (Some(n), _) => format!("{} (node '{n}')", c.place()),
        (None, Some(n)) => format!("{} (node {n})", c.place()),
        _ => c.place(),
    }
}

/// How far a miss is above its target (its figure over the target).
fn over(m: &Miss) -> f64 {
    let (value, target) = match *m {
        Miss::Speed { dev, target } => (dev, target),
        Miss::KeysOff { off, target } => (off, target),
        Miss::EaseErr { err, target } => (err, target),
        Miss::PathErr { err, target } => (err, target),
    };
    if value.is_nan() {
        f64::INFINITY
    } else {
        value / target
    }
}

/// The channels left, by reason: `reason n, …`.
fn left_by_reason(r: &FileReport) -> String {
    let mut reasons: std::collections::BTreeMap<Reason, usize> = Default::default();
    for c in r.channels.iter().filter(|c| c.status == Status::Left) {
        if let Some(reason) = c.reason {
            *reasons.entry(reason).or_default() += 1;
        }
    }
    reasons
        .iter()
        .map(|(k, n)| format!("{} {n}", k.as_str()))
        .collect::<Vec<_>>()
        .join(", ")
}

/// What the re-timed channels measure: the measure asked for (ease_err
/// under an ease, else speed_dev while moving), the holds kept, the keys
/// and bytes, and the bound.
fn measures(r: &FileReport) -> String {
    let eased = retimed(r).any(|c| c.ease.as_deref().is_some_and(|e| e != "constant"));
    let mut s = if eased {
        format!(
            "; ease_err {} (input {})",
            fmt_opt(worst(r, |c| c.ease_err)),
            fmt_opt(worst(r, |c| c.ease_err_before))
        )
    } else {
        format!(
            "; speed_dev while moving {} (input {})",
            fmt_opt(worst(r, |c| c.moving_speed_dev_after)),
            fmt_opt(worst(r, |c| c.moving_speed_dev_before))
        )
    };
    let held = worst(r, |c| c.hold_time).unwrap_or(0.0);
    if held >= 1e-3 {
        s.push_str(&format!(", holds kept (up to {held:.3} s)"));
    }
    let (ki, ko, bi, bo) = retimed(r).fold((0, 0, 0, 0), |(ki, ko, bi, bo), c| {
        (
            ki + c.keys_in,
            ko + c.keys_out,
            bi + c.bytes_in,
            bo + c.bytes_out,
        )
    });
    s.push_str(&format!("; keys {ki} -> {ko} ({bi} -> {bo} bytes)"));
    s.push_str(&bound(r));
    s
}

/// The headline: what was re-timed and left, the measure asked for, the
/// keys, and under a stated bound the channel nearest its own bound.
fn headline(r: &FileReport) -> String {
    let count = |s: Status| r.channels.iter().filter(|c| c.status == s).count();
    let (done, left, warped) = (
        count(Status::Retimed),
        count(Status::Left),
        count(Status::Warped),
    );
    let mut s = format!(
        "{} -> {}: {done} of {} translation channels re-timed",
        r.input.display(),
        r.output
            .as_ref()
            .map_or("(not written)".into(), |o| o.display().to_string()),
        r.channels.len(),
    );
    if left > 0 {
        s.push_str(&format!(", {left} left ({})", left_by_reason(r)));
    }
    if warped > 0 {
        s.push_str(&format!(", {warped} moved with an ancestor"));
    }
    if done > 0 {
        s.push_str(&measures(r));
    }
    if r.faults > 0 {
        s.push_str(&format!(
            "; {} with a fault left as {}",
            plural(r.faults, "other channel"),
            if r.faults == 1 { "it is" } else { "they are" }
        ));
    }
    s
}

/// Under a stated bound, the channel whose path_err is the largest part
/// of its own bound, with its two figures (and its name when several
/// channels have a bound).
fn bound(r: &FileReport) -> String {
    let bounded: Vec<(&ChannelReport, f64, f64)> = retimed(r)
        .filter_map(|c| Some((c, c.path_err?, c.tolerance?)))
        .collect();
    let ratio = |&(_, err, bound): &(&ChannelReport, f64, f64)| {
        if err.is_nan() {
            f64::INFINITY
        } else {
            err / bound
        }
    };
    let Some(at) = bounded.iter().max_by(|a, b| ratio(a).total_cmp(&ratio(b))) else {
        return String::new();
    };
    let (c, err, bound) = *at;
    let whose = if bounded.len() > 1 {
        format!(", {}", c.place())
    } else {
        String::new()
    };
    format!(
        ", path_err {err:.2e} ({}% of its bound {bound:.2e}{whose})",
        short(100.0 * ratio(at))
    )
}

/// The figures of one channel that it has: keys and bytes, length, the
/// measures of its input and output.
fn figures(c: &ChannelReport) -> Vec<String> {
    let mut figures: Vec<String> = Vec::new();
    if c.status != Status::Left {
        figures.push(format!(
            "keys {} -> {} ({} -> {} bytes)",
            c.keys_in, c.keys_out, c.bytes_in, c.bytes_out
        ));
    } else if c.keys_in > 0 {
        figures.push(format!(
            "{} ({} bytes)",
            plural(c.keys_in, "key"),
            c.bytes_in
        ));
    }
    if let Some(l) = c.length {
        figures.push(format!("length {}", short(l)));
    }
    // a measure of the input and the output, or of the input alone
    let pair = |name: &str, before: Option<f64>, after: Option<f64>| match (before, after) {
        (Some(b), Some(a)) => Some(format!("{name} {b:.2e} -> {a:.2e}")),
        (Some(b), None) => Some(format!("{name} {b:.2e} (input)")),
        (None, Some(a)) => Some(format!("{name} {a:.2e}")),
        (None, None) => None,
    };
    figures.extend(pair(
        "speed_dev while moving",
        c.moving_speed_dev_before,
        c.moving_speed_dev_after,
    ));
    if let Some(h) = c.hold_time.filter(|&h| h > 0.0) {
        figures.push(format!("holds {h:.3} s"));
    }
    figures.extend(c.keys_off.map(|k| format!("keys_off {k:.2e}")));
    figures.extend(c.path_dev.map(|d| format!("path_dev {d:.2e}")));
    figures.extend(c.path_err.map(|e| format!("path_err {e:.2e}")));
    figures.extend(pair("ease_err", c.ease_err_before, c.ease_err));
    figures
}

/// One channel's `-v` line: its status, the figures it has, its notes
/// (a fault's notes only when no warning of the file carries them).
fn channel_line(r: &FileReport, c: &ChannelReport) -> String {
    let mut said = [render::notes(c), render::missed(c)].concat();
    if c.reason == Some(Reason::Fault) && warned(r, c) {
        said = vec!["the warning below says why".into()];
    }
    let mut s = format!(
        "\n  {}: {}{}",
        channel_name(c),
        c.status.as_str(),
        c.reason
            .map_or(String::new(), |r| format!(" ({})", r.as_str()))
    );
    for (i, part) in [figures(c).join(", "), said.join("; ")]
        .iter()
        .filter(|p| !p.is_empty())
        .enumerate()
    {
        s.push_str(if i == 0 { ": " } else { "; " });
        s.push_str(part);
    }
    if !c.siblings.is_empty() || !c.descendants.is_empty() {
        s.push_str(&format!(
            "\n    with it: {}",
            c.siblings
                .iter()
                .chain(&c.descendants)
                .cloned()
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    s
}

/// True when a warning of `r` is about channel `c` (a fault's).
fn warned(r: &FileReport, c: &ChannelReport) -> bool {
    let at = format!("{}: ", c.place());
    r.warnings.iter().any(|w| w.starts_with(&at))
}

/// The channels left as no better than their input, in one warning
/// line: how many, and the first with its figures and cause.
fn no_improvement(r: &FileReport, verbose: bool) -> Option<String> {
    let left: Vec<&ChannelReport> = r
        .channels
        .iter()
        .filter(|c| c.reason == Some(Reason::NoImprovement))
        .collect();
    let first = left.first()?;
    let head = format!(
        "\n  warning: {} left as no_improvement",
        plural(left.len(), "channel")
    );
    if verbose {
        let lines = if left.len() == 1 {
            "its line above says"
        } else {
            "their lines above say"
        };
        return Some(format!("{head} ({lines} why)"));
    }
    let why = render::notes(first).pop().unwrap_or_default();
    let first = if left.len() > 1 {
        "; the first, "
    } else {
        ": "
    };
    Some(format!("{head}{first}{}: {why}", channel_name(left[0])))
}

/// The re-timed channels that miss a target, in one note line: how
/// many, and the one furthest above its target with that figure.
fn misses(r: &FileReport) -> Option<String> {
    let missing: Vec<&ChannelReport> = retimed(r).filter(|c| !c.missed.is_empty()).collect();
    let (c, m) = missing
        .iter()
        .flat_map(|c| c.missed.iter().map(move |m| (*c, m)))
        .max_by(|a, b| over(a.1).total_cmp(&over(b.1)))?;
    let total = retimed(r).count();
    let verb = if missing.len() == 1 { "misses" } else { "miss" };
    Some(format!(
        "\n  note: {} of {total} re-timed channels {verb} a target (-v or --report says why); worst: {}: {m}",
        missing.len(),
        channel_name(c)
    ))
}

/// The one-line summary of a file, then its notes and warnings (and
/// with `verbose` a line per channel).
pub(in crate::cli) fn summary(r: &FileReport, verbose: bool) -> String {
    let mut s = headline(r);
    let too_long = r
        .channels
        .iter()
        .filter(|c| c.hint == Some(Hint::MaxKeys))
        .count();
    if too_long > 0 {
        s.push_str(&format!(
            "\n  note: {} more keys than --max-keys allows; a higher --max-keys re-times {}",
            if too_long == 1 {
                "1 channel needs".to_string()
            } else {
                format!("{too_long} channels need")
            },
            if too_long == 1 { "it" } else { "them" }
        ));
    }
    if verbose {
        for c in &r.channels {
            s.push_str(&channel_line(r, c));
        }
    } else {
        s.extend(misses(r));
    }
    s.extend(no_improvement(r, verbose));
    for c in retimed(r) {
        if let Some(d) = c.path_dev.filter(|_| c.strays()) {
            s.push_str(&format!(
                "\n  warning: {}: the new path strays up to {d:.2e} of its length from the keyed one (--spline linear keeps the keyed shape)",
                channel_name(c)
            ));
        }
    }
    for w in &r.warnings {
        s.push_str(&format!("\n  warning: {w}"));
    }
    s
}
