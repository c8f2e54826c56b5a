//! `gltf-pace eases` (under construction).

use std::process::ExitCode;

pub fn run() -> anyhow::Result<ExitCode> {
    anyhow::bail!("eases is not built yet")
}
