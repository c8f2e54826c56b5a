//! Mutated assets: the fixtures with bytes of their binary data flipped
//! and numbers of their JSON replaced by hostile ones (negative, huge,
//! fractional, out of range). Reading, re-timing and writing each one in
//! memory never panics, and no output carries a validator error code its
//! mutated input did not have.

use crate::common;

use common::{fixture, validate_many};
use gltf_pace::gltf_io::Asset;
use gltf_pace::reparam::{reparam, Options};
use std::collections::BTreeSet;

/// xorshift64*: a small deterministic generator for the mutations.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

/// Numbers that break assumptions: indices out of range, counts of zero
/// or beyond the data, times that go back or span years, non-integers.
const HOSTILE: [&str; 12] = [
    "0",
    "-1",
    "1",
    "3",
    "255",
    "65535",
    "4294967297",
    "1e30",
    "-1e30",
    "0.5",
    "1e-30",
    "3e6",
];

/// `json` with one number token replaced by a hostile one.
fn mutate_json(json: &str, rng: &mut Rng) -> String {
    let bytes = json.as_bytes();
    let starts: Vec<usize> = (0..bytes.len())
        .filter(|&i| {
            (bytes[i].is_ascii_digit() || bytes[i] == b'-')
                && (i == 0 || matches!(bytes[i - 1], b':' | b'[' | b',' | b' '))
        })
        .collect();
    if starts.is_empty() {
        return json.to_string();
    }
    let at = starts[rng.below(starts.len())];
    let end = (at + 1..bytes.len())
        .find(|&j| !matches!(bytes[j], b'0'..=b'9' | b'.' | b'e' | b'E' | b'-' | b'+'))
        .unwrap_or(bytes.len());
    format!(
        "{}{}{}",
        &json[..at],
        HOSTILE[rng.below(HOSTILE.len())],
        &json[end..]
    )
}

fn codes(r: &common::ValidatorReport) -> BTreeSet<String> {
    r.errors()
        .iter()
        .map(|m| m["code"].as_str().unwrap_or("").to_string())
        .collect()
}

#[test]
fn mutated_assets_never_panic_nor_gain_validator_errors() {
    let dir = tempfile::tempdir().unwrap();
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let mut pairs = Vec::new();
    let (mut ran, mut refused) = (0, 0);
    for name in ["embedded.gltf", "cubic_path.glb"] {
        let original = std::fs::read(fixture(name)).unwrap();
        for k in 0..300 {
            let mutant: Vec<u8> = if name.ends_with(".gltf") || k % 2 == 0 {
                // a GLB's JSON chunk is mutated in place, keeping its length
                let text = String::from_utf8_lossy(&original).into_owned();
                if name.ends_with(".gltf") {
                    let mut t = text;
                    for _ in 0..1 + rng.below(3) {
                        t = mutate_json(&t, &mut rng);
                    }
                    t.into_bytes()
                } else {
                    let mut b = original.clone();
                    let i = 20 + rng.below(b.len() - 20);
                    b[i] = b"0123456789-"[rng.below(11)];
                    b
                }
            } else {
                let mut b = original.clone();
                for _ in 0..1 + rng.below(8) {
                    let i = rng.below(b.len());
                    b[i] ^= 1 << rng.below(8);
                }
                b
            };
            let ext = if name.ends_with(".glb") {
                "glb"
            } else {
                "gltf"
            };
            let input = dir.path().join(format!("m{k}_{name}"));
            std::fs::write(&input, &mutant).unwrap();
            let outcome = std::panic::catch_unwind(|| -> Option<Vec<u8>> {
                let mut asset = Asset::from_slice(&mutant, None, "mutant").ok()?;
                reparam(&mut asset, &Options::default()).ok()?;
                asset.to_bytes(ext == "glb").ok()
            });
            let out = outcome.unwrap_or_else(|_| panic!("panicked on {}", input.display()));
            ran += 1;
            match out {
                Some(bytes) => {
                    let output = dir.path().join(format!("o{k}_{name}"));
                    std::fs::write(&output, bytes).unwrap();
                    pairs.push((input, output));
                }
                None => refused += 1,
            }
        }
    }
    let inputs = validate_many(&pairs.iter().map(|p| p.0.clone()).collect::<Vec<_>>());
    let outputs = validate_many(&pairs.iter().map(|p| p.1.clone()).collect::<Vec<_>>());
    let gained: Vec<String> = pairs
        .iter()
        .zip(inputs.iter().zip(&outputs))
        .filter(|(_, (i, o))| !codes(o).is_subset(&codes(i)))
        .map(|(p, (i, o))| {
            format!(
                "{}: {:?}",
                p.0.display(),
                codes(o).difference(&codes(i)).collect::<Vec<_>>()
            )
        })
        .collect();
    eprintln!(
        "mutants: {ran} run, {refused} refused, {} written and validated",
        pairs.len()
    );
    assert!(
        gained.is_empty(),
        "{} outputs gained errors:\n{}",
        gained.len(),
        gained.join("\n")
    );
    assert!(
        pairs.len() > 100,
        "too few mutants went through: {}",
        pairs.len()
    );
}
