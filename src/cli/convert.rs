//! `gltf-pace convert IN -o OUT [--embed | --external] [--in-place]`: lossless
//! container conversion (.gltf ↔ .glb ↔ .gltf with data URIs).

use crate::gltf_io::{IoError, SaveOptions};
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `gltf-pace convert`.
#[derive(Debug, clap::Args)]
pub struct ConvertArgs {
    /// Input asset (.gltf or .glb), or - for standard input.
    pub input: PathBuf,
    /// Output file; `.glb` writes a GLB, `.gltf` JSON whose buffers keep
    /// the input's form (data URIs, or `<name>.bin` files) unless
    /// `--embed` or `--external` says otherwise.
    #[arg(short, long)]
    pub output: PathBuf,
    #[command(flatten)]
    pub buffers: super::BufferArgs,
    /// Allow the output to replace the input or one of its resources.
    #[arg(long)]
    pub in_place: bool,
}

/// Loads the input and saves it in the container the output name asks
/// for; exit 0 on success. Nothing is written when loading fails.
pub fn run(args: ConvertArgs) -> anyhow::Result<ExitCode> {
    if !super::jobs::is_gltf(&args.output) {
        eprintln!("error: {}", super::jobs::not_gltf_output(&args.output));
        return Ok(ExitCode::from(super::EXIT_USAGE));
    }
    let asset = super::input::load(&args.input)?;
    let opts = SaveOptions {
        buffers: args.buffers.buffers(),
        in_place: args.in_place,
    };
    let saved = asset.save(&args.output, &opts).map_err(|e| match e {
        IoError::WouldOverwrite { file, path } => anyhow::anyhow!(
            "{} is an input of {file}; refusing to overwrite it without --in-place",
            path.display()
        ),
        e => e.into(),
    })?;
    for w in asset.load_warnings().iter().chain(&saved.warnings) {
        eprintln!("warning: {w}");
    }
    Ok(ExitCode::SUCCESS)
}
