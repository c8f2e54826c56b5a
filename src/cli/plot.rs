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
    /// The asset (before, when OUT is given), or - for standard input.
    pub input: PathBuf,
    /// The same asset after re-timing: its channels are drawn over the
    /// input's, paired by animation and channel index.
    pub after: Option<PathBuf>,
    /// The page to write (one self-contained .html file).
    #[arg(short, long)]
    pub output: PathBuf,
    /// The distance-time function the distance is drawn against
    /// (`gltf-pace eases` lists the names).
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

/// `e` naming its file when `two` files are plotted (the page and the
/// command name the one file otherwise).
fn said(e: &crate::gltf_io::IoError, two: bool) -> String {
    if two {
        e.to_string()
    } else {
        e.detail()
    }
}

/// The channels of `asset` that can be listed; a channel whose own
/// structure is broken is one of `faults`.
fn survey(asset: &Asset, two: bool, faults: &mut Vec<String>) -> anyhow::Result<Vec<ChannelInfo>> {
    let (infos, broken) = asset.channel_survey()?;
    faults.extend(
        broken
            .iter()
            .map(|f| format!("{}; not drawn", said(&f.error, two))),
    );
    Ok(infos)
}

/// Where the channels of two assets do not correspond when paired by
/// animation and channel index: a count of channels, or a channel that
/// moves another node or property. Empty for an asset and its re-timed
/// copy.
fn differences(a: &[ChannelInfo], b: &[ChannelInfo]) -> Vec<String> {
    let mut out = Vec::new();
    let count =
        |infos: &[ChannelInfo], anim: usize| infos.iter().filter(|i| i.animation == anim).count();
    let animations =
        |infos: &[ChannelInfo]| infos.iter().map(|i| i.animation + 1).max().unwrap_or(0);
    for anim in 0..animations(a).max(animations(b)) {
        let (ca, cb) = (count(a, anim), count(b, anim));
        if ca != cb {
            out.push(format!(
                "animations[{anim}] has {ca} channels in the first, {cb} in the second"
            ));
        }
    }
    let node = |i: &ChannelInfo| match (&i.node_name, i.node) {
        (Some(n), _) => format!("node '{n}'"),
        (None, Some(n)) => format!("node {n}"),
        _ => i.pointer.clone().unwrap_or_else(|| "no node".into()),
    };
    for i in a {
        let Some(j) = b
            .iter()
            .find(|j| j.animation == i.animation && j.channel == i.channel)
        else {
            continue;
        };
        if (node(i), &i.path) != (node(j), &j.path) {
            out.push(format!(
                "{} moves the {} of {} in the first, the {} of {} in the second",
                i.place(),
                i.path,
                node(i),
                j.path,
                node(j)
            ));
        }
    }
    out
}

/// The ease to draw against, or the usage error: a bad `--ease`, a page
/// not named .html, standard input read twice.
fn check(args: &PlotArgs) -> Result<Ease, String> {
    let ease = crate::ease::EaseSpec::parse(&args.ease)
        .and_then(|e| e.build(None, true))
        .map_err(|e| super::usage::ease_error(e, &args.ease))?;
    if args
        .output
        .extension()
        .is_none_or(|e| !e.eq_ignore_ascii_case("html"))
    {
        return Err(format!(
            "-o {}: the page must end in .html; did you mean {}?",
            args.output.display(),
            args.output.with_extension("html").display()
        ));
    }
    let stdin = std::path::Path::new(super::jobs::STDIO);
    if args.after.as_deref() == Some(stdin) && args.input == stdin {
        return Err("standard input (-) can be read once".into());
    }
    Ok(ease)
}

/// Warns, here and on the page, where the channels of the two files do
/// not correspond.
fn warn_differences(infos: &[ChannelInfo], others: &[ChannelInfo], section: &mut Section) {
    let differ = differences(infos, others);
    if let Some(first) = differ.first() {
        let more = match differ.len() {
            1 => String::new(),
            n => format!("; and {} more (on the page)", n - 1),
        };
        eprintln!(
            "warning: the two files do not correspond (channels are paired by animation and channel index): {first}{more}"
        );
    }
    section.warnings.extend(differ);
}

/// Adds to `section` the panel of each translation channel of `first`
/// (drawn over its pair in `second`, when given); a channel that cannot
/// be decoded is one of `faults`.
fn draw(
    first: (&Asset, &[ChannelInfo]),
    second: Option<(&Asset, &[ChannelInfo])>,
    ease: &Ease,
    section: &mut Section,
    faults: &mut Vec<String>,
) {
    let (asset, infos) = first;
    let translations = infos
        .iter()
        .filter(|i| i.target == Some(TargetPath::Translation))
        .count();
    for info in infos
        .iter()
        .filter(|i| i.target == Some(TargetPath::Translation))
    {
        let before = match asset.decode_channel(info) {
            Ok(c) => c,
            Err(e) => {
                faults.push(format!("{}; not drawn", said(&e, second.is_some())));
                continue;
            }
        };
        let after = second.and_then(|(s, o)| {
            o.iter()
                .find(|j| j.animation == info.animation && j.channel == info.channel)
                .filter(|j| j.target == Some(TargetPath::Translation))
                .and_then(|j| s.decode_channel(j).ok())
                .map(|c| c.track)
        });
        let mut p = panel(info, (&before.track, after.as_ref()), ease);
        p.column = crate::plot::column_for(translations);
        section.add(&p);
    }
}

/// Runs `gltf-pace plot`.
pub fn run(args: PlotArgs) -> anyhow::Result<ExitCode> {
    let ease = match check(&args) {
        Ok(e) => e,
        Err(e) => {
            eprintln!("error: {e}");
            return Ok(ExitCode::from(super::EXIT_USAGE));
        }
    };
    let first = super::input::load(&args.input)?;
    let second = args.after.as_deref().map(super::input::load).transpose()?;
    let title = match &args.after {
        Some(a) => format!("{} → {}", args.input.display(), a.display()),
        None => args.input.display().to_string(),
    };
    let mut section = Section {
        title: title.clone(),
        ..Section::default()
    };
    // faults confined to a channel: not drawn, said on the page and here
    let mut faults = Vec::new();
    let two = second.is_some();
    let infos = survey(&first, two, &mut faults)?;
    let others = match &second {
        Some(s) => Some(survey(s, two, &mut faults)?),
        None => None,
    };
    if let Some(o) = &others {
        warn_differences(&infos, o, &mut section);
    }
    let second = second.as_ref().zip(others.as_deref());
    draw((&first, &infos), second, &ease, &mut section, &mut faults);
    for f in &faults {
        eprintln!("warning: {f}");
    }
    section.warnings.extend(faults);
    let bytes = super::html::write(&args.output, &format!("gltf-pace plot {title}"), &[section])?;
    say!(
        "plots: {} ({:.1} MB)",
        args.output.display(),
        bytes as f64 / 1e6
    );
    Ok(ExitCode::SUCCESS)
}
