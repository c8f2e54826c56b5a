//! `gltf-pace plot IN [OUT] -o FILE.html [--ease SPEC]`: the plots page
//! of any asset: one input is its speed profile, two are before and after
//! (channels paired by animation and channel index), drawn against the
//! ease asked for.

use crate::ease::Ease;
use crate::gltf_io::{Asset, ChannelInfo};
use crate::metrics::{ease_err, keys_off, path_dev, speed_stats};
use crate::plot::{Panel, Section};
use crate::track::{TargetPath, Track};
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `gltf-pace plot`.
#[derive(Debug, clap::Args)]
pub struct PlotArgs {
    /// The asset (before, when OUT is given).
    pub input: PathBuf,
    /// The same asset after re-timing: its channels are drawn over the
    /// input's, paired by animation and channel index.
    pub after: Option<PathBuf>,
    /// The page to write (one self-contained .html file).
    #[arg(short, long)]
    pub output: PathBuf,
    /// The distance-time function the distance is drawn against
    /// (`gltf-pace eases` lists the names) [default: constant].
    #[arg(long, default_value = "constant")]
    pub ease: String,
}

/// The measures of one panel of `plot`: (report key, label).
const MEASURES: [(&str, &str); 5] = [
    ("moving_speed_dev_before", "speed_dev while moving, first"),
    ("moving_speed_dev_after", "speed_dev while moving, second"),
    ("keys_off", "keys_off (first keys off the second path)"),
    ("path_dev", "path_dev"),
    ("ease_err", "ease_err"),
];

/// The panel of one translation channel: its measures computed here.
fn panel<'a>(
    info: &ChannelInfo,
    (before, after): (&'a Track, Option<&'a Track>),
    ease: &'a Ease,
) -> Panel<'a> {
    let moving = |t: &Track| speed_stats(t).map(|s| s.moving_speed_dev);
    let last = after.unwrap_or(before);
    let value = |key: &str| match key {
        "moving_speed_dev_before" => moving(before),
        "moving_speed_dev_after" => after.and_then(moving),
        "keys_off" => after.and_then(|a| keys_off(a, &before.points().unwrap_or_default())),
        "path_dev" => after.and_then(|a| path_dev(before, a)),
        "ease_err" => ease_err(last, |t| ease.distance(t)),
        _ => None,
    };
    Panel {
        place: info.place(),
        node: info
            .node_name
            .clone()
            .unwrap_or_else(|| info.node.map_or("-".into(), |n| format!("node {n}"))),
        animation: info
            .animation_name
            .clone()
            .unwrap_or_else(|| format!("animation {}", info.animation)),
        status: if after.is_some() {
            "compared"
        } else {
            "profile"
        }
        .into(),
        reason: None,
        measures: MEASURES.iter().map(|&(k, l)| (k, l, value(k))).collect(),
        keys: (before.len(), last.len()),
        notes: Vec::new(),
        before: Some(before),
        after,
        ease: Some(ease),
        column: 1.0,
    }
}

/// Runs `gltf-pace plot`.
pub fn run(args: PlotArgs) -> anyhow::Result<ExitCode> {
    let ease = match crate::ease::EaseSpec::parse(&args.ease).and_then(|e| e.build(None, true)) {
        Ok(e) => e,
        Err(e) => {
            eprintln!("error: --ease: {e}");
            return Ok(ExitCode::from(super::EXIT_USAGE));
        }
    };
    if args
        .output
        .extension()
        .is_none_or(|e| !e.eq_ignore_ascii_case("html"))
    {
        eprintln!(
            "error: {}: the page must end in .html",
            args.output.display()
        );
        return Ok(ExitCode::from(super::EXIT_USAGE));
    }
    let first = Asset::load(&args.input)?;
    let second = args.after.as_deref().map(Asset::load).transpose()?;
    let title = match &args.after {
        Some(a) => format!("{} → {}", args.input.display(), a.display()),
        None => args.input.display().to_string(),
    };
    let mut section = Section {
        title: title.clone(),
        ..Section::default()
    };
    let infos = first.channel_infos()?;
    let others = second.as_ref().map(|s| s.channel_infos()).transpose()?;
    let translations = infos
        .iter()
        .filter(|i| i.target == Some(TargetPath::Translation))
        .count();
    for info in infos
        .iter()
        .filter(|i| i.target == Some(TargetPath::Translation))
    {
        let Ok(before) = first.decode_channel(info) else {
            section
                .warnings
                .push(format!("{}: cannot be decoded; not drawn", info.place()));
            continue;
        };
        let after = match (&second, &others) {
            (Some(s), Some(o)) => o
                .iter()
                .find(|j| j.animation == info.animation && j.channel == info.channel)
                .and_then(|j| s.decode_channel(j).ok())
                .map(|c| c.track),
            _ => None,
        };
        let mut p = panel(info, (&before.track, after.as_ref()), &ease);
        p.column = crate::plot::column_for(translations);
        section.add(&p);
    }
    let bytes = super::html::write(&args.output, &format!("gltf-pace plot {title}"), &[section])?;
    println!(
        "plots: {} ({:.1} MB)",
        args.output.display(),
        bytes as f64 / 1e6
    );
    Ok(ExitCode::SUCCESS)
}
