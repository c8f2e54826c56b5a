//! Shared test helpers: paths, and the Khronos glTF-Validator run through
//! `node tests/js/validate.mjs` (installed by `npm ci --prefix tests/js`).
#![allow(dead_code)]

pub mod bench_asset;
pub mod curve;
pub mod played;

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

/// The folder beside the clone where the third-party corpora live (they
/// are not copied into the repository).
pub fn shared_dir() -> PathBuf {
    crate_root().join("..").join("shared")
}

/// Every `.gltf`/`.glb` under `corpus/<name>` of [`shared_dir`], sorted,
/// or `None` (after saying so) when that corpus is absent, outside CI:
/// under `CI=true` its absence fails the test.
pub fn corpus(name: &str) -> Option<Vec<PathBuf>> {
    let root = shared_dir().join("corpus").join(name);
    if !root.is_dir() {
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "{} is missing under CI",
            root.display()
        );
        eprintln!("skipped: {} not found", root.display());
        return None;
    }
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
            .unwrap_or_else(|e| panic!("cannot read corpus {}: {e}", dir.display()))
            .map(|e| e.expect("dir entry").path())
            .collect();
        entries.sort();
        for p in entries {
            if p.is_dir() {
                walk(&p, out);
            } else if matches!(p.extension().and_then(|e| e.to_str()), Some("gltf" | "glb")) {
                out.push(p);
            }
        }
    }
    let mut files = Vec::new();
    walk(&root, &mut files);
    Some(files)
}

/// A seeded stream of uniform values in [0, 1), for the seeded sweeps of
/// the tests: a 64-bit LCG (Knuth's MMIX constants), its top 53 bits.
pub fn seeded(seed: u64) -> impl FnMut() -> f64 {
    let mut state = seed;
    move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The position a glTF player shows at time `t` (Appendix C: STEP holds,
/// LINEAR interpolates, CUBICSPLINE is Hermite with tangents × dt).
pub fn evaluate(track: &gltf_pace::Track, t: f64) -> [f64; 3] {
    use gltf_pace::Interpolation;
    let n = track.len();
    let v = |i: usize| -> [f64; 3] {
        let p = track.key_value(i);
        [p[0], p[1], p[2]]
    };
    if t <= track.times[0] {
        return v(0);
    }
    if t >= track.times[n - 1] {
        return v(n - 1);
    }
    let k = track.times.partition_point(|&x| x <= t) - 1;
    let dt = track.times[k + 1] - track.times[k];
    let u = (t - track.times[k]) / dt;
    let (a, b) = (v(k), v(k + 1));
    match track.interpolation {
        Interpolation::Step => a,
        Interpolation::Linear => [0, 1, 2].map(|c| a[c] + (b[c] - a[c]) * u),
        Interpolation::CubicSpline => {
            let m0 = track.out_tangent(k).expect("cubic");
            let m1 = track.in_tangent(k + 1).expect("cubic");
            let (u2, u3) = (u * u, u * u * u);
            [0, 1, 2].map(|c| {
                (2.0 * u3 - 3.0 * u2 + 1.0) * a[c]
                    + (u3 - 2.0 * u2 + u) * dt * m0[c]
                    + (-2.0 * u3 + 3.0 * u2) * b[c]
                    + (u3 - u2) * dt * m1[c]
            })
        }
    }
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

    /// The codes of the error messages.
    pub fn error_codes(&self) -> std::collections::BTreeSet<String> {
        self.errors()
            .iter()
            .map(|m| m["code"].as_str().unwrap_or("").to_string())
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

/// True when the JavaScript oracle package `package` (in tests/js) and
/// node are installed. Without them a test skips that check, saying so,
/// except under `CI=true`, where it fails: `scripts/test.sh` installs
/// them from the committed lock file.
pub fn oracle(package: &str) -> bool {
    let installed = crate_root()
        .join("tests/js/node_modules")
        .join(package)
        .is_dir()
        && Command::new("node")
            .arg("--version")
            .output()
            .is_ok_and(|o| o.status.success());
    if !installed {
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "{package} is missing under CI: run `npm ci --prefix tests/js`"
        );
        eprintln!(
            "skipped: the {package} check (node and `npm ci --prefix tests/js` install it; scripts/test.sh does)"
        );
    }
    installed
}

/// Validates many files with one node process. Without the validator
/// installed (see [`oracle`]) every file is reported with no issue, so
/// the rest of a test still runs.
pub fn validate_many(paths: &[PathBuf]) -> Vec<ValidatorReport> {
    let js = crate_root().join("tests/js");
    if !oracle("gltf-validator") {
        return paths
            .iter()
            .map(|p| ValidatorReport {
                file: p.display().to_string(),
                num_errors: 0,
                num_warnings: 0,
                messages: Vec::new(),
            })
            .collect();
    }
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

/// One translation (or rotation) track as three.js plays it.
#[derive(Debug, Clone, PartialEq)]
pub struct PlayedTrack {
    /// three's track name (`<node>.position`).
    pub name: String,
    /// The interpolation three chose (`LINEAR`, `STEP`, `CUBICSPLINE`).
    pub interpolation: String,
    /// Sample times in seconds, evenly spaced over the track.
    pub times: Vec<f64>,
    /// Played positions, x, y, z per sample (rotations: x, y, z, w).
    pub values: Vec<f64>,
}

/// Plays every translation track of each file with three.js
/// (`tests/js/play.mjs`) at `samples` evenly spaced times; one node
/// process for all files. `None` (the test skips that check) without
/// three.js installed (see [`oracle`]).
pub fn play_translations(samples: usize, paths: &[PathBuf]) -> Option<Vec<Vec<PlayedTrack>>> {
    play_property("position", samples, paths)
}

/// [`play_translations`] for the rotation tracks (`<node>.quaternion`):
/// x, y, z, w per sample.
pub fn play_rotations(samples: usize, paths: &[PathBuf]) -> Option<Vec<Vec<PlayedTrack>>> {
    play_property("quaternion", samples, paths)
}

/// The tracks of three.js property `property` played by `play.mjs`.
fn play_property(
    property: &str,
    samples: usize,
    paths: &[PathBuf],
) -> Option<Vec<Vec<PlayedTrack>>> {
    let js = crate_root().join("tests/js");
    if !oracle("three") {
        return None;
    }
    let result = Command::new("node")
        .env("PLAY", property)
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
    Some(out)
}

/// A small glTF asset built in code, written as one `.gltf` with a data
/// URI buffer: nodes, skins, cameras and animation channels of f32 keys.
#[derive(Debug, Default)]
pub struct Gltf {
    /// The document, without `buffers`, `bufferViews` and `accessors`.
    pub doc: serde_json::Value,
    bytes: Vec<u8>,
    views: Vec<serde_json::Value>,
    accessors: Vec<serde_json::Value>,
}

impl Gltf {
    /// An asset with no nodes and one animation slot.
    pub fn new() -> Gltf {
        Gltf {
            doc: serde_json::json!({
                "asset": {"version": "2.0"},
                "scenes": [{"nodes": []}],
                "scene": 0,
                "nodes": [],
                "animations": [],
            }),
            ..Gltf::default()
        }
    }

    /// Adds a node named `name` with `children`, at the scene root when
    /// `root`; returns its index.
    pub fn node(&mut self, name: &str, children: &[usize], root: bool) -> usize {
        let nodes = self.doc["nodes"].as_array_mut().expect("nodes");
        nodes.push(serde_json::json!({"name": name}));
        let i = nodes.len() - 1;
        if !children.is_empty() {
            nodes[i]["children"] = serde_json::json!(children);
        }
        if root {
            self.doc["scenes"][0]["nodes"]
                .as_array_mut()
                .expect("scene nodes")
                .push(serde_json::json!(i));
        }
        i
    }

    /// Adds an f32 accessor of `ty` (SCALAR with min/max when `bounds`).
    pub fn accessor(&mut self, values: &[f64], ty: &str, bounds: bool) -> usize {
        let width = match ty {
            "SCALAR" => 1,
            "VEC3" => 3,
            "VEC4" => 4,
            t => panic!("type {t}"),
        };
        let offset = self.bytes.len();
        for v in values {
            self.bytes.extend((*v as f32).to_le_bytes());
        }
        self.views.push(
            serde_json::json!({"buffer": 0, "byteOffset": offset, "byteLength": 4 * values.len()}),
        );
        let mut a = serde_json::json!({
            "bufferView": self.views.len() - 1,
            "componentType": 5126,
            "count": values.len() / width,
            "type": ty,
        });
        if bounds {
            let f = |v: f64| f64::from(v as f32);
            let lo = values.iter().copied().map(f).fold(f64::INFINITY, f64::min);
            let hi = values
                .iter()
                .copied()
                .map(f)
                .fold(f64::NEG_INFINITY, f64::max);
            a["min"] = serde_json::json!([lo]);
            a["max"] = serde_json::json!([hi]);
        }
        self.accessors.push(a);
        self.accessors.len() - 1
    }

    /// Adds a channel to animation `anim` (created as needed) with a
    /// sampler of its own; `target` is the channel's target object
    /// (`{"node": 0, "path": "translation"}`, or a pointer target).
    pub fn channel(
        &mut self,
        anim: usize,
        target: serde_json::Value,
        (times, values, ty): (&[f64], &[f64], &str),
        interpolation: &str,
    ) {
        let input = self.accessor(times, "SCALAR", true);
        let output = self.accessor(values, ty, false);
        let anims = self.doc["animations"].as_array_mut().expect("animations");
        while anims.len() <= anim {
            anims.push(serde_json::json!({"samplers": [], "channels": []}));
        }
        let a = &mut anims[anim];
        let samplers = a["samplers"].as_array_mut().expect("samplers");
        samplers.push(
            serde_json::json!({"input": input, "output": output, "interpolation": interpolation}),
        );
        let s = samplers.len() - 1;
        a["channels"]
            .as_array_mut()
            .expect("channels")
            .push(serde_json::json!({"sampler": s, "target": target}));
    }

    /// [`Gltf::channel`] on `node`'s core `path`.
    pub fn node_channel(
        &mut self,
        anim: usize,
        node: usize,
        path: &str,
        keys: (&[f64], &[f64]),
        interpolation: &str,
    ) {
        let ty = match path {
            "translation" | "scale" => "VEC3",
            "rotation" => "VEC4",
            _ => "SCALAR",
        };
        let target = serde_json::json!({"node": node, "path": path});
        self.channel(anim, target, (keys.0, keys.1, ty), interpolation);
    }

    /// Writes the asset to `dir/name` and returns the path.
    pub fn write(&self, dir: &Path, name: &str) -> PathBuf {
        use base64::Engine as _;
        let mut doc = self.doc.clone();
        let mut bytes = self.bytes.clone();
        while bytes.len() % 4 != 0 {
            bytes.push(0);
        }
        doc["buffers"] = serde_json::json!([{
            "byteLength": bytes.len(),
            "uri": format!("data:application/octet-stream;base64,{}", base64::engine::general_purpose::STANDARD.encode(&bytes)),
        }]);
        doc["bufferViews"] = serde_json::json!(self.views);
        doc["accessors"] = serde_json::json!(self.accessors);
        let path = dir.join(name);
        std::fs::write(&path, serde_json::to_vec_pretty(&doc).expect("json")).expect("write");
        path
    }
}

/// Runs `gltf-pace reparam` with `args`.
pub fn reparam_cli(args: &[&str]) -> std::process::Output {
    bin()
        .arg("reparam")
        .args(args)
        .output()
        .expect("run gltf-pace")
}

/// Reads a JSON file.
pub fn read_json(path: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(path).expect("read")).expect("json")
}

/// A slow semicircle of radius 3 about x = 500 (node "Far"), keyed at 9
/// uneven times over 100 s: at 30 keys/s a chord is 3e-3 and one f32 step
/// of its coordinates 6e-5, so CUBICSPLINE output misses 3e-4 by that
/// floor.
pub fn coarse_semicircle(dir: &Path) -> PathBuf {
    let times = [0.0, 1.0, 2.0, 3.0, 60.0, 70.0, 80.0, 90.0, 100.0];
    let keys: Vec<f64> = (0..9)
        .flat_map(|k| {
            let a = std::f64::consts::PI * k as f64 / 8.0;
            [500.0 + 3.0 * a.cos(), 3.0 * a.sin(), 0.0]
        })
        .collect();
    let mut g = Gltf::new();
    let n = g.node("Far", &[], true);
    g.node_channel(0, n, "translation", (&times, &keys), "LINEAR");
    g.write(dir, "far.gltf")
}

/// Runs `gltf-pace ARGS` with `input` on its standard input.
pub fn run_piped(args: &[&str], input: &[u8]) -> std::process::Output {
    use std::io::Write as _;
    use std::process::Stdio;
    let mut child = bin()
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run gltf-pace");
    child
        .stdin
        .take()
        .expect("stdin")
        .write_all(input)
        .expect("write stdin");
    child.wait_with_output().expect("wait for gltf-pace")
}

/// A command's standard error, as text.
pub fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A command's standard output, as text.
pub fn stdout(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// A path as the `&str` argument a command takes.
pub fn s(p: &Path) -> &str {
    p.to_str().expect("a UTF-8 path")
}

/// The buffer storage the tests' `embed` flag means: data URIs, or `.bin`
/// files (not the input's form, which the tests choose explicitly).
pub fn storage(embed: bool) -> gltf_pace::gltf_io::Buffers {
    if embed {
        gltf_pace::gltf_io::Buffers::Embed
    } else {
        gltf_pace::gltf_io::Buffers::External
    }
}

/// The ease `spec` built without a key profile, backing up allowed when
/// `allow_backtrack`.
pub fn build_ease(
    spec: &str,
    allow_backtrack: bool,
) -> Result<gltf_pace::ease::Ease, gltf_pace::ease::EaseError> {
    gltf_pace::ease::EaseSpec::parse(spec)?.build(None, allow_backtrack)
}
