//! `gltf-pace inspect` (under construction).

use std::process::ExitCode;

/// Arguments of `gltf-pace inspect`.
#[derive(Debug, clap::Args)]
pub struct InspectArgs {
    /// Input file(s).
    pub input: Vec<std::path::PathBuf>,
}

pub fn run(_args: InspectArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("inspect is not built yet")
}
