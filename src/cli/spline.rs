//! `--spline KIND` with `--tension`, `--continuity` and `--bias`: the
//! family a name stands for, or the usage error that names the flag.

use crate::curve::{SplineKind, Tcb};

/// The family for a `--spline` name (not `auto`) and the `--tension`,
/// `--continuity` and `--bias` values (0 when not given). Parameters must
/// be finite, in `[−1, 1]`, and zero for families that do not use them.
pub(super) fn kind(
    name: &str,
    tension: f64,
    continuity: f64,
    bias: f64,
) -> Result<SplineKind, String> {
    for (flag, value) in [
        ("tension", tension),
        ("continuity", continuity),
        ("bias", bias),
    ] {
        if !(value.is_finite() && (-1.0..=1.0).contains(&value)) {
            return Err(format!("--{flag} {value}: must be a number in [-1, 1]"));
        }
    }
    let kind = match name {
        "linear" => SplineKind::Linear,
        "hermite" => SplineKind::Hermite,
        "catmull-rom" => SplineKind::CatmullRom,
        "centripetal" => SplineKind::Centripetal,
        "shape-preserving" => SplineKind::ShapePreserving,
        "chordal" => SplineKind::Chordal,
        "cardinal" => SplineKind::Cardinal { tension },
        "tcb" => SplineKind::Tcb(Tcb {
            tension,
            continuity,
            bias,
        }),
        "four-point" => SplineKind::FourPoint,
        "blended-parabolas" => SplineKind::BlendedParabolas,
        "bezier" => SplineKind::Bezier,
        "bspline" => SplineKind::BSpline,
        "natural" => SplineKind::Natural,
        other => {
            let names: Vec<&str> = std::iter::once("auto")
                .chain(SplineKind::names().iter().copied())
                .collect();
            let mut e = super::usage::unknown("--spline", other, &names);
            if other == "cubic" || other == "cubicspline" {
                e.push_str("; CUBICSPLINE output is --emit cubic");
            }
            return Err(e);
        }
    };
    let uses_tension = matches!(kind, SplineKind::Cardinal { .. } | SplineKind::Tcb(_));
    let uses_cb = matches!(kind, SplineKind::Tcb(_));
    for (flag, value, used) in [
        ("tension", tension, uses_tension),
        ("continuity", continuity, uses_cb),
        ("bias", bias, uses_cb),
    ] {
        if !used && value != 0.0 {
            return Err(format!(
                "--{flag} {value} has no effect on --spline {}: tension is used by cardinal and tcb, continuity and bias by tcb",
                kind.name()
            ));
        }
    }
    Ok(kind)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_name_round_trips_and_bad_flags_are_named() {
        for &name in SplineKind::names() {
            let k = kind(name, 0.0, 0.0, 0.0).unwrap();
            assert_eq!(k.name(), name);
            assert_eq!(k.is_interpolating(), name != "bspline");
        }
        let e = kind("centripetl", 0.0, 0.0, 0.0).unwrap_err();
        assert!(
            e.starts_with("--spline centripetl: unknown value; did you mean centripetal?"),
            "{e}"
        );
        let e = kind("cubic", 0.0, 0.0, 0.0).unwrap_err();
        assert!(e.contains("(expected auto, linear, "), "{e}");
        assert!(e.ends_with("; CUBICSPLINE output is --emit cubic"), "{e}");
        let e = kind("cardinal", f64::NAN, 0.0, 0.0).unwrap_err();
        assert!(e.starts_with("--tension NaN: must be"), "{e}");
        let e = kind("tcb", 0.0, 1.5, 0.0).unwrap_err();
        assert!(e.starts_with("--continuity 1.5: must be"), "{e}");
        let e = kind("natural", 0.5, 0.0, 0.0).unwrap_err();
        assert!(
            e.starts_with("--tension 0.5 has no effect on --spline natural"),
            "{e}"
        );
        let e = kind("cardinal", 0.5, 0.0, 0.2).unwrap_err();
        assert!(e.starts_with("--bias 0.2 has no effect"), "{e}");
        assert_eq!(
            kind("cardinal", 0.5, 0.0, 0.0),
            Ok(SplineKind::Cardinal { tension: 0.5 })
        );
    }
}
