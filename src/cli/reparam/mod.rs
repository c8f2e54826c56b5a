//! `gltf-pace reparam`: raw flags → validated [`Options`] → the library,
//! one file at a time or a batch in parallel.
//!
//! | stage | module |
//! |---|---|
//! | the flags, as clap parses them | `args` |
//! | flags → [`Options`], or a usage error | `options` |
//! | selectors that match nothing | `selectors` |
//! | one file: read, re-time, plot, write | `file` |
//! | the text printed for a file | `summary` |

pub(super) mod args;
mod file;
mod motion;
mod options;
mod selectors;
mod summary;

// what the bindings (`cli::bindings`) run as the command line runs it
pub(super) use args::ReparamArgs;
pub(super) use file::{run_input, FileReport, RunMode};
pub(super) use options::options;
pub(super) use selectors::{unmatched_everywhere, Seen};
pub(super) use summary::summary;

use crate::reparam::{Options, Status};
use crate::track::Interpolation;
use anyhow::Context as _;
use std::io::IsTerminal as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use super::jobs::{self, Job};

/// A usage error: exit status 2, nothing processed.
fn usage(msg: impl std::fmt::Display) -> anyhow::Result<ExitCode> {
    eprintln!("error: {msg}");
    Ok(ExitCode::from(super::EXIT_USAGE))
}

/// The version of the `--report` JSON's shape: raised when a field changes
/// meaning or goes, not when one is added.
pub(super) const REPORT_SCHEMA: u32 = 1;

/// Where the summary goes: where the asset does not (standard error when
/// the asset goes to standard output).
#[derive(Clone, Copy)]
struct Say {
    to_stderr: bool,
}

impl Say {
    fn line(self, line: &str) {
        if self.to_stderr {
            eprintln!("{line}");
        } else {
            say!("{line}");
        }
    }
}

/// The checked options and the jobs, or the usage error that names the
/// flag.
fn prepare(args: &ReparamArgs) -> Result<(Options, jobs::Plan), String> {
    let opts = options::options(args)?;
    let outs = jobs::Outputs {
        output: args.output.as_deref(),
        out_dir: args.out_dir.as_deref(),
        in_place: args.in_place,
        dry_run: args.dry_run,
        external: args.buffers.buffers() != crate::gltf_io::Buffers::Embed,
    };
    let plan = jobs::plan(&args.input, &outs)?;
    for (flag, path) in [("--report", &args.report), ("--html", &args.html)] {
        if let Some(r) = path {
            jobs::check_report(r, flag)?;
        }
    }
    Ok((opts, plan))
}

/// The notes before the run: links passed over, and flags that change
/// nothing in the output asked for.
fn early_notes(plan: &jobs::Plan, opts: &Options, args: &ReparamArgs, say: Say) {
    for n in &plan.notes {
        say.line(&format!("note: {n}"));
    }
    let constant_linear = opts.emit == Interpolation::Linear
        && crate::ease::EaseSpec::parse("constant").ok().as_ref() == Some(&opts.ease);
    if constant_linear && (args.arc_length != "adaptive-gauss" || args.inverse != "newton") {
        say.line("note: --arc-length and --inverse do not change constant-speed LINEAR output: its keys follow chords, not the measured arc length");
    }
}

/// Files at once: `--jobs`, at most one per input and four per core; by
/// default two per core, so one reads or writes while one computes.
fn files_at_once(jobs: Option<usize>, inputs: usize, cores: usize) -> usize {
    match jobs {
        None | Some(0) => 2 * cores,
        Some(n) => n,
    }
    .min(inputs)
    .min(4 * cores)
    .max(1)
}

/// Runs every job, several files at once, their channels on one worker
/// per core, with a progress bar on a terminal; the reports in input
/// order.
fn run_all(jobs: &[Job], opts: &Options, args: &ReparamArgs) -> anyhow::Result<Vec<FileReport>> {
    use std::sync::{atomic, Mutex};
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let at_once = files_at_once(args.jobs, jobs.len(), cores);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(cores)
        .build()
        .context("cannot start worker threads")?;
    let bar = if !args.quiet && jobs.len() > 1 && std::io::stderr().is_terminal() {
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
    let next = atomic::AtomicUsize::new(0);
    let slots: Vec<Mutex<Option<FileReport>>> = jobs.iter().map(|_| Mutex::new(None)).collect();
    std::thread::scope(|scope| {
        for _ in 0..at_once {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, atomic::Ordering::Relaxed);
                let Some(job) = jobs.get(i) else { break };
                // one file at a time: all of it on the pool (nothing to
                // overlap, and one thread's allocations stay in one arena)
                let r = if at_once == 1 {
                    pool.install(|| file::run_one(job, (opts, args), mode, None))
                } else {
                    file::run_one(job, (opts, args), mode, Some(&pool))
                };
                *slots[i].lock().expect("a report slot") = Some(r);
                bar.inc(1);
            });
        }
    });
    bar.finish_and_clear();
    Ok(slots
        .into_iter()
        .map(|s| {
            s.into_inner()
                .expect("a report slot")
                .expect("every job ran")
        })
        .collect())
}

/// Prints each file's error, or its summary; how many failed, and
/// whether one was refused (a usage error).
fn print_reports(reports: &[FileReport], args: &ReparamArgs, say: Say) -> (usize, bool) {
    let mut failed = 0;
    let mut refused = false;
    for r in reports {
        match (&r.error, r.status) {
            (Some(e), "usage") => {
                refused = true;
                eprintln!("error: {e}");
            }
            (Some(e), _) => {
                failed += 1;
                eprintln!("error: {e}");
            }
            _ if !args.quiet => say.line(&summary::summary(r, args.verbose)),
            _ => {}
        }
    }
    (failed, refused)
}

/// The re-timed channels of every file that miss a target.
fn missed(reports: &[FileReport]) -> usize {
    reports
        .iter()
        .flat_map(|r| &r.channels)
        .filter(|c| c.status == Status::Retimed && !c.missed.is_empty())
        .count()
}

/// Writes the plots page of every file that has a section to `path`.
fn write_html(
    reports: &[FileReport],
    path: &Path,
    args: &ReparamArgs,
    say: Say,
) -> anyhow::Result<()> {
    let sections: Vec<crate::plot::Section> =
        reports.iter().filter_map(|r| r.html.clone()).collect();
    let bytes = super::html::write(path, "gltf-pace reparam", &sections)?;
    if !args.quiet {
        say.line(&format!(
            "plots: {} ({:.1} MB)",
            path.display(),
            bytes as f64 / 1e6
        ));
    }
    Ok(())
}

/// Writes the `--report` JSON to `path`.
fn write_report(reports: &[FileReport], failed: usize, path: &Path) -> anyhow::Result<()> {
    let json = serde_json::json!({
        "schema": REPORT_SCHEMA,
        "files": reports,
        "failed": failed,
    });
    let text = serde_json::to_string_pretty(&json)?;
    std::fs::write(path, text + "\n")
        .with_context(|| format!("cannot write report {}", path.display()))
}

/// Runs `gltf-pace reparam`.
pub fn run(args: ReparamArgs) -> anyhow::Result<ExitCode> {
    let (opts, mut plan) = match prepare(&args) {
        Ok(p) => p,
        Err(e) => return usage(e),
    };
    let say = Say {
        to_stderr: (plan.jobs.iter()).any(|j| j.output.as_deref() == Some(Path::new(jobs::STDIO))),
    };
    if !args.quiet {
        early_notes(&plan, &opts, &args, say);
    }
    let reports = run_all(&std::mem::take(&mut plan.jobs), &opts, &args)?;
    let (failed, mut refused) = print_reports(&reports, &args, say);
    if !args.quiet {
        let used: std::collections::HashSet<PathBuf> = reports
            .iter()
            .flat_map(|r| r.read.iter().cloned())
            .collect();
        for n in jobs::passed_over(&plan.others, &used) {
            say.line(&format!("note: {n}"));
        }
    }
    // a selector that matched in no file of a batch is a usage error too
    if reports.len() > 1 {
        let ok: Vec<_> = (reports.iter().filter(|r| r.error.is_none()))
            .map(|r| r.matches.seen())
            .collect();
        for e in selectors::unmatched_everywhere(&ok, &args) {
            refused = true;
            eprintln!("error: {e}");
        }
    }
    let missed = missed(&reports);
    if args.fail_on_miss && missed > 0 {
        let what = if missed == 1 {
            "1 re-timed channel misses".to_string()
        } else {
            format!("{missed} re-timed channels miss")
        };
        eprintln!("error: {what} a target (--fail-on-miss; -v or --report says which)");
    }
    if let Some(path) = &args.html {
        write_html(&reports, path, &args, say)?;
    }
    if let Some(path) = &args.report {
        write_report(&reports, failed, path)?;
    }
    Ok(if refused {
        ExitCode::from(super::EXIT_USAGE)
    } else if failed > 0 || (args.fail_on_miss && missed > 0) {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}
