//! `gltf-pace convert` (under construction).

use std::process::ExitCode;

/// Arguments of `gltf-pace convert`.
#[derive(Debug, clap::Args)]
pub struct ConvertArgs {
    /// Input file(s).
    pub input: Vec<std::path::PathBuf>,
}

pub fn run(_args: ConvertArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("convert is not built yet")
}
