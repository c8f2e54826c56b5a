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

/// Exit status for a usage error (bad flag values), as clap uses.
pub const EXIT_USAGE: u8 = 2;

/// Parses the command line and runs the subcommand.
pub fn main() -> ExitCode {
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
