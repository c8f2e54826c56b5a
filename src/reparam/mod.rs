//! The main job on one asset: re-time the translation channels a user
//! means as paths for constant speed or an ease, move what hangs on them
//! with them, and leave everything else exactly as it was. What is left and
//! why is in docs/retiming.md ("Special inputs") and [`Reason`].
//!
//! | pass | file | what it does |
//! |---|---|---|
//! | scene | `scene.rs` | plans the channels of an asset, runs them in parallel, commits the keys |
//! | leader | `leader.rs` | one translation channel the plan re-times, with what moves with it |
//! | select | `select.rs` | a reason to leave a channel, or its pieces to re-time |
//! | retime | `retime.rs` | fits, measures, warps and emits one piece |
//! | pace | `pace.rs` | each piece's output time range under `--speed` or `--duration` |
//! | measure | `measure.rs` | the new keys as a player plays them |
//! | accept | `accept.rs` | the improve-or-leave rule |
//! | rate | `rate.rs` | the search over the key rate of a LINEAR channel |
//! | attempt | `attempt.rs` | one channel's tries, from select to accept |
//! | channel | `channel.rs` | the glTF side of one channel: decode, hand on, stage |
//! | look | `look.rs` | `--orient`: the rotation that looks along the travel, staged |
//! | outcome | `outcome.rs` | the typed result the passes hand on, and its report |
//! | report | `report.rs` | the serde report, built once at the end |
//! | world | `world.rs` | `--space world`: the world path re-timed, written in the parent's space |
//! | doubled | `doubled.rs` | key times written twice, merged |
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

mod accept;
mod attempt;
mod channel;
mod doubled;
mod leader;
mod look;
mod measure;
mod outcome;
mod pace;
mod rate;
mod report;
mod retime;
mod scene;
mod select;
mod world;

pub use report::{ChannelReport, Hint, Miss, MissCause, Reason, Report, Status};

use crate::arclen::ArcLengthOptions;
use crate::curve::SplineKind;
use crate::ease::{EaseError, EaseSpec};
use crate::emit::Timing;
use crate::gltf_io::{Asset, IoError};
use crate::retime::Holds;
use crate::targets::Targets;
use crate::track::{Interpolation, TargetPath, Track};
use std::collections::HashSet;

/// Which spline to fit (`--spline`).
#[derive(Debug, Clone, PartialEq, Default)]
pub enum SplineChoice {
    /// CUBICSPLINE input keeps its own Hermite curve; LINEAR input becomes
    /// the shape-preserving spline; STEP channels are left alone.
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

crate::names::named!(Siblings, "siblings mode", { Warp => "warp", Keep => "keep" });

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

    /// True when this selects the object of `index` named `name`.
    pub fn matches(&self, index: Option<usize>, name: Option<&str>) -> bool {
        match self {
            Selector::Index(i) => index == Some(*i),
            Selector::Name(n) => name == Some(n.as_str()),
        }
    }
}

/// Everything `reparam` needs to know; `Options::default()` equals the
/// command-line defaults (without `-v` or `--report`).
#[derive(Debug, Clone)]
#[non_exhaustive]
pub struct Options {
    /// The spline family.
    pub spline: SplineChoice,
    /// The distance-time function.
    pub ease: EaseSpec,
    /// Accept eases that back up (back, elastic, bounce).
    pub allow_backtrack: bool,
    /// Output key rate or count.
    pub timing: Timing,
    /// Output interpolation: LINEAR, or CUBICSPLINE (STEP is not emitted:
    /// it plays as LINEAR here).
    pub emit: Interpolation,
    /// Arc-length and inverse method and accuracy.
    pub arc_length: ArcLengthOptions,
    /// The node's other channels.
    pub siblings: Siblings,
    /// Zero-length stretches.
    pub holds: Holds,
    /// Fit a path whose last key is its first as a closed loop, smooth
    /// across the seam (`--loop auto`); `false` fits it open (`--loop no`).
    pub loops: bool,
    /// Only these nodes (any of them); empty: all.
    pub nodes: Vec<Selector>,
    /// Only these animations (any of them); empty: all.
    pub animations: Vec<Selector>,
    /// Re-time skin joints and nodes inside a joint hierarchy too
    /// (`--joints`); a node named in `nodes` is selected either way.
    pub joints: bool,
    /// A fault confined to one channel fails the asset (`--strict`)
    /// instead of leaving that channel with a warning.
    pub strict: bool,
    /// Most keys one channel may be given (`--max-keys`); a channel that
    /// would take more is left as a fault.
    pub max_keys: usize,
    /// The quality a re-timed channel is held to, and every tolerance
    /// derived from it (`--target`).
    pub targets: Targets,
    /// The moving part's speed, scene units per second (`--speed`): it
    /// takes length / speed, holds keeping their durations; `None`: the
    /// channel keeps its duration.
    pub speed: Option<f64>,
    /// The whole channel's duration, seconds, holds included
    /// (`--duration`); not used when `speed` is set.
    pub duration: Option<f64>,
    /// Write the re-timed node's rotation so that it looks along its
    /// direction of travel (`--orient`), over its rotation channel in the
    /// animation or into a new one; its other siblings are warped as
    /// `siblings` says.
    pub orient: bool,
    /// The node's axis that looks along the travel (`--forward`): −Z,
    /// where glTF cameras and lights look.
    pub forward: [f64; 3],
    /// The node's axis kept toward the same axis of its parent's space
    /// (`--up`), so it does not roll: +Y.
    pub up: [f64; 3],
    /// Roll into turns, degrees per unit of signed curvature (per scene
    /// unit; `--bank`); 0: none.
    pub bank: f64,
    /// Re-time a node whose ancestors are animated in the same animation
    /// on its world path, their played transforms composed (`--space
    /// world`); `false`: in its parent's space (`--space local`).
    pub world_space: bool,
}

/// [`Options::max_keys`] by default: 3,000,000 keys, 28 hours at 30 keys
/// per second (a channel of 10⁶ input keys over 9 hours plans 2·10⁶).
/// It bounds the memory one channel takes while it is computed, about
/// 740 bytes per key (743 MB for that channel), to about 2.2 GB.
pub const DEFAULT_MAX_KEYS: usize = 3_000_000;

impl Default for Options {
    fn default() -> Self {
        Options {
            spline: SplineChoice::Auto,
            ease: crate::ease::EaseSpec::parse("constant").expect("the constant ease parses"),
            allow_backtrack: false,
            timing: Timing::default(),
            emit: Interpolation::Linear,
            arc_length: ArcLengthOptions::default(),
            siblings: Siblings::default(),
            holds: Holds::default(),
            loops: true,
            nodes: Vec::new(),
            animations: Vec::new(),
            joints: false,
            strict: false,
            max_keys: DEFAULT_MAX_KEYS,
            targets: Targets::default(),
            speed: None,
            duration: None,
            orient: false,
            forward: [0.0, 0.0, -1.0],
            up: [0.0, 1.0, 0.0],
            bank: 0.0,
            world_space: false,
        }
    }
}

/// Why `reparam` failed on an asset. Nothing is changed when it fails.
#[derive(Debug, thiserror::Error)]
pub enum ReparamError {
    /// The asset could not be decoded or edited, or (with
    /// [`Options::strict`]) a channel is broken.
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
    /// A track given on its own ([`retime_track`]) cannot be re-timed:
    /// keys the spline cannot be fitted through, or an ease that cannot be
    /// built for them.
    #[error("the track cannot be re-timed: {0}")]
    Track(#[source] TrackError),
    /// Keys the spline cannot be fitted through, or a warp that cannot be
    /// built for them.
    #[error("{file}: {place} (accessor {accessor}): {source}")]
    Keys {
        /// The asset.
        file: String,
        /// `animations[a].channels[c]`.
        place: String,
        /// The output accessor.
        accessor: usize,
        /// What is wrong ([`crate::curve::CurveError`],
        /// [`crate::retime::WarpError`] or [`EaseError`]).
        source: TrackError,
    },
}

/// Why keys cannot be re-timed: the error of the stage that refused them.
pub(crate) type TrackError = Box<dyn std::error::Error + Send + Sync>;

/// A translation track re-timed on its own ([`retime_track`]).
#[derive(Debug, Clone)]
#[non_exhaustive]
pub struct Retimed {
    /// What was done and measured; its place (animation, channel, node)
    /// is that of a track outside any asset: 0, 0 and none.
    pub report: ChannelReport,
    /// The new keys, `None` when the track was left
    /// ([`ChannelReport::reason`] says why).
    pub track: Option<Track>,
    /// The siblings re-timed by the same clock, in the order given (empty
    /// when the track was left).
    pub siblings: Vec<Track>,
}

/// Re-times one translation track for `opts`, glTF aside: the same
/// checks, pieces, measures and rule of improving clearly as [`reparam`]
/// applies to each channel, with `siblings` (each with its target path:
/// rotations play by slerp) re-timed by its clock. Selectors, joints and
/// the asset's structure do not apply.
///
/// ```
/// use gltf_pace::{retime_track, Interpolation, Options, Track};
///
/// // a straight 3-unit move keyed unevenly over 2 s
/// let track = Track {
///     times: vec![0.0, 0.2, 2.0],
///     width: 3,
///     interpolation: Interpolation::Linear,
///     values: vec![0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 3.0, 0.0, 0.0],
/// };
/// let done = retime_track(&track, &[], &Options::default())?;
/// assert!(done.report.moving_speed_dev_after.unwrap() < 1e-4);
/// assert!(done.track.is_some());
/// # Ok::<(), gltf_pace::ReparamError>(())
/// ```
pub fn retime_track(
    track: &Track,
    siblings: &[(&Track, TargetPath)],
    opts: &Options,
) -> Result<Retimed, ReparamError> {
    let siblings: Vec<attempt::Sibling<'_>> = siblings.iter().map(|&(t, p)| (t, Some(p))).collect();
    let (report, out) = channel::retime_alone(track, &siblings, opts)?;
    let (track, siblings) = match out {
        Some((t, s)) => (Some(t), s),
        None => (None, Vec::new()),
    };
    Ok(Retimed {
        report,
        track,
        siblings,
    })
}

/// Re-times the translation channels of `asset` that `opts` selects (see
/// the module docs) and returns what was done. On error the asset's
/// document is left unchanged.
///
/// Every channel is decoded in parallel (rayon), in a task of its own or
/// of the translation channel it moves with; each task turns its results
/// straight into f32 bytes stored with the asset
/// ([`Asset::stage_sampler_keys`]) and drops its f64 tracks, so memory
/// holds only the channels being worked on. Animated descendants of a
/// re-timed node are warped in a second pass, with its clock. The staged
/// keys are then written into the document and orphans pruned.
pub fn reparam(asset: &mut Asset, opts: &Options) -> Result<Report, ReparamError> {
    let (infos, mut structural) = asset.channel_survey()?;
    let mut report = Report::default();
    report
        .warnings
        .extend(asset.load_warnings().iter().cloned());
    if opts.strict && !structural.is_empty() {
        return Err(structural.swap_remove(0).error.into());
    }
    for f in &structural {
        report
            .warnings
            .push(format!("{}; left as it is", f.error.detail()));
    }
    report.faults += structural.len();
    let broken_group: HashSet<(usize, usize)> = structural
        .iter()
        .filter_map(|f| f.node.map(|n| (f.animation, n)))
        .collect();
    let scene = scene::Scene::new(&infos, asset.rig(), &broken_group);
    let tasks = scene::plan(&scene, opts, &broken_group);
    let results = scene::run(asset, &tasks, &infos, opts)?;
    let broken = scene::faults(asset, (&tasks, &results), &infos, (opts, &mut report))?;
    // which re-timed node each remaining animated channel follows
    let faulty = (&broken, &broken_group);
    let (followers, demoted) = scene::followers(&scene, (&tasks, &results), opts, faulty);
    let mut gathered = scene::gather(results, &demoted, &mut report);
    scene::warp_followers(asset, &infos, &followers, &mut gathered)?;
    report.channels = std::mem::take(&mut gathered.channels);
    scene::commit(asset, gathered.edits, &mut report)?;
    Ok(report)
}
