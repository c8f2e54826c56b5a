//! The plots page of a run (`reparam --html`, `plot`): panels built from
//! the channels' reports and tracks, written atomically.

use crate::ease::Ease;
use crate::gltf_io::Asset;
use crate::plot::{page, Panel, Section};
use crate::reparam::{ChannelReport, Status};
use crate::track::Track;
use anyhow::Context as _;
use std::path::Path;

/// The measures a re-timed channel's panel shows: (report key, label).
pub(super) const MEASURES: [(&str, &str); 6] = [
    ("moving_speed_dev_before", "speed_dev while moving, input"),
    ("moving_speed_dev_after", "speed_dev while moving"),
    ("keys_off", "keys_off"),
    ("path_dev", "path_dev"),
    ("ease_err_before", "ease_err, input"),
    ("ease_err", "ease_err"),
];

/// The value of measure `key` in `c`.
fn measure(c: &ChannelReport, key: &str) -> Option<f64> {
    match key {
        "moving_speed_dev_before" => c.moving_speed_dev_before,
        "moving_speed_dev_after" => c.moving_speed_dev_after,
        "keys_off" => c.keys_off,
        "path_dev" => c.path_dev,
        "ease_err_before" => c.ease_err_before,
        "ease_err" => c.ease_err,
        _ => None,
    }
}

/// The section of one re-timed file: a panel per channel of `report`,
/// its tracks from `before` (the input) and `after` (the output).
pub(super) fn section(
    title: String,
    (before, after): (&Asset, &Asset),
    channels: &[ChannelReport],
    (warnings, ease): (&[String], Option<&Ease>),
) -> anyhow::Result<Section> {
    let mut s = Section {
        title,
        warnings: warnings.to_vec(),
        ..Section::default()
    };
    let infos = before.channel_infos().unwrap_or_default();
    let track = |asset: &Asset, c: &ChannelReport| -> Option<Track> {
        let info = infos
            .iter()
            .find(|i| i.animation == c.animation && i.channel == c.channel)?;
        asset.decode_channel(info).ok().map(|ch| ch.track)
    };
    for c in channels {
        let was = track(before, c);
        let now = (c.status != Status::Left)
            .then(|| track(after, c))
            .flatten();
        let mut notes = super::render::notes(c);
        notes.extend(super::render::missed(c));
        let panel = Panel {
            place: c.place(),
            node: c
                .node_name
                .clone()
                .unwrap_or_else(|| c.node.map_or("-".into(), |n| format!("node {n}"))),
            animation: c
                .animation_name
                .clone()
                .unwrap_or_else(|| format!("animation {}", c.animation)),
            status: c.status.as_str().into(),
            reason: c.reason.map(|r| r.as_str().into()),
            measures: MEASURES
                .iter()
                .map(|&(k, l)| (k, l, measure(c, k)))
                .collect(),
            keys: (c.keys_in, c.keys_out),
            notes,
            before: was.as_ref(),
            after: now.as_ref(),
            ease,
            column: crate::plot::column_for(channels.len()),
        };
        s.add(&panel);
    }
    Ok(s)
}

/// Writes the page of `sections` to `path` (a temporary file beside it,
/// then renamed), returning its size in bytes.
pub(super) fn write(path: &Path, title: &str, sections: &[Section]) -> anyhow::Result<u64> {
    let html = page(title, sections);
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let mut builder = tempfile::Builder::new();
    builder.prefix(".gltf-pace-").suffix(".tmp");
    // an ordinary file once renamed: rw for all, less the umask
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt as _;
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    let mut tmp = builder
        .tempfile_in(dir)
        .with_context(|| format!("cannot write {}", path.display()))?;
    use std::io::Write as _;
    tmp.write_all(html.as_bytes())
        .with_context(|| format!("cannot write {}", path.display()))?;
    tmp.persist(path)
        .with_context(|| format!("cannot write {}", path.display()))?;
    Ok(html.len() as u64)
}
