//! The flags of `reparam` checked and turned into the library's
//! [`Options`], or the usage error that names the flag.

use super::args::ReparamArgs;
use crate::arclen::{ArcLengthOptions, InverseMethod, Method};
use crate::cli::{spline, usage};
use crate::ease::EaseSpec;
use crate::emit::Timing;
use crate::reparam::{Options, Selector, Siblings, SplineChoice};
use crate::retime::Holds;
use crate::track::Interpolation;
use crate::Targets;

/// `--emit linear|cubic`.
#[derive(Clone, Copy, PartialEq)]
enum EmitMode {
    Linear,
    Cubic,
}
crate::names::named!(EmitMode, "emit mode", { Linear => "linear", Cubic => "cubic" });

/// `--loop auto|no`.
#[derive(Clone, Copy, PartialEq)]
enum LoopMode {
    Auto,
    No,
}
crate::names::named!(LoopMode, "loop mode", { Auto => "auto", No => "no" });

/// The names `--target` takes.
const TARGETS: [&str; 8] = [
    "linear-speed",
    "cubic-speed",
    "keys-off",
    "ease-err",
    "accept-within",
    "accept-gain",
    "jitter-steps",
    "path-dev-warn",
];

/// The targets of `--target NAME=VALUE` flags over the defaults, or the
/// usage error that names the flag.
fn targets(flags: &[String]) -> Result<Targets, String> {
    let mut t = Targets::default();
    for flag in flags {
        let Some((name, value)) = flag.split_once('=') else {
            return Err(format!(
                "--target {flag}: expected NAME=VALUE (e.g. linear-speed=1e-5)"
            ));
        };
        let v: f64 = value
            .trim()
            .parse()
            .ok()
            .filter(|v: &f64| v.is_finite() && *v > 0.0)
            .ok_or_else(|| format!("--target {flag}: the value must be a positive number"))?;
        let slot = match name.trim() {
            "linear-speed" => &mut t.linear_speed,
            "cubic-speed" => &mut t.cubic_speed,
            "keys-off" => &mut t.keys_off,
            "ease-err" => &mut t.ease_err,
            "accept-within" => &mut t.accept_within,
            "accept-gain" if v >= 1.0 => &mut t.accept_gain,
            "accept-gain" => {
                return Err(format!("--target {flag}: accept-gain must be at least 1"))
            }
            "jitter-steps" => &mut t.jitter_steps,
            "path-dev-warn" => &mut t.path_dev_warn,
            other => return Err(usage::unknown("--target", other, &TARGETS)),
        };
        *slot = v;
    }
    Ok(t)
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
        emit: match usage::pick("--emit", &args.emit, EmitMode::NAMES)? {
            EmitMode::Linear => Interpolation::Linear,
            EmitMode::Cubic => Interpolation::CubicSpline,
        },
        arc_length,
        siblings: usage::pick("--siblings", &args.siblings, Siblings::NAMES)?,
        loops: usage::pick::<LoopMode>("--loop", &args.loops, LoopMode::NAMES)? == LoopMode::Auto,
        holds: usage::pick("--holds", &args.holds, Holds::NAMES)?,
        nodes: args.node.iter().map(|s| Selector::parse(s)).collect(),
        animations: args.animation.iter().map(|s| Selector::parse(s)).collect(),
        joints: args.joints,
        strict: args.strict,
        max_keys: args.max_keys,
        targets: targets(&args.target)?,
        speed: positive("--speed", args.speed)?,
        duration: positive("--duration", args.duration)?,
        ..super::motion::motion(args)?
    })
}

/// The value of `flag`, checked to be a positive, finite number.
fn positive(flag: &str, value: Option<f64>) -> Result<Option<f64>, String> {
    match value {
        Some(v) if !(v.is_finite() && v > 0.0) => {
            Err(format!("{flag} {v}: must be a positive number"))
        }
        v => Ok(v),
    }
}
