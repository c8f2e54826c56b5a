//! The command line refuses what would silently do nothing or do harm,
//! before any work: selectors that match nothing, colliding or
//! unwritable outputs, options that cannot matter; it keeps the user's
//! container, reads and writes pipes, and says what went wrong once, in
//! the user's own words.

use crate::common;

use common::{
    assert_valid, bin, fixture, read_json, reparam_cli, run_piped, s, stderr, stdout, Gltf,
};
use gltf_pace::gltf_io::Asset;
use std::path::{Path, PathBuf};

/// A small asset with a camera path, written to `dir/name`.
fn camera(dir: &Path, name: &str) -> PathBuf {
    let times = [0.0, 0.2, 0.9, 1.0, 2.0];
    let keys: Vec<f64> = (0..5)
        .flat_map(|k| {
            let a = 0.7 * k as f64;
            [2.0 * a.cos(), 0.1 * k as f64, 2.0 * a.sin()]
        })
        .collect();
    let mut g = Gltf::new();
    let n = g.node("Camera", &[], true);
    g.node_channel(0, n, "translation", (&times, &keys), "LINEAR");
    g.write(dir, name)
}

fn files_in(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    fn walk(d: &Path, base: &Path, out: &mut Vec<String>) {
        for e in std::fs::read_dir(d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() && !p.is_symlink() {
                walk(&p, base, out);
            } else {
                out.push(p.strip_prefix(base).unwrap().display().to_string());
            }
        }
    }
    if dir.exists() {
        walk(dir, dir, &mut out);
    }
    out.sort();
    out
}

#[test]
fn a_selector_that_matches_nothing_is_a_usage_error() {
    let dir = tempfile::tempdir().unwrap();
    let input = camera(dir.path(), "a.gltf");
    let out = dir.path().join("out.glb");
    for (flag, value, says) in [
        ("--node", "Camra", "did you mean Camera?"),
        ("--node", "camera", "did you mean Camera?"),
        ("--node", "7", "the file has 1 node; its index is 0"),
        ("--animation", "Walk", "no animation of that name"),
    ] {
        let o = reparam_cli(&[s(&input), "-o", s(&out), flag, value]);
        assert_eq!(o.status.code(), Some(2), "{flag} {value}");
        assert!(stderr(&o).contains(says), "{flag} {value}: {}", stderr(&o));
        assert!(!out.exists(), "{flag} {value}: nothing written");
    }
    // in a batch: the file where it matches nothing says so in its report;
    // a selector that matches in no file fails the run
    let mut g = Gltf::new();
    let n = g.node("Dolly", &[], true);
    g.node_channel(
        0,
        n,
        "translation",
        (&[0.0, 1.0], &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0]),
        "LINEAR",
    );
    let other = g.write(dir.path(), "b.gltf");
    let outs = dir.path().join("outs");
    let report = dir.path().join("r.json");
    let run = |node: &str| {
        reparam_cli(&[
            s(&input),
            s(&other),
            "--out-dir",
            s(&outs),
            "--node",
            node,
            "--report",
            s(&report),
        ])
    };
    let o = run("Dolly");
    assert!(o.status.success(), "{}", stderr(&o));
    let r = read_json(&report);
    assert_eq!(
        r["files"][0]["unmatched"][0],
        "--node Dolly: no node of that name; the only node is 'Camera'"
    );
    assert_eq!(r["files"][1]["unmatched"], serde_json::json!([]));
    let o = run("Crane");
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains(
            "--node Crane matched nothing in any of the 2 files; the nodes are 'Camera', 'Dolly'"
        ),
        "{}",
        stderr(&o)
    );
}

#[test]
fn folders_are_walked_and_mirrored() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path().join("assets");
    std::fs::create_dir_all(root.join("shots/close")).unwrap();
    camera(&root, "a.gltf");
    camera(&root.join("shots"), "b.gltf");
    let glb = root.join("shots/close/c.glb");
    std::fs::copy(fixture("cubic_path.glb"), &glb).unwrap();
    std::fs::write(root.join("notes.txt"), "not an asset").unwrap();
    #[cfg(unix)]
    std::os::unix::fs::symlink(&root, root.join("shots/back")).unwrap();
    let out = dir.path().join("out");
    let o = reparam_cli(&[s(&root), "--out-dir", s(&out)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let written: Vec<String> = files_in(&out)
        .into_iter()
        .filter(|f| f.ends_with(".gltf") || f.ends_with(".glb"))
        .collect();
    assert_eq!(written, ["a.gltf", "shots/b.gltf", "shots/close/c.glb"]);
    let said = stdout(&o);
    assert!(
        said.contains(
            "passed over 1 file that is not .gltf or .glb and that no asset there uses: notes.txt"
        ),
        "{said}"
    );
    #[cfg(unix)]
    assert!(
        said.contains("a link back to a folder already walked"),
        "{said}"
    );
}

#[test]
fn outputs_that_collide_or_cannot_be_written_are_refused_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    for d in ["x", "y"] {
        std::fs::create_dir(dir.path().join(d)).unwrap();
        camera(&dir.path().join(d), "scene.gltf");
    }
    let (x, y) = (
        dir.path().join("x/scene.gltf"),
        dir.path().join("y/scene.gltf"),
    );
    let out = dir.path().join("out");
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec![
                s(&x).into(),
                s(&y).into(),
                "--out-dir".into(),
                s(&out).into(),
            ],
            "would both write",
        ),
        (
            vec![s(&x).into(), "-o".into(), "x.txt".into()],
            "must end in .gltf or .glb",
        ),
        (
            vec![s(&x).into(), "-o".into(), s(&x).into(), "--dry-run".into()],
            "needs --in-place",
        ),
        (
            vec![
                s(&x).into(),
                "-o".into(),
                "/proc/x.glb".into(),
                "--dry-run".into(),
            ],
            "cannot write in /proc",
        ),
        (
            vec![
                s(&x).into(),
                "-o".into(),
                s(&out.join("a.glb")).into(),
                "--report".into(),
                "/proc/r.json".into(),
            ],
            "--report",
        ),
        // a .bin beside the output would replace an input
        (
            vec![
                s(&x).into(),
                "-o".into(),
                s(&dir.path().join("x/scene.gltf.d/../scene.gltf")).into(),
            ],
            "needs --in-place",
        ),
    ];
    for (args, says) in cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = reparam_cli(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(says), "{args:?}: {}", stderr(&o));
        assert!(
            files_in(&out).is_empty(),
            "{args:?} wrote {:?}",
            files_in(&out)
        );
    }
    // an input's .bin as an output's side file
    std::fs::write(dir.path().join("x/shot.bin"), [0u8; 4]).unwrap();
    let mut g = Gltf::new();
    g.node("n", &[], true);
    let mut doc = read_json(&g.write(&dir.path().join("x"), "ref.gltf"));
    doc["buffers"] = serde_json::json!([{"byteLength": 4, "uri": "shot.bin"}]);
    let refs = dir.path().join("x/ref.gltf");
    std::fs::write(&refs, serde_json::to_vec(&doc).unwrap()).unwrap();
    // (a resource, known only once the input is read: the output's .bin
    // takes a free name instead)
    let shot = dir.path().join("x/shot.gltf");
    let o = reparam_cli(&[s(&refs), "-o", s(&shot), "--external"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        std::fs::read(dir.path().join("x/shot.bin")).unwrap(),
        [0u8; 4]
    );
    assert_eq!(read_json(&shot)["buffers"][0]["uri"], "shot.1.bin");
    // a report into a folder that does not exist yet is made first
    let report = dir.path().join("reports/deep/r.json");
    let o = reparam_cli(&[s(&x), "-o", s(&out.join("a.glb")), "--report", s(&report)]);
    assert!(o.status.success() && report.exists(), "{}", stderr(&o));
}

#[test]
fn options_that_cannot_matter_are_refused_or_noted() {
    let dir = tempfile::tempdir().unwrap();
    let input = camera(dir.path(), "a.gltf");
    let out = dir.path().join("o.glb");
    let o = reparam_cli(&[s(&input), "-o", s(&out), "--tension", "0.9"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("--tension 0.9 has no effect on --spline auto"),
        "{}",
        stderr(&o)
    );
    let o = reparam_cli(&[
        s(&input),
        "-o",
        s(&out),
        "--spline",
        "cardinal",
        "--tension",
        "2",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).starts_with("error: --tension 2: must be"),
        "{}",
        stderr(&o)
    );
    let o = reparam_cli(&[s(&input), "-o", s(&out), "--spline", "centripetl"]);
    assert!(
        stderr(&o).contains("did you mean centripetal?"),
        "{}",
        stderr(&o)
    );
    let o = reparam_cli(&[s(&input), "-o", s(&out), "--ease", "ease-in-out-sin"]);
    assert!(
        stderr(&o).contains("did you mean ease-in-out-sine?"),
        "{}",
        stderr(&o)
    );
    let o = reparam_cli(&[s(&input), "-o", s(&out), "--ease", "ease-in-back"]);
    assert!(
        stderr(&o).contains("--allow-backtrack accepts it"),
        "{}",
        stderr(&o)
    );
    let o = reparam_cli(&[s(&input), "-o", s(&out), "--arc-length", "trapezoid"]);
    assert!(o.status.success());
    assert!(
        stdout(&o).contains("note: --arc-length and --inverse do not change"),
        "{}",
        stdout(&o)
    );
    assert!(!out.exists() || Asset::load(&out).is_ok());
}

#[test]
fn the_input_container_is_kept_unless_asked() {
    let dir = tempfile::tempdir().unwrap();
    let input = camera(dir.path(), "self.gltf");
    let out = dir.path().join("out/self.gltf");
    let o = reparam_cli(&[s(&input), "-o", s(&out)]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        files_in(&dir.path().join("out")),
        ["self.gltf"],
        "stays self-contained"
    );
    let o = reparam_cli(&[s(&input), "--in-place"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        files_in(dir.path())
            .iter()
            .filter(|f| f.ends_with(".bin"))
            .count(),
        0
    );
    let ext = dir.path().join("ext/e.gltf");
    let o = reparam_cli(&[s(&input), "-o", s(&ext), "--external"]);
    assert!(o.status.success());
    assert_eq!(files_in(&dir.path().join("ext")), ["e.bin", "e.gltf"]);
    let emb = dir.path().join("emb/c.gltf");
    let o = reparam_cli(&[s(&fixture("cubic_path.glb")), "-o", s(&emb), "--embed"]);
    assert!(o.status.success());
    assert_eq!(files_in(&dir.path().join("emb")), ["c.gltf"]);
    assert_valid(&[out, ext, emb]);
}

#[test]
fn the_summary_heads_with_the_measure_asked_for() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("c.glb");
    let o = reparam_cli(&[s(&fixture("camera_path.gltf")), "-o", s(&out)]);
    let said = stdout(&o);
    assert!(
        said.contains("speed_dev while moving 1.13e-6 (input 8.55e-1), holds kept (up to 0.100 s)"),
        "{said}"
    );
    assert!(
        !said.contains("1.00e0"),
        "the whole-clip figure is not the headline: {said}"
    );
    // under an ease, ease_err, on the moving clock around the hold
    let report = dir.path().join("r.json");
    let o = reparam_cli(&[
        s(&fixture("camera_path.gltf")),
        "-o",
        s(&out),
        "--ease",
        "ease-in-out",
        "--report",
        s(&report),
    ]);
    assert!(stdout(&o).contains("; ease_err "), "{}", stdout(&o));
    let e = &read_json(&report)["files"][0]["channels"][0];
    assert!(e["hold_time"].as_f64().unwrap() > 0.09, "{e}");
    assert!(e["ease_err"].as_f64().unwrap() < 1e-3, "{e}");
    // a shape that collapses (B-spline through 3 keys of an L) is
    // reported without -v
    let mut g = Gltf::new();
    let n = g.node("L", &[], true);
    let keys = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 2.0, 1.0, 0.0];
    g.node_channel(
        0,
        n,
        "translation",
        (&[0.0, 0.3, 1.0, 3.0], &keys),
        "LINEAR",
    );
    let l = g.write(dir.path(), "l.gltf");
    let o = reparam_cli(&[s(&l), "-o", s(&out), "--spline", "bspline"]);
    assert!(
        stdout(&o).contains("1 of 1 translation channels re-timed"),
        "{}",
        stdout(&o)
    );
    assert!(
        stdout(&o)
            .contains("warning: animations[0].channels[0] (node 'L'): the new path strays up to"),
        "{}",
        stdout(&o)
    );
}

#[test]
fn standard_input_and_output_carry_an_asset_through_a_pipeline() {
    let bytes = std::fs::read(fixture("cubic_path.glb")).unwrap();
    let o = run_piped(&["reparam", "-", "-o", "-"], &bytes);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(&o.stdout[..4], b"glTF", "a GLB on standard output");
    assert!(
        stderr(&o).contains("1 of 1 translation channels re-timed"),
        "{}",
        stderr(&o)
    );
    let a = Asset::from_slice(&o.stdout, None, "stdout").expect("loads");
    let t = &a.channels().unwrap()[0].track;
    let dev = gltf_pace::metrics::speed_stats(t).unwrap().moving_speed_dev;
    assert!(dev < 1e-4, "{dev}");
}

#[test]
fn fail_on_miss_gates_a_run_whose_channels_miss_a_target() {
    let dir = tempfile::tempdir().unwrap();
    // a slow semicircle 500 units from the origin over 100 s: CUBICSPLINE
    // output misses 3e-4 by the f32 floor of its coordinates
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
    let input = g.write(dir.path(), "turn.gltf");
    let out = dir.path().join("o.glb");
    let o = reparam_cli(&[
        s(&input),
        "-o",
        s(&out),
        "--emit",
        "cubic",
        "--fail-on-miss",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("1 re-timed channel misses a target (--fail-on-miss"),
        "{}",
        stderr(&o)
    );
    // a path that meets every target passes the gate
    let mut g = Gltf::new();
    let n = g.node("Near", &[], true);
    let near: Vec<f64> = keys
        .chunks(3)
        .flat_map(|p| [p[0] - 500.0, p[1], p[2]])
        .collect();
    g.node_channel(0, n, "translation", (&times, &near), "LINEAR");
    let input = g.write(dir.path(), "near.gltf");
    let o = reparam_cli(&[s(&input), "-o", s(&out), "--fail-on-miss"]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn errors_say_what_is_wrong_once() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o.glb");
    let o = reparam_cli(&["missing.gltf", "-o", s(&out)]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert_eq!(e.matches("No such file or directory").count(), 1, "{e}");
    assert!(e.contains("missing.gltf"), "{e}");
    let empty = dir.path().join("empty.gltf");
    std::fs::write(&empty, b"").unwrap();
    let o = reparam_cli(&[s(&empty), "-o", s(&out)]);
    assert!(stderr(&o).contains("the file is empty"), "{}", stderr(&o));
    let bom = dir.path().join("bom.gltf");
    std::fs::write(&bom, b"\xEF\xBB\xBF{\"asset\":{\"version\":\"2.0\"}}").unwrap();
    let o = reparam_cli(&[s(&bom), "-o", s(&out)]);
    assert!(stderr(&o).contains("byte order mark"), "{}", stderr(&o));
    let help = bin().args(["reparam", "--help"]).output().unwrap();
    let help = stdout(&help);
    assert!(
        help.contains("[default: 30, raised") && help.contains("Examples:"),
        "{help}"
    );
    let version = bin().arg("--version").output().unwrap();
    assert!(stdout(&version).starts_with("gltf-pace "));
}

#[test]
fn a_reader_that_goes_away_ends_the_printing_not_the_run() {
    // `gltf-pace reparam ... -v | head -1`: standard output closes while
    // the summary is printed; the outputs are still written, and the run
    // ends without a panic
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let mut child = common::bin()
        .args(["reparam", "-v", "--out-dir", s(&out)])
        .arg(common::fixture("camera_path.gltf"))
        .arg(common::fixture("dolly.gltf"))
        .arg(common::fixture("cubic_path.glb"))
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("run gltf-pace");
    drop(child.stdout.take());
    let o = child.wait_with_output().expect("wait");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(o.status.code(), Some(0), "{err}");
    for f in ["camera_path.gltf", "dolly.gltf", "cubic_path.glb"] {
        assert!(out.join(f).exists(), "{f}");
    }
}
