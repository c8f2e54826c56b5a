//! f32 rounding, in f64: what glTF stores of every time and value.

use glam::DVec3;

/// Rounds to the nearest f32, back in f64.
pub(crate) fn f32_round(x: f64) -> f64 {
    x as f32 as f64
}

/// The spacing of f32 values at `|x|` (scene units or seconds): how far an
/// f32 coordinate or time can be from its exact value, twice over.
pub(crate) fn f32_ulp(x: f64) -> f64 {
    let a = x.abs() as f32;
    if !a.is_finite() {
        return f64::INFINITY;
    }
    f64::from(f32::from_bits(a.to_bits() + 1)) - f64::from(a)
}

/// The next f32 value after `x` toward +∞ (`up`) or −∞; NaN and the
/// infinity it points to are kept.
pub(crate) fn f32_next(x: f32, up: bool) -> f32 {
    if x.is_nan() || x == if up { f32::INFINITY } else { f32::NEG_INFINITY } {
        return x;
    }
    if x == 0.0 {
        let tiny = f32::from_bits(1);
        return if up { tiny } else { -tiny };
    }
    let bits = x.to_bits();
    // (the bits of a positive f32 grow with it, of a negative one shrink)
    f32::from_bits(if (x > 0.0) == up { bits + 1 } else { bits - 1 })
}

/// Rounds each coordinate to the nearest f32, back in f64.
pub(crate) fn f32_round3(p: DVec3) -> DVec3 {
    DVec3::new(f32_round(p.x), f32_round(p.y), f32_round(p.z))
}
