//! Closed-form presets: the seed's `constant`, `smoothstep`, and the Penner
//! easing set by CSS-style names (`ease-in-quad`, `ease-out-bounce`, ...).
//!
//! Formulas: Robert Penner, "Motion, Tweening, and Easing" (Programming
//! Macromedia Flash MX, 2002, ch. 7), in the normalized forms of
//! easings.net. Every preset is built from one "in" function `g` on [0, 1]:
//! `out(t) = 1 − g(1 − t)`, `in-out(t) = g(2t)/2` for t < ½ and
//! `1 − g(2 − 2t)/2` otherwise (this reproduces Penner's in-out formulas;
//! back and elastic in-out use Penner's own constants c2 = 1.70158·1.525 and
//! c5 = 2π/4.5).
//!
//! Continuity: Penner's expo and elastic jump at an end (expo-in starts at
//! 2⁻¹⁰, which Penner hides with a special case `t = 0 → 0`). Here every `g`
//! is affinely normalized, `(g(t) − g(0)) / (g(1) − g(0))`, so each preset
//! is continuous with E(0) = 0 and E(1) = 1 exactly; this changes expo by at
//! most 2⁻¹⁰ ≈ 0.001 and elastic by at most 5·10⁻⁴ and leaves the others as
//! they are (their g(0) = 0, g(1) = 1).

use std::f64::consts::{LN_2, PI};

/// Penner's overshoot constant of back (10 % overshoot).
const BACK_C1: f64 = 1.70158;
/// Penner's in-out back constant.
const BACK_C2: f64 = BACK_C1 * 1.525;
/// Bounce parabola height factor and knot spacing.
const BOUNCE_N1: f64 = 7.5625;
const BOUNCE_D1: f64 = 2.75;

/// A Penner curve family.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Family {
    Quad,
    Cubic,
    Quart,
    Quint,
    Sine,
    Expo,
    Circ,
    Back,
    Elastic,
    Bounce,
}

/// Which end eases.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Direction {
    In,
    Out,
    InOut,
}

/// Families in catalogue order, with their CSS-style suffix.
pub(crate) const FAMILIES: [(Family, &str); 10] = [
    (Family::Quad, "quad"),
    (Family::Cubic, "cubic"),
    (Family::Quart, "quart"),
    (Family::Quint, "quint"),
    (Family::Sine, "sine"),
    (Family::Expo, "expo"),
    (Family::Circ, "circ"),
    (Family::Back, "back"),
    (Family::Elastic, "elastic"),
    (Family::Bounce, "bounce"),
];

/// Directions with their CSS-style prefix.
pub(crate) const DIRECTIONS: [(Direction, &str); 3] = [
    (Direction::In, "ease-in"),
    (Direction::Out, "ease-out"),
    (Direction::InOut, "ease-in-out"),
];

/// The "in" function g and its derivative.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Base {
    Power(i32),
    Sine,
    Expo,
    Circ,
    Back(f64),
    /// `−2^(10x−10) · sin((10x − shift)·omega)`.
    Elastic {
        shift: f64,
        omega: f64,
    },
    Bounce,
}

impl Base {
    fn eval(self, x: f64) -> (f64, f64) {
        match self {
            Base::Power(n) => (x.powi(n), f64::from(n) * x.powi(n - 1)),
            Base::Sine => (1.0 - (x * PI / 2.0).cos(), PI / 2.0 * (x * PI / 2.0).sin()),
            Base::Expo => {
                let p = (10.0 * x - 10.0).exp2();
                (p, 10.0 * LN_2 * p)
            }
            Base::Circ => {
                let r = (1.0 - x * x).max(0.0).sqrt();
                let d = if r > 0.0 { x / r } else { f64::INFINITY };
                (1.0 - r, d)
            }
            Base::Back(c) => (
                (c + 1.0) * x * x * x - c * x * x,
                3.0 * (c + 1.0) * x * x - 2.0 * c * x,
            ),
            Base::Elastic { shift, omega } => {
                let p = (10.0 * x - 10.0).exp2();
                let a = (10.0 * x - shift) * omega;
                (
                    -p * a.sin(),
                    -p * (10.0 * LN_2 * a.sin() + 10.0 * omega * a.cos()),
                )
            }
            Base::Bounce => {
                let (o, d) = bounce_out(1.0 - x);
                (1.0 - o, d)
            }
        }
    }
}

/// Penner's ease-out-bounce (four parabolas) and its derivative.
fn bounce_out(x: f64) -> (f64, f64) {
    let (n1, d1) = (BOUNCE_N1, BOUNCE_D1);
    let (a, b) = if x < 1.0 / d1 {
        (0.0, 0.0)
    } else if x < 2.0 / d1 {
        (1.5 / d1, 0.75)
    } else if x < 2.5 / d1 {
        (2.25 / d1, 0.9375)
    } else {
        (2.625 / d1, 0.984375)
    };
    let y = x - a;
    (n1 * y * y + b, 2.0 * n1 * y)
}

/// One Penner preset, with its normalization precomputed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Penner {
    pub family: Family,
    pub direction: Direction,
    base: Base,
    g0: f64,
    scale: f64,
}

impl Penner {
    /// The preset `family` eased at `direction`.
    pub fn new(family: Family, direction: Direction) -> Self {
        let base = match family {
            Family::Quad => Base::Power(2),
            Family::Cubic => Base::Power(3),
            Family::Quart => Base::Power(4),
            Family::Quint => Base::Power(5),
            Family::Sine => Base::Sine,
            Family::Expo => Base::Expo,
            Family::Circ => Base::Circ,
            Family::Back if direction == Direction::InOut => Base::Back(BACK_C2),
            Family::Back => Base::Back(BACK_C1),
            Family::Elastic if direction == Direction::InOut => Base::Elastic {
                shift: 11.125,
                omega: 2.0 * PI / 4.5,
            },
            Family::Elastic => Base::Elastic {
                shift: 10.75,
                omega: 2.0 * PI / 3.0,
            },
            Family::Bounce => Base::Bounce,
        };
        let g0 = base.eval(0.0).0;
        let g1 = base.eval(1.0).0;
        Penner {
            family,
            direction,
            base,
            g0,
            scale: 1.0 / (g1 - g0),
        }
    }

    /// Whether the formula backs up (known from it: back undershoots,
    /// elastic oscillates, bounce falls back between bounces).
    pub fn backs_up(&self) -> bool {
        matches!(self.family, Family::Back | Family::Elastic | Family::Bounce)
    }

    fn g(&self, x: f64) -> (f64, f64) {
        let (v, d) = self.base.eval(x);
        ((v - self.g0) * self.scale, d * self.scale)
    }

    /// E(t) and dE/dt for t in [0, 1].
    pub fn eval(&self, t: f64) -> (f64, f64) {
        match self.direction {
            Direction::In => self.g(t),
            Direction::Out => {
                let (v, d) = self.g(1.0 - t);
                (1.0 - v, d)
            }
            Direction::InOut if t < 0.5 => {
                let (v, d) = self.g(2.0 * t);
                (0.5 * v, d)
            }
            Direction::InOut => {
                let (v, d) = self.g(2.0 - 2.0 * t);
                (1.0 - 0.5 * v, d)
            }
        }
    }

    /// What the preset does, in one line, with its formula or its figures
    /// (percentages of the path's length, of the clip's duration): the
    /// `gltf-pace eases` description, checked against the formula by a
    /// test.
    pub fn describe(&self) -> &'static str {
        use Direction::{In, InOut, Out};
        match (self.family, self.direction) {
            (Family::Quad, In) => "slow start, fast finish (t^2)",
            (Family::Quad, Out) => "fast start, slow finish (1-(1-t)^2)",
            (Family::Quad, InOut) => "slow start and finish, fastest at the middle (t^2 mirrored)",
            (Family::Cubic, In) => "slow start, fast finish (t^3)",
            (Family::Cubic, Out) => "fast start, slow finish (1-(1-t)^3)",
            (Family::Cubic, InOut) => "slow start and finish, fastest at the middle (t^3 mirrored)",
            (Family::Quart, In) => "slow start, fast finish (t^4)",
            (Family::Quart, Out) => "fast start, slow finish (1-(1-t)^4)",
            (Family::Quart, InOut) => "slow start and finish, fastest at the middle (t^4 mirrored)",
            (Family::Quint, In) => "slow start, fast finish (t^5)",
            (Family::Quint, Out) => "fast start, slow finish (1-(1-t)^5)",
            (Family::Quint, InOut) => "slow start and finish, fastest at the middle (t^5 mirrored)",
            (Family::Sine, In) => "slow start, fast finish (1-cos(t*pi/2))",
            (Family::Sine, Out) => "fast start, slow finish (sin(t*pi/2))",
            (Family::Sine, InOut) => {
                "slow start and finish, fastest at the middle ((1-cos(t*pi))/2)"
            }
            (Family::Expo, In) => "very slow start, fast finish (2^(10t-10), made continuous)",
            (Family::Expo, Out) => "fast start, very slow finish (1-2^(-10t), made continuous)",
            (Family::Expo, InOut) => {
                "very slow start and finish, fastest at the middle (2^(10t-10) mirrored, made continuous)"
            }
            (Family::Circ, In) => "slow start, unbounded speed at the end (1-sqrt(1-t^2))",
            (Family::Circ, Out) => "unbounded speed at the start, slow finish (sqrt(1-(1-t)^2))",
            (Family::Circ, InOut) => {
                "slow start and finish, unbounded speed at the middle (quarter circles)"
            }
            (Family::Back, In) => "backs up 10% of the path first, fast finish",
            (Family::Back, Out) => "fast start, overshoots the end by 10% of the path and comes back",
            (Family::Back, InOut) => "backs up 10% of the path first, overshoots the end by 10%",
            (Family::Elastic, In) => {
                "swings about the start, backing up to 37% of the path, then springs to the end"
            }
            (Family::Elastic, Out) => {
                "springs past the end by up to 37% of the path, then swings to rest on it"
            }
            (Family::Elastic, InOut) => {
                "swings about the start (backing up to 12% of the path), then past the end (by up to 12%)"
            }
            (Family::Bounce, In) => {
                "hops off the start three times (up to 25% of the path), then falls to the end"
            }
            (Family::Bounce, Out) => {
                "reaches the end at 36% of the time, then bounces back off it three times (up to 25% of the path)"
            }
            (Family::Bounce, InOut) => {
                "hops off the start, then bounces off the end (up to 12.5% of the path each time)"
            }
        }
    }

    /// Times where the speed changes sign or has a kink (for the backtrack
    /// witness): back's undershoot extremum, bounce's knots and vertices.
    pub fn critical_points(&self) -> Vec<f64> {
        let xs: Vec<f64> = match self.base {
            Base::Back(c) => vec![2.0 * c / (3.0 * (c + 1.0))],
            Base::Bounce => [1.0, 1.5, 2.0, 2.25, 2.5, 2.625]
                .iter()
                .map(|k| 1.0 - k / BOUNCE_D1)
                .collect(),
            _ => Vec::new(),
        };
        xs.iter()
            .flat_map(|&x| match self.direction {
                Direction::In => vec![x],
                Direction::Out => vec![1.0 - x],
                Direction::InOut => vec![0.5 * x, 1.0 - 0.5 * x],
            })
            .collect()
    }
}

/// The seed's smoothstep −2t³ + 3t² and its derivative.
pub(crate) fn smoothstep(t: f64) -> (f64, f64) {
    (t * t * (3.0 - 2.0 * t), 6.0 * t * (1.0 - t))
}
