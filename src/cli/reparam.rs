//! `gltf-pace reparam` (under construction).

use std::process::ExitCode;

/// Arguments of `gltf-pace reparam`.
#[derive(Debug, clap::Args)]
pub struct ReparamArgs {
    /// Input file(s).
    pub input: Vec<std::path::PathBuf>,
}

pub fn run(_args: ReparamArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("reparam is not built yet")
}
