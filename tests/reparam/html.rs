//! The plots page (`reparam --html`, `plot`) in a real browser: Debian's
//! Chromium, headless, driven by `tests/js/page.mjs`. No console error
//! and no request off the file; one section per channel of the JSON
//! report with its numbers; the plotted speed is the played speed; the
//! filter hides and shows; every chart is drawn. Skipped without
//! Chromium and playwright-core, except under CI=true.

use crate::common::{self, read_json, reparam_cli, Gltf};
use gltf_pace::{Asset, Interpolation, Track};
use serde_json::Value;
use std::path::Path;

/// True when Chromium and the page driver are installed (see
/// `common::oracle`).
fn browser() -> bool {
    let chromium =
        Path::new(&std::env::var("CHROMIUM").unwrap_or("/usr/bin/chromium".into())).is_file();
    if !chromium {
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "chromium is missing under CI"
        );
        eprintln!(
            "skipped: the browser checks (Debian package chromium; scripts/test.sh installs it)"
        );
        return false;
    }
    common::oracle("playwright-core") && common::oracle("pngjs")
}

/// Runs `page.mjs` on `page` with the filter `query`.
fn open(page: &Path, query: &str) -> Value {
    let shot = page.with_extension("png");
    let o = std::process::Command::new("node")
        .arg(common::crate_root().join("tests/js/page.mjs"))
        .arg(page)
        .arg(&shot)
        .arg(query)
        .output()
        .expect("run node");
    assert!(
        o.status.success(),
        "page.mjs: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).expect("page.mjs JSON")
}

/// An asset with three channels: an unevenly keyed camera path (re-timed),
/// a second path under an ease, and a channel that only jitters (left).
fn asset(dir: &Path) -> std::path::PathBuf {
    let times = [0.0, 0.3, 0.5, 1.4, 1.6, 2.5, 3.0];
    let path = |r: f64, lift: f64| -> Vec<f64> {
        (0..times.len())
            .flat_map(|k| {
                let a = 0.8 * k as f64;
                [r * a.cos(), lift * k as f64, r * a.sin()]
            })
            .collect()
    };
    let mut g = Gltf::new();
    let cam = g.node("Camera", &[], true);
    let crane = g.node("Crane", &[], true);
    let bone = g.node("Wobble", &[], true);
    g.node_channel(0, cam, "translation", (&times, &path(3.0, 0.2)), "LINEAR");
    g.node_channel(0, crane, "translation", (&times, &path(1.5, 0.5)), "LINEAR");
    let still: Vec<f64> = (0..times.len() * 3)
        .map(|i| 1.0 + 1e-7 * (i % 3) as f64)
        .collect();
    g.node_channel(1, bone, "translation", (&times, &still), "LINEAR");
    g.doc["animations"][1]["name"] = serde_json::json!("Idle");
    g.write(dir, "scene.gltf")
}

/// The slowest and fastest speed of the LINEAR `track` over `[a, b]`.
fn speed_range(track: &Track, a: f64, b: f64) -> (f64, f64) {
    assert_eq!(track.interpolation, Interpolation::Linear);
    let mut range = (f64::INFINITY, f64::NEG_INFINITY);
    for k in 0..track.len() - 1 {
        let (t0, t1) = (track.times[k], track.times[k + 1]);
        if t1 <= a || t0 >= b || t1 <= t0 {
            continue;
        }
        let d: f64 = (0..3)
            .map(|c| (track.key_value(k + 1)[c] - track.key_value(k)[c]).powi(2))
            .sum::<f64>()
            .sqrt();
        let v = d / (t1 - t0);
        range = (range.0.min(v), range.1.max(v));
    }
    range
}

#[test]
fn the_plots_page_shows_what_the_report_measured() {
    if !browser() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let input = asset(dir.path());
    let (out, page, report) = (
        dir.path().join("out.glb"),
        dir.path().join("plots.html"),
        dir.path().join("report.json"),
    );
    let o = reparam_cli(&[
        input.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--html",
        page.to_str().unwrap(),
        "--report",
        report.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report = read_json(&report);
    let channels = report["files"][0]["channels"].as_array().unwrap().clone();
    let seen = open(&page, "crane");
    assert_eq!(seen["consoleErrors"], serde_json::json!([]), "{seen}");
    assert_eq!(
        seen["requests"],
        serde_json::json!([]),
        "no request leaves the file"
    );
    // one section per channel of the report, with its numbers
    let sections = seen["sections"].as_array().unwrap();
    assert_eq!(sections.len(), channels.len());
    let asset = Asset::load(&out).unwrap();
    let infos = asset.channel_infos().unwrap();
    let mut speeds_checked = 0;
    for (s, c) in sections.iter().zip(&channels) {
        let place = format!("animations[{}].channels[{}]", c["animation"], c["channel"]);
        assert_eq!(s["place"], place);
        assert_eq!(s["status"], c["status"]);
        assert_eq!(s["keys_in"], c["keys_in"]);
        assert_eq!(s["keys_out"], c["keys_out"]);
        for (key, shown) in s["measures"].as_object().unwrap() {
            let want = &c[key];
            let value = shown["value"].as_str().unwrap();
            match want.as_f64() {
                Some(v) => {
                    assert_eq!(value.parse::<f64>().unwrap(), v, "{place} {key}");
                    assert_eq!(shown["text"], format!("{v:.2e}"), "{place} {key}");
                }
                None => assert_eq!(value, "null", "{place} {key}"),
            }
        }
        if c["status"] != "retimed" {
            continue;
        }
        // the plotted speed is the played speed: each point of the output's
        // series lies within the speeds the output plays in its pixel column
        let info = infos.iter().find(|i| i.place() == place).unwrap();
        let track = asset.decode_channel(info).unwrap().track;
        let input_track = Asset::load(&input)
            .unwrap()
            .decode_channel(info)
            .unwrap()
            .track;
        let chart = s["charts"]
            .as_array()
            .unwrap()
            .iter()
            .find(|ch| ch["class"] == "chart speed")
            .unwrap();
        let f = |k: &str| chart[k].as_f64().unwrap();
        let (left, top, w, h) = (f("left"), f("top"), f("w"), f("h"));
        let (x0, x1, y0, y1) = (f("x0"), f("x1"), f("y0"), f("y1"));
        let k = f("column");
        let per_px_t = (x1 - x0) / w;
        let per_px_v = (y1 - y0) / h;
        for (series, played) in [("before", &input_track), ("after", &track)] {
            for p in chart["series"][series].as_array().unwrap() {
                let (px, py) = (p[0].as_f64().unwrap(), p[1].as_f64().unwrap());
                let col = ((px - left) / k - 0.5).round();
                let (ta, tb) = (x0 + col * k * per_px_t, x0 + (col + 1.0) * k * per_px_t);
                let v = y0 + (top + h - py) * per_px_v;
                let (lo, hi) = speed_range(played, ta - 1e-9, tb + 1e-9);
                // a point is rounded to 0.1 px, and a column's edge may fall
                // a hair inside the next interval
                let slack = 0.15 * per_px_v + 1e-9;
                assert!(
                    v >= lo - slack && v <= hi + slack,
                    "{place} {series} at {ta}..{tb} s: {v} not in {lo}..{hi}"
                );
                speeds_checked += 1;
            }
        }
    }
    assert!(speeds_checked > 60, "{speeds_checked}");
    // the filter: "crane" leaves the crane's channel alone, then all again
    let all: Vec<&Value> = sections.iter().map(|s| &s["place"]).collect();
    let filter = &seen["filter"];
    assert_eq!(
        filter["before"]
            .as_array()
            .unwrap()
            .iter()
            .collect::<Vec<_>>(),
        all
    );
    assert_eq!(
        filter["during"],
        serde_json::json!(["animations[0].channels[1]"])
    );
    assert_eq!(filter["after"], filter["before"]);
    // by animation name too
    let idle = open(&page, "idle");
    assert_eq!(
        idle["filter"]["during"],
        serde_json::json!(["animations[1].channels[0]"])
    );
    // every chart of a re-timed channel is drawn; hovering reads out
    // (a channel left is collapsed, its charts not shown until opened)
    let retimed: Vec<String> = channels
        .iter()
        .filter(|c| c["status"] == "retimed")
        .map(|c| format!("animations[{}].channels[{}]", c["animation"], c["channel"]))
        .collect();
    let fills: Vec<&Value> = seen["fills"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|f| retimed.iter().any(|r| f["place"] == r.as_str()))
        .collect();
    assert_eq!(fills.len(), 4 * retimed.len(), "{fills:?}");
    for fill in fills {
        assert!(
            fill["filled"].as_f64().unwrap() > 0.01,
            "blank chart: {fill}"
        );
    }
    let hover = seen["hover"].as_str().expect("a hover readout");
    assert!(
        hover.starts_with("time ") && hover.contains("units/s"),
        "{hover}"
    );
}

#[test]
fn plot_draws_any_asset_and_a_pair() {
    if !browser() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let input = asset(dir.path());
    let out = dir.path().join("out.glb");
    let o = reparam_cli(&[
        input.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--ease",
        "ease-in-out",
    ]);
    assert!(o.status.success());
    for (args, status) in [
        (vec![input.to_str().unwrap()], "profile"),
        (
            vec![input.to_str().unwrap(), out.to_str().unwrap()],
            "compared",
        ),
    ] {
        let page = dir.path().join(format!("{status}.html"));
        let o = common::bin()
            .arg("plot")
            .args(&args)
            .args(["-o", page.to_str().unwrap(), "--ease", "ease-in-out"])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let seen = open(&page, "camera");
        assert_eq!(seen["consoleErrors"], serde_json::json!([]));
        let sections = seen["sections"].as_array().unwrap();
        assert_eq!(sections.len(), 3, "every translation channel");
        assert!(sections.iter().all(|s| s["status"] == status));
        assert_eq!(
            seen["filter"]["during"],
            serde_json::json!(["animations[0].channels[0]"])
        );
    }
    // not an .html name: a usage error
    let o = common::bin()
        .args(["plot", input.to_str().unwrap(), "-o", "p.txt"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
}
