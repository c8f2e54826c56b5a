//! Usage errors in the user's words: the flag and the value typed, what
//! it accepts, and the closest valid value where one exists.

use crate::ease::{EaseError, EaseSpec};

/// Levenshtein edit distance of two strings (characters), for suggestions.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diag = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let up = row[j + 1];
            row[j + 1] = (up + 1).min(row[j] + 1).min(diag + usize::from(ca != cb));
            diag = up;
        }
    }
    row[b.len()]
}

/// The names of `known` closest to `name` (a case-insensitive match
/// first), at most three, for "did you mean".
pub fn closest<'a>(name: &str, known: impl IntoIterator<Item = &'a str>) -> Vec<&'a str> {
    let lower = name.to_lowercase();
    let mut scored: Vec<(usize, &str)> = known
        .into_iter()
        .map(|k| {
            let d = if k.to_lowercase() == lower {
                0
            } else if lower.chars().count() >= 3 && k.to_lowercase().starts_with(&lower) {
                // the start of a longer name: `shape` for shape-preserving
                1
            } else {
                1 + edit_distance(&lower, &k.to_lowercase())
            };
            (d, k)
        })
        .filter(|&(d, _)| d <= 1 + name.chars().count().max(3) / 2)
        .collect();
    scored.sort();
    scored.dedup_by(|a, b| a.1 == b.1);
    // the name itself, in another case, is the one meant
    if scored.first().is_some_and(|s| s.0 == 0) {
        scored.retain(|s| s.0 == 0);
    }
    scored.into_iter().take(3).map(|(_, k)| k).collect()
}

/// `a`, `a or b`, `a, b or c`.
pub(super) fn one_of(choices: &[&str]) -> String {
    match choices {
        [] => String::new(),
        [one] => (*one).to_string(),
        [rest @ .., last] => format!("{} or {last}", rest.join(", ")),
    }
}

/// The usage error of `flag value` where `value` is none of `choices`:
/// the closest choice first, then all of them.
pub(super) fn unknown(flag: &str, value: &str, choices: &[&str]) -> String {
    let list = one_of(choices);
    match closest(value, choices.iter().copied()).first() {
        Some(near) => {
            format!("{flag} {value}: unknown value; did you mean {near}? (expected {list})")
        }
        None => format!("{flag} {value}: unknown value (expected {list})"),
    }
}

/// `value` of `flag` parsed, or [`unknown`] when it is none of `choices`
/// (the values it parses).
pub(super) fn pick<T: std::str::FromStr>(
    flag: &str,
    value: &str,
    choices: &[&str],
) -> Result<T, String> {
    value.parse().map_err(|_| unknown(flag, value, choices))
}

/// An `--ease` error as the user's flags name it, with a suggestion for a
/// near-miss name and the flag that accepts an ease that backs up.
pub(super) fn ease_error(e: EaseError, spec: &str) -> String {
    match &e {
        EaseError::Unknown { .. } => {
            let names = EaseSpec::catalogue();
            let near = closest(spec, names.iter().map(|(n, _)| n.as_str()));
            match near.first() {
                Some(n) => format!(
                    "--ease {spec}: unknown ease; did you mean {n}? (gltf-pace eases lists them)"
                ),
                None => format!("--ease {spec}: {e}"),
            }
        }
        EaseError::BacksUp { .. } => {
            let text = e.to_string();
            let first = text.lines().next().unwrap_or_default();
            let first = first.replace(" (allow backtracking to accept it)", "");
            format!("--ease {spec}: {first}; --allow-backtrack accepts it")
        }
        _ => format!("--ease {spec}: {e}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suggestions_rank_case_then_edits() {
        let known = ["Camera", "camera_rig", "Light", "Cube.001"];
        assert_eq!(closest("camera", known), ["Camera"]);
        assert_eq!(closest("camera_ri", known), ["camera_rig", "Camera"]);
        assert_eq!(closest("Lihgt", known), ["Light"]);
        assert!(closest("zzz", known).is_empty());
        assert_eq!(edit_distance("kitten", "sitting"), 3);
    }

    #[test]
    fn unknown_values_name_the_flag_and_the_closest() {
        assert_eq!(one_of(&["a", "b", "c"]), "a, b or c");
        assert_eq!(
            unknown("--emit", "cubc", &["linear", "cubic"]),
            "--emit cubc: unknown value; did you mean cubic? (expected linear or cubic)"
        );
        assert_eq!(
            unknown("--holds", "zzzz", &["keep", "drop"]),
            "--holds zzzz: unknown value (expected keep or drop)"
        );
    }
}
