//! The glTF-independent keyframe model.
//!
//! A [`Track`] is one animation channel's keys as the player sees them: key
//! times in seconds, a fixed number of components per key, and the
//! interpolation the glTF 2.0 specification defines (§3.11 "Animations",
//! Appendix C "Interpolation"). The glTF readers build tracks from accessors;
//! every maths module downstream works on tracks and never on glTF types.
//!
//! Layout of [`Track::values`] follows the glTF sampler output accessor:
//! `LINEAR` and `STEP` hold one element of `width` components per key;
//! `CUBICSPLINE` holds three per key, in the order in-tangent, value,
//! out-tangent. Tangents are per second, as in glTF.

use glam::DVec3;

/// How a player interpolates between two keys (glTF `sampler.interpolation`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Interpolation {
    /// Hold the previous key's value until the next key.
    Step,
    /// Straight line between keys (spherical linear for rotations).
    Linear,
    /// Cubic Hermite with per-key in/out tangents, in units per second.
    CubicSpline,
}

impl Interpolation {
    /// The glTF spelling (`"STEP"`, `"LINEAR"`, `"CUBICSPLINE"`).
    pub fn as_gltf(self) -> &'static str {
        match self {
            Interpolation::Step => "STEP",
            Interpolation::Linear => "LINEAR",
            Interpolation::CubicSpline => "CUBICSPLINE",
        }
    }

    /// Parses the glTF spelling; `None` for anything else.
    pub fn from_gltf(s: &str) -> Option<Self> {
        match s {
            "STEP" => Some(Interpolation::Step),
            "LINEAR" => Some(Interpolation::Linear),
            "CUBICSPLINE" => Some(Interpolation::CubicSpline),
            _ => None,
        }
    }
}

/// Which node property a channel animates (glTF `channel.target.path`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TargetPath {
    /// `translation`: 3 components.
    Translation,
    /// `rotation`: 4 components, a unit quaternion (x, y, z, w).
    Rotation,
    /// `scale`: 3 components.
    Scale,
    /// `weights`: one component per morph target.
    Weights,
}

impl TargetPath {
    /// The glTF spelling.
    pub fn as_gltf(self) -> &'static str {
        match self {
            TargetPath::Translation => "translation",
            TargetPath::Rotation => "rotation",
            TargetPath::Scale => "scale",
            TargetPath::Weights => "weights",
        }
    }

    /// Parses the glTF spelling; `None` for other paths (e.g. `pointer`).
    pub fn from_gltf(s: &str) -> Option<Self> {
        match s {
            "translation" => Some(TargetPath::Translation),
            "rotation" => Some(TargetPath::Rotation),
            "scale" => Some(TargetPath::Scale),
            "weights" => Some(TargetPath::Weights),
            _ => None,
        }
    }
}

/// One channel's keyframes, in f64, free of glTF types.
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    /// Key times in seconds: increasing, except that a time may repeat
    /// once, a jump (the player cuts from one value to the next there).
    pub times: Vec<f64>,
    /// Components per element: 3 for translation/scale, 4 for rotation,
    /// the morph-target count for weights.
    pub width: usize,
    /// How the player interpolates.
    pub interpolation: Interpolation,
    /// Flat key data; see the module docs for the layout.
    pub values: Vec<f64>,
}

impl Track {
    /// Number of keys.
    pub fn len(&self) -> usize {
        self.times.len()
    }

    /// True when the track has no keys.
    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }

    /// First and last key time in seconds, `None` for an empty track.
    pub fn time_range(&self) -> Option<(f64, f64)> {
        Some((*self.times.first()?, *self.times.last()?))
    }

    fn element(&self, i: usize) -> &[f64] {
        &self.values[i * self.width..(i + 1) * self.width]
    }

    /// The value (not tangent) of key `i`.
    pub fn key_value(&self, i: usize) -> &[f64] {
        match self.interpolation {
            Interpolation::CubicSpline => self.element(3 * i + 1),
            _ => self.element(i),
        }
    }

    /// The in-tangent of key `i` (per second); `None` unless CUBICSPLINE.
    pub fn in_tangent(&self, i: usize) -> Option<&[f64]> {
        (self.interpolation == Interpolation::CubicSpline).then(|| self.element(3 * i))
    }

    /// The out-tangent of key `i` (per second); `None` unless CUBICSPLINE.
    pub fn out_tangent(&self, i: usize) -> Option<&[f64]> {
        (self.interpolation == Interpolation::CubicSpline).then(|| self.element(3 * i + 2))
    }

    /// The indices `k` where key `k` repeats the time of key `k − 1` (a
    /// jump), in order.
    pub fn jumps(&self) -> Vec<usize> {
        (1..self.len())
            .filter(|&k| self.times[k] == self.times[k - 1])
            .collect()
    }

    /// Keys `range` as a track of their own.
    pub fn slice(&self, range: std::ops::Range<usize>) -> Track {
        let per_key = self.width
            * if self.interpolation == Interpolation::CubicSpline {
                3
            } else {
                1
            };
        Track {
            times: self.times[range.clone()].to_vec(),
            width: self.width,
            interpolation: self.interpolation,
            values: self.values[range.start * per_key..range.end * per_key].to_vec(),
        }
    }

    /// Key values as points; `None` unless `width == 3`.
    pub fn points(&self) -> Option<Vec<DVec3>> {
        (self.width == 3).then(|| {
            (0..self.len())
                .map(|i| DVec3::from_slice(self.key_value(i)))
                .collect()
        })
    }

    /// In- and out-tangents as vectors per second; `None` unless a
    /// CUBICSPLINE track with `width == 3`.
    pub fn tangents(&self) -> Option<(Vec<DVec3>, Vec<DVec3>)> {
        if self.width != 3 || self.interpolation != Interpolation::CubicSpline {
            return None;
        }
        let n = self.len();
        let ins = (0..n)
            .map(|i| DVec3::from_slice(self.element(3 * i)))
            .collect();
        let outs = (0..n)
            .map(|i| DVec3::from_slice(self.element(3 * i + 2)))
            .collect();
        Some((ins, outs))
    }
}
