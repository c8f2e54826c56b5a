//! Every refused or malformed spec is refused with a typed error whose
//! message says where it backs up or what is wrong, and lists the valid
//! forms; `@FILE.json` follows the documented schema.

use gltf_pace::ease::{self, EaseError};

/// The list of valid forms every refusal ends with.
const VALID_FORMS: &str = "valid forms: constant | NAME (see `gltf-pace eases`) |";
use std::io::Write;

fn refuse(spec: &str) -> EaseError {
    match ease::EaseSpec::parse(spec) {
        Err(e) => e,
        Ok(s) => s.build(None, false).expect_err(spec),
    }
}

#[test]
fn backing_up_presets_are_refused_unless_allowed() {
    for f in ["back", "elastic", "bounce"] {
        for d in ["ease-in", "ease-out", "ease-in-out"] {
            let name = format!("{d}-{f}");
            let err = refuse(&name);
            let EaseError::BacksUp { name: n, at } = &err else {
                panic!("{name}: {err}")
            };
            assert_eq!(n, &name);
            assert!(
                at.earlier < at.later && at.distance_later < at.distance_earlier,
                "{name}: {at:?}"
            );
            let msg = err.to_string();
            assert!(msg.starts_with(&format!("{name} backs up: E(")), "{msg}");
            assert!(msg.contains(VALID_FORMS), "{msg}");
            assert!(ease::EaseSpec::parse(&name)
                .unwrap()
                .build(None, true)
                .is_ok());
        }
    }
}

#[test]
fn ease_in_back_reports_its_undershoot() {
    // E(t) = c3·t³ − c1·t² has its minimum at t = 2c1/(3c3) ≈ 0.4199, E = −0.1.
    let (c1, c3) = (1.70158_f64, 2.70158_f64);
    let tmin = 2.0 * c1 / (3.0 * c3);
    let EaseError::BacksUp { at, .. } = refuse("ease-in-back") else {
        panic!()
    };
    assert_eq!((at.earlier, at.distance_earlier), (0.0, 0.0));
    assert!((at.later - tmin).abs() < 1e-9, "{at:?}");
    assert!((at.distance_later - (c3 * tmin.powi(3) - c1 * tmin * tmin)).abs() < 1e-15);
    let msg = refuse("ease-in-back").to_string();
    assert!(
        msg.starts_with("ease-in-back backs up: E(0.4199) = -0.1 < E(0) = 0"),
        "{msg}"
    );
}

#[test]
fn monotone_presets_are_accepted() {
    for (name, what) in ease::EaseSpec::catalogue() {
        if name.contains([':', '(', '@']) || name == "smooth-keys" {
            continue;
        }
        let built = ease::EaseSpec::parse(&name).unwrap().build(None, false);
        assert_eq!(built.is_err(), what.contains("backs up"), "{name}: {what}");
    }
}

#[test]
fn backwards_keys_and_overshooting_bezier_are_refused() {
    let err = refuse("keys:0.5=0.7,0.6=0.4");
    let EaseError::BacksUp { at, .. } = &err else {
        panic!("{err}")
    };
    // The keys themselves are the extremes of a Fritsch–Carlson curve.
    assert_eq!((at.earlier, at.distance_earlier), (0.5, 0.7));
    assert_eq!((at.later, at.distance_later), (0.6, 0.4));
    assert!(
        err.to_string().contains("E(0.6) = 0.4 < E(0.5) = 0.7"),
        "{err}"
    );
    assert!(matches!(
        refuse("cubic-bezier(0.5,-0.5,0.5,1)"),
        EaseError::BacksUp { .. }
    ));
    assert!(matches!(
        refuse("cubic-bezier(0.5,0,0.5,1.5)"),
        EaseError::BacksUp { .. }
    ));
}

#[test]
fn malformed_and_unknown_specs_say_what_is_wrong() {
    let cases = [
        ("ease-in-wobble", "unknown ease `ease-in-wobble`"),
        ("", "unknown ease"),
        ("sine-ramps:0.8,0.2", "need 0 ≤ K1 ≤ K2 ≤ 1"),
        ("sine-ramps:0.2", "expected 2 numbers, got 1"),
        ("sine-ramps", "expected sine-ramps:K1,K2"),
        ("velocity", "expected velocity:T=V,..."),
        ("parabolic:-0.1,0.5", "need 0 ≤ T1 ≤ T2 ≤ 1"),
        ("parabolic:0.1,nan", "is not a finite number"),
        ("cubic-bezier(1.5,0,1,1)", "X1 = 1.5 is outside [0, 1]"),
        ("keys:0.5", "is not T=S or T=S/V"),
        ("keys:0.5=x", "`x` is not a finite number"),
        ("keys:0.6=0.5,0.4=0.6", "times must increase strictly"),
        ("keys:0.5=1.5", "outside [0, 1]"),
        ("keys:0=0.2", "must have distance 0"),
        ("keys:1.5=1", "time 1.5 is outside [0, 1]"),
        ("velocity:0.5", "is not T=V"),
        ("velocity:0=1,0=2", "times must increase strictly"),
        ("velocity:0=0,1=0", "covers no distance"),
    ];
    for (spec, want) in cases {
        let msg = refuse(spec).to_string();
        assert!(msg.contains(want), "{spec}: {msg}");
        assert!(msg.contains(VALID_FORMS), "{spec}: {msg}");
    }
}

fn file_with(content: &str) -> tempfile::NamedTempFile {
    let mut f = tempfile::Builder::new().suffix(".json").tempfile().unwrap();
    f.write_all(content.as_bytes()).unwrap();
    f
}

fn from_file(content: &str, allow: bool) -> Result<ease::Ease, EaseError> {
    let f = file_with(content);
    let spec = format!("@{}", f.path().display());
    let e = ease::EaseSpec::parse(&spec)?.build(None, allow)?;
    assert_eq!(e.name(), spec);
    Ok(e)
}

#[test]
fn file_specs_follow_the_schema() {
    let inline = ease::EaseSpec::parse("sine-ramps:0.2,0.8")
        .unwrap()
        .build(None, false)
        .unwrap();
    let cases = [
        (r#"{"ease": "sine-ramps:0.2,0.8"}"#, None),
        (
            r#"{"keys": [[0.25, 0.1], [0.5, 0.6, 0.5], [0.8, 0.9]]}"#,
            Some("keys:0.25=0.1,0.5=0.6/0.5,0.8=0.9"),
        ),
        (
            r#"{"velocity": [[0, 0], [0.3, 2], [1, 0]], "comment": "from an editor"}"#,
            Some("velocity:0=0,0.3=2,1=0"),
        ),
        // Curve-editor units (frames, metres), normalized to (0,0)..(1,1).
        (
            r#"{"keys": [[0, 2], [60, 5], [120, 12]], "normalize": true}"#,
            Some("keys:0.5=0.3"),
        ),
        (
            r#"{"velocity": [[10, 1], [20, 3], [30, 1]], "normalize": true}"#,
            Some("velocity:0=1,0.5=3,1=1"),
        ),
    ];
    for (content, same_as) in cases {
        let e = from_file(content, false).unwrap();
        let want = match same_as {
            Some(s) => ease::EaseSpec::parse(s)
                .unwrap()
                .build(None, false)
                .unwrap(),
            None => inline.clone(),
        };
        for i in 0..=100 {
            let t = i as f64 / 100.0;
            assert!(
                (e.distance(t) - want.distance(t)).abs() < 1e-14,
                "{content} at {t}"
            );
        }
    }
}

#[test]
fn bad_files_are_refused_with_the_reason() {
    let err = ease::EaseSpec::parse("@/nonexistent/dir/ease.json").unwrap_err();
    assert!(matches!(err, EaseError::Io { .. }), "{err}");
    assert!(err
        .to_string()
        .contains("cannot read ease file /nonexistent/dir/ease.json"));
    let cases = [
        ("not json", "expected"),
        (
            r#"{"keys": [[0.5, 0.5]], "velocity": [[0, 1]]}"#,
            "exactly one of",
        ),
        (r#"{}"#, "exactly one of"),
        (r#"{"ease": "@other.json"}"#, "cannot name another file"),
        (r#"{"ease": "ease-in-wobble"}"#, "unknown ease"),
        (
            r#"{"keys": [[0.5]]}"#,
            "keys[0] must be [t, s] or [t, s, v]",
        ),
        (
            r#"{"velocity": [[0.5, 1, 2]]}"#,
            "velocity[0] must be [t, v]",
        ),
        (
            r#"{"keys": [[0.5, 0.5]], "speed": 2}"#,
            "unknown field `speed`",
        ),
        (r#"{"ease": "constant", "normalize": true}"#, "applies to"),
        (
            r#"{"keys": [[0, 1], [1, 0]], "normalize": true}"#,
            "later and farther",
        ),
    ];
    for (content, want) in cases {
        let err = from_file(content, true).unwrap_err();
        assert!(matches!(err, EaseError::File { .. }), "{content}: {err}");
        let msg = err.to_string();
        assert!(
            msg.contains(want) && msg.contains(VALID_FORMS),
            "{content}: {msg}"
        );
    }
    // Backing-up content is refused at build like the inline form.
    let err = from_file(r#"{"ease": "ease-out-back"}"#, false).unwrap_err();
    assert!(matches!(err, EaseError::BacksUp { .. }), "{err}");
}

#[test]
fn names_are_canonical_and_parse_back() {
    for (spec, name) in [
        ("  Ease-In-Out-Cubic ", "ease-in-out-cubic"),
        ("sine-ramps: 0.20, 0.8", "sine-ramps:0.2,0.8"),
        (
            "cubic-bezier( 0.1 , 0.2,0.3,0.4 )",
            "cubic-bezier(0.1,0.2,0.3,0.4)",
        ),
        ("keys:0.5=0.40/1.50", "keys:0.5=0.4/1.5"),
        ("EASE", "ease"),
    ] {
        let e = ease::EaseSpec::parse(spec)
            .unwrap()
            .build(None, true)
            .unwrap();
        assert_eq!(e.name(), name);
        assert_eq!(ease::EaseSpec::parse(name).unwrap().name(), name);
    }
}
