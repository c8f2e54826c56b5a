//! Re-timing and emission measured by playing the result as a player does.

use glam::DVec3;
use gltf_pace::arclen::{ArcLengthMap, ArcLengthOptions};
use gltf_pace::curve::{fit, Keys, SplineKind};
use gltf_pace::emit::{emit, key_times, Emit, Timing};
use gltf_pace::measure::{ease_err, keys_off, speed_stats};
use gltf_pace::retime::{Holds, TimeWarp};

fn helix_keys() -> (Vec<f64>, Vec<DVec3>, Vec<DVec3>) {
    // a helix keyed at uneven times with per-second tangents
    let times: Vec<f64> = vec![0.0, 0.3, 1.1, 1.5, 2.6, 3.0, 4.2];
    let pts = times
        .iter()
        .map(|&t: &f64| DVec3::new((1.3 * t).cos() * 2.0, (1.3 * t).sin() * 2.0, 0.4 * t * t))
        .collect();
    let tan = times
        .iter()
        .map(|&t: &f64| DVec3::new(-(1.3 * t).sin() * 2.6, (1.3 * t).cos() * 2.6, 0.8 * t))
        .collect();
    (times, pts, tan)
}

#[test]
fn linear_emission_is_constant_speed() {
    let (times, pts, tan) = helix_keys();
    let keys = Keys {
        times: &times,
        points: &pts,
        tangents: Some((&tan, &tan)),
    };
    let path = fit(&keys, &SplineKind::Hermite).unwrap();
    let map = ArcLengthMap::new(&path, &ArcLengthOptions::default());
    let ease = gltf_pace::ease::parse("constant")
        .unwrap()
        .build(None, false)
        .unwrap();
    let warp = TimeWarp::new(&path, &map, &ease, Holds::Keep).unwrap();
    for mode in [Emit::Linear, Emit::Cubic] {
        let kt = key_times(&warp, Timing::Fps(30.0), mode);
        let out = emit(&path, &warp, &kt, mode);
        let st = speed_stats(&out).unwrap();
        let off = keys_off(&out, &pts).unwrap();
        let ee = ease_err(&out, |t| t).unwrap();
        eprintln!(
            "{mode:?}: keys {} speed_dev {:.3e} keys_off {:.3e} ease_err {:.3e} len {} vs {}",
            kt.len(),
            st.speed_dev,
            off,
            ee,
            st.length,
            map.total()
        );
        let bound = if mode == Emit::Linear { 1e-4 } else { 3e-4 };
        assert!(
            st.speed_dev <= bound,
            "{mode:?}: speed_dev {}",
            st.speed_dev
        );
        assert!(off <= 1e-4, "{mode:?}: keys_off {off}");
        assert!(ee <= 1e-6, "{mode:?}: ease_err {ee}");
        assert_eq!(out.times[0], 0.0);
        assert_eq!(*out.times.last().unwrap(), 4.2f32 as f64);
    }
}

fn camera_keys() -> (Vec<f64>, Vec<DVec3>) {
    // uneven keys: speed jumps by 10x between stretches, sharp-ish turns
    let times = vec![0.0, 0.4, 0.6, 1.9, 2.0, 2.2, 3.5, 4.0, 6.0, 6.3];
    let pts = vec![
        DVec3::new(0.0, 1.0, 0.0),
        DVec3::new(1.0, 1.2, 0.5),
        DVec3::new(4.0, 1.5, 0.7),
        DVec3::new(5.0, 2.0, -1.0),
        DVec3::new(5.2, 2.0, -1.1),
        DVec3::new(3.0, 1.0, -4.0),
        DVec3::new(0.0, 0.5, -5.0),
        DVec3::new(-1.0, 0.5, -4.0),
        DVec3::new(-2.0, 3.0, 0.0),
        DVec3::new(-1.5, 3.0, 0.5),
    ];
    (times, pts)
}

#[test]
fn centripetal_camera_path_linear_and_cubic() {
    let (times, pts) = camera_keys();
    let keys = Keys {
        times: &times,
        points: &pts,
        tangents: None,
    };
    for kind in [SplineKind::Centripetal, SplineKind::Natural] {
        let path = fit(&keys, &kind).unwrap();
        let map = ArcLengthMap::new(&path, &ArcLengthOptions::default());
        let ease = gltf_pace::ease::parse("constant")
            .unwrap()
            .build(None, false)
            .unwrap();
        let warp = TimeWarp::new(&path, &map, &ease, Holds::Keep).unwrap();
        for mode in [Emit::Linear, Emit::Cubic] {
            let kt = key_times(&warp, Timing::Fps(30.0), mode);
            let out = emit(&path, &warp, &kt, mode);
            let st = speed_stats(&out).unwrap();
            let off = keys_off(&out, &pts).unwrap();
            eprintln!(
                "{kind:?} {mode:?}: keys {} speed_dev {:.3e} keys_off {:.3e}",
                kt.len(),
                st.speed_dev,
                off
            );
        }
    }
}
