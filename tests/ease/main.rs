//! Ease curves: closed forms, Bézier, key profiles, refusals and the `eases` command.

mod bezier;
mod cli;
mod closed_forms;
mod keys;
mod refusals;
