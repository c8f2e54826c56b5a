//! Ease curves: closed forms, Bézier, key profiles, refusals and the `eases` command.

#[path = "../common/mod.rs"]
mod common;

mod bezier;
mod cli;
mod closed_forms;
mod keys;
mod refusals;
