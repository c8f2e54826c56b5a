//! TEMPORARY minimal arc-length map for developing retime; replaced by the arclen branch.
use crate::curve::CubicPath;
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Method {
    #[default]
    AdaptiveGauss,
}
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum InverseMethod {
    #[default]
    Newton,
}
#[derive(Debug, Clone, Default)]
pub struct ArcLengthOptions {
    pub method: Method,
    pub inverse: InverseMethod,
}
impl std::str::FromStr for Method {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "adaptive-gauss" => Ok(Method::AdaptiveGauss),
            _ => Err(format!("unknown {s}")),
        }
    }
}
impl std::str::FromStr for InverseMethod {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "newton" => Ok(InverseMethod::Newton),
            _ => Err(format!("unknown {s}")),
        }
    }
}
#[derive(Debug, Clone)]
pub struct ArcLengthMap {
    path: CubicPath,
    cum: Vec<f64>,
}
fn seg_len(path: &CubicPath, i: usize, u: f64) -> f64 {
    let s = &path.segments()[i];
    let n = 2000;
    let h = u / n as f64;
    let mut acc = 0.0;
    for k in 0..n {
        let a = k as f64 * h;
        let f = |x: f64| s.deriv(x).length();
        acc += h / 6.0 * (f(a) + 4.0 * f(a + 0.5 * h) + f(a + h));
    }
    acc
}
impl ArcLengthMap {
    pub fn new(path: &CubicPath, _opts: &ArcLengthOptions) -> Self {
        let mut cum = vec![0.0];
        for i in 0..path.segments().len() {
            let l = if path.is_point() {
                0.0
            } else {
                seg_len(path, i, 1.0)
            };
            cum.push(cum[i] + l);
        }
        ArcLengthMap {
            path: path.clone(),
            cum,
        }
    }
    pub fn total(&self) -> f64 {
        *self.cum.last().unwrap()
    }
    pub fn length_at(&self, t: f64) -> f64 {
        if self.path.is_point() {
            return 0.0;
        }
        let (i, u) = self.path.locate(t);
        self.cum[i] + seg_len(&self.path, i, u)
    }
    pub fn length_between(&self, a: f64, b: f64) -> f64 {
        self.length_at(b) - self.length_at(a)
    }
    pub fn time_at(&self, s: f64) -> f64 {
        let (mut lo, mut hi) = { crate::curve::Curve::domain(&self.path) };
        for _ in 0..100 {
            let m = 0.5 * (lo + hi);
            if self.length_at(m) < s {
                lo = m
            } else {
                hi = m
            }
        }
        0.5 * (lo + hi)
    }
}
