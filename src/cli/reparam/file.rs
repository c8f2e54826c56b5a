//! One input of `reparam`: read, selectors checked, re-timed, its part
//! of the plots page made, written; what became of it as a [`FileReport`].

use super::args::ReparamArgs;
use super::selectors::{self, Matches};
use crate::cli::{html, input, jobs};
use crate::gltf_io::{Asset, Buffers, SaveOptions};
use crate::plot::Section;
use crate::reparam::{reparam, ChannelReport, Options, Report};
use anyhow::Context as _;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// What became of one input: the `--report` entry and what the summary
/// says.
#[derive(Debug, Serialize)]
pub(in crate::cli) struct FileReport {
    pub input: PathBuf,
    pub output: Option<PathBuf>,
    pub status: &'static str,
    pub error: Option<String>,
    pub warnings: Vec<String>,
    /// Channels outside the translations with a fault, left.
    pub faults: usize,
    /// `--node` / `--animation` selectors that match nothing in this
    /// file (the report lists their messages), and the names of its nodes
    /// and animations, for a selector that matches in no file of a batch.
    #[serde(rename = "unmatched", serialize_with = "unmatched")]
    pub matches: Matches,
    #[serde(serialize_with = "crate::cli::render::channels")]
    pub channels: Vec<ChannelReport>,
    /// Its part of the plots page, with `--html`.
    #[serde(skip)]
    pub html: Option<Section>,
    /// The files it read (canonical paths), for the note on the files of
    /// a folder that no asset uses.
    #[serde(skip)]
    pub read: Vec<PathBuf>,
}

/// The report's `unmatched`: the messages of the selectors that match
/// nothing in the file.
fn unmatched<S: serde::Serializer>(m: &Matches, s: S) -> Result<S::Ok, S::Error> {
    m.unmatched.serialize(s)
}

/// How one job runs: a dry run, and how its output is saved.
#[derive(Clone, Copy)]
pub(in crate::cli) struct RunMode {
    pub dry_run: bool,
    pub in_place: bool,
    pub buffers: Buffers,
    /// The only input: a selector matching nothing refuses it before any
    /// work (a usage error, exit 2).
    pub single: bool,
    /// Hand the re-timed asset back ([`run_input`]).
    pub keep: bool,
}

/// What a file gives on the way, kept in its report whether or not the
/// rest of its run succeeds.
#[derive(Default)]
struct Gathered {
    read: Vec<PathBuf>,
    matches: Matches,
    html: Option<Section>,
    /// The re-timed asset, with `RunMode::keep`.
    kept: Option<Asset>,
}

/// The plots page's section of one file: `before` and after, under a
/// title naming the input and where it went.
fn plot_section(
    job: &jobs::Job,
    opts: &Options,
    (before, after): (&Asset, &Asset),
    report: &Report,
) -> anyhow::Result<Section> {
    let title = format!(
        "{} → {}",
        job.input.display(),
        job.output
            .as_ref()
            .map_or("(not written)".into(), |o| o.display().to_string())
    );
    let ease = opts.ease.build(None, true).ok();
    let warnings = (&report.warnings[..], ease.as_ref());
    html::section(title, (before, after), &report.channels, warnings)
}

/// Writes `asset` to `out` (`-`: standard output, a GLB or with
/// `--embed` a .gltf with data URIs); the warnings of the save.
fn write(asset: &Asset, out: &std::path::Path, mode: RunMode) -> anyhow::Result<Vec<String>> {
    if out.as_os_str() != jobs::STDIO {
        let save = SaveOptions {
            buffers: mode.buffers,
            in_place: mode.in_place,
        };
        return Ok(asset.save(out, &save)?.warnings);
    }
    use std::io::Write as _;
    let bytes = asset.to_bytes(mode.buffers != Buffers::Embed)?;
    let mut stdout = std::io::stdout().lock();
    stdout
        .write_all(&bytes)
        .context("cannot write standard output")?;
    stdout.flush().context("cannot write standard output")?;
    Ok(Vec::new())
}

/// An input already in memory: its bytes, and the folder its relative
/// URIs resolve in.
type Memory<'a> = Option<(&'a [u8], Option<&'a Path>)>;

/// Reads (from `memory` when given), re-times and writes one file;
/// `None` when it is the only input and a selector matches nothing in it.
fn retime_file(
    (job, memory): (&jobs::Job, Memory<'_>),
    (opts, args): (&Options, &ReparamArgs),
    mode: RunMode,
    pool: Option<&rayon::ThreadPool>,
    got: &mut Gathered,
) -> anyhow::Result<Option<Report>> {
    let mut asset = match memory {
        Some((bytes, base)) => Asset::from_slice(bytes, base, &job.input.display().to_string())?,
        None => input::load(&job.input)?,
    };
    got.read.clone_from(&asset.input_files);
    got.matches = selectors::matches(&asset, opts, args);
    if mode.single && !got.matches.unmatched.is_empty() {
        return Ok(None);
    }
    let original = args.html.is_some().then(|| asset.clone());
    let mut report = match pool {
        Some(pool) => pool.install(|| reparam(&mut asset, opts))?,
        None => reparam(&mut asset, opts)?,
    };
    if let Some(before) = &original {
        got.html = Some(plot_section(job, opts, (before, &asset), &report)?);
    }
    if let (false, Some(out)) = (mode.dry_run, &job.output) {
        report.warnings.extend(write(&asset, out, mode)?);
    }
    got.kept = mode.keep.then_some(asset);
    Ok(Some(report))
}

/// Runs one job (its channels on `pool`, when given) and reports what
/// became of it: done, refused for a selector, or failed with the error.
pub(super) fn run_one(
    job: &jobs::Job,
    (opts, args): (&Options, &ReparamArgs),
    mode: RunMode,
    pool: Option<&rayon::ThreadPool>,
) -> FileReport {
    run_input(job, None, opts, args, mode, pool).0
}

/// [`run_one`], the input parsed from `memory` (its bytes, and the folder
/// its relative URIs resolve in) when given; with the re-timed asset when
/// `mode.keep`, and the error behind a failed entry, for the bindings.
pub(in crate::cli) fn run_input(
    job: &jobs::Job,
    memory: Memory<'_>,
    opts: &Options,
    args: &ReparamArgs,
    mode: RunMode,
    pool: Option<&rayon::ThreadPool>,
) -> (FileReport, Option<Asset>, Option<anyhow::Error>) {
    let mut got = Gathered::default();
    let result = retime_file((job, memory), (opts, args), mode, pool, &mut got);
    let base = FileReport {
        input: job.input.clone(),
        output: None,
        status: "ok",
        error: None,
        warnings: Vec::new(),
        faults: 0,
        matches: got.matches,
        channels: Vec::new(),
        html: got.html,
        read: got.read,
    };
    let (result, error) = match result {
        Ok(r) => (Ok(r), None),
        Err(e) => (Err(crate::cli::chain(&e)), Some(e)),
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
                base.matches.unmatched.join("; ")
            )),
            ..base
        },
        Err(text) => FileReport {
            status: "error",
            error: Some(text),
            ..base
        },
    };
    (entry, got.kept, error)
}
