//! `gltf-pace reparam`: raw flags → validated [`Options`] → the library,
//! one file at a time or a batch in parallel.

use anyhow::Context as _;
use gltf_pace::arclen::{ArcLengthOptions, InverseMethod, Method};
use gltf_pace::curve::SplineKind;
use gltf_pace::emit::{Emit, Timing};
use gltf_pace::gltf_io::{Asset, SaveOptions};
use gltf_pace::reparam::{
    reparam, ChannelReport, Options, Reason, Selector, Siblings, SplineChoice, Status,
    PATH_DEV_WARN,
};
use gltf_pace::retime::Holds;
use serde::Serialize;
use std::io::IsTerminal as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Arguments of `gltf-pace reparam` (shared/DESIGN.md "Command-line contract").
#[derive(Debug, clap::Args)]
pub struct ReparamArgs {
    /// Input .gltf/.glb files, or folders (every .gltf/.glb directly inside).
    #[arg(required = true)]
    pub input: Vec<PathBuf>,
    /// Output file (one input only); .glb writes GLB, .gltf writes JSON + .bin.
    #[arg(short = 'o', long = "output", conflicts_with_all = ["out_dir", "in_place"])]
    pub output: Option<PathBuf>,
    /// Output folder: each input is written there under its own file name.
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
    /// Output keys per second.
    #[arg(long, conflicts_with = "samples")]
    pub fps: Option<f64>,
    /// Output key count (evenly spaced).
    #[arg(long)]
    pub samples: Option<usize>,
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
    #[arg(long = "max-keys", default_value_t = gltf_pace::reparam::DEFAULT_MAX_KEYS)]
    pub max_keys: usize,
    /// Write a JSON report here.
    #[arg(long)]
    pub report: Option<PathBuf>,
    /// Compute and report, write no asset.
    #[arg(long = "dry-run")]
    pub dry_run: bool,
    /// Files processed at once (capped at the number of inputs and at four
    /// per core; 0 or absent: one per core). The channels inside a file
    /// run on one worker per core either way.
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Print only errors.
    #[arg(short, long)]
    pub quiet: bool,
    /// Print every channel.
    #[arg(short, long)]
    pub verbose: bool,
}

/// A usage error: exit status 2, nothing processed.
fn usage(msg: impl std::fmt::Display) -> anyhow::Result<ExitCode> {
    eprintln!("error: {msg}");
    Ok(ExitCode::from(super::EXIT_USAGE))
}

/// Where each input goes.
struct Job {
    input: PathBuf,
    output: Option<PathBuf>,
}

fn options(args: &ReparamArgs) -> Result<Options, String> {
    let spline = if args.spline == "auto" {
        SplineChoice::Auto
    } else {
        SplineChoice::Kind(
            SplineKind::from_cli(&args.spline, args.tension, args.continuity, args.bias)
                .map_err(|e| format!("--spline: {e}"))?,
        )
    };
    let ease = gltf_pace::ease::parse(&args.ease).map_err(|e| format!("--ease: {e}"))?;
    // eases that need no key profile can be checked now, before any file is read
    if !ease.needs_keys() {
        ease.build(None, args.allow_backtrack)
            .map_err(|e| format!("--ease: {e}"))?;
    }
    let timing = match (args.fps, args.samples) {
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

fn is_gltf(p: &Path) -> bool {
    matches!(
        p.extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref(),
        Some("gltf" | "glb")
    )
}

fn jobs(args: &ReparamArgs) -> Result<Vec<Job>, String> {
    let mut inputs = Vec::new();
    for p in &args.input {
        if p.is_dir() {
            let mut found: Vec<PathBuf> = std::fs::read_dir(p)
                .map_err(|e| format!("{}: {e}", p.display()))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|f| f.is_file() && is_gltf(f))
                .collect();
            found.sort();
            inputs.extend(found);
        } else {
            inputs.push(p.clone());
        }
    }
    if inputs.is_empty() {
        return Err("no .gltf or .glb input found".into());
    }
    let dirs_given = args.input.iter().any(|p| p.is_dir());
    let out = |input: &Path| -> Result<Option<PathBuf>, String> {
        if args.dry_run && args.output.is_none() && args.out_dir.is_none() {
            return Ok(None);
        }
        if args.in_place {
            return Ok(Some(input.to_path_buf()));
        }
        if let Some(o) = &args.output {
            return Ok(Some(o.clone()));
        }
        if let Some(d) = &args.out_dir {
            let name = input
                .file_name()
                .ok_or_else(|| format!("{}: not a file", input.display()))?;
            return Ok(Some(d.join(name)));
        }
        Err("give -o OUTPUT, --out-dir DIR or --in-place".into())
    };
    if args.output.is_some() && (inputs.len() > 1 || dirs_given) {
        return Err("-o takes one input; use --out-dir DIR for several".into());
    }
    inputs
        .into_iter()
        .map(|input| {
            let output = out(&input)?;
            Ok(Job { input, output })
        })
        .collect()
}

#[derive(Debug, Serialize)]
struct FileReport {
    input: PathBuf,
    output: Option<PathBuf>,
    status: &'static str,
    error: Option<String>,
    warnings: Vec<String>,
    faults: usize,
    channels: Vec<ChannelReport>,
}

fn run_one(
    job: &Job,
    opts: &Options,
    dry_run: bool,
    (in_place, buffers): (bool, gltf_pace::gltf_io::Buffers),
) -> FileReport {
    let result = (|| -> anyhow::Result<gltf_pace::reparam::Report> {
        let mut asset = Asset::load(&job.input)?;
        let mut report = reparam(&mut asset, opts)?;
        if let (false, Some(out)) = (dry_run, &job.output) {
            if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
                std::fs::create_dir_all(dir)
                    .with_context(|| format!("cannot create {}", dir.display()))?;
            }
            let saved = asset.save(out, &SaveOptions { buffers, in_place })?;
            report.warnings.extend(saved.warnings);
        }
        Ok(report)
    })();
    match result {
        Ok(report) => FileReport {
            input: job.input.clone(),
            output: if dry_run { None } else { job.output.clone() },
            status: "ok",
            error: None,
            warnings: report.warnings,
            faults: report.faults,
            channels: report.channels,
        },
        Err(e) => FileReport {
            input: job.input.clone(),
            output: None,
            status: "error",
            error: Some(format!("{e:#}")),
            warnings: Vec::new(),
            faults: 0,
            channels: Vec::new(),
        },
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
fn summary(r: &FileReport, verbose: bool) -> String {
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
    }
    if r.faults > 0 {
        s.push_str(&format!(
            "; {} channel(s) with a fault left as they are",
            r.faults
        ));
    }
    if verbose {
        for c in &r.channels {
            s.push_str(&format!(
                "\n  {} {}: {}{} keys {} -> {}, length {}, speed_dev while moving {} -> {} (holds {} s), keys_off {}, path_dev {}, ease_err {} -> {}{}",
                c.place(),
                c.node_name.as_deref().map_or_else(|| format!("node {}", c.node.map_or("-".into(), |n| n.to_string())), |n| format!("node '{n}'")),
                c.status.as_str(),
                c.reason.map_or(String::new(), |r| format!(" ({})", r.as_str())),
                c.keys_in,
                c.keys_out,
                fmt_opt(c.length),
                fmt_opt(c.moving_speed_dev_before),
                fmt_opt(c.moving_speed_dev_after),
                c.hold_time.map_or("-".into(), |h| format!("{h:.3}")),
                fmt_opt(c.keys_off),
                fmt_opt(c.path_dev),
                fmt_opt(c.ease_err_before),
                fmt_opt(c.ease_err),
                if c.notes.is_empty() && c.missed.is_empty() {
                    String::new()
                } else {
                    format!(" ({})", c.notes.iter().chain(&c.missed).cloned().collect::<Vec<_>>().join("; "))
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
        if let Some(d) = c.path_dev.filter(|&d| d > PATH_DEV_WARN) {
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
    let jobs = match jobs(&args) {
        Ok(j) => j,
        Err(e) => return usage(e),
    };
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    // files at once: --jobs, at most one per input and four per core
    let files_at_once = match args.jobs {
        None | Some(0) => cores,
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
    let next = std::sync::atomic::AtomicUsize::new(0);
    let slots: Vec<std::sync::Mutex<Option<FileReport>>> =
        jobs.iter().map(|_| std::sync::Mutex::new(None)).collect();
    std::thread::scope(|scope| {
        for _ in 0..files_at_once {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                let Some(job) = jobs.get(i) else { break };
                let save = (args.in_place, args.buffers.buffers());
                let r = pool.install(|| run_one(job, &opts, args.dry_run, save));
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
    for r in &reports {
        if let Some(e) = &r.error {
            failed += 1;
            eprintln!("error: {e}");
        } else if !args.quiet {
            println!("{}", summary(r, args.verbose));
        }
    }
    if let Some(path) = &args.report {
        let json = serde_json::json!({
            "files": reports,
            "failed": failed,
        });
        let text = serde_json::to_string_pretty(&json)?;
        std::fs::write(path, text + "\n")
            .with_context(|| format!("cannot write report {}", path.display()))?;
    }
    Ok(if failed > 0 {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}
