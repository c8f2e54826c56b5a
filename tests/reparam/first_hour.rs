//! What a new user meets in a first hour, run as they run it: a file that
//! is not glTF, a missing one, a broken channel with and without
//! `--strict`, `inspect` and `plot` on any input, the summary's lines,
//! usage errors that name the flag and the closest value, and the
//! README's quick start as the tool prints it. Messages name a file once
//! and print floats short.

use crate::common;

use common::{bin, fixture, read_json, reparam_cli, run_piped, s, stderr, stdout, Gltf};
use std::path::{Path, PathBuf};

/// Runs `gltf-pace ARGS` in `dir`.
fn run_in(dir: &Path, args: &[&str]) -> std::process::Output {
    bin().current_dir(dir).args(args).output().unwrap()
}

/// Fails when `text` prints a float in full (seven or more decimals).
fn assert_short_floats(text: &str) {
    let long = text
        .split(|c: char| !(c.is_ascii_digit() || c == '.'))
        .find(|w| {
            w.split_once('.')
                .is_some_and(|(i, f)| !i.is_empty() && f.len() >= 7)
        });
    assert!(long.is_none(), "a float printed in full ({long:?}): {text}");
}

/// A camera that moves on a circle, keyed at `times`.
fn circle(times: &[f64], r: f64) -> Vec<f64> {
    (0..times.len())
        .flat_map(|k| {
            let a = 0.6 * k as f64;
            [r * a.cos(), 0.1 * k as f64, r * a.sin()]
        })
        .collect()
}

/// `bad_times.gltf`: node 'Cam' keyed at 10 times of which the fifth
/// goes back (0.1 after 0.3); with `good`, a second node 'Box' keyed
/// well, as channel 0.
fn bad_times(dir: &Path, good: bool) -> PathBuf {
    let times = [0.0, 0.1, 0.2, 0.3, 0.1, 0.5, 0.6, 0.7, 0.8, 0.9];
    let mut g = Gltf::new();
    if good {
        let n = g.node("Box", &[], true);
        let t = [0.0, 0.2, 0.9, 1.0, 2.0];
        g.node_channel(0, n, "translation", (&t, &circle(&t, 2.0)), "LINEAR");
    }
    let n = g.node("Cam", &[], true);
    g.node_channel(
        0,
        n,
        "translation",
        (&times, &circle(&times, 3.0)),
        "LINEAR",
    );
    g.write(dir, "bad_times.gltf")
}

#[test]
fn a_file_that_is_not_gltf_says_what_it_holds() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o.glb");
    let bytes: Vec<u8> = (0u32..200).map(|i| (i * 97 % 251) as u8 ^ 0x80).collect();
    std::fs::write(dir.path().join("rand.glb"), &bytes).unwrap();
    std::fs::write(dir.path().join("notes.gltf"), "hello world\n").unwrap();
    for (name, what) in [
        (
            "rand.glb",
            "error: rand.glb: not a glTF or GLB file: no GLB magic (\"glTF\") and no JSON text: it starts with bytes 80 e1",
        ),
        (
            "notes.gltf",
            "error: notes.gltf: not a glTF or GLB file: text that is not a JSON object: it starts with \"hello world\"",
        ),
    ] {
        for args in [vec!["reparam", name, "-o", s(&out)], vec!["inspect", name]] {
            let o = run_in(dir.path(), &args);
            assert_eq!(o.status.code(), Some(1), "{args:?}");
            let e = stderr(&o);
            assert!(e.starts_with(what), "{args:?}: {e}");
            assert!(!e.contains("JSON:"), "not reported as bad JSON: {e}");
        }
    }
    assert!(!out.exists());
}

#[test]
fn a_missing_file_is_named_once() {
    let dir = tempfile::tempdir().unwrap();
    for args in [
        vec!["reparam", "missing.gltf", "-o", "o.glb"],
        vec!["inspect", "missing.gltf"],
        vec!["convert", "missing.gltf", "-o", "o.glb"],
        vec!["plot", "missing.gltf", "-o", "p.html"],
    ] {
        let o = run_in(dir.path(), &args);
        assert_eq!(o.status.code(), Some(1), "{args:?}");
        let e = stderr(&o);
        assert!(
            e.starts_with("error: missing.gltf: No such file or directory"),
            "{args:?}: {e}"
        );
        assert_eq!(e.matches("missing.gltf").count(), 1, "{e}");
    }
}

#[test]
fn strict_fails_a_broken_channel_naming_it_once_and_writing_nothing() {
    let dir = tempfile::tempdir().unwrap();
    bad_times(dir.path(), false);
    let o = run_in(
        dir.path(),
        &["reparam", "bad_times.gltf", "-o", "o.glb", "--strict"],
    );
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert_eq!(
        e.trim_end(),
        "error: bad_times.gltf: animations[0].samplers[0].input: accessor 0: time 0.1 at key 4 does not follow 0.3 (times must increase)"
    );
    assert!(!dir.path().join("o.glb").exists());
    // without --strict: written, the fault said once, no placeholder keys
    for verbose in [false, true] {
        let mut args = vec!["reparam", "bad_times.gltf", "-o", "o.glb"];
        if verbose {
            args.push("-v");
        }
        let o = run_in(dir.path(), &args);
        assert!(o.status.success(), "{}", stderr(&o));
        let said = stdout(&o);
        assert_eq!(said.matches("does not follow").count(), 1, "{said}");
        assert_eq!(said.matches("bad_times.gltf").count(), 1, "{said}");
        assert!(!said.contains("keys 0 -> 0"), "{said}");
        assert!(
            said.contains("  warning: animations[0].channels[0]: animations[0].samplers[0].input: accessor 0: time 0.1 at key 4 does not follow 0.3 (times must increase); left as it is"),
            "{said}"
        );
        if verbose {
            assert!(
                said.contains("animations[0].channels[0] (node 'Cam'): left (fault): the warning below says why"),
                "{said}"
            );
        }
        assert_short_floats(&said);
    }
}

#[test]
fn inspect_lists_a_broken_channel_with_its_fault_and_exits_0() {
    let dir = tempfile::tempdir().unwrap();
    let file = bad_times(dir.path(), true);
    // a third channel whose sampler does not exist
    let mut doc = read_json(&file);
    doc["animations"][0]["channels"]
        .as_array_mut()
        .unwrap()
        .push(serde_json::json!({"sampler": 7, "target": {"node": 0, "path": "scale"}}));
    std::fs::write(&file, serde_json::to_vec(&doc).unwrap()).unwrap();
    let o = run_in(dir.path(), &["inspect", "bad_times.gltf"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let table = stdout(&o);
    let rows: Vec<&str> = table.lines().filter(|l| l.starts_with("    ")).collect();
    assert_eq!(rows.len(), 3, "{table}");
    assert!(
        rows[0].contains("0 Box") && rows[0].contains("LINEAR"),
        "{table}"
    );
    assert!(
        rows[1].contains("1 Cam")
            && rows[1].ends_with("fault: animations[0].samplers[1].input: accessor 2: time 0.1 at key 4 does not follow 0.3 (times must increase)"),
        "{table}"
    );
    assert!(
        rows[2].ends_with(
            "fault: animations[0].channels[2].sampler: sampler 7 does not exist (2 samplers)"
        ),
        "{table}"
    );
    assert_eq!(table.matches("bad_times.gltf").count(), 1, "{table}");
    let o = run_in(dir.path(), &["inspect", "--json", "bad_times.gltf"]);
    assert!(o.status.success());
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let ch = &v["animations"][0]["channels"];
    assert!(ch[0]["fault"].is_null() && ch[0]["speed"]["length"].as_f64().unwrap() > 0.0);
    assert_eq!(ch[1]["node_name"], "Cam");
    assert!(ch[1]["keys"].is_null());
    assert!(ch[1]["fault"]
        .as_str()
        .unwrap()
        .contains("does not follow 0.3"));
    assert_eq!(ch[2]["path"], "scale");
}

#[test]
fn inspect_and_plot_read_standard_input() {
    let dir = tempfile::tempdir().unwrap();
    let bytes = std::fs::read(fixture("cubic_path.glb")).unwrap();
    let page = dir.path().join("p.html");
    for args in [vec!["inspect", "-"], vec!["plot", "-", "-o", s(&page)]] {
        let o = run_piped(&args, &bytes);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        if args[0] == "inspect" {
            assert!(stdout(&o).contains("CUBICSPLINE"), "{}", stdout(&o));
        }
    }
    assert!(std::fs::read_to_string(&page).unwrap().contains("Mover"));
    let o = bin()
        .args(["plot", "-", "-", "-o", s(&page)])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("standard input (-) can be read once"));
}

#[test]
fn inspect_leads_with_the_moving_figure_and_shows_holds_as_holds() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("c.glb");
    let o = reparam_cli(&[s(&fixture("camera_path.gltf")), "-o", s(&out)]);
    assert!(o.status.success());
    let o = bin().args(["inspect", s(&out)]).output().unwrap();
    let table = stdout(&o);
    let header = table.lines().find(|l| l.contains("speed_dev")).unwrap();
    let row = table.lines().find(|l| l.contains("translation")).unwrap();
    let col = |name: &str| -> String {
        // the value right-aligned under the column's name
        let end = header.find(name).unwrap() + name.len();
        row[..end].split_whitespace().last().unwrap().to_string()
    };
    assert_eq!(col("speed_dev"), "1.13e-6", "{table}");
    assert_eq!(col("holds [s]"), "0.100", "{table}");
    assert!(!table.contains("1.00e0"), "no whole-clip figure: {table}");
    assert!(
        table.contains("speed_dev: the largest |v / v moving - 1| while moving (holds left out)"),
        "{table}"
    );
}

#[test]
fn usage_errors_name_the_flag_typed_and_the_closest_value() {
    let input = fixture("camera_path.gltf");
    let cases: &[(&[&str], &str)] = &[
        (
            &["--spline", "cubic"],
            "error: --spline cubic: unknown value (expected auto, linear, hermite,",
        ),
        (
            &["--spline", "centripetl"],
            "error: --spline centripetl: unknown value; did you mean centripetal?",
        ),
        (
            &["--emit", "cubc"],
            "error: --emit cubc: unknown value; did you mean cubic? (expected linear or cubic)",
        ),
        (
            &["--holds", "drp"],
            "error: --holds drp: unknown value; did you mean drop?",
        ),
        (
            &["--siblings", "wrap"],
            "error: --siblings wrap: unknown value; did you mean warp?",
        ),
        (
            &["--arc-length", "gaus"],
            "error: --arc-length gaus: unknown value; did you mean gauss?",
        ),
        (
            &["--inverse", "netwon"],
            "error: --inverse netwon: unknown value; did you mean newton?",
        ),
        (
            &["--ease", "eas-in"],
            "error: --ease eas-in: unknown ease; did you mean ease-in?",
        ),
        (
            &["--fps", "20000"],
            "error: --fps 20000: must be a number in (0, 10000]; 10000 is the most",
        ),
        (
            &["--fps", "-1"],
            "error: --fps -1: must be a number in (0, 10000]",
        ),
        (
            &["--samples", "1"],
            "error: --samples 1: must be at least 2",
        ),
        (
            &["--max-keys", "1"],
            "error: --max-keys 1: must be at least 2",
        ),
        (
            &["--tolerance", "-1"],
            "error: --tolerance -1: must be a distance D > 0",
        ),
        (
            &["--spline", "cardinal", "--tension", "2"],
            "error: --tension 2: must be a number in [-1, 1]",
        ),
        (
            &["--animation", "dolly"],
            ": --animation dolly: no animation of that name; did you mean Dolly?",
        ),
        (
            &["--animation", "Nope"],
            ": --animation Nope: no animation of that name; the only animation is 'Dolly'",
        ),
        (
            &["--animation", "3"],
            ": --animation 3: the file has 1 animation; its index is 0",
        ),
        (
            &["--node", "Camra"],
            ": --node Camra: no node of that name; did you mean Camera?",
        ),
        (
            &["--node", "9"],
            ": --node 9: the file has 2 nodes, indices 0 to 1",
        ),
    ];
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o.glb");
    for (flags, want) in cases {
        let mut args = vec![s(&input), "-o", s(&out)];
        args.extend_from_slice(flags);
        let o = reparam_cli(&args);
        assert_eq!(o.status.code(), Some(2), "{flags:?}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(e.contains(want), "{flags:?}: {e}");
        assert_eq!(
            e.lines().filter(|l| l.starts_with("error:")).count(),
            1,
            "{e}"
        );
    }
    let o = reparam_cli(&[s(&input), "-o", "o.txt"]);
    assert!(
        stderr(&o).starts_with(
            "error: -o o.txt: an output must end in .gltf or .glb; did you mean o.glb?"
        ),
        "{}",
        stderr(&o)
    );
    // --spline cubic: the output interpolation is another flag
    let o = reparam_cli(&[s(&input), "-o", s(&out), "--spline", "cubic"]);
    assert!(
        stderr(&o).contains("; CUBICSPLINE output is --emit cubic"),
        "{}",
        stderr(&o)
    );
    for (args, want) in [
        (
            vec!["convert", s(&input), "-o", "x.obj"],
            "error: -o x.obj: an output must end in .gltf or .glb; did you mean x.glb?",
        ),
        (
            vec!["plot", s(&input), "-o", "p.txt"],
            "error: -o p.txt: the page must end in .html; did you mean p.html?",
        ),
        (
            vec!["plot", s(&input), "-o", "p.html", "--ease", "eas-in"],
            "error: --ease eas-in: unknown ease; did you mean ease-in?",
        ),
    ] {
        let o = bin().args(&args).output().unwrap();
        assert_eq!(o.status.code(), Some(2));
        assert!(stderr(&o).starts_with(want), "{}", stderr(&o));
    }
}

#[test]
fn help_states_each_default_once() {
    for cmd in ["reparam", "inspect", "convert", "plot", "eases"] {
        let o = bin().args([cmd, "--help"]).output().unwrap();
        let help = stdout(&o);
        for line in help.lines() {
            assert!(line.matches("[default:").count() <= 1, "{cmd}: {line}");
        }
    }
    let o = bin().args(["plot", "--help"]).output().unwrap();
    assert_eq!(stdout(&o).matches("[default: constant]").count(), 1);
}

#[test]
fn a_folder_run_names_only_the_files_no_asset_uses() {
    let dir = tempfile::tempdir().unwrap();
    let assets = dir.path().join("assets");
    std::fs::create_dir_all(assets.join("sub")).unwrap();
    for f in ["camera_path.gltf", "camera_path.bin"] {
        std::fs::copy(fixture(f), assets.join(f)).unwrap();
    }
    std::fs::write(assets.join("notes.txt"), "x").unwrap();
    std::fs::write(assets.join("sub/readme.md"), "x").unwrap();
    let o = run_in(dir.path(), &["reparam", "assets", "--out-dir", "out"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let said = stdout(&o);
    let note: Vec<&str> = said.lines().filter(|l| l.starts_with("note:")).collect();
    assert_eq!(
        note,
        ["note: assets: passed over 2 files that are not .gltf or .glb and that no asset there uses: notes.txt, sub/readme.md"],
        "{said}"
    );
    std::fs::remove_file(assets.join("notes.txt")).unwrap();
    std::fs::remove_file(assets.join("sub/readme.md")).unwrap();
    let o = run_in(dir.path(), &["reparam", "assets", "--dry-run"]);
    assert!(
        !stdout(&o).contains("note:"),
        "the .bin is used: {}",
        stdout(&o)
    );
}

#[test]
fn verbose_lines_print_only_the_figures_that_exist() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o.glb");
    let o = reparam_cli(&[s(&fixture("embedded.gltf")), "-o", s(&out), "-v"]);
    assert!(o.status.success());
    let said = stdout(&o);
    let line = said.lines().find(|l| l.contains("channels[1]")).unwrap();
    assert_eq!(
        line,
        "  animations[0].channels[1] (node 'Spinner'): left (step): 5 keys (80 bytes); STEP channel left alone (--spline linear re-times it, moving in straight lines between its keys instead of jumping)"
    );
    let o = reparam_cli(&[s(&fixture("camera_path.gltf")), "-o", s(&out), "-v"]);
    for said in [stdout(&o), said] {
        assert!(!said.contains(" -,") && !said.contains("- -> -"), "{said}");
        assert!(!said.contains("(holds - s)"), "{said}");
    }
}

/// Two nodes keyed at the same times along the same straight run, one
/// already at constant speed: each channel whose output would play no
/// closer is left (`no_improvement`).
#[test]
fn channels_left_as_no_better_are_said_in_one_line_per_file() {
    let dir = tempfile::tempdir().unwrap();
    let mut g = Gltf::new();
    for name in ["Left1", "Left2"] {
        let n = g.node(name, &[], true);
        let keys = [0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 2.0, 2.0, 0.0];
        g.node_channel(0, n, "translation", (&[0.0, 1.0, 2.0], &keys), "LINEAR");
    }
    let input = g.write(dir.path(), "even.gltf");
    let out = dir.path().join("o.glb");
    let o = reparam_cli(&[s(&input), "-o", s(&out)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let said = stdout(&o);
    let lines: Vec<&str> = said
        .lines()
        .filter(|l| l.contains("no_improvement"))
        .collect();
    assert_eq!(lines.len(), 2, "the headline and one warning: {said}");
    assert!(
        lines[1].starts_with("  warning: 2 channels left as no_improvement; the first, animations[0].channels[0] (node 'Left1'): the new keys would play "),
        "{said}"
    );
    assert!(lines[1].contains("its input plays 0.00e0"), "{said}");
    let o = reparam_cli(&[s(&input), "-o", s(&out), "-v"]);
    assert!(
        stdout(&o)
            .contains("  warning: 2 channels left as no_improvement (their lines above say why)"),
        "{}",
        stdout(&o)
    );
}

#[test]
fn a_missed_target_is_named_with_its_figure_in_the_summary() {
    let dir = tempfile::tempdir().unwrap();
    let input = common::coarse_semicircle(dir.path());
    let (out, report) = (dir.path().join("o.glb"), dir.path().join("r.json"));
    let o = reparam_cli(&[
        s(&input),
        "-o",
        s(&out),
        "--emit",
        "cubic",
        "--report",
        s(&report),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let said = stdout(&o);
    let note = said.lines().find(|l| l.contains("miss")).unwrap();
    let missed = read_json(&report)["files"][0]["channels"][0]["missed"][0]
        .as_str()
        .unwrap()
        .to_string();
    assert_eq!(
        note,
        format!("  note: 1 of 1 re-timed channels misses a target (-v or --report says why); worst: animations[0].channels[0] (node 'Far'): {missed}")
    );
    assert!(missed.starts_with("plays "), "{missed}");
}

#[test]
fn the_tolerance_summary_gives_one_channels_figures_against_its_own_bound() {
    let dir = tempfile::tempdir().unwrap();
    let times = [0.0, 0.15, 0.5, 0.6, 1.1, 1.4, 1.45, 2.0];
    let mut g = Gltf::new();
    for (name, r) in [("Big", 8.0), ("Small", 0.5)] {
        let n = g.node(name, &[], true);
        g.node_channel(0, n, "translation", (&times, &circle(&times, r)), "LINEAR");
    }
    let input = g.write(dir.path(), "two.gltf");
    let (out, report) = (dir.path().join("o.glb"), dir.path().join("r.json"));
    let o = reparam_cli(&[
        s(&input),
        "-o",
        s(&out),
        "--tolerance",
        "0.1%",
        "--report",
        s(&report),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let said = stdout(&o);
    let channels = read_json(&report)["files"][0]["channels"].clone();
    let ratio =
        |c: &serde_json::Value| c["path_err"].as_f64().unwrap() / c["tolerance"].as_f64().unwrap();
    let worst = (0..2)
        .max_by(|&a, &b| ratio(&channels[a]).total_cmp(&ratio(&channels[b])))
        .unwrap();
    let c = &channels[worst];
    let want = format!(
        ", path_err {:.2e} ({}% of its bound {:.2e}, animations[0].channels[{worst}])",
        c["path_err"].as_f64().unwrap(),
        {
            let p = 100.0 * ratio(c);
            let digits = (2 - p.log10().floor() as i32).max(0) as usize;
            let t = format!("{p:.digits$}");
            if t.contains('.') {
                t.trim_end_matches('0').trim_end_matches('.').to_string()
            } else {
                t
            }
        },
        c["tolerance"].as_f64().unwrap()
    );
    assert!(said.contains(&want), "{want} in {said}");
    assert!(ratio(c) <= 1.0, "no channel breaks its own bound");
}

#[test]
fn plot_warns_when_two_files_do_not_correspond() {
    let dir = tempfile::tempdir().unwrap();
    let page = dir.path().join("p.html");
    let retimed = dir.path().join("c.glb");
    assert!(
        reparam_cli(&[s(&fixture("camera_path.gltf")), "-o", s(&retimed)])
            .status
            .success()
    );
    let o = bin()
        .args([
            "plot",
            s(&fixture("camera_path.gltf")),
            s(&retimed),
            "-o",
            s(&page),
        ])
        .output()
        .unwrap();
    assert!(o.status.success());
    assert!(!stderr(&o).contains("warning"), "{}", stderr(&o));
    let o = bin()
        .args([
            "plot",
            s(&fixture("camera_path.gltf")),
            s(&fixture("cubic_path.glb")),
            "-o",
            s(&page),
        ])
        .output()
        .unwrap();
    assert!(o.status.success());
    let e = stderr(&o);
    assert!(
        e.starts_with("warning: the two files do not correspond (channels are paired by animation and channel index): animations[0] has 2 channels in the first, 1 in the second; and 1 more (on the page)"),
        "{e}"
    );
    let html = std::fs::read_to_string(&page).unwrap();
    assert!(
        html.contains("animations[0].channels[0] moves the translation of node 'Camera' in the first, the translation of node 'Mover' in the second"),
        "the page lists each difference"
    );
}

/// The `<svg class="chart NAME"` chart of `html`'s first channel.
fn chart<'a>(html: &'a str, name: &str) -> &'a str {
    let start = html.find(&format!("<svg class=\"chart {name}\"")).unwrap();
    let end = start + html[start..].find("</svg>").unwrap();
    &html[start..end]
}

#[test]
fn the_plots_page_labels_its_worst_row_marks_keyed_corners_and_shows_the_ease() {
    let dir = tempfile::tempdir().unwrap();
    // an L keyed at its corner, at uneven speeds so it is re-timed
    let mut g = Gltf::new();
    let n = g.node("Corner", &[], true);
    let keys = [0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 2.0, 2.0, 0.0];
    g.node_channel(0, n, "translation", (&[0.0, 0.5, 2.0], &keys), "LINEAR");
    let input = g.write(dir.path(), "corner.gltf");
    let (out, page) = (dir.path().join("o.glb"), dir.path().join("p.html"));
    let o = reparam_cli(&[s(&input), "-o", s(&out), "--html", s(&page)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let html = std::fs::read_to_string(&page).unwrap();
    let worst = &html[html.find("<table class=\"worst\">").unwrap()..];
    let worst = &worst[..worst.find("</table>").unwrap()];
    assert!(
        !worst.contains("<td></td>") && !worst.contains("<th></th>"),
        "{worst}"
    );
    assert!(
        worst.contains("<th>worst over the 1 channel measured</th>"),
        "{worst}"
    );
    // the corner is keyed at (2, 0, 0): a turn marker there
    let path = chart(&html, "path");
    assert_eq!(path.matches("class=\"turn\"").count(), 1, "{path}");
    // the ease is drawn over the output line
    let distance = chart(&html, "distance");
    let (ease, after) = (
        distance.find("class=\"ease\"").unwrap(),
        distance.find("class=\"after\"").unwrap(),
    );
    assert!(ease > after, "the dotted ease is drawn last");
    // plot of one file marks its keyed corner too
    let o = bin()
        .args(["plot", s(&input), "-o", s(&page)])
        .output()
        .unwrap();
    assert!(o.status.success());
    let html = std::fs::read_to_string(&page).unwrap();
    assert_eq!(chart(&html, "path").matches("class=\"turn\"").count(), 1);
}

/// E(t) of `name` at `n + 1` even times.
fn curve(name: &str, n: usize) -> Vec<f64> {
    let ease = gltf_pace::ease::EaseSpec::parse(name)
        .unwrap()
        .build(None, true)
        .unwrap();
    (0..=n)
        .map(|i| ease.distance(i as f64 / n as f64))
        .collect()
}

/// The percentage that follows `word` in `text` (`"10% of"` after
/// `"backs up "`).
fn percent_after(text: &str, word: &str) -> Option<f64> {
    let rest = &text[text.find(word)? + word.len()..];
    let digits: String = rest
        .chars()
        .skip_while(|c| !c.is_ascii_digit())
        .take_while(|c| c.is_ascii_digit() || *c == '.')
        .collect();
    digits.parse().ok()
}

#[test]
fn every_ease_description_says_what_its_formula_does() {
    let o = bin().arg("eases").output().unwrap();
    let listing = stdout(&o);
    const N: usize = 100_000;
    let mut checked = 0;
    for line in listing.lines() {
        let (name, what) = line.split_once(' ').unwrap();
        let what = what.trim();
        if name.contains([':', '(', '@']) || name == "smooth-keys" {
            continue; // forms with parameters
        }
        let e = curve(name, N);
        let h = 1.0 / N as f64;
        // speeds over the mean: at the start, at the end, at the middle
        let (v0, v1) = ((e[1] - e[0]) / h, (e[N] - e[N - 1]) / h);
        let vmid = (e[N / 2 + 1] - e[N / 2]) / h;
        let lo = e.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = e.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let says = |p: &str| what.contains(p);
        if says("slow start") {
            assert!(v0 < 1.0, "{name}: starts at {v0}");
        }
        if says("very slow start") {
            assert!(v0 < 0.05, "{name}: starts at {v0}");
        }
        if says("fast start") {
            assert!(v0 > 1.0, "{name}: starts at {v0}");
        }
        if says("slow finish") || says("slow start and finish") {
            assert!(v1 < 1.0, "{name}: ends at {v1}");
        }
        if says("fast finish") {
            assert!(v1 > 1.0, "{name}: ends at {v1}");
        }
        if says("fastest at the middle") {
            let fastest = e.windows(2).map(|w| (w[1] - w[0]) / h).fold(0.0, f64::max);
            assert!(
                (vmid - fastest).abs() < 1e-3 * fastest,
                "{name}: {vmid} of {fastest}"
            );
        }
        if says("unbounded speed at the end") {
            assert!(v1 > 50.0, "{name}: ends at {v1}");
        }
        if says("unbounded speed at the start") {
            assert!(v0 > 50.0, "{name}: starts at {v0}");
        }
        if says("unbounded speed at the middle") {
            assert!(
                vmid > 50.0 || (e[N / 2] - e[N / 2 - 1]) / h > 50.0,
                "{name}: {vmid}"
            );
        }
        // backing up before the start, past the end, by the figure given
        let back = ["backs up ", "backing up to "]
            .iter()
            .find_map(|w| percent_after(what, w));
        match back {
            Some(p) => assert!((-100.0 * lo - p).abs() < 0.5, "{name}: backs up {}", -lo),
            None => assert!(lo > -1e-9, "{name}: backs up to {lo} unsaid"),
        }
        let past = [
            "overshoots the end by ",
            "past the end by up to ",
            "past the end (by up to ",
        ]
        .iter()
        .find_map(|w| percent_after(what, w));
        match past {
            Some(p) => assert!(
                (100.0 * (hi - 1.0) - p).abs() < 0.5,
                "{name}: past by {}",
                hi - 1.0
            ),
            None => assert!(hi < 1.0 + 1e-9, "{name}: overshoots to {hi} unsaid"),
        }
        if name.contains("bounce") {
            // the largest bounce: the highest hop off the start (a peak
            // below half the path) or the deepest fall back from the end
            // (a valley above it), of the path
            let p = percent_after(what, "up to ").unwrap();
            let inner = || e.windows(3).map(|w| (w[0], w[1], w[2]));
            let hop_start = inner()
                .filter(|&(a, b, c)| a < b && b >= c && b < 0.5)
                .map(|(_, b, _)| b)
                .fold(0.0, f64::max);
            let hop_end = inner()
                .filter(|&(a, b, c)| a > b && b <= c && b > 0.5)
                .map(|(_, b, _)| 1.0 - b)
                .fold(0.0, f64::max);
            if name.contains("in-out") {
                assert!(
                    (hop_start - hop_end).abs() < 1e-3,
                    "{name}: {hop_start} and {hop_end}"
                );
            }
            let hop = hop_start.max(hop_end);
            assert!((100.0 * hop - p).abs() < 0.5, "{name}: bounces {hop}");
            if let Some(at) = percent_after(what, "reaches the end at ") {
                let reached = e.iter().position(|&x| x >= 1.0 - 1e-4).unwrap();
                assert!(
                    (100.0 * reached as f64 / N as f64 - at).abs() < 0.5,
                    "{name}"
                );
            }
        }
        checked += 1;
    }
    assert_eq!(checked, 36, "every named ease: {listing}");
    // the page that lists them says what the tool prints
    let docs = std::fs::read_to_string(common::crate_root().join("docs/eases.md")).unwrap();
    assert!(
        docs.contains(&listing),
        "docs/eases.md lists `gltf-pace eases` as it prints"
    );
}

#[test]
fn the_readme_quick_start_shows_what_the_tool_prints() {
    let readme = std::fs::read_to_string(common::crate_root().join("README.md")).unwrap();
    let start = readme.find("## Quick start").unwrap();
    let section = &readme[start..];
    let section = &section[..section[3..].find("\n## ").unwrap()];
    let command =
        "cargo run --release -- reparam fixtures/camera_path.gltf -o out/camera_path.glb -v";
    assert!(section.contains(command), "{section}");
    // the same run, in a folder with the fixture where out/ does not exist
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("fixtures")).unwrap();
    for f in ["camera_path.gltf", "camera_path.bin"] {
        std::fs::copy(fixture(f), dir.path().join("fixtures").join(f)).unwrap();
    }
    let args: Vec<&str> = command.split(' ').skip(4).collect();
    let o = run_in(dir.path(), &args);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        dir.path().join("out/camera_path.glb").is_file(),
        "-o creates out/"
    );
    assert!(section.contains("`-o` creates the folder"), "{section}");
    let printed: Vec<String> = stdout(&o).lines().map(|l| format!("    {l}")).collect();
    let shown = printed.join("\n");
    assert!(
        section.contains(&format!("\n{shown}\n")),
        "README shows:\n{shown}"
    );
    // a plain reading, and a one-line legend of every measure printed
    let after = &section[section.find(&shown).unwrap() + shown.len()..];
    let legend = after
        .lines()
        .find(|l| l.starts_with("Measures: "))
        .expect("a legend line under the output");
    for m in ["speed_dev", "keys_off", "path_dev", "ease_err"] {
        assert!(legend.contains(&format!("`{m}`")), "{m} in {legend}");
    }
    assert!(after.contains("In plain words:"), "{after}");
}
