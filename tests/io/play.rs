//! The translation plays the same: three.js (an independent glTF player)
//! plays every fixture and every conversion of it identically, and agrees
//! with the keys this crate decodes, evaluated per glTF 2.0 Appendix C.

use crate::common;

use common::{fixture, play_translations, storage};
use gltf_pace::gltf_io::{Asset, SaveOptions};

/// Samples played by three.js per track.
const SAMPLES: usize = 193;

/// Largest difference allowed between three.js (f32 output buffers) and
/// the f64 evaluation here, in scene units per unit of coordinate
/// magnitude: a few f32 ulps.
const F32_PLAYBACK_TOLERANCE_REL: f64 = 4e-7;

use common::evaluate;

#[test]
fn three_js_plays_every_conversion_like_the_original_and_like_our_keys() {
    let dir = tempfile::tempdir().expect("tempdir");
    let mut files = Vec::new();
    let mut groups = Vec::new();
    for name in ["camera_path.gltf", "cubic_path.glb", "embedded.gltf"] {
        let start = files.len();
        files.push(fixture(name));
        let a = Asset::load(&fixture(name)).expect("load");
        let stem = name.split('.').next().expect("stem");
        for (suffix, embed) in [("glb", false), ("gltf", false), ("e.gltf", true)] {
            let out = dir.path().join(format!("{stem}.{suffix}"));
            a.save(&out, &SaveOptions::default().with_buffers(storage(embed)))
                .expect("save");
            files.push(out);
        }
        groups.push((name, start, a));
    }
    let Some(played) = play_translations(SAMPLES, &files) else {
        return;
    };
    for (name, start, asset) in groups {
        let original = &played[start];
        assert_eq!(original.len(), 1, "{name}: one translation track");
        for other in &played[start + 1..start + 4] {
            assert_eq!(other, original, "{name}: a conversion plays differently");
        }
        let ours = asset
            .channels()
            .expect("channels")
            .into_iter()
            .find(|c| c.info.path == "translation")
            .expect("translation");
        let three = &original[0];
        assert_eq!(
            three.interpolation,
            ours.track.interpolation.as_gltf(),
            "{name}"
        );
        let mut worst: f64 = 0.0;
        for (i, &t) in three.times.iter().enumerate() {
            // three.js samples at f64 times but its track times are f32,
            // as are ours; both evaluate the same keys.
            let want = evaluate(&ours.track, t);
            for (c, w) in want.iter().enumerate() {
                let got = three.values[3 * i + c];
                let err = (got - w).abs() / w.abs().max(1.0);
                worst = worst.max(err);
            }
        }
        assert!(
            worst <= F32_PLAYBACK_TOLERANCE_REL,
            "{name}: three.js differs by {worst:e}"
        );
    }
}
