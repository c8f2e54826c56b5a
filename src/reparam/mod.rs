//! The main job on one asset: re-time every selected translation channel
//! for constant speed or an ease, and its node's other channels with it.
//!
//! For each selected channel: fit the path ([`crate::curve::fit`]),
//! measure it ([`ArcLengthMap`]), build the time warp from the ease over
//! the channel's own time range ([`TimeWarp`]), emit new keys
//! ([`crate::emit`]), re-time the node's rotation/scale/weights channels
//! of the same animation with the same warp ([`crate::siblings`]), and
//! write them back as new accessors ([`Asset::stage_sampler_keys`] in the
//! channel's parallel task, [`Asset::commit_sampler_keys`] after all
//! succeeded); then drop what nothing references any more
//! ([`Asset::prune_unused`]). Channels are decoded one at a time, inside
//! their task ([`Asset::decode_channel`]), so memory holds the channels
//! being worked on, not the asset's whole animation data.
//!
//! ```
//! use gltf_pace::gltf_io::{Asset, SaveOptions};
//! use gltf_pace::reparam::{reparam, Options};
//!
//! let mut asset = Asset::load("fixtures/cubic_path.glb".as_ref())?;
//! let report = reparam(&mut asset, &Options::default())?;
//! let ch = &report.channels[0];
//! assert!(ch.speed_dev_before.unwrap() > 1.0); // keys placed unevenly
//! assert!(ch.speed_dev_after.unwrap() < 1e-4); // now constant speed
//! let out = std::env::temp_dir().join("gltf-pace-doc-example.glb");
//! asset.save(&out, &SaveOptions::default())?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use crate::arclen::{ArcLengthMap, ArcLengthOptions};
use crate::curve::{fit, Keys, SplineKind};
use crate::ease::{Ease, EaseError, EaseSpec};
use crate::emit::{emit_keys, f32_ulp, Emit, Timing};
use crate::gltf_io::{Asset, Channel, ChannelInfo, IoError, StagedKeys};
use crate::measure::{ease_err, keys_off, speed_stats};
use crate::retime::{moving_clock_keys, Holds, TimeWarp};
use crate::siblings::{warp_sibling, Clock};
use crate::track::{Interpolation, TargetPath};
use rayon::prelude::*;
use serde::Serialize;

/// Which spline to fit (`--spline`).
#[derive(Debug, Clone, PartialEq, Default)]
pub enum SplineChoice {
    /// CUBICSPLINE input keeps its own Hermite curve; LINEAR input becomes
    /// centripetal Catmull–Rom; STEP channels are left alone.
    #[default]
    Auto,
    /// This family for every selected channel (STEP channels included).
    Kind(SplineKind),
}

/// What happens to the node's other channels (`--siblings`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Siblings {
    /// Re-time rotation, scale and weights with the same warp.
    #[default]
    Warp,
    /// Leave them as they are.
    Keep,
}

impl std::str::FromStr for Siblings {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "warp" => Ok(Siblings::Warp),
            "keep" => Ok(Siblings::Keep),
            _ => Err(format!(
                "unknown siblings mode '{s}' (expected warp or keep)"
            )),
        }
    }
}

/// A node or animation named by index or by name (`--node`, `--animation`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Selector {
    /// By index.
    Index(usize),
    /// By `name`.
    Name(String),
}

impl Selector {
    /// Parses a number as an index, anything else as a name.
    pub fn parse(s: &str) -> Selector {
        s.parse()
            .map(Selector::Index)
            .unwrap_or_else(|_| Selector::Name(s.to_string()))
    }

    fn matches(&self, index: Option<usize>, name: Option<&str>) -> bool {
        match self {
            Selector::Index(i) => index == Some(*i),
            Selector::Name(n) => name == Some(n.as_str()),
        }
    }
}

/// Everything `reparam` needs to know; `Options::default()` equals the
/// command-line defaults (without `-v` or `--report`).
#[derive(Debug, Clone)]
pub struct Options {
    /// The spline family.
    pub spline: SplineChoice,
    /// The distance-time function.
    pub ease: EaseSpec,
    /// Accept eases that back up (back, elastic, bounce).
    pub allow_backtrack: bool,
    /// Output key rate or count.
    pub timing: Timing,
    /// Output interpolation.
    pub emit: Emit,
    /// Arc-length and inverse method and accuracy.
    pub arc_length: ArcLengthOptions,
    /// The node's other channels.
    pub siblings: Siblings,
    /// Zero-length stretches.
    pub holds: Holds,
    /// Only these nodes (any of them); empty: all.
    pub nodes: Vec<Selector>,
    /// Only these animations (any of them); empty: all.
    pub animations: Vec<Selector>,
    /// Which measures of the output the report carries. No flag sets it:
    /// the command line asks for [`Measures::All`] when it prints or
    /// writes them (`-v`, `--report`, `--dry-run`), else for
    /// [`Measures::Speed`] (the default), which is all its one-line
    /// summary shows.
    pub measures: Measures,
}

/// Which measures of the output ([`crate::measure`]) `reparam` computes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Measures {
    /// speed_dev before and after, moving speed_dev and hold time only
    /// (`keys_off` and `ease_err` stay `None`).
    #[default]
    Speed,
    /// Also `keys_off` and `ease_err`: about 15 % of the CPU time on long
    /// channels (the benchmark's 10,000-key ones).
    All,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            spline: SplineChoice::Auto,
            ease: crate::ease::parse("constant").expect("the constant ease parses"),
            allow_backtrack: false,
            timing: Timing::default(),
            emit: Emit::default(),
            arc_length: ArcLengthOptions::default(),
            siblings: Siblings::default(),
            holds: Holds::default(),
            nodes: Vec::new(),
            animations: Vec::new(),
            measures: Measures::default(),
        }
    }
}

/// What happened to one translation channel.
#[derive(Debug, Clone, Serialize)]
pub struct ChannelReport {
    /// Animation index.
    pub animation: usize,
    /// Animation name.
    pub animation_name: Option<String>,
    /// Channel index within the animation.
    pub channel: usize,
    /// Target node index.
    pub node: Option<usize>,
    /// Target node name.
    pub node_name: Option<String>,
    /// `"retimed"` or `"skipped"`.
    pub status: &'static str,
    /// Why a channel was skipped, or other remarks.
    pub notes: Vec<String>,
    /// The measures of the output above their targets, one line each, and
    /// the likely cause when it is known (empty when every target is met
    /// or the channel was not re-timed).
    pub missed: Vec<String>,
    /// Spline family used (CLI name).
    pub spline: Option<String>,
    /// Ease used (canonical spec).
    pub ease: Option<String>,
    /// Output interpolation.
    pub emit: Option<&'static str>,
    /// Input interpolation.
    pub interpolation_in: &'static str,
    /// Keys before.
    pub keys_in: usize,
    /// Keys after (equal to `keys_in` when skipped).
    pub keys_out: usize,
    /// Duration in seconds (kept).
    pub duration: f64,
    /// Fitted path length in scene units.
    pub length: Option<f64>,
    /// Played speed_dev of the input (DESIGN.md measures).
    pub speed_dev_before: Option<f64>,
    /// Played speed_dev of the output.
    pub speed_dev_after: Option<f64>,
    /// Played speed_dev of the output while moving (holds left out).
    pub moving_speed_dev_after: Option<f64>,
    /// Seconds the output stands still in holds.
    pub hold_time: Option<f64>,
    /// Farthest input key from the played output path, fraction of length.
    pub keys_off: Option<f64>,
    /// Largest gap between played and requested normalized distance.
    pub ease_err: Option<f64>,
    /// Sibling channels re-timed with this one (`animations[a].channels[c]` paths).
    pub siblings: Vec<String>,
}

/// The outcome of [`reparam`] on one asset.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Report {
    /// One entry per translation channel considered.
    pub channels: Vec<ChannelReport>,
    /// Remarks about the asset as a whole (e.g. channels left out when decoding).
    pub warnings: Vec<String>,
}

/// Why `reparam` failed on an asset. Nothing is changed when it fails.
#[derive(Debug, thiserror::Error)]
pub enum ReparamError {
    /// The asset could not be decoded or edited.
    #[error(transparent)]
    Io(#[from] IoError),
    /// The ease could not be built for a channel (e.g. smooth-keys backs up).
    #[error("{file}: {place}: {source}")]
    Ease {
        /// The asset.
        file: String,
        /// `animations[a].channels[c]`.
        place: String,
        /// The cause.
        source: EaseError,
    },
    /// Keys the spline cannot be fitted through.
    #[error("{file}: {place} (accessor {accessor}): {reason}")]
    Keys {
        /// The asset.
        file: String,
        /// `animations[a].channels[c]`.
        place: String,
        /// The output accessor.
        accessor: usize,
        /// What is wrong.
        reason: String,
    },
}

/// What the parallel pass found for one channel.
enum Outcome {
    /// A selected translation channel: its report and its keys (and its
    /// siblings'), staged in the asset.
    Retimed(Box<ChannelReport>, Vec<StagedKeys>),
    /// Another channel, decoded only to check it (a warning when a
    /// non-core channel could not be decoded and is left out).
    Checked(Option<String>),
    /// A sibling a selected translation channel decodes and re-times.
    Sibling,
}

/// True when `s` is one of the channels re-timed with translation
/// channel `t` (same animation and node, rotation, scale or weights).
fn is_sibling(t: &ChannelInfo, s: &ChannelInfo) -> bool {
    s.animation == t.animation
        && s.node == t.node
        && s.channel != t.channel
        && matches!(
            s.target,
            Some(TargetPath::Rotation | TargetPath::Scale | TargetPath::Weights)
        )
}

/// Re-times the selected translation channels of `asset` per `opts` and
/// returns what was done. On error the asset's document is left
/// unchanged.
///
/// Every channel is decoded once, in parallel (rayon), in a task of its
/// own or of the translation channel it is a sibling of; each task turns
/// its results straight into f32 bytes stored with the asset
/// ([`Asset::stage_sampler_keys`]) and drops its f64 tracks, so memory
/// holds only the channels being worked on. The staged keys are then
/// written into the document in channel order
/// ([`Asset::commit_sampler_keys`]) and orphans pruned.
pub fn reparam(asset: &mut Asset, opts: &Options) -> Result<Report, ReparamError> {
    let file = asset.name().to_string();
    let infos = asset.channel_infos()?;
    let task = |c: &ChannelInfo| c.target == Some(TargetPath::Translation) && selected(c, opts);
    // (animation, node) of every selected translation channel
    let moving: std::collections::HashSet<(usize, Option<usize>)> = infos
        .iter()
        .filter(|c| task(c))
        .map(|c| (c.animation, c.node))
        .collect();
    let sibling = |c: &ChannelInfo| {
        opts.siblings == Siblings::Warp
            && !task(c)
            && moving.contains(&(c.animation, c.node))
            && matches!(
                c.target,
                Some(TargetPath::Rotation | TargetPath::Scale | TargetPath::Weights)
            )
    };
    let shared: &Asset = asset;
    let outcomes: Vec<Result<Outcome, ReparamError>> = infos
        .par_iter()
        .map(|info| {
            if task(info) {
                let (rep, staged) = retime_channel(shared, &file, info, &infos, opts)?;
                Ok(Outcome::Retimed(Box::new(rep), staged))
            } else if sibling(info) {
                Ok(Outcome::Sibling)
            } else {
                match shared.decode_channel(info) {
                    Ok(_) => Ok(Outcome::Checked(None)),
                    Err(e) if info.target.is_none() => {
                        Ok(Outcome::Checked(Some(info.left_out(&e))))
                    }
                    Err(e) => Err(e.into()),
                }
            }
        })
        .collect();
    let mut report = Report::default();
    let mut edits: Vec<StagedKeys> = Vec::new();
    for outcome in outcomes {
        match outcome? {
            Outcome::Retimed(entry, staged) => {
                report.channels.push(*entry);
                edits.extend(staged);
            }
            Outcome::Checked(Some(w)) => report.warnings.push(w),
            Outcome::Checked(None) | Outcome::Sibling => {}
        }
    }
    // every channel succeeded: now edit (staging checked every track
    // against its sampler; the caller discards the asset on error)
    let edited = !edits.is_empty();
    for e in edits {
        asset.commit_sampler_keys(e)?;
    }
    if edited {
        let pruned = asset.prune_unused();
        if !pruned.skipped_for.is_empty() {
            report.warnings.push(format!(
                "unused accessors kept: extension(s) {} may refer to them",
                pruned.skipped_for.join(", ")
            ));
        }
    }
    Ok(report)
}

fn selected(ch: &ChannelInfo, opts: &Options) -> bool {
    let node_ok = opts.nodes.is_empty()
        || opts
            .nodes
            .iter()
            .any(|s| s.matches(ch.node, ch.node_name.as_deref()));
    let anim_ok = opts.animations.is_empty()
        || opts
            .animations
            .iter()
            .any(|s| s.matches(Some(ch.animation), ch.animation_name.as_deref()));
    node_ok && anim_ok
}

fn base_report(ch: &Channel) -> ChannelReport {
    let (t0, t1) = ch.track.time_range().unwrap_or((0.0, 0.0));
    ChannelReport {
        animation: ch.info.animation,
        animation_name: ch.info.animation_name.clone(),
        channel: ch.info.channel,
        node: ch.info.node,
        node_name: ch.info.node_name.clone(),
        status: "skipped",
        notes: Vec::new(),
        missed: Vec::new(),
        spline: None,
        ease: None,
        emit: None,
        interpolation_in: ch.track.interpolation.as_gltf(),
        keys_in: ch.track.len(),
        keys_out: ch.track.len(),
        duration: t1 - t0,
        length: None,
        speed_dev_before: speed_stats(&ch.track).map(|s| s.speed_dev),
        speed_dev_after: None,
        moving_speed_dev_after: None,
        hold_time: None,
        keys_off: None,
        ease_err: None,
        siblings: Vec::new(),
    }
}

/// Played speed_dev while moving that LINEAR output is made to stay
/// within under constant speed (dimensionless, as shared/DESIGN.md
/// defines the measure).
pub const LINEAR_SPEED_TARGET: f64 = 1e-4;

/// [`LINEAR_SPEED_TARGET`] for CUBICSPLINE output (dimensionless).
pub const CUBIC_SPEED_TARGET: f64 = 3e-4;

/// keys_off that the output of an interpolating spline is made to stay
/// within (fraction of the path length).
pub const KEYS_OFF_TARGET: f64 = 1e-4;

/// ease_err that the output is made to stay within (fraction of the path
/// length).
pub const EASE_ERR_TARGET: f64 = 1e-3;

/// The lines of [`ChannelReport::missed`]: the measures of `rep` above
/// their targets, with the likely cause: input keyed about as densely as
/// the output (`density`: input and output key counts; the output
/// resamples what lies between its keys, and more keys follow it),
/// coordinates (of the input keys `points`) whose f32 steps are a large
/// part of a key interval's chord (`2·ulp/chord`, the floor of nearest
/// rounding), or, for CUBICSPLINE output, a turn sharper than one
/// Hermite interval can follow (LINEAR output keys its apex).
fn missed_targets(
    rep: &ChannelReport,
    constant_speed: bool,
    (keys_in, keys_out): (usize, usize),
    points: &[glam::DVec3],
) -> Vec<String> {
    let speed_target = if rep.emit == Some("CUBICSPLINE") {
        CUBIC_SPEED_TARGET
    } else {
        LINEAR_SPEED_TARGET
    };
    let mut missed = Vec::new();
    if let Some(dev) = rep
        .moving_speed_dev_after
        .filter(|&d| constant_speed && d > speed_target)
    {
        missed.push(format!(
            "plays {dev:.2e} off constant speed while moving, above the {speed_target:.0e} target"
        ));
    }
    if let Some(off) = rep.keys_off.filter(|&o| o > KEYS_OFF_TARGET) {
        missed.push(format!("an input key is {off:.2e} of the length off the played path, above the {KEYS_OFF_TARGET:.0e} target"));
    }
    if let Some(err) = rep.ease_err.filter(|&e| e > EASE_ERR_TARGET) {
        missed.push(format!(
            "follows the ease within {err:.2e}, above the {EASE_ERR_TARGET:.0e} target"
        ));
    }
    if missed.is_empty() {
        return missed;
    }
    let scale = points
        .iter()
        .fold(0.0f64, |a, p| a.max(p.abs().max_element()));
    let chord = rep.length.unwrap_or(0.0) / keys_out.saturating_sub(1).max(1) as f64;
    let floor = 2.0 * f32_ulp(scale) / chord;
    let cause = if 4 * keys_in >= keys_out {
        format!("the input has {keys_in} keys for {keys_out} output keys: the output resamples the path between its keys, and more keys (a higher --fps, or --samples) follow it more closely")
    } else if floor > speed_target {
        format!("one f32 step of coordinates near {scale:.2e} is {:.1e} of a key interval's chord ({chord:.2e}), and a chord's two ends round by up to a step each", 0.5 * floor)
    } else if rep.emit == Some("CUBICSPLINE") && rep.keys_off.is_none_or(|o| o <= KEYS_OFF_TARGET) {
        "where the path turns within a small part of a frame (a tight turn or near-cusp) one CUBICSPLINE interval cannot follow it at the target speed; LINEAR output (--emit linear) puts a key at such a turn's apex".to_string()
    } else {
        return missed;
    };
    missed.push(cause);
    missed
}

/// True when another channel of the same animation uses `ch`'s sampler:
/// editing it would re-time that channel too.
fn shares_sampler(c: &ChannelInfo, all: &[ChannelInfo]) -> bool {
    all.iter()
        .any(|o| o.animation == c.animation && o.sampler == c.sampler && o.channel != c.channel)
}

/// Decodes one translation channel and its siblings, re-times them and
/// stages their new keys in `asset`.
fn retime_channel(
    asset: &Asset,
    file: &str,
    info: &ChannelInfo,
    all: &[ChannelInfo],
    opts: &Options,
) -> Result<(ChannelReport, Vec<StagedKeys>), ReparamError> {
    let ch = &asset.decode_channel(info)?;
    // siblings are decoded (and so checked) whatever happens below
    let siblings: Vec<Channel> = if opts.siblings == Siblings::Warp {
        all.iter()
            .filter(|s| is_sibling(info, s))
            .map(|s| asset.decode_channel(s))
            .collect::<Result<_, _>>()?
    } else {
        Vec::new()
    };
    let mut rep = base_report(ch);
    let place = ch.info.place();
    let kind = match (&opts.spline, ch.track.interpolation) {
        (SplineChoice::Kind(k), _) => k.clone(),
        (SplineChoice::Auto, Interpolation::CubicSpline) => SplineKind::Hermite,
        (SplineChoice::Auto, Interpolation::Linear) => SplineKind::Centripetal,
        (SplineChoice::Auto, Interpolation::Step) => {
            rep.notes
                .push("STEP channel left alone (give --spline to re-time it)".into());
            return Ok((rep, Vec::new()));
        }
    };
    if ch.track.len() < 2 {
        rep.notes.push("a single key: left as it is".into());
        return Ok((rep, Vec::new()));
    }
    if shares_sampler(&ch.info, all) {
        rep.notes
            .push("its sampler also drives another channel; left as it is".into());
        return Ok((rep, Vec::new()));
    }
    let points = ch.track.points().ok_or_else(|| ReparamError::Keys {
        file: file.into(),
        place: place.clone(),
        accessor: ch.output_accessor,
        reason: format!("translation with {} components per key", ch.track.width),
    })?;
    let tangents = ch.track.tangents();
    let keys = Keys {
        times: &ch.track.times,
        points: &points,
        tangents: tangents.as_ref().map(|(a, b)| (a.as_slice(), b.as_slice())),
    };
    let path = fit(&keys, &kind).map_err(|e| ReparamError::Keys {
        file: file.into(),
        place: place.clone(),
        accessor: ch.output_accessor,
        reason: e.to_string(),
    })?;
    let map = ArcLengthMap::new(&path, &opts.arc_length);
    rep.spline = Some(kind.cli_name().to_string());
    rep.length = Some(map.total());
    if map.total() <= 0.0 {
        rep.notes
            .push("zero length: the node never moves; left as it is".into());
        return Ok((rep, Vec::new()));
    }
    let key_profile = opts
        .ease
        .needs_keys()
        .then(|| moving_clock_keys(&path, &map, opts.holds));
    let ease: Ease = opts
        .ease
        .build(key_profile.as_deref(), opts.allow_backtrack)
        .map_err(|source| ReparamError::Ease {
            file: file.into(),
            place: place.clone(),
            source,
        })?;
    let warp = TimeWarp::new(&path, &map, &ease, opts.holds).map_err(|e| ReparamError::Keys {
        file: file.into(),
        place: place.clone(),
        accessor: ch.output_accessor,
        reason: e.to_string(),
    })?;
    let (out, path_times) = emit_keys(&path, &warp, opts.timing, opts.emit);
    let times = out.times.clone();
    rep.status = "retimed";
    rep.ease = Some(ease.name());
    rep.emit = Some(out.interpolation.as_gltf());
    rep.keys_out = out.len();
    let after = speed_stats(&out);
    rep.speed_dev_after = after.map(|s| s.speed_dev);
    rep.moving_speed_dev_after = after.map(|s| s.moving_speed_dev);
    rep.hold_time = after.map(|s| s.hold_time);
    if opts.measures == Measures::All {
        if kind.is_interpolating() {
            rep.keys_off = keys_off(&out, &points);
        }
        if warp.holds().is_empty() {
            rep.ease_err = ease_err(&out, |t| ease.distance(t));
        }
    }
    let density = (ch.track.len(), out.len());
    rep.missed = missed_targets(&rep, ease.is_constant(), density, &points);
    // the siblings follow the translation's keys where they sit off the
    // warp (LINEAR), as long as those move forward along the path
    let clock = match &path_times {
        Some(pt) if pt.windows(2).all(|w| w[1] >= w[0]) => Clock::Keys {
            output: &times,
            path: pt,
        },
        _ => Clock::Warp(&warp),
    };
    let mut staged = vec![asset.stage_sampler_keys(ch.info.animation, ch.info.sampler, &out)?];
    drop(out);
    for sib in &siblings {
        let sib_place = sib.info.place();
        if shares_sampler(&sib.info, all) {
            rep.notes.push(format!(
                "{sib_place}: its sampler also drives another channel; left as it is"
            ));
            continue;
        }
        let target = sib.info.target.expect("filtered on a core target");
        let track = warp_sibling(&sib.track, target, &clock, &times);
        staged.push(asset.stage_sampler_keys(sib.info.animation, sib.info.sampler, &track)?);
        rep.siblings.push(sib_place);
    }
    Ok((rep, staged))
}
