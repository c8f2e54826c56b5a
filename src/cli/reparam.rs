//! `gltf-pace reparam`: raw flags → validated [`Options`] → the library,
//! one file at a time or a batch in parallel.

use crate::arclen::{ArcLengthOptions, InverseMethod, Method};
use crate::ease::EaseError;
use crate::emit::{Emit, Timing};
use crate::gltf_io::{Asset, SaveOptions};
use crate::reparam::{
    reparam, ChannelReport, Options, Reason, Selector, Siblings, SplineChoice, Status,
};
use crate::retime::Holds;
use anyhow::Context as _;
use serde::Serialize;
use std::io::IsTerminal as _;
use std::path::{Path, PathBuf};

use super::jobs::{self, Job};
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
    #[arg(long, conflicts_with = "samples")]
    pub fps: Option<f64>,
    /// Output key count per channel, evenly spaced (instead of --fps).
    #[arg(long)]
    pub samples: Option<usize>,
    /// Fewest keys that keep the played path within D of the fitted
    /// curve: D in the node's own units, or P% of the path's bounding-box
    /// diagonal (instead of --fps).
    #[arg(long, value_name = "D|P%", conflicts_with_all = ["fps", "samples"])]
    pub tolerance: Option<String>,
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

/// An `--ease` error as the user's flags name it, with a suggestion for a
/// near-miss name and the flag that accepts an ease that backs up.
fn ease_error(e: EaseError, spec: &str) -> String {
    match &e {
        EaseError::Unknown { .. } => {
            let names = crate::ease::EaseSpec::catalogue();
            let near = super::jobs::closest(spec, names.iter().map(|(n, _)| n.as_str()));
            match near.first() {
                Some(n) => format!(
                    "--ease {spec}: unknown ease; did you mean {n}? (gltf-pace eases lists them)"
                ),
                None => format!("--ease: {e}"),
            }
        }
        EaseError::BacksUp { .. } => {
            let text = e.to_string();
            let first = text.lines().next().unwrap_or_default();
            let first = first.replace(" (allow backtracking to accept it)", "");
            format!("--ease {spec}: {first}; --allow-backtrack accepts it")
        }
        _ => format!("--ease: {e}"),
    }
}

/// The validated options of `args`, or the usage error in the words the
/// command line prints.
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
    let ease = crate::ease::EaseSpec::parse(&args.ease).map_err(|e| ease_error(e, &args.ease))?;
    // eases that need no key profile can be checked now, before any file is read
    if !ease.needs_keys() {
        ease.build(None, args.allow_backtrack)
            .map_err(|e| ease_error(e, &args.ease))?;
    }
    let timing = match (args.fps, args.samples) {
        _ if args.tolerance.is_some() => tolerance(args.tolerance.as_deref().unwrap_or_default())?,
        (Some(f), _) if !(f.is_finite() && f > 0.0 && f <= 10_000.0) => {
            return Err(format!("--fps must be a number in (0, 10000], got {f}"))
        }
        (Some(f), _) => Timing::Fps(f),
        (_, Some(n)) if n < 2 => return Err(format!("--samples must be at least 2, got {n}")),
        (_, Some(n)) if n > args.max_keys => {
            return Err(format!(
                "--samples {n} is more than --max-keys {} allows per channel",
                args.max_keys
            ))
        }
        (_, Some(n)) => Timing::Samples(n),
        _ => Timing::default(),
    };
    let method: Method = args
        .arc_length
        .parse()
        .map_err(|e| format!("--arc-length: {e}"))?;
    let inverse: InverseMethod = args
        .inverse
        .parse()
        .map_err(|e| format!("--inverse: {e}"))?;
    Ok(Options {
        spline,
        ease,
        allow_backtrack: args.allow_backtrack,
        timing,
        emit: args
            .emit
            .parse::<Emit>()
            .map_err(|e| format!("--emit: {e}"))?,
        arc_length: ArcLengthOptions {
            method,
            inverse,
            ..ArcLengthOptions::default()
        },
        siblings: args
            .siblings
            .parse::<Siblings>()
            .map_err(|e| format!("--siblings: {e}"))?,
        holds: args
            .holds
            .parse::<Holds>()
            .map_err(|e| format!("--holds: {e}"))?,
        nodes: args.node.iter().map(|s| Selector::parse(s)).collect(),
        animations: args.animation.iter().map(|s| Selector::parse(s)).collect(),
        joints: args.joints,
        strict: args.strict,
        max_keys: args.max_keys,
    })
}

/// One input's entry in `--report`.
#[derive(Debug, Serialize)]
pub(super) struct FileReport {
    pub(super) input: PathBuf,
    pub(super) output: Option<PathBuf>,
    /// `ok`, `error` (exit status 1) or `usage` (exit status 2).
    pub(super) status: &'static str,
    pub(super) error: Option<String>,
    warnings: Vec<String>,
    faults: usize,
    /// `--node` / `--animation` selectors that match nothing in this file.
    unmatched: Vec<String>,
    #[serde(serialize_with = "super::render::channels")]
    channels: Vec<ChannelReport>,
    /// Its part of the plots page, with `--html`.
    #[serde(skip)]
    html: Option<crate::plot::Section>,
}

/// `--tolerance D` (scene units) or `--tolerance P%` (of the path's size).
fn tolerance(text: &str) -> Result<Timing, String> {
    let bad =
        || format!("--tolerance must be a positive number or a percentage in (0, 100], got {text}");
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

/// The largest input read from standard input (GLB frames at most
/// 4 GiB; a pipe can be endless).
const STDIN_LIMIT: u64 = 4 << 30;

/// Loads a job's input: a file, or standard input (`-`; only data URIs
/// and a GLB's own chunk resolve then).
fn load(input: &Path) -> anyhow::Result<Asset> {
    if input.as_os_str() != jobs::STDIO {
        return Ok(Asset::load(input)?);
    }
    use std::io::Read as _;
    let mut bytes = Vec::new();
    std::io::stdin()
        .take(STDIN_LIMIT + 1)
        .read_to_end(&mut bytes)
        .context("cannot read standard input")?;
    anyhow::ensure!(
        bytes.len() as u64 <= STDIN_LIMIT,
        "standard input: more than 4 GiB"
    );
    Ok(Asset::from_slice(&bytes, None, "<stdin>")?)
}

/// The selectors of `opts` that match no node or animation of `asset`,
/// each with what exists that is closest (for the message).
fn unmatched(asset: &Asset, opts: &Options, args: &ReparamArgs) -> Vec<String> {
    let names = |key: &str| -> Vec<String> {
        asset.document()[key]
            .as_array()
            .map(|a| {
                a.iter()
                    .map(|n| n["name"].as_str().unwrap_or("").to_string())
                    .collect()
            })
            .unwrap_or_default()
    };
    let mut out = Vec::new();
    for (flag, sels, given, key) in [
        ("--node", &opts.nodes, &args.node, "nodes"),
        (
            "--animation",
            &opts.animations,
            &args.animation,
            "animations",
        ),
    ] {
        let known = names(key);
        for (sel, text) in sels.iter().zip(given) {
            if (0..known.len()).any(|i| sel.matches(Some(i), Some(known[i].as_str()))) {
                continue;
            }
            let what = if let Selector::Index(i) = sel {
                format!("{flag} {i}: there are {} {key}", known.len())
            } else {
                let near = jobs::closest(
                    text,
                    known.iter().map(String::as_str).filter(|n| !n.is_empty()),
                );
                if near.is_empty() {
                    format!("{flag} {text}: no {} of that name", &key[..key.len() - 1])
                } else {
                    format!(
                        "{flag} {text}: no {} of that name (closest: {})",
                        &key[..key.len() - 1],
                        near.join(", ")
                    )
                }
            };
            out.push(what);
        }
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
    let mut kept = None;
    let html_here: std::sync::Mutex<Option<crate::plot::Section>> = Default::default();
    let result = (|| -> anyhow::Result<Option<crate::reparam::Report>> {
        let mut asset = match memory {
            Some((bytes, base)) => {
                Asset::from_slice(bytes, base, &job.input.display().to_string())?
            }
            None => load(&job.input)?,
        };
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

fn fmt_opt(x: Option<f64>) -> String {
    x.map_or("-".into(), |v| format!("{v:.2e}"))
}

/// The largest of `f` over the re-timed channels of `r`.
fn worst(r: &FileReport, f: impl Fn(&ChannelReport) -> Option<f64>) -> Option<f64> {
    r.channels
        .iter()
        .filter(|c| c.status == Status::Retimed)
        .filter_map(f)
        .reduce(f64::max)
}

/// `what of node 'name'` for messages.
fn channel_name(c: &ChannelReport) -> String {
    match (&c.node_name, c.node) {
        (Some(n), _) => format!("{} (node '{n}')", c.place()),
        (None, Some(n)) => format!("{} (node {n})", c.place()),
        _ => c.place(),
    }
}

/// The one-line summary of a file, then its warnings (and with `verbose`
/// a line per channel).
pub(super) fn summary(r: &FileReport, verbose: bool) -> String {
    let count = |s: Status| r.channels.iter().filter(|c| c.status == s).count();
    let (retimed, left, warped) = (
        count(Status::Retimed),
        count(Status::Left),
        count(Status::Warped),
    );
    let mut reasons: std::collections::BTreeMap<Reason, usize> = Default::default();
    for c in r.channels.iter().filter(|c| c.status == Status::Left) {
        if let Some(reason) = c.reason {
            *reasons.entry(reason).or_default() += 1;
        }
    }
    let by_reason = reasons
        .iter()
        .map(|(k, n)| format!("{} {n}", k.as_str()))
        .collect::<Vec<_>>()
        .join(", ");
    let mut s = format!(
        "{} -> {}: {retimed} of {} translation channels re-timed",
        r.input.display(),
        r.output
            .as_ref()
            .map_or("(not written)".into(), |o| o.display().to_string()),
        r.channels.len(),
    );
    if left > 0 {
        s.push_str(&format!(", {left} left ({by_reason})"));
    }
    if warped > 0 {
        s.push_str(&format!(", {warped} moved with an ancestor"));
    }
    let eased = r
        .channels
        .iter()
        .any(|c| c.status == Status::Retimed && c.ease.as_deref().is_some_and(|e| e != "constant"));
    if retimed > 0 {
        if eased {
            s.push_str(&format!(
                "; ease_err {} (input {})",
                fmt_opt(worst(r, |c| c.ease_err)),
                fmt_opt(worst(r, |c| c.ease_err_before))
            ));
        } else {
            s.push_str(&format!(
                "; speed_dev while moving {} (input {})",
                fmt_opt(worst(r, |c| c.moving_speed_dev_after)),
                fmt_opt(worst(r, |c| c.moving_speed_dev_before))
            ));
        }
        let held = worst(r, |c| c.hold_time).unwrap_or(0.0);
        if held >= 1e-3 {
            s.push_str(&format!(", holds kept (up to {held:.3} s)"));
        }
        let done = r.channels.iter().filter(|c| c.status == Status::Retimed);
        let (ki, ko, bi, bo) = done.fold((0, 0, 0, 0), |(ki, ko, bi, bo), c| {
            (
                ki + c.keys_in,
                ko + c.keys_out,
                bi + c.bytes_in,
                bo + c.bytes_out,
            )
        });
        s.push_str(&format!("; keys {ki} -> {ko} ({bi} -> {bo} bytes)"));
        if let Some(err) = worst(r, |c| c.path_err) {
            let bound = r
                .channels
                .iter()
                .filter_map(|c| c.tolerance)
                .fold(f64::INFINITY, f64::min);
            s.push_str(&format!(", path_err {err:.3e} (bound {bound:.3e})"));
        }
    }
    if r.faults > 0 {
        s.push_str(&format!(
            "; {} channel(s) with a fault left as they are",
            r.faults
        ));
    }
    let too_long = r
        .channels
        .iter()
        .filter(|c| c.hint == Some(crate::reparam::Hint::MaxKeys))
        .count();
    if too_long > 0 {
        s.push_str(&format!(
            "\n  note: {too_long} channel(s) need more keys than --max-keys allows; a higher --max-keys re-times them"
        ));
    }
    if verbose {
        for c in &r.channels {
            s.push_str(&format!(
                "\n  {} {}: {}{} keys {} -> {} ({} -> {} bytes), length {}, speed_dev while moving {} -> {} (holds {} s), keys_off {}, path_dev {}{}, ease_err {} -> {}{}",
                c.place(),
                c.node_name.as_deref().map_or_else(|| format!("node {}", c.node.map_or("-".into(), |n| n.to_string())), |n| format!("node '{n}'")),
                c.status.as_str(),
                c.reason.map_or(String::new(), |r| format!(" ({})", r.as_str())),
                c.keys_in,
                c.keys_out,
                c.bytes_in,
                c.bytes_out,
                fmt_opt(c.length),
                fmt_opt(c.moving_speed_dev_before),
                fmt_opt(c.moving_speed_dev_after),
                c.hold_time.map_or("-".into(), |h| format!("{h:.3}")),
                fmt_opt(c.keys_off),
                fmt_opt(c.path_dev),
                c.path_err.map_or(String::new(), |e| format!(", path_err {e:.3e}")),
                fmt_opt(c.ease_err_before),
                fmt_opt(c.ease_err),
                {
                    let said = [super::render::notes(c), super::render::missed(c)].concat();
                    if said.is_empty() {
                        String::new()
                    } else {
                        format!(" ({})", said.join("; "))
                    }
                }
            ));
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
        }
    } else {
        let missed = r.channels.iter().filter(|c| !c.missed.is_empty()).count();
        if missed > 0 {
            s.push_str(&format!(
                "\n  note: {missed} of {retimed} re-timed channels miss a target (-v or --report says which and why)"
            ));
        }
    }
    for c in r.channels.iter().filter(|c| c.status == Status::Retimed) {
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
    let plan = match jobs::plan(&args.input, &outs) {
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
            println!("{line}");
        }
    };
    if !args.quiet {
        for n in &plan.notes {
            say(&format!("note: {n}"));
        }
        let constant_linear = opts.emit == Emit::Linear
            && crate::ease::EaseSpec::parse("constant").ok().as_ref() == Some(&opts.ease);
        if constant_linear && (args.arc_length != "adaptive-gauss" || args.inverse != "newton") {
            say("note: --arc-length and --inverse do not change constant-speed LINEAR output: its keys follow chords, not the measured arc length");
        }
    }
    let jobs = plan.jobs;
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
            _ if !args.quiet => say(&summary(r, args.verbose)),
            _ => {}
        }
    }
    // a selector that matched in no file of a batch is a usage error too
    let given = args.node.len() + args.animation.len();
    if reports.len() > 1 && given > 0 {
        let ok: Vec<&FileReport> = reports.iter().filter(|r| r.error.is_none()).collect();
        let mut everywhere: Vec<String> = Vec::new();
        for sel in args
            .node
            .iter()
            .map(|n| format!("--node {n}:"))
            .chain(args.animation.iter().map(|a| format!("--animation {a}:")))
        {
            if !ok.is_empty()
                && ok
                    .iter()
                    .all(|r| r.unmatched.iter().any(|u| u.starts_with(&sel)))
            {
                everywhere.push(sel.trim_end_matches(':').to_string());
            }
        }
        if !everywhere.is_empty() {
            refused = true;
            eprintln!(
                "error: {} matched nothing in any of the {} files",
                everywhere.join(", "),
                ok.len()
            );
        }
    }
    let missed: usize = reports
        .iter()
        .flat_map(|r| &r.channels)
        .filter(|c| c.status == Status::Retimed && !c.missed.is_empty())
        .count();
    if args.fail_on_miss && missed > 0 {
        eprintln!("error: {missed} re-timed channel(s) miss a target (--fail-on-miss; -v or --report says which)");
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
