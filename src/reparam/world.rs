//! The `world` pass (`--space world`): a node whose ancestors are
//! animated in the same animation is re-timed on its world path, the
//! ancestors' played transforms composed ([`crate::space`] does the
//! maths), and its keys are written back in its parent's space. Its
//! figures are the world path's as a player plays it: the parent moving
//! between keys too. Where that cannot be done (an ancestor re-timed
//! itself, a jump, a parent that collapses to zero scale, STEP keys) the
//! node is re-timed in its parent's space, with a note that says why.

use super::attempt::{Ask, Sibling};
use super::leader::Leader;
use super::outcome::Outcome;
use super::report::Miss;
use super::retime::Origin;
use super::{Options, ReparamError, SplineChoice};
use crate::curve::{CubicPath, Curve, Keys, SplineKind};
use crate::emit::Timing;
use crate::gltf_io::{Asset, ChannelInfo};
use crate::numeric::f32::f32_round;
use crate::space::{affine, played_speeds, to_local, world_track, Chain, Link};
use crate::track::{Interpolation, TargetPath, Track};
use glam::{DQuat, DVec3};
use serde_json::Value;

/// Samples of the played world path in each output key interval, for its
/// speed.
const SAMPLES_PER_INTERVAL: usize = 16;

/// Factors a LINEAR channel's key rate is raised by, in turn, where the
/// parent's motion between keys keeps the played world speed off the
/// target: the variation within an interval falls with its duration.
const WORLD_RAISES: [f64; 5] = [2.0, 4.0, 8.0, 16.0, 32.0];

/// What the world pass did to a channel's report.
pub(super) struct WorldNotes {
    /// The notes, in order.
    pub notes: Vec<String>,
    /// The input's world speed_dev (whole clip, while moving), when it was
    /// measured in the world.
    pub before: Option<(f64, f64)>,
    /// The new keys in world space and the chain they were written back
    /// through (for `--orient`), when re-timed there.
    pub world: Option<(Track, Chain)>,
}

/// The fixed part `key` of node `n` (`len` numbers), `fallback` when
/// absent or not that many numbers.
fn fixed<const N: usize>(node: &Value, key: &str, fallback: [f64; N]) -> [f64; N] {
    let Some(a) = node.get(key).and_then(Value::as_array) else {
        return fallback;
    };
    let nums: Vec<f64> = a.iter().filter_map(Value::as_f64).collect();
    nums.try_into().unwrap_or(fallback)
}

/// The chain of `leader`'s ancestors (root first): their fixed TRS or
/// matrix and their channels in its animation; or why it cannot be built.
fn chain_of(asset: &Asset, leader: &Leader<'_>, all: &[ChannelInfo]) -> Result<Chain, String> {
    let nodes = asset.document()["nodes"]
        .as_array()
        .cloned()
        .unwrap_or_default();
    let a = leader.info.animation;
    let mut links = Vec::with_capacity(leader.ancestors.len());
    for &p in leader.ancestors.iter().rev() {
        let node = nodes.get(p).cloned().unwrap_or(Value::Null);
        let mut link = Link {
            matrix: None,
            translation: (DVec3::from(fixed(&node, "translation", [0.0; 3])), None),
            rotation: (
                DQuat::from_array(fixed(&node, "rotation", [0.0, 0.0, 0.0, 1.0])),
                None,
            ),
            scale: (DVec3::from(fixed(&node, "scale", [1.0; 3])), None),
        };
        if node.get("matrix").is_some() {
            let m = fixed(&node, "matrix", [f64::NAN; 16]);
            link.matrix =
                Some(affine(&m).ok_or("an ancestor's matrix is not an affine transform")?);
        }
        for c in all.iter().filter(|c| c.animation == a && c.node == Some(p)) {
            let slot = match c.target {
                Some(TargetPath::Translation) => &mut link.translation.1,
                Some(TargetPath::Rotation) => &mut link.rotation.1,
                Some(TargetPath::Scale) => &mut link.scale.1,
                _ => continue,
            };
            let ch = asset.decode_channel(c).map_err(|e| {
                format!(
                    "an ancestor's channel {} is broken: {}",
                    c.place(),
                    e.detail()
                )
            })?;
            *slot = Some(ch.track);
        }
        links.push(link);
    }
    let chain = Chain { links };
    if chain.has_jumps() {
        return Err("an ancestor's channel jumps".into());
    }
    if !chain.invertible() {
        return Err("an ancestor's scale is zero".into());
    }
    Ok(chain)
}

/// The node's own path in its parent's space, fitted as the channel
/// would be (`None` for keys that are not re-timed so: STEP, jumps).
fn local_path(track: &Track, opts: &Options) -> Option<CubicPath> {
    if !track.jumps().is_empty() {
        return None;
    }
    let kind = match (&opts.spline, track.interpolation) {
        (SplineChoice::Kind(k), _) => k.clone(),
        (SplineChoice::Auto, Interpolation::CubicSpline) => SplineKind::Hermite,
        (SplineChoice::Auto, Interpolation::Linear) => SplineKind::ShapePreserving,
        (SplineChoice::Auto, Interpolation::Step) => return None,
    };
    let points = track.points()?;
    let tangents = track.tangents();
    let keys = Keys {
        times: &track.times,
        points: &points,
        tangents: tangents.as_ref().map(|(a, b)| (a.as_slice(), b.as_slice())),
    };
    CubicPath::fit(&keys, &kind).ok()
}

/// `r` (re-timed on the world track) with its keys written in the
/// parent's space, and its speed figures those of the world path as
/// played (`chain`); the moving speed_dev.
fn in_parent_space(r: &mut super::outcome::Retiming, chain: &Chain, target: f64) -> f64 {
    let mut local = to_local(&r.out, chain);
    // measured as written: f32
    local.values.iter_mut().for_each(|v| *v = f32_round(*v));
    r.world_out = Some(std::mem::replace(&mut r.out, local));
    // a Hermite interval's speed can peak inside it: sampled finer
    let per = match r.out.interpolation {
        Interpolation::CubicSpline => 4 * SAMPLES_PER_INTERVAL,
        _ => SAMPLES_PER_INTERVAL,
    };
    let (dev, all) = played_speeds(&r.out, chain, per);
    r.measured.moving = Some(dev);
    r.measured.speed_dev = Some(all);
    r.missed.retain(|m| !matches!(m, Miss::Speed { .. }));
    if dev > target {
        r.missed.insert(0, Miss::Speed { dev, target });
    }
    dev
}

/// Re-times `track` (the translation of `leader`'s node) and its
/// siblings as [`super::rate::search`] does, on its world path when
/// `opts` asks for world space and an ancestor is animated in the same
/// animation (see the module docs).
pub(super) fn search(
    asset: &Asset,
    (leader, all): (&Leader<'_>, &[ChannelInfo]),
    (track, siblings): (&Track, &[Sibling<'_>]),
    opts: &Options,
    (origin, ask): (&Origin<'_>, Ask),
    before: Option<f64>,
) -> Result<(Outcome, WorldNotes), ReparamError> {
    let mut notes = WorldNotes {
        notes: Vec::new(),
        before: None,
        world: None,
    };
    let local =
        |notes: WorldNotes, why: Option<&str>| -> Result<(Outcome, WorldNotes), ReparamError> {
            let mut notes = notes;
            if let Some(why) = why {
                notes.notes.push(format!(
                    "--space world: {why}, so its speed is constant in its parent's space"
                ));
            }
            let outcome = super::rate::search(track, siblings, opts, (origin, ask), before)?;
            Ok((outcome, notes))
        };
    if !opts.world_space {
        return local(notes, None);
    }
    if leader.elsewhere {
        notes.notes.push("--space world: an ancestor is animated in another animation, which need not play with this one; its motion is not composed".into());
    }
    if !leader.ancestors_animated {
        return local(notes, None);
    }
    if leader.ancestor_retimed {
        return local(notes, Some("an ancestor's translation is re-timed too"));
    }
    let chain = match chain_of(asset, leader, all) {
        Ok(c) => c,
        Err(why) => return local(notes, Some(&why)),
    };
    let Some(path) = local_path(track, opts) else {
        return local(notes, Some("its keys jump or step"));
    };
    let (t0, t1) = path.domain();
    let world = world_track(&|t| path.position(t), (t0, t1, path.knots()), &chain);
    drop(path);
    let stats = super::measure::stats_of(&world);
    notes.before = stats.map(|s| (s.speed_dev, s.moving_speed_dev));
    let mut outcome = on_world(&world, &chain, siblings, opts, (origin, ask))?;
    if let Outcome::Retimed(r) = &mut outcome {
        notes.world = r.world_out.take().map(|w| (w, chain.clone()));
    }
    let animated = chain.links.iter().filter(|l| l.is_keyed()).count();
    notes.notes.push(format!(
        "--space world: re-timed on its world path, its {animated} animated ancestor(s) composed; its speeds are the world's as played, the parent moving between keys"
    ));
    Ok((outcome, notes))
}

/// Re-times the world track `world` of a node under `chain` at the
/// user's rate, then (at the default rate) at up to
/// [`WORLD_RAISES`] times it until the world speed as played holds.
fn on_world(
    world: &Track,
    chain: &Chain,
    siblings: &[Sibling<'_>],
    opts: &Options,
    (origin, ask): (&Origin<'_>, Ask),
) -> Result<Outcome, ReparamError> {
    let ask = Ask {
        ancestors_animated: false,
        ..ask
    };
    let at = |timing: Timing| Options {
        spline: SplineChoice::Kind(SplineKind::Hermite),
        timing,
        ..opts.clone()
    };
    let world_before = super::measure::stats_of(world).map(|s| s.moving_speed_dev);
    let mut outcome = super::rate::search(
        world,
        siblings,
        &at(opts.timing),
        (origin, ask),
        world_before,
    )?;
    let target = match opts.emit {
        Interpolation::CubicSpline => opts.targets.cubic_speed,
        _ => opts.targets.linear_speed,
    };
    let mut best = match &mut outcome {
        Outcome::Retimed(r) => in_parent_space(r, chain, target),
        Outcome::Left(_) => f64::INFINITY,
    };
    // the parent turns between keys: more keys, where a rate is the user's
    // to raise (not an explicit --fps), until the world speed holds
    let fps = match opts.timing {
        Timing::AutoFps(f) => Some(f),
        _ => None,
    };
    if let (Some(fps), true) = (fps, best.is_finite() && best > target) {
        let (first, first_keys) = (best, keys_of(&outcome));
        for factor in WORLD_RAISES {
            let rate = fps * factor;
            let mut next = super::rate::search(
                world,
                siblings,
                &at(Timing::Fps(rate)),
                (origin, ask),
                world_before,
            )?;
            let Outcome::Retimed(r) = &mut next else {
                break;
            };
            // the rate search may have raised the rate already: only a
            // rate above it is a try
            if r.out.len() <= keys_of(&outcome) {
                continue;
            }
            let dev = in_parent_space(r, chain, target);
            // shorter chords raise the f32 floor of the keys: a rate that
            // plays no closer ends the search
            if dev >= best {
                break;
            }
            r.notes.push(format!("--space world: keyed at {rate} keys/s: the parent turns between keys, and with {first_keys} keys the world speed strays {first:.2e} (--emit cubic follows the turn between keys)"));
            (best, outcome) = (dev, next);
            if best <= target {
                break;
            }
        }
    }
    Ok(outcome)
}

/// The number of keys `outcome` writes (0 when it leaves the channel).
fn keys_of(outcome: &Outcome) -> usize {
    match outcome {
        Outcome::Retimed(r) => r.out.len(),
        Outcome::Left(_) => 0,
    }
}
