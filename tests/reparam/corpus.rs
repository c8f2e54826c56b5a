//! `reparam` on real third-party assets (`../shared/corpus/real-assets`:
//! skinned characters, Blender exports, three.js examples, deliberately
//! invalid files): every file goes through by default, skin joints are
//! left byte-identical, no channel is played worse, the validator finds
//! no error its input did not have, and three.js plays the re-timed keys
//! as they were measured. Skipped, with a message, where the corpus is
//! absent (a clone without ../shared), except under CI=true.

use crate::common;

use common::{bin, play_translations, read_json, validate_many};
use gltf_pace::gltf_io::Asset;
use gltf_pace::track::{TargetPath, Track};
use serde_json::Value;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// The corpus files, or `None` where the corpus is absent.
fn corpus() -> Option<Vec<PathBuf>> {
    let files = common::corpus("real-assets")?;
    assert!(files.len() >= 10, "corpus looks incomplete: {files:?}");
    Some(files)
}

/// Runs reparam on every file into `dir` with `args`; returns (input,
/// output, report) per file, asserting exit 0.
fn run_all(files: &[PathBuf], dir: &Path, args: &[&str]) -> Vec<(PathBuf, PathBuf, Value)> {
    files
        .iter()
        .enumerate()
        .map(|(i, f)| {
            let ext = f.extension().unwrap().to_str().unwrap();
            let out = dir.join(format!("{i}.{ext}"));
            let report = dir.join(format!("{i}.json"));
            let o = bin()
                .arg("reparam")
                .arg(f)
                .arg("-o")
                .arg(&out)
                .arg("--report")
                .arg(&report)
                .args(args)
                .output()
                .expect("run");
            assert!(
                o.status.success(),
                "{} {args:?}: {}",
                f.display(),
                String::from_utf8_lossy(&o.stderr)
            );
            (f.clone(), out, read_json(&report)["files"][0].clone())
        })
        .collect()
}

/// One channel: (animation, channel), its node, and its keys where they
/// decode (`None` for a broken sampler).
type Sampled = ((usize, usize), Option<usize>, Option<Track>);

/// Every channel's sampler, decoded where it decodes.
fn samplers(path: &Path) -> Vec<Sampled> {
    let asset = Asset::load(path).expect("load");
    let infos = asset.channel_infos().expect("channels");
    infos
        .iter()
        .map(|i| {
            let track = asset.decode_channel(i).ok().map(|c| c.track);
            ((i.animation, i.channel), i.node, track)
        })
        .collect()
}

/// The skins' joints and every node below one, read from the glTF JSON
/// (the rule's core, found independently of the tool's own rig).
fn skin_hierarchy(doc: &serde_json::Value) -> BTreeSet<usize> {
    let index = |v: &serde_json::Value| v.as_u64().map(|i| i as usize);
    let mut found: Vec<usize> = doc["skins"]
        .as_array()
        .into_iter()
        .flatten()
        .flat_map(|s| {
            s["joints"]
                .as_array()
                .into_iter()
                .flatten()
                .filter_map(index)
        })
        .collect();
    let mut seen = BTreeSet::new();
    while let Some(n) = found.pop() {
        if seen.insert(n) {
            let children = doc["nodes"][n]["children"].as_array();
            found.extend(children.into_iter().flatten().filter_map(index));
        }
    }
    seen
}

fn error_codes(reports: &[common::ValidatorReport]) -> Vec<BTreeSet<String>> {
    reports
        .iter()
        .map(common::ValidatorReport::error_codes)
        .collect()
}

#[test]
fn real_assets_go_through_and_joints_stay_as_they_were() {
    let Some(files) = corpus() else { return };
    let dir = tempfile::tempdir().unwrap();
    let runs = run_all(&files, dir.path(), &[]);
    let (mut joints, mut retimed) = (0, 0);
    for (input, output, report) in &runs {
        let in_skins = skin_hierarchy(Asset::load(input).unwrap().document());
        let before = samplers(input);
        let after = samplers(output);
        for (((a, c), node, was), (_, _, now)) in before.iter().zip(&after) {
            if node.is_some_and(|n| in_skins.contains(&n)) {
                joints += 1;
                assert_eq!(
                    was,
                    now,
                    "{}: animations[{a}].channels[{c}], a joint, changed",
                    input.display()
                );
            }
        }
        for ch in report["channels"].as_array().unwrap() {
            if ch["status"] != "retimed" {
                continue;
            }
            retimed += 1;
            let (before, after) = (
                ch["moving_speed_dev_before"].as_f64(),
                ch["moving_speed_dev_after"].as_f64().unwrap(),
            );
            let gain = before.is_none_or(|b| after <= 1e-3 || after * 100.0 <= b);
            assert!(
                gain && before.is_none_or(|b| after <= b),
                "{}: {ch}",
                input.display()
            );
            assert!(ch["path_dev"].is_number(), "{ch}");
            if after > 1e-4 {
                assert!(!ch["missed"].as_array().unwrap().is_empty(), "{ch}");
            }
        }
    }
    eprintln!(
        "real assets: {} files, {joints} joint channels unchanged, {retimed} re-timed",
        runs.len()
    );
    assert!(
        joints > 500 && retimed >= 5,
        "{joints} joints, {retimed} re-timed"
    );
    // no output has a validator error its input did not have
    let inputs = validate_many(&runs.iter().map(|r| r.0.clone()).collect::<Vec<_>>());
    let outputs = validate_many(&runs.iter().map(|r| r.1.clone()).collect::<Vec<_>>());
    for ((run, was), now) in runs
        .iter()
        .zip(error_codes(&inputs))
        .zip(error_codes(&outputs))
    {
        let new: Vec<_> = now.difference(&was).collect();
        assert!(
            new.is_empty(),
            "{}: new validator errors {new:?}",
            run.0.display()
        );
    }
}

/// The motion flags (`--orient`, `--speed`, `--duration`, `--space
/// world`) on every real asset: each file goes through, and the validator
/// finds no error its input did not have.
#[test]
fn the_motion_flags_add_no_validator_error() {
    let Some(files) = corpus() else { return };
    let sets: [&[&str]; 4] = [
        &["--orient", "--bank", "5"],
        &["--speed", "2", "--orient", "--emit", "cubic"],
        &[
            "--duration",
            "5",
            "--orient",
            "--forward",
            "+X",
            "--up",
            "+Z",
        ],
        &["--space", "world", "--orient"],
    ];
    let inputs = error_codes(&validate_many(&files));
    let mut retimed = 0;
    for args in sets {
        let dir = tempfile::tempdir().unwrap();
        let runs = run_all(&files, dir.path(), args);
        let outputs = validate_many(&runs.iter().map(|r| r.1.clone()).collect::<Vec<_>>());
        for ((run, was), now) in runs.iter().zip(&inputs).zip(error_codes(&outputs)) {
            let new: Vec<_> = now.difference(was).collect();
            assert!(
                new.is_empty(),
                "{} {args:?}: new validator errors {new:?}",
                run.0.display()
            );
            let channels = run.2["channels"].as_array().unwrap();
            retimed += channels.iter().filter(|c| c["status"] == "retimed").count();
        }
    }
    eprintln!("real assets under the motion flags: {retimed} channels re-timed in 4 runs, no new validator error");
    assert!(retimed > 20, "{retimed}");
}

#[test]
fn with_joints_no_channel_is_played_worse() {
    let Some(files) = corpus() else { return };
    let dir = tempfile::tempdir().unwrap();
    let mut retimed = 0;
    for (input, _, report) in run_all(&files, dir.path(), &["--joints"]) {
        for ch in report["channels"].as_array().unwrap() {
            if ch["status"] == "retimed" {
                retimed += 1;
                let after = ch["moving_speed_dev_after"].as_f64().unwrap();
                if let Some(before) = ch["moving_speed_dev_before"].as_f64() {
                    assert!(after <= before, "{}: {ch}", input.display());
                    assert!(
                        after <= 1e-3 || after * 100.0 <= before,
                        "{}: {ch}",
                        input.display()
                    );
                }
            }
        }
    }
    eprintln!("real assets with --joints: {retimed} channels re-timed, none played worse");
    assert!(retimed > 50);
}

#[test]
fn strict_refuses_the_faulty_files_naming_the_place() {
    let Some(files) = corpus() else { return };
    let dir = tempfile::tempdir().unwrap();
    let mut refused = 0;
    for (i, f) in files.iter().enumerate() {
        let out = dir.path().join(format!("{i}.glb"));
        let lenient = bin()
            .arg("reparam")
            .arg(f)
            .arg("-o")
            .arg(dir.path().join(format!("l{i}.glb")))
            .output()
            .unwrap();
        let faulty = String::from_utf8_lossy(&lenient.stdout).contains("with a fault left");
        let o = bin()
            .arg("reparam")
            .arg(f)
            .arg("-o")
            .arg(&out)
            .arg("--strict")
            .output()
            .unwrap();
        if faulty {
            refused += 1;
            assert_eq!(o.status.code(), Some(1), "{}", f.display());
            let err = String::from_utf8_lossy(&o.stderr);
            assert!(
                err.contains(&f.display().to_string()) && err.contains("animations["),
                "{err}"
            );
            assert!(!out.exists());
        } else {
            assert!(
                o.status.success(),
                "{}: {}",
                f.display(),
                String::from_utf8_lossy(&o.stderr)
            );
        }
    }
    assert!(refused >= 1, "the corpus has a file with an empty accessor");
}

#[test]
fn three_js_plays_the_re_timed_keys_as_measured() {
    let Some(files) = corpus() else { return };
    let dir = tempfile::tempdir().unwrap();
    let runs: Vec<_> = run_all(&files, dir.path(), &[])
        .into_iter()
        .filter(|r| {
            r.2["channels"]
                .as_array()
                .unwrap()
                .iter()
                .any(|c| c["status"] == "retimed")
        })
        // three.js binds tracks to a scene: files without one are not played
        .filter(|r| {
            Asset::load(&r.1).unwrap().document()["scenes"]
                .as_array()
                .is_some_and(|s| !s.is_empty())
        })
        .collect();
    assert!(runs.len() >= 3, "{}", runs.len());
    let outputs: Vec<PathBuf> = runs.iter().map(|r| r.1.clone()).collect();
    let Some(played) = play_translations(601, &outputs) else {
        return;
    };
    let mut checked = 0;
    for ((_, output, report), tracks) in runs.iter().zip(&played) {
        let asset = Asset::load(output).unwrap();
        let infos = asset.channel_infos().unwrap();
        // three.js makes one position track per translation channel, in
        // channel order, animation by animation
        let translations: Vec<_> = infos
            .iter()
            .filter(|i| i.target == Some(TargetPath::Translation) && i.pointer.is_none())
            .collect();
        assert_eq!(translations.len(), tracks.len(), "{}", output.display());
        for (info, played) in translations.iter().zip(tracks) {
            let entry = report["channels"]
                .as_array()
                .unwrap()
                .iter()
                .find(|c| c["animation"] == info.animation && c["channel"] == info.channel);
            if entry.is_none_or(|e| e["status"] != "retimed") {
                continue;
            }
            let track = asset.decode_channel(info).unwrap().track;
            let scale = track.values.iter().fold(1.0f64, |m, v| m.max(v.abs()));
            for (k, &t) in played.times.iter().enumerate() {
                let ours = common::evaluate(&track, t);
                for (c, v) in ours.iter().enumerate() {
                    let d = (v - played.values[3 * k + c]).abs();
                    assert!(
                        d <= 2e-6 * scale,
                        "{}: {} at {t}: {d}",
                        output.display(),
                        played.name
                    );
                }
            }
            checked += 1;
        }
    }
    eprintln!("three.js played {checked} re-timed channels as measured");
    assert!(checked >= 4, "{checked}");
}
