//! The flags of `reparam` checked and turned into the library's
//! [`Options`], or the usage error that names the flag.

use super::args::ReparamArgs;
use crate::arclen::{ArcLengthOptions, InverseMethod, Method};
use crate::cli::{spline, usage};
use crate::ease::EaseSpec;
use crate::emit::Timing;
use crate::reparam::{Options, Selector, SplineChoice};

/// The values `--emit`, `--siblings` and `--holds` accept.
const EMITS: [&str; 2] = ["linear", "cubic"];
const SIBLINGS: [&str; 2] = ["warp", "keep"];
const HOLDS: [&str; 2] = ["keep", "drop"];
const LOOPS: [&str; 2] = ["auto", "no"];

/// `--loop auto|no`.
#[derive(PartialEq)]
enum LoopMode {
    Auto,
    No,
}

impl std::str::FromStr for LoopMode {
    type Err = ();
    fn from_str(s: &str) -> Result<Self, ()> {
        match s {
            "auto" => Ok(LoopMode::Auto),
            "no" => Ok(LoopMode::No),
            _ => Err(()),
        }
    }
}

/// `--spline` with `--tension`, `--continuity` and `--bias`, which only
/// cardinal and tcb take.
fn spline_choice(args: &ReparamArgs) -> Result<SplineChoice, String> {
    if args.spline != "auto" {
        let kind = spline::kind(&args.spline, args.tension, args.continuity, args.bias)?;
        return Ok(SplineChoice::Kind(kind));
    }
    for (name, value) in [
        ("tension", args.tension),
        ("continuity", args.continuity),
        ("bias", args.bias),
    ] {
        if value != 0.0 {
            return Err(format!(
                "--{name} {value} has no effect on --spline auto: give --spline cardinal or tcb"
            ));
        }
    }
    Ok(SplineChoice::Auto)
}

/// `--ease`, built now when it needs no key profile, so that a bad one
/// is refused before any file is read.
fn ease(args: &ReparamArgs) -> Result<EaseSpec, String> {
    let ease = EaseSpec::parse(&args.ease).map_err(|e| usage::ease_error(e, &args.ease))?;
    if !ease.needs_keys() {
        ease.build(None, args.allow_backtrack)
            .map_err(|e| usage::ease_error(e, &args.ease))?;
    }
    Ok(ease)
}

/// `--tolerance D` (scene units) or `--tolerance P%` (of the path's size).
fn tolerance(text: &str) -> Result<Timing, String> {
    let bad = || {
        format!("--tolerance {text}: must be a distance D > 0 (scene units) or a percentage P% in (0, 100]")
    };
    match text.strip_suffix('%') {
        Some(p) => match p.trim().parse::<f64>() {
            Ok(p) if p > 0.0 && p <= 100.0 => Ok(Timing::RelativeTolerance(p / 100.0)),
            _ => Err(bad()),
        },
        None => match text.trim().parse::<f64>() {
            Ok(d) if d.is_finite() && d > 0.0 => Ok(Timing::Tolerance(d)),
            _ => Err(bad()),
        },
    }
}

/// Where the output keys go: `--tolerance`, `--fps` or `--samples`
/// (within `--max-keys`), else the default rate.
fn timing(args: &ReparamArgs) -> Result<Timing, String> {
    Ok(match (args.fps, args.samples) {
        _ if args.tolerance.is_some() => tolerance(args.tolerance.as_deref().unwrap_or_default())?,
        (Some(f), _) if !(f.is_finite() && f > 0.0 && f <= 10_000.0) => {
            let near = if f > 10_000.0 {
                "; 10000 is the most"
            } else {
                ""
            };
            return Err(format!("--fps {f}: must be a number in (0, 10000]{near}"));
        }
        (Some(f), _) => Timing::Fps(f),
        (_, Some(n)) if n < 2 => return Err(format!("--samples {n}: must be at least 2")),
        (_, Some(n)) if n > args.max_keys => {
            return Err(format!(
                "--samples {n} is more than --max-keys {} allows per channel",
                args.max_keys
            ))
        }
        (_, Some(n)) => Timing::Samples(n),
        _ => Timing::default(),
    })
}

/// `--arc-length` and `--inverse`.
fn arc_length(args: &ReparamArgs) -> Result<ArcLengthOptions, String> {
    let methods = Method::ALL.map(Method::name);
    let method: Method = usage::pick("--arc-length", &args.arc_length, &methods)?;
    let inverses = InverseMethod::ALL.map(InverseMethod::name);
    let inverse: InverseMethod = usage::pick("--inverse", &args.inverse, &inverses)?;
    Ok(ArcLengthOptions {
        method,
        inverse,
        ..ArcLengthOptions::default()
    })
}

/// The flags checked, in the order they are listed, and turned into the
/// library's [`Options`], or the usage error that names the first bad one.
pub(in crate::cli) fn options(args: &ReparamArgs) -> Result<Options, String> {
    let spline = spline_choice(args)?;
    let ease = ease(args)?;
    if args.max_keys < 2 {
        return Err(format!(
            "--max-keys {}: must be at least 2 (a channel that moves has two keys)",
            args.max_keys
        ));
    }
    let timing = timing(args)?;
    let arc_length = arc_length(args)?;
    Ok(Options {
        spline,
        ease,
        allow_backtrack: args.allow_backtrack,
        timing,
        emit: usage::pick("--emit", &args.emit, &EMITS)?,
        arc_length,
        siblings: usage::pick("--siblings", &args.siblings, &SIBLINGS)?,
        loops: usage::pick::<LoopMode>("--loop", &args.loops, &LOOPS)? == LoopMode::Auto,
        holds: usage::pick("--holds", &args.holds, &HOLDS)?,
        nodes: args.node.iter().map(|s| Selector::parse(s)).collect(),
        animations: args.animation.iter().map(|s| Selector::parse(s)).collect(),
        joints: args.joints,
        strict: args.strict,
        max_keys: args.max_keys,
    })
}
