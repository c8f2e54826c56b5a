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
    /// Input asset (.gltf or .glb).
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
    warnings: Vec<String>,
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
    sampler: usize,
    node: Option<usize>,
    node_name: Option<String>,
    path: String,
    interpolation: &'static str,
    keys: usize,
    /// Bytes of the channel's time and value accessors, tightly packed.
    bytes: usize,
    time_start: f64,
    time_end: f64,
    speed: Option<SpeedStats>,
}

fn channel_report(asset: &Asset, c: &Channel) -> ChannelReport {
    let (time_start, time_end) = c.track.time_range().unwrap_or((0.0, 0.0));
    let speed = (c.info.path == "translation")
        .then(|| speed_stats(&c.track))
        .flatten();
    ChannelReport {
        channel: c.info.channel,
        sampler: c.info.sampler,
        node: c.info.node,
        node_name: c.info.node_name.clone(),
        path: c.info.path.clone(),
        interpolation: c.track.interpolation.as_gltf(),
        keys: c.track.len(),
        bytes: asset.accessor_bytes(c.input_accessor) + asset.accessor_bytes(c.output_accessor),
        time_start,
        time_end,
        speed,
    }
}

/// What `inspect` shows of `asset`, `file` naming it.
pub(super) fn build(asset: &Asset, file: String) -> anyhow::Result<Report> {
    // one channel decoded at a time, so memory holds one track, not all
    // (as Asset::channels_with_warnings does, channel by channel)
    let mut channels: Vec<(usize, ChannelReport)> = Vec::new();
    let mut warnings = Vec::new();
    for info in asset.channel_infos()? {
        match asset.decode_channel(&info) {
            Ok(c) => channels.push((c.info.animation, channel_report(asset, &c))),
            Err(e) if info.target.is_none() => warnings.push(info.left_out(&e)),
            Err(e) => return Err(e.into()),
        }
    }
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
    })
}

fn print_table(r: &Report) {
    println!("{}", r.file);
    if r.animations.is_empty() {
        println!("  no animations");
    }
    for a in &r.animations {
        println!(
            "animation {} {}",
            a.index,
            a.name
                .as_deref()
                .map(|n| format!("{n:?}"))
                .unwrap_or_default()
        );
        println!(
            "  {:>3} {:<20} {:<12} {:<11} {:>6} {:>8} {:>17} {:>10} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9}",
            "ch",
            "node",
            "path",
            "interp",
            "keys",
            "bytes",
            "time [s]",
            "length",
            "v min",
            "v max",
            "v mean",
            "speed_dev",
            "moving",
            "cv"
        );
        for c in &a.channels {
            let node = match (c.node, &c.node_name) {
                (Some(i), Some(n)) => format!("{i} {n}"),
                (Some(i), None) => i.to_string(),
                (None, _) => "-".to_string(),
            };
            let node: String = node.chars().take(20).collect();
            let times = format!("{:.3}..{:.3}", c.time_start, c.time_end);
            let speed = match &c.speed {
                Some(s) => format!(
                    "{:>10.4} {:>9.4} {:>9.4} {:>9.4} {:>9.2e} {:>9.2e} {:>9.2e}",
                    s.length,
                    s.min_speed,
                    s.max_speed,
                    s.mean_speed,
                    s.speed_dev,
                    s.moving_speed_dev,
                    s.cv
                ),
                None => String::new(),
            };
            println!(
                "  {:>3} {:<20} {:<12} {:<11} {:>6} {:>8} {:>17} {}",
                c.channel, node, c.path, c.interpolation, c.keys, c.bytes, times, speed
            );
        }
    }
    for w in &r.warnings {
        println!("warning: {w}");
    }
}

/// Loads the input, decodes every channel and prints the table or JSON.
pub fn run(args: InspectArgs) -> anyhow::Result<ExitCode> {
    let asset = Asset::load(&args.input)?;
    let report = build(&asset, args.input.display().to_string())?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_table(&report);
    }
    Ok(ExitCode::SUCCESS)
}
