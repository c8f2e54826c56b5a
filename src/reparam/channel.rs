//! The glTF side of re-timing one translation channel: decode it and the
//! channels that move with it, hand the tracks to the passes
//! ([`super::rate::search`]), and stage the new keys in the asset; and the
//! report of a channel before anything is done to it.

use super::attempt::{Ask, Sibling};
use super::leader::{shares_sampler, Leader};
use super::look;
use super::measure::stats_of;
use super::outcome::{f32_bytes, report, Clock, Outcome, Retiming};
use super::report::{ChannelReport, Reason, Status};
use super::retime::Origin;
use super::{Options, ReparamError, Siblings};
use crate::gltf_io::{Asset, Channel, ChannelInfo, StagedKeys};
use crate::track::{Interpolation, Track};

/// What re-timing one translation channel gave.
pub(super) enum Done {
    /// New keys for it and its siblings, staged in the asset; the clock
    /// when its descendants may need it.
    Retimed(Box<ChannelReport>, Vec<StagedKeys>, Option<Clock>),
    /// Left as it is ([`ChannelReport::reason`]).
    Left(Box<ChannelReport>),
    /// Left as it is, but for the rotation `--orient` writes (staged).
    Oriented(Box<ChannelReport>, StagedKeys),
}

/// The report of a channel before anything is done to it; `asset` holds
/// its accessors, whose bytes it counts.
pub(super) fn base_report(ch: &Channel, asset: Option<&Asset>) -> ChannelReport {
    let bytes = asset.map_or(0, |a| {
        a.accessor_bytes(ch.input_accessor) + a.accessor_bytes(ch.output_accessor)
    });
    ChannelReport {
        bytes_in: bytes,
        bytes_out: bytes,
        animation: ch.info.animation,
        animation_name: ch.info.animation_name.clone(),
        channel: ch.info.channel,
        node: ch.info.node,
        node_name: ch.info.node_name.clone(),
        ..track_report(&ch.track)
    }
}

/// The report of a track outside any asset, before anything is done to
/// it: its place is animation 0, channel 0, no node.
fn track_report(track: &Track) -> ChannelReport {
    let (t0, t1) = track.time_range().unwrap_or((0.0, 0.0));
    // the whole channel as a player plays it (jumps left out)
    let before = stats_of(track);
    ChannelReport {
        animation: 0,
        animation_name: None,
        channel: 0,
        node: None,
        node_name: None,
        status: Status::Left,
        reason: None,
        notes: Vec::new(),
        missed: Vec::new(),
        miss_cause: None,
        hint: None,
        spline: None,
        ease: None,
        emit: None,
        interpolation_in: track.interpolation.as_gltf(),
        keys_in: track.len(),
        keys_out: track.len(),
        bytes_in: f32_bytes(track),
        bytes_out: f32_bytes(track),
        duration: t1 - t0,
        duration_after: None,
        length: None,
        speed_dev_before: before.map(|s| s.speed_dev),
        moving_speed_dev_before: before.map(|s| s.moving_speed_dev),
        speed_dev_after: None,
        moving_speed_dev_after: None,
        hold_time: None,
        keys_off: None,
        path_dev: None,
        tolerance: None,
        path_err: None,
        ease_err_before: None,
        ease_err: None,
        siblings: Vec::new(),
        descendants: Vec::new(),
        warped_by: None,
        path_dev_warn: crate::Targets::default().path_dev_warn,
    }
}

/// The report of a channel that could not be decoded: left, reason fault.
pub(super) fn fault_report(info: &ChannelInfo, error: &str) -> ChannelReport {
    let empty = Channel {
        info: info.clone(),
        input_accessor: 0,
        output_accessor: 0,
        track: Track {
            times: Vec::new(),
            width: 3,
            interpolation: Interpolation::Linear,
            values: Vec::new(),
        },
    };
    let mut rep = base_report(&empty, None);
    rep.leave(Reason::Fault, format!("{error}; left as it is"));
    rep
}

/// Re-times the translation channel of `leader` and its siblings and
/// stages their new keys in `asset`, or leaves them (see the module docs).
pub(super) fn retime_leader(
    asset: &Asset,
    leader: &Leader<'_>,
    all: &[ChannelInfo],
    opts: &Options,
) -> Result<Done, ReparamError> {
    let file = asset.name();
    let info = leader.info;
    let ch = match asset.decode_channel(info) {
        Ok(c) => c,
        Err(e) => return Ok(Done::Left(Box::new(fault_report(info, &e.detail())))),
    };
    let mut rep = base_report(&ch, Some(asset));
    // under --orient the rotation channel is written anew, not warped
    let frame = match look::frame(opts) {
        Some(Err(note)) => {
            rep.notes.push(note);
            None
        }
        f => f.and_then(Result::ok),
    };
    let rotation = frame.and(look::rotation_channel(info, &leader.siblings));
    // siblings are decoded (and so checked) whatever happens below
    let siblings = match siblings_of(asset, leader, rotation, opts) {
        Ok(s) => s,
        Err(note) => {
            rep.leave(Reason::Fault, note);
            return Ok(Done::Left(Box::new(rep)));
        }
    };
    let tracks: Vec<Sibling<'_>> = siblings.iter().map(|s| (&s.track, s.info.target)).collect();
    let ask = Ask {
        shared: shares_sampler(&ch.info, all),
        keep_clock: leader.keep_clock,
        ancestors_animated: leader.ancestors_animated,
    };
    let origin = Origin::Channel(file, &ch);
    let before = rep.moving_speed_dev_before;
    let (outcome, world) = super::world::search(
        asset,
        (leader, all),
        (&ch.track, &tracks),
        opts,
        (&origin, ask),
        before,
    )?;
    if let Some((all, moving)) = world.before {
        (rep.speed_dev_before, rep.moving_speed_dev_before) = (Some(all), Some(moving));
    }
    rep.notes.extend(world.notes);
    let world_keys = world.world;
    let mut rep = report(rep, &outcome, opts.targets.path_dev_warn);
    let Outcome::Retimed(r) = outcome else {
        // a path that already plays as asked still gets its rotation
        let moving = rep.reason == Some(Reason::NoImprovement);
        if let (Some(f), true) = (frame, moving) {
            if let Some(track) = look::rotation_track(&ch.track, &f) {
                let (staged, note) = look::stage(asset, (info, rotation), all, &track)?;
                rep.notes.push(note);
                if let Some(s) = staged {
                    return Ok(Done::Oriented(Box::new(rep), s));
                }
            }
        }
        return Ok(Done::Left(Box::new(rep)));
    };
    let look = frame.map(|f| (f, rotation));
    let keys = (&*r, world_keys.as_ref());
    let staged = stage_retimed(asset, (info, &siblings, all), keys, look, &mut rep)?;
    Ok(Done::Retimed(Box::new(rep), staged, r.clock))
}

/// The channels that move with `leader` under `opts`, decoded (not the
/// rotation `--orient` replaces), or the note that names a broken one.
fn siblings_of(
    asset: &Asset,
    leader: &Leader<'_>,
    rotation: Option<&ChannelInfo>,
    opts: &Options,
) -> Result<Vec<Channel>, String> {
    if opts.siblings != Siblings::Warp {
        return Ok(Vec::new());
    }
    let replaced = |s: &ChannelInfo| rotation.is_some_and(|r| std::ptr::eq(r, s));
    let decode = |s: &&ChannelInfo| {
        asset.decode_channel(s).map_err(|e| {
            format!(
                "{} moves with it and is broken: {}; left as it is",
                s.place(),
                e.detail()
            )
        })
    };
    leader
        .siblings
        .iter()
        .filter(|s| !replaced(s))
        .map(decode)
        .collect()
}

/// Stages the re-timed keys `r` of channel `info`, the rotation `look`
/// asks for (from the world keys and chain under `--space world`) and
/// the siblings' keys, noting in `rep` what was written or left.
fn stage_retimed(
    asset: &Asset,
    (info, siblings, all): (&ChannelInfo, &[Channel], &[ChannelInfo]),
    (r, world_keys): (&Retiming, Option<&(Track, crate::space::Chain)>),
    look: Option<(crate::orient::Frame, Option<&ChannelInfo>)>,
    rep: &mut ChannelReport,
) -> Result<Vec<StagedKeys>, ReparamError> {
    let mut staged = vec![asset.stage_sampler_keys(info.animation, info.sampler, &r.out)?];
    if let Some((f, rotation)) = look {
        let oriented = match world_keys {
            Some((keys, chain)) => {
                look::rotation_track(keys, &f).map(|t| look::in_parent(&t, chain))
            }
            None => look::rotation_track(&r.out, &f),
        };
        if let Some(track) = oriented {
            let (s, note) = look::stage(asset, (info, rotation), all, &track)?;
            staged.extend(s);
            rep.notes.push(note);
        }
    }
    for (sib, track) in siblings.iter().zip(&r.siblings) {
        let sib_place = sib.info.place();
        if shares_sampler(&sib.info, all) {
            rep.notes.push(format!(
                "{sib_place}: its sampler also drives another channel; left as it is"
            ));
            continue;
        }
        staged.push(asset.stage_sampler_keys(sib.info.animation, sib.info.sampler, track)?);
        rep.siblings.push(sib_place);
    }
    Ok(staged)
}

/// A re-timed track and its siblings.
pub(super) type WithSiblings = (Track, Vec<Track>);

/// A track outside any asset re-timed (see [`super::retime_track`]): its
/// report, and when re-timed its new keys and its siblings'.
pub(super) fn retime_alone(
    track: &Track,
    siblings: &[Sibling<'_>],
    opts: &Options,
) -> Result<(ChannelReport, Option<WithSiblings>), ReparamError> {
    let rep = track_report(track);
    let before = rep.moving_speed_dev_before;
    let outcome = super::rate::search(
        track,
        siblings,
        opts,
        (&Origin::Track, Ask::default()),
        before,
    )?;
    let rep = report(rep, &outcome, opts.targets.path_dev_warn);
    Ok(match outcome {
        Outcome::Retimed(r) => (rep, Some((r.out, r.siblings))),
        Outcome::Left(_) => (rep, None),
    })
}
