//! The `gltf` crate (crates.io `gltf`, the reader bevy and most Rust
//! engines load glTF with) as an oracle for what `reparam` writes: every
//! output loads with `gltf::import` (parsing, validation, buffers from
//! the GLB chunk, `.bin` files and data URIs, images), and every
//! animation channel its readers decode (`read_inputs`, `read_outputs`)
//! holds the same keys, as f32, as the project's own decoder gives
//! ([`Asset::channels`]). The outputs: the committed fixtures, random
//! assets built here, and the real-asset corpus, each re-timed into the
//! three containers (`.glb`, `.gltf` with `.bin` files, `.gltf` with data
//! URIs) with `--emit linear` and `--emit cubic`.
//!
//! The crate refuses some inputs (an `extensionsRequired` it does not
//! support, `KHR_animation_pointer` channels, which have no `node`): a
//! real asset it refuses is skipped, and counted. The project keeps its
//! own reader (docs/decisions/0001-json-tree-not-gltf-crate.md); the
//! crate is a dev-dependency only.

use crate::common;

use common::{fixture, reparam_cli};
use gltf::animation::util::ReadOutputs;
use gltf::animation::Interpolation as CrateInterpolation;
use gltf_pace::{Asset, Interpolation};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The three output containers: (extension, extra flag).
const CONTAINERS: [(&str, &str); 3] = [("glb", ""), ("gltf", "--external"), ("gltf", "--embed")];

/// The two output interpolations.
const EMITS: [&str; 2] = ["linear", "cubic"];

/// One channel's keys as the `gltf` crate decodes them.
#[derive(Debug)]
struct CrateChannel {
    path: &'static str,
    interpolation: CrateInterpolation,
    times: Vec<f32>,
    /// Flat: every element of the output accessor in order, so for
    /// CUBICSPLINE in-tangent, value, out-tangent per key.
    values: Vec<f32>,
}

/// What the comparisons covered.
#[derive(Debug, Default)]
struct Tally {
    files: usize,
    channels: usize,
    keys: usize,
    /// Channels by target path.
    by_path: BTreeMap<&'static str, usize>,
    /// Channels by interpolation.
    by_interpolation: BTreeMap<&'static str, usize>,
    /// CUBICSPLINE channels compared.
    cubic: usize,
    /// Pointer channels left out (the crate does not read them).
    pointer: usize,
}

impl Tally {
    fn add(&mut self, other: Tally) {
        self.files += other.files;
        self.channels += other.channels;
        self.keys += other.keys;
        self.cubic += other.cubic;
        self.pointer += other.pointer;
        for (k, v) in other.by_path {
            *self.by_path.entry(k).or_default() += v;
        }
        for (k, v) in other.by_interpolation {
            *self.by_interpolation.entry(k).or_default() += v;
        }
    }
}

/// Loads `path` with `gltf::import` and decodes every channel with the
/// crate's readers, by (animation, channel) index. Errs where the crate
/// refuses the file, or cannot read one of its channels: a sampler
/// accessor of count 0 (invalid glTF) makes its reader underflow
/// (gltf 1.4.1 `accessor::Iter::new` computes `count - 1`).
fn crate_channels(path: &Path) -> Result<BTreeMap<(usize, usize), CrateChannel>, String> {
    let (document, buffers, _images) = gltf::import(path).map_err(|e| e.to_string())?;
    let mut out = BTreeMap::new();
    for animation in document.animations() {
        for channel in animation.channels() {
            let place = format!(
                "{}: animations[{}].channels[{}]",
                path.display(),
                animation.index(),
                channel.index()
            );
            let sampler = channel.sampler();
            for accessor in [sampler.input(), sampler.output()] {
                if accessor.count() == 0 {
                    return Err(format!(
                        "{place}: accessor {} has count 0, which the crate's reader cannot read",
                        accessor.index()
                    ));
                }
            }
            let reader = channel.reader(|b| Some(&buffers[b.index()]));
            let times: Vec<f32> = reader
                .read_inputs()
                .unwrap_or_else(|| panic!("{place}: the crate reads no inputs"))
                .collect();
            let outputs = reader
                .read_outputs()
                .unwrap_or_else(|| panic!("{place}: the crate reads no outputs"));
            let (path, values): (&'static str, Vec<f32>) = match outputs {
                ReadOutputs::Translations(it) => ("translation", it.flatten().collect()),
                ReadOutputs::Rotations(it) => ("rotation", it.into_f32().flatten().collect()),
                ReadOutputs::Scales(it) => ("scale", it.flatten().collect()),
                ReadOutputs::MorphTargetWeights(it) => ("weights", it.into_f32().collect()),
            };
            let ch = CrateChannel {
                path,
                interpolation: channel.sampler().interpolation(),
                times,
                values,
            };
            out.insert((animation.index(), channel.index()), ch);
        }
    }
    Ok(out)
}

/// Asserts that the crate loads `path` and decodes every channel the
/// project decodes (pointer channels aside) to the same keys as f32.
fn compare(path: &Path) -> Tally {
    let name = path.display();
    let theirs = crate_channels(path).unwrap_or_else(|e| panic!("gltf crate on {name}: {e}"));
    let ours = Asset::load(path)
        .and_then(|a| a.channels())
        .unwrap_or_else(|e| panic!("gltf-pace on {name}: {e}"));
    let mut tally = Tally {
        files: 1,
        ..Tally::default()
    };
    let mut seen = 0;
    for ch in &ours {
        let (a, c) = (ch.info.animation, ch.info.channel);
        let place = format!("{name}: animations[{a}].channels[{c}]");
        if ch.info.path == "pointer" {
            tally.pointer += 1;
            continue;
        }
        let Some(t) = theirs.get(&(a, c)) else {
            panic!("{place}: the gltf crate has no such channel");
        };
        seen += 1;
        assert_eq!(t.path, ch.info.path, "{place}: target path");
        let interpolation = match ch.track.interpolation {
            Interpolation::Step => CrateInterpolation::Step,
            Interpolation::Linear => CrateInterpolation::Linear,
            Interpolation::CubicSpline => CrateInterpolation::CubicSpline,
        };
        assert_eq!(t.interpolation, interpolation, "{place}: interpolation");
        let track = &ch.track;
        let times: Vec<f32> = track.times.iter().map(|&x| x as f32).collect();
        assert_eq!(t.times, times, "{place}: times");
        let per_key = if interpolation == CrateInterpolation::CubicSpline {
            3
        } else {
            1
        };
        assert_eq!(
            track.values.len(),
            per_key * track.width * track.len(),
            "{place}: the project's layout"
        );
        assert_eq!(t.values.len(), track.values.len(), "{place}: value count");
        for (i, (&x, &y)) in track.values.iter().zip(&t.values).enumerate() {
            assert_eq!(x as f32, y, "{place}: component {i}");
        }
        tally.channels += 1;
        tally.keys += track.len();
        *tally.by_path.entry(t.path).or_default() += 1;
        *tally
            .by_interpolation
            .entry(ch.track.interpolation.as_gltf())
            .or_default() += 1;
        if per_key == 3 {
            tally.cubic += 1;
        }
    }
    // no channel the crate reads is missing from the project's list
    assert_eq!(seen, theirs.len(), "{name}: channel counts");
    tally
}

/// Re-times `input` into every container with every emit, under `dir`
/// with names starting `stem`; returns the outputs.
fn retime_all(input: &Path, dir: &Path, stem: &str) -> Vec<PathBuf> {
    let mut outputs = Vec::new();
    for emit in EMITS {
        for (k, (ext, flag)) in CONTAINERS.iter().enumerate() {
            let out = dir.join(format!("{stem}-{emit}-{k}.{ext}"));
            let mut args = vec![
                input.to_str().expect("utf-8 path"),
                "-o",
                out.to_str().expect("utf-8 path"),
                "-q",
                "--emit",
                emit,
            ];
            if !flag.is_empty() {
                args.push(flag);
            }
            let o = reparam_cli(&args);
            assert!(
                o.status.success(),
                "reparam {args:?}: {}",
                String::from_utf8_lossy(&o.stderr)
            );
            outputs.push(out);
        }
    }
    outputs
}

#[test]
fn gltf_crate_reads_the_re_timed_fixtures_in_every_container() {
    let dir = tempfile::tempdir().expect("tempdir");
    let mut tally = Tally::default();
    for name in ["camera_path.gltf", "cubic_path.glb", "embedded.gltf"] {
        let stem = name.split('.').next().expect("stem");
        // the input itself too: two decoders of one file
        tally.add(compare(&fixture(name)));
        for out in retime_all(&fixture(name), dir.path(), stem) {
            tally.add(compare(&out));
        }
    }
    eprintln!("gltf crate on the re-timed fixtures: {tally:?}");
    // 3 fixtures, each with 3 containers × 2 emits; 2 + 1 + 2 channels
    assert_eq!(tally.files, 3 * 7);
    assert_eq!(tally.channels, 5 * 7, "{tally:?}");
    // --emit cubic writes CUBICSPLINE keys on the two re-timed paths (the
    // STEP translation of embedded.gltf is left as it was)
    assert!(tally.cubic >= 6, "{tally:?}");
}

/// xorshift64*, deterministic for a seed.
struct Rng(u64);

impl Rng {
    fn unit(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }

    fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.unit()
    }
}

/// A random asset in the manner of `examples/gen_random_assets.rs`: a
/// moving node (a translation path, LINEAR or CUBICSPLINE, with a
/// rotation, a scale and two morph-target weights on the same times)
/// carrying a child, and a second animation with a STEP path.
fn random_asset(rng: &mut Rng, index: usize, dir: &Path) -> PathBuf {
    let n = 3 + (rng.unit() * 40.0) as usize;
    let duration = rng.range(0.5, 20.0);
    let mut times: Vec<f64> = (0..n).map(|_| rng.unit() * duration).collect();
    times.sort_by(f64::total_cmp);
    times[0] = 0.0;
    times[n - 1] = duration;
    for i in 1..n {
        if times[i] <= times[i - 1] + 1e-3 {
            times[i] = times[i - 1] + 1e-3;
        }
    }
    let scale = 10f64.powf(rng.range(-2.0, 3.0));
    let (w, phase) = (rng.range(0.5, 3.0), rng.range(0.0, 3.0));
    let points: Vec<[f64; 3]> = (0..n)
        .map(|i| {
            let u = i as f64 / (n - 1) as f64;
            let p = match index % 3 {
                0 => [rng.unit(), rng.unit(), rng.unit()],
                1 => [(w * u * 3.0).cos(), (w * u * 3.0 + phase).sin(), 0.3 * u],
                _ => [u, 0.5 * u, if i % 2 == 0 { 0.0 } else { 0.1 }],
            };
            p.map(|c| scale * c)
        })
        .collect();
    let cubic = index % 2 == 1;
    let interpolation = if cubic { "CUBICSPLINE" } else { "LINEAR" };
    // CUBICSPLINE elements: in-tangent, value, out-tangent per key
    let with_tangents = |values: Vec<Vec<f64>>| -> Vec<f64> {
        let mut out = Vec::new();
        for (i, v) in values.iter().enumerate() {
            if cubic {
                let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
                let dt = (times[b] - times[a]).max(1e-6);
                let m: Vec<f64> = (0..v.len())
                    .map(|c| (values[b][c] - values[a][c]) / dt)
                    .collect();
                out.extend(&m);
                out.extend(v);
                out.extend(&m);
            } else {
                out.extend(v);
            }
        }
        out
    };
    let mut g = common::Gltf::new();
    let rider = g.node("rider", &[], false);
    let mover = g.node(&format!("mover_{index}"), &[rider], true);
    let hopper = g.node("hopper", &[], true);
    let translations = with_tangents(points.iter().map(|p| p.to_vec()).collect());
    g.node_channel(
        0,
        mover,
        "translation",
        (&times, &translations),
        interpolation,
    );
    let rotations: Vec<f64> = times
        .iter()
        .flat_map(|&t| {
            let half = 0.5 * t / duration * std::f64::consts::PI;
            [0.0, half.sin(), 0.0, half.cos()]
        })
        .collect();
    g.node_channel(0, mover, "rotation", (&times, &rotations), "LINEAR");
    let scales = with_tangents(
        times
            .iter()
            .map(|&t| vec![1.0 + t / duration, 1.0, 1.0 - 0.5 * t / duration])
            .collect(),
    );
    g.node_channel(0, mover, "scale", (&times, &scales), interpolation);
    let weights: Vec<f64> = times
        .iter()
        .flat_map(|&t| [t / duration, 1.0 - t / duration])
        .collect();
    g.node_channel(0, mover, "weights", (&times, &weights), "LINEAR");
    let hops: Vec<f64> = (0..4).flat_map(|i| [i as f64, 0.0, 0.0]).collect();
    g.node_channel(
        1,
        hopper,
        "translation",
        (&[0.0, 1.0, 2.5, 3.0], &hops),
        "STEP",
    );
    g.write(dir, &format!("r{index:02}.gltf"))
}

#[test]
fn gltf_crate_reads_re_timed_random_assets() {
    let dir = tempfile::tempdir().expect("tempdir");
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let mut tally = Tally::default();
    const ASSETS: usize = 40;
    for i in 0..ASSETS {
        let input = random_asset(&mut rng, i, dir.path());
        // the input itself too: two decoders of one file
        tally.add(compare(&input));
        for out in retime_all(&input, dir.path(), &format!("r{i:02}")) {
            tally.add(compare(&out));
        }
    }
    eprintln!("gltf crate on re-timed random assets: {tally:?}");
    assert_eq!(tally.files, ASSETS * 7);
    // 5 channels a file: translation, rotation, scale, weights, STEP
    assert_eq!(tally.channels, ASSETS * 7 * 5, "{tally:?}");
    assert_eq!(tally.by_path["weights"], ASSETS * 7, "{tally:?}");
    // --emit cubic makes each path CUBICSPLINE (its warped siblings are
    // LINEAR), and half the inputs are CUBICSPLINE
    assert!(tally.cubic >= ASSETS * 3, "{tally:?}");
}

#[test]
fn gltf_crate_reads_the_re_timed_real_assets() {
    let Some(files) = common::corpus("real-assets") else {
        return;
    };
    let dir = tempfile::tempdir().expect("tempdir");
    let mut tally = Tally::default();
    let mut refused = Vec::new();
    for (i, input) in files.iter().enumerate() {
        if let Err(e) = crate_channels(input) {
            refused.push(e);
            continue;
        }
        tally.add(compare(input));
        for out in retime_all(input, dir.path(), &format!("c{i:02}")) {
            tally.add(compare(&out));
        }
    }
    eprintln!(
        "gltf crate on the re-timed real assets: {} inputs, {} refused by the crate{}; {tally:?}",
        files.len(),
        refused.len(),
        refused
            .iter()
            .map(|r| format!("\n  skipped {r}"))
            .collect::<String>()
    );
    assert!(files.len() >= 10, "{files:?}");
    // each input the crate reads, and its 6 outputs: of the 10 files
    // (2,339 channels) the crate reads all but magnum's animation.gltf
    // (a deliberately invalid file with empty accessors)
    assert!(refused.len() <= 1, "{refused:?}");
    assert!(tally.files >= 9 * 7, "{tally:?}");
    assert!(tally.channels >= 2300 * 7, "{tally:?}");
    assert!(tally.cubic >= 20, "{tally:?}");
}
