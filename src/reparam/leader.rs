//! One translation channel the scene plan re-times ([`Leader`]), with
//! what moves with it, and whether a sampler is shared.

use crate::gltf_io::ChannelInfo;

/// A translation channel to re-time, with what moves with it.
pub(super) struct Leader<'a> {
    /// The translation channel.
    pub info: &'a ChannelInfo,
    /// Its node's other channels in the same animation.
    pub siblings: Vec<&'a ChannelInfo>,
    /// Keep the clock: animated descendants may follow it.
    pub keep_clock: bool,
    /// An ancestor of the node is animated in the same animation.
    pub ancestors_animated: bool,
    /// Under `--space world`: the node's ancestors, nearest first (else
    /// empty); whether one of them is animated in another animation; and
    /// whether one's translation is re-timed too.
    pub ancestors: Vec<usize>,
    pub elsewhere: bool,
    pub ancestor_retimed: bool,
}

/// True when another channel of the same animation uses `c`'s sampler:
/// editing it would re-time that channel too.
pub(super) fn shares_sampler(c: &ChannelInfo, all: &[ChannelInfo]) -> bool {
    all.iter()
        .any(|o| o.animation == c.animation && o.sampler == c.sampler && o.channel != c.channel)
}
