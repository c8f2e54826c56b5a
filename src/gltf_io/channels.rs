//! Animation channels decoded to [`Track`]s (glTF 2.0 §3.11 "Animations").

use super::json::{array, check_in, object_at, opt_index, opt_str, req_index};
use super::{Asset, IoError};
use crate::track::{Interpolation, TargetPath, Track};
use serde_json::Value;

/// One `animations[a].channels[c]` entry with its sampler's keys.
#[derive(Debug, Clone, PartialEq)]
pub struct Channel {
    /// Where the channel is and what it targets.
    pub info: ChannelInfo,
    /// `sampler.input` accessor index.
    pub input_accessor: usize,
    /// `sampler.output` accessor index.
    pub output_accessor: usize,
    /// Times from the input accessor and values from the output accessor,
    /// decoded to f64 (CUBICSPLINE layout in-tangent, value, out-tangent).
    pub track: Track,
}

/// One `animations[a].channels[c]` entry without its keys: where it is,
/// what it targets and which sampler drives it ([`Asset::channel_infos`]).
/// [`Asset::decode_channel`] decodes its keys.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelInfo {
    /// Index of the animation.
    pub animation: usize,
    /// `animations[a].name`.
    pub animation_name: Option<String>,
    /// Index of the channel within its animation.
    pub channel: usize,
    /// Index of the sampler within its animation (checked to exist).
    pub sampler: usize,
    /// `target.node` (checked to exist); `None` for e.g. KHR_animation_pointer targets.
    pub node: Option<usize>,
    /// `nodes[node].name`.
    pub node_name: Option<String>,
    /// The raw `target.path` (`"translation"`, `"pointer"`, ...).
    pub path: String,
    /// The path when it is one of the four core node properties, or a
    /// `KHR_animation_pointer` to one (`/nodes/N/translation`, ...).
    pub target: Option<TargetPath>,
    /// The `KHR_animation_pointer` pointer of a `pointer` channel.
    pub pointer: Option<String>,
    /// The camera or light a pointer animates a property of
    /// (`/cameras/C/...`, `/extensions/KHR_lights_punctual/lights/L/...`).
    pub(crate) owner: Option<Owner>,
}

/// What a `KHR_animation_pointer` channel animates a property of, other
/// than a node.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Owner {
    /// `cameras[C]` (`yfov`, `znear`, `xmag`, ...).
    Camera(usize),
    /// `KHR_lights_punctual` `lights[L]` (`color`, `intensity`, ...).
    Light(usize),
}

/// A channel whose own structure is broken ([`Asset::channel_survey`]):
/// the fault is confined to it.
#[derive(Debug)]
pub(crate) struct ChannelFault {
    /// Index of the animation.
    pub animation: usize,
    /// Index of the channel within its animation (`inspect` lists it).
    #[cfg_attr(not(feature = "cli"), allow(dead_code))]
    pub channel: usize,
    /// `target.node`, when that much could be read.
    pub node: Option<usize>,
    /// What is wrong, naming the place.
    pub error: IoError,
}

/// What a `KHR_animation_pointer` pointer targets: (node, core path) or a
/// camera's or light's property.
fn parse_pointer(pointer: &str) -> (Option<(usize, TargetPath)>, Option<Owner>) {
    let parts: Vec<&str> = pointer.split('/').collect();
    let index = |s: &str| {
        (!s.is_empty()
            && s.bytes().all(|b| b.is_ascii_digit())
            && (s == "0" || !s.starts_with('0')))
        .then(|| s.parse::<usize>().ok())
        .flatten()
    };
    match parts.as_slice() {
        ["", "nodes", n, path] => match (index(n), TargetPath::from_gltf(path)) {
            (Some(n), Some(t)) => (Some((n, t)), None),
            _ => (None, None),
        },
        ["", "cameras", c, _, ..] => (None, index(c).map(Owner::Camera)),
        ["", "extensions", "KHR_lights_punctual", "lights", l, _, ..] => {
            (None, index(l).map(Owner::Light))
        }
        _ => (None, None),
    }
}

impl ChannelInfo {
    /// `animations[a].channels[c]`, for messages.
    pub fn place(&self) -> String {
        format!("animations[{}].channels[{}]", self.animation, self.channel)
    }

    /// The warning [`Asset::channels_with_warnings`] gives for a channel
    /// with a non-core path whose keys failed to decode with `error`.
    pub fn left_out(&self, error: &IoError) -> String {
        format!(
            "{} (path {:?}) left out: {}",
            self.place(),
            self.path,
            error.detail()
        )
    }
}

impl Asset {
    /// Every animation channel, decoded. Channels with a core target path
    /// that cannot be decoded are errors naming the place; channels with
    /// another path (`pointer`, unknown) are decoded when possible and
    /// otherwise left out. Same as [`Asset::channels_with_warnings`]
    /// without the warnings.
    pub fn channels(&self) -> Result<Vec<Channel>, IoError> {
        Ok(self.channels_with_warnings()?.0)
    }

    /// Every animation channel, plus one warning per channel left out
    /// (a non-core path whose keys could not be decoded), naming it:
    /// [`Asset::channel_infos`], each decoded by [`Asset::decode_channel`].
    pub fn channels_with_warnings(&self) -> Result<(Vec<Channel>, Vec<String>), IoError> {
        let mut out = Vec::new();
        let mut warnings = Vec::new();
        for info in self.channel_infos()? {
            match self.decode_channel(&info) {
                Ok(c) => out.push(c),
                Err(e) if info.target.is_none() => warnings.push(info.left_out(&e)),
                Err(e) => return Err(e),
            }
        }
        Ok((out, warnings))
    }

    /// Every animation channel in document order, without decoding any
    /// keys. Errors name the place when a channel's structure is broken
    /// (not an object, a sampler or node index out of range, no path):
    /// the survey of every channel with its first fault as the error.
    pub fn channel_infos(&self) -> Result<Vec<ChannelInfo>, IoError> {
        let (infos, faults) = self.channel_survey()?;
        match faults.into_iter().next() {
            Some(f) => Err(f.error),
            None => Ok(infos),
        }
    }

    /// Every animation channel in document order, without decoding any
    /// keys, and apart from them the channels whose own structure is broken
    /// (not an object, a sampler or node index out of range, no target or
    /// path): a fault confined to that channel. Errors only when an
    /// animation itself is not an object or its `samplers` or `channels`
    /// is not an array.
    pub(crate) fn channel_survey(&self) -> Result<(Vec<ChannelInfo>, Vec<ChannelFault>), IoError> {
        let file = &self.name;
        let nodes = self.root_array("nodes");
        let mut out = Vec::new();
        let mut faults = Vec::new();
        for (a, anim) in self.root_array("animations").iter().enumerate() {
            let aplace = format!("animations[{a}]");
            let anim = object_at(file, anim, &aplace)?;
            let animation_name = opt_str(file, anim, "name", &aplace)
                .ok()
                .flatten()
                .map(String::from);
            let samplers = array(file, anim, "samplers", &aplace)?;
            for (c, ch) in array(file, anim, "channels", &aplace)?.iter().enumerate() {
                let node = ch
                    .pointer("/target/node")
                    .and_then(super::json::as_index)
                    .filter(|&n| n < nodes.len());
                match self.channel_info(ch, (a, c), samplers.len(), nodes) {
                    Ok(mut info) => {
                        info.animation_name = animation_name.clone();
                        out.push(info);
                    }
                    Err(error) => faults.push(ChannelFault {
                        animation: a,
                        channel: c,
                        node,
                        error,
                    }),
                }
            }
        }
        Ok((out, faults))
    }

    /// One channel of [`Asset::channel_survey`] (without its animation's
    /// name).
    fn channel_info(
        &self,
        ch: &Value,
        (a, c): (usize, usize),
        samplers: usize,
        nodes: &[Value],
    ) -> Result<ChannelInfo, IoError> {
        let file = &self.name;
        let cplace = format!("animations[{a}].channels[{c}]");
        let ch = object_at(file, ch, &cplace)?;
        let sampler = req_index(file, ch, "sampler", &cplace)?;
        check_in(
            file,
            sampler,
            samplers,
            &format!("{cplace}.sampler"),
            "sampler",
        )?;
        let tplace = format!("{cplace}.target");
        let target = object_at(file, ch.get("target").unwrap_or(&Value::Null), &tplace)?;
        let mut node = opt_index(file, target, "node", &tplace)?;
        if let Some(n) = node {
            check_in(file, n, nodes.len(), &format!("{tplace}.node"), "node")?;
        }
        let path = opt_str(file, target, "path", &tplace)?
            .ok_or_else(|| IoError::invalid(file, format!("{tplace}.path"), "is missing"))?
            .to_string();
        let mut core = TargetPath::from_gltf(&path);
        let (mut pointer, mut owner) = (None, None);
        if path == "pointer" {
            let p = pointer_target(file, target, &tplace, nodes.len())?;
            if let Some((n, t)) = p.node {
                (node, core) = (Some(n), Some(t));
            }
            owner = p.owner;
            pointer = Some(p.text);
        }
        let node_name = node
            .and_then(|n| nodes[n].get("name"))
            .and_then(Value::as_str)
            .map(String::from);
        Ok(ChannelInfo {
            animation: a,
            animation_name: None,
            channel: c,
            sampler,
            node,
            node_name,
            target: core,
            path,
            pointer,
            owner,
        })
    }

    /// Decodes the keys of one channel listed by [`Asset::channel_infos`]
    /// (reading only the bytes its two accessors span). Errors name the
    /// sampler, accessor and what is wrong.
    pub fn decode_channel(&self, info: &ChannelInfo) -> Result<Channel, IoError> {
        let file = &self.name;
        let aplace = format!("animations[{}]", info.animation);
        let samplers = self
            .root_array("animations")
            .get(info.animation)
            .and_then(|a| a.get("samplers"))
            .and_then(Value::as_array)
            .map_or(&[][..], |v| v);
        check_in(
            file,
            info.sampler,
            samplers.len(),
            &format!("{}.sampler", info.place()),
            "sampler",
        )?;
        let sp = format!("{aplace}.samplers[{}]", info.sampler);
        let (input_accessor, output_accessor, track) =
            self.decode_sampler(&samplers[info.sampler], &sp, info.target)?;
        Ok(Channel {
            info: info.clone(),
            input_accessor,
            output_accessor,
            track,
        })
    }

    /// Decodes one sampler: (input accessor, output accessor, track).
    fn decode_sampler(
        &self,
        sampler: &Value,
        sp: &str,
        target: Option<TargetPath>,
    ) -> Result<(usize, usize, Track), IoError> {
        let file = &self.name;
        let s = object_at(file, sampler, sp)?;
        let input = req_index(file, s, "input", sp)?;
        let output = req_index(file, s, "output", sp)?;
        let interp_text = opt_str(file, s, "interpolation", sp)?.unwrap_or("LINEAR");
        let interpolation = Interpolation::from_gltf(interp_text).ok_or_else(|| {
            IoError::invalid(
                file,
                format!("{sp}.interpolation"),
                format!("{interp_text:?} is not STEP, LINEAR or CUBICSPLINE"),
            )
        })?;
        let times = self.decode_times(input, &format!("{sp}.input"))?;
        let oplace = format!("{sp}.output");
        let (values, width) = self.decode_values(
            (output, &oplace),
            target,
            times.len(),
            (interpolation, interp_text),
        )?;
        Ok((
            input,
            output,
            Track {
                times,
                width,
                interpolation,
                values,
            },
        ))
    }

    /// The key times of a sampler, accessor `input` (at `iplace`): SCALAR,
    /// finite, and increasing (a time repeated once is a jump, where
    /// players cut; one that goes back, or stands for three keys, is a
    /// fault).
    fn decode_times(&self, input: usize, iplace: &str) -> Result<Vec<f64>, IoError> {
        let file = &self.name;
        let inp = self.decode_accessor(input, iplace)?;
        if inp.components != 1 {
            return Err(IoError::invalid(
                file,
                iplace,
                format!("accessor {input} is {}, not SCALAR", inp.ty),
            ));
        }
        if let Some(k) = inp.values.iter().position(|t| !t.is_finite()) {
            return Err(IoError::invalid(
                file,
                iplace,
                format!("accessor {input}: key {k} is not a finite number"),
            ));
        }
        for (k, w) in inp.values.windows(2).enumerate() {
            let tripled = k > 0 && w[1] == w[0] && inp.values[k - 1] == w[0];
            if w[1] < w[0] || tripled {
                return Err(IoError::invalid(
                    file,
                    iplace,
                    // the f32 values the file holds, shortest
                    format!("accessor {input}: time {} at key {} does not follow {} (times must increase)", w[1] as f32, k + 1, w[0] as f32),
                ));
            }
        }
        Ok(inp.values)
    }

    /// The key values of a sampler of `keys` keys interpolated as
    /// `interpolation` (written `interp_text`), accessor `output` (at `oplace`), and their width:
    /// finite, of the type the `target` path needs, as many as the keys
    /// need (for weights, a whole number of values per key).
    fn decode_values(
        &self,
        (output, oplace): (usize, &str),
        target: Option<TargetPath>,
        keys: usize,
        (interpolation, interp_text): (Interpolation, &str),
    ) -> Result<(Vec<f64>, usize), IoError> {
        let file = &self.name;
        let out = self.decode_accessor(output, oplace)?;
        if let Some(k) = out.values.iter().position(|v| !v.is_finite()) {
            return Err(IoError::invalid(
                file,
                oplace,
                format!("accessor {output}: component {k} is not a finite number"),
            ));
        }
        let per_key = if interpolation == Interpolation::CubicSpline {
            3
        } else {
            1
        };
        if let Some(t) = target.map(value_type).filter(|&t| out.ty != t) {
            return Err(IoError::invalid(
                file,
                oplace,
                format!("accessor {output} is {}, the path needs {t}", out.ty),
            ));
        }
        let width = if target == Some(TargetPath::Weights) {
            // One component per morph target: the element count per key.
            let per = keys * per_key;
            if out.count % per != 0 || out.count == 0 {
                return Err(IoError::invalid(
                    file,
                    oplace,
                    format!("accessor {output} has {} elements, not a multiple of {per} ({keys} keys × {per_key})", out.count),
                ));
            }
            out.count / per
        } else {
            if out.count != keys * per_key {
                return Err(IoError::invalid(
                    file,
                    oplace,
                    format!(
                        "accessor {output} has {} elements, {interp_text} with {keys} input keys needs {}",
                        out.count,
                        keys * per_key
                    ),
                ));
            }
            out.components
        };
        Ok((out.values, width))
    }
}

/// The accessor type of a path's values.
fn value_type(path: TargetPath) -> &'static str {
    match path {
        TargetPath::Translation | TargetPath::Scale => "VEC3",
        TargetPath::Rotation => "VEC4",
        TargetPath::Weights => "SCALAR",
    }
}

/// What a `KHR_animation_pointer` animates.
struct Pointer {
    /// The pointer as written.
    text: String,
    /// The node and path, when it points at a node's translation,
    /// rotation, scale or weights.
    node: Option<(usize, TargetPath)>,
    /// The camera or light that owns what it animates.
    owner: Option<Owner>,
}

/// The `KHR_animation_pointer` of a channel `target` (at `tplace`), its
/// node checked among `nodes`.
fn pointer_target(
    file: &str,
    target: &serde_json::Map<String, Value>,
    tplace: &str,
    nodes: usize,
) -> Result<Pointer, IoError> {
    let pplace = format!("{tplace}.extensions.KHR_animation_pointer.pointer");
    let p = target
        .get("extensions")
        .and_then(|e| e.get("KHR_animation_pointer"))
        .and_then(|e| e.get("pointer"))
        .and_then(Value::as_str)
        .ok_or_else(|| IoError::invalid(file, &pplace, "is missing"))?;
    let (node, owner) = parse_pointer(p);
    if let Some((n, _)) = node {
        check_in(file, n, nodes, &pplace, "node")?;
    }
    Ok(Pointer {
        text: p.to_string(),
        node,
        owner,
    })
}
