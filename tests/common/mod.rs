//! Shared test helpers: paths, and the Khronos glTF-Validator run through
//! `node tests/js/validate.mjs` (installed by `npm ci --prefix tests/js`).
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

/// The crate root (where Cargo.toml is).
pub fn crate_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A committed fixture.
pub fn fixture(name: &str) -> PathBuf {
    crate_root().join("fixtures").join(name)
}

/// `<crate root>/../shared`, where the corpora live (beside the clone).
pub fn shared_dir() -> PathBuf {
    crate_root().join("..").join("shared")
}

/// One file's glTF-Validator verdict.
#[derive(Debug, Clone)]
pub struct ValidatorReport {
    /// The file validated.
    pub file: String,
    /// Issues of severity error.
    pub num_errors: u64,
    /// Issues of severity warning.
    pub num_warnings: u64,
    /// Every message (code, severity, pointer, message).
    pub messages: Vec<serde_json::Value>,
}

impl ValidatorReport {
    /// The error messages only, for assertion output.
    pub fn errors(&self) -> Vec<&serde_json::Value> {
        self.messages
            .iter()
            .filter(|m| m.get("severity").and_then(|s| s.as_u64()) == Some(0))
            .collect()
    }
}

/// Validates one file.
pub fn validate(path: &Path) -> ValidatorReport {
    validate_many(&[path.to_path_buf()]).remove(0)
}

/// Validates `paths` with one node process and fails the test, naming the
/// file and its error messages, unless every one has 0 validator errors.
/// Returns the reports (for counts and warnings).
pub fn assert_valid(paths: &[PathBuf]) -> Vec<ValidatorReport> {
    let reports = validate_many(paths);
    for r in &reports {
        assert_eq!(r.num_errors, 0, "{}: {:?}", r.file, r.errors());
    }
    reports
}

/// Validates many files with one node process. Panics (the test fails)
/// when node or the validator package is missing: CI installs them.
pub fn validate_many(paths: &[PathBuf]) -> Vec<ValidatorReport> {
    let js = crate_root().join("tests/js");
    assert!(
        js.join("node_modules/gltf-validator").is_dir(),
        "tests/js/node_modules/gltf-validator is missing: run `npm ci --prefix tests/js`"
    );
    let mut out = Vec::with_capacity(paths.len());
    for chunk in paths.chunks(200) {
        let result = Command::new("node")
            .arg(js.join("validate.mjs"))
            .args(chunk)
            .output()
            .expect("cannot run node");
        assert!(
            result.status.success(),
            "validate.mjs failed: {}",
            String::from_utf8_lossy(&result.stderr)
        );
        for line in String::from_utf8_lossy(&result.stdout).lines() {
            let v: serde_json::Value = serde_json::from_str(line).expect("validator JSON line");
            out.push(ValidatorReport {
                file: v["file"].as_str().unwrap_or_default().to_string(),
                num_errors: v["numErrors"].as_u64().expect("numErrors"),
                num_warnings: v["numWarnings"].as_u64().unwrap_or(0),
                messages: v["messages"].as_array().cloned().unwrap_or_default(),
            });
        }
    }
    assert_eq!(out.len(), paths.len(), "one report per file");
    out
}

/// The built `gltf-pace` binary.
pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_gltf-pace"))
}

/// One translation track as three.js plays it.
#[derive(Debug, Clone, PartialEq)]
pub struct PlayedTrack {
    /// three's track name (`<node>.position`).
    pub name: String,
    /// The interpolation three chose (`LINEAR`, `STEP`, `CUBICSPLINE`).
    pub interpolation: String,
    /// Sample times in seconds, evenly spaced over the track.
    pub times: Vec<f64>,
    /// Played positions, x, y, z per sample.
    pub values: Vec<f64>,
}

/// Plays every translation track of each file with three.js
/// (`tests/js/play.mjs`) at `samples` evenly spaced times; one node
/// process for all files.
pub fn play_translations(samples: usize, paths: &[PathBuf]) -> Vec<Vec<PlayedTrack>> {
    let js = crate_root().join("tests/js");
    assert!(
        js.join("node_modules/three").is_dir(),
        "tests/js/node_modules/three is missing: run `npm ci --prefix tests/js`"
    );
    let result = Command::new("node")
        .arg(js.join("play.mjs"))
        .arg(samples.to_string())
        .args(paths)
        .output()
        .expect("cannot run node");
    assert!(
        result.status.success(),
        "play.mjs failed: {}",
        String::from_utf8_lossy(&result.stderr)
    );
    let nums = |v: &serde_json::Value| -> Vec<f64> {
        v.as_array()
            .expect("array")
            .iter()
            .map(|x| x.as_f64().expect("number"))
            .collect()
    };
    let out: Vec<Vec<PlayedTrack>> = String::from_utf8_lossy(&result.stdout)
        .lines()
        .map(|line| {
            let v: serde_json::Value = serde_json::from_str(line).expect("play JSON line");
            v["tracks"]
                .as_array()
                .expect("tracks")
                .iter()
                .map(|t| PlayedTrack {
                    name: t["name"].as_str().unwrap_or_default().to_string(),
                    interpolation: t["interpolation"].as_str().unwrap_or_default().to_string(),
                    times: nums(&t["times"]),
                    values: nums(&t["values"]),
                })
                .collect()
        })
        .collect();
    assert_eq!(out.len(), paths.len(), "one line per file");
    out
}
