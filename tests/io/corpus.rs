//! `inspect`, `convert` and `reparam` over every .gltf/.glb of the Khronos
//! glTF-Validator test corpus (`<crate root>/../shared/corpus/
//! khronos-validator`): no panic, exit 0 or 1 with a message naming the
//! file, no output on failure; every input the stored report finds
//! error-free gives an output the validator finds error-free.

use crate::common;

use common::{bin, validate_many};
use std::path::{Path, PathBuf};

/// The validator corpus's files, or `None` where it is absent.
fn corpus() -> Option<Vec<PathBuf>> {
    common::corpus("khronos-validator")
}

/// numErrors of the stored `<file>.report.json`, if there is one.
fn stored_errors(file: &Path) -> Option<u64> {
    let mut name = file.as_os_str().to_owned();
    name.push(".report.json");
    let text = std::fs::read_to_string(PathBuf::from(name)).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    v["issues"]["numErrors"].as_u64()
}

/// Checks how `what` (a subcommand) ended on `name`: no panic; exit 0
/// (true), or exit 1 with an `error:` message naming the file (false).
fn ended_cleanly(what: &str, name: &str, run: &std::process::Output) -> bool {
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(
        !stderr.contains("panicked"),
        "{what} panicked on {name}: {stderr}"
    );
    match run.status.code() {
        Some(0) => true,
        Some(1) => {
            assert!(
                stderr.contains("error:") && stderr.contains(name),
                "{what} {name}: {stderr}"
            );
            false
        }
        c => panic!("{what} {name}: exit {c:?}: {stderr}"),
    }
}

/// [`ended_cleanly`] for a subcommand writing `out`: written on success,
/// not at all on failure.
fn clean_exit(what: &str, name: &str, out: &Path, run: &std::process::Output) -> bool {
    let ok = ended_cleanly(what, name, run);
    if ok {
        assert!(out.is_file(), "{what} {name}: exit 0 but no output");
    } else {
        assert!(
            !out.exists(),
            "{what} {name}: failed but wrote {}",
            out.display()
        );
    }
    ok
}

/// One line per output (input, output) the validator finds errors in.
fn validation_failures(outputs: &[(PathBuf, PathBuf)]) -> Vec<String> {
    let paths: Vec<PathBuf> = outputs.iter().map(|(_, o)| o.clone()).collect();
    outputs
        .iter()
        .zip(validate_many(&paths))
        .filter(|(_, r)| r.num_errors > 0)
        .map(|((input, _), r)| format!("{} -> {}: {:?}", input.display(), r.file, r.errors()))
        .collect()
}

fn assert_none(bad: &[String]) {
    assert!(
        bad.is_empty(),
        "{} failures:\n{}",
        bad.len(),
        bad.join("\n")
    );
}

#[test]
fn khronos_validator_corpus_inspect_and_convert() {
    let Some(files) = corpus() else { return };
    assert!(
        files.len() > 300,
        "corpus looks incomplete: {} files",
        files.len()
    );
    let out_dir = tempfile::tempdir().expect("tempdir");
    let mut outputs = Vec::new();
    let mut failed = 0;
    let mut bad = Vec::new();
    for (i, file) in files.iter().enumerate() {
        let name = file.display().to_string();
        let ins = bin()
            .arg("inspect")
            .arg("--json")
            .arg(file)
            .output()
            .expect("run inspect");
        if ended_cleanly("inspect", &name, &ins) {
            let v: serde_json::Value = serde_json::from_slice(&ins.stdout)
                .unwrap_or_else(|e| panic!("inspect --json on {name} is not JSON: {e}"));
            assert_eq!(v["schema"], 1);
        }

        // Cycle through the three containers.
        let (out_name, embed) = match i % 3 {
            0 => (format!("out{i}.glb"), false),
            1 => (format!("out{i}.gltf"), false),
            _ => (format!("out{i}.gltf"), true),
        };
        let out = out_dir.path().join(&out_name);
        let mut cmd = bin();
        cmd.arg("convert").arg(file).arg("-o").arg(&out);
        if embed {
            cmd.arg("--embed");
        }
        let mut conv = cmd.output().expect("run convert");
        let mut out = out;
        if String::from_utf8_lossy(&conv.stderr).contains("cannot become a GLB BIN chunk") {
            // The buffer has no bytes (valid in .gltf only): a GLB cannot
            // hold it, but a .gltf must still work.
            out = out_dir.path().join(format!("out{i}.gltf"));
            conv = bin()
                .arg("convert")
                .arg(file)
                .arg("-o")
                .arg(&out)
                .output()
                .expect("run convert");
        }
        if clean_exit("convert", &name, &out, &conv) {
            if stored_errors(file) == Some(0) {
                outputs.push((file.clone(), out));
            }
        } else {
            failed += 1;
            // glTF-Validator does not fetch `http:` URIs and so finds
            // no error; this tool must refuse every URI with a scheme.
            let stderr = String::from_utf8_lossy(&conv.stderr);
            let scheme_refused = stderr.contains("URIs with a scheme are not read");
            if stored_errors(file) == Some(0) && !scheme_refused {
                bad.push(format!("{name} is valid but convert failed: {stderr}"));
            }
        }
    }
    let invalid = validation_failures(&outputs);
    let converted_valid = outputs.len() - invalid.len();
    bad.extend(invalid);
    assert_none(&bad);
    eprintln!(
        "corpus: {} files, {} valid inputs converted with 0 validator errors, {} refused",
        files.len(),
        converted_valid,
        failed
    );
    assert!(converted_valid > 100);
}

/// `reparam` (default options) over the same corpus: no panic; exit 0 with
/// an output, or exit 1 with a message naming the file and no output;
/// every error-free input that is re-timed gives an output the validator
/// finds error-free.
#[test]
fn khronos_validator_corpus_reparam() {
    let Some(files) = corpus() else { return };
    let out_dir = tempfile::tempdir().expect("tempdir");
    let mut outputs = Vec::new();
    let mut written = Vec::new();
    let (mut refused, mut retimed) = (0, 0);
    for (i, file) in files.iter().enumerate() {
        let name = file.display().to_string();
        let out = out_dir.path().join(format!("re{i}.glb"));
        let run = bin()
            .arg("reparam")
            .arg(file)
            .arg("-o")
            .arg(&out)
            .output()
            .expect("run reparam");
        if clean_exit("reparam", &name, &out, &run) {
            if !String::from_utf8_lossy(&run.stdout).contains(": 0 of ") {
                retimed += 1;
            }
            if stored_errors(file) == Some(0) {
                outputs.push((file.clone(), out.clone()));
            }
            written.push((file.clone(), out));
        } else {
            refused += 1;
        }
    }
    assert_none(&validation_failures(&outputs));
    // no output has an error code its input did not have
    let codes = |paths: Vec<PathBuf>| -> Vec<std::collections::BTreeSet<String>> {
        (validate_many(&paths).iter())
            .map(common::ValidatorReport::error_codes)
            .collect()
    };
    let before = codes(written.iter().map(|w| w.0.clone()).collect());
    let after = codes(written.iter().map(|w| w.1.clone()).collect());
    let gained: Vec<String> = written
        .iter()
        .zip(before.iter().zip(&after))
        .filter(|(_, (b, a))| !a.is_subset(b))
        .map(|(w, (b, a))| {
            format!(
                "{}: {:?}",
                w.0.display(),
                a.difference(b).collect::<Vec<_>>()
            )
        })
        .collect();
    assert_none(&gained);
    eprintln!(
        "corpus: {} files, {} with channels re-timed, {} error-free outputs validated, {} refused",
        files.len(),
        retimed,
        outputs.len(),
        refused
    );
    // (the corpus tests the validator's edge cases: none of its
    // translation channels has two distinct keys to re-time, so this
    // checks that reparam refuses or passes through every one cleanly)
    assert!(outputs.len() > 100);
}
