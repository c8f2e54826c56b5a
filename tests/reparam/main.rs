//! Re-timing end to end: emission, the rules of what is changed and left, the command line, the real-asset corpus and Blender.

#[path = "../common/mod.rs"]
mod common;

mod blender;
mod cli;
mod corpus;
mod emit;
mod first_hour;
mod html;
mod orient;
mod pace;
mod promises;
mod rules;
mod safety;
mod space;
mod targets;
mod tolerance;
