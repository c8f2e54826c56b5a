//! `gltf-pace convert IN -o OUT [--embed] [--in-place]`: lossless
//! container conversion (.gltf ↔ .glb ↔ .gltf with data URIs).

use gltf_pace::gltf_io::{Asset, SaveOptions};
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `gltf-pace convert`.
#[derive(Debug, clap::Args)]
pub struct ConvertArgs {
    /// Input asset (.gltf or .glb).
    pub input: PathBuf,
    /// Output file; `.glb` writes a GLB, `.gltf` JSON with an external
    /// `<name>.bin` (or data URIs with `--embed`).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Put buffers and image files into data URIs.
    #[arg(long)]
    pub embed: bool,
    /// Allow the output to replace the input or one of its resources.
    #[arg(long)]
    pub in_place: bool,
}

/// Loads the input and saves it in the container the output name asks
/// for; exit 0 on success. Nothing is written when loading fails.
pub fn run(args: ConvertArgs) -> anyhow::Result<ExitCode> {
    let asset = Asset::load(&args.input)?;
    let opts = SaveOptions {
        embed: args.embed,
        in_place: args.in_place,
    };
    asset.save(&args.output, &opts)?;
    Ok(ExitCode::SUCCESS)
}
