//! Blender 3.4's own glTF importer as a player (Debian package `blender`,
//! run headless): it plays LINEAR output at the speed the tool measured,
//! and, as it ignores CUBICSPLINE tangents (automatic handles instead),
//! CUBICSPLINE output far from it. Skipped, with a message, without
//! Blender, except under CI=true.

use crate::common;

use common::{crate_root, reparam_cli, Gltf};

#[test]
fn blender_plays_linear_output_at_constant_speed() {
    let found = std::process::Command::new("blender")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !found {
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "blender is missing under CI"
        );
        eprintln!("skipped: blender not found (Debian packages blender, python3-numpy)");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    // a helix keyed unevenly: 14 keys in 4 s
    let times = [
        0.0, 0.15, 0.5, 0.6, 1.1, 1.4, 1.45, 2.0, 2.6, 2.7, 3.1, 3.5, 3.9, 4.0,
    ];
    let points: Vec<f64> = (0..times.len())
        .flat_map(|k| {
            let t = 4.0 * k as f64 / 13.0;
            [3.0 * (1.4 * t).cos(), 0.5 * t, 3.0 * (1.4 * t).sin()]
        })
        .collect();
    let mut g = Gltf::new();
    let n = g.node("Mover", &[], true);
    g.node_channel(0, n, "translation", (&times, &points), "LINEAR");
    let input = g.write(dir.path(), "helix.gltf");
    let mut outputs = Vec::new();
    for emit in ["linear", "cubic"] {
        let out = dir.path().join(format!("{emit}.glb"));
        let o = reparam_cli(&[
            input.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--emit",
            emit,
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        outputs.push(out);
    }
    let run = std::process::Command::new("blender")
        .args(["-b", "--factory-startup", "--python"])
        .arg(crate_root().join("tests/blender/speed.py"))
        .arg("--")
        .arg("Mover")
        .args(&outputs)
        .output()
        .expect("run blender");
    let stdout = String::from_utf8_lossy(&run.stdout);
    let devs: Vec<f64> = stdout
        .lines()
        .filter_map(|l| l.strip_prefix("speed_dev "))
        .map(|l| l.rsplit(' ').next().unwrap().parse().unwrap())
        .collect();
    assert_eq!(
        devs.len(),
        2,
        "{stdout}\n{}",
        String::from_utf8_lossy(&run.stderr)
    );
    eprintln!(
        "Blender: LINEAR speed_dev {:.2e}, CUBICSPLINE {:.2e}",
        devs[0], devs[1]
    );
    // Blender evaluates its F-curves in f32: chords of 0.035 units near
    // coordinate 3 are blurred by about 1.4e-5
    assert!(devs[0] < 1e-4, "Blender plays LINEAR output at {}", devs[0]);
    assert!(
        devs[1] > 1e-2,
        "Blender now follows CUBICSPLINE tangents ({})",
        devs[1]
    );
}
