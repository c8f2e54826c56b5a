//! `gltf-pace inspect IN [--json]`: every animation channel, and for
//! translation channels the played path length and speed statistics
//! (`crate::metrics::speed_stats`).

use crate::gltf_io::{Asset, Channel};
use crate::metrics::{speed_stats, SpeedStats};
use serde::Serialize;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `gltf-pace inspect`.
#[derive(Debug, clap::Args)]
pub struct InspectArgs {
    /// Input asset (.gltf or .glb), or - for standard input.
    pub input: PathBuf,
    /// Print JSON (schema in docs/io.md) instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Version of the `--json` schema; raised on any incompatible change.
const SCHEMA_VERSION: u32 = 1;

/// `inspect --json`.
#[derive(Serialize)]
pub(super) struct Report {
    schema: u32,
    file: String,
    animations: Vec<AnimationReport>,
    /// What loading passed over, then the channels of other paths left
    /// out (also in their entries).
    warnings: Vec<String>,
    /// How many of `warnings` loading gave.
    #[serde(skip)]
    loaded: usize,
}

#[derive(Serialize)]
struct AnimationReport {
    index: usize,
    name: Option<String>,
    channels: Vec<ChannelReport>,
}

#[derive(Serialize)]
struct ChannelReport {
    channel: usize,
    sampler: Option<usize>,
    node: Option<usize>,
    node_name: Option<String>,
    path: Option<String>,
    interpolation: Option<&'static str>,
    keys: Option<usize>,
    /// Bytes of the channel's time and value accessors, tightly packed.
    bytes: Option<usize>,
    time_start: Option<f64>,
    time_end: Option<f64>,
    speed: Option<SpeedStats>,
    /// What is wrong with a channel that cannot be read (then the figures
    /// it would give are null).
    #[serde(skip_serializing_if = "Option::is_none")]
    fault: Option<String>,
}

fn channel_report(asset: &Asset, c: &Channel) -> ChannelReport {
    let (time_start, time_end) = c.track.time_range().unwrap_or((0.0, 0.0));
    let speed = (c.info.path == "translation")
        .then(|| speed_stats(&c.track))
        .flatten();
    ChannelReport {
        channel: c.info.channel,
        sampler: Some(c.info.sampler),
        node: c.info.node,
        node_name: c.info.node_name.clone(),
        path: Some(c.info.path.clone()),
        interpolation: Some(c.track.interpolation.as_gltf()),
        keys: Some(c.track.len()),
        bytes: Some(
            asset.accessor_bytes(c.input_accessor) + asset.accessor_bytes(c.output_accessor),
        ),
        time_start: Some(time_start),
        time_end: Some(time_end),
        speed,
        fault: None,
    }
}

/// The entry of a channel that cannot be read: what is known of it and
/// the fault.
fn broken(asset: &Asset, (animation, channel): (usize, usize), fault: String) -> ChannelReport {
    let at = |key: &str| {
        asset
            .document()
            .pointer(&format!("/animations/{animation}/channels/{channel}/{key}"))
    };
    let node = at("target/node")
        .and_then(serde_json::Value::as_u64)
        .map(|n| n as usize);
    ChannelReport {
        channel,
        sampler: at("sampler")
            .and_then(serde_json::Value::as_u64)
            .map(|s| s as usize),
        node,
        node_name: node
            .and_then(|n| asset.document().pointer(&format!("/nodes/{n}/name")))
            .and_then(serde_json::Value::as_str)
            .map(String::from),
        path: at("target/path")
            .and_then(serde_json::Value::as_str)
            .map(String::from),
        interpolation: None,
        keys: None,
        bytes: None,
        time_start: None,
        time_end: None,
        speed: None,
        fault: Some(fault),
    }
}

/// The report of `asset`: every channel, a broken one with its fault.
pub(super) fn build(asset: &Asset, file: String) -> anyhow::Result<Report> {
    // one channel decoded at a time, so memory holds one track, not all
    let (infos, faults) = asset.channel_survey()?;
    let mut channels: Vec<(usize, ChannelReport)> = Vec::new();
    let mut warnings = asset.load_warnings().to_vec();
    let loaded = warnings.len();
    for f in faults {
        let r = broken(asset, (f.animation, f.channel), f.error.detail());
        channels.push((f.animation, r));
    }
    for info in infos {
        match asset.decode_channel(&info) {
            Ok(c) => channels.push((c.info.animation, channel_report(asset, &c))),
            Err(e) => {
                if info.target.is_none() {
                    warnings.push(info.left_out(&e));
                }
                let r = broken(asset, (info.animation, info.channel), e.detail());
                channels.push((info.animation, r));
            }
        }
    }
    channels.sort_by_key(|(a, r)| (*a, r.channel));
    let names = asset
        .document()
        .get("animations")
        .and_then(|a| a.as_array())
        .map(|a| {
            a.iter()
                .map(|x| x.get("name").and_then(|n| n.as_str()).map(String::from))
                .collect::<Vec<_>>()
        })
        .unwrap_or_default();
    let mut per_animation: Vec<Vec<ChannelReport>> = names.iter().map(|_| Vec::new()).collect();
    for (a, r) in channels {
        if let Some(list) = per_animation.get_mut(a) {
            list.push(r);
        }
    }
    let animations = names
        .into_iter()
        .zip(per_animation)
        .enumerate()
        .map(|(index, (name, channels))| AnimationReport {
            index,
            name,
            channels,
        })
        .collect();
    Ok(Report {
        schema: SCHEMA_VERSION,
        file,
        animations,
        warnings,
        loaded,
    })
}

/// What the speed columns mean, printed under a table that has them.
const LEGEND: &str = "speed_dev: the largest |v / v moving - 1| while moving (holds left out); holds: seconds standing still; v moving: length over the time moving (--json adds the whole-clip figures)";

/// A translation's speed columns: length, speed_dev, holds, v moving,
/// v min, v max.
fn speed_columns(s: &SpeedStats) -> String {
    let moving = s.duration - s.hold_time;
    let v = if moving > 0.0 { s.length / moving } else { 0.0 };
    let holds = if s.hold_time > 0.0 {
        format!("{:.3}", s.hold_time)
    } else {
        "-".into()
    };
    format!(
        "{:>10.4} {:>9.2e} {holds:>9} {v:>9.4} {:>9.4} {:>9.4}",
        s.length, s.moving_speed_dev, s.min_speed, s.max_speed
    )
}

/// One channel's row of the table (a broken one's with its fault).
fn channel_row(c: &ChannelReport) -> String {
    let node = match (c.node, &c.node_name) {
        (Some(i), Some(n)) => format!("{i} {n}"),
        (Some(i), None) => i.to_string(),
        (None, _) => "-".to_string(),
    };
    let node: String = node.chars().take(20).collect();
    let path = c.path.as_deref().unwrap_or("-");
    if let Some(fault) = &c.fault {
        return format!("  {:>3} {node:<20} {path:<12} fault: {fault}", c.channel);
    }
    let times = match (c.time_start, c.time_end) {
        (Some(a), Some(b)) => format!("{a:.3}..{b:.3}"),
        _ => "-".into(),
    };
    format!(
        "  {:>3} {:<20} {:<12} {:<11} {:>6} {:>8} {:>17} {}",
        c.channel,
        node,
        path,
        c.interpolation.unwrap_or("-"),
        c.keys.map_or("-".into(), |k| k.to_string()),
        c.bytes.map_or("-".into(), |b| b.to_string()),
        times,
        c.speed.as_ref().map(speed_columns).unwrap_or_default()
    )
}

/// Prints the table: an animation's heading and column names, then a row
/// per channel; the legend when a row has speeds, then the warnings.
fn print_table(r: &Report) {
    say!("{}", r.file);
    if r.animations.is_empty() {
        say!("  no animations");
    }
    let mut speeds = false;
    for a in &r.animations {
        say!(
            "animation {} {}",
            a.index,
            a.name
                .as_deref()
                .map(|n| format!("{n:?}"))
                .unwrap_or_default()
        );
        say!(
            "  {:>3} {:<20} {:<12} {:<11} {:>6} {:>8} {:>17} {:>10} {:>9} {:>9} {:>9} {:>9} {:>9}",
            "ch",
            "node",
            "path",
            "interp",
            "keys",
            "bytes",
            "time [s]",
            "length",
            "speed_dev",
            "holds [s]",
            "v moving",
            "v min",
            "v max"
        );
        for c in &a.channels {
            speeds |= c.fault.is_none() && c.speed.is_some();
            say!("{}", channel_row(c));
        }
    }
    if speeds {
        say!("{LEGEND}");
    }
    // a channel's fault is in its row
    for w in &r.warnings[..r.loaded] {
        say!("warning: {w}");
    }
}

/// Loads the input (a file, or `-` for standard input), decodes every
/// channel and prints the table or JSON; a broken channel is listed with
/// its fault (exit 0).
pub fn run(args: InspectArgs) -> anyhow::Result<ExitCode> {
    let asset = super::input::load(&args.input)?;
    let report = build(&asset, asset.name().to_string())?;
    if args.json {
        say!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_table(&report);
    }
    Ok(ExitCode::SUCCESS)
}
