//! TEMPORARY minimal ease for developing retime; replaced by the ease branch.
#[derive(Debug, Clone)]
pub struct EaseSpec(String);
#[derive(Debug, Clone)]
pub struct Ease(String);
#[derive(Debug, Clone, thiserror::Error)]
#[error("bad ease {0}")]
pub struct EaseError(String);
pub fn parse(spec: &str) -> Result<EaseSpec, EaseError> {
    match spec {
        "constant" | "smoothstep" | "smooth-keys" => Ok(EaseSpec(spec.into())),
        _ => Err(EaseError(spec.into())),
    }
}
impl EaseSpec {
    pub fn needs_keys(&self) -> bool {
        self.0 == "smooth-keys"
    }
    pub fn build(
        &self,
        _keys: Option<&[(f64, f64)]>,
        _allow_backtrack: bool,
    ) -> Result<Ease, EaseError> {
        Ok(Ease(self.0.clone()))
    }
}
impl Ease {
    pub fn distance(&self, t: f64) -> f64 {
        let t = t.clamp(0.0, 1.0);
        if self.0 == "smoothstep" {
            t * t * (3.0 - 2.0 * t)
        } else {
            t
        }
    }
    pub fn speed(&self, t: f64) -> f64 {
        let t = t.clamp(0.0, 1.0);
        if self.0 == "smoothstep" {
            6.0 * t * (1.0 - t)
        } else {
            1.0
        }
    }
    pub fn name(&self) -> String {
        self.0.clone()
    }
    pub fn is_constant(&self) -> bool {
        self.0 == "constant"
    }
}
