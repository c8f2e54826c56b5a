//! `gltf-pace reparam`: raw flags → validated [`Options`] → the library,
//! one file at a time or a batch in parallel.

use crate::arclen::{ArcLengthOptions, InverseMethod, Method};
use crate::emit::Timing;
use crate::gltf_io::{Asset, SaveOptions};
use crate::reparam::{reparam, ChannelReport, Options, Selector, Siblings, SplineChoice, Status};
use crate::retime::Holds;
use crate::track::Interpolation;
use crate::Targets;
use anyhow::Context as _;
use serde::Serialize;
use std::io::IsTerminal as _;
use std::path::{Path, PathBuf};

use super::jobs::{self, Job};
use super::render;
use super::usage;
use std::process::ExitCode;

/// Arguments of `gltf-pace reparam` (the README's command-line reference).
#[derive(Debug, clap::Args)]
pub struct ReparamArgs {
    /// Input .gltf/.glb files, folders (walked into their subfolders), or -
    /// for standard input.
    #[arg(required = true)]
    pub input: Vec<PathBuf>,
    /// Output file (one input only): .glb writes a GLB, .gltf JSON that
    /// keeps the input's buffers (data URIs or .bin); - writes a GLB (with
    /// --embed, .gltf JSON) to standard output.
    #[arg(short = 'o', long = "output", conflicts_with_all = ["out_dir", "in_place"])]
    pub output: Option<PathBuf>,
    /// Output folder: each input is written there under its own file name,
    /// and a folder's files under their paths relative to it.
    #[arg(long = "out-dir", conflicts_with = "in_place")]
    pub out_dir: Option<PathBuf>,
    /// Write each result over its input (crash-safe: the new .bin gets a
    /// new name, the old one is removed once nothing references it).
    #[arg(long = "in-place")]
    pub in_place: bool,
    #[command(flatten)]
    pub buffers: super::BufferArgs,
    /// Spline family: auto | linear | hermite | catmull-rom | centripetal |
    /// chordal | cardinal | tcb | four-point | blended-parabolas | bezier |
    /// bspline | natural.
    #[arg(long, default_value = "auto")]
    pub spline: String,
    /// Tension for cardinal and tcb.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub tension: f64,
    /// Continuity for tcb.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub continuity: f64,
    /// Bias for tcb.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub bias: f64,
    /// Distance-time function (`gltf-pace eases` lists the names).
    #[arg(long, default_value = "constant")]
    pub ease: String,
    /// Accept eases that back up along the path (back, elastic, bounce).
    #[arg(long = "allow-backtrack")]
    pub allow_backtrack: bool,
    /// Output keys per second [default: 30, raised to 60, 120 or 240 on a
    /// LINEAR channel that misses a target at 30 where more keys can help,
    /// lowered to 20, 15 or 10 where fewer keys lower the f32 floor].
    #[arg(long, conflicts_with = "samples", allow_negative_numbers = true)]
    pub fps: Option<f64>,
    /// Output key count per channel, evenly spaced (instead of --fps).
    #[arg(long)]
    pub samples: Option<usize>,
    /// Fewest keys that keep the played path within D of the fitted
    /// curve: D in the node's own units, or P% of the path's bounding-box
    /// diagonal (instead of --fps).
    #[arg(long, value_name = "D|P%", conflicts_with_all = ["fps", "samples"], allow_negative_numbers = true)]
    pub tolerance: Option<String>,
    /// Scene units per second: the moving part takes length / V, holds
    /// keep their durations, the path keeps its start time (and the clip
    /// its other channels' times).
    #[arg(long, value_name = "V", conflicts_with_all = ["duration", "samples"], allow_negative_numbers = true)]
    pub speed: Option<f64>,
    /// Seconds the path takes, holds included: the moving part takes T
    /// less the holds (instead of --speed).
    #[arg(
        long,
        value_name = "T",
        conflicts_with = "samples",
        allow_negative_numbers = true
    )]
    pub duration: Option<f64>,
    /// Write the node's rotation so that it looks along its direction of
    /// travel: its rotation channel is replaced, or one is made.
    #[arg(long)]
    pub orient: bool,
    /// With --orient, the node's axis that looks along the travel: +X |
    /// -X | +Y | -Y | +Z | -Z [default: -Z, where cameras and lights look].
    #[arg(
        long,
        value_name = "AXIS",
        requires = "orient",
        allow_hyphen_values = true
    )]
    pub forward: Option<String>,
    /// With --orient, the node's axis kept toward the same axis of its
    /// parent's space, so it does not roll [default: +Y].
    #[arg(
        long,
        value_name = "AXIS",
        requires = "orient",
        allow_hyphen_values = true
    )]
    pub up: Option<String>,
    /// With --orient, roll into turns: K degrees per unit of signed
    /// curvature (1 / turn radius in scene units) [default: 0].
    #[arg(
        long,
        value_name = "K",
        requires = "orient",
        allow_negative_numbers = true
    )]
    pub bank: Option<f64>,
    /// Where speed is constant for a node whose ancestors are animated in
    /// the same animation: local (its parent's space) | world (their
    /// played motion composed).
    #[arg(long, default_value = "local")]
    pub space: String,
    /// Output interpolation: linear | cubic.
    #[arg(long, default_value = "linear")]
    pub emit: String,
    /// Arc-length method: gauss | adaptive-gauss | simpson | adaptive-simpson |
    /// trapezoid | table | adaptive-table.
    #[arg(long = "arc-length", default_value = "adaptive-gauss")]
    pub arc_length: String,
    /// Inverse arc-length method: newton | table.
    #[arg(long, default_value = "newton")]
    pub inverse: String,
    /// The node's other channels: warp | keep.
    #[arg(long, default_value = "warp")]
    pub siblings: String,
    /// Zero-length stretches: keep | drop.
    #[arg(long, default_value = "keep")]
    pub holds: String,
    /// A path whose last key is its first: auto (fitted as a closed loop,
    /// seamless when looped) | no (fitted open).
    #[arg(long = "loop", default_value = "auto")]
    pub loops: String,
    /// Only this node (name or index); repeatable.
    #[arg(long)]
    pub node: Vec<String>,
    /// Only this animation (name or index); repeatable.
    #[arg(long)]
    pub animation: Vec<String>,
    /// Re-time skin joints and nodes inside a joint hierarchy too (left by
    /// default, so skeletons stay in step).
    #[arg(long)]
    pub joints: bool,
    /// A fault confined to one channel fails the file (exit 1, nothing
    /// written) instead of leaving that channel with a warning.
    #[arg(long)]
    pub strict: bool,
    /// Most keys one channel may be given; a channel that would take more
    /// (a clip spanning years at --fps) is left, as a fault.
    #[arg(long = "max-keys", default_value_t = crate::reparam::DEFAULT_MAX_KEYS)]
    pub max_keys: usize,
    /// A quality target, NAME=VALUE (repeatable): linear-speed (1e-4),
    /// cubic-speed (3e-4), keys-off (1e-4), ease-err (1e-3), accept-within
    /// (1e-3), accept-gain (100), jitter-steps (1024), path-dev-warn (2e-2).
    #[arg(long = "target", value_name = "NAME=VALUE")]
    pub target: Vec<String>,
    /// Write a JSON report here.
    #[arg(long)]
    pub report: Option<PathBuf>,
    /// Write the plots page of the run here: speed before and after,
    /// distance against the ease, the path with its keys (one
    /// self-contained .html file).
    #[arg(long)]
    pub html: Option<PathBuf>,
    /// Compute and report, write no asset.
    #[arg(long = "dry-run")]
    pub dry_run: bool,
    /// Files processed at once (capped at the number of inputs and at four
    /// per core; 0 or absent: two per core, so that reading and writing
    /// overlap the computing). The computing, the channels inside a file
    /// included, runs on one worker per core either way.
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Print only errors.
    #[arg(short, long)]
    pub quiet: bool,
    /// Print every channel.
    #[arg(short, long)]
    pub verbose: bool,
    /// Exit 1 when a re-timed channel misses a target (speed, keys_off,
    /// ease_err): a gate for continuous integration on an asset repository.
    #[arg(long = "fail-on-miss")]
    pub fail_on_miss: bool,
}

/// A usage error: exit status 2, nothing processed.
fn usage(msg: impl std::fmt::Display) -> anyhow::Result<ExitCode> {
    eprintln!("error: {msg}");
    Ok(ExitCode::from(super::EXIT_USAGE))
}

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

/// The flags checked and turned into the library's [`Options`], or the
/// usage error that names the flag.
pub(super) fn options(args: &ReparamArgs) -> Result<Options, String> {
    let spline = if args.spline == "auto" {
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
        SplineChoice::Auto
    } else {
        SplineChoice::Kind(super::spline::kind(
            &args.spline,
            args.tension,
            args.continuity,
            args.bias,
        )?)
    };
    let ease =
        crate::ease::EaseSpec::parse(&args.ease).map_err(|e| usage::ease_error(e, &args.ease))?;
    // eases that need no key profile can be checked now, before any file is read
    if !ease.needs_keys() {
        ease.build(None, args.allow_backtrack)
            .map_err(|e| usage::ease_error(e, &args.ease))?;
    }
    if args.max_keys < 2 {
        return Err(format!(
            "--max-keys {}: must be at least 2 (a channel that moves has two keys)",
            args.max_keys
        ));
    }
    let timing = match (args.fps, args.samples) {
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
    };
    let methods = Method::ALL.map(Method::name);
    let method: Method = usage::pick("--arc-length", &args.arc_length, &methods)?;
    let inverses = InverseMethod::ALL.map(InverseMethod::name);
    let inverse: InverseMethod = usage::pick("--inverse", &args.inverse, &inverses)?;
    Ok(Options {
        spline,
        ease,
        allow_backtrack: args.allow_backtrack,
        timing,
        emit: match usage::pick("--emit", &args.emit, EmitMode::NAMES)? {
            EmitMode::Linear => Interpolation::Linear,
            EmitMode::Cubic => Interpolation::CubicSpline,
        },
        arc_length: ArcLengthOptions {
            method,
            inverse,
            ..ArcLengthOptions::default()
        },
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
        world_space: usage::pick::<SpaceMode>("--space", &args.space, SpaceMode::NAMES)?
            == SpaceMode::World,
        ..orientation(args)?
    })
}

/// `--space local|world`.
#[derive(Clone, Copy, PartialEq)]
enum SpaceMode {
    Local,
    World,
}
crate::names::named!(SpaceMode, "space", { Local => "local", World => "world" });

/// The `--orient` flags checked, as the options they set (the rest
/// default).
fn orientation(args: &ReparamArgs) -> Result<Options, String> {
    let defaults = Options::default();
    if !args.orient {
        return Ok(defaults);
    }
    if args.siblings == "keep" {
        return Err("--orient writes the node's rotation channel, which --siblings keep would leave: give one or the other".into());
    }
    let forward = match &args.forward {
        Some(a) => axis("--forward", a)?,
        None => defaults.forward,
    };
    let up = match &args.up {
        Some(a) => axis("--up", a)?,
        None => defaults.up,
    };
    if forward.iter().zip(&up).any(|(f, u)| f * u != 0.0) {
        return Err(format!(
            "--forward {} and --up {}: the axes must differ (not one axis either way)",
            args.forward.as_deref().unwrap_or("-Z"),
            args.up.as_deref().unwrap_or("+Y")
        ));
    }
    let bank = args.bank.unwrap_or(0.0);
    if !bank.is_finite() {
        return Err(format!("--bank {bank}: must be a finite number"));
    }
    Ok(Options {
        orient: true,
        forward,
        up,
        bank,
        ..defaults
    })
}

/// `--forward` / `--up`: ±X, ±Y or ±Z (a bare letter is +).
fn axis(flag: &str, text: &str) -> Result<[f64; 3], String> {
    let t = text.trim().to_ascii_lowercase();
    let (sign, letter) = match t.strip_prefix('-') {
        Some(l) => (-1.0, l),
        None => (1.0, t.strip_prefix('+').unwrap_or(&t)),
    };
    let unit = match letter {
        "x" => [1.0, 0.0, 0.0],
        "y" => [0.0, 1.0, 0.0],
        "z" => [0.0, 0.0, 1.0],
        _ => return Err(format!("{flag} {text}: expected one of +X -X +Y -Y +Z -Z")),
    };
    Ok(unit.map(|c| sign * c))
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

/// What became of one input: the `--report` entry and what the summary
/// says.
#[derive(Debug, Serialize)]
pub(super) struct FileReport {
    pub input: PathBuf,
    pub output: Option<PathBuf>,
    /// `ok`, `error` (exit status 1) or `usage` (exit status 2).
    pub(super) status: &'static str,
    pub(super) error: Option<String>,
    pub warnings: Vec<String>,
    /// Channels outside the translations with a fault, left.
    pub faults: usize,
    /// `--node` / `--animation` selectors that match nothing in this file.
    unmatched: Vec<String>,
    #[serde(serialize_with = "super::render::channels")]
    pub channels: Vec<ChannelReport>,
    /// Its part of the plots page, with `--html`.
    #[serde(skip)]
    html: Option<crate::plot::Section>,
    /// The files it read (canonical paths), for the note on the files of
    /// a folder that no asset uses.
    #[serde(skip)]
    read: Vec<PathBuf>,
    /// The names of its nodes and animations, for a selector that matches
    /// in no file of a batch.
    #[serde(skip)]
    pub(super) names: [Vec<Option<String>>; 2],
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

/// The version of the `--report` JSON's shape: raised when a field changes
/// meaning or goes, not when one is added.
pub(super) const REPORT_SCHEMA: u32 = 1;

/// The names of the file's `key` (`nodes`, `animations`), `None` for one
/// without a name.
fn names(asset: &Asset, key: &str) -> Vec<Option<String>> {
    asset.document()[key]
        .as_array()
        .map(|a| {
            a.iter()
                .map(|n| n["name"].as_str().map(String::from))
                .collect()
        })
        .unwrap_or_default()
}

/// The selectors of `opts` that match no node or animation of `asset`,
/// each with what exists that is closest (for the message).
fn unmatched(asset: &Asset, opts: &Options, args: &ReparamArgs) -> Vec<String> {
    let mut out = Vec::new();
    for (flag, sels, given, (key, one)) in [
        ("--node", &opts.nodes, &args.node, ("nodes", "node")),
        (
            "--animation",
            &opts.animations,
            &args.animation,
            ("animations", "animation"),
        ),
    ] {
        let known = names(asset, key);
        for (sel, text) in sels.iter().zip(given) {
            if (0..known.len()).any(|i| sel.matches(Some(i), known[i].as_deref())) {
                continue;
            }
            let what = match (sel, known.len()) {
                (_, 0) => format!("{flag} {text}: the file has no {key}"),
                (Selector::Index(_), 1) => {
                    format!("{flag} {text}: the file has 1 {one}; its index is 0")
                }
                (Selector::Index(_), n) => {
                    format!(
                        "{flag} {text}: the file has {n} {key}, indices 0 to {}",
                        n - 1
                    )
                }
                (Selector::Name(_), _) => format!(
                    "{flag} {text}: no {one} of that name; {}",
                    nearest(text, &known, (key, one))
                ),
            };
            out.push(what);
        }
    }
    out
}

/// What to suggest for a `name` that matches none of `known` (the names
/// of the file's `key`, one of them a `one`): the closest names, or all
/// of them when few, or where to look.
fn nearest(name: &str, known: &[Option<String>], (key, one): (&str, &str)) -> String {
    let named: Vec<&str> = known.iter().flatten().map(String::as_str).collect();
    let near = usage::closest(name, named.iter().copied());
    if !near.is_empty() {
        return format!("did you mean {}?", usage::one_of(&near));
    }
    let quoted: Vec<String> = named.iter().map(|n| format!("'{n}'")).collect();
    let unnamed = known.len() - named.len();
    match (quoted.len(), unnamed) {
        (0, n) => format!(
            "no {one} has a name; give an index from 0 to {}",
            n.saturating_sub(1)
        ),
        (1, 0) => format!("the only {one} is {}", quoted[0]),
        (2..=8, 0) => format!("the {key} are {}", quoted.join(", ")),
        (1..=8, u) => format!(
            "the {key} are {} and {u} without a name (give an index)",
            quoted.join(", ")
        ),
        (n, _) => format!("none of the {n} names is near it (gltf-pace inspect lists them)"),
    }
}

/// What a done file of a batch says of the selectors: those it did not
/// match, and the names of its nodes and of its animations.
pub(super) type Seen<'a> = (&'a [String], &'a [Vec<Option<String>>; 2]);

/// The selectors that match nothing in any of the `ok` files of a batch,
/// each with the closest names over them all.
pub(super) fn unmatched_everywhere(ok: &[Seen<'_>], args: &ReparamArgs) -> Vec<String> {
    let mut out = Vec::new();
    if ok.is_empty() {
        return out;
    }
    let selectors = args
        .node
        .iter()
        .map(|n| ("--node", n, 0))
        .chain(args.animation.iter().map(|a| ("--animation", a, 1)));
    for (flag, text, which) in selectors {
        let sel = format!("{flag} {text}:");
        if !ok
            .iter()
            .all(|(unmatched, _)| unmatched.iter().any(|u| u.starts_with(&sel)))
        {
            continue;
        }
        let (key, one) = [("nodes", "node"), ("animations", "animation")][which];
        let mut all: Vec<Option<String>> = ok
            .iter()
            .flat_map(|(_, names)| names[which].iter().flatten().cloned().map(Some))
            .collect();
        all.sort();
        all.dedup();
        let hint = match Selector::parse(text) {
            Selector::Index(_) => {
                let most = ok.iter().map(|(_, n)| n[which].len()).max().unwrap_or(0);
                format!("no file has more than {}", render::plural(most, one))
            }
            Selector::Name(_) if all.is_empty() => format!("no {one} in them has a name"),
            Selector::Name(_) => nearest(text, &all, (key, one)),
        };
        out.push(format!(
            "{flag} {text} matched nothing in any of the {} files; {hint}",
            ok.len()
        ));
    }
    out
}

/// How one job runs: a dry run, and how its output is saved.
#[derive(Clone, Copy)]
pub(super) struct RunMode {
    pub(super) dry_run: bool,
    pub(super) in_place: bool,
    pub(super) buffers: crate::gltf_io::Buffers,
    /// The only input: a selector matching nothing refuses it before any
    /// work (a usage error, exit 2).
    pub(super) single: bool,
    /// Hand the re-timed asset back ([`run_input`]).
    pub(super) keep: bool,
}

fn run_one(
    job: &Job,
    opts: &Options,
    args: &ReparamArgs,
    mode: RunMode,
    pool: Option<&rayon::ThreadPool>,
) -> FileReport {
    run_input(job, None, opts, args, mode, pool).0
}

/// [`run_one`], the input parsed from `memory` (its bytes, and the folder
/// its relative URIs resolve in) when given; with the re-timed asset when
/// `mode.keep`, and the error behind a failed entry, for the bindings.
pub(super) fn run_input(
    job: &Job,
    memory: Option<(&[u8], Option<&Path>)>,
    opts: &Options,
    args: &ReparamArgs,
    mode: RunMode,
    pool: Option<&rayon::ThreadPool>,
) -> (FileReport, Option<Asset>, Option<anyhow::Error>) {
    let mut unmatched_here = Vec::new();
    let mut read = Vec::new();
    let mut known = [Vec::new(), Vec::new()];
    let mut kept = None;
    let html_here: std::sync::Mutex<Option<crate::plot::Section>> = Default::default();
    let result = (|| -> anyhow::Result<Option<crate::reparam::Report>> {
        let mut asset = match memory {
            Some((bytes, base)) => {
                Asset::from_slice(bytes, base, &job.input.display().to_string())?
            }
            None => super::input::load(&job.input)?,
        };
        read.clone_from(&asset.input_files);
        known = [names(&asset, "nodes"), names(&asset, "animations")];
        unmatched_here = unmatched(&asset, opts, args);
        if mode.single && !unmatched_here.is_empty() {
            return Ok(None);
        }
        let original = args.html.is_some().then(|| asset.clone());
        let mut report = match pool {
            Some(pool) => pool.install(|| reparam(&mut asset, opts))?,
            None => reparam(&mut asset, opts)?,
        };
        if let Some(before) = &original {
            let title = format!(
                "{} → {}",
                job.input.display(),
                job.output
                    .as_ref()
                    .map_or("(not written)".into(), |o| o.display().to_string())
            );
            let ease = opts.ease.build(None, true).ok();
            let warnings = (&report.warnings[..], ease.as_ref());
            let sec = super::html::section(title, (before, &asset), &report.channels, warnings)?;
            *html_here.lock().expect("html slot") = Some(sec);
        }
        if let (false, Some(out)) = (mode.dry_run, &job.output) {
            if out.as_os_str() == jobs::STDIO {
                use std::io::Write as _;
                // a GLB, or with --embed a .gltf with data URIs
                let bytes = asset.to_bytes(!mode.buffers_embed())?;
                let mut stdout = std::io::stdout().lock();
                stdout
                    .write_all(&bytes)
                    .context("cannot write standard output")?;
                stdout.flush().context("cannot write standard output")?;
            } else {
                let save = SaveOptions {
                    buffers: mode.buffers,
                    in_place: mode.in_place,
                };
                let saved = asset.save(out, &save)?;
                report.warnings.extend(saved.warnings);
            }
        }
        kept = mode.keep.then_some(asset);
        Ok(Some(report))
    })();
    let base = FileReport {
        input: job.input.clone(),
        output: None,
        status: "ok",
        error: None,
        warnings: Vec::new(),
        faults: 0,
        unmatched: unmatched_here.clone(),
        channels: Vec::new(),
        html: html_here.into_inner().expect("html slot"),
        read,
        names: known,
    };
    let (result, error) = match result {
        Ok(r) => (Ok(r), None),
        Err(e) => (Err(super::chain(&e)), Some(e)),
    };
    let entry = match result {
        Ok(Some(report)) => FileReport {
            output: if mode.dry_run {
                None
            } else {
                job.output.clone()
            },
            warnings: report.warnings,
            faults: report.faults,
            channels: report.channels,
            ..base
        },
        Ok(None) => FileReport {
            status: "usage",
            error: Some(format!(
                "{}: {}",
                job.input.display(),
                unmatched_here.join("; ")
            )),
            ..base
        },
        Err(text) => FileReport {
            status: "error",
            error: Some(text),
            ..base
        },
    };
    (entry, kept, error)
}

impl RunMode {
    /// True when `--embed` asked for data URIs.
    fn buffers_embed(self) -> bool {
        self.buffers == crate::gltf_io::Buffers::Embed
    }
}

/// Runs `gltf-pace reparam`.
pub fn run(args: ReparamArgs) -> anyhow::Result<ExitCode> {
    let opts = match options(&args) {
        Ok(o) => o,
        Err(e) => return usage(e),
    };
    let outs = jobs::Outputs {
        output: args.output.as_deref(),
        out_dir: args.out_dir.as_deref(),
        in_place: args.in_place,
        dry_run: args.dry_run,
        external: args.buffers.buffers() != crate::gltf_io::Buffers::Embed,
    };
    let mut plan = match jobs::plan(&args.input, &outs) {
        Ok(p) => p,
        Err(e) => return usage(e),
    };
    for (flag, path) in [("--report", &args.report), ("--html", &args.html)] {
        if let Some(r) = path {
            if let Err(e) = jobs::check_report(r, flag) {
                return usage(e);
            }
        }
    }
    let to_stdout = plan
        .jobs
        .iter()
        .any(|j| j.output.as_deref() == Some(Path::new(jobs::STDIO)));
    // the summary goes where the asset does not
    let say = |line: &str| {
        if to_stdout {
            eprintln!("{line}");
        } else {
            say!("{line}");
        }
    };
    if !args.quiet {
        for n in &plan.notes {
            say(&format!("note: {n}"));
        }
        let constant_linear = opts.emit == Interpolation::Linear
            && crate::ease::EaseSpec::parse("constant").ok().as_ref() == Some(&opts.ease);
        if constant_linear && (args.arc_length != "adaptive-gauss" || args.inverse != "newton") {
            say("note: --arc-length and --inverse do not change constant-speed LINEAR output: its keys follow chords, not the measured arc length");
        }
    }
    let jobs = std::mem::take(&mut plan.jobs);
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    // files at once: --jobs, at most one per input and four per core; by
    // default two per core, so one reads or writes while one computes
    let files_at_once = match args.jobs {
        None | Some(0) => 2 * cores,
        Some(n) => n,
    }
    .min(jobs.len())
    .min(4 * cores)
    .max(1);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(cores)
        .build()
        .context("cannot start worker threads")?;
    let show_bar = !args.quiet && jobs.len() > 1 && std::io::stderr().is_terminal();
    let bar = if show_bar {
        indicatif::ProgressBar::new(jobs.len() as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    let mode = RunMode {
        dry_run: args.dry_run,
        in_place: args.in_place,
        buffers: args.buffers.buffers(),
        single: jobs.len() == 1,
        keep: false,
    };
    let next = std::sync::atomic::AtomicUsize::new(0);
    let slots: Vec<std::sync::Mutex<Option<FileReport>>> =
        jobs.iter().map(|_| std::sync::Mutex::new(None)).collect();
    std::thread::scope(|scope| {
        for _ in 0..files_at_once {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                let Some(job) = jobs.get(i) else { break };
                // one file at a time: all of it on the pool (nothing to
                // overlap, and one thread's allocations stay in one arena)
                let r = if files_at_once == 1 {
                    pool.install(|| run_one(job, &opts, &args, mode, None))
                } else {
                    run_one(job, &opts, &args, mode, Some(&pool))
                };
                *slots[i].lock().expect("a report slot") = Some(r);
                bar.inc(1);
            });
        }
    });
    let reports: Vec<FileReport> = slots
        .into_iter()
        .map(|s| {
            s.into_inner()
                .expect("a report slot")
                .expect("every job ran")
        })
        .collect();
    bar.finish_and_clear();
    let mut failed = 0;
    let mut refused = false;
    for r in &reports {
        match (&r.error, r.status) {
            (Some(e), "usage") => {
                refused = true;
                eprintln!("error: {e}");
            }
            (Some(e), _) => {
                failed += 1;
                eprintln!("error: {e}");
            }
            _ if !args.quiet => say(&super::summary::summary(r, args.verbose)),
            _ => {}
        }
    }
    if !args.quiet {
        let used: std::collections::HashSet<PathBuf> = reports
            .iter()
            .flat_map(|r| r.read.iter().cloned())
            .collect();
        for n in jobs::passed_over(&plan.others, &used) {
            say(&format!("note: {n}"));
        }
    }
    // a selector that matched in no file of a batch is a usage error too
    if reports.len() > 1 {
        let ok: Vec<Seen<'_>> = reports
            .iter()
            .filter(|r| r.error.is_none())
            .map(|r| (r.unmatched.as_slice(), &r.names))
            .collect();
        for e in unmatched_everywhere(&ok, &args) {
            refused = true;
            eprintln!("error: {e}");
        }
    }
    let missed: usize = reports
        .iter()
        .flat_map(|r| &r.channels)
        .filter(|c| c.status == Status::Retimed && !c.missed.is_empty())
        .count();
    if args.fail_on_miss && missed > 0 {
        let what = if missed == 1 {
            "1 re-timed channel misses".to_string()
        } else {
            format!("{missed} re-timed channels miss")
        };
        eprintln!("error: {what} a target (--fail-on-miss; -v or --report says which)");
    }
    if let Some(path) = &args.html {
        let sections: Vec<crate::plot::Section> =
            reports.iter().filter_map(|r| r.html.clone()).collect();
        let bytes = super::html::write(path, "gltf-pace reparam", &sections)?;
        if !args.quiet {
            say(&format!(
                "plots: {} ({:.1} MB)",
                path.display(),
                bytes as f64 / 1e6
            ));
        }
    }
    if let Some(path) = &args.report {
        let json = serde_json::json!({
            "schema": REPORT_SCHEMA,
            "files": reports,
            "failed": failed,
        });
        let text = serde_json::to_string_pretty(&json)?;
        std::fs::write(path, text + "\n")
            .with_context(|| format!("cannot write report {}", path.display()))?;
    }
    Ok(if refused {
        ExitCode::from(super::EXIT_USAGE)
    } else if failed > 0 || (args.fail_on_miss && missed > 0) {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}
