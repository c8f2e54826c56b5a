//! The asset side of [`reparam`](super::reparam()): which node each
//! channel moves and what is animated where ([`Scene`]), the tasks of the
//! parallel pass ([`plan`]), the faults found, the descendants that follow
//! a re-timed ancestor, and the edits committed once every channel is done.

use super::channel::{base_report, fault_report, retime_leader, Done};
use super::leader::{shares_sampler, Leader};
use super::outcome::Clock;
use super::report::{ChannelReport, Hint, Reason, Report, Status};
use super::{Options, ReparamError, Siblings};
use crate::gltf_io::{Asset, ChannelInfo, IoError, Owner, Rig, StagedKeys};
use crate::track::TargetPath;
use rayon::prelude::*;
use std::collections::{HashMap, HashSet};

/// A descendant warped with its ancestor's clock: (its channel index, the
/// leader's task index, its staged keys or, when it cannot be edited, a
/// note for the leader).
type Followed = (usize, usize, Option<StagedKeys>, String);

/// One unit of the parallel pass.
pub(super) enum Task<'a> {
    /// Re-time this translation channel.
    Leader(Leader<'a>),
    /// A translation channel left before anything is computed (its reason
    /// and note); decoded for its report.
    Left(&'a ChannelInfo, Reason, String, Option<Hint>),
    /// Any other channel: decoded only to check it.
    Check(&'a ChannelInfo),
}

/// What the parallel pass gave for one task.
pub(super) enum Outcome {
    Done(Done),
    /// A channel checked: `Some(message)` when it is broken.
    Checked(Option<String>),
}

/// The channels of one asset as [`reparam`] sees them: which node each
/// one moves, and what is animated where.
pub(super) struct Scene<'a> {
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

    /// For `--space world`, node `n` of animation `a`: its ancestors
    /// (nearest first), whether one of them is animated in another
    /// animation, and whether one has a translation channel here that
    /// `opts` selects (it is re-timed too).
    fn world_of(&self, opts: &Options, (a, n): (usize, usize)) -> (Vec<usize>, bool, bool) {
        let ancestors: Vec<usize> = self.rig.ancestors(n).collect();
        let elsewhere = self
            .animated
            .iter()
            .any(|&(b, m)| b != a && ancestors.contains(&m));
        let retimed = self.infos.iter().zip(&self.moves).any(|(c, m)| {
            c.animation == a
                && c.target == Some(TargetPath::Translation)
                && m.is_some_and(|m| ancestors.contains(&m))
                && selected(c, opts)
        });
        (ancestors, elsewhere, retimed)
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

impl<'a> Scene<'a> {
    /// The scene of the channels `infos` in `rig`; `broken_group`: the
    /// (animation, node) pairs of channels broken beyond decoding.
    pub(super) fn new(
        infos: &'a [ChannelInfo],
        rig: Rig,
        broken_group: &HashSet<(usize, usize)>,
    ) -> Scene<'a> {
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
        animated.extend(broken_group.iter().copied());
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
        Scene {
            infos,
            rig,
            moves,
            animated,
            above,
            above_joint,
        }
    }
}

/// Runs every task of `tasks` in parallel.
pub(super) fn run(
    asset: &Asset,
    tasks: &[Task<'_>],
    infos: &[ChannelInfo],
    opts: &Options,
) -> Result<Vec<Outcome>, ReparamError> {
    let outcomes: Vec<Result<Outcome, ReparamError>> = tasks
        .par_iter()
        .map(|task| run_task(asset, task, infos, opts))
        .collect();
    outcomes.into_iter().collect()
}

/// The channels broken beyond their own task (their index in `infos`),
/// found while decoding, with a warning each for the checked ones; the
/// strict error of the first, under `--strict`.
pub(super) fn faults(
    asset: &Asset,
    (tasks, results): (&[Task<'_>], &[Outcome]),
    infos: &[ChannelInfo],
    (opts, report): (&Options, &mut Report),
) -> Result<HashSet<usize>, ReparamError> {
    let mut broken: HashSet<usize> = HashSet::new();
    for (task, outcome) in tasks.iter().zip(results) {
        let fault = match (task, outcome) {
            (Task::Check(info), Outcome::Checked(Some(e))) => Some((*info, e.clone())),
            (Task::Leader(l), Outcome::Done(Done::Left(r))) if r.reason == Some(Reason::Fault) => {
                Some((l.info, r.notes.join("; ")))
            }
            (Task::Left(info, ..), Outcome::Done(Done::Left(r)))
                if r.reason == Some(Reason::Fault) =>
            {
                Some((*info, r.notes.join("; ")))
            }
            _ => None,
        };
        if let Some((info, message)) = fault {
            if opts.strict {
                return Err(strict_error(asset, task, info, &message));
            }
            broken.insert(index_of(infos, info));
        }
    }
    for outcome in results {
        if let Outcome::Checked(Some(e)) = outcome {
            report.warnings.push(format!("{e}; left as it is"));
            report.faults += 1;
        }
    }
    Ok(broken)
}

/// What the parallel pass gave, gathered: the channel reports, the keys to
/// commit, and the clock of each leader whose descendants follow it (task
/// index → clock and the leader's place in the reports).
pub(super) struct Gathered {
    pub channels: Vec<ChannelReport>,
    pub edits: Vec<StagedKeys>,
    pub clocks: HashMap<usize, (Clock, usize)>,
}

/// Gathers `results`, leaving the leaders `demoted` with their note and
/// warning of every channel left for a fault.
pub(super) fn gather(
    results: Vec<Outcome>,
    demoted: &HashMap<usize, String>,
    report: &mut Report,
) -> Gathered {
    let mut g = Gathered {
        channels: Vec::new(),
        edits: Vec::new(),
        clocks: HashMap::new(),
    };
    for (t, outcome) in results.into_iter().enumerate() {
        match outcome {
            Outcome::Done(Done::Retimed(mut rep, staged, clock)) => {
                if let Some(note) = demoted.get(&t) {
                    rep.leave(Reason::Fault, note.clone());
                    rep.status = Status::Left;
                    g.channels.push(*rep);
                    continue;
                }
                if let Some(c) = clock {
                    g.clocks.insert(t, (c, g.channels.len()));
                }
                g.channels.push(*rep);
                g.edits.extend(staged);
            }
            Outcome::Done(Done::Oriented(rep, staged)) => {
                g.channels.push(*rep);
                g.edits.push(staged);
            }
            Outcome::Done(Done::Left(rep)) => {
                if rep.reason == Some(Reason::Fault) {
                    let notes = rep.notes.join("; ");
                    report.warnings.push(format!("{}: {notes}", rep.place()));
                }
                g.channels.push(*rep);
            }
            Outcome::Checked(_) => {}
        }
    }
    g
}

/// Warps every follower (channel index, leader task index) with its
/// leader's clock, and notes it in the reports.
pub(super) fn warp_followers(
    asset: &Asset,
    infos: &[ChannelInfo],
    followers: &[(usize, usize)],
    g: &mut Gathered,
) -> Result<(), ReparamError> {
    let clocks = &g.clocks;
    let warped: Vec<Result<Followed, ReparamError>> = followers
        .par_iter()
        .map(|&(j, t)| {
            let info = &infos[j];
            let (clock, _) = &clocks[&t];
            if shares_sampler(info, infos) {
                let note = format!(
                    "{}: its sampler also drives another channel; left as it is",
                    info.place()
                );
                return Ok((j, t, None, note));
            }
            let ch = asset.decode_channel(info)?;
            let track = clock.warp(&ch.track, info.target);
            let staged = asset.stage_sampler_keys(info.animation, info.sampler, &track)?;
            Ok((j, t, Some(staged), String::new()))
        })
        .collect();
    for w in warped {
        let (j, t, staged, note) = w?;
        let at = g.clocks[&t].1;
        let leader_place = g.channels[at].place();
        match staged {
            Some(s) => {
                g.edits.push(s);
                g.channels[at].descendants.push(infos[j].place());
                let place = infos[j].place();
                if let Some(r) = g.channels.iter_mut().find(|r| r.place() == place) {
                    r.status = Status::Warped;
                    r.warped_by = Some(leader_place.clone());
                    r.notes.push(format!(
                        "moved with its re-timed ancestor's channel {leader_place}"
                    ));
                }
            }
            None => g.channels[at].notes.push(note),
        }
    }
    Ok(())
}

/// Writes `edits` into the document (staging checked every track against
/// its sampler; the caller discards the asset on error) and prunes what
/// nothing references any more.
pub(super) fn commit(
    asset: &mut Asset,
    edits: Vec<StagedKeys>,
    report: &mut Report,
) -> Result<(), ReparamError> {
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
    Ok(())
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

/// Why the translation channel `c` of node `n` is left before anything is
/// computed (a joint, a node that carries an animated skeleton, a node
/// with a broken channel), if it is.
fn left_early(
    scene: &Scene<'_>,
    (c, n): (&ChannelInfo, usize),
    opts: &Options,
    broken_group: &HashSet<(usize, usize)>,
) -> Option<(Reason, String, Option<Hint>)> {
    let a = c.animation;
    let named = opts
        .nodes
        .iter()
        .any(|s| s.matches(Some(n), c.node_name.as_deref()));
    let free = opts.joints || named;
    if !free && scene.rig.is_joint(n) {
        let note = "a skin joint, or a node inside a skin's joint hierarchy: left so the skeleton stays in step";
        return Some((Reason::Joint, note.to_string(), Some(Hint::Joints)));
    }
    if !free && scene.above_joint.contains(&(a, n)) {
        let note =
            "carries an animated skeleton, which would fall out of step with it: left as it is";
        let hint = Some(Hint::JointsAndSkeleton);
        return Some((Reason::Joint, note.to_string(), hint));
    }
    if broken_group.contains(&(a, n)) {
        let note = "a channel of its node in this animation is broken; left as it is";
        return Some((Reason::Fault, note.to_string(), None));
    }
    None
}

/// The tasks of the parallel pass, in channel order.
pub(super) fn plan<'a>(
    scene: &Scene<'a>,
    opts: &Options,
    broken_group: &HashSet<(usize, usize)>,
) -> Vec<Task<'a>> {
    let infos = scene.infos;
    let warp = opts.siblings == Siblings::Warp;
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
        if let Some((reason, note, hint)) = left_early(scene, (c, n), opts, broken_group) {
            tasks.push(Task::Left(c, reason, note, hint));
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
                taken[j] = warp;
                &infos[j]
            })
            .collect();
        let world = opts.world_space.then(|| scene.world_of(opts, (a, n)));
        let (ancestors, elsewhere, ancestor_retimed) = world.unwrap_or_default();
        tasks.push(Task::Leader(Leader {
            info: c,
            siblings,
            keep_clock: warp && scene.above.contains(&(a, n)),
            ancestors_animated: scene.ancestors_animated(a, n),
            ancestors,
            elsewhere,
            ancestor_retimed,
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

/// The re-timed leaders by (animation, node): their task index, the ones
/// `demoted` left out.
fn retimed_leaders(
    (tasks, results): (&[Task<'_>], &[Outcome]),
    demoted: &HashMap<usize, String>,
) -> HashMap<(usize, usize), usize> {
    tasks
        .iter()
        .zip(results)
        .enumerate()
        .filter_map(|(t, (task, r))| match (task, r) {
            (Task::Leader(l), Outcome::Done(Done::Retimed(..))) if !demoted.contains_key(&t) => {
                l.info.node.map(|n| ((l.info.animation, n), t))
            }
            _ => None,
        })
        .collect()
}

/// The leader task a channel of node `m` in animation `a` follows: that of
/// its nearest re-timed proper ancestor, unless its own node was re-timed.
fn leader_of(
    scene: &Scene<'_>,
    retimed: &HashMap<(usize, usize), usize>,
    (a, m): (usize, usize),
) -> Option<usize> {
    if retimed.contains_key(&(a, m)) {
        return None; // its own node's channel moves it
    }
    scene
        .rig
        .ancestors(m)
        .find_map(|p| retimed.get(&(a, p)).copied())
}

/// The channels that follow a re-timed ancestor: (channel index, task
/// index of the leader whose clock they follow), and the leaders that must
/// be left after all because a channel that would follow them is broken
/// (task index → note). Each animated channel follows the nearest
/// re-timed proper ancestor of its node, unless its own node was re-timed.
pub(super) fn followers(
    scene: &Scene<'_>,
    (tasks, results): (&[Task<'_>], &[Outcome]),
    opts: &Options,
    (broken, broken_group): (&HashSet<usize>, &HashSet<(usize, usize)>),
) -> (Vec<(usize, usize)>, HashMap<usize, String>) {
    let mut demoted: HashMap<usize, String> = HashMap::new();
    if opts.siblings == Siblings::Keep {
        return (Vec::new(), demoted);
    }
    let infos = scene.infos;
    loop {
        let retimed = retimed_leaders((tasks, results), &demoted);
        let follow = |a: usize, m: usize| leader_of(scene, &retimed, (a, m));
        // a broken channel that would follow a leader leaves the leader
        let mut changed = false;
        for &j in broken {
            if let Some(t) = scene.moves[j].and_then(|m| follow(infos[j].animation, m)) {
                let note = format!(
                    "{} moves with it and is broken; left as it is",
                    infos[j].place()
                );
                demoted.insert(t, note);
                changed = true;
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
                .filter_map(|j| Some((j, follow(infos[j].animation, scene.moves[j]?)?)))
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
