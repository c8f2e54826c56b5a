//! The main job on one asset: re-time the translation channels a user
//! means as paths for constant speed or an ease, move what hangs on them
//! with them, and leave everything else exactly as it was.
//!
//! # What is re-timed
//!
//! A translation channel of a camera, light or object node, selected by
//! [`Options::nodes`] and [`Options::animations`] (all when empty). Left
//! byte-identical, each with a [`Reason`] in its report:
//!
//! - skin joints and every node of a joint hierarchy (the joints, their
//!   descendants, the skeleton root and the armature above them),
//!   and a node that carries an animated skeleton, unless
//!   [`Options::joints`] or the node is named ([`Reason::Joint`]);
//! - a channel whose sampler, or that of a channel that must move with
//!   it, is broken ([`Reason::Fault`]; a warning names the place, and
//!   [`Options::strict`] makes it an error);
//! - STEP channels under [`SplineChoice::Auto`], a single key, a path of
//!   zero length, a sampler that drives another channel too;
//! - a channel that moves within 1024 f32 steps of its
//!   coordinates ([`Reason::Jitter`]);
//! - a channel whose new keys would not play within 1e-3 of
//!   the request, nor 100 times closer than the input
//!   ([`Reason::NoImprovement`]): a channel is never played worse.
//!
//! # What moves with a re-timed channel
//!
//! Under [`Siblings::Warp`], the node's rotation, scale and weights
//! channels of the same animation, `KHR_animation_pointer` channels of the
//! node and of its camera and light (a zoom stays where it was on the
//! path), and every animated descendant in the same animation that is not
//! re-timed itself (a camera that turns on an empty that follows the path)
//! are re-timed by the same clock ([`crate::siblings`]). A jump (a key
//! time repeated) splits a channel into pieces re-timed on their own; the
//! later key of the jump is written at the next f32 time.
//!
//! For each re-timed channel: fit the path ([`CubicPath::fit`](crate::curve::CubicPath::fit)),
//! measure it ([`ArcLengthMap`](crate::arclen::ArcLengthMap)), build the
//! warp from the ease ([`TimeWarp`](crate::retime::TimeWarp)), emit new keys
//! ([`crate::emit`]), measure them as a player plays them
//! ([`crate::metrics`]), and stage them as new accessors
//! ([`Asset::stage_sampler_keys`]) in the channel's parallel task; the
//! staged keys are committed after every channel is done
//! ([`Asset::commit_sampler_keys`]), and what nothing references any more
//! is pruned ([`Asset::prune_unused`]).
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
mod measure;
mod outcome;
mod rate;
mod report;
mod retime;
mod select;

pub use report::{ChannelReport, Hint, Miss, MissCause, Reason, Report, Status};

use crate::arclen::ArcLengthOptions;
use crate::curve::SplineKind;
use crate::ease::{EaseError, EaseSpec};
use crate::emit::Timing;
use crate::gltf_io::{Asset, ChannelInfo, IoError, Owner, Rig, StagedKeys};
use crate::retime::Holds;
use crate::targets::Targets;
use crate::track::{Interpolation, TargetPath, Track};
use channel::{base_report, fault_report, retime_leader, shares_sampler, Done, Leader};
use outcome::Clock;
use rayon::prelude::*;
use std::collections::{HashMap, HashSet};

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

/// A descendant warped with its ancestor's clock: (its channel index, the
/// leader's task index, its staged keys or, when it cannot be edited, a
/// note for the leader).
type Followed = (usize, usize, Option<StagedKeys>, String);

/// A translation track re-timed on its own ([`retime_track`]).
#[derive(Debug, Clone)]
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

/// One unit of the parallel pass.
enum Task<'a> {
    /// Re-time this translation channel.
    Leader(Leader<'a>),
    /// A translation channel left before anything is computed (its reason
    /// and note); decoded for its report.
    Left(&'a ChannelInfo, report::Reason, String, Option<Hint>),
    /// Any other channel: decoded only to check it.
    Check(&'a ChannelInfo),
}

/// What the parallel pass gave for one task.
enum Outcome {
    Done(Done),
    /// A channel checked: `Some(message)` when it is broken.
    Checked(Option<String>),
}

/// The channels of one asset as [`reparam`] sees them: which node each
/// one moves, and what is animated where.
struct Scene<'a> {
    infos: &'a [ChannelInfo],
    rig: Rig,
    /// The node each channel moves: its target node, or the one node that
    /// carries the camera or light a pointer animates.
    moves: Vec<Option<usize>>,
    /// (animation, node) pairs with a channel (broken ones too).
    animated: HashSet<(usize, usize)>,
    /// (animation, node) pairs with an animated proper descendant.
    above: HashSet<(usize, usize)>,
    /// ... with an animated descendant in a joint hierarchy.
    above_joint: HashSet<(usize, usize)>,
}

impl Scene<'_> {
    /// True when an ancestor of `node` is animated in `animation`.
    fn ancestors_animated(&self, animation: usize, node: usize) -> bool {
        self.rig
            .ancestors(node)
            .any(|p| self.animated.contains(&(animation, p)))
    }

    /// True when channel `j` moves with a translation channel of its node:
    /// rotation, scale, weights, or a pointer to a property of its camera
    /// or light.
    fn is_sibling_kind(&self, j: usize) -> bool {
        let c = &self.infos[j];
        matches!(
            c.target,
            Some(TargetPath::Rotation | TargetPath::Scale | TargetPath::Weights)
        ) || (c.target.is_none() && c.owner.is_some())
    }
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
    let rig = asset.rig();
    let moves: Vec<Option<usize>> = infos
        .iter()
        .map(|c| {
            c.node.or(match c.owner {
                Some(Owner::Camera(k)) => rig.camera_node(k),
                Some(Owner::Light(l)) => rig.light_node(l),
                None => None,
            })
        })
        .collect();
    let mut animated: HashSet<(usize, usize)> = infos
        .iter()
        .zip(&moves)
        .filter_map(|(c, m)| m.map(|n| (c.animation, n)))
        .collect();
    animated.extend(
        structural
            .iter()
            .filter_map(|f| f.node.map(|n| (f.animation, n))),
    );
    // (animation, node) pairs with an animated descendant, and with an
    // animated joint-hierarchy descendant
    let mut above = HashSet::new();
    let mut above_joint = HashSet::new();
    for &(a, m) in &animated {
        for p in rig.ancestors(m) {
            above.insert((a, p));
            if rig.is_joint(m) {
                above_joint.insert((a, p));
            }
        }
    }
    let scene = Scene {
        infos: &infos,
        rig,
        moves,
        animated,
        above,
        above_joint,
    };
    let broken_group: HashSet<(usize, usize)> = structural
        .iter()
        .filter_map(|f| f.node.map(|n| (f.animation, n)))
        .collect();
    let tasks = plan(&scene, opts, &broken_group);
    let shared: &Asset = asset;
    let outcomes: Vec<Result<Outcome, ReparamError>> = tasks
        .par_iter()
        .map(|task| run_task(shared, task, &infos, opts))
        .collect();
    let mut results: Vec<Outcome> = Vec::with_capacity(outcomes.len());
    for o in outcomes {
        results.push(o?);
    }
    // faults found while decoding
    let mut broken: HashSet<usize> = HashSet::new();
    for (task, outcome) in tasks.iter().zip(&results) {
        let fault = match (task, outcome) {
            (Task::Check(info), Outcome::Checked(Some(e))) => Some((info, e.clone())),
            (Task::Leader(l), Outcome::Done(Done::Left(r)))
                if r.reason == Some(report::Reason::Fault) =>
            {
                Some((&l.info, r.notes.join("; ")))
            }
            (Task::Left(info, ..), Outcome::Done(Done::Left(r)))
                if r.reason == Some(report::Reason::Fault) =>
            {
                Some((info, r.notes.join("; ")))
            }
            _ => None,
        };
        if let Some((info, message)) = fault {
            if opts.strict {
                return Err(strict_error(asset, task, info, &message));
            }
            broken.insert(index_of(&infos, info));
        }
    }
    for outcome in &results {
        if let Outcome::Checked(Some(e)) = outcome {
            report.warnings.push(format!("{e}; left as it is"));
            report.faults += 1;
        }
    }
    // which re-timed node each remaining animated channel follows
    let (followers, demoted) = followers(&scene, &tasks, &results, opts, &broken, &broken_group);
    let mut channels: Vec<ChannelReport> = Vec::new();
    let mut edits: Vec<StagedKeys> = Vec::new();
    let mut clocks: HashMap<usize, (Clock, usize)> = HashMap::new();
    for (t, outcome) in results.into_iter().enumerate() {
        match outcome {
            Outcome::Done(Done::Retimed(mut rep, staged, clock)) => {
                if let Some(note) = demoted.get(&t) {
                    rep.leave(report::Reason::Fault, note.clone());
                    rep.status = Status::Left;
                    channels.push(*rep);
                    continue;
                }
                if let Some(c) = clock {
                    clocks.insert(t, (c, channels.len()));
                }
                channels.push(*rep);
                edits.extend(staged);
            }
            Outcome::Done(Done::Left(rep)) => {
                if rep.reason == Some(report::Reason::Fault) {
                    let notes = rep.notes.join("; ");
                    report.warnings.push(format!("{}: {notes}", rep.place()));
                }
                channels.push(*rep);
            }
            Outcome::Checked(_) => {}
        }
    }
    // descendants, warped with their re-timed ancestor's clock
    let warped: Vec<Result<Followed, ReparamError>> = followers
        .par_iter()
        .map(|&(j, t)| {
            let info = &infos[j];
            let (table, _) = &clocks[&t];
            if shares_sampler(info, &infos) {
                let note = format!(
                    "{}: its sampler also drives another channel; left as it is",
                    info.place()
                );
                return Ok((j, t, None, note));
            }
            let ch = asset.decode_channel(info)?;
            let track = table.warp(&ch.track, info.target);
            let staged = asset.stage_sampler_keys(info.animation, info.sampler, &track)?;
            Ok((j, t, Some(staged), String::new()))
        })
        .collect();
    for w in warped {
        let (j, t, staged, note) = w?;
        let (_, at) = &clocks[&t];
        let leader_place = channels[*at].place();
        match staged {
            Some(s) => {
                edits.push(s);
                channels[*at].descendants.push(infos[j].place());
                let place = infos[j].place();
                if let Some(r) = channels.iter_mut().find(|r| r.place() == place) {
                    r.status = Status::Warped;
                    r.warped_by = Some(leader_place.clone());
                    r.notes.push(format!(
                        "moved with its re-timed ancestor's channel {leader_place}"
                    ));
                }
            }
            None => channels[*at].notes.push(note),
        }
    }
    report.channels = channels;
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

/// The error `--strict` makes of the fault `message` of `task`'s channel
/// `info`: a channel's own decoding error as it is (it names the file
/// once), else the note, which says no more that the channel is left (the
/// file fails and nothing is written).
fn strict_error(asset: &Asset, task: &Task<'_>, info: &ChannelInfo, message: &str) -> ReparamError {
    let siblings = match task {
        Task::Leader(l) => &l.siblings[..],
        _ => &[],
    };
    let decoded = std::iter::once(info)
        .chain(siblings.iter().copied())
        .find_map(|c| asset.decode_channel(c).err());
    let error = decoded.unwrap_or_else(|| {
        let what = message.trim_end_matches("; left as it is");
        IoError::invalid(asset.name(), info.place(), what)
    });
    error.into()
}

/// The index of `info` in `infos` (they are the same values).
fn index_of(infos: &[ChannelInfo], info: &ChannelInfo) -> usize {
    infos
        .iter()
        .position(|c| c.animation == info.animation && c.channel == info.channel)
        .expect("a channel of the survey")
}

/// The tasks of the parallel pass, in channel order.
fn plan<'a>(
    scene: &Scene<'a>,
    opts: &Options,
    broken_group: &HashSet<(usize, usize)>,
) -> Vec<Task<'a>> {
    let infos = scene.infos;
    let named = |c: &ChannelInfo, n: usize| {
        opts.nodes
            .iter()
            .any(|s| s.matches(Some(n), c.node_name.as_deref()))
    };
    let mut taken = vec![false; infos.len()];
    let mut tasks = Vec::with_capacity(infos.len());
    for (i, c) in infos.iter().enumerate() {
        let Some(n) = scene.moves[i].filter(|_| c.target == Some(TargetPath::Translation)) else {
            continue;
        };
        if !selected(c, opts) {
            continue;
        }
        let a = c.animation;
        taken[i] = true;
        let free = opts.joints || named(c, n);
        if !free && scene.rig.is_joint(n) {
            let note = "a skin joint, or a node inside a skin's joint hierarchy: left so the skeleton stays in step".to_string();
            tasks.push(Task::Left(
                c,
                report::Reason::Joint,
                note,
                Some(Hint::Joints),
            ));
            continue;
        }
        if !free && scene.above_joint.contains(&(a, n)) {
            let note =
                "carries an animated skeleton, which would fall out of step with it: left as it is"
                    .to_string();
            let hint = Some(Hint::JointsAndSkeleton);
            tasks.push(Task::Left(c, report::Reason::Joint, note, hint));
            continue;
        }
        if broken_group.contains(&(a, n)) {
            let note =
                "a channel of its node in this animation is broken; left as it is".to_string();
            tasks.push(Task::Left(c, report::Reason::Fault, note, None));
            continue;
        }
        let siblings: Vec<&ChannelInfo> = (0..infos.len())
            .filter(|&j| {
                j != i
                    && infos[j].animation == a
                    && scene.moves[j] == Some(n)
                    && scene.is_sibling_kind(j)
            })
            .collect::<Vec<_>>()
            .into_iter()
            .map(|j| {
                taken[j] = opts.siblings == Siblings::Warp;
                &infos[j]
            })
            .collect();
        tasks.push(Task::Leader(Leader {
            info: c,
            siblings,
            keep_clock: opts.siblings == Siblings::Warp && scene.above.contains(&(a, n)),
            ancestors_animated: scene.ancestors_animated(a, n),
        }));
    }
    for (j, c) in infos.iter().enumerate() {
        if !taken[j] {
            tasks.push(Task::Check(c));
        }
    }
    tasks
}

/// Runs one task of [`plan`].
fn run_task(
    asset: &Asset,
    task: &Task<'_>,
    infos: &[ChannelInfo],
    opts: &Options,
) -> Result<Outcome, ReparamError> {
    Ok(match task {
        Task::Leader(l) => Outcome::Done(retime_leader(asset, l, infos, opts)?),
        Task::Left(info, reason, note, hint) => {
            let rep = match asset.decode_channel(info) {
                Ok(ch) => {
                    let mut rep = base_report(&ch, Some(asset));
                    rep.leave(*reason, note.clone());
                    rep.hint = *hint;
                    rep
                }
                Err(e) => fault_report(info, &e.detail()),
            };
            Outcome::Done(Done::Left(Box::new(rep)))
        }
        Task::Check(info) => Outcome::Checked(asset.decode_channel(info).err().map(|e| e.detail())),
    })
}

/// The channels that follow a re-timed ancestor: (channel index, task
/// index of the leader whose clock they follow), and the leaders that must
/// be left after all because a channel that would follow them is broken
/// (task index → note). Each animated channel follows the nearest
/// re-timed proper ancestor of its node, unless its own node was re-timed.
fn followers(
    scene: &Scene<'_>,
    tasks: &[Task<'_>],
    results: &[Outcome],
    opts: &Options,
    broken: &HashSet<usize>,
    broken_group: &HashSet<(usize, usize)>,
) -> (Vec<(usize, usize)>, HashMap<usize, String>) {
    let mut demoted: HashMap<usize, String> = HashMap::new();
    if opts.siblings == Siblings::Keep {
        return (Vec::new(), demoted);
    }
    let infos = scene.infos;
    loop {
        // (animation, node) → leader task, for the re-timed ones
        let retimed: HashMap<(usize, usize), usize> = tasks
            .iter()
            .zip(results)
            .enumerate()
            .filter_map(|(t, (task, r))| match (task, r) {
                (Task::Leader(l), Outcome::Done(Done::Retimed(..)))
                    if !demoted.contains_key(&t) =>
                {
                    l.info.node.map(|n| ((l.info.animation, n), t))
                }
                _ => None,
            })
            .collect();
        let follow = |a: usize, m: usize| -> Option<usize> {
            if retimed.contains_key(&(a, m)) {
                return None; // its own node's channel moves it
            }
            scene
                .rig
                .ancestors(m)
                .find_map(|p| retimed.get(&(a, p)).copied())
        };
        // a broken channel that would follow a leader leaves the leader
        let mut changed = false;
        for &j in broken {
            if let Some(m) = scene.moves[j] {
                if let Some(t) = follow(infos[j].animation, m) {
                    demoted.insert(
                        t,
                        format!(
                            "{} moves with it and is broken; left as it is",
                            infos[j].place()
                        ),
                    );
                    changed = true;
                }
            }
        }
        for &(a, m) in broken_group {
            if let Some(t) = follow(a, m) {
                demoted.entry(t).or_insert_with(|| {
                    "a channel of an animated descendant is broken; left as it is".to_string()
                });
                changed = true;
            }
        }
        if !changed {
            let out = (0..infos.len())
                .filter(|j| !broken.contains(j))
                .filter_map(|j| {
                    let m = scene.moves[j]?;
                    let t = follow(infos[j].animation, m)?;
                    Some((j, t))
                })
                .collect();
            return (out, demoted);
        }
    }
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
