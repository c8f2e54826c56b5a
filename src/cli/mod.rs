//! Command-line front end: clap definitions (the contract the README's
//! command-line reference states), then one module per subcommand.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// `println!` through [`say`]: a closed standard output ends the printing,
/// not the run.
macro_rules! say {
    ($($arg:tt)*) => {
        $crate::cli::say(format_args!($($arg)*))
    };
}

#[doc(hidden)]
pub mod bindings;
mod convert;
mod eases;
mod html;
mod input;
mod inspect;
mod jobs;
mod plot;
mod render;
mod reparam;
mod spline;
mod usage;

/// Re-time glTF 2.0 translation animations for constant speed or an ease curve.
#[derive(Debug, Parser)]
#[command(name = "gltf-pace", version, about, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Re-time translation channels for constant speed or an ease curve.
    #[command(after_help = REPARAM_EXAMPLES)]
    Reparam(Box<reparam::args::ReparamArgs>),
    /// Show every animation channel and the played speed of translations.
    #[command(
        after_help = "Examples:\n  gltf-pace inspect scene.glb\n  gltf-pace inspect scene.gltf --json > channels.json"
    )]
    Inspect(inspect::InspectArgs),
    /// Convert between .gltf, .gltf with data: URIs, and .glb, losslessly.
    #[command(
        after_help = "Examples:\n  gltf-pace convert scene.gltf -o scene.glb\n  gltf-pace convert scene.glb -o scene.gltf            (JSON and scene.bin)\n  gltf-pace convert scene.glb -o scene.gltf --embed    (one self-contained file)"
    )]
    Convert(convert::ConvertArgs),
    /// List the ease names `--ease` accepts, one line each.
    Eases,
    /// Write the plots page of an asset, or of one before and after.
    #[command(
        after_help = "Examples:\n  gltf-pace plot shot.glb -o shot.html                   its speed profile\n  gltf-pace plot shot.glb shot-retimed.glb -o diff.html  before and after\n  gltf-pace plot a.glb b.glb -o p.html --ease ease-in-out\n\nOpen the page in any browser; it needs no network."
    )]
    Plot(plot::PlotArgs),
}

/// `gltf-pace reparam --help`'s examples.
const REPARAM_EXAMPLES: &str = "Examples:
  gltf-pace reparam camera.gltf -o camera.glb -v         constant speed at 30 keys/s
  gltf-pace reparam shot.glb -o shot-eased.glb --ease ease-in-out --fps 60
  gltf-pace reparam assets/ --out-dir retimed/ --report report.json
  gltf-pace reparam rig.glb --in-place --node Dolly --spline linear
  cat in.glb | gltf-pace reparam - -o - > out.glb        a pipeline step
  gltf-pace reparam assets/ --dry-run --fail-on-miss     a check for CI";

/// Where a `.gltf` output keeps its buffers (`--embed` / `--external`;
/// neither: as the input did).
#[derive(Debug, Clone, Copy, clap::Args)]
pub(crate) struct BufferArgs {
    /// Put buffers and image files into data URIs (a self-contained .gltf).
    #[arg(long, conflicts_with = "external")]
    pub embed: bool,
    /// Write buffers to .bin files beside a .gltf output. Without either,
    /// a .gltf output keeps the input's form: data URIs when the input was
    /// a self-contained .gltf, .bin files otherwise.
    #[arg(long)]
    pub external: bool,
}

impl BufferArgs {
    /// The library's choice.
    pub(crate) fn buffers(self) -> crate::gltf_io::Buffers {
        use crate::gltf_io::Buffers;
        match (self.embed, self.external) {
            (true, _) => Buffers::Embed,
            (_, true) => Buffers::External,
            _ => Buffers::Keep,
        }
    }
}

/// Exit status for a usage error (bad flag values), as clap uses.
pub(crate) const EXIT_USAGE: u8 = 2;

/// The `gltf-pace` command: parses the command line, runs the subcommand
/// and returns its exit status (0 done, 1 an input failed, 2 a usage
/// error).
pub fn main() -> ExitCode {
    // an interrupt or termination removes the temporary files being
    // written before the process ends (a kill cannot: the next save into
    // that folder names them)
    let _ = ctrlc::set_handler(|| {
        crate::gltf_io::temporaries::remove_all();
        eprintln!("interrupted: temporary files removed");
        std::process::exit(130);
    });
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Reparam(args) => reparam::run(*args),
        Command::Inspect(args) => inspect::run(args),
        Command::Convert(args) => convert::run(args),
        Command::Eases => eases::run(),
        Command::Plot(args) => plot::run(args),
    };
    match result {
        Ok(code) => code,
        Err(err) => {
            eprintln!("error: {}", chain(&err));
            ExitCode::from(1)
        }
    }
}

/// Prints `text` and a newline to standard output. A reader that has
/// gone away (`| head`) ends the printing, not the run: what the run
/// writes to files still completes, as a pipeline expects.
pub(crate) fn say(text: impl std::fmt::Display) {
    use std::io::Write as _;
    use std::sync::atomic::{AtomicBool, Ordering};
    static CLOSED: AtomicBool = AtomicBool::new(false);
    if CLOSED.load(Ordering::Relaxed) {
        return;
    }
    let mut out = std::io::stdout().lock();
    if writeln!(out, "{text}").and_then(|()| out.flush()).is_err() {
        CLOSED.store(true, Ordering::Relaxed);
    }
}

/// An error and its causes, `: `-joined, each cause left out when the
/// text before it already says it (an OS error is printed once).
pub(crate) fn chain(err: &anyhow::Error) -> String {
    let mut out = String::new();
    for cause in err.chain() {
        let text = cause.to_string();
        if out.contains(&text) {
            continue;
        }
        if !out.is_empty() {
            out.push_str(": ");
        }
        out.push_str(&text);
    }
    out
}
