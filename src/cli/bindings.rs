//! The command line's own code paths, for the language bindings
//! (`python/`): `reparam`'s flags checked as the command line checks them,
//! one input run as `reparam` runs it (its `--report` entry and summary
//! line), `inspect --json` and `eases` as values. So a binding gives the
//! same bytes, reports and messages as the command line.
//!
//! Hidden from the documentation: an interface between this crate and its
//! bindings, which changes with them, not an API for users (the crate
//! root's is).

use super::jobs::{self, Job};
use super::reparam::{FileReport, ReparamArgs, RunMode};
use crate::gltf_io::{Asset, Buffers, IoError};
use crate::reparam::{ChannelReport, Options, ReparamError, Retimed};
use crate::track::{TargetPath, Track};
use clap::Parser as _;
use serde_json::Value;
use std::path::{Path, PathBuf};

/// An input already in memory: its bytes, and the folder its relative
/// URIs resolve in (`None`: only data URIs and a GLB's own chunk).
pub type Memory<'a> = Option<(&'a [u8], Option<&'a Path>)>;

/// `reparam`'s flags that choose inputs, outputs and what is printed,
/// rather than what a file becomes: not options of [`Config`].
const NOT_OPTIONS: &[&str] = &[
    "input",
    "output",
    "out_dir",
    "in_place",
    "embed",
    "external",
    "report",
    "html",
    "dry_run",
    "jobs",
    "quiet",
    "verbose",
    "fail_on_miss",
];

/// One option flag of `reparam`, as `--help` lists it.
#[derive(Debug, Clone)]
pub struct Flag {
    /// Its name as an identifier: `max_keys` for `--max-keys`.
    pub name: String,
    /// Its long form, without `--`.
    pub long: String,
    /// What its value stands for (`FPS`); `None` for a switch.
    pub value: Option<String>,
    /// True when it may be given more than once (`--node`).
    pub repeated: bool,
    /// Its `--help` text, default included.
    pub help: String,
}

/// `reparam`'s option flags, in `--help` order.
pub fn option_flags() -> Vec<Flag> {
    use clap::Args as _;
    let cmd = ReparamArgs::augment_args(clap::Command::new("reparam"));
    cmd.get_arguments()
        .filter(|a| !a.is_positional() && !NOT_OPTIONS.contains(&a.get_id().as_str()))
        .filter_map(|a| {
            let long = a.get_long()?.to_string();
            let takes = a.get_action().takes_values();
            let value = takes.then(|| {
                a.get_value_names()
                    .and_then(|v| v.first())
                    .map_or_else(|| a.get_id().as_str().to_uppercase(), |v| v.to_string())
            });
            let mut help = a.get_help().map(ToString::to_string).unwrap_or_default();
            if let [d] = a.get_default_values() {
                help.push_str(&format!(" [default: {}]", d.to_string_lossy()));
            }
            Some(Flag {
                name: a.get_id().as_str().to_string(),
                long,
                value,
                repeated: matches!(a.get_action(), clap::ArgAction::Append),
                help,
            })
        })
        .collect()
}

/// The command line `reparam` parses, with a placeholder input.
#[derive(clap::Parser)]
#[command(name = "gltf-pace reparam", no_binary_name = true)]
struct Line {
    #[command(flatten)]
    args: ReparamArgs,
}

/// Why an input was not done, in the command line's words: a usage error
/// (exit status 2) or an input's error (exit status 1), with the file and
/// the place inside it (animation, sampler, accessor) where it names them.
#[derive(Debug, Clone)]
pub struct Failure {
    /// A usage error: bad options, or a selector matching nothing.
    pub usage: bool,
    /// The message, as the command line prints it after `error: `.
    pub message: String,
    /// The file it names.
    pub file: Option<String>,
    /// The place inside the file, e.g. `animations[0].samplers[2].output`.
    pub place: Option<String>,
}

impl Failure {
    fn usage(message: String) -> Failure {
        Failure {
            usage: true,
            message,
            file: None,
            place: None,
        }
    }

    fn input(e: &anyhow::Error) -> Failure {
        let (file, place) = where_of(e);
        Failure {
            usage: false,
            message: super::chain(e),
            file,
            place,
        }
    }
}

/// The file and place an error names.
fn where_of(e: &anyhow::Error) -> (Option<String>, Option<String>) {
    let io = |e: &IoError| match e {
        IoError::Uri { file, place, .. } | IoError::Invalid { file, place, .. } => {
            (Some(file.clone()), Some(place.clone()))
        }
        IoError::Read { file, .. }
        | IoError::NotGltf { file, .. }
        | IoError::Glb { file, .. }
        | IoError::Json { file, .. }
        | IoError::WouldOverwrite { file, .. } => (Some(file.clone()), None),
        IoError::Write { path, .. } | IoError::UnknownContainer { path } => {
            (Some(path.display().to_string()), None)
        }
    };
    if let Some(e) = e.downcast_ref::<IoError>() {
        return io(e);
    }
    match e.downcast_ref::<ReparamError>() {
        Some(ReparamError::Io(e)) => io(e),
        Some(ReparamError::Ease { file, place, .. }) => (Some(file.clone()), Some(place.clone())),
        Some(ReparamError::Keys {
            file,
            place,
            accessor,
            ..
        }) => (
            Some(file.clone()),
            Some(format!("{place} (accessor {accessor})")),
        ),
        _ => (None, None),
    }
}

/// The names of a file's nodes and of its animations (`None`: one without
/// a name).
pub type Names = [Vec<Option<String>>; 2];

/// One input's entry in `--report`, and its failure.
pub struct Entry {
    report: FileReport,
    failure: Option<Failure>,
}

impl Entry {
    /// The entry as `--report` writes it.
    pub fn json(&self) -> Value {
        serde_json::to_value(&self.report).unwrap_or(Value::Null)
    }

    /// The lines `reparam` prints for a file done (`-v`: one per channel).
    pub fn summary(&self, verbose: bool) -> String {
        super::reparam::summary(&self.report, verbose)
    }

    /// Why the input was not done, `None` when it was.
    pub fn failure(&self) -> Option<&Failure> {
        self.failure.as_ref()
    }

    /// The names of the file's nodes and animations, for
    /// [`Config::matched_nowhere`].
    pub fn names(&self) -> &Names {
        &self.report.matches.names
    }

    /// Names `output` as where the result went (it was saved elsewhere
    /// first and moved there).
    pub fn set_output(&mut self, output: &Path) {
        if self.report.output.is_some() {
            self.report.output = Some(output.to_path_buf());
        }
    }

    fn new(report: FileReport, error: Option<anyhow::Error>) -> Entry {
        let failure = match (&error, report.status, &report.error) {
            (Some(e), _, _) => Some(Failure::input(e)),
            (None, "usage", Some(text)) => Some(Failure::usage(text.clone())),
            _ => None,
        };
        Entry { report, failure }
    }
}

/// `reparam`'s options, checked as the command line checks them.
pub struct Config {
    args: ReparamArgs,
    opts: Options,
}

impl Config {
    /// The options `pairs` give: each a [`Flag::name`] with its value,
    /// `None` turning a switch on; a repeated flag comes as several pairs.
    /// The error is the command line's usage message.
    pub fn from_pairs(pairs: &[(String, Option<String>)]) -> Result<Config, String> {
        let flags = option_flags();
        let mut line = vec![jobs::STDIO.to_string()];
        for (name, value) in pairs {
            if NOT_OPTIONS.contains(&name.as_str()) {
                return Err(format!(
                    "{name}: not an option of a file's re-timing (it chooses the command line's inputs, outputs or printing)"
                ));
            }
            let Some(flag) = flags.iter().find(|f| &f.name == name) else {
                let near = super::usage::closest(name, flags.iter().map(|f| f.name.as_str()));
                let hint = near
                    .first()
                    .map_or(String::new(), |n| format!("; did you mean {n}?"));
                return Err(format!("{name}: not an option of reparam{hint}"));
            };
            line.push(match value {
                Some(v) => format!("--{}={v}", flag.long),
                None => format!("--{}", flag.long),
            });
        }
        let args = Line::try_parse_from(line).map_err(clap_message)?.args;
        let opts = super::reparam::options(&args)?;
        Ok(Config { args, opts })
    }

    /// The only input of a run, as `reparam INPUT --dry-run` does it (a
    /// selector matching nothing is a usage error): its entry, with the
    /// re-timed asset when it was done.
    pub fn reparam(&self, input: &Path, memory: Memory<'_>) -> (Entry, Option<Asset>) {
        let mode = RunMode {
            dry_run: true,
            in_place: false,
            buffers: Buffers::Keep,
            single: true,
            keep: true,
        };
        let job = Job {
            input: input.to_path_buf(),
            output: None,
        };
        let (report, asset, error) =
            super::reparam::run_input(&job, memory, &self.opts, &self.args, mode, None);
        (Entry::new(report, error), asset)
    }

    /// The usage errors of a batch whose selectors match in none of its
    /// done `files` (each: its unmatched selectors and [`Entry::names`]),
    /// as the command line prints them after `error: `.
    pub fn matched_nowhere(&self, files: &[(Vec<String>, Names)]) -> Vec<String> {
        let seen: Vec<super::reparam::Seen<'_>> =
            files.iter().map(|(u, n)| (u.as_slice(), n)).collect();
        super::reparam::unmatched_everywhere(&seen, &self.args)
    }

    /// One input of a batch, as `reparam INPUTS --out-dir DIR` does it:
    /// read, re-time, save to `output` (crash-safe). `single`: the batch
    /// has one input, where a selector matching nothing is a usage error.
    pub fn run_job(
        &self,
        input: &Path,
        memory: Memory<'_>,
        output: &Path,
        buffers: Buffers,
        single: bool,
    ) -> Entry {
        let mode = RunMode {
            dry_run: false,
            in_place: false,
            buffers,
            single,
            keep: false,
        };
        let job = Job {
            input: input.to_path_buf(),
            output: Some(output.to_path_buf()),
        };
        let (report, _, error) =
            super::reparam::run_input(&job, memory, &self.opts, &self.args, mode, None);
        Entry::new(report, error)
    }

    /// [`crate::retime_track`] with these options, and the channel's
    /// report as `--report` writes it. Selectors and `--joints` do not
    /// apply to a track on its own (a usage error).
    pub fn retime_track(
        &self,
        track: &Track,
        siblings: &[(&Track, TargetPath)],
    ) -> Result<(Retimed, Value), Failure> {
        for (flag, given) in [
            ("--node", !self.args.node.is_empty()),
            ("--animation", !self.args.animation.is_empty()),
            ("--joints", self.args.joints),
        ] {
            if given {
                return Err(Failure::usage(format!(
                    "{flag} does not apply to a track on its own"
                )));
            }
        }
        let done = crate::retime_track(track, siblings, &self.opts)
            .map_err(|e| Failure::input(&anyhow::Error::new(e)))?;
        let json = channel_json(&done.report);
        Ok((done, json))
    }
}

/// A channel's report as `--report` writes it.
fn channel_json(c: &ChannelReport) -> Value {
    #[derive(serde::Serialize)]
    struct One {
        #[serde(serialize_with = "super::render::channels")]
        c: Vec<ChannelReport>,
    }
    let one = serde_json::to_value(One { c: vec![c.clone()] });
    one.ok()
        .and_then(|mut v| v["c"].get_mut(0).map(Value::take))
        .unwrap_or(Value::Null)
}

/// A clap error as one message: its first paragraph and tip, without
/// `error: `, the usage line or the pointer to `--help`.
fn clap_message(e: clap::Error) -> String {
    let text = e.render().to_string();
    let text = text.split("\nUsage:").next().unwrap_or_default();
    let text = text.trim().trim_start_matches("error: ");
    text.split('\n')
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with("For more information"))
        .collect::<Vec<_>>()
        .join("; ")
}

/// A batch's jobs, each input with its output, and notes on what the
/// walk passed over.
pub type Plan = (Vec<(PathBuf, PathBuf)>, Vec<String>);

/// The jobs of `reparam INPUTS --out-dir DIR` (`external`: `.gltf`
/// outputs keep `.bin` files beside them); the error is a usage error.
pub fn plan(inputs: &[PathBuf], out_dir: &Path, external: bool) -> Result<Plan, String> {
    let outs = jobs::Outputs {
        output: None,
        out_dir: Some(out_dir),
        in_place: false,
        dry_run: false,
        external,
    };
    let plan = jobs::plan(inputs, &outs)?;
    let pairs = plan
        .jobs
        .into_iter()
        .filter_map(|j| Some((j.input, j.output?)))
        .collect();
    Ok((pairs, plan.notes))
}

/// What `inspect INPUT --json` prints, as a value.
pub fn inspect(input: &Path, memory: Memory<'_>) -> Result<Value, Failure> {
    let name = input.display().to_string();
    let report = (|| -> anyhow::Result<Value> {
        let asset = match memory {
            Some((bytes, base)) => Asset::from_slice(bytes, base, &name)?,
            None => Asset::load(input)?,
        };
        Ok(serde_json::to_value(super::inspect::build(&asset, name)?)?)
    })();
    report.map_err(|e| Failure::input(&e))
}

/// What `eases` lists: each name or form with its description.
pub fn eases() -> Vec<(String, String)> {
    super::eases::list()
}

/// The version of the `--report` JSON's shape.
pub fn report_schema() -> u32 {
    super::reparam::REPORT_SCHEMA
}
