//! `--node` and `--animation` selectors that match nothing: in one file,
//! or in every file of a batch, each with the names closest to it.

use super::args::ReparamArgs;
use crate::cli::{render, usage};
use crate::gltf_io::Asset;
use crate::reparam::{Options, Selector};

/// The names of a file's nodes and of its animations (`None` for one
/// without a name), and the selectors that match none of them.
#[derive(Debug, Default)]
pub(in crate::cli) struct Matches {
    /// `[nodes, animations]`.
    pub names: [Vec<Option<String>>; 2],
    /// One message per selector that matches nothing here.
    pub unmatched: Vec<String>,
}

/// What a done file of a batch says of the selectors: those it did not
/// match, and the names of its nodes and of its animations.
pub(in crate::cli) type Seen<'a> = (&'a [String], &'a [Vec<Option<String>>; 2]);

impl Matches {
    /// The file's part in [`unmatched_everywhere`].
    pub fn seen(&self) -> Seen<'_> {
        (&self.unmatched, &self.names)
    }
}

/// The document's array of nodes (0) or animations (1) and what it is
/// one of, for the messages.
fn kind(which: usize) -> (&'static str, &'static str) {
    [("nodes", "node"), ("animations", "animation")][which]
}

/// The names of the file's `key` (`nodes`, `animations`), `None` for one
/// without a name.
fn names(asset: &Asset, key: &str) -> Vec<Option<String>> {
    asset.document()[key]
        .as_array()
        .map(|a| {
            a.iter()
                .map(|n| n["name"].as_str().map(String::from))
                .collect()
        })
        .unwrap_or_default()
}

/// What to suggest for a `name` that matches none of `known` (the names
/// of the file's `key`, one of them a `one`): the closest names, or all
/// of them when few, or where to look.
fn nearest(name: &str, known: &[Option<String>], (key, one): (&str, &str)) -> String {
    let named: Vec<&str> = known.iter().flatten().map(String::as_str).collect();
    let near = usage::closest(name, named.iter().copied());
    if !near.is_empty() {
        return format!("did you mean {}?", usage::one_of(&near));
    }
    let quoted: Vec<String> = named.iter().map(|n| format!("'{n}'")).collect();
    let unnamed = known.len() - named.len();
    match (quoted.len(), unnamed) {
        (0, n) => format!(
            "no {one} has a name; give an index from 0 to {}",
            n.saturating_sub(1)
        ),
        (1, 0) => format!("the only {one} is {}", quoted[0]),
        (2..=8, 0) => format!("the {key} are {}", quoted.join(", ")),
        (1..=8, u) => format!(
            "the {key} are {} and {u} without a name (give an index)",
            quoted.join(", ")
        ),
        (n, _) => format!("none of the {n} names is near it (gltf-pace inspect lists them)"),
    }
}

/// The message for selector `sel` (given as `flag text`) that matches
/// none of `known`, the names of one kind of the file's items.
fn no_match(
    (flag, text): (&str, &str),
    sel: &Selector,
    known: &[Option<String>],
    (key, one): (&str, &str),
) -> String {
    match (sel, known.len()) {
        (_, 0) => format!("{flag} {text}: the file has no {key}"),
        (Selector::Index(_), 1) => {
            format!("{flag} {text}: the file has 1 {one}; its index is 0")
        }
        (Selector::Index(_), n) => {
            format!(
                "{flag} {text}: the file has {n} {key}, indices 0 to {}",
                n - 1
            )
        }
        (Selector::Name(_), _) => format!(
            "{flag} {text}: no {one} of that name; {}",
            nearest(text, known, (key, one))
        ),
    }
}

/// The names in `asset` and the selectors of `opts` (as `args` gave
/// them) that match none of them, each with what exists that is closest.
pub(super) fn matches(asset: &Asset, opts: &Options, args: &ReparamArgs) -> Matches {
    let mut out = Matches {
        names: [0, 1].map(|which| names(asset, kind(which).0)),
        unmatched: Vec::new(),
    };
    let flags = [
        ("--node", &opts.nodes, &args.node),
        ("--animation", &opts.animations, &args.animation),
    ];
    for (which, (flag, sels, given)) in flags.into_iter().enumerate() {
        let known = &out.names[which];
        for (sel, text) in sels.iter().zip(given) {
            if (0..known.len()).any(|i| sel.matches(Some(i), known[i].as_deref())) {
                continue;
            }
            let what = no_match((flag, text), sel, known, kind(which));
            out.unmatched.push(what);
        }
    }
    out
}

/// The selectors that match nothing in any of the `ok` files of a batch
/// (what [`matches`] found in each), each with the closest names over
/// them all.
pub(in crate::cli) fn unmatched_everywhere(ok: &[Seen<'_>], args: &ReparamArgs) -> Vec<String> {
    let mut out = Vec::new();
    if ok.is_empty() {
        return out;
    }
    let selectors = args
        .node
        .iter()
        .map(|n| ("--node", n, 0))
        .chain(args.animation.iter().map(|a| ("--animation", a, 1)));
    for (flag, text, which) in selectors {
        let sel = format!("{flag} {text}:");
        if !ok
            .iter()
            .all(|(unmatched, _)| unmatched.iter().any(|u| u.starts_with(&sel)))
        {
            continue;
        }
        let (key, one) = kind(which);
        let mut all: Vec<Option<String>> = ok
            .iter()
            .flat_map(|(_, names)| names[which].iter().flatten().cloned().map(Some))
            .collect();
        all.sort();
        all.dedup();
        let hint = match Selector::parse(text) {
            Selector::Index(_) => {
                let most = ok.iter().map(|(_, n)| n[which].len()).max().unwrap_or(0);
                format!("no file has more than {}", render::plural(most, one))
            }
            Selector::Name(_) if all.is_empty() => format!("no {one} in them has a name"),
            Selector::Name(_) => nearest(text, &all, (key, one)),
        };
        out.push(format!(
            "{flag} {text} matched nothing in any of the {} files; {hint}",
            ok.len()
        ));
    }
    out
}
