//! The `look` pass (`--orient`): the rotation channel of a node that
//! looks along its direction of travel, from its translation keys as they
//! will play ([`crate::orient`] does the maths), written over the node's
//! rotation channel in the same animation or into a new one.

use super::leader::shares_sampler;
use super::{Options, ReparamError};
use crate::curve::CubicSegment;
use crate::gltf_io::{Asset, ChannelInfo, StagedKeys};
use crate::orient::{orient, signed_curvature, Frame, Travel};
use crate::track::{Interpolation, TargetPath, Track};
use glam::DVec3;

/// The frame `opts` asks for, `None` when it does not orient; the error
/// names axes that cannot make one.
pub(super) fn frame(opts: &Options) -> Option<Result<Frame, String>> {
    opts.orient.then(|| {
        let (f, u) = (DVec3::from(opts.forward), DVec3::from(opts.up));
        Frame::new(f, u, opts.bank).ok_or_else(|| {
            format!("the forward axis {f} and up axis {u} do not make a frame (zero, parallel or not finite); no rotation written")
        })
    })
}

/// The travel of translation keys `played` (LINEAR or CUBICSPLINE; STEP
/// does not travel) with curvature signed about `up`.
fn travel(played: &Track, up: DVec3) -> Option<Travel> {
    let points = played.points()?;
    match played.interpolation {
        Interpolation::Linear => Some(Travel::linear(&played.times, &points, up)),
        Interpolation::CubicSpline => {
            let (ins, outs) = played.tangents()?;
            let mut t = Travel::linear(&played.times, &points, up);
            let n = points.len();
            for k in 0..n {
                // the Hermite's own directions at the key; the curvature
                // of its chords
                t.arriving[k] = if k > 0 {
                    ins[k].normalize_or_zero()
                } else {
                    DVec3::ZERO
                };
                t.leaving[k] = if k + 1 < n {
                    outs[k].normalize_or_zero()
                } else {
                    DVec3::ZERO
                };
                if k > 0 && k + 1 < n {
                    let (a, b) = (points[k] - points[k - 1], points[k + 1] - points[k]);
                    t.curvature[k] = signed_curvature(a, b, up);
                }
                if k + 1 < n && t.leaving[k] != DVec3::ZERO {
                    let dt = played.times[k + 1] - played.times[k];
                    let (p0, p1) = (points[k], points[k + 1]);
                    let seg = CubicSegment::hermite(p0, outs[k] * dt, p1, ins[k + 1] * dt);
                    t.curves[k] = Some(seg);
                }
            }
            Some(t)
        }
        Interpolation::Step => None,
    }
}

/// The rotation keys (LINEAR) of a node whose translation plays as
/// `played`, looking along its travel as `frame` says; `None` for keys
/// that do not travel (STEP).
pub(super) fn rotation_track(played: &Track, frame: &Frame) -> Option<Track> {
    let travel = travel(played, frame.up)?;
    let (times, quats) = orient(&travel, frame);
    let values = quats.iter().flat_map(|q| [q.x, q.y, q.z, q.w]).collect();
    Some(Track {
        times,
        width: 4,
        interpolation: Interpolation::Linear,
        values,
    })
}

/// The rotation channel of `info`'s node in its animation, if it has one.
pub(super) fn rotation_channel<'a>(
    info: &ChannelInfo,
    siblings: &[&'a ChannelInfo],
) -> Option<&'a ChannelInfo> {
    siblings
        .iter()
        .find(|s| s.target == Some(TargetPath::Rotation) && s.node == info.node)
        .copied()
}

/// `rotation` staged for `info`'s node: over its rotation channel
/// `existing`, or as a new channel; with the note that says which. A
/// rotation channel whose sampler drives another channel too is left,
/// and so no rotation is written.
pub(super) fn stage(
    asset: &Asset,
    (info, existing): (&ChannelInfo, Option<&ChannelInfo>),
    all: &[ChannelInfo],
    rotation: &Track,
) -> Result<(Option<StagedKeys>, String), ReparamError> {
    let keys = rotation.len();
    match (existing, info.node) {
        (Some(r), _) if shares_sampler(r, all) => Ok((
            None,
            format!(
                "--orient: the rotation channel {} shares its sampler with another channel; left as it is, no rotation written",
                r.place()
            ),
        )),
        (Some(r), _) => {
            let staged = asset.stage_sampler_keys(r.animation, r.sampler, rotation)?;
            let note = format!(
                "--orient: its rotation channel {} replaced by {keys} keys that look along the direction of travel",
                r.place()
            );
            Ok((Some(staged), note))
        }
        (None, Some(node)) => {
            let staged =
                asset.stage_new_channel(info.animation, (node, TargetPath::Rotation), rotation)?;
            let note = format!(
                "--orient: a new rotation channel of {keys} keys looks along the direction of travel"
            );
            Ok((Some(staged), note))
        }
        (None, None) => Ok((None, "--orient: no node to turn".to_string())),
    }
}

/// World-space rotation keys `world` as rotations in the parent's space
/// under `chain` (its world rotation at each key taken out).
pub(super) fn in_parent(world: &Track, chain: &crate::space::Chain) -> Track {
    let mut out = world.clone();
    let mut previous: Option<glam::DQuat> = None;
    for (k, q) in out.values.chunks_mut(4).enumerate() {
        let (_, parent, _) = chain.at(world.times[k]).to_scale_rotation_translation();
        let mut local = (parent.inverse() * glam::DQuat::from_slice(q)).normalize();
        if previous.is_some_and(|p| p.dot(local) < 0.0) {
            local = -local;
        }
        previous = Some(local);
        q.copy_from_slice(&local.to_array());
    }
    out
}
