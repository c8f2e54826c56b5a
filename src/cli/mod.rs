//! Command-line front end: clap definitions (the contract of
//! shared/DESIGN.md), then one module per subcommand.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

mod convert;
mod eases;
mod inspect;
mod reparam;

/// Re-time glTF 2.0 translation animations for constant speed or an ease curve.
#[derive(Debug, Parser)]
#[command(name = "gltf-pace", version, about, propagate_version = true)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Re-time translation channels for constant speed or an ease curve.
    Reparam(Box<reparam::ReparamArgs>),
    /// Show every animation channel and the played speed of translations.
    Inspect(inspect::InspectArgs),
    /// Convert between .gltf, .gltf with data: URIs, and .glb, losslessly.
    Convert(convert::ConvertArgs),
    /// List the ease names `--ease` accepts, one line each.
    Eases,
}

/// Where a `.gltf` output keeps its buffers (`--embed` / `--external`;
/// neither: as the input did).
#[derive(Debug, Clone, Copy, clap::Args)]
pub struct BufferArgs {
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
    pub fn buffers(self) -> gltf_pace::gltf_io::Buffers {
        use gltf_pace::gltf_io::Buffers;
        match (self.embed, self.external) {
            (true, _) => Buffers::Embed,
            (_, true) => Buffers::External,
            _ => Buffers::Keep,
        }
    }
}

/// Exit status for a usage error (bad flag values), as clap uses.
pub const EXIT_USAGE: u8 = 2;

/// Parses the command line and runs the subcommand.
pub fn main() -> ExitCode {
    // an interrupt or termination removes the temporary files being
    // written before the process ends (a kill cannot: the next save into
    // that folder names them)
    let _ = ctrlc::set_handler(|| {
        gltf_pace::gltf_io::temporaries::remove_all();
        eprintln!("interrupted: temporary files removed");
        std::process::exit(130);
    });
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Reparam(args) => reparam::run(*args),
        Command::Inspect(args) => inspect::run(args),
        Command::Convert(args) => convert::run(args),
        Command::Eases => eases::run(),
    };
    match result {
        Ok(code) => code,
        Err(err) => {
            eprintln!("error: {err:#}");
            ExitCode::from(1)
        }
    }
}
