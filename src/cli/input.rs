//! An input asset as the command line names it: a file, or `-` for
//! standard input.

use crate::gltf_io::Asset;
use anyhow::Context as _;
use std::path::Path;

/// The largest input read from standard input (GLB frames at most
/// 4 GiB; a pipe can be endless).
const STDIN_LIMIT: u64 = 4 << 30;

/// Loads a job's input: a file, or standard input (`-`; only data URIs
/// and a GLB's own chunk resolve then).
pub(super) fn load(input: &Path) -> anyhow::Result<Asset> {
    if input.as_os_str() != super::jobs::STDIO {
        return Ok(Asset::load(input)?);
    }
    use std::io::Read as _;
    let mut bytes = Vec::new();
    std::io::stdin()
        .take(STDIN_LIMIT + 1)
        .read_to_end(&mut bytes)
        .context("cannot read standard input")?;
    anyhow::ensure!(
        bytes.len() as u64 <= STDIN_LIMIT,
        "standard input: more than 4 GiB"
    );
    Ok(Asset::from_slice(&bytes, None, "<stdin>")?)
}
