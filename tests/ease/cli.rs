//! `gltf-pace eases`: lists every catalogue entry, one per line, and every
//! listed name is accepted by `--ease` parsing.

use std::process::Command;

#[test]
fn eases_lists_every_name_with_a_description() {
    let out = Command::new(env!("CARGO_BIN_EXE_gltf-pace"))
        .arg("eases")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let catalogue = gltf_pace::ease::EaseSpec::catalogue();
    assert_eq!(lines.len(), catalogue.len());
    for (line, (name, what)) in lines.iter().zip(&catalogue) {
        let (n, rest) = line.split_once(' ').unwrap();
        assert_eq!(n, name);
        // the command line names the flag an ease that backs up needs
        let shown = rest.trim_start();
        match shown.strip_suffix(": needs --allow-backtrack") {
            Some(said) => {
                assert!(what.ends_with("; backs up"), "{name}: {what}");
                assert_eq!(said, what);
            }
            None => assert_eq!(shown, what),
        }
    }
    let flagged = lines
        .iter()
        .filter(|l| l.ends_with("needs --allow-backtrack"));
    assert_eq!(flagged.count(), 9, "{text}");
    for needed in [
        "constant",
        "smoothstep",
        "ease-in-out-sine",
        "ease-out-bounce",
        "sine-ramps:K1,K2",
        "parabolic:T1,T2",
        "cubic-bezier(X1,Y1,X2,Y2)",
        "smooth-keys",
        "@FILE.json",
    ] {
        assert!(
            lines.iter().any(|l| l.split(' ').next() == Some(needed)),
            "{needed} missing"
        );
    }
    assert_eq!(lines.iter().filter(|l| l.contains("backs up")).count(), 9);
    // Every plain name parses.
    for (name, _) in &catalogue {
        if !name.contains([':', '(', '@']) {
            assert!(gltf_pace::ease::EaseSpec::parse(name).is_ok(), "{name}");
        }
    }
}
