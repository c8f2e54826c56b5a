//! `gltf-pace eases`: every name and form `--ease` accepts, one line each.

use crate::ease;
use std::io::Write;
use std::process::ExitCode;

/// Prints the catalogue, names padded to a common column.
pub fn run() -> anyhow::Result<ExitCode> {
    let list = list();
    let width = list.iter().map(|(n, _)| n.len()).max().unwrap_or(0);
    let mut out = std::io::stdout().lock();
    let written = list
        .iter()
        .try_for_each(|(name, what)| writeln!(out, "{name:width$}  {what}"))
        .and_then(|()| out.flush());
    match written {
        // A closed pipe (`gltf-pace eases | head`) is not a failure.
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(e.into()),
        _ => Ok(ExitCode::SUCCESS),
    }
}

/// Every name and form with its one-line description, as `eases` prints
/// them.
pub(super) fn list() -> Vec<(String, String)> {
    // an ease that backs up is refused unless the flag allows it
    ease::EaseSpec::catalogue()
        .into_iter()
        .map(|(name, what)| {
            let refused = ease::EaseSpec::parse(&name).is_ok_and(|s| {
                matches!(s.build(None, false), Err(ease::EaseError::BacksUp { .. }))
            });
            let what = if refused {
                format!("{what}: needs --allow-backtrack")
            } else {
                what
            };
            (name, what)
        })
        .collect()
}
